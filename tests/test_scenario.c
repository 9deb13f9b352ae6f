/*
 * test_scenario.c - reading, checking, overriding, writing and
 * fingerprinting scenario files.  Each bad input is a small INI written to
 * a temporary file; the test checks the error code, the line and the key
 * the diagnostic names.  Run from the repository root (scenarios/).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <stdbool.h>
#include <string.h>
#include <unistd.h>

#include "control/controller.h"
#include "core/params.h"
#include "io/scenario.h"

/* Write text to a new temporary file; its name goes to path. */
static void write_temp(const char *text, char *path, size_t size)
{
    temp_path(path, size);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_true(fputs(text, f) >= 0);
    assert_int_equal(fclose(f), 0);
}

/* Load text; return the code, leave the diagnostic in d. */
static int load_text(const char *text, struct scenario *s, struct diag *d)
{
    char path[512];
    write_temp(text, path, sizeof path);
    diag_clear(d);
    int rc = scenario_load(s, path, d);
    unlink(path);
    return rc;
}

static void expect_error(const char *text, int code, long line, const char *field)
{
    struct scenario s;
    struct diag d;
    int rc = load_text(text, &s, &d);
    if (rc != code || d.line != line || strcmp(d.field, field) != 0)
        fail_msg("for\n%s\ngot rc %d line %ld field '%s' (%s), want rc %d line %ld field '%s'",
                 text, rc, d.line, d.field, d.reason, code, line, field);
    assert_true(d.reason[0] != '\0');
    assert_true(d.file[0] != '\0');
}

static void empty_file_gives_paper_defaults(void **state)
{
    (void)state;
    struct scenario s;
    struct diag d;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    struct params p;
    params_default(&p);
    controller_params_default(&p); /* every controller's own keys at their defaults */
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_memory_equal(&s.p, &p, sizeof p);
    assert_string_equal(s.overrides, "");

    const struct sweep_grid *g = &s.grid;
    assert_int_equal(g->n_gap, 4);
    assert_true(g->gap_km[0] == 0.5 && g->gap_km[1] == 1.0 && g->gap_km[2] == 1.5 &&
                g->gap_km[3] == 2.5);
    assert_int_equal(g->n_probe, 4);
    assert_true(g->p_probe[0] == 0.1 && g->p_probe[3] == 0.7);
    assert_int_equal(g->n_actuator, 1);
    assert_true(g->p_actuator[0] == 0.3);
    assert_int_equal(g->n_cases, CASE_PAPER_COUNT); /* the paper's five; detectors when named */
    for (int c = 0; c < CASE_PAPER_COUNT; c++)
        assert_int_equal(g->cases[c], c);
    assert_int_equal(g->runs, 100);
}

static void shipped_scenarios_load(void **state)
{
    (void)state;
    struct scenario paper, empty, shrt;
    struct diag d;
    diag_clear(&d);
    int rc = scenario_load(&paper, "scenarios/paper.ini", &d);
    if (rc != CAV_OK)
        fail_msg("paper.ini: %s:%ld: %s: %s", d.file, d.line, d.field, d.reason);
    assert_int_equal(load_text("", &empty, &d), CAV_OK);
    /* paper.ini spells out exactly the defaults */
    assert_memory_equal(&paper.p, &empty.p, sizeof paper.p);
    assert_memory_equal(&paper.grid, &empty.grid, sizeof paper.grid);

    rc = scenario_load(&shrt, "scenarios/short.ini", &d);
    if (rc != CAV_OK)
        fail_msg("short.ini: %s:%ld: %s: %s", d.file, d.line, d.field, d.reason);
    assert_string_equal(shrt.p.name, "short");
    assert_int_equal(shrt.p.n_cells, 20);
    assert_int_equal(shrt.p.n_steps, 200);
    assert_int_equal(shrt.p.waves_min, 1);
    assert_int_equal(shrt.p.waves_max, 1);
}

static void values_and_lines(void **state)
{
    (void)state;
    struct scenario s;
    struct diag d;
    const char *text = "; comment\n"
                       "[fd]\n"
                       "sigma = 35   ; inline comment\n"
                       "[sweep]\n"
                       "cases = all, none\n"
                       "gap_km = 2\n"
                       "runs = 7\n"
                       "[run]\n"
                       "seed = 18446744073709551614\n"; /* the largest: 2^64 - 1 is reserved */
    assert_int_equal(load_text(text, &s, &d), CAV_OK);
    assert_true(s.p.sigma == 35.0);
    assert_int_equal(s.grid.n_cases, 2);
    assert_int_equal(s.grid.cases[0], CASE_NONE); /* moved first */
    assert_int_equal(s.grid.cases[1], CASE_ALL);
    assert_int_equal(s.grid.n_gap, 1);
    assert_true(s.grid.gap_km[0] == 2.0);
    assert_true(s.p.gap_km == 0.5); /* [cavs] gap_km untouched */
    assert_int_equal(s.grid.runs, 7);
    assert_true(s.p.seed == UINT64_MAX - 1);
    expect_error("[run]\nseed = 18446744073709551615\n", CAV_EINVAL, 2, "seed");
}

static void bad_files(void **state)
{
    (void)state;
    /* unknown key, wrong section, unknown section, outside any section */
    expect_error("[road]\nroad_km = 5\nlanes = 2\n", CAV_EPARSE, 3, "lanes");
    expect_error("[road]\n\nsigma = 40\n", CAV_EPARSE, 3, "sigma");
    expect_error("[roads]\nroad_km = 5\n", CAV_EPARSE, 2, "road_km");
    expect_error("road_km = 5\n", CAV_EPARSE, 1, "road_km");
    /* repeated key, also across two [fd] blocks */
    expect_error("[fd]\nsigma = 40\nsigma = 41\n", CAV_EPARSE, 3, "sigma");
    expect_error("[fd]\nsigma = 40\n[road]\n[fd]\nsigma = 40\n", CAV_EPARSE, 5, "sigma");
    /* missing value, not a number, not an integer */
    expect_error("[fd]\nalpha =\n", CAV_EPARSE, 2, "alpha");
    expect_error("[fd]\nalpha = abc\n", CAV_EPARSE, 2, "alpha");
    expect_error("[fd]\nalpha = 0.2x\n", CAV_EPARSE, 2, "alpha");
    expect_error("[fd]\nalpha = nan\n", CAV_EPARSE, 2, "alpha");
    expect_error("[fd]\nv_kmh = inf\n", CAV_EPARSE, 2, "v_kmh");
    expect_error("[waves]\nwaves_max = 2.5\n", CAV_EPARSE, 2, "waves_max");
    expect_error("[run]\nseed = -1\n", CAV_EPARSE, 2, "seed");
    /* syntax */
    expect_error("[road\nroad_km = 5\n", CAV_EPARSE, 1, "");
    expect_error("[road]\nroad_km 5\n", CAV_EPARSE, 2, "");
    /* ranges */
    expect_error("[fd]\nalpha = 1.5\n", CAV_EINVAL, 2, "alpha");
    expect_error("[road]\nroad_km = -5\n", CAV_EINVAL, 2, "road_km");
    expect_error("[waves]\nwaves_max = 17\n", CAV_EINVAL, 2, "waves_max");
    expect_error("[scenario]\nname = a b\n", CAV_EINVAL, 2, "name");
    /* consistency, with the line of the named key */
    expect_error("[fd]\n\nsigma = 130\n", CAV_EINVAL, 3, "sigma");
    /* sigma is a default: the line is p_jam's, the one the file set */
    expect_error("[fd]\np_jam = 30\n", CAV_EINVAL, 2, "sigma");
    expect_error("[road]\nstep_s = 4\n", CAV_EINVAL, 2, "step_s");
    expect_error("[cavs]\np_actuator = 0.5\np_probe = 0.6\n", CAV_EINVAL, 3, "p_probe");
    expect_error("[road]\ncell_km = 0.3\n", CAV_EINVAL, 2, "cell_km");
    /* sweep */
    expect_error("[sweep]\ngap_km = 0.5,,1\n", CAV_EPARSE, 2, "sweep.gap_km");
    expect_error("[sweep]\ngap_km = 0.5,x\n", CAV_EPARSE, 2, "sweep.gap_km");
    expect_error("[sweep]\ngap_km = 0.5,0\n", CAV_EINVAL, 2, "sweep.gap_km");
    expect_error("[sweep]\ngap_km = 1,1\n", CAV_EINVAL, 2, "sweep.gap_km");
    expect_error("[sweep]\ncases = predefined,all\n", CAV_EINVAL, 2, "cases");
    expect_error("[sweep]\ncases = none,fast\n", CAV_EPARSE, 2, "cases");
    expect_error("[sweep]\ncases = none,all,none\n", CAV_EINVAL, 2, "cases");
    expect_error("[sweep]\nruns = 0\n", CAV_EINVAL, 2, "runs");
    expect_error("[sweep]\np_probe = 0.1, 0.8\n", CAV_EINVAL, 2, "sweep.p_probe");

    struct scenario s;
    struct diag d;
    assert_int_equal(scenario_load(&s, "/nonexistent/x.ini", &d), CAV_EIO);
}

static void overrides(void **state)
{
    (void)state;
    struct scenario s, before;
    struct diag d;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    before = s;

    diag_clear(&d);
    assert_int_equal(scenario_override(&s, "sigma=130", &d), CAV_EINVAL);
    assert_string_equal(d.file, "--set");
    assert_int_equal(d.line, 0);
    assert_string_equal(d.field, "sigma");
    assert_memory_equal(&s, &before, sizeof s);

    assert_int_equal(scenario_override(&s, "lanes=2", &d), CAV_EPARSE);
    assert_int_equal(scenario_override(&s, "sigma", &d), CAV_EPARSE);
    assert_int_equal(scenario_override(&s, "sigma=", &d), CAV_EPARSE);
    assert_int_equal(scenario_override(&s, "sigma=x", &d), CAV_EPARSE);
    assert_int_equal(scenario_override(&s, "alpha=2", &d), CAV_EINVAL);
    assert_string_equal(d.field, "alpha");
    assert_memory_equal(&s, &before, sizeof s);

    assert_int_equal(scenario_override(&s, "gap_km=1.5", &d), CAV_OK);
    assert_true(s.p.gap_km == 1.5);
    assert_int_equal(s.grid.n_gap, 4); /* the sweep list is untouched */
    assert_int_equal(scenario_override(&s, "sweep.gap_km=0.5,1", &d), CAV_OK);
    assert_int_equal(s.grid.n_gap, 2);
    assert_true(s.grid.gap_km[1] == 1.0);
    assert_int_equal(scenario_override(&s, "fd.sigma=35", &d), CAV_OK);
    assert_true(s.p.sigma == 35.0);
    assert_int_equal(scenario_override(&s, "seed=42", &d), CAV_OK);
    assert_true(s.p.seed == 42);
    assert_int_equal(scenario_override(&s, "runs=5", &d), CAV_OK);
    assert_int_equal(s.grid.runs, 5);
    assert_string_equal(s.overrides, "gap_km=1.5;sweep.gap_km=0.5,1;fd.sigma=35;seed=42;runs=5");

    /* a change that breaks a relation with another key */
    before = s;
    assert_int_equal(scenario_override(&s, "v_kmh=200", &d), CAV_EINVAL);
    assert_string_equal(d.field, "step_s");
    assert_memory_equal(&s, &before, sizeof s);
}

/* Write s to a temporary file and load it back into out. */
static void round_trip(const struct scenario *s, struct scenario *out)
{
    char path[512];
    write_temp("", path, sizeof path);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(scenario_write(s, f), CAV_OK);
    assert_int_equal(fclose(f), 0);
    struct diag d;
    diag_clear(&d);
    int rc = scenario_load(out, path, &d);
    if (rc != CAV_OK)
        fail_msg("reload: %s:%ld: %s: %s", d.file, d.line, d.field, d.reason);
    unlink(path);
}

static void write_round_trips(void **state)
{
    (void)state;
    struct scenario s, back;
    struct diag d;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    /* values that need all 17 digits */
    assert_int_equal(scenario_override(&s, "alpha=0.1234567890123456789", &d), CAV_OK);
    assert_int_equal(scenario_override(&s, "sweep.p_probe=0.1,0.2,0.30000000000000004", &d),
                     CAV_OK);
    assert_int_equal(scenario_override(&s, "cases=full,none", &d), CAV_OK);
    assert_int_equal(scenario_override(&s, "seed=12345678901234567890", &d), CAV_OK);
    round_trip(&s, &back);
    assert_memory_equal(&back.p, &s.p, sizeof s.p);
    assert_memory_equal(&back.grid, &s.grid, sizeof s.grid);
    assert_true(scenario_fingerprint(&back) == scenario_fingerprint(&s));
}

static void fingerprint(void **state)
{
    (void)state;
    struct scenario a, b;
    struct diag d;
    assert_int_equal(load_text("", &a, &d), CAV_OK);
    b = a;
    unsigned long long fa = scenario_fingerprint(&a);
    assert_true(fa == scenario_fingerprint(&b));

    assert_int_equal(scenario_override(&b, "seed=99", &d), CAV_OK);
    assert_true(scenario_fingerprint(&b) == fa); /* seed is not part of it */
    assert_int_equal(scenario_override(&b, "runs=200", &d), CAV_OK);
    assert_true(scenario_fingerprint(&b) == fa); /* nor the number of runs */

    b = a;
    assert_int_equal(scenario_override(&b, "sigma=39", &d), CAV_OK);
    assert_true(scenario_fingerprint(&b) != fa);
    b = a;
    assert_int_equal(scenario_override(&b, "sweep.p_actuator=0.2", &d), CAV_OK);
    assert_true(scenario_fingerprint(&b) != fa);
    b = a;
    assert_int_equal(scenario_override(&b, "gap_km=1", &d), CAV_OK);
    assert_true(scenario_fingerprint(&b) != fa);
}

/* Whether [sec] key is a key of a controller registered after the five
 * built-in ones this file lists (their keys are listed like theirs). */
static bool later_controller_key(const char *sec, const char *key)
{
    const struct controller_ops *ops = controller_find(sec);
    if (!ops || controller_index(ops) < 5)
        return false;
    for (int k = 0; k < ops->n_keys; k++)
        if (strcmp(ops->keys[k].key, key) == 0)
            return true;
    return false;
}

static void print_keys_lists_every_key(void **state)
{
    (void)state;
    char buf[32768];
    FILE *f = tmpfile();
    assert_non_null(f);
    scenario_print_keys(f);
    rewind(f);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    /* every key a scenario may set, as "[section] key", and no other */
    static const char *const keys[][2] = {
        {"scenario", "name"},
        {"road", "road_km"},
        {"road", "cell_km"},
        {"road", "step_s"},
        {"road", "duration_h"},
        {"corridor", "lanes_ref"},
        {"corridor", "section_km"},
        {"corridor", "section_lanes"},
        {"corridor", "onramp_km"},
        {"corridor", "onramp_t_h"},
        {"corridor", "onramp_vehh"},
        {"corridor", "onramp_cap_vehh"},
        {"corridor", "merge_priority"},
        {"corridor", "offramp_km"},
        {"corridor", "offramp_share"},
        {"corridor", "ramp_measured"},
        {"fd", "v_kmh"},
        {"fd", "w_kmh"},
        {"fd", "sigma"},
        {"fd", "p_jam"},
        {"fd", "alpha"},
        {"control", "sigma_b"},
        {"control", "u_min_kmh"},
        {"control", "delta_km"},
        {"control", "wave_detect_rho"},
        {"control", "rho_bar_as_printed"},
        {"control", "jam_speed_kmh"},
        {"control", "pass_u_kmh"},
        {"control", "pass_vehh"},
        {"control", "actuator_lane"},
        {"control", "controller"},
        {"jad", "jad_u_min_kmh"},
        {"jad", "jad_replan_s"},
        {"jad", "jad_inflow_km"},
        {"control", "model_plant"},
        {"control", "guard_entry_km"},
        {"control", "release_timeout_s"},
        {"control", "release_free_steps"},
        {"control", "release_at_tail"},
        {"control", "release_meter_s"},
        {"control", "reserve_below"},
        {"control", "abreast_m"},
        {"control", "skip_saturated"},
        {"control", "trigger_margin"},
        {"control", "trigger_steps"},
        {"followerstopper", "u_ms"},
        {"followerstopper", "dx1_m"},
        {"followerstopper", "dx2_m"},
        {"followerstopper", "dx3_m"},
        {"followerstopper", "d1_ms2"},
        {"followerstopper", "d2_ms2"},
        {"followerstopper", "d3_ms2"},
        {"pi_sat", "history_s"},
        {"pi_sat", "g_l_m"},
        {"pi_sat", "g_u_m"},
        {"pi_sat", "v_catch_ms"},
        {"pi_sat", "gamma_m"},
        {"pi_sat", "dxs_min_m"},
        {"pi_sat", "dxs_time_s"},
        {"demand", "q0_vehh"},
        {"demand", "inflow_block_s"},
        {"demand", "inflow_spread"},
        {"demand", "rho0_spread"},
        {"waves", "waves_min"},
        {"waves", "waves_max"},
        {"waves", "wave_start_max_h"},
        {"waves", "wave_rho_c_min"},
        {"waves", "wave_rho_c_max"},
        {"waves", "wave_spill_min_s"},
        {"waves", "wave_spill_max_s"},
        {"sumo", "sumo_gate"},
        {"sumo", "sumo_drivers"},
        {"cavs", "gap_km"},
        {"cavs", "p_probe"},
        {"cavs", "p_actuator"},
        {"sensing", "noise"},
        {"sensing", "noise_abs_vehkm"},
        {"sensing", "count_noise"},
        {"sensing", "p_loss"},
        {"sensing", "ge_p_gb"},
        {"sensing", "ge_p_bg"},
        {"sensing", "ge_loss_bad"},
        {"sensing", "latency_steps"},
        {"sensing", "commands_exact"},
        {"vsl", "detector_spacing_km"},
        {"vsl", "vsl_sign_spacing_km"},
        {"vsl", "vsl_speed_kmh"},
        {"vsl", "vsl_compliance"},
        {"estimator", "observer"},
        {"estimator", "enkf_members"},
        {"estimator", "enkf_model_sd"},
        {"estimator", "enkf_obs_sd"},
        {"estimator", "enkf_obs_rel"},
        {"estimator", "enkf_loc_km"},
        {"run", "seed"},
        {"run", "max_output_mb"},
        {"sweep", "gap_km"},
        {"sweep", "p_probe"},
        {"sweep", "p_actuator"},
        {"sweep", "cases"},
        {"sweep", "runs"},
        {"sweep", "noise"},
        {"sweep", "p_loss"},
        {"sweep", "latency_steps"},
        {"sweep", "observer"},
        {"sweep", "controller"},
    };
    const int n_keys = (int)(sizeof keys / sizeof keys[0]);
    int rows = 0, later = 0;
    bool seen[sizeof keys / sizeof keys[0]] = {false};
    for (const char *line = buf; *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : "") {
        char sec[32], key[64];
        if (sscanf(line, "[%31[^]]] %63s", sec, key) != 2)
            continue; /* the title and the column header */
        rows++;
        int i = 0;
        while (i < n_keys && !(strcmp(keys[i][0], sec) == 0 && strcmp(keys[i][1], key) == 0))
            i++;
        if (i == n_keys && later_controller_key(sec, key)) {
            later++; /* a key of a controller registered after the five above */
            continue;
        }
        if (i == n_keys)
            fail_msg("scenario_print_keys lists [%s] %s, which is not a key", sec, key);
        if (seen[i])
            fail_msg("scenario_print_keys lists [%s] %s twice", sec, key);
        seen[i] = true;
    }
    /* each listed key is known and listed once, so equal counts: all are listed */
    assert_int_equal(rows, n_keys + later);
    int later_keys = 0;
    for (int c = 5; c < controller_count(); c++)
        later_keys += controller_at(c)->n_keys;
    assert_int_equal(later, later_keys);
}

/*
 * Overrides are applied together and checked once, so their order does
 * not matter: from the defaults (duration 1 h, waves up to 0.8 h), a
 * duration of 0.2 h needs wave_start_max_h <= 0.2 -- given in either order.
 * Alone it is refused, naming the file's wave_start_max_h.
 * The passing-flow table needs both of its lists.  A failed consistency
 * check leaves s unchanged and names the key, with --set when an override
 * set it.
 */
static void overrides_checked_together(void **state)
{
    (void)state;
    struct scenario s, before;
    struct diag d;
    const char *fwd[] = {"duration_h=0.2", "wave_start_max_h=0.1"};
    const char *rev[] = {"wave_start_max_h=0.1", "duration_h=0.2"};
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    assert_int_equal(scenario_override_all(&s, fwd, 2, &d), CAV_OK);
    assert_true(s.p.duration_h == 0.2 && s.p.wave_start_max_h == 0.1);
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    assert_int_equal(scenario_override_all(&s, rev, 2, &d), CAV_OK);
    assert_true(s.p.duration_h == 0.2 && s.p.wave_start_max_h == 0.1);
    /* one at a time, the first of rev alone is fine, the first of fwd alone is not */
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    before = s;
    assert_int_equal(scenario_override_all(&s, fwd, 1, &d), CAV_EINVAL);
    assert_string_equal(d.field, "wave_start_max_h"); /* the file's value, named with it */
    assert_string_equal(d.file, "--set");             /* and duration_h's origin */
    assert_non_null(strstr(d.reason, "wave_start_max_h: default, duration_h: --set"));
    assert_memory_equal(&s, &before, sizeof s);
    const char *bad[] = {"duration_h=0.2", "wave_start_max_h=0.5"};
    assert_int_equal(scenario_override_all(&s, bad, 2, &d), CAV_EINVAL);
    assert_string_equal(d.field, "wave_start_max_h");
    assert_string_equal(d.file, "--set");

    /* a value replaced by a shorter one leaves no bytes of the old (the
     * fuzzer found params.ini reloading to other bytes) */
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    struct scenario fresh = s;
    const char *longer[] = {"name=abcdefgh", "sweep.gap_km=1,2,3", "cases=none,full,all"};
    const char *shorter[] = {"name=paper", "sweep.gap_km=0.5,1,1.5,2.5",
                             "cases=none,predefined,adaptive,all,full"};
    assert_int_equal(scenario_override_all(&s, longer, 3, &d), CAV_OK);
    assert_int_equal(scenario_override_all(&s, shorter, 3, &d), CAV_OK);
    assert_memory_equal(&s.p, &fresh.p, sizeof s.p);
    assert_memory_equal(&s.grid, &fresh.grid, sizeof s.grid);

    const char *table[] = {"pass_u_kmh=10,30", "pass_vehh=1500,1200"};
    assert_int_equal(scenario_override_all(&s, table, 2, &d), CAV_OK);
    assert_int_equal(s.p.n_pass, 2);
    assert_true(s.p.pass_vehh[1] == 1200.0);
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    assert_int_equal(scenario_override_all(&s, table, 1, &d), CAV_EINVAL);
    assert_string_equal(d.field, "pass_vehh");
    /* an empty table is the key's absence: the paper's law again */
    assert_int_equal(scenario_override_all(&s, table, 2, &d), CAV_OK);
    const char *clear[] = {"pass_u_kmh=", "pass_vehh="};
    assert_int_equal(scenario_override_all(&s, clear, 2, &d), CAV_OK);
    assert_int_equal(s.p.n_pass, 0);
    assert_int_equal(s.p.n_pass_flows, 0);
    assert_true(s.p.pass_u_kmh[0] == 0.0 && s.p.pass_vehh[1] == 0.0); /* cleared whole */
}

/* The CAV cap holds for [cavs] gap_km, each sweep.gap_km and --set alike;
 * 2 km + 100 km/h * 0.2 h = 22 km, so G = 1e-5 km expects 2.2e6 CAVs. */
static void cav_cap_everywhere(void **state)
{
    (void)state;
    const char *road = "[road]\nroad_km = 2\nduration_h = 0.2\n[waves]\nwave_start_max_h = 0.1\n";
    char text[256];
    snprintf(text, sizeof text, "%s[cavs]\ngap_km = 1e-5\n", road);
    expect_error(text, CAV_EINVAL, 7, "gap_km");
    snprintf(text, sizeof text, "%s[sweep]\ngap_km = 0.5,\n  1e-5\n", road);
    expect_error(text, CAV_EINVAL, 7, "sweep.gap_km"); /* the key's line */
    struct scenario s, before;
    struct diag d;
    assert_int_equal(load_text(road, &s, &d), CAV_OK);
    before = s;
    const char *set[] = {"sweep.gap_km=1,1e-5"};
    assert_int_equal(scenario_override_all(&s, set, 1, &d), CAV_EINVAL);
    assert_string_equal(d.field, "sweep.gap_km");
    assert_non_null(strstr(d.reason, "2.2e+06 CAVs"));
    assert_memory_equal(&s, &before, sizeof s);
}

/* The reason of loading text must contain want. */
static void expect_reason(const char *text, int code, long line, const char *want)
{
    struct scenario s;
    struct diag d;
    int rc = load_text(text, &s, &d);
    if (rc != code || d.line != line || !strstr(d.reason, want))
        fail_msg("for\n%s\ngot rc %d line %ld (%s), want rc %d line %ld with '%s'", text, rc,
                 d.line, d.reason, code, line, want);
}

/* Load n bytes (NULs allowed) as a scenario file. */
static int load_bytes(const char *bytes, size_t n, struct scenario *s, struct diag *d)
{
    char path[512];
    write_temp("", path, sizeof path);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(bytes, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
    diag_clear(d);
    int rc = scenario_load(s, path, d);
    unlink(path);
    return rc;
}

static void not_text_refused(void **state)
{
    (void)state;
    struct scenario s;
    struct diag d;
    /* a NUL at the start of a line used to drop the line (sigma stayed 40) */
    static const char nul_line[] = "[fd]\n\0sigma = 130\n";
    assert_int_equal(load_bytes(nul_line, sizeof nul_line - 1, &s, &d), CAV_EPARSE);
    assert_int_equal(d.line, 2);
    assert_non_null(strstr(d.reason, "NUL"));
    static const char nul_mid[] = "[fd]\nsigma = 3\0"
                                  "0\n";
    assert_int_equal(load_bytes(nul_mid, sizeof nul_mid - 1, &s, &d), CAV_EPARSE);
    assert_int_equal(d.line, 2);
    assert_non_null(strstr(d.reason, "NUL"));
    char zeros[4096] = {0}; /* a file of NULs used to be the paper's defaults */
    assert_int_equal(load_bytes(zeros, sizeof zeros, &s, &d), CAV_EPARSE);
    assert_int_equal(d.line, 1);
    expect_reason("[fd]\nsigma = 4\0330\n", CAV_EPARSE, 2, "control character 0x1b");
    expect_reason("; fine\n\n[fd]\nalpha = 0.2\x01\n", CAV_EPARSE, 4, "control character 0x01");
    /* a line inih would split */
    char longline[400];
    snprintf(longline, sizeof longline, "[fd]\n;%0250d\nsigma = 35\n", 0);
    expect_reason(longline, CAV_EPARSE, 2, "line longer than");
    /* tab and CRLF are text */
    assert_int_equal(load_text("[fd]\r\n\tsigma = 35\r\n", &s, &d), CAV_OK);
    assert_true(s.p.sigma == 35.0);
}

static void hex_and_junk_refused(void **state)
{
    (void)state;
    /* hexadecimal is refused for every numeric key, decimal and integer alike */
    expect_error("[fd]\nsigma = 0x10\n", CAV_EPARSE, 2, "sigma");
    expect_error("[waves]\nwaves_min = 0x1\n", CAV_EPARSE, 2, "waves_min");
    expect_error("[sweep]\ngap_km = 0.5,0x1\n", CAV_EPARSE, 2, "sweep.gap_km");
    expect_error("[fd]\nsigma = 1e400\n", CAV_EPARSE, 2, "sigma");
    expect_error("[fd]\nsigma = nan\n", CAV_EPARSE, 2, "sigma");
    expect_reason("[fd] junk\nsigma = 35\n", CAV_EPARSE, 1, "after the section header");
    struct scenario s;
    struct diag d;
    assert_int_equal(load_text("[fd] ; a comment\nsigma = 35\n", &s, &d), CAV_OK);
    assert_int_equal(load_text("[fd]   \nsigma = 35\n", &s, &d), CAV_OK);
}

static void cfl_covers_w(void **state)
{
    (void)state;
    /* T = 3.6 s, L = 0.1 km: V = 100 km/h is exactly at the limit; W = 150
     * km/h crosses 0.15 km a step (a wave would skip cells) */
    expect_reason("[fd]\nw_kmh = 150\n", CAV_EINVAL, 2, "T*W");
    expect_error("[fd]\nw_kmh = 150\n", CAV_EINVAL, 2, "step_s");
    expect_reason("[fd]\nw_kmh = 100.5\n", CAV_EINVAL, 2, "w_kmh: /");
    struct scenario s;
    struct diag d;
    assert_int_equal(load_text("[fd]\nw_kmh = 100\n", &s, &d), CAV_OK);
    /* the step that suits W: T = 2.4 s, T*W = 0.1 km */
    assert_int_equal(load_text("[road]\nstep_s = 2.4\n[fd]\nw_kmh = 150\n", &s, &d), CAV_OK);
}

static void consistency_names_every_key(void **state)
{
    (void)state;
    /* p_jam = 90 breaks wave_rho_c_min (a default): both named, with where */
    expect_error("[fd]\np_jam = 90\n", CAV_EINVAL, 2, "wave_rho_c_min");
    expect_reason("[fd]\np_jam = 90\n", CAV_EINVAL, 2, "wave_rho_c_min: default");
    expect_reason("[fd]\np_jam = 90\n", CAV_EINVAL, 2, "p_jam: /");
    expect_reason("[fd]\n\nsigma = 50\n[waves]\nwave_rho_c_min = 45\n", CAV_EINVAL, 5, "sigma: /");
    struct scenario s;
    struct diag d;
    assert_int_equal(load_text("[fd]\nsigma = 35\n", &s, &d), CAV_OK);
    const char *kv[] = {"p_jam=28"};
    assert_int_equal(scenario_override_all(&s, kv, 1, &d), CAV_EINVAL);
    assert_string_equal(d.file, "--set");
    assert_string_equal(d.field, "sigma");
    char want[600];
    snprintf(want, sizeof want, "sigma: %s:2, p_jam: --set", s.path);
    if (!strstr(d.reason, want))
        fail_msg("'%s' lacks '%s'", d.reason, want);
}

static void lists_continue_on_indented_lines(void **state)
{
    (void)state;
    struct scenario s;
    struct diag d;
    assert_int_equal(
        load_text("[sweep]\ngap_km = 0.5,1\n    1.5\n\t2.5,3\np_probe = 0.2\n", &s, &d), CAV_OK);
    assert_int_equal(s.grid.n_gap, 5);
    assert_true(s.grid.gap_km[2] == 1.5 && s.grid.gap_km[4] == 3.0);
    assert_int_equal(s.grid.n_probe, 1);
    /* an indented line after a key that is not a list */
    expect_error("[fd]\nsigma = 35\n  40\n", CAV_EPARSE, 3, "sigma");
    /* a continued list is checked whole: a value twice */
    expect_error("[sweep]\ngap_km = 0.5,1\n  0.5\n", CAV_EINVAL, 3, "sweep.gap_km");
    /* a line may end in the comma, and every list continues: cases,
     * observers, controllers (with their variants) */
    assert_int_equal(load_text("[sweep]\ngap_km = 0.5,\n    1,\n    1.5\ncases = none,\n  full\n"
                               "observer = paper,\n  enkf\ncontroller = paper,\n  jad\n"
                               "  paper+reserve_below=2\n",
                               &s, &d),
                     CAV_OK);
    assert_int_equal(s.grid.n_gap, 3);
    assert_true(s.grid.gap_km[1] == 1.0 && s.grid.gap_km[2] == 1.5);
    assert_int_equal(s.grid.n_cases, 2);
    assert_int_equal(s.grid.cases[1], CASE_FULL);
    assert_int_equal(s.grid.n_observer, 2);
    assert_int_equal(s.grid.n_controller, 3);
    assert_string_equal(s.grid.controller[1], "jad");
    assert_string_equal(s.grid.controller[2], "paper+reserve_below=2");
    /* a comma that nothing continues: refused at its line, before the next
     * key or at the end of the file */
    expect_error("[sweep]\ncontroller = paper,\np_probe = 0.2\n", CAV_EPARSE, 2,
                 "sweep.controller");
    expect_error("[sweep]\ngap_km = 0.5,1\n  1.5,\n", CAV_EPARSE, 3, "sweep.gap_km");
    expect_error("[sweep]\ncontroller = paper,\n  nosuch\n", CAV_EINVAL, 3, "sweep.controller");
}

/* A params.ini of a scenario with many overrides and a long sweep list: its
 * lines stay under inih's limit and it loads back to the same values. */
static void long_overrides_round_trip(void **state)
{
    (void)state;
    struct scenario s, back;
    struct diag d;
    assert_int_equal(load_text("", &s, &d), CAV_OK);
    char list[1024];
    size_t used = 0;
    for (int i = 0; i < SWEEP_MAX_VALUES; i++) /* 32 values of 17 digits */
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%.17g", i ? "," : "",
                                 0.1 + i * 0.01234567890123457);
    char over[1100];
    snprintf(over, sizeof over, "sweep.gap_km=%s", list);
    const char *kv[] = {over,
                        "sigma=39.123456789012345",
                        "alpha=0.25123456789012345",
                        "delta_km=0.51234567890123456",
                        "q0_vehh=3100.1234567890123",
                        "inflow_block_s=300.5",
                        "rho0_spread=0.15",
                        "wave_spill_min_s=10.25",
                        "wave_spill_max_s=50.75",
                        "sweep.p_probe=0.1,0.2,0.3,0.4,0.5,0.6",
                        "cases=none,full,all,adaptive,predefined"};
    int n = (int)(sizeof kv / sizeof kv[0]);
    assert_int_equal(scenario_override_all(&s, kv, n, &d), CAV_OK);
    assert_true(strlen(s.overrides) > 600); /* well over one line's 198 characters */
    char path[512];
    write_temp("", path, sizeof path);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(scenario_write(&s, f), CAV_OK);
    assert_int_equal(fclose(f), 0);
    f = fopen(path, "r");
    assert_non_null(f);
    char line[4096];
    size_t longest = 0;
    while (fgets(line, sizeof line, f))
        longest = strlen(line) > longest ? strlen(line) : longest;
    fclose(f);
    unlink(path);
    assert_true(longest < 199);
    round_trip(&s, &back);
    assert_int_equal(back.grid.n_gap, SWEEP_MAX_VALUES);
    assert_memory_equal(&back.p, &s.p, sizeof s.p);
    assert_memory_equal(&back.grid, &s.grid, sizeof s.grid);
    assert_true(scenario_fingerprint(&back) == scenario_fingerprint(&s));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(empty_file_gives_paper_defaults),
        cmocka_unit_test(shipped_scenarios_load),
        cmocka_unit_test(values_and_lines),
        cmocka_unit_test(bad_files),
        cmocka_unit_test(overrides),
        cmocka_unit_test(overrides_checked_together),
        cmocka_unit_test(write_round_trips),
        cmocka_unit_test(fingerprint),
        cmocka_unit_test(print_keys_lists_every_key),
        cmocka_unit_test(not_text_refused),
        cmocka_unit_test(hex_and_junk_refused),
        cmocka_unit_test(cfl_covers_w),
        cmocka_unit_test(consistency_names_every_key),
        cmocka_unit_test(lists_continue_on_indented_lines),
        cmocka_unit_test(long_overrides_round_trip),
        cmocka_unit_test(cav_cap_everywhere),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
