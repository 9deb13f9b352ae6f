/*
 * safefile.c - symlink- and FIFO-safe opening of cavsim's files (safefile.h).
 *
 * Writing opens with O_NOFOLLOW (a symlink in the last component fails with
 * ELOOP) and O_NONBLOCK (a FIFO without a reader fails with ENXIO instead of
 * hanging, one with a reader opens and is refused by the fstat check), and
 * O_TRUNC is applied only after fstat has shown a regular file, so a refused
 * file is never changed.  O_NONBLOCK is cleared again before the descriptor
 * is handed out.
 */
#define _XOPEN_SOURCE 700 /* nftw */
#define _DEFAULT_SOURCE   /* mkstemp, fsync */
#include "util/safefile.h"

#include <errno.h>
#include <stdbool.h>
#include <dirent.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The reason a non-regular file is refused, for the diagnostic. */
static const char *kind_of(mode_t m)
{
    if (S_ISFIFO(m))
        return "a FIFO";
    if (S_ISDIR(m))
        return "a directory";
    if (S_ISCHR(m) || S_ISBLK(m))
        return "a device";
    if (S_ISSOCK(m))
        return "a socket";
    return "not a regular file";
}

/* Refuse fd unless it is a regular file; closes fd on refusal.  refusal is
 * the code: CAV_EIO for a file to write (the place is unusable), CAV_EINVAL
 * for one to read (the input named is bad). */
static int check_regular(int fd, const char *path, int refusal, struct diag *d)
{
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot stat: %s", strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return diag_set(d, refusal, path, 0, NULL, "refused: %s, not a regular file",
                        kind_of(st.st_mode));
    }
    return CAV_OK;
}

/* Clear O_NONBLOCK on fd (it was only there for the open). */
static int make_blocking(int fd, const char *path, struct diag *d)
{
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0) {
        int e = errno;
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot configure: %s", strerror(e));
    }
    return CAV_OK;
}

static int open_error(const char *path, int e, struct diag *d)
{
    if (e == ELOOP)
        return diag_set(d, CAV_EIO, path, 0, NULL,
                        "refused: a symlink (cavsim never writes "
                        "through one)");
    if (e == ENXIO)
        return diag_set(d, CAV_EIO, path, 0, NULL, "refused: a FIFO, not a regular file");
    if (e == EEXIST)
        return diag_set(d, CAV_EIO, path, 0, NULL, "exists already");
    return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open for writing: %s", strerror(e));
}

int safefile_open(const char *path, enum safefile_mode m, struct diag *d)
{
    if (!path || !path[0])
        return diag_set(d, CAV_EIO, "", 0, NULL, "empty file name");
    int flags = O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC;
    switch (m) {
    case SAFEFILE_TRUNCATE: flags |= O_WRONLY | O_CREAT; break;
    case SAFEFILE_APPEND: flags |= O_WRONLY | O_CREAT | O_APPEND; break;
    case SAFEFILE_EXISTING: flags |= O_RDWR; break;
    case SAFEFILE_APPEND_EXISTING: flags |= O_WRONLY | O_APPEND; break;
    case SAFEFILE_EXCLUSIVE: flags |= O_WRONLY | O_CREAT | O_EXCL; break;
    }
    int fd = open(path, flags, 0666);
    if (fd < 0)
        return open_error(path, errno, d);
    int rc = check_regular(fd, path, CAV_EIO, d);
    if (rc != CAV_OK)
        return rc;
    if ((rc = make_blocking(fd, path, d)) != CAV_OK)
        return rc;
    if (m == SAFEFILE_TRUNCATE && ftruncate(fd, 0) != 0) {
        int e = errno;
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot truncate: %s", strerror(e));
    }
    return fd;
}

static const char *stdio_mode(enum safefile_mode m)
{
    switch (m) {
    case SAFEFILE_APPEND:
    case SAFEFILE_APPEND_EXISTING: return "a";
    case SAFEFILE_EXISTING: return "r+";
    case SAFEFILE_TRUNCATE:
    case SAFEFILE_EXCLUSIVE: break;
    }
    return "w";
}

/* fdopen, closing fd on failure. */
static FILE *stream_of(int fd, const char *mode, const char *path, struct diag *d)
{
    FILE *f = fdopen(fd, mode);
    if (!f) {
        int e = errno;
        close(fd);
        diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(e));
    }
    return f;
}

FILE *safefile_fopen(const char *path, enum safefile_mode m, struct diag *d)
{
    int fd = safefile_open(path, m, d);
    return fd < 0 ? NULL : stream_of(fd, stdio_mode(m), path, d);
}

int safefile_open_read(const char *path, struct diag *d)
{
    if (!path || !path[0])
        return diag_set(d, CAV_EIO, "", 0, NULL, "empty file name");
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(errno));
    int rc = check_regular(fd, path, CAV_EINVAL, d);
    if (rc != CAV_OK)
        return rc;
    if ((rc = make_blocking(fd, path, d)) != CAV_OK)
        return rc;
    return fd;
}

FILE *safefile_fopen_read(const char *path, struct diag *d)
{
    int fd = safefile_open_read(path, d);
    return fd < 0 ? NULL : stream_of(fd, "r", path, d);
}

FILE *safefile_temp_beside(const char *path, char *tmp, size_t tmp_size, struct diag *d)
{
    if (!path || !path[0]) {
        diag_set(d, CAV_EIO, "", 0, NULL, "empty file name");
        return NULL;
    }
    int n = snprintf(tmp, tmp_size, "%s.tmp.XXXXXX", path);
    if (n < 0 || (size_t)n >= tmp_size) {
        diag_set(d, CAV_EIO, path, 0, NULL, "file name too long");
        return NULL;
    }
    int fd = mkstemp(tmp);
    if (fd < 0) {
        diag_set(d, CAV_EIO, path, 0, NULL, "cannot create a temporary beside it: %s",
                 strerror(errno));
        return NULL;
    }
    /* mkstemp makes 0600; give the file what open(..., 0666) would. */
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) != 0) {
        int e = errno;
        close(fd);
        unlink(tmp);
        diag_set(d, CAV_EIO, tmp, 0, NULL, "cannot configure: %s", strerror(e));
        return NULL;
    }
    FILE *f = stream_of(fd, "w", tmp, d);
    if (!f)
        unlink(tmp);
    return f;
}

int safefile_commit(FILE *f, const char *tmp, const char *path, struct diag *d)
{
    int failed = fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0;
    int e = errno;
    if (fclose(f) != 0 && !failed) {
        failed = 1;
        e = errno;
    }
    if (!failed && rename(tmp, path) != 0) {
        failed = 1;
        e = errno;
    }
    if (failed) {
        unlink(tmp);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot write: %s", strerror(e));
    }
    return CAV_OK;
}

int safefile_exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

int safefile_mkdirs(const char *dir, struct diag *d)
{
    return safefile_mkdirs_top(dir, NULL, 0, d);
}

int safefile_mkdirs_top(const char *dir, char *top, size_t size, struct diag *d)
{
    char buf[4096];
    if (top && size > 0)
        top[0] = '\0';
    if (!dir[0])
        return diag_set(d, CAV_EIO, NULL, 0, NULL, "empty output directory name");
    if (strlen(dir) >= sizeof buf)
        return diag_set(d, CAV_EIO, dir, 0, NULL, "path too long");
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1;; p++) {
        bool end = *p == '\0';
        if (*p == '/' || end) {
            char saved = *p;
            *p = '\0';
            if (mkdir(buf, 0777) == 0) {
                if (top && size > 0 && !top[0])
                    snprintf(top, size, "%s", buf);
            } else if (errno != EEXIST) {
                return diag_set(d, CAV_EIO, buf, 0, NULL, "cannot create directory: %s",
                                strerror(errno));
            }
            struct stat st;
            if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
                return diag_set(d, CAV_EIO, buf, 0, NULL, "not a directory");
            *p = saved;
        }
        if (end)
            break;
    }
    return CAV_OK;
}

void safefile_rmdir_parents(const char *dir, const char *top)
{
    char buf[4096];
    size_t n_top = strlen(top);
    if (!n_top || strlen(dir) >= sizeof buf)
        return;
    snprintf(buf, sizeof buf, "%s", dir);
    for (;;) {
        char *slash = strrchr(buf, '/');
        while (slash && slash > buf && slash[-1] == '/') /* a//b: one separator */
            slash--;
        if (!slash || slash == buf)
            return;
        *slash = '\0';
        if (strlen(buf) < n_top || strncmp(buf, top, n_top) != 0 || rmdir(buf) != 0 ||
            strcmp(buf, top) == 0)
            return;
    }
}

int safefile_tree_only_headers(const char *dir, int depth)
{
    DIR *dp = opendir(dir);
    if (!dp)
        return -1;
    int verdict = 1;
    struct dirent *e;
    while (verdict == 1 && (e = readdir(dp)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char path[4096];
        struct stat st;
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path ||
            lstat(path, &st) != 0) {
            verdict = -1;
        } else if (S_ISDIR(st.st_mode)) {
            verdict = depth > 0 ? safefile_tree_only_headers(path, depth - 1) : 0;
        } else if (!S_ISREG(st.st_mode)) {
            verdict = 0;
        } else {
            FILE *f = fopen(path, "rb");
            bool past_header = false, data = false;
            for (int c; f && !data && (c = getc(f)) != EOF;) {
                data = past_header; /* a byte after the first line's end */
                past_header |= c == '\n';
            }
            verdict = !f ? -1 : !data;
            if (f)
                fclose(f);
        }
    }
    closedir(dp);
    return verdict;
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    return remove(path) != 0 ? -1 : 0;
}

static int remove_below(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    return ftw->level == 0 ? 0 : remove_entry(path, st, flag, ftw);
}

int safefile_remove_contents(const char *dir, bool with_dir)
{
    return nftw(dir, with_dir ? remove_entry : remove_below, 16, FTW_DEPTH | FTW_PHYS);
}
