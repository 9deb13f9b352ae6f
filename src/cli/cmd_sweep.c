/*
 * cmd_sweep.c - `cavsim sweep`: the grid of a scenario into FILE.csv
 * (batch/sweep.h runs it: workers, resumption, signals); here only its
 * options and its last line.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_common.h"
#include "batch/sweep.h"

static int parse_positive(const char *opt, const char *text, int *out)
{
    char *end;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < 1 || v > 1000000) {
        fprintf(stderr, "cavsim: sweep: %s: expected a whole number from 1 to 1000000, got '%s'\n",
                opt, text);
        return EXIT_INPUT;
    }
    *out = (int)v;
    return 0;
}

/* One of sweep's own options into o; 0 to go on, else an exit status. */
static int sweep_option(enum cli_opt id, const char *v, struct sweep_options *o,
                        struct plant_choice *plant, struct diag *d)
{
    int rc;
    switch (id) {
    case CLI_OPT_OUT: o->out_path = v; return 0;
    case CLI_OPT_RUNS: return parse_positive("--runs", v, &o->runs);
    case CLI_OPT_JOBS: return parse_positive("--jobs", v, &o->jobs);
    case CLI_OPT_SHARD:
        rc = sweep_parse_shard(v, &o->shard_k, &o->shard_m, d);
        return rc == CAV_OK ? 0 : cli_fail(rc, d);
    case CLI_OPT_STOP_AFTER_JOBS: o->stop_after_jobs = atoi(v); return 0;
    case CLI_OPT_PLANT: plant->name = v; return 0;
    case CLI_OPT_QUIET: o->progress = false; return 0;
    case CLI_OPT_FILL_IN: o->fill_in = true; return 0;
    default: return EXIT_INPUT; /* defensive: an option of the table not handled */
    }
}

/* Parse sweep's options; -1 to go on, else an exit status (its line printed). */
static int parse_sweep_args(int argc, char **argv, struct override_list *ol,
                            struct sweep_options *o, struct plant_choice *plant)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_SWEEP, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK, status;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (cli_shared_option(id, v, ol, plant, &rc, &d)) {
            if (rc != CAV_OK)
                return cli_fail(rc, &d);
        } else if ((status = sweep_option(id, v, o, plant, &d)) != 0) {
            return status;
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(CLI_SWEEP, "%s", "expected exactly one SCENARIO file");
    if (!o->out_path)
        return cli_usage_error(CLI_SWEEP, "%s", "--out FILE.csv is required");
    if (!o->out_path[0])
        return cli_usage_error(CLI_SWEEP, "%s", "--out: expected a file, got an empty path");
    return -1;
}

/* SUMO's own outputs of a sweep: FILE.sumo/ beside FILE.csv. */
static int sweep_output_root(struct plant_choice *plant, const char *out_path, struct diag *d)
{
    size_t stem = strlen(out_path);
    if (stem > 4 && strcmp(out_path + stem - 4, ".csv") == 0)
        stem -= 4;
    if (snprintf(plant->sumo.output_root, sizeof plant->sumo.output_root, "%.*s.sumo", (int)stem,
                 out_path) >= (int)sizeof plant->sumo.output_root)
        return diag_set(d, CAV_EINVAL, out_path, 0, NULL, "path too long");
    return CAV_OK;
}

/* The sweep of s (loaded from path with ol) by o; an exit status, its line printed. */
static int sweep_command(int argc, char **argv, const struct override_list *ol,
                         struct sweep_options *o, struct diag *d)
{
    struct scenario *s = malloc(sizeof *s);
    char *cmdline = malloc(8192);
    if (!s || !cmdline) {
        free(s);
        free(cmdline);
        return cli_fail(diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), d);
    }
    cli_join_argv(cmdline, 8192, argc, argv);
    o->command_line = cmdline;
    struct sweep_report rep = {0};
    int status = 0, rc = cli_load_with_overrides(s, argv[optind], ol, d);
    if (rc == CAV_OK)
        rc = sweep_run(s, o, &rep, d);
    if (rc != CAV_OK)
        status =
            rep.signal && rc == CAV_EIO ? (cli_fail(rc, d), 128 + rep.signal) : cli_fail(rc, d);
    else if (o->progress)
        fprintf(stderr, "sweep: %s complete: %ld jobs (%ld run now, %ld already there)\n",
                o->out_path, rep.jobs_total, rep.jobs_done, rep.jobs_skipped);
    free(s);
    free(cmdline);
    return status;
}

int cmd_sweep(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct override_list ol = {0, calloc((size_t)argc + 1, sizeof(char *))};
    struct sweep_options o;
    sweep_options_default(&o);
    struct plant_choice plant;
    plant_choice_init(&plant);
    struct diag d;
    diag_clear(&d);
    if (!ol.kv)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int status = parse_sweep_args(argc, argv, &ol, &o, &plant);
    if (status < 0) {
        int rc;
        if ((rc = sweep_output_root(&plant, o.out_path, &d)) == CAV_OK &&
            (rc = plant_choose(&plant, &o.pf, &d)) == CAV_OK)
            status = sweep_command(argc, argv, &ol, &o, &d);
        else
            status = cli_fail(rc, &d);
    }
    plant_choice_release(&plant);
    override_free(&ol);
    return status;
}
