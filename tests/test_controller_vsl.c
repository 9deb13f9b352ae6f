/*
 * test_controller_vsl.c - the controller vsl (SPECIALIST) and the sensing
 * case detectors: the states and fronts worked out by hand on the paper's
 * FD, an isolated wave on the CTM resolved with no jam released from the
 * limited zone, and the detectors' cells and messages.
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
#include "core/ctm.h"
#include "core/params.h"
#include "estimation/observer.h"
#include "estimation/sensing.h"
#include "estimation/tracker.h"
#include "estimation/trigger.h"
#include "experiment/experiment.h"
#include "plant/plant.h"
#include "plant/plant_ctm.h"

/* The paper's scenario without randomness, one hour. */
static void plain_params(struct params *p)
{
    struct diag d;
    setup_params(p);
    p->inflow_spread = 0.0;
    p->rho0_spread = 0.0;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

/*
 * By hand on V = 100, W = 50, sigma = 40, P = 120, alpha = 0.25, v_lim = 60:
 * state 1 rho 32, q 3200 (free branch); 2 rho 110, q = 50 (120 - 110) = 500;
 * 4 rho = 0.5 (90 - 27.5) = 31.25, q 3125; 3 rho 32, q = 60 * 32 = 1920;
 * 5 rho = 19.2, q 1920.  Fronts: s12 = 2700 / -78 = -34.615 (the tail
 * outruns the head: the uncontrolled jam grows), s24 = -2625 / 78.75 =
 * -33.333 (lambda_d), s23 = -1420 / 78 = -18.205, s25 = -1420 / 90.8 =
 * -15.639.  A 0.5 km jam is gone after 0.5 / (33.333 - 18.205) = 0.03305 h
 * (119 s) and needs a zone of 0.03305 (60 + 18.205) = 2.585 km.
 */
static void fronts_by_hand(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    struct vsl_fronts f;
    const struct controller_ops *ops = &controller_vsl_ops;
    assert_near(controller_key_get(&p, ops, 0), 60.0, 1e-12); /* vsl_speed_kmh's default */
    controller_vsl_fronts(&p, controller_key_get(&p, ops, 0), 32.0, 110.0, 0.5, &f);
    assert_near(f.q1, 3200.0, 1e-9);
    assert_near(f.q2, 500.0, 1e-9);
    assert_near(f.rho4, 31.25, 1e-9);
    assert_near(f.q4, 3125.0, 1e-9);
    assert_near(f.rho3, 32.0, 1e-12);
    assert_near(f.q3, 1920.0, 1e-9);
    assert_near(f.rho5, 19.2, 1e-12);
    assert_near(f.s12, -34.615384615, 1e-6);
    assert_near(f.s24, -33.333333333, 1e-6);
    assert_near(f.s24, params_lambda_d(&p), 1e-9);
    assert_near(f.s23, -18.205128205, 1e-6);
    assert_near(f.s25, -15.638766520, 1e-6);
    assert_near(f.s_tail, f.s23, 1e-12);
    assert_true(f.resolvable);
    assert_near(f.t_resolve_h, 0.5 / (100.0 / 3.0 - 1420.0 / 78.0), 1e-12);
    assert_near(f.t_resolve_h * 3600.0, 118.98, 0.01);
    assert_near(f.zone_km, 2.5848, 1e-3);
    /* no limit (v_lim = V): state 3 is state 1, the tail outruns the head */
    controller_vsl_fronts(&p, p.v_kmh, 32.0, 110.0, 0.5, &f);
    assert_false(f.resolvable);
    assert_true(isinf(f.t_resolve_h));
    /* congested upstream (rho1 > sigma): not SPECIALIST's case */
    controller_vsl_fronts(&p, 60.0, 45.0, 110.0, 0.5, &f);
    assert_false(f.resolvable);
}

/* One wave entering at 600 s (spill 60 s, rho_c 110), inflow 3200, rho0 32. */
static void isolated_draw(struct test_draw *t, const struct params *p)
{
    const struct draw_wave wave = {600.0, 60.0, 110.0};
    make_draw(t, p, 1, 32.0, 3200.0, &wave, NULL, 0);
}

struct wave_run {
    double tts_veh_h;
    bool dissipated;     /* the plant's wave ended by dissipation */
    double end_s;        /* when it ended (-1: never) */
    double zone_up_km;   /* the most upstream sign start that showed a limit (l: none) */
    double rho_upstream; /* the densest cell upstream of the zone, ever */
    double rho_after;    /* the densest cell anywhere after the wave ended */
    double conservation; /* |vehicles at the start + in - out - on the road at the end| */
};

/* Run the CTM plant on the isolated wave with the controller vsl (or none)
 * closed on the truth (every cell measured): what the limits can do. */
static void run_wave(const struct params *p, bool control, struct wave_run *r)
{
    struct test_draw t;
    isolated_draw(&t, p);
    struct plant plant;
    struct diag d;
    assert_int_equal(plant_ctm_open(NULL, p, &t.dr, NULL, &plant, &d), CAV_OK);
    struct plant_ctm *pc = plant.impl;
    double start_veh = ctm_vehicles(&pc->road, p);
    void *st = NULL;
    assert_int_equal(fixture_open(&controller_vsl_ops, p, &t.dr, &st, &d), CAV_OK);
    static bool measured[PARAMS_MAX_CELLS];
    for (int i = 0; i < p->n_cells; i++)
        measured[i] = true;
    struct tracker tr;
    tracker_init(&tr);
    *r = (struct wave_run){0.0, false, -1.0, p->road_km, 0.0, 0.0, 0.0};
    for (int step = 0; step < p->n_steps; step++) {
        struct plant_view v;
        assert_int_equal(plant.ops->observe(plant.impl, &v, &d), CAV_OK);
        tracker_update(&tr, p, v.rho, measured, v.speed, NULL, 0);
        struct plant_command cmd = {0, NULL, NULL, NULL, 0, NULL};
        if (control) {
            struct controller_input in = {v.cavs, 0, v.rho, measured, &tr, step * p->step_s, NULL};
            controller_vsl_ops.step(st, &in, NULL, NULL);
            cmd.limit_kmh = controller_vsl_ops.signs(st, &cmd.n_signs);
            for (int k = 0; k < cmd.n_signs; k++)
                if (cmd.limit_kmh[k] < p->v_kmh && k * p->vsl_sign_spacing_km < r->zone_up_km)
                    r->zone_up_km = k * p->vsl_sign_spacing_km;
        }
        for (int i = 0; i < p->n_cells; i++) {
            if ((i + 1) * p->cell_km <= r->zone_up_km && v.rho[i] > r->rho_upstream)
                r->rho_upstream = v.rho[i];
            /* a minute after the plant retired the wave: its last head
               cell, still partly jammed when retired, has drained */
            const struct wave_truth *w = &pc->waves.w[0];
            if (w->phase == WAVE_GONE && step * p->step_s >= w->end_s + 60.0 &&
                v.rho[i] > r->rho_after)
                r->rho_after = v.rho[i];
        }
        assert_int_equal(plant.ops->command(plant.impl, &cmd, &d), CAV_OK);
        assert_int_equal(plant.ops->advance(plant.impl, &d), CAV_OK);
        tracker_predict(&tr, p);
    }
    r->tts_veh_h = pc->tts_veh_h;
    r->dissipated = pc->waves.w[0].dissipated;
    r->end_s = pc->waves.w[0].end_s;
    r->conservation =
        fabs(start_veh + pc->road.entered - pc->road.left - ctm_vehicles(&pc->road, p));
    controller_vsl_ops.close(st);
    plant.ops->destroy(plant.impl);
}

/*
 * Without control the wave crosses the whole segment (its tail outruns its
 * head, s12 < s24) and ends only at x = 0; with vsl it is dissolved inside the
 * segment, TTS falls, no cell upstream of the zone ever reaches the jam
 * threshold (halfway from sigma to rho_c: 75 veh/km), none anywhere does
 * from a minute after the wave is gone, and vehicles are conserved.
 */
static void ctm_isolated_wave_resolved(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    struct wave_run none, vsl;
    run_wave(&p, false, &none);
    run_wave(&p, true, &vsl);
    /* uncontrolled, the wave crosses the segment: 5 km at 33.3 km/h, 540 s
       after its head entered at 660 s, it ends at x = 0 */
    assert_true(none.end_s > 1150.0);
    assert_true(vsl.dissipated);
    assert_true(vsl.end_s > 660.0 && vsl.end_s < 1000.0);
    assert_true(vsl.zone_up_km < p.road_km); /* a zone was shown */
    assert_true(vsl.rho_upstream < 75.0);
    assert_true(vsl.rho_after < 75.0);
    assert_true(vsl.tts_veh_h < none.tts_veh_h);
    assert_true(vsl.conservation < 1e-6);
    assert_true(none.conservation < 1e-6);
    printf("# vsl: wave gone at %.0f s (none: %.0f s), zone from %.1f km, TTS %.2f vs %.2f veh h\n",
           vsl.end_s, none.end_s, vsl.zone_up_km, vsl.tts_veh_h, none.tts_veh_h);
}

/* A limit caps U_i in its sign's cells only, and a limit >= V is none. */
static void ctm_limit_caps_cells(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    struct ctm_state s;
    assert_int_equal(ctm_init(&s, &p), CAV_OK);
    int n = params_n_signs(&p);
    assert_int_equal(n, 10);
    double lim[10];
    for (int k = 0; k < n; k++)
        lim[k] = k == 3 ? 60.0 : 120.0;
    ctm_limit_speeds(&s, &p, n, lim);
    for (int i = 0; i < p.n_cells; i++)
        assert_near(s.u_free[i], i >= 15 && i < 20 ? 60.0 : 100.0, 1e-12);
    ctm_release(&s);
}

/* Detectors at (k + 1/2) s: s = 0.5 km on 0.1 km cells gives cells 2, 7, ...,
 * 47; s = 0.3 km gives x = 0.15 .. 4.95, 17 of them. */
static void detector_cells(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    int cells[PARAMS_MAX_CELLS];
    assert_int_equal(trigger_detector_cells(&p, cells), 10);
    for (int k = 0; k < 10; k++)
        assert_int_equal(cells[k], 5 * k + 2);
    p.detector_spacing_km = 0.3;
    assert_int_equal(trigger_detector_cells(&p, cells), 17);
    assert_int_equal(cells[0], 1);
    assert_int_equal(cells[16], 49);
    p.detector_spacing_km = 12.0; /* the first at 6 km, beyond the road: none */
    assert_int_equal(trigger_detector_cells(&p, cells), 0);
}

/* Through the channel: only the detectors' cells are measured, one message
 * each, and no CAV reports. */
static void detectors_through_channel(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    p.noise = 0.01;
    struct test_draw t;
    const double y[2] = {3.0, 1.0};
    make_draw(&t, &p, 1, 32.0, 3200.0, NULL, y, 2);
    struct sensing *sn = NULL;
    struct diag d;
    assert_int_equal(sensing_open(&sn, &p, &t.dr, "ctm", &d), CAV_OK);
    assert_non_null(sn);
    struct observer o;
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    double rho[PARAMS_MAX_CELLS], speed[PARAMS_MAX_CELLS];
    for (int i = 0; i < p.n_cells; i++)
        rho[i] = 50.0, speed[i] = 80.0;
    struct plant_cav cavs[2] = {{0, CAV_ACTUATOR, 3.0, 100.0, INFINITY, NAN},
                                {1, CAV_PROBE, 1.0, 100.0, INFINITY, NAN}};
    struct plant_view v = {0};
    v.n_cells = p.n_cells, v.rho = rho, v.speed = speed, v.n_cavs = 2, v.cavs = cavs;
    bool sensing[2] = {true, true};
    assert_int_equal(sensing_step(sn, CASE_DETECTORS, &p, &v, &o, sensing), 10);
    assert_false(sensing[0]);
    assert_false(sensing[1]);
    for (int i = 0; i < p.n_cells; i++)
        assert_int_equal(o.measured[i], i % 5 == 2);
    observer_release(&o);
    sensing_free(sn);
}

/* The loop: case detectors sends one message per detector per step (10 a
 * step here), and with vsl it beats no control on the isolated wave. */
static void detectors_vsl_in_the_loop(void **state)
{
    (void)state;
    struct params p;
    plain_params(&p);
    snprintf(p.controller, sizeof p.controller, "%s", "vsl");
    struct test_draw t;
    isolated_draw(&t, &p);
    struct run_result none, det;
    struct diag d;
    assert_int_equal(experiment_run(&p, &t.dr, CASE_NONE, &plant_ctm_factory, NULL, &none, &d),
                     CAV_OK);
    assert_int_equal(experiment_run(&p, &t.dr, CASE_DETECTORS, &plant_ctm_factory, NULL, &det, &d),
                     CAV_OK);
    assert_int_equal(none.messages, 0);
    assert_int_equal(det.messages, 10 * p.n_steps);
    assert_true(det.tts_veh_h < none.tts_veh_h);
    printf("# detectors + vsl: TTS %.2f vs none %.2f veh h\n", det.tts_veh_h, none.tts_veh_h);
    assert_string_equal(control_case_name(CASE_DETECTORS), "detectors");
    assert_int_equal(control_case_parse("detectors"), CASE_DETECTORS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fronts_by_hand),
        cmocka_unit_test(ctm_isolated_wave_resolved),
        cmocka_unit_test(ctm_limit_caps_cells),
        cmocka_unit_test(detector_cells),
        cmocka_unit_test(detectors_through_channel),
        cmocka_unit_test(detectors_vsl_in_the_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
