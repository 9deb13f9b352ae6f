/*
 * test_sumo_plant.c - the SUMO plant on real SUMO, with both backends.
 *
 * Short runs on the real network (build/sumo, or $BUILD/sumo): vehicles are
 * conserved against SUMO's own counts; a held actuator passes about
 * V (sigma - sigma_b) and queues traffic behind it; a wave from downstream
 * shows in the binned densities and its head moves upstream at the
 * kinematic speed lambda_d; a missing or broken network and a SUMO killed
 * mid-run give clear errors.  Expected values come from the draw (counts)
 * and the CTM kinematics (params_lambda_d, V (sigma - sigma_b)), with
 * tolerances for microscopic noise.  About 20-30 s in all.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "plant/plant_sumo.h"
#include "plant/sumo_shim.h"
#include "testutil.h"

static char net_path[400], vtypes_path[400];

static void find_net(void)
{
    const char *b = getenv("BUILD");
    snprintf(net_path, sizeof net_path, "%s/sumo/freeway.net.xml", b && *b ? b : "build");
    snprintf(vtypes_path, sizeof vtypes_path, "%s/sumo/vtypes.add.xml", b && *b ? b : "build");
}

static void options(struct sumo_options *o, enum sumo_backend b)
{
    sumo_options_default(o);
    o->backend = b;
    snprintf(o->net_path, sizeof o->net_path, "%s", net_path);
}

static void short_params(struct params *p, double hours)
{
    params_default(p);
    p->duration_h = hours;
    p->wave_start_max_h = hours / 2;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

/* testutil's hand-made draw with, when n_waves is 1, a 115 veh/km wave at
 * 60 s spilling 60 s, and n_cavs (0 or 1) actuators at cav_y0_km. */
static void sumo_draw(struct test_draw *t, const struct params *p, double rho0, double inflow,
                      int n_waves, int n_cavs, double cav_y0_km)
{
    const struct draw_wave wave = {60.0, 60.0, 115.0};
    make_draw(t, p, 99, rho0, inflow, n_waves ? &wave : NULL, &cav_y0_km, n_cavs);
}

static double vehicles_on(const struct plant_view *v, const struct params *p)
{
    double n = 0;
    for (int i = 0; i < v->n_cells; i++)
        n += v->rho[i] * p->cell_km;
    return n;
}

/* ---- the two ways of reading see the same road ----------------------------- */

/*
 * One draw, run twice over TraCI: once read with the edge context
 * subscription, once with vehicle ids + getters.  Reading does not change
 * the simulation, so every view must be the same, cell by cell and CAV by
 * CAV: densities and speeds to the bit (the same doubles cross the socket);
 * positions to 1e-9 m, as the context read of a straight road takes them
 * from x = x0 + lane position (x0 = 500 m), which rounds to ~2e-13 m.  A
 * third run reads the same road with main's lanes drawn through a midpoint
 * (bent_net), where the context read asks the lane ids instead: the same
 * to the bit.  And libsumo's context read (a standing subscription, where
 * traci's is a one-shot) of the straight road sees what traci's getters do.
 */
static void run_views(enum sumo_backend b, int method, const char *net, const struct params *p,
                      const struct draw *dr, double *rho, double *cav_y, double *cav_v, int *n_cavs)
{
    struct sumo_options o;
    options(&o, b);
    o.read_method = method;
    if (net) {
        snprintf(o.net_path, sizeof o.net_path, "%s", net);
        snprintf(o.vtypes_path, sizeof o.vtypes_path, "%s", vtypes_path);
    }
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, p, dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    struct plant_view v;
    for (int k = 0; k < p->n_steps; k++) {
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        memcpy(rho + (size_t)k * p->n_cells, v.rho, (size_t)p->n_cells * sizeof *rho);
        n_cavs[k] = v.n_cavs;
        for (int c = 0; c < v.n_cavs && c < 64; c++)
            cav_y[k * 64 + c] = v.cavs[c].y_km, cav_v[k * 64 + c] = v.cavs[c].v_kmh;
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    }
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

/* net_path with each lane of main drawn as two collinear segments: the
 * same road, which the context read no longer takes for straight; in a
 * directory of its own (dir), so that two suites at once never share it. */
static void bent_net(char *dir, size_t dsize, char *out, size_t size)
{
    assert_int_equal(temp_dir(dir, dsize, "bent"), 0);
    snprintf(out, size, "%s/bent.net.xml", dir);
    FILE *in = fopen(net_path, "r"), *w = fopen(out, "w");
    assert_true(in && w);
    char line[4096];
    int bent = 0;
    while (fgets(line, sizeof line, in)) {
        char *sh = strstr(line, " shape=\"");
        double x0, y0, x1, y1;
        if (strstr(line, "<lane id=\"main_") && sh &&
            sscanf(sh, " shape=\"%lf,%lf %lf,%lf\"", &x0, &y0, &x1, &y1) == 4) {
            char *rest = strchr(sh + 8, '"');
            fprintf(w, "%.*s shape=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f%s", (int)(sh - line), line, x0,
                    y0, (x0 + x1) / 2, y0, x1, y1, rest);
            bent++;
        } else {
            fputs(line, w);
        }
    }
    assert_int_equal(bent, 2);
    fclose(in);
    assert_int_equal(fclose(w), 0);
}

static void test_read_methods_agree(void **state)
{
    (void)state;
    struct params p;
    short_params(&p, 0.05);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, draw_run_seed(p.seed, 3)), CAV_OK);
    size_t cells = (size_t)p.n_steps * p.n_cells, slots = (size_t)p.n_steps * 64;
    double *rho_a = calloc(cells, sizeof *rho_a), *rho_b = calloc(cells, sizeof *rho_b);
    double *y_a = calloc(slots, sizeof *y_a), *y_b = calloc(slots, sizeof *y_b);
    double *v_a = calloc(slots, sizeof *v_a), *v_b = calloc(slots, sizeof *v_b);
    int *n_a = calloc((size_t)p.n_steps, sizeof *n_a),
        *n_b = calloc((size_t)p.n_steps, sizeof *n_b);
    assert_true(rho_a && rho_b && y_a && y_b && v_a && v_b && n_a && n_b);
    run_views(SUMO_BACKEND_TRACI, SHIM_READ_GETTERS, NULL, &p, &dr, rho_b, y_b, v_b, n_b);
    const enum sumo_backend straight_by[] = {SUMO_BACKEND_TRACI, SUMO_BACKEND_LIBSUMO};
    for (int k = 0; k < 2; k++) {
        memset(y_a, 0, slots * sizeof *y_a);
        memset(v_a, 0, slots * sizeof *v_a);
        run_views(straight_by[k], SHIM_READ_CONTEXT, NULL, &p, &dr, rho_a, y_a, v_a, n_a);
        assert_memory_equal(rho_a, rho_b, cells * sizeof *rho_a);
        assert_memory_equal(n_a, n_b, (size_t)p.n_steps * sizeof *n_a);
        int moving = 0;
        for (size_t i = 0; i < slots; i++) {
            assert_true(fabs(y_a[i] - y_b[i]) <= 1e-12); /* km */
            assert_true(v_a[i] == v_b[i]);
            moving += v_a[i] > 0.0;
        }
        assert_true(moving > 0); /* there were CAVs, and they moved */
    }
    double on_road = 0.0;
    for (size_t i = 0; i < cells; i++)
        on_road += rho_b[i];
    assert_true(on_road > 0.0); /* the road was not empty */
    char bent_dir[512], bent[600];
    bent_net(bent_dir, sizeof bent_dir, bent, sizeof bent);
    memset(y_a, 0, slots * sizeof *y_a);
    memset(v_a, 0, slots * sizeof *v_a);
    run_views(SUMO_BACKEND_TRACI, SHIM_READ_CONTEXT, bent, &p, &dr, rho_a, y_a, v_a, n_a);
    assert_memory_equal(rho_a, rho_b, cells * sizeof *rho_a);
    assert_memory_equal(n_a, n_b, (size_t)p.n_steps * sizeof *n_a);
    assert_memory_equal(y_a, y_b, slots * sizeof *y_a);
    assert_memory_equal(v_a, v_b, slots * sizeof *v_a);
    assert_int_equal(remove_tree(bent_dir), 0);
    free(rho_a), free(rho_b), free(y_a), free(y_b), free(v_a), free(v_b), free(n_a), free(n_b);
    draw_release(&dr);
}

/* ---- conservation -------------------------------------------------------- */

static void conservation(enum sumo_backend b)
{
    struct params p;
    short_params(&p, 0.1);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, draw_run_seed(p.seed, 3)), CAV_OK);
    struct sumo_options o;
    options(&o, b);
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    int rc = pf.open(pf.ctx, &p, &dr, NULL, &pl, &d);
    if (rc != CAV_OK)
        fail_msg("open: %s", d.reason);

    /* t = 0: the vehicles of rho0 (rounded per cell, carried) are all on main */
    double want0 = 0.0, carry = 0.0;
    for (int i = 0; i < p.n_cells; i++) {
        double w = dr.rho0[i] * p.cell_km + carry;
        double n = floor(w + 0.5);
        carry = w - n;
        want0 += n;
    }
    struct plant_view v;
    assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
    assert_true(fabs(vehicles_on(&v, &p) - want0) < 1e-9);
    double n0 = vehicles_on(&v, &p);
    int cavs_at_0 = 0;
    for (int k = 0; k < dr.n_cavs; k++)
        cavs_at_0 += dr.cav[k].time_s < 0.0;
    assert_int_equal(v.n_cavs, cavs_at_0);

    double tts = 0.0;
    for (int k = 1; k <= p.n_steps; k++) {
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        double n_main = vehicles_on(&v, &p);
        /* the plant's own balance */
        assert_true(fabs(n_main - (n0 + v.entered_veh - v.left_veh)) < 1e-9);
        tts += p.step_s / 3600.0 * (v.queue_veh + n_main);
        assert_true(fabs(tts - v.tts_veh_h) < 1e-9);
        for (int i = 0; i < v.n_cells; i++)
            assert_true(v.rho[i] >= 0.0 && v.rho[i] <= 2.0 / 0.005); /* 2 lanes, 5 m cars */
        for (int c = 1; c < v.n_cavs; c++)
            assert_true(v.cavs[c - 1].y_km >= v.cavs[c].y_km);
        if (k % 25 == 0 || k == p.n_steps) {
            /* against SUMO's counts: every vehicle handed over is on main,
             * beyond it, arrived, or waiting */
            struct plant_sumo_counts c;
            assert_int_equal(plant_sumo_counts(pl.impl, &c, &d), CAV_OK);
            assert_int_equal(c.on_main, (int)floor(n_main + 0.5));
            int inserted = c.added - c.pending - c.not_due;
            assert_int_equal(inserted, (int)floor(n0 + v.entered_veh + 0.5));
            /* left main: beyond it or arrived (internal junction lanes: at most 2 per lane) */
            assert_true(fabs(v.left_veh - (c.on_rest + c.arrived)) <= 4.0);
            /* the queue is SUMO's pending vehicles, up to those due in the last SUMO step */
            assert_true(v.queue_veh >= c.pending - 1e-9);
            assert_true(v.queue_veh <= c.pending + 4.0);
            /* demand: the draw's CAVs by t are part of it */
            int cav_demand = 0;
            for (int q = 0; q < dr.n_cavs; q++)
                cav_demand += dr.cav[q].time_s >= 0.0 && dr.cav[q].time_s <= k * p.step_s;
            assert_true(v.demand_veh >= cav_demand);
        }
    }
    /* about q0 T_sim vehicles arrived (Poisson, 6 sd) */
    double expect = p.q0_vehh * p.duration_h;
    assert_true(fabs(v.demand_veh - expect) < 6.0 * sqrt(expect) + 0.1 * expect);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
    draw_release(&dr);
}

static void test_conservation_libsumo(void **state)
{
    (void)state;
    conservation(SUMO_BACKEND_LIBSUMO);
}

static void test_conservation_traci(void **state)
{
    (void)state;
    conservation(SUMO_BACKEND_TRACI);
}

/* ---- a held actuator is a moving bottleneck ------------------------------ */

static void bottleneck(enum sumo_backend b)
{
    struct params p;
    short_params(&p, 0.1);
    p.gap_km = 1e9; /* the humans are the whole demand */
    struct test_draw t;
    sumo_draw(&t, &p, p.q0_vehh / p.v_kmh, 3800.0, 0, 1, 0.5);
    struct sumo_options o;
    options(&o, b);
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, &p, &t.dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    const double u = 50.0;
    int id = 0;
    bool sensing = true;
    struct plant_command cmd = {1, &id, &u, &sensing, 0, NULL};
    struct plant_view v;
    double ahead = 0, behind = 0, y_first = -1, y_last = -1, t_first = 0, t_last = 0;
    int n = 0;
    for (int k = 0; k < p.n_steps; k++) {
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        if (v.n_cavs == 0)
            break;
        assert_int_equal(v.cavs[0].id, 0);
        assert_int_equal(pl.ops->command(pl.impl, &cmd, &d), CAV_OK);
        double y = v.cavs[0].y_km;
        int iy = (int)floor(y / p.cell_km);
        if (y > 2.0 && y < 4.0) { /* well after the start, before the end */
            double a = 0, bh = 0;
            for (int i = iy + 2; i <= iy + 7; i++)
                a += v.rho[i];
            for (int i = iy - 5; i <= iy - 1; i++)
                bh += v.rho[i];
            ahead += a / 6.0;
            behind += bh / 5.0;
            n++;
            if (y_first < 0) {
                y_first = y;
                t_first = k * p.step_s;
            }
            y_last = y;
            t_last = k * p.step_s;
        }
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    }
    assert_true(n > 20);
    /* it drives at u */
    double speed = (y_last - y_first) / (t_last - t_first) * 3600.0;
    assert_true(fabs(speed - u) < 5.0);
    /* free flow ahead, carrying about V (sigma - sigma_b) with sigma_b = 20
     * (the first default; the calibration measures ~1900 veh/h at 30-50 km/h) */
    double q_ahead = p.v_kmh * ahead / n;
    print_message("  %s: actuator at %.1f km/h, %.0f veh/h ahead, %.1f veh/km behind\n",
                  b == SUMO_BACKEND_TRACI ? "traci" : "libsumo", speed, q_ahead, behind / n);
    assert_true(fabs(q_ahead - p.v_kmh * (p.sigma - 20.0)) < 500.0);
    /* and a queue behind it: denser than the critical density */
    assert_true(behind / n > p.sigma);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

static void test_bottleneck_libsumo(void **state)
{
    (void)state;
    bottleneck(SUMO_BACKEND_LIBSUMO);
}

static void test_bottleneck_traci(void **state)
{
    (void)state;
    bottleneck(SUMO_BACKEND_TRACI);
}

/* ---- a wave from downstream moves upstream at lambda_d ------------------- */

/* Downstream end (km) of the road's downstream-most congested cell (the
 * jam's head); -1 if no cell is congested. */
static double head_km(const struct plant_view *v, const struct params *p, double thr)
{
    int i = v->n_cells - 1;
    while (i >= 0 && v->rho[i] <= thr)
        i--;
    return i < 0 ? -1.0 : (i + 1) * p->cell_km;
}

static void wave(enum sumo_backend b)
{
    struct params p;
    short_params(&p, 0.15);
    p.gap_km = 1e9;
    struct test_draw t;
    sumo_draw(&t, &p, p.q0_vehh / p.v_kmh, p.q0_vehh, 1, 0, 0.0);
    struct sumo_options o;
    options(&o, b);
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    if (pf.open(pf.ctx, &p, &t.dr, NULL, &pl, &d) != CAV_OK)
        fail_msg("open: %s", d.reason);
    double thr = 0.5 * (p.sigma + p.p_jam);
    double release = t.dr.wave[0].start_s + t.dr.wave[0].spill_s;
    double t1 = release + 60.0, t2 = release + 360.0, h1 = -2, h2 = -2;
    bool jam_before = false;
    struct plant_view v;
    for (int k = 0; k <= p.n_steps; k++) {
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        double t_s = k * p.step_s;
        double h = head_km(&v, &p, thr);
        if (t_s < t.dr.wave[0].start_s)
            jam_before |= h > 0;
        if (fabs(t_s - t1) < p.step_s / 2)
            h1 = h;
        if (fabs(t_s - t2) < p.step_s / 2)
            h2 = h;
        if (k < p.n_steps)
            assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    }
    assert_false(jam_before);
    assert_true(h1 > 0 && h2 > 0);
    /* the head leaves x = l at the release and moves at lambda_d (-33 km/h) */
    double lam = params_lambda_d(&p);
    double pred1 = p.road_km + lam * (t1 - release) / 3600.0;
    double pred2 = p.road_km + lam * (t2 - release) / 3600.0;
    assert_true(fabs(h1 - pred1) < 0.4);
    assert_true(fabs(h2 - pred2) < 0.6);
    double speed = (h2 - h1) / (t2 - t1) * 3600.0;
    print_message("  head at %.1f km (kinematics %.2f), %.1f km (%.2f): %.1f km/h\n", h1, pred1, h2,
                  pred2, speed);
    assert_true(speed < 0.0 && fabs(speed - lam) < 0.3 * fabs(lam));
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
}

static void test_wave_libsumo(void **state)
{
    (void)state;
    wave(SUMO_BACKEND_LIBSUMO);
}

static void test_wave_traci(void **state)
{
    (void)state;
    wave(SUMO_BACKEND_TRACI);
}

/* ---- errors ---------------------------------------------------------------- */

static void bad_net(enum sumo_backend b)
{
    struct params p;
    short_params(&p, 0.1);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 5), CAV_OK);
    struct sumo_options o;
    options(&o, b);
    struct plant_factory pf;
    struct diag d;
    struct plant pl;

    /* missing: CAV_EIO naming the path */
    snprintf(o.net_path, sizeof o.net_path, "/nonexistent/dir/freeway.net.xml");
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    diag_clear(&d);
    assert_int_equal(pf.open(pf.ctx, &p, &dr, NULL, &pl, &d), CAV_EIO);
    assert_string_equal(d.file, "/nonexistent/dir/freeway.net.xml");
    plant_sumo_factory_release(&pf);

    /* broken: CAV_EPLANT with SUMO's message naming the file */
    char dir[] = "/tmp/cavsim-test-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char bad[400], vt[400], cmdline[1000];
    snprintf(bad, sizeof bad, "%s/freeway.net.xml", dir);
    snprintf(vt, sizeof vt, "%s/vtypes.add.xml", dir);
    FILE *f = fopen(bad, "w");
    assert_non_null(f);
    fputs("<net version=\"1.9\">\n  <edge id=\"main\"\n", f);
    fclose(f);
    snprintf(cmdline, sizeof cmdline, "cp '%s' '%s'", vtypes_path, vt);
    assert_int_equal(system(cmdline), 0);
    snprintf(o.net_path, sizeof o.net_path, "%s", bad);
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    diag_clear(&d);
    assert_int_equal(pf.open(pf.ctx, &p, &dr, NULL, &pl, &d), CAV_EPLANT);
    print_message("  %s\n", d.reason);
    assert_non_null(strstr(d.reason, bad));
    assert_null(strchr(d.reason, '\n'));
    plant_sumo_factory_release(&pf);
    unlink(bad);
    unlink(vt);
    rmdir(dir);
    draw_release(&dr);
}

static void test_bad_net_libsumo(void **state)
{
    (void)state;
    bad_net(SUMO_BACKEND_LIBSUMO);
}

static void test_bad_net_traci(void **state)
{
    (void)state;
    bad_net(SUMO_BACKEND_TRACI);
}

/* The traci SUMO killed mid-run: CAV_EPLANT saying so, no crash; the
 * factory then starts a fresh SUMO for the next run. */
static void test_traci_killed(void **state)
{
    (void)state;
    struct params p;
    short_params(&p, 0.1);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 6), CAV_OK);
    struct sumo_options o;
    options(&o, SUMO_BACKEND_TRACI);
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    struct plant pl;
    assert_int_equal(pf.open(pf.ctx, &p, &dr, NULL, &pl, &d), CAV_OK);
    for (int k = 0; k < 10; k++)
        assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    long pid = plant_sumo_server_pid(&pf);
    assert_true(pid > 0);
    assert_int_equal(kill((pid_t)pid, SIGKILL), 0);
    int rc = CAV_OK;
    for (int k = 0; k < 5 && rc == CAV_OK; k++)
        rc = pl.ops->advance(pl.impl, &d);
    assert_int_equal(rc, CAV_EPLANT);
    print_message("  %s\n", d.reason);
    assert_non_null(strstr(d.reason, "SUMO"));
    assert_null(strchr(d.reason, '\n'));
    struct plant_view v;
    assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_EPLANT); /* and stays failed */
    pl.ops->observe(pl.impl, &v, &d);
    pl.ops->destroy(pl.impl);
    /* a new run starts a new SUMO */
    assert_int_equal(pf.open(pf.ctx, &p, &dr, NULL, &pl, &d), CAV_OK);
    assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
    assert_true(plant_sumo_server_pid(&pf) != pid);
    pl.ops->destroy(pl.impl);
    plant_sumo_factory_release(&pf);
    draw_release(&dr);
}

/* Sequential runs reuse one SUMO (Simulation.load) and repeat exactly. */
static void test_reload_repeats(void **state)
{
    (void)state;
    struct params p;
    short_params(&p, 0.05);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, draw_run_seed(p.seed, 1)), CAV_OK);
    struct sumo_options o;
    options(&o, SUMO_BACKEND_LIBSUMO);
    struct plant_factory pf;
    struct diag d;
    assert_int_equal(plant_sumo_factory_init(&pf, &o, &d), CAV_OK);
    double tts[2], left[2];
    for (int r = 0; r < 2; r++) {
        struct plant pl;
        assert_int_equal(pf.open(pf.ctx, &p, &dr, NULL, &pl, &d), CAV_OK);
        struct plant_view v;
        for (int k = 0; k < p.n_steps; k++)
            assert_int_equal(pl.ops->advance(pl.impl, &d), CAV_OK);
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        tts[r] = v.tts_veh_h;
        left[r] = v.left_veh;
        pl.ops->destroy(pl.impl);
    }
    assert_true(tts[0] == tts[1]);
    assert_true(left[0] == left[1]);
    plant_sumo_factory_release(&pf);
    draw_release(&dr);
}

int main(void)
{
    find_net();
    if (access(net_path, R_OK) != 0) {
        fprintf(stderr, "test_sumo_plant: %s missing (make builds it)\n", net_path);
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_net_libsumo),      cmocka_unit_test(test_bad_net_traci),
        cmocka_unit_test(test_conservation_libsumo), cmocka_unit_test(test_conservation_traci),
        cmocka_unit_test(test_bottleneck_libsumo),   cmocka_unit_test(test_bottleneck_traci),
        cmocka_unit_test(test_wave_libsumo),         cmocka_unit_test(test_wave_traci),
        cmocka_unit_test(test_traci_killed),         cmocka_unit_test(test_reload_repeats),
        cmocka_unit_test(test_read_methods_agree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
