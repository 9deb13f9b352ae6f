/*
 * sensing.h - the sensing stage of the experiment loop when messages are
 * not exact, or the estimator is not the paper's: which CAVs report (the
 * trigger, optionally robust), what reaches the estimator (the channel:
 * noise, loss, latency), the fusion of what arrives into the paper's
 * observer or the EnKF, and the commands on their way back.
 *
 * experiment.c calls it through three hooks and takes its own, unchanged
 * path when sensing_open() gives NULL (every channel key 0, the paper's
 * trigger and observer): today's results stay bit-identical.
 *
 * Per step, owned by the caller, with o the paper's observer struct (its
 * est.rho, measured and speed are what tracker and controller read):
 *     sensing_step(sn, c, p, view, o, sensing)      instead of the exact sensing
 *     ... tracker, controller ...
 *     sensing_command(sn, &cmd)                      the command the plant gets
 *     observer_predict(o, ...); sensing_predict(sn, o, ...)
 */
#ifndef CAVSIM_SENSING_H
#define CAVSIM_SENSING_H

#include <stdbool.h>

#include "estimation/channel.h"
#include "util/diag.h"
#include "core/draw.h"
#include "estimation/observer.h"
#include "estimation/observer_enkf.h"
#include "core/params.h"
#include "plant/plant.h"

struct sensing {
    struct channel ch;
    bool has_enkf;
    struct enkf kf;
    bool robust;              /* the robust trigger (trigger_margin, trigger_steps) */
    int *above;               /* [n_cells] its memory                             */
    double *mean_rho;         /* [n_cells] fusing the reports that arrive together */
    double *mean_speed;       /* [n_cells] */
    int *n_rho;               /* [n_cells] */
    int *n_speed;             /* [n_cells] */
    int *touched;             /* [n_cells] cells with a report, in order */
    int *cells;               /* [3] scratch: the cells of one message */
    double *rho_mean;         /* [n_cells] the EnKF's mean */
    struct plant_command cmd; /* the command as the plant gets it */
    double *u_applied;        /* [draw CAVs] its speeds */
};

/* Whether p needs this stage on plant `plant` ("ctm", "sumo"). */
bool sensing_needed(const struct params *p, const char *plant);

/*
 * *out = a new stage for a run of p on draw dr and plant `plant`, or NULL
 * when sensing_needed() is false.  CAV_OK or CAV_ENOMEM (d filled); the
 * caller frees it with sensing_free().
 */
int sensing_open(struct sensing **out, const struct params *p, const struct draw *dr,
                 const char *plant, struct diag *d);
void sensing_free(struct sensing *sn);

/*
 * Steps 2-3 of the loop at view v: fill sensing[k] for v->cavs[k], send
 * the messages, fuse what arrives into o.  Returns the messages sent.
 */
int sensing_step(struct sensing *sn, enum control_case c, const struct params *p,
                 const struct plant_view *v, struct observer *o, bool *sensing);

/* The command the plant acts on: cmd itself when sn is NULL. */
const struct plant_command *sensing_command(struct sensing *sn, const struct params *p,
                                            const struct plant_command *cmd);

/* After observer_predict(o): the EnKF's prediction, its mean into o->est.rho
 * (nothing when sn is NULL or the observer is the paper's). */
void sensing_predict(struct sensing *sn, struct observer *o, const struct params *p,
                     const struct tracker *tr, const struct observer_bottleneck *b,
                     int n_bottlenecks, int step);

#endif
