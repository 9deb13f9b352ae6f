/*
 * trigger.c - sensing sets of the five cases (see trigger.h).
 */
#include "trigger.h"

#include <math.h>

#include "ctm.h"

void trigger_base(enum control_case c, const struct plant_cav *cavs, int n, bool *sensing)
{
    for (int k = 0; k < n; k++) {
        switch (c) {
        case CASE_NONE: sensing[k] = false; break;
        case CASE_PREDEFINED:
        case CASE_ADAPTIVE:
        case CASE_FULL: sensing[k] = cavs[k].type != CAV_INACTIVE; break;
        default: sensing[k] = true; break;
        }
    }
}

int trigger_adaptive(const struct params *p, const struct plant_cav *cavs, int n,
                     const double *rho_hat, bool *sensing)
{
    int reach = (int)floor(p->delta_km / p->cell_km + 1e-9);
    int added = 0;
    for (int k = 0; k < n; k++) {
        if (sensing[k])
            continue;
        int cell = ctm_cell_of(p, cavs[k].y_km);
        for (int i = cell; i <= cell + reach && i < p->n_cells; i++) {
            if (rho_hat[i] > p->sigma) {
                sensing[k] = true;
                added++;
                break;
            }
        }
    }
    return added;
}

void trigger_persistence_update(const struct params *p, const double *rho_hat, int *above)
{
    for (int i = 0; i < p->n_cells; i++)
        above[i] = rho_hat[i] > p->sigma + p->trigger_margin ? above[i] + 1 : 0;
}

int trigger_adaptive_robust(const struct params *p, const struct plant_cav *cavs, int n,
                            const int *above, bool *sensing)
{
    int reach = (int)floor(p->delta_km / p->cell_km + 1e-9);
    int need = p->trigger_steps > 1 ? p->trigger_steps : 1;
    int added = 0;
    for (int k = 0; k < n; k++) {
        if (sensing[k])
            continue;
        int cell = ctm_cell_of(p, cavs[k].y_km);
        for (int i = cell; i <= cell + reach && i < p->n_cells; i++) {
            if (above[i] >= need) {
                sensing[k] = true;
                added++;
                break;
            }
        }
    }
    return added;
}

void trigger_cells(const struct params *p, const struct plant_cav *cavs, int n, const bool *sensing,
                   bool *cells)
{
    for (int k = 0; k < n; k++) {
        if (!sensing[k])
            continue;
        int cell = ctm_cell_of(p, cavs[k].y_km);
        for (int i = cell - 1; i <= cell + 1; i++)
            if (i >= 0 && i < p->n_cells)
                cells[i] = true;
    }
}
