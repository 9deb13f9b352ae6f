/*
 * controller.c - moving-bottleneck control (see controller.h).
 */
#include "controller.h"

#include <math.h>
#include <stdbool.h>

#include "ctm.h"

double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar)
{
    double passed = p->sigma - p->sigma_b;
    return (p->v_kmh * (f->rho_d - passed) + f->lambda_kmh * (rho_bar - f->rho_d)) /
           (rho_bar - passed);
}

double controller_mean_density(const struct params *p, const double *rho_hat, int first, int last)
{
    double sum = 0.0;
    for (int i = first; i <= last; i++)
        sum += rho_hat[i];
    if (p->rho_bar_as_printed && last > first)
        return sum / (last - first);
    return sum / (last - first + 1);
}

int controller_compute(const struct params *p, const struct plant_cav *cavs, int n,
                       const double *rho_hat, const struct tracker *tr, double *u_kmh,
                       int *focus_wave)
{
    int controlled = 0;
    bool handing_over = false; /* an actuator downstream saturated */
    struct control_focus handed = {0};
    int handed_id = -1;
    bool have_lead = false; /* a controlled actuator downstream */
    struct control_focus lead = {0};
    int lead_id = -1;

    for (int k = 0; k < n; k++) {
        u_kmh[k] = p->v_kmh;
        if (focus_wave)
            focus_wave[k] = -1;
        if (cavs[k].type != CAV_ACTUATOR)
            continue;
        int cell = ctm_cell_of(p, cavs[k].y_km);
        struct control_focus f = {0};
        int f_id = -1;
        bool have = false;
        if (handing_over && handed.head_cell > cell) {
            f = handed, f_id = handed_id, have = true;
        } else {
            /* the nearest tracked wave or controlled-actuator queue ahead */
            for (int w = 0; w < tr->n; w++) {
                const struct tracked_wave *tw = &tr->w[w];
                if (tw->head_cell > cell && (!have || tw->head_cell < f.head_cell)) {
                    f = (struct control_focus){tw->z_km, tw->head_cell, tw->rho_d, tw->lambda_kmh};
                    f_id = tw->id;
                    have = true;
                }
            }
            if (have_lead && lead.head_cell > cell && (!have || lead.head_cell <= f.head_cell))
                f = lead, f_id = lead_id, have = true;
        }
        handing_over = false;
        if (!have)
            continue;
        int last = f.head_cell < p->n_cells ? f.head_cell : p->n_cells - 1;
        double u = controller_speed(p, &f, controller_mean_density(p, rho_hat, cell, last));
        if (!(u >= p->u_min_kmh)) { /* also catches rho_bar <= sigma - sigma_b */
            u = p->u_min_kmh;
            handing_over = true;
            handed = f;
            handed_id = f_id;
        }
        if (u > p->v_kmh)
            u = p->v_kmh;
        u_kmh[k] = u;
        if (focus_wave)
            focus_wave[k] = f_id;
        if (u < p->v_kmh) {
            controlled++;
            have_lead = true;
            lead = (struct control_focus){cavs[k].y_km, cell, params_rho_bottleneck(p, u), u};
            lead_id = -2 - k;
        }
    }
    return controlled;
}
