/*
 * summarize.c - `cavsim summarize`'s entry points (see summarize.h): the
 * sweep file read (on FILE.meta's grid when there is one), a torn file
 * refused, the groups built (summarize_group.c) and printed as the options
 * ask (summarize_table.c, summarize_csv.c); the paper's reductions.
 */
#include "batch/summarize.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/summarize_group.h"
#include "batch/sweep_file.h"
#include "batch/sweep_meta.h"
#include "batch/sweep_rows.h"
#include "experiment/experiment.h"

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

/* A file whose last row is cut short is not summarized (its group would
 * count one run less): CAV_EPARSE naming the line, and how to repair it,
 * or that a running sweep (it holds the file's lock) is writing it. */
static int torn_refuse(const char *path, long line, struct diag *d)
{
    long writer = sweep_file_writer(path);
    if (writer > 0)
        return diag_set(d, CAV_EPARSE, path, line, NULL,
                        "the last row is still being written by a running sweep (pid %ld): "
                        "summarize when it has finished",
                        writer);
    return diag_set(d, CAV_EPARSE, path, line, NULL,
                    "the last row is cut short (a sweep killed while writing it): resume the "
                    "sweep with the same command, or `cavsim sweep --fill-in` after a merge, "
                    "to repair it");
}

int summarize_file(const char *path, bool csv, FILE *out, struct diag *d)
{
    const struct summarize_options o = {csv, -1, NULL};
    return summarize_file_opts(path, &o, out, d);
}

/* Print the summary of the groups g[0..n) of the sweep file path (sr) as
 * o asks. */
static void summarize_print(FILE *out, const char *path, const struct sweep_rows *sr,
                            const struct group *g, long n, const struct summarize_options *o)
{
    const struct against a = {o->against, o->against_controller};
    bool pairs = o->against >= 0 || (a.controller && a.controller[0]);
    if (pairs && o->csv)
        summarize_print_against_csv(out, g, n, &a, sr->has_channel, sr->has_controller);
    else if (o->csv)
        summarize_print_csv(out, g, n, sr->has_channel, sr->has_controller);
    else if (n == 0)
        fprintf(out, "%s: no rows\n", path);
    else if (pairs)
        summarize_print_against(out, g, n, &a);
    else
        summarize_print_table(out, g, n, sr->has_removable);
    if (!o->csv && !pairs && n > 0 && summarize_has_oracle(sr))
        summarize_print_share(out, sr); /* out of memory: the table stands without it */
}

/* Whether a group of g[0..n) is of case c (controller ctl, if named). */
static bool any_of_case(const struct group *g, long n, int c, const char *ctl)
{
    for (long k = 0; k < n; k++)
        if (ctl && ctl[0] ? strcmp(g[k].controller, ctl) == 0 : g[k].c == c)
            return true;
    return false;
}

int summarize_file_opts(const char *path, const struct summarize_options *o, FILE *out,
                        struct diag *d)
{
    /* the rows resume and merge accept: on FILE.meta's grid when there is one */
    struct sweep_grid *grid = malloc(sizeof *grid);
    if (!grid)
        return diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
    char plant[64];
    bool has_meta = false;
    int rc = sweep_file_expect(path, grid, plant, sizeof plant, &has_meta, d);
    struct sweep_expect e = {has_meta ? grid : NULL, has_meta ? plant : NULL};
    struct sweep_rows sr;
    if (rc == CAV_OK)
        rc = sweep_rows_read(&sr, path, &e, d);
    free(grid);
    if (rc != CAV_OK)
        return rc;
    if (sr.torn_line > 0) {
        rc = torn_refuse(path, sr.torn_line, d);
        sweep_rows_free(&sr);
        return rc;
    }
    struct group *g = NULL;
    long n = 0;
    const struct against a = {o->against, o->against_controller};
    bool by_controller = a.controller && a.controller[0];
    if (summarize_groups_build(&sr, &a, &g, &n) != CAV_OK) {
        rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
    } else if (by_controller && !sr.has_controller) {
        rc = diag_set(d, CAV_EPARSE, path, 1, "controller",
                      "no controller column (a sweep without sweep.controller): nothing to "
                      "compare with controller %s",
                      a.controller);
    } else if ((o->against >= 0 || by_controller) && !any_of_case(g, n, o->against, a.controller)) {
        rc = diag_set(d, CAV_EPARSE, path, 0, by_controller ? "controller" : "case",
                      "no row of %s %s to compare against", by_controller ? "controller" : "case",
                      summarize_against_name(&a));
    } else {
        summarize_print(out, path, &sr, g, n, o);
        if (fflush(out) != 0 || ferror(out))
            rc = diag_set(d, CAV_EIO, "stdout", 0, NULL, "write failed: %s", strerror(errno));
    }
    summarize_groups_free(g, n);
    sweep_rows_free(&sr);
    return rc;
}
