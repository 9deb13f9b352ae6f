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

#endif
