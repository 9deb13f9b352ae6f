/*
 * summarize_table.c - the aligned text tables of `cavsim summarize`: a
 * block per plant, p_a, controller and channel point, rows G, columns the
 * cases; delay ratios (with the paper's reductions), removable ratios, the
 * tail, fuel and CO2, RMSE; the intervals below; --against's table.
 */
#include "batch/summarize.h"
#include "batch/summarize_group.h"

#include <math.h>
#include <string.h>

#include "experiment/experiment.h"

/* The tables of summarize: delay ratios, removable ratios, the tail against
 * case none, (SUMO) fuel and CO2 ratios, and (a channel sweep) the
 * estimate's RMSE. */
enum table_kind {
    TABLE_DELAY,
    TABLE_REMOVABLE,
    TABLE_TAIL,
    TABLE_FUEL,
    TABLE_RMSE,
    TABLE_CI,      /* the intervals of the median delay and removable ratios */
    TABLE_FUEL_CI, /* of the median fuel and CO2 ratios */
    TABLE_RMSE_CI  /* of the median RMSE */
};

/* The width of a cell of a table of kind. */
static int cell_width(enum table_kind kind)
{
    switch (kind) {
    case TABLE_DELAY: return 27;
    case TABLE_TAIL: return 26;
    case TABLE_RMSE: return 10;
    case TABLE_CI: return 29;
    case TABLE_FUEL_CI: return 31;
    default: return 16;
    }
}

/* "[lo, hi]" of s to digits decimals, "[n/a]" without values. */
static void format_interval(char *cell, size_t size, const struct stats_median *s, int digits)
{
    if (s->n == 0)
        snprintf(cell, size, "[n/a]");
    else
        snprintf(cell, size, "[%.*f, %.*f]", digits, s->lo, digits, s->hi);
}

/* The cell of an interval table of kind for group x. */
static void format_ci_cell(char *cell, size_t size, const struct group *x, enum table_kind kind)
{
    char a[48], b[48];
    if (kind == TABLE_RMSE_CI) {
        format_interval(cell, size, &x->s_rmse, 2);
        return;
    }
    format_interval(a, sizeof a, kind == TABLE_CI ? &x->s_ratio : &x->s_fuel, 3);
    format_interval(b, sizeof b, kind == TABLE_CI ? &x->s_removable : &x->s_co2, 3);
    snprintf(cell, size, kind == TABLE_CI ? "%s %s" : "%s / %s", a, b);
}

/* The tail of group x as a cell: "40% +2.50 (run 1 +2.00)", the share of
 * draws worse than none (in %, 3 digits: 0.25% of 400 draws is not 0%),
 * their total excess TTS and the worst draw's run
 * and excess (veh h); "n/a" where no draw has a none row. */
static void format_tail(char *cell, size_t size, const struct group *x)
{
    if (x->n_paired == 0) {
        snprintf(cell, size, "n/a");
        return;
    }
    int used = snprintf(cell, size, "%.3g%% %+.2f",
                        100.0 * (double)x->n_worse / (double)x->n_paired, x->excess_bad);
    if (!isnan(x->worst_excess) && used >= 0 && (size_t)used < size)
        snprintf(cell + used, size - (size_t)used, " (run %d %+.2f)", x->worst_run,
                 x->worst_excess);
}

/* Text of the cell of group x (NULL: no such group) in a table of kind. */
static void format_cell(char *cell, size_t size, const struct group *x, enum table_kind kind)
{
    if (!x)
        snprintf(cell, size, "-");
    else if (kind == TABLE_CI || kind == TABLE_FUEL_CI || kind == TABLE_RMSE_CI)
        format_ci_cell(cell, size, x, kind);
    else if (kind == TABLE_TAIL)
        format_tail(cell, size, x);
    else if (kind == TABLE_FUEL)
        snprintf(cell, size, "%.3f / %.3f", x->med_fuel, x->med_co2);
    else if (kind == TABLE_RMSE)
        snprintf(cell, size, "%.2f", x->med_rmse);
    else if (kind == TABLE_REMOVABLE && !isnan(x->med_removable))
        snprintf(cell, size, "%.3f [%ld]", x->med_removable, x->n_removable);
    else if (kind == TABLE_REMOVABLE)
        snprintf(cell, size, "- [0]");
    else if (!isnan(x->med_ratio))
        snprintf(cell, size, "%.3f (%3.0f%%) [%.0f]", x->med_ratio, 100.0 * (1.0 - x->med_ratio),
                 x->med_messages);
    else
        snprintf(cell, size, "n/a [%.0f]", x->med_messages);
}

/* The paper's reductions for the groups of line [r, e), as text. */
static void format_paper(char *paper, size_t size, const struct group *g, long r,
                         const bool *has_case)
{
    size_t used = 0;
    paper[0] = '\0';
    for (int c = 0; c < CASE_COUNT; c++) {
        double pr = summarize_paper_reduction(g[r].gap_km, g[r].p_probe, g[r].p_actuator, c);
        if (has_case[c] && !isnan(pr) && used < size)
            used += (size_t)snprintf(paper + used, size - used, "%s%s ~%.0f%%", used ? ", " : "",
                                     control_case_name((enum control_case)c), pr);
    }
}

/* The title of a block of kind whose first group is x. */
static void print_title(FILE *out, const struct group *x, enum table_kind kind)
{
    if (x->controller[0])
        fprintf(out, "controller %s: ", x->controller);
    if (x->observer[0])
        fprintf(out, "observer %s, noise %g, p_loss %g, latency %g steps: ", x->observer, x->noise,
                x->p_loss, x->latency_steps);
    if (kind == TABLE_DELAY)
        fprintf(out,
                "plant %s, p_a = %g: median delay ratio (reduction %%) [median messages per run]\n",
                x->plant, x->p_actuator);
    else if (kind == TABLE_RMSE)
        fprintf(out, "plant %s, p_a = %g: median RMSE of rho_hat against rho, veh/km\n", x->plant,
                x->p_actuator);
    else if (kind == TABLE_REMOVABLE)
        fprintf(out,
                "plant %s, p_a = %g: median removable ratio, the share of the waves' cost left "
                "[runs whose waves cost >= %g veh h]\n",
                x->plant, x->p_actuator, EXPERIMENT_REMOVABLE_MIN_VEH_H);
    else if (kind == TABLE_CI)
        fprintf(out,
                "plant %s, p_a = %g: 95%% bootstrap intervals of the median delay ratio and of "
                "the median removable ratio\n",
                x->plant, x->p_actuator);
    else if (kind == TABLE_FUEL_CI)
        fprintf(out,
                "plant %s, p_a = %g: 95%% bootstrap intervals of the median fuel ratio / CO2 "
                "ratio\n",
                x->plant, x->p_actuator);
    else if (kind == TABLE_RMSE_CI)
        fprintf(out, "plant %s, p_a = %g: 95%% bootstrap interval of the median RMSE, veh/km\n",
                x->plant, x->p_actuator);
    else if (kind == TABLE_TAIL)
        fprintf(out,
                "plant %s, p_a = %g: share of draws worse than case none of the same draw by "
                "more than %g veh h, their total excess TTS, veh h (the worst draw: run, TTS - "
                "TTS_none, veh h)\n",
                x->plant, x->p_actuator, SUMMARIZE_WORSE_TOL_VEH_H);
    else
        fprintf(out,
                "plant %s, p_a = %g: median fuel ratio / CO2 ratio, against case none of the "
                "same draw\n",
                x->plant, x->p_actuator);
}

/* The block of groups [b, i) (one plant and p_a): a line per (G, p_p), a
 * column per case present in the file. */
static void print_block(FILE *out, const struct group *g, long b, long i, const bool *has_case,
                        enum table_kind kind)
{
    print_title(out, &g[b], kind);
    int width = cell_width(kind);
    fprintf(out, "%6s %5s %5s", "G_km", "p_p", "runs");
    for (int c = 0; c < CASE_COUNT; c++)
        if (has_case[c])
            fprintf(out, " | %-*s", width, control_case_name((enum control_case)c));
    fputs(kind == TABLE_DELAY ? " | paper's reduction\n" : "\n", out);
    for (long r = b, e; r < i; r = e) {
        long runs = 0;
        for (e = r; e < i && g[e].gap_km == g[r].gap_km && g[e].p_probe == g[r].p_probe; e++)
            if (g[e].n_rows > runs)
                runs = g[e].n_rows;
        fprintf(out, "%6g %5g %5ld", g[r].gap_km, g[r].p_probe, runs);
        for (int c = 0; c < CASE_COUNT; c++) {
            if (!has_case[c])
                continue;
            const struct group *x = NULL;
            for (long k = r; k < e; k++)
                if (g[k].c == c)
                    x = &g[k];
            char cell[112];
            format_cell(cell, sizeof cell, x, kind);
            fprintf(out, " | %-*s", width, cell);
        }
        if (kind == TABLE_DELAY) {
            char paper[128];
            format_paper(paper, sizeof paper, g, r, has_case);
            fprintf(out, " | %s", paper);
        }
        fputc('\n', out);
    }
}

/* Under a block of delay ratios, the rows of groups [b, i) whose ratio is
 * empty (left out of the medians), when there are any. */
static void print_delay_empty(FILE *out, const struct group *g, long b, long i)
{
    long empty = 0, rows = 0;
    for (long k = b; k < i; k++) {
        empty += g[k].n_rows - g[k].n_ratio;
        rows += g[k].n_rows;
    }
    if (empty > 0)
        fprintf(out,
                "(%ld of %ld rows without a delay ratio, their case none delayed under %g veh h: "
                "left out of the medians)\n",
                empty, rows, EXPERIMENT_REMOVABLE_MIN_VEH_H);
}

/* The blocks of the intervals of the medians of groups [b, i): delay and
 * removable ratios, fuel and CO2 ratios (has_fuel), RMSE (a channel sweep). */
static void print_interval_blocks(FILE *out, const struct group *g, long b, long i,
                                  const bool *has_case, bool has_fuel)
{
    fputc('\n', out);
    print_block(out, g, b, i, has_case, TABLE_CI);
    if (has_fuel) {
        fputc('\n', out);
        print_block(out, g, b, i, has_case, TABLE_FUEL_CI);
    }
    if (g[b].observer[0]) {
        fputc('\n', out);
        print_block(out, g, b, i, has_case, TABLE_RMSE_CI);
    }
}

/* "-0.412 [-0.450, -0.380] (100)": median m, interval, pairs; "n/a" without. */
static void format_diff(char *cell, size_t size, const struct stats_median *m, int digits)
{
    if (m->n == 0)
        snprintf(cell, size, "n/a (0)");
    else
        snprintf(cell, size, "%+.*f [%+.*f, %+.*f] (%ld)", digits, m->median, digits, m->lo, digits,
                 m->hi, m->n);
}

/* The line of group x (case C) in the comparison with case against. */
static void print_against_line(FILE *out, const struct group *x)
{
    char ratio[96], removable[96], tts[96], beaten[16], p[32];
    format_diff(ratio, sizeof ratio, &x->vs_ratio, 3);
    format_diff(removable, sizeof removable, &x->vs_removable, 3);
    format_diff(tts, sizeof tts, &x->vs_tts, 2);
    if (x->vs_tts.n > 0)
        snprintf(beaten, sizeof beaten, "%.3g%%",
                 100.0 * (double)x->n_beaten / (double)x->vs_tts.n);
    else
        snprintf(beaten, sizeof beaten, "n/a");
    if (x->vs_wilcoxon.n > 0)
        snprintf(p, sizeof p, "%.3g %s", x->vs_wilcoxon.p,
                 x->vs_wilcoxon.exact ? "exact" : "normal");
    else
        snprintf(p, sizeof p, "n/a");
    fprintf(out, "%6g %5g %-10s | %-30s | %-30s | %-34s | %6s | %s\n", x->gap_km, x->p_probe,
            control_case_name((enum control_case)x->c), ratio, removable, tts, beaten, p);
}

/* --against X: per block (plant, p_a, controller, channel point) a line
 * per (G, p_p) and case C other than X (or, X a controller, per case of
 * the other controllers): the paired differences C - X and the test. */
void summarize_print_against(FILE *out, const struct group *g, long n, const struct against *a)
{
    const char *x = summarize_against_name(a);
    bool by_controller = a->controller && a->controller[0];
    for (long i = 0, b; i < n;) {
        for (b = i; i < n && summarize_same_block(&g[i], &g[b]); i++)
            ;
        if (by_controller && strcmp(g[b].controller, a->controller) == 0)
            continue; /* the reference's own block */
        if (g[b].controller[0])
            fprintf(out, "controller %s: ", g[b].controller);
        if (g[b].observer[0])
            fprintf(out, "observer %s, noise %g, p_loss %g, latency %g steps: ", g[b].observer,
                    g[b].noise, g[b].p_loss, g[b].latency_steps);
        fprintf(out,
                "plant %s, p_a = %g: each case C against %s%s on the same draws: median of C - "
                "%s [95%% bootstrap interval] (draws); beaten: the share of draws whose TTS is "
                "below %s's by more than %g veh h; Wilcoxon p of the TTS differences\n",
                g[b].plant, g[b].p_actuator, by_controller ? "controller " : "", x,
                by_controller ? "X's same case" : x, x, SUMMARIZE_WORSE_TOL_VEH_H);
        fprintf(out, "%6s %5s %-10s | %-30s | %-30s | %-34s | %6s | %s\n", "G_km", "p_p", "case",
                "delay ratio", "removable ratio", "TTS, veh h", "beaten", "Wilcoxon p");
        for (long k = b; k < i; k++)
            if (!summarize_is_reference(&g[k], a))
                print_against_line(out, &g[k]);
        fputc('\n', out);
    }
    fputs(SUMMARIZE_METHOD_LINE "\n" SUMMARIZE_WILCOXON_LINE "\n", out);
}

void summarize_print_table(FILE *out, const struct group *g, long n, bool has_removable)
{
    bool has_case[CASE_COUNT];
    memset(has_case, 0, sizeof has_case);
    for (long i = 0; i < n; i++)
        has_case[g[i].c] = true;
    long i = 0;
    while (i < n) {
        long b = i;
        while (i < n && summarize_same_block(&g[i], &g[b]))
            i++;
        print_block(out, g, b, i, has_case, TABLE_DELAY);
        print_delay_empty(out, g, b, i);
        fputc('\n', out);
        if (has_removable)
            print_block(out, g, b, i, has_case, TABLE_REMOVABLE);
        else
            fprintf(out,
                    "(no removable_ratio column: a sweep file of an older cavsim; no removable "
                    "ratios)\n");
        fputc('\n', out);
        print_block(out, g, b, i, has_case, TABLE_TAIL);
        bool has_fuel = false;
        for (long k = b; k < i; k++)
            has_fuel = has_fuel || g[k].n_fuel > 0;
        if (has_fuel) {
            fputc('\n', out);
            print_block(out, g, b, i, has_case, TABLE_FUEL);
        }
        if (g[b].observer[0]) { /* a channel sweep: the estimate's error too */
            fputc('\n', out);
            print_block(out, g, b, i, has_case, TABLE_RMSE);
        }
        print_interval_blocks(out, g, b, i, has_case, has_fuel);
        if (i < n)
            fputc('\n', out);
    }
    fputs("\n" SUMMARIZE_METHOD_LINE "\n", out);
}
