/*
 * sumo_net.c - cavsim's freeway for any road length (see sumo_net.h).
 */
#include "plant/sumo_net.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "util/safefile.h"
#include "plant/sumo_spawn.h"

extern char **environ;

#define DEFAULT_ROAD_M 5000.0 /* the network make builds */

static int write_text(const char *path, const char *text, struct diag *d)
{
    FILE *f = safefile_fopen(path, SAFEFILE_TRUNCATE, d);
    if (!f)
        return CAV_EIO;
    int bad = fputs(text, f) < 0;
    if (fclose(f) != 0 || bad)
        return diag_set(d, CAV_EIO, path, 0, NULL, "write failed");
    return CAV_OK;
}

/* The last non-empty line of the log open at fd, into buf (a line is
 * taken in pieces of 511 bytes, as fgets into 512 would). */
static void log_last_line(int fd, char *buf, size_t size)
{
    buf[0] = '\0';
    size_t len = 0;
    char *text = sumo_spawn_log_text(fd, &len);
    if (!text)
        return;
    for (size_t at = 0; at < len;) {
        size_t n = strcspn(text + at, "\n");
        if (n > 511)
            n = 511;
        size_t keep = strcspn(text + at, "\r\n");
        if (keep > n)
            keep = n;
        if (keep > 0)
            snprintf(buf, size, "%.*s", (int)keep, text + at);
        at += n;
        if (at < len && (text[at] == '\n' || n == 0))
            at++; /* the newline, or a NUL byte */
    }
    free(text);
}

int sumo_net_netconvert(const char *nod, const char *edg, const char *const *extra, const char *out,
                        struct diag *d)
{
    int fd = sumo_spawn_log();
    if (fd < 0)
        return diag_set(d, CAV_EIO, out, 0, NULL, "cannot create a log file for netconvert: %s",
                        strerror(-fd));
    char *argv[] = {"netconvert", "--node-files",
                    (char *)nod,  "--edge-files",
                    (char *)edg,  "--no-turnarounds",
                    "true",       "--xml-validation",
                    "never",      "-o",
                    (char *)out,  NULL,
                    NULL,         NULL,
                    NULL,         NULL};
    for (int k = 0; extra && extra[k] && k < 4; k++) /* a corridor's (src/plant/sumo_corridor.c) */
        argv[11 + k] = (char *)extra[k];
    /* the environment, with SUMO_HOME if it is not set */
    size_t n_env = 0;
    bool has_home = false;
    for (char **e = environ; e && *e; e++, n_env++)
        if (strncmp(*e, "SUMO_HOME=", 10) == 0)
            has_home = true;
    char **envp = calloc(n_env + 2, sizeof *envp);
    if (!envp) {
        close(fd);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    }
    for (size_t k = 0; k < n_env; k++)
        envp[k] = environ[k];
    if (!has_home)
        envp[n_env] = "SUMO_HOME=/usr/share/sumo";
    pid_t pid = sumo_spawn("netconvert", argv, envp, fd);
    free(envp);
    if (pid < 0) {
        close(fd);
        return diag_set(d, CAV_EPLANT, out, 0, NULL, "cannot start netconvert: %s",
                        strerror((int)-pid));
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
        ;
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0) {
        close(fd);
        return CAV_OK;
    }
    char last[512];
    log_last_line(fd, last, sizeof last);
    close(fd);
    return diag_set(d, CAV_EPLANT, out, 0, NULL, "netconvert failed (%s %d): %s",
                    WIFEXITED(st) ? "status" : "signal",
                    WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st), last);
}

int sumo_net_files_name(struct sumo_net_files *f, const char *net_path, struct diag *d)
{
    if (strlen(net_path) >= SUMO_NET_PATH_MAX)
        return diag_set(d, CAV_EINVAL, net_path, 0, NULL, "path too long");
    long pid = (long)getpid();
    snprintf(f->nod, sizeof f->nod, "%s.%ld.nod.xml", net_path, pid);
    snprintf(f->edg, sizeof f->edg, "%s.%ld.edg.xml", net_path, pid);
    snprintf(f->con, sizeof f->con, "%s.%ld.con.xml", net_path, pid);
    snprintf(f->tmp, sizeof f->tmp, "%s.%ld.tmp", net_path, pid);
    return CAV_OK;
}

/* FNV-1a 64 of the bytes of path, folded into h; -1 if it cannot be read
 * (not a regular file included: safefile_open_read refuses those). */
static int hash_file(const char *path, unsigned long long *h)
{
    struct diag quiet;
    int fd = safefile_open_read(path, &quiet);
    if (fd < 0)
        return -1;
    unsigned char buf[65536];
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0)
        for (ssize_t k = 0; k < n; k++)
            *h = (*h ^ buf[k]) * 1099511628211ULL;
    close(fd);
    return n < 0 ? -1 : 0;
}

#define FNV_BASIS 14695981039346656037ULL
#define RECORD_HEAD "cavsim network record"

/* The record of net_path: its name with ".sum". */
static void record_path(const char *net_path, char *out, size_t size)
{
    snprintf(out, size, "%s.sum", net_path);
}

/* Write the record of the network f->tmp (to be renamed to net_path):
 * the hash of its inputs (node, edge, connection files) and its own. */
static int write_record(const struct sumo_net_files *f, const char *net_path, struct diag *d)
{
    unsigned long long in = FNV_BASIS, net = FNV_BASIS;
    if (hash_file(f->nod, &in) != 0 || hash_file(f->edg, &in) != 0 ||
        (access(f->con, F_OK) == 0 && hash_file(f->con, &in) != 0) || hash_file(f->tmp, &net) != 0)
        return diag_set(d, CAV_EIO, net_path, 0, NULL, "cannot read the network just built");
    char rec[SUMO_NET_PATH_MAX + 8], tmp[SUMO_NET_PATH_MAX + 64];
    record_path(net_path, rec, sizeof rec);
    snprintf(tmp, sizeof tmp, "%s.%ld.tmp", rec, (long)getpid());
    char text[128];
    snprintf(text, sizeof text, RECORD_HEAD "\ninputs %016llx\nnet %016llx\n", in, net);
    int rc = write_text(tmp, text, d);
    if (rc == CAV_OK && rename(tmp, rec) != 0)
        rc = diag_set(d, CAV_EIO, rec, 0, NULL, "cannot rename %s to it: %s", tmp, strerror(errno));
    if (rc != CAV_OK)
        unlink(tmp);
    return rc;
}

int sumo_net_cached(const char *net_path, struct diag *d)
{
    struct stat st;
    if (stat(net_path, &st) != 0)
        return errno == ENOENT ? 0
                               : diag_set(d, CAV_EIO, net_path, 0, "sumo-net", "cannot use: %s",
                                          strerror(errno));
    if (!S_ISREG(st.st_mode))
        return diag_set(d, CAV_EIO, net_path, 0, "sumo-net",
                        "a cached network that is not a regular file (a FIFO, device or "
                        "directory): not using it; remove it to have it built again");
    char rec[SUMO_NET_PATH_MAX + 8], text[160] = "";
    record_path(net_path, rec, sizeof rec);
    struct diag quiet;
    int fd = safefile_open_read(rec, &quiet);
    if (fd < 0)
        return 0; /* no record (an older cavsim's cache): built again */
    ssize_t n = read(fd, text, sizeof text - 1);
    close(fd);
    text[n > 0 ? n : 0] = '\0';
    unsigned long long in = 0, want = 0, got = FNV_BASIS;
    if (sscanf(text, RECORD_HEAD "\ninputs %llx\nnet %llx", &in, &want) != 2)
        return 0; /* a torn record: built again */
    if (hash_file(net_path, &got) != 0 || got != want)
        return diag_set(d, CAV_ECONFLICT, net_path, 0, "sumo-net",
                        "not the network cavsim built here (its bytes differ from those "
                        "recorded in %s): not using it; remove both to have it built again",
                        rec);
    return 1;
}

int sumo_net_lock(const char *net_path, struct diag *d)
{
    char dir[SUMO_NET_PATH_MAX];
    const char *slash = strrchr(net_path, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == net_path)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - net_path), net_path);
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        diag_set(d, CAV_EIO, dir, 0, NULL, "cannot open the networks' directory: %s",
                 strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX) != 0) { /* EINTR: a signal, the command is stopping */
        diag_set(d, CAV_EIO, dir, 0, NULL, "cannot lock the networks' directory: %s",
                 strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

void sumo_net_unlock(int fd)
{
    if (fd >= 0)
        close(fd); /* the lock goes with it */
}

int sumo_net_files_finish(const struct sumo_net_files *f, int rc, const char *net_path,
                          struct diag *d)
{
    if (rc == CAV_OK) /* the record first: a network at the name always has its own */
        rc = write_record(f, net_path, d);
    if (rc == CAV_OK && rename(f->tmp, net_path) != 0)
        rc = diag_set(d, CAV_EIO, net_path, 0, NULL, "cannot rename %s to it: %s", f->tmp,
                      strerror(errno));
    unlink(f->nod);
    unlink(f->edg);
    unlink(f->con);
    if (rc != CAV_OK)
        unlink(f->tmp);
    return rc;
}

int sumo_net_build(double road_m, const char *net_path, struct diag *d)
{
    struct sumo_net_files f;
    if (sumo_net_files_name(&f, net_path, d) != CAV_OK)
        return CAV_EINVAL;
    char nodes[1024], edges[1024];
    snprintf(nodes, sizeof nodes,
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<!-- cavsim freeway for a %.1f m segment (src/sumo_net.c) -->\n"
             "<nodes>\n"
             "    <node id=\"n_entry\" x=\"%.1f\" y=\"0.0\"/>\n"
             "    <node id=\"n_up\"    x=\"0.0\" y=\"0.0\"/>\n"
             "    <node id=\"n_down\"  x=\"%.1f\" y=\"0.0\"/>\n"
             "    <node id=\"n_gate\"  x=\"%.1f\" y=\"0.0\"/>\n"
             "    <node id=\"n_end\"   x=\"%.1f\" y=\"0.0\"/>\n"
             "</nodes>\n",
             road_m, -SUMO_NET_ENTRY_M, road_m, road_m + SUMO_NET_GATE_M,
             road_m + SUMO_NET_GATE_M + SUMO_NET_EXIT_M);
    snprintf(edges, sizeof edges,
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<edges>\n"
             "    <edge id=\"entry\" from=\"n_entry\" to=\"n_up\"   numLanes=\"2\" "
             "speed=\"27.78\"/>\n"
             "    <edge id=\"main\"  from=\"n_up\"    to=\"n_down\" numLanes=\"2\" "
             "speed=\"27.78\"/>\n"
             "    <edge id=\"gate\"  from=\"n_down\"  to=\"n_gate\" numLanes=\"2\" "
             "speed=\"27.78\"/>\n"
             "    <edge id=\"exit\"  from=\"n_gate\"  to=\"n_end\"  numLanes=\"2\" "
             "speed=\"27.78\"/>\n"
             "</edges>\n");
    int rc = write_text(f.nod, nodes, d);
    if (rc == CAV_OK)
        rc = write_text(f.edg, edges, d);
    if (rc == CAV_OK)
        rc = sumo_net_netconvert(f.nod, f.edg, NULL, f.tmp, d);
    return sumo_net_files_finish(&f, rc, net_path, d);
}

int sumo_net_for_road(const char *default_net, double road_km, char *out, size_t size,
                      struct diag *d)
{
    double road_m = road_km * 1000.0;
    if (fabs(road_m - DEFAULT_ROAD_M) < 0.05) {
        if (strlen(default_net) >= size)
            return diag_set(d, CAV_EINVAL, default_net, 0, "sumo-net", "path too long");
        snprintf(out, size, "%s", default_net);
        return CAV_OK;
    }
    const char *slash = strrchr(default_net, '/');
    int dir = slash ? (int)(slash - default_net + 1) : 0;
    int n = snprintf(out, size, "%.*sfreeway_%.0fm.net.xml", dir, default_net, road_m);
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EINVAL, default_net, 0, "sumo-net", "path too long");
    int lock = sumo_net_lock(out, d);
    if (lock < 0)
        return CAV_EIO;
    int rc = sumo_net_cached(out, d);
    rc = rc != 0 ? (rc > 0 ? CAV_OK : rc) : sumo_net_build(road_m, out, d);
    sumo_net_unlock(lock);
    return rc;
}
/* Sign k's edge of a network with signs (sumo_net.h). */
void sumo_net_sign_edge(int k, char *out, size_t size)
{
    snprintf(out, size, "%s%d", SUMO_NET_SIGN_EDGE, k);
}

int sumo_net_n_signs(double road_km, double sign_km)
{
    double n = ceil(road_km / sign_km - 1e-9); /* as params_n_signs (PARAMS_INT_TOL) */
    return n < 1.0 ? 1 : (int)n;
}

/* The node and edge files of the freeway with one edge per sign: n_up,
 * then n_s1 .. n_s<n-1> at k * sign_m, n_down at road_m; edges main0 ..
 * main<n-1> between them.  Heap strings, the caller frees; NULL: no memory. */
static int sign_files_text(double road_km, double sign_km, char **nodes, char **edges)
{
    int n = sumo_net_n_signs(road_km, sign_km);
    double road_m = road_km * 1000.0, sign_m = sign_km * 1000.0;
    size_t cap = 1024 + 160 * (size_t)n;
    char *a = malloc(cap), *b = malloc(cap);
    if (!a || !b) {
        free(a);
        free(b);
        return CAV_ENOMEM;
    }
    size_t na = 0, nb = 0;
    na += (size_t)snprintf(a + na, cap - na,
                           "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                           "<!-- cavsim freeway for a %.1f m segment, a sign every %.1f m "
                           "(src/plant/sumo_net.c) -->\n<nodes>\n"
                           "    <node id=\"n_entry\" x=\"%.1f\" y=\"0.0\"/>\n"
                           "    <node id=\"n_up\" x=\"0.0\" y=\"0.0\"/>\n",
                           road_m, sign_m, -SUMO_NET_ENTRY_M);
    nb += (size_t)snprintf(b + nb, cap - nb,
                           "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<edges>\n"
                           "    <edge id=\"entry\" from=\"n_entry\" to=\"n_up\" numLanes=\"2\" "
                           "speed=\"27.78\"/>\n");
    for (int k = 0; k < n; k++) {
        char from[32], to[32];
        snprintf(from, sizeof from, k == 0 ? "n_up" : "n_s%d", k);
        if (k + 1 < n) {
            snprintf(to, sizeof to, "n_s%d", k + 1);
            na += (size_t)snprintf(a + na, cap - na, "    <node id=\"%s\" x=\"%.3f\" y=\"0.0\"/>\n",
                                   to, (k + 1) * sign_m);
        } else
            snprintf(to, sizeof to, "n_down");
        nb += (size_t)snprintf(b + nb, cap - nb,
                               "    <edge id=\"%s%d\" from=\"%s\" to=\"%s\" numLanes=\"2\" "
                               "speed=\"27.78\"/>\n",
                               SUMO_NET_SIGN_EDGE, k, from, to);
    }
    snprintf(a + na, cap - na,
             "    <node id=\"n_down\" x=\"%.1f\" y=\"0.0\"/>\n"
             "    <node id=\"n_gate\" x=\"%.1f\" y=\"0.0\"/>\n"
             "    <node id=\"n_end\" x=\"%.1f\" y=\"0.0\"/>\n</nodes>\n",
             road_m, road_m + SUMO_NET_GATE_M, road_m + SUMO_NET_GATE_M + SUMO_NET_EXIT_M);
    snprintf(b + nb, cap - nb,
             "    <edge id=\"gate\" from=\"n_down\" to=\"n_gate\" numLanes=\"2\" "
             "speed=\"27.78\"/>\n"
             "    <edge id=\"exit\" from=\"n_gate\" to=\"n_end\" numLanes=\"2\" "
             "speed=\"27.78\"/>\n</edges>\n");
    *nodes = a;
    *edges = b;
    return CAV_OK;
}

int sumo_net_build_signs(double road_km, double sign_km, const char *net_path, struct diag *d)
{
    struct sumo_net_files f;
    if (sumo_net_files_name(&f, net_path, d) != CAV_OK)
        return CAV_EINVAL;
    static const char *const no_internal[] = {"--no-internal-links", "true", NULL};
    char *nodes = NULL, *edges = NULL;
    if (sign_files_text(road_km, sign_km, &nodes, &edges) != CAV_OK)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = write_text(f.nod, nodes, d);
    if (rc == CAV_OK)
        rc = write_text(f.edg, edges, d);
    if (rc == CAV_OK)
        rc = sumo_net_netconvert(f.nod, f.edg, no_internal, f.tmp, d);
    free(nodes);
    free(edges);
    return sumo_net_files_finish(&f, rc, net_path, d);
}

int sumo_net_for_signs(const char *default_net, double road_km, double sign_km, char *out,
                       size_t size, struct diag *d)
{
    double road_m = road_km * 1000.0, sign_m = sign_km * 1000.0;
    const char *slash = strrchr(default_net, '/');
    int dir = slash ? (int)(slash - default_net + 1) : 0;
    int n =
        snprintf(out, size, "%.*sfreeway_%.0fm_signs%gm.net.xml", dir, default_net, road_m, sign_m);
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EINVAL, default_net, 0, "sumo-net", "path too long");
    int lock = sumo_net_lock(out, d);
    if (lock < 0)
        return CAV_EIO;
    int rc = sumo_net_cached(out, d);
    rc = rc != 0 ? (rc > 0 ? CAV_OK : rc) : sumo_net_build_signs(road_km, sign_km, out, d);
    sumo_net_unlock(lock);
    return rc;
}
