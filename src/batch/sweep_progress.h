/*
 * sweep_progress.h - the progress lines of a sweep on stderr.
 *
 * On a terminal: one line, rewritten at most every SWEEP_PROGRESS_TTY_S
 * seconds.  Otherwise (a log file, a Slurm task's output): a line only when
 * a job finished since the last one, and then at most every
 * SWEEP_PROGRESS_LOG_S seconds unless another SWEEP_PROGRESS_LOG_SHARE of
 * the jobs finished; the final line always.  So a log gets at most about
 * 1 / SWEEP_PROGRESS_LOG_SHARE lines plus one every SWEEP_PROGRESS_LOG_S
 * seconds, and never more lines than finished jobs.
 */
#ifndef CAVSIM_SWEEP_PROGRESS_H
#define CAVSIM_SWEEP_PROGRESS_H

#include <stdbool.h>
#include <stddef.h>

#define SWEEP_PROGRESS_TTY_S 0.25
#define SWEEP_PROGRESS_LOG_S 30.0
#define SWEEP_PROGRESS_LOG_SHARE 0.1

struct sweep_progress {
    const char *what; /* the command, first on each line     */
    bool on, tty;
    double t0, last;  /* start, time of the last line (s)     */
    long done, total; /* jobs finished by this call, to run   */
    long shown;       /* done at the last line, -1 before any */
};

/* Start pg at the time now: lines "WHAT: done/total jobs, ..." when on,
 * as on a terminal when stderr is one; total jobs to run. */
void sweep_progress_start(struct sweep_progress *pg, const char *what, bool on, long total);

/* Whether a line is due at time t (s, the clock of now_s) by the policy
 * above; final: the last line of the sweep. */
bool sweep_progress_due(const struct sweep_progress *pg, double t, bool final);

/* Print a line on stderr if one is due now. */
void sweep_progress_show(struct sweep_progress *pg, bool final);

/* The rate as it reads best: "12.3 jobs/s" from 1 job/s up, else
 * "4.2 s/job" (slow SUMO jobs), "? s/job" before the first job. */
void sweep_progress_rate(char *buf, size_t size, long done, double elapsed);

/* A duration as "42s", "3m07s" or "2h05m". */
void sweep_progress_duration(char *buf, size_t size, double s);

/* The monotonic clock, s. */
double sweep_now_s(void);

#endif
