/*
 * cavsim_plugin.c - controllers added by a C program (include/cavsim.h,
 * "controllers as plug-ins"): cavsim_register_controller turns a public
 * cavsim_controller (plain C types) into a struct controller_ops of the
 * registry (control/controller.h) whose open, step and close are the
 * adapters here, and cavsim_load_plugin loads a shared object that does so.
 *
 * The adapter's state holds the plug-in's own state and the arrays of its
 * view (cavsim_controller_view), allocated at open to the draw's CAV count
 * and the tracker's capacity, so that a step fills them and allocates
 * nothing.  What a registration allocates (its ops, a copy of the
 * caller's cavsim_controller, its key table) is kept for the life of the
 * process, as the registry keeps the pointers.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cavsim.h>

#include "control/controller.h"
#include "io/scenario.h"
#include "util/diag.h"

struct plugin_state {
    const cavsim_controller *c;
    const struct params *p; /* the run's: V, the cells */
    void *inner;            /* the plug-in's own state */
    int cap;                /* CAVs the arrays hold: the draw's */
    int *id, *type, *measured;
    double *y, *v, *gap, *lead;
    int wid[TRACKER_MAX], wtail[TRACKER_MAX], whead[TRACKER_MAX];
    double wz[TRACKER_MAX], wrc[TRACKER_MAX], wrd[TRACKER_MAX], wl[TRACKER_MAX];
};

static cavsim_controller_run run_of(const struct params *p, const struct draw *dr)
{
    cavsim_controller_run r = {
        p->road_km,   p->cell_km, p->step_s,           p->v_kmh,
        p->u_min_kmh, p->n_cells, dr ? dr->n_cavs : 0, dr ? dr->seed : p->seed};
    return r;
}

/* The plug-in's error as ours (field its key, or "controller"). */
static int plugin_failed(const cavsim_controller *c, int rc, const cavsim_controller_error *e,
                         struct diag *d)
{
    char field[64], reason[256];
    snprintf(field, sizeof field, "%s", e->field[0] ? e->field : "controller");
    snprintf(reason, sizeof reason, "%s", e->reason[0] ? e->reason : "refused");
    int code = rc == CAVSIM_ENOMEM ? CAV_ENOMEM : CAV_EINVAL;
    (void)c;
    return diag_set(d, code, NULL, 0, field, "%s", reason);
}

static int plugin_check(const struct controller_ops *self, const struct params *p,
                        const void *block, struct diag *d)
{
    const cavsim_controller *c = self->app_data;
    if (!c->check)
        return CAV_OK;
    cavsim_controller_error e = {"", ""};
    cavsim_controller_run r = run_of(p, NULL);
    int rc = c->check(c->app_data, block, &r, &e);
    return rc == CAVSIM_OK ? CAV_OK : plugin_failed(c, rc, &e, d);
}

static void plugin_close(void *state)
{
    struct plugin_state *s = state;
    if (!s)
        return;
    if (s->inner)
        s->c->close(s->inner);
    free(s->id), free(s->type), free(s->measured);
    free(s->y), free(s->v), free(s->gap), free(s->lead);
    free(s);
}

static int plugin_open(const struct controller_ops *self, const struct params *p, const void *block,
                       const struct draw *dr, void **state, struct diag *d)
{
    const cavsim_controller *c = self->app_data;
    struct plugin_state *s = calloc(1, sizeof *s);
    *state = NULL;
    if (!s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory");
    s->c = c;
    s->p = p;
    s->cap = dr->n_cavs > 0 ? dr->n_cavs : 1;
    size_t n = (size_t)s->cap, cells = (size_t)(p->n_cells > 0 ? p->n_cells : 1);
    s->id = malloc(n * sizeof *s->id), s->type = malloc(n * sizeof *s->type);
    s->measured = malloc(cells * sizeof *s->measured);
    s->y = malloc(n * sizeof *s->y), s->v = malloc(n * sizeof *s->v);
    s->gap = malloc(n * sizeof *s->gap), s->lead = malloc(n * sizeof *s->lead);
    if (!s->id || !s->type || !s->measured || !s->y || !s->v || !s->gap || !s->lead) {
        plugin_close(s);
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory");
    }
    cavsim_controller_error e = {"", ""};
    cavsim_controller_run r = run_of(p, dr);
    int rc = c->open(c->app_data, block, &r, &s->inner, &e);
    if (rc != CAVSIM_OK) {
        s->inner = NULL; /* the contract: it owns nothing then */
        plugin_close(s);
        return plugin_failed(c, rc, &e, d);
    }
    *state = s;
    return CAV_OK;
}

/* The view of in, in s's arrays. */
static cavsim_controller_view view_of(struct plugin_state *s, const struct controller_input *in,
                                      int n_cells)
{
    int n = in->n < s->cap ? in->n : s->cap; /* defensive: a view holds the draw's CAVs at most */
    for (int k = 0; k < n; k++) {
        const struct plant_cav *c = &in->cavs[k];
        s->id[k] = c->id, s->type[k] = (int)c->type, s->y[k] = c->y_km, s->v[k] = c->v_kmh;
        s->gap[k] = c->gap_m, s->lead[k] = c->leader_v_kmh;
    }
    for (int i = 0; i < n_cells; i++)
        s->measured[i] = in->measured && in->measured[i];
    int nw = in->tr ? in->tr->n : 0;
    for (int w = 0; w < nw; w++) {
        const struct tracked_wave *t = &in->tr->w[w];
        s->wid[w] = t->id, s->wtail[w] = t->tail_cell, s->whead[w] = t->head_cell;
        s->wz[w] = t->z_km, s->wrc[w] = t->rho_c, s->wrd[w] = t->rho_d, s->wl[w] = t->lambda_kmh;
    }
    cavsim_controller_view v = {in->t_s,  n_cells, in->rho_hat, s->measured, n,    s->id,  s->type,
                                s->y,     s->v,    s->gap,      s->lead,     nw,   s->wid, s->wtail,
                                s->whead, s->wz,   s->wrc,      s->wrd,      s->wl};
    return v;
}

/* The step of the plug-in; the CAVs it may not command are left at V. */
static int plugin_step_on(struct plugin_state *s, const struct params *p,
                          const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    cavsim_controller_view v = view_of(s, in, p->n_cells);
    for (int k = 0; k < in->n; k++) {
        u_kmh[k] = p->v_kmh;
        if (focus_wave)
            focus_wave[k] = CONTROLLER_NO_FOCUS;
    }
    s->c->step(s->inner, &v, u_kmh);
    int commanded = 0;
    for (int k = 0; k < in->n; k++) {
        if (in->cavs[k].type != CAV_ACTUATOR || !(u_kmh[k] < p->v_kmh) || !(u_kmh[k] >= 0.0))
            u_kmh[k] = p->v_kmh; /* not its to command, or not a speed */
        else
            commanded++;
    }
    return commanded;
}

/* The registry's ops of one plug-in, with its key table. */
struct plugin_ops {
    struct controller_ops ops; /* the registry holds &ops */
    struct controller_key *keys;
    cavsim_controller desc; /* a copy of the caller's; ops.app_data points here */
};

static int plugin_step(void *state, const struct controller_input *in, double *u_kmh,
                       int *focus_wave)
{
    struct plugin_state *s = state;
    return plugin_step_on(s, s->p, in, u_kmh, focus_wave);
}

static int set_err(char *errbuf, size_t errsize, int rc, const char *fmt, const char *a,
                   const char *b)
{
    if (errbuf && errsize > 0)
        snprintf(errbuf, errsize, fmt, a, b);
    return rc;
}

/* c's keys as the registry's. */
static struct controller_key *keys_of(const cavsim_controller *c)
{
    struct controller_key *k = calloc((size_t)(c->n_keys > 0 ? c->n_keys : 1), sizeof *k);
    for (int i = 0; k && i < c->n_keys; i++) {
        const cavsim_controller_key *pk = &c->keys[i];
        k[i] = (struct controller_key){
            pk->key,
            pk->id,
            pk->type == CAVSIM_KEY_INT ? CONTROLLER_KEY_INT : CONTROLLER_KEY_DOUBLE,
            pk->offset,
            pk->def,
            pk->min,
            pk->max,
            pk->flags & (CONTROLLER_KEY_MIN_OPEN | CONTROLLER_KEY_MAX_OPEN),
            pk->unit,
            pk->help};
        if (pk->type != CAVSIM_KEY_INT && pk->type != CAVSIM_KEY_DOUBLE)
            k[i].type = (enum controller_key_type)99; /* refused by the registry */
    }
    return k;
}

/* Its key ids are not the scenario's own. */
static bool scenario_has_id(const char *id)
{
    return scenario_key_taken(id);
}

int cavsim_register_controller(const cavsim_controller *c, char *errbuf, size_t errsize)
{
    if (!c || c->abi != CAVSIM_CONTROLLER_ABI)
        return set_err(errbuf, errsize, CAVSIM_EINVAL,
                       "controller: %s%s (CAVSIM_CONTROLLER_ABI of this header)",
                       c ? "another ABI" : "NULL", "");
    if (c->n_keys < 0 || (c->n_keys > 0 && !c->keys))
        return set_err(errbuf, errsize, CAVSIM_EINVAL, "controller %s: %s", c->name ? c->name : "?",
                       "a key count without keys");
    struct plugin_ops *po = calloc(1, sizeof *po);
    struct controller_key *keys = keys_of(c);
    if (!po || !keys) {
        free(po), free(keys);
        return set_err(errbuf, errsize, CAVSIM_ENOMEM, "controller %s: %s", c->name ? c->name : "?",
                       "out of memory");
    }
    po->keys = keys;
    po->desc = *c;
    c = &po->desc;
    po->ops = (struct controller_ops){.name = c->name,
                                      .keys = keys,
                                      .n_keys = c->n_keys,
                                      .block_size = c->block_size,
                                      .check = plugin_check,
                                      .open = plugin_open,
                                      .step = plugin_step,
                                      .close = plugin_close,
                                      .needs_local_view = c->needs_local_view != 0,
                                      .app_data = c};
    if (!c->open || !c->step || !c->close)
        po->ops.open = NULL; /* refused below, naming what is missing */
    struct diag d;
    diag_clear(&d);
    int rc = controller_register(&po->ops, scenario_has_id, &d);
    if (rc != CAV_OK) {
        free(po), free(keys);
        return set_err(errbuf, errsize, rc == CAV_ENOMEM ? CAVSIM_ENOMEM : CAVSIM_EINVAL, "%s%s",
                       d.reason, "");
    }
    if (errbuf && errsize > 0)
        errbuf[0] = '\0';
    return CAVSIM_OK;
}

int cavsim_load_plugin(const char *path, char *errbuf, size_t errsize)
{
    if (!path)
        return set_err(errbuf, errsize, CAVSIM_EINVAL, "plugin: %s%s", "no path", "");
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        return set_err(errbuf, errsize, CAVSIM_EIO, "%s: cannot load: %s", path, e ? e : "?");
    }
    cavsim_plugin_init_fn init;
    void *sym = dlsym(h, CAVSIM_PLUGIN_INIT);
    memcpy(&init, &sym, sizeof init); /* a data pointer to a function pointer, as POSIX allows */
    if (!sym)
        return set_err(errbuf, errsize, CAVSIM_EIO, "%s: no function %s", path, CAVSIM_PLUGIN_INIT);
    char msg[512] = "";
    int rc = init(cavsim_register_controller, msg, sizeof msg);
    if (rc != CAVSIM_OK)
        return set_err(errbuf, errsize, rc, "%s: %s", path, msg[0] ? msg : "its init failed");
    if (errbuf && errsize > 0)
        errbuf[0] = '\0';
    return CAVSIM_OK;
    /* h is never closed: the registry keeps pointers into the object */
}
