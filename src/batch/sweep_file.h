/*
 * sweep_file.h - the output file of a sweep or merge and its lock: which
 * files may be written (no symlink, FIFO or device in place of FILE,
 * FILE.meta, FILE.lock), the checks of an existing FILE before anything is
 * changed, creating FILE, cutting a torn last line, appending a job's rows
 * whole, and the lock that keeps a second sweep or merge out.
 *
 * The order a caller keeps (sweep_run, sweep_merge): sweep_file_check_paths,
 * sweep_file_check (read-only), sweep_file_lock, sweep_file_check again
 * under the lock, then sweep_file_create or sweep_file_finish.  So a
 * refused sweep changes no file and creates no FILE.lock or FILE.meta.
 */
#ifndef CAVSIM_SWEEP_FILE_H
#define CAVSIM_SWEEP_FILE_H

#include <stdbool.h>
#include <stddef.h>
#include <sys/types.h>

#include "util/diag.h"
#include "batch/sweep_meta.h"
#include "batch/sweep_plan.h"

/* What the first line of a file is. */
enum sweep_header_kind {
    SWEEP_HDR_EMPTY,              /* no bytes at all                         */
    SWEEP_HDR_CURRENT,            /* exactly sweep_format_current(false)      */
    SWEEP_HDR_CHANNEL,            /* sweep_format_current(true, false)         */
    SWEEP_HDR_CONTROLLER,         /* sweep_format_current(false, true)  */
    SWEEP_HDR_CHANNEL_CONTROLLER, /* sweep_format_current(true, true)   */
    SWEEP_HDR_OLD,                /* SWEEP_HEADER_V1 or _V2: a sweep of an older cavsim */
    SWEEP_HDR_FOREIGN,            /* anything else                           */
};

/* What sweep_file_check found. */
struct sweep_file_state {
    bool existed;                /* FILE was there                        */
    enum sweep_header_kind kind; /* its header (SWEEP_HDR_CURRENT if new) */
};

/*
 * The files a sweep or merge into out writes: out, out.meta and out.lock.
 * Refused before any of them is touched: an empty name (CAV_EINVAL), a
 * name too long, and any of them that exists as anything but a regular
 * file (a symlink, even a dangling one, a FIFO, a directory, a device:
 * CAV_EIO naming it, as safefile.h refuses it when opening).
 */
int sweep_file_check_paths(const char *out, struct diag *d);

/*
 * Read-only: if FILE (path) exists, its sidecar must agree with m, its
 * header be this sweep's (or torn/empty), and its rows be rows of plan js
 * and plant; each row present is marked in have[job] (a bit per case slot;
 * have must be all zero on entry: the caller clears it, so a new FILE
 * touches none of its n_jobs entries).  Rows of runs beyond js->runs are left alone; a
 * row seen twice is CAV_ECONFLICT.  Nothing is changed.
 */
int sweep_file_check(const char *path, const struct sweep_plan *js, const char *plant,
                     struct sweep_meta *m, unsigned *have, struct sweep_file_state *st,
                     struct diag *d);

/* A new FILE: its sidecar m, then FILE itself (exclusively) with its header
 * alone.  CAV_OK or CAV_EIO. */
int sweep_file_create(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                      struct diag *d);

/* An existing FILE that passed sweep_file_check: cut a torn last line
 * (reported on stderr), write the header again if it was torn itself, and
 * record this call (m) in the sidecar. */
int sweep_file_finish(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                      struct diag *d);

/* Cut a torn last line (no final '\n' or '\r') off path.  *cut gets the
 * bytes removed.  A file whose only line is torn is emptied.  CAV_OK or
 * CAV_EIO. */
int sweep_file_cut_torn_tail(const char *path, long *cut, struct diag *d);

/* The header kind a sweep of grid g writes. */
enum sweep_header_kind sweep_header_kind_of(const struct sweep_grid *g);

/* Which header path starts with, into *kind.  CAV_OK or CAV_EIO. */
int sweep_file_header(const char *path, enum sweep_header_kind *kind, struct diag *d);

/* CAV_ECONFLICT naming path for a header of kind SWEEP_HDR_OLD or
 * SWEEP_HDR_FOREIGN; `doing` says what is refused ("resuming into it"). */
int sweep_file_header_refuse(const char *path, enum sweep_header_kind kind, const char *doing,
                             struct diag *d);

/*
 * Take the lock of the output path: an fcntl write lock on PATH.lock (kept
 * on disk; it holds the pid of the last holder).  A second sweep or merge
 * into the same file is refused, naming the holder.  The lock goes with the
 * process (or sweep_file_unlock); forked workers do not hold it.  *fd gets
 * the lock's descriptor (-1 on error); *created (NULL: not asked) whether
 * this call made PATH.lock.  A lock removed between its open and its lock
 * (sweep_file_remove_created) is opened again.  CAV_OK, CAV_ECONFLICT
 * (held) or CAV_EIO.
 */
int sweep_file_lock(const char *path, int *fd, bool *created, struct diag *d);

/* Remove PATH and PATH.meta, which this call created (sweep_file_create)
 * and wrote no row to, and PATH.lock if lock_created, the lock still held:
 * a sweep refused at its first job leaves nothing behind. */
void sweep_file_remove_created(const char *path, bool lock_created);
void sweep_file_unlock(int fd);

/* The pid of the cavsim that holds the lock of csv_path (a sweep or merge
 * writing it now), or 0. */
long sweep_file_writer(const char *csv_path);

/*
 * Append the rows of a job whose case slot is not yet in have (the whole
 * job, normally) to out_fd with one write().  rows holds one line per slot.
 * If the write fails, the file is cut back to where it ended: it keeps
 * whole jobs.  torn (testing) writes half of it.  -1 with errno on failure.
 */
int sweep_file_append_job(int out_fd, const char *rows, size_t len, unsigned have, int n_slots,
                          bool torn);

/* write() all of buf, again after EINTR; 0, or -1 with errno. */
int sweep_write_all(int fd, const void *buf, size_t len);

#endif
