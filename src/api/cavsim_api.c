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
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
                   CAVSIM_EPLANT == CAV_EPLANT && CAVSIM_ECONFLICT == CAV_ECONFLICT,
               "the public codes are cavsim's own");

/*
 * libsumo keeps one simulation per process in its own globals, so the one
 * piece of process state here mirrors it: whether a handle holds the
 * libsumo backend.  (The house rule of no globals gives way to the
 * library's: this flag is what makes the second open a clear error rather
 * than a crash inside SUMO.)
 */
static atomic_flag libsumo_taken = ATOMIC_FLAG_INIT;

const char *cavsim_strerror(int code)
{
    return code == CAVSIM_EMISUSE ? "call out of order" : cav_strerror(code);
}

int cavsim_api_version(void)
{
    return CAVSIM_API_VERSION;
}

/* rc with sim's message from d ("file:line: field: reason"). */
static int fail_with(cavsim_sim *sim, int rc, const struct diag *d)
{
    diag_format(d, sim->err, sizeof sim->err);
    return rc;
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

int cavsim_open(const char *path, const char *text, const char *const *overrides, int n_overrides,
                cavsim_sim **simp, char *errbuf, size_t errsize)
{
    struct diag d;
    diag_clear(&d);
    *simp = NULL;
    cavsim_sim *sim = calloc(1, sizeof *sim);
    int rc = sim ? CAV_OK : diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK && n_overrides < 0)
        rc = diag_set(&d, CAV_EINVAL, NULL, 0, NULL, "negative count of overrides");
    if (rc == CAV_OK)
        rc = load_scenario(&sim->base, path, text, overrides, n_overrides, &d);
    if (rc != CAV_OK) {
        if (errbuf && errsize > 0)
            diag_format(&d, errbuf, errsize);
        free(sim);
        return rc;
    }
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
    sim->have_run = false;
    sim->finished = false;
}

void cavsim_close(cavsim_sim *sim)
{
    if (!sim)
        return;
    end_run(sim);
    if (sim->sumo_made)
        plant_factory_release(&sim->sumo_factory);
    plant_factory_release(&sim->plain_factory);
    if (sim->holds_libsumo)
        atomic_flag_clear(&libsumo_taken);
    for (int i = 0; i < sim->n_opts; i++)
        free(sim->opt_val[i]);
    free(sim->rd);
    free(sim);
}

/* Whether the plant may still be chosen: no SUMO started yet. */
static int plant_settable(cavsim_sim *sim)
{
    if (sim->sumo_made)
        return api_fail_msg(sim, CAVSIM_EMISUSE,
                            "the SUMO plant has started: its plant and output directory are fixed");
    return CAVSIM_OK;
}

/* One "key=value" SUMO option into sim (recorded for params.ini). */
static int plant_option(cavsim_sim *sim, const char *kv, struct diag *d)
{
    const char *eq = strchr(kv, '=');
    size_t klen = eq ? (size_t)(eq - kv) : strlen(kv);
    if (sim->n_opts >= RUN_RECORD_OPTS_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "more than %d SUMO options",
                        RUN_RECORD_OPTS_MAX);
    if (klen == 0 || klen >= sizeof sim->opt_key[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "SUMO option '%s': expected key=value", kv);
    int i = sim->n_opts;
    memcpy(sim->opt_key[i], kv, klen);
    sim->opt_key[i][klen] = '\0';
    sim->opt_val[i] = strdup(eq ? eq + 1 : "1");
    if (!sim->opt_val[i])
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    sim->n_opts++;
    return sumo_options_set(&sim->sumo, sim->opt_key[i], sim->opt_val[i], d);
}

int cavsim_set_plant(cavsim_sim *sim, const char *plant, const char *const *options, int n_options)
{
    struct diag d;
    diag_clear(&d);
    int rc = plant_settable(sim);
    if (rc != CAVSIM_OK)
        return rc;
    const struct plant_kind *k; /* the rule of every front end */
    if ((rc = plant_resolve(plant ? plant : "(null)", n_options > 0, "plant", &k, &d)) != CAV_OK)
        return fail_with(sim, rc, &d);
    /* a controller acting from the actuators' gaps needs a plant that has
     * them; one with speed-limit signs a network SUMO can build them on */
    if ((rc = controller_check_plant(&sim->base.p, plant, k->caps.local_view, &d)) != CAV_OK)
        return fail_with(sim, rc, &d);
    for (int i = 0; i < sim->n_opts; i++)
        free(sim->opt_val[i]);
    sim->n_opts = 0;
    sumo_options_default(&sim->sumo);
    for (int i = 0; i < n_options && rc == CAV_OK; i++)
        rc = plant_option(sim, options[i], &d);
    if (rc != CAV_OK)
        return fail_with(sim, rc, &d);
    snprintf(sim->plant, sizeof sim->plant, "%s", plant);
    return CAVSIM_OK;
}

int cavsim_set_output_dir(cavsim_sim *sim, const char *dir)
{
    struct diag d;
    diag_clear(&d);
    int rc = plant_settable(sim);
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
    sim->stop = stop;
    sim->stop_ctx = ctx;
    snprintf(sim->stop_where, sizeof sim->stop_where, "%s", where ? where : "");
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

/* The scenario of the next run: the one opened, with seed and controller. */
static int run_scenario(cavsim_sim *sim, unsigned long long seed, const char *controller,
                        struct diag *d)
{
    sim->run = sim->base;
    int rc = CAV_OK;
    if (seed != CAVSIM_SEED_SCENARIO) {
        char kv[96];
        snprintf(kv, sizeof kv, "seed=%llu", seed);
        rc = scenario_override(&sim->run, kv, d);
    }
    if (rc == CAV_OK && controller) {
        if (strlen(controller) >= CONTROLLER_VARIANT_MAX)
            return diag_set(d, CAV_EINVAL, NULL, 0, "controller", "name too long");
        rc = scenario_apply_variant(&sim->run, controller, d); /* a name or a sweep's variant */
    }
    return rc;
}

int cavsim_reset(cavsim_sim *sim, unsigned long long seed, const char *case_name,
                 const char *controller)
{
    struct diag d;
    diag_clear(&d);
    end_run(sim);
    int k = control_case_parse(case_name ? case_name : "adaptive");
    if (k < 0)
        return api_fail_msg(sim, CAVSIM_EINVAL, "case: unknown case '%s' (" CONTROL_CASES_LIST ")",
                            case_name);
    sim->c = (enum control_case)k;
    int rc = run_scenario(sim, seed, controller, &d);
    if (rc == CAV_OK && (rc = draw_make(&sim->dr, &sim->run.p, sim->run.p.seed)) != CAV_OK)
        diag_set(&d, rc, NULL, 0, NULL, "cannot make the draw");
    if (rc == CAV_OK)
        rc = plant_factory(sim, &d);
    if (rc == CAV_OK && sim->out_dir[0])
        rc = api_tables_open(sim, &d);
    if (rc == CAV_OK)
        rc = experiment_label_run(&sim->stopper.f, NULL, sim->c, &d);
    if (rc == CAV_OK)
        rc = experiment_session_open(&sim->run.p, &sim->dr, sim->c, &sim->stopper.f,
                                     sim->rd_open ? &sim->rd->sink : NULL, &sim->s, &d);
    if (rc != CAV_OK) {
        end_run(sim);
        return fail_with(sim, rc, &d);
    }
    sim->have_run = true;
    sim->err[0] = '\0';
    return CAVSIM_OK;
}

/* CAVSIM_OK if sim has a run whose state can be read. */
int api_need_state(cavsim_sim *sim)
{
    if (!sim)
        return CAVSIM_EMISUSE;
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

int cavsim_done(const cavsim_sim *sim)
{
    if (!sim || !sim->have_run)
        return -1;
    return sim->finished || experiment_session_done(sim->s);
}

int cavsim_command(cavsim_sim *sim, int n, const int *ids, const double *u_kmh)
{
    int rc = api_need_state(sim);
    if (rc != CAVSIM_OK)
        return rc;
    if (n < 0 || (n > 0 && (!ids || !u_kmh)))
        return api_fail_msg(sim, CAVSIM_EINVAL, "command: expected n >= 0 ids and speeds");
    struct diag d;
    diag_clear(&d);
    rc = experiment_session_override(sim->s, n, ids, u_kmh, &d);
    return rc == CAV_OK ? CAVSIM_OK : fail_with(sim, rc, &d);
}
