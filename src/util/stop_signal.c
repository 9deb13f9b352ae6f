/*
 * stop_signal.c - the noted stop signal (see stop_signal.h).
 */
#include "util/stop_signal.h"

#include <string.h>

static volatile sig_atomic_t caught; /* the signal noted, 0 if none */

static void on_stop(int sig)
{
    caught = sig;
}

void stop_signal_catch(struct stop_signal_saved *saved, bool ignore_pipe)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    caught = 0;
    sigaction(SIGINT, &sa, &saved->old_int);
    sigaction(SIGTERM, &sa, &saved->old_term);
    saved->pipe_ignored = ignore_pipe;
    if (ignore_pipe) {
        sa.sa_handler = SIG_IGN;
        sigaction(SIGPIPE, &sa, &saved->old_pipe);
    }
}

void stop_signal_restore(const struct stop_signal_saved *saved)
{
    sigaction(SIGINT, &saved->old_int, NULL);
    sigaction(SIGTERM, &saved->old_term, NULL);
    if (saved->pipe_ignored)
        sigaction(SIGPIPE, &saved->old_pipe, NULL);
}

int stop_signal_caught(void)
{
    return (int)caught;
}
