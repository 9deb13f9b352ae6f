/*
 * plant_factory.c - each plant's factory maker (see plant_factory.h), one
 * entry a plant in the order of plant_registry.c's table.
 */
#include "plant/plant_factory.h"

#include <string.h>

#include "plant/plant_ctm.h"
#include "plant/plant_sumo.h"

static int ctm_make(const void *options, struct plant_factory *pf, struct diag *d)
{
    (void)options;
    (void)d;
    *pf = plant_ctm_factory;
    return CAV_OK;
}

static int sumo_make(const void *options, struct plant_factory *pf, struct diag *d)
{
    struct sumo_options defaults;
    if (!options) {
        sumo_options_default(&defaults);
        options = &defaults;
    }
    return plant_sumo_factory_init(pf, options, d);
}

static const struct {
    const char *name; /* the registry's */
    int (*make)(const void *options, struct plant_factory *pf, struct diag *d);
    void (*release)(struct plant_factory *pf); /* NULL: nothing to release */
} makers[] = {
    {"ctm", ctm_make, NULL},
    {"sumo", sumo_make, plant_sumo_factory_release},
};
#define N_MAKERS ((int)(sizeof makers / sizeof makers[0]))

int plant_factory_make(const struct plant_kind *k, const void *options, struct plant_factory *pf,
                       struct diag *d)
{
    memset(pf, 0, sizeof *pf);
    for (int i = 0; k && i < N_MAKERS; i++)
        if (strcmp(makers[i].name, k->name) == 0)
            return makers[i].make(options, pf, d);
    return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "plant '%s' has no factory",
                    k ? k->name : "(none)"); /* defensive: the tables disagree */
}

void plant_factory_release(struct plant_factory *pf)
{
    for (int i = 0; pf && pf->name && i < N_MAKERS; i++)
        if (strcmp(makers[i].name, pf->name) == 0 && makers[i].release)
            makers[i].release(pf);
}
