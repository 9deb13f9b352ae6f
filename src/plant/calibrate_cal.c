/*
 * calibrate_cal.c - the pieces the calibration experiments share (see
 * calibrate_cal.h).
 */
#include "plant/calibrate_cal.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plant/sumo_args.h"
#include "plant/sumo_load.h"
#include "util/stop_signal.h"
#include "util/csvio.h"

int cal_fail(struct cal *c, const char *what)
{
    return diag_set(c->d, CAV_EPLANT, NULL, 0, NULL, "calibration: SUMO (%s) %s: %s", c->ops->name,
                    what, c->h ? c->ops->last_error(c->h) : "not running");
}

/* The freeway's two routes, or a corridor's from piece 0 and each on-ramp. */
static int cal_routes(struct cal *c)
{
    if (!c->lay) {
        const char *r_entry[] = {"entry", "main", "gate", "exit"};
        const char *r_main[] = {"main", "gate", "exit"};
        if (c->ops->add_route(c->h, "r_entry", r_entry, 4) != SHIM_OK ||
            c->ops->add_route(c->h, "r_main", r_main, 3) != SHIM_OK)
            return cal_fail(c, "adding routes");
        return CAV_OK;
    }
    for (int on = -1; on < c->lay->n_on; on++) {
        const char *edges[SUMO_CORRIDOR_ROUTE_MAX];
        struct sumo_corridor_names names;
        char id[32];
        int n = sumo_corridor_route(c->lay, 0, on, -1, id, sizeof id, edges, &names);
        if (c->ops->add_route(c->h, id, edges, n) != SHIM_OK)
            return cal_fail(c, "adding the corridor's routes");
    }
    return CAV_OK;
}

int cal_load(struct cal *c, int seed)
{
    char step[32], seeds[32];
    snprintf(step, sizeof step, "%g", c->opt->step_length_s);
    snprintf(seeds, sizeof seeds, "%d", seed);
    const char *argv[] = {"-n",      c->net,          "-a",
                          c->vtypes, "--step-length", step,
                          "--seed",  seeds,           PLANT_SUMO_COMMON_ARGS};
    int argc = (int)(sizeof argv / sizeof argv[0]);
    if (c->h) {
        if (c->ops->load(c->h, argv, argc) != SHIM_OK)
            return cal_fail(c, "load");
    } else {
        char err[600];
        const char *bin = c->opt->binary[0] ? c->opt->binary : "sumo";
        struct sumo_shim_start st = {bin, c->opt->connect_host[0] ? c->opt->connect_host : NULL,
                                     c->opt->connect_port, argv, argc};
        if (c->ops->open(&c->h, &st, err, sizeof err) != SHIM_OK) {
            c->h = NULL;
            return diag_set(c->d, CAV_EPLANT, c->net, 0, NULL,
                            "calibration: SUMO did not start: %s", err);
        }
    }
    int rc = cal_routes(c);
    if (rc != CAV_OK)
        return rc;
    for (int k = 0; k < CAL_MAX_VEH; k++) {
        c->prev_pos[k] = c->cur_pos[k] = -1.0;
        c->cur_speed[k] = 0.0;
        c->origin[k] = 0;
    }
    c->next_id = 0;
    c->t = 0.0;
    return CAV_OK;
}

int cal_demand_kind(struct cal *c, const char *route, char kind, double q, double t0, double t1)
{
    char id[32], dep[32];
    for (double t = t0; t < t1 && c->next_id < CAL_MAX_VEH; t += 3600.0 / q) {
        c->origin[c->next_id] = kind;
        snprintf(id, sizeof id, "%c%d", kind, c->next_id++);
        snprintf(dep, sizeof dep, "%.3f", t);
        if (c->ops->add_vehicle(c->h, id, route, "human", dep, c->depart_lane, "base",
                                c->opt->depart_speed) != SHIM_OK)
            return cal_fail(c, "adding a vehicle");
    }
    return CAV_OK;
}

int cal_demand(struct cal *c, const char *route, double q, double t0, double t1)
{
    return cal_demand_kind(c, route, 'h', q, t0, t1);
}

/* Read one main-line edge starting at x0 (m) into cur_pos and cur_speed. */
static int cal_read(struct cal *c, const char *edge, double x0)
{
    if (c->ops->read_edge(c->h, edge, &c->v) != SHIM_OK)
        return cal_fail(c, "read");
    for (int k = 0; k < c->v.n; k++) {
        long num = c->v.num[k];
        if (num >= 0 && num < c->next_id && c->v.kind[k] == c->origin[num]) {
            c->cur_pos[num] = x0 + c->v.pos_m[k];
            c->cur_speed[num] = c->v.speed_ms[k];
        }
    }
    return CAV_OK;
}

int cal_step(struct cal *c, double t)
{
    if (stop_signal_caught()) /* SIGINT or SIGTERM noted: stop here */
        return diag_set(c->d, CAV_EIO, NULL, 0, NULL, "interrupted by signal %d",
                        stop_signal_caught());
    if (c->ops->step(c->h, t) != SHIM_OK)
        return cal_fail(c, "step");
    c->t = t;
    double *tmp = c->prev_pos;
    c->prev_pos = c->cur_pos;
    c->cur_pos = tmp;
    for (int k = 0; k < c->next_id; k++)
        c->cur_pos[k] = -1.0;
    if (!c->lay)
        return cal_read(c, "main", 0.0);
    for (int e = 0; e < c->lay->n; e++) {
        int rc = cal_read(c, c->lay->piece[e].id, c->lay->piece[e].x0_m);
        if (rc != CAV_OK)
            return rc;
    }
    return CAV_OK;
}

int cal_crossed_kind(const struct cal *c, double x, char kind)
{
    int n = 0;
    for (int k = 0; k < c->next_id; k++)
        if (c->prev_pos[k] >= 0.0 && c->prev_pos[k] < x && c->cur_pos[k] >= x &&
            (!kind || c->origin[k] == kind))
            n++;
    return n;
}

int cal_crossed(const struct cal *c, double x)
{
    return cal_crossed_kind(c, x, 0);
}

void cal_header(FILE *f)
{
    if (!f)
        return;
    static const char *const header[] = {"quantity", "value", "unit", "ctm", "comment", NULL};
    struct csv_writer w;
    csv_writer_wrap(&w, f, "calibration report");
    w.flush_each_row = true;
    csv_header(&w, header);
}

void cal_row(FILE *f, const char *q, double v, const char *unit, double ctm, const char *note)
{
    if (!f)
        return;
    struct csv_writer w;
    csv_writer_wrap(&w, f, "calibration report");
    w.flush_each_row = true;
    csv_field_str(&w, q);
    csv_field_num(&w, v, 6);
    csv_field_str(&w, unit);
    csv_field_num(&w, ctm, 6);
    csv_field_str(&w, note);
    csv_row_end(&w);
}

int cal_open(struct cal *c, const struct sumo_options *opt, const char *net, const char *drivers,
             const struct sumo_corridor_layout *lay, struct diag *d)
{
    memset(c, 0, sizeof *c);
    c->opt = opt;
    c->d = d;
    c->lay = lay;
    c->depart_lane = lay ? "free" : "best";
    int rc = sumo_load_shim(opt->backend, &c->ops, d);
    if (rc != CAV_OK)
        return rc;
    snprintf(c->net, sizeof c->net, "%s", net);
    sumo_options_vtypes(opt, drivers, c->vtypes, sizeof c->vtypes);
    if (access(c->net, R_OK) != 0)
        return diag_set(d, CAV_EIO, c->net, 0, "sumo-net",
                        "cannot read the SUMO network (build it with make)");
    if (access(c->vtypes, R_OK) != 0)
        return diag_set(d, CAV_EIO, c->vtypes, 0, "sumo-vtypes",
                        "cannot read the SUMO vehicle types");
    c->prev_pos = malloc(CAL_MAX_VEH * sizeof *c->prev_pos);
    c->cur_pos = malloc(CAL_MAX_VEH * sizeof *c->cur_pos);
    c->cur_speed = malloc(CAL_MAX_VEH * sizeof *c->cur_speed);
    c->origin = malloc(CAL_MAX_VEH);
    if (!c->prev_pos || !c->cur_pos || !c->cur_speed || !c->origin) {
        cal_close(c);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    }
    return CAV_OK;
}

void cal_close(struct cal *c)
{
    if (c->h)
        c->ops->close(c->h);
    c->h = NULL;
    free(c->prev_pos);
    free(c->cur_pos);
    free(c->cur_speed);
    free(c->origin);
    c->prev_pos = c->cur_pos = c->cur_speed = NULL;
    c->origin = NULL;
}
