/*
 * test_tracker.c - waves found on rho_hat (tracker.c), against values
 * worked out by hand on params_default() (50 cells of 0.1 km, T = 3.6 s).
 *
 * The basic run: rho_hat = 30 everywhere except cells 20..24 =
 * {90, 100, 100, 100, 100} and cell 25 = 60, all above sigma = 40.  Its
 * densest cell is 100, so the jam threshold of a new wave is
 * (sigma + 100) / 2 = 70: the jam is cells 20..24 (tail 20), the head is in
 * cell 25 (not dense), the core is 21..24 (all but the tail cell), and
 *   rho_c = 100 (the core's mean, and its densest cell when measured),
 *   rho_d = (W/V)(P - (1 - alpha) sigma - alpha rho_c) = 0.5 (120 - 30 - 25) = 32.5,
 *   lambda_d = -V (1 - alpha) sigma / (P - (1 - alpha) sigma) = -100/3 km/h.
 * The head cell holds rho_c over its jammed fraction f and rho_d over the
 * rest: 60 = f 100 + (1 - f) 32.5, so f = 27.5 / 67.5 = 11/27 and
 * z = (25 + 11/27) L.  One step moves a head by lambda_d T =
 * -(100/3)(3.6/3600) = -1/30 km.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"
#include "fixtures.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "core/params.h"
#include "estimation/tracker.h"

#define N_CELLS 50

static const double Z0 = (25.0 + 11.0 / 27.0) * 0.1; /* head of the basic run, km */
static const double STEP_KM = -1.0 / 30.0;           /* lambda_d T, km */

/* The basic run, with its tail at cell `tail` (20 for the run above). */
static void run_at(double *rho, int tail)
{
    static const double jam[5] = {90.0, 100.0, 100.0, 100.0, 100.0};
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int j = 0; j < 5; j++)
        rho[tail + j] = jam[j];
    rho[tail + 5] = 60.0;
}

static void set_all(bool *m, bool v)
{
    for (int i = 0; i < N_CELLS; i++)
        m[i] = v;
}

static void finds_run(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    set_all(measured, false);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);

    assert_int_equal(tr.n, 1);
    const struct tracked_wave *w = &tr.w[0];
    assert_int_equal(w->id, 0);
    assert_int_equal(tr.next_id, 1);
    assert_int_equal(w->tail_cell, 20);
    assert_int_equal(w->head_cell, 25);
    assert_double_equal(w->rho_c, 100.0, 1e-12);
    assert_double_equal(w->rho_d, 32.5, 1e-12);
    assert_double_equal(w->lambda_kmh, -100.0 / 3.0, 1e-12);
    assert_double_equal(w->z_km, Z0, 1e-12);
    assert_false(w->head_measured);

    /* measured head cell and the cell after it: the head comes from data */
    set_all(measured, false);
    measured[25] = measured[26] = true;
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_true(tr.w[0].head_measured);
    /* only the head cell measured: not enough */
    measured[26] = false;
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_false(tr.w[0].head_measured);
}

/* A single congested cell: rho_c is that cell, the head at its far end. */
static void single_cell_run(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    rho[33] = 80.0;
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].tail_cell, 33);
    assert_double_equal(tr.w[0].rho_c, 80.0, 1e-12);
    assert_double_equal(tr.w[0].z_km, 3.4, 1e-12); /* (33 + 1) L */
}

/* Two runs: listed downstream first, new ids in that order. */
static void two_runs_downstream_first(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    rho[40] = rho[41] = rho[42] = 100.0;
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 2);
    assert_int_equal(tr.w[0].id, 0);
    assert_int_equal(tr.w[0].tail_cell, 40);
    assert_int_equal(tr.w[1].id, 1);
    assert_int_equal(tr.w[1].tail_cell, 20);
    assert_int_equal(tr.w[1].head_cell, 25);
}

static void predict_moves_head_by_lambda_t(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_double_equal(params_lambda_d(&p) * p.step_s / 3600.0, STEP_KM, 1e-15);

    double z = tr.w[0].z_km;
    tracker_predict(&tr, &p);
    assert_double_equal(tr.w[0].z_km - z, STEP_KM, 1e-12);
    assert_int_equal(tr.w[0].head_cell, 25); /* 25.074 L: still cell 25 */
    tracker_predict(&tr, &p);
    tracker_predict(&tr, &p);
    /* three steps: -0.1 km, one cell upstream */
    assert_double_equal(tr.w[0].z_km, Z0 - 0.1, 1e-12);
    assert_int_equal(tr.w[0].head_cell, 24);
    assert_int_equal(tr.w[0].id, 0);
}

/*
 * The run moves one cell upstream (tail 19, head cell 24).  The predicted
 * head Z0 - 1/30 = 2.507 km is in cell 25, on the cell just after the new
 * run: the wave keeps its id.  With the head measured, z is the data,
 * (24 + 11/27) L; unmeasured, z is the prediction (it is ahead of the data).
 */
static void identity_kept_when_run_moves_one_cell(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);

    for (int pass = 0; pass < 2; pass++) {
        bool head_measured = pass == 0;
        tracker_init(&tr);
        tr.next_id = 5; /* ids are not just array positions */
        run_at(rho, 20);
        set_all(measured, true);
        tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
        assert_int_equal(tr.w[0].id, 5);
        tracker_predict(&tr, &p);

        run_at(rho, 19);
        set_all(measured, head_measured);
        tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
        assert_int_equal(tr.n, 1);
        assert_int_equal(tr.w[0].id, 5);
        assert_int_equal(tr.next_id, 6);
        assert_int_equal(tr.w[0].tail_cell, 19);
        if (head_measured) {
            assert_double_equal(tr.w[0].z_km, Z0 - 0.1, 1e-12);
            assert_int_equal(tr.w[0].head_cell, 24);
        } else {
            assert_double_equal(tr.w[0].z_km, Z0 + STEP_KM, 1e-12);
            assert_int_equal(tr.w[0].head_cell, 25);
        }
    }
}

/* A run far from every predicted head is a new wave. */
static void jump_gives_new_id(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    tracker_predict(&tr, &p);
    run_at(rho, 10); /* cells 10..15; the predicted head is in cell 25 */
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].id, 1);
    assert_int_equal(tr.w[0].head_cell, 15);
}

/* A run whose head cell is a controlled actuator's cell, or the cell just
 * upstream of it, is the actuator's queue and not a wave. */
static void run_at_bottleneck_ignored(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    run_at(rho, 20); /* head cell 25 */
    set_all(measured, true);

    const int at_head[] = {25};
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, at_head, 1);
    assert_int_equal(tr.n, 0);

    const int just_ahead[] = {40, 26};
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, just_ahead, 2);
    assert_int_equal(tr.n, 0);

    const int elsewhere[] = {27, 22}; /* neither the head cell nor the one after it */
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, elsewhere, 2);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].head_cell, 25);
}

/* Congestion without a jam: a run above sigma whose densest cell stays
 * below wave_detect_rho (80) is not a wave.  Nor is a queue at 79 with
 * one spot at 80: its threshold (40 + 80) / 2 = 60 takes cells 10..15,
 * and the core 11..15 (all but the tail cell) averages
 * (80 + 4 * 79) / 5 = 79.2 < 80.  A core averaging 80 is a jam. */
static void run_without_jam_ignored(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    set_all(measured, true);
    for (int i = 0; i < N_CELLS; i++)
        rho[i] = 30.0;
    for (int i = 10; i < 16; i++)
        rho[i] = 79.0; /* a long queue at rho_b-like density */
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 0);
    rho[12] = p.wave_detect_rho;
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 0);
    for (int i = 11; i < 16; i++)
        rho[i] = p.wave_detect_rho;
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].tail_cell, 10);
    assert_double_equal(tr.w[0].rho_c, p.wave_detect_rho, 1e-12);
}

/*
 * rho_c belongs to the wave.  Measured once at 100 (the basic run), the
 * wave then drains to 90 in every jam cell:
 *   - unmeasured, it keeps 100;
 *   - measured at 90, it keeps 100 (its cells drain, rho_c does not);
 *   - measured with a core cell at 108, rho_c = 108 and
 *     rho_d = 0.5 (120 - 30 - 0.25 108) = 31.5.
 * Its jam threshold stays (40 + 100) / 2 = 70, so at 75 (below
 * wave_detect_rho) it is still there, with its id; at 65 it is gone.
 */
static void rho_c_kept_by_the_wave(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_double_equal(tr.w[0].rho_c, 100.0, 1e-12);

    for (int i = 20; i < 25; i++)
        rho[i] = 90.0;
    set_all(measured, false);
    tracker_predict(&tr, &p);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].id, 0);
    assert_double_equal(tr.w[0].rho_c, 100.0, 1e-12);

    set_all(measured, true);
    tracker_predict(&tr, &p);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_double_equal(tr.w[0].rho_c, 100.0, 1e-12);

    rho[22] = 108.0;
    tracker_predict(&tr, &p);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.w[0].id, 0);
    assert_double_equal(tr.w[0].rho_c, 108.0, 1e-12);
    assert_double_equal(tr.w[0].rho_d, 31.5, 1e-12);

    /* a fresh wave at 100, then thinned to 75 and to 65, unmeasured */
    tracker_init(&tr);
    run_at(rho, 20);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    set_all(measured, false);
    for (int i = 20; i < 25; i++)
        rho[i] = 75.0;
    tracker_predict(&tr, &p);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].id, 0);
    assert_int_equal(tr.w[0].tail_cell, 20);
    for (int i = 20; i < 25; i++)
        rho[i] = 65.0;
    tracker_predict(&tr, &p);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 0);
}

/*
 * A new wave's rho_c is its densest measured core cell; unmeasured, the
 * core's mean.  Core 21..24 = {100, 104, 96, 100}: only cell 23 (96)
 * measured gives 96, cells 22 and 23 give 104, none gives 400 / 4 = 100.
 */
static void rho_c_from_measured_core(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    run_at(rho, 20);
    rho[22] = 104.0;
    rho[23] = 96.0;
    set_all(measured, false);
    measured[23] = true;
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_double_equal(tr.w[0].rho_c, 96.0, 1e-12);
    measured[22] = true;
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_double_equal(tr.w[0].rho_c, 104.0, 1e-12);
    set_all(measured, false);
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_double_equal(tr.w[0].rho_c, 100.0, 1e-12);
}

/*
 * A jam with an actuator's queue touching its tail: cells 10..15 hold the
 * queue, cell 16 is the actuator's (80, half queue, half jam), cells
 * 17..24 the jam at 110, cell 25 the head (60).  The jam's threshold is
 * (40 + 110) / 2 = 75, so its tail is cell 16, one cell from the true 17,
 * and its core 17..24 gives rho_c = 110 exactly.  With the queue at 57
 * (rho_b of the CTM) the threshold alone separates the two; with a dense
 * queue at 85 (SUMO's, behind a slow actuator) only the cut at the
 * actuator does, and the queue behind it is no wave.
 */
static void queue_touching_tail_kept_apart(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    set_all(measured, true);
    const int actuator[] = {16};
    const double queue_rho[] = {57.0, 85.0};
    for (int q = 0; q < 2; q++) {
        for (int i = 0; i < N_CELLS; i++)
            rho[i] = 30.0;
        for (int i = 10; i <= 15; i++)
            rho[i] = queue_rho[q];
        rho[16] = 80.0;
        for (int i = 17; i <= 24; i++)
            rho[i] = 110.0;
        rho[25] = 60.0;
        for (int cut = q; cut < 2; cut++) { /* the dense queue needs the cut */
            tracker_init(&tr);
            tracker_update(&tr, &p, rho, measured, NULL, actuator, cut);
            assert_int_equal(tr.n, 1);
            assert_int_equal(tr.w[0].tail_cell, 16);
            assert_int_equal(tr.w[0].head_cell, 25);
            assert_double_equal(tr.w[0].rho_c, 110.0, 1e-12);
        }
    }
    /* without the cut the dense queue is taken for jam: the tail at 10 */
    tracker_init(&tr);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.w[0].tail_cell, 10);
}

/*
 * A known wave whose jam reappears more than a cell from its predicted
 * head is not that wave: the basic run predicted in cell 25, then a jam
 * with its head in cell 23 on the same piece (cells 20..25 above sigma)
 * gets a new id.
 */
static void jam_far_from_prediction_is_new(void **state)
{
    (void)state;
    struct params p;
    struct tracker tr;
    double rho[N_CELLS];
    bool measured[N_CELLS];
    setup_params(&p);
    tracker_init(&tr);
    run_at(rho, 20);
    set_all(measured, true);
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    tracker_predict(&tr, &p); /* head in cell 25 still */
    rho[23] = rho[24] = rho[25] = 45.0;
    rho[22] = 100.0;
    tracker_update(&tr, &p, rho, measured, NULL, NULL, 0);
    assert_int_equal(tr.n, 1);
    assert_int_equal(tr.w[0].id, 1);
    assert_int_equal(tr.w[0].head_cell, 23);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(finds_run),
        cmocka_unit_test(single_cell_run),
        cmocka_unit_test(two_runs_downstream_first),
        cmocka_unit_test(predict_moves_head_by_lambda_t),
        cmocka_unit_test(identity_kept_when_run_moves_one_cell),
        cmocka_unit_test(jump_gives_new_id),
        cmocka_unit_test(run_at_bottleneck_ignored),
        cmocka_unit_test(run_without_jam_ignored),
        cmocka_unit_test(rho_c_kept_by_the_wave),
        cmocka_unit_test(rho_c_from_measured_core),
        cmocka_unit_test(queue_touching_tail_kept_apart),
        cmocka_unit_test(jam_far_from_prediction_is_new),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
