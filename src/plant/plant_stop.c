/*
 * plant_stop.c - plants that stop when asked (see plant_stop.h).
 */
#include "plant/plant_stop.h"

#include <stdio.h>
#include <stdlib.h>

int plant_stop_diag(const char *where, int n, struct diag *d)
{
    return diag_set(d, CAV_EIO, where && where[0] ? where : NULL, 0, NULL,
                    "interrupted by signal %d", n);
}

static int stop_check(const struct plant_stop_factory *sf, struct diag *d)
{
    int n = sf->stop(sf->ctx);
    return n == 0 ? CAV_OK : plant_stop_diag(sf->where, n, d);
}

/* ---- the wrapped plant: inner's, with the check before each step ---- */

struct stopping_plant {
    struct plant_ops ops; /* inner's name, the functions below */
    struct plant inner;
    const struct plant_stop_factory *sf;
};

static int sp_observe(void *impl, struct plant_view *view, struct diag *d)
{
    struct stopping_plant *sp = impl;
    return sp->inner.ops->observe(sp->inner.impl, view, d);
}

static int sp_command(void *impl, const struct plant_command *cmd, struct diag *d)
{
    struct stopping_plant *sp = impl;
    return sp->inner.ops->command(sp->inner.impl, cmd, d);
}

static int sp_advance(void *impl, struct diag *d)
{
    struct stopping_plant *sp = impl;
    int rc = stop_check(sp->sf, d);
    return rc != CAV_OK ? rc : sp->inner.ops->advance(sp->inner.impl, d);
}

static void sp_destroy(void *impl)
{
    struct stopping_plant *sp = impl;
    sp->inner.ops->destroy(sp->inner.impl);
    free(sp);
}

static int sf_open(void *ctx, const struct params *p, const struct draw *dr,
                   const struct plant_needs *needs, struct plant *out, struct diag *d)
{
    const struct plant_stop_factory *sf = ctx;
    int rc = stop_check(sf, d); /* no plant (no SUMO) started after a stop */
    if (rc != CAV_OK)
        return rc;
    struct stopping_plant *sp = calloc(1, sizeof *sp);
    if (!sp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if ((rc = sf->inner->open(sf->inner->ctx, p, dr, needs, &sp->inner, d)) != CAV_OK) {
        free(sp);
        return rc;
    }
    sp->ops =
        (struct plant_ops){sp->inner.ops->name, sp_observe, sp_command, sp_advance, sp_destroy};
    sp->sf = sf;
    out->ops = &sp->ops;
    out->impl = sp;
    return CAV_OK;
}

static int sf_label(void *ctx, const char *label, struct diag *d)
{
    const struct plant_stop_factory *sf = ctx;
    return sf->inner->label(sf->inner->ctx, label, d);
}

void plant_stop_wrap(struct plant_stop_factory *sf, const struct plant_factory *inner,
                     int (*stop)(void *ctx), void *ctx, const char *where)
{
    sf->inner = inner;
    sf->stop = stop;
    sf->ctx = ctx;
    snprintf(sf->where, sizeof sf->where, "%s", where ? where : "");
    if (!stop) {
        sf->f = *inner;
        return;
    }
    sf->f = (struct plant_factory){inner->name,
                                   sf_open,
                                   sf,
                                   inner->label ? sf_label : NULL,
                                   inner->uncontrolled_ignores_cavs,
                                   inner->has_local_view,
                                   inner->drawn_waves_act};
}
