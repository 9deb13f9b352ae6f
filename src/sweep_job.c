/*
 * sweep_job.c - one job of a sweep and the rows it writes (see sweep_job.h).
 */
#include "sweep_job.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "draw.h"
#include "run_output.h"
#include "sweep_channel.h"

static void put_num_text(struct csv_writer *w, double v)
{
    char num[64];
    run_output_format_num(v, num, sizeof num);
    csv_field_str(w, num);
}

/* One row of a job: case c's result res on the draw of run `run` with
 * parameters p, against that draw's none run (unc) and its run without
 * waves (tts_free). */
void sweep_job_row(struct csv_writer *w, const char *plant, const struct params *p, int run,
                   enum control_case c, const struct run_result *res, const struct run_result *unc,
                   double tts_free, bool channel)
{
    double tts_unc = unc->tts_veh_h;
    /* case none is 1 by definition (tts == tts_unc), as the CLI writes it */
    double ratio =
        c == CASE_NONE ? 1.0 : experiment_delay_ratio(res->tts_veh_h, tts_unc, res->tts_min_veh_h);
    double removable = experiment_removable_ratio(res->tts_veh_h, tts_unc, tts_free);
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)p->seed);
    csv_field_str(w, plant);
    put_num_text(w, p->gap_km);
    put_num_text(w, p->p_probe);
    put_num_text(w, p->p_actuator);
    csv_field_int(w, run);
    csv_field_str(w, seed);
    csv_field_str(w, control_case_name(c));
    csv_field_num(w, res->tts_veh_h, 10);
    csv_field_num(w, res->tts_min_veh_h, 10);
    csv_field_num(w, ratio, 10);
    csv_field_num(w, tts_free, 10);
    csv_field_num(w, removable, 10); /* NaN: an empty field */
    csv_field_int(w, res->messages);
    csv_field_num(w, res->rmse, 10);
    csv_field_num(w, res->veh_in, 10);
    csv_field_num(w, res->veh_out, 10);
    csv_field_num(w, res->queue_end_veh, 10);
    csv_field_num(w, res->fuel_kg, 10); /* NaN (CTM): empty */
    csv_field_num(w, res->co2_kg, 10);
    csv_field_num(w, experiment_plain_ratio(res->fuel_kg, unc->fuel_kg), 10);
    csv_field_num(w, experiment_plain_ratio(res->co2_kg, unc->co2_kg), 10);
    csv_field_fixed(w, res->wall_s, 6);
    if (channel) { /* SWEEP_CHANNEL_COLUMNS */
        put_num_text(w, p->noise);
        put_num_text(w, p->p_loss);
        csv_field_int(w, p->latency_steps);
        csv_field_str(w, p->observer);
    }
    csv_row_end(w);
}

/* The label of a job's run of case `what` (plant_factory.label). */
static int label_run(const struct plant_factory *pf, const struct params *p, int run,
                     const char *what, struct diag *d)
{
    char label[160];
    snprintf(label, sizeof label, "G%g_pp%g_pa%g_run%d/%s", p->gap_km, p->p_probe, p->p_actuator,
             run, what);
    return plant_factory_label(pf, label, d);
}

/* Run job idx and write its rows (one per grid case) to w.  The draw
 * without waves runs first (case none, no row of its own).  With a reuse
 * slot (NULL: none), the runs it holds for this draw are not run again;
 * their rows say wall_s 0. */
int sweep_job_run(const struct scenario *s, const struct sweep_plan *js,
                  const struct plant_factory *pf, long idx, struct sweep_reuse *reuse,
                  struct csv_writer *w, struct diag *d)
{
    const struct sweep_grid *g = js->g;
    struct sweep_job j = sweep_plan_job(js, idx);
    struct params p = s->p;
    p.gap_km = g->gap_km[j.i_gap];
    p.p_probe = g->p_probe[j.i_probe];
    p.p_actuator = g->p_actuator[j.i_act];
    p.seed = draw_run_seed(s->p.seed, j.run);
    sweep_channel_apply(g, j.i_chan, &p);
    struct draw dr;
    int rc = draw_make(&dr, &p, p.seed);
    if (rc != CAV_OK)
        return diag_set(d, rc, NULL, 0, NULL, "cannot make the draw of run %d: %s", j.run,
                        cav_strerror(rc));
    double tts_free = NAN;
    struct run_result unc = {.tts_veh_h = NAN, .fuel_kg = NAN, .co2_kg = NAN};
    struct sweep_reuse *r = reuse ? &reuse[j.i_chan] : NULL;
    bool reused = r && r->run == j.run;
    if (reused) {
        tts_free = r->tts_free;
    } else {
        rc = label_run(pf, &p, j.run, "nowaves", d);
        if (rc == CAV_OK)
            rc = experiment_free_tts(&p, &dr, pf, &tts_free, d);
        if (r && rc == CAV_OK)
            *r = (struct sweep_reuse){.run = j.run, .tts_free = tts_free};
    }
    for (int k = 0; rc == CAV_OK && k < g->n_cases; k++) {
        struct run_result res;
        if (g->cases[k] == CASE_NONE && reused && r->have_none) {
            res = r->none;
            res.wall_s = 0.0;
        } else if ((rc = label_run(pf, &p, j.run, control_case_name(g->cases[k]), d)) != CAV_OK ||
                   (rc = experiment_run(&p, &dr, g->cases[k], pf, NULL, &res, d)) != CAV_OK) {
            break;
        } else if (g->cases[k] == CASE_NONE && r) {
            r->have_none = true;
            r->none = res;
        }
        if (g->cases[k] == CASE_NONE)
            unc = res;
        sweep_job_row(w, pf->name, &p, j.run, g->cases[k], &res, &unc, tts_free,
                      sweep_grid_has_channel(g));
    }
    draw_release(&dr);
    return rc;
}

struct sweep_reuse *sweep_job_reuse_new(const struct plant_factory *pf, long n_chan)
{
    struct sweep_reuse *reuse = NULL;
    if (pf->uncontrolled_ignores_cavs && (reuse = malloc((size_t)n_chan * sizeof *reuse)))
        for (long i = 0; i < n_chan; i++)
            reuse[i].run = -1;
    return reuse;
}
