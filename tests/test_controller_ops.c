/*
 * test_controller_ops.c - controllers as plug-ins (control/controller.h):
 * the registry, the paper's law run through its ops against the same law
 * called directly, and the scenario key that names the controller.
 *
 * The reference is the pair controller_compute + controller_remember with
 * a memory the test keeps itself, as experiment.c called them before the
 * ops existed: the ops "paper" must give the same speeds and focus waves,
 * bit for bit, step after step (its memory is its own state).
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
#include "estimation/tracker.h"
#include "experiment/experiment.h"
#include "io/scenario.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"
#include "controller_fixtures.h"

#define N_CELLS 50

static void registry_finds_paper_only(void **state)
{
    (void)state;
    const struct controller_ops *ops = controller_find("paper");
    assert_non_null(ops);
    assert_ptr_equal(ops, &controller_paper_ops);
    assert_string_equal(ops->name, "paper");
    assert_null(controller_find("nosuch"));
    assert_null(controller_find("Paper"));
    assert_null(controller_find(""));
    assert_null(controller_find(NULL));
    assert_ptr_equal(controller_find("vsl"), &controller_vsl_ops); /* SPECIALIST */
    char names[256];
    controller_names(names, sizeof names);
    /* the registry's order: the first five keep their places (a built-in
     * controller added later comes after them, so their blocks and keys
     * stay where they were) */
    const char first[] = "paper, jad, followerstopper, pi_sat, vsl";
    assert_memory_equal(names, first, sizeof first - 1);
    assert_true(names[sizeof first - 1] == '\0' || names[sizeof first - 1] == ',');
    for (int i = 0; i < controller_count(); i++) /* each found by its own name */
        assert_ptr_equal(controller_find(controller_at(i)->name), controller_at(i));
    char tiny[3];
    controller_names(tiny, sizeof tiny); /* cut, but terminated */
    assert_string_equal(tiny, "pa");
}

/*
 * Three CAVs, downstream first: an actuator past the head (id 0, cell 35),
 * a probe (id 1, cell 25), an actuator upstream of the wave (id 2, cell
 * 20) that saturates at u_min on it.  With release_timeout_s = 36 and
 * T = 3.6 s the guard releases id 2 at the 12th step: the memory matters.
 * The ops and the direct calls must agree at every one of 20 steps, before
 * and after the release, and then again once the wave is another one.
 */
static void paper_ops_match_direct_calls(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    p.release_timeout_s = 36.0;
    one_wave(&p, &tr);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0, measured[i] = false;
    for (int i = 25; i <= 30; i++)
        rho[i] = 100.0;
    for (int i = 19; i <= 21; i++)
        measured[i] = true;
    const struct plant_cav cavs[3] = {cav_in(0, 35, CAV_ACTUATOR), cav_in(1, 25, CAV_PROBE),
                                      cav_in(2, 20, CAV_ACTUATOR)};
    struct test_draw td;
    const double y0[3] = {3.55, 2.55, 2.05};
    make_draw(&td, &p, 1, 20.0, 1000.0, NULL, y0, 3);

    const struct controller_ops *ops = controller_find("paper");
    assert_non_null(ops);
    void *st = NULL;
    struct diag d;
    diag_clear(&d);
    assert_int_equal(fixture_open(ops, &p, &td.dr, &st, &d), CAV_OK);
    assert_non_null(st);

    struct controller_memory mem[3];
    controller_memory_init(mem, 3);
    int released_at = -1, commanded_steps = 0;
    for (int step = 0; step < 24; step++) {
        if (step == 20)
            tr.w[0].id = 8; /* another wave: commanded again */
        double t_s = step * 3.6;
        struct controller_input direct = {cavs, 3, rho, measured, &tr, t_s, mem};
        double u_ref[3], u[3];
        int focus_ref[3], focus[3];
        int n_ref = controller_compute(&p, &direct, u_ref, focus_ref);
        controller_remember(&p, &direct, u_ref, focus_ref, mem);
        struct controller_input in = {cavs, 3, rho, measured, &tr, t_s, NULL};
        int n = ops->step(st, &in, u, focus);
        assert_int_equal(n, n_ref);
        assert_memory_equal(u, u_ref, sizeof u); /* bit for bit */
        assert_memory_equal(focus, focus_ref, sizeof focus);
        assert_double_equal(u[0], p.v_kmh, 0.0); /* no wave ahead of it */
        assert_double_equal(u[1], p.v_kmh, 0.0); /* a probe is never commanded */
        if (u[2] < p.v_kmh)
            commanded_steps++;
        else if (released_at < 0)
            released_at = step;
    }
    assert_int_equal(released_at, 11);     /* the guard acted, in both */
    assert_int_equal(commanded_steps, 15); /* steps 0..10 and 20..23 */
    ops->close(st);
}

/* The memory is per run: a second open starts with nobody commanded. */
static void paper_ops_state_is_per_open(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    p.release_timeout_s = 3.6;
    one_wave(&p, &tr);
    double rho[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = i >= 25 && i <= 30 ? 100.0 : 30.0;
    bool measured[N_CELLS] = {false};
    const struct plant_cav cavs[1] = {cav_in(0, 20, CAV_ACTUATOR)};
    struct test_draw td;
    const double y0[1] = {2.05};
    make_draw(&td, &p, 1, 20.0, 1000.0, NULL, y0, 1);
    struct diag d;
    void *a = NULL, *b = NULL;
    assert_int_equal(fixture_open(&controller_paper_ops, &p, &td.dr, &a, &d), CAV_OK);
    double u[1];
    int focus[1];
    /* commanded from t = 0; at t = 3.6 it has been for release_timeout_s:
     * released after that step, so left at V from the next one */
    struct controller_input in0 = {cavs, 1, rho, measured, &tr, 0.0, NULL};
    struct controller_input in1 = {cavs, 1, rho, measured, &tr, 3.6, NULL};
    struct controller_input in2 = {cavs, 1, rho, measured, &tr, 7.2, NULL};
    assert_int_equal(controller_paper_ops.step(a, &in0, u, focus), 1);
    assert_int_equal(controller_paper_ops.step(a, &in1, u, focus), 1);
    assert_int_equal(controller_paper_ops.step(a, &in2, u, focus), 0); /* released */
    assert_double_equal(u[0], p.v_kmh, 0.0);
    assert_int_equal(focus[0], 7); /* still its focus, held back by the guard */
    assert_int_equal(fixture_open(&controller_paper_ops, &p, &td.dr, &b, &d), CAV_OK);
    assert_int_equal(controller_paper_ops.step(b, &in2, u, focus), 1); /* fresh memory */
    assert_true(u[0] < p.v_kmh);
    controller_paper_ops.close(a);
    controller_paper_ops.close(b);
    controller_paper_ops.close(NULL);
}

static int load_text(const char *text, struct scenario *s, struct diag *d)
{
    char path[512];
    temp_path(path, sizeof path);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    diag_clear(d);
    int rc = scenario_load(s, path, d);
    unlink(path);
    return rc;
}

/* The key controller: default paper, left out of a written scenario at
 * its default, an unknown name refused on its line with the known names. */
static void scenario_key_controller(void **state)
{
    (void)state;
    static struct scenario s;
    struct diag d;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    assert_string_equal(s.p.controller, "paper");
    assert_int_equal(load_text("[control]\ncontroller = paper\n", &s, &d), CAV_OK);
    assert_string_equal(s.p.controller, "paper");

    char buf[16384];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    assert_non_null(f);
    assert_int_equal(scenario_write(&s, f), CAV_OK);
    fclose(f);
    assert_null(strstr(buf, "controller")); /* at its default: not written */

    assert_int_equal(load_text("[control]\nsigma_b = 25\ncontroller = nosuch\n", &s, &d),
                     CAV_EINVAL);
    assert_int_equal(d.line, 3);
    assert_string_equal(d.field, "controller");
    assert_non_null(strstr(d.reason, "'nosuch'"));
    assert_non_null(strstr(d.reason, "paper"));

    static struct scenario before;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    before = s;
    diag_clear(&d);
    assert_int_equal(scenario_override(&s, "controller=nosuch", &d), CAV_EINVAL);
    assert_string_equal(d.file, "--set");
    assert_string_equal(d.field, "controller");
    assert_memory_equal(&s, &before, sizeof s); /* refused: unchanged */
    assert_int_equal(scenario_override(&s, "controller=paper", &d), CAV_OK);
    assert_string_equal(s.p.controller, "paper");
}

/* A program that fills struct params itself, past the scenario's check,
 * gets the same refusal from the run (what it opened is closed again:
 * the sanitizer build, make SANITIZER=address, would see a leak). */
static void run_refuses_unknown_controller(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    params_default(&p);
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct test_draw td;
    const double y0[1] = {1.0};
    make_draw(&td, &p, 1, 20.0, 1000.0, NULL, y0, 1);
    snprintf(p.controller, sizeof p.controller, "%s", "nosuch");
    struct run_result res;
    diag_clear(&d);
    assert_int_equal(experiment_run(&p, &td.dr, CASE_ALL, &plant_ctm_factory, NULL, &res, &d),
                     CAV_EINVAL);
    assert_string_equal(d.field, "controller");
    assert_non_null(strstr(d.reason, "'nosuch'"));
    assert_non_null(strstr(d.reason, "known: paper"));
    snprintf(p.controller, sizeof p.controller, "%s", "paper");
    int rc = experiment_run(&p, &td.dr, CASE_ALL, &plant_ctm_factory, NULL, &res, &d);
    if (rc != CAV_OK)
        fail_msg("%s: %s", d.field, d.reason);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(registry_finds_paper_only),
        cmocka_unit_test(paper_ops_match_direct_calls),
        cmocka_unit_test(paper_ops_state_is_per_open),
        cmocka_unit_test(scenario_key_controller),
        cmocka_unit_test(run_refuses_unknown_controller),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
