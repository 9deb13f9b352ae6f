/*
 * test_controller_plugin.c - a controller added without rebuilding cavsim,
 * through include/cavsim.h only: the fixture plug-in tests/plugins/hold.c
 * (build/tests/plugins/hold.so) registered by one call (cavsim_load_plugin),
 * run from the library; what a registration refuses; the library's reset
 * with a sweep's variants; cavsim_param read from the key table.
 *
 * By hand: on a road without waves the CTM lets a CAV in free flow drive
 * at V = 100 km/h, so an actuator commanded hold_kmh < V drives at exactly
 * min(V, hold_kmh) = hold_kmh from the step after it is first seen (at
 * that step it has just entered at the entry cell's speed, or it is at its
 * initial V), and its command is hold_kmh.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cavsim.h>

#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 20 cells of 0.1 km, 100 steps of 3.6 s, no wave; the plug-in's name
 * and key in a file as any other. */
static const char hold_text[] = "[scenario]\nname = holdtest\n"
                                "[road]\nroad_km = 2\ncell_km = 0.1\nstep_s = 3.6\n"
                                "duration_h = 0.1\n"
                                "[waves]\nwaves_min = 0\nwaves_max = 0\nwave_start_max_h = 0.05\n"
                                "[control]\ncontroller = hold\n"
                                "[hold]\nhold_kmh = 30\n"
                                "[run]\nseed = 7\n";

static int load_hold(void **state)
{
    (void)state;
    const char *build = getenv("BUILD") ? getenv("BUILD") : "build";
    char path[512], err[512];
    snprintf(path, sizeof path, "%s/tests/plugins/hold.so", build);
    if (cavsim_load_plugin(path, err, sizeof err) != CAVSIM_OK)
        fail_msg("cavsim_load_plugin: %s", err);
    return 0;
}

static cavsim_sim *open_text(const char *text, const char *const *set, int n)
{
    char err[512];
    cavsim_sim *sim = NULL;
    if (cavsim_open(NULL, text, set, n, &sim, err, sizeof err) != CAVSIM_OK)
        fail_msg("cavsim_open: %s", err);
    return sim;
}

/* Run sim to its end, checking at every step that each actuator seen at
 * an earlier step is commanded `hold` and drives at it; returns how many
 * such (actuator, step) pairs were checked. */
static int run_held(cavsim_sim *sim, double hold)
{
    enum { MAX = 256 };
    static int id[MAX], type[MAX], lane[MAX], sensing[MAX];
    static double y[MAX], v[MAX], u[MAX];
    static char seen[4096];
    memset(seen, 0, sizeof seen);
    int checked = 0;
    while (cavsim_done(sim) == 0) {
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
        int n = cavsim_cavs(sim, id, type, y, v, u, lane, sensing, MAX);
        assert_true(n >= 0);
        for (int k = 0; k < n; k++) {
            if (type[k] != 2)
                continue;
            assert_true(id[k] >= 0 && id[k] < (int)sizeof seen);
            if (seen[id[k]]) {
                assert_near(u[k], hold, 1e-12);
                assert_near(v[k], hold, 1e-9);
                checked++;
            }
            seen[id[k]] = 1;
        }
    }
    return checked;
}

static void plugin_runs_from_the_library(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(hold_text, NULL, 0);
    double v;
    assert_int_equal(cavsim_param(sim, "hold_kmh", &v), CAVSIM_OK);
    assert_near(v, 30.0, 1e-12);
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "full", NULL), CAVSIM_OK);
    assert_true(run_held(sim, 30.0) > 50);
    /* a variant of it, as a sweep lists it, from reset */
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "full", "hold+hold_kmh=20"),
                     CAVSIM_OK);
    assert_int_equal(cavsim_param(sim, "hold_kmh", &v), CAVSIM_OK);
    assert_near(v, 20.0, 1e-12);
    assert_true(run_held(sim, 20.0) > 50);
    /* its check: a hold at V commands no one */
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "full", "hold+hold_kmh=100"),
                     CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "hold_kmh (100) must be below v_kmh (100)"));
    cavsim_close(&sim);
}

static void bad_value_names_the_line(void **state)
{
    (void)state;
    char err[512];
    cavsim_sim *sim = NULL;
    const char text[] = "[control]\ncontroller = hold\n\n[hold]\nhold_kmh = 0\n";
    assert_int_equal(cavsim_open(NULL, text, NULL, 0, &sim, err, sizeof err), CAVSIM_EINVAL);
    assert_null(sim);
    assert_non_null(strstr(err, ":5: hold_kmh: hold_kmh (0) must be in (0, 250]"));
}

/* A controller of the test's own, to be refused in each way in turn. */
static int nop_open(void *app, const void *block, const cavsim_controller_run *run, void **state,
                    cavsim_controller_error *err)
{
    (void)app, (void)block, (void)run, (void)err;
    *state = NULL;
    return CAVSIM_OK;
}
static int nop_step(void *state, const cavsim_controller_view *view, double *u_kmh)
{
    (void)state, (void)view, (void)u_kmh;
    return 0;
}
static void nop_close(void *state)
{
    (void)state;
}

static void registration_refuses_what_would_clash(void **state)
{
    (void)state;
    static cavsim_controller_key key = {"k_m", NULL,   CAVSIM_KEY_DOUBLE, 0, 1.0, 0.0, 2.0, 0,
                                        "m",   "a key"};
    cavsim_controller c = {CAVSIM_CONTROLLER_ABI,
                           "nop",
                           &key,
                           1,
                           sizeof(double),
                           0,
                           NULL,
                           NULL,
                           nop_open,
                           nop_step,
                           nop_close};
    char err[512];
    cavsim_controller bad = c;
    bad.name = "paper";
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    assert_non_null(strstr(err, "'paper' is already registered"));
    bad = c;
    bad.abi = CAVSIM_CONTROLLER_ABI + 1;
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    bad = c;
    bad.step = NULL;
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    bad = c;
    bad.name = "Bad Name";
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    static cavsim_controller_key taken[4];
    const char *ids[4] = {"sigma", "hold_kmh", "fs_u_ms", "k_m"};
    for (int i = 0; i < 3; i++) { /* the scenario's, the plug-in's, a built-in controller's */
        taken[i] = key;
        taken[i].key = ids[i];
        bad = c;
        bad.keys = &taken[i];
        assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
        assert_non_null(strstr(err, "already a scenario key"));
    }
    taken[3] = key;
    taken[3].def = 3.0; /* outside [0, 2] */
    bad = c;
    bad.keys = &taken[3];
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    assert_non_null(strstr(err, "out of its range"));
    taken[3] = key;
    taken[3].offset = 4; /* past its block of 8 bytes, and misaligned */
    bad.keys = &taken[3];
    assert_int_equal(cavsim_register_controller(&bad, err, sizeof err), CAVSIM_EINVAL);
    /* none of these took a place: the valid one registers, then its name is taken */
    assert_int_equal(cavsim_register_controller(&c, err, sizeof err), CAVSIM_OK);
    assert_int_equal(cavsim_register_controller(&c, err, sizeof err), CAVSIM_EINVAL);
}

/* The library takes the variants a sweep takes: "paper+reserve_below=2"
 * is the run given reserve_below=2 by an override. */
static void reset_takes_a_variant(void **state)
{
    (void)state;
    const char *set[] = {"waves_min=1", "waves_max=1", "controller=paper"};
    cavsim_sim *a = open_text(hold_text, set, 3);
    const char *set_b[] = {"waves_min=1", "waves_max=1", "controller=paper", "reserve_below=2"};
    cavsim_sim *b = open_text(hold_text, set_b, 4);
    assert_int_equal(cavsim_reset(a, 7, "full", "paper+reserve_below=2"), CAVSIM_OK);
    assert_int_equal(cavsim_reset(b, 7, "full", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(a), CAVSIM_OK);
    assert_int_equal(cavsim_run(b), CAVSIM_OK);
    double ta, tb;
    int k = cavsim_result_index("tts_veh_h");
    assert_int_equal(cavsim_result_value(a, k, &ta), CAVSIM_OK);
    assert_int_equal(cavsim_result_value(b, k, &tb), CAVSIM_OK);
    assert_true(ta == tb);
    /* and refuses what a sweep refuses */
    assert_int_equal(cavsim_reset(a, 7, "full", "paper+reserve_below=2+reserve_below=3"),
                     CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(a), "'reserve_below' set twice"));
    cavsim_close(&a);
    cavsim_close(&b);
}

/* cavsim_param reads the key table: a key at its default (never written
 * to params.ini), a controller's own key, the [cavs] value of gap_km. */
static void param_reads_the_key_table(void **state)
{
    (void)state;
    const char *set[] = {"gap_km=1.25"};
    cavsim_sim *sim = open_text(hold_text, set, 1);
    double v;
    assert_int_equal(cavsim_param(sim, "noise", &v), CAVSIM_OK); /* at its default, 0 */
    assert_true(v == 0.0);
    assert_int_equal(cavsim_param(sim, "fs_u_ms", &v), CAVSIM_OK); /* FollowerStopper's U */
    assert_true(v == 7.0);
    assert_int_equal(cavsim_param(sim, "gap_km", &v), CAVSIM_OK);
    assert_true(v == 1.25);
    assert_int_equal(cavsim_param(sim, "sweep.gap_km", &v), CAVSIM_EINVAL); /* a list */
    assert_int_equal(cavsim_param(sim, "observer", &v), CAVSIM_EINVAL);     /* a name */
    assert_int_equal(cavsim_param(sim, "nosuch", &v), CAVSIM_EINVAL);
    assert_int_equal(cavsim_param(sim, "fd.sigma", &v), CAVSIM_OK); /* section.key */
    assert_true(v == 40.0);
    cavsim_close(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(plugin_runs_from_the_library),
        cmocka_unit_test(bad_value_names_the_line),
        cmocka_unit_test(registration_refuses_what_would_clash),
        cmocka_unit_test(reset_takes_a_variant),
        cmocka_unit_test(param_reads_the_key_table),
    };
    return cmocka_run_group_tests(tests, load_hold, NULL);
}
