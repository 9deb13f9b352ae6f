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

#include "testutil.h"

#include "control/mpc_rollout.h"
#include "core/draw.h"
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
 * the one beside it where nobody is held (free flow is the least TTS). */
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
    assert_near(ro.y_km[1], y0 + p.v_kmh * steps * p.step_s / 3600.0, 1e-9);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(free_road_by_hand),
        cmocka_unit_test(rollout_is_the_plant),
        cmocka_unit_test(tracked_wave_moves_at_lambda),
        cmocka_unit_test(held_actuator_drives_at_u),
        cmocka_unit_test(forecast_of_a_free_road),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
