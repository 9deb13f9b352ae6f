/*
 * test_draw.c - the random draw: CAV arrival spacing and type shares match
 * their definitions, common random numbers across p_p, determinism; the
 * waves come from their own stream, so a draw without waves (removed, or
 * drawn with waves_min = waves_max = 0) has the same traffic and CAVs.
 * Tolerances are 4 standard errors of the estimate, computed from the
 * sample size; the seeds are fixed, so the tests are not flaky.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "core/draw.h"

static void long_params(struct params *p, double gap_km, double p_probe)
{
    params_default(p);
    p->duration_h = 20.0; /* many arrivals: V/G * 20 h */
    p->wave_start_max_h = 0.8;
    p->gap_km = gap_km;
    p->p_probe = p_probe;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void arrivals_have_mean_spacing_G(void **state)
{
    (void)state;
    const double gaps[] = {0.5, 1.0, 2.5};
    for (int g = 0; g < 3; g++) {
        struct params p;
        long_params(&p, gaps[g], 0.1);
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, 42), CAV_OK);
        double first = -1.0, last = 0.0;
        int n = 0;
        for (int j = 0; j < dr.n_cavs; j++) {
            if (dr.cav[j].time_s < 0.0)
                continue;
            if (first < 0.0)
                first = dr.cav[j].time_s;
            last = dr.cav[j].time_s;
            n++;
        }
        /* spacing in free flow: headway x V */
        double mean_km = (last - first) / 3600.0 * p.v_kmh / (n - 1);
        double tol = 4.0 * gaps[g] / sqrt((double)(n - 1)); /* exponential: sd = mean */
        assert_true(fabs(mean_km - gaps[g]) < tol);
        draw_release(&dr);
    }
}

static void initial_cavs_spaced_G_downstream_first(void **state)
{
    (void)state;
    struct params p;
    long_params(&p, 0.5, 0.1);
    int n = 0;
    double span = 0.0;
    for (uint64_t seed = 1; seed <= 200; seed++) {
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        double prev = p.road_km;
        for (int j = 0; j < dr.n_cavs && dr.cav[j].time_s < 0.0; j++) {
            assert_true(dr.cav[j].y0_km < prev && dr.cav[j].y0_km >= 0.0);
            prev = dr.cav[j].y0_km;
            n++;
        }
        span += p.road_km;
        draw_release(&dr);
    }
    /* a Poisson process of rate 1/G on the road: n / length -> 1/G */
    double density = n / span, expect = 1.0 / p.gap_km;
    assert_true(fabs(density - expect) < 4.0 * sqrt(expect / span));
}

static void type_shares_match_probabilities(void **state)
{
    (void)state;
    struct params p;
    long_params(&p, 0.5, 0.3);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    int count[3] = {0};
    for (int j = 0; j < dr.n_cavs; j++)
        count[dr.cav[j].type]++;
    double n = dr.n_cavs;
    double pa = p.p_actuator, pp = p.p_probe;
    assert_true(fabs(count[CAV_ACTUATOR] / n - pa) < 4.0 * sqrt(pa * (1 - pa) / n));
    assert_true(fabs(count[CAV_PROBE] / n - pp) < 4.0 * sqrt(pp * (1 - pp) / n));
    draw_release(&dr);
}

static void raising_pp_only_turns_inactive_into_probes(void **state)
{
    (void)state;
    struct params lo, hi;
    long_params(&lo, 1.0, 0.1);
    long_params(&hi, 1.0, 0.7);
    struct draw a, b;
    assert_int_equal(draw_make(&a, &lo, 3), CAV_OK);
    assert_int_equal(draw_make(&b, &hi, 3), CAV_OK);
    assert_int_equal(a.n_cavs, b.n_cavs);
    int changed = 0;
    for (int j = 0; j < a.n_cavs; j++) {
        assert_true(a.cav[j].time_s == b.cav[j].time_s);
        if (a.cav[j].type == b.cav[j].type)
            continue;
        assert_int_equal(a.cav[j].type, CAV_INACTIVE);
        assert_int_equal(b.cav[j].type, CAV_PROBE);
        changed++;
    }
    assert_true(changed > 0);
    /* the traffic itself does not depend on the CAV parameters */
    assert_memory_equal(a.rho0, b.rho0, (size_t)a.n_cells * sizeof *a.rho0);
    assert_int_equal(a.n_waves, b.n_waves);
    for (int k = 0; k < a.n_waves; k++)
        assert_true(a.wave[k].start_s == b.wave[k].start_s && a.wave[k].rho_c == b.wave[k].rho_c &&
                    a.wave[k].spill_s == b.wave[k].spill_s);
    draw_release(&a);
    draw_release(&b);
}

static void same_seed_same_draw_other_seed_differs(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct draw a, b, c;
    assert_int_equal(draw_make(&a, &p, 11), CAV_OK);
    assert_int_equal(draw_make(&b, &p, 11), CAV_OK);
    assert_int_equal(draw_make(&c, &p, 12), CAV_OK);
    assert_memory_equal(a.rho0, b.rho0, (size_t)a.n_cells * sizeof *a.rho0);
    assert_memory_equal(a.inflow_vehh, b.inflow_vehh, (size_t)a.n_blocks * sizeof(double));
    assert_int_equal(a.n_cavs, b.n_cavs);
    for (int j = 0; j < a.n_cavs; j++) { /* field by field: the struct has padding */
        assert_true(a.cav[j].time_s == b.cav[j].time_s && a.cav[j].y0_km == b.cav[j].y0_km);
        assert_int_equal(a.cav[j].type, b.cav[j].type);
    }
    assert_true(memcmp(a.rho0, c.rho0, (size_t)a.n_cells * sizeof *a.rho0) != 0);
    assert_true(draw_run_seed(1, 0) != draw_run_seed(1, 1));
    assert_true(draw_run_seed(1, 0) != draw_run_seed(2, 0));
    draw_release(&a);
    draw_release(&b);
    draw_release(&c);
}

static void inflow_density_and_waves_in_range(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    for (uint64_t seed = 1; seed <= 100; seed++) {
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        assert_int_equal(dr.n_blocks, 10); /* 1 h in 6 min blocks */
        for (int b = 0; b < dr.n_blocks; b++)
            assert_true(fabs(dr.inflow_vehh[b] / p.q0_vehh - 1.0) <= p.inflow_spread);
        for (int i = 0; i < dr.n_cells; i++)
            assert_true(fabs(dr.rho0[i] * p.v_kmh / p.q0_vehh - 1.0) <= p.rho0_spread);
        assert_true(dr.n_waves >= p.waves_min && dr.n_waves <= p.waves_max);
        for (int k = 0; k < dr.n_waves; k++) {
            assert_true(k == 0 || dr.wave[k - 1].start_s <= dr.wave[k].start_s);
            assert_true(dr.wave[k].rho_c >= p.wave_rho_c_min &&
                        dr.wave[k].rho_c <= p.wave_rho_c_max);
        }
        draw_release(&dr);
    }
}

/* Field by field (the structs have padding): a and b have the same
 * initial densities, inflow and CAVs. */
static void assert_same_traffic(const struct draw *a, const struct draw *b)
{
    assert_true(a->seed == b->seed);
    assert_int_equal(a->n_cells, b->n_cells);
    assert_memory_equal(a->rho0, b->rho0, (size_t)a->n_cells * sizeof *a->rho0);
    assert_int_equal(a->n_blocks, b->n_blocks);
    assert_true(a->block_s == b->block_s);
    assert_memory_equal(a->inflow_vehh, b->inflow_vehh, (size_t)a->n_blocks * sizeof(double));
    assert_int_equal(a->n_cavs, b->n_cavs);
    for (int j = 0; j < a->n_cavs; j++) {
        assert_true(a->cav[j].time_s == b->cav[j].time_s && a->cav[j].y0_km == b->cav[j].y0_km);
        assert_int_equal(a->cav[j].type, b->cav[j].type);
    }
}

static void without_waves_is_a_shallow_copy_with_no_wave(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct draw dr, out;
    assert_int_equal(draw_make(&dr, &p, 30), CAV_OK);
    int n_waves = dr.n_waves;
    double first_start = dr.wave[0].start_s;
    assert_true(n_waves >= p.waves_min && n_waves > 0);
    draw_without_waves(&dr, &out);
    assert_int_equal(out.n_waves, 0);
    /* shares the arrays (nothing allocated, nothing to release) */
    assert_ptr_equal(out.rho0, dr.rho0);
    assert_ptr_equal(out.inflow_vehh, dr.inflow_vehh);
    assert_ptr_equal(out.cav, dr.cav);
    assert_same_traffic(&dr, &out);
    /* the original keeps its waves */
    assert_int_equal(dr.n_waves, n_waves);
    assert_true(dr.wave[0].start_s == first_start);
    draw_release(&dr);
}

static void zero_waves_changes_nothing_else(void **state)
{
    (void)state;
    struct params p, p0;
    params_default(&p);
    p0 = p;
    p0.waves_min = p0.waves_max = 0;
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_int_equal(params_check(&p0, &d), CAV_OK);
    for (uint64_t seed = 1; seed <= 20; seed++) {
        struct draw a, b;
        assert_int_equal(draw_make(&a, &p, seed), CAV_OK);
        assert_int_equal(draw_make(&b, &p0, seed), CAV_OK);
        assert_true(a.n_waves >= 1);
        assert_int_equal(b.n_waves, 0);
        assert_same_traffic(&a, &b);
        draw_release(&a);
        draw_release(&b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(arrivals_have_mean_spacing_G),
        cmocka_unit_test(initial_cavs_spaced_G_downstream_first),
        cmocka_unit_test(type_shares_match_probabilities),
        cmocka_unit_test(raising_pp_only_turns_inactive_into_probes),
        cmocka_unit_test(same_seed_same_draw_other_seed_differs),
        cmocka_unit_test(inflow_density_and_waves_in_range),
        cmocka_unit_test(without_waves_is_a_shallow_copy_with_no_wave),
        cmocka_unit_test(zero_waves_changes_nothing_else),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
