/*
 * run_output.c - the files of one run directory (see run_output.h).
 *
 * Its divisions, in order:
 *   the per-step tables   their headers and the rows the step sink
 *                         (experiment.h) hands over, with the output limit
 *   the run directory     the four tables opened and closed
 *   the run record        params.ini's #@run lines, written and read back
 *   the output directory  DIR written into a temporary and swapped in whole
 *   the temporaries' locks
 */
#define _DEFAULT_SOURCE   /* mkdir modes on older libcs */
#define _XOPEN_SOURCE 700 /* nftw */
#include "io/run_output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "util/decimal.h"
#include "util/diag.h"
#include "util/safefile.h"
#include "util/version.h"
#include "estimation/tracker.h"
#include "plant/plant_registry.h"

static const char *const table_name[4] = {"density.csv", "estimate.csv", "cavs.csv", "waves.csv"};
static const char *const density_cols[] = {"t_s", "cell", "rho_veh_per_km", NULL};
static const char *const estimate_cols[] = {"t_s", "cell", "rho_hat", NULL};
static const char *const cavs_cols[] = {"t_s",   "id",    "type",    "y_km",
                                        "v_kmh", "u_kmh", "sensing", NULL};
static const char *const waves_cols[] = {"t_s",     "wave",  "tail_cell", "head_cell",
                                         "head_km", "rho_c", "source",    NULL};
static const char *const *const table_cols[4] = {density_cols, estimate_cols, cavs_cols,
                                                 waves_cols};

static int join(char *out, size_t size, const char *dir, const char *name, struct diag *d)
{
    int n = snprintf(out, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EIO, dir, 0, NULL, "path too long");
    return CAV_OK;
}

/* ---- the per-step tables: their rows, from the step sink ---- */

static void write_cells(struct csv_writer *w, double t_s, const double *rho, int n)
{
    for (int i = 0; i < n; i++) {
        csv_field_num(w, t_s, 10);
        csv_field_int(w, i);
        csv_field_num(w, rho[i], 10);
        csv_row_end(w);
    }
}

static void write_cavs(struct csv_writer *w, double t_s, const struct plant_view *v,
                       const double *u, const bool *sensing)
{
    for (int k = 0; k < v->n_cavs; k++) {
        csv_field_num(w, t_s, 10);
        csv_field_int(w, v->cavs[k].id);
        csv_field_str(w, cav_type_name(v->cavs[k].type));
        csv_field_num(w, v->cavs[k].y_km, 10);
        csv_field_num(w, v->cavs[k].v_kmh, 10);
        csv_field_num(w, u[k], 10);
        csv_field_int(w, sensing[k]);
        csv_row_end(w);
    }
}

static void write_wave(struct csv_writer *w, double t_s, int id, int tail, int head, double z_km,
                       double rho_c, const char *source)
{
    csv_field_num(w, t_s, 10);
    csv_field_int(w, id);
    csv_field_int(w, tail);
    csv_field_int(w, head);
    csv_field_num(w, z_km, 10);
    csv_field_num(w, rho_c, 10);
    csv_field_str(w, source);
    csv_row_end(w);
}

static void write_waves(struct csv_writer *w, double t_s, const struct plant_view *v,
                        const struct tracker *tr)
{
    for (int k = 0; k < v->n_waves; k++)
        write_wave(w, t_s, v->waves[k].id, v->waves[k].tail_cell, v->waves[k].head_cell,
                   v->waves[k].head_km, v->waves[k].rho_c, "plant");
    for (int k = 0; k < tr->n; k++)
        write_wave(w, t_s, tr->w[k].id, tr->w[k].tail_cell, tr->w[k].head_cell, tr->w[k].z_km,
                   tr->w[k].rho_c, "tracker");
}

/* The second guard of max_output_mb (the first, run_output_check_size,
 * refuses a run whose size must pass it): after a step's rows, the tables
 * together against the limit.  Only whole rows are ever written, so a run
 * stopped here leaves whole rows.  CAV_OK, or CAV_EIO naming the largest
 * table. */
static int output_guard(const struct run_outputs *out, const struct params *p, double t_s,
                        struct diag *d)
{
    struct csv_writer *const w[4] = {out->density, out->estimate, out->cavs, out->waves};
    double total = 0.0, most = -1.0;
    const char *largest = NULL;
    for (int k = 0; k < 4; k++) {
        long pos = w[k] && w[k]->f ? ftell(w[k]->f) : -1;
        if (pos < 0)
            continue;
        total += (double)pos;
        if ((double)pos > most) {
            most = (double)pos;
            largest = w[k]->path;
        }
    }
    if (total <= p->max_output_mb * 1e6)
        return CAV_OK;
    return diag_set(d, CAV_EIO, largest, 0, "max_output_mb",
                    "the run's tables passed the output limit of %g MB at t = %g s: stopped, "
                    "whole rows kept (--set max_output_mb=N to allow more)",
                    p->max_output_mb, t_s);
}

/* The sink of run_outputs_sink: the step's rows of the tables asked for,
 * then the size limit. */
static int outputs_step(void *ctx, const struct params *p, const struct step_record *r,
                        struct diag *d)
{
    const struct run_outputs *out = ctx;
    if (out->density)
        write_cells(out->density, r->t_s, r->v->rho, r->v->n_cells);
    if (out->estimate)
        write_cells(out->estimate, r->t_s, r->rho_hat, r->v->n_cells);
    if (out->cavs)
        write_cavs(out->cavs, r->t_s, r->v, r->u_kmh, r->sensing);
    if (out->waves)
        write_waves(out->waves, r->t_s, r->v, r->tr);
    return output_guard(out, p, r->t_s, d);
}

struct step_sink run_outputs_sink(struct run_outputs *o)
{
    return (struct step_sink){outputs_step, o};
}

/* ---- the run directory ---- */

int run_dir_open(struct run_dir *rd, const char *dir, struct diag *d)
{
    memset(rd, 0, sizeof *rd);
    int rc = safefile_mkdirs(dir, d);
    if (rc != CAV_OK)
        return rc;
    snprintf(rd->dir, sizeof rd->dir, "%s", dir);
    /* summary.csv is written last, by a run that finished: one left from an
     * earlier run would mark these new tables complete */
    char summary[RUN_DIR_PATH_MAX];
    if (join(summary, sizeof summary, dir, "summary.csv", d) != CAV_OK)
        return CAV_EIO;
    if (remove(summary) != 0 && errno != ENOENT)
        return diag_set(d, CAV_EIO, summary, 0, NULL, "cannot remove the old summary: %s",
                        strerror(errno));
    for (int k = 0; k < 4; k++) {
        if ((rc = join(rd->path[k], sizeof rd->path[k], dir, table_name[k], d)) != CAV_OK)
            goto fail;
        if ((rc = csv_writer_open(&rd->w[k], rd->path[k], "w", d)) != CAV_OK)
            goto fail;
        rd->n_open++;
        csv_header(&rd->w[k], table_cols[k]);
        if (rd->w[k].failed) {
            rd->n_open--;
            rc = csv_writer_close(&rd->w[k], d);
            goto fail;
        }
    }
    rd->out.density = &rd->w[0];
    rd->out.estimate = &rd->w[1];
    rd->out.cavs = &rd->w[2];
    rd->out.waves = &rd->w[3];
    rd->sink = run_outputs_sink(&rd->out);
    return CAV_OK;
fail:
    for (int k = 0; k < rd->n_open; k++)
        csv_writer_close(&rd->w[k], NULL);
    rd->n_open = 0;
    return rc;
}

int run_dir_close(struct run_dir *rd, struct diag *d)
{
    int rc = CAV_OK;
    for (int k = 0; k < rd->n_open; k++) {
        int r = csv_writer_close(&rd->w[k], rc == CAV_OK ? d : NULL);
        if (rc == CAV_OK)
            rc = r;
    }
    rd->n_open = 0;
    memset(&rd->out, 0, sizeof rd->out);
    return rc;
}

/* ---- the run record in params.ini ---- */

#define RECORD_TAG "#@run "
#define RECORD_MORE "#@run+ "
#define RECORD_CHUNK 150 /* value characters per line: lines stay < 200 */

/* One "#@run key = value" line, continued by "#@run+ " lines. */
static void record_put(FILE *f, const char *key, const char *value)
{
    size_t n = strlen(value), pos = 0;
    fprintf(f, RECORD_TAG "%s = %.*s\n", key, RECORD_CHUNK, value);
    for (pos = n < RECORD_CHUNK ? n : RECORD_CHUNK; pos < n; pos += RECORD_CHUNK)
        fprintf(f, RECORD_MORE "%.*s\n", RECORD_CHUNK, value + pos);
}

static void record_write(FILE *f, const struct run_record *rec)
{
    fprintf(f, "# written by cavsim %s (commit %s)\n", cavsim_version(), cavsim_commit());
    fprintf(f, "# 'cavsim run THIS_FILE --out DIR' redoes the run: the #@run lines give its\n"
               "# case, plant and SUMO options (options on the command line win)\n");
    if (!rec)
        return;
    if (rec->case_name[0])
        record_put(f, "case", rec->case_name);
    if (rec->plant[0])
        record_put(f, "plant", rec->plant);
    for (int i = 0; i < rec->n_opts; i++)
        record_put(f, rec->opt_key[i], rec->opt_val[i]);
}

/* Append text to the value `last` points at (a continuation line). */
static int record_append(char *value, const char *text, const char *path, long ln, struct diag *d)
{
    size_t used = strlen(value), n = strlen(text);
    if (used + n >= RUN_RECORD_VALUE_MAX)
        return diag_set(d, CAV_EPARSE, path, ln, NULL, "#@run value too long");
    memcpy(value + used, text, n + 1);
    return CAV_OK;
}

/* Parse one "key = value" of a #@run line into rec; *last gets the value
 * buffer a continuation line extends. */
static int record_parse_line(char *text, struct run_record *rec, char **last, const char *path,
                             long ln, struct diag *d)
{
    char *eq = strstr(text, " = ");
    if (!eq)
        return diag_set(d, CAV_EPARSE, path, ln, NULL, "expected '#@run key = value'");
    *eq = '\0';
    const char *key = text, *value = eq + 3;
    char *dst;
    size_t size;
    if (strcmp(key, "case") == 0) {
        dst = rec->case_name, size = sizeof rec->case_name;
    } else if (strcmp(key, "plant") == 0) {
        dst = rec->plant, size = sizeof rec->plant;
    } else if (strncmp(key, "sumo-", 5) == 0 || strcmp(key, "gui") == 0 ||
               strcmp(key, "screenshots") == 0) {
        if (rec->n_opts >= RUN_RECORD_OPTS_MAX)
            return diag_set(d, CAV_EPARSE, path, ln, key, "too many #@run options");
        if (strlen(key) >= sizeof rec->opt_key[0])
            return diag_set(d, CAV_EPARSE, path, ln, NULL, "#@run key too long");
        snprintf(rec->opt_key[rec->n_opts], sizeof rec->opt_key[0], "%s", key);
        rec->opt_line[rec->n_opts] = ln;
        dst = rec->opt_val[rec->n_opts++], size = RUN_RECORD_VALUE_MAX;
    } else {
        return diag_set(d, CAV_EPARSE, path, ln, key, "unknown #@run key");
    }
    if (strlen(value) >= size)
        return diag_set(d, CAV_EPARSE, path, ln, key, "#@run value too long");
    snprintf(dst, size, "%s", value);
    *last = dst;
    return CAV_OK;
}

int run_output_read_record(const char *path, struct run_record *rec, struct diag *d)
{
    memset(rec, 0, sizeof *rec);
    FILE *f = safefile_fopen_read(path, d);
    if (!f)
        return CAV_EIO;
    char line[1024], *last = NULL;
    long ln = 0;
    int rc = CAV_OK;
    while (rc == CAV_OK && fgets(line, sizeof line, f)) {
        ln++;
        line[strcspn(line, "\r\n")] = '\0';
        if (strncmp(line, RECORD_TAG, strlen(RECORD_TAG)) == 0)
            rc = record_parse_line(line + strlen(RECORD_TAG), rec, &last, path, ln, d);
        else if (strncmp(line, RECORD_MORE, strlen(RECORD_MORE)) == 0)
            rc = last ? record_append(last, line + strlen(RECORD_MORE), path, ln, d)
                      : diag_set(d, CAV_EPARSE, path, ln, NULL, "#@run+ without a #@run line");
        else
            last = NULL;
    }
    fclose(f);
    return rc;
}

int run_output_write_params(const char *dir, const struct scenario *s, const struct run_record *rec,
                            struct diag *d)
{
    char path[RUN_DIR_PATH_MAX];
    int rc = join(path, sizeof path, dir, "params.ini", d);
    if (rc != CAV_OK)
        return rc;
    FILE *f = safefile_fopen(path, SAFEFILE_TRUNCATE, d);
    if (!f)
        return CAV_EIO;
    errno = 0;
    record_write(f, rec);
    rc = scenario_write(s, f);
    int err = rc != CAV_OK ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !err)
        err = errno;
    if (err) {
        remove(path); /* a params.ini is whole or absent */
        return diag_set(d, CAV_EIO, path, 0, NULL, "write failed: %s", strerror(err));
    }
    return CAV_OK;
}

int run_output_write_summary(const char *dir, const struct run_summary *s, struct diag *d)
{
    char path[RUN_DIR_PATH_MAX];
    int rc = join(path, sizeof path, dir, "summary.csv", d);
    if (rc != CAV_OK)
        return rc;
    struct csv_writer w;
    if ((rc = csv_writer_open(&w, path, "w", d)) != CAV_OK)
        return rc;
    struct run_summary row = *s;
    row.version = cavsim_version_string();
    result_columns_write_header(&w, RESULT_SUMMARY);
    result_columns_write_row(&w, RESULT_SUMMARY, &row);
    return csv_writer_close(&w, d);
}

void run_record_fill(struct run_record *rec, const char *case_name, const char *plant, int n,
                     const char *const *keys, const char *const *values)
{
    memset(rec, 0, sizeof *rec);
    snprintf(rec->case_name, sizeof rec->case_name, "%s", case_name);
    snprintf(rec->plant, sizeof rec->plant, "%s", plant);
    const struct plant_kind *k = plant_find(plant);
    if (!k || !k->caps.options)
        return;
    for (int i = 0; i < n && i < RUN_RECORD_OPTS_MAX; i++) {
        snprintf(rec->opt_key[i], sizeof rec->opt_key[i], "%s", keys[i]);
        snprintf(rec->opt_val[i], sizeof rec->opt_val[i], "%s", values[i]);
    }
    rec->n_opts = n < RUN_RECORD_OPTS_MAX ? n : RUN_RECORD_OPTS_MAX;
}

int run_output_finish(struct run_dir *rd, int rc, const char *dir, const struct scenario *s,
                      const struct run_record *rec, const struct run_summary *sum, struct diag *d)
{
    struct diag d2;
    diag_clear(&d2);
    int rc2 = rd ? run_dir_close(rd, &d2) : CAV_OK;
    if (rc == CAV_OK && rc2 != CAV_OK) {
        rc = rc2;
        *d = d2;
    }
    if (rc != CAV_OK || !dir)
        return rc;
    rc = run_output_write_params(dir, s, rec, d);
    return rc == CAV_OK ? run_output_write_summary(dir, sum, d) : rc;
}

/* ---- the output directory, replaced whole ---- */

static const char *const run_names[] = {"density.csv", "estimate.csv", "cavs.csv", "waves.csv",
                                        "params.ini",  "summary.csv",  NULL};
static const char *const compare_names[] = {"compare.csv", NULL};

/* A subdirectory a kind's directory may hold: a run's, the files of a
 * plant that writes its own (DIR/sumo); a compare's, each plant's runs. */
static bool own_subdir(enum run_out_kind kind, const char *name)
{
    const struct plant_kind *k = plant_find(name);
    return k && (kind != RUN_OUT_RUN || k->caps.outputs);
}

static int name_index(const char *const *names, const char *name)
{
    for (int i = 0; names[i]; i++)
        if (strcmp(names[i], name) == 0)
            return i;
    return -1;
}

/* Whether dir (a directory) holds only kind's names, at least one of its
 * files (*empty: nothing at all); *stranger gets the first other name.
 * with_lock: a temporary's RUN_OUT_LOCK is not a stranger. */
static int dir_is_kind(const char *dir, enum run_out_kind kind, bool with_lock, bool *ok,
                       bool *empty, char *stranger, size_t size, struct diag *d)
{
    const char *const *names = kind == RUN_OUT_RUN ? run_names : compare_names;
    DIR *dp = opendir(dir);
    if (!dp)
        return diag_set(d, CAV_EIO, dir, 0, NULL, "cannot read the directory: %s", strerror(errno));
    bool own_file = false, other = false;
    *empty = true;
    struct dirent *e;
    while ((e = readdir(dp)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0 ||
            (with_lock && strcmp(e->d_name, RUN_OUT_LOCK) == 0))
            continue;
        *empty = false;
        int i = name_index(names, e->d_name);
        if (i < 0 && !own_subdir(kind, e->d_name) && !other) {
            other = true;
            diag_escape(stranger, size, e->d_name);
        }
        own_file |= i >= 0;
    }
    closedir(dp);
    *ok = !other && own_file;
    return CAV_OK;
}

int run_out_check_dir(const char *dir, struct diag *d)
{
    struct stat st;
    if (lstat(dir, &st) != 0)
        return errno == ENOENT
                   ? CAV_OK
                   : diag_set(d, CAV_EIO, dir, 0, NULL, "cannot stat: %s", strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return diag_set(d, CAV_EIO, dir, 0, "output directory",
                        S_ISLNK(st.st_mode) ? "is a symlink; give the directory it points to"
                                            : "exists and is not a directory");
    bool ok = false, empty = false;
    char stranger[128] = "";
    int rc = dir_is_kind(dir, RUN_OUT_RUN, true, &ok, &empty, stranger, sizeof stranger, d);
    if (rc == CAV_OK && !ok && !empty)
        rc = diag_set(d, CAV_EINVAL, dir, 0, "output directory",
                      "not the directory of a cavsim run%s%s (nothing written: a run writes "
                      "only into a new or empty directory or one of its own kind)",
                      stranger[0] ? ": it holds " : "", stranger);
    return rc;
}

static mode_t current_umask(void)
{
    mode_t mask = umask(0);
    umask(mask);
    return mask;
}

/* rm -rf path, never following a symlink; 0 or -1. */
static int remove_tree(const char *path)
{
    return safefile_remove_contents(path, true);
}

/* ---- the temporaries' locks ---- */

/* A write lock on all of fd, without waiting; 0 or -1. */
static int lock_whole(int fd)
{
    struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    return fcntl(fd, F_SETLK, &fl);
}

/* Lock tmp (a new, empty temporary): its lock file is made under a
 * temporary name, locked, then named RUN_OUT_LOCK, so that the name is
 * never seen unlocked.  Returns the held descriptor, or -1 where the file
 * system has no locks (the temporary is then never taken for a dead one). */
static int lock_temp(const char *tmp)
{
    char part[RUN_DIR_PATH_MAX + 64], name[RUN_DIR_PATH_MAX + 64];
    snprintf(part, sizeof part, "%s/%s.XXXXXX", tmp, RUN_OUT_LOCK);
    snprintf(name, sizeof name, "%s/%s", tmp, RUN_OUT_LOCK);
    int fd = mkstemp(part);
    if (fd < 0)
        return -1;
    if (fcntl(fd, F_SETFD, FD_CLOEXEC) != 0 || lock_whole(fd) != 0 || rename(part, name) != 0) {
        close(fd);
        unlink(part);
        return -1;
    }
    return fd;
}

/* Drop the temporary's lock: its file first (so DIR never holds it), the
 * lock with the descriptor, after the swap. */
static void unlink_lock(const struct run_out *o)
{
    char name[RUN_DIR_PATH_MAX + 64];
    snprintf(name, sizeof name, "%s/%s", o->tmp, RUN_OUT_LOCK);
    if (o->lock_fd >= 0)
        unlink(name);
}

static void release_lock(struct run_out *o)
{
    if (o->lock_fd >= 0)
        close(o->lock_fd);
    o->lock_fd = -1;
}

/* Whether path (a temporary of another command) is a dead command's: its
 * lock file can be locked now, and is still the one at its name. */
static bool temp_is_dead(const char *path)
{
    char name[RUN_DIR_PATH_MAX + 300];
    snprintf(name, sizeof name, "%s/%s", path, RUN_OUT_LOCK);
    int fd = open(name, O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return false;
    struct stat held, named;
    bool dead = fstat(fd, &held) == 0 && S_ISREG(held.st_mode) && lock_whole(fd) == 0 &&
                lstat(name, &named) == 0 && named.st_ino == held.st_ino &&
                named.st_dev == held.st_dev;
    close(fd); /* the lock goes with it; a dead command's temporary has no other user */
    return dead;
}

/* Whether name is base + ".tmp." + mkdtemp's six characters. */
static bool is_temp_of(const char *name, const char *base, size_t bn)
{
    return strncmp(name, base, bn) == 0 && strncmp(name + bn, ".tmp.", 5) == 0 &&
           strlen(name + bn + 5) == 6 && strchr(name + bn + 5, '.') == NULL;
}

/* Remove the temporaries beside o->dir of commands that no longer exist;
 * name the others in o->stale. */
static void remove_dead_temps(struct run_out *o)
{
    char parent[RUN_DIR_PATH_MAX];
    const char *slash = strrchr(o->dir, '/');
    const char *base = slash ? slash + 1 : o->dir;
    if (slash)
        snprintf(parent, sizeof parent, "%.*s", slash == o->dir ? 1 : (int)(slash - o->dir),
                 o->dir);
    else
        snprintf(parent, sizeof parent, ".");
    DIR *dp = opendir(parent);
    if (!dp)
        return;
    size_t bn = strlen(base);
    struct dirent *e;
    while ((e = readdir(dp)) != NULL) {
        if (!is_temp_of(e->d_name, base, bn))
            continue;
        char path[RUN_DIR_PATH_MAX + 16];
        int n = snprintf(path, sizeof path, "%.*s%s", (int)(base - o->dir), o->dir, e->d_name);
        struct stat st;
        if (n < 0 || (size_t)n >= sizeof path || lstat(path, &st) != 0 || !S_ISDIR(st.st_mode))
            continue;
        if (temp_is_dead(path) && remove_tree(path) == 0)
            continue;
        if (o->n_stale < RUN_OUT_STALE_MAX)
            diag_escape(o->stale[o->n_stale], sizeof o->stale[0], path);
        o->n_stale++;
    }
    closedir(dp);
}

/* The fresh temporary beside o->dir, locked. */
static int make_temp(struct run_out *o, struct diag *d)
{
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp.XXXXXX", o->dir); /* beside DIR */
    if (!mkdtemp(o->tmp))
        return diag_set(d, CAV_EIO, o->tmp, 0, NULL, "cannot create: %s", strerror(errno));
    if (chmod(o->tmp, 0777 & ~current_umask()) != 0) { /* mkdtemp's 0700: as mkdir would */
        int err = errno;
        rmdir(o->tmp);
        return diag_set(d, CAV_EIO, o->tmp, 0, NULL, "cannot chmod: %s", strerror(err));
    }
    o->lock_fd = lock_temp(o->tmp);
    return CAV_OK;
}

int run_out_begin(struct run_out *o, const char *dir, enum run_out_kind kind, struct diag *d)
{
    memset(o, 0, sizeof *o);
    o->lock_fd = -1;
    size_t n = strlen(dir);
    while (n > 1 && dir[n - 1] == '/')
        n--;
    const char *base = dir + n;
    while (base > dir && base[-1] != '/')
        base--;
    size_t bn = n - (size_t)(base - dir);
    if (n == 0 || (bn == 1 && base[0] == '.') || (bn == 2 && strncmp(base, "..", 2) == 0) ||
        (n == 1 && dir[0] == '/'))
        return diag_set(d, CAV_EINVAL, dir, 0, "--out", "expected the name of a directory");
    if (n + 16 >= sizeof o->dir)
        return diag_set(d, CAV_EINVAL, dir, 0, "--out", "path too long");
    snprintf(o->dir, sizeof o->dir, "%.*s", (int)n, dir);
    const char *what = kind == RUN_OUT_RUN ? "run" : "compare";
    struct stat st;
    if (lstat(o->dir, &st) == 0) {
        if (S_ISLNK(st.st_mode))
            return diag_set(d, CAV_EINVAL, o->dir, 0, "--out",
                            "is a symlink; give the directory it points to");
        if (!S_ISDIR(st.st_mode))
            return diag_set(d, CAV_EINVAL, o->dir, 0, "--out", "exists and is not a directory");
        bool ok = false, empty = false;
        char stranger[128] = "";
        int rc = dir_is_kind(o->dir, kind, false, &ok, &empty, stranger, sizeof stranger, d);
        if (rc != CAV_OK)
            return rc;
        if (!ok && !empty)
            return diag_set(d, CAV_EINVAL, o->dir, 0, "--out",
                            "not the directory of a cavsim %s%s%s (nothing written; a %s "
                            "replaces only a directory of its own kind or an empty one)",
                            what, stranger[0] ? ": it holds " : "", stranger, what);
        o->had_old = !empty;
    } else if (errno != ENOENT) {
        return diag_set(d, CAV_EIO, o->dir, 0, NULL, "cannot stat: %s", strerror(errno));
    }
    remove_dead_temps(o);
    if (!o->had_old) { /* nothing to keep: the run writes in DIR itself */
        snprintf(o->tmp, sizeof o->tmp, "%s", o->dir);
        return safefile_mkdirs_top(o->dir, o->made_top, sizeof o->made_top, d);
    }
    return make_temp(o, d);
}

int run_out_commit(struct run_out *o, struct diag *d)
{
    if (!o->had_old)
        return CAV_OK; /* written in place */
    char old[RUN_DIR_PATH_MAX + 16];
    snprintf(old, sizeof old, "%s.old.XXXXXX", o->dir);
    int err = 0;
    unlink_lock(o);
    if (!mkdtemp(old) || rename(o->dir, old) != 0) { /* onto the empty directory mkdtemp made */
        err = errno;
        rmdir(old);
    } else if (rename(o->tmp, o->dir) != 0) {
        err = errno;
        rename(old, o->dir); /* defensive: put the old run back */
    } else {
        remove_tree(old);
        release_lock(o);
        return CAV_OK;
    }
    remove_tree(o->tmp);
    release_lock(o);
    return diag_set(d, CAV_EIO, o->dir, 0, NULL, "cannot replace the old directory: %s",
                    strerror(err));
}

void run_out_rename_diag(const struct run_out *o, struct diag *d)
{
    size_t n = strlen(o->tmp);
    if (!d || !o->had_old || strncmp(d->file, o->tmp, n) != 0)
        return;
    char name[sizeof d->file];
    size_t used = 0;
    for (const char *p = o->dir; *p && used + 1 < sizeof name; p++)
        name[used++] = *p;
    for (const char *p = d->file + n; *p && used + 1 < sizeof name; p++)
        name[used++] = *p;
    name[used] = '\0';
    memcpy(d->file, name, sizeof name);
}

void run_out_abort(struct run_out *o, struct diag *d)
{
    run_out_rename_diag(o, d);
    if (!o->had_old) { /* refused before its first row: DIR as it was before */
        if (safefile_tree_only_headers(o->dir, 2) == 1 &&
            safefile_remove_contents(o->dir, o->made_top[0] != '\0') == 0)
            safefile_rmdir_parents(o->dir, o->made_top);
        return;
    }
    remove_tree(o->tmp); /* the old DIR stays; what the failed run wrote goes */
    release_lock(o);
    if (d) {
        size_t used = strlen(d->reason);
        snprintf(d->reason + used, sizeof d->reason - used, "%s",
                 " (the old directory is left as it was)");
    }
}
