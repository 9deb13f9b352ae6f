/*
 * plant_sumo_place.c - the vehicles of t = 0 on SUMO: where the draw puts
 * them (draw_initial_places), on the edge and lane that holds them, at a
 * speed their gap allows.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The route from the paper's road's segment edge e: ROUTE_ID, "r_main"
 * (the arrivals'), from its first edge; ROUTE_ID<e> from sign edge e > 0. */
void psumo_route_id(int e, char *out, size_t size)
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
        psumo_route_id(e, sign_route, sizeof sign_route);
        route = sign_route;
    }
    char pos[32], lane[8], speed[32];
    snprintf(pos, sizeof pos, "%.2f", x - x0_m);
    snprintf(lane, sizeof lane, "%d", ln);
    snprintf(speed, sizeof speed, "%.2f", v);
    const char *vid = human_id, *type = "human";
    if (pl->cav >= 0) {
        vid = psumo_cav_id(ps, pl->cav);
        type = psumo_cav_type(ps->dr->cav[pl->cav].type);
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
int psumo_place_initial(struct plant_sumo *ps, struct diag *d)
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
        return psumo_fail(ps, d, "reading the vehicle type 'human'");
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
            rc = psumo_fail(ps, d, "placing the initial vehicles");
    }
    free(pl);
    return rc;
}
