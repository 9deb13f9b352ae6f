/*
 * sweep_job.c - one job of a sweep and the rows it writes (see sweep_job.h).
 */
#include "batch/sweep_job.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "control/controller.h"
#include "core/draw.h"
#include "io/result_columns.h"
#include "batch/sweep_channel.h"

void sweep_job_row(struct csv_writer *w, const char *plant, const struct params *p, int run,
                   enum control_case c, const struct experiment_measurement *m, bool channel,
                   const char *controller)
{
    struct run_summary row = run_summary_of(p, plant, c, m);
    row.run = run;
    if (controller)
        row.controller = controller;
    result_columns_write_row(w, sweep_format_layout(channel, controller != NULL), &row);
}

/* The parameters and the draw of job j of plan js; CAV_OK or the draw's error. */
static int job_draw(const struct scenario *s, const struct sweep_grid *g, struct sweep_job j,
                    struct params *p, struct draw *dr, struct diag *d)
{
    *p = s->p;
    const char *variant = sweep_controller_of(g, j.i_chan);
    if (variant) {
        int rc = scenario_controller_params(s, variant, p, d);
        if (rc != CAV_OK)
            return rc;
    }
    p->gap_km = g->gap_km[j.i_gap];
    p->p_probe = g->p_probe[j.i_probe];
    p->p_actuator = g->p_actuator[j.i_act];
    p->seed = draw_run_seed(s->p.seed, j.run);
    sweep_channel_apply(g, j.i_chan, p);
    int rc = draw_make(dr, p, p->seed);
    if (rc != CAV_OK)
        return diag_set(d, rc, NULL, 0, NULL, "cannot make the draw of run %d: %s", j.run,
                        cav_strerror(rc));
    return CAV_OK;
}

/* Run job idx and write its rows (one per grid case) to w.  The draw
 * without waves runs first (case none, no row of its own), then the grid's
 * cases, none first (the scenario reader requires it), each measured against the
 * draw's references (experiment_measure).  With a reuse slot (NULL: none),
 * the runs it holds for this draw are not run again; their rows say
 * wall_s 0. */
int sweep_job_run(const struct scenario *s, const struct sweep_plan *js,
                  const struct plant_factory *pf, long idx, struct sweep_reuse *reuse,
                  struct csv_writer *w, struct diag *d)
{
    const struct sweep_grid *g = js->g;
    struct sweep_job j = sweep_plan_job(js, idx);
    struct params p;
    struct draw dr;
    int rc = job_draw(s, g, j, &p, &dr, d);
    if (rc != CAV_OK)
        return rc;
    char prefix[160];
    snprintf(prefix, sizeof prefix, "G%g_pp%g_pa%g_run%d", p.gap_km, p.p_probe, p.p_actuator,
             j.run);
    struct experiment_refs refs = EXPERIMENT_REFS_UNKNOWN;
    /* the controllers of a channel setting share its slot (innermost index) */
    bool per_draw = pf->uncontrolled_ignores_cavs;
    struct sweep_reuse *r =
        reuse ? &reuse[per_draw ? j.i_chan / sweep_controller_points(g) : 0] : NULL;
    long key = per_draw ? j.run : idx / sweep_controller_points(g);
    bool reused = r && r->key == key;
    if (reused) {
        refs.tts_free_veh_h = r->tts_free;
        refs.have_free = true;
    } else if (plant_factory_drawn_waves_act(pf, &p)) {
        char label[200];
        snprintf(label, sizeof label, "%s/nowaves", prefix);
        rc = plant_factory_label(pf, label, d);
        if (rc == CAV_OK)
            rc = experiment_free_tts(&p, &dr, pf, &refs.tts_free_veh_h, d);
        refs.have_free = rc == CAV_OK;
    } /* else case none, first, is the run without waves too (experiment_measure_refs) */
    for (int k = 0; rc == CAV_OK && k < g->n_cases; k++) {
        enum control_case c = g->cases[k];
        struct experiment_measurement m;
        if (c == CASE_NONE && reused && r->have_none) {
            m.res = r->none;
            m.res.wall_s = 0.0;
            experiment_refs_take_unc(&refs, &m.res);
            experiment_ratios(c, &refs, &m);
        } else if ((rc = experiment_measure_labelled(&p, &dr, c, pf, NULL, prefix, &refs, &m, d)) !=
                   CAV_OK) {
            break;
        } else if (c == CASE_NONE && r) {
            *r = (struct sweep_reuse){.key = key, .tts_free = refs.tts_free_veh_h};
            r->have_none = true;
            r->none = m.res;
        }
        sweep_job_row(w, pf->name, &p, j.run, c, &m, sweep_grid_has_channel(g),
                      sweep_controller_of(g, j.i_chan));
    }
    draw_release(&dr);
    return rc;
}

long sweep_job_group(const struct plant_factory *pf, const struct sweep_grid *g)
{
    if (pf->uncontrolled_ignores_cavs || g->n_controller < 2)
        return 1;
    for (int i = 0; i < g->n_controller; i++)
        if (controller_find_variant(g->controller[i])->signs)
            return 1;
    return g->n_controller;
}

struct sweep_reuse *sweep_job_reuse_new(const struct plant_factory *pf, const struct sweep_plan *js)
{
    long n = pf->uncontrolled_ignores_cavs ? js->n_chan : sweep_job_group(pf, js->g) > 1 ? 1 : 0;
    struct sweep_reuse *reuse = n > 0 ? malloc((size_t)n * sizeof *reuse) : NULL;
    for (long i = 0; reuse && i < n; i++)
        reuse[i].key = -1;
    return reuse;
}
