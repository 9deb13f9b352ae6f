/*
 * test_sensing.c - the sensing stage in the closed loop (sensing.c with
 * experiment.c), on the CTM plant.
 *
 *   1. every channel key at 0, the paper's trigger and observer: no stage
 *      at all (experiment.c keeps its own path);
 *   2. a channel that changes no value (log-normal noise of sd 1e-300:
 *      exp(1e-300 xi) is exactly 1 in double) runs the stage and gives, in
 *      every case, bit for bit the run of the exact path;
 *   3. the EnKF on a noise-free, fully measured road (case full, assumed
 *      report variance 0) reconstructs the road with zero error: RMSE 0;
 *   4. the messages are those sent: losing every report changes nothing
 *      in the count of the predefined case without control.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "core/draw.h"
#include "experiment/experiment.h"
#include "plant/plant_ctm.h"
#include "core/params.h"
#include "estimation/sensing.h"

static void short_params(struct params *p)
{
    params_default(p);
    p->duration_h = 0.4;
    p->wave_start_max_h = 0.3;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static struct run_result run(const struct params *p, const struct draw *dr, enum control_case c)
{
    struct params q = *p;
    struct diag d;
    assert_int_equal(params_check(&q, &d), CAV_OK);
    struct run_result res;
    assert_int_equal(experiment_run(&q, dr, c, &plant_ctm_factory, NULL, &res, &d), CAV_OK);
    return res;
}

static void zero_keys_need_no_stage(void **state)
{
    (void)state;
    struct params p;
    short_params(&p);
    assert_false(sensing_needed(&p, "ctm"));
    assert_false(sensing_needed(&p, "sumo"));
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 5), CAV_OK);
    struct sensing *sn = (struct sensing *)&dr; /* anything but NULL */
    struct diag d;
    assert_int_equal(sensing_open(&sn, &p, &dr, "ctm", &d), CAV_OK);
    assert_null(sn);
    p.trigger_steps = 1; /* the paper's trigger still */
    assert_false(sensing_needed(&p, "ctm"));
    p.trigger_steps = 2;
    assert_true(sensing_needed(&p, "ctm"));
    draw_release(&dr);
}

static void unchanged_values_give_the_exact_run(void **state)
{
    (void)state;
    struct params p, q;
    short_params(&p);
    q = p;
    q.noise = 1e-300;
    assert_true(sensing_needed(&q, "ctm"));
    for (uint64_t seed = 1; seed <= 3; seed++) {
        struct draw dr;
        assert_int_equal(draw_make(&dr, &p, seed), CAV_OK);
        for (int c = 0; c < CASE_COUNT; c++) {
            struct run_result a = run(&p, &dr, (enum control_case)c);
            struct run_result b = run(&q, &dr, (enum control_case)c);
            if (a.tts_veh_h != b.tts_veh_h || a.rmse != b.rmse || a.messages != b.messages ||
                a.veh_out != b.veh_out || a.queue_end_veh != b.queue_end_veh)
                fail_msg("seed %d case %s: tts %.12g / %.12g, rmse %.12g / %.12g, messages %lld "
                         "/ %lld",
                         (int)seed, control_case_name((enum control_case)c), a.tts_veh_h,
                         b.tts_veh_h, a.rmse, b.rmse, a.messages, b.messages);
        }
        draw_release(&dr);
    }
}

static void enkf_full_noise_free_has_zero_error(void **state)
{
    (void)state;
    struct params p;
    short_params(&p);
    snprintf(p.observer, sizeof p.observer, "%s", "enkf");
    p.enkf_obs_sd = 0.0;
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 2), CAV_OK);
    struct run_result res = run(&p, &dr, CASE_FULL);
    if (!(res.rmse < 1e-9))
        fail_msg("EnKF, full information, exact reports: RMSE %g", res.rmse);
    /* with a report sd of 2 veh/km assumed, the error is no longer 0 */
    p.enkf_obs_sd = 2.0;
    assert_true(run(&p, &dr, CASE_FULL).rmse > 1e-3);
    draw_release(&dr);
}

static void messages_count_what_is_sent(void **state)
{
    (void)state;
    struct params p, q;
    short_params(&p);
    q = p;
    q.p_loss = 1.0;
    q.commands_exact = 1;
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 4), CAV_OK);
    /* case full: one message per cell and step, arrived or not */
    assert_int_equal(run(&q, &dr, CASE_FULL).messages, (long long)p.n_cells * p.n_steps);
    /* nothing arrives: the estimate is the prediction alone, as in case none */
    struct run_result lost = run(&q, &dr, CASE_PREDEFINED), none = run(&p, &dr, CASE_NONE);
    assert_true(lost.messages > 0);
    assert_true(lost.rmse == none.rmse);
    draw_release(&dr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(zero_keys_need_no_stage),
        cmocka_unit_test(unchanged_values_give_the_exact_run),
        cmocka_unit_test(enkf_full_noise_free_has_zero_error),
        cmocka_unit_test(messages_count_what_is_sent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
