/*
 * test_api.c - the public interface include/cavsim.h, used as a program
 * outside cavsim would: open from text, step, read the state, override
 * the controller, the errors, the result record, close.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cavsim.h>

#include "testutil.h"

/* 20 cells of 0.1 km, 100 steps of 3.6 s, one wave in the first 0.05 h. */
static const char scenario_text[] = "[scenario]\nname = apitest\n"
                                    "[road]\nroad_km = 2\ncell_km = 0.1\nstep_s = 3.6\n"
                                    "duration_h = 0.1\n"
                                    "[waves]\nwaves_min = 1\nwaves_max = 1\n"
                                    "wave_start_max_h = 0.05\n"
                                    "[run]\nseed = 7\n";

static cavsim_sim *open_text(const char *const *set, int n)
{
    char err[512];
    cavsim_sim *sim = NULL;
    int rc = cavsim_open(NULL, scenario_text, set, n, &sim, err, sizeof err);
    if (rc != CAVSIM_OK)
        fail_msg("cavsim_open: %s", err);
    assert_non_null(sim);
    return sim;
}

/* Vehicles on the segment from the true density: sum rho_i * L. */
static double vehicles_on_segment(cavsim_sim *sim)
{
    double rho[64];
    int n = cavsim_density(sim, rho, 64);
    assert_int_equal(n, 20);
    double veh = 0.0;
    for (int i = 0; i < n; i++)
        veh += rho[i] * 0.1;
    return veh;
}

static void test_open_step_read(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_n_cells(sim), 20);
    assert_int_equal(cavsim_n_steps(sim), 100);         /* 0.1 h / 3.6 s */
    assert_int_equal(cavsim_done(sim), CAVSIM_EMISUSE); /* no run yet */
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "adaptive", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_step_index(sim), 0);
    assert_true(vehicles_on_segment(sim) > 0.0);
    double tts_before = cavsim_tts_veh_h(sim);
    for (int k = 0; k < 10; k++)
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    assert_int_equal(cavsim_step_index(sim), 10);
    assert_near(cavsim_time_s(sim), 36.0, 1e-12);
    /* TTS grows by at least T * (vehicles now) each step: it only grows */
    assert_true(cavsim_tts_veh_h(sim) > tts_before);
    double est[20];
    int measured[20];
    assert_int_equal(cavsim_estimate(sim, est, 20), 20);
    assert_int_equal(cavsim_measured(sim, measured, 20), 20);
    for (int i = 0; i < 20; i++) {
        assert_true(est[i] >= 0.0 && est[i] <= 120.0 + 1e-9); /* within [0, P] */
        assert_true(measured[i] == 0 || measured[i] == 1);
    }
    double v;
    assert_int_equal(cavsim_param(sim, "v_kmh", &v), CAVSIM_OK);
    assert_near(v, 100.0, 0.0 + 1e-12);
    assert_int_equal(cavsim_param(sim, "step_s", &v), CAVSIM_OK);
    assert_near(v, 3.6, 1e-15);
    assert_int_equal(cavsim_param(sim, "no_such_key", &v), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "no_such_key"));
    cavsim_close(&sim);
}

static void test_run_result_record(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_reset(sim, 3, "none", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    assert_int_equal(cavsim_done(sim), 1);
    int k = cavsim_result_index("tts_veh_h");
    assert_true(k >= 0);
    assert_string_equal(cavsim_result_name(k), "tts_veh_h");
    assert_int_equal(cavsim_result_index("no_such_column"), -1);
    assert_null(cavsim_result_name(cavsim_result_count()));
    double tts, tts_min, delay, unc;
    assert_int_equal(cavsim_result_value(sim, k, &tts), CAVSIM_OK);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("tts_min_veh_h"), &tts_min), 0);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("delay_ratio"), &delay), 0);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("tts_unc_veh_h"), &unc), 0);
    /* case none: its own reference (delay ratio 1 by definition), and the
     * least TTS the inflow allows is q0/V * l * t_sim, below it */
    assert_near(delay, 1.0, 0.0 + 1e-15);
    assert_near(tts, unc, 1e-12);
    assert_true(tts >= tts_min);
    char text[64];
    assert_int_equal(cavsim_result_text(sim, cavsim_result_index("case"), text, sizeof text), 0);
    assert_string_equal(text, "none");
    assert_int_equal(cavsim_result_text(sim, cavsim_result_index("seed"), text, sizeof text), 0);
    assert_string_equal(text, "3");
    assert_int_equal(cavsim_result_text(sim, cavsim_result_index("overrides"), text, sizeof text),
                     0);
    assert_string_equal(text, "seed=3"); /* reset's seed acts as the override */
    /* the value and summary.csv's text (10 significant digits) agree */
    assert_int_equal(cavsim_result_text(sim, k, text, sizeof text), 0);
    char again[64];
    snprintf(again, sizeof again, "%.10g", tts);
    assert_string_equal(text, again);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("plant"), &tts), CAVSIM_EINVAL);
    assert_int_equal(cavsim_result_text(sim, k, text, 2), CAVSIM_EINVAL); /* too small */
    cavsim_close(&sim);
}

/* Steps until an actuator is on the first 1.5 km of the road (so that it
 * is still there two steps later); its id, or -1. */
static int find_actuator(cavsim_sim *sim)
{
    while (!cavsim_done(sim)) {
        int id[64], type[64];
        double y[64];
        int n = cavsim_cavs(sim, id, type, y, NULL, NULL, NULL, NULL, 64);
        assert_true(n >= 0);
        for (int k = 0; k < n; k++)
            if (type[k] == 2 && y[k] < 1.5)
                return id[k];
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    }
    return -1;
}

/* The CAV id's position, speed and commanded speed; false if it is gone. */
static bool cav_state(cavsim_sim *sim, int want, double *y, double *v, double *u)
{
    int id[64];
    double ys[64], vs[64], us[64];
    int lane[64];
    int n = cavsim_cavs(sim, id, NULL, ys, vs, us, lane, NULL, 64);
    for (int k = 0; k < n; k++) {
        assert_int_equal(lane[k], -1); /* the CTM has no lanes */
        if (id[k] == want) {
            *y = ys[k], *v = vs[k], *u = us[k];
            return true;
        }
    }
    return false;
}

static void test_override_commands(void **state)
{
    (void)state;
    const char *set[] = {"p_probe=0", "p_actuator=1"};
    cavsim_sim *sim = open_text(set, 2);
    assert_int_equal(cavsim_reset(sim, 5, "adaptive", NULL), CAVSIM_OK);
    int a = find_actuator(sim);
    assert_true(a >= 0);
    double y0, v0, u0, y1, v1, u1;
    assert_true(cav_state(sim, a, &y0, &v0, &u0));
    const double u_cmd = 42.5;
    assert_int_equal(cavsim_command(sim, 1, &a, &u_cmd), CAVSIM_OK);
    assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    assert_true(cav_state(sim, a, &y1, &v1, &u1));
    {
        assert_near(u1, u_cmd, 0.0 + 1e-12); /* the speed commanded is the one given */
        /* it moved at most u T: 42.5 km/h * 3.6 s = 0.0425 km */
        assert_true(y1 - y0 <= u_cmd * 3.6 / 3600.0 + 1e-12);
        assert_true(v1 <= u_cmd + 1e-9);
    }
    /* an id that is not a CAV on the road: refused, naming it, nothing set */
    int ids[2] = {a, 99999};
    double us[2] = {10.0, 10.0};
    assert_false(cavsim_done(sim));
    {
        double u_prev = u1;
        assert_int_equal(cavsim_command(sim, 2, ids, us), CAVSIM_EINVAL);
        assert_non_null(strstr(cavsim_errmsg(sim), "CAV 99999 is not on the road"));
        us[0] = -1.0;
        assert_int_equal(cavsim_command(sim, 1, ids, us), CAVSIM_EINVAL);
        assert_non_null(strstr(cavsim_errmsg(sim), "expected a finite speed"));
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
        assert_true(cav_state(sim, a, &y1, &v1, &u1));
        assert_true(u1 != 10.0 || u_prev == 10.0); /* the refused 10 was not applied */
    }
    cavsim_close(&sim);
}

static void test_errors(void **state)
{
    (void)state;
    char err[512];
    cavsim_sim *sim = (cavsim_sim *)&err; /* overwritten with NULL on failure */
    const char *bad[] = {"no_such_key=1"};
    assert_int_equal(cavsim_open(NULL, scenario_text, bad, 1, &sim, err, sizeof err),
                     CAVSIM_EPARSE);
    assert_null(sim);
    assert_non_null(strstr(err, "no_such_key: unknown key"));
    const char *range[] = {"sigma=-3"};
    assert_true(cavsim_open(NULL, scenario_text, range, 1, &sim, err, sizeof err) < 0);
    assert_non_null(strstr(err, "sigma"));
    assert_int_equal(cavsim_open(NULL, NULL, NULL, 0, &sim, err, sizeof err), CAVSIM_EINVAL);
    assert_int_equal(cavsim_open(NULL, "", NULL, 0, &sim, err, sizeof err), CAVSIM_EINVAL);
    assert_non_null(strstr(err, "neither a scenario file nor a text"));
    assert_int_equal(cavsim_open("/nonexistent/x.ini", NULL, NULL, 0, &sim, NULL, 0), CAVSIM_EIO);

    sim = open_text(NULL, 0);
    assert_int_equal(cavsim_step(sim), CAVSIM_EMISUSE);
    assert_non_null(strstr(cavsim_errmsg(sim), "reset"));
    assert_int_equal(cavsim_reset(sim, 1, "sideways", NULL), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "unknown case 'sideways'"));
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", "nobody"), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "nobody"));
    assert_int_equal(cavsim_set_plant(sim, "cellular", NULL, 0), CAVSIM_EINVAL);
    const char *opt[] = {"sumo-backend=traci"};
    assert_int_equal(cavsim_set_plant(sim, "ctm", opt, 1), CAVSIM_EINVAL);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    double rho[4];
    assert_int_equal(cavsim_density(sim, rho, 4), CAVSIM_EINVAL); /* 20 cells */
    assert_int_equal(cavsim_finish(sim), CAVSIM_EMISUSE);         /* not at the end */
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    assert_int_equal(cavsim_step(sim), CAVSIM_EMISUSE);
    assert_non_null(strstr(cavsim_errmsg(sim), "finished"));
    cavsim_close(&sim);
    cavsim_close(NULL);
    cavsim_close(&sim); /* sim is NULL: nothing */
    assert_string_equal(cavsim_errmsg(NULL), "no simulation");
}

/* The same seed: the same trajectory, step by step; another seed: another. */
static void test_reset_replays(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    double first[100], again[100];
    for (int pass = 0; pass < 2; pass++) {
        assert_int_equal(cavsim_reset(sim, 11, "adaptive", NULL), CAVSIM_OK);
        for (int k = 0; !cavsim_done(sim); k++) {
            (pass ? again : first)[k] = vehicles_on_segment(sim);
            assert_int_equal(cavsim_step(sim), CAVSIM_OK);
        }
    }
    for (int k = 0; k < 100; k++)
        assert_true(first[k] == again[k]);
    assert_int_equal(cavsim_reset(sim, 12, "adaptive", NULL), CAVSIM_OK);
    int differ = 0;
    for (int k = 0; !cavsim_done(sim); k++) {
        differ += vehicles_on_segment(sim) != first[k];
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    }
    assert_true(differ > 0);
    cavsim_close(&sim);
}

/* Files as `cavsim run --out`: the tables, params.ini and summary.csv. */
static void test_output_dir(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(temp_dir(dir, sizeof dir, "api"), 0);
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_set_output_dir(sim, dir), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, CAVSIM_SEED_SCENARIO, "predefined", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    cavsim_close(&sim);
    const char *names[] = {"density.csv", "estimate.csv", "cavs.csv",
                           "waves.csv",   "params.ini",   "summary.csv"};
    for (int k = 0; k < 6; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        assert_int_equal(access(path, R_OK), 0);
    }
    /* density.csv: a header and 20 cells x 100 steps */
    snprintf(path, sizeof path, "%s/density.csv", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    int lines = 0, c;
    while ((c = fgetc(f)) != EOF)
        lines += c == '\n';
    fclose(f);
    assert_int_equal(lines, 1 + 20 * 100);
    remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_step_read),    cmocka_unit_test(test_run_result_record),
        cmocka_unit_test(test_override_commands), cmocka_unit_test(test_errors),
        cmocka_unit_test(test_reset_replays),     cmocka_unit_test(test_output_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
