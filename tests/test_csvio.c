/*
 * test_csvio.c - CSV writing (quoting only when needed, numbers bare, NaN
 * empty, no negative zero) and reading (round trip, line numbers of ragged
 * rows, a partial last row from an interrupted writer).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "testutil.h"
#include "util/csvio.h"

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_true(fputs(text, f) >= 0);
    assert_int_equal(fclose(f), 0);
}

static char *read_file(const char *path)
{
    static char buf[4096];
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static void write_then_read(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    temp_path(path, sizeof path);

    struct csv_writer w;
    assert_int_equal(csv_writer_open(&w, path, "w", &d), CAV_OK);
    static const char *const header[] = {"name", "x", "n", "y", NULL};
    csv_header(&w, header);
    csv_field_str(&w, "plain");
    csv_field_num(&w, 0.1, 17);
    csv_field_int(&w, -42);
    csv_field_fixed(&w, 2.5, 3);
    csv_row_end(&w);
    csv_field_str(&w, "a,b \"c\"");
    csv_field_num(&w, NAN, 6);
    csv_field_int(&w, 7);
    csv_field_fixed(&w, -0.0001, 2); /* rounds to -0.00 */
    csv_row_end(&w);
    csv_field_str(&w, "two\nlines");
    csv_field_num(&w, -0.0, 6);
    csv_field_int(&w, 0);
    csv_field_num(&w, 1.0 / 3.0, 3);
    csv_row_end(&w);
    csv_field_str(&w, " padded");
    csv_field_num(&w, INFINITY, 6);
    csv_field_int(&w, 1);
    csv_field_str(&w, "");
    csv_row_end(&w);
    assert_int_equal(csv_writer_close(&w, &d), CAV_OK);

    assert_string_equal(read_file(path), "name,x,n,y\n"
                                         "plain,0.10000000000000001,-42,2.500\n"
                                         "\"a,b \"\"c\"\"\",,7,0.00\n"
                                         "\"two\nlines\",0,0,0.333\n"
                                         "\" padded\",inf,1,\n");

    struct csv_table t;
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_OK);
    assert_int_equal(t.n_cols, 4);
    assert_int_equal(t.n_rows, 4);
    assert_string_equal(t.header[3], "y");
    assert_int_equal(csv_table_column(&t, "n"), 2);
    assert_int_equal(csv_table_column(&t, "z"), -1);
    assert_string_equal(csv_table_get(&t, 1, 0), "a,b \"c\"");
    assert_string_equal(csv_table_get(&t, 2, 0), "two\nlines");
    assert_string_equal(csv_table_get(&t, 3, 0), " padded");
    /* file lines: the quoted line break pushes the last row to line 6 */
    assert_int_equal(t.line[0], 2);
    assert_int_equal(t.line[1], 3);
    assert_int_equal(t.line[2], 4);
    assert_int_equal(t.line[3], 6);

    double v;
    assert_int_equal(csv_table_number(&t, 0, 1, path, &v, &d), CAV_OK);
    assert_true(v == 0.1); /* 17 digits round-trip */
    assert_int_equal(csv_table_number(&t, 0, 2, path, &v, &d), CAV_OK);
    assert_true(v == -42.0);
    diag_clear(&d);
    assert_int_equal(csv_table_number(&t, 1, 1, path, &v, &d), CAV_EPARSE); /* NaN cell */
    assert_int_equal(d.line, 3);
    assert_string_equal(d.field, "x");
    assert_string_equal(d.reason, "empty value");
    diag_clear(&d);
    assert_int_equal(csv_table_number(&t, 3, 1, path, &v, &d), CAV_EPARSE); /* "inf" */
    assert_int_equal(d.line, 6);
    assert_string_equal(d.reason, "not a finite number: 'inf'");
    diag_clear(&d);
    assert_int_equal(csv_table_number(&t, 0, 0, path, &v, &d), CAV_EPARSE);
    assert_int_equal(d.line, 2);
    assert_string_equal(d.field, "name");
    assert_string_equal(d.file, path);
    csv_table_free(&t);
    unlink(path);
}

static void wrap_and_append(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    temp_path(path, sizeof path);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    struct csv_writer w;
    csv_writer_wrap(&w, f, "wrapped");
    static const char *const header[] = {"a", "b", NULL};
    csv_header(&w, header);
    assert_int_equal(csv_writer_close(&w, &d), CAV_OK);
    assert_true(fputs("", f) >= 0); /* still open: the caller's */
    assert_int_equal(fclose(f), 0);

    assert_int_equal(csv_writer_open(&w, path, "a", &d), CAV_OK);
    w.flush_each_row = true;
    csv_field_int(&w, 1);
    csv_field_int(&w, 2);
    csv_row_end(&w);
    assert_string_equal(read_file(path), "a,b\n1,2\n"); /* flushed before close */
    assert_int_equal(csv_writer_close(&w, &d), CAV_OK);
    unlink(path);

    assert_int_equal(csv_writer_open(&w, "/nonexistent/dir/x.csv", "w", &d), CAV_EIO);
    assert_string_equal(d.file, "/nonexistent/dir/x.csv");
}

static void ragged_rows(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    struct csv_table t;
    temp_path(path, sizeof path);

    write_file(path, "a,b,c\n1,2,3\n\n4,5\n6,7,8\n");
    diag_clear(&d);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);
    assert_int_equal(d.line, 4); /* the blank line 3 is counted, and skipped */
    assert_string_equal(d.reason, "expected 3 fields, found 2");
    assert_string_equal(d.file, path);
    assert_null(t.cell);

    /* CRLF line ends and a quoted line break before the bad row */
    write_file(path, "a,b\r\n\"x\r\ny\",1\r\n1,2,3\r\n");
    diag_clear(&d);
    assert_int_equal(csv_read_table(&t, path, true, &d), CAV_EPARSE);
    assert_int_equal(d.line, 4);

    /* a CR ends the header, an LF the next row: two line ends, not one CRLF
     * (the fuzzer found the LF taken for the CR's pair) */
    write_file(path, "a,b\r1,2\n3,4,5\n");
    diag_clear(&d);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);
    assert_int_equal(d.line, 3);

    /* bad quoting */
    write_file(path, "a,b\n1,2\n3,\"4\"x\n");
    diag_clear(&d);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);
    assert_int_equal(d.line, 3);

    write_file(path, "");
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);
    assert_int_equal(csv_read_table(&t, "/nonexistent.csv", false, &d), CAV_EIO);
    unlink(path);
}

static void partial_tail(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    struct csv_table t;
    temp_path(path, sizeof path);

    /* an interrupted writer: the last row has no line end */
    write_file(path, "a,b,c\n1,2,3\n4,5");
    assert_int_equal(csv_read_table(&t, path, true, &d), CAV_OK);
    assert_int_equal(t.n_rows, 1);
    assert_string_equal(csv_table_get(&t, 0, 2), "3");
    csv_table_free(&t);
    diag_clear(&d);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);
    assert_int_equal(d.line, 3);

    /* cut inside a quoted field */
    write_file(path, "a,b\n1,2\n\"3");
    assert_int_equal(csv_read_table(&t, path, true, &d), CAV_OK);
    assert_int_equal(t.n_rows, 1);
    csv_table_free(&t);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_EPARSE);

    /* a complete last row without line end is dropped only when allowed */
    write_file(path, "a,b\n1,2\n3,4");
    assert_int_equal(csv_read_table(&t, path, true, &d), CAV_OK);
    assert_int_equal(t.n_rows, 1);
    csv_table_free(&t);
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_OK);
    assert_int_equal(t.n_rows, 2);
    assert_string_equal(csv_table_get(&t, 1, 1), "4");
    csv_table_free(&t);
    unlink(path);
}

/* A stray quote swallows every line after it: only a last line without a
 * line end is a torn line, so this is an error naming the quote's line and
 * column, whichever line end the file uses. */
static void unbalanced_quote(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    struct csv_table t;
    temp_path(path, sizeof path);
    const char *files[] = {"a,b\n1,2\n\"3,4\n5,6\n7,8\n", "a,b\r\n1,2\r\n\"3,4\r\n5,6\r\n7,8\r\n",
                           "a,b\r1,2\r\"3,4\r5,6\r7,8\r", "a,b\n1,2\n3,\"4\n5,6\n"};
    const char *col[] = {"a", "a", "a", "b"};
    for (int i = 0; i < 4; i++) {
        write_file(path, files[i]);
        diag_clear(&d);
        assert_int_equal(csv_read_table(&t, path, true, &d), CAV_EPARSE);
        assert_int_equal(d.line, 3);
        assert_string_equal(d.field, col[i]);
        assert_non_null(strstr(d.reason, "unbalanced quote"));
    }
    /* a NUL byte: not a text file, with its line */
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite("a,b\n1,2\n3\0,4\n", 1, 13, f), 13);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(csv_read_table(&t, path, true, &d), CAV_EPARSE);
    assert_int_equal(d.line, 3);
    assert_non_null(strstr(d.reason, "NUL"));
    unlink(path);
}

/* Only plain finite decimals are numbers. */
static void numbers_are_decimal(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    struct csv_table t;
    temp_path(path, sizeof path);
    write_file(path, "x\n0x10\n1e400\n-inf\nnan\n1x\n1.5e-3\n.5\n-7.\n");
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_OK);
    const char *why[] = {"not a number", "not a finite", "not a finite", "not a finite",
                         "not a number"};
    assert_int_equal(t.n_rows, 8);
    double v;
    for (long r = 0; r < 5; r++) {
        assert_int_equal(csv_table_number(&t, r, 0, path, &v, &d), CAV_EPARSE);
        assert_non_null(strstr(d.reason, why[r]));
        assert_int_equal(d.line, r + 2);
    }
    const double want[] = {1.5e-3, 0.5, -7.0};
    for (long r = 5; r < 8; r++) {
        assert_int_equal(csv_table_number(&t, r, 0, path, &v, &d), CAV_OK);
        assert_true(v == want[r - 5]);
    }
    csv_table_free(&t);
    unlink(path);
}

/* A full device (a stream the caller opened, as stdout is): the failure is
 * reported with its reason.  csv_writer_open itself refuses a device. */
static void write_error_named(void **state)
{
    (void)state;
    struct csv_writer w;
    struct diag d;
    assert_int_equal(csv_writer_open(&w, "/dev/full", "w", &d), CAV_EIO);
    assert_non_null(strstr(d.reason, "device"));
    FILE *f = fopen("/dev/full", "w");
    assert_non_null(f);
    csv_writer_wrap(&w, f, "/dev/full");
    static const char *const header[] = {"a", "b", NULL};
    csv_header(&w, header);
    diag_clear(&d);
    assert_int_equal(csv_writer_close(&w, &d), CAV_EIO);
    assert_string_equal(d.file, "/dev/full");
    assert_non_null(strstr(d.reason, strerror(ENOSPC)));
    fclose(f);
}

/* A file-size limit in the middle of a row: the file keeps whole rows. */
static void write_error_keeps_whole_rows(void **state)
{
    (void)state;
    char path[512];
    struct diag d;
    temp_path(path, sizeof path);
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
    lim = old;
    lim.rlim_cur = 10000; /* bytes; well inside the rows below */
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    struct csv_writer w;
    assert_int_equal(csv_writer_open(&w, path, "w", &d), CAV_OK);
    static const char *const header[] = {"i", "x", NULL};
    csv_header(&w, header);
    for (int i = 0; i < 5000; i++) { /* "i,x\n" then rows of 9 to 12 bytes */
        csv_field_int(&w, i);
        csv_field_num(&w, i / 7.0, 6);
        csv_row_end(&w);
    }
    int rc = csv_writer_close(&w, &d);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, old_handler);
    assert_int_equal(rc, CAV_EIO);
    assert_non_null(strstr(d.reason, strerror(EFBIG)));
    /* what is left: the header and rows 0..n-1, each whole, nothing torn */
    struct csv_table t;
    assert_int_equal(csv_read_table(&t, path, false, &d), CAV_OK);
    assert_true(t.n_rows > 500 && t.n_rows < 5000);
    for (long r = 0; r < t.n_rows; r++) {
        double v;
        assert_int_equal(csv_table_number(&t, r, 0, path, &v, &d), CAV_OK);
        assert_true(v == (double)r);
    }
    csv_table_free(&t);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fseek(f, -1, SEEK_END), 0);
    assert_int_equal(fgetc(f), '\n');
    assert_true(ftell(f) <= 10000);
    fclose(f);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(write_then_read),   cmocka_unit_test(wrap_and_append),
        cmocka_unit_test(ragged_rows),       cmocka_unit_test(partial_tail),
        cmocka_unit_test(unbalanced_quote),  cmocka_unit_test(numbers_are_decimal),
        cmocka_unit_test(write_error_named), cmocka_unit_test(write_error_keeps_whole_rows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
