/*
 * channel.c - noise, loss and latency of messages (see channel.h).
 */
#include "estimation/channel.h"

#include <gsl/gsl_randist.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/draw.h"
#include "plant/plant_registry.h"

/* The channel's generator streams (draw.h: 16 and up). */
enum { STREAM_NOISE = 16, STREAM_LOSS = 17, STREAM_COMMAND = 18 };

bool channel_active(const struct params *p, const char *plant)
{
    const struct plant_kind *k = plant_find(plant);
    bool counts = p->count_noise && k && !k->caps.counts; /* not where they are counts already */
    return p->noise > 0.0 || p->noise_abs_vehkm > 0.0 || counts || p->p_loss > 0.0 ||
           p->ge_p_gb > 0.0 || p->latency_steps > 0;
}

static gsl_rng *stream_new(uint64_t seed, int stream)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r)
        gsl_rng_set(r, (unsigned long)draw_stream_seed(seed, stream));
    return r;
}

int channel_init(struct channel *ch, const struct params *p, int n_cavs, bool count_noise,
                 uint64_t seed)
{
    memset(ch, 0, sizeof *ch);
    ch->noise = p->noise;
    ch->noise_abs = p->noise_abs_vehkm;
    ch->p_jam = p->p_jam;
    ch->cell_km = p->cell_km;
    ch->count_noise = count_noise;
    ch->p_loss = p->p_loss;
    ch->p_gb = p->ge_p_gb;
    ch->p_bg = p->ge_p_bg;
    ch->loss_bad = p->ge_loss_bad;
    ch->k = p->latency_steps;
    ch->commands = !p->commands_exact;
    ch->n_cavs = n_cavs;
    ch->n_senders = n_cavs + p->n_cells;
    ch->cap = 3 * ch->n_senders;
    size_t slots = (size_t)ch->k + 1, m = (size_t)(n_cavs > 0 ? n_cavs : 1);
    ch->noise_rng = stream_new(seed, STREAM_NOISE);
    ch->loss_rng = stream_new(seed, STREAM_LOSS);
    ch->cmd_rng = stream_new(seed, STREAM_COMMAND);
    ch->bad = calloc((size_t)ch->n_senders, sizeof *ch->bad);
    ch->cmd_bad = calloc(m, sizeof *ch->cmd_bad);
    ch->ring = malloc(slots * (size_t)ch->cap * sizeof *ch->ring);
    ch->ring_n = calloc(slots, sizeof *ch->ring_n);
    ch->ring_read = calloc(slots, sizeof *ch->ring_read);
    ch->cmd_ring = malloc(slots * m * sizeof *ch->cmd_ring);
    ch->applied = malloc(m * sizeof *ch->applied);
    if (!ch->noise_rng || !ch->loss_rng || !ch->cmd_rng || !ch->bad || !ch->cmd_bad || !ch->ring ||
        !ch->ring_n || !ch->ring_read || !ch->cmd_ring || !ch->applied)
        return CAV_ENOMEM;
    for (size_t i = 0; i < slots * m; i++)
        ch->cmd_ring[i] = NAN;
    for (size_t i = 0; i < m; i++)
        ch->applied[i] = p->v_kmh;
    ch->step = -1;
    return CAV_OK;
}

void channel_release(struct channel *ch)
{
    if (ch->noise_rng)
        gsl_rng_free(ch->noise_rng);
    if (ch->loss_rng)
        gsl_rng_free(ch->loss_rng);
    if (ch->cmd_rng)
        gsl_rng_free(ch->cmd_rng);
    free(ch->bad);
    free(ch->cmd_bad);
    free(ch->ring);
    free(ch->ring_n);
    free(ch->ring_read);
    free(ch->cmd_ring);
    free(ch->applied);
    memset(ch, 0, sizeof *ch);
}

/* One step of a Gilbert-Elliott link's two-state chain. */
static void link_step(bool *bad, gsl_rng *r, double p_gb, double p_bg)
{
    double u = gsl_rng_uniform(r);
    *bad = *bad ? !(u < p_bg) : u < p_gb;
}

/* Whether a message on a link in state `bad` is lost. */
static bool link_loses(bool bad, gsl_rng *r, double p_loss, double loss_bad)
{
    double p = bad ? loss_bad : p_loss;
    if (p <= 0.0)
        return false;
    return p >= 1.0 || gsl_rng_uniform(r) < p;
}

void channel_begin_step(struct channel *ch, int step)
{
    ch->step = step;
    if (ch->p_gb > 0.0) {
        for (int s = 0; s < ch->n_senders; s++)
            link_step(&ch->bad[s], ch->loss_rng, ch->p_gb, ch->p_bg);
        if (ch->commands)
            for (int j = 0; j < ch->n_cavs; j++)
                link_step(&ch->cmd_bad[j], ch->cmd_rng, ch->p_gb, ch->p_bg);
    }
    /* this step's messages go to slot (step + k) mod (k + 1), received at
       step - 1 (or, for k = 0, the slot of this very step): empty it */
    int slot = (step + ch->k) % (ch->k + 1);
    ch->ring_n[slot] = 0;
    ch->ring_read[slot] = 0;
}

/* The density a sensing CAV reports for a cell of true density rho. */
static double noisy_density(struct channel *ch, double rho)
{
    double r = rho;
    if (ch->count_noise)
        r = (double)gsl_ran_poisson(ch->noise_rng, fmax(rho, 0.0) * ch->cell_km) / ch->cell_km;
    if (ch->noise > 0.0)
        r *= exp(ch->noise * gsl_ran_ugaussian(ch->noise_rng) - 0.5 * ch->noise * ch->noise);
    if (ch->noise_abs > 0.0)
        r += ch->noise_abs * gsl_ran_ugaussian(ch->noise_rng);
    return fmin(fmax(r, 0.0), ch->p_jam);
}

bool channel_send(struct channel *ch, int sender, const int *cells, int n, const double *rho,
                  const double *speed_kmh)
{
    ch->sent++;
    if (link_loses(ch->bad[sender], ch->loss_rng, ch->p_loss, ch->loss_bad)) {
        ch->lost++;
        return false;
    }
    int slot = (ch->step + ch->k) % (ch->k + 1);
    for (int j = 0; j < n && ch->ring_n[slot] < ch->cap; j++) {
        struct channel_report *r = &ch->ring[(size_t)slot * (size_t)ch->cap + ch->ring_n[slot]++];
        r->cell = cells[j];
        r->sent_step = ch->step;
        r->rho = noisy_density(ch, rho[cells[j]]);
        r->speed_kmh = speed_kmh ? speed_kmh[cells[j]] : NAN;
    }
    return true;
}

int channel_receive(struct channel *ch, const struct channel_report **out)
{
    int slot = ch->step % (ch->k + 1);
    if (ch->step < ch->k) { /* nothing sent k steps ago yet */
        *out = NULL;
        return 0;
    }
    int from = ch->ring_read[slot];
    ch->ring_read[slot] = ch->ring_n[slot];
    *out = &ch->ring[(size_t)slot * (size_t)ch->cap + from];
    return ch->ring_n[slot] - from;
}

void channel_command(struct channel *ch, int n, const int *id, const double *u_sent,
                     double *u_applied, double v_kmh)
{
    if (!ch->commands) {
        memcpy(u_applied, u_sent, (size_t)n * sizeof *u_applied);
        return;
    }
    const size_t m = (size_t)ch->n_cavs;
    double *to = &ch->cmd_ring[(size_t)((ch->step + ch->k) % (ch->k + 1)) * m];
    for (int j = 0; j < n; j++) {
        int c = id[j];
        if (!(u_sent[j] < v_kmh) && !(ch->applied[c] < v_kmh))
            continue; /* not controlled, and never told otherwise: nothing to send */
        ch->cmd_sent++;
        if (link_loses(ch->cmd_bad[c], ch->cmd_rng, ch->p_loss, ch->loss_bad))
            ch->cmd_lost++;
        else
            to[c] = u_sent[j];
    }
    double *due = &ch->cmd_ring[(size_t)(ch->step % (ch->k + 1)) * m];
    for (size_t c = 0; c < m; c++)
        if (!isnan(due[c])) {
            ch->applied[c] = due[c];
            due[c] = NAN;
        }
    for (int j = 0; j < n; j++)
        u_applied[j] = ch->applied[id[j]];
}
