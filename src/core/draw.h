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

#include "core/params.h"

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

/*
 * The humans of the SUMO plant, which draws its traffic vehicle by vehicle
 * (docs/SUMO.md, "How a run's draw is replayed").
 *
 * draw_human_arrivals: their arrival times at x = 0 on [0, duration_h), s,
 * ascending: a Poisson process of rate max(0, q_in(t) - V/G) veh/h (the
 * CAVs are the rest of the demand; none with gap_km = 0), drawn by
 * inverting its cumulative intensity Lambda: the k-th arrival is where
 * Lambda reaches E_1 + ... + E_k, E unit exponentials of the draw's own
 * stream (seeded from dr->seed), so a change of the rate moves arrivals
 * instead of reshuffling them.  *times is malloc'ed (the caller frees it),
 * *n its length.  CAV_OK or CAV_ENOMEM.
 *
 * draw_initial_places: the vehicles on the road at t = 0.  Cell i holds
 * round(rho0_i L) of them (the rounding carried on to the next cell), at
 * the centres of m evenly spaced slots; the draw's initial CAVs of the cell
 * take the slots nearest their y0 in order (so a CAV moves by less than one
 * slot, never out of its cell, and two CAVs drawn a metre apart do not
 * collide; a cell with more CAVs than its round(rho0_i L) gets one slot per
 * CAV), humans the rest.  *places (malloc'ed, the caller frees it) lists
 * them upstream first, *n of them, *n_humans with cav = -1.  CAV_OK or
 * CAV_ENOMEM.
 */
#define DRAW_HUMAN_STREAM 0x48554d414e530000ULL /* "HUMANS": xored into the seed */

struct draw_place {
    double x_m; /* position on the segment, m */
    int cav;    /* the CAV's draw index, or -1 for a human */
};

int draw_human_arrivals(const struct draw *dr, const struct params *p, double **times, int *n);
int draw_initial_places(const struct draw *dr, const struct params *p, struct draw_place **places,
                        int *n, int *n_humans);

#endif
