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
 * overhead per step, in three rounds with the backends in turn.
 * Wall-clock seconds; the figures are noisy (x2 run to run on a busy
 * machine), so each reading is run twice and each case once per
 * round, the fastest shown (traci + getters, ~30 s per hour, once), and the
 * traci/libsumo ratio of the closed loop is also the median over the
 * rounds of each round's own ratio (all cases summed).
 */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "experiment/experiment.h"
#include "plant/plant_sumo.h"
#include "plant/sumo_shim.h"

#define BRIDGE_ROUNDS 3 /* of the closed-loop comparison */

/* Say why a run failed; returns rc. */
static int failed(const struct diag *d, int rc)
{
    char buf[1024];
    diag_format(d, buf, sizeof buf);
    fprintf(stderr, "bench_sumo: %s\n", buf);
    return rc;
}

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
        if (rc != CAV_OK)
            return failed(&d, rc);
        if (rep == 0 || t.run_s < best->run_s)
            *best = t;
    }
    return CAV_OK;
}

/*
 * The bridge: plain stepping and experiment_run of every case on the SUMO
 * plant of each backend, the backends in turn within each of `rounds`
 * rounds (the machine's speed drifts): best[b][c] is the fastest run of
 * case c (c = CASE_COUNT: plain stepping) under backend b, round_ratio[r]
 * the traci/libsumo ratio of round r's closed-loop runs, all cases summed.
 */
static int bridge(const struct params *p, const struct draw *dr, const char *net, int rounds,
                  double best[2][CASE_COUNT + 1], double tts[2][CASE_COUNT], double *round_ratio)
{
    for (int r = 0; r < rounds; r++) {
        double sum[2] = {0.0, 0.0};
        for (int b = 0; b < 2; b++) {
            struct sumo_timing plain = {0};
            int rc = one((enum sumo_backend)b, true, 0, p, dr, net, &plain);
            if (rc != CAV_OK)
                return rc;
            if (r == 0 || plain.run_s < best[b][CASE_COUNT])
                best[b][CASE_COUNT] = plain.run_s;
            struct sumo_options o;
            sumo_options_default(&o);
            o.backend = (enum sumo_backend)b;
            snprintf(o.net_path, sizeof o.net_path, "%s", net);
            struct plant_factory pf;
            struct diag d;
            diag_clear(&d);
            rc = plant_sumo_factory_init(&pf, &o, &d);
            for (int c = 0; rc == CAV_OK && c < CASE_COUNT; c++) {
                struct run_result x;
                rc = experiment_run(p, dr, (enum control_case)c, &pf, NULL, &x, &d);
                if (rc != CAV_OK)
                    break;
                sum[b] += x.wall_s;
                tts[b][c] = x.tts_veh_h;
                if (r == 0 || x.wall_s < best[b][c])
                    best[b][c] = x.wall_s;
            }
            plant_sumo_factory_release(&pf);
            if (rc != CAV_OK)
                return failed(&d, rc);
        }
        round_ratio[r] = sum[1] / sum[0];
    }
    return CAV_OK;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void print_bridge(const struct params *p, double best[2][CASE_COUNT + 1],
                         double tts[2][CASE_COUNT])
{
    const char *bn[] = {"libsumo", "traci"};
    for (int b = 0; b < 2; b++) {
        double plain = best[b][CASE_COUNT];
        printf("%-8s %-10s %8.3f %10s %10s %8s\n", bn[b], "plain", plain, "", "", "");
        for (int c = 0; c < CASE_COUNT; c++)
            printf("%-8s %-10s %8.3f %+9.1f%% %10.3f %8.1f\n", bn[b],
                   control_case_name((enum control_case)c), best[b][c],
                   100.0 * (best[b][c] - plain) / plain, 1000.0 * (best[b][c] - plain) / p->n_steps,
                   tts[b][c]);
    }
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
           "stepping\n(fastest of %d rounds, the backends in turn within each)\n",
           BRIDGE_ROUNDS);
    printf("%-8s %-10s %8s %10s %10s %8s\n", "backend", "case", "run_s", "overhead", "per_T_ms",
           "tts");
    double best[2][CASE_COUNT + 1], tts[2][CASE_COUNT], ratio[BRIDGE_ROUNDS];
    if (rc == 0)
        rc = bridge(&p, &dr, net, BRIDGE_ROUNDS, best, tts, ratio);
    if (rc == 0) {
        print_bridge(&p, best, tts);
        printf("\nbench_sumo: the same closed-loop run under traci against libsumo\n");
        for (int c = 0; c < CASE_COUNT; c++)
            printf("traci/libsumo %-10s %5.2fx (fastest against fastest)\n",
                   control_case_name((enum control_case)c), best[1][c] / best[0][c]);
        printf("traci/libsumo %-10s %5.2fx\n", "plain", best[1][CASE_COUNT] / best[0][CASE_COUNT]);
        qsort(ratio, (size_t)BRIDGE_ROUNDS, sizeof ratio[0], by_value);
        printf("traci/libsumo, the five cases' runs of a round summed: median of %d rounds %.2fx "
               "(%.2f to %.2f)\n",
               BRIDGE_ROUNDS, ratio[BRIDGE_ROUNDS / 2], ratio[0], ratio[BRIDGE_ROUNDS - 1]);
    }
    draw_release(&dr);
    return rc ? 1 : 0;
}
