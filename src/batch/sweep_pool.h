/*
 * sweep_pool.h - the worker processes of a sweep.
 *
 * The parent forks the workers before any plant exists (one SUMO per
 * process) and hands out job numbers through a pipe per worker, a few
 * ahead (SWEEP_JOBS_AHEAD); a worker runs each job (sweep_job_run) and
 * sends its rows, or its diagnostic, back through its result pipe, until
 * its job pipe closes.  Every pipe is close-on-exec, so a program a worker
 * starts (sumo) holds none of them, and a worker that dies is seen at once
 * (its result pipe ends) and named.  The caller owns the loop:
 *
 *   sweep_pool_start(&pool, ...);
 *   while (jobs left) {
 *       sweep_pool_wait(&pool, &res, d);    a finished job, or nothing yet
 *       ... write res.rows ...
 *       sweep_pool_feed(&pool, res.worker);  its next job
 *   }
 *   sweep_pool_stop(&pool, 0 or SIGTERM);
 *
 * Signals: the sweep notes SIGINT and SIGTERM (util/stop_signal:
 * stop_signal_caught()) instead of ending the parent, and a closed pipe an
 * error instead of SIGPIPE; the workers get the default actions back.
 */
#ifndef CAVSIM_SWEEP_POOL_H
#define CAVSIM_SWEEP_POOL_H

#include <poll.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "util/diag.h"
#include "experiment/experiment.h"
#include "io/scenario.h"
#include "batch/sweep_plan.h"

#define SWEEP_JOBS_AHEAD 2 /* job numbers queued at a worker */

struct sweep_worker {
    pid_t pid;
    int job_fd;    /* parent writes job numbers; -1 once closed */
    int result_fd; /* parent reads results; -1 once at EOF      */
    int queued;    /* jobs sent and not yet answered            */
};

struct sweep_pool {
    struct sweep_worker *ws; /* [n] */
    struct pollfd *pfd;      /* [n], for sweep_pool_wait */
    int n;
    struct sweep_todo *todo; /* the jobs to hand out, not owned */
    long group;              /* jobs sent together (sweep_job_group) */
};

/* A finished job, from sweep_pool_wait. */
struct sweep_result {
    int worker;  /* its index, -1: nothing finished yet (poll again) */
    int32_t job; /* the job number                                   */
    char *rows;  /* its rows, one line per case slot; the caller frees */
    size_t len;  /* bytes of rows                                    */
};

/*
 * Fork n workers for the jobs of todo (plan js, scenario s, plants
 * from pf) and send each its first jobs.  close_fd (>= 0) is closed in
 * every worker (the output file).  CAV_OK, or CAV_EIO / CAV_ENOMEM with the
 * workers already started stopped again.
 */
int sweep_pool_start(struct sweep_pool *pool, int n, const struct scenario *s,
                     const struct sweep_plan *js, const struct plant_factory *pf,
                     struct sweep_todo *todo, int close_fd, struct diag *d);

/*
 * Wait up to a second for a finished job: CAV_OK with *res filled
 * (res->worker -1 if none finished, a worker finished its share, or a
 * signal came).  A job's error is returned with the worker's diagnostic;
 * a worker that died or exited with jobs pending is CAV_EPLANT naming it.
 */
int sweep_pool_wait(struct sweep_pool *pool, struct sweep_result *res, struct diag *d);

/* Send worker w its next job, or close its job pipe when none is left. */
void sweep_pool_feed(struct sweep_pool *pool, int w);

/* Close every job pipe, send sig to each worker (0: none, they finish the
 * jobs they have), wait for all, free the pool. */
void sweep_pool_stop(struct sweep_pool *pool, int sig);

/* SIGKILL every worker (the test hook that simulates a killed sweep). */
void sweep_pool_kill(struct sweep_pool *pool);

#endif
