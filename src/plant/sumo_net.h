/*
 * sumo_net.h - the SUMO network of a scenario: cavsim's freeway built for
 * the scenario's road length.
 *
 * The network has four edges, two lanes each, 100 km/h (docs/SUMO.md):
 *     entry  -500 .. 0 m        run-in stretch (calibration only)
 *     main   0 .. L             the observed segment, L = road_km
 *     gate   L .. L + 100 m     where waves start
 *     exit   L + 100 .. L + 2000 m
 * sumo_net/freeway.{nod,edg}.xml are this network for L = 5 km, built by
 * make into build/sumo/freeway.net.xml.  Any other L is built on first use
 * by sumo_net_for_road() with netconvert and cached beside that network as
 * freeway_<L>m.net.xml (written under a temporary name and renamed, so
 * parallel workers never read half a file).
 *
 * A run whose controller shows speed-limit signs (controller vsl,
 * plant_needs.signs) gets a variant: `main` split into one edge per sign,
 * main0 .. main<n-1>, edge k from k s to min((k + 1) s, L) (s the sign
 * spacing, n = ceil(L / s)), built without internal lanes (a vehicle is
 * always on an edge, so the plant's reading of the segment misses none at
 * the sign boundaries) and cached as freeway_<L>m_signs<s>m.net.xml beside
 * the default network.  Every other run keeps the network above.
 */
#ifndef CAVSIM_SUMO_NET_H
#define CAVSIM_SUMO_NET_H

#include <stddef.h>

#include "util/diag.h"

/* Geometry around the segment, m (the same as sumo_net/freeway.nod.xml). */
#define SUMO_NET_ENTRY_M 500.0    /* entry stretch upstream of x = 0     */
#define SUMO_NET_GATE_M 100.0     /* gate edge after x = L              */
#define SUMO_NET_EXIT_M 1900.0    /* exit edge after the gate           */
#define SUMO_NET_SIGN_EDGE "main" /* sign k's edge is "main<k>"     */

/*
 * Build the network for a segment of road_m metres at net_path: writes the
 * node and edge files beside it, runs netconvert (SUMO_HOME defaults to
 * /usr/share/sumo), removes them.  CAV_OK; CAV_EIO (a file cannot be
 * written, named); CAV_EPLANT (netconvert failed: its last message).
 */
int sumo_net_build(double road_m, const char *net_path, struct diag *d);

/*
 * The files a network is built from, beside it and named after it and this
 * process (parallel workers never meet): node, edge and connection files,
 * and the temporary output renamed to the network when it is whole.
 */
#define SUMO_NET_PATH_MAX 1024
struct sumo_net_files {
    char nod[SUMO_NET_PATH_MAX + 32], edg[SUMO_NET_PATH_MAX + 32], con[SUMO_NET_PATH_MAX + 32];
    char tmp[SUMO_NET_PATH_MAX + 32];
};
/* The names for net_path; CAV_OK, or CAV_EINVAL if it is too long. */
int sumo_net_files_name(struct sumo_net_files *f, const char *net_path, struct diag *d);
/* After a build that returned rc: the output renamed to net_path if rc is
 * CAV_OK, every other file removed; rc, or CAV_EIO if the rename failed. */
int sumo_net_files_finish(const struct sumo_net_files *f, int rc, const char *net_path,
                          struct diag *d);

/*
 * Run netconvert on the node and edge files into out, with up to four more
 * arguments extra (NULL-terminated; NULL: none); its output goes to an
 * unnamed log.  CAV_OK; CAV_EPLANT (netconvert failed: its last message);
 * CAV_EIO, CAV_ENOMEM.
 */
int sumo_net_netconvert(const char *nod, const char *edg, const char *const *extra, const char *out,
                        struct diag *d);

/*
 * The network to use for a road of road_km: default_net itself when
 * road_km is 5 (make builds it), else <dir of default_net>/freeway_<m>m.net.xml,
 * built by sumo_net_build() if it is not there yet.  The path goes into
 * out (size bytes).  Errors as sumo_net_build, CAV_EINVAL if the path does
 * not fit.
 */
int sumo_net_for_road(const char *default_net, double road_km, char *out, size_t size,
                      struct diag *d);

/* Signs (edges) of a road of road_km with a sign every sign_km: as
 * params_n_signs, ceil, at least 1. */
int sumo_net_n_signs(double road_km, double sign_km);

/* The id of sign k's edge, "main<k>", into out (size bytes). */
void sumo_net_sign_edge(int k, char *out, size_t size);

/* Build the network with one edge per sign (see above) at net_path; errors
 * as sumo_net_build, CAV_ENOMEM. */
int sumo_net_build_signs(double road_km, double sign_km, const char *net_path, struct diag *d);

/*
 * The network with signs for (road_km, sign_km): <dir of default_net>/
 * freeway_<L>m_signs<s>m.net.xml (metres), built by sumo_net_build_signs()
 * if it is not there yet.  Errors as sumo_net_for_road.
 */
int sumo_net_for_signs(const char *default_net, double road_km, double sign_km, char *out,
                       size_t size, struct diag *d);

#endif
