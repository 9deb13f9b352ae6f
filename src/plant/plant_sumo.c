/*
 * plant_sumo.c - the SUMO plant (see plant_sumo.h and docs/SUMO.md).
 *
 * Time: SUMO starts at 0; the initial vehicles are added at 0 and are
 * inserted, at their positions and not yet moved, by SUMO's first step, so
 * plant time 0 is SUMO time t0 = one step length, and an arrival at plant
 * time tau departs at SUMO time t0 + tau.
 *
 * Counting: every vehicle has a slot (initial humans, arriving humans,
 * CAVs).  A vehicle first seen on `main` has entered (unless it was placed
 * there at t = 0); one that was on `main` at the last read and is not now
 * has left.  demand counts the arrivals due by t, and the queue n_0 is
 * demand - entered: the vehicles SUMO could not insert yet (its pending
 * vehicles, up to those due within the last SUMO step).  TTS adds
 * T * (n_0 + vehicles on main) after each step, as the CTM plant does.
 */
#include "plant/plant_sumo.h"

#include "core/corridor.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plant/sumo_corridor.h"
#include "plant/sumo_load.h"
#include "plant/sumo_net.h"
#include "plant/sumo_shim.h"

#define NET_SPEED_MS 27.78 /* speed limit of every edge in sumo_net/freeway.edg.xml */
#define MAIN_EDGE "main"
#define GATE_EDGE "gate"
#define EXIT_EDGE "exit"
#define ROUTE_ID "r_main"
#define LC_MODE_DEFAULT 1621     /* SUMO's default lane-change mode              */
#define LC_MODE_KEEP 512         /* no own lane changes; others' gaps respected  */
#define SPEED_MODE_SAFE 31       /* SUMO's default: safe speed, accel/decel limits */
#define LEADER_LOOKAHEAD_M 300.0 /* an actuator's leader further than this: none */
#define EDGE_ID_MAX 24

/* ---- the session: one SUMO kept across the runs of a factory -------------- */

struct sumo_session {
    struct sumo_options opt;
    const struct sumo_shim_ops *ops;
    struct sumo_shim *h; /* NULL until the first open, and after SUMO died */
    bool busy;           /* a plant is open on it */
    bool gui;            /* the SUMO at the other end shows a view (sumo-gui) */
    char label[256];     /* names the runs' own files (plant_factory.label) */
};

static void session_drop(struct sumo_session *s)
{
    if (s->h)
        s->ops->close(s->h);
    s->h = NULL;
}

/* ---- the plant ---------------------------------------------------------- */

struct gate_event {
    double t_s; /* plant time, s */
};

struct plant_sumo {
    struct sumo_session *s;
    const struct params *p;
    const struct draw *dr;
    double dt; /* SUMO step, s                               */
    double t0; /* SUMO time of plant time 0                  */
    int step;
    double cell_m;
    double *rho;            /* [n_cells] veh/km                           */
    double *speed;          /* [n_cells] mean speed of its vehicles, km/h (NaN: empty) */
    struct plant_cav *cavs; /* [dr->n_cavs] on main now, downstream first */
    int n_cavs_on;
    /* vehicle slots: [0, n_init) initial humans, [n_init, n_init + n_h)
     * arriving humans, then the draw's CAVs */
    int n_init, n_h;
    double *h_time;       /* [n_h] arrival times of the humans, s        */
    int next_h, next_c;   /* next arrival not yet handed to SUMO         */
    unsigned char *state; /* [slots] 0 not yet on main, 1 on main, 2 left */
    int *stamp;           /* [slots] read that last saw it on main       */
    int *on, n_on;        /* [slots] slots on main at the last read      */
    int *on_next;         /* scratch                                     */
    int read_no;
    /* per CAV (draw index) */
    double *cav_u;  /* commanded speed, km/h; < 0: released        */
    int *cav_color; /* colour code last set, -1: the type's own    */
    int *cav_lane;  /* lane index at the last read, -1: not on main */
    /* waves */
    double gate_speed[PARAMS_MAX_WAVES]; /* m/s while wave k spills back */
    struct gate_event ev[2 * PARAMS_MAX_WAVES];
    int n_ev, next_ev;
    double gate_now; /* current gate speed limit, m/s               */
    /* the paper's road's segment: "main", or one edge per sign
     * (params.use_signs, sumo_net.h); a corridor reads corr's pieces */
    int n_edges;
    char (*edge)[EDGE_ID_MAX]; /* [n_edges] ids, upstream first              */
    const char **edge_ptr;     /* [n_edges + 2] the ids, then gate and exit (the route) */
    double *edge_x0_m;         /* [n_edges] x of each edge's upstream end, m  */
    double *edge_ms;           /* [n_edges] its max speed now, m/s            */
    /* counters */
    int added;
    double demand, entered, left, tts;
    int n_main;
    char vid[32];
    /* SUMO's own files and sumo-gui frames of this run */
    /* a corridor (docs/CORRIDOR.md, "On SUMO"); NULL on the paper's road.
     * Slots go on after the CAVs with the on-ramp vehicles; entered and
     * left stay the main line's ends, the ramps are counted here. */
    struct sumo_corridor_run *corr;
    unsigned char *off_bound; /* [slots] 1: routed to an off-ramp          */
    int *cav_acc;             /* [n_cavs] 1: on an acceleration piece      */
    int next_r;               /* next on-ramp vehicle not handed to SUMO  */
    double ramp_demand, ramp_entered, off_left;
    double merged[CORRIDOR_MAX_RAMPS];      /* merged in the last step, per on-ramp */
    double merged_vehh[CORRIDOR_MAX_RAMPS]; /* the same as veh/h                 */
    char out_dir[SUMO_PATH_MAX];            /* "" : no --sumo-output */
    char shots_dir[SUMO_PATH_MAX];          /* "" : no --screenshots */
    double next_shot_s;                     /* plant time of the next frame, s */
};

static int slots(const struct plant_sumo *ps)
{
    return ps->n_init + ps->n_h + ps->dr->n_cavs + (ps->corr ? ps->corr->n_ramp : 0);
}

static int plant_fail(struct plant_sumo *ps, struct diag *d, const char *what)
{
    struct sumo_session *s = ps->s;
    const char *msg = s->h ? s->ops->last_error(s->h) : "no SUMO";
    int rc = diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO (%s) %s failed: %s", s->ops->name, what,
                      msg && *msg ? msg : "unknown error");
    /* a dead SUMO is dropped; the next open starts a new one */
    session_drop(s);
    return rc;
}

/* sumo-gui: find out whether the SUMO at the other end shows a view; if
 * so, frame the second half of the segment and the gate, where the waves
 * meet the actuators.  Frames need a view. */
static int gui_prepare(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    int yes = 0;
    if (s->opt.backend == SUMO_BACKEND_TRACI && s->ops->gui_is_running(s->h, &yes) != SHIM_OK)
        return plant_fail(ps, d, "asking for sumo-gui's view");
    s->gui = yes != 0;
    if (ps->shots_dir[0] && !s->gui)
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots",
                        "the SUMO at the other end shows no view (screenshots need sumo-gui)");
    double l_m = ps->p->road_km * 1000.0;
    if (s->gui && !s->opt.connect_host[0] &&
        s->ops->gui_set_boundary(s->h, 0.5 * l_m, -60.0, l_m + 150.0, 50.0) != SHIM_OK)
        return plant_fail(ps, d, "framing the view");
    ps->next_shot_s = 0.0;
    return CAV_OK;
}

/* Ask sumo-gui for the frames due at plant time t (taken after SUMO's next step). */
static int gui_frames(struct plant_sumo *ps, double t, struct diag *d)
{
    struct sumo_session *s = ps->s;
    if (!ps->shots_dir[0] || t < ps->next_shot_s - 1e-9)
        return CAV_OK;
    char file[SUMO_PATH_MAX + 32];
    snprintf(file, sizeof file, "%s/frame_%05.0f.png", ps->shots_dir, t);
    if (s->ops->gui_screenshot(s->h, file, SUMO_GUI_WIDTH, SUMO_GUI_HEIGHT) != SHIM_OK)
        return plant_fail(ps, d, "taking a screenshot");
    while (ps->next_shot_s <= t + 1e-9)
        ps->next_shot_s += s->opt.shots_every_s;
    return CAV_OK;
}

static const char *cav_type_id(enum cav_type t)
{
    switch (t) {
    case CAV_PROBE: return "cav_probe";
    case CAV_ACTUATOR: return "cav_actuator";
    default: return "cav_inactive";
    }
}

/* Colours (docs/SUMO.md): the type's own colour (code -1) unless sensing
 * (a brighter one) or controlled (magenta). */
enum { COL_TYPE = -1, COL_SENSE_INACTIVE, COL_SENSE_PROBE, COL_SENSE_ACTUATOR, COL_CONTROLLED };
static const int colour_rgb[][3] = {
    {255, 230, 0}, /* a triggered (sensing) inactive CAV: yellow */
    {0, 255, 0},   /* a sensing probe: bright green              */
    {255, 140, 0}, /* a sensing actuator: orange                 */
    {255, 0, 255}, /* a controlled actuator: magenta             */
};
static const int type_rgb[][3] = {{0, 0, 0}, {0, 160, 0}, {200, 0, 0}};

static const char *cav_sumo_id(struct plant_sumo *ps, int id)
{
    snprintf(ps->vid, sizeof ps->vid, "cav%d", id);
    return ps->vid;
}

/* The gate speed (m/s) at which SUMO's car following passes the flow of
 * the CTM jam, W (P - rho_c) veh/h over both lanes: on each lane a flow q
 * at speed v needs a spacing v/q = s0 + v tau, so v = q s0 / (1 - q tau). */
static double gate_speed_for(const struct plant_sumo *ps, double rho_c,
                             const struct sumo_vtype_info *vt)
{
    const struct params *p = ps->p;
    if (ps->s->opt.gate_speed_ms > 0.0)
        return ps->s->opt.gate_speed_ms;
    /* veh/s per lane: a corridor's densities count per lanes_ref lanes */
    double lanes = ps->corr ? (double)p->lanes_ref : 2.0;
    double q = fmax(0.0, p->w_kmh * (p->p_jam - rho_c)) / lanes / 3600.0;
    double s0 = vt->length_m + vt->min_gap_m;
    double den = 1.0 - q * vt->tau_s;
    double v = den > 0.0 ? q * s0 / den : NET_SPEED_MS;
    return fmin(NET_SPEED_MS, fmax(ps->s->opt.gate_min_speed_ms, v));
}

static int event_cmp(const void *a, const void *b)
{
    double x = ((const struct gate_event *)a)->t_s, y = ((const struct gate_event *)b)->t_s;
    return (x > y) - (x < y);
}

/* Gate speed at plant time t: the lowest of the waves spilling back then. */
static double gate_speed_at(const struct plant_sumo *ps, double t)
{
    double v = NET_SPEED_MS;
    for (int k = 0; k < ps->dr->n_waves; k++) {
        const struct draw_wave *w = &ps->dr->wave[k];
        if (t >= w->start_s - 1e-9 && t < w->start_s + w->spill_s - 1e-9)
            v = fmin(v, ps->gate_speed[k]);
    }
    return v;
}

/* Bin the vehicles on main, list the CAVs, update entered/left. */
static int cav_by_y_desc(const void *a, const void *b)
{
    double x = ((const struct plant_cav *)a)->y_km, y = ((const struct plant_cav *)b)->y_km;
    return (x < y) - (x > y);
}

/* An actuator's gap to its leader and the leader's speed (plant_cav's
 * local view) when the run asked for it (params.read_local_view: its
 * controller acts from it); else, and for the other CAVs, INFINITY and
 * NaN, unread.  getLeader costs 0.2-0.3 % of a libsumo run but 10-12 % of
 * a traci one (docs/SUMO.md), hence only on request. */
static int local_view(struct plant_sumo *ps, struct plant_cav *c)
{
    struct sumo_session *s = ps->s;
    c->gap_m = INFINITY;
    c->leader_v_kmh = NAN;
    if (c->type != CAV_ACTUATOR || !ps->p->read_local_view)
        return CAV_OK;
    double gap = INFINITY, v_lead = NAN;
    if (s->ops->leader(s->h, cav_sumo_id(ps, c->id), LEADER_LOOKAHEAD_M, &gap, &v_lead) != SHIM_OK)
        return CAV_EPLANT;
    c->gap_m = gap;
    c->leader_v_kmh = v_lead * 3.6;
    return CAV_OK;
}

/* Vehicle k of the read v, on a main-line edge that starts at x0_m (m)
 * and whose lane 0 is an acceleration lane when acc: its cell, its CAV
 * entry, entered (a first sight) and its slot into on_next. */
static int read_one(struct plant_sumo *ps, const struct sumo_shim_vehicles *v, int k, double x0_m,
                    int acc, int *n_next, struct diag *d)
{
    const struct params *p = ps->p;
    int n_cells = p->n_cells;
    double x = x0_m + v->pos_m[k];
    int cell = (int)floor(x / ps->cell_m);
    if (cell < 0)
        cell = 0;
    if (cell >= n_cells)
        cell = n_cells - 1;
    ps->rho[cell] += 1.0;
    ps->speed[cell] += v->speed_ms[k] * 3.6;
    long num = v->num[k];
    int slot = -1;
    switch (v->kind[k]) {
    case 'i': slot = (num >= 0 && num < ps->n_init) ? (int)num : -1; break;
    case 'h': slot = (num >= 0 && num < ps->n_h) ? ps->n_init + (int)num : -1; break;
    case 'r': /* an on-ramp vehicle (a corridor) */
        if (ps->corr && num >= 0 && num < ps->corr->n_ramp)
            slot = ps->n_init + ps->n_h + ps->dr->n_cavs + (int)num;
        break;
    case 'c':
        if (num >= 0 && num < ps->dr->n_cavs) {
            slot = ps->n_init + ps->n_h + (int)num;
            struct plant_cav *c = &ps->cavs[ps->n_cavs_on++];
            c->id = (int)num;
            c->type = ps->dr->cav[num].type;
            c->y_km = x / 1000.0;
            if (c->y_km >= p->road_km)
                c->y_km = nextafter(p->road_km, 0.0);
            c->v_kmh = v->speed_ms[k] * 3.6;
            ps->cav_lane[num] = v->lane[k] - acc;
            if (ps->cav_acc)
                ps->cav_acc[num] = acc;
            if (local_view(ps, c) != CAV_OK)
                return plant_fail(ps, d, "reading an actuator's leader");
        }
        break;
    default: break;
    }
    if (slot < 0)
        return CAV_OK; /* not ours (a vehicle added by someone else): counted, not tracked */
    if (ps->state[slot] == 0) {
        ps->state[slot] = 1;
        bool initial = slot < ps->n_init || (v->kind[k] == 'c' && ps->dr->cav[num].time_s < 0.0);
        if (v->kind[k] == 'r') {
            ps->ramp_entered += 1.0;
            ps->merged[ps->corr->ramp_of[num]] += 1.0;
        } else if (!initial) {
            ps->entered += 1.0;
        }
    }
    ps->stamp[slot] = ps->read_no;
    ps->on_next[(*n_next)++] = slot;
    return CAV_OK;
}

/* Bin the vehicles on the main line (main, or a corridor's pieces), list
 * the CAVs, update entered/left (and a corridor's ramp counts). */
static int read_main(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct params *p = ps->p;
    int n_cells = p->n_cells;
    for (int i = 0; i < n_cells; i++)
        ps->rho[i] = ps->speed[i] = 0.0;
    if (s->opt.skip_read)
        return CAV_OK;
    ps->read_no++;
    int n_next = 0;
    ps->n_cavs_on = 0;
    ps->n_main = 0;
    memset(ps->merged, 0, sizeof ps->merged);
    int n_edges = ps->corr ? ps->corr->lay.n : ps->n_edges;
    for (int e = 0; e < n_edges; e++) { /* positions from the upstream end across edges */
        const struct sumo_corridor_piece *pc = ps->corr ? &ps->corr->lay.piece[e] : NULL;
        struct sumo_shim_vehicles v;
        if (s->ops->read_edge(s->h, pc ? pc->id : ps->edge[e], &v) != SHIM_OK)
            return plant_fail(ps, d, "reading the vehicles on main");
        for (int k = 0; k < v.n; k++) {
            int rc =
                read_one(ps, &v, k, pc ? pc->x0_m : ps->edge_x0_m[e], pc ? pc->acc : 0, &n_next, d);
            if (rc != CAV_OK)
                return rc;
        }
        ps->n_main += v.n;
    }
    for (int k = 0; k < ps->n_on; k++) {
        int slot = ps->on[k];
        if (ps->stamp[slot] != ps->read_no && ps->state[slot] == 1) {
            ps->state[slot] = 2;
            if (ps->off_bound && ps->off_bound[slot])
                ps->off_left += 1.0;
            else
                ps->left += 1.0;
        }
    }
    int *tmp = ps->on;
    ps->on = ps->on_next;
    ps->on_next = tmp;
    ps->n_on = n_next;
    double inv_l = 1.0 / p->cell_km;
    for (int i = 0; i < n_cells; i++) {
        ps->speed[i] = ps->rho[i] > 0.0 ? ps->speed[i] / ps->rho[i] : NAN;
        ps->rho[i] *= inv_l;
        if (ps->corr) /* per lanes_ref lanes, as the CTM counts a corridor */
            ps->rho[i] /= corridor_lanes_factor(p, i);
    }
    qsort(ps->cavs, (size_t)ps->n_cavs_on, sizeof *ps->cavs, cav_by_y_desc);
    return CAV_OK;
}

/* A corridor's route for the vehicle of `slot` entering at piece `from`
 * (from an on-ramp when on >= 0): its off-ramp chosen (on-ramp vehicles
 * chose theirs at the start), off_bound marked. */
static void corridor_route_of(struct plant_sumo *ps, int slot, int from, int on, char *route,
                              size_t size)
{
    struct sumo_corridor_run *run = ps->corr;
    int off = on >= 0 ? run->ramp_off[slot - (ps->n_init + ps->n_h + ps->dr->n_cavs)]
                      : sumo_corridor_choose_off(run, ps->p, from);
    const char *edges[SUMO_CORRIDOR_ROUTE_MAX];
    struct sumo_corridor_names names;
    sumo_corridor_route(&run->lay, from, on, off, route, size, edges, &names);
    if (off >= 0 && ps->off_bound)
        ps->off_bound[slot] = 1;
}

/* Hand SUMO a corridor's on-ramp vehicles due before t_to (plant time, s):
 * ids r<k>, inserted at the ramp's start, their routes chosen at the run's start. */
static int add_ramp_arrivals(struct plant_sumo *ps, double t_to, struct diag *d)
{
    struct sumo_session *s = ps->s;
    struct sumo_corridor_run *run = ps->corr;
    char id[32], dep[32], route[32];
    while (ps->next_r < run->n_ramp && run->ramp_t[ps->next_r] < t_to) {
        int k = ps->next_r;
        snprintf(id, sizeof id, "r%d", k);
        snprintf(dep, sizeof dep, "%.3f", ps->t0 + run->ramp_t[k]);
        corridor_route_of(ps, ps->n_init + ps->n_h + ps->dr->n_cavs + k, 0, run->ramp_of[k], route,
                          sizeof route);
        if (s->ops->add_vehicle(s->h, id, route, "human", dep, "first", "base",
                                s->opt.depart_speed) != SHIM_OK)
            return plant_fail(ps, d, "adding an on-ramp vehicle");
        ps->next_r++;
        ps->added++;
    }
    return CAV_OK;
}

/* A corridor's on-ramp vehicles due by plant time t. */
static double ramp_demand_by(const struct plant_sumo *ps, double t)
{
    int lo = 0, hi = ps->corr->n_ramp;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (ps->corr->ramp_t[mid] <= t)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (double)lo;
}

/* The lane a main-line vehicle enters on: SUMO's "best" on the paper's
 * road; on a corridor "free" (the emptiest), since "best" keeps a lane that
 * ends at a lane drop empty from the entry on, and the drop never merges. */
static const char *main_depart_lane(const struct plant_sumo *ps)
{
    return ps->corr ? "free" : "best";
}

/* Hand SUMO the arrivals due in [t_from, t_to) (plant time, s). */
static int add_arrivals(struct plant_sumo *ps, double t_from, double t_to, struct diag *d)
{
    struct sumo_session *s = ps->s;
    char id[32], dep[32];
    (void)t_from;
    const char *dspeed = s->opt.depart_speed;
    while (ps->next_h < ps->n_h && ps->h_time[ps->next_h] < t_to) {
        snprintf(id, sizeof id, "h%d", ps->next_h);
        snprintf(dep, sizeof dep, "%.3f", ps->t0 + ps->h_time[ps->next_h]);
        char route[32] = ROUTE_ID;
        if (ps->corr) /* a corridor: the human's off-ramp, if any (sumo_corridor.h) */
            corridor_route_of(ps, ps->n_init + ps->next_h, 0, -1, route, sizeof route);
        if (s->ops->add_vehicle(s->h, id, route, "human", dep, main_depart_lane(ps), "base",
                                dspeed) != SHIM_OK)
            return plant_fail(ps, d, "adding a vehicle");
        ps->next_h++;
        ps->added++;
    }
    while (ps->next_c < ps->dr->n_cavs && ps->dr->cav[ps->next_c].time_s < t_to) {
        const struct draw_cav *c = &ps->dr->cav[ps->next_c];
        if (c->time_s >= 0.0) { /* initial CAVs were placed at t = 0 */
            snprintf(dep, sizeof dep, "%.3f", ps->t0 + c->time_s);
            if (s->ops->add_vehicle(s->h, cav_sumo_id(ps, ps->next_c), ROUTE_ID,
                                    cav_type_id(c->type), dep, main_depart_lane(ps), "base",
                                    dspeed) != SHIM_OK)
                return plant_fail(ps, d, "adding a CAV");
            ps->added++;
        }
        ps->next_c++;
    }
    return ps->corr ? add_ramp_arrivals(ps, t_to, d) : CAV_OK;
}

/* Demand due by plant time t: arrivals with time <= t. */
static double demand_by(const struct plant_sumo *ps, double t)
{
    /* h_time and the arriving CAVs are sorted; count with a binary search */
    int lo = 0, hi = ps->n_h;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (ps->h_time[mid] <= t)
            lo = mid + 1;
        else
            hi = mid;
    }
    int n = lo;
    for (int k = 0; k < ps->dr->n_cavs; k++)
        if (ps->dr->cav[k].time_s >= 0.0 && ps->dr->cav[k].time_s <= t)
            n++;
    return (double)n;
}

/* The route from the paper's road's segment edge e: ROUTE_ID, "r_main"
 * (the arrivals'), from its first edge; ROUTE_ID<e> from sign edge e > 0. */
static void route_id(int e, char *out, size_t size)
{
    if (e == 0)
        snprintf(out, size, "%s", ROUTE_ID);
    else
        snprintf(out, size, "%s%d", ROUTE_ID, e);
}

/* Add one vehicle of t = 0 at x (m) in lane ln, at the highest speed the
 * gap to its leader in the lane allows (*lead_x, updated). */
static int place_one(struct plant_sumo *ps, const struct sumo_vtype_info *vt,
                     const struct draw_place *pl, int ln, const char *human_id, double *lead_x,
                     const char *route, double x0_m, double *lead_v)
{
    struct sumo_session *s = ps->s;
    double x = pl->x_m;
    if (x - x0_m < vt->length_m + 0.1)
        x = x0_m + vt->length_m + 0.1; /* the front must be a length into the edge */
    double gap = *lead_x - x - vt->length_m - vt->min_gap_m;
    double v = fmin(0.9 * ps->p->v_kmh / 3.6, fmax(0.0, gap / fmax(vt->tau_s, 0.1)));
    if (lead_v) { /* a corridor: also Krauss's safe speed behind the leader's speed */
        double tb = vt->tau_s * vt->decel_ms2;
        if (isfinite(*lead_v))
            v = fmin(v, fmax(0.0, -tb + sqrt(tb * tb + *lead_v * *lead_v +
                                             2.0 * vt->decel_ms2 * fmax(0.0, gap))) -
                            0.1);
        v = fmax(0.0, v);
        *lead_v = v;
    }
    *lead_x = x;
    char sign_route[24];
    if (!ps->corr && ps->n_edges > 1) {
        /* the paper's road with signs: on the sign edge that holds x, by
         * the route that starts there (a position is along a route's first
         * edge); the clamp above keeps the road's start */
        int e = ps->n_edges - 1;
        while (e > 0 && x < ps->edge_x0_m[e])
            e--;
        x0_m = ps->edge_x0_m[e];
        route_id(e, sign_route, sizeof sign_route);
        route = sign_route;
    }
    char pos[32], lane[8], speed[32];
    snprintf(pos, sizeof pos, "%.2f", x - x0_m);
    snprintf(lane, sizeof lane, "%d", ln);
    snprintf(speed, sizeof speed, "%.2f", v);
    const char *vid = human_id, *type = "human";
    if (pl->cav >= 0) {
        vid = cav_sumo_id(ps, pl->cav);
        type = cav_type_id(ps->dr->cav[pl->cav].type);
    }
    if (s->ops->add_vehicle(s->h, vid, route, type, "now", lane, pos, speed) != SHIM_OK)
        return CAV_EPLANT;
    ps->added++;
    return CAV_OK;
}

/* A corridor's vehicle k of t = 0 on the piece holding it, on its route
 * from there, lanes alternating over the piece's through lanes; the
 * vehicles of t = 0 take no off-ramp. */
#define PLACE_LANES_MAX 101
static int place_corridor(struct plant_sumo *ps, const struct sumo_vtype_info *vt,
                          const struct draw_place *pl, int k, const char *human_id, double *lead_x)
{
    const struct sumo_corridor_layout *lay = &ps->corr->lay;
    int e = sumo_corridor_piece_of(lay, pl->x_m);
    const struct sumo_corridor_piece *pc = &lay->piece[e];
    int base = pc->lanes - pc->acc;
    /* lanes that end with the piece (a lane drop after it): none of t = 0
     * closer to their end than it can stop from 0.9 V */
    int go_on = base;
    if (e + 1 < lay->n) {
        const struct sumo_corridor_piece *nx = &lay->piece[e + 1];
        if (nx->lanes - nx->acc < go_on)
            go_on = nx->lanes - nx->acc;
    }
    double v = 0.9 * ps->p->v_kmh / 3.6, stop_m = v * v / (2.0 * fmax(vt->decel_ms2, 0.5)) + 50.0;
    int ln = pc->acc + k % (pc->x1_m - pl->x_m < stop_m ? go_on : base);
    char route[32];
    const char *edges[SUMO_CORRIDOR_ROUTE_MAX];
    struct sumo_corridor_names names;
    sumo_corridor_route(lay, e, -1, -1, route, sizeof route, edges, &names);
    /* the leader is on the same through lane (base lane ln - acc goes on as itself) */
    return place_one(ps, vt, pl, ln, human_id, &lead_x[ln - pc->acc], route, pc->x0_m,
                     &lead_x[PLACE_LANES_MAX + ln - pc->acc]) == CAV_OK
               ? CAV_OK
               : CAV_EPLANT;
}

/* Place the vehicles of t = 0 where the draw puts them
 * (draw_initial_places), lanes alternating along the road.  Speeds: 0.9 V
 * (SUMO rejects the vehicle's own higher desired speed when the gaps are
 * tight), less where the gap to the leader on the same lane needs it
 * (v = gap / tau, Krauss's secure gap). */
static int place_initial(struct plant_sumo *ps, struct diag *d)
{
    struct draw_place *pl;
    int n, n_init;
    if (draw_initial_places(ps->dr, ps->p, &pl, &n, &n_init) != CAV_OK)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory placing vehicles");
    ps->n_init = n_init;
    struct sumo_session *s = ps->s;
    struct sumo_vtype_info vt;
    if (s->ops->vtype_info(s->h, "human", &vt) != SHIM_OK) {
        free(pl);
        return plant_fail(ps, d, "reading the vehicle type 'human'");
    }
    int rc = CAV_OK, hk = 0;
    double lead_x[2 * PLACE_LANES_MAX]; /* per lane: the leader's x, then (a corridor) its speed */
    for (int i = 0; i < 2 * PLACE_LANES_MAX; i++)
        lead_x[i] = i < PLACE_LANES_MAX ? INFINITY : NAN;
    char id[32];
    /* downstream first: each vehicle joins behind the ones placed already */
    for (int k = n - 1; k >= 0 && rc == CAV_OK; k--) {
        if (pl[k].cav < 0)
            snprintf(id, sizeof id, "i%d", n_init - 1 - hk++);
        if (ps->corr)
            rc = place_corridor(ps, &vt, &pl[k], k, id, lead_x);
        else if (place_one(ps, &vt, &pl[k], k % 2, id, &lead_x[k % 2], ROUTE_ID, 0.0, NULL) !=
                 CAV_OK)
            rc = CAV_EPLANT;
        if (rc != CAV_OK)
            rc = plant_fail(ps, d, "placing the initial vehicles");
    }
    free(pl);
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
    if (!p->use_signs) { /* a limit is never ignored */
        for (int k = 0; k < cmd->n_signs; k++)
            if (cmd->limit_kmh[k] < p->v_kmh)
                return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                                "speed-limit signs need the SUMO plant opened for them "
                                "(params.use_signs: the network with one edge per sign)");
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
            return plant_fail(ps, d, "setting a sign's speed limit");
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
        const char *vid = cav_sumo_id(ps, id);
        double u = cmd->u_kmh ? cmd->u_kmh[i] : v_free;
        bool controlled = u < v_free - 1e-9 && isfinite(u);
        if (controlled) {
            if (ps->cav_u[id] < 0.0) {
                if (s->ops->set_speed_mode(s->h, vid, SPEED_MODE_SAFE) != SHIM_OK ||
                    s->ops->set_lane_change_mode(s->h, vid, LC_MODE_KEEP) != SHIM_OK)
                    return plant_fail(ps, d, "taking control of an actuator");
            }
            /* to its lane (params: right or left), asked again every T until
             * it is there; then mode 512 (no own lane changes) keeps it
             * there.  Humans pass on the other lane. */
            int acc = ps->cav_acc ? ps->cav_acc[id] : 0; /* a corridor's acceleration lane */
            if (ps->cav_lane[id] != ps->p->actuator_lane &&
                s->ops->change_lane(s->h, vid, ps->p->actuator_lane + acc,
                                    ps->p->step_s + ps->dt) != SHIM_OK)
                return plant_fail(ps, d, "keeping an actuator in its lane");
            if (fabs(ps->cav_u[id] - u) > 1e-9) {
                if (s->ops->set_speed(s->h, vid, fmax(0.0, u) / 3.6) != SHIM_OK)
                    return plant_fail(ps, d, "setting an actuator's speed");
                ps->cav_u[id] = u;
            }
        } else if (ps->cav_u[id] >= 0.0) {
            if (s->ops->set_speed(s->h, vid, -1.0) != SHIM_OK ||
                s->ops->set_lane_change_mode(s->h, vid, LC_MODE_DEFAULT) != SHIM_OK)
                return plant_fail(ps, d, "releasing an actuator");
            ps->cav_u[id] = -1.0;
        }
        bool sensing = cmd->sensing && cmd->sensing[i];
        enum cav_type t = ps->dr->cav[id].type;
        int col = controlled ? COL_CONTROLLED
                  : sensing  ? (t == CAV_ACTUATOR ? COL_SENSE_ACTUATOR
                                : t == CAV_PROBE  ? COL_SENSE_PROBE
                                                  : COL_SENSE_INACTIVE)
                             : COL_TYPE;
        /* colours only for someone watching (sumo-gui): headless, each
         * would be a round trip under traci for nothing */
        bool watched = s->opt.gui || s->opt.connect_host[0];
        if (watched && col != ps->cav_color[id]) {
            const int *rgb = col == COL_TYPE ? type_rgb[t] : colour_rgb[col];
            if (s->ops->set_color(s->h, vid, rgb[0], rgb[1], rgb[2], 255) != SHIM_OK)
                return plant_fail(ps, d, "colouring a CAV");
            ps->cav_color[id] = col;
        }
    }
    return CAV_OK;
}

static int step_to(struct plant_sumo *ps, double sumo_t, struct diag *d)
{
    struct sumo_session *s = ps->s;
    double now;
    if (s->ops->time(s->h, &now) != SHIM_OK)
        return plant_fail(ps, d, "reading the time");
    if (sumo_t > now + 1e-6 && s->ops->step(s->h, sumo_t) != SHIM_OK)
        return plant_fail(ps, d, "stepping");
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
    int rc = add_arrivals(ps, t, t_next, d);
    if (rc == CAV_OK)
        rc = gui_frames(ps, t, d);
    if (rc != CAV_OK)
        return rc;
    /* gate changes inside the step happen at their own SUMO step */
    while (ps->next_ev < ps->n_ev && ps->ev[ps->next_ev].t_s < t_next - 1e-9) {
        double te = ps->ev[ps->next_ev].t_s;
        double k_steps = ceil(te / ps->dt - 1e-9);
        if ((rc = step_to(ps, ps->t0 + k_steps * ps->dt, d)) != CAV_OK)
            return rc;
        double v = gate_speed_at(ps, te);
        if (fabs(v - ps->gate_now) > 1e-9) {
            if (s->ops->set_edge_max_speed(s->h, GATE_EDGE, v) != SHIM_OK)
                return plant_fail(ps, d, "setting the gate speed");
            ps->gate_now = v;
        }
        ps->next_ev++;
    }
    if (s->ops->step(s->h, ps->t0 + t_next) != SHIM_OK)
        return plant_fail(ps, d, "stepping");
    ps->step++;
    if ((rc = read_main(ps, d)) != CAV_OK)
        return rc;
    ps->demand = demand_by(ps, t_next);
    if (ps->corr) { /* the on-ramps' waiting vehicles count in the TTS, as on the CTM */
        ps->ramp_demand = ramp_demand_by(ps, t_next);
        for (int r = 0; r < ps->corr->lay.n_on; r++)
            ps->merged_vehh[r] = ps->merged[r] * 3600.0 / p->step_s;
        ps->tts += p->step_s / 3600.0 *
                   ((ps->demand - ps->entered) + (ps->ramp_demand - ps->ramp_entered) + ps->n_main);
        return CAV_OK;
    }
    ps->tts += p->step_s / 3600.0 * ((ps->demand - ps->entered) + ps->n_main);
    return CAV_OK;
}

static void sumo_destroy(void *impl)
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

static const struct plant_ops plant_sumo_ops = {
    "sumo", sumo_observe, sumo_command, sumo_advance, sumo_destroy,
};

/* The plant's arrays for (p, dr) and its humans' arrivals; CAV_ENOMEM. */
static int plant_alloc(struct plant_sumo *ps)
{
    const struct draw *dr = ps->dr;
    int n_cells = ps->p->n_cells;
    ps->rho = calloc((size_t)n_cells, sizeof *ps->rho);
    ps->speed = calloc((size_t)n_cells, sizeof *ps->speed);
    ps->cavs = calloc((size_t)dr->n_cavs + 1, sizeof *ps->cavs);
    ps->cav_u = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_u);
    ps->cav_color = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_color);
    ps->cav_lane = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_lane);
    if (!ps->rho || !ps->speed || !ps->cavs || !ps->cav_u || !ps->cav_color || !ps->cav_lane ||
        draw_human_arrivals(dr, ps->p, &ps->h_time, &ps->n_h) != CAV_OK)
        return CAV_ENOMEM;
    for (int k = 0; k < dr->n_cavs; k++) {
        ps->cav_u[k] = -1.0;
        ps->cav_color[k] = COL_TYPE;
        ps->cav_lane[k] = -1;
    }
    return CAV_OK;
}

/* Fuel and CO2 metered on the road: a corridor's pieces and on-ramps, the
 * paper's road ("main") or its sign edges.  A shim status. */
static int meter(struct plant_sumo *ps)
{
    const struct sumo_session *s = ps->s;
    if (!ps->corr)
        return s->ops->meter_edges(s->h, ps->edge_ptr, ps->n_edges);
    const char *ids[SUMO_CORRIDOR_METER_MAX];
    for (int k = 0; k < ps->corr->n_meter; k++)
        ids[k] = ps->corr->meter[k];
    return s->ops->meter_edges(s->h, ids, ps->corr->n_meter);
}

/* The paper's road's segment edges: "main", or with signs main0 ..
 * main<n-1> from k s (sumo_net.h); then the route's gate and exit.  CAV_ENOMEM. */
static int edges_alloc(struct plant_sumo *ps)
{
    const struct params *p = ps->p;
    int n = p->use_signs ? params_n_signs(p) : 1;
    ps->n_edges = n;
    ps->edge = calloc((size_t)n, sizeof *ps->edge);
    ps->edge_ptr = calloc((size_t)n + 2, sizeof *ps->edge_ptr);
    ps->edge_x0_m = calloc((size_t)n, sizeof *ps->edge_x0_m);
    ps->edge_ms = calloc((size_t)n, sizeof *ps->edge_ms);
    if (!ps->edge || !ps->edge_ptr || !ps->edge_x0_m || !ps->edge_ms)
        return CAV_ENOMEM;
    for (int k = 0; k < n; k++) {
        if (p->use_signs)
            sumo_net_sign_edge(k, ps->edge[k], sizeof ps->edge[k]);
        else
            snprintf(ps->edge[k], sizeof ps->edge[k], "%s", MAIN_EDGE);
        ps->edge_ptr[k] = ps->edge[k];
        ps->edge_x0_m[k] = k * p->vsl_sign_spacing_km * 1000.0;
        ps->edge_ms[k] = NET_SPEED_MS;
    }
    ps->edge_ptr[n] = GATE_EDGE;
    ps->edge_ptr[n + 1] = EXIT_EDGE;
    return CAV_OK;
}

/* The network of a run with signs: cavsim's own, one edge per sign, built
 * beside the default one (sumo_net_for_signs) into f->net. */
static int signs_net(const struct sumo_options *o, const struct params *p, struct sumo_run_files *f,
                     struct diag *d)
{
    if (o->net_given)
        return diag_set(d, CAV_EINVAL, o->net_path, 0, "sumo-net",
                        "controller %s shows speed-limit signs, which need cavsim's network with "
                        "one edge per sign: leave out --sumo-net",
                        p->controller);
    if (sumo_net_n_signs(p->road_km, p->vsl_sign_spacing_km) != params_n_signs(p))
        return diag_set(d, CAV_EINVAL, NULL, 0, "vsl_sign_spacing_km",
                        "the network's signs do not match the scenario's"); /* defensive */
    return sumo_net_for_signs(o->net_path, p->road_km, p->vsl_sign_spacing_km, f->net,
                              sizeof f->net, d);
}

/* A corridor's run: its layout, on-ramp arrivals, the CAVs' lane offsets. */
static int corridor_alloc(struct plant_sumo *ps)
{
    ps->corr = calloc(1, sizeof *ps->corr);
    if (!ps->corr || sumo_corridor_run_init(ps->corr, ps->p) != CAV_OK)
        return CAV_ENOMEM;
    ps->cav_acc = calloc((size_t)ps->dr->n_cavs + 1, sizeof *ps->cav_acc);
    return ps->cav_acc ? CAV_OK : CAV_ENOMEM;
}

/* The per-vehicle arrays, once the vehicles of t = 0 are counted. */
static int slots_alloc(struct plant_sumo *ps)
{
    int n_slots = slots(ps);
    ps->state = calloc((size_t)n_slots + 1, 1);
    ps->stamp = calloc((size_t)n_slots + 1, sizeof *ps->stamp);
    ps->on = malloc(((size_t)n_slots + 1) * sizeof *ps->on);
    ps->on_next = malloc(((size_t)n_slots + 1) * sizeof *ps->on_next);
    if (ps->corr && !(ps->off_bound = calloc((size_t)n_slots + 1, 1)))
        return CAV_ENOMEM;
    return ps->state && ps->stamp && ps->on && ps->on_next ? CAV_OK : CAV_ENOMEM;
}

/* Reload the session's SUMO with the run's options a, or start one. */
static int session_run(struct plant_sumo *ps, const struct sumo_args *a, const char *net,
                       struct diag *d)
{
    struct sumo_session *s = ps->s;
    if (s->h)
        return s->ops->load(s->h, a->argv, a->argc) == SHIM_OK
                   ? CAV_OK
                   : plant_fail(ps, d, "loading the run");
    char err[600];
    const char *bin = s->opt.binary[0] ? s->opt.binary : s->opt.gui ? "sumo-gui" : "sumo";
    struct sumo_shim_start st = {bin, s->opt.connect_host[0] ? s->opt.connect_host : NULL,
                                 s->opt.connect_port, a->argv, a->argc};
    if (s->ops->open(&s->h, &st, err, sizeof err) == SHIM_OK)
        return CAV_OK;
    s->h = NULL;
    if (s->opt.connect_host[0])
        return diag_set(d, CAV_EPLANT, NULL, 0, "sumo-connect",
                        "cannot use the SUMO at %s:%d: %s (a sumo or sumo-gui started "
                        "with --remote-port serves one cavsim command: start it again)",
                        s->opt.connect_host, s->opt.connect_port, err);
    return diag_set(d, CAV_EPLANT, net, 0, NULL, "SUMO (%s) did not start: %s", s->ops->name, err);
}

static int waves_setup(struct plant_sumo *ps, struct diag *d);

/* A corridor's run: each piece as long as the layout says (the network is
 * the corridor's), every route its vehicles take, the waves. */
static int corridor_setup(struct plant_sumo *ps, const char *net, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct sumo_corridor_layout *lay = &ps->corr->lay;
    for (int k = 0; k < lay->n; k++) {
        char lane[32];
        double len = 0.0, want = lay->piece[k].x1_m - lay->piece[k].x0_m;
        snprintf(lane, sizeof lane, "%s_0", lay->piece[k].id);
        if (s->ops->lane_length(s->h, lane, &len) != SHIM_OK)
            return plant_fail(ps, d, "finding the corridor's edges in the network");
        if (fabs(len - want) > 0.5)
            return diag_set(d, CAV_EINVAL, net, 0, "section_km",
                            "the SUMO network's edge '%s' is %.1f m long, the corridor's piece "
                            "%.1f m (leave out --sumo-net: the network follows the corridor)",
                            lay->piece[k].id, len, want);
    }
    const char *edges[SUMO_CORRIDOR_ROUTE_MAX];
    struct sumo_corridor_names names;
    char id[32];
    /* from every piece (the vehicles of t = 0), to every off-ramp, from every on-ramp */
    for (int from = 0; from < lay->n; from++) {
        int n = sumo_corridor_route(lay, from, -1, -1, id, sizeof id, edges, &names);
        if (s->ops->add_route(s->h, id, edges, n) != SHIM_OK)
            return plant_fail(ps, d, "adding the corridor's routes");
    }
    for (int on = -1; on < lay->n_on; on++)
        for (int off = -1; off < lay->n_off; off++) {
            int from = on >= 0 ? lay->on_piece[on] : 0;
            if ((on < 0 && off < 0) || (off >= 0 && lay->off_piece[off] < from))
                continue;
            int n = sumo_corridor_route(lay, from, on, off, id, sizeof id, edges, &names);
            if (s->ops->add_route(s->h, id, edges, n) != SHIM_OK)
                return plant_fail(ps, d, "adding the corridor's routes");
        }
    return waves_setup(ps, d);
}

/* The paper's road's network is ours: the segment's edges as long as the
 * scenario says ('main' as long as the road; with signs, edge k from k s
 * to min((k + 1) s, l)). */
static int check_edges(struct plant_sumo *ps, const char *net, struct diag *d)
{
    struct sumo_session *s = ps->s;
    double road_m = ps->p->road_km * 1000.0;
    for (int k = 0; k < ps->n_edges; k++) {
        char lane[EDGE_ID_MAX + 8];
        snprintf(lane, sizeof lane, "%s_0", ps->edge[k]);
        double len_m = 0.0;
        if (s->ops->lane_length(s->h, lane, &len_m) != SHIM_OK) {
            char what[EDGE_ID_MAX + 48];
            snprintf(what, sizeof what, "finding the edge '%s' in the network", ps->edge[k]);
            return plant_fail(ps, d, what);
        }
        double want = (k + 1 < ps->n_edges ? ps->edge_x0_m[k + 1] : road_m) - ps->edge_x0_m[k];
        if (fabs(len_m - want) > 0.5 && ps->n_edges == 1)
            return diag_set(d, CAV_EINVAL, net, 0, "road_km",
                            "the SUMO network's segment 'main' is %.1f m long, the scenario's "
                            "road %.1f m (leave out --sumo-net: the network follows road_km)",
                            len_m, road_m);
        if (fabs(len_m - want) > 0.5)
            return diag_set(d, CAV_EINVAL, net, 0, "vsl_sign_spacing_km",
                            "the SUMO network's sign edge '%s' is %.1f m long, expected %.1f m "
                            "(remove the cached network to rebuild it)",
                            ps->edge[k], len_m, want);
    }
    return CAV_OK;
}

/* The loaded run: the read method, a check that the network is ours (main
 * as long as the segment), the route, the waves' gate speeds and events. */
static int run_setup(struct plant_sumo *ps, const char *net, struct diag *d)
{
    struct sumo_session *s = ps->s;
    if (s->ops->set_read_method(s->h, (enum sumo_shim_read_method)s->opt.read_method) != SHIM_OK)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "unknown read method %d", s->opt.read_method);
    if (ps->corr)
        return corridor_setup(ps, net, d);
    int rc = check_edges(ps, net, d);
    if (rc != CAV_OK)
        return rc;
    if (s->ops->add_route(s->h, ROUTE_ID, ps->edge_ptr, ps->n_edges + 2) != SHIM_OK)
        return plant_fail(ps, d, "setting up the run (vehicle type 'human', route)");
    for (int e = 1; e < ps->n_edges; e++) { /* the vehicles of t = 0 on later sign edges */
        char route[24];
        route_id(e, route, sizeof route);
        if (s->ops->add_route(s->h, route, ps->edge_ptr + e, ps->n_edges + 2 - e) != SHIM_OK)
            return plant_fail(ps, d, "setting up the run (the sign edges' routes)");
    }
    return waves_setup(ps, d);
}

/* The waves' gate speeds and events. */
static int waves_setup(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct draw *dr = ps->dr;
    struct sumo_vtype_info vt;
    if (s->ops->vtype_info(s->h, "human", &vt) != SHIM_OK)
        return plant_fail(ps, d, "setting up the run (vehicle type 'human', route)");
    for (int k = 0; k < dr->n_waves; k++) {
        ps->gate_speed[k] = gate_speed_for(ps, dr->wave[k].rho_c, &vt);
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s;
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s + dr->wave[k].spill_s;
    }
    qsort(ps->ev, (size_t)ps->n_ev, sizeof ps->ev[0], event_cmp);
    return CAV_OK;
}

/* Plant time 0, once the vehicles of t = 0 are added: one SUMO step
 * inserts them, the first read, fuel and CO2 metered from then on, the
 * view, the check that SUMO placed them all, the waves that start at 0. */
static int run_begin(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    int rc;
    if (slots_alloc(ps) != CAV_OK)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
    if (s->ops->step(s->h, ps->t0) != SHIM_OK)
        return plant_fail(ps, d, "the first step");
    if ((rc = read_main(ps, d)) != CAV_OK)
        return rc;
    if (meter(ps) != SHIM_OK)
        return plant_fail(ps, d, "metering fuel and CO2 on the main line");
    if ((rc = gui_prepare(ps, d)) != CAV_OK)
        return rc;
    if (!s->opt.skip_read && ps->n_main != ps->added)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL,
                        "SUMO placed %d of the %d vehicles of t = 0 (initial densities too high "
                        "for its car following?)",
                        ps->n_main, ps->added);
    ps->demand = demand_by(ps, 0.0);
    while (ps->next_ev < ps->n_ev && ps->ev[ps->next_ev].t_s <= 1e-9) {
        double v = gate_speed_at(ps, 0.0);
        if (fabs(v - ps->gate_now) > 1e-9) {
            if (s->ops->set_edge_max_speed(s->h, GATE_EDGE, v) != SHIM_OK)
                return plant_fail(ps, d, "setting the gate speed");
            ps->gate_now = v;
        }
        ps->next_ev++;
    }
    return CAV_OK;
}

static int plant_sumo_open(void *ctx, const struct params *p, const struct draw *dr,
                           struct plant *out, struct diag *d)
{
    struct sumo_session *s = ctx;
    if (s->busy)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                        "a SUMO plant of this factory is still open (one SUMO per process)");
    double ratio = p->step_s / s->opt.step_length_s;
    if (fabs(ratio - floor(ratio + 0.5)) > 1e-6 || ratio < 0.999)
        return diag_set(d, CAV_EINVAL, NULL, 0, "step_s",
                        "T = %g s is not a multiple of the SUMO step %g s", p->step_s,
                        s->opt.step_length_s);
    struct sumo_run_files f;
    int rc = plant_sumo_check_signs(p, p->use_signs != 0, d); /* before any file is made */
    if (rc == CAV_OK)
        rc = sumo_run_files(&s->opt, p->road_km, s->label, &f, d);
    if (rc == CAV_OK && corridor_active(p) && !s->opt.net_given) /* the corridor's own network */
        rc = sumo_corridor_net_for(s->opt.net_path, p, f.net, sizeof f.net, d);
    if (rc == CAV_OK && p->use_signs)
        rc = signs_net(&s->opt, p, &f, d);
    if (rc != CAV_OK)
        return rc;
    struct plant_sumo *ps = calloc(1, sizeof *ps);
    if (!ps)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
    ps->s = s;
    ps->p = p;
    ps->dr = dr;
    ps->dt = s->opt.step_length_s;
    ps->t0 = ps->dt;
    ps->cell_m = p->cell_km * 1000.0;
    ps->gate_now = NET_SPEED_MS;
    snprintf(ps->out_dir, sizeof ps->out_dir, "%s", f.out_dir);
    snprintf(ps->shots_dir, sizeof ps->shots_dir, "%s", f.shots_dir);
    struct sumo_args ra;
    if (plant_alloc(ps) != CAV_OK || edges_alloc(ps) != CAV_OK ||
        (corridor_active(p) && corridor_alloc(ps) != CAV_OK)) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
        goto fail;
    }
    s->busy = true;
    if ((rc = sumo_args_build(&ra, &s->opt, p, dr, &f, d)) != CAV_OK ||
        (rc = session_run(ps, &ra, f.net, d)) != CAV_OK ||
        (rc = run_setup(ps, f.net, d)) != CAV_OK || (rc = place_initial(ps, d)) != CAV_OK ||
        (rc = run_begin(ps, d)) != CAV_OK)
        goto fail;
    out->ops = &plant_sumo_ops;
    out->impl = ps;
    return CAV_OK;
fail:
    sumo_destroy(ps);
    return rc;
}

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
            return plant_fail(ps, d, "counting on the ramps");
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
        return plant_fail(ps, d, "counting");
    c->added = ps->added;
    c->on_main = ps->n_main;
    c->on_rest = n_gate + n_exit;
    c->pending = sc.pending;
    c->not_due = sc.min_expected - sc.running - sc.pending;
    c->arrived = ps->added - sc.min_expected;
    return ps->corr ? corridor_counts(ps, c, d) : CAV_OK;
}

/* ---- the factory ---------------------------------------------------------- */

static int plant_sumo_label(void *ctx, const char *label, struct diag *d)
{
    struct sumo_session *s = ctx;
    if (strlen(label) >= sizeof s->label)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "run label too long");
    snprintf(s->label, sizeof s->label, "%s", label);
    return CAV_OK;
}

int plant_sumo_factory_init(struct plant_factory *pf, const struct sumo_options *opt,
                            struct diag *d)
{
    memset(pf, 0, sizeof *pf);
    if (!(opt->step_length_s > 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-step", "the SUMO step must be positive");
    if (opt->connect_host[0] && opt->backend != SUMO_BACKEND_TRACI)
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-connect",
                        "connecting to a running SUMO needs the traci backend");
    const struct sumo_shim_ops *ops;
    int rc = sumo_load_shim(opt->backend, &ops, d);
    if (rc != CAV_OK)
        return rc;
    struct sumo_session *s = calloc(1, sizeof *s);
    if (!s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    s->opt = *opt;
    s->ops = ops;
    pf->name = "sumo";
    pf->has_local_view = true;
    pf->open = plant_sumo_open;
    pf->ctx = s;
    pf->label = plant_sumo_label;
    return CAV_OK;
}

void plant_sumo_factory_release(struct plant_factory *pf)
{
    if (!pf || !pf->ctx)
        return;
    struct sumo_session *s = pf->ctx;
    session_drop(s);
    free(s);
    pf->ctx = NULL;
}

long plant_sumo_server_pid(const struct plant_factory *pf)
{
    const struct sumo_session *s = pf->ctx;
    return s && s->h ? s->ops->server_pid(s->h) : 0;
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
    int rc = pf->open(pf->ctx, p, dr, &pl, d);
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
