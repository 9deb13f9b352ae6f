/*
 * ctm.c - the extended CTM (see ctm.h).
 */
#include "core/ctm.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include "util/numeric.h"

int ctm_init(struct ctm_state *s, const struct params *p)
{
    memset(s, 0, sizeof *s);
    s->n = p->n_cells;
    size_t n = (size_t)s->n;
    s->rho = calloc(n, sizeof *s->rho);
    s->u_free = calloc(n, sizeof *s->u_free);
    s->flow = calloc(n + 1, sizeof *s->flow);
    s->speed = calloc(n, sizeof *s->speed);
    if (!s->rho || !s->u_free || !s->flow || !s->speed) {
        ctm_release(s);
        return CAV_ENOMEM;
    }
    ctm_reset_speeds(s, p);
    for (int i = 0; i < s->n; i++)
        s->speed[i] = p->v_kmh;
    return CAV_OK;
}

void ctm_release(struct ctm_state *s)
{
    free(s->rho);
    free(s->u_free);
    free(s->flow);
    free(s->speed);
    memset(s, 0, sizeof *s);
}

void ctm_copy(struct ctm_state *dst, const struct ctm_state *src)
{
    size_t n = (size_t)src->n;
    memcpy(dst->rho, src->rho, n * sizeof *dst->rho);
    memcpy(dst->u_free, src->u_free, n * sizeof *dst->u_free);
    memcpy(dst->flow, src->flow, (n + 1) * sizeof *dst->flow);
    memcpy(dst->speed, src->speed, n * sizeof *dst->speed);
    dst->queue = src->queue;
    dst->entered = src->entered;
    dst->left = src->left;
    dst->demand = src->demand;
}

double ctm_capacity(const struct params *p, double rho)
{
    double dropped = p->w_kmh * ((p->p_jam - (1.0 - p->alpha) * p->sigma) - p->alpha * rho);
    double cap = p->v_kmh * p->sigma;
    return dropped < cap ? dropped : cap;
}

void ctm_reset_speeds(struct ctm_state *s, const struct params *p)
{
    const double V = p->v_kmh; /* a local: the stores cannot change it */
    double *u_free = s->u_free;
    for (int i = 0; i < s->n; i++)
        u_free[i] = V;
}

void ctm_impose_profile(struct ctm_state *s, const struct params *p, int first, int count,
                        const double *ref)
{
    const struct ctm_column c = {s->rho, s->u_free, s->n, 1};
    ctm_impose_profile_column(&c, p, first, count, ref);
}

void ctm_impose_profile_column(const struct ctm_column *c, const struct params *p, int first,
                               int count, const double *ref)
{
    const double V = p->v_kmh;
    const int n = c->n, stride = c->stride;
    const double *rho = c->rho;
    double *u_free = c->u_free;
    double u_next = V; /* U_{i+1} of the recursion; V above the head (eq. Uhead) */
    for (int i = first + count - 2; i >= first - 1; i--) {
        int j = i + 1; /* the cell whose density is steered */
        if (i < 0)
            break;
        if (i >= n) {
            u_next = V;
            continue;
        }
        double rho_i = rho[(ptrdiff_t)i * stride];
        double rho_next = j < n ? rho[(ptrdiff_t)j * stride] : 0.0;
        double u = V;
        if (j < n && rho_i > 0.0) {
            /* eq. (Ubody), with the target of the cell being filled (i+1):
             * what i must send so that i+1 holds ref after sending on. */
            double frac = (ref[j - first] - (V - u_next) / V * rho_next) / rho_i;
            u = V * min_of(1.0, max_of(0.0, frac));
        }
        double *ui = &u_free[(ptrdiff_t)i * stride];
        if (u < *ui)
            *ui = u;
        u_next = u;
    }
}

void ctm_limit_speeds(struct ctm_state *s, const struct params *p, int n_signs,
                      const double *limit_kmh)
{
    for (int i = 0; i < s->n && n_signs > 0; i++) {
        int k = (int)((i + 0.5) * p->cell_km / p->vsl_sign_spacing_km);
        if (k >= n_signs)
            k = n_signs - 1;
        if (limit_kmh[k] < s->u_free[i])
            s->u_free[i] = limit_kmh[k];
    }
}

VECTOR_CLONES void ctm_step(struct ctm_state *s, const struct params *p, double demand_vehh,
                            double supply_out_vehh)
{
    const int n = s->n;
    const double T_h = p->step_s / 3600.0;
    const double dt_dx = T_h / p->cell_km;
    const double W = p->w_kmh, P = p->p_jam;
    const double cap_free = p->v_kmh * p->sigma;
    double *rho = s->rho, *f = s->flow;

    /* entry from the queue: demand + n_0/T, capacity, supply of cell 0 */
    double entry = demand_vehh + s->queue / T_h;
    entry = min_of(entry, cap_free);
    entry = min_of(entry, W * (P - rho[0]));
    f[0] = max_of(entry, 0.0);
    /* Flows first (cell i's outflow needs rho[i] and rho[i+1] of time t),
     * then speeds and densities: loops without branches, which the
     * compiler vectorises. */
    const struct ctm_send_terms st = ctm_send_terms_of(p);
    const double *u_free = s->u_free;
    for (int i = 0; i + 1 < n; i++)
        f[i + 1] = max_of(min_of(ctm_cell_send(&st, rho[i], u_free[i]), W * (P - rho[i + 1])), 0.0);
    f[n] = max_of(min_of(ctm_cell_send(&st, rho[n - 1], u_free[n - 1]), supply_out_vehh), 0.0);
    double *speed = s->speed;
    for (int i = 0; i < n; i++) {
        double r = rho[i], u = u_free[i];
        bool occupied = r > 0.0;
        double v = f[i + 1] / (occupied ? r : 1.0);
        speed[i] = occupied ? v : u;
        rho[i] = r + dt_dx * (f[i] - f[i + 1]);
    }
    s->queue += (demand_vehh - f[0]) * T_h;
    if (s->queue < 0.0) /* rounding only: entry <= demand + n_0/T */
        s->queue = 0.0;
    s->entered += f[0] * T_h;
    s->left += f[n] * T_h;
    s->demand += demand_vehh * T_h;
}

double ctm_vehicles(const struct ctm_state *s, const struct params *p)
{
    return sum_of(s->rho, s->n) * p->cell_km;
}

/* The entry flows of every road of b into flow[0 .. R-1] (ctm_step's). */
static void batch_entry(struct ctm_batch *b, const struct params *p, const double *demand_vehh)
{
    const int R = b->R;
    const double T_h = p->step_s / 3600.0;
    const double cap_free = p->v_kmh * p->sigma, W = p->w_kmh, P = p->p_jam;
    for (int r = 0; r < R; r++) {
        double entry = demand_vehh[r] + b->queue[r] / T_h;
        entry = min_of(entry, cap_free);
        entry = min_of(entry, W * (P - b->rho[r]));
        b->flow[r] = max_of(entry, 0.0);
    }
}

VECTOR_CLONES void ctm_step_batch(struct ctm_batch *b, const struct params *p,
                                  const double *demand_vehh, const double *supply_out_vehh)
{
    const int n = b->n, R = b->R;
    const double T_h = p->step_s / 3600.0;
    const double dt_dx = T_h / p->cell_km;
    const double W = p->w_kmh, P = p->p_jam;
    const struct ctm_send_terms st = ctm_send_terms_of(p);
    double *rho = b->rho, *f = b->flow, *speed = b->speed;
    const double *u_free = b->u_free;
    batch_entry(b, p, demand_vehh);
    for (int i = 0; i + 1 < n; i++) {
        const double *ri = rho + (ptrdiff_t)i * R, *ui = u_free + (ptrdiff_t)i * R;
        const double *rn = ri + R;
        double *fo = f + (ptrdiff_t)(i + 1) * R;
        for (int r = 0; r < R; r++)
            fo[r] = max_of(min_of(ctm_cell_send(&st, ri[r], ui[r]), W * (P - rn[r])), 0.0);
    }
    {
        const double *ri = rho + (ptrdiff_t)(n - 1) * R, *ui = u_free + (ptrdiff_t)(n - 1) * R;
        double *fo = f + (ptrdiff_t)n * R;
        for (int r = 0; r < R; r++)
            fo[r] = max_of(min_of(ctm_cell_send(&st, ri[r], ui[r]), supply_out_vehh[r]), 0.0);
    }
    for (int i = 0; i < n; i++) {
        double *ri = rho + (ptrdiff_t)i * R, *si = speed + (ptrdiff_t)i * R;
        const double *ui = u_free + (ptrdiff_t)i * R;
        const double *fi = f + (ptrdiff_t)i * R, *fo = fi + R;
        for (int r = 0; r < R; r++) {
            double rr = ri[r];
            bool occupied = rr > 0.0;
            double v = fo[r] / (occupied ? rr : 1.0);
            si[r] = occupied ? v : ui[r];
            ri[r] = rr + dt_dx * (fi[r] - fo[r]);
        }
    }
    for (int r = 0; r < R; r++) {
        b->queue[r] += (demand_vehh[r] - f[r]) * T_h;
        if (b->queue[r] < 0.0)
            b->queue[r] = 0.0;
    }
}
