/*
 * cavsim_view.c - the actuators' local view through include/cavsim.h: each
 * one's gap to its leader and the leader's speed, where the plant reads
 * them (SUMO; plant.h's plant_cav.gap_m, leader_v_kmh).  SUMO reads them
 * for a controller that acts from them, or when the caller asks with
 * cavsim_set_local_view (a per-agent view in Python, cavsim.multi).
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
    if (size < v->n_cavs)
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
