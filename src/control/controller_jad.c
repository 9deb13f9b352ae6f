/*
 * controller_jad.c - jam-absorption driving, the controller "jad" (see
 * controller_jad.h; docs/MODEL.md section 7b).
 *
 * Per step, for each tracked wave (downstream first): its inflow state
 * rho_in is the mean of rho_hat over jad_inflow_km behind its tail cell;
 * its candidates are the actuators upstream of its tail and downstream of
 * the next wave's head, not taken by a wave further downstream, nearest
 * first.  The first candidate whose absorbing speed (jad_meeting) is at
 * least jad_u_min_kmh drives at it (at most V: one that cannot arrive in
 * time drives at V, and the jam is no one's).  A candidate that would arrive
 * too early even at jad_u_min_kmh hands the wave upstream; if every one
 * would, the nearest drives at jad_u_min_kmh (it arrives early, but thins
 * the jam's inflow from the soonest moment).  A jam that grows even under
 * the thinned inflow gets the nearest candidate at jad_u_min_kmh, and is
 * planned again at the next step.  An actuator's speed is kept for
 * jad_replan_s before it is planned again (0: every step).  Every other
 * CAV drives at V ("fast-out" once the wave is gone or the actuator has
 * reached its tail).
 */
#include "control/controller_jad.h"

#include <math.h>
#include <stdlib.h>

#include "control/controller.h"
#include "core/ctm.h"

double jad_flow(const struct params *p, double rho)
{
    double free = p->v_kmh * rho, cong = p->w_kmh * (p->p_jam - rho);
    return free < cong ? free : cong;
}

double jad_shock_kmh(const struct params *p, double rho_a, double q_a, double rho_b, double q_b)
{
    if (fabs(rho_a - rho_b) < 1e-9) /* the same state: a characteristic */
        return rho_a <= p->sigma ? p->v_kmh : -p->w_kmh;
    return (q_a - q_b) / (rho_a - rho_b);
}

/* The plan for an actuator at y that lets the state rho_p through. */
static struct jad_plan plan_with(const struct params *p, const struct jad_jam *j, double y_km,
                                 double rho_p)
{
    struct jad_plan pl = {INFINITY, NAN, NAN, NAN, false};
    double q_c = jad_flow(p, j->rho_c), q_in = jad_flow(p, j->rho_in), q_p = jad_flow(p, rho_p);
    double s1 = jad_shock_kmh(p, j->rho_in, q_in, j->rho_c, q_c); /* tail, now       */
    double s2 = jad_shock_kmh(p, rho_p, q_p, j->rho_c, q_c);      /* tail, thinned   */
    double front = jad_shock_kmh(p, rho_p, q_p, j->rho_in, q_in); /* rho_p | rho_in  */
    double gap = j->z_km - j->tail_km, lambda = j->lambda_kmh;
    pl.tf_h = front > s1 ? (j->tail_km - y_km) / (front - s1) : INFINITY;
    if (s1 > lambda && gap / (s1 - lambda) <= pl.tf_h) {
        pl.t_h = gap / (s1 - lambda);
        pl.by_itself = true;
    } else if (s2 > lambda && isfinite(pl.tf_h)) {
        double gap_f = gap - (s1 - lambda) * pl.tf_h; /* head - tail when the front arrives */
        pl.t_h = pl.tf_h + gap_f / (s2 - lambda);
    } else {
        return pl;
    }
    pl.x_km = j->z_km + lambda * pl.t_h;
    pl.u_kmh = pl.t_h > 0.0 ? (pl.x_km - y_km) / pl.t_h : NAN;
    return pl;
}

struct jad_plan jad_meeting(const struct params *p, const struct jad_params *jp,
                            const struct jad_jam *j, double y_km)
{
    if (p->n_pass == 0) /* the CTM's q_pass = (V - u)(sigma - sigma_b): rho_p whatever u */
        return plan_with(p, j, y_km, p->sigma - p->sigma_b);
    /* a measured table: rho_p(u) = q_pass(u) / (V - u), u its fixed point */
    double u = jp->u_min_kmh < p->v_kmh ? jp->u_min_kmh : 0.5 * p->v_kmh;
    struct jad_plan pl = {INFINITY, NAN, NAN, NAN, false};
    for (int it = 0; it < 12; it++) {
        double rho_p = params_pass_flow(p, u) / (p->v_kmh - u);
        pl = plan_with(p, j, y_km, rho_p);
        if (!(pl.u_kmh == pl.u_kmh))
            break;
        double next = fmin(fmax(pl.u_kmh, jp->u_min_kmh), p->v_kmh - 0.1);
        if (fabs(next - u) < 1e-6)
            break;
        u = next;
    }
    return pl;
}

/* What jad remembers of one CAV (by draw id): its last plan. */
struct jad_memo {
    int wave;    /* the wave it was planned for, CONTROLLER_NO_FOCUS: none */
    double u;    /* the planned speed, km/h                                */
    double at_s; /* when it was planned, s                                 */
};

struct jad_state {
    const struct params *p;
    const struct jad_params *jp; /* its block in p */
    int n_memo;
    bool *taken;            /* [n_memo] by draw id: this step's absorbers */
    struct jad_memo memo[]; /* [n_memo] by draw id */
};

/* The jam of tracked wave tw as an actuator in cell `from` sees it on
 * rho_hat.  rho_in is the mean of the free cells (rho_hat <= sigma) of the
 * jad_inflow_km behind the cell upstream of the tail (the CTM smears the
 * shock over it) and ahead of the actuator (behind it is its own queue);
 * with none free, of all of them; with none, the cell behind the tail's. */
static struct jad_jam jam_of(const struct params *p, const struct jad_params *jp,
                             const struct tracked_wave *tw, const double *rho_hat, int from)
{
    int cells = (int)lround(jp->inflow_km / p->cell_km);
    int last = tw->tail_cell - 2;
    int first = last - (cells > 1 ? cells : 1) + 1;
    first = first > from ? first : from + 1;
    double sum = 0.0, sum_free = 0.0;
    int n = 0, n_free = 0;
    for (int i = first > 0 ? first : 0; i <= last; i++, n++) {
        sum += rho_hat[i];
        if (rho_hat[i] <= p->sigma)
            sum_free += rho_hat[i], n_free++;
    }
    int behind = tw->tail_cell > 0 ? tw->tail_cell - 1 : 0;
    double rho_in = n_free > 0 ? sum_free / n_free : n > 0 ? sum / n : rho_hat[behind];
    struct jad_jam j = {tw->z_km, tw->tail_cell * p->cell_km, tw->rho_c, tw->lambda_kmh, rho_in};
    return j;
}

/* A held plan of actuator cav for wave id at time t, or NaN. */
static double held_speed(const struct jad_state *st, const struct plant_cav *cav, int id, double t)
{
    if (cav->id < 0 || cav->id >= st->n_memo || st->jp->replan_s <= 0.0)
        return NAN;
    const struct jad_memo *m = &st->memo[cav->id];
    return m->wave == id && t - m->at_s < st->jp->replan_s ? m->u : NAN;
}

/* The candidate (index into in->cavs) that absorbs wave w, with its speed
 * in *u; -1 for none.  st->taken marks the actuators of waves downstream. */
static int absorber(const struct jad_state *st, const struct controller_input *in, int w, double *u)
{
    const struct params *p = st->p;
    const struct jad_params *jp = st->jp;
    const struct tracked_wave *tw = &in->tr->w[w];
    double tail_km = tw->tail_cell * p->cell_km;
    double upstream_end = w + 1 < in->tr->n ? in->tr->w[w + 1].z_km : -INFINITY;
    int nearest = -1;
    for (int k = 0; k < in->n; k++) {
        const struct plant_cav *cav = &in->cavs[k];
        bool own = cav->id >= 0 && cav->id < st->n_memo;
        if (cav->type != CAV_ACTUATOR || !own || st->taken[cav->id] || cav->y_km >= tail_km)
            continue;
        if (cav->y_km <= upstream_end)
            break; /* behind the next wave: it is that one's */
        double held = held_speed(st, cav, tw->id, in->t_s);
        if (held == held) {
            *u = held;
            return k;
        }
        struct jad_jam j = jam_of(p, jp, tw, in->rho_hat, ctm_cell_of(p, cav->y_km));
        struct jad_plan pl = jad_meeting(p, jp, &j, cav->y_km);
        nearest = nearest < 0 ? k : nearest;
        if (!isfinite(pl.t_h) || pl.u_kmh >= jp->u_min_kmh) {
            /* a growing jam: the most it can do is thin its inflow */
            *u = !isfinite(pl.t_h) ? jp->u_min_kmh : fmin(pl.u_kmh, p->v_kmh);
            return k;
        }
    }
    *u = jp->u_min_kmh; /* every one too early: the nearest thins as long as it can */
    return nearest;
}

static int jad_open(const struct controller_ops *self, const struct params *p, const void *block,
                    const struct draw *dr, void **state, struct diag *d)
{
    (void)self;
    int n = dr->n_cavs > 0 ? dr->n_cavs : 1;
    struct jad_state *st = malloc(sizeof *st + (size_t)n * sizeof st->memo[0]);
    bool *taken = calloc((size_t)n, sizeof *taken);
    *state = NULL;
    if (!st || !taken) {
        free(st);
        free(taken);
        return diag_set(d, CAV_ENOMEM, NULL, 0, "controller", "out of memory for the controller");
    }
    st->p = p;
    st->jp = block;
    st->taken = taken;
    st->n_memo = n;
    for (int k = 0; k < n; k++)
        st->memo[k] = (struct jad_memo){CONTROLLER_NO_FOCUS, 0.0, 0.0};
    *state = st;
    return CAV_OK;
}

/* Remember the plan of cav (or that it has none). */
static void remember(struct jad_state *st, const struct plant_cav *cav, int wave, double u,
                     double t)
{
    if (cav->id < 0 || cav->id >= st->n_memo)
        return;
    struct jad_memo *m = &st->memo[cav->id];
    if (wave == CONTROLLER_NO_FOCUS || m->wave != wave || !(t - m->at_s < st->jp->replan_s))
        *m = (struct jad_memo){wave, u, t};
}

static int jad_step(void *state, const struct controller_input *in, double *u_kmh, int *focus_wave)
{
    struct jad_state *st = state;
    const struct params *p = st->p;
    for (int i = 0; i < st->n_memo; i++)
        st->taken[i] = false;
    for (int k = 0; k < in->n; k++) {
        u_kmh[k] = p->v_kmh;
        focus_wave[k] = CONTROLLER_NO_FOCUS;
    }
    for (int w = 0; w < in->tr->n; w++) {
        double u;
        int k = absorber(st, in, w, &u);
        if (k < 0)
            continue;
        st->taken[in->cavs[k].id] = true;
        u_kmh[k] = u;
        focus_wave[k] = in->tr->w[w].id;
    }
    int controlled = 0;
    for (int k = 0; k < in->n; k++) {
        if (in->cavs[k].type != CAV_ACTUATOR)
            continue;
        remember(st, &in->cavs[k], focus_wave[k], u_kmh[k], in->t_s);
        controlled += u_kmh[k] < p->v_kmh;
    }
    return controlled;
}

static void jad_close(void *state)
{
    struct jad_state *st = state;
    if (st)
        free(st->taken);
    free(st);
}

#define JAD_KEY(field) CONTROLLER_KEY_DOUBLE, offsetof(struct jad_params, field)

static const struct controller_key jad_keys[] = {
    {"jad_u_min_kmh", NULL, JAD_KEY(u_min_kmh), 10.0, 0, INFINITY, CONTROLLER_KEY_MIN_OPEN, "km/h",
     "jad: lowest absorbing speed, km/h; slower is handed upstream"},
    {"jad_replan_s", NULL, JAD_KEY(replan_s), 0.0, 0, INFINITY, 0, "s",
     "jad: a planned speed is kept this long, s; 0: planned every step"},
    {"jad_inflow_km", NULL, JAD_KEY(inflow_km), 0.3, 0, INFINITY, CONTROLLER_KEY_MIN_OPEN, "km",
     "jad: rho_in is the mean rho_hat this far behind the tail, km"},
};

const struct controller_ops controller_jad_ops = {
    .name = "jad",
    .keys = jad_keys,
    .n_keys = (int)(sizeof jad_keys / sizeof jad_keys[0]),
    .block_size = sizeof(struct jad_params),
    .open = jad_open,
    .step = jad_step,
    .close = jad_close,
};
