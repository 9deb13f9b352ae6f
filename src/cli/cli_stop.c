/*
 * cli_stop.c - runs that stop at SIGINT or SIGTERM (see cli_stop.h).
 */
#include "cli/cli_stop.h"

#include "plant/plant_stop.h"

void cli_stop_begin(struct cli_stop *cs)
{
    stop_signal_catch(&cs->saved, false);
}

void cli_stop_end(struct cli_stop *cs)
{
    stop_signal_restore(&cs->saved);
}

int cli_stop_check(void *ctx)
{
    (void)ctx;
    return stop_signal_caught();
}

int cli_stop_diag(const char *where, struct diag *d)
{
    return plant_stop_diag(where, stop_signal_caught(), d);
}
