/*
 * plant_ctm.c - the CTM plant (see plant_ctm.h): one step is
 * waves -> bottlenecks -> ctm_step -> CAVs -> TTS.
 */
#include "plant/plant_ctm.h"

#include <math.h>
#include <stdlib.h>

#include "core/profile.h"

static int ctm_observe(void *impl, struct plant_view *v, struct diag *d)
{
    (void)d;
    struct plant_ctm *pc = impl;
    v->step = pc->step;
    v->n_cells = pc->road.n;
    v->rho = pc->road.rho;
    v->speed = pc->road.speed; /* v_i = q_i / rho_i of the step that led here */
    v->n_cavs = pc->fleet.n_on;
    v->cavs = pc->fleet.on;
    v->n_waves = waves_list(&pc->waves, pc->wave_view);
    v->waves = pc->wave_view;
    v->queue_veh = pc->road.queue;
    v->entered_veh = pc->road.entered;
    v->left_veh = pc->road.left;
    v->demand_veh = pc->road.demand;
    v->tts_veh_h = pc->tts_veh_h;
    v->fuel_g = v->co2_g = NAN; /* the CTM has no emission model */
    v->n_onramps = pc->ramps.n_on;
    v->onramp_vehh = pc->ramps.on_flow;
    v->ramp_queue_veh = pc->corridor ? ctm_ramps_queued(&pc->ramps) : 0.0;
    return CAV_OK;
}

/* The signs' limits of a command, and whether one of them is below V. */
static void take_limits(struct plant_ctm *pc, const struct plant_command *cmd)
{
    pc->limited = false;
    for (int k = 0; k < cmd->n_signs && k < pc->n_signs; k++)
        pc->limit_kmh[k] = cmd->limit_kmh[k];
    for (int k = 0; k < pc->n_signs; k++)
        pc->limited = pc->limited || pc->limit_kmh[k] < pc->p->v_kmh;
}

static int ctm_command(void *impl, const struct plant_command *cmd, struct diag *d)
{
    (void)d;
    struct plant_ctm *pc = impl;
    if (cmd->limit_kmh)
        take_limits(pc, cmd);
    fleet_command(&pc->fleet, pc->p, cmd);
    return CAV_OK;
}

/* The corridor's step: each on-ramp's demand at t, then the corridor CTM. */
static void corridor_step(struct plant_ctm *pc, double t_s, double supply)
{
    const struct params *p = pc->p;
    for (int r = 0; r < pc->ramps.n_on; r++)
        pc->onramp_vehh[r] = corridor_onramp_demand(p, r, t_s / 3600.0);
    ctm_corridor_step(&pc->road, &pc->ramps, pc->corridor, p, draw_inflow(pc->dr, t_s),
                      pc->onramp_vehh, supply);
}

static int ctm_advance(void *impl, struct diag *d)
{
    (void)d;
    struct plant_ctm *pc = impl;
    const struct params *p = pc->p;
    double t_s = pc->step * p->step_s;
    double supply = waves_begin_step(&pc->waves, p, &pc->road, t_s);
    ctm_reset_speeds(&pc->road, p);
    waves_impose(&pc->waves, p, &pc->road, pc->ref);
    fleet_impose(&pc->fleet, p, &pc->road, pc->ref);
    if (pc->limited) /* a limit >= V changes nothing: every U_i <= V here */
        ctm_limit_speeds(&pc->road, p, pc->n_signs, pc->limit_kmh);
    if (pc->corridor)
        corridor_step(pc, t_s, supply);
    else
        ctm_step(&pc->road, p, draw_inflow(pc->dr, t_s), supply);
    fleet_move(&pc->fleet, p, &pc->road);
    pc->step++;
    waves_end_step(&pc->waves, p, &pc->road, pc->step * p->step_s);
    if (pc->corridor)
        pc->tts_veh_h += p->step_s / 3600.0 *
                         (pc->road.queue + ctm_ramps_queued(&pc->ramps) +
                          ctm_corridor_vehicles(&pc->road, pc->corridor, p));
    else
        pc->tts_veh_h += p->step_s / 3600.0 * (pc->road.queue + ctm_vehicles(&pc->road, p));
    return CAV_OK;
}

static void ctm_destroy(void *impl)
{
    struct plant_ctm *pc = impl;
    if (!pc)
        return;
    ctm_release(&pc->road);
    fleet_release(&pc->fleet);
    free(pc->corridor);
    free(pc->ref);
    free(pc->limit_kmh);
    free(pc);
}

static const struct plant_ops plant_ctm_ops = {
    "ctm", ctm_observe, ctm_command, ctm_advance, ctm_destroy,
};

int plant_ctm_open(void *ctx, const struct params *p, const struct draw *dr,
                   const struct plant_needs *needs, struct plant *out, struct diag *d)
{
    (void)ctx;
    (void)needs; /* signs it always shows; the local view it does not have */
    struct plant_ctm *pc = calloc(1, sizeof *pc);
    if (!pc)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the CTM plant");
    pc->p = p;
    pc->dr = dr;
    pc->ref = malloc(PROFILE_MAX * sizeof *pc->ref);
    pc->n_signs = params_n_signs(p);
    pc->limit_kmh = malloc((size_t)pc->n_signs * sizeof *pc->limit_kmh);
    if (!pc->ref || !pc->limit_kmh || ctm_init(&pc->road, p) != CAV_OK ||
        fleet_init(&pc->fleet, p, dr) != CAV_OK) {
        ctm_destroy(pc);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the CTM plant");
    }
    for (int i = 0; i < p->n_cells; i++)
        pc->road.rho[i] = dr->rho0[i];
    for (int k = 0; k < pc->n_signs; k++)
        pc->limit_kmh[k] = p->v_kmh;
    waves_init(&pc->waves, p, dr);
    if (corridor_active(p)) {
        pc->corridor = malloc(sizeof *pc->corridor);
        if (!pc->corridor) {
            ctm_destroy(pc);
            return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory opening the CTM plant");
        }
        corridor_init(pc->corridor, p);
        ctm_ramps_init(&pc->ramps, pc->corridor);
    }
    out->ops = &plant_ctm_ops;
    out->impl = pc;
    return CAV_OK;
}

const struct plant_factory plant_ctm_factory = {"ctm", plant_ctm_open, NULL, NULL,
                                                true,  false,          NULL};

int plant_factory_label(const struct plant_factory *pf, const char *label, struct diag *d)
{
    return pf->label ? pf->label(pf->ctx, label, d) : CAV_OK;
}

bool plant_factory_drawn_waves_act(const struct plant_factory *pf, const struct params *p)
{
    return !pf->drawn_waves_act || pf->drawn_waves_act(p);
}
