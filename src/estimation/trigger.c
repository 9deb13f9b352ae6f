/*
 * trigger.c - sensing sets of the cases (see trigger.h).
 */
#include "estimation/trigger.h"

#include "core/ctm.h"
#include "util/numeric.h"

void trigger_base(enum control_case c, const struct plant_cav *cavs, int n, bool *sensing)
{
    switch (c) { /* once per step, each case's loop on its own */
    case CASE_NONE:
    case CASE_DETECTORS:
        for (int k = 0; k < n; k++)
            sensing[k] = false;
        break;
    case CASE_PREDEFINED:
    case CASE_ADAPTIVE:
    case CASE_FULL:
        for (int k = 0; k < n; k++)
            sensing[k] = cavs[k].type != CAV_INACTIVE;
        break;
    default:
        for (int k = 0; k < n; k++)
            sensing[k] = true;
        break;
    }
}

int trigger_detector_cells(const struct params *p, int *cells)
{
    int n = 0;
    for (int k = 0; n < p->n_cells; k++) {
        double x = (k + 0.5) * p->detector_spacing_km;
        if (!(x < p->road_km))
            break;
        cells[n++] = ctm_cell_of(p, x);
    }
    return n;
}

/* Switch on every CAV not yet sensing within floor(delta/L) cells
 * upstream of (or in) a cell with congested[i]; returns how many. */
static int switch_on_near(const struct params *p, const struct plant_cav *cavs, int n,
                          const bool *congested, bool *sensing)
{
    int reach = floor_to_int(p->delta_km / p->cell_km + 1e-9);
    int added = 0;
    for (int k = 0; k < n; k++) {
        if (sensing[k])
            continue;
        int cell = ctm_cell_of(p, cavs[k].y_km);
        for (int i = cell; i <= cell + reach && i < p->n_cells; i++) {
            if (congested[i]) {
                sensing[k] = true;
                added++;
                break;
            }
        }
    }
    return added;
}

int trigger_adaptive(const struct params *p, const struct plant_cav *cavs, int n,
                     const double *rho_hat, bool *sensing)
{
    bool congested[PARAMS_MAX_CELLS];
    for (int i = 0; i < p->n_cells; i++)
        congested[i] = rho_hat[i] > p->sigma;
    return switch_on_near(p, cavs, n, congested, sensing);
}

void trigger_persistence_update(const struct params *p, const double *rho_hat, int *above)
{
    for (int i = 0; i < p->n_cells; i++)
        above[i] = rho_hat[i] > p->sigma + p->trigger_margin ? above[i] + 1 : 0;
}

int trigger_adaptive_robust(const struct params *p, const struct plant_cav *cavs, int n,
                            const int *above, bool *sensing)
{
    int need = p->trigger_steps > 1 ? p->trigger_steps : 1;
    bool congested[PARAMS_MAX_CELLS];
    for (int i = 0; i < p->n_cells; i++)
        congested[i] = above[i] >= need;
    return switch_on_near(p, cavs, n, congested, sensing);
}

void trigger_cells(const struct params *p, const struct plant_cav *cavs, int n, const bool *sensing,
                   bool *cells)
{
    for (int k = 0; k < n; k++) {
        if (!sensing[k])
            continue;
        int first, last;
        trigger_reported_cells(p, cavs[k].y_km, &first, &last);
        for (int i = first; i <= last; i++)
            cells[i] = true;
    }
}
