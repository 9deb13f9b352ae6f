/*
 * version.c - the version and commit of this build (see version.h).  The
 * values come from the generated cavsim_version.h; a build without it
 * (another build system) says "unknown".
 */
#include "util/version.h"

#if defined(__has_include)
#if __has_include("cavsim_version.h")
#include "cavsim_version.h"
#endif
#endif

#ifndef CAVSIM_VERSION
#define CAVSIM_VERSION "unknown"
#endif
#ifndef CAVSIM_COMMIT
#define CAVSIM_COMMIT "unknown"
#endif

const char *cavsim_version(void)
{
    return CAVSIM_VERSION;
}

const char *cavsim_commit(void)
{
    return CAVSIM_COMMIT;
}

const char *cavsim_version_string(void)
{
    return CAVSIM_VERSION " " CAVSIM_COMMIT;
}
