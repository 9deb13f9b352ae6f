/*
 * calibrate_cal.h - what the calibration experiments share (calibrate.c on
 * the paper's freeway, calibrate_corridor.c on a corridor): SUMO started or
 * reloaded through the shim with the plant's network and vehicle types,
 * vehicles inserted at a fixed rate, positions along the main line read
 * every CAL_READ_S, counts of the vehicles crossing a point, and the
 * report's CSV rows.  Internal to the plant layer.
 *
 * Vehicle ids are a kind letter and a number shared by every kind ("h12"
 * a main-line human, "r13" an on-ramp one): prev_pos, cur_pos, cur_speed
 * and origin are indexed by that number.  The main line is one edge
 * ("main" of the freeway) or a corridor's pieces, each read at its offset
 * x0, so a position is always x along the main line, m.
 */
#ifndef CAVSIM_CALIBRATE_CAL_H
#define CAVSIM_CALIBRATE_CAL_H

#include <stdio.h>

#include "plant/sumo_corridor.h"
#include "plant/sumo_options.h"
#include "plant/sumo_shim.h"
#include "util/diag.h"

#define CAL_READ_S 1.2 /* reads every 1.2 s (a multiple of 0.1-0.6 s steps) */
#define CAL_MAX_VEH 8000
#define CAL_SLOW_MS 2.0 /* a vehicle slower than this is "in the jam" */

struct cal {
    const struct sumo_options *opt;
    const struct sumo_shim_ops *ops;
    struct sumo_shim *h;
    char net[SUMO_PATH_MAX];
    char vtypes[SUMO_PATH_MAX];
    struct diag *d;
    const struct sumo_corridor_layout *lay; /* a corridor's pieces, NULL: the freeway */
    const char *depart_lane;                /* "best" on the freeway; "free" on a corridor, where
                                               "best" keeps a lane that ends at a drop empty */
    double *prev_pos;  /* [CAL_MAX_VEH] x on the main line at the last read, -1 if off it */
    double *cur_pos;   /* [CAL_MAX_VEH] at this read                               */
    double *cur_speed; /* [CAL_MAX_VEH] speed at this read, m/s (on the main line)  */
    char *origin;      /* [CAL_MAX_VEH] the kind letter of each id                  */
    struct sumo_shim_vehicles v; /* the last edge read (the freeway: main)  */
    int next_id;
    double t; /* SUMO time */
};

/* The shim, the files (net: the network to load; the vehicle types of
 * drivers, params sumo_drivers) and the buffers; lay as in struct cal.
 * CAV_OK, or CAV_EIO / CAV_ENOMEM / the loader's error. */
int cal_open(struct cal *c, const struct sumo_options *opt, const char *net, const char *drivers,
             const struct sumo_corridor_layout *lay, struct diag *d);
void cal_close(struct cal *c);
int cal_fail(struct cal *c, const char *what);

/* Start SUMO or reload it for a fresh experiment, with its routes: r_entry
 * and r_main on the freeway; on a corridor every route from piece 0 and
 * from each on-ramp to the exit (sumo_corridor_route's ids). */
int cal_load(struct cal *c, int seed);

/* Add vehicles of kind ('h', 'r') departing at rate q (veh/h, evenly
 * spaced) over [t0, t1) on route. */
int cal_demand_kind(struct cal *c, const char *route, char kind, double q, double t0, double t1);
int cal_demand(struct cal *c, const char *route, double q, double t0, double t1);

/* Step to t and read the main line (cur_pos moved to prev_pos first). */
int cal_step(struct cal *c, double t);

/* Vehicles that crossed x (m) since the last read; of kind `kind` only
 * when kind != 0. */
int cal_crossed_kind(const struct cal *c, double x, char kind);
int cal_crossed(const struct cal *c, double x);

/* The report: its header, and one row (NaN an empty field), flushed; f may be NULL. */
void cal_header(FILE *f);
void cal_row(FILE *f, const char *q, double v, const char *unit, double ctm, const char *note);

#endif
