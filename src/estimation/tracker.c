/*
 * tracker.c - waves found on the reconstructed density (see tracker.h).
 */
#include "estimation/tracker.h"

#include <math.h>
#include <string.h>

#include "plant/waves.h"
#include "util/numeric.h"

void tracker_init(struct tracker *tr)
{
    memset(tr, 0, sizeof *tr);
}

/* Head position inside cell b from its density: the jammed fraction. */
static double head_in_cell(const struct params *p, int b, double rho_b, double rho_c, double rho_d)
{
    double frac = rho_c > rho_d ? (rho_b - rho_d) / (rho_c - rho_d) : 1.0;
    frac = min_of(1.0, max_of(0.0, frac));
    return (b + frac) * p->cell_km;
}

static bool is_bottleneck_cell(int i, const int *cells, int n)
{
    for (int k = 0; k < n; k++)
        if (i == cells[k])
            return true;
    return false;
}

/* A piece of congestion whose downstream end is an actuator's cell or the
 * cell behind it is that actuator's queue. */
static bool ends_at_bottleneck(int head, const int *cells, int n)
{
    return is_bottleneck_cell(head, cells, n) || is_bottleneck_cell(head + 1, cells, n);
}

/* The old wave, not yet taken, whose predicted head is on or next to the
 * piece [a, head]; -1 if none. */
static int match_old(const struct tracker *tr, const struct params *p, const bool *taken, int a,
                     int head)
{
    for (int k = 0; k < tr->n; k++) {
        int h = floor_to_int(tr->w[k].z_km / p->cell_km);
        if (!taken[k] && h >= a - 1 && h <= head + 1)
            return k;
    }
    return -1;
}

/* A piece of congestion [a, end] and the data the tracker reads on it. */
struct piece {
    int a, end;
    const double *rho_hat;
    const bool *measured;
    const double *speed; /* measured speeds (NaN: none), or NULL */
};

/*
 * Cell i belongs to a jam of this threshold: denser than it, and not
 * measured moving at jam_speed_kmh or more (a queue behind a slow
 * actuator moves near its speed, a jam's vehicles stand or crawl).
 */
static bool jam_cell(const struct params *p, const struct piece *pc, int i, double threshold)
{
    if (!(pc->rho_hat[i] > threshold))
        return false;
    return !(p->jam_speed_kmh > 0.0 && pc->speed && pc->speed[i] >= p->jam_speed_kmh);
}

/*
 * The jam of a piece: its downstream-most jam cell and the contiguous jam
 * cells behind it.  The head is in the cell after that dense cell (the
 * piece may reach further downstream: the cells the head has just left
 * still discharge above sigma), or in the dense cell itself when it ends
 * the piece.  Sets *tail, *last (the downstream-most jam cell) and *head;
 * false if there is no jam cell.
 */
static bool find_jam(const struct params *p, const struct piece *pc, double threshold, int *tail,
                     int *last, int *head)
{
    int e = pc->end;
    while (e >= pc->a && !jam_cell(p, pc, e, threshold))
        e--;
    if (e < pc->a)
        return false;
    int i = e;
    while (i > pc->a && jam_cell(p, pc, i - 1, threshold))
        i--;
    *tail = i;
    *last = e;
    *head = e < pc->end ? e + 1 : e;
    return true;
}

/* What the jam's core says of rho_c. */
struct core_stats {
    double mean;          /* mean of the core cells, measured or not, veh/km */
    double max_measured;  /* densest measured core cell; -1 if none measured */
    double mean_measured; /* mean of the measured core cells; -1 if none    */
};

/*
 * The jam's core: its cells but the tail cell, where the shock is smeared
 * (the whole jam when it is one cell).  The downstream-most dense cell is
 * in: a partly filled head cell is below rho_c, and rho_c is a maximum.
 */
static struct core_stats core_density(const struct piece *pc, int tail, int last)
{
    int lo = tail < last ? tail + 1 : tail, hi = last;
    struct core_stats c = {0.0, -1.0, -1.0};
    double sum = 0.0, sum_m = 0.0;
    int n_m = 0;
    for (int i = lo; i <= hi; i++) {
        double rho = pc->rho_hat[i];
        sum += rho;
        if (pc->measured[i]) {
            sum_m += rho;
            c.max_measured = max_of(c.max_measured, rho);
            n_m++;
        }
    }
    c.mean = sum / (hi - lo + 1);
    if (n_m > 0)
        c.mean_measured = sum_m / n_m;
    return c;
}

enum piece_kind { PIECE_NO_WAVE, PIECE_NEW_WAVE, PIECE_CONTINUES };

/*
 * The wave in a piece, if any: the old wave old_w continued when its jam
 * is still there with its head within a cell of the prediction, else a new
 * wave when the piece is not an actuator's queue and its jam reaches
 * wave_detect_rho.  Fills *w (all but id and z) and *head.
 */
static enum piece_kind wave_in_piece(const struct params *p, const struct piece *pc,
                                     const struct tracked_wave *old_w, bool queue,
                                     struct tracked_wave *w, int *head)
{
    const double *rho_hat = pc->rho_hat;
    int tail = -1, last = -1; /* set by find_jam wherever they are read */
    double rho_c_prior;
    bool continued = false;
    if (old_w) {
        int h = floor_to_int(old_w->z_km / p->cell_km);
        continued = find_jam(p, pc, waves_jam_threshold(p, old_w->rho_c), &tail, &last, head) &&
                    *head >= h - 1 && *head <= h + 1;
    }
    if (continued) {
        rho_c_prior = old_w->rho_c;
    } else {
        double peak = 0.0;
        for (int i = pc->a; i <= pc->end; i++)
            peak = max_of(peak, rho_hat[i]);
        if (queue || peak < p->wave_detect_rho)
            return PIECE_NO_WAVE; /* an actuator's queue, or congestion with no jam */
        if (!find_jam(p, pc, waves_jam_threshold(p, peak), &tail, &last, head))
            return PIECE_NO_WAVE;
        rho_c_prior = -1.0;
    }
    struct core_stats c = core_density(pc, tail, last);
    if (continued) {
        /* the wave's cells drain from upstream but never overfill: its rho_c is the
           densest it has shown; with no core cell measured it keeps its own */
        w->rho_c = max_of(rho_c_prior, c.max_measured);
    } else {
        double typical = c.mean_measured >= 0.0 ? c.mean_measured : c.mean;
        if (typical < p->wave_detect_rho)
            return PIECE_NO_WAVE; /* too thin to be a jam: a queue with a dense spot */
        w->rho_c = c.max_measured >= 0.0 ? c.max_measured : c.mean;
    }
    w->rho_c = min_of(w->rho_c, p->p_jam);
    w->rho_d = params_rho_discharge(p, w->rho_c);
    w->lambda_kmh = params_lambda_d(p);
    w->tail_cell = tail;
    return continued ? PIECE_CONTINUES : PIECE_NEW_WAVE;
}

void tracker_update(struct tracker *tr, const struct params *p, const double *rho_hat,
                    const bool *measured, const double *speed, const int *bottleneck_cell,
                    int n_bottlenecks)
{
    const int n = p->n_cells;
    const double sigma = p->sigma;
    struct tracked_wave found[TRACKER_MAX];
    bool taken[TRACKER_MAX] = {false};
    int n_found = 0;
    for (int b = n - 1; b >= 0 && n_found < TRACKER_MAX; b--) {
        while (b >= 0 && rho_hat[b] <= sigma) /* free flow: most of the road */
            b--;
        if (b < 0)
            break;
        /* a piece of congestion: cells above sigma, cut at an actuator */
        struct piece pc = {b, b, rho_hat, measured, speed};
        while (pc.a > 0 && rho_hat[pc.a - 1] > sigma &&
               !is_bottleneck_cell(pc.a, bottleneck_cell, n_bottlenecks))
            pc.a--;
        b = pc.a; /* the scan continues below this piece, or below its jam */
        int old = match_old(tr, p, taken, pc.a, pc.end);
        struct tracked_wave w = {0};
        int head;
        enum piece_kind kind =
            wave_in_piece(p, &pc, old >= 0 ? &tr->w[old] : NULL,
                          ends_at_bottleneck(pc.end, bottleneck_cell, n_bottlenecks), &w, &head);
        if (kind == PIECE_NO_WAVE)
            continue;
        b = w.tail_cell; /* what lies behind the jam may be another wave */
        double z_data = head_in_cell(p, head, rho_hat[head], w.rho_c, w.rho_d);
        w.head_measured = measured[head] && (head + 1 >= n || measured[head + 1]);
        if (kind == PIECE_CONTINUES) {
            taken[old] = true;
            w.id = tr->w[old].id;
            w.z_km = w.head_measured ? z_data : max_of(tr->w[old].z_km, z_data);
        } else {
            w.id = tr->next_id++;
            w.z_km = z_data;
        }
        w.head_cell = floor_to_int(w.z_km / p->cell_km);
        found[n_found++] = w;
    }
    /* only the n_found entries written above are copied */
    /* cppcheck-suppress uninitvar */
    memcpy(tr->w, found, (size_t)n_found * sizeof found[0]);
    tr->n = n_found;
}

void tracker_predict(struct tracker *tr, const struct params *p)
{
    for (int k = 0; k < tr->n; k++) {
        tr->w[k].z_km += tr->w[k].lambda_kmh * p->step_s / 3600.0;
        tr->w[k].head_cell = floor_to_int(tr->w[k].z_km / p->cell_km);
    }
}
