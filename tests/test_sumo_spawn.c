/*
 * test_sumo_spawn.c - the children cavsim starts (sumo_spawn.h), with
 * /bin/sh standing in for SUMO: the child's output reaches the log, a
 * missing program is ENOENT, the child holds no descriptor but 0-2 (a pipe
 * of ours sees its end of file while the child lives), its signals are at
 * their defaults although ours are ignored, it is SIGKILLed when the
 * process that started it dies, and the log leaves no name in TMPDIR.
 */
#define _GNU_SOURCE /* PR_SET_CHILD_SUBREAPER, mkdtemp */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "plant/sumo_spawn.h"

extern char **environ;

/* sh -c SCRIPT, output to the log fd; its wait status. */
static int sh_status(const char *script, int log_fd)
{
    char *argv[] = {"sh", "-c", (char *)script, NULL};
    pid_t pid = sumo_spawn("sh", argv, environ, log_fd);
    assert_true(pid > 0);
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    return st;
}

static void output_goes_to_the_log(void **state)
{
    (void)state;
    int log = sumo_spawn_log();
    assert_true(log >= 0);
    int st = sh_status("echo out; echo err >&2; if read x; then echo read-something; fi", log);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 0);
    size_t len = 0;
    char *text = sumo_spawn_log_text(log, &len);
    assert_non_null(text);
    assert_string_equal(text, "out\nerr\n"); /* stdin is /dev/null: read fails */
    assert_int_equal(len, 8);
    free(text);
    close(log);
}

static void missing_program_is_enoent(void **state)
{
    (void)state;
    char *argv[] = {"cavsim-no-such-program", NULL};
    assert_int_equal(sumo_spawn("cavsim-no-such-program", argv, environ, 2), -ENOENT);
    char *argv2[] = {"/nonexistent/sumo", NULL};
    assert_int_equal(sumo_spawn("/nonexistent/sumo", argv2, environ, 2), -ENOENT);
}

static void child_holds_only_0_1_2(void **state)
{
    (void)state;
    int p[2];
    assert_int_equal(pipe(p), 0); /* not close-on-exec: would leak without the close_range */
    int log = sumo_spawn_log();
    assert_true(log >= 0);
    char script[160];
    snprintf(script, sizeof script,
             "for f in 0 1 2 3 %d %d %d; do [ -e /proc/$$/fd/$f ] && echo $f; done; sleep 2", p[0],
             p[1], log);
    char *argv[] = {"sh", "-c", script, NULL};
    pid_t pid = sumo_spawn("sh", argv, environ, log);
    assert_true(pid > 0);
    close(p[1]);
    char c;
    assert_int_equal(read(p[0], &c, 1), 0); /* end of file while the child sleeps */
    assert_int_equal(waitpid(pid, NULL, WNOHANG), 0);
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    char *text = sumo_spawn_log_text(log, NULL);
    assert_non_null(text);
    assert_string_equal(text, "0\n1\n2\n");
    free(text);
    close(p[0]);
    close(log);
}

static void signals_start_at_their_defaults(void **state)
{
    (void)state;
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigaction(SIGTERM, &ign, &old);
    int st = sh_status("kill -TERM $$; sleep 1; exit 3", 2);
    sigaction(SIGTERM, &old, NULL);
    assert_true(WIFSIGNALED(st));
    assert_int_equal(WTERMSIG(st), SIGTERM);
}

static void child_dies_with_its_parent(void **state)
{
    (void)state;
    /* the orphan comes to us, so that its end can be seen */
    assert_int_equal(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    int p[2];
    assert_int_equal(pipe(p), 0);
    pid_t mid = fork();
    assert_true(mid >= 0);
    if (mid == 0) { /* the parent: starts a long sleep, says its pid, dies */
        char *argv[] = {"sleep", "30", NULL};
        pid_t c = sumo_spawn("sleep", argv, environ, 2);
        ssize_t w = write(p[1], &c, sizeof c);
        _exit(w == (ssize_t)sizeof c && c > 0 ? 0 : 1);
    }
    close(p[1]);
    pid_t sleeper = 0;
    assert_int_equal(read(p[0], &sleeper, sizeof sleeper), (ssize_t)sizeof sleeper);
    close(p[0]);
    assert_true(sleeper > 0);
    int st = 0;
    assert_int_equal(waitpid(mid, &st, 0), mid);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    /* within a second (not 30): killed by SIGKILL */
    pid_t r = 0;
    for (int i = 0; i < 100 && (r = waitpid(sleeper, &st, WNOHANG)) == 0; i++)
        usleep(10000);
    if (r == 0)
        kill(sleeper, SIGKILL);
    assert_int_equal(r, sleeper);
    assert_true(WIFSIGNALED(st));
    assert_int_equal(WTERMSIG(st), SIGKILL);
    assert_int_equal(prctl(PR_SET_CHILD_SUBREAPER, 0), 0);
}

static void log_has_no_name_in_tmpdir(void **state)
{
    (void)state;
    char dir[] = "/tmp/test_sumo_spawn.XXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *old = getenv("TMPDIR");
    char *saved = old ? strdup(old) : NULL;
    setenv("TMPDIR", dir, 1);
    int log = sumo_spawn_log();
    if (saved) {
        setenv("TMPDIR", saved, 1);
        free(saved);
    } else {
        unsetenv("TMPDIR");
    }
    assert_true(log >= 0);
    assert_true(fcntl(log, F_GETFD) & FD_CLOEXEC);
    assert_int_equal(write(log, "abc", 3), 3);
    int entries = 0;
    DIR *dp = opendir(dir);
    assert_non_null(dp);
    for (struct dirent *e; (e = readdir(dp));)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            entries++;
    closedir(dp);
    assert_int_equal(entries, 0);
    size_t len = 0;
    char *text = sumo_spawn_log_text(log, &len);
    assert_non_null(text);
    assert_string_equal(text, "abc");
    free(text);
    close(log);
    assert_int_equal(rmdir(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(output_goes_to_the_log),
        cmocka_unit_test(missing_program_is_enoent),
        cmocka_unit_test(child_holds_only_0_1_2),
        cmocka_unit_test(signals_start_at_their_defaults),
        cmocka_unit_test(child_dies_with_its_parent),
        cmocka_unit_test(log_has_no_name_in_tmpdir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
