/*
 * plant_sumo_demand.c - what the SUMO plant hands SUMO over a run: the
 * humans and CAVs arriving at x = 0 (and a corridor's on-ramp vehicles,
 * with their off-ramps), the demand due by t for the queue, and the waves'
 * gate: its speed while a wave spills back and the times it changes.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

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
double psumo_gate_speed_at(const struct plant_sumo *ps, double t)
{
    double v = NET_SPEED_MS;
    for (int k = 0; k < ps->dr->n_waves; k++) {
        const struct draw_wave *w = &ps->dr->wave[k];
        if (t >= w->start_s - 1e-9 && t < w->start_s + w->spill_s - 1e-9)
            v = fmin(v, ps->gate_speed[k]);
    }
    return v;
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
            return psumo_fail(ps, d, "adding an on-ramp vehicle");
        ps->next_r++;
        ps->added++;
    }
    return CAV_OK;
}

/* A corridor's on-ramp vehicles due by plant time t. */
double psumo_ramp_demand_by(const struct plant_sumo *ps, double t)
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
int psumo_add_arrivals(struct plant_sumo *ps, double t_from, double t_to, struct diag *d)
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
            return psumo_fail(ps, d, "adding a vehicle");
        ps->next_h++;
        ps->added++;
    }
    while (ps->next_c < ps->dr->n_cavs && ps->dr->cav[ps->next_c].time_s < t_to) {
        const struct draw_cav *c = &ps->dr->cav[ps->next_c];
        if (c->time_s >= 0.0) { /* initial CAVs were placed at t = 0 */
            snprintf(dep, sizeof dep, "%.3f", ps->t0 + c->time_s);
            if (s->ops->add_vehicle(s->h, psumo_cav_id(ps, ps->next_c), ROUTE_ID,
                                    psumo_cav_type(c->type), dep, main_depart_lane(ps), "base",
                                    dspeed) != SHIM_OK)
                return psumo_fail(ps, d, "adding a CAV");
            ps->added++;
        }
        ps->next_c++;
    }
    return ps->corr ? add_ramp_arrivals(ps, t_to, d) : CAV_OK;
}

/* Demand due by plant time t: arrivals with time <= t. */
double psumo_demand_by(const struct plant_sumo *ps, double t)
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

/* The waves' gate speeds and events.  With sumo_gate = 0 the gate stays
 * open (every wave's speed the network's, no event): the draw's waves are
 * the CTM plant's, SUMO's come from its own road and drivers. */
int psumo_waves_setup(struct plant_sumo *ps, struct diag *d)
{
    struct sumo_session *s = ps->s;
    const struct draw *dr = ps->dr;
    struct sumo_vtype_info vt;
    if (s->ops->vtype_info(s->h, "human", &vt) != SHIM_OK)
        return psumo_fail(ps, d, "setting up the run (vehicle type 'human', route)");
    if (!ps->p->sumo_gate) {
        for (int k = 0; k < dr->n_waves; k++)
            ps->gate_speed[k] = NET_SPEED_MS;
        return CAV_OK;
    }
    for (int k = 0; k < dr->n_waves; k++) {
        ps->gate_speed[k] = gate_speed_for(ps, dr->wave[k].rho_c, &vt);
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s;
        ps->ev[ps->n_ev++].t_s = dr->wave[k].start_s + dr->wave[k].spill_s;
    }
    qsort(ps->ev, (size_t)ps->n_ev, sizeof ps->ev[0], event_cmp);
    return CAV_OK;
}
