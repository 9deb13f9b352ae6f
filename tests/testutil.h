/*
 * testutil.h - what the cmocka test programs share: comparisons of doubles
 * that print both values and the tolerance when they fail, a temporary file,
 * and a hand-made draw.
 *
 * Include it after <cmocka.h> (and the headers cmocka needs before it):
 *
 *     #include <setjmp.h>
 *     #include <stdarg.h>
 *     #include <stddef.h>
 *     #include <stdint.h>
 *     #include <cmocka.h>
 *     #include "testutil.h"
 *
 * Everything here is a macro or a static inline function, so a test program
 * that uses only part of it gets no unused-function warning.
 */
#ifndef CAVSIM_TESTUTIL_H
#define CAVSIM_TESTUTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/draw.h"
#include "core/params.h"

/*
 * assert_near(a, b, tol): |a - b| < tol, strictly.  On failure it names the
 * expression and prints a, b, |a - b| and tol to 17 digits.  A NaN on
 * either side fails.  (cmocka's assert_float_equal works in float.)
 */
#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (a), b_ = (b), tol_ = (tol);                                                   \
        if (!(fabs(a_ - b_) < tol_))                                                               \
            fail_msg("%s = %.17g, expected %.17g: |difference| %.17g is not below %.17g", #a, a_,  \
                     b_, fabs(a_ - b_), tol_);                                                     \
    } while (0)

/*
 * assert_double_equal(a, b, eps): |a - b| <= eps, so eps = 0 asks for the
 * same double.  On failure it prints as assert_near does.
 */
#define assert_double_equal(a, b, eps)                                                             \
    do {                                                                                           \
        double a_ = (a), b_ = (b), eps_ = (eps);                                                   \
        if (!(fabs(a_ - b_) <= eps_))                                                              \
            fail_msg("%s = %.17g != %.17g: |difference| %.17g is above %.17g", #a, a_, b_,         \
                     fabs(a_ - b_), eps_);                                                         \
    } while (0)

/*
 * assert_not_near(a, b, tol): |a - b| > tol (the two differ by more than
 * tol); a NaN fails.  Prints both values and tol on failure.
 */
#define assert_not_near(a, b, tol)                                                                 \
    do {                                                                                           \
        double a_ = (a), b_ = (b), tol_ = (tol);                                                   \
        if (!(fabs(a_ - b_) > tol_))                                                               \
            fail_msg("%s = %.17g and %.17g: |difference| %.17g is not above %.17g", #a, a_, b_,    \
                     fabs(a_ - b_), tol_);                                                         \
    } while (0)

/*
 * temp_path(path, size): create a new empty file in $TMPDIR (or /tmp),
 * named cavsim_test_XXXXXX, and put its name in path.  The test removes it.
 */
static inline void temp_path(char *path, size_t size)
{
    const char *dir = getenv("TMPDIR");
    snprintf(path, size, "%s/cavsim_test_XXXXXX", dir && dir[0] ? dir : "/tmp");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
}

/*
 * temp_dir(dir, size, tag): make a new directory $TMPDIR/cavsim_<tag>_XXXXXX
 * (or under /tmp) and put its name in dir; 0, or -1 if it cannot be made
 * (a cmocka setup's return).  remove_tree(dir): rm -rf dir; 0 or -1 (a
 * teardown's return).
 */
static inline int temp_dir(char *dir, size_t size, const char *tag)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, size, "%s/cavsim_%s_XXXXXX", tmp && tmp[0] ? tmp : "/tmp", tag);
    return mkdtemp(dir) ? 0 : -1;
}

static inline int remove_tree(const char *dir)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/*
 * A hand-made draw: uniform initial density, one constant inflow block over
 * the whole run, at most one wave, and up to TEST_DRAW_MAX_CAVS actuators on
 * the road at t = 0.  Its arrays point
 * into the struct holding it, so it needs no draw_release().
 */
#define TEST_DRAW_MAX_CAVS 4

struct test_draw {
    struct draw dr;
    double rho0[PARAMS_MAX_CELLS];
    double inflow;
    struct draw_cav cav[TEST_DRAW_MAX_CAVS];
};

/*
 * make_draw(t, p, seed, rho0, inflow, wave, y0_km, n_cavs): the draw above
 * for p (checked): rho0 veh/km in every cell, inflow veh/h, wave (NULL: no
 * wave), and n_cavs actuators at y0_km[0..n_cavs) km (downstream first).
 */
static inline void make_draw(struct test_draw *t, const struct params *p, uint64_t seed,
                             double rho0, double inflow, const struct draw_wave *wave,
                             const double *y0_km, int n_cavs)
{
    assert_true(n_cavs >= 0 && n_cavs <= TEST_DRAW_MAX_CAVS);
    memset(t, 0, sizeof *t);
    t->dr.seed = seed;
    t->dr.n_cells = p->n_cells;
    for (int i = 0; i < p->n_cells; i++)
        t->rho0[i] = rho0;
    t->dr.rho0 = t->rho0;
    t->inflow = inflow;
    t->dr.inflow_vehh = &t->inflow;
    t->dr.n_blocks = 1;
    t->dr.block_s = p->duration_h * 3600.0;
    if (wave) {
        t->dr.n_waves = 1;
        t->dr.wave[0] = *wave;
    }
    for (int k = 0; k < n_cavs; k++)
        t->cav[k] = (struct draw_cav){-1.0, y0_km[k], CAV_ACTUATOR};
    t->dr.n_cavs = n_cavs;
    t->dr.cav = t->cav;
}

#endif
