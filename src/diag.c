/*
 * diag.c - error strings and the diagnostic record (see diag.h).
 */
#include "diag.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *cav_strerror(int code)
{
    switch (code) {
    case CAV_OK: return "success";
    case CAV_EINVAL: return "invalid value";
    case CAV_EPARSE: return "parse error";
    case CAV_EIO: return "input/output error";
    case CAV_ENOMEM: return "out of memory";
    case CAV_EPLANT: return "plant failure";
    case CAV_ECONFLICT: return "conflicting existing output";
    default: return "unknown error";
    }
}

void diag_clear(struct diag *d)
{
    if (d)
        memset(d, 0, sizeof *d);
}

int diag_set(struct diag *d, int code, const char *file, long line, const char *field,
             const char *fmt, ...)
{
    if (!d)
        return code;
    snprintf(d->file, sizeof d->file, "%s", file ? file : "");
    d->line = line;
    snprintf(d->field, sizeof d->field, "%s", field ? field : "");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->reason, sizeof d->reason, fmt, ap);
    va_end(ap);
    return code;
}

void diag_format(const struct diag *d, char *buf, size_t size)
{
    size_t n = 0;
    buf[0] = '\0';
    if (d->file[0])
        n += (size_t)snprintf(buf + n, size - n, "%s:", d->file);
    if (d->line > 0 && n < size)
        n += (size_t)snprintf(buf + n, size - n, "%ld:", d->line);
    if (n > 0 && n < size)
        n += (size_t)snprintf(buf + n, size - n, " ");
    if (d->field[0] && n < size)
        n += (size_t)snprintf(buf + n, size - n, "%s: ", d->field);
    if (n < size)
        snprintf(buf + n, size - n, "%s", d->reason[0] ? d->reason : "error");
}
