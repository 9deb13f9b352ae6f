/*
 * sumo_spawn.c - children that die with cavsim (see sumo_spawn.h).
 *
 * fork + exec rather than posix_spawn: posix_spawn can neither set a
 * parent-death signal nor (before glibc 2.34's addclosefrom_np) close the
 * descriptors it does not know of.  Between fork and exec the child calls
 * only async-signal-safe functions (the parent may have threads: libsumo's
 * or SUMO's), and tells the parent through a close-on-exec pipe why exec
 * failed, if it did.
 */
#define _GNU_SOURCE /* close_range, execvpe, O_TMPFILE, mkostemp */
#include "plant/sumo_spawn.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define SPAWN_HIGH_FD 10   /* where the child parks its descriptors while it sets 0-3 up */
#define SPAWN_MAX_FD 65536 /* closed one by one where close_range is missing */

/* In the child: give the exec error to the parent and end. */
static void child_fail(int err_fd)
{
    int e = errno;
    ssize_t w = write(err_fd, &e, sizeof e);
    (void)w;
    _exit(127);
}

/* In the child, after fork: everything up to the exec (async-signal-safe
 * calls only).  Never returns. */
static void child_exec(pid_t parent, const char *file, char *const argv[], char *const envp[],
                       int out_fd, int err_w)
{
    if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0)
        child_fail(err_w);
    if (getppid() != parent) /* the parent died before the prctl */
        _exit(127);
    /* signals: all at their defaults, none blocked */
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    for (int s = 1; s < NSIG; s++)
        if (s != SIGKILL && s != SIGSTOP)
            (void)sigaction(s, &dfl, NULL); /* EINVAL for the realtime ones libc keeps */
    sigset_t none;
    sigemptyset(&none);
    (void)sigprocmask(SIG_SETMASK, &none, NULL);
    /* descriptors: park the two we keep above 0-3, then set 0, 1, 2 and 3 */
    int e = fcntl(err_w, F_DUPFD_CLOEXEC, SPAWN_HIGH_FD);
    if (e < 0)
        child_fail(err_w);
    int o = fcntl(out_fd, F_DUPFD, SPAWN_HIGH_FD);
    if (o < 0)
        child_fail(e);
    int nul = open("/dev/null", O_RDONLY);
    if (nul < 0 || dup2(nul, 0) < 0 || dup2(o, 1) < 0 || dup2(o, 2) < 0 || dup2(e, 3) < 0 ||
        fcntl(3, F_SETFD, FD_CLOEXEC) < 0)
        child_fail(e);
    if (close_range(4, ~0U, 0) != 0)
        for (int fd = 4; fd < SPAWN_MAX_FD; fd++)
            (void)close(fd);
    execvpe(file, argv, envp);
    child_fail(3);
}

pid_t sumo_spawn(const char *file, char *const argv[], char *const envp[], int out_fd)
{
    int ep[2];
    if (pipe2(ep, O_CLOEXEC) != 0)
        return -errno;
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close(ep[0]);
        close(ep[1]);
        return -e;
    }
    if (pid == 0)
        child_exec(parent, file, argv, envp, out_fd, ep[1]);
    close(ep[1]);
    int child_errno = 0;
    ssize_t n;
    do
        n = read(ep[0], &child_errno, sizeof child_errno);
    while (n < 0 && errno == EINTR);
    close(ep[0]);
    if (n == (ssize_t)sizeof child_errno) { /* exec failed: reap the child */
        while (waitpid(pid, NULL, 0) < 0 && errno == EINTR)
            ;
        return -(child_errno > 0 ? child_errno : ECHILD);
    }
    return pid;
}

int sumo_spawn_log(void)
{
    const char *dir = getenv("TMPDIR");
    if (!dir || !dir[0])
        dir = "/tmp";
    int fd = open(dir, O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd >= 0)
        return fd;
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL)
        return -errno;
    /* no O_TMPFILE here: a name for an instant */
    char path[4096];
    int n = snprintf(path, sizeof path, "%s/cavsim-sumo-XXXXXX", dir);
    if (n < 0 || (size_t)n >= sizeof path)
        return -ENAMETOOLONG;
    fd = mkostemp(path, O_CLOEXEC);
    if (fd < 0)
        return -errno;
    unlink(path);
    return fd;
}

char *sumo_spawn_log_text(int fd, size_t *len)
{
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0 || st.st_size < 0)
        return NULL;
    size_t cap = (size_t)st.st_size + 1, n = 0;
    char *buf = malloc(cap);
    if (!buf)
        return NULL;
    for (;;) {
        if (n + 1 >= cap) { /* it grew since fstat */
            char *b = realloc(buf, 2 * cap);
            if (!b) {
                free(buf);
                return NULL;
            }
            buf = b;
            cap *= 2;
        }
        ssize_t r = pread(fd, buf + n, cap - 1 - n, (off_t)n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            free(buf);
            return NULL;
        }
        if (r == 0)
            break;
        n += (size_t)r;
    }
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}
