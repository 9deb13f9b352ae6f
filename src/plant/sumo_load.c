/*
 * sumo_load.c - load a backend's SUMO shim module (see sumo_load.h).
 */
#define _GNU_SOURCE /* dladdr: the file this code was loaded from */
#include "plant/sumo_load.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The directory of the running executable, with its trailing slash; "" if
 * it cannot be read. */
static void executable_dir(char *dir, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", dir, size - 1);
    dir[n > 0 ? n : 0] = '\0';
    char *slash = strrchr(dir, '/');
    if (slash)
        slash[1] = '\0';
    else
        dir[0] = '\0';
}

/* The directory of the file holding this code (libcavsim.so when the
 * library is loaded, else the executable), with its trailing slash; "" if
 * the loader cannot tell. */
static void own_dir(char *dir, size_t size)
{
    Dl_info info;
    dir[0] = '\0';
    if (dladdr((void *)(uintptr_t)&own_dir, &info) == 0 || !info.dli_fname)
        return;
    if (!realpath(info.dli_fname, dir)) {
        dir[0] = '\0';
        return;
    }
    char *slash = strrchr(dir, '/');
    if (slash && (size_t)(slash - dir) + 2 <= size)
        slash[1] = '\0';
    else
        dir[0] = '\0';
}

int sumo_load_shim(enum sumo_backend b, const struct sumo_shim_ops **ops, struct diag *d)
{
    const char *name = b == SUMO_BACKEND_TRACI ? "traci" : "libsumo";
    const char *symbol = b == SUMO_BACKEND_TRACI ? "sumo_shim_traci_ops" : "sumo_shim_libsumo_ops";
    char paths[5][PATH_MAX + 64];
    int n = 0;
    const char *env = getenv("CAVSIM_SUMO_LIBDIR");
    if (env && env[0]) {
        snprintf(paths[n++], sizeof paths[0], "%s/cavsim-sumo-%s.so", env, name);
    } else {
        char dir[PATH_MAX];
        executable_dir(dir, sizeof dir);
        snprintf(paths[n++], sizeof paths[0], "%slib/cavsim-sumo-%s.so", dir, name);
        snprintf(paths[n++], sizeof paths[0], "%s../lib/cavsim-sumo-%s.so", dir, name);
        /* beside libcavsim.so: lib/ of a build tree, cavsim/ of an install */
        own_dir(dir, sizeof dir);
        if (dir[0]) {
            snprintf(paths[n++], sizeof paths[0], "%slib/cavsim-sumo-%s.so", dir, name);
            snprintf(paths[n++], sizeof paths[0], "%scavsim/cavsim-sumo-%s.so", dir, name);
            snprintf(paths[n++], sizeof paths[0], "%s../lib/cavsim/cavsim-sumo-%s.so", dir, name);
        }
    }
    for (int k = 0; k < n; k++) {
        if (access(paths[k], R_OK) != 0)
            continue;
        /* kept loaded for the life of the process: SUMO cannot be unloaded */
        void *module = dlopen(paths[k], RTLD_NOW | RTLD_LOCAL);
        if (!module)
            return diag_set(
                d, CAV_EPLANT, paths[k], 0, "sumo-backend",
                "cannot load the %s backend: %s (is the Debian package sumo installed?)", name,
                dlerror());
        *ops = dlsym(module, symbol);
        if (!*ops)
            return diag_set(d, CAV_EPLANT, paths[k], 0, "sumo-backend",
                            "not a cavsim SUMO module (no %s)", symbol);
        return CAV_OK;
    }
    return diag_set(d, CAV_EPLANT, paths[0], 0, "sumo-backend",
                    "no SUMO %s module here (build it with make, or set CAVSIM_SUMO_LIBDIR)", name);
}
