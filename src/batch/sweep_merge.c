/*
 * sweep_merge.c - merging sweep files (see sweep_merge.h).
 */
#define _DEFAULT_SOURCE /* fsync */
#include "batch/sweep_merge.h"

#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util/csvio.h"
#include "io/run_output.h"
#include "util/safefile.h"
#include "util/stop_signal.h"
#include "batch/sweep_channel.h"
#include "batch/sweep_file.h"
#include "batch/sweep_meta.h"
#include "batch/sweep_plan.h"
#include "batch/sweep_rows.h"
#include "util/version.h"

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
        sweep_meta_path(mpath, sizeof mpath, in[i]);
        struct sweep_meta *mm = i == 0 ? first : m;
        if (sweep_meta_read(mm, mpath, &err, d) != CAV_OK) {
            rc = CAV_ECONFLICT;
            break;
        }
        if ((rc = sweep_meta_validate(mm, mpath, i == 0 ? g : gi, d)) != CAV_OK)
            break;
        snprintf(mm->shard, sizeof mm->shard, "%s", "1/1"); /* shards may differ */
        if (i == 0)
            snprintf(first_mpath, sizeof first_mpath, "%s", mpath);
        else
            rc = sweep_meta_compare(first, first_mpath, m, mpath, in[i], true, d);
    }
    free(gi);
    return rc;
}

/* Read input i into r[i] (on the grid g and plant) and add its rows' keys
 * to keys[*n]. */
static int merge_read_input(const char *path, int i, const struct sweep_plan *js, const char *plant,
                            struct sweep_rows *r, struct merge_key **keys, long *n, long *cap,
                            struct diag *d)
{
    enum sweep_header_kind kind;
    int rc = sweep_file_header(path, &kind, d);
    if (rc != CAV_OK)
        return rc;
    if (kind == SWEEP_HDR_OLD || kind == SWEEP_HDR_FOREIGN || kind == SWEEP_HDR_EMPTY)
        return sweep_file_header_refuse(path, kind, "merging it", d);
    if (kind != sweep_header_kind_of(js->g))
        return diag_set(d, CAV_ECONFLICT, path, 1, NULL,
                        "channel or controller columns and the sidecar's grid disagree: not "
                        "merging it");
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
        struct sweep_job j = {row->i_gap, row->i_probe, row->i_act, row->i_chan, row->run};
        (*keys)[*n] = (struct merge_key){sweep_plan_index(js, j), row->slot, i, q};
        (*n)++;
    }
    return CAV_OK;
}

/* Write the rows of every table, inputs in order, with a header, to f (the
 * temporary tmp); flushed and synced, not closed.  A SIGINT or SIGTERM
 * (stop_signal_caught) stops it: CAV_EIO. */
static int merge_write(FILE *f, const char *tmp, const struct sweep_rows *r, int n_in,
                       const struct sweep_grid *g, struct diag *d)
{
    char header[SWEEP_HEADER_MAX + 1];
    sweep_format_header(g, header);
    fputs(header, f);
    struct csv_writer w;
    csv_writer_wrap(&w, f, tmp);
    for (int i = 0; i < n_in && !stop_signal_caught(); i++)
        for (long q = 0; q < r[i].t.n_rows && !stop_signal_caught(); q++) {
            for (int c = 0; c < r[i].t.n_cols; c++)
                csv_field_str(&w, csv_table_get(&r[i].t, q, c));
            csv_row_end(&w);
        }
    if (stop_signal_caught())
        return diag_set(d, CAV_EIO, NULL, 0, NULL,
                        "interrupted by signal %d: nothing written (run the same merge again)",
                        stop_signal_caught());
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
    struct stop_signal_saved saved;
    stop_signal_catch(&saved, false);
    char tmp[RUN_DIR_PATH_MAX + 32], mpath[RUN_DIR_PATH_MAX + 8];
    sweep_meta_path(mpath, sizeof mpath, out);
    int rc = CAV_EIO;
    FILE *f = safefile_temp_beside(out, tmp, sizeof tmp, d);
    if (f && (rc = merge_write(f, tmp, r, n_in, g, d)) == CAV_OK &&
        (rc = sweep_meta_write(meta, mpath, d)) == CAV_OK) {
        rc = safefile_commit(f, tmp, out, d); /* closes f, unlinks tmp on failure */
        f = NULL;
        if (rc != CAV_OK)
            unlink(mpath);
    }
    if (f) {
        fclose(f);
        unlink(tmp);
    }
    stop_signal_restore(&saved);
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
    int rc = sweep_file_check_paths(out, d);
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
    struct sweep_plan js;
    sweep_plan_init(&js, g, 1);
    for (int i = 0; i < n_in && rc == CAV_OK; i++)
        rc = merge_read_input(in[i], i, &js, first->plant, &r[i], &keys, &n_keys, &cap_keys, d);
    if (rc != CAV_OK)
        goto out;
    qsort(keys, (size_t)n_keys, sizeof *keys, merge_key_cmp);
    if ((rc = merge_find_twice(keys, n_keys, r, in, d)) != CAV_OK)
        goto out;
    if ((rc = sweep_file_lock(out, &lock_fd, NULL, d)) != CAV_OK ||
        (rc = merge_out_absent(out, d)) != CAV_OK)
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
    sweep_file_unlock(lock_fd);
    return rc;
}
