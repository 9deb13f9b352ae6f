/*
 * waves.h - the stop-and-go waves of a run as they really are (the CTM
 * plant's ground truth).
 *
 * Wave k of the draw goes through three phases:
 *   pending  until t_k;
 *   spilling for tau_k: the road beyond x = l accepts only the jam's flow
 *            W (P - rho_c), so a jam grows back into the segment by the
 *            CTM's own shock;
 *   inside   its head enters at z = l and moves at lambda_d; the reference
 *            profile holds from the tail (the CTM's shock: the upstream end
 *            of the jammed cells behind the head) to the cell after the head;
 *   gone     when no congested cell is left behind the head (dissipated) or
 *            the head has left upstream (z < 0).
 */
#ifndef CAVSIM_WAVES_H
#define CAVSIM_WAVES_H

#include <stdbool.h>

#include "core/ctm.h"
#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"

enum wave_phase { WAVE_PENDING, WAVE_SPILLING, WAVE_INSIDE, WAVE_GONE };

struct wave_truth {
    enum wave_phase phase;
    double start_s, enter_s; /* t_k and t_k + tau_k                     */
    double rho_c, rho_d;     /* jam and discharge densities, veh/km     */
    double z_km;             /* head position (l while spilling)        */
    int tail_cell, head_cell;
    double end_s;    /* when it became gone, or -1              */
    bool dissipated; /* gone by dissipation (not by leaving)    */
};

struct wave_set {
    int n;
    double head_step_km; /* lambda_d T: how far a head moves in a step */
    struct wave_truth w[PARAMS_MAX_WAVES];
};

void waves_init(struct wave_set *ws, const struct params *p, const struct draw *dr);

/* Start phases due at time t_s; returns the supply beyond x = l, veh/h. */
double waves_begin_step(struct wave_set *ws, const struct params *p, const struct ctm_state *s,
                        double t_s);

/* Impose the profiles of the waves inside (targets for t + T). */
void waves_impose(const struct wave_set *ws, const struct params *p, struct ctm_state *s,
                  double *ref);

/* After ctm_step: move heads, find tails, retire waves; t_next_s = t + T. */
void waves_end_step(struct wave_set *ws, const struct params *p, const struct ctm_state *s,
                    double t_next_s);

/*
 * A cell belongs to wave k's jam when its density is above halfway from
 * sigma to rho_c.  Congestion that is only above sigma -- the queue behind
 * a slow actuator, at rho_b -- is not the wave: if it counted, the profile
 * would hold that queue at rho_c and the wave would never end.
 */
double waves_jam_threshold(const struct params *p, double rho_c);

/* Upstream-most cell of the run of cells above threshold that ends just
 * behind head_cell (head_cell itself if there is none). */
int waves_find_tail(const double *rho, int n, double threshold, int head_cell);

/*
 * The same steps on one column of a batch of roads (struct ctm_column,
 * ctm_step_batch): what a rollout of a predictive controller runs, so that
 * its waves follow this file's rules.  waves_begin_step_column and
 * waves_end_step_column only read s (u_free may be NULL).
 */
double waves_begin_step_column(struct wave_set *ws, const struct params *p,
                               const struct ctm_column *s, double t_s);
void waves_impose_column(const struct wave_set *ws, const struct params *p,
                         const struct ctm_column *s, double *ref);
void waves_end_step_column(struct wave_set *ws, const struct params *p, const struct ctm_column *s,
                           double t_next_s);
int waves_find_tail_column(const double *rho, int stride, int n, double threshold, int head_cell);

/* Fill out[] with the spilling and inside waves; returns their count. */
int waves_list(const struct wave_set *ws, struct plant_wave *out);

#endif
