/*
 * test_observer_update.c - one update of each observer against numbers
 * worked out by hand, without the code under test:
 *
 *   1. the paper's observer (observer.c, Sec. IV-A): a measured cell
 *      overwrites rho_hat, and the prediction is one step of the extended
 *      CTM from it, every flux written out below from the equations;
 *      its inflow is q0, its wave heads step lambda_d T;
 *   2. the EnKF's analysis (observer_enkf.c): for a report y of cell j
 *      with variance R on a three-member ensemble, the mean moves by the
 *      Kalman gain K_i = w_i P_ij / (P_jj + R) times the innovation (w_i
 *      the Gaspari-Cohn weight of the distance), and the spread of cell j
 *      shrinks to the Kalman posterior's, P_jj R / (P_jj + R): the
 *      square-root filter's alpha = 1 / (1 + sqrt(R / (P_jj + R))) scales
 *      the anomalies by 1 - alpha K; a mean of n reports has variance R / n.
 *
 * The paper's road: V = 100, W = 50 km/h, sigma = 40, P = 120 veh/km,
 * alpha = 0.25, L = 0.1 km, T = 3.6 s (T / L = 0.01 h/km), q0 = 3200 veh/h.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <math.h>

#include "estimation/observer.h"
#include "estimation/observer_enkf.h"
#include "estimation/tracker.h"

static void paper(struct params *p)
{
    struct diag d;
    params_default(p);
    assert_int_equal(params_check(p, &d), CAV_OK);
}

/*
 * rho_hat = q0 / V = 32 everywhere, then cell 10 measured at 80.  The
 * fluxes of the step (send = min(V rho, Q(rho)), Q(rho) = min(V sigma,
 * W (P - (1 - alpha) sigma - alpha rho)); receive = min(V sigma, W (P - rho))):
 *   entry: min(q0 = 3200, V sigma = 4000, W (P - 32) = 4400) = 3200;
 *   edges between cells at 32: min(3200, 4400) = 3200;
 *   9 -> 10: min(3200, W (P - 80) = 2000) = 2000 (the jam's supply);
 *   10 -> 11: min(V 80 = 8000, W (90 - 20) = 3500, 4400) = 3500 (capacity
 *   with the drop);  the exit: min(3200, V sigma) = 3200.
 * So rho_9 = 32 + 0.01 (3200 - 2000) = 44, rho_10 = 80 + 0.01 (2000 -
 * 3500) = 65, rho_11 = 32 + 0.01 (3500 - 3200) = 35, every other cell 32.
 */
static void paper_observer_measures_then_predicts(void **state)
{
    (void)state;
    struct params p;
    paper(&p);
    struct observer o;
    assert_int_equal(observer_init(&o, &p), CAV_OK);
    assert_double_equal(o.inflow_vehh, 3200.0, 0.0);
    /* lambda_d = -V (1 - alpha) sigma / (P - (1 - alpha) sigma) = -100 x 30
     * / 90 km/h; times T = 0.001 h: -1/30 km a step */
    assert_near(o.head_step_km, -1.0 / 30.0, 1e-12);
    for (int i = 0; i < p.n_cells; i++)
        assert_near(o.est.rho[i], 32.0, 1e-12);
    observer_begin(&o);
    observer_measure(&o, 10, 80.0, NAN);
    observer_measure(&o, -1, 99.0, NAN);        /* outside the road: ignored */
    observer_measure(&o, p.n_cells, 99.0, NAN); /* ignored */
    assert_true(o.measured[10] && !o.measured[9] && !o.measured[11]);
    assert_double_equal(o.est.rho[10], 80.0, 0.0);
    struct tracker tr;
    tracker_init(&tr);
    observer_predict(&o, &p, &tr, NULL, 0);
    for (int i = 0; i < p.n_cells; i++) {
        double want = i == 9 ? 44.0 : i == 10 ? 65.0 : i == 11 ? 35.0 : 32.0;
        assert_near(o.est.rho[i], want, 1e-9);
    }
    observer_release(&o);
}

/* A three-member ensemble with every cell at 30 but cells 10..14; a report
 * of cell 10. */
static void ensemble(struct enkf *kf, struct params *p, double loc_km)
{
    paper(p);
    p->enkf_members = 3;
    p->enkf_obs_sd = 2.0; /* R = 4 for one report */
    p->enkf_obs_rel = 0.0;
    p->enkf_loc_km = loc_km;
    struct diag d;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(enkf_init(kf, p, 1), CAV_OK);
    /* cell 10: 28 30 32 (anomalies -2 0 2, P_jj = 8 / 2 = 4); cell 11
     * twice those (P_ij = 16 / 2 = 8); cell 12 the opposite (P_ij = -4);
     * cells 13 and 14 as cell 10 (P_ij = 4) */
    const double col[5][3] = {{28, 30, 32}, {26, 30, 34}, {32, 30, 28}, {28, 30, 32}, {28, 30, 32}};
    for (int m = 0; m < 3; m++)
        for (int i = 0; i < p->n_cells; i++)
            gsl_matrix_set(kf->x, (size_t)m, (size_t)i, i >= 10 && i <= 14 ? col[i - 10][m] : 30.0);
}

/*
 * y = 36 for cell 10, R = 4: P_jj + R = 8, innovation 6, alpha = 1 / (1 +
 * sqrt(1/2)) = 0.585786.  Localisation c = 0.2 km: a cell away is r =
 * 0.5, GC = -0.5^5/4 + 0.5^4/2 + 5 0.5^3/8 - 5 0.5^2/3 + 1 = 0.684896; two,
 * r = 1: 5/24; three, r = 1.5: 1.5^5/12 - 1.5^4/2 + 5 1.5^3/8 + 5 1.5^2/3
 * - 5 1.5 + 4 - 2/4.5 = 0.016493; four, r = 2: 0.
 *   cell 10: K = 4/8 = 0.5, mean 30 + 3 = 33; anomalies (1 - alpha/2)
 *            (-2, 0, 2) = sqrt(1/2) (-2, 0, 2): variance 4 / 2 = 2 =
 *            P R / (P + R) = 16 / 8;
 *   cell 11: K = 0.684896 x 8/8, mean 30 + 6 x 0.684896 = 34.109375;
 *   cell 12: K = 5/24 x (-4)/8, mean 30 - 0.625 = 29.375;
 *   cell 13: K = 0.016493 x 4/8, mean 30 + 0.049479;
 *   cell 14: out of reach, unchanged; cell 9 (no spread): unchanged.
 */
static void enkf_gain_and_spread_of_one_report(void **state)
{
    (void)state;
    struct params p;
    struct enkf kf;
    ensemble(&kf, &p, 0.2);
    enkf_assimilate(&kf, 10, 36.0, 1);
    double rho[PARAMS_MAX_CELLS], sd[PARAMS_MAX_CELLS];
    enkf_mean(&kf, rho, sd);
    const double gc1 = 0.68489583333333333, gc3 = 0.016493055555555556;
    assert_near(rho[10], 33.0, 1e-12);
    assert_near(sd[10], sqrt(2.0), 1e-12);
    assert_near(gsl_matrix_get(kf.x, 2, 10) - gsl_matrix_get(kf.x, 0, 10), 4.0 * sqrt(0.5), 1e-12);
    assert_near(rho[11], 30.0 + 6.0 * gc1, 1e-12);
    assert_near(rho[12], 30.0 - 6.0 * 5.0 / 24.0 * 0.5, 1e-12);
    assert_near(rho[13], 30.0 + 6.0 * gc3 * 0.5, 1e-12);
    assert_near(rho[14], 30.0, 1e-12);
    assert_near(sd[14], 2.0, 1e-12); /* (4 + 0 + 4) / 2, untouched */
    assert_near(rho[9], 30.0, 1e-12);
    assert_near(sd[9], 0.0, 1e-12);
    /* cell 11's anomalies: (-4, 0, 4) - alpha K (-2, 0, 2) */
    double alpha = 1.0 / (1.0 + sqrt(0.5));
    assert_near(sd[11], 4.0 - 2.0 * alpha * gc1, 1e-12); /* sd of (-a, 0, a) is a */
    enkf_release(&kf);
}

/*
 * The mean of two reports: R = 4 / 2 = 2, K = 4 / 6 = 2/3, the mean of
 * cell 10 30 + 6 x 2/3 = 34, its variance 4 x 2 / 6 = 4/3; localisation
 * c = 0.05 km: a cell away is r = 2, so no other cell moves.
 */
static void enkf_mean_of_two_reports(void **state)
{
    (void)state;
    struct params p;
    struct enkf kf;
    ensemble(&kf, &p, 0.05);
    enkf_assimilate(&kf, 10, 36.0, 2);
    double rho[PARAMS_MAX_CELLS], sd[PARAMS_MAX_CELLS];
    enkf_mean(&kf, rho, sd);
    assert_near(rho[10], 34.0, 1e-12);
    assert_near(sd[10] * sd[10], 4.0 / 3.0, 1e-12);
    assert_near(rho[11], 30.0, 1e-12);
    assert_near(sd[11], 4.0, 1e-12);
    enkf_release(&kf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_observer_measures_then_predicts),
        cmocka_unit_test(enkf_gain_and_spread_of_one_report),
        cmocka_unit_test(enkf_mean_of_two_reports),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
