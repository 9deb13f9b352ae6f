/*
 * fuzz_override.c - libFuzzer target: --set overrides on any bytes.
 *
 * The input is split at newlines into "key=value" overrides, applied
 * together to the paper's scenario (scenarios/paper.ini's defaults, without
 * reading a file).  An accepted set must pass the scenario's own checks
 * again and write a params.ini that loads back; a refused one leaves the
 * scenario unchanged, with a one-line diagnostic.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "io/scenario.h"

#define MAX_OVERRIDES 16

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    struct scenario *s = malloc(sizeof *s), *before = malloc(sizeof *before);
    struct scenario *back = malloc(sizeof *back);
    if (!text || !s || !before || !back)
        goto out;
    memcpy(text, data, size);
    text[size] = '\0';
    const char *kv[MAX_OVERRIDES];
    int n = 0;
    for (char *p = text; p && n < MAX_OVERRIDES;) {
        kv[n++] = p;
        p = strchr(p, '\n');
        if (p)
            *p++ = '\0';
    }
    struct diag d;
    diag_clear(&d);
    FILE *empty = fmemopen((void *)"\n", 1, "r");
    FUZZ_ASSERT(empty && scenario_load_stream(s, "fuzz.ini", empty, &d) == CAV_OK);
    fclose(empty);
    *before = *s;
    int rc = scenario_override_all(s, kv, n, &d);
    fuzz_check_diag(rc, &d);
    if (rc != CAV_OK) {
        FUZZ_ASSERT(memcmp(s, before, sizeof *s) == 0); /* refused: unchanged */
        goto out;
    }
    char *out = NULL;
    size_t len = 0;
    FILE *w = open_memstream(&out, &len);
    FUZZ_ASSERT(w && scenario_write(s, w) == CAV_OK);
    fclose(w);
    FILE *r = fmemopen(out, len, "r");
    FUZZ_ASSERT(r);
    rc = scenario_load_stream(back, "params.ini", r, &d);
    fclose(r);
    if (rc != CAV_OK) {
        char msg[1200];
        diag_format(&d, msg, sizeof msg);
        fprintf(stderr, "params.ini of the overrides does not load again: %s\n", msg);
        abort();
    }
    FUZZ_ASSERT(memcmp(&back->p, &s->p, sizeof s->p) == 0);
    FUZZ_ASSERT(memcmp(&back->grid, &s->grid, sizeof s->grid) == 0);
    free(out);
out:
    free(text);
    free(s);
    free(before);
    free(back);
    return 0;
}
