/*
 * forecast.h - how far the observer's CTM sees (issue 32, `cavsim
 * forecast`): during one run, every origin_every_s from the estimate at t
 * (densities, the tracked waves, the actuators commanded at t held at their
 * command until they meet a jam, as the observer models them), the CTM is
 * run ahead with the observer's own assumptions (inflow q0-bar, a free
 * downstream end: no wave it has not seen) by each lead of FORECAST_LEADS_S,
 * and compared with what the plant then did: the density RMSE over the
 * cells, veh/km, and the TTS over the lead time, predicted and the plant's
 * (veh h).  Origins whose longest lead reaches the run's end are left out.
 * The rollouts are mpc's (control/mpc_rollout.h): the same model as the
 * controller plans on.
 */
#ifndef CAVSIM_FORECAST_H
#define CAVSIM_FORECAST_H

#include "core/draw.h"
#include "core/params.h"
#include "experiment/experiment.h"
#include "plant/plant_factory.h"

#define FORECAST_N_LEADS 4
extern const double forecast_leads_s[FORECAST_N_LEADS]; /* 60, 300, 600, 1200 s, in whole
                                                           steps (60 s: 17 x 3.6 s) */

struct forecast_lead {
    int origins;              /* forecasts compared                          */
    double sq_err;            /* sum over origins and cells of (pred - plant)^2 */
    int cells;                /* cells summed                                */
    double tts_pred_veh_h;    /* sum over origins of the predicted TTS over the lead */
    double tts_plant_veh_h;   /* the plant's                                */
    double tts_abs_err_veh_h; /* sum of |pred - plant|                    */
};

struct forecast_result {
    struct forecast_lead lead[FORECAST_N_LEADS];
};

/* One run of case c on dr and pf (the controller of p, as a run), with the
 * forecasts above; CAV_OK or the run's error. */
int experiment_forecast(const struct params *p, const struct draw *dr, enum control_case c,
                        const struct plant_factory *pf, double origin_every_s,
                        struct forecast_result *res, struct diag *d);

#endif
