/*
 * summarize_group.c - the rows of a sweep file into groups (one per grid
 * point, channel point, controller and case), their order, and each
 * group's medians with 95 % bootstrap intervals (GSL's sort and median,
 * summarize_stats.h); the tails and paired differences are
 * summarize_pair.c's.
 */
#include "batch/summarize_group.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "experiment/experiment.h"
#include "util/csvio.h"
#include "util/decimal.h"

/* The order of grid points (plant, p_a, controller unless by_case, channel
 * point, G, p_p), case aside. */
int summarize_point_cmp_of(const struct group *x, const struct group *y, bool controller)
{
    int s = strcmp(x->plant, y->plant);
    if (s)
        return s;
    if (x->p_actuator != y->p_actuator)
        return x->p_actuator < y->p_actuator ? -1 : 1;
    if (controller && (s = strcmp(x->controller, y->controller)) != 0)
        return s;
    if ((s = strcmp(x->observer, y->observer)) != 0)
        return s;
    if (x->noise != y->noise)
        return x->noise < y->noise ? -1 : 1;
    if (x->p_loss != y->p_loss)
        return x->p_loss < y->p_loss ? -1 : 1;
    if (x->latency_steps != y->latency_steps)
        return x->latency_steps < y->latency_steps ? -1 : 1;
    if (x->gap_km != y->gap_km)
        return x->gap_km < y->gap_km ? -1 : 1;
    if (x->p_probe != y->p_probe)
        return x->p_probe < y->p_probe ? -1 : 1;
    return 0;
}

int summarize_point_cmp(const struct group *x, const struct group *y)
{
    return summarize_point_cmp_of(x, y, true);
}

static int group_cmp(const void *a, const void *b)
{
    const struct group *x = a, *y = b;
    int s = summarize_point_cmp(x, y);
    return s ? s : x->c - y->c;
}

/* Whether group (or row key) x is the reference of a: not a line of its own. */
bool summarize_is_reference(const struct group *x, const struct against *a)
{
    if (a->controller && a->controller[0])
        return strcmp(x->controller, a->controller) == 0 || x->c == CASE_NONE;
    return x->c == a->c;
}

/* The name --against pairs with. */
const char *summarize_against_name(const struct against *a)
{
    return a->controller && a->controller[0] ? a->controller
                                             : control_case_name((enum control_case)a->c);
}

/* Sort v[0..n) and put its median and 95 % bootstrap interval in *s (NaN
 * if n == 0), reseeding rng first: each interval depends on its own sample
 * only (summarize_stats.h).  CAV_OK or CAV_ENOMEM. */
int summarize_interval(double *v, long n, gsl_rng *rng, struct stats_median *s)
{
    gsl_rng_set(rng, SUMMARIZE_BOOT_SEED);
    return stats_median_interval(v, (size_t)(n > 0 ? n : 0), rng, s);
}

/* Whether groups a and b are of one block: plant, p_a and channel point. */
bool summarize_same_block(const struct group *a, const struct group *b)
{
    return strcmp(a->plant, b->plant) == 0 && a->p_actuator == b->p_actuator &&
           strcmp(a->controller, b->controller) == 0 && strcmp(a->observer, b->observer) == 0 &&
           a->noise == b->noise && a->p_loss == b->p_loss && a->latency_steps == b->latency_steps;
}

/* The columns of the sweep file the tail reads beside struct sweep_row's
 * (-1: not in the file). */
struct tail_columns {
    int tts, seed;
};

/* The values of row r of the sweep file sr, for grouping. */
static void row_of(const struct sweep_rows *sr, long r, const struct tail_columns *tc,
                   struct row *row)
{
    const struct sweep_row *x = &sr->row[r];
    memset(row, 0, sizeof *row);
    snprintf(row->key.plant, sizeof row->key.plant, "%s", x->plant);
    row->key.gap_km = x->gap_km;
    row->key.p_probe = x->p_probe;
    row->key.p_actuator = x->p_actuator;
    row->key.c = (int)x->c;
    if (sr->has_channel) {
        row->key.noise = x->noise;
        row->key.p_loss = x->p_loss;
        row->key.latency_steps = x->latency_steps;
        snprintf(row->key.observer, sizeof row->key.observer, "%s",
                 observer_kind_name((enum observer_kind)x->observer));
    }
    if (sr->has_controller && x->controller)
        snprintf(row->key.controller, sizeof row->key.controller, "%s", x->controller);
    row->ratio = x->delay_ratio;
    row->removable = x->removable_ratio;
    row->messages = x->messages;
    row->fuel = x->fuel_ratio;
    row->co2 = x->co2_ratio;
    row->rmse = x->rmse;
    row->run = x->run;
    /* the reader has checked the cell: a finite decimal, or empty */
    row->tts = NAN;
    if (tc->tts >= 0 && decimal_parse(csv_table_get(&sr->t, r, tc->tts), &row->tts) != DECIMAL_OK)
        row->tts = NAN;
    row->seed = tc->seed >= 0 ? csv_table_get(&sr->t, r, tc->seed) : "";
}

/* Index of the group of key in g[0..*n), added at *n if new. */
static long group_of(struct group *g, long *n, const struct group *key)
{
    for (long k = 0; k < *n; k++)
        if (strcmp(g[k].plant, key->plant) == 0 && g[k].gap_km == key->gap_km &&
            g[k].p_probe == key->p_probe && g[k].p_actuator == key->p_actuator &&
            g[k].c == key->c && summarize_same_block(&g[k], key))
            return k;
    g[*n] = *key;
    return (*n)++;
}

/* Give every group of g[0..n) its value arrays, fill them from the rows
 * and take the medians (NaN values left out).  CAV_OK or CAV_ENOMEM. */
static int group_medians(struct group *g, long n, const struct row *rows, const long *row_group,
                         long n_rows)
{
    for (long k = 0; k < n; k++) {
        size_t size = (size_t)g[k].n_rows * sizeof(double);
        g[k].ratio = malloc(size);
        g[k].removable = malloc(size);
        g[k].messages = malloc(size);
        g[k].fuel = malloc(size);
        g[k].co2 = malloc(size);
        g[k].rmse = malloc(size);
        if (!g[k].ratio || !g[k].removable || !g[k].messages || !g[k].fuel || !g[k].co2 ||
            !g[k].rmse)
            return CAV_ENOMEM;
        g[k].n_rows = 0;
    }
    for (long r = 0; r < n_rows; r++) {
        struct group *x = &g[row_group[r]];
        x->rmse[x->n_rows] = rows[r].rmse;
        x->messages[x->n_rows++] = rows[r].messages;
        if (!isnan(rows[r].ratio))
            x->ratio[x->n_ratio++] = rows[r].ratio;
        if (!isnan(rows[r].removable))
            x->removable[x->n_removable++] = rows[r].removable;
        if (!isnan(rows[r].fuel) && !isnan(rows[r].co2)) {
            x->fuel[x->n_fuel] = rows[r].fuel;
            x->co2[x->n_fuel++] = rows[r].co2;
        }
    }
    return CAV_OK;
}

/* The medians of every group of g[0..n) and their intervals (values of
 * group_medians, NaN ones left out).  CAV_OK or CAV_ENOMEM. */
static int group_intervals(struct group *g, long n, gsl_rng *rng)
{
    for (long k = 0; k < n; k++) {
        struct group *x = &g[k];
        if (summarize_interval(x->ratio, x->n_ratio, rng, &x->s_ratio) != CAV_OK ||
            summarize_interval(x->removable, x->n_removable, rng, &x->s_removable) != CAV_OK ||
            summarize_interval(x->messages, x->n_rows, rng, &x->s_messages) != CAV_OK ||
            summarize_interval(x->fuel, x->n_fuel, rng, &x->s_fuel) != CAV_OK ||
            summarize_interval(x->co2, x->n_fuel, rng, &x->s_co2) != CAV_OK ||
            summarize_interval(x->rmse, x->n_rows, rng, &x->s_rmse) != CAV_OK)
            return CAV_ENOMEM;
        x->med_ratio = x->s_ratio.median;
        x->med_removable = x->s_removable.median;
        x->med_messages = x->s_messages.median;
        x->med_fuel = x->s_fuel.median;
        x->med_co2 = x->s_co2.median;
        x->med_rmse = x->s_rmse.median;
    }
    return CAV_OK;
}

/* The groups of the rows of sr into *g (n of them, sorted), with their
 * medians, intervals and tails, and with against >= 0 their differences
 * from case against of the same draw.  The caller frees with
 * summarize_groups_free(*g, *n), also on error.  CAV_OK or CAV_ENOMEM. */
int summarize_groups_build(const struct sweep_rows *sr, const struct against *against,
                           struct group **g, long *n)
{
    const long n_rows = sr->n;
    const struct tail_columns tc = {csv_table_column(&sr->t, "tts_veh_h"),
                                    csv_table_column(&sr->t, "seed")};
    size_t m = (size_t)(n_rows > 0 ? n_rows : 1);
    *n = 0;
    *g = calloc(m, sizeof **g);
    struct row *rows = calloc(m, sizeof *rows);
    long *row_group = calloc(m, sizeof *row_group);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937); /* seeded per interval */
    int rc = CAV_ENOMEM;
    if (!*g || !rows || !row_group || !rng)
        goto out;
    for (long r = 0; r < n_rows; r++) {
        row_of(sr, r, &tc, &rows[r]);
        row_group[r] = group_of(*g, n, &rows[r].key);
        (*g)[row_group[r]].n_rows++;
    }
    if ((rc = group_medians(*g, *n, rows, row_group, n_rows)) != CAV_OK ||
        (rc = group_intervals(*g, *n, rng)) != CAV_OK ||
        (rc = summarize_group_tails(*g, *n, rows, row_group, n_rows)) != CAV_OK ||
        ((against->c >= 0 || (against->controller && against->controller[0])) &&
         (rc = summarize_group_against(*g, *n, rows, row_group, n_rows, against, rng)) != CAV_OK))
        goto out;
    qsort(*g, (size_t)*n, sizeof **g, group_cmp);
out:
    if (rng)
        gsl_rng_free(rng);
    free(rows);
    free(row_group);
    return rc;
}

void summarize_groups_free(struct group *g, long n)
{
    for (long k = 0; g && k < n; k++) {
        free(g[k].ratio);
        free(g[k].removable);
        free(g[k].messages);
        free(g[k].fuel);
        free(g[k].co2);
        free(g[k].rmse);
        free(g[k].d_ratio);
        free(g[k].d_removable);
        free(g[k].d_tts);
    }
    free(g);
}
