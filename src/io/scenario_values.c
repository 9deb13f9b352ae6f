/*
 * scenario_values.c - one scenario value: its text parsed, range-checked
 * and stored in its field of struct params or struct sweep_grid
 * (skey_set_value, the one way every key is set: a file's line, --set, a
 * variant's setting, a default), and the field formatted back as a file
 * writes it (skey_format_value); every key's default (scenario_defaults).
 * Diagnostics are "file:line: key: reason", nothing is printed here.
 */
#include "io/scenario_keys.h"

#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "util/decimal.h"

/* ---- where a value lives --------------------------------------------- */

void *skey_ptr(const struct key_def *k, struct scenario *s)
{
    char *base = k->home == IN_PARAMS ? (char *)&s->p : (char *)&s->grid;
    return base + k->off;
}

const void *skey_cptr(const struct key_def *k, const struct scenario *s)
{
    const char *base = k->home == IN_PARAMS ? (const char *)&s->p : (const char *)&s->grid;
    return base + k->off;
}

int *skey_count(const struct key_def *k, struct scenario *s)
{
    char *base = k->home == IN_PARAMS ? (char *)&s->p : (char *)&s->grid;
    return (int *)(void *)(base + k->count_off);
}

int skey_ccount(const struct key_def *k, const struct scenario *s)
{
    const char *base = k->home == IN_PARAMS ? (const char *)&s->p : (const char *)&s->grid;
    return *(const int *)(const void *)(base + k->count_off);
}

/* The element count of a list key, 0 for a scalar. */
int skey_ccount_if_list(const struct key_def *k, const struct scenario *s)
{
    bool list = k->type == KT_DLIST || k->type == KT_CASES || k->type == KT_OBSLIST ||
                k->type == KT_CTLLIST;
    return list ? skey_ccount(k, s) : 0;
}

/* ---- parsing and setting --------------------------------------------- */

static bool in_range(const struct key_def *k, double v)
{
    if ((k->flags & MIN_OPEN) ? !(v > k->min) : !(v >= k->min))
        return false;
    if ((k->flags & MAX_OPEN) ? !(v < k->max) : !(v <= k->max))
        return false;
    return true;
}

/* A plain, finite decimal (decimal.h): no hexadecimal, inf or nan. */
static int parse_double(const char *text, double *out)
{
    return decimal_parse(text, out) == DECIMAL_OK ? 0 : -1;
}

static int parse_double_checked(const struct key_def *k, const char *text, double *out,
                                struct where w, struct diag *d)
{
    double v;
    if (parse_double(text, &v) != 0)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not a number: '%s'", text);
    if (!in_range(k, v)) {
        char r[64];
        skey_range_text(k, r, sizeof r);
        const char *rt = strncmp(r, "each ", 5) == 0 ? r + 5 : r;
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "%s (%g) must be %s%s", k->id, v,
                        isinf(k->max) ? "" : "in ", rt);
    }
    *out = v;
    return CAV_OK;
}

static bool name_char_ok(char c)
{
    return isalnum((unsigned char)c) || c == '_' || c == '.' || c == '+' || c == '-';
}

/* Split text at commas into items (trimmed, in buf); returns the count or
 * -1 if an item is empty, -2 if there are too many. */
static int split_list(const char *text, char *buf, size_t size, char **items, int max)
{
    snprintf(buf, size, "%s", text);
    int n = 0;
    char *p = buf;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = '\0';
        while (isspace((unsigned char)*p))
            p++;
        char *e = p + strlen(p);
        while (e > p && isspace((unsigned char)e[-1]))
            *--e = '\0';
        if (*p == '\0')
            return -1;
        if (n == max)
            return -2;
        items[n++] = p;
        if (!comma)
            return n;
        p = comma + 1;
    }
}

static int set_double(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                      struct diag *d)
{
    double v;
    int rc = parse_double_checked(k, text, &v, w, d);
    if (rc == CAV_OK)
        *(double *)skey_ptr(k, s) = v;
    return rc;
}

static int set_int(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d)
{
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (end == text || *end != '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not an integer: '%s'", text);
    if (errno == ERANGE || v < INT_MIN || v > INT_MAX || !in_range(k, (double)v)) {
        char r[64];
        skey_range_text(k, r, sizeof r);
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "%s (%s) must be in %s", k->id, text,
                        r);
    }
    *(int *)skey_ptr(k, s) = (int)v;
    return CAV_OK;
}

static int set_u64(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d)
{
    char *end;
    const char *t = text;
    while (isspace((unsigned char)*t))
        t++;
    errno = 0;
    unsigned long long v = strtoull(t, &end, 10);
    if (*t == '-' || *t == '+' || end == t || *end != '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "not an unsigned integer: '%s'",
                        text);
    if (errno == ERANGE)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "%s (%s) must be below 2^64", k->id,
                        text);
    *(uint64_t *)skey_ptr(k, s) = (uint64_t)v;
    return CAV_OK;
}

static int set_string(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                      struct diag *d)
{
    size_t n = strlen(text);
    if ((double)n < k->min || (double)n > k->max)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                        "%s must be %g to %g characters, not %zu", k->id, k->min, k->max, n);
    for (size_t i = 0; i < n; i++)
        if (!name_char_ok(text[i]))
            return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                            "%s '%s' has a character other than letters, digits, _ . + -", k->id,
                            text);
    memset(skey_ptr(k, s), 0, PARAMS_NAME_MAX); /* no bytes of a longer old value */
    snprintf((char *)skey_ptr(k, s), PARAMS_NAME_MAX, "%s", text);
    return CAV_OK;
}

/* A controller's name: one the registry knows (controller_find). */
static int set_controller(const struct key_def *k, struct scenario *s, const char *text,
                          struct where w, struct diag *d)
{
    if (!controller_find(text)) {
        char known[256];
        controller_names(known, sizeof known);
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "unknown controller '%s' (known: %s)",
                        text, known);
    }
    return set_string(k, s, text, w, d);
}

static int set_observers(const struct key_def *k, struct scenario *s, const char *text,
                         struct where w, struct diag *d)
{
    char buf[256];
    char *items[OBSERVER_COUNT + 1];
    int n = split_list(text, buf, sizeof buf, items, OBSERVER_COUNT);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    int v[OBSERVER_COUNT] = {0};
    for (int i = 0; i < n; i++) {
        v[i] = observer_kind_parse(items[i]);
        if (v[i] < 0)
            return diag_set(d, CAV_EPARSE, w.file, w.line, k->id,
                            "unknown observer '%s' (paper, enkf)", items[i]);
        for (int j = 0; j < i; j++)
            if (v[j] == v[i])
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "observer '%s' listed twice",
                                items[i]);
    }
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d observers",
                        OBSERVER_COUNT);
    memcpy(skey_ptr(k, s), v, sizeof v); /* v[n..) are 0 */
    *skey_count(k, s) = n;
    return CAV_OK;
}

/* A list of controller names, each one the registry knows, none twice. */
static int set_controllers(const struct key_def *k, struct scenario *s, const char *text,
                           struct where w, struct diag *d)
{
    char buf[SWEEP_MAX_CONTROLLERS * SWEEP_CONTROLLER_NAME], known[128];
    char *items[SWEEP_MAX_CONTROLLERS + 1];
    int n = split_list(text, buf, sizeof buf, items, SWEEP_MAX_CONTROLLERS);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d controllers",
                        SWEEP_MAX_CONTROLLERS);
    char v[SWEEP_MAX_CONTROLLERS][SWEEP_CONTROLLER_NAME];
    memset(v, 0, sizeof v);
    for (int i = 0; i < n; i++) {
        if (!controller_find_variant(items[i])) {
            controller_names(known, sizeof known);
            return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                            "unknown controller '%.60s' (known: %s; a variant is "
                            "NAME+KEY=VALUE+..., under %d characters)",
                            items[i], known, SWEEP_CONTROLLER_NAME);
        }
        for (int j = 0; j < i; j++)
            if (strcmp(v[j], items[i]) == 0)
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                                "controller '%s' listed twice", items[i]);
        snprintf(v[i], sizeof v[i], "%s", items[i]);
    }
    memcpy(skey_ptr(k, s), v, sizeof v);
    *skey_count(k, s) = n;
    return CAV_OK;
}

/* The list's items (n of them), already split: the values of a table or a grid axis. */
static int set_doubles(const struct key_def *k, struct scenario *s, char **items, int n,
                       struct where w, struct diag *d)
{
    size_t cap = k->home == IN_PARAMS ? PARAMS_MAX_PASS : SWEEP_MAX_VALUES;
    double v[SWEEP_MAX_VALUES] = {0};
    for (int i = 0; i < n; i++) {
        int rc = parse_double_checked(k, items[i], &v[i], w, d);
        if (rc != CAV_OK)
            return rc;
        for (int j = 0; j < i && k->home == IN_GRID; j++) /* a grid lists points */
            if (v[j] == v[i])
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "value %g listed twice",
                                v[i]);
    }
    memcpy(skey_ptr(k, s), v, cap * sizeof v[0]); /* v[n..cap) are 0 */
    *skey_count(k, s) = n;
    return CAV_OK;
}

/* The list's items (n of them), already split: control cases, 'none' stored first. */
static int set_cases(const struct key_def *k, struct scenario *s, char **items, int n,
                     struct where w, struct diag *d)
{
    enum control_case c[CASE_COUNT];
    int at_none = -1;
    for (int i = 0; i < n; i++) {
        int ci = control_case_parse(items[i]);
        if (ci < 0)
            return diag_set(d, CAV_EPARSE, w.file, w.line, k->id,
                            "unknown case '%s' (" CONTROL_CASES_LIST ")", items[i]);
        for (int j = 0; j < i; j++)
            if ((int)c[j] == ci)
                return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "case '%s' listed twice",
                                items[i]);
        c[i] = (enum control_case)ci;
        if (ci == CASE_NONE)
            at_none = i;
    }
    if (at_none < 0)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id,
                        "cases must include 'none' (the delay ratio needs it)");
    /* 'none' first, the others in the given order */
    enum control_case *dst = skey_ptr(k, s);
    memset(dst, 0, CASE_COUNT * sizeof *dst);
    dst[0] = CASE_NONE;
    for (int i = 0, j = 1; i < n; i++)
        if (i != at_none)
            dst[j++] = c[i];
    *skey_count(k, s) = n;
    return CAV_OK;
}

static int set_list(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                    struct diag *d)
{
    char buf[1024];
    char *items[SWEEP_MAX_VALUES + 1];
    if (strlen(text) >= sizeof buf)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "list too long");
    int max = k->type == KT_CASES    ? CASE_COUNT
              : k->home == IN_PARAMS ? PARAMS_MAX_PASS
                                     : SWEEP_MAX_VALUES;
    int n = split_list(text, buf, sizeof buf, items, max);
    if (n == -1)
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value in list '%s'", text);
    if (n == -2)
        return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "more than %d values in list", max);
    if (k->type == KT_DLIST)
        return set_doubles(k, s, items, n, w, d);
    return set_cases(k, s, items, n, w, d);
}

/*
 * Parse text as the value of key k and store it in s.  Returns CAV_OK,
 * CAV_EPARSE (missing value, not a number) or CAV_EINVAL (out of range),
 * with d naming w and k->id.  On error s is unchanged.
 */
int skey_set_value(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d)
{
    /* a list's capacity: the values past its count are kept zero, so that
     * equal scenarios are equal byte for byte (and params.ini reloads so) */
    size_t cap = k->home == IN_PARAMS ? PARAMS_MAX_PASS : SWEEP_MAX_VALUES;
    if (text[0] == '\0' &&
        (k->type == KT_DLIST || k->type == KT_OBSLIST || k->type == KT_CTLLIST) &&
        (k->home == IN_PARAMS || (k->flags & OMIT_DEFAULT))) {
        if (k->type == KT_DLIST)
            memset(skey_ptr(k, s), 0, cap * sizeof(double));
        else if (k->type == KT_CTLLIST)
            memset(skey_ptr(k, s), 0, SWEEP_MAX_CONTROLLERS * SWEEP_CONTROLLER_NAME);
        else
            memset(skey_ptr(k, s), 0, OBSERVER_COUNT * sizeof(int));
        *skey_count(k, s) = 0; /* an empty table or channel list: the key's absence */
        return CAV_OK;
    }
    if (text[0] == '\0')
        return diag_set(d, CAV_EPARSE, w.file, w.line, k->id, "missing value");

    switch (k->type) {
    case KT_DOUBLE: return set_double(k, s, text, w, d);
    case KT_INT: return set_int(k, s, text, w, d);
    case KT_U64: return set_u64(k, s, text, w, d);
    case KT_STRING: return set_string(k, s, text, w, d);
    case KT_CONTROLLER: return set_controller(k, s, text, w, d);
    case KT_OBSLIST: return set_observers(k, s, text, w, d);
    case KT_CTLLIST: return set_controllers(k, s, text, w, d);
    case KT_DLIST:
    case KT_CASES: return set_list(k, s, text, w, d);
    case KT_CKEYS: break; /* defensive: a marker is no key (skey_get) */
    }
    return diag_set(d, CAV_EINVAL, w.file, w.line, k->id, "bad key type"); /* defensive */
}

/* Shortest %.*g (15 to 17 digits) that reads back as exactly v. */
static void format_double(double v, char *buf, size_t size)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

/* k's value in s as it is written in a file. */
void skey_format_value(const struct key_def *k, const struct scenario *s, char *buf, size_t size)
{
    const void *ptr = skey_cptr(k, s);
    buf[0] = '\0';
    switch (k->type) {
    case KT_CKEYS: break; /* defensive: a marker is no key (skey_get) */
    case KT_DOUBLE: format_double(*(const double *)ptr, buf, size); break;
    case KT_INT: snprintf(buf, size, "%d", *(const int *)ptr); break;
    case KT_U64: snprintf(buf, size, "%llu", (unsigned long long)*(const uint64_t *)ptr); break;
    case KT_STRING:
    case KT_CONTROLLER: snprintf(buf, size, "%s", (const char *)ptr); break;
    case KT_DLIST:
    case KT_CASES:
    case KT_OBSLIST:
    case KT_CTLLIST: {
        size_t n = 0;
        int count = skey_ccount(k, s);
        for (int i = 0; i < count && n < size; i++) {
            char item[32];
            if (k->type == KT_DLIST)
                format_double(((const double *)ptr)[i], item, sizeof item);
            else if (k->type == KT_OBSLIST)
                snprintf(item, sizeof item, "%s",
                         observer_kind_name((enum observer_kind)((const int *)ptr)[i]));
            else if (k->type == KT_CTLLIST)
                snprintf(item, sizeof item, "%s", ((const char(*)[SWEEP_CONTROLLER_NAME])ptr)[i]);
            else
                snprintf(item, sizeof item, "%s",
                         control_case_name(((const enum control_case *)ptr)[i]));
            n += (size_t)snprintf(buf + n, size - n, "%s%s", i ? "," : "", item);
        }
        break;
    }
    }
}

/* ---- defaults ---------------------------------------------------------- */

void scenario_defaults(struct scenario *s)
{
    memset(s, 0, sizeof *s);
    params_default(&s->p);
    controller_params_default(&s->p);
    struct key_def kb;
    for (int i = 0; i < skey_total(); i++) {
        const struct key_def *k = skey_get(i, &kb);
        if (!k || k->home == IN_PARAMS)
            continue;
        struct where w = {"(defaults)", 0};
        int rc = skey_set_value(k, s, k->def, w, NULL);
        assert(rc == CAV_OK); /* the table's defaults are valid */
        (void)rc;
    }
}

/* ---- reading one value --------------------------------------------- */

int scenario_param(const struct scenario *s, const char *key, double *value)
{
    int i = key ? skey_find_id(key) : -1;
    const char *dot = key ? strchr(key, '.') : NULL;
    if (i < 0 && dot && (size_t)(dot - key) < 64) {
        char section[64];
        snprintf(section, sizeof section, "%.*s", (int)(dot - key), key);
        i = skey_find(section, dot + 1);
    }
    struct key_def kb;
    const struct key_def *k = i >= 0 ? skey_get(i, &kb) : NULL;
    if (!k || k->home != IN_PARAMS)
        return CAV_EINVAL;
    const void *ptr = skey_cptr(k, s);
    switch (k->type) {
    case KT_DOUBLE: *value = *(const double *)ptr; return CAV_OK;
    case KT_INT: *value = *(const int *)ptr; return CAV_OK;
    case KT_U64: *value = (double)*(const uint64_t *)ptr; return CAV_OK;
    default: return CAV_EINVAL; /* a name, a list */
    }
}
