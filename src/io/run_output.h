/*
 * run_output.h - the files of one `cavsim run`: a run directory with the
 * per-step tables, the resolved parameters and a one-row summary.
 *
 * run_dir_open() makes DIR (like mkdir -p), creates density.csv,
 * estimate.csv, cavs.csv and waves.csv with their headers and fills a
 * struct run_outputs with its step sink (run_outputs_sink), through which
 * experiment_run() hands over each step and the rows are written.
 * A table whose writes fail (a full disk) is cut to its whole rows when
 * closed, and the error names it with strerror.  summary.csv is written
 * last, only by a run that finished (an old one is removed when the tables
 * are created): a directory without it holds an incomplete run.
 * run_output_write_params() writes DIR/params.ini, from which the same run
 * can be redone exactly; run_output_write_summary() writes DIR/summary.csv.
 * Nothing here prints: errors come back as codes with a diag.
 */
#ifndef CAVSIM_RUN_OUTPUT_H
#define CAVSIM_RUN_OUTPUT_H

#include <stdbool.h>
#include <stdint.h>

#include "util/csvio.h"
#include "util/diag.h"
#include "experiment/experiment.h"
#include "core/params.h"
#include "io/result_columns.h"
#include "io/scenario.h"

#define RUN_DIR_PATH_MAX 4096

/* The per-step tables of a run; any may be NULL. */
struct run_outputs {
    struct csv_writer *density;  /* t_s,cell,rho_veh_per_km           */
    struct csv_writer *estimate; /* t_s,cell,rho_hat                  */
    struct csv_writer *cavs;     /* t_s,id,type,y_km,v_kmh,u_kmh,sensing */
    struct csv_writer *waves;    /* t_s,wave,tail_cell,head_cell,head_km,rho_c,source
                                    (source: plant = ground truth, tracker = estimated) */
};

/*
 * The sink (experiment.h) that writes each step's rows into o's tables,
 * then checks the tables together against p->max_output_mb (CAV_EIO naming
 * the largest past it: only whole rows are ever written).  o must outlive
 * the runs it is given to.
 */
struct step_sink run_outputs_sink(struct run_outputs *o);

/* An open run directory.  The struct must not move while open: out and
 * sink point into it. */
struct run_dir {
    char dir[RUN_DIR_PATH_MAX];
    char path[4][RUN_DIR_PATH_MAX]; /* density, estimate, cavs, waves */
    struct csv_writer w[4];
    int n_open;             /* writers opened so far          */
    struct run_outputs out; /* points at w[]                  */
    struct step_sink sink;  /* writes into out: pass &sink to a run */
};

/*
 * Make dir and create the four per-step tables with headers.  Returns
 * CAV_OK or CAV_EIO (d names the file); on error everything opened so far
 * is closed.  The caller closes with run_dir_close().
 */
int run_dir_open(struct run_dir *rd, const char *dir, struct diag *d);

/* Close every table; returns CAV_OK or the first write error (CAV_EIO). */
int run_dir_close(struct run_dir *rd, struct diag *d);

/*
 * How a run was made beyond its parameters, recorded in params.ini as
 * comment lines that the scenario loader ignores:
 *
 *     #@run case = adaptive
 *     #@run plant = sumo
 *     #@run sumo-backend = traci        (each SUMO option, in the order applied)
 *     #@run+ ...                        (a long value continues on the next line)
 *
 * so that `cavsim run DIR/params.ini --out X` redoes the run: the case,
 * the plant and its options come from here unless the command line gives
 * them.  Lines stay under 200 characters (the INI reader's limit).
 */
#define RUN_RECORD_OPTS_MAX 32
#define RUN_RECORD_VALUE_MAX 4096
struct run_record {
    char case_name[32]; /* "" : not recorded                      */
    char plant[16];     /* "ctm", "sumo", or "" : not recorded     */
    int n_opts;         /* SUMO options (sumo_options_set keys)     */
    char opt_key[RUN_RECORD_OPTS_MAX][32];
    char opt_val[RUN_RECORD_OPTS_MAX][RUN_RECORD_VALUE_MAX];
    long opt_line[RUN_RECORD_OPTS_MAX]; /* line of each option in the file read */
};

/* Write dir/params.ini: the cavsim version, rec (may be NULL) and every
 * resolved parameter of s (the seed included).  CAV_OK or CAV_EIO. */
int run_output_write_params(const char *dir, const struct scenario *s, const struct run_record *rec,
                            struct diag *d);

/*
 * Read the #@run lines of path (a params.ini; any other scenario file has
 * none, and gives an empty record) into *rec.  CAV_OK, CAV_EIO (cannot
 * open) or CAV_EPARSE (a malformed #@run line, an unknown key, too many
 * options or too long a value), d naming file and line.
 */
int run_output_read_record(const char *path, struct run_record *rec, struct diag *d);

/* The one row of summary.csv. */

/* Write dir/summary.csv (header + one row; a NaN is an empty field).
 * CAV_OK or CAV_EIO. */
int run_output_write_summary(const char *dir, const struct run_summary *s, struct diag *d);

/*
 * The record of a run of case case_name on plant (its name), with its
 * options as n key/value pairs, recorded only for a plant that takes
 * options (plant_caps.options).  The one maker of every front end.
 */
void run_record_fill(struct run_record *rec, const char *case_name, const char *plant, int n,
                     const char *const *keys, const char *const *values);

/*
 * The end of a run into dir, for every front end (the command line's
 * compare, the library's cavsim_finish, so `cavsim run` too): rd's tables
 * closed (rd NULL: none open), then, when the run succeeded (rc CAV_OK)
 * and dir is not NULL, dir/params.ini (s, rec) and dir/summary.csv (sum),
 * in that order.  Returns rc, or the first error of closing or writing.
 */
int run_output_finish(struct run_dir *rd, int rc, const char *dir, const struct scenario *s,
                      const struct run_record *rec, const struct run_summary *sum, struct diag *d);

/*
 * The output directory of a command, replaced whole (README, "Outputs").
 * DIR may be absent or empty (the command writes in it, as it goes), or
 * hold what the same kind of command writes (only cavsim's own names:
 * run_out_kind): then the command writes into a fresh temporary beside it
 * (DIR.tmp.XXXXXX) and run_out_commit() swaps that in at the end, so DIR
 * never mixes two runs and a failed command leaves the old DIR as it was.
 * Anything else is refused before a byte is written.
 */
enum run_out_kind {
    RUN_OUT_RUN,    /* density.csv estimate.csv cavs.csv waves.csv params.ini summary.csv sumo/ */
    RUN_OUT_COMPARE /* compare.csv ctm/ sumo/                                                  */
};
#define RUN_OUT_STALE_MAX 4
struct run_out {
    char dir[RUN_DIR_PATH_MAX];      /* DIR as given, without a trailing slash */
    char tmp[RUN_DIR_PATH_MAX + 16]; /* where the command writes: DIR or DIR.tmp.XXXXXX */
    bool had_old;                    /* DIR held a run, which is replaced at the end  */
    char made_top[RUN_DIR_PATH_MAX]; /* the shallowest of DIR and its parents that
                                        run_out_begin made; "": DIR was there */
    int lock_fd; /* the temporary's lock (RUN_OUT_LOCK), held to the end; -1: none */
    int n_stale; /* temporaries of other commands found beside DIR and left (see below) */
    char stale[RUN_OUT_STALE_MAX][RUN_DIR_PATH_MAX + 16]; /* the first of them */
};

/*
 * A temporary DIR.tmp.XXXXXX holds, while its command lives, a lock file
 * RUN_OUT_LOCK that the command holds an fcntl write lock on (taken before
 * the file gets its name; unlinked just before the swap).  A temporary left
 * by a killed command (SIGKILL, a crash) is found by the next command into
 * DIR: one whose lock can be taken belongs to no living process and is
 * removed.  One whose lock is held (a command running now), one without
 * the lock file (killed between its creation and its lock, or made on a
 * file system without locks) and one that cannot be removed are left, and
 * named in n_stale/stale[] for the caller to report.
 */
#define RUN_OUT_LOCK ".cavsim.lock"

/* Check dir, remove the temporaries beside it of commands that no longer
 * exist (the lock above), and make the temporary; CAV_OK, CAV_EINVAL (dir
 * holds something else, or is not a directory; nothing created) or
 * CAV_EIO.  After CAV_OK the caller ends with run_out_commit or
 * run_out_abort. */
int run_out_begin(struct run_out *o, const char *dir, enum run_out_kind kind, struct diag *d);

/* Put the temporary in DIR's place and remove the old DIR.  CAV_OK or
 * CAV_EIO (then DIR is as it was and the temporary removed). */
int run_out_commit(struct run_out *o, struct diag *d);

/* A failed command: a new DIR keeps what was written (tables cut to whole
 * rows, no summary.csv) if that is more than the tables' headers; one
 * refused before its first row (a plant that would not open) is put back
 * as it was: removed if run_out_begin made it, emptied if it was empty.
 * An old DIR stays as it was and the temporary is removed.  In d (may be
 * NULL), the temporary's name becomes DIR's. */
void run_out_abort(struct run_out *o, struct diag *d);

/* In d's file name, the temporary's path becomes DIR. */
void run_out_rename_diag(const struct run_out *o, struct diag *d);

/* Whether dir may take a run's files in place (the library's output
 * directory): absent, empty, or holding only a run's names (and a
 * temporary's RUN_OUT_LOCK).  CAV_OK, CAV_EINVAL naming the first other
 * name or a path that is not a directory (nothing written), or CAV_EIO. */
int run_out_check_dir(const char *dir, struct diag *d);

/*
 * Refuse, before anything is written, a run whose per-step tables must
 * pass p->max_output_mb: the density and estimate tables alone hold at
 * least 6 bytes ("t,i,r" and a line end) per cell and step.  CAV_OK or
 * CAV_EINVAL naming dir/density.csv and max_output_mb.
 */
int run_output_check_size(const struct params *p, const char *dir, struct diag *d);

#endif
