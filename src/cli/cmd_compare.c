/*
 * cmd_compare.c - `cavsim compare`: the cases of one scenario on one draw
 * on both plants, the CTM then SUMO, into DIR/<plant>/<case>/ with
 * DIR/compare.csv, a row per run.  The whole directory is written into a
 * temporary and swapped in at the end; SIGINT or SIGTERM drops it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_common.h"
#include "cli/cli_stop.h"
#include "core/draw.h"
#include "experiment/experiment.h"
#include "io/result_columns.h"
#include "plant/plant_registry.h"
#include "plant/plant_stop.h"

/*
 * Run case cc of s on the draw dr and plant pf into dir: every per-step
 * table, params.ini and summary.csv (run_output_finish, as the library's
 * runs end).  refs: the references of dr on pf, run here (without output)
 * where not yet known and kept for the next case (experiment_measure).
 * Fills *sum; the caller prints.  Rows already written stay written on
 * error.
 */
static int run_to_dir(const struct scenario *s, const struct draw *dr, enum control_case cc,
                      const struct plant_factory *pf, const struct plant_choice *pc,
                      const char *dir, struct experiment_refs *refs, struct run_summary *sum,
                      struct diag *d)
{
    struct run_dir *rd = malloc(sizeof *rd);
    struct run_record *rec = malloc(sizeof *rec);
    int rc = rd && rec ? run_dir_open(rd, dir, d)
                       : diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc != CAV_OK) {
        free(rd);
        free(rec);
        return rc;
    }
    struct experiment_measurement m;
    rc = experiment_measure(&s->p, dr, cc, pf, &rd->sink, refs, &m, d);
    memset(sum, 0, sizeof *sum);
    if (rc == CAV_OK) {
        run_record_make(rec, cc, pf->name, pc);
        *sum = run_summary_of(&s->p, pf->name, cc, &m);
        sum->scenario = s->p.name;
        sum->overrides = s->overrides;
    }
    rc = run_output_finish(rd, rc, dir, s, rec, sum, d);
    free(rd);
    free(rec);
    return rc;
}

/* The run line of a compare's run (cli_run_line_print, as `cavsim run`'s). */
static void print_run(const struct scenario *s, const struct run_summary *sum, const char *dir)
{
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)s->p.seed);
    const struct cli_run_line l = {s->p.name,
                                   sum->plant,
                                   control_case_name(sum->c),
                                   seed,
                                   {sum->res.tts_veh_h, sum->res.tts_min_veh_h, sum->tts_unc_veh_h,
                                    sum->tts_free_veh_h, sum->delay_ratio, sum->removable_ratio,
                                    (double)sum->res.messages, sum->res.fuel_kg, sum->fuel_ratio,
                                    sum->res.co2_kg}};
    cli_run_line_print(stdout, &l, dir);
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
    int rc = cli_load_with_overrides(*s, path, ol, d);
    if (rc == CAV_OK && (rc = draw_make(dr, &(*s)->p, (*s)->p.seed)) != CAV_OK)
        diag_set(d, rc, NULL, 0, NULL, "cannot make the draw");
    return rc;
}

/* ---- compare -------------------------------------------------------------------------- */

/* The cases of a compare on one plant into ro's temporary, rows to w. */
static int compare_plant(const struct scenario *s, const struct draw *dr, struct run_args *a,
                         const char *plant, const struct run_out *ro, struct csv_writer *w,
                         struct diag *d)
{
    const struct plant_factory *pf = NULL;
    int rc = plant_open(&a->plant, plant, &pf, d);
    struct plant_stop_factory *sf = rc == CAV_OK ? malloc(sizeof *sf) : NULL;
    if (rc == CAV_OK && !sf)
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK) {
        plant_stop_wrap(sf, pf, cli_stop_check, NULL, ro->dir);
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
    for (int k = 0; rc == CAV_OK && k < plant_count(); k++) /* every plant, in order */
        rc = compare_plant(s, dr, a, plant_at(k)->name, ro, &w, d);
    struct diag d2;
    int rc2 = csv_writer_close(&w, &d2);
    if (rc == CAV_OK && rc2 != CAV_OK) {
        rc = rc2;
        *d = d2;
    }
    return rc;
}

int cmd_compare(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct run_args a = {
        {0, calloc((size_t)argc + 1, sizeof(char *))}, NULL, CASE_NONE, true, false, {0}};
    plant_choice_init(&a.plant);
    struct diag d;
    diag_clear(&d);
    if (!a.ol.kv)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int status = cli_parse_run_args(CLI_COMPARE, argc, argv, &a);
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
    for (int k = 0; rc == CAV_OK && k < plant_count(); k++) /* all checked before any file */
        rc = controller_check_plant(&s->p, plant_at(k)->name, plant_at(k)->caps.local_view, &d);
    struct cli_stop cs;
    cli_stop_begin(&cs);
    if (rc == CAV_OK && (rc = run_out_begin(ro, a.out_dir, RUN_OUT_COMPARE, &d)) == CAV_OK) {
        cli_note_stale(ro);
        rc = cli_run_out_end(ro, compare_into(s, &dr, &a, ro, &d), &d);
    }
    cli_stop_end(&cs);
    status = rc == CAV_OK ? 0 : cli_fail_or_signal(rc, &d);
    draw_release(&dr);
    free(ro);
    free(s);
out:
    override_free(&a.ol);
    return status;
}
