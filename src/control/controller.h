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
 * Per step, owned by the caller:
 *     controller_compute(p, in, u, focus)       speeds and focus waves
 *     controller_remember(p, in, u, focus, mem) update the guards' memory
 */
#ifndef CAVSIM_CONTROLLER_H
#define CAVSIM_CONTROLLER_H

#include <stdbool.h>

#include "core/params.h"
#include "plant/plant.h"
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
    const struct controller_memory *mem; /* by draw id; NULL: no memory guards      */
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

#endif
