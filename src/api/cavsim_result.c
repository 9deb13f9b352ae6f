/*
 * cavsim_result.c - the end of a run through include/cavsim.h: the
 * references, params.ini and summary.csv (as `cavsim run` writes them),
 * and the result record read back by column; and the stop check wrapped
 * around the plant.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api_state.h"
#include "util/version.h"

/* ---- the plant with the stop check (plant/plant_stop.h) ---- */

/* The stop check of cavsim_set_stop, read when it is asked (one set during
 * a run acts from its next step); a stop is remembered for CAVSIM_EINTR. */
static int stop_now(void *ctx)
{
    struct cavsim_sim *sim = ctx;
    int n = sim->stop ? sim->stop(sim->stop_ctx) : 0;
    if (n != 0)
        sim->stopped = true; /* the layers below carry CAV_EIO; the interface says CAVSIM_EINTR */
    return n;
}

void api_stop_wrap(cavsim_sim *sim, const struct plant_factory *inner)
{
    /* wrapped even without a stop check: one set later acts from the next step */
    plant_stop_wrap(&sim->stopper, inner, stop_now, sim, sim->stop_where);
}

int api_tables_open(cavsim_sim *sim, struct diag *d)
{
    if (!sim->rd && !(sim->rd = malloc(sizeof *sim->rd)))
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = run_dir_open(sim->rd, sim->out_dir, d);
    sim->rd_open = rc == CAV_OK;
    return rc;
}

/* ---- the end of the run ---- */

void api_result_clear(cavsim_sim *sim)
{
    if (sim->have_row)
        csv_table_free(&sim->row);
    sim->have_row = false;
}

/* The record of params.ini: the case, the plant and its SUMO options. */
static void record_make(const cavsim_sim *sim, struct run_record *rec)
{
    const char *keys[RUN_RECORD_OPTS_MAX], *values[RUN_RECORD_OPTS_MAX];
    for (int i = 0; i < sim->n_opts; i++) {
        keys[i] = sim->opt_key[i];
        values[i] = sim->opt_val[i];
    }
    run_record_fill(rec, control_case_name(sim->c), sim->plant, sim->n_opts, keys, values);
}

/* The run's summary (as compare's runs make theirs). */
static void summary_make(cavsim_sim *sim)
{
    const struct params *p = &sim->run.p;
    const struct experiment_measurement *m = &sim->m;
    sim->sum = run_summary_of(p, sim->stopper.f.name, sim->c, m);
    sim->sum.scenario = p->name;
    sim->sum.overrides = sim->run.overrides;
    sim->sum.version = cavsim_version_string();
}

/* The summary row as text, read back into sim->row. */
static int row_make(cavsim_sim *sim, struct diag *d)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    struct csv_writer w;
    csv_writer_wrap(&w, f, "summary");
    result_columns_write_header(&w, RESULT_SUMMARY);
    result_columns_write_row(&w, RESULT_SUMMARY, &sim->sum);
    fclose(f);
    int rc = csv_parse_buffer(&sim->row, "summary", buf, len, false, d);
    free(buf);
    sim->have_row = rc == CAV_OK;
    return rc;
}

/* The files of a finished run: tables closed, params.ini, summary.csv. */
static int write_files(cavsim_sim *sim, int rc, struct diag *d)
{
    struct run_record *rec = malloc(sizeof *rec);
    if (!rec && rc == CAV_OK)
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rec)
        record_make(sim, rec);
    rc = run_output_finish(sim->rd_open ? sim->rd : NULL, rc, sim->out_dir[0] ? sim->out_dir : NULL,
                           &sim->run, rec, &sim->sum, d);
    sim->rd_open = false;
    free(rec);
    return rc;
}

int cavsim_finish(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (sim->finished) {
        snprintf(sim->err, sizeof sim->err, "%s", sim->finish_err);
        return sim->finish_rc;
    }
    if ((rc = api_need_state(sim)) != CAVSIM_OK)
        return rc;
    if (!experiment_session_done(sim->s))
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "the run is at step %d of %d: step it to its end first",
                            experiment_session_step_index(sim->s), sim->run.p.n_steps);
    struct diag d;
    diag_clear(&d);
    rc = experiment_session_finish(sim->s, &sim->m.res, &d);
    experiment_session_close(sim->s);
    sim->s = NULL;
    sim->refs = (struct experiment_refs)EXPERIMENT_REFS_UNKNOWN;
    if (rc == CAV_OK)
        rc = experiment_measure_refs(&sim->run.p, &sim->dr, sim->c, &sim->stopper.f, NULL,
                                     &sim->refs, &sim->m, &d);
    summary_make(sim);
    rc = write_files(sim, rc, &d);
    api_result_clear(sim);
    if (rc == CAV_OK)
        rc = row_make(sim, &d);
    sim->finished = true;
    rc = api_code(sim, rc);
    sim->finish_rc = rc;
    if (rc != CAV_OK)
        diag_format(&d, sim->err, sizeof sim->err);
    else
        sim->err[0] = '\0';
    snprintf(sim->finish_err, sizeof sim->finish_err, "%s", sim->err);
    return rc;
}

/* ---- the result record by column ---- */

int cavsim_result_count(void)
{
    const char *names[RESULT_COLUMNS_MAX + 1];
    return result_columns_names(RESULT_SUMMARY, names);
}

const char *cavsim_result_name(int k)
{
    static const char *const none = NULL;
    const char *names[RESULT_COLUMNS_MAX + 1];
    int n = result_columns_names(RESULT_SUMMARY, names);
    return k >= 0 && k < n ? names[k] : none; /* the names are the table's (static) */
}

int cavsim_result_index(const char *name)
{
    const char *names[RESULT_COLUMNS_MAX + 1];
    int n = result_columns_names(RESULT_SUMMARY, names);
    for (int k = 0; name && k < n; k++)
        if (strcmp(names[k], name) == 0)
            return k;
    return -1;
}

/* The text of column k of the finished run (finishing it if needed). */
static int result_field(cavsim_sim *sim, int k, const char **text)
{
    int rc = cavsim_finish(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (k < 0 || k >= sim->row.n_cols)
        return api_fail_msg(sim, CAVSIM_EINVAL, "result: no column %d (0..%d)", k,
                            sim->row.n_cols - 1);
    *text = csv_table_get(&sim->row, 0, k);
    return CAVSIM_OK;
}

int cavsim_result_text(cavsim_sim *sim, int k, char *buf, size_t size)
{
    const char *text = "";
    int rc = result_field(sim, k, &text);
    if (rc != CAVSIM_OK)
        return rc;
    if (!buf)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "result: no buffer (buf NULL)");
    if (strlen(text) >= size)
        return api_fail_msg(sim, CAVSIM_EINVAL, "result: column %s needs %zu bytes",
                            sim->row.header[k], strlen(text) + 1);
    memcpy(buf, text, strlen(text) + 1);
    return CAVSIM_OK;
}

/* Column name's exact value in s, or false for a text column. */
static bool summary_value(const struct run_summary *s, const char *name, double *v)
{
    const struct {
        const char *name;
        double value;
    } num[] = {
        {"seed", (double)s->seed},
        {"G_km", s->gap_km},
        {"p_p", s->p_probe},
        {"p_a", s->p_actuator},
        {"tts_veh_h", s->res.tts_veh_h},
        {"tts_min_veh_h", s->res.tts_min_veh_h},
        {"tts_unc_veh_h", s->tts_unc_veh_h},
        {"delay_ratio", s->delay_ratio},
        {"tts_free_veh_h", s->tts_free_veh_h},
        {"removable_ratio", s->removable_ratio},
        {"messages", (double)s->res.messages},
        {"rmse", s->res.rmse},
        {"veh_in", s->res.veh_in},
        {"veh_out", s->res.veh_out},
        {"queue_end_veh", s->res.queue_end_veh},
        {"fuel_kg", s->res.fuel_kg},
        {"co2_kg", s->res.co2_kg},
        {"fuel_ratio", s->fuel_ratio},
        {"co2_ratio", s->co2_ratio},
        {"wall_s", s->res.wall_s},
    };
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++)
        if (strcmp(num[i].name, name) == 0) {
            *v = num[i].value;
            return true;
        }
    return false;
}

int cavsim_result_value(cavsim_sim *sim, int k, double *value)
{
    const char *text = "";
    int rc = result_field(sim, k, &text);
    if (rc != CAVSIM_OK)
        return rc;
    if (!value)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "result: no place for the value (NULL)");
    if (!summary_value(&sim->sum, sim->row.header[k], value))
        return api_fail_msg(sim, CAVSIM_EINVAL, "result: column %s is text (cavsim_result_text)",
                            sim->row.header[k]);
    return CAVSIM_OK;
}
