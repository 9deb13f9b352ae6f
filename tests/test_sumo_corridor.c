/*
 * test_sumo_corridor.c - the SUMO network of a corridor: its pieces,
 * lanes and ramps worked out by hand from the corridor keys, the cache
 * name's hash (geometry keys only), and the built network read back from
 * its .net.xml (lanes of every edge, ramps, connections, no internal lanes),
 * and a run on real SUMO: its vehicle accounting to the vehicle at every
 * step, and the on-ramp's flow against its demand when uncongested.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "testutil.h"

#include "core/corridor.h"
#include "plant/plant_sumo.h"
#include "plant/sumo_corridor.h"

/* 5 km, three lanes, an off-ramp at 1.55 km, an on-ramp at 3.05 km, a
 * 3 -> 2 lane drop at 4 km (as corridor_onramp.ini, with the drop). */
static void corridor_params(struct params *p)
{
    params_default(p);
    p->lanes_ref = 3;
    p->sigma = 60.0;
    p->p_jam = 180.0;
    p->sigma_b = 31.5;
    p->wave_detect_rho = 120.0;
    p->wave_rho_c_min = 150.0;
    p->wave_rho_c_max = 180.0;
    p->q0_vehh = 3000.0;
    p->n_section_km = p->n_section_lanes = 2;
    p->section_km[0] = 0.0;
    p->section_lanes[0] = 3.0;
    p->section_km[1] = 4.0;
    p->section_lanes[1] = 2.0;
    p->n_onramp_km = 1;
    p->onramp_km[0] = 3.05;
    p->n_onramp_vehh = 1;
    p->onramp_vehh[0] = 600.0;
    p->n_offramp_km = p->n_offramp_share = 1;
    p->offramp_km[0] = 1.55;
    p->offramp_share[0] = 0.1;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(corridor_check(p, p->n_cells, &d), CAV_OK);
}

/* Cuts by hand: the off-ramp leaves cell 15 at its downstream edge 1.6 km,
 * the on-ramp joins cell 30 at 3.0 km, its acceleration lane ends 200 m
 * on, the drop at 4.0 km. */
static void layout_by_hand(void **state)
{
    (void)state;
    struct params p;
    corridor_params(&p);
    struct sumo_corridor_layout lay;
    sumo_corridor_layout(&p, &lay);
    static const struct {
        double x0, x1;
        int lanes, acc, on, off;
    } want[] = {
        {0, 1600, 3, 0, -1, 0},     {1600, 3000, 3, 0, -1, -1}, {3000, 3200, 4, 1, 0, -1},
        {3200, 4000, 3, 0, -1, -1}, {4000, 5000, 2, 0, -1, -1},
    };
    assert_int_equal(lay.n, 5);
    for (int k = 0; k < 5; k++) {
        assert_near(lay.piece[k].x0_m, want[k].x0, 1e-9);
        assert_near(lay.piece[k].x1_m, want[k].x1, 1e-9);
        assert_int_equal(lay.piece[k].lanes, want[k].lanes);
        assert_int_equal(lay.piece[k].acc, want[k].acc);
        assert_int_equal(lay.piece[k].on_ramp, want[k].on);
        assert_int_equal(lay.piece[k].off_ramp, want[k].off);
    }
    assert_int_equal(lay.on_piece[0], 2);
    assert_int_equal(lay.off_piece[0], 0);
    assert_int_equal(lay.last_lanes, 2);
    assert_int_equal(sumo_corridor_piece_of(&lay, 3199.9), 2);
    assert_int_equal(sumo_corridor_piece_of(&lay, 3200.0), 3);
    assert_int_equal(sumo_corridor_piece_of(&lay, 6000.0), 4);
    /* an on-ramp 100 m before the drop: its acceleration lane ends there */
    p.onramp_km[0] = 3.95;
    sumo_corridor_layout(&p, &lay);
    assert_int_equal(lay.n, 4); /* cuts 0, 1600, 3900, 4000 */
    assert_near(lay.piece[2].x0_m, 3900.0, 1e-9);
    assert_near(lay.piece[2].x1_m, 4000.0, 1e-9);
    assert_int_equal(lay.piece[2].lanes, 4);
    assert_int_equal(lay.piece[3].lanes, 2);
}

/* The hash follows the geometry, not the demand. */
static void hash_is_geometry_only(void **state)
{
    (void)state;
    struct params p;
    corridor_params(&p);
    unsigned long long h = sumo_corridor_hash(&p);
    p.onramp_vehh[0] = 1800.0;
    p.offramp_share[0] = 0.3;
    p.q0_vehh = 4000.0;
    assert_true(sumo_corridor_hash(&p) == h);
    p.section_lanes[1] = 1.0;
    assert_true(sumo_corridor_hash(&p) != h);
    p.section_lanes[1] = 2.0;
    p.offramp_km[0] = 1.25;
    assert_true(sumo_corridor_hash(&p) != h);
}

static int count(const char *text, const char *s)
{
    int n = 0;
    for (const char *at = strstr(text, s); at; at = strstr(at + 1, s))
        n++;
    return n;
}

/* The built network: every edge with its lanes, the acceleration lane,
 * the connections written, no junction-internal lane. */
static void built_network_has_the_lanes(void **state)
{
    (void)state;
    struct params p;
    corridor_params(&p);
    char dir[256], net[512];
    assert_int_equal(temp_dir(dir, sizeof dir, "sumocorr"), 0);
    snprintf(net, sizeof net, "%s/c.net.xml", dir);
    struct diag d;
    int rc = sumo_corridor_build(&p, net, &d);
    if (rc != CAV_OK)
        fail_msg("build: %s", d.reason);
    FILE *f = fopen(net, "r");
    assert_non_null(f);
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    static const struct {
        const char *edge;
        int lanes;
    } want[] = {{"m0", 3},   {"m1", 3},   {"m2", 4},  {"m3", 3},  {"m4", 2},
                {"gate", 2}, {"exit", 2}, {"on0", 1}, {"off0", 1}};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        char lane[64];
        for (int i = 0; i <= want[k].lanes; i++) {
            snprintf(lane, sizeof lane, "<lane id=\"%s_%d\"", want[k].edge, i);
            assert_int_equal(count(text, lane), i < want[k].lanes ? 1 : 0);
        }
    }
    assert_int_equal(count(text, "acceleration=\"1\""), 1);
    assert_int_equal(count(text, "<lane id=\":"), 0);
    /* connections: 3+1 at the diverge, 3 on, 3 off the acceleration piece
     * (its lane 0 ends), 3 + 1 into it, 2 at the drop, 2 + 2 at the gate */
    assert_int_equal(count(text, "<connection "), 4 + 3 + 3 + 1 + 2 + 2 + 2);
    assert_int_equal(count(text, "<connection from=\"on0\" to=\"m2\" fromLane=\"0\" toLane=\"0\""),
                     1);
    assert_int_equal(count(text, "<connection from=\"m0\" to=\"off0\" fromLane=\"0\" toLane=\"0\""),
                     1);
    /* the drop ends the leftmost lane: m3 lanes 0, 1 go on as m4's, 2 ends */
    assert_int_equal(count(text, "<connection from=\"m3\" to=\"m4\" fromLane=\"2\""), 0);
    assert_int_equal(count(text, "<connection from=\"m3\" to=\"m4\" fromLane=\"1\" toLane=\"1\""),
                     1);
    /* the merge: main lanes 0..2 go on as the acceleration piece's 1..3 */
    assert_int_equal(count(text, "<connection from=\"m1\" to=\"m2\" fromLane=\"0\" toLane=\"1\""),
                     1);
    assert_int_equal(count(text, "<connection from=\"m2\" to=\"m3\" fromLane=\"0\""), 0);
    remove_tree(dir);
}

/* The corridor's vehicles of t = 0 on the road, sum rho_i L lanes_i / lanes_ref. */
static double vehicles_on(const struct plant_view *v, const struct params *p)
{
    double n = 0.0;
    for (int i = 0; i < v->n_cells; i++)
        n += v->rho[i] * p->cell_km * corridor_lanes_factor(p, i);
    return n;
}

/*
 * 0.25 h on SUMO (libsumo): 3000 veh/h on the main line, 600 veh/h on the
 * on-ramp, 10 % off at 1.6 km, the drop at 4 km; no waves.  At every step:
 * in = out + on road + waiting, exact integers (initial + entered at the
 * upstream end + merged from the on-ramp = left downstream + left at the
 * off-ramp + on the main line; due = entered + queued on each side), every
 * vehicle SUMO runs is on the main line, beyond it or on a ramp, the TTS
 * is the sum of T (queues + road).  Over the run, the on-ramp's merged
 * vehicles are its demand up to those still on the ramp edge: 300 m at 25
 * m/s is 12 s of a vehicle every 6 s, 2 on it, a third due inside the
 * last step, so at most 4 short (uncongested: 3600 veh/h a lane downstream
 * carries the 2700 + 600).
 */
static void sumo_accounting_closes(void **state)
{
    (void)state;
    struct params p;
    corridor_params(&p);
    p.duration_h = 0.25;
    p.wave_start_max_h = 0.1;
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct test_draw t;
    make_draw(&t, &p, 7, 20.0, 3000.0, NULL, NULL, 0);
    struct sumo_options o;
    sumo_options_default(&o);
    o.backend = SUMO_BACKEND_LIBSUMO;
    const char *b = getenv("BUILD");
    snprintf(o.net_path, sizeof o.net_path, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
    snprintf(o.vtypes_path, sizeof o.vtypes_path, "%s/sumo/vtypes.add.xml", b && *b ? b : "build");
    struct plant_factory pf;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, &p, &t.dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    struct plant_view v;
    assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
    struct plant_sumo_counts c;
    assert_int_equal(plant_sumo_counts(pl.impl, &c, &d), CAV_OK);
    int n0 = c.on_main;
    assert_true(n0 > 0);
    assert_true(fabs(vehicles_on(&v, &p) - n0) < 1e-9);
    double tts = 0.0;
    for (int k = 1; k <= p.n_steps; k++) {
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        assert_int_equal(plant_sumo_counts(pl.impl, &c, &d), CAV_OK);
        assert_int_equal(v.n_onramps, 1);
        assert_true(fabs(vehicles_on(&v, &p) - c.on_main) < 1e-9);
        /* in = out + on road + waiting, exactly */
        int in = n0 + (int)v.entered_veh + c.ramp_merged;
        assert_int_equal(in, (int)v.left_veh + c.off_left + c.on_main);
        assert_true(v.entered_veh == floor(v.entered_veh) && v.left_veh == floor(v.left_veh));
        assert_int_equal((int)v.demand_veh, (int)v.entered_veh + (int)v.queue_veh);
        assert_int_equal(c.ramp_due, c.ramp_merged + (int)v.ramp_queue_veh);
        /* the on-ramp's waiting vehicles: on its edge or not yet inserted */
        assert_true(v.ramp_queue_veh >= c.on_ramps);
        assert_true(v.ramp_queue_veh <= c.on_ramps + c.pending + 1);
        /* SUMO runs nothing off our edges */
        int running = c.added - c.pending - c.not_due - c.arrived;
        assert_int_equal(running, c.on_main + c.on_rest + c.on_ramps + c.on_offramps);
        tts += p.step_s / 3600.0 * (v.queue_veh + v.ramp_queue_veh + c.on_main);
        assert_true(fabs(tts - v.tts_veh_h) < 1e-9);
    }
    /* the on-ramp's demand: 600 veh/h for 0.25 h, the k-th due at (k + 1) / q */
    assert_int_equal(c.ramp_due, 150);
    assert_true(c.ramp_merged >= c.ramp_due - 4 && c.ramp_merged <= c.ramp_due);
    /* the off-ramp took vehicles, and only the share routed to it (10 % of
     * the humans handed over, all on it or beyond) */
    assert_true(c.off_left > 0);
    assert_true(c.off_left + c.on_offramps <= (int)(0.1 * (v.demand_veh + c.ramp_due)) + 2);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(layout_by_hand),
        cmocka_unit_test(hash_is_geometry_only),
        cmocka_unit_test(built_network_has_the_lanes),
        cmocka_unit_test(sumo_accounting_closes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
