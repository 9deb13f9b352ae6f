/*
 * test_plant_tts.c - the TTS the CTM plant reports (plant_ctm.c), on draws
 * whose queues are not empty, against the sum T sum_t (n_0 + queues +
 * sum_i lanes_i rho_i L) worked out by hand from the CTM's equations: on
 * the paper's road (ctm_step), through the plant interface and through
 * experiment_run, and on the corridor path (ctm_corridor_step) with the
 * upstream queue and with an on-ramp's queue.
 *
 * Every case: T = 3.6 s = 0.001 h, L = 0.1 km, V = 100 km/h, so T V = L
 * and a cell in free flow hands all it holds to the next one each step;
 * sigma = 40, P = 120, W = 50, alpha = 0.25 per lanes_ref = 2 lanes
 * (capacity V sigma = 4000 veh/h = W (P - sigma), capacity with the drop
 * W (P - (1 - alpha) sigma - alpha rho) = 4000 at rho = sigma); 50 cells,
 * 1000 steps, no waves, no CAVs; the road beyond x = l takes V sigma.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include "core/corridor.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

/* The paper's params with the checks the scenario reader runs. */
static void checked(struct params *p)
{
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(corridor_check(p, p->n_cells, &d), CAV_OK);
    assert_int_equal(p->n_cells, 50);
    assert_int_equal(p->n_steps, 1000);
}

/* The TTS the plant reports after all its steps, veh h. */
static double plant_tts(const struct params *p, const struct draw *dr)
{
    struct plant pl;
    struct diag d;
    assert_int_equal(plant_ctm_open(NULL, p, dr, NULL, &pl, &d), CAV_OK);
    for (int t = 0; t < p->n_steps; t++)
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    struct plant_view v;
    assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
    assert_int_equal(v.step, p->n_steps);
    double tts = v.tts_veh_h;
    pl.ops->destroy(pl.impl);
    return tts;
}

static double run_tts(const struct params *p, const struct draw *dr)
{
    struct run_result res;
    struct diag d;
    assert_int_equal(experiment_run(p, dr, CASE_NONE, &plant_ctm_factory, NULL, &res, &d), CAV_OK);
    return res.tts_veh_h;
}

/*
 * The paper's road, rho0 = 20 everywhere, demand 5000 veh/h > V sigma.
 * Step 1: entry min(5000, V sigma, W (P - 20) = 5000) = 4000; cell 0 sends
 * V 20 = 2000, so it holds 20 + T/L (4000 - 2000) = 40 = sigma.  From then
 * on a cell at sigma sends 4000 (capacity, with or without the drop) into
 * the next, which accepts min(V sigma, W (P - rho)) >= 4000: after step t
 * cells 0..min(t, 50) - 1 hold 40 and the others 20 (an edge moving one
 * cell a step), and the entry stays at 4000 while the queue grows by
 * (5000 - 4000) T = 1 vehicle a step: n_0(t) = t.
 *   TTS = T sum_{t=1}^{1000} [t + L (40 m + 20 (50 - m))], m = min(t, 50)
 *       = 0.001 [500500 + sum_{t=1}^{50} (100 + 2t) + 950 * 200]
 *       = 0.001 [500500 + 5000 + 2550 + 190000] = 698.05 veh h,
 * of which the queue is 500.5.
 */
static void tts_counts_the_entry_queue(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    checked(&p);
    struct test_draw t;
    make_draw(&t, &p, 1, 20.0, 5000.0, NULL, NULL, 0);
    double hand = 0.0;
    for (int s = 1; s <= 1000; s++) {
        int m = s < 50 ? s : 50;
        hand += 0.001 * (s + 0.1 * (40.0 * m + 20.0 * (50 - m)));
    }
    assert_near(hand, 698.05, 1e-9);
    assert_near(plant_tts(&p, &t.dr), 698.05, 1e-6);
    assert_near(run_tts(&p, &t.dr), 698.05, 1e-6);
}

/*
 * The corridor path: two lanes (lanes_ref) up to 2.5 km, three from there
 * (a lane gain at edge 25), demand 5000 veh/h.  The entry and the front at
 * sigma move as above; a cell the front has passed carries 4000 veh/h at
 * V: 4000 L / V = 4 vehicles whatever its lanes (a 3-lane cell at 26.67
 * per lanes_ref).  Ahead of the front a 2-lane cell holds 20 per lanes_ref,
 * 2 vehicles; the 3-lane cells start with 3 each (20 per lanes_ref on 1.5
 * lanes_ref) but are fed the 2000 veh/h of the 2-lane cells, so from cell
 * 25 on a cell holds 2 once the edge that starts there at t = 0 has passed
 * it.  After step t <= 25: 4t + 2 (25 - t) + 2t + 3 (25 - t) = 125 + t
 * vehicles; 25 < t <= 50: 4t + 2 (50 - t) = 100 + 2t; then 200.  The queue
 * is t again.
 *   TTS = 0.001 [500500 + sum_{t=1}^{25} (125 + t) + sum_{t=26}^{50} (100 + 2t)
 *                + 950 x 200]
 *       = 0.001 [500500 + 3450 + 4400 + 190000] = 698.35 veh h.
 */
static void corridor_tts_counts_the_entry_queue(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    p.n_section_km = p.n_section_lanes = 2;
    p.section_km[0] = 0.0;
    p.section_lanes[0] = 2.0;
    p.section_km[1] = 2.5;
    p.section_lanes[1] = 3.0;
    checked(&p);
    assert_true(corridor_active(&p));
    struct test_draw t;
    make_draw(&t, &p, 1, 20.0, 5000.0, NULL, NULL, 0);
    assert_near(plant_tts(&p, &t.dr), 698.35, 1e-6);
    assert_near(run_tts(&p, &t.dr), 698.35, 1e-6);
}

/*
 * An on-ramp at 2.5 km (it merges into cell 25) with demand 1500 veh/h
 * over its capacity onramp_cap = 1000; the main line at 1000 veh/h on
 * rho0 = 10 = 1000 / V (steady).  The merge takes both in full (1000 +
 * 1000 <= the 4000 cell 25 accepts), so the ramp's queue grows by
 * (1500 - 1000) T = 0.5 vehicle a step and the upstream queue stays 0;
 * cells from 25 on fill at 2000 / V = 20, one more each step.  After step
 * t: cells 0..24 hold 10, cells 25..25 + m - 1 hold 20 (m = min(t, 25)),
 * the rest 10: 0.1 (500 + 10 m) vehicles.
 *   TTS = 0.001 [0.5 x 500500 + 1000 x 50 + sum_{t=1}^{25} t + 975 x 25]
 *       = 0.001 [250250 + 50000 + 325 + 24375] = 324.95 veh h.
 */
static void corridor_tts_counts_the_ramp_queue(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    p.q0_vehh = 1000.0;
    p.n_onramp_km = 1;
    p.onramp_km[0] = 2.5;
    p.n_onramp_vehh = 1;
    p.onramp_vehh[0] = 1500.0;
    p.onramp_cap_vehh = 1000.0;
    checked(&p);
    assert_true(corridor_active(&p));
    struct test_draw t;
    make_draw(&t, &p, 1, 10.0, 1000.0, NULL, NULL, 0);
    assert_near(plant_tts(&p, &t.dr), 324.95, 1e-6);
    assert_near(run_tts(&p, &t.dr), 324.95, 1e-6);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tts_counts_the_entry_queue),
        cmocka_unit_test(corridor_tts_counts_the_entry_queue),
        cmocka_unit_test(corridor_tts_counts_the_ramp_queue),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
