/*
 * experiment.c - the closed loop of one run, stepped by its caller (the
 * session of experiment.h); experiment_measure.c runs it with its
 * references and takes the ratios.
 *
 * Per step t:
 *   1. observe the plant (truth rho(t), CAVs);
 *   2. the base sensing set reports: rho_hat takes their cells;
 *   3. adaptive case: CAVs near estimated congestion switch on and report;
 *   4. the tracker re-finds the waves on rho_hat(t);
 *   5. the controller sets actuator speeds;
 *   6. the step goes to the sink (the per-step tables: io/run_output.c),
 *      the plant is commanded and advanced;
 *   7. the observer predicts rho_hat(t + T), the tracker moves its heads.
 *
 * The file: the scratch arrays; stages 2-3 (sense); the loop (struct loop:
 * plant, observer, tracker, controller) and stages 4-7; the session (the
 * loop between steps, with the caller's overrides) and its accessors;
 * experiment_run.
 */
#include "experiment/experiment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "control/controller.h"
#include "core/corridor.h"
#include "estimation/observer.h"
#include "estimation/sensing.h"
#include "estimation/tracker.h"
#include "estimation/trigger.h"

/* Scratch arrays of one run, allocated once. */
struct loop_work {
    bool *sensing;                         /* [max CAVs] */
    double *u_kmh;                         /* [max CAVs] */
    int *ids;                              /* [max CAVs] */
    int *focus;                            /* [max CAVs] each actuator's focus wave */
    int *bottleneck_cell;                  /* [max CAVs] */
    struct observer_bottleneck *commanded; /* [max CAVs] */
    double *last_u;                        /* [draw CAVs] speed commanded at the last step, by id */
    struct sensing *sn;                    /* a real channel or the EnKF; NULL: exact (sense) */
};

static void work_free(struct loop_work *w)
{
    free(w->sensing);
    free(w->u_kmh);
    free(w->ids);
    free(w->focus);
    free(w->bottleneck_cell);
    free(w->commanded);
    free(w->last_u);
    sensing_free(w->sn);
}

static int work_alloc(struct loop_work *w, int n_cavs)
{
    size_t m = (size_t)(n_cavs > 0 ? n_cavs : 1);
    w->sensing = calloc(m, sizeof *w->sensing);
    w->u_kmh = calloc(m, sizeof *w->u_kmh);
    w->ids = calloc(m, sizeof *w->ids);
    w->focus = calloc(m, sizeof *w->focus);
    w->bottleneck_cell = calloc(m, sizeof *w->bottleneck_cell);
    w->commanded = calloc(m, sizeof *w->commanded);
    w->last_u = calloc(m, sizeof *w->last_u);
    if (!w->sensing || !w->u_kmh || !w->ids || !w->bottleneck_cell || !w->commanded || !w->last_u ||
        !w->focus) {
        work_free(w);
        return CAV_ENOMEM;
    }
    return CAV_OK;
}

/* Each sensing CAV's cells go to o (a cell two CAVs cover twice). */
static void report(const struct params *p, const struct plant_view *v, const bool *sensing,
                   struct observer *o)
{
    for (int k = 0; k < v->n_cavs; k++) {
        if (!sensing[k])
            continue;
        int first, last;
        trigger_reported_cells(p, v->cavs[k].y_km, &first, &last);
        for (int i = first; i <= last; i++)
            observer_measure(o, i, v->rho[i], v->speed ? v->speed[i] : NAN);
    }
}

/* Steps 2-3: fill the sensing flags and feed the measured cells to o;
 * returns the messages sent. */
static int sense(enum control_case c, const struct params *p, const struct plant_view *v,
                 struct observer *o, struct loop_work *w)
{
    if (w->sn) /* a sensing channel: noise, loss, latency, other observers */
        return sensing_step(w->sn, c, p, v, o, w->sensing);
    observer_begin(o);
    trigger_base(c, v->cavs, v->n_cavs, w->sensing);
    if (c == CASE_FULL) { /* every cell reports, whoever is there */
        for (int i = 0; i < v->n_cells; i++)
            observer_measure(o, i, v->rho[i], v->speed ? v->speed[i] : NAN);
        return v->n_cells;
    }
    if (c == CASE_DETECTORS) { /* one message per loop detector, no CAV */
        int cells[PARAMS_MAX_CELLS], n = trigger_detector_cells(p, cells);
        for (int j = 0; j < n; j++)
            observer_measure(o, cells[j], v->rho[cells[j]], v->speed ? v->speed[cells[j]] : NAN);
        return n;
    }
    report(p, v, w->sensing, o);
    if (c == CASE_ADAPTIVE && trigger_adaptive(p, v->cavs, v->n_cavs, o->est.rho, w->sensing) > 0)
        report(p, v, w->sensing, o);
    int reports = 0;
    for (int k = 0; k < v->n_cavs; k++)
        reports += w->sensing[k];
    return reports;
}

/* What one run holds: the plant, the estimator, the tracker, the
 * controller, the scratch arrays. */
struct loop {
    struct plant plant;
    struct observer o;
    struct tracker tr;
    const struct controller_ops *ctl; /* p->controller's */
    void *ctl_state;
    bool local_view; /* the plant has the actuators' gaps (plant_factory.has_local_view) */
    struct loop_work w;
    struct plant_view v;
};

/* The controller p->controller names, opened on (p, dr) into L. */
static int controller_open(struct loop *L, const struct params *p, const struct draw *dr,
                           struct diag *d)
{
    char known[256];
    L->ctl = controller_find(p->controller);
    if (L->ctl)
        return controller_open_on(L->ctl, p, dr, L->local_view, &L->ctl_state, d);
    controller_names(known, sizeof known);
    return diag_set(d, CAV_EINVAL, NULL, 0, "controller", "unknown controller '%s' (known: %s)",
                    p->controller, known);
}

/* The estimator, tracker, controller and scratch arrays of a run on an
 * opened plant; on failure nothing of them is left allocated (the plant
 * stays open). */
static int loop_init(struct loop *L, const struct params *p, const struct draw *dr,
                     const char *plant_name, struct diag *d)
{
    int rc;
    if ((rc = controller_open(L, p, dr, d)) != CAV_OK)
        goto out_controller;
    if (observer_init(&L->o, p) != CAV_OK) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the observer");
        goto out_controller;
    }
    if (observer_ramp_noise(&L->o, p, dr->seed) != CAV_OK) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the observer");
        goto out_observer;
    }
    if (work_alloc(&L->w, dr->n_cavs) != CAV_OK) {
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the run");
        goto out_observer;
    }
    if ((rc = sensing_open(&L->w.sn, p, dr, plant_name, d)) != CAV_OK)
        goto out_work;
    tracker_init(&L->tr);
    for (int j = 0; j < dr->n_cavs; j++)
        L->w.last_u[j] = p->v_kmh;
    return CAV_OK;
out_work:
    work_free(&L->w);
out_observer:
    observer_release(&L->o);
out_controller:
    if (L->ctl)
        L->ctl->close(L->ctl_state);
    return rc;
}

static void loop_release(struct loop *L)
{
    work_free(&L->w);
    observer_release(&L->o);
    L->ctl->close(L->ctl_state);
    L->plant.ops->destroy(L->plant.impl);
}

/* Step 4: the CAVs' ids, and the tracker re-finds the waves on rho_hat(t)
 * (under control, knowing the cells where actuators act as bottlenecks). */
static void track(bool control, const struct params *p, struct loop *L)
{
    struct loop_work *w = &L->w;
    const struct plant_view *v = &L->v;
    int n_bn = 0;
    for (int k = 0; k < v->n_cavs; k++) {
        w->ids[k] = v->cavs[k].id;
        if (controller_acts_as_bottleneck(p, w->last_u[w->ids[k]], v->cavs[k].v_kmh))
            w->bottleneck_cell[n_bn++] = ctm_cell_of(p, v->cavs[k].y_km);
    }
    if (control)
        tracker_update(&L->tr, p, L->o.est.rho, L->o.measured, L->o.speed, w->bottleneck_cell,
                       n_bn);
    else
        tracker_update(&L->tr, p, L->o.est.rho, L->o.measured, L->o.speed, NULL, 0);
}

/* Step 5: the controller's speeds (V for all without control); returns how
 * many of them are commanded below V (w->commanded, for the prediction). */
static int control_speeds(bool control, const struct params *p, double t_s, struct loop *L)
{
    struct loop_work *w = &L->w;
    const struct plant_view *v = &L->v;
    if (!control) {
        for (int k = 0; k < v->n_cavs; k++)
            w->u_kmh[k] = p->v_kmh;
        return 0; /* no actuator was ever commanded below V: none acts as a bottleneck */
    }
    struct controller_input in = {v->cavs, v->n_cavs, L->o.est.rho, L->o.measured,
                                  &L->tr,  t_s,       NULL};
    L->ctl->step(L->ctl_state, &in, w->u_kmh, w->focus);
    int n = 0;
    for (int k = 0; k < v->n_cavs; k++) {
        w->last_u[w->ids[k]] = w->u_kmh[k];
        if (w->u_kmh[k] < p->v_kmh)
            w->commanded[n++] = (struct observer_bottleneck){v->cavs[k].y_km, w->u_kmh[k]};
    }
    return n;
}

/* Step 6: this step's state to the sink (the tables' rows, io/run_output.h). */
static int write_rows(const struct step_sink *out, const struct params *p, double t_s,
                      const struct loop *L, struct diag *d)
{
    if (!out)
        return CAV_OK;
    const struct step_record r = {t_s, &L->v, L->o.est.rho, L->w.u_kmh, L->w.sensing, &L->tr};
    return out->step(out->ctx, p, &r, d);
}

/* The speeds and sensing flags go to the plant (through the channel's uplink, if any). */
static int command(const struct params *p, struct loop *L, struct diag *d)
{
    struct plant_command cmd = {L->v.n_cavs, L->w.ids, L->w.u_kmh, L->w.sensing, 0, NULL};
    if (L->ctl->signs) /* a controller with speed-limit signs (vsl): their limits */
        cmd.limit_kmh = L->ctl->signs(L->ctl_state, &cmd.n_signs);
    return L->plant.ops->command(L->plant.impl, sensing_command(L->w.sn, p, &cmd), d);
}

/* Step 7: the observer predicts rho_hat(t + T), the tracker moves its heads. */
static void predict(const struct params *p, int n_commanded, int step, struct loop *L)
{
    observer_ramps(&L->o, p, L->v.n_onramps, L->v.onramp_vehh);
    observer_predict(&L->o, p, &L->tr, L->w.commanded, n_commanded);
    sensing_predict(L->w.sn, &L->o, p, &L->tr, L->w.commanded, n_commanded, step);
    tracker_predict(&L->tr, p);
}

/* The run's totals, read from the plant after its last step. */
static int finish(const struct params *p, double sq_err, struct loop *L, struct run_result *res,
                  struct diag *d)
{
    int rc = L->plant.ops->observe(L->plant.impl, &L->v, d);
    if (rc != CAV_OK)
        return rc;
    const struct plant_view *v = &L->v;
    res->tts_veh_h = v->tts_veh_h;
    res->tts_min_veh_h = corridor_tts_min(p);
    res->veh_in = v->entered_veh;
    res->veh_out = v->left_veh;
    res->queue_end_veh = v->queue_veh;
    res->rmse = sqrt(sq_err / ((double)p->n_steps * p->n_cells));
    res->fuel_kg = v->fuel_g / 1000.0;
    res->co2_kg = v->co2_g / 1000.0;
    return CAV_OK;
}

/* ---- the session: the loop of one run, stepped by its caller ---- */

/*
 * Between steps the session holds the state at t = step * T already
 * observed, sensed and tracked (stages 1-4), so that a caller sees what the
 * controller will see and may override its speeds (stage 5) before the
 * step.  experiment_session_step runs stages 5-7 and stages 1-4 of the
 * next step: the same sequence as one loop, so the same numbers.
 */
struct experiment_session {
    struct loop L;
    struct params p;       /* what estimator and controller know of this plant */
    struct params plant_p; /* what the plant was opened on (it keeps a pointer):
                              the run's */
    enum control_case c;
    bool control;
    const struct step_sink *out;
    int step;      /* the step the state is at, 0..n_steps */
    bool failed;   /* a stage failed: only finish (refused) and close remain */
    double sq_err; /* sum of squared estimation errors so far */
    long long messages;
    int n_draw_cavs;
    double *override_u; /* [draw CAVs] the next step's speed by id; NaN: the controller's */
    bool have_override;
    struct timespec t0;
};

/* Stages 1-4 of the session's current step (inline: every step, from
 * three places once the step is inlined into experiment_run). */
static inline int session_sense(struct experiment_session *s, struct diag *d)
{
    struct loop *L = &s->L;
    int rc = L->plant.ops->observe(L->plant.impl, &L->v, d);
    if (rc != CAV_OK)
        return rc;
    s->messages += sense(s->c, &s->p, &L->v, &L->o, &L->w);
    track(s->control, &s->p, L);
    return CAV_OK;
}

int experiment_session_open(const struct params *p, const struct draw *dr, enum control_case c,
                            const struct plant_factory *pf, const struct step_sink *out,
                            struct experiment_session **sp, struct diag *d)
{
    return experiment_session_open_asking(p, dr, c, pf, NULL, out, sp, d);
}

int experiment_session_open_asking(const struct params *p, const struct draw *dr,
                                   enum control_case c, const struct plant_factory *pf,
                                   const struct plant_needs *ask, const struct step_sink *out,
                                   struct experiment_session **sp, struct diag *d)
{
    struct experiment_session *s = calloc(1, sizeof *s);
    *sp = NULL;
    if (!s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the run");
    clock_gettime(CLOCK_MONOTONIC, &s->t0);
    s->p = *p;
    params_for_plant(&s->p, pf->name);
    s->c = c;
    s->control = c != CASE_NONE;
    s->out = out;
    s->n_draw_cavs = dr->n_cavs;
    s->override_u = malloc((size_t)(dr->n_cavs > 0 ? dr->n_cavs : 1) * sizeof *s->override_u);
    int rc = s->override_u ? CAV_OK
                           : diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the run");
    struct plant_needs needs = experiment_plant_needs(p);
    if (ask) { /* the caller's, e.g. cavsim_set_local_view's */
        needs.local_view = needs.local_view || ask->local_view;
        needs.signs = needs.signs || ask->signs;
    }
    s->plant_p = *p;
    s->L.local_view = pf->has_local_view;
    if (rc == CAV_OK &&
        (rc = pf->open(pf->ctx, &s->plant_p, dr, &needs, &s->L.plant, d)) == CAV_OK &&
        (rc = loop_init(&s->L, &s->p, dr, pf->name, d)) != CAV_OK)
        s->L.plant.ops->destroy(s->L.plant.impl);
    if (rc != CAV_OK) {
        free(s->override_u);
        free(s);
        return rc;
    }
    for (int j = 0; j < dr->n_cavs; j++)
        s->override_u[j] = NAN;
    *sp = s;
    if (s->p.n_steps > 0 && (rc = session_sense(s, d)) != CAV_OK)
        s->failed = true;
    return rc;
}

/* Stage 5 with the caller's overrides: the controller's speeds, then the
 * overridden ones, then the memory of the commands (for the bottlenecks of
 * the tracker and the prediction).  Returns how many are below V. */
static int session_control(struct experiment_session *s, double t_s)
{
    struct loop *L = &s->L;
    struct loop_work *w = &L->w;
    if (!s->have_override)
        return control_speeds(s->control, &s->p, t_s, L);
    control_speeds(s->control, &s->p, t_s, L);
    int n = 0;
    for (int k = 0; k < L->v.n_cavs; k++) {
        double *o = &s->override_u[w->ids[k]];
        if (!isnan(*o))
            w->u_kmh[k] = *o;
        *o = NAN;
        w->last_u[w->ids[k]] = w->u_kmh[k];
        if (w->u_kmh[k] < s->p.v_kmh)
            w->commanded[n++] = (struct observer_bottleneck){L->v.cavs[k].y_km, w->u_kmh[k]};
    }
    s->have_override = false;
    return n;
}

/* Stages 5-7 of the current step. */
static int session_advance(struct experiment_session *s, struct diag *d)
{
    struct loop *L = &s->L;
    const struct params *p = &s->p;
    double t_s = s->step * p->step_s;
    int rc, n_commanded = session_control(s, t_s);
    s->sq_err += observer_squared_error(&L->o, L->v.rho);
    if ((rc = write_rows(s->out, p, t_s, L, d)) != CAV_OK)
        return rc;
    if ((rc = command(p, L, d)) != CAV_OK)
        return rc;
    if ((rc = L->plant.ops->advance(L->plant.impl, d)) != CAV_OK)
        return rc;
    predict(p, n_commanded, s->step, L);
    return CAV_OK;
}

int experiment_session_step(struct experiment_session *s, struct diag *d)
{
    if (s->failed)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                        "the run failed at an earlier step: only closing it is left");
    if (s->step >= s->p.n_steps)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "the run is at its end (%d steps)",
                        s->p.n_steps);
    int rc = session_advance(s, d);
    if (rc == CAV_OK && ++s->step < s->p.n_steps)
        rc = session_sense(s, d);
    else if (rc == CAV_OK) /* the end: the plant as it is at t = n_steps T (a pure read;
                              nobody senses, finish reads it again) */
        rc = s->L.plant.ops->observe(s->L.plant.impl, &s->L.v, d);
    if (rc != CAV_OK)
        s->failed = true;
    return rc;
}

bool experiment_session_done(const struct experiment_session *s)
{
    return s->failed || s->step >= s->p.n_steps;
}

int experiment_session_finish(struct experiment_session *s, struct run_result *res, struct diag *d)
{
    memset(res, 0, sizeof *res);
    if (s->failed)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "the run failed: it has no result");
    if (s->step < s->p.n_steps)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                        "the run is at step %d of %d: step it to the end first", s->step,
                        s->p.n_steps);
    res->messages = s->messages;
    int rc = finish(&s->p, s->sq_err, &s->L, res, d);
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    res->wall_s = (double)(t1.tv_sec - s->t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - s->t0.tv_nsec);
    return rc;
}

void experiment_session_close(struct experiment_session *s)
{
    if (!s)
        return;
    loop_release(&s->L);
    free(s->override_u);
    free(s);
}

int experiment_session_override(struct experiment_session *s, int n, const int *ids,
                                const double *u_kmh, struct diag *d)
{
    const struct plant_view *v = &s->L.v;
    for (int i = 0; i < n; i++) {
        bool on_road = false;
        for (int k = 0; k < v->n_cavs && !on_road; k++)
            on_road = v->cavs[k].id == ids[i];
        if (!on_road || s->step >= s->p.n_steps || s->failed)
            return diag_set(d, CAV_EINVAL, NULL, 0, "id",
                            "CAV %d is not on the road at step %d (ids: the CAVs of the state)",
                            ids[i], s->step);
        if (!(u_kmh[i] >= 0.0) || !isfinite(u_kmh[i]))
            return diag_set(d, CAV_EINVAL, NULL, 0, "u_kmh",
                            "speed %g km/h for CAV %d: expected a finite speed >= 0", u_kmh[i],
                            ids[i]);
    }
    for (int i = 0; i < n; i++)
        s->override_u[ids[i]] = u_kmh[i];
    s->have_override = s->have_override || n > 0;
    return CAV_OK;
}

const struct params *experiment_session_params(const struct experiment_session *s)
{
    return &s->p;
}

int experiment_session_step_index(const struct experiment_session *s)
{
    return s->step;
}

const struct plant_view *experiment_session_view(const struct experiment_session *s)
{
    return &s->L.v;
}

const double *experiment_session_estimate(const struct experiment_session *s)
{
    return s->L.o.est.rho;
}

const bool *experiment_session_measured(const struct experiment_session *s)
{
    return s->L.o.measured;
}

const double *experiment_session_last_command(const struct experiment_session *s)
{
    return s->L.w.last_u;
}

const bool *experiment_session_sensing(const struct experiment_session *s)
{
    return s->L.w.sensing;
}

const struct tracker *experiment_session_tracker(const struct experiment_session *s)
{
    return &s->L.tr;
}

int experiment_run(const struct params *p, const struct draw *dr, enum control_case c,
                   const struct plant_factory *pf, const struct step_sink *out,
                   struct run_result *res, struct diag *d)
{
    struct experiment_session *s;
    memset(res, 0, sizeof *res);
    int rc = experiment_session_open(p, dr, c, pf, out, &s, d);
    while (rc == CAV_OK && !experiment_session_done(s))
        rc = experiment_session_step(s, d);
    if (rc == CAV_OK)
        rc = experiment_session_finish(s, res, d);
    experiment_session_close(s);
    return rc;
}
