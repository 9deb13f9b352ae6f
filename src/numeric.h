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
 * For the few loops the compiler vectorises: one build for AVX2 and one for
 * the baseline x86-64, picked when the program loads (GCC and clang on
 * x86-64; elsewhere nothing).  AVX2 without FMA: the same IEEE operations
 * in the same order, so the same results, on twice the cells at a time.
 * Not under AddressSanitizer (the clone resolver runs before it is set up).
 */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VECTOR_CLONES
#endif

#endif
