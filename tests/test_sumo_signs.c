/*
 * test_sumo_signs.c - the SUMO plant's speed-limit signs (controller vsl;
 * docs/SUMO.md, docs/MODEL.md section 15): the network's sign count is the
 * controller's (params_n_signs) for exact and inexact spacings, a corridor
 * with signs is refused at the plant's open before any network is built,
 * and on real SUMO (libsumo) a run on the network with one edge per sign
 * accounts for every vehicle at every step (none lost at the sign
 * boundaries) while a sign's limit sets the mean speed of its stretch to
 * V_net - c (V_net - v_lim).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "testutil.h"

#include "core/corridor.h"
#include "plant/plant_sumo.h"
#include "plant/sumo_net.h"

/* ceil(L / s) with the controller's tolerance: 5 / 0.5 is 10 exactly (not
 * 11 from rounding), 5 / 0.3 = 16.7 is 17, a spacing over L is 1. */
static void sign_count_is_the_controllers(void **state)
{
    (void)state;
    static const struct {
        double road_km, sign_km;
        int n;
    } c[] = {{5.0, 0.5, 10}, {5.0, 0.3, 17}, {4.0, 0.5, 8},
             {5.0, 0.7, 8},  {3.0, 0.1, 30}, {2.0, 5.0, 1}};
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        struct params p;
        params_default(&p);
        p.road_km = c[k].road_km;
        p.vsl_sign_spacing_km = c[k].sign_km;
        assert_int_equal(sumo_net_n_signs(c[k].road_km, c[k].sign_km), c[k].n);
        assert_int_equal(params_n_signs(&p), c[k].n);
    }
    char id[16];
    sumo_net_sign_edge(7, id, sizeof id);
    assert_string_equal(id, "main7");
}

/* 5 km, three lanes, an on-ramp at 3.05 km (a corridor). */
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
    p->n_section_km = p->n_section_lanes = 1;
    p->section_km[0] = 0.0;
    p->section_lanes[0] = 3.0;
    p->n_onramp_km = 1;
    p->onramp_km[0] = 3.05;
    p->n_onramp_vehh = 1;
    p->onramp_vehh[0] = 600.0;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(corridor_check(p, p->n_cells, &d), CAV_OK);
}

static void options(struct sumo_options *o, const char *net_dir)
{
    const char *b = getenv("BUILD");
    sumo_options_default(o);
    o->backend = SUMO_BACKEND_LIBSUMO;
    if (net_dir)
        snprintf(o->net_path, sizeof o->net_path, "%s/freeway.net.xml", net_dir);
    else
        snprintf(o->net_path, sizeof o->net_path, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
    snprintf(o->vtypes_path, sizeof o->vtypes_path, "%s/sumo/vtypes.add.xml",
             b && *b ? b : "build");
}

/* Signs on a corridor: the check refuses (field controller), the corridor
 * without signs and the paper's road with signs pass; the plant's open
 * refuses it too, and builds no network in the network's directory. */
static void corridor_with_signs_refused(void **state)
{
    (void)state;
    struct params p, road;
    corridor_params(&p);
    snprintf(p.controller, sizeof p.controller, "vsl");
    params_default(&road);
    struct diag d;
    assert_int_equal(plant_sumo_check_signs(&p, true, &d), CAV_EINVAL);
    assert_string_equal(d.field, "controller");
    assert_non_null(strstr(d.reason, "'vsl' shows speed-limit signs"));
    assert_int_equal(plant_sumo_check_signs(&p, false, &d), CAV_OK);
    assert_int_equal(plant_sumo_check_signs(&road, true, &d), CAV_OK);
    char dir[256];
    assert_int_equal(temp_dir(dir, sizeof dir, "sumosigns"), 0);
    struct sumo_options o;
    options(&o, NULL);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "cp '%s' '%s/'", o.net_path, dir); /* the default network */
    assert_int_equal(system(cmd), 0);
    options(&o, dir);
    struct plant_factory pf;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    const struct plant_needs signs = {false, true}; /* the run of a controller with signs */
    struct test_draw t;
    make_draw(&t, &p, 1, 20.0, 3000.0, NULL, NULL, 0);
    struct plant pl;
    assert_int_equal(pf.open(pf.ctx, &p, &t.dr, &signs, &pl, &d), CAV_EINVAL);
    assert_string_equal(d.field, "controller");
    snprintf(cmd, sizeof cmd, "test \"$(ls -A '%s')\" = freeway.net.xml", dir);
    assert_int_equal(system(cmd), 0); /* nothing built beside it */
    plant_sumo_factory_release(&pf);
    remove_tree(dir);
}

/* The mean of the non-empty cells' speeds of cells [a, b) over the views. */
struct speed_sum {
    double sum;
    long n;
};
static void add_speeds(struct speed_sum *s, const struct plant_view *v, int a, int b)
{
    for (int i = a; i < b; i++)
        if (!isnan(v->speed[i])) {
            s->sum += v->speed[i];
            s->n++;
        }
}

/*
 * 0.15 h on SUMO with signs every 0.5 km (10 edges), 1500 veh/h, 10 veh/km
 * at t = 0, no wave: free traffic.  Sign 5 (2.5-3.0 km) shows 60 km/h from
 * the start, compliance c.  At every step: vehicles on the signs' edges =
 * the cells' densities summed (the plant reads every edge), in = out + on
 * the road exactly, and every vehicle SUMO runs is on a sign edge or
 * beyond (no internal lane to hide in).  From 120 s on (the first vehicles
 * of t = 0 upstream of the sign have reached it), the mean speed of cells
 * 26-28 (2.6-2.9 km, away from the edge's ends) is V_net - c (V_net - 60)
 * with V_net = 100 km/h: the vehicles' speed factors average 1 (speedDev
 * 0.05), and Krauss's dawdling (sigma 0.5, accel 2.6 m/s^2, step 0.6 s)
 * costs at most sigma accel step = 0.78 m/s = 2.8 km/h; hence the band
 * [v - 2.8 - 2, v + 2] km/h, 2 km/h for the factors' sample mean.  Cells
 * 11-13 (sign 2, no limit) stay at about V_net by the same band.
 */
static void signs_run(double compliance, double *limited_kmh, double *free_kmh)
{
    struct params p;
    params_default(&p);
    p.duration_h = 0.15;
    p.wave_start_max_h = 0.1;
    const struct plant_needs signs = {false, true}; /* the run of a controller with signs */
    p.vsl_compliance = compliance;
    snprintf(p.controller, sizeof p.controller, "vsl");
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    int n_signs = params_n_signs(&p);
    assert_int_equal(n_signs, 10);
    struct test_draw t;
    make_draw(&t, &p, 5, 10.0, 1500.0, NULL, NULL, 0);
    struct sumo_options o;
    options(&o, NULL);
    struct plant_factory pf;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, &p, &t.dr, &signs, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    double limit[10];
    for (int k = 0; k < n_signs; k++)
        limit[k] = k == 5 ? 60.0 : p.v_kmh;
    const struct plant_command cmd = {0, NULL, NULL, NULL, n_signs, limit};
    struct plant_view v;
    struct plant_sumo_counts c;
    assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
    assert_int_equal(plant_sumo_counts(pl.impl, &c, &d), CAV_OK);
    int n0 = c.on_main;
    assert_true(n0 > 0);
    struct speed_sum lim = {0.0, 0}, fr = {0.0, 0};
    for (int k = 1; k <= p.n_steps; k++) {
        assert_int_equal(pl.ops->command(pl.impl, &cmd, &d), CAV_OK);
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        assert_int_equal(plant_sumo_counts(pl.impl, &c, &d), CAV_OK);
        double on = 0.0;
        for (int i = 0; i < v.n_cells; i++)
            on += v.rho[i] * p.cell_km;
        assert_true(fabs(on - c.on_main) < 1e-9);
        assert_int_equal(n0 + (int)v.entered_veh, (int)v.left_veh + c.on_main);
        int running = c.added - c.pending - c.not_due - c.arrived;
        assert_int_equal(running, c.on_main + c.on_rest);
        if (k * p.step_s >= 120.0) {
            add_speeds(&lim, &v, 26, 29);
            add_speeds(&fr, &v, 11, 14);
        }
    }
    assert_true(lim.n > 100 && fr.n > 100);
    *limited_kmh = lim.sum / (double)lim.n;
    *free_kmh = fr.sum / (double)fr.n;
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

static void limit_sets_the_stretchs_speed(void **state)
{
    (void)state;
    static const double cs[] = {1.0, 0.5};
    for (int k = 0; k < 2; k++) {
        double lim, fr;
        signs_run(cs[k], &lim, &fr);
        double want = 100.0 - cs[k] * (100.0 - 60.0);
        printf("# compliance %.1f: %.2f km/h in the limited stretch (want %.1f), %.2f free\n",
               cs[k], lim, want, fr);
        assert_true(lim >= want - 4.8 && lim <= want + 2.0);
        assert_true(fr >= 100.0 - 4.8 && fr <= 100.0 + 2.0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sign_count_is_the_controllers),
        cmocka_unit_test(corridor_with_signs_refused),
        cmocka_unit_test(limit_sets_the_stretchs_speed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
