/*
 * summarize_group.h - the parts of `cavsim summarize` (summarize.h) and
 * what they share: the groups of a sweep file's rows (one per grid point
 * and case) with their medians, tails and paired differences.
 *
 *   summarize.c        the entry points: read the file, refuse a torn one,
 *                      print as the options ask
 *   summarize_group.c  rows into groups, their order, medians and intervals
 *   summarize_pair.c   the pairing of draws: the tail against case none and
 *                      --against's differences
 *   summarize_table.c  the aligned text tables
 *   summarize_csv.c    --csv
 *
 * Internal to src/batch: nothing outside summarize*.c includes it.
 */
#ifndef CAVSIM_SUMMARIZE_GROUP_H
#define CAVSIM_SUMMARIZE_GROUP_H

#include <gsl/gsl_rng.h>
#include <stdbool.h>
#include <stdio.h>

#include "batch/summarize_stats.h"
#include "batch/sweep_rows.h"
#include "control/controller.h"

struct group {
    char plant[64];
    double gap_km, p_probe, p_actuator;
    int c; /* enum control_case */
    /* the channel point (sweep files with the channel columns; else 0, "") */
    double noise, p_loss, latency_steps;
    char observer[16];
    char controller[CONTROLLER_VARIANT_MAX]; /* a sweep over controllers (the controller column);
                                                else "" */
    long n_rows;                             /* runs */
    long n_ratio;                            /* non-NaN delay ratios */
    long n_removable;                        /* non-NaN removable ratios */
    double *ratio;                           /* [n_rows] */
    double *removable;                       /* [n_rows] */
    double *messages;                        /* [n_rows] */
    long n_fuel;                             /* non-NaN fuel ratios (SUMO rows) */
    double *fuel;                            /* [n_rows] fuel ratios */
    double *co2;                             /* [n_rows] CO2 ratios */
    double *rmse;                            /* [n_rows] */
    double med_ratio, med_removable, med_messages, med_fuel, med_co2, med_rmse;
    /* the same medians with their 95 % bootstrap intervals (summarize_stats.h) */
    struct stats_median s_ratio, s_removable, s_messages, s_fuel, s_co2, s_rmse;
    /* the tail against case none of the same draw (summarize.h) */
    long n_paired;       /* draws with a none row, a TTS on both */
    long n_worse;        /* of them, TTS - TTS_none > SUMMARIZE_WORSE_TOL_VEH_H */
    double excess_bad;   /* sum of TTS - TTS_none over the worse ones, veh h */
    double worst_excess; /* the largest TTS - TTS_none, veh h; NaN: no worst draw */
    int worst_run;
    char worst_seed[32]; /* as written in the file; "" without a seed column */
    /* --against X: C - X of the same draw (summarize.h), NULL arrays without */
    double *d_ratio, *d_removable, *d_tts; /* [n_rows] paired differences */
    long n_beaten;                         /* draws of TTS_C < TTS_X - tolerance */
    struct stats_median vs_ratio, vs_removable, vs_tts;
    struct stats_wilcoxon vs_wilcoxon; /* of the TTS differences */
};

/* The values of one row of the sweep file. */
struct row {
    struct group key; /* plant, G, p_p, p_a, case */
    double ratio;     /* NaN if empty */
    double removable; /* NaN if empty or no such column */
    double messages;
    double fuel, co2; /* fuel and CO2 ratios; NaN if empty or no such column */
    double rmse;      /* NaN if empty */
    int run;
    double tts;       /* veh h; NaN if empty or no such column */
    const char *seed; /* the cell, "" if no such column (owned by the table) */
};

/* What --against pairs with: a case, or a controller (name non-empty). */
struct against {
    int c;
    const char *controller;
};

/* ---- summarize_group.c ---- */

/* The order of grid points (plant, p_a, controller unless !controller,
 * channel point, G, p_p), case aside; summarize_point_cmp with the controller. */
int summarize_point_cmp_of(const struct group *x, const struct group *y, bool controller);
int summarize_point_cmp(const struct group *x, const struct group *y);

/* Whether group (or row key) x is the reference of a: not a line of its own. */
bool summarize_is_reference(const struct group *x, const struct against *a);

/* The name --against pairs with. */
const char *summarize_against_name(const struct against *a);

/* Sort v[0..n) and put its median and 95 % bootstrap interval in *s (NaN
 * if n == 0), reseeding rng first.  CAV_OK or CAV_ENOMEM. */
int summarize_interval(double *v, long n, gsl_rng *rng, struct stats_median *s);

/* Whether groups a and b are of one block: plant, p_a and channel point. */
bool summarize_same_block(const struct group *a, const struct group *b);

/* The groups of the rows of sr into *g (n of them, sorted), with their
 * medians, intervals and tails, and the differences against `against`.
 * The caller frees with summarize_groups_free(*g, *n), also on error.
 * CAV_OK or CAV_ENOMEM. */
int summarize_groups_build(const struct sweep_rows *sr, const struct against *against,
                           struct group **g, long *n);
void summarize_groups_free(struct group *g, long n);

/* ---- summarize_pair.c ---- */

/* The tails of the groups g[0..n) against case none of each row's draw. */
int summarize_group_tails(struct group *g, long n, const struct row *rows, const long *row_group,
                          long n_rows);

/* The paired differences of the groups g[0..n) from against's rows. */
int summarize_group_against(struct group *g, long n, const struct row *rows, const long *row_group,
                            long n_rows, const struct against *against, gsl_rng *rng);

/* ---- summarize_table.c ---- */

/* The aligned tables of the groups g[0..n). */
void summarize_print_table(FILE *out, const struct group *g, long n, bool has_removable);

/* The aligned table of --against a. */
void summarize_print_against(FILE *out, const struct group *g, long n, const struct against *a);

/* ---- summarize_share.c ---- */

/* Whether the sweep has oracle rows, and the share of the achievable of
 * every other controller (summarize.h).  CAV_OK or CAV_ENOMEM. */
bool summarize_has_oracle(const struct sweep_rows *sr);
int summarize_print_share(FILE *out, const struct sweep_rows *sr);

/* ---- summarize_csv.c ---- */

/* --csv (SUMMARIZE_CSV_HEADER) and --against X --csv (SUMMARIZE_AGAINST_HEADER). */
void summarize_print_csv(FILE *out, const struct group *g, long n, bool channel, bool controller);
void summarize_print_against_csv(FILE *out, const struct group *g, long n, const struct against *a,
                                 bool channel, bool controller);

#endif
