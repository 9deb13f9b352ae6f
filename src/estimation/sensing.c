/*
 * sensing.c - the sensing stage on a real channel (see sensing.h).
 *
 * The sets are those of the paper (trigger.c), in its two stages: the base
 * set reports and what has arrived is fused; the adaptive trigger reads
 * the estimate and switches CAVs on; they report and what has arrived is
 * fused.  A message is one sender's cells at one step (a CAV: its cell and
 * the two beside it; case full: one message per cell, from the
 * infrastructure).  Reports of one cell that arrive together are averaged.
 */
#include "estimation/sensing.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/ctm.h"
#include "estimation/trigger.h"
#include "plant/plant_registry.h"

bool sensing_needed(const struct params *p, const char *plant)
{
    return channel_active(p, plant) || p->trigger_margin > 0.0 || p->trigger_steps > 1 ||
           observer_kind_parse(p->observer) == OBSERVER_ENKF;
}

void sensing_free(struct sensing *sn)
{
    if (!sn)
        return;
    channel_release(&sn->ch);
    if (sn->has_enkf)
        enkf_release(&sn->kf);
    free(sn->above);
    free(sn->mean_rho);
    free(sn->mean_speed);
    free(sn->n_rho);
    free(sn->n_speed);
    free(sn->touched);
    free(sn->cells);
    free(sn->rho_mean);
    free(sn->u_applied);
    free(sn);
}

int sensing_open(struct sensing **out, const struct params *p, const struct draw *dr,
                 const char *plant, struct diag *d)
{
    *out = NULL;
    if (!sensing_needed(p, plant))
        return CAV_OK;
    struct sensing *sn = calloc(1, sizeof *sn);
    if (!sn)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the sensing channel");
    const size_t n = (size_t)p->n_cells, m = (size_t)(dr->n_cavs > 0 ? dr->n_cavs : 1);
    const struct plant_kind *k = plant_find(plant);
    bool counts = p->count_noise && k && !k->caps.counts; /* not where they are counts already */
    int rc = channel_init(&sn->ch, p, dr->n_cavs, counts, dr->seed);
    sn->robust = p->trigger_margin > 0.0 || p->trigger_steps > 1;
    sn->above = calloc(n, sizeof *sn->above);
    sn->mean_rho = calloc(n, sizeof *sn->mean_rho);
    sn->mean_speed = calloc(n, sizeof *sn->mean_speed);
    sn->n_rho = calloc(n, sizeof *sn->n_rho);
    sn->n_speed = calloc(n, sizeof *sn->n_speed);
    sn->touched = calloc(n, sizeof *sn->touched);
    sn->cells = calloc(3, sizeof *sn->cells);
    sn->rho_mean = calloc(n, sizeof *sn->rho_mean);
    sn->u_applied = calloc(m, sizeof *sn->u_applied);
    if (rc == CAV_OK && observer_kind_parse(p->observer) == OBSERVER_ENKF) {
        sn->has_enkf = true;
        rc = enkf_init(&sn->kf, p, dr->seed);
    }
    if (rc != CAV_OK || !sn->above || !sn->mean_rho || !sn->mean_speed || !sn->n_rho ||
        !sn->n_speed || !sn->touched || !sn->cells || !sn->rho_mean || !sn->u_applied) {
        sensing_free(sn);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the sensing channel");
    }
    *out = sn;
    return CAV_OK;
}

/* Send the message of CAV k of the view (its cell and the two beside it). */
static void send_cav(struct sensing *sn, const struct params *p, const struct plant_view *v, int k)
{
    int cell = ctm_cell_of(p, v->cavs[k].y_km), n = 0;
    for (int i = cell - 1; i <= cell + 1; i++)
        if (i >= 0 && i < v->n_cells)
            sn->cells[n++] = i;
    channel_send(&sn->ch, v->cavs[k].id, sn->cells, n, v->rho, v->speed);
}

/* Fuse the reports that arrive now into o (and the EnKF): per cell, their mean. */
static void fuse(struct sensing *sn, struct observer *o)
{
    const struct channel_report *r;
    int n = channel_receive(&sn->ch, &r), n_touched = 0;
    if (n == 0)
        return;
    for (int j = 0; j < n; j++) {
        int i = r[j].cell;
        if (sn->n_rho[i] == 0)
            sn->touched[n_touched++] = i;
        /* running means: equal reports give their value exactly */
        sn->n_rho[i]++;
        sn->mean_rho[i] += (r[j].rho - sn->mean_rho[i]) / sn->n_rho[i];
        if (!isnan(r[j].speed_kmh)) {
            sn->n_speed[i]++;
            sn->mean_speed[i] += (r[j].speed_kmh - sn->mean_speed[i]) / sn->n_speed[i];
        }
    }
    for (int t = 0; t < n_touched; t++) {
        int i = sn->touched[t];
        double rho = sn->mean_rho[i];
        if (sn->has_enkf)
            enkf_assimilate(&sn->kf, i, rho, sn->n_rho[i]);
        else
            observer_measure(o, i, rho, sn->n_speed[i] ? sn->mean_speed[i] : NAN);
    }
    if (sn->has_enkf) {
        enkf_mean(&sn->kf, sn->rho_mean, NULL);
        memcpy(o->est.rho, sn->rho_mean, (size_t)o->est.n * sizeof *o->est.rho);
        for (int t = 0; t < n_touched; t++) { /* the measured mask and speeds */
            int i = sn->touched[t];
            observer_measure(o, i, sn->rho_mean[i], sn->n_speed[i] ? sn->mean_speed[i] : NAN);
        }
    }
    for (int t = 0; t < n_touched; t++) {
        int i = sn->touched[t];
        sn->mean_rho[i] = sn->mean_speed[i] = 0.0;
        sn->n_rho[i] = sn->n_speed[i] = 0;
    }
}

int sensing_step(struct sensing *sn, enum control_case c, const struct params *p,
                 const struct plant_view *v, struct observer *o, bool *sensing)
{
    channel_begin_step(&sn->ch, v->step);
    observer_begin(o);
    if (sn->has_enkf && v->step == 0) /* later steps: sensing_predict put it there */
        enkf_mean(&sn->kf, o->est.rho, NULL);
    const int n_cavs_sender = sn->ch.n_cavs;
    if (c == CASE_FULL)
        for (int i = 0; i < v->n_cells; i++)
            channel_send(&sn->ch, n_cavs_sender + i, &i, 1, v->rho, v->speed);
    int n_detectors = 0;
    if (c == CASE_DETECTORS) {
        int cells[PARAMS_MAX_CELLS];
        n_detectors = trigger_detector_cells(p, cells);
        for (int j = 0; j < n_detectors; j++)
            channel_send(&sn->ch, n_cavs_sender + cells[j], &cells[j], 1, v->rho, v->speed);
    }
    trigger_base(c, v->cavs, v->n_cavs, sensing);
    for (int k = 0; k < v->n_cavs; k++)
        if (sensing[k])
            send_cav(sn, p, v, k);
    fuse(sn, o);
    if (c == CASE_DETECTORS)
        return n_detectors;
    if (c == CASE_ADAPTIVE) {
        int added;
        if (sn->robust) {
            trigger_persistence_update(p, o->est.rho, sn->above);
            added = trigger_adaptive_robust(p, v->cavs, v->n_cavs, sn->above, sensing);
        } else {
            added = trigger_adaptive(p, v->cavs, v->n_cavs, o->est.rho, sensing);
        }
        if (added > 0) {
            /* the base set has no inactive CAV: those sensing now were switched on */
            for (int k = 0; k < v->n_cavs; k++)
                if (sensing[k] && v->cavs[k].type == CAV_INACTIVE)
                    send_cav(sn, p, v, k);
            fuse(sn, o);
        }
    }
    if (c == CASE_FULL)
        return v->n_cells;
    int reports = 0;
    for (int k = 0; k < v->n_cavs; k++)
        reports += sensing[k];
    return reports;
}

const struct plant_command *sensing_command(struct sensing *sn, const struct params *p,
                                            const struct plant_command *cmd)
{
    if (!sn)
        return cmd;
    channel_command(&sn->ch, cmd->n, cmd->id, cmd->u_kmh, sn->u_applied, p->v_kmh);
    sn->cmd = *cmd;
    sn->cmd.u_kmh = sn->u_applied;
    return &sn->cmd;
}

void sensing_predict(struct sensing *sn, struct observer *o, const struct params *p,
                     const struct tracker *tr, const struct observer_bottleneck *b,
                     int n_bottlenecks, int step)
{
    if (!sn || !sn->has_enkf)
        return;
    enkf_predict(&sn->kf, p, tr, b, n_bottlenecks, step * p->step_s);
    enkf_mean(&sn->kf, o->est.rho, NULL);
}
