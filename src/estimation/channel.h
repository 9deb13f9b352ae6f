/*
 * channel.h - the sensing channel between the plant and the estimator:
 * what a sensing CAV's message carries when it arrives, if it arrives, and
 * when; and the same for the speed commands sent to actuators
 * (docs/MODEL.md section 10).
 *
 * A message is one sender's report at one step: the density (and mean
 * speed) of the cells it measures.  On the way:
 *   - counting noise (optional): rho~ = Poisson(rho L) / L, the vehicle
 *     count of a cell, as SUMO's binning gives it;
 *   - log-normal noise: rho~ *= exp(s xi - s^2 / 2), xi ~ N(0, 1), mean 1;
 *   - additive noise: rho~ += a eta, eta ~ N(0, 1); then clipped to [0, P];
 *   - loss: each sender has a two-state Gilbert-Elliott link, good or bad,
 *     stepped once per step (good -> bad with ge_p_gb, bad -> good with
 *     ge_p_bg); a message is lost with p_loss in the good state and
 *     ge_loss_bad in the bad one.  ge_p_gb = 0: independent loss p_loss;
 *   - latency: a message sent at step t arrives at step t + k.
 * The reported speed is delayed and lost with its message, never noised.
 * Commands to actuators take the same link parameters (their own link
 * state per CAV): a lost command leaves the actuator at the last speed it
 * received, a late one acts k steps after it was sent.
 *
 * Every draw comes from the channel's own generators (GSL MT19937, seeded
 * from the run's draw seed with draw_stream_seed), so the traffic is the
 * same with and without the channel, and noise, loss and command loss do
 * not shift one another.
 *
 * Per step, owned by the caller (src/estimation/sensing.c):
 *     channel_begin_step(ch, step)            links move, a slot is freed
 *     channel_send(ch, sender, cells, ...)    per message sent at this step
 *     channel_receive(ch, &reports)           the reports due now
 *     channel_command(ch, ...)                the speeds the actuators act on
 */
#ifndef CAVSIM_CHANNEL_H
#define CAVSIM_CHANNEL_H

#include <gsl/gsl_rng.h>
#include <stdbool.h>
#include <stdint.h>

#include "core/params.h"

/* A cell's report as it arrives. */
struct channel_report {
    int cell;         /* where it was measured                      */
    int sent_step;    /* when it was measured                       */
    double rho;       /* reported density, veh/km (noise included)   */
    double speed_kmh; /* reported mean speed, km/h (NaN: none)       */
};

struct channel {
    /* what it does, from params */
    double noise, noise_abs, p_jam, cell_km;
    bool count_noise;
    double p_loss, p_gb, p_bg, loss_bad;
    int k;              /* latency, steps */
    bool commands;      /* commands go through the channel */
    int n_senders;      /* uplinks: [0, n_cavs) the CAVs, then one per cell */
    int n_cavs;         /* downlinks: one per CAV of the draw */
    gsl_rng *noise_rng; /* measurement noise            */
    gsl_rng *loss_rng;  /* uplink states and losses     */
    gsl_rng *cmd_rng;   /* downlink states and losses   */
    bool *bad;          /* [n_senders] uplink in the bad state */
    bool *cmd_bad;      /* [n_cavs] downlink in the bad state  */
    /* reports in flight: k + 1 slots of cap reports, slot = step mod (k + 1) */
    int cap;
    struct channel_report *ring; /* [(k + 1) * cap] */
    int *ring_n;                 /* [k + 1] reports in each slot */
    int *ring_read;              /* [k + 1] of which already received */
    int step;
    /* commands in flight: [(k + 1) * n_cavs] speed sent to each CAV, NaN: none */
    double *cmd_ring;
    double *applied; /* [n_cavs] the last speed each CAV received (V at first) */
    /* counters, for tests and reports */
    long sent, lost;         /* report messages */
    long cmd_sent, cmd_lost; /* command messages */
};

/*
 * Whether the channel of p changes anything on plant `plant` ("ctm",
 * "sumo"; counting noise is the CTM's only): false when every key is 0.
 */
bool channel_active(const struct params *p, const char *plant);

/*
 * Set up the channel of p for a draw of n_cavs CAVs on p->n_cells cells,
 * with the generators of the draw seed `seed`; count_noise as the caller
 * decides for the plant.  CAV_OK or CAV_ENOMEM; release with
 * channel_release() (also after a failed init).
 */
int channel_init(struct channel *ch, const struct params *p, int n_cavs, bool count_noise,
                 uint64_t seed);
void channel_release(struct channel *ch);

/* Start step `step` (0, 1, ...): every link moves one step of its chain. */
void channel_begin_step(struct channel *ch, int step);

/*
 * Send the message of `sender` ([0, n_senders)) at this step: the cells
 * cells[0..n) of the true densities rho and speeds speed_kmh (NULL: none).
 * Returns true if it will arrive (at this step + k), false if lost.
 */
bool channel_send(struct channel *ch, int sender, const int *cells, int n, const double *rho,
                  const double *speed_kmh);

/*
 * The reports that arrive at this step and were not received yet, in the
 * order sent: *out points into the channel, valid until the next
 * channel_begin_step().  Returns their number.
 */
int channel_receive(struct channel *ch, const struct channel_report **out);

/*
 * The speed commands of this step: u_sent[j] for the CAV id[j] (j < n) as
 * the controller sent them (>= v_kmh: not controlled).  u_applied[j] gets
 * the speed that CAV acts on: the last command it received.  A command is
 * a message when it slows a CAV or releases one that is slowed.
 */
void channel_command(struct channel *ch, int n, const int *id, const double *u_sent,
                     double *u_applied, double v_kmh);

#endif
