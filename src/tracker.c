/*
 * tracker.c - waves found on the reconstructed density (see tracker.h).
 */
#include "tracker.h"

#include <math.h>
#include <string.h>

void tracker_init(struct tracker *tr)
{
    memset(tr, 0, sizeof *tr);
}

/* Head position inside cell b from its density: the jammed fraction. */
static double head_in_cell(const struct params *p, int b, double rho_b, double rho_c, double rho_d)
{
    double frac = rho_c > rho_d ? (rho_b - rho_d) / (rho_c - rho_d) : 1.0;
    frac = fmin(1.0, fmax(0.0, frac));
    return (b + frac) * p->cell_km;
}

static bool ends_at_bottleneck(int b, const int *cells, int n)
{
    for (int k = 0; k < n; k++)
        if (b == cells[k] || b == cells[k] - 1)
            return true;
    return false;
}

void tracker_update(struct tracker *tr, const struct params *p, const double *rho_hat,
                    const bool *measured, const int *bottleneck_cell, int n_bottlenecks)
{
    const int n = p->n_cells;
    struct tracked_wave found[TRACKER_MAX];
    bool taken[TRACKER_MAX] = {false};
    int n_found = 0;
    for (int b = n - 1; b >= 0 && n_found < TRACKER_MAX; b--) {
        if (rho_hat[b] <= p->sigma)
            continue;
        int a = b;
        while (a > 0 && rho_hat[a - 1] > p->sigma)
            a--;
        int head = b;
        b = a; /* the loop continues below this run */
        if (ends_at_bottleneck(head, bottleneck_cell, n_bottlenecks))
            continue;
        struct tracked_wave w = {0};
        double sum = 0.0;
        int last = head > a ? head - 1 : head;
        for (int i = a; i <= last; i++)
            sum += rho_hat[i];
        w.rho_c = sum / (last - a + 1);
        double peak = 0.0;
        for (int i = a; i <= head; i++)
            peak = fmax(peak, rho_hat[i]);
        if (peak < p->wave_detect_rho)
            continue; /* congestion, but no jam in it */
        w.rho_d = params_rho_discharge(p, w.rho_c);
        w.lambda_kmh = params_lambda_d(p);
        w.tail_cell = a;
        double z_data = head_in_cell(p, head, rho_hat[head], w.rho_c, w.rho_d);
        w.head_measured = measured[head] && (head + 1 >= n || measured[head + 1]);
        /* identity: the old wave whose predicted head is on or next to this run */
        w.id = -1;
        for (int k = 0; k < tr->n; k++) {
            int h = (int)floor(tr->w[k].z_km / p->cell_km);
            if (!taken[k] && h >= a - 1 && h <= head + 1) {
                taken[k] = true;
                w.id = tr->w[k].id;
                w.z_km = w.head_measured ? z_data : fmax(tr->w[k].z_km, z_data);
                break;
            }
        }
        if (w.id < 0) {
            w.id = tr->next_id++;
            w.z_km = z_data;
        }
        w.head_cell = (int)floor(w.z_km / p->cell_km);
        found[n_found++] = w;
    }
    memcpy(tr->w, found, (size_t)n_found * sizeof found[0]);
    tr->n = n_found;
}

void tracker_predict(struct tracker *tr, const struct params *p)
{
    for (int k = 0; k < tr->n; k++) {
        tr->w[k].z_km += tr->w[k].lambda_kmh * p->step_s / 3600.0;
        tr->w[k].head_cell = (int)floor(tr->w[k].z_km / p->cell_km);
    }
}
