/*
 * csvio.h - every CSV read and written by cavsim, on libcsv.
 *
 * Writing: a csv_writer wraps a FILE and writes one row at a time with
 * proper quoting (csv_fwrite); numbers are printed with %.17g or a given
 * precision so that the same run gives byte-identical files.  Rows can be
 * flushed after each write so an interrupted program loses nothing.
 *
 * Reading: csv_read_table() parses a whole file into a table of strings
 * with its header; csv_table_column() finds a column by name.  Malformed
 * input is an error naming file, line and (where known) column: a NUL byte
 * (not a text file), ragged rows, bad quoting, and a quoted field that runs
 * over line breaks to the end of the file (a stray quote: only a last line
 * without a line end is a torn line).  LF,
 * CRLF and lone-CR line ends are all read.  Numbers are plain decimals
 * (decimal.h) and finite.
 */
#ifndef CAVSIM_CSVIO_H
#define CAVSIM_CSVIO_H

#include <stdbool.h>
#include <stdio.h>

#include "util/diag.h"

struct csv_writer {
    FILE *f;
    const char *path; /* for diagnostics */
    int n_fields;     /* fields written in the current row */
    bool flush_each_row;
    bool failed;    /* a write failed; csv_writer_close reports it */
    int err;        /* errno of the first failed write, 0 if unknown */
    bool owns_file; /* opened by csv_writer_open, so closed by close */
};

/* Open path for writing ("w") or appending ("a").  Returns CAV_OK/CAV_EIO. */
int csv_writer_open(struct csv_writer *w, const char *path, const char *mode, struct diag *d);
/* Wrap an already-open stream (not closed by csv_writer_close). */
void csv_writer_wrap(struct csv_writer *w, FILE *f, const char *name);
void csv_field_str(struct csv_writer *w, const char *s);
void csv_field_int(struct csv_writer *w, long long v);
/* %.*g with `digits` significant digits (17 round-trips a double). */
void csv_field_num(struct csv_writer *w, double v, int digits);
/* %.*f with `decimals` decimals: compact output for large tables. */
void csv_field_fixed(struct csv_writer *w, double v, int decimals);
void csv_row_end(struct csv_writer *w);
/* Write a whole header row from a NULL-terminated list of names. */
void csv_header(struct csv_writer *w, const char *const *names);
/* Close (if opened by csv_writer_open); CAV_EIO with strerror if any
 * write failed, and then an owned file is cut to its whole rows. */
int csv_writer_close(struct csv_writer *w, struct diag *d);

struct csv_table {
    int n_cols;
    char **header;  /* [n_cols]                                   */
    long n_rows;    /* data rows, header excluded                 */
    char **cell;    /* [n_rows * n_cols], row-major               */
    long *line;     /* [n_rows] 1-based file line of each row     */
    long torn_line; /* allow_partial_tail: the line of the torn last
                       row that was dropped (no line end after it), 0 if none */
};

/*
 * Read path (header + rows).  Every row must have the header's number of
 * fields.  A file that ends in the middle of a row (an interrupted writer)
 * is accepted with that partial last row dropped when allow_partial_tail
 * (its line in t->torn_line, so that the reader can report it).
 * Returns CAV_OK, CAV_EIO, CAV_EPARSE (with line), CAV_ENOMEM.
 * The caller frees with csv_table_free().
 */
int csv_read_table(struct csv_table *t, const char *path, bool allow_partial_tail, struct diag *d);
/* The same on data[0..len) in memory; name is the file named in diagnostics. */
int csv_parse_buffer(struct csv_table *t, const char *name, const char *data, size_t len,
                     bool allow_partial_tail, struct diag *d);
void csv_table_free(struct csv_table *t);
/* Column index of name, or -1. */
int csv_table_column(const struct csv_table *t, const char *name);
static inline const char *csv_table_get(const struct csv_table *t, long row, int col)
{
    return t->cell[row * t->n_cols + col];
}
/* Parse cell (row, col) as a double; CAV_EPARSE naming file, line and column. */
int csv_table_number(const struct csv_table *t, long row, int col, const char *path, double *out,
                     struct diag *d);

#endif
