/*
 * plant_sumo_read.c - the SUMO plant's read after each step: the vehicles
 * on the main line binned into the cells (density and mean speed), the
 * CAVs listed downstream first with their actuators' leaders when asked,
 * entered and left counted by slot.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Bin the vehicles on main, list the CAVs, update entered/left. */
static int cav_by_y_desc(const void *a, const void *b)
{
    double x = ((const struct plant_cav *)a)->y_km, y = ((const struct plant_cav *)b)->y_km;
    return (x < y) - (x > y);
}

/* An actuator's gap to its leader and the leader's speed (plant_cav's
 * local view) when the run asked for it (plant_needs.local_view: its
 * controller acts from it); else, and for the other CAVs, INFINITY and
 * NaN, unread.  getLeader costs 0.2-0.3 % of a libsumo run but 10-12 % of
 * a traci one (docs/SUMO.md), hence only on request. */
static int local_view(struct plant_sumo *ps, struct plant_cav *c)
{
    struct sumo_session *s = ps->s;
    c->gap_m = INFINITY;
    c->leader_v_kmh = NAN;
    if (c->type != CAV_ACTUATOR || !ps->needs.local_view)
        return CAV_OK;
    double gap = INFINITY, v_lead = NAN;
    if (s->ops->leader(s->h, psumo_cav_id(ps, c->id), LEADER_LOOKAHEAD_M, &gap, &v_lead) != SHIM_OK)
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
                return psumo_fail(ps, d, "reading an actuator's leader");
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
int psumo_read_main(struct plant_sumo *ps, struct diag *d)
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
            return psumo_fail(ps, d, "reading the vehicles on main");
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
