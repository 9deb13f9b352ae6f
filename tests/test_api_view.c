/*
 * test_api_view.c - the calls of include/cavsim.h that the Python
 * environments stand on (src/api/cavsim_view.c): the state at the run's end
 * is the plant's at t = n_steps T (its TTS the result's), the actuators'
 * local view (INFINITY and NaN on the CTM, which has no vehicles), the
 * emissions (NaN on the CTM), the draw's CAVs; and the SUMO option
 * sumo-net-dir (a directory for the default network, the network still
 * following the road).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cavsim.h>

#include "testutil.h"
#include "plant/sumo_options.h"

/* 20 cells of 0.1 km, 100 steps of 3.6 s, every CAV an actuator. */
static const char scenario_text[] = "[scenario]\nname = viewtest\n"
                                    "[road]\nroad_km = 2\ncell_km = 0.1\nstep_s = 3.6\n"
                                    "duration_h = 0.1\n"
                                    "[waves]\nwaves_min = 1\nwaves_max = 1\n"
                                    "wave_start_max_h = 0.05\n"
                                    "[cavs]\np_probe = 0\np_actuator = 1\n"
                                    "[run]\nseed = 7\n";

static cavsim_sim *open_reset(void)
{
    char err[512];
    cavsim_sim *sim = NULL;
    if (cavsim_open(NULL, scenario_text, NULL, 0, &sim, err, sizeof err) != CAVSIM_OK)
        fail_msg("cavsim_open: %s", err);
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL), CAVSIM_OK);
    return sim;
}

static double result_tts(cavsim_sim *sim)
{
    double v = NAN;
    assert_int_equal(cavsim_finish(sim), CAVSIM_OK);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), &v), CAVSIM_OK);
    return v;
}

/* Before: the state after the last step was that of the step before (the
 * plant was not observed), so the TTS read there missed the last step. */
static void test_state_at_the_end_is_the_plant_at_the_end(void **state)
{
    (void)state;
    cavsim_sim *sim = open_reset();
    double before = 0.0;
    while (cavsim_done(sim) == 0) {
        before = cavsim_tts_veh_h(sim);
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    }
    assert_int_equal(cavsim_step_index(sim), 100);
    assert_near(cavsim_time_s(sim), 360.0, 1e-9);
    double at_end = cavsim_tts_veh_h(sim);
    assert_true(at_end > before); /* the last step counted: vehicles spent T there */
    assert_near(at_end, result_tts(sim), 1e-12 * at_end); /* what finish reads */
    cavsim_close(&sim);
}

static void test_gaps_and_emissions_on_the_ctm(void **state)
{
    (void)state;
    char err[512];
    cavsim_sim *sim = NULL;
    assert_int_equal(cavsim_open(NULL, scenario_text, NULL, 0, &sim, err, sizeof err), CAVSIM_OK);
    double gap[256], lead[256], fuel = 0.0, co2 = 0.0;
    assert_int_equal(cavsim_cav_gaps(sim, gap, lead, 256), CAVSIM_EMISUSE); /* no run */
    assert_int_equal(cavsim_set_local_view(sim, 1), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL), CAVSIM_OK);
    for (int k = 0; k < 30; k++)
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    int n = cavsim_cav_count(sim);
    assert_true(n > 0);
    assert_int_equal(cavsim_cav_gaps(sim, gap, lead, 256), n);
    for (int k = 0; k < n; k++) {
        assert_true(isinf(gap[k]) && gap[k] > 0); /* the CTM has no vehicle ahead to read */
        assert_true(isnan(lead[k]));
    }
    assert_int_equal(cavsim_cav_gaps(sim, NULL, NULL, 0), n); /* only the count */
    if (n > 1)
        assert_int_equal(cavsim_cav_gaps(sim, gap, lead, n - 1), CAVSIM_EINVAL);
    assert_int_equal(cavsim_cav_gaps(sim, gap, lead, -1), CAVSIM_EMISUSE);
    assert_int_equal(cavsim_emissions(sim, &fuel, &co2), CAVSIM_OK);
    assert_true(isnan(fuel) && isnan(co2)); /* no emission model */
    assert_int_equal(cavsim_emissions(sim, NULL, &co2), CAVSIM_EMISUSE);
    assert_int_equal(cavsim_cav_gaps(NULL, gap, lead, 256), CAVSIM_EMISUSE);
    assert_int_equal(cavsim_set_local_view(NULL, 1), CAVSIM_EMISUSE);
    cavsim_close(&sim);
}

static void test_draw_cavs_are_the_cavs_by_id(void **state)
{
    (void)state;
    cavsim_sim *sim = open_reset();
    int n = cavsim_draw_cavs(sim, NULL, NULL, 0);
    assert_true(n > 0 && n <= 4096);
    int *type = malloc((size_t)n * sizeof *type);
    double *time_s = malloc((size_t)n * sizeof *time_s);
    assert_int_equal(cavsim_draw_cavs(sim, type, time_s, n), n);
    assert_int_equal(cavsim_draw_cavs(sim, type, time_s, n - 1), CAVSIM_EINVAL);
    for (int k = 0; k < n; k++)
        assert_int_equal(type[k], 2); /* p_actuator = 1 */
    /* arrivals in time order after the CAVs on the road at t = 0 (time < 0) */
    for (int k = 1; k < n; k++)
        if (time_s[k - 1] >= 0.0)
            assert_true(time_s[k] >= time_s[k - 1]);
    int seen = 0;
    while (cavsim_done(sim) == 0) {
        int id[256], ty[256];
        int m = cavsim_cavs(sim, id, ty, NULL, NULL, NULL, NULL, NULL, 256);
        for (int k = 0; k < m; k++) {
            assert_true(id[k] >= 0 && id[k] < n);
            assert_int_equal(ty[k], type[id[k]]);
            /* on the road: it has arrived (free-flow arrival at or before now) */
            assert_true(time_s[id[k]] <= cavsim_time_s(sim) + 1e-9);
            seen++;
        }
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    }
    assert_true(seen > 0);
    free(type);
    free(time_s);
    cavsim_close(&sim);
}

static void test_sumo_net_dir(void **state)
{
    (void)state;
    struct sumo_options o;
    struct diag d;
    diag_clear(&d);
    sumo_options_default(&o);
    assert_string_equal(o.net_path, "build/sumo/freeway.net.xml");
    assert_int_equal(sumo_options_set(&o, "sumo-net-dir", "/opt/cavsim/share/cavsim/sumo", &d),
                     CAV_OK);
    assert_string_equal(o.net_path, "/opt/cavsim/share/cavsim/sumo/freeway.net.xml");
    assert_false(o.net_given); /* the network still follows road_km, built beside it */
    char vt[SUMO_PATH_MAX + 32];
    sumo_options_vtypes(&o, "paper", vt, sizeof vt);
    assert_string_equal(vt, "/opt/cavsim/share/cavsim/sumo/vtypes.add.xml");
    sumo_options_vtypes(&o, NULL, vt, sizeof vt); /* no scenario: the paper's */
    assert_string_equal(vt, "/opt/cavsim/share/cavsim/sumo/vtypes.add.xml");
    /* field.ini's drivers (sumo_drivers = field): their own file beside the network */
    sumo_options_vtypes(&o, "field", vt, sizeof vt);
    assert_string_equal(vt, "/opt/cavsim/share/cavsim/sumo/vtypes_field.add.xml");
    assert_int_equal(sumo_options_set(&o, "sumo-net", "/x/my.net.xml", &d), CAV_OK);
    assert_int_equal(sumo_options_set(&o, "sumo-net-dir", "/y", &d), CAV_OK);
    assert_string_equal(o.net_path, "/x/my.net.xml"); /* a named network wins */
    assert_int_not_equal(sumo_options_set(&o, "sumo-net-dir", "", &d), CAV_OK);
    /* --sumo-vtypes names the file whatever the scenario's drivers */
    assert_int_equal(sumo_options_set(&o, "sumo-vtypes", "/z/types.xml", &d), CAV_OK);
    sumo_options_vtypes(&o, "field", vt, sizeof vt);
    assert_string_equal(vt, "/z/types.xml");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_state_at_the_end_is_the_plant_at_the_end),
        cmocka_unit_test(test_gaps_and_emissions_on_the_ctm),
        cmocka_unit_test(test_draw_cavs_are_the_cavs_by_id),
        cmocka_unit_test(test_sumo_net_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
