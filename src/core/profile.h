/*
 * profile.h - the reference density profiles of the paper that the
 * extended CTM is steered towards (eqs. Uhead/Ubody): around the head of
 * a stop-and-go wave, and around a moving bottleneck (a slow actuator).
 * Used the same way by the CTM plant (truth) and by the observer
 * (prediction).  Pure functions, no allocation.
 */
#ifndef CAVSIM_PROFILE_H
#define CAVSIM_PROFILE_H

#include "core/params.h"

/* Room a profile needs in ref[]. */
#define PROFILE_MAX (PARAMS_MAX_CELLS + 4)

/*
 * Wave k with head at z_km (at t+1) and tail cell tail_cell: rho_c from the
 * tail to the cell before the head cell, the partly jammed head cell
 * rho_d + (rho_c - rho_d) (z - i_h L) / L, and rho_d in the two cells after.
 * The paper's profile ends one cell after the head.  We hold rho_d one cell
 * further.  When the head moves into the next cell upstream, the cell it
 * left may still hold more than rho_d.  With the paper's profile that
 * remainder leaves at V, so the head discharges more than V rho_d and the
 * wave melts away.  Only when lambda_d T / L is a simple fraction (1/3 with
 * the paper's numbers) does the remainder happen to be zero.
 * Fills ref, sets *first; returns the count of cells.
 */
int profile_wave(const struct params *p, double z_km, int tail_cell, double rho_c, double rho_d,
                 double *ref, int *first);

/*
 * Moving bottleneck of an actuator at y_km (at t+1) driving at u_kmh:
 * rho_b(u) in the cell behind, the CAV's cell mixed in proportion to the
 * part of it behind y, sigma - sigma_b in the cell ahead (3 cells).
 * (The paper prints sigma_b for the free part of the CAV's cell; the
 * density it passes is sigma - sigma_b, which is the same at the paper's
 * values sigma = 40, sigma_b = 20; see docs/MODEL.md.)
 */
int profile_bottleneck(const struct params *p, double y_km, double u_kmh, double *ref, int *first);

#endif
