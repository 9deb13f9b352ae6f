/*
 * controller_registry.c - the controllers by name (controller.h, "the
 * registry"): the built-in ones, those registered at run time, where each
 * one's parameter block lives in struct params, and the keys of all of them.
 *
 * The one process-wide table of cavsim (SQLite's VFS list is the model):
 * entries[] is filled once with the built-in controllers (pthread_once),
 * then appended to by controller_register under `lock`.  An entry is
 * complete before n_entries is raised (a release store), and an entry is
 * never changed or removed afterwards, so a reader that loads n_entries
 * (acquire) reads only complete entries and takes no lock.
 *
 * Blocks: entry i's block is at entries[i].off in params.controller_blocks,
 * 16-byte aligned, in registry order; the built-in ones come first, so
 * their places do not depend on what is registered later.
 */
#include "control/controller.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

struct entry {
    const struct controller_ops *ops;
    size_t off;    /* of its block in params.controller_blocks */
    int first_key; /* its first key in the list of every controller's */
};

static struct entry entries[CONTROLLER_MAX];
static atomic_int n_entries;
static size_t blocks_used; /* bytes of controller_blocks taken (under lock) */
static int keys_used;      /* keys of every entry (under lock) */
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_once_t builtins_once = PTHREAD_ONCE_INIT;

/* The order of the built-in controllers: help, --keys and the outputs list
 * them so. */
static const struct controller_ops *const builtin[] = {
    &controller_paper_ops,  &controller_jad_ops, &controller_followerstopper_ops,
    &controller_pi_sat_ops, &controller_vsl_ops, &controller_mpc_ops,
    &controller_oracle_ops,
};

static int add_locked(const struct controller_ops *ops, bool (*taken)(const char *),
                      struct diag *d);

static void register_builtins(void)
{
    pthread_mutex_lock(&lock);
    for (size_t i = 0; i < sizeof builtin / sizeof builtin[0]; i++) {
        int rc = add_locked(builtin[i], NULL, NULL);
        (void)rc; /* the built-in tables are valid (test_controller_ops) */
    }
    pthread_mutex_unlock(&lock);
}

static int count(void)
{
    pthread_once(&builtins_once, register_builtins);
    return atomic_load_explicit(&n_entries, memory_order_acquire);
}

int controller_count(void)
{
    return count();
}

const struct controller_ops *controller_at(int i)
{
    return i >= 0 && i < count() ? entries[i].ops : NULL;
}

const struct controller_ops *controller_find(const char *name)
{
    int n = count();
    for (int i = 0; name && i < n; i++)
        if (strcmp(entries[i].ops->name, name) == 0)
            return entries[i].ops;
    return NULL;
}

int controller_index(const struct controller_ops *ops)
{
    int n = count();
    for (int i = 0; i < n; i++)
        if (entries[i].ops == ops)
            return i;
    return -1;
}

const char *controller_key_id(const struct controller_key *key)
{
    return key->id ? key->id : key->key;
}

/* ---- registering ----------------------------------------------------- */

/* A name of [a-z0-9_], 1 to max - 1 characters. */
static bool plain_name(const char *s, size_t max)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= max)
        return false;
    for (size_t i = 0; i < n; i++)
        if (!(islower((unsigned char)s[i]) || isdigit((unsigned char)s[i]) || s[i] == '_'))
            return false;
    return true;
}

static bool key_id_registered(const char *id)
{
    int n = atomic_load_explicit(&n_entries, memory_order_relaxed);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < entries[i].ops->n_keys; k++)
            if (strcmp(controller_key_id(&entries[i].ops->keys[k]), id) == 0)
                return true;
    return false;
}

static bool in_range(const struct controller_key *k, double v)
{
    bool lo = (k->flags & CONTROLLER_KEY_MIN_OPEN) ? v > k->min : v >= k->min;
    bool hi = (k->flags & CONTROLLER_KEY_MAX_OPEN) ? v < k->max : v <= k->max;
    return lo && hi && !isnan(v);
}

/* Key k of ops: a plain id not taken, inside the block, aligned, its
 * default in its range. */
static int check_key(const struct controller_ops *ops, int k, bool (*taken)(const char *),
                     struct diag *d)
{
    const struct controller_key *key = &ops->keys[k];
    const char *id = key->key ? controller_key_id(key) : NULL;
    size_t size = key->type == CONTROLLER_KEY_INT ? sizeof(int) : sizeof(double);
    if (!id || !plain_name(key->key, 64) || !plain_name(id, 64))
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': key %d has no plain name ([a-z0-9_])", ops->name, k);
    for (int j = 0; j < k; j++)
        if (strcmp(controller_key_id(&ops->keys[j]), id) == 0 ||
            strcmp(ops->keys[j].key, key->key) == 0)
            return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                            "controller '%s': key '%s' listed twice", ops->name, id);
    if ((taken && taken(id)) || key_id_registered(id))
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': key '%s' is already a scenario key", ops->name, id);
    if ((key->type != CONTROLLER_KEY_DOUBLE && key->type != CONTROLLER_KEY_INT) ||
        key->off % size != 0 || key->off + size > ops->block_size)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': key '%s' is not an aligned double or int inside its "
                        "block of %zu bytes",
                        ops->name, id, ops->block_size);
    if (!in_range(key, key->def) ||
        (key->type == CONTROLLER_KEY_INT && key->def != floor(key->def)))
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': the default of '%s' (%g) is out of its range", ops->name,
                        id, key->def);
    if (!key->help || !key->unit)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': key '%s' has no help or unit text", ops->name, id);
    return CAV_OK;
}

static int add_locked(const struct controller_ops *ops, bool (*taken)(const char *), struct diag *d)
{
    int n = atomic_load_explicit(&n_entries, memory_order_relaxed);
    if (!ops || !plain_name(ops->name, CONTROLLER_NAME_MAX) || !ops->open || !ops->step ||
        !ops->close)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "a controller needs a name of [a-z0-9_] (1 to %d characters), open, step "
                        "and close",
                        CONTROLLER_NAME_MAX - 1);
    for (int i = 0; i < n; i++)
        if (strcmp(entries[i].ops->name, ops->name) == 0)
            return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                            "a controller named '%s' is already registered", ops->name);
    if (ops->n_keys < 0 || (ops->n_keys > 0 && !ops->keys) ||
        ops->block_size > CONTROLLER_BLOCK_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "controller '%s': a key table of %d and a block of at most %d bytes",
                        ops->name, ops->n_keys, CONTROLLER_BLOCK_MAX);
    for (int k = 0; k < ops->n_keys; k++) {
        int rc = check_key(ops, k, taken, d);
        if (rc != CAV_OK)
            return rc;
    }
    size_t off = (blocks_used + 15u) & ~(size_t)15u;
    if (n == CONTROLLER_MAX || keys_used + ops->n_keys > CONTROLLER_KEYS_MAX ||
        off + ops->block_size > PARAMS_CONTROLLER_BYTES)
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller",
                        "controller '%s': no room left (%d controllers, %d keys, %d bytes of "
                        "blocks at most)",
                        ops->name, CONTROLLER_MAX, CONTROLLER_KEYS_MAX, PARAMS_CONTROLLER_BYTES);
    entries[n].ops = ops;
    entries[n].off = off;
    entries[n].first_key = keys_used;
    blocks_used = off + ops->block_size;
    keys_used += ops->n_keys;
    atomic_store_explicit(&n_entries, n + 1, memory_order_release);
    return CAV_OK;
}

int controller_register(const struct controller_ops *ops, bool (*taken)(const char *id),
                        struct diag *d)
{
    count(); /* the built-in ones first */
    pthread_mutex_lock(&lock);
    int rc = add_locked(ops, taken, d);
    pthread_mutex_unlock(&lock);
    return rc;
}

/* ---- blocks ---------------------------------------------------------- */

const void *controller_block(const struct params *p, const struct controller_ops *ops)
{
    int i = controller_index(ops);
    if (i < 0 || (i >= p->n_controller_blocks && ops->block_size > 0))
        return NULL; /* a controller without keys needs no block filled */
    return p->controller_blocks + entries[i].off;
}

void *controller_block_mut(struct params *p, const struct controller_ops *ops)
{
    int i = controller_index(ops);
    if (i < 0 || i >= p->n_controller_blocks)
        return NULL;
    return p->controller_blocks + entries[i].off;
}

double controller_key_get(const struct params *p, const struct controller_ops *ops, int k)
{
    const unsigned char *b = controller_block(p, ops);
    const struct controller_key *key = &ops->keys[k];
    if (!b)
        return key->def;
    if (key->type == CONTROLLER_KEY_INT)
        return *(const int *)(const void *)(b + key->off);
    return *(const double *)(const void *)(b + key->off);
}

static void set_in_block(unsigned char *b, const struct controller_key *key, double v)
{
    if (key->type == CONTROLLER_KEY_INT)
        *(int *)(void *)(b + key->off) = (int)v;
    else
        *(double *)(void *)(b + key->off) = v;
}

void controller_key_set(struct params *p, const struct controller_ops *ops, int k, double v)
{
    unsigned char *b = controller_block_mut(p, ops);
    if (b)
        set_in_block(b, &ops->keys[k], v);
}

void controller_params_default(struct params *p)
{
    int n = count();
    memset(p->controller_blocks, 0, sizeof p->controller_blocks);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < entries[i].ops->n_keys; k++)
            set_in_block(p->controller_blocks + entries[i].off, &entries[i].ops->keys[k],
                         entries[i].ops->keys[k].def);
    p->n_controller_blocks = n;
}

int controller_params_check(const struct params *p, struct diag *d)
{
    int n = count();
    for (int i = 0; i < n && i < p->n_controller_blocks; i++) {
        const struct controller_ops *ops = entries[i].ops;
        int rc = ops->check ? ops->check(ops, p, p->controller_blocks + entries[i].off, d) : CAV_OK;
        if (rc != CAV_OK)
            return rc;
    }
    return CAV_OK;
}

bool controller_key_find(const char *id, const struct controller_ops **ops, int *k)
{
    int n = count();
    for (int i = 0; id && i < n; i++)
        for (int j = 0; j < entries[i].ops->n_keys; j++)
            if (strcmp(controller_key_id(&entries[i].ops->keys[j]), id) == 0) {
                *ops = entries[i].ops;
                *k = j;
                return true;
            }
    return false;
}

int controller_key_total(void)
{
    int n = count();
    return n > 0 ? entries[n - 1].first_key + entries[n - 1].ops->n_keys : 0;
}

bool controller_key_at(int flat, const struct controller_ops **ops, int *k, size_t *params_off)
{
    int n = count();
    for (int i = 0; flat >= 0 && i < n; i++) {
        const struct entry *e = &entries[i];
        if (flat < e->first_key + e->ops->n_keys) {
            *ops = e->ops;
            *k = flat - e->first_key;
            *params_off =
                offsetof(struct params, controller_blocks) + e->off + e->ops->keys[*k].off;
            return true;
        }
    }
    return false;
}

int controller_key_first(const struct controller_ops *ops)
{
    int i = controller_index(ops);
    return i < 0 ? -1 : entries[i].first_key;
}

/* ---- names and variants ---------------------------------------------- */

const struct controller_ops *controller_find_variant(const char *variant)
{
    if (!variant || strlen(variant) >= CONTROLLER_VARIANT_MAX)
        return NULL;
    char name[CONTROLLER_VARIANT_MAX];
    size_t n = strcspn(variant, "+");
    memcpy(name, variant, n);
    name[n] = '\0';
    for (const char *part = variant + n; *part == '+'; part += n) {
        part++;
        n = strcspn(part, "+");
        const char *eq = memchr(part, '=', n);
        if (!eq || eq == part || eq == part + n - 1)
            return NULL;
    }
    return controller_find(name);
}

void controller_names(char *buf, size_t size)
{
    size_t used = 0;
    int n = count();
    if (size == 0)
        return;
    buf[0] = '\0';
    for (int k = 0; k < n && used < size; k++) {
        int w = snprintf(buf + used, size - used, "%s%s", k ? ", " : "", entries[k].ops->name);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}
