/*
 * cavsim_api.c - the public interface include/cavsim.h on the layers
 * below: a handle holds the scenario as opened, the plant's factory, the
 * stepping session of the run in progress (experiment/experiment.h) and
 * the run's result record.
 *
 * One run through this file is, call for call, what `cavsim run` did
 * before the interface existed: the draw of the scenario's seed, the run
 * of the case labelled with its name, then the references case none and
 * the draw without waves (experiment_measure_refs), the tables closed,
 * params.ini and summary.csv written.  So the command line, which now runs
 * through here, writes the same bytes.
 */
#include <cavsim.h>

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util/diag.h"
#include "util/version.h"
#include "core/draw.h"
#include "core/params.h"
#include "estimation/tracker.h"
#include "experiment/experiment.h"
#include "plant/plant_factory.h"
#include "plant/plant_registry.h"
#include "plant/plant_sumo.h"
#include "io/result_columns.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "control/controller.h"
#include "api/api_state.h"

_Static_assert(CAVSIM_EINVAL == CAV_EINVAL && CAVSIM_EPARSE == CAV_EPARSE &&
                   CAVSIM_EIO == CAV_EIO && CAVSIM_ENOMEM == CAV_ENOMEM &&
                   CAVSIM_EPLANT == CAV_EPLANT,
               "the public codes are cavsim's own");
_Static_assert(CAVSIM_EMISUSE < CAV_ECONFLICT && CAVSIM_EINTR < CAV_ECONFLICT,
               "the codes of the interface alone are past the internal ones");

/*
 * libsumo keeps one simulation per process in its own globals, so the one
 * piece of process state here mirrors it: whether a handle holds the
 * libsumo backend.  (The house rule of no globals gives way to the
 * library's: this flag is what makes the second open a clear error rather
 * than a crash inside SUMO.)
 */
static atomic_flag libsumo_taken = ATOMIC_FLAG_INIT;

/*
 * The process a handle belongs to (cavsim.h, "Threads and processes"):
 * the id of this process, kept from the first call and forgotten in the
 * child of every fork() (pthread_atfork), so that the check on every call
 * costs a load, not a getpid() system call.  Process state for the same
 * reason as libsumo_taken: it describes the process, not a simulation.
 */
static _Atomic pid_t this_pid;
static pthread_once_t atfork_once = PTHREAD_ONCE_INIT;

static void pid_forget(void)
{
    atomic_store(&this_pid, 0);
}

static void pid_watch_forks(void)
{
    (void)pthread_atfork(NULL, NULL, pid_forget);
}

static pid_t api_pid(void)
{
    pid_t p = atomic_load(&this_pid);
    if (p == 0) {
        pthread_once(&atfork_once, pid_watch_forks);
        p = getpid();
        atomic_store(&this_pid, p);
    }
    return p;
}

int api_enter(cavsim_sim *sim)
{
    if (!sim)
        return CAVSIM_EMISUSE;
    if (sim->owner != api_pid())
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "this simulation belongs to process %ld (inherited by fork): open "
                            "another in this process",
                            (long)sim->owner);
    sim->err[0] = '\0';
    return CAVSIM_OK;
}

const char *cavsim_strerror(int code)
{
    switch (code) {
    case CAVSIM_EMISUSE: return "call out of order";
    case CAVSIM_EINTR: return "interrupted";
    case CAVSIM_OK:
    case CAVSIM_EINVAL:
    case CAVSIM_EPARSE:
    case CAVSIM_EIO:
    case CAVSIM_ENOMEM:
    case CAVSIM_EPLANT: return cav_strerror(code);
    default: return "unknown code";
    }
}

int cavsim_api_version(void)
{
    return CAVSIM_API_VERSION;
}

int cavsim_version_number(void)
{
    return CAVSIM_VERSION_NUMBER;
}

/* rc with sim's message from d ("file:line: field: reason"); a failure of
 * the stop check is CAVSIM_EINTR (the layers below say CAV_EIO). */
static int fail_with(cavsim_sim *sim, int rc, const struct diag *d)
{
    diag_format(d, sim->err, sizeof sim->err);
    return api_code(sim, rc);
}

/* rc with a message of its own. */
int api_fail_msg(cavsim_sim *sim, int rc, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sim->err, sizeof sim->err, fmt, ap);
    va_end(ap);
    return rc;
}

const char *cavsim_errmsg(const cavsim_sim *sim)
{
    return sim ? sim->err : "no simulation";
}

/* The scenario of path or text into s, with the overrides and the trust rule. */
static int load_scenario(struct scenario *s, const char *path, const char *text,
                         const char *const *overrides, int n, struct diag *d)
{
    int rc;
    if (path) {
        rc = scenario_load(s, path, d);
    } else if (!text || !text[0]) {
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "neither a scenario file nor a text");
    } else {
        FILE *f = fmemopen((void *)text, strlen(text), "r");
        if (!f)
            return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "cannot read the scenario text");
        rc = scenario_load_stream(s, "<text>", f, d);
        fclose(f);
    }
    if (rc == CAV_OK && n > 0)
        rc = scenario_override_all(s, overrides, n, d);
    if (rc == CAV_OK)
        rc = scenario_check_trust(s, d);
    return rc;
}

/* The misuse of open's arguments, or CAV_OK. */
static int open_args(const char *const *overrides, int n, cavsim_sim **simp, struct diag *d)
{
    if (!simp)
        return diag_set(d, CAVSIM_EMISUSE, NULL, 0, NULL, "no place for the handle (sim NULL)");
    if (n < 0)
        return diag_set(d, CAVSIM_EMISUSE, NULL, 0, NULL, "negative count of overrides");
    if (n > 0 && !overrides)
        return diag_set(d, CAVSIM_EMISUSE, NULL, 0, NULL, "%d overrides but no array", n);
    for (int i = 0; i < n; i++)
        if (!overrides[i])
            return diag_set(d, CAVSIM_EMISUSE, NULL, 0, NULL, "override %d is NULL", i);
    return CAV_OK;
}

int cavsim_open(const char *path, const char *text, const char *const *overrides, int n_overrides,
                cavsim_sim **simp, char *errbuf, size_t errsize)
{
    struct diag d;
    diag_clear(&d);
    if (simp)
        *simp = NULL;
    int rc = open_args(overrides, n_overrides, simp, &d);
    cavsim_sim *sim = rc == CAV_OK ? calloc(1, sizeof *sim) : NULL;
    if (rc == CAV_OK && !sim)
        rc = diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK)
        rc = load_scenario(&sim->base, path, text, overrides, n_overrides, &d);
    if (rc != CAV_OK) {
        if (errbuf && errsize > 0)
            diag_format(&d, errbuf, errsize);
        free(sim);
        return rc;
    }
    sim->owner = api_pid();
    snprintf(sim->plant, sizeof sim->plant, "%s", plant_default()->name);
    sumo_options_default(&sim->sumo);
    if (errbuf && errsize > 0)
        errbuf[0] = '\0';
    *simp = sim;
    return CAVSIM_OK;
}

/* The run in progress ended: its session, its tables and its draw. */
static void end_run(cavsim_sim *sim)
{
    experiment_session_close(sim->s);
    sim->s = NULL;
    if (sim->rd_open) {
        struct diag d;
        run_dir_close(sim->rd, &d);
        sim->rd_open = false;
    }
    draw_release(&sim->dr);
    memset(&sim->dr, 0, sizeof sim->dr);
    free(sim->cmd_at);
    free(sim->cmd_seen);
    sim->cmd_at = NULL;
    sim->cmd_seen = NULL;
    sim->have_run = false;
    sim->finished = false;
}

void cavsim_close(cavsim_sim **simp)
{
    cavsim_sim *sim = simp ? *simp : NULL;
    if (!sim)
        return;
    *simp = NULL;
    if (sim->owner != api_pid())
        return; /* a fork's copy: nothing of the parent's is touched (cavsim.h) */
    end_run(sim);
    api_result_clear(sim);
    if (sim->sumo_made)
        plant_factory_release(&sim->sumo_factory);
    plant_factory_release(&sim->plain_factory);
    if (sim->holds_libsumo)
        atomic_flag_clear(&libsumo_taken);
    for (int i = 0; i < sim->n_opts; i++)
        free(sim->opt_val[i]);
    free(sim->rd);
    free(sim->cmd_ids);
    free(sim->cmd_u);
    free(sim);
}

/* Whether the plant and the output directory may still be chosen: no run
 * in progress (reset made one; cavsim_finish ends it with its files
 * written), no SUMO started yet (it keeps its plant and directory). */
static int plant_settable(cavsim_sim *sim, const char *what)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (sim->have_run && !sim->finished)
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "%s: fixed while a run is in progress (it would mix two runs' files "
                            "or plants): finish it (cavsim_finish) or set it before the reset",
                            what);
    if (sim->sumo_made)
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "%s: the SUMO plant has started: its plant and output directory are "
                            "fixed (open another simulation)",
                            what);
    return CAVSIM_OK;
}

/* The SUMO options of a cavsim_set_plant call, kept apart until all pass. */
struct plant_choice {
    struct sumo_options sumo;
    int n_opts;
    char opt_key[RUN_RECORD_OPTS_MAX][32];
    char *opt_val[RUN_RECORD_OPTS_MAX]; /* owned */
};

/* One "key=value" SUMO option into pc (recorded for params.ini). */
static int plant_option(struct plant_choice *pc, const char *kv, struct diag *d)
{
    const char *eq = strchr(kv, '=');
    size_t klen = eq ? (size_t)(eq - kv) : strlen(kv);
    if (pc->n_opts >= RUN_RECORD_OPTS_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "more than %d SUMO options",
                        RUN_RECORD_OPTS_MAX);
    if (klen == 0 || klen >= sizeof pc->opt_key[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "SUMO option '%s': expected key=value", kv);
    int i = pc->n_opts;
    memcpy(pc->opt_key[i], kv, klen);
    pc->opt_key[i][klen] = '\0';
    pc->opt_val[i] = strdup(eq ? eq + 1 : "1");
    if (!pc->opt_val[i])
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    pc->n_opts++;
    return sumo_options_set(&pc->sumo, pc->opt_key[i], pc->opt_val[i], d);
}

/* The misuse of set_plant's arguments, or CAVSIM_OK. */
static int plant_args(cavsim_sim *sim, const char *plant, const char *const *options, int n)
{
    if (!plant || n < 0 || (n > 0 && !options))
        return api_fail_msg(sim, CAVSIM_EMISUSE, "plant: expected a name and n >= 0 options");
    for (int i = 0; i < n; i++)
        if (!options[i])
            return api_fail_msg(sim, CAVSIM_EMISUSE, "plant: option %d is NULL", i);
    return CAVSIM_OK; /* the name and its options: plant_resolve, the rule of every front end */
}

int cavsim_set_plant(cavsim_sim *sim, const char *plant, const char *const *options, int n_options)
{
    struct diag d;
    diag_clear(&d);
    int rc = plant_settable(sim, "plant");
    if (rc == CAVSIM_OK)
        rc = plant_args(sim, plant, options, n_options);
    if (rc != CAVSIM_OK)
        return rc;
    const struct plant_kind *k; /* the rule of every front end */
    if ((rc = plant_resolve(plant, n_options > 0, "plant", &k, &d)) != CAV_OK)
        return fail_with(sim, rc, &d);
    /* a controller acting from the actuators' gaps needs a plant that has
     * them; one with speed-limit signs a network SUMO can build them on */
    if ((rc = controller_check_plant(&sim->base.p, plant, k->caps.local_view, &d)) != CAV_OK)
        return fail_with(sim, rc, &d);
    struct plant_choice *pc = calloc(1, sizeof *pc);
    if (!pc)
        return api_fail_msg(sim, CAVSIM_ENOMEM, "out of memory");
    sumo_options_default(&pc->sumo);
    for (int i = 0; i < n_options && rc == CAV_OK; i++)
        rc = plant_option(pc, options[i], &d);
    if (rc == CAV_OK) { /* all passed: pc becomes sim's, sim's old options go */
        for (int i = 0; i < sim->n_opts; i++)
            free(sim->opt_val[i]);
        sim->sumo = pc->sumo;
        sim->n_opts = pc->n_opts;
        memcpy(sim->opt_key, pc->opt_key, sizeof sim->opt_key);
        memcpy(sim->opt_val, pc->opt_val, sizeof sim->opt_val);
        snprintf(sim->plant, sizeof sim->plant, "%s", plant);
    } else {
        for (int i = 0; i < pc->n_opts; i++)
            free(pc->opt_val[i]);
    }
    free(pc);
    return rc == CAV_OK ? CAVSIM_OK : fail_with(sim, rc, &d);
}

int cavsim_set_output_dir(cavsim_sim *sim, const char *dir)
{
    struct diag d;
    diag_clear(&d);
    int rc = plant_settable(sim, "output directory");
    if (rc != CAVSIM_OK)
        return rc;
    if (!dir) {
        sim->out_dir[0] = '\0';
        return CAVSIM_OK;
    }
    if (!dir[0] || strlen(dir) >= sizeof sim->out_dir - 16)
        return api_fail_msg(sim, CAVSIM_EINVAL,
                            "output directory: expected a path of 1 to %zu bytes",
                            sizeof sim->out_dir - 17);
    if ((rc = run_output_check_size(&sim->base.p, dir, &d)) != CAV_OK)
        return fail_with(sim, rc, &d);
    snprintf(sim->out_dir, sizeof sim->out_dir, "%s", dir);
    return CAVSIM_OK;
}

int cavsim_set_stop(cavsim_sim *sim, int (*stop)(void *ctx), void *ctx, const char *where)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    sim->stop = stop;
    sim->stop_ctx = ctx;
    snprintf(sim->stop_where, sizeof sim->stop_where, "%s", where ? where : "");
    /* a run in progress: its wrapper names the new place from the next step */
    snprintf(sim->stopper.where, sizeof sim->stopper.where, "%s", sim->stop_where);
    return CAVSIM_OK;
}

/* The factory of sim's plant (SUMO made, and the process's libsumo taken,
 * on first use), wrapped in the stop check. */
static int plant_factory(cavsim_sim *sim, struct diag *d)
{
    const struct plant_kind *k = plant_find(sim->plant);
    const struct plant_factory *inner = &sim->plain_factory;
    if (!k->caps.options) { /* a plant without options: its factory made again */
        plant_factory_release(&sim->plain_factory);
        int rc = plant_factory_make(k, NULL, &sim->plain_factory, d);
        if (rc != CAV_OK)
            return rc;
    } else { /* SUMO: made once, with its options */
        if (!sim->sumo_made) {
            bool libsumo = sim->sumo.backend == SUMO_BACKEND_LIBSUMO;
            if (libsumo && atomic_flag_test_and_set(&libsumo_taken))
                return diag_set(d, CAVSIM_EMISUSE, NULL, 0, "sumo-backend",
                                "libsumo runs one SUMO per process and another simulation holds "
                                "it: close that one, use a process each, or sumo-backend=traci");
            sim->holds_libsumo = libsumo;
            size_t room = sizeof sim->sumo.output_root;
            if (sim->out_dir[0] && strlen(sim->out_dir) + 6 > room)
                return diag_set(d, CAV_EINVAL, sim->out_dir, 0, "sumo-output", "path too long");
            if (sim->out_dir[0]) {
                memcpy(sim->sumo.output_root, sim->out_dir, strlen(sim->out_dir));
                memcpy(sim->sumo.output_root + strlen(sim->out_dir), "/sumo", 6);
            }
            int rc = plant_factory_make(k, &sim->sumo, &sim->sumo_factory, d);
            if (rc != CAV_OK) {
                if (libsumo)
                    atomic_flag_clear(&libsumo_taken);
                sim->holds_libsumo = false;
                return rc;
            }
            sim->sumo_made = true;
        }
        inner = &sim->sumo_factory;
    }
    api_stop_wrap(sim, inner);
    return CAV_OK;
}

/* The scenario of the next run into run: the one opened, with seed and
 * controller. */
static int run_scenario(const cavsim_sim *sim, struct scenario *run, unsigned long long seed,
                        const char *controller, struct diag *d)
{
    *run = sim->base;
    int rc = CAV_OK;
    if (seed != CAVSIM_SEED_SCENARIO) {
        char kv[96];
        snprintf(kv, sizeof kv, "seed=%llu", seed);
        rc = scenario_override(run, kv, d);
    }
    if (rc == CAV_OK && controller) {
        if (strlen(controller) >= CONTROLLER_VARIANT_MAX)
            return diag_set(d, CAV_EINVAL, NULL, 0, "controller", "name too long");
        rc = scenario_apply_variant(run, controller, d); /* a name or a sweep's variant */
    }
    return rc;
}

/* The case, scenario and draw of the next run, and its output directory,
 * checked before anything of the run before it is dropped (a refused reset
 * changes nothing). */
struct next_run {
    enum control_case c;
    struct scenario run;
    struct draw dr;
};

static int next_run_make(cavsim_sim *sim, struct next_run *nr, unsigned long long seed,
                         const char *case_name, const char *controller, struct diag *d)
{
    int k = control_case_parse(case_name ? case_name : "adaptive");
    if (k < 0)
        return diag_set(d, CAVSIM_EINVAL, NULL, 0, "case",
                        "unknown case '%s' (" CONTROL_CASES_LIST ")", case_name);
    nr->c = (enum control_case)k;
    int rc = run_scenario(sim, &nr->run, seed, controller, d);
    /* the output directory as it is now: none of the user's files in it */
    if (rc == CAV_OK && sim->out_dir[0])
        rc = run_out_check_dir(sim->out_dir, d);
    if (rc == CAV_OK && (rc = draw_make(&nr->dr, &nr->run.p, nr->run.p.seed)) != CAV_OK)
        diag_set(d, rc, NULL, 0, NULL, "cannot make the draw");
    return rc;
}

int cavsim_reset(cavsim_sim *sim, unsigned long long seed, const char *case_name,
                 const char *controller)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    struct diag d;
    diag_clear(&d);
    struct next_run *nr = calloc(1, sizeof *nr);
    if (!nr)
        return api_fail_msg(sim, CAVSIM_ENOMEM, "out of memory");
    if ((rc = next_run_make(sim, nr, seed, case_name, controller, &d)) != CAV_OK) {
        free(nr);
        return fail_with(sim, rc, &d);
    }
    end_run(sim); /* now the run before goes, and its result */
    api_result_clear(sim);
    sim->c = nr->c;
    sim->run = nr->run;
    sim->dr = nr->dr; /* sim's now: released by end_run */
    free(nr);
    size_t n_ids = (size_t)(sim->dr.n_cavs > 0 ? sim->dr.n_cavs : 1);
    sim->cmd_at = calloc(n_ids, sizeof *sim->cmd_at);
    sim->cmd_seen = calloc(n_ids, sizeof *sim->cmd_seen);
    rc = sim->cmd_at && sim->cmd_seen ? CAV_OK
                                      : diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK)
        rc = plant_factory(sim, &d);
    if (rc == CAV_OK && sim->out_dir[0])
        rc = api_tables_open(sim, &d);
    if (rc == CAV_OK)
        rc = experiment_label_run(&sim->stopper.f, NULL, sim->c, &d);
    if (rc == CAV_OK)
        rc = experiment_session_open_asking(&sim->run.p, &sim->dr, sim->c, &sim->stopper.f,
                                            &(struct plant_needs){sim->local_view, false},
                                            sim->rd_open ? &sim->rd->sink : NULL, &sim->s, &d);
    if (rc != CAV_OK) {
        end_run(sim);
        return fail_with(sim, rc, &d);
    }
    sim->have_run = true;
    return CAVSIM_OK;
}

/* CAVSIM_OK if sim has a run whose state can be read. */
int api_need_state(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (!sim->have_run || !sim->s)
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            sim->finished ? "the run is finished: reset for another"
                                          : "no run: call reset first");
    return CAVSIM_OK;
}

int cavsim_step(cavsim_sim *sim)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (experiment_session_done(sim->s))
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "the run is at its end (step %d of %d): reset for another",
                            experiment_session_step_index(sim->s), sim->run.p.n_steps);
    struct diag d;
    diag_clear(&d);
    rc = experiment_session_step(sim->s, &d);
    return rc == CAV_OK ? CAVSIM_OK : fail_with(sim, rc, &d);
}

int cavsim_run(cavsim_sim *sim)
{
    int rc = api_need_state(sim);
    while (rc == CAVSIM_OK && !experiment_session_done(sim->s))
        rc = cavsim_step(sim);
    return rc == CAVSIM_OK ? cavsim_finish(sim) : rc;
}

int cavsim_done(cavsim_sim *sim)
{
    int rc = api_enter(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (!sim->have_run)
        return api_fail_msg(sim, CAVSIM_EMISUSE, "no run: call reset first");
    return sim->finished || experiment_session_done(sim->s);
}

/*
 * Whether the commands pass: ids on the road, once each, a speed below V
 * only for an actuator; those to probes and inactive CAVs (releases) are
 * dropped from ids and u_kmh, whose first *n_act stay for the session.
 * O(n + CAVs): sim->cmd_at[id] is the CAV's index in the view + 1 (0: not
 * on the road) during the call, sim->cmd_seen[id] the call's stamp once
 * id was given.
 */
static int command_check(cavsim_sim *sim, int n, int *ids, double *u_kmh, int *n_act)
{
    const struct plant_view *v = experiment_session_view(sim->s);
    double vmax = experiment_session_params(sim->s)->v_kmh;
    int n_ids = sim->dr.n_cavs, rc = CAVSIM_OK, m = 0;
    unsigned stamp = ++sim->cmd_stamp;
    for (int k = 0; k < v->n_cavs; k++)
        if (v->cavs[k].id >= 0 && v->cavs[k].id < n_ids)
            sim->cmd_at[v->cavs[k].id] = k + 1;
    for (int i = 0; i < n && rc == CAVSIM_OK; i++) {
        bool known = ids[i] >= 0 && ids[i] < n_ids;
        if (known && sim->cmd_seen[ids[i]] == stamp) {
            rc = api_fail_msg(sim, CAVSIM_EINVAL, "command: CAV %d given twice", ids[i]);
            break;
        }
        if (known)
            sim->cmd_seen[ids[i]] = stamp;
        const struct plant_cav *c =
            known && sim->cmd_at[ids[i]] ? &v->cavs[sim->cmd_at[ids[i]] - 1] : NULL;
        if (!c || c->type == CAV_ACTUATOR) { /* the session names one that is not on the road */
            ids[m] = ids[i];
            u_kmh[m++] = u_kmh[i];
        } else if (!(u_kmh[i] >= vmax)) { /* NaN too */
            rc =
                api_fail_msg(sim, CAVSIM_EINVAL,
                             "command: CAV %d is %s, not an actuator: it takes only a release "
                             "(u >= V = %g km/h), not %g km/h",
                             ids[i], c->type == CAV_PROBE ? "a probe" : "inactive", vmax, u_kmh[i]);
        }
    }
    for (int k = 0; k < v->n_cavs; k++)
        if (v->cavs[k].id >= 0 && v->cavs[k].id < n_ids)
            sim->cmd_at[v->cavs[k].id] = 0;
    *n_act = m;
    return rc;
}

int cavsim_command(cavsim_sim *sim, int n, const int *ids, const double *u_kmh)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (n < 0 || (n > 0 && (!ids || !u_kmh)))
        return api_fail_msg(sim, CAVSIM_EMISUSE, "command: expected n >= 0 ids and speeds");
    if (n > sim->cmd_cap) { /* the caller's arrays stay as given: copies checked */
        int *ni = realloc(sim->cmd_ids, (size_t)n * sizeof *ni);
        if (ni)
            sim->cmd_ids = ni;
        double *nu = ni ? realloc(sim->cmd_u, (size_t)n * sizeof *nu) : NULL;
        if (!nu)
            return api_fail_msg(sim, CAVSIM_ENOMEM, "out of memory");
        sim->cmd_u = nu;
        sim->cmd_cap = n;
    }
    if (n > 0) {
        memcpy(sim->cmd_ids, ids, (size_t)n * sizeof *ids);
        memcpy(sim->cmd_u, u_kmh, (size_t)n * sizeof *u_kmh);
    }
    int n_act = 0;
    if ((rc = command_check(sim, n, sim->cmd_ids, sim->cmd_u, &n_act)) != CAVSIM_OK)
        return rc;
    struct diag d;
    diag_clear(&d);
    rc = experiment_session_override(sim->s, n_act, sim->cmd_ids, sim->cmd_u, &d);
    return rc == CAV_OK ? CAVSIM_OK : fail_with(sim, rc, &d);
}
