/*
 * cmd_run.c - `cavsim run`: one case of one scenario into DIR, through the
 * public interface (include/cavsim.h) as any other client would.  A
 * params.ini given as the scenario says how its run was made (case, plant,
 * SUMO options: cli_plant.h's trust rule).  The run goes into a temporary
 * beside DIR, swapped in at the end (io/run_output.h's run_out); SIGINT or
 * SIGTERM drops the temporary (exit 128 + N).  Prints one line per run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_common.h"
#include "cli/cli_stop.h"

#include <cavsim.h>

/* The plant cavsim run asks for (plant_choose's rule), checked as there. */
static int run_plant_name(const struct plant_choice *pc, const char **name, struct diag *d)
{
    *name = pc->name ? pc->name : pc->sumo_option_seen ? "sumo" : "ctm";
    if (strcmp(*name, "ctm") == 0 && pc->sumo_option_seen)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "SUMO options given with --plant ctm");
    if (strcmp(*name, "ctm") != 0 && strcmp(*name, "sumo") != 0)
        return diag_set(d, CAV_EINVAL, "--plant", 0, NULL, "unknown plant '%s' (ctm or sumo)",
                        *name);
    return CAV_OK;
}

/* sim's plant: pc's, its SUMO options as "key=value" in the order applied. */
static int run_set_plant(cavsim_sim *sim, const char *name, const struct plant_choice *pc)
{
    char *kv[RUN_RECORD_OPTS_MAX];
    int n = 0, rc = CAVSIM_OK;
    for (int i = 0; i < pc->n_opts && rc == CAVSIM_OK; i++) {
        size_t len = strlen(pc->opt_key[i]) + strlen(pc->opt_val[i]) + 2;
        if (!(kv[n] = malloc(len)))
            rc = CAVSIM_ENOMEM;
        else
            snprintf(kv[n++], len, "%s=%s", pc->opt_key[i], pc->opt_val[i]);
    }
    if (rc == CAVSIM_OK)
        rc = cavsim_set_plant(sim, name, (const char *const *)kv, n);
    for (int i = 0; i < n; i++)
        free(kv[i]);
    return rc;
}

static int run_stop_check(void *ctx)
{
    (void)ctx;
    return stop_signal_caught();
}

/* The line cavsim run prints of sim's finished run into line. */
static void run_line(cavsim_sim *sim, const char *dir, char *line, size_t size)
{
    char text[4][256];
    const char *tname[4] = {"scenario", "plant", "case", "seed"};
    const char *vname[9] = {"tts_veh_h",      "tts_min_veh_h", "tts_unc_veh_h",
                            "tts_free_veh_h", "delay_ratio",   "removable_ratio",
                            "messages",       "fuel_kg",       "fuel_ratio"};
    double v[10];
    for (int k = 0; k < 4; k++)
        if (cavsim_result_text(sim, cavsim_result_index(tname[k]), text[k], sizeof text[k]) != 0)
            text[k][0] = '\0';
    for (int k = 0; k < 9; k++)
        if (cavsim_result_value(sim, cavsim_result_index(vname[k]), &v[k]) != 0)
            v[k] = NAN;
    if (cavsim_result_value(sim, cavsim_result_index("co2_kg"), &v[9]) != 0)
        v[9] = NAN;
    char removable[32] = "n/a";
    if (!isnan(v[5]))
        snprintf(removable, sizeof removable, "%.4f", v[5]);
    char fuel[96] = "";
    if (!isnan(v[7]))
        snprintf(fuel, sizeof fuel, ", fuel %.1f kg (ratio %.4f), CO2 %.1f kg", v[7], v[8], v[9]);
    snprintf(line, size,
             "%s %s case=%s seed=%s: tts %.3f veh*h (min %.3f, uncontrolled %.3f, no waves "
             "%.3f), delay ratio %.4f, removable ratio %s, messages %lld%s -> %s\n",
             text[0], text[1], text[2], text[3], v[0], v[1], v[2], v[3], v[4], removable,
             (long long)v[6], fuel, dir);
}

/* A failed run: its directory dropped (run_out_abort), sim's message
 * printed with the temporary's name as DIR's (run_out_rename_diag) and
 * what the abort adds; the exit status (128 + N after signal N). */
static int run_fail(int rc, const char *msg, struct run_out *ro)
{
    struct diag tail;
    diag_clear(&tail);
    run_out_abort(ro, &tail); /* tail.reason: what it says of the old DIR */
    size_t n = strlen(ro->tmp);
    if (ro->had_old && strncmp(msg, ro->tmp, n) == 0)
        fprintf(stderr, "cavsim: %s%s%s\n", ro->dir, msg + n, tail.reason);
    else
        fprintf(stderr, "cavsim: %s%s\n", msg, tail.reason);
    return stop_signal_caught() ? 128 + stop_signal_caught() : cli_exit_code(rc);
}

/* Case cc of sim into ro's temporary, swapped in at the end; the exit status. */
static int run_into(cavsim_sim *sim, const struct run_args *a, struct run_out *ro, struct diag *d)
{
    char *line = malloc(2 * RUN_DIR_PATH_MAX);
    int rc = line ? cavsim_set_output_dir(sim, ro->tmp) : CAVSIM_ENOMEM;
    if (rc == CAVSIM_OK)
        rc = cavsim_set_stop(sim, run_stop_check, NULL, ro->dir);
    if (rc == CAVSIM_OK)
        rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, control_case_name(a->cc), NULL);
    if (rc == CAVSIM_OK && (rc = cavsim_run(sim)) == CAVSIM_OK)
        run_line(sim, ro->dir, line, 2 * RUN_DIR_PATH_MAX);
    char msg[1200];
    snprintf(msg, sizeof msg, "%s",
             rc == CAVSIM_ENOMEM && !line ? "out of memory" : cavsim_errmsg(sim));
    cavsim_close(&sim); /* the tables and SUMO closed before the swap */
    if (rc != CAVSIM_OK) {
        free(line);
        return run_fail(rc, msg, ro);
    }
    rc = cli_run_out_end(ro, rc, d);
    if (rc == CAV_OK) {
        fputs(line, stdout);
        fflush(stdout);
    }
    free(line);
    return rc == CAV_OK ? 0 : cli_fail_or_signal(rc, d);
}

/*
 * The run of `cavsim run`: the record of path (its #@run lines) taken in,
 * then case a->cc of sim into a fresh temporary beside the output
 * directory, swapped in at the end.  Closes sim.  Returns an exit status;
 * its line is printed.
 */
static int run_command(const char *prog, int argc, char **argv, char **typed, struct run_args *a,
                       cavsim_sim *sim, struct run_record *rec, struct diag *d)
{
    const char *path = argv[optind], *plant = NULL;
    struct refused rf;
    int rc = run_output_read_record(path, rec, d);
    if (rc == CAV_OK && !a->case_seen && rec->case_name[0]) {
        int k = control_case_parse(rec->case_name);
        if (k < 0)
            rc = diag_set(d, CAV_EPARSE, path, 0, "case", "unknown case '%s'", rec->case_name);
        else
            a->cc = (enum control_case)k;
    }
    if (rc == CAV_OK)
        rc = plant_choice_take_record(&a->plant, rec, &rf, d);
    if (rc == CAV_OK && rf.n > 0) {
        cavsim_close(&sim);
        return refuse_file_options(prog, argc, typed, path, rec, &rf);
    }
    if (rc == CAV_OK && (rc = run_plant_name(&a->plant, &plant, d)) == CAV_OK &&
        (rc = run_set_plant(sim, plant, &a->plant)) != CAVSIM_OK) { /* before any file */
        fprintf(stderr, "cavsim: %s\n", cavsim_errmsg(sim));
        cavsim_close(&sim);
        return cli_exit_code(rc);
    }
    if (rc == CAV_OK && (rc = cavsim_set_output_dir(sim, a->out_dir)) != CAVSIM_OK) {
        fprintf(stderr, "cavsim: %s\n", cavsim_errmsg(sim));
        cavsim_close(&sim);
        return cli_exit_code(rc);
    }
    struct run_out *ro = malloc(sizeof *ro);
    if (!ro)
        rc = diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    struct cli_stop cs;
    cli_stop_begin(&cs);
    int status = -1;
    if (rc == CAV_OK && (rc = run_out_begin(ro, a->out_dir, RUN_OUT_RUN, d)) == CAV_OK) {
        cli_note_stale(ro);
        status = run_into(sim, a, ro, d);
        sim = NULL;
    }
    cavsim_close(&sim);
    cli_stop_end(&cs);
    free(ro);
    if (status >= 0)
        return status;
    return rc == CAV_OK ? 0 : cli_fail_or_signal(rc, d);
}

int cmd_run(const char *prog, int argc, char **argv)
{
    struct run_args a = {
        {0, calloc((size_t)argc + 1, sizeof(char *))}, NULL, CASE_NONE, false, false, {0}};
    plant_choice_init(&a.plant);
    struct diag d;
    diag_clear(&d);
    if (!a.ol.kv)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    /* the words as typed, before getopt reorders argv (for refuse_file_options) */
    char **typed = calloc((size_t)argc + 1, sizeof(char *));
    if (typed)
        memcpy(typed, argv, (size_t)argc * sizeof(char *));
    int status = typed ? cli_parse_run_args(CLI_RUN, argc, argv, &a)
                       : cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    if (status >= 0)
        goto out;
    /* a params.ini says how its run was made: case, plant, SUMO options */
    struct run_record *rec = calloc(1, sizeof *rec);
    cavsim_sim *sim = NULL;
    char err[1200];
    int rc = rec ? cavsim_open(argv[optind], NULL, (const char *const *)a.ol.kv, a.ol.n, &sim, err,
                               sizeof err)
                 : CAVSIM_ENOMEM;
    if (rc == CAVSIM_OK)
        status = run_command(prog, argc, argv, typed, &a, sim, rec, &d);
    else
        status = (fprintf(stderr, "cavsim: %s\n", rec ? err : "out of memory"), cli_exit_code(rc));
    plant_choice_release(&a.plant);
    free(rec);
out:
    free(typed);
    override_free(&a.ol);
    return status;
}
