/*
 * controller_mpc.c - the predictive controller "mpc" and its hindsight
 * bound "oracle" (docs/MODEL.md section 16; the decision: mpc_plan.h).
 *
 * Every step the paper's law runs as it would on its own ("paper", with
 * its guards and memory): its speeds are the LAW option of the plans and
 * what a LAW choice applies.  A decision is taken every period_s, and at
 * once when the law commands an actuator that was no candidate of the last
 * decision.  The candidates are the actuators beyond guard_entry_km that
 * the law commands or focuses on or that mpc holds, downstream first, at
 * most max_actuators.  Between decisions each actuator applies its choice:
 * LAW the law's speed of the step, HOLD its speed until its time is over
 * or the estimate ahead of it is a jam (as in the rollouts), NONE V; an
 * actuator that is no candidate drives at V.
 *
 * "mpc" scores on F futures sampled from the scenario's wave process with
 * its own generator (mpc_plan_rng_seed of the draw's seed), conditioned on
 * the waves it has seen (the tracked ids that are a wave of their own:
 * their head more than 0.5 km from every other tracked wave's); "oracle"
 * on one future, the draw's waves not yet entered.  Both start from the
 * observer's estimate and the tracked waves (the oracle knows the waves to
 * come, not the state), with the queue at x = 0 taken as empty and the
 * observer's inflow q0-bar.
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

struct mpc_state {
    const struct params *p;
    const struct draw *dr;
    bool oracle;
    void *law; /* the paper's law's state */
    struct mpc_search search;
    gsl_rng *rng;
    struct mpc_future *fut; /* [F] */
    double *u_law;          /* [n] the law's speeds of the step, by view index */
    int *focus_law;         /* [n] */
    int n_mem;
    double last_decision_s;
    bool decided;
    int waves_seen, last_id;
    double jam_rho;
    struct tracker true_tr; /* the oracle's: the tracked waves at the draw's heads */
    struct mpc_exec ex[];   /* [n_mem] by draw id */
};

static void mpc_close(void *state)
{
    struct mpc_state *st = state;
    if (!st)
        return;
    controller_paper_ops.close(st->law);
    mpc_search_close(&st->search);
    if (st->rng)
        gsl_rng_free(st->rng);
    free(st->fut);
    free(st->u_law);
    free(st->focus_law);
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
    int rc = controller_paper_ops.open(&controller_paper_ops, p, NULL, dr, &st->law, d);
    if (rc != CAV_OK) {
        free(st);
        return rc;
    }
    st->rng = gsl_rng_alloc(gsl_rng_mt19937);
    st->fut = malloc((size_t)cfg.futures * sizeof *st->fut);
    st->u_law = malloc((size_t)n * sizeof *st->u_law);
    st->focus_law = malloc((size_t)n * sizeof *st->focus_law);
    if (!st->rng || !st->fut || !st->u_law || !st->focus_law ||
        mpc_search_open(&st->search, p, &cfg) != CAV_OK) {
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
 * that the law commands or focuses on, or that mpc holds. */
static bool is_candidate(const struct mpc_state *st, const struct controller_input *in, int k)
{
    const struct plant_cav *c = &in->cavs[k];
    if (c->type != CAV_ACTUATOR || c->y_km < st->p->guard_entry_km)
        return false;
    return st->u_law[k] < st->p->v_kmh || st->focus_law[k] != CONTROLLER_NO_FOCUS ||
           st->ex[c->id].plan.mode == MPC_ACT_HOLD;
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
            (st->u_law[k] < st->p->v_kmh) != st->ex[c->id].law_cmd)
            return true;
    }
    return false;
}

/* One decision: futures, the search, the plans into st->ex. */
static void decide(struct mpc_state *st, const struct controller_input *in)
{
    const struct params *p = st->p;
    int idx[MPC_MAX_ACTUATORS], F = st->search.cfg.futures;
    bool cand[MPC_MAX_ACTUATORS];
    int A = actuators(st, in, idx, cand);
    struct mpc_candidate act[MPC_MAX_ACTUATORS];
    struct mpc_act_plan choice[MPC_MAX_ACTUATORS];
    for (int a = 0; a < A; a++) {
        const struct plant_cav *c = &in->cavs[idx[a]];
        act[a] = (struct mpc_candidate){c->y_km, c->v_kmh, st->u_law[idx[a]], cand[a]};
    }
    const struct tracker *truth = NULL;
    if (st->oracle) {
        mpc_true_future(p, st->dr, in->t_s, st->search.cfg.horizon_s, &st->fut[0]);
        mpc_true_waves(p, st->dr, in->t_s, in->tr, &st->true_tr);
        truth = &st->true_tr;
    } else {
        for (int f = 0; f < F && A > 0; f++)
            mpc_sample_future(st->rng, p, in->t_s, st->waves_seen, st->search.cfg.horizon_s,
                              &st->fut[f]);
    }
    mpc_decide(&st->search, in->rho_hat, in->tr, truth, in->t_s, act, A, st->fut, F, choice);
    for (int k = 0; k < in->n; k++)
        st->ex[in->cavs[k].id] =
            (struct mpc_exec){{MPC_ACT_FREE, p->v_kmh, INFINITY, MPC_ACT_FREE}, false, false};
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
        return st->u_law[k];
    return pl->mode == MPC_ACT_HOLD ? pl->u_kmh : p->v_kmh;
}

static int mpc_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    struct mpc_state *st = state;
    controller_paper_ops.step(st->law, in, st->u_law, st->focus_law);
    count_new_waves(st, in->tr);
    if (decision_due(st, in))
        decide(st, in);
    int commanded = 0;
    for (int k = 0; k < in->n; k++) {
        u_kmh[k] = applied_speed(st, in, k);
        bool below = u_kmh[k] < st->p->v_kmh;
        focus_wave[k] = below ? st->focus_law[k] : CONTROLLER_NO_FOCUS;
        commanded += below;
    }
    return commanded;
}

/* A hold speed must be below V (0: none). */
static int mpc_check(const struct controller_ops *self, const struct params *p, const void *block,
                     struct diag *d)
{
    (void)self;
    static const char *const hold_key[3] = {"mpc_hold1_kmh", "mpc_hold2_kmh", "mpc_hold3_kmh"};
    const struct mpc_params *q = block;
    for (int k = 0; k < 3; k++)
        if (!(q->hold_kmh[k] < p->v_kmh))
            return diag_set(d, CAV_EINVAL, NULL, 0, hold_key[k],
                            "%s (%g) must be below V (%g km/h; 0: no such hold)", hold_key[k],
                            q->hold_kmh[k], p->v_kmh);
    return CAV_OK;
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
