/*
 * bench_mpc_fidelity.c - how well the predictive controller's rollouts
 * reproduce the CTM plant's closed loop (docs/MODEL.md section 16,
 * "Fidelity"; the figures of docs/RESULTS.md, "Control that looks ahead").
 *
 * The CTM plant under the paper's law (paper.ini's defaults, p_p 0.1, case
 * full), 20 draws of base seed 777001 at each G: at every 10th step where a
 * wave is tracked, no vehicle queues at x = 0 and 15 min are left, the
 * rollout of every actuator on the law from the estimate with the oracle's
 * future is run, and its TTS over the 15 min is set against the plant's.
 * Printed per G: the states, the mean and largest |error|, as the oracle
 * has it and with one part of it left out at a time (the draw's inflow
 * blocks: the observer's q0-bar instead; the draw's heads: the tracker's;
 * the watch on the waves' life).  Not a timing: the numbers are exact and
 * the same on every machine.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "control/mpc_plan.h"
#include "control/mpc_rollout.h"
#include "core/draw.h"
#include "core/params.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

#include "mpc_loop.h"

#define HORIZON 250 /* steps: 15 min */
#define DRAWS 20
#define VARIANTS 4
#define MAX_STEPS 1001 /* an hour of 3.6 s steps, and the one after */

static const char *const variant_name[VARIANTS] = {"the oracle's", "q0-bar inflow", "tracked heads",
                                                   "no life watch"};

/* The state of the closed loop at one step. */
struct tally {
    int n;
    double sum[VARIANTS], max[VARIANTS];
};

/* The rollout of every actuator on the law from state q at step t0, one
 * part of the oracle's knowledge left out (variant); its TTS. */
static double rollout_tts(struct mpc_rollouts *ro, const struct params *p, const struct draw *dr,
                          const struct mpc_loop_state *q, int t0, int variant)
{
    const struct mpc_act_plan law = {MPC_ACT_LAW, 0.0, INFINITY, MPC_ACT_LAW};
    double t_s = t0 * p->step_s;
    struct mpc_future fut;
    mpc_true_future(p, dr, t_s, HORIZON * p->step_s, &fut);
    struct tracker truth;
    mpc_true_waves(p, dr, t_s, &q->tr, variant == 3 ? NULL : q->gone, NULL, &truth);
    int A = q->n_act + fut.n_arr < MPC_MAX_ACTUATORS ? q->n_act + fut.n_arr : MPC_MAX_ACTUATORS;
    mpc_rollouts_begin(ro, 1, A, q->rho, 0.0, &q->tr, t_s);
    if (variant != 2)
        mpc_rollouts_true_heads(ro, &truth);
    for (int w = 0; w < fut.n; w++)
        mpc_rollouts_add_wave(ro, 0, fut.w[w].start_s, fut.w[w].spill_s, fut.w[w].rho_c);
    if (variant != 1)
        mpc_rollouts_inflow(ro, 0, &fut.inflow);
    for (int a = 0; a < q->n_act && a < A; a++)
        mpc_rollouts_plan(ro, 0, a, q->y[a], q->v[a], &law);
    for (int j = 0; q->n_act + j < A; j++)
        mpc_rollouts_arrive(ro, 0, q->n_act + j, fut.arr_s[j], &law);
    mpc_rollouts_run(ro, HORIZON, p->q0_vehh);
    return ro->tts[0];
}

/* Every checked state of one draw into t. */
static void draw_errors(struct mpc_rollouts *ro, const struct params *p, const struct draw *dr,
                        const struct mpc_loop_state *S, int last, struct tally *t)
{
    for (int t0 = 10; t0 + HORIZON <= last; t0 += 10) {
        const struct mpc_loop_state *q = &S[t0];
        if (q->tr.n == 0 || q->queue > 0.0)
            continue;
        double plant = S[t0 + HORIZON].tts - q->tts;
        for (int v = 0; v < VARIANTS; v++) {
            double e = fabs(rollout_tts(ro, p, dr, q, t0, v) - plant);
            t->sum[v] += e;
            t->max[v] = e > t->max[v] ? e : t->max[v];
        }
        t->n++;
    }
}

int main(void)
{
    static struct mpc_loop_state S[MAX_STEPS];
    const double gaps[3] = {0.5, 1.5, 2.5};
    for (int g = 0; g < 3; g++) {
        struct params p;
        struct diag d;
        params_default(&p);
        controller_params_default(&p);
        p.gap_km = gaps[g];
        p.p_probe = 0.1;
        if (params_check(&p, &d) != CAV_OK || p.n_steps >= MAX_STEPS)
            return 1;
        struct mpc_rollouts ro;
        if (mpc_rollouts_open(&ro, &p, 1, MPC_MAX_ACTUATORS) != CAV_OK)
            return 1;
        struct tally t = {0, {0.0}, {0.0}};
        for (int run = 0; run < DRAWS; run++) {
            struct draw dr;
            if (draw_make(&dr, &p, draw_run_seed(777001, run)) != CAV_OK)
                return 1;
            int last = mpc_loop_record(&p, &dr, S, MAX_STEPS);
            if (last > 0)
                draw_errors(&ro, &p, &dr, S, last, &t);
            draw_release(&dr);
        }
        mpc_rollouts_close(&ro);
        printf("bench_mpc_fidelity: G %.1f km, %d states of %d draws, |TTS error| over 15 min, "
               "mean (largest), veh h:",
               gaps[g], t.n, DRAWS);
        for (int v = 0; v < VARIANTS && t.n > 0; v++)
            printf(" %s %.3f (%.2f)%s", variant_name[v], t.sum[v] / t.n, t.max[v],
                   v + 1 < VARIANTS ? ";" : "\n");
    }
    return 0;
}
