/*
 * test_observer.c - density reconstruction (observer.c) against the CTM
 * plant (plant_ctm.c) run on a draw (draw.c), in the loop order of
 * experiment.c: observe, measure, track, advance the plant, predict.
 *
 *   1. every cell measured: rho_hat is the truth after measurement;
 *   2. no wave, exact inflow, no sensing: rho_hat follows the truth with
 *      no data at all, since both stay at q0 / V (derived below);
 *   3. a wave is unknown to the observer until a sensing CAV's measured
 *      cells reach it, which happens when kinematics says it should;
 *   4. a wave measured once keeps its rho_c and its jam while unmeasured,
 *      for as long as the plant's jam lives;
 *   5. through the whole loop, one wave keeps one tracker id (two at most).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util/csvio.h"
#include "core/draw.h"
#include "experiment/experiment.h"
#include "estimation/observer.h"
#include "core/params.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"
#include "estimation/tracker.h"
#include "estimation/trigger.h"
#include "io/run_output.h"

static void checked(struct params *p)
{
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void open_plant(const struct params *p, const struct draw *dr, struct plant *pl)
{
    struct diag d;
    assert_int_equal(plant_ctm_open(NULL, p, dr, NULL, pl, &d), CAV_OK);
}

static void observe(struct plant *pl, struct plant_view *v)
{
    struct diag d;
    assert_int_equal(pl->ops->observe(pl->impl, v, &d), CAV_OK);
}

static void advance(struct plant *pl)
{
    struct diag d;
    assert_int_equal(pl->ops->advance(pl->impl, &d), CAV_OK);
}

/* 1. Full information on the paper's default draw (with its waves). */
static void every_cell_measured_equals_truth(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    struct plant pl;
    struct observer o;
    struct tracker tr;
    struct plant_view v;
    params_default(&p);
    checked(&p);
    assert_int_equal(draw_make(&dr, &p, 1), CAV_OK);
    assert_true(dr.n_waves >= 1);
    open_plant(&p, &dr, &pl);
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    tracker_init(&tr);

    bool saw_congestion = false;
    for (int step = 0; step <= p.n_steps; step++) {
        observe(&pl, &v);
        assert_int_equal(v.n_cells, p.n_cells);
        observer_begin(&o);
        for (int i = 0; i < v.n_cells; i++)
            observer_measure(&o, i, v.rho[i], NAN);
        for (int i = 0; i < v.n_cells; i++) {
            assert_true(o.measured[i]);
            if (o.est.rho[i] != v.rho[i])
                fail_msg("step %d cell %d: rho_hat %.17g, rho %.17g", step, i, o.est.rho[i],
                         v.rho[i]);
            saw_congestion = saw_congestion || v.rho[i] > p.sigma;
        }
        if (step == p.n_steps)
            break;
        tracker_update(&tr, &p, o.est.rho, o.measured, o.speed, NULL, 0);
        advance(&pl);
        observer_predict(&o, &p, &tr, NULL, 0);
        tracker_predict(&tr, &p);
    }
    /* the run had waves: the equality was tested on congested traffic too */
    assert_true(saw_congestion);

    observer_release(&o);
    pl.ops->destroy(pl.impl);
    draw_release(&dr);
}

/*
 * 2. No waves, inflow_spread = rho0_spread = 0, no CAV senses.
 * Truth: rho_i(0) = q0/V * (1 + 0) = 32 veh/km and q_in = q0 = 3200 veh/h.
 * In every cell the sending flow is min(V 32, Q(32)) = min(3200,
 * min(4000, 50 (120 - 30 - 8))) = 3200, the receiving flow of the next cell
 * W (P - 32) = 4400 and the free downstream end Vsigma = 4000, so every
 * flow is 3200, the entry too (min(3200 + 0, 4000, 4400)), and the state is
 * a fixed point: rho = 32, n_0 = 0.  The observer starts from
 * rho_hat = q0/V = 32 with inflow q0 and a free end: the same fixed point.
 * So rho_hat and rho both stay q0/V (CAVs drive at V and, uncommanded,
 * impose nothing).
 */
static void no_wave_exact_inflow_tracks_truth(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    struct plant pl;
    struct observer o;
    struct tracker tr;
    struct plant_view v;
    params_default(&p);
    p.waves_min = p.waves_max = 0;
    p.inflow_spread = 0.0;
    p.rho0_spread = 0.0;
    checked(&p);
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    assert_int_equal(dr.n_waves, 0);
    open_plant(&p, &dr, &pl);
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    tracker_init(&tr);
    const double rho_free = p.q0_vehh / p.v_kmh;
    assert_true(rho_free == 32.0);

    for (int step = 0; step <= p.n_steps; step++) {
        observe(&pl, &v);
        observer_begin(&o); /* nobody senses: nothing is measured */
        for (int i = 0; i < v.n_cells; i++) {
            if (!(fabs(o.est.rho[i] - v.rho[i]) <= 1e-9))
                fail_msg("step %d cell %d: rho_hat %.17g, rho %.17g", step, i, o.est.rho[i],
                         v.rho[i]);
            if (!(fabs(v.rho[i] - rho_free) <= 1e-9))
                fail_msg("step %d cell %d: rho %.17g, expected q0/V", step, i, v.rho[i]);
        }
        if (!(fabs(v.queue_veh) <= 1e-9))
            fail_msg("step %d: queue %.17g, expected 0", step, v.queue_veh);
        if (step == p.n_steps)
            break;
        tracker_update(&tr, &p, o.est.rho, o.measured, o.speed, NULL, 0);
        assert_int_equal(tr.n, 0);
        advance(&pl);
        observer_predict(&o, &p, &tr, NULL, 0);
        tracker_predict(&tr, &p);
    }
    observer_release(&o);
    pl.ops->destroy(pl.impl);
    draw_release(&dr);
}

/*
 * 3. One wave and one probe, in the predefined case (probes sense).
 *
 * Setup (spreads 0, so upstream traffic is uniform: rho = 32, q = 3200):
 * the wave starts at t_k = 35 s, so it first acts at step 10 (t = 36 s;
 * step 9 is t = 32.4 s), and spills back for 1000 s, longer than this test
 * runs; rho_c = 110.  While it spills, the road beyond x = l accepts
 * W (P - rho_c) = 500 veh/h.
 *  - The last cell then gains (3200 - 500) T/L = 2700 * 0.01 = 27 veh/km in
 *    step 10: it is 59 > sigma at step 11, the first truly congested step.
 *  - The jam behind x = l has the density whose supply is 500, P - 500/W =
 *    110, so its tail is a shock of speed (500 - 3200) / (110 - 32) =
 *    -450/13 km/h from x = l at t = 36 s.
 *  - The probe starts in the middle of cell 10 (y0 = 1.05 km) and moves at
 *    v = q/rho = V, one cell per step; it measures up to the far end of
 *    the cell ahead of its own, y + 1.5 L.  That edge meets the shock when
 *    y0 + 1.5 L + V t = l - (450/13)(t - 0.01 h).
 * The first step with a truly congested measured cell must be within two
 * steps of that time (the CTM's shock is smeared over about a cell).
 * Before it, rho_hat shows no congestion; at it, it does.
 */
static void learns_wave_only_when_probe_reaches_it(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    struct plant pl;
    struct observer o;
    struct tracker tr;
    struct plant_view v;
    params_default(&p);
    p.waves_min = p.waves_max = 1;
    p.inflow_spread = 0.0;
    p.rho0_spread = 0.0;
    checked(&p);
    assert_int_equal(draw_make(&dr, &p, 3), CAV_OK);
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){35.0, 1000.0, 110.0};
    const double y0 = 1.05;
    dr.n_cavs = 1; /* the draw's array holds at least 64 */
    dr.cav[0] = (struct draw_cav){-1.0, y0, CAV_PROBE};
    open_plant(&p, &dr, &pl);
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    tracker_init(&tr);

    const double T_h = p.step_s / 3600.0, L = p.cell_km, V = p.v_kmh;
    const double shock = (500.0 - 3200.0) / (110.0 - 32.0);
    const double t_k = 10 * T_h;
    const double t_meet = (p.road_km - shock * t_k - y0 - 1.5 * L) / (V - shock);
    const double step_meet = t_meet / T_h;

    bool sensing[1];
    bool cells[50];
    int first_true = -1, detected = -1, tracked = -1;
    for (int step = 0; step < p.n_steps && tracked < 0; step++) {
        observe(&pl, &v);
        assert_int_equal(v.n_cells, 50);
        for (int i = 0; i < v.n_cells; i++)
            if (v.rho[i] > p.sigma && first_true < 0)
                first_true = step;

        observer_begin(&o);
        trigger_base(CASE_PREDEFINED, v.cavs, v.n_cavs, sensing);
        memset(cells, 0, sizeof cells);
        trigger_cells(&p, v.cavs, v.n_cavs, sensing, cells);
        bool reached = false, jam = false;
        for (int i = 0; i < v.n_cells; i++) {
            if (!cells[i])
                continue;
            observer_measure(&o, i, v.rho[i], NAN);
            reached = reached || v.rho[i] > p.sigma;
            jam = jam || v.rho[i] >= p.wave_detect_rho;
        }
        double max_hat = 0.0;
        for (int i = 0; i < v.n_cells; i++)
            max_hat = fmax(max_hat, o.est.rho[i]);
        tracker_update(&tr, &p, o.est.rho, o.measured, o.speed, NULL, 0);

        if (reached && detected < 0) {
            detected = step;
            if (!(max_hat > p.sigma))
                fail_msg("step %d: a measured cell is congested but max rho_hat = %g", step,
                         max_hat);
        }
        if (detected < 0) {
            if (!(max_hat <= p.sigma))
                fail_msg("step %d: rho_hat shows congestion (%g) before any probe reached it", step,
                         max_hat);
            assert_int_equal(tr.n, 0);
        }
        if (jam) { /* the probe measures the jam itself: now it is a wave */
            assert_true(tr.n >= 1);
            tracked = step;
        }
        advance(&pl);
        observer_predict(&o, &p, &tr, NULL, 0);
        tracker_predict(&tr, &p);
    }
    /* the jam (rho_c = 110 >= wave_detect_rho) is within two cells of the
     * shock, and the probe gains a cell on it every step */
    assert_true(tracked >= detected && tracked <= detected + 2);
    assert_int_equal(first_true, 11);
    if (detected < 0)
        fail_msg("the probe never reached the wave");
    if (!(fabs(detected - step_meet) <= 2.0))
        fail_msg("detected at step %d, kinematics say %.2f", detected, step_meet);
    /* the observer was in the dark for many steps while the wave was there */
    assert_true(detected > first_true + 10);

    observer_release(&o);
    pl.ops->destroy(pl.impl);
    draw_release(&dr);
}

/* The full-information case through the whole loop (trigger, observer,
 * controller, plant): every cell is measured at every step, so the
 * reconstruction error over the run is exactly zero -- while it is not for
 * the cases that only see CAV neighbourhoods. */
static void full_case_run_has_zero_error(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    params_default(&p);
    checked(&p);
    assert_int_equal(draw_make(&dr, &p, 30), CAV_OK);
    struct run_result full, pre;
    struct diag d;
    assert_int_equal(experiment_run(&p, &dr, CASE_FULL, &plant_ctm_factory, NULL, &full, &d),
                     CAV_OK);
    assert_int_equal(experiment_run(&p, &dr, CASE_PREDEFINED, &plant_ctm_factory, NULL, &pre, &d),
                     CAV_OK);
    assert_true(full.rmse == 0.0);
    assert_true(pre.rmse > 0.1);
    assert_int_equal(full.messages, (long long)p.n_cells * p.n_steps);
    draw_release(&dr);
}

/*
 * 4. One wave (rho_c = 110, spilling back from 35 s for 60 s), exact
 *    inflow, no CAVs.  At step 60 every cell is measured once; never again.
 *    From then on the observer runs the plant's own model (the same CTM,
 *    inflow and wave profile), so while the plant's jam lives -- its head
 *    crosses the 5 km at |lambda_d| = 100/3 km/h, 150 steps -- the tracker
 *    keeps the wave under its id, rho_c within 1 veh/km of 110 and the
 *    estimated jam above wave_detect_rho.
 */
static void unmeasured_wave_keeps_rho_c_and_jam(void **state)
{
    (void)state;
    struct params p;
    struct draw dr;
    struct plant pl;
    struct observer o;
    struct tracker tr;
    struct plant_view v;
    params_default(&p);
    p.waves_min = p.waves_max = 1;
    p.inflow_spread = 0.0;
    p.rho0_spread = 0.0;
    checked(&p);
    assert_int_equal(draw_make(&dr, &p, 3), CAV_OK);
    dr.n_waves = 1;
    dr.wave[0] = (struct draw_wave){35.0, 60.0, 110.0};
    dr.n_cavs = 0;
    open_plant(&p, &dr, &pl);
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    tracker_init(&tr);

    const int measure_step = 60;
    int id = -1, unmeasured_steps = 0;
    for (int step = 0; step < p.n_steps; step++) {
        observe(&pl, &v);
        observer_begin(&o);
        if (step == measure_step)
            for (int i = 0; i < v.n_cells; i++)
                observer_measure(&o, i, v.rho[i], NAN);
        tracker_update(&tr, &p, o.est.rho, o.measured, o.speed, NULL, 0);
        if (step == measure_step) {
            assert_int_equal(v.n_waves, 1);
            assert_int_equal(tr.n, 1);
            id = tr.w[0].id;
        } else if (step > measure_step && v.n_waves == 1 &&
                   v.waves[0].head_cell > v.waves[0].tail_cell) {
            if (tr.n != 1 || tr.w[0].id != id)
                fail_msg("step %d: the plant's jam lives but the tracker has %d wave(s)", step,
                         tr.n);
            if (!(fabs(tr.w[0].rho_c - 110.0) <= 1.0))
                fail_msg("step %d: rho_c = %g, measured 110", step, tr.w[0].rho_c);
            double peak = 0.0;
            for (int i = 0; i < v.n_cells; i++)
                peak = fmax(peak, o.est.rho[i]);
            if (!(peak >= p.wave_detect_rho))
                fail_msg("step %d: the estimated jam thinned to %g", step, peak);
            unmeasured_steps++;
        }
        advance(&pl);
        observer_predict(&o, &p, &tr, NULL, 0);
        tracker_predict(&tr, &p);
    }
    /* the head crosses the road in 5 / (100/3) h = 150 steps */
    assert_true(unmeasured_steps >= 100);

    observer_release(&o);
    pl.ops->destroy(pl.impl);
    draw_release(&dr);
}

/* Distinct tracker ids in a waves.csv. */
static int tracker_ids(const char *path)
{
    struct csv_table t;
    struct diag d;
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_OK);
    int c_id = csv_table_column(&t, "wave"), c_src = csv_table_column(&t, "source");
    assert_true(c_id >= 0 && c_src >= 0);
    int seen[TRACKER_MAX * 4], n = 0;
    for (long r = 0; r < t.n_rows; r++) {
        if (strcmp(csv_table_get(&t, r, c_src), "tracker") != 0)
            continue;
        int id = atoi(csv_table_get(&t, r, c_id));
        bool known = false;
        for (int k = 0; k < n; k++)
            known = known || seen[k] == id;
        if (!known && n < TRACKER_MAX * 4)
            seen[n++] = id;
    }
    csv_table_free(&t);
    return n;
}

/*
 * 5. The paper's scenario with one wave per run, predefined sensing
 *    (G = 0.5 km, p_p = 0.1), on the first ten draws of seed 1 and on the
 *    five draws of the tracker issue: over the whole run the wave is found
 *    under one id, two at most (a wave dissolved by control may leave a
 *    second, short-lived jam in the queues behind).  Nearly every draw's
 *    wave is found at all (one entering late may meet no sensing CAV).
 */
static void one_wave_one_tracker_id(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    p.waves_min = p.waves_max = 1;
    checked(&p);
    const uint64_t issue_seeds[] = {7642741104477870149u, 8222913165774693344u,
                                    6500931253569136579u, 1899178537430733627u,
                                    7090537174904960428u};
    char path[512];
    temp_path(path, sizeof path);
    int found = 0;
    for (int r = 0; r < 15; r++) {
        uint64_t seed = r < 10 ? draw_run_seed(1, r) : issue_seeds[r - 10];
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        struct csv_writer w;
        struct diag d;
        assert_int_equal(csv_writer_open(&w, path, "w", &d), CAV_OK);
        static const char *const cols[] = {"t_s",     "wave",  "tail_cell", "head_cell",
                                           "head_km", "rho_c", "source",    NULL};
        csv_header(&w, cols);
        struct run_outputs out = {NULL, NULL, NULL, &w};
        struct step_sink sink = run_outputs_sink(&out);
        struct run_result res;
        assert_int_equal(
            experiment_run(&p, &dr, CASE_PREDEFINED, &plant_ctm_factory, &sink, &res, &d), CAV_OK);
        assert_int_equal(csv_writer_close(&w, &d), CAV_OK);
        int n = tracker_ids(path);
        if (n > 2)
            fail_msg("seed %llu: %d tracker ids for one wave", (unsigned long long)seed, n);
        found += n > 0;
        draw_release(&dr);
    }
    unlink(path);
    /* a wave entering late may meet no sensing CAV before the hour ends */
    assert_true(found >= 12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_cell_measured_equals_truth),
        cmocka_unit_test(no_wave_exact_inflow_tracks_truth),
        cmocka_unit_test(learns_wave_only_when_probe_reaches_it),
        cmocka_unit_test(full_case_run_has_zero_error),
        cmocka_unit_test(unmeasured_wave_keeps_rho_c_and_jam),
        cmocka_unit_test(one_wave_one_tracker_id),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
