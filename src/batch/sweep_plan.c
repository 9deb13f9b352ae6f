/*
 * sweep_plan.c - job numbers <-> grid points, shards (see sweep_plan.h).
 */
#include "batch/sweep_plan.h"

#include <stdlib.h>
#include <string.h>

#include "batch/sweep_channel.h"
#include "batch/sweep_format.h"

void sweep_plan_init(struct sweep_plan *js, const struct sweep_grid *g, int runs)
{
    js->g = g;
    js->runs = runs;
    js->n_chan = sweep_channel_points(g);
    js->n_combos = (long)g->n_gap * g->n_probe * g->n_actuator * js->n_chan;
    js->n_jobs = js->n_combos * runs;
}

struct sweep_job sweep_plan_job(const struct sweep_plan *js, long index)
{
    const struct sweep_grid *g = js->g;
    long combo = index % js->n_combos;
    struct sweep_job j;
    j.run = (int)(index / js->n_combos);
    j.i_chan = (int)(combo % js->n_chan);
    combo /= js->n_chan;
    j.i_act = (int)(combo % g->n_actuator);
    j.i_probe = (int)(combo / g->n_actuator % g->n_probe);
    j.i_gap = (int)(combo / ((long)g->n_actuator * g->n_probe));
    return j;
}

long sweep_plan_index(const struct sweep_plan *js, struct sweep_job j)
{
    const struct sweep_grid *g = js->g;
    long combo = ((long)j.i_gap * g->n_probe + j.i_probe) * g->n_actuator + j.i_act;
    combo = combo * js->n_chan + j.i_chan;
    return (long)j.run * js->n_combos + combo;
}

int sweep_plan_in_shard(long index, int k, int m)
{
    return index % m == k - 1;
}

long sweep_plan_shard_jobs(long n_jobs, int k, int m)
{
    return n_jobs >= k ? (n_jobs - k) / m + 1 : 0;
}

/* Move t->next to the first job at or after it that is still to run. */
static void todo_skip_done(struct sweep_todo *t)
{
    while (t->next < t->n_jobs && (t->have[t->next] & t->all) == t->all)
        t->next += t->m;
}

void sweep_todo_init(struct sweep_todo *t, const unsigned *have, unsigned all, long n_jobs, int k,
                     int m)
{
    *t = (struct sweep_todo){have, all, n_jobs, k - 1, m};
    todo_skip_done(t);
}

long sweep_todo_peek(const struct sweep_todo *t)
{
    return t->next < t->n_jobs ? t->next : -1;
}

long sweep_todo_next(struct sweep_todo *t)
{
    long j = sweep_todo_peek(t);
    if (j >= 0) {
        t->next += t->m;
        todo_skip_done(t);
    }
    return j;
}

int sweep_parse_shard(const char *text, int *k, int *m, struct diag *d)
{
    char *end;
    long a = strtol(text, &end, 10);
    if (end == text || *end != '/')
        goto bad;
    const char *b_text = end + 1;
    long b = strtol(b_text, &end, 10);
    if (end == b_text || *end != '\0' || b < 1 || b > 1000000 || a < 1 || a > b)
        goto bad;
    *k = (int)a;
    *m = (int)b;
    return CAV_OK;
bad:
    return diag_set(d, CAV_EPARSE, "--shard", 0, NULL, "expected K/M with 1 <= K <= M, got '%s'",
                    text);
}

/* The header line of a sweep of grid g, with its line break, into buf. */
void sweep_format_header(const struct sweep_grid *g, char buf[SWEEP_HEADER_MAX + 1])
{
    sweep_format_current(sweep_grid_has_channel(g), sweep_grid_has_controller(g), buf);
    strcat(buf, "\n");
}
