/*
 * bench_mpc.c - what a decision of the predictive controller costs: the
 * state of a CTM run (paper.ini's defaults, G = 0.5 km, case full, the
 * paper's law) 30 steps after the law first commands an actuator, and
 * mpc_decide on it at mpc's default keys (16 futures, 900 s, up to 2
 * candidates), repeated; then whole one-hour CTM runs with paper and with
 * mpc.  CPU time of the process (CLOCK_PROCESS_CPUTIME_ID, steadier than
 * the wall on a shared machine) and wall time.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "control/controller.h"
#include "control/mpc_plan.h"
#include "core/draw.h"
#include "core/params.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

static double cpu_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* mpc's default keys (controller_mpc.c's table) as a decision's configuration. */
static void default_config(struct mpc_config *c)
{
    memset(c, 0, sizeof *c);
    c->period_s = 36.0, c->horizon_s = 900.0, c->futures = 16;
    c->harm_rule = MPC_HARM_QUANTILE, c->harm_level = 0.9;
    c->n_hold = 3, c->hold_kmh[0] = 30.0, c->hold_kmh[1] = 50.0, c->hold_kmh[2] = 70.0;
    c->n_later = 2, c->later_s[0] = 120.0, c->later_s[1] = 300.0;
    c->max_actuators = 2;
    c->n_laws = 2, c->laws[1] = (struct mpc_law){20.0, 0.0};
    c->beat_law = true;
}

/* Step s until the law has commanded someone for 30 steps; false if never. */
static bool step_to_control(struct experiment_session *s, struct diag *d)
{
    int since = -1;
    while (!experiment_session_done(s)) {
        const struct plant_view *v = experiment_session_view(s);
        const double *u = experiment_session_last_command(s);
        bool any = false;
        for (int k = 0; k < v->n_cavs; k++)
            any = any || (v->cavs[k].type == CAV_ACTUATOR && u[v->cavs[k].id] < 100.0);
        if (any && since < 0)
            since = experiment_session_step_index(s);
        if (since >= 0 && experiment_session_step_index(s) >= since + 30)
            return true;
        if (experiment_session_step(s, d) != CAV_OK)
            return false;
    }
    return false;
}

/* The decisions on the session's state; prints their cost. */
static int time_decisions(const struct params *p, struct experiment_session *s)
{
    const struct plant_view *v = experiment_session_view(s);
    const double *u = experiment_session_last_command(s);
    struct mpc_candidate act[MPC_MAX_ACTUATORS];
    int A = 0, n_cand = 0;
    for (int k = 0; k < v->n_cavs && A < MPC_MAX_ACTUATORS; k++) {
        const struct plant_cav *c = &v->cavs[k];
        if (c->type != CAV_ACTUATOR)
            continue;
        bool cand = u[c->id] < p->v_kmh && n_cand < 2;
        n_cand += cand;
        act[A++] = (struct mpc_candidate){c->y_km, c->v_kmh, {u[c->id]}, cand};
    }
    struct mpc_config cfg;
    default_config(&cfg);
    struct mpc_search search;
    if (mpc_search_open(&search, p, &cfg) != CAV_OK)
        return 1;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    struct mpc_future fut[16];
    double t_s = experiment_session_step_index(s) * p->step_s;
    const int reps = 20;
    double c0 = cpu_s(), w0 = now_s(), sink = 0.0;
    for (int r = 0; r < reps; r++) {
        for (int f = 0; f < 16; f++) {
            mpc_sample_future(rng, p, t_s, 1, cfg.horizon_s, &fut[f]);
            mpc_sample_tracked(rng, p, experiment_session_tracker(s), t_s, &fut[f]);
        }
        struct mpc_act_plan choice[MPC_MAX_ACTUATORS];
        sink += mpc_decide(&search, experiment_session_estimate(s), experiment_session_tracker(s),
                           NULL, t_s, act, A, fut, 16, choice);
    }
    double cpu = (cpu_s() - c0) / reps, wall = (now_s() - w0) / reps;
    printf("bench_mpc: one decision (G 0.5 km, t = %.0f s, %d actuators, %d candidates, 16 "
           "futures, 900 s): %.2f ms CPU, %.2f ms wall (%d repetitions; %g)\n",
           t_s, A, n_cand, 1e3 * cpu, 1e3 * wall, reps, sink > 0 ? 1.0 : 0.0);
    gsl_rng_free(rng);
    mpc_search_close(&search);
    return 0;
}

/* A whole run of controller ctl; its CPU and wall time into *cpu, *wall. */
static int time_run(struct params *p, const struct draw *dr, const char *ctl, double *cpu,
                    double *wall)
{
    snprintf(p->controller, sizeof p->controller, "%s", ctl);
    struct run_result res;
    struct diag d;
    double c0 = cpu_s(), w0 = now_s();
    int rc = experiment_run(p, dr, CASE_FULL, &plant_ctm_factory, NULL, &res, &d);
    *cpu = cpu_s() - c0, *wall = now_s() - w0;
    return rc;
}

int main(void)
{
    struct params p;
    struct diag d;
    diag_clear(&d);
    params_default(&p);
    controller_params_default(&p);
    p.gap_km = 0.5;
    if (params_check(&p, &d) != CAV_OK) {
        fprintf(stderr, "bench_mpc: params: %s\n", d.reason);
        return 1;
    }
    struct draw dr;
    if (draw_make(&dr, &p, 3) != CAV_OK)
        return 1;
    struct experiment_session *s;
    if (experiment_session_open(&p, &dr, CASE_FULL, &plant_ctm_factory, NULL, &s, &d) != CAV_OK ||
        !step_to_control(s, &d)) {
        fprintf(stderr, "bench_mpc: no state under control\n");
        return 1;
    }
    int rc = time_decisions(experiment_session_params(s), s);
    experiment_session_close(s);
    double cpu_p, wall_p, cpu_m, wall_m;
    if (rc == 0 && time_run(&p, &dr, "paper", &cpu_p, &wall_p) == CAV_OK &&
        time_run(&p, &dr, "mpc", &cpu_m, &wall_m) == CAV_OK)
        printf("bench_mpc: one CTM hour, case full, G 0.5 km: paper %.3f s CPU (%.3f wall), mpc "
               "%.3f s CPU (%.3f wall)\n",
               cpu_p, wall_p, cpu_m, wall_m);
    draw_release(&dr);
    return rc;
}
