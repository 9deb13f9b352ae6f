/*
 * sumo_load.h - the SUMO shim of a backend, loaded when a SUMO plant first
 * needs it.
 *
 * Each backend's shim (sumo_shim.cpp built against libsumo or libtraci) is
 * a shared module, build/lib/cavsim-sumo-<backend>.so, that the program
 * loads with dlopen.  Linking SUMO's libraries into cavsim itself would
 * load ~220 shared libraries at every start (0.17 s of CPU, measured),
 * although the CTM plant, summarize and merge never touch SUMO; loaded on
 * demand, a CTM sweep starts in milliseconds and cavsim runs where SUMO is
 * not installed.
 *
 * The module is looked for in $CAVSIM_SUMO_LIBDIR if set, else in lib/
 * beside the executable, else in ../lib/ (test programs in build/tests),
 * else beside the file the code was loaded from (libcavsim.so in a Python
 * process): its lib/ (build/), its cavsim/ (an install's PREFIX/lib/cavsim/),
 * ../lib/cavsim/ (the program installed in PREFIX/bin).
 */
#ifndef CAVSIM_SUMO_LOAD_H
#define CAVSIM_SUMO_LOAD_H

#include "util/diag.h"
#include "plant/sumo_backend.h"
#include "plant/sumo_shim.h"

/* *ops = the backend's table; CAV_OK, or CAV_EPLANT with a one-line reason
 * (which file was tried, the loader's message). */
int sumo_load_shim(enum sumo_backend b, const struct sumo_shim_ops **ops, struct diag *d);

#endif
