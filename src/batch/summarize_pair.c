/*
 * summarize_pair.c - the pairing of draws (summarize.h): each row with the
 * case-none row of its draw, for the tail (worse share, excess, worst
 * draw), and with the row of --against's case or controller, for the paired
 * differences, their intervals and the Wilcoxon test.
 */
#include "batch/summarize.h"
#include "batch/summarize_group.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "experiment/experiment.h"

/* The order of draws: grid point, then run (for the none rows' index). */
static int draw_cmp(const void *a, const void *b)
{
    const struct row *x = *(const struct row *const *)a, *y = *(const struct row *const *)b;
    int s = summarize_point_cmp(&x->key, &y->key);
    return s ? s : (x->run > y->run) - (x->run < y->run);
}

/* The order of draws and cases across controllers: grid point without the
 * controller, case, run (--against a controller pairs on these). */
static int draw_case_cmp(const void *a, const void *b)
{
    const struct row *x = *(const struct row *const *)a, *y = *(const struct row *const *)b;
    int s = summarize_point_cmp_of(&x->key, &y->key, false);
    if (s)
        return s;
    if (x->key.c != y->key.c)
        return x->key.c - y->key.c;
    return (x->run > y->run) - (x->run < y->run);
}

/* Count row r, whose TTS exceeds that of its draw's none row by excess
 * veh h, into the tail of its group x (summarize.h). */
static void tail_add(struct group *x, const struct row *r, double excess)
{
    x->n_paired++;
    if (r->key.c == CASE_NONE)
        return; /* none against itself: 0, no worst draw */
    if (excess > SUMMARIZE_WORSE_TOL_VEH_H) {
        x->n_worse++;
        x->excess_bad += excess;
    }
    if (isnan(x->worst_excess) || excess > x->worst_excess ||
        (excess == x->worst_excess && r->run < x->worst_run)) {
        x->worst_excess = excess;
        x->worst_run = r->run;
        snprintf(x->worst_seed, sizeof x->worst_seed, "%s", r->seed);
    }
}

/*
 * The pairing of draws: an index of the rows of one reference case, sorted
 * by draw (grid point, channel point, run: draw_cmp), in which the
 * reference row of any row's draw is found by binary search.  The tail
 * pairs with case none, --against with case X.  (A controller dimension
 * would join the draw's key in summarize_point_cmp's caller and the reference
 * become a (case, controller) pair; nothing else here changes.)
 */
struct pairing {
    const struct row **ref; /* [n] the reference case's rows, by draw */
    size_t n;
    int (*cmp)(const void *, const void *); /* draw_cmp, or draw_case_cmp */
};

/* The index of the rows of the reference a among rows[0..n_rows): of case
 * a->c by draw (with its controller), or of controller a->controller by
 * draw and case.  The caller frees p->ref.  CAV_OK or CAV_ENOMEM. */
static int pairing_build(struct pairing *p, const struct row *rows, long n_rows,
                         const struct against *a)
{
    bool by_controller = a->controller && a->controller[0];
    p->n = 0;
    p->cmp = by_controller ? draw_case_cmp : draw_cmp;
    p->ref = malloc((size_t)(n_rows > 0 ? n_rows : 1) * sizeof *p->ref);
    if (!p->ref)
        return CAV_ENOMEM;
    for (long r = 0; r < n_rows; r++)
        if (by_controller ? strcmp(rows[r].key.controller, a->controller) == 0
                          : rows[r].key.c == a->c)
            p->ref[p->n++] = &rows[r];
    qsort(p->ref, p->n, sizeof *p->ref, p->cmp);
    return CAV_OK;
}

/* The reference row of row's draw, or NULL. */
static const struct row *pairing_find(const struct pairing *p, const struct row *row)
{
    if (p->n == 0)
        return NULL;
    const struct row *const *hit = bsearch(&row, p->ref, p->n, sizeof *p->ref, p->cmp);
    return hit ? *hit : NULL;
}

/* Pair every row of rows[0..n_rows) with the none row of its draw and fill
 * the tails of the groups g[0..n).  A row whose draw has no none row, or
 * without a TTS on either, is left out.  CAV_OK or CAV_ENOMEM. */
int summarize_group_tails(struct group *g, long n, const struct row *rows, const long *row_group,
                          long n_rows)
{
    for (long k = 0; k < n; k++)
        g[k].worst_excess = NAN;
    struct pairing p;
    const struct against by_none = {CASE_NONE, NULL};
    if (pairing_build(&p, rows, n_rows, &by_none) != CAV_OK)
        return CAV_ENOMEM;
    for (long r = 0; r < n_rows; r++) {
        const struct row *none = isnan(rows[r].tts) ? NULL : pairing_find(&p, &rows[r]);
        if (none && !isnan(none->tts))
            tail_add(&g[row_group[r]], &rows[r], rows[r].tts - none->tts);
    }
    free(p.ref);
    return CAV_OK;
}

/* Push a - b to v[*n] when both are defined. */
static void push_diff(double *v, long *n, double a, double b)
{
    if (!isnan(a) && !isnan(b))
        v[(*n)++] = a - b;
}

/* --against: pair every row of a case C != against with the row of case
 * against of its draw and fill the groups' paired differences C - X (delay
 * ratio, removable ratio, TTS: each over the draws defined on both), the
 * draws where C's TTS is below X's by more than the tolerance, their
 * medians with intervals and the Wilcoxon test of the TTS differences.
 * CAV_OK or CAV_ENOMEM. */
int summarize_group_against(struct group *g, long n, const struct row *rows, const long *row_group,
                            long n_rows, const struct against *against, gsl_rng *rng)
{
    long *n_d = calloc((size_t)(n > 0 ? n : 1) * 3, sizeof *n_d); /* per group: ratio, rem., tts */
    struct pairing p = {NULL, 0, draw_cmp};
    int rc = CAV_ENOMEM;
    for (long k = 0; n_d && k < n; k++) {
        size_t size = (size_t)(g[k].n_rows > 0 ? g[k].n_rows : 1) * sizeof(double);
        if (!(g[k].d_ratio = malloc(size)) || !(g[k].d_removable = malloc(size)) ||
            !(g[k].d_tts = malloc(size)))
            goto out;
    }
    if (!n_d || pairing_build(&p, rows, n_rows, against) != CAV_OK)
        goto out;
    for (long r = 0; r < n_rows; r++) {
        const struct row *x =
            summarize_is_reference(&rows[r].key, against) ? NULL : pairing_find(&p, &rows[r]);
        struct group *c = &g[row_group[r]];
        long *m = &n_d[3 * row_group[r]];
        if (!x)
            continue;
        push_diff(c->d_ratio, &m[0], rows[r].ratio, x->ratio);
        push_diff(c->d_removable, &m[1], rows[r].removable, x->removable);
        push_diff(c->d_tts, &m[2], rows[r].tts, x->tts);
        c->n_beaten += rows[r].tts < x->tts - SUMMARIZE_WORSE_TOL_VEH_H;
    }
    rc = CAV_OK;
    for (long k = 0; k < n && rc == CAV_OK; k++) {
        const long *m = &n_d[3 * k];
        if (stats_wilcoxon(g[k].d_tts, (size_t)m[2], &g[k].vs_wilcoxon) != CAV_OK ||
            summarize_interval(g[k].d_ratio, m[0], rng, &g[k].vs_ratio) != CAV_OK ||
            summarize_interval(g[k].d_removable, m[1], rng, &g[k].vs_removable) != CAV_OK ||
            summarize_interval(g[k].d_tts, m[2], rng, &g[k].vs_tts) != CAV_OK)
            rc = CAV_ENOMEM;
    }
out:
    free(n_d);
    free(p.ref);
    return rc;
}
