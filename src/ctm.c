/*
 * ctm.c - the extended CTM (see ctm.h).
 */
#include "ctm.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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
    double dropped = p->w_kmh * (p->p_jam - (1.0 - p->alpha) * p->sigma - p->alpha * rho);
    double cap = p->v_kmh * p->sigma;
    return dropped < cap ? dropped : cap;
}

void ctm_reset_speeds(struct ctm_state *s, const struct params *p)
{
    for (int i = 0; i < s->n; i++)
        s->u_free[i] = p->v_kmh;
}

void ctm_impose_profile(struct ctm_state *s, const struct params *p, int first, int count,
                        const double *ref)
{
    const double V = p->v_kmh;
    double u_next = V; /* U_{i+1} of the recursion; V above the head (eq. Uhead) */
    for (int i = first + count - 2; i >= first - 1; i--) {
        int j = i + 1; /* the cell whose density is steered */
        if (i < 0)
            break;
        if (i >= s->n) {
            u_next = V;
            continue;
        }
        double rho_next = j < s->n ? s->rho[j] : 0.0;
        double u = V;
        if (j < s->n && s->rho[i] > 0.0) {
            /* eq. (Ubody), with the target of the cell being filled (i+1):
             * what i must send so that i+1 holds ref after sending on. */
            double frac = (ref[j - first] - (V - u_next) / V * rho_next) / s->rho[i];
            u = V * fmin(1.0, fmax(0.0, frac));
        }
        if (u < s->u_free[i])
            s->u_free[i] = u;
        u_next = u;
    }
}

void ctm_step(struct ctm_state *s, const struct params *p, double demand_vehh,
              double supply_out_vehh)
{
    const int n = s->n;
    const double T_h = p->step_s / 3600.0;
    const double dt_dx = T_h / p->cell_km;
    const double W = p->w_kmh, P = p->p_jam;
    double *rho = s->rho, *f = s->flow;

    /* entry from the queue: demand + n_0/T, capacity, supply of cell 0 */
    double entry = demand_vehh + s->queue / T_h;
    entry = fmin(entry, p->v_kmh * p->sigma);
    entry = fmin(entry, W * (P - rho[0]));
    f[0] = fmax(entry, 0.0);
    for (int i = 0; i < n; i++) {
        double send = fmin(s->u_free[i] * rho[i], ctm_capacity(p, rho[i]));
        double receive = i + 1 < n ? W * (P - rho[i + 1]) : supply_out_vehh;
        f[i + 1] = fmax(fmin(send, receive), 0.0);
        s->speed[i] = rho[i] > 0.0 ? f[i + 1] / rho[i] : s->u_free[i];
    }
    for (int i = 0; i < n; i++)
        rho[i] += dt_dx * (f[i] - f[i + 1]);
    s->queue += (demand_vehh - f[0]) * T_h;
    if (s->queue < 0.0) /* rounding only: entry <= demand + n_0/T */
        s->queue = 0.0;
    s->entered += f[0] * T_h;
    s->left += f[n] * T_h;
    s->demand += demand_vehh * T_h;
}

double ctm_vehicles(const struct ctm_state *s, const struct params *p)
{
    double sum = 0.0;
    for (int i = 0; i < s->n; i++)
        sum += s->rho[i];
    return sum * p->cell_km;
}

int ctm_cell_of(const struct params *p, double y_km)
{
    int i = (int)floor(y_km / p->cell_km);
    if (i < 0)
        return 0;
    if (i >= p->n_cells)
        return p->n_cells - 1;
    return i;
}
