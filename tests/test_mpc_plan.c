/*
 * test_mpc_plan.c - the predictive controller's decision: the harm rule on
 * differences made by hand, the futures against the scenario's wave
 * process, and decisions whose best plan is known by hand (on a free road
 * free flow is the least TTS: nobody, whatever the plan family).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "testutil.h"

#include "control/controller.h"
#include "control/mpc_plan.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

static void quiet_params(struct params *p, double q)
{
    params_default(p);
    p->inflow_spread = 0.0;
    p->rho0_spread = 0.0;
    p->q0_vehh = q;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void config(struct mpc_config *c, int futures, enum mpc_harm_rule rule, double level)
{
    memset(c, 0, sizeof *c);
    c->period_s = 36.0;
    c->horizon_s = 600.0;
    c->futures = futures;
    c->harm_rule = rule;
    c->harm_level = level;
    c->n_hold = 3;
    c->hold_kmh[0] = 30.0, c->hold_kmh[1] = 50.0, c->hold_kmh[2] = 70.0;
    c->n_later = 2;
    c->later_s[0] = 120.0, c->later_s[1] = 300.0;
    c->max_actuators = 2;
}

/* d = (-1, -1, -1, +2): it wins on 3 of 4 futures, loses 2 on one.
 *   quantile 0.9: d_(ceil 3.6 = 4) = +2: refused; 0.75: d_(3) = -1: allowed;
 *   mean -0.25: allowed;
 *   cvar 0.75: the worst ceil(0.25 * 4) = 1: +2: refused; cvar 0.5: the
 *   worst 2: (-1 + 2) / 2 = 0.5: refused; all -1: allowed. */
static void harm_rule_by_hand(void **state)
{
    (void)state;
    const double d[4] = {-1.0, 2.0, -1.0, -1.0}, win[4] = {-1.0, -1.0, -1.0, -1.0};
    double scratch[4];
    assert_false(mpc_harm_ok(d, 4, MPC_HARM_QUANTILE, 0.9, scratch));
    assert_true(mpc_harm_ok(d, 4, MPC_HARM_QUANTILE, 0.75, scratch));
    assert_true(mpc_harm_ok(d, 4, MPC_HARM_MEAN, 0.9, scratch));
    assert_false(mpc_harm_ok(d, 4, MPC_HARM_CVAR, 0.75, scratch));
    assert_false(mpc_harm_ok(d, 4, MPC_HARM_CVAR, 0.5, scratch));
    assert_true(mpc_harm_ok(win, 4, MPC_HARM_CVAR, 0.75, scratch));
    const double tie[2] = {0.0, -1.0}; /* a plan equal to nobody on one future */
    assert_false(mpc_harm_ok(tie, 2, MPC_HARM_QUANTILE, 1.0, scratch));
    assert_true(mpc_harm_ok(tie, 2, MPC_HARM_QUANTILE, 0.5, scratch));
}

/* The futures follow the process: with the start window over (a = 1) or m
 * >= waves_max nothing more comes; otherwise every wave to come starts in
 * [t, wave_start_max_h], with rho_c and the spill-back in their ranges, at
 * most waves_max - m of them; the same seed gives the same futures. */
static void futures_follow_the_process(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3000.0);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937), *again = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, (unsigned long)mpc_plan_rng_seed(7));
    gsl_rng_set(again, (unsigned long)mpc_plan_rng_seed(7));
    double window = p.wave_start_max_h * 3600.0;
    struct mpc_future f, g;
    mpc_sample_future(rng, &p, window + 1.0, 0, 900.0, &f);
    assert_int_equal(f.n, 0);
    mpc_sample_future(rng, &p, 100.0, p.waves_max, 900.0, &f);
    assert_int_equal(f.n, 0);
    mpc_sample_future(again, &p, window + 1.0, 0, 900.0, &g); /* keep in step */
    mpc_sample_future(again, &p, 100.0, p.waves_max, 900.0, &g);
    int some = 0;
    for (int k = 0; k < 200; k++) {
        double t = 10.0 * k;
        mpc_sample_future(rng, &p, t, 1, 900.0, &f);
        mpc_sample_future(again, &p, t, 1, 900.0, &g);
        assert_true(f.n <= p.waves_max - 1);
        some += f.n;
        for (int w = 0; w < f.n; w++) {
            assert_true(f.w[w].start_s >= t && f.w[w].start_s <= window);
            assert_true(f.w[w].rho_c >= p.wave_rho_c_min && f.w[w].rho_c <= p.wave_rho_c_max);
            assert_true(f.w[w].spill_s >= p.wave_spill_min_s &&
                        f.w[w].spill_s <= p.wave_spill_max_s);
        }
        for (int j = 0; j < f.n_arr; j++)
            assert_true(f.arr_s[j] > t && f.arr_s[j] <= t + 900.0);
        /* the inflow: the draw's blocks over [t, t + 900], each in q0 [1 - s, 1 + s] */
        assert_near(f.inflow.block_s, p.inflow_block_s, 1e-12);
        assert_true(f.inflow.t0_s <= t && f.inflow.t0_s + f.inflow.block_s > t);
        assert_true(f.inflow.t0_s + f.inflow.n * f.inflow.block_s > t + 900.0 ||
                    f.inflow.t0_s + f.inflow.n * f.inflow.block_s >= p.duration_h * 3600.0);
        for (int b = 0; b < f.inflow.n; b++)
            assert_true(fabs(f.inflow.q_vehh[b] - p.q0_vehh) <= p.inflow_spread * p.q0_vehh);
        assert_int_equal(f.n, g.n);
        assert_int_equal(f.n_arr, g.n_arr);
    }
    assert_true(some > 0);
    gsl_rng_free(rng);
    gsl_rng_free(again);
}

/* The oracle's future of a draw with one wave: the wave while it has not
 * entered (start + spill > t), nothing after; its actuators arriving within
 * the horizon. */
static void oracle_future_of_one_wave(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3000.0);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 3), CAV_OK);
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){600.0, 40.0, 110.0};
    struct mpc_future f;
    mpc_true_future(&p, &dr, 100.0, 900.0, &f);
    assert_int_equal(f.n, 1);
    assert_near(f.w[0].start_s, 600.0, 1e-12);
    mpc_true_future(&p, &dr, 639.0, 900.0, &f); /* spilling: still to come */
    assert_int_equal(f.n, 1);
    mpc_true_future(&p, &dr, 640.0, 900.0, &f); /* entered: the tracker's now */
    assert_int_equal(f.n, 0);
    int expect = 0;
    for (int j = 0; j < dr.n_cavs; j++)
        expect += dr.cav[j].type == CAV_ACTUATOR && dr.cav[j].time_s > 640.0 &&
                  dr.cav[j].time_s <= 1540.0;
    assert_int_equal(f.n_arr, expect);
    assert_true(expect > 0);
    for (double s = 640.0; s <= 1540.0; s += 7.3) /* the draw's own inflow over the horizon */
        assert_double_equal(mpc_inflow_at(&f.inflow, s), draw_inflow(&dr, s), 0.0);
    draw_release(&dr);
}

/* The oracle's present of the waves: a wave that entered at step e (its
 * start + spill is 100.8 s = 28 steps of 3.6 s) has at step m its head at
 * l + (m - e) lambda_d T; a tracked wave 0.04 km behind that is moved to
 * it and given the draw's rho_c (and its rho_d), one more than
 * MPC_MATCH_KM away is left as tracked, and so is one when the draw's wave
 * has not entered yet. */
static void true_waves_at_the_kinematic_head(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3000.0);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 3), CAV_OK);
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){60.0, 40.8, 113.0};
    const int e = 28, m = 58;
    double z = p.road_km + (m - e) * params_lambda_d(&p) * p.step_s / 3600.0;
    struct tracker tr, out;
    tracker_init(&tr);
    tr.n = 2;
    tr.w[0] = (struct tracked_wave){
        4, 0, 0, z - 0.04, 104.0, params_rho_discharge(&p, 104.0), params_lambda_d(&p), true};
    tr.w[0].head_cell = (int)floor(tr.w[0].z_km / p.cell_km);
    tr.w[1] = tr.w[0];
    tr.w[1].z_km = z - MPC_MATCH_KM - 0.1;
    mpc_true_waves(&p, &dr, m * p.step_s, &tr, NULL, NULL, &out);
    assert_int_equal(out.n, 2);
    assert_near(out.w[0].z_km, z, 1e-9);
    assert_int_equal(out.w[0].head_cell, (int)floor(z / p.cell_km));
    assert_near(out.w[0].rho_c, 113.0, 1e-12);
    assert_near(out.w[0].rho_d, params_rho_discharge(&p, 113.0), 1e-12);
    assert_int_equal(out.w[0].id, 4);
    assert_near(out.w[1].z_km, tr.w[1].z_km, 1e-12);
    assert_near(out.w[1].rho_c, 104.0, 1e-12);
    mpc_true_waves(&p, &dr, (e - 1) * p.step_s, &tr, NULL, NULL, &out); /* not entered yet */
    assert_near(out.w[0].z_km, tr.w[0].z_km, 1e-12);
    draw_release(&dr);
}

/* A free road (rho = q/V, inflow q < V sigma, no wave tracked): every
 * vehicle already drives at V, so nobody is the least TTS of any plan and
 * every plan that holds someone loses on every future.  The decision is
 * nobody for each actuator, with no advantage, whatever the rule; with the
 * mean rule too, since a hold loses on average.  With beat_law it is the
 * law, which commands nobody here. */
static void free_road_decides_nobody(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 2800.0);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = p.q0_vehh / p.v_kmh;
    const enum mpc_harm_rule rules[3] = {MPC_HARM_QUANTILE, MPC_HARM_CVAR, MPC_HARM_MEAN};
    for (int c = 0; c < 3; c++) {
        struct mpc_config cfg;
        config(&cfg, 2, rules[c], 0.9);
        struct mpc_search s;
        assert_int_equal(mpc_search_open(&s, &p, &cfg), CAV_OK);
        struct mpc_future fut[2] = {{0}, {0}}; /* no wave in either */
        struct mpc_candidate act[2] = {{3.0, p.v_kmh, {40.0}, true}, {1.0, p.v_kmh, {35.0}, true}};
        struct mpc_act_plan choice[2];
        double gain = mpc_decide(&s, rho, NULL, NULL, 100.0, act, 2, fut, 2, choice);
        assert_near(gain, 0.0, 1e-12);
        for (int a = 0; a < 2; a++)
            assert_int_equal(choice[a].mode, MPC_ACT_FREE);
        assert_int_equal(choice[0].then, MPC_ACT_FREE);
        mpc_search_close(&s);
    }
    /* with beat_law the law stays (nobody does not beat it: it commands
       nobody here, a tie), and no hold beats it */
    struct mpc_config cfg;
    config(&cfg, 2, MPC_HARM_QUANTILE, 0.9);
    cfg.beat_law = true;
    struct mpc_search s;
    assert_int_equal(mpc_search_open(&s, &p, &cfg), CAV_OK);
    struct mpc_future fut[2] = {{0}, {0}};
    struct mpc_candidate act[2] = {{3.0, p.v_kmh, {40.0}, true}, {1.0, p.v_kmh, {35.0}, true}};
    struct mpc_act_plan choice[2];
    assert_near(mpc_decide(&s, rho, NULL, NULL, 100.0, act, 2, fut, 2, choice), 0.0, 1e-12);
    for (int a = 0; a < 2; a++)
        assert_int_equal(choice[a].mode, MPC_ACT_LAW);
    mpc_search_close(&s);
}

/* A plan that wins big on one constructed future and loses on another is
 * refused by the quantile rule: future 0 has no wave (any hold loses:
 * free flow is least; the law commands nobody: a tie, which is no win), so
 * max_f d_f >= 0 for every commanding plan and d_(ceil(0.9 * 2)) = d_(2)
 * is not below 0; nobody is applied whatever future 1 holds (a wave
 * entering at 160 s, rho_c 110, fed by 3200 veh/h > q_d = 3125: it grows,
 * and the law of the actuator at 1 km dissolves it, so that the mean rule
 * applies a plan that commands, worth more than 1 veh h on the mean). */
static void harm_rule_refuses_a_plan_that_loses_on_a_future(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3200.0);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = p.q0_vehh / p.v_kmh;
    struct mpc_config cfg;
    config(&cfg, 2, MPC_HARM_QUANTILE, 0.9);
    struct mpc_search s;
    assert_int_equal(mpc_search_open(&s, &p, &cfg), CAV_OK);
    struct mpc_future fut[2] = {{0}, {0}};
    fut[1].n = 1;
    fut[1].w[0] = (struct draw_wave){100.0, 60.0, 110.0};
    struct mpc_candidate act[1] = {{1.0, p.v_kmh, {40.0}, true}};
    struct mpc_act_plan choice[1];
    mpc_decide(&s, rho, NULL, NULL, 100.0, act, 1, fut, 2, choice);
    assert_int_equal(choice[0].mode, MPC_ACT_FREE);
    assert_int_equal(choice[0].then, MPC_ACT_FREE);
    mpc_search_close(&s);
    /* the refusal is the rule's: on the mean, the plan that commands wins */
    config(&cfg, 2, MPC_HARM_MEAN, 0.9);
    assert_int_equal(mpc_search_open(&s, &p, &cfg), CAV_OK);
    double gain = mpc_decide(&s, rho, NULL, NULL, 100.0, act, 1, fut, 2, choice);
    assert_true(gain > 1.0);
    assert_true(choice[0].mode != MPC_ACT_FREE || choice[0].then != MPC_ACT_FREE);
    mpc_search_close(&s);
}

/* The step at which rollout 0's actuator 0, on plan pl from y0, is first
 * commanded V (released), within `steps`; -1 if never. */
static int release_step(const struct params *p, const double *rho, const struct tracker *tr,
                        double y0, const struct mpc_act_plan *pl, int steps)
{
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, p, 1, 1), CAV_OK);
    mpc_rollouts_begin(&ro, 1, 1, rho, 0.0, tr, 0.0);
    mpc_rollouts_plan(&ro, 0, 0, y0, p->v_kmh, pl);
    int at = -1;
    for (int s = 0; s < steps && at < 0; s++) {
        mpc_rollouts_run(&ro, 1, p->q0_vehh);
        if (!(ro.u_kmh[0] < p->v_kmh))
            at = s;
    }
    mpc_rollouts_close(&ro);
    return at;
}

/*
 * The oracle on a draw with one wave finds the release time of docs/MODEL.md
 * section 2's kinematics.  The wave is inside: jam density rho_c = 110 on
 * [3.7, 4.0) km, its head z0 = 4.0 km moving at lambda_d = -33.3 km/h, fed
 * by q = 3200 veh/h at rho_in = 32 veh/km (above q_d = 3125: it grows).
 * Inside the jam the flow is q_c = W (P - rho_c) = 500 veh/h, so its tail
 * moves at s = (q - q_c) / (rho_in - rho_c) = -34.6 km/h.  One actuator at
 * y0 = 1 km is held at the law's speed u (eq. um, 46.3 km/h): ahead of it
 * only sigma - sigma_b = 19 veh/km pass, at V (1900 veh/h), a front moving
 * at V.  It reaches the tail at t1 = (3.7 - y0) / (V - s) = 72 s; the jam is
 * then 0.3 + (lambda_d - s) t1 = 0.326 km long, its tail moving at s' =
 * (1900 - q_c) / (19 - rho_c) = -15.4 km/h, so it shrinks at s' - lambda_d
 * = 17.9 km/h and is gone at t_gone = t1 + 0.326 / 17.9 h = 138 s.  A
 * release before t1 stops nothing from reaching the jam; holding after
 * t_gone only delays the vehicles behind the actuator.  So the release the
 * oracle applies, among the law (which releases once the wave is gone) and
 * the law's speed held for 36, 108, 180 or 252 s, falls in [t1, t_gone],
 * where only 108 s of the delays lies, and beats releasing now.
 */
static void oracle_finds_the_release_time(void **state)
{
    (void)state;
    struct params p;
    const double q = 3200.0, rho_c = 110.0, z0 = 4.0, y0 = 1.0, tail_km = 3.7;
    quiet_params(&p, q);
    double rho_in = q / p.v_kmh, rho_d = params_rho_discharge(&p, rho_c);
    double lambda = params_lambda_d(&p), q_c = p.w_kmh * (p.p_jam - rho_c);
    double passed = p.sigma - p.sigma_b, q_pass = p.v_kmh * passed;
    double s = (q - q_c) / (rho_in - rho_c), t1_h = (tail_km - y0) / (p.v_kmh - s);
    double len_km = (z0 - tail_km) + (lambda - s) * t1_h;
    double s2 = (q_pass - q_c) / (passed - rho_c);
    double t1 = 3600.0 * t1_h, t_gone = 3600.0 * (t1_h + len_km / (s2 - lambda));
    assert_near(t1, 72.2, 0.1);
    assert_near(t_gone, 137.6, 0.2);
    int head = (int)lround(z0 / p.cell_km), tail = (int)lround(tail_km / p.cell_km);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = i < tail ? rho_in : (i < head ? rho_c : rho_d);
    struct tracker tr;
    tracker_init(&tr);
    tr.n = 1;
    tr.w[0] = (struct tracked_wave){0, tail, head, z0, rho_c, rho_d, lambda, true};
    struct control_focus f = {z0, head, rho_d, lambda};
    int cell = (int)lround(y0 / p.cell_km);
    double u = controller_speed(&p, &f, controller_mean_density(&p, rho, cell, head));
    assert_near(u, 46.25, 0.01);
    struct draw dr; /* one wave, long inside; no actuator arriving */
    assert_int_equal(draw_make(&dr, &p, 9), CAV_OK);
    dr.n_cavs = 0;
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){-600.0, 15.0, rho_c};
    struct mpc_config cfg;
    config(&cfg, 1, MPC_HARM_QUANTILE, 0.9);
    cfg.n_hold = 0, cfg.n_later = 4, cfg.max_actuators = 1;
    for (int j = 0; j < 4; j++)
        cfg.later_s[j] = 36.0 + 72.0 * j;
    struct mpc_search se;
    assert_int_equal(mpc_search_open(&se, &p, &cfg), CAV_OK);
    struct mpc_future fut;
    mpc_true_future(&p, &dr, 0.0, cfg.horizon_s, &fut);
    assert_int_equal(fut.n, 0);
    struct mpc_candidate act[1] = {{y0, p.v_kmh, {u}, true}};
    struct mpc_act_plan choice[1];
    double gain = mpc_decide(&se, rho, &tr, NULL, 0.0, act, 1, &fut, 1, choice);
    assert_true(gain > 0.5); /* it beats releasing now, by far more than rounding */
    int at = release_step(&p, rho, &tr, y0, &choice[0], 200);
    double released_s = (at + 1) * p.step_s;
    assert_true(choice[0].mode == MPC_ACT_LAW ||
                (choice[0].mode == MPC_ACT_HOLD && choice[0].until_s == 108.0));
    assert_true(released_s >= t1 && released_s <= t_gone);
    mpc_search_close(&se);
    draw_release(&dr);
}

/* The law's commanded set at a step differs from the one before (actuators
 * beyond guard_entry_km commanded below V, by draw id). */
static bool commanded_set_changed(const struct params *p, const struct controller_input *in,
                                  const double *u, bool *was, int n_ids)
{
    bool changed = false;
    bool now[4096] = {false};
    assert_true(n_ids <= 4096);
    for (int k = 0; k < in->n; k++)
        if (in->cavs[k].type == CAV_ACTUATOR && in->cavs[k].y_km >= p->guard_entry_km)
            now[in->cavs[k].id] = u[k] < p->v_kmh;
    for (int j = 0; j < n_ids; j++) {
        changed = changed || now[j] != was[j];
        was[j] = now[j];
    }
    return changed;
}

/* How often mpc decides: every period_s, and when the law starts or stops
 * commanding an actuator (a wave found or lost), no more.  On a CTM hour
 * under the paper's law (case full, G 0.5 km), mpc is stepped beside it on
 * the same inputs, with the scenario's law only; each decision is either
 * periodic (at most one per period_s) or follows a change of the law's
 * commanded set since the last one, so their number is at most
 * steps T / period_s + 1 plus the number of steps where that set changed
 * (before, a decision came at every step the law commanded anyone). */
static void decisions_follow_the_period_and_the_law(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    controller_params_default(&p);
    p.gap_km = 0.5;
    p.p_probe = 0.1;
    const struct controller_ops *ops;
    int key;
    assert_true(controller_key_find("mpc_law1_u_min_kmh", &ops, &key));
    controller_key_set(&p, ops, key, 0.0); /* the scenario's law only */
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, draw_run_seed(777001, 5)), CAV_OK);
    void *paper = NULL, *mpc = NULL;
    assert_int_equal(controller_paper_ops.open(&controller_paper_ops, &p, NULL, &dr, &paper, &d),
                     CAV_OK);
    assert_int_equal(controller_mpc_ops.open(&controller_mpc_ops, &p,
                                             controller_block(&p, &controller_mpc_ops), &dr, &mpc,
                                             &d),
                     CAV_OK);
    struct experiment_session *s;
    assert_int_equal(experiment_session_open(&p, &dr, CASE_FULL, &plant_ctm_factory, NULL, &s, &d),
                     CAV_OK);
    static double u[4096], u_mpc[4096];
    static int focus[4096];
    static bool was[4096];
    int changes = 0, steps = 0;
    while (!experiment_session_done(s)) {
        const struct plant_view *v = experiment_session_view(s);
        assert_true(v->n_cavs <= 4096);
        struct controller_input in = {v->cavs,
                                      v->n_cavs,
                                      experiment_session_estimate(s),
                                      experiment_session_measured(s),
                                      experiment_session_tracker(s),
                                      experiment_session_step_index(s) * p.step_s,
                                      NULL};
        controller_paper_ops.step(paper, &in, u, focus);
        changes += commanded_set_changed(&p, &in, u, was, dr.n_cavs);
        controller_mpc_ops.step(mpc, &in, u_mpc, focus);
        assert_int_equal(experiment_session_step(s, &d), CAV_OK);
        steps++;
    }
    long decisions = mpc_controller_decisions(mpc);
    double period_s = 36.0;
    assert_true(decisions > 0);
    assert_true(decisions <= (long)(steps * p.step_s / period_s) + 1 + changes);
    experiment_session_close(s);
    controller_mpc_ops.close(mpc);
    controller_paper_ops.close(paper);
    draw_release(&dr);
}

/* With beat_law the paper's law is the plan mpc starts from: on the two
 * futures of the harm rule's test above (no wave; a wave the law of the
 * actuator at 1 km dissolves) the law beats nobody on one future of two
 * and ties on the other, and nobody does not beat it on both: the law is
 * applied.  Every other plan must beat the law on both, and none can on
 * the future without a wave, where the law commands nobody (a tie: no
 * win). */
static void beat_law_starts_from_the_law(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3200.0);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = p.q0_vehh / p.v_kmh;
    struct mpc_config cfg;
    config(&cfg, 2, MPC_HARM_QUANTILE, 0.9);
    cfg.beat_law = true;
    struct mpc_search s;
    assert_int_equal(mpc_search_open(&s, &p, &cfg), CAV_OK);
    struct mpc_future fut[2] = {{0}, {0}};
    fut[1].n = 1;
    fut[1].w[0] = (struct draw_wave){100.0, 60.0, 110.0};
    struct mpc_candidate act[1] = {{1.0, p.v_kmh, {40.0}, true}};
    struct mpc_act_plan choice[1];
    double gain = mpc_decide(&s, rho, NULL, NULL, 100.0, act, 1, fut, 2, choice);
    assert_true(gain > 1.0);
    assert_near(gain, s.none_mean - s.law_mean, 1e-12);
    assert_int_equal(choice[0].mode, MPC_ACT_LAW);
    assert_int_equal(s.law_applied, 0);
    mpc_search_close(&s);
}

/* A tracked jam at the road's end (z = l, tail 4 cells back, read at 90
 * veh/km) in the futures: rho_c from U[100, 120] (the reading is below the
 * range), the spill-back so far e = 0.4 km / |s| with s = (q0 - W (P -
 * rho_c)) / (q0 / V - rho_c): 44.5 s at rho_c = 100 (s = -32.4 km/h), 39.6
 * s at 120 (-36.4), so the head enters within 60 - 39.6 = 20.4 s; a wave
 * inside stays as tracked (NAN). */
static void tracked_jam_at_the_end_spills_back(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3200.0);
    struct tracker tr;
    tracker_init(&tr);
    tr.n = 2;
    tr.w[0] = (struct tracked_wave){3,
                                    p.n_cells - 4,
                                    p.n_cells,
                                    p.road_km,
                                    90.0,
                                    params_rho_discharge(&p, 90.0),
                                    params_lambda_d(&p),
                                    true};
    tr.w[1] = (struct tracked_wave){
        2, 20, 25, 2.55, 110.0, params_rho_discharge(&p, 110.0), params_lambda_d(&p), true};
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 5);
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < 500; k++) {
        struct mpc_future f;
        mpc_sample_tracked(rng, &p, &tr, 500.0, &f);
        assert_int_equal(f.n_tracked, 2);
        assert_true(f.tracked_rho_c[0] >= 100.0 && f.tracked_rho_c[0] <= 120.0);
        double rem = f.tracked_enter_s[0] - 500.0;
        assert_true(rem >= 0.0 && rem <= 20.5);
        lo = rem < lo ? rem : lo, hi = rem > hi ? rem : hi;
        assert_true(isnan(f.tracked_rho_c[1]) && isnan(f.tracked_enter_s[1]));
    }
    assert_true(lo < 2.0 && hi > 15.0); /* it spans the range */
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(harm_rule_by_hand),
        cmocka_unit_test(futures_follow_the_process),
        cmocka_unit_test(oracle_future_of_one_wave),
        cmocka_unit_test(true_waves_at_the_kinematic_head),
        cmocka_unit_test(tracked_jam_at_the_end_spills_back),
        cmocka_unit_test(oracle_finds_the_release_time),
        cmocka_unit_test(decisions_follow_the_period_and_the_law),
        cmocka_unit_test(free_road_decides_nobody),
        cmocka_unit_test(harm_rule_refuses_a_plan_that_loses_on_a_future),
        cmocka_unit_test(beat_law_starts_from_the_law),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
