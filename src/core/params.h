/*
 * params.h - the read-only description of one experiment ("the plan").
 *
 * Every number the model, the random draw, the estimator and the
 * controller use lives here, in the units given beside it.  A params is
 * filled by the scenario reader (src/io/scenario_load.c), checked once by
 * params_check(), and then shared read-only by every run that uses it.
 * Densities are per km over both lanes, flows veh/h over both lanes.
 */
#ifndef CAVSIM_PARAMS_H
#define CAVSIM_PARAMS_H

#include <stdbool.h>
#include <stdint.h>

#include "util/diag.h"

#define PARAMS_MAX_CELLS 1000
/* Most CAVs a run may be expected to draw (params_expected_cavs): a CAV
 * costs about 150 bytes of memory while a run holds it, so a run at the cap
 * takes ~150 MB; and a paper hour with every vehicle a CAV (5 km at jam
 * density 120 veh/km, then capacity 4000 veh/h) draws ~4600 of them, so
 * the cap is 200 times the densest traffic there is. */
#define PARAMS_MAX_CAVS 1000000
#define PARAMS_MAX_WAVES 16
/* Room for the controllers' own parameter blocks (controller.h), bytes. */
#define PARAMS_CONTROLLER_BYTES 1024
#define PARAMS_NAME_MAX 64
#define PARAMS_MAX_PASS 16

/* The five cases of the paper's Table I, then the sensing cases cavsim adds
 * (run only when named: CASE_PAPER_COUNT ends the paper's). */
enum control_case {
    CASE_NONE = 0,   /* no sensors, no actuators                     */
    CASE_PREDEFINED, /* probes and actuators sense                   */
    CASE_ADAPTIVE,   /* predefined plus CAVs triggered near congestion */
    CASE_ALL,        /* every CAV senses                             */
    CASE_FULL,       /* every cell is measured                       */
    CASE_DETECTORS,  /* fixed loop detectors every detector_spacing_km, no CAV reports */
    CASE_COUNT
};
#define CASE_PAPER_COUNT CASE_DETECTORS /* the cases of Table I: [0, this) */
/* Every case, in the enum's order, as messages and help list them. */
#define CONTROL_CASES_LIST "none, predefined, adaptive, all, full, detectors"

const char *control_case_name(enum control_case c);
/* Returns the case for name, or -1 if name is not one of the cases. */
int control_case_parse(const char *name);

struct params {
    char name[PARAMS_NAME_MAX]; /* scenario name, for output            */

    /* road and discretisation */
    double road_km;    /* l, length of the observed segment, km       */
    double cell_km;    /* L, cell length, km                           */
    double step_s;     /* T, time step, s                              */
    double duration_h; /* t_sim, simulated time, h                     */

    /* fundamental diagram (triangular, with capacity drop) */
    double v_kmh; /* V, free-flow speed, km/h                     */
    double w_kmh; /* W, congestion wave speed, km/h               */
    double sigma; /* critical density, veh/km                     */
    double p_jam; /* P, jam density, veh/km                       */
    double alpha; /* capacity-drop parameter, [0, 1]              */

    /* moving bottleneck and control */
    double sigma_b;         /* density that a slow CAV does not pass, veh/km */
    double u_min_kmh;       /* lowest commanded actuator speed, km/h        */
    double delta_km;        /* trigger distance, km                         */
    double wave_detect_rho; /* a congested run of rho_hat is tracked as a wave
                               only when its densest cell reaches this, veh/km */
    int rho_bar_as_printed; /* 1: eq. (um)'s rho_bar divides the sum over i_y..i_h by
                               i_h - i_y as the paper prints it; 0: the mean */
    double jam_speed_kmh;   /* a congested cell whose measured mean speed is at least
                               this is a moving queue, not a jam; 0: off, km/h */

    /* the controller's model of a slowed actuator, measured on the plant
       (cavsim calibrate); n_pass = 0: the CTM's (V - u)(sigma - sigma_b) */
    int n_pass;                         /* points of pass_u_kmh                 */
    double pass_u_kmh[PARAMS_MAX_PASS]; /* actuator speeds u, increasing, km/h    */
    int n_pass_flows;                   /* points of pass_vehh (= n_pass)       */
    double pass_vehh[PARAMS_MAX_PASS];  /* flow passing it, in its frame, veh/h */
    int actuator_lane;                  /* lane a commanded actuator holds (SUMO):
                                           0 right, 1 left                       */
    char model_plant[PARAMS_NAME_MAX];  /* the plant the passing-flow table and
                                           jam_speed_kmh were measured on ("ctm",
                                           "sumo"); on another plant the controller
                                           uses the CTM's own law and densities only.
                                           "any": on every plant               */

    /* guards (docs/MODEL.md section 7); 0 turns each off */
    double guard_entry_km;    /* no actuator is commanded closer than this to x = 0, km */
    double release_timeout_s; /* an actuator commanded this long is released, s          */
    int release_free_steps;   /* ... or once no measured cell ahead of it (up to its
                                 wave's head) was congested for this many steps         */
    int release_at_tail;      /* 1: an actuator that cannot dissolve its wave is not
                              driven into it: released before it meets the tail       */

    /* risk-aware release (docs/RESULTS.md "When control backfires"); 0 turns each off */
    double release_meter_s; /* an actuator whose command ends keeps metering its platoon
                               (flow at it q_d) for up to this long, s                 */
    double reserve_below;   /* with fewer actuators than this expected on the road
                               (l / G * p_a), the downstream-most one is kept
                               uncommanded until a second wave has been tracked      */
    double abreast_m;       /* of two commanded actuators closer than this, the
                               upstream one is released, m                           */
    int skip_saturated;     /* 1: an actuator eq. (um) would saturate at u_min is not
                               commanded (the wave is handed upstream at once)       */

    /* demand and initial state */
    double q0_vehh;        /* mean inflow q0-bar, veh/h               */
    double inflow_block_s; /* inflow is piecewise constant over this   */
    double inflow_spread;  /* q_in = q0 * U[1 - s, 1 + s]             */
    double rho0_spread;    /* rho_i(0) = q0/V * U[1 - s, 1 + s]       */

    /* stop-and-go waves entering from downstream */
    int waves_min, waves_max;                  /* number of waves per run, inclusive */
    double wave_start_max_h;                   /* t_k ~ U[0, this]                 */
    double wave_rho_c_min, wave_rho_c_max;     /* rho_c^k ~ U[min, max]       */
    double wave_spill_min_s, wave_spill_max_s; /* tau_k ~ U[min, max]     */

    /* the SUMO plant's own choices (docs/SUMO.md, "field.ini"); the CTM plant
       ignores them */
    int sumo_gate;                      /* 1: each drawn wave closes SUMO's gate
                                           for its spill-back time (the paper's
                                           waves); 0: no gate, SUMO's waves are its
                                           own (a bottleneck and its drivers)     */
    char sumo_drivers[PARAMS_NAME_MAX]; /* SUMO's vehicle types: "paper"
                                           (vtypes.add.xml) or "field"
                                           (vtypes_field.add.xml), beside the
                                           network                               */

    /* connected automated vehicles */
    double gap_km;     /* G, mean spacing between CAVs in free flow    */
    double p_probe;    /* p_p                                          */
    double p_actuator; /* p_a                                          */

    /* the sensing channel between plant and estimator (src/estimation/channel.c,
       docs/MODEL.md section 10); every key at 0: exact messages, at once */
    double noise;           /* relative sd of the log-normal noise on a reported density */
    double noise_abs_vehkm; /* sd of the additive Gaussian noise on it, veh/km       */
    int count_noise;        /* 1: the CTM plant reports Poisson(rho L) / L (counts)   */
    double p_loss;          /* probability that a message is lost (good state)        */
    double ge_p_gb;         /* Gilbert-Elliott: P(good -> bad) per step; 0: no bursts */
    double ge_p_bg;         /* P(bad -> good) per step: mean burst 1 / ge_p_bg steps  */
    double ge_loss_bad;     /* probability that a message is lost in the bad state    */
    int latency_steps;      /* k: a message measured at t arrives at t + k T          */
    int commands_exact;     /* 1: speed commands bypass the channel (0: lost, late)   */
    double trigger_margin;  /* robust trigger: rho_hat > sigma + this, veh/km         */
    int trigger_steps;      /* ... for this many steps in a row (0, 1: the paper's)   */

    /* the estimator (docs/MODEL.md section 11) */
    char observer[PARAMS_NAME_MAX]; /* "paper" (Sec. IV-A) or "enkf"              */
    int enkf_members;               /* ensemble size N                             */
    double enkf_model_sd;           /* sd of the model error added per cell and step, veh/km */
    double enkf_obs_sd;             /* sd of a reported density it assumes, veh/km  */
    double enkf_obs_rel;            /* ... plus this share of the reported value   */
    double enkf_loc_km;             /* localisation: Gaspari-Cohn half-width c, km  */

    /* the controller (src/control/controller.h): the name of its ops */
    char controller[PARAMS_NAME_MAX]; /* "paper" (Sec. III); checked by the scenario */
    /* every registered controller's own parameter block, opaque here: each
       at the offset its registry entry gives (controller_block), filled by
       controller_params_default, set by the scenario reader through the
       controllers' key tables.  n_controller_blocks: how many registered
       controllers have theirs (0 after params_default). */
    int n_controller_blocks;
    _Alignas(16) unsigned char controller_blocks[PARAMS_CONTROLLER_BYTES];

    /* the corridor (src/core/corridor.h, docs/CORRIDOR.md): sections, ramps,
       lane drops.  Every list empty: the paper's uniform road, no ramps.
       Lists hold at most PARAMS_MAX_PASS values (the scenario's list size). */
    int lanes_ref;                         /* lanes that sigma, p_jam, V sigma refer to */
    int n_section_km;                      /* values of section_km                     */
    double section_km[PARAMS_MAX_PASS];    /* start of each section, km; first 0       */
    int n_section_lanes;                   /* values of section_lanes (= n_section_km)  */
    double section_lanes[PARAMS_MAX_PASS]; /* lanes of each section, whole, >= 1       */
    int n_onramp_km;                       /* on-ramps                                 */
    double onramp_km[PARAMS_MAX_PASS];     /* on-ramp positions, km, increasing        */
    int n_onramp_t_h;                      /* demand blocks (0: one, constant)         */
    double onramp_t_h[PARAMS_MAX_PASS];    /* start of each demand block, h; first 0   */
    int n_onramp_vehh;                     /* on-ramps x blocks                        */
    double onramp_vehh[PARAMS_MAX_PASS];   /* demand of ramp r in block b at index
                                              r * max(1, n_onramp_t_h) + b, veh/h      */
    double onramp_cap_vehh;                /* most an on-ramp discharges, veh/h        */
    double merge_priority;                 /* p: share of a congested merge's supply
                                              the main line gets (Daganzo 1995)        */
    int n_offramp_km;                      /* off-ramps                                */
    double offramp_km[PARAMS_MAX_PASS];    /* off-ramp positions, km, increasing       */
    int n_offramp_share;                   /* values of offramp_share (= n_offramp_km)  */
    double offramp_share[PARAMS_MAX_PASS]; /* beta: share of the main flow leaving     */
    int ramp_measured;                     /* 1: the observer reads the ramp flows from
                                              detectors (through the channel's noise);
                                              0: it assumes demand means and shares    */
    /* the detectors of case detectors, and the road's speed-limit signs that
       a controller with signs (vsl: SPECIALIST, Hegyi et al. 2008;
       docs/MODEL.md section 15) drives: where they stand and how drivers
       follow them are the road's, which the plant builds; the limit shown
       is the controller's (its own key, vsl_speed_kmh) */
    double detector_spacing_km; /* a loop detector every this, at (k + 1/2) of it, km      */
    double vsl_sign_spacing_km; /* a speed-limit sign every this; sign k rules
                                   [k s, (k + 1) s), km                                  */
    double vsl_compliance;      /* SUMO: share of the limit's reduction drivers follow     */

    /* run */
    uint64_t seed; /* base seed of the random draw                 */
    /* the most a run's per-step tables (density, estimate, cavs, waves) may
     * hold together, MB (10^6 bytes): a run stops (exit 1) before it fills
     * a disk.  A file may lower it; only the command line raises it above
     * PARAMS_MAX_OUTPUT_MB (scenario_check_trust). */
    double max_output_mb;

    /* derived by params_check(): */
    int n_cells; /* N = l / L                                    */
    int n_steps; /* t_sim / T                                    */
};

/* Fill p with the paper's values (Table II and the defaults of docs/MODEL.md). */
void params_default(struct params *p);

/*
 * Check ranges and consistency and fill the derived fields.  On failure
 * returns CAV_EINVAL with d->field naming the offending key (the
 * scenario's key spelling) and d->reason saying why.
 */
int params_check(struct params *p, struct diag *d);

/* The keys a failed check on key also depends on, comma-separated, or "":
 * e.g. "step_s" -> "v_kmh,w_kmh,cell_km" (the CFL condition). */
const char *params_check_related(const char *key);

/* The fastest characteristic speed of the FD, max(V, W), km/h: the CFL
 * condition is T * params_max_wave_speed(p) <= L. */
double params_max_wave_speed(const struct params *p);

/* Derived quantities of the fundamental diagram. */
double params_capacity(const struct params *p);                     /* V*sigma, veh/h   */
double params_rho_discharge(const struct params *p, double rho_c);  /* rho_d */
double params_lambda_d(const struct params *p);                     /* head speed, km/h (<0) */
double params_rho_bottleneck(const struct params *p, double u_kmh); /* rho_b */
/* Flow passing an actuator held at u, in its frame, veh/h: the scenario's
 * measured table (linear between its points, flat beyond them) or the
 * CTM's (V - u)(sigma - sigma_b). */
double params_pass_flow(const struct params *p, double u_kmh);
/* p as the estimator and controller use it on plant `plant` ("ctm",
 * "sumo"): without the measured model when it was measured on another. */
void params_for_plant(struct params *p, const char *plant);
double params_tts_min(const struct params *p); /* q0/V * l * t_sim */
/* CAVs a run draws on average, (l + V t_sim)/G: those on the road at t = 0
 * and those entering in free flow over the run. */
double params_expected_cavs(const struct params *p);
/* Signs of the vsl controller: ceil(l / vsl_sign_spacing_km), at most
 * PARAMS_MAX_CELLS. */
int params_n_signs(const struct params *p);

/* The estimators of the observer key. */
/* The default of max_output_mb: 1 GB, 40 times a paper run (25 MB). */
#define PARAMS_MAX_OUTPUT_MB 1024.0

enum observer_kind { OBSERVER_PAPER = 0, OBSERVER_ENKF, OBSERVER_COUNT };
const char *observer_kind_name(enum observer_kind k); /* "paper", "enkf", "?" */
int observer_kind_parse(const char *name);            /* the kind, or -1        */

#endif
