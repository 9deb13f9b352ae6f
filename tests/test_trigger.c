/*
 * test_trigger.c - the sensing sets of the five cases (trigger.c) on a
 * hand-built road, with every expected flag worked out by hand.
 *
 * The road is params_default(): 50 cells of L = 0.1 km and delta = 0.5 km,
 * so the adaptive reach is floor(delta / L) = floor(0.5 / 0.1) = 5 cells.
 * rho_hat is 30 veh/km (below sigma = 40) everywhere except cells 20, 21
 * and 22, which hold 100 veh/km (congested).  CAVs sit in the middle of
 * their cells, (i + 0.5) L, so that no position is on a cell boundary.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixtures.h"

#include <stdbool.h>
#include <string.h>

#include "core/params.h"
#include "plant/plant.h"
#include "estimation/trigger.h"

#define N_CELLS 50

/* rho_hat: 30 everywhere, 100 in cells 20..22. */
static void setup_rho(double *rho)
{
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int i = 20; i <= 22; i++)
        rho[i] = 100.0;
}

static struct plant_cav cav_in(int id, int cell, enum cav_type type)
{
    struct plant_cav c = {id, type, (cell + 0.5) * 0.1, 100.0, INFINITY, NAN}; /* no local view */
    return c;
}

/*
 * Seven inactive CAVs, one in each of the cells 23, 22, 20, 19, 15, 14, 13
 * (downstream first, as a plant lists them), and a probe and an actuator
 * upstream of all congestion (cells 5 and 3), so that the base set is not
 * empty and does not overlap the adaptive decisions.
 */
enum { N_CAVS = 9 };
static const int cav_cell[N_CAVS] = {23, 22, 20, 19, 15, 14, 13, 5, 3};
static const enum cav_type cav_kind[N_CAVS] = {
    CAV_INACTIVE, CAV_INACTIVE, CAV_INACTIVE, CAV_INACTIVE, CAV_INACTIVE,
    CAV_INACTIVE, CAV_INACTIVE, CAV_PROBE,    CAV_ACTUATOR,
};

static void setup_cavs(struct plant_cav *cavs)
{
    for (int k = 0; k < N_CAVS; k++)
        cavs[k] = cav_in(k, cav_cell[k], cav_kind[k]);
}

static void base_sets_per_case(void **state)
{
    (void)state;
    struct plant_cav cavs[N_CAVS];
    bool sensing[N_CAVS];
    setup_cavs(cavs);

    /* none: nobody senses */
    memset(sensing, 1, sizeof sensing);
    trigger_base(CASE_NONE, cavs, N_CAVS, sensing);
    for (int k = 0; k < N_CAVS; k++)
        assert_false(sensing[k]);

    /* predefined, adaptive and full (the road is measured by other means;
     * the connected CAVs still report): exactly the probes and actuators */
    enum control_case y0_cases[] = {CASE_PREDEFINED, CASE_ADAPTIVE, CASE_FULL};
    for (size_t c = 0; c < sizeof y0_cases / sizeof y0_cases[0]; c++) {
        memset(sensing, 1, sizeof sensing);
        trigger_base(y0_cases[c], cavs, N_CAVS, sensing);
        for (int k = 0; k < N_CAVS; k++)
            assert_int_equal(sensing[k], cav_kind[k] != CAV_INACTIVE);
    }

    /* all: every CAV */
    enum control_case all_cases[] = {CASE_ALL};
    for (size_t c = 0; c < sizeof all_cases / sizeof all_cases[0]; c++) {
        memset(sensing, 0, sizeof sensing);
        trigger_base(all_cases[c], cavs, N_CAVS, sensing);
        for (int k = 0; k < N_CAVS; k++)
            assert_true(sensing[k]);
    }
}

/*
 * A CAV in cell i is triggered when some congested cell j (here 20, 21,
 * 22) has j - i in [0, 5], i.e. i in [j - 5, j] for some j, i.e.
 * i in [20 - 5, 22] = [15, 22].  So the CAVs in cells 15, 19, 20 and 22
 * switch on; 13 and 14 are too far upstream (the nearest congested cell,
 * 20, is 7 and 6 cells ahead, more than 5); 23 is downstream of all
 * congestion (j - i < 0 for every j).  The probe and the actuator already
 * sense and are not counted.  That makes 4.
 */
static void adaptive_switches_on_the_right_cavs(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    struct plant_cav cavs[N_CAVS];
    bool sensing[N_CAVS];
    setup_params(&p);
    setup_rho(rho);
    setup_cavs(cavs);

    trigger_base(CASE_ADAPTIVE, cavs, N_CAVS, sensing);
    int added = trigger_adaptive(&p, cavs, N_CAVS, rho, sensing);
    assert_int_equal(added, 4);
    /*                          23     22    20    19    15    14     13     5     3 */
    const bool expect[N_CAVS] = {false, true, true, true, true, false, false, true, true};
    for (int k = 0; k < N_CAVS; k++)
        assert_int_equal(sensing[k], expect[k]);

    /* A second call finds nothing new to switch on. */
    assert_int_equal(trigger_adaptive(&p, cavs, N_CAVS, rho, sensing), 0);
}

/* With no estimated congestion, no CAV is triggered; a cell exactly at
 * sigma is not congested (rho_hat > sigma is strict). */
static void adaptive_needs_density_above_sigma(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    struct plant_cav cavs[N_CAVS];
    bool sensing[N_CAVS];
    setup_params(&p);
    setup_cavs(cavs);
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = p.sigma;
    trigger_base(CASE_ADAPTIVE, cavs, N_CAVS, sensing);
    assert_int_equal(trigger_adaptive(&p, cavs, N_CAVS, rho, sensing), 0);
    for (int k = 0; k < N_CAVS; k++)
        assert_int_equal(sensing[k], cav_kind[k] != CAV_INACTIVE);
}

/* delta = 0 leaves a reach of 0 cells: only CAVs inside a congested cell
 * (20 and 22) switch on. */
static void adaptive_zero_reach(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    struct plant_cav cavs[N_CAVS];
    bool sensing[N_CAVS];
    setup_params(&p);
    p.delta_km = 0.0;
    setup_rho(rho);
    setup_cavs(cavs);
    trigger_base(CASE_ADAPTIVE, cavs, N_CAVS, sensing);
    assert_int_equal(trigger_adaptive(&p, cavs, N_CAVS, rho, sensing), 2);
    const bool expect[N_CAVS] = {false, true, true, false, false, false, false, true, true};
    for (int k = 0; k < N_CAVS; k++)
        assert_int_equal(sensing[k], expect[k]);
}

/* Congestion in the last cell reaches back 5 cells (44..49) and the scan
 * does not run past the road's end for a CAV in the last cells. */
static void adaptive_at_road_end(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    setup_params(&p);
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    rho[N_CELLS - 1] = 100.0;
    struct plant_cav cavs[] = {
        cav_in(0, 49, CAV_INACTIVE),
        cav_in(1, 47, CAV_INACTIVE),
        cav_in(2, 44, CAV_INACTIVE),
        cav_in(3, 43, CAV_INACTIVE),
    };
    bool sensing[4];
    trigger_base(CASE_ADAPTIVE, cavs, 4, sensing);
    assert_int_equal(trigger_adaptive(&p, cavs, 4, rho, sensing), 3);
    assert_true(sensing[0]);
    assert_true(sensing[1]);
    assert_true(sensing[2]);
    assert_false(sensing[3]);
}

/* Each sensing CAV marks its own cell and both neighbours; non-sensing CAVs
 * mark nothing; the first and last cells clip the neighbourhood. */
static void cells_marked_and_clipped(void **state)
{
    (void)state;
    struct params p;
    setup_params(&p);
    struct plant_cav cavs[] = {
        cav_in(0, 49, CAV_PROBE),    /* marks 48, 49 (50 is off the road) */
        cav_in(1, 30, CAV_INACTIVE), /* not sensing: would mark 29..31   */
        cav_in(2, 20, CAV_ACTUATOR), /* marks 19, 20, 21                 */
        cav_in(3, 0, CAV_PROBE),     /* marks 0, 1 (-1 is off the road)  */
    };
    const bool sensing[] = {true, false, true, true};
    bool cells[N_CELLS];
    memset(cells, 0, sizeof cells);
    trigger_cells(&p, cavs, 4, sensing, cells);
    for (int i = 0; i < N_CELLS; i++) {
        bool expect = i == 0 || i == 1 || (i >= 19 && i <= 21) || i == 48 || i == 49;
        if (cells[i] != expect)
            fail_msg("cell %d marked %d, expected %d", i, cells[i], expect);
    }
}

/*
 * The robust trigger with margin 0 and one step is the paper's: on the
 * road of setup_rho and the CAVs above it switches on the same CAVs.
 */
static void robust_at_zero_is_the_papers(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    setup_params(&p);
    setup_rho(rho);
    struct plant_cav cavs[N_CAVS];
    for (int k = 0; k < N_CAVS; k++)
        cavs[k] = cav_in(k, cav_cell[k], cav_kind[k]);
    bool paper[N_CAVS], robust[N_CAVS];
    trigger_base(CASE_ADAPTIVE, cavs, N_CAVS, paper);
    trigger_base(CASE_ADAPTIVE, cavs, N_CAVS, robust);
    int above[N_CELLS] = {0};
    for (int steps = 0; steps <= 1; steps++) {
        p.trigger_steps = steps;
        memset(above, 0, sizeof above);
        trigger_persistence_update(&p, rho, above);
        bool r[N_CAVS];
        memcpy(r, robust, sizeof r);
        int added = trigger_adaptive_robust(&p, cavs, N_CAVS, above, r);
        bool q[N_CAVS];
        memcpy(q, paper, sizeof q);
        assert_int_equal(added, trigger_adaptive(&p, cavs, N_CAVS, rho, q));
        assert_memory_equal(q, r, sizeof q);
    }
}

/*
 * rho_hat > sigma + m for n steps in a row: with m = 10 a cell at 45
 * (> sigma = 40, < 50) never triggers; one at 55 triggers at the third
 * step with n = 3, and a step below the margin starts the count again.
 */
static void robust_needs_margin_and_persistence(void **state)
{
    (void)state;
    struct params p;
    double rho[N_CELLS];
    setup_params(&p);
    p.trigger_margin = 10.0;
    p.trigger_steps = 3;
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    rho[20] = 45.0; /* reach of the CAV in cell 17: cells 17..22 */
    struct plant_cav cavs[] = {cav_in(0, 17, CAV_INACTIVE)};
    int above[N_CELLS] = {0};
    bool sensing[1];
    for (int t = 0; t < 5; t++) {
        trigger_persistence_update(&p, rho, above);
        sensing[0] = false;
        assert_int_equal(trigger_adaptive_robust(&p, cavs, 1, above, sensing), 0);
    }
    rho[20] = 55.0;
    const bool expect[] = {false, false, true, true, false, false, false, true};
    for (int t = 0; t < 8; t++) {
        rho[20] = t == 4 ? 49.0 : 55.0; /* one step within the margin at t = 4 */
        trigger_persistence_update(&p, rho, above);
        sensing[0] = false;
        trigger_adaptive_robust(&p, cavs, 1, above, sensing);
        if (sensing[0] != expect[t])
            fail_msg("step %d: sensing %d, expected %d", t, sensing[0], expect[t]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(base_sets_per_case),
        cmocka_unit_test(adaptive_switches_on_the_right_cavs),
        cmocka_unit_test(adaptive_needs_density_above_sigma),
        cmocka_unit_test(adaptive_zero_reach),
        cmocka_unit_test(adaptive_at_road_end),
        cmocka_unit_test(cells_marked_and_clipped),
        cmocka_unit_test(robust_at_zero_is_the_papers),
        cmocka_unit_test(robust_needs_margin_and_persistence),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
