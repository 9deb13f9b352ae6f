/*
 * test_experiment_metrics.c - the numbers a run reports besides its TTS
 * (experiment.h), against values worked out by hand:
 *
 *   1. experiment_ratios: the delay ratio (TTS - TTS_min) / (TTS_unc -
 *      TTS_min), the removable ratio (TTS - TTS_free) / (TTS_unc -
 *      TTS_free), the fuel and CO2 ratios each over case none's own
 *      amount; case none's delay ratio 1;
 *   2. the RMSE of rho_hat: on a draw whose truth stays at 20 veh/km
 *      everywhere (rho0 = 20, inflow 2000 veh/h = 20 V) while the observer,
 *      measuring nothing in case none, keeps its prior q0 / V = 32 (inflow
 *      q0 = 3200 veh/h = 32 V), every cell is 12 off at every step: RMSE
 *      12 over the cells and steps;
 *   3. the messages: case full, every cell reports every step, 50 x 1000;
 *      case detectors, a detector every 0.5 km of the 5 km road (10), 10 x
 *      1000.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

static void paper(struct params *p)
{
    struct diag d;
    params_default(p);
    assert_int_equal(params_check(p, &d), CAV_OK);
}

/*
 * Case none's TTS 150 veh h (fuel 10 kg, CO2 30 kg), TTS_free 120; a run
 * of 130 veh h with TTS_min 100, 8 kg of fuel and 27 kg of CO2: delay
 * ratio 30 / 50 = 0.6, removable 10 / 30, fuel 0.8, CO2 0.9.
 */
static void ratios_by_hand(void **state)
{
    (void)state;
    const struct experiment_refs refs = {true, 150.0, 10.0, 30.0, true, 120.0};
    struct experiment_measurement m;
    memset(&m, 0, sizeof m);
    m.res.tts_veh_h = 130.0;
    m.res.tts_min_veh_h = 100.0;
    m.res.fuel_kg = 8.0;
    m.res.co2_kg = 27.0;
    experiment_ratios(CASE_ADAPTIVE, &refs, &m);
    assert_near(m.delay_ratio, 0.6, 1e-15);
    assert_near(m.removable_ratio, 1.0 / 3.0, 1e-15);
    assert_near(m.fuel_ratio, 0.8, 1e-15);
    assert_near(m.co2_ratio, 0.9, 1e-15);
    assert_double_equal(m.tts_unc_veh_h, 150.0, 0.0);
    assert_double_equal(m.tts_free_veh_h, 120.0, 0.0);
    m.res.tts_veh_h = 150.0;
    m.res.fuel_kg = 10.0;
    m.res.co2_kg = 30.0;
    experiment_ratios(CASE_NONE, &refs, &m);
    assert_double_equal(m.delay_ratio, 1.0, 0.0);
    assert_double_equal(m.removable_ratio, 1.0, 0.0);
    assert_double_equal(m.fuel_ratio, 1.0, 0.0);
    assert_double_equal(m.co2_ratio, 1.0, 0.0);
}

static struct run_result run(const struct params *p, const struct draw *dr, enum control_case c)
{
    struct run_result res;
    struct diag d;
    assert_int_equal(experiment_run(p, dr, c, &plant_ctm_factory, NULL, &res, &d), CAV_OK);
    return res;
}

static void rmse_by_hand(void **state)
{
    (void)state;
    struct params p;
    paper(&p);
    struct test_draw t;
    make_draw(&t, &p, 1, 20.0, 2000.0, NULL, NULL, 0);
    struct run_result res = run(&p, &t.dr, CASE_NONE);
    assert_near(res.rmse, 12.0, 1e-9);
    assert_true(res.messages == 0);
}

static void messages_by_hand(void **state)
{
    (void)state;
    struct params p;
    paper(&p);
    struct test_draw t;
    make_draw(&t, &p, 1, 20.0, 2000.0, NULL, NULL, 0);
    assert_true(run(&p, &t.dr, CASE_FULL).messages == 50LL * 1000LL);
    assert_true(run(&p, &t.dr, CASE_DETECTORS).messages == 10LL * 1000LL);
    /* every cell measured at every step: no error left */
    assert_near(run(&p, &t.dr, CASE_FULL).rmse, 0.0, 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ratios_by_hand),
        cmocka_unit_test(rmse_by_hand),
        cmocka_unit_test(messages_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
