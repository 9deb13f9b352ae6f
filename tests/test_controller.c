/*
 * test_controller.c - the speed law of eq. (um) and the assignment of
 * actuators to waves (controller.c), against values worked out by hand.
 *
 * Derivation of eq. (um).  An actuator at y drives at u towards the head z
 * of a wave (head speed lambda_d < 0, discharge density rho_d).  Let
 * d = z - y be the distance to the head and n the vehicles between them.
 * Vehicles enter that stretch past the actuator, which lets through the
 * density sigma - sigma_b at speed V, i.e. (V - u)(sigma - sigma_b) in the
 * actuator's frame; they leave it at the head, discharging rho_d at speed
 * V while the head moves at lambda_d, i.e. (V - lambda_d) rho_d.  So
 *     n' = (V - u)(sigma - sigma_b) - (V - lambda_d) rho_d,
 *     d' = lambda_d - u.
 * The wave is gone when n = 0, and the actuator should reach the head just
 * then: n(theta) = d(theta) = 0, i.e. n / n' = d / d'.  With n = rho_bar d
 * this is rho_bar d' = n':
 *     rho_bar (lambda_d - u) = (V - u) s - (V - lambda_d) rho_d,  s = sigma - sigma_b
 *     u (s - rho_bar) = V (s - rho_d) + lambda_d (rho_d - rho_bar)
 *     u = [V (rho_d - s) + lambda_d (rho_bar - rho_d)] / (rho_bar - s).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"
#include "fixtures.h"

#include <math.h>
#include <string.h>

#include "control/controller.h"
#include "core/params.h"
#include "plant/plant.h"
#include "estimation/tracker.h"
#include "controller_fixtures.h"

#define N_CELLS 50

/* Eq. (um) as derived above, for the expected values below. */
static double um(const struct params *p, double rho_d, double lambda, double rho_bar)
{
    double s = p->sigma - p->sigma_b;
    return (p->v_kmh * (rho_d - s) + lambda * (rho_bar - rho_d)) / (rho_bar - s);
}

/*
 * sigma = 40, sigma_b = 25 (s = 15), V = 100, rho_c = 110:
 *   rho_d = (W/V)(P - (1 - alpha) sigma - alpha rho_c) = 0.5 (120 - 30 - 27.5) = 31.25
 *   lambda_d = -V (1 - alpha) sigma / (P - (1 - alpha) sigma) = -100 * 30 / 90 = -100/3
 *   rho_bar = 45:
 *   u = [100 (31.25 - 15) - (100/3)(45 - 31.25)] / (45 - 15)
 *     = [1625 - 1375/3] / 30 = (3500/3) / 30 = 350/9 = 38.888... km/h
 */
static void speed_law_by_hand(void **state)
{
    (void)state;
    struct params p;
    setup_params_control(&p);
    double rho_d = params_rho_discharge(&p, 110.0);
    double lambda = params_lambda_d(&p);
    assert_double_equal(rho_d, 31.25, 1e-12);
    assert_double_equal(lambda, -100.0 / 3.0, 1e-12);
    struct control_focus f = {3.0, 30, rho_d, lambda};
    double u = controller_speed(&p, &f, 45.0);
    assert_double_equal(u, 350.0 / 9.0, 1e-12);
    assert_true(u >= p.u_min_kmh && u <= p.v_kmh);

    /* Kinematic consistency: with this u the actuator reaches the head
     * exactly when the vehicles between them are gone.  Take d = 1.3 km. */
    double s = p.sigma - p.sigma_b;
    double d = 1.3, n = 45.0 * d;
    double n_dot = (p.v_kmh - u) * s - (p.v_kmh - lambda) * rho_d;
    double d_dot = lambda - u;
    assert_true(n_dot < 0.0 && d_dot < 0.0);
    assert_double_equal(n / n_dot, d / d_dot, 1e-9);

    /* The same holds for other rho_bar: denser traffic ahead, slower u. */
    double u_dense = controller_speed(&p, &f, 60.0);
    assert_true(u_dense < u);
    n = 60.0 * d;
    n_dot = (p.v_kmh - u_dense) * s - (p.v_kmh - lambda) * rho_d;
    d_dot = lambda - u_dense;
    assert_double_equal(n / n_dot, d / d_dot, 1e-9);
}

static void mean_density(void **state)
{
    (void)state;
    struct params p;
    setup_params_control(&p);
    const double rho[] = {10.0, 20.0, 30.0, 40.0, 50.0};
    assert_double_equal(controller_mean_density(&p, rho, 1, 3), 30.0, 1e-12);
    assert_double_equal(controller_mean_density(&p, rho, 4, 4), 50.0, 1e-12);
    assert_double_equal(controller_mean_density(&p, rho, 0, 4), 30.0, 1e-12);
    /* as printed: the sum of i_h - i_y + 1 cells over i_h - i_y */
    p.rho_bar_as_printed = 1;
    assert_double_equal(controller_mean_density(&p, rho, 1, 3), 90.0 / 2.0, 1e-12);
    assert_double_equal(controller_mean_density(&p, rho, 0, 4), 150.0 / 4.0, 1e-12);
    assert_double_equal(controller_mean_density(&p, rho, 4, 4), 50.0, 1e-12); /* one cell: no 0/0 */
}

/* controller_compute without memory, at t = 0. */
static int compute(const struct params *p, const struct plant_cav *cavs, int n, const double *rho,
                   const struct tracker *tr, double *u, int *focus)
{
    struct controller_input in = {cavs, n, rho, NULL, tr, 0.0, NULL};
    return controller_compute(p, &in, u, focus);
}

/*
 * CAVs, downstream first:
 *   0 actuator, cell 35: downstream of the wave head (cell 30) -> no wave ahead
 *   1 probe,    cell 25
 *   2 actuator, cell 20: A, the first actuator upstream of the wave
 *   3 inactive, cell 17
 *   4 actuator, cell 14 (case 1) or 5 (case 2): B, the next one upstream
 */
enum { N_CAVS = 5 };

/*
 * Case 1.  rho_hat = 30 except 80 in cells 14..19 and 45 in 20..30.
 * A (cell 20) focuses on the wave: rho_bar = mean(20..30) = 45, so
 * u_A = 350/9 (as above), within [u_min, V]: A is a moving bottleneck and
 * its queue, with rho_b(u_A) and head speed u_A at its own cell 20, is the
 * nearest "wave" ahead of B (cell 20 < 30): B focuses on it, id -2 - 2 = -4.
 *   rho_b(u_A) = (W P - (V - u_A) s) / (u_A + W)
 *              = (6000 - (550/9) 15) / (800/9) = (54000 - 8250) / 800 = 57.1875
 *   rho_bar_B = mean(14..20) = (6 * 80 + 45) / 7 = 75
 *   u_B = [100 (57.1875 - 15) + (350/9)(75 - 57.1875)] / (75 - 15) = 81.857...
 */
static void downstream_controls_upstream_follows_its_queue(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    one_wave(&p, &tr);
    double rho[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int i = 14; i <= 19; i++)
        rho[i] = 80.0;
    for (int i = 20; i <= 30; i++)
        rho[i] = 45.0;
    struct plant_cav cavs[N_CAVS] = {
        cav_in(0, 35, CAV_ACTUATOR), cav_in(1, 25, CAV_PROBE),    cav_in(2, 20, CAV_ACTUATOR),
        cav_in(3, 17, CAV_INACTIVE), cav_in(4, 14, CAV_ACTUATOR),
    };
    double u[N_CAVS];
    int focus[N_CAVS];
    int controlled = compute(&p, cavs, N_CAVS, rho, &tr, u, focus);

    double u_a = 350.0 / 9.0;
    double rho_b = 45750.0 / 800.0;
    assert_double_equal(params_rho_bottleneck(&p, u_a), rho_b, 1e-12);
    double u_b = (100.0 * (rho_b - 15.0) + u_a * (75.0 - rho_b)) / (75.0 - 15.0);

    assert_int_equal(controlled, 2);
    assert_double_equal(u[0], p.v_kmh, 0.0); /* no wave ahead */
    assert_int_equal(focus[0], -1);
    assert_double_equal(u[1], p.v_kmh, 0.0); /* probe */
    assert_int_equal(focus[1], -1);
    assert_double_equal(u[2], u_a, 1e-9);
    assert_int_equal(focus[2], 7);
    assert_double_equal(u[3], p.v_kmh, 0.0); /* inactive */
    assert_int_equal(focus[3], -1);
    assert_double_equal(u[4], u_b, 1e-9);
    assert_double_equal(u[4], um(&p, rho_b, u_a, 75.0), 1e-9);
    assert_true(u[4] >= p.u_min_kmh && u[4] <= p.v_kmh);
    assert_int_equal(focus[4], -2 - 2);

    /* Without the focus output the speeds are the same. */
    double u2[N_CAVS];
    assert_int_equal(compute(&p, cavs, N_CAVS, rho, &tr, u2, NULL), 2);
    for (int k = 0; k < N_CAVS; k++)
        assert_double_equal(u2[k], u[k], 0.0);
}

/*
 * Case 2.  rho_hat = 30 except 100 in cells 25..30 (dense between A and the
 * head).  A (cell 20): rho_bar = (5 * 30 + 6 * 100) / 11 = 750/11, and
 *   u = [1625 - (100/3)(750/11 - 31.25)] / (750/11 - 15)
 * is below u_min (numerator 1625 - 1231.06 = 393.9, denominator 53.2:
 * about 7.4 km/h), so A drives at exactly u_min and B, the next actuator
 * upstream, takes over the same tracked wave (id 7), not A's queue.
 * B (cell 5): rho_bar = mean(5..30) = (20 * 30 + 6 * 100) / 26 = 600/13,
 *   u_B = [1625 - (100/3)(600/13 - 31.25)] / (600/13 - 15) = 36.2 km/h,
 * within [u_min, V].
 */
static void saturated_actuator_hands_wave_upstream(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    one_wave(&p, &tr);
    double rho[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int i = 25; i <= 30; i++)
        rho[i] = 100.0;
    struct plant_cav cavs[N_CAVS] = {
        cav_in(0, 35, CAV_ACTUATOR), cav_in(1, 25, CAV_PROBE),   cav_in(2, 20, CAV_ACTUATOR),
        cav_in(3, 17, CAV_INACTIVE), cav_in(4, 5, CAV_ACTUATOR),
    };
    double u[N_CAVS];
    int focus[N_CAVS];
    int controlled = compute(&p, cavs, N_CAVS, rho, &tr, u, focus);

    double rho_d = params_rho_discharge(&p, 110.0), lambda = params_lambda_d(&p);
    assert_true(um(&p, rho_d, lambda, 750.0 / 11.0) < p.u_min_kmh);
    double u_b = um(&p, rho_d, lambda, 600.0 / 13.0);
    assert_double_equal(
        u_b, (1625.0 - 100.0 / 3.0 * (600.0 / 13.0 - 31.25)) / (600.0 / 13.0 - 15.0), 1e-12);
    assert_true(u_b >= p.u_min_kmh && u_b <= p.v_kmh);

    assert_int_equal(controlled, 2);
    assert_double_equal(u[0], p.v_kmh, 0.0);
    assert_int_equal(focus[0], -1);
    assert_double_equal(u[1], p.v_kmh, 0.0);
    assert_int_equal(focus[1], -1);
    assert_double_equal(u[2], p.u_min_kmh, 0.0); /* exactly u_min */
    assert_int_equal(focus[2], 7);
    assert_double_equal(u[3], p.v_kmh, 0.0);
    assert_int_equal(focus[3], -1);
    assert_double_equal(u[4], u_b, 1e-9);
    assert_int_equal(focus[4], 7); /* the same tracked wave */
}

/* No waves at all: every CAV, actuators included, gets V and no focus. */
static void no_wave_everyone_at_v(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    tracker_init(&tr);
    double rho[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 100.0;
    struct plant_cav cavs[3] = {
        cav_in(0, 40, CAV_ACTUATOR),
        cav_in(1, 30, CAV_PROBE),
        cav_in(2, 10, CAV_ACTUATOR),
    };
    double u[3];
    int focus[3];
    assert_int_equal(compute(&p, cavs, 3, rho, &tr, u, focus), 0);
    for (int k = 0; k < 3; k++) {
        assert_double_equal(u[k], p.v_kmh, 0.0);
        assert_int_equal(focus[k], -1);
    }
}

/*
 * The generalised law reduces to eq. (um): a measured table sampled from
 * the CTM's own q_pass(u) = (V - u)(sigma - sigma_b) at 10, 30, 60 and
 * 100 km/h is linear between its points, so F(u) of controller.c is the
 * paper's F and the root is eq. (um) itself, for every rho_bar where the
 * closed form lies in [u_min, V].  Below u_min both say "cannot"; where
 * the closed form exceeds V the table gives V.
 */
static void table_law_reduces_to_um(void **state)
{
    (void)state;
    struct params p, q;
    setup_params_control(&p);
    q = p;
    const double us[] = {10.0, 30.0, 60.0, 100.0};
    q.n_pass = q.n_pass_flows = 4;
    for (int k = 0; k < 4; k++) {
        q.pass_u_kmh[k] = us[k];
        q.pass_vehh[k] = (q.v_kmh - us[k]) * (q.sigma - q.sigma_b);
    }
    struct diag d;
    assert_int_equal(params_check(&q, &d), CAV_OK);
    struct control_focus f = {3.0, 30, params_rho_discharge(&p, 110.0), params_lambda_d(&p)};
    for (double rho_bar = 16.0; rho_bar <= 120.0; rho_bar += 0.5) {
        double closed = controller_speed(&p, &f, rho_bar);
        double table = controller_speed(&q, &f, rho_bar);
        if (closed >= p.u_min_kmh && closed <= p.v_kmh)
            assert_double_equal(table, closed, 1e-9);
        else if (closed > p.v_kmh)
            assert_double_equal(table, p.v_kmh, 0.0);
        else
            assert_true(!(table >= p.u_min_kmh));
    }
    /* the table in use: params_pass_flow interpolates, flat beyond its ends */
    assert_double_equal(params_pass_flow(&q, 20.0), 0.5 * (1350.0 + 1050.0), 1e-12);
    assert_double_equal(params_pass_flow(&q, 5.0), 1350.0, 0.0);
}

/*
 * A table that is not the CTM's: SUMO's left lane, 1245 / 989 / 712 / 201 /
 * 0 veh/h at 10 / 20 / 30 / 50 / 70 km/h.  With rho_d = 29.4 (SUMO's
 * standing jam), lambda_d = -33.3 and rho_bar = 48 the root is where
 * F(u) = q_pass(u) + 48 (u + 33.3) - (100 + 33.3) 29.4 = 0:
 * F(30) = 712 + 3038.4 - 3919.02 < 0 < F(50) = 201 + 3998.4 - 3919.02, so
 * on the 30..50 segment, q = 712 - 25.55 (u - 30):
 *   712 + 766.5 - 25.55 u + 48 u + 1598.4 = 3919.02 -> u = 37.51 km/h.
 * The actuator held at it arrives exactly as the vehicles are gone.
 */
static void table_law_by_hand(void **state)
{
    (void)state;
    struct params q;
    setup_params_control(&q);
    const double us[] = {10.0, 20.0, 30.0, 50.0, 70.0}, qs[] = {1245.0, 989.0, 712.0, 201.0, 0.0};
    q.n_pass = q.n_pass_flows = 5;
    for (int k = 0; k < 5; k++)
        q.pass_u_kmh[k] = us[k], q.pass_vehh[k] = qs[k];
    q.u_min_kmh = 10.0;
    struct diag d;
    assert_int_equal(params_check(&q, &d), CAV_OK);
    const double lambda = -33.3, rho_d = 29.4, rho_bar = 48.0;
    struct control_focus f = {3.0, 30, rho_d, lambda};
    double slope = (201.0 - 712.0) / 20.0;
    double want =
        ((100.0 - lambda) * rho_d - 712.0 + 30.0 * slope + rho_bar * lambda) / (slope + rho_bar);
    double u = controller_speed(&q, &f, rho_bar);
    assert_double_equal(u, want, 1e-9);
    assert_true(u > 30.0 && u < 50.0);
    /* kinematic check, as for eq. (um): n / n' = d / d' with n = rho_bar d */
    double n_dot = params_pass_flow(&q, u) - (100.0 - lambda) * rho_d, d_dot = lambda - u;
    assert_double_equal(rho_bar * d_dot, n_dot, 1e-9);
    /* a dense stretch: no speed down to u_min = 10 makes it */
    assert_true(!(controller_speed(&q, &f, 118.0) >= q.u_min_kmh));
}

/*
 * Guards on case 2 above (A at cell 20 cannot dissolve the wave, tail at
 * cell 26; B at cell 5 can):
 *   - release_at_tail: A at cell 25 (tail - 1) is not commanded, B takes
 *     the wave; A at cell 20 still is (u_min, it holds traffic back);
 *   - guard_entry_km = 0.6: B (cell 5, 0.55 km) is not commanded, though
 *     its focus is reported.
 */
static void guards_tail_and_entry(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    one_wave(&p, &tr);
    double rho[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int i = 25; i <= 30; i++)
        rho[i] = 100.0;
    struct plant_cav cavs[2] = {cav_in(2, 20, CAV_ACTUATOR), cav_in(4, 5, CAV_ACTUATOR)};
    double u[2];
    int focus[2];
    p.release_at_tail = 1;
    assert_int_equal(compute(&p, cavs, 2, rho, &tr, u, focus), 2);
    assert_double_equal(u[0], p.u_min_kmh, 0.0);
    cavs[0] = cav_in(2, 25, CAV_ACTUATOR);
    assert_int_equal(compute(&p, cavs, 2, rho, &tr, u, focus), 1);
    assert_double_equal(u[0], p.v_kmh, 0.0);
    assert_int_equal(focus[0], 7);
    assert_true(u[1] >= p.u_min_kmh && u[1] < p.v_kmh);
    assert_int_equal(focus[1], 7);

    p.guard_entry_km = 0.6;
    assert_int_equal(compute(&p, cavs, 2, rho, &tr, u, focus), 0);
    assert_double_equal(u[1], p.v_kmh, 0.0);
    assert_int_equal(focus[1], 7);
}

/*
 * The memory guards, stepped by hand with T = 3.6 s, on case 2 (A at cell
 * 20 saturates at u_min for the wave with head cell 30):
 *   - release_timeout_s = 36: commanded from t = 0, A is released at the
 *     step of t = 39.6 (the 12th, index 11) and stays released from that
 *     wave; it is commanded again once its focus is another wave;
 *   - release_free_steps = 3: A measures cells 19..21 at 30 (free) and
 *     nothing else ahead is measured, so after its 3rd step it is
 *     released; with cell 27 measured at 100 it never is.
 */
static void guards_timeout_and_free_road(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    setup_params_control(&p);
    one_wave(&p, &tr);
    double rho[N_CELLS];
    bool measured[N_CELLS];
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0, measured[i] = false;
    for (int i = 25; i <= 30; i++)
        rho[i] = 100.0;
    struct plant_cav cavs[1] = {cav_in(2, 20, CAV_ACTUATOR)};
    struct controller_memory mem[3];
    double u[1];
    int focus[1];

    p.release_timeout_s = 36.0;
    controller_memory_init(mem, 3);
    int released_at = -1;
    for (int step = 0; step < 20; step++) {
        struct controller_input in = {cavs, 1, rho, measured, &tr, step * 3.6, mem};
        controller_compute(&p, &in, u, focus);
        if (!(u[0] < p.v_kmh) && released_at < 0)
            released_at = step;
        if (released_at >= 0)
            assert_double_equal(u[0], p.v_kmh, 0.0);
        controller_remember(&p, &in, u, focus, mem);
    }
    assert_int_equal(released_at, 11); /* commanded at t = 0 .. 36, free from 39.6 */
    assert_int_equal(mem[2].released_from, 7);
    tr.w[0].id = 8; /* another wave: commanded again */
    struct controller_input in = {cavs, 1, rho, measured, &tr, 80.0, mem};
    controller_compute(&p, &in, u, focus);
    assert_true(u[0] < p.v_kmh);

    p.release_timeout_s = 0.0;
    p.release_free_steps = 3;
    tr.w[0].id = 7;
    controller_memory_init(mem, 3);
    for (int i = 19; i <= 21; i++)
        measured[i] = true;
    released_at = -1;
    for (int step = 0; step < 10; step++) {
        struct controller_input in2 = {cavs, 1, rho, measured, &tr, step * 3.6, mem};
        controller_compute(&p, &in2, u, focus);
        if (!(u[0] < p.v_kmh) && released_at < 0)
            released_at = step;
        controller_remember(&p, &in2, u, focus, mem);
    }
    assert_int_equal(released_at, 3);
    /* congestion measured ahead: never released */
    controller_memory_init(mem, 3);
    measured[27] = true;
    for (int step = 0; step < 10; step++) {
        struct controller_input in3 = {cavs, 1, rho, measured, &tr, step * 3.6, mem};
        controller_compute(&p, &in3, u, focus);
        assert_true(u[0] < p.v_kmh);
        controller_remember(&p, &in3, u, focus, mem);
    }
}

/* Commanded at 30 km/h: moving at 30 (or 29.5, SUMO's noise) it holds
 * traffic back; held to 20 by a jam ahead it does not; at V it is not
 * commanded at all. */
static void bottleneck_rule(void **state)
{
    (void)state;
    struct params p;
    setup_params_control(&p);
    assert_true(controller_acts_as_bottleneck(&p, 30.0, 30.0));
    assert_true(controller_acts_as_bottleneck(&p, 30.0, 29.5));
    assert_false(controller_acts_as_bottleneck(&p, 30.0, 20.0));
    assert_false(controller_acts_as_bottleneck(&p, p.v_kmh, p.v_kmh));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(speed_law_by_hand),
        cmocka_unit_test(mean_density),
        cmocka_unit_test(downstream_controls_upstream_follows_its_queue),
        cmocka_unit_test(saturated_actuator_hands_wave_upstream),
        cmocka_unit_test(no_wave_everyone_at_v),
        cmocka_unit_test(table_law_reduces_to_um),
        cmocka_unit_test(table_law_by_hand),
        cmocka_unit_test(guards_tail_and_entry),
        cmocka_unit_test(guards_timeout_and_free_road),
        cmocka_unit_test(bottleneck_rule),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
