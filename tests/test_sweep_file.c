/*
 * test_sweep_file.c - the output file of a sweep (sweep_file.h): cutting a
 * torn last line (LF, CRLF and lone-CR line ends, a file that is one torn
 * line, a whole file left alone), the header kinds, and the paths refused
 * before anything is written (empty, a symlink, a FIFO).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "batch/sweep_file.h"
#include "formats.h"
#include "testutil.h"
#include "batch/sweep_format.h"

static char dir[256];

static int setup(void **state)
{
    (void)state;
    return temp_dir(dir, sizeof dir, "sweepfile");
}

static int teardown(void **state)
{
    (void)state;
    return remove_tree(dir);
}

static void put(const char *name, const char *text, char *path, size_t size)
{
    snprintf(path, size, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void get(const char *path, char *buf, size_t size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    fclose(f);
}

/* cut `text`; expect `left` and the bytes cut */
static void cut_case(const char *text, const char *left, long cut_want)
{
    char path[400], buf[256];
    put("t.csv", text, path, sizeof path);
    long cut = -1;
    struct diag d;
    assert_int_equal(sweep_file_cut_torn_tail(path, &cut, &d), CAV_OK);
    get(path, buf, sizeof buf);
    assert_string_equal(buf, left);
    assert_int_equal(cut, cut_want);
}

static void cut_torn_tail(void **state)
{
    (void)state;
    cut_case("h\na,1\nb,2\n", "h\na,1\nb,2\n", 0); /* whole */
    cut_case("h\na,1\nb,", "h\na,1\n", 2);
    cut_case("h\r\na,1\r\nb,2", "h\r\na,1\r\n", 3);
    cut_case("h\ra,1\rb", "h\ra,1\r", 1);
    cut_case("torn header", "", 11); /* only a torn line: emptied */
    cut_case("", "", 0);
    /* a torn line longer than the 4096-byte read window */
    static char big[9000], want[16];
    snprintf(want, sizeof want, "h\n");
    memset(big, 'x', sizeof big - 1);
    memcpy(big, "h\n", 2);
    cut_case(big, want, (long)sizeof big - 1 - 2);
}

static void header_kinds(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        enum sweep_header_kind kind;
    } cases[] = {
        {"", SWEEP_HDR_EMPTY},
        {SWEEP_HEADER_DOC "\n", SWEEP_HDR_CURRENT},
        {SWEEP_HEADER_DOC "," SWEEP_CHANNEL_COLUMNS_DOC "\r\n", SWEEP_HDR_CHANNEL},
        {SWEEP_HEADER_V1 "\n", SWEEP_HDR_OLD},
        {SWEEP_HEADER_V2 "\n", SWEEP_HDR_OLD},
        {"plant,G_km,p_p", SWEEP_HDR_EMPTY}, /* a torn header: nothing written yet */
        {"a,b,c\n", SWEEP_HDR_FOREIGN},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[400];
        put("h.csv", cases[i].text, path, sizeof path);
        enum sweep_header_kind k;
        struct diag d;
        assert_int_equal(sweep_file_header(path, &k, &d), CAV_OK);
        assert_int_equal(k, cases[i].kind);
    }
}

static void paths_refused(void **state)
{
    (void)state;
    struct diag d;
    char out[400], link[420], fifo[420];
    assert_int_equal(sweep_file_check_paths("", &d), CAV_EINVAL);
    snprintf(out, sizeof out, "%s/o.csv", dir);
    assert_int_equal(sweep_file_check_paths(out, &d), CAV_OK); /* nothing there yet */
    snprintf(link, sizeof link, "%s.lock", out);
    assert_int_equal(symlink("/nonexistent/target", link), 0);
    assert_int_equal(sweep_file_check_paths(out, &d), CAV_EIO);
    assert_string_equal(d.file, link);
    assert_non_null(strstr(d.reason, "symlink"));
    unlink(link);
    snprintf(fifo, sizeof fifo, "%s.meta", out);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(sweep_file_check_paths(out, &d), CAV_EIO);
    assert_string_equal(d.file, fifo);
    assert_non_null(strstr(d.reason, "FIFO"));
    unlink(fifo);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cut_torn_tail),
        cmocka_unit_test(header_kinds),
        cmocka_unit_test(paths_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
