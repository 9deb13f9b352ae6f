/*
 * test_sumo_control.c - the controller and its guards closed around real
 * SUMO (libsumo), on scenarios/sumo_fit.ini: the parameters, passing-flow
 * table and guards the product ships for microscopic traffic.
 *
 * One standing jam is made at x = l (the gate closed 60 s from t = 60 s)
 * and runs upstream; without control it crosses the whole 5 km, since the
 * inflow (3200 veh/h) exceeds what a standing jam discharges (about 2940).
 * The loop is experiment.c's with every cell measured, so what is tested is
 * the control, not the estimate:
 *   1. one actuator far upstream, where the feasibility check
 *      (controller_speed >= u_min when it first focuses on the jam) says it
 *      can dissolve it: the jam is gone before it reaches x = 0;
 *   2. one actuator close to the growing jam, for which the check comes to
 *      say it cannot, and a second far upstream: the second is commanded
 *      before the first meets the jam's tail;
 *   3. measurements stop once the jam is tracked: every actuator is
 *      released within release_timeout_s of being commanded.
 * The jam of the plant is read from its densities: cells at or above
 * wave_detect_rho.  About 20 s in all.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control/controller.h"
#include "estimation/observer.h"
#include "plant/plant_sumo.h"
#include "io/scenario.h"
#include "estimation/tracker.h"
#include "testutil.h"

/* The draw of these tests: free flow at q0 (rho0 = q0/V, inflow q0), one
 * jam-density wave at 60 s spilling 60 s, and n actuators at y0_km[0..n)
 * (downstream first), on testutil's hand-made draw. */
static void free_flow_draw(struct test_draw *t, const struct params *p, const double *y0_km, int n)
{
    const struct draw_wave wave = {60.0, 60.0, p->p_jam};
    make_draw(t, p, 7, p->q0_vehh / p->v_kmh, p->q0_vehh, &wave, y0_km, n);
}

/* sumo_fit.ini for duration_h, with the SUMO network of the build. */
static void load(struct scenario *s, struct sumo_options *o, double hours)
{
    struct diag d;
    assert_int_equal(scenario_load(s, "scenarios/sumo_fit.ini", &d), CAV_OK);
    s->p.duration_h = hours;
    s->p.wave_start_max_h = 0.0;
    assert_int_equal(params_check(&s->p, &d), CAV_OK);
    sumo_options_default(o);
    const char *b = getenv("BUILD");
    snprintf(o->net_path, sizeof o->net_path, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
}

/* What a run shows, step by step. */
struct trace {
    int steps;
    int jam_tail_min;  /* upstream-most jammed cell over the run (n_cells: none) */
    int jam_steps;     /* steps with a jammed cell                       */
    int jam_last_step; /* last step with a jammed cell (-1: none)        */
    double first_check_u[TEST_DRAW_MAX_CAVS]; /* controller_speed when the CAV first focused on a
                                       tracked wave (NAN: never)                  */
    int saturated[TEST_DRAW_MAX_CAVS];        /* first step the check said it cannot (-1: never) */
    int first_commanded[TEST_DRAW_MAX_CAVS];  /* step it was first commanded (-1: never)   */
    int met_tail[TEST_DRAW_MAX_CAVS];         /* first step its cell was jammed (-1: never) */
    double longest_command_s[TEST_DRAW_MAX_CAVS];
};

/* Upstream-most cell of the plant's jam: cells at or above wave_detect_rho. */
static int jam_tail(const struct params *p, const struct plant_view *v)
{
    for (int i = 0; i < v->n_cells; i++)
        if (v->rho[i] >= p->wave_detect_rho)
            return i;
    return v->n_cells;
}

/* The loop of experiment.c with every cell measured until stop_step
 * (then nothing), for the CAVs of dr (ids 0..n-1). */
static void run(const struct params *p, const struct sumo_options *o, const struct draw *dr,
                int stop_step, struct trace *tr_out)
{
    struct plant_factory pf;
    struct plant pl;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, o, &d), CAV_OK);
    if (pf.open(pf.ctx, p, dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("SUMO: %s", d.reason);
    struct observer obs;
    struct tracker tr;
    assert_int_equal(observer_init(&obs, p), CAV_OK);
    tracker_init(&tr);
    struct controller_memory mem[TEST_DRAW_MAX_CAVS];
    controller_memory_init(mem, TEST_DRAW_MAX_CAVS);
    double last_u[TEST_DRAW_MAX_CAVS], since[TEST_DRAW_MAX_CAVS];
    memset(tr_out, 0, sizeof *tr_out);
    tr_out->jam_tail_min = p->n_cells;
    tr_out->jam_last_step = -1;
    for (int k = 0; k < TEST_DRAW_MAX_CAVS; k++) {
        last_u[k] = p->v_kmh;
        since[k] = -1.0;
        tr_out->first_check_u[k] = NAN;
        tr_out->first_commanded[k] = tr_out->met_tail[k] = tr_out->saturated[k] = -1;
    }
    for (int step = 0; step < p->n_steps; step++) {
        struct plant_view v;
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        double t_s = step * p->step_s;
        int tail = jam_tail(p, &v);
        if (tail < v.n_cells) {
            tr_out->jam_steps++;
            tr_out->jam_last_step = step;
            if (tail < tr_out->jam_tail_min)
                tr_out->jam_tail_min = tail;
        }
        observer_begin(&obs);
        if (step < stop_step)
            for (int i = 0; i < v.n_cells; i++)
                observer_measure(&obs, i, v.rho[i], v.speed[i]);
        int bn[TEST_DRAW_MAX_CAVS], n_bn = 0;
        for (int k = 0; k < v.n_cavs; k++)
            if (controller_acts_as_bottleneck(p, last_u[v.cavs[k].id], v.cavs[k].v_kmh))
                bn[n_bn++] = ctm_cell_of(p, v.cavs[k].y_km);
        tracker_update(&tr, p, obs.est.rho, obs.measured, obs.speed, bn, n_bn);
        double u[TEST_DRAW_MAX_CAVS];
        int focus[TEST_DRAW_MAX_CAVS], ids[TEST_DRAW_MAX_CAVS];
        bool sensing[TEST_DRAW_MAX_CAVS];
        struct controller_input in = {v.cavs, v.n_cavs, obs.est.rho, obs.measured, &tr, t_s, mem};
        controller_compute(p, &in, u, focus);
        struct observer_bottleneck cmd_b[TEST_DRAW_MAX_CAVS];
        int n_cmd = 0;
        for (int k = 0; k < v.n_cavs; k++) {
            int id = v.cavs[k].id, cell = ctm_cell_of(p, v.cavs[k].y_km);
            ids[k] = id;
            sensing[k] = true;
            for (int w = 0; w < tr.n && focus[k] >= 0; w++) {
                if (tr.w[w].id != focus[k])
                    continue;
                struct control_focus f = {tr.w[w].z_km, tr.w[w].head_cell, tr.w[w].rho_d,
                                          tr.w[w].lambda_kmh};
                int last = f.head_cell < p->n_cells ? f.head_cell : p->n_cells - 1;
                double check =
                    controller_speed(p, &f, controller_mean_density(p, obs.est.rho, cell, last));
                if (isnan(tr_out->first_check_u[id]))
                    tr_out->first_check_u[id] = check;
                if (!(check >= p->u_min_kmh) && tr_out->saturated[id] < 0)
                    tr_out->saturated[id] = step;
            }
            if (u[k] < p->v_kmh) {
                if (tr_out->first_commanded[id] < 0)
                    tr_out->first_commanded[id] = step;
                if (since[id] < 0.0)
                    since[id] = t_s;
                double held = t_s - since[id];
                if (held > tr_out->longest_command_s[id])
                    tr_out->longest_command_s[id] = held;
                cmd_b[n_cmd++] = (struct observer_bottleneck){v.cavs[k].y_km, u[k]};
            } else {
                since[id] = -1.0;
            }
            if (tr_out->met_tail[id] < 0 && cell >= tail && tail < v.n_cells &&
                v.rho[cell] >= p->wave_detect_rho)
                tr_out->met_tail[id] = step;
            last_u[id] = u[k];
        }
        controller_remember(p, &in, u, focus, mem);
        struct plant_command cmd = {v.n_cavs, ids, u, sensing, 0, NULL};
        assert_int_equal(pl.ops->command(pl.impl, &cmd, &d), CAV_OK);
        if (pl.ops->advance(pl.impl, &d) != CAV_OK)
            fail_msg("SUMO: %s", d.reason);
        observer_predict(&obs, p, &tr, cmd_b, n_cmd);
        tracker_predict(&tr, p);
        tr_out->steps = step + 1;
    }
    observer_release(&obs);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

/* Without control the jam crosses the segment: the test jam is worth
 * dissolving, and the checks below can fail. */
static void uncontrolled_jam_reaches_entry(void **state)
{
    (void)state;
    struct scenario s;
    struct sumo_options o;
    load(&s, &o, 0.25);
    struct test_draw t;
    free_flow_draw(&t, &s.p, NULL, 0);
    struct trace tr;
    run(&s.p, &o, &t.dr, s.p.n_steps, &tr);
    if (tr.jam_tail_min > 1)
        fail_msg("the uncontrolled jam only got to cell %d", tr.jam_tail_min);
}

/* 1. One actuator 4 km upstream of the jam: feasible, and it is done. */
static void feasible_actuator_dissolves_jam(void **state)
{
    (void)state;
    struct scenario s;
    struct sumo_options o;
    load(&s, &o, 0.25);
    const double y0[] = {1.0};
    struct test_draw t;
    free_flow_draw(&t, &s.p, y0, 1);
    struct trace tr;
    run(&s.p, &o, &t.dr, s.p.n_steps, &tr);
    if (!(tr.first_check_u[0] >= s.p.u_min_kmh))
        fail_msg("the check says the actuator cannot (u = %g)", tr.first_check_u[0]);
    assert_true(tr.first_commanded[0] >= 0);
    assert_true(tr.jam_steps > 10); /* there was a jam to dissolve */
    if (tr.jam_tail_min <= 5)
        fail_msg("the jam got to cell %d", tr.jam_tail_min);
    if (!(tr.jam_last_step < tr.steps - 20))
        fail_msg("the jam lasted until step %d of %d", tr.jam_last_step, tr.steps);
}

/* 2. An actuator that first sees the jam from about 0.7 km (2.3 km at
 *    t = 0: at 4.2 km when the jam is found, at t ~ 70 s) and one far
 *    upstream (0.5 km): the far one is engaged before the near one meets
 *    the tail. */
static void infeasible_actuator_hands_over_early(void **state)
{
    (void)state;
    struct scenario s;
    struct sumo_options o;
    load(&s, &o, 0.25);
    const double y0[] = {2.3, 0.5};
    struct test_draw t;
    free_flow_draw(&t, &s.p, y0, 2);
    struct trace tr;
    run(&s.p, &o, &t.dr, s.p.n_steps, &tr);
    if (tr.saturated[0] < 0)
        fail_msg("the check never said the near actuator cannot");
    assert_true(tr.first_commanded[1] >= 0);
    /* before the near one meets the tail, or at least while the jam lives */
    int deadline = tr.met_tail[0] >= 0 ? tr.met_tail[0] - 1 : tr.jam_last_step;
    if (!(tr.first_commanded[1] <= deadline))
        fail_msg("the far actuator was engaged at step %d, the near one met the tail at %d",
                 tr.first_commanded[1], tr.met_tail[0]);
}

/* 3. Measurements stop at 3 min, the jam still there: the estimate keeps
 *    it, and the timeout releases every actuator. */
static void blind_actuators_released_by_timeout(void **state)
{
    (void)state;
    struct scenario s;
    struct sumo_options o;
    load(&s, &o, 0.25);
    assert_true(s.p.release_timeout_s > 0.0);
    s.p.release_timeout_s = 120.0; /* shorter than the run */
    const double y0[] = {2.5, 1.0};
    struct test_draw t;
    free_flow_draw(&t, &s.p, y0, 2);
    struct trace tr;
    run(&s.p, &o, &t.dr, (int)(180.0 / s.p.step_s), &tr);
    int commanded = 0;
    for (int k = 0; k < 2; k++) {
        if (tr.first_commanded[k] >= 0)
            commanded++;
        if (tr.longest_command_s[k] > s.p.release_timeout_s + s.p.step_s)
            fail_msg("actuator %d held %g s, the timeout is %g s", k, tr.longest_command_s[k],
                     s.p.release_timeout_s);
    }
    assert_true(commanded >= 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uncontrolled_jam_reaches_entry),
        cmocka_unit_test(feasible_actuator_dissolves_jam),
        cmocka_unit_test(infeasible_actuator_hands_over_early),
        cmocka_unit_test(blind_actuators_released_by_timeout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
