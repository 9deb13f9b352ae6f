/*
 * test_sweep_meta.c - the sidecar FILE.meta (sweep_meta.h): a sidecar
 * written by hand is valid and gives its grid; each field made nonsense in
 * turn is refused naming that field; written and read back it is the same;
 * two sidecars that differ in a setting that changes rows, or (for a merge)
 * in runs, are refused naming it.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/sweep_meta.h"

static void valid_meta(struct sweep_meta *m)
{
    memset(m, 0, sizeof *m);
    snprintf(m->format, sizeof m->format, "%s", SWEEP_META_FORMAT);
    snprintf(m->fingerprint, sizeof m->fingerprint, "0123456789abcdef");
    snprintf(m->seed, sizeof m->seed, "7");
    snprintf(m->plant, sizeof m->plant, "ctm");
    snprintf(m->gap_km, sizeof m->gap_km, "0.5,1");
    snprintf(m->p_probe, sizeof m->p_probe, "0.1");
    snprintf(m->p_actuator, sizeof m->p_actuator, "0.3,0.5,1");
    snprintf(m->cases, sizeof m->cases, "none,full");
    snprintf(m->runs, sizeof m->runs, "20");
    snprintf(m->shard, sizeof m->shard, "2/3");
}

static void valid_gives_the_grid(void **state)
{
    (void)state;
    struct sweep_meta m;
    struct sweep_grid g;
    struct diag d;
    valid_meta(&m);
    assert_int_equal(sweep_meta_validate(&m, "x.meta", &g, &d), CAV_OK);
    assert_int_equal(g.n_gap, 2);
    assert_true(g.gap_km[1] == 1.0);
    assert_int_equal(g.n_actuator, 3);
    assert_int_equal(g.n_cases, 2);
    assert_int_equal(g.cases[1], CASE_FULL);
    assert_int_equal(g.runs, 20);
    assert_int_equal(g.n_noise, 0);
}

/* Each bad value of a field, and the field it must be named as. */
static void each_bad_field_is_named(void **state)
{
    (void)state;
    static const struct {
        size_t off, size;
        const char *value, *field;
    } bad[] = {
#define B(f, v) {offsetof(struct sweep_meta, f), sizeof(((struct sweep_meta *)0)->f), v, #f}
        B(fingerprint, "0123456789abcde"),
        B(fingerprint, "0123456789abcdeX"),
        B(seed, "-1"),
        B(seed, ""),
        B(plant, "vissim"),
        B(gap_km, "0.5,"),
        B(gap_km, "0.5,,1"),
        B(p_probe, "x"),
        B(p_actuator, ""),
        B(cases, "full,none"),
        B(cases, "none,none"),
        B(cases, "none,fast"),
        B(runs, "0"),
        B(runs, "3x"),
        B(shard, "4/3"),
        B(noise, "1,"),
        B(observer, "paper,kalman"),
#undef B
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct sweep_meta m;
        struct sweep_grid g;
        struct diag d;
        valid_meta(&m);
        snprintf((char *)&m + bad[i].off, bad[i].size, "%s", bad[i].value);
        diag_clear(&d);
        assert_int_equal(sweep_meta_validate(&m, "x.meta", &g, &d), CAV_ECONFLICT);
        assert_string_equal(d.field, bad[i].field);
        assert_string_equal(d.file, "x.meta");
    }
}

static void write_read_compare(void **state)
{
    (void)state;
    char dir[] = "/tmp/cavsim_meta_XXXXXX", path[256];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/s.csv.meta", dir);
    struct sweep_meta *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_true(a && b);
    valid_meta(a);
    snprintf(a->command, sizeof a->command, "sweep x\ny"); /* written on one line */
    struct diag d;
    int err = 0;
    assert_int_equal(sweep_meta_write(a, path, &d), CAV_OK);
    assert_int_equal(sweep_meta_read(b, path, &err, &d), CAV_OK);
    assert_string_equal(b->command, "sweep x y");
    assert_string_equal(b->gap_km, a->gap_km);
    assert_int_equal(sweep_meta_compare(a, "a", b, "b", "f", true, &d), CAV_OK);
    /* another seed: refused naming it */
    snprintf(b->seed, sizeof b->seed, "8");
    assert_int_equal(sweep_meta_compare(a, "a", b, "b", "f", false, &d), CAV_ECONFLICT);
    assert_non_null(strstr(d.reason, "seed=7"));
    /* other runs: a resume may add runs, the shards of a merge may not */
    snprintf(b->seed, sizeof b->seed, "7");
    snprintf(b->runs, sizeof b->runs, "3");
    assert_int_equal(sweep_meta_compare(a, "a", b, "b", "f", false, &d), CAV_OK);
    assert_int_equal(sweep_meta_compare(a, "a", b, "b", "f", true, &d), CAV_ECONFLICT);
    assert_non_null(strstr(d.reason, "runs=20"));
    /* no sidecar: ENOENT */
    snprintf(path, sizeof path, "%s/none.meta", dir);
    assert_int_equal(sweep_meta_read(b, path, &err, &d), CAV_EIO);
    assert_int_equal(err, 2 /* ENOENT */);
    snprintf(path, sizeof path, "%s/s.csv.meta", dir);
    unlink(path);
    rmdir(dir);
    free(a);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(valid_gives_the_grid),
        cmocka_unit_test(each_bad_field_is_named),
        cmocka_unit_test(write_read_compare),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
