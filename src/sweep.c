/*
 * sweep.c - the parallel, resumable Monte Carlo sweep (see sweep.h).
 *
 * Parent: check or create FILE and FILE.meta, find the jobs still to run,
 * fork the workers, then loop on poll(): a finished job's rows are written
 * to FILE with one write(), the worker gets its next job number, progress
 * goes to stderr.  Worker: read a job number, make the draw, run every case,
 * send the rows (or its diagnostic) back, until its job pipe closes.
 *
 * Messages on a result pipe: struct msg_head, then head.len bytes: the
 * job's rows, one line per case in grid order, or the formatted diagnostic
 * when head.code < 0.
 */
#define _GNU_SOURCE /* pipe2; kill, open_memstream, ftruncate, sigaction */
#include "sweep.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "csvio.h"
#include "decimal.h"
#include "draw.h"
#include "run_output.h"
#include "safefile.h"
#include "sweep_channel.h"
#include "sweep_rows.h"
#include "version.h"

#define META_FORMAT "cavsim-sweep 1"
#define META_TEXT_MAX 4096
#define JOBS_AHEAD 2 /* job numbers queued at a worker */

/* ---- the grid and its jobs --------------------------------------------- */

struct job_space {
    const struct sweep_grid *g;
    int runs;
    long n_chan; /* channel points per (G, p_p, p_a) */
    long n_combos;
    long n_jobs;
};

static void job_space_init(struct job_space *js, const struct sweep_grid *g, int runs)
{
    js->g = g;
    js->runs = runs;
    js->n_chan = sweep_channel_points(g);
    js->n_combos = (long)g->n_gap * g->n_probe * g->n_actuator * js->n_chan;
    js->n_jobs = js->n_combos * runs;
}

struct job {
    int i_gap, i_probe, i_act, i_chan, run;
};

static struct job job_of(const struct job_space *js, long index)
{
    const struct sweep_grid *g = js->g;
    long combo = index % js->n_combos;
    struct job j;
    j.run = (int)(index / js->n_combos);
    j.i_chan = (int)(combo % js->n_chan);
    combo /= js->n_chan;
    j.i_act = (int)(combo % g->n_actuator);
    j.i_probe = (int)(combo / g->n_actuator % g->n_probe);
    j.i_gap = (int)(combo / ((long)g->n_actuator * g->n_probe));
    return j;
}

static long job_index(const struct job_space *js, struct job j)
{
    const struct sweep_grid *g = js->g;
    long combo = ((long)j.i_gap * g->n_probe + j.i_probe) * g->n_actuator + j.i_act;
    combo = combo * js->n_chan + j.i_chan;
    return (long)j.run * js->n_combos + combo;
}

static void format_list(char *buf, size_t size, const double *v, int n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && used < size; i++) {
        char num[64];
        run_output_format_num(v[i], num, sizeof num);
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? "," : "", num);
    }
}

static void format_cases(char *buf, size_t size, const struct sweep_grid *g)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < g->n_cases && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? "," : "",
                                 control_case_name(g->cases[i]));
}

/* ---- the sidecar FILE.meta ------------------------------------------------ */

struct sweep_meta {
    char format[64];
    char fingerprint[64];
    char seed[64];
    char plant[64];
    char gap_km[META_TEXT_MAX];
    char p_probe[META_TEXT_MAX];
    char p_actuator[META_TEXT_MAX];
    char cases[256];
    char runs[64];
    char shard[64];
    char scenario[META_TEXT_MAX];
    char command[META_TEXT_MAX];
    char cavsim_version[64]; /* of the program that last wrote the file */
    char cavsim_commit[64];
    /* the channel dimension's lists; empty (and not written) without it */
    char noise[META_TEXT_MAX];
    char p_loss[META_TEXT_MAX];
    char latency_steps[META_TEXT_MAX];
    char observer[64];
};

static void meta_make(struct sweep_meta *m, const struct scenario *s, const char *plant, int runs,
                      int shard_k, int shard_m, const char *command)
{
    memset(m, 0, sizeof *m);
    snprintf(m->format, sizeof m->format, "%s", META_FORMAT);
    snprintf(m->fingerprint, sizeof m->fingerprint, "%016llx", scenario_fingerprint(s));
    snprintf(m->seed, sizeof m->seed, "%llu", (unsigned long long)s->p.seed);
    snprintf(m->plant, sizeof m->plant, "%s", plant);
    format_list(m->gap_km, sizeof m->gap_km, s->grid.gap_km, s->grid.n_gap);
    format_list(m->p_probe, sizeof m->p_probe, s->grid.p_probe, s->grid.n_probe);
    format_list(m->p_actuator, sizeof m->p_actuator, s->grid.p_actuator, s->grid.n_actuator);
    format_cases(m->cases, sizeof m->cases, &s->grid);
    snprintf(m->runs, sizeof m->runs, "%d", runs);
    snprintf(m->shard, sizeof m->shard, "%d/%d", shard_k, shard_m);
    snprintf(m->scenario, sizeof m->scenario, "%s", s->path);
    snprintf(m->command, sizeof m->command, "%s", command ? command : "");
    snprintf(m->cavsim_version, sizeof m->cavsim_version, "%s", cavsim_version());
    snprintf(m->cavsim_commit, sizeof m->cavsim_commit, "%s", cavsim_commit());
    const struct sweep_grid *g = &s->grid;
    format_list(m->noise, sizeof m->noise, g->noise, g->n_noise);
    format_list(m->p_loss, sizeof m->p_loss, g->p_loss, g->n_loss);
    format_list(m->latency_steps, sizeof m->latency_steps, g->latency_steps, g->n_latency);
    size_t used = 0;
    for (int i = 0; i < g->n_observer && used < sizeof m->observer; i++)
        used +=
            (size_t)snprintf(m->observer + used, sizeof m->observer - used, "%s%s", i ? "," : "",
                             observer_kind_name((enum observer_kind)g->observer[i]));
}

struct meta_field {
    const char *key;
    size_t off, size;
    bool must_agree; /* a resume or merge refuses a difference */
    bool optional;   /* not written when empty (the channel's lists) */
};

#define MF_(name, agree, optional)                                                                 \
    {                                                                                              \
#name, offsetof(struct sweep_meta, name), sizeof(((struct sweep_meta *)0)->name), agree,   \
            optional                                                                               \
    }
#define MF(name, agree) MF_(name, agree, false)
static const struct meta_field meta_fields[] = {
    MF(format, true),
    MF(fingerprint, true),
    MF(seed, true),
    MF(plant, true),
    MF(gap_km, true),
    MF(p_probe, true),
    MF(p_actuator, true),
    MF(cases, true),
    MF(shard, true),
    MF(runs, false),
    MF(scenario, false),
    MF(command, false),
    MF(cavsim_version, false),
    MF(cavsim_commit, false),
    MF_(noise, true, true),
    MF_(p_loss, true, true),
    MF_(latency_steps, true, true),
    MF_(observer, true, true),
};
#define N_META_FIELDS ((int)(sizeof meta_fields / sizeof meta_fields[0]))

static char *meta_value(struct sweep_meta *m, int i)
{
    return (char *)m + meta_fields[i].off;
}

static void meta_path(char *buf, size_t size, const char *csv_path)
{
    snprintf(buf, size, "%s.meta", csv_path);
}

/* Write m to path via a temporary file and rename().  CAV_OK or CAV_EIO. */
static int meta_write(struct sweep_meta *m, const char *path, struct diag *d)
{
    char tmp[RUN_DIR_PATH_MAX + 32];
    FILE *f = safefile_temp_beside(path, tmp, sizeof tmp, d);
    if (!f)
        return CAV_EIO;
    fprintf(f, "# cavsim sweep sidecar: what made the CSV beside it (key=value)\n");
    for (int i = 0; i < N_META_FIELDS; i++) {
        /* keep the file line-based: no line break inside a value */
        for (char *c = meta_value(m, i); *c; c++)
            if (*c == '\n' || *c == '\r')
                *c = ' ';
        if (meta_fields[i].optional && !meta_value(m, i)[0])
            continue;
        fprintf(f, "%s=%s\n", meta_fields[i].key, meta_value(m, i));
    }
    return safefile_commit(f, tmp, path, d);
}

/* Read path into m.  CAV_OK, CAV_EIO (errno in *err) or CAV_EPARSE. */
static int meta_read(struct sweep_meta *m, const char *path, int *err, struct diag *d)
{
    memset(m, 0, sizeof *m);
    *err = safefile_exists(path) ? 0 : ENOENT;
    if (*err)
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(*err));
    FILE *f = safefile_fopen_read(path, d);
    if (!f)
        return CAV_EIO;
    char line[META_TEXT_MAX + 128];
    long ln = 0;
    int rc = CAV_OK;
    while (fgets(line, sizeof line, f)) {
        ln++;
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0')
            continue;
        char *eq = strchr(line, '=');
        if (!eq) {
            rc = diag_set(d, CAV_EPARSE, path, ln, NULL, "expected key=value");
            break;
        }
        *eq = '\0';
        for (int i = 0; i < N_META_FIELDS; i++)
            if (strcmp(line, meta_fields[i].key) == 0)
                snprintf(meta_value(m, i), meta_fields[i].size, "%s", eq + 1);
    }
    fclose(f);
    if (rc == CAV_OK && strcmp(m->format, META_FORMAT) != 0)
        rc = diag_set(d, CAV_EPARSE, path, 0, "format", "not a cavsim sweep sidecar");
    return rc;
}

/* CAV_OK if a and b agree on every must_agree field, else CAV_ECONFLICT
 * naming the first difference.  what_a/what_b say where each comes from. */
static int meta_compare(struct sweep_meta *a, const char *what_a, struct sweep_meta *b,
                        const char *what_b, const char *file, bool runs_too, struct diag *d)
{
    for (int i = 0; i < N_META_FIELDS; i++) {
        bool runs = strcmp(meta_fields[i].key, "runs") == 0;
        if (!meta_fields[i].must_agree && !(runs_too && runs))
            continue;
        const char *va = meta_value(a, i), *vb = meta_value(b, i);
        if (strcmp(va, vb) != 0)
            return diag_set(d, CAV_ECONFLICT, file, 0, NULL,
                            "refusing to mix sweeps: %s has %s=%s but %s has %s=%s%s", what_a,
                            meta_fields[i].key, va, what_b, meta_fields[i].key, vb,
                            strcmp(meta_fields[i].key, "fingerprint") == 0
                                ? " (another scenario or --set): write to another file"
                            : runs ? " (the shards of one sweep have one --runs)"
                                   : "");
    }
    return CAV_OK;
}

/* Parse the comma-separated decimals of text into list[0..*n). */
/* The observer names of a sidecar's list into g->observer. */
static bool meta_observers(const char *text, struct sweep_grid *g)
{
    g->n_observer = 0;
    for (const char *p = text; *p;) {
        char item[32];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || g->n_observer >= OBSERVER_COUNT)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        int k = observer_kind_parse(item);
        if (k < 0)
            return false;
        g->observer[g->n_observer++] = k;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return g->n_observer > 0;
}

static bool meta_list(const char *text, double *list, int *n)
{
    *n = 0;
    const char *p = text;
    while (*p) {
        char item[64];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || *n >= SWEEP_MAX_VALUES)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        if (decimal_parse(item, &list[*n]) != DECIMAL_OK)
            return false;
        (*n)++;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return *n > 0;
}

/* Parse the case names of text into g (none first, as the grid has them). */
static bool meta_cases(const char *text, struct sweep_grid *g)
{
    g->n_cases = 0;
    const char *p = text;
    while (*p) {
        char item[32];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || g->n_cases >= CASE_COUNT)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        int c = control_case_parse(item);
        for (int i = 0; i < g->n_cases; i++)
            if ((int)g->cases[i] == c)
                return false;
        if (c < 0 || (g->n_cases == 0 && c != CASE_NONE))
            return false;
        g->cases[g->n_cases++] = (enum control_case)c;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return g->n_cases > 0;
}

/*
 * Check that every field of a sidecar read from path makes sense (a
 * fingerprint of 16 hex digits, a whole seed, a known plant, grid lists and
 * cases, runs, a shard K/M) and give its grid in *g.  CAV_OK or
 * CAV_ECONFLICT naming path and the field.
 */
static int meta_validate(const struct sweep_meta *m, const char *path, struct sweep_grid *g,
                         struct diag *d)
{
    memset(g, 0, sizeof *g);
    const char *bad = NULL, *bad_value = NULL; /* the field and its text */
#define BAD(field) (bad = #field, bad_value = m->field)
    int k, mm;
    char *end;
    if (strlen(m->fingerprint) != 16 || strspn(m->fingerprint, "0123456789abcdef") != 16)
        BAD(fingerprint);
    else if (!m->seed[0] || strspn(m->seed, "0123456789") != strlen(m->seed))
        BAD(seed);
    else if (strcmp(m->plant, "ctm") != 0 && strcmp(m->plant, "sumo") != 0)
        BAD(plant);
    else if (!meta_list(m->gap_km, g->gap_km, &g->n_gap))
        BAD(gap_km);
    else if (!meta_list(m->p_probe, g->p_probe, &g->n_probe))
        BAD(p_probe);
    else if (!meta_list(m->p_actuator, g->p_actuator, &g->n_actuator))
        BAD(p_actuator);
    else if (!meta_cases(m->cases, g))
        BAD(cases);
    else if ((g->runs = (int)strtol(m->runs, &end, 10)) < 1 || *end || end == m->runs)
        BAD(runs);
    else if (sweep_parse_shard(m->shard, &k, &mm, NULL) != CAV_OK)
        BAD(shard);
    else if (m->noise[0] && !meta_list(m->noise, g->noise, &g->n_noise))
        BAD(noise);
    else if (m->p_loss[0] && !meta_list(m->p_loss, g->p_loss, &g->n_loss))
        BAD(p_loss);
    else if (m->latency_steps[0] && !meta_list(m->latency_steps, g->latency_steps, &g->n_latency))
        BAD(latency_steps);
    else if (m->observer[0] && !meta_observers(m->observer, g))
        BAD(observer);
    if (bad)
        return diag_set(d, CAV_ECONFLICT, path, 0, bad, "not a valid sweep sidecar value: '%.80s'",
                        bad_value);
#undef BAD
    return CAV_OK;
}

int sweep_file_expect(const char *csv_path, struct sweep_grid *g, char *plant, size_t plant_size,
                      bool *has_meta, struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    meta_path(mpath, sizeof mpath, csv_path);
    *has_meta = false;
    struct stat st;
    if (stat(mpath, &st) != 0)
        return CAV_OK;
    struct sweep_meta *m = malloc(sizeof *m);
    if (!m)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int err = 0;
    int rc = meta_read(m, mpath, &err, d);
    if (rc == CAV_EPARSE)
        rc = CAV_ECONFLICT;
    if (rc == CAV_OK)
        rc = meta_validate(m, mpath, g, d);
    if (rc == CAV_OK) {
        snprintf(plant, plant_size, "%s", m->plant);
        *has_meta = true;
    }
    free(m);
    return rc;
}

/* ---- reading an existing sweep file ----------------------------------------- */

/* Cut a torn last line (no final '\n' or '\r') off path.  *cut gets the bytes
 * removed.  A file whose only line is torn is emptied.  CAV_OK/CAV_EIO. */
static int cut_torn_tail(const char *path, long *cut, struct diag *d)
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

/* The header of sweep files before tts_free_veh_h and removable_ratio. */
#define SWEEP_HEADER_V1                                                                            \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,messages,rmse,"          \
    "veh_in,veh_out,queue_end_veh,wall_s"

/* The header of sweep files before fuel_kg, co2_kg, fuel_ratio, co2_ratio. */
#define SWEEP_HEADER_V2                                                                            \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,"         \
    "removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,wall_s"

enum header_kind {
    HEADER_EMPTY,   /* no bytes at all                         */
    HEADER_CURRENT, /* exactly SWEEP_HEADER                    */
    HEADER_CHANNEL, /* SWEEP_HEADER,SWEEP_CHANNEL_COLUMNS       */
    HEADER_OLD,     /* SWEEP_HEADER_V1 or _V2: a sweep of an older cavsim */
    HEADER_FOREIGN, /* anything else                           */
};

/* Which header path starts with, into *kind.  CAV_OK or CAV_EIO. */
static int header_check(const char *path, enum header_kind *kind, struct diag *d)
{
    FILE *f = safefile_fopen_read(path, d);
    if (!f)
        return CAV_EIO;
    char line[1024];
    *kind = HEADER_EMPTY;
    if (fgets(line, sizeof line, f)) {
        bool torn = !strpbrk(line, "\r\n") && feof(f); /* no line end before EOF */
        line[strcspn(line, "\r\n")] = '\0';
        *kind = strcmp(line, SWEEP_HEADER) == 0                             ? HEADER_CURRENT
                : strcmp(line, SWEEP_HEADER "," SWEEP_CHANNEL_COLUMNS) == 0 ? HEADER_CHANNEL
                : strcmp(line, SWEEP_HEADER_V1) == 0                        ? HEADER_OLD
                : strcmp(line, SWEEP_HEADER_V2) == 0                        ? HEADER_OLD
                                                                            : HEADER_FOREIGN;
        if (torn && strncmp(line, SWEEP_HEADER "," SWEEP_CHANNEL_COLUMNS, strlen(line)) == 0)
            *kind = HEADER_EMPTY; /* the header itself was torn: nothing written yet */
    }
    fclose(f);
    return CAV_OK;
}

/* CAV_ECONFLICT naming path for a header of kind HEADER_OLD or
 * HEADER_FOREIGN; `doing` says what is refused ("resuming into it"). */
static int header_refuse(const char *path, enum header_kind kind, const char *doing, struct diag *d)
{
    if (kind == HEADER_OLD)
        return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                        "a sweep file of an older format (without the columns tts_free_veh_h, "
                        "removable_ratio or fuel_kg, co2_kg, fuel_ratio, co2_ratio): not %s",
                        doing);
    return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                    "header is not that of a cavsim sweep file: not %s", doing);
}

/* The header line of a sweep of grid g, with its line break. */
static const char *header_of(const struct sweep_grid *g)
{
    return sweep_grid_has_channel(g) ? SWEEP_HEADER "," SWEEP_CHANNEL_COLUMNS "\n"
                                     : SWEEP_HEADER "\n";
}

/*
 * Mark in have[job] (bit per grid case slot) the rows present in path, read
 * by the one sweep-file reader (sweep_rows.h) against this sweep's grid and
 * plant.  Rows beyond the current run count are left alone.  A row seen
 * twice is an error: the file was not made by this program.
 */
static int scan_existing(const char *path, const struct job_space *js, const char *plant,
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
        struct job j = {row->i_gap, row->i_probe, row->i_act, row->i_chan, row->run};
        long idx = job_index(js, j);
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

/* ---- low-level I/O ------------------------------------------------------------ */

/*
 * Take the lock of the output path: an fcntl write lock on PATH.lock (kept
 * on disk; it holds the pid of the last holder).  A second sweep or merge
 * into the same file is refused, naming the holder, before any file is
 * touched.  The lock goes with the process (or output_unlock); forked
 * workers do not hold it.  *fd gets the lock's descriptor (-1 on error).
 * Returns CAV_OK, CAV_ECONFLICT (held) or CAV_EIO.
 */
static int output_lock(const char *path, int *fd_out, struct diag *d)
{
    char lock[4096 + 8];
    *fd_out = -1;
    if (strlen(path) > 4096)
        return diag_set(d, CAV_EIO, path, 0, NULL, "path too long");
    snprintf(lock, sizeof lock, "%s.lock", path);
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
    char pid[32];
    int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || write(fd, pid, (size_t)n) != n) {
        /* the pid is a courtesy: the lock itself holds */
    }
    *fd_out = fd;
    return CAV_OK;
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

static void output_unlock(int fd)
{
    if (fd >= 0)
        close(fd);
}

static int write_all(int fd, const void *buf, size_t len)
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

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- the worker ----------------------------------------------------------------- */

struct msg_head {
    int32_t job;
    int32_t code; /* CAV_OK, or the error of the job */
    uint32_t len; /* bytes that follow               */
};

static void put_num_text(struct csv_writer *w, double v)
{
    char num[64];
    run_output_format_num(v, num, sizeof num);
    csv_field_str(w, num);
}

/* One row of a job: case c's result res on the draw of run `run` with
 * parameters p, against that draw's none run (unc) and its run without
 * waves (tts_free). */
static void put_row(struct csv_writer *w, const char *plant, const struct params *p, int run,
                    enum control_case c, const struct run_result *res, const struct run_result *unc,
                    double tts_free, bool channel)
{
    double tts_unc = unc->tts_veh_h;
    /* case none is 1 by definition (tts == tts_unc), as the CLI writes it */
    double ratio =
        c == CASE_NONE ? 1.0 : experiment_delay_ratio(res->tts_veh_h, tts_unc, res->tts_min_veh_h);
    double removable = experiment_removable_ratio(res->tts_veh_h, tts_unc, tts_free);
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)p->seed);
    csv_field_str(w, plant);
    put_num_text(w, p->gap_km);
    put_num_text(w, p->p_probe);
    put_num_text(w, p->p_actuator);
    csv_field_int(w, run);
    csv_field_str(w, seed);
    csv_field_str(w, control_case_name(c));
    csv_field_num(w, res->tts_veh_h, 10);
    csv_field_num(w, res->tts_min_veh_h, 10);
    csv_field_num(w, ratio, 10);
    csv_field_num(w, tts_free, 10);
    csv_field_num(w, removable, 10); /* NaN: an empty field */
    csv_field_int(w, res->messages);
    csv_field_num(w, res->rmse, 10);
    csv_field_num(w, res->veh_in, 10);
    csv_field_num(w, res->veh_out, 10);
    csv_field_num(w, res->queue_end_veh, 10);
    csv_field_num(w, res->fuel_kg, 10); /* NaN (CTM): empty */
    csv_field_num(w, res->co2_kg, 10);
    csv_field_num(w, experiment_plain_ratio(res->fuel_kg, unc->fuel_kg), 10);
    csv_field_num(w, experiment_plain_ratio(res->co2_kg, unc->co2_kg), 10);
    csv_field_fixed(w, res->wall_s, 6);
    if (channel) { /* SWEEP_CHANNEL_COLUMNS */
        put_num_text(w, p->noise);
        put_num_text(w, p->p_loss);
        csv_field_int(w, p->latency_steps);
        csv_field_str(w, p->observer);
    }
    csv_row_end(w);
}

/* The label of a job's run of case `what` (plant_factory.label). */
static int label_run(const struct plant_factory *pf, const struct params *p, int run,
                     const char *what, struct diag *d)
{
    char label[160];
    snprintf(label, sizeof label, "G%g_pp%g_pa%g_run%d/%s", p->gap_km, p->p_probe, p->p_actuator,
             run, what);
    return plant_factory_label(pf, label, d);
}

/*
 * A worker's runs that do not depend on G, p_p and p_a (see
 * plant_factory.uncontrolled_ignores_cavs): the last draw seed's run
 * without waves and its case none, one slot per channel setting.  Jobs come
 * run by run (job_of), so one slot per setting is all a worker needs.
 */
struct reuse {
    int run;                /* -1: empty                         */
    double tts_free;        /* the draw without waves             */
    bool have_none;         /* case none ran (it is in the grid)  */
    struct run_result none; /* its result                         */
};

/* Run job idx and write its rows (one per grid case) to w.  The draw
 * without waves runs first (case none, no row of its own).  With a reuse
 * slot (NULL: none), the runs it holds for this draw are not run again;
 * their rows say wall_s 0. */
static int worker_job(const struct scenario *s, const struct job_space *js,
                      const struct plant_factory *pf, long idx, struct reuse *reuse,
                      struct csv_writer *w, struct diag *d)
{
    const struct sweep_grid *g = js->g;
    struct job j = job_of(js, idx);
    struct params p = s->p;
    p.gap_km = g->gap_km[j.i_gap];
    p.p_probe = g->p_probe[j.i_probe];
    p.p_actuator = g->p_actuator[j.i_act];
    p.seed = draw_run_seed(s->p.seed, j.run);
    sweep_channel_apply(g, j.i_chan, &p);
    struct draw dr;
    int rc = draw_make(&dr, &p, p.seed);
    if (rc != CAV_OK)
        return diag_set(d, rc, NULL, 0, NULL, "cannot make the draw of run %d: %s", j.run,
                        cav_strerror(rc));
    double tts_free = NAN;
    struct run_result unc = {.tts_veh_h = NAN, .fuel_kg = NAN, .co2_kg = NAN};
    struct reuse *r = reuse ? &reuse[j.i_chan] : NULL;
    bool reused = r && r->run == j.run;
    if (reused) {
        tts_free = r->tts_free;
    } else {
        rc = label_run(pf, &p, j.run, "nowaves", d);
        if (rc == CAV_OK)
            rc = experiment_free_tts(&p, &dr, pf, &tts_free, d);
        if (r && rc == CAV_OK)
            *r = (struct reuse){.run = j.run, .tts_free = tts_free};
    }
    for (int k = 0; rc == CAV_OK && k < g->n_cases; k++) {
        struct run_result res;
        if (g->cases[k] == CASE_NONE && reused && r->have_none) {
            res = r->none;
            res.wall_s = 0.0;
        } else if ((rc = label_run(pf, &p, j.run, control_case_name(g->cases[k]), d)) != CAV_OK ||
                   (rc = experiment_run(&p, &dr, g->cases[k], pf, NULL, &res, d)) != CAV_OK) {
            break;
        } else if (g->cases[k] == CASE_NONE && r) {
            r->have_none = true;
            r->none = res;
        }
        if (g->cases[k] == CASE_NONE)
            unc = res;
        put_row(w, pf->name, &p, j.run, g->cases[k], &res, &unc, tts_free,
                sweep_grid_has_channel(g));
    }
    draw_release(&dr);
    return rc;
}

static int send_msg(int fd, int32_t job, int32_t code, const char *data, size_t len)
{
    struct msg_head h = {job, code, (uint32_t)len};
    if (write_all(fd, &h, sizeof h) != 0)
        return -1;
    return len ? write_all(fd, data, len) : 0;
}

/* The worker process's body; never returns. */
static void worker_main(const struct scenario *s, const struct job_space *js,
                        const struct plant_factory *pf, int job_fd, int result_fd)
{
    int32_t idx;
    int status = 0;
    struct reuse *reuse = NULL; /* [channel points], when the plant allows */
    if (pf->uncontrolled_ignores_cavs && (reuse = malloc((size_t)js->n_chan * sizeof *reuse)))
        for (long i = 0; i < js->n_chan; i++)
            reuse[i].run = -1;
    while (read_all(job_fd, &idx, sizeof idx) == 0) {
        char *buf = NULL;
        size_t len = 0;
        FILE *mem = open_memstream(&buf, &len);
        struct diag d;
        diag_clear(&d);
        int rc;
        if (!mem) {
            rc = diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory in a worker");
        } else {
            struct csv_writer w;
            csv_writer_wrap(&w, mem, "(rows)");
            rc = worker_job(s, js, pf, idx, reuse, &w, &d);
            if (rc == CAV_OK && (fflush(mem) != 0 || w.failed))
                rc = diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory in a worker");
            fclose(mem);
        }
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

/* ---- the parent ------------------------------------------------------------------- */

static volatile sig_atomic_t stop_signal;

static void on_stop_signal(int sig)
{
    stop_signal = sig;
}

struct worker {
    pid_t pid;
    int job_fd;    /* parent writes job numbers; -1 once closed */
    int result_fd; /* parent reads results; -1 once at EOF      */
    int queued;    /* jobs sent and not yet answered            */
};

/*
 * Progress on stderr.  On a terminal: one line, rewritten at most 4 times a
 * second.  Otherwise (a log file, a Slurm task's output): a line only when
 * a job finished since the last one, and then at most every
 * PROGRESS_LOG_S seconds unless another PROGRESS_LOG_SHARE of the jobs
 * finished; the final line always.  So a log gets at most about
 * 1 / PROGRESS_LOG_SHARE lines plus one every PROGRESS_LOG_S seconds, and
 * never more lines than finished jobs.
 */
#define PROGRESS_TTY_S 0.25
#define PROGRESS_LOG_S 30.0
#define PROGRESS_LOG_SHARE 0.1

struct progress {
    bool on, tty;
    double t0, last;  /* start, time of the last line (s)     */
    long done, total; /* jobs finished by this call, to run   */
    long shown;       /* done at the last line, -1 before any */
};

/* The rate as it reads best: "12.3 jobs/s" from 1 job/s up, else
 * "4.2 s/job" (slow SUMO jobs), "?" before the first job. */
static void progress_rate(char *buf, size_t size, long done, double elapsed)
{
    if (done <= 0 || elapsed <= 0)
        snprintf(buf, size, "? s/job");
    else if ((double)done >= elapsed)
        snprintf(buf, size, "%.1f jobs/s", (double)done / elapsed);
    else
        snprintf(buf, size, "%.1f s/job", elapsed / (double)done);
}

static void progress_duration(char *buf, size_t size, double s)
{
    if (s >= 3600)
        snprintf(buf, size, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
    else if (s >= 60)
        snprintf(buf, size, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
    else
        snprintf(buf, size, "%.0fs", s);
}

/* Whether a line is due now (time t). */
static bool progress_due(const struct progress *pg, double t, bool final)
{
    if (final)
        return pg->tty || pg->done != pg->shown;
    if (pg->tty)
        return t - pg->last >= PROGRESS_TTY_S;
    if (pg->done == pg->shown)
        return false; /* nothing changed */
    double step = PROGRESS_LOG_SHARE * (double)pg->total;
    return t - pg->last >= PROGRESS_LOG_S || (double)(pg->done - pg->shown) >= step;
}

static void progress_show(struct progress *pg, bool final)
{
    if (!pg->on)
        return;
    double t = now_s();
    if (!progress_due(pg, t, final))
        return;
    pg->last = t;
    pg->shown = pg->done;
    double el = t - pg->t0;
    char rate[32], eta[32] = "?", elapsed[32];
    progress_rate(rate, sizeof rate, pg->done, el);
    progress_duration(elapsed, sizeof elapsed, el);
    if (pg->done > 0)
        progress_duration(eta, sizeof eta, el / (double)pg->done * (double)(pg->total - pg->done));
    fprintf(stderr, "%ssweep: %ld/%ld jobs, %s, elapsed %s, ETA %s%s", pg->tty ? "\r" : "",
            pg->done, pg->total, rate, elapsed, eta, pg->tty ? (final ? "\n" : "  ") : "\n");
    fflush(stderr);
}

static int send_job(struct worker *w, int32_t idx)
{
    if (write_all(w->job_fd, &idx, sizeof idx) != 0)
        return -1;
    w->queued++;
    return 0;
}

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

static void stop_workers(struct worker *ws, int n, int sig)
{
    for (int i = 0; i < n; i++) {
        close_fd(&ws[i].job_fd);
        if (ws[i].pid > 0 && sig)
            kill(ws[i].pid, sig);
    }
    for (int i = 0; i < n; i++) {
        if (ws[i].pid > 0)
            while (waitpid(ws[i].pid, NULL, 0) < 0 && errno == EINTR)
                ;
        ws[i].pid = 0;
        close_fd(&ws[i].result_fd);
    }
}

/*
 * Append the rows of job idx whose case slot is not yet in have (the whole
 * job, normally) to out_fd with one write().  rows holds one line per slot.
 * If the write fails, the file is cut back to where it ended: it keeps
 * whole jobs.  -1 with errno on failure.
 */
static int append_job(int out_fd, const char *rows, size_t len, unsigned have, int n_slots,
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
    int rc = write_all(out_fd, buf, n);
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

void sweep_options_default(struct sweep_options *o)
{
    memset(o, 0, sizeof *o);
    o->shard_k = o->shard_m = 1;
    o->progress = true;
    o->stop_after_jobs = -1;
    o->pf = &plant_ctm_factory;
}

int sweep_parse_shard(const char *text, int *k, int *m, struct diag *d)
{
    char *end;
    long a = strtol(text, &end, 10);
    if (end == text || *end != '/')
        goto bad;
    const char *b_text = end + 1;
    long b = strtol(b_text, &end, 10);
    if (end == b_text || *end != '\0' || b < 1 || b > 1000000 || a < 1 || a > b)
        goto bad;
    *k = (int)a;
    *m = (int)b;
    return CAV_OK;
bad:
    return diag_set(d, CAV_EPARSE, "--shard", 0, NULL, "expected K/M with 1 <= K <= M, got '%s'",
                    text);
}

/*
 * The files a sweep or merge into out writes: out, out.meta and out.lock.
 * Refused before any of them is touched: an empty name (CAV_EINVAL), a
 * name too long, and any of them that exists as anything but a regular
 * file (a symlink, even a dangling one, a FIFO, a directory, a device:
 * CAV_EIO naming it, as safefile.h refuses it when opening).
 */
static int output_paths_check(const char *out, struct diag *d)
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

/* What check_output found. */
struct out_state {
    bool existed;          /* FILE was there                    */
    enum header_kind kind; /* its header (HEADER_CURRENT if new) */
};

/*
 * Read-only: if FILE exists, its sidecar must agree with m, its header be
 * this sweep's (or torn/empty), and its rows (marked in have, which is
 * cleared first) be rows of this sweep.  Nothing is changed, so a refused
 * sweep leaves every file as it was.
 */
static int check_output(const char *path, const struct job_space *js, const char *plant,
                        struct sweep_meta *m, unsigned *have, struct out_state *st,
                        struct diag *d)
{
    memset(have, 0, (size_t)js->n_jobs * sizeof *have);
    st->kind = HEADER_CURRENT;
    st->existed = safefile_exists(path);
    if (!st->existed)
        return CAV_OK;
    char mpath[RUN_DIR_PATH_MAX + 8];
    meta_path(mpath, sizeof mpath, path);
    struct sweep_meta *old = malloc(sizeof *old);
    if (!old)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int err = 0;
    int rc = meta_read(old, mpath, &err, d);
    if (rc == CAV_EIO && err == ENOENT)
        rc = diag_set(d, CAV_ECONFLICT, path, 0, NULL,
                      "exists without its sidecar %s: not resuming into it", mpath);
    else if (rc == CAV_EPARSE)
        rc = CAV_ECONFLICT;
    if (rc == CAV_OK)
        rc = meta_compare(old, mpath, m, "this sweep", path, false, d);
    free(old);
    if (rc == CAV_OK)
        rc = header_check(path, &st->kind, d);
    enum header_kind want = sweep_grid_has_channel(js->g) ? HEADER_CHANNEL : HEADER_CURRENT;
    if (rc == CAV_OK && st->kind != want && st->kind != HEADER_EMPTY)
        rc = header_refuse(path, st->kind, "resuming into it (sweep into a new --out)", d);
    if (rc == CAV_OK && st->kind != HEADER_EMPTY)
        rc = scan_existing(path, js, plant, have, d);
    return rc;
}

/* A new FILE: its sidecar m, then FILE itself with its header alone. */
static int create_output(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                         struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    meta_path(mpath, sizeof mpath, path);
    int rc = meta_write(m, mpath, d);
    if (rc != CAV_OK)
        return rc;
    int fd = safefile_open(path, SAFEFILE_EXCLUSIVE, d);
    if (fd < 0)
        return CAV_EIO;
    const char *h = header_of(g);
    int err = write_all(fd, h, strlen(h)) == 0 ? 0 : errno;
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
static int finish_existing(const char *path, const struct sweep_grid *g, struct sweep_meta *m,
                           struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    meta_path(mpath, sizeof mpath, path);
    long cut;
    int rc = cut_torn_tail(path, &cut, d);
    if (rc != CAV_OK)
        return rc;
    if (cut > 0)
        fprintf(stderr, "cavsim: %s: dropped a torn last line (%ld bytes)\n", path, cut);
    enum header_kind kind;
    if ((rc = header_check(path, &kind, d)) != CAV_OK)
        return rc;
    if (kind == HEADER_EMPTY) {
        int fd = safefile_open(path, SAFEFILE_APPEND_EXISTING, d);
        if (fd < 0)
            return CAV_EIO;
        const char *h = header_of(g);
        if (write_all(fd, h, strlen(h)) != 0) {
            int err = errno;
            close(fd);
            return diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(err));
        }
        if (close(fd) != 0)
            return diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(errno));
    }
    /* keep what made the file, with this call's run count and command */
    return meta_write(m, mpath, d);
}

int sweep_run(const struct scenario *s, const struct sweep_options *o, struct sweep_report *report,
              struct diag *d)
{
    memset(report, 0, sizeof *report);
    const struct plant_factory *pf = o->pf ? o->pf : &plant_ctm_factory;
    int runs = o->runs > 0 ? o->runs : s->grid.runs;
    if (s->grid.n_cases < 1 || s->grid.cases[0] != CASE_NONE)
        return diag_set(d, CAV_EINVAL, s->path, 0, "cases", "the sweep needs case none, first");
    if (s->grid.n_cases > 31)
        return diag_set(d, CAV_EINVAL, s->path, 0, "cases", "too many cases");
    struct job_space js;
    job_space_init(&js, &s->grid, runs);
    if (js.n_jobs > INT32_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, "runs", "too many jobs (%ld)", js.n_jobs);

    struct sweep_meta *m = malloc(sizeof *m);
    unsigned *have = calloc((size_t)js.n_jobs, sizeof *have);
    int32_t *todo = malloc((size_t)js.n_jobs * sizeof *todo);
    struct worker *ws = NULL;
    int n_workers = 0, out_fd = -1, lock_fd = -1, rc;
    struct sigaction old_int, old_term, old_pipe;
    bool handlers = false;
    if (!m || !have || !todo) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for %ld jobs", js.n_jobs);
        goto out;
    }
    meta_make(m, s, pf->name, runs, o->shard_k, o->shard_m, o->command_line);
    if ((rc = output_paths_check(o->out_path, d)) != CAV_OK)
        goto out;
    if (o->fill_in && !safefile_exists(o->out_path)) {
        rc = diag_set(d, CAV_ECONFLICT, o->out_path, 0, "--fill-in",
                      "%s: nothing to fill in (merge the shards into it first, or drop "
                      "--fill-in to run the whole sweep)",
                      strerror(ENOENT));
        goto out;
    }
    /* everything checked before the lock (a refused sweep creates no
     * FILE.lock), and again under it: another cavsim may have been at it */
    struct out_state ost;
    if ((rc = check_output(o->out_path, &js, pf->name, m, have, &ost, d)) != CAV_OK ||
        (rc = output_lock(o->out_path, &lock_fd, d)) != CAV_OK ||
        (rc = check_output(o->out_path, &js, pf->name, m, have, &ost, d)) != CAV_OK)
        goto out;
    rc = ost.existed ? finish_existing(o->out_path, &s->grid, m, d)
                     : create_output(o->out_path, &s->grid, m, d);
    if (rc != CAV_OK)
        goto out;

    const unsigned all = (1u << s->grid.n_cases) - 1u;
    long n_todo = 0;
    for (long j = 0; j < js.n_jobs; j++) {
        if (j % o->shard_m != o->shard_k - 1)
            continue;
        report->jobs_total++;
        if ((have[j] & all) == all)
            report->jobs_skipped++;
        else
            todo[n_todo++] = (int32_t)j;
    }
    long n_cpu = sysconf(_SC_NPROCESSORS_ONLN);
    n_workers = o->jobs > 0 ? o->jobs : (n_cpu > 0 ? (int)n_cpu : 1);
    if (n_workers > n_todo)
        n_workers = (int)n_todo;
    if (o->progress)
        fprintf(stderr,
                "sweep: %ld jobs x %d cases (shard %d/%d), %ld already in %s, %ld to run on "
                "%d worker%s\n",
                report->jobs_total, s->grid.n_cases, o->shard_k, o->shard_m, report->jobs_skipped,
                o->out_path, n_todo, n_workers, n_workers == 1 ? "" : "s");
    if (n_todo == 0) {
        rc = CAV_OK;
        goto out;
    }
    out_fd = safefile_open(o->out_path, SAFEFILE_APPEND_EXISTING, d);
    if (out_fd < 0) {
        rc = CAV_EIO;
        goto out;
    }

    /* signals: the parent stops cleanly; a closed pipe is an error, not death */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    stop_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, &old_pipe);
    handlers = true;

    ws = calloc((size_t)n_workers, sizeof *ws);
    if (!ws) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
        goto out;
    }
    for (int i = 0; i < n_workers; i++)
        ws[i].job_fd = ws[i].result_fd = -1;
    fflush(NULL); /* nothing buffered is written twice by a child */
    for (int i = 0; i < n_workers; i++) {
        int jp[2], rp[2];
        if (pipe2(jp, O_CLOEXEC) != 0) { /* a sumo a worker starts inherits neither */
            rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "pipe: %s", strerror(errno));
            goto out;
        }
        if (pipe2(rp, O_CLOEXEC) != 0) {
            close(jp[0]);
            close(jp[1]);
            rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "pipe: %s", strerror(errno));
            goto out;
        }
        pid_t pid = fork();
        if (pid < 0) {
            close(jp[0]), close(jp[1]), close(rp[0]), close(rp[1]);
            rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "fork: %s", strerror(errno));
            goto out;
        }
        if (pid == 0) {
            signal(SIGINT, SIG_DFL);
            signal(SIGTERM, SIG_DFL);
            signal(SIGPIPE, SIG_DFL);
            close(jp[1]);
            close(rp[0]);
            close(out_fd);
            for (int k = 0; k < i; k++) { /* the other workers' pipes */
                close(ws[k].job_fd);
                close(ws[k].result_fd);
            }
            worker_main(s, &js, pf, jp[0], rp[1]);
        }
        close(jp[0]);
        close(rp[1]);
        ws[i].pid = pid;
        ws[i].job_fd = jp[1];
        ws[i].result_fd = rp[0];
    }

    /* the plants are opened in the workers; here we only hand out jobs */
    long next = 0;
    for (int ahead = 0; ahead < JOBS_AHEAD; ahead++)
        for (int i = 0; i < n_workers && next < n_todo; i++)
            if (send_job(&ws[i], todo[next]) == 0)
                next++;
    for (int i = 0; i < n_workers; i++)
        if (next >= n_todo)
            close_fd(&ws[i].job_fd);

    struct progress pg = {o->progress, isatty(STDERR_FILENO) != 0, now_s(), 0, 0, n_todo, 0};
    pg.last = pg.t0;
    struct pollfd *pfd = calloc((size_t)n_workers, sizeof *pfd);
    if (!pfd) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
        goto out;
    }
    rc = CAV_OK;
    while (report->jobs_done < n_todo && rc == CAV_OK) {
        if (stop_signal)
            break;
        for (int i = 0; i < n_workers; i++) {
            pfd[i].fd = ws[i].result_fd;
            pfd[i].events = POLLIN;
            pfd[i].revents = 0;
        }
        int np = poll(pfd, (nfds_t)n_workers, 1000);
        if (np < 0) {
            if (errno == EINTR)
                continue;
            rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "poll: %s", strerror(errno));
            break;
        }
        for (int i = 0; i < n_workers && rc == CAV_OK; i++) {
            if (!(pfd[i].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            struct msg_head h;
            int r = read_all(ws[i].result_fd, &h, sizeof h);
            if (r != 0) {
                int st = 0;
                waitpid(ws[i].pid, &st, 0);
                ws[i].pid = 0;
                close_fd(&ws[i].result_fd);
                if (stop_signal || (r == 1 && ws[i].queued == 0 && ws[i].job_fd < 0))
                    continue; /* interrupted, or a worker that finished its share */
                if (WIFSIGNALED(st))
                    rc = diag_set(d, CAV_EPLANT, NULL, 0, NULL, "sweep worker %d died of signal %d",
                                  i + 1, WTERMSIG(st));
                else
                    rc = diag_set(d, CAV_EPLANT, NULL, 0, NULL,
                                  "sweep worker %d exited (status %d) with jobs pending", i + 1,
                                  WIFEXITED(st) ? WEXITSTATUS(st) : -1);
                break;
            }
            char *payload = malloc((size_t)h.len + 1);
            if (!payload) {
                rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
                break;
            }
            if (h.len && read_all(ws[i].result_fd, payload, h.len) != 0) {
                free(payload);
                rc =
                    diag_set(d, CAV_EPLANT, NULL, 0, NULL, "sweep worker %d: short message", i + 1);
                break;
            }
            payload[h.len] = '\0';
            ws[i].queued--;
            if (h.code != CAV_OK) {
                /* the worker's diagnostic, already "file:line: field: reason" */
                rc = diag_set(d, h.code, NULL, 0, NULL, "%s", payload);
                free(payload);
                break;
            }
            bool torn = o->stop_after_jobs >= 0 && report->jobs_done >= o->stop_after_jobs;
            if (append_job(out_fd, payload, h.len, have[h.job], s->grid.n_cases, torn) != 0) {
                rc =
                    diag_set(d, CAV_EIO, o->out_path, 0, NULL, "write failed: %s", strerror(errno));
                free(payload);
                break;
            }
            free(payload);
            if (torn) { /* testing: die like a killed process, mid-file */
                for (int k = 0; k < n_workers; k++)
                    if (ws[k].pid > 0)
                        kill(ws[k].pid, SIGKILL);
                _exit(99);
            }
            report->jobs_done++;
            pg.done = report->jobs_done;
            if (next < n_todo && ws[i].job_fd >= 0) {
                if (send_job(&ws[i], todo[next]) == 0)
                    next++;
            }
            if (next >= n_todo)
                close_fd(&ws[i].job_fd);
        }
        progress_show(&pg, false);
    }
    free(pfd);
    if (stop_signal) {
        report->signal = stop_signal;
        rc = diag_set(d, CAV_EIO, o->out_path, 0, NULL,
                      "interrupted by signal %d after %ld jobs; run the same command to resume",
                      (int)stop_signal, report->jobs_done);
    }
    progress_show(&pg, true);
out:
    if (ws) {
        stop_workers(ws, n_workers, rc == CAV_OK ? 0 : SIGTERM);
        free(ws);
    }
    if (out_fd >= 0 && close(out_fd) != 0 && rc == CAV_OK)
        rc = diag_set(d, CAV_EIO, o->out_path, 0, NULL, "write failed: %s", strerror(errno));
    output_unlock(lock_fd);
    if (handlers) {
        sigaction(SIGINT, &old_int, NULL);
        sigaction(SIGTERM, &old_term, NULL);
        sigaction(SIGPIPE, &old_pipe, NULL);
    }
    free(m);
    free(have);
    free(todo);
    return rc;
}

/* ---- merge ------------------------------------------------------------------------ */

/* One row of a merge input: its (G, p_p, p_a, run, case) key as numbers
 * (the job on the grid and the case slot), and where it is.  Sorting these
 * finds the keys in two inputs in O(n log n). */
struct merge_key {
    long job;  /* job_index on the grid of the first sidecar */
    int slot;  /* case slot                                  */
    int input; /* index into the inputs                      */
    long row;  /* row in that input                          */
};

static int merge_key_cmp(const void *pa, const void *pb)
{
    const struct merge_key *a = pa, *b = pb;
    if (a->job != b->job)
        return a->job < b->job ? -1 : 1;
    if (a->slot != b->slot)
        return a->slot < b->slot ? -1 : 1;
    if (a->input != b->input)
        return a->input < b->input ? -1 : 1;
    return a->row < b->row ? -1 : a->row > b->row;
}

static bool merge_key_same(const struct merge_key *a, const struct merge_key *b)
{
    return a->job == b->job && a->slot == b->slot;
}

/* Read every input's sidecar (the CSV itself must exist first: its name is
 * the one the user typed), check each one whole and that they describe
 * one sweep: every grid setting, the scenario's fingerprint, seed, plant
 * and --runs agree (only the shard may differ).  The first one's meta is
 * left in *first, its grid in *g. */
static int merge_check_metas(const char *const *in, int n_in, struct sweep_meta *first,
                             struct sweep_meta *m, struct sweep_grid *g, struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8], first_mpath[RUN_DIR_PATH_MAX + 8];
    int err;
    struct sweep_grid *gi = malloc(sizeof *gi);
    if (!gi)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = CAV_OK;
    for (int i = 0; i < n_in && rc == CAV_OK; i++) {
        if (!safefile_exists(in[i])) {
            rc = diag_set(d, CAV_ECONFLICT, in[i], 0, NULL, "cannot open: %s%s", strerror(ENOENT),
                          strchr(in[i], '{') || strstr(in[i], "...")
                              ? " (list every input: the shell did not expand this name)"
                              : "");
            break;
        }
        meta_path(mpath, sizeof mpath, in[i]);
        struct sweep_meta *mm = i == 0 ? first : m;
        if (meta_read(mm, mpath, &err, d) != CAV_OK) {
            rc = CAV_ECONFLICT;
            break;
        }
        if ((rc = meta_validate(mm, mpath, i == 0 ? g : gi, d)) != CAV_OK)
            break;
        snprintf(mm->shard, sizeof mm->shard, "%s", "1/1"); /* shards may differ */
        if (i == 0)
            snprintf(first_mpath, sizeof first_mpath, "%s", mpath);
        else
            rc = meta_compare(first, first_mpath, m, mpath, in[i], true, d);
    }
    free(gi);
    return rc;
}

/* Read input i into r[i] (on the grid g and plant) and add its rows' keys
 * to keys[*n]. */
static int merge_read_input(const char *path, int i, const struct job_space *js, const char *plant,
                            struct sweep_rows *r, struct merge_key **keys, long *n, long *cap,
                            struct diag *d)
{
    enum header_kind kind;
    int rc = header_check(path, &kind, d);
    if (rc != CAV_OK)
        return rc;
    if (kind != HEADER_CURRENT && kind != HEADER_CHANNEL)
        return header_refuse(path, kind, "merging it", d);
    if (kind != (sweep_grid_has_channel(js->g) ? HEADER_CHANNEL : HEADER_CURRENT))
        return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                        "channel columns and the sidecar's grid disagree: not merging it");
    struct sweep_expect e = {js->g, plant};
    if ((rc = sweep_rows_read(r, path, &e, d)) != CAV_OK)
        return rc;
    if (r->torn_line > 0)
        return diag_set(d, CAV_EPARSE, path, r->torn_line, NULL,
                        "the last row is cut short (the sweep writing it was killed): resume "
                        "that sweep with the same command to repair it, then merge");
    for (long q = 0; q < r->n; q++) {
        const struct sweep_row *row = &r->row[q];
        if (*n == *cap) {
            long nc = *cap ? 2 * *cap : 1024;
            struct merge_key *nk = realloc(*keys, (size_t)nc * sizeof *nk);
            if (!nk)
                return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
            *keys = nk;
            *cap = nc;
        }
        struct job j = {row->i_gap, row->i_probe, row->i_act, row->i_chan, row->run};
        (*keys)[*n] = (struct merge_key){job_index(js, j), row->slot, i, q};
        (*n)++;
    }
    return CAV_OK;
}

static volatile sig_atomic_t merge_signal;

static void on_merge_signal(int sig)
{
    merge_signal = sig;
}

/* Write the rows of every table, inputs in order, with a header, to f (the
 * temporary tmp); flushed and synced, not closed.  A SIGINT or SIGTERM
 * (merge_signal) stops it: CAV_EIO. */
static int merge_write(FILE *f, const char *tmp, const struct sweep_rows *r, int n_in,
                       const struct sweep_grid *g, struct diag *d)
{
    fputs(header_of(g), f);
    struct csv_writer w;
    csv_writer_wrap(&w, f, tmp);
    for (int i = 0; i < n_in && !merge_signal; i++)
        for (long q = 0; q < r[i].t.n_rows && !merge_signal; q++) {
            for (int c = 0; c < r[i].t.n_cols; c++)
                csv_field_str(&w, csv_table_get(&r[i].t, q, c));
            csv_row_end(&w);
        }
    if (merge_signal)
        return diag_set(d, CAV_EIO, NULL, 0, NULL,
                        "interrupted by signal %d: nothing written (run the same merge again)",
                        (int)merge_signal);
    if ((fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0) && !w.failed) {
        w.failed = true;
        w.err = errno;
    }
    if (w.failed)
        return diag_set(d, CAV_EIO, tmp, 0, NULL, "write failed: %s",
                        w.err ? strerror(w.err) : "error on the stream");
    return CAV_OK;
}

/*
 * Write the merged rows and the sidecar so that a reader never sees out
 * without its sidecar, nor a part of out: the rows go to a temporary
 * beside out (deleted on SIGINT/SIGTERM), then the sidecar is written
 * (temporary and rename), then the temporary is renamed to out.  A merge
 * killed at any moment leaves no out (at most a temporary out.tmp.XXXXXX
 * after SIGKILL, and a sidecar without its CSV, which a merge replaces).
 */
static int merge_commit(const char *out, const struct sweep_rows *r, int n_in,
                        const struct sweep_grid *g, struct sweep_meta *meta, struct diag *d)
{
    struct sigaction sa, old_int, old_term;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_merge_signal;
    sigemptyset(&sa.sa_mask);
    merge_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    char tmp[RUN_DIR_PATH_MAX + 32], mpath[RUN_DIR_PATH_MAX + 8];
    meta_path(mpath, sizeof mpath, out);
    int rc = CAV_EIO;
    FILE *f = safefile_temp_beside(out, tmp, sizeof tmp, d);
    if (f && (rc = merge_write(f, tmp, r, n_in, g, d)) == CAV_OK &&
        (rc = meta_write(meta, mpath, d)) == CAV_OK) {
        rc = safefile_commit(f, tmp, out, d); /* closes f, unlinks tmp on failure */
        f = NULL;
        if (rc != CAV_OK)
            unlink(mpath);
    }
    if (f) {
        fclose(f);
        unlink(tmp);
    }
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    return rc;
}

/* CAV_ECONFLICT if out exists (a merge never overwrites). */
static int merge_out_absent(const char *out, struct diag *d)
{
    return safefile_exists(out)
               ? diag_set(d, CAV_ECONFLICT, out, 0, NULL, "exists: not overwriting it")
               : CAV_OK;
}

/* Of the sorted keys, the row whose key an earlier row has (the first in
 * input order), refused naming it; CAV_OK if every key is once. */
static int merge_find_twice(const struct merge_key *keys, long n_keys, const struct sweep_rows *r,
                            const char *const *in, struct diag *d)
{
    long dup = -1;
    for (long q = 1; q < n_keys; q++)
        if (merge_key_same(&keys[q], &keys[q - 1]) &&
            (dup < 0 || keys[q].input < keys[dup].input ||
             (keys[q].input == keys[dup].input && keys[q].row < keys[dup].row)))
            dup = q;
    if (dup < 0)
        return CAV_OK;
    const struct merge_key *k = &keys[dup];
    const struct csv_table *t = &r[k->input].t;
    const struct sweep_row *row = &r[k->input].row[k->row];
    return diag_set(d, CAV_ECONFLICT, in[k->input], row->line, NULL,
                    keys[dup - 1].input == k->input
                        ? "row (G %s, p_p %s, p_a %s, run %d, %s) appears twice"
                        : "row (G %s, p_p %s, p_a %s, run %d, %s) is already in an earlier "
                          "input",
                    csv_table_get(t, k->row, 1), csv_table_get(t, k->row, 2),
                    csv_table_get(t, k->row, 3), row->run, control_case_name(row->c));
}

int sweep_merge(const char *out, const char *const *in, int n_in, const char *command_line,
                struct diag *d)
{
    if (n_in < 1)
        return diag_set(d, CAV_EPARSE, NULL, 0, NULL, "merge needs at least one input");
    int rc = output_paths_check(out, d);
    if (rc == CAV_OK)
        rc = merge_out_absent(out, d);
    if (rc != CAV_OK)
        return rc;
    int lock_fd = -1;
    struct sweep_meta *first = malloc(sizeof *first), *m = malloc(sizeof *m);
    struct sweep_grid *g = malloc(sizeof *g);
    struct sweep_rows *r = calloc((size_t)n_in, sizeof *r);
    struct merge_key *keys = NULL;
    long n_keys = 0, cap_keys = 0;
    if (!first || !m || !g || !r) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
        goto out;
    }
    /* every input checked before the lock: a refused merge creates nothing */
    if ((rc = merge_check_metas(in, n_in, first, m, g, d)) != CAV_OK)
        goto out;
    struct job_space js;
    job_space_init(&js, g, 1);
    for (int i = 0; i < n_in && rc == CAV_OK; i++)
        rc = merge_read_input(in[i], i, &js, first->plant, &r[i], &keys, &n_keys, &cap_keys, d);
    if (rc != CAV_OK)
        goto out;
    qsort(keys, (size_t)n_keys, sizeof *keys, merge_key_cmp);
    if ((rc = merge_find_twice(keys, n_keys, r, in, d)) != CAV_OK)
        goto out;
    if ((rc = output_lock(out, &lock_fd, d)) != CAV_OK || (rc = merge_out_absent(out, d)) != CAV_OK)
        goto out;
    snprintf(first->command, sizeof first->command, "%s", command_line ? command_line : "");
    snprintf(first->cavsim_version, sizeof first->cavsim_version, "%s", cavsim_version());
    snprintf(first->cavsim_commit, sizeof first->cavsim_commit, "%s", cavsim_commit());
    rc = merge_commit(out, r, n_in, g, first, d);
out:
    free(keys);
    if (r)
        for (int i = 0; i < n_in; i++)
            sweep_rows_free(&r[i]);
    free(r);
    free(g);
    free(first);
    free(m);
    output_unlock(lock_fd);
    return rc;
}
