/*
 * scenario_keys.c - the scenario file's keys: the table of every key and
 * its lookups by name (scenario_keys.h lists the other files of the reader).
 *
 * The scenario file: INI text <-> struct params + sweep grid.
 *
 * One table, skey_table[], describes every key a scenario may hold:
 * its section, its name, its type, where it lives (struct params or struct
 * sweep_grid), its default as it would be written in a file, its range and
 * a one-line meaning.  That table drives the whole reader: the defaults a
 * missing key takes, parsing and range checks (scenario_load and
 * scenario_override go through the same skey_set_value()), writing a resolved
 * file that reads back to identical bits (scenario_write), the fingerprint,
 * and the key list of `cavsim run --help` (scenario_print_keys).
 *
 * Files are parsed with libinih, line by line (scenario_load.c).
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
 * sumo_drivers, observer, controller) or of plain characters (name, which
 * no path is made of): none starts a program, names a path or a host.
 * (sumo_drivers picks one of cavsim's own vehicle-type files by name; the
 * path comes from the network's directory.)  The one key
 * that could hurt the reader is max_output_mb, which bounds what a run
 * writes: a file may lower it but not raise it above the default
 * (scenario_check_trust).
 */
#include "io/scenario_keys.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "control/controller.h"

#define P_(field) IN_PARAMS, offsetof(struct params, field), 0
#define PL_(field, count) IN_PARAMS, offsetof(struct params, field), offsetof(struct params, count)
#define G_(field, count)                                                                           \
    IN_GRID, offsetof(struct sweep_grid, field), offsetof(struct sweep_grid, count)
#define INF INFINITY
/* Where the keys of controller NAME (its key table, controller.h) go in a
 * written file and in --keys: the built-in ones where they were before
 * they were the controllers' own, so params.ini stays byte-identical;
 * NULL: every controller no marker names, at the end. */
#define CONTROLLER_KEYS(name)                                                                      \
    {                                                                                              \
        name, NULL, NULL, KT_CKEYS, IN_PARAMS, 0, 0, NULL, 0, 0, 0, NULL                           \
    }

static const struct key_def skey_table[] = {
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
    CONTROLLER_KEYS("jad"),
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
    CONTROLLER_KEYS("followerstopper"),
    CONTROLLER_KEYS("pi_sat"),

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

    /* the SUMO plant's waves and drivers (docs/SUMO.md, "field.ini"); the CTM ignores them */
    {"sumo", "sumo_gate", "sumo_gate", KT_INT, P_(sumo_gate), NULL, 0, 1, OMIT_DEFAULT,
     "1: each drawn wave closes SUMO's gate for its spill-back; 0: no gate (waves of its own)"},
    {"sumo", "sumo_drivers", "sumo_drivers", KT_STRING, P_(sumo_drivers), NULL, 1, 15, OMIT_DEFAULT,
     "SUMO's vehicle types: paper (vtypes.add.xml) or field (vtypes_field.add.xml)"},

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
    CONTROLLER_KEYS("vsl"),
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
    /* every other registered controller's keys (a plug-in's), in the registry's order */
    CONTROLLER_KEYS(NULL),
};

#define N_CORE ((int)(sizeof skey_table / sizeof skey_table[0]))
_Static_assert(sizeof skey_table / sizeof skey_table[0] + CONTROLLER_KEYS_MAX <= SCENARIO_KEYS_MAX,
               "struct scenario's set_at[] holds every key, the controllers' too");

/* ---- every key: the table's and the controllers' ----------------------- */

int skey_total(void)
{
    return N_CORE + controller_key_total();
}

const struct key_def *skey_get(int i, struct key_def *buf)
{
    if (i >= 0 && i < N_CORE)
        return skey_table[i].type == KT_CKEYS ? NULL : &skey_table[i];
    const struct controller_ops *ops;
    int k;
    size_t off;
    if (!controller_key_at(i - N_CORE, &ops, &k, &off))
        return NULL;
    const struct controller_key *ck = &ops->keys[k];
    unsigned flags = OMIT_DEFAULT; /* a controller's key is written only when set */
    if (ck->flags & CONTROLLER_KEY_MIN_OPEN)
        flags |= MIN_OPEN;
    if (ck->flags & CONTROLLER_KEY_MAX_OPEN)
        flags |= MAX_OPEN;
    *buf = (struct key_def){ops->name,
                            ck->key,
                            controller_key_id(ck),
                            ck->type == CONTROLLER_KEY_INT ? KT_INT : KT_DOUBLE,
                            IN_PARAMS,
                            off,
                            0,
                            NULL,
                            ck->min,
                            ck->max,
                            flags,
                            ck->help};
    return buf;
}

/* Whether a marker of the table names ops. */
static bool placed_by_marker(const struct controller_ops *ops)
{
    for (int i = 0; i < N_CORE; i++)
        if (skey_table[i].type == KT_CKEYS && skey_table[i].section &&
            strcmp(skey_table[i].section, ops->name) == 0)
            return true;
    return false;
}

/* The keys of controller ops, in its table's order, appended to order[n..]. */
static int add_controller_keys(const struct controller_ops *ops, int *order, int n, int max)
{
    int first = controller_key_first(ops);
    for (int k = 0; first >= 0 && k < ops->n_keys && n < max; k++)
        order[n++] = N_CORE + first + k;
    return n;
}

int skey_file_order(int *order, int max)
{
    int n = 0;
    for (int i = 0; i < N_CORE && n < max; i++) {
        const struct key_def *k = &skey_table[i];
        if (k->type != KT_CKEYS) {
            order[n++] = i;
        } else if (k->section) {
            const struct controller_ops *ops = controller_find(k->section);
            if (ops)
                n = add_controller_keys(ops, order, n, max);
        } else {
            for (int c = 0; c < controller_count(); c++)
                if (!placed_by_marker(controller_at(c)))
                    n = add_controller_keys(controller_at(c), order, n, max);
        }
    }
    return n;
}

int skey_find(const char *section, const char *key)
{
    struct key_def b;
    for (int i = 0, n_all = skey_total(); i < n_all; i++) {
        const struct key_def *k = skey_get(i, &b);
        if (k && strcmp(k->section, section) == 0 && strcmp(k->key, key) == 0)
            return i;
    }
    return -1;
}

int skey_find_id(const char *id)
{
    struct key_def b;
    for (int i = 0, n_all = skey_total(); i < n_all; i++) {
        const struct key_def *k = skey_get(i, &b);
        if (k && strcmp(k->id, id) == 0)
            return i;
    }
    return -1;
}

bool skey_is_core_id(const char *id)
{
    for (int i = 0; i < N_CORE; i++)
        if (skey_table[i].type != KT_CKEYS && strcmp(skey_table[i].id, id) == 0)
            return true;
    return false;
}

/* Describe k's range in buf: "> 0", "[0, 1)", ">= 0", "any". */
void skey_range_text(const struct key_def *k, char *buf, size_t size)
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

bool skey_is_list(const struct key_def *k)
{
    return k->type == KT_DLIST || k->type == KT_CASES || k->type == KT_OBSLIST ||
           k->type == KT_CTLLIST;
}

bool scenario_key_taken(const char *id)
{
    return skey_is_core_id(id);
}
