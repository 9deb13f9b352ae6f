/*
 * safefile.h - opening the files cavsim creates, truncates or reads, so that
 * nobody else's symlink, FIFO or device is ever written through or waited on.
 *
 * The rule (README, "Trust"): a file cavsim writes is a regular file reached
 * without following a symlink in its last component.  A symlink there, a
 * FIFO, a directory or a device is refused with one line naming the path,
 * before any byte of it changes.  Temporaries are created exclusively
 * (mkstemp: O_CREAT | O_EXCL, mode 0600 then widened to the umask's 0666) in
 * the directory of the file they will replace, so rename() is atomic.
 * Reading follows symlinks (a scenario may be a link) but refuses anything
 * that is not a regular file, and never blocks on a FIFO while checking.
 *
 * Every function returns CAV_OK (or a descriptor / stream) and fills d on
 * error with the path and the reason; nothing here prints.
 */
#ifndef CAVSIM_SAFEFILE_H
#define CAVSIM_SAFEFILE_H

#include <stdbool.h>
#include <stdio.h>
#include <sys/types.h>

#include "util/diag.h"

/* How a file is opened for writing. */
enum safefile_mode {
    SAFEFILE_TRUNCATE,        /* create or truncate (fopen's "w")                 */
    SAFEFILE_APPEND,          /* create or append (fopen's "a")                   */
    SAFEFILE_EXISTING,        /* open an existing file read-write, no create      */
    SAFEFILE_APPEND_EXISTING, /* append to an existing file, no create     */
    SAFEFILE_EXCLUSIVE        /* create a new file; it must not exist (O_EXCL)    */
};

/* Open path for writing in mode m; returns a descriptor (O_CLOEXEC, blocking)
 * or a negative cav_error (CAV_EIO) with d naming path.  A symlink as the
 * last component, a FIFO, a directory or a device is refused before the
 * file is truncated or written. */
int safefile_open(const char *path, enum safefile_mode m, struct diag *d);

/* The same as a stdio stream ("w" for TRUNCATE/EXCLUSIVE, "a" for the
 * appends, "r+" for EXISTING); NULL on error with d filled. */
FILE *safefile_fopen(const char *path, enum safefile_mode m, struct diag *d);

/* Open path for reading: symlinks are followed, but the file must be a
 * regular file (a FIFO is refused without blocking): CAV_EINVAL then, as
 * for any bad input.  Descriptor or a negative cav_error; the stream form
 * returns NULL on error. */
int safefile_open_read(const char *path, struct diag *d);
FILE *safefile_fopen_read(const char *path, struct diag *d);

/* Create a new temporary file beside path ("<path>.tmp.XXXXXX"), exclusively,
 * with the permissions a new file would get under the umask.  Its name goes
 * into tmp (tmp_size bytes).  Returns a stream open for writing, or NULL
 * with d filled.  The caller renames it over path (safefile_commit) or
 * unlinks it. */
FILE *safefile_temp_beside(const char *path, char *tmp, size_t tmp_size, struct diag *d);

/* Flush, fsync and close f (the temporary tmp), then rename tmp to path.
 * On any failure tmp is unlinked and path is left as it was; CAV_OK or
 * CAV_EIO with d filled. */
int safefile_commit(FILE *f, const char *tmp, const char *path, struct diag *d);

/* mkdir -p dir (mode 0777 under the umask); CAV_OK or CAV_EIO naming the
 * component that failed or is not a directory. */
int safefile_mkdirs(const char *dir, struct diag *d);

/* safefile_mkdirs, and the shallowest directory it made (dir itself or one
 * of its parents) into top[0..size), "" when dir was there already. */
int safefile_mkdirs_top(const char *dir, char *top, size_t size, struct diag *d);

/* Remove the parents of dir up to and including top (safefile_mkdirs_top's),
 * deepest first, each only while empty; nothing when top is "" or dir. */
void safefile_rmdir_parents(const char *dir, const char *top);

/* true if path exists as anything (a dangling symlink counts). */
int safefile_exists(const char *path);

/* Whether the tree under dir holds nothing of a result: every regular file
 * in it (at most depth levels of directories down) has at most one line,
 * a table's header.  1 yes, 0 no (a file with a data row, something that
 * is neither a file nor a directory, a tree deeper than depth), -1 when it
 * cannot be read. */
int safefile_tree_only_headers(const char *dir, int depth);

/* Remove dir's contents (files and directories, not following links) and,
 * when with_dir, dir itself.  0 or -1 (errno set; what could go is gone). */
int safefile_remove_contents(const char *dir, bool with_dir);

#endif
