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

#include <math.h>
#include <string.h>

#include "controller.h"
#include "params.h"
#include "plant.h"
#include "tracker.h"

#define N_CELLS 50

#define assert_double_equal(a, b, eps)                                                             \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (eps)))                                                             \
            fail_msg("%s = %.17g != %.17g", #a, a_, b_);                                           \
    } while (0)

static void setup_params(struct params *p)
{
    struct diag d;
    params_default(p);
    p->sigma = 40.0;
    p->sigma_b = 25.0;
    p->v_kmh = 100.0;
    p->u_min_kmh = 30.0;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(p->n_cells, N_CELLS);
}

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
    setup_params(&p);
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
    setup_params(&p);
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

static struct plant_cav cav_in(int id, int cell, enum cav_type type)
{
    struct plant_cav c = {id, type, (cell + 0.5) * 0.1, 100.0};
    return c;
}

/* One tracked wave, id 7, head at 3.05 km (cell 30), rho_c = 110. */
static void one_wave(const struct params *p, struct tracker *tr)
{
    tracker_init(tr);
    tr->n = 1;
    tr->next_id = 8;
    struct tracked_wave *w = &tr->w[0];
    w->id = 7;
    w->tail_cell = 26;
    w->head_cell = 30;
    w->z_km = 3.05;
    w->rho_c = 110.0;
    w->rho_d = params_rho_discharge(p, 110.0);
    w->lambda_kmh = params_lambda_d(p);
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
    setup_params(&p);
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
    int controlled = controller_compute(&p, cavs, N_CAVS, rho, &tr, u, focus);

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
    assert_int_equal(controller_compute(&p, cavs, N_CAVS, rho, &tr, u2, NULL), 2);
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
    setup_params(&p);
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
    int controlled = controller_compute(&p, cavs, N_CAVS, rho, &tr, u, focus);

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
    setup_params(&p);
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
    assert_int_equal(controller_compute(&p, cavs, 3, rho, &tr, u, focus), 0);
    for (int k = 0; k < 3; k++) {
        assert_double_equal(u[k], p.v_kmh, 0.0);
        assert_int_equal(focus[k], -1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(speed_law_by_hand),
        cmocka_unit_test(mean_density),
        cmocka_unit_test(downstream_controls_upstream_follows_its_queue),
        cmocka_unit_test(saturated_actuator_hands_wave_upstream),
        cmocka_unit_test(no_wave_everyone_at_v),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
