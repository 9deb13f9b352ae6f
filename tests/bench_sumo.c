/*
 * bench_sumo.c - what reading SUMO every T costs, per backend and method.
 *
 * The paper's scenario (5 km, two lanes, 3200 veh/h, the draw of run 0) on
 * the SUMO plant, no control, for 0.1 h (BENCH_FULL=1: one hour, and the
 * method the plant does not use is timed too):
 *   plain     SUMO stepping with the plant's insertions, no reading
 *   getters   + every T: vehicle ids of `main` and per-vehicle getters
 *   context   + every T: an edge context subscription on `main`
 * for libsumo and for libtraci; then the bridge: the same hour closed-loop
 * under each of the five cases (observer, tracker, trigger, controller,
 * speed and colour commands), against plain stepping, which is our
 * overhead per step.  Wall-clock seconds; the figures are noisy
 * (x2 run to run on a busy machine), so each case is run twice and the
 * faster run is shown (traci + getters, ~30 s per hour, once).
 */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "experiment.h"
#include "plant_sumo.h"
#include "sumo_shim.h"

static int one(enum sumo_backend b, bool skip, int method, const struct params *p,
               const struct draw *dr, const char *net, struct sumo_timing *best)
{
    int reps = (b == SUMO_BACKEND_TRACI && method == SHIM_READ_GETTERS) ? 1 : 2; /* ~30 s each */
    for (int rep = 0; rep < reps; rep++) {
        struct sumo_options o;
        sumo_options_default(&o);
        o.backend = b;
        o.skip_read = skip;
        o.read_method = method;
        snprintf(o.net_path, sizeof o.net_path, "%s", net);
        struct plant_factory pf;
        struct diag d;
        diag_clear(&d);
        int rc = plant_sumo_factory_init(&pf, &o, &d);
        struct sumo_timing t;
        if (rc == CAV_OK)
            rc = plant_sumo_time_run(&pf, p, dr, &t, &d);
        plant_sumo_factory_release(&pf);
        if (rc != CAV_OK) {
            char buf[1024];
            diag_format(&d, buf, sizeof buf);
            fprintf(stderr, "bench_sumo: %s\n", buf);
            return rc;
        }
        if (rep == 0 || t.run_s < best->run_s)
            *best = t;
    }
    return CAV_OK;
}

/*
 * The bridge: plain stepping and experiment_run of every case on the SUMO
 * plant of backend b, interleaved for `rounds` rounds (the machine's speed
 * drifts), the fastest of each shown.
 */
static int bridge(enum sumo_backend b, const struct params *p, const struct draw *dr,
                  const char *net, int rounds, double *best)
{
    struct run_result res[CASE_COUNT];
    struct sumo_timing plain = {0};
    int rc = CAV_OK;
    for (int r = 0; r < rounds && rc == CAV_OK; r++) {
        rc = one(b, true, 0, p, dr, net, &plain);
        if (rc != CAV_OK)
            break;
        if (r == 0 || plain.run_s < best[CASE_COUNT])
            best[CASE_COUNT] = plain.run_s;
        struct sumo_options o;
        sumo_options_default(&o);
        o.backend = b;
        snprintf(o.net_path, sizeof o.net_path, "%s", net);
        struct plant_factory pf;
        struct diag d;
        diag_clear(&d);
        rc = plant_sumo_factory_init(&pf, &o, &d);
        for (int c = 0; rc == CAV_OK && c < CASE_COUNT; c++) {
            struct run_result x;
            rc = experiment_run(p, dr, (enum control_case)c, &pf, NULL, &x, &d);
            if (rc == CAV_OK && (r == 0 || x.wall_s < best[c])) {
                best[c] = x.wall_s;
                res[c] = x;
            }
        }
        plant_sumo_factory_release(&pf);
        if (rc != CAV_OK) {
            char buf[1024];
            diag_format(&d, buf, sizeof buf);
            fprintf(stderr, "bench_sumo: %s\n", buf);
        }
    }
    if (rc != CAV_OK)
        return rc;
    const char *bn = b == SUMO_BACKEND_LIBSUMO ? "libsumo" : "traci";
    printf("%-8s %-10s %8.3f %10s %10s %8s\n", bn, "plain", best[CASE_COUNT], "", "", "");
    for (int c = 0; c < CASE_COUNT; c++)
        printf("%-8s %-10s %8.3f %+9.1f%% %10.3f %8.1f\n", bn,
               control_case_name((enum control_case)c), best[c],
               100.0 * (best[c] - best[CASE_COUNT]) / best[CASE_COUNT],
               1000.0 * (best[c] - best[CASE_COUNT]) / p->n_steps, res[c].tts_veh_h);
    fflush(stdout);
    return CAV_OK;
}

int main(void)
{
    const char *b = getenv("BUILD");
    char net[400];
    snprintf(net, sizeof net, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
    const char *full_env = getenv("BENCH_FULL");
    const bool full = full_env && strcmp(full_env, "1") == 0;
    struct params p;
    params_default(&p);
    if (!full) { /* 100 steps of T, a wave inside them */
        p.duration_h = 0.1;
        p.wave_start_max_h = 0.05;
    }
    struct diag d;
    if (params_check(&p, &d) != CAV_OK) {
        fprintf(stderr, "bench_sumo: params: %s\n", d.reason);
        return 1;
    }
    struct draw dr;
    if (draw_make(&dr, &p, draw_run_seed(p.seed, 0)) != CAV_OK)
        return 1;
    struct sumo_options def;
    sumo_options_default(&def);
    printf("bench_sumo: %.2g h of the paper's road (%.0f veh/h, %d waves), SUMO step %.1f s, "
           "read every T = %.1f s\n",
           p.duration_h, p.q0_vehh, dr.n_waves, def.step_length_s, p.step_s);
    printf("%-8s %-8s %8s %8s %10s %8s\n", "backend", "reading", "open_s", "run_s", "per_T_ms",
           "veh_in");
    const char *bn[] = {"libsumo", "traci"};
    const char *mn[] = {"plain", "getters", "context"};
    int rc = 0;
    struct sumo_timing warm;
    rc = one(SUMO_BACKEND_LIBSUMO, true, 0, &p, &dr, net, &warm); /* load the libraries */
    for (int be = 0; be < 2 && rc == 0; be++) {
        struct sumo_timing base = {0};
        for (int m = 0; m < 3 && rc == 0; m++) {
            bool used = m == 0 || m == (be == 0 ? SHIM_READ_GETTERS : SHIM_READ_CONTEXT);
            if (!full && !used)
                continue;
            struct sumo_timing t;
            rc = one((enum sumo_backend)be, m == 0, m == 0 ? 0 : m, &p, &dr, net, &t);
            if (rc)
                break;
            if (m == 0)
                base = t;
            printf("%-8s %-8s %8.3f %8.3f %10.3f %8.0f\n", bn[be], mn[m], t.open_s, t.run_s,
                   m == 0 ? 0.0 : 1000.0 * (t.run_s - base.run_s) / t.steps, t.veh_in);
            fflush(stdout);
        }
    }
    printf("(per_T_ms: extra wall time per step of T for reading and binning; the plant uses "
           "getters with libsumo, context with traci)\n");
    printf("\nbench_sumo: the bridge, closed loop, same road and time; overhead against plain "
           "stepping\n(fastest of %d interleaved rounds for libsumo, 1 for traci)\n",
           full ? 3 : 2);
    printf("%-8s %-10s %8s %10s %10s %8s\n", "backend", "case", "run_s", "overhead", "per_T_ms",
           "tts");
    double best[2][CASE_COUNT + 1]; /* per backend: each case, then plain stepping */
    for (int be = 0; be < 2 && rc == 0; be++)
        rc = bridge((enum sumo_backend)be, &p, &dr, net, be == 0 ? (full ? 3 : 2) : 1, best[be]);
    if (rc == 0) {
        printf("\nbench_sumo: the same closed-loop run under traci against libsumo\n");
        for (int c = 0; c < CASE_COUNT; c++)
            printf("traci/libsumo %-10s %5.2fx\n", control_case_name((enum control_case)c),
                   best[1][c] / best[0][c]);
        printf("traci/libsumo %-10s %5.2fx\n", "plain", best[1][CASE_COUNT] / best[0][CASE_COUNT]);
    }
    draw_release(&dr);
    return rc ? 1 : 0;
}
