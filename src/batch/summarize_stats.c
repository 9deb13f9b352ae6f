/*
 * summarize_stats.c - bootstrap intervals of medians and the Wilcoxon
 * signed-rank test (see summarize_stats.h), on GSL's sort, generator and
 * normal distribution.
 */
#include "batch/summarize_stats.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>

#include "util/diag.h"

/* The median of one resample of sorted[0..n): counts[i] the times value i
 * was drawn (counts[0..n) zeroed by the caller); the values in order are
 * sorted[] repeated counts[] times, so the middle is found by walking them. */
static double resample_median(const double *sorted, size_t n, size_t *counts, gsl_rng *rng)
{
    for (size_t i = 0; i < n; i++)
        counts[gsl_rng_uniform_int(rng, (unsigned long)n)]++;
    size_t lo_rank = (n - 1) / 2, hi_rank = n / 2, seen = 0;
    double lo = NAN;
    for (size_t i = 0; i < n; i++) {
        if (counts[i] == 0)
            continue;
        if (seen <= lo_rank && lo_rank < seen + counts[i])
            lo = sorted[i];
        if (seen <= hi_rank && hi_rank < seen + counts[i])
            return (lo + sorted[i]) / 2.0;
        seen += counts[i];
    }
    return lo; /* defensive: hi_rank < n is always reached */
}

int stats_median_interval(double *v, size_t n, gsl_rng *rng, struct stats_median *s)
{
    s->n = (long)n;
    s->median = s->lo = s->hi = NAN;
    if (n == 0)
        return CAV_OK;
    gsl_sort(v, 1, n);
    s->median = gsl_stats_median_from_sorted_data(v, 1, n);
    const size_t b = SUMMARIZE_BOOT_RESAMPLES;
    double *med = malloc(b * sizeof *med);
    size_t *counts = malloc(n * sizeof *counts);
    if (!med || !counts) {
        free(med);
        free(counts);
        return CAV_ENOMEM;
    }
    for (size_t k = 0; k < b; k++) {
        for (size_t i = 0; i < n; i++)
            counts[i] = 0;
        med[k] = resample_median(v, n, counts, rng);
    }
    gsl_sort(med, 1, b);
    size_t tail = b / 40; /* 2.5 %: the 50th of 2000 from either end */
    s->lo = med[tail - 1];
    s->hi = med[b - tail];
    free(med);
    free(counts);
    return CAV_OK;
}

/* A non-zero difference: its size and sign. */
struct signed_abs {
    double abs;
    bool positive;
};

static int abs_cmp(const void *a, const void *b)
{
    double x = ((const struct signed_abs *)a)->abs, y = ((const struct signed_abs *)b)->abs;
    return (x > y) - (x < y);
}

/* P(V <= v) and P(V >= v) for V the signed-rank statistic of n values
 * without ties (every one of the 2^n sign patterns equally likely; v an
 * integer), by counting the subsets of {1..n} of each rank sum.  The two-
 * sided p-value, as R's psignrank gives it.  CAV_OK or CAV_ENOMEM. */
static int exact_p(long n, double v, double *p)
{
    size_t max = (size_t)(n * (n + 1) / 2);
    double *count = calloc(max + 1, sizeof *count); /* <= 2^25: exact in a double */
    if (!count)
        return CAV_ENOMEM;
    count[0] = 1.0;
    for (long r = 1; r <= n; r++)
        for (size_t s = max; s >= (size_t)r; s--)
            count[s] += count[s - (size_t)r];
    double below = 0.0, above = 0.0, total = ldexp(1.0, (int)n);
    for (size_t s = 0; s <= max; s++) {
        if ((double)s <= v)
            below += count[s];
        if ((double)s >= v)
            above += count[s];
    }
    free(count);
    *p = fmin(1.0, 2.0 * fmin(below, above) / total);
    return CAV_OK;
}

/* Two-sided p of V for n values by the normal approximation, ties the sum
 * of t^3 - t over the groups of tied sizes (R's wilcox.test, correct = TRUE). */
static double normal_p(long n, double v, double ties)
{
    double nn = (double)n;
    double z = v - nn * (nn + 1.0) / 4.0;
    double sigma = sqrt(nn * (nn + 1.0) * (2.0 * nn + 1.0) / 24.0 - ties / 48.0);
    double correction = z > 0 ? 0.5 : z < 0 ? -0.5 : 0.0;
    z = (z - correction) / sigma;
    return 2.0 * fmin(gsl_cdf_ugaussian_P(z), gsl_cdf_ugaussian_Q(z));
}

int stats_wilcoxon(const double *d, size_t n, struct stats_wilcoxon *w)
{
    *w = (struct stats_wilcoxon){0, NAN, NAN, false};
    struct signed_abs *a = malloc((n > 0 ? n : 1) * sizeof *a);
    if (!a)
        return CAV_ENOMEM;
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (d[i] != 0.0)
            a[m++] = (struct signed_abs){fabs(d[i]), d[i] > 0.0};
    bool zeros = m < n;
    qsort(a, m, sizeof *a, abs_cmp);
    double v = 0.0, ties = 0.0;
    for (size_t i = 0, j; i < m; i = j) {
        for (j = i; j < m && a[j].abs == a[i].abs; j++)
            ;
        double t = (double)(j - i), rank = (double)(i + j + 1) / 2.0; /* mid-rank, 1-based */
        ties += t * t * t - t;
        for (size_t k = i; k < j; k++)
            v += a[k].positive ? rank : 0.0;
    }
    free(a);
    w->n = (long)m;
    if (m == 0)
        return CAV_OK;
    w->v = v;
    w->exact = m <= SUMMARIZE_WILCOXON_EXACT_MAX && ties == 0.0 && !zeros;
    if (!w->exact) {
        w->p = normal_p(w->n, v, ties);
        return CAV_OK;
    }
    return exact_p(w->n, v, &w->p);
}
