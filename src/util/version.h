/*
 * version.h - what build of cavsim this is: its version and the git commit
 * it was built from, fixed at compile time (the Makefile generates
 * $(BUILD)/gen/cavsim_version.h from `git rev-parse` and `git status`).
 * A sweep's FILE.meta, a run's summary.csv and params.ini repeat them, so
 * that every result says which program made it.
 */
#ifndef CAVSIM_VERSION_H
#define CAVSIM_VERSION_H

/* The release version, e.g. "1.0". */
const char *cavsim_version(void);

/* The git commit, abbreviated, with "-dirty" if the tree had uncommitted
 * changes; "unknown" when built outside a git checkout. */
const char *cavsim_commit(void);

/* "VERSION COMMIT" (e.g. "1.0 0123456789ab-dirty"): the summary.csv value. */
const char *cavsim_version_string(void);

#endif
