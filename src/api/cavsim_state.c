/*
 * cavsim_state.c - the state of a run at its current t through
 * include/cavsim.h: copies of the session's arrays into the caller's
 * buffers (experiment_session_* accessors), and the run's parameters by
 * scenario key (read from the scenario's key table, scenario_param).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api_state.h"
#include "estimation/tracker.h"

int cavsim_n_cells(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    return rc != CAVSIM_OK ? rc : sim->base.p.n_cells;
}

int cavsim_n_steps(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    return sim->have_run ? sim->run.p.n_steps : sim->base.p.n_steps;
}

int cavsim_step_index(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (!sim->have_run)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "no run: call reset first");
    return sim->s ? experiment_session_step_index(sim->s) : sim->run.p.n_steps;
}

double cavsim_time_s(cavsim_sim *sim)
{
    int step = cavsim_step_index(sim);
    return step < 0 ? NAN : step * sim->run.p.step_s;
}

double cavsim_tts_veh_h(cavsim_sim *sim)
{
    if (api_need_state(sim) != CAVSIM_OK)
        return NAN;
    return experiment_session_view(sim->s)->tts_veh_h;
}

int cavsim_param(cavsim_sim *sim, const char *key, double *value)
{
    int rc0 = api_enter(sim);
    if (rc0 != CAVSIM_OK)
        return rc0;
    if (!key || !value)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "param: expected a key and a place for its value");
    struct scenario *s = malloc(sizeof *s);
    if (!s)
        return api_fail_msg(sim, CAVSIM_ENOMEM, "out of memory");
    *s = sim->have_run ? sim->run : sim->base;
    if (sim->s)
        s->p = *experiment_session_params(sim->s); /* as the estimator knows the plant */
    double v = 0.0;
    int rc = scenario_param(s, key, &v);
    free(s);
    if (rc != CAV_OK)
        return api_fail_msg(sim, CAVSIM_EINVAL,
                            "%s: not a numeric scenario key (cavsim run --keys)", key);
    *value = v;
    return CAVSIM_OK;
}

/* n_cells of the run, or a code if no state or out's size is too small. */
static int cells_ready(cavsim_sim *sim, const void *out, int size)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    int n = experiment_session_view(sim->s)->n_cells;
    if (!out)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "no buffer (out NULL)");
    if (size < n)
        return api_fail_msg(sim, CAVSIM_EINVAL, "buffer of %d for %d cells", size, n);
    return n;
}

int cavsim_density(cavsim_sim *sim, double *out, int size)
{
    int n = cells_ready(sim, out, size);
    if (n > 0)
        memcpy(out, experiment_session_view(sim->s)->rho, (size_t)n * sizeof *out);
    return n;
}

int cavsim_estimate(cavsim_sim *sim, double *out, int size)
{
    int n = cells_ready(sim, out, size);
    if (n > 0)
        memcpy(out, experiment_session_estimate(sim->s), (size_t)n * sizeof *out);
    return n;
}

int cavsim_measured(cavsim_sim *sim, int *out, int size)
{
    int n = cells_ready(sim, out, size);
    const bool *m = n > 0 ? experiment_session_measured(sim->s) : NULL;
    for (int i = 0; i < n; i++)
        out[i] = m[i];
    return n;
}

int cavsim_cav_count(cavsim_sim *sim)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    return experiment_session_view(sim->s)->n_cavs;
}

int cavsim_cavs(cavsim_sim *sim, int *id, int *type, double *y_km, double *v_kmh, double *u_kmh,
                int *lane, int *sensing, int size)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    const struct plant_view *v = experiment_session_view(sim->s);
    if (size < 0)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "negative buffer size %d", size);
    if (size < v->n_cavs)
        return api_fail_msg(sim, CAVSIM_EINVAL, "buffer of %d for %d CAVs", size, v->n_cavs);
    const double *last_u = experiment_session_last_command(sim->s);
    const bool *sn = experiment_session_sensing(sim->s);
    for (int k = 0; k < v->n_cavs; k++) {
        const struct plant_cav *c = &v->cavs[k];
        if (id)
            id[k] = c->id;
        if (type)
            type[k] = (int)c->type;
        if (y_km)
            y_km[k] = c->y_km;
        if (v_kmh)
            v_kmh[k] = c->v_kmh;
        if (u_kmh)
            u_kmh[k] = last_u[c->id];
        if (lane)
            lane[k] = -1; /* no plant reports lanes yet */
        if (sensing)
            sensing[k] = sn[k];
    }
    return v->n_cavs;
}

const char *cavsim_cav_type_name(int type)
{
    if (type < CAV_INACTIVE || type > CAV_ACTUATOR)
        return "unknown";
    return cav_type_name((enum cav_type)type);
}

int cavsim_wave_count(cavsim_sim *sim)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    return experiment_session_tracker(sim->s)->n;
}

int cavsim_waves(cavsim_sim *sim, int *id, int *tail_cell, int *head_cell, double *z_km,
                 double *rho_c, double *rho_d, double *lambda_kmh, int size)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    const struct tracker *tr = experiment_session_tracker(sim->s);
    if (size < 0)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "negative buffer size %d", size);
    if (size < tr->n)
        return api_fail_msg(sim, CAVSIM_EINVAL, "buffer of %d for %d waves", size, tr->n);
    for (int k = 0; k < tr->n; k++) {
        const struct tracked_wave *w = &tr->w[k];
        if (id)
            id[k] = w->id;
        if (tail_cell)
            tail_cell[k] = w->tail_cell;
        if (head_cell)
            head_cell[k] = w->head_cell;
        if (z_km)
            z_km[k] = w->z_km;
        if (rho_c)
            rho_c[k] = w->rho_c;
        if (rho_d)
            rho_d[k] = w->rho_d;
        if (lambda_kmh)
            lambda_kmh[k] = w->lambda_kmh;
    }
    return tr->n;
}
