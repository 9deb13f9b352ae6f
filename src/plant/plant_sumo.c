/*
 * plant_sumo.c - the SUMO plant (see plant_sumo.h and docs/SUMO.md): its
 * ops, observe, command (the signs, the actuators' speeds and lanes),
 * advance (the arrivals, the gate's changes, one T of SUMO, the read, TTS)
 * and destroy; the counts; the timed run.  How time and counting work, and
 * which file holds which part: plant_sumo_impl.h.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *psumo_cav_type(enum cav_type t)
{
    switch (t) {
    case CAV_PROBE: return "cav_probe";
    case CAV_ACTUATOR: return "cav_actuator";
    default: return "cav_inactive";
    }
}

const char *psumo_cav_id(struct plant_sumo *ps, int id)
{
    snprintf(ps->vid, sizeof ps->vid, "cav%d", id);
    return ps->vid;
}

int psumo_slots(const struct plant_sumo *ps)
{
    return ps->n_init + ps->n_h + ps->dr->n_cavs + (ps->corr ? ps->corr->n_ramp : 0);
}

int psumo_fail(struct plant_sumo *ps, struct diag *d, const char *what)
{
    struct sumo_session *s = ps->s;
    const char *msg = s->h ? s->ops->last_error(s->h) : "no SUMO";
    int rc = diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO (%s) %s failed: %s", s->ops->name, what,
                      msg && *msg ? msg : "unknown error");
    /* a dead SUMO is dropped; the next open starts a new one */
    psumo_session_drop(s);
    return rc;
}

static int sumo_observe(void *impl, struct plant_view *v, struct diag *d)
{
    (void)d;
    struct plant_sumo *ps = impl;
    memset(v, 0, sizeof *v);
    v->step = ps->step;
    v->n_cells = ps->p->n_cells;
    v->rho = ps->rho;
    v->speed = ps->speed;
    v->n_cavs = ps->n_cavs_on;
    v->cavs = ps->cavs;
    v->n_waves = 0; /* SUMO knows no waves, only vehicles */
    v->waves = NULL;
    v->queue_veh = ps->demand - ps->entered;
    v->entered_veh = ps->entered;
    v->left_veh = ps->left;
    v->demand_veh = ps->demand;
    v->tts_veh_h = ps->tts;
    double fuel_mg = NAN, co2_mg = NAN;
    if (ps->s->h && ps->s->ops->emissions(ps->s->h, &fuel_mg, &co2_mg) != SHIM_OK)
        fuel_mg = co2_mg = NAN;
    v->fuel_g = fuel_mg / 1000.0;
    v->co2_g = co2_mg / 1000.0;
    if (ps->corr) { /* its ramps */
        v->n_onramps = ps->corr->lay.n_on;
        v->onramp_vehh = ps->merged_vehh;
        v->ramp_queue_veh = ps->ramp_demand - ps->ramp_entered;
    }
    return CAV_OK;
}

/*
 * The signs' limits (plant_command.limit_kmh) as the max speed of their
 * edges, set only where it changed.  Compliance c (vsl_compliance): drivers
 * take the share c of the limit's reduction, the edge's max speed is
 * V_net - c (V_net - v_lim) (V_net = 100 km/h, the network's; a vehicle's
 * speedFactor multiplies it, so its own spread around the limit is kept);
 * a sign at or above V shows none (V_net).  docs/MODEL.md section 15.
 */
static int show_signs(struct plant_sumo *ps, const struct plant_command *cmd, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct params *p = ps->p;
    if (!cmd->limit_kmh)
        return CAV_OK;
    if (!ps->needs.signs) { /* a limit is never ignored */
        for (int k = 0; k < cmd->n_signs; k++)
            if (cmd->limit_kmh[k] < p->v_kmh)
                return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                                "speed-limit signs need the SUMO plant opened for them "
                                "(plant_needs.signs: the network with one edge per sign)");
        return CAV_OK;
    }
    if (cmd->n_signs != ps->n_edges)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "%d speed limits for the %d sign edges of the SUMO network", cmd->n_signs,
                        ps->n_edges);
    for (int k = 0; k < ps->n_edges; k++) {
        double lim = cmd->limit_kmh[k];
        double v = NET_SPEED_MS;
        if (lim < p->v_kmh)
            v = NET_SPEED_MS - p->vsl_compliance * (NET_SPEED_MS - fmax(0.0, lim) / 3.6);
        if (fabs(v - ps->edge_ms[k]) <= 1e-9)
            continue;
        if (s->ops->set_edge_max_speed(s->h, ps->edge[k], v) != SHIM_OK)
            return psumo_fail(ps, d, "setting a sign's speed limit");
        ps->edge_ms[k] = v;
    }
    return CAV_OK;
}

static int sumo_command(void *impl, const struct plant_command *cmd, struct diag *d)
{
    struct plant_sumo *ps = impl;
    struct sumo_session *s = ps->s;
    if (!s->h)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO is gone");
    int rc = show_signs(ps, cmd, d);
    if (rc != CAV_OK)
        return rc;
    double v_free = ps->p->v_kmh;
    for (int i = 0; i < cmd->n; i++) {
        int id = cmd->id[i];
        if (id < 0 || id >= ps->dr->n_cavs)
            return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "command for unknown CAV %d", id);
        const char *vid = psumo_cav_id(ps, id);
        double u = cmd->u_kmh ? cmd->u_kmh[i] : v_free;
        bool controlled = u < v_free - 1e-9 && isfinite(u);
        if (controlled) {
            if (ps->cav_u[id] < 0.0) {
                if (s->ops->set_speed_mode(s->h, vid, SPEED_MODE_SAFE) != SHIM_OK ||
                    s->ops->set_lane_change_mode(s->h, vid, LC_MODE_KEEP) != SHIM_OK)
                    return psumo_fail(ps, d, "taking control of an actuator");
            }
            /* to its lane (params: right or left), asked again every T until
             * it is there; then mode 512 (no own lane changes) keeps it
             * there.  Humans pass on the other lane. */
            int acc = ps->cav_acc ? ps->cav_acc[id] : 0; /* a corridor's acceleration lane */
            if (ps->cav_lane[id] != ps->p->actuator_lane &&
                s->ops->change_lane(s->h, vid, ps->p->actuator_lane + acc,
                                    ps->p->step_s + ps->dt) != SHIM_OK)
                return psumo_fail(ps, d, "keeping an actuator in its lane");
            if (fabs(ps->cav_u[id] - u) > 1e-9) {
                if (s->ops->set_speed(s->h, vid, fmax(0.0, u) / 3.6) != SHIM_OK)
                    return psumo_fail(ps, d, "setting an actuator's speed");
                ps->cav_u[id] = u;
            }
        } else if (ps->cav_u[id] >= 0.0) {
            if (s->ops->set_speed(s->h, vid, -1.0) != SHIM_OK ||
                s->ops->set_lane_change_mode(s->h, vid, LC_MODE_DEFAULT) != SHIM_OK)
                return psumo_fail(ps, d, "releasing an actuator");
            ps->cav_u[id] = -1.0;
        }
        if ((rc = psumo_gui_colour(ps, id, vid, controlled, cmd->sensing && cmd->sensing[i], d)) !=
            CAV_OK)
            return rc;
    }
    return CAV_OK;
}

static int step_to(struct plant_sumo *ps, double sumo_t, struct diag *d)
{
    struct sumo_session *s = ps->s;
    double now;
    if (s->ops->time(s->h, &now) != SHIM_OK)
        return psumo_fail(ps, d, "reading the time");
    if (sumo_t > now + 1e-6 && s->ops->step(s->h, sumo_t) != SHIM_OK)
        return psumo_fail(ps, d, "stepping");
    return CAV_OK;
}

static int sumo_advance(void *impl, struct diag *d)
{
    struct plant_sumo *ps = impl;
    struct sumo_session *s = ps->s;
    const struct params *p = ps->p;
    if (!s->h)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO is gone");
    double t = ps->step * p->step_s, t_next = (ps->step + 1) * p->step_s;
    int rc = psumo_add_arrivals(ps, t, t_next, d);
    if (rc == CAV_OK)
        rc = psumo_gui_frames(ps, t, d);
    if (rc != CAV_OK)
        return rc;
    /* gate changes inside the step happen at their own SUMO step */
    while (ps->next_ev < ps->n_ev && ps->ev[ps->next_ev].t_s < t_next - 1e-9) {
        double te = ps->ev[ps->next_ev].t_s;
        double k_steps = ceil(te / ps->dt - 1e-9);
        if ((rc = step_to(ps, ps->t0 + k_steps * ps->dt, d)) != CAV_OK)
            return rc;
        double v = psumo_gate_speed_at(ps, te);
        if (fabs(v - ps->gate_now) > 1e-9) {
            if (s->ops->set_edge_max_speed(s->h, GATE_EDGE, v) != SHIM_OK)
                return psumo_fail(ps, d, "setting the gate speed");
            ps->gate_now = v;
        }
        ps->next_ev++;
    }
    if (s->ops->step(s->h, ps->t0 + t_next) != SHIM_OK)
        return psumo_fail(ps, d, "stepping");
    ps->step++;
    if ((rc = psumo_read_main(ps, d)) != CAV_OK)
        return rc;
    ps->demand = psumo_demand_by(ps, t_next);
    if (ps->corr) { /* the on-ramps' waiting vehicles count in the TTS, as on the CTM */
        ps->ramp_demand = psumo_ramp_demand_by(ps, t_next);
        for (int r = 0; r < ps->corr->lay.n_on; r++)
            ps->merged_vehh[r] = ps->merged[r] * 3600.0 / p->step_s;
        ps->tts += p->step_s / 3600.0 *
                   ((ps->demand - ps->entered) + (ps->ramp_demand - ps->ramp_entered) + ps->n_main);
        return CAV_OK;
    }
    ps->tts += p->step_s / 3600.0 * ((ps->demand - ps->entered) + ps->n_main);
    return CAV_OK;
}

void psumo_destroy(void *impl)
{
    struct plant_sumo *ps = impl;
    if (!ps)
        return;
    if (ps->s)
        ps->s->busy = false;
    free(ps->rho);
    free(ps->speed);
    free(ps->cavs);
    free(ps->h_time);
    free(ps->state);
    free(ps->stamp);
    free(ps->on);
    free(ps->on_next);
    free(ps->cav_u);
    free(ps->cav_color);
    free(ps->cav_lane);
    if (ps->corr)
        sumo_corridor_run_free(ps->corr);
    free(ps->corr);
    free(ps->off_bound);
    free(ps->cav_acc);
    free(ps->edge);
    free(ps->edge_ptr);
    free(ps->edge_x0_m);
    free(ps->edge_ms);
    free(ps);
}

const struct plant_ops psumo_ops = {
    "sumo", sumo_observe, sumo_command, sumo_advance, psumo_destroy,
};

/* A corridor's ramp counts into c. */
static int corridor_counts(struct plant_sumo *ps, struct plant_sumo_counts *c, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct sumo_corridor_layout *lay = &ps->corr->lay;
    char edge[16];
    for (int r = 0; r < lay->n_on + lay->n_off; r++) {
        int n = 0;
        if (r < lay->n_on)
            snprintf(edge, sizeof edge, "on%d", r);
        else
            snprintf(edge, sizeof edge, "off%d", r - lay->n_on);
        if (s->ops->edge_vehicle_count(s->h, edge, &n) != SHIM_OK)
            return psumo_fail(ps, d, "counting on the ramps");
        *(r < lay->n_on ? &c->on_ramps : &c->on_offramps) += n;
    }
    c->ramp_due = (int)ps->ramp_demand;
    c->ramp_merged = (int)ps->ramp_entered;
    c->off_left = (int)ps->off_left;
    return CAV_OK;
}

int plant_sumo_counts(void *impl, struct plant_sumo_counts *c, struct diag *d)
{
    struct plant_sumo *ps = impl;
    struct sumo_session *s = ps->s;
    memset(c, 0, sizeof *c);
    if (!s->h)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO is gone");
    struct sumo_shim_counts sc;
    int n_gate = 0, n_exit = 0;
    if (s->ops->counts(s->h, &sc) != SHIM_OK ||
        s->ops->edge_vehicle_count(s->h, GATE_EDGE, &n_gate) != SHIM_OK ||
        s->ops->edge_vehicle_count(s->h, EXIT_EDGE, &n_exit) != SHIM_OK)
        return psumo_fail(ps, d, "counting");
    c->added = ps->added;
    c->on_main = ps->n_main;
    c->on_rest = n_gate + n_exit;
    c->pending = sc.pending;
    c->not_due = sc.min_expected - sc.running - sc.pending;
    c->arrived = ps->added - sc.min_expected;
    return ps->corr ? corridor_counts(ps, c, d) : CAV_OK;
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int plant_sumo_time_run(const struct plant_factory *pf, const struct params *p,
                        const struct draw *dr, struct sumo_timing *out, struct diag *d)
{
    memset(out, 0, sizeof *out);
    struct plant pl;
    double t_a = wall_now();
    int rc = pf->open(pf->ctx, p, dr, NULL, &pl, d);
    if (rc != CAV_OK)
        return rc;
    double t_b = wall_now();
    struct plant_view v;
    for (int k = 0; k < p->n_steps && rc == CAV_OK; k++) {
        rc = pl.ops->observe(pl.impl, &v, d);
        if (rc == CAV_OK)
            rc = pl.ops->advance(pl.impl, d);
    }
    if (rc == CAV_OK)
        rc = pl.ops->observe(pl.impl, &v, d);
    double t_c = wall_now();
    out->open_s = t_b - t_a;
    out->run_s = t_c - t_b;
    out->steps = p->n_steps;
    out->veh_in = v.entered_veh;
    out->tts_veh_h = v.tts_veh_h;
    pl.ops->destroy(pl.impl);
    return rc;
}
