/*
 * controller.h - actuator speeds that dissipate stop-and-go waves
 * (paper Sec. III, eq. um).
 *
 * Actuators are taken downstream first.  Each focuses on the first wave
 * downstream of it (head cell > its cell): a tracked wave, or the queue
 * behind a controlled actuator further downstream, which counts as a wave
 * with rho_d = rho_b(u), lambda_d = u, z = y.  Its speed is eq. (um) with
 * rho_bar the mean of rho_hat from its cell to the head cell; when that
 * falls below u_min it drives at u_min and the next actuator upstream takes
 * over the same wave.  An actuator with no wave ahead drives at V.
 */
#ifndef CAVSIM_CONTROLLER_H
#define CAVSIM_CONTROLLER_H

#include "params.h"
#include "plant.h"
#include "tracker.h"

/* The target of one actuator. */
struct control_focus {
    double z_km; /* head of the wave                   */
    int head_cell;
    double rho_d;      /* its discharge density, veh/km      */
    double lambda_kmh; /* its head speed, km/h               */
};

/*
 * Eq. (um): the speed that brings the actuator to the head of the wave
 * exactly when the wave is gone.  rho_bar in veh/km.  Not clamped.
 */
double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar);

/*
 * rho_bar of eq. (um): the mean of rho_hat over cells first..last
 * (inclusive); with p->rho_bar_as_printed, their sum over last - first as
 * the paper prints it (docs/MODEL.md section 7).
 */
double controller_mean_density(const struct params *p, const double *rho_hat, int first,
                               int last);

/*
 * Speeds for every CAV of cavs[0..n-1] (downstream first): V for all
 * but the actuators with a wave ahead.  focus_wave[k] (optional) gets the
 * id of the tracked wave, -2 - j for the queue behind actuator cavs[j],
 * or -1 for none.  Returns the number of controlled actuators.
 */
int controller_compute(const struct params *p, const struct plant_cav *cavs, int n,
                       const double *rho_hat, const struct tracker *tr, double *u_kmh,
                       int *focus_wave);

#endif
