/*
 * calibrate_corridor.c - a corridor's bottlenecks measured on SUMO (see
 * calibrate.h): its first on-ramp merge (capacity, queue discharge and
 * its drop, the main line's share of the merged flow when both approaches
 * are queued) and its first lane drop (free capacity, discharge from a
 * queue).  Each is one run of CAL_CORR_RUN_S on the corridor network with
 * demand above what the bottleneck passes on every approach (the saturated
 * demand of merge experiments: the bottleneck, not the demand, sets the
 * flow), counted with the shared helpers of calibrate_cal.h.
 */
#include "plant/calibrate.h"

#include <math.h>
#include <string.h>

#include "core/corridor.h"
#include "plant/calibrate_cal.h"

#define BIN_S 60.0 /* flow bins at x_down, s                          */
#define N_BINS ((int)(CAL_CORR_RUN_S / BIN_S))
#define FLOOD_LANE_VEHH 3500 /* a demand per lane SUMO cannot insert (as calibrate.c's 7000) */
#define QUEUE_MS 15.0        /* mean speed below this before it: a queue (54 km/h) */
#define RAMP_QUEUE_VEH                                                                             \
    20 /* due and not on the main line: on the 300 m ramp edge                                     \
          (67 veh/km: congested) or not inserted yet         */

/* One experiment's set-up: the bottleneck at x (m), the ramp (-1 none). */
struct bn_setup {
    double x_m, x_up_m, x_down_m;
    int ramp;
    double q_main, q_ramp;
    const char *depart_lane; /* for cal_demand_kind (struct cal)                */
};

/* Vehicles on [a, b) at this read; the mean speed of those on it in *v. */
static int on_stretch(const struct cal *c, double a, double b, double *v)
{
    int n = 0;
    double sum = 0.0;
    for (int k = 0; k < c->next_id; k++)
        if (c->cur_pos[k] >= a && c->cur_pos[k] < b) {
            n++;
            sum += c->cur_speed[k];
        }
    if (v)
        *v = n ? sum / n : NAN;
    return n;
}

/* Ramp vehicles that came onto the main line since the last read. */
static int merged_now(const struct cal *c)
{
    int n = 0;
    for (int k = 0; k < c->next_id; k++)
        if (c->origin[k] == 'r' && c->prev_pos[k] < 0.0 && c->cur_pos[k] >= 0.0)
            n++;
    return n;
}

/* Ramp vehicles due by t (departures every 3600 / q from 0) that never
 * reached the main line: on the ramp edge or waiting to be inserted. */
static int ramp_waiting(const struct cal *c, const struct bn_setup *s, long merged)
{
    long due = (long)floor(c->t * s->q_ramp / 3600.0) + 1, n_r = 0;
    for (int k = 0; k < c->next_id; k++)
        n_r += c->origin[k] == 'r';
    return (int)((due < n_r ? due : n_r) - merged);
}

/* Counts of one read inside the queued window into r; *merged: the ramp
 * vehicles come onto the main line so far. */
static int count_window(struct cal *c, const struct bn_setup *s,
                        struct sumo_bottleneck_calibration *r, long *n_reads, long merged)
{
    int out_h = cal_crossed_kind(c, s->x_down_m, 'h');
    int out_r = cal_crossed_kind(c, s->x_down_m, 'r');
    r->out_veh += out_h + out_r;
    r->ramp_vehh += out_r; /* a count until the end */
    r->main_share += out_h;
    r->main_veh += cal_crossed(c, s->x_up_m);
    r->ramp_veh += merged_now(c); /* also in *merged, counted by the caller */
    double v;
    on_stretch(c, s->x_m - 400.0, s->x_m - 100.0, &v);
    if (v < QUEUE_MS)
        r->main_queued += 1;
    if (s->ramp >= 0 && ramp_waiting(c, s, merged) >= RAMP_QUEUE_VEH)
        r->ramp_queued += 1;
    (*n_reads)++;
    return CAV_OK;
}

/* The best 5-min flow of the bins, veh/h. */
static double best_5min(const int *bin)
{
    int best = 0;
    for (int i = 0; i + 5 <= N_BINS; i++) {
        int n = 0;
        for (int j = i; j < i + 5; j++)
            n += bin[j];
        if (n > best)
            best = n;
    }
    return best * 12.0;
}

/* The run: demand, reads, bins, the window's counts. */
static int exp_corridor_bottleneck(struct cal *c, const struct bn_setup *s, int seed,
                                   struct sumo_bottleneck_calibration *r)
{
    int rc;
    char ramp_route[16];
    snprintf(ramp_route, sizeof ramp_route, "c_on%d", s->ramp);
    c->depart_lane = s->depart_lane;
    if ((rc = cal_load(c, seed)) != CAV_OK ||
        (rc = cal_demand_kind(c, "r_main", 'h', s->q_main, 0, CAL_CORR_RUN_S)) != CAV_OK)
        return rc;
    if (s->ramp >= 0 &&
        (rc = cal_demand_kind(c, ramp_route, 'r', s->q_ramp, 0, CAL_CORR_RUN_S)) != CAV_OK)
        return rc;
    int bin[N_BINS];
    memset(bin, 0, sizeof bin);
    long n_reads = 0, merged = 0;
    double t_win = CAL_CORR_RUN_S - CAL_CORR_WINDOW_S;
    for (double t = CAL_READ_S; t <= CAL_CORR_RUN_S + 1e-9; t += CAL_READ_S) {
        if ((rc = cal_step(c, t)) != CAV_OK)
            return rc;
        int b = (int)floor((t - 1e-9) / BIN_S);
        if (b >= 0 && b < N_BINS)
            bin[b] += cal_crossed(c, s->x_down_m);
        if (fabs(t - t_win) < CAL_READ_S / 2) /* the vehicles between at its start */
            r->stored_veh = -on_stretch(c, s->x_up_m, s->x_down_m, NULL);
        merged += merged_now(c);
        if (t > t_win + CAL_READ_S / 2 && (rc = count_window(c, s, r, &n_reads, merged)) != CAV_OK)
            return rc;
    }
    r->stored_veh += on_stretch(c, s->x_up_m, s->x_down_m, NULL);
    r->capacity_vehh = best_5min(bin);
    r->discharge_vehh = (double)r->out_veh * 3600.0 / CAL_CORR_WINDOW_S;
    r->main_share = r->out_veh ? r->main_share / (double)r->out_veh : NAN;
    r->ramp_vehh *= 3600.0 / CAL_CORR_WINDOW_S;
    r->main_queued /= (double)n_reads;
    r->ramp_queued = s->ramp >= 0 ? r->ramp_queued / (double)n_reads : NAN;
    return CAV_OK;
}

/* The set-up of on-ramp 0's merge or of the first lane drop (false: none),
 * with the CTM's capacity a lane c = V sigma / lanes_ref: at the merge the
 * main line at 0.95 c a lane (what it carries, not an insertion jam at
 * x = 0) and the ramp at 1.2 c, together past the lanes after it; at the
 * drop 1.2 c a lane after it, so a queue builds behind the drop. */
static bool find_bottleneck(const struct sumo_corridor_layout *lay, const struct params *p,
                            bool merge, struct bn_setup *s, struct sumo_bottleneck_calibration *r)
{
    int k = -1;
    if (merge && lay->n_on > 0)
        k = lay->on_piece[0];
    for (int i = 1; !merge && i < lay->n && k < 0; i++)
        if (lay->piece[i].lanes - lay->piece[i].acc <
            lay->piece[i - 1].lanes - lay->piece[i - 1].acc)
            k = i;
    if (k < 0)
        return false;
    const struct sumo_corridor_piece *pc = &lay->piece[k];
    memset(s, 0, sizeof *s);
    memset(r, 0, sizeof *r);
    s->x_m = pc->x0_m;
    s->x_up_m = fmax(s->x_m - 100.0, 0.0);
    /* 500 m past it, but 100 m short of the road's end at most: a read every
     * 1.2 s moves a vehicle up to ~40 m, so a point in the last metres is
     * crossed by vehicles seen next on the gate, uncounted (a merge at
     * 4.75 km of 5 counted 24 of 660 vehicles at 4.999 km) */
    s->x_down_m = fmin(s->x_m + 500.0, lay->road_m - 100.0);
    s->ramp = merge ? 0 : -1;
    r->lanes_up = k > 0 ? lay->piece[k - 1].lanes - lay->piece[k - 1].acc : pc->lanes - pc->acc;
    r->lanes_down = pc->lanes - pc->acc;
    double c_lane = params_capacity(p) / p->lanes_ref;
    s->q_main = (merge ? 0.95 * r->lanes_up : 1.2 * r->lanes_down) * c_lane;
    s->q_ramp = merge ? 1.2 * c_lane : 0.0;
    s->depart_lane = "free";
    r->x_km = s->x_m / 1000.0;
    r->x_up_km = s->x_up_m / 1000.0;
    r->x_down_km = s->x_down_m / 1000.0;
    r->demand_main_vehh = s->q_main;
    r->demand_ramp_vehh = s->q_ramp;
    return true;
}

/* The corridor CTM's discharge of a queue behind a lane drop from lu to
 * ld lanes (docs/MODEL.md section 13): W lu (P - r) = ld W (P - (1 - a) sigma - a r). */
static double ctm_drop_discharge(const struct params *p, double lu, double ld, double a)
{
    double r = (lu * p->p_jam - ld * (p->p_jam - (1.0 - a) * p->sigma)) / (lu - ld * a);
    if (r > p->p_jam)
        r = p->p_jam;
    return fmin(ld * p->v_kmh * p->sigma,
                ld * p->w_kmh * (p->p_jam - (1.0 - a) * p->sigma - a * r));
}

/* The alpha whose settled discharge / free capacity is `ratio` (bisection
 * on [0, 1], where it decreases); NaN outside its range. */
static double fit_alpha(const struct params *p, double lu, double ld, double ratio)
{
    double cap = ld * p->v_kmh * p->sigma;
    double lo = 0.0, hi = 1.0;
    if (!(ratio <= ctm_drop_discharge(p, lu, ld, lo) / cap) ||
        !(ratio >= ctm_drop_discharge(p, lu, ld, hi) / cap))
        return NAN;
    for (int i = 0; i < 60; i++) {
        double m = 0.5 * (lo + hi);
        if (ctm_drop_discharge(p, lu, ld, m) / cap > ratio)
            lo = m;
        else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

/* The corridor CTM's merge with both approaches queued (Daganzo 1995): the
 * main line sending from a standing queue, the ramp its onramp_cap_vehh,
 * into a free cell; its total flow and main share in *share. */
static double ctm_merge_flow(const struct params *p, double lu, double ld, double *share)
{
    double s_main = lu * p->w_kmh * (p->p_jam - (1.0 - p->alpha) * p->sigma - p->alpha * p->p_jam);
    s_main = fmin(s_main, lu * p->v_kmh * p->sigma);
    double s_r = p->onramp_cap_vehh, rcv = ld * p->v_kmh * p->sigma, pr = p->merge_priority;
    if (s_main + s_r <= rcv) {
        *share = s_main / (s_main + s_r);
        return s_main + s_r;
    }
    double q_main = fmax(fmin(s_main, pr * rcv), fmin(rcv - s_r, fmax(s_main, pr * rcv)));
    double q_r = fmax(fmin(s_r, (1 - pr) * rcv), fmin(rcv - s_main, fmax(s_r, (1 - pr) * rcv)));
    *share = q_main / (q_main + q_r);
    return q_main + q_r;
}

/* The counts' rows, shared by both kinds: the conservation over the window. */
static void report_counts(FILE *f, const char *kind, const struct sumo_bottleneck_calibration *r)
{
    char q[48], note[240];
    snprintf(q, sizeof q, "%s_out_veh", kind);
    cal_row(f, q, (double)r->out_veh, "veh", NAN, "window: vehicles past x_down");
    snprintf(q, sizeof q, "%s_main_in_veh", kind);
    cal_row(f, q, (double)r->main_veh, "veh", NAN, "window: main-line vehicles past x_up");
    snprintf(q, sizeof q, "%s_ramp_in_veh", kind);
    cal_row(f, q, (double)r->ramp_veh, "veh", NAN, "window: ramp vehicles onto the main line");
    snprintf(q, sizeof q, "%s_stored_veh", kind);
    snprintf(note, sizeof note,
             "window: change of the vehicles on [x_up, x_down) = %.2f-%.2f km (out = main_in + "
             "ramp_in - stored)",
             r->x_up_km, r->x_down_km);
    cal_row(f, q, (double)r->stored_veh, "veh", NAN, note);
    snprintf(q, sizeof q, "%s_main_queued", kind);
    cal_row(f, q, r->main_queued, "1", NAN,
            "window: share of reads with a mean speed under 54 km/h 100-400 m before it");
}

static int report_merge(struct cal *c, const struct params *p, FILE *f,
                        struct sumo_corridor_calibration *res)
{
    struct bn_setup s;
    struct sumo_bottleneck_calibration *r = &res->merge;
    if (!(res->has_merge = find_bottleneck(c->lay, p, true, &s, r)))
        return CAV_OK;
    int rc = exp_corridor_bottleneck(c, &s, 21, r);
    if (rc != CAV_OK)
        return rc;
    double lu = r->lanes_up / (double)p->lanes_ref, ld = r->lanes_down / (double)p->lanes_ref;
    double cap = ld * params_capacity(p), share;
    double q_merge = ctm_merge_flow(p, lu, ld, &share);
    char note[240];
    snprintf(note, sizeof note,
             "best 5-min flow at %.2f km (%.0f m past on-ramp 1's merge at %.2f km), demand %.0f "
             "main + %.0f ramp veh/h; ctm: lanes/lanes_ref x V sigma",
             r->x_down_km, 1000.0 * (r->x_down_km - r->x_km), r->x_km, r->demand_main_vehh,
             r->demand_ramp_vehh);
    cal_row(f, "merge_capacity", r->capacity_vehh, "veh/h", cap, note);
    cal_row(f, "merge_discharge", r->discharge_vehh, "veh/h", q_merge,
            "mean flow there over the last 10 min, both approaches queued (ctm: Daganzo's merge "
            "of a standing main-line queue's send and onramp_cap_vehh)");
    cal_row(f, "merge_capacity_drop", 1.0 - r->discharge_vehh / r->capacity_vehh, "1",
            1.0 - q_merge / cap, "1 - merge_discharge / merge_capacity");
    cal_row(f, "merge_priority", r->main_share, "1", p->merge_priority,
            "main-line vehicles' share of merge_discharge (ctm: the key merge_priority)");
    cal_row(f, "merge_ramp_flow", r->ramp_vehh, "veh/h", q_merge * (1.0 - share),
            "ramp vehicles' flow in merge_discharge (ctm: Daganzo's ramp flow)");
    cal_row(f, "merge_ramp_queued", r->ramp_queued, "1", NAN,
            "window: share of reads with 20 or more ramp vehicles due and not yet on the main "
            "line (on the ramp edge or not inserted)");
    report_counts(f, "merge", r);
    return CAV_OK;
}

static int report_drop(struct cal *c, const struct params *p, FILE *f,
                       struct sumo_corridor_calibration *res)
{
    struct bn_setup s;
    struct sumo_bottleneck_calibration *r = &res->drop;
    if (!(res->has_drop = find_bottleneck(c->lay, p, false, &s, r)))
        return CAV_OK;
    /* its free capacity: a flood of vehicles in the lanes that go on ("best"
     * leaves the ending lanes empty), so the drop is no merge */
    struct bn_setup s_free = s;
    struct sumo_bottleneck_calibration r_free = *r;
    s_free.q_main = FLOOD_LANE_VEHH * r->lanes_up;
    s_free.depart_lane = "best";
    int rc = exp_corridor_bottleneck(c, &s_free, 23, &r_free);
    if (rc == CAV_OK)
        rc = exp_corridor_bottleneck(c, &s, 22, r);
    if (rc != CAV_OK)
        return rc;
    r->capacity_vehh = r_free.capacity_vehh;
    double lu = r->lanes_up / (double)p->lanes_ref, ld = r->lanes_down / (double)p->lanes_ref;
    double cap = ld * params_capacity(p), q_d = ctm_drop_discharge(p, lu, ld, p->alpha);
    char note[240];
    snprintf(note, sizeof note,
             "best 5-min flow at %.2f km (%.0f m past the %d -> %d lane drop at %.2f km), %.0f "
             "veh/h inserted in the lanes that go on; ctm: lanes/lanes_ref x V sigma",
             r->x_down_km, 1000.0 * (r->x_down_km - r->x_km), r->lanes_up, r->lanes_down, r->x_km,
             s_free.q_main);
    cal_row(f, "drop_capacity", r->capacity_vehh, "veh/h", cap, note);
    cal_row(f, "drop_discharge", r->discharge_vehh, "veh/h", q_d,
            "mean flow there over the last 10 min, demand 1.2 x V sigma / lanes_ref a lane past "
            "it in every lane, from the queue behind the drop (ctm: the settled queue's "
            "discharge, docs/MODEL.md section 13)");
    double ratio = r->discharge_vehh / r->capacity_vehh;
    cal_row(f, "drop_capacity_drop", 1.0 - ratio, "1", 1.0 - q_d / cap,
            "1 - drop_discharge / drop_capacity");
    res->alpha_fit = fit_alpha(p, lu, ld, ratio);
    cal_row(f, "drop_alpha_fit", res->alpha_fit, "1", p->alpha,
            "the alpha whose settled discharge / capacity is the measured one");
    report_counts(f, "drop", r);
    return CAV_OK;
}

int sumo_calibrate_corridor(const struct sumo_options *opt, const struct params *p,
                            FILE *report_csv, struct sumo_corridor_calibration *out, struct diag *d)
{
    struct sumo_corridor_calibration res;
    memset(&res, 0, sizeof res);
    res.alpha_fit = NAN;
    if (opt->net_given)
        return diag_set(d, CAV_EINVAL, opt->net_path, 0, "sumo-net",
                        "calibrate on a corridor runs the corridor's own network: leave out "
                        "--sumo-net");
    char net[SUMO_PATH_MAX];
    int rc = sumo_corridor_net_for(opt->net_path, p, net, sizeof net, d);
    if (rc != CAV_OK)
        return rc;
    struct sumo_corridor_layout lay;
    sumo_corridor_layout(p, &lay);
    struct cal c;
    if ((rc = cal_open(&c, opt, net, p->sumo_drivers, &lay, d)) != CAV_OK)
        return rc;
    cal_header(report_csv);
    rc = report_merge(&c, p, report_csv, &res);
    if (rc == CAV_OK)
        rc = report_drop(&c, p, report_csv, &res);
    cal_close(&c);
    if (out)
        *out = res;
    return rc;
}
