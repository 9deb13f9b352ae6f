/*
 * test_sweep_plan.c - the job plan of a sweep (sweep_plan.h), against job
 * numbers worked out by hand from its rule: job = run * n_combos + combo,
 * combo = ((i_G * n_pp + i_pp) * n_pa + i_pa) * n_chan + i_chan; shards by
 * job % M; the header a grid with and without a channel dimension gets.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "formats.h"
#include "batch/sweep_format.h"
#include "batch/sweep_plan.h"

/* 3 gaps x 2 p_p x 2 p_a (12 combos), 4 runs; channel: 2 noise x 3 p_loss. */
static struct sweep_grid grid(bool channel)
{
    struct sweep_grid g;
    memset(&g, 0, sizeof g);
    g.n_gap = 3, g.n_probe = 2, g.n_actuator = 2, g.runs = 4;
    g.gap_km[0] = 0.5, g.gap_km[1] = 1, g.gap_km[2] = 1.5;
    g.p_probe[0] = 0.1, g.p_probe[1] = 0.5;
    g.p_actuator[0] = 0.3, g.p_actuator[1] = 1;
    g.n_cases = 1;
    if (channel) {
        g.n_noise = 2, g.noise[0] = 0, g.noise[1] = 1;
        g.n_loss = 3, g.p_loss[0] = 0, g.p_loss[1] = 0.1, g.p_loss[2] = 0.5;
    }
    return g;
}

static void counts(void **state)
{
    (void)state;
    struct sweep_grid g = grid(false), gc = grid(true);
    struct sweep_plan js;
    sweep_plan_init(&js, &g, 4);
    assert_int_equal(js.n_chan, 1);
    assert_int_equal(js.n_combos, 12);
    assert_int_equal(js.n_jobs, 48);
    sweep_plan_init(&js, &gc, 5);
    assert_int_equal(js.n_chan, 6);
    assert_int_equal(js.n_combos, 72);
    assert_int_equal(js.n_jobs, 360);
}

static void index_by_hand(void **state)
{
    (void)state;
    struct sweep_grid g = grid(false);
    struct sweep_plan js;
    sweep_plan_init(&js, &g, 4);
    /* G 1.5 (2), p_p 0.1 (0), p_a 1 (1), run 3: combo (2*2+0)*2+1 = 9, job 3*12+9 = 45 */
    struct sweep_job j = {2, 0, 1, 0, 3};
    assert_int_equal(sweep_plan_index(&js, j), 45);
    struct sweep_job k = sweep_plan_job(&js, 45);
    assert_int_equal(k.i_gap, 2);
    assert_int_equal(k.i_probe, 0);
    assert_int_equal(k.i_act, 1);
    assert_int_equal(k.i_chan, 0);
    assert_int_equal(k.run, 3);
    /* job 0 is the first point of run 0; job 12 the first of run 1 */
    k = sweep_plan_job(&js, 12);
    assert_int_equal(k.run, 1);
    assert_int_equal(k.i_gap + k.i_probe + k.i_act, 0);
    /* with the channel: noise innermost of the combo, (0,0,0, chan 5, run 1) = 72 + 5 */
    struct sweep_grid gc = grid(true);
    sweep_plan_init(&js, &gc, 2);
    struct sweep_job c = {0, 0, 0, 5, 1};
    assert_int_equal(sweep_plan_index(&js, c), 77);
    struct sweep_job c1 = {0, 0, 1, 0, 0};
    assert_int_equal(sweep_plan_index(&js, c1), 6);
}

static void round_trip_and_more_runs(void **state)
{
    (void)state;
    struct sweep_grid gc = grid(true);
    struct sweep_plan a, b;
    sweep_plan_init(&a, &gc, 3);
    sweep_plan_init(&b, &gc, 7); /* more runs: the first jobs keep their numbers */
    for (long i = 0; i < a.n_jobs; i++) {
        struct sweep_job j = sweep_plan_job(&a, i);
        assert_int_equal(sweep_plan_index(&a, j), i);
        struct sweep_job k = sweep_plan_job(&b, i);
        assert_memory_equal(&j, &k, sizeof j);
        assert_true(j.run < 3 && j.i_chan < 6 && j.i_gap < 3);
    }
}

static void shards(void **state)
{
    (void)state;
    /* 3 shards of 10 jobs: 0,3,6,9 | 1,4,7 | 2,5,8 */
    int n[4] = {0};
    for (long i = 0; i < 10; i++)
        for (int k = 1; k <= 3; k++)
            n[k] += sweep_plan_in_shard(i, k, 3);
    assert_int_equal(n[1], 4);
    assert_int_equal(n[2], 3);
    assert_int_equal(n[3], 3);
    assert_true(sweep_plan_in_shard(9, 1, 3));
    assert_true(sweep_plan_in_shard(5, 3, 3));
    int k, m;
    assert_int_equal(sweep_parse_shard("2/5", &k, &m, NULL), CAV_OK);
    assert_int_equal(k, 2);
    assert_int_equal(m, 5);
    assert_int_equal(sweep_parse_shard("6/5", &k, &m, NULL), CAV_EPARSE);
    assert_int_equal(sweep_parse_shard("0/5", &k, &m, NULL), CAV_EPARSE);
    assert_int_equal(sweep_parse_shard("1/", &k, &m, NULL), CAV_EPARSE);
}

/* The todo of shard 2/3 of 10 jobs is 1, 4, 7 less those whose slots are
 * all in have (2 slots, all = 3): job 4 whole, job 7 half there. */
static void todo_hands_out_the_shards_missing_jobs(void **state)
{
    (void)state;
    assert_int_equal(sweep_plan_shard_jobs(10, 1, 3), 4);
    assert_int_equal(sweep_plan_shard_jobs(10, 3, 3), 3);
    assert_int_equal(sweep_plan_shard_jobs(2, 3, 3), 0);
    assert_int_equal(sweep_plan_shard_jobs(1024000000L, 1, 1), 1024000000L);
    unsigned have[10] = {0};
    have[4] = 3u;
    have[7] = 1u;
    struct sweep_todo t;
    sweep_todo_init(&t, have, 3u, 10, 2, 3);
    assert_int_equal(sweep_todo_peek(&t), 1);
    assert_int_equal(sweep_todo_next(&t), 1);
    assert_int_equal(sweep_todo_next(&t), 7);
    assert_int_equal(sweep_todo_peek(&t), -1);
    assert_int_equal(sweep_todo_next(&t), -1);
    have[1] = have[7] = 3u; /* nothing left */
    sweep_todo_init(&t, have, 3u, 10, 2, 3);
    assert_int_equal(sweep_todo_peek(&t), -1);
}

static void header_by_grid(void **state)
{
    (void)state;
    struct sweep_grid g = grid(false), gc = grid(true);
    char h[SWEEP_HEADER_MAX + 1];
    sweep_format_header(&g, h);
    assert_string_equal(h, SWEEP_HEADER_DOC "\n");
    sweep_format_header(&gc, h);
    assert_string_equal(h, SWEEP_HEADER_DOC "," SWEEP_CHANNEL_COLUMNS_DOC "\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(counts),
        cmocka_unit_test(index_by_hand),
        cmocka_unit_test(round_trip_and_more_runs),
        cmocka_unit_test(shards),
        cmocka_unit_test(todo_hands_out_the_shards_missing_jobs),
        cmocka_unit_test(header_by_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
