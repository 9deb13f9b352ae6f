/*
 * plant.h - the one interface between the estimation/control loop and the
 * traffic it acts on.
 *
 * A plant is "the real road": the CTM plant (plant_ctm.c) simulates it with
 * the extended CTM, the SUMO plant (plant_sumo.c) with microscopic traffic.
 * The observer, wave tracker, trigger and controller only ever see a plant
 * through this table of functions and the plant_view it fills, so they run
 * unchanged on either.
 *
 * The loop owned by the caller (experiment.c) is, per step of T seconds:
 *     plant->ops->observe(plant->impl, &view)  -- truth and CAVs at time t
 *     ... estimate, trigger, control ...
 *     plant->ops->command(plant->impl, &cmd)   -- speeds and sensing flags
 *     plant->ops->advance(plant->impl, d)      -- move to t + T
 * and at the end plant->ops->destroy(plant->impl).
 */
#ifndef CAVSIM_PLANT_H
#define CAVSIM_PLANT_H

#include <stdbool.h>

#include "util/diag.h"
#include "core/draw.h"
#include "core/params.h"

/* One CAV on the observed segment. */
struct plant_cav {
    int id; /* index into the run's draw (draw.cav[id])       */
    enum cav_type type;
    double y_km;  /* position from the upstream end, [0, l)         */
    double v_kmh; /* its current speed                              */
    /* its local view, for controllers that act from it (FollowerStopper,
       PI with saturation; controller_ops.needs_local_view): filled by a
       plant whose factory has has_local_view (SUMO), for actuators */
    double gap_m;        /* bumper-to-bumper distance to its leader, m; INFINITY: none ahead */
    double leader_v_kmh; /* the leader's speed, km/h; NaN: none (or not measured) */
};

/* A stop-and-go wave as the plant knows it (ground truth, for output and
 * tests only: the estimator never reads it). */
struct plant_wave {
    int id;         /* index of the wave in the draw                  */
    int tail_cell;  /* upstream-most congested cell                   */
    int head_cell;  /* cell holding the head z (n_cells while spilling back) */
    double head_km; /* z, downstream end of the jam                   */
    double rho_c;   /* jam density, veh/km                            */
};

/*
 * What the plant shows at time t.  The arrays are owned by the plant and
 * stay valid until its next advance().  cavs are ordered downstream first
 * (y decreasing).
 */
struct plant_view {
    int step; /* t = step * T                                */
    int n_cells;
    const double *rho;   /* [n_cells] true density per cell, veh/km     */
    const double *speed; /* [n_cells] mean speed of the vehicles in each cell,
                            km/h (NaN: the cell is empty); what a sensing CAV
                            reports beside the density                    */
    int n_cavs;
    const struct plant_cav *cavs;
    int n_waves;                    /* waves inside or spilling into the segment   */
    const struct plant_wave *waves; /* may be NULL when n_waves == 0 (SUMO) */
    double queue_veh;               /* n_0: vehicles waiting to enter              */
    double entered_veh;             /* cumulative vehicles that entered the segment */
    double left_veh;                /* cumulative vehicles that left it downstream */
    double demand_veh;              /* cumulative vehicles that arrived upstream   */
    double tts_veh_h;               /* sum over steps so far of T*(n_0 + vehicles on segment) */
    double fuel_g, co2_g;           /* fuel burnt and CO2 emitted on the segment so far, g
                                       (a microscopic plant's emission model); NaN: none */
    /* a corridor's ramp detectors (src/core/corridor.h); 0 and NULL on the
       paper's road and on a plant without ramps */
    int n_onramps;             /* on-ramps of p, in their order               */
    const double *onramp_vehh; /* [n_onramps] merge flow of the last step, veh/h */
    double ramp_queue_veh;     /* vehicles waiting on the on-ramps (in the TTS) */
};

/*
 * The commands for the step about to be taken; one entry per CAV of the
 * last view, in the same order.  u_kmh >= V (or any value >= V) means
 * "not controlled, drive with the flow".
 */
struct plant_command {
    int n;
    const int *id;
    const double *u_kmh;
    const bool *sensing; /* shown in SUMO-GUI as a colour change        */
    /* the speed limits of the fixed signs (controller vsl): sign k rules
       [k s, (k + 1) s) of the segment, s = vsl_sign_spacing_km; >= V: none.
       n_signs = params_n_signs(p) when given; NULL: no sign (what a plant
       keeps showing until the next command that has them) */
    int n_signs;
    const double *limit_kmh;
};

struct plant_ops {
    const char *name; /* "ctm" or "sumo"                             */
    int (*observe)(void *impl, struct plant_view *view, struct diag *d);
    int (*command)(void *impl, const struct plant_command *cmd, struct diag *d);
    int (*advance)(void *impl, struct diag *d);
    void (*destroy)(void *impl);
};

struct plant {
    const struct plant_ops *ops;
    void *impl;
};

/*
 * The plant contract's other half: how a runner gets a plant.  A factory
 * opens a plant on (params, draw); experiment.c, the sweep and the CLI hold
 * factories (the CTM's below in plant_ctm.h, SUMO's from plant_sumo.h) and
 * never a plant's type.
 */
/*
 * What a run asks of its plant beyond the parameters: its controller's
 * needs (experiment.c takes them from the controller's ops), an argument of
 * the plant's open.  NULL where one is taken: nothing asked.
 */
struct plant_needs {
    bool local_view; /* each actuator's gap and leader speed every step
                        (plant_cav.gap_m, leader_v_kmh; plant_caps.local_view) */
    bool signs;      /* speed-limit signs (plant_command.limit_kmh): SUMO runs
                        on the network with one edge per sign (sumo_net.h) */
};

/* Opens a plant on (p, dr) for needs (NULL: none); the caller destroys it. */
struct plant_factory {
    const char *name; /* its plant_kind's (plant_registry.h), written to the plant column */
    int (*open)(void *ctx, const struct params *p, const struct draw *dr,
                const struct plant_needs *needs, struct plant *out, struct diag *d);
    void *ctx;
    /* Name the plant's own files of the runs opened next (SUMO: the
     * directory <label>/ under its output and screenshot roots); NULL for
     * a plant that writes none.  label is copied; CAV_OK or CAV_EINVAL. */
    int (*label)(void *ctx, const char *label, struct diag *d);
    /* A run nobody commands and nobody reports in (case none, the draw
     * without waves) is the same whichever vehicles are CAVs, so the same
     * for every G, p_p and p_a of one draw seed: true for the CTM, where
     * CAVs act on the traffic only when commanded; false for SUMO, where
     * they are vehicles of their own type.  A sweep then runs those two
     * once per draw seed and channel setting (sweep.c, reuse). */
    bool uncontrolled_ignores_cavs;
    /* Its plants fill the actuators' gap_m and leader_v_kmh (SUMO); false:
     * they give INFINITY and NaN (the CTM has no gaps), and a controller
     * that needs them is refused at open (controller_open_on). */
    bool has_local_view;
    /* Whether the draw's waves act on the plants opened for p; NULL:
     * always (the CTM, whose downstream boundary they are).  SUMO with
     * sumo_gate = 0 closes no gate for them: its run of the draw without
     * waves is then its case none, vehicle for vehicle, and is not run a
     * second time (experiment_measure_refs, the sweep). */
    bool (*drawn_waves_act)(const struct params *p);
};

/* Set pf's run label if it has one (see plant_factory.label). */
int plant_factory_label(const struct plant_factory *pf, const char *label, struct diag *d);

/* Whether the draw's waves act on pf's plants for p (plant_factory.drawn_waves_act). */
bool plant_factory_drawn_waves_act(const struct plant_factory *pf, const struct params *p);

#endif
