/*
 * draw.h - the random inputs of one run, drawn once and replayed on any
 * plant and in any case.
 *
 * A draw holds everything random about a run: the initial densities, the
 * inflow blocks, the stop-and-go waves and the CAV arrivals with their
 * types.  It is made from a seed by draw_make() and is then plain data, so
 * the CTM plant and the SUMO plant, and all five cases, see exactly the
 * same traffic ("common random numbers", as in the paper).
 *
 * CAV arrivals are drawn as unit-mean exponential gaps and a uniform type
 * number per CAV; the gap G only scales the gaps and p_p/p_a only cut the
 * uniform, so a larger p_p turns inactive CAVs into probes and nothing else.
 */
#ifndef CAVSIM_DRAW_H
#define CAVSIM_DRAW_H

#include <stdint.h>

#include "params.h"

enum cav_type { CAV_INACTIVE = 0, CAV_PROBE = 1, CAV_ACTUATOR = 2 };

const char *cav_type_name(enum cav_type t);

struct draw_wave {
    double start_s; /* t_k: the jam starts to spill back into the segment */
    double spill_s; /* tau_k: spill-back time before the head enters      */
    double rho_c;   /* jam density, veh/km                               */
};

struct draw_cav {
    double time_s; /* arrival time at x = 0 in free flow (< 0: on the road at t = 0) */
    double y0_km;  /* position at t = 0 for CAVs already on the road; 0 otherwise    */
    enum cav_type type;
};

struct draw {
    uint64_t seed; /* the seed this draw was made from             */
    int n_cells;
    double *rho0; /* [n_cells] initial density, veh/km            */
    int n_blocks;
    double *inflow_vehh; /* [n_blocks] demand q_in per block, veh/h      */
    double block_s;      /* length of an inflow block, s                 */
    int n_waves;
    struct draw_wave wave[PARAMS_MAX_WAVES]; /* sorted by start_s          */
    int n_cavs;           /* initial CAVs first (downstream first), then arrivals in time order */
    struct draw_cav *cav; /* [n_cavs]; the CAV id is its index            */
};

/*
 * Make the draw of one run from p (checked) and seed.  Allocates; the
 * caller releases with draw_release().  Returns CAV_OK or CAV_ENOMEM.
 */
int draw_make(struct draw *dr, const struct params *p, uint64_t seed);
void draw_release(struct draw *dr);

/*
 * The draw dr with its waves removed: the same initial densities, inflow
 * and CAVs (humans and CAVs alike), n_waves = 0.  *out is a shallow copy:
 * it shares dr's arrays (rho0, inflow_vehh, cav), so it lives no longer
 * than dr and must never be given to draw_release(); release dr only.
 */
void draw_without_waves(const struct draw *dr, struct draw *out);

/* Demand q_in at time t_s (s), veh/h. */
double draw_inflow(const struct draw *dr, double t_s);

/*
 * Seed of the generator stream `stream` of the draw made from seed: the
 * draw's own streams are 0..15; modules with their own randomness on the
 * same run (the sensing channel, the EnKF) take streams from 16 on, so the
 * traffic is the same with and without them.
 */
uint64_t draw_stream_seed(uint64_t seed, int stream);

/* Seed of run `run` of an experiment with base seed `base` (splitmix64). */
uint64_t draw_run_seed(uint64_t base, int run);

#endif
