/*
 * sweep_merge.h - `cavsim merge`: sweep files (e.g. the shards of one
 * sweep) into one, with its sidecar, so that `sweep --fill-in` into it adds
 * what the inputs lacked.
 */
#ifndef CAVSIM_SWEEP_MERGE_H
#define CAVSIM_SWEEP_MERGE_H

#include "util/diag.h"

/*
 * Merge in[0..n_in) into out, which must not exist.  A missing input is
 * named as given (not its sidecar).  Every input's sidecar must make sense
 * and agree on fingerprint, seed, plant, grid and runs (only the shard may
 * differ); every row is read as a resume reads it (sweep_rows.h: on that
 * grid and plant), and an input whose last row is cut short is refused.
 * Keys are compared as numbers (their places on the grid, so 0.5 and 0.50
 * are one key) and sorted to find the ones in two inputs, O(n log n); a
 * (G, p_p, p_a, run, case and the channel's keys) key twice is an error
 * (CAV_ECONFLICT).  Everything is checked before out.lock is taken, so a
 * refused merge creates no file.  out is written whole or not at all: the
 * rows into a temporary beside it, then out.meta (shard 1/1), then the
 * temporary renamed to out; SIGINT or SIGTERM meanwhile deletes the
 * temporary (CAV_EIO), and a merge after one killed by SIGKILL works.
 */
int sweep_merge(const char *out, const char *const *in, int n_in, const char *command_line,
                struct diag *d);

#endif
