/*
 * test_result_columns.c - the one table of result columns: every output's
 * columns are in places 1..n with no gap and no name twice; the headers are
 * the documented formats (docs/OUTPUTS.md), which readers of older files
 * rely on; a hand-made record is written with the documented formats.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats.h"
#include "io/result_columns.h"
#include "testutil.h"

static void places_have_no_gap_and_no_twin(void **state)
{
    (void)state;
    for (int o = 0; o < RESULT_OUTPUTS; o++) {
        const char *names[RESULT_COLUMNS_MAX + 1];
        int n = result_columns_names((enum result_output)o, names);
        assert_true(n > 0);
        assert_null(names[n]);
        for (int k = 0; k < n; k++) {
            assert_non_null(names[k]); /* a gap leaves NULL */
            for (int j = 0; j < k; j++)
                assert_string_not_equal(names[j], names[k]);
            assert_non_null(result_columns_unit(names[k]));
        }
    }
    assert_null(result_columns_unit("no_such_column"));
    assert_string_equal(result_columns_unit("tts_veh_h"), "veh h");
}

/* The formats as docs/OUTPUTS.md gives them. */
static void headers_are_the_documented_formats(void **state)
{
    (void)state;
    char line[1024];
    assert_int_equal(result_columns_header_line(RESULT_SUMMARY, line, sizeof line), 25);
    assert_string_equal(line, "scenario,plant,case,seed,G_km,p_p,p_a,overrides,tts_veh_h,"
                              "tts_min_veh_h,tts_unc_veh_h,delay_ratio,tts_free_veh_h,"
                              "removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,"
                              "fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s,cavsim_version");
    assert_int_equal(result_columns_header_line(RESULT_COMPARE, line, sizeof line), 14);
    assert_string_equal(line, "plant,case,seed,tts_veh_h,tts_min_veh_h,delay_ratio,"
                              "tts_free_veh_h,removable_ratio,messages,rmse,fuel_kg,co2_kg,"
                              "fuel_ratio,co2_ratio");
    assert_int_equal(result_columns_header_line(RESULT_SWEEP, line, sizeof line), 22);
    assert_string_equal(line, SWEEP_HEADER_DOC);
    assert_int_equal(result_columns_header_line(RESULT_SWEEP_CHANNEL, line, sizeof line), 26);
    assert_string_equal(line, SWEEP_HEADER_DOC "," SWEEP_CHANNEL_COLUMNS_DOC);
}

/* One sweep row of a hand-made record, field by field. */
static void a_row_in_the_documented_formats(void **state)
{
    (void)state;
    char path[512];
    temp_path(path, sizeof path);
    struct run_summary s = {
        .plant = "ctm",
        .c = CASE_ADAPTIVE,
        .seed = UINT64_MAX, /* beyond a signed 64-bit integer */
        .gap_km = 0.1,      /* reads back exactly at 15 digits; 1/3 needs 17 */
        .p_probe = 1.0 / 3.0,
        .p_actuator = 0.3,
        .run = 7,
        .res = {.tts_veh_h = 212.123456789012,
                .tts_min_veh_h = 150,
                .messages = 12345678901LL,
                .rmse = NAN,
                .wall_s = 1.5,
                .fuel_kg = NAN,
                .co2_kg = NAN},
        .delay_ratio = 0.5,
        .tts_free_veh_h = 160,
        .removable_ratio = NAN,
        .fuel_ratio = NAN,
        .co2_ratio = NAN,
        .noise = 0.25,
        .latency_steps = 2,
        .observer = "enkf",
    };
    struct csv_writer w;
    struct diag d;
    assert_int_equal(csv_writer_open(&w, path, "w", &d), CAV_OK);
    result_columns_write_row(&w, RESULT_SWEEP_CHANNEL, &s);
    assert_int_equal(csv_writer_close(&w, &d), CAV_OK);
    FILE *f = fopen(path, "r");
    char line[1024] = "";
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    unlink(path);
    assert_string_equal(line, "ctm,0.1,0.33333333333333331,0.3,7,18446744073709551615,adaptive,"
                              "212.1234568,150,0.5,160,,12345678901,,0,0,0,,,,,1.500000,"
                              "0.25,0,2,enkf\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(places_have_no_gap_and_no_twin),
        cmocka_unit_test(headers_are_the_documented_formats),
        cmocka_unit_test(a_row_in_the_documented_formats),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
