/*
 * numeric.h - min, max and floor that the compiler inlines.
 *
 * fmin, fmax and floor are library calls at the default x86-64 target (the
 * first two must honour NaN, floor has no instruction before SSE4.1), and
 * the cell loops call them several times per cell.  The model's numbers are
 * never NaN there, and these give the same results as the library for
 * every non-NaN argument (equal arguments return the second, as fmin/fmax
 * do on x86-64).
 */
#ifndef CAVSIM_NUMERIC_H
#define CAVSIM_NUMERIC_H

static inline double min_of(double a, double b)
{
    return a < b ? a : b;
}

static inline double max_of(double a, double b)
{
    return a > b ? a : b;
}

/* floor(x) as an int, for finite x inside the int range. */
static inline int floor_to_int(double x)
{
    int i = (int)x; /* truncation towards zero */
    return i - (x < (double)i);
}

/*
 * Sums in four interleaved partial sums, added at the end: a single running
 * sum is a chain of dependent additions (each waits for the last), and the
 * two sums of every step (vehicles on the road for the TTS, the estimate's
 * squared error for the RMSE) waited ~4 cycles a cell for it.  The result
 * differs from the left-to-right sum by rounding only; both feed outputs,
 * never the dynamics.
 */
static inline double sum_of(const double *x, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 3 < n; i += 4) {
        s0 += x[i];
        s1 += x[i + 1];
        s2 += x[i + 2];
        s3 += x[i + 3];
    }
    for (; i < n; i++)
        s0 += x[i];
    return (s0 + s1) + (s2 + s3);
}

static inline double sum_of_squared_differences(const double *x, const double *y, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 3 < n; i += 4) {
        double e0 = x[i] - y[i], e1 = x[i + 1] - y[i + 1];
        double e2 = x[i + 2] - y[i + 2], e3 = x[i + 3] - y[i + 3];
        s0 += e0 * e0;
        s1 += e1 * e1;
        s2 += e2 * e2;
        s3 += e3 * e3;
    }
    for (; i < n; i++)
        s0 += (x[i] - y[i]) * (x[i] - y[i]);
    return (s0 + s1) + (s2 + s3);
}

/*
 * For the few loops the compiler vectorises: one build for AVX2 and one for
 * the baseline x86-64, picked when the program loads (GCC and clang on
 * x86-64; elsewhere nothing).  AVX2 without FMA: the same IEEE operations
 * in the same order, so the same results, on twice the cells at a time.
 * Not under AddressSanitizer (the clone resolver runs before it is set up):
 * GCC says so with __SANITIZE_ADDRESS__, clang with __has_feature (the
 * fuzz targets; clang 14 leaves a cloned function unresolved there).
 */
#if defined(__SANITIZE_ADDRESS__)
#define CAVSIM_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CAVSIM_UNDER_ASAN 1
#endif
#endif
#if defined(__GNUC__) && defined(__x86_64__) && !defined(CAVSIM_UNDER_ASAN)
#define VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VECTOR_CLONES
#endif

#endif
