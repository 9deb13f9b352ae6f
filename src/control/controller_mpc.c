/*
 * controller_mpc.c - the predictive controller "mpc" and its hindsight
 * bound "oracle" (docs/MODEL.md section 16; the decision: mpc_plan.h).
 *
 * Every step the paper's law runs as it would on its own ("paper", with
 * its guards and memory), once per setting of the law (mpc_plan.h): its
 * speeds are the LAW option of the plans and what a LAW choice applies, at
 * the setting of the plan applied.  A decision is taken every period_s,
 * and at once when the law at that setting starts or stops commanding an
 * actuator beyond guard_entry_km; none while no actuator is a candidate
 * (the law commands nobody: every actuator stays on it).  The candidates
 * are the actuators beyond guard_entry_km that the law at some setting
 * commands or focuses on or that mpc holds, downstream first, at most
 * max_actuators.  Between decisions each actuator applies its choice: LAW
 * the law's speed of the step, HOLD its speed until its time is over or
 * the estimate ahead of it is a jam (as in the rollouts), NONE V.
 *
 * "mpc" scores on F futures sampled from the scenario's wave and inflow
 * process with its own generator (mpc_plan_rng_seed of the draw's seed),
 * conditioned on the waves it has seen (the tracked ids that are a wave of
 * their own: their head more than 0.5 km from every other tracked wave's);
 * "oracle" on one future, the draw's waves not yet entered, its inflow
 * blocks and its actuators arriving.  Both start from the observer's
 * estimate and the tracked waves, the queue at x = 0 taken as empty; the
 * rollouts' waves are put where the plant has them: mpc follows each
 * tracked head on the CTM's lattice and watches its life (follow_heads),
 * the oracle takes the draw's heads and watches their life on the estimate
 * where it is measured (mpc_true_waves, mpc_draw_heads_step).
 */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "control/mpc_plan.h"
#include "core/ctm.h"
#include "plant/waves.h"

#define MPC_NEW_WAVE_KM 0.5

/* What mpc applies to one CAV between decisions (by draw id): its plan,
 * until_s absolute. */
struct mpc_exec {
    struct mpc_act_plan plan;
    bool candidate; /* a candidate of the last decision             */
    bool law_cmd;   /* the law commanded it at the last decision    */
};

/* A tracked wave's head as mpc follows it: on the lattice point k0 at step
 * step0, and on since; alive while the plant's rule says so. */
struct mpc_head {
    int id;
    long k0, step0;
    bool alive;
};

struct mpc_state {
    const struct params *p;
    const struct draw *dr;
    bool oracle;
    int n_laws;                        /* the settings of the law (mpc_plan.h) */
    struct params law_p[MPC_MAX_LAWS]; /* p with each setting              */
    void *law[MPC_MAX_LAWS];           /* the paper's law's state, per setting */
    double *u_law[MPC_MAX_LAWS];       /* [n] its speeds of the step, by view index */
    int *focus_law[MPC_MAX_LAWS];      /* [n] */
    int applied;                       /* the setting of the plan applied  */
    struct mpc_search search;
    gsl_rng *rng;
    struct mpc_future *fut; /* [F] */
    int n_mem;
    double last_decision_s;
    bool decided;
    int waves_seen, last_id;
    int n_heads; /* mpc: the heads it follows (follow_heads) */
    struct mpc_head heads[TRACKER_MAX];
    bool gone[PARAMS_MAX_WAVES]; /* oracle: the draw's waves gone on the plant */
    double jam_rho;
    struct tracker true_tr; /* the oracle's: the tracked waves at the draw's heads */
    struct mpc_exec ex[];   /* [n_mem] by draw id */
};

static void mpc_close(void *state)
{
    struct mpc_state *st = state;
    if (!st)
        return;
    for (int s = 0; s < MPC_MAX_LAWS; s++) {
        if (st->law[s])
            controller_paper_ops.close(st->law[s]);
        free(st->u_law[s]);
        free(st->focus_law[s]);
    }
    mpc_search_close(&st->search);
    if (st->rng)
        gsl_rng_free(st->rng);
    free(st->fut);
    free(st);
}

/* The block of mpc's keys (the oracle reads mpc's: the same search). */
struct mpc_params {
    double period_s, horizon_s;
    int futures, harm_rule;
    double harm_level;
    double hold_kmh[3];
    double later_s[2];
    int max_actuators;
    double law_u_min_kmh[MPC_MAX_LAWS - 1], law_sigma_b[MPC_MAX_LAWS - 1];
    int beat_law;
};

/* The decision's configuration from the block: a hold or a delay of 0 is
 * left out of the family. */
static void config_of(const struct mpc_params *q, bool oracle, struct mpc_config *c)
{
    memset(c, 0, sizeof *c);
    c->period_s = q->period_s;
    c->horizon_s = q->horizon_s;
    c->futures = oracle ? 1 : q->futures;
    c->harm_rule = (enum mpc_harm_rule)q->harm_rule;
    c->harm_level = q->harm_level;
    for (int k = 0; k < 3; k++)
        if (q->hold_kmh[k] > 0.0)
            c->hold_kmh[c->n_hold++] = q->hold_kmh[k];
    for (int k = 0; k < 2; k++)
        if (q->later_s[k] > 0.0)
            c->later_s[c->n_later++] = q->later_s[k];
    c->max_actuators = q->max_actuators;
    c->beat_law = q->beat_law != 0;
    c->laws[0] = (struct mpc_law){0.0, 0.0}; /* the scenario's */
    c->n_laws = 1;
    for (int k = 0; k < MPC_MAX_LAWS - 1; k++)
        if (q->law_u_min_kmh[k] > 0.0 || q->law_sigma_b[k] > 0.0)
            c->laws[c->n_laws++] = (struct mpc_law){q->law_u_min_kmh[k], q->law_sigma_b[k]};
}

/* The paper's law at each setting of cfg, opened on p with it; CAV_OK or
 * an error with d filled (what was opened is closed by mpc_close). */
static int open_laws(struct mpc_state *st, const struct params *p, const struct draw *dr,
                     const struct mpc_config *cfg, int n, struct diag *d)
{
    st->n_laws = cfg->n_laws;
    for (int s = 0; s < st->n_laws; s++) {
        mpc_law_params(p, &cfg->laws[s], &st->law_p[s]);
        int rc = controller_paper_ops.open(&controller_paper_ops, &st->law_p[s], NULL, dr,
                                           &st->law[s], d);
        if (rc != CAV_OK)
            return rc;
        st->u_law[s] = malloc((size_t)n * sizeof *st->u_law[s]);
        st->focus_law[s] = malloc((size_t)n * sizeof *st->focus_law[s]);
        if (!st->u_law[s] || !st->focus_law[s])
            return diag_set(d, CAV_ENOMEM, NULL, 0, "controller",
                            "out of memory for the controller");
    }
    return CAV_OK;
}

static int open_as(const struct params *p, const void *block, const struct draw *dr, bool oracle,
                   void **state, struct diag *d)
{
    if (!block)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': the parameters hold no block for mpc's keys",
                        oracle ? "oracle" : "mpc");
    int n = dr->n_cavs > 0 ? dr->n_cavs : 1;
    struct mpc_state *st = calloc(1, sizeof *st + (size_t)n * sizeof st->ex[0]);
    *state = NULL;
    if (!st)
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    st->p = p;
    st->dr = dr;
    st->oracle = oracle;
    st->n_mem = n;
    st->last_id = -1;
    st->jam_rho = waves_jam_threshold(p, p->wave_rho_c_min);
    struct mpc_config cfg;
    config_of(block, oracle, &cfg);
    int rc = open_laws(st, p, dr, &cfg, n, d);
    if (rc != CAV_OK) {
        mpc_close(st);
        return rc;
    }
    st->rng = gsl_rng_alloc(gsl_rng_mt19937);
    st->fut = malloc((size_t)cfg.futures * sizeof *st->fut);
    if (!st->rng || !st->fut || mpc_search_open(&st->search, p, &cfg) != CAV_OK) {
        mpc_close(st);
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    }
    gsl_rng_set(st->rng, (unsigned long)mpc_plan_rng_seed(dr->seed));
    for (int j = 0; j < n; j++)
        st->ex[j] =
            (struct mpc_exec){{MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE}, false, false};
    *state = st;
    return CAV_OK;
}

static int mpc_open(const struct controller_ops *self, const struct params *p, const void *block,
                    const struct draw *dr, void **state, struct diag *d)
{
    (void)self;
    return open_as(p, block, dr, false, state, d);
}

static int oracle_open(const struct controller_ops *self, const struct params *p, const void *block,
                       const struct draw *dr, void **state, struct diag *d)
{
    (void)self, (void)block; /* no keys of its own: mpc's */
    return open_as(p, controller_block(p, &controller_mpc_ops), dr, true, state, d);
}

/* The tracked waves first seen this step that are waves of their own. */
static void count_new_waves(struct mpc_state *st, const struct tracker *tr)
{
    int top = st->last_id;
    for (int w = 0; w < tr->n; w++) {
        if (tr->w[w].id <= st->last_id)
            continue;
        bool apart = true;
        for (int o = 0; o < tr->n; o++)
            if (o != w && fabs(tr->w[o].z_km - tr->w[w].z_km) <= MPC_NEW_WAVE_KM)
                apart = false;
        st->waves_seen += apart;
        top = tr->w[w].id > top ? tr->w[w].id : top;
    }
    st->last_id = top;
}

/* Whether view CAV k is a candidate: an actuator beyond guard_entry_km
 * that the law at some setting commands or focuses on, or that mpc holds. */
static bool is_candidate(const struct mpc_state *st, const struct controller_input *in, int k)
{
    const struct plant_cav *c = &in->cavs[k];
    if (c->type != CAV_ACTUATOR || c->y_km < st->p->guard_entry_km)
        return false;
    for (int s = 0; s < st->n_laws; s++)
        if (st->u_law[s][k] < st->p->v_kmh || st->focus_law[s][k] != CONTROLLER_NO_FOCUS)
            return true;
    return st->ex[c->id].plan.mode == MPC_ACT_HOLD;
}

/* The actuators of this step (view indices into idx[], downstream first,
 * at most MPC_MAX_ACTUATORS) and which are candidates (at most
 * max_actuators of them); their count. */
static int actuators(const struct mpc_state *st, const struct controller_input *in, int *idx,
                     bool *cand)
{
    int A = 0, n_cand = 0;
    for (int k = 0; k < in->n && A < MPC_MAX_ACTUATORS; k++) {
        if (in->cavs[k].type != CAV_ACTUATOR)
            continue;
        cand[A] = n_cand < st->search.cfg.max_actuators && is_candidate(st, in, k);
        n_cand += cand[A];
        idx[A++] = k;
    }
    return A;
}

/* Whether a decision is due: the period is over, or the law commands an
 * actuator beyond guard_entry_km it did not command at the last decision,
 * or no longer commands one it did (a wave found or lost: the tracker's
 * view changed). */
static bool decision_due(const struct mpc_state *st, const struct controller_input *in)
{
    if (!st->decided || in->t_s - st->last_decision_s >= st->search.cfg.period_s - 1e-9)
        return true;
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *c = &in->cavs[k];
        if (c->type == CAV_ACTUATOR && c->y_km >= st->p->guard_entry_km &&
            (st->u_law[st->applied][k] < st->p->v_kmh) != st->ex[c->id].law_cmd)
            return true;
    }
    return false;
}

/*
 * The heads mpc follows: a tracked wave's head, once its data head is
 * inside (z < l), is put on the nearest point of the CTM's lattice l + k
 * lambda_d T (the plant's waves enter at l and move lambda_d T a step,
 * waves.c) and moved a step at a time, again from the data when the two
 * part by more than a cell; it is alive until the plant's rule, applied
 * every step on the estimate, finds its jam gone.  The tracker's head can
 * lag a step behind, and its jam can outlive the wave by a few steps: the
 * rollouts' waves are the wave's own (docs/MODEL.md section 16).
 */
static long lattice_index(const struct params *p, double z)
{
    return lround((z - p->road_km) / (params_lambda_d(p) * p->step_s / 3600.0));
}

static double head_now(const struct params *p, const struct mpc_head *h, long step)
{
    return mpc_lattice_head(p, h->k0 + (step - h->step0));
}

static void follow_heads(struct mpc_state *st, const struct controller_input *in)
{
    const struct params *p = st->p;
    long step = lround(in->t_s / p->step_s);
    struct mpc_head nh[TRACKER_MAX];
    int n = 0;
    for (int w = 0; w < in->tr->n && n < TRACKER_MAX; w++) {
        const struct tracked_wave *tw = &in->tr->w[w];
        if (!(tw->z_km < p->road_km - 1e-9))
            continue;
        int old = -1;
        for (int k = 0; k < st->n_heads; k++)
            if (st->heads[k].id == tw->id)
                old = k;
        struct mpc_head h = {tw->id, lattice_index(p, tw->z_km), step, true};
        if (old >= 0 && fabs(head_now(p, &st->heads[old], step) - tw->z_km) <= p->cell_km)
            h = st->heads[old];
        if (h.alive)
            h.alive =
                mpc_wave_lives(p, in->rho_hat, in->measured, head_now(p, &h, step), tw->rho_c);
        nh[n++] = h;
    }
    /* only the n entries written above are copied */
    /* cppcheck-suppress uninitvar */
    memcpy(st->heads, nh, (size_t)n * sizeof nh[0]);
    st->n_heads = n;
}

/* in->tr with the heads mpc follows into out (z NAN: gone). */
static void followed_waves(const struct mpc_state *st, const struct controller_input *in,
                           struct tracker *out)
{
    const struct params *p = st->p;
    long step = lround(in->t_s / p->step_s);
    *out = *in->tr;
    for (int w = 0; w < out->n; w++)
        for (int k = 0; k < st->n_heads; k++)
            if (st->heads[k].id == out->w[w].id) {
                double z = st->heads[k].alive ? head_now(p, &st->heads[k], step) : NAN;
                out->w[w].z_km = z;
                out->w[w].head_cell = isnan(z) ? -1 : (int)floor(z / p->cell_km);
            }
}

/* Every step: the heads each controller follows. */
static void watch_heads(struct mpc_state *st, const struct controller_input *in)
{
    if (st->oracle)
        mpc_draw_heads_step(st->p, st->dr, in->t_s, in->rho_hat, in->measured, st->gone);
    else
        follow_heads(st, in);
}

/* No decision: every actuator on the law at its setting (it commands none). */
static void keep_law(struct mpc_state *st, const struct controller_input *in, const int *idx, int A)
{
    const struct params *p = st->p;
    for (int k = 0; k < in->n; k++)
        st->ex[in->cavs[k].id] = (struct mpc_exec){{MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE},
                                                   false,
                                                   st->u_law[st->applied][k] < p->v_kmh};
    for (int a = 0; a < A; a++)
        st->ex[in->cavs[idx[a]].id].plan =
            (struct mpc_act_plan){MPC_ACT_LAW, p->v_kmh, INFINITY, MPC_ACT_LAW};
    st->decided = true;
    st->last_decision_s = in->t_s;
}

/* One decision: futures, the search, the plans into st->ex. */
static void decide(struct mpc_state *st, const struct controller_input *in)
{
    const struct params *p = st->p;
    int idx[MPC_MAX_ACTUATORS], F = st->search.cfg.futures;
    bool cand[MPC_MAX_ACTUATORS];
    int A = actuators(st, in, idx, cand), n_cand = 0;
    for (int a = 0; a < A; a++)
        n_cand += cand[a];
    struct mpc_candidate act[MPC_MAX_ACTUATORS];
    struct mpc_act_plan choice[MPC_MAX_ACTUATORS];
    for (int a = 0; a < A; a++) {
        const struct plant_cav *c = &in->cavs[idx[a]];
        act[a] = (struct mpc_candidate){c->y_km, c->v_kmh, {0.0}, cand[a]};
        for (int s = 0; s < st->n_laws; s++)
            act[a].u_law_kmh[s] = st->u_law[s][idx[a]];
    }
    const struct tracker *truth = NULL;
    if (n_cand == 0) { /* the law commands nobody: nothing to choose until it does */
        keep_law(st, in, idx, A);
        return;
    }
    if (st->oracle) {
        mpc_true_future(p, st->dr, in->t_s, st->search.cfg.horizon_s, &st->fut[0]);
        mpc_true_waves(p, st->dr, in->t_s, in->tr, st->gone, in->measured, &st->true_tr);
        truth = &st->true_tr;
    } else {
        for (int f = 0; f < F; f++) {
            mpc_sample_future(st->rng, p, in->t_s, st->waves_seen, st->search.cfg.horizon_s,
                              &st->fut[f]);
            mpc_sample_tracked(st->rng, p, in->tr, in->t_s, &st->fut[f]);
        }
        followed_waves(st, in, &st->true_tr);
        truth = &st->true_tr;
    }
    mpc_decide(&st->search, in->rho_hat, in->tr, truth, in->t_s, act, A, st->fut, F, choice);
    st->applied = st->search.law_applied;
    for (int k = 0; k < in->n; k++) /* law_cmd: what decision_due compares with */
        st->ex[in->cavs[k].id] = (struct mpc_exec){{MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE},
                                                   false,
                                                   st->u_law[st->applied][k] < p->v_kmh};
    for (int a = 0; a < A; a++) {
        struct mpc_exec *e = &st->ex[in->cavs[idx[a]].id];
        e->plan = choice[a];
        e->plan.until_s += in->t_s;
        e->candidate = cand[a];
    }
    st->decided = true;
    st->last_decision_s = in->t_s;
}

/* The speed of view CAV k under its plan (as in the rollouts). */
static double applied_speed(struct mpc_state *st, const struct controller_input *in, int k)
{
    const struct params *p = st->p;
    const struct plant_cav *c = &in->cavs[k];
    if (c->type != CAV_ACTUATOR)
        return p->v_kmh;
    struct mpc_act_plan *pl = &st->ex[c->id].plan;
    if (pl->mode == MPC_ACT_HOLD) {
        int ahead = ctm_cell_of(p, c->y_km) + 1;
        if (ahead < p->n_cells && in->rho_hat[ahead] > st->jam_rho)
            pl->until_s = in->t_s;
    }
    if (in->t_s >= pl->until_s - 1e-9) {
        pl->mode = pl->then;
        pl->until_s = INFINITY;
    }
    if (pl->mode == MPC_ACT_LAW)
        return st->u_law[st->applied][k];
    return pl->mode == MPC_ACT_HOLD ? pl->u_kmh : p->v_kmh;
}

static int mpc_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    struct mpc_state *st = state;
    for (int s = 0; s < st->n_laws; s++)
        controller_paper_ops.step(st->law[s], in, st->u_law[s], st->focus_law[s]);
    count_new_waves(st, in->tr);
    watch_heads(st, in);
    if (decision_due(st, in))
        decide(st, in);
    int commanded = 0;
    for (int k = 0; k < in->n; k++) {
        u_kmh[k] = applied_speed(st, in, k);
        bool below = u_kmh[k] < st->p->v_kmh;
        focus_wave[k] = below ? st->focus_law[st->applied][k] : CONTROLLER_NO_FOCUS;
        commanded += below;
    }
    return commanded;
}

/* A hold speed must be below V (0: none); a setting of the law, a u_min in
 * (0, V] and a sigma_b in [0, sigma) (0: the scenario's). */
static int mpc_check(const struct controller_ops *self, const struct params *p, const void *block,
                     struct diag *d)
{
    (void)self;
    static const char *const hold_key[3] = {"mpc_hold1_kmh", "mpc_hold2_kmh", "mpc_hold3_kmh"};
    static const char *const umin_key[3] = {"mpc_law1_u_min_kmh", "mpc_law2_u_min_kmh",
                                            "mpc_law3_u_min_kmh"};
    static const char *const sb_key[3] = {"mpc_law1_sigma_b", "mpc_law2_sigma_b",
                                          "mpc_law3_sigma_b"};
    const struct mpc_params *q = block;
    for (int k = 0; k < 3; k++) {
        if (!(q->hold_kmh[k] < p->v_kmh))
            return diag_set(d, CAV_EINVAL, NULL, 0, hold_key[k],
                            "%s (%g) must be below V (%g km/h; 0: no such hold)", hold_key[k],
                            q->hold_kmh[k], p->v_kmh);
        if (!(q->law_u_min_kmh[k] <= p->v_kmh))
            return diag_set(d, CAV_EINVAL, NULL, 0, umin_key[k],
                            "%s (%g) must be at most V (%g km/h; 0: the scenario's u_min)",
                            umin_key[k], q->law_u_min_kmh[k], p->v_kmh);
        if (!(q->law_sigma_b[k] < p->sigma))
            return diag_set(d, CAV_EINVAL, NULL, 0, sb_key[k],
                            "%s (%g) must be below sigma (%g veh/km; 0: the scenario's sigma_b)",
                            sb_key[k], q->law_sigma_b[k], p->sigma);
    }
    return CAV_OK;
}

long mpc_controller_decisions(const void *state)
{
    const struct mpc_state *st = state;
    return st ? st->search.decisions : 0;
}

#define MPC_D(field) CONTROLLER_KEY_DOUBLE, offsetof(struct mpc_params, field)
#define MPC_I(field) CONTROLLER_KEY_INT, offsetof(struct mpc_params, field)

/* docs/MODEL.md section 16 gives the reasons for the defaults */
static const struct controller_key mpc_keys[] = {
    {"period_s", "mpc_period_s", MPC_D(period_s), 36.0, 0, 3600, CONTROLLER_KEY_MIN_OPEN, "s",
     "mpc: time between decisions, s"},
    {"horizon_s", "mpc_horizon_s", MPC_D(horizon_s), 900.0, 0, 7200, CONTROLLER_KEY_MIN_OPEN, "s",
     "mpc: horizon of the rollouts, s"},
    {"futures", "mpc_futures", MPC_I(futures), 16, 1, MPC_MAX_FUTURES, 0, "",
     "mpc: futures sampled per decision"},
    {"harm_rule", "mpc_harm_rule", MPC_I(harm_rule), 0, 0, 2, 0, "",
     "mpc: harm rule, 0 quantile, 1 cvar, 2 mean"},
    {"harm_level", "mpc_harm_level", MPC_D(harm_level), 0.9, 0, 1, CONTROLLER_KEY_MIN_OPEN, "",
     "mpc: the harm rule's level"},
    {"hold1_kmh", "mpc_hold1_kmh", MPC_D(hold_kmh[0]), 30.0, 0, INFINITY, 0, "km/h",
     "mpc: hold speed 1, km/h (0: none)"},
    {"hold2_kmh", "mpc_hold2_kmh", MPC_D(hold_kmh[1]), 50.0, 0, INFINITY, 0, "km/h",
     "mpc: hold speed 2, km/h (0: none)"},
    {"hold3_kmh", "mpc_hold3_kmh", MPC_D(hold_kmh[2]), 70.0, 0, INFINITY, 0, "km/h",
     "mpc: hold speed 3, km/h (0: none)"},
    {"later1_s", "mpc_later1_s", MPC_D(later_s[0]), 120.0, 0, 3600, 0, "s",
     "mpc: delay 1 of later/wait, s (0: none)"},
    {"later2_s", "mpc_later2_s", MPC_D(later_s[1]), 300.0, 0, 3600, 0, "s",
     "mpc: delay 2 of later/wait, s (0: none)"},
    {"max_actuators", "mpc_max_actuators", MPC_I(max_actuators), 2, 1, 8, 0, "",
     "mpc: candidate actuators per decision"},
    {"beat_law", "mpc_beat_law", MPC_I(beat_law), 1, 0, 1, 0, "",
     "mpc: 1: a plan but the law must beat the law too, by the harm rule"},
    {"law1_u_min_kmh", "mpc_law1_u_min_kmh", MPC_D(law_u_min_kmh[0]), 20.0, 0, INFINITY, 0, "km/h",
     "mpc: the law's setting 1: its u_min, km/h (0: the scenario's)"},
    {"law1_sigma_b", "mpc_law1_sigma_b", MPC_D(law_sigma_b[0]), 0.0, 0, INFINITY, 0, "veh/km",
     "mpc: the law's setting 1: the sigma_b of its eq. (um) (0: the scenario's)"},
    {"law2_u_min_kmh", "mpc_law2_u_min_kmh", MPC_D(law_u_min_kmh[1]), 0.0, 0, INFINITY, 0, "km/h",
     "mpc: the law's setting 2: its u_min, km/h (0: the scenario's; both 0: none)"},
    {"law2_sigma_b", "mpc_law2_sigma_b", MPC_D(law_sigma_b[1]), 0.0, 0, INFINITY, 0, "veh/km",
     "mpc: the law's setting 2: the sigma_b of its eq. (um) (0: the scenario's)"},
    {"law3_u_min_kmh", "mpc_law3_u_min_kmh", MPC_D(law_u_min_kmh[2]), 0.0, 0, INFINITY, 0, "km/h",
     "mpc: the law's setting 3: its u_min, km/h (0: the scenario's; both 0: none)"},
    {"law3_sigma_b", "mpc_law3_sigma_b", MPC_D(law_sigma_b[2]), 0.0, 0, INFINITY, 0, "veh/km",
     "mpc: the law's setting 3: the sigma_b of its eq. (um) (0: the scenario's)"},
};

const struct controller_ops controller_mpc_ops = {
    .name = "mpc",
    .keys = mpc_keys,
    .n_keys = (int)(sizeof mpc_keys / sizeof mpc_keys[0]),
    .block_size = sizeof(struct mpc_params),
    .check = mpc_check,
    .open = mpc_open,
    .step = mpc_step,
    .close = mpc_close,
};

const struct controller_ops controller_oracle_ops = {
    .name = "oracle",
    .open = oracle_open,
    .step = mpc_step,
    .close = mpc_close,
};
