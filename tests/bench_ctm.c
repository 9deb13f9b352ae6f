/*
 * bench_ctm.c - how fast one simulated hour is: the CTM plant alone (no
 * estimation, no output; advance() n_steps times, many repetitions), then
 * one whole closed-loop run of each case (experiment_run, no output), on
 * the paper's parameters (params_default) and a fixed draw.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "util/diag.h"
#include "core/draw.h"
#include "experiment/experiment.h"
#include "core/params.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void)
{
    struct params p;
    struct diag d;
    diag_clear(&d);
    params_default(&p);
    if (params_check(&p, &d) != CAV_OK) {
        fprintf(stderr, "bench_ctm: params: %s\n", d.reason);
        return 1;
    }
    struct draw dr;
    if (draw_make(&dr, &p, 1) != CAV_OK) {
        fprintf(stderr, "bench_ctm: cannot make the draw\n");
        return 1;
    }

    /* the plant alone: advance n_steps, repeated; opening is not timed */
    const int reps = 300;
    double advance_s = 0.0, sink = 0.0;
    for (int r = 0; r < reps; r++) {
        struct plant pl;
        if (plant_ctm_open(NULL, &p, &dr, NULL, &pl, &d) != CAV_OK) {
            fprintf(stderr, "bench_ctm: cannot open the CTM plant\n");
            return 1;
        }
        double t0 = now_s();
        for (int k = 0; k < p.n_steps; k++)
            if (pl.ops->advance(pl.impl, &d) != CAV_OK)
                return 1;
        advance_s += now_s() - t0;
        struct plant_view v;
        pl.ops->observe(pl.impl, &v, &d);
        sink += v.tts_veh_h;
        pl.ops->destroy(pl.impl);
    }
    double per_hour_ns = 1e9 * advance_s / reps;
    double updates = (double)p.n_cells * p.n_steps; /* cell updates per repetition */
    printf("bench_ctm: CTM plant, %d cells x %d steps (%.3g h), %d repetitions\n", p.n_cells,
           p.n_steps, p.duration_h, reps);
    printf("bench_ctm:   %.0f ns per simulated hour (%.3f ms), %.2f ns per cell update "
           "[TTS %.3f veh h]\n",
           per_hour_ns / p.duration_h, per_hour_ns / p.duration_h * 1e-6, per_hour_ns / updates,
           sink / reps);

    /* one closed-loop run per case, no output */
    const int case_reps = 20;
    for (int c = 0; c < CASE_COUNT; c++) {
        struct run_result res;
        double t0 = now_s();
        for (int r = 0; r < case_reps; r++)
            if (experiment_run(&p, &dr, (enum control_case)c, &plant_ctm_factory, NULL, &res, &d) !=
                CAV_OK) {
                fprintf(stderr, "bench_ctm: run failed: %s\n", d.reason);
                return 1;
            }
        double per = (now_s() - t0) / case_reps;
        printf("bench_ctm:   closed loop, case %-10s %.3f ms per one-hour run "
               "(TTS %.2f veh h, %lld messages)\n",
               control_case_name((enum control_case)c), 1e3 * per, res.tts_veh_h, res.messages);
    }
    draw_release(&dr);
    return 0;
}
