/*
 * sumo_args.h - what SUMO is given for one run: the files (the network for
 * the road, the vehicle types, the directories of SUMO's own outputs and of
 * sumo-gui's frames) and its argument vector.
 *
 * The plant calls sumo_run_files() before anything starts (a missing file
 * is a clear CAV_EIO naming it, not SUMO's message), then sumo_args_build()
 * for the Simulation.start/load of the run.  Both fill caller-owned structs;
 * the argument vector points into its struct and into the options.
 */
#ifndef CAVSIM_SUMO_ARGS_H
#define CAVSIM_SUMO_ARGS_H

#include "util/diag.h"
#include "core/draw.h"
#include "core/params.h"
#include "plant/sumo_options.h"

/* The options of every SUMO that cavsim starts (runs and calibration):
 * a quiet console, no teleporting of jammed vehicles, insertion that keeps
 * up with high flows, no XML validation, collisions only warned. */
#define PLANT_SUMO_COMMON_ARGS                                                                     \
    "--no-step-log", "--duration-log.disable", "--no-warnings", "--time-to-teleport", "-1",        \
        "--extrapolate-departpos", "--xml-validation", "never", "--xml-validation.net", "never",   \
        "--collision.action", "warn"

/* The view of sumo-gui (--gui): settings file beside the network. */
#define SUMO_GUI_SETTINGS "gui.view.xml"
#define SUMO_GUI_WIDTH 1600 /* window and screenshot size, pixels */
#define SUMO_GUI_HEIGHT 200

#define SUMO_ARGV_MAX 160 /* options of one run, --sumo-args included */

/* The files of one run. */
struct sumo_run_files {
    char net[SUMO_PATH_MAX];       /* the network: --sumo-net, or the one for road_km */
    char vtypes[SUMO_PATH_MAX];    /* the vehicle types (sumo_options_vtypes)        */
    char out_dir[SUMO_PATH_MAX];   /* output_root/<label> (made), "" no --sumo-output */
    char shots_dir[SUMO_PATH_MAX]; /* shots_root/<label> (made), "" no --screenshots  */
};

/*
 * Find the files of a run on a road of road_km with the vehicle types of
 * drivers (params sumo_drivers; sumo_options_vtypes) under o, label naming
 * the run's own directories ("" = "run"): checks that the network and the
 * vehicle types can be read (CAV_EIO naming the path), builds the network
 * for the road length when it is not there (sumo_net.h), and makes the
 * output directories.  CAV_OK, CAV_EIO, CAV_EINVAL or the network's error.
 */
int sumo_run_files(const struct sumo_options *o, double road_km, const char *drivers,
                   const char *label, struct sumo_run_files *f, struct diag *d);

/* SUMO's options for one run; argv points into the struct and the options. */
struct sumo_args {
    char step[32], seed[32], period[32], begin[32];
    char additional[2 * SUMO_PATH_MAX + 2];
    char files[SUMO_N_OUTPUTS + 2][SUMO_PATH_MAX + 32];
    char gui_settings[SUMO_PATH_MAX + 32];
    char window[32];
    char extra[SUMO_ARGS_MAX];
    const char *argv[SUMO_ARGV_MAX];
    int argc;
};

/*
 * The options of the run of (p, dr) on the files f: network, step, seed
 * (from the draw's), the common options, the vehicle types, SUMO's own
 * outputs into f->out_dir (edgedata.add.xml is written there), sumo-gui's
 * view, then o->extra_args split at blanks.  Without the program name and
 * --remote-port.  CAV_OK, CAV_EIO (edgedata.add.xml) or CAV_EINVAL (too
 * many --sumo-args, field "sumo-args").
 */
int sumo_args_build(struct sumo_args *a, const struct sumo_options *o, const struct params *p,
                    const struct draw *dr, const struct sumo_run_files *f, struct diag *d);

#endif
