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
 */
#ifndef CAVSIM_PLANT_SUMO_H
#define CAVSIM_PLANT_SUMO_H

#include <stdbool.h>

#include "diag.h"
#include "draw.h"
#include "experiment.h"
#include "params.h"
#include "plant.h"

/* The options of every SUMO that cavsim starts (runs and calibration):
 * a quiet console, no teleporting of jammed vehicles, insertion that keeps
 * up with high flows, no XML validation, collisions only warned. */
#define PLANT_SUMO_COMMON_ARGS                                                                     \
    "--no-step-log", "--duration-log.disable", "--no-warnings", "--time-to-teleport", "-1",        \
        "--extrapolate-departpos", "--xml-validation", "never", "--xml-validation.net", "never",   \
        "--collision.action", "warn"

#define SUMO_PATH_MAX 512
#define SUMO_ARGS_MAX 1024

enum sumo_backend { SUMO_BACKEND_LIBSUMO = 0, SUMO_BACKEND_TRACI = 1 };

/*
 * SUMO's own outputs of a run (--sumo-output LIST), written into
 * output_root/<run label>/ (docs/SUMO.md, "SUMO's own outputs"):
 *   fcd        fcd.xml: every vehicle's position, speed, lane, every T
 *   tripinfo   tripinfo.xml: one line per vehicle (depart, arrival, waiting
 *              time, time loss) with its fuel and emissions; vehicles still
 *              on the road at the end too
 *   emissions  emissions.xml: every vehicle's fuel and emissions, every T
 *   edgedata   edgedata.xml (traffic) and edgedata_emissions.xml (totals of
 *              fuel and emissions) per edge and minute
 *   summary    summary.xml: vehicles loaded, running, waiting, every step
 */
enum {
    SUMO_OUT_FCD = 1u << 0,
    SUMO_OUT_TRIPINFO = 1u << 1,
    SUMO_OUT_EMISSIONS = 1u << 2,
    SUMO_OUT_EDGEDATA = 1u << 3,
    SUMO_OUT_SUMMARY = 1u << 4,
};
#define SUMO_OUTPUT_NAMES "fcd, tripinfo, emissions, edgedata, summary"
#define SUMO_SHOTS_EVERY_S 60.0 /* default frame interval of --screenshots */

struct sumo_options {
    enum sumo_backend backend;
    char net_path[SUMO_PATH_MAX];    /* default "build/sumo/freeway.net.xml" (from CWD) */
    char vtypes_path[SUMO_PATH_MAX]; /* "" = vtypes.add.xml beside the network */
    char binary[SUMO_PATH_MAX];      /* traci: "" = "sumo", or "sumo-gui" with gui */
    char connect_host[128];          /* traci: "" = start SUMO; else connect to it */
    int connect_port;                /* traci: port of a running SUMO (--remote-port) */
    bool gui;                        /* traci: start sumo-gui (-S -Q) instead of sumo */
    double step_length_s;            /* SUMO step, s; T must be a multiple of it */
    char depart_speed[16];           /* departSpeed of arrivals: "max", "avg", "desired" */
    char extra_args[SUMO_ARGS_MAX];  /* further SUMO options, separated by blanks */
    double gate_min_speed_ms;        /* lowest speed limit of the gate during a wave */
    double gate_speed_ms;            /* > 0: this gate speed for every wave instead of
                                        the one that passes W (P - rho_c) */
    bool net_given;                  /* net_path from --sumo-net: used as it is; else the
                                        network follows road_km (sumo_net.h) */
    unsigned outputs;                /* SUMO's own files per run: SUMO_OUT_* bits */
    char output_root[SUMO_PATH_MAX]; /* they go to output_root/<run label>/ */
    char shots_root[SUMO_PATH_MAX];  /* --screenshots: sumo-gui frames into
                                        shots_root/<run label>/, "" none */
    double shots_every_s;            /* plant seconds between two frames */
    bool skip_read;                  /* benchmark only: step without reading or binning */
    int read_method;                 /* benchmark only: enum sumo_shim_read_method, 0 = the
                                        backend's cheapest */
};

/* The defaults: libsumo, build/sumo/freeway.net.xml, step 0.6 s,
 * departSpeed "avg", gate closed at 0.01 m/s during a wave. */
void sumo_options_default(struct sumo_options *o);

/*
 * Set one option from the command line: key is one of "sumo-backend"
 * (libsumo|traci), "sumo-net", "sumo-vtypes", "sumo-binary", "sumo-connect"
 * (HOST:PORT, implies traci), "gui" (value NULL, "1" or "0"; implies
 * traci), "sumo-step" (s), "sumo-depart-speed", "sumo-args", "sumo-gate-speed"
 * (m/s, 0 = from rho_c), "sumo-output" (a comma-separated list of
 * SUMO_OUTPUT_NAMES; output_root is the caller's to set), "screenshots"
 * (DIR[:EVERY_S], implies gui).  Returns CAV_OK, or CAV_EINVAL with
 * d->field = key.
 */
int sumo_options_set(struct sumo_options *o, const char *key, const char *value, struct diag *d);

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

/* The view of sumo-gui (--gui): settings file beside the network. */
#define SUMO_GUI_SETTINGS "gui.view.xml"
#define SUMO_GUI_WIDTH 1600 /* window and screenshot size, pixels */
#define SUMO_GUI_HEIGHT 200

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
};
int plant_sumo_counts(void *impl, struct plant_sumo_counts *c, struct diag *d);

/* SUMO process id of the traci backend (0 for libsumo), for tests. */
long plant_sumo_server_pid(const struct plant_factory *pf);

#endif
