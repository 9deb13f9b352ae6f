/*
 * test_params.c - params_default(), params_check() and the derived
 * quantities, against values worked out by hand from the paper's Table II
 * and the defaults docs/MODEL.md gives for what the paper leaves open.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/params.h"

#define EPS 1e-12

static void defaults_check_and_derive(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    params_default(&p);
    assert_string_equal(p.name, "paper");
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_int_equal(p.n_cells, 50);   /* 5 km / 0.1 km */
    assert_int_equal(p.n_steps, 1000); /* 3600 s / 3.6 s */
    assert_true(p.seed == 1);
}

static void derived_quantities(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    /* V sigma = 100 * 40 */
    assert_double_equal(params_capacity(&p), 4000.0, EPS);
    /* (W/V)(P - (1-a)sigma - a rho_c) = 0.5 (120 - 30 - 27.5) */
    assert_double_equal(params_rho_discharge(&p, 110.0), 31.25, EPS);
    /* -V (1-a) sigma / (P - (1-a) sigma) = -100 * 30 / 90 */
    assert_double_equal(params_lambda_d(&p), -100.0 * 30.0 / 90.0, EPS);
    /* (W P - (V - u)(sigma - sigma_b)) / (u + W) = (6000 - 70*19) / 80 at sigma_b = 21 */
    assert_double_equal(params_rho_bottleneck(&p, 30.0), 58.375, EPS);
    p.sigma_b = 20.0; /* and (6000 - 70*20) / 80 at the first default 20 */
    assert_double_equal(params_rho_bottleneck(&p, 30.0), 57.5, EPS);
    /* at u = V the bottleneck is gone: W P / (V + W) = sigma */
    assert_double_equal(params_rho_bottleneck(&p, 100.0), 40.0, EPS);
    /* q0/V * l * t = 32 * 5 * 1 */
    assert_double_equal(params_tts_min(&p), 160.0, EPS);
}

/* params_check on defaults with one change must fail naming field. */
static void expect_bad(struct params *p, const char *field)
{
    struct diag d;
    diag_clear(&d);
    int n_cells = p->n_cells;
    assert_int_equal(params_check(p, &d), CAV_EINVAL);
    assert_string_equal(d.field, field);
    assert_true(d.reason[0] != '\0');
    assert_int_equal(p->n_cells, n_cells); /* derived fields untouched */
}

static void bad_values_name_their_key(void **state)
{
    (void)state;
    struct params p;
    struct diag d;

    params_default(&p);
    p.sigma = 130;
    expect_bad(&p, "sigma");
    params_default(&p);
    p.sigma = 130;
    params_check(&p, &d);
    assert_string_equal(d.reason, "sigma (130) must be below jam density p_jam (120)");

    params_default(&p);
    p.alpha = 1.5;
    expect_bad(&p, "alpha");
    params_default(&p);
    p.alpha = -0.1;
    expect_bad(&p, "alpha");

    params_default(&p);
    p.step_s = 4.0; /* 4 s at 100 km/h = 0.111 km > 0.1 km */
    expect_bad(&p, "step_s");
    params_default(&p);
    p.step_s = 4.0;
    params_check(&p, &d);
    assert_non_null(strstr(d.reason, "CFL"));

    params_default(&p);
    p.p_probe = 0.8; /* + 0.3 > 1 */
    expect_bad(&p, "p_probe");
    params_default(&p);
    p.p_probe = 0.7; /* + 0.3 = 1: allowed */
    assert_int_equal(params_check(&p, &d), CAV_OK);

    params_default(&p);
    p.cell_km = 0.3; /* 5 / 0.3 not whole */
    expect_bad(&p, "cell_km");
    params_default(&p);
    p.road_km = 200; /* 2000 cells */
    expect_bad(&p, "cell_km");
    params_default(&p);
    p.duration_h = 1.0005; /* 1000.5 steps */
    expect_bad(&p, "duration_h");

    params_default(&p);
    p.sigma_b = 40;
    expect_bad(&p, "sigma_b");
    params_default(&p);
    p.u_min_kmh = 120;
    expect_bad(&p, "u_min_kmh");
    params_default(&p);
    p.u_min_kmh = 0;
    expect_bad(&p, "u_min_kmh");
    params_default(&p);
    p.w_kmh = 0;
    expect_bad(&p, "w_kmh");
    params_default(&p);
    p.delta_km = -1;
    expect_bad(&p, "delta_km");
    params_default(&p);
    p.q0_vehh = 4000; /* = capacity */
    expect_bad(&p, "q0_vehh");
    params_default(&p);
    p.inflow_spread = 1;
    expect_bad(&p, "inflow_spread");
    params_default(&p);
    p.rho0_spread = -0.1;
    expect_bad(&p, "rho0_spread");
    params_default(&p);
    p.waves_min = 4; /* > waves_max 3 */
    expect_bad(&p, "waves_max");
    params_default(&p);
    p.waves_max = PARAMS_MAX_WAVES + 1;
    expect_bad(&p, "waves_max");
    params_default(&p);
    p.wave_start_max_h = 1.5;
    expect_bad(&p, "wave_start_max_h");
    params_default(&p);
    p.wave_rho_c_min = 40; /* = sigma */
    expect_bad(&p, "wave_rho_c_min");
    params_default(&p);
    p.wave_rho_c_max = 121;
    expect_bad(&p, "wave_rho_c_max");
    params_default(&p);
    p.wave_spill_max_s = 10;
    expect_bad(&p, "wave_spill_max_s");
    /* the SUMO plant's gate and drivers (field.ini): 0/1, a closed set of names */
    params_default(&p);
    assert_int_equal(p.sumo_gate, 1);
    assert_string_equal(p.sumo_drivers, "paper");
    p.sumo_gate = 0;
    snprintf(p.sumo_drivers, sizeof p.sumo_drivers, "%s", "field");
    assert_int_equal(params_check(&p, &d), CAV_OK);
    p.sumo_gate = 2;
    expect_bad(&p, "sumo_gate");
    params_default(&p);
    p.sumo_gate = -1;
    expect_bad(&p, "sumo_gate");
    params_default(&p);
    snprintf(p.sumo_drivers, sizeof p.sumo_drivers, "%s", "../x");
    expect_bad(&p, "sumo_drivers");
    params_default(&p);
    snprintf(p.sumo_drivers, sizeof p.sumo_drivers, "%s", "Field");
    expect_bad(&p, "sumo_drivers");
    params_default(&p);
    p.gap_km = 0;
    expect_bad(&p, "gap_km");
    params_default(&p);
    p.v_kmh = NAN;
    expect_bad(&p, "v_kmh");
    params_default(&p);
    p.name[0] = '\0';
    expect_bad(&p, "name");
}

/* The paper's road (5 km, V = 100 km/h, 1 h) expects 105 km / G CAVs a
 * run: G = 1.06e-4 km gives 990566 (under the cap of 1e6), 1.04e-4 km
 * 1009615 (over it), 1e-9 km 1.05e11 (the 24 GB of the report). */
static void cav_count_capped(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    params_default(&p);
    p.gap_km = 1.06e-4;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_true(fabs(params_expected_cavs(&p) - 105.0 / 1.06e-4) < 1e-3);
    p.gap_km = 1.04e-4;
    expect_bad(&p, "gap_km");
    p.gap_km = 1e-9;
    diag_clear(&d);
    assert_int_equal(params_check(&p, &d), CAV_EINVAL);
    assert_non_null(strstr(d.reason, "1.05e+11 CAVs"));
    params_default(&p);
    p.duration_h = 20.0; /* (5 + 2000) km / 0.5 km = 4010 CAVs: a long run is no reason */
    assert_int_equal(params_check(&p, &d), CAV_OK);
}

static void short_scenario_sizes(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    params_default(&p);
    p.road_km = 2;
    p.duration_h = 0.2;
    p.wave_start_max_h = 0.1;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_int_equal(p.n_cells, 20);
    assert_int_equal(p.n_steps, 200);
}

static void case_names(void **state)
{
    (void)state;
    const char *names[] = {"none", "predefined", "adaptive", "all", "full", "detectors"};
    assert_int_equal((int)(sizeof names / sizeof names[0]), CASE_COUNT);
    assert_int_equal(CASE_PAPER_COUNT, 5); /* Table I: the cases before detectors */
    for (int c = 0; c < CASE_COUNT; c++) {
        assert_string_equal(control_case_name((enum control_case)c), names[c]);
        assert_int_equal(control_case_parse(names[c]), c);
    }
    assert_int_equal(control_case_parse("None"), -1);
    assert_int_equal(control_case_parse(""), -1);
    assert_int_equal(control_case_parse(NULL), -1);
    assert_string_equal(control_case_name(CASE_COUNT), "?");
    char list[128] = "";
    for (int c = 0; c < CASE_COUNT; c++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", c ? ", " : "", names[c]);
    assert_string_equal(list, CONTROL_CASES_LIST); /* what messages and help say */
}

/* The measured controller model applies on the plant it was measured on:
 * model_plant = sumo keeps the table and the speed test on SUMO and drops
 * both on the CTM; "any" keeps them everywhere. */
static void model_applies_to_its_plant(void **state)
{
    (void)state;
    struct params p, q;
    struct diag d;
    params_default(&p);
    p.n_pass = p.n_pass_flows = 2;
    p.pass_u_kmh[0] = 10.0, p.pass_u_kmh[1] = 30.0;
    p.pass_vehh[0] = 1000.0, p.pass_vehh[1] = 600.0;
    p.jam_speed_kmh = 8.0;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    q = p;
    params_for_plant(&q, "ctm"); /* "any" */
    assert_int_equal(q.n_pass, 2);
    snprintf(p.model_plant, sizeof p.model_plant, "%s", "sumo");
    q = p;
    params_for_plant(&q, "sumo");
    assert_int_equal(q.n_pass, 2);
    assert_true(q.jam_speed_kmh == 8.0);
    q = p;
    params_for_plant(&q, "ctm");
    assert_int_equal(q.n_pass, 0);
    assert_int_equal(q.n_pass_flows, 0);
    assert_true(q.jam_speed_kmh == 0.0);
    /* and the CTM's own law again: (V - u)(sigma - sigma_b) = 70 * 19 at u = 30 */
    assert_double_equal(params_pass_flow(&q, 30.0), 1330.0, EPS);
    assert_double_equal(params_pass_flow(&p, 30.0), 600.0, EPS);
    snprintf(p.model_plant, sizeof p.model_plant, "%s", "vissim");
    assert_int_equal(params_check(&p, &d), CAV_EINVAL);
    assert_string_equal(d.field, "model_plant");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(model_applies_to_its_plant),
        cmocka_unit_test(defaults_check_and_derive),
        cmocka_unit_test(derived_quantities),
        cmocka_unit_test(bad_values_name_their_key),
        cmocka_unit_test(short_scenario_sizes),
        cmocka_unit_test(cav_count_capped),
        cmocka_unit_test(case_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
