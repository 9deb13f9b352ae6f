/*
 * observer_enkf.h - an ensemble Kalman filter on the extended CTM, beside
 * the paper's observer (docs/MODEL.md section 11).
 *
 * N members, each a density field predicted by the paper's own extended
 * CTM (observer_predict: the same estimated inflow law, free downstream
 * end, the tracker's wave profiles and the commanded bottlenecks), plus
 * Gaussian model error.  Reports are assimilated one at a time by the
 * serial ensemble square-root filter (Whitaker and Hamill 2002), each
 * observation's gain localised with the Gaspari-Cohn function, so that a
 * report of cell j moves only cells near j.  The ensemble mean is the
 * estimate: the caller copies it to the paper's observer struct, whose
 * est.rho the tracker, trigger and controller read unchanged.
 *
 * Per step, owned by the caller (src/estimation/sensing.c):
 *     enkf_assimilate(kf, p, cell, y, n_reports)   per arriving report
 *     enkf_mean(kf, rho)                           the estimate
 *     enkf_predict(kf, p, tr, bottlenecks, t_s)    to t + T
 */
#ifndef CAVSIM_OBSERVER_ENKF_H
#define CAVSIM_OBSERVER_ENKF_H

#include <gsl/gsl_matrix.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_vector.h>

#include "estimation/observer.h"
#include "core/params.h"
#include "estimation/tracker.h"

struct enkf {
    int n_members, n_cells;
    gsl_matrix *x;             /* [N x n_cells] member m's density in row m, veh/km */
    struct observer *member;   /* [N] each member's CTM state for the prediction */
    double *inflow_block_vehh; /* [N] each member's inflow in the current block */
    int block;                 /* index of that block (-1 before the first) */
    gsl_vector *h;             /* [N] anomalies of the observed cell (scratch) */
    gsl_vector *a;             /* [N] anomalies of an updated cell (scratch)  */
    double *loc;               /* [n_cells] Gaspari-Cohn weight at a distance of i cells */
    gsl_rng *rng;              /* model error, inflow and the initial ensemble */
    double model_sd, obs_sd, obs_rel, p_jam;
};

/*
 * Set up N = p->enkf_members members for p, with the generator of stream
 * 19 of the draw seed `seed`: member m starts at rho_i = q0/V U[1 - s,
 * 1 + s] (s = rho0_spread), the prior of the draw's own law.  CAV_OK or
 * CAV_ENOMEM; release with enkf_release() (also after a failed init).
 */
int enkf_init(struct enkf *kf, const struct params *p, uint64_t seed);
void enkf_release(struct enkf *kf);

/*
 * Assimilate a report y (veh/km) of `cell`, the mean of n_reports reports
 * of it arriving together, with variance (obs_sd^2 + (obs_rel y)^2) /
 * n_reports.  With variance 0 every member takes y in that cell.
 */
void enkf_assimilate(struct enkf *kf, int cell, double y, int n_reports);

/* The ensemble mean (n_cells values) into rho; sd the spread (NULL: not wanted). */
void enkf_mean(const struct enkf *kf, double *rho, double *sd);

/*
 * Predict every member to t + T (t = t_s) with the extended CTM of
 * observer_predict and add the model error.  The members' inflow is
 * q0 U[1 - s, 1 + s] (s = inflow_spread), drawn per member and per inflow
 * block, as the draw makes the real one.
 */
void enkf_predict(struct enkf *kf, const struct params *p, const struct tracker *tr,
                  const struct observer_bottleneck *b, int n_bottlenecks, double t_s);

/* The Gaspari-Cohn function of r = distance / c (1 at 0, 0 from r = 2 on). */
double enkf_gaspari_cohn(double r);

#endif
