/*
 * run_output_size.c - the output limit of a run's tables (see run_output.h).
 */
#include <math.h>
#include <stdio.h>

#include "io/run_output.h"

int run_output_check_size(const struct params *p, const char *dir, struct diag *d)
{
    double mb = 2.0 * 6.0 * (double)p->n_cells * (double)p->n_steps / 1e6;
    if (mb <= p->max_output_mb)
        return CAV_OK;
    char path[RUN_DIR_PATH_MAX];
    snprintf(path, sizeof path, "%s/density.csv", dir);
    return diag_set(d, CAV_EINVAL, path, 0, "max_output_mb",
                    "the run's tables would pass the output limit of %g MB (at least %.0f MB: "
                    "%d cells x %d steps); nothing written (--set max_output_mb=N to allow more)",
                    p->max_output_mb, ceil(mb), p->n_cells, p->n_steps);
}
