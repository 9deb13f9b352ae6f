/*
 * forecast.c - the observer's CTM run ahead during a run and compared with
 * the plant (see forecast.h).
 */
#include "experiment/forecast.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "control/mpc_rollout.h"

const double forecast_leads_s[FORECAST_N_LEADS] = {60.0, 300.0, 600.0, 1200.0};

#define FORECAST_ORIGINS_MAX 64
#define FORECAST_ACTUATORS_MAX 32

/* One origin's predictions, waiting for the plant to reach them. */
struct origin {
    int step0;    /* the step of the estimate           */
    double tts0;  /* the plant's TTS then               */
    int next;     /* the next lead to compare           */
    double *pred; /* [FORECAST_N_LEADS * n] densities   */
    double tts_pred[FORECAST_N_LEADS];
};

struct forecaster {
    const struct params *p;
    struct mpc_rollouts ro;
    struct origin o[FORECAST_ORIGINS_MAX];
    int n_o;
    int lead_steps[FORECAST_N_LEADS];
};

/* The forecast from the session's state at its current step into a new origin. */
static void forecast_from(struct forecaster *fc, const struct experiment_session *s)
{
    const struct params *p = fc->p;
    const struct plant_view *v = experiment_session_view(s);
    const double *last_u = experiment_session_last_command(s);
    struct origin *o = &fc->o[fc->n_o++];
    o->step0 = experiment_session_step_index(s);
    o->tts0 = v->tts_veh_h;
    o->next = 0;
    int A = 0;
    for (int k = 0; k < v->n_cavs && A < FORECAST_ACTUATORS_MAX; k++)
        A += v->cavs[k].type == CAV_ACTUATOR && last_u[v->cavs[k].id] < p->v_kmh;
    mpc_rollouts_begin(&fc->ro, 1, A, experiment_session_estimate(s), 0.0,
                       experiment_session_tracker(s), o->step0 * p->step_s);
    for (int k = 0, a = 0; k < v->n_cavs && a < A; k++) {
        const struct plant_cav *c = &v->cavs[k];
        if (c->type == CAV_ACTUATOR && last_u[c->id] < p->v_kmh)
            mpc_rollouts_hold(&fc->ro, 0, a++, c->y_km, last_u[c->id], INFINITY);
    }
    int done = 0;
    for (int l = 0; l < FORECAST_N_LEADS; l++) {
        mpc_rollouts_run(&fc->ro, fc->lead_steps[l] - done, p->q0_vehh);
        done = fc->lead_steps[l];
        for (int i = 0; i < p->n_cells; i++)
            o->pred[l * p->n_cells + i] = mpc_rollouts_rho(&fc->ro, 0, i);
        o->tts_pred[l] = fc->ro.tts[0];
    }
}

/* Compare every origin whose next lead is due at the session's step. */
static void compare_due(struct forecaster *fc, const struct experiment_session *s,
                        struct forecast_result *res)
{
    const struct params *p = fc->p;
    const struct plant_view *v = experiment_session_view(s);
    int step = experiment_session_step_index(s);
    for (int j = 0; j < fc->n_o; j++) {
        struct origin *o = &fc->o[j];
        if (o->next >= FORECAST_N_LEADS || step != o->step0 + fc->lead_steps[o->next])
            continue;
        struct forecast_lead *fl = &res->lead[o->next];
        const double *pred = o->pred + o->next * p->n_cells;
        for (int i = 0; i < p->n_cells; i++)
            fl->sq_err += (pred[i] - v->rho[i]) * (pred[i] - v->rho[i]);
        fl->cells += p->n_cells;
        fl->origins++;
        double plant = v->tts_veh_h - o->tts0;
        fl->tts_pred_veh_h += o->tts_pred[o->next];
        fl->tts_plant_veh_h += plant;
        fl->tts_abs_err_veh_h += fabs(o->tts_pred[o->next] - plant);
        o->next++;
    }
}

static void forecaster_free(struct forecaster *fc)
{
    mpc_rollouts_close(&fc->ro);
    for (int j = 0; j < FORECAST_ORIGINS_MAX; j++)
        free(fc->o[j].pred);
    free(fc);
}

static struct forecaster *forecaster_new(const struct params *p)
{
    struct forecaster *fc = calloc(1, sizeof *fc);
    if (!fc)
        return NULL;
    fc->p = p;
    bool ok = mpc_rollouts_open(&fc->ro, p, 1, FORECAST_ACTUATORS_MAX) == CAV_OK;
    for (int j = 0; ok && j < FORECAST_ORIGINS_MAX; j++)
        ok = (fc->o[j].pred =
                  malloc((size_t)FORECAST_N_LEADS * (size_t)p->n_cells * sizeof(double))) != NULL;
    for (int l = 0; l < FORECAST_N_LEADS; l++)
        fc->lead_steps[l] = (int)lround(forecast_leads_s[l] / p->step_s);
    if (!ok) {
        forecaster_free(fc);
        return NULL;
    }
    return fc;
}

int experiment_forecast(const struct params *p, const struct draw *dr, enum control_case c,
                        const struct plant_factory *pf, double origin_every_s,
                        struct forecast_result *res, struct diag *d)
{
    memset(res, 0, sizeof *res);
    struct experiment_session *s;
    int rc = experiment_session_open(p, dr, c, pf, NULL, &s, d);
    if (rc != CAV_OK)
        return rc;
    const struct params *sp = experiment_session_params(s); /* the plant's model */
    struct forecaster *fc = forecaster_new(sp);
    if (!fc) {
        experiment_session_close(s);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the forecast");
    }
    int every = (int)lround(origin_every_s / sp->step_s);
    every = every > 0 ? every : 1;
    int last_lead = fc->lead_steps[FORECAST_N_LEADS - 1];
    while (rc == CAV_OK && !experiment_session_done(s)) {
        int step = experiment_session_step_index(s);
        compare_due(fc, s, res);
        if (step > 0 && step % every == 0 && step + last_lead < sp->n_steps &&
            fc->n_o < FORECAST_ORIGINS_MAX)
            forecast_from(fc, s);
        rc = experiment_session_step(s, d);
    }
    forecaster_free(fc);
    experiment_session_close(s);
    return rc;
}
