/*
 * sweep_progress.c - the progress lines of a sweep (see sweep_progress.h).
 */
#define _DEFAULT_SOURCE /* clock_gettime */
#include "batch/sweep_progress.h"

#include <math.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

double sweep_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The rate as it reads best: "12.3 jobs/s" from 1 job/s up, else
 * "4.2 s/job" (slow SUMO jobs), "?" before the first job. */
void sweep_progress_rate(char *buf, size_t size, long done, double elapsed)
{
    if (done <= 0 || elapsed <= 0)
        snprintf(buf, size, "? s/job");
    else if ((double)done >= elapsed)
        snprintf(buf, size, "%.1f jobs/s", (double)done / elapsed);
    else
        snprintf(buf, size, "%.1f s/job", elapsed / (double)done);
}

void sweep_progress_duration(char *buf, size_t size, double s)
{
    if (s >= 3600)
        snprintf(buf, size, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
    else if (s >= 60)
        snprintf(buf, size, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
    else
        snprintf(buf, size, "%.0fs", s);
}

/* Whether a line is due now (time t). */
bool sweep_progress_due(const struct sweep_progress *pg, double t, bool final)
{
    if (final)
        return pg->tty || pg->done != pg->shown;
    if (pg->tty)
        return t - pg->last >= SWEEP_PROGRESS_TTY_S;
    if (pg->done == pg->shown)
        return false; /* nothing changed */
    double step = SWEEP_PROGRESS_LOG_SHARE * (double)pg->total;
    return t - pg->last >= SWEEP_PROGRESS_LOG_S || (double)(pg->done - pg->shown) >= step;
}

void sweep_progress_show(struct sweep_progress *pg, bool final)
{
    if (!pg->on)
        return;
    double t = sweep_now_s();
    if (!sweep_progress_due(pg, t, final))
        return;
    pg->last = t;
    pg->shown = pg->done;
    double el = t - pg->t0;
    char rate[32], eta[32] = "?", elapsed[32];
    sweep_progress_rate(rate, sizeof rate, pg->done, el);
    sweep_progress_duration(elapsed, sizeof elapsed, el);
    if (pg->done > 0)
        sweep_progress_duration(eta, sizeof eta,
                                el / (double)pg->done * (double)(pg->total - pg->done));
    fprintf(stderr, "%s%s: %ld/%ld jobs, %s, elapsed %s, ETA %s%s", pg->tty ? "\r" : "", pg->what,
            pg->done, pg->total, rate, elapsed, eta, pg->tty ? (final ? "\n" : "  ") : "\n");
    fflush(stderr);
}

void sweep_progress_start(struct sweep_progress *pg, const char *what, bool on, long total)
{
    pg->what = what;
    pg->on = on;
    pg->tty = isatty(STDERR_FILENO) != 0;
    pg->t0 = pg->last = sweep_now_s();
    pg->done = 0;
    pg->total = total;
    pg->shown = 0;
}
