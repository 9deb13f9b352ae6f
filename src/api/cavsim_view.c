/*
 * cavsim_view.c - the actuators' local view through include/cavsim.h: each
 * one's gap to its leader and the leader's speed, where the plant reads
 * them (SUMO; plant.h's plant_cav.gap_m, leader_v_kmh).  SUMO reads them
 * for a controller that acts from them, or when the caller asks with
 * cavsim_set_local_view (a per-agent view in Python, cavsim.multi); the
 * emissions so far (cavsim_emissions); the CAVs of the run's draw
 * (cavsim_draw_cavs: the agents that may appear).
 */
#include <math.h>

#include "api/api_state.h"

int cavsim_set_local_view(cavsim_sim *sim, int on)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    sim->local_view = on != 0;
    return CAVSIM_OK;
}

int cavsim_cav_gaps(cavsim_sim *sim, double *gap_m, double *leader_v_kmh, int size)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    const struct plant_view *v = experiment_session_view(sim->s);
    if (size < 0)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "negative buffer size %d", size);
    if ((gap_m || leader_v_kmh) && size < v->n_cavs)
        return api_fail_msg(sim, CAVSIM_EINVAL, "buffer of %d for %d CAVs", size, v->n_cavs);
    for (int k = 0; k < v->n_cavs; k++) {
        const struct plant_cav *c = &v->cavs[k];
        bool actuator = c->type == CAV_ACTUATOR;
        if (gap_m)
            gap_m[k] = actuator ? c->gap_m : INFINITY;
        if (leader_v_kmh)
            leader_v_kmh[k] = actuator ? c->leader_v_kmh : NAN;
    }
    return v->n_cavs;
}

int cavsim_emissions(cavsim_sim *sim, double *fuel_kg, double *co2_kg)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (!fuel_kg || !co2_kg)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "emissions: NULL output");
    const struct plant_view *v = experiment_session_view(sim->s);
    *fuel_kg = v->fuel_g / 1000.0;
    *co2_kg = v->co2_g / 1000.0;
    return CAVSIM_OK;
}

int cavsim_draw_cavs(cavsim_sim *sim, int *type, double *time_s, int size)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (!sim->have_run)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "no run: call reset first");
    if (size < 0)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "negative buffer size %d", size);
    if ((type || time_s) && size < sim->dr.n_cavs)
        return api_fail_msg(sim, CAVSIM_EINVAL, "buffer of %d for %d CAVs", size, sim->dr.n_cavs);
    for (int k = 0; k < sim->dr.n_cavs; k++) {
        if (type)
            type[k] = (int)sim->dr.cav[k].type;
        if (time_s)
            time_s[k] = sim->dr.cav[k].time_s;
    }
    return sim->dr.n_cavs;
}
