/*
 * test_controller_local.c - the per-actuator baselines of Stern et al. 2018
 * (control/controller_followerstopper.c, controller_pi_sat.c) through
 * their ops, on values worked out by hand (docs/MODEL.md section 14), and
 * their refusal on a plant without the actuators' local view (the CTM).
 *
 * Defaults: U = 7 m/s, dx^0 = 4.5, 5.25, 6.0 m, d = 1.5, 1.0, 0.5 m/s^2;
 * PI: history 38 s, g_l = 7 m, g_u = 30 m, v_catch = 1 m/s, gamma = 2 m,
 * dx_s = max(2 s * dv, 4 m).  Speeds in the controller's input and output
 * are km/h (x 3.6 of the m/s below).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"
#include "fixtures.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control/controller.h"
#include "core/params.h"
#include "experiment/experiment.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"

#define TOL 1e-9

/* An actuator (draw id 0) at speed v with a leader gap_m ahead at v_lead (m/s). */
static struct plant_cav actuator(double gap_m, double v_ms, double v_lead_ms)
{
    struct plant_cav c = {0, CAV_ACTUATOR, 1.0, 3.6 * v_ms, gap_m, 3.6 * v_lead_ms};
    return c;
}

/* One step of ops on the single CAV c; returns its command in m/s. */
static double one_step(const struct controller_ops *ops, void *st, struct plant_cav c)
{
    struct controller_input in = {&c, 1, NULL, NULL, NULL, 0.0, NULL};
    double u = -1.0;
    int focus = 0;
    ops->step(st, &in, &u, &focus);
    assert_int_equal(focus, CONTROLLER_NO_FOCUS);
    return u / 3.6;
}

static struct draw one_cav_draw(void)
{
    static struct draw_cav cav[1];
    struct draw dr;
    memset(&dr, 0, sizeof dr);
    dr.n_cavs = 1;
    dr.cav = cav;
    return dr;
}

/* No closing speed (dv = 0): windows at their offsets 4.5, 5.25, 6 m; v~ = 5. */
static void fs_branches_without_closing(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("followerstopper");
    assert_non_null(ops);
    assert_true(ops->needs_local_view);
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &st, &d), CAV_OK);
    assert_near(one_step(ops, st, actuator(4.0, 5.0, 5.0)), 0.0, TOL); /* <= dx_1: stop */
    assert_near(one_step(ops, st, actuator(4.5, 5.0, 5.0)), 0.0, TOL); /* at dx_1 */
    assert_near(one_step(ops, st, actuator(5.0, 5.0, 5.0)), 5.0 * 0.5 / 0.75, TOL); /* 3.333 */
    assert_near(one_step(ops, st, actuator(5.5, 5.0, 5.0)), 5.0 + 2.0 * 0.25 / 0.75, TOL);
    assert_near(one_step(ops, st, actuator(10.0, 5.0, 5.0)), 7.0, TOL);     /* beyond dx_3: U */
    assert_near(one_step(ops, st, actuator(INFINITY, 5.0, NAN)), 7.0, TOL); /* no leader: U */
    /* a leader faster than U: v~ = U = 7, window 2: 7 * 0.5 / 0.75 */
    assert_near(one_step(ops, st, actuator(5.0, 6.0, 9.0)), 7.0 * 0.5 / 0.75, TOL);
    ops->close(st);
}

/* Closing at 2 m/s (v = 8, v_lead = 6): dx_1 = 4.5 + 4/3, dx_2 = 5.25 + 2,
 * dx_3 = 6 + 4 = 10 m; v~ = 6. */
static void fs_windows_grow_with_closing_speed(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("followerstopper");
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &st, &d), CAV_OK);
    /* 5.8 m was window 3 without closing; now below dx_1 = 5.8333: stop */
    assert_near(one_step(ops, st, actuator(5.8, 8.0, 6.0)), 0.0, TOL);
    /* 6.5 m: 6 * (6.5 - 35/6) / (7.25 - 35/6) = 6 * 8/17 = 48/17 */
    assert_near(one_step(ops, st, actuator(6.5, 8.0, 6.0)), 48.0 / 17.0, TOL);
    /* 8 m: 6 + (7 - 6) * 0.75 / 2.75 = 6 + 3/11 */
    assert_near(one_step(ops, st, actuator(8.0, 8.0, 6.0)), 6.0 + 3.0 / 11.0, TOL);
    assert_near(one_step(ops, st, actuator(10.5, 8.0, 6.0)), 7.0, TOL);
    ops->close(st);
}

/* Only actuators are commanded; the others, and a command at or above V,
 * are left at V and not counted. */
static void fs_commands_actuators_only(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("followerstopper");
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &st, &d), CAV_OK);
    struct plant_cav cavs[3] = {actuator(5.0, 5.0, 5.0), actuator(5.0, 5.0, 5.0),
                                actuator(5.0, 5.0, 5.0)};
    cavs[1].type = CAV_PROBE;
    cavs[2].type = CAV_INACTIVE;
    struct controller_input in = {cavs, 3, NULL, NULL, NULL, 0.0, NULL};
    double u[3];
    int focus[3];
    assert_int_equal(ops->step(st, &in, u, focus), 1);
    assert_near(u[0], 3.6 * 5.0 * 0.5 / 0.75, TOL);
    assert_true(u[1] == p.v_kmh && u[2] == p.v_kmh);
    set_controller_key(&p, "fs_u_ms", 30.0); /* 108 km/h > V = 100: capped, uncommanded */
    cavs[0] = actuator(50.0, 25.0, 25.0);
    assert_int_equal(ops->step(st, &in, u, focus), 0);
    assert_true(u[0] == p.v_kmh);
    ops->close(st);
}

/*
 * PI with T = 19 s: the 38 s history holds 2 samples.
 * step 1: v 10, v_lead 8, gap 5: U = 10, target 10 (gap < g_l), dx_s = 4,
 *   alpha 0.5, beta 0.75, v_cmd0 = v = 10: 0.75 (0.5*10 + 0.5*8) + 0.25*10 = 9.25
 * step 2: v 6, v_lead 9, gap 18.5: U = (10+6)/2 = 8, target 8 + 11.5/23 = 8.5,
 *   dx_s = max(6, 4) = 6, alpha 1, beta 0.5: 0.5*8.5 + 0.5*9.25 = 8.875
 * step 3: v 2, v_lead 2, gap 40: U = (6+2)/2 = 4 (the 10 is gone), target 5
 *   (saturated), alpha 1: 0.5*5 + 0.5*8.875 = 6.9375 (7.9375 if 10 were kept)
 * step 4: v 2, v_lead 3, gap 3 < dx_s = 4: alpha 0, beta 1: v_lead = 3
 */
static void pi_blending_saturation_and_history(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    p.step_s = 19.0;
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("pi_sat");
    assert_non_null(ops);
    assert_true(ops->needs_local_view);
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &st, &d), CAV_OK);
    assert_near(one_step(ops, st, actuator(5.0, 10.0, 8.0)), 9.25, TOL);
    assert_near(one_step(ops, st, actuator(18.5, 6.0, 9.0)), 8.875, TOL);
    assert_near(one_step(ops, st, actuator(40.0, 2.0, 2.0)), 6.9375, TOL);
    assert_near(one_step(ops, st, actuator(3.0, 2.0, 3.0)), 3.0, TOL);
    ops->close(st);
}

/* The 38 s mean at T = 0.1 s: 380 samples.  No leader: alpha = 1, target
 * U + v_catch, v_cmd <- (U + 1)/2 + v_cmd/2.  After 380 steps at 5 m/s
 * (v_cmd started at 5, stays 6 - 2^-k), one at 15: U = (379*5 + 15)/380. */
static void pi_mean_over_38_s(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    p.step_s = 0.1;
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("pi_sat");
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &st, &d), CAV_OK);
    double v_cmd = 5.0;
    for (int k = 0; k < 380; k++) {
        v_cmd = 0.5 * (5.0 + 1.0) + 0.5 * v_cmd;
        assert_near(one_step(ops, st, actuator(INFINITY, 5.0, NAN)), v_cmd, 1e-9);
    }
    double u_mean = (379.0 * 5.0 + 15.0) / 380.0;
    v_cmd = 0.5 * (u_mean + 1.0) + 0.5 * v_cmd;
    assert_near(one_step(ops, st, actuator(INFINITY, 15.0, NAN)), v_cmd, 1e-9);
    /* the next one drops a 5 and adds a 15 */
    u_mean = (378.0 * 5.0 + 30.0) / 380.0;
    v_cmd = 0.5 * (u_mean + 1.0) + 0.5 * v_cmd;
    assert_near(one_step(ops, st, actuator(INFINITY, 15.0, NAN)), v_cmd, 1e-9);
    ops->close(st);
}

/* Each open has its own memory: a second controller starts afresh. */
static void pi_state_is_per_open(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    p.step_s = 19.0;
    struct draw dr = one_cav_draw();
    const struct controller_ops *ops = controller_find("pi_sat");
    void *a = NULL, *b = NULL;
    struct diag d;
    assert_int_equal(fixture_open(ops, &p, &dr, &a, &d), CAV_OK);
    assert_int_equal(fixture_open(ops, &p, &dr, &b, &d), CAV_OK);
    assert_near(one_step(ops, a, actuator(5.0, 10.0, 8.0)), 9.25, TOL);
    assert_near(one_step(ops, a, actuator(18.5, 6.0, 9.0)), 8.875, TOL);
    /* b first sees step 2's inputs: U = 6, target 6.5, v_cmd0 = 6: 6.25 */
    assert_near(one_step(ops, b, actuator(18.5, 6.0, 9.0)), 6.25, TOL);
    ops->close(a);
    ops->close(b);
}

/* On the CTM (no gaps) both are refused at open with one line saying why;
 * the paper's law opens there, and both open on a plant with the view. */
static void refused_on_the_ctm(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct draw dr = one_cav_draw();
    assert_false(plant_ctm_factory.has_local_view);
    const char *names[] = {"followerstopper", "pi_sat"};
    for (int k = 0; k < 2; k++) {
        const struct controller_ops *ops = controller_find(names[k]);
        void *st = &st;
        struct diag d;
        diag_clear(&d);
        assert_int_equal(controller_open_on(ops, &p, &dr, false, &st, &d), CAV_EINVAL);
        assert_null(st);
        assert_string_equal(d.field, "controller");
        assert_non_null(strstr(d.reason, names[k]));
        assert_non_null(strstr(d.reason, "CTM"));
        assert_null(strchr(d.reason, '\n'));
        assert_int_equal(controller_open_on(ops, &p, &dr, true, &st, &d), CAV_OK);
        ops->close(st);
    }
    void *st = NULL;
    struct diag d;
    assert_int_equal(controller_open_on(&controller_paper_ops, &p, &dr, false, &st, &d), CAV_OK);
    controller_paper_ops.close(st);
}

/* The run on the CTM plant refuses too, and the CTM's CAVs carry the
 * "none" local view (INFINITY, NaN). */
static void run_on_ctm_refused_and_view_is_none(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    struct run_result res;
    struct diag d;
    snprintf(p.controller, sizeof p.controller, "%s", "pi_sat");
    diag_clear(&d);
    assert_int_equal(experiment_run(&p, &dr, CASE_ALL, &plant_ctm_factory, NULL, &res, &d),
                     CAV_EINVAL);
    assert_string_equal(d.field, "controller");
    assert_non_null(strstr(d.reason, "'pi_sat'"));

    struct plant pl;
    assert_int_equal(plant_ctm_factory.open(NULL, &p, &dr, NULL, &pl, &d), CAV_OK);
    struct plant_view v;
    assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
    assert_true(v.n_cavs > 0);
    for (int k = 0; k < v.n_cavs; k++) {
        assert_true(isinf(v.cavs[k].gap_m) && v.cavs[k].gap_m > 0.0);
        assert_true(isnan(v.cavs[k].leader_v_kmh));
    }
    pl.ops->destroy(pl.impl);
    draw_release(&dr);
}

/* The windows must increase, and g_u exceed g_l: a scenario that breaks
 * this is refused by the controllers' checks, naming the key. */
static void windows_must_increase(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    setup_params(&p);
    assert_int_equal(controller_params_check(&p, &d), CAV_OK);
    set_controller_key(&p, "fs_dx2_m", 4.5);
    assert_int_equal(controller_params_check(&p, &d), CAV_EINVAL);
    assert_string_equal(d.field, "fs_dx2_m");
    setup_params(&p);
    set_controller_key(&p, "pi_g_u_m", 7.0);
    assert_int_equal(controller_params_check(&p, &d), CAV_EINVAL);
    assert_string_equal(d.field, "pi_g_u_m");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fs_branches_without_closing),
        cmocka_unit_test(fs_windows_grow_with_closing_speed),
        cmocka_unit_test(fs_commands_actuators_only),
        cmocka_unit_test(pi_blending_saturation_and_history),
        cmocka_unit_test(pi_mean_over_38_s),
        cmocka_unit_test(pi_state_is_per_open),
        cmocka_unit_test(refused_on_the_ctm),
        cmocka_unit_test(run_on_ctm_refused_and_view_is_none),
        cmocka_unit_test(windows_must_increase),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
