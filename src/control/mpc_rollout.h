/*
 * mpc_rollout.h - the observer's CTM run ahead for many (plan, future)
 * pairs side by side: the rollouts of the predictive controller (mpc,
 * oracle) and of the forecast.
 *
 * Every rollout starts from the same estimate at t0 (densities, queue, the
 * tracked waves) and differs in two things: its future (the waves that are
 * still to come from downstream, pending with their start, spill-back time
 * and rho_c) and its plan (for each of A actuators, what it does: see
 * struct mpc_act_plan).  The model is the extended CTM of ctm.c and the
 * waves of waves.c, on the columns of a struct ctm_batch (the rollout index
 * innermost), with the actuators moving and acting as in fleet.c:
 *   - a commanded actuator slower than the traffic of its cell imposes the
 *     moving bottleneck's profile (profile_bottleneck), as the observer and
 *     the CTM plant do;
 *   - it moves at the speed of its cell (of the cell ahead while it is a
 *     bottleneck), at most its command, and never passes the actuator
 *     ahead of it;
 *   - an actuator on MPC_ACT_LAW gets the paper's law's speed of the step
 *     (controller_compute on the rollout's own densities, its waves inside
 *     as the tracked waves, and the actuators on the law as the CAVs; no
 *     memory guards); the law reads each wave's rho_c as the tracker does
 *     (the densest cell of its core seen so far), not the wave's own;
 *   - a HOLD ends (the actuator goes on to its `then` mode) when its time
 *     is over or the cell ahead of it is denser than jam_rho (it has
 *     reached a jam: waves_jam_threshold of the lowest rho_c of the
 *     scenario's wave process).
 * Inflow: a rollout given an inflow schedule (mpc_rollouts_inflow: the
 * future's blocks of q_in) takes it at x = 0, every other rollout the
 * demand_vehh of the run (the observer's q0-bar).  Each rollout's
 * downstream end accepts V sigma, or less while one of its waves spills
 * back (waves_begin_step).  The law sees a wave that spills back once its
 * jam inside the segment is one the tracker would take for a wave (its
 * cells but the tail one average wave_detect_rho or more), at z = l: the
 * tracker sees the jam growing into the segment before its head enters.
 *
 * Score of rollout r: tts[r], the vehicle-hours on the road and in the
 * queue over the horizon, and terminal[r], a lower bound of the time the
 * vehicles left at the end still need: each vehicle of cell i needs at
 * least (l - x_i) / V to leave (x_i the cell's centre), each one queued
 * l / V.  Without it a plan that holds vehicles back until the horizon's
 * end looks free of cost; with it a plan pays at least for the free-flow
 * trip of what it leaves on the road, and the same inflow enters every
 * rollout, so the difference between two rollouts' terminal terms is the
 * position of the vehicles at the end.
 *
 * Owned by the caller, per decision:
 *     mpc_rollouts_begin(ro, R, A, rho_hat, queue, tr, t0)
 *     mpc_rollouts_add_wave(ro, r, ...)            per future wave
 *     mpc_rollouts_hold(ro, r, a, y, u, hold_s)    per held actuator
 *     mpc_rollouts_run(ro, steps, demand)
 * Everything is allocated at open; nothing after.
 */
#ifndef CAVSIM_MPC_ROLLOUT_H
#define CAVSIM_MPC_ROLLOUT_H

#include <stdbool.h>

#include "core/ctm.h"
#include "core/params.h"
#include "estimation/tracker.h"
#include "plant/plant.h"
#include "plant/waves.h"

/* An inflow schedule: q_vehh[k] over [t0_s + k block_s, t0_s + (k + 1)
 * block_s), absolute times; q_vehh[n - 1] on after the last block. */
#define MPC_INFLOW_BLOCKS 32
struct mpc_inflow {
    double t0_s, block_s;
    int n; /* 0: no schedule (the run's demand) */
    double q_vehh[MPC_INFLOW_BLOCKS];
};

/* A setting of the paper's law inside the rollouts: its own u_min and the
 * sigma_b of its eq. (um) (what it believes a slowed actuator lets pass;
 * the actuators' bottlenecks keep the scenario's), 0: the scenario's. */
#define MPC_MAX_LAWS 4
struct mpc_law {
    double u_min_kmh;
    double sigma_b;
};

/* p with law's settings into *out. */
void mpc_law_params(const struct params *p, const struct mpc_law *law, struct params *out);

/* What one actuator does in a rollout. */
enum mpc_act_mode { MPC_ACT_FREE, MPC_ACT_LAW, MPC_ACT_HOLD };

struct mpc_act_plan {
    enum mpc_act_mode mode; /* from t0                                      */
    double u_kmh;           /* HOLD: the speed held                         */
    double until_s;         /* mode lasts until t0 + until_s (INFINITY: all) */
    enum mpc_act_mode then; /* after that (FREE or LAW)                     */
};

struct mpc_rollouts {
    const struct params *p;
    int R_max, A_max, n;
    int R, A;       /* this decision's rollouts and actuators       */
    double t0_s;    /* the time the rollouts start from             */
    double t_s;     /* the time of the step being run               */
    int k;          /* steps run since begin                        */
    double jam_rho; /* a held actuator meets a jam above this       */
    struct ctm_batch b;
    double *supply;                   /* [R_max] beyond x = l this step          */
    double *demand;                   /* [R_max] at x = 0 this step              */
    const struct mpc_inflow **inflow; /* [R_max] each rollout's (NULL: the run's) */
    double *veh;                      /* [R_max] scratch: vehicles on the road   */
    double *tts;                      /* [R_max] veh h over the horizon          */
    double *terminal;                 /* [R_max] veh h, see above                */
    struct wave_set *ws;              /* [R_max] each rollout's waves            */
    double *law_rho_c;   /* [R_max * PARAMS_MAX_WAVES] rho_c as the law sees it (NAN: unseen) */
    double *y_km;        /* [A_max * R_max] actuator a of r at [a * R + r] */
    double *v_kmh;       /* [A_max * R_max] its speed of the last step */
    double *enter_s;     /* [A_max * R_max] arrives at x = 0 then (-INFINITY: on the road) */
    double *enter_count; /* [A_max * R_max] vehicles to enter before it (NAN: not arrived) */
    double *arrived;     /* [R_max] vehicles arrived at x = 0 since t0, the queue included */
    double *entered;     /* [R_max] vehicles entered since t0       */
    int *a_lo, *a_hi;    /* [R_max] actuators a_lo .. a_hi - 1 on the road (the others
                            have left, or are still to come)       */
    int *cell;           /* [A_max * R_max] each one's cell this step */
    double *u_kmh;       /* [A_max * R_max] its command this step (>= V: none) */
    struct mpc_act_plan *plan; /* [A_max * R_max]                   */
    bool *bottleneck;          /* [A_max * R_max] this step               */
    double *ref;               /* [PROFILE_MAX] scratch                   */
    /* the law's scratch: one rollout at a time */
    double *law_rho;           /* [n] the rollout's densities       */
    struct plant_cav *law_cav; /* [A_max]                           */
    int *law_index;            /* [A_max] the actuator of each      */
    double *law_u;             /* [A_max]                           */
    int *law_focus;            /* [A_max]                           */
    struct tracker *law_tr;
    int law_calls;        /* controller_compute calls, all runs */
    int n_laws;           /* settings of the law (mpc_rollouts_laws); 1: the scenario's */
    struct params *law_p; /* [MPC_MAX_LAWS] p with each setting */
    int *law_set;         /* [R_max] the setting rollout r's law follows */
};

/* Room for R_max rollouts of A_max actuators on p's road.  CAV_OK or
 * CAV_ENOMEM (nothing left allocated); mpc_rollouts_close frees. */
int mpc_rollouts_open(struct mpc_rollouts *ro, const struct params *p, int R_max, int A_max);
void mpc_rollouts_close(struct mpc_rollouts *ro);

/* The settings of the law the rollouts may follow: law_p[0] is p itself,
 * law_p[s] for s = 1..n-1 p with laws[s] (laws[0] is not read); n is
 * clipped to [1, MPC_MAX_LAWS]. */
void mpc_rollouts_laws(struct mpc_rollouts *ro, int n, const struct mpc_law *laws);

/* Rollout r's actuators on the law follow setting s (begin: 0). */
void mpc_rollouts_law(struct mpc_rollouts *ro, int r, int s);

/*
 * Start R <= R_max rollouts of A <= A_max actuators (all released) from
 * the estimate at t0_s: densities rho_hat[n], queue n_0 (veh), and the
 * waves of tr (tr may be NULL), inside with their head, tail, rho_c and
 * rho_d (at most PARAMS_MAX_WAVES, downstream first).  The first step's
 * bottleneck test uses the speed of the triangular FD at each cell's
 * density.
 */
void mpc_rollouts_begin(struct mpc_rollouts *ro, int R, int A, const double *rho_hat,
                        double queue_veh, const struct tracker *tr, double t0_s);

/* The heads and rho_c of the tracked waves as they are (the oracle's
 * mpc_true_waves: truth->w[k] for tracked wave k of begin's tr, in the same
 * order; z_km NAN: that wave is gone; truth->w[k] for k >= tr->n: waves
 * inside that the tracker does not see apart, added): the rollouts' waves
 * move and fill at these, while the law inside them keeps reading rho_c as
 * the tracker does (above).  After begin, before any future wave is
 * added. */
void mpc_rollouts_true_heads(struct mpc_rollouts *ro, const struct tracker *truth);

/* Tracked wave k of rollout r (begin's tr, in its order), a jam at the
 * road's end, is still spilling back in this rollout: its head enters at
 * enter_s (absolute; at once if not after t0), with jam density rho_c
 * (and its rho_d) in the rollout's model; the law keeps reading the
 * tracker's rho_c.  Ignored for a wave that is not inside. */
void mpc_rollouts_spilling(struct mpc_rollouts *ro, int r, int k, double enter_s, double rho_c);

/* A future wave of rollout r: it starts to spill back at start_s (absolute
 * time, s), its head enters spill_s later; jam density rho_c.  Ignored
 * when the rollout already holds PARAMS_MAX_WAVES waves.  A wave that
 * spills back already at t0 (start_s <= t0 < start_s + spill_s) is the
 * jam a tracked wave with its head in the last cell may be (the tracker
 * sees a spilling jam with z = l): that tracked wave is dropped from the
 * rollout, so the one wave is not there twice. */
void mpc_rollouts_add_wave(struct mpc_rollouts *ro, int r, double start_s, double spill_s,
                           double rho_c);

/* Actuator a of rollout r at y_km (speed v_kmh) follows plan.  Actuators
 * are given downstream first (a = 0 the downstream-most); one not given
 * is FREE. */
void mpc_rollouts_plan(struct mpc_rollouts *ro, int r, int a, double y_km, double v_kmh,
                       const struct mpc_act_plan *plan);

/* Actuator a of rollout r arrives at x = 0 at enter_s (absolute), enters
 * once every vehicle arrived before it has (the queue at x = 0 first in,
 * first out, as fleet.c), and then follows plan (a future CAV: after every
 * actuator on the road, in the order of arrival). */
void mpc_rollouts_arrive(struct mpc_rollouts *ro, int r, int a, double enter_s,
                         const struct mpc_act_plan *plan);

/* Rollout r takes its inflow from in (kept by the caller until the run;
 * NULL: the run's demand).  begin resets every rollout to NULL. */
void mpc_rollouts_inflow(struct mpc_rollouts *ro, int r, const struct mpc_inflow *in);

/* The demand of schedule in at t_s, veh/h. */
double mpc_inflow_at(const struct mpc_inflow *in, double t_s);

/* Shorthand: a HOLD of u_kmh for hold_s, then FREE (u_kmh >= V: FREE). */
void mpc_rollouts_hold(struct mpc_rollouts *ro, int r, int a, double y_km, double u_kmh,
                       double hold_s);

/* Run every rollout `steps` steps more (from where the last run left
 * them; begin: from t0) with inflow demand_vehh (or its schedule); fills
 * tts (since t0) and terminal (of the state reached). */
void mpc_rollouts_run(struct mpc_rollouts *ro, int steps, double demand_vehh);

/* Rollout r's density in cell i (after run). */
static inline double mpc_rollouts_rho(const struct mpc_rollouts *ro, int r, int i)
{
    return ro->b.rho[(ptrdiff_t)i * ro->R + r];
}

#endif
