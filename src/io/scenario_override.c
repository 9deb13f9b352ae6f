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
    int rc = skey_set_value(&skey_table[i], &tmp, value, w, d);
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

/* The settings of a controller variant (controller.h) into tmp, each a
 * [control] key other than controller itself, checked as an override is. */
static int apply_variant(struct scenario *tmp, const char *variant, struct diag *d)
{
    char buf[SWEEP_CONTROLLER_NAME], name[SWEEP_CONTROLLER_NAME + 16];
    snprintf(buf, sizeof buf, "%s", variant);
    char *save = NULL;
    char *part = strtok_r(buf, "+", &save);
    snprintf(name, sizeof name, "controller=%s", part ? part : "");
    int i = -1;
    int rc = apply_override(tmp, name, &i, d);
    while (rc == CAV_OK && (part = strtok_r(NULL, "+", &save))) {
        size_t klen = strcspn(part, "=");
        int j = -1;
        for (int k = 0; k < skey_n && j < 0; k++)
            if (strlen(skey_table[k].id) == klen && strncmp(skey_table[k].id, part, klen) == 0)
                j = k;
        if (j < 0 || strcmp(skey_table[j].section, "control") != 0 ||
            strcmp(skey_table[j].id, "controller") == 0)
            return diag_set(d, CAV_EINVAL, NULL, 0, NULL,
                            "'%.*s' is not a key of [control] a variant may set", (int)klen, part);
        rc = apply_override(tmp, part, &i, d);
    }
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
    *tmp = *s;
    tmp->grid.n_controller = 0; /* its check below does not come back here */
    struct diag vd;
    diag_clear(&vd);
    int rc = apply_variant(tmp, variant, &vd);
    if (rc == CAV_OK)
        rc = scenario_check(tmp, &vd);
    if (rc == CAV_OK)
        *out = tmp->p;
    else
        diag_set(d, rc, NULL, 0, NULL, "variant '%s': %s%s%s", variant, vd.field,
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
