/*
 * diag.h - error codes and the caller-supplied diagnostic record.
 *
 * Every fallible function in cavsim returns CAV_OK (0) or a negative
 * cav_error code and, when the caller passes a struct diag, fills it with
 * where the problem is (file, line, field) and a one-line reason.  Nothing
 * below the command-line layer prints; the CLI prints diag_format().
 */
#ifndef CAVSIM_DIAG_H
#define CAVSIM_DIAG_H

#include <stddef.h>

enum cav_error {
    CAV_OK = 0,
    CAV_EINVAL = -1,   /* a parameter or input value is out of range       */
    CAV_EPARSE = -2,   /* malformed scenario, CSV or command line          */
    CAV_EIO = -3,      /* a file could not be opened, read or written      */
    CAV_ENOMEM = -4,   /* allocation failed                                */
    CAV_EPLANT = -5,   /* the plant (SUMO) failed to start or died mid-run */
    CAV_ECONFLICT = -6 /* resume into a file made from another scenario   */
};

struct diag {
    char file[256];   /* file the problem is in, "" if none              */
    long line;        /* 1-based line, 0 if not known                    */
    char field[64];   /* key or column name, "" if none                  */
    char reason[512]; /* what is wrong, one line, no trailing newline    */
};

const char *cav_strerror(int code);

/* Fill d (if not NULL) and return code.  fmt is printf-style for reason. */
int diag_set(struct diag *d, int code, const char *file, long line, const char *field,
             const char *fmt, ...) __attribute__((format(printf, 6, 7)));

/* Clear d (if not NULL). */
void diag_clear(struct diag *d);

/* "file:line: field: reason" with the absent parts left out; control
 * characters of any part are written as \xNN (one line, no escapes). */
void diag_format(const struct diag *d, char *buf, size_t size);

/* src into buf with control characters as \xNN, as diag_format does. */
void diag_escape(char *buf, size_t size, const char *src);

#endif
