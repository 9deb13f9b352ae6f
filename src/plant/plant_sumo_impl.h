/*
 * plant_sumo_impl.h - the parts of the SUMO plant (plant_sumo.h) and what
 * they share: the session (one SUMO kept across a factory's runs) and the
 * state of one run on it.  Internal to src/plant: only plant_sumo*.c
 * include it.
 *
 *   plant_sumo.c          the plant's ops (observe, command, advance,
 *                         destroy), its counts, the timed run
 *   plant_sumo_session.c  the session and the factory; opening a run: the
 *                         network, SUMO started or reloaded, the routes,
 *                         plant time 0
 *   plant_sumo_demand.c   the arrivals handed to SUMO, the demand due, the
 *                         waves' gate speeds and events
 *   plant_sumo_place.c    the vehicles of t = 0
 *   plant_sumo_read.c     the vehicles on the main line into cells, the
 *                         CAVs, entered and left, the actuators' leaders
 *   plant_sumo_gui.c      sumo-gui: its view, frames and the CAVs' colours
 *
 * Time: SUMO starts at 0; the initial vehicles are added at 0 and are
 * inserted, at their positions and not yet moved, by SUMO's first step, so
 * plant time 0 is SUMO time t0 = one step length, and an arrival at plant
 * time tau departs at SUMO time t0 + tau.
 *
 * Counting: every vehicle has a slot (initial humans, arriving humans,
 * CAVs).  A vehicle first seen on `main` has entered (unless it was placed
 * there at t = 0); one that was on `main` at the last read and is not now
 * has left.  demand counts the arrivals due by t, and the queue n_0 is
 * demand - entered: the vehicles SUMO could not insert yet (its pending
 * vehicles, up to those due within the last SUMO step).  TTS adds
 * T * (n_0 + vehicles on main) after each step, as the CTM plant does.
 */
#ifndef CAVSIM_PLANT_SUMO_IMPL_H
#define CAVSIM_PLANT_SUMO_IMPL_H

#include <stdbool.h>
#include <stddef.h>

#include "core/corridor.h"
#include "plant/plant.h"
#include "plant/sumo_options.h"
#include "plant/sumo_corridor.h"
#include "plant/sumo_shim.h"

#define NET_SPEED_MS 27.78 /* speed limit of every edge in sumo_net/freeway.edg.xml */
#define MAIN_EDGE "main"
#define GATE_EDGE "gate"
#define EXIT_EDGE "exit"
#define ROUTE_ID "r_main"
#define LC_MODE_DEFAULT 1621     /* SUMO's default lane-change mode              */
#define LC_MODE_KEEP 512         /* no own lane changes; others' gaps respected  */
#define SPEED_MODE_SAFE 31       /* SUMO's default: safe speed, accel/decel limits */
#define LEADER_LOOKAHEAD_M 300.0 /* an actuator's leader further than this: none */
#define EDGE_ID_MAX 24

/* Colours of a CAV in sumo-gui (plant_sumo_gui.c): the type's own, or one of these. */
enum { COL_TYPE = -1, COL_SENSE_INACTIVE, COL_SENSE_PROBE, COL_SENSE_ACTUATOR, COL_CONTROLLED };

/* ---- the session: one SUMO kept across the runs of a factory -------------- */

struct sumo_session {
    struct sumo_options opt;
    const struct sumo_shim_ops *ops;
    struct sumo_shim *h; /* NULL until the first open, and after SUMO died */
    bool busy;           /* a plant is open on it */
    bool gui;            /* the SUMO at the other end shows a view (sumo-gui) */
    char label[256];     /* names the runs' own files (plant_factory.label) */
};

/* ---- the plant ---------------------------------------------------------- */

struct gate_event {
    double t_s; /* plant time, s */
};

struct plant_sumo {
    struct sumo_session *s;
    const struct params *p;
    const struct draw *dr;
    struct plant_needs needs; /* what the run asked for (its controller's) */
    double dt;                /* SUMO step, s                               */
    double t0;                /* SUMO time of plant time 0                  */
    int step;
    double cell_m;
    double *rho;            /* [n_cells] veh/km                           */
    double *speed;          /* [n_cells] mean speed of its vehicles, km/h (NaN: empty) */
    struct plant_cav *cavs; /* [dr->n_cavs] on main now, downstream first */
    int n_cavs_on;
    /* vehicle slots: [0, n_init) initial humans, [n_init, n_init + n_h)
     * arriving humans, then the draw's CAVs */
    int n_init, n_h;
    double *h_time;       /* [n_h] arrival times of the humans, s        */
    int next_h, next_c;   /* next arrival not yet handed to SUMO         */
    unsigned char *state; /* [slots] 0 not yet on main, 1 on main, 2 left */
    int *stamp;           /* [slots] read that last saw it on main       */
    int *on, n_on;        /* [slots] slots on main at the last read      */
    int *on_next;         /* scratch                                     */
    int read_no;
    /* per CAV (draw index) */
    double *cav_u;  /* commanded speed, km/h; < 0: released        */
    int *cav_color; /* colour code last set, -1: the type's own    */
    int *cav_lane;  /* lane index at the last read, -1: not on main */
    /* waves */
    double gate_speed[PARAMS_MAX_WAVES]; /* m/s while wave k spills back */
    struct gate_event ev[2 * PARAMS_MAX_WAVES];
    int n_ev, next_ev;
    double gate_now; /* current gate speed limit, m/s               */
    /* the paper's road's segment: "main", or one edge per sign
     * (needs.signs, sumo_net.h); a corridor reads corr's pieces */
    int n_edges;
    char (*edge)[EDGE_ID_MAX]; /* [n_edges] ids, upstream first              */
    const char **edge_ptr;     /* [n_edges + 2] the ids, then gate and exit (the route) */
    double *edge_x0_m;         /* [n_edges] x of each edge's upstream end, m  */
    double *edge_ms;           /* [n_edges] its max speed now, m/s            */
    /* counters */
    int added;
    double demand, entered, left, tts;
    int n_main;
    char vid[32];
    /* SUMO's own files and sumo-gui frames of this run */
    /* a corridor (docs/CORRIDOR.md, "On SUMO"); NULL on the paper's road.
     * Slots go on after the CAVs with the on-ramp vehicles; entered and
     * left stay the main line's ends, the ramps are counted here. */
    struct sumo_corridor_run *corr;
    unsigned char *off_bound; /* [slots] 1: routed to an off-ramp          */
    int *cav_acc;             /* [n_cavs] 1: on an acceleration piece      */
    int next_r;               /* next on-ramp vehicle not handed to SUMO  */
    double ramp_demand, ramp_entered, off_left;
    double merged[CORRIDOR_MAX_RAMPS];      /* merged in the last step, per on-ramp */
    double merged_vehh[CORRIDOR_MAX_RAMPS]; /* the same as veh/h                 */
    char out_dir[SUMO_PATH_MAX];            /* "" : no --sumo-output */
    char shots_dir[SUMO_PATH_MAX];          /* "" : no --screenshots */
    double next_shot_s;                     /* plant time of the next frame, s */
};

/* ---- plant_sumo.c ---- */

extern const struct plant_ops psumo_ops;
void psumo_destroy(void *impl);
/* The run's vehicle slots: initial humans, arriving humans, CAVs, on-ramp vehicles. */
int psumo_slots(const struct plant_sumo *ps);
/* CAV_EPLANT "SUMO (backend) <what> failed: <SUMO's message>"; a dead SUMO
 * is dropped (the next open starts a new one). */
int psumo_fail(struct plant_sumo *ps, struct diag *d, const char *what);
/* SUMO's vehicle type of a CAV type; a CAV's SUMO id (in ps->vid, valid
 * until the next call). */
const char *psumo_cav_type(enum cav_type t);
const char *psumo_cav_id(struct plant_sumo *ps, int id);

/* ---- plant_sumo_session.c ---- */

/* Close the session's SUMO, if any. */
void psumo_session_drop(struct sumo_session *s);

/* ---- plant_sumo_demand.c ---- */

/* Hand SUMO the arrivals due in [t_from, t_to) (plant time, s). */
int psumo_add_arrivals(struct plant_sumo *ps, double t_from, double t_to, struct diag *d);
/* The main line's (on-ramps') arrivals due by plant time t. */
double psumo_demand_by(const struct plant_sumo *ps, double t);
double psumo_ramp_demand_by(const struct plant_sumo *ps, double t);
/* The gate's speed at plant time t, m/s; the waves' gate speeds and events. */
double psumo_gate_speed_at(const struct plant_sumo *ps, double t);
int psumo_waves_setup(struct plant_sumo *ps, struct diag *d);

/* ---- plant_sumo_place.c ---- */

/* The route from the paper's road's segment edge e. */
void psumo_route_id(int e, char *out, size_t size);
/* The vehicles of t = 0, where the draw puts them. */
int psumo_place_initial(struct plant_sumo *ps, struct diag *d);

/* ---- plant_sumo_read.c ---- */

/* Bin the vehicles on the main line, list the CAVs, update entered/left. */
int psumo_read_main(struct plant_sumo *ps, struct diag *d);

/* ---- plant_sumo_gui.c ---- */

int psumo_gui_prepare(struct plant_sumo *ps, struct diag *d);
int psumo_gui_frames(struct plant_sumo *ps, double t, struct diag *d);
/* CAV id (SUMO id vid) coloured for sumo-gui as controlled / sensing. */
int psumo_gui_colour(struct plant_sumo *ps, int id, const char *vid, bool controlled, bool sensing,
                     struct diag *d);

#endif
