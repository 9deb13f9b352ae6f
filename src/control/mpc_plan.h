/*
 * mpc_plan.h - the decision of the predictive controller (controller_mpc.c):
 * the futures it samples, the plans it tries, the harm rule.
 *
 * Futures.  A future is the set of waves still to come from downstream.
 * mpc samples them from the scenario's own wave process (draw.c: the number
 * of waves uniform in waves_min..waves_max, each start uniform in
 * [0, wave_start_max_h], rho_c and the spill-back time uniform in their
 * ranges), conditioned on what it has seen: with m waves seen by time t
 * and a = t / wave_start_max_h, the number n >= m has the weight
 * C(n, m) a^m (1 - a)^(n - m) (m of n uniform starts before t), and the
 * n - m waves to come start uniform in [t, wave_start_max_h].  The
 * actuators to come arrive as the draw's CAVs do: a Poisson process of
 * rate V / G, each an actuator with probability p_a.  The inflow is the
 * draw's process too: each block of inflow_block_s that the horizon
 * touches (the current one included: the observer does not know it)
 * q0 U[1 - s, 1 + s], s = inflow_spread.  Its generator is its own
 * (mpc_plan_rng_seed), never the draw's.  The oracle has one future
 * instead: the draw's waves that have not entered yet, its actuators that
 * arrive within the horizon and its inflow blocks.
 *
 * Plans.  Every actuator on the road is in the rollouts; those of the law
 * run the paper's law inside each rollout (mpc_rollout.h), at one of the
 * law's settings (config.laws: laws[0] the scenario's, the others another
 * u_min or another sigma_b in eq. um, for every actuator on the law).
 * For each of the candidate actuators (downstream first, at most
 * max_actuators) an option:
 *   NONE    released now, for the whole horizon;
 *   LAW     the paper's law;
 *   HOLD k  hold_kmh[k] until it meets a jam, then the law;
 *   LATER j the law's command of the step held for later_s[j], then
 *           released (it is the law's release, delayed);
 *   WAIT j  released for later_s[j], then the law (control, delayed).
 * The other actuators follow the law.  "Nobody" is every actuator released
 * for the whole horizon.  A decision first scores every actuator on the
 * law at each setting (one batch of n_laws x F rollouts) and takes the
 * setting of least mean score; then the family grows one actuator at a
 * time (coordinate descent): each candidate in turn, downstream first,
 * gets the option of least mean score with the others at their current
 * choice, all its options but LAW (which is the current plan, scored
 * already) on all futures at once (one batch of (K - 1) x F rollouts).  A
 * decision costs one batch for "nobody" (F rollouts), one for the
 * settings and one per candidate.
 *
 * The harm rule ("does no harm by construction").  Each future f gives the
 * paired difference d_f = S(plan, f) - S(nobody, f) of the scores (TTS over
 * the horizon plus the terminal term, mpc_rollout.h), common random
 * numbers: the same futures for every plan.  A plan that commands anyone
 * is allowed only if
 *   quantile: the level-quantile of d, d_(ceil(level F)) of the sorted
 *             differences, is below 0 (it beats nobody on at least
 *             ceil(level F) of the F futures);
 *   cvar:     the mean of the worst ceil((1 - level) F) differences is
 *             below 0 (it wins even on average over its worst futures);
 *   mean:     the mean difference is below 0.
 * Of the plans scored in a decision, the allowed one of least mean score
 * is applied; "nobody" is always allowed.  With beat_law (mpc's default)
 * the reference is the paper's law, the controller mpc starts from: every
 * actuator on the law at the scenario's setting is the plan applied
 * unless nobody passes the rule against it (d_f = S(nobody, f) - S(law,
 * f)), and any other plan only if it passes the rule against nobody and
 * against that law as well: mpc leaves the law only where the futures
 * agree that it gains.
 */
#ifndef CAVSIM_MPC_PLAN_H
#define CAVSIM_MPC_PLAN_H

#include <gsl/gsl_rng.h>
#include <stdbool.h>
#include <stdint.h>

#include "control/mpc_rollout.h"
#include "core/draw.h"
#include "core/params.h"

#define MPC_MAX_HOLDS 4
#define MPC_MAX_LATER 4
#define MPC_MAX_OPTIONS (2 + MPC_MAX_HOLDS + 2 * MPC_MAX_LATER)
#define MPC_MAX_ACTUATORS 32 /* on the road in a rollout; more downstream are left out */
#define MPC_MAX_FUTURES 256

enum mpc_harm_rule { MPC_HARM_QUANTILE, MPC_HARM_CVAR, MPC_HARM_MEAN };

/* What a decision is made with (the controller's keys). */
struct mpc_config {
    double period_s;  /* decide every period_s (and when the law takes a new actuator) */
    double horizon_s; /* rollouts run this far ahead                              */
    int futures;      /* F sampled futures per decision (the oracle: 1)            */
    enum mpc_harm_rule harm_rule;
    double harm_level; /* in (0, 1]                                              */
    int n_hold;
    double hold_kmh[MPC_MAX_HOLDS];
    int n_later;
    double later_s[MPC_MAX_LATER];
    int max_actuators; /* candidates per decision, downstream first (<= 8)      */
    int n_laws;        /* settings of the law tried (laws[0]: the scenario's; 0 or 1: only it) */
    bool beat_law;     /* a plan but the scenario's law must beat that law too (harm rule) */
    struct mpc_law laws[MPC_MAX_LAWS];
};

/* Whether the plan with paired differences d[0..F-1] is allowed (see
 * above); scratch holds F doubles (sorted there). */
bool mpc_harm_ok(const double *d, int F, enum mpc_harm_rule rule, double level, double *scratch);

/* One future: the waves to come and the actuators that will enter at
 * x = 0 within the horizon (they follow the law in every plan but
 * nobody), absolute times. */
#define MPC_MAX_ARRIVALS 24
struct mpc_future {
    int n;
    struct draw_wave w[PARAMS_MAX_WAVES];
    int n_arr;
    double arr_s[MPC_MAX_ARRIVALS];
    struct mpc_inflow inflow;                 /* q_in over the horizon, the draw's blocks */
    int n_tracked;                            /* the tracked waves in this future (0: as tracked) */
    double tracked_rho_c[PARAMS_MAX_WAVES];   /* their rho_c (NAN: the tracker's)       */
    double tracked_enter_s[PARAMS_MAX_WAVES]; /* still spilling back until then (NAN: inside) */
};

/* The seed of mpc's own generator for the draw made from seed: the draw's
 * stream 21 (draw.h: the modules' streams are 16 on; 16-18 the channel,
 * 19 the EnKF, 20 the ramp detectors). */
uint64_t mpc_plan_rng_seed(uint64_t draw_seed);

/* A future sampled from p's processes given m waves seen by t_s, with the
 * arrivals over horizon_s. */
void mpc_sample_future(gsl_rng *rng, const struct params *p, double t_s, int m_seen,
                       double horizon_s, struct mpc_future *out);

/* The waves of tr at the road's end in future out: a tracked head at z = l
 * is a jam still spilling back (waves.c), of unknown rho_c and spill-back
 * time.  Its rho_c is drawn from the scenario's U[wave_rho_c_min,
 * wave_rho_c_max] above what the tracker has read (its densest jam cell:
 * a jam fills towards its rho_c, so the reading is a lower bound, and an
 * early one far below it); the time e it has spilled back so far is what
 * its jam's length took at the shock speed s = (q0 - W (P - rho_c)) /
 * (q0 / V - rho_c) behind the road's end, which lets only W (P - rho_c)
 * out; its spill-back time tau is U[max(wave_spill_min_s, e),
 * wave_spill_max_s], and its head enters at t_s + tau - e.  The other
 * waves stay as tracked. */
void mpc_sample_tracked(gsl_rng *rng, const struct params *p, const struct tracker *tr, double t_s,
                        struct mpc_future *out);

/* The oracle's future: dr's waves that have not entered by t_s, its
 * actuators arriving in (t_s, t_s + horizon_s], its inflow blocks
 * (dr made from p). */
void mpc_true_future(const struct params *p, const struct draw *dr, double t_s, double horizon_s,
                     struct mpc_future *out);

/* The oracle's present of the waves: tr with each tracked wave that is
 * one of dr's waves inside at t_s (its head, z = l + lambda_d (t - t_in)
 * over the whole steps since the step t_in it entered at, within
 * MPC_MATCH_KM of the tracked head; each draw wave matched once) given
 * that wave's head and rho_c: the tracker's head may lag the plant's by a
 * step, and a jam's life turns on which cell its head is in (waves.c).
 * A tracked wave matched to a draw wave that gone[] (NULL: none) says is
 * gone gets z_km = NAN: the tracker still sees its jam, the plant no
 * longer holds it.  A draw wave inside, not gone and matched to no tracked
 * wave (two waves in one jam, which the tracker takes for one), with its
 * head cell measured (measured NULL: every cell), is added after tr's,
 * id -1. */
#define MPC_MATCH_KM 0.3

/* Whether a wave inside with its head at z_km and jam density rho_c lives
 * on the densities rho[n_cells] it has reached (the plant's rule, waves.c:
 * some cell behind its head cell above the jam threshold, and z >= 0);
 * true where its head cell or the one behind is not measured
 * (measured[n_cells]; NULL: every cell is): no reading there. */
bool mpc_wave_lives(const struct params *p, const double *rho, const bool *measured, double z_km,
                    double rho_c);

/* The oracle's watch on the draw's waves, every step at t_s on the
 * estimate: gone[j] (kept by the caller, false at the start) becomes true
 * once draw wave j, inside at its kinematic head, no longer lives there
 * (mpc_wave_lives). */
void mpc_draw_heads_step(const struct params *p, const struct draw *dr, double t_s,
                         const double *rho_hat, const bool *measured, bool *gone);
/* l + k lambda_d T, as the CTM plant's waves reach it k steps after they
 * entered (the steps added one at a time, as waves.c does: a head on a
 * cell's boundary is in the same cell as the plant's). */
double mpc_lattice_head(const struct params *p, long k);
void mpc_true_waves(const struct params *p, const struct draw *dr, double t_s,
                    const struct tracker *tr, const bool *gone, const bool *measured,
                    struct tracker *out);

/* An actuator on the road at a decision (downstream first). */
struct mpc_candidate {
    double y_km, v_kmh;
    double u_law_kmh[MPC_MAX_LAWS]; /* each setting's law's command this step (>= V: none) */
    bool candidate;                 /* its options are tried; else it follows LAW */
};

/* The search's memory, allocated once (mpc_search_open). */
struct mpc_search {
    struct mpc_config cfg;
    struct mpc_rollouts ro;
    double *none_score; /* [F] nobody commanded, per future     */
    double *cur_score;  /* [F] the coordinate descent's current plan */
    double *law_score;  /* [F] every actuator on the scenario's law */
    double *score;      /* [K F] this batch's                    */
    double *diff;       /* [F] scratch                           */
    double *sorted;     /* [F] scratch                           */
    int steps;          /* horizon in steps                      */
    double decision_s;  /* wall time of the last decision, s     */
    /* the last decision's mean scores, veh h: nobody, every actuator on
       the law (NAN when not scored), the plan applied */
    double none_mean, law_mean, best_mean;
    int law_applied; /* the setting of the law in the plan applied */
    long decisions;  /* mpc_decide calls since open              */
};

int mpc_search_open(struct mpc_search *s, const struct params *p, const struct mpc_config *cfg);
void mpc_search_close(struct mpc_search *s);

/*
 * One decision at t_s from the estimate rho_hat and the tracked waves tr
 * (truth: the same waves at their true heads and rho_c, mpc_true_waves, or
 * NULL; mpc_rollouts_true_heads):
 * the actuators act[0..A-1] (downstream first, A <= MPC_MAX_ACTUATORS),
 * the options of the candidates among them scored on fut[0..F-1]; the plan
 * of each (until_s relative to t_s) into choice[A]: every one FREE when no
 * plan that commands anyone passes the harm rule.  Returns the mean score
 * advantage of the applied plan over nobody, veh h (0 for nobody).
 */
double mpc_decide(struct mpc_search *s, const double *rho_hat, const struct tracker *tr,
                  const struct tracker *truth, double t_s, const struct mpc_candidate *act, int A,
                  const struct mpc_future *fut, int F, struct mpc_act_plan *choice);

/* The searches a state of the controller "mpc" or "oracle"
 * (controller_mpc.c) has run since its open: its decisions, not counting
 * the steps where no actuator was a candidate. */
long mpc_controller_decisions(const void *state);

#endif
