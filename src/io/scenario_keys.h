/*
 * scenario_keys.h - inside the scenario reader (src/io/scenario_*.c only;
 * the public side is scenario.h): the table of every key and what the
 * files of the reader share.
 *
 * The reader is split by concern, one file each:
 *   scenario_keys.c      the key table (section, key, type, home, default,
 *                        range, meaning) and lookups by name
 *   scenario_values.c    one value's text <-> its field: parsing, range
 *                        checks, formatting; every key's default
 *   scenario_load.c      a file through libinih, line by line, and the
 *                        consistency check of a whole scenario
 *   scenario_override.c  --set key=value, and a sweep's controller variants
 *   scenario_write.c     a resolved file (params.ini), its fingerprint, the
 *                        key list of --keys, the trust check
 * scenario_keys.c opens with what the table drives, how a key is named
 * in an override, what the fingerprint covers and what a file may not set.
 */
#ifndef CAVSIM_SCENARIO_KEYS_H
#define CAVSIM_SCENARIO_KEYS_H

#include <stdbool.h>
#include <stddef.h>

#include "io/scenario.h"

enum key_type {
    KT_DOUBLE,     /* double                                        */
    KT_INT,        /* int                                           */
    KT_U64,        /* uint64_t                                      */
    KT_STRING,     /* char[PARAMS_NAME_MAX]                         */
    KT_CONTROLLER, /* char[PARAMS_NAME_MAX], a name controller_find knows */
    KT_DLIST,      /* double[SWEEP_MAX_VALUES] with an int count     */
    KT_CASES,      /* enum control_case[CASE_COUNT] with an int count */
    KT_OBSLIST,    /* int[OBSERVER_COUNT] (enum observer_kind) with an int count */
    KT_CTLLIST,    /* char[SWEEP_MAX_CONTROLLERS][SWEEP_CONTROLLER_NAME] with an int count */
    KT_CKEYS       /* no key: where the keys of controller `section` go (NULL: the others) */
};

enum key_home { IN_PARAMS, IN_GRID };

/* flags */
#define MIN_OPEN 1u /* the range excludes min */
#define MAX_OPEN 2u /* the range excludes max */
#define OMIT_DEFAULT                                                                               \
    4u /* written (and fingerprinted) only when not at its default,                                \
          so files of the time before the key stay byte-identical */

struct key_def {
    const char *section;
    const char *key;
    const char *id; /* unique name in overrides and diagnostics */
    enum key_type type;
    enum key_home home;
    size_t off;       /* offset of the value (of the array for lists) */
    size_t count_off; /* lists: offset of the int element count       */
    const char *def;  /* grid keys: default, spelt as in a file; params
                         keys: NULL, the default is params_default()'s */
    double min, max;  /* range of the value (of each element); strings: length */
    unsigned flags;
    const char *meaning; /* one line, with units                         */
};

/* Where an error is reported: file and line of the value being set. */
struct where {
    const char *file;
    long line;
};

/* ---- scenario_keys.c ---- */
/*
 * Every key: the table's (scenario_keys.c), then every registered
 * controller's own (controller.h), as one index 0..skey_total() - 1 (the
 * index of struct scenario's set_at[]).  skey_get gives key i (the table's
 * entry, or a controller's key described in *buf), NULL for an index
 * that is no key (a marker of where controllers' keys go).
 */
int skey_total(void);
const struct key_def *skey_get(int i, struct key_def *buf);
/* The indices of every key in the order a written file and --keys list
 * them, into order[max]; returns their count. */
int skey_file_order(int *order, int max);
int skey_find(const char *section, const char *key); /* index, or -1 */
int skey_find_id(const char *id);                    /* index, or -1 */
/* Whether id is a key of the table (not a controller's): for the registry. */
bool skey_is_core_id(const char *id);
/* Describe k's range in buf: "> 0", "[0, 1)", ">= 0", "any". */
void skey_range_text(const struct key_def *k, char *buf, size_t size);
bool skey_is_list(const struct key_def *k);

/* ---- scenario_values.c ---- */
void *skey_ptr(const struct key_def *k, struct scenario *s);
const void *skey_cptr(const struct key_def *k, const struct scenario *s);
int *skey_count(const struct key_def *k, struct scenario *s);
int skey_ccount(const struct key_def *k, const struct scenario *s);
/* The element count of a list key, 0 for a scalar. */
int skey_ccount_if_list(const struct key_def *k, const struct scenario *s);
/*
 * Parse text as the value of key k and store it in s.  Returns CAV_OK,
 * CAV_EPARSE (missing value, not a number) or CAV_EINVAL (out of range),
 * with d naming w and k->id.  On error s is unchanged.
 */
int skey_set_value(const struct key_def *k, struct scenario *s, const char *text, struct where w,
                   struct diag *d);
/* k's value in s as it is written in a file. */
void skey_format_value(const struct key_def *k, const struct scenario *s, char *buf, size_t size);
/* Fill s with every key's default. */
void scenario_defaults(struct scenario *s);

/* ---- scenario_load.c ---- */
/*
 * Consistency of the whole scenario: params_check(), corridor_check() and
 * the grid's own relation.  A failure names the keys involved and where each was set
 * (s->set_at).
 */
int scenario_check(struct scenario *s, struct diag *d);

/* ---- scenario_override.c ---- */
/* s under controller variant `variant` into *out (the whole scenario,
 * checked, its grid without controllers); the failure's reason says which
 * setting is wrong. */
int scenario_variant_scenario(const struct scenario *s, const char *variant, struct scenario *out,
                              struct diag *d);
/* s's parameters under controller variant `variant`, the whole set
 * checked; the failure's reason says which setting is wrong. */
int scenario_variant_params(const struct scenario *s, const char *variant, struct params *out,
                            struct diag *d);

#endif
