/*
 * scenario_load.c - reading a scenario file (scenario_load), and the
 * consistency check of a whole scenario (scenario_check) that loading and
 * overriding end with.
 *
 * Files are parsed with libinih.  Its handler is not told line numbers, so
 * the file is fed through ini_parse_stream() with our own line reader that
 * counts lines; the line each key was set on is remembered so that a later
 * consistency failure (params_check, which only names a key) can point at
 * it.  The first error stops the parse; diagnostics are "file:line: key:
 * reason" and nothing is printed here.
 */
#include "io/scenario_keys.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "control/controller.h"
#include "core/corridor.h"
#include "util/safefile.h"

/* ---- checking -------------------------------------------------------- */

/* Where key i of s was set, as a diagnostic says it: "x.ini:3", "--set",
 * "default". */
static void where_text(const struct scenario *s, int i, char *buf, size_t size)
{
    long at = s->set_at[i];
    if (at == SCENARIO_SET_BY_OPTION)
        snprintf(buf, size, "--set");
    else if (at > 0)
        snprintf(buf, size, "%s:%ld", s->path, at);
    else
        snprintf(buf, size, "default");
}

/*
 * A failed consistency check on key `field` (also depending on the keys
 * of the comma-separated list `related`): the diagnostic names field and
 * where it and each related key were set, and points at the place of the
 * last of them set (--set if an override set one, else the file's line).
 */
static int check_failed(const struct scenario *s, int rc, const char *field, const char *related,
                        const char *reason, struct diag *d)
{
    int keys[8], n = 0;
    int i = skey_find_id(field);
    if (i >= 0)
        keys[n++] = i;
    for (const char *p = related; *p && n < 8;) {
        char name[64];
        size_t len = strcspn(p, ",");
        snprintf(name, sizeof name, "%.*s", (int)(len < sizeof name ? len : sizeof name - 1), p);
        int j = skey_find_id(name);
        if (j >= 0)
            keys[n++] = j;
        p += len;
        if (*p == ',')
            p++;
    }
    char where[512] = "";
    size_t used = 0;
    long line = 0;
    bool by_option = false;
    struct key_def kb;
    for (int k = 0; k < n && used < sizeof where; k++) {
        char w[300];
        where_text(s, keys[k], w, sizeof w);
        used += (size_t)snprintf(where + used, sizeof where - used, "%s%s: %s", k ? ", " : "",
                                 skey_get(keys[k], &kb)->id, w);
        if (s->set_at[keys[k]] == SCENARIO_SET_BY_OPTION)
            by_option = true;
        else if (s->set_at[keys[k]] > line)
            line = s->set_at[keys[k]];
    }
    const char *file = by_option ? "--set" : s->path;
    return diag_set(d, rc, file, by_option ? 0 : line, field, "%s (set: %s)", reason, where);
}

/* The keys of field's controller other than field that reason names (a
 * controller's check names the keys it compares), comma-separated. */
static void related_in_reason(const char *field, const char *reason, char *buf, size_t size)
{
    const struct controller_ops *ops;
    int k;
    size_t used = 0;
    buf[0] = '\0';
    if (!controller_key_find(field, &ops, &k))
        return;
    for (int j = 0; j < ops->n_keys && used < size; j++) {
        const char *id = controller_key_id(&ops->keys[j]);
        if (j != k && strstr(reason, id))
            used += (size_t)snprintf(buf + used, size - used, "%s%s", used ? "," : "", id);
    }
}

/* Whether a and b hold the same value of every parameter (IN_PARAMS key). */
static bool same_params(const struct scenario *a, const struct scenario *b)
{
    char va[1024], vb[1024];
    struct key_def kb;
    for (int i = 0; i < skey_total(); i++) {
        const struct key_def *k = skey_get(i, &kb);
        if (!k || k->home != IN_PARAMS)
            continue;
        skey_format_value(k, a, va, sizeof va);
        skey_format_value(k, b, vb, sizeof vb);
        if (strcmp(va, vb) != 0)
            return false;
    }
    return true;
}

/*
 * Every controller variant of the sweep valid, and no two of them the same
 * arm: compared by their resolved parameters ("paper" and
 * "paper+reserve_below=0" at its default, "=2" and "=2.0" are one arm),
 * a duplicate refused, naming both.
 */
static int check_variants(const struct scenario *s, struct diag *d)
{
    int n = s->grid.n_controller, rc = CAV_OK;
    if (n == 0)
        return CAV_OK;
    struct scenario *v = malloc((size_t)n * sizeof *v);
    struct diag pd;
    diag_clear(&pd);
    if (!v)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    for (int i = 0; i < n && rc == CAV_OK; i++) {
        rc = scenario_variant_scenario(s, s->grid.controller[i], &v[i], &pd);
        if (rc != CAV_OK) {
            rc = check_failed(s, rc, "sweep.controller", "", pd.reason, d);
            break;
        }
        for (int j = 0; j < i && rc == CAV_OK; j++)
            if (same_params(&v[i], &v[j])) {
                char reason[256];
                snprintf(reason, sizeof reason,
                         "variants '%s' and '%s' are the same arm (every parameter equal): list it "
                         "once",
                         s->grid.controller[j], s->grid.controller[i]);
                rc = check_failed(s, CAV_EINVAL, "sweep.controller", "", reason, d);
            }
    }
    free(v);
    return rc;
}

/*
 * Consistency of the whole scenario: params_check(), corridor_check() and
 * the grid's own relation.  A failure names the keys involved and where each was set
 * (s->set_at).
 */
int scenario_check(struct scenario *s, struct diag *d)
{
    struct diag pd;
    diag_clear(&pd);
    int rc = params_check(&s->p, &pd);
    if (rc == CAV_OK)
        rc = corridor_check(&s->p, s->p.n_cells, &pd);
    if (rc != CAV_OK)
        return check_failed(s, rc, pd.field, params_check_related(pd.field), pd.reason, d);
    if ((rc = controller_params_check(&s->p, &pd)) != CAV_OK) {
        char related[256];
        related_in_reason(pd.field, pd.reason, related, sizeof related);
        return check_failed(s, rc, pd.field, related, pd.reason, d);
    }
    for (int i = 0; corridor_active(&s->p) && i < s->grid.n_observer; i++)
        if (s->grid.observer[i] != OBSERVER_PAPER)
            return check_failed(s, CAV_EINVAL, "sweep.observer", "",
                                "only the paper's observer models a corridor (its ramps and lanes)",
                                d);
    if ((rc = check_variants(s, d)) != CAV_OK)
        return rc;
    const struct sweep_grid *g = &s->grid;
    double pp = 0, pa = 0;
    for (int i = 0; i < g->n_probe; i++)
        pp = fmax(pp, g->p_probe[i]);
    for (int i = 0; i < g->n_actuator; i++)
        pa = fmax(pa, g->p_actuator[i]);
    for (int i = 0; i < g->n_latency; i++)
        if (g->latency_steps[i] != floor(g->latency_steps[i])) {
            char reason[128];
            snprintf(reason, sizeof reason,
                     "sweep.latency_steps (%g) must be a whole number of steps",
                     g->latency_steps[i]);
            return check_failed(s, CAV_EINVAL, "sweep.latency_steps", "", reason, d);
        }
    if (pp + pa > 1.0 + 1e-9) {
        char reason[128];
        snprintf(reason, sizeof reason, "largest p_probe + largest p_actuator = %g + %g exceeds 1",
                 pp, pa);
        return check_failed(s, CAV_EINVAL, "sweep.p_probe", "sweep.p_actuator", reason, d);
    }
    return CAV_OK;
}

/* ---- loading ----------------------------------------------------------- */

struct load_ctx {
    struct scenario *s;
    const char *path;
    FILE *f;
    long line;         /* line of the text last handed to inih */
    bool continuation; /* that line is indented: inih continues the last key */
    int last_key;      /* key of the last key line, -1 if none */
    char list[4096];   /* a list key's text so far, over its continuation lines */
    int pending;       /* key whose list ends in a comma, checked when it ends; -1 */
    long pending_line; /* line of that comma */
    int rc;            /* first error, CAV_OK if none */
    struct diag err;
};

/* A section header line "[name]" must have nothing but a comment after it
 * (inih ignores the rest).  line is the text, without its line end. */
static bool section_line_ok(const char *line)
{
    while (*line == ' ' || *line == '\t')
        line++;
    if (*line != '[')
        return true;
    const char *close = strchr(line, ']');
    if (!close)
        return true; /* inih reports the missing ']' */
    for (const char *p = close + 1; *p; p++) {
        if (*p == ';' || *p == '#')
            return true;
        if (*p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
            return false;
    }
    return true;
}

/*
 * ini_reader: one line into str (at most num - 1 bytes with its '\n'),
 * counting lines.  A NUL byte or another control character (all but tab
 * and CR) is not text, a line that does not fit is too long, and a section
 * header with text after it is refused: each an error naming the line.
 */
static char *load_reader(char *str, int num, void *stream)
{
    struct load_ctx *c = stream;
    if (c->rc != CAV_OK)
        return NULL; /* stop at the first error */
    long line = c->line + 1;
    int n = 0, ch = EOF;
    while ((ch = getc(c->f)) != EOF) {
        if (ch == '\n') {
            str[n++] = '\n';
            break;
        }
        if (ch == '\0' || (ch < 0x20 && ch != '\t' && ch != '\r') || ch == 0x7f) {
            c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL,
                             ch == '\0' ? "a NUL byte: not a text file"
                                        : "control character 0x%02x: not a text file",
                             ch);
            return NULL;
        }
        if (n >= num - 2) {
            c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL,
                             "line longer than %d characters", num - 2);
            return NULL;
        }
        str[n++] = (char)ch;
    }
    if (n == 0)
        return NULL; /* end of file */
    str[n] = '\0';
    c->line = line;
    c->continuation = str[0] == ' ' || str[0] == '\t';
    if (!section_line_ok(str)) {
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, line, NULL, "text after the section header");
        return NULL;
    }
    return str;
}

/* Key i's list text so far (c->list) checked and set; if it ends in a
 * comma ("paper," before an indented "jad"), only when the list ends. */
static int take_list(struct load_ctx *c, int i)
{
    size_t len = strlen(c->list);
    if (len > 0 && c->list[len - 1] == ',') {
        c->pending = i;
        c->pending_line = c->line;
        return CAV_OK;
    }
    c->pending = -1;
    struct where w = {c->path, c->line};
    struct key_def kb;
    return skey_set_value(skey_get(i, &kb), c->s, c->list, w, &c->err);
}

/* The list left open by a comma, now that it has ended: checked as it is. */
static int end_pending_list(struct load_ctx *c)
{
    int i = c->pending;
    if (i < 0)
        return CAV_OK;
    c->pending = -1;
    struct where w = {c->path, c->pending_line};
    struct key_def kb;
    return skey_set_value(skey_get(i, &kb), c->s, c->list, w, &c->err);
}

/* "unknown key" naming where it was found and where it belongs, if anywhere. */
static int unknown_key(struct load_ctx *c, const char *section, const char *name)
{
    bool section_known = false;
    const char *home = NULL;
    struct key_def kb;
    for (int j = 0; j < skey_total(); j++) {
        const struct key_def *k = skey_get(j, &kb);
        if (k && strcmp(k->section, section) == 0)
            section_known = true;
        if (k && strcmp(k->key, name) == 0 && !home)
            home = k->section;
    }
    char where[96];
    if (section[0] == '\0')
        snprintf(where, sizeof where, "outside any section");
    else if (!section_known)
        snprintf(where, sizeof where, "in unknown section [%.60s]", section);
    else
        snprintf(where, sizeof where, "in [%.60s]", section);
    if (home)
        return diag_set(&c->err, CAV_EPARSE, c->path, c->line, name,
                        "unknown key %s (it belongs in [%s])", where, home);
    return diag_set(&c->err, CAV_EPARSE, c->path, c->line, name, "unknown key %s", where);
}

/* An indented line after key i: more values of a list, else an error. */
static int continue_key(struct load_ctx *c, int i, const char *value)
{
    struct key_def kb;
    const struct key_def *k = skey_get(i, &kb);
    if (!skey_is_list(k) || c->last_key != i)
        return diag_set(&c->err, CAV_EPARSE, c->path, c->line, k->id,
                        "an indented line continues a list, and %s is not one (to set another "
                        "key, do not indent it)",
                        k->id);
    size_t used = strlen(c->list);
    if (used + 1 + strlen(value) >= sizeof c->list)
        return diag_set(&c->err, CAV_EINVAL, c->path, c->line, k->id, "list too long");
    bool comma = used == 0 || c->list[used - 1] == ',';
    snprintf(c->list + used, sizeof c->list - used, "%s%s", comma ? "" : ",", value);
    return take_list(c, i);
}

static int load_handler(void *user, const char *section, const char *name, const char *value)
{
    struct load_ctx *c = user;
    if (c->rc != CAV_OK)
        return 0;
    int i = skey_find(section, name);
    if (i < 0) {
        c->rc = unknown_key(c, section, name);
        return 0;
    }
    struct key_def kb;
    const struct key_def *k = skey_get(i, &kb);
    if (c->continuation && c->s->set_at[i] != 0) {
        c->rc = continue_key(c, i, value);
        return c->rc == CAV_OK;
    }
    if ((c->rc = end_pending_list(c)) != CAV_OK)
        return 0;
    if (c->s->set_at[i] != 0) {
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, c->line, k->id,
                         "repeated key (first set on line %ld)", c->s->set_at[i]);
        return 0;
    }
    snprintf(c->list, sizeof c->list, "%s", value);
    if (skey_is_list(k))
        c->rc = take_list(c, i);
    else
        c->rc = skey_set_value(k, c->s, value, (struct where){c->path, c->line}, &c->err);
    if (c->rc != CAV_OK)
        return 0;
    c->s->set_at[i] = c->line;
    c->last_key = i;
    return 1;
}

int scenario_load_stream(struct scenario *s, const char *path, FILE *f, struct diag *d)
{
    struct load_ctx *c = calloc(1, sizeof *c);
    struct scenario *tmp = malloc(sizeof *tmp);
    int rc = CAV_OK;
    if (!c || !tmp) {
        rc = diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory");
        goto out;
    }
    scenario_defaults(tmp);
    snprintf(tmp->path, sizeof tmp->path, "%s", path);
    c->s = tmp;
    c->path = path;
    c->f = f;
    c->last_key = -1;
    c->pending = -1;
    int ret = ini_parse_stream(load_reader, c, load_handler, c);
    if (c->rc == CAV_OK)
        c->rc = end_pending_list(c); /* a list ending in a comma at the end of the file */
    if (ferror(f)) {
        rc = diag_set(d, CAV_EIO, path, 0, NULL, "read error");
        goto out;
    }
    if (ret > 0 && (c->rc == CAV_OK || ret < c->err.line)) {
        rc = diag_set(d, CAV_EPARSE, path, ret, NULL,
                      "syntax error: expected [section] or key = value");
        goto out;
    }
    if (c->rc != CAV_OK) {
        rc = c->rc;
        if (d)
            *d = c->err;
        goto out;
    }
    if ((rc = scenario_check(tmp, d)) == CAV_OK)
        *s = *tmp;
out:
    free(c);
    free(tmp);
    return rc;
}

/*
 * Read and check path into s (see scenario.h).  Keys absent from the file
 * keep their defaults; s->overrides is "".  On error s is unchanged.
 */
int scenario_load(struct scenario *s, const char *path, struct diag *d)
{
    int fd = safefile_open_read(path, d); /* a FIFO or a directory: refused, never waited on */
    if (fd < 0)
        return fd;
    FILE *f = fdopen(fd, "r");
    if (!f) {
        int e = errno;
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(e));
    }
    int rc = scenario_load_stream(s, path, f, d);
    fclose(f);
    return rc;
}
