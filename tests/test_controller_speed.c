/*
 * test_controller_speed.c - the speed the paper's controller commands
 * (controller_compute, eq. um, Sec. III), worked out by hand for one
 * actuator in cell 20 behind the fixtures' wave (head cell 30, rho_c =
 * 110), on a uniform estimate rho_bar:
 *
 *   rho_d = (W / V)(P - (1 - alpha) sigma - alpha rho_c) = 0.5 (120 - 30 -
 *   27.5) = 31.25, lambda_d = -100 x 30 / 90 = -33.33 km/h, and the
 *   passed density sigma - sigma_b = 19:
 *   u = (V (rho_d - 19) + lambda_d (rho_bar - rho_d)) / (rho_bar - 19)
 *     = (1225 - 33.33 (rho_bar - 31.25)) / (rho_bar - 19).
 *
 *   rho_bar = 40: (1225 - 291.67) / 21 = 44.44 km/h, commanded;
 *   rho_bar = 60: (1225 - 958.33) / 41 = 6.50, below u_min = 30: u_min;
 *   rho_bar = 25: (1225 + 208.33) / 6 = 238.9, above V: V (not commanded).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include "control/controller.h"
#include "controller_fixtures.h"

static double commanded(double rho_bar, int *controlled)
{
    struct params p;
    struct diag d;
    params_default(&p);
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct tracker tr;
    one_wave(&p, &tr);
    assert_near(tr.w[0].rho_d, 31.25, 1e-12);
    assert_near(tr.w[0].lambda_kmh, -100.0 / 3.0, 1e-12);
    double rho[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = rho_bar;
    struct plant_cav cav = cav_in(0, 20, CAV_ACTUATOR);
    struct controller_input in = {&cav, 1, rho, NULL, &tr, 0.0, NULL};
    double u;
    int focus;
    *controlled = controller_compute(&p, &in, &u, &focus);
    assert_int_equal(focus, 7);
    return u;
}

static void speed_law_by_hand(void **state)
{
    (void)state;
    int n;
    assert_near(commanded(40.0, &n), (1225.0 - 100.0 / 3.0 * 8.75) / 21.0, 1e-9);
    assert_near(commanded(40.0, &n), 44.444444, 1e-6);
    assert_int_equal(n, 1);
    assert_double_equal(commanded(60.0, &n), 30.0, 0.0);
    assert_int_equal(n, 1);
    assert_double_equal(commanded(25.0, &n), 100.0, 0.0);
    assert_int_equal(n, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(speed_law_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
