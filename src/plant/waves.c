/*
 * waves.c - ground-truth stop-and-go waves (see waves.h).
 */
#include "plant/waves.h"

#include <math.h>
#include <stddef.h>

#include "core/profile.h"
#include "util/numeric.h"

void waves_init(struct wave_set *ws, const struct params *p, const struct draw *dr)
{
    ws->n = dr->n_waves;
    ws->head_step_km = params_lambda_d(p) * p->step_s / 3600.0;
    for (int k = 0; k < ws->n; k++) {
        struct wave_truth *w = &ws->w[k];
        w->phase = WAVE_PENDING;
        w->start_s = dr->wave[k].start_s;
        w->enter_s = dr->wave[k].start_s + dr->wave[k].spill_s;
        w->rho_c = dr->wave[k].rho_c;
        w->rho_d = params_rho_discharge(p, w->rho_c);
        w->z_km = p->road_km;
        w->head_cell = p->n_cells;
        w->tail_cell = p->n_cells;
        w->end_s = -1.0;
        w->dissipated = false;
    }
}

double waves_jam_threshold(const struct params *p, double rho_c)
{
    return 0.5 * (p->sigma + rho_c);
}

int waves_find_tail(const double *rho, int n, double threshold, int head_cell)
{
    return waves_find_tail_column(rho, 1, n, threshold, head_cell);
}

int waves_find_tail_column(const double *rho, int stride, int n, double threshold, int head_cell)
{
    int i = head_cell < n ? head_cell : n;
    while (i > 0 && rho[(ptrdiff_t)(i - 1) * stride] > threshold)
        i--;
    return i;
}

double waves_begin_step(struct wave_set *ws, const struct params *p, const struct ctm_state *s,
                        double t_s)
{
    const struct ctm_column c = {s->rho, NULL, s->n, 1};
    return waves_begin_step_column(ws, p, &c, t_s);
}

double waves_begin_step_column(struct wave_set *ws, const struct params *p,
                               const struct ctm_column *s, double t_s)
{
    double supply = p->v_kmh * p->sigma;
    for (int k = 0; k < ws->n; k++) {
        struct wave_truth *w = &ws->w[k];
        if (w->phase == WAVE_PENDING && t_s >= w->start_s)
            w->phase = WAVE_SPILLING;
        if (w->phase == WAVE_SPILLING && t_s >= w->enter_s) {
            w->phase = WAVE_INSIDE;
            w->z_km = p->road_km;
        }
        if (w->phase == WAVE_SPILLING) {
            supply = min_of(supply, p->w_kmh * (p->p_jam - w->rho_c));
            w->tail_cell = waves_find_tail_column(s->rho, s->stride, s->n,
                                                  waves_jam_threshold(p, w->rho_c), s->n);
        }
    }
    return supply;
}

void waves_impose(const struct wave_set *ws, const struct params *p, struct ctm_state *s,
                  double *ref)
{
    const struct ctm_column c = {s->rho, s->u_free, s->n, 1};
    waves_impose_column(ws, p, &c, ref);
}

void waves_impose_column(const struct wave_set *ws, const struct params *p,
                         const struct ctm_column *s, double *ref)
{
    double step_km = ws->head_step_km;
    for (int k = 0; k < ws->n; k++) {
        const struct wave_truth *w = &ws->w[k];
        if (w->phase != WAVE_INSIDE)
            continue;
        int first;
        int count =
            profile_wave(p, w->z_km + step_km, w->tail_cell, w->rho_c, w->rho_d, ref, &first);
        ctm_impose_profile_column(s, p, first, count, ref);
    }
}

void waves_end_step(struct wave_set *ws, const struct params *p, const struct ctm_state *s,
                    double t_next_s)
{
    const struct ctm_column c = {s->rho, NULL, s->n, 1};
    waves_end_step_column(ws, p, &c, t_next_s);
}

void waves_end_step_column(struct wave_set *ws, const struct params *p, const struct ctm_column *s,
                           double t_next_s)
{
    double step_km = ws->head_step_km;
    for (int k = 0; k < ws->n; k++) {
        struct wave_truth *w = &ws->w[k];
        if (w->phase != WAVE_INSIDE)
            continue;
        w->z_km += step_km;
        w->head_cell = floor_to_int(w->z_km / p->cell_km);
        if (w->z_km < 0.0) {
            w->phase = WAVE_GONE;
            w->end_s = t_next_s;
            continue;
        }
        w->tail_cell = waves_find_tail_column(s->rho, s->stride, s->n,
                                              waves_jam_threshold(p, w->rho_c), w->head_cell);
        if (w->tail_cell >= w->head_cell) {
            w->phase = WAVE_GONE;
            w->end_s = t_next_s;
            w->dissipated = true;
        }
    }
}

int waves_list(const struct wave_set *ws, struct plant_wave *out)
{
    int n = 0;
    for (int k = 0; k < ws->n; k++) {
        const struct wave_truth *w = &ws->w[k];
        if (w->phase != WAVE_SPILLING && w->phase != WAVE_INSIDE)
            continue;
        out[n].id = k;
        out[n].tail_cell = w->tail_cell;
        out[n].head_cell = w->head_cell;
        out[n].head_km = w->z_km;
        out[n].rho_c = w->rho_c;
        n++;
    }
    return n;
}
