/*
 * summarize_share.c - the share of the achievable (summarize.h): in a
 * sweep over controllers with oracle rows, for every other controller C
 * and case, per draw (TTS_none - TTS_C) / (TTS_none - TTS_oracle) of the
 * same draw, grid point and case (TTS_none: C's case none row of the
 * draw), on the draws where the oracle removes at least
 * EXPERIMENT_REMOVABLE_MIN_VEH_H; the median with its 95 % bootstrap
 * interval (summarize_stats.h).  1: C does what the plan family does in
 * hindsight; 0: nothing; below 0: worse than no control.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "batch/summarize_group.h"
#include "experiment/experiment.h"
#include "util/decimal.h"

#define SHARE_REFERENCE "oracle"

/* Whether rows x and y are of one draw and grid point (controller and
 * case aside). */
static bool same_draw(const struct sweep_row *x, const struct sweep_row *y)
{
    return x->run == y->run && strcmp(x->plant, y->plant) == 0 && x->gap_km == y->gap_km &&
           x->p_probe == y->p_probe && x->p_actuator == y->p_actuator && x->noise == y->noise &&
           x->p_loss == y->p_loss && x->latency_steps == y->latency_steps &&
           x->observer == y->observer;
}

/* The TTS of the row of sr of controller ctl and case c of x's draw; NaN if none. */
static double tts_of(const struct sweep_rows *sr, const double *tts, const struct sweep_row *x,
                     const char *ctl, int c)
{
    for (long r = 0; r < sr->n; r++) {
        const struct sweep_row *y = &sr->row[r];
        if ((int)y->c == c && y->controller && strcmp(y->controller, ctl) == 0 && same_draw(x, y))
            return tts[r];
    }
    return NAN;
}

/* Whether the sweep has rows of the reference controller. */
bool summarize_has_oracle(const struct sweep_rows *sr)
{
    for (long r = 0; sr->has_controller && r < sr->n; r++)
        if (sr->row[r].controller && strcmp(sr->row[r].controller, SHARE_REFERENCE) == 0)
            return true;
    return false;
}

/* The shares of the group of row k (its controller, case, grid point) into v; their count.
 * *n_ref: the group's draws that have an oracle row of their case at all. */
static long shares_of(const struct sweep_rows *sr, const double *tts, long k, bool *done, double *v,
                      long *n_ref)
{
    const struct sweep_row *g = &sr->row[k];
    long n = 0;
    *n_ref = 0;
    for (long r = k; r < sr->n; r++) {
        const struct sweep_row *x = &sr->row[r];
        if (done[r] || x->c != g->c || strcmp(x->controller, g->controller) != 0 ||
            strcmp(x->plant, g->plant) != 0 || x->gap_km != g->gap_km || x->p_probe != g->p_probe ||
            x->p_actuator != g->p_actuator)
            continue;
        done[r] = true;
        double none = tts_of(sr, tts, x, x->controller, CASE_NONE);
        double best = tts_of(sr, tts, x, SHARE_REFERENCE, (int)x->c);
        *n_ref += !isnan(best);
        if (none - best >= EXPERIMENT_REMOVABLE_MIN_VEH_H && !isnan(tts[r]))
            v[n++] = (none - tts[r]) / (none - best);
    }
    return n;
}

int summarize_print_share(FILE *out, const struct sweep_rows *sr)
{
    int col = csv_table_column(&sr->t, "tts_veh_h");
    size_t m = (size_t)(sr->n > 0 ? sr->n : 1);
    double *tts = malloc(m * sizeof *tts), *v = malloc(m * sizeof *v);
    bool *done = calloc(m, sizeof *done);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    int rc = tts && v && done && rng && col >= 0 ? CAV_OK : CAV_ENOMEM;
    for (long r = 0; rc == CAV_OK && r < sr->n; r++)
        if (decimal_parse(csv_table_get(&sr->t, r, col), &tts[r]) != DECIMAL_OK)
            tts[r] = NAN;
    if (rc == CAV_OK)
        fprintf(out,
                "\nshare of the achievable: per draw (TTS_none - TTS_C) / (TTS_none - "
                "TTS_oracle), draws where the oracle removes >= %g veh h: median [95%% "
                "bootstrap interval] (draws)\n"
                "  plant  G_km   p_p  controller                 case      share\n",
                EXPERIMENT_REMOVABLE_MIN_VEH_H);
    for (long k = 0; rc == CAV_OK && k < sr->n; k++) {
        const struct sweep_row *x = &sr->row[k];
        if (done[k] || x->c == CASE_NONE || !x->controller ||
            strcmp(x->controller, SHARE_REFERENCE) == 0)
            continue;
        long n_ref, n = shares_of(sr, tts, k, done, v, &n_ref);
        if (n_ref == 0) { /* e.g. a case the oracle was not run in */
            fprintf(out, "  %-5s %5.2f %5.2f  %-26s %-9s no oracle row of this case\n", x->plant,
                    x->gap_km, x->p_probe, x->controller, control_case_name(x->c));
            continue;
        }
        struct stats_median s;
        if ((rc = summarize_interval(v, n, rng, &s)) != CAV_OK)
            break;
        fprintf(out, "  %-5s %5.2f %5.2f  %-26s %-9s %6.3f [%.3f, %.3f] (%ld)\n", x->plant,
                x->gap_km, x->p_probe, x->controller, control_case_name(x->c), s.median, s.lo, s.hi,
                n);
    }
    if (rng)
        gsl_rng_free(rng);
    free(tts);
    free(v);
    free(done);
    return rc;
}
