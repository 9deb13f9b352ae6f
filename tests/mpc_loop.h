/*
 * mpc_loop.h - the closed loop the rollouts are checked against
 * (test_mpc_rollout.c) and measured against (bench_mpc_fidelity.c): the
 * CTM plant under the paper's law in case full, its state recorded at
 * every step as mpc would start a rollout from it.
 */
#ifndef CAVSIM_TESTS_MPC_LOOP_H
#define CAVSIM_TESTS_MPC_LOOP_H

#include <stdbool.h>
#include <string.h>

#include "control/mpc_plan.h"
#include "control/mpc_rollout.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

/* The state of the closed loop at one step. */
struct mpc_loop_state {
    double rho[PARAMS_MAX_CELLS], queue, tts; /* the estimate, the entry queue, TTS so far */
    struct tracker tr;
    bool gone[PARAMS_MAX_WAVES]; /* the oracle's watch (mpc_draw_heads_step) */
    int n_act;
    double y[MPC_MAX_ACTUATORS], v[MPC_MAX_ACTUATORS];
};

/* Run draw dr into S[0..max) step by step until the run is done; the index
 * of its last state, or -1 if the run fails or does not fit in max. */
static inline int mpc_loop_record(const struct params *p, const struct draw *dr,
                                  struct mpc_loop_state *S, int max)
{
    struct experiment_session *s;
    struct diag d;
    if (experiment_session_open(p, dr, CASE_FULL, &plant_ctm_factory, NULL, &s, &d) != CAV_OK)
        return -1;
    bool gone[PARAMS_MAX_WAVES] = {false};
    int k = 0;
    for (;; k++) {
        if (k >= max) {
            k = -1;
            break;
        }
        const struct plant_view *v = experiment_session_view(s);
        struct mpc_loop_state *q = &S[k];
        memcpy(q->rho, experiment_session_estimate(s), (size_t)p->n_cells * sizeof(double));
        mpc_draw_heads_step(p, dr, k * p->step_s, q->rho, NULL, gone);
        memcpy(q->gone, gone, sizeof gone);
        q->queue = v->queue_veh, q->tts = v->tts_veh_h;
        q->tr = *experiment_session_tracker(s);
        q->n_act = 0;
        for (int j = 0; j < v->n_cavs && q->n_act < MPC_MAX_ACTUATORS; j++)
            if (v->cavs[j].type == CAV_ACTUATOR) {
                q->y[q->n_act] = v->cavs[j].y_km;
                q->v[q->n_act++] = v->cavs[j].v_kmh;
            }
        if (experiment_session_done(s))
            break;
        if (experiment_session_step(s, &d) != CAV_OK) {
            k = -1;
            break;
        }
    }
    experiment_session_close(s);
    return k;
}

#endif
