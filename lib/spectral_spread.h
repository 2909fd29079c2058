/* Spreading of the particles' multipoles onto the periodic grid and
 * interpolation back (eqs. 12, 14-15, 17-18; docs/model.md#periodic): a plan made
 * once for the particles' radii and a grid, its points set once per
 * configuration, then spread and interpolate as often as needed. Not
 * thread-safe; every threaded loop gives the serial bits. */
#ifndef MS_SPECTRAL_SPREAD_H
#define MS_SPECTRAL_SPREAD_H

#include "spectral_grid.h"

typedef struct ms__spreader ms__spreader;

/* The stencils of n particles of these radii on grid g (the support of
 * each envelope: g->hw of its sigma_Delta on either side). MS_ERR_NOMEM. */
ms_status ms__spreader_create(size_t n, const double *radii, const ms__spectral_geom *g,
                              ms__spreader **out);
void ms__spreader_destroy(ms__spreader *s);

/* The 1D weights of every particle at centres pos (3n, anywhere: wrapped
 * into the box), and the particles sorted by grid block for locality.
 * Excluded grid points are at least P dx / 2 from the centre along the axis. */
void ms__spreader_points(ms__spreader *s, const double *pos);

/* The force density of eq. (12), F Delta + G . grad Xi with the dipole
 * G = S + (1/2) eps.tau, into the three components of grid (3 md doubles,
 * overwritten). F (3n), T (3n) and S (9n, row-major) may each be NULL. */
void ms__spreader_spread(const ms__spreader *s, const double *F, const double *T,
                         const double *S, double *grid);

/* From the velocity on the grid (3 components): V (3n) the Delta-averages
 * (17) and, if D is not NULL, D (9n) the integrals D_cj of u_c d_j Xi. */
void ms__spreader_interp(const ms__spreader *s, const double *grid, double *V, double *D);

/* The Xi-average of one scalar field (m doubles) per particle, into
 * out[stride * i]. */
void ms__spreader_interp_scalar(const ms__spreader *s, const double *scr, double *out,
                                size_t stride);

#endif
