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
/* The same with the cache blocks sized for radius a_block instead of
 * radii[0]: the order in which particles are added to a grid point follows
 * the blocks, so a subset of a scene spread with the scene's a_block adds
 * its particles to each point in the scene's order (lib/mpi_fluid.c). */
ms_status ms__spreader_create_ex(size_t n, const double *radii, const ms__spectral_geom *g,
                                 double a_block, ms__spreader **out);
/* The same for Gaussians of given standard deviations instead of the FCM
 * envelopes of radii: sd (n, the one spread with forces, which also sets
 * the stencil: g->hw sd on either side) and sx (n, the one whose gradient
 * carries the dipoles), copied; the cache blocks sized for sd_block. The
 * Ewald split's grid (ewald_grid.c) spreads with these: the envelopes
 * widened by its screen. MS_ERR_NOMEM. */
ms_status ms__spreader_create_widths(size_t n, const double *sd, const double *sx,
                                     const ms__spectral_geom *g, double sd_block,
                                     ms__spreader **out);
void ms__spreader_destroy(ms__spreader *s);

/* Stencil points of particle i along axis d; bytes held. */
int ms__spreader_support(const ms__spreader *s, size_t i, int d);
size_t ms__spreader_bytes(const ms__spreader *s);

/* The 1D weights of every particle at centres pos (3n, anywhere: wrapped
 * into the box), and the particles sorted by grid block for locality.
 * Excluded grid points are at least P dx / 2 from the centre along the axis. */
void ms__spreader_points(ms__spreader *s, const double *pos);

/* The force density of eq. (12), F Delta + G . grad Xi with the dipole
 * G = S + (1/2) eps.tau, into the three components of grid (3 md doubles,
 * overwritten). F (3n), T (3n) and S (9n, row-major) may each be NULL. */
void ms__spreader_spread(const ms__spreader *s, const double *F, const double *T,
                         const double *S, double *grid);

/* Spreading onto the nx planes xorg .. xorg + nx - 1 (xorg + nx <= ng[0])
 * of a grid that holds only those, components md doubles apart: the values
 * there are those ms__spreader_spread gives, bit for bit, when every
 * particle whose stencil touches them is in s. */
void ms__spreader_spread_planes(const ms__spreader *s, const double *F, const double *T,
                                const double *S, double *grid, size_t md, int xorg, int nx);

/* From the velocity on the grid (3 components): V (3n) the Delta-averages
 * (17) and, if D is not NULL, D (9n) the integrals D_cj of u_c d_j Xi. */
void ms__spreader_interp(const ms__spreader *s, const double *grid, double *V, double *D);

/* The same from a grid holding the planes from xorg on (wrapping past
 * ng[0] - 1 to 0), components md doubles apart, that contains every
 * particle's x stencil. */
void ms__spreader_interp_planes(const ms__spreader *s, const double *grid, size_t md, int xorg,
                                double *V, double *D);

/* Particle i's x stencil (after ms__spreader_points): its first grid plane
 * (wrapped into [0, ng[0])) and its number of planes, which continue from
 * there modulo ng[0]. */
void ms__spreader_xstencil(const ms__spreader *s, size_t i, int *first, int *np);

/* Omega_k = (1/2) eps_kij D_ij: the rotation rate (18) integrated by parts
 * from the D of ms__spreader_interp. */
static inline void ms__spread_rotation(const double d[9], double o[3]) {
  o[0] = 0.5 * (d[5] - d[7]);
  o[1] = 0.5 * (d[6] - d[2]);
  o[2] = 0.5 * (d[1] - d[3]);
}

/* The Xi-average of one scalar field (m doubles) per particle, into
 * out[stride * i]. */
void ms__spreader_interp_scalar(const ms__spreader *s, const double *scr, double *out,
                                size_t stride);

#endif
