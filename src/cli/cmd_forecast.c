/*
 * cmd_forecast.c - `cavsim forecast`: how far the observer's CTM sees
 * (experiment/forecast.h).  For each of --runs draws (seeds as a sweep's,
 * draw_run_seed of the base seed) and each case (none, adaptive, full, or
 * the --case given), one run with forecasts every 300 s, a row per lead:
 *   plant,run,seed,case,lead_min,origins,rmse_vehkm,tts_pred_veh_h,
 *   tts_plant_veh_h,tts_abs_err_veh_h
 * (the TTS summed over the run's origins).  FILE must not exist (nothing
 * is replaced); it is written row by row.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/sweep_progress.h"
#include "cli/cli_common.h"
#include "core/draw.h"
#include "experiment/forecast.h"
#include "util/csvio.h"
#include "util/safefile.h"

#define FORECAST_EVERY_S 300.0

struct forecast_args {
    struct override_list ol;
    const char *out;
    int runs;
    int cc; /* -1: none, adaptive and full */
    struct plant_choice plant;
};

static int parse_forecast_args(int argc, char **argv, struct forecast_args *a)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_FORECAST, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (cli_shared_option(id, v, &a->ol, &a->plant, &rc, &d)) {
            if (rc != CAV_OK)
                return cli_fail(rc, &d);
        } else if (id == CLI_OPT_OUT) {
            a->out = v;
        } else if (id == CLI_OPT_PLANT) {
            a->plant.name = v;
        } else if (id == CLI_OPT_RUNS) {
            char *end;
            long r = strtol(v, &end, 10);
            if (end == v || *end || r < 1 || r > 100000)
                return cli_usage_error(CLI_FORECAST, "--runs: expected 1 to 100000, got '%s'", v);
            a->runs = (int)r;
        } else if (id == CLI_OPT_CASE) {
            a->cc = control_case_parse(v);
            if (a->cc < 0)
                return cli_usage_error(CLI_FORECAST,
                                       "--case: unknown case '%s' (" CONTROL_CASES_LIST ")", v);
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(CLI_FORECAST, "%s", "expected exactly one SCENARIO file");
    if (!a->out || !a->out[0])
        return cli_usage_error(CLI_FORECAST, "%s", "--out FILE.csv is required");
    return -1;
}

/* The rows of one run's forecasts. */
static void write_rows(struct csv_writer *w, const char *plant, int run, uint64_t seed,
                       enum control_case c, const struct forecast_result *fr)
{
    for (int l = 0; l < FORECAST_N_LEADS; l++) {
        const struct forecast_lead *fl = &fr->lead[l];
        csv_field_str(w, plant);
        csv_field_int(w, run);
        char s[32];
        snprintf(s, sizeof s, "%llu", (unsigned long long)seed);
        csv_field_str(w, s);
        csv_field_str(w, control_case_name(c));
        csv_field_num(w, forecast_leads_s[l] / 60.0, 10);
        csv_field_int(w, fl->origins);
        csv_field_num(w, fl->cells > 0 ? sqrt(fl->sq_err / fl->cells) : NAN, 10);
        csv_field_num(w, fl->tts_pred_veh_h, 10);
        csv_field_num(w, fl->tts_plant_veh_h, 10);
        csv_field_num(w, fl->tts_abs_err_veh_h, 10);
        csv_row_end(w);
    }
}

/* Every draw and case of a into w. */
static int forecast_all(const struct scenario *s, struct forecast_args *a, struct csv_writer *w,
                        struct diag *d)
{
    const struct plant_factory *pf = NULL;
    int rc = plant_choose(&a->plant, &pf, d);
    const enum control_case cases[3] = {CASE_NONE, CASE_ADAPTIVE, CASE_FULL};
    struct sweep_progress pg; /* a job: one run of a draw and case */
    sweep_progress_start(&pg, "forecast", true, (long)a->runs * (a->cc >= 0 ? 1 : 3));
    for (int run = 0; rc == CAV_OK && run < a->runs; run++) {
        uint64_t seed = draw_run_seed(s->p.seed, run);
        struct draw dr;
        if ((rc = draw_make(&dr, &s->p, seed)) != CAV_OK) {
            diag_set(d, rc, NULL, 0, NULL, "cannot make the draw");
            break;
        }
        for (int k = 0; rc == CAV_OK && k < 3; k++) {
            enum control_case c = a->cc >= 0 ? (enum control_case)a->cc : cases[k];
            struct forecast_result fr;
            if ((rc = experiment_forecast(&s->p, &dr, c, pf, FORECAST_EVERY_S, &fr, d)) == CAV_OK)
                write_rows(w, pf->name, run, seed, c, &fr);
            pg.done += rc == CAV_OK;
            sweep_progress_show(&pg, false);
            if (a->cc >= 0)
                break;
        }
        draw_release(&dr);
    }
    sweep_progress_show(&pg, true);
    plant_choice_release(&a->plant);
    return rc;
}

int cmd_forecast(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct forecast_args a = {{0, calloc((size_t)argc + 1, sizeof(char *))}, NULL, 1, -1, {0}};
    plant_choice_init(&a.plant);
    struct diag d;
    diag_clear(&d);
    if (!a.ol.kv)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int status = parse_forecast_args(argc, argv, &a);
    struct scenario *s = status < 0 ? malloc(sizeof *s) : NULL;
    if (status < 0) {
        int rc = s ? cli_load_with_overrides(s, argv[optind], &a.ol, &d)
                   : diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
        if (rc == CAV_OK && safefile_exists(a.out))
            rc = diag_set(&d, CAV_EINVAL, a.out, 0, "--out",
                          "exists: forecast writes a new file only (nothing written)");
        struct csv_writer w;
        if (rc == CAV_OK && (rc = csv_writer_open(&w, a.out, "w", &d)) == CAV_OK) {
            w.flush_each_row = true;
            static const char *const header[] = {"plant",
                                                 "run",
                                                 "seed",
                                                 "case",
                                                 "lead_min",
                                                 "origins",
                                                 "rmse_vehkm",
                                                 "tts_pred_veh_h",
                                                 "tts_plant_veh_h",
                                                 "tts_abs_err_veh_h",
                                                 NULL};
            csv_header(&w, header);
            rc = forecast_all(s, &a, &w, &d);
            struct diag d2;
            int rc2 = csv_writer_close(&w, &d2);
            if (rc == CAV_OK && rc2 != CAV_OK)
                rc = rc2, d = d2;
        }
        status = rc == CAV_OK ? 0 : cli_fail(rc, &d);
    }
    free(s);
    override_free(&a.ol);
    return status;
}
