/*
 * controller_vsl.c - the controller "vsl": SPECIALIST, dynamic speed limits
 * from fixed signs that resolve a stop-and-go wave by shock-wave theory
 * (Hegyi, Hoogendoorn, Schreuder, Stoelhorst, Viti, TR-C 16, 2008; field
 * test on the A12: Hegyi and Hoogendoorn, ITSC 2010).  docs/MODEL.md
 * section 15 has the equations and what is left out.
 *
 * It commands no CAV (every u = V): it reads the estimate and the tracked
 * waves, and writes a limit per sign (ops->signs).  Per step:
 *   - a plan whose time is up is released (every sign blank);
 *   - without a plan, the downstream-most tracked wave that is resolvable
 *     (controller_vsl_fronts) gets one: a zone of whole signs ending at the
 *     last sign boundary upstream of the jam's tail, long enough that the
 *     limited traffic (state 3) feeds the tail until the jam is gone, held
 *     for that time.  A zone that does not fit on the road is no plan;
 *   - under a plan, a sign of the zone shows v_lim unless the jam's head
 *     (moving at s24 from where it was at the start) has reached it: the
 *     jam's outflow must leave at V, else the zone's end holds a new jam.
 */
#include "control/controller.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "core/ctm.h"

/* State 1 is the mean estimate over this stretch upstream of the tail, km. */
#define VSL_UPSTREAM_KM 1.0
/* Slack on sign boundaries against rounding, km. */
#define VSL_EPS_KM 1e-9

/* The model's equilibrium FD, veh/h. */
static double fd_flow(const struct params *p, double rho)
{
    return fmin(p->v_kmh * rho, p->w_kmh * (p->p_jam - rho));
}

static double front(double qi, double ri, double qj, double rj)
{
    return (qi - qj) / (ri - rj);
}

void controller_vsl_fronts(const struct params *p, double v_lim_kmh, double rho1, double rho2,
                           double jam_km, struct vsl_fronts *f)
{
    const double V = p->v_kmh, v_lim = v_lim_kmh;
    f->rho1 = rho1, f->q1 = fd_flow(p, rho1);
    f->rho2 = rho2, f->q2 = fd_flow(p, rho2);
    f->rho3 = rho1, f->q3 = v_lim * rho1;
    f->rho4 = params_rho_discharge(p, rho2), f->q4 = V * f->rho4;
    f->rho5 = f->q3 / V, f->q5 = f->q3;
    f->s12 = front(f->q1, f->rho1, f->q2, f->rho2);
    f->s23 = front(f->q2, f->rho2, f->q3, f->rho3);
    f->s24 = front(f->q2, f->rho2, f->q4, f->rho4);
    f->s25 = front(f->q2, f->rho2, f->q5, f->rho5);
    f->s_tail = fmin(f->s23, f->s25);
    f->resolvable = rho1 <= p->sigma && rho2 > p->sigma && f->s_tail > f->s24;
    f->t_resolve_h = f->resolvable ? jam_km / (f->s_tail - f->s24) : INFINITY;
    f->zone_km = f->resolvable ? f->t_resolve_h * (v_lim - f->s_tail) : INFINITY;
}

struct vsl_plan {
    bool on;
    double t0_s, t_end_s; /* switched on, released */
    double up_km, dn_km;  /* the zone [up, dn), on sign boundaries */
    double z0_km;         /* the jam's head at t0 */
    double head_kmh;      /* its speed, s24 */
};

/* Its own parameter block (its key below; where the signs stand is the
 * road's: params.vsl_sign_spacing_km). */
struct vsl_params {
    double speed_kmh; /* the limit a sign shows (state 3's speed), km/h */
};

struct vsl_state {
    const struct params *p;
    double v_lim_kmh; /* its block's speed_kmh */
    int n_signs;
    struct vsl_plan plan;
    double *limit; /* [n_signs] km/h */
};

/* The mean estimate over [from, to) km, at least one cell. */
static double mean_over(const struct params *p, const double *rho_hat, double from_km, double to_km)
{
    int a = ctm_cell_of(p, from_km), b = ctm_cell_of(p, to_km - VSL_EPS_KM);
    if (b < a)
        b = a;
    double sum = 0.0;
    for (int i = a; i <= b; i++)
        sum += rho_hat[i];
    return sum / (b - a + 1);
}

/* A plan for wave w at t_s, or false when it is not resolvable in the road. */
static bool plan_for(const struct params *p, double v_lim, const double *rho_hat,
                     const struct tracked_wave *w, double t_s, struct vsl_plan *out)
{
    const double s = p->vsl_sign_spacing_km, V = p->v_kmh;
    double tail_km = w->tail_cell * p->cell_km;
    if (tail_km <= 0.0 || w->z_km <= tail_km)
        return false;
    double rho1 = mean_over(p, rho_hat, fmax(0.0, tail_km - VSL_UPSTREAM_KM), tail_km);
    struct vsl_fronts f;
    controller_vsl_fronts(p, v_lim, rho1, w->rho_c, w->z_km - tail_km, &f);
    if (!f.resolvable)
        return false;
    /* the state-1 traffic between the zone's end and the tail still joins
       the jam: the tail runs at s12 until the zone's outflow (5-1 front at V)
       reaches it, t_gap later, the jam then longer by (s24 - s12) t_gap */
    double dn = floor(tail_km / s + VSL_EPS_KM) * s;
    double t_gap = (tail_km - dn) / (V - f.s12);
    double jam = w->z_km - tail_km + (f.s24 - f.s12) * t_gap;
    double t_r = t_gap + jam / (f.s_tail - f.s24);
    /* the 3' front (arrivals at q1) enters at up and runs at v_lim: it must
       not reach the tail, at tail_km + s12 t_gap + s_tail (t - t_gap), before t_r */
    double tail_end = tail_km + f.s12 * t_gap + f.s_tail * (t_r - t_gap);
    double need = v_lim * t_r - (tail_end - dn);
    double up = dn - ceil(fmax(need, s) / s - VSL_EPS_KM) * s;
    if (up < -VSL_EPS_KM)
        return false; /* the zone does not fit upstream of the jam */
    *out = (struct vsl_plan){true, t_s, t_s + 3600.0 * t_r, up, dn, w->z_km, f.s24};
    return true;
}

static int vsl_open(const struct controller_ops *self, const struct params *p, const void *block,
                    const struct draw *dr, void **state, struct diag *d)
{
    (void)self, (void)dr;
    int n = params_n_signs(p);
    struct vsl_state *st = calloc(1, sizeof *st);
    double *limit = calloc((size_t)n, sizeof *limit);
    if (!st || !limit) {
        free(st);
        free(limit);
        *state = NULL;
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    }
    st->p = p;
    st->v_lim_kmh = ((const struct vsl_params *)block)->speed_kmh;
    st->n_signs = n;
    st->limit = limit;
    for (int k = 0; k < n; k++)
        limit[k] = p->v_kmh;
    *state = st;
    return CAV_OK;
}

/* The limits of the plan at t_s. */
static void show(struct vsl_state *st, double t_s)
{
    const struct params *p = st->p;
    const struct vsl_plan *pl = &st->plan;
    double head = pl->z0_km + pl->head_kmh * (t_s - pl->t0_s) / 3600.0;
    for (int k = 0; k < st->n_signs; k++) {
        double a = k * p->vsl_sign_spacing_km, b = a + p->vsl_sign_spacing_km;
        bool on = pl->on && a >= pl->up_km - VSL_EPS_KM && b <= pl->dn_km + VSL_EPS_KM &&
                  b <= head + VSL_EPS_KM;
        st->limit[k] = on ? st->v_lim_kmh : p->v_kmh;
    }
}

static int vsl_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    struct vsl_state *st = state;
    const struct params *p = st->p;
    for (int k = 0; k < in->n; k++) {
        u_kmh[k] = p->v_kmh;
        focus_wave[k] = CONTROLLER_NO_FOCUS;
    }
    if (st->plan.on && in->t_s >= st->plan.t_end_s)
        st->plan.on = false;
    for (int w = 0; !st->plan.on && w < in->tr->n; w++) /* downstream first */
        plan_for(p, st->v_lim_kmh, in->rho_hat, &in->tr->w[w], in->t_s, &st->plan);
    show(st, in->t_s);
    return 0;
}

static const double *vsl_signs(void *state, int *n_signs)
{
    const struct vsl_state *st = state;
    *n_signs = st->n_signs;
    return st->limit;
}

static void vsl_close(void *state)
{
    struct vsl_state *st = state;
    if (!st)
        return;
    free(st->limit);
    free(st);
}

/* The limit in (0, V] (its key's range holds > 0). */
static int vsl_check(const struct controller_ops *self, const struct params *p, const void *block,
                     struct diag *d)
{
    (void)self;
    double v = ((const struct vsl_params *)block)->speed_kmh;
    if (!(v > 0.0 && v <= p->v_kmh))
        return diag_set(d, CAV_EINVAL, NULL, 0, "vsl_speed_kmh",
                        "vsl_speed_kmh (%g) must be in (0, %g]", v, p->v_kmh);
    return CAV_OK;
}

static const struct controller_key vsl_keys[] = {
    {"vsl_speed_kmh", NULL, CONTROLLER_KEY_DOUBLE, offsetof(struct vsl_params, speed_kmh), 60.0, 0,
     INFINITY, CONTROLLER_KEY_MIN_OPEN, "km/h",
     "controller vsl: the limit a sign shows, km/h (SPECIALIST: 60); <= V"},
};

const struct controller_ops controller_vsl_ops = {
    .name = "vsl",
    .keys = vsl_keys,
    .n_keys = 1,
    .block_size = sizeof(struct vsl_params),
    .check = vsl_check,
    .open = vsl_open,
    .step = vsl_step,
    .close = vsl_close,
    .signs = vsl_signs,
};
