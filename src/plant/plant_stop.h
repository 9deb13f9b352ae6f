/*
 * plant_stop.h - a factory whose plants stop when asked: the one stop
 * check of every front end (the command line's SIGINT and SIGTERM,
 * cli_stop.h; the library's cavsim_set_stop).
 *
 * The wrapped factory opens inner's plants and, before each open and each
 * advance, calls stop(ctx): a signal number N > 0 fails that call with
 * CAV_EIO "interrupted by signal N" naming where (e.g. the output
 * directory), so the run unwinds through its ordinary error path.  No
 * plant (no SUMO) is started after a stop.  stop NULL: inner's plants
 * unwrapped.
 */
#ifndef CAVSIM_PLANT_STOP_H
#define CAVSIM_PLANT_STOP_H

#include "util/diag.h"
#include "plant/plant.h"

struct plant_stop_factory {
    struct plant_factory f; /* pass &f where a factory is wanted */
    const struct plant_factory *inner;
    int (*stop)(void *ctx); /* 0: go on; N > 0: stopped by signal N */
    void *ctx;
    char where[512];
};

/* sf->f opens inner's plants with the check (where copied; NULL: none named). */
void plant_stop_wrap(struct plant_stop_factory *sf, const struct plant_factory *inner,
                     int (*stop)(void *ctx), void *ctx, const char *where);

/* CAV_EIO "interrupted by signal n" naming where (NULL or "": no file). */
int plant_stop_diag(const char *where, int n, struct diag *d);

#endif
