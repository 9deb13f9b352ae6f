/*
 * test_safefile.c - the files cavsim writes: a symlink, a dangling symlink,
 * a FIFO or a directory in place of the file is refused and left exactly as
 * it was; temporaries are exclusive and committed by rename; a tree of
 * tables' headers only is told from one holding a row; mkdir -p names the
 * shallowest directory it made, and those parents go again, only while
 * empty and never above it.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testutil.h"
#include "util/safefile.h"

struct dirs {
    char dir[256];
    char path[320];
    char target[320];
};

static int setup(void **state)
{
    static struct dirs t;
    if (temp_dir(t.dir, sizeof t.dir, "safefile") != 0)
        return -1;
    snprintf(t.path, sizeof t.path, "%s/out.csv", t.dir);
    snprintf(t.target, sizeof t.target, "%s/precious", t.dir);
    *state = &t;
    return 0;
}

static int teardown(void **state)
{
    struct dirs *t = *state;
    return remove_tree(t->dir);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static long size_of(const char *path)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return (long)st.st_size;
}

static const enum safefile_mode all_modes[] = {SAFEFILE_TRUNCATE, SAFEFILE_APPEND,
                                               SAFEFILE_EXISTING, SAFEFILE_APPEND_EXISTING,
                                               SAFEFILE_EXCLUSIVE};

/* A symlink to an existing file: every mode refuses, the target keeps its bytes. */
static void symlink_refused_target_untouched(void **state)
{
    struct dirs *t = *state;
    write_text(t->target, "keep me\n");
    assert_int_equal(symlink(t->target, t->path), 0);
    for (size_t k = 0; k < sizeof all_modes / sizeof all_modes[0]; k++) {
        struct diag d;
        diag_clear(&d);
        assert_true(safefile_open(t->path, all_modes[k], &d) < 0);
        assert_string_equal(d.file, t->path);
        assert_non_null(
            strstr(d.reason, all_modes[k] == SAFEFILE_EXCLUSIVE ? "exists" : "symlink"));
    }
    assert_int_equal(size_of(t->target), 8);
    unlink(t->path);
    unlink(t->target);
}

/* A dangling symlink: its target is not created. */
static void dangling_symlink_creates_nothing(void **state)
{
    struct dirs *t = *state;
    assert_int_equal(symlink(t->target, t->path), 0);
    struct diag d;
    assert_null(safefile_fopen(t->path, SAFEFILE_TRUNCATE, &d));
    assert_null(safefile_fopen(t->path, SAFEFILE_APPEND, &d));
    assert_int_equal(access(t->target, F_OK), -1);
    unlink(t->path);
}

/* A FIFO without a reader: refused at once (no hang), for reading too. */
static void fifo_refused_without_blocking(void **state)
{
    struct dirs *t = *state;
    assert_int_equal(mkfifo(t->path, 0600), 0);
    struct diag d;
    assert_true(safefile_open(t->path, SAFEFILE_TRUNCATE, &d) < 0);
    assert_non_null(strstr(d.reason, "FIFO"));
    assert_true(safefile_open_read(t->path, &d) < 0);
    assert_non_null(strstr(d.reason, "FIFO"));
    unlink(t->path);
}

/* A directory in place of the file is refused. */
static void directory_refused(void **state)
{
    struct dirs *t = *state;
    assert_int_equal(mkdir(t->path, 0700), 0);
    struct diag d;
    assert_true(safefile_open(t->path, SAFEFILE_APPEND, &d) < 0);
    assert_true(safefile_open_read(t->path, &d) < 0);
    assert_non_null(strstr(d.reason, "directory"));
    rmdir(t->path);
}

/* Truncate empties a regular file; append adds; exclusive refuses an existing one. */
static void regular_file_modes(void **state)
{
    struct dirs *t = *state;
    struct diag d;
    write_text(t->path, "0123456789");
    FILE *f = safefile_fopen(t->path, SAFEFILE_APPEND, &d);
    assert_non_null(f);
    fputs("ab", f);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(size_of(t->path), 12);
    assert_true(safefile_open(t->path, SAFEFILE_EXCLUSIVE, &d) < 0);
    assert_int_equal(size_of(t->path), 12);
    int fd = safefile_open(t->path, SAFEFILE_TRUNCATE, &d);
    assert_true(fd >= 0);
    assert_true(fcntl(fd, F_GETFD) & FD_CLOEXEC);
    assert_false(fcntl(fd, F_GETFL) & O_NONBLOCK);
    close(fd);
    assert_int_equal(size_of(t->path), 0);
    unlink(t->path);
    assert_true(safefile_open(t->path, SAFEFILE_EXISTING, &d) < 0);
    assert_int_equal(safefile_exists(t->path), 0);
}

/* A temporary is new, lies beside its file, and replaces it only on commit. */
static void temporary_commits_by_rename(void **state)
{
    struct dirs *t = *state;
    struct diag d;
    write_text(t->path, "old\n");
    char tmp[400];
    FILE *f = safefile_temp_beside(t->path, tmp, sizeof tmp, &d);
    assert_non_null(f);
    assert_int_equal(strncmp(tmp, t->path, strlen(t->path)), 0);
    fputs("new contents\n", f);
    assert_int_equal(size_of(t->path), 4); /* untouched until the commit */
    assert_int_equal(safefile_commit(f, tmp, t->path, &d), CAV_OK);
    assert_int_equal(size_of(t->path), 13);
    assert_int_equal(access(tmp, F_OK), -1);
    unlink(t->path);
}

/* A tree holds nothing of a result while every file is at most one line. */
static void tree_of_headers_only(void **state)
{
    struct dirs *t = *state;
    char sub[320], deeper[340], file[400];
    assert_int_equal(safefile_tree_only_headers(t->dir, 2), 1); /* empty */
    write_text(t->path, "t_s,i,rho\n");
    snprintf(sub, sizeof sub, "%s/sumo", t->dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    snprintf(file, sizeof file, "%s/no_line_end.csv", sub);
    write_text(file, "t_s,i");
    assert_int_equal(safefile_tree_only_headers(t->dir, 2), 1);
    assert_int_equal(safefile_tree_only_headers(t->dir, 0), 0); /* deeper than allowed */
    snprintf(deeper, sizeof deeper, "%s/x", sub);
    assert_int_equal(mkfifo(deeper, 0600), 0); /* neither file nor directory */
    assert_int_equal(safefile_tree_only_headers(t->dir, 2), 0);
    assert_int_equal(unlink(deeper), 0);
    write_text(file, "t_s,i\n0"); /* one byte of a row */
    assert_int_equal(safefile_tree_only_headers(t->dir, 2), 0);
    assert_int_equal(safefile_remove_contents(t->dir, false), 0);
    assert_int_equal(safefile_tree_only_headers(t->dir, 2), 1); /* emptied, still there */
    assert_int_equal(access(t->dir, F_OK), 0);
    assert_int_equal(safefile_tree_only_headers("/nonexistent-dir-of-cavsim", 2), -1);
}

/* DIR/a exists; mkdir -p DIR/a/b/c makes DIR/a/b first. */
static void made_parents_go_again(void **state)
{
    struct dirs *t = *state;
    char a[300], b[320], c[340], top[400], other[400];
    snprintf(a, sizeof a, "%s/a", t->dir);
    snprintf(b, sizeof b, "%s/b", a);
    snprintf(c, sizeof c, "%s//c", b); /* a doubled separator: the same path */
    assert_int_equal(mkdir(a, 0777), 0);
    struct diag d;
    assert_int_equal(safefile_mkdirs_top(c, top, sizeof top, &d), CAV_OK);
    assert_string_equal(top, b);
    assert_int_equal(safefile_mkdirs_top(c, top, sizeof top, &d), CAV_OK);
    assert_string_equal(top, ""); /* there already */
    snprintf(other, sizeof other, "%s/kept", b);
    write_text(other, "x\n");
    assert_int_equal(rmdir(c), 0);
    safefile_rmdir_parents(c, b); /* b holds a file: stays */
    assert_int_equal(access(b, F_OK), 0);
    assert_int_equal(unlink(other), 0);
    safefile_rmdir_parents(c, ""); /* nothing made: nothing removed */
    assert_int_equal(access(b, F_OK), 0);
    safefile_rmdir_parents(c, b);
    assert_int_equal(access(b, F_OK), -1); /* gone, */
    assert_int_equal(access(a, F_OK), 0);  /* not above it */
    assert_int_equal(rmdir(a), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(symlink_refused_target_untouched, setup, teardown),
        cmocka_unit_test_setup_teardown(dangling_symlink_creates_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(fifo_refused_without_blocking, setup, teardown),
        cmocka_unit_test_setup_teardown(directory_refused, setup, teardown),
        cmocka_unit_test_setup_teardown(regular_file_modes, setup, teardown),
        cmocka_unit_test_setup_teardown(temporary_commits_by_rename, setup, teardown),
        cmocka_unit_test_setup_teardown(tree_of_headers_only, setup, teardown),
        cmocka_unit_test_setup_teardown(made_parents_go_again, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
