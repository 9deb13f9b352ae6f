/*
 * controller.h - actuator speeds that dissipate stop-and-go waves
 * (paper Sec. III, eq. um), with the guards a microscopic plant needs.
 *
 * Actuators are taken downstream first.  Each focuses on the first wave
 * downstream of it (head cell > its cell): a tracked wave, or the queue
 * behind a controlled actuator further downstream, which counts as a wave
 * with rho_d = rho_b(u), lambda_d = u, z = y.  Its speed is eq. (um) with
 * rho_bar the mean of rho_hat from its cell to the head cell, generalised
 * to the passing flow measured on the plant (params_pass_flow); when that
 * falls below u_min it drives at u_min and the next actuator upstream
 * takes over the same wave.  An actuator with no wave ahead drives at V.
 *
 * Guards (docs/MODEL.md section 7; each off at 0 in the scenario):
 *   - guard_entry_km: no command close to x = 0, where a slow actuator
 *     blocks the insertion of new vehicles;
 *   - release_at_tail: an actuator that cannot dissolve its wave (u_min
 *     reached) and has reached the jam's tail is released and the wave
 *     handed upstream: it neither crawls through the jam nor leaves its
 *     head as a bottleneck;
 *   - release_timeout_s, release_free_steps: an actuator commanded for
 *     too long, or whose road ahead (up to its wave's head) was free
 *     wherever it was measured for a number of steps in a row, is released
 *     from that wave whatever the estimate says: a stale estimate cannot
 *     hold the road closed.  These need memory between steps: a
 *     controller_memory per CAV.
 *
 * Controllers as plug-ins (the strategy tables of STYLE.md, like
 * plant_ops): a controller is a struct controller_ops chosen by name (the
 * scenario key `controller`, controller_find).  The loop owned by the
 * caller (experiment.c) is, per run:
 *     ops->open(p, dr, &state, d)                once, on the run's (p, dr)
 *     ops->step(state, &in, u, focus)            every step under control
 *     ops->close(state)                          at the end
 * The paper's law above is the implementation "paper"
 * (controller_paper.c: controller_compute and controller_remember, with the
 * guards' memory in its state).  Adding a controller is one file defining
 * its ops and one line in the registry (controller.c).
 *
 * What a step reads is struct controller_input: the observer's estimate
 * (rho_hat, measured), the tracked waves (tr), the time, and the CAVs of
 * the view (cavs, downstream first); the ones it may command are those of
 * type CAV_ACTUATOR, the others it must leave at V.  A controller that
 * acts from an actuator's local view (its gap to the vehicle ahead and that
 * vehicle's speed, as FollowerStopper and PI with saturation do) reads it
 * from the same cavs[]: struct plant_cav does not carry it today, so such a
 * controller comes with two fields of struct plant_cav, filled by the
 * plants that can measure them (SUMO): gap_m, the bumper-to-bumper distance
 * to the leader in m (INFINITY: none ahead), and leader_v_kmh, the leader's
 * speed in km/h (NaN: none); a plant that cannot (the CTM) gives the
 * "none" values and such a controller is refused on it at open.
 *
 * Per step, owned by the paper's implementation (or a test):
 *     controller_compute(p, in, u, focus)       speeds and focus waves
 *     controller_remember(p, in, u, focus, mem) update the guards' memory
 */
#ifndef CAVSIM_CONTROLLER_H
#define CAVSIM_CONTROLLER_H

#include <stdbool.h>
#include <stddef.h>

#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"
#include "util/diag.h"
#include "estimation/tracker.h"

/* The target of one actuator. */
struct control_focus {
    double z_km; /* head of the wave                   */
    int head_cell;
    double rho_d;      /* its discharge density, veh/km      */
    double lambda_kmh; /* its head speed, km/h               */
};

/* No focus: a value no wave id takes (ids are >= 0, queues -2 - cav id). */
#define CONTROLLER_NO_FOCUS (-1)

/* What the controller remembers of one CAV (indexed by draw id). */
struct controller_memory {
    int focus;         /* wave it is commanded for, CONTROLLER_NO_FOCUS if none */
    double since_s;    /* time it has been commanded since (any wave), s        */
    int free_steps;    /* consecutive steps no measurement ahead showed congestion */
    int released_from; /* wave a guard released it from, CONTROLLER_NO_FOCUS   */
};

/* Every CAV uncommanded, nothing released. */
void controller_memory_init(struct controller_memory *mem, int n);

/* What the controller sees at one step. */
struct controller_input {
    const struct plant_cav *cavs; /* [n], downstream first                   */
    int n;
    const double *rho_hat;               /* [n_cells] the estimate                  */
    const bool *measured;                /* [n_cells] measured this step (guards)   */
    const struct tracker *tr;            /* the tracked waves                       */
    double t_s;                          /* time, s                                 */
    const struct controller_memory *mem; /* by draw id; NULL: no memory guards
                                            (the paper's own; through the ops its
                                            state's, whatever is given here)   */
};

/*
 * The generalised eq. (um): the speed that brings the actuator to the head
 * of the wave exactly when the vehicles between them are gone, with the
 * flow passing it q_pass(u) = params_pass_flow(p, u).  rho_bar in veh/km.
 * Not clamped; below u_min (or -INFINITY) when no speed in [u_min, V]
 * makes it.  Without a measured table it is the paper's closed form.
 */
double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar);

/*
 * rho_bar of eq. (um): the mean of rho_hat over cells first..last
 * (inclusive); with p->rho_bar_as_printed, their sum over last - first as
 * the paper prints it (docs/MODEL.md section 7).
 */
double controller_mean_density(const struct params *p, const double *rho_hat, int first, int last);

/*
 * Speeds for every CAV of in->cavs (downstream first): V for all but the
 * actuators with a wave ahead.  focus_wave[k] (optional) gets the id of
 * the tracked wave, -2 - id for the queue behind actuator id, or
 * CONTROLLER_NO_FOCUS: the wave the actuator focuses on, commanded or held
 * back by a guard.  Returns the number of controlled actuators.
 */
int controller_compute(const struct params *p, const struct controller_input *in, double *u_kmh,
                       int *focus_wave);

/*
 * An actuator commanded u_kmh < V at the last step that moves at its
 * command (v_kmh) holds the traffic behind it back: its queue is not a wave
 * (the cells handed to tracker_update).  One held to a lower speed by the
 * traffic ahead (inside a jam) does not: the jam behind it is still the jam.
 * The 1 km/h margin takes SUMO's speed noise.
 */
bool controller_acts_as_bottleneck(const struct params *p, double u_kmh, double v_kmh);

/* After controller_compute: update mem (by draw id) for the next step. */
void controller_remember(const struct params *p, const struct controller_input *in,
                         const double *u_kmh, const int *focus_wave, struct controller_memory *mem);

/* ---- controllers as plug-ins ----------------------------------------- */

/*
 * One controller.  p and dr given to open outlive the state (the run's);
 * open allocates the state (CAV_OK, or CAV_ENOMEM / CAV_EINVAL with d
 * filled, *state then NULL and nothing left allocated), close frees it
 * (NULL is fine).  step writes, for every
 * in->cavs[k], u_kmh[k] (>= V: not commanded) and focus_wave[k] (the id of
 * the wave it acts on, as controller_compute's, or CONTROLLER_NO_FOCUS),
 * both [in->n] owned by the caller; it returns the number of actuators
 * commanded below V.  A step never allocates.
 */
struct controller_ops {
    const char *name; /* the value of the scenario key controller */
    int (*open)(const struct params *p, const struct draw *dr, void **state, struct diag *d);
    int (*step)(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave);
    void (*close)(void *state);
    /* it acts from the actuators' local view (plant_cav.gap_m,
       leader_v_kmh): refused on a plant without one (controller_open_on) */
    bool needs_local_view;
    /* Optional (NULL: a controller without signs): after step, the limit
     * each fixed speed-limit sign shows, km/h (>= V: none), as an array of
     * *n_signs owned by the state and valid until its next step or close;
     * before any step: no limit anywhere.  experiment.c hands it to the
     * plant in struct plant_command. */
    const double *(*signs)(void *state, int *n_signs);
};

/* ---- vsl: SPECIALIST (Hegyi et al. 2008; docs/MODEL.md section 15) ---- */

/*
 * The five states and the fronts of SPECIALIST for one jam, on the
 * model's triangular FD q(rho) = min(V rho, W (P - rho)); densities veh/km,
 * flows veh/h, front speeds km/h (negative: upstream).
 *   1 upstream of the jam (rho1 measured, on the FD)
 *   2 the jam (rho2 = its density, on the FD's congested branch)
 *   3 the speed-limited zone: rho3 = rho1, q3 = v_lim rho3 (the limited
 *     branch: the traffic in the zone when the signs switch on slows down)
 *   4 the jam's outflow (rho4 = params_rho_discharge(rho2), q4 = V rho4)
 *   5 the zone's outflow (q5 = q3 on the free branch: rho5 = q3 / V)
 * Each front moves at (q_i - q_j) / (rho_i - rho_j).  The jam's tail, fed by
 * 5 and then 3, moves at s_tail = min(s25, s23) (the slower to shrink it);
 * its head at s24.
 */
struct vsl_fronts {
    double rho1, q1, rho2, q2, rho3, q3, rho4, q4, rho5, q5;
    double s12, s23, s24, s25, s_tail;
    bool resolvable;    /* rho1 <= sigma < rho2 and s_tail > s24: the jam shrinks */
    double t_resolve_h; /* the jam of the given length gone, h (INFINITY: never) */
    double zone_km;     /* the least zone that lasts that long: t_resolve (v_lim - s_tail) */
};

/* The fronts of a jam of jam_km between states rho1 and rho2 (see above). */
void controller_vsl_fronts(const struct params *p, double rho1, double rho2, double jam_km,
                           struct vsl_fronts *f);

/* The implementations (one file each) and the registry of them. */
extern const struct controller_ops controller_paper_ops; /* controller_paper.c */
extern const struct controller_ops controller_jad_ops;   /* controller_jad.c   */
extern const struct controller_ops
    controller_followerstopper_ops;                       /* controller_followerstopper.c */
extern const struct controller_ops controller_pi_sat_ops; /* controller_pi_sat.c */

/*
 * ops->open on (p, dr) for a run on a plant that has (has_local_view) or
 * has not the actuators' local view: a controller that needs it is
 * refused on a plant without (CAV_EINVAL, field "controller", one line
 * saying why), else as ops->open.
 */
int controller_open_on(const struct controller_ops *ops, const struct params *p,
                       const struct draw *dr, bool has_local_view, void **state, struct diag *d);

/*
 * Whether p's controller can run on plant (its factory's name) before
 * anything runs (a front end checks before it opens its outputs): the
 * refusal above on a plant without the local view, and on SUMO one whose
 * speed-limit signs it cannot build (plant_sumo_check_signs: a corridor).
 * CAV_OK, or CAV_EINVAL (field "controller"); an unknown name passes (the
 * scenario refuses it).
 */
int controller_check_plant(const struct params *p, const char *plant, bool has_local_view,
                           struct diag *d);
extern const struct controller_ops controller_vsl_ops;    /* controller_vsl.c   */
extern const struct controller_ops controller_mpc_ops;    /* controller_mpc.c: predictive */
extern const struct controller_ops controller_oracle_ops; /* controller_mpc.c: hindsight */

/* The controller of that name, or NULL. */
const struct controller_ops *controller_find(const char *name);

/*
 * A controller variant, as a sweep lists it (sweep.controller): a name, or a
 * name and settings of its keys, "NAME+KEY=VALUE+KEY=VALUE"
 * ("paper+reserve_below=2").  The ops of NAME, or NULL if NAME is unknown
 * or a setting is not KEY=VALUE with both sides non-empty (the scenario
 * checks the keys and values themselves).
 */
#define CONTROLLER_VARIANT_MAX 64 /* longest variant text, with its terminator */
const struct controller_ops *controller_find_variant(const char *variant);

/* The known names, in the registry's order, as the help lists them. */
#define CONTROLLERS_LIST "paper, jad, followerstopper, pi_sat, vsl, mpc, oracle"

/* The known names, comma-separated (CONTROLLERS_LIST), into buf (always
 * terminated). */
void controller_names(char *buf, size_t size);

#endif
