/*
 * test_plant_registry.c - the plants by name (plant_registry.h), their
 * factories (plant_factory.h) and the one stop wrapper (plant_stop.h):
 * every kind is found by its own name and no other, the names message
 * lists them all, the capabilities are what the plants do (the CTM has no
 * gaps and continuous densities; SUMO reads gaps and counts vehicles), the
 * plant rule of every front end (default, options select the plant that
 * takes them, refusals naming the label), the scenario's model_plant
 * accepts exactly the registry's names, each kind makes a factory of its
 * own name, and a stop before open or before a step fails that call with
 * the signal and the place named.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "testutil.h"

#include <string.h>

#include "core/params.h"
#include "plant/plant_ctm.h"
#include "plant/plant_factory.h"
#include "plant/plant_registry.h"
#include "plant/plant_stop.h"

static void every_kind_by_its_name(void **state)
{
    (void)state;
    assert_true(plant_count() >= 2);
    for (int i = 0; i < plant_count(); i++) {
        const struct plant_kind *k = plant_at(i);
        assert_non_null(k);
        assert_ptr_equal(plant_find(k->name), k);
        for (int j = 0; j < i; j++)
            assert_string_not_equal(plant_at(j)->name, k->name);
    }
    assert_null(plant_at(plant_count()));
    assert_null(plant_at(-1));
    assert_null(plant_find("CTM")); /* names are exact */
    assert_null(plant_find(""));
    assert_null(plant_find(NULL));
    assert_ptr_equal(plant_default(), plant_at(0));
    char names[128];
    plant_names(names, sizeof names);
    assert_string_equal(names, "ctm or sumo");
}

/* What the plants do (plant_ctm.c, plant_sumo*.c). */
static void capabilities(void **state)
{
    (void)state;
    const struct plant_kind *ctm = plant_find("ctm"), *sumo = plant_find("sumo");
    assert_non_null(ctm);
    assert_non_null(sumo);
    assert_false(ctm->caps.local_view); /* cells, no gaps */
    assert_true(sumo->caps.local_view);
    assert_false(ctm->caps.counts); /* continuous densities: count noise applies */
    assert_true(sumo->caps.counts);
    assert_false(ctm->caps.options);
    assert_true(sumo->caps.options);
    assert_ptr_equal(plant_with_options(), sumo);
    assert_true(ctm->caps.uncontrolled_ignores_cavs);
    assert_false(sumo->caps.uncontrolled_ignores_cavs);
    assert_true(ctm->caps.signs && sumo->caps.signs);
}

static void resolve_rule(void **state)
{
    (void)state;
    const struct plant_kind *k;
    struct diag d;
    assert_int_equal(plant_resolve(NULL, false, "--plant", &k, &d), CAV_OK);
    assert_string_equal(k->name, "ctm");
    assert_int_equal(plant_resolve(NULL, true, "--plant", &k, &d), CAV_OK);
    assert_string_equal(k->name, "sumo");
    assert_int_equal(plant_resolve("sumo", true, "--plant", &k, &d), CAV_OK);
    assert_int_equal(plant_resolve("ctm", true, "--plant", &k, &d), CAV_EINVAL);
    assert_string_equal(d.file, "--plant");
    assert_string_equal(d.reason, "SUMO options given with --plant ctm");
    assert_int_equal(plant_resolve("ring", false, "plant", &k, &d), CAV_EINVAL);
    assert_null(k);
    assert_string_equal(d.file, "plant");
    assert_string_equal(d.reason, "unknown plant 'ring' (ctm or sumo)");
}

/* core/params.c lists the plants itself (it is below the registry): the
 * same names, and only those, as model_plant's values. */
static void model_plant_is_the_registry(void **state)
{
    (void)state;
    struct params p;
    struct diag d;
    for (int i = 0; i < plant_count(); i++) {
        params_default(&p);
        snprintf(p.model_plant, sizeof p.model_plant, "%s", plant_at(i)->name);
        assert_int_equal(params_check(&p, &d), CAV_OK);
    }
    params_default(&p);
    snprintf(p.model_plant, sizeof p.model_plant, "ring");
    assert_int_equal(params_check(&p, &d), CAV_EINVAL);
    assert_string_equal(d.field, "model_plant");
}

static void factories_of_each_kind(void **state)
{
    (void)state;
    struct diag d;
    for (int i = 0; i < plant_count(); i++) {
        struct plant_factory pf;
        assert_int_equal(plant_factory_make(plant_at(i), NULL, &pf, &d), CAV_OK);
        assert_string_equal(pf.name, plant_at(i)->name);
        assert_non_null(pf.open);
        assert_int_equal(pf.has_local_view, plant_at(i)->caps.local_view);
        assert_int_equal(pf.uncontrolled_ignores_cavs, plant_at(i)->caps.uncontrolled_ignores_cavs);
        plant_factory_release(&pf); /* nothing started: SUMO starts at open */
    }
}

static int stop_after; /* the stop check's answer once this many checks have passed */
static int checks;
static int stop_when(void *ctx)
{
    assert_ptr_equal(ctx, &stop_after);
    return checks++ >= stop_after ? 15 : 0;
}

static void stop_wrapper(void **state)
{
    (void)state;
    struct params p;
    params_default(&p);
    struct diag d;
    assert_int_equal(params_check(&p, &d), CAV_OK);
    struct draw dr;
    assert_int_equal(draw_make(&dr, &p, 7), CAV_OK);
    struct plant_stop_factory sf;
    plant_stop_wrap(&sf, &plant_ctm_factory, stop_when, &stop_after, "out/x");
    assert_string_equal(sf.f.name, "ctm");
    struct plant pl;
    checks = 0, stop_after = 0; /* stopped before the open: no plant */
    assert_int_equal(sf.f.open(sf.f.ctx, &p, &dr, NULL, &pl, &d), CAV_EIO);
    assert_string_equal(d.file, "out/x");
    assert_string_equal(d.reason, "interrupted by signal 15");
    checks = 0, stop_after = 3; /* the open's check, two steps, then the stop */
    assert_int_equal(sf.f.open(sf.f.ctx, &p, &dr, NULL, &pl, &d), CAV_OK);
    struct plant_view v;
    int rc = CAV_OK, steps = 0;
    while (rc == CAV_OK && steps < 10) {
        assert_int_equal(pl.ops->observe(pl.impl, &v, &d), CAV_OK);
        if ((rc = pl.ops->advance(pl.impl, &d)) == CAV_OK)
            steps++;
    }
    assert_int_equal(rc, CAV_EIO);
    assert_int_equal(steps, 2);
    pl.ops->destroy(pl.impl);
    struct plant_stop_factory plain; /* no stop: the inner factory itself */
    plant_stop_wrap(&plain, &plant_ctm_factory, NULL, NULL, NULL);
    assert_ptr_equal(plain.f.open, plant_ctm_factory.open);
    draw_release(&dr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_kind_by_its_name), cmocka_unit_test(capabilities),
        cmocka_unit_test(resolve_rule),           cmocka_unit_test(model_plant_is_the_registry),
        cmocka_unit_test(factories_of_each_kind), cmocka_unit_test(stop_wrapper),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
