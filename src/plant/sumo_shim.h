/*
 * sumo_shim.h - the C face of SUMO: the only C++ in cavsim sits behind it.
 *
 * SUMO offers two C++ client libraries with the same API: libsumo (SUMO
 * runs inside this process) and libtraci (SUMO runs as a separate `sumo`
 * or `sumo-gui` process and is driven over TCP).  sumo_shim.cpp is compiled
 * twice, once against each, and each build exports one table of functions:
 *
 *     sumo_shim_libsumo_ops   in-process, fastest; one simulation per process
 *     sumo_shim_traci_ops     over TCP; can drive sumo-gui; survives SUMO dying
 *
 * Both libraries link into one binary (measured: their shared symbols are
 * the same SUMO data classes compiled from the same sources), so the
 * backend is chosen at run time by picking a table.
 *
 * Every entry point catches every exception (libsumo::TraCIException,
 * std::exception, anything else) and returns a negative SHIM_E* code; the
 * message is kept in the handle and read with ops->last_error().  Nothing
 * here prints.  libsumo allows one open handle per process (SUMO's own
 * rule).  libtraci allows any number: each handle has a connection of its
 * own (a libtraci label), and every call switches to it under one lock of
 * the process, so handles may even be used from several threads (one talks
 * to its SUMO at a time).  A handle belongs to the process that opened it:
 * in a fork's child every call fails and close frees only the child's
 * memory (no close command sent, no SUMO killed, no libsumo closed).
 *
 * Reading the vehicles of an edge (ops->read_edge) is the one call made
 * every T; it uses the cheapest strategy of each backend (docs/SUMO.md):
 * libsumo: Edge::getLastStepVehicleIDs + per-vehicle getters; libtraci: an
 * edge context subscription (vehicle position, speed, lane, road) filtered
 * on the road ID.  ops->set_read_method() forces the other one (benchmark).
 */
#ifndef CAVSIM_SUMO_SHIM_H
#define CAVSIM_SUMO_SHIM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum sumo_shim_error {
    SHIM_OK = 0,
    SHIM_ESUMO = -1,  /* SUMO refused a request (TraCIException)          */
    SHIM_ECONN = -2,  /* SUMO could not start, or died / closed the link  */
    SHIM_ENOMEM = -3, /* allocation failed                                */
    SHIM_EINVAL = -4, /* bad argument, or the handle is unusable          */
    SHIM_EBUSY = -5   /* a handle of this backend is already open         */
};

enum sumo_shim_read_method {
    SHIM_READ_DEFAULT = 0, /* the backend's cheapest (see above)           */
    SHIM_READ_GETTERS = 1, /* vehicle ids of the edge + per-vehicle getters */
    SHIM_READ_CONTEXT = 2  /* edge context subscription, filtered on road  */
};

/* How to get a SUMO.  All strings are copied by open(). */
struct sumo_shim_start {
    const char *binary; /* traci: program to start ("sumo", "sumo-gui", a path); NULL = "sumo" */
    const char *host; /* traci: connect to a running SUMO at host:port instead of starting one; NULL
                         = start */
    int port;         /* traci: port of that SUMO; ignored when starting (a free port is picked) */
    const char *const *args; /* SUMO options, without the program name and without --remote-port */
    int n_args;
};

/* Vehicles on one edge at the current time; arrays owned by the handle and
 * valid until the next read_edge() or close(). */
struct sumo_shim_vehicles {
    int n;
    const char *kind;       /* [n] first character of the vehicle id           */
    const long *num;        /* [n] decimal number that ends the id, -1 if none */
    const double *pos_m;    /* [n] front position along the edge, m            */
    const double *speed_ms; /* [n] speed, m/s                                */
    const int *lane;        /* [n] lane index, 0 = right                       */
};

struct sumo_shim_counts {
    int running;      /* vehicles in the network                          */
    int pending;      /* vehicles whose depart time has come but that are not inserted yet */
    int min_expected; /* running + loaded but not yet inserted (SUMO's getMinExpectedNumber) */
};

/* Every vehicle in the network at the current time (read_all: the ring,
 * where vehicles go round and no edge is "the segment"); arrays owned by
 * the handle, valid until the next read_all() or close(). */
struct sumo_shim_fleet {
    int n;
    const long *num;          /* [n] decimal number that ends the id, -1 if none */
    const double *odometer_m; /* [n] distance driven since insertion (Vehicle::getDistance), m */
    const double *speed_ms;   /* [n] speed, m/s                                     */
    const double *accel_ms2;  /* [n] acceleration of the last step, m/s^2           */
    const double *fuel_mgs;   /* [n] fuel rate of the last step (emission model), mg/s */
    int colliding;            /* vehicles in a collision in the last step           */
    int emergency_stopping;   /* vehicles making an emergency stop in the last step (SUMO) */
};

struct sumo_vtype_info {
    double length_m, min_gap_m, tau_s, accel_ms2, decel_ms2, max_speed_ms, speed_factor;
};

struct sumo_shim; /* opaque */

struct sumo_shim_ops {
    const char *name; /* "libsumo" or "traci" */

    /* Start (or connect to) SUMO and load the simulation given by st->args
     * (with traci+host: connect, then load st->args into that SUMO).  On
     * failure *out is NULL and the message is copied into err. */
    int (*open)(struct sumo_shim **out, const struct sumo_shim_start *st, char *err,
                size_t err_size);
    /* Replace the simulation by a new one with these options (Simulation::load);
     * subscriptions are renewed. */
    int (*load)(struct sumo_shim *h, const char *const *args, int n_args);
    /* Close SUMO (traci: the process it started exits and is reaped).  NULL ok. */
    void (*close)(struct sumo_shim *h);
    const char *(*last_error)(const struct sumo_shim *h);
    /* Process id of the SUMO the traci backend started, else 0. */
    long (*server_pid)(const struct sumo_shim *h);

    /* Advance to time t_s (s, a multiple of the step length; <= now: one step). */
    int (*step)(struct sumo_shim *h, double t_s);
    int (*time)(struct sumo_shim *h, double *t_s);

    int (*add_route)(struct sumo_shim *h, const char *route_id, const char *const *edges,
                     int n_edges);
    /* Vehicle::add; depart/lane/pos/speed in SUMO's string syntax ("now",
     * "12.5", "best", "base", "max"...). */
    int (*add_vehicle)(struct sumo_shim *h, const char *id, const char *route_id,
                       const char *type_id, const char *depart, const char *depart_lane,
                       const char *depart_pos, const char *depart_speed);
    int (*set_speed)(struct sumo_shim *h, const char *id, double speed_ms); /* -1 releases */
    int (*set_speed_mode)(struct sumo_shim *h, const char *id, int mode);
    int (*set_lane_change_mode)(struct sumo_shim *h, const char *id, int mode);
    int (*set_color)(struct sumo_shim *h, const char *id, int r, int g, int b, int a);
    int (*set_type)(struct sumo_shim *h, const char *id, const char *type_id);
    /* Vehicle::changeLane: move to lane (0 = right) and stay there for duration_s */
    int (*change_lane)(struct sumo_shim *h, const char *id, int lane, double duration_s);
    int (*set_edge_max_speed)(struct sumo_shim *h, const char *edge, double speed_ms);

    int (*read_edge)(struct sumo_shim *h, const char *edge, struct sumo_shim_vehicles *out);
    int (*set_read_method)(struct sumo_shim *h, enum sumo_shim_read_method m);
    int (*counts)(struct sumo_shim *h, struct sumo_shim_counts *c);
    int (*edge_vehicle_count)(struct sumo_shim *h, const char *edge, int *n);
    int (*vtype_info)(struct sumo_shim *h, const char *type_id, struct sumo_vtype_info *info);
    int (*lane_length)(struct sumo_shim *h, const char *lane_id, double *length_m);

    /* Meter n_edges edges (the paper's road "main", its sign edges, a
     * corridor's pieces and on-ramps: the rates summed over them; two
     * questions per edge and step under traci): from now on every step() adds the fuel
     * and CO2 rates of the vehicles on the edges at the step it reaches (SUMO's emission
     * model, the class of their vehicle type; mg/s), times the time it
     * advanced, to two totals, read with emissions() (mg) and reset here
     * and by load().  Sampled once per call, not every SUMO step: SUMO's
     * per-step getters double libsumo's run time, and sampling every T
     * moves the total by 0.1 % (docs/SUMO.md). */
    int (*meter_edges)(struct sumo_shim *h, const char *const *edges, int n_edges);
    int (*emissions)(struct sumo_shim *h, double *fuel_mg, double *co2_mg);
    /* sumo-gui (traci only): *yes = 1 if the SUMO at the other end shows a
     * view (0 for the command-line sumo and for libsumo); a screenshot of
     * the view, written by SUMO at the end of the next step (PNG, by the
     * name's suffix; width/height -1: the window's); the view's boundary
     * in network coordinates, m. */
    int (*gui_is_running)(struct sumo_shim *h, int *yes);
    int (*gui_screenshot)(struct sumo_shim *h, const char *filename, int width, int height);
    int (*gui_set_boundary)(struct sumo_shim *h, double xmin, double ymin, double xmax,
                            double ymax);

    /* The local view of vehicle id (Vehicle::getLeader(id, dist_m)): *gap_m
     * the bumper-to-bumper distance to its leader (SUMO's gap plus the
     * follower's own minGap, which getLeader subtracts), *leader_v_ms the
     * leader's speed; INFINITY and NaN when no leader is within dist_m.
     * libsumo: ~1 us; traci: three round trips (docs/SUMO.md). */
    int (*leader)(struct sumo_shim *h, const char *id, double dist_m, double *gap_m,
                  double *leader_v_ms);
    /* Every vehicle in the network, with the last step's collisions. */
    int (*read_all)(struct sumo_shim *h, struct sumo_shim_fleet *out);
};

extern const struct sumo_shim_ops sumo_shim_libsumo_ops;
extern const struct sumo_shim_ops sumo_shim_traci_ops;

#ifdef __cplusplus
}
#endif

#endif
