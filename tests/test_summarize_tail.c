/*
 * test_summarize_tail.c - the tail of `cavsim summarize` (summarize.h, issue
 * 24): on hand-made sweep files with known bad draws, the share of draws
 * worse than case none of the same draw, the worst draw (run, seed, excess)
 * and the total excess of the worse ones, in --csv and in the table.  Every
 * expected number is worked out by hand from the rows written here: a draw
 * without a none row is left out, a tie within the tolerance is not worse,
 * the pairing stays inside a grid point and a channel point, case none says
 * 0 with an empty worst draw, and a group without any none row has empty
 * tail fields.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats.h"
#include "testutil.h"
#include "batch/summarize.h"
#include "batch/sweep_format.h"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    return temp_dir(dir, sizeof dir, "tail");
}

static int teardown(void **state)
{
    (void)state;
    return remove_tree(dir);
}

/* Write header and rows to dir/name and summarize it (csv or table) into
 * out[size]. */
static void summarize_text(const char *name, const char *header, const char *rows, bool csv,
                           char *out, size_t size)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fprintf(f, "%s\n%s", header, rows);
    assert_int_equal(fclose(f), 0);
    FILE *o = tmpfile();
    assert_non_null(o);
    struct diag d;
    memset(&d, 0, sizeof d);
    int rc = summarize_file(path, csv, o, &d);
    if (rc != CAV_OK)
        fail_msg("summarize_file: %d: %s", rc, d.reason);
    rewind(o);
    size_t n = fread(out, 1, size - 1, o);
    out[n] = '\0';
    fclose(o);
}

/* Field col (0-based) of the comma-separated line at s (up to its line end)
 * into buf. */
static void field(const char *s, int col, char *buf, size_t size)
{
    for (int k = 0; k < col; k++) {
        s += strcspn(s, ",\n");
        assert_true(*s == ',');
        s++;
    }
    size_t n = strcspn(s, ",\n");
    assert_true(n < size);
    memcpy(buf, s, n);
    buf[n] = '\0';
}

/* The 0-based column of name in the header line of csv. */
static int column(const char *csv, const char *name)
{
    const char *s = csv;
    for (int k = 0;; k++) {
        size_t n = strcspn(s, ",\n");
        if (n == strlen(name) && strncmp(s, name, n) == 0)
            return k;
        if (s[n] != ',')
            fail_msg("no column %s in %.300s", name, csv);
        s += n + 1;
    }
}

/* The cell of column name in the row of csv that starts with prefix and
 * holds has (NULL: any). */
static void cell(const char *csv, const char *prefix, const char *has, const char *name, char *buf,
                 size_t size)
{
    for (const char *row = csv; row && *row; row = strchr(row, '\n'), row = row ? row + 1 : NULL) {
        size_t len = strcspn(row, "\n");
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)len, row);
        if (strncmp(line, prefix, strlen(prefix)) == 0 && (!has || strstr(line, has))) {
            field(row, column(csv, name), buf, size);
            return;
        }
    }
    fail_msg("no row %s ... %s in\n%s", prefix, has ? has : "", csv);
}

#define assert_cell(csv, prefix, has, name, want)                                                  \
    do {                                                                                           \
        char got_[64];                                                                             \
        cell(csv, prefix, has, name, got_, sizeof got_);                                           \
        if (strcmp(got_, want) != 0)                                                               \
            fail_msg("%s %s: '%s', expected '%s'", prefix, name, got_, want);                      \
    } while (0)

/* One draw of a hand-made sweep file: point "plant,G,p_p,p_a", run, seed,
 * case and TTS; tail the cells after them (the ratios, counts and wall_s
 * are not what these tests are about), then chan (the channel cells, or
 * ""). */
struct hand_draw {
    const char *point;
    int run;
    const char *seed, *c, *tts, *chan;
};

/* The rows of draws[0..n) as text into buf. */
static void rows_text(const struct hand_draw *draws, size_t n, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n; i++) {
        const struct hand_draw *x = &draws[i];
        int k = snprintf(buf + used, size - used, "%s,%d,%s,%s,%s,160,1,170,1,0,1,1,1,1,,,,,1%s\n",
                         x->point, x->run, x->seed, x->c, x->tts, x->chan);
        assert_true(k > 0 && (size_t)k < size - used);
        used += (size_t)k;
    }
}

/*
 * G 1.5: case none on runs 0..4 (TTS 200, 210, 205, 220, 215).  Adaptive on
 * runs 0..5: 198 (-2), 212 (+2.0), 205.004 (+0.004, within the tolerance),
 * 220.5 (+0.5), 214 (-1), and 400 on run 5, which has no none row here.
 * So adaptive: 5 draws paired, 2 worse (runs 1, 3): share 0.4, excess 2.5,
 * the worst run 1 (+2), its seed 18446744073709551557.  Predefined equals
 * none on runs 0..4: share 0, excess 0, the worst +0 on the lowest run, 0.
 * G 0.5: none on runs 0 (150) and 5 (100), adaptive 147 (-3) and 99 (-1):
 * share 0, excess 0, the worst run 5 at -1.  Paired across grid points, G
 * 1.5's run 5 would meet G 0.5's none run 5 and be the worst at +300.
 */
#define BIG_SEED "18446744073709551557"
static const struct hand_draw hand[] = {
    {"ctm,1.5,0.1,0.3", 0, "1001", "none", "200", ""},
    {"ctm,1.5,0.1,0.3", 1, BIG_SEED, "none", "210", ""},
    {"ctm,1.5,0.1,0.3", 2, "1003", "none", "205", ""},
    {"ctm,1.5,0.1,0.3", 3, "1004", "none", "220", ""},
    {"ctm,1.5,0.1,0.3", 4, "1005", "none", "215", ""},
    {"ctm,1.5,0.1,0.3", 0, "1001", "adaptive", "198", ""},
    {"ctm,1.5,0.1,0.3", 1, BIG_SEED, "adaptive", "212", ""},
    {"ctm,1.5,0.1,0.3", 2, "1003", "adaptive", "205.004", ""},
    {"ctm,1.5,0.1,0.3", 3, "1004", "adaptive", "220.5", ""},
    {"ctm,1.5,0.1,0.3", 4, "1005", "adaptive", "214", ""},
    {"ctm,1.5,0.1,0.3", 5, "1006", "adaptive", "400", ""},
    {"ctm,1.5,0.1,0.3", 0, "1001", "predefined", "200", ""},
    {"ctm,1.5,0.1,0.3", 1, BIG_SEED, "predefined", "210", ""},
    {"ctm,1.5,0.1,0.3", 2, "1003", "predefined", "205", ""},
    {"ctm,1.5,0.1,0.3", 3, "1004", "predefined", "220", ""},
    {"ctm,1.5,0.1,0.3", 4, "1005", "predefined", "215", ""},
    {"ctm,0.5,0.1,0.3", 0, "1001", "none", "150", ""},
    {"ctm,0.5,0.1,0.3", 5, "1006", "none", "100", ""},
    {"ctm,0.5,0.1,0.3", 0, "1001", "adaptive", "147", ""},
    {"ctm,0.5,0.1,0.3", 5, "1006", "adaptive", "99", ""},
};

/* Summarize the hand-made file (as csv or as a table) into out[size]. */
static void summarize_hand(bool csv, char *out, size_t size)
{
    static char rows[8192];
    rows_text(hand, sizeof hand / sizeof hand[0], rows, sizeof rows);
    summarize_text("h.csv", SWEEP_HEADER_DOC, rows, csv, out, size);
}

static void test_csv_header_keeps_the_columns_and_appends_the_tail(void **state)
{
    (void)state;
    static char out[8192];
    summarize_hand(true, out, sizeof out);
    const char want[] = "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,"
                        "median_messages,paper_reduction_pct,median_removable_ratio,"
                        "removable_runs,median_fuel_ratio,median_co2_ratio,delay_runs,"
                        "worse_share,worst_run,worst_seed,worst_excess_veh_h,excess_bad_veh_h,"
                        "tail_runs,"
                        /* issue 20: the medians' intervals appended after the tail */
                        "median_delay_ratio_lo,median_delay_ratio_hi,median_removable_ratio_lo,"
                        "median_removable_ratio_hi,median_messages_lo,median_messages_hi,"
                        "median_fuel_ratio_lo,median_fuel_ratio_hi,median_co2_ratio_lo,"
                        "median_co2_ratio_hi\n";
    assert_memory_equal(out, want, strlen(want));
}

static void test_csv_adaptive_has_two_bad_draws_of_five(void **state)
{
    (void)state;
    static char out[8192];
    summarize_hand(true, out, sizeof out);
    const char *p = "ctm,1.5,0.1,0.3,adaptive,";
    assert_cell(out, p, NULL, "runs", "6"); /* run 5 is a row, but has no none row */
    assert_cell(out, p, NULL, "tail_runs", "5");
    assert_cell(out, p, NULL, "worse_share", "0.4");
    assert_cell(out, p, NULL, "worst_run", "1");
    assert_cell(out, p, NULL, "worst_seed", BIG_SEED);
    assert_cell(out, p, NULL, "worst_excess_veh_h", "2");
    assert_cell(out, p, NULL, "excess_bad_veh_h", "2.5");
}

static void test_csv_a_tie_is_not_worse_and_the_lowest_run_is_the_worst(void **state)
{
    (void)state;
    static char out[8192];
    summarize_hand(true, out, sizeof out);
    const char *p = "ctm,1.5,0.1,0.3,predefined,";
    assert_cell(out, p, NULL, "tail_runs", "5");
    assert_cell(out, p, NULL, "worse_share", "0");
    assert_cell(out, p, NULL, "worst_run", "0");
    assert_cell(out, p, NULL, "worst_seed", "1001");
    assert_cell(out, p, NULL, "worst_excess_veh_h", "0");
    assert_cell(out, p, NULL, "excess_bad_veh_h", "0");
}

static void test_csv_never_worse_still_reports_the_largest_excess(void **state)
{
    (void)state;
    static char out[8192];
    summarize_hand(true, out, sizeof out);
    const char *p = "ctm,0.5,0.1,0.3,adaptive,";
    assert_cell(out, p, NULL, "tail_runs", "2");
    assert_cell(out, p, NULL, "worse_share", "0");
    assert_cell(out, p, NULL, "worst_run", "5");
    assert_cell(out, p, NULL, "worst_seed", "1006");
    assert_cell(out, p, NULL, "worst_excess_veh_h", "-1");
    assert_cell(out, p, NULL, "excess_bad_veh_h", "0");
}

static void test_csv_case_none_says_zero_and_no_worst_draw(void **state)
{
    (void)state;
    static char out[8192];
    summarize_hand(true, out, sizeof out);
    const char *p = "ctm,1.5,0.1,0.3,none,";
    assert_cell(out, p, NULL, "tail_runs", "5");
    assert_cell(out, p, NULL, "worse_share", "0");
    assert_cell(out, p, NULL, "worst_run", "");
    assert_cell(out, p, NULL, "worst_seed", "");
    assert_cell(out, p, NULL, "worst_excess_veh_h", "");
    assert_cell(out, p, NULL, "excess_bad_veh_h", "0");
    /* and the existing columns are where they were: delay_runs the 15th */
    assert_int_equal(column(out, "delay_runs"), 14);
    assert_cell(out, p, NULL, "delay_runs", "5");
}

/* The line of the table block starting at block whose G, p_p and runs are
 * lead, into line[size]. */
static void table_line(const char *block, const char *lead, char *line, size_t size)
{
    const char *l = strstr(block, lead);
    if (!l)
        fail_msg("no line '%s' in\n%s", lead, block);
    snprintf(line, size, "%.*s", (int)strcspn(l + 1, "\n"), l + 1);
}

static void test_table_has_one_tail_cell_per_group(void **state)
{
    (void)state;
    static char out[16384];
    summarize_hand(false, out, sizeof out);
    const char *block = strstr(out, "share of draws worse than case none of the same draw by "
                                    "more than 0.01 veh h");
    if (!block)
        fail_msg("no tail block in\n%s", out);
    /* the lines of the block: G 0.5, then G 1.5; columns none, predefined, adaptive */
    char line[256];
    table_line(block, "\n   1.5   0.1     6 | ", line, sizeof line);
    assert_non_null(strstr(line, "| 0% +0.00 "));               /* none */
    assert_non_null(strstr(line, "| 0% +0.00 (run 0 +0.00) ")); /* predefined */
    assert_non_null(strstr(line, "| 40% +2.50 (run 1 +2.00)")); /* adaptive */
    table_line(block, "\n   0.5   0.1     2 | ", line, sizeof line);
    assert_non_null(strstr(line, "| 0% +0.00 (run 5 -1.00)"));
    assert_non_null(strstr(line, "| -  ")); /* no predefined at G 0.5 */
}

/* A channel sweep: none differs between the observers (200 paper, 190
 * enkf), adaptive is 195 at both.  Paired within the channel point, paper's
 * adaptive is better by 5, enkf's worse by 5; the channel columns stay last. */
static void test_channel_points_pair_apart_and_keep_their_columns_last(void **state)
{
    (void)state;
    static const struct hand_draw ch[] = {
        {"ctm,0.5,0.1,0.3", 0, "9", "none", "200", ",0,0,0,paper"},
        {"ctm,0.5,0.1,0.3", 0, "9", "none", "190", ",0,0,0,enkf"},
        {"ctm,0.5,0.1,0.3", 0, "9", "adaptive", "195", ",0,0,0,paper"},
        {"ctm,0.5,0.1,0.3", 0, "9", "adaptive", "195", ",0,0,0,enkf"},
    };
    static char rows[2048], out[4096];
    rows_text(ch, sizeof ch / sizeof ch[0], rows, sizeof rows);
    summarize_text("ch.csv", SWEEP_HEADER_DOC "," SWEEP_CHANNEL_COLUMNS_DOC, rows, true, out,
                   sizeof out);
    const char tail_end[] = "delay_runs,worse_share,worst_run,worst_seed,worst_excess_veh_h,"
                            "excess_bad_veh_h,tail_runs,"
                            /* issue 20: the intervals after the tail, the channel's last */
                            "median_delay_ratio_lo,median_delay_ratio_hi,"
                            "median_removable_ratio_lo,median_removable_ratio_hi,"
                            "median_messages_lo,median_messages_hi,median_fuel_ratio_lo,"
                            "median_fuel_ratio_hi,median_co2_ratio_lo,median_co2_ratio_hi,"
                            "noise,p_loss,latency_steps,observer,median_rmse,median_rmse_lo,"
                            "median_rmse_hi\n";
    const char *nl = strchr(out, '\n');
    assert_non_null(nl);
    assert_memory_equal(nl + 1 - strlen(tail_end), tail_end, strlen(tail_end));
    const char *p = "ctm,0.5,0.1,0.3,adaptive,";
    assert_cell(out, p, ",paper,", "worse_share", "0");
    assert_cell(out, p, ",paper,", "worst_excess_veh_h", "-5");
    assert_cell(out, p, ",paper,", "excess_bad_veh_h", "0");
    assert_cell(out, p, ",enkf,", "worse_share", "1");
    assert_cell(out, p, ",enkf,", "worst_excess_veh_h", "5");
    assert_cell(out, p, ",enkf,", "excess_bad_veh_h", "5");
    assert_cell(out, p, ",enkf,", "tail_runs", "1");
}

/* A sweep file of the oldest format (SWEEP_HEADER_V1: no removable ratio,
 * no fuel) has run, seed and tts_veh_h: its tail is reported too.  A group
 * whose draws have no none row at all has empty tail fields. */
static void test_old_format_and_a_group_without_none_rows(void **state)
{
    (void)state;
    static const char rows[] = "ctm,0.5,0.1,0.3,0,5,none,100,60,1,0,1,1,1,1,1\n"
                               "ctm,0.5,0.1,0.3,0,5,full,103,60,1,0,1,1,1,1,1\n"
                               "ctm,1,0.1,0.3,0,5,full,103,60,1,0,1,1,1,1,1\n";
    static char out[4096];
    summarize_text("v1.csv", SWEEP_HEADER_V1, rows, true, out, sizeof out);
    assert_cell(out, "ctm,0.5,0.1,0.3,full,", NULL, "worse_share", "1");
    assert_cell(out, "ctm,0.5,0.1,0.3,full,", NULL, "worst_seed", "5");
    assert_cell(out, "ctm,0.5,0.1,0.3,full,", NULL, "excess_bad_veh_h", "3");
    const char *p = "ctm,1,0.1,0.3,full,";
    assert_cell(out, p, NULL, "tail_runs", "0");
    assert_cell(out, p, NULL, "worse_share", "");
    assert_cell(out, p, NULL, "worst_run", "");
    assert_cell(out, p, NULL, "worst_seed", "");
    assert_cell(out, p, NULL, "worst_excess_veh_h", "");
    assert_cell(out, p, NULL, "excess_bad_veh_h", "");
    static char table[8192];
    summarize_text("v1.csv", SWEEP_HEADER_V1, rows, false, table, sizeof table);
    const char *block = strstr(table, "share of draws worse than case none");
    assert_non_null(block);
    char line[256];
    table_line(block, "\n     1   0.1     1 | ", line, sizeof line);
    assert_non_null(strstr(line, "| n/a "));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_header_keeps_the_columns_and_appends_the_tail),
        cmocka_unit_test(test_csv_adaptive_has_two_bad_draws_of_five),
        cmocka_unit_test(test_csv_a_tie_is_not_worse_and_the_lowest_run_is_the_worst),
        cmocka_unit_test(test_csv_never_worse_still_reports_the_largest_excess),
        cmocka_unit_test(test_csv_case_none_says_zero_and_no_worst_draw),
        cmocka_unit_test(test_table_has_one_tail_cell_per_group),
        cmocka_unit_test(test_channel_points_pair_apart_and_keep_their_columns_last),
        cmocka_unit_test(test_old_format_and_a_group_without_none_rows),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
