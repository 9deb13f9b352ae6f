/*
 * plant_sumo_session.c - the session of the SUMO plant: one SUMO kept by a
 * factory across its runs (started at the first open, reloaded for every
 * run after), and the opening of a run on it: the arrays, the network (the
 * corridor's, the signs', or the given one), SUMO started or reloaded, the
 * edges checked, the routes, the vehicles of t = 0 (plant_sumo_place.c),
 * plant time 0.  The factory (plant_sumo_factory_init) ends the file.
 */
#include "plant/plant_sumo.h"
#include "plant/plant_sumo_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant/sumo_load.h"
#include "plant/sumo_net.h"

void psumo_session_drop(struct sumo_session *s)
{
    if (s->h)
        s->ops->close(s->h);
    s->h = NULL;
}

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
    int n = ps->needs.signs ? params_n_signs(p) : 1;
    ps->n_edges = n;
    ps->edge = calloc((size_t)n, sizeof *ps->edge);
    ps->edge_ptr = calloc((size_t)n + 2, sizeof *ps->edge_ptr);
    ps->edge_x0_m = calloc((size_t)n, sizeof *ps->edge_x0_m);
    ps->edge_ms = calloc((size_t)n, sizeof *ps->edge_ms);
    if (!ps->edge || !ps->edge_ptr || !ps->edge_x0_m || !ps->edge_ms)
        return CAV_ENOMEM;
    for (int k = 0; k < n; k++) {
        if (ps->needs.signs)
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
    int n_slots = psumo_slots(ps);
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
                   : psumo_fail(ps, d, "loading the run");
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
            return psumo_fail(ps, d, "finding the corridor's edges in the network");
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
            return psumo_fail(ps, d, "adding the corridor's routes");
    }
    for (int on = -1; on < lay->n_on; on++)
        for (int off = -1; off < lay->n_off; off++) {
            int from = on >= 0 ? lay->on_piece[on] : 0;
            if ((on < 0 && off < 0) || (off >= 0 && lay->off_piece[off] < from))
                continue;
            int n = sumo_corridor_route(lay, from, on, off, id, sizeof id, edges, &names);
            if (s->ops->add_route(s->h, id, edges, n) != SHIM_OK)
                return psumo_fail(ps, d, "adding the corridor's routes");
        }
    return psumo_waves_setup(ps, d);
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
            return psumo_fail(ps, d, what);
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
        return psumo_fail(ps, d, "setting up the run (vehicle type 'human', route)");
    for (int e = 1; e < ps->n_edges; e++) { /* the vehicles of t = 0 on later sign edges */
        char route[24];
        psumo_route_id(e, route, sizeof route);
        if (s->ops->add_route(s->h, route, ps->edge_ptr + e, ps->n_edges + 2 - e) != SHIM_OK)
            return psumo_fail(ps, d, "setting up the run (the sign edges' routes)");
    }
    return psumo_waves_setup(ps, d);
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
        return psumo_fail(ps, d, "the first step");
    if ((rc = psumo_read_main(ps, d)) != CAV_OK)
        return rc;
    if (meter(ps) != SHIM_OK)
        return psumo_fail(ps, d, "metering fuel and CO2 on the main line");
    if ((rc = psumo_gui_prepare(ps, d)) != CAV_OK)
        return rc;
    if (!s->opt.skip_read && ps->n_main != ps->added)
        return diag_set(d, CAV_EPLANT, NULL, 0, NULL,
                        "SUMO placed %d of the %d vehicles of t = 0 (initial densities too high "
                        "for its car following?)",
                        ps->n_main, ps->added);
    ps->demand = psumo_demand_by(ps, 0.0);
    while (ps->next_ev < ps->n_ev && ps->ev[ps->next_ev].t_s <= 1e-9) {
        double v = psumo_gate_speed_at(ps, 0.0);
        if (fabs(v - ps->gate_now) > 1e-9) {
            if (s->ops->set_edge_max_speed(s->h, GATE_EDGE, v) != SHIM_OK)
                return psumo_fail(ps, d, "setting the gate speed");
            ps->gate_now = v;
        }
        ps->next_ev++;
    }
    return CAV_OK;
}

static int plant_sumo_open(void *ctx, const struct params *p, const struct draw *dr,
                           const struct plant_needs *needs, struct plant *out, struct diag *d)
{
    const struct plant_needs asked = needs ? *needs : (struct plant_needs){false, false};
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
    int rc = plant_sumo_check_signs(p, asked.signs, d); /* before any file is made */
    if (rc == CAV_OK)
        rc = sumo_run_files(&s->opt, p->road_km, p->sumo_drivers, s->label, &f, d);
    if (rc == CAV_OK && corridor_active(p) && !s->opt.net_given) /* the corridor's own network */
        rc = sumo_corridor_net_for(s->opt.net_path, p, f.net, sizeof f.net, d);
    if (rc == CAV_OK && asked.signs)
        rc = signs_net(&s->opt, p, &f, d);
    if (rc != CAV_OK)
        return rc;
    struct plant_sumo *ps = calloc(1, sizeof *ps);
    if (!ps)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the SUMO plant");
    ps->s = s;
    ps->p = p;
    ps->dr = dr;
    ps->needs = asked;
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
        (rc = run_setup(ps, f.net, d)) != CAV_OK || (rc = psumo_place_initial(ps, d)) != CAV_OK ||
        (rc = run_begin(ps, d)) != CAV_OK)
        goto fail;
    out->ops = &psumo_ops;
    out->impl = ps;
    return CAV_OK;
fail:
    psumo_destroy(ps);
    return rc;
}

static int plant_sumo_label(void *ctx, const char *label, struct diag *d)
{
    struct sumo_session *s = ctx;
    if (strlen(label) >= sizeof s->label)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "run label too long");
    snprintf(s->label, sizeof s->label, "%s", label);
    return CAV_OK;
}

/* The drawn waves close SUMO's gate only with sumo_gate = 1 (psumo_waves_setup). */
static bool plant_sumo_drawn_waves_act(const struct params *p)
{
    return p->sumo_gate != 0;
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
    pf->drawn_waves_act = plant_sumo_drawn_waves_act;
    return CAV_OK;
}

void plant_sumo_factory_release(struct plant_factory *pf)
{
    if (!pf || !pf->ctx)
        return;
    struct sumo_session *s = pf->ctx;
    psumo_session_drop(s);
    free(s);
    pf->ctx = NULL;
}

long plant_sumo_server_pid(const struct plant_factory *pf)
{
    const struct sumo_session *s = pf->ctx;
    return s && s->h ? s->ops->server_pid(s->h) : 0;
}
