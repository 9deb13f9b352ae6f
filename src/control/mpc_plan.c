/*
 * mpc_plan.c - futures, plans and the harm rule of the predictive
 * controller (see mpc_plan.h).
 */
#include "control/mpc_plan.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plant/waves.h"
#include "util/numeric.h"

/* A plan "beats" nobody by more than rounding: d < -MPC_TIE_VEH_H. */
#define MPC_TIE_VEH_H 1e-6

enum { STREAM_MPC = 21 };

uint64_t mpc_plan_rng_seed(uint64_t draw_seed)
{
    return draw_stream_seed(draw_seed, STREAM_MPC);
}

/* Insertion sort of x[0..n-1], ascending (n is small: the futures). */
static void sort_small(double *x, int n)
{
    for (int i = 1; i < n; i++) {
        double v = x[i];
        int j = i;
        while (j > 0 && x[j - 1] > v) {
            x[j] = x[j - 1];
            j--;
        }
        x[j] = v;
    }
}

bool mpc_harm_ok(const double *d, int F, enum mpc_harm_rule rule, double level, double *scratch)
{
    if (F <= 0)
        return false;
    double sum = 0.0;
    for (int f = 0; f < F; f++) {
        scratch[f] = d[f];
        sum += d[f];
    }
    if (rule == MPC_HARM_MEAN)
        return sum / F < -MPC_TIE_VEH_H;
    sort_small(scratch, F);
    if (rule == MPC_HARM_QUANTILE) {
        int k = (int)ceil(level * F - 1e-9);
        k = k < 1 ? 1 : (k > F ? F : k);
        return scratch[k - 1] < -MPC_TIE_VEH_H;
    }
    int m = (int)ceil((1.0 - level) * F - 1e-9); /* cvar: the worst m */
    m = m < 1 ? 1 : (m > F ? F : m);
    double worst = 0.0;
    for (int f = F - m; f < F; f++)
        worst += scratch[f];
    return worst / m < -MPC_TIE_VEH_H;
}

/* C(n, m) a^m (1 - a)^(n - m). */
static double seen_weight(int n, int m, double a)
{
    double c = 1.0;
    for (int k = 1; k <= m; k++)
        c *= (double)(n - m + k) / k;
    return c * pow(a, m) * pow(1.0 - a, n - m);
}

/* The number of waves in all, given m seen by the fraction a of the start window. */
static int sample_count(gsl_rng *rng, const struct params *p, int m, double a)
{
    int lo = m > p->waves_min ? m : p->waves_min;
    if (lo > p->waves_max || a >= 1.0)
        return m;
    double w[PARAMS_MAX_WAVES + 1], total = 0.0;
    for (int n = lo; n <= p->waves_max; n++)
        total += w[n - lo] = seen_weight(n, m, a);
    if (!(total > 0.0))
        return m;
    double u = gsl_rng_uniform(rng) * total;
    for (int n = lo; n <= p->waves_max; n++) {
        u -= w[n - lo];
        if (u < 0.0)
            return n;
    }
    return p->waves_max;
}

/* The actuators arriving in (t_s, t_s + horizon_s] (Poisson, rate p_a V / G). */
static void sample_arrivals(gsl_rng *rng, const struct params *p, double t_s, double horizon_s,
                            struct mpc_future *out)
{
    out->n_arr = 0;
    if (!(p->gap_km > 0.0) || !(p->p_actuator > 0.0))
        return;
    double mean_gap_s = p->gap_km / (p->v_kmh * p->p_actuator) * 3600.0;
    double t = t_s;
    while (out->n_arr < MPC_MAX_ARRIVALS) {
        t += -mean_gap_s * log(1.0 - gsl_rng_uniform(rng));
        if (t > t_s + horizon_s)
            break;
        out->arr_s[out->n_arr++] = t;
    }
}

/* The blocks of inflow_block_s over [t_s, t_s + horizon_s] into in (times
 * absolute, the draw's blocks: the last one of the run goes on), each from
 * q_of(k, ctx) for block k. */
static void inflow_blocks(const struct params *p, double t_s, double horizon_s,
                          struct mpc_inflow *in, double (*q_of)(int k, void *ctx), void *ctx)
{
    double block_s = p->inflow_block_s;
    int n_run = (int)ceil(p->duration_h * 3600.0 / block_s - 1e-9);
    int first = (int)floor(t_s / block_s + 1e-9);
    int last = (int)floor((t_s + horizon_s) / block_s + 1e-9);
    first = first < n_run - 1 ? first : n_run - 1;
    last = last < n_run - 1 ? last : n_run - 1;
    if (last - first + 1 > MPC_INFLOW_BLOCKS)
        last = first + MPC_INFLOW_BLOCKS - 1;
    in->t0_s = first * block_s;
    in->block_s = block_s;
    in->n = 0;
    for (int k = first; k <= last; k++)
        in->q_vehh[in->n++] = q_of(k, ctx);
}

/* What sampled_block draws with. */
struct inflow_process {
    const struct params *p;
    gsl_rng *rng;
};

/* A block of the scenario's inflow process: q0 U[1 - s, 1 + s]. */
static double sampled_block(int k, void *ctx)
{
    (void)k;
    const struct inflow_process *ip = ctx;
    double s = ip->p->inflow_spread;
    return ip->p->q0_vehh * (1.0 - s + 2.0 * s * gsl_rng_uniform(ip->rng));
}

/* The draw's own block k. */
static double draw_block(int k, void *ctx)
{
    const struct draw *dr = ctx;
    return dr->inflow_vehh[k < dr->n_blocks ? k : dr->n_blocks - 1];
}

void mpc_sample_future(gsl_rng *rng, const struct params *p, double t_s, int m_seen,
                       double horizon_s, struct mpc_future *out)
{
    double window_s = p->wave_start_max_h * 3600.0;
    double a = window_s > 0.0 ? min_of(1.0, max_of(0.0, t_s / window_s)) : 1.0;
    int n = sample_count(rng, p, m_seen, a);
    out->n = 0;
    for (int k = m_seen; k < n && out->n < PARAMS_MAX_WAVES; k++) {
        struct draw_wave *w = &out->w[out->n++];
        w->start_s = t_s + (window_s - t_s) * gsl_rng_uniform(rng);
        w->rho_c =
            p->wave_rho_c_min + (p->wave_rho_c_max - p->wave_rho_c_min) * gsl_rng_uniform(rng);
        w->spill_s = p->wave_spill_min_s +
                     (p->wave_spill_max_s - p->wave_spill_min_s) * gsl_rng_uniform(rng);
    }
    sample_arrivals(rng, p, t_s, horizon_s, out);
    out->n_tracked = 0;
    struct inflow_process ip = {p, rng};
    inflow_blocks(p, t_s, horizon_s, &out->inflow, sampled_block, &ip);
}

void mpc_true_future(const struct params *p, const struct draw *dr, double t_s, double horizon_s,
                     struct mpc_future *out)
{
    out->n = 0;
    for (int k = 0; k < dr->n_waves && out->n < PARAMS_MAX_WAVES; k++)
        if (dr->wave[k].start_s + dr->wave[k].spill_s > t_s)
            out->w[out->n++] = dr->wave[k];
    out->n_arr = 0;
    for (int j = 0; j < dr->n_cavs && out->n_arr < MPC_MAX_ARRIVALS; j++)
        if (dr->cav[j].type == CAV_ACTUATOR && dr->cav[j].time_s > t_s &&
            dr->cav[j].time_s <= t_s + horizon_s)
            out->arr_s[out->n_arr++] = dr->cav[j].time_s;
    inflow_blocks(p, t_s, horizon_s, &out->inflow, draw_block, (void *)dr);
    out->n_tracked = 0;
}

void mpc_sample_tracked(gsl_rng *rng, const struct params *p, const struct tracker *tr, double t_s,
                        struct mpc_future *out)
{
    out->n_tracked = 0;
    for (int k = 0; tr && k < tr->n && k < PARAMS_MAX_WAVES; k++) {
        const struct tracked_wave *tw = &tr->w[k];
        out->tracked_rho_c[k] = out->tracked_enter_s[k] = NAN;
        out->n_tracked = k + 1;
        if (tw->z_km < p->road_km - 1e-9)
            continue; /* inside: as tracked */
        double lo = max_of(tw->rho_c, p->wave_rho_c_min), hi = p->wave_rho_c_max;
        double rho_c = lo < hi ? lo + (hi - lo) * gsl_rng_uniform(rng) : tw->rho_c;
        double s_kmh =
            (p->q0_vehh - p->w_kmh * (p->p_jam - rho_c)) / (p->q0_vehh / p->v_kmh - rho_c);
        double len_km = p->road_km - tw->tail_cell * p->cell_km;
        double e_s = s_kmh < 0.0 ? 3600.0 * len_km / -s_kmh : 0.0;
        double tau_lo = max_of(p->wave_spill_min_s, e_s), tau_hi = p->wave_spill_max_s;
        double tau = tau_lo < tau_hi ? tau_lo + (tau_hi - tau_lo) * gsl_rng_uniform(rng) : tau_lo;
        out->tracked_rho_c[k] = rho_c;
        out->tracked_enter_s[k] = t_s + tau - e_s;
    }
}

double mpc_lattice_head(const struct params *p, long k)
{
    double step_km = params_lambda_d(p) * p->step_s / 3600.0, z = p->road_km;
    for (long j = 0; j < k; j++) /* as waves.c moves it: the same rounding */
        z += step_km;
    return z;
}

/* The head of draw wave w at t_s as the CTM plant moves it (waves.c: it
 * enters at the first step at or after start + spill, then moves lambda_d
 * T a step); NAN before it enters. */
static double kinematic_head(const struct params *p, const struct draw_wave *w, double t_s)
{
    long step = lround(t_s / p->step_s);
    double enter_s = w->start_s + w->spill_s;
    long enter = (long)ceil(enter_s / p->step_s - 1e-9); /* the first step at or after it */
    if ((double)(enter - 1) * p->step_s >= enter_s)
        enter--;
    else if ((double)enter * p->step_s < enter_s)
        enter++;
    if (step < enter)
        return NAN;
    return mpc_lattice_head(p, step - enter);
}

/* Whether the estimate at cell i is a measurement (measured NULL: all are). */
static bool seen(const struct params *p, const bool *measured, int i)
{
    return !measured || (i >= 0 && i < p->n_cells && measured[i]) || i >= p->n_cells;
}

bool mpc_wave_lives(const struct params *p, const double *rho, const bool *measured, double z_km,
                    double rho_c)
{
    if (!(z_km >= 0.0))
        return false; /* it has left upstream */
    int head = floor_to_int(z_km / p->cell_km);
    if (head >= p->n_cells || !(seen(p, measured, head - 1) && seen(p, measured, head)))
        return true; /* not inside yet, or its jam not measured: no reading */
    return waves_find_tail(rho, p->n_cells, waves_jam_threshold(p, rho_c), head) < head;
}

void mpc_draw_heads_step(const struct params *p, const struct draw *dr, double t_s,
                         const double *rho_hat, const bool *measured, bool *gone)
{
    for (int j = 0; j < dr->n_waves && j < PARAMS_MAX_WAVES; j++) {
        double z = kinematic_head(p, &dr->wave[j], t_s);
        if (!gone[j] && !isnan(z) && z < p->road_km)
            gone[j] = !mpc_wave_lives(p, rho_hat, measured, z, dr->wave[j].rho_c);
    }
}

/* Draw wave j as it is at t_s into tw (its head, rho_c and rho_d; z NAN if
 * gone). */
static void true_wave(const struct params *p, const struct draw *dr, int j, double t_s,
                      const bool *gone, struct tracked_wave *tw)
{
    tw->z_km = gone && gone[j] ? NAN : kinematic_head(p, &dr->wave[j], t_s);
    tw->head_cell = isnan(tw->z_km) ? -1 : (int)floor(tw->z_km / p->cell_km);
    tw->rho_c = dr->wave[j].rho_c;
    tw->rho_d = params_rho_discharge(p, tw->rho_c);
}

void mpc_true_waves(const struct params *p, const struct draw *dr, double t_s,
                    const struct tracker *tr, const bool *gone, const bool *measured,
                    struct tracker *out)
{
    *out = *tr;
    bool used[PARAMS_MAX_WAVES] = {false};
    for (int k = 0; k < out->n; k++) {
        struct tracked_wave *tw = &out->w[k];
        int best = -1;
        double best_d = MPC_MATCH_KM;
        for (int j = 0; j < dr->n_waves && j < PARAMS_MAX_WAVES; j++) {
            double z = kinematic_head(p, &dr->wave[j], t_s);
            if (used[j] || !(z >= 0.0) || !(fabs(z - tw->z_km) <= best_d))
                continue;
            best = j;
            best_d = fabs(z - tw->z_km);
        }
        if (best < 0)
            continue;
        used[best] = true;
        true_wave(p, dr, best, t_s, gone, tw);
    }
    for (int j = 0; j < dr->n_waves && j < PARAMS_MAX_WAVES && out->n < TRACKER_MAX; j++) {
        double z = kinematic_head(p, &dr->wave[j], t_s);
        if (used[j] || (gone && gone[j]) || !(z >= 0.0 && z < p->road_km) ||
            !seen(p, measured, floor_to_int(z / p->cell_km)))
            continue; /* an untracked wave inside where it is measured (in a jam with another) */
        struct tracked_wave *tw = &out->w[out->n++];
        *tw = (struct tracked_wave){-1, 0, 0, 0.0, 0.0, 0.0, params_lambda_d(p), false};
        true_wave(p, dr, j, t_s, gone, tw);
        tw->tail_cell = tw->head_cell;
    }
}

int mpc_search_open(struct mpc_search *s, const struct params *p, const struct mpc_config *cfg)
{
    memset(s, 0, sizeof *s);
    s->cfg = *cfg;
    int F = cfg->futures > 0 ? cfg->futures : 1;
    s->cfg.futures = F;
    s->steps = (int)ceil(cfg->horizon_s / p->step_s - 1e-9);
    int R = MPC_MAX_OPTIONS * F;
    if (mpc_rollouts_open(&s->ro, p, R, MPC_MAX_ACTUATORS) != CAV_OK)
        return CAV_ENOMEM;
    mpc_rollouts_laws(&s->ro, cfg->n_laws, cfg->laws);
    s->none_score = malloc((size_t)F * sizeof(double));
    s->cur_score = malloc((size_t)F * sizeof(double));
    s->law_score = malloc((size_t)F * sizeof(double));
    s->score = malloc((size_t)R * sizeof(double));
    s->diff = malloc((size_t)F * sizeof(double));
    s->sorted = malloc((size_t)F * sizeof(double));
    if (!s->none_score || !s->cur_score || !s->law_score || !s->score || !s->diff || !s->sorted) {
        mpc_search_close(s);
        return CAV_ENOMEM;
    }
    return CAV_OK;
}

void mpc_search_close(struct mpc_search *s)
{
    mpc_rollouts_close(&s->ro);
    free(s->none_score);
    free(s->cur_score);
    free(s->law_score);
    free(s->score);
    free(s->diff);
    free(s->sorted);
    memset(s, 0, sizeof *s);
}

/* The options of one candidate into opt[] (LAW: the setting law's); their
 * count.  opt[1] is LAW. */
static int options_of(const struct mpc_config *c, const struct params *p,
                      const struct mpc_candidate *cand, int law, struct mpc_act_plan *opt)
{
    const double V = p->v_kmh, u_law = cand->u_law_kmh[law];
    int K = 0;
    opt[K++] = (struct mpc_act_plan){MPC_ACT_FREE, V, INFINITY, MPC_ACT_FREE};
    opt[K++] = (struct mpc_act_plan){MPC_ACT_LAW, V, INFINITY, MPC_ACT_LAW};
    for (int k = 0; k < c->n_hold; k++)
        opt[K++] = (struct mpc_act_plan){MPC_ACT_HOLD, c->hold_kmh[k], INFINITY, MPC_ACT_LAW};
    for (int j = 0; u_law < V && j < c->n_later; j++)
        opt[K++] = (struct mpc_act_plan){MPC_ACT_HOLD, u_law, c->later_s[j], MPC_ACT_FREE};
    for (int j = 0; j < c->n_later; j++)
        opt[K++] = (struct mpc_act_plan){MPC_ACT_FREE, V, c->later_s[j], MPC_ACT_LAW};
    return K;
}

/* The futures' waves into rollouts base .. base + F - 1. */
static void add_futures(struct mpc_rollouts *ro, int base, const struct mpc_future *fut, int F)
{
    for (int f = 0; f < F; f++)
        for (int k = 0; k < fut[f].n; k++)
            mpc_rollouts_add_wave(ro, base + f, fut[f].w[k].start_s, fut[f].w[k].spill_s,
                                  fut[f].w[k].rho_c);
}

/* Score every rollout: tts + terminal into s->score. */
static void take_scores(struct mpc_search *s, int R)
{
    for (int r = 0; r < R; r++)
        s->score[r] = s->ro.tts[r] + s->ro.terminal[r];
}

static double mean_of(const double *x, int n)
{
    return n > 0 ? sum_of(x, n) / n : 0.0;
}

/* What a decision carries from one batch to the next. */
struct decision {
    const double *rho_hat;
    const struct tracker *tr, *truth;
    double t_s;
    const struct mpc_candidate *act;
    int A;
    const struct mpc_future *fut;
    int F;
    int law;                                     /* the setting of the law in cur */
    struct mpc_act_plan cur[MPC_MAX_ACTUATORS];  /* the coordinate descent's plan */
    struct mpc_act_plan best[MPC_MAX_ACTUATORS]; /* the best allowed plan so far  */
    int best_law;
    double best_mean;
    bool arrivals_law; /* the actuators to come follow the law (not in nobody) */
};

static const struct mpc_act_plan law_plan = {MPC_ACT_LAW, 0.0, INFINITY, MPC_ACT_LAW};
static const struct mpc_act_plan nobody_plan = {MPC_ACT_FREE, 0.0, INFINITY, MPC_ACT_FREE};

/* The batch of K plans, F rollouts each: actuator a on opt[k], the others
 * at dc->cur (a < 0: every one at dc->cur), the law at setting law_k[k]
 * (law_k NULL: dc->law for all). */
static void run_batch(struct mpc_search *s, struct decision *dc, int a,
                      const struct mpc_act_plan *opt, int K, const int *law_k)
{
    struct mpc_rollouts *ro = &s->ro;
    int F = dc->F, n_arr = 0;
    for (int f = 0; f < F; f++)
        n_arr = dc->fut[f].n_arr > n_arr ? dc->fut[f].n_arr : n_arr;
    if (dc->A + n_arr > MPC_MAX_ACTUATORS)
        n_arr = MPC_MAX_ACTUATORS - dc->A;
    mpc_rollouts_begin(ro, K * F, dc->A + n_arr, dc->rho_hat, 0.0, dc->tr, dc->t_s);
    mpc_rollouts_true_heads(ro, dc->truth);
    for (int k = 0; k < K; k++) {
        add_futures(ro, k * F, dc->fut, F);
        for (int f = 0; f < F; f++) {
            int r = k * F + f;
            mpc_rollouts_inflow(ro, r, &dc->fut[f].inflow);
            for (int w = 0; w < dc->fut[f].n_tracked; w++)
                if (!isnan(dc->fut[f].tracked_enter_s[w]))
                    mpc_rollouts_spilling(ro, r, w, dc->fut[f].tracked_enter_s[w],
                                          dc->fut[f].tracked_rho_c[w]);
            mpc_rollouts_law(ro, r, law_k ? law_k[k] : dc->law);
            for (int b = 0; b < dc->A; b++)
                mpc_rollouts_plan(ro, r, b, dc->act[b].y_km, dc->act[b].v_kmh,
                                  b == a ? &opt[k] : &dc->cur[b]);
            for (int j = 0; j < dc->fut[f].n_arr && j < n_arr; j++)
                mpc_rollouts_arrive(ro, r, dc->A + j, dc->fut[f].arr_s[j],
                                    dc->arrivals_law ? &law_plan : &nobody_plan);
        }
    }
    mpc_rollouts_run(ro, s->steps, ro->p->q0_vehh);
    take_scores(s, K * F);
}

/* Whether sc[0..F-1] passes the harm rule against the scores ref[]. */
static bool beats(struct mpc_search *s, const double *sc, const double *ref, int F)
{
    for (int f = 0; f < F; f++)
        s->diff[f] = sc[f] - ref[f];
    return mpc_harm_ok(s->diff, F, s->cfg.harm_rule, s->cfg.harm_level, s->sorted);
}

/* Whether the plan scored sc[0..F-1] is allowed and better than the best
 * so far: it beats nobody under the harm rule and (beat_law) the law at
 * the scenario's setting too, unless it is that law (is_law). */
static bool better_allowed(struct mpc_search *s, const struct decision *dc, const double *sc,
                           bool is_law)
{
    if (!(mean_of(sc, dc->F) < dc->best_mean) || !beats(s, sc, s->none_score, dc->F))
        return false;
    return is_law || !s->cfg.beat_law || beats(s, sc, s->law_score, dc->F);
}

/* beat_law: the law at the scenario's setting (scored sc) is the plan
 * mpc starts from, nobody only where it beats that law under the harm rule. */
static void start_from_the_law(struct mpc_search *s, struct decision *dc, const double *sc)
{
    if (beats(s, s->none_score, sc, dc->F))
        return; /* nobody stays the best so far */
    dc->best_mean = mean_of(sc, dc->F);
    dc->best_law = 0;
    for (int b = 0; b < dc->A; b++)
        dc->best[b] = dc->cur[b];
}

/* Every actuator on the law at each setting (one batch); cur's setting
 * becomes the one of least mean score, its scores s->cur_score. */
static void laws_turn(struct mpc_search *s, struct decision *dc)
{
    int K = s->ro.n_laws, F = dc->F, law_k[MPC_MAX_LAWS];
    for (int k = 0; k < K; k++)
        law_k[k] = k;
    run_batch(s, dc, -1, NULL, K, law_k);
    int argmin = 0;
    double min_mean = INFINITY;
    for (int k = 0; k < K; k++) {
        const double *sc = s->score + (ptrdiff_t)k * F;
        double mean = mean_of(sc, F);
        if (k == 0) { /* every actuator on the scenario's law */
            s->law_mean = mean;
            memcpy(s->law_score, sc, (size_t)F * sizeof(double));
        }
        if (mean < min_mean)
            min_mean = mean, argmin = k;
        if (k == 0 && s->cfg.beat_law) {
            start_from_the_law(s, dc, sc);
            continue;
        }
        if (!better_allowed(s, dc, sc, k == 0))
            continue;
        dc->best_mean = mean;
        dc->best_law = k;
        for (int b = 0; b < dc->A; b++)
            dc->best[b] = dc->cur[b];
    }
    dc->law = argmin;
    memcpy(s->cur_score, s->score + (ptrdiff_t)argmin * F, (size_t)F * sizeof(double));
}

/* Candidate a's turn: score its options but LAW (that is cur, scored
 * already: s->cur_score), keep the best allowed plan, move cur[a] to the
 * option of least mean score. */
static void actuator_turn(struct mpc_search *s, struct decision *dc, int a)
{
    const struct params *p = s->ro.p;
    struct mpc_act_plan opt[MPC_MAX_OPTIONS];
    int K = options_of(&s->cfg, p, &dc->act[a], dc->law, opt), F = dc->F;
    opt[1] = opt[--K]; /* LAW out: the last option in its place */
    run_batch(s, dc, a, opt, K, NULL);
    int argmin = -1;
    double min_mean = mean_of(s->cur_score, F);
    for (int k = 0; k < K; k++) {
        const double *sc = s->score + (ptrdiff_t)k * F;
        double mean = mean_of(sc, F);
        if (mean < min_mean)
            min_mean = mean, argmin = k;
        if (!better_allowed(s, dc, sc, false))
            continue;
        dc->best_mean = mean;
        dc->best_law = dc->law;
        for (int b = 0; b < dc->A; b++)
            dc->best[b] = b == a ? opt[k] : dc->cur[b];
    }
    if (argmin >= 0) {
        dc->cur[a] = opt[argmin];
        memcpy(s->cur_score, s->score + (ptrdiff_t)argmin * F, (size_t)F * sizeof(double));
    }
}

double mpc_decide(struct mpc_search *s, const double *rho_hat, const struct tracker *tr,
                  const struct tracker *truth, double t_s, const struct mpc_candidate *act, int A,
                  const struct mpc_future *fut, int F, struct mpc_act_plan *choice)
{
    const struct params *p = s->ro.p;
    const struct mpc_act_plan nobody = {MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE};
    const struct mpc_act_plan law = {MPC_ACT_LAW, p->v_kmh, INFINITY, MPC_ACT_LAW};
    if (A > MPC_MAX_ACTUATORS)
        A = MPC_MAX_ACTUATORS;
    if (F > s->cfg.futures)
        F = s->cfg.futures;
    for (int a = 0; a < A; a++)
        choice[a] = nobody;
    s->none_mean = s->law_mean = s->best_mean = NAN;
    s->law_applied = 0;
    s->decisions++;
    if (F < 1 || A < 1)
        return 0.0; /* nobody to command, or nothing to score on */
    struct decision dc = {rho_hat, tr, truth, t_s, act, A, fut, F, 0, {{0}}, {{0}}, 0, 0.0, false};
    for (int a = 0; a < A; a++)
        dc.cur[a] = nobody;
    run_batch(s, &dc, -1, NULL, 1, NULL); /* nobody commanded, per future */
    for (int f = 0; f < F; f++)
        s->none_score[f] = s->score[f];
    dc.best_mean = s->none_mean = mean_of(s->none_score, F);
    for (int a = 0; a < A; a++) {
        dc.best[a] = nobody;
        dc.cur[a] = law;
    }
    dc.arrivals_law = true;
    laws_turn(s, &dc);
    for (int a = 0, turns = 0; a < A && turns < s->cfg.max_actuators; a++)
        if (act[a].candidate) {
            actuator_turn(s, &dc, a);
            turns++;
        }
    for (int a = 0; a < A; a++)
        choice[a] = dc.best[a];
    s->best_mean = dc.best_mean;
    s->law_applied = dc.best_law;
    return s->none_mean - dc.best_mean;
}
