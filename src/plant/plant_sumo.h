/*
 * plant_sumo.h - the SUMO plant: microscopic traffic (SUMO, via the shim)
 * as "the real road" behind plant.h.
 *
 * A run's draw is replayed in SUMO on the network of sumo_net/ (docs/SUMO.md):
 *   - t = 0: vehicles on `main` per cell as draw.rho0 (both lanes), the
 *     draw's initial CAVs at their y0;
 *   - humans arrive at x = 0 as a Poisson process of rate q_in(t) - V/G
 *     (the CAVs are the rest of the demand), CAVs at draw.cav[].time_s with
 *     their drawn types; SUMO ids "h<k>", "i<k>" (initial), "cav<id>";
 *   - wave k closes the `gate` edge right after x = l (speed limit
 *     0.01 m/s) from start_s for spill_s seconds, so a standing jam forms
 *     at x = l and grows upstream as in the CTM; its vehicles stop, and
 *     SUMO's startupDelay gives the capacity drop that keeps the jam
 *     travelling upstream (docs/SUMO.md); optionally the gate passes
 *     W(P - rho_c) instead (gate_speed_ms = 0);
 *   - every T: SUMO advances T / step_length steps, the vehicles on `main`
 *     are binned into the cells (veh/km over both lanes), the CAVs listed;
 *   - commands: u < V sets the actuator's speed (Vehicle.setSpeed, speed
 *     mode 31 kept, lane changes off: mode 512); u >= V releases it
 *     (setSpeed -1, lane-change mode 1621); sensing changes its colour.
 *
 * One SUMO per process: the factory keeps one SUMO (the "session") and
 * reloads it (Simulation.load) for every run; plants opened from one
 * factory must be used one after the other.  A SUMO that fails to start or
 * dies is CAV_EPLANT with SUMO's own message; a network or vehicle-type
 * file that cannot be read is CAV_EIO naming the path.
 *
 * The options (struct sumo_options, sumo_options_set) are in
 * sumo_options.h, a run's files and SUMO's arguments in sumo_args.h, the
 * humans' arrivals and the vehicles of t = 0 in draw.h; this header
 * includes the first two, so a caller of the plant needs only it.
 */
#ifndef CAVSIM_PLANT_SUMO_H
#define CAVSIM_PLANT_SUMO_H

#include <stdbool.h>

#include "util/diag.h"
#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"
#include "plant/sumo_args.h"
#include "plant/sumo_options.h"

/*
 * A factory whose open() replays (p, dr) in SUMO.  The factory owns one
 * SUMO, started on the first open() and reloaded for each later one; the
 * caller releases it with plant_sumo_factory_release() (closes SUMO).
 * Returns CAV_OK, CAV_ENOMEM or CAV_EINVAL (bad options).  Nothing is
 * started here.
 */
int plant_sumo_factory_init(struct plant_factory *pf, const struct sumo_options *opt,
                            struct diag *d);
void plant_sumo_factory_release(struct plant_factory *pf);

/* Wall-clock figures of one plant-only run (no estimation or control). */
struct sumo_timing {
    double open_s;    /* start/load SUMO and place the initial vehicles   */
    double run_s;     /* all steps: insertion, SUMO stepping, reading, binning */
    int steps;        /* plant steps of T                                 */
    double veh_in;    /* vehicles that entered main                        */
    double tts_veh_h; /* the plant's TTS                                   */
};

/*
 * Time the SUMO plant alone on (p, dr): open it from pf (a SUMO factory),
 * observe + advance for every step with no command, destroy it.  With
 * opt->skip_read set in the factory's options the reading and binning are
 * skipped (plain stepping).  Returns the plant's error, if any.
 */
int plant_sumo_time_run(const struct plant_factory *pf, const struct params *p,
                        const struct draw *dr, struct sumo_timing *out, struct diag *d);

/*
 * Checks for tests and the calibration: SUMO's own counts at the current
 * time of an open SUMO plant (impl of a plant from this factory).
 */
struct plant_sumo_counts {
    int added;   /* vehicles given to SUMO so far (initial + arrivals) */
    int on_main; /* on `main` (from the last read)                    */
    int on_rest; /* on gate + exit                                    */
    int arrived; /* left the network                                   */
    int pending; /* due but not inserted yet (Simulation.getPendingVehicles) */
    int not_due; /* added with a depart time still in the future       */
    /* a corridor's ramps (docs/CORRIDOR.md; 0 on the paper's road); on_main
     * counts every piece of its main line */
    int on_ramps;    /* on the on-ramp edges                              */
    int on_offramps; /* on the off-ramp edges                             */
    int ramp_due;    /* on-ramp vehicles due by now                       */
    int ramp_merged; /* on-ramp vehicles that joined the main line        */
    int off_left;    /* vehicles that left the main line at an off-ramp   */
};
int plant_sumo_counts(void *impl, struct plant_sumo_counts *c, struct diag *d);

/*
 * Whether a run of p whose controller shows speed-limit signs (signs:
 * controller_ops.signs; the run asks plant_needs.signs) can run on the
 * SUMO plant: the network with one edge per sign (sumo_net.h) is built
 * for the paper's road only, so a corridor is refused (CAV_EINVAL, field
 * "controller").  The plant's open checks it; a front end checks it
 * before it makes any file.
 */
int plant_sumo_check_signs(const struct params *p, bool signs, struct diag *d);

/* SUMO process id of the traci backend (0 for libsumo), for tests. */
long plant_sumo_server_pid(const struct plant_factory *pf);

#endif
