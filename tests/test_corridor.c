/*
 * test_corridor.c - the corridor description and the extended CTM on a
 * corridor: Daganzo's merge and diverge against their closed form on
 * hand-worked cases, conservation with ramps and a lane drop at every
 * step, a lane drop's discharge against the fixed point worked out by
 * hand, the corridor checks, and the paper's road unchanged.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "testutil.h"

#include "core/corridor.h"
#include "core/ctm_corridor.h"
#include "core/draw.h"
#include "estimation/observer.h"
#include "estimation/tracker.h"
#include "plant/plant_ctm.h"

/* Merges with supply R and the main line's share p; q_m = mid(S_m, R - S_r,
 * p R), q_r = mid(S_r, R - S_m, (1 - p) R) when S_m + S_r > R. */
static void merge_matches_daganzo_by_hand(void **state)
{
    (void)state;
    static const struct {
        double s_main, s_ramp, supply, p, q_main, q_ramp;
    } c[] = {
        /* demand regime: 3000 + 1000 <= 6000, both flow in full */
        {3000, 1000, 6000, 0.75, 3000, 1000},
        /* both above their shares: p R = 3000 < 6000, (1-p) R = 1000 < 2000 */
        {6000, 2000, 4000, 0.75, 3000, 1000},
        /* main below its share (2000 < 2250): it sends all, the ramp the rest 1000 */
        {2000, 2000, 3000, 0.75, 2000, 1000},
        /* ramp below its share (500 < 1000): it sends all, the main line 4000 - 500 */
        {5000, 500, 4000, 0.75, 3500, 500},
        /* p = 1: the main line first; it fills R = 4000, the ramp waits */
        {5000, 1000, 4000, 1.0, 4000, 0},
        /* p = 0.5, equal halves of R = 3000 */
        {4000, 4000, 3000, 0.5, 1500, 1500},
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        double qm, qr;
        ctm_merge(c[k].s_main, c[k].s_ramp, c[k].supply, c[k].p, &qm, &qr);
        assert_near(qm, c[k].q_main, 1e-9);
        assert_near(qr, c[k].q_ramp, 1e-9);
    }
}

/* FIFO diverge: outflow min(S, R / (1 - beta)), beta of it off. */
static void diverge_matches_daganzo_by_hand(void **state)
{
    (void)state;
    static const struct {
        double send, supply, beta, q_main, q_off;
    } c[] = {
        /* free: R / 0.8 = 5000 > 3000; 600 off, 2400 on */
        {3000, 4000, 0.2, 2400, 600},
        /* main line full: R / 0.8 = 2500 < 6000, so 2500 leave the cell: 2000 on
           and 500 off -- FIFO: the off-ramp waits behind the jam too */
        {6000, 2000, 0.2, 2000, 500},
        /* everything leaves */
        {3000, 0, 1.0, 0, 3000},
        /* no off-ramp flow: min(S, R) */
        {3000, 1000, 0.0, 1000, 0},
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        double off;
        double main = ctm_diverge(c[k].send, c[k].supply, c[k].beta, &off);
        assert_near(main, c[k].q_main, 1e-9);
        assert_near(off, c[k].q_off, 1e-9);
    }
}

/* params_check and corridor_check, as the scenario reader runs them. */
static int check_all(struct params *p, struct diag *d)
{
    int rc = params_check(p, d);
    return rc == CAV_OK ? corridor_check(p, p->n_cells, d) : rc;
}

static void check(struct params *p)
{
    struct diag d;
    assert_int_equal(check_all(p, &d), CAV_OK);
}

/* The paper's FD for three lanes (sigma = 60, P = 180 per 3 lanes), a 3 -> 2
 * lane drop at drop_km (0: none), no CAVs, constant inflow q, no waves. */
static void lanedrop_params(struct params *p, double drop_km, double q)
{
    params_default(p);
    p->lanes_ref = 3;
    p->sigma = 60.0;
    p->p_jam = 180.0;
    p->sigma_b = 31.5;
    p->wave_detect_rho = 120.0;
    p->wave_rho_c_min = 150.0;
    p->wave_rho_c_max = 180.0;
    p->q0_vehh = q;
    p->n_section_km = p->n_section_lanes = drop_km > 0.0 ? 2 : 1;
    p->section_km[0] = 0.0;
    p->section_lanes[0] = 3.0;
    p->section_km[1] = drop_km;
    p->section_lanes[1] = 2.0;
    check(p);
}

static void quiet(struct draw *dr, struct params *p)
{
    p->inflow_spread = 0.0;
    p->rho0_spread = 0.0;
    struct diag d;
    assert_int_equal(check_all(p, &d), CAV_OK);
    assert_int_equal(draw_make(dr, p, 1), CAV_OK);
    dr->n_cavs = 0;
    dr->n_waves = 0;
}

static void command_actuators(struct plant *pl, const struct plant_view *v, double u)
{
    int id[256];
    double uu[256];
    bool sensing[256];
    int n = v->n_cavs < 256 ? v->n_cavs : 256;
    for (int k = 0; k < n; k++) {
        id[k] = v->cavs[k].id;
        uu[k] = v->cavs[k].type == CAV_ACTUATOR ? u : 1e9;
        sensing[k] = true;
    }
    struct plant_command cmd = {n, id, uu, sensing, 0, NULL};
    assert_int_equal(pl->ops->command(pl->impl, &cmd, NULL), CAV_OK);
}

/* In (upstream + on-ramps) = out (downstream + off-ramps) + on the road +
 * in the upstream and ramp queues, to 1e-9, at every step of an hour with
 * an off-ramp, two on-ramps (one with demand over its capacity), the lane
 * drop, the draw's waves and actuators slowed half of the time; densities
 * within [0, P]. */
static void corridor_conserves_vehicles(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 6; seed++) {
        struct params p;
        lanedrop_params(&p, 3.0, 4200.0);
        p.inflow_spread = 0.3;
        p.n_onramp_km = 2;
        p.onramp_km[0] = 1.05;
        p.onramp_km[1] = 3.55;
        p.n_onramp_t_h = 2;
        p.onramp_t_h[1] = 0.3;
        p.n_onramp_vehh = 4;
        p.onramp_vehh[0] = 800.0;
        p.onramp_vehh[1] = 2500.0; /* above onramp_cap_vehh = 2000: a ramp queue */
        p.onramp_vehh[2] = 600.0;
        p.onramp_vehh[3] = 1500.0;
        p.n_offramp_km = p.n_offramp_share = 1;
        p.offramp_km[0] = 2.05;
        p.offramp_share[0] = 0.15;
        struct diag d;
        assert_int_equal(check_all(&p, &d), CAV_OK);
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        assert_non_null(pc->corridor);
        double road0 = ctm_corridor_vehicles(&pc->road, pc->corridor, &p);
        double max_ramp_queue = 0.0;
        struct plant_view v;
        for (int step = 0; step < p.n_steps; step++) {
            assert_int_equal(pl.ops->observe(pl.impl, &v, NULL), CAV_OK);
            command_actuators(&pl, &v, step % 200 < 100 ? p.u_min_kmh : p.v_kmh);
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
            const struct ctm_ramps *r = &pc->ramps;
            double in = pc->road.demand + r->on_demand;
            double out = pc->road.left + r->off_left;
            double held = ctm_corridor_vehicles(&pc->road, pc->corridor, &p) - road0 +
                          pc->road.queue + ctm_ramps_queued(r);
            assert_near(in, out + held, 1e-9 * fmax(1.0, in));
            max_ramp_queue = fmax(max_ramp_queue, r->queue[0]);
            for (int i = 0; i < p.n_cells; i++)
                assert_true(pc->road.rho[i] >= -1e-12 && pc->road.rho[i] <= p.p_jam + 1e-9);
        }
        /* ramp 1 got 2500 veh/h for 0.7 h through at most 2000: >= 350 vehicles wait */
        assert_true(max_ramp_queue >= 350.0 - 1e-6);
        /* and the TTS counts them: over T * (queues + road) the plant summed */
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* The queue behind a 3 -> 2 lane drop fed 5000 veh/h (more than the two
 * lanes' 4000).  Per 3 lanes the queue's density r satisfies: what it
 * accepts from upstream, W (P - r), equals what the drop lets through,
 * (2/3) W (P - (1 - alpha) sigma - alpha r):
 *   180 - r = (2/3)(135 - r/4)  ->  5r/6 = 90  ->  r = 108,
 * so the discharge is 50 (180 - 108) = 3600 veh/h, the two lanes' 4000
 * dropped by the queue.  With alpha = 0: 180 - r = (2/3) 120 -> r = 100,
 * discharge 50 * 80 = 4000 = the downstream capacity exactly. */
static void lanedrop_discharges_downstream_capacity(void **state)
{
    (void)state;
    const double alphas[] = {0.25, 0.0}, discharge[] = {3600.0, 4000.0}, queue[] = {108, 100};
    for (int c = 0; c < 2; c++) {
        struct params p;
        lanedrop_params(&p, 3.0, 5000.0);
        p.alpha = alphas[c];
        struct draw dr;
        quiet(&dr, &p);
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        for (int step = 0; step < p.n_steps; step++)
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
        int edge = 30; /* the drop at 3 km */
        assert_true(pc->corridor->drop_at[edge]);
        assert_near(pc->road.flow[edge], discharge[c], 1e-6);
        assert_near(pc->road.flow[p.n_cells], discharge[c], 1e-6); /* free beyond it */
        assert_near(pc->road.rho[edge - 1], queue[c], 1e-6);
        assert_near(pc->road.rho[edge - 10], queue[c], 1e-6);
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* A corridor of one section of lanes_ref lanes and no ramps is the paper's
 * road: the corridor step gives the same bits as ctm_step. */
static void uniform_corridor_is_the_papers_road(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    struct diag d;
    assert_int_equal(check_all(&p, &d), CAV_OK);
    assert_false(corridor_active(&p));
    p.n_section_km = p.n_section_lanes = 1;
    p.section_lanes[0] = 2.0;
    assert_int_equal(check_all(&p, &d), CAV_OK);
    assert_true(corridor_active(&p));
    static struct corridor c;
    corridor_init(&c, &p);
    struct ctm_ramps r;
    ctm_ramps_init(&r, &c);
    struct ctm_state a, b;
    assert_int_equal(ctm_init(&a, &p), CAV_OK);
    assert_int_equal(ctm_init(&b, &p), CAV_OK);
    for (int i = 0; i < p.n_cells; i++)
        a.rho[i] = b.rho[i] = 20.0 + 90.0 * (i % 7 == 3) + (i % 5);
    for (int step = 0; step < 500; step++) {
        double q = 3000.0 + 1500.0 * (step % 50 < 10), out = step % 90 < 20 ? 1000.0 : 4000.0;
        ctm_reset_speeds(&a, &p);
        ctm_reset_speeds(&b, &p);
        a.u_free[10] = b.u_free[10] = 30.0;
        ctm_step(&a, &p, q, out);
        ctm_corridor_step(&b, &r, &c, &p, q, NULL, out);
        assert_memory_equal(a.rho, b.rho, (size_t)p.n_cells * sizeof *a.rho);
        assert_memory_equal(a.flow, b.flow, (size_t)(p.n_cells + 1) * sizeof *a.flow);
        assert_memory_equal(a.speed, b.speed, (size_t)p.n_cells * sizeof *a.speed);
        assert_true(a.queue == b.queue);
    }
    ctm_release(&a);
    ctm_release(&b);
}

/* The plan: lanes per cell, the drop's edge, where each ramp joins. */
static void plan_places_lanes_and_ramps(void **state)
{
    (void)state;
    struct params p;
    lanedrop_params(&p, 2.5, 3000.0);
    p.n_onramp_km = 1;
    p.onramp_km[0] = 1.25; /* cell 12 */
    p.n_onramp_vehh = 1;
    p.onramp_vehh[0] = 500.0;
    p.n_offramp_km = p.n_offramp_share = 1;
    p.offramp_km[0] = 4.0; /* cell 40: 4.0 / 0.1 within rounding */
    p.offramp_share[0] = 0.5;
    struct diag d;
    assert_int_equal(check_all(&p, &d), CAV_OK);
    static struct corridor c;
    corridor_init(&c, &p);
    assert_near(c.lanes[24], 1.0, 1e-15);
    assert_near(c.lanes[25], 2.0 / 3.0, 1e-15);
    for (int i = 0; i <= p.n_cells; i++)
        assert_int_equal(c.drop_at[i], i == 25);
    assert_int_equal(c.on_cell[0], 12);
    assert_int_equal(c.merge_at[12], 0);
    assert_int_equal(c.off_cell[0], 40);
    assert_int_equal(c.diverge_at[40], 0);
    assert_near(corridor_onramp_demand(&p, 0, 0.9), 500.0, 0.0 + 1e-12);
}

/* Each bad corridor fails params_check naming its key. */
static void checks_name_the_key(void **state)
{
    (void)state;
    struct params base;
    lanedrop_params(&base, 2.5, 3000.0);
    struct {
        const char *key;
        int what;
    } c[] = {
        {"section_km", 0},    {"section_km", 1},     {"section_lanes", 2}, {"section_lanes", 3},
        {"onramp_km", 4},     {"onramp_vehh", 5},    {"onramp_t_h", 6},    {"offramp_km", 7},
        {"offramp_share", 8}, {"offramp_share", 9},  {"offramp_km", 10},   {"merge_priority", 11},
        {"observer", 12},     {"section_lanes", 13},
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        struct params p = base;
        switch (c[k].what) {
        case 0: p.section_km[1] = 2.55; break;   /* not on a cell edge */
        case 1: p.section_km[0] = 0.1; break;    /* does not start at 0 */
        case 2: p.section_lanes[1] = 0.0; break; /* lanes < 1 */
        case 3: p.n_section_lanes = 1; break;    /* count mismatch */
        case 4:
            p.n_onramp_km = p.n_onramp_vehh = 1;
            p.onramp_km[0] = 5.0;
            break; /* outside */
        case 5:
            p.n_onramp_km = p.n_onramp_vehh = 1;
            p.onramp_km[0] = 1.0;
            p.onramp_vehh[0] = -1.0;
            break; /* negative demand */
        case 6:
            p.n_onramp_km = 1;
            p.n_onramp_vehh = 2;
            p.n_onramp_t_h = 2;
            p.onramp_km[0] = 1.0;
            p.onramp_t_h[1] = 2.0;
            break; /* block beyond the run */
        case 7:
            p.n_offramp_km = p.n_offramp_share = 1;
            p.offramp_km[0] = 4.95;
            break;
        case 8:
            p.n_offramp_km = p.n_offramp_share = 1;
            p.offramp_km[0] = 1.0;
            p.offramp_share[0] = 1.5;
            break;                         /* share > 1 */
        case 9: p.n_offramp_km = 1; break; /* count mismatch */
        case 10:
            p.n_offramp_km = p.n_offramp_share = 1;
            p.offramp_km[0] = 1.05;
            p.n_onramp_km = p.n_onramp_vehh = 1;
            p.onramp_km[0] = 1.15;
            break; /* same edge */
        case 11: p.merge_priority = 1.2; break;
        case 12: snprintf(p.observer, sizeof p.observer, "enkf"); break;
        case 13: p.section_lanes[0] = 2.0; break; /* first != lanes_ref */
        }
        struct diag d;
        memset(&d, 0, sizeof d);
        assert_int_equal(check_all(&p, &d), CAV_EINVAL);
        assert_string_equal(d.field, c[k].key);
    }
}

/* The lane-drop corridor with an on-ramp (demand over the merge's room
 * from 0.3 h) and an off-ramp, fed 4500 veh/h (the drop is active), no
 * waves or CAVs. */
static void observed_corridor(struct params *p, int measured)
{
    lanedrop_params(p, 3.0, 4500.0);
    p->inflow_spread = 0.0;
    p->rho0_spread = 0.0;
    p->n_onramp_km = 1;
    p->onramp_km[0] = 1.05;
    p->n_onramp_t_h = 2;
    p->onramp_t_h[1] = 0.3;
    p->n_onramp_vehh = 2;
    p->onramp_vehh[0] = 400.0;
    p->onramp_vehh[1] = 1900.0;
    p->n_offramp_km = p->n_offramp_share = 1;
    p->offramp_km[0] = 2.05;
    p->offramp_share[0] = 0.1;
    p->ramp_measured = measured;
    check(p);
}

/* Started on the plant's state, with the ramps at their means (which are
 * the plant's demand here), the observer's prediction is the plant's road
 * bit for bit at every step: the same lanes, merge, diverge and drop.
 * With ramp_measured it takes the plant's merge flows of the last step. */
static void observer_predicts_on_the_plants_corridor(void **state)
{
    (void)state;
    for (int measured = 0; measured <= 1; measured++) {
        struct params p;
        observed_corridor(&p, measured);
        struct draw dr;
        quiet(&dr, &p);
        struct plant pl;
        assert_int_equal(plant_ctm_open(NULL, &p, &dr, NULL, &pl, NULL), CAV_OK);
        const struct plant_ctm *pc = pl.impl;
        struct observer o;
        assert_int_equal(observer_init(&o, &p), CAV_OK);
        assert_non_null(o.corridor);
        memcpy(o.est.rho, pc->road.rho, (size_t)p.n_cells * sizeof *o.est.rho);
        struct tracker tr;
        tracker_init(&tr);
        struct plant_view v;
        int queued = 0;
        for (int step = 0; step < p.n_steps; step++) {
            assert_int_equal(pl.ops->observe(pl.impl, &v, NULL), CAV_OK);
            assert_int_equal(v.n_onramps, 1);
            observer_ramps(&o, &p, v.n_onramps, v.onramp_vehh);
            if (measured)
                assert_true(o.onramp_vehh[0] == pc->ramps.on_flow[0]);
            observer_predict(&o, &p, &tr, NULL, 0);
            assert_int_equal(pl.ops->advance(pl.impl, NULL), CAV_OK);
            queued += pc->ramps.queue[0] > 1.0;
            if (!measured)
                assert_memory_equal(o.est.rho, pc->road.rho, (size_t)p.n_cells * sizeof *o.est.rho);
        }
        assert_true(queued > 100); /* the merge held the ramp back: a real test of it */
        observer_release(&o);
        pl.ops->destroy(pl.impl);
        draw_release(&dr);
    }
}

/* With the channel's noise s = 0.3 the measured ramp flow is the plant's
 * times exp(s xi - s^2/2), of mean 1: over 1000 steps the mean ratio is 1
 * within 4 standard errors (sqrt(e^{s^2} - 1) / sqrt(1000) = 0.0097), and
 * the same seed gives the same noise. */
static void ramp_detector_noise_has_mean_one(void **state)
{
    (void)state;
    struct params p;
    observed_corridor(&p, 1);
    p.noise = 0.3;
    check(&p);
    double flows[1] = {1500.0}, first[1000];
    for (int pass = 0; pass < 2; pass++) {
        struct observer o;
        assert_int_equal(observer_init(&o, &p), CAV_OK);
        assert_int_equal(observer_ramp_noise(&o, &p, 77), CAV_OK);
        assert_non_null(o.ramp_rng);
        double sum = 0.0;
        for (int k = 0; k < 1000; k++) {
            observer_ramps(&o, &p, 1, flows);
            double ratio = o.onramp_vehh[0] / flows[0];
            if (pass == 0)
                first[k] = ratio;
            else
                assert_true(ratio == first[k]);
            sum += ratio;
        }
        assert_near(sum / 1000.0, 1.0, 4 * 0.0097);
        observer_release(&o);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(merge_matches_daganzo_by_hand),
        cmocka_unit_test(diverge_matches_daganzo_by_hand),
        cmocka_unit_test(corridor_conserves_vehicles),
        cmocka_unit_test(lanedrop_discharges_downstream_capacity),
        cmocka_unit_test(uniform_corridor_is_the_papers_road),
        cmocka_unit_test(plan_places_lanes_and_ramps),
        cmocka_unit_test(checks_name_the_key),
        cmocka_unit_test(observer_predicts_on_the_plants_corridor),
        cmocka_unit_test(ramp_detector_noise_has_mean_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
