/*
 * fleet.h - the CAVs of a run on the CTM plant: entry from the upstream
 * queue in arrival order, kinematics y += T min(v_i, u), and exit.
 *
 * A CAV that arrives at time t_j joins the upstream queue behind the
 * D(t_j) = integral of q_in vehicles that arrived before it, and enters the
 * road when that many vehicles have entered (first in, first out).  On the
 * road it moves with the speed of its cell, v_i = q_i / rho_i, or slower
 * if commanded (u < V).  A controlled actuator whose bottleneck is imposed
 * drives at min(u, speed of the cell ahead), since the traffic in its own
 * cell is the queue it holds back.  Actuators never overtake each other.
 */
#ifndef CAVSIM_FLEET_H
#define CAVSIM_FLEET_H

#include <stdbool.h>

#include "core/ctm.h"
#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"

enum fleet_where { FLEET_WAITING = 0, FLEET_ON_ROAD, FLEET_LEFT };

struct fleet {
    int n; /* CAVs in the draw                        */
    const struct draw_cav *cav;
    double *y_km;         /* [n] position                            */
    double *v_kmh;        /* [n] speed over the last step            */
    double *u_kmh;        /* [n] commanded speed (V: not controlled) */
    bool *bottleneck;     /* [n] its bottleneck profile is imposed   */
    double *entry_count;  /* [n] vehicles ahead of it at arrival     */
    unsigned char *where; /* [n] enum fleet_where                    */
    int next_arrival;     /* first CAV not yet on the road           */
    int n_on;             /* CAVs on the road                        */
    struct plant_cav *on; /* [n] on-road CAVs, downstream first      */
};

/* Allocate and place the initial CAVs.  CAV_OK or CAV_ENOMEM. */
int fleet_init(struct fleet *f, const struct params *p, const struct draw *dr);
void fleet_release(struct fleet *f);

/* Apply speed commands (ids of the last listing). */
void fleet_command(struct fleet *f, const struct params *p, const struct plant_command *cmd);

/* Impose the bottleneck profile of every controlled actuator slower than
 * the traffic of its cell (targets for t + T). */
void fleet_impose(struct fleet *f, const struct params *p, struct ctm_state *s, double *ref);

/* After ctm_step: move, retire at x >= l, let queued CAVs enter, relist. */
void fleet_move(struct fleet *f, const struct params *p, const struct ctm_state *s);

#endif
