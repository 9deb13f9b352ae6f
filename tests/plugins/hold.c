/*
 * hold.c - a controller plug-in built only for the tests, in one file, on
 * include/cavsim.h alone: "hold" commands every actuator to a fixed speed,
 * its one key hold_kmh ([hold] hold_kmh = 30 in a scenario, --set
 * hold_kmh=30, a sweep variant hold+hold_kmh=30).  Its check refuses a hold
 * at or above V (it would command no one).
 *
 * The Makefile's test rules build it as build/tests/plugins/hold.so; a
 * program registers it with one call, cavsim_plugin_init(reg, ...), which
 * `cavsim --plugin build/tests/plugins/hold.so COMMAND` and the Python
 * package's load_plugin make through cavsim_load_plugin.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include "cavsim.h"

struct hold_params {
    double hold_kmh; /* the speed every actuator is held at, km/h */
};

struct hold_state {
    double hold_kmh;
};

static int hold_check(void *app_data, const void *block, const cavsim_controller_run *run,
                      cavsim_controller_error *err)
{
    const struct hold_params *q = block;
    (void)app_data;
    if (q->hold_kmh < run->v_kmh)
        return CAVSIM_OK;
    snprintf(err->field, sizeof err->field, "hold_kmh");
    snprintf(err->reason, sizeof err->reason, "hold_kmh (%g) must be below v_kmh (%g)", q->hold_kmh,
             run->v_kmh);
    return CAVSIM_EINVAL;
}

static int hold_open(void *app_data, const void *block, const cavsim_controller_run *run,
                     void **state, cavsim_controller_error *err)
{
    (void)app_data, (void)run;
    struct hold_state *s = malloc(sizeof *s);
    if (!s) {
        snprintf(err->reason, sizeof err->reason, "out of memory");
        return CAVSIM_ENOMEM;
    }
    s->hold_kmh = ((const struct hold_params *)block)->hold_kmh;
    *state = s;
    return CAVSIM_OK;
}

static int hold_step(void *state, const cavsim_controller_view *view, double *u_kmh)
{
    const struct hold_state *s = state;
    int n = 0;
    for (int k = 0; k < view->n_cavs; k++)
        if (view->cav_type[k] == 2) { /* an actuator */
            u_kmh[k] = s->hold_kmh;
            n++;
        }
    return n;
}

static void hold_close(void *state)
{
    free(state);
}

static const cavsim_controller_key hold_keys[] = {
    {"hold_kmh", NULL, CAVSIM_KEY_DOUBLE, offsetof(struct hold_params, hold_kmh), 50.0, 0.0, 250.0,
     CAVSIM_KEY_MIN_OPEN, "km/h", "hold: the speed every actuator is held at, km/h; below V"},
};

static const cavsim_controller hold = {
    CAVSIM_CONTROLLER_ABI,
    "hold",
    hold_keys,
    1,
    sizeof(struct hold_params),
    0,
    NULL,
    hold_check,
    hold_open,
    hold_step,
    hold_close,
};

/* The one call that adds it (CAVSIM_PLUGIN_INIT). */
__attribute__((visibility("default"))) int cavsim_plugin_init(cavsim_register_fn reg, char *errbuf,
                                                              size_t errsize)
{
    return reg(&hold, errbuf, errsize);
}
