/*
 * cli_options.h - the command line's options and commands, each spelled
 * once, in one table.
 *
 * An option's row gives its long name, its value's name in the help, its
 * help line, the scenario key it sets (--seed N is seed=N), the commands
 * that take it (a mask of cli_command bits), whether it is a SUMO plant
 * option (sumo_options_set takes its name as the key) and whether a file
 * may set it (README, "Trust": a params.ini's #@run lines or a scenario's).
 * getopt_long's tables (cli_parser) and every command's help text
 * (cli_help_command) are made from the rows; the commands' own rows (name,
 * arguments, summary, the prose of their help) are in cli_commands[].
 *
 * The parser prints the one line of a bad option or a missing value
 * itself, so no command spells it.
 */
#ifndef CAVSIM_CLI_OPTIONS_H
#define CAVSIM_CLI_OPTIONS_H

#include <getopt.h>
#include <stdbool.h>
#include <stdio.h>

enum cli_command {
    CLI_RUN,
    CLI_SWEEP,
    CLI_SUMMARIZE,
    CLI_MERGE,
    CLI_COMPARE,
    CLI_CALIBRATE,
    CLI_RING,
    CLI_FORECAST,
    CLI_COMMAND_COUNT
};
#define CLI_BIT(c) (1u << (c))

/* The options, in the order of the table (and of the help). */
enum cli_opt {
    CLI_OPT_SEED,
    CLI_OPT_G,
    CLI_OPT_PP,
    CLI_OPT_PA,
    CLI_OPT_OBSERVER,
    CLI_OPT_CONTROLLER,
    CLI_OPT_SET,
    CLI_OPT_CASE,
    CLI_OPT_PLANT,
    CLI_OPT_OUT,
    CLI_OPT_RUNS,
    CLI_OPT_JOBS,
    CLI_OPT_SHARD,
    CLI_OPT_QUIET,
    CLI_OPT_FILL_IN,
    CLI_OPT_MAX_SWEEP_MB,
    CLI_OPT_STOP_AFTER_JOBS,
    CLI_OPT_CSV,
    CLI_OPT_AGAINST,
    CLI_OPT_KEYS,
    CLI_OPT_HELP,
    /* the SUMO plant's options: the rest of the table */
    CLI_OPT_SUMO_BACKEND,
    CLI_OPT_SUMO_CONNECT,
    CLI_OPT_GUI,
    CLI_OPT_SUMO_NET,
    CLI_OPT_SUMO_NET_DIR,
    CLI_OPT_SUMO_VTYPES,
    CLI_OPT_SUMO_BINARY,
    CLI_OPT_SUMO_STEP,
    CLI_OPT_SUMO_DEPART_SPEED,
    CLI_OPT_SUMO_ARGS,
    CLI_OPT_SUMO_GATE_SPEED,
    CLI_OPT_SUMO_OUTPUT,
    CLI_OPT_SCREENSHOTS,
    CLI_OPT_COUNT
};

struct cli_option {
    const char *name;         /* the long name, without "--"                          */
    const char *value;        /* the value's name in the help; NULL: takes no value   */
    const char *scenario_key; /* the key "--name V" sets as key=V; "" for --set's own
                                 key=value; NULL: none                               */
    unsigned commands;        /* CLI_BIT()s of the commands that take it               */
    bool sumo;                /* a SUMO plant option: sumo_options_set(name, value)   */
    bool file_may_set;        /* a file (#@run lines) may set it (README, "Trust")    */
    const char *help;         /* its help; '\n' begins a continuation line            */
};

/* The table, indexed by enum cli_opt. */
extern const struct cli_option cli_options[CLI_OPT_COUNT];

/* The SUMO option named name (a #@run line's key), or NULL. */
const struct cli_option *cli_sumo_option(const char *name);

/* Whether a file may set SUMO option name (cli_option.file_may_set);
 * false for a name that is no SUMO option. */
bool cli_file_may_set(const char *name);

/* A positive number of MB, the value of option opt ("--max-sweep-mb"):
 * 0, or a usage line printed on stderr and EXIT_INPUT's 2. */
int cli_parse_mb(const char *opt, const char *text, double *out);

/* ---- commands ---- */

struct cli_command_doc {
    const char *name;    /* "run"                                                   */
    const char *args;    /* its arguments in the usage line: "SCENARIO --out DIR"   */
    const char *summary; /* one line of 'cavsim --help'                            */
    const char *intro;   /* the help before the options ("" for none)               */
    const char *outro;   /* the help after them ("" for none)                       */
};

/* The commands, indexed by enum cli_command. */
extern const struct cli_command_doc cli_commands[CLI_COMMAND_COUNT];

/* The command named name, or -1. */
int cli_command_find(const char *name);

/* 'cavsim --help': the commands' summaries. */
void cli_help_main(FILE *f);

/* 'cavsim CMD --help': usage, intro, cmd's options (the SUMO ones in a
 * section of their own), outro. */
void cli_help_command(FILE *f, enum cli_command cmd);

/* ---- parsing ---- */

/* What cli_next returns besides an option (enum cli_opt, >= 0). */
#define CLI_END (-1)  /* no option left: argv[cp->optind..] are the operands     */
#define CLI_HELP (-2) /* --help: the command's help is printed on stdout          */
#define CLI_BAD (-3)  /* an unknown option or a missing value: its line printed  */

struct cli_parser {
    enum cli_command cmd;
    int argc;
    char **argv;
    struct option longopts[CLI_OPT_COUNT + 1]; /* getopt_long's, of cmd's options */
};

/* Parse argv (argv[0] the command's name) with cmd's options. */
void cli_parser_init(struct cli_parser *cp, enum cli_command cmd, int argc, char **argv);

/* The next option and its value (*value NULL for a flag); see CLI_END etc.
 * After CLI_END, the global optind indexes the first operand. */
int cli_next(struct cli_parser *cp, const char **value);

/*
 * The one line of a usage error of cmd, "cavsim: CMD: <fmt with arg> (see
 * 'cavsim CMD --help')" on stderr, arg escaped; returns the exit status 2.
 */
int cli_usage_error(enum cli_command cmd, const char *fmt, const char *arg);

#endif
