/*
 * stats_replay.h - an independent percentile bootstrap of the median, for
 * the tests that check summarize's intervals (test_stats_bootstrap.c,
 * test_summarize_columns.c) against numbers not made by
 * summarize_stats.c: the same generator stream as summarize_stats.h
 * documents (mt19937 seeded SUMMARIZE_BOOT_SEED, n calls of
 * gsl_rng_uniform_int(rng, n) per resample, indices into the sorted
 * sample), but each resample sorted and its median read off, the medians
 * sorted, and the interval the 50th smallest and 50th largest of 2000
 * (2.5 % and 97.5 %).  Include after <cmocka.h>.
 */
#ifndef CAVSIM_TEST_STATS_REPLAY_H
#define CAVSIM_TEST_STATS_REPLAY_H

#include <gsl/gsl_rng.h>
#include <stdlib.h>
#include <string.h>

#include "batch/summarize_stats.h"

#define REPLAY_MAX_N 64

static inline int replay_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The median of x[0..n) by sorting it (x is changed). */
static inline double replay_median(double *x, size_t n)
{
    qsort(x, n, sizeof *x, replay_cmp);
    return (x[(n - 1) / 2] + x[n / 2]) / 2.0;
}

/* The interval of the median of v[0..n) (n <= REPLAY_MAX_N, not changed). */
static inline void replay_interval(const double *v, size_t n, double *lo, double *hi)
{
    enum { B = SUMMARIZE_BOOT_RESAMPLES };
    double sorted[REPLAY_MAX_N], res[REPLAY_MAX_N];
    static double med[B];
    assert_true(n > 0 && n <= REPLAY_MAX_N);
    memcpy(sorted, v, n * sizeof *v);
    qsort(sorted, n, sizeof *sorted, replay_cmp);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    assert_non_null(r);
    gsl_rng_set(r, SUMMARIZE_BOOT_SEED);
    for (int k = 0; k < B; k++) {
        for (size_t i = 0; i < n; i++)
            res[i] = sorted[gsl_rng_uniform_int(r, (unsigned long)n)];
        med[k] = replay_median(res, n);
    }
    gsl_rng_free(r);
    qsort(med, B, sizeof *med, replay_cmp);
    assert_int_equal(B, 2000); /* 2.5 % of 2000 is 50: indices 49 and 1950 */
    *lo = med[49];
    *hi = med[B - 50];
}

#endif
