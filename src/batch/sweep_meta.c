/*
 * sweep_meta.c - writing, reading and checking FILE.meta (see sweep_meta.h).
 * The fields are one table (meta_fields): its key, where the value lives
 * in struct sweep_meta, whether a resume or merge must agree on it, and
 * whether it is written only when set (the channel's lists).
 */
#include "batch/sweep_meta.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/decimal.h"
#include "control/controller.h"
#include "io/run_output.h"
#include "util/safefile.h"
#include "batch/sweep_plan.h"
#include "plant/plant_registry.h"
#include "util/version.h"

static void format_list(char *buf, size_t size, const double *v, int n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && used < size; i++) {
        char num[64];
        decimal_format_shortest(v[i], num, sizeof num);
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? "," : "", num);
    }
}

static void format_cases(char *buf, size_t size, const struct sweep_grid *g)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < g->n_cases && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? "," : "",
                                 control_case_name(g->cases[i]));
}

void sweep_meta_make(struct sweep_meta *m, const struct scenario *s, const char *plant, int runs,
                     int shard_k, int shard_m, const char *command)
{
    memset(m, 0, sizeof *m);
    snprintf(m->format, sizeof m->format, "%s", SWEEP_META_FORMAT);
    snprintf(m->fingerprint, sizeof m->fingerprint, "%016llx", scenario_fingerprint(s));
    snprintf(m->seed, sizeof m->seed, "%llu", (unsigned long long)s->p.seed);
    snprintf(m->plant, sizeof m->plant, "%s", plant);
    format_list(m->gap_km, sizeof m->gap_km, s->grid.gap_km, s->grid.n_gap);
    format_list(m->p_probe, sizeof m->p_probe, s->grid.p_probe, s->grid.n_probe);
    format_list(m->p_actuator, sizeof m->p_actuator, s->grid.p_actuator, s->grid.n_actuator);
    format_cases(m->cases, sizeof m->cases, &s->grid);
    snprintf(m->runs, sizeof m->runs, "%d", runs);
    snprintf(m->shard, sizeof m->shard, "%d/%d", shard_k, shard_m);
    snprintf(m->scenario, sizeof m->scenario, "%s", s->path);
    snprintf(m->command, sizeof m->command, "%s", command ? command : "");
    snprintf(m->cavsim_version, sizeof m->cavsim_version, "%s", cavsim_version());
    snprintf(m->cavsim_commit, sizeof m->cavsim_commit, "%s", cavsim_commit());
    const struct sweep_grid *g = &s->grid;
    format_list(m->noise, sizeof m->noise, g->noise, g->n_noise);
    format_list(m->p_loss, sizeof m->p_loss, g->p_loss, g->n_loss);
    format_list(m->latency_steps, sizeof m->latency_steps, g->latency_steps, g->n_latency);
    size_t used = 0;
    for (int i = 0; i < g->n_observer && used < sizeof m->observer; i++)
        used +=
            (size_t)snprintf(m->observer + used, sizeof m->observer - used, "%s%s", i ? "," : "",
                             observer_kind_name((enum observer_kind)g->observer[i]));
    used = 0;
    for (int i = 0; i < g->n_controller && used < sizeof m->controller; i++)
        used += (size_t)snprintf(m->controller + used, sizeof m->controller - used, "%s%s",
                                 i ? "," : "", g->controller[i]);
}

struct meta_field {
    const char *key;
    size_t off, size;
    bool must_agree; /* a resume or merge refuses a difference */
    bool optional;   /* not written when empty (the channel's lists) */
};

#define MF_(name, agree, optional)                                                                 \
    {                                                                                              \
#name, offsetof(struct sweep_meta, name), sizeof(((struct sweep_meta *)0)->name), agree,   \
            optional                                                                               \
    }
#define MF(name, agree) MF_(name, agree, false)
static const struct meta_field meta_fields[] = {
    MF(format, true),
    MF(fingerprint, true),
    MF(seed, true),
    MF(plant, true),
    MF(gap_km, true),
    MF(p_probe, true),
    MF(p_actuator, true),
    MF(cases, true),
    MF(shard, true),
    MF(runs, false),
    MF(scenario, false),
    MF(command, false),
    MF(cavsim_version, false),
    MF(cavsim_commit, false),
    MF_(noise, true, true),
    MF_(p_loss, true, true),
    MF_(latency_steps, true, true),
    MF_(observer, true, true),
    MF_(controller, true, true),
};
#define N_META_FIELDS ((int)(sizeof meta_fields / sizeof meta_fields[0]))

static char *meta_value(struct sweep_meta *m, int i)
{
    return (char *)m + meta_fields[i].off;
}

void sweep_meta_path(char *buf, size_t size, const char *csv_path)
{
    snprintf(buf, size, "%s.meta", csv_path);
}

/* Write m to path via a temporary file and rename().  CAV_OK or CAV_EIO. */
int sweep_meta_write(struct sweep_meta *m, const char *path, struct diag *d)
{
    char tmp[RUN_DIR_PATH_MAX + 32];
    FILE *f = safefile_temp_beside(path, tmp, sizeof tmp, d);
    if (!f)
        return CAV_EIO;
    fprintf(f, "# cavsim sweep sidecar: what made the CSV beside it (key=value)\n");
    for (int i = 0; i < N_META_FIELDS; i++) {
        /* keep the file line-based: no line break inside a value */
        for (char *c = meta_value(m, i); *c; c++)
            if (*c == '\n' || *c == '\r')
                *c = ' ';
        if (meta_fields[i].optional && !meta_value(m, i)[0])
            continue;
        fprintf(f, "%s=%s\n", meta_fields[i].key, meta_value(m, i));
    }
    return safefile_commit(f, tmp, path, d);
}

/* Read path into m.  CAV_OK, CAV_EIO (errno in *err) or CAV_EPARSE. */
int sweep_meta_read(struct sweep_meta *m, const char *path, int *err, struct diag *d)
{
    memset(m, 0, sizeof *m);
    *err = safefile_exists(path) ? 0 : ENOENT;
    if (*err)
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(*err));
    FILE *f = safefile_fopen_read(path, d);
    if (!f)
        return CAV_EIO;
    char line[SWEEP_META_TEXT_MAX + 128];
    long ln = 0;
    int rc = CAV_OK;
    while (fgets(line, sizeof line, f)) {
        ln++;
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0')
            continue;
        char *eq = strchr(line, '=');
        if (!eq) {
            rc = diag_set(d, CAV_EPARSE, path, ln, NULL, "expected key=value");
            break;
        }
        *eq = '\0';
        for (int i = 0; i < N_META_FIELDS; i++)
            if (strcmp(line, meta_fields[i].key) == 0)
                snprintf(meta_value(m, i), meta_fields[i].size, "%s", eq + 1);
    }
    fclose(f);
    if (rc == CAV_OK && strcmp(m->format, SWEEP_META_FORMAT) != 0)
        rc = diag_set(d, CAV_EPARSE, path, 0, "format", "not a cavsim sweep sidecar");
    return rc;
}

/* CAV_OK if a and b agree on every must_agree field, else CAV_ECONFLICT
 * naming the first difference.  what_a/what_b say where each comes from. */
int sweep_meta_compare(struct sweep_meta *a, const char *what_a, struct sweep_meta *b,
                       const char *what_b, const char *file, bool runs_too, struct diag *d)
{
    for (int i = 0; i < N_META_FIELDS; i++) {
        bool runs = strcmp(meta_fields[i].key, "runs") == 0;
        if (!meta_fields[i].must_agree && !(runs_too && runs))
            continue;
        const char *va = meta_value(a, i), *vb = meta_value(b, i);
        if (strcmp(va, vb) != 0)
            return diag_set(d, CAV_ECONFLICT, file, 0, NULL,
                            "refusing to mix sweeps: %s has %s=%s but %s has %s=%s%s", what_a,
                            meta_fields[i].key, va, what_b, meta_fields[i].key, vb,
                            strcmp(meta_fields[i].key, "fingerprint") == 0
                                ? " (another scenario or --set): write to another file"
                            : runs ? " (the shards of one sweep have one --runs)"
                                   : "");
    }
    return CAV_OK;
}

/* The observer names of a sidecar's list into g->observer. */
static bool meta_observers(const char *text, struct sweep_grid *g)
{
    g->n_observer = 0;
    for (const char *p = text; *p;) {
        char item[32];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || g->n_observer >= OBSERVER_COUNT)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        int k = observer_kind_parse(item);
        if (k < 0)
            return false;
        g->observer[g->n_observer++] = k;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return g->n_observer > 0;
}

/* The controller variants of a sidecar's list into g->controller. */
static bool meta_controllers(const char *text, struct sweep_grid *g)
{
    g->n_controller = 0;
    for (const char *p = text; *p;) {
        char item[SWEEP_CONTROLLER_NAME];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || g->n_controller >= SWEEP_MAX_CONTROLLERS)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        if (!controller_find_variant(item))
            return false;
        for (int i = 0; i < g->n_controller; i++)
            if (strcmp(g->controller[i], item) == 0)
                return false;
        memcpy(g->controller[g->n_controller++], item, len + 1);
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return g->n_controller > 0;
}

/* Parse the comma-separated decimals of text into list[0..*n). */
static bool meta_list(const char *text, double *list, int *n)
{
    *n = 0;
    const char *p = text;
    while (*p) {
        char item[64];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || *n >= SWEEP_MAX_VALUES)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        if (decimal_parse(item, &list[*n]) != DECIMAL_OK)
            return false;
        (*n)++;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return *n > 0;
}

/* Parse the case names of text into g (none first, as the grid has them). */
static bool meta_cases(const char *text, struct sweep_grid *g)
{
    g->n_cases = 0;
    const char *p = text;
    while (*p) {
        char item[32];
        size_t len = strcspn(p, ",");
        if (len == 0 || len >= sizeof item || g->n_cases >= CASE_COUNT)
            return false;
        memcpy(item, p, len);
        item[len] = '\0';
        int c = control_case_parse(item);
        for (int i = 0; i < g->n_cases; i++)
            if ((int)g->cases[i] == c)
                return false;
        if (c < 0 || (g->n_cases == 0 && c != CASE_NONE))
            return false;
        g->cases[g->n_cases++] = (enum control_case)c;
        p += len;
        if (*p == ',' && !*++p)
            return false;
    }
    return g->n_cases > 0;
}

/*
 * Check that every field of a sidecar read from path makes sense (a
 * fingerprint of 16 hex digits, a whole seed, a known plant, grid lists and
 * cases, runs, a shard K/M) and give its grid in *g.  CAV_OK or
 * CAV_ECONFLICT naming path and the field.
 */
int sweep_meta_validate(const struct sweep_meta *m, const char *path, struct sweep_grid *g,
                        struct diag *d)
{
    memset(g, 0, sizeof *g);
    const char *bad = NULL, *bad_value = NULL; /* the field and its text */
#define BAD(field) (bad = #field, bad_value = m->field)
    int k, mm;
    char *end;
    if (strlen(m->fingerprint) != 16 || strspn(m->fingerprint, "0123456789abcdef") != 16)
        BAD(fingerprint);
    else if (!m->seed[0] || strspn(m->seed, "0123456789") != strlen(m->seed))
        BAD(seed);
    else if (!plant_find(m->plant))
        BAD(plant);
    else if (!meta_list(m->gap_km, g->gap_km, &g->n_gap))
        BAD(gap_km);
    else if (!meta_list(m->p_probe, g->p_probe, &g->n_probe))
        BAD(p_probe);
    else if (!meta_list(m->p_actuator, g->p_actuator, &g->n_actuator))
        BAD(p_actuator);
    else if (!meta_cases(m->cases, g))
        BAD(cases);
    else if ((g->runs = (int)strtol(m->runs, &end, 10)) < 1 || *end || end == m->runs)
        BAD(runs);
    else if (sweep_parse_shard(m->shard, &k, &mm, NULL) != CAV_OK)
        BAD(shard);
    else if (m->noise[0] && !meta_list(m->noise, g->noise, &g->n_noise))
        BAD(noise);
    else if (m->p_loss[0] && !meta_list(m->p_loss, g->p_loss, &g->n_loss))
        BAD(p_loss);
    else if (m->latency_steps[0] && !meta_list(m->latency_steps, g->latency_steps, &g->n_latency))
        BAD(latency_steps);
    else if (m->observer[0] && !meta_observers(m->observer, g))
        BAD(observer);
    else if (m->controller[0] && !meta_controllers(m->controller, g))
        BAD(controller);
    if (bad)
        return diag_set(d, CAV_ECONFLICT, path, 0, bad, "not a valid sweep sidecar value: '%.80s'",
                        bad_value);
#undef BAD
    return CAV_OK;
}

int sweep_file_expect(const char *csv_path, struct sweep_grid *g, char *plant, size_t plant_size,
                      bool *has_meta, struct diag *d)
{
    char mpath[RUN_DIR_PATH_MAX + 8];
    sweep_meta_path(mpath, sizeof mpath, csv_path);
    *has_meta = false;
    if (!safefile_exists(mpath))
        return CAV_OK;
    struct sweep_meta *m = malloc(sizeof *m);
    if (!m)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    int err = 0;
    int rc = sweep_meta_read(m, mpath, &err, d);
    if (rc == CAV_EPARSE)
        rc = CAV_ECONFLICT;
    if (rc == CAV_OK)
        rc = sweep_meta_validate(m, mpath, g, d);
    if (rc == CAV_OK) {
        snprintf(plant, plant_size, "%s", m->plant);
        *has_meta = true;
    }
    free(m);
    return rc;
}
