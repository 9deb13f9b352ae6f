/*
 * mpc_rollout.c - the observer's CTM run ahead, rollouts side by side
 * (see mpc_rollout.h).
 */
#include "control/mpc_rollout.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "core/profile.h"
#include "util/numeric.h"

int mpc_rollouts_open(struct mpc_rollouts *ro, const struct params *p, int R_max, int A_max)
{
    memset(ro, 0, sizeof *ro);
    ro->p = p;
    ro->R_max = R_max > 0 ? R_max : 1;
    ro->A_max = A_max > 0 ? A_max : 1;
    ro->n = p->n_cells;
    ro->jam_rho = waves_jam_threshold(p, p->wave_rho_c_min);
    size_t nr = (size_t)ro->n * (size_t)ro->R_max, R = (size_t)ro->R_max;
    size_t ar = (size_t)ro->A_max * R;
    ro->b.rho = malloc(nr * sizeof(double));
    ro->b.u_free = malloc(nr * sizeof(double));
    ro->b.speed = malloc(nr * sizeof(double));
    ro->b.flow = malloc((nr + R) * sizeof(double));
    ro->b.queue = malloc(R * sizeof(double));
    ro->supply = malloc(R * sizeof(double));
    ro->demand = malloc(R * sizeof(double));
    ro->inflow = malloc(R * sizeof *ro->inflow);
    ro->veh = malloc(R * sizeof(double));
    ro->tts = malloc(R * sizeof(double));
    ro->terminal = malloc(R * sizeof(double));
    ro->ws = malloc(R * sizeof *ro->ws);
    ro->law_rho_c = malloc(R * PARAMS_MAX_WAVES * sizeof(double));
    ro->y_km = malloc(ar * sizeof(double));
    ro->v_kmh = malloc(ar * sizeof(double));
    ro->enter_s = malloc(ar * sizeof(double));
    ro->enter_count = malloc(ar * sizeof(double));
    ro->arrived = malloc(R * sizeof(double));
    ro->a_lo = malloc(R * sizeof(int));
    ro->a_hi = malloc(R * sizeof(int));
    ro->cell = malloc(ar * sizeof(int));
    ro->entered = malloc(R * sizeof(double));
    ro->u_kmh = malloc(ar * sizeof(double));
    ro->plan = malloc(ar * sizeof *ro->plan);
    ro->bottleneck = malloc(ar * sizeof(bool));
    ro->ref = malloc(PROFILE_MAX * sizeof(double));
    ro->law_rho = malloc((size_t)ro->n * sizeof(double));
    ro->law_cav = malloc((size_t)ro->A_max * sizeof *ro->law_cav);
    ro->law_index = malloc((size_t)ro->A_max * sizeof(int));
    ro->law_u = malloc((size_t)ro->A_max * sizeof(double));
    ro->law_focus = malloc((size_t)ro->A_max * sizeof(int));
    ro->law_tr = malloc(sizeof *ro->law_tr);
    ro->law_p = malloc(MPC_MAX_LAWS * sizeof *ro->law_p);
    ro->law_set = calloc(R, sizeof *ro->law_set);
    if (!ro->b.rho || !ro->b.u_free || !ro->b.speed || !ro->b.flow || !ro->b.queue || !ro->supply ||
        !ro->demand || !ro->inflow || !ro->veh || !ro->tts || !ro->terminal || !ro->ws ||
        !ro->law_rho_c || !ro->y_km || !ro->v_kmh || !ro->enter_s || !ro->enter_count ||
        !ro->arrived || !ro->entered || !ro->u_kmh || !ro->plan || !ro->bottleneck || !ro->ref ||
        !ro->law_rho || !ro->law_cav || !ro->law_index || !ro->law_u || !ro->law_focus ||
        !ro->law_tr) {
        mpc_rollouts_close(ro);
        return CAV_ENOMEM;
    }
    mpc_rollouts_laws(ro, 1, NULL);
    return CAV_OK;
}

void mpc_law_params(const struct params *p, const struct mpc_law *law, struct params *out)
{
    *out = *p;
    if (law->u_min_kmh > 0.0)
        out->u_min_kmh = law->u_min_kmh;
    if (law->sigma_b > 0.0)
        out->sigma_b = law->sigma_b;
}

void mpc_rollouts_laws(struct mpc_rollouts *ro, int n, const struct mpc_law *laws)
{
    ro->n_laws = n < 1 ? 1 : (n > MPC_MAX_LAWS ? MPC_MAX_LAWS : n);
    ro->law_p[0] = *ro->p;
    for (int s = 1; s < ro->n_laws; s++)
        mpc_law_params(ro->p, &laws[s], &ro->law_p[s]);
}

void mpc_rollouts_law(struct mpc_rollouts *ro, int r, int s)
{
    ro->law_set[r] = s >= 0 && s < ro->n_laws ? s : 0;
}

void mpc_rollouts_close(struct mpc_rollouts *ro)
{
    free(ro->b.rho);
    free(ro->b.u_free);
    free(ro->b.speed);
    free(ro->b.flow);
    free(ro->b.queue);
    free(ro->supply);
    free(ro->demand);
    free(ro->inflow);
    free(ro->veh);
    free(ro->tts);
    free(ro->terminal);
    free(ro->ws);
    free(ro->law_rho_c);
    free(ro->y_km);
    free(ro->v_kmh);
    free(ro->enter_s);
    free(ro->enter_count);
    free(ro->arrived);
    free(ro->a_lo);
    free(ro->a_hi);
    free(ro->cell);
    free(ro->entered);
    free(ro->u_kmh);
    free(ro->plan);
    free(ro->bottleneck);
    free(ro->ref);
    free(ro->law_rho);
    free(ro->law_cav);
    free(ro->law_index);
    free(ro->law_u);
    free(ro->law_focus);
    free(ro->law_tr);
    free(ro->law_p);
    free(ro->law_set);
    memset(ro, 0, sizeof *ro);
}

/* The speed of the triangular FD at rho, km/h (V on an empty cell). */
static double fd_speed(const struct params *p, double rho)
{
    if (!(rho > 0.0))
        return p->v_kmh;
    return min_of(p->v_kmh, p->w_kmh * (p->p_jam - rho) / rho);
}

/* The plant's rule for a wave's life (waves.c) on the densities rho[i *
 * stride] it starts from: a wave inside with no cell behind its head cell
 * above the jam threshold of its rho_c is gone. */
static void drop_dissolved(struct wave_truth *w, const struct params *p, const double *rho,
                           int stride)
{
    if (w->phase != WAVE_INSIDE || w->head_cell >= p->n_cells)
        return;
    w->tail_cell = waves_find_tail_column(rho, stride, p->n_cells, waves_jam_threshold(p, w->rho_c),
                                          w->head_cell);
    if (w->tail_cell >= w->head_cell)
        w->phase = WAVE_GONE;
}

/* The tracked waves of tr as waves inside, into ws (each one in tr's
 * slot: a wave the plant's rule finds gone is kept there, gone). */
static void tracked_waves(struct wave_set *ws, const struct params *p, const struct tracker *tr,
                          const double *rho_hat, double t0_s)
{
    ws->n = 0;
    ws->head_step_km = params_lambda_d(p) * p->step_s / 3600.0;
    for (int k = 0; tr && k < tr->n && ws->n < PARAMS_MAX_WAVES; k++) {
        const struct tracked_wave *tw = &tr->w[k];
        ws->w[ws->n] =
            (struct wave_truth){WAVE_INSIDE, t0_s,          t0_s,          tw->rho_c, tw->rho_d,
                                tw->z_km,    tw->tail_cell, tw->head_cell, -1.0,      false};
        drop_dissolved(&ws->w[ws->n++], p, rho_hat, 1);
    }
}

void mpc_rollouts_begin(struct mpc_rollouts *ro, int R, int A, const double *rho_hat,
                        double queue_veh, const struct tracker *tr, double t0_s)
{
    const struct params *p = ro->p;
    ro->R = R < ro->R_max ? R : ro->R_max;
    ro->A = A < ro->A_max ? A : ro->A_max;
    ro->b.R = ro->R;
    ro->b.n = ro->n;
    ro->t0_s = t0_s;
    ro->k = 0;
    R = ro->R;
    for (int i = 0; i < ro->n; i++) {
        double v = fd_speed(p, rho_hat[i]);
        for (int r = 0; r < R; r++) {
            ro->b.rho[(ptrdiff_t)i * R + r] = rho_hat[i];
            ro->b.speed[(ptrdiff_t)i * R + r] = v;
        }
    }
    for (int r = 0; r < R; r++) {
        ro->b.queue[r] = ro->arrived[r] = queue_veh;
        ro->entered[r] = 0.0;
        ro->tts[r] = ro->terminal[r] = 0.0;
        ro->law_set[r] = 0;
        ro->inflow[r] = NULL;
    }
    tracked_waves(&ro->ws[0], p, tr, rho_hat, t0_s);
    for (int w = 0; w < PARAMS_MAX_WAVES; w++)
        ro->law_rho_c[w] = w < ro->ws[0].n ? ro->ws[0].w[w].rho_c : NAN;
    for (int r = 1; r < R; r++) {
        ro->ws[r] = ro->ws[0];
        memcpy(ro->law_rho_c + (ptrdiff_t)r * PARAMS_MAX_WAVES, ro->law_rho_c,
               PARAMS_MAX_WAVES * sizeof(double));
    }
    for (int k = 0; k < ro->A * R; k++) {
        ro->y_km[k] = 0.0;
        ro->v_kmh[k] = ro->u_kmh[k] = p->v_kmh;
        ro->enter_s[k] = -INFINITY;
        ro->enter_count[k] = NAN;
        ro->plan[k] = (struct mpc_act_plan){MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE};
        ro->bottleneck[k] = false;
    }
}

void mpc_rollouts_add_wave(struct mpc_rollouts *ro, int r, double start_s, double spill_s,
                           double rho_c)
{
    const struct params *p = ro->p;
    struct wave_set *ws = &ro->ws[r];
    if (ws->n >= PARAMS_MAX_WAVES)
        return;
    if (start_s <= ro->t0_s && ro->t0_s < start_s + spill_s)
        for (int k = 0; k < ws->n; k++) /* its jam, tracked at z = l: the same wave */
            if (ws->w[k].phase == WAVE_INSIDE && ws->w[k].z_km >= p->road_km - p->cell_km) {
                ws->w[k].phase = WAVE_GONE;
                break;
            }
    ro->law_rho_c[(ptrdiff_t)r * PARAMS_MAX_WAVES + ws->n] = NAN; /* not seen yet */
    ws->w[ws->n++] = (struct wave_truth){
        WAVE_PENDING, start_s,    start_s + spill_s, rho_c, params_rho_discharge(p, rho_c),
        p->road_km,   p->n_cells, p->n_cells,        -1.0,  false};
}

void mpc_rollouts_true_heads(struct mpc_rollouts *ro, const struct tracker *truth)
{
    const struct params *p = ro->p;
    for (int r = 0; r < ro->R && truth; r++) {
        struct wave_set *ws = &ro->ws[r];
        int tracked = ws->n;
        for (int k = 0; k < truth->n; k++) {
            if (k >= tracked && ws->n >= PARAMS_MAX_WAVES)
                break;
            struct wave_truth *w = &ws->w[k < tracked ? k : ws->n];
            if (k >= tracked) { /* a wave the tracker does not see apart */
                ro->law_rho_c[(ptrdiff_t)r * PARAMS_MAX_WAVES + ws->n++] = NAN;
                w->start_s = w->enter_s = ro->t0_s;
                w->end_s = -1.0;
                w->dissipated = false;
            }
            w->phase = WAVE_INSIDE; /* its life by its true head (tracked_waves used tr's) */
            if (isnan(truth->w[k].z_km)) {
                w->phase = WAVE_GONE; /* gone on the plant, still tracked */
                continue;
            }
            w->z_km = truth->w[k].z_km;
            w->head_cell = truth->w[k].head_cell;
            w->rho_c = truth->w[k].rho_c;
            w->rho_d = params_rho_discharge(p, w->rho_c);
            drop_dissolved(w, p, ro->b.rho + r, ro->R);
        }
    }
}

void mpc_rollouts_spilling(struct mpc_rollouts *ro, int r, int k, double enter_s, double rho_c)
{
    const struct params *p = ro->p;
    struct wave_truth *w = &ro->ws[r].w[k];
    if (k >= ro->ws[r].n || w->phase != WAVE_INSIDE)
        return;
    w->phase = enter_s > ro->t0_s ? WAVE_SPILLING : WAVE_INSIDE;
    w->start_s = ro->t0_s;
    w->enter_s = enter_s;
    w->rho_c = rho_c;
    w->rho_d = params_rho_discharge(p, rho_c);
    w->z_km = p->road_km;
    w->head_cell = p->n_cells;
}

void mpc_rollouts_plan(struct mpc_rollouts *ro, int r, int a, double y_km, double v_kmh,
                       const struct mpc_act_plan *plan)
{
    ptrdiff_t k = (ptrdiff_t)a * ro->R + r;
    ro->y_km[k] = y_km;
    ro->v_kmh[k] = v_kmh;
    ro->enter_s[k] = -INFINITY;
    ro->enter_count[k] = NAN;
    ro->plan[k] = *plan;
}

void mpc_rollouts_arrive(struct mpc_rollouts *ro, int r, int a, double enter_s,
                         const struct mpc_act_plan *plan)
{
    mpc_rollouts_plan(ro, r, a, 0.0, ro->p->v_kmh, plan);
    ro->enter_s[(ptrdiff_t)a * ro->R + r] = enter_s;
}

void mpc_rollouts_inflow(struct mpc_rollouts *ro, int r, const struct mpc_inflow *in)
{
    ro->inflow[r] = in && in->n > 0 ? in : NULL;
}

double mpc_inflow_at(const struct mpc_inflow *in, double t_s)
{
    int k = (int)floor((t_s - in->t0_s) / in->block_s + 1e-9);
    k = k < 0 ? 0 : (k >= in->n ? in->n - 1 : k);
    return in->q_vehh[k];
}

void mpc_rollouts_hold(struct mpc_rollouts *ro, int r, int a, double y_km, double u_kmh,
                       double hold_s)
{
    const double V = ro->p->v_kmh;
    struct mpc_act_plan pl = {u_kmh < V ? MPC_ACT_HOLD : MPC_ACT_FREE, u_kmh < V ? u_kmh : V,
                              hold_s, MPC_ACT_FREE};
    mpc_rollouts_plan(ro, r, a, y_km, V, &pl);
}

/* Whether actuator k (index a R + r) is on the road. */
static bool on_road(const struct mpc_rollouts *ro, ptrdiff_t k)
{
    return ro->enter_s[k] == -INFINITY;
}

/* Rollout r's column of the batch. */
static struct ctm_column column(const struct mpc_rollouts *ro, int r)
{
    return (struct ctm_column){ro->b.rho + r, ro->b.u_free + r, ro->n, ro->R};
}

/* Whether the law sees wave wt: inside, or spilling back with a jam the
 * tracker would take for a wave (its cells but the tail one, or the one
 * cell, average wave_detect_rho or more). */
static bool law_sees(const struct mpc_rollouts *ro, int r, const struct wave_truth *wt)
{
    if (wt->phase == WAVE_INSIDE)
        return true;
    const int n = ro->n;
    if (wt->phase != WAVE_SPILLING || wt->tail_cell >= n)
        return false;
    int lo = wt->tail_cell < n - 1 ? wt->tail_cell + 1 : wt->tail_cell;
    double sum = 0.0;
    for (int i = lo; i < n; i++)
        sum += ro->b.rho[(ptrdiff_t)i * ro->R + r];
    return sum / (n - lo) >= ro->p->wave_detect_rho;
}

/* The law's rho_c of the waves of rollout r it sees (the tracker's rule,
 * tracker.c: the densest cell of the jam's core it has shown, the core
 * being its cells behind the head but the tail one): a wave's cells fill
 * towards rho_c from upstream, and the law's eq. (um) is steep in rho_d,
 * so the law of a rollout reads what the tracker would, not the truth. */
static void law_sees_rho_c(struct mpc_rollouts *ro, int r)
{
    const struct wave_set *ws = &ro->ws[r];
    double *seen = ro->law_rho_c + (ptrdiff_t)r * PARAMS_MAX_WAVES;
    for (int w = 0; w < ws->n; w++) {
        const struct wave_truth *wt = &ws->w[w];
        if (!law_sees(ro, r, wt))
            continue;
        int last = (wt->head_cell < ro->n ? wt->head_cell : ro->n) - 1;
        int lo = wt->tail_cell < last ? wt->tail_cell + 1 : wt->tail_cell;
        double peak = isnan(seen[w]) ? 0.0 : seen[w];
        for (int i = lo; i <= last; i++)
            peak = max_of(peak, ro->b.rho[(ptrdiff_t)i * ro->R + r]);
        seen[w] = min_of(peak, ro->p->p_jam);
    }
}

/* The law's speeds for rollout r's actuators on MPC_ACT_LAW into
 * ro->law_u (by their index in ro->law_index); their count. */
static int law_speeds(struct mpc_rollouts *ro, int r)
{
    const struct params *p = ro->p;
    const int R = ro->R;
    int m = 0;
    for (int a = ro->a_lo[r]; a < ro->a_hi[r]; a++) {
        ptrdiff_t k = (ptrdiff_t)a * R + r;
        if (ro->plan[k].mode != MPC_ACT_LAW)
            continue;
        ro->law_cav[m] =
            (struct plant_cav){a, CAV_ACTUATOR, ro->y_km[k], ro->v_kmh[k], INFINITY, NAN};
        ro->law_index[m++] = a;
    }
    const struct wave_set *ws = &ro->ws[r];
    bool inside = false;
    for (int w = 0; w < ws->n && !inside; w++)
        inside = law_sees(ro, r, &ws->w[w]);
    if (m == 0 || !inside) { /* no wave: the law commands nobody */
        for (int j = 0; j < m; j++)
            ro->law_u[j] = p->v_kmh;
        return m;
    }
    for (int i = 0; i < ro->n; i++)
        ro->law_rho[i] = ro->b.rho[(ptrdiff_t)i * R + r];
    struct tracker *tr = ro->law_tr;
    tr->n = 0;
    for (int w = 0; w < ws->n && tr->n < TRACKER_MAX; w++) {
        const struct wave_truth *wt = &ws->w[w];
        double rho_c = ro->law_rho_c[(ptrdiff_t)r * PARAMS_MAX_WAVES + w];
        if (!law_sees(ro, r, wt) || isnan(rho_c))
            continue;
        double rho_d = params_rho_discharge(p, rho_c), z = wt->z_km;
        tr->w[tr->n++] =
            (struct tracked_wave){w,     wt->tail_cell, floor_to_int(z / p->cell_km), z,
                                  rho_c, rho_d,         params_lambda_d(p),           true};
    }
    struct controller_input in = {ro->law_cav, m, ro->law_rho, NULL, tr, 0.0, NULL};
    controller_compute(&ro->law_p[ro->law_set[r]], &in, ro->law_u, ro->law_focus);
    ro->law_calls++;
    return m;
}

/* Each actuator's command of the step into ro->u_kmh (its plan; HOLDs
 * that are over move on to their `then`). */
static void commands(struct mpc_rollouts *ro, int r, double elapsed_s)
{
    const struct params *p = ro->p;
    const int R = ro->R, n = ro->n;
    for (int a = ro->a_lo[r]; a < ro->a_hi[r]; a++) {
        ptrdiff_t k = (ptrdiff_t)a * R + r;
        struct mpc_act_plan *pl = &ro->plan[k];
        ro->cell[k] = ctm_cell_of(p, ro->y_km[k]);
        if (pl->mode == MPC_ACT_HOLD) {
            int ahead = ro->cell[k] + 1;
            if (ahead < n && ro->b.rho[(ptrdiff_t)ahead * R + r] > ro->jam_rho)
                pl->until_s = elapsed_s;
        }
        if (elapsed_s >= pl->until_s - 1e-9) {
            pl->mode = pl->then;
            pl->until_s = INFINITY;
        }
        ro->u_kmh[k] = pl->mode == MPC_ACT_HOLD ? pl->u_kmh : p->v_kmh;
    }
    int m = law_speeds(ro, r);
    for (int j = 0; j < m; j++) {
        double u = ro->law_u[j];
        ro->u_kmh[(ptrdiff_t)ro->law_index[j] * R + r] = u < p->v_kmh ? u : p->v_kmh;
    }
}

/* The commanded actuators of rollout r impose their bottlenecks (fleet_impose). */
static void impose_actuators(struct mpc_rollouts *ro, int r, const struct ctm_column *c)
{
    const struct params *p = ro->p;
    const double T_h = p->step_s / 3600.0;
    for (int a = ro->a_lo[r]; a < ro->a_hi[r]; a++) {
        ptrdiff_t k = (ptrdiff_t)a * ro->R + r;
        double u = ro->u_kmh[k];
        /* as the observer: a command at or above the traffic's speed is none */
        ro->bottleneck[k] = u < p->v_kmh && u < ro->b.speed[(ptrdiff_t)ro->cell[k] * ro->R + r];
        if (!ro->bottleneck[k])
            continue;
        int first;
        int count = profile_bottleneck(p, ro->y_km[k] + u * T_h, u, ro->ref, &first);
        ctm_impose_profile_column(c, p, first, count, ro->ref);
    }
}

/* Rollout r's actuators still to come, after the step (fleet_move): each
 * that has arrived at x = 0 knows its place in the queue (the vehicles
 * arrived before it since t0, the queue at t0 included), and the next
 * enters at x = 0 once as many have entered (first in, first out). */
static void enter(struct mpc_rollouts *ro, int r)
{
    const double step_s = ro->p->step_s;
    const int R = ro->R;
    for (int a = ro->a_hi[r]; a < ro->A; a++) {
        ptrdiff_t k = (ptrdiff_t)a * R + r;
        if (!(ro->enter_s[k] < ro->t_s + step_s))
            break; /* arrivals in order: none later has arrived either */
        if (isnan(ro->enter_count[k])) {
            double in_step_s = ro->enter_s[k] > ro->t_s ? ro->enter_s[k] - ro->t_s : 0.0;
            ro->enter_count[k] = ro->arrived[r] + ro->demand[r] * in_step_s / 3600.0;
        }
    }
    while (ro->a_hi[r] < ro->A) {
        ptrdiff_t k = (ptrdiff_t)ro->a_hi[r] * R + r;
        if (isnan(ro->enter_count[k]) || ro->entered[r] < ro->enter_count[k] - 1e-9)
            break;
        ro->enter_s[k] = -INFINITY;
        ro->y_km[k] = 0.0;
        ro->v_kmh[k] = ro->b.speed[r]; /* cell 0's */
        ro->a_hi[r]++;
    }
}

/* Move rollout r's actuators after the step (fleet_move). */
static void move_actuators(struct mpc_rollouts *ro, int r)
{
    const struct params *p = ro->p;
    const double T_h = p->step_s / 3600.0;
    const int R = ro->R, n = ro->n;
    double lead_y = INFINITY;
    for (int a = ro->a_lo[r]; a < ro->a_hi[r]; a++) {
        ptrdiff_t k = (ptrdiff_t)a * R + r;
        int cell = ro->cell[k];
        double v = ro->b.speed[(ptrdiff_t)cell * R + r];
        if (ro->bottleneck[k] && cell + 1 < n)
            v = ro->b.speed[(ptrdiff_t)(cell + 1) * R + r];
        v = min_of(v, ro->u_kmh[k]);
        double y = min_of(ro->y_km[k] + v * T_h, lead_y);
        lead_y = y;
        ro->v_kmh[k] = (y - ro->y_km[k]) / T_h;
        ro->y_km[k] = y;
    }
    while (ro->a_lo[r] < ro->a_hi[r] && ro->y_km[(ptrdiff_t)ro->a_lo[r] * R + r] >= p->road_km)
        ro->a_lo[r]++; /* it has left (downstream first: the others are behind it) */
    enter(ro, r);
}

/* Vehicles on each rollout's road into ro->veh (cells outer, rollouts inner). */
static void count_vehicles(struct mpc_rollouts *ro)
{
    const int R = ro->R;
    for (int r = 0; r < R; r++)
        ro->veh[r] = 0.0;
    for (int i = 0; i < ro->n; i++) {
        const double *ri = ro->b.rho + (ptrdiff_t)i * R;
        for (int r = 0; r < R; r++)
            ro->veh[r] += ri[r];
    }
    for (int r = 0; r < R; r++)
        ro->veh[r] *= ro->p->cell_km;
}

/* One step of every rollout from t_s. */
static void rollouts_step(struct mpc_rollouts *ro, double t_s, double demand_vehh)
{
    const struct params *p = ro->p;
    const int R = ro->R;
    ro->t_s = t_s;
    for (int r = 0; r < R; r++) {
        struct ctm_column c = column(ro, r);
        ro->supply[r] = waves_begin_step_column(&ro->ws[r], p, &c, t_s);
        law_sees_rho_c(ro, r);
    }
    for (ptrdiff_t k = 0; k < (ptrdiff_t)ro->n * R; k++)
        ro->b.u_free[k] = p->v_kmh;
    for (int r = 0; r < R; r++) {
        struct ctm_column c = column(ro, r);
        waves_impose_column(&ro->ws[r], p, &c, ro->ref);
        commands(ro, r, t_s - ro->t0_s);
        impose_actuators(ro, r, &c);
    }
    for (int r = 0; r < R; r++)
        ro->demand[r] = ro->inflow[r] ? mpc_inflow_at(ro->inflow[r], t_s) : demand_vehh;
    ctm_step_batch(&ro->b, p, ro->demand, ro->supply);
    for (int r = 0; r < R; r++)
        ro->entered[r] += ro->b.flow[r] * p->step_s / 3600.0;
    double t_next = t_s + p->step_s;
    for (int r = 0; r < R; r++) {
        struct ctm_column c = column(ro, r);
        move_actuators(ro, r);
        waves_end_step_column(&ro->ws[r], p, &c, t_next);
    }
    for (int r = 0; r < R; r++)
        ro->arrived[r] += ro->demand[r] * p->step_s / 3600.0;
    count_vehicles(ro);
    const double T_h = p->step_s / 3600.0;
    for (int r = 0; r < R; r++)
        ro->tts[r] += T_h * (ro->b.queue[r] + ro->veh[r]);
}

/* terminal[r]: the free-flow time to x = l of every vehicle left, veh h. */
static void terminal_terms(struct mpc_rollouts *ro)
{
    const struct params *p = ro->p;
    const int R = ro->R;
    for (int r = 0; r < R; r++)
        ro->terminal[r] = ro->b.queue[r] * p->road_km / p->v_kmh;
    for (int i = 0; i < ro->n; i++) {
        double left_km = p->road_km - (i + 0.5) * p->cell_km;
        double w = p->cell_km * left_km / p->v_kmh;
        const double *ri = ro->b.rho + (ptrdiff_t)i * R;
        for (int r = 0; r < R; r++)
            ro->terminal[r] += w * ri[r];
    }
}

/* The actuators on the road and those to come of every rollout (at the
 * start of its first run): a_lo .. a_hi - 1 on the road, a_hi .. A - 1 to
 * come, in order of arrival. */
static void actuator_ranges(struct mpc_rollouts *ro)
{
    for (int r = 0; r < ro->R; r++) {
        int hi = 0;
        while (hi < ro->A && on_road(ro, (ptrdiff_t)hi * ro->R + r))
            hi++;
        ro->a_lo[r] = 0;
        ro->a_hi[r] = hi;
        while (ro->a_lo[r] < hi && ro->y_km[(ptrdiff_t)ro->a_lo[r] * ro->R + r] >= ro->p->road_km)
            ro->a_lo[r]++;
    }
}

void mpc_rollouts_run(struct mpc_rollouts *ro, int steps, double demand_vehh)
{
    if (ro->k == 0)
        actuator_ranges(ro);
    for (int s = 0; s < steps; s++, ro->k++)
        rollouts_step(ro, ro->t0_s + ro->k * ro->p->step_s, demand_vehh);
    terminal_terms(ro);
}
