/*
 * summarize_csv.c - `cavsim summarize --csv`: a row per group
 * (SUMMARIZE_CSV_HEADER), or with --against a row per group other than the
 * reference (SUMMARIZE_AGAINST_HEADER), channel and controller columns last.
 */
#include "batch/summarize.h"
#include "batch/summarize_group.h"

#include <math.h>

#include "experiment/experiment.h"
#include "util/csvio.h"

/* The tail columns of group x (summarize.h): empty where no draw is paired,
 * the worst draw's empty for case none. */
static void csv_tail_fields(struct csv_writer *w, const struct group *x)
{
    bool paired = x->n_paired > 0;
    csv_field_num(w, paired ? (double)x->n_worse / (double)x->n_paired : NAN, 6);
    if (isnan(x->worst_excess)) {
        csv_field_str(w, "");
        csv_field_str(w, "");
    } else {
        csv_field_int(w, x->worst_run);
        csv_field_str(w, x->worst_seed);
    }
    csv_field_num(w, x->worst_excess, 6); /* NaN stays empty */
    csv_field_num(w, paired ? x->excess_bad : NAN, 6);
    csv_field_int(w, x->n_paired);
}

/* The two fields lo,hi of interval s, to digits (empty: no values). */
static void csv_interval(struct csv_writer *w, const struct stats_median *s, int digits)
{
    csv_field_num(w, s->lo, digits);
    csv_field_num(w, s->hi, digits);
}

/* The channel point of group x: noise,p_loss,latency_steps,observer. */
static void csv_channel_fields(struct csv_writer *w, const struct group *x)
{
    csv_field_num(w, x->noise, 15);
    csv_field_num(w, x->p_loss, 15);
    csv_field_num(w, x->latency_steps, 15);
    csv_field_str(w, x->observer);
}

void summarize_print_csv(FILE *out, const struct group *g, long n, bool channel, bool controller)
{
    struct csv_writer w;
    csv_writer_wrap(&w, out, "stdout");
    fputs(channel ? SUMMARIZE_CSV_HEADER "," SUMMARIZE_CHANNEL_COLUMNS : SUMMARIZE_CSV_HEADER, out);
    fputs(controller ? "," SUMMARIZE_CONTROLLER_COLUMN "\n" : "\n", out);
    for (long i = 0; i < n; i++) {
        double ratio = g[i].med_ratio;
        csv_field_str(&w, g[i].plant);
        csv_field_num(&w, g[i].gap_km, 15);
        csv_field_num(&w, g[i].p_probe, 15);
        csv_field_num(&w, g[i].p_actuator, 15);
        csv_field_str(&w, control_case_name((enum control_case)g[i].c));
        csv_field_int(&w, g[i].n_rows);
        csv_field_num(&w, ratio, 6);
        csv_field_num(&w, 100.0 * (1.0 - ratio), 4); /* NaN stays empty */
        csv_field_num(&w, g[i].med_messages, 15);
        csv_field_num(
            &w, summarize_paper_reduction(g[i].gap_km, g[i].p_probe, g[i].p_actuator, g[i].c), 15);
        csv_field_num(&w, g[i].med_removable, 6); /* NaN (none defined) stays empty */
        csv_field_int(&w, g[i].n_removable);
        csv_field_num(&w, g[i].med_fuel, 6); /* NaN (CTM) stays empty */
        csv_field_num(&w, g[i].med_co2, 6);
        csv_field_int(&w, g[i].n_ratio);
        csv_tail_fields(&w, &g[i]);
        csv_interval(&w, &g[i].s_ratio, 6);
        csv_interval(&w, &g[i].s_removable, 6);
        csv_interval(&w, &g[i].s_messages, 15);
        csv_interval(&w, &g[i].s_fuel, 6);
        csv_interval(&w, &g[i].s_co2, 6);
        if (channel) {
            csv_channel_fields(&w, &g[i]);
            csv_field_num(&w, g[i].med_rmse, 6);
            csv_interval(&w, &g[i].s_rmse, 6);
        }
        if (controller)
            csv_field_str(&w, g[i].controller);
        csv_row_end(&w);
    }
}

/* --against X --csv: a row per group of a case (controller) other than X
 * (SUMMARIZE_AGAINST_HEADER). */
void summarize_print_against_csv(FILE *out, const struct group *g, long n, const struct against *a,
                                 bool channel, bool controller)
{
    struct csv_writer w;
    csv_writer_wrap(&w, out, "stdout");
    fputs(channel ? SUMMARIZE_AGAINST_HEADER "," SUMMARIZE_AGAINST_CHANNEL_COLUMNS
                  : SUMMARIZE_AGAINST_HEADER,
          out);
    fputs(controller ? "," SUMMARIZE_CONTROLLER_COLUMN "\n" : "\n", out);
    for (long i = 0; i < n; i++) {
        const struct group *x = &g[i];
        if (summarize_is_reference(x, a))
            continue;
        csv_field_str(&w, x->plant);
        csv_field_num(&w, x->gap_km, 15);
        csv_field_num(&w, x->p_probe, 15);
        csv_field_num(&w, x->p_actuator, 15);
        csv_field_str(&w, control_case_name((enum control_case)x->c));
        csv_field_str(&w, summarize_against_name(a));
        const struct stats_median *m[] = {&x->vs_ratio, &x->vs_removable, &x->vs_tts};
        for (int k = 0; k < 3; k++) {
            csv_field_int(&w, m[k]->n);
            csv_field_num(&w, m[k]->median, 6);
            csv_interval(&w, m[k], 6);
        }
        csv_field_num(&w, x->vs_tts.n > 0 ? (double)x->n_beaten / (double)x->vs_tts.n : NAN, 6);
        csv_field_int(&w, x->vs_wilcoxon.n);
        csv_field_num(&w, x->vs_wilcoxon.v, 15);
        csv_field_num(&w, x->vs_wilcoxon.p, 6);
        csv_field_str(&w, x->vs_wilcoxon.n == 0 ? "" : x->vs_wilcoxon.exact ? "exact" : "normal");
        if (channel)
            csv_channel_fields(&w, x);
        if (controller)
            csv_field_str(&w, x->controller);
        csv_row_end(&w);
    }
}
