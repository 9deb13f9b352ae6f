/*
 * fuzz_csv.c - libFuzzer target: the CSV reader (csv_parse_buffer) on any
 * bytes, with and without a torn last line allowed.  An accepted table has
 * the header's number of fields in every row, increasing line numbers, and
 * every cell it reads as a number is finite.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "util/csvio.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int partial = 0; partial < 2; partial++) {
        struct csv_table t;
        struct diag d;
        diag_clear(&d);
        int rc = csv_parse_buffer(&t, "fuzz.csv", (const char *)data, size, partial, &d);
        fuzz_check_diag(rc, &d);
        if (rc != CAV_OK)
            continue;
        FUZZ_ASSERT(t.n_cols >= 1 && t.header);
        for (long r = 0; r < t.n_rows; r++) {
            FUZZ_ASSERT(t.line[r] >= 2 && (r == 0 || t.line[r] > t.line[r - 1]));
            for (int c = 0; c < t.n_cols; c++) {
                double v;
                FUZZ_ASSERT(csv_table_get(&t, r, c) != NULL);
                if (csv_table_number(&t, r, c, "fuzz.csv", &v, &d) == CAV_OK)
                    FUZZ_ASSERT(isfinite(v));
                else
                    fuzz_check_diag(CAV_EPARSE, &d);
            }
        }
        csv_table_free(&t);
    }
    return 0;
}
