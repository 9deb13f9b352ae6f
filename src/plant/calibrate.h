/*
 * calibrate.h - measuring the SUMO network's traffic against the CTM.
 *
 * sumo_calibrate() runs a few short SUMO experiments on the network and
 * vehicle types of the options (the same files the SUMO plant uses) and
 * writes one CSV row per measured quantity, beside the CTM value it
 * corresponds to (docs/SUMO.md has the table and how it was used):
 *
 *   free-flow speed and capacity   saturated demand from the entry stretch,
 *                                  best 5-min flow at x = 2.5 km
 *   queue discharge, jam density,  a standing jam made by closing the gate
 *   head (wave) speed              for 4 min, then opened
 *   flow past a slowed actuator    one CAV held at 10, 20, 30, 50, 70 km/h
 *                                  in the right and in the left lane under
 *                                  saturated demand: the passing flow in its
 *                                  frame, the controller's q_pass(u)
 *                                  (scenario keys pass_u_kmh, pass_vehh)
 *   a plant wave                   the SUMO plant with one draw wave: how far
 *                                  upstream the jam gets and how fast
 *
 * The columns are quantity,value,unit,ctm,comment.  Nothing is printed;
 * rows are flushed as they are measured.  Takes about 30-60 s with libsumo.
 */
#ifndef CAVSIM_CALIBRATE_H
#define CAVSIM_CALIBRATE_H

#include <stdio.h>

#include "util/diag.h"
#include "core/params.h"
#include "plant/sumo_options.h"

#define CAL_PASS_POINTS 5

/* The measured figures, also returned to the caller (NaN where an
 * experiment could not tell). */
struct sumo_calibration {
    double v_free_kmh;                    /* mean speed in free flow                     */
    double capacity_vehh;                 /* best sustained 5-min flow, both lanes        */
    double discharge_vehh;                /* flow out of a standing jam                   */
    double jam_density;                   /* veh/km, both lanes, inside the standing jam  */
    double head_speed_kmh;                /* speed of the jam's downstream end (< 0: upstream) */
    double tail_speed_kmh;                /* speed of its upstream end under the demand   */
    double pass_u_kmh[CAL_PASS_POINTS];   /* 10, 20, 30, 50, 70 km/h          */
    double pass_vehh[2][CAL_PASS_POINTS]; /* passing an actuator held at u, in
                                             its frame; [lane]: 0 right, 1 left */
    double downstream_vehh[2][CAL_PASS_POINTS]; /* flow ahead of it, at a fixed point */
    double wave_reach_km;  /* how far upstream of x = l the plant wave's jam got */
    double wave_speed_kmh; /* its head speed                               */
    double wave_life_s;    /* how long it lasted                           */
};

/*
 * On a corridor (corridor_active), sumo_calibrate_corridor() measures its
 * first on-ramp merge and its first lane drop instead, on the corridor's own
 * network (sumo_corridor_net_for: the file the SUMO plant runs) with the
 * plant's vehicle types: the main line from piece 0 and the ramp fed above
 * what the bottleneck passes for CAL_CORR_RUN_S, the flow counted 1.2 s by
 * 1.2 s at x_down (500 m past the bottleneck), x_up (100 m before it) and
 * where ramp vehicles come onto the main line (docs/SUMO.md, "Corridor
 * calibration").
 */
#define CAL_CORR_RUN_S 1500.0   /* each experiment, s                      */
#define CAL_CORR_WINDOW_S 600.0 /* the queued window: its last 600 s        */
struct sumo_bottleneck_calibration {
    double x_km;               /* where it is (merge: the ramp's join)      */
    int lanes_up, lanes_down;  /* SUMO lanes before it and after it          */
    double x_up_km, x_down_km; /* the counting points                       */
    double demand_main_vehh;   /* the demand handed to SUMO, main line        */
    double demand_ramp_vehh;   /* on the ramp (0: a lane drop)                */
    double capacity_vehh;      /* best 5-min flow at x_down, the whole run     */
    double discharge_vehh;     /* mean flow at x_down over the window          */
    double main_share;         /* main-line vehicles' share of that flow       */
    double ramp_vehh;          /* ramp vehicles' flow at x_down, the window    */
    double main_queued;        /* share of the window's reads with a queue before it */
    double ramp_queued;        /* ... with a queue on the ramp edge            */
    long out_veh, main_veh,
        ramp_veh;    /* over the window: past x_down, past x_up, onto the main line from the ramp */
    long stored_veh; /* change of the vehicles on [x_up, x_down)     */
};
struct sumo_corridor_calibration {
    int has_merge, has_drop;
    struct sumo_bottleneck_calibration merge, drop;
    double alpha_fit; /* the alpha whose settled drop discharge / capacity is the measured one */
};
int sumo_calibrate_corridor(const struct sumo_options *opt, const struct params *p,
                            FILE *report_csv, struct sumo_corridor_calibration *out,
                            struct diag *d);

/*
 * Run the experiments with the SUMO of opt (backend, network, vehicle
 * types, step) using p for the CTM side (V, sigma, W, P, alpha; p checked).
 * Writes rows to report_csv (may be NULL) and fills out (may be NULL).
 * Returns CAV_OK or the plant's error (CAV_EPLANT, CAV_EIO) with d filled.
 */
int sumo_calibrate(const struct sumo_options *opt, const struct params *p, FILE *report_csv,
                   struct sumo_calibration *out, struct diag *d);

/* The first line of every calibration file (calibrate_cal.c writes it). */
#define CAL_CSV_HEADER "quantity,value,unit,ctm,comment"

/*
 * `cavsim calibrate`'s measurement (calibrate_report.c): a corridor's
 * bottlenecks (sumo_calibrate_corridor) or the paper's segment
 * (sumo_calibrate), rows into csv, then the scenario lines that use the
 * results printed to lines ("calibration written to <shown>", the q_pass
 * table, merge_priority, alpha).  A signal noted by util/stop_signal stops
 * the experiments at their next SUMO step: CAV_EIO "interrupted by signal
 * N".  CAV_OK or the experiments' error; nothing is printed on error.
 */
int calibrate_run(const struct sumo_options *opt, const struct params *p, FILE *csv, FILE *lines,
                  const char *shown, struct diag *d);

#endif
