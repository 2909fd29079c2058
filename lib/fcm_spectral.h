/* Periodic spectral FCM backend (MODEL.md s. 5b): Gaussian spreading on a
 * uniform grid, FFTW r2c/c2r transforms planned once, Stokes solve in Fourier
 * space, interpolation back. Internal; lib/fluid.c dispatches to it. */
#ifndef MS_FCM_SPECTRAL_H
#define MS_FCM_SPECTRAL_H

#include "internal.h"

#include <magswim/fluid.h>

typedef struct ms__spectral ms__spectral;

/* p is validated by the caller except for the periodic-specific checks,
 * which belong here (box vs support: MS_ERR_BOX; grid too coarse for
 * grid_tol: MS_ERR_GRID; both with a message in msg, of MS_MSG_LEN).
 * Chooses grid and support from p->grid_tol when p->grid / p->support are 0
 * and reports the choice through ms__spectral_grid. Plans and allocates. */
ms_status ms__spectral_create(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral **out, char *msg);
void ms__spectral_destroy(ms__spectral *s);

/* One mobility solve at p->level. torque may be NULL. S (9n) receives the
 * stresslets at the full level (its input is the CG warm start; zero
 * otherwise). No allocation. */
ms_status ms__spectral_solve(ms__spectral *s, const double *pos, const double *force,
                             const double *torque, double *vel, double *rot, double *S,
                             char *msg);

/* The grid chosen: points per side, support points, and sigma_min / dx. */
void ms__spectral_grid(const ms__spectral *s, int grid[3], int *support, double *sigma_dx);

/* Seconds spent in spreading, transforms and interpolation since creation
 * (for the benchmark). */
void ms__spectral_timings(const ms__spectral *s, double *spread, double *fft, double *interp);

#endif
