/*
 * corridor.c - the corridor description: its checks and its per-cell plan
 * (see corridor.h).
 */
#include "core/corridor.h"

#include <math.h>
#include <string.h>

/* Relative tolerance of "on a cell edge", as params.c's whole-number test. */
#define CORRIDOR_EDGE_TOL 1e-9

bool corridor_active(const struct params *p)
{
    return p->n_section_km > 0 || p->n_onramp_km > 0 || p->n_offramp_km > 0;
}

/* The edge index x / L if x lies on a cell edge, else -1. */
static int edge_of(const struct params *p, double x_km)
{
    double e = x_km / p->cell_km, r = round(e);
    if (!isfinite(e) || fabs(e - r) > CORRIDOR_EDGE_TOL * fmax(1.0, fabs(r)))
        return -1;
    return (int)r;
}

/* The cell holding x, as ctm_cell_of (x inside the road). */
static int cell_of(const struct params *p, double x_km)
{
    return (int)floor(x_km / p->cell_km * (1.0 + CORRIDOR_EDGE_TOL));
}

static int check_sections(const struct params *p, int n_cells, struct diag *d)
{
    if (p->n_section_lanes != p->n_section_km)
        return diag_set(d, CAV_EINVAL, NULL, 0, "section_lanes",
                        "section_lanes has %d values for the %d sections of section_km",
                        p->n_section_lanes, p->n_section_km);
    for (int k = 0; k < p->n_section_km; k++) {
        double x = p->section_km[k];
        if (k == 0 && x != 0.0)
            return diag_set(d, CAV_EINVAL, NULL, 0, "section_km",
                            "the first section must start at 0 km (it starts at %g)", x);
        if (k > 0 && !(x > p->section_km[k - 1] && x < p->road_km))
            return diag_set(d, CAV_EINVAL, NULL, 0, "section_km",
                            "section starts must increase within [0, road_km = %g) (section "
                            "%d: %g km)",
                            p->road_km, k + 1, x);
        int e = edge_of(p, x);
        if (e < 0 || e >= n_cells)
            return diag_set(d, CAV_EINVAL, NULL, 0, "section_km",
                            "section %d starts at %g km, not on a cell edge (cell_km = %g)", k + 1,
                            x, p->cell_km);
        double m = p->section_lanes[k];
        if (!(m >= 1.0 && m == floor(m) && m <= 100.0))
            return diag_set(d, CAV_EINVAL, NULL, 0, "section_lanes",
                            "section %d has %g lanes; lanes are whole, 1 to 100", k + 1, m);
        if (k == 0 && m != p->lanes_ref)
            return diag_set(d, CAV_EINVAL, NULL, 0, "section_lanes",
                            "the first section has %g lanes but lanes_ref = %d: sigma, p_jam "
                            "and q0 are the first section's, so the two must be equal",
                            m, p->lanes_ref);
    }
    return CAV_OK;
}

/* The demand blocks: first at 0, increasing, within the run; the demand
 * list holds one value per ramp and block. */
static int check_onramp_demand(const struct params *p, struct diag *d)
{
    for (int b = 0; b < p->n_onramp_t_h; b++) {
        double t = p->onramp_t_h[b];
        if ((b == 0 && t != 0.0) || (b > 0 && !(t > p->onramp_t_h[b - 1] && t < p->duration_h)))
            return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_t_h",
                            "demand blocks must start at 0 and increase within [0, duration_h "
                            "= %g) (block %d: %g h)",
                            p->duration_h, b + 1, t);
    }
    int blocks = p->n_onramp_t_h > 0 ? p->n_onramp_t_h : 1;
    int want = p->n_onramp_km * blocks;
    if (p->n_onramp_vehh != want)
        return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_vehh",
                        "onramp_vehh has %d values; %d on-ramps x %d demand blocks need %d",
                        p->n_onramp_vehh, p->n_onramp_km, blocks, want);
    for (int k = 0; k < p->n_onramp_vehh; k++) {
        if (!(isfinite(p->onramp_vehh[k]) && p->onramp_vehh[k] >= 0.0))
            return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_vehh",
                            "on-ramp demand must be >= 0 veh/h (value %d: %g)", k + 1,
                            p->onramp_vehh[k]);
        /* at most the capacity of the cell the ramp joins, as q0 is below
         * the road's: beyond it the demand could only queue on the ramp */
        double cap =
            params_capacity(p) * corridor_lanes_factor(p, cell_of(p, p->onramp_km[k / blocks]));
        if (!(p->onramp_vehh[k] <= cap))
            return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_vehh",
                            "on-ramp %d's demand %g veh/h (value %d) exceeds the capacity of the "
                            "road where it joins, V sigma lanes/lanes_ref = %g veh/h",
                            k / blocks + 1, p->onramp_vehh[k], k + 1, cap);
    }
    return CAV_OK;
}

static int check_onramps(const struct params *p, struct diag *d)
{
    for (int r = 0; r < p->n_onramp_km; r++) {
        double x = p->onramp_km[r];
        if (!(x >= p->cell_km && x < p->road_km))
            return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_km",
                            "on-ramp %d at %g km is outside the road: an on-ramp joins a cell "
                            "after the first, [%g, %g) km",
                            r + 1, x, p->cell_km, p->road_km);
        if (r > 0 && cell_of(p, x) <= cell_of(p, p->onramp_km[r - 1]))
            return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_km",
                            "on-ramps must increase, one a cell (on-ramp %d at %g km)", r + 1, x);
    }
    return check_onramp_demand(p, d);
}

static int check_offramps(const struct params *p, struct diag *d)
{
    if (p->n_offramp_share != p->n_offramp_km)
        return diag_set(d, CAV_EINVAL, NULL, 0, "offramp_share",
                        "offramp_share has %d values for the %d off-ramps of offramp_km",
                        p->n_offramp_share, p->n_offramp_km);
    for (int r = 0; r < p->n_offramp_km; r++) {
        double x = p->offramp_km[r], beta = p->offramp_share[r];
        /* not the first cell either: on SUMO its vehicles enter at x = 0
         * and cannot change lanes to it within one cell, and a scenario
         * runs on both plants alike */
        if (!(x >= p->cell_km && x < p->road_km - p->cell_km))
            return diag_set(d, CAV_EINVAL, NULL, 0, "offramp_km",
                            "off-ramp %d at %g km is outside the road: an off-ramp leaves a cell "
                            "after the first and before the last, [%g, %g) km",
                            r + 1, x, p->cell_km, p->road_km - p->cell_km);
        if (r > 0 && cell_of(p, x) <= cell_of(p, p->offramp_km[r - 1]))
            return diag_set(d, CAV_EINVAL, NULL, 0, "offramp_km",
                            "off-ramps must increase, one a cell (off-ramp %d at %g km)", r + 1, x);
        if (!(beta >= 0.0 && beta <= 1.0))
            return diag_set(d, CAV_EINVAL, NULL, 0, "offramp_share",
                            "off-ramp %d's share %g is outside [0, 1]", r + 1, beta);
        /* an off-ramp leaving cell j and an on-ramp joining cell j + 1 would
         * share the edge j + 1: one node a edge */
        for (int k = 0; k < p->n_onramp_km; k++)
            if (cell_of(p, p->onramp_km[k]) == cell_of(p, x) + 1)
                return diag_set(d, CAV_EINVAL, NULL, 0, "offramp_km",
                                "off-ramp %d (%g km) and on-ramp %d (%g km) meet at the same "
                                "cell edge (%g km); move one by a cell",
                                r + 1, x, k + 1, p->onramp_km[k], (cell_of(p, x) + 1) * p->cell_km);
    }
    return CAV_OK;
}

int corridor_check(const struct params *p, int n_cells, struct diag *d)
{
    if (p->lanes_ref < 1 || p->lanes_ref > 100)
        return diag_set(d, CAV_EINVAL, NULL, 0, "lanes_ref", "lanes_ref (%d) must be 1 to 100",
                        p->lanes_ref);
    if (!(isfinite(p->onramp_cap_vehh) && p->onramp_cap_vehh > 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "onramp_cap_vehh",
                        "onramp_cap_vehh (%g) must be positive", p->onramp_cap_vehh);
    if (!(p->merge_priority >= 0.0 && p->merge_priority <= 1.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "merge_priority",
                        "merge_priority (%g) must be in [0, 1]", p->merge_priority);
    if (corridor_active(p) && strcmp(p->observer, "paper") != 0)
        return diag_set(d, CAV_EINVAL, NULL, 0, "observer",
                        "observer %s does not model a corridor (its ramps and lanes): use paper",
                        p->observer);
    int rc = check_sections(p, n_cells, d);
    if (rc == CAV_OK)
        rc = check_onramps(p, d);
    if (rc == CAV_OK)
        rc = check_offramps(p, d);
    return rc;
}

double corridor_lanes_factor(const struct params *p, int cell)
{
    double lanes = p->lanes_ref;
    double x = (cell + 0.5) * p->cell_km; /* the cell's middle: sections start on edges */
    for (int k = 0; k < p->n_section_km && p->section_km[k] <= x; k++)
        lanes = p->section_lanes[k];
    return lanes / p->lanes_ref;
}

void corridor_init(struct corridor *c, const struct params *p)
{
    memset(c, 0, sizeof *c);
    c->n = p->n_cells;
    for (int i = 0; i < c->n; i++) {
        c->lanes[i] = corridor_lanes_factor(p, i);
        c->diverge_at[i] = -1;
    }
    for (int i = 0; i <= c->n; i++) {
        c->merge_at[i] = -1;
        c->drop_at[i] = i > 0 && i < c->n && c->lanes[i] < c->lanes[i - 1];
    }
    c->n_on = p->n_onramp_km;
    for (int r = 0; r < c->n_on; r++) {
        c->on_cell[r] = cell_of(p, p->onramp_km[r]);
        c->merge_at[c->on_cell[r]] = r;
    }
    c->n_off = p->n_offramp_km;
    for (int r = 0; r < c->n_off; r++) {
        c->off_cell[r] = cell_of(p, p->offramp_km[r]);
        c->off_share[r] = p->offramp_share[r];
        c->diverge_at[c->off_cell[r]] = r;
    }
}

double corridor_onramp_demand(const struct params *p, int r, double t_h)
{
    int blocks = p->n_onramp_t_h > 0 ? p->n_onramp_t_h : 1;
    int b = 0;
    while (b + 1 < p->n_onramp_t_h && p->onramp_t_h[b + 1] <= t_h)
        b++;
    return p->onramp_vehh[r * blocks + b];
}

/* Mean demand of on-ramp r over the run, veh/h: its blocks weighted by
 * their lengths. */
static double onramp_mean(const struct params *p, int r)
{
    int blocks = p->n_onramp_t_h > 0 ? p->n_onramp_t_h : 1;
    double sum = 0.0;
    for (int b = 0; b < blocks; b++) {
        double t0 = p->n_onramp_t_h > 0 ? p->onramp_t_h[b] : 0.0;
        double t1 = b + 1 < blocks ? p->onramp_t_h[b + 1] : p->duration_h;
        sum += p->onramp_vehh[r * blocks + b] * (t1 - t0);
    }
    return sum / p->duration_h;
}

double corridor_tts_min(const struct params *p)
{
    double paper = params_tts_min(p);
    if (p->n_offramp_km == 0)
        return paper; /* on-ramps only add traffic: the paper's bound holds */
    struct corridor c;
    corridor_init(&c, p);
    double q = p->q0_vehh, veh_km = 0.0; /* flow into cell i, veh/h; sum of q_i L / V */
    for (int i = 0; i < c.n; i++) {
        if (i > 0 && c.diverge_at[i - 1] >= 0)
            q *= 1.0 - c.off_share[c.diverge_at[i - 1]];
        if (c.merge_at[i] >= 0)
            q += onramp_mean(p, c.merge_at[i]);
        veh_km += q / p->v_kmh * p->cell_km;
    }
    return fmin(paper, veh_km * p->duration_h);
}
