/*
 * cli_plant.h - the plant of a command line: --plant and the SUMO options,
 * and what a file may set of them (README, "Trust").
 *
 * A command collects its plant's options (cli_plant_option), takes in what
 * a params.ini's #@run lines say under what was typed
 * (plant_choice_take_record: a file may set only the options the option
 * table marks file_may_set, cli_options.h), and opens the factory of the
 * plant (plant_choose).  The SUMO factory starts nothing when made.
 */
#ifndef CAVSIM_CLI_PLANT_H
#define CAVSIM_CLI_PLANT_H

#include <stdbool.h>
#include <stdio.h>

#include "cli/cli_options.h"
#include "util/diag.h"
#include "experiment/experiment.h"
#include "core/params.h"
#include "plant/plant_sumo.h"
#include "io/run_output.h"

/*
 * The plant of a command: its name and, for SUMO, its options.  The SUMO
 * factory starts nothing when made; sweep workers open it after the fork,
 * so one SUMO runs per worker process.
 */
struct plant_choice {
    const char *name;      /* --plant (plant_registry.h); NULL: plant_resolve's rule */
    bool sumo_option_seen; /* a --sumo-* or --gui option was given */
    struct sumo_options sumo;
    struct plant_factory factory; /* plant_open's */
    bool factory_made;
    /* the SUMO options applied to sumo, in order (for params.ini); the
     * strings belong to argv or to a run_record that outlives pc */
    int n_opts;
    const char *opt_key[RUN_RECORD_OPTS_MAX];
    const char *opt_val[RUN_RECORD_OPTS_MAX];
};

void plant_choice_init(struct plant_choice *pc);

/* Open the factory of plant `name` (plant_registry.h; with pc's options if
 * it takes them); CAV_OK or CAV_EINVAL naming --plant.  Release with
 * plant_choice_release before the next plant_open. */
int plant_open(struct plant_choice *pc, const char *name, const struct plant_factory **pf,
               struct diag *d);

/* The plant the command line asks for (plant_resolve): --plant, else the
 * plant that takes options if one was given, else the default. */
int plant_choose(struct plant_choice *pc, const struct plant_factory **pf, struct diag *d);

void plant_choice_release(struct plant_choice *pc);

/* SUMO option o (a row of cli_options with o->sumo) typed with value
 * (NULL for a flag) into pc; CAV_OK or sumo_options_set's error. */
int cli_plant_option(struct plant_choice *pc, const struct cli_option *o, const char *value,
                     struct diag *d);

/* The #@run options of a file that were not applied: indices into rec. */
struct refused {
    int n;
    int i[RUN_RECORD_OPTS_MAX];
};

/*
 * Take what rec (the #@run lines of a params.ini) says of the plant into
 * pc, under what the command line gave: the recorded plant unless --plant
 * or a SUMO option was typed, and, when the plant is the recorded SUMO,
 * the recorded SUMO options first and the typed ones over them.  A
 * recorded option a file may not set (cli_file_may_set) is never applied:
 * the command line's own value stands in for it, or, if none was typed,
 * it goes into *rf.
 */
int plant_choice_take_record(struct plant_choice *pc, const struct run_record *rec,
                             struct refused *rf, struct diag *d);

/*
 * The refusal of a file's options (rf, from path): one line per option
 * naming the file, its line and the option, then the command line that
 * redoes the run with them typed (prog, then argv[0..argc) as typed).
 * Returns the exit status 2.
 */
int refuse_file_options(const char *prog, int argc, char **argv, const char *path,
                        const struct run_record *rec, const struct refused *rf);

/* SUMO's own outputs of a run-like command go under DIR/sumo. */
int plant_choice_output_root(struct plant_choice *pc, const char *dir, struct diag *d);

/* The record of a run of case cc on plant pf_name with pc's SUMO options. */
void run_record_make(struct run_record *rec, enum control_case cc, const char *pf_name,
                     const struct plant_choice *pc);

#endif
