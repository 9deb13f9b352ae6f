/*
 * test_cli_measure.c - experiment_measure(), the measurement of one run
 * that the CLI's run and compare make (and the sweep's worker may):
 *  - with no references known, it runs case none and the draw without
 *    waves itself: its tts_unc and tts_free are those of experiment_run
 *    (case none) and experiment_free_tts on the same draw, bit for bit, and
 *    its ratios are the formulas on those numbers;
 *  - references given beforehand are used as they are and nothing is run
 *    for them (made-up references give the ratios of the made-up numbers);
 *  - case none is its own reference: delay ratio exactly 1.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "core/draw.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"
#include "core/params.h"

static void short_params(struct params *p)
{
    struct diag d;
    params_default(p);
    p->road_km = 2.0;
    p->duration_h = 0.2;
    p->waves_min = p->waves_max = 1;
    p->wave_start_max_h = 0.1;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void references_run_when_unknown(void **state)
{
    (void)state;
    struct params p;
    short_params(&p);
    struct draw dr;
    struct diag d;
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    struct run_result unc, ctl;
    double tts_free;
    assert_int_equal(experiment_run(&p, &dr, CASE_NONE, &plant_ctm_factory, NULL, &unc, &d),
                     CAV_OK);
    assert_int_equal(experiment_run(&p, &dr, CASE_FULL, &plant_ctm_factory, NULL, &ctl, &d),
                     CAV_OK);
    assert_int_equal(experiment_free_tts(&p, &dr, &plant_ctm_factory, &tts_free, &d), CAV_OK);

    struct experiment_refs refs = EXPERIMENT_REFS_UNKNOWN;
    struct experiment_measurement m;
    assert_int_equal(
        experiment_measure(&p, &dr, CASE_FULL, &plant_ctm_factory, NULL, &refs, &m, &d), CAV_OK);
    assert_true(refs.have_unc && refs.have_free);
    assert_true(m.res.tts_veh_h == ctl.tts_veh_h);
    assert_true(m.tts_unc_veh_h == unc.tts_veh_h);
    assert_true(m.tts_free_veh_h == tts_free);
    assert_true(m.delay_ratio ==
                (ctl.tts_veh_h - ctl.tts_min_veh_h) / (unc.tts_veh_h - unc.tts_min_veh_h));
    assert_true(m.removable_ratio == (ctl.tts_veh_h - tts_free) / (unc.tts_veh_h - tts_free));
    assert_true(isnan(m.fuel_ratio) && isnan(m.co2_ratio)); /* no fuel on the CTM */
    assert_true(m.delay_ratio > 0.0 && m.delay_ratio < 1.0);

    /* case none with the refs kept: its own reference, delay ratio 1 */
    assert_int_equal(
        experiment_measure(&p, &dr, CASE_NONE, &plant_ctm_factory, NULL, &refs, &m, &d), CAV_OK);
    assert_true(m.delay_ratio == 1.0 && m.removable_ratio == 1.0);
    draw_release(&dr);
}

static void given_references_are_used(void **state)
{
    (void)state;
    struct params p;
    short_params(&p);
    struct draw dr;
    struct diag d;
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    /* made up: no run of this draw gives them */
    struct experiment_refs refs = {true, 40.0, NAN, NAN, true, 15.0};
    struct experiment_measurement m;
    assert_int_equal(
        experiment_measure(&p, &dr, CASE_ADAPTIVE, &plant_ctm_factory, NULL, &refs, &m, &d),
        CAV_OK);
    assert_true(m.tts_unc_veh_h == 40.0 && m.tts_free_veh_h == 15.0);
    assert_true(m.delay_ratio ==
                (m.res.tts_veh_h - m.res.tts_min_veh_h) / (40.0 - m.res.tts_min_veh_h));
    assert_true(m.removable_ratio == (m.res.tts_veh_h - 15.0) / 25.0);
    assert_true(refs.tts_unc_veh_h == 40.0); /* left as given */
    draw_release(&dr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(references_run_when_unknown),
        cmocka_unit_test(given_references_are_used),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
