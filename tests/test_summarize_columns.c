/*
 * test_summarize_columns.c - every statistic `cavsim summarize --csv`
 * reports (summarize.h), on a hand-made sweep file of six draws with an
 * even count, against numbers worked out here without summarize.c: the
 * medians of the delay ratio, removable ratio, messages, fuel and CO2
 * ratios and (a channel sweep) RMSE, each the mean of the middle two of
 * the six; each interval against the independent bootstrap of
 * stats_replay.h; the tail (share of draws worse than none, their excess,
 * the worst draw); with --against none the paired differences' medians,
 * the beaten share and the Wilcoxon signed-rank test by hand (normal
 * approximation: a tie and a zero); and the table's cells of the same.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>

#include "batch/summarize.h"
#include "formats.h"
#include "stats_replay.h"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    return temp_dir(dir, sizeof dir, "columns");
}

static int teardown(void **state)
{
    (void)state;
    return remove_tree(dir);
}

/*
 * One grid point (sumo, G 1.5, p_p 0.1, p_a 0.3), runs 0..5 of cases none
 * and adaptive.  Adaptive's columns, run by run:
 */
#define N_RUNS 6
static const double tts_none[N_RUNS] = {200, 210, 205, 220, 230, 240};
static const double tts[N_RUNS] = {198, 212, 204, 215, 229.995, 240};
static const double delay[N_RUNS] = {0.2, 0.6, 0.4, 0.9, 0.3, 0.7};
static const double removable[N_RUNS] = {0.1, 0.3, 0.5, 0.7, 0.2, 0.6};
static const double messages[N_RUNS] = {100, 300, 200, 400, 150, 350};
static const double rmse[N_RUNS] = {1.5, 2.5, 0.5, 3.5, 1.0, 3.0};
static const double fuel[N_RUNS] = {0.9, 0.8, 1.0, 0.95, 0.85, 0.92};
static const double co2[N_RUNS] = {0.85, 0.7, 0.75, 0.95, 0.9, 0.8};

/* The sweep file (with the channel columns when chan) as text. */
static void write_sweep(const char *path, bool chan)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fprintf(f, "%s%s\n", SWEEP_HEADER_DOC, chan ? "," SWEEP_CHANNEL_COLUMNS_DOC : "");
    const char *tail = chan ? ",0.3,0,0,paper" : "";
    for (int r = 0; r < N_RUNS; r++) {
        fprintf(f, "sumo,1.5,0.1,0.3,%d,%d,none,%.10g,160,1,170,1,0,4,1,1,1,1,1,1,1,1%s\n", r,
                1000 + r, tts_none[r], tail);
        fprintf(
            f, "sumo,1.5,0.1,0.3,%d,%d,adaptive,%.10g,160,%g,170,%g,%g,%g,1,1,1,1,1,%g,%g,1%s\n", r,
            1000 + r, tts[r], delay[r], removable[r], messages[r], rmse[r], fuel[r], co2[r], tail);
    }
    assert_int_equal(fclose(f), 0);
}

/* Summarize dir/name (written first) with o into out[size]. */
static void summarize(const char *name, bool chan, const struct summarize_options *o, char *out,
                      size_t size)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    write_sweep(path, chan);
    FILE *t = tmpfile();
    assert_non_null(t);
    struct diag d;
    memset(&d, 0, sizeof d);
    int rc = summarize_file_opts(path, o, t, &d);
    if (rc != CAV_OK)
        fail_msg("summarize: %d: %s", rc, d.reason);
    rewind(t);
    size_t n = fread(out, 1, size - 1, t);
    out[n] = '\0';
    fclose(t);
}

/* The text of column `name` in the row of csv (header first) whose case
 * column is c, into buf. */
static void cell(const char *csv, const char *c, const char *name, char *buf, size_t size)
{
    char head[2048], line[2048];
    const char *nl = strchr(csv, '\n');
    assert_non_null(nl);
    snprintf(head, sizeof head, "%.*s", (int)(nl - csv), csv);
    int col = -1, case_col = -1, k = 0;
    for (char *s = head, *e; s; s = e ? e + 1 : NULL, k++) {
        e = strchr(s, ',');
        if (e)
            *e = '\0';
        col = strcmp(s, name) == 0 ? k : col;
        case_col = strcmp(s, "case") == 0 ? k : case_col;
    }
    if (col < 0 || case_col < 0)
        fail_msg("no column %s", name);
    for (const char *row = nl + 1; *row; row = strchr(row, '\n') + 1) {
        snprintf(line, sizeof line, "%.*s", (int)strcspn(row, "\n"), row);
        char *f[64];
        int n = 0;
        for (char *s = line, *e; s && n < 64; s = e ? e + 1 : NULL) {
            e = strchr(s, ',');
            if (e)
                *e = '\0';
            f[n++] = s;
        }
        if (case_col < n && strcmp(f[case_col], c) == 0 && col < n) {
            snprintf(buf, size, "%s", f[col]);
            return;
        }
        if (!strchr(row, '\n'))
            break;
    }
    fail_msg("no row of case %s in\n%s", c, csv);
}

/* Column name of case c as a number, within 6 significant digits of want. */
#define assert_num(csv, c, name, want)                                                             \
    do {                                                                                           \
        char text_[64];                                                                            \
        cell(csv, c, name, text_, sizeof text_);                                                   \
        double w_ = (want);                                                                        \
        assert_near(strtod(text_, NULL), w_, 1e-5 * fmax(1.0, fabs(w_)));                          \
    } while (0)

/* The median and interval columns of `base` for adaptive: median want, the
 * interval that of stats_replay.h on v[0..N_RUNS). */
static void check_interval(const char *csv, const char *base, const double *v, double want)
{
    char name[96];
    double lo, hi;
    replay_interval(v, N_RUNS, &lo, &hi);
    snprintf(name, sizeof name, "median_%s", base);
    assert_num(csv, "adaptive", name, want);
    snprintf(name, sizeof name, "median_%s_lo", base);
    assert_num(csv, "adaptive", name, lo);
    snprintf(name, sizeof name, "median_%s_hi", base);
    assert_num(csv, "adaptive", name, hi);
    assert_true(lo < want && want < hi);
}

/*
 * The medians of six: delay 0.2 0.3 0.4 | 0.6 0.7 0.9 -> 0.5 (reduction
 * 50 %); removable 0.1 0.2 0.3 | 0.5 0.6 0.7 -> 0.4; messages 100 150
 * 200 | 300 350 400 -> 250; fuel 0.8 0.85 0.9 | 0.92 0.95 1 -> 0.91; CO2
 * 0.7 0.75 0.8 | 0.85 0.9 0.95 -> 0.825.  Case none: 1, 1, 0, 1, 1.
 */
static void medians_and_intervals(void **state)
{
    (void)state;
    static char out[16384];
    const struct summarize_options o = {true, -1, NULL};
    summarize("m.csv", false, &o, out, sizeof out);
    assert_num(out, "adaptive", "runs", 6);
    assert_num(out, "adaptive", "delay_runs", 6);
    assert_num(out, "adaptive", "removable_runs", 6);
    assert_num(out, "adaptive", "reduction_pct", 50.0);
    check_interval(out, "delay_ratio", delay, 0.5);
    check_interval(out, "removable_ratio", removable, 0.4);
    check_interval(out, "messages", messages, 250.0);
    check_interval(out, "fuel_ratio", fuel, 0.91);
    check_interval(out, "co2_ratio", co2, 0.825);
    assert_num(out, "none", "median_delay_ratio", 1.0);
    assert_num(out, "none", "median_messages", 0.0);
    assert_num(out, "none", "median_fuel_ratio", 1.0);
    assert_num(out, "none", "median_co2_ratio", 1.0);
}

/* A channel sweep: RMSE 0.5 1 1.5 | 2.5 3 3.5 -> 2; none's all 4. */
static void rmse_median_and_interval(void **state)
{
    (void)state;
    static char out[16384];
    const struct summarize_options o = {true, -1, NULL};
    summarize("c.csv", true, &o, out, sizeof out);
    check_interval(out, "rmse", rmse, 2.0);
    assert_num(out, "none", "median_rmse", 4.0);
    assert_num(out, "none", "median_rmse_lo", 4.0);
    check_interval(out, "delay_ratio", delay, 0.5); /* the same in a channel sweep */
}

/*
 * The tail: TTS - TTS_none = -2, +2, -1, -5, -0.005, 0; worse (> 0.01
 * veh h): run 1 only: share 1/6, excess 2, the worst run 1 (seed 1001)
 * at +2.
 */
static void tail_share_excess_and_worst(void **state)
{
    (void)state;
    static char out[16384];
    const struct summarize_options o = {true, -1, NULL};
    summarize("t.csv", false, &o, out, sizeof out);
    assert_num(out, "adaptive", "tail_runs", 6);
    assert_num(out, "adaptive", "worse_share", 1.0 / 6.0);
    assert_num(out, "adaptive", "excess_bad_veh_h", 2.0);
    assert_num(out, "adaptive", "worst_run", 1);
    assert_num(out, "adaptive", "worst_seed", 1001);
    assert_num(out, "adaptive", "worst_excess_veh_h", 2.0);
    assert_num(out, "none", "worse_share", 0.0);
}

/*
 * --against none: TTS differences -2, +2, -1, -5, -0.005, 0, sorted -5 -2
 * -1 | -0.005 0 2: median -0.5025; beaten (below -0.01): 3 of 6.  Delay
 * ratio differences -0.8 -0.4 -0.6 -0.1 -0.7 -0.3: median -0.5; removable
 * -0.9 -0.7 -0.5 -0.3 -0.8 -0.4: median -0.6.
 * Wilcoxon: the zero dropped, n = 5; |d| 0.005 1 2 2 5 ranked 1 2 3.5 3.5
 * 5; the positive (+2) has 3.5: V = 3.5.  A tie and a zero: the normal
 * approximation, E V = 5 x 6 / 4 = 7.5, Var V = 5 x 6 x 11 / 24 - (2^3 -
 * 2) / 48 = 13.625, z = (3.5 - 7.5 + 0.5) / sqrt(13.625), p = 2 Phi(z) =
 * erfc(-z / sqrt 2) = 0.3430.
 */
static void against_none_differences_beaten_and_wilcoxon(void **state)
{
    (void)state;
    static char out[16384];
    const struct summarize_options o = {true, 0 /* CASE_NONE */, NULL};
    summarize("a.csv", false, &o, out, sizeof out);
    assert_num(out, "adaptive", "tts_pairs", 6);
    assert_num(out, "adaptive", "median_tts_diff_veh_h", -0.5025);
    double d[N_RUNS], lo, hi;
    for (int r = 0; r < N_RUNS; r++)
        d[r] = tts[r] - tts_none[r];
    replay_interval(d, N_RUNS, &lo, &hi);
    assert_num(out, "adaptive", "median_tts_diff_lo_veh_h", lo);
    assert_num(out, "adaptive", "median_tts_diff_hi_veh_h", hi);
    assert_num(out, "adaptive", "median_delay_ratio_diff", -0.5);
    assert_num(out, "adaptive", "median_removable_ratio_diff", -0.6);
    assert_num(out, "adaptive", "beaten_share", 0.5);
    assert_num(out, "adaptive", "wilcoxon_n", 5);
    assert_num(out, "adaptive", "wilcoxon_v", 3.5);
    double z = (3.5 - 7.5 + 0.5) / sqrt(13.625);
    assert_near(z, -0.948200, 1e-6);
    assert_num(out, "adaptive", "wilcoxon_p", erfc(-z / sqrt(2.0)));
    char method[32];
    cell(out, "adaptive", "wilcoxon_method", method, sizeof method);
    assert_string_equal(method, "normal");
}

/* The table: the delay cell "0.500 ( 50%) [250]" and fuel / CO2 "0.910 /
 * 0.825"; the tail "16.7% +2.00 (run 1 +2.00)". */
static void table_cells(void **state)
{
    (void)state;
    static char out[16384];
    const struct summarize_options o = {false, -1, NULL};
    summarize("tb.csv", false, &o, out, sizeof out);
    if (!strstr(out, "0.500 ( 50%) [250]"))
        fail_msg("no delay cell in\n%s", out);
    if (!strstr(out, "0.910 / 0.825"))
        fail_msg("no fuel / CO2 cell in\n%s", out);
    if (!strstr(out, "16.7% +2.00 (run 1 +2.00)"))
        fail_msg("no tail cell in\n%s", out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(medians_and_intervals),
        cmocka_unit_test(rmse_median_and_interval),
        cmocka_unit_test(tail_share_excess_and_worst),
        cmocka_unit_test(against_none_differences_beaten_and_wilcoxon),
        cmocka_unit_test(table_cells),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
