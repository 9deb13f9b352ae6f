/*
 * test_sumo_binning.c - the SUMO plant's cells, checked directly: a road
 * with one vehicle on it, an actuator placed at 1.23 km (no initial
 * density, no inflow; the plant puts it in cell 12), read at each step over
 * both backends.  The one
 * vehicle must be counted in the cell floor(y / L) that holds the position
 * y the plant reports for it, as 1 / L = 10 veh/km, every other cell
 * empty (0 veh/km, speed NaN), and the cell's speed must be its own.  A
 * position within 1 mm of a cell edge is skipped (x / L and y / L may round
 * apart there).  (test_sumo_plant's conservation, wave and bottleneck
 * checks hold with the cells shifted by one; this one does not.)
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>

#include "plant/plant_sumo.h"

static char net_path[400];

static void one_vehicle(enum sumo_backend b)
{
    struct params p;
    params_default(&p);
    p.duration_h = 0.02; /* 20 steps, 72 s: about 2 km at V */
    p.wave_start_max_h = 0.01;
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct test_draw t;
    const double y0 = 1.23;
    make_draw(&t, &p, 5, 0.0, 0.0, NULL, &y0, 1);
    struct sumo_options o;
    sumo_options_default(&o);
    o.backend = b;
    snprintf(o.net_path, sizeof o.net_path, "%s", net_path);
    struct plant_factory pf;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, &p, &t.dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    int checked = 0;
    for (int k = 0; k <= p.n_steps; k++) {
        struct plant_view v;
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        assert_int_equal(v.n_cavs, 1);
        double y = v.cavs[0].y_km;
        double x = y / p.cell_km;
        int cell = (int)floor(x);
        if (k == 0) /* placed in the cell of its draw position (at its middle, 1.25) */
            assert_int_equal(cell, 12);
        if (fabs(x - floor(x + 0.5)) > 1e-5) {
            for (int i = 0; i < v.n_cells; i++) {
                if (i == cell) {
                    assert_near(v.rho[i], 1.0 / p.cell_km, 1e-9);
                    assert_near(v.speed[i], v.cavs[0].v_kmh, 1e-9);
                } else {
                    assert_double_equal(v.rho[i], 0.0, 0.0);
                    assert_true(isnan(v.speed[i]));
                }
            }
            checked++;
        }
        if (k < p.n_steps)
            assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    }
    assert_true(checked >= p.n_steps - 2);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

static void one_vehicle_libsumo(void **state)
{
    (void)state;
    one_vehicle(SUMO_BACKEND_LIBSUMO);
}

static void one_vehicle_traci(void **state)
{
    (void)state;
    one_vehicle(SUMO_BACKEND_TRACI);
}

int main(void)
{
    const char *b = getenv("BUILD");
    snprintf(net_path, sizeof net_path, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
    if (access(net_path, R_OK) != 0) {
        fprintf(stderr, "test_sumo_binning: %s missing (make builds it)\n", net_path);
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_vehicle_libsumo),
        cmocka_unit_test(one_vehicle_traci),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
