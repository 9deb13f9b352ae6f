/*
 * sweep.h - `cavsim sweep`: the scenario's [sweep] grid x runs, on N forked
 * worker processes, written row by row into one resumable CSV file.
 *
 * A job is (G, p_p, p_a, run), and with channel lists in the grid (G, p_p,
 * p_a, channel point, run); a channel point is one (noise, p_loss,
 * latency_steps, observer) of their product, and every point of a run
 * shares its draw and its channel's random streams.  Its draw is made once, from the scenario's
 * parameters with gap_km = G, p_probe = p_p, p_actuator = p_a and seed
 * draw_run_seed(base seed, run), and every case of the grid runs on it
 * (none first; each case's delay ratio is against the none run of the same
 * job).  The draw also runs once with its waves removed (case none, no row
 * of its own): its TTS is every row's tts_free_veh_h, against which the
 * removable ratio is taken (experiment_removable_ratio).  Jobs are numbered
 * run-major: job = run * n_combos + combo, combo = (i_G * n_pp + i_pp) *
 * n_pa + i_pa, so adding runs keeps the numbers of the jobs already done.
 * --shard K/M takes the jobs with job % M == K - 1.  A plant that writes
 * files of its own (plant_factory.label) gets the label
 * G<G>_pp<p_p>_pa<p_a>_run<r>/<case> for each run (nowaves for the draw
 * without waves), so no two runs share a file.
 *
 * Processes (sweep_pool.h): the parent forks the workers before any plant
 * exists (one SUMO per process), hands out job numbers through a pipe per
 * worker, and is the only writer of FILE: a job's rows arrive through the
 * worker's result pipe and are appended with one write(), so FILE only ever
 * holds whole jobs, except for a torn last line if the parent itself is
 * killed mid-write.
 *
 * The parts, each in its own file, each header including only those below
 * it: sweep_format.h (the columns), sweep_channel (the channel dimension),
 * sweep_plan (job numbers <-> grid points, shards), sweep_rows (the one
 * reader of sweep files), sweep_meta (FILE.meta), sweep_file (FILE, its
 * checks and its lock), sweep_job (one job and its rows), sweep_progress,
 * sweep_pool (the worker processes), sweep_merge; this file runs a sweep.
 *
 * Resume: FILE.meta records the scenario fingerprint, the base seed, the
 * plant, the grid lists, the shard and the command line.  If FILE exists,
 * its meta must agree (else CAV_ECONFLICT), a torn last line is cut off,
 * and jobs whose rows are all there are skipped; missing rows only are
 * added.  Everything is checked before FILE.lock is taken (and again under
 * it), so a refused sweep leaves every file as it was and creates none.
 */
#ifndef CAVSIM_SWEEP_H
#define CAVSIM_SWEEP_H

#include <stdbool.h>
#include <stddef.h>

#include "util/diag.h"
#include "experiment/experiment.h"
#include "io/scenario.h"
#include "batch/sweep_format.h" /* the header, for the sweep's clients */
#include "batch/sweep_merge.h"  /* sweep_merge */
#include "batch/sweep_plan.h"   /* sweep_parse_shard */

struct sweep_options {
    const char *out_path;           /* FILE.csv; FILE.csv.meta beside it          */
    int runs;                       /* > 0: replaces grid.runs                    */
    int jobs;                       /* workers; <= 0: the online CPUs             */
    int shard_k, shard_m;           /* 1-based K of M; 1/1 is the whole sweep     */
    const struct plant_factory *pf; /* opened inside the workers only          */
    const char *command_line;       /* written to the meta file                   */
    bool progress;                  /* progress lines on stderr                   */
    bool fill_in;                   /* FILE must exist (a merged file to complete):
                                       refuse to start a sweep from nothing       */
    int stop_after_jobs;            /* testing: >= 0 writes this many jobs, then half
                                       of the next one, and _exit()s (a simulated kill) */
    double max_mb;                  /* most MB the rows this call appends, or the
                                       memory it takes before its first job, may be
                                       estimated at (SWEEP_MAX_MB by default; only the
                                       command line sets it, README "Trust")     */
};

/* The default of max_mb: 4 GB, 2.4 million times a paper run's row of
 * ~180 bytes (a 32 x 32 grid of 10^6 runs would write ~900 GB). */
#define SWEEP_MAX_MB 4096.0
/* Bytes a sweep row is estimated at: a SUMO row with fuel is ~180. */
#define SWEEP_ROW_BYTES 180.0

/* What a sweep call is estimated to take before it starts. */
struct sweep_estimate {
    long jobs;      /* jobs of this shard (done or not)                         */
    double rows;    /* rows of those jobs                                        */
    double disk_mb; /* MB they take in FILE                                      */
    double mem_mb;  /* MB held before the first job: the map of the jobs' rows in
                       FILE (4 bytes a job of the whole sweep) and FILE read whole */
};

struct sweep_report {
    long jobs_total;   /* jobs of this shard                           */
    long jobs_skipped; /* already complete in FILE                      */
    long jobs_done;    /* run and written by this call                  */
    int signal;        /* SIGINT/SIGTERM that stopped the sweep, or 0   */
};

/* Fill o with the defaults: all CPUs, shard 1/1, progress on, no stop. */
void sweep_options_default(struct sweep_options *o);

/*
 * Run (or resume) the sweep of s (checked) into o->out_path.  Returns
 * CAV_OK; CAV_EINVAL (an empty o->out_path, a grid without case none first);
 * CAV_ECONFLICT (o->fill_in and FILE does not exist, FILE from another
 * scenario/seed/plant/grid/shard, no sidecar, a foreign header, or the header of an older format
 * without tts_free_veh_h and removable_ratio); CAV_EPARSE (FILE unreadable as a sweep file);
 * CAV_EIO (also FILE, FILE.meta or FILE.lock a symlink, FIFO or other non-regular file);
 * CAV_ENOMEM; or a worker's error (e.g. CAV_EPLANT) with its diagnostic.  On SIGINT/SIGTERM the
 * workers are killed, FILE keeps every whole job, report->signal is set and CAV_EIO is returned.
 * Rows already written stay written in every case.
 */
int sweep_run(const struct scenario *s, const struct sweep_options *o, struct sweep_report *report,
              struct diag *d);

#endif
