/*
 * sweep.c - the parallel, resumable Monte Carlo sweep (see sweep.h): a
 * sweep is a short sequence of named steps over the parts below it.
 *
 *   state_init    check the grid, plan the jobs, make this call's sidecar
 *   open_output   check FILE, take its lock, check again, create or repair it
 *   plan_todo     the jobs of this shard not yet whole in FILE
 *   run_jobs      the worker pool: each finished job's rows appended whole
 *
 * A sweep that created FILE and fails before its first job is written (a
 * plant that will not open) removes what it created.
 */
#define _DEFAULT_SOURCE /* sysconf */
#include "batch/sweep.h"

#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "control/controller.h"
#include "plant/plant_ctm.h"
#include "util/stop_signal.h"
#include "util/safefile.h"
#include "batch/sweep_file.h"
#include "batch/sweep_meta.h"
#include "batch/sweep_pool.h"
#include "batch/sweep_progress.h"

/* What one call of sweep_run works with. */
struct sweep_state {
    struct sweep_plan js;
    struct sweep_meta *m;   /* this call's sidecar                  */
    unsigned *have;         /* [n_jobs]: case slots already in FILE */
    struct sweep_todo todo; /* the jobs to run, n_todo of them     */
    long n_todo;
    struct sweep_estimate est;
    int lock_fd, out_fd; /* -1: not open                          */
    bool created;        /* this call created FILE and FILE.meta   */
    bool lock_created;   /* ... and FILE.lock                      */
};

void sweep_options_default(struct sweep_options *o)
{
    memset(o, 0, sizeof *o);
    o->shard_k = o->shard_m = 1;
    o->progress = true;
    o->stop_after_jobs = -1;
    o->pf = &plant_ctm_factory;
}

/* The size of this call of a sweep, and its refusal past o->max_mb
 * (before anything is allocated): rows of the shard's jobs at
 * SWEEP_ROW_BYTES each, and the memory of the job map and of FILE read. */
static int estimate(struct sweep_state *st, const struct scenario *s, const struct sweep_options *o,
                    struct diag *d)
{
    struct sweep_estimate *e = &st->est;
    double max_mb = o->max_mb > 0.0 ? o->max_mb : SWEEP_MAX_MB;
    e->jobs = sweep_plan_shard_jobs(st->js.n_jobs, o->shard_k, o->shard_m);
    e->rows = (double)e->jobs * s->grid.n_cases;
    e->disk_mb = e->rows * SWEEP_ROW_BYTES / 1e6;
    struct stat sb;
    double file_mb = o->out_path && stat(o->out_path, &sb) == 0 ? (double)sb.st_size / 1e6 : 0.0;
    e->mem_mb = (double)st->js.n_jobs * sizeof *st->have / 1e6 + 3.0 * file_mb;
    if (e->disk_mb <= max_mb && e->mem_mb <= max_mb && st->js.n_jobs <= INT32_MAX)
        return CAV_OK;
    return diag_set(d, CAV_EINVAL, s->path, 0, "runs",
                    "%ld jobs x %d cases = %.3g rows, ~%.3g MB on disk and ~%.3g MB of memory "
                    "before the first job: more than %g MB (--max-sweep-mb on the command line "
                    "raises it; or fewer runs, grid values, or a --shard)",
                    e->jobs, s->grid.n_cases, e->rows, e->disk_mb, e->mem_mb, max_mb);
}

/* Check the grid of s, plan its jobs and allocate st (which the caller
 * releases with state_release, also on error). */
static int state_init(struct sweep_state *st, const struct scenario *s,
                      const struct sweep_options *o, const char *plant, struct diag *d)
{
    memset(st, 0, sizeof *st);
    st->lock_fd = st->out_fd = -1;
    int runs = o->runs > 0 ? o->runs : s->grid.runs;
    if (s->grid.n_cases < 1 || s->grid.cases[0] != CASE_NONE)
        return diag_set(d, CAV_EINVAL, s->path, 0, "cases", "the sweep needs case none, first");
    if (s->grid.n_cases > 31)
        return diag_set(d, CAV_EINVAL, s->path, 0, "cases", "too many cases");
    sweep_plan_init(&st->js, &s->grid, runs);
    int rc = estimate(st, s, o, d);
    if (rc != CAV_OK)
        return rc;
    st->m = malloc(sizeof *st->m);
    st->have = calloc((size_t)st->js.n_jobs, sizeof *st->have);
    if (!st->m || !st->have)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for %ld jobs", st->js.n_jobs);
    sweep_meta_make(st->m, s, plant, runs, o->shard_k, o->shard_m, o->command_line);
    return CAV_OK;
}

static void state_release(struct sweep_state *st)
{
    sweep_file_unlock(st->lock_fd);
    free(st->m);
    free(st->have);
}

/* Every controller of the sweep can run on pf's plant (before any file). */
static int check_controllers(const struct scenario *s, const struct plant_factory *pf,
                             struct diag *d)
{
    if (s->grid.n_controller == 0)
        return controller_check_plant(&s->p, pf->name, pf->has_local_view, d);
    struct params p;
    for (int k = 0; k < s->grid.n_controller; k++) {
        int rc = scenario_controller_params(s, s->grid.controller[k], &p, d);
        if (rc == CAV_OK)
            rc = controller_check_plant(&p, pf->name, pf->has_local_view, d);
        if (rc != CAV_OK)
            return rc;
    }
    return CAV_OK;
}

/* FILE ready to append to, under its lock: everything checked first (a
 * refused sweep creates no file), then locked and checked again (another
 * cavsim may have been at it), then created or its torn tail cut. */
static int open_output(const struct sweep_options *o, const char *plant, struct sweep_state *st,
                       struct diag *d)
{
    int rc = sweep_file_check_paths(o->out_path, d);
    if (rc != CAV_OK)
        return rc;
    if (o->fill_in && !safefile_exists(o->out_path))
        return diag_set(d, CAV_ECONFLICT, o->out_path, 0, "--fill-in",
                        "%s: nothing to fill in (merge the shards into it first, or drop "
                        "--fill-in to run the whole sweep)",
                        strerror(ENOENT));
    struct sweep_file_state fs;
    const char *path = o->out_path;
    if ((rc = sweep_file_check(path, &st->js, plant, st->m, st->have, &fs, d)) != CAV_OK ||
        (rc = sweep_file_lock(path, &st->lock_fd, &st->lock_created, d)) != CAV_OK)
        return rc;
    if (fs.existed) /* read once: again from nothing, under the lock */
        memset(st->have, 0, (size_t)st->js.n_jobs * sizeof *st->have);
    if ((rc = sweep_file_check(path, &st->js, plant, st->m, st->have, &fs, d)) != CAV_OK)
        return rc;
    if (fs.existed)
        return sweep_file_finish(path, st->js.g, st->m, d);
    st->created = true;
    return sweep_file_create(path, st->js.g, st->m, d);
}

/* The jobs of this shard whose rows are not all in FILE, into st->todo. */
static void plan_todo(const struct sweep_options *o, struct sweep_state *st,
                      struct sweep_report *report)
{
    const unsigned all = (1u << st->js.g->n_cases) - 1u;
    st->n_todo = 0;
    for (long j = o->shard_k - 1; j < st->js.n_jobs; j += o->shard_m) {
        report->jobs_total++;
        if ((st->have[j] & all) == all)
            report->jobs_skipped++;
        else
            st->n_todo++;
    }
    sweep_todo_init(&st->todo, st->have, all, st->js.n_jobs, o->shard_k, o->shard_m);
}

/* Workers: o->jobs, or the online CPUs; no more than the jobs to run. */
static int workers_for(const struct sweep_options *o, long n_todo)
{
    long n_cpu = sysconf(_SC_NPROCESSORS_ONLN);
    int n = o->jobs > 0 ? o->jobs : (n_cpu > 0 ? (int)n_cpu : 1);
    return n > n_todo ? (int)n_todo : n;
}

/* Append a finished job's rows to FILE (those not there yet) and give its
 * worker the next job.  The test hook stop_after_jobs writes half a job
 * and dies here like a killed process. */
static int write_job(struct sweep_pool *pool, const struct sweep_options *o, struct sweep_state *st,
                     struct sweep_result *res, struct sweep_report *report, struct diag *d)
{
    bool torn = o->stop_after_jobs >= 0 && report->jobs_done >= o->stop_after_jobs;
    int rc = CAV_OK;
    if (sweep_file_append_job(st->out_fd, res->rows, res->len, st->have[res->job],
                              st->js.g->n_cases, torn) != 0)
        rc = diag_set(d, CAV_EIO, o->out_path, 0, NULL, "write failed: %s", strerror(errno));
    free(res->rows);
    if (rc != CAV_OK)
        return rc;
    if (torn) { /* testing: die like a killed process, mid-file */
        sweep_pool_kill(pool);
        _exit(99);
    }
    report->jobs_done++;
    sweep_pool_feed(pool, res->worker);
    return CAV_OK;
}

/* Until every job is written, a job fails or a signal comes. */
static int collect(struct sweep_pool *pool, const struct sweep_options *o, struct sweep_state *st,
                   struct sweep_report *report, struct diag *d)
{
    struct sweep_progress pg;
    sweep_progress_start(&pg, "sweep", o->progress, st->n_todo);
    int rc = CAV_OK;
    while (report->jobs_done < st->n_todo && rc == CAV_OK && !stop_signal_caught()) {
        struct sweep_result res;
        rc = sweep_pool_wait(pool, &res, d);
        if (rc == CAV_OK && res.worker >= 0)
            rc = write_job(pool, o, st, &res, report, d);
        pg.done = report->jobs_done;
        sweep_progress_show(&pg, false);
    }
    if (stop_signal_caught()) {
        report->signal = stop_signal_caught();
        rc = diag_set(d, CAV_EIO, o->out_path, 0, NULL,
                      "interrupted by signal %d after %ld jobs; run the same command to resume",
                      report->signal, report->jobs_done);
    }
    sweep_progress_show(&pg, true);
    return rc;
}

/* Run st->todo on n_workers workers, appending to FILE. */
static int run_jobs(const struct scenario *s, const struct sweep_options *o,
                    const struct plant_factory *pf, struct sweep_state *st, int n_workers,
                    struct sweep_report *report, struct diag *d)
{
    st->out_fd = safefile_open(o->out_path, SAFEFILE_APPEND_EXISTING, d);
    if (st->out_fd < 0)
        return CAV_EIO;
    /* signals: the parent stops cleanly; a closed pipe is an error, not death */
    struct stop_signal_saved saved;
    stop_signal_catch(&saved, true); /* a closed pipe: an error, not death */
    struct sweep_pool pool;
    int rc = sweep_pool_start(&pool, n_workers, s, &st->js, pf, &st->todo, st->out_fd, d);
    if (rc == CAV_OK) {
        rc = collect(&pool, o, st, report, d);
        sweep_pool_stop(&pool, rc == CAV_OK ? 0 : SIGTERM);
    }
    if (close(st->out_fd) != 0 && rc == CAV_OK)
        rc = diag_set(d, CAV_EIO, o->out_path, 0, NULL, "write failed: %s", strerror(errno));
    st->out_fd = -1;
    stop_signal_restore(&saved);
    return rc;
}

int sweep_run(const struct scenario *s, const struct sweep_options *o, struct sweep_report *report,
              struct diag *d)
{
    memset(report, 0, sizeof *report);
    const struct plant_factory *pf = o->pf ? o->pf : &plant_ctm_factory;
    struct sweep_state st;
    int rc = state_init(&st, s, o, pf->name, d);
    if (rc == CAV_OK)
        rc = check_controllers(s, pf, d);
    if (rc == CAV_OK)
        rc = open_output(o, pf->name, &st, d);
    if (rc == CAV_OK) {
        plan_todo(o, &st, report);
        int n_workers = workers_for(o, st.n_todo);
        if (o->progress)
            fprintf(stderr,
                    "sweep: %ld jobs x %d cases (shard %d/%d), %ld already in %s, %ld to run on "
                    "%d worker%s; estimated %.3g rows, ~%.3g MB on disk, ~%.3g MB of memory\n",
                    report->jobs_total, s->grid.n_cases, o->shard_k, o->shard_m,
                    report->jobs_skipped, o->out_path, st.n_todo, n_workers,
                    n_workers == 1 ? "" : "s", st.est.rows, st.est.disk_mb, st.est.mem_mb);
        if (st.n_todo > 0)
            rc = run_jobs(s, o, pf, &st, n_workers, report, d);
    }
    if (rc != CAV_OK && st.created && report->jobs_done == 0) /* refused: nothing behind */
        sweep_file_remove_created(o->out_path, st.lock_created);
    state_release(&st);
    return rc;
}
