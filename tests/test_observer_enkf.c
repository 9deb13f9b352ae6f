/*
 * test_observer_enkf.c - the ensemble Kalman filter (observer_enkf.c)
 * against its definitions.
 *
 * - The Gaspari-Cohn function: 1 at 0, 5/24 at r = 1 from both of its
 *   pieces, 0 from r = 2 on.
 * - A noise-free, fully measured road (assumed report variance 0): after
 *   the analysis every member holds the truth in every cell, so the mean
 *   has zero error and the spread is zero, whatever the prior.
 * - A linear free-flow segment (T V = L, every density below sigma: the
 *   CTM shifts each cell one cell downstream per step) whose truth is
 *   drawn from the filter's own model (model error of sd q = 0.5 veh/km per
 *   cell and step, reports of every 5th cell with noise of sd r = 2): the error of the
 *   mean is as large as the filter's predicted spread says.  For a
 *   consistent filter E[err^2] = E[spread^2]; we accept a ratio of their
 *   root means within [0.75, 1.33] (the ensemble of 64 members estimates
 *   a variance with a relative sd of sqrt(2 / 63) = 18 % per cell), and
 *   at least 90 % of the errors within two spreads (95 % for a Gaussian).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdbool.h>

#include "core/ctm.h"
#include "estimation/observer_enkf.h"
#include "core/params.h"
#include "estimation/tracker.h"

static void setup(struct params *p)
{
    struct diag d;
    params_default(p);
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void gaspari_cohn_values(void **state)
{
    (void)state;
    assert_near(enkf_gaspari_cohn(0.0), 1.0, 1e-15);
    assert_near(enkf_gaspari_cohn(1.0), 5.0 / 24.0, 1e-12);
    assert_near(enkf_gaspari_cohn(1.0 + 1e-9), 5.0 / 24.0, 1e-8); /* continuous */
    assert_near(enkf_gaspari_cohn(2.0), 0.0, 1e-12);
    assert_true(enkf_gaspari_cohn(2.5) == 0.0);
    for (double r = 0.0; r < 2.0; r += 0.01) /* decreasing */
        assert_true(enkf_gaspari_cohn(r + 0.01) <= enkf_gaspari_cohn(r) + 1e-15);
}

/* Every cell reported exactly, every step, with the ensemble predicted
 * (and its model error added) in between: the mean is the truth. */
static void noise_free_full_measurement_has_zero_error(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.enkf_obs_sd = 0.0;
    p.enkf_obs_rel = 0.0;
    struct enkf kf;
    assert_int_equal(enkf_init(&kf, &p, 7), CAV_OK);
    struct tracker tr;
    tracker_init(&tr);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    double truth[50], mean[50], sd[50];
    for (int t = 0; t < 30; t++) {
        for (int i = 0; i < 50; i++)
            truth[i] = 120.0 * gsl_rng_uniform(r); /* any field in [0, P] */
        for (int i = 0; i < 50; i++)
            enkf_assimilate(&kf, i, truth[i], 1 + i % 3);
        enkf_mean(&kf, mean, sd);
        for (int i = 0; i < 50; i++) {
            if (fabs(mean[i] - truth[i]) > 1e-9 || sd[i] > 1e-9)
                fail_msg("step %d cell %d: mean %.12g, truth %.12g, sd %g", t, i, mean[i], truth[i],
                         sd[i]);
        }
        enkf_predict(&kf, &p, &tr, NULL, 0, t * p.step_s);
    }
    gsl_rng_free(r);
    enkf_release(&kf);
}

static void free_flow_mean_within_spread(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.inflow_spread = 0.0; /* the members' inflow is q0, as the truth's */
    p.q0_vehh = 2000.0;    /* 20 veh/km: the truth's walk (sd 0.5 sqrt(50) = 3.5) stays < sigma */
    p.enkf_members = 64;
    p.enkf_model_sd = 0.5;
    p.enkf_obs_sd = 2.0;
    const double q = 0.5, r = 2.0;
    struct enkf kf;
    assert_int_equal(enkf_init(&kf, &p, 11), CAV_OK);
    struct tracker tr;
    tracker_init(&tr);
    struct ctm_state truth;
    assert_int_equal(ctm_init(&truth, &p), CAV_OK);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 99);
    for (int i = 0; i < 50; i++)
        truth.rho[i] = p.q0_vehh / p.v_kmh * (0.8 + 0.4 * gsl_rng_uniform(g));
    double mean[50], sd[50];
    double sum_e2 = 0, sum_s2 = 0;
    long n = 0, within = 0;
    for (int t = 0; t < 400; t++) {
        for (int i = 2; i < 50; i += 5)
            enkf_assimilate(&kf, i, truth.rho[i] + r * gsl_ran_ugaussian(g), 1);
        enkf_mean(&kf, mean, sd);
        for (int i = 0; t >= 50 && i < 50; i++) {
            double e = mean[i] - truth.rho[i];
            assert_true(truth.rho[i] < p.sigma); /* free flow throughout */
            sum_e2 += e * e;
            sum_s2 += sd[i] * sd[i];
            within += fabs(e) <= 2.0 * sd[i];
            n++;
        }
        enkf_predict(&kf, &p, &tr, NULL, 0, t * p.step_s);
        ctm_reset_speeds(&truth, &p);
        ctm_step(&truth, &p, p.q0_vehh, p.v_kmh * p.sigma);
        for (int i = 0; i < 50; i++)
            truth.rho[i] += q * gsl_ran_ugaussian(g);
    }
    double ratio = sqrt(sum_e2 / sum_s2), share = (double)within / (double)n;
    if (ratio < 0.75 || ratio > 1.33)
        fail_msg("RMS error / RMS spread = %.3f, expected within [0.75, 1.33]", ratio);
    if (share < 0.90)
        fail_msg("%.1f %% of the errors within two spreads, expected >= 90 %%", 100.0 * share);
    print_message("free flow: RMS error / RMS spread %.3f, %.1f %% within 2 sd\n", ratio,
                  100.0 * share);
    gsl_rng_free(g);
    ctm_release(&truth);
    enkf_release(&kf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gaspari_cohn_values),
        cmocka_unit_test(noise_free_full_measurement_has_zero_error),
        cmocka_unit_test(free_flow_mean_within_spread),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
