/*
 * controller.h - actuator speeds that dissipate stop-and-go waves
 * (paper Sec. III, eq. um), with the guards a microscopic plant needs.
 *
 * Actuators are taken downstream first.  Each focuses on the first wave
 * downstream of it (head cell > its cell): a tracked wave, or the queue
 * behind a controlled actuator further downstream, which counts as a wave
 * with rho_d = rho_b(u), lambda_d = u, z = y.  Its speed is eq. (um) with
 * rho_bar the mean of rho_hat from its cell to the head cell, generalised
 * to the passing flow measured on the plant (params_pass_flow); when that
 * falls below u_min it drives at u_min and the next actuator upstream
 * takes over the same wave.  An actuator with no wave ahead drives at V.
 *
 * Guards (docs/MODEL.md section 7; each off at 0 in the scenario):
 *   - guard_entry_km: no command close to x = 0, where a slow actuator
 *     blocks the insertion of new vehicles;
 *   - release_at_tail: an actuator that cannot dissolve its wave (u_min
 *     reached) and has reached the jam's tail is released and the wave
 *     handed upstream: it neither crawls through the jam nor leaves its
 *     head as a bottleneck;
 *   - release_timeout_s, release_free_steps: an actuator commanded for
 *     too long, or whose road ahead (up to its wave's head) was free
 *     wherever it was measured for a number of steps in a row, is released
 *     from that wave whatever the estimate says: a stale estimate cannot
 *     hold the road closed.  These need memory between steps: a
 *     controller_memory per CAV.
 *
 * Controllers as plug-ins (a small table of function pointers, like
 * plant_ops): a controller is a struct controller_ops chosen by name (the
 * scenario key `controller`, controller_find), with its own keys and
 * parameter block ("controllers as plug-ins" below).  The loop owned by the
 * caller (experiment.c) is, per run:
 *     ops->open(ops, p, block, dr, &state, d)    once, on the run's (p, dr)
 *     ops->step(state, &in, u, focus)            every step under control
 *     ops->close(state)                          at the end
 * The paper's law above is the implementation "paper"
 * (controller_paper.c: controller_compute and controller_remember, with the
 * guards' memory in its state); its keys are the scenario's [control]
 * section, shared with the trigger and tracker, so its own table is empty.
 *
 * What a step reads is struct controller_input: the observer's estimate
 * (rho_hat, measured), the tracked waves (tr), the time, and the CAVs of
 * the view (cavs, downstream first); the ones it may command are those of
 * type CAV_ACTUATOR, the others it must leave at V.  A controller that
 * acts from an actuator's local view (its gap to the vehicle ahead and that
 * vehicle's speed, as FollowerStopper and PI with saturation do) reads it
 * from the same cavs[]: plant_cav.gap_m and leader_v_kmh, filled by a plant
 * that can measure them (SUMO); a plant that cannot (the CTM) gives the
 * "none" values (INFINITY, NaN), and such a controller
 * (needs_local_view) is refused on it at open.
 *
 * Per step, owned by the paper's implementation (or a test):
 *     controller_compute(p, in, u, focus)       speeds and focus waves
 *     controller_remember(p, in, u, focus, mem) update the guards' memory
 */
#ifndef CAVSIM_CONTROLLER_H
#define CAVSIM_CONTROLLER_H

#include <stdbool.h>
#include <stddef.h>

#include "core/draw.h"
#include "core/params.h"
#include "plant/plant.h"
#include "util/diag.h"
#include "estimation/tracker.h"

/* The target of one actuator. */
struct control_focus {
    double z_km; /* head of the wave                   */
    int head_cell;
    double rho_d;      /* its discharge density, veh/km      */
    double lambda_kmh; /* its head speed, km/h               */
};

/* No focus: a value no wave id takes (ids are >= 0, queues -2 - cav id). */
#define CONTROLLER_NO_FOCUS (-1)

/* What the controller remembers of one CAV (indexed by draw id). */
struct controller_memory {
    int focus;         /* wave it is commanded for, CONTROLLER_NO_FOCUS if none */
    double since_s;    /* time it has been commanded since (any wave), s        */
    int free_steps;    /* consecutive steps no measurement ahead showed congestion */
    int released_from; /* wave a guard released it from, CONTROLLER_NO_FOCUS   */
};

/* Every CAV uncommanded, nothing released. */
void controller_memory_init(struct controller_memory *mem, int n);

/* What the controller sees at one step. */
struct controller_input {
    const struct plant_cav *cavs; /* [n], downstream first                   */
    int n;
    const double *rho_hat;               /* [n_cells] the estimate                  */
    const bool *measured;                /* [n_cells] measured this step (guards)   */
    const struct tracker *tr;            /* the tracked waves                       */
    double t_s;                          /* time, s                                 */
    const struct controller_memory *mem; /* by draw id; NULL: no memory guards
                                            (the paper's own; through the ops its
                                            state's, whatever is given here)   */
};

/*
 * The generalised eq. (um): the speed that brings the actuator to the head
 * of the wave exactly when the vehicles between them are gone, with the
 * flow passing it q_pass(u) = params_pass_flow(p, u).  rho_bar in veh/km.
 * Not clamped; below u_min (or -INFINITY) when no speed in [u_min, V]
 * makes it.  Without a measured table it is the paper's closed form.
 */
double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar);

/*
 * rho_bar of eq. (um): the mean of rho_hat over cells first..last
 * (inclusive); with p->rho_bar_as_printed, their sum over last - first as
 * the paper prints it (docs/MODEL.md section 7).
 */
double controller_mean_density(const struct params *p, const double *rho_hat, int first, int last);

/*
 * Speeds for every CAV of in->cavs (downstream first): V for all but the
 * actuators with a wave ahead.  focus_wave[k] (optional) gets the id of
 * the tracked wave, -2 - id for the queue behind actuator id, or
 * CONTROLLER_NO_FOCUS: the wave the actuator focuses on, commanded or held
 * back by a guard.  Returns the number of controlled actuators.
 */
int controller_compute(const struct params *p, const struct controller_input *in, double *u_kmh,
                       int *focus_wave);

/*
 * An actuator commanded u_kmh < V at the last step that moves at its
 * command (v_kmh) holds the traffic behind it back: its queue is not a wave
 * (the cells handed to tracker_update).  One held to a lower speed by the
 * traffic ahead (inside a jam) does not: the jam behind it is still the jam.
 * The 1 km/h margin takes SUMO's speed noise.
 */
static inline bool controller_acts_as_bottleneck(const struct params *p, double u_kmh, double v_kmh)
{
    return u_kmh < p->v_kmh && v_kmh >= u_kmh - 1.0;
}

/* After controller_compute: update mem (by draw id) for the next step. */
void controller_remember(const struct params *p, const struct controller_input *in,
                         const double *u_kmh, const int *focus_wave, struct controller_memory *mem);

/* ---- controllers as plug-ins ----------------------------------------- */

/*
 * A controller describes itself (as SUMO's devices register their own
 * options and GSL's step types carry their own parameters): its name, its
 * keys, the size of its own parameter block, a check, and open / step /
 * close.  Adding a controller is one file defining a struct controller_ops:
 * a built-in one also takes its extern line below and one line in
 * controller_registry.c's list (after the others: their blocks keep their
 * places); a plug-in takes one call, cavsim_register_controller in
 * include/cavsim.h, and changes no file of cavsim.
 *
 * Its keys: a scenario file sets them as "[NAME] key = value" (NAME the
 * controller's name), an override as "id=value", a sweep variant as
 * "NAME+id=value".  Each is a double or an int at an offset of the
 * controller's own block (a struct of its own, private to its file); the
 * block of every registered controller lives in struct params
 * (params.controller_blocks, opaque there), so that a params copied is a
 * whole run's parameters, and open is handed a pointer to its own.  The
 * scenario reader (src/io/scenario_*.c) checks each value against the key's
 * range and calls check for the relations among them; --keys, params.ini
 * and --help list them from here.  A key at its default is not written to
 * params.ini.
 */
enum controller_key_type {
    CONTROLLER_KEY_DOUBLE, /* double at off */
    CONTROLLER_KEY_INT     /* int at off    */
};
#define CONTROLLER_KEY_MIN_OPEN 1u /* the range excludes min */
#define CONTROLLER_KEY_MAX_OPEN 2u /* the range excludes max */

struct controller_key {
    const char *key; /* its name in [NAME] of a file                          */
    const char *id;  /* in --set, variants and diagnostics, unique among every
                        scenario key ("fs_u_ms" for [followerstopper] u_ms); NULL: key */
    enum controller_key_type type;
    size_t off;       /* offset of the value in the block (offsetof)           */
    double def;       /* its default (an int key: a whole number)              */
    double min, max;  /* its range; INFINITY: no upper end                     */
    unsigned flags;   /* CONTROLLER_KEY_MIN_OPEN, CONTROLLER_KEY_MAX_OPEN      */
    const char *unit; /* "m/s", "km/h", ... or "" (a ratio, a count)           */
    const char *help; /* one line, as --keys and params.ini print it, with its unit */
};

/*
 * One controller.  The contract of each function:
 *   check(self, p, block, d)   optional (NULL: none): the relations among its keys
 *                        (each key's own range is the reader's) on the run's
 *                        p; CAV_OK, or CAV_EINVAL with d->field its key's id
 *                        and d->reason one line (keys of its own named by id
 *                        in the reason are pointed at too, where they were set);
 *   open(self, p, block, dr, state, d)   once per run: p, block (its own, in
 *                        p) and dr outlive the state; allocates the state
 *                        (CAV_OK; CAV_ENOMEM or CAV_EINVAL with d filled,
 *                        *state then NULL and nothing left allocated).  self
 *                        is this table (a plug-in's adapter reads app_data);
 *   step(state, in, u_kmh, focus_wave)   every step under control: writes,
 *                        for every in->cavs[k], u_kmh[k] (>= V: not commanded)
 *                        and focus_wave[k] (may be NULL; the id of the wave it
 *                        acts on, as controller_compute's, or
 *                        CONTROLLER_NO_FOCUS), both [in->n] owned by the
 *                        caller; returns the number of actuators commanded
 *                        below V.  A step never allocates;
 *   close(state)         at the end; frees the state (NULL is fine).
 * The loop owned by the caller (experiment.c) is open once, step every
 * step, close at the end; nothing is looked up by name inside it.
 */
struct controller_ops {
    const char *name; /* the value of the scenario key controller, and its [section] */
    const struct controller_key *keys; /* [n_keys], its own keys (NULL if none) */
    int n_keys;
    size_t block_size; /* bytes of its parameter block (<= CONTROLLER_BLOCK_MAX) */
    int (*check)(const struct controller_ops *self, const struct params *p, const void *block,
                 struct diag *d);
    int (*open)(const struct controller_ops *self, const struct params *p, const void *block,
                const struct draw *dr, void **state, struct diag *d);
    int (*step)(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave);
    void (*close)(void *state);
    /* it acts from the actuators' local view (plant_cav.gap_m,
       leader_v_kmh): refused on a plant without one (controller_open_on) */
    bool needs_local_view;
    /* Optional (NULL: a controller without signs): after step, the limit
     * each fixed speed-limit sign shows, km/h (>= V: none), as an array of
     * *n_signs owned by the state and valid until its next step or close;
     * before any step: no limit anywhere.  experiment.c hands it to the
     * plant in struct plant_command. */
    const double *(*signs)(void *state, int *n_signs);
    const void *app_data; /* the implementation's own (NULL for the built-in ones) */
};

/* ---- the registry (controller_registry.c) ------------------------------
 *
 * One registry per process, the deliberate exception to "no globals" that
 * SQLite also makes for its VFS list (sqlite3_vfs_register): a controller
 * is code, and code is process-wide.  The built-in controllers are in it
 * from the start, in a fixed order (paper, jad, followerstopper, pi_sat,
 * vsl); controller_register appends, under a mutex, and entries are never
 * removed or moved, so readers need no lock.  Register before loading the
 * scenarios that use a controller: a struct params made earlier holds no
 * block for it (its open is then refused, naming it).
 */
#define CONTROLLER_MAX 32        /* controllers, built-in ones included   */
#define CONTROLLER_KEYS_MAX 96   /* keys of every controller together     */
#define CONTROLLER_BLOCK_MAX 512 /* bytes of one controller's block       */
#define CONTROLLER_NAME_MAX 32   /* a name, with its terminator           */

/*
 * Add ops (not copied: it, its keys and their strings must outlive the
 * process) to the registry.  CAV_OK; CAV_EINVAL (d->field "controller")
 * for a name already taken or not [a-z0-9_] of 1..31, a key id taken
 * (by the scenario or another controller) or not a name, a default out of
 * its range, a key outside block_size or misaligned, a block over
 * CONTROLLER_BLOCK_MAX, no open/step/close; CAV_ENOMEM past CONTROLLER_MAX,
 * CONTROLLER_KEYS_MAX or the blocks' room in struct params.  taken(id)
 * (may be NULL) says whether a key id is the scenario's own.
 */
int controller_register(const struct controller_ops *ops, bool (*taken)(const char *id),
                        struct diag *d);

int controller_count(void);                        /* registered, built-in ones included */
const struct controller_ops *controller_at(int i); /* 0 <= i < count, registry order   */
/* The controller of that name, or NULL. */
const struct controller_ops *controller_find(const char *name);
/* Its index in the registry, or -1. */
int controller_index(const struct controller_ops *ops);

/* Its block in p (const and not), or NULL if p holds none for it: p was
 * made before ops was registered, or by params_default alone (which leaves
 * the blocks to controller_params_default).  A controller without keys
 * (block_size 0, "paper") is given one whatever p holds. */
const void *controller_block(const struct params *p, const struct controller_ops *ops);
void *controller_block_mut(struct params *p, const struct controller_ops *ops);

/* Every registered controller's block in p at its keys' defaults (after
 * params_default, which leaves the blocks zero). */
void controller_params_default(struct params *p);

/* Every registered controller's check on its block in p (the reader has
 * checked each key's range): CAV_OK or the first failure. */
int controller_params_check(const struct params *p, struct diag *d);

/* Key k of ops in p as a double (an int key converted), and set (by a
 * test or a tool; the scenario reader sets them through their offsets). */
double controller_key_get(const struct params *p, const struct controller_ops *ops, int k);
void controller_key_set(struct params *p, const struct controller_ops *ops, int k, double v);
/* The key of that id among every controller's: *ops and *k, or false. */
bool controller_key_find(const char *id, const struct controller_ops **ops, int *k);
/* Every controller's keys as one list, in the registry's order (the
 * scenario reader's index of them): how many, key `flat` of it (its
 * controller, its index k in that table, the offset of its value in
 * struct params), and the place of ops's first key in it (-1: unknown). */
int controller_key_total(void);
bool controller_key_at(int flat, const struct controller_ops **ops, int *k, size_t *params_off);
int controller_key_first(const struct controller_ops *ops);
/* A key's id (its key when the table gives none). */
const char *controller_key_id(const struct controller_key *key);

/* ---- vsl: SPECIALIST (Hegyi et al. 2008; docs/MODEL.md section 15) ---- */

/*
 * The five states and the fronts of SPECIALIST for one jam, on the
 * model's triangular FD q(rho) = min(V rho, W (P - rho)); densities veh/km,
 * flows veh/h, front speeds km/h (negative: upstream).
 *   1 upstream of the jam (rho1 measured, on the FD)
 *   2 the jam (rho2 = its density, on the FD's congested branch)
 *   3 the speed-limited zone: rho3 = rho1, q3 = v_lim rho3 (the limited
 *     branch: the traffic in the zone when the signs switch on slows down)
 *   4 the jam's outflow (rho4 = params_rho_discharge(rho2), q4 = V rho4)
 *   5 the zone's outflow (q5 = q3 on the free branch: rho5 = q3 / V)
 * Each front moves at (q_i - q_j) / (rho_i - rho_j).  The jam's tail, fed by
 * 5 and then 3, moves at s_tail = min(s25, s23) (the slower to shrink it);
 * its head at s24.
 */
struct vsl_fronts {
    double rho1, q1, rho2, q2, rho3, q3, rho4, q4, rho5, q5;
    double s12, s23, s24, s25, s_tail;
    bool resolvable;    /* rho1 <= sigma < rho2 and s_tail > s24: the jam shrinks */
    double t_resolve_h; /* the jam of the given length gone, h (INFINITY: never) */
    double zone_km;     /* the least zone that lasts that long: t_resolve (v_lim - s_tail) */
};

/* The fronts of a jam of jam_km between states rho1 and rho2 (see above)
 * under a limit of v_lim_kmh (vsl's key vsl_speed_kmh). */
void controller_vsl_fronts(const struct params *p, double v_lim_kmh, double rho1, double rho2,
                           double jam_km, struct vsl_fronts *f);

/* The built-in implementations (one file each; the registry lists them). */
extern const struct controller_ops controller_paper_ops; /* controller_paper.c */
extern const struct controller_ops controller_jad_ops;   /* controller_jad.c   */
extern const struct controller_ops
    controller_followerstopper_ops;                       /* controller_followerstopper.c */
extern const struct controller_ops controller_pi_sat_ops; /* controller_pi_sat.c */
extern const struct controller_ops controller_vsl_ops;    /* controller_vsl.c   */
extern const struct controller_ops controller_mpc_ops;    /* controller_mpc.c: predictive */
extern const struct controller_ops controller_oracle_ops; /* controller_mpc.c: hindsight */

/*
 * ops->open on (p, its block, dr) for a run on a plant that has
 * (has_local_view) or has not the actuators' local view: a controller that
 * needs it is refused on a plant without (CAV_EINVAL, field "controller",
 * one line saying why), one without a block in p too, else as ops->open.
 */
int controller_open_on(const struct controller_ops *ops, const struct params *p,
                       const struct draw *dr, bool has_local_view, void **state, struct diag *d);

/*
 * Whether p's controller can run on plant (its factory's name) before
 * anything runs (a front end checks before it opens its outputs): the
 * refusal above on a plant without the local view, and on SUMO one whose
 * speed-limit signs it cannot build (plant_sumo_check_signs: a corridor).
 * CAV_OK, or CAV_EINVAL (field "controller"); an unknown name passes (the
 * scenario refuses it).
 */
int controller_check_plant(const struct params *p, const char *plant, bool has_local_view,
                           struct diag *d);

/*
 * A controller variant, as a sweep lists it (sweep.controller): a name, or a
 * name and settings of its keys, "NAME+KEY=VALUE+KEY=VALUE"
 * ("paper+reserve_below=2", "followerstopper+fs_u_ms=5").  The ops of
 * NAME, or NULL if NAME is unknown or a setting is not KEY=VALUE with both
 * sides non-empty (the scenario checks the keys and values themselves).
 */
#define CONTROLLER_VARIANT_MAX 64 /* longest variant text, with its terminator */
const struct controller_ops *controller_find_variant(const char *variant);

/* The registered names, comma-separated in the registry's order ("paper,
 * jad, ..."), as help and messages list them, into buf (always
 * terminated). */
void controller_names(char *buf, size_t size);

#endif
