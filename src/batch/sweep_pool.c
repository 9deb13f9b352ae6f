/*
 * sweep_pool.c - the worker processes of a sweep (see sweep_pool.h).
 *
 * Messages on a result pipe: struct msg_head, then head.len bytes: the
 * job's rows, one line per case in grid order, or the formatted diagnostic
 * when head.code < 0.
 */
#define _GNU_SOURCE /* pipe2; kill, open_memstream, sigaction */
#include "batch/sweep_pool.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "util/csvio.h"
#include "batch/sweep_file.h"
#include "batch/sweep_job.h"
#include "util/stop_signal.h"

struct msg_head {
    int32_t job;
    int32_t code; /* CAV_OK, or the error of the job */
    uint32_t len; /* bytes that follow               */
};

/* Read exactly len bytes; 0 on success, 1 on EOF before any byte, -1 error. */
static int read_all(int fd, void *buf, size_t len)
{
    char *p = buf;
    size_t got = 0;
    while (got < len) {
        ssize_t n = read(fd, p + got, len - got);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        if (n == 0)
            return got == 0 ? 1 : -1;
        got += (size_t)n;
    }
    return 0;
}

static int send_msg(int fd, int32_t job, int32_t code, const char *data, size_t len)
{
    struct msg_head h = {job, code, (uint32_t)len};
    if (sweep_write_all(fd, &h, sizeof h) != 0)
        return -1;
    return len ? sweep_write_all(fd, data, len) : 0;
}

/* Run job idx into a memory buffer (*buf, *len: the caller frees). */
static int worker_run_one(const struct scenario *s, const struct sweep_plan *js,
                          const struct plant_factory *pf, int32_t idx, struct sweep_reuse *reuse,
                          char **buf, size_t *len, struct diag *d)
{
    FILE *mem = open_memstream(buf, len);
    if (!mem)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory in a worker");
    struct csv_writer w;
    csv_writer_wrap(&w, mem, "(rows)");
    int rc = sweep_job_run(s, js, pf, idx, reuse, &w, d);
    if (rc == CAV_OK && (fflush(mem) != 0 || w.failed))
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory in a worker");
    fclose(mem);
    return rc;
}

/* The worker process's body; never returns. */
static void worker_main(const struct scenario *s, const struct sweep_plan *js,
                        const struct plant_factory *pf, int job_fd, int result_fd)
{
    int32_t idx;
    int status = 0;
    struct sweep_reuse *reuse = sweep_job_reuse_new(pf, js);
    while (read_all(job_fd, &idx, sizeof idx) == 0) {
        char *buf = NULL;
        size_t len = 0;
        struct diag d;
        diag_clear(&d);
        int rc = worker_run_one(s, js, pf, idx, reuse, &buf, &len, &d);
        int sent;
        if (rc == CAV_OK) {
            sent = send_msg(result_fd, idx, CAV_OK, buf, len);
        } else {
            char text[1024];
            diag_format(&d, text, sizeof text);
            sent = send_msg(result_fd, idx, rc, text, strlen(text));
            status = 1;
        }
        free(buf);
        if (sent != 0 || rc != CAV_OK)
            break;
    }
    free(reuse);
    _exit(status);
}

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

static int send_job(struct sweep_worker *w, int32_t idx)
{
    if (sweep_write_all(w->job_fd, &idx, sizeof idx) != 0)
        return -1;
    w->queued++;
    return 0;
}

/* The next job to worker w, with the jobs after it of its group
 * (sweep_job_group: they reuse its uncontrolled runs in that worker). */
static void send_group(struct sweep_pool *pool, struct sweep_worker *w)
{
    long group = sweep_todo_peek(pool->todo) / pool->group;
    long j;
    while ((j = sweep_todo_peek(pool->todo)) >= 0 && j / pool->group == group &&
           send_job(w, (int32_t)j) == 0)
        sweep_todo_next(pool->todo);
}

/* Fork worker i with its two pipes (close-on-exec: a sumo it starts
 * inherits neither). */
static int fork_worker(struct sweep_pool *pool, int i, const struct scenario *s,
                       const struct sweep_plan *js, const struct plant_factory *pf,
                       int close_in_child, struct diag *d)
{
    int jp[2], rp[2];
    if (pipe2(jp, O_CLOEXEC) != 0)
        return diag_set(d, CAV_EIO, NULL, 0, NULL, "pipe: %s", strerror(errno));
    if (pipe2(rp, O_CLOEXEC) != 0) {
        close(jp[0]), close(jp[1]);
        return diag_set(d, CAV_EIO, NULL, 0, NULL, "pipe: %s", strerror(errno));
    }
    pid_t pid = fork();
    if (pid < 0) {
        close(jp[0]), close(jp[1]), close(rp[0]), close(rp[1]);
        return diag_set(d, CAV_EIO, NULL, 0, NULL, "fork: %s", strerror(errno));
    }
    if (pid == 0) {
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        signal(SIGPIPE, SIG_DFL);
        close(jp[1]);
        close(rp[0]);
        if (close_in_child >= 0)
            close(close_in_child);
        for (int k = 0; k < i; k++) { /* the other workers' pipes */
            close(pool->ws[k].job_fd);
            close(pool->ws[k].result_fd);
        }
        worker_main(s, js, pf, jp[0], rp[1]);
    }
    close(jp[0]);
    close(rp[1]);
    pool->ws[i] = (struct sweep_worker){pid, jp[1], rp[0], 0};
    return CAV_OK;
}

int sweep_pool_start(struct sweep_pool *pool, int n, const struct scenario *s,
                     const struct sweep_plan *js, const struct plant_factory *pf,
                     struct sweep_todo *todo, int close_in_child, struct diag *d)
{
    *pool = (struct sweep_pool){.n = 0, .todo = todo, .group = sweep_job_group(pf, js->g)};
    pool->ws = calloc((size_t)n, sizeof *pool->ws);
    pool->pfd = calloc((size_t)n, sizeof *pool->pfd);
    if (!pool->ws || !pool->pfd) {
        sweep_pool_stop(pool, 0);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    }
    fflush(NULL); /* nothing buffered is written twice by a child */
    for (int i = 0; i < n; i++) {
        int rc = fork_worker(pool, i, s, js, pf, close_in_child, d);
        if (rc != CAV_OK) {
            sweep_pool_stop(pool, SIGTERM);
            return rc;
        }
        pool->n++;
    }
    /* the plants are opened in the workers; here we only hand out jobs */
    for (int ahead = 0; ahead < SWEEP_JOBS_AHEAD; ahead++)
        for (int i = 0; i < n && sweep_todo_peek(todo) >= 0; i++)
            send_group(pool, &pool->ws[i]);
    for (int i = 0; i < n; i++)
        if (sweep_todo_peek(todo) < 0)
            close_fd(&pool->ws[i].job_fd);
    return CAV_OK;
}

/* Worker i's result pipe ended (r: read_all's 1 or -1): reap it; CAV_OK if
 * it had finished its share (or a signal stops the sweep), else name it. */
static int worker_ended(struct sweep_pool *pool, int i, int r, struct diag *d)
{
    struct sweep_worker *w = &pool->ws[i];
    int st = 0;
    while (waitpid(w->pid, &st, 0) < 0 && errno == EINTR)
        ;
    w->pid = 0;
    close_fd(&w->result_fd);
    if (stop_signal_caught() || (r == 1 && w->queued == 0 && w->job_fd < 0))
        return CAV_OK; /* interrupted, or a worker that finished its share */
    if (WIFSIGNALED(st))
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "sweep worker %d died of signal %d", i + 1,
                        WTERMSIG(st));
    return diag_set(d, CAV_EPLANT, NULL, 0, NULL,
                    "sweep worker %d exited (status %d) with jobs pending", i + 1,
                    WIFEXITED(st) ? WEXITSTATUS(st) : -1);
}

/* Read worker i's message into *res. */
static int read_result(struct sweep_pool *pool, int i, struct sweep_result *res, struct diag *d)
{
    struct sweep_worker *w = &pool->ws[i];
    struct msg_head h;
    int r = read_all(w->result_fd, &h, sizeof h);
    if (r != 0)
        return worker_ended(pool, i, r, d);
    char *payload = malloc((size_t)h.len + 1);
    if (!payload)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (h.len && read_all(w->result_fd, payload, h.len) != 0) {
        free(payload);
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "sweep worker %d: short message", i + 1);
    }
    payload[h.len] = '\0';
    w->queued--;
    if (h.code != CAV_OK) {
        /* the worker's diagnostic, already "file:line: field: reason" */
        int rc = diag_set(d, h.code, NULL, 0, NULL, "%s", payload);
        free(payload);
        return rc;
    }
    *res = (struct sweep_result){i, h.job, payload, h.len};
    return CAV_OK;
}

int sweep_pool_wait(struct sweep_pool *pool, struct sweep_result *res, struct diag *d)
{
    *res = (struct sweep_result){-1, -1, NULL, 0};
    struct pollfd *pfd = pool->pfd;
    for (int i = 0; i < pool->n; i++)
        pfd[i] = (struct pollfd){pool->ws[i].result_fd, POLLIN, 0};
    int np = poll(pfd, (nfds_t)pool->n, 1000);
    if (np < 0)
        return errno == EINTR ? CAV_OK
                              : diag_set(d, CAV_EIO, NULL, 0, NULL, "poll: %s", strerror(errno));
    for (int i = 0; i < pool->n; i++)
        if (pfd[i].revents & (POLLIN | POLLHUP | POLLERR))
            return read_result(pool, i, res, d);
    return CAV_OK;
}

void sweep_pool_feed(struct sweep_pool *pool, int i)
{
    struct sweep_worker *w = &pool->ws[i];
    /* at most SWEEP_JOBS_AHEAD groups queued at a worker */
    if (sweep_todo_peek(pool->todo) >= 0 && w->job_fd >= 0 &&
        w->queued <= (SWEEP_JOBS_AHEAD - 1) * pool->group)
        send_group(pool, w);
    if (sweep_todo_peek(pool->todo) < 0)
        close_fd(&w->job_fd);
}

void sweep_pool_stop(struct sweep_pool *pool, int sig)
{
    struct sweep_worker *ws = pool->ws;
    for (int i = 0; ws && i < pool->n; i++) {
        close_fd(&ws[i].job_fd);
        if (ws[i].pid > 0 && sig)
            kill(ws[i].pid, sig);
    }
    for (int i = 0; ws && i < pool->n; i++) {
        if (ws[i].pid > 0)
            while (waitpid(ws[i].pid, NULL, 0) < 0 && errno == EINTR)
                ;
        ws[i].pid = 0;
        close_fd(&ws[i].result_fd);
    }
    free(ws);
    free(pool->pfd);
    pool->ws = NULL;
    pool->pfd = NULL;
    pool->n = 0;
}

void sweep_pool_kill(struct sweep_pool *pool)
{
    for (int k = 0; k < pool->n; k++)
        if (pool->ws[k].pid > 0)
            kill(pool->ws[k].pid, SIGKILL);
}
