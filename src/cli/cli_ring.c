/*
 * cli_ring.c - 'cavsim ring' (see cli_ring.h): options into a ring_setup,
 * the controllers' keys through the scenario (--set), then the run, its
 * rows into DIR/steps.csv and its summary into DIR/summary.csv, both
 * written under temporary names and renamed at the end, so a failed run
 * leaves an earlier output as it was; SIGINT or SIGTERM stops it the same
 * way (its temporaries removed, exit 128 + N).
 */
#include "cli/cli_ring.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>

#include "experiment/ring.h"
#include "io/scenario.h"
#include "util/safefile.h"
#include "util/stop_signal.h"

#define RING_PATH_MAX 4096

const char cli_ring_help[] =
    "usage: cavsim ring --out DIR [options]\n"
    "\n"
    "The ring of Sugiyama et al. (2008) and Stern et al. (2018) on SUMO (libsumo): N\n"
    "vehicles on a single-lane loop, from rest, form a stop-and-go wave by themselves;\n"
    "from --control-from on, vehicle 0 runs the controller from its own gap and its\n"
    "leader's speed, every step.  Writes DIR/steps.csv (t_s,id,x_m,v_ms,a_ms2,fuel_mgs,\n"
    "u_ms: every vehicle every step; u_ms vehicle 0's command) and DIR/summary.csv (the\n"
    "speed standard deviation over all vehicles and steps from --measure-from on, mean\n"
    "speed, fuel in g/km and L/100 km from SUMO's emission model, collisions, the\n"
    "parameters and seed).  docs/RESULTS.md, \"The ring\".  SIGINT or SIGTERM stops it\n"
    "(exit 130 or 143), an earlier output in DIR left as it was.\n"
    "\n"
    "options (each as --name=VALUE or --name VALUE):\n"
    "  --out=DIR            new or empty, or an earlier ring output (required)\n"
    "  --controller=NAME    none (default), followerstopper or pi_sat\n"
    "  --vehicles=N         on the ring (default 22)\n"
    "  --length=M           circumference, m (default 260; others built with netconvert)\n"
    "  --duration=S         simulated time, s (default 1200)\n"
    "  --control-from=S     the controller acts from here on (default: a quarter of\n"
    "                       the duration, 300 s of 1200 s)\n"
    "  --measure-from=S     statistics from here on (default: half of the duration)\n"
    "  --seed=N             SUMO's seed (default 1)\n"
    "  --human=MODEL        eidm (default), krauss (sigma 0.9) or idm\n"
    "  --step=S             SUMO step and control period, s (default 0.1)\n"
    "  --set=KEY=VALUE      a controller key (fs_u_ms=7, pi_history_s=38, ...; cavsim run\n"
    "                       --keys lists them)\n"
    "  --sumo-net=FILE      the 260 m network (default build/sumo/ring.net.xml)\n"
    "  --help               this help\n";

static int ring_fail(int rc, const struct diag *d)
{
    char buf[1200];
    diag_format(d, buf, sizeof buf);
    fprintf(stderr, "cavsim: %s\n", buf);
    return rc == CAV_EINVAL || rc == CAV_EPARSE ? 2 : 1;
}

static int usage(const char *what, const char *arg)
{
    fprintf(stderr, "cavsim: ring: %s '%s' (see 'cavsim ring --help')\n", what, arg ? arg : "");
    return 2;
}

/* A temporary of a ring's file: "steps.csv.tmp.XXXXXX" or "summary.csv.tmp.XXXXXX". */
static bool ring_temp_name(const char *name)
{
    static const char *const stem[2] = {"steps.csv.tmp.", "summary.csv.tmp."};
    for (int k = 0; k < 2; k++)
        if (strncmp(name, stem[k], strlen(stem[k])) == 0 && strlen(name) == strlen(stem[k]) + 6)
            return true;
    return false;
}

/* Remove the temporaries in DIR: a killed ring's (DIR is locked by us). */
static void remove_temps(const char *dir)
{
    DIR *dp = opendir(dir);
    struct dirent *e;
    char path[RING_PATH_MAX + 300];
    while (dp && (e = readdir(dp)))
        if (ring_temp_name(e->d_name)) {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            unlink(path);
        }
    if (dp)
        closedir(dp);
}

/* DIR made and locked (flock on the directory itself, so it holds no file
 * of its own) for this command into *fd: another ring into it is refused
 * (CAV_ECONFLICT).  CAV_OK, or an error with d filled and *fd -1. */
static int lock_dir(const char *dir, int *fd, struct diag *d)
{
    *fd = -1;
    int rc = safefile_mkdirs(dir, d);
    if (rc != CAV_OK)
        return rc;
    int f = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (f < 0)
        return diag_set(d, CAV_EIO, dir, 0, "out", "cannot open: %s", strerror(errno));
    if (flock(f, LOCK_EX | LOCK_NB) != 0) {
        rc = errno == EWOULDBLOCK
                 ? diag_set(d, CAV_ECONFLICT, dir, 0, "out", "in use by another cavsim ring")
                 : diag_set(d, CAV_EIO, dir, 0, "out", "cannot lock: %s", strerror(errno));
        close(f);
        return rc;
    }
    *fd = f;
    return CAV_OK;
}

/* DIR may be written: absent, empty, or holding only a ring's two files
 * (and temporaries a killed ring left, removed once DIR is locked). */
static int out_dir_ok(const char *dir, struct diag *d)
{
    DIR *dp = opendir(dir);
    if (!dp) {
        if (errno == ENOENT)
            return CAV_OK;
        return diag_set(d, CAV_EINVAL, dir, 0, "out", "not a directory cavsim can use: %s",
                        strerror(errno));
    }
    struct dirent *e;
    int rc = CAV_OK;
    while ((e = readdir(dp)) && rc == CAV_OK)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, "steps.csv") &&
            strcmp(e->d_name, "summary.csv") && !ring_temp_name(e->d_name))
            rc = diag_set(d, CAV_EINVAL, dir, 0, "out",
                          "holds '%s': not a ring output (give a new or empty directory)",
                          e->d_name);
    closedir(dp);
    return rc;
}

static int parse_number(const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    *out = strtod(text, &end);
    return errno == 0 && end != text && *end == '\0' ? 0 : -1;
}

enum {
    O_OUT = 1,
    O_CTL,
    O_VEH,
    O_LEN,
    O_DUR,
    O_CFROM,
    O_MFROM,
    O_SEED,
    O_HUMAN,
    O_STEP,
    O_SET,
    O_NET,
    O_HELP
};

/* One option into s (or sc for --set, *out for --out); 0, or an exit status. */
static int take_option(int c, const char *arg, struct ring_setup *s, struct scenario *sc,
                       const char **out, struct diag *d)
{
    double x = 0.0;
    bool number = c == O_VEH || c == O_LEN || c == O_DUR || c == O_CFROM || c == O_MFROM ||
                  c == O_SEED || c == O_STEP;
    if (number && parse_number(arg, &x) != 0)
        return usage("not a number:", arg);
    switch (c) {
    case O_OUT: *out = arg; break;
    case O_CTL:
        if (strlen(arg) >= sizeof s->controller)
            return usage("unknown controller", arg);
        snprintf(s->controller, sizeof s->controller, "%s", arg);
        break;
    case O_VEH: s->ring.n_vehicles = (int)x; break;
    case O_LEN: s->ring.length_m = x; break;
    case O_DUR: s->duration_s = x; break;
    case O_CFROM: s->control_from_s = x; break;
    case O_MFROM: s->measure_from_s = x; break;
    case O_SEED:
        if (x < 0.0 || x > 2147483646.0 || x != (double)(long)x)
            return usage("the seed must be an integer in [0, 2147483646], not", arg);
        s->ring.seed = (uint64_t)x;
        break;
    case O_HUMAN:
        if (strcmp(arg, "eidm") && strcmp(arg, "krauss") && strcmp(arg, "idm"))
            return usage("--human takes eidm, krauss or idm, not", arg);
        s->ring.human = arg;
        break;
    case O_STEP: s->ring.step_s = x; break;
    case O_SET: {
        int rc = scenario_override(sc, arg, d);
        if (rc != CAV_OK)
            return ring_fail(rc, d);
        break;
    }
    case O_NET: s->ring.net_path = arg; break;
    default: return usage("unknown option", arg);
    }
    return 0;
}

static int parse(int argc, char **argv, struct ring_setup *s, struct scenario *sc, const char **out,
                 struct diag *d)
{
    static const struct option longopts[] = {{"out", required_argument, NULL, O_OUT},
                                             {"controller", required_argument, NULL, O_CTL},
                                             {"vehicles", required_argument, NULL, O_VEH},
                                             {"length", required_argument, NULL, O_LEN},
                                             {"duration", required_argument, NULL, O_DUR},
                                             {"control-from", required_argument, NULL, O_CFROM},
                                             {"measure-from", required_argument, NULL, O_MFROM},
                                             {"seed", required_argument, NULL, O_SEED},
                                             {"human", required_argument, NULL, O_HUMAN},
                                             {"step", required_argument, NULL, O_STEP},
                                             {"set", required_argument, NULL, O_SET},
                                             {"sumo-net", required_argument, NULL, O_NET},
                                             {"help", no_argument, NULL, O_HELP},
                                             {NULL, 0, NULL, 0}};
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":", longopts, NULL)) != -1) {
        if (c == O_HELP) {
            fputs(cli_ring_help, stdout);
            return 0;
        }
        if (c == '?' || c == ':')
            return usage(c == ':' ? "missing value of" : "unknown option", argv[optind - 1]);
        int st = take_option(c, optarg, s, sc, out, d);
        if (st != 0)
            return st;
    }
    if (optind < argc)
        return usage("unexpected argument", argv[optind]);
    if (!*out || !**out)
        return usage("--out DIR is required, got", *out);
    return -1;
}

/* The run into DIR (locked): both files under temporary names, renamed at the end. */
static int run_files(const char *steps_path, const char *sum_path, const struct ring_setup *s,
                     struct diag *d)
{
    char t1[RING_PATH_MAX + 32], t2[RING_PATH_MAX + 32];
    int rc;
    FILE *fs = safefile_temp_beside(steps_path, t1, sizeof t1, d);
    if (!fs)
        return CAV_EIO;
    FILE *fm = safefile_temp_beside(sum_path, t2, sizeof t2, d);
    if (!fm) {
        fclose(fs);
        unlink(t1);
        return CAV_EIO;
    }
    struct ring_result res;
    rc = ring_run(s, fs, &res, d);
    if (rc == CAV_OK) {
        ring_write_summary(fm, s, &res);
        ring_write_summary(stdout, s, &res);
        rc = safefile_commit(fs, t1, steps_path, d);
        fs = NULL;
        if (rc == CAV_OK)
            rc = safefile_commit(fm, t2, sum_path, d);
        else
            fclose(fm), unlink(t2);
        fm = NULL;
    }
    if (fs)
        fclose(fs), unlink(t1);
    if (fm)
        fclose(fm), unlink(t2);
    return rc;
}

/* DIR locked, checked again and cleared of a killed ring's temporaries, then the run. */
static int run_into(const char *dir, const struct ring_setup *s, struct diag *d)
{
    char steps_path[RING_PATH_MAX], sum_path[RING_PATH_MAX];
    snprintf(steps_path, sizeof steps_path, "%s/steps.csv", dir);
    snprintf(sum_path, sizeof sum_path, "%s/summary.csv", dir);
    int lock;
    int rc = lock_dir(dir, &lock, d);
    if (rc == CAV_OK && (rc = out_dir_ok(dir, d)) == CAV_OK) { /* again, under the lock */
        remove_temps(dir);
        rc = run_files(steps_path, sum_path, s, d);
    }
    if (lock >= 0)
        close(lock);
    return rc;
}

int cli_ring_main(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct diag d;
    diag_clear(&d);
    struct ring_setup *s = malloc(sizeof *s);
    struct scenario *sc = malloc(sizeof *sc);
    int status = 1;
    FILE *empty = fmemopen((void *)"\n", 1, "r");
    if (!s || !sc || !empty)
        goto out;
    ring_setup_default(s);
    int rc = scenario_load_stream(sc, "--set", empty, &d);
    if (rc != CAV_OK) {
        status = ring_fail(rc, &d);
        goto out;
    }
    const char *dir = NULL;
    status = parse(argc, argv, s, sc, &dir, &d);
    if (status >= 0)
        goto out;
    s->p = sc->p;
    ring_setup_resolve(s);
    /* SIGINT, SIGTERM: the loop stops, the temporaries go, exit 128 + N */
    struct stop_signal_saved saved;
    stop_signal_catch(&saved, false);
    s->stop = stop_signal_caught;
    if ((rc = out_dir_ok(dir, &d)) == CAV_OK)
        rc = run_into(dir, s, &d);
    int sig = stop_signal_caught();
    stop_signal_restore(&saved);
    if (rc != CAV_OK && sig && !d.file[0])
        snprintf(d.file, sizeof d.file, "%s", dir);
    status = rc == CAV_OK ? 0 : ring_fail(rc, &d);
    if (rc != CAV_OK && sig)
        status = 128 + sig;
out:
    if (empty)
        fclose(empty);
    free(s);
    free(sc);
    return status;
}
