/*
 * test_stats_bootstrap.c - the bootstrap percentile interval of a median
 * (stats_median_interval, summarize_stats.h) against numbers made without
 * it, so that the interval's level is checked, not only its shape:
 *
 *   1. an independent percentile bootstrap (stats_replay.h): the same
 *      generator stream (mt19937 at SUMMARIZE_BOOT_SEED, n calls of
 *      gsl_rng_uniform_int(rng, n) per resample, indices into the sorted
 *      sample, as summarize_stats.h says), but each resample's median taken
 *      by sorting it, and the interval the 50th smallest and the 50th
 *      largest of the 2000 medians (2.5 % and 97.5 %); odd and even n;
 *   2. the exact bootstrap distribution of the median, a closed form that
 *      does not use the generator: for odd n the median of a resample is
 *      at most x_(k) (the k-th smallest) when at least (n + 1) / 2 of its n
 *      draws fall among the k smallest, so P(M* <= x_(k)) =
 *      P(Bin(n, k / n) >= (n + 1) / 2); the 2.5 % point is the x_(k) of
 *      the smallest k whose probability reaches 0.025;
 *   3. the sample median itself for even n (the mean of the middle two).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/summarize_stats.h"
#include "stats_replay.h"
#include "util/diag.h"

/* stats_median_interval on a copy of v[0..n), mt19937 at the summary's seed. */
static struct stats_median code_interval(const double *v, size_t n)
{
    double copy[REPLAY_MAX_N];
    memcpy(copy, v, n * sizeof *v);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    assert_non_null(r);
    gsl_rng_set(r, SUMMARIZE_BOOT_SEED);
    struct stats_median s;
    assert_int_equal(stats_median_interval(copy, n, r, &s), CAV_OK);
    gsl_rng_free(r);
    return s;
}

static const double odd_sample[] = {0.41, 0.38, 0.52, 0.29, 0.45, 0.61,
                                    0.33, 0.47, 0.40, 0.36, 0.58};
static const double even_sample[] = {12.5, 3.0,  7.25, 9.0, 1.5,   15.0, 4.75,
                                     6.0,  11.0, 2.25, 8.5, 13.75, 5.5,  10.0};

static void bootstrap_odd_n_matches_an_independent_bootstrap(void **state)
{
    (void)state;
    double lo, hi;
    replay_interval(odd_sample, 11, &lo, &hi);
    struct stats_median s = code_interval(odd_sample, 11);
    assert_double_equal(s.lo, lo, 0.0);
    assert_double_equal(s.hi, hi, 0.0);
    assert_double_equal(s.median, 0.41, 0.0); /* the 6th of the 11 sorted */
}

static void bootstrap_even_n_matches_an_independent_bootstrap(void **state)
{
    (void)state;
    double lo, hi;
    replay_interval(even_sample, 14, &lo, &hi);
    struct stats_median s = code_interval(even_sample, 14);
    assert_double_equal(s.lo, lo, 0.0);
    assert_double_equal(s.hi, hi, 0.0);
    /* sorted: 1.5 2.25 3 4.75 5.5 6 7.25 | 8.5 9 10 11 12.5 13.75 15: the
     * 7th and 8th, (7.25 + 8.5) / 2 */
    assert_double_equal(s.median, 7.875, 0.0);
    assert_true(s.lo < s.median && s.median < s.hi);
}

/* The sample median for even n, and for n = 2 and 4. */
static void median_of_even_n_is_the_mean_of_the_middle_two(void **state)
{
    (void)state;
    const double four[] = {4.0, 1.0, 3.0, 2.0};
    assert_double_equal(code_interval(four, 4).median, 2.5, 0.0);
    const double two[] = {10.0, 0.5};
    struct stats_median s = code_interval(two, 2);
    assert_double_equal(s.median, 5.25, 0.0);
    /* a resample of two has median 0.5, 5.25 or 10 with probability 1/4,
     * 1/2, 1/4: of 2000, about 500 at 0.5 and 500 at 10, so the 50th
     * smallest is 0.5 and the 50th largest 10 */
    assert_double_equal(s.lo, 0.5, 0.0);
    assert_double_equal(s.hi, 10.0, 0.0);
}

/* P(Bin(n, p) >= m) */
static double binomial_upper(int n, double p, int m)
{
    double sum = 0.0;
    for (int j = m; j <= n; j++) {
        double c = 1.0;
        for (int i = 1; i <= j; i++)
            c = c * (n - j + i) / i;
        sum += c * pow(p, j) * pow(1.0 - p, n - j);
    }
    return sum;
}

/*
 * 2. n = 17 distinct values x_(k) = k.  P(M* <= x_(k)) = P(Bin(17, k/17) >=
 * 9): k = 4: 0.0082, k = 5: 0.0356, k = 6: 0.1041.  So the exact 2.5 %
 * point is x_(5) and, by symmetry, the 97.5 % point x_(13).  Of 2000
 * resamples about 0.0082 * 2000 = 16 (sd 4) have a median <= x_(4) and 71
 * (sd 8.3) <= x_(5), so the 50th smallest is x_(5) unless the stream is
 * 2.5 sd off.  A 90 % interval (the 100th smallest) would be x_(6): 100 is
 * 3.5 sd above 71.
 */
static void bootstrap_matches_the_exact_bootstrap_distribution(void **state)
{
    (void)state;
    enum { N = 17 };
    double v[N];
    for (int i = 0; i < N; i++)
        v[i] = (double)((i * 7) % N + 1); /* 1..17, shuffled */
    double cdf[N + 1];
    for (int k = 1; k <= N; k++)
        cdf[k] = binomial_upper(N, (double)k / N, (N + 1) / 2);
    assert_near(cdf[4], 0.0082, 5e-5);
    assert_near(cdf[5], 0.0356, 5e-5);
    assert_near(cdf[6], 0.1041, 5e-5);
    int k_lo = 1;
    while (cdf[k_lo] < 0.025)
        k_lo++;
    assert_int_equal(k_lo, 5);
    struct stats_median s = code_interval(v, N);
    assert_double_equal(s.median, 9.0, 0.0);
    assert_double_equal(s.lo, (double)k_lo, 0.0);
    assert_double_equal(s.hi, (double)(N + 1 - k_lo), 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bootstrap_odd_n_matches_an_independent_bootstrap),
        cmocka_unit_test(bootstrap_even_n_matches_an_independent_bootstrap),
        cmocka_unit_test(median_of_even_n_is_the_mean_of_the_middle_two),
        cmocka_unit_test(bootstrap_matches_the_exact_bootstrap_distribution),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
