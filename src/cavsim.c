/*
 * cavsim.c - the command-line program: main() and the subcommands run,
 * sweep, summarize and merge.  It uses only the library's public headers;
 * every diagnostic from below is printed here, as one line
 * "cavsim: file:line: field: reason".
 *
 * Exit status: 0 success; 2 bad input (usage, scenario, override, a
 * conflicting sweep file); 1 runtime failure (I/O, plant, memory);
 * 128 + signal when a sweep is interrupted.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "diag.h"
#include "draw.h"
#include "experiment.h"
#include "params.h"
#include "calibrate.h"
#include "cli_stop.h"
#include "plant_sumo.h"
#include "run_output.h"
#include "safefile.h"
#include "scenario.h"
#include "summarize.h"
#include "sweep.h"
#include "version.h"

#define EXIT_INPUT 2
#define EXIT_RUNTIME 1

static int exit_code_of(int rc)
{
    switch (rc) {
    case CAV_OK: return 0;
    case CAV_EPARSE:
    case CAV_EINVAL:
    case CAV_ECONFLICT: return EXIT_INPUT;
    default: return EXIT_RUNTIME;
    }
}

static int fail(int rc, const struct diag *d)
{
    char buf[1200];
    diag_format(d, buf, sizeof buf);
    fprintf(stderr, "cavsim: %s\n", buf);
    return exit_code_of(rc);
}

static int usage_error(const char *cmd, const char *fmt, const char *arg)
{
    char safe[512];
    diag_escape(safe, sizeof safe, arg); /* a typed argument is echoed, escaped */
    fprintf(stderr, "cavsim: %s: ", cmd);
    fprintf(stderr, fmt, safe);
    fprintf(stderr, " (see 'cavsim %s --help')\n", cmd);
    return EXIT_INPUT;
}

/*
 * The plant of a command: its name and, for SUMO, its options.  The SUMO
 * factory starts nothing when made; sweep workers open it after the fork,
 * so one SUMO runs per worker process.
 */
struct plant_choice {
    const char *name;      /* "ctm" (default) or "sumo"            */
    bool sumo_option_seen; /* a --sumo-* or --gui option was given */
    struct sumo_options sumo;
    struct plant_factory sumo_factory;
    bool sumo_factory_made;
    /* the SUMO options applied to sumo, in order (for params.ini); the
     * strings belong to argv or to a run_record that outlives pc */
    int n_opts;
    const char *opt_key[RUN_RECORD_OPTS_MAX];
    const char *opt_val[RUN_RECORD_OPTS_MAX];
};

static void plant_choice_init(struct plant_choice *pc)
{
    memset(pc, 0, sizeof *pc);
    sumo_options_default(&pc->sumo);
}

/* Open the factory of plant `name` ("ctm" or "sumo", the latter with pc's options). */
static int plant_open(struct plant_choice *pc, const char *name, const struct plant_factory **pf,
                      struct diag *d)
{
    if (strcmp(name, "ctm") == 0) {
        *pf = &plant_ctm_factory;
        return CAV_OK;
    }
    if (strcmp(name, "sumo") == 0) {
        int rc = plant_sumo_factory_init(&pc->sumo_factory, &pc->sumo, d);
        if (rc != CAV_OK)
            return rc;
        pc->sumo_factory_made = true;
        *pf = &pc->sumo_factory;
        return CAV_OK;
    }
    return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "unknown plant '%s' (ctm or sumo)", name);
}

/* The plant the command line asks for: --plant, else sumo if a SUMO option was given. */
static int plant_choose(struct plant_choice *pc, const struct plant_factory **pf, struct diag *d)
{
    const char *name = pc->name ? pc->name : pc->sumo_option_seen ? "sumo" : "ctm";
    if (strcmp(name, "ctm") == 0 && pc->sumo_option_seen)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "SUMO options given with --plant ctm");
    return plant_open(pc, name, pf, d);
}

static void plant_choice_release(struct plant_choice *pc)
{
    if (pc->sumo_factory_made)
        plant_sumo_factory_release(&pc->sumo_factory);
    pc->sumo_factory_made = false;
}

/* The SUMO options every plant-using command takes (sumo_options_set keys). */
#define SUMO_OPTION_BASE 512
static const char *const sumo_option_names[] = {
    "sumo-backend", "sumo-net",    "sumo-vtypes",       "sumo-binary", "sumo-connect",
    "gui",          "sumo-step",   "sumo-depart-speed", "sumo-args",   "sumo-gate-speed",
    "sumo-output",  "screenshots",
};
#define N_SUMO_OPTIONS ((int)(sizeof sumo_option_names / sizeof sumo_option_names[0]))

#define SUMO_LONG_OPTIONS                                                                          \
    {"sumo-backend", required_argument, NULL, SUMO_OPTION_BASE + 0},                               \
        {"sumo-net", required_argument, NULL, SUMO_OPTION_BASE + 1},                               \
        {"sumo-vtypes", required_argument, NULL, SUMO_OPTION_BASE + 2},                            \
        {"sumo-binary", required_argument, NULL, SUMO_OPTION_BASE + 3},                            \
        {"sumo-connect", required_argument, NULL, SUMO_OPTION_BASE + 4},                           \
        {"gui", no_argument, NULL, SUMO_OPTION_BASE + 5},                                          \
        {"sumo-step", required_argument, NULL, SUMO_OPTION_BASE + 6},                              \
        {"sumo-depart-speed", required_argument, NULL, SUMO_OPTION_BASE + 7},                      \
        {"sumo-args", required_argument, NULL, SUMO_OPTION_BASE + 8},                              \
        {"sumo-gate-speed", required_argument, NULL, SUMO_OPTION_BASE + 9},                        \
        {"sumo-output", required_argument, NULL, SUMO_OPTION_BASE + 10},                           \
    {                                                                                              \
        "screenshots", required_argument, NULL, SUMO_OPTION_BASE + 11                              \
    }

#define SUMO_HELP                                                                                  \
    "SUMO plant options (any of them implies --plant sumo; docs/SUMO.md):\n"                       \
    "  --sumo-backend B     libsumo (default: SUMO inside this process) or traci\n"                \
    "  --sumo-connect H:P   traci: connect to a running sumo/sumo-gui (--remote-port P)\n"         \
    "  --gui                traci: start sumo-gui instead of sumo, to watch the run\n"             \
    "  --sumo-net FILE      network (default build/sumo/freeway.net.xml)\n"                        \
    "  --sumo-vtypes FILE   vehicle types (default vtypes.add.xml beside the network)\n"           \
    "  --sumo-binary PATH   traci: the sumo program to start\n"                                    \
    "  --sumo-step S        SUMO step length, s (T must be a multiple of it)\n"                    \
    "  --sumo-depart-speed  departSpeed of arrivals (max, avg, desired)\n"                         \
    "  --sumo-args '...'    further SUMO options\n"                                                \
    "  --sumo-gate-speed V  m/s of the closed gate during a wave (0: passes W(P-rho_c))\n"         \
    "  --sumo-output LIST   SUMO's own files of every run, a list of fcd, tripinfo,\n"             \
    "                       emissions, edgedata, summary (docs/SUMO.md): run and compare\n"        \
    "                       DIR/sumo/<case>/ (and none/, nowaves/ of the reference runs),\n"       \
    "                       sweep FILE.sumo/G<G>_pp<p_p>_pa<p_a>_run<r>/<case>/\n"                 \
    "  --screenshots D[:S]  sumo-gui frames every S plant seconds (default 60) into\n"             \
    "                       D/<case>/frame_<t_s>.png (implies --gui)\n"                            \
    "The SUMO network follows road_km (built once with netconvert beside the default\n"            \
    "network); with --sumo-net its segment 'main' must be road_km long.  SUMO runs\n"              \
    "report fuel and CO2 on the segment (fuel_kg, co2_kg, fuel_ratio, co2_ratio).\n"

/* true if c was a SUMO option (then *rc says whether it was valid). */
static bool sumo_option(int c, struct plant_choice *pc, int *rc, struct diag *d)
{
    if (c < SUMO_OPTION_BASE || c >= SUMO_OPTION_BASE + N_SUMO_OPTIONS)
        return false;
    pc->sumo_option_seen = true;
    const char *key = sumo_option_names[c - SUMO_OPTION_BASE];
    const char *value = optarg ? optarg : "1"; /* --gui */
    if (pc->n_opts >= RUN_RECORD_OPTS_MAX) {
        *rc =
            diag_set(d, CAV_EINVAL, NULL, 0, key, "more than %d SUMO options", RUN_RECORD_OPTS_MAX);
        return true;
    }
    pc->opt_key[pc->n_opts] = key;
    pc->opt_val[pc->n_opts++] = value;
    *rc = sumo_options_set(&pc->sumo, key, value, d);
    return true;
}

/*
 * Trust (README, "Trust"): what a file (a params.ini's #@run lines, or a
 * scenario's) may set.  A file may choose the case, the plant and the
 * SUMO plant's numbers: sumo-step, sumo-depart-speed, sumo-gate-speed, and
 * sumo-output (SUMO's own files, written under DIR/sumo/ like every other
 * file of the run).  It may not choose what starts a program, opens a
 * connection or names a path, which only the command line gives:
 *   sumo-backend  traci starts the sumo program and listens on a port;
 *   gui           starts sumo-gui (a window, a port);
 *   sumo-binary   the program to start;
 *   sumo-connect  a host to take traffic from and send commands to;
 *   sumo-args     SUMO options, which write files, load files, open ports;
 *   sumo-net      a path SUMO reads (resolved from the reader's directory;
 *                 may be a FIFO, a device, another user's file);
 *   sumo-vtypes   an additional file, whose detectors write files anywhere;
 *   screenshots   frames into any directory.
 */
static bool file_may_set(const char *key)
{
    static const char *const allowed[] = {"sumo-step", "sumo-depart-speed", "sumo-gate-speed",
                                          "sumo-output", NULL};
    for (int i = 0; allowed[i]; i++)
        if (strcmp(allowed[i], key) == 0)
            return true;
    return false;
}

/* Whether the command line gave SUMO option key (pc's first n_typed options). */
static bool typed_option(const struct plant_choice *pc, int n_typed, const char *key)
{
    for (int i = 0; i < n_typed; i++)
        if (strcmp(pc->opt_key[i], key) == 0)
            return true;
    return false;
}

/* The #@run options of a file that were not applied: indices into rec. */
struct refused {
    int n;
    int i[RUN_RECORD_OPTS_MAX];
};

/*
 * Take what rec (the #@run lines of a params.ini) says of the plant into
 * pc, under what the command line gave: the recorded plant unless --plant
 * or a SUMO option was typed, and, when the plant is the recorded SUMO,
 * the recorded SUMO options first and the typed ones over them.  A
 * recorded option a file may not set is never applied: the command line's
 * own value stands in for it, or, if none was typed, it goes into *rf.
 */
static int plant_choice_take_record(struct plant_choice *pc, const struct run_record *rec,
                                    struct refused *rf, struct diag *d)
{
    rf->n = 0;
    if (!rec->plant[0])
        return CAV_OK;
    if (!pc->name && !pc->sumo_option_seen)
        pc->name = rec->plant;
    const char *name = pc->name ? pc->name : "sumo";
    if (strcmp(name, "sumo") != 0 || strcmp(rec->plant, "sumo") != 0)
        return CAV_OK;
    int n_typed = pc->n_opts, n_file = 0;
    const char *key[RUN_RECORD_OPTS_MAX], *val[RUN_RECORD_OPTS_MAX];
    for (int i = 0; i < rec->n_opts; i++) {
        if (file_may_set(rec->opt_key[i])) {
            key[n_file] = rec->opt_key[i];
            val[n_file++] = rec->opt_val[i];
        } else if (!typed_option(pc, n_typed, rec->opt_key[i]) &&
                   !(strcmp(rec->opt_key[i], "gui") == 0 && strcmp(rec->opt_val[i], "0") == 0)) {
            rf->i[rf->n++] = i;
        }
    }
    if (n_typed + n_file > RUN_RECORD_OPTS_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "more than %d SUMO options",
                        RUN_RECORD_OPTS_MAX);
    memmove(pc->opt_key + n_file, pc->opt_key, (size_t)n_typed * sizeof pc->opt_key[0]);
    memmove(pc->opt_val + n_file, pc->opt_val, (size_t)n_typed * sizeof pc->opt_val[0]);
    for (int i = 0; i < n_file; i++) {
        pc->opt_key[i] = key[i];
        pc->opt_val[i] = val[i];
    }
    pc->n_opts += n_file;
    sumo_options_default(&pc->sumo);
    for (int i = 0; i < pc->n_opts; i++) {
        int rc = sumo_options_set(&pc->sumo, pc->opt_key[i], pc->opt_val[i], d);
        if (rc != CAV_OK)
            return rc;
    }
    return CAV_OK;
}

/* w as one shell word (single-quoted unless plain), control characters escaped. */
static void print_shell_word(FILE *f, const char *w)
{
    char safe[4 * RUN_RECORD_VALUE_MAX + 8];
    diag_escape(safe, sizeof safe, w);
    static const char plain[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
                                "_./:=,+-@%";
    fputc(' ', f);
    if (safe[0] && strspn(safe, plain) == strlen(safe)) {
        fputs(safe, f);
        return;
    }
    fputc('\'', f);
    for (const char *p = safe; *p; p++)
        if (*p == '\'')
            fputs("'\\''", f);
        else
            fputc(*p, f);
    fputc('\'', f);
}

/*
 * The refusal of a file's options (rf, from path): one line per option
 * naming the file, its line and the option, then the command line that
 * redoes the run with them typed.  Returns EXIT_INPUT.
 */
static int refuse_file_options(const char *prog, int argc, char **argv, const char *path,
                               const struct run_record *rec, const struct refused *rf)
{
    char file[512];
    diag_escape(file, sizeof file, path);
    for (int k = 0; k < rf->n; k++) {
        int i = rf->i[k];
        fprintf(stderr,
                "cavsim: %s:%ld: %s: not applied: a file may not start a program, open a "
                "connection or name a path; only the command line can (README, Trust)\n",
                file, rec->opt_line[i], rec->opt_key[i]);
    }
    fprintf(stderr, "cavsim: %s: to redo this run, check those values and type:", file);
    print_shell_word(stderr, prog);
    for (int k = 0; k < argc; k++) /* argv[0] is the command's name */
        print_shell_word(stderr, argv[k]);
    for (int k = 0; k < rf->n; k++) {
        int i = rf->i[k];
        char opt[40];
        snprintf(opt, sizeof opt, "--%s", rec->opt_key[i]);
        print_shell_word(stderr, opt);
        if (strcmp(rec->opt_key[i], "gui") != 0)
            print_shell_word(stderr, rec->opt_val[i]);
    }
    fputc('\n', stderr);
    return EXIT_INPUT;
}

/* SUMO's own outputs of a run-like command go under DIR/sumo. */
static int plant_choice_output_root(struct plant_choice *pc, const char *dir, struct diag *d)
{
    size_t size = sizeof pc->sumo.output_root;
    int n = snprintf(pc->sumo.output_root, size, "%s/sumo", dir);
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EINVAL, dir, 0, "sumo-output", "path too long");
    return CAV_OK;
}

/* The record of a run of case cc on plant pf_name with pc's SUMO options. */
static void run_record_make(struct run_record *rec, enum control_case cc, const char *pf_name,
                            const struct plant_choice *pc)
{
    memset(rec, 0, sizeof *rec);
    snprintf(rec->case_name, sizeof rec->case_name, "%s", control_case_name(cc));
    snprintf(rec->plant, sizeof rec->plant, "%s", pf_name);
    if (strcmp(pf_name, "sumo") != 0)
        return;
    for (int i = 0; i < pc->n_opts; i++) {
        snprintf(rec->opt_key[i], sizeof rec->opt_key[i], "%s", pc->opt_key[i]);
        snprintf(rec->opt_val[i], sizeof rec->opt_val[i], "%s", pc->opt_val[i]);
    }
    rec->n_opts = pc->n_opts;
}

/* The whole command line, for the sweep's sidecar. */
static void join_argv(char *buf, size_t size, int argc, char **argv)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < argc && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? " " : "", argv[i]);
}

/* ---- help ---------------------------------------------------------------------- */

static void help_main(FILE *f)
{
    fputs("usage: cavsim COMMAND [options]\n"
          "\n"
          "Simulates the paper's freeway segment (extended CTM) with stop-and-go waves and\n"
          "connected automated vehicles (CAVs) that sense traffic and act as moving\n"
          "bottlenecks, under the five cases of Table I.\n"
          "\n"
          "commands:\n"
          "  run SCENARIO --out DIR        one run of one case, every per-step table\n"
          "  sweep SCENARIO --out FILE     the [sweep] grid x runs x cases, resumable\n"
          "  summarize FILE [--csv]        median delay and removable ratios of a sweep file\n"
          "  merge OUT IN1 IN2 ...         join the --shard files of one sweep\n"
          "  compare SCENARIO --out DIR    one draw on the CTM and on SUMO, every case\n"
          "  calibrate [SCENARIO] --out F  measure SUMO's traffic against the CTM\n"
          "  --version                     the version and git commit of this build\n"
          "\n"
          "'cavsim COMMAND --help' describes each command, its options and its output\n"
          "columns; 'cavsim run --keys' lists every scenario key.\n"
          "Exit status: 0 ok, 2 bad input, 1 runtime failure, 128+N killed by signal N.\n",
          f);
}

static void help_run(FILE *f)
{
    fputs("usage: cavsim run SCENARIO [--seed N] [--G km] [--pp p] [--pa p]\n"
          "                  [--case none|predefined|adaptive|all|full] [--set key=value]...\n"
          "                  [--plant ctm|sumo] [SUMO options] --out DIR\n"
          "\n"
          "Simulates SCENARIO (an INI file, e.g. scenarios/paper.ini) once, with the draw of\n"
          "the scenario's seed, under one case; for a controlled case it also runs case none\n"
          "on the same draw (no output) for the delay ratio, and for every case the same\n"
          "draw with its waves removed (case none, no output) for the removable ratio.\n"
          "\n"
          "options (applied to the scenario in command-line order, checked like the file):\n"
          "  --seed N         seed=N: the seed of this run's draw (used as given)\n"
          "  --G km           gap_km=km: mean spacing G of the CAVs\n"
          "  --pp p           p_probe=p: probability a CAV is a probe\n"
          "  --pa p           p_actuator=p: probability a CAV is an actuator\n"
          "  --observer O     observer=O: paper (default) or enkf, the ensemble Kalman filter\n"
          "  --set key=value  any scenario key (bare name, e.g. sigma=40, or section.key)\n"
          "  --case C         none (default), predefined, adaptive, all or full\n"
          "  --plant P        ctm (default) or sumo (microscopic traffic, docs/SUMO.md)\n"
          "  --out DIR        output directory (required): new or empty, or the directory\n"
          "                   of an earlier run, which is replaced whole at the end; any\n"
          "                   other directory is refused\n"
          "  --keys           list every scenario key with default, range and meaning\n"
          "\n",
          f);
    fputs(SUMO_HELP, f);
    fputs("\n"
          "files in DIR:\n"
          "  density.csv   t_s,cell,rho_veh_per_km: true density of every cell at every step\n"
          "                (t_s time s, cell 0-based from upstream, density veh/km both lanes)\n"
          "  estimate.csv  t_s,cell,rho_hat: the observer's reconstruction, veh/km\n"
          "  cavs.csv      t_s,id,type,y_km,v_kmh,u_kmh,sensing: every CAV on the road; id its\n"
          "                index in the draw, type inactive|probe|actuator, y_km position,\n"
          "                v_kmh speed, u_kmh commanded speed (>= V: not controlled),\n"
          "                sensing 1 if it reported this step\n"
          "  waves.csv     t_s,wave,tail_cell,head_cell,head_km,rho_c,source: stop-and-go waves;\n"
          "                source plant (truth) or tracker (estimate); head_km the head z,\n"
          "                rho_c jam density veh/km\n"
          "  params.ini    every resolved parameter and the seed: 'cavsim run DIR/params.ini'\n"
          "                redoes the run exactly; an option that starts a program, opens a\n"
          "                connection or names a path is not taken from a file (README,\n"
          "                Trust): it prints the command line to type instead (exit 2)\n"
          "  summary.csv   one row: scenario,plant,case,seed,G_km,p_p,p_a,overrides (key=value;..\n"
          "                as applied), tts_veh_h (total time spent, segment + queue, veh h),\n"
          "                tts_min_veh_h (q0/V*l*t_sim), tts_unc_veh_h (TTS of case none, same\n"
          "                draw), delay_ratio ((tts-tts_min)/(tts_unc-tts_min); 1 for none),\n"
          "                tts_free_veh_h (TTS of case none on the same draw without its waves:\n"
          "                same inflow, humans and CAVs), removable_ratio ((tts-tts_free)/\n"
          "                (tts_unc-tts_free): the share of the waves' cost left; 1 for none;\n"
          "                empty when tts_unc-tts_free < 1 veh h, nothing to remove),\n"
          "                messages (sensing reports: sensing CAVs x steps; full: cells x steps),\n"
          "                rmse (of rho_hat against rho, veh/km), veh_in, veh_out (vehicles\n"
          "                that entered / left the segment), queue_end_veh (upstream queue at\n"
          "                the end), fuel_kg, co2_kg (fuel burnt and CO2 emitted on the\n"
          "                segment, SUMO's emission model; empty on the CTM), fuel_ratio,\n"
          "                co2_ratio (against case none, same draw), wall_s (wall-clock\n"
          "                time of the run)\n"
          "\n"
          "stdout: one line with TTS, delay ratio, removable ratio and messages.\n",
          f);
}

static void help_sweep(FILE *f)
{
    fputs("usage: cavsim sweep SCENARIO --out FILE.csv [--runs R] [--jobs N] [--shard K/M]\n"
          "                    [--set key=value]... [--seed N] [--plant ctm|sumo] [SUMO options]\n"
          "\n"
          "Runs the scenario's [sweep] grid: every G (sweep.gap_km) x p_p (sweep.p_probe) x\n"
          "p_a (sweep.p_actuator) x run r = 0..R-1 is a job with one traffic draw, seed\n"
          "draw_run_seed(seed, r) (the same traffic for run r in every combination and case),\n"
          "on which every listed case runs (none first), and once more case none on the draw\n"
          "without its waves (no row of its own: its TTS is every row's tts_free_veh_h).\n"
          "\n"
          "options:\n"
          "  --out FILE       the CSV (required); FILE.meta beside it records the scenario\n"
          "                   fingerprint, seed, plant, grid, shard, command line and the\n"
          "                   cavsim version and commit\n"
          "  --runs R         draws per combination (default: the scenario's runs)\n"
          "  --jobs N         worker processes (default: the online CPUs)\n"
          "  --shard K/M      only jobs with index % M == K-1 (1 <= K <= M), index =\n"
          "                   run * combinations + combination; the M slices are disjoint\n"
          "                   and together the whole sweep.  Join them with 'cavsim merge'.\n"
          "  --set key=value  override a scenario key (as for run; e.g. sweep.gap_km=0.5,1;\n"
          "                   sweep.noise, sweep.p_loss, sweep.latency_steps, sweep.observer\n"
          "                   sweep the sensing channel and add the columns noise,p_loss,\n"
          "                   latency_steps,observer to the rows)\n"
          "  --observer O     observer=O: paper or enkf\n"
          "  --seed N         the base seed (seed=N)\n"
          "  --plant P        ctm (default) or sumo: one headless SUMO per worker process\n"
          "  --quiet          no progress on stderr\n"
          "  --fill-in        only complete FILE (e.g. after 'cavsim merge'): refuse, exit 2,\n"
          "                   if FILE does not exist, rather than run the whole sweep\n"
          "\n",
          f);
    fputs(SUMO_HELP, f);
    fputs("\n"
          "Rows are appended one whole job at a time as jobs finish, so an interrupted sweep\n"
          "loses nothing; running the same command again resumes, adding only missing rows.\n"
          "Resuming into a file from another scenario, seed, plant, grid or shard, or a file\n"
          "without its FILE.meta, is refused (exit 2).  More --runs may be added on resume.\n"
          "Progress (done/total jobs, rate, ETA) goes to stderr: one updating line on a\n"
          "terminal; in a log a line only after jobs finished, at most every 30 s or\n"
          "10 % of the jobs.  The rate is jobs/s, or s/job below one job a second.\n"
          "\n"
          "columns: plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,\n"
          "         tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,\n"
          "         queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s\n"
          "  run the draw's number, seed its seed; the rest as in 'cavsim run --help'\n"
          "  (delay_ratio and removable_ratio against the none run of the same job;\n"
          "  removable_ratio empty when the waves cost under 1 veh h).\n"
          "A sweep file of an older format (without tts_free_veh_h, removable_ratio) is\n"
          "not resumed or merged (exit 2); 'cavsim summarize' still reads it.\n",
          f);
}

static void help_summarize(FILE *f)
{
    fputs("usage: cavsim summarize FILE.csv [--csv]\n"
          "\n"
          "Groups the rows of a sweep file by (plant, G, p_p, p_a, case) and prints the median\n"
          "delay ratio (empty ratios ignored), the reduction of the delay 100*(1 - median) in\n"
          "%, the median removable ratio (empty ratios ignored: rows whose waves cost under\n"
          "1 veh h) and the median messages per run, as a table with a line per G x p_p and\n"
          "a column per case.  Beside the G = 0.5 km lines (p_a = 0.3) it shows the paper's\n"
          "headline reductions: full ~80 %, all ~72 %; predefined ~60 % and adaptive ~65 %\n"
          "at the paper's lowest p_p (0.1).  A file without removable_ratio (an older sweep)\n"
          "is still summarized: its removable medians are empty (--csv), or a note stands\n"
          "in place of their table.\n"
          "\n"
          "  --csv   machine-readable: plant,G_km,p_p,p_a,case,runs,median_delay_ratio,\n"
          "          reduction_pct,median_messages,paper_reduction_pct (empty where the\n"
          "          paper gives no number),median_removable_ratio,removable_runs (rows\n"
          "          with a removable ratio)\n"
          "\n"
          "A malformed file is reported as file:line: column: reason, exit 2.\n",
          f);
}

static void help_merge(FILE *f)
{
    fputs("usage: cavsim merge OUT.csv IN1.csv [IN2.csv ...]\n"
          "\n"
          "Joins sweep files of one sweep (e.g. the slices of --shard K/M) into OUT.csv, which\n"
          "must not exist, and writes OUT.csv.meta.  Every input's sidecar must agree on the\n"
          "scenario fingerprint, seed, plant and grid; a row key (G, p_p, p_a, run, case) in\n"
          "two inputs is refused (exit 2).  'cavsim sweep ... --fill-in --out OUT.csv' then\n"
          "fills any jobs the inputs lacked (and refuses if OUT.csv does not exist).  By hand:\n"
          "the header of one file and 'tail -n +2' of each.\n",
          f);
}

/* ---- run --------------------------------------------------------------------------- */

enum {
    OPT_SEED = 256,
    OPT_G,
    OPT_PP,
    OPT_PA,
    OPT_CASE,
    OPT_SET,
    OPT_OUT,
    OPT_PLANT,
    OPT_HELP,
    OPT_KEYS,
    OPT_RUNS,
    OPT_JOBS,
    OPT_SHARD,
    OPT_QUIET,
    OPT_FILL_IN,
    OPT_STOP,
    OPT_CSV,
    OPT_OBSERVER
};

/* An override collected from the command line, applied after loading. */
struct override_list {
    int n;
    char **kv; /* [argc], "key=value" strings (owned) */
};

static int override_add(struct override_list *ol, const char *key, const char *value)
{
    size_t len = strlen(value) + (key ? strlen(key) + 1 : 0) + 1;
    char *s = malloc(len);
    if (!s)
        return CAV_ENOMEM;
    if (key)
        snprintf(s, len, "%s=%s", key, value);
    else
        snprintf(s, len, "%s", value);
    ol->kv[ol->n++] = s;
    return CAV_OK;
}

static void override_free(struct override_list *ol)
{
    for (int i = 0; i < ol->n; i++)
        free(ol->kv[i]);
    free(ol->kv);
}

static int load_with_overrides(struct scenario *s, const char *path, const struct override_list *ol,
                               struct diag *d)
{
    int rc = scenario_load(s, path, d);
    if (rc == CAV_OK)
        rc = scenario_override_all(s, (const char *const *)ol->kv, ol->n, d);
    if (rc == CAV_OK)
        rc = scenario_check_trust(s, d);
    return rc;
}

/* Handles the options shared by run and sweep; true if c was one of them. */
static bool common_option(int c, struct override_list *ol, int *rc)
{
    const char *key;
    switch (c) {
    case OPT_SEED: key = "seed"; break;
    case OPT_G: key = "gap_km"; break;
    case OPT_PP: key = "p_probe"; break;
    case OPT_PA: key = "p_actuator"; break;
    case OPT_OBSERVER: key = "observer"; break;
    case OPT_SET: key = NULL; break;
    default: return false;
    }
    *rc = override_add(ol, key, optarg);
    return true;
}

/*
 * Run case cc of s on the draw dr and plant pf into dir: every per-step
 * table, params.ini and summary.csv.  refs: the references of dr on pf,
 * run here (without output) where not yet known and kept for the next
 * case (experiment_measure).  Fills *sum; the caller prints.  Rows already
 * written stay written on error.
 */
static int run_to_dir(const struct scenario *s, const struct draw *dr, enum control_case cc,
                      const struct plant_factory *pf, const struct plant_choice *pc,
                      const char *dir, struct experiment_refs *refs, struct run_summary *sum,
                      struct diag *d)
{
    struct run_dir *rd = malloc(sizeof *rd);
    if (!rd)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = run_dir_open(rd, dir, d);
    if (rc != CAV_OK) {
        free(rd);
        return rc;
    }
    struct experiment_measurement m;
    rc = experiment_measure(&s->p, dr, cc, pf, &rd->out, refs, &m, d);
    struct diag d2;
    diag_clear(&d2);
    int rc2 = run_dir_close(rd, &d2);
    free(rd);
    if (rc == CAV_OK && rc2 != CAV_OK) {
        rc = rc2;
        *d = d2;
    }
    if (rc == CAV_OK) {
        struct run_record *rec = malloc(sizeof *rec);
        if (!rec)
            return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
        run_record_make(rec, cc, pf->name, pc);
        rc = run_output_write_params(dir, s, rec, d);
        free(rec);
    }
    if (rc != CAV_OK)
        return rc;
    *sum = (struct run_summary){
        .scenario = s->p.name,
        .plant = pf->name,
        .c = cc,
        .seed = s->p.seed,
        .gap_km = s->p.gap_km,
        .p_probe = s->p.p_probe,
        .p_actuator = s->p.p_actuator,
        .overrides = s->overrides,
        .res = m.res,
        .tts_unc_veh_h = m.tts_unc_veh_h,
        .delay_ratio = m.delay_ratio,
        .tts_free_veh_h = m.tts_free_veh_h,
        .removable_ratio = m.removable_ratio,
        .fuel_ratio = m.fuel_ratio,
        .co2_ratio = m.co2_ratio,
    };
    return run_output_write_summary(dir, sum, d);
}

static void print_run(const struct scenario *s, const struct run_summary *sum, const char *dir)
{
    char removable[32] = "n/a";
    if (!isnan(sum->removable_ratio))
        snprintf(removable, sizeof removable, "%.4f", sum->removable_ratio);
    char fuel[96] = "";
    if (!isnan(sum->res.fuel_kg))
        snprintf(fuel, sizeof fuel, ", fuel %.1f kg (ratio %.4f), CO2 %.1f kg", sum->res.fuel_kg,
                 sum->fuel_ratio, sum->res.co2_kg);
    printf("%s %s case=%s seed=%llu: tts %.3f veh*h (min %.3f, uncontrolled %.3f, no waves "
           "%.3f), delay ratio %.4f, removable ratio %s, messages %lld%s -> %s\n",
           s->p.name, sum->plant, control_case_name(sum->c), (unsigned long long)s->p.seed,
           sum->res.tts_veh_h, sum->res.tts_min_veh_h, sum->tts_unc_veh_h, sum->tts_free_veh_h,
           sum->delay_ratio, removable, sum->res.messages, fuel, dir);
    fflush(stdout);
}

/* Parse the options of run and compare; returns -1 to go on, else an exit status. */
struct run_args {
    struct override_list ol;
    const char *out_dir;
    enum control_case cc;
    bool all_cases; /* compare: --case all (the default) */
    bool case_seen; /* --case given                        */
    struct plant_choice plant;
};

static int parse_run_args(const char *cmd, int argc, char **argv, struct run_args *a,
                          void (*help)(FILE *))
{
    static const struct option opts[] = {
        {"seed", required_argument, NULL, OPT_SEED},
        {"G", required_argument, NULL, OPT_G},
        {"pp", required_argument, NULL, OPT_PP},
        {"pa", required_argument, NULL, OPT_PA},
        {"observer", required_argument, NULL, OPT_OBSERVER},
        {"case", required_argument, NULL, OPT_CASE},
        {"set", required_argument, NULL, OPT_SET},
        {"out", required_argument, NULL, OPT_OUT},
        {"plant", required_argument, NULL, OPT_PLANT},
        {"keys", no_argument, NULL, OPT_KEYS},
        {"help", no_argument, NULL, OPT_HELP},
        SUMO_LONG_OPTIONS,
        {NULL, 0, NULL, 0},
    };
    int c, rc = CAV_OK;
    struct diag d;
    diag_clear(&d);
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (common_option(c, &a->ol, &rc)) {
            if (rc != CAV_OK)
                return fail(diag_set(&d, rc, NULL, 0, NULL, "out of memory"), &d);
            continue;
        }
        if (sumo_option(c, &a->plant, &rc, &d)) {
            if (rc != CAV_OK)
                return fail(rc, &d);
            continue;
        }
        switch (c) {
        case OPT_CASE: {
            int k = control_case_parse(optarg);
            if (k < 0)
                return usage_error(cmd,
                                   "--case: unknown case '%s' (none, predefined, adaptive, all, "
                                   "full)",
                                   optarg);
            a->cc = (enum control_case)k;
            a->all_cases = false;
            a->case_seen = true;
            break;
        }
        case OPT_OUT: a->out_dir = optarg; break;
        case OPT_PLANT: a->plant.name = optarg; break;
        case OPT_KEYS: scenario_print_keys(stdout); return 0;
        case OPT_HELP: help(stdout); return 0;
        default: return usage_error(cmd, "bad option or missing value: %s", argv[optind - 1]);
        }
    }
    if (optind != argc - 1)
        return usage_error(cmd, "%s", "expected exactly one SCENARIO file");
    if (!a->out_dir)
        return usage_error(cmd, "%s", "--out DIR is required");
    if (!a->out_dir[0])
        return usage_error(cmd, "%s", "--out: expected a directory, got an empty path");
    return -1;
}

/* Load the scenario of a run-like command with its overrides, and its draw.
 * *s is allocated (the caller frees it, also on error); dr is released by
 * draw_release either way. */
static int load_scenario_and_draw(const char *path, const struct override_list *ol,
                                  struct scenario **s, struct draw *dr, struct diag *d)
{
    memset(dr, 0, sizeof *dr);
    *s = malloc(sizeof **s);
    if (!*s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = load_with_overrides(*s, path, ol, d);
    if (rc == CAV_OK && (rc = draw_make(dr, &(*s)->p, (*s)->p.seed)) != CAV_OK)
        diag_set(d, rc, NULL, 0, NULL, "cannot make the draw");
    return rc;
}

/* The temporaries of other commands that run_out_begin left beside DIR: a
 * note each (not an error: the command goes on). */
static void note_stale(const struct run_out *ro)
{
    for (int i = 0; i < ro->n_stale && i < RUN_OUT_STALE_MAX; i++)
        fprintf(stderr,
                "cavsim: %s: note: a temporary of another cavsim command, left as it is "
                "(remove it if no command is writing %s)\n",
                ro->stale[i], ro->dir);
}

/* Swap a finished command's directory in, or (rc an error, or a signal
 * noted) drop what it wrote; rc or the error of the swap. */
static int run_out_end(struct run_out *ro, int rc, struct diag *d)
{
    if (rc == CAV_OK && cli_stop_signal())
        rc = cli_stop_diag(ro->dir, d);
    if (rc == CAV_OK)
        return run_out_commit(ro, d);
    run_out_abort(ro, d);
    return rc;
}

/* The failure's line; the exit status 128 + N if signal N stopped the command. */
static int fail_or_signal(int rc, const struct diag *d)
{
    int status = fail(rc, d);
    return cli_stop_signal() ? 128 + cli_stop_signal() : status;
}

/*
 * The run of `cavsim run`: the record of path (its #@run lines) taken in,
 * then case a->cc into a fresh temporary beside the output directory,
 * swapped in at the end.  Returns an exit status; its line is printed.
 */
static int run_command(const char *prog, int argc, char **argv, char **typed, struct run_args *a,
                       struct scenario *s, struct draw *dr, struct run_record *rec,
                       struct diag *d)
{
    const char *path = argv[optind];
    struct refused rf;
    int rc = run_output_read_record(path, rec, d);
    if (rc == CAV_OK && !a->case_seen && rec->case_name[0]) {
        int k = control_case_parse(rec->case_name);
        if (k < 0)
            rc = diag_set(d, CAV_EPARSE, path, 0, "case", "unknown case '%s'", rec->case_name);
        else
            a->cc = (enum control_case)k;
    }
    if (rc == CAV_OK)
        rc = plant_choice_take_record(&a->plant, rec, &rf, d);
    if (rc == CAV_OK && rf.n > 0)
        return refuse_file_options(prog, argc, typed, path, rec, &rf);
    if (rc == CAV_OK)
        rc = run_output_check_size(&s->p, a->out_dir, d);
    struct run_out *ro = malloc(sizeof *ro);
    struct cli_stop_factory *sf = malloc(sizeof *sf);
    if (!ro || !sf) {
        free(ro);
        free(sf);
        return fail(diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), d);
    }
    struct cli_stop cs;
    cli_stop_begin(&cs);
    const struct plant_factory *pf;
    if (rc == CAV_OK && (rc = run_out_begin(ro, a->out_dir, RUN_OUT_RUN, d)) == CAV_OK) {
        note_stale(ro);
        rc = plant_choice_output_root(&a->plant, ro->tmp, d);
        if (rc == CAV_OK && (rc = plant_choose(&a->plant, &pf, d)) == CAV_OK)
            cli_stop_wrap(sf, pf, ro->dir);
        struct experiment_refs refs = EXPERIMENT_REFS_UNKNOWN;
        struct run_summary sum;
        if (rc == CAV_OK)
            rc = run_to_dir(s, dr, a->cc, &sf->f, &a->plant, ro->tmp, &refs, &sum, d);
        rc = run_out_end(ro, rc, d);
        if (rc == CAV_OK)
            print_run(s, &sum, ro->dir);
    }
    cli_stop_end(&cs);
    free(ro);
    free(sf);
    return rc == CAV_OK ? 0 : fail_or_signal(rc, d);
}

static int cmd_run(const char *prog, int argc, char **argv)
{
    struct run_args a = {
        {0, calloc((size_t)argc + 1, sizeof(char *))}, NULL, CASE_NONE, false, false, {0}};
    plant_choice_init(&a.plant);
    struct diag d;
    diag_clear(&d);
    if (!a.ol.kv)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    /* the words as typed, before getopt reorders argv (for refuse_file_options) */
    char **typed = calloc((size_t)argc + 1, sizeof(char *));
    if (typed)
        memcpy(typed, argv, (size_t)argc * sizeof(char *));
    int status = typed ? parse_run_args("run", argc, argv, &a, help_run)
                       : fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    if (status >= 0)
        goto out;
    struct scenario *s = NULL;
    struct draw dr;
    memset(&dr, 0, sizeof dr);
    /* a params.ini says how its run was made: case, plant, SUMO options */
    struct run_record *rec = calloc(1, sizeof *rec);
    int rc = rec ? CAV_OK : diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK)
        rc = load_scenario_and_draw(argv[optind], &a.ol, &s, &dr, &d);
    status = rc == CAV_OK ? run_command(prog, argc, argv, typed, &a, s, &dr, rec, &d)
                          : fail(rc, &d);
    draw_release(&dr);
    plant_choice_release(&a.plant);
    free(s);
    free(rec);
out:
    free(typed);
    override_free(&a.ol);
    return status;
}

/* ---- compare -------------------------------------------------------------------------- */

static void help_compare(FILE *f)
{
    fputs("usage: cavsim compare SCENARIO [--seed N] [--case C] [--set key=value]...\n"
          "                      [SUMO options] --out DIR\n"
          "\n"
          "Runs one draw (the scenario's seed) on both plants, the CTM and SUMO, under\n"
          "case none and case C (default: all five cases), and writes\n"
          "  DIR/ctm/<case>/, DIR/sumo/<case>/  run directories as 'cavsim run' writes them\n"
          "                                     (both density fields, estimates, CAVs, ...)\n"
          "  DIR/compare.csv  plant,case,seed,tts_veh_h,tts_min_veh_h,delay_ratio,\n"
          "                   tts_free_veh_h,removable_ratio,messages,rmse,fuel_kg,co2_kg,\n"
          "                   fuel_ratio,co2_ratio: one row per\n"
          "                   plant and case (delay and removable ratio against case none\n"
          "                   of the same plant; tts_free the plant's TTS of the draw\n"
          "                   without waves, run once per plant; rmse of the reconstruction)\n"
          "\n"
          "Options --seed --G --pp --pa --set --case as for 'cavsim run'.  DIR is new or\n"
          "empty, or an earlier compare's, replaced whole at the end.\n"
          "\n" SUMO_HELP,
          f);
}

/* The cases of a compare on one plant into ro's temporary, rows to w. */
static int compare_plant(const struct scenario *s, const struct draw *dr, struct run_args *a,
                         const char *plant, const struct run_out *ro, struct csv_writer *w,
                         struct diag *d)
{
    const struct plant_factory *pf = NULL;
    int rc = plant_open(&a->plant, plant, &pf, d);
    struct cli_stop_factory *sf = rc == CAV_OK ? malloc(sizeof *sf) : NULL;
    if (rc == CAV_OK && !sf)
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK) {
        cli_stop_wrap(sf, pf, ro->dir);
        pf = &sf->f;
    }
    struct experiment_refs refs = EXPERIMENT_REFS_UNKNOWN; /* run once per plant */
    for (int c = 0; rc == CAV_OK && c < CASE_COUNT; c++) {
        if (c != CASE_NONE && !a->all_cases && c != (int)a->cc)
            continue;
        const char *name = control_case_name((enum control_case)c);
        char path[RUN_DIR_PATH_MAX + 64], shown[RUN_DIR_PATH_MAX + 64];
        snprintf(path, sizeof path, "%s/%s/%s", ro->tmp, plant, name);
        snprintf(shown, sizeof shown, "%s/%s/%s", ro->dir, plant, name);
        struct run_summary sum;
        rc = run_to_dir(s, dr, (enum control_case)c, pf, &a->plant, path, &refs, &sum, d);
        if (rc != CAV_OK)
            break;
        print_run(s, &sum, shown);
        result_columns_write_row(w, RESULT_COMPARE, &sum);
    }
    free(sf);
    plant_choice_release(&a->plant);
    return rc;
}

/* compare.csv and both plants' runs into ro's temporary. */
static int compare_into(const struct scenario *s, const struct draw *dr, struct run_args *a,
                        const struct run_out *ro, struct diag *d)
{
    char path[RUN_DIR_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/compare.csv", ro->tmp);
    struct csv_writer w;
    int rc = plant_choice_output_root(&a->plant, ro->tmp, d);
    if (rc != CAV_OK || (rc = csv_writer_open(&w, path, "w", d)) != CAV_OK)
        return rc;
    w.flush_each_row = true;
    result_columns_write_header(&w, RESULT_COMPARE);
    const char *const plants[] = {"ctm", "sumo"};
    for (int k = 0; rc == CAV_OK && k < 2; k++)
        rc = compare_plant(s, dr, a, plants[k], ro, &w, d);
    struct diag d2;
    int rc2 = csv_writer_close(&w, &d2);
    if (rc == CAV_OK && rc2 != CAV_OK) {
        rc = rc2;
        *d = d2;
    }
    return rc;
}

static int cmd_compare(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct run_args a = {
        {0, calloc((size_t)argc + 1, sizeof(char *))}, NULL, CASE_NONE, true, false, {0}};
    plant_choice_init(&a.plant);
    struct diag d;
    diag_clear(&d);
    if (!a.ol.kv)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int status = parse_run_args("compare", argc, argv, &a, help_compare);
    if (status >= 0)
        goto out;
    struct scenario *s;
    struct draw dr;
    struct run_out *ro = malloc(sizeof *ro);
    int rc = load_scenario_and_draw(argv[optind], &a.ol, &s, &dr, &d);
    if (rc == CAV_OK && !ro)
        rc = diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK)
        rc = run_output_check_size(&s->p, a.out_dir, &d);
    struct cli_stop cs;
    cli_stop_begin(&cs);
    if (rc == CAV_OK && (rc = run_out_begin(ro, a.out_dir, RUN_OUT_COMPARE, &d)) == CAV_OK) {
        note_stale(ro);
        rc = run_out_end(ro, compare_into(s, &dr, &a, ro, &d), &d);
    }
    cli_stop_end(&cs);
    status = rc == CAV_OK ? 0 : fail_or_signal(rc, &d);
    draw_release(&dr);
    free(ro);
    free(s);
out:
    override_free(&a.ol);
    return status;
}

/* ---- calibrate ------------------------------------------------------------------------ */

static void help_calibrate(FILE *f)
{
    fputs("usage: cavsim calibrate [SCENARIO] [SUMO options] --out FILE.csv\n"
          "\n"
          "Measures SUMO's macroscopic traffic on the network (free-flow speed and capacity,\n"
          "queue discharge after a jam, jam density, wave speeds, the flow passing an\n"
          "actuator held at 10, 20, 30, 50 and 70 km/h in either lane, and a wave of the\n"
          "SUMO plant) and writes one row per quantity beside the CTM value of SCENARIO\n"
          "(default scenarios/paper.ini):\n"
          "  FILE.csv  quantity,value,unit,ctm,comment\n"
          "It prints the passing-flow table as scenario lines (pass_u_kmh, pass_vehh) for\n"
          "each lane (actuator_lane).  It takes about a minute.  docs/SUMO.md discusses the\n"
          "figures.\n"
          "\n" SUMO_HELP,
          f);
}

/* The measured q_pass(u) as the scenario lines that use it, per lane. */
static void print_pass_table(const struct sumo_calibration *cal)
{
    for (int lane = 0; lane < 2; lane++) {
        printf("; actuator_lane = %d (%s):\npass_u_kmh =", lane, lane ? "left" : "right");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            printf("%s %.0f", k ? "," : "", cal->pass_u_kmh[k]);
        printf("\npass_vehh =");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            printf("%s %.0f", k ? "," : "", cal->pass_vehh[lane][k]);
        printf("\n");
    }
}

static int cmd_calibrate(int argc, char **argv)
{
    static const struct option opts[] = {
        {"out", required_argument, NULL, OPT_OUT},
        {"help", no_argument, NULL, OPT_HELP},
        SUMO_LONG_OPTIONS,
        {NULL, 0, NULL, 0},
    };
    struct plant_choice pc;
    plant_choice_init(&pc);
    const char *out_path = NULL;
    struct diag d;
    diag_clear(&d);
    int c, rc = CAV_OK;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (sumo_option(c, &pc, &rc, &d)) {
            if (rc != CAV_OK)
                return fail(rc, &d);
            continue;
        }
        switch (c) {
        case OPT_OUT: out_path = optarg; break;
        case OPT_HELP: help_calibrate(stdout); return 0;
        default:
            return usage_error("calibrate", "bad option or missing value: %s", argv[optind - 1]);
        }
    }
    if (argc - optind > 1)
        return usage_error("calibrate", "%s", "expected at most one SCENARIO file");
    if (!out_path)
        return usage_error("calibrate", "%s", "--out FILE.csv is required");
    struct scenario *s = malloc(sizeof *s);
    if (!s)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    rc = scenario_load(s, optind < argc ? argv[optind] : "scenarios/paper.ini", &d);
    FILE *f = NULL;
    if (rc == CAV_OK && !(f = fopen(out_path, "w")))
        rc = diag_set(&d, CAV_EIO, out_path, 0, NULL, "cannot create: %s", strerror(errno));
    struct sumo_calibration cal;
    if (rc == CAV_OK)
        rc = sumo_calibrate(&pc.sumo, &s->p, f, &cal, &d);
    if (f && fclose(f) != 0 && rc == CAV_OK)
        rc = diag_set(&d, CAV_EIO, out_path, 0, NULL, "write failed: %s", strerror(errno));
    free(s);
    if (rc != CAV_OK)
        return fail(rc, &d);
    printf("calibration written to %s (capacity %.0f veh/h, discharge %.0f veh/h, jam %.0f "
           "veh/km, head %.1f km/h)\n",
           out_path, cal.capacity_vehh, cal.discharge_vehh, cal.jam_density, cal.head_speed_kmh);
    print_pass_table(&cal);
    return 0;
}

/* ---- sweep ----------------------------------------------------------------------------- */

static int parse_positive(const char *cmd, const char *opt, const char *text, int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < 1 || v > 1000000) {
        fprintf(stderr, "cavsim: %s: %s: expected a whole number from 1 to 1000000, got '%s'\n",
                cmd, opt, text);
        return EXIT_INPUT;
    }
    *out = (int)v;
    return 0;
}

static int cmd_sweep(int argc, char **argv)
{
    static const struct option opts[] = {
        {"seed", required_argument, NULL, OPT_SEED},
        {"set", required_argument, NULL, OPT_SET},
        {"observer", required_argument, NULL, OPT_OBSERVER},
        {"out", required_argument, NULL, OPT_OUT},
        {"runs", required_argument, NULL, OPT_RUNS},
        {"jobs", required_argument, NULL, OPT_JOBS},
        {"shard", required_argument, NULL, OPT_SHARD},
        {"plant", required_argument, NULL, OPT_PLANT},
        {"quiet", no_argument, NULL, OPT_QUIET},
        {"fill-in", no_argument, NULL, OPT_FILL_IN},
        {"help", no_argument, NULL, OPT_HELP},
        SUMO_LONG_OPTIONS,
        /* testing only: write N jobs and half of the next, then die */
        {"stop-after-jobs", required_argument, NULL, OPT_STOP},
        {NULL, 0, NULL, 0},
    };
    struct override_list ol = {0, calloc((size_t)argc + 1, sizeof(char *))};
    struct sweep_options o;
    sweep_options_default(&o);
    struct plant_choice plant;
    plant_choice_init(&plant);
    int c, rc = CAV_OK, status = 0;
    struct diag d;
    diag_clear(&d);
    if (!ol.kv)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (common_option(c, &ol, &rc)) {
            if (rc != CAV_OK)
                break;
            continue;
        }
        if (sumo_option(c, &plant, &rc, &d)) {
            if (rc != CAV_OK) {
                status = fail(rc, &d);
                goto out;
            }
            continue;
        }
        switch (c) {
        case OPT_OUT: o.out_path = optarg; break;
        case OPT_RUNS:
            if ((status = parse_positive("sweep", "--runs", optarg, &o.runs)) != 0)
                goto out;
            break;
        case OPT_JOBS:
            if ((status = parse_positive("sweep", "--jobs", optarg, &o.jobs)) != 0)
                goto out;
            break;
        case OPT_SHARD:
            if ((rc = sweep_parse_shard(optarg, &o.shard_k, &o.shard_m, &d)) != CAV_OK) {
                status = fail(rc, &d);
                goto out;
            }
            break;
        case OPT_STOP: o.stop_after_jobs = atoi(optarg); break;
        case OPT_PLANT: plant.name = optarg; break;
        case OPT_QUIET: o.progress = false; break;
        case OPT_FILL_IN: o.fill_in = true; break;
        case OPT_HELP: help_sweep(stdout); goto out;
        default:
            status = usage_error("sweep", "bad option or missing value: %s", argv[optind - 1]);
            goto out;
        }
    }
    if (rc != CAV_OK) {
        status = fail(diag_set(&d, rc, NULL, 0, NULL, "out of memory"), &d);
        goto out;
    }
    if (optind != argc - 1) {
        status = usage_error("sweep", "%s", "expected exactly one SCENARIO file");
        goto out;
    }
    if (!o.out_path) {
        status = usage_error("sweep", "%s", "--out FILE.csv is required");
        goto out;
    }
    if (!o.out_path[0]) {
        status = usage_error("sweep", "%s", "--out: expected a file, got an empty path");
        goto out;
    }
    /* SUMO's own outputs: FILE.sumo/ beside FILE.csv */
    size_t stem = strlen(o.out_path);
    if (stem > 4 && strcmp(o.out_path + stem - 4, ".csv") == 0)
        stem -= 4;
    if (snprintf(plant.sumo.output_root, sizeof plant.sumo.output_root, "%.*s.sumo", (int)stem,
                 o.out_path) >= (int)sizeof plant.sumo.output_root) {
        status = fail(diag_set(&d, CAV_EINVAL, o.out_path, 0, NULL, "path too long"), &d);
        goto out;
    }
    if ((rc = plant_choose(&plant, &o.pf, &d)) != CAV_OK) {
        status = fail(rc, &d);
        goto out;
    }
    struct scenario *s = malloc(sizeof *s);
    char *cmdline = malloc(8192);
    if (!s || !cmdline) {
        free(s);
        free(cmdline);
        status = fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
        goto out;
    }
    join_argv(cmdline, 8192, argc, argv);
    o.command_line = cmdline;
    struct sweep_report rep = {0};
    if ((rc = load_with_overrides(s, argv[optind], &ol, &d)) == CAV_OK)
        rc = sweep_run(s, &o, &rep, &d);
    if (rc != CAV_OK)
        status = rep.signal && rc == CAV_EIO ? (fail(rc, &d), 128 + rep.signal) : fail(rc, &d);
    else if (o.progress)
        fprintf(stderr, "sweep: %s complete: %ld jobs (%ld run now, %ld already there)\n",
                o.out_path, rep.jobs_total, rep.jobs_done, rep.jobs_skipped);
    free(s);
    free(cmdline);
out:
    plant_choice_release(&plant);
    override_free(&ol);
    return status;
}

/* ---- summarize, merge ---------------------------------------------------------------------- */

static int cmd_summarize(int argc, char **argv)
{
    static const struct option opts[] = {
        {"csv", no_argument, NULL, OPT_CSV},
        {"help", no_argument, NULL, OPT_HELP},
        {NULL, 0, NULL, 0},
    };
    bool csv = false;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (c) {
        case OPT_CSV: csv = true; break;
        case OPT_HELP: help_summarize(stdout); return 0;
        default:
            return usage_error("summarize", "bad option or missing value: %s", argv[optind - 1]);
        }
    }
    if (optind != argc - 1)
        return usage_error("summarize", "%s", "expected exactly one FILE.csv");
    struct diag d;
    diag_clear(&d);
    int rc = summarize_file(argv[optind], csv, stdout, &d);
    return rc == CAV_OK ? 0 : fail(rc, &d);
}

static int cmd_merge(int argc, char **argv)
{
    static const struct option opts[] = {
        {"help", no_argument, NULL, OPT_HELP},
        {NULL, 0, NULL, 0},
    };
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (c == OPT_HELP) {
            help_merge(stdout);
            return 0;
        }
        return usage_error("merge", "bad option or missing value: %s", argv[optind - 1]);
    }
    if (argc - optind < 2)
        return usage_error("merge", "%s", "expected OUT.csv and at least one input");
    for (int k = optind; k < argc; k++)
        if (!argv[k][0])
            return usage_error("merge", "%s", "expected file names, got an empty path");
    char cmdline[8192];
    join_argv(cmdline, sizeof cmdline, argc, argv);
    struct diag d;
    diag_clear(&d);
    int rc = sweep_merge(argv[optind], (const char *const *)argv + optind + 1, argc - optind - 1,
                         cmdline, &d);
    return rc == CAV_OK ? 0 : fail(rc, &d);
}

/* The subcommand of argv[1], or the help/version of cavsim itself. */
static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        help_main(stderr);
        return EXIT_INPUT;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        help_main(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("cavsim %s (commit %s)\n", cavsim_version(), cavsim_commit());
        return 0;
    }
    /* subcommands see argv[0] = their name */
    if (strcmp(cmd, "run") == 0)
        return cmd_run(argv[0], argc - 1, argv + 1);
    if (strcmp(cmd, "sweep") == 0)
        return cmd_sweep(argc - 1, argv + 1);
    if (strcmp(cmd, "summarize") == 0)
        return cmd_summarize(argc - 1, argv + 1);
    if (strcmp(cmd, "merge") == 0)
        return cmd_merge(argc - 1, argv + 1);
    if (strcmp(cmd, "compare") == 0)
        return cmd_compare(argv[0], argc - 1, argv + 1);
    if (strcmp(cmd, "calibrate") == 0)
        return cmd_calibrate(argc - 1, argv + 1);
    char safe[256];
    diag_escape(safe, sizeof safe, cmd);
    fprintf(stderr, "cavsim: unknown command '%s' (see 'cavsim --help')\n", safe);
    return EXIT_INPUT;
}

/*
 * Everything printed on stdout must have reached it: a full disk or a
 * closed pipe behind stdout is a failure (exit 1, with the reason), not a
 * silent loss.  Returns 0 or EXIT_RUNTIME.
 */
static int close_stdout(void)
{
    errno = 0;
    bool failed = fflush(stdout) != 0;
    int err = errno;
    if (ferror(stdout))
        failed = true;
    if (fclose(stdout) != 0 && !failed) {
        failed = true;
        err = errno;
    }
    if (!failed)
        return 0;
    fprintf(stderr, "cavsim: stdout: write failed: %s\n",
            err ? strerror(err) : "error on the stream");
    return EXIT_RUNTIME;
}

int main(int argc, char **argv)
{
    opterr = 0; /* getopt's own message would be a second, unprefixed line */
    /* a file-size limit (ulimit -f) is a write error to report, not death */
    signal(SIGXFSZ, SIG_IGN);
    int status = dispatch(argc, argv);
    if (status != 0) { /* its one line is printed; nothing to add */
        fclose(stdout);
        return status;
    }
    return close_stdout();
}
