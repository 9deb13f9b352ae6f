/*
 * scenario_override.c - overrides "key=value" (--set, --seed, --G, --pp;
 * scenario_override_all) and the controller variants of a sweep
 * ("paper+reserve_below=2": scenario_controller_params), both through the
 * same skey_set_value as a file's lines and the same scenario_check.
 * Diagnostics name "--set" as the file.
 */
#include "io/scenario_keys.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/*
 * Apply "key=value" to s without the consistency check.  key is a key's id
 * (bare, or sweep.gap_km/sweep.p_probe/sweep.p_actuator) or "section.key".
 * The override is appended to s->overrides; *key_index gets its key.
 * Diagnostics name "--set", line 0.  On error s is unchanged.
 */
static int apply_override(struct scenario *s, const char *key_value, int *key_index, struct diag *d)
{
    const char *file = "--set";
    const char *eq = strchr(key_value, '=');
    if (!eq)
        return diag_set(d, CAV_EPARSE, file, 0, NULL, "expected key=value, got '%s'", key_value);

    char key[128], value[1024];
    const char *kb = key_value, *ke = eq;
    while (kb < ke && isspace((unsigned char)*kb))
        kb++;
    while (ke > kb && isspace((unsigned char)ke[-1]))
        ke--;
    if ((size_t)(ke - kb) >= sizeof key)
        return diag_set(d, CAV_EPARSE, file, 0, NULL, "key too long");
    memcpy(key, kb, (size_t)(ke - kb));
    key[ke - kb] = '\0';
    const char *vb = eq + 1;
    while (isspace((unsigned char)*vb))
        vb++;
    if (strlen(vb) >= sizeof value)
        return diag_set(d, CAV_EINVAL, file, 0, key, "value too long");
    snprintf(value, sizeof value, "%s", vb);
    size_t vn = strlen(value);
    while (vn > 0 && isspace((unsigned char)value[vn - 1]))
        value[--vn] = '\0';

    int i = skey_find_id(key);
    if (i < 0) {
        char *dot = strchr(key, '.');
        if (dot) {
            *dot = '\0';
            i = skey_find(key, dot + 1);
            *dot = '.';
        }
    }
    if (i < 0)
        return diag_set(d, CAV_EPARSE, file, 0, key, "unknown key");

    struct scenario tmp = *s;
    struct where w = {file, 0};
    struct key_def kd;
    int rc = skey_set_value(skey_get(i, &kd), &tmp, value, w, d);
    if (rc != CAV_OK)
        return rc;
    *key_index = i;
    tmp.set_at[i] = SCENARIO_SET_BY_OPTION;
    size_t used = strlen(tmp.overrides);
    int n = snprintf(tmp.overrides + used, sizeof tmp.overrides - used, "%s%s=%s", used ? ";" : "",
                     key, value);
    if (n < 0 || (size_t)n >= sizeof tmp.overrides - used)
        return diag_set(d, CAV_EINVAL, file, 0, key, "too many overrides (over %d characters)",
                        SCENARIO_OVERRIDES_MAX - 1);
    *s = tmp;
    return CAV_OK;
}

int scenario_override(struct scenario *s, const char *key_value, struct diag *d)
{
    return scenario_override_all(s, &key_value, 1, d);
}

int scenario_override_all(struct scenario *s, const char *const *key_values, int n, struct diag *d)
{
    struct scenario *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    *tmp = *s;
    int rc = CAV_OK;
    for (int k = 0; k < n && rc == CAV_OK; k++) {
        int i = -1;
        rc = apply_override(tmp, key_values[k], &i, d);
    }
    /* the whole set at once: the order of the overrides does not matter */
    if (rc == CAV_OK)
        rc = scenario_check(tmp, d);
    if (rc == CAV_OK)
        *s = *tmp;
    free(tmp);
    return rc;
}

/* Whether key k may be set by a variant of controller `name`: a [control]
 * key other than controller itself, or one of that controller's own. */
static bool variant_may_set(const struct key_def *k, const char *name)
{
    if (strcmp(k->section, "control") == 0)
        return strcmp(k->id, "controller") != 0;
    const struct controller_ops *ops = controller_find(name);
    return ops && strcmp(k->section, ops->name) == 0;
}

/* The settings of a controller variant (controller.h) into tmp, each a
 * key variant_may_set allows, at most once, checked as an override is. */
static int apply_variant(struct scenario *tmp, const char *variant, struct diag *d)
{
    char buf[SWEEP_CONTROLLER_NAME], name[SWEEP_CONTROLLER_NAME + 16];
    snprintf(buf, sizeof buf, "%s", variant);
    char *save = NULL;
    char *part = strtok_r(buf, "+", &save);
    const char *ctl = part ? part : "";
    snprintf(name, sizeof name, "controller=%s", ctl);
    int i = -1, set[SWEEP_CONTROLLER_NAME], n_set = 0;
    int rc = apply_override(tmp, name, &i, d);
    while (rc == CAV_OK && (part = strtok_r(NULL, "+", &save))) {
        size_t klen = strcspn(part, "=");
        char id[SWEEP_CONTROLLER_NAME];
        snprintf(id, sizeof id, "%.*s", (int)klen, part);
        int j = skey_find_id(id);
        struct key_def kb;
        const struct key_def *k = j >= 0 ? skey_get(j, &kb) : NULL;
        if (!k || !variant_may_set(k, ctl))
            return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                            "'%s' is not a key of [control] or of [%s] a variant may set", id, ctl);
        for (int m = 0; m < n_set; m++)
            if (set[m] == j)
                return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "'%s' set twice", id);
        set[n_set++] = j;
        rc = apply_override(tmp, part, &i, d);
    }
    return rc;
}

int scenario_variant_scenario(const struct scenario *s, const char *variant, struct scenario *out,
                              struct diag *d)
{
    *out = *s;
    out->grid.n_controller = 0; /* its check below does not come back here */
    struct diag vd;
    diag_clear(&vd);
    int rc = apply_variant(out, variant, &vd);
    if (rc == CAV_OK)
        rc = scenario_check(out, &vd);
    if (rc != CAV_OK)
        diag_set(d, rc, NULL, 0, NULL, "variant '%s': %s%s%s", variant, vd.field,
                 vd.field[0] ? ": " : "", vd.reason);
    return rc;
}

/* s's parameters under controller variant `variant`, the whole set
 * checked; the failure's reason says which setting is wrong. */
int scenario_variant_params(const struct scenario *s, const char *variant, struct params *out,
                            struct diag *d)
{
    struct scenario *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int rc = scenario_variant_scenario(s, variant, tmp, d);
    if (rc == CAV_OK)
        *out = tmp->p;
    free(tmp);
    return rc;
}

int scenario_apply_variant(struct scenario *s, const char *variant, struct diag *d)
{
    struct scenario *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    *tmp = *s;
    struct diag vd;
    diag_clear(&vd);
    int rc = controller_find_variant(variant)
                 ? apply_variant(tmp, variant, &vd)
                 : diag_set(&vd, CAV_EINVAL, NULL, 0, NULL, "unknown controller or variant");
    if (rc == CAV_OK)
        rc = scenario_check(tmp, &vd);
    if (rc == CAV_OK)
        *s = *tmp;
    else
        diag_set(d, rc, NULL, 0, "controller", "'%.60s': %s%s%s", variant, vd.field,
                 vd.field[0] ? ": " : "", vd.reason);
    free(tmp);
    return rc;
}

int scenario_controller_params(const struct scenario *s, const char *variant, struct params *out,
                               struct diag *d)
{
    struct diag vd;
    diag_clear(&vd);
    int rc = scenario_variant_params(s, variant, out, &vd);
    return rc == CAV_OK ? CAV_OK : diag_set(d, rc, NULL, 0, "sweep.controller", "%s", vd.reason);
}
