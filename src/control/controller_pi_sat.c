/*
 * controller_pi_sat.c - PI with saturation (Stern et al., TR-C 89, 2018,
 * Sec. 3.2; docs/MODEL.md section 14): each actuator drives at its own
 * mean speed U over the last pi_history_s (38 s), plus a catch-up term
 * when the gap is large, blended with its leader's speed when the gap is
 * small, through a first-order filter on its command.  Per step j (of T):
 *     v_target = U + v_catch min(max((dx - g_l) / (g_u - g_l), 0), 1)
 *     dx_s = max(dxs_time_s * dv, dxs_min), dv = v_lead - v
 *     alpha = min(max((dx - dx_s) / gamma, 0), 1),  beta = 1 - alpha / 2
 *     v_cmd <- beta (alpha v_target + (1 - alpha) v_lead) + (1 - beta) v_cmd
 * in m/s, given to the plant in km/h and capped at V.  The memory (the
 * speed history and v_cmd) is per actuator (draw id) in the state; v_cmd
 * starts at the actuator's speed when first seen.  With no leader ahead
 * alpha = 1 (the gap is infinite).  The law is applied once per step of
 * the loop (the paper's car ran it at a fixed rate; the ring runs T = 0.1 s).
 */
#include "control/controller.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

/* Its own parameter block (its keys below), in the paper's SI units. */
struct pi_params {
    double history_s;  /* U is the actuator's mean speed over this past, s     */
    double g_l_m;      /* gap where the catch-up term starts, m                 */
    double g_u_m;      /* gap where it reaches v_catch, m (> g_l)               */
    double v_catch_ms; /* catch-up speed added to U at large gaps, m/s          */
    double gamma_m;    /* width of the alpha ramp above the safe gap, m         */
    double dxs_min_m;  /* safe gap dx_s = max(dxs_time_s dv, this), m           */
    double dxs_time_s; /* s                                                     */
};

struct pi_actuator {
    double *hist; /* [n_hist] its last speeds, m/s, a ring   */
    int count;    /* samples held (<= n_hist)                 */
    int head;     /* where the next sample goes               */
    double v_cmd; /* its last command, m/s                    */
    bool started; /* v_cmd set                                */
};

struct pi_state {
    const struct params *p;
    const struct pi_params *q; /* its block in p */
    int n_cavs, n_hist;
    struct pi_actuator *a; /* [n_cavs] by draw id     */
    double *store;         /* [n_cavs * n_hist]       */
};

static void pi_close(void *state)
{
    struct pi_state *s = state;
    if (!s)
        return;
    free(s->a);
    free(s->store);
    free(s);
}

static int pi_open(const struct controller_ops *self, const struct params *p, const void *block,
                   const struct draw *dr, void **state, struct diag *d)
{
    (void)self;
    *state = NULL;
    struct pi_state *s = calloc(1, sizeof *s);
    if (!s)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the PI controller");
    s->p = p;
    s->q = block;
    s->n_cavs = dr->n_cavs;
    double n = round(s->q->history_s / p->step_s);
    s->n_hist = n < 1.0 ? 1 : (int)n;
    size_t cells = (size_t)(s->n_cavs > 0 ? s->n_cavs : 1);
    s->a = calloc(cells, sizeof *s->a);
    s->store = calloc(cells * (size_t)s->n_hist, sizeof *s->store);
    if (!s->a || !s->store) {
        pi_close(s);
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory for the PI controller");
    }
    for (int j = 0; j < s->n_cavs; j++)
        s->a[j].hist = s->store + (size_t)j * (size_t)s->n_hist;
    *state = s;
    return CAV_OK;
}

/* Add this step's speed to a's history; returns U, the mean of what it holds. */
static double remember_speed(struct pi_actuator *a, int n_hist, double v_ms)
{
    a->hist[a->head] = v_ms;
    a->head = (a->head + 1) % n_hist;
    if (a->count < n_hist)
        a->count++;
    double sum = 0.0;
    for (int i = 0; i < a->count; i++)
        sum += a->hist[i];
    return sum / a->count;
}

static double clip01(double x)
{
    return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
}

/* One step of the law above for one actuator; returns its new v_cmd, m/s. */
static double pi_command(const struct pi_params *q, struct pi_actuator *a, double u_mean,
                         double gap_m, double v_ms, double v_lead_ms)
{
    bool leader = isfinite(gap_m) && !isnan(v_lead_ms);
    double target =
        u_mean +
        q->v_catch_ms * (leader ? clip01((gap_m - q->g_l_m) / (q->g_u_m - q->g_l_m)) : 1.0);
    double alpha = 1.0;
    if (leader) {
        double dx_s = fmax(q->dxs_time_s * (v_lead_ms - v_ms), q->dxs_min_m);
        alpha = clip01((gap_m - dx_s) / q->gamma_m);
    }
    double beta = 1.0 - 0.5 * alpha;
    double blend = alpha * target + (alpha < 1.0 ? (1.0 - alpha) * v_lead_ms : 0.0);
    if (!a->started) {
        a->v_cmd = v_ms;
        a->started = true;
    }
    a->v_cmd = beta * blend + (1.0 - beta) * a->v_cmd;
    return a->v_cmd;
}

static int pi_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    struct pi_state *s = state;
    const struct params *p = s->p;
    int commanded = 0;
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *c = &in->cavs[k];
        u_kmh[k] = p->v_kmh;
        if (focus_wave)
            focus_wave[k] = CONTROLLER_NO_FOCUS;
        if (c->type != CAV_ACTUATOR || c->id < 0 || c->id >= s->n_cavs)
            continue;
        struct pi_actuator *a = &s->a[c->id];
        double v = c->v_kmh / 3.6;
        double u_mean = remember_speed(a, s->n_hist, v);
        double u = 3.6 * pi_command(s->q, a, u_mean, c->gap_m, v, c->leader_v_kmh / 3.6);
        if (u < p->v_kmh) {
            u_kmh[k] = u;
            commanded++;
        }
    }
    return commanded;
}

/* The gap window must open upwards (the ranges of the keys hold the rest). */
static int pi_check(const struct controller_ops *self, const struct params *p, const void *block,
                    struct diag *d)
{
    (void)self;
    const struct pi_params *q = block;
    (void)p;
    if (!(q->g_u_m > q->g_l_m))
        return diag_set(d, CAV_EINVAL, NULL, 0, "pi_g_u_m",
                        "pi_g_u_m (%g) must exceed pi_g_l_m (%g)", q->g_u_m, q->g_l_m);
    return CAV_OK;
}

#define PI_KEY(field) CONTROLLER_KEY_DOUBLE, offsetof(struct pi_params, field)
#define INF INFINITY

/* Stern et al. 2018, Sec. 3.2 (docs/MODEL.md section 14) */
static const struct controller_key pi_keys[] = {
    {"history_s", "pi_history_s", PI_KEY(history_s), 38.0, 0, 3600, CONTROLLER_KEY_MIN_OPEN, "s",
     "PI with saturation: U is the actuator's own mean speed over this past, s"},
    {"g_l_m", "pi_g_l_m", PI_KEY(g_l_m), 7.0, 0, INF, 0, "m",
     "PI with saturation: gap g_l where the catch-up term starts, m"},
    {"g_u_m", "pi_g_u_m", PI_KEY(g_u_m), 30.0, 0, INF, 0, "m",
     "PI with saturation: gap g_u (> g_l) where it reaches v_catch, m"},
    {"v_catch_ms", "pi_v_catch_ms", PI_KEY(v_catch_ms), 1.0, 0, INF, 0, "m/s",
     "PI with saturation: catch-up speed v_catch added to U, m/s"},
    {"gamma_m", "pi_gamma_m", PI_KEY(gamma_m), 2.0, 0, INF, CONTROLLER_KEY_MIN_OPEN, "m",
     "PI with saturation: width gamma of the alpha ramp above the safe gap, m"},
    {"dxs_min_m", "pi_dxs_min_m", PI_KEY(dxs_min_m), 4.0, 0, INF, 0, "m",
     "PI with saturation: safe gap dx_s = max(dxs_time_s * dv, this), m"},
    {"dxs_time_s", "pi_dxs_time_s", PI_KEY(dxs_time_s), 2.0, 0, INF, 0, "s",
     "PI with saturation: the time factor of dx_s, s"},
};

const struct controller_ops controller_pi_sat_ops = {
    .name = "pi_sat",
    .keys = pi_keys,
    .n_keys = (int)(sizeof pi_keys / sizeof pi_keys[0]),
    .block_size = sizeof(struct pi_params),
    .check = pi_check,
    .open = pi_open,
    .step = pi_step,
    .close = pi_close,
    .needs_local_view = true,
};
