/*
 * test_sweep_progress.c - the progress policy of a sweep
 * (sweep_progress.h), at chosen times: on a terminal a line at most every
 * SWEEP_PROGRESS_TTY_S; in a log only after a job finished, then every
 * SWEEP_PROGRESS_LOG_S or every SWEEP_PROGRESS_LOG_SHARE of the jobs; the
 * final line always (in a log only if something is new); and the rate and
 * duration texts.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "batch/sweep_progress.h"

static struct sweep_progress log_of(long total)
{
    struct sweep_progress pg = {.on = true, .tty = false, .t0 = 100, .last = 100, .total = total};
    return pg;
}

static void log_needs_a_finished_job(void **state)
{
    (void)state;
    struct sweep_progress pg = log_of(1000);
    assert_false(sweep_progress_due(&pg, 100 + 3600, false)); /* nothing done: an hour, no line */
    pg.done = 1;
    assert_false(sweep_progress_due(&pg, 100 + 29.9, false)); /* 1 job, under 30 s */
    assert_true(sweep_progress_due(&pg, 100 + 30.0, false));  /* 30 s since the last line */
    pg.shown = 1;
    assert_false(sweep_progress_due(&pg, 100 + 3600, false)); /* shown already */
}

static void log_every_tenth_of_the_jobs(void **state)
{
    (void)state;
    struct sweep_progress pg = log_of(1000);
    pg.done = 99;
    assert_false(sweep_progress_due(&pg, 101, false));
    pg.done = 100; /* 10 % of 1000 since the last line (shown 0) */
    assert_true(sweep_progress_due(&pg, 101, false));
    pg.shown = 100, pg.last = 101, pg.done = 199;
    assert_false(sweep_progress_due(&pg, 102, false));
    pg.done = 200;
    assert_true(sweep_progress_due(&pg, 102, false));
}

static void final_line(void **state)
{
    (void)state;
    struct sweep_progress pg = log_of(10);
    pg.done = pg.shown = 10;
    assert_false(sweep_progress_due(&pg, 101, true)); /* a log: nothing new since */
    pg.shown = 9;
    assert_true(sweep_progress_due(&pg, 101, true));
    pg.tty = true, pg.shown = 10;
    assert_true(sweep_progress_due(&pg, 100, true)); /* a terminal: always, to end the line */
}

static void terminal_four_times_a_second(void **state)
{
    (void)state;
    struct sweep_progress pg = log_of(10);
    pg.tty = true;
    assert_false(sweep_progress_due(&pg, 100.24, false));
    assert_true(sweep_progress_due(&pg, 100.25, false)); /* even with nothing done */
}

static void texts(void **state)
{
    (void)state;
    char b[32];
    sweep_progress_rate(b, sizeof b, 0, 5);
    assert_string_equal(b, "? s/job");
    sweep_progress_rate(b, sizeof b, 30, 10);
    assert_string_equal(b, "3.0 jobs/s");
    sweep_progress_rate(b, sizeof b, 2, 9);
    assert_string_equal(b, "4.5 s/job");
    sweep_progress_duration(b, sizeof b, 42);
    assert_string_equal(b, "42s");
    sweep_progress_duration(b, sizeof b, 187);
    assert_string_equal(b, "3m07s");
    sweep_progress_duration(b, sizeof b, 7500);
    assert_string_equal(b, "2h05m");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(log_needs_a_finished_job),
        cmocka_unit_test(log_every_tenth_of_the_jobs),
        cmocka_unit_test(final_line),
        cmocka_unit_test(terminal_four_times_a_second),
        cmocka_unit_test(texts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
