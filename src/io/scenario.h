/*
 * scenario.h - reading a scenario file (INI, via libinih) into params and
 * a sweep grid, with every value validated.
 *
 * A scenario file has sections [scenario] [road] [fd] [control] [demand]
 * [waves] [cavs] [run] [sweep]; each key belongs to exactly one section
 * (see scenario_print_keys()).  Unknown keys, keys in the wrong section,
 * repeated keys, values that do not parse, and out-of-range or inconsistent
 * values are all errors with "file:line: key: reason".  A missing key takes
 * the paper's default and is listed by scenario_print_keys().
 * Overrides "key=value" (--set, --seed, --G, --pp) go through the same
 * checks; an override's diagnostic names "--set" as the file.
 */
#ifndef CAVSIM_SCENARIO_H
#define CAVSIM_SCENARIO_H

#include <stdbool.h>
#include <stdio.h>

#include "util/diag.h"
#include "core/params.h"
#include "control/controller.h"

#define SWEEP_MAX_VALUES 32
#define SWEEP_MAX_CONTROLLERS 8
#define SWEEP_CONTROLLER_NAME CONTROLLER_VARIANT_MAX
#define SCENARIO_OVERRIDES_MAX 1024
#define SCENARIO_KEYS_MAX 224
#define SCENARIO_SET_BY_OPTION (-1L) /* set_at[] of a key an override set */

/* The [sweep] grid: every combination of gap x p_probe x p_actuator (x the
 * channel lists noise x p_loss x latency_steps x observer, and the
 * controllers, where given),
 * each with `runs` random draws, each draw under every listed case. */
struct sweep_grid {
    int n_gap;
    double gap_km[SWEEP_MAX_VALUES];
    int n_probe;
    double p_probe[SWEEP_MAX_VALUES];
    int n_actuator;
    double p_actuator[SWEEP_MAX_VALUES];
    int n_cases;
    enum control_case cases[CASE_COUNT]; /* CASE_NONE always first */
    int runs;                            /* draws per combination    */
    /* the sensing channel and estimator (empty: the scenario's single
       value, and no channel columns in the sweep rows) */
    int n_noise;
    double noise[SWEEP_MAX_VALUES];
    int n_loss;
    double p_loss[SWEEP_MAX_VALUES];
    int n_latency;
    double latency_steps[SWEEP_MAX_VALUES]; /* whole numbers */
    int n_observer;
    int observer[OBSERVER_COUNT]; /* enum observer_kind */
    /* the controllers (empty: the scenario's one, and no controller column) */
    int n_controller;
    /* controller variants (controller_find_variant: "paper", "paper+reserve_below=2") */
    char controller[SWEEP_MAX_CONTROLLERS][SWEEP_CONTROLLER_NAME];
};

struct scenario {
    char path[256];  /* file it was read from          */
    struct params p; /* checked (params_check passed)  */
    struct sweep_grid grid;
    /* "key=value;key=value" of every override applied, in order, for
     * summary.csv; "" if none. */
    char overrides[SCENARIO_OVERRIDES_MAX];
    /* where each key (in the order of scenario_print_keys) was set: its
     * line in path, SCENARIO_SET_BY_OPTION, or 0 (the default) */
    long set_at[SCENARIO_KEYS_MAX];
};

/*
 * Read and check path.  Returns CAV_OK, CAV_EIO (cannot open), CAV_EPARSE
 * (syntax, unknown key, bad number) or CAV_EINVAL (range/consistency), with
 * d filled.  A failed consistency check names the line of the key involved.
 */
int scenario_load(struct scenario *s, const char *path, struct diag *d);

/* The same on an open stream (not closed here); path names it. */
int scenario_load_stream(struct scenario *s, const char *path, FILE *f, struct diag *d);

/*
 * Apply one "key=value" override (key as in the file, without section, e.g.
 * "sigma=130" or "gap_km=1.5"), then re-check everything.  Returns as
 * scenario_load; on error s is unchanged.
 */
int scenario_override(struct scenario *s, const char *key_value, struct diag *d);

/*
 * Apply n overrides in order, then check the whole parameter set once, so
 * that their order does not matter (--set duration_h=0.2 --set
 * wave_start_max_h=0.1 is fine either way).  A value that does not parse
 * or is out of its own range is refused naming --set and its key; a
 * failed consistency check names the key involved, and --set when an
 * override set it, the scenario file otherwise.  On error s is unchanged.
 */
int scenario_override_all(struct scenario *s, const char *const *key_values, int n, struct diag *d);

/*
 * s's parameters under a controller variant of its sweep (scenario.h,
 * sweep.controller): the variant's controller, and its settings applied as
 * overrides, each a [control] key (case none commands no one, so they never
 * change an uncontrolled run).  CAV_OK, or the reason naming
 * sweep.controller and the setting.
 */
int scenario_controller_params(const struct scenario *s, const char *variant, struct params *out,
                               struct diag *d);

/*
 * Make controller variant `variant` ("jad", "paper+reserve_below=2",
 * "followerstopper+fs_u_ms=5": what sweep.controller accepts) s's
 * controller, its settings applied as overrides (recorded in s->overrides)
 * and the whole scenario checked.  CAV_OK, or the reason naming
 * "controller"; on error s is unchanged.
 */
int scenario_apply_variant(struct scenario *s, const char *variant, struct diag *d);

/* Write every resolved parameter as an INI file that scenario_load reads
 * back to the same values (for DIR/params.ini).  Returns CAV_OK/CAV_EIO. */
int scenario_write(const struct scenario *s, FILE *f);

/* A stable 64-bit fingerprint (FNV-1a) of the resolved parameters and grid:
 * the scenario_write text without comments, the [run] seed line and the
 * [sweep] runs line, so that a resumed sweep may add runs but not change
 * the model or the grid.  Sweep resume refuses a file whose fingerprint
 * (or base seed, checked separately) differs. */
unsigned long long scenario_fingerprint(const struct scenario *s);

/*
 * What a file may not decide (README, "Trust"): a max_output_mb above
 * PARAMS_MAX_OUTPUT_MB set by a line of s's file (not by an override).
 * CAV_OK, or CAV_EINVAL naming the file, line and key.  Call it after the
 * overrides are applied.
 */
int scenario_check_trust(const struct scenario *s, struct diag *d);

/*
 * The value of numeric key `key` of s's parameters (not [sweep]'s): its id
 * as --set names it ("sigma", "gap_km", "fs_u_ms", a plug-in's), or
 * "section.key"; an int or the seed as a double.  CAV_OK, or CAV_EINVAL
 * for an unknown key, a list or a name.  Read from the key table: no text.
 */
int scenario_param(const struct scenario *s, const char *key, double *value);

/* Whether id is one of the scenario's own keys (not a controller's): a
 * controller registered later may not take it. */
bool scenario_key_taken(const char *id);

/* List every key: section, name, default, range, meaning (for --help). */
void scenario_print_keys(FILE *f);

#endif
