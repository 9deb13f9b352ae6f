/*
 * fixtures.h - the parameters the unit tests start from, and the few calls
 * on a controller they share: the paper's parameters with every registered
 * controller's own block at its defaults (setup_params), the FD that the
 * controllers' hand-derived cases use (setup_params_control), a
 * controller's key set by its id, and a controller opened on its own block
 * as the loop opens it.
 *
 * Include it after <cmocka.h> and testutil.h (its checks are cmocka's).
 * Everything here is a static inline function, so a test program that uses
 * only part of it gets no unused-function warning.
 */
#ifndef CAVSIM_TEST_FIXTURES_H
#define CAVSIM_TEST_FIXTURES_H

#include <stdbool.h>

#include "control/controller.h"
#include "core/draw.h"
#include "core/params.h"
#include "util/diag.h"

/* The paper's cells: l / L = 5 km / 0.1 km. */
#define FIXTURE_N_CELLS 50

/* params_default with every controller's block at its defaults, checked:
 * the paper's 50 cells. */
static inline void setup_params(struct params *p)
{
    struct diag d;
    params_default(p);
    controller_params_default(p);
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(p->n_cells, FIXTURE_N_CELLS);
}

/* setup_params with the FD of the controllers' hand-derived cases:
 * sigma 40, sigma_b 25, V 100, u_min 30 (rho_d(110) = 31.25, lambda_d =
 * -100/3 km/h), checked. */
static inline void setup_params_control(struct params *p)
{
    struct diag d;
    setup_params(p);
    p->sigma = 40.0;
    p->sigma_b = 25.0;
    p->v_kmh = 100.0;
    p->u_min_kmh = 30.0;
    assert_int_equal(params_check(p, &d), CAV_OK);
    assert_int_equal(p->n_cells, FIXTURE_N_CELLS);
}

/* Key `id` of whichever controller has it, in p, set to v. */
static inline void set_controller_key(struct params *p, const char *id, double v)
{
    const struct controller_ops *ops = NULL;
    int k = -1;
    assert_true(controller_key_find(id, &ops, &k));
    controller_key_set(p, ops, k, v);
    assert_true(controller_key_get(p, ops, k) == v);
}

/* ops->open on its own block in p, as experiment.c opens it. */
static inline int fixture_open(const struct controller_ops *ops, const struct params *p,
                               const struct draw *dr, void **state, struct diag *d)
{
    const void *block = controller_block(p, ops);
    assert_non_null(block);
    return ops->open(ops, p, block, dr, state, d);
}

#endif
