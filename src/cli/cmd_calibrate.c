/*
 * cmd_calibrate.c - `cavsim calibrate`: SUMO's measured capacity,
 * discharge, jam density and q_pass(u) for the paper's segment, or a
 * corridor's bottlenecks, into FILE.csv, with the scenario lines that use
 * them printed (plant/calibrate.h measures and formats: calibrate_run).
 *
 * FILE is written as run, sweep and merge write theirs: a FILE that is not
 * a calibration (its first line CAL_CSV_HEADER) or empty is refused before
 * anything runs; the rows go to a temporary beside FILE, renamed over it
 * at the end; SIGINT or SIGTERM stops the experiments, removes the
 * temporary and leaves FILE as it was (exit 128 + N).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli_common.h"
#include "cli/cli_stop.h"
#include "core/corridor.h"
#include "plant/calibrate.h"
#include "util/safefile.h"

/* Parse calibrate's options into pc and *out_path; -1 to go on, else an exit status. */
static int parse_calibrate_args(int argc, char **argv, struct plant_choice *pc,
                                const char **out_path)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_CALIBRATE, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (cli_shared_option(id, v, NULL, pc, &rc, &d)) {
            if (rc != CAV_OK)
                return cli_fail(rc, &d);
        } else if (id == CLI_OPT_OUT) {
            *out_path = v;
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (argc - optind > 1)
        return cli_usage_error(CLI_CALIBRATE, "%s", "expected at most one SCENARIO file");
    if (!*out_path)
        return cli_usage_error(CLI_CALIBRATE, "%s", "--out FILE.csv is required");
    return -1;
}

/* FILE may be replaced: absent, empty, or a calibration (its first line
 * CAL_CSV_HEADER); a symlink, FIFO, directory or device is refused by
 * safefile.  CAV_OK, or CAV_EINVAL (field --out) with nothing changed. */
static int calibrate_out_check(const char *path, struct diag *d)
{
    if (!safefile_exists(path))
        return CAV_OK;
    int fd = safefile_open(path, SAFEFILE_EXISTING, d); /* checks, writes nothing */
    FILE *f = fd >= 0 ? fdopen(fd, "r") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        return fd < 0 ? fd
                      : diag_set(d, CAV_EIO, path, 0, NULL, "cannot read: %s", strerror(errno));
    }
    char line[64] = "";
    bool empty = !fgets(line, sizeof line, f);
    fclose(f);
    if (empty || strcmp(line, CAL_CSV_HEADER "\n") == 0)
        return CAV_OK;
    return diag_set(d, CAV_EINVAL, path, 0, "--out",
                    "not a file of cavsim calibrate (nothing written; calibrate replaces only "
                    "a calibration, first line " CAL_CSV_HEADER ", or an empty file)");
}

/* The measurement of pc's SUMO on p into a temporary beside out_path,
 * renamed over it at the end; the scenario lines into *lines (the caller
 * frees).  On error or a signal the temporary is gone and FILE as it was. */
static int calibrate_to(const struct plant_choice *pc, const struct params *p, const char *out_path,
                        char **lines, struct diag *d)
{
    char tmp[4096 + 32];
    size_t len = 0;
    FILE *text = open_memstream(lines, &len);
    FILE *f = text ? safefile_temp_beside(out_path, tmp, sizeof tmp, d) : NULL;
    int rc =
        text ? (f ? CAV_OK : CAV_EIO) : diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    if (rc == CAV_OK)
        rc = calibrate_run(&pc->sumo, p, f, text, out_path, d);
    if (rc == CAV_OK && stop_signal_caught())
        rc = cli_stop_diag(out_path, d);
    if (rc == CAV_OK)
        rc = safefile_commit(f, tmp, out_path, d); /* closes f, unlinks tmp on failure */
    else if (f) {
        fclose(f);
        unlink(tmp);
    }
    if (text)
        fclose(text);
    return rc;
}

int cmd_calibrate(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct plant_choice pc;
    plant_choice_init(&pc);
    const char *out_path = NULL;
    int status = parse_calibrate_args(argc, argv, &pc, &out_path);
    if (status >= 0)
        return status;
    struct diag d;
    diag_clear(&d);
    struct scenario *s = malloc(sizeof *s);
    if (!s)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int rc = scenario_load(s, optind < argc ? argv[optind] : "scenarios/paper.ini", &d);
    if (rc == CAV_OK && corridor_active(&s->p) && pc.sumo.net_given) /* before FILE is touched */
        rc = diag_set(&d, CAV_EINVAL, pc.sumo.net_path, 0, "sumo-net",
                      "calibrate on a corridor runs the corridor's own network: leave out "
                      "--sumo-net");
    if (rc == CAV_OK)
        rc = calibrate_out_check(out_path, &d);
    char *lines = NULL;
    struct cli_stop cs;
    cli_stop_begin(&cs);
    if (rc == CAV_OK)
        rc = calibrate_to(&pc, &s->p, out_path, &lines, &d);
    cli_stop_end(&cs);
    free(s);
    if (rc == CAV_OK && lines) { /* printed once FILE is there */
        fputs(lines, stdout);
        fflush(stdout);
    }
    free(lines);
    return rc == CAV_OK ? 0 : cli_fail_or_signal(rc, &d);
}
