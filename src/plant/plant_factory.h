/*
 * plant_factory.h - a plant's factory made from its kind (plant_registry.h),
 * so that a front end holds a kind and a factory, never a plant's type.
 * The makers are in the registry's order (plant_factory.c).
 */
#ifndef CAVSIM_PLANT_FACTORY_H
#define CAVSIM_PLANT_FACTORY_H

#include "util/diag.h"
#include "plant/plant.h"
#include "plant/plant_registry.h"

/*
 * The factory of plant k into *pf, with options: the plant's own type
 * (struct sumo_options for SUMO; ignored by a plant without options,
 * caps.options false).  Nothing starts when it is made (SUMO starts at the
 * first open).  CAV_OK, or the plant's error; release with
 * plant_factory_release either way.
 */
int plant_factory_make(const struct plant_kind *k, const void *options, struct plant_factory *pf,
                       struct diag *d);

/* Release what plant_factory_make made (a zeroed pf is fine). */
void plant_factory_release(struct plant_factory *pf);

#endif
