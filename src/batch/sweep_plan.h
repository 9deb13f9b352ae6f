/*
 * sweep_plan.h - the job plan of a sweep: which grid point and run a job
 * number is, and back, and the shard a job belongs to.
 *
 * A job is (G, p_p, p_a, channel point, run).  Jobs are numbered run-major:
 * job = run * n_combos + combo, combo = ((i_G * n_pp + i_pp) * n_pa + i_pa)
 * * n_chan + i_chan, so adding runs keeps the numbers of the jobs already
 * done, and a grid without a channel dimension (n_chan 1) numbers its jobs
 * as before it existed.  --shard K/M takes the jobs with job % M == K - 1.
 * A plan is read-only once made and points at the grid it was made from.
 */
#ifndef CAVSIM_SWEEP_PLAN_H
#define CAVSIM_SWEEP_PLAN_H

#include "util/diag.h"
#include "io/scenario.h"
#include "batch/sweep_format.h"

struct sweep_plan {
    const struct sweep_grid *g; /* not owned                         */
    int runs;                   /* draws per grid point              */
    long n_chan;                /* channel points per (G, p_p, p_a)  */
    long n_combos;              /* grid points (with the channel)    */
    long n_jobs;                /* n_combos * runs                   */
};

/* One job: its indices on the grid's lists and its run. */
struct sweep_job {
    int i_gap, i_probe, i_act, i_chan, run;
};

/* The plan of grid g with `runs` runs. */
void sweep_plan_init(struct sweep_plan *js, const struct sweep_grid *g, int runs);

/* Job number index (0 <= index < n_jobs) as grid indices and run. */
struct sweep_job sweep_plan_job(const struct sweep_plan *js, long index);

/* The number of job j; the inverse of sweep_plan_job. */
long sweep_plan_index(const struct sweep_plan *js, struct sweep_job j);

/* Whether job number index is in shard k of m (1-based). */
int sweep_plan_in_shard(long index, int k, int m);

/* Jobs of shard k of m (1-based) among n_jobs. */
long sweep_plan_shard_jobs(long n_jobs, int k, int m);

/*
 * The jobs a sweep call still has to run, handed out in job order without
 * a list (a sweep of 10^9 jobs needs none): those of shard k of m whose
 * case slots are not all set in have[job] (all: every slot's bit).
 * sweep_todo_next() returns the next such job and moves past it, or -1.
 */
struct sweep_todo {
    const unsigned *have; /* [n_jobs], not owned */
    unsigned all;
    long n_jobs, next; /* next: the next job to look at */
    int m;
};
void sweep_todo_init(struct sweep_todo *t, const unsigned *have, unsigned all, long n_jobs, int k,
                     int m);
long sweep_todo_peek(const struct sweep_todo *t); /* the next job, -1 if none: not taken */
long sweep_todo_next(struct sweep_todo *t);

/* Parse "K/M" (1 <= K <= M <= 10^6).  CAV_OK or CAV_EPARSE. */
int sweep_parse_shard(const char *text, int *k, int *m, struct diag *d);

/* The header line of a sweep file of grid g, with its line break. */
void sweep_format_header(const struct sweep_grid *g, char buf[SWEEP_HEADER_MAX + 1]);

#endif
