/*
 * sumo_options.c - the SUMO plant's options (see sumo_options.h).
 */
#include "plant/sumo_options.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sumo_options_default(struct sumo_options *o)
{
    memset(o, 0, sizeof *o);
    o->backend = SUMO_BACKEND_LIBSUMO;
    snprintf(o->net_path, sizeof o->net_path, "build/sumo/freeway.net.xml");
    o->connect_port = 0;
    o->step_length_s = 0.6;
    snprintf(o->depart_speed, sizeof o->depart_speed, "avg");
    o->gate_min_speed_ms = 0.5;
    o->gate_speed_ms = 0.01; /* closed: see docs/SUMO.md, "How waves are started" */
    o->shots_every_s = SUMO_SHOTS_EVERY_S;
}

static const char *const output_name[] = {"fcd", "tripinfo", "emissions", "edgedata", "summary"};
#define N_OUTPUTS ((int)(sizeof output_name / sizeof output_name[0]))
_Static_assert(N_OUTPUTS == SUMO_N_OUTPUTS, "one name per SUMO_OUT_* bit");

/* "fcd,tripinfo" -> SUMO_OUT_* bits; "" or "none" -> 0. */
static int parse_outputs(const char *value, unsigned *bits, struct diag *d)
{
    *bits = 0;
    if (!value)
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output", "needs a value");
    if (strcmp(value, "none") == 0)
        return CAV_OK;
    const char *p = value;
    while (*p) {
        size_t n = strcspn(p, ",");
        int k = 0;
        while (k < N_OUTPUTS &&
               !(strlen(output_name[k]) == n && strncmp(p, output_name[k], n) == 0))
            k++;
        if (k == N_OUTPUTS)
            return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output",
                            "unknown output '%.*s' (" SUMO_OUTPUT_NAMES ")", (int)n, p);
        *bits |= 1u << k;
        p += n;
        if (*p == ',')
            p++;
    }
    return CAV_OK;
}

/* "DIR" or "DIR:EVERY_S" (EVERY_S > 0, s). */
static int parse_shots(struct sumo_options *o, const char *value, struct diag *d)
{
    if (!value || !value[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots", "needs DIR[:EVERY_S]");
    const char *colon = strrchr(value, ':');
    size_t n = colon ? (size_t)(colon - value) : strlen(value);
    double every = SUMO_SHOTS_EVERY_S;
    if (colon) {
        char *end = NULL;
        errno = 0;
        every = strtod(colon + 1, &end);
        if (end == colon + 1 || *end || errno || !(every > 0.0 && every <= 86400.0))
            return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots",
                            "'%s' is not DIR:EVERY_S with EVERY_S in (0, 86400] s", value);
    }
    if (n == 0 || n >= sizeof o->shots_root)
        return diag_set(d, CAV_EINVAL, NULL, 0, "screenshots", "'%s': empty or too long a DIR",
                        value);
    memcpy(o->shots_root, value, n);
    o->shots_root[n] = '\0';
    o->shots_every_s = every;
    o->gui = true;
    o->backend = SUMO_BACKEND_TRACI;
    return CAV_OK;
}

static int copy_opt(char *dst, size_t size, const char *key, const char *value, struct diag *d)
{
    if (!value)
        return diag_set(d, CAV_EINVAL, NULL, 0, key, "needs a value");
    if (strlen(value) >= size)
        return diag_set(d, CAV_EINVAL, NULL, 0, key, "value longer than %zu characters", size - 1);
    memcpy(dst, value, strlen(value) + 1);
    return CAV_OK;
}

int sumo_options_set(struct sumo_options *o, const char *key, const char *value, struct diag *d)
{
    if (strcmp(key, "sumo-backend") == 0) {
        if (value && strcmp(value, "libsumo") == 0)
            o->backend = SUMO_BACKEND_LIBSUMO;
        else if (value && strcmp(value, "traci") == 0)
            o->backend = SUMO_BACKEND_TRACI;
        else
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not libsumo or traci",
                            value ? value : "");
        return CAV_OK;
    }
    if (strcmp(key, "sumo-net") == 0) {
        o->net_given = true;
        return copy_opt(o->net_path, sizeof o->net_path, key, value, d);
    }
    if (strcmp(key, "sumo-net-dir") == 0) { /* the default network's directory */
        if (!value || !value[0])
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "expected a directory");
        if (o->net_given) /* --sumo-net names the network itself */
            return CAV_OK;
        char path[SUMO_PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/freeway.net.xml", value);
        return copy_opt(o->net_path, sizeof o->net_path, key, path, d);
    }
    if (strcmp(key, "sumo-output") == 0)
        return parse_outputs(value, &o->outputs, d);
    if (strcmp(key, "screenshots") == 0)
        return parse_shots(o, value, d);
    if (strcmp(key, "sumo-vtypes") == 0)
        return copy_opt(o->vtypes_path, sizeof o->vtypes_path, key, value, d);
    if (strcmp(key, "sumo-binary") == 0)
        return copy_opt(o->binary, sizeof o->binary, key, value, d);
    if (strcmp(key, "sumo-args") == 0)
        return copy_opt(o->extra_args, sizeof o->extra_args, key, value, d);
    if (strcmp(key, "sumo-depart-speed") == 0)
        return copy_opt(o->depart_speed, sizeof o->depart_speed, key, value, d);
    if (strcmp(key, "gui") == 0) {
        if (!value || strcmp(value, "1") == 0 || strcmp(value, "true") == 0)
            o->gui = true;
        else if (strcmp(value, "0") == 0 || strcmp(value, "false") == 0)
            o->gui = false;
        else
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not 0 or 1", value);
        if (o->gui)
            o->backend = SUMO_BACKEND_TRACI;
        return CAV_OK;
    }
    if (strcmp(key, "sumo-step") == 0 || strcmp(key, "sumo-gate-speed") == 0) {
        bool step = strcmp(key, "sumo-step") == 0;
        char *end = NULL;
        errno = 0;
        double v = value ? strtod(value, &end) : 0.0;
        double lo = step ? 0.01 : 0.0, hi = step ? 10.0 : 50.0;
        if (!value || end == value || *end || errno || !(v >= lo && v <= hi))
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not a number in [%g, %g]",
                            value ? value : "", lo, hi);
        if (step)
            o->step_length_s = v;
        else
            o->gate_speed_ms = v;
        return CAV_OK;
    }
    if (strcmp(key, "sumo-connect") == 0) {
        const char *colon = value ? strrchr(value, ':') : NULL;
        char *end = NULL;
        long port = colon ? strtol(colon + 1, &end, 10) : 0;
        if (!colon || colon == value || !end || *end || port < 1 || port > 65535 ||
            (size_t)(colon - value) >= sizeof o->connect_host)
            return diag_set(d, CAV_EINVAL, NULL, 0, key, "'%s' is not HOST:PORT",
                            value ? value : "");
        memcpy(o->connect_host, value, (size_t)(colon - value));
        o->connect_host[colon - value] = '\0';
        o->connect_port = (int)port;
        o->backend = SUMO_BACKEND_TRACI;
        return CAV_OK;
    }
    return diag_set(d, CAV_EINVAL, NULL, 0, key, "unknown SUMO option");
}

void sumo_options_vtypes(const struct sumo_options *o, const char *drivers, char *out, size_t size)
{
    if (o->vtypes_path[0]) {
        snprintf(out, size, "%s", o->vtypes_path);
        return;
    }
    const char *slash = strrchr(o->net_path, '/');
    int dir = slash ? (int)(slash - o->net_path + 1) : 0;
    if (!drivers || strcmp(drivers, "paper") == 0)
        snprintf(out, size, "%.*svtypes.add.xml", dir, o->net_path);
    else /* a name of params' closed set (params_check), never a path */
        snprintf(out, size, "%.*svtypes_%s.add.xml", dir, o->net_path, drivers);
}
