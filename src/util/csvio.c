/*
 * csvio.c - writing and reading cavsim's CSV files on libcsv (see csvio.h).
 *
 * Writing.  libcsv's csv_fwrite() always puts quotes around a field, so a
 * string is written bare unless it needs quoting (a comma, a quote, a line
 * break, or leading/trailing blanks, which a reader would trim) and through
 * csv_fwrite() otherwise; numbers are never quoted.  A NaN is written as an
 * empty field (pandas reads it as NaN, R as NA) and a negative zero as "0",
 * so that equal results give byte-identical files.  Write errors are
 * remembered in the writer and reported once, by csv_writer_close().
 *
 * Reading.  The whole file is read into memory and fed to csv_parse() in
 * strict mode; the field and end-of-row callbacks build the table.  Line
 * numbers are counted from the row terminators (CSV_REPALL_NL reports every
 * CR and LF, so a CRLF is one line and blank lines are seen and skipped)
 * plus the line breaks inside quoted fields.  A last row without a line
 * break is what an interrupted writer leaves; it is dropped when the caller
 * allows a partial tail and parsed like any other row otherwise.
 */
#define _DEFAULT_SOURCE /* pread, ftruncate */
#include "util/csvio.h"

#include <csv.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "util/decimal.h"
#include "util/safefile.h"

/* ---- writing ------------------------------------------------------------ */

/* Open path with mode "w" or "a" into w; the writer owns the stream.
 * Returns CAV_OK or CAV_EIO (d names path). */
int csv_writer_open(struct csv_writer *w, const char *path, const char *mode, struct diag *d)
{
    memset(w, 0, sizeof *w);
    w->path = path;
    w->f = safefile_fopen(path, mode[0] == 'a' ? SAFEFILE_APPEND : SAFEFILE_TRUNCATE, d);
    if (!w->f)
        return CAV_EIO;
    w->owns_file = true;
    return CAV_OK;
}

/* Write to f (already open, still the caller's); name is for diagnostics. */
void csv_writer_wrap(struct csv_writer *w, FILE *f, const char *name)
{
    memset(w, 0, sizeof *w);
    w->f = f;
    w->path = name;
}

/* Remember a failed write and its errno (the first one is reported). */
static void writer_failed(struct csv_writer *w)
{
    if (!w->failed)
        w->err = errno;
    w->failed = true;
}

/* Put the separator before a field; false if there is no stream. */
static bool field_begin(struct csv_writer *w)
{
    if (!w->f) {
        w->failed = true;
        return false;
    }
    if (w->n_fields > 0 && putc(',', w->f) == EOF)
        writer_failed(w);
    w->n_fields++;
    return true;
}

static void put_raw(struct csv_writer *w, const char *s)
{
    if (fputs(s, w->f) == EOF)
        writer_failed(w);
}

static bool needs_quotes(const char *s)
{
    size_t n = strlen(s);
    if (n == 0)
        return false;
    if (s[0] == ' ' || s[0] == '\t' || s[n - 1] == ' ' || s[n - 1] == '\t')
        return true;
    return strpbrk(s, ",\"\r\n") != NULL;
}

/* One string field, quoted only if it must be; NULL is an empty field. */
void csv_field_str(struct csv_writer *w, const char *s)
{
    if (!field_begin(w))
        return;
    if (!s || !s[0])
        return;
    if (needs_quotes(s)) {
        if (csv_fwrite(w->f, s, strlen(s)) != 0)
            writer_failed(w);
    } else {
        put_raw(w, s);
    }
}

void csv_field_int(struct csv_writer *w, long long v)
{
    if (!field_begin(w))
        return;
    if (fprintf(w->f, "%lld", v) < 0)
        writer_failed(w);
}

/* "-0", "-0.000" -> "0", "0.000": a zero has no sign in our files. */
static void drop_negative_zero(char *buf)
{
    if (buf[0] != '-')
        return;
    for (const char *p = buf + 1; *p; p++)
        if (*p != '0' && *p != '.')
            return;
    memmove(buf, buf + 1, strlen(buf));
}

/* A number field: empty for NaN, "inf"/"-inf" for infinities. */
static void put_number(struct csv_writer *w, double v, const char *fmt, int prec)
{
    char buf[512];
    if (!field_begin(w))
        return;
    if (isnan(v))
        return;
    int n = snprintf(buf, sizeof buf, fmt, prec, v);
    if (n < 0 || (size_t)n >= sizeof buf)
        snprintf(buf, sizeof buf, "%.17g", v); /* huge %f: fall back */
    drop_negative_zero(buf);
    put_raw(w, buf);
}

/* %.*g with digits (1..17) significant digits. */
void csv_field_num(struct csv_writer *w, double v, int digits)
{
    if (digits < 1)
        digits = 1;
    if (digits > 17)
        digits = 17;
    put_number(w, v, "%.*g", digits);
}

/* %.*f with decimals (0..30) decimals. */
void csv_field_fixed(struct csv_writer *w, double v, int decimals)
{
    if (decimals < 0)
        decimals = 0;
    if (decimals > 30)
        decimals = 30;
    put_number(w, v, "%.*f", decimals);
}

/* End the row; flush it if w->flush_each_row. */
void csv_row_end(struct csv_writer *w)
{
    if (!w->f) {
        w->failed = true;
        return;
    }
    if (putc('\n', w->f) == EOF)
        writer_failed(w);
    w->n_fields = 0;
    if (w->flush_each_row && fflush(w->f) != 0)
        writer_failed(w);
}

void csv_header(struct csv_writer *w, const char *const *names)
{
    for (; *names; names++)
        csv_field_str(w, *names);
    csv_row_end(w);
}

/*
 * A file whose writes failed (a full disk, a file-size limit) keeps only
 * whole rows: it is cut after its last line break, which also drops a
 * header that did not make it whole.  Best effort: the failure itself is
 * reported either way.
 */
static void keep_whole_rows(int fd)
{
    off_t size = lseek(fd, 0, SEEK_END);
    if (size <= 0)
        return;
    char buf[4096];
    off_t keep = size;
    while (keep > 0) {
        off_t from = keep > (off_t)sizeof buf ? keep - (off_t)sizeof buf : 0;
        size_t len = (size_t)(keep - from);
        if (pread(fd, buf, len, from) != (ssize_t)len)
            return;
        size_t i = len;
        while (i > 0 && buf[i - 1] != '\n')
            i--;
        if (i > 0) {
            keep = from + (off_t)i;
            break;
        }
        keep = from;
    }
    if (keep < size && ftruncate(fd, keep) != 0)
        return; /* nothing more to try: the write error is reported */
}

/* Flush, close if owned, and report any failed write: CAV_OK or CAV_EIO
 * with strerror of the first failure.  An owned file that failed is cut to
 * its whole rows.  The writer is unusable afterwards. */
int csv_writer_close(struct csv_writer *w, struct diag *d)
{
    int rc = CAV_OK;
    if (w->f) {
        if (fflush(w->f) != 0 || ferror(w->f))
            writer_failed(w);
        if (w->owns_file && w->failed) {
            /* what stdio still holds cannot be written: drop it, cut to whole rows */
            fclose(w->f);
            int fd =
                safefile_open(w->path, SAFEFILE_EXISTING, NULL); /* the stream may be write-only */
            if (fd >= 0) {
                keep_whole_rows(fd);
                close(fd);
            }
        } else if (w->owns_file && fclose(w->f) != 0) {
            writer_failed(w);
        }
    }
    if (w->failed)
        rc = diag_set(d, CAV_EIO, w->path, 0, NULL, "write failed: %s",
                      w->err ? strerror(w->err) : "error on the stream");
    w->f = NULL;
    w->owns_file = false;
    return rc;
}

/* ---- reading ------------------------------------------------------------ */

struct read_ctx {
    struct csv_table *t;
    const char *path;
    bool allow_partial_tail;
    long line;       /* physical line the parser has reached            */
    long row_line;   /* line the current row started on                 */
    long field_line; /* line the last field started on                  */
    int break_col;   /* first field of this row with a line break, or -1 */
    long break_line; /* the line that field started on                  */
    int prev_term;   /* terminator of the previous row (CR, LF, -1)      */
    char **row;      /* fields of the current row                        */
    int n_row, cap_row;
    long cap_rows; /* allocated rows of t->cell / t->line              */
    int rc;        /* first error                                      */
    struct diag err;
};

/* The header's name of column col of the row being read, or NULL. */
static const char *column_name(const struct read_ctx *c, int col)
{
    const struct csv_table *t = c->t;
    return t->header && col >= 0 && col < t->n_cols ? t->header[col] : NULL;
}

static void row_discard(struct read_ctx *c)
{
    for (int i = 0; i < c->n_row; i++)
        free(c->row[i]);
    c->n_row = 0;
}

static void read_field(void *s, size_t len, void *data)
{
    struct read_ctx *c = data;
    const char *text = s ? s : "";
    if (c->n_row == 0)
        c->row_line = c->line;
    c->field_line = c->line;
    c->prev_term = -1; /* a CR, then this field, then an LF: two line ends, not a CRLF */
    bool line_break = false;
    for (size_t i = 0; i < len; i++) {
        if (text[i] == '\n' || text[i] == '\r')
            line_break = true;
        if (text[i] == '\n' || (text[i] == '\r' && (i + 1 == len || text[i + 1] != '\n')))
            c->line++;
    }
    if (c->rc != CAV_OK)
        return;
    if (line_break && c->break_col < 0) {
        c->break_col = c->n_row;
        c->break_line = c->field_line;
    }
    if (c->n_row == c->cap_row) {
        int cap = c->cap_row ? 2 * c->cap_row : 16;
        char **r = realloc(c->row, (size_t)cap * sizeof *r);
        if (!r) {
            c->rc = diag_set(&c->err, CAV_ENOMEM, c->path, c->line, NULL, "out of memory");
            return;
        }
        c->row = r;
        c->cap_row = cap;
    }
    char *copy = malloc(len + 1);
    if (!copy) {
        c->rc = diag_set(&c->err, CAV_ENOMEM, c->path, c->line, NULL, "out of memory");
        return;
    }
    if (len)
        memcpy(copy, text, len);
    copy[len] = '\0';
    c->row[c->n_row++] = copy;
}

/* Move the current row into the table (header first). */
static void row_store(struct read_ctx *c)
{
    struct csv_table *t = c->t;
    if (!t->header) {
        t->header = c->row;
        t->n_cols = c->n_row;
        c->row = NULL;
        c->n_row = c->cap_row = 0;
        return;
    }
    if (c->n_row != t->n_cols) {
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, c->row_line, NULL,
                         "expected %d fields, found %d", t->n_cols, c->n_row);
        row_discard(c);
        return;
    }
    if (t->n_rows == c->cap_rows) {
        long cap = c->cap_rows ? 2 * c->cap_rows : 256;
        char **cell = realloc(t->cell, (size_t)cap * (size_t)t->n_cols * sizeof *cell);
        if (cell)
            t->cell = cell;
        long *line = realloc(t->line, (size_t)cap * sizeof *line);
        if (line)
            t->line = line;
        if (!cell || !line) {
            c->rc = diag_set(&c->err, CAV_ENOMEM, c->path, c->row_line, NULL, "out of memory");
            row_discard(c);
            return;
        }
        c->cap_rows = cap;
    }
    memcpy(t->cell + t->n_rows * t->n_cols, c->row, (size_t)t->n_cols * sizeof *c->row);
    t->line[t->n_rows++] = c->row_line;
    c->n_row = 0;
}

static void read_row_end(int term, void *data)
{
    struct read_ctx *c = data;
    bool crlf_tail = term == '\n' && c->prev_term == '\r';
    c->prev_term = term;
    if (term == '\n' && !crlf_tail)
        c->line++;
    else if (term == '\r')
        c->line++;
    if (c->n_row == 0)
        return; /* blank line, or the LF of a CRLF */
    if (c->rc == CAV_OK && term == -1 && c->allow_partial_tail && c->break_col >= 0) {
        /* only a last line without a line end is torn: this "row" runs over
         * line breaks to the end of the file, from an unbalanced quote */
        c->rc = diag_set(&c->err, CAV_EPARSE, c->path, c->break_line, column_name(c, c->break_col),
                         "unbalanced quote: a quoted field runs from here over %ld lines to the "
                         "end of the file",
                         c->line - c->break_line + 1);
    }
    if (c->rc == CAV_OK && term == -1 && c->allow_partial_tail && c->t->header)
        c->t->torn_line = c->row_line; /* for the reader to report */
    if (c->rc != CAV_OK || (term == -1 && c->allow_partial_tail)) {
        row_discard(c); /* a torn last line: no line break after it */
        return;
    }
    c->break_col = -1;
    row_store(c);
}

/* Read the whole of f into a malloc'd buffer; NULL on error.  Reading stops
 * at a chunk holding a NUL byte: not a text file (/dev/zero never ends). */
static char *slurp(FILE *f, size_t *len, bool *nomem)
{
    size_t cap = 65536, n = 0;
    char *buf = malloc(cap);
    *nomem = buf == NULL;
    if (!buf)
        return NULL;
    for (;;) {
        if (n == cap) {
            char *b = realloc(buf, 2 * cap);
            if (!b) {
                free(buf);
                *nomem = true;
                return NULL;
            }
            buf = b;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        bool nul = memchr(buf + n, '\0', got) != NULL;
        n += got;
        if (got == 0 || nul)
            break;
    }
    if (ferror(f)) {
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

/* The 1-based line of byte offset `at` of data (LF, CRLF or a lone CR). */
static long line_at(const char *data, size_t at)
{
    long line = 1;
    for (size_t i = 0; i < at; i++)
        if (data[i] == '\n' || (data[i] == '\r' && (i + 1 >= at || data[i + 1] != '\n')))
            line++;
    return line;
}

int csv_parse_buffer(struct csv_table *t, const char *name, const char *data, size_t len,
                     bool allow_partial_tail, struct diag *d)
{
    memset(t, 0, sizeof *t);
    const char *nul = memchr(data, '\0', len);
    if (nul)
        return diag_set(d, CAV_EPARSE, name, line_at(data, (size_t)(nul - data)), NULL,
                        "a NUL byte: not a text file");

    struct read_ctx c;
    memset(&c, 0, sizeof c);
    c.t = t;
    c.path = name;
    c.allow_partial_tail = allow_partial_tail;
    c.line = 1;
    c.prev_term = -1;
    c.break_col = -1;

    struct csv_parser p;
    unsigned char opts = CSV_STRICT | CSV_APPEND_NULL | CSV_REPALL_NL;
    if (!allow_partial_tail)
        opts |= CSV_STRICT_FINI;
    int rc = CAV_OK;
    if (csv_init(&p, opts) != 0)
        return diag_set(d, CAV_ENOMEM, name, 0, NULL, "out of memory");
    size_t done = csv_parse(&p, data, len, read_field, read_row_end, &c);
    if (done < len && c.rc == CAV_OK) {
        long line = line_at(data, done);
        if (csv_error(&p) == CSV_ENOMEM)
            rc = diag_set(d, CAV_ENOMEM, name, line, NULL, "out of memory");
        else
            rc = diag_set(d, CAV_EPARSE, name, line, column_name(&c, c.n_row),
                          "malformed quoting: %s", csv_strerror(csv_error(&p)));
    } else if (c.rc == CAV_OK) {
        int n_before = c.n_row;
        if (csv_fini(&p, read_field, read_row_end, &c) != 0 && c.rc == CAV_OK)
            rc = diag_set(d, CAV_EPARSE, name, c.line, column_name(&c, n_before),
                          "unterminated quoted field at end of file");
    }
    csv_free(&p);
    if (rc == CAV_OK && c.rc != CAV_OK) {
        rc = c.rc;
        if (d)
            *d = c.err;
    }
    if (rc == CAV_OK && !t->header)
        rc = diag_set(d, CAV_EPARSE, name, 1, NULL, "no header row");
    row_discard(&c);
    free(c.row);
    if (rc != CAV_OK)
        csv_table_free(t);
    return rc;
}

/*
 * Read path into t (see csvio.h).  Blank lines are skipped.  Errors:
 * CAV_EIO (cannot open or read), CAV_EPARSE (a NUL byte, bad quoting, an
 * unbalanced quote running to the end of the file, ragged row, no header;
 * d->line is the row's or field's first line), CAV_ENOMEM.  On error t is empty (nothing
 * to free, though csv_table_free is harmless).
 */
int csv_read_table(struct csv_table *t, const char *path, bool allow_partial_tail, struct diag *d)
{
    memset(t, 0, sizeof *t);
    int fd = safefile_open_read(path, d);
    if (fd < 0)
        return fd; /* CAV_EINVAL for a FIFO, device or directory */
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        close(fd);
        return diag_set(d, CAV_EIO, path, 0, NULL, "cannot open: %s", strerror(errno));
    }
    size_t len = 0;
    bool nomem;
    char *data = slurp(f, &len, &nomem);
    int err = errno;
    fclose(f);
    if (!data)
        return nomem ? diag_set(d, CAV_ENOMEM, path, 0, NULL, "out of memory")
                     : diag_set(d, CAV_EIO, path, 0, NULL, "read error: %s", strerror(err));
    int rc = csv_parse_buffer(t, path, data, len, allow_partial_tail, d);
    free(data);
    return rc;
}

/* Free everything t holds and leave it empty. */
void csv_table_free(struct csv_table *t)
{
    if (t->cell)
        for (long i = 0; i < t->n_rows * t->n_cols; i++)
            free(t->cell[i]);
    if (t->header)
        for (int j = 0; j < t->n_cols; j++)
            free(t->header[j]);
    free(t->cell);
    free(t->header);
    free(t->line);
    memset(t, 0, sizeof *t);
}

int csv_table_column(const struct csv_table *t, const char *name)
{
    for (int j = 0; j < t->n_cols; j++)
        if (strcmp(t->header[j], name) == 0)
            return j;
    return -1;
}

/* nan, inf, infinity with a sign or not, in any case: what strtod reads. */
static bool is_non_finite_word(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    return strcasecmp(s, "nan") == 0 || strcasecmp(s, "inf") == 0 || strcasecmp(s, "infinity") == 0;
}

/* Cell (row, col) as a double (the whole cell must be a number; an empty
 * cell is an error).  path names the file in the diagnostic. */
int csv_table_number(const struct csv_table *t, long row, int col, const char *path, double *out,
                     struct diag *d)
{
    if (row < 0 || row >= t->n_rows || col < 0 || col >= t->n_cols)
        return diag_set(d, CAV_EINVAL, path, 0, NULL, "no cell (%ld, %d)", row,
                        col); /* defensive: a caller's mistake */
    const char *s = csv_table_get(t, row, col);
    if (s[0] == '\0')
        return diag_set(d, CAV_EPARSE, path, t->line[row], t->header[col], "empty value");
    double v;
    switch (decimal_parse(s, &v)) {
    case DECIMAL_OK: *out = v; return CAV_OK;
    case DECIMAL_NOT_FINITE: /* 1e400: no writer of ours puts one in a CSV */
        return diag_set(d, CAV_EPARSE, path, t->line[row], t->header[col],
                        "not a finite number: '%.100s'", s);
    default:
        /* "nan", "inf" are words to decimal_parse: say what they are */
        return diag_set(
            d, CAV_EPARSE, path, t->line[row], t->header[col],
            is_non_finite_word(s) ? "not a finite number: '%.100s'" : "not a number: '%.100s'", s);
    }
}
