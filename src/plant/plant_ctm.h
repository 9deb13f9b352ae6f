/*
 * plant_ctm.h - the CTM plant: the extended CTM with the draw's inflow,
 * waves and CAVs as "the real road" behind the plant interface.
 */
#ifndef CAVSIM_PLANT_CTM_H
#define CAVSIM_PLANT_CTM_H

#include "core/ctm.h"
#include "core/ctm_corridor.h"
#include "core/draw.h"
#include "plant/fleet.h"
#include "core/params.h"
#include "plant/plant.h"
#include "plant/waves.h"

struct plant_ctm {
    const struct params *p; /* borrowed, outlives the plant */
    const struct draw *dr;  /* borrowed                     */
    struct ctm_state road;
    struct wave_set waves;
    struct fleet fleet;
    struct plant_wave wave_view[PARAMS_MAX_WAVES];
    double *ref; /* [PROFILE_MAX] scratch        */
    int step;
    double tts_veh_h;
    /* the corridor (src/core/ctm_corridor.h); NULL on the paper's road */
    struct corridor *corridor;
    struct ctm_ramps ramps;
    double onramp_vehh[CORRIDOR_MAX_RAMPS]; /* this step's on-ramp demand, veh/h */
    int n_signs;
    double *limit_kmh; /* [n_signs] the signs' limits last commanded (V: none) */
};

/* The CTM plant's factory (ctx unused). */
extern const struct plant_factory plant_ctm_factory;

/* Open a CTM plant on (p, dr); both must outlive it.  needs: nothing
 * changes (it shows signs always and has no local view).  CAV_OK/CAV_ENOMEM. */
int plant_ctm_open(void *ctx, const struct params *p, const struct draw *dr,
                   const struct plant_needs *needs, struct plant *out, struct diag *d);

#endif
