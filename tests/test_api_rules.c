/*
 * test_api_rules.c - the rules of every call of include/cavsim.h ("The
 * rules of every call", "Threads and processes"): a table that calls every
 * entry point with a NULL handle, NULL arguments and out of order, each
 * answered with CAVSIM_EMISUSE and a message; a double close; the message
 * of the last call only; the plant and output directory fixed while a run
 * is in progress; a refused reset that keeps the run before it; commands to
 * probes, inactive CAVs and duplicate ids; the stop check's own code;
 * memory returned by close; an output directory of the user's refused;
 * two handles in two threads; a handle inherited by fork.
 */
#define _GNU_SOURCE /* mallinfo2 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cavsim.h>
#include <malloc.h>
#include <pthread.h>
#include <sys/wait.h>

#include "testutil.h"

/* 20 cells of 0.1 km, 100 steps of 3.6 s, one wave in the first 0.05 h. */
static const char scenario_text[] = "[scenario]\nname = apirules\n"
                                    "[road]\nroad_km = 2\ncell_km = 0.1\nstep_s = 3.6\n"
                                    "duration_h = 0.1\n"
                                    "[waves]\nwaves_min = 1\nwaves_max = 1\n"
                                    "wave_start_max_h = 0.05\n"
                                    "[run]\nseed = 7\n";

static cavsim_sim *open_text(const char *const *set, int n)
{
    char err[512];
    cavsim_sim *sim = NULL;
    if (cavsim_open(NULL, scenario_text, set, n, &sim, err, sizeof err) != CAVSIM_OK)
        fail_msg("cavsim_open: %s", err);
    return sim;
}

/* rc is CAVSIM_EMISUSE and sim's message is not empty. */
#define assert_misuse(sim, call)                                                                   \
    do {                                                                                           \
        int rc_ = (call);                                                                          \
        if (rc_ != CAVSIM_EMISUSE)                                                                 \
            fail_msg("%s returned %d, expected CAVSIM_EMISUSE", #call, rc_);                       \
        if ((sim) && cavsim_errmsg(sim)[0] == '\0')                                                \
            fail_msg("%s: CAVSIM_EMISUSE without a message", #call);                               \
    } while (0)

/* Every entry point that takes a handle, given NULL. */
static void test_null_handle_every_call(void **state)
{
    (void)state;
    int i[4];
    double v[4];
    char buf[16];
    assert_misuse(NULL, cavsim_set_plant(NULL, "ctm", NULL, 0));
    assert_misuse(NULL, cavsim_set_output_dir(NULL, NULL));
    assert_misuse(NULL, cavsim_set_stop(NULL, NULL, NULL, NULL));
    assert_misuse(NULL, cavsim_reset(NULL, 1, NULL, NULL));
    assert_misuse(NULL, cavsim_step(NULL));
    assert_misuse(NULL, cavsim_run(NULL));
    assert_misuse(NULL, cavsim_done(NULL));
    assert_misuse(NULL, cavsim_finish(NULL));
    assert_misuse(NULL, cavsim_n_cells(NULL));
    assert_misuse(NULL, cavsim_n_steps(NULL));
    assert_misuse(NULL, cavsim_step_index(NULL));
    assert_true(isnan(cavsim_time_s(NULL)));
    assert_true(isnan(cavsim_tts_veh_h(NULL)));
    assert_misuse(NULL, cavsim_param(NULL, "v_kmh", v));
    assert_misuse(NULL, cavsim_density(NULL, v, 4));
    assert_misuse(NULL, cavsim_estimate(NULL, v, 4));
    assert_misuse(NULL, cavsim_measured(NULL, i, 4));
    assert_misuse(NULL, cavsim_cav_count(NULL));
    assert_misuse(NULL, cavsim_cavs(NULL, i, i, v, v, v, i, i, 4));
    assert_misuse(NULL, cavsim_wave_count(NULL));
    assert_misuse(NULL, cavsim_waves(NULL, i, i, i, v, v, v, v, 4));
    assert_misuse(NULL, cavsim_command(NULL, 0, NULL, NULL));
    assert_misuse(NULL, cavsim_result_text(NULL, 0, buf, sizeof buf));
    assert_misuse(NULL, cavsim_result_value(NULL, 0, v));
    assert_string_equal(cavsim_errmsg(NULL), "no simulation");
    /* the calls without a handle: NULL and out-of-range answers */
    assert_int_equal(cavsim_result_index(NULL), -1);
    assert_null(cavsim_result_name(-1));
    assert_string_equal(cavsim_cav_type_name(-1), "unknown");
    assert_string_equal(cavsim_strerror(12345), "unknown code");
    cavsim_close(NULL);
}

/* The NULL arguments of open: no handle made, the message in errbuf. */
static void test_open_null_arguments(void **state)
{
    (void)state;
    char err[256];
    cavsim_sim *sim = (cavsim_sim *)err; /* must become NULL on a refusal with a place */
    const char *set[] = {"seed=3", NULL};
    assert_int_equal(cavsim_open(NULL, scenario_text, NULL, 0, NULL, err, sizeof err),
                     CAVSIM_EMISUSE);
    assert_non_null(strstr(err, "sim NULL"));
    assert_int_equal(cavsim_open(NULL, scenario_text, NULL, 2, &sim, err, sizeof err),
                     CAVSIM_EMISUSE);
    assert_null(sim);
    assert_non_null(strstr(err, "2 overrides but no array"));
    assert_int_equal(cavsim_open(NULL, scenario_text, set, 2, &sim, err, sizeof err),
                     CAVSIM_EMISUSE);
    assert_non_null(strstr(err, "override 1 is NULL"));
    assert_int_equal(cavsim_open(NULL, scenario_text, set, -1, &sim, err, sizeof err),
                     CAVSIM_EMISUSE);
    assert_int_equal(cavsim_open(NULL, scenario_text, set, 1, &sim, NULL, 0), CAVSIM_OK);
    cavsim_close(&sim);
    assert_null(sim);   /* close clears the pointer ... */
    cavsim_close(&sim); /* ... so a second close does nothing */
}

/* A handle without a run, and NULL arguments on a live handle. */
static void test_live_handle_misuse(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    int i[32];
    double v[32];
    char buf[16];
    const char *opts[] = {"sumo-step=0.2", NULL};
    assert_misuse(sim, cavsim_set_plant(sim, NULL, NULL, 0));
    assert_misuse(sim, cavsim_set_plant(sim, "sumo", NULL, 1));
    assert_misuse(sim, cavsim_set_plant(sim, "sumo", opts, 2));
    assert_non_null(strstr(cavsim_errmsg(sim), "option 1 is NULL"));
    assert_misuse(sim, cavsim_set_plant(sim, "sumo", opts, -1));
    assert_misuse(sim, cavsim_step(sim));
    assert_misuse(sim, cavsim_run(sim));
    assert_misuse(sim, cavsim_finish(sim));
    assert_misuse(sim, cavsim_done(sim)); /* finding 16: with a message */
    assert_non_null(strstr(cavsim_errmsg(sim), "reset"));
    assert_misuse(sim, cavsim_step_index(sim));
    assert_true(isnan(cavsim_time_s(sim)));
    assert_misuse(sim, cavsim_cav_count(sim));
    assert_non_null(strstr(cavsim_errmsg(sim), "reset"));
    assert_misuse(sim, cavsim_wave_count(sim));
    assert_misuse(sim, cavsim_density(sim, v, 32));
    assert_misuse(sim, cavsim_cavs(sim, i, i, v, v, v, i, i, 32));
    assert_misuse(sim, cavsim_waves(sim, i, i, i, v, v, v, v, 32));
    assert_misuse(sim, cavsim_command(sim, 0, NULL, NULL));
    assert_misuse(sim, cavsim_result_text(sim, 0, buf, sizeof buf));
    assert_misuse(sim, cavsim_param(sim, NULL, v));
    assert_misuse(sim, cavsim_param(sim, "v_kmh", NULL));
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_misuse(sim, cavsim_density(sim, NULL, 32));
    assert_misuse(sim, cavsim_estimate(sim, NULL, 32));
    assert_misuse(sim, cavsim_measured(sim, NULL, 32));
    assert_misuse(sim, cavsim_cavs(sim, i, NULL, NULL, NULL, NULL, NULL, NULL, -1));
    assert_misuse(sim, cavsim_waves(sim, i, NULL, NULL, NULL, NULL, NULL, NULL, -1));
    assert_misuse(sim, cavsim_command(sim, 1, NULL, v));
    assert_misuse(sim, cavsim_command(sim, -1, i, v));
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    assert_misuse(sim, cavsim_result_text(sim, 0, NULL, 16));
    assert_misuse(sim, cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), NULL));
    cavsim_close(&sim);
}

/* Finding 16: the message is the last failing call's; a success clears it. */
static void test_no_stale_message(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    double v;
    assert_int_equal(cavsim_param(sim, "no_such_key", &v), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "no_such_key"));
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_string_equal(cavsim_errmsg(sim), "");
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    assert_int_equal(cavsim_done(sim), 1);
    assert_string_equal(cavsim_errmsg(sim), "");
    assert_misuse(sim, cavsim_step(sim));
    assert_non_null(strstr(cavsim_errmsg(sim), "finished"));
    assert_int_equal(cavsim_done(sim), 1);
    assert_string_equal(cavsim_errmsg(sim), ""); /* not the step's message */
    cavsim_close(&sim);
}

/* Finding 11: plant and output directory not while a run is in progress
 * (from its reset to its finish); after the finish, for the next run. */
static void test_plant_and_dir_fixed_by_a_run(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(temp_dir(dir, sizeof dir, "apirules"), 0);
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_misuse(sim, cavsim_set_output_dir(sim, dir));
    assert_non_null(strstr(cavsim_errmsg(sim), "in progress"));
    assert_misuse(sim, cavsim_set_plant(sim, "sumo", NULL, 0));
    assert_misuse(sim, cavsim_set_plant(sim, "ctm", NULL, 0));
    for (int k = 0; cavsim_done(sim) == 0; k++)
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    assert_misuse(sim, cavsim_set_output_dir(sim, dir)); /* stepped to its end, not finished */
    assert_int_equal(rmdir(dir), 0);                     /* nothing was written into it */
    assert_int_equal(cavsim_finish(sim), CAVSIM_OK);
    assert_int_equal(cavsim_set_output_dir(sim, dir), CAVSIM_OK); /* for the next run */
    assert_int_equal(cavsim_set_plant(sim, "ctm", NULL, 0), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 2, "none", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    cavsim_close(&sim);
    snprintf(path, sizeof path, "%s/params.ini", dir);
    assert_int_equal(access(path, R_OK), 0);
    remove_tree(dir);
}

/* The record of a run: its case and TTS, by the library's own columns. */
static void result_of(cavsim_sim *sim, char *case_name, size_t size, double *tts)
{
    assert_int_equal(cavsim_result_text(sim, cavsim_result_index("case"), case_name, size),
                     CAVSIM_OK);
    assert_int_equal(cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), tts), CAVSIM_OK);
}

/* Finding 19: a refused reset leaves the run before it, finished or not. */
static void test_refused_reset_keeps_the_run(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_reset(sim, 3, "none", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    char c0[32], c1[32];
    double tts0, tts1;
    result_of(sim, c0, sizeof c0, &tts0);
    assert_int_equal(cavsim_reset(sim, 4, "sideways", NULL), CAVSIM_EINVAL);
    assert_int_equal(cavsim_reset(sim, 4, "adaptive", "nobody"), CAVSIM_EINVAL);
    assert_int_equal(cavsim_done(sim), 1);
    result_of(sim, c1, sizeof c1, &tts1);
    assert_string_equal(c1, "none");
    assert_true(tts1 == tts0);
    /* a run in progress stays where it was, and runs on */
    assert_int_equal(cavsim_reset(sim, 3, "adaptive", NULL), CAVSIM_OK);
    for (int k = 0; k < 5; k++)
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 3, "sideways", NULL), CAVSIM_EINVAL);
    assert_int_equal(cavsim_step_index(sim), 5);
    assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    cavsim_close(&sim);
}

/* The first CAV of type want on the road (stepping until one is), or -1. */
static int find_type(cavsim_sim *sim, int want)
{
    while (cavsim_done(sim) == 0) {
        int id[64], type[64];
        int n = cavsim_cavs(sim, id, type, NULL, NULL, NULL, NULL, NULL, 64);
        assert_true(n >= 0);
        for (int k = 0; k < n; k++)
            if (type[k] == want)
                return id[k];
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    }
    return -1;
}

/* Finding 12 and 9: only an actuator is slowed; an id once per call. */
static void test_commands_only_to_actuators(void **state)
{
    (void)state;
    const char *set[] = {"p_probe=0.5", "p_actuator=0.5"};
    cavsim_sim *sim = open_text(set, 2);
    assert_int_equal(cavsim_reset(sim, 5, "full", NULL), CAVSIM_OK);
    int probe = find_type(sim, 1);
    assert_true(probe >= 0);
    double u = 30.0, v_kmh = 0.0;
    assert_int_equal(cavsim_param(sim, "v_kmh", &v_kmh), CAVSIM_OK);
    assert_int_equal(cavsim_command(sim, 1, &probe, &u), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "a probe, not an actuator"));
    assert_int_equal(cavsim_command(sim, 1, &probe, &v_kmh), CAVSIM_OK); /* a release */
    int act = find_type(sim, 2);
    assert_true(act >= 0);
    int twice[2] = {act, act};
    double us[2] = {40.0, 50.0};
    assert_int_equal(cavsim_command(sim, 2, twice, us), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "given twice"));
    assert_int_equal(cavsim_command(sim, 1, &act, &us[0]), CAVSIM_OK);
    cavsim_close(&sim);

    /* no waves and no controller: a probe's speed stays its own */
    const char *inactive[] = {"p_probe=0", "p_actuator=0"};
    sim = open_text(inactive, 2);
    assert_int_equal(cavsim_reset(sim, 5, "none", NULL), CAVSIM_OK);
    int idle = find_type(sim, 0);
    assert_true(idle >= 0);
    assert_int_equal(cavsim_command(sim, 1, &idle, &u), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "inactive, not an actuator"));
    cavsim_close(&sim);
}

static int stop_after(void *ctx)
{
    int *left = ctx;
    return --*left < 0 ? 2 : 0;
}

/* The stop check's own code: CAVSIM_EINTR, not CAVSIM_EIO. */
static void test_stop_is_eintr(void **state)
{
    (void)state;
    cavsim_sim *sim = open_text(NULL, 0);
    int left = 10;
    assert_int_equal(cavsim_set_stop(sim, stop_after, &left, "here"), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_EINTR);
    assert_non_null(strstr(cavsim_errmsg(sim), "here: interrupted by signal 2"));
    assert_string_equal(cavsim_strerror(CAVSIM_EINTR), "interrupted");
    /* without the check, the next run is whole */
    assert_int_equal(cavsim_set_stop(sim, NULL, NULL, NULL), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    cavsim_close(&sim);
}

/* Each code of the header has a name of its own; the header is the library's. */
static void test_codes_and_version(void **state)
{
    (void)state;
    const int codes[] = {CAVSIM_OK,     CAVSIM_EINVAL, CAVSIM_EPARSE,  CAVSIM_EIO,
                         CAVSIM_ENOMEM, CAVSIM_EPLANT, CAVSIM_EMISUSE, CAVSIM_EINTR};
    const int n = (int)(sizeof codes / sizeof codes[0]);
    for (int a = 0; a < n; a++) {
        assert_string_not_equal(cavsim_strerror(codes[a]), "unknown code");
        for (int b = 0; b < a; b++)
            assert_string_not_equal(cavsim_strerror(codes[a]), cavsim_strerror(codes[b]));
    }
    assert_string_equal(cavsim_strerror(-6), "unknown code"); /* ECONFLICT is not the API's */
    assert_string_equal(cavsim_version(), CAVSIM_VERSION);
    assert_int_equal(cavsim_version_number(), CAVSIM_VERSION_NUMBER);
    assert_int_equal(cavsim_api_version(), CAVSIM_API_VERSION);
    int x = 0, y = 0, z = 0;
    assert_int_equal(sscanf(CAVSIM_VERSION, "%d.%d.%d", &x, &y, &z) >= 2, 1);
    assert_int_equal(CAVSIM_VERSION_NUMBER, x * 1000000 + y * 1000 + z);
}

/* Heap bytes in use (glibc's count). */
static size_t heap_in_use(void)
{
    return mallinfo2().uordblks;
}

/* Finding 15: close frees a finished run's result; 200 runs hold no more
 * memory than one (a leak of the result row, ~50 KB a run, is 10 MB). */
static void test_close_frees_the_result(void **state)
{
    (void)state;
    size_t after_first = 0;
    for (int k = 0; k < 201; k++) {
        cavsim_sim *sim = open_text(NULL, 0);
        assert_int_equal(cavsim_reset(sim, (unsigned long long)k, "adaptive", NULL), CAVSIM_OK);
        assert_int_equal(cavsim_run(sim), CAVSIM_OK);
        double tts;
        assert_int_equal(cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), &tts), 0);
        cavsim_close(&sim);
        if (k == 0)
            after_first = heap_in_use();
    }
    size_t grew = heap_in_use() - after_first;
    if (heap_in_use() > after_first + 256 * 1024)
        fail_msg("200 runs kept %zu bytes", grew);
}

/* Finding 19: an output directory holding the user's files is refused,
 * and nothing in it changes. */
static void test_user_dir_refused(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(temp_dir(dir, sizeof dir, "apirules"), 0);
    const char *names[] = {"density.csv", "notes.txt"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        fputs("mine\n", f);
        fclose(f);
    }
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_set_output_dir(sim, dir), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_EINVAL);
    assert_non_null(strstr(cavsim_errmsg(sim), "it holds notes.txt"));
    assert_misuse(sim, cavsim_step(sim)); /* no run */
    assert_int_equal(cavsim_set_output_dir(sim, NULL), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    cavsim_close(&sim);
    snprintf(path, sizeof path, "%s/density.csv", dir);
    FILE *f = fopen(path, "r");
    char line[16] = "";
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "mine\n");
    assert_null(fgets(line, sizeof line, f));
    fclose(f);
    remove_tree(dir);
}

/* The TTS of seed's adaptive run on a handle of its own. */
static void *run_seed(void *arg)
{
    double *out = arg;
    cavsim_sim *sim = open_text(NULL, 0);
    int rc = cavsim_reset(sim, (unsigned long long)out[0], "adaptive", NULL);
    for (int k = 0; rc == CAVSIM_OK && k < 3; k++) /* three runs in turn */
        if ((rc = cavsim_run(sim)) == CAVSIM_OK &&
            (rc = cavsim_result_value(sim, cavsim_result_index("tts_veh_h"), &out[1])) == 0 &&
            k < 2)
            rc = cavsim_reset(sim, (unsigned long long)out[0], "adaptive", NULL);
    out[2] = rc;
    cavsim_close(&sim);
    return NULL;
}

/* The header's rule: separate handles in two threads at once are
 * independent: each gives the run it gives alone. */
static void test_two_threads_two_handles(void **state)
{
    (void)state;
    double alone[2][3] = {{21, 0, 0}, {22, 0, 0}}, both[2][3] = {{21, 0, 0}, {22, 0, 0}};
    run_seed(alone[0]);
    run_seed(alone[1]);
    pthread_t t[2];
    for (int k = 0; k < 2; k++)
        assert_int_equal(pthread_create(&t[k], NULL, run_seed, both[k]), 0);
    for (int k = 0; k < 2; k++)
        assert_int_equal(pthread_join(t[k], NULL), 0);
    for (int k = 0; k < 2; k++) {
        assert_true(alone[k][2] == 0 && both[k][2] == 0);
        assert_true(alone[k][1] == both[k][1]);
    }
    assert_true(alone[0][1] != alone[1][1]); /* two draws, two runs */
}

/* Lines in path. */
static int count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    int lines = 0, c;
    while ((c = fgetc(f)) != EOF)
        lines += c == '\n';
    fclose(f);
    return lines;
}

/* A handle inherited by fork: refused in the child, and the child's close
 * flushes nothing of the parent's tables (a stdio buffer written twice
 * would add lines to density.csv). */
static void test_fork_child_leaves_the_parent_alone(void **state)
{
    (void)state;
    char dir[256], path[300];
    assert_int_equal(temp_dir(dir, sizeof dir, "apirules"), 0);
    snprintf(path, sizeof path, "%s/run", dir);
    cavsim_sim *sim = open_text(NULL, 0);
    assert_int_equal(cavsim_set_output_dir(sim, path), CAVSIM_OK);
    assert_int_equal(cavsim_reset(sim, 1, "adaptive", NULL), CAVSIM_OK);
    for (int k = 0; k < 30; k++)
        assert_int_equal(cavsim_step(sim), CAVSIM_OK);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int bad = cavsim_step(sim) != CAVSIM_EMISUSE ||
                  strstr(cavsim_errmsg(sim), "inherited by fork") == NULL;
        cavsim_close(&sim);
        _exit(bad || sim != NULL);
    }
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    assert_int_equal(cavsim_run(sim), CAVSIM_OK);
    cavsim_close(&sim);
    snprintf(path, sizeof path, "%s/run/density.csv", dir);
    assert_int_equal(count_lines(path), 1 + 20 * 100);
    remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_null_handle_every_call),
        cmocka_unit_test(test_open_null_arguments),
        cmocka_unit_test(test_live_handle_misuse),
        cmocka_unit_test(test_no_stale_message),
        cmocka_unit_test(test_plant_and_dir_fixed_by_a_run),
        cmocka_unit_test(test_refused_reset_keeps_the_run),
        cmocka_unit_test(test_commands_only_to_actuators),
        cmocka_unit_test(test_stop_is_eintr),
        cmocka_unit_test(test_codes_and_version),
        cmocka_unit_test(test_close_frees_the_result),
        cmocka_unit_test(test_user_dir_refused),
        cmocka_unit_test(test_two_threads_two_handles),
        cmocka_unit_test(test_fork_child_leaves_the_parent_alone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
