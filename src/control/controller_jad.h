/*
 * controller_jad.h - jam-absorption driving (Nishi, Tomoeda, Shimura and
 * Nishinari, "Theory of jam-absorption driving", Transp. Res. B 50, 2013),
 * the controller "jad" (controller_jad.c; docs/MODEL.md section 7b).
 *
 * One actuator per tracked wave drives "slow-in" at the constant speed that
 * brings it to the place where the jam vanishes just as it vanishes, then
 * "fast-out" at V.  The jam vanishes where its tail meets its head: the
 * head moves at lambda_d, the tail at the shock speed between the inflow
 * and the jam.  The inflow is first the state rho_in seen upstream of the
 * tail; from the moment the state let through by the slowed actuator,
 * rho_p = q_pass(u) / (V - u), reaches the tail (its front leaves the
 * actuator at V), it is rho_p.  With q_pass = 0 (nobody passes, Nishi's
 * single lane) this is the paper's own construction.
 *
 * jad_meeting is that kinematics, for one actuator and one wave, in the
 * units of params.h; the step (jad_ops in controller.h) picks the actuator.
 */
#ifndef CAVSIM_CONTROLLER_JAD_H
#define CAVSIM_CONTROLLER_JAD_H

#include <stdbool.h>

#include "core/params.h"

/* The jam seen now (t = 0): head z, tail, densities. */
/* jad's own parameter block (its keys, controller_jad.c; the registry
 * keeps it in struct params: controller_block(p, &controller_jad_ops)). */
struct jad_params {
    double u_min_kmh; /* jad_u_min_kmh: lowest absorbing speed, km/h            */
    double replan_s;  /* jad_replan_s: a planned speed is kept this long, s; 0:
                         planned every step                                 */
    double inflow_km; /* jad_inflow_km: rho_in is the mean rho_hat this far
                         behind the tail, km (at least one cell)             */
};

struct jad_jam {
    double z_km;       /* head, km                                   */
    double tail_km;    /* upstream end of the jam, km (< z_km)       */
    double rho_c;      /* jam density, veh/km                        */
    double lambda_kmh; /* head speed, km/h (negative)                */
    double rho_in;     /* the inflow state upstream of the tail, veh/km */
};

/* Where and when it vanishes for an actuator at y driving at u. */
struct jad_plan {
    double t_h;     /* t*, from now, h (INFINITY: never)          */
    double x_km;    /* x*, where the tail meets the head, km      */
    double tf_h;    /* when the front of rho_p reaches the tail, h */
    double u_kmh;   /* (x* - y) / t*, not clamped                 */
    bool by_itself; /* the jam vanishes before the front arrives  */
};

/* The flow of the FD's triangle at rho (without the capacity drop):
 * min(V rho, W (P - rho)), veh/h. */
double jad_flow(const struct params *p, double rho);

/* The shock speed between states a and b, (q(a) - q(b)) / (a - b) with the
 * jam's flow q(rho_c) = W (P - rho_c), km/h. */
double jad_shock_kmh(const struct params *p, double rho_a, double q_a, double rho_b, double q_b);

/*
 * t*, x* and u for an actuator at y_km (upstream of the tail) that lets
 * through the state of q_pass(u) (params_pass_flow; the CTM's law gives
 * rho_p = sigma - sigma_b whatever u).  With a measured table rho_p depends
 * on u: u is then the fixed point of a few iterations from u_min.  t_h is
 * INFINITY (and u NaN) when even the thinned inflow lets the jam grow.
 */
struct jad_plan jad_meeting(const struct params *p, const struct jad_params *jp,
                            const struct jad_jam *j, double y_km);

#endif
