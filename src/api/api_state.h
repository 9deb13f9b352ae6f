/*
 * api_state.h - what a cavsim_sim handle (include/cavsim.h) holds, shared
 * by the files of src/api and by nobody else: the public header declares
 * the handle opaque.
 */
#ifndef CAVSIM_API_STATE_H
#define CAVSIM_API_STATE_H

#include <stdbool.h>
#include <sys/types.h>

#include <cavsim.h>
#include "core/draw.h"
#include "experiment/experiment.h"
#include "io/result_columns.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "plant/plant.h"
#include "plant/plant_stop.h"
#include "plant/sumo_options.h"

struct cavsim_sim {
    pid_t owner;          /* the process that opened it (cavsim.h: fork) */
    struct scenario base; /* as opened: the file or text and the overrides */
    struct scenario run;  /* of the current run: base with reset's seed and controller */
    struct draw dr;       /* the current run's */
    enum control_case c;

    char plant[8]; /* a plant_kind's name (plant_registry.h) */
    struct sumo_options sumo;
    int n_opts; /* the SUMO options as given, for params.ini */
    char opt_key[RUN_RECORD_OPTS_MAX][32];
    char *opt_val[RUN_RECORD_OPTS_MAX]; /* owned */
    struct plant_factory sumo_factory;  /* the plant with options (made once) */
    struct plant_factory plain_factory; /* a plant without options */
    bool sumo_made;
    bool holds_libsumo; /* this handle holds the process's libsumo */
    bool local_view;    /* cavsim_set_local_view: the plant reads the actuators' gaps */

    int (*stop)(void *ctx); /* cavsim_set_stop */
    bool stopped;           /* the stop check failed the last plant call */
    void *stop_ctx;
    char stop_where[512];
    struct plant_stop_factory stopper; /* the plant's factory, wrapped (stopper.f) */

    char out_dir[RUN_DIR_PATH_MAX]; /* "" : no files */
    struct run_dir *rd;             /* the tables of the run (allocated once) */
    bool rd_open;

    struct experiment_session *s; /* the run in progress */
    bool have_run;                /* reset succeeded: a state to read */
    bool finished;                /* cavsim_finish ran (finish_rc its code) */
    int finish_rc;
    char finish_err[1200];
    struct experiment_refs refs;
    struct experiment_measurement m;
    struct run_summary sum;
    bool have_row;        /* row holds the summary as summary.csv writes it */
    struct csv_table row; /* its header and one row */

    /* cavsim_command's scratch (cavsim_api.c): copies of the caller's
       arrays, and per CAV id of the draw its place in the view and stamp */
    int *cmd_ids;
    double *cmd_u;
    int cmd_cap;
    int *cmd_at;        /* [draw CAVs] */
    unsigned *cmd_seen; /* [draw CAVs] */
    unsigned cmd_stamp;

    char err[1200]; /* the last failure's message */
};

/* sim->stopper.f opens inner's plants with the stop check (plant_stop.h). */
void api_stop_wrap(cavsim_sim *sim, const struct plant_factory *inner);

/* Open sim->out_dir's tables for the next run (sim->rd). */
int api_tables_open(cavsim_sim *sim, struct diag *d);

/* The check at the top of every entry point: CAVSIM_EMISUSE for a NULL
 * sim or one inherited by fork (with its message); else the message
 * cleared and CAVSIM_OK. */
int api_enter(cavsim_sim *sim);

/* rc of a failed call below: CAVSIM_EINTR when the stop check failed it. */
static inline int api_code(cavsim_sim *sim, int rc)
{
    if (rc != 0 && sim->stopped) {
        sim->stopped = false;
        return CAVSIM_EINTR;
    }
    return rc;
}

/* CAVSIM_OK if sim has a run whose state can be read; else a code and message. */
int api_need_state(cavsim_sim *sim);

/* rc with a message of its own in sim->err. */
int api_fail_msg(cavsim_sim *sim, int rc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Free the result row of the last run. */
void api_result_clear(cavsim_sim *sim);

#endif
