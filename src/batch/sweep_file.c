/*
 * sweep_file.c - the output file of a sweep or merge and its lock (see
 * sweep_file.h).  Every file is opened through safefile.h.
 */
#define _DEFAULT_SOURCE /* lstat, ftruncate, pread */
#include "batch/sweep_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util/csvio.h"
#include "io/run_output.h"
#include "util/safefile.h"
#include "batch/sweep_channel.h"
#include "batch/sweep_format.h"
#include "batch/sweep_rows.h"

/* Cut a torn last line (no final '\n' or '\r') off path.  *cut gets the bytes
 * removed.  A file whose only line is torn is emptied.  CAV_OK/CAV_EIO. */
int sweep_file_cut_torn_tail(const char *path, long *cut, struct diag *d)
{
    *cut = 0;
    int fd = safefile_open(path, SAFEFILE_EXISTING, d);
    if (fd < 0)
        return CAV_EIO;
    int rc = CAV_OK;
    off_t size = lseek(fd, 0, SEEK_END);
    if (size <= 0)
        goto out;
    off_t keep = size;
    char buf[4096];
    while (keep > 0) {
        off_t from = keep > (off_t)sizeof buf ? keep - (off_t)sizeof buf : 0;
        size_t len = (size_t)(keep - from);
        if (pread(fd, buf, len, from) != (ssize_t)len) {
            rc = diag_set(d, CAV_EIO, path, 0, NULL, "read error");
            goto out;
        }
        size_t i = len; /* a line ends at LF, CRLF or a lone CR */
        while (i > 0 && buf[i - 1] != '\n' && buf[i - 1] != '\r')
            i--;
        if (i > 0) {
            keep = from + (off_t)i;
            break;
        }
        keep = from;
    }
    if (keep < size) {
        if (ftruncate(fd, keep) != 0) {
            rc = diag_set(d, CAV_EIO, path, 0, NULL, "cannot truncate: %s", strerror(errno));
            goto out;
        }
        *cut = (long)(size - keep);
    }
out:
    close(fd);
    return rc;
}

/* The kinds of the current headers, by (channel | controller << 1). */
static const enum sweep_header_kind header_kinds[4] = {
    SWEEP_HDR_CURRENT, SWEEP_HDR_CHANNEL, SWEEP_HDR_CONTROLLER, SWEEP_HDR_CHANNEL_CONTROLLER};

enum sweep_header_kind sweep_header_kind_of(const struct sweep_grid *g)
{
    return header_kinds[(sweep_grid_has_channel(g) ? 1 : 0) |
                        (sweep_grid_has_controller(g) ? 2 : 0)];
}

/* Which header path starts with, into *kind.  CAV_OK or CAV_EIO. */
int sweep_file_header(const char *path, enum sweep_header_kind *kind, struct diag *d)
{
    FILE *f = safefile_fopen_read(path, d);
    if (!f)
        return CAV_EIO;
    char line[1024];
    *kind = SWEEP_HDR_EMPTY;
    if (fgets(line, sizeof line, f)) {
        bool torn = !strpbrk(line, "\r\n") && feof(f); /* no line end before EOF */
        line[strcspn(line, "\r\n")] = '\0';
        *kind = strcmp(line, SWEEP_HEADER_V1) == 0 || strcmp(line, SWEEP_HEADER_V2) == 0
                    ? SWEEP_HDR_OLD
                    : SWEEP_HDR_FOREIGN;
        bool prefix = false; /* of a current header */
        for (int k = 0; k < 4; k++) {
            char current[SWEEP_HEADER_MAX];
            sweep_format_current(k & 1, k & 2, current);
            if (strcmp(line, current) == 0)
                *kind = header_kinds[k];
            prefix = prefix || strncmp(line, current, strlen(line)) == 0;
        }
        if (torn && prefix)
            *kind = SWEEP_HDR_EMPTY; /* the header itself was torn: nothing written yet */
    }
    fclose(f);
    return CAV_OK;
}

/* CAV_ECONFLICT naming path for a header of kind SWEEP_HDR_OLD or
 * SWEEP_HDR_FOREIGN; `doing` says what is refused ("resuming into it"). */
int sweep_file_header_refuse(const char *path, enum sweep_header_kind kind, const char *doing,
                             struct diag *d)
{
    if (kind == SWEEP_HDR_OLD)
        return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                        "a sweep file of an older format (without the columns tts_free_veh_h, "
                        "removable_ratio or fuel_kg, co2_kg, fuel_ratio, co2_ratio): not %s",
                        doing);
    return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                    "header is not that of a cavsim sweep file: not %s", doing);
}

/*
 * Mark in have[job] (bit per grid case slot) the rows present in path, read
 * by the one sweep-file reader (sweep_rows.h) against this sweep's grid and
 * plant.  Rows beyond the current run count are left alone.  A row seen
 * twice is an error: the file was not made by this program.
 */
static int scan_existing(const char *path, const struct sweep_plan *js, const char *plant,
                         unsigned *have, struct diag *d)
{
    struct sweep_rows sr;
    struct sweep_expect e = {js->g, plant};
    int rc = sweep_rows_read(&sr, path, &e, d);
    if (rc != CAV_OK)
        return rc == CAV_EPARSE ? CAV_EPARSE : rc;
    for (long r = 0; r < sr.n; r++) {
        const struct sweep_row *row = &sr.row[r];
        if (row->run >= js->runs)
            continue;
        struct sweep_job j = {row->i_gap, row->i_probe, row->i_act, row->i_chan, row->run};
        long idx = sweep_plan_index(js, j);
        if (have[idx] & (1u << row->slot)) {
            rc = diag_set(d, CAV_ECONFLICT, path, row->line, NULL,
                          "row (G %s, p_p %s, p_a %s, run %d, %s) appears twice",
                          csv_table_get(&sr.t, r, 1), csv_table_get(&sr.t, r, 2),
                          csv_table_get(&sr.t, r, 3), row->run, control_case_name(row->c));
            break;
        }
        have[idx] |= 1u << row->slot;
    }
    sweep_rows_free(&sr);
    return rc;
}

/* One try at the lock: *fd the locked descriptor, or -1 when LOCK was
 * removed (and maybe made again) between its open and its lock: a sweep
 * that created nothing it could keep removes its lock while holding it
 * (sweep_file_remove_created), so the descriptor's file must still be
 * LOCK's. */
static int lock_once(const char *lock, const char *path, int *fd_out, bool *created, struct diag *d)
{
    *fd_out = -1;
    *created = !safefile_exists(lock);
    int fd = safefile_open(lock, SAFEFILE_APPEND, d); /* no symlink, FIFO or device */
    if (fd < 0)
        return CAV_EIO;
    struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    if (fcntl(fd, F_SETLK, &fl) != 0) {
        int err = errno;
        struct flock who = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
        long holder = fcntl(fd, F_GETLK, &who) == 0 && who.l_type != F_UNLCK ? (long)who.l_pid : 0;
        close(fd);
        if (err == EAGAIN || err == EACCES)
            return diag_set(d, CAV_ECONFLICT, path, 0, NULL,
                            "in use by another cavsim (pid %ld): a sweep or merge into it is "
                            "running",
                            holder);
        return diag_set(d, CAV_EIO, lock, 0, NULL, "cannot lock: %s", strerror(err));
    }
    struct stat held, now;
    if (fstat(fd, &held) != 0 || lstat(lock, &now) != 0 || held.st_ino != now.st_ino ||
        held.st_dev != now.st_dev) {
        close(fd); /* removed under us: lock the one there now */
        return CAV_OK;
    }
    *fd_out = fd;
    return CAV_OK;
}

int sweep_file_lock(const char *path, int *fd_out, bool *created, struct diag *d)
{
    char lock[4096 + 8];
    bool made = false;
    *fd_out = -1;
    if (strlen(path) > 4096)
        return diag_set(d, CAV_EIO, path, 0, NULL, "path too long");
    snprintf(lock, sizeof lock, "%s.lock", path);
    int fd = -1;
    for (int tries = 0; fd < 0 && tries < 8; tries++) {
        int rc = lock_once(lock, path, &fd, &made, d);
        if (rc != CAV_OK)
            return rc;
    }
    if (fd < 0)
        return diag_set(d, CAV_ECONFLICT, path, 0, NULL,
                        "its lock %s keeps being removed and made again: another cavsim "
                        "is at it",
                        lock);
    char pid[32];
    int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || write(fd, pid, (size_t)n) != n) {
        /* the pid is a courtesy: the lock itself holds */
    }
    *fd_out = fd;
    if (created)
        *created = made;
    return CAV_OK;
}

void sweep_file_remove_created(const char *path, bool lock_created)
{
    char other[RUN_DIR_PATH_MAX + 8];
    unlink(path);
    sweep_meta_path(other, sizeof other, path);
    unlink(other);
    if (lock_created) { /* still held: one that opened it meanwhile finds it gone (lock_once) */
        snprintf(other, sizeof other, "%s.lock", path);
        unlink(other);
    }
}

long sweep_file_writer(const char *csv_path)
{
    char lock[RUN_DIR_PATH_MAX + 8];
    snprintf(lock, sizeof lock, "%s.lock", csv_path);
    if (!safefile_exists(lock))
        return 0;
    int fd = safefile_open_read(lock, NULL);
    if (fd < 0)
        return 0;
    struct flock who = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    long pid = fcntl(fd, F_GETLK, &who) == 0 && who.l_type != F_UNLCK ? (long)who.l_pid : 0;
    close(fd);
    return pid;
}

void sweep_file_unlock(int fd)
{
    if (fd >= 0)
        close(fd);
}

int sweep_write_all(int fd, const void *buf, size_t len)
{
    const char *p = buf;
    while (len > 0) {
        ssize_t n = write(fd, p, len);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        p += n;
        len -= (size_t)n;
    }
    return 0;
}

int sweep_file_append_job(int out_fd, const char *rows, size_t len, unsigned have, int n_slots,
                          bool torn)
{
    char *buf = malloc(len + 1);
    if (!buf)
        return -1;
    size_t n = 0, pos = 0;
    for (int k = 0; k < n_slots && pos < len; k++) {
        const char *nl = memchr(rows + pos, '\n', len - pos);
        size_t line = nl ? (size_t)(nl - (rows + pos)) + 1 : len - pos;
        if (!(have & (1u << k))) {
            memcpy(buf + n, rows + pos, line);
            n += line;
        }
        pos += line;
    }
    if (torn) { /* testing: leave half a job, not ending on a line break */
        n /= 2;
        if (n > 0 && buf[n - 1] == '\n')
            n--;
    }
    /* a failed write (full disk, file-size limit) leaves no part of the job */
    off_t before = lseek(out_fd, 0, SEEK_END);
    int rc = sweep_write_all(out_fd, buf, n);
    if (rc != 0) {
        int err = errno;
        if (before >= 0 && ftruncate(out_fd, before) != 0) {
            /* nothing more to try: a resume cuts the torn line */
        }
        errno = err;
    }
    free(buf);
    return rc;
}

int sweep_file_check_paths(const char *out, struct diag *d)
{
    if (!out || !out[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                        "the output file name is empty: name the sweep file to write");
    if (strlen(out) > RUN_DIR_PATH_MAX - 64)
        return diag_set(d, CAV_EINVAL, out, 0, NULL, "path too long");
    static const char *const ext[] = {"", ".meta", ".lock"};
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++) {
        char path[RUN_DIR_PATH_MAX];
        snprintf(path, sizeof path, "%s%s", out, ext[i]);
        struct stat st;
        if (lstat(path, &st) != 0 || S_ISREG(st.st_mode))
            continue;
        if (S_ISLNK(st.st_mode))
            return diag_set(d, CAV_EIO, path, 0, NULL,
                            "refused: a symlink (cavsim never writes through one)");
        return diag_set(d, CAV_EIO, path, 0, NULL, "refused: %s, not a regular file",
                        S_ISFIFO(st.st_mode)  ? "a FIFO"
                        : S_ISDIR(st.st_mode) ? "a directory"
                                              : "not a regular file");
    }
    return CAV_OK;
}

int sweep_file_check(const char *path, const struct sweep_plan *js, const char *plant,
                     struct sweep_meta *m, unsigned *have, struct sweep_file_state *st,
                     struct diag *d)
{
    st->kind = SWEEP_HDR_CURRENT;
    st->existed = safefile_exists(path);
    if (!st->existed)
        return CAV_OK;
    char mpath[RUN_DIR_PATH_MAX + 8];
    sweep_meta_path(mpath, sizeof mpath, path);
    struct sweep_meta *old = malloc(sizeof *old);
    if (!old)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int err = 0;
    int rc = sweep_meta_read(old, mpath, &err, d);
    if (rc == CAV_EIO && err == ENOENT)
        rc = diag_set(d, CAV_ECONFLICT, path, 0, NULL,
                      "exists without its sidecar %s: not resuming into it", mpath);
    else if (rc == CAV_EPARSE)
        rc = CAV_ECONFLICT;
    if (rc == CAV_OK)
        rc = sweep_meta_compare(old, mpath, m, "this sweep", path, false, d);
    free(old);
    if (rc == CAV_OK)
        rc = sweep_file_header(path, &st->kind, d);
    enum sweep_header_kind want = sweep_header_kind_of(js->g);
    if (rc == CAV_OK && st->kind != want && st->kind != SWEEP_HDR_EMPTY)
        rc = sweep_file_header_refuse(path, st->kind, "resuming into it (sweep into a new --out)",
                                      d);
    if (rc == CAV_OK && st->kind != SWEEP_HDR_EMPTY)
        rc = scan_existing(path, js, plant, have, d);
    return rc;
}

/* A new FILE: its sidecar m, then FILE itself with its header alone. */
int sweep_file_create(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                      struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    sweep_meta_path(mpath, sizeof mpath, path);
    int rc = sweep_meta_write(m, mpath, d);
    if (rc != CAV_OK)
        return rc;
    int fd = safefile_open(path, SAFEFILE_EXCLUSIVE, d);
    if (fd < 0)
        return CAV_EIO;
    char h[SWEEP_HEADER_MAX + 1];
    sweep_format_header(g, h);
    int err = sweep_write_all(fd, h, strlen(h)) == 0 ? 0 : errno;
    if (err && ftruncate(fd, 0) != 0) {
        /* a torn header alone is read as no header */
    }
    if (close(fd) != 0 && !err)
        err = errno;
    return err ? diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(err)) : CAV_OK;
}

/*
 * An existing file that passed every check (check_output):
 * cut a torn last line, write the header again if it was torn itself, and
 * record this call in the sidecar.
 */
int sweep_file_finish(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                      struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    sweep_meta_path(mpath, sizeof mpath, path);
    long cut;
    int rc = sweep_file_cut_torn_tail(path, &cut, d);
    if (rc != CAV_OK)
        return rc;
    if (cut > 0)
        fprintf(stderr, "cavsim: %s: dropped a torn last line (%ld bytes)\n", path, cut);
    enum sweep_header_kind kind;
    if ((rc = sweep_file_header(path, &kind, d)) != CAV_OK)
        return rc;
    if (kind == SWEEP_HDR_EMPTY) {
        int fd = safefile_open(path, SAFEFILE_APPEND_EXISTING, d);
        if (fd < 0)
            return CAV_EIO;
        char h[SWEEP_HEADER_MAX + 1];
        sweep_format_header(g, h);
        if (sweep_write_all(fd, h, strlen(h)) != 0) {
            int err = errno;
            close(fd);
            return diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(err));
        }
        if (close(fd) != 0)
            return diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(errno));
    }
    /* keep what made the file, with this call's run count and command */
    return sweep_meta_write(m, mpath, d);
}
