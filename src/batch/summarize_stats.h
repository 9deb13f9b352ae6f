/*
 * summarize_stats.h - the statistics of `cavsim summarize` (summarize.h):
 * a bootstrap percentile interval of a median and the Wilcoxon signed-rank
 * test of paired differences.  Plain arrays in, numbers out; no I/O.
 *
 * The bootstrap: SUMMARIZE_BOOT_RESAMPLES resamples of the n values, each n
 * draws with replacement (gsl_rng_uniform_int of the caller's generator),
 * the median of each, and the 2.5 % and 97.5 % points of those medians, as
 * order statistics (the 50th smallest and the 50th largest of 2000), so a
 * constant sample gives [c, c] exactly.  The values are sorted first, so the
 * interval depends on the sample, not on the order of the rows in a file
 * (a sweep appends them as its jobs finish).  summarize reseeds the
 * generator with SUMMARIZE_BOOT_SEED before each interval, so that each
 * interval depends on its own sample only, not on which groups came before.
 *
 * Why 2000 resamples: the Monte Carlo error of an endpoint is that of a
 * 2.5 % quantile of 2000 draws, sqrt(0.025 * 0.975 / 2000) = 0.35 % in
 * probability, so the interval's nominal level is 95 % +- 0.7 % (Efron and
 * Tibshirani, An Introduction to the Bootstrap, 1993, ch. 13 and 19, ask
 * for 1000 or more for percentile intervals); at 100 draws per group it
 * costs about a millisecond per interval.
 *
 * The Wilcoxon signed-rank test (two-sided), as R's wilcox.test(x, y,
 * paired = TRUE) computes it: zero differences dropped, the absolute
 * differences ranked with mid-ranks for ties, V the sum of the ranks of the
 * positive ones.  With n <= SUMMARIZE_WILCOXON_EXACT_MAX non-zero
 * differences and neither ties nor zeros, the p-value is from the exact
 * distribution of V (every sign pattern equally likely); otherwise from the
 * normal approximation with the tie correction of the variance and a
 * continuity correction of 1/2 (R's correct = TRUE).
 */
#ifndef CAVSIM_SUMMARIZE_STATS_H
#define CAVSIM_SUMMARIZE_STATS_H

#include <gsl/gsl_rng.h>
#include <stdbool.h>
#include <stddef.h>

#define SUMMARIZE_BOOT_SEED 20240520UL /* gsl_rng_mt19937, reseeded per interval */
#define SUMMARIZE_BOOT_RESAMPLES 2000  /* resamples per interval */
#define SUMMARIZE_WILCOXON_EXACT_MAX 25

/* A median and its 95 % bootstrap interval over n values (all NaN: n = 0). */
struct stats_median {
    long n;
    double median, lo, hi;
};

/*
 * Sort v[0..n) in place and fill *s: the median and the bootstrap
 * percentile interval of SUMMARIZE_BOOT_RESAMPLES resamples drawn with rng
 * (the caller seeds it).  n = 0 gives NaN.  CAV_OK or CAV_ENOMEM.
 */
int stats_median_interval(double *v, size_t n, gsl_rng *rng, struct stats_median *s);

/* The signed-rank test of n paired differences d[]. */
struct stats_wilcoxon {
    long n;     /* non-zero differences (the test's n) */
    double v;   /* the sum of the ranks of the positive ones; NaN if n = 0 */
    double p;   /* two-sided p-value; NaN if n = 0 */
    bool exact; /* exact distribution (else the normal approximation) */
};

/* Fill *w from d[0..n) (not modified).  CAV_OK or CAV_ENOMEM. */
int stats_wilcoxon(const double *d, size_t n, struct stats_wilcoxon *w);

#endif
