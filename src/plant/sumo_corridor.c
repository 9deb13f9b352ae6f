/*
 * sumo_corridor.c - the SUMO network of a corridor (see sumo_corridor.h).
 */
#include "plant/sumo_corridor.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plant/sumo_net.h"
#include "util/safefile.h"

#define CUT_TOL_M 0.01
#define SPEED_MS "27.78" /* as every edge of sumo_net/freeway.edg.xml */
#define RAMP_Y_M 60.0    /* ramps' far ends sit this far beside the main line */
#define LAYOUT_VERSION "corridor-net 1"

static int sorted_add(double *cut, int n, double x)
{
    for (int k = 0; k < n; k++)
        if (fabs(cut[k] - x) < CUT_TOL_M)
            return n;
    int k = n;
    while (k > 0 && cut[k - 1] > x) {
        cut[k] = cut[k - 1];
        k--;
    }
    cut[k] = x;
    return n + 1;
}

/* The cuts of the main line, m: 0, section changes, merges, diverges. */
static int base_cuts(const struct corridor *c, double cell_m, double *cut)
{
    int n = sorted_add(cut, 0, 0.0);
    for (int i = 1; i < c->n; i++)
        if (c->lanes[i] != c->lanes[i - 1] || c->merge_at[i] >= 0 || c->diverge_at[i - 1] >= 0)
            n = sorted_add(cut, n, i * cell_m);
    return n;
}

void sumo_corridor_layout(const struct params *p, struct sumo_corridor_layout *lay)
{
    struct corridor c;
    corridor_init(&c, p);
    memset(lay, 0, sizeof *lay);
    double cell_m = p->cell_km * 1000.0, l_m = p->road_km * 1000.0;
    double cut[SUMO_CORRIDOR_MAX_PIECES + 1];
    int n = base_cuts(&c, cell_m, cut);
    int n_base = n;
    for (int r = 0; r < c.n_on; r++) { /* each acceleration lane ends at most at the next cut */
        double x = c.on_cell[r] * cell_m, next = l_m;
        for (int k = 0; k < n_base; k++)
            if (cut[k] > x + CUT_TOL_M && cut[k] < next)
                next = cut[k];
        if (x + SUMO_CORRIDOR_ACC_M < next - CUT_TOL_M)
            n = sorted_add(cut, n, x + SUMO_CORRIDOR_ACC_M);
    }
    lay->n = n;
    lay->road_m = l_m;
    lay->n_on = c.n_on;
    lay->n_off = c.n_off;
    for (int k = 0; k < n; k++) {
        struct sumo_corridor_piece *pc = &lay->piece[k];
        snprintf(pc->id, sizeof pc->id, "m%d", k);
        pc->x0_m = cut[k];
        pc->x1_m = k + 1 < n ? cut[k + 1] : l_m;
        int cell = (int)floor(pc->x0_m / cell_m + 1e-6);
        pc->lanes = (int)lround(c.lanes[cell] * p->lanes_ref);
        pc->on_ramp = pc->off_ramp = -1;
    }
    for (int r = 0; r < c.n_on; r++) {
        int k = sumo_corridor_piece_of(lay, c.on_cell[r] * cell_m + CUT_TOL_M);
        lay->on_piece[r] = k;
        lay->piece[k].on_ramp = r;
        lay->piece[k].acc = 1;
        lay->piece[k].lanes++;
    }
    for (int j = 0; j < c.n_off; j++) {
        int k = sumo_corridor_piece_of(lay, (c.off_cell[j] + 1) * cell_m - CUT_TOL_M);
        lay->off_piece[j] = k;
        lay->piece[k].off_ramp = j;
    }
    const struct sumo_corridor_piece *last = &lay->piece[n - 1];
    lay->last_lanes = last->lanes - last->acc;
}

int sumo_corridor_piece_of(const struct sumo_corridor_layout *lay, double x_m)
{
    int k = 0;
    while (k + 1 < lay->n && x_m >= lay->piece[k + 1].x0_m)
        k++;
    return k;
}

static unsigned long long fnv(unsigned long long h, const char *s)
{
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= 1099511628211ULL;
    }
    return h;
}

static unsigned long long fnv_list(unsigned long long h, const char *key, const double *v, int n)
{
    char buf[64];
    h = fnv(h, key);
    for (int k = 0; k < n; k++) {
        snprintf(buf, sizeof buf, " %.17g", v[k]);
        h = fnv(h, buf);
    }
    return fnv(h, ";");
}

unsigned long long sumo_corridor_hash(const struct params *p)
{
    char buf[128];
    snprintf(buf, sizeof buf, LAYOUT_VERSION " %.17g %.17g %d;", p->road_km, p->cell_km,
             p->lanes_ref);
    unsigned long long h = fnv(14695981039346656037ULL, buf);
    h = fnv_list(h, "section_km", p->section_km, p->n_section_km);
    h = fnv_list(h, "section_lanes", p->section_lanes, p->n_section_lanes);
    h = fnv_list(h, "onramp_km", p->onramp_km, p->n_onramp_km);
    return fnv_list(h, "offramp_km", p->offramp_km, p->n_offramp_km);
}

static void write_nodes(FILE *f, const struct sumo_corridor_layout *lay)
{
    double l_m = lay->road_m;
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<!-- cavsim corridor (src/plant/sumo_corridor.c) -->\n<nodes>\n");
    for (int k = 0; k < lay->n; k++)
        fprintf(f, "    <node id=\"n%d\" x=\"%.2f\" y=\"0.0\"/>\n", k, lay->piece[k].x0_m);
    fprintf(f, "    <node id=\"n%d\" x=\"%.2f\" y=\"0.0\"/>\n", lay->n, l_m);
    fprintf(f, "    <node id=\"n_gate\" x=\"%.2f\" y=\"0.0\"/>\n", l_m + SUMO_NET_GATE_M);
    fprintf(f, "    <node id=\"n_end\" x=\"%.2f\" y=\"0.0\"/>\n",
            l_m + SUMO_NET_GATE_M + SUMO_NET_EXIT_M);
    double run = sqrt(SUMO_CORRIDOR_RAMP_M * SUMO_CORRIDOR_RAMP_M - RAMP_Y_M * RAMP_Y_M);
    for (int r = 0; r < lay->n_on; r++)
        fprintf(f, "    <node id=\"on%d_s\" x=\"%.2f\" y=\"%.2f\"/>\n", r,
                lay->piece[lay->on_piece[r]].x0_m - run, -RAMP_Y_M);
    for (int j = 0; j < lay->n_off; j++)
        fprintf(f, "    <node id=\"off%d_e\" x=\"%.2f\" y=\"%.2f\"/>\n", j,
                lay->piece[lay->off_piece[j]].x1_m + run, -RAMP_Y_M);
    fprintf(f, "</nodes>\n");
}

static void write_edges(FILE *f, const struct sumo_corridor_layout *lay)
{
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<edges>\n");
    for (int k = 0; k < lay->n; k++) {
        const struct sumo_corridor_piece *pc = &lay->piece[k];
        fprintf(f,
                "    <edge id=\"%s\" from=\"n%d\" to=\"n%d\" numLanes=\"%d\" speed=\"" SPEED_MS
                "\" length=\"%.2f\"/>\n",
                pc->id, k, k + 1, pc->lanes, pc->x1_m - pc->x0_m);
    }
    fprintf(f,
            "    <edge id=\"gate\" from=\"n%d\" to=\"n_gate\" numLanes=\"%d\" speed=\"" SPEED_MS
            "\"/>\n    <edge id=\"exit\" from=\"n_gate\" to=\"n_end\" numLanes=\"%d\" "
            "speed=\"" SPEED_MS "\"/>\n",
            lay->n, lay->last_lanes, lay->last_lanes);
    for (int r = 0; r < lay->n_on; r++)
        fprintf(f,
                "    <edge id=\"on%d\" from=\"on%d_s\" to=\"n%d\" numLanes=\"1\" "
                "speed=\"" SPEED_MS "\" length=\"%.2f\"/>\n",
                r, r, lay->on_piece[r], SUMO_CORRIDOR_RAMP_M);
    for (int j = 0; j < lay->n_off; j++)
        fprintf(f,
                "    <edge id=\"off%d\" from=\"n%d\" to=\"off%d_e\" numLanes=\"1\" "
                "speed=\"" SPEED_MS "\" length=\"%.2f\"/>\n",
                j, lay->off_piece[j] + 1, j, SUMO_CORRIDOR_RAMP_M);
    fprintf(f, "</edges>\n");
}

static void con(FILE *f, const char *from, int fl, const char *to, int tl)
{
    fprintf(f, "    <connection from=\"%s\" to=\"%s\" fromLane=\"%d\" toLane=\"%d\"/>\n", from, to,
            fl, tl);
}

/* Through lanes from (bp lanes above offset ap) to (bn above an): a drop
 * ends the leftmost lanes, an addition opens lanes on the left, so the
 * right lane (the actuators' and the ramps') always goes on. */
static void con_through(FILE *f, const char *from, int bp, int ap, const char *to, int bn, int an)
{
    int m = bp < bn ? bp : bn;
    for (int i = 0; i < m; i++)
        con(f, from, i + ap, to, i + an);
    for (int j = bp; j < bn; j++)
        con(f, from, bp - 1 + ap, to, j + an);
}

static void write_connections(FILE *f, const struct sumo_corridor_layout *lay)
{
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<connections>\n");
    for (int k = 0; k < lay->n; k++) {
        const struct sumo_corridor_piece *pc = &lay->piece[k];
        int bp = pc->lanes - pc->acc;
        if (k + 1 < lay->n) {
            const struct sumo_corridor_piece *nx = &lay->piece[k + 1];
            con_through(f, pc->id, bp, pc->acc, nx->id, nx->lanes - nx->acc, nx->acc);
        } else {
            con_through(f, pc->id, bp, pc->acc, "gate", lay->last_lanes, 0);
        }
        if (pc->off_ramp >= 0) {
            char off[16];
            snprintf(off, sizeof off, "off%d", pc->off_ramp);
            con(f, pc->id, 0, off, 0);
        }
        if (pc->on_ramp >= 0) {
            char on[16];
            snprintf(on, sizeof on, "on%d", pc->on_ramp);
            con(f, on, 0, pc->id, 0);
        }
    }
    con_through(f, "gate", lay->last_lanes, 0, "exit", lay->last_lanes, 0);
    fprintf(f, "</connections>\n");
}

static int write_file(const char *path, void (*fill)(FILE *, const struct sumo_corridor_layout *),
                      const struct sumo_corridor_layout *lay, struct diag *d)
{
    FILE *f = safefile_fopen(path, SAFEFILE_TRUNCATE, d);
    if (!f)
        return CAV_EIO;
    fill(f, lay);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return diag_set(d, CAV_EIO, path, 0, NULL, "write failed");
    return CAV_OK;
}

int sumo_corridor_build(const struct params *p, const char *net_path, struct diag *d)
{
    struct sumo_net_files f;
    if (sumo_net_files_name(&f, net_path, d) != CAV_OK)
        return CAV_EINVAL;
    struct sumo_corridor_layout *lay = malloc(sizeof *lay);
    if (!lay)
        return diag_set(d, CAV_ENOMEM, NULL, 0, NULL, "out of memory");
    sumo_corridor_layout(p, lay);
    int rc = write_file(f.nod, write_nodes, lay, d);
    if (rc == CAV_OK)
        rc = write_file(f.edg, write_edges, lay, d);
    if (rc == CAV_OK)
        rc = write_file(f.con, write_connections, lay, d);
    free(lay);
    /* no internal lanes: a vehicle goes from one piece to the next, never
     * out of sight in a junction, and the main line stays L long */
    const char *const extra[] = {"--connection-files", f.con, "--no-internal-links", "true", NULL};
    if (rc == CAV_OK)
        rc = sumo_net_netconvert(f.nod, f.edg, extra, f.tmp, d);
    return sumo_net_files_finish(&f, rc, net_path, d);
}

int sumo_corridor_net_for(const char *default_net, const struct params *p, char *out, size_t size,
                          struct diag *d)
{
    const char *slash = strrchr(default_net, '/');
    int dir = slash ? (int)(slash - default_net + 1) : 0;
    int n = snprintf(out, size, "%.*scorridor_%016llx.net.xml", dir, default_net,
                     sumo_corridor_hash(p));
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EINVAL, default_net, 0, "sumo-net", "path too long");
    int lock = sumo_net_lock(out, d);
    if (lock < 0)
        return CAV_EIO;
    int rc = sumo_net_cached(out, d);
    rc = rc != 0 ? (rc > 0 ? CAV_OK : rc) : sumo_corridor_build(p, out, d);
    sumo_net_unlock(lock);
    return rc;
}

/* ---- a run: on-ramp arrivals, off-ramp choice, routes -------------------- */

/* Arrivals of on-ramp r into t (NULL: count only); the number. */
static int ramp_arrivals(const struct params *p, int r, double *t)
{
    int blocks = p->n_onramp_t_h > 0 ? p->n_onramp_t_h : 1;
    double run_h = p->duration_h, n_cum = 0.0;
    int n = 0;
    for (int b = 0; b < blocks; b++) {
        double a = p->n_onramp_t_h > 0 ? p->onramp_t_h[b] : 0.0;
        double e = b + 1 < blocks ? p->onramp_t_h[b + 1] : run_h;
        if (e > run_h)
            e = run_h;
        double q = p->onramp_vehh[r * blocks + b];
        if (!(e > a) || !(q > 0.0))
            continue;
        double n_end = n_cum + q * (e - a);
        /* vehicle n arrives when the integral reaches n + 1 */
        while ((double)(n + 1) <= n_end + 1e-9) {
            if (t)
                t[n] = 3600.0 * (a + ((double)(n + 1) - n_cum) / q);
            n++;
        }
        n_cum = n_end;
    }
    return n;
}

int sumo_corridor_meter_list(const struct sumo_corridor_layout *lay,
                             char ids[SUMO_CORRIDOR_METER_MAX][16])
{
    int n = 0;
    for (int k = 0; k < lay->n; k++)
        snprintf(ids[n++], sizeof ids[0], "%s", lay->piece[k].id);
    for (int r = 0; r < lay->n_on; r++)
        snprintf(ids[n++], sizeof ids[0], "on%d", r);
    return n;
}

int sumo_corridor_run_init(struct sumo_corridor_run *run, const struct params *p)
{
    memset(run, 0, sizeof *run);
    sumo_corridor_layout(p, &run->lay);
    run->n_meter = sumo_corridor_meter_list(&run->lay, run->meter);
    int total = 0;
    for (int r = 0; r < run->lay.n_on; r++)
        total += ramp_arrivals(p, r, NULL);
    run->ramp_t = malloc(((size_t)total + 1) * sizeof *run->ramp_t);
    run->ramp_of = malloc(((size_t)total + 1) * sizeof *run->ramp_of);
    run->ramp_off = malloc(((size_t)total + 1) * sizeof *run->ramp_off);
    double *t = malloc(((size_t)total + 1) * sizeof *t);
    if (!run->ramp_t || !run->ramp_of || !run->ramp_off || !t) {
        free(t);
        sumo_corridor_run_free(run);
        return CAV_ENOMEM;
    }
    /* merge the ramps' lists by time (earlier ramp first on a tie) */
    int at[CORRIDOR_MAX_RAMPS] = {0}, len[CORRIDOR_MAX_RAMPS] = {0}, base[CORRIDOR_MAX_RAMPS] = {0};
    for (int r = 0, off = 0; r < run->lay.n_on; r++) {
        base[r] = off;
        len[r] = ramp_arrivals(p, r, t + off);
        off += len[r];
    }
    for (int k = 0; k < total; k++) {
        int best = -1;
        for (int r = 0; r < run->lay.n_on; r++)
            if (at[r] < len[r] && (best < 0 || t[base[r] + at[r]] < t[base[best] + at[best]]))
                best = r;
        if (best < 0)
            break; /* not reached: total is the sum of the lengths */
        run->ramp_t[k] = t[base[best] + at[best]++];
        run->ramp_of[k] = best;
    }
    free(t);
    run->n_ramp = total;
    for (int k = 0; k < total; k++)
        run->ramp_off[k] = sumo_corridor_choose_off(run, p, run->lay.on_piece[run->ramp_of[k]]);
    return CAV_OK;
}

void sumo_corridor_run_free(struct sumo_corridor_run *run)
{
    free(run->ramp_t);
    free(run->ramp_of);
    free(run->ramp_off);
    run->ramp_t = NULL;
    run->ramp_of = run->ramp_off = NULL;
}

int sumo_corridor_choose_off(struct sumo_corridor_run *run, const struct params *p, int from)
{
    for (int j = 0; j < run->lay.n_off; j++) {
        if (run->lay.off_piece[j] < from)
            continue;
        double beta = p->offramp_share[j];
        long n = run->off_seen[j]++;
        if (floor((double)(n + 1) * beta + 1e-9) > floor((double)n * beta + 1e-9))
            return j;
    }
    return -1;
}

int sumo_corridor_route(const struct sumo_corridor_layout *lay, int from, int on, int off, char *id,
                        size_t id_size, const char **edges, struct sumo_corridor_names *names)
{
    int n = 0;
    if (on >= 0) {
        from = lay->on_piece[on];
        snprintf(names->ramp[0], sizeof names->ramp[0], "on%d", on);
        edges[n++] = names->ramp[0];
    }
    int last = off >= 0 ? lay->off_piece[off] : lay->n - 1;
    for (int k = from; k <= last; k++)
        edges[n++] = lay->piece[k].id;
    if (off >= 0) {
        snprintf(names->ramp[1], sizeof names->ramp[1], "off%d", off);
        edges[n++] = names->ramp[1];
    } else {
        edges[n++] = "gate";
        edges[n++] = "exit";
    }
    if (on >= 0 && off >= 0)
        snprintf(id, id_size, "c_on%d_off%d", on, off);
    else if (on >= 0)
        snprintf(id, id_size, "c_on%d", on);
    else if (off >= 0)
        snprintf(id, id_size, "c_off%d", off);
    else if (from == 0)
        snprintf(id, id_size, "r_main");
    else
        snprintf(id, id_size, "c_p%d", from);
    return n;
}
