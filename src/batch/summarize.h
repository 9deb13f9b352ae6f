/*
 * summarize.h - `cavsim summarize`: medians of a sweep file.
 *
 * Rows are grouped by (plant, G, p_p, p_a, case), and in a sweep over the
 * channel (its rows have the columns noise, p_loss, latency_steps and
 * observer) by those too, with the median RMSE beside.  Per group: the number of
 * runs, the median delay ratio over the rows that have one (delay_runs of
 * them: the ratio is empty where case none's delay TTS_unc - TTS_min is
 * under 1 veh h, experiment_delay_ratio), the reduction of
 * the delay in % (100 (1 - median)), the median messages per run, and the
 * median removable ratio over the rows that have one (removable_runs of
 * them; a file without the column, from an older cavsim, has none).  The
 * paper's headline reductions are put beside the G = 0.5 km groups (p_a =
 * 0.3): full ~80 %, all ~72 % at every p_p; predefined ~60 % and adaptive
 * ~65 % at the paper's lowest p_p, 0.1.  Rows with fuel and CO2 ratios
 * (SUMO) give their medians too (empty for the CTM).
 */
#ifndef CAVSIM_SUMMARIZE_H
#define CAVSIM_SUMMARIZE_H

#include <stdbool.h>
#include <stdio.h>

#include "util/diag.h"

/* The columns of `summarize --csv`. */
#define SUMMARIZE_CSV_HEADER                                                                       \
    "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,median_messages,"               \
    "paper_reduction_pct,median_removable_ratio,removable_runs,median_fuel_ratio,"                 \
    "median_co2_ratio,delay_runs"

/* The columns `summarize --csv` appends for a sweep over the channel. */
#define SUMMARIZE_CHANNEL_COLUMNS "noise,p_loss,latency_steps,observer,median_rmse"

/*
 * Read the sweep file at path and print the summary to out: an aligned
 * table, or CSV when csv.  Returns CAV_OK, CAV_EIO, CAV_ENOMEM or
 * CAV_EPARSE (a malformed file: d names file, line and column).  A file
 * whose last row is cut short is not summarized (its grid point would count
 * a run less): CAV_EPARSE naming its line and the repair (resume the sweep,
 * or sweep --fill-in after a merge), or, when a running sweep or merge holds
 * the file's lock (it is writing that row now), naming its pid.  A file a
 * sweep is writing whose rows are whole at that moment is summarized as it
 * stands.
 */
int summarize_file(const char *path, bool csv, FILE *out, struct diag *d);

/* The paper's reduction in % for a group, or NaN where it gives none. */
double summarize_paper_reduction(double gap_km, double p_probe, double p_actuator,
                                 int control_case);

#endif
