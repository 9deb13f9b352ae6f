/*
 * experiment.h - one closed-loop run: a plant, the observer, the wave
 * tracker, the trigger and the controller, stepped together.
 *
 * experiment_run() owns the loop of plant.h: observe, measure, estimate,
 * trigger, control, command, advance; it accumulates TTS, messages and the
 * reconstruction error, and optionally hands each step to a sink (the
 * per-step tables density, estimate, cavs, waves: io/run_output.h).  It
 * knows nothing about which plant it drives: a plant_factory opens one for
 * a (params, draw) pair.
 */
#ifndef CAVSIM_EXPERIMENT_H
#define CAVSIM_EXPERIMENT_H

#include <math.h>
#include <stdbool.h>

#include "util/csvio.h"
#include "util/diag.h"
#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"

struct tracker;

/* One step's state as the per-step tables see it, at t_s after the control
 * (stage 5): the pointers are the run's, valid during the call. */
struct step_record {
    double t_s;                 /* s                                        */
    const struct plant_view *v; /* truth, CAVs, the plant's waves           */
    const double *rho_hat;      /* [v->n_cells] the estimate, veh/km        */
    const double *u_kmh;        /* [v->n_cavs] the speeds commanded         */
    const bool *sensing;        /* [v->n_cavs] each CAV reporting at t      */
    const struct tracker *tr;   /* the tracked waves                        */
};

/*
 * Where a run's steps go (the per-step tables: io/run_output.h's
 * run_outputs_sink writes their rows).  step is called once per step, with
 * the run's parameters; an error it returns stops the run (e.g. the output
 * limit).  A NULL sink: nothing written.
 */
struct step_sink {
    int (*step)(void *ctx, const struct params *p, const struct step_record *r, struct diag *d);
    void *ctx;
};

struct run_result {
    double tts_veh_h;       /* total time spent on segment + queue     */
    double tts_min_veh_h;   /* q0/V * l * t_sim                        */
    double veh_in, veh_out; /* vehicles that entered / left the segment */
    double queue_end_veh;   /* n_0 at the end                          */
    long long messages;     /* sensing reports: sensing CAVs x steps (full: cells x steps) */
    double rmse;            /* RMSE of rho_hat against rho over all cells and steps, veh/km */
    double wall_s;          /* wall-clock time of the run              */
    double fuel_kg, co2_kg; /* fuel burnt and CO2 emitted on the segment
                               (SUMO's emission model); NaN on the CTM */
};

/*
 * Run case c on a plant opened by pf for (p, dr).  out may be NULL.
 * Returns CAV_OK or the plant's / the writers' error with d filled; rows
 * already written stay written.
 */
int experiment_run(const struct params *p, const struct draw *dr, enum control_case c,
                   const struct plant_factory *pf, const struct step_sink *out,
                   struct run_result *res, struct diag *d);

/*
 * The same loop, stepped by its caller (GSL's initialise, iterate, test):
 *
 *     experiment_session_open(p, dr, c, pf, out, &s, d);
 *     while (!experiment_session_done(s))
 *         experiment_session_step(s, d);     (read the state, override, between steps)
 *     experiment_session_finish(s, &res, d);
 *     experiment_session_close(s);
 *
 * experiment_run is exactly that.  Between steps the session is at
 * t = step * T with the plant observed, the cells reported and the waves
 * tracked (the state the controller sees); a step runs the control, writes
 * the rows, commands and advances the plant, predicts, and then observes,
 * senses and tracks the next t.  After an error every call but close is
 * refused.  The pointers of the accessors are the session's, valid until
 * the next step or close.
 */
struct experiment_session;

/* Open the plant pf makes for (p, dr) and the estimator and controller on
 * it; *s is NULL on error (nothing left open).  p, dr, pf and out must
 * outlive the session. */
int experiment_session_open(const struct params *p, const struct draw *dr, enum control_case c,
                            const struct plant_factory *pf, const struct step_sink *out,
                            struct experiment_session **s, struct diag *d);
/* The same, the plant opened with ask's needs as well as those of p's
 * controller (ask NULL: none; the library's cavsim_set_local_view). */
int experiment_session_open_asking(const struct params *p, const struct draw *dr,
                                   enum control_case c, const struct plant_factory *pf,
                                   const struct plant_needs *ask, const struct step_sink *out,
                                   struct experiment_session **s, struct diag *d);
/* One T; CAV_EINVAL at the end or after an error. */
int experiment_session_step(struct experiment_session *s, struct diag *d);
/* At the end (every step run) or failed. */
bool experiment_session_done(const struct experiment_session *s);
/* The totals of a run stepped to its end (CAV_EINVAL before it). */
int experiment_session_finish(struct experiment_session *s, struct run_result *res, struct diag *d);
void experiment_session_close(struct experiment_session *s); /* NULL is fine */
/*
 * At the next step, CAV ids[i] (draw ids of CAVs in the current state) get
 * u_kmh[i] (>= 0, km/h; >= V releases) instead of the controller's speed;
 * the tracker and the prediction see the speed given.  CAV_EINVAL naming
 * the id if one is not on the road (nothing is set then).
 */
int experiment_session_override(struct experiment_session *s, int n, const int *ids,
                                const double *u_kmh, struct diag *d);
/* The parameters as the estimator knows the plant (params_for_plant). */
const struct params *experiment_session_params(const struct experiment_session *s);
int experiment_session_step_index(const struct experiment_session *s); /* 0..n_steps */
/* The plant's view at the current t (truth, CAVs downstream first). */
const struct plant_view *experiment_session_view(const struct experiment_session *s);
const double *experiment_session_estimate(const struct experiment_session *s); /* [n_cells] */
const bool *experiment_session_measured(const struct experiment_session *s);   /* [n_cells] */
/* The speed last commanded to each CAV, by draw id ([draw CAVs]; V before any). */
const double *experiment_session_last_command(const struct experiment_session *s);
/* Each CAV of the view reporting at this t ([view n_cavs]). */
const bool *experiment_session_sensing(const struct experiment_session *s);
const struct tracker *experiment_session_tracker(const struct experiment_session *s);

/* What p's controller asks of the plant: the actuators' local view
 * (controller_ops.needs_local_view), speed-limit signs (controller_ops.signs). */
struct plant_needs experiment_plant_needs(const struct params *p);

/* x / x_unc, e.g. fuel against case none of the same draw; NaN if either
 * is NaN (a plant without emissions) or x_unc is not positive. */
double experiment_plain_ratio(double x, double x_unc);

/*
 * The delay ratio (tts - tts_min) / (tts_unc - tts_min), all in veh*h, with
 * tts_unc the TTS of case none of the same draw and tts_min the least TTS
 * the inflow allows.  NaN (an empty field) where the denominator, the delay
 * case none has, is below EXPERIMENT_REMOVABLE_MIN_VEH_H (1 veh*h) or any
 * input is NaN: the same rule as the removable ratio's, as a ratio of two
 * near-zero (or negative) delays is noise that flips sign.  (Case none's
 * own ratio is 1 by definition; the sweep and the CLI write it so.)
 */
double experiment_delay_ratio(double tts, double tts_unc, double tts_min);

/*
 * The least delay the waves of a draw must cost, TTS_unc - TTS_free in
 * veh*h, for its removable ratio to be defined.  Below it the ratio is of
 * two near-zero numbers, and so noise (one vehicle held a few minutes is
 * 0.1 veh*h): the row has nothing to remove, and its ratio is NaN.
 */
#define EXPERIMENT_REMOVABLE_MIN_VEH_H 1.0

/*
 * The share of the waves' cost that a run leaves:
 * (tts - tts_free) / (tts_unc - tts_free), all in veh*h, with tts_unc the
 * TTS of case none and tts_free that of the same draw without its waves
 * (draw_without_waves).  0: every wave's cost removed; 1: none removed
 * (case none is exactly 1).  NaN if tts_unc - tts_free is below
 * EXPERIMENT_REMOVABLE_MIN_VEH_H (or any input is NaN).
 */
double experiment_removable_ratio(double tts, double tts_unc, double tts_free);

/*
 * TTS_free: the TTS of case none on dr with its waves removed (the same
 * inflow, humans and CAVs), veh*h, into *tts.  Returns experiment_run's code.
 */
int experiment_free_tts(const struct params *p, const struct draw *dr,
                        const struct plant_factory *pf, double *tts, struct diag *d);

/*
 * What one draw's runs are measured against, on one plant: case none on
 * the draw (its TTS, fuel and CO2) and case none on the draw without its
 * waves (TTS_free).  have_*: known.  A caller that runs several cases of a
 * draw passes the same refs to each, so each reference runs once; one that
 * knows them already (a sweep reusing the case-none runs of a draw seed
 * over its grid points, when plant_factory.uncontrolled_ignores_cavs)
 * fills them in beforehand, and nothing more is run for them.
 */
struct experiment_refs {
    bool have_unc;
    double tts_unc_veh_h, fuel_unc_kg, co2_unc_kg; /* case none (NaN fuel on the CTM) */
    bool have_free;
    double tts_free_veh_h; /* case none without the waves */
};
#define EXPERIMENT_REFS_UNKNOWN                                                                    \
    {                                                                                              \
        false, NAN, NAN, NAN, false, NAN                                                           \
    }

/* One run measured: its result and its ratios against the references. */
struct experiment_measurement {
    struct run_result res; /* the run of the case                              */
    double tts_unc_veh_h;  /* refs used                                        */
    double tts_free_veh_h;
    double delay_ratio;     /* 1 for case none, else experiment_delay_ratio     */
    double removable_ratio; /* experiment_removable_ratio                       */
    double fuel_ratio;      /* fuel / case none's (NaN on the CTM)              */
    double co2_ratio;
};

/*
 * Run case c on dr with plant pf (labelled with the case's name; out may be
 * NULL), then the references refs lacks (no output: case none labelled
 * "none", unless c is none, whose run is its own reference; the draw
 * without waves labelled "nowaves"), in that order, and fill *m.  refs is
 * updated for the next case of the same draw.  Returns experiment_run's
 * code; rows already written stay written.
 */
int experiment_measure(const struct params *p, const struct draw *dr, enum control_case c,
                       const struct plant_factory *pf, const struct step_sink *out,
                       struct experiment_refs *refs, struct experiment_measurement *m,
                       struct diag *d);

/* The same, with each run labelled "label_prefix/<case>" (plant_factory.label;
 * "none" and "nowaves" for the references): a sweep names its runs by grid
 * point and draw.  NULL: the case name alone, as experiment_measure. */
int experiment_measure_labelled(const struct params *p, const struct draw *dr, enum control_case c,
                                const struct plant_factory *pf, const struct step_sink *out,
                                const char *label_prefix, struct experiment_refs *refs,
                                struct experiment_measurement *m, struct diag *d);

/* The references part of experiment_measure_labelled: m->res holds the run
 * of case c already made; the references refs lacks are run (labelled as
 * there) and the ratios filled. */
int experiment_measure_refs(const struct params *p, const struct draw *dr, enum control_case c,
                            const struct plant_factory *pf, const char *label_prefix,
                            struct experiment_refs *refs, struct experiment_measurement *m,
                            struct diag *d);

/* Label pf's next run as experiment_measure_labelled labels the run of c. */
int experiment_label_run(const struct plant_factory *pf, const char *label_prefix,
                         enum control_case c, struct diag *d);

/* Take res, case none's run of the draw, as refs' reference. */
void experiment_refs_take_unc(struct experiment_refs *refs, const struct run_result *res);

/* The ratios of *m from m->res (a run of case c) and refs (both known). */
void experiment_ratios(enum control_case c, const struct experiment_refs *refs,
                       struct experiment_measurement *m);

#endif
