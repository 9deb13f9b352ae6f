/*
 * test_controller_release.c - the risk-aware release rules of the paper's
 * controller (control/controller_paper.c): release_meter_s, reserve_below
 * and abreast_m, run through the ops "paper" on hand-made steps.
 *
 * Setting: the paper's fundamental diagram (V = 100, W = 50 km/h, sigma =
 * 40, P = 120 veh/km, alpha = 0.25, sigma_b = 21, u_min = 30 km/h), cells
 * of 0.1 km, one tracked wave (tail cell 26, head cell 30) with 100 veh/km
 * in cells 25..30 and 30 veh/km elsewhere unless a test says otherwise.
 * An actuator in cell 20 on that wave saturates at u_min (eq. um has no
 * speed in [u_min, V] for it), so it is commanded u_min = 30 km/h.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"
#include "fixtures.h"

#include <math.h>

#include "control/controller.h"
#include "core/params.h"
#include "estimation/tracker.h"
#include "plant/plant.h"
#include "controller_fixtures.h"

#define N_CELLS 50

/* The fixture's FD with the release cases' own: sigma_b 21, W 50, P 120,
 * alpha 0.25, q0 3200 veh/h. */
static void setup_release_params(struct params *p)
{
    struct diag d;
    setup_params_control(p);
    p->sigma_b = 21.0;
    p->w_kmh = 50.0;
    p->p_jam = 120.0;
    p->alpha = 0.25;
    p->q0_vehh = 3200.0;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(p->n_cells, N_CELLS);
}

static void wave_road(double *rho, bool *measured)
{
    for (int i = 0; i < N_CELLS; i++) {
        rho[i] = i >= 25 && i <= 30 ? 100.0 : 30.0;
        measured[i] = false;
    }
}

/* The ops' state for n actuators at y0 (only the count matters to it). */
static void *open_paper(const struct params *p, struct test_draw *td, int n)
{
    const double y0[4] = {3.0, 2.5, 2.0, 1.5};
    make_draw(td, p, 1, 30.0, 3200.0, NULL, y0, n);
    void *st = NULL;
    struct diag d;
    diag_clear(&d);
    assert_int_equal(fixture_open(&controller_paper_ops, p, &td->dr, &st, &d), CAV_OK);
    return st;
}

/*
 * release_meter_s = 10: commanded at t = 0 (u_min on the wave), the wave
 * gone at t = 3.6.  The metering speed on this diagram: the flow at an
 * actuator at u with its platoon, W (u P + (V - u)(sigma - sigma_b)) /
 * (u + W), is 50 (3600 + 1330) / 80 = 3081.25 veh/h at u_min, already above
 * q_d = 0.75 * 4000 = 3000: u_q = u_min = 30.  The platoon behind it (cells
 * 15..19) at 60 veh/km is above q0 / V = 32: it meters at t = 3.6, 7.2 and
 * 10.8 (7.2 s < 10 s since it started) and is let go at t = 14.4.
 */
static void meter_holds_until_timeout(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr, none;
    setup_release_params(&p);
    p.release_meter_s = 10.0;
    one_wave(&p, &tr);
    tracker_init(&none);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    for (int i = 15; i < 20; i++)
        rho[i] = 60.0;
    const struct plant_cav cavs[1] = {cav_in(0, 20, CAV_ACTUATOR)};
    struct test_draw td;
    void *st = open_paper(&p, &td, 1);
    double u[1];
    int focus[1];
    struct controller_input in = {cavs, 1, rho, measured, &tr, 0.0, NULL};
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    assert_double_equal(u[0], 30.0, 1e-12);
    in.tr = &none;
    const double t[4] = {3.6, 7.2, 10.8, 14.4};
    for (int s = 0; s < 4; s++) {
        in.t_s = t[s];
        int n = controller_paper_ops.step(st, &in, u, focus);
        assert_int_equal(focus[0], CONTROLLER_NO_FOCUS);
        if (s < 3) {
            assert_int_equal(n, 1);
            assert_double_equal(u[0], 30.0, 1e-12);
        } else {
            assert_int_equal(n, 0);
            assert_double_equal(u[0], p.v_kmh, 0.0);
        }
    }
    controller_paper_ops.close(st);
}

/* Metering stops at once when the 0.5 km behind the actuator is down to
 * the inflow's density (30 <= 32 veh/km), and it never starts for an
 * actuator that was not commanded; without the key the command ends at V. */
static void meter_stops_on_thin_platoon(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr, none;
    setup_release_params(&p);
    one_wave(&p, &tr);
    tracker_init(&none);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    for (int i = 15; i < 20; i++)
        rho[i] = 60.0;
    const struct plant_cav cavs[2] = {cav_in(0, 35, CAV_ACTUATOR), cav_in(1, 20, CAV_ACTUATOR)};
    double u[2];
    int focus[2];
    for (int on = 0; on < 2; on++) {
        p.release_meter_s = on ? 100.0 : 0.0;
        struct test_draw td;
        void *st = open_paper(&p, &td, 2);
        struct controller_input in = {cavs, 2, rho, measured, &tr, 0.0, NULL};
        assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
        in.tr = &none;
        in.t_s = 3.6;
        assert_int_equal(controller_paper_ops.step(st, &in, u, focus), on);
        assert_double_equal(u[0], p.v_kmh, 0.0); /* never commanded: not metered */
        assert_double_equal(u[1], on ? 30.0 : p.v_kmh, 1e-12);
        for (int i = 15; i < 20; i++)
            rho[i] = 30.0;
        in.t_s = 7.2;
        assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 0);
        assert_double_equal(u[1], p.v_kmh, 0.0);
        for (int i = 15; i < 20; i++)
            rho[i] = 60.0;
        controller_paper_ops.close(st);
    }
}

/*
 * With release_at_tail, an actuator at cell 25 (the wave's tail - 1) is let
 * go by the guard; metering does not override it: it is inside the wave.
 */
static void meter_leaves_the_tail_guard_alone(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_release_params(&p);
    p.release_meter_s = 100.0;
    p.release_at_tail = 1;
    one_wave(&p, &tr);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    struct plant_cav cavs[1] = {cav_in(0, 20, CAV_ACTUATOR)};
    struct test_draw td;
    void *st = open_paper(&p, &td, 1);
    double u[1];
    int focus[1];
    struct controller_input in = {cavs, 1, rho, measured, &tr, 0.0, NULL};
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    cavs[0] = cav_in(0, 25, CAV_ACTUATOR);
    in.t_s = 3.6;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 0);
    assert_double_equal(u[0], p.v_kmh, 0.0);
    controller_paper_ops.close(st);
}

/*
 * The metering speed with a measured passing-flow table (sumo_fit.ini's:
 * 1017, 794, 591, 191, 0 veh/h at 10, 20, 30, 50, 70 km/h; W = 48.6, sigma
 * = 39.2, u_min = 10): q_d = 0.75 * 100 * 39.2 = 2940 veh/h.  Between 30
 * and 50 km/h q_pass(u) = 591 - 20 (u - 30), so the flow at the actuator
 * is 48.6 (100 u + 1191) / (u + 48.6); = 2940 at u = 85001.4 / 1920 =
 * 44.27156 km/h.
 */
static void meter_speed_with_a_pass_table(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr, none;
    setup_release_params(&p);
    p.w_kmh = 48.6;
    p.sigma = 39.2;
    p.sigma_b = 20.1;
    p.u_min_kmh = 10.0;
    p.release_meter_s = 100.0;
    const double pu[5] = {10, 20, 30, 50, 70}, pq[5] = {1017, 794, 591, 191, 0};
    p.n_pass = p.n_pass_flows = 5;
    for (int k = 0; k < 5; k++)
        p.pass_u_kmh[k] = pu[k], p.pass_vehh[k] = pq[k];
    one_wave(&p, &tr);
    tracker_init(&none);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    for (int i = 15; i < 20; i++)
        rho[i] = 60.0;
    const struct plant_cav cavs[1] = {cav_in(0, 20, CAV_ACTUATOR)};
    struct test_draw td;
    void *st = open_paper(&p, &td, 1);
    double u[1];
    int focus[1];
    struct controller_input in = {cavs, 1, rho, measured, &tr, 0.0, NULL};
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    in.tr = &none;
    in.t_s = 3.6;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    assert_double_equal(u[0], 85001.4 / 1920.0, 1e-9);
    controller_paper_ops.close(st);
}

/*
 * reserve_below = 2 with l / G * p_a = 5 / 1.5 * 0.3 = 1 actuator expected:
 * of two actuators upstream of the wave (cells 22 and 20), the downstream
 * one is left at V while one wave has been seen; the other is commanded on
 * the wave itself, as if it were alone.  A new track (id 8) with its head
 * in cell 33, 0.3 km downstream of wave 7's (cell 30), is the same jam split
 * (within 0.5 km): still one wave, still the reserve.  A new track (id 9)
 * at cell 40, 0.7 km beyond the others, is a second wave: both commanded.
 * At G = 0.5 (3 expected) there is no reserve.
 */
static void reserve_keeps_the_downstream_one(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_release_params(&p);
    p.reserve_below = 2.0;
    p.gap_km = 1.5;
    p.p_actuator = 0.3;
    one_wave(&p, &tr);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    const struct plant_cav cavs[2] = {cav_in(0, 22, CAV_ACTUATOR), cav_in(1, 20, CAV_ACTUATOR)};
    const struct plant_cav alone[2] = {cav_in(0, 22, CAV_PROBE), cav_in(1, 20, CAV_ACTUATOR)};
    struct test_draw td;
    void *st = open_paper(&p, &td, 2);
    double u[2], u_alone[2];
    int focus[2], focus_alone[2];
    struct controller_input in = {cavs, 2, rho, measured, &tr, 0.0, NULL};
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    struct controller_input ref = {alone, 2, rho, measured, &tr, 0.0, NULL};
    assert_int_equal(controller_compute(&p, &ref, u_alone, focus_alone), 1);
    assert_double_equal(u[0], p.v_kmh, 0.0);
    assert_int_equal(focus[0], CONTROLLER_NO_FOCUS);
    assert_double_equal(u[1], u_alone[1], 0.0);
    assert_int_equal(focus[1], 7);
    tr.w[1] = tr.w[0]; /* the jam split: a track downstream within 0.5 km */
    tr.w[1].id = 8;
    tr.w[1].head_cell = 33;
    tr.n = 2;
    in.t_s = 3.6;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 1);
    assert_double_equal(u[0], p.v_kmh, 0.0);
    tr.w[2] = tr.w[0]; /* a second wave enters */
    tr.w[2].id = 9;
    tr.w[2].head_cell = 40;
    tr.n = 3;
    in.t_s = 7.2;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 2);
    assert_true(u[0] < p.v_kmh);
    tr.n = 1; /* and stays seen when it is gone */
    in.t_s = 10.8;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 2);
    controller_paper_ops.close(st);

    p.gap_km = 0.5;
    st = open_paper(&p, &td, 2);
    in.t_s = 0.0;
    assert_int_equal(controller_paper_ops.step(st, &in, u, focus), 2);
    controller_paper_ops.close(st);
}

/*
 * abreast_m: two actuators 30 m apart (y = 2.05 and 2.02 km) upstream of the
 * wave are both commanded u_min without the rule; with abreast_m = 50 the
 * upstream one is left at V, with abreast_m = 20 both stay commanded.
 */
static void abreast_releases_the_upstream_one(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_release_params(&p);
    one_wave(&p, &tr);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    wave_road(rho, measured);
    struct plant_cav cavs[2] = {cav_in(0, 20, CAV_ACTUATOR), cav_in(1, 20, CAV_ACTUATOR)};
    cavs[1].y_km = 2.02;
    const double dist_m[3] = {0.0, 50.0, 20.0};
    const int controlled[3] = {2, 1, 2};
    for (int c = 0; c < 3; c++) {
        p.abreast_m = dist_m[c];
        struct test_draw td;
        void *st = open_paper(&p, &td, 2);
        double u[2];
        int focus[2];
        struct controller_input in = {cavs, 2, rho, measured, &tr, 0.0, NULL};
        assert_int_equal(controller_paper_ops.step(st, &in, u, focus), controlled[c]);
        assert_double_equal(u[0], 30.0, 1e-12);
        assert_double_equal(u[1], controlled[c] == 2 ? 30.0 : p.v_kmh, 1e-12);
        controller_paper_ops.close(st);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(meter_holds_until_timeout),
        cmocka_unit_test(meter_stops_on_thin_platoon),
        cmocka_unit_test(meter_leaves_the_tail_guard_alone),
        cmocka_unit_test(meter_speed_with_a_pass_table),
        cmocka_unit_test(reserve_keeps_the_downstream_one),
        cmocka_unit_test(abreast_releases_the_upstream_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
