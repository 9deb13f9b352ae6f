/*
 * decimal.h - the one parser of the numbers cavsim reads from files and the
 * command line (scenario keys, --set values, every CSV cell).
 *
 * Only plain decimal notation is a number: [+-]digits[.digits][(e|E)[+-]digits]
 * (".5" and "5." too), nothing before or after it.  strtod() alone would also
 * take hexadecimal ("0x10"), "inf", "nan" and leading blanks; none of those is
 * ever written by cavsim, so each is refused.  A number that overflows a
 * double (1e400) is not finite and refused as well.
 */
#ifndef CAVSIM_DECIMAL_H
#define CAVSIM_DECIMAL_H

#include <stddef.h>

enum decimal_status {
    DECIMAL_OK = 0,
    DECIMAL_NOT_NUMBER = -1, /* empty, hexadecimal, a word, trailing text */
    DECIMAL_NOT_FINITE = -2  /* decimal, but beyond a double (1e400)        */
};

/* Parse text as a finite decimal number into *out (left alone on error). */
enum decimal_status decimal_parse(const char *text, double *out);

/* The shortest %g text (15 or 17 significant digits) that reads back as v
 * exactly, into buf (size bytes; 32 is enough).  How cavsim writes the
 * numbers of a grid (G, p_p, p_a) and of params.ini. */
void decimal_format_shortest(double v, char *buf, size_t size);

#endif
