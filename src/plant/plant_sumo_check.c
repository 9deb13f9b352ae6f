/*
 * plant_sumo_check.c - what the SUMO plant can run, decided from the
 * parameters alone (see plant_sumo.h): no SUMO, no file, so that the
 * controllers' check before any output (controller_check_plant) and the
 * scenario fuzzer link it without the plant.
 */
#include "plant/plant_sumo.h"

#include "core/corridor.h"

int plant_sumo_check_signs(const struct params *p, bool signs, struct diag *d)
{
    if (signs && corridor_active(p))
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "'%s' shows speed-limit signs, which the SUMO plant builds as one edge "
                        "per sign on the paper's road only, not on a corridor's network "
                        "(its pieces and ramps): run it on a corridor with --plant ctm",
                        p->controller);
    return CAV_OK;
}
