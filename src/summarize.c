/*
 * summarize.c - medians of a sweep file (see summarize.h), on GSL's sort
 * and median.
 */
#include "summarize.h"

#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csvio.h"
#include "params.h"

struct group {
    char plant[64];
    double gap_km, p_probe, p_actuator;
    int c;            /* enum control_case */
    long n_rows;      /* runs */
    long n_ratio;     /* non-NaN ratios */
    double *ratio;    /* [n_rows] */
    double *messages; /* [n_rows] */
    double med_ratio, med_messages;
};

static int group_cmp(const void *a, const void *b)
{
    const struct group *x = a, *y = b;
    int s = strcmp(x->plant, y->plant);
    if (s)
        return s;
    if (x->p_actuator != y->p_actuator)
        return x->p_actuator < y->p_actuator ? -1 : 1;
    if (x->gap_km != y->gap_km)
        return x->gap_km < y->gap_km ? -1 : 1;
    if (x->p_probe != y->p_probe)
        return x->p_probe < y->p_probe ? -1 : 1;
    return x->c - y->c;
}

static bool near(double a, double b)
{
    return fabs(a - b) < 1e-9;
}

double summarize_paper_reduction(double gap_km, double p_probe, double p_actuator, int control_case)
{
    if (!near(gap_km, 0.5) || !near(p_actuator, 0.3))
        return NAN;
    switch (control_case) {
    case CASE_FULL: return 80.0;
    case CASE_ALL: return 72.0;
    case CASE_PREDEFINED: return near(p_probe, 0.1) ? 60.0 : NAN;
    case CASE_ADAPTIVE: return near(p_probe, 0.1) ? 65.0 : NAN;
    default: return NAN;
    }
}

/* Median of the n values v (sorted in place), NaN if n == 0. */
static double median(double *v, long n)
{
    if (n <= 0)
        return NAN;
    gsl_sort(v, 1, (size_t)n);
    return gsl_stats_median_from_sorted_data(v, 1, (size_t)n);
}

static void print_csv(FILE *out, const struct group *g, long n)
{
    struct csv_writer w;
    csv_writer_wrap(&w, out, "stdout");
    fputs(SUMMARIZE_CSV_HEADER "\n", out);
    for (long i = 0; i < n; i++) {
        double ratio = g[i].med_ratio;
        csv_field_str(&w, g[i].plant);
        csv_field_num(&w, g[i].gap_km, 15);
        csv_field_num(&w, g[i].p_probe, 15);
        csv_field_num(&w, g[i].p_actuator, 15);
        csv_field_str(&w, control_case_name((enum control_case)g[i].c));
        csv_field_int(&w, g[i].n_rows);
        csv_field_num(&w, ratio, 6);
        csv_field_num(&w, 100.0 * (1.0 - ratio), 4); /* NaN stays empty */
        csv_field_num(&w, g[i].med_messages, 15);
        csv_field_num(&w, summarize_paper_reduction(g[i].gap_km, g[i].p_probe, g[i].p_actuator,
                                                    g[i].c),
                      15);
        csv_row_end(&w);
    }
}

/* One block per (plant, p_a): a line per (G, p_p), a column per case. */
static void print_table(FILE *out, const struct group *g, long n)
{
    bool has_case[CASE_COUNT];
    memset(has_case, 0, sizeof has_case);
    for (long i = 0; i < n; i++)
        has_case[g[i].c] = true;
    long i = 0;
    while (i < n) {
        long b = i;
        while (i < n && strcmp(g[i].plant, g[b].plant) == 0 && g[i].p_actuator == g[b].p_actuator)
            i++;
        fprintf(out,
                "plant %s, p_a = %g: median delay ratio (reduction %%) [median messages "
                "per run]\n",
                g[b].plant, g[b].p_actuator);
        fprintf(out, "%6s %5s %5s", "G_km", "p_p", "runs");
        for (int c = 0; c < CASE_COUNT; c++)
            if (has_case[c])
                fprintf(out, " | %-27s", control_case_name((enum control_case)c));
        fprintf(out, " | paper's reduction\n");
        long r = b;
        while (r < i) {
            long e = r, runs = 0;
            while (e < i && g[e].gap_km == g[r].gap_km && g[e].p_probe == g[r].p_probe) {
                if (g[e].n_rows > runs)
                    runs = g[e].n_rows;
                e++;
            }
            fprintf(out, "%6g %5g %5ld", g[r].gap_km, g[r].p_probe, runs);
            char paper[128] = "";
            size_t used = 0;
            for (int c = 0; c < CASE_COUNT; c++) {
                if (!has_case[c])
                    continue;
                const struct group *x = NULL;
                for (long k = r; k < e; k++)
                    if (g[k].c == c)
                        x = &g[k];
                char cell[64] = "-";
                if (x && !isnan(x->med_ratio))
                    snprintf(cell, sizeof cell, "%.3f (%3.0f%%) [%.0f]", x->med_ratio,
                             100.0 * (1.0 - x->med_ratio), x->med_messages);
                else if (x)
                    snprintf(cell, sizeof cell, "n/a [%.0f]", x->med_messages);
                fprintf(out, " | %-27s", cell);
                double pr =
                    summarize_paper_reduction(g[r].gap_km, g[r].p_probe, g[r].p_actuator, c);
                if (!isnan(pr) && used < sizeof paper)
                    used += (size_t)snprintf(paper + used, sizeof paper - used, "%s%s ~%.0f%%",
                                             used ? ", " : "",
                                             control_case_name((enum control_case)c), pr);
            }
            fprintf(out, " | %s\n", paper);
            r = e;
        }
        if (i < n)
            fputc('\n', out);
    }
}

int summarize_file(const char *path, bool csv, FILE *out, struct diag *d)
{
    struct csv_table t;
    int rc = csv_read_table(&t, path, true, d);
    if (rc != CAV_OK)
        return rc;
    struct group *g = NULL;
    long n = 0;
    enum { C_PLANT, C_G, C_PP, C_PA, C_CASE, C_RATIO, C_MSG, N_COL };
    const char *names[N_COL] = {"plant", "G_km", "p_p", "p_a", "case", "delay_ratio", "messages"};
    int col[N_COL];
    for (int k = 0; k < N_COL; k++)
        if ((col[k] = csv_table_column(&t, names[k])) < 0) {
            rc = diag_set(d, CAV_EPARSE, path, 1, names[k], "column missing from the header");
            goto out;
        }
    g = calloc((size_t)(t.n_rows > 0 ? t.n_rows : 1), sizeof *g);
    if (!g) {
        rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
        goto out;
    }
    /* pass 1: the groups and their sizes */
    int *row_group = calloc((size_t)(t.n_rows > 0 ? t.n_rows : 1), sizeof *row_group);
    double *ratio = calloc((size_t)(t.n_rows > 0 ? t.n_rows : 1), sizeof *ratio);
    double *msg = calloc((size_t)(t.n_rows > 0 ? t.n_rows : 1), sizeof *msg);
    if (!row_group || !ratio || !msg) {
        rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
        goto out_rows;
    }
    for (long r = 0; r < t.n_rows; r++) {
        struct group key;
        memset(&key, 0, sizeof key);
        const char *plant = csv_table_get(&t, r, col[C_PLANT]);
        if (!plant[0] || strlen(plant) >= sizeof key.plant) {
            rc = diag_set(d, CAV_EPARSE, path, t.line[r], "plant", "empty or too long");
            goto out_rows;
        }
        snprintf(key.plant, sizeof key.plant, "%s", plant);
        if ((rc = csv_table_number(&t, r, col[C_G], path, &key.gap_km, d)) != CAV_OK ||
            (rc = csv_table_number(&t, r, col[C_PP], path, &key.p_probe, d)) != CAV_OK ||
            (rc = csv_table_number(&t, r, col[C_PA], path, &key.p_actuator, d)) != CAV_OK ||
            (rc = csv_table_number(&t, r, col[C_MSG], path, &msg[r], d)) != CAV_OK)
            goto out_rows;
        const char *rt = csv_table_get(&t, r, col[C_RATIO]);
        if (!rt[0])
            ratio[r] = NAN;
        else if ((rc = csv_table_number(&t, r, col[C_RATIO], path, &ratio[r], d)) != CAV_OK)
            goto out_rows;
        key.c = control_case_parse(csv_table_get(&t, r, col[C_CASE]));
        if (key.c < 0) {
            rc = diag_set(d, CAV_EPARSE, path, t.line[r], "case", "unknown case '%s'",
                          csv_table_get(&t, r, col[C_CASE]));
            goto out_rows;
        }
        long k;
        for (k = 0; k < n; k++)
            if (strcmp(g[k].plant, key.plant) == 0 && g[k].gap_km == key.gap_km &&
                g[k].p_probe == key.p_probe && g[k].p_actuator == key.p_actuator && g[k].c == key.c)
                break;
        if (k == n)
            g[n++] = key;
        g[k].n_rows++;
        row_group[r] = (int)k;
    }
    /* pass 2: the values of each group, then the medians */
    for (long k = 0; k < n; k++) {
        g[k].ratio = malloc((size_t)g[k].n_rows * sizeof(double));
        g[k].messages = malloc((size_t)g[k].n_rows * sizeof(double));
        if (!g[k].ratio || !g[k].messages) {
            rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
            goto out_rows;
        }
        g[k].n_rows = 0;
    }
    for (long r = 0; r < t.n_rows; r++) {
        struct group *x = &g[row_group[r]];
        x->messages[x->n_rows++] = msg[r];
        if (!isnan(ratio[r]))
            x->ratio[x->n_ratio++] = ratio[r];
    }
    for (long k = 0; k < n; k++) {
        g[k].med_ratio = median(g[k].ratio, g[k].n_ratio);
        g[k].med_messages = median(g[k].messages, g[k].n_rows);
    }
    qsort(g, (size_t)n, sizeof *g, group_cmp);
    if (csv)
        print_csv(out, g, n);
    else if (n == 0)
        fprintf(out, "%s: no rows\n", path);
    else
        print_table(out, g, n);
    if (fflush(out) != 0 || ferror(out))
        rc = diag_set(d, CAV_EIO, "(stdout)", 0, NULL, "write failed");
out_rows:
    free(row_group);
    free(ratio);
    free(msg);
    for (long k = 0; k < n; k++) {
        free(g[k].ratio);
        free(g[k].messages);
    }
out:
    free(g);
    csv_table_free(&t);
    return rc;
}
