/*
 * plant_registry.h - the plants cavsim knows, by name, with what each can
 * measure and do (its capabilities).  The layers above ask the registry
 * instead of comparing a plant's name: whether a controller that acts from
 * the actuators' gaps can run (caps.local_view), whether a channel adds
 * count noise (caps.counts), whether the plant takes options of its own
 * and records them in params.ini (caps.options), which plants `compare`
 * runs.  make lint refuses a plant's name compared outside src/plant/.
 *
 * The registry describes; plant_factory.h makes a plant's factory from its
 * kind.  Both are tables in one order (plant_at(i)): adding a plant is its
 * own files plus one entry in plant_registry.c and one in plant_factory.c
 * (docs/ARCHITECTURE.md, "Adding a plant").  The description links without
 * any plant (the scenario fuzzer and the controllers' check use it).
 */
#ifndef CAVSIM_PLANT_REGISTRY_H
#define CAVSIM_PLANT_REGISTRY_H

#include <stdbool.h>
#include <stddef.h>

#include "util/diag.h"
#include "core/params.h"
#include "plant/plant.h"

/* What a plant can measure and do. */
struct plant_caps {
    bool local_view;                /* reads each actuator's gap and leader speed when asked
                                       (plant_needs.local_view); else gives INFINITY and NaN */
    bool signs;                     /* shows speed-limit signs (plant_command.limit_kmh) */
    bool corridors;                 /* runs a corridor (ramps, lane drops: core/corridor.h) */
    bool counts;                    /* its densities are vehicle counts already: a channel
                                       adds no count noise on it (count_noise, channel.h) */
    bool emissions;                 /* measures fuel and CO2 (plant_view.fuel_g, co2_g) */
    bool options;                   /* takes options of its own (SUMO's: sumo_options.h),
                                       recorded in params.ini's #@run lines */
    bool outputs;                   /* writes files of its own, under DIR/<name> of a run */
    bool uncontrolled_ignores_cavs; /* plant_factory.uncontrolled_ignores_cavs */
};

struct plant_kind {
    const char *name;         /* --plant NAME, the plant column          */
    const char *options_name; /* its options in messages ("SUMO"); NULL: none */
    struct plant_caps caps;
    /* Whether p can run on it with needs, from the parameters alone (no
     * file, no process: a front end asks before it makes any output);
     * NULL: always.  CAV_OK or CAV_EINVAL. */
    int (*check)(const struct params *p, const struct plant_needs *needs, struct diag *d);
};

/* The plant of that name, or NULL. */
const struct plant_kind *plant_find(const char *name);

/* The plants, in the registry's order (0 .. plant_count() - 1; NULL past it). */
int plant_count(void);
const struct plant_kind *plant_at(int i);

/* The default plant (the first: the CTM), and the one options select when
 * no plant is named (the first that takes options; NULL if none does). */
const struct plant_kind *plant_default(void);
const struct plant_kind *plant_with_options(void);

/* The names for a message: "ctm or sumo" (a, b or c for three). */
void plant_names(char *buf, size_t size);

/*
 * The plant rule of every front end (the command line's --plant, the
 * library's cavsim_set_plant): typed (NULL: none named) or, when options
 * were given and none named, the plant that takes them, else the default.
 * CAV_EINVAL naming label for an unknown name or options given to a plant
 * without options; *k the kind otherwise.
 */
int plant_resolve(const char *typed, bool options_given, const char *label,
                  const struct plant_kind **k, struct diag *d);

#endif
