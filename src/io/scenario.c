/*
 * scenario.c - the scenario file: INI text <-> struct params + sweep grid.
 *
 * One static table, key_table[], describes every key a scenario may hold:
 * its section, its name, its type, where it lives (struct params or struct
 * sweep_grid), its default as it would be written in a file, its range and
 * a one-line meaning.  That table drives everything here: the defaults a
 * missing key takes, parsing and range checks (scenario_load and
 * scenario_override go through the same set_value()), writing a resolved
 * file that reads back to identical bits (scenario_write), the fingerprint,
 * and the key list of `cavsim run --help` (scenario_print_keys).
 *
 * Files are parsed with libinih.  Its handler is not told line numbers, so
 * the file is fed through ini_parse_stream() with our own line reader that
 * counts lines; the line each key was set on is remembered so that a later
 * consistency failure (params_check, which only names a key) can point at
 * it.  The first error stops the parse; diagnostics are "file:line: key:
 * reason" and nothing is printed here.
 *
 * A key is identified by (section, key).  gap_km, p_probe and p_actuator
 * exist both in [cavs] (the single-run value) and in [sweep] (the grid
 * lists); in an override a bare key means the non-sweep one and
 * "sweep.gap_km" (generally "section.key") names a key by section.
 *
 * Fingerprint: FNV-1a 64 over the text scenario_write() produces, minus its
 * comment lines (path, overrides, meanings), minus the [run] seed line and
 * minus the [sweep] runs line, so a sweep may be resumed with more runs,
 * and minus the [run] max_output_mb line (a limit, not the model).  Every
 * other key, including the scenario name, is part of it.
 *
 * Trust (README, "Trust"): a scenario travels between people, so a key may
 * only describe the model and its numbers.  Every key here is a number, a
 * list of numbers or cases, or a name from a closed set (model_plant,
 * observer, controller) or of plain characters (name, which no path is
 * made of): none starts a program, names a path or a host.  The one key
 * that could hurt the reader is max_output_mb, which bounds what a run
 * writes: a file may lower it but not raise it above the default
 * (scenario_check_trust).
 */
#include "io/scenario.h"

#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "control/controller.h"
#include "core/corridor.h"
#include "util/decimal.h"
#include "util/safefile.h"

enum key_type {
    KT_DOUBLE,     /* double                                        */
    KT_INT,        /* int                                           */
    KT_U64,        /* uint64_t                                      */
    KT_STRING,     /* char[PARAMS_NAME_MAX]                         */
    KT_CONTROLLER, /* char[PARAMS_NAME_MAX], a name controller_find knows */
    KT_DLIST,      /* double[SWEEP_MAX_VALUES] with an int count     */
    KT_CASES,      /* enum control_case[CASE_COUNT] with an int count */
    KT_OBSLIST,    /* int[OBSERVER_COUNT] (enum observer_kind) with an int count */
    KT_CTLLIST     /* char[SWEEP_MAX_CONTROLLERS][SWEEP_CONTROLLER_NAME] with an int count */
};

enum key_home { IN_PARAMS, IN_GRID };

/* flags */
#define MIN_OPEN 1u /* the range excludes min */
#define MAX_OPEN 2u /* the range excludes max */
#define OMIT_DEFAULT                                                                               \
    4u /* written (and fingerprinted) only when not at its default,                                \
          so files of the time before the key stay byte-identical */

struct key_def {
    const char *section;
    const char *key;
    const char *id; /* unique name in overrides and diagnostics */
    enum key_type type;
    enum key_home home;
    size_t off;       /* offset of the value (of the array for lists) */
    size_t count_off; /* lists: offset of the int element count       */
    const char *def;  /* grid keys: default, spelt as in a file; params
                         keys: NULL, the default is params_default()'s */
    double min, max;  /* range of the value (of each element); strings: length */
    unsigned flags;
    const char *meaning; /* one line, with units                         */
};

#define P_(field) IN_PARAMS, offsetof(struct params, field), 0
#define PL_(field, count) IN_PARAMS, offsetof(struct params, field), offsetof(struct params, count)
#define G_(field, count)                                                                           \
    IN_GRID, offsetof(struct sweep_grid, field), offsetof(struct sweep_grid, count)
#define INF INFINITY

static const struct key_def key_table[] = {
    {"scenario", "name", "name", KT_STRING, P_(name), NULL, 1, PARAMS_NAME_MAX - 1, 0,
     "scenario name, written to the outputs (letters, digits, _ . + -)"},

    {"road", "road_km", "road_km", KT_DOUBLE, P_(road_km), NULL, 0, INF, MIN_OPEN,
     "l, length of the observed segment, km (paper)"},
    {"road", "cell_km", "cell_km", KT_DOUBLE, P_(cell_km), NULL, 0, INF, MIN_OPEN,
     "L, cell length, km; l/L whole, at most 1000 cells"},
    {"road", "step_s", "step_s", KT_DOUBLE, P_(step_s), NULL, 0, INF, MIN_OPEN,
     "T, time step, s; CFL: T*max(V, W) <= L"},
    {"road", "duration_h", "duration_h", KT_DOUBLE, P_(duration_h), NULL, 0, INF, MIN_OPEN,
     "t_sim, simulated time, h; a whole number of steps"},

    /* the corridor (src/core/corridor.h, docs/CORRIDOR.md); all empty: the paper's road */
    {"corridor", "lanes_ref", "lanes_ref", KT_INT, P_(lanes_ref), NULL, 1, 100, OMIT_DEFAULT,
     "lanes that sigma, p_jam and V*sigma refer to; densities count per this many lanes"},
    {"corridor", "section_km", "section_km", KT_DLIST, PL_(section_km, n_section_km), NULL, 0, INF,
     OMIT_DEFAULT, "start of each section, km: first 0, increasing, on cell edges"},
    {"corridor", "section_lanes", "section_lanes", KT_DLIST, PL_(section_lanes, n_section_lanes),
     NULL, 1, 100, OMIT_DEFAULT, "lanes of each section, whole; fewer than before: a lane drop"},
    {"corridor", "onramp_km", "onramp_km", KT_DLIST, PL_(onramp_km, n_onramp_km), NULL, 0, INF,
     OMIT_DEFAULT, "on-ramp positions, km, increasing: each joins the cell holding it"},
    {"corridor", "onramp_t_h", "onramp_t_h", KT_DLIST, PL_(onramp_t_h, n_onramp_t_h), NULL, 0, INF,
     OMIT_DEFAULT, "starts of the on-ramp demand blocks, h: first 0; empty: one block"},
    {"corridor", "onramp_vehh", "onramp_vehh", KT_DLIST, PL_(onramp_vehh, n_onramp_vehh), NULL, 0,
     INF, OMIT_DEFAULT, "on-ramp demand, veh/h: every block of ramp 1, then of ramp 2, ..."},
    {"corridor", "onramp_cap_vehh", "onramp_cap_vehh", KT_DOUBLE, P_(onramp_cap_vehh), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "most an on-ramp discharges into the merge, veh/h"},
    {"corridor", "merge_priority", "merge_priority", KT_DOUBLE, P_(merge_priority), NULL, 0, 1,
     OMIT_DEFAULT, "p: share of a congested merge's supply the main line gets (Daganzo 1995)"},
    {"corridor", "offramp_km", "offramp_km", KT_DLIST, PL_(offramp_km, n_offramp_km), NULL, 0, INF,
     OMIT_DEFAULT, "off-ramp positions, km, increasing: each leaves the cell holding it"},
    {"corridor", "offramp_share", "offramp_share", KT_DLIST, PL_(offramp_share, n_offramp_share),
     NULL, 0, 1, OMIT_DEFAULT,
     "share of the main flow that leaves at each off-ramp (FIFO diverge)"},
    {"corridor", "ramp_measured", "ramp_measured", KT_INT, P_(ramp_measured), NULL, 0, 1,
     OMIT_DEFAULT, "1: the observer reads ramp flows from detectors (noise key); 0: their means"},

    {"fd", "v_kmh", "v_kmh", KT_DOUBLE, P_(v_kmh), NULL, 0, INF, MIN_OPEN,
     "V, free-flow speed, km/h (Table II)"},
    {"fd", "w_kmh", "w_kmh", KT_DOUBLE, P_(w_kmh), NULL, 0, INF, MIN_OPEN,
     "W, congestion wave speed, km/h (Table II)"},
    {"fd", "sigma", "sigma", KT_DOUBLE, P_(sigma), NULL, 0, INF, MIN_OPEN,
     "critical density, veh/km both lanes (Table II); below p_jam"},
    {"fd", "p_jam", "p_jam", KT_DOUBLE, P_(p_jam), NULL, 0, INF, MIN_OPEN,
     "P, jam density, veh/km; sigma(V+W)/W"},
    {"fd", "alpha", "alpha", KT_DOUBLE, P_(alpha), NULL, 0, 1, 0,
     "capacity-drop parameter (Table II)"},

    {"control", "sigma_b", "sigma_b", KT_DOUBLE, P_(sigma_b), NULL, 0, INF, 0,
     "density passing a slow CAV, veh/km; below sigma"},
    {"control", "u_min_kmh", "u_min_kmh", KT_DOUBLE, P_(u_min_kmh), NULL, 0, INF, MIN_OPEN,
     "lowest commanded actuator speed, km/h (Table II); at most V"},
    {"control", "delta_km", "delta_km", KT_DOUBLE, P_(delta_km), NULL, 0, INF, 0,
     "delta, trigger distance of the adaptive case, km"},
    {"control", "wave_detect_rho", "wave_detect_rho", KT_DOUBLE, P_(wave_detect_rho), NULL, 0, INF,
     MIN_OPEN, "tracker: a congested run is a wave when its jam's density reaches this, veh/km"},
    {"control", "rho_bar_as_printed", "rho_bar_as_printed", KT_INT, P_(rho_bar_as_printed), NULL, 0,
     1, 0, "1: rho_bar of eq. (um) divided by i_h - i_y as printed (a typo); 0: the mean"},
    {"control", "jam_speed_kmh", "jam_speed_kmh", KT_DOUBLE, P_(jam_speed_kmh), NULL, 0, INF, 0,
     "tracker: congestion whose measured speed reaches this is a queue, not a jam, km/h; 0 off"},
    {"control", "pass_u_kmh", "pass_u_kmh", KT_DLIST, PL_(pass_u_kmh, n_pass), NULL, 0, INF,
     MIN_OPEN, "speeds of the measured passing-flow table, increasing, km/h; empty: CTM law"},
    {"control", "pass_vehh", "pass_vehh", KT_DLIST, PL_(pass_vehh, n_pass_flows), NULL, 0, INF, 0,
     "flow passing an actuator at each pass_u_kmh, in its frame, veh/h (cavsim calibrate)"},
    {"control", "actuator_lane", "actuator_lane", KT_INT, P_(actuator_lane), NULL, 0, 1, 0,
     "lane a commanded actuator holds on SUMO: 0 right, 1 left"},
    {"control", "controller", "controller", KT_CONTROLLER, P_(controller), NULL, 1, 15,
     OMIT_DEFAULT, "the controller that acts on the actuators: paper (Sec. III, eq. um)"},
    {"jad", "jad_u_min_kmh", "jad_u_min_kmh", KT_DOUBLE, P_(jad_u_min_kmh), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "jad: lowest absorbing speed, km/h; slower is handed upstream"},
    {"jad", "jad_replan_s", "jad_replan_s", KT_DOUBLE, P_(jad_replan_s), NULL, 0, INF, OMIT_DEFAULT,
     "jad: a planned speed is kept this long, s; 0: planned every step"},
    {"jad", "jad_inflow_km", "jad_inflow_km", KT_DOUBLE, P_(jad_inflow_km), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "jad: rho_in is the mean rho_hat this far behind the tail, km"},
    {"control", "model_plant", "model_plant", KT_STRING, P_(model_plant), NULL, 1, 15, 0,
     "plant the pass_* table and jam_speed_kmh apply to: any, ctm or sumo"},
    {"control", "guard_entry_km", "guard_entry_km", KT_DOUBLE, P_(guard_entry_km), NULL, 0, INF, 0,
     "guard: no actuator is commanded within this of x = 0 (insertion), km; 0 off"},
    {"control", "release_timeout_s", "release_timeout_s", KT_DOUBLE, P_(release_timeout_s), NULL, 0,
     INF, 0, "guard: an actuator commanded this long is released, s; 0 off"},
    {"control", "release_free_steps", "release_free_steps", KT_INT, P_(release_free_steps), NULL, 0,
     1000000, 0, "guard: released once the road ahead was measured free this many steps; 0 off"},
    {"control", "release_at_tail", "release_at_tail", KT_INT, P_(release_at_tail), NULL, 0, 1, 0,
     "guard: 1 releases an actuator that cannot dissolve its wave before it meets the tail"},
    {"control", "release_meter_s", "release_meter_s", KT_DOUBLE, P_(release_meter_s), NULL, 0, INF,
     OMIT_DEFAULT, "risk: a released actuator meters its platoon at q_d for up to this, s; 0 off"},
    {"control", "reserve_below", "reserve_below", KT_DOUBLE, P_(reserve_below), NULL, 0, INF,
     OMIT_DEFAULT, "risk: below this many expected actuators, keep one in reserve; 0 off"},
    {"control", "abreast_m", "abreast_m", KT_DOUBLE, P_(abreast_m), NULL, 0, INF, OMIT_DEFAULT,
     "risk: of two commanded actuators closer than this, release the upstream one, m; 0 off"},
    {"control", "skip_saturated", "skip_saturated", KT_INT, P_(skip_saturated), NULL, 0, 1,
     OMIT_DEFAULT, "risk: 1 leaves uncommanded an actuator that would saturate at u_min"},
    {"control", "trigger_margin", "trigger_margin", KT_DOUBLE, P_(trigger_margin), NULL, 0, INF,
     OMIT_DEFAULT, "robust adaptive trigger: rho_hat > sigma + this, veh/km; 0: the paper's"},
    {"control", "trigger_steps", "trigger_steps", KT_INT, P_(trigger_steps), NULL, 0, 1000,
     OMIT_DEFAULT, "robust adaptive trigger: ... for this many steps in a row; 0, 1: at once"},
    /* the per-actuator baselines of Stern et al. 2018 (docs/MODEL.md section 14) */
    {"followerstopper", "u_ms", "fs_u_ms", KT_DOUBLE, P_(fs_u_ms), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "FollowerStopper: desired speed U, m/s"},
    {"followerstopper", "dx1_m", "fs_dx1_m", KT_DOUBLE, P_(fs_dx0_m[0]), NULL, 0, INF, OMIT_DEFAULT,
     "FollowerStopper: window offset dx_1^0 (below dx_1: stop), m"},
    {"followerstopper", "dx2_m", "fs_dx2_m", KT_DOUBLE, P_(fs_dx0_m[1]), NULL, 0, INF, OMIT_DEFAULT,
     "FollowerStopper: window offset dx_2^0 (> dx_1^0; up to dx_2: follow the leader), m"},
    {"followerstopper", "dx3_m", "fs_dx3_m", KT_DOUBLE, P_(fs_dx0_m[2]), NULL, 0, INF, OMIT_DEFAULT,
     "FollowerStopper: window offset dx_3^0 (> dx_2^0; beyond dx_3: U), m"},
    {"followerstopper", "d1_ms2", "fs_d1_ms2", KT_DOUBLE, P_(fs_d_ms2[0]), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "FollowerStopper: curvature d_1 of window 1, m/s^2"},
    {"followerstopper", "d2_ms2", "fs_d2_ms2", KT_DOUBLE, P_(fs_d_ms2[1]), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "FollowerStopper: curvature d_2 of window 2, m/s^2"},
    {"followerstopper", "d3_ms2", "fs_d3_ms2", KT_DOUBLE, P_(fs_d_ms2[2]), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "FollowerStopper: curvature d_3 of window 3, m/s^2"},
    {"pi_sat", "history_s", "pi_history_s", KT_DOUBLE, P_(pi_history_s), NULL, 0, 3600,
     MIN_OPEN | OMIT_DEFAULT,
     "PI with saturation: U is the actuator's own mean speed over this past, s"},
    {"pi_sat", "g_l_m", "pi_g_l_m", KT_DOUBLE, P_(pi_g_l_m), NULL, 0, INF, OMIT_DEFAULT,
     "PI with saturation: gap g_l where the catch-up term starts, m"},
    {"pi_sat", "g_u_m", "pi_g_u_m", KT_DOUBLE, P_(pi_g_u_m), NULL, 0, INF, OMIT_DEFAULT,
     "PI with saturation: gap g_u (> g_l) where it reaches v_catch, m"},
    {"pi_sat", "v_catch_ms", "pi_v_catch_ms", KT_DOUBLE, P_(pi_v_catch_ms), NULL, 0, INF,
     OMIT_DEFAULT, "PI with saturation: catch-up speed v_catch added to U, m/s"},
    {"pi_sat", "gamma_m", "pi_gamma_m", KT_DOUBLE, P_(pi_gamma_m), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT,
     "PI with saturation: width gamma of the alpha ramp above the safe gap, m"},
    {"pi_sat", "dxs_min_m", "pi_dxs_min_m", KT_DOUBLE, P_(pi_dxs_min_m), NULL, 0, INF, OMIT_DEFAULT,
     "PI with saturation: safe gap dx_s = max(dxs_time_s * dv, this), m"},
    {"pi_sat", "dxs_time_s", "pi_dxs_time_s", KT_DOUBLE, P_(pi_dxs_time_s), NULL, 0, INF,
     OMIT_DEFAULT, "PI with saturation: the time factor of dx_s, s"},

    {"demand", "q0_vehh", "q0_vehh", KT_DOUBLE, P_(q0_vehh), NULL, 0, INF, MIN_OPEN,
     "mean inflow q0, veh/h (Table II); below V*sigma"},
    {"demand", "inflow_block_s", "inflow_block_s", KT_DOUBLE, P_(inflow_block_s), NULL, 0, INF,
     MIN_OPEN, "the inflow is constant over blocks of this length, s"},
    {"demand", "inflow_spread", "inflow_spread", KT_DOUBLE, P_(inflow_spread), NULL, 0, 1, MAX_OPEN,
     "s: block inflow q_in = q0*U[1-s, 1+s]"},
    {"demand", "rho0_spread", "rho0_spread", KT_DOUBLE, P_(rho0_spread), NULL, 0, 1, MAX_OPEN,
     "s: initial density rho_i(0) = q0/V*U[1-s, 1+s]"},

    {"waves", "waves_min", "waves_min", KT_INT, P_(waves_min), NULL, 0, PARAMS_MAX_WAVES, 0,
     "fewest stop-and-go waves per run"},
    {"waves", "waves_max", "waves_max", KT_INT, P_(waves_max), NULL, 0, PARAMS_MAX_WAVES, 0,
     "most stop-and-go waves per run; at least waves_min"},
    {"waves", "wave_start_max_h", "wave_start_max_h", KT_DOUBLE, P_(wave_start_max_h), NULL, 0, INF,
     0, "wave start t_k ~ U[0, this], h; at most duration_h"},
    {"waves", "wave_rho_c_min", "wave_rho_c_min", KT_DOUBLE, P_(wave_rho_c_min), NULL, 0, INF,
     MIN_OPEN, "jam density rho_c ~ U[min, max], veh/km; above sigma"},
    {"waves", "wave_rho_c_max", "wave_rho_c_max", KT_DOUBLE, P_(wave_rho_c_max), NULL, 0, INF,
     MIN_OPEN, "upper end of rho_c, veh/km; at most p_jam"},
    {"waves", "wave_spill_min_s", "wave_spill_min_s", KT_DOUBLE, P_(wave_spill_min_s), NULL, 0, INF,
     0, "spill-back time tau_k ~ U[min, max], s"},
    {"waves", "wave_spill_max_s", "wave_spill_max_s", KT_DOUBLE, P_(wave_spill_max_s), NULL, 0, INF,
     0, "upper end of tau_k, s; at least wave_spill_min_s"},

    {"cavs", "gap_km", "gap_km", KT_DOUBLE, P_(gap_km), NULL, 0, INF, MIN_OPEN,
     "G, mean spacing of CAVs in free flow, km (single run)"},
    {"cavs", "p_probe", "p_probe", KT_DOUBLE, P_(p_probe), NULL, 0, 1, 0,
     "p_p, probability a CAV is a probe (single run)"},
    {"cavs", "p_actuator", "p_actuator", KT_DOUBLE, P_(p_actuator), NULL, 0, 1, 0,
     "p_a, probability a CAV is an actuator; p_p + p_a <= 1"},

    {"sensing", "noise", "noise", KT_DOUBLE, P_(noise), NULL, 0, INF, OMIT_DEFAULT,
     "relative sd of log-normal noise on each reported density; 0: exact"},
    {"sensing", "noise_abs_vehkm", "noise_abs_vehkm", KT_DOUBLE, P_(noise_abs_vehkm), NULL, 0, INF,
     OMIT_DEFAULT, "sd of additive Gaussian noise on each reported density, veh/km"},
    {"sensing", "count_noise", "count_noise", KT_INT, P_(count_noise), NULL, 0, 1, OMIT_DEFAULT,
     "1: the CTM plant reports vehicle counts, Poisson(rho L)/L, as SUMO's binning"},
    {"sensing", "p_loss", "p_loss", KT_DOUBLE, P_(p_loss), NULL, 0, 1, OMIT_DEFAULT,
     "probability that a message (report or command) is lost; good state of ge_*"},
    {"sensing", "ge_p_gb", "ge_p_gb", KT_DOUBLE, P_(ge_p_gb), NULL, 0, 1, OMIT_DEFAULT,
     "Gilbert-Elliott: P(good -> bad) per step and sender; 0: no bursts"},
    {"sensing", "ge_p_bg", "ge_p_bg", KT_DOUBLE, P_(ge_p_bg), NULL, 0, 1, OMIT_DEFAULT,
     "Gilbert-Elliott: P(bad -> good) per step: mean burst 1/ge_p_bg steps"},
    {"sensing", "ge_loss_bad", "ge_loss_bad", KT_DOUBLE, P_(ge_loss_bad), NULL, 0, 1, OMIT_DEFAULT,
     "Gilbert-Elliott: probability that a message is lost in the bad state"},
    {"sensing", "latency_steps", "latency_steps", KT_INT, P_(latency_steps), NULL, 0, 1000,
     OMIT_DEFAULT, "k: a message measured at t arrives at t + k T (commands too)"},
    {"sensing", "commands_exact", "commands_exact", KT_INT, P_(commands_exact), NULL, 0, 1,
     OMIT_DEFAULT, "1: speed commands bypass the channel; 0: lost and late like reports"},

    {"vsl", "detector_spacing_km", "detector_spacing_km", KT_DOUBLE, P_(detector_spacing_km), NULL,
     0, INF, MIN_OPEN | OMIT_DEFAULT,
     "case detectors: a loop detector every this, at (k + 1/2) of it, km (one message each a "
     "step)"},
    {"vsl", "vsl_sign_spacing_km", "vsl_sign_spacing_km", KT_DOUBLE, P_(vsl_sign_spacing_km), NULL,
     0, INF, MIN_OPEN | OMIT_DEFAULT,
     "controller vsl: a speed-limit sign every this; sign k rules [k s, (k + 1) s), km"},
    {"vsl", "vsl_speed_kmh", "vsl_speed_kmh", KT_DOUBLE, P_(vsl_speed_kmh), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT,
     "controller vsl: the limit a sign shows, km/h (SPECIALIST: 60); <= V"},
    {"vsl", "vsl_compliance", "vsl_compliance", KT_DOUBLE, P_(vsl_compliance), NULL, 0, 1,
     OMIT_DEFAULT, "controller vsl on SUMO: share of the limit's speed reduction drivers follow"},

    {"estimator", "observer", "observer", KT_STRING, P_(observer), NULL, 1, 15, OMIT_DEFAULT,
     "paper (Sec. IV-A: measured cells replace the prediction) or enkf"},
    {"estimator", "enkf_members", "enkf_members", KT_INT, P_(enkf_members), NULL, 2, 1000,
     OMIT_DEFAULT, "EnKF: ensemble size N"},
    {"estimator", "enkf_model_sd", "enkf_model_sd", KT_DOUBLE, P_(enkf_model_sd), NULL, 0, INF,
     OMIT_DEFAULT, "EnKF: sd of the model error added per cell and step, veh/km"},
    {"estimator", "enkf_obs_sd", "enkf_obs_sd", KT_DOUBLE, P_(enkf_obs_sd), NULL, 0, INF,
     OMIT_DEFAULT, "EnKF: sd of a reported density it assumes, veh/km"},
    {"estimator", "enkf_obs_rel", "enkf_obs_rel", KT_DOUBLE, P_(enkf_obs_rel), NULL, 0, INF,
     OMIT_DEFAULT, "EnKF: plus this share of the reported density (sds add in quadrature)"},
    {"estimator", "enkf_loc_km", "enkf_loc_km", KT_DOUBLE, P_(enkf_loc_km), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT, "EnKF: Gaspari-Cohn localisation half-width c (zero beyond 2c), km"},

    {"run", "seed", "seed", KT_U64, P_(seed), NULL, 0, 0, 0,
     "base seed of the random draw (run i uses a seed derived from it)"},
    {"run", "max_output_mb", "max_output_mb", KT_DOUBLE, P_(max_output_mb), NULL, 0, INF,
     MIN_OPEN | OMIT_DEFAULT,
     "most MB a run's per-step tables may hold: stops a run before it fills a disk (a file may "
     "only lower it)"},

    {"sweep", "gap_km", "sweep.gap_km", KT_DLIST, G_(gap_km, n_gap), "0.5,1,1.5,2.5", 0, INF,
     MIN_OPEN, "list of G to sweep, km"},
    {"sweep", "p_probe", "sweep.p_probe", KT_DLIST, G_(p_probe, n_probe), "0.1,0.3,0.5,0.7", 0, 1,
     0, "list of p_p to sweep"},
    {"sweep", "p_actuator", "sweep.p_actuator", KT_DLIST, G_(p_actuator, n_actuator), "0.3", 0, 1,
     0, "list of p_a to sweep; max p_p + max p_a <= 1"},
    {"sweep", "cases", "cases", KT_CASES, G_(cases, n_cases), "none,predefined,adaptive,all,full",
     0, 0, 0, "cases to run for every draw; must include none (run first)"},
    {"sweep", "runs", "runs", KT_INT, IN_GRID, offsetof(struct sweep_grid, runs), 0, "100", 1,
     1000000, 0, "random draws per (G, p_p, p_a) combination"},
    {"sweep", "noise", "sweep.noise", KT_DLIST, G_(noise, n_noise), "", 0, INF, OMIT_DEFAULT,
     "list of noise to sweep (adds the channel columns); empty: the single value"},
    {"sweep", "p_loss", "sweep.p_loss", KT_DLIST, G_(p_loss, n_loss), "", 0, 1, OMIT_DEFAULT,
     "list of p_loss to sweep (adds the channel columns)"},
    {"sweep", "latency_steps", "sweep.latency_steps", KT_DLIST, G_(latency_steps, n_latency), "", 0,
     1000, OMIT_DEFAULT, "list of latency_steps to sweep, whole numbers"},
    {"sweep", "observer", "sweep.observer", KT_OBSLIST, G_(observer, n_observer), "", 0, 0,
     OMIT_DEFAULT, "list of observers to sweep: paper, enkf"},
    {"sweep", "controller", "sweep.controller", KT_CTLLIST, G_(controller, n_controller), "", 0, 0,
     OMIT_DEFAULT,
     "controllers to sweep, or variants NAME+KEY=VALUE+... of [control] keys (adds the controller "
     "column)"},
};

#define N_KEYS ((int)(sizeof key_table / sizeof key_table[0]))
_Static_assert(sizeof key_table / sizeof key_table[0] <= SCENARIO_KEYS_MAX,
               "struct scenario's set_at[] holds every key");

/* ---- values ---------------------------------------------------------- */

static void *key_ptr(const struct key_def *k, struct scenario *s)
{
    char *base = k->home == IN_PARAMS ? (char *)&s->p : (char *)&s->grid;
    return base + k->off;
}

static const void *key_cptr(const struct key_def *k, const struct scenario *s)
{
    const char *base = k->home == IN_PARAMS ? (const char *)&s->p : (const char *)&s->grid;
    return base + k->off;
}

static int *key_count(const struct key_def *k, struct scenario *s)
{
    char *base = k->home == IN_PARAMS ? (char *)&s->p : (char *)&s->grid;
    return (int *)(void *)(base + k->count_off);
}

static int key_ccount(const struct key_def *k, const struct scenario *s)
{
    const char *base = k->home == IN_PARAMS ? (const char *)&s->p : (const char *)&s->grid;
    return *(const int *)(const void *)(base + k->count_off);
}

/* The element count of a list key, 0 for a scalar. */
static int key_ccount_if_list(const struct key_def *k, const struct scenario *s)
{
    bool list = k->type == KT_DLIST || k->type == KT_CASES || k->type == KT_OBSLIST ||
                k->type == KT_CTLLIST;
    return list ? key_ccount(k, s) : 0;
}

static int key_find(const char *section, const char *key)
{
    for (int i = 0; i < N_KEYS; i++)
        if (strcmp(key_table[i].section, section) == 0 && strcmp(key_table[i].key, key) == 0)
            return i;
    return -1;
}

static int key_find_id(const char *id)
{
    for (int i = 0; i < N_KEYS; i++)
        if (strcmp(key_table[i].id, id) == 0)
            return i;
    return -1;
}

/* Describe k's range in buf: "> 0", "[0, 1)", ">= 0", "any". */
static void range_text(const struct key_def *k, char *buf, size_t size)
{
    if (k->type == KT_U64) {
        snprintf(buf, size, "0..2^64-1");
    } else if (k->type == KT_STRING) {
        snprintf(buf, size, "%g-%g chars", k->min, k->max);
    } else if (k->type == KT_CONTROLLER) {
        controller_names(buf, size);
    } else if (k->type == KT_CASES) {
        snprintf(buf, size, "case names");
    } else if (k->type == KT_OBSLIST) {
        snprintf(buf, size, "paper, enkf");
    } else if (k->type == KT_CTLLIST) {
        controller_names(buf, size);
    } else if (isinf(k->max)) {
        snprintf(buf, size, "%s%s %.15g", k->type == KT_DLIST ? "each " : "",
                 (k->flags & MIN_OPEN) ? ">" : ">=", k->min);
    } else {
        snprintf(buf, size, "%s%c%.15g, %.15g%c", k->type == KT_DLIST ? "each " : "",
                 (k->flags & MIN_OPEN) ? '(' : '[', k->min, k->max,
                 (k->flags & MAX_OPEN) ? ')' : ']');
    }
}

static bool in_range(const struct key_def *k, double v)
{
    if ((k->flags & MIN_OPEN) ? !(v > k->min) : !(v >= k->min))
        return false;
    if ((k->flags & MAX_OPEN) ? !(v < k->max) : !(v <= k->max))
        return false;
    return true;
}

/* Where an error is reported: file and line of the value being set. */
struct where {
    const char *file;
    long line;
};

/* A plain, finite decimal (decimal.h): no hexadecimal, inf or nan. */
static int parse_double(const char *text, double *out)
{
    return decimal_parse(text, out) == DECIMAL_OK ? 0 : -1;
}

static int parse_double_checked(const struct key_def *k, const char *text, double *out,
                                struct where w, struct diag *d)
{
    double v;
    if (parse_double(text, &v) != 0)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not a number: '%s'", text);
    if (!in_range(k, v)) {
        char r[64];
        range_text(k, r, sizeof r);
        const char *rt = strncmp(r, "each ", 5) == 0 ? r + 5 : r;
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "%s (%g) must be %s%s", k->id, v,
                        isinf(k->max) ? "" : "in ", rt);
    }
    *out = v;
    return CAV_OK;
}

static bool name_char_ok(char c)
{
    return isalnum((unsigned char)c) || c == '_' || c == '.' || c == '+' || c == '-';
}

/* Split text at commas into items (trimmed, in buf); returns the count or
 * -1 if an item is empty, -2 if there are too many. */
static int split_list(const char *text, char *buf, size_t size, char **items, int max)
{
    snprintf(buf, size, "%s", text);
    int n = 0;
    char *p = buf;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = '\0';
        while (isspace((unsigned char)*p))
            p++;
        char *e = p + strlen(p);
        while (e > p && isspace((unsigned char)e[-1]))
            *--e = '\0';
        if (*p == '\0')
            return -1;
        if (n == max)
            return -2;
        items[n++] = p;
        if (!comma)
            return n;
        p = comma + 1;
    }
}

static int set_double(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                      struct diag *d)
{
    double v;
    int rc = parse_double_checked(k, text, &v, w, d);
    if (rc == CAV_OK)
        *(double *)key_ptr(k, s) = v;
    return rc;
}

static int set_int(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d)
{
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (end == text || *end != '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not an integer: '%s'", text);
    if (errno == ERANGE || v < INT_MIN || v > INT_MAX || !in_range(k, (double)v)) {
        char r[64];
        range_text(k, r, sizeof r);
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "%s (%s) must be in %s", k->id, text,
                        r);
    }
    *(int *)key_ptr(k, s) = (int)v;
    return CAV_OK;
}

static int set_u64(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d)
{
    char *end;
    const char *t = text;
    while (isspace((unsigned char)*t))
        t++;
    errno = 0;
    unsigned long long v = strtoull(t, &end, 10);
    if (*t == '-' || *t == '+' || end == t || *end != '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not an unsigned integer: '%s'",
                        text);
    if (errno == ERANGE || v == UINT64_MAX) /* ~0: the library's CAVSIM_SEED_SCENARIO */
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                        "%s (%s) must be at most 2^64 - 2 (2^64 - 1 is reserved)", k->id, text);
    *(uint64_t *)key_ptr(k, s) = (uint64_t)v;
    return CAV_OK;
}

static int set_string(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                      struct diag *d)
{
    size_t n = strlen(text);
    if ((double)n < k->min || (double)n > k->max)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                        "%s must be %g to %g characters, not %zu", k->id, k->min, k->max, n);
    for (size_t i = 0; i < n; i++)
        if (!name_char_ok(text[i]))
            return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                            "%s '%s' has a character other than letters, digits, _ . + -", k->id,
                            text);
    memset(key_ptr(k, s), 0, PARAMS_NAME_MAX); /* no bytes of a longer old value */
    snprintf((char *)key_ptr(k, s), PARAMS_NAME_MAX, "%s", text);
    return CAV_OK;
}

/* A controller's name: one the registry knows (controller_find). */
static int set_controller(const struct key_def *k, struct scenario *s, const char *text,
                          struct where w, struct diag *d)
{
    if (!controller_find(text)) {
        char known[256];
        controller_names(known, sizeof known);
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "unknown controller '%s' (known: %s)",
                        text, known);
    }
    return set_string(k, s, text, w, d);
}

static int set_observers(const struct key_def *k, struct scenario *s, const char *text,
                         struct where w, struct diag *d)
{
    char buf[256];
    char *items[OBSERVER_COUNT + 1];
    int n = split_list(text, buf, sizeof buf, items, OBSERVER_COUNT);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    int v[OBSERVER_COUNT] = {0};
    for (int i = 0; i < n; i++) {
        v[i] = observer_kind_parse(items[i]);
        if (v[i] < 0)
            return diag_set(d, CAV_EPARSE, w.file, w.line, k->id,
                            "unknown observer '%s' (paper, enkf)", items[i]);
        for (int j = 0; j < i; j++)
            if (v[j] == v[i])
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "observer '%s' listed twice",
                                items[i]);
    }
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d observers",
                        OBSERVER_COUNT);
    memcpy(key_ptr(k, s), v, sizeof v); /* v[n..) are 0 */
    *key_count(k, s) = n;
    return CAV_OK;
}

/* A list of controller names, each one the registry knows, none twice. */
static int set_controllers(const struct key_def *k, struct scenario *s, const char *text,
                           struct where w, struct diag *d)
{
    char buf[SWEEP_MAX_CONTROLLERS * SWEEP_CONTROLLER_NAME], known[128];
    char *items[SWEEP_MAX_CONTROLLERS + 1];
    int n = split_list(text, buf, sizeof buf, items, SWEEP_MAX_CONTROLLERS);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d controllers",
                        SWEEP_MAX_CONTROLLERS);
    char v[SWEEP_MAX_CONTROLLERS][SWEEP_CONTROLLER_NAME];
    memset(v, 0, sizeof v);
    for (int i = 0; i < n; i++) {
        if (!controller_find_variant(items[i])) {
            controller_names(known, sizeof known);
            return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                            "unknown controller '%.60s' (known: %s; a variant is "
                            "NAME+KEY=VALUE+..., under %d characters)",
                            items[i], known, SWEEP_CONTROLLER_NAME);
        }
        for (int j = 0; j < i; j++)
            if (strcmp(v[j], items[i]) == 0)
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                                "controller '%s' listed twice", items[i]);
        snprintf(v[i], sizeof v[i], "%s", items[i]);
    }
    memcpy(key_ptr(k, s), v, sizeof v);
    *key_count(k, s) = n;
    return CAV_OK;
}

/* The list's items (n of them), already split: the values of a table or a grid axis. */
static int set_doubles(const struct key_def *k, struct scenario *s, char **items, int n,
                       struct where w, struct diag *d)
{
    size_t cap = k->home == IN_PARAMS ? PARAMS_MAX_PASS : SWEEP_MAX_VALUES;
    double v[SWEEP_MAX_VALUES] = {0};
    for (int i = 0; i < n; i++) {
        int rc = parse_double_checked(k, items[i], &v[i], w, d);
        if (rc != CAV_OK)
            return rc;
        for (int j = 0; j < i && k->home == IN_GRID; j++) /* a grid lists points */
            if (v[j] == v[i])
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "value %g listed twice",
                                v[i]);
    }
    memcpy(key_ptr(k, s), v, cap * sizeof v[0]); /* v[n..cap) are 0 */
    *key_count(k, s) = n;
    return CAV_OK;
}

/* The list's items (n of them), already split: control cases, 'none' stored first. */
static int set_cases(const struct key_def *k, struct scenario *s, char **items, int n,
                     struct where w, struct diag *d)
{
    enum control_case c[CASE_COUNT];
    int at_none = -1;
    for (int i = 0; i < n; i++) {
        int ci = control_case_parse(items[i]);
        if (ci < 0)
            return diag_set(d, CAV_EPARSE, w.file, w.line, k->id,
                            "unknown case '%s' (" CONTROL_CASES_LIST ")", items[i]);
        for (int j = 0; j < i; j++)
            if ((int)c[j] == ci)
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "case '%s' listed twice",
                                items[i]);
        c[i] = (enum control_case)ci;
        if (ci == CASE_NONE)
            at_none = i;
    }
    if (at_none < 0)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                        "cases must include 'none' (the delay ratio needs it)");
    /* 'none' first, the others in the given order */
    enum control_case *dst = key_ptr(k, s);
    memset(dst, 0, CASE_COUNT * sizeof *dst);
    dst[0] = CASE_NONE;
    for (int i = 0, j = 1; i < n; i++)
        if (i != at_none)
            dst[j++] = c[i];
    *key_count(k, s) = n;
    return CAV_OK;
}

static int set_list(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                    struct diag *d)
{
    char buf[1024];
    char *items[SWEEP_MAX_VALUES + 1];
    if (strlen(text) >= sizeof buf)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "list too long");
    int max = k->type == KT_CASES    ? CASE_COUNT
              : k->home == IN_PARAMS ? PARAMS_MAX_PASS
                                     : SWEEP_MAX_VALUES;
    int n = split_list(text, buf, sizeof buf, items, max);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d values in list", max);
    if (k->type == KT_DLIST)
        return set_doubles(k, s, items, n, w, d);
    return set_cases(k, s, items, n, w, d);
}

/*
 * Parse text as the value of key k and store it in s.  Returns CAV_OK,
 * CAV_EPARSE (missing value, not a number) or CAV_EINVAL (out of range),
 * with d naming w and k->id.  On error s is unchanged.
 */
static int set_value(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                     struct diag *d)
{
    /* a list's capacity: the values past its count are kept zero, so that
     * equal scenarios are equal byte for byte (and params.ini reloads so) */
    size_t cap = k->home == IN_PARAMS ? PARAMS_MAX_PASS : SWEEP_MAX_VALUES;
    if (text[0] == '\0' &&
        (k->type == KT_DLIST || k->type == KT_OBSLIST || k->type == KT_CTLLIST) &&
        (k->home == IN_PARAMS || (k->flags & OMIT_DEFAULT))) {
        if (k->type == KT_DLIST)
            memset(key_ptr(k, s), 0, cap * sizeof(double));
        else if (k->type == KT_CTLLIST)
            memset(key_ptr(k, s), 0, SWEEP_MAX_CONTROLLERS * SWEEP_CONTROLLER_NAME);
        else
            memset(key_ptr(k, s), 0, OBSERVER_COUNT * sizeof(int));
        *key_count(k, s) = 0; /* an empty table or channel list: the key's absence */
        return CAV_OK;
    }
    if (text[0] == '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value");

    switch (k->type) {
    case KT_DOUBLE: return set_double(k, s, text, w, d);
    case KT_INT: return set_int(k, s, text, w, d);
    case KT_U64: return set_u64(k, s, text, w, d);
    case KT_STRING: return set_string(k, s, text, w, d);
    case KT_CONTROLLER: return set_controller(k, s, text, w, d);
    case KT_OBSLIST: return set_observers(k, s, text, w, d);
    case KT_CTLLIST: return set_controllers(k, s, text, w, d);
    case KT_DLIST:
    case KT_CASES: return set_list(k, s, text, w, d);
    }
    return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "bad key type"); /* defensive */
}

/* Shortest %.*g (15 to 17 digits) that reads back as exactly v. */
static void format_double(double v, char *buf, size_t size)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

/* k's value in s as it is written in a file. */
static void format_value(const struct key_def *k, const struct scenario *s, char *buf, size_t size)
{
    const void *ptr = key_cptr(k, s);
    buf[0] = '\0';
    switch (k->type) {
    case KT_DOUBLE: format_double(*(const double *)ptr, buf, size); break;
    case KT_INT: snprintf(buf, size, "%d", *(const int *)ptr); break;
    case KT_U64: snprintf(buf, size, "%llu", (unsigned long long)*(const uint64_t *)ptr); break;
    case KT_STRING:
    case KT_CONTROLLER: snprintf(buf, size, "%s", (const char *)ptr); break;
    case KT_DLIST:
    case KT_CASES:
    case KT_OBSLIST:
    case KT_CTLLIST: {
        size_t n = 0;
        int count = key_ccount(k, s);
        for (int i = 0; i < count && n < size; i++) {
            char item[32];
            if (k->type == KT_DLIST)
                format_double(((const double *)ptr)[i], item, sizeof item);
            else if (k->type == KT_OBSLIST)
                snprintf(item, sizeof item, "%s",
                         observer_kind_name((enum observer_kind)((const int *)ptr)[i]));
            else if (k->type == KT_CTLLIST)
                snprintf(item, sizeof item, "%s", ((const char(*)[SWEEP_CONTROLLER_NAME])ptr)[i]);
            else
                snprintf(item, sizeof item, "%s",
                         control_case_name(((const enum control_case *)ptr)[i]));
            n += (size_t)snprintf(buf + n, size - n, "%s%s", i ? "," : "", item);
        }
        break;
    }
    }
}

/* ---- checking -------------------------------------------------------- */

/* Fill s with every key's default. */
static void scenario_defaults(struct scenario *s)
{
    memset(s, 0, sizeof *s);
    params_default(&s->p);
    for (int i = 0; i < N_KEYS; i++) {
        if (key_table[i].home == IN_PARAMS)
            continue;
        struct where w = {"(defaults)", 0};
        int rc = set_value(&key_table[i], s, key_table[i].def, w, NULL);
        assert(rc == CAV_OK); /* the table's defaults are valid */
        (void)rc;
    }
}

/* Where key i of s was set, as a diagnostic says it: "x.ini:3", "--set",
 * "default". */
static void where_text(const struct scenario *s, int i, char *buf, size_t size)
{
    long at = s->set_at[i];
    if (at == SCENARIO_SET_BY_OPTION)
        snprintf(buf, size, "--set");
    else if (at > 0)
        snprintf(buf, size, "%s:%ld", s->path, at);
    else
        snprintf(buf, size, "default");
}

/*
 * A failed consistency check on key `field` (also depending on the keys
 * of the comma-separated list `related`): the diagnostic names field and
 * where it and each related key were set, and points at the place of the
 * last of them set (--set if an override set one, else the file's line).
 */
static int check_failed(const struct scenario *s, int rc, const char *field, const char *related,
                        const char *reason, struct diag *d)
{
    int keys[8], n = 0;
    int i = key_find_id(field);
    if (i >= 0)
        keys[n++] = i;
    for (const char *p = related; *p && n < 8;) {
        char name[64];
        size_t len = strcspn(p, ",");
        snprintf(name, sizeof name, "%.*s", (int)(len < sizeof name ? len : sizeof name - 1), p);
        int j = key_find_id(name);
        if (j >= 0)
            keys[n++] = j;
        p += len;
        if (*p == ',')
            p++;
    }
    char where[512] = "";
    size_t used = 0;
    long line = 0;
    bool by_option = false;
    for (int k = 0; k < n && used < sizeof where; k++) {
        char w[300];
        where_text(s, keys[k], w, sizeof w);
        used += (size_t)snprintf(where + used, sizeof where - used, "%s%s: %s", k ? ", " : "",
                                 key_table[keys[k]].id, w);
        if (s->set_at[keys[k]] == SCENARIO_SET_BY_OPTION)
            by_option = true;
        else if (s->set_at[keys[k]] > line)
            line = s->set_at[keys[k]];
    }
    const char *file = by_option ? "--set" : s->path;
    return diag_set(d, rc, file, by_option ? 0 : line, field, "%s (set: %s)", reason, where);
}

static int variant_params(const struct scenario *s, const char *variant, struct params *out,
                          struct diag *d);

/*
 * Consistency of the whole scenario: params_check(), corridor_check() and
 * the grid's own relation.  A failure names the keys involved and where each was set
 * (s->set_at).
 */
static int scenario_check(struct scenario *s, struct diag *d)
{
    struct diag pd;
    diag_clear(&pd);
    int rc = params_check(&s->p, &pd);
    if (rc == CAV_OK)
        rc = corridor_check(&s->p, s->p.n_cells, &pd);
    if (rc != CAV_OK)
        return check_failed(s, rc, pd.field, params_check_related(pd.field), pd.reason, d);
    for (int i = 0; corridor_active(&s->p) && i < s->grid.n_observer; i++)
        if (s->grid.observer[i] != OBSERVER_PAPER)
            return check_failed(s, CAV_EINVAL, "sweep.observer", "",
                                "only the paper's observer models a corridor (its ramps and lanes)",
                                d);
    for (int i = 0; i < s->grid.n_controller; i++) {
        struct params vp;
        rc = variant_params(s, s->grid.controller[i], &vp, &pd);
        if (rc != CAV_OK)
            return check_failed(s, rc, "sweep.controller", "", pd.reason, d);
    }
    const struct sweep_grid *g = &s->grid;
    for (int i = 0; i < g->n_gap; i++) {
        struct params gp = s->p; /* each G of the grid must pass the CAV cap too */
        gp.gap_km = g->gap_km[i];
        if (params_check(&gp, &pd) != CAV_OK && strcmp(pd.field, "gap_km") == 0)
            return check_failed(s, CAV_EINVAL, "sweep.gap_km", "road_km,v_kmh,duration_h",
                                pd.reason, d);
    }
    double pp = 0, pa = 0;
    for (int i = 0; i < g->n_probe; i++)
        pp = fmax(pp, g->p_probe[i]);
    for (int i = 0; i < g->n_actuator; i++)
        pa = fmax(pa, g->p_actuator[i]);
    for (int i = 0; i < g->n_latency; i++)
        if (g->latency_steps[i] != floor(g->latency_steps[i])) {
            char reason[128];
            snprintf(reason, sizeof reason,
                     "sweep.latency_steps (%g) must be a whole number of steps",
                     g->latency_steps[i]);
            return check_failed(s, CAV_EINVAL, "sweep.latency_steps", "", reason, d);
        }
    if (pp + pa > 1.0 + 1e-9) {
        char reason[128];
        snprintf(reason, sizeof reason, "largest p_probe + largest p_actuator = %g + %g exceeds 1",
                 pp, pa);
        return check_failed(s, CAV_EINVAL, "sweep.p_probe", "sweep.p_actuator", reason, d);
    }
    return CAV_OK;
}

/* ---- loading ----------------------------------------------------------- */

struct load_ctx {
    struct scenario *s;
    const char *path;
    FILE *f;
    long line;         /* line of the text last handed to inih */
    bool continuation; /* that line is indented: inih continues the last key */
    int last_key;      /* key of the last key line, -1 if none */
    char list[4096];   /* a list key's text so far, over its continuation lines */
    int pending;       /* key whose list ends in a comma, checked when it ends; -1 */
    long pending_line; /* line of that comma */
    int rc;            /* first error, CAV_OK if none */
    struct diag err;
};

/* A section header line "[name]" must have nothing but a comment after it
 * (inih ignores the rest).  line is the text, without its line end. */
static bool section_line_ok(const char *line)
{
    while (*line == ' ' || *line == '\t')
        line++;
    if (*line != '[')
        return true;
    const char *close = strchr(line, ']');
    if (!close)
        return true; /* inih reports the missing ']' */
    for (const char *p = close + 1; *p; p++) {
        if (*p == ';' || *p == '#')
            return true;
        if (*p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
            return false;
    }
    return true;
}

/*
 * ini_reader: one line into str (at most num - 1 bytes with its '\n'),
 * counting lines.  A NUL byte or another control character (all but tab
 * and CR) is not text, a line that does not fit is too long, and a section
 * header with text after it is refused: each an error naming the line.
 */
static char *load_reader(char *str, int num, void *stream)
{
    struct load_ctx *c = stream;
    if (c->rc != CAV_OK)
        return NULL; /* stop at the first error */
    long line = c->line + 1;
    int n = 0, ch = EOF;
    while ((ch = getc(c->f)) != EOF) {
        if (ch == '\n') {
            str[n++] = '\n';
            break;
        }
        if (ch == '\0' || (ch < 0x20 && ch != '\t' && ch != '\r') || ch == 0x7f) {
            c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL,
                             ch == '\0' ? "a NUL byte: not a text file"
                                        : "control character 0x%02x: not a text file",
                             ch);
            return NULL;
        }
        if (n >= num - 2) {
            c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL,
                             "line longer than %d characters", num - 2);
            return NULL;
        }
        str[n++] = (char)ch;
    }
    if (n == 0)
        return NULL; /* end of file */
    str[n] = '\0';
    c->line = line;
    c->continuation = str[0] == ' ' || str[0] == '\t';
    if (!section_line_ok(str)) {
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL, "text after the section header");
        return NULL;
    }
    return str;
}

static bool is_list(const struct key_def *k)
{
    return k->type == KT_DLIST || k->type == KT_CASES || k->type == KT_OBSLIST ||
           k->type == KT_CTLLIST;
}

/* Key i's list text so far (c->list) checked and set; if it ends in a
 * comma ("paper," before an indented "jad"), only when the list ends. */
static int take_list(struct load_ctx *c, int i)
{
    size_t len = strlen(c->list);
    if (len > 0 && c->list[len - 1] == ',') {
        c->pending = i;
        c->pending_line = c->line;
        return CAV_OK;
    }
    c->pending = -1;
    struct where w = {c->path, c->line};
    return set_value(&key_table[i], c->s, c->list, w, &c->err);
}

/* The list left open by a comma, now that it has ended: checked as it is. */
static int end_pending_list(struct load_ctx *c)
{
    int i = c->pending;
    if (i < 0)
        return CAV_OK;
    c->pending = -1;
    struct where w = {c->path, c->pending_line};
    return set_value(&key_table[i], c->s, c->list, w, &c->err);
}

/* "unknown key" naming where it was found and where it belongs, if anywhere. */
static int unknown_key(struct load_ctx *c, const char *section, const char *name)
{
    bool section_known = false;
    const char *home = NULL;
    for (int j = 0; j < N_KEYS; j++) {
        if (strcmp(key_table[j].section, section) == 0)
            section_known = true;
        if (strcmp(key_table[j].key, name) == 0 && !home)
            home = key_table[j].section;
    }
    char where[96];
    if (section[0] == '\0')
        snprintf(where, sizeof where, "outside any section");
    else if (!section_known)
        snprintf(where, sizeof where, "in unknown section [%.60s]", section);
    else
        snprintf(where, sizeof where, "in [%.60s]", section);
    if (home)
        return diag_set(&c->err, CAV_EPARSE, c->path, c->line, name,
                        "unknown key %s (it belongs in [%s])", where, home);
    return diag_set(&c->err, CAV_EPARSE, c->path, c->line, name, "unknown key %s", where);
}

/* An indented line after key i: more values of a list, else an error. */
static int continue_key(struct load_ctx *c, int i, const char *value)
{
    const struct key_def *k = &key_table[i];
    if (!is_list(k) || c->last_key != i)
        return diag_set(&c->err, CAV_EPARSE, c->path, c->line, k->id,
                        "an indented line continues a list, and %s is not one (to set another "
                        "key, do not indent it)",
                        k->id);
    size_t used = strlen(c->list);
    if (used + 1 + strlen(value) >= sizeof c->list)
        return diag_set(&c->err, CAV_EINVAL, c->path, c->line, k->id, "list too long");
    bool comma = used == 0 || c->list[used - 1] == ',';
    snprintf(c->list + used, sizeof c->list - used, "%s%s", comma ? "" : ",", value);
    return take_list(c, i);
}

static int load_handler(void *user, const char *section, const char *name, const char *value)
{
    struct load_ctx *c = user;
    if (c->rc != CAV_OK)
        return 0;
    int i = key_find(section, name);
    if (i < 0) {
        c->rc = unknown_key(c, section, name);
        return 0;
    }
    if (c->continuation && c->s->set_at[i] != 0) {
        c->rc = continue_key(c, i, value);
        return c->rc == CAV_OK;
    }
    if ((c->rc = end_pending_list(c)) != CAV_OK)
        return 0;
    if (c->s->set_at[i] != 0) {
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, c->line, key_table[i].id,
                         "repeated key (first set on line %ld)", c->s->set_at[i]);
        return 0;
    }
    snprintf(c->list, sizeof c->list, "%s", value);
    if (is_list(&key_table[i]))
        c->rc = take_list(c, i);
    else
        c->rc = set_value(&key_table[i], c->s, value, (struct where){c->path, c->line}, &c->err);
    if (c->rc != CAV_OK)
        return 0;
    c->s->set_at[i] = c->line;
    c->last_key = i;
    return 1;
}

int scenario_load_stream(struct scenario *s, const char *path, FILE *f, struct diag *d)
{
    struct load_ctx *c = calloc(1, sizeof *c);
    struct scenario *tmp = malloc(sizeof *tmp);
    int rc = CAV_OK;
    if (!c || !tmp) {
        rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
        goto out;
    }
    scenario_defaults(tmp);
    snprintf(tmp->path, sizeof tmp->path, "%s", path);
    c->s = tmp;
    c->path = path;
    c->f = f;
    c->last_key = -1;
    c->pending = -1;
    int ret = ini_parse_stream(load_reader, c, load_handler, c);
    if (c->rc == CAV_OK)
        c->rc = end_pending_list(c); /* a list ending in a comma at the end of the file */
    if (ferror(f)) {
        rc = diag_set(d, CAV_EIO, path, 0, NULL, "read error");
        goto out;
    }
    if (ret > 0 && (c->rc == CAV_OK || ret < c->err.line)) {
        rc = diag_set(d, CAV_EPARSE, path, ret, NULL,
                      "syntax error: expected [section] or key = value");
        goto out;
    }
    if (c->rc != CAV_OK) {
        rc = c->rc;
        if (d)
            *d = c->err;
        goto out;
    }
    if ((rc = scenario_check(tmp, d)) == CAV_OK)
        *s = *tmp;
out:
    free(c);
    free(tmp);
    return rc;
}

/*
 * Read and check path into s (see scenario.h).  Keys absent from the file
 * keep their defaults; s->overrides is "".  On error s is unchanged.
 */
int scenario_load(struct scenario *s, const char *path, struct diag *d)
{
    int fd = safefile_open_read(path, d); /* a FIFO or a directory: refused, never waited on */
    if (fd < 0)
        return fd;
    FILE *f = fdopen(fd, "r");
    if (!f) {
        int e = errno;
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(e));
    }
    int rc = scenario_load_stream(s, path, f, d);
    fclose(f);
    return rc;
}

/*
 * Apply "key=value" to s without the consistency check.  key is a key's id
 * (bare, or sweep.gap_km/sweep.p_probe/sweep.p_actuator) or "section.key".
 * The override is appended to s->overrides; *key_index gets its key.
 * Diagnostics name "--set", line 0.  On error s is unchanged.
 */
static int apply_override(struct scenario *s, const char *key_value, int *key_index, struct diag *d)
{
    const char *file = "--set";
    const char *eq = strchr(key_value, '=');
    if (!eq)
        return diag_set(d, CAV_EPARSE, file, 0, NULL, "expected key=value, got '%s'", key_value);

    char key[128], value[1024];
    const char *kb = key_value, *ke = eq;
    while (kb < ke && isspace((unsigned char)*kb))
        kb++;
    while (ke > kb && isspace((unsigned char)ke[-1]))
        ke--;
    if ((size_t)(ke - kb) >= sizeof key)
        return diag_set(d, CAV_EPARSE, file, 0, NULL, "key too long");
    memcpy(key, kb, (size_t)(ke - kb));
    key[ke - kb] = '\0';
    const char *vb = eq + 1;
    while (isspace((unsigned char)*vb))
        vb++;
    if (strlen(vb) >= sizeof value)
        return diag_set(d, CAV_EINVAL, file, 0, key, "value too long");
    snprintf(value, sizeof value, "%s", vb);
    size_t vn = strlen(value);
    while (vn > 0 && isspace((unsigned char)value[vn - 1]))
        value[--vn] = '\0';

    int i = key_find_id(key);
    if (i < 0) {
        char *dot = strchr(key, '.');
        if (dot) {
            *dot = '\0';
            i = key_find(key, dot + 1);
            *dot = '.';
        }
    }
    if (i < 0)
        return diag_set(d, CAV_EPARSE, file, 0, key, "unknown key");

    struct scenario tmp = *s;
    struct where w = {file, 0};
    int rc = set_value(&key_table[i], &tmp, value, w, d);
    if (rc != CAV_OK)
        return rc;
    *key_index = i;
    tmp.set_at[i] = SCENARIO_SET_BY_OPTION;
    size_t used = strlen(tmp.overrides);
    int n = snprintf(tmp.overrides + used, sizeof tmp.overrides - used, "%s%s=%s", used ? ";" : "",
                     key, value);
    if (n < 0 || (size_t)n >= sizeof tmp.overrides - used)
        return diag_set(d, CAV_EINVAL, file, 0, key, "too many overrides (over %d characters)",
                        SCENARIO_OVERRIDES_MAX - 1);
    *s = tmp;
    return CAV_OK;
}

int scenario_override(struct scenario *s, const char *key_value, struct diag *d)
{
    return scenario_override_all(s, &key_value, 1, d);
}

int scenario_override_all(struct scenario *s, const char *const *key_values, int n, struct diag *d)
{
    struct scenario *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    *tmp = *s;
    int rc = CAV_OK;
    for (int k = 0; k < n && rc == CAV_OK; k++) {
        int i = -1;
        rc = apply_override(tmp, key_values[k], &i, d);
    }
    /* the whole set at once: the order of the overrides does not matter */
    if (rc == CAV_OK)
        rc = scenario_check(tmp, d);
    if (rc == CAV_OK)
        *s = *tmp;
    free(tmp);
    return rc;
}

/* The settings of a controller variant (controller.h) into tmp, each a
 * [control] key other than controller itself, checked as an override is. */
static int apply_variant(struct scenario *tmp, const char *variant, struct diag *d)
{
    char buf[SWEEP_CONTROLLER_NAME], name[SWEEP_CONTROLLER_NAME + 16];
    snprintf(buf, sizeof buf, "%s", variant);
    char *save = NULL;
    char *part = strtok_r(buf, "+", &save);
    snprintf(name, sizeof name, "controller=%s", part ? part : "");
    int i = -1;
    int rc = apply_override(tmp, name, &i, d);
    while (rc == CAV_OK && (part = strtok_r(NULL, "+", &save))) {
        size_t klen = strcspn(part, "=");
        int j = -1;
        for (int k = 0; k < N_KEYS && j < 0; k++)
            if (strlen(key_table[k].id) == klen && strncmp(key_table[k].id, part, klen) == 0)
                j = k;
        if (j < 0 || strcmp(key_table[j].section, "control") != 0 ||
            strcmp(key_table[j].id, "controller") == 0)
            return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                            "'%.*s' is not a key of [control] a variant may set", (int)klen, part);
        rc = apply_override(tmp, part, &i, d);
    }
    return rc;
}

/* s's parameters under controller variant `variant`, the whole set
 * checked; the failure's reason says which setting is wrong. */
static int variant_params(const struct scenario *s, const char *variant, struct params *out,
                          struct diag *d)
{
    struct scenario *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    *tmp = *s;
    tmp->grid.n_controller = 0; /* its check below does not come back here */
    struct diag vd;
    diag_clear(&vd);
    int rc = apply_variant(tmp, variant, &vd);
    if (rc == CAV_OK)
        rc = scenario_check(tmp, &vd);
    if (rc == CAV_OK)
        *out = tmp->p;
    else
        diag_set(d, rc, NULL, 0, NULL, "variant '%s': %s%s%s", variant, vd.field,
                 vd.field[0] ? ": " : "", vd.reason);
    free(tmp);
    return rc;
}

int scenario_controller_params(const struct scenario *s, const char *variant, struct params *out,
                               struct diag *d)
{
    struct diag vd;
    diag_clear(&vd);
    int rc = variant_params(s, variant, out, &vd);
    return rc == CAV_OK ? CAV_OK : diag_set(d, rc, NULL, 0, "sweep.controller", "%s", vd.reason);
}

/* ---- writing and fingerprint ------------------------------------------- */

/* Receives the lines of a resolved file; k is NULL for comments and
 * section headers, is_comment true for comments. */
typedef void (*emit_fn)(void *ctx, const struct key_def *k, bool is_comment, const char *line);

/* Whether k is an OMIT_DEFAULT key at its default value in s. */
static bool omitted(const struct key_def *k, const struct scenario *s,
                    const struct scenario *defaults)
{
    if (!(k->flags & OMIT_DEFAULT) || !defaults)
        return false;
    char a[1024], b[1024];
    format_value(k, s, a, sizeof a);
    format_value(k, defaults, b, sizeof b);
    return key_ccount_if_list(k, s) == key_ccount_if_list(k, defaults) && strcmp(a, b) == 0;
}

static void scenario_emit(const struct scenario *s, emit_fn emit, void *ctx)
{
    char line[1200], value[1024];
    struct scenario *defaults = malloc(sizeof *defaults);
    if (defaults) /* defensive: without it every key is written */
        scenario_defaults(defaults);
    emit(ctx, NULL, true, "; cavsim scenario: every parameter, resolved\n");
    /* comments of text from outside (a file name, --set values): escaped,
     * so that no control character or line break gets into the file */
    char text[1100];
    if (s->path[0]) {
        diag_escape(text, sizeof text, s->path);
        snprintf(line, sizeof line, "; read from: %s\n", text);
        emit(ctx, NULL, true, line);
    }
    if (s->overrides[0]) {
        diag_escape(text, sizeof text, s->overrides);
        snprintf(line, sizeof line, "; overrides: %s\n", text);
        emit(ctx, NULL, true, line);
    }
    const char *section = "";
    for (int i = 0; i < N_KEYS; i++) {
        const struct key_def *k = &key_table[i];
        if (omitted(k, s, defaults))
            continue; /* also its section's header, if no other key of it is written */
        if (strcmp(k->section, section) != 0) {
            section = k->section;
            snprintf(line, sizeof line, "\n[%s]\n", section);
            emit(ctx, NULL, false, line);
        }
        snprintf(line, sizeof line, "; %s\n", k->meaning);
        emit(ctx, NULL, true, line);
        if (k->type == KT_DLIST && key_ccount(k, s) == 0) {
            /* an empty list is the key's absence: a comment, so the file reloads */
            snprintf(line, sizeof line, "; %s = (empty)\n", k->key);
            emit(ctx, NULL, true, line);
            continue;
        }
        format_value(k, s, value, sizeof value);
        snprintf(line, sizeof line, "%s = %s\n", k->key, value);
        emit(ctx, k, false, line);
    }
    free(defaults);
}

struct write_ctx {
    FILE *f;
    bool failed;
};

/*
 * Lines of a written file stay well under inih's limit (INI_MAX_LINE, 200
 * bytes with the line end), so that the file always loads again: a longer
 * comment goes on as more comment lines, and a longer list as indented
 * continuation lines (inih's multi-line values), broken after a comma.
 */
#define WRITE_LINE_MAX 150

static void write_text(struct write_ctx *w, const char *text, size_t len)
{
    if (fwrite(text, 1, len, w->f) != len || fputc('\n', w->f) == EOF)
        w->failed = true;
}

static void write_emit(void *ctx, const struct key_def *k, bool is_comment, const char *line)
{
    struct write_ctx *w = ctx;
    size_t len = strcspn(line, "\n");
    if (len <= WRITE_LINE_MAX) {
        if (fputs(line, w->f) == EOF)
            w->failed = true;
        return;
    }
    if (is_comment || !k || !is_list(k)) { /* a comment: "; " and the rest in pieces */
        const char *p = line + (line[0] == ';' ? 1 : 0);
        size_t left = len - (size_t)(p - line);
        while (left > 0 && !w->failed) {
            size_t n = left < WRITE_LINE_MAX - 4 ? left : WRITE_LINE_MAX - 4;
            if (fputs(";", w->f) == EOF)
                w->failed = true;
            write_text(w, p, n);
            p += n;
            left -= n;
        }
        return;
    }
    /* "key = a,b,c" -> "key = a,b" and "    c": break after a comma */
    const char *p = line, *end = line + len;
    bool first = true;
    while (p < end && !w->failed) {
        size_t room = WRITE_LINE_MAX - (first ? 0 : 4);
        const char *stop = end;
        if ((size_t)(end - p) > room) {
            stop = p + room;
            while (stop > p && stop[-1] != ',')
                stop--;
            if (stop == p) /* defensive: no comma to break at (items are short) */
                stop = p + room;
        }
        size_t n = (size_t)(stop - p);
        if (n > 0 && p[n - 1] == ',' && stop < end)
            n--; /* the comma is implied by the continuation */
        if (!first && fputs("    ", w->f) == EOF)
            w->failed = true;
        write_text(w, p, n);
        p = stop;
        first = false;
    }
}

/* Write s as a complete INI file (see scenario.h); numbers are written with
 * the fewest digits (15 to 17) that read back to the same double. */
int scenario_write(const struct scenario *s, FILE *f)
{
    struct write_ctx w = {f, false};
    scenario_emit(s, write_emit, &w);
    if (fflush(f) != 0 || ferror(f))
        w.failed = true;
    return w.failed ? CAV_EIO : CAV_OK;
}

static void hash_emit(void *ctx, const struct key_def *k, bool is_comment, const char *line)
{
    unsigned long long *h = ctx;
    if (is_comment)
        return;
    if (k && ((strcmp(k->section, "run") == 0 &&
               (strcmp(k->key, "seed") == 0 || strcmp(k->key, "max_output_mb") == 0)) ||
              (strcmp(k->section, "sweep") == 0 && strcmp(k->key, "runs") == 0)))
        return;
    for (const unsigned char *p = (const unsigned char *)line; *p; p++) {
        *h ^= *p;
        *h *= 1099511628211ULL; /* FNV-1a 64 prime */
    }
}

/* FNV-1a 64 of the written file minus comments, seed and runs (see the
 * file comment). */
unsigned long long scenario_fingerprint(const struct scenario *s)
{
    unsigned long long h = 14695981039346656037ULL; /* FNV-1a 64 offset basis */
    scenario_emit(s, hash_emit, &h);
    return h;
}

/* The key table for `cavsim run --help`. */
void scenario_print_keys(FILE *f)
{
    fprintf(f, "Scenario keys (a missing key takes the default):\n\n");
    fprintf(f, "%-10s %-17s %-34s %-14s %s\n", "section", "key", "default", "range", "meaning");
    struct scenario *defaults = malloc(sizeof *defaults);
    if (!defaults)
        return; /* defensive: help text only */
    scenario_defaults(defaults);
    for (int i = 0; i < N_KEYS; i++) {
        const struct key_def *k = &key_table[i];
        char sec[32], r[64], v[256];
        snprintf(sec, sizeof sec, "[%s]", k->section);
        range_text(k, r, sizeof r);
        format_value(k, defaults, v, sizeof v);
        fprintf(f, "%-10s %-17s %-34s %-14s %s\n", sec, k->key, v, r, k->meaning);
    }
    free(defaults);
    fprintf(f,
            "\nAlso: sigma < p_jam; l/L and t_sim/T whole numbers; T*V <= L and T*W <= L (CFL);\n"
            "sigma_b < sigma; u_min_kmh <= v_kmh; q0_vehh < v_kmh*sigma;\n"
            "sigma < wave_detect_rho <= p_jam;\n"
            "waves_min <= waves_max; wave_start_max_h <= duration_h;\n"
            "sigma < wave_rho_c_min <= wave_rho_c_max <= p_jam;\n"
            "wave_spill_min_s <= wave_spill_max_s; p_probe + p_actuator <= 1.\n"
            "Lists are comma separated.  --set key=value overrides a key; a bare\n"
            "gap_km/p_probe/p_actuator is the [cavs] value, sweep.gap_km etc. the list.\n");
}

int scenario_check_trust(const struct scenario *s, struct diag *d)
{
    int i = key_find_id("max_output_mb");
    assert(i >= 0);
    if (s->set_at[i] > 0 && s->p.max_output_mb > PARAMS_MAX_OUTPUT_MB)
        return diag_set(d, CAV_EINVAL, s->path, s->set_at[i], "max_output_mb",
                        "a file may lower the output limit, not raise it above %g MB (type "
                        "--set max_output_mb=%g to allow %g MB)",
                        PARAMS_MAX_OUTPUT_MB, s->p.max_output_mb, s->p.max_output_mb);
    return CAV_OK;
}
