/*
 * calibrate.c - SUMO experiments that measure the network's fundamental
 * diagram, capacity drop, wave speeds and moving-bottleneck flow (see
 * calibrate.h and docs/SUMO.md).
 *
 * Experiments 1-3 drive SUMO directly through the shim (vehicles "h<k>"
 * inserted at a fixed rate, one actuator "cav0"); experiment 4 runs the
 * SUMO plant itself on a hand-made draw with one wave.  Counting at a
 * point x uses the positions of the same vehicle at two reads 1.2 s apart.
 */
#include "plant/calibrate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plant/calibrate_cal.h"
#include "plant/plant_sumo.h"
#include "util/stop_signal.h"

/* Least-squares slope of y over x; NaN with fewer than 3 points. */
static double slope(const double *x, const double *y, int n)
{
    if (n < 3)
        return NAN;
    double mx = 0, my = 0;
    for (int i = 0; i < n; i++) {
        mx += x[i];
        my += y[i];
    }
    mx /= n;
    my /= n;
    double sxy = 0, sxx = 0;
    for (int i = 0; i < n; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxx > 0 ? sxy / sxx : NAN;
}

/* 1: free-flow speed (light demand) and the best 5-min flow at 2.5 km
 * under a demand SUMO cannot insert. */
static int exp_capacity(struct cal *c, struct sumo_calibration *out)
{
    int rc;
    if ((rc = cal_load(c, 11)) != CAV_OK || (rc = cal_demand(c, "r_entry", 1200, 0, 300)) ||
        (rc = cal_demand(c, "r_entry", 7000, 300, 1500)))
        return rc;
    double vsum = 0;
    long vn = 0;
    int win = 0, best = 0;
    double win_start = 480;
    for (double t = CAL_READ_S; t <= 1500 + 1e-9; t += CAL_READ_S) {
        if ((rc = cal_step(c, t)) != CAV_OK)
            return rc;
        if (t > 150 && t < 300)
            for (int k = 0; k < c->v.n; k++) {
                vsum += c->v.speed_ms[k];
                vn++;
            }
        if (t > win_start) {
            win += cal_crossed(c, 2500.0);
            if (t >= win_start + 300 - 1e-9) {
                if (win > best)
                    best = win;
                win = 0;
                win_start = t;
            }
        }
    }
    out->v_free_kmh = vn ? 3.6 * vsum / (double)vn : NAN;
    out->capacity_vehh = best * 12.0;
    return CAV_OK;
}

/* 2: a standing jam: demand 1.05 x capacity, gate closed 180-420 s. */
static int exp_discharge(struct cal *c, struct sumo_calibration *out)
{
    int rc;
    double q = 4200;
    if ((rc = cal_load(c, 12)) != CAV_OK || (rc = cal_demand(c, "r_main", q, 0, 1200)))
        return rc;
    double t_close = 180, t_open = 420;
    double tt[1000], tail[1000], th[1000], head[1000];
    int n_tail = 0, n_head = 0, cross = 0;
    double jam_sum = 0;
    int jam_n = 0;
    bool gone = false;
    for (double t = CAL_READ_S; t <= 1200 + 1e-9 && !gone; t += CAL_READ_S) {
        if (fabs(t - t_close) < CAL_READ_S / 2 &&
            c->ops->set_edge_max_speed(c->h, "gate", 0.05) != SHIM_OK)
            return cal_fail(c, "closing the gate");
        if (fabs(t - t_open) < CAL_READ_S / 2 &&
            c->ops->set_edge_max_speed(c->h, "gate", 27.78) != SHIM_OK)
            return cal_fail(c, "opening the gate");
        if ((rc = cal_step(c, t)) != CAV_OK)
            return rc;
        double lo = INFINITY, hi = -INFINITY;
        int n_slow = 0;
        for (int k = 0; k < c->v.n; k++)
            if (c->v.speed_ms[k] < CAL_SLOW_MS && c->v.pos_m[k] < 4990.0) {
                lo = fmin(lo, c->v.pos_m[k]);
                hi = fmax(hi, c->v.pos_m[k]);
                n_slow++;
            }
        if (t > t_close + 60 && t < t_open && n_slow > 0 && n_tail < 1000) {
            tt[n_tail] = t;
            tail[n_tail++] = lo;
        }
        /* jam density: the vehicles between 4.5 and 4.9 km just before opening */
        if (t > t_open - 30 && t < t_open) {
            int n = 0;
            for (int k = 0; k < c->v.n; k++)
                if (c->v.pos_m[k] >= 4500.0 && c->v.pos_m[k] < 4900.0)
                    n++;
            jam_sum += n / 0.4;
            jam_n++;
        }
        if (t > t_open + 20 && n_head < 1000) {
            if (n_slow == 0)
                gone = true;
            else {
                th[n_head] = t;
                head[n_head++] = hi;
            }
        }
        if (t > t_open + 60 && t <= t_open + 300)
            cross += cal_crossed(c, 4900.0);
    }
    out->tail_speed_kmh = 3.6 * slope(tt, tail, n_tail);
    out->jam_density = jam_n ? jam_sum / jam_n : NAN;
    int nh = n_head < 200 ? n_head : 200; /* the first 4 min after opening */
    out->head_speed_kmh = 3.6 * slope(th, head, nh);
    out->discharge_vehh = cross * 3600.0 / 240.0;
    return CAV_OK;
}

/* 3: one actuator held at u in a lane (0 right, 1 left), demand above what
 * passes it: *q_pass passing it in its frame, *q_down ahead of it. */
static int exp_bottleneck(struct cal *c, double u_kmh, int lane, double *q_pass, double *q_down)
{
    int rc;
    if ((rc = cal_load(c, 13)) != CAV_OK || (rc = cal_demand(c, "r_main", 4200, 0, 1500)))
        return rc;
    double t_ins = 240;
    char dep[32];
    snprintf(dep, sizeof dep, "%.1f", t_ins);
    /* in the left lane; holding it moves it to its lane, as in the plant */
    if (c->ops->add_vehicle(c->h, "cav0", "r_main", "cav_actuator", dep, "1", "base", "max") !=
        SHIM_OK)
        return cal_fail(c, "adding the actuator");
    bool held = false;
    double y = -1;
    int passed = 0;
    double ahead_sum = 0, win_t = 0;
    int ahead_n = 0;
    for (double t = CAL_READ_S; t <= 1500 + 1e-9; t += CAL_READ_S) {
        if ((rc = cal_step(c, t)) != CAV_OK)
            return rc;
        double y_prev = y;
        y = -1;
        for (int k = 0; k < c->v.n; k++)
            if (c->v.kind[k] == 'c')
                y = c->v.pos_m[k];
        if (y < 0) {
            if (held)
                break; /* it left main */
            continue;
        }
        if (c->ops->change_lane(c->h, "cav0", lane, 2 * CAL_READ_S) != SHIM_OK)
            return cal_fail(c, "keeping the actuator in its lane");
        if (!held) {
            if (c->ops->set_speed_mode(c->h, "cav0", 31) != SHIM_OK ||
                c->ops->set_lane_change_mode(c->h, "cav0", 512) != SHIM_OK ||
                c->ops->set_speed(c->h, "cav0", u_kmh / 3.6) != SHIM_OK)
                return cal_fail(c, "holding the actuator");
            held = true;
            continue;
        }
        /* measure once the CAV is 1 km in and until 0.6 km before the end */
        if (y < 1000.0 || y > 4400.0 || y_prev < 0)
            continue;
        for (int k = 0; k < c->next_id; k++)
            if (c->prev_pos[k] >= 0 && c->prev_pos[k] < y_prev && c->cur_pos[k] >= y)
                passed++;
        int n = 0;
        for (int k = 0; k < c->v.n; k++)
            if (c->v.pos_m[k] > y + 50.0 && c->v.pos_m[k] <= y + 550.0)
                n++;
        ahead_sum += n / 0.5;
        ahead_n++;
        win_t += CAL_READ_S;
    }
    if (win_t <= 0 || ahead_n == 0) {
        *q_pass = *q_down = NAN;
        return CAV_OK;
    }
    *q_pass = passed * 3600.0 / win_t; /* veh/h passing it, in its frame */
    double k_ahead = ahead_sum / ahead_n;
    *q_down = *q_pass + u_kmh * k_ahead;
    return CAV_OK;
}

/* Experiment 4's draw on p: free flow at q0 everywhere, one wave (rho_c
 * 110 veh/km from 120 s, spilling back for 60 s), no CAVs; its arrays are
 * rho0 [p->n_cells] and *inflow (one block). */
static void plant_wave_draw(const struct params *p, struct draw *dr, double *rho0, double *inflow)
{
    memset(dr, 0, sizeof *dr);
    dr->seed = 14;
    dr->n_cells = p->n_cells;
    for (int i = 0; i < p->n_cells; i++)
        rho0[i] = p->q0_vehh / p->v_kmh;
    dr->rho0 = rho0;
    *inflow = p->q0_vehh;
    dr->n_blocks = 1;
    dr->inflow_vehh = inflow;
    dr->block_s = p->duration_h * 3600.0;
    dr->n_waves = 1;
    dr->wave[0].start_s = 120;
    dr->wave[0].spill_s = 60;
    dr->wave[0].rho_c = 110;
    dr->n_cavs = 0;
    dr->cav = NULL;
}

/* 4: the SUMO plant with one wave from a hand-made draw, no CAVs. */
static int exp_plant_wave(const struct sumo_options *opt, const struct params *p0,
                          struct sumo_calibration *out, struct diag *d)
{
    struct params p = *p0;
    p.sumo_gate = 1; /* the experiment is the gate's wave, whatever the scenario's waves */
    p.duration_h = 0.4;
    p.n_steps = (int)floor(p.duration_h * 3600.0 / p.step_s + 0.5);
    p.gap_km = 1e9; /* no CAV share in the demand */
    struct draw dr;
    double rho0[PARAMS_MAX_CELLS], inflow;
    plant_wave_draw(&p, &dr, rho0, &inflow);

    struct plant_factory pf;
    int rc = plant_sumo_factory_init(&pf, opt, d);
    if (rc != CAV_OK)
        return rc;
    struct plant pl;
    if ((rc = pf.open(pf.ctx, &p, &dr, NULL, &pl, d)) != CAV_OK) {
        plant_sumo_factory_release(&pf);
        return rc;
    }
    double thr = 0.5 * (p.sigma + p.p_jam); /* congested: above halfway to jam */
    double tmin = NAN, tlast = NAN, reach = 0;
    double th[2000], hd[2000];
    int nh = 0;
    int head_prev = p.n_cells;
    struct plant_view v;
    for (int k = 0; k <= p.n_steps && rc == CAV_OK; k++) {
        if (stop_signal_caught()) { /* SIGINT or SIGTERM noted: stop here */
            rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "interrupted by signal %d",
                          stop_signal_caught());
            break;
        }
        if ((rc = pl.ops->observe(pl.impl, &v, d)) != CAV_OK)
            break;
        double t = k * p.step_s;
        /* the congested block nearest below the last head */
        int i = head_prev < p.n_cells ? head_prev + 1 : p.n_cells - 1;
        if (i >= p.n_cells)
            i = p.n_cells - 1;
        while (i >= 0 && v.rho[i] <= thr)
            i--;
        if (i >= 0 && t >= dr.wave[0].start_s && head_prev - i <= 3) {
            int j = i;
            while (j > 0 && v.rho[j - 1] > thr)
                j--;
            if (isnan(tmin))
                tmin = t;
            tlast = t;
            double up = p.road_km - j * p.cell_km;
            if (up > reach)
                reach = up;
            head_prev = i;
            if (t > dr.wave[0].start_s + dr.wave[0].spill_s + 30 && nh < 2000) {
                th[nh] = t;
                hd[nh++] = (i + 1) * p.cell_km;
            }
        } else if (!isnan(tmin) && t > dr.wave[0].start_s + dr.wave[0].spill_s) {
            head_prev = -10; /* lost it: the wave is over */
        }
        if (k < p.n_steps)
            rc = pl.ops->advance(pl.impl, d);
    }
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
    if (rc != CAV_OK)
        return rc;
    out->wave_reach_km = reach;
    out->wave_life_s = isnan(tmin) ? 0.0 : tlast - tmin;
    out->wave_speed_kmh = 3600.0 * slope(th, hd, nh);
    return CAV_OK;
}

/* Experiments 1 and 2 and their rows. */
static int report_capacity_discharge(struct cal *c, const struct params *p, FILE *f,
                                     struct sumo_calibration *res)
{
    double ctm_qd = p->v_kmh * params_rho_discharge(p, p->p_jam); /* a standing jam */
    int rc = exp_capacity(c, res);
    if (rc != CAV_OK)
        return rc;
    cal_row(f, "v_free", res->v_free_kmh, "km/h", p->v_kmh, "mean speed, 1200 veh/h");
    cal_row(f, "capacity", res->capacity_vehh, "veh/h", params_capacity(p),
            "best 5-min flow at 2.5 km, saturated demand from the entry");
    if ((rc = exp_discharge(c, res)) != CAV_OK)
        return rc;
    cal_row(f, "discharge", res->discharge_vehh, "veh/h", ctm_qd,
            "flow at 4.9 km, 1-5 min after a 4-min standing jam is released (ctm: q_d at rho_c = "
            "P)");
    cal_row(f, "capacity_drop", 1.0 - res->discharge_vehh / res->capacity_vehh, "1",
            1.0 - ctm_qd / params_capacity(p), "1 - discharge / capacity");
    cal_row(f, "jam_density", res->jam_density, "veh/km", p->p_jam,
            "vehicles on 4.5-4.9 km just before the release");
    cal_row(f, "head_speed", res->head_speed_kmh, "km/h", params_lambda_d(p),
            "downstream end of the released jam (ctm: lambda_d)");
    double q_up = fmin(4200.0, params_capacity(p));
    cal_row(f, "tail_speed", res->tail_speed_kmh, "km/h", -q_up / (p->p_jam - q_up / p->v_kmh),
            "upstream end while the gate is closed, demand 4200 veh/h (ctm: capacity flow "
            "meets the jam)");
    return CAV_OK;
}

/* Experiment 3 at every speed in both lanes, and its rows. */
static int report_pass(struct cal *c, const struct params *p, FILE *f, struct sumo_calibration *res)
{
    static const double u[CAL_PASS_POINTS] = {10, 20, 30, 50, 70};
    static const char *const lane_name[2] = {"right", "left"};
    for (int lane = 0; lane < 2; lane++)
        for (int k = 0; k < CAL_PASS_POINTS; k++) {
            res->pass_u_kmh[k] = u[k];
            int rc = exp_bottleneck(c, u[k], lane, &res->pass_vehh[lane][k],
                                    &res->downstream_vehh[lane][k]);
            if (rc != CAV_OK)
                return rc;
            char q[48], note[200];
            snprintf(q, sizeof q, "pass_%s_u%.0f", lane_name[lane], u[k]);
            snprintf(note, sizeof note,
                     "flow passing an actuator held at %.0f km/h in the %s lane, in its "
                     "frame (the controller's q_pass); ctm: (V - u)(sigma - sigma_b)",
                     u[k], lane_name[lane]);
            cal_row(f, q, res->pass_vehh[lane][k], "veh/h", params_pass_flow(p, u[k]), note);
            snprintf(q, sizeof q, "ahead_%s_u%.0f", lane_name[lane], u[k]);
            snprintf(note, sizeof note,
                     "flow ahead of it at a fixed point (passing + u x density ahead); "
                     "ctm: V(sigma - sigma_b)");
            cal_row(f, q, res->downstream_vehh[lane][k], "veh/h",
                    p->v_kmh * (p->sigma - p->sigma_b), note);
        }
    return CAV_OK;
}

/* Experiment 4 and its rows. */
static int report_plant_wave(const struct sumo_options *opt, const struct params *p, FILE *f,
                             struct sumo_calibration *res, struct diag *d)
{
    int rc = exp_plant_wave(opt, p, res, d);
    if (rc != CAV_OK)
        return rc;
    cal_row(f, "wave_reach", res->wave_reach_km, "km", p->road_km,
            "plant wave (rho_c 110, 60 s): farthest upstream extent of its jam from x = l");
    cal_row(f, "wave_head_speed", res->wave_speed_kmh, "km/h", params_lambda_d(p),
            "plant wave: head speed after the spill-back");
    cal_row(f, "wave_life", res->wave_life_s, "s", NAN,
            "plant wave: time from the first to the last congested cell");
    return CAV_OK;
}

int sumo_calibrate(const struct sumo_options *opt, const struct params *p, FILE *report_csv,
                   struct sumo_calibration *out, struct diag *d)
{
    struct sumo_calibration res;
    for (size_t k = 0; k < sizeof res / sizeof(double); k++)
        ((double *)&res)[k] = NAN;
    struct cal c;
    int rc = cal_open(&c, opt, opt->net_path, p->sumo_drivers, NULL, d);
    if (rc != CAV_OK)
        return rc;
    cal_header(report_csv);
    rc = report_capacity_discharge(&c, p, report_csv, &res);
    if (rc == CAV_OK)
        rc = report_pass(&c, p, report_csv, &res);
    cal_close(&c);
    if (rc == CAV_OK)
        rc = report_plant_wave(opt, p, report_csv, &res, d);
    if (out)
        *out = res;
    return rc;
}
