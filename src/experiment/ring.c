/*
 * ring.c - the ring experiment (see ring.h).
 */
#include "experiment/ring.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "control/controller.h"
#include "util/version.h"

void ring_setup_default(struct ring_setup *s)
{
    memset(s, 0, sizeof *s);
    s->ring = (struct sumo_ring_options){22, 260.0, 0.1, 1, "eidm", "build/sumo/ring.net.xml"};
    snprintf(s->controller, sizeof s->controller, "%s", "none");
    s->duration_s = 1200.0;
    s->control_from_s = NAN; /* ring_run: a quarter of the duration */
    s->measure_from_s = NAN; /* ring_run: half of it                */
    params_default(&s->p);
    controller_params_default(&s->p);
}

/* Running sums of the statistics. */
struct ring_sums {
    double n, v, vv; /* speed samples, their sum and sum of squares */
    double fuel_mg, dist_m;
};

static void add_step(struct ring_sums *sum, const struct sumo_ring_state *st, double dt)
{
    for (int i = 0; i < st->n; i++) {
        if (isnan(st->v_ms[i]))
            continue;
        sum->n += 1.0;
        sum->v += st->v_ms[i];
        sum->vv += st->v_ms[i] * st->v_ms[i];
        sum->fuel_mg += st->fuel_mgs[i] * dt;
        sum->dist_m += st->v_ms[i] * dt;
    }
}

static void write_rows(FILE *f, const struct sumo_ring_state *st, double u_ms)
{
    for (int i = 0; i < st->n; i++) {
        fprintf(f, "%.1f,%d,%.3f,%.4f,%.4f,%.3f,", st->t_s, i, st->x_m[i], st->v_ms[i],
                st->a_ms2[i], st->fuel_mgs[i]);
        if (i == 0 && u_ms >= 0.0)
            fprintf(f, "%.4f", u_ms);
        fputc('\n', f);
    }
}

/* The controller of s, opened, or NULL for "none". */
static int open_controller(const struct ring_setup *s, const struct params *p,
                           const struct draw *dr, const struct controller_ops **ops, void **state,
                           struct diag *d)
{
    *ops = NULL;
    *state = NULL;
    if (strcmp(s->controller, "none") == 0)
        return CAV_OK;
    const struct controller_ops *c = controller_find(s->controller);
    if (!c || !c->needs_local_view)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "the ring takes none, followerstopper or pi_sat, not '%s'", s->controller);
    *ops = c;
    return controller_open_on(c, p, dr, true, state, d);
}

/* Vehicle 0's command at this step, m/s (< 0: it drives itself). */
static double command_of(const struct controller_ops *ops, void *state, const struct params *p,
                         const struct sumo_ring_state *st)
{
    struct plant_cav c = {0,          CAV_ACTUATOR,        0.0, 3.6 * st->v_ms[0],
                          st->gap0_m, 3.6 * st->lead0_v_ms};
    struct controller_input in = {&c, 1, NULL, NULL, NULL, st->t_s, NULL};
    double u_kmh = p->v_kmh;
    int focus = CONTROLLER_NO_FOCUS;
    ops->step(state, &in, &u_kmh, &focus);
    return u_kmh < p->v_kmh ? u_kmh / 3.6 : -1.0;
}

static int check_setup(const struct ring_setup *s, struct diag *d)
{
    if (!(s->duration_s > 0.0 && s->duration_s <= 86400.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "duration", "duration (%g s) must be in (0, 86400]",
                        s->duration_s);
    if (!(s->control_from_s >= 0.0 && s->control_from_s <= s->duration_s))
        return diag_set(d, CAV_EINVAL, NULL, 0, "control-from",
                        "control-from (%g s) must be in [0, duration]", s->control_from_s);
    if (!(s->measure_from_s >= 0.0 && s->measure_from_s < s->duration_s))
        return diag_set(d, CAV_EINVAL, NULL, 0, "measure-from",
                        "measure-from (%g s) must be in [0, duration)", s->measure_from_s);
    return CAV_OK;
}

static void finish(const struct ring_sums *sum, struct ring_result *res)
{
    double mean = sum->n > 0.0 ? sum->v / sum->n : NAN;
    double var = sum->n > 1.0 ? (sum->vv - sum->n * mean * mean) / (sum->n - 1.0) : NAN;
    res->mean_speed_ms = mean;
    res->speed_std_ms = var > 0.0 ? sqrt(var) : 0.0;
    res->fuel_g_km = sum->dist_m > 0.0 ? sum->fuel_mg / sum->dist_m : NAN; /* mg/m = g/km */
    res->fuel_l_100km = res->fuel_g_km / RING_FUEL_G_PER_L * 100.0;
}

/* The loop: read, measure, command, write, advance. */
static int ring_loop(const struct ring_setup *s, const struct params *p, struct sumo_ring *r,
                     const struct controller_ops *ops, void *state, FILE *steps,
                     struct ring_result *res, struct diag *d)
{
    struct ring_sums sum = {0};
    long n_steps = lround(s->duration_s / s->ring.step_s);
    int rc = CAV_OK;
    for (long k = 0; k <= n_steps && rc == CAV_OK; k++) {
        struct sumo_ring_state st;
        if ((rc = sumo_ring_read(r, &st, d)) != CAV_OK)
            break;
        double t = (double)k * s->ring.step_s;
        res->loop_m = st.loop_m;
        res->collisions += st.colliding;
        res->emergency_stops += st.emergency_stops;
        if (t >= s->measure_from_s - 1e-9 && k < n_steps)
            add_step(&sum, &st, s->ring.step_s);
        double u = -1.0;
        if (ops && t >= s->control_from_s - 1e-9) {
            u = command_of(ops, state, p, &st);
            res->min_gap0_m = fmin(res->min_gap0_m, st.gap0_m);
        }
        if (steps)
            write_rows(steps, &st, u);
        if (k < n_steps && (rc = sumo_ring_command(r, u, d)) == CAV_OK)
            rc = sumo_ring_step(r, d);
    }
    if (rc == CAV_OK && steps && ferror(steps))
        rc = diag_set(d, CAV_EIO, NULL, 0, NULL, "writing the steps failed");
    finish(&sum, res);
    return rc;
}

void ring_setup_resolve(struct ring_setup *s)
{
    if (isnan(s->control_from_s))
        s->control_from_s = s->duration_s / 4.0;
    if (isnan(s->measure_from_s))
        s->measure_from_s = s->duration_s / 2.0;
}

int ring_run(const struct ring_setup *s, FILE *steps, struct ring_result *res, struct diag *d)
{
    memset(res, 0, sizeof *res);
    res->min_gap0_m = INFINITY;
    int rc = check_setup(s, d);
    if (rc != CAV_OK)
        return rc;
    struct params p = s->p;
    p.step_s = s->ring.step_s;
    p.v_kmh = RING_SPEED_LIMIT_KMH;
    struct draw_cav av[1] = {{0}};
    av[0].type = CAV_ACTUATOR;
    struct draw dr;
    memset(&dr, 0, sizeof dr);
    dr.n_cavs = 1;
    dr.cav = av;
    const struct controller_ops *ops;
    void *state;
    if ((rc = open_controller(s, &p, &dr, &ops, &state, d)) != CAV_OK)
        return rc;
    struct sumo_ring *r = NULL;
    if ((rc = sumo_ring_open(&r, &s->ring, d)) == CAV_OK) {
        if (steps)
            fprintf(steps, "t_s,id,x_m,v_ms,a_ms2,fuel_mgs,u_ms\n");
        rc = ring_loop(s, &p, r, ops, state, steps, res, d);
    }
    sumo_ring_close(r);
    if (ops)
        ops->close(state);
    return rc;
}

void ring_write_summary(FILE *f, const struct ring_setup *s, const struct ring_result *res)
{
    const struct params *p = &s->p;
    fprintf(f, "controller,human,vehicles,length_m,loop_m,step_s,duration_s,control_from_s,"
               "measure_from_s,seed,speed_std_ms,mean_speed_ms,fuel_g_km,fuel_l_100km,"
               "collisions,emergency_stops,min_gap_av_m,fs_u_ms,fs_dx1_m,fs_dx2_m,fs_dx3_m,"
               "fs_d1_ms2,fs_d2_ms2,fs_d3_ms2,pi_history_s,pi_g_l_m,pi_g_u_m,pi_v_catch_ms,"
               "pi_gamma_m,pi_dxs_min_m,pi_dxs_time_s,version,commit\n");
    fprintf(f, "%s,%s,%d,%.10g,%.4f,%.10g,%.10g,%.10g,%.10g,%llu,%.6f,%.6f,%.4f,%.4f,%ld,%ld,",
            s->controller, s->ring.human, s->ring.n_vehicles, s->ring.length_m, res->loop_m,
            s->ring.step_s, s->duration_s, s->control_from_s, s->measure_from_s,
            (unsigned long long)s->ring.seed, res->speed_std_ms, res->mean_speed_ms, res->fuel_g_km,
            res->fuel_l_100km, res->collisions, res->emergency_stops);
    if (isfinite(res->min_gap0_m))
        fprintf(f, "%.4f", res->min_gap0_m);
    /* the keys of both controllers the ring runs, as the header names them */
    const struct controller_ops *own[2] = {&controller_followerstopper_ops, &controller_pi_sat_ops};
    for (int c = 0; c < 2; c++)
        for (int k = 0; k < own[c]->n_keys; k++)
            fprintf(f, ",%.17g", controller_key_get(p, own[c], k));
    fprintf(f, ",%s,%s\n", cavsim_version(), cavsim_commit());
}
