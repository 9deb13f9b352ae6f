/*
 * test_channel.c - the sensing channel (channel.c) against its definitions:
 * an all-zero channel delivers the truth at once; the loss rate of
 * independent loss is p_loss; a Gilbert-Elliott link loses the stationary
 * share p_gb / (p_gb + p_bg) in bursts of mean length 1 / p_bg; a message
 * sent at t arrives at exactly t + k; log-normal noise keeps the mean and
 * has the given sd of the log; counting noise is Poisson; commands are
 * late by k steps and a lost one leaves the last speed received.
 *
 * Statistical tolerances are stated beside each check: at least 4
 * standard errors of the estimate (so a correct channel fails about once
 * in 15 000 runs; the generators are seeded, so a run is repeatable).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "estimation/channel.h"
#include "core/params.h"

static void setup(struct params *p)
{
    struct diag d;
    params_default(p);
    assert_int_equal(params_check(p, &d), CAV_OK);
}

static void open_channel(struct channel *ch, const struct params *p, bool counts)
{
    struct params q = *p;
    struct diag d;
    assert_int_equal(params_check(&q, &d), CAV_OK);
    assert_int_equal(channel_init(ch, &q, 4, counts, 12345), CAV_OK);
}

/* All keys at 0: inactive on both plants, and every report arrives at
 * once, bit for bit the truth. */
static void zero_channel_is_exact(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    assert_false(channel_active(&p, "ctm"));
    assert_false(channel_active(&p, "sumo"));
    p.count_noise = 1; /* counting noise: the CTM's only (SUMO counts already) */
    assert_true(channel_active(&p, "ctm"));
    assert_false(channel_active(&p, "sumo"));
    p.count_noise = 0;
    struct channel ch;
    open_channel(&ch, &p, false);
    double rho[50], speed[50];
    for (int i = 0; i < 50; i++) {
        rho[i] = 10.0 + i * 1.7;
        speed[i] = 100.0 - i;
    }
    const int cells[3] = {7, 8, 9};
    for (int t = 0; t < 5; t++) {
        channel_begin_step(&ch, t);
        assert_true(channel_send(&ch, 1, cells, 3, rho, speed));
        const struct channel_report *r;
        assert_int_equal(channel_receive(&ch, &r), 3);
        for (int j = 0; j < 3; j++) {
            assert_int_equal(r[j].cell, cells[j]);
            assert_int_equal(r[j].sent_step, t);
            assert_true(r[j].rho == rho[cells[j]]);
            assert_true(r[j].speed_kmh == speed[cells[j]]);
        }
        assert_int_equal(channel_receive(&ch, &r), 0); /* received once */
    }
    channel_release(&ch);
}

/* Send one message per step for n steps; count the losses and the runs. */
struct loss_stats {
    long n, lost, bursts, burst_steps, gaps, gap_steps;
};

static struct loss_stats measure_loss(const struct params *p, long n)
{
    struct channel ch;
    open_channel(&ch, p, false);
    struct loss_stats s = {n, 0, 0, 0, 0, 0};
    double rho[50] = {0};
    const int cell = 0;
    bool prev = false;
    for (long t = 0; t < n; t++) {
        channel_begin_step(&ch, (int)t);
        bool lost = !channel_send(&ch, 2, &cell, 1, rho, NULL);
        const struct channel_report *r;
        channel_receive(&ch, &r);
        s.lost += lost;
        if (lost) {
            s.burst_steps++;
            s.bursts += !prev;
        } else {
            s.gap_steps++;
            s.gaps += prev || t == 0;
        }
        prev = lost;
    }
    assert_int_equal(ch.sent, n);
    assert_int_equal(ch.lost, s.lost);
    channel_release(&ch);
    return s;
}

/* Independent loss: the share lost is p_loss, within 4 sqrt(p(1-p)/n). */
static void independent_loss_rate(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.p_loss = 0.3;
    const double n = 100000;
    struct loss_stats s = measure_loss(&p, (long)n);
    double rate = (double)s.lost / n, tol = 4.0 * sqrt(0.3 * 0.7 / n);
    if (fabs(rate - 0.3) > tol)
        fail_msg("loss rate %.4f, expected 0.3 +- %.4f", rate, tol);
}

/*
 * Gilbert-Elliott with p_loss = 0 and ge_loss_bad = 1 (losses are the bad
 * state): stationary share lost pi_b = p_gb / (p_gb + p_bg) = 0.2; a burst
 * lasts Geometric(p_bg) steps, mean 1 / p_bg = 5 (sd sqrt(1 - p_bg) / p_bg
 * = 4.47); a gap between bursts Geometric(p_gb), mean 20 (sd 19.5).  The
 * share's standard error is that of a two-state chain with lambda = 1 -
 * p_gb - p_bg = 0.75: sqrt(pi_b (1 - pi_b) (1 + lambda) / (1 - lambda) / n).
 */
static void gilbert_elliott_rate_and_bursts(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.ge_p_gb = 0.05;
    p.ge_p_bg = 0.2;
    p.ge_loss_bad = 1.0;
    const double n = 200000;
    struct loss_stats s = measure_loss(&p, (long)n);
    double rate = (double)s.lost / n;
    double se_rate = sqrt(0.2 * 0.8 * (1.75 / 0.25) / n);
    if (fabs(rate - 0.2) > 5.0 * se_rate)
        fail_msg("loss rate %.4f, expected 0.2 +- %.4f", rate, 5.0 * se_rate);
    double burst = (double)s.burst_steps / (double)s.bursts;
    double se_burst = sqrt(0.8) / 0.2 / sqrt((double)s.bursts);
    if (fabs(burst - 5.0) > 5.0 * se_burst)
        fail_msg("mean burst %.3f steps over %ld bursts, expected 5 +- %.3f", burst, s.bursts,
                 5.0 * se_burst);
    double gap = (double)s.gap_steps / (double)s.gaps;
    double se_gap = sqrt(0.95) / 0.05 / sqrt((double)s.gaps);
    if (fabs(gap - 20.0) > 5.0 * se_gap)
        fail_msg("mean gap %.3f steps, expected 20 +- %.3f", gap, 5.0 * se_gap);
}

/* In the bad state the loss is ge_loss_bad, in the good one p_loss: with
 * p_loss = 0.1, ge_loss_bad = 0.5, pi_b = 0.2 the share is 0.8 * 0.1 +
 * 0.2 * 0.5 = 0.18 (tolerance 0.012, about 5 standard errors). */
static void gilbert_elliott_partial_losses(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.p_loss = 0.1;
    p.ge_p_gb = 0.05;
    p.ge_p_bg = 0.2;
    p.ge_loss_bad = 0.5;
    struct loss_stats s = measure_loss(&p, 200000);
    double rate = (double)s.lost / 200000.0;
    if (fabs(rate - 0.18) > 0.012)
        fail_msg("loss rate %.4f, expected 0.18 +- 0.012", rate);
}

/* Latency k = 3: the report measured at step t (its density t) arrives at
 * step t + 3, neither earlier nor later, and only then. */
static void latency_delays_by_exactly_k(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.latency_steps = 3;
    struct channel ch;
    open_channel(&ch, &p, false);
    double rho[50] = {0};
    const int cell = 12;
    for (int t = 0; t < 40; t++) {
        channel_begin_step(&ch, t);
        rho[cell] = t;
        assert_true(channel_send(&ch, 0, &cell, 1, rho, NULL));
        const struct channel_report *r;
        int n = channel_receive(&ch, &r);
        if (t < 3) {
            assert_int_equal(n, 0);
            continue;
        }
        assert_int_equal(n, 1);
        assert_int_equal(r[0].cell, cell);
        assert_int_equal(r[0].sent_step, t - 3);
        assert_true(r[0].rho == t - 3);
        assert_true(isnan(r[0].speed_kmh));
    }
    channel_release(&ch);
}

/*
 * Log-normal noise s = 0.3 on rho = 50: E[rho~] = 50 (exp(s xi - s^2/2) has
 * mean 1; sd 50 sqrt(e^{s^2} - 1) = 15.3, se 0.048 over 10^5, plus under
 * 0.02 lost to the clip at P = 120: tolerance 0.25); the log of rho~ / rho
 * has sd s (tolerance 0.005, 7 se).
 */
static void lognormal_noise_mean_and_spread(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.noise = 0.3;
    struct channel ch;
    open_channel(&ch, &p, false);
    double rho[50] = {0};
    rho[5] = 50.0;
    const int cell = 5;
    const int n = 100000;
    double sum = 0, sum_l = 0, sum_l2 = 0;
    for (int t = 0; t < n; t++) {
        channel_begin_step(&ch, t);
        channel_send(&ch, 0, &cell, 1, rho, NULL);
        const struct channel_report *r;
        assert_int_equal(channel_receive(&ch, &r), 1);
        sum += r[0].rho;
        double l = log(r[0].rho / 50.0);
        sum_l += l;
        sum_l2 += l * l;
    }
    double mean = sum / n, m_l = sum_l / n, sd_l = sqrt(sum_l2 / n - m_l * m_l);
    if (fabs(mean - 50.0) > 0.25)
        fail_msg("mean %.3f, expected 50 +- 0.25", mean);
    if (fabs(sd_l - 0.3) > 0.005)
        fail_msg("sd of the log %.4f, expected 0.3 +- 0.005", sd_l);
    channel_release(&ch);
}

/*
 * Counting noise on rho = 32 veh/km, L = 0.1 km: rho~ L is a Poisson count
 * of mean 3.2, so rho~ is a multiple of 10, its mean 32 (se sqrt(320 / n)
 * = 0.057: tolerance 0.3) and its variance rho / L = 320 (within 3 %).
 */
static void counting_noise_is_poisson(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.count_noise = 1;
    struct channel ch;
    open_channel(&ch, &p, true);
    double rho[50] = {0};
    rho[9] = 32.0;
    const int cell = 9, n = 100000;
    double sum = 0, sum2 = 0;
    for (int t = 0; t < n; t++) {
        channel_begin_step(&ch, t);
        channel_send(&ch, 0, &cell, 1, rho, NULL);
        const struct channel_report *r;
        assert_int_equal(channel_receive(&ch, &r), 1);
        double count = r[0].rho * 0.1;
        assert_near(count, round(count), 1e-9);
        sum += r[0].rho;
        sum2 += r[0].rho * r[0].rho;
    }
    double mean = sum / n, var = sum2 / n - mean * mean;
    if (fabs(mean - 32.0) > 0.3)
        fail_msg("mean %.3f, expected 32 +- 0.3", mean);
    if (fabs(var / 320.0 - 1.0) > 0.03)
        fail_msg("variance %.2f, expected 320 +- 3 %%", var);
    channel_release(&ch);
}

/* Run channel_command for CAV 0 over steps 0..n-1 with u_sent[t]. */
static void command_series(const struct params *p, const double *u_sent, double *u_applied, int n)
{
    struct channel ch;
    open_channel(&ch, p, false);
    const int id = 0;
    for (int t = 0; t < n; t++) {
        channel_begin_step(&ch, t);
        channel_command(&ch, 1, &id, &u_sent[t], &u_applied[t], p->v_kmh);
    }
    channel_release(&ch);
}

/*
 * Commands: with k = 2 a command acts two steps after it was sent (V = 100
 * until then); with every message lost the actuator never leaves V; with
 * commands_exact the channel is bypassed.
 */
static void commands_late_and_lost(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    const double sent[6] = {50, 50, 60, 100, 100, 100};
    double got[6];
    p.latency_steps = 2;
    command_series(&p, sent, got, 6);
    const double late[6] = {100, 100, 50, 50, 60, 100};
    for (int t = 0; t < 6; t++)
        if (got[t] != late[t])
            fail_msg("k = 2, step %d: applied %g, expected %g", t, got[t], late[t]);
    p.latency_steps = 0;
    p.p_loss = 1.0;
    command_series(&p, sent, got, 6);
    for (int t = 0; t < 6; t++)
        assert_true(got[t] == 100.0);
    p.commands_exact = 1;
    command_series(&p, sent, got, 6);
    for (int t = 0; t < 6; t++)
        assert_true(got[t] == sent[t]);
}

/* A lost release leaves the actuator slowed until a later release arrives:
 * independent loss 0.5, the controller releases at step 1 and keeps
 * sending V; the actuator is at V from the first release that arrives on. */
static void lost_release_keeps_the_last_speed(void **state)
{
    (void)state;
    struct params p;
    setup(&p);
    p.p_loss = 0.5;
    double sent[40], got[40];
    sent[0] = 40.0;
    for (int t = 1; t < 40; t++)
        sent[t] = 100.0;
    command_series(&p, sent, got, 40);
    int first_v = -1;
    for (int t = 0; t < 40; t++) {
        if (got[t] == 100.0 && first_v < 0)
            first_v = t;
        if (first_v >= 0)
            assert_true(got[t] == 100.0); /* released stays released */
        else
            assert_true(got[t] == 40.0 || (t == 0 && got[t] == 100.0));
    }
    assert_true(first_v >= 0); /* 39 tries at 0.5: lost every time with p = 2^-39 */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(zero_channel_is_exact),
        cmocka_unit_test(independent_loss_rate),
        cmocka_unit_test(gilbert_elliott_rate_and_bursts),
        cmocka_unit_test(gilbert_elliott_partial_losses),
        cmocka_unit_test(latency_delays_by_exactly_k),
        cmocka_unit_test(lognormal_noise_mean_and_spread),
        cmocka_unit_test(counting_noise_is_poisson),
        cmocka_unit_test(commands_late_and_lost),
        cmocka_unit_test(lost_release_keeps_the_last_speed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
