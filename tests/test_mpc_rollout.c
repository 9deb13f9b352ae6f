/*
 * test_mpc_rollout.c - the batched rollouts of the predictive controller
 * against values derived by hand (steady free flow, the kinematics of a
 * wave of docs/MODEL.md section 2, an actuator held at u) and against the
 * CTM plant itself (the same model, column by column).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "mpc_loop.h"
#include "testutil.h"

#include "control/controller.h"
#include "control/mpc_plan.h"
#include "control/mpc_rollout.h"
#include "core/draw.h"
#include "experiment/experiment.h"
#include "experiment/forecast.h"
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

/* Free flow q < V sigma, rho = q / V everywhere, inflow q: nothing moves off
 * the steady state, so over H the road holds q/V l vehicles: TTS = H q/V l,
 * and the vehicles left need sum_i rho L (l - x_i) / V = (q/V) l^2 / (2V)
 * (the midpoint sum of a linear function is exact). */
static void free_road_by_hand(void **state)
{
    (void)state;
    struct params p;
    const double q = 2500.0;
    quiet_params(&p, q);
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 4, 1), CAV_OK);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = q / p.v_kmh;
    mpc_rollouts_begin(&ro, 4, 0, rho, 0.0, NULL, 100.0);
    const int steps = 250;
    mpc_rollouts_run(&ro, steps, q);
    double H = steps * p.step_s / 3600.0, l = p.road_km;
    for (int r = 0; r < 4; r++) {
        assert_near(ro.tts[r], H * q / p.v_kmh * l, 1e-9);
        assert_near(ro.terminal[r], q / p.v_kmh * l * l / (2.0 * p.v_kmh), 1e-9);
        for (int i = 0; i < p.n_cells; i++)
            assert_near(mpc_rollouts_rho(&ro, r, i), q / p.v_kmh, 1e-9);
    }
    mpc_rollouts_close(&ro);
}

/* The CTM plant without CAVs and a rollout of the same start, inflow and
 * wave are the same model: the densities agree cell by cell after every
 * horizon, and the rollouts' TTS is the plant's. */
static void rollout_is_the_plant(void **state)
{
    (void)state;
    struct params p;
    quiet_params(&p, 3000.0);
    p.rho0_spread = 0.2; /* a non-uniform start */
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 5), CAV_OK);
    dr.n_cavs = 0;
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){90.0, 40.0, 112.0};
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 3, 1), CAV_OK);
    const int horizons[] = {20, 150, 400};
    for (int h = 0; h < 3; h++) {
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        mpc_rollouts_begin(&ro, 3, 0, dr.rho0, 0.0, NULL, 0.0);
        for (int r = 0; r < 3; r++)
            mpc_rollouts_add_wave(&ro, r, dr.wave[0].start_s, dr.wave[0].spill_s, dr.wave[0].rho_c);
        mpc_rollouts_run(&ro, horizons[h], p.q0_vehh);
        for (int s = 0; s < horizons[h]; s++)
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
        for (int r = 0; r < 3; r++) {
            for (int i = 0; i < p.n_cells; i++)
                assert_near(mpc_rollouts_rho(&ro, r, i), pc->road.rho[i], 1e-9);
            assert_near(ro.tts[r], pc->tts_veh_h, 1e-9);
        }
        pl.ops->destroy(pl.impl);
    }
    mpc_rollouts_close(&ro);
    draw_release(&dr);
}

/* A tracked wave handed to the rollouts (docs/MODEL.md section 2): its head
 * (the downstream-most cell above the jam threshold) stays within a cell of
 * z0 + lambda_d t, the jam (1.5 km, fed below q_d: it shortens at
 * s - lambda_d, s its tail shock) is still above the threshold for 0.8 km
 * behind it, and the cells 2..6 ahead of it discharge at rho_d. */
static void tracked_wave_moves_at_lambda(void **state)
{
    (void)state;
    struct params p;
    const double q = 2800.0, rho_c = 110.0, z0 = 4.55;
    quiet_params(&p, q);
    double rho[PARAMS_MAX_CELLS];
    int head0 = (int)(z0 / p.cell_km), tail0 = head0 - 15;
    double rho_d = params_rho_discharge(&p, rho_c), lambda = params_lambda_d(&p);
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = i >= tail0 && i < head0 ? rho_c : (i >= head0 ? rho_d : q / p.v_kmh);
    struct tracker tr;
    tracker_init(&tr);
    tr.n = 1;
    tr.w[0] = (struct tracked_wave){0, tail0, head0, z0, rho_c, rho_d, lambda, true};
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 2, 1), CAV_OK);
    double threshold = waves_jam_threshold(&p, rho_c);
    int checked = 0;
    for (int steps = 20; steps <= 80; steps += 20) {
        mpc_rollouts_begin(&ro, 2, 0, rho, 0.0, &tr, 0.0);
        mpc_rollouts_run(&ro, steps, q);
        double z = z0 + lambda * steps * p.step_s / 3600.0;
        for (int r = 0; r < 2; r++) {
            int head = -1;
            for (int i = p.n_cells - 1; i >= 0 && head < 0; i--)
                if (mpc_rollouts_rho(&ro, r, i) > threshold)
                    head = i;
            assert_true(abs(head - (int)floor(z / p.cell_km)) <= 1);
            for (int i = head - 8; i < head; i++)
                assert_true(mpc_rollouts_rho(&ro, r, i) > threshold);
            for (int i = head + 2; i <= head + 6; i++)
                assert_near(mpc_rollouts_rho(&ro, r, i), rho_d, 0.02 * rho_d);
            checked++;
        }
    }
    assert_int_equal(checked, 8);
    mpc_rollouts_close(&ro);
}

/* An actuator held at u on a free road drives at exactly u while held (it
 * is slower than the traffic: a bottleneck) and its rollout costs more than
 * the one beside it where nobody is held (free flow is the least TTS); the
 * one not held leaves the road at x = l, as on the plant. */
static void held_actuator_drives_at_u(void **state)
{
    (void)state;
    struct params p;
    const double q = 3200.0, u = 40.0, y0 = 1.0;
    quiet_params(&p, q);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = q / p.v_kmh;
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 2, 1), CAV_OK);
    const int steps = 50;
    mpc_rollouts_begin(&ro, 2, 1, rho, 0.0, NULL, 0.0);
    mpc_rollouts_hold(&ro, 0, 0, y0, u, 1e9);
    mpc_rollouts_hold(&ro, 1, 0, y0, p.v_kmh, 0.0);
    mpc_rollouts_run(&ro, steps, q);
    assert_near(ro.y_km[0], y0 + u * steps * p.step_s / 3600.0, 1e-9);
    /* the free one drove at V (0.1 km a step) until it reached x = l, within
       the step that took it there, and is gone from the road */
    assert_true(ro.y_km[1] >= p.road_km);
    assert_true(ro.y_km[1] < p.road_km + p.v_kmh * p.step_s / 3600.0 + 1e-9);
    assert_int_equal(ro.a_lo[1], 1);
    assert_int_equal(ro.a_lo[0], 0);
    double H = steps * p.step_s / 3600.0;
    assert_near(ro.tts[1], H * q / p.v_kmh * p.road_km, 1e-9);
    assert_true(ro.tts[0] + ro.terminal[0] > ro.tts[1] + ro.terminal[1] + 0.1);
    mpc_rollouts_close(&ro);
}

/* `cavsim forecast` on a free road (no wave, no CAV, rho = q/V, inflow q,
 * case full): the forecast is the plant's steady state at every lead, so
 * the RMSE is 0 and the predicted TTS over lead L is the plant's, L q/V l
 * per origin (L in whole steps: 1 min is 17 steps of 3.6 s). */
static void forecast_of_a_free_road(void **state)
{
    (void)state;
    struct params p;
    const double q = 2600.0;
    quiet_params(&p, q);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 2), CAV_OK);
    dr.n_cavs = 0;
    dr.n_waves = 0;
    struct forecast_result fr;
    assert_int_equal(experiment_forecast(&p, &dr, CASE_FULL, &plant_ctm_factory, 300.0, &fr, NULL),
                     CAV_OK);
    for (int l = 0; l < FORECAST_N_LEADS; l++) {
        const struct forecast_lead *fl = &fr.lead[l];
        assert_true(fl->origins >= 7); /* every 300 s while t + 20 min < 1 h */
        assert_near(sqrt(fl->sq_err / fl->cells), 0.0, 1e-9);
        double lead_h = (double)lround(forecast_leads_s[l] / p.step_s) * p.step_s / 3600.0;
        double expect = fl->origins * lead_h * q / p.v_kmh * p.road_km; /* whole steps */
        assert_near(fl->tts_pred_veh_h, expect, 1e-7);
        assert_near(fl->tts_plant_veh_h, expect, 1e-7);
    }
    draw_release(&dr);
}

/* An actuator that arrives behind a queue enters first in, first out (as
 * fleet.c): with 100 vehicles queued at t0 and a demand of 3000 veh/h, one
 * arriving 1 s after t0 has 100 + 3000/3600 vehicles before it; the entry
 * takes V sigma = 4000 veh/h (cell 0 empty enough), 4000 T / 3600 = 4 veh
 * a step, so it is on the road after ceil(100.83 / 4) = 26 steps, at x = 0,
 * and not before. */
static void arrival_waits_for_the_queue(void **state)
{
    (void)state;
    struct params p;
    const double q = 3000.0;
    quiet_params(&p, q);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = 10.0;
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 1, 1), CAV_OK);
    mpc_rollouts_begin(&ro, 1, 1, rho, 100.0, NULL, 0.0);
    const struct mpc_act_plan free_plan = {MPC_ACT_FREE, p.v_kmh, INFINITY, MPC_ACT_FREE};
    mpc_rollouts_arrive(&ro, 0, 0, 1.0, &free_plan);
    double per_step = p.v_kmh * p.sigma * p.step_s / 3600.0;
    int expect = (int)ceil((100.0 + q / 3600.0) / per_step);
    assert_int_equal(expect, 26);
    for (int k = 1; k <= expect; k++) {
        mpc_rollouts_run(&ro, 1, q);
        if (k < expect)
            assert_true(ro.enter_s[0] > -INFINITY);
    }
    assert_true(ro.enter_s[0] == -INFINITY);
    assert_near(ro.y_km[0], 0.0, 1e-12);
    mpc_rollouts_close(&ro);
}

/* The plant's one wave (spilling back from 0 s, its head entering at 60 s,
 * rho_c 112) tracked at t0 = 36 s as a jam at the road's end whose densest
 * cell so far is tracked_rho_c, and given to the rollout as a future wave
 * (spilling false: mpc_rollouts_add_wave, the oracle's) or as that jam still
 * spilling back (mpc_rollouts_spilling, mpc's): the rollout is the plant,
 * column by column, and so is its TTS. */
static void check_spilling_wave_is_the_plant(double tracked_rho_c, bool spilling)
{
    struct params p;
    quiet_params(&p, 3000.0);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 5), CAV_OK);
    dr.n_cavs = 0;
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){0.0, 60.0, 112.0};
    struct plant pl;
    assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
    const struct plant_ctm *pc = pl.impl;
    const int t0 = 10; /* 36 s: spilling, its jam in the last cells */
    for (int s = 0; s < t0; s++)
        assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
    struct tracker tr;
    tracker_init(&tr);
    tr.n = 1;
    tr.w[0] = (struct tracked_wave){0,
                                    p.n_cells - 2,
                                    p.n_cells,
                                    p.road_km,
                                    tracked_rho_c,
                                    params_rho_discharge(&p, tracked_rho_c),
                                    params_lambda_d(&p),
                                    true};
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 1, 1), CAV_OK);
    mpc_rollouts_begin(&ro, 1, 0, pc->road.rho, 0.0, &tr, t0 * p.step_s);
    if (spilling)
        mpc_rollouts_spilling(&ro, 0, 0, 60.0, 112.0);
    else
        mpc_rollouts_add_wave(&ro, 0, 0.0, 60.0, 112.0);
    const int steps = 200;
    mpc_rollouts_run(&ro, steps, p.q0_vehh);
    double tts0 = pc->tts_veh_h;
    for (int s = 0; s < steps; s++)
        assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
    for (int i = 0; i < p.n_cells; i++)
        assert_near(mpc_rollouts_rho(&ro, 0, i), pc->road.rho[i], 1e-9);
    assert_near(ro.tts[0], pc->tts_veh_h - tts0, 1e-9);
    pl.ops->destroy(pl.impl);
    mpc_rollouts_close(&ro);
    draw_release(&dr);
}

/* A tracked wave with its head at x = l while the same wave still spills
 * back (the tracker sees the jam growing in): the oracle adds that wave as
 * a future one, and the rollout keeps one of the two, so it is the plant
 * (the plant's wave alone) and not a second jam behind the first. */
static void spilling_wave_is_there_once(void **state)
{
    (void)state;
    check_spilling_wave_is_the_plant(112.0, false);
}

/* A tracked jam at the road's end, read at 95 veh/km, that mpc takes for a
 * wave still spilling back (its head entering at 60 s, rho_c 112): the
 * rollout is the plant's wave. */
static void spilling_tracked_wave_is_the_plant(void **state)
{
    (void)state;
    check_spilling_wave_is_the_plant(95.0, true);
}

/* The CTM plant under the paper's law (case full) on draw `run` of base
 * seed 777001 at gap G: every 10th step where a wave is tracked, no
 * vehicle queues at x = 0 (the rollouts start with an empty queue: the
 * observer has none) and the horizon fits in the hour, the rollout of
 * every actuator on the law from the estimate, with the oracle's future
 * (the draw's waves to come, its actuators arriving and its inflow blocks)
 * and the tracked waves at their true heads (gone where the oracle's watch
 * found them gone), gives the plant's TTS over the horizon to 0.1 veh h;
 * the number of steps checked. */
static int closed_loop_checked(double G, int run)
{
    struct params p;
    params_default(&p);
    controller_params_default(&p);
    p.gap_km = G;
    p.p_probe = 0.1;
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, draw_run_seed(777001, run)), CAV_OK);
    static struct mpc_loop_state S[1001]; /* an hour of 3.6 s steps, and the one after */
    int last = mpc_loop_record(&p, &dr, S, 1001);
    assert_true(last > 0);
    struct mpc_rollouts ro;
    assert_int_equal(mpc_rollouts_open(&ro, &p, 1, MPC_MAX_ACTUATORS), CAV_OK);
    const struct mpc_act_plan law = {MPC_ACT_LAW, 0.0, INFINITY, MPC_ACT_LAW};
    const int H = 250;
    int checked = 0;
    for (int t0 = 10; t0 + H <= last; t0 += 10) {
        const struct mpc_loop_state *q = &S[t0];
        if (q->tr.n == 0 || q->queue > 0.0)
            continue;
        double t_s = t0 * p.step_s;
        struct mpc_future fut;
        mpc_true_future(&p, &dr, t_s, H * p.step_s, &fut);
        struct tracker truth;
        mpc_true_waves(&p, &dr, t_s, &q->tr, q->gone, NULL, &truth);
        int A = q->n_act + fut.n_arr < MPC_MAX_ACTUATORS ? q->n_act + fut.n_arr : MPC_MAX_ACTUATORS;
        mpc_rollouts_begin(&ro, 1, A, q->rho, 0.0, &q->tr, t_s);
        mpc_rollouts_true_heads(&ro, &truth);
        for (int w = 0; w < fut.n; w++)
            mpc_rollouts_add_wave(&ro, 0, fut.w[w].start_s, fut.w[w].spill_s, fut.w[w].rho_c);
        mpc_rollouts_inflow(&ro, 0, &fut.inflow);
        for (int a = 0; a < q->n_act && a < A; a++)
            mpc_rollouts_plan(&ro, 0, a, q->y[a], q->v[a], &law);
        for (int j = 0; q->n_act + j < A; j++)
            mpc_rollouts_arrive(&ro, 0, q->n_act + j, fut.arr_s[j], &law);
        mpc_rollouts_run(&ro, H, p.q0_vehh);
        assert_near(ro.tts[0], S[t0 + H].tts - q->tts, 0.1);
        checked++;
    }
    mpc_rollouts_close(&ro);
    draw_release(&dr);
    return checked;
}

/* The rollouts' fidelity: the same model as the plant, the law inside it
 * reading what the tracker reads.  Four draws, each where one part of it
 * shows (the difference each made without it, measured once): at G 1.5 km
 * a wave the tracker sees while it still spills back (11 veh h); at G 0.5
 * km rho_c as the tracker reads it while a jam fills, and a wave gone on
 * the plant whose jam the tracker still sees (0.6); at G 2.5 km an
 * actuator arriving behind a queue (1.5) and two waves in one jam, which
 * the tracker takes for one (3.0).  What is left is the tracker's own
 * view, which a rollout does not run. */
static void rollout_is_the_closed_loop(void **state)
{
    (void)state;
    assert_true(closed_loop_checked(1.5, 1) >= 5);
    assert_true(closed_loop_checked(0.5, 5) >= 5);
    assert_true(closed_loop_checked(2.5, 3) >= 5);
    assert_true(closed_loop_checked(2.5, 11) >= 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(free_road_by_hand),
        cmocka_unit_test(rollout_is_the_plant),
        cmocka_unit_test(tracked_wave_moves_at_lambda),
        cmocka_unit_test(held_actuator_drives_at_u),
        cmocka_unit_test(forecast_of_a_free_road),
        cmocka_unit_test(arrival_waits_for_the_queue),
        cmocka_unit_test(spilling_wave_is_there_once),
        cmocka_unit_test(spilling_tracked_wave_is_the_plant),
        cmocka_unit_test(rollout_is_the_closed_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
