/*
 * stop_signal.h - SIGINT and SIGTERM noted instead of ending the process,
 * so that a long command (a run, a sweep, a merge) stops through its
 * ordinary error path and leaves no half-written result.
 *
 * stop_signal_catch() installs the handler (no SA_RESTART: a blocking read
 * of a SUMO connection or a worker's pipe returns at once) and, if asked,
 * ignores SIGPIPE so that a closed pipe is an error code instead of death;
 * stop_signal_caught() says which signal came since; stop_signal_restore()
 * puts back what the process had.  The noted signal is the one
 * process-wide state of the program: a signal handler can reach nothing
 * else.  Not for threads (cavsim has none).
 */
#ifndef CAVSIM_STOP_SIGNAL_H
#define CAVSIM_STOP_SIGNAL_H

#include <signal.h>
#include <stdbool.h>

struct stop_signal_saved {
    struct sigaction old_int, old_term, old_pipe; /* before stop_signal_catch */
    bool pipe_ignored;                            /* old_pipe is set          */
};

/* Note SIGINT and SIGTERM from now on (the noted signal is cleared);
 * with ignore_pipe, ignore SIGPIPE too.  saved keeps the old handlers. */
void stop_signal_catch(struct stop_signal_saved *saved, bool ignore_pipe);

/* Restore the handlers stop_signal_catch replaced. */
void stop_signal_restore(const struct stop_signal_saved *saved);

/* SIGINT or SIGTERM if one came since stop_signal_catch, else 0. */
int stop_signal_caught(void);

#endif
