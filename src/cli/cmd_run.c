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
#include "plant/plant_registry.h"

#include <cavsim.h>

/* The plant cavsim run asks for (plant_resolve's rule, as every command). */
static int run_plant_name(const struct plant_choice *pc, const char **name, struct diag *d)
{
    const struct plant_kind *k = NULL;
    int rc = plant_resolve(pc->name, pc->sumo_option_seen, "--plant", &k, d);
    *name = k ? k->name : NULL;
    return rc;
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

/* The line cavsim run prints of sim's finished run (cli_run_line_print),
 * its values read through the public interface. */
static void run_line(cavsim_sim *sim, struct cli_run_line *l, char text[4][256])
{
    const char *tname[4] = {"scenario", "plant", "case", "seed"};
    const char *vname[CLI_RUN_LINE_VALUES] = {
        "tts_veh_h",       "tts_min_veh_h", "tts_unc_veh_h", "tts_free_veh_h", "delay_ratio",
        "removable_ratio", "messages",      "fuel_kg",       "fuel_ratio",     "co2_kg"};
    for (int k = 0; k < 4; k++)
        if (cavsim_result_text(sim, cavsim_result_index(tname[k]), text[k], sizeof text[k]) != 0)
            text[k][0] = '\0';
    for (int k = 0; k < CLI_RUN_LINE_VALUES; k++)
        if (cavsim_result_value(sim, cavsim_result_index(vname[k]), &l->v[k]) != 0)
            l->v[k] = NAN;
    l->scenario = text[0];
    l->plant = text[1];
    l->case_name = text[2];
    l->seed = text[3];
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
        rc = cavsim_set_stop(sim, cli_stop_check, NULL, ro->dir);
    if (rc == CAVSIM_OK)
        rc = cavsim_reset(sim, CAVSIM_SEED_SCENARIO, control_case_name(a->cc), NULL);
    if (rc == CAVSIM_OK && (rc = cavsim_run(sim)) == CAVSIM_OK) {
        struct cli_run_line l;
        char text[4][256];
        run_line(sim, &l, text);
        cli_run_line_format(line, 2 * RUN_DIR_PATH_MAX, &l, ro->dir);
    }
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
