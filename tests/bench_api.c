/*
 * bench_api.c - a one-hour CTM run of scenarios/paper.ini (case adaptive)
 * timed through the command line (`cavsim run --out`, a process each) and
 * through the library (include/cavsim.h: open, output directory, reset,
 * run with its reference runs, close), which do the same work and write
 * the same files; then the library's stepping alone (no files, no
 * references), the figure the Python bench (tests/python/bench_api.py)
 * is set against.  Minimum and median of the repetitions (BENCH_FULL=1:
 * more of them).  The goal: the library within 10 % of the command line.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cavsim.h>

#include <cmocka.h>

#include "testutil.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void report(const char *what, double *t, int n)
{
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    printf("bench_api: %-44s min %8.2f ms, median %8.2f ms (%d runs)\n", what, 1e3 * t[0],
           1e3 * t[n / 2], n);
}

static int die(const char *what, const char *msg)
{
    fprintf(stderr, "bench_api: %s: %s\n", what, msg);
    return 1;
}

/* One library run like `cavsim run`: open, files into dir, run, close. */
static int library_run(const char *dir, const char *const *set, int n_set)
{
    char err[1200];
    cavsim_sim *sim;
    if (cavsim_open("scenarios/paper.ini", NULL, set, n_set, &sim, err, sizeof err) != CAVSIM_OK)
        return die("open", err);
    int rc = cavsim_set_output_dir(sim, dir);
    if (rc == CAVSIM_OK)
        rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL);
    if (rc == CAVSIM_OK)
        rc = cavsim_run(sim);
    if (rc != CAVSIM_OK)
        die("run", cavsim_errmsg(sim));
    cavsim_close(&sim);
    return rc != CAVSIM_OK;
}

/* The stepping of one run alone: seconds, or < 0. */
static double library_steps(const char *const *set, int n_set)
{
    char err[1200];
    cavsim_sim *sim;
    if (cavsim_open("scenarios/paper.ini", NULL, set, n_set, &sim, err, sizeof err) != CAVSIM_OK)
        return die("open", err), -1.0;
    double t0 = now_s();
    int rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL);
    while (rc == CAVSIM_OK && !cavsim_done(sim))
        rc = cavsim_step(sim);
    double t = now_s() - t0;
    cavsim_close(&sim);
    return rc == CAVSIM_OK ? t : -1.0;
}

int main(void)
{
    const char *build = getenv("BUILD");
    int reps = getenv("BENCH_FULL") && strcmp(getenv("BENCH_FULL"), "1") == 0 ? 41 : 11;
    char tmp[256], dir[400], cmd[1200];
    if (temp_dir(tmp, sizeof tmp, "bench_api") != 0)
        return die("temp", "cannot make a directory");
    const char *set[] = {"seed=30"};
    double *t = calloc((size_t)reps, sizeof *t);
    if (!t)
        return 1;
    int fail = 0;
    double *u = calloc((size_t)reps, sizeof *u);
    for (int k = 0; k < reps && !fail && u; k++) { /* interleaved: the same load on both */
        snprintf(dir, sizeof dir, "%s/cli%d", tmp, k);
        snprintf(cmd, sizeof cmd,
                 "%s/cavsim run scenarios/paper.ini --seed 30 --case adaptive --out %s "
                 "> /dev/null",
                 build && build[0] ? build : "build", dir);
        double t0 = now_s();
        fail |= system(cmd) != 0;
        t[k] = now_s() - t0;
        snprintf(dir, sizeof dir, "%s/lib%d", tmp, k);
        t0 = now_s();
        fail |= library_run(dir, set, 1);
        u[k] = now_s() - t0;
    }
    if (!fail && u) {
        printf("bench_api: paper.ini, one hour, case adaptive, seed 30, with its reference runs "
               "and every table written\n");
        report("command line (cavsim run, a process each)", t, reps);
        report("library from C (open, run, close)", u, reps);
        printf("bench_api: library / command line, by the minima: %.3f (goal: below 1.10)\n",
               u[0] / t[0]);
        for (int k = 0; k < reps && !fail; k++)
            fail |= (t[k] = library_steps(set, 1)) < 0.0;
        if (!fail)
            report("library stepping alone (no files, no refs)", t, reps);
    }
    remove_tree(tmp);
    free(t);
    free(u);
    return fail;
}
