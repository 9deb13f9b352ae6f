/*
 * controller_paper.c - the paper's controller (Sec. III, eq. um) with its
 * hand-over and guards (see controller.h): controller_compute,
 * controller_remember, and the ops "paper" that runs them with the guards'
 * memory as its state.
 */
#include "control/controller.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>

#include "core/ctm.h"

void controller_memory_init(struct controller_memory *mem, int n)
{
    for (int j = 0; j < n; j++)
        mem[j] = (struct controller_memory){CONTROLLER_NO_FOCUS, 0.0, 0, CONTROLLER_NO_FOCUS};
}

/* The tracked wave with this id, or NULL. */
static const struct tracked_wave *wave_by_id(const struct tracker *tr, int id)
{
    for (int w = 0; w < tr->n; w++)
        if (tr->w[w].id == id)
            return &tr->w[w];
    return NULL;
}

/* What controller_compute carries from one actuator to the next upstream. */
struct focus_state {
    bool handing_over; /* an actuator downstream saturated: its focus is handed on */
    struct control_focus handed;
    int handed_id;
    bool have_lead; /* a controlled actuator downstream: its queue is a focus */
    struct control_focus lead;
    int lead_id;
};

/* The nearest tracked wave ahead of cell (head beyond it) into *f, *f_id. */
static bool nearest_wave(const struct tracker *tr, int cell, struct control_focus *f, int *f_id)
{
    bool have = false;
    for (int w = 0; w < tr->n; w++) {
        const struct tracked_wave *tw = &tr->w[w];
        if (tw->head_cell <= cell || (have && tw->head_cell >= f->head_cell))
            continue;
        *f = (struct control_focus){tw->z_km, tw->head_cell, tw->rho_d, tw->lambda_kmh};
        *f_id = tw->id;
        have = true;
    }
    return have;
}

/* The focus of the actuator in cell: the one handed over, else the nearest
 * tracked wave or controlled-actuator queue ahead. */
static bool choose_focus(const struct tracker *tr, const struct focus_state *st, int cell,
                         struct control_focus *f, int *f_id)
{
    if (st->handing_over && st->handed.head_cell > cell) {
        *f = st->handed, *f_id = st->handed_id;
        return true;
    }
    bool have = nearest_wave(tr, cell, f, f_id);
    if (st->have_lead && st->lead.head_cell > cell &&
        (!have || st->lead.head_cell <= f->head_cell)) {
        *f = st->lead, *f_id = st->lead_id;
        have = true;
    }
    return have;
}

/* The speed of actuator cav (in cell) on focus f, or NAN if it is left
 * uncommanded; st records a saturation. */
static double actuator_speed(const struct params *p, const struct controller_input *in,
                             const struct plant_cav *cav, int cell, const struct control_focus *f,
                             int f_id, struct focus_state *st)
{
    bool released = in->mem && in->mem[cav->id].released_from == f_id;
    const struct tracked_wave *tw = f_id >= 0 ? wave_by_id(in->tr, f_id) : NULL;
    int last = f->head_cell < p->n_cells ? f->head_cell : p->n_cells - 1;
    double u = released
                   ? -INFINITY
                   : controller_speed(p, f, controller_mean_density(p, in->rho_hat, cell, last));
    if (!(u >= p->u_min_kmh)) { /* also catches rho_bar <= sigma - sigma_b */
        st->handing_over = true;
        st->handed = *f;
        st->handed_id = f_id;
        if (released || p->skip_saturated ||
            (p->release_at_tail && tw && cell >= tw->tail_cell - 1))
            return NAN; /* guard: not commanded into the jam it cannot dissolve */
        u = p->u_min_kmh;
    }
    return u > p->v_kmh ? p->v_kmh : u;
}

int controller_compute(const struct params *p, const struct controller_input *in, double *u_kmh,
                       int *focus_wave)
{
    int controlled = 0;
    struct focus_state st = {.handed_id = CONTROLLER_NO_FOCUS, .lead_id = CONTROLLER_NO_FOCUS};
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *cav = &in->cavs[k];
        u_kmh[k] = p->v_kmh;
        if (focus_wave)
            focus_wave[k] = CONTROLLER_NO_FOCUS;
        if (cav->type != CAV_ACTUATOR)
            continue;
        int cell = ctm_cell_of(p, cav->y_km);
        struct control_focus f = {0};
        int f_id = CONTROLLER_NO_FOCUS;
        bool have = choose_focus(in->tr, &st, cell, &f, &f_id);
        st.handing_over = false;
        if (!have)
            continue;
        if (focus_wave)
            focus_wave[k] = f_id;
        if (cav->y_km < p->guard_entry_km)
            continue; /* guard: a slow actuator here blocks insertion */
        double u = actuator_speed(p, in, cav, cell, &f, f_id, &st);
        if (isnan(u))
            continue;
        u_kmh[k] = u;
        if (u < p->v_kmh) {
            controlled++;
            st.have_lead = true;
            st.lead = (struct control_focus){cav->y_km, cell, params_rho_bottleneck(p, u), u};
            st.lead_id = -2 - cav->id;
        }
    }
    return controlled;
}

/* Head cell of focus id at this step: a tracked wave's, or the cell of the
 * actuator whose queue it is; -1 if it is gone. */
static int focus_head_cell(const struct params *p, const struct controller_input *in, int id)
{
    if (id >= 0) {
        const struct tracked_wave *tw = wave_by_id(in->tr, id);
        return tw ? tw->head_cell : -1;
    }
    for (int k = 0; k < in->n; k++)
        if (-2 - in->cavs[k].id == id)
            return ctm_cell_of(p, in->cavs[k].y_km);
    return -1;
}

/* No measured cell between the actuator and the head is congested (the
 * cell after its own, which it measures itself, always counts). */
static bool road_ahead_measured_free(const struct params *p, const struct controller_input *in,
                                     int cell, int head)
{
    if (head <= cell)
        return false;
    int last = head < p->n_cells ? head : p->n_cells - 1;
    for (int i = cell + 1; i <= last; i++)
        if (in->measured[i] && in->rho_hat[i] > p->sigma)
            return false;
    return true;
}

void controller_remember(const struct params *p, const struct controller_input *in,
                         const double *u_kmh, const int *focus_wave, struct controller_memory *mem)
{
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *cav = &in->cavs[k];
        if (cav->type != CAV_ACTUATOR)
            continue;
        struct controller_memory *m = &mem[cav->id];
        if (!(u_kmh[k] < p->v_kmh)) {
            if (focus_wave[k] != m->released_from)
                m->released_from = CONTROLLER_NO_FOCUS; /* that wave is no longer its focus */
            m->focus = CONTROLLER_NO_FOCUS;
            m->free_steps = 0;
            continue;
        }
        if (m->focus == CONTROLLER_NO_FOCUS) { /* commanded from now: the clock starts */
            m->since_s = in->t_s;
            m->free_steps = 0;
        }
        m->focus = focus_wave[k];
        int cell = ctm_cell_of(p, cav->y_km);
        if (road_ahead_measured_free(p, in, cell, focus_head_cell(p, in, m->focus)))
            m->free_steps++;
        else
            m->free_steps = 0;
        bool timed_out = p->release_timeout_s > 0.0 && in->t_s - m->since_s >= p->release_timeout_s;
        bool seen_free = p->release_free_steps > 0 && m->free_steps >= p->release_free_steps;
        if (timed_out || seen_free) {
            m->released_from = m->focus;
            m->focus = CONTROLLER_NO_FOCUS;
            m->free_steps = 0;
        }
    }
}

/* ---- risk-aware release (docs/RESULTS.md "When control backfires") ------
 *
 * Three rules on top of controller_compute, each off at 0 in the scenario:
 *   - abreast_m: of two commanded actuators closer than this (on SUMO, two
 *     abreast in both lanes let nobody pass), the upstream one is taken out
 *     of the step (not an actuator to controller_compute) and the speeds are
 *     computed again, until no such pair is left;
 *   - reserve_below: when l / G * p_a < reserve_below, the downstream-most
 *     actuator beyond guard_entry_km is taken out of the step the same way
 *     until a second wave has been seen: a newly tracked wave counts as a
 *     wave of its own when no other is tracked or its head is more than
 *     RESERVE_NEW_KM downstream of every other's (a jam the tracker splits
 *     or loses and finds again within it is the same wave);
 *   - release_meter_s: an actuator whose command ends (uncommanded this
 *     step, commanded or metering the step before) keeps metering for up to
 *     release_meter_s: speed u_q, the lowest in [u_min, V] at which the flow
 *     at it, W (u P + q_pass(u)) / (u + W) (its platoon at rho_b(u) moving
 *     with it, the congested branch), reaches the standing jam's discharge
 *     q_d = (1 - alpha) V sigma.  It stops early once the mean estimate over
 *     the METER_BEHIND_KM behind it is down to the inflow's q0 / V, or when
 *     it is inside a tracked wave (tail - 1 .. head: the jam sets its speed).
 * The guards' memory (controller_remember) sees the final speeds: an
 * actuator taken out of a step is uncommanded there. */

#define METER_BEHIND_KM 0.5
#define RESERVE_NEW_KM 0.5

/* What the release rules remember of one CAV (by draw id). */
struct release_memory {
    double u_last_kmh;    /* speed given at the last step (V: not commanded) */
    double meter_since_s; /* metering since; negative: not metering         */
};

/* The state of "paper" in a run: the guards' memory of every CAV of the draw. */
struct paper_state {
    const struct params *p;
    double u_meter_kmh; /* u_q of release_meter_s                    */
    int waves_seen;     /* distinct waves seen so far (reserve_below) */
    int last_id;        /* highest wave id looked at, -1 none         */
    int n_mem;
    struct plant_cav *view;         /* [n_mem] the step's CAVs with some taken out */
    struct release_memory *rel;     /* [n_mem] by draw id                        */
    struct controller_memory mem[]; /* [n_mem] by draw id */
};

/* The flow at an actuator driving u with its platoon behind it, veh/h. */
static double metered_flow(const struct params *p, double u_kmh)
{
    return p->w_kmh * (u_kmh * p->p_jam + params_pass_flow(p, u_kmh)) / (u_kmh + p->w_kmh);
}

/* u_q: the lowest speed in [u_min, V] whose metered_flow reaches q_d. */
static double meter_speed(const struct params *p)
{
    double q_d = (1.0 - p->alpha) * params_capacity(p);
    double lo = p->u_min_kmh, hi = p->v_kmh;
    if (metered_flow(p, lo) >= q_d)
        return lo;
    if (metered_flow(p, hi) < q_d)
        return hi;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        if (metered_flow(p, mid) >= q_d)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

static int paper_open(const struct controller_ops *self, const struct params *p, const void *block,
                      const struct draw *dr, void **state, struct diag *d)
{
    (void)self, (void)block; /* its keys are the scenario's [control] */
    int n = dr->n_cavs > 0 ? dr->n_cavs : 1;
    struct paper_state *st = malloc(sizeof *st + (size_t)n * sizeof st->mem[0]);
    *state = st;
    if (!st)
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    st->view = malloc((size_t)n * sizeof st->view[0]);
    st->rel = malloc((size_t)n * sizeof st->rel[0]);
    if (!st->view || !st->rel) {
        free(st->view);
        free(st->rel);
        free(st);
        *state = NULL;
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    }
    st->p = p;
    st->n_mem = n;
    st->u_meter_kmh = meter_speed(p);
    st->waves_seen = 0;
    st->last_id = -1;
    controller_memory_init(st->mem, n);
    for (int j = 0; j < n; j++)
        st->rel[j] = (struct release_memory){p->v_kmh, -1.0};
    return CAV_OK;
}

/* in's CAVs copied into st->view (once per step) and in pointed at them. */
static struct plant_cav *own_view(struct paper_state *st, struct controller_input *in,
                                  const struct plant_cav *orig)
{
    if (in->cavs != st->view) {
        for (int k = 0; k < in->n; k++)
            st->view[k] = orig[k];
        in->cavs = st->view;
    }
    return st->view;
}

/* Count the waves tracked for the first time this step that are new
 * waves (see reserve_below above) into st->waves_seen. */
static void count_new_waves(struct paper_state *st, const struct tracker *tr)
{
    int new_cells = (int)lround(RESERVE_NEW_KM / st->p->cell_km);
    int top = st->last_id;
    for (int w = 0; w < tr->n; w++) {
        if (tr->w[w].id <= st->last_id)
            continue;
        bool apart = true;
        for (int o = 0; o < tr->n; o++)
            if (o != w && tr->w[o].head_cell >= tr->w[w].head_cell - new_cells)
                apart = false;
        st->waves_seen += apart;
        top = tr->w[w].id > top ? tr->w[w].id : top;
    }
    st->last_id = top;
}

/* reserve_below: take the downstream-most actuator out of the step. */
static void take_reserve(struct paper_state *st, struct controller_input *in)
{
    const struct params *p = st->p;
    if (!(p->reserve_below > 0.0))
        return;
    count_new_waves(st, in->tr);
    if (st->waves_seen >= 2)
        return;
    if (!(p->road_km / p->gap_km * p->p_actuator < p->reserve_below))
        return;
    for (int k = 0; k < in->n; k++)
        if (in->cavs[k].type == CAV_ACTUATOR && in->cavs[k].y_km >= p->guard_entry_km) {
            own_view(st, in, in->cavs)[k].type = CAV_INACTIVE;
            return;
        }
}

/* controller_compute, again with the upstream one of every commanded pair
 * closer than abreast_m taken out, until there is none. */
static int compute_apart(struct paper_state *st, struct controller_input *in, double *u_kmh,
                         int *focus_wave)
{
    const struct params *p = st->p;
    for (;;) {
        int controlled = controller_compute(p, in, u_kmh, focus_wave);
        if (!(p->abreast_m > 0.0))
            return controlled;
        int ahead = -1, behind = -1;
        for (int k = 0; k < in->n && behind < 0; k++) {
            if (in->cavs[k].type != CAV_ACTUATOR || !(u_kmh[k] < p->v_kmh))
                continue;
            if (ahead >= 0 && (in->cavs[ahead].y_km - in->cavs[k].y_km) * 1000.0 < p->abreast_m)
                behind = k;
            ahead = k;
        }
        if (behind < 0)
            return controlled;
        own_view(st, in, in->cavs)[behind].type = CAV_INACTIVE;
    }
}

/* Whether cell is inside a tracked wave (its tail - 1 to its head). */
static bool inside_wave(const struct tracker *tr, int cell)
{
    for (int w = 0; w < tr->n; w++)
        if (cell >= tr->w[w].tail_cell - 1 && cell <= tr->w[w].head_cell)
            return true;
    return false;
}

/* Whether the mean estimate over METER_BEHIND_KM behind cell is down to q0 / V. */
static bool platoon_thin(const struct params *p, const double *rho_hat, int cell)
{
    int n = (int)lround(METER_BEHIND_KM / p->cell_km);
    int first = cell - n > 0 ? cell - n : 0;
    if (first >= cell)
        return true;
    double sum = 0.0;
    for (int i = first; i < cell; i++)
        sum += rho_hat[i];
    return sum / (cell - first) <= p->q0_vehh / p->v_kmh;
}

/* release_meter_s on the speeds of the step; the number it meters. */
static int meter_released(struct paper_state *st, const struct controller_input *in,
                          const struct plant_cav *orig, double *u_kmh)
{
    const struct params *p = st->p;
    int metered = 0;
    for (int k = 0; k < in->n; k++) {
        if (orig[k].type != CAV_ACTUATOR)
            continue;
        struct release_memory *r = &st->rel[orig[k].id];
        bool taken_out = in->cavs[k].type != CAV_ACTUATOR;
        if (p->release_meter_s > 0.0 && !taken_out && !(u_kmh[k] < p->v_kmh) &&
            orig[k].y_km >= p->guard_entry_km) {
            if (r->meter_since_s < 0.0 && r->u_last_kmh < p->v_kmh)
                r->meter_since_s = in->t_s; /* its command ends: metering starts */
            int cell = ctm_cell_of(p, orig[k].y_km);
            if (r->meter_since_s >= 0.0 &&
                (in->t_s - r->meter_since_s >= p->release_meter_s || inside_wave(in->tr, cell) ||
                 platoon_thin(p, in->rho_hat, cell)))
                r->meter_since_s = -1.0;
            if (r->meter_since_s >= 0.0) {
                u_kmh[k] = st->u_meter_kmh;
                metered++;
            }
        } else {
            r->meter_since_s = -1.0;
        }
        r->u_last_kmh = u_kmh[k] < p->v_kmh ? u_kmh[k] : p->v_kmh;
    }
    return metered;
}

static int paper_step(void *state, const struct controller_input *in, double *u_kmh,
                      int *focus_wave)
{
    struct paper_state *st = state;
    struct controller_input own = *in;
    own.mem = st->mem;
    take_reserve(st, &own);
    int controlled = compute_apart(st, &own, u_kmh, focus_wave);
    struct controller_input orig = own;
    orig.cavs = in->cavs;
    controller_remember(st->p, &orig, u_kmh, focus_wave, st->mem);
    return controlled + meter_released(st, &own, in->cavs, u_kmh);
}

static void paper_close(void *state)
{
    struct paper_state *st = state;
    if (st) {
        free(st->view);
        free(st->rel);
    }
    free(st);
}

const struct controller_ops controller_paper_ops = {
    .name = "paper",
    .open = paper_open,
    .step = paper_step,
    .close = paper_close,
};
