/*
 * test_controller_jad.c - jam-absorption driving (control/controller_jad.h).
 *
 * The hand-worked case (docs/MODEL.md section 7b), on the paper's FD:
 * V = 100, W = 50 km/h, sigma = 40, P = 120 veh/km, alpha = 0.25,
 * sigma_b = 21 veh/km.  The jam: rho_c = 110, head z = 3.05 km, tail at
 * 2.6 km (cell 26 of 0.1 km), so gap = 0.45 km.
 *   lambda_d = -V (1 - alpha) sigma / (P - (1 - alpha) sigma) = -3000/90
 *            = -33.333 km/h;  q_c = W (P - rho_c) = 500 veh/h.
 *   inflow rho_in = 30: q_in = V rho_in = 3000 veh/h,
 *     s1 = (3000 - 500) / (30 - 110) = -31.25 km/h (the tail now);
 *   thinned rho_p = sigma - sigma_b = 19: q_p = 1900 veh/h,
 *     s2 = (1900 - 500) / (19 - 110) = -15.3846 km/h (the tail after);
 *   the front between them: (1900 - 3000) / (19 - 30) = 100 km/h = V.
 * Alone (no actuator) the jam closes at s1 - lambda = 2.0833 km/h: it would
 * vanish after 0.45 / 2.0833 = 0.216 h, 7.2 km upstream (off the road).
 * An actuator at y = 0.5 km:
 *   t_f = (2.6 - 0.5) / (100 + 31.25) = 0.016 h (57.6 s): the front meets
 *   the tail; the gap is then 0.45 - 2.0833 * 0.016 = 0.416667 km (5/12);
 *   it closes at s2 - lambda = 17.9487 km/h (700/39): t2 = 0.0232143 h;
 *   t* = 0.0392143 h (141.17 s), x* = 3.05 - 33.333 * t* = 1.742857 km,
 *   u = (1.742857 - 0.5) / 0.0392143 = 31.694 km/h.
 * At y = 1.0 km: t_f = 1.6 / 131.25 = 0.0121905 h, gap 0.424603 km,
 *   t* = 0.0358469 h, x* = 1.855102 km, u = 23.854 km/h.
 * At y = 1.05 (cell 10's centre): u = 22.989; at 0.55 (cell 5): 30.971.
 * With rho_in = 10 (q_in = 1000): s1 = -5, s1 - lambda = 28.333 km/h, the
 *   jam vanishes by itself after 0.45 / 28.333 = 0.0158824 h, before the
 *   front from y = 0.5 arrives (2.1 / (100 + 5) = 0.02 h): x* = 2.520588,
 *   u = 127.22 km/h > V: no one is commanded.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"
#include "fixtures.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control/controller.h"
#include "control/controller_jad.h"
#include "core/draw.h"
#include "core/params.h"
#include "estimation/tracker.h"
#include "experiment/experiment.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"
#include "util/csvio.h"
#include "controller_fixtures.h"
#include "io/run_output.h"

/* jad's own block in p. */
static const struct jad_params *jad_of(const struct params *p)
{
    return controller_block(p, &controller_jad_ops);
}

static void paper_fd(struct params *p)
{
    setup_params(p);
    assert_near(p->v_kmh, 100.0, 1e-12);
    assert_near(p->sigma_b, 21.0, 1e-12);
}

static struct jad_jam hand_jam(double rho_in)
{
    struct jad_jam j = {3.05, 2.6, 110.0, -100.0 / 3.0, rho_in};
    return j;
}

static void shock_speeds_by_hand(void **state)
{
    (void)state;
    struct params p;
    paper_fd(&p);
    assert_near(params_lambda_d(&p), -100.0 / 3.0, 1e-9);
    assert_near(jad_flow(&p, 110.0), 500.0, 1e-9);
    assert_near(jad_flow(&p, 30.0), 3000.0, 1e-9);
    assert_near(jad_shock_kmh(&p, 30.0, 3000.0, 110.0, 500.0), -31.25, 1e-9);
    assert_near(jad_shock_kmh(&p, 19.0, 1900.0, 110.0, 500.0), -1400.0 / 91.0, 1e-9);
    assert_near(jad_shock_kmh(&p, 19.0, 1900.0, 30.0, 3000.0), 100.0, 1e-9);
}

static void meeting_by_hand(void **state)
{
    (void)state;
    struct params p;
    paper_fd(&p);
    struct jad_jam j = hand_jam(30.0);
    struct jad_plan a = jad_meeting(&p, jad_of(&p), &j, 0.5);
    assert_false(a.by_itself);
    assert_near(a.tf_h, 0.016, 1e-12);
    assert_near(a.t_h, 0.0392142857, 1e-9);
    assert_near(a.t_h * 3600.0, 141.1714, 1e-3);
    assert_near(a.x_km, 1.742857143, 1e-8);
    assert_near(a.u_kmh, 31.693989, 1e-5);
    struct jad_plan b = jad_meeting(&p, jad_of(&p), &j, 1.0);
    assert_near(b.tf_h, 1.6 / 131.25, 1e-12);
    assert_near(b.t_h, 0.0358469388, 1e-9);
    assert_near(b.x_km, 1.855102041, 1e-8);
    assert_near(b.u_kmh, 23.854256, 1e-5);
    /* the actuator reaches x* at t*: y + u t* = x* */
    assert_near(0.5 + a.u_kmh * a.t_h, a.x_km, 1e-12);
    /* and the tail, from 2.6 km at s1 then s2, is there at the same time */
    double tail = 2.6 - 31.25 * a.tf_h - 1400.0 / 91.0 * (a.t_h - a.tf_h);
    assert_near(tail, a.x_km, 1e-9);
}

static void vanishing_by_itself_needs_no_one(void **state)
{
    (void)state;
    struct params p;
    paper_fd(&p);
    struct jad_jam j = hand_jam(10.0);
    struct jad_plan a = jad_meeting(&p, jad_of(&p), &j, 0.5);
    assert_true(a.by_itself);
    assert_near(a.t_h, 0.45 / (85.0 / 3.0), 1e-12);
    assert_near(a.x_km, 2.520588235, 1e-8);
    assert_near(a.u_kmh, 127.2222222, 1e-6);
}

static void growing_jam_never_vanishes(void **state)
{
    (void)state;
    struct params p;
    paper_fd(&p);
    p.sigma_b = 0.0; /* rho_p = 40, q_p = 4000: s2 = -3500/70 = -50 < lambda */
    struct jad_jam j = hand_jam(32.0);
    struct jad_plan a = jad_meeting(&p, jad_of(&p), &j, 0.5);
    assert_true(isinf(a.t_h));
    assert_true(isnan(a.u_kmh));
}

/* The step on the fixture wave (tail cell 26, head 3.05 km, rho_c 110) with
 * rho_hat 30 behind it: actuators in cells 10 and 5, a probe in 20. */
static int step_once(const struct params *p, double *u, int *focus)
{
    static double rho[50];
    static bool measured[50];
    for (int i = 0; i < 50; i++)
        rho[i] = i >= 26 && i <= 30 ? 110.0 : 30.0;
    struct tracker tr;
    one_wave(p, &tr);
    struct plant_cav cavs[3] = {cav_in(2, 20, CAV_PROBE), cav_in(0, 10, CAV_ACTUATOR),
                                cav_in(1, 5, CAV_ACTUATOR)};
    struct controller_input in = {cavs, 3, rho, measured, &tr, 100.0, NULL};
    struct draw dr;
    memset(&dr, 0, sizeof dr);
    dr.n_cavs = 3;
    void *st = NULL;
    struct diag d;
    assert_int_equal(fixture_open(&controller_jad_ops, p, &dr, &st, &d), CAV_OK);
    int n = controller_jad_ops.step(st, &in, u, focus);
    controller_jad_ops.close(st);
    return n;
}

static void step_takes_the_nearest_that_can_arrive(void **state)
{
    (void)state;
    struct params p;
    paper_fd(&p);
    p.n_cells = 50;
    assert_ptr_equal(controller_find("jad"), &controller_jad_ops);
    double u[3];
    int focus[3];
    /* default jad_u_min_kmh (10): the nearest (cell 10) drives at 22.989 */
    assert_int_equal(step_once(&p, u, focus), 1);
    assert_near(u[0], 100.0, 1e-12);
    assert_near(u[1], 22.988506, 1e-5);
    assert_near(u[2], 100.0, 1e-12);
    assert_int_equal(focus[1], 7);
    assert_int_equal(focus[2], CONTROLLER_NO_FOCUS);
    /* jad_u_min_kmh 30: it would arrive too early; the next (cell 5) at 30.971 */
    set_controller_key(&p, "jad_u_min_kmh", 30.0);
    assert_int_equal(step_once(&p, u, focus), 1);
    assert_near(u[1], 100.0, 1e-12);
    assert_near(u[2], 30.971129, 1e-5);
    assert_int_equal(focus[1], CONTROLLER_NO_FOCUS);
    assert_int_equal(focus[2], 7);
    /* 35: both too early: the nearest thins at 35 */
    set_controller_key(&p, "jad_u_min_kmh", 35.0);
    assert_int_equal(step_once(&p, u, focus), 1);
    assert_near(u[1], 35.0, 1e-12);
    assert_near(u[2], 100.0, 1e-12);
}

/* ---- an isolated wave on the CTM plant -------------------------------- */

struct run_tables {
    char dir[512], cavs[600], waves[600];
};

/* Run case full with jad on draw `seed` of the paper's scenario with one
 * wave, writing cavs.csv and waves.csv into a temporary directory. */
static void run_isolated(uint64_t seed, struct run_tables *rt)
{
    struct params p;
    paper_fd(&p);
    p.waves_min = p.waves_max = 1;
    snprintf(p.controller, sizeof p.controller, "jad");
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    assert_int_equal(temp_dir(rt->dir, sizeof rt->dir, "jad"), 0);
    snprintf(rt->cavs, sizeof rt->cavs, "%s/cavs.csv", rt->dir);
    snprintf(rt->waves, sizeof rt->waves, "%s/waves.csv", rt->dir);
    struct csv_writer cw, ww;
    assert_int_equal(csv_writer_open(&cw, rt->cavs, "w", &d), CAV_OK);
    assert_int_equal(csv_writer_open(&ww, rt->waves, "w", &d), CAV_OK);
    static const char *const ch[] = {"t_s",   "id",    "type",    "y_km",
                                     "v_kmh", "u_kmh", "sensing", NULL};
    static const char *const wh[] = {"t_s",     "wave",  "tail_cell", "head_cell",
                                     "head_km", "rho_c", "source",    NULL};
    csv_header(&cw, ch);
    csv_header(&ww, wh);
    struct run_outputs out = {NULL, NULL, &cw, &ww};
    struct step_sink sink = run_outputs_sink(&out);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
    struct run_result res;
    assert_int_equal(experiment_run(&p, &dr, CASE_FULL, &plant_ctm_factory, &sink, &res, &d),
                     CAV_OK);
    draw_release(&dr);
    assert_int_equal(csv_writer_close(&cw, &d), CAV_OK);
    assert_int_equal(csv_writer_close(&ww, &d), CAV_OK);
}

static double cell(const struct csv_table *t, long r, const char *name)
{
    double v;
    struct diag d;
    assert_int_equal(csv_table_number(t, r, csv_table_column(t, name), "t", &v, &d), CAV_OK);
    return v;
}

/* The plant's wave: when it was last there and its head then. */
static void plant_wave_end(const struct csv_table *w, double *t_gone, double *x_gone)
{
    int src = csv_table_column(w, "source");
    *t_gone = -1.0;
    for (long r = 0; r < w->n_rows; r++)
        if (strcmp(csv_table_get(w, r, src), "plant") == 0) {
            *t_gone = cell(w, r, "t_s");
            *x_gone = cell(w, r, "head_km");
        }
    assert_true(*t_gone > 0.0);
}

/* The absorber: the actuator commanded below V at the most steps of the
 * 120 s before t_gone (one commanded for a step or two as the tracker lets
 * the last of the jam go is not it); and when it first reached x_gone. */
static double absorber_arrival(const struct csv_table *c, double t_gone, double x_gone)
{
    int type = csv_table_column(c, "type");
    int steps[512] = {0};
    double absorber = -1.0;
    for (long r = 0; r < c->n_rows; r++) {
        double t = cell(c, r, "t_s"), id = cell(c, r, "id");
        if (strcmp(csv_table_get(c, r, type), "actuator") != 0 || !(cell(c, r, "u_kmh") < 99.9) ||
            t > t_gone || t < t_gone - 120.0 || id >= 512)
            continue;
        if (++steps[(int)id] > (absorber >= 0.0 ? steps[(int)absorber] : 0))
            absorber = id;
    }
    assert_true(absorber >= 0.0);
    for (long r = 0; r < c->n_rows; r++)
        if (cell(c, r, "id") == absorber && cell(c, r, "y_km") >= x_gone)
            return cell(c, r, "t_s");
    fail_msg("the absorber never reached the place the jam vanished");
    return -1.0;
}

/*
 * The absorber reaches the place where the plant's jam vanished just after
 * it vanished: 0 <= t_arrive - t_gone <= 40 s.  Why 40 s: the plant calls
 * a wave gone when no cell behind its head cell is above the jam threshold,
 * so up to one cell (0.1 km) of jam is left to close at s2 - lambda =
 * 17.9 km/h, 20 s; and jad places the tail at the upstream edge of its
 * tail cell, one more cell of the same, 20 s.  Arriving earlier would mean
 * driving into a jam that is still there.
 */
static void isolated_wave_is_met_as_it_vanishes(void **state)
{
    (void)state;
    const uint64_t seeds[] = {1, 2, 3};
    for (size_t s = 0; s < sizeof seeds / sizeof seeds[0]; s++) {
        struct run_tables rt;
        run_isolated(seeds[s], &rt);
        struct csv_table c, w;
        struct diag d;
        assert_int_equal(csv_read_table(&c, rt.cavs, false, &d), CAV_OK);
        assert_int_equal(csv_read_table(&w, rt.waves, false, &d), CAV_OK);
        double t_gone, x_gone;
        plant_wave_end(&w, &t_gone, &x_gone);
        assert_true(x_gone > 0.5); /* vanished on the road, not off its upstream end */
        double t_arrive = absorber_arrival(&c, t_gone, x_gone);
        print_message("seed %llu: jam gone at %.1f s (%.3f km), absorber there at %.1f s\n",
                      (unsigned long long)seeds[s], t_gone, x_gone, t_arrive);
        assert_true(t_arrive - t_gone >= 0.0);
        assert_true(t_arrive - t_gone <= 40.0);
        csv_table_free(&c);
        csv_table_free(&w);
        assert_int_equal(remove_tree(rt.dir), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shock_speeds_by_hand),
        cmocka_unit_test(meeting_by_hand),
        cmocka_unit_test(vanishing_by_itself_needs_no_one),
        cmocka_unit_test(growing_jam_never_vanishes),
        cmocka_unit_test(step_takes_the_nearest_that_can_arrive),
        cmocka_unit_test(isolated_wave_is_met_as_it_vanishes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
