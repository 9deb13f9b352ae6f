/*
 * experiment_measure.c - one run measured (see experiment.h): the run of a
 * case, then the references of its draw it lacks (case none; the draw
 * without its waves, on the plant alone), each labelled for the plant's
 * own outputs, and the ratios against them.
 */
#include "experiment/experiment.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control/controller.h"

struct plant_needs experiment_plant_needs(const struct params *p)
{
    const struct controller_ops *ctl = controller_find(p->controller);
    return (struct plant_needs){ctl && ctl->needs_local_view, ctl && ctl->signs};
}

double experiment_plain_ratio(double x, double x_unc)
{
    return x_unc > 0.0 ? x / x_unc : NAN; /* NaN inputs give NaN */
}

double experiment_delay_ratio(double tts, double tts_unc, double tts_min)
{
    double denom = tts_unc - tts_min;
    if (!(denom >= EXPERIMENT_REMOVABLE_MIN_VEH_H)) /* also NaN inputs */
        return NAN;
    return (tts - tts_min) / denom;
}

double experiment_removable_ratio(double tts, double tts_unc, double tts_free)
{
    double denom = tts_unc - tts_free;
    if (!(denom >= EXPERIMENT_REMOVABLE_MIN_VEH_H)) /* also NaN inputs */
        return NAN;
    return (tts - tts_free) / denom;
}

/* The plant alone, nobody commanded: TTS is all the no-control case
 * yields when nothing else is wanted (no observer, tracker or outputs). */
static int run_plant_only(const struct params *p, const struct draw *dr,
                          const struct plant_factory *pf, const struct plant_needs *needs,
                          double *tts, struct diag *d)
{
    struct plant plant = {0};
    struct plant_view v = {0};
    const struct plant_command nobody = {0, NULL, NULL, NULL, 0, NULL};
    int rc = pf->open(pf->ctx, p, dr, needs, &plant, d);
    if (rc != CAV_OK)
        return rc;
    for (int step = 0; step < p->n_steps && rc == CAV_OK; step++) {
        if ((rc = plant.ops->observe(plant.impl, &v, d)) == CAV_OK &&
            (rc = plant.ops->command(plant.impl, &nobody, d)) == CAV_OK)
            rc = plant.ops->advance(plant.impl, d);
    }
    if (rc == CAV_OK && (rc = plant.ops->observe(plant.impl, &v, d)) == CAV_OK)
        *tts = v.tts_veh_h;
    plant.ops->destroy(plant.impl);
    return rc;
}

int experiment_free_tts(const struct params *p, const struct draw *dr,
                        const struct plant_factory *pf, double *tts, struct diag *d)
{
    struct draw free_dr; /* shares dr's arrays: never released */
    draw_without_waves(dr, &free_dr);
    *tts = 0.0;
    /* on the network the controlled runs have (SUMO: one edge per sign for
       a controller with signs), nobody commanded, no limit shown */
    const struct plant_needs needs = {false, experiment_plant_needs(p).signs};
    return run_plant_only(p, &free_dr, pf, &needs, tts, d);
}

void experiment_ratios(enum control_case c, const struct experiment_refs *refs,
                       struct experiment_measurement *m)
{
    m->tts_unc_veh_h = refs->tts_unc_veh_h;
    m->tts_free_veh_h = refs->tts_free_veh_h;
    m->delay_ratio = c == CASE_NONE ? 1.0
                                    : experiment_delay_ratio(m->res.tts_veh_h, refs->tts_unc_veh_h,
                                                             m->res.tts_min_veh_h);
    /* case none: tts == tts_unc, so exactly 1 where defined */
    m->removable_ratio =
        experiment_removable_ratio(m->res.tts_veh_h, refs->tts_unc_veh_h, refs->tts_free_veh_h);
    m->fuel_ratio = experiment_plain_ratio(m->res.fuel_kg, refs->fuel_unc_kg);
    m->co2_ratio = experiment_plain_ratio(m->res.co2_kg, refs->co2_unc_kg);
}

void experiment_refs_take_unc(struct experiment_refs *refs, const struct run_result *res)
{
    refs->have_unc = true;
    refs->tts_unc_veh_h = res->tts_veh_h;
    refs->fuel_unc_kg = res->fuel_kg;
    refs->co2_unc_kg = res->co2_kg;
}

/* Label the next run of pf "prefix/what", or "what" without a prefix. */
static int label_next(const struct plant_factory *pf, const char *prefix, const char *what,
                      struct diag *d)
{
    if (!prefix)
        return plant_factory_label(pf, what, d);
    char label[256];
    snprintf(label, sizeof label, "%s/%s", prefix, what);
    return plant_factory_label(pf, label, d);
}

int experiment_measure_refs(const struct params *p, const struct draw *dr, enum control_case c,
                            const struct plant_factory *pf, const char *label_prefix,
                            struct experiment_refs *refs, struct experiment_measurement *m,
                            struct diag *d)
{
    int rc = CAV_OK;
    if (c == CASE_NONE)
        experiment_refs_take_unc(refs, &m->res);
    if (!refs->have_unc) {
        struct run_result unc;
        if ((rc = label_next(pf, label_prefix, "none", d)) == CAV_OK &&
            (rc = experiment_run(p, dr, CASE_NONE, pf, NULL, &unc, d)) == CAV_OK)
            experiment_refs_take_unc(refs, &unc);
    }
    if (rc == CAV_OK && !refs->have_free && !plant_factory_drawn_waves_act(pf, p)) {
        refs->tts_free_veh_h = refs->tts_unc_veh_h; /* the run without waves is case none's */
        refs->have_free = true;
    }
    if (rc == CAV_OK && !refs->have_free) {
        if ((rc = label_next(pf, label_prefix, "nowaves", d)) == CAV_OK &&
            (rc = experiment_free_tts(p, dr, pf, &refs->tts_free_veh_h, d)) == CAV_OK)
            refs->have_free = true;
    }
    if (rc == CAV_OK)
        experiment_ratios(c, refs, m);
    return rc;
}

int experiment_label_run(const struct plant_factory *pf, const char *label_prefix,
                         enum control_case c, struct diag *d)
{
    return label_next(pf, label_prefix, control_case_name(c), d);
}

int experiment_measure_labelled(const struct params *p, const struct draw *dr, enum control_case c,
                                const struct plant_factory *pf, const struct step_sink *out,
                                const char *label_prefix, struct experiment_refs *refs,
                                struct experiment_measurement *m, struct diag *d)
{
    int rc = label_next(pf, label_prefix, control_case_name(c), d);
    if (rc == CAV_OK)
        rc = experiment_run(p, dr, c, pf, out, &m->res, d);
    if (rc == CAV_OK)
        rc = experiment_measure_refs(p, dr, c, pf, label_prefix, refs, m, d);
    return rc;
}

int experiment_measure(const struct params *p, const struct draw *dr, enum control_case c,
                       const struct plant_factory *pf, const struct step_sink *out,
                       struct experiment_refs *refs, struct experiment_measurement *m,
                       struct diag *d)
{
    return experiment_measure_labelled(p, dr, c, pf, out, NULL, refs, m, d);
}
