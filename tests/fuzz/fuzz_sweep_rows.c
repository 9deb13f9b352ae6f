/*
 * fuzz_sweep_rows.c - libFuzzer target: the one reader of sweep files
 * (sweep_rows_parse, used by summarize, resume and merge) on any bytes,
 * without a grid and on the grid of scenarios/short.ini.  Every accepted
 * row has a known plant and case and finite keys; on the grid, its indices
 * point into the grid's lists and hold the row's values.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz.h"
#include "batch/sweep_rows.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct sweep_grid g;
    memset(&g, 0, sizeof g);
    g.n_gap = 2, g.gap_km[0] = 0.5, g.gap_km[1] = 1;
    g.n_probe = 2, g.p_probe[0] = 0.1, g.p_probe[1] = 0.5;
    g.n_actuator = 1, g.p_actuator[0] = 0.3;
    g.n_cases = CASE_COUNT;
    for (int c = 0; c < CASE_COUNT; c++)
        g.cases[c] = (enum control_case)c;
    g.runs = 3;
    const struct sweep_expect none = {NULL, NULL}, grid = {&g, "ctm"};
    const struct sweep_expect *e[2] = {&none, &grid};
    for (int k = 0; k < 2; k++) {
        struct sweep_rows r;
        struct diag d;
        diag_clear(&d);
        int rc = sweep_rows_parse(&r, "fuzz.csv", (const char *)data, size, e[k], &d);
        fuzz_check_diag(rc, &d);
        if (rc != CAV_OK)
            continue;
        for (long i = 0; i < r.n; i++) {
            const struct sweep_row *w = &r.row[i];
            FUZZ_ASSERT(strcmp(w->plant, "ctm") == 0 || strcmp(w->plant, "sumo") == 0);
            FUZZ_ASSERT((int)w->c >= 0 && w->c < CASE_COUNT && w->run >= 0);
            FUZZ_ASSERT(isfinite(w->gap_km) && isfinite(w->p_probe) && isfinite(w->p_actuator));
            if (k == 1) {
                FUZZ_ASSERT(strcmp(w->plant, "ctm") == 0);
                FUZZ_ASSERT(w->i_gap >= 0 && w->i_gap < g.n_gap);
                FUZZ_ASSERT(w->i_probe >= 0 && w->i_probe < g.n_probe);
                FUZZ_ASSERT(w->i_act >= 0 && w->i_act < g.n_actuator);
                FUZZ_ASSERT(fabs(g.gap_km[w->i_gap] - w->gap_km) < 1e-9);
                FUZZ_ASSERT(w->slot >= 0 && g.cases[w->slot] == w->c);
            }
        }
        sweep_rows_free(&r);
    }
    return 0;
}
