/*
 * cli_common.c - what the commands share (see cli_common.h): exit status
 * and error line, overrides, the options of run and compare, the end of a
 * command that writes a run directory.
 */
#include "cli/cli_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_stop.h"

int cli_exit_code(int rc)
{
    switch (rc) {
    case CAV_OK: return 0;
    case CAV_EPARSE:
    case CAV_EINVAL:
    case CAV_ECONFLICT: return EXIT_INPUT;
    default: return EXIT_RUNTIME;
    }
}

int cli_fail(int rc, const struct diag *d)
{
    char buf[1200];
    diag_format(d, buf, sizeof buf);
    fprintf(stderr, "cavsim: %s\n", buf);
    return cli_exit_code(rc);
}

/* ---- options and scenarios ---- */

int override_add(struct override_list *ol, const char *key, const char *value)
{
    size_t len = strlen(value) + (key ? strlen(key) + 1 : 0) + 1;
    char *s = malloc(len);
    if (!s)
        return CAV_ENOMEM;
    if (key)
        snprintf(s, len, "%s=%s", key, value);
    else
        snprintf(s, len, "%s", value);
    ol->kv[ol->n++] = s;
    return CAV_OK;
}

void override_free(struct override_list *ol)
{
    for (int i = 0; i < ol->n; i++)
        free(ol->kv[i]);
    free(ol->kv);
}

int cli_load_with_overrides(struct scenario *s, const char *path, const struct override_list *ol,
                            struct diag *d)
{
    int rc = scenario_load(s, path, d);
    if (rc == CAV_OK)
        rc = scenario_override_all(s, (const char *const *)ol->kv, ol->n, d);
    if (rc == CAV_OK)
        rc = scenario_check_trust(s, d);
    return rc;
}

/*
 * An option that sets a scenario key (--seed N: seed=N; --set key=value)
 * goes into ol, a SUMO option into pc (either may be NULL for a command
 * without them).  Returns true if o was one of them, with *rc its result.
 */
bool cli_shared_option(enum cli_opt id, const char *value, struct override_list *ol,
                       struct plant_choice *pc, int *rc, struct diag *d)
{
    const struct cli_option *o = &cli_options[id];
    if (o->scenario_key && ol) {
        *rc = override_add(ol, o->scenario_key[0] ? o->scenario_key : NULL, value);
        if (*rc != CAV_OK)
            diag_set(d, *rc, NULL, 0, NULL, "out of memory");
        return true;
    }
    if (o->sumo && pc) {
        *rc = cli_plant_option(pc, o, value, d);
        return true;
    }
    return false;
}

/* The whole command line, for the sweep's sidecar. */
void cli_join_argv(char *buf, size_t size, int argc, char **argv)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < argc && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? " " : "", argv[i]);
}

/* Parse the options of run or compare (cli_common.h). */
int cli_parse_run_args(enum cli_command cmd, int argc, char **argv, struct run_args *a)
{
    struct cli_parser cp;
    cli_parser_init(&cp, cmd, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (cli_shared_option(id, v, &a->ol, &a->plant, &rc, &d)) {
            if (rc != CAV_OK)
                return cli_fail(rc, &d);
            continue;
        }
        switch (id) {
        case CLI_OPT_CASE: {
            int k = control_case_parse(v);
            if (k < 0)
                return cli_usage_error(cmd, "--case: unknown case '%s' (" CONTROL_CASES_LIST ")",
                                       v);
            a->cc = (enum control_case)k;
            a->all_cases = false;
            a->case_seen = true;
            break;
        }
        case CLI_OPT_OUT: a->out_dir = v; break;
        case CLI_OPT_PLANT: a->plant.name = v; break;
        case CLI_OPT_KEYS: scenario_print_keys(stdout); return 0;
        default: return EXIT_INPUT; /* defensive: an option of the table not handled */
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(cmd, "%s", "expected exactly one SCENARIO file");
    if (!a->out_dir)
        return cli_usage_error(cmd, "%s", "--out DIR is required");
    if (!a->out_dir[0])
        return cli_usage_error(cmd, "%s", "--out: expected a directory, got an empty path");
    return -1;
}

/* The temporaries of other commands that run_out_begin left beside DIR: a
 * note each (not an error: the command goes on). */
void cli_note_stale(const struct run_out *ro)
{
    for (int i = 0; i < ro->n_stale && i < RUN_OUT_STALE_MAX; i++)
        fprintf(stderr,
                "cavsim: %s: note: a temporary of another cavsim command, left as it is "
                "(remove it if no command is writing %s)\n",
                ro->stale[i], ro->dir);
}

/* Swap a finished command's directory in, or (rc an error, or a signal
 * noted) drop what it wrote; rc or the error of the swap. */
int cli_run_out_end(struct run_out *ro, int rc, struct diag *d)
{
    if (rc == CAV_OK && stop_signal_caught())
        rc = cli_stop_diag(ro->dir, d);
    if (rc == CAV_OK)
        return run_out_commit(ro, d);
    run_out_abort(ro, d);
    return rc;
}

/* The failure's line; the exit status 128 + N if signal N stopped the command. */
int cli_fail_or_signal(int rc, const struct diag *d)
{
    int status = cli_fail(rc, d);
    return stop_signal_caught() ? 128 + stop_signal_caught() : status;
}

void cli_run_line_format(char *buf, size_t size, const struct cli_run_line *l, const char *dir)
{
    const double *v = l->v;
    char removable[32] = "n/a";
    if (!isnan(v[5]))
        snprintf(removable, sizeof removable, "%.4f", v[5]);
    char fuel[96] = "";
    if (!isnan(v[7]))
        snprintf(fuel, sizeof fuel, ", fuel %.1f kg (ratio %.4f), CO2 %.1f kg", v[7], v[8], v[9]);
    snprintf(buf, size,
             "%s %s case=%s seed=%s: tts %.3f veh*h (min %.3f, uncontrolled %.3f, no waves "
             "%.3f), delay ratio %.4f, removable ratio %s, messages %lld%s -> %s\n",
             l->scenario, l->plant, l->case_name, l->seed, v[0], v[1], v[2], v[3], v[4], removable,
             (long long)v[6], fuel, dir);
}

void cli_run_line_print(FILE *f, const struct cli_run_line *l, const char *dir)
{
    char line[2 * RUN_DIR_PATH_MAX];
    cli_run_line_format(line, sizeof line, l, dir);
    fputs(line, f);
    fflush(f);
}
