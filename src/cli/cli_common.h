/*
 * cli_common.h - what the commands of the command line share: the exit
 * status of an error code and its one printed line, the overrides typed
 * (--set, --seed) and how a scenario is loaded with them, the options of
 * run and compare, and the end of a command that writes a run directory.
 * Each command is one cmd_*.c with its entry point declared here; main()
 * and the dispatch are cavsim.c's.
 *
 * Exit status: 0 success; 2 bad input (usage, scenario, override, a
 * conflicting sweep file); 1 runtime failure (I/O, plant, memory);
 * 128 + signal when a run, compare or sweep is interrupted.
 */
#ifndef CAVSIM_CLI_COMMON_H
#define CAVSIM_CLI_COMMON_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "util/diag.h"
#include "control/controller.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "cli/cli_options.h"
#include "cli/cli_plant.h"

#define EXIT_INPUT 2
#define EXIT_RUNTIME 1

/* The exit status of error code rc (0, EXIT_INPUT or EXIT_RUNTIME). */
int cli_exit_code(int rc);

/* Print d as the one line "cavsim: file:line: field: reason"; rc's exit status. */
int cli_fail(int rc, const struct diag *d);

/* The failure's line; the exit status 128 + N if signal N stopped the command. */
int cli_fail_or_signal(int rc, const struct diag *d);

/* An override collected from the command line, applied after loading. */
struct override_list {
    int n;
    char **kv; /* [argc], "key=value" strings (owned) */
};

/* "key=value" (or value alone, key NULL) appended to ol; CAV_OK or CAV_ENOMEM. */
int override_add(struct override_list *ol, const char *key, const char *value);
void override_free(struct override_list *ol);

/* Load path into s, apply ol's overrides, check the trust rule. */
int cli_load_with_overrides(struct scenario *s, const char *path, const struct override_list *ol,
                            struct diag *d);

/*
 * An option that sets a scenario key (--seed N: seed=N; --set key=value)
 * goes into ol, a SUMO option into pc (either may be NULL for a command
 * without them).  Returns true if o was one of them, with *rc its result.
 */
bool cli_shared_option(enum cli_opt id, const char *value, struct override_list *ol,
                       struct plant_choice *pc, int *rc, struct diag *d);

/* The whole command line, for a sweep's or merge's sidecar. */
void cli_join_argv(char *buf, size_t size, int argc, char **argv);

/* The options of run and compare. */
struct run_args {
    struct override_list ol;
    const char *out_dir;
    enum control_case cc;
    bool all_cases; /* compare: --case all (the default) */
    bool case_seen; /* --case given                        */
    struct plant_choice plant;
};

/* Parse the options of run or compare into a; -1 to go on, else an exit status. */
int cli_parse_run_args(enum cli_command cmd, int argc, char **argv, struct run_args *a);

/* The temporaries of other commands that run_out_begin left beside DIR: a
 * note each (not an error: the command goes on). */
void cli_note_stale(const struct run_out *ro);

/* Swap a finished command's directory in, or (rc an error, or a signal
 * noted) drop what it wrote; rc or the error of the swap. */
int cli_run_out_end(struct run_out *ro, int rc, struct diag *d);

/* The line a run-like command prints of each run (run, compare): its
 * values, as the result columns name them (v: tts_veh_h, tts_min_veh_h,
 * tts_unc_veh_h, tts_free_veh_h, delay_ratio, removable_ratio, messages,
 * fuel_kg, fuel_ratio, co2_kg; NaN: empty). */
#define CLI_RUN_LINE_VALUES 10
struct cli_run_line {
    const char *scenario, *plant, *case_name, *seed;
    double v[CLI_RUN_LINE_VALUES];
};

/* The one run line into buf: "SCENARIO PLANT case=C seed=S: tts ... -> DIR\n". */
void cli_run_line_format(char *buf, size_t size, const struct cli_run_line *l, const char *dir);

/* The same on f, flushed. */
void cli_run_line_print(FILE *f, const struct cli_run_line *l, const char *dir);

/* The commands (cmd_*.c); each sees argv[0] = its name, prog the program's,
 * and returns the exit status with its line printed. */
int cmd_run(const char *prog, int argc, char **argv);
int cmd_sweep(const char *prog, int argc, char **argv);
int cmd_summarize(const char *prog, int argc, char **argv);
int cmd_merge(const char *prog, int argc, char **argv);
int cmd_compare(const char *prog, int argc, char **argv);
int cmd_calibrate(const char *prog, int argc, char **argv);
int cmd_forecast(const char *prog, int argc, char **argv); /* cmd_forecast.c */

#endif
