/*
 * plant_registry.c - the plants and their capabilities (see
 * plant_registry.h).  One entry a plant; plant_factory.c's makers are in
 * the same order.
 */
#include "plant/plant_registry.h"

#include <stdio.h>
#include <string.h>

#include "plant/plant_sumo.h"

static int sumo_check(const struct params *p, const struct plant_needs *needs, struct diag *d)
{
    return plant_sumo_check_signs(p, needs && needs->signs, d);
}

static const struct plant_kind kinds[] = {
    {"ctm", NULL, {false, true, true, false, false, false, false, true}, NULL},
    {"sumo", "SUMO", {true, true, true, true, true, true, true, false}, sumo_check},
};
#define N_KINDS ((int)(sizeof kinds / sizeof kinds[0]))

const struct plant_kind *plant_find(const char *name)
{
    for (int i = 0; name && i < N_KINDS; i++)
        if (strcmp(kinds[i].name, name) == 0)
            return &kinds[i];
    return NULL;
}

int plant_count(void)
{
    return N_KINDS;
}

const struct plant_kind *plant_at(int i)
{
    return i >= 0 && i < N_KINDS ? &kinds[i] : NULL;
}

const struct plant_kind *plant_default(void)
{
    return &kinds[0];
}

const struct plant_kind *plant_with_options(void)
{
    for (int i = 0; i < N_KINDS; i++)
        if (kinds[i].caps.options)
            return &kinds[i];
    return NULL;
}

void plant_names(char *buf, size_t size)
{
    size_t used = 0;
    if (size == 0)
        return;
    buf[0] = '\0';
    for (int i = 0; i < N_KINDS && used < size; i++) {
        const char *sep = i == 0 ? "" : i == N_KINDS - 1 ? " or " : ", ";
        used += (size_t)snprintf(buf + used, size - used, "%s%s", sep, kinds[i].name);
    }
}

int plant_resolve(const char *typed, bool options_given, const char *label,
                  const struct plant_kind **k, struct diag *d)
{
    const struct plant_kind *opt = plant_with_options();
    const char *name = typed ? typed : options_given && opt ? opt->name : plant_default()->name;
    *k = plant_find(name);
    if (*k && options_given && !(*k)->caps.options)
        return diag_set(d, CAV_EINVAL, label, 0, NULL, "%s options given with %s %s",
                        opt ? opt->options_name : "plant", label, name);
    if (*k)
        return CAV_OK;
    char names[128];
    plant_names(names, sizeof names);
    return diag_set(d, CAV_EINVAL, label, 0, NULL, "unknown plant '%s' (%s)", name, names);
}
