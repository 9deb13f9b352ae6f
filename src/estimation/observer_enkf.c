/*
 * observer_enkf.c - the serial ensemble square-root filter (see
 * observer_enkf.h), on GSL matrices, vectors and BLAS.
 *
 * For a report y of cell j with variance R, members x^m (m < N):
 *     h^m = x^m_j,  h' = h - mean(h),  P_hh = h'.h' / (N - 1)
 *     for every cell i with w = GC(|i - j| L / c) > 0:
 *         P_ih = w x'_i . h' / (N - 1),  K_i = P_ih / (P_hh + R)
 *         x_i += K_i (y - mean(h))                      (the mean)
 *         x_i -= alpha K_i h',  alpha = 1 / (1 + sqrt(R / (P_hh + R)))
 * where x_i is the column of cell i over the members.  The second line
 * moves the mean, the third shrinks the spread as the Kalman filter says,
 * without perturbed observations.  With R = 0 cell j becomes exactly y in
 * every member (K_j = 1, alpha = 1).
 */
#include "estimation/observer_enkf.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/draw.h"

enum { STREAM_ENKF = 19 }; /* draw.h: the streams from 16 on are the modules' */

double enkf_gaspari_cohn(double r)
{
    r = fabs(r);
    if (r >= 2.0)
        return 0.0;
    double r2 = r * r, r3 = r2 * r, r4 = r3 * r, r5 = r4 * r;
    if (r <= 1.0)
        return -0.25 * r5 + 0.5 * r4 + 0.625 * r3 - 5.0 / 3.0 * r2 + 1.0;
    return r5 / 12.0 - 0.5 * r4 + 0.625 * r3 + 5.0 / 3.0 * r2 - 5.0 * r + 4.0 - 2.0 / (3.0 * r);
}

int enkf_init(struct enkf *kf, const struct params *p, uint64_t seed)
{
    memset(kf, 0, sizeof *kf);
    const int N = p->enkf_members, n = p->n_cells;
    kf->n_members = N;
    kf->n_cells = n;
    kf->model_sd = p->enkf_model_sd;
    kf->obs_sd = p->enkf_obs_sd;
    kf->obs_rel = p->enkf_obs_rel;
    kf->p_jam = p->p_jam;
    kf->block = -1;
    kf->x = gsl_matrix_alloc((size_t)N, (size_t)n);
    kf->h = gsl_vector_alloc((size_t)N);
    kf->a = gsl_vector_alloc((size_t)N);
    kf->member = calloc((size_t)N, sizeof *kf->member);
    kf->inflow_block_vehh = calloc((size_t)N, sizeof *kf->inflow_block_vehh);
    kf->loc = malloc((size_t)n * sizeof *kf->loc);
    kf->rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!kf->x || !kf->h || !kf->a || !kf->member || !kf->inflow_block_vehh || !kf->loc || !kf->rng)
        return CAV_ENOMEM;
    gsl_rng_set(kf->rng, (unsigned long)draw_stream_seed(seed, STREAM_ENKF));
    for (int m = 0; m < N; m++)
        if (observer_init(&kf->member[m], p) != CAV_OK)
            return CAV_ENOMEM;
    for (int i = 0; i < n; i++)
        kf->loc[i] = enkf_gaspari_cohn((double)i * p->cell_km / p->enkf_loc_km);
    const double s = p->rho0_spread, rho0 = p->q0_vehh / p->v_kmh;
    for (int m = 0; m < N; m++)
        for (int i = 0; i < n; i++)
            gsl_matrix_set(kf->x, (size_t)m, (size_t)i,
                           rho0 * (1.0 - s + 2.0 * s * gsl_rng_uniform(kf->rng)));
    return CAV_OK;
}

void enkf_release(struct enkf *kf)
{
    if (kf->member)
        for (int m = 0; m < kf->n_members; m++)
            observer_release(&kf->member[m]);
    free(kf->member);
    free(kf->inflow_block_vehh);
    free(kf->loc);
    if (kf->x)
        gsl_matrix_free(kf->x);
    if (kf->h)
        gsl_vector_free(kf->h);
    if (kf->a)
        gsl_vector_free(kf->a);
    if (kf->rng)
        gsl_rng_free(kf->rng);
    memset(kf, 0, sizeof *kf);
}

static double clip(double v, double hi)
{
    return v < 0.0 ? 0.0 : v > hi ? hi : v;
}

/* Keep every member's density of cell i within [0, P]. */
static void clip_column(struct enkf *kf, int i)
{
    for (int m = 0; m < kf->n_members; m++) {
        double *v = gsl_matrix_ptr(kf->x, (size_t)m, (size_t)i);
        *v = clip(*v, kf->p_jam);
    }
}

void enkf_assimilate(struct enkf *kf, int cell, double y, int n_reports)
{
    if (cell < 0 || cell >= kf->n_cells || n_reports < 1)
        return;
    const size_t N = (size_t)kf->n_members;
    gsl_vector_view hj = gsl_matrix_column(kf->x, (size_t)cell);
    gsl_vector_memcpy(kf->h, &hj.vector);
    double hbar = gsl_stats_mean(kf->h->data, 1, N);
    gsl_vector_add_constant(kf->h, -hbar);
    double sd = hypot(kf->obs_sd, kf->obs_rel * y);
    double R = sd * sd / n_reports;
    double p_hh;
    gsl_blas_ddot(kf->h, kf->h, &p_hh);
    p_hh /= (double)(N - 1);
    if (!(p_hh + R > 0.0)) { /* a collapsed member spread, an exact report: take it */
        gsl_vector_set_all(&hj.vector, y);
        return;
    }
    const double alpha = 1.0 / (1.0 + sqrt(R / (p_hh + R)));
    const double innovation = y - hbar;
    for (int i = 0; i < kf->n_cells; i++) {
        double w = kf->loc[abs(i - cell)];
        if (w <= 0.0)
            continue;
        gsl_vector_view xi = gsl_matrix_column(kf->x, (size_t)i);
        /* x'_i . h' from the anomalies themselves: a cell that every member
           holds at one value (an exact report) has exactly no covariance */
        gsl_vector_memcpy(kf->a, &xi.vector);
        gsl_vector_add_constant(kf->a, -gsl_stats_mean(kf->a->data, 1, N));
        double p_ih;
        gsl_blas_ddot(kf->a, kf->h, &p_ih);
        double K = w * p_ih / (double)(N - 1) / (p_hh + R);
        gsl_vector_add_constant(&xi.vector, K * innovation);
        gsl_blas_daxpy(-alpha * K, kf->h, &xi.vector);
    }
    for (int i = 0; i < kf->n_cells; i++)
        if (kf->loc[abs(i - cell)] > 0.0)
            clip_column(kf, i);
    if (R == 0.0) /* K_j = alpha = 1: y in every member, without rounding */
        gsl_vector_set_all(&hj.vector, y);
}

void enkf_mean(const struct enkf *kf, double *rho, double *sd)
{
    const int N = kf->n_members, n = kf->n_cells;
    for (int i = 0; i < n; i++)
        rho[i] = 0.0;
    for (int m = 0; m < N; m++) { /* row by row: the rows are contiguous */
        const double *row = gsl_matrix_const_ptr(kf->x, (size_t)m, 0);
        for (int i = 0; i < n; i++)
            rho[i] += row[i];
    }
    for (int i = 0; i < n; i++)
        rho[i] /= N;
    for (int i = 0; sd && i < n; i++) {
        gsl_vector_const_view xi = gsl_matrix_const_column(kf->x, (size_t)i);
        sd[i] = gsl_stats_sd_m(xi.vector.data, xi.vector.stride, (size_t)N, rho[i]);
    }
}

void enkf_predict(struct enkf *kf, const struct params *p, const struct tracker *tr,
                  const struct observer_bottleneck *b, int n_bottlenecks, double t_s)
{
    const int N = kf->n_members, n = kf->n_cells;
    int block = (int)floor(t_s / p->inflow_block_s);
    if (block != kf->block) {
        kf->block = block;
        const double s = p->inflow_spread;
        for (int m = 0; m < N; m++)
            kf->inflow_block_vehh[m] = p->q0_vehh * (1.0 - s + 2.0 * s * gsl_rng_uniform(kf->rng));
    }
    for (int m = 0; m < N; m++) {
        struct observer *o = &kf->member[m];
        gsl_vector_view row = gsl_matrix_row(kf->x, (size_t)m);
        memcpy(o->est.rho, row.vector.data, (size_t)n * sizeof *o->est.rho);
        o->inflow_vehh = kf->inflow_block_vehh[m];
        observer_predict(o, p, tr, b, n_bottlenecks);
        for (int i = 0; i < n; i++) {
            double v = o->est.rho[i];
            if (kf->model_sd > 0.0)
                v += gsl_ran_gaussian_ziggurat(kf->rng, kf->model_sd);
            gsl_vector_set(&row.vector, (size_t)i, clip(v, kf->p_jam));
        }
    }
}
