/*
 * cavsim.h - the public C interface of cavsim (build/libcavsim.so): open a
 * scenario, step its closed loop one sampling time T at a time, read the
 * state, command the CAVs, and take the run's result record.
 *
 * The interface is that of libsumo's or SQLite's: an opaque handle
 * (cavsim_sim), functions returning an int code (CAVSIM_OK or a negative
 * CAVSIM_E*), the message of the last failure from cavsim_errmsg(), and
 * plain arrays in and out (the caller's buffers, with their sizes).  No
 * struct of cavsim's crosses it, so a program built against this header
 * keeps working with a later libcavsim of the same CAVSIM_API_VERSION.
 * The command line's `cavsim run` is a client of this header, and so is
 * the Python package (python/cavsim, docs/PYTHON.md).
 *
 * A run, as a whole program (tests/python/test_header.py compiles and
 * runs the lines between the two rules with `cc prog.c -lcavsim`):
 *
 * ---- example ----
 *     #include <stdio.h>
 *     #include <cavsim.h>
 *
 *     int main(void)
 *     {
 *         char err[512];
 *         cavsim_sim *sim;
 *         const char *set[] = {"duration_h=0.1"};
 *         if (cavsim_version_number() != CAVSIM_VERSION_NUMBER) // the library of the header?
 *             return 1;
 *         if (cavsim_open("scenarios/short.ini", NULL, set, 1, &sim, err, sizeof err)) {
 *             fprintf(stderr, "%s\n", err);
 *             return 1;
 *         }
 *         int rc = cavsim_reset(sim, 30, "adaptive", NULL); // seed 30, case adaptive
 *         while (rc == CAVSIM_OK && cavsim_done(sim) == 0) {
 *             int id[256], type[256];
 *             int n = cavsim_cavs(sim, id, type, NULL, NULL, NULL, NULL, NULL, 256);
 *             for (int k = 0; k < n; k++) // override the controller: actuators at 80 km/h
 *                 if (type[k] == 2)
 *                     cavsim_command(sim, 1, &id[k], &(double){80.0});
 *             rc = cavsim_step(sim);
 *         }
 *         double tts = 0.0;
 *         if (rc == CAVSIM_OK)
 *             rc = cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), &tts);
 *         if (rc == CAVSIM_OK)
 *             printf("tts %.3f veh*h\n", tts);
 *         else
 *             fprintf(stderr, "%s\n", cavsim_errmsg(sim));
 *         cavsim_close(&sim); // sim is NULL again: a second close does nothing
 *         return rc != CAVSIM_OK;
 *     }
 * ---- end of example ----
 *
 * The state between two steps is the one at t = step * T that the
 * controller sees: the plant observed (true density, the CAVs), the
 * measured cells merged into the estimate, the waves tracked.  A step then
 * runs the controller (speeds given by cavsim_command replace its speeds
 * for those CAVs), writes the per-step rows, commands and advances the
 * plant, predicts the estimate, and observes the next t.
 *
 * The rules of every call:
 *   - a NULL handle, a NULL pointer where the call needs one (a name, an
 *     array of n > 0 strings or one of its elements, an out-pointer), a
 *     negative count, or a call out of order (stepping before a reset or
 *     at the end, choosing the plant or the output directory while a run
 *     is in progress) returns CAVSIM_EMISUSE, with a message in cavsim_errmsg(sim)
 *     when there is a handle to hold it; the calls returning a double give
 *     NaN instead, those returning a name NULL or "unknown".  Nothing is
 *     changed by a refused call;
 *   - cavsim_errmsg(sim) is the message of the last call on sim that
 *     failed, and "" after one that succeeded: never an older message;
 *   - cavsim_close(&sim) ends the simulation and sets sim to NULL, so a
 *     second cavsim_close(&sim) does nothing.  Another copy of the pointer
 *     dangles, as after free(): C cannot tell a freed handle from a live
 *     one, and using one is undefined.
 *
 * Threads and processes:
 *   - one simulation per handle; a handle is not to be used by two threads
 *     at once (no locking inside: the caller serializes, as the Python
 *     package does with a lock per handle).  Separate handles are
 *     independent (the CTM plant), each with its own memory, and may run
 *     in threads of their own (tests/test_api.c runs two);
 *   - SUMO through libsumo (the default backend) runs inside the process,
 *     and libsumo holds one simulation per process: a second handle on the
 *     libsumo backend fails at cavsim_reset with CAVSIM_EMISUSE while the
 *     first one is open.  Run parallel SUMO simulations in separate
 *     processes (examples/parallel_batch.py), or use the traci backend:
 *     each traci handle has a SUMO process and a connection of its own,
 *     and any number of them work in one process (one thread at a time
 *     talks to a SUMO: the connections are switched under one lock);
 *   - a handle belongs to the process that opened it.  In a child made by
 *     fork() every call on an inherited handle returns CAVSIM_EMISUSE but
 *     cavsim_close, which there only forgets the handle: it closes no
 *     SUMO, no file and no connection of the parent's (the child's copy
 *     of the memory goes with the child);
 *   - nothing here prints, installs signal handlers or exits.
 */
#ifndef CAVSIM_PUBLIC_H
#define CAVSIM_PUBLIC_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define CAVSIM_EXPORT __attribute__((visibility("default")))
#else
#define CAVSIM_EXPORT
#endif

/*
 * The release of this header, as a string and as X*1000000 + Y*1000 + Z
 * for release X.Y.Z (as sqlite3.h's SQLITE_VERSION and
 * SQLITE_VERSION_NUMBER).  A program that must run on the library of the
 * header it was built with checks
 *     cavsim_version_number() == CAVSIM_VERSION_NUMBER
 * (the Python package does, at import); cavsim_version() is then
 * CAVSIM_VERSION.
 */
#define CAVSIM_VERSION "1.0"
#define CAVSIM_VERSION_NUMBER 1000000

/* Bumped when a function of this header changes its meaning or signature
 * (2: cavsim_close takes &sim; the state calls take a non-const handle;
 * CAVSIM_EINTR; CAVSIM_ECONFLICT gone). */
#define CAVSIM_API_VERSION 2

/* Return codes (negative: failure, the message in cavsim_errmsg). */
#define CAVSIM_OK 0
#define CAVSIM_EINVAL (-1)  /* a value out of range, an unknown name or id     */
#define CAVSIM_EPARSE (-2)  /* a malformed scenario or setting                 */
#define CAVSIM_EIO (-3)     /* a file could not be read or written             */
#define CAVSIM_ENOMEM (-4)  /* out of memory                                   */
#define CAVSIM_EPLANT (-5)  /* SUMO failed to start or died                    */
#define CAVSIM_EMISUSE (-7) /* a call out of order or a NULL argument (above) */
#define CAVSIM_EINTR (-8)   /* the stop check of cavsim_set_stop stopped it    */

/* Keep the scenario's seed (cavsim_reset); the largest seed is one less. */
#define CAVSIM_SEED_SCENARIO (~0ULL)

typedef struct cavsim_sim cavsim_sim;

/* CAVSIM_VERSION of the library ("1.0"). */
CAVSIM_EXPORT const char *cavsim_version(void);
/* CAVSIM_VERSION_NUMBER of the library. */
CAVSIM_EXPORT int cavsim_version_number(void);
/* CAVSIM_API_VERSION of the library. */
CAVSIM_EXPORT int cavsim_api_version(void);
/* A short name of code ("invalid value", ...; "unknown code" for others). */
CAVSIM_EXPORT const char *cavsim_strerror(int code);

/*
 * Open a scenario: the INI file at path, or (path NULL) the INI text text,
 * with the n_overrides "key=value" settings (the scenario keys of
 * `cavsim run --keys`, e.g. "seed=30", "noise=0.1", "observer=enkf") over
 * it, as `cavsim run --set`.  The plant is the CTM until cavsim_set_plant.
 * On success *sim is the handle (close it with cavsim_close); on failure
 * *sim is NULL and errbuf (errsize bytes, may be NULL) holds the message
 * "file:line: field: reason".  Nothing runs yet: call cavsim_reset.
 */
CAVSIM_EXPORT int cavsim_open(const char *path, const char *text, const char *const *overrides,
                              int n_overrides, cavsim_sim **sim, char *errbuf, size_t errsize);

/* The message of the last call on sim that failed ("" after a success);
 * valid until the next call on sim.  NULL sim: "no simulation". */
CAVSIM_EXPORT const char *cavsim_errmsg(const cavsim_sim *sim);

/*
 * The plant of the next runs: "ctm" or "sumo", the latter with the n
 * "key=value" options (the SUMO options of `cavsim run --help` without
 * their dashes: "sumo-backend=traci", "sumo-step=0.2", "gui=1", ...).
 * Options with "ctm" are refused.  Not while a run is in progress (from
 * cavsim_reset to its cavsim_finish: CAVSIM_EMISUSE), and not once the
 * SUMO plant has started: it starts at the first reset and is reused by
 * the later ones.
 */
CAVSIM_EXPORT int cavsim_set_plant(cavsim_sim *sim, const char *plant, const char *const *options,
                                   int n_options);

/*
 * The next run writes its per-step tables (density, estimate, cavs, waves),
 * params.ini and summary.csv into dir, as `cavsim run --out dir` (without
 * the swap of an old directory): dir is created, or it is empty, or it
 * holds only the names of a run's files; any other directory is refused
 * by the next cavsim_reset (CAVSIM_EINVAL naming the first other name,
 * nothing written, the run before kept), so no file of the user's is
 * overwritten.  SUMO's own files go under dir/sumo.
 * NULL: no files (the default).  A run whose tables must pass the
 * scenario's max_output_mb is refused here.  Not while a run is in
 * progress (from cavsim_reset to its cavsim_finish, which writes the
 * run's last files: CAVSIM_EMISUSE), nor once a SUMO plant has started.
 */
CAVSIM_EXPORT int cavsim_set_output_dir(cavsim_sim *sim, const char *dir);

/*
 * A check made before every step of the plant: stop(ctx) returning a
 * non-zero number N fails the step with CAVSIM_EINTR "where: interrupted
 * by signal N" (the command line's SIGINT; the Python package's Ctrl-C).
 * It acts from the next step, also on a run in progress.  NULL stop: none.
 * where NULL: "".
 */
CAVSIM_EXPORT int cavsim_set_stop(cavsim_sim *sim, int (*stop)(void *ctx), void *ctx,
                                  const char *where);

/*
 * Start a run (ending any run in progress without its result): the draw of
 * seed (CAVSIM_SEED_SCENARIO: the scenario's; another value acts as the
 * override seed=N), case_name "none", "predefined", "adaptive" or "full"
 * (NULL: "adaptive"), controller a registered controller's name or a
 * variant as sweep.controller takes it ("paper+reserve_below=2",
 * "hold+hold_kmh=30"; NULL: the scenario's, "paper").  The state is then
 * that of t = 0.  A reset refused for its case, seed or controller
 * changes nothing: the run before it (in progress or finished, with its
 * result) is still there; so does one refused for its output directory
 * (cavsim_set_output_dir).  One that fails later (a SUMO that does not
 * start) leaves no run.
 */
CAVSIM_EXPORT int cavsim_reset(cavsim_sim *sim, unsigned long long seed, const char *case_name,
                               const char *controller);

/* One sampling time T.  CAVSIM_EMISUSE at the end or before a reset;
 * after any other failure the run is over (reset or close). */
CAVSIM_EXPORT int cavsim_step(cavsim_sim *sim);
/* Every remaining step, then the result (as cavsim_finish). */
CAVSIM_EXPORT int cavsim_run(cavsim_sim *sim);
/* 1 at the run's end (or after a failed step), 0 before it; without a
 * run CAVSIM_EMISUSE, with its message. */
CAVSIM_EXPORT int cavsim_done(cavsim_sim *sim);
/*
 * The result of a run stepped to its end: the reference runs the ratios
 * need (case none and the draw without waves, as `cavsim run` makes them)
 * are run, and with an output directory params.ini and summary.csv are
 * written.  Called by cavsim_run and by the first cavsim_result_* call.
 */
CAVSIM_EXPORT int cavsim_finish(cavsim_sim *sim);

/* ---- the state at the current t (after cavsim_reset) ------------------- */

CAVSIM_EXPORT int cavsim_n_cells(cavsim_sim *sim);
CAVSIM_EXPORT int cavsim_n_steps(cavsim_sim *sim);
CAVSIM_EXPORT int cavsim_step_index(cavsim_sim *sim); /* 0..n_steps */
CAVSIM_EXPORT double cavsim_time_s(cavsim_sim *sim);  /* step * T; NaN without a run */
/*
 * A resolved parameter of the run as the estimator knows the plant, by its
 * scenario key ("v_kmh", "cell_km", "step_s", "w_kmh", ...; numeric keys
 * only), into *value.  CAVSIM_EINVAL for an unknown or non-numeric key.
 */
CAVSIM_EXPORT int cavsim_param(cavsim_sim *sim, const char *key, double *value);

/* The plant's total time spent so far (segment and queue, veh*h, up to
 * the current t); NaN without a run. */
CAVSIM_EXPORT double cavsim_tts_veh_h(cavsim_sim *sim);

/* Each of these fills out[0..n_cells) (size: out's length) and returns
 * n_cells, or a negative code (a buffer too small: CAVSIM_EINVAL). */
CAVSIM_EXPORT int cavsim_density(cavsim_sim *sim, double *out, int size);  /* veh/km, true */
CAVSIM_EXPORT int cavsim_estimate(cavsim_sim *sim, double *out, int size); /* veh/km      */
CAVSIM_EXPORT int cavsim_measured(cavsim_sim *sim, int *out, int size);    /* 1: measured */

/* The CAVs on the road, downstream first; cavsim_cavs fills each non-NULL
 * array [size] and returns their count (or a negative code).  type: 0
 * inactive, 1 probe, 2 actuator (cavsim_cav_type_name); y_km from the
 * upstream end; v_kmh their speed; u_kmh the speed last commanded (V
 * before any); lane 0-based or -1 where the plant does not say; sensing 1
 * if it reports at this t. */
CAVSIM_EXPORT int cavsim_cav_count(cavsim_sim *sim);
CAVSIM_EXPORT int cavsim_cavs(cavsim_sim *sim, int *id, int *type, double *y_km, double *v_kmh,
                              double *u_kmh, int *lane, int *sensing, int size);
CAVSIM_EXPORT const char *cavsim_cav_type_name(int type);

/* The actuators' local view, for the CAVs of cavsim_cavs in its order:
 * gap_m the bumper-to-bumper distance to the vehicle ahead (m; INFINITY:
 * none ahead, not read, or not an actuator), leader_v_kmh its speed (NaN
 * likewise).  The SUMO plant reads them for a controller that acts from
 * them, or for every run after cavsim_set_local_view(sim, 1) (from the
 * next reset on; a read per actuator and step: ~0.3 % of a libsumo run,
 * ~10 % of a traci one); the CTM has no vehicles and gives INFINITY, NaN.
 * Fills each non-NULL array [size], returns the CAV count. */
CAVSIM_EXPORT int cavsim_set_local_view(cavsim_sim *sim, int on);
CAVSIM_EXPORT int cavsim_cav_gaps(cavsim_sim *sim, double *gap_m, double *leader_v_kmh, int size);

/* The fuel burnt and CO2 emitted so far on the segment (kg; SUMO's HBEFA3
 * model, as summary.csv's fuel_kg and co2_kg at the end); NaN on the CTM,
 * which has no emission model. */
CAVSIM_EXPORT int cavsim_emissions(cavsim_sim *sim, double *fuel_kg, double *co2_kg);

/* Every CAV of the current run's draw, by id (0 .. count - 1, the ids of
 * cavsim_cavs): its type and its arrival time at x = 0 in free flow (s; < 0
 * for one on the road at t = 0).  Fills each non-NULL array [size] and
 * returns the count (NULL arrays: only the count). */
CAVSIM_EXPORT int cavsim_draw_cavs(cavsim_sim *sim, int *type, double *time_s, int size);

/* The waves the tracker follows on the estimate, downstream first: id,
 * tail and head cell, head z_km, jam and discharge density (veh/km), head
 * speed (km/h, negative upstream).  Returns the count. */
CAVSIM_EXPORT int cavsim_wave_count(cavsim_sim *sim);
CAVSIM_EXPORT int cavsim_waves(cavsim_sim *sim, int *id, int *tail_cell, int *head_cell,
                               double *z_km, double *rho_c, double *rho_d, double *lambda_kmh,
                               int size);

/*
 * At the next step, CAV ids[i] gets u_kmh[i] (km/h, >= 0; V or more
 * releases it) instead of the controller's speed.  Only an actuator takes
 * a speed below V: a probe or an inactive CAV acts on nobody (it is no
 * bottleneck), so it takes only a release (u >= V), which changes
 * nothing.  Every id must be a CAV on the road now (cavsim_cavs), once
 * per call; else CAVSIM_EINVAL naming it, and none is set.  Commands of
 * one step may be given in several calls (a later one for the same CAV
 * replaces the earlier).
 */
CAVSIM_EXPORT int cavsim_command(cavsim_sim *sim, int n, const int *ids, const double *u_kmh);

/* ---- the result record: the columns of summary.csv -------------------- */

CAVSIM_EXPORT int cavsim_result_count(void);
CAVSIM_EXPORT const char *cavsim_result_name(int k);     /* NULL out of range */
CAVSIM_EXPORT int cavsim_result_index(const char *name); /* -1 unknown or NULL */
/* Column k of the finished run as summary.csv writes it, into buf. */
CAVSIM_EXPORT int cavsim_result_text(cavsim_sim *sim, int k, char *buf, size_t size);
/* Column k as a number (NaN where summary.csv has an empty field);
 * CAVSIM_EINVAL for a text column (scenario, plant, case, overrides, ...). */
CAVSIM_EXPORT int cavsim_result_value(cavsim_sim *sim, int k, double *value);

/* End *sim: its run, its plant (SUMO), its result, its memory; then *sim
 * is NULL.  sim NULL or *sim NULL: nothing.  In a forked child, only
 * *sim = NULL (see "Threads and processes"). */
CAVSIM_EXPORT void cavsim_close(cavsim_sim **sim);

/* ---- controllers as plug-ins ------------------------------------------ */

/*
 * A C program adds a controller without rebuilding cavsim, as
 * sqlite3_vfs_register adds a VFS: it describes the controller in a
 * cavsim_controller (plain C types) and registers it; from then on the
 * name is a controller like the built-in ones, in this process: the
 * scenario key `controller`, cavsim_reset's controller, a sweep's
 * `sweep.controller` (with variants NAME+ID=VALUE), its keys in
 * `cavsim run --keys`, params.ini, --set and cavsim_param.
 *
 * Its keys live in a parameter block of block_size bytes (a struct of the
 * plug-in's own), each a double or an int at `offset` (offsetof); the
 * scenario reader checks each value against its range, calls check for
 * the relations among them, and hands open a pointer to the block of the
 * run.  A file sets them as "[NAME] key = value", --set and variants by id.
 *
 * The registry is one per process (the one deliberate global of the
 * library, as SQLite's VFS list): registering takes a lock, so it is safe
 * from any thread, but register before opening the scenarios that use the
 * controller.  A registration is never undone: c and its key table are
 * copied, but every string they point to (name, key names, help), the
 * functions and app_data must stay valid until the process ends.
 *
 * The per-run calls, on what the controller sees:
 *   open(app_data, block, run, &state, err)   once per run; CAVSIM_OK, or
 *       a negative code with err filled (*state then owns nothing);
 *   step(state, view, u_kmh)   every step under control: u_kmh[k] for
 *       view->cav_id[k], k < view->n_cavs (>= V: not commanded; only
 *       actuators, type 2, are commanded: the others are left at V
 *       whatever is written); returns how many it commanded below V;
 *   close(state)   at the end (state may be NULL).
 * The view's arrays are the library's, valid during the call; a step
 * should not allocate (the loop does not).
 */
#define CAVSIM_CONTROLLER_ABI 1 /* the layout of the structs below */

#define CAVSIM_KEY_DOUBLE 0    /* a double at offset */
#define CAVSIM_KEY_INT 1       /* an int at offset   */
#define CAVSIM_KEY_MIN_OPEN 1u /* the range excludes min */
#define CAVSIM_KEY_MAX_OPEN 2u /* the range excludes max */

typedef struct cavsim_controller_key {
    const char *key;  /* its name in [NAME] of a scenario file                 */
    const char *id;   /* in --set, variants, messages; unique among every key;
                         NULL: key                                             */
    int type;         /* CAVSIM_KEY_DOUBLE or CAVSIM_KEY_INT                    */
    size_t offset;    /* of its value in the block                              */
    double def;       /* its default                                            */
    double min, max;  /* its range (max INFINITY: none)                         */
    unsigned flags;   /* CAVSIM_KEY_MIN_OPEN, CAVSIM_KEY_MAX_OPEN               */
    const char *unit; /* "km/h", ... or ""                                      */
    const char *help; /* one line, as --keys and params.ini print it            */
} cavsim_controller_key;

/* The run a controller is opened on (and, n_cavs 0, checked on). */
typedef struct cavsim_controller_run {
    double road_km, cell_km, step_s; /* l, L, T                              */
    double v_kmh, u_min_kmh;         /* V, the lowest actuator command        */
    int n_cells;                     /* l / L                                 */
    int n_cavs;                      /* CAVs of the draw: ids 0..n_cavs - 1   */
    unsigned long long seed;         /* the draw's seed                       */
} cavsim_controller_run;

/* What a step sees (the state cavsim_estimate, cavsim_cavs and
 * cavsim_waves give at that t). */
typedef struct cavsim_controller_view {
    double t_s;
    int n_cells;
    const double *estimate;     /* [n_cells] veh/km                              */
    const int *measured;        /* [n_cells] 1: measured this step                */
    int n_cavs;                 /* on the road, downstream first                 */
    const int *cav_id;          /* [n_cavs]                                      */
    const int *cav_type;        /* [n_cavs] 0 inactive, 1 probe, 2 actuator      */
    const double *y_km;         /* [n_cavs] from the upstream end                */
    const double *v_kmh;        /* [n_cavs] its speed                            */
    const double *gap_m;        /* [n_cavs] to its leader, m (INFINITY: none or
                                   not measured: the CTM)                       */
    const double *leader_v_kmh; /* [n_cavs] NaN: none or not measured        */
    int n_waves;                /* tracked on the estimate, downstream first */
    const int *wave_id, *wave_tail_cell, *wave_head_cell;                /* [n_waves]        */
    const double *wave_z_km, *wave_rho_c, *wave_rho_d, *wave_lambda_kmh; /* [n_waves] */
} cavsim_controller_view;

/* A failure's field (the key, or "" ) and one line of reason. */
typedef struct cavsim_controller_error {
    char field[64];
    char reason[256];
} cavsim_controller_error;

typedef struct cavsim_controller {
    int abi;                           /* CAVSIM_CONTROLLER_ABI                                  */
    const char *name;                  /* [a-z0-9_], 1..31 characters, not taken                 */
    const cavsim_controller_key *keys; /* [n_keys] (NULL if none)               */
    int n_keys;
    size_t block_size;    /* bytes of its parameter block (at most 512)         */
    int needs_local_view; /* 1: it reads gap_m / leader_v_kmh (refused on the CTM) */
    void *app_data;       /* handed to check and open                            */
    /* optional (NULL: none): the relations among its keys, on the block
     * and the run (n_cavs 0); CAVSIM_OK or CAVSIM_EINVAL with err filled */
    int (*check)(void *app_data, const void *block, const cavsim_controller_run *run,
                 cavsim_controller_error *err);
    int (*open)(void *app_data, const void *block, const cavsim_controller_run *run, void **state,
                cavsim_controller_error *err);
    int (*step)(void *state, const cavsim_controller_view *view, double *u_kmh);
    void (*close)(void *state);
} cavsim_controller;

/*
 * Register c (see above).  CAVSIM_OK; CAVSIM_EINVAL for another ABI, a name
 * taken or not plain, a key id taken by the scenario or another controller,
 * a key outside the block, a default outside its range, no open, step or
 * close; CAVSIM_ENOMEM when the registry is full (32 controllers, 96 keys).
 * errbuf (errsize bytes, may be NULL) gets the message.
 */
CAVSIM_EXPORT int cavsim_register_controller(const cavsim_controller *c, char *errbuf,
                                             size_t errsize);

/* What a plug-in shared object defines, under the name CAVSIM_PLUGIN_INIT:
 * it registers its controllers through reg (cavsim_register_controller of
 * the library that loads it, so the plug-in needs not link libcavsim). */
typedef int (*cavsim_register_fn)(const cavsim_controller *c, char *errbuf, size_t errsize);
typedef int (*cavsim_plugin_init_fn)(cavsim_register_fn reg, char *errbuf, size_t errsize);
#define CAVSIM_PLUGIN_INIT "cavsim_plugin_init"

/*
 * Load the plug-in shared object at path (dlopen; never unloaded) and call
 * its CAVSIM_PLUGIN_INIT.  CAVSIM_OK, CAVSIM_EIO if it cannot be loaded or
 * has no such function, or what its init returns.  Loading runs the
 * object's code: give it only paths you trust (the command line's
 * --plugin; never a scenario file).
 */
CAVSIM_EXPORT int cavsim_load_plugin(const char *path, char *errbuf, size_t errsize);

#ifdef __cplusplus
}
#endif

#endif
