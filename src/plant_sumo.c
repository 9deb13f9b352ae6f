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
#include "plant_sumo.h"

#include <errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "safefile.h"
#include "sumo_load.h"
#include "sumo_net.h"
#include "sumo_shim.h"

#define NET_SPEED_MS 27.78 /* speed limit of every edge in sumo_net/freeway.edg.xml */
#define MAIN_EDGE "main"
#define GATE_EDGE "gate"
#define EXIT_EDGE "exit"
#define ROUTE_ID "r_main"
#define LC_MODE_DEFAULT 1621 /* SUMO's default lane-change mode              */
#define LC_MODE_KEEP 512     /* no own lane changes; others' gaps respected  */
#define SPEED_MODE_SAFE 31   /* SUMO's default: safe speed, accel/decel limits */
#define MAX_ARGS 96

/* ---- options ------------------------------------------------------------ */

void sumo_options_default(struct sumo_options *o)
{
    memset(o, 0, sizeof *o);
    o->backend = SUMO_BACKEND_LIBSUMO;
    snprintf(o->net_path, sizeof o->net_path, "build/sumo/freeway.net.xml");
    o->connect_port = 0;
    o->step_length_s = 0.6;
    snprintf(o->depart_speed, sizeof o->depart_speed, "avg");
    o->gate_min_speed_ms = 0.5;
    o->gate_speed_ms = 0.01; /* closed: see docs/SUMO.md, "How waves are started" */
    o->shots_every_s = SUMO_SHOTS_EVERY_S;
}

static const char *const output_name[] = {"fcd", "tripinfo", "emissions", "edgedata", "summary"};
#define N_OUTPUTS ((int)(sizeof output_name / sizeof output_name[0]))

/* "fcd,tripinfo" -> SUMO_OUT_* bits; "" or "none" -> 0. */
static int parse_outputs(const char *value, unsigned *bits, struct diag *d)
{
    *bits = 0;
    if (!value)
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output", "needs a value");
    if (strcmp(value, "none") == 0)
        return CAV_OK;
    const char *p = value;
    while (*p) {
        size_t n = strcspn(p, ",");
        int k = 0;
        while (k < N_OUTPUTS &&
               !(strlen(output_name[k]) == n && strncmp(p, output_name[k], n) == 0))
            k++;
        if (k == N_OUTPUTS)
            return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output",
                            "unknown output '%.*s' (" SUMO_OUTPUT_NAMES ")", (int)n, p);
        *bits |= 1u << k;
        p += n;
        if (*p == ',')
            p++;
    }
    return CAV_OK;
}

/* "DIR" or "DIR:EVERY_S" (EVERY_S > 0, s). */
static int parse_shots(struct sumo_options *o, const char *value, struct diag *d)
{
    if (!value || !value[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots", "needs DIR[:EVERY_S]");
    const char *colon = strrchr(value, ':');
    size_t n = colon ? (size_t)(colon - value) : strlen(value);
    double every = SUMO_SHOTS_EVERY_S;
    if (colon) {
        char *end = NULL;
        errno = 0;
        every = strtod(colon + 1, &end);
        if (end == colon + 1 || *end || errno || !(every > 0.0 && every <= 86400.0))
            return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots",
                            "'%s' is not DIR:EVERY_S with EVERY_S in (0, 86400] s", value);
    }
    if (n == 0 || n >= sizeof o->shots_root)
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots", "'%s': empty or too long a DIR",
                        value);
    memcpy(o->shots_root, value, n);
    o->shots_root[n] = '\0';
    o->shots_every_s = every;
    o->gui = true;
    o->backend = SUMO_BACKEND_TRACI;
    return CAV_OK;
}

static int copy_opt(char *dst, size_t size, const char *key, const char *value, struct diag *d)
{
    if (!value)
        return diag_set(d, CAV_EINVAL, NULL, 0, key, "needs a value");
    if (strlen(value) >= size)
        return diag_set(d, CAV_EINVAL, NULL, 0, key, "value longer than %zu characters", size - 1);
    memcpy(dst, value, strlen(value) + 1);
    return CAV_OK;
}

int sumo_options_set(struct sumo_options *o, const char *key, const char *value, struct diag *d)
{
    if (strcmp(key, "sumo-backend") == 0) {
        if (value && strcmp(value, "libsumo") == 0)
            o->backend = SUMO_BACKEND_LIBSUMO;
        else if (value && strcmp(value, "traci") == 0)
            o->backend = SUMO_BACKEND_TRACI;
        else
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not libsumo or traci",
                            value ? value : "");
        return CAV_OK;
    }
    if (strcmp(key, "sumo-net") == 0) {
        o->net_given = true;
        return copy_opt(o->net_path, sizeof o->net_path, key, value, d);
    }
    if (strcmp(key, "sumo-output") == 0)
        return parse_outputs(value, &o->outputs, d);
    if (strcmp(key, "screenshots") == 0)
        return parse_shots(o, value, d);
    if (strcmp(key, "sumo-vtypes") == 0)
        return copy_opt(o->vtypes_path, sizeof o->vtypes_path, key, value, d);
    if (strcmp(key, "sumo-binary") == 0)
        return copy_opt(o->binary, sizeof o->binary, key, value, d);
    if (strcmp(key, "sumo-args") == 0)
        return copy_opt(o->extra_args, sizeof o->extra_args, key, value, d);
    if (strcmp(key, "sumo-depart-speed") == 0)
        return copy_opt(o->depart_speed, sizeof o->depart_speed, key, value, d);
    if (strcmp(key, "gui") == 0) {
        if (!value || strcmp(value, "1") == 0 || strcmp(value, "true") == 0)
            o->gui = true;
        else if (strcmp(value, "0") == 0 || strcmp(value, "false") == 0)
            o->gui = false;
        else
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not 0 or 1", value);
        if (o->gui)
            o->backend = SUMO_BACKEND_TRACI;
        return CAV_OK;
    }
    if (strcmp(key, "sumo-step") == 0 || strcmp(key, "sumo-gate-speed") == 0) {
        bool step = strcmp(key, "sumo-step") == 0;
        char *end = NULL;
        errno = 0;
        double v = value ? strtod(value, &end) : 0.0;
        double lo = step ? 0.01 : 0.0, hi = step ? 10.0 : 50.0;
        if (!value || end == value || *end || errno || !(v >= lo && v <= hi))
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not a number in [%g, %g]",
                            value ? value : "", lo, hi);
        if (step)
            o->step_length_s = v;
        else
            o->gate_speed_ms = v;
        return CAV_OK;
    }
    if (strcmp(key, "sumo-connect") == 0) {
        const char *colon = value ? strrchr(value, ':') : NULL;
        char *end = NULL;
        long port = colon ? strtol(colon + 1, &end, 10) : 0;
        if (!colon || colon == value || !end || *end || port < 1 || port > 65535 ||
            (size_t)(colon - value) >= sizeof o->connect_host)
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not HOST:PORT",
                            value ? value : "");
        memcpy(o->connect_host, value, (size_t)(colon - value));
        o->connect_host[colon - value] = '\0';
        o->connect_port = (int)port;
        o->backend = SUMO_BACKEND_TRACI;
        return CAV_OK;
    }
    return diag_set(d, CAV_EINVAL, NULL, 0, key, "unknown SUMO option");
}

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
    /* counters */
    int added;
    double demand, entered, left, tts;
    int n_main;
    char vid[32];
    /* SUMO's own files and sumo-gui frames of this run */
    char out_dir[SUMO_PATH_MAX];   /* "" : no --sumo-output */
    char shots_dir[SUMO_PATH_MAX]; /* "" : no --screenshots */
    double next_shot_s;            /* plant time of the next frame, s */
};

static int slots(const struct plant_sumo *ps)
{
    return ps->n_init + ps->n_h + ps->dr->n_cavs;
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

static uint64_t mix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

/*
 * Human arrival times on [0, t_sim): a Poisson process of rate
 * max(0, q_in(t) - V/G) (veh/h), drawn by inverting its cumulative
 * intensity, so a change of the rate moves arrivals instead of reshuffling
 * them.  Own generator stream, seeded from the draw's seed.
 */
static int draw_humans(struct plant_sumo *ps)
{
    const struct params *p = ps->p;
    const struct draw *dr = ps->dr;
    double t_end = p->duration_h * 3600.0;
    double cav_vehh = p->gap_km > 0.0 ? p->v_kmh / p->gap_km : 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (!r)
        return CAV_ENOMEM;
    gsl_rng_set(r, (unsigned long)mix64(dr->seed ^ 0x48554d414e530000ULL));
    int cap = 1024, n = 0;
    double *t_arr = malloc((size_t)cap * sizeof *t_arr);
    if (!t_arr) {
        gsl_rng_free(r);
        return CAV_ENOMEM;
    }
    double t = 0.0, need = gsl_ran_exponential(r, 1.0);
    while (t < t_end) {
        int b = (int)floor(t / dr->block_s + 1e-12);
        double end = fmin((b + 1) * dr->block_s, t_end);
        if (end <= t)
            end = fmin(t + dr->block_s, t_end); /* guard against rounding at a block edge */
        double rate = fmax(0.0, draw_inflow(dr, t) - cav_vehh) / 3600.0;
        if (rate * (end - t) >= need) {
            t += need / rate;
            if (t >= t_end)
                break;
            if (n == cap) {
                cap *= 2;
                double *g = realloc(t_arr, (size_t)cap * sizeof *g);
                if (!g) {
                    free(t_arr);
                    gsl_rng_free(r);
                    return CAV_ENOMEM;
                }
                t_arr = g;
            }
            t_arr[n++] = t;
            need = gsl_ran_exponential(r, 1.0);
        } else {
            need -= rate * (end - t);
            t = end;
        }
    }
    gsl_rng_free(r);
    ps->h_time = t_arr;
    ps->n_h = n;
    return CAV_OK;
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
    double q = fmax(0.0, p->w_kmh * (p->p_jam - rho_c)) / 2.0 / 3600.0; /* veh/s per lane */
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

static int read_main(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct params *p = ps->p;
    int n_cells = p->n_cells;
    for (int i = 0; i < n_cells; i++)
        ps->rho[i] = ps->speed[i] = 0.0;
    if (s->opt.skip_read)
        return CAV_OK;
    struct sumo_shim_vehicles v;
    if (s->ops->read_edge(s->h, MAIN_EDGE, &v) != SHIM_OK)
        return plant_fail(ps, d, "reading the vehicles on main");
    ps->read_no++;
    int n_next = 0;
    ps->n_cavs_on = 0;
    for (int k = 0; k < v.n; k++) {
        int cell = (int)floor(v.pos_m[k] / ps->cell_m);
        if (cell < 0)
            cell = 0;
        if (cell >= n_cells)
            cell = n_cells - 1;
        ps->rho[cell] += 1.0;
        ps->speed[cell] += v.speed_ms[k] * 3.6;
        long num = v.num[k];
        int slot = -1;
        switch (v.kind[k]) {
        case 'i': slot = (num >= 0 && num < ps->n_init) ? (int)num : -1; break;
        case 'h': slot = (num >= 0 && num < ps->n_h) ? ps->n_init + (int)num : -1; break;
        case 'c':
            if (num >= 0 && num < ps->dr->n_cavs) {
                slot = ps->n_init + ps->n_h + (int)num;
                struct plant_cav *c = &ps->cavs[ps->n_cavs_on++];
                c->id = (int)num;
                c->type = ps->dr->cav[num].type;
                c->y_km = v.pos_m[k] / 1000.0;
                if (c->y_km >= p->road_km)
                    c->y_km = nextafter(p->road_km, 0.0);
                c->v_kmh = v.speed_ms[k] * 3.6;
                ps->cav_lane[num] = v.lane[k];
            }
            break;
        default: break;
        }
        if (slot < 0)
            continue; /* not ours (a vehicle added by someone else): counted, not tracked */
        if (ps->state[slot] == 0) {
            ps->state[slot] = 1;
            bool initial = slot < ps->n_init || (v.kind[k] == 'c' && ps->dr->cav[num].time_s < 0.0);
            if (!initial)
                ps->entered += 1.0;
        }
        ps->stamp[slot] = ps->read_no;
        ps->on_next[n_next++] = slot;
    }
    for (int k = 0; k < ps->n_on; k++) {
        int slot = ps->on[k];
        if (ps->stamp[slot] != ps->read_no && ps->state[slot] == 1) {
            ps->state[slot] = 2;
            ps->left += 1.0;
        }
    }
    int *tmp = ps->on;
    ps->on = ps->on_next;
    ps->on_next = tmp;
    ps->n_on = n_next;
    ps->n_main = v.n;
    double inv_l = 1.0 / p->cell_km;
    for (int i = 0; i < n_cells; i++) {
        ps->speed[i] = ps->rho[i] > 0.0 ? ps->speed[i] / ps->rho[i] : NAN;
        ps->rho[i] *= inv_l;
    }
    qsort(ps->cavs, (size_t)ps->n_cavs_on, sizeof *ps->cavs, cav_by_y_desc);
    return CAV_OK;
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
        if (s->ops->add_vehicle(s->h, id, ROUTE_ID, "human", dep, "best", "base", dspeed) !=
            SHIM_OK)
            return plant_fail(ps, d, "adding a vehicle");
        ps->next_h++;
        ps->added++;
    }
    while (ps->next_c < ps->dr->n_cavs && ps->dr->cav[ps->next_c].time_s < t_to) {
        const struct draw_cav *c = &ps->dr->cav[ps->next_c];
        if (c->time_s >= 0.0) { /* initial CAVs were placed at t = 0 */
            snprintf(dep, sizeof dep, "%.3f", ps->t0 + c->time_s);
            if (s->ops->add_vehicle(s->h, cav_sumo_id(ps, ps->next_c), ROUTE_ID,
                                    cav_type_id(c->type), dep, "best", "base", dspeed) != SHIM_OK)
                return plant_fail(ps, d, "adding a CAV");
            ps->added++;
        }
        ps->next_c++;
    }
    return CAV_OK;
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

/* Place the vehicles of t = 0: cell i holds round(rho0_i L) vehicles (the
 * rounding carried on), at evenly spaced slots; the draw's initial CAVs of
 * the cell take the slots nearest their y0 in order (so a CAV moves by less
 * than one slot, never out of its cell, and two CAVs drawn a metre apart do
 * not collide), humans the rest.  Lanes alternate along the road. */
struct place {
    double x_m;
    int cav; /* draw index, or -1 for a human */
};

static int place_cmp(const void *a, const void *b)
{
    double x = ((const struct place *)a)->x_m, y = ((const struct place *)b)->x_m;
    return (x > y) - (x < y);
}

static int place_initial(struct plant_sumo *ps, struct diag *d)
{
    const struct params *p = ps->p;
    const struct draw *dr = ps->dr;
    int n_cells = p->n_cells;
    /* initial CAVs sorted by position (the draw lists them downstream first) */
    struct place *cv = malloc(((size_t)dr->n_cavs + 1) * sizeof *cv);
    int cap = n_cells * 8 + dr->n_cavs + 16;
    struct place *pl = malloc((size_t)cap * sizeof *pl);
    if (!cv || !pl) {
        free(cv);
        free(pl);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory placing vehicles");
    }
    int nc = 0;
    for (int k = 0; k < dr->n_cavs; k++) {
        double x = dr->cav[k].y0_km * 1000.0;
        if (dr->cav[k].time_s < 0.0 && x >= 0.0 && x < n_cells * ps->cell_m)
            cv[nc++] = (struct place){x, k};
    }
    qsort(cv, (size_t)nc, sizeof *cv, place_cmp);
    int n = 0, kc = 0;
    double carry = 0.0;
    for (int i = 0; i < n_cells; i++) {
        int c0 = kc;
        while (kc < nc && (int)floor(cv[kc].x_m / ps->cell_m) <= i)
            kc++;
        int c = kc - c0;
        double want = dr->rho0[i] * p->cell_km + carry;
        int total = (int)floor(want + 0.5);
        carry = want - total;
        int m = total > c ? total : c;
        if (n + m > cap) {
            cap = 2 * (n + m);
            struct place *g = realloc(pl, (size_t)cap * sizeof *g);
            if (!g) {
                free(cv);
                free(pl);
                return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory placing vehicles");
            }
            pl = g;
        }
        int last = -1;
        for (int j = 0; j < m; j++)
            pl[n + j] = (struct place){(i + (j + 0.5) / m) * ps->cell_m, -1};
        for (int q = 0; q < c; q++) {
            double frac = cv[c0 + q].x_m / ps->cell_m - i;
            int slot = (int)floor(frac * m);
            if (slot <= last)
                slot = last + 1;
            if (slot > m - (c - q))
                slot = m - (c - q);
            pl[n + slot].cav = cv[c0 + q].cav;
            last = slot;
        }
        n += m;
    }
    free(cv);
    int n_init = 0;
    for (int k = 0; k < n; k++)
        if (pl[k].cav < 0)
            n_init++;
    ps->n_init = n_init;

    /* Speeds: 0.9 V (SUMO rejects the vehicle's own higher desired speed
     * when the gaps are tight), less where the gap to the leader on the same
     * lane needs it (v = gap / tau, Krauss's secure gap). */
    struct sumo_session *s = ps->s;
    struct sumo_vtype_info vt;
    if (s->ops->vtype_info(s->h, "human", &vt) != SHIM_OK) {
        free(pl);
        return plant_fail(ps, d, "reading the vehicle type 'human'");
    }
    int rc = CAV_OK;
    int hk = 0;
    double lead_x[2] = {INFINITY, INFINITY};
    char id[32], pos[32], lane[8], speed[32];
    /* downstream first: each vehicle joins behind the ones placed already */
    for (int k = n - 1; k >= 0 && rc == CAV_OK; k--) {
        double x = pl[k].x_m;
        if (x < vt.length_m + 0.1)
            x = vt.length_m + 0.1; /* the front must be a length into the edge */
        int ln = k % 2;
        double gap = lead_x[ln] - x - vt.length_m - vt.min_gap_m;
        double v = fmin(0.9 * p->v_kmh / 3.6, fmax(0.0, gap / fmax(vt.tau_s, 0.1)));
        lead_x[ln] = x;
        snprintf(pos, sizeof pos, "%.2f", x);
        snprintf(lane, sizeof lane, "%d", ln);
        snprintf(speed, sizeof speed, "%.2f", v);
        const char *vid, *type;
        if (pl[k].cav >= 0) {
            vid = cav_sumo_id(ps, pl[k].cav);
            type = cav_type_id(dr->cav[pl[k].cav].type);
        } else {
            snprintf(id, sizeof id, "i%d", n_init - 1 - hk++);
            vid = id;
            type = "human";
        }
        if (s->ops->add_vehicle(s->h, vid, ROUTE_ID, type, "now", lane, pos, speed) != SHIM_OK)
            rc = plant_fail(ps, d, "placing the initial vehicles");
        else
            ps->added++;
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
    return CAV_OK;
}

static int sumo_command(void *impl, const struct plant_command *cmd, struct diag *d)
{
    struct plant_sumo *ps = impl;
    struct sumo_session *s = ps->s;
    if (!s->h)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL, "SUMO is gone");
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
            if (ps->cav_lane[id] != ps->p->actuator_lane &&
                s->ops->change_lane(s->h, vid, ps->p->actuator_lane, ps->p->step_s + ps->dt) !=
                    SHIM_OK)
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
    free(ps);
}

static const struct plant_ops plant_sumo_ops = {
    "sumo", sumo_observe, sumo_command, sumo_advance, sumo_destroy,
};

/* SUMO's options for one run; argv points into the struct and the options. */
struct run_args {
    char step[32], seed[32], period[32], begin[32];
    char additional[2 * SUMO_PATH_MAX + 2];
    char files[N_OUTPUTS + 2][SUMO_PATH_MAX + 32];
    char gui_settings[SUMO_PATH_MAX + 32];
    char window[32];
    char extra[SUMO_ARGS_MAX];
    const char *argv[MAX_ARGS + 64];
    int argc;
};

/* dir/edgedata.add.xml: SUMO's meandata, traffic and emission totals per
 * edge and minute (file names relative to it). */
static int write_edgedata_def(const char *path, struct diag *d)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot write: %s", strerror(errno));
    fputs("<additional>\n"
          "    <edgeData id=\"traffic\" file=\"edgedata.xml\" period=\"60\"/>\n"
          "    <edgeData id=\"emissions\" type=\"emissions\" file=\"edgedata_emissions.xml\" "
          "period=\"60\"/>\n"
          "</additional>\n",
          f);
    if (fclose(f) != 0)
        return diag_set(d, CAV_EIO, path, 0, NULL, "write failed");
    return CAV_OK;
}

/* The options that write SUMO's own files (opt->outputs) into out_dir. */
static int output_args(const struct sumo_session *s, const char *out_dir, double period_s,
                       struct run_args *a, int *n, struct diag *d)
{
    unsigned bits = s->opt.outputs;
    snprintf(a->period, sizeof a->period, "%g", period_s);
    snprintf(a->begin, sizeof a->begin, "%g", s->opt.step_length_s); /* plant time 0 */
    int f = 0;
#define OUT_FILE(name)                                                                             \
    (snprintf(a->files[f], sizeof a->files[f], "%s/%s", out_dir, name), a->files[f++])
    if (bits & SUMO_OUT_FCD) {
        a->argv[(*n)++] = "--fcd-output";
        a->argv[(*n)++] = OUT_FILE("fcd.xml");
        a->argv[(*n)++] = "--device.fcd.period"; /* at the plant's steps */
        a->argv[(*n)++] = a->period;
        a->argv[(*n)++] = "--device.fcd.begin";
        a->argv[(*n)++] = a->begin;
    }
    if (bits & SUMO_OUT_TRIPINFO) {
        a->argv[(*n)++] = "--tripinfo-output";
        a->argv[(*n)++] = OUT_FILE("tripinfo.xml");
        a->argv[(*n)++] = "--tripinfo-output.write-unfinished";
    }
    if (bits & SUMO_OUT_EMISSIONS) {
        a->argv[(*n)++] = "--emission-output";
        a->argv[(*n)++] = OUT_FILE("emissions.xml");
        a->argv[(*n)++] = "--device.emissions.period";
        a->argv[(*n)++] = a->period;
        a->argv[(*n)++] = "--device.emissions.begin";
        a->argv[(*n)++] = a->begin;
    }
    if (bits & (SUMO_OUT_TRIPINFO | SUMO_OUT_EMISSIONS)) {
        a->argv[(*n)++] = "--device.emissions.probability"; /* emissions in tripinfo too */
        a->argv[(*n)++] = "1";
    }
    if (bits & SUMO_OUT_SUMMARY) {
        a->argv[(*n)++] = "--summary-output";
        a->argv[(*n)++] = OUT_FILE("summary.xml");
    }
    if (bits & SUMO_OUT_EDGEDATA) {
        const char *def = OUT_FILE("edgedata.add.xml");
        int rc = write_edgedata_def(def, d);
        if (rc != CAV_OK)
            return rc;
        size_t len = strlen(a->additional);
        snprintf(a->additional + len, sizeof a->additional - len, ",%s", def);
    }
#undef OUT_FILE
    return CAV_OK;
}

static int build_args(const struct sumo_session *s, const struct params *p, const struct draw *dr,
                      const char *net, const char *vtypes, const char *out_dir, struct run_args *a,
                      struct diag *d)
{
    int n = 0;
    snprintf(a->step, sizeof a->step, "%g", s->opt.step_length_s);
    snprintf(a->seed, sizeof a->seed, "%d", (int)(dr->seed % 2147483647ULL));
    snprintf(a->additional, sizeof a->additional, "%s", vtypes);
    const char *fixed[] = {"-n",      net, "--step-length",       a->step, "--seed", a->seed,
                           "--begin", "0", PLANT_SUMO_COMMON_ARGS};
    for (size_t k = 0; k < sizeof fixed / sizeof fixed[0]; k++)
        a->argv[n++] = fixed[k];
    a->argv[n++] = "-a";
    a->argv[n++] = a->additional;
    if (out_dir[0]) {
        int rc = output_args(s, out_dir, p->step_s, a, &n, d);
        if (rc != CAV_OK)
            return rc;
    }
    if (s->opt.gui && !s->opt.connect_host[0]) {
        a->argv[n++] = "--start";
        a->argv[n++] = "--quit-on-end";
        /* the view: colours, vehicles exaggerated (sumo_net/gui.view.xml) */
        const char *slash = strrchr(net, '/');
        int dir = slash ? (int)(slash - net + 1) : 0;
        snprintf(a->gui_settings, sizeof a->gui_settings, "%.*s" SUMO_GUI_SETTINGS, dir, net);
        if (access(a->gui_settings, R_OK) == 0) {
            a->argv[n++] = "--gui-settings-file";
            a->argv[n++] = a->gui_settings;
        }
        snprintf(a->window, sizeof a->window, "%d,%d", SUMO_GUI_WIDTH, SUMO_GUI_HEIGHT);
        a->argv[n++] = "--window-size";
        a->argv[n++] = a->window;
    }
    memcpy(a->extra, s->opt.extra_args, sizeof a->extra);
    a->extra[sizeof a->extra - 1] = '\0';
    char *save = NULL;
    for (char *tok = strtok_r(a->extra, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        if (n >= MAX_ARGS + 30)
            return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-args", "too many SUMO options");
        a->argv[n++] = tok;
    }
    a->argc = n;
    return CAV_OK;
}

/* The directory root/label (made), into out; "" when root is "". */
static int run_files_dir(const char *root, const char *label, char *out, size_t size,
                         struct diag *d)
{
    out[0] = '\0';
    if (!root[0])
        return CAV_OK;
    int n = snprintf(out, size, "%s/%s", root, label[0] ? label : "run");
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EIO, root, 0, NULL, "path too long");
    return safefile_mkdirs(out, d);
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
    /* files first: a clear CAV_EIO beats SUMO's message */
    char vtypes[SUMO_PATH_MAX], net[SUMO_PATH_MAX];
    if (s->opt.vtypes_path[0]) {
        snprintf(vtypes, sizeof vtypes, "%s", s->opt.vtypes_path);
    } else {
        const char *slash = strrchr(s->opt.net_path, '/');
        int dir = slash ? (int)(slash - s->opt.net_path + 1) : 0;
        snprintf(vtypes, sizeof vtypes, "%.*svtypes.add.xml", dir, s->opt.net_path);
    }
    if (access(s->opt.net_path, R_OK) != 0)
        return diag_set(d, CAV_EIO, s->opt.net_path, 0, "sumo-net",
                        "cannot read the SUMO network: %s (build it with make, or give "
                        "--sumo-net)",
                        strerror(errno));
    if (access(vtypes, R_OK) != 0)
        return diag_set(d, CAV_EIO, vtypes, 0, "sumo-vtypes",
                        "cannot read the SUMO vehicle types: %s", strerror(errno));
    /* the network for this road length, built beside the default one */
    int rc = CAV_OK;
    if (s->opt.net_given)
        snprintf(net, sizeof net, "%s", s->opt.net_path);
    else if ((rc = sumo_net_for_road(s->opt.net_path, p->road_km, net, sizeof net, d)) != CAV_OK)
        return rc;
    char out_dir[SUMO_PATH_MAX], shots_dir[SUMO_PATH_MAX];
    if (s->opt.outputs && !s->opt.output_root[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output", "no directory for SUMO's outputs");
    if ((rc = run_files_dir(s->opt.outputs ? s->opt.output_root : "", s->label, out_dir,
                            sizeof out_dir, d)) != CAV_OK ||
        (rc = run_files_dir(s->opt.shots_root, s->label, shots_dir, sizeof shots_dir, d)) != CAV_OK)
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
    snprintf(ps->out_dir, sizeof ps->out_dir, "%s", out_dir);
    snprintf(ps->shots_dir, sizeof ps->shots_dir, "%s", shots_dir);
    ps->rho = calloc((size_t)p->n_cells, sizeof *ps->rho);
    ps->speed = calloc((size_t)p->n_cells, sizeof *ps->speed);
    ps->cavs = calloc((size_t)dr->n_cavs + 1, sizeof *ps->cavs);
    ps->cav_u = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_u);
    ps->cav_color = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_color);
    ps->cav_lane = malloc(((size_t)dr->n_cavs + 1) * sizeof *ps->cav_lane);
    if (!ps->rho || !ps->speed || !ps->cavs || !ps->cav_u || !ps->cav_color || !ps->cav_lane ||
        draw_humans(ps) != CAV_OK) {
        sumo_destroy(ps);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
    }
    for (int k = 0; k < dr->n_cavs; k++) {
        ps->cav_u[k] = -1.0;
        ps->cav_color[k] = COL_TYPE;
        ps->cav_lane[k] = -1;
    }
    s->busy = true;

    /* start or reload SUMO */
    struct run_args ra;
    memset(&ra, 0, sizeof ra);
    if ((rc = build_args(s, p, dr, net, vtypes, out_dir, &ra, d)) != CAV_OK) {
        sumo_destroy(ps);
        return rc;
    }
    if (s->h && s->ops->load(s->h, ra.argv, ra.argc) != SHIM_OK) {
        rc = plant_fail(ps, d, "loading the run");
        sumo_destroy(ps);
        return rc;
    }
    if (!s->h) {
        char err[600];
        const char *bin = s->opt.binary[0] ? s->opt.binary : s->opt.gui ? "sumo-gui" : "sumo";
        struct sumo_shim_start st = {bin, s->opt.connect_host[0] ? s->opt.connect_host : NULL,
                                     s->opt.connect_port, ra.argv, ra.argc};
        if (s->ops->open(&s->h, &st, err, sizeof err) != SHIM_OK) {
            s->h = NULL;
            sumo_destroy(ps);
            if (s->opt.connect_host[0])
                return diag_set(d, CAV_EPLANT, NULL, 0, "sumo-connect",
                                "cannot use the SUMO at %s:%d: %s (a sumo or sumo-gui started "
                                "with --remote-port serves one cavsim command: start it again)",
                                s->opt.connect_host, s->opt.connect_port, err);
            return diag_set(d, CAV_EPLANT, net, 0, NULL, "SUMO (%s) did not start: %s",
                            s->ops->name, err);
        }
    }

    if (s->ops->set_read_method(s->h, (enum sumo_shim_read_method)s->opt.read_method) != SHIM_OK) {
        sumo_destroy(ps);
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "unknown read method %d", s->opt.read_method);
    }
    /* the network must be ours: main as long as the segment */
    double main_m = 0.0;
    if (s->ops->lane_length(s->h, MAIN_EDGE "_0", &main_m) != SHIM_OK) {
        rc = plant_fail(ps, d, "finding the edge 'main' in the network");
        sumo_destroy(ps);
        return rc;
    }
    if (fabs(main_m - p->road_km * 1000.0) > 0.5) {
        sumo_destroy(ps);
        return diag_set(d, CAV_EINVAL, net, 0, "road_km",
                        "the SUMO network's segment 'main' is %.1f m long, the scenario's "
                        "road %.1f m (leave out --sumo-net: the network follows road_km)",
                        main_m, p->road_km * 1000.0);
    }
    struct sumo_vtype_info vt;
    const char *route[] = {MAIN_EDGE, GATE_EDGE, EXIT_EDGE};
    if (s->ops->vtype_info(s->h, "human", &vt) != SHIM_OK ||
        s->ops->add_route(s->h, ROUTE_ID, route, 3) != SHIM_OK) {
        rc = plant_fail(ps, d, "setting up the run (vehicle type 'human', route)");
        sumo_destroy(ps);
        return rc;
    }
    for (int k = 0; k < dr->n_waves; k++) {
        ps->gate_speed[k] = gate_speed_for(ps, dr->wave[k].rho_c, &vt);
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s;
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s + dr->wave[k].spill_s;
    }
    qsort(ps->ev, (size_t)ps->n_ev, sizeof ps->ev[0], event_cmp);

    if ((rc = place_initial(ps, d)) != CAV_OK) {
        sumo_destroy(ps);
        return rc;
    }
    int n_slots = slots(ps);
    ps->state = calloc((size_t)n_slots + 1, 1);
    ps->stamp = calloc((size_t)n_slots + 1, sizeof *ps->stamp);
    ps->on = malloc(((size_t)n_slots + 1) * sizeof *ps->on);
    ps->on_next = malloc(((size_t)n_slots + 1) * sizeof *ps->on_next);
    if (!ps->state || !ps->stamp || !ps->on || !ps->on_next) {
        sumo_destroy(ps);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
    }
    /* one SUMO step inserts the initial vehicles: plant time 0 */
    if (s->ops->step(s->h, ps->t0) != SHIM_OK) {
        rc = plant_fail(ps, d, "the first step");
        sumo_destroy(ps);
        return rc;
    }
    if ((rc = read_main(ps, d)) != CAV_OK) {
        sumo_destroy(ps);
        return rc;
    }
    /* fuel and CO2 on main, from plant time 0 on */
    if (s->ops->meter_edge(s->h, MAIN_EDGE) != SHIM_OK) {
        rc = plant_fail(ps, d, "metering fuel and CO2 on main");
        sumo_destroy(ps);
        return rc;
    }
    if ((rc = gui_prepare(ps, d)) != CAV_OK) {
        sumo_destroy(ps);
        return rc;
    }
    if (!s->opt.skip_read && ps->n_main != ps->added) {
        rc = diag_set(d, CAV_EPLANT, NULL, 0, NULL,
                      "SUMO placed %d of the %d vehicles of t = 0 (initial densities too high "
                      "for its car following?)",
                      ps->n_main, ps->added);
        sumo_destroy(ps);
        return rc;
    }
    ps->demand = demand_by(ps, 0.0);
    /* waves starting at 0 */
    while (ps->next_ev < ps->n_ev && ps->ev[ps->next_ev].t_s <= 1e-9) {
        double v = gate_speed_at(ps, 0.0);
        if (fabs(v - ps->gate_now) > 1e-9) {
            if (s->ops->set_edge_max_speed(s->h, GATE_EDGE, v) != SHIM_OK) {
                rc = plant_fail(ps, d, "setting the gate speed");
                sumo_destroy(ps);
                return rc;
            }
            ps->gate_now = v;
        }
        ps->next_ev++;
    }
    out->ops = &plant_sumo_ops;
    out->impl = ps;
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
    return CAV_OK;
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
