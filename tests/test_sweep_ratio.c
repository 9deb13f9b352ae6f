/*
 * test_sweep_ratio.c - the ratios of a sweep row and what the sweep-file
 * reader says of a torn last row (issue 23, findings 5 and 7), on numbers
 * made by hand:
 *  - the delay ratio (tts - tts_min) / (tts_unc - tts_min) is NaN (an empty
 *    field) where its denominator is under EXPERIMENT_REMOVABLE_MIN_VEH_H
 *    (1 veh h), negative included, as the removable ratio is; else the formula;
 *  - a sweep file whose last row has no line end: the rows before it are
 *    read, and its line is given in torn_line (0 for a whole file).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "experiment/experiment.h"
#include "formats.h"
#include "batch/sweep_format.h"
#include "batch/sweep_rows.h"

static void delay_ratio_formula(void **state)
{
    (void)state;
    /* (10 - 5) / (15 - 5) */
    assert_true(experiment_delay_ratio(10.0, 15.0, 5.0) == 0.5);
    /* exactly 1 veh h of delay is enough: (5.5 - 5) / 1 */
    assert_true(experiment_delay_ratio(5.5, 6.0, 5.0) == 0.5);
    /* case none: tts == tts_unc gives 1 */
    assert_true(experiment_delay_ratio(42.0, 42.0, 30.0) == 1.0);
}

static void delay_ratio_empty_below_one_veh_h(void **state)
{
    (void)state;
    /* the run 11: TTS_unc - TTS_min = -2.29, predefined removed 1.67 veh h */
    assert_true(isnan(experiment_delay_ratio(157.0 - 1.67, 157.0, 159.29)));
    /* a denominator of 0, just under 1, and NaN inputs */
    assert_true(isnan(experiment_delay_ratio(10.0, 10.0, 10.0)));
    assert_true(isnan(experiment_delay_ratio(10.0, 10.999, 10.0)));
    assert_true(isnan(experiment_delay_ratio(NAN, 20.0, 10.0)));
    assert_true(isnan(experiment_delay_ratio(12.0, NAN, 10.0)));
    assert_true(isnan(experiment_delay_ratio(12.0, 20.0, NAN)));
    /* the removable ratio has the same threshold */
    assert_true(isnan(experiment_removable_ratio(10.0, 10.999, 10.0)));
    assert_false(isnan(experiment_removable_ratio(10.0, 11.0, 10.0)));
}

#define ROW "ctm,0.5,0.1,0.3,0,1,none,12.8,12.8,,12.6,,0,4.8,630,629,0,,,,,0.0001"

static void torn_last_row_is_reported(void **state)
{
    (void)state;
    const char whole[] = SWEEP_HEADER_DOC "\n" ROW "\n" ROW "\n";
    struct sweep_rows r;
    struct diag d;
    assert_int_equal(sweep_rows_parse(&r, "w.csv", whole, strlen(whole), NULL, &d), CAV_OK);
    assert_int_equal(r.n, 2);
    assert_int_equal(r.torn_line, 0);
    sweep_rows_free(&r);
    /* the second row cut 10 bytes short: one row read, line 3 torn */
    size_t cut = strlen(whole) - 11;
    assert_int_equal(sweep_rows_parse(&r, "t.csv", whole, cut, NULL, &d), CAV_OK);
    assert_int_equal(r.n, 1);
    assert_int_equal(r.torn_line, 3);
    sweep_rows_free(&r);
    /* cut right after the line end of row 1: whole, nothing torn */
    cut = strlen(SWEEP_HEADER_DOC "\n" ROW "\n");
    assert_int_equal(sweep_rows_parse(&r, "t.csv", whole, cut, NULL, &d), CAV_OK);
    assert_int_equal(r.n, 1);
    assert_int_equal(r.torn_line, 0);
    sweep_rows_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(delay_ratio_formula),
        cmocka_unit_test(delay_ratio_empty_below_one_veh_h),
        cmocka_unit_test(torn_last_row_is_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
