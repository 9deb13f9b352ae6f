/*
 * test_sumo_draw.c - what the SUMO plant takes from a run's draw, checked
 * without SUMO (draw.h: draw_initial_places, draw_human_arrivals) on
 * hand-made draws whose answers are worked out by hand below:
 *   - the vehicles of t = 0: round(rho0 L) per cell with the rounding
 *     carried on, at the slots' centres, the initial CAVs in the slots
 *     nearest them, one slot each, a cell with only a CAV given one slot;
 *   - the humans' arrivals: none when V/G takes the whole demand; twice the
 *     rate puts every arrival at exactly half its time (the arrivals are
 *     where the cumulative intensity reaches the same sums of exponentials);
 *     a block without demand delays every later arrival by the block's
 *     length and holds none; the count over a long run is the demand's
 *     (4 standard errors).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "core/draw.h"

/* A draw of n_cells cells of 0.1 km with densities rho0 and the CAVs cav. */
static void hand_draw(struct draw *dr, struct params *p, double *rho0, int n_cells,
                      struct draw_cav *cav, int n_cavs)
{
    params_default(p);
    p->n_cells = n_cells;
    p->cell_km = 0.1;
    memset(dr, 0, sizeof *dr);
    dr->n_cells = n_cells;
    dr->rho0 = rho0;
    dr->cav = cav;
    dr->n_cavs = n_cavs;
}

static void initial_places_by_hand(void **state)
{
    (void)state;
    /* cell 0: 25 veh/km x 0.1 km = 2.5 -> 3 slots (carry -0.5); cell 1:
     * 1.5 - 0.5 = 1.0 -> 1 slot (2 without the carry), taken by CAV 0 at
     * 142 m (frac 0.42 of 1 slot -> slot 0, at the centre, 150 m); cell 2:
     * 0.4 -> 0, but it holds CAV 1: one slot, 250 m (carry 0.4); cell 3:
     * 0 + 0.4 -> 0.  CAV 2 arrives later: not placed. */
    double rho0[4] = {25.0, 15.0, 4.0, 0.0};
    struct draw_cav cav[3] = {
        {-1.0, 0.142, CAV_PROBE}, {-1.0, 0.25, CAV_ACTUATOR}, {10.0, 0.0, CAV_INACTIVE}};
    struct draw dr;
    struct params p;
    hand_draw(&dr, &p, rho0, 4, cav, 3);
    struct draw_place *pl;
    int n, n_h;
    assert_int_equal(draw_initial_places(&dr, &p, &pl, &n, &n_h), CAV_OK);
    const double x[] = {100.0 / 6, 50.0, 500.0 / 6, 150.0, 250.0};
    const int who[] = {-1, -1, -1, 0, 1};
    assert_int_equal(n, 5);
    assert_int_equal(n_h, 3);
    for (int k = 0; k < n; k++) {
        assert_true(fabs(pl[k].x_m - x[k]) < 1e-9);
        assert_int_equal(pl[k].cav, who[k]);
    }
    free(pl);
}

static void two_cavs_a_metre_apart_take_two_slots(void **state)
{
    (void)state;
    /* one cell of 30 veh/km: 3 slots at 16.7, 50, 83.3 m; the CAVs at 50 and
     * 51 m both fall in slot 1 (frac 0.5, 0.51): the second takes slot 2.
     * Listed downstream first, as the draw lists them. */
    double rho0[1] = {30.0};
    struct draw_cav cav[2] = {{-1.0, 0.051, CAV_PROBE}, {-1.0, 0.050, CAV_PROBE}};
    struct draw dr;
    struct params p;
    hand_draw(&dr, &p, rho0, 1, cav, 2);
    struct draw_place *pl;
    int n, n_h;
    assert_int_equal(draw_initial_places(&dr, &p, &pl, &n, &n_h), CAV_OK);
    assert_int_equal(n, 3);
    assert_int_equal(n_h, 1);
    assert_int_equal(pl[0].cav, -1);
    assert_int_equal(pl[1].cav, 1); /* at 50 m */
    assert_int_equal(pl[2].cav, 0); /* at 51 m */
    assert_true(fabs(pl[2].x_m - 250.0 / 3) < 1e-9);
    free(pl);
}

/* Humans of a draw with blocks of block_s and the given demands. */
static int humans(const double *inflow, int n_blocks, double block_s, double gap_km,
                  double duration_h, double **t)
{
    struct params p;
    params_default(&p);
    p.duration_h = duration_h;
    p.gap_km = gap_km;
    struct draw dr;
    memset(&dr, 0, sizeof dr);
    dr.seed = 1234;
    dr.inflow_vehh = (double *)inflow;
    dr.n_blocks = n_blocks;
    dr.block_s = block_s;
    int n = -1;
    assert_int_equal(draw_human_arrivals(&dr, &p, t, &n), CAV_OK);
    return n;
}

static void no_humans_when_the_cavs_take_the_demand(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    /* V / G = v_kmh / 0.05 km >= 1500 veh/h for any V >= 75 km/h */
    assert_true(p.v_kmh / 0.05 >= 1500.0);
    const double q[1] = {1500.0};
    double *t;
    assert_int_equal(humans(q, 1, 3600.0, 0.05, 1.0, &t), 0);
    free(t);
}

static void twice_the_rate_half_the_times(void **state)
{
    (void)state;
    const double q1[1] = {1000.0}, q2[1] = {2000.0};
    double *t1, *t2;
    int n1 = humans(q1, 1, 3600.0, 0.0, 1.0, &t1); /* gap 0: no CAV share */
    int n2 = humans(q2, 1, 3600.0, 0.0, 1.0, &t2);
    assert_true(n1 > 900 && n1 < 1100);
    assert_true(n2 >= n1);
    for (int k = 0; k < n1; k++)
        assert_true(t2[k] == 0.5 * t1[k]); /* exact: halving commutes with rounding */
    for (int k = 1; k < n2; k++)
        assert_true(t2[k] > t2[k - 1] && t2[k] < 3600.0);
    free(t1);
    free(t2);
}

static void a_block_without_demand_delays_the_rest(void **state)
{
    (void)state;
    const double flat[3] = {1800.0, 1800.0, 1800.0}, gap[4] = {1800.0, 0.0, 1800.0, 1800.0};
    double *a, *b;
    int na = humans(flat, 3, 600.0, 0.0, 0.5, &a); /* [0, 1800) s */
    int nb = humans(gap, 4, 600.0, 0.0, 2400.0 / 3600.0, &b);
    assert_true(na > 0);
    assert_int_equal(nb, na); /* the same sums of exponentials, 600 s later */
    int k = 0;
    for (; k < na && a[k] < 600.0; k++)
        assert_true(b[k] == a[k]); /* the first block is the same computation */
    assert_true(k > 0 && k < na);
    for (; k < na; k++) {
        assert_true(b[k] >= 1200.0);
        assert_true(fabs(b[k] - (a[k] + 600.0)) < 1e-6);
    }
    free(a);
    free(b);
}

static void the_count_is_the_demand(void **state)
{
    (void)state;
    /* 2400 veh/h less V/G (G = 2 km) for 20 h */
    struct params p;
    params_default(&p);
    double rate = 2400.0 - p.v_kmh / 2.0, mean = rate * 20.0;
    const double q[1] = {2400.0};
    double *t;
    int n = humans(q, 1, 20 * 3600.0, 2.0, 20.0, &t);
    assert_true(fabs(n - mean) < 4.0 * sqrt(mean));
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(initial_places_by_hand),
        cmocka_unit_test(two_cavs_a_metre_apart_take_two_slots),
        cmocka_unit_test(no_humans_when_the_cavs_take_the_demand),
        cmocka_unit_test(twice_the_rate_half_the_times),
        cmocka_unit_test(a_block_without_demand_delays_the_rest),
        cmocka_unit_test(the_count_is_the_demand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
