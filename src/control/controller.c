/*
 * controller.c - moving-bottleneck control (see controller.h).
 */
#include "control/controller.h"

#include <math.h>
#include <stdbool.h>

#include "core/ctm.h"

/*
 * F(u) = q_pass(u) - (V - lambda_d) rho_d + rho_bar (u - lambda_d): the
 * rate at which the vehicles between actuator and head change, less
 * rho_bar times the rate at which the gap closes.  F(u) = 0 is eq. (um);
 * F(u) > 0: the actuator reaches the head before the vehicles are gone.
 */
static double arrival_excess(const struct params *p, const struct control_focus *f, double rho_bar,
                             double u)
{
    return params_pass_flow(p, u) - (p->v_kmh - f->lambda_kmh) * f->rho_d +
           rho_bar * (u - f->lambda_kmh);
}

double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar)
{
    if (p->n_pass == 0) { /* the paper's closed form, q_pass = (V - u)(sigma - sigma_b) */
        double passed = p->sigma - p->sigma_b;
        return (p->v_kmh * (f->rho_d - passed) + f->lambda_kmh * (rho_bar - f->rho_d)) /
               (rho_bar - passed);
    }
    /* F is linear between the table's speeds: from V down to u_min, the
       highest u with F(u) = 0, where the actuator stops arriving too early */
    double hi = p->v_kmh, f_hi = arrival_excess(p, f, rho_bar, hi);
    if (f_hi <= 0.0)
        return hi;
    for (int k = p->n_pass; k >= 0; k--) {
        double lo = k > 0 ? p->pass_u_kmh[k - 1] : p->u_min_kmh;
        if (lo >= hi)
            continue;
        if (lo < p->u_min_kmh)
            lo = p->u_min_kmh;
        double f_lo = arrival_excess(p, f, rho_bar, lo);
        if (f_lo <= 0.0)
            return lo + (hi - lo) * (-f_lo) / (f_hi - f_lo);
        if (lo <= p->u_min_kmh)
            break;
        hi = lo, f_hi = f_lo;
    }
    return -INFINITY; /* even u_min reaches the head too early */
}

double controller_mean_density(const struct params *p, const double *rho_hat, int first, int last)
{
    double sum = 0.0;
    for (int i = first; i <= last; i++)
        sum += rho_hat[i];
    if (p->rho_bar_as_printed && last > first)
        return sum / (last - first);
    return sum / (last - first + 1);
}

bool controller_acts_as_bottleneck(const struct params *p, double u_kmh, double v_kmh)
{
    return u_kmh < p->v_kmh && v_kmh >= u_kmh - 1.0;
}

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
        if (released || (p->release_at_tail && tw && cell >= tw->tail_cell - 1))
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
