/*
 * corridor.h - the road as a corridor: sections with their lane counts,
 * on-ramps with a demand over time, off-ramps with the share of the main
 * flow that leaves, and the lane drops and additions between sections
 * (docs/MODEL.md section 13, docs/CORRIDOR.md).  No I/O.
 *
 * The description lives in struct params (the corridor keys); this module
 * checks it (corridor_check, after params_check) and turns it into a
 * per-cell plan (corridor_init) that the corridor CTM (ctm_corridor.h)
 * steps on.  With every corridor list empty the road is the paper's:
 * uniform, lanes_ref lanes, no ramps, and nothing here is used.
 *
 * Densities on a corridor are counted per lanes_ref lanes (the lanes the
 * fundamental diagram's sigma, P and V sigma refer to; the paper's 2):
 * a cell of lanes m holds m / lanes_ref times the vehicles its density
 * says, and its capacity and jam density are m / lanes_ref times the
 * FD's.  So sigma, rho_c, rho_d and rho_b mean the same thing on every
 * section, and the tracker, the trigger and the controller, which compare
 * densities with them, work on a corridor unchanged; flows are true veh/h.
 *
 * Positions: a section starts on a cell edge.  An on-ramp at x joins the
 * cell holding x at that cell's upstream edge (merge); an off-ramp at x
 * leaves the cell holding x at its downstream edge (diverge).
 */
#ifndef CAVSIM_CORRIDOR_H
#define CAVSIM_CORRIDOR_H

#include <stdbool.h>

#include "core/params.h"

#define CORRIDOR_MAX_RAMPS PARAMS_MAX_PASS

struct corridor {
    int n;                                /* cells                                    */
    double lanes[PARAMS_MAX_CELLS];       /* lanes of cell i / lanes_ref               */
    int merge_at[PARAMS_MAX_CELLS + 1];   /* on-ramp joining at edge i (into cell i), -1 */
    int diverge_at[PARAMS_MAX_CELLS];     /* off-ramp leaving cell i downstream, -1    */
    bool drop_at[PARAMS_MAX_CELLS + 1];   /* edge i: cell i has fewer lanes than i - 1 */
    int n_on, n_off;                      /* ramps                                     */
    int on_cell[CORRIDOR_MAX_RAMPS];      /* the cell an on-ramp joins                 */
    int off_cell[CORRIDOR_MAX_RAMPS];     /* the cell an off-ramp leaves               */
    double off_share[CORRIDOR_MAX_RAMPS]; /* beta: share of the cell's outflow leaving */
};

/* Whether p describes more than the paper's uniform road (any corridor list
 * set).  false: every run takes the paper's path (ctm_step) unchanged. */
bool corridor_active(const struct params *p);

/*
 * Check the corridor keys of p against a road of n_cells cells (the
 * scenario reader calls it after params_check, which fills n_cells; a
 * params made in code passes both).  CAV_OK, or CAV_EINVAL with d->field the key at fault and
 * d->reason saying why, positions in km.
 */
int corridor_check(const struct params *p, int n_cells, struct diag *d);

/* Fill c from a checked p (p->n_cells set). */
void corridor_init(struct corridor *c, const struct params *p);

/* On-ramp r's mean demand at time t_h (h), veh/h: the piecewise-constant
 * list onramp_vehh over the blocks starting at onramp_t_h. */
double corridor_onramp_demand(const struct params *p, int r, double t_h);

/*
 * The lower bound of TTS that the delay ratio subtracts, veh*h: the
 * paper's q0/V * l * t_sim (params_tts_min), unless the off-ramps take
 * more traffic than the on-ramps bring, where TTS can fall below it; then
 * the TTS of free flow with the mean demands: q0 entering, thinned by each
 * off-ramp's share beta downstream of it, plus each on-ramp's mean demand
 * from the cell it joins, each cell's flow q_i counting q_i/V * L * t_sim.
 * The smaller of the two, so the paper's road and a corridor whose ramps
 * add traffic keep the paper's value.
 */
double corridor_tts_min(const struct params *p);

/* Lanes of cell `cell` relative to lanes_ref (1 on the paper's road). */
double corridor_lanes_factor(const struct params *p, int cell);

#endif
