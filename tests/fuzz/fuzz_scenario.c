/*
 * fuzz_scenario.c - libFuzzer target: the scenario loader on any bytes.
 *
 * The input is a scenario file.  Whatever it holds, scenario_load_stream()
 * returns CAV_OK or an error with a one-line diagnostic, and a scenario it
 * accepts is written (scenario_write) and loaded back to the same values:
 * the round trip of params.ini.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "io/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* fmemopen wants a size of 1 at least: an empty input is an empty line */
    FILE *f = size ? fmemopen((void *)data, size, "r") : fmemopen((void *)"\n", 1, "r");
    if (!f)
        return 0;
    struct scenario *s = malloc(sizeof *s), *back = malloc(sizeof *back);
    struct diag d;
    diag_clear(&d);
    int rc = s && back ? scenario_load_stream(s, "fuzz.ini", f, &d) : CAV_ENOMEM;
    fclose(f);
    fuzz_check_diag(rc, &d);
    if (rc == CAV_OK) {
        char *text = NULL;
        size_t len = 0;
        FILE *w = open_memstream(&text, &len);
        FUZZ_ASSERT(w && scenario_write(s, w) == CAV_OK);
        fclose(w);
        FILE *r = fmemopen(text, len, "r");
        FUZZ_ASSERT(r);
        diag_clear(&d);
        rc = scenario_load_stream(back, "fuzz.ini", r, &d);
        fclose(r);
        if (rc != CAV_OK) {
            char msg[1200];
            diag_format(&d, msg, sizeof msg);
            fprintf(stderr, "written scenario does not load again: %s\n", msg);
            abort();
        }
        FUZZ_ASSERT(memcmp(&back->p, &s->p, sizeof s->p) == 0);
        FUZZ_ASSERT(memcmp(&back->grid, &s->grid, sizeof s->grid) == 0);
        free(text);
    }
    free(s);
    free(back);
    return 0;
}
