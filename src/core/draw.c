/*
 * draw.c - the random inputs of one run (see draw.h).
 *
 * Each kind of randomness has its own GSL generator stream, seeded from
 * (seed, stream) by splitmix64, so that changing one parameter (say G, which
 * changes how many CAV gaps are drawn) does not shift the inflow, the
 * initial densities or the waves: every case and every grid point of a
 * sweep sees the same traffic for the same run seed.
 */
#include "core/draw.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include "util/numeric.h"

enum draw_stream { STREAM_RHO0, STREAM_INFLOW, STREAM_WAVES, STREAM_CAV_GAPS, STREAM_CAV_TYPES };

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

uint64_t draw_run_seed(uint64_t base, int run)
{
    return splitmix64(base * 1000003ULL + (uint64_t)run) >> 1;
}

const char *cav_type_name(enum cav_type t)
{
    switch (t) {
    case CAV_PROBE: return "probe";
    case CAV_ACTUATOR: return "actuator";
    default: return "inactive";
    }
}

uint64_t draw_stream_seed(uint64_t seed, int stream)
{
    return splitmix64(seed ^ ((uint64_t)stream << 56));
}

static gsl_rng *stream_new(uint64_t seed, enum draw_stream s)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r)
        gsl_rng_set(r, (unsigned long)draw_stream_seed(seed, (int)s));
    return r;
}

static double uniform_in(gsl_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * gsl_rng_uniform(r);
}

static int wave_by_start(const void *a, const void *b)
{
    double x = ((const struct draw_wave *)a)->start_s;
    double y = ((const struct draw_wave *)b)->start_s;
    return (x > y) - (x < y);
}

static enum cav_type type_of(double u, const struct params *p)
{
    if (u < p->p_actuator)
        return CAV_ACTUATOR;
    if (u < p->p_actuator + p->p_probe)
        return CAV_PROBE;
    return CAV_INACTIVE;
}

/* Poisson points in space at t = 0 (downstream first), then in time. */
static int draw_cavs(struct draw *dr, const struct params *p, gsl_rng *gaps, gsl_rng *types)
{
    double t_end = p->duration_h * 3600.0;
    int cap = 64;
    dr->cav = malloc((size_t)cap * sizeof *dr->cav);
    if (!dr->cav)
        return CAV_ENOMEM;
    dr->n_cavs = 0;
    double y = p->road_km, t = 0.0;
    bool on_road = true;
    for (;;) {
        double e = gsl_ran_exponential(gaps, 1.0);
        struct draw_cav c = {0};
        if (on_road) {
            y -= e * p->gap_km;
            if (y < 0.0) {
                on_road = false;
                t = -y / p->v_kmh * 3600.0; /* the leftover gap continues in time */
                if (t >= t_end)
                    break;
                c.time_s = t;
            } else {
                c.time_s = -1.0;
                c.y0_km = y;
            }
        } else {
            t += e * p->gap_km / p->v_kmh * 3600.0;
            if (t >= t_end)
                break;
            c.time_s = t;
        }
        c.type = type_of(gsl_rng_uniform(types), p);
        if (dr->n_cavs == cap) {
            cap *= 2;
            struct draw_cav *grown = realloc(dr->cav, (size_t)cap * sizeof *grown);
            if (!grown)
                return CAV_ENOMEM;
            dr->cav = grown;
        }
        dr->cav[dr->n_cavs++] = c;
    }
    return CAV_OK;
}

int draw_make(struct draw *dr, const struct params *p, uint64_t seed)
{
    memset(dr, 0, sizeof *dr);
    dr->seed = seed;
    dr->n_cells = p->n_cells;
    dr->block_s = p->inflow_block_s;
    dr->n_blocks = (int)ceil(p->duration_h * 3600.0 / p->inflow_block_s - 1e-9);
    if (dr->n_blocks < 1)
        dr->n_blocks = 1;
    dr->rho0 = malloc((size_t)dr->n_cells * sizeof *dr->rho0);
    dr->inflow_vehh = malloc((size_t)dr->n_blocks * sizeof *dr->inflow_vehh);
    gsl_rng *r[5];
    for (int s = 0; s < 5; s++)
        r[s] = stream_new(seed, (enum draw_stream)s);
    int rc = CAV_ENOMEM;
    if (!dr->rho0 || !dr->inflow_vehh || !r[0] || !r[1] || !r[2] || !r[3] || !r[4])
        goto out;

    double rho_free = p->q0_vehh / p->v_kmh;
    for (int i = 0; i < dr->n_cells; i++)
        dr->rho0[i] =
            rho_free * uniform_in(r[STREAM_RHO0], 1.0 - p->rho0_spread, 1.0 + p->rho0_spread);
    for (int b = 0; b < dr->n_blocks; b++)
        dr->inflow_vehh[b] = p->q0_vehh * uniform_in(r[STREAM_INFLOW], 1.0 - p->inflow_spread,
                                                     1.0 + p->inflow_spread);
    gsl_rng *rw = r[STREAM_WAVES];
    dr->n_waves = p->waves_min +
                  (int)gsl_rng_uniform_int(rw, (unsigned long)(p->waves_max - p->waves_min + 1));
    for (int k = 0; k < dr->n_waves; k++) {
        dr->wave[k].start_s = uniform_in(rw, 0.0, p->wave_start_max_h * 3600.0);
        dr->wave[k].rho_c = uniform_in(rw, p->wave_rho_c_min, p->wave_rho_c_max);
        dr->wave[k].spill_s = uniform_in(rw, p->wave_spill_min_s, p->wave_spill_max_s);
    }
    qsort(dr->wave, (size_t)dr->n_waves, sizeof dr->wave[0], wave_by_start);
    rc = draw_cavs(dr, p, r[STREAM_CAV_GAPS], r[STREAM_CAV_TYPES]);
out:
    for (int s = 0; s < 5; s++)
        if (r[s])
            gsl_rng_free(r[s]);
    if (rc != CAV_OK)
        draw_release(dr);
    return rc;
}

void draw_release(struct draw *dr)
{
    free(dr->rho0);
    free(dr->inflow_vehh);
    free(dr->cav);
    memset(dr, 0, sizeof *dr);
}

void draw_without_waves(const struct draw *dr, struct draw *out)
{
    *out = *dr;
    out->n_waves = 0;
    memset(out->wave, 0, sizeof out->wave);
}

double draw_inflow(const struct draw *dr, double t_s)
{
    int b = floor_to_int(t_s / dr->block_s);
    if (b < 0)
        b = 0;
    if (b >= dr->n_blocks)
        b = dr->n_blocks - 1;
    return dr->inflow_vehh[b];
}

/* ---- the SUMO plant's humans -------------------------------------------- */

/* Grow *a (of *cap doubles) to hold one more than n; false if out of memory. */
static bool grow_times(double **a, int *cap, int n)
{
    if (n < *cap)
        return true;
    double *g = realloc(*a, (size_t)(2 * *cap) * sizeof *g);
    if (!g)
        return false;
    *a = g;
    *cap *= 2;
    return true;
}

int draw_human_arrivals(const struct draw *dr, const struct params *p, double **times, int *n_out)
{
    *times = NULL;
    *n_out = 0;
    double t_end = p->duration_h * 3600.0;
    double cav_vehh = p->gap_km > 0.0 ? p->v_kmh / p->gap_km : 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (!r)
        return CAV_ENOMEM;
    gsl_rng_set(r, (unsigned long)splitmix64(dr->seed ^ DRAW_HUMAN_STREAM));
    int cap = 1024, n = 0;
    double *t_arr = malloc((size_t)cap * sizeof *t_arr);
    if (!t_arr) {
        gsl_rng_free(r);
        return CAV_ENOMEM;
    }
    double t = 0.0, need = gsl_ran_exponential(r, 1.0);
    while (t < t_end) {
        int b = (int)floor(t / dr->block_s + 1e-12);
        double end = fmin((b + 1) * dr->block_s, t_end);
        if (end <= t)
            end = fmin(t + dr->block_s, t_end); /* guard against rounding at a block edge */
        double rate = fmax(0.0, draw_inflow(dr, t) - cav_vehh) / 3600.0;
        if (!(rate * (end - t) >= need)) { /* no arrival before the block ends */
            need -= rate * (end - t);
            t = end;
            continue;
        }
        t += need / rate;
        if (t >= t_end)
            break;
        if (!grow_times(&t_arr, &cap, n)) {
            free(t_arr);
            gsl_rng_free(r);
            return CAV_ENOMEM;
        }
        t_arr[n++] = t;
        need = gsl_ran_exponential(r, 1.0);
    }
    gsl_rng_free(r);
    *times = t_arr;
    *n_out = n;
    return CAV_OK;
}

static int place_by_x(const void *a, const void *b)
{
    double x = ((const struct draw_place *)a)->x_m, y = ((const struct draw_place *)b)->x_m;
    return (x > y) - (x < y);
}

/* Cell i's m evenly spaced slots into pl; its c initial CAVs cv[0..c)
 * (sorted by x) take the slots nearest their x in order, one each. */
static void place_cell(int i, double cell_m, int m, const struct draw_place *cv, int c,
                       struct draw_place *pl)
{
    int last = -1;
    for (int j = 0; j < m; j++)
        pl[j] = (struct draw_place){(i + (j + 0.5) / m) * cell_m, -1};
    for (int q = 0; q < c; q++) {
        double frac = cv[q].x_m / cell_m - i;
        int slot = (int)floor(frac * m);
        if (slot <= last)
            slot = last + 1;
        if (slot > m - (c - q))
            slot = m - (c - q);
        pl[slot].cav = cv[q].cav;
        last = slot;
    }
}

/* The draw's initial CAVs on the segment, sorted by position, into cv. */
static int initial_cavs(const struct draw *dr, int n_cells, double cell_m, struct draw_place *cv)
{
    int nc = 0;
    for (int k = 0; k < dr->n_cavs; k++) {
        double x = dr->cav[k].y0_km * 1000.0;
        if (dr->cav[k].time_s < 0.0 && x >= 0.0 && x < n_cells * cell_m)
            cv[nc++] = (struct draw_place){x, k};
    }
    qsort(cv, (size_t)nc, sizeof *cv, place_by_x);
    return nc;
}

int draw_initial_places(const struct draw *dr, const struct params *p, struct draw_place **places,
                        int *n_out, int *n_humans)
{
    *places = NULL;
    *n_out = *n_humans = 0;
    int n_cells = p->n_cells;
    double cell_m = p->cell_km * 1000.0;
    struct draw_place *cv = malloc(((size_t)dr->n_cavs + 1) * sizeof *cv);
    int cap = n_cells * 8 + dr->n_cavs + 16;
    struct draw_place *pl = malloc((size_t)cap * sizeof *pl);
    if (!cv || !pl)
        goto nomem;
    int nc = initial_cavs(dr, n_cells, cell_m, cv);
    int n = 0, kc = 0;
    double carry = 0.0;
    for (int i = 0; i < n_cells; i++) {
        int c0 = kc;
        while (kc < nc && (int)floor(cv[kc].x_m / cell_m) <= i)
            kc++;
        int c = kc - c0;
        double want = dr->rho0[i] * p->cell_km + carry;
        int total = (int)floor(want + 0.5);
        carry = want - total;
        int m = total > c ? total : c;
        if (n + m > cap) {
            cap = 2 * (n + m);
            struct draw_place *g = realloc(pl, (size_t)cap * sizeof *g);
            if (!g)
                goto nomem;
            pl = g;
        }
        place_cell(i, cell_m, m, cv + c0, c, pl + n);
        n += m;
    }
    free(cv);
    for (int k = 0; k < n; k++)
        if (pl[k].cav < 0)
            (*n_humans)++;
    *places = pl;
    *n_out = n;
    return CAV_OK;
nomem:
    free(cv);
    free(pl);
    return CAV_ENOMEM;
}
