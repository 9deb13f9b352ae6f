/*
 * ring.h - the ring experiment of Stern et al. (TR-C 2018) on SUMO
 * (cavsim ring; docs/RESULTS.md, "The ring"): human drivers on a
 * single-lane loop form a stop-and-go wave by themselves; from
 * control_from_s on, vehicle 0 runs a controller from its own gap and
 * leader speed (FollowerStopper or PI with saturation, through the same
 * controller_ops as on the freeway), or nothing (controller "none").
 * Every step: read the ring, command vehicle 0, write the step's rows,
 * advance.  Statistics over t >= measure_from_s: the speed standard
 * deviation over all vehicles and times (pooled), the mean speed, fuel per
 * distance from SUMO's emission model, collisions, emergency stops.
 */
#ifndef CAVSIM_RING_H
#define CAVSIM_RING_H

#include <stdio.h>

#include "core/params.h"
#include "plant/sumo_ring.h"
#include "util/diag.h"

#define RING_SPEED_LIMIT_KMH 50.0 /* the ring's edges (sumo_net/ring.edg.xml): V here */
#define RING_FUEL_G_PER_L 745.0   /* gasoline density for L/100 km, g/L */

struct ring_setup {
    struct sumo_ring_options ring;
    char controller[PARAMS_NAME_MAX]; /* "none", or a controller_find name needing a local view */
    double duration_s;
    double control_from_s; /* the controller acts from here on (humans only before), s */
    double measure_from_s; /* statistics from here on, s                               */
    struct params p;       /* the controllers' keys (fs_*, pi_*); ring_run sets step_s and v_kmh */
    int (*stop)(void);     /* non-zero (a signal number): stop before the next step, e.g.
                              stop_signal_caught; NULL (the default): never            */
};

struct ring_result {
    double speed_std_ms;  /* pooled over vehicles and steps, t >= measure_from_s */
    double mean_speed_ms; /* ... their mean                                       */
    double fuel_g_km;     /* fuel burnt / distance driven, all vehicles, g/km     */
    double fuel_l_100km;  /* the same in L/100 km (RING_FUEL_G_PER_L)             */
    long collisions;      /* sum over steps of the vehicles colliding (whole run)  */
    long emergency_stops; /* sum over steps of vehicles making an emergency stop  */
    double min_gap0_m;    /* vehicle 0's smallest gap under control, m (INFINITY: none) */
    double loop_m;        /* the driven circumference, m                         */
};

/* The ring's defaults: 22 vehicles, 260 m, 0.1 s, EIDM, 1200 s, no
 * controller, p from params_default; control_from_s and measure_from_s NaN:
 * "not given", which ring_setup_resolve makes a quarter and a half of the
 * duration (300 s and 600 s of 1200 s). */
void ring_setup_default(struct ring_setup *s);
void ring_setup_resolve(struct ring_setup *s);

/*
 * Run s; steps (optional) gets the header and one row per vehicle and step:
 * t_s,id,x_m,v_ms,a_ms2,fuel_mgs,u_ms (u_ms: vehicle 0's command, empty
 * when it drives itself).  CAV_OK, or CAV_EINVAL (setup: unknown
 * controller, one that does not act from a local view, bad times),
 * CAV_EPLANT, CAV_EIO (a failed write, or s->stop() said N: "interrupted
 * by signal N"), with d filled.
 */
int ring_run(const struct ring_setup *s, FILE *steps, struct ring_result *res, struct diag *d);

/* summary.csv: its header, and the row of (s, res) with the run's
 * parameters, seed and cavsim version. */
void ring_write_summary(FILE *f, const struct ring_setup *s, const struct ring_result *res);

#endif
