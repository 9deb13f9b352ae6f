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
#include "run_output.h"
#include "scenario.h"
#include "summarize.h"
#include "sweep.h"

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
    fprintf(stderr, "cavsim: %s: ", cmd);
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see 'cavsim %s --help')\n", cmd);
    return EXIT_INPUT;
}

/*
 * The plant named on the command line.  Only the CTM plant is built.
 * SUMO: add the --plant sumo factory here (plant_sumo.h); sweep workers
 * open it after the fork, so one SUMO runs per worker process.
 */
static int plant_choose(const char *name, const struct plant_factory **pf, struct diag *d)
{
    if (!name || strcmp(name, "ctm") == 0) {
        *pf = &plant_ctm_factory;
        return CAV_OK;
    }
    /* ---- SUMO plant goes here: if (strcmp(name, "sumo") == 0) { ... } ---- */
    if (strcmp(name, "sumo") == 0)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL,
                        "requires the SUMO plant (not built)");
    return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "unknown plant '%s' (ctm)", name);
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
          "  summarize FILE [--csv]        median delay ratios of a sweep file\n"
          "  merge OUT IN1 IN2 ...         join the --shard files of one sweep\n"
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
          "                  [--plant ctm] --out DIR\n"
          "\n"
          "Simulates SCENARIO (an INI file, e.g. scenarios/paper.ini) once, with the draw of\n"
          "the scenario's seed, under one case; for a controlled case it also runs case none\n"
          "on the same draw (no output) for the delay ratio.\n"
          "\n"
          "options (applied to the scenario in command-line order, checked like the file):\n"
          "  --seed N         seed=N: the seed of this run's draw (used as given)\n"
          "  --G km           gap_km=km: mean spacing G of the CAVs\n"
          "  --pp p           p_probe=p: probability a CAV is a probe\n"
          "  --pa p           p_actuator=p: probability a CAV is an actuator\n"
          "  --set key=value  any scenario key (bare name, e.g. sigma=40, or section.key)\n"
          "  --case C         none (default), predefined, adaptive, all or full\n"
          "  --plant P        ctm (default; sumo when built)\n"
          "  --out DIR        output directory, created if missing (required)\n"
          "  --keys           list every scenario key with default, range and meaning\n"
          "\n"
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
          "                redoes the run exactly\n"
          "  summary.csv   one row: scenario,plant,case,seed,G_km,p_p,p_a,overrides (key=value;..\n"
          "                as applied), tts_veh_h (total time spent, segment + queue, veh h),\n"
          "                tts_min_veh_h (q0/V*l*t_sim), tts_unc_veh_h (TTS of case none, same\n"
          "                draw), delay_ratio ((tts-tts_min)/(tts_unc-tts_min); 1 for none),\n"
          "                messages (sensing reports: sensing CAVs x steps; full: cells x steps),\n"
          "                rmse (of rho_hat against rho, veh/km), veh_in, veh_out (vehicles\n"
          "                that entered / left the segment), queue_end_veh (upstream queue at\n"
          "                the end), wall_s (wall-clock time of the run)\n"
          "\n"
          "stdout: one line with TTS, delay ratio and messages.\n",
          f);
}

static void help_sweep(FILE *f)
{
    fputs("usage: cavsim sweep SCENARIO --out FILE.csv [--runs R] [--jobs N] [--shard K/M]\n"
          "                    [--set key=value]... [--seed N] [--plant ctm]\n"
          "\n"
          "Runs the scenario's [sweep] grid: every G (sweep.gap_km) x p_p (sweep.p_probe) x\n"
          "p_a (sweep.p_actuator) x run r = 0..R-1 is a job with one traffic draw, seed\n"
          "draw_run_seed(seed, r) (the same traffic for run r in every combination and case),\n"
          "on which every listed case runs (none first).\n"
          "\n"
          "options:\n"
          "  --out FILE       the CSV (required); FILE.meta beside it records the scenario\n"
          "                   fingerprint, seed, plant, grid, shard and command line\n"
          "  --runs R         draws per combination (default: the scenario's runs)\n"
          "  --jobs N         worker processes (default: the online CPUs)\n"
          "  --shard K/M      only jobs with index % M == K-1 (1 <= K <= M), index =\n"
          "                   run * combinations + combination; the M slices are disjoint\n"
          "                   and together the whole sweep.  Join them with 'cavsim merge'.\n"
          "  --set key=value  override a scenario key (as for run; e.g. sweep.gap_km=0.5,1)\n"
          "  --seed N         the base seed (seed=N)\n"
          "  --plant P        ctm (default; sumo when built)\n"
          "  --quiet          no progress on stderr\n"
          "\n"
          "Rows are appended one whole job at a time as jobs finish, so an interrupted sweep\n"
          "loses nothing; running the same command again resumes, adding only missing rows.\n"
          "Resuming into a file from another scenario, seed, plant, grid or shard, or a file\n"
          "without its FILE.meta, is refused (exit 2).  More --runs may be added on resume.\n"
          "Progress (done/total jobs, rate, ETA) goes to stderr.\n"
          "\n"
          "columns: plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,\n"
          "         messages,rmse,veh_in,veh_out,queue_end_veh,wall_s\n"
          "  run the draw's number, seed its seed; the rest as in 'cavsim run --help'\n"
          "  (delay_ratio against the none run of the same job).\n",
          f);
}

static void help_summarize(FILE *f)
{
    fputs("usage: cavsim summarize FILE.csv [--csv]\n"
          "\n"
          "Groups the rows of a sweep file by (plant, G, p_p, p_a, case) and prints the median\n"
          "delay ratio (empty ratios ignored), the reduction of the delay 100*(1 - median) in\n"
          "%, and the median messages per run, as a table with a line per G x p_p and a\n"
          "column per case.  Beside the G = 0.5 km lines (p_a = 0.3) it shows the paper's\n"
          "headline reductions: full ~80 %, all ~72 %; predefined ~60 % and adaptive ~65 %\n"
          "at the paper's lowest p_p (0.1).\n"
          "\n"
          "  --csv   machine-readable: plant,G_km,p_p,p_a,case,runs,median_delay_ratio,\n"
          "          reduction_pct,median_messages,paper_reduction_pct (empty where the\n"
          "          paper gives no number)\n"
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
          "two inputs is refused (exit 2).  'cavsim sweep ... --out OUT.csv' then fills any\n"
          "jobs the inputs lacked.  By hand: the header of one file and 'tail -n +2' of each.\n",
          f);
}

/* ---- run --------------------------------------------------------------------------- */

enum { OPT_SEED = 256, OPT_G, OPT_PP, OPT_PA, OPT_CASE, OPT_SET, OPT_OUT, OPT_PLANT, OPT_HELP,
       OPT_KEYS, OPT_RUNS, OPT_JOBS, OPT_SHARD, OPT_QUIET, OPT_STOP, OPT_CSV };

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

static int load_with_overrides(struct scenario *s, const char *path,
                               const struct override_list *ol, struct diag *d)
{
    int rc = scenario_load(s, path, d);
    for (int i = 0; rc == CAV_OK && i < ol->n; i++)
        rc = scenario_override(s, ol->kv[i], d);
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
    case OPT_SET: key = NULL; break;
    default: return false;
    }
    *rc = override_add(ol, key, optarg);
    return true;
}

static int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {
        { "seed", required_argument, NULL, OPT_SEED }, { "G", required_argument, NULL, OPT_G },
        { "pp", required_argument, NULL, OPT_PP },     { "pa", required_argument, NULL, OPT_PA },
        { "case", required_argument, NULL, OPT_CASE }, { "set", required_argument, NULL, OPT_SET },
        { "out", required_argument, NULL, OPT_OUT },   { "plant", required_argument, NULL, OPT_PLANT },
        { "keys", no_argument, NULL, OPT_KEYS },       { "help", no_argument, NULL, OPT_HELP },
        { NULL, 0, NULL, 0 },
    };
    struct override_list ol = { 0, calloc((size_t)argc + 1, sizeof(char *)) };
    const char *out_dir = NULL, *plant_name = NULL;
    int c, rc = CAV_OK, status = 0;
    enum control_case cc = CASE_NONE;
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
        switch (c) {
        case OPT_CASE: {
            int k = control_case_parse(optarg);
            if (k < 0) {
                status = usage_error("run", "--case: unknown case '%s'", optarg);
                goto out;
            }
            cc = (enum control_case)k;
            break;
        }
        case OPT_OUT: out_dir = optarg; break;
        case OPT_PLANT: plant_name = optarg; break;
        case OPT_KEYS: scenario_print_keys(stdout); goto out;
        case OPT_HELP: help_run(stdout); goto out;
        default: status = usage_error("run", "%s", "bad option"); goto out;
        }
    }
    if (rc != CAV_OK) {
        status = fail(diag_set(&d, rc, NULL, 0, NULL, "out of memory"), &d);
        goto out;
    }
    if (optind != argc - 1) {
        status = usage_error("run", "%s", optind >= argc ? "expected one SCENARIO file"
                                                         : "expected exactly one SCENARIO file");
        goto out;
    }
    if (!out_dir) {
        status = usage_error("run", "%s", "--out DIR is required");
        goto out;
    }
    const struct plant_factory *pf;
    if ((rc = plant_choose(plant_name, &pf, &d)) != CAV_OK) {
        status = fail(rc, &d);
        goto out;
    }
    struct scenario *s = malloc(sizeof *s);
    if (!s) {
        status = fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
        goto out;
    }
    if ((rc = load_with_overrides(s, argv[optind], &ol, &d)) != CAV_OK) {
        status = fail(rc, &d);
        goto out_s;
    }

    struct draw dr;
    if ((rc = draw_make(&dr, &s->p, s->p.seed)) != CAV_OK) {
        status = fail(diag_set(&d, rc, NULL, 0, NULL, "cannot make the draw"), &d);
        goto out_s;
    }
    struct run_dir *rd = malloc(sizeof *rd);
    if (!rd) {
        status = fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
        goto out_draw;
    }
    if ((rc = run_dir_open(rd, out_dir, &d)) != CAV_OK) {
        status = fail(rc, &d);
        goto out_rd;
    }
    struct run_result res, unc = { 0 };
    rc = experiment_run(&s->p, &dr, cc, pf, &rd->out, &res, &d);
    struct diag d2;
    diag_clear(&d2);
    int rc2 = run_dir_close(rd, &d2);
    if (rc == CAV_OK && rc2 != CAV_OK) {
        rc = rc2;
        d = d2;
    }
    if (rc == CAV_OK && cc != CASE_NONE)
        rc = experiment_run(&s->p, &dr, CASE_NONE, pf, NULL, &unc, &d);
    if (rc == CAV_OK)
        rc = run_output_write_params(out_dir, s, &d);
    if (rc != CAV_OK) {
        status = fail(rc, &d);
        goto out_rd;
    }
    struct run_summary sum = {
        .scenario = s->p.name, .plant = pf->name, .c = cc, .seed = s->p.seed,
        .gap_km = s->p.gap_km, .p_probe = s->p.p_probe, .p_actuator = s->p.p_actuator,
        .overrides = s->overrides, .res = res,
        .tts_unc_veh_h = cc == CASE_NONE ? res.tts_veh_h : unc.tts_veh_h,
    };
    sum.delay_ratio = cc == CASE_NONE ? 1.0
                                      : experiment_delay_ratio(res.tts_veh_h, sum.tts_unc_veh_h,
                                                               res.tts_min_veh_h);
    if ((rc = run_output_write_summary(out_dir, &sum, &d)) != CAV_OK) {
        status = fail(rc, &d);
        goto out_rd;
    }
    printf("%s %s case=%s seed=%llu: tts %.3f veh*h (min %.3f, uncontrolled %.3f), "
           "delay ratio %.4f, messages %lld -> %s\n",
           s->p.name, pf->name, control_case_name(cc), (unsigned long long)s->p.seed,
           res.tts_veh_h, res.tts_min_veh_h, sum.tts_unc_veh_h, sum.delay_ratio, res.messages,
           out_dir);
    if (fflush(stdout) != 0)
        status = EXIT_RUNTIME;
out_rd:
    free(rd);
out_draw:
    draw_release(&dr);
out_s:
    free(s);
out:
    override_free(&ol);
    return status;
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
        { "seed", required_argument, NULL, OPT_SEED },   { "set", required_argument, NULL, OPT_SET },
        { "out", required_argument, NULL, OPT_OUT },     { "runs", required_argument, NULL, OPT_RUNS },
        { "jobs", required_argument, NULL, OPT_JOBS },   { "shard", required_argument, NULL, OPT_SHARD },
        { "plant", required_argument, NULL, OPT_PLANT }, { "quiet", no_argument, NULL, OPT_QUIET },
        { "help", no_argument, NULL, OPT_HELP },
        /* testing only: write N jobs and half of the next, then die */
        { "stop-after-jobs", required_argument, NULL, OPT_STOP },
        { NULL, 0, NULL, 0 },
    };
    struct override_list ol = { 0, calloc((size_t)argc + 1, sizeof(char *)) };
    struct sweep_options o;
    sweep_options_default(&o);
    const char *plant_name = NULL;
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
        case OPT_PLANT: plant_name = optarg; break;
        case OPT_QUIET: o.progress = false; break;
        case OPT_HELP: help_sweep(stdout); goto out;
        default: status = usage_error("sweep", "%s", "bad option"); goto out;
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
    if ((rc = plant_choose(plant_name, &o.pf, &d)) != CAV_OK) {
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
    struct sweep_report rep = { 0 };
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
    override_free(&ol);
    return status;
}

/* ---- summarize, merge ---------------------------------------------------------------------- */

static int cmd_summarize(int argc, char **argv)
{
    static const struct option opts[] = {
        { "csv", no_argument, NULL, OPT_CSV },
        { "help", no_argument, NULL, OPT_HELP },
        { NULL, 0, NULL, 0 },
    };
    bool csv = false;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (c) {
        case OPT_CSV: csv = true; break;
        case OPT_HELP: help_summarize(stdout); return 0;
        default: return usage_error("summarize", "%s", "bad option");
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
        { "help", no_argument, NULL, OPT_HELP },
        { NULL, 0, NULL, 0 },
    };
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (c == OPT_HELP) {
            help_merge(stdout);
            return 0;
        }
        return usage_error("merge", "%s", "bad option");
    }
    if (argc - optind < 2)
        return usage_error("merge", "%s", "expected OUT.csv and at least one input");
    char cmdline[8192];
    join_argv(cmdline, sizeof cmdline, argc, argv);
    struct diag d;
    diag_clear(&d);
    int rc = sweep_merge(argv[optind], (const char *const *)argv + optind + 1,
                         argc - optind - 1, cmdline, &d);
    return rc == CAV_OK ? 0 : fail(rc, &d);
}

/* Commands that need the SUMO plant; filled in when it is built. */
static int cmd_needs_sumo(const char *name)
{
    fprintf(stderr, "cavsim: %s: requires the SUMO plant (not built)\n", name);
    return EXIT_INPUT;
}

int main(int argc, char **argv)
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
    /* subcommands see argv[0] = their name */
    if (strcmp(cmd, "run") == 0)
        return cmd_run(argc - 1, argv + 1);
    if (strcmp(cmd, "sweep") == 0)
        return cmd_sweep(argc - 1, argv + 1);
    if (strcmp(cmd, "summarize") == 0)
        return cmd_summarize(argc - 1, argv + 1);
    if (strcmp(cmd, "merge") == 0)
        return cmd_merge(argc - 1, argv + 1);
    /* ---- SUMO commands go here (compare, calibrate) ---- */
    if (strcmp(cmd, "compare") == 0 || strcmp(cmd, "calibrate") == 0)
        return cmd_needs_sumo(cmd);
    fprintf(stderr, "cavsim: unknown command '%s' (see 'cavsim --help')\n", cmd);
    return EXIT_INPUT;
}
