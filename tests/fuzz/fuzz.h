/*
 * fuzz.h - what the fuzz targets share: an assertion that aborts (so that
 * libFuzzer, and the replay driver, see a crash) and the check every
 * refusal must pass: a code that is an error, and a diagnostic that is one
 * line once formatted.
 */
#ifndef CAVSIM_FUZZ_H
#define CAVSIM_FUZZ_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/diag.h"

#define FUZZ_ASSERT(cond)                                                                          \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond);          \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

/* rc is CAV_OK, or an error whose formatted diagnostic is one printable line. */
static inline void fuzz_check_diag(int rc, const struct diag *d)
{
    if (rc == CAV_OK)
        return;
    FUZZ_ASSERT(rc == CAV_EPARSE || rc == CAV_EINVAL || rc == CAV_EIO || rc == CAV_ENOMEM ||
                rc == CAV_ECONFLICT);
    char msg[1200];
    diag_format(d, msg, sizeof msg);
    FUZZ_ASSERT(d->reason[0] != '\0');
    for (const unsigned char *p = (const unsigned char *)msg; *p; p++)
        FUZZ_ASSERT(*p >= 0x20 && *p != 0x7f); /* one line, no escape sequences */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#endif
