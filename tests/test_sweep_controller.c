/*
 * test_sweep_controller.c - the controller dimension of a sweep
 * (sweep.controller): the scenario key, the controller column's place in
 * each row layout, the channel point the controller is innermost in (job
 * numbers worked out by hand), the rows the reader accepts and refuses, and
 * the sidecar's list.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <string.h>

#include "batch/sweep_channel.h"
#include "batch/sweep_format.h"
#include "batch/sweep_meta.h"
#include "batch/sweep_plan.h"
#include "batch/sweep_rows.h"
#include "io/result_columns.h"
#include "control/controller.h"
#include "io/scenario.h"

static void load(struct scenario *s, const char *set)
{
    struct diag d;
    assert_int_equal(scenario_load(s, "scenarios/short.ini", &d), CAV_OK);
    if (set)
        assert_int_equal(scenario_override(s, set, &d), CAV_OK);
}

static void key_parses_and_refuses(void **state)
{
    (void)state;
    struct scenario s;
    load(&s, NULL);
    assert_int_equal(s.grid.n_controller, 0);
    load(&s, "sweep.controller=paper,jad");
    assert_int_equal(s.grid.n_controller, 2);
    assert_string_equal(s.grid.controller[0], "paper");
    assert_string_equal(s.grid.controller[1], "jad");
    struct diag d;
    assert_int_equal(scenario_override(&s, "sweep.controller=paper,nosuch", &d), CAV_EINVAL);
    assert_non_null(strstr(d.reason, "unknown controller 'nosuch'"));
    assert_int_equal(scenario_override(&s, "sweep.controller=jad,jad", &d), CAV_EINVAL);
    assert_non_null(strstr(d.reason, "listed twice"));
    assert_int_equal(s.grid.n_controller, 2); /* a refused override leaves s as it was */
    assert_int_equal(scenario_override(&s, "sweep.controller=", &d), CAV_OK);
    assert_int_equal(s.grid.n_controller, 0);
}

/* A variant sets the controller's own keys (issue 31 #14): FollowerStopper's
 * U, checked as the key itself (its range, its windows' order); the same
 * key twice is refused; two spellings of one arm are one arm. */
static void variants_set_own_keys(void **state)
{
    (void)state;
    struct scenario s;
    struct params p;
    struct diag d;
    load(&s, NULL);
    const struct controller_ops *fs = controller_find("followerstopper");
    assert_non_null(fs);
    assert_int_equal(scenario_controller_params(&s, "followerstopper+fs_u_ms=5", &p, &d), CAV_OK);
    assert_string_equal(p.controller, "followerstopper");
    assert_true(controller_key_get(&p, fs, 0) == 5.0);
    assert_true(controller_key_get(&s.p, fs, 0) == 7.0); /* the scenario's own is left as it was */
    assert_int_equal(scenario_controller_params(&s, "followerstopper+fs_u_ms=0", &p, &d),
                     CAV_EINVAL);
    assert_non_null(strstr(d.reason, "fs_u_ms (0) must be > 0"));
    assert_int_equal(scenario_controller_params(&s, "followerstopper+fs_dx2_m=4", &p, &d),
                     CAV_EINVAL);
    assert_non_null(strstr(d.reason, "fs_dx2_m (4) must exceed fs_dx1_m (4.5)"));
    assert_int_equal(scenario_controller_params(&s, "followerstopper+fs_u_ms=5+fs_u_ms=6", &p, &d),
                     CAV_EINVAL);
    assert_non_null(strstr(d.reason, "'fs_u_ms' set twice"));
    assert_int_equal(scenario_controller_params(&s, "jad+fs_u_ms=5", &p, &d), CAV_EINVAL);
    assert_non_null(strstr(d.reason, "not a key of [control] or of [jad]"));
    assert_int_equal(
        scenario_override(&s, "sweep.controller=followerstopper,followerstopper+fs_u_ms=7", &d),
        CAV_EINVAL);
    assert_non_null(strstr(d.reason, "are the same arm"));
    assert_int_equal(
        scenario_override(&s, "sweep.controller=followerstopper,followerstopper+fs_u_ms=7.5", &d),
        CAV_OK);
}

/* The controller column is last: 23rd without the channel, 27th with it. */
static void column_places(void **state)
{
    (void)state;
    const char *names[RESULT_COLUMNS_MAX + 1];
    assert_int_equal(result_columns_names(RESULT_SWEEP, names), 22);
    assert_int_equal(result_columns_names(RESULT_SWEEP_CONTROLLER, names), 23);
    assert_string_equal(names[21], "wall_s");
    assert_string_equal(names[22], "controller");
    assert_int_equal(result_columns_names(RESULT_SWEEP_CHANNEL_CONTROLLER, names), 27);
    assert_string_equal(names[25], "observer");
    assert_string_equal(names[26], "controller");
    assert_int_equal(result_columns_names(RESULT_SWEEP_CHANNEL, names), 26);
    assert_string_equal(names[25], "observer");
    assert_int_equal(result_columns_names(RESULT_SUMMARY, names), 25);
    for (int k = 0; k < 25; k++)
        assert_string_not_equal(names[k], "controller");
    char a[SWEEP_HEADER_MAX], b[SWEEP_HEADER_MAX];
    sweep_format_current(false, false, a);
    sweep_format_current(false, true, b);
    assert_int_equal(strncmp(a, b, strlen(a)), 0);
    assert_string_equal(b + strlen(a), ",controller");
}

/* 2 gaps x 1 x 1, 2 observers, 3 controllers: a channel point is
 * observer * 3 + controller. */
static void points_by_hand(void **state)
{
    (void)state;
    struct scenario s;
    load(&s, "sweep.controller=paper,jad");
    struct diag d;
    assert_int_equal(scenario_override(&s, "sweep.observer=paper,enkf", &d), CAV_OK);
    const struct sweep_grid *g = &s.grid;
    assert_true(sweep_grid_has_controller(g));
    assert_int_equal(sweep_controller_points(g), 2);
    assert_int_equal(sweep_channel_points(g), 4);
    /* observer enkf (1), controller jad (1): 1 * 2 + 1 = 3 */
    assert_int_equal(sweep_channel_index(g, s.p.noise, s.p.p_loss, s.p.latency_steps, 1, "jad"), 3);
    assert_int_equal(sweep_channel_index(g, s.p.noise, s.p.p_loss, s.p.latency_steps, 0, "jad"), 1);
    assert_int_equal(sweep_channel_index(g, s.p.noise, s.p.p_loss, s.p.latency_steps, 0, NULL), -1);
    struct params p = s.p;
    sweep_channel_apply(g, 3, &p);
    assert_string_equal(p.controller, "jad");
    assert_string_equal(p.observer, "enkf");
    sweep_channel_apply(g, 2, &p);
    assert_string_equal(p.controller, "paper");
    assert_string_equal(p.observer, "enkf");
    /* the plan: short.ini's 2 G x 2 p_p x 1 p_a, 4 channel points, 3 runs:
     * job of (G 1, p_p 0.1, enkf, jad, run 2) = 2 * 16 + ((1 * 2 + 0) * 1 + 0) * 4 + 3 = 43 */
    struct sweep_plan js;
    sweep_plan_init(&js, g, 3);
    assert_int_equal(js.n_combos, 16);
    struct sweep_job j = {1, 0, 0, 3, 2};
    assert_int_equal(sweep_plan_index(&js, j), 43);
    /* without the key the plan is the grid's own */
    load(&s, NULL);
    sweep_plan_init(&js, &s.grid, 3);
    assert_int_equal(js.n_combos, 4);
    assert_int_equal(sweep_channel_index(&s.grid, 0, 0, 0, -1, NULL), 0);
}

/* A one-row file of controller `ctl` under header kind (controller) on
 * grid g: CAV_OK or the reader's error. */
static int read_one(const struct sweep_grid *g, bool with_column, const char *ctl, struct diag *d,
                    struct sweep_rows *r)
{
    char header[SWEEP_HEADER_MAX], text[2 * SWEEP_HEADER_MAX];
    sweep_format_current(false, with_column, header);
    snprintf(text, sizeof text, "%s\nctm,0.5,0.1,0.3,0,1,none,1,1,1,1,1,0,0.5,1,1,0,,,,,0.1%s%s\n",
             header, with_column ? "," : "", with_column ? ctl : "");
    struct sweep_expect e = {g, "ctm"};
    return sweep_rows_parse(r, "t.csv", text, strlen(text), &e, d);
}

static void reader_checks_the_column(void **state)
{
    (void)state;
    struct scenario s, plain;
    load(&s, "sweep.controller=paper,jad");
    load(&plain, NULL);
    struct sweep_rows r;
    struct diag d;
    assert_int_equal(read_one(&s.grid, true, "jad", &d, &r), CAV_OK);
    assert_true(r.has_controller);
    assert_false(r.has_channel);
    assert_string_equal(r.row[0].controller, "jad");
    assert_int_equal(r.row[0].i_chan, 1);
    sweep_rows_free(&r);
    assert_int_equal(read_one(&s.grid, true, "nosuch", &d, &r), CAV_EPARSE);
    assert_string_equal(d.field, "controller");
    assert_non_null(strstr(d.reason, "unknown controller 'nosuch'"));
    assert_int_equal(read_one(&s.grid, false, NULL, &d, &r), CAV_EPARSE);
    assert_non_null(strstr(d.reason, "the file no controller column"));
    assert_int_equal(read_one(&plain.grid, true, "jad", &d, &r), CAV_EPARSE);
    assert_non_null(strstr(d.reason, "a controller column in a sweep without a controller list"));
    /* on a grid of paper alone, a jad row is off the grid */
    load(&s, "sweep.controller=paper");
    assert_int_equal(read_one(&s.grid, true, "jad", &d, &r), CAV_EPARSE);
    assert_non_null(strstr(d.reason, "controller jad is not one of the sweep's"));
    /* without an expected grid it is read as it is */
    struct sweep_expect none = {NULL, NULL};
    char header[SWEEP_HEADER_MAX], text[2 * SWEEP_HEADER_MAX];
    sweep_format_current(false, true, header);
    snprintf(text, sizeof text,
             "%s\nctm,0.5,0.1,0.3,0,1,none,1,1,1,1,1,0,0.5,1,1,0,,,,,0.1,paper\n", header);
    assert_int_equal(sweep_rows_parse(&r, "t.csv", text, strlen(text), &none, &d), CAV_OK);
    assert_string_equal(r.row[0].controller, "paper");
    sweep_rows_free(&r);
}

static void sidecar_lists_the_controllers(void **state)
{
    (void)state;
    struct scenario s;
    load(&s, "sweep.controller=jad,paper");
    struct sweep_meta m, plain;
    sweep_meta_make(&m, &s, "ctm", 3, 1, 1, NULL);
    assert_string_equal(m.controller, "jad,paper");
    struct sweep_grid g;
    struct diag d;
    assert_int_equal(sweep_meta_validate(&m, "x.meta", &g, &d), CAV_OK);
    assert_int_equal(g.n_controller, 2);
    assert_string_equal(g.controller[0], "jad");
    assert_string_equal(g.controller[1], "paper");
    load(&s, NULL);
    sweep_meta_make(&plain, &s, "ctm", 3, 1, 1, NULL);
    assert_string_equal(plain.controller, "");
    snprintf(plain.fingerprint, sizeof plain.fingerprint, "%s", m.fingerprint);
    assert_int_equal(sweep_meta_compare(&plain, "a", &m, "b", "f", false, &d), CAV_ECONFLICT);
    assert_non_null(strstr(d.reason, "controller"));
    snprintf(m.controller, sizeof m.controller, "jad,nosuch");
    assert_int_equal(sweep_meta_validate(&m, "x.meta", &g, &d), CAV_ECONFLICT);
    assert_string_equal(d.field, "controller");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(key_parses_and_refuses),
        cmocka_unit_test(variants_set_own_keys),
        cmocka_unit_test(column_places),
        cmocka_unit_test(points_by_hand),
        cmocka_unit_test(reader_checks_the_column),
        cmocka_unit_test(sidecar_lists_the_controllers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
