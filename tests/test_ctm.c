/*
 * test_ctm.c - the extended CTM and the CTM plant against conservation and
 * the kinematics of waves and moving bottlenecks.  Expected values are
 * derived in the comments from the model's definitions (docs/MODEL.md).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "testutil.h"

#include "core/draw.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"

static void check_params(struct params *p)
{
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

/* A draw with constant inflow q, uniform density q/V, no CAVs, and one
 * wave (rho_c, starting at t0 s, spilling for tau s) if rho_c > 0. */
static void quiet_draw(struct draw *dr, struct params *p, double q, double rho_c, double t0,
                       double tau)
{
    p->inflow_spread = 0.0;
    p->rho0_spread = 0.0;
    p->q0_vehh = q;
    check_params(p);
    assert_int_equal(draw_make(dr, p, 1), CAV_OK);
    dr->n_cavs = 0;
    dr->n_waves = rho_c > 0.0;
    dr->wave[0] = (struct draw_wave){t0, tau, rho_c};
}

static void command_all(struct plant *pl, const struct plant_view *v, double u)
{
    int id[64];
    double uu[64];
    bool sensing[64];
    int n = v->n_cavs < 64 ? v->n_cavs : 64;
    for (int k = 0; k < n; k++) {
        id[k] = v->cavs[k].id;
        uu[k] = v->cavs[k].type == CAV_ACTUATOR ? u : 1e9;
        sensing[k] = true;
    }
    struct plant_command cmd = {n, id, uu, sensing, 0, NULL};
    assert_int_equal(pl->ops->command(pl->impl, &cmd, NULL), CAV_OK);
}

/* Every step: entered - left = change on road, arrived - entered = change
 * of queue; 0 <= rho <= P, flows >= 0, no NaN; over many seeds, with
 * actuators slowed to u_min for part of the hour. */
static void conserves_vehicles_and_bounds(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 40; seed++) {
        struct params p;
        params_default(&p);
        p.inflow_spread = 0.3; /* stress: demand above capacity at times */
        check_params(&p);
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        struct plant_view v;
        double road0 = ctm_vehicles(&pc->road, &p), queue0 = 0.0, arrived = 0.0;
        for (int step = 0; step < p.n_steps; step++) {
            arrived += draw_inflow(&dr, step * p.step_s) * p.step_s / 3600.0;
            assert_int_equal(pl.ops->observe(pl.impl, &v, NULL), CAV_OK);
            command_all(&pl, &v, step % 200 < 100 ? p.u_min_kmh : p.v_kmh);
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
            double road = ctm_vehicles(&pc->road, &p);
            double scale = fmax(1.0, pc->road.entered);
            assert_near(pc->road.entered - pc->road.left, road - road0, 1e-9 * scale);
            assert_near(pc->road.demand - pc->road.entered, pc->road.queue - queue0, 1e-9 * scale);
            assert_near(pc->road.demand, arrived, 1e-9 * scale); /* the draw's q_in */
            for (int i = 0; i < p.n_cells; i++) {
                assert_false(isnan(pc->road.rho[i]));
                assert_true(pc->road.rho[i] >= -1e-12 && pc->road.rho[i] <= p.p_jam + 1e-9);
            }
            for (int i = 0; i <= p.n_cells; i++)
                assert_true(pc->road.flow[i] >= 0.0);
        }
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* An isolated wave: its jam's downstream end (the last cell above the jam
 * threshold) stays within one cell of z = l + lambda_d (t - t_enter), and
 * the traffic it has discharged -- every cell from two ahead of the head
 * for 1 km downstream -- is at rho_d, i.e. flows at V rho_d.  Also for
 * parameters where lambda_d T / L is not a simple fraction (sigma = 39.2,
 * alpha = 0.24), where a head that over-discharges would show. */
static void wave_head_moves_at_lambda_and_discharges_rho_d(void **state)
{
    (void)state;
    const double sigmas[] = {40.0, 39.2, 40.0}, alphas[] = {0.25, 0.25, 0.24};
    for (int c = 0; c < 3; c++) {
        struct params p;
        params_default(&p);
        p.sigma = sigmas[c];
        p.alpha = alphas[c];
        struct draw dr;
        const double q = 3000.0, rho_c = 110.0, t0 = 60.0, tau = 60.0;
        quiet_draw(&dr, &p, q, rho_c, t0, tau);
        double lambda = params_lambda_d(&p), rho_d = params_rho_discharge(&p, rho_c);
        double threshold = waves_jam_threshold(&p, rho_c);
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        int checked = 0;
        for (int step = 0; step < p.n_steps; step++) {
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
            double t = (step + 1) * p.step_s;
            double z = p.road_km + lambda * (t - (t0 + tau)) / 3600.0;
            if (pc->waves.w[0].phase != WAVE_INSIDE || z < 1.0 || z > p.road_km - 1.5)
                continue;
            int head = -1;
            for (int i = p.n_cells - 1; i >= 0 && head < 0; i--)
                if (pc->road.rho[i] > threshold)
                    head = i;
            assert_true(abs(head - (int)floor(z / p.cell_km)) <= 1);
            for (int i = head + 2; i <= head + 12; i++) {
                if (!(fabs(pc->road.rho[i] - rho_d) < 0.02 * rho_d))
                    fail_msg("sigma %g alpha %g t %g: cell %d (head %d) at %g, rho_d %g", p.sigma,
                             p.alpha, t, i, head, pc->road.rho[i], rho_d);
                assert_near(pc->road.flow[i + 1], p.v_kmh * rho_d, 0.02 * p.v_kmh * rho_d);
            }
            checked++;
        }
        assert_true(checked > 50);
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* A wave fed below its discharge flow shrinks.  While spilling back for
 * tau its jam grows from x = l at the shock speed s = (q - q_c) / (q/V - rho_c),
 * q_c = W (P - rho_c); from then on the tail keeps moving at s and the head
 * at lambda_d, so the jam of length -s tau is gone after -s tau / (s - lambda_d).
 * Allowed error: the time one cell of relative motion takes, plus 2 steps;
 * tau = 300 s makes the life (300 s and 138 s) several times that. */
static void wave_fed_below_discharge_dissipates_on_time(void **state)
{
    (void)state;
    const double inflows[] = {2000.0, 1500.0};
    for (int c = 0; c < 2; c++) {
        struct params p;
        params_default(&p);
        struct draw dr;
        const double q = inflows[c], rho_c = 110.0, t0 = 36.0, tau = 300.0;
        quiet_draw(&dr, &p, q, rho_c, t0, tau);
        double lambda = params_lambda_d(&p);
        double q_c = p.w_kmh * (p.p_jam - rho_c);
        double s = (q - q_c) / (q / p.v_kmh - rho_c);
        double expect_s = t0 + tau + (-s * tau) / (s - lambda);
        double tol_s = p.cell_km / (s - lambda) * 3600.0 + 2.0 * p.step_s;
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        for (int step = 0; step < p.n_steps && pc->waves.w[0].phase != WAVE_GONE; step++)
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
        assert_int_equal(pc->waves.w[0].phase, WAVE_GONE);
        assert_true(pc->waves.w[0].dissipated);
        assert_true(expect_s - (t0 + tau) > 4.0 * tol_s); /* the test can tell */
        assert_double_equal(pc->waves.w[0].end_s, expect_s, tol_s);
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* An actuator held at u in free flow q > V (sigma - sigma_b): it drives at
 * exactly u, passes V (sigma - sigma_b) and holds rho_b(u) behind it. */
static void actuator_at_u_is_a_moving_bottleneck(void **state)
{
    (void)state;
    const double speeds[] = {40.0, 60.0};
    for (int c = 0; c < 2; c++) {
        struct params p;
        params_default(&p);
        struct draw dr;
        quiet_draw(&dr, &p, 3200.0, 0.0, 0.0, 0.0);
        dr.n_cavs = 1;
        dr.cav[0] = (struct draw_cav){-1.0, 0.5, CAV_ACTUATOR};
        const double u = speeds[c];
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        struct plant_view v = {.n_cavs = 1};
        int checked = 0;
        for (int step = 0; v.n_cavs == 1 && step < 200; step++) {
            assert_int_equal(pl.ops->observe(pl.impl, &v, NULL), CAV_OK);
            assert_int_equal(v.n_cavs, 1);
            double y = v.cavs[0].y_km;
            command_all(&pl, &v, u);
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
            assert_near(pc->fleet.y_km[0], y + u * p.step_s / 3600.0, 1e-9);
            if (pc->fleet.y_km[0] > p.road_km - 0.4)
                break;     /* cell + 3 must stay on the road */
            if (step < 40) /* let the queue and the region ahead form */
                continue;
            int cell = ctm_cell_of(&p, pc->fleet.y_km[0]);
            double passed = p.v_kmh * (p.sigma - p.sigma_b);
            double rho_b = params_rho_bottleneck(&p, u);
            assert_near(pc->road.flow[cell + 3], passed, 0.02 * passed);
            assert_near(pc->road.rho[cell - 2], rho_b, 0.03 * rho_b);
            checked++;
        }
        assert_true(checked >= 20);
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* ctm_step alone, one cell by hand: rho = 30, U = V, free supply: the cell
 * sends min(V rho, Q(rho)) = 3000 veh/h; with T/L = 1/V it empties into the
 * next step's state exactly as the update says. */
static void one_step_by_hand(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    p.road_km = 0.2;
    p.wave_start_max_h = 0.0;
    check_params(&p);
    struct ctm_state s;
    assert_int_equal(ctm_init(&s, &p), CAV_OK);
    s.rho[0] = 30.0;
    s.rho[1] = 100.0;
    ctm_reset_speeds(&s, &p);
    ctm_step(&s, &p, 1000.0, 4000.0);
    /* entry: min(1000, 4000, W (P - 30) = 4500) = 1000
     * 0 -> 1: min(3000, Q(30) = 4000, W (P - 100) = 1000) = 1000
     * out of 1: min(V 100, Q(100) = 50 (120 - 30 - 25) = 3250, 4000) = 3250 */
    assert_near(s.flow[0], 1000.0, 1e-9);
    assert_near(s.flow[1], 1000.0, 1e-9);
    assert_near(s.flow[2], 3250.0, 1e-9);
    assert_near(s.rho[0], 30.0 + (1000.0 - 1000.0) / p.v_kmh, 1e-9);
    assert_near(s.rho[1], 100.0 + (1000.0 - 3250.0) / p.v_kmh, 1e-9);
    ctm_release(&s);
}

/* A hand-made draw (testutil.h's make_draw): uniform free flow q/V, inflow
 * q below capacity, no wave, one actuator at 1 km never commanded.  Free
 * flow is the CTM's steady state: every cell keeps q/V and every interface
 * carries q, step after step; the actuator drives at V (an uncommanded CAV
 * does nothing to the traffic) and nothing queues at the entry. */
static void hand_made_free_flow_stays_steady(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    p.duration_h = 0.03; /* the actuator stays on the road: 1 km + V t < road_km */
    p.wave_start_max_h = 0.0;
    check_params(&p);
    const double q = 2000.0, rho = q / p.v_kmh, y0 = 1.0;
    assert_true(y0 + p.v_kmh * p.duration_h < p.road_km);
    struct test_draw t;
    make_draw(&t, &p, 5, rho, q, NULL, &y0, 1);
    struct plant pl;
    assert_int_equal(plant_ctm_open(NULL, &p, &t.dr, NULL, &pl, NULL), CAV_OK);
    const struct plant_ctm *pc = pl.impl;
    struct plant_view v = {.n_cavs = 0};
    for (int step = 0; step < p.n_steps; step++) {
        assert_int_equal(pl.ops->observe(pl.impl, &v, NULL), CAV_OK);
        assert_int_equal(v.n_cavs, 1);
        assert_near(v.cavs[0].y_km, y0 + p.v_kmh * step * p.step_s / 3600.0, 1e-9);
        assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
        for (int i = 0; i < p.n_cells; i++)
            assert_near(pc->road.rho[i], rho, 1e-9);
        for (int i = 0; i <= p.n_cells; i++)
            assert_near(pc->road.flow[i], q, 1e-9);
        assert_near(pc->road.queue, 0.0, 1e-9);
    }
    pl.ops->destroy(pl.impl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_step_by_hand),
        cmocka_unit_test(conserves_vehicles_and_bounds),
        cmocka_unit_test(wave_head_moves_at_lambda_and_discharges_rho_d),
        cmocka_unit_test(wave_fed_below_discharge_dissipates_on_time),
        cmocka_unit_test(actuator_at_u_is_a_moving_bottleneck),
        cmocka_unit_test(hand_made_free_flow_stays_steady),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
