/*
 * sumo_options.h - the options of the SUMO plant (command line, params.ini):
 * which SUMO, which network and vehicle types, its step, the extra options
 * handed to it, and which of its own files a run writes.
 *
 * Plain data with its defaults and a setter that validates one key at a
 * time; nothing here starts SUMO or touches a file.
 */
#ifndef CAVSIM_SUMO_OPTIONS_H
#define CAVSIM_SUMO_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>

#include "util/diag.h"
#include "plant/sumo_backend.h"

#define SUMO_PATH_MAX 512
#define SUMO_ARGS_MAX 1024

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
#define SUMO_N_OUTPUTS 5        /* the SUMO_OUT_* bits */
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
 * (libsumo|traci), "sumo-net", "sumo-net-dir" (DIR: the default network is
 * DIR/freeway.net.xml, its variants for other roads built beside it, as
 * without it under build/sumo/; ignored after "sumo-net"), "sumo-vtypes",
 * "sumo-binary", "sumo-connect" (HOST:PORT, implies traci), "gui" (value
 * NULL, "1" or "0"; implies traci), "sumo-step" (s), "sumo-depart-speed",
 * "sumo-args", "sumo-gate-speed" (m/s, 0 = from rho_c), "sumo-output" (a
 * comma-separated list of SUMO_OUTPUT_NAMES; output_root is the caller's
 * to set), "screenshots" (DIR[:EVERY_S], implies gui).  Returns CAV_OK, or
 * CAV_EINVAL with d->field = key.
 */
int sumo_options_set(struct sumo_options *o, const char *key, const char *value, struct diag *d);

/* The vehicle-type file of o for the scenario's drivers (params
 * sumo_drivers: "paper", "field"; NULL: "paper"): o->vtypes_path when
 * given, else vtypes.add.xml (paper) or vtypes_<drivers>.add.xml beside
 * the network; into out (size bytes, truncated if longer). */
void sumo_options_vtypes(const struct sumo_options *o, const char *drivers, char *out, size_t size);

#endif
