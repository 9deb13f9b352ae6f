/*
 * sweep_rows.c - reading and checking the rows of a sweep file (see
 * sweep_rows.h).  The table comes from csvio; this file gives each column
 * its rule.
 */
#include "batch/sweep_rows.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util/decimal.h"
#include "control/controller.h"
#include "batch/sweep_channel.h"
#include "batch/sweep_format.h"
#include "plant/plant_registry.h"

/* Whether the header of t is, name by name, the comma-separated list. */
static bool header_is(const struct csv_table *t, const char *list)
{
    int col = 0;
    for (const char *p = list; *p; col++) {
        size_t n = strcspn(p, ",");
        if (col >= t->n_cols || strlen(t->header[col]) != n || strncmp(t->header[col], p, n) != 0)
            return false;
        p += n;
        if (*p == ',')
            p++;
    }
    return col == t->n_cols;
}

/* The rules of the columns (by header name). */
enum rule {
    R_PLANT,      /* a known plant                  */
    R_GAP,        /* finite, > 0                    */
    R_NONNEG,     /* finite, >= 0                   */
    R_SHARE,      /* finite, in [0, 1]              */
    R_COUNT,      /* whole number >= 0 (run, messages) */
    R_SEED,       /* unsigned whole number          */
    R_CASE,       /* a known case                   */
    R_OBSERVER,   /* a known observer (paper, enkf) */
    R_CONTROLLER, /* a known controller             */
    R_METRIC,     /* finite, or empty               */
};

static enum rule rule_of(const char *column)
{
    static const struct {
        const char *name;
        enum rule rule;
    } rules[] = {
        {"plant", R_PLANT},
        {"G_km", R_GAP},
        {"p_p", R_SHARE},
        {"p_a", R_SHARE},
        {"run", R_COUNT},
        {"seed", R_SEED},
        {"case", R_CASE},
        {"messages", R_COUNT},
        {"noise", R_NONNEG},
        {"p_loss", R_SHARE},
        {"latency_steps", R_COUNT},
        {"observer", R_OBSERVER},
        {"controller", R_CONTROLLER},
    };
    for (size_t i = 0; i < sizeof rules / sizeof rules[0]; i++)
        if (strcmp(rules[i].name, column) == 0)
            return rules[i].rule;
    return R_METRIC;
}

/* An unsigned decimal whole number (digits only, below 2^64). */
static bool is_unsigned(const char *s)
{
    if (!*s || strspn(s, "0123456789") != strlen(s))
        return false;
    errno = 0;
    char *end;
    (void)strtoull(s, &end, 10);
    return errno == 0;
}

/* Check cell (row, col) against its column's rule; its number (NaN for an
 * empty metric or a text column) in *v. */
static int cell_check(const struct csv_table *t, long row, int col, const char *path, double *v,
                      struct diag *d)
{
    const char *s = csv_table_get(t, row, col);
    const char *name = t->header[col];
    long line = t->line[row];
    *v = NAN;
    switch (rule_of(name)) {
    case R_PLANT: { /* a plant of the registry */
        char names[128];
        if (plant_find(s))
            return CAV_OK;
        plant_names(names, sizeof names);
        return diag_set(d, CAV_EPARSE, path, line, name, "unknown plant '%.60s' (%s)", s, names);
    }
    case R_CASE:
        if (control_case_parse(s) >= 0)
            return CAV_OK;
        return diag_set(d, CAV_EPARSE, path, line, name,
                        "unknown case '%.60s' (" CONTROL_CASES_LIST ")", s);
    case R_OBSERVER:
        if (observer_kind_parse(s) >= 0)
            return CAV_OK;
        return diag_set(d, CAV_EPARSE, path, line, name, "unknown observer '%.60s' (paper, enkf)",
                        s);
    case R_CONTROLLER:
        if (controller_find_variant(s))
            return CAV_OK;
        char known[128];
        controller_names(known, sizeof known);
        return diag_set(d, CAV_EPARSE, path, line, name, "unknown controller '%.60s' (%s)", s,
                        known);
    case R_SEED:
        if (is_unsigned(s))
            return CAV_OK;
        return diag_set(d, CAV_EPARSE, path, line, name, "not an unsigned whole number: '%.60s'",
                        s);
    case R_METRIC:
        if (!s[0])
            return CAV_OK;
        return csv_table_number(t, row, col, path, v, d);
    case R_GAP:
    case R_NONNEG:
    case R_SHARE:
    case R_COUNT: break;
    }
    int rc = csv_table_number(t, row, col, path, v, d);
    if (rc != CAV_OK)
        return rc;
    enum rule r = rule_of(name);
    if (r == R_GAP && !(*v > 0))
        return diag_set(d, CAV_EPARSE, path, line, name, "%.60s must be above 0", s);
    if (r == R_NONNEG && !(*v >= 0))
        return diag_set(d, CAV_EPARSE, path, line, name, "%.60s must be 0 or above", s);
    if (r == R_SHARE && !(*v >= 0 && *v <= 1))
        return diag_set(d, CAV_EPARSE, path, line, name, "%.60s must be in [0, 1]", s);
    if (r == R_COUNT && !(*v >= 0 && *v == floor(*v) && *v <= 2e9))
        return diag_set(d, CAV_EPARSE, path, line, name, "not a whole number >= 0: '%.60s'", s);
    return CAV_OK;
}

/* "0.5,1,1.5" for the diagnostic of a value off the grid. */
static void list_text(char *buf, size_t size, const double *v, int n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%g", i ? "," : "", v[i]);
}

/* Put row r's G, p_p, p_a and case on the expected grid. */
static int on_grid(const struct csv_table *t, long r, const int *col, const struct sweep_grid *g,
                   const char *path, struct sweep_row *row, struct diag *d)
{
    const double *list[3] = {g->gap_km, g->p_probe, g->p_actuator};
    const int n[3] = {g->n_gap, g->n_probe, g->n_actuator};
    const double v[3] = {row->gap_km, row->p_probe, row->p_actuator};
    int *idx[3] = {&row->i_gap, &row->i_probe, &row->i_act};
    for (int k = 0; k < 3; k++) {
        if ((*idx[k] = sweep_list_find(list[k], n[k], v[k])) < 0) {
            char text[512];
            list_text(text, sizeof text, list[k], n[k]);
            return diag_set(d, CAV_EPARSE, path, t->line[r], t->header[col[1 + k]],
                            "%.60s is not on the sweep's grid (%s)",
                            csv_table_get(t, r, col[1 + k]), text);
        }
    }
    bool channel = sweep_grid_has_channel(g);
    if (channel != (col[11] >= 0))
        return diag_set(d, CAV_EPARSE, path, t->line[r], NULL,
                        channel ? "the sweep's grid has a channel dimension, the file no "
                                  "channel columns"
                                : "channel columns in a sweep without a channel dimension");
    if (sweep_grid_has_controller(g) != (col[16] >= 0))
        return diag_set(d, CAV_EPARSE, path, t->line[r], NULL,
                        sweep_grid_has_controller(g)
                            ? "the sweep's grid has a controller list, the file no controller "
                              "column"
                            : "a controller column in a sweep without a controller list");
    row->i_chan = sweep_channel_index(g, row->noise, row->p_loss, row->latency_steps, row->observer,
                                      row->controller);
    if (row->i_chan < 0 && row->controller &&
        sweep_channel_index(g, row->noise, row->p_loss, row->latency_steps, row->observer,
                            g->controller[0]) >= 0)
        return diag_set(d, CAV_EPARSE, path, t->line[r], "controller",
                        "controller %s is not one of the sweep's", row->controller);
    if (row->i_chan < 0)
        return diag_set(d, CAV_EPARSE, path, t->line[r], "noise",
                        "channel point (noise %g, p_loss %g, latency_steps %g, observer %s) is "
                        "not on the sweep's grid",
                        row->noise, row->p_loss, row->latency_steps, csv_table_get(t, r, col[14]));
    for (int i = 0; i < g->n_cases; i++)
        if (g->cases[i] == row->c) {
            row->slot = i;
            return CAV_OK;
        }
    return diag_set(d, CAV_EPARSE, path, t->line[r], "case", "case %s is not one of the sweep's",
                    control_case_name(row->c));
}

/* Check every cell of row r and fill *row. */
static int row_read(const struct csv_table *t, long r, const int *col, const struct sweep_expect *e,
                    const char *path, struct sweep_row *row, struct diag *d)
{
    double v[64];
    for (int c = 0; c < t->n_cols && c < 64; c++) {
        int rc = cell_check(t, r, c, path, &v[c], d);
        if (rc != CAV_OK)
            return rc;
    }
    memset(row, 0, sizeof *row);
    row->line = t->line[r];
    const char *plant = csv_table_get(t, r, col[0]);
    row->plant = plant_find(plant)->name; /* checked above: a plant of the registry */
    if (e && e->plant && strcmp(plant, e->plant) != 0)
        return diag_set(d, CAV_EPARSE, path, row->line, "plant",
                        "row of plant '%s' in a sweep of plant '%s'", plant, e->plant);
    row->gap_km = v[col[1]];
    row->p_probe = v[col[2]];
    row->p_actuator = v[col[3]];
    row->run = (int)v[col[4]];
    row->c = (enum control_case)control_case_parse(csv_table_get(t, r, col[5]));
    row->delay_ratio = v[col[6]];
    row->messages = v[col[7]];
    row->removable_ratio = col[8] >= 0 ? v[col[8]] : NAN;
    row->fuel_ratio = col[9] >= 0 ? v[col[9]] : NAN;
    row->co2_ratio = col[10] >= 0 ? v[col[10]] : NAN;
    row->rmse = v[col[15]];
    row->noise = col[11] >= 0 ? v[col[11]] : 0.0;
    row->p_loss = col[12] >= 0 ? v[col[12]] : 0.0;
    row->latency_steps = col[13] >= 0 ? v[col[13]] : 0.0;
    row->observer = col[14] >= 0 ? observer_kind_parse(csv_table_get(t, r, col[14])) : -1;
    const char *variant = col[16] >= 0 ? csv_table_get(t, r, col[16]) : NULL;
    row->controller = controller_find_variant(variant) ? variant : NULL;
    row->i_gap = row->i_probe = row->i_act = row->i_chan = row->slot = -1;
    if (e && e->grid)
        return on_grid(t, r, col, e->grid, path, row, d);
    return CAV_OK;
}

/* Check the table r->t (already read) and fill r->row. */
static int rows_check(struct sweep_rows *r, const char *path, const struct sweep_expect *e,
                      struct diag *d)
{
    struct csv_table *t = &r->t;
    char current[SWEEP_HEADER_MAX];
    for (int k = 3; k >= 0; k--) { /* the current headers; current: without either list */
        sweep_format_current(k & 1, k & 2, current);
        if (header_is(t, current)) {
            r->has_channel = k & 1;
            r->has_controller = k & 2;
            r->has_removable = true;
        }
    }
    r->has_removable = r->has_removable || header_is(t, SWEEP_HEADER_V2);
    if (!r->has_removable && !header_is(t, SWEEP_HEADER_V1))
        return diag_set(d, CAV_EPARSE, path, 1, NULL,
                        "header is not that of a cavsim sweep file (%s)", current);
    /* from removable_ratio on missing (-1) from older files, and the
     * channel columns (noise on) from sweeps without a channel dimension */
    static const char *const names[17] = {"plant",       "G_km",          "p_p",
                                          "p_a",         "run",           "case",
                                          "delay_ratio", "messages",      "removable_ratio",
                                          "fuel_ratio",  "co2_ratio",     "noise",
                                          "p_loss",      "latency_steps", "observer",
                                          "rmse",        "controller"};
    int col[17];
    for (int k = 0; k < 17; k++)
        col[k] = csv_table_column(t, names[k]);
    r->row = calloc((size_t)(t->n_rows > 0 ? t->n_rows : 1), sizeof *r->row);
    if (!r->row)
        return diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
    for (long i = 0; i < t->n_rows; i++) {
        int rc = row_read(t, i, col, e, path, &r->row[i], d);
        if (rc != CAV_OK)
            return rc;
    }
    r->n = t->n_rows;
    r->torn_line = t->torn_line;
    return CAV_OK;
}

int sweep_rows_read(struct sweep_rows *r, const char *path, const struct sweep_expect *e,
                    struct diag *d)
{
    memset(r, 0, sizeof *r);
    int rc = csv_read_table(&r->t, path, true, d);
    if (rc == CAV_OK && (rc = rows_check(r, path, e, d)) != CAV_OK)
        sweep_rows_free(r);
    return rc;
}

int sweep_rows_parse(struct sweep_rows *r, const char *name, const char *data, size_t len,
                     const struct sweep_expect *e, struct diag *d)
{
    memset(r, 0, sizeof *r);
    int rc = csv_parse_buffer(&r->t, name, data, len, true, d);
    if (rc == CAV_OK && (rc = rows_check(r, name, e, d)) != CAV_OK)
        sweep_rows_free(r);
    return rc;
}

void sweep_rows_free(struct sweep_rows *r)
{
    csv_table_free(&r->t);
    free(r->row);
    memset(r, 0, sizeof *r);
}
