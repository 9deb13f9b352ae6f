/*
 * controller.c - what every controller shares (see controller.h): the
 * speed of eq. (um), rho_bar, when an actuator acts as a bottleneck, and
 * the opening of a controller on a plant (the registry by name is
 * controller_registry.c).
 */
#include "control/controller.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "plant/plant_registry.h"

/*
 * F(u) = q_pass(u) - (V - lambda_d) rho_d + rho_bar (u - lambda_d): the
 * rate at which the vehicles between actuator and head change, less
 * rho_bar times the rate at which the gap closes.  F(u) = 0 is eq. (um);
 * F(u) > 0: the actuator reaches the head before the vehicles are gone.
 */
static double arrival_excess(const struct params *p, const struct control_focus *f, double rho_bar,
                             double u)
{
    return params_pass_flow(p, u) - (p->v_kmh - f->lambda_kmh) * f->rho_d +
           rho_bar * (u - f->lambda_kmh);
}

double controller_speed(const struct params *p, const struct control_focus *f, double rho_bar)
{
    if (p->n_pass == 0) { /* the paper's closed form, q_pass = (V - u)(sigma - sigma_b) */
        double passed = p->sigma - p->sigma_b;
        return (p->v_kmh * (f->rho_d - passed) + f->lambda_kmh * (rho_bar - f->rho_d)) /
               (rho_bar - passed);
    }
    /* F is linear between the table's speeds: from V down to u_min, the
       highest u with F(u) = 0, where the actuator stops arriving too early */
    double hi = p->v_kmh, f_hi = arrival_excess(p, f, rho_bar, hi);
    if (f_hi <= 0.0)
        return hi;
    for (int k = p->n_pass; k >= 0; k--) {
        double lo = k > 0 ? p->pass_u_kmh[k - 1] : p->u_min_kmh;
        if (lo >= hi)
            continue;
        if (lo < p->u_min_kmh)
            lo = p->u_min_kmh;
        double f_lo = arrival_excess(p, f, rho_bar, lo);
        if (f_lo <= 0.0)
            return lo + (hi - lo) * (-f_lo) / (f_hi - f_lo);
        if (lo <= p->u_min_kmh)
            break;
        hi = lo, f_hi = f_lo;
    }
    return -INFINITY; /* even u_min reaches the head too early */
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

bool controller_acts_as_bottleneck(const struct params *p, double u_kmh, double v_kmh)
{
    return u_kmh < p->v_kmh && v_kmh >= u_kmh - 1.0;
}

/* ops refused on a plant without the actuators' local view. */
static int refuse_without_view(const struct controller_ops *ops, struct diag *d)
{
    return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                    "'%s' acts from each actuator's gap and its leader's speed, and this "
                    "plant has neither (the CTM has cell densities, no gaps): use the SUMO "
                    "plant",
                    ops->name);
}

int controller_check_plant(const struct params *p, const char *plant, bool has_local_view,
                           struct diag *d)
{
    const struct controller_ops *ops = controller_find(p->controller);
    if (ops && ops->needs_local_view && !has_local_view)
        return refuse_without_view(ops, d);
    const struct plant_kind *k = plant_find(plant); /* its own check of the needs */
    const struct plant_needs needs = {ops && ops->needs_local_view, ops && ops->signs};
    return k && k->check ? k->check(p, &needs, d) : CAV_OK;
}

int controller_open_on(const struct controller_ops *ops, const struct params *p,
                       const struct draw *dr, bool has_local_view, void **state, struct diag *d)
{
    *state = NULL;
    if (ops->needs_local_view && !has_local_view)
        return refuse_without_view(ops, d);
    const void *block = controller_block(p, ops);
    if (!block)
        return diag_set(d, CAV_EINVAL, NULL, 0, "controller",
                        "the parameters were made before controller '%s' was registered "
                        "(register it before loading the scenario)",
                        ops->name);
    return ops->open(ops, p, block, dr, state, d);
}
