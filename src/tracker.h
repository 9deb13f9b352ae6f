/*
 * tracker.h - stop-and-go waves as the estimator sees them, found on the
 * reconstructed density rho_hat.
 *
 * Every congested run of cells (rho_hat > sigma) whose densest cell reaches
 * wave_detect_rho is a wave (a run that does not is congestion but no jam:
 * an actuator's queue, or the counting noise of microscopic densities), with a tail
 * (its upstream-most cell), a head z (its downstream end), a jam density
 * rho_c (mean over the run), a discharge density rho_d and head speed
 * lambda_d (params_rho_discharge, params_lambda_d).  A wave keeps its id
 * from step to step when its predicted head falls on or next to the run.
 * The head is placed from the data while a sensing CAV measures it (the
 * head cell and the cell after it are measured), and otherwise moves at
 * lambda_d; it never lags behind congestion that has been measured.  Runs
 * that end at a controlled actuator are its own queue (a bottleneck, which
 * the controller handles), not waves.
 */
#ifndef CAVSIM_TRACKER_H
#define CAVSIM_TRACKER_H

#include <stdbool.h>

#include "params.h"

#define TRACKER_MAX 64

struct tracked_wave {
    int id;
    int tail_cell, head_cell;
    double z_km;        /* head, km                                     */
    double rho_c;       /* estimated jam density, veh/km                */
    double rho_d;       /* its discharge density, veh/km                */
    double lambda_kmh;  /* head speed, km/h (negative: upstream)        */
    bool head_measured; /* this step's head position came from data     */
};

struct tracker {
    int n;
    struct tracked_wave w[TRACKER_MAX]; /* ordered downstream first     */
    int next_id;
};

void tracker_init(struct tracker *tr);

/*
 * Re-find the waves on rho_hat(t).  measured[i] says cell i was measured
 * this step.  bottleneck_cell[0..n_bottlenecks-1] are the cells of
 * controlled actuators.
 */
void tracker_update(struct tracker *tr, const struct params *p, const double *rho_hat,
                    const bool *measured, const int *bottleneck_cell, int n_bottlenecks);

/* Move every head by lambda_d T (the prediction to t + T). */
void tracker_predict(struct tracker *tr, const struct params *p);

#endif
