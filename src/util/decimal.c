/*
 * decimal.c - plain decimal numbers (see decimal.h): the syntax is checked
 * here, the value is strtod()'s.
 */
#include "util/decimal.h"

#include <ctype.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

/* Skip the digits at *p; true if there was at least one. */
static bool skip_digits(const char **p)
{
    const char *s = *p;
    while (isdigit((unsigned char)**p))
        (*p)++;
    return *p > s;
}

enum decimal_status decimal_parse(const char *text, double *out)
{
    const char *p = text;
    if (*p == '+' || *p == '-')
        p++;
    bool int_digits = skip_digits(&p);
    bool frac_digits = false;
    if (*p == '.') {
        p++;
        frac_digits = skip_digits(&p);
    }
    if (!int_digits && !frac_digits)
        return DECIMAL_NOT_NUMBER;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!skip_digits(&p))
            return DECIMAL_NOT_NUMBER;
    }
    if (*p != '\0')
        return DECIMAL_NOT_NUMBER;
    double v = strtod(text, NULL);
    if (!isfinite(v))
        return DECIMAL_NOT_FINITE;
    *out = v;
    return DECIMAL_OK;
}

void decimal_format_shortest(double v, char *buf, size_t size)
{
    snprintf(buf, size, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, size, "%.17g", v);
}
