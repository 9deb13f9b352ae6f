/*
 * diag.c - error strings and the diagnostic record (see diag.h).
 */
#include "util/diag.h"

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

/* Append src to buf (used of size bytes), control characters (a line
 * break, an escape sequence, a NUL's neighbours) written as \xNN so that
 * a message stays one line and prints nothing but itself. */
static size_t append_escaped(char *buf, size_t used, size_t size, const char *src)
{
    for (const unsigned char *p = (const unsigned char *)src; *p && used + 1 < size; p++) {
        if (*p < 0x20 || *p == 0x7f) {
            if (used + 5 > size - 1)
                break;
            used += (size_t)snprintf(buf + used, size - used, "\\x%02x", *p);
        } else {
            buf[used++] = (char)*p;
        }
    }
    buf[used] = '\0';
    return used;
}

void diag_escape(char *buf, size_t size, const char *src)
{
    if (size == 0)
        return;
    append_escaped(buf, 0, size, src);
}

void diag_format(const struct diag *d, char *buf, size_t size)
{
    size_t n = 0;
    if (size == 0)
        return;
    buf[0] = '\0';
    if (d->file[0]) {
        n = append_escaped(buf, n, size, d->file);
        n = append_escaped(buf, n, size, ":");
    }
    if (d->line > 0) {
        char num[32];
        snprintf(num, sizeof num, "%ld:", d->line);
        n = append_escaped(buf, n, size, num);
    }
    if (n > 0)
        n = append_escaped(buf, n, size, " ");
    if (d->field[0]) {
        n = append_escaped(buf, n, size, d->field);
        n = append_escaped(buf, n, size, ": ");
    }
    append_escaped(buf, n, size, d->reason[0] ? d->reason : "error");
}
