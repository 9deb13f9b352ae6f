/*
 * profile.c - reference density profiles of waves and moving bottlenecks
 * (see profile.h).
 */
#include "core/profile.h"

#include <math.h>
#include "util/numeric.h"

int profile_wave(const struct params *p, double z_km, int tail_cell, double rho_c, double rho_d,
                 double *ref, int *first)
{
    int head = floor_to_int(z_km / p->cell_km);
    double frac = z_km / p->cell_km - head;
    if (tail_cell > head)
        tail_cell = head;
    int count = 0;
    for (int i = tail_cell; i < head; i++)
        ref[count++] = rho_c;
    ref[count++] = rho_d + (rho_c - rho_d) * frac;
    ref[count++] = rho_d;
    ref[count++] = rho_d; /* see profile.h */
    *first = tail_cell;
    return count;
}

int profile_bottleneck(const struct params *p, double y_km, double u_kmh, double *ref, int *first)
{
    int cell = floor_to_int(y_km / p->cell_km);
    double frac = y_km / p->cell_km - cell;
    double rho_b = params_rho_bottleneck(p, u_kmh);
    double passed = p->sigma - p->sigma_b;
    ref[0] = rho_b;
    ref[1] = passed + (rho_b - passed) * frac;
    ref[2] = passed;
    *first = cell - 1;
    return 3;
}
