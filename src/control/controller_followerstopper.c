/*
 * controller_followerstopper.c - FollowerStopper (Stern et al., "Dissipation
 * of stop-and-go waves via control of autonomous vehicles: Field
 * experiments", TR-C 89, 2018, Sec. 3.1; docs/MODEL.md section 14): each
 * actuator drives at the desired speed U unless the gap to its leader
 * falls into one of three windows that grow with the closing speed, where
 * it follows the leader's speed or stops.  No memory, no communication: it
 * reads each actuator's own gap and leader speed (plant_cav's local view),
 * so it runs only on a plant that has one (SUMO).
 *
 * With dv = v_lead - v, dv- = min(dv, 0), dx_k = dx_k^0 + (dv-)^2 / (2 d_k)
 * (k = 1, 2, 3) and v~ = min(max(v_lead, 0), U), the command is
 *     0                                          dx <= dx_1
 *     v~ (dx - dx_1) / (dx_2 - dx_1)             dx_1 < dx <= dx_2
 *     v~ + (U - v~) (dx - dx_2) / (dx_3 - dx_2)  dx_2 < dx <= dx_3
 *     U                                          dx > dx_3 (or no leader)
 * in m/s, given to the plant in km/h and capped at V (u >= V: uncommanded).
 */
#include "control/controller.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

/* Its own parameter block (its keys below), in the paper's SI units. */
struct fs_params {
    double u_ms;     /* desired speed U, m/s                          */
    double dx0_m[3]; /* window offsets dx_k^0, k = 1..3, increasing, m */
    double d_ms2[3]; /* window curvatures d_k, m/s^2 (> 0)            */
};

struct fs_state {
    const struct params *p;
    const struct fs_params *q; /* its block in p */
};

/* The command of one actuator, m/s (the law above). */
static double fs_command(const struct fs_params *q, double gap_m, double v_ms, double v_lead_ms)
{
    double u = q->u_ms;
    if (!isfinite(gap_m) || isnan(v_lead_ms))
        return u; /* no leader ahead */
    double dv_minus = fmin(v_lead_ms - v_ms, 0.0);
    double dx[3];
    for (int k = 0; k < 3; k++)
        dx[k] = q->dx0_m[k] + dv_minus * dv_minus / (2.0 * q->d_ms2[k]);
    double v_tilde = fmin(fmax(v_lead_ms, 0.0), u);
    if (gap_m <= dx[0])
        return 0.0;
    if (gap_m <= dx[1])
        return v_tilde * (gap_m - dx[0]) / (dx[1] - dx[0]);
    if (gap_m <= dx[2])
        return v_tilde + (u - v_tilde) * (gap_m - dx[1]) / (dx[2] - dx[1]);
    return u;
}

static int fs_open(const struct controller_ops *self, const struct params *p, const void *block,
                   const struct draw *dr, void **state, struct diag *d)
{
    (void)self, (void)dr;
    struct fs_state *s = malloc(sizeof *s); /* no memory: the run's parameters */
    *state = s;
    if (!s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for FollowerStopper");
    s->p = p;
    s->q = block;
    return CAV_OK;
}

static int fs_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    const struct fs_state *s = state;
    const struct params *p = s->p;
    int commanded = 0;
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *c = &in->cavs[k];
        u_kmh[k] = p->v_kmh;
        if (focus_wave)
            focus_wave[k] = CONTROLLER_NO_FOCUS;
        if (c->type != CAV_ACTUATOR)
            continue;
        double u = 3.6 * fs_command(s->q, c->gap_m, c->v_kmh / 3.6, c->leader_v_kmh / 3.6);
        if (u < p->v_kmh) {
            u_kmh[k] = u;
            commanded++;
        }
    }
    return commanded;
}

static void fs_close(void *state)
{
    free(state);
}

/* The windows must increase (Stern et al. 2018; the ranges of the keys
 * hold the rest). */
static int fs_check(const struct controller_ops *self, const struct params *p, const void *block,
                    struct diag *d)
{
    (void)self;
    static const char *const dx_key[3] = {"fs_dx1_m", "fs_dx2_m", "fs_dx3_m"};
    const struct fs_params *q = block;
    (void)p;
    for (int k = 1; k < 3; k++)
        if (!(q->dx0_m[k] > q->dx0_m[k - 1]))
            return diag_set(d, CAV_EINVAL, NULL, 0, dx_key[k], "%s (%g) must exceed %s (%g)",
                            dx_key[k], q->dx0_m[k], dx_key[k - 1], q->dx0_m[k - 1]);
    return CAV_OK;
}

#define FS_KEY(field) CONTROLLER_KEY_DOUBLE, offsetof(struct fs_params, field)
#define INF INFINITY
#define OPEN CONTROLLER_KEY_MIN_OPEN

/* Stern et al. 2018, Sec. 3.1 (docs/MODEL.md section 14) */
static const struct controller_key fs_keys[] = {
    {"u_ms", "fs_u_ms", FS_KEY(u_ms), 7.0, 0, INF, OPEN, "m/s",
     "FollowerStopper: desired speed U, m/s"},
    {"dx1_m", "fs_dx1_m", FS_KEY(dx0_m[0]), 4.5, 0, INF, 0, "m",
     "FollowerStopper: window offset dx_1^0 (below dx_1: stop), m"},
    {"dx2_m", "fs_dx2_m", FS_KEY(dx0_m[1]), 5.25, 0, INF, 0, "m",
     "FollowerStopper: window offset dx_2^0 (> dx_1^0; up to dx_2: follow the leader), m"},
    {"dx3_m", "fs_dx3_m", FS_KEY(dx0_m[2]), 6.0, 0, INF, 0, "m",
     "FollowerStopper: window offset dx_3^0 (> dx_2^0; beyond dx_3: U), m"},
    {"d1_ms2", "fs_d1_ms2", FS_KEY(d_ms2[0]), 1.5, 0, INF, OPEN, "m/s^2",
     "FollowerStopper: curvature d_1 of window 1, m/s^2"},
    {"d2_ms2", "fs_d2_ms2", FS_KEY(d_ms2[1]), 1.0, 0, INF, OPEN, "m/s^2",
     "FollowerStopper: curvature d_2 of window 2, m/s^2"},
    {"d3_ms2", "fs_d3_ms2", FS_KEY(d_ms2[2]), 0.5, 0, INF, OPEN, "m/s^2",
     "FollowerStopper: curvature d_3 of window 3, m/s^2"},
};

const struct controller_ops controller_followerstopper_ops = {
    .name = "followerstopper",
    .keys = fs_keys,
    .n_keys = (int)(sizeof fs_keys / sizeof fs_keys[0]),
    .block_size = sizeof(struct fs_params),
    .check = fs_check,
    .open = fs_open,
    .step = fs_step,
    .close = fs_close,
    .needs_local_view = true,
};
