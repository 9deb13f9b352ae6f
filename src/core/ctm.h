/*
 * ctm.h - the extended Cell Transmission Model of the paper (eq. CTM), on
 * flat arrays, with no I/O and no allocation in the step.
 *
 * Cells are 0-based: cell i covers [i L, (i+1) L) km from the upstream end.
 * flow[i] is the flow into cell i from upstream (flow[0] the entry flow
 * from the queue n_0), flow[n] the outflow at x = l; all in veh/h.
 *
 * One step, owned by the caller:
 *     ctm_reset_speeds(s, p)                 U_i = V everywhere
 *     ctm_impose_profile(s, p, ...)          per wave / bottleneck (Uhead/Ubody)
 *     ctm_step(s, p, demand, supply_out)     flows, densities, queue
 * after which s->flow and s->speed describe the step just taken.
 */
#ifndef CAVSIM_CTM_H
#define CAVSIM_CTM_H

#include "core/params.h"
#include "util/numeric.h"

struct ctm_state {
    int n;          /* cells                                          */
    double *rho;    /* [n]   density, veh/km                          */
    double *u_free; /* [n]   U_i(t), free-flow speed this step, km/h   */
    double *flow;   /* [n+1] flows of the last step, veh/h            */
    double *speed;  /* [n]   v_i = q_i / rho_i of the last step, km/h  */
    double queue;   /* n_0, vehicles waiting upstream                 */
    double entered; /* cumulative vehicles into cell 0                */
    double left;    /* cumulative vehicles out of the last cell       */
    double demand;  /* cumulative vehicles arrived upstream           */
};

/* Allocate for p->n_cells cells, all zero.  CAV_OK or CAV_ENOMEM;
 * the caller releases with ctm_release(). */
int ctm_init(struct ctm_state *s, const struct params *p);
void ctm_release(struct ctm_state *s);

/* Copy densities and queue/counters from src (same size). */
void ctm_copy(struct ctm_state *dst, const struct ctm_state *src);

/* Capacity with drop: Q = min(V sigma, W (P - (1 - alpha) sigma - alpha rho)). */
double ctm_capacity(const struct params *p, double rho);

void ctm_reset_speeds(struct ctm_state *s, const struct params *p);

/*
 * Make the density converge to a reference profile (eqs. Uhead, Ubody):
 * ref[j] is the wanted density of cell first + j at t + 1, j = 0..count-1.
 * U_i is set for i = first + count - 2 down to first - 1 by the recursion,
 * and combined with any profile already imposed by taking the minimum.
 * Cells outside the road are skipped (a target beyond the last cell is
 * ignored; U_{-1}, the entry, is not limited).
 */
void ctm_impose_profile(struct ctm_state *s, const struct params *p, int first, int count,
                        const double *ref);

/*
 * One road's cells inside a batch of roads side by side (ctm_step_batch):
 * cell i of this road at rho[i * stride], u_free[i * stride].  A plain
 * ctm_state is the column of stride 1.
 */
struct ctm_column {
    const double *rho;
    double *u_free;
    int n, stride;
};

/* ctm_impose_profile on one column of a batch (the same recursion). */
void ctm_impose_profile_column(const struct ctm_column *c, const struct params *p, int first,
                               int count, const double *ref);

/*
 * The sending and receiving functions of every step (ctm_step and
 * ctm_step_batch share them): a cell sends min(U_i rho_i, Q(rho_i)), Q as
 * in ctm_capacity, with its cell-independent terms computed once per step;
 * it receives W (P - rho).
 */
struct ctm_send_terms {
    double w, drop_base, alpha, cap_free;
};

static inline struct ctm_send_terms ctm_send_terms_of(const struct params *p)
{
    return (struct ctm_send_terms){p->w_kmh, p->p_jam - (1.0 - p->alpha) * p->sigma, p->alpha,
                                   p->v_kmh * p->sigma};
}

static inline double ctm_cell_send(const struct ctm_send_terms *st, double rho, double u_free)
{
    double capacity = min_of(st->w * (st->drop_base - st->alpha * rho), st->cap_free);
    return min_of(u_free * rho, capacity);
}

/*
 * R roads of n cells side by side, the road index innermost: cell i of
 * road r at [i * R + r] of rho, u_free, speed ([n * R]) and flow
 * ([(n + 1) * R]); queue[R].  One step of ctm_step for every road, with
 * demand[r] at each one's x = 0 and supply_out[r] beyond its x = l; the
 * same arithmetic as ctm_step (the counters entered, left and demand are
 * not kept).  No allocation.
 */
struct ctm_batch {
    int n, R;
    double *rho, *u_free, *flow, *speed, *queue;
};

void ctm_step_batch(struct ctm_batch *b, const struct params *p, const double *demand_vehh,
                    const double *supply_out_vehh);

/*
 * The speed limits of the signs: every cell whose centre lies in sign k's
 * stretch [k s, (k + 1) s), s = vsl_sign_spacing_km, gets
 * U_i = min(U_i, limit_kmh[k]) (the limited branch of the FD, q = min(v_lim
 * rho, Q(rho)) and the supply downstream; vehicles are conserved as in
 * every step).  A limit >= V changes nothing.
 */
void ctm_limit_speeds(struct ctm_state *s, const struct params *p, int n_signs,
                      const double *limit_kmh);

/*
 * Advance one step T: demand_vehh is q_in(t) arriving at the queue,
 * supply_out_vehh what the road beyond x = l accepts.  Vehicles are
 * conserved exactly (up to rounding) between road, queue and counters.
 */
void ctm_step(struct ctm_state *s, const struct params *p, double demand_vehh,
              double supply_out_vehh);

/* Vehicles on the road, sum rho_i L. */
double ctm_vehicles(const struct ctm_state *s, const struct params *p);

/* Cell holding position y (km), clamped to [0, n-1].  Inline: every CAV
 * asks it several times a step.  Truncation is floor for y >= 0. */
static inline int ctm_cell_of(const struct params *p, double y_km)
{
    if (!(y_km > 0.0))
        return 0;
    double x = y_km / p->cell_km;
    if (x >= p->n_cells)
        return p->n_cells - 1;
    return (int)x;
}

#endif
