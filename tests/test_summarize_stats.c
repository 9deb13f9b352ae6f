/*
 * test_summarize_stats.c - the statistics of `cavsim summarize`
 * (summarize_stats.h) on data with known answers: the Wilcoxon signed-rank
 * p-values of R's wilcox.test on the Hollander & Wolfe depression data
 * (R's ?wilcox.test), exact, and of a sample with zeros and ties by the
 * normal approximation worked out by hand; the bootstrap interval of a
 * median: the same twice for the same seed, containing the sample median,
 * [c, c] for a constant sample, and not depending on the order of the
 * values.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "batch/summarize_stats.h"
#include "util/diag.h"

/* Hollander & Wolfe (1973), p. 29: depression scale factor of nine
 * patients at the first (x) and second (y) visit after tranquilizer. */
static const double hw_x[] = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
static const double hw_y[] = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};

static void test_wilcoxon_hollander_wolfe_exact(void **state)
{
    (void)state;
    double d[9];
    for (int i = 0; i < 9; i++)
        d[i] = hw_x[i] - hw_y[i];
    struct stats_wilcoxon w;
    assert_int_equal(stats_wilcoxon(d, 9, &w), CAV_OK);
    /* R: wilcox.test(x, y, paired = TRUE, alternative = "greater"): V = 40,
     * p-value = 0.01953 (= 10/512: the sign patterns of rank sum >= 40 are
     * those whose negative ranks sum to <= 5, 10 of the 2^9); two-sided
     * twice that, 20/512 = 0.0390625 */
    assert_true(w.exact);
    assert_int_equal(w.n, 9);
    assert_true(w.v == 40.0);
    assert_true(fabs(w.p - 20.0 / 512.0) < 1e-15);
}

static void test_wilcoxon_sign_flip_gives_the_same_p(void **state)
{
    (void)state;
    double d[9];
    for (int i = 0; i < 9; i++)
        d[i] = hw_y[i] - hw_x[i];
    struct stats_wilcoxon w;
    assert_int_equal(stats_wilcoxon(d, 9, &w), CAV_OK);
    assert_true(w.v == 5.0); /* 45 - 40: the negative ranks 2 and 3 now positive */
    assert_true(fabs(w.p - 20.0 / 512.0) < 1e-15);
}

static void test_wilcoxon_zeros_and_ties_normal(void **state)
{
    (void)state;
    /* d = -1 2 2 0 3 -3 4 5: the zero dropped, n = 7; |d| 1 2 2 3 3 4 5 have
     * mid-ranks 1 2.5 2.5 4.5 4.5 6 7, the positive ones sum to V = 22.5;
     * E V = 7*8/4 = 14; Var V = 7*8*15/24 - ((2^3-2) + (2^3-2))/48 = 35 -
     * 0.25 = 34.75; z = (22.5 - 14 - 0.5)/sqrt(34.75) = 1.357102;
     * p = 2 (1 - Phi(1.357102)) = 0.174749 (R: wilcox.test(d) gives V = 22.5,
     * p-value = 0.1747 with the warnings about ties and zeroes) */
    const double d[] = {-1, 2, 2, 0, 3, -3, 4, 5};
    struct stats_wilcoxon w;
    assert_int_equal(stats_wilcoxon(d, 8, &w), CAV_OK);
    assert_false(w.exact);
    assert_int_equal(w.n, 7);
    assert_true(w.v == 22.5);
    assert_true(fabs(w.p - 0.1747487117505534) < 1e-12);
}

static void test_wilcoxon_all_zero_has_no_p(void **state)
{
    (void)state;
    const double d[] = {0, 0, 0};
    struct stats_wilcoxon w;
    assert_int_equal(stats_wilcoxon(d, 3, &w), CAV_OK);
    assert_int_equal(w.n, 0);
    assert_true(isnan(w.p));
}

static void test_wilcoxon_large_n_is_normal(void **state)
{
    (void)state;
    /* 26 positive differences 1..26, no ties: past the exact limit; V =
     * 26*27/2 = 351, E V = 175.5, Var V = 26*27*53/24 = 1550.25, sd 39.37321;
     * z = (351 - 175.5 - 0.5)/39.37321 = 4.444646, p = 2 (1 - Phi(z)) = 8.804e-6 */
    double d[26];
    for (int i = 0; i < 26; i++)
        d[i] = i + 1;
    struct stats_wilcoxon w;
    assert_int_equal(stats_wilcoxon(d, 26, &w), CAV_OK);
    assert_false(w.exact);
    assert_true(w.v == 351.0);
    double z = 175.0 / sqrt(1550.25);
    assert_true(fabs(z - 4.444646) < 1e-6);
    assert_true(fabs(w.p - erfc(z / sqrt(2.0))) < 1e-15);
    assert_true(w.p > 8.7e-6 && w.p < 8.9e-6);
}

/* The interval of the median of v[0..n) (copied) with a fresh seed. */
static struct stats_median interval_of(const double *v, size_t n)
{
    double copy[64];
    memcpy(copy, v, n * sizeof *v);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    assert_non_null(r);
    gsl_rng_set(r, SUMMARIZE_BOOT_SEED);
    struct stats_median s;
    assert_int_equal(stats_median_interval(copy, n, r, &s), CAV_OK);
    gsl_rng_free(r);
    return s;
}

static const double sample[] = {0.41, 0.38, 0.52, 0.29, 0.45, 0.61, 0.33, 0.47, 0.40, 0.36, 0.58};

static void test_bootstrap_is_deterministic_and_contains_the_median(void **state)
{
    (void)state;
    struct stats_median a = interval_of(sample, 11), b = interval_of(sample, 11);
    assert_true(a.lo == b.lo && a.hi == b.hi);
    assert_int_equal(a.n, 11);
    assert_true(a.median == 0.41); /* the 6th of the 11 sorted */
    assert_true(a.lo <= a.median && a.median <= a.hi);
    assert_true(a.lo < a.hi);
    /* a resample's median is one of the values (n odd) */
    bool lo_found = false, hi_found = false;
    for (int i = 0; i < 11; i++) {
        lo_found = lo_found || sample[i] == a.lo;
        hi_found = hi_found || sample[i] == a.hi;
    }
    assert_true(lo_found && hi_found);
    assert_true(a.lo >= 0.29 && a.hi <= 0.61);
}

static void test_bootstrap_does_not_depend_on_the_order(void **state)
{
    (void)state;
    double reversed[11];
    for (int i = 0; i < 11; i++)
        reversed[i] = sample[10 - i];
    struct stats_median a = interval_of(sample, 11), b = interval_of(reversed, 11);
    assert_true(a.lo == b.lo && a.hi == b.hi);
}

static void test_bootstrap_of_a_constant_sample_is_a_point(void **state)
{
    (void)state;
    const double c[] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
    struct stats_median s = interval_of(c, 7);
    assert_true(s.median == 0.3 && s.lo == 0.3 && s.hi == 0.3);
    struct stats_median one = interval_of(c, 1);
    assert_true(one.median == 0.3 && one.lo == 0.3 && one.hi == 0.3);
}

static void test_bootstrap_of_nothing_is_nan(void **state)
{
    (void)state;
    struct stats_median s = interval_of(sample, 0);
    assert_int_equal(s.n, 0);
    assert_true(isnan(s.median) && isnan(s.lo) && isnan(s.hi));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wilcoxon_hollander_wolfe_exact),
        cmocka_unit_test(test_wilcoxon_sign_flip_gives_the_same_p),
        cmocka_unit_test(test_wilcoxon_zeros_and_ties_normal),
        cmocka_unit_test(test_wilcoxon_all_zero_has_no_p),
        cmocka_unit_test(test_wilcoxon_large_n_is_normal),
        cmocka_unit_test(test_bootstrap_is_deterministic_and_contains_the_median),
        cmocka_unit_test(test_bootstrap_does_not_depend_on_the_order),
        cmocka_unit_test(test_bootstrap_of_a_constant_sample_is_a_point),
        cmocka_unit_test(test_bootstrap_of_nothing_is_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
