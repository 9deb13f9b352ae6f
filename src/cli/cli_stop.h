/*
 * cli_stop.h - runs of the command line that stop cleanly at SIGINT or
 * SIGTERM.
 *
 * A command that writes a run directory (run, compare) installs the
 * handlers (cli_stop_begin) and opens its plants through the one stop
 * wrapper (plant/plant_stop.h, with cli_stop_check; `run` through the
 * library's cavsim_set_stop, which uses the same wrapper).  The handler
 * only notes the signal; the wrapped plant's next advance (or open) then
 * fails with CAV_EIO, "interrupted by signal N", so the run unwinds through
 * its ordinary error path: its temporary directory is removed and an old
 * DIR stays as it was.  A signal that comes while the directory is being
 * swapped in waits for the swap.  cli_stop_end restores the handlers the
 * process had.
 *
 * The signal is noted by util/stop_signal (stop_signal_caught()), as for
 * the sweep and the merge.
 */
#ifndef CAVSIM_CLI_STOP_H
#define CAVSIM_CLI_STOP_H

#include "util/diag.h"
#include "util/stop_signal.h"

struct cli_stop {
    struct stop_signal_saved saved; /* the handlers before cli_stop_begin */
};

/* Note SIGINT and SIGTERM from now on (no SA_RESTART: a blocking read of
 * a SUMO connection returns at once). */
void cli_stop_begin(struct cli_stop *cs);

/* Restore the handlers cli_stop_begin replaced. */
void cli_stop_end(struct cli_stop *cs);

/* The stop check of plant_stop_wrap and cavsim_set_stop: the signal noted
 * (0: none); ctx unused. */
int cli_stop_check(void *ctx);

/* CAV_EIO "interrupted by signal N" naming where (the signal noted). */
int cli_stop_diag(const char *where, struct diag *d);

#endif
