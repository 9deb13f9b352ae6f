/*
 * test_experiment.c - the metrics of a run (experiment.c) and the run of a
 * draw without its waves, on the CTM plant.
 *
 *   1. experiment_removable_ratio on values worked by hand, on both sides
 *      of EXPERIMENT_REMOVABLE_MIN_VEH_H;
 *   2. a draw with its waves removed (draw_without_waves) runs exactly as
 *      the draw made with waves_min = waves_max = 0 from the same seed: the
 *      waves have their own random stream, so nothing else differs;
 *   3. its TTS on the CTM is the one worked out by hand: with T V = L and
 *      no congestion the CTM shifts every cell one cell downstream per step,
 *      so the TTS is a sum over the draw's own rho0 and inflow -- and it is
 *      within the inflow's spread of TTS_min;
 *   4. a run nobody commands and nobody reports in (case none, the draw
 *      without waves) is the same, to the bit, for every G, p_p and p_a of
 *      one seed, with the exact channel and with a noisy, lossy one read by
 *      the EnKF: what plant_ctm_factory.uncontrolled_ignores_cavs claims
 *      and a sweep relies on when it runs them once per seed.  The
 *      predefined case on the same draws differs, so the CAVs do differ;
 *   5. on a plant the drawn waves do not act on (SUMO with sumo_gate = 0,
 *      here the CTM plant behind a factory that says so), the measure of
 *      case none opens one plant, not two, and its TTS is TTS_free; where
 *      they act (the CTM's own factory) the run without waves is run, and
 *      a controlled case after it opens one plant more.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>
#include <string.h>

#include "core/draw.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"
#include "core/params.h"

static void paper_params(struct params *p)
{
    params_default(p);
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static double run_tts(const struct params *p, const struct draw *dr, enum control_case c)
{
    struct run_result res;
    struct diag d;
    assert_int_equal(experiment_run(p, dr, c, &plant_ctm_factory, NULL, &res, &d), CAV_OK);
    return res.tts_veh_h;
}

/* 1. TTS_free = 120 veh h throughout; the threshold is 1 veh h. */
static void removable_ratio_hand_values(void **state)
{
    (void)state;
    /* the waves cost 150 - 120 = 30; a run at 130 leaves 10 of them: 1/3 */
    assert_near(experiment_removable_ratio(130.0, 150.0, 120.0), 1.0 / 3.0, 1e-15);
    assert_true(experiment_removable_ratio(120.0, 150.0, 120.0) == 0.0); /* all removed */
    assert_true(experiment_removable_ratio(150.0, 150.0, 120.0) == 1.0); /* case none */
    assert_true(experiment_removable_ratio(165.0, 150.0, 120.0) == 1.5); /* made worse */
    /* below TTS_free (control beats the draw without waves): negative, -5/30 */
    assert_near(experiment_removable_ratio(115.0, 150.0, 120.0), -1.0 / 6.0, 1e-15);
    /* exactly at the threshold: defined; (120.5 - 120) / 1 */
    assert_true(experiment_removable_ratio(120.5, 121.0, 120.0) == 0.5);
    assert_true(experiment_removable_ratio(121.0, 121.0, 120.0) == 1.0);
    /* waves costing less than 1 veh h, nothing, or less than nothing: NaN */
    assert_true(isnan(experiment_removable_ratio(120.5, 120.99, 120.0)));
    assert_true(isnan(experiment_removable_ratio(120.0, 120.0, 120.0)));
    assert_true(isnan(experiment_removable_ratio(119.0, 119.0, 120.0)));
    assert_true(isnan(experiment_removable_ratio(130.0, NAN, 120.0)));
    assert_true(isnan(experiment_removable_ratio(130.0, 150.0, NAN)));
    assert_true(EXPERIMENT_REMOVABLE_MIN_VEH_H == 1.0);
}

/* 2. Seed 30 of the paper (two waves): removed, or never drawn, alike. */
static void without_waves_runs_as_a_no_wave_draw(void **state)
{
    (void)state;
    struct params p, p0;
    paper_params(&p);
    p0 = p;
    p0.waves_min = p0.waves_max = 0;
    struct diag d;
    assert_int_equal(params_check(&p0, &d), CAV_OK);
    struct draw dr, none, removed;
    assert_int_equal(draw_make(&dr, &p, 30), CAV_OK);
    assert_int_equal(draw_make(&none, &p0, 30), CAV_OK);
    assert_true(dr.n_waves > 0);
    assert_int_equal(none.n_waves, 0);
    draw_without_waves(&dr, &removed);
    const enum control_case cases[] = {CASE_NONE, CASE_ADAPTIVE, CASE_FULL};
    for (int k = 0; k < 3; k++) {
        double a = run_tts(&p, &removed, cases[k]), b = run_tts(&p, &none, cases[k]);
        assert_true(a == b);
    }
    /* the waves cost something on this draw, and the ratio is defined */
    double unc = run_tts(&p, &dr, CASE_NONE), free_tts = run_tts(&p, &removed, CASE_NONE);
    assert_true(unc - free_tts >= EXPERIMENT_REMOVABLE_MIN_VEH_H);
    assert_true(experiment_removable_ratio(unc, unc, free_tts) == 1.0);
    draw_release(&none);
    draw_release(&dr); /* not `removed`: it shares dr's arrays */
}

/*
 * 3. The paper's road: T V = 3.6 s x 100 km/h = 0.1 km = L, rho0 <= 1.2 x
 * 32 < sigma = 40 and q_in <= 1.1 x 3200 < V sigma = 4000 veh/h, so no cell
 * ever congests: cell i after step t holds rho0[i - t] if i >= t, else
 * q_in((t - 1 - i) T) / V (what entered at step t - 1 - i).  The TTS is
 * T sum_{t=1..N} sum_i rho_i(t) L (no queue).  Its distance from TTS_min
 * is at most the inflow's spread plus rho0's for the first n_cells steps.
 */
static void free_tts_on_the_ctm_is_the_shifted_draw(void **state)
{
    (void)state;
    struct params p;
    paper_params(&p);
    for (uint64_t seed = 1; seed <= 5; seed++) {
        struct draw dr, removed;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        draw_without_waves(&dr, &removed);
        double sum = 0.0;
        for (int t = 1; t <= p.n_steps; t++)
            for (int i = 0; i < p.n_cells; i++)
                sum += i >= t ? dr.rho0[i - t] : draw_inflow(&dr, (t - 1 - i) * p.step_s) / p.v_kmh;
        double want = p.step_s / 3600.0 * p.cell_km * sum;
        double got = run_tts(&p, &removed, CASE_NONE);
        assert_near(got, want, 1e-9 * want);
        double tts_min = params_tts_min(&p);
        double bound = p.inflow_spread + p.rho0_spread * p.n_cells / p.n_steps;
        assert_double_equal(got / tts_min, 1.0, bound);
        draw_release(&dr);
    }
}

/* 4. Seed 30 (two waves) under four CAV settings and two channels. */
static void uncontrolled_runs_ignore_the_cavs(void **state)
{
    (void)state;
    assert_true(plant_ctm_factory.uncontrolled_ignores_cavs); /* what a sweep relies on */
    const double cav_settings[][3] = {
        {0.5, 0.1, 0.3}, {2.5, 0.7, 0.3}, {1.0, 0.3, 0.7}, {0.2, 0.0, 0.0}};
    for (int channel = 0; channel < 2; channel++) {
        struct run_result first = {0};
        double first_free = NAN, first_predefined = NAN;
        for (int k = 0; k < 4; k++) {
            struct params p;
            paper_params(&p);
            p.gap_km = cav_settings[k][0];
            p.p_probe = cav_settings[k][1];
            p.p_actuator = cav_settings[k][2];
            if (channel) {
                p.noise = 0.3;
                p.p_loss = 0.2;
                strcpy(p.observer, "enkf");
            }
            struct diag d;
            assert_int_equal(params_check(&p, &d), CAV_OK);
            struct draw dr;
            assert_int_equal(draw_make(&dr, &p, 30), CAV_OK);
            struct run_result none;
            double free_tts;
            assert_int_equal(
                experiment_run(&p, &dr, CASE_NONE, &plant_ctm_factory, NULL, &none, &d), CAV_OK);
            assert_int_equal(experiment_free_tts(&p, &dr, &plant_ctm_factory, &free_tts, &d),
                             CAV_OK);
            double predefined = run_tts(&p, &dr, CASE_PREDEFINED);
            if (k == 0) {
                first = none;
                first_free = free_tts;
                first_predefined = predefined;
            } else {
                assert_true(none.tts_veh_h == first.tts_veh_h);
                assert_true(none.rmse == first.rmse);
                assert_int_equal(none.messages, 0);
                assert_true(none.veh_in == first.veh_in && none.veh_out == first.veh_out);
                assert_true(none.queue_end_veh == first.queue_end_veh);
                assert_true(free_tts == first_free);
                if (k == 1) /* other CAVs: control comes out otherwise */
                    assert_not_near(predefined, first_predefined, 1e-6);
            }
            draw_release(&dr);
        }
    }
}

/* 5. The CTM plant behind a factory that counts its opens and says, or
 * not, that the drawn waves act on it. */
static int opens;

static int counting_open(void *ctx, const struct params *p, const struct draw *dr,
                         const struct plant_needs *needs, struct plant *out, struct diag *d)
{
    (void)ctx;
    opens++;
    return plant_ctm_factory.open(plant_ctm_factory.ctx, p, dr, needs, out, d);
}

static bool waves_never_act(const struct params *p)
{
    (void)p;
    return false;
}

static void measure_none_then_full(const struct plant_factory *pf, int opens_for_none,
                                   double want_free)
{
    struct params p;
    paper_params(&p);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 30), CAV_OK); /* two waves */
    struct experiment_refs refs = EXPERIMENT_REFS_UNKNOWN;
    struct experiment_measurement none, full;
    struct diag d;
    opens = 0;
    assert_int_equal(experiment_measure(&p, &dr, CASE_NONE, pf, NULL, &refs, &none, &d), CAV_OK);
    assert_int_equal(opens, opens_for_none);
    double free_tts = isnan(want_free) ? none.res.tts_veh_h : want_free;
    assert_true(refs.have_free && refs.tts_free_veh_h == free_tts);
    assert_true(none.tts_free_veh_h == free_tts);
    assert_int_equal(experiment_measure(&p, &dr, CASE_FULL, pf, NULL, &refs, &full, &d), CAV_OK);
    assert_int_equal(opens, opens_for_none + 1);
    assert_true(full.tts_free_veh_h == free_tts);
    draw_release(&dr);
}

static void free_run_is_case_none_where_waves_do_not_act(void **state)
{
    (void)state;
    assert_true(plant_factory_drawn_waves_act(&plant_ctm_factory, NULL));
    struct plant_factory acting = plant_ctm_factory;
    acting.open = counting_open;
    struct plant_factory wavesless = acting;
    wavesless.drawn_waves_act = waves_never_act;
    assert_false(plant_factory_drawn_waves_act(&wavesless, NULL));

    struct params p;
    paper_params(&p);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 30), CAV_OK);
    double free_tts;
    struct diag d;
    assert_int_equal(experiment_free_tts(&p, &dr, &plant_ctm_factory, &free_tts, &d), CAV_OK);
    double none_tts = run_tts(&p, &dr, CASE_NONE);
    assert_true(none_tts > free_tts + 1.0); /* the waves cost something here */
    draw_release(&dr);

    measure_none_then_full(&acting, 2, free_tts);
    measure_none_then_full(&wavesless, 1, NAN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(removable_ratio_hand_values),
        cmocka_unit_test(without_waves_runs_as_a_no_wave_draw),
        cmocka_unit_test(free_tts_on_the_ctm_is_the_shifted_draw),
        cmocka_unit_test(uncontrolled_runs_ignore_the_cavs),
        cmocka_unit_test(free_run_is_case_none_where_waves_do_not_act),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
