/*
 * cavsim.c - the command-line program: main(), the dispatch of a command
 * from its table, and the commands run, compare, sweep, summarize, merge
 * and calibrate.  Their options, help and the parsing are cli_options.h's
 * (one table), the plant and the trust rule cli_plant.h's, the stop at a
 * signal cli_stop.h's.  Every diagnostic from below is printed here, as
 * one line "cavsim: file:line: field: reason".
 *
 * Exit status: 0 success; 2 bad input (usage, scenario, override, a
 * conflicting sweep file); 1 runtime failure (I/O, plant, memory);
 * 128 + signal when a run, compare or sweep is interrupted.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/diag.h"
#include "core/draw.h"
#include "experiment/experiment.h"
#include "core/params.h"
#include "core/corridor.h"
#include "plant/calibrate.h"
#include "cli/cli_options.h"
#include "control/controller.h"
#include "cli/cli_ring.h"
#include "cli/cli_plant.h"
#include "cli/cli_stop.h"
#include "plant/plant_ctm.h"
#include "io/run_output.h"
#include "util/safefile.h"
#include "io/scenario.h"
#include "batch/summarize.h"
#include "batch/sweep.h"
#include "util/version.h"

#include <cavsim.h>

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

/* ---- run --------------------------------------------------------------------------- */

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

/*
 * An option that sets a scenario key (--seed N: seed=N; --set key=value)
 * goes into ol, a SUMO option into pc (either may be NULL for a command
 * without them).  Returns true if o was one of them, with *rc its result.
 */
static bool shared_option(enum cli_opt id, const char *value, struct override_list *ol,
                          struct plant_choice *pc, int *rc, struct diag *d)
{
    const struct cli_option *o = &cli_options[id];
    if (o->scenario_key && ol) {
        *rc = override_add(ol, o->scenario_key[0] ? o->scenario_key : NULL, value);
        if (*rc != CAV_OK)
            diag_set(d, *rc, NULL, 0, NULL, "out of memory");
        return true;
    }
    if (o->sumo && pc) {
        *rc = cli_plant_option(pc, o, value, d);
        return true;
    }
    return false;
}

/* The whole command line, for the sweep's sidecar. */
static void join_argv(char *buf, size_t size, int argc, char **argv)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < argc && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? " " : "", argv[i]);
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
    *sum = run_summary_of(&s->p, pf->name, cc, &m);
    sum->scenario = s->p.name;
    sum->overrides = s->overrides;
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

static int parse_run_args(enum cli_command cmd, int argc, char **argv, struct run_args *a)
{
    struct cli_parser cp;
    cli_parser_init(&cp, cmd, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (shared_option(id, v, &a->ol, &a->plant, &rc, &d)) {
            if (rc != CAV_OK)
                return fail(rc, &d);
            continue;
        }
        switch (id) {
        case CLI_OPT_CASE: {
            int k = control_case_parse(v);
            if (k < 0)
                return cli_usage_error(cmd, "--case: unknown case '%s' (" CONTROL_CASES_LIST ")",
                                       v);
            a->cc = (enum control_case)k;
            a->all_cases = false;
            a->case_seen = true;
            break;
        }
        case CLI_OPT_OUT: a->out_dir = v; break;
        case CLI_OPT_PLANT: a->plant.name = v; break;
        case CLI_OPT_KEYS: scenario_print_keys(stdout); return 0;
        default: return EXIT_INPUT; /* defensive: an option of the table not handled */
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(cmd, "%s", "expected exactly one SCENARIO file");
    if (!a->out_dir)
        return cli_usage_error(cmd, "%s", "--out DIR is required");
    if (!a->out_dir[0])
        return cli_usage_error(cmd, "%s", "--out: expected a directory, got an empty path");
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
    if (rc == CAV_OK && stop_signal_caught())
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
    return stop_signal_caught() ? 128 + stop_signal_caught() : status;
}

/* ---- run, through the public interface (include/cavsim.h) ---- */

/* The plant cavsim run asks for (plant_choose's rule), checked as there. */
static int run_plant_name(const struct plant_choice *pc, const char **name, struct diag *d)
{
    *name = pc->name ? pc->name : pc->sumo_option_seen ? "sumo" : "ctm";
    if (strcmp(*name, "ctm") == 0 && pc->sumo_option_seen)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "SUMO options given with --plant ctm");
    if (strcmp(*name, "ctm") != 0 && strcmp(*name, "sumo") != 0)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "unknown plant '%s' (ctm or sumo)",
                        *name);
    return CAV_OK;
}

/* sim's plant: pc's, its SUMO options as "key=value" in the order applied. */
static int run_set_plant(cavsim_sim *sim, const char *name, const struct plant_choice *pc)
{
    char *kv[RUN_RECORD_OPTS_MAX];
    int n = 0, rc = CAVSIM_OK;
    for (int i = 0; i < pc->n_opts && rc == CAVSIM_OK; i++) {
        size_t len = strlen(pc->opt_key[i]) + strlen(pc->opt_val[i]) + 2;
        if (!(kv[n] = malloc(len)))
            rc = CAVSIM_ENOMEM;
        else
            snprintf(kv[n++], len, "%s=%s", pc->opt_key[i], pc->opt_val[i]);
    }
    if (rc == CAVSIM_OK)
        rc = cavsim_set_plant(sim, name, (const char *const *)kv, n);
    for (int i = 0; i < n; i++)
        free(kv[i]);
    return rc;
}

static int run_stop_check(void *ctx)
{
    (void)ctx;
    return stop_signal_caught();
}

/* The line cavsim run prints of sim's finished run into line. */
static void run_line(cavsim_sim *sim, const char *dir, char *line, size_t size)
{
    char text[4][256];
    const char *tname[4] = {"scenario", "plant", "case", "seed"};
    const char *vname[9] = {"tts_veh_h",      "tts_min_veh_h", "tts_unc_veh_h",
                            "tts_free_veh_h", "delay_ratio",   "removable_ratio",
                            "messages",       "fuel_kg",       "fuel_ratio"};
    double v[10];
    for (int k = 0; k < 4; k++)
        if (cavsim_result_text(sim, cavsim_result_index(tname[k]), text[k], sizeof text[k]) != 0)
            text[k][0] = '\0';
    for (int k = 0; k < 9; k++)
        if (cavsim_result_value(sim, cavsim_result_index(vname[k]), &v[k]) != 0)
            v[k] = NAN;
    if (cavsim_result_value(sim, cavsim_result_index("co2_kg"), &v[9]) != 0)
        v[9] = NAN;
    char removable[32] = "n/a";
    if (!isnan(v[5]))
        snprintf(removable, sizeof removable, "%.4f", v[5]);
    char fuel[96] = "";
    if (!isnan(v[7]))
        snprintf(fuel, sizeof fuel, ", fuel %.1f kg (ratio %.4f), CO2 %.1f kg", v[7], v[8], v[9]);
    snprintf(line, size,
             "%s %s case=%s seed=%s: tts %.3f veh*h (min %.3f, uncontrolled %.3f, no waves "
             "%.3f), delay ratio %.4f, removable ratio %s, messages %lld%s -> %s\n",
             text[0], text[1], text[2], text[3], v[0], v[1], v[2], v[3], v[4], removable,
             (long long)v[6], fuel, dir);
}

/* A failed run: its directory dropped (run_out_abort), sim's message
 * printed with the temporary's name as DIR's (run_out_rename_diag) and
 * what the abort adds; the exit status (128 + N after signal N). */
static int run_fail(int rc, const char *msg, struct run_out *ro)
{
    struct diag tail;
    diag_clear(&tail);
    run_out_abort(ro, &tail); /* tail.reason: what it says of the old DIR */
    size_t n = strlen(ro->tmp);
    if (ro->had_old && strncmp(msg, ro->tmp, n) == 0)
        fprintf(stderr, "cavsim: %s%s%s\n", ro->dir, msg + n, tail.reason);
    else
        fprintf(stderr, "cavsim: %s%s\n", msg, tail.reason);
    return stop_signal_caught() ? 128 + stop_signal_caught() : exit_code_of(rc);
}

/* Case cc of sim into ro's temporary, swapped in at the end; the exit status. */
static int run_into(cavsim_sim *sim, const struct run_args *a, struct run_out *ro, struct diag *d)
{
    char *line = malloc(2 * RUN_DIR_PATH_MAX);
    int rc = line ? cavsim_set_output_dir(sim, ro->tmp) : CAVSIM_ENOMEM;
    if (rc == CAVSIM_OK)
        rc = cavsim_set_stop(sim, run_stop_check, NULL, ro->dir);
    if (rc == CAVSIM_OK)
        rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, control_case_name(a->cc), NULL);
    if (rc == CAVSIM_OK && (rc = cavsim_run(sim)) == CAVSIM_OK)
        run_line(sim, ro->dir, line, 2 * RUN_DIR_PATH_MAX);
    char msg[1200];
    snprintf(msg, sizeof msg, "%s",
             rc == CAVSIM_ENOMEM && !line ? "out of memory" : cavsim_errmsg(sim));
    cavsim_close(&sim); /* the tables and SUMO closed before the swap */
    if (rc != CAVSIM_OK) {
        free(line);
        return run_fail(rc, msg, ro);
    }
    rc = run_out_end(ro, rc, d);
    if (rc == CAV_OK) {
        fputs(line, stdout);
        fflush(stdout);
    }
    free(line);
    return rc == CAV_OK ? 0 : fail_or_signal(rc, d);
}

/*
 * The run of `cavsim run`: the record of path (its #@run lines) taken in,
 * then case a->cc of sim into a fresh temporary beside the output
 * directory, swapped in at the end.  Closes sim.  Returns an exit status;
 * its line is printed.
 */
static int run_command(const char *prog, int argc, char **argv, char **typed, struct run_args *a,
                       cavsim_sim *sim, struct run_record *rec, struct diag *d)
{
    const char *path = argv[optind], *plant = NULL;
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
    if (rc == CAV_OK && rf.n > 0) {
        cavsim_close(&sim);
        return refuse_file_options(prog, argc, typed, path, rec, &rf);
    }
    if (rc == CAV_OK && (rc = run_plant_name(&a->plant, &plant, d)) == CAV_OK &&
        (rc = run_set_plant(sim, plant, &a->plant)) != CAVSIM_OK) { /* before any file */
        fprintf(stderr, "cavsim: %s\n", cavsim_errmsg(sim));
        cavsim_close(&sim);
        return exit_code_of(rc);
    }
    if (rc == CAV_OK && (rc = cavsim_set_output_dir(sim, a->out_dir)) != CAVSIM_OK) {
        fprintf(stderr, "cavsim: %s\n", cavsim_errmsg(sim));
        cavsim_close(&sim);
        return exit_code_of(rc);
    }
    struct run_out *ro = malloc(sizeof *ro);
    if (!ro)
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    struct cli_stop cs;
    cli_stop_begin(&cs);
    int status = -1;
    if (rc == CAV_OK && (rc = run_out_begin(ro, a->out_dir, RUN_OUT_RUN, d)) == CAV_OK) {
        note_stale(ro);
        status = run_into(sim, a, ro, d);
        sim = NULL;
    }
    cavsim_close(&sim);
    cli_stop_end(&cs);
    free(ro);
    if (status >= 0)
        return status;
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
    int status = typed ? parse_run_args(CLI_RUN, argc, argv, &a)
                       : fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    if (status >= 0)
        goto out;
    /* a params.ini says how its run was made: case, plant, SUMO options */
    struct run_record *rec = calloc(1, sizeof *rec);
    cavsim_sim *sim = NULL;
    char err[1200];
    int rc = rec ? cavsim_open(argv[optind], NULL, (const char *const *)a.ol.kv, a.ol.n, &sim, err,
                               sizeof err)
                 : CAVSIM_ENOMEM;
    if (rc == CAVSIM_OK)
        status = run_command(prog, argc, argv, typed, &a, sim, rec, &d);
    else
        status = (fprintf(stderr, "cavsim: %s\n", rec ? err : "out of memory"), exit_code_of(rc));
    plant_choice_release(&a.plant);
    free(rec);
out:
    free(typed);
    override_free(&a.ol);
    return status;
}

/* ---- compare -------------------------------------------------------------------------- */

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
        if (c != CASE_NONE && c != (int)a->cc && !(a->all_cases && c < CASE_PAPER_COUNT))
            continue; /* all cases: the paper's five (detectors only when named) */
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
    int status = parse_run_args(CLI_COMPARE, argc, argv, &a);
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
    if (rc == CAV_OK) /* it runs the CTM, then SUMO: checked on both before any file */
        rc = controller_check_plant(&s->p, plant_ctm_factory.name, plant_ctm_factory.has_local_view,
                                    &d);
    if (rc == CAV_OK)
        rc = controller_check_plant(&s->p, "sumo", true, &d);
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

/* A corridor's measured bottlenecks as the scenario lines that use them. */
static void print_corridor_lines(const char *out_path, const struct sumo_corridor_calibration *cal)
{
    printf("calibration written to %s\n", out_path);
    if (cal->has_merge)
        printf("; on-ramp 1's merge at %.2f km on SUMO: capacity %.0f veh/h, discharge %.0f "
               "veh/h (drop %.3f), ramp %.0f veh/h\nmerge_priority = %.3f\n",
               cal->merge.x_km, cal->merge.capacity_vehh, cal->merge.discharge_vehh,
               1.0 - cal->merge.discharge_vehh / cal->merge.capacity_vehh, cal->merge.ramp_vehh,
               cal->merge.main_share);
    if (cal->has_drop) {
        printf("; the %d -> %d lane drop at %.2f km on SUMO: capacity %.0f veh/h, discharge "
               "%.0f veh/h (drop %.3f)\n",
               cal->drop.lanes_up, cal->drop.lanes_down, cal->drop.x_km, cal->drop.capacity_vehh,
               cal->drop.discharge_vehh, 1.0 - cal->drop.discharge_vehh / cal->drop.capacity_vehh);
        if (isnan(cal->alpha_fit))
            printf("; no alpha in [0, 1] gives that drop on the CTM\n");
        else
            printf("alpha = %.3f\n", cal->alpha_fit);
    }
    if (!cal->has_merge && !cal->has_drop)
        printf("; the corridor has no on-ramp and no lane drop: nothing measured\n");
}

/* Calibrate a corridor (its bottlenecks) or the paper's segment into f. */
static int calibrate_into(const struct plant_choice *pc, const struct params *p, FILE *f,
                          const char *out_path, struct diag *d)
{
    if (corridor_active(p)) {
        struct sumo_corridor_calibration cc;
        int rc = sumo_calibrate_corridor(&pc->sumo, p, f, &cc, d);
        if (rc == CAV_OK)
            print_corridor_lines(out_path, &cc);
        return rc;
    }
    struct sumo_calibration cal;
    int rc = sumo_calibrate(&pc->sumo, p, f, &cal, d);
    if (rc != CAV_OK)
        return rc;
    printf("calibration written to %s (capacity %.0f veh/h, discharge %.0f veh/h, jam %.0f "
           "veh/km, head %.1f km/h)\n",
           out_path, cal.capacity_vehh, cal.discharge_vehh, cal.jam_density, cal.head_speed_kmh);
    print_pass_table(&cal);
    return CAV_OK;
}

/* Parse calibrate's options into pc and *out_path; -1 to go on, else an exit status. */
static int parse_calibrate_args(int argc, char **argv, struct plant_choice *pc,
                                const char **out_path)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_CALIBRATE, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (shared_option(id, v, NULL, pc, &rc, &d)) {
            if (rc != CAV_OK)
                return fail(rc, &d);
        } else if (id == CLI_OPT_OUT) {
            *out_path = v;
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (argc - optind > 1)
        return cli_usage_error(CLI_CALIBRATE, "%s", "expected at most one SCENARIO file");
    if (!*out_path)
        return cli_usage_error(CLI_CALIBRATE, "%s", "--out FILE.csv is required");
    return -1;
}

static int cmd_calibrate(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct plant_choice pc;
    plant_choice_init(&pc);
    const char *out_path = NULL;
    int status = parse_calibrate_args(argc, argv, &pc, &out_path);
    if (status >= 0)
        return status;
    struct diag d;
    diag_clear(&d);
    struct scenario *s = malloc(sizeof *s);
    if (!s)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int rc = scenario_load(s, optind < argc ? argv[optind] : "scenarios/paper.ini", &d);
    if (rc == CAV_OK && corridor_active(&s->p) && pc.sumo.net_given) /* before FILE is touched */
        rc = diag_set(&d, CAV_EINVAL, pc.sumo.net_path, 0, "sumo-net",
                      "calibrate on a corridor runs the corridor's own network: leave out "
                      "--sumo-net");
    FILE *f = NULL;
    if (rc == CAV_OK && !(f = safefile_fopen(out_path, SAFEFILE_TRUNCATE, &d)))
        rc = CAV_EIO;
    if (rc == CAV_OK)
        rc = calibrate_into(&pc, &s->p, f, out_path, &d);
    if (f && fclose(f) != 0 && rc == CAV_OK)
        rc = diag_set(&d, CAV_EIO, out_path, 0, NULL, "write failed: %s", strerror(errno));
    free(s);
    if (rc != CAV_OK)
        return fail(rc, &d);
    return 0;
}

/* ---- sweep ----------------------------------------------------------------------------- */

static int parse_positive(const char *opt, const char *text, int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < 1 || v > 1000000) {
        fprintf(stderr, "cavsim: sweep: %s: expected a whole number from 1 to 1000000, got '%s'\n",
                opt, text);
        return EXIT_INPUT;
    }
    *out = (int)v;
    return 0;
}

/* One of sweep's own options into o; 0 to go on, else an exit status. */
static int sweep_option(enum cli_opt id, const char *v, struct sweep_options *o,
                        struct plant_choice *plant, struct diag *d)
{
    int rc;
    switch (id) {
    case CLI_OPT_OUT: o->out_path = v; return 0;
    case CLI_OPT_RUNS: return parse_positive("--runs", v, &o->runs);
    case CLI_OPT_JOBS: return parse_positive("--jobs", v, &o->jobs);
    case CLI_OPT_SHARD:
        rc = sweep_parse_shard(v, &o->shard_k, &o->shard_m, d);
        return rc == CAV_OK ? 0 : fail(rc, d);
    case CLI_OPT_STOP_AFTER_JOBS: o->stop_after_jobs = atoi(v); return 0;
    case CLI_OPT_PLANT: plant->name = v; return 0;
    case CLI_OPT_QUIET: o->progress = false; return 0;
    case CLI_OPT_FILL_IN: o->fill_in = true; return 0;
    default: return EXIT_INPUT; /* defensive: an option of the table not handled */
    }
}

/* Parse sweep's options; -1 to go on, else an exit status (its line printed). */
static int parse_sweep_args(int argc, char **argv, struct override_list *ol,
                            struct sweep_options *o, struct plant_choice *plant)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_SWEEP, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK, status;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (shared_option(id, v, ol, plant, &rc, &d)) {
            if (rc != CAV_OK)
                return fail(rc, &d);
        } else if ((status = sweep_option(id, v, o, plant, &d)) != 0) {
            return status;
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(CLI_SWEEP, "%s", "expected exactly one SCENARIO file");
    if (!o->out_path)
        return cli_usage_error(CLI_SWEEP, "%s", "--out FILE.csv is required");
    if (!o->out_path[0])
        return cli_usage_error(CLI_SWEEP, "%s", "--out: expected a file, got an empty path");
    return -1;
}

/* SUMO's own outputs of a sweep: FILE.sumo/ beside FILE.csv. */
static int sweep_output_root(struct plant_choice *plant, const char *out_path, struct diag *d)
{
    size_t stem = strlen(out_path);
    if (stem > 4 && strcmp(out_path + stem - 4, ".csv") == 0)
        stem -= 4;
    if (snprintf(plant->sumo.output_root, sizeof plant->sumo.output_root, "%.*s.sumo", (int)stem,
                 out_path) >= (int)sizeof plant->sumo.output_root)
        return diag_set(d, CAV_EINVAL, out_path, 0, NULL, "path too long");
    return CAV_OK;
}

/* The sweep of s (loaded from path with ol) by o; an exit status, its line printed. */
static int sweep_command(int argc, char **argv, const struct override_list *ol,
                         struct sweep_options *o, struct diag *d)
{
    struct scenario *s = malloc(sizeof *s);
    char *cmdline = malloc(8192);
    if (!s || !cmdline) {
        free(s);
        free(cmdline);
        return fail(diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), d);
    }
    join_argv(cmdline, 8192, argc, argv);
    o->command_line = cmdline;
    struct sweep_report rep = {0};
    int status = 0, rc = load_with_overrides(s, argv[optind], ol, d);
    if (rc == CAV_OK)
        rc = sweep_run(s, o, &rep, d);
    if (rc != CAV_OK)
        status = rep.signal && rc == CAV_EIO ? (fail(rc, d), 128 + rep.signal) : fail(rc, d);
    else if (o->progress)
        fprintf(stderr, "sweep: %s complete: %ld jobs (%ld run now, %ld already there)\n",
                o->out_path, rep.jobs_total, rep.jobs_done, rep.jobs_skipped);
    free(s);
    free(cmdline);
    return status;
}

static int cmd_sweep(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct override_list ol = {0, calloc((size_t)argc + 1, sizeof(char *))};
    struct sweep_options o;
    sweep_options_default(&o);
    struct plant_choice plant;
    plant_choice_init(&plant);
    struct diag d;
    diag_clear(&d);
    if (!ol.kv)
        return fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int status = parse_sweep_args(argc, argv, &ol, &o, &plant);
    if (status < 0) {
        int rc;
        if ((rc = sweep_output_root(&plant, o.out_path, &d)) == CAV_OK &&
            (rc = plant_choose(&plant, &o.pf, &d)) == CAV_OK)
            status = sweep_command(argc, argv, &ol, &o, &d);
        else
            status = fail(rc, &d);
    }
    plant_choice_release(&plant);
    override_free(&ol);
    return status;
}

/* ---- summarize, merge ---------------------------------------------------------------------- */

static int cmd_summarize(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_SUMMARIZE, argc, argv);
    struct summarize_options o = {false, -1, NULL};
    const char *v;
    int id;
    while ((id = cli_next(&cp, &v)) >= 0) {
        o.csv |= id == CLI_OPT_CSV;
        if (id != CLI_OPT_AGAINST)
            continue;
        o.against = control_case_parse(v); /* a case, or a controller's name */
        o.against_controller = o.against < 0 && controller_find_variant(v) ? v : NULL;
        if (o.against < 0 && !o.against_controller)
            return cli_usage_error(CLI_SUMMARIZE, "--against: not a case: %s, nor a controller", v);
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(CLI_SUMMARIZE, "%s", "expected exactly one FILE.csv");
    struct diag d;
    diag_clear(&d);
    int rc = summarize_file_opts(argv[optind], &o, stdout, &d);
    return rc == CAV_OK ? 0 : fail(rc, &d);
}

static int cmd_merge(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_MERGE, argc, argv);
    const char *v;
    int id;
    while ((id = cli_next(&cp, &v)) >= 0)
        ; /* merge has no option but --help */
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (argc - optind < 2)
        return cli_usage_error(CLI_MERGE, "%s", "expected OUT.csv and at least one input");
    for (int k = optind; k < argc; k++)
        if (!argv[k][0])
            return cli_usage_error(CLI_MERGE, "%s", "expected file names, got an empty path");
    char cmdline[8192];
    join_argv(cmdline, sizeof cmdline, argc, argv);
    struct diag d;
    diag_clear(&d);
    int rc = sweep_merge(argv[optind], (const char *const *)argv + optind + 1, argc - optind - 1,
                         cmdline, &d);
    return rc == CAV_OK ? 0 : fail(rc, &d);
}

/* The commands, in the order of enum cli_command (their names and help: cli_commands[]);
 * each sees argv[0] = its name, prog the program's. */
static int (*const command_handler[CLI_COMMAND_COUNT])(const char *prog, int argc, char **argv) = {
    [CLI_RUN] = cmd_run,        [CLI_SWEEP] = cmd_sweep,     [CLI_SUMMARIZE] = cmd_summarize,
    [CLI_MERGE] = cmd_merge,    [CLI_COMPARE] = cmd_compare, [CLI_CALIBRATE] = cmd_calibrate,
    [CLI_RING] = cli_ring_main,
};

/* The subcommand of argv[1], or the help/version of cavsim itself. */
static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        cli_help_main(stderr);
        return EXIT_INPUT;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        cli_help_main(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("cavsim %s (commit %s)\n", cavsim_version(), cavsim_commit());
        return 0;
    }
    int k = cli_command_find(cmd);
    if (k >= 0)
        return command_handler[k](argv[0], argc - 1, argv + 1);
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
