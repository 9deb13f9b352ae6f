/*
 * tracker.h - stop-and-go waves as the estimator sees them, found on the
 * reconstructed density rho_hat.
 *
 * A wave k of the paper *has* a jam density rho_c^k; its discharge density
 * rho_d and head speed lambda_d follow from it (params_rho_discharge,
 * params_lambda_d).  The tracker keeps that per wave:
 *   - congestion is a piece of cells with rho_hat > sigma, cut at every
 *     actuator that acts as a bottleneck: what lies behind it is its queue
 *     (a piece ending at its cell or the cell behind is never a new wave);
 *   - the jam of a piece is its downstream-most cell above the jam
 *     threshold (sigma + rho_c) / 2 and the contiguous cells behind it
 *     above it too (waves_jam_threshold, the plant's own rule); the head
 *     is in the cell after it.  With jam_speed_kmh > 0, a cell whose
 *     measured speed reaches it is a moving queue, never jam, whatever its
 *     density;
 *   - a known wave continues while a piece near its predicted head has a
 *     jam by its own rho_c whose head is within a cell of the prediction,
 *     measured or not; it keeps its id;
 *   - a new wave needs a jam (threshold from the piece's densest cell)
 *     whose core averages at least wave_detect_rho: a queue with a dense
 *     spot is not one;
 *   - rho_c comes from the jam's core (its cells but the tail cell, where
 *     the shock is smeared, and the head cell), measured cells only: a
 *     wave's cells drain from upstream but never overfill, so rho_c is the
 *     densest measured core cell, and a known wave keeps the densest value
 *     it has shown.  With no core cell measured it keeps its rho_c.
 * The head z is placed from the data while a sensing CAV measures it (the
 * head cell and the cell after it are measured), and otherwise moves at
 * lambda_d; it never lags behind congestion that has been measured.
 * docs/MODEL.md section 5 gives the reasons.
 */
#ifndef CAVSIM_TRACKER_H
#define CAVSIM_TRACKER_H

#include <stdbool.h>

#include "core/params.h"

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
 * this step, speed[i] (optional) the mean speed there, km/h (measured, or
 * estimated; NaN: unknown).  bottleneck_cell[0..n_bottlenecks-1] are the cells of the
 * actuators that act as bottlenecks (commanded below V and moving at their
 * command, not held by slower traffic).
 */
void tracker_update(struct tracker *tr, const struct params *p, const double *rho_hat,
                    const bool *measured, const double *speed, const int *bottleneck_cell,
                    int n_bottlenecks);

/* Move every head by lambda_d T (the prediction to t + T). */
void tracker_predict(struct tracker *tr, const struct params *p);

#endif
