/*
 * scenario_write.c - a resolved scenario written out (scenario_write, for
 * DIR/params.ini: every key, with its meaning as a comment, reading back
 * to identical bits), its fingerprint (scenario_fingerprint: see
 * scenario_keys.c), the key list of `cavsim run --keys`
 * (scenario_print_keys), and what a file may not decide
 * (scenario_check_trust).
 */
#include "io/scenario_keys.h"

#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/diag.h"

/* Receives the lines of a resolved file; k is NULL for comments and
 * section headers, is_comment true for comments. */
typedef void (*emit_fn)(void *ctx, const struct key_def *k, bool is_comment, const char *line);

/* Whether k is an OMIT_DEFAULT key at its default value in s. */
static bool omitted(const struct key_def *k, const struct scenario *s,
                    const struct scenario *defaults)
{
    if (!(k->flags & OMIT_DEFAULT) || !defaults)
        return false;
    char a[1024], b[1024];
    skey_format_value(k, s, a, sizeof a);
    skey_format_value(k, defaults, b, sizeof b);
    return skey_ccount_if_list(k, s) == skey_ccount_if_list(k, defaults) && strcmp(a, b) == 0;
}

static void scenario_emit(const struct scenario *s, emit_fn emit, void *ctx)
{
    char line[1200], value[1024];
    struct scenario *defaults = malloc(sizeof *defaults);
    if (defaults) /* defensive: without it every key is written */
        scenario_defaults(defaults);
    emit(ctx, NULL, true, "; cavsim scenario: every parameter, resolved\n");
    /* comments of text from outside (a file name, --set values): escaped,
     * so that no control character or line break gets into the file */
    char text[1100];
    if (s->path[0]) {
        diag_escape(text, sizeof text, s->path);
        snprintf(line, sizeof line, "; read from: %s\n", text);
        emit(ctx, NULL, true, line);
    }
    if (s->overrides[0]) {
        diag_escape(text, sizeof text, s->overrides);
        snprintf(line, sizeof line, "; overrides: %s\n", text);
        emit(ctx, NULL, true, line);
    }
    const char *section = "";
    int order[SCENARIO_KEYS_MAX];
    int n = skey_file_order(order, SCENARIO_KEYS_MAX);
    struct key_def kb;
    for (int i = 0; i < n; i++) {
        const struct key_def *k = skey_get(order[i], &kb);
        if (omitted(k, s, defaults))
            continue; /* also its section's header, if no other key of it is written */
        if (strcmp(k->section, section) != 0) {
            section = k->section;
            snprintf(line, sizeof line, "\n[%s]\n", section);
            emit(ctx, NULL, false, line);
        }
        snprintf(line, sizeof line, "; %s\n", k->meaning);
        emit(ctx, NULL, true, line);
        if (k->type == KT_DLIST && skey_ccount(k, s) == 0) {
            /* an empty list is the key's absence: a comment, so the file reloads */
            snprintf(line, sizeof line, "; %s = (empty)\n", k->key);
            emit(ctx, NULL, true, line);
            continue;
        }
        skey_format_value(k, s, value, sizeof value);
        snprintf(line, sizeof line, "%s = %s\n", k->key, value);
        emit(ctx, k, false, line);
    }
    free(defaults);
}

struct write_ctx {
    FILE *f;
    bool failed;
};

/*
 * Lines of a written file stay well under inih's limit (INI_MAX_LINE, 200
 * bytes with the line end), so that the file always loads again: a longer
 * comment goes on as more comment lines, and a longer list as indented
 * continuation lines (inih's multi-line values), broken after a comma.
 */
#define WRITE_LINE_MAX 150

static void write_text(struct write_ctx *w, const char *text, size_t len)
{
    if (fwrite(text, 1, len, w->f) != len || fputc('\n', w->f) == EOF)
        w->failed = true;
}

static void write_emit(void *ctx, const struct key_def *k, bool is_comment, const char *line)
{
    struct write_ctx *w = ctx;
    size_t len = strcspn(line, "\n");
    if (len <= WRITE_LINE_MAX) {
        if (fputs(line, w->f) == EOF)
            w->failed = true;
        return;
    }
    if (is_comment || !k || !skey_is_list(k)) { /* a comment: "; " and the rest in pieces */
        const char *p = line + (line[0] == ';' ? 1 : 0);
        size_t left = len - (size_t)(p - line);
        while (left > 0 && !w->failed) {
            size_t n = left < WRITE_LINE_MAX - 4 ? left : WRITE_LINE_MAX - 4;
            if (fputs(";", w->f) == EOF)
                w->failed = true;
            write_text(w, p, n);
            p += n;
            left -= n;
        }
        return;
    }
    /* "key = a,b,c" -> "key = a,b" and "    c": break after a comma */
    const char *p = line, *end = line + len;
    bool first = true;
    while (p < end && !w->failed) {
        size_t room = WRITE_LINE_MAX - (first ? 0 : 4);
        const char *stop = end;
        if ((size_t)(end - p) > room) {
            stop = p + room;
            while (stop > p && stop[-1] != ',')
                stop--;
            if (stop == p) /* defensive: no comma to break at (items are short) */
                stop = p + room;
        }
        size_t n = (size_t)(stop - p);
        if (n > 0 && p[n - 1] == ',' && stop < end)
            n--; /* the comma is implied by the continuation */
        if (!first && fputs("    ", w->f) == EOF)
            w->failed = true;
        write_text(w, p, n);
        p = stop;
        first = false;
    }
}

/* Write s as a complete INI file (see scenario.h); numbers are written with
 * the fewest digits (15 to 17) that read back to the same double. */
int scenario_write(const struct scenario *s, FILE *f)
{
    struct write_ctx w = {f, false};
    scenario_emit(s, write_emit, &w);
    if (fflush(f) != 0 || ferror(f))
        w.failed = true;
    return w.failed ? CAV_EIO : CAV_OK;
}

static void hash_emit(void *ctx, const struct key_def *k, bool is_comment, const char *line)
{
    unsigned long long *h = ctx;
    if (is_comment)
        return;
    if (k && ((strcmp(k->section, "run") == 0 &&
               (strcmp(k->key, "seed") == 0 || strcmp(k->key, "max_output_mb") == 0)) ||
              (strcmp(k->section, "sweep") == 0 && strcmp(k->key, "runs") == 0)))
        return;
    for (const unsigned char *p = (const unsigned char *)line; *p; p++) {
        *h ^= *p;
        *h *= 1099511628211ULL; /* FNV-1a 64 prime */
    }
}

/* FNV-1a 64 of the written file minus comments, seed and runs (see the
 * file comment). */
unsigned long long scenario_fingerprint(const struct scenario *s)
{
    unsigned long long h = 14695981039346656037ULL; /* FNV-1a 64 offset basis */
    scenario_emit(s, hash_emit, &h);
    return h;
}

/* The key table for `cavsim run --help`. */
void scenario_print_keys(FILE *f)
{
    fprintf(f, "Scenario keys (a missing key takes the default):\n\n");
    fprintf(f, "%-10s %-17s %-34s %-14s %s\n", "section", "key", "default", "range", "meaning");
    struct scenario *defaults = malloc(sizeof *defaults);
    if (!defaults)
        return; /* defensive: help text only */
    scenario_defaults(defaults);
    int order[SCENARIO_KEYS_MAX];
    int n = skey_file_order(order, SCENARIO_KEYS_MAX);
    struct key_def kb;
    for (int i = 0; i < n; i++) {
        const struct key_def *k = skey_get(order[i], &kb);
        char sec[32], r[64], v[256];
        snprintf(sec, sizeof sec, "[%s]", k->section);
        skey_range_text(k, r, sizeof r);
        skey_format_value(k, defaults, v, sizeof v);
        fprintf(f, "%-10s %-17s %-34s %-14s %s\n", sec, k->key, v, r, k->meaning);
    }
    free(defaults);
    fprintf(f,
            "\nAlso: sigma < p_jam; l/L and t_sim/T whole numbers; T*V <= L and T*W <= L (CFL);\n"
            "sigma_b < sigma; u_min_kmh <= v_kmh; q0_vehh < v_kmh*sigma;\n"
            "sigma < wave_detect_rho <= p_jam;\n"
            "waves_min <= waves_max; wave_start_max_h <= duration_h;\n"
            "sigma < wave_rho_c_min <= wave_rho_c_max <= p_jam;\n"
            "wave_spill_min_s <= wave_spill_max_s; p_probe + p_actuator <= 1.\n"
            "Lists are comma separated.  --set key=value overrides a key; a bare\n"
            "gap_km/p_probe/p_actuator is the [cavs] value, sweep.gap_km etc. the list.\n");
}

int scenario_check_trust(const struct scenario *s, struct diag *d)
{
    int i = skey_find_id("max_output_mb");
    assert(i >= 0);
    if (s->set_at[i] > 0 && s->p.max_output_mb > PARAMS_MAX_OUTPUT_MB)
        return diag_set(d, CAV_EINVAL, s->path, s->set_at[i], "max_output_mb",
                        "a file may lower the output limit, not raise it above %g MB (type "
                        "--set max_output_mb=%g to allow %g MB)",
                        PARAMS_MAX_OUTPUT_MB, s->p.max_output_mb, s->p.max_output_mb);
    return CAV_OK;
}
