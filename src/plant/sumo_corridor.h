/*
 * sumo_corridor.h - the SUMO network of a corridor (docs/CORRIDOR.md,
 * "On SUMO"): the main line cut into pieces, one edge each, at every
 * section start, on-ramp and off-ramp, with the section's lanes; an
 * on-ramp is a one-lane edge whose lane continues as an acceleration lane
 * (the rightmost lane of the piece after the merge, SUMO_CORRIDOR_ACC_M
 * long, or up to the next cut) that ends; an off-ramp is a one-lane edge
 * leaving the rightmost lane; a lane drop ends the leftmost lanes, a lane
 * addition opens lanes on the left (so the right lane, where actuators
 * drive and ramps join, always goes on).  All connections are written
 * explicitly (a .con.xml), none is guessed by netconvert, and the network
 * has no internal lanes (--no-internal-links): a vehicle is always on a
 * main-line edge or off it, never out of sight in a junction.  Each
 * main-line edge has its length given, so positions on it are exact x - x0.
 *
 * Edges: m0 .. m<K-1> the main line over [0, L), gate and exit as on the
 * paper's freeway (lanes of the last section), on<r> the on-ramps
 * (SUMO_CORRIDOR_RAMP_M long), off<j> the off-ramps.  The network is
 * cached beside the default one as corridor_<hash>.net.xml, the hash
 * (FNV-1a, 64 bits) of the geometry keys (road_km, cell_km, lanes_ref,
 * section_km, section_lanes, onramp_km, offramp_km) and a layout version:
 * the paper's road never gets here, its freeway network is untouched.
 */
#ifndef CAVSIM_SUMO_CORRIDOR_H
#define CAVSIM_SUMO_CORRIDOR_H

#include <stddef.h>

#include "core/corridor.h"
#include "core/params.h"
#include "util/diag.h"

#define SUMO_CORRIDOR_ACC_M 200.0  /* acceleration lane after a merge, m (at most) */
#define SUMO_CORRIDOR_RAMP_M 300.0 /* length of a ramp edge, m                     */
#define SUMO_CORRIDOR_MAX_PIECES (4 * PARAMS_MAX_PASS + 4)

struct sumo_corridor_piece {
    char id[16];
    double x0_m, x1_m; /* [x0, x1) of the main line                */
    int lanes;         /* SUMO lanes, with the acceleration lane    */
    int acc;           /* 1: lane 0 is an acceleration lane (ends)  */
    int on_ramp;       /* the on-ramp joining at x0, -1: none        */
    int off_ramp;      /* the off-ramp leaving at x1, -1: none       */
};

struct sumo_corridor_layout {
    int n; /* pieces */
    struct sumo_corridor_piece piece[SUMO_CORRIDOR_MAX_PIECES];
    int n_on, n_off;
    int on_piece[CORRIDOR_MAX_RAMPS];  /* the piece an on-ramp joins (its first)  */
    int off_piece[CORRIDOR_MAX_RAMPS]; /* the piece an off-ramp leaves (its last) */
    int last_lanes;                    /* lanes of gate and exit                  */
    double road_m;                     /* L, m                                    */
};

/* The layout of a checked corridor p (p->n_cells set). */
void sumo_corridor_layout(const struct params *p, struct sumo_corridor_layout *lay);

/* The piece holding x (m) of the main line (the last one for x >= L). */
int sumo_corridor_piece_of(const struct sumo_corridor_layout *lay, double x_m);

/* The cache name's hash of p's geometry keys. */
unsigned long long sumo_corridor_hash(const struct params *p);

/*
 * Build the corridor network of p at net_path (node, edge and connection
 * files beside it, netconvert, files removed; written under a temporary
 * name and renamed).  Errors as sumo_net_build.
 */
int sumo_corridor_build(const struct params *p, const char *net_path, struct diag *d);

/*
 * The network of corridor p: <dir of default_net>/corridor_<hash>.net.xml,
 * built if it is not there yet; the path into out (size bytes).
 */
int sumo_corridor_net_for(const char *default_net, const struct params *p, char *out, size_t size,
                          struct diag *d);

/* ---- a run on the corridor: routes, on-ramp arrivals, off-ramp choice ---- */

/*
 * The on-ramp vehicles of a run and the off-ramp counters.  On-ramp r's
 * vehicle number k (from 0) arrives when the integral of its demand
 * (corridor_onramp_demand over the run) reaches k + 1: the deterministic
 * arrivals of the CTM's fluid demand, never ahead of it.  Off-ramp j takes
 * the vehicles that reach its choice in turn with floor((n + 1) beta) >
 * floor(n beta), n counting the candidates so far: beta of them exactly,
 * up to one vehicle, in the order they are handed to SUMO.
 */
#define SUMO_CORRIDOR_METER_MAX (SUMO_CORRIDOR_MAX_PIECES + CORRIDOR_MAX_RAMPS)
struct sumo_corridor_run {
    struct sumo_corridor_layout lay;
    /* the edges whose fuel and CO2 a run reports, for the shim's
     * meter_edges: the main-line pieces and the on-ramps (m0, m1, ..., on0),
     * where the TTS counts its vehicles (off-ramps and gate/exit are off
     * the road) */
    int n_meter;
    char meter[SUMO_CORRIDOR_METER_MAX][16];
    int n_ramp;     /* on-ramp vehicles of the run                      */
    double *ramp_t; /* [n_ramp] arrival, plant time s, increasing       */
    int *ramp_of;   /* [n_ramp] the on-ramp of each                     */
    int *ramp_off;  /* [n_ramp] its off-ramp, -1: none (the main line)   */
    long off_seen[CORRIDOR_MAX_RAMPS];
};

/* The metered edges of lay into ids (SUMO_CORRIDOR_METER_MAX); how many. */
int sumo_corridor_meter_list(const struct sumo_corridor_layout *lay,
                             char ids[SUMO_CORRIDOR_METER_MAX][16]);

/* Fill run for a checked corridor p; CAV_OK or CAV_ENOMEM. */
int sumo_corridor_run_init(struct sumo_corridor_run *run, const struct params *p);
void sumo_corridor_run_free(struct sumo_corridor_run *run);

/* The off-ramp a vehicle entering the main line at piece `from` takes
 * (the choice rule above), -1: none. */
int sumo_corridor_choose_off(struct sumo_corridor_run *run, const struct params *p, int from);

/*
 * A route: from piece `from` (on-ramp `on` first, when on >= 0) to the
 * off-ramp `off`, or to gate and exit when off < 0.  Its id into id
 * (r_main for the whole main line, c_p<k> from piece k, c_off<j>,
 * c_on<r>, c_on<r>_off<j>) and its edges into edges (pointers into lay or
 * into names); returns the number of edges.
 */
#define SUMO_CORRIDOR_ROUTE_MAX (SUMO_CORRIDOR_MAX_PIECES + 3)
struct sumo_corridor_names {
    char ramp[2][16];
};
int sumo_corridor_route(const struct sumo_corridor_layout *lay, int from, int on, int off, char *id,
                        size_t id_size, const char **edges, struct sumo_corridor_names *names);

#endif
