/*
 * cli_options.c - the table of the command line's options, getopt_long's
 * tables made from it, and the help of each command (see cli_options.h).
 */
#include "cli/cli_options.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "core/params.h"
#include "util/diag.h"

/* In a help text: the names of the registered controllers (the registry,
 * built-in ones and plug-ins), put in when the help is printed. */
#define CLI_HELP_CONTROLLERS "@controllers@"

#define RUN_LIKE (CLI_BIT(CLI_RUN) | CLI_BIT(CLI_COMPARE))
#define SCENARIO_CMDS (RUN_LIKE | CLI_BIT(CLI_SWEEP) | CLI_BIT(CLI_FORECAST))
#define PLANT_CMDS (SCENARIO_CMDS | CLI_BIT(CLI_CALIBRATE))
#define ALL_CMDS ((1u << CLI_COMMAND_COUNT) - 1u)

/* name, value, scenario key, commands, SUMO, a file may set it, help */
const struct cli_option cli_options[CLI_OPT_COUNT] = {
    [CLI_OPT_SEED] = {"seed", "N", "seed", SCENARIO_CMDS, false, false,
                      "seed=N: the seed of the draw, used as given (sweep: the base seed\n"
                      "of its draws)"},
    [CLI_OPT_G] = {"G", "km", "gap_km", RUN_LIKE, false, false,
                   "gap_km=km: mean spacing G of the CAVs"},
    [CLI_OPT_PP] = {"pp", "p", "p_probe", RUN_LIKE, false, false,
                    "p_probe=p: probability a CAV is a probe"},
    [CLI_OPT_PA] = {"pa", "p", "p_actuator", RUN_LIKE, false, false,
                    "p_actuator=p: probability a CAV is an actuator"},
    [CLI_OPT_OBSERVER] = {"observer", "O", "observer", SCENARIO_CMDS, false, false,
                          "observer=O: paper (default) or enkf, the ensemble Kalman filter"},
    [CLI_OPT_CONTROLLER] = {"controller", "NAME", "controller", SCENARIO_CMDS, false, false,
                            "controller=NAME: the controller that acts on the actuators, one\n"
                            "of " CLI_HELP_CONTROLLERS " (default paper;\n"
                            "docs/MODEL.md; followerstopper and pi_sat on SUMO only)"},
    [CLI_OPT_SET] = {"set", "key=value", "", SCENARIO_CMDS, false, false,
                     "any scenario key (bare name, e.g. sigma=40, or section.key); a\n"
                     "sweep's grid too (e.g. sweep.gap_km=0.5,1; sweep.noise,\n"
                     "sweep.p_loss, sweep.latency_steps, sweep.observer sweep the\n"
                     "sensing channel and add the columns noise,p_loss,latency_steps,\n"
                     "observer to the rows)"},
    [CLI_OPT_CASE] = {"case", "C", NULL, RUN_LIKE | CLI_BIT(CLI_FORECAST), false, false,
                      "one of " CONTROL_CASES_LIST "\n"
                      "(run: default none; compare: the case run beside none, default\n"
                      "the five of the paper's Table I)"},
    [CLI_OPT_PLANT] = {"plant", "P", NULL,
                       CLI_BIT(CLI_RUN) | CLI_BIT(CLI_SWEEP) | CLI_BIT(CLI_FORECAST), false, false,
                       "ctm (default) or sumo (microscopic traffic, docs/SUMO.md; a sweep\n"
                       "runs one headless SUMO per worker process)"},
    [CLI_OPT_OUT] = {"out", "PATH", NULL, PLANT_CMDS, false, false,
                     "the output (required).  run, compare: a directory, new or empty,\n"
                     "or an earlier one of the same command, replaced whole at the end\n"
                     "(any other directory is refused); sweep: the CSV, with FILE.meta\n"
                     "beside it (scenario fingerprint, seed, plant, grid, shard, command\n"
                     "line, cavsim version and commit); calibrate: the CSV"},
    [CLI_OPT_RUNS] = {"runs", "R", NULL, CLI_BIT(CLI_SWEEP) | CLI_BIT(CLI_FORECAST), false, false,
                      "draws per combination (default: the scenario's runs)"},
    [CLI_OPT_JOBS] = {"jobs", "N", NULL, CLI_BIT(CLI_SWEEP), false, false,
                      "worker processes (default: the online CPUs)"},
    [CLI_OPT_SHARD] = {"shard", "K/M", NULL, CLI_BIT(CLI_SWEEP), false, false,
                       "only jobs with index % M == K-1 (1 <= K <= M), index =\n"
                       "run * combinations + combination; the M slices are disjoint\n"
                       "and together the whole sweep.  Join them with 'cavsim merge'."},
    [CLI_OPT_QUIET] = {"quiet", NULL, NULL, CLI_BIT(CLI_SWEEP), false, false,
                       "no progress on stderr"},
    [CLI_OPT_FILL_IN] = {"fill-in", NULL, NULL, CLI_BIT(CLI_SWEEP), false, false,
                         "only complete FILE (e.g. after 'cavsim merge'): refuse, exit 2,\n"
                         "if FILE does not exist, rather than run the whole sweep"},
    [CLI_OPT_MAX_SWEEP_MB] = {"max-sweep-mb", "MB", NULL, CLI_BIT(CLI_SWEEP), false, false,
                              "refuse, exit 2, a sweep whose rows would be estimated at more\n"
                              "than MB on disk (~180 bytes a row), or its memory before the\n"
                              "first job (4 bytes a job, FILE read whole) at more (default\n"
                              "4096; only the command line can raise it; the estimate is on\n"
                              "the first progress line)"},
    [CLI_OPT_STOP_AFTER_JOBS] = {"stop-after-jobs", "N", NULL, CLI_BIT(CLI_SWEEP), false, false,
                                 "for testing: write N jobs and half of the next, then die"},
    [CLI_OPT_CSV] = {"csv", NULL, NULL, CLI_BIT(CLI_SUMMARIZE), false, false,
                     "machine-readable: plant,G_km,p_p,p_a,case,runs,median_delay_ratio,\n"
                     "reduction_pct,median_messages,paper_reduction_pct (empty where the\n"
                     "paper gives no number),median_removable_ratio,removable_runs (rows\n"
                     "with a removable ratio),median_fuel_ratio,median_co2_ratio,delay_runs\n"
                     "(rows with a delay ratio),worse_share,worst_run,worst_seed,\n"
                     "worst_excess_veh_h,excess_bad_veh_h,tail_runs (draws with a none\n"
                     "row; empty where there is none); a channel sweep's noise,p_loss,\n"
                     "latency_steps,observer,median_rmse come last.  Then the 95 % bootstrap\n"
                     "intervals of the medians: median_delay_ratio_lo,_hi,\n"
                     "median_removable_ratio_lo,_hi, median_messages_lo,_hi,\n"
                     "median_fuel_ratio_lo,_hi, median_co2_ratio_lo,_hi (after tail_runs),\n"
                     "median_rmse_lo,_hi (after median_rmse).  With --against:\n"
                     "plant,G_km,p_p,p_a,case,against,delay_pairs,median_delay_ratio_diff,\n"
                     "_lo,_hi,removable_pairs,median_removable_ratio_diff,_lo,_hi,tts_pairs,\n"
                     "median_tts_diff_veh_h,median_tts_diff_lo_veh_h,_hi_veh_h,beaten_share,\n"
                     "wilcoxon_n,wilcoxon_v,wilcoxon_p,wilcoxon_method (exact or normal);\n"
                     "a channel sweep's noise,p_loss,latency_steps,observer last; a sweep\n"
                     "over controllers ends either CSV with its controller"},
    [CLI_OPT_AGAINST] =
        {"against", "X", NULL, CLI_BIT(CLI_SUMMARIZE), false, false,
         "a case (none, predefined, adaptive, all, full): instead of the\n"
         "medians, every other case C paired with X draw by draw (same\n"
         "plant, G, p_p, p_a, channel point, controller, run); or a\n"
         "controller (a sweep over sweep.controller): every other controller's\n"
         "case C paired with X's case C (none left out): the median of C - X of the\n"
         "delay ratio, the removable ratio and TTS (veh h) with 95 %\n"
         "bootstrap intervals, the share of draws where C's TTS is below\n"
         "X's by more than 0.01 veh h (X beaten), and the two-sided Wilcoxon\n"
         "signed-rank p of the TTS differences"},
    [CLI_OPT_KEYS] = {"keys", NULL, NULL, RUN_LIKE, false, false,
                      "list every scenario key with default, range and meaning"},
    [CLI_OPT_HELP] = {"help", NULL, NULL, ALL_CMDS, false, false, "this help"},
    /* SUMO (docs/SUMO.md).  A file may set SUMO's numbers and its own output
     * files (under DIR/sumo/ like the run's); not what starts a program (the
     * backend traci, gui, sumo-binary), opens a connection (sumo-connect),
     * or names a path (sumo-net may be a FIFO or another user's file, the
     * vtypes file's detectors write anywhere, sumo-args holds any SUMO
     * option, screenshots a directory): only the command line gives those. */
    [CLI_OPT_SUMO_BACKEND] = {"sumo-backend", "B", NULL, PLANT_CMDS, true, false,
                              "libsumo (default: SUMO inside this process) or traci"},
    [CLI_OPT_SUMO_CONNECT] = {"sumo-connect", "H:P", NULL, PLANT_CMDS, true, false,
                              "traci: connect to a running sumo/sumo-gui (--remote-port P)"},
    [CLI_OPT_GUI] = {"gui", NULL, NULL, PLANT_CMDS, true, false,
                     "traci: start sumo-gui instead of sumo, to watch the run"},
    [CLI_OPT_SUMO_NET] = {"sumo-net", "FILE", NULL, PLANT_CMDS, true, false,
                          "network (default build/sumo/freeway.net.xml)"},
    [CLI_OPT_SUMO_NET_DIR] = {"sumo-net-dir", "DIR", NULL, PLANT_CMDS, true, false,
                              "where the default network is (DIR/freeway.net.xml;\n"
                              "default build/sumo): an install's share/cavsim/sumo"},
    [CLI_OPT_SUMO_VTYPES] = {"sumo-vtypes", "FILE", NULL, PLANT_CMDS, true, false,
                             "vehicle types (default vtypes.add.xml beside the network)"},
    [CLI_OPT_SUMO_BINARY] = {"sumo-binary", "PATH", NULL, PLANT_CMDS, true, false,
                             "traci: the sumo program to start"},
    [CLI_OPT_SUMO_STEP] = {"sumo-step", "S", NULL, PLANT_CMDS, true, true,
                           "SUMO step length, s (T must be a multiple of it)"},
    [CLI_OPT_SUMO_DEPART_SPEED] = {"sumo-depart-speed", "S", NULL, PLANT_CMDS, true, true,
                                   "departSpeed of arrivals (max, avg, desired)"},
    [CLI_OPT_SUMO_ARGS] = {"sumo-args", "'...'", NULL, PLANT_CMDS, true, false,
                           "further SUMO options"},
    [CLI_OPT_SUMO_GATE_SPEED] = {"sumo-gate-speed", "V", NULL, PLANT_CMDS, true, true,
                                 "m/s of the closed gate during a wave (0: passes W(P-rho_c))"},
    [CLI_OPT_SUMO_OUTPUT] = {"sumo-output", "LIST", NULL, PLANT_CMDS, true, true,
                             "SUMO's own files of every run, a list of fcd, tripinfo,\n"
                             "emissions, edgedata, summary (docs/SUMO.md): run and compare\n"
                             "DIR/sumo/<case>/ (and none/, nowaves/ of the reference runs),\n"
                             "sweep FILE.sumo/G<G>_pp<p_p>_pa<p_a>_run<r>/<case>/"},
    [CLI_OPT_SCREENSHOTS] = {"screenshots", "D[:S]", NULL, PLANT_CMDS, true, false,
                             "sumo-gui frames every S plant seconds (default 60) into\n"
                             "D/<case>/frame_<t_s>.png (implies --gui)"},
};

const struct cli_option *cli_sumo_option(const char *name)
{
    for (int i = 0; i < CLI_OPT_COUNT; i++)
        if (cli_options[i].sumo && strcmp(cli_options[i].name, name) == 0)
            return &cli_options[i];
    return NULL;
}

bool cli_file_may_set(const char *name)
{
    const struct cli_option *o = cli_sumo_option(name);
    return o && o->file_may_set;
}

/* ---- parsing ---- */

/* getopt_long's val of option i: above every character. */
#define OPT_VAL_BASE 256

void cli_parser_init(struct cli_parser *cp, enum cli_command cmd, int argc, char **argv)
{
    cp->cmd = cmd;
    cp->argc = argc;
    cp->argv = argv;
    int n = 0;
    for (int i = 0; i < CLI_OPT_COUNT; i++)
        if (cli_options[i].commands & CLI_BIT(cmd))
            cp->longopts[n++] = (struct option){
                cli_options[i].name, cli_options[i].value ? required_argument : no_argument, NULL,
                OPT_VAL_BASE + i};
    cp->longopts[n] = (struct option){NULL, 0, NULL, 0};
    optind = 1;
}

int cli_next(struct cli_parser *cp, const char **value)
{
    int c = getopt_long(cp->argc, cp->argv, "", cp->longopts, NULL);
    *value = optarg;
    if (c == -1)
        return CLI_END;
    if (c < OPT_VAL_BASE || c >= OPT_VAL_BASE + CLI_OPT_COUNT) { /* '?' or ':' */
        cli_usage_error(cp->cmd, "bad option or missing value: %s", cp->argv[optind - 1]);
        return CLI_BAD;
    }
    if (c - OPT_VAL_BASE == CLI_OPT_HELP) {
        cli_help_command(stdout, cp->cmd);
        return CLI_HELP;
    }
    return c - OPT_VAL_BASE;
}

int cli_usage_error(enum cli_command cmd, const char *fmt, const char *arg)
{
    char safe[512];
    diag_escape(safe, sizeof safe, arg); /* a typed argument is echoed, escaped */
    const char *name = cli_commands[cmd].name;
    fprintf(stderr, "cavsim: %s: ", name);
    fprintf(stderr, fmt, safe);
    fprintf(stderr, " (see 'cavsim %s --help')\n", name);
    return 2;
}

/* ---- help ---- */

#define HELP_COLUMN 24 /* where an option's help begins */

/* o's help with CLI_HELP_CONTROLLERS replaced by the registered names. */
static const char *help_text(const struct cli_option *o, char *buf, size_t size)
{
    const char *at = strstr(o->help, CLI_HELP_CONTROLLERS);
    if (!at)
        return o->help;
    char names[512];
    controller_names(names, sizeof names);
    snprintf(buf, size, "%.*s%s%s", (int)(at - o->help), o->help, names,
             at + strlen(CLI_HELP_CONTROLLERS));
    return buf;
}

/* "  --name VALUE   help", continuation lines under the help. */
static void help_option(FILE *f, const struct cli_option *o)
{
    char head[64], text[2048];
    snprintf(head, sizeof head, "--%s%s%s", o->name, o->value ? " " : "", o->value ? o->value : "");
    int used = fprintf(f, "  %s", head);
    fprintf(f, "%*s", used < HELP_COLUMN - 1 ? HELP_COLUMN - used : 1, "");
    for (const char *p = help_text(o, text, sizeof text); *p; p++) {
        fputc(*p, f);
        if (*p == '\n')
            fprintf(f, "%*s", HELP_COLUMN, "");
    }
    fputc('\n', f);
}

/* cmd's options with o->sumo == sumo, in the table's order; how many. */
static int help_options(FILE *f, enum cli_command cmd, bool sumo)
{
    int n = 0;
    for (int i = 0; i < CLI_OPT_COUNT; i++)
        if ((cli_options[i].commands & CLI_BIT(cmd)) && cli_options[i].sumo == sumo) {
            help_option(f, &cli_options[i]);
            n++;
        }
    return n;
}

void cli_help_command(FILE *f, enum cli_command cmd)
{
    const struct cli_command_doc *c = &cli_commands[cmd];
    fprintf(f, "usage: cavsim %s %s [options]\n\n%s", c->name, c->args, c->intro);
    fputs("options:\n", f);
    help_options(f, cmd, false);
    if (cli_options[CLI_OPT_SUMO_BACKEND].commands & CLI_BIT(cmd)) {
        fputs("\nSUMO plant options (any of them implies --plant sumo; docs/SUMO.md):\n", f);
        help_options(f, cmd, true);
        fputs("The SUMO network follows road_km (built once with netconvert beside the default\n"
              "network); with --sumo-net its segment 'main' must be road_km long.  SUMO runs\n"
              "report fuel and CO2 on the segment (fuel_kg, co2_kg, fuel_ratio, co2_ratio).\n",
              f);
    }
    if (c->outro[0])
        fprintf(f, "\n%s", c->outro);
}

int cli_command_find(const char *name)
{
    for (int i = 0; i < CLI_COMMAND_COUNT; i++)
        if (strcmp(cli_commands[i].name, name) == 0)
            return i;
    return -1;
}

void cli_help_main(FILE *f)
{
    fputs("usage: cavsim COMMAND [options]\n"
          "\n"
          "Simulates the paper's freeway segment (extended CTM) with stop-and-go waves and\n"
          "connected automated vehicles (CAVs) that sense traffic and act as moving\n"
          "bottlenecks, under the five cases of Table I.\n"
          "\n"
          "commands:\n",
          f);
    for (int i = 0; i < CLI_COMMAND_COUNT; i++) {
        char head[64];
        snprintf(head, sizeof head, "%s %s", cli_commands[i].name, cli_commands[i].args);
        fprintf(f, "  %-33s%s\n", head, cli_commands[i].summary);
    }
    fprintf(f, "  %-33s%s\n", "--version", "the version and git commit of this build");
    fprintf(f, "  %-33s%s\n", "--plugin FILE.so COMMAND ...",
            "first load a controller plug-in (include/cavsim.h)");
    fputs("\n"
          "'cavsim COMMAND --help' describes each command, its options and its output\n"
          "columns; 'cavsim run --keys' lists every scenario key.\n"
          "Exit status: 0 ok, 2 bad input, 1 runtime failure, 128+N killed by signal N.\n",
          f);
}

int cli_parse_mb(const char *opt, const char *text, double *out)
{
    char *end;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(v) || !(v > 0.0)) {
        fprintf(stderr, "cavsim: sweep: %s: expected a positive number of MB, got '%s'\n", opt,
                text);
        return 2;
    }
    *out = v;
    return 0;
}
