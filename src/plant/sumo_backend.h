/*
 * sumo_backend.h - which SUMO client library a SUMO plant drives.
 *
 * Its own header so that the module loader (sumo_load.h) and the SUMO
 * options (sumo_options.h) share it without either including the plant.
 */
#ifndef CAVSIM_SUMO_BACKEND_H
#define CAVSIM_SUMO_BACKEND_H

enum sumo_backend {
    SUMO_BACKEND_LIBSUMO = 0, /* SUMO inside this process (libsumo)      */
    SUMO_BACKEND_TRACI = 1    /* a sumo or sumo-gui process over TCP     */
};

#endif
