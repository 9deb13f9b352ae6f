/*
 * test_sumo_fuel.c - fuel and CO2 of SUMO runs (SUMO's HBEFA3 model for the
 * petrol passenger car of sumo_net/vtypes.add.xml).
 *
 * On one draw of 15 minutes with a wave, case none:
 *   - fuel and CO2 are positive, and CO2 / fuel is that of burning petrol:
 *     about 3.1 kg CO2 per kg (carbon share 0.85-0.87: 44/12 x 0.86), so
 *     within [3.0, 3.3];
 *   - without its wave (the same inflow, humans and CAVs) the draw burns
 *     less fuel: stop-and-go costs fuel as well as time;
 *   - that free-flowing run burns 30-100 g per vehicle-km, a petrol car's
 *     5-12 l/100 km at 0.745 kg/l with some margin (vehicle-km: its TTS on
 *     the segment times a speed of at most V, so the figure is a lower
 *     bound of g/km);
 *   - the traci backend gives the same fuel as libsumo, to the last digit;
 *   - the CTM, which has no emission model, gives NaN.
 * About 10 s.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "experiment/experiment.h"
#include "plant/plant_ctm.h"
#include "plant/plant_sumo.h"

static void setup(struct params *p, struct draw *dr)
{
    params_default(p);
    p->duration_h = 0.25;
    p->wave_start_max_h = 0.05; /* the wave enters early and crosses in the run */
    p->waves_min = p->waves_max = 1;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(draw_make(dr, p, draw_run_seed(p->seed, 2)), CAV_OK);
    assert_int_equal(dr->n_waves, 1);
}

static void sumo_factory(struct plant_factory *pf, enum sumo_backend b)
{
    struct sumo_options o;
    sumo_options_default(&o);
    o.backend = b;
    const char *build = getenv("BUILD");
    snprintf(o.net_path, sizeof o.net_path, "%s/sumo/freeway.net.xml",
             build && *build ? build : "build");
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(pf, &o, &d), CAV_OK);
}

static void run(const struct params *p, const struct draw *dr, const struct plant_factory *pf,
                struct run_result *res)
{
    struct diag d;
    diag_clear(&d);
    int rc = experiment_run(p, dr, CASE_NONE, pf, NULL, res, &d);
    if (rc != CAV_OK)
        fail_msg("run failed: %s", d.reason);
}

static void test_fuel_on_sumo(void **state)
{
    (void)state;
    struct params p;
    struct draw dr, free_dr;
    setup(&p, &dr);
    draw_without_waves(&dr, &free_dr);
    struct plant_factory pf;
    sumo_factory(&pf, SUMO_BACKEND_LIBSUMO);
    struct run_result wave, calm;
    run(&p, &dr, &pf, &wave);
    run(&p, &free_dr, &pf, &calm);
    plant_sumo_factory_release(&pf);

    printf("# wave: fuel %.2f kg, CO2 %.2f kg, TTS %.2f veh h; without it: fuel %.2f kg, "
           "TTS %.2f veh h\n",
           wave.fuel_kg, wave.co2_kg, wave.tts_veh_h, calm.fuel_kg, calm.tts_veh_h);
    assert_true(wave.fuel_kg > 0.0 && wave.co2_kg > 0.0);
    double ratio = wave.co2_kg / wave.fuel_kg;
    assert_true(ratio > 3.0 && ratio < 3.3);
    assert_true(wave.tts_veh_h > calm.tts_veh_h); /* the wave is there */
    assert_true(wave.fuel_kg > calm.fuel_kg);
    double g_per_km = calm.fuel_kg * 1000.0 / (calm.tts_veh_h * p.v_kmh);
    printf("# free flow: at least %.1f g of fuel per vehicle-km\n", g_per_km);
    assert_true(g_per_km > 30.0 && g_per_km < 100.0);
    assert_true(experiment_plain_ratio(wave.fuel_kg, calm.fuel_kg) > 1.0);

    struct plant_factory tf;
    sumo_factory(&tf, SUMO_BACKEND_TRACI);
    struct run_result wave_traci;
    run(&p, &dr, &tf, &wave_traci);
    plant_sumo_factory_release(&tf);
    assert_true(wave_traci.fuel_kg == wave.fuel_kg);
    assert_true(wave_traci.co2_kg == wave.co2_kg);
    draw_release(&dr);
}

static void test_ctm_has_no_fuel(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    setup(&p, &dr);
    struct run_result res;
    run(&p, &dr, &plant_ctm_factory, &res);
    assert_true(isnan(res.fuel_kg) && isnan(res.co2_kg));
    assert_true(isnan(experiment_plain_ratio(res.fuel_kg, res.fuel_kg)));
    assert_true(isnan(experiment_plain_ratio(1.0, 0.0)));
    assert_true(experiment_plain_ratio(3.0, 2.0) == 1.5);
    draw_release(&dr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fuel_on_sumo),
        cmocka_unit_test(test_ctm_has_no_fuel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
