/* The smooth (grid) part of the Ewald split (docs/fcm_periodic.md, "The
 * Ewald split"): each particle's force spread with a Gaussian of variance
 * vd_i and its dipole with the gradient of one of variance vx_i, the
 * screened Stokes operator G(k) (1 + c k^2) exp(-tau k^2) applied in
 * Fourier space (zero and Nyquist modes removed), and the velocity
 * averaged back with the same Gaussians. With vd_i = sigma_Delta,i^2 +
 * c - tau and vx_i = sigma_Xi,i^2 + c - tau this is the long-ranged part
 * G (1 + c k^2) exp(-k^2 se^2 / 2) of every FCM coupling. The averaging is
 * the exact transpose of the spreading (the grid operator is symmetric to
 * round-off). Internal. */
#ifndef MS_EWALD_GRID_H
#define MS_EWALD_GRID_H

#include "internal.h"

typedef struct ms__ewald_grid ms__ewald_grid;

/* n particles with spreading variances vd, vx (n each, copied), grid ng
 * in the box, stencils cut at hw sqrt(vd_i) on either side, screen c and
 * deconvolution tau (>= 0), viscosity eta, FFTW planner flags.
 * MS_ERR_NOMEM (also when FFTW cannot plan). */
ms_status ms__ewald_grid_create(size_t n, const double *vd, const double *vx, const int ng[3],
                                const double box[3], double hw, double c, double tau, double eta,
                                unsigned fftw_flags, ms__ewald_grid **out);
void ms__ewald_grid_destroy(ms__ewald_grid *g);

/* The stencils of centres pos (3n, anywhere: wrapped into the box). */
void ms__ewald_grid_points(ms__ewald_grid *g, const double *pos);

/* V, O (3n) overwritten with the grid part of the velocities and
 * rotation rates, E (9n, may be NULL) with that of the strain rates, from
 * F (3n), T (3n) and S (9n, row-major), each may be NULL. */
void ms__ewald_grid_apply(ms__ewald_grid *g, const double *F, const double *T, const double *S,
                          double *V, double *O, double *E);

/* Seconds in spreading, transforms (with the multiplier) and averaging since
 * creation; bytes of grid and stencils; support points of particle 0
 * along the coarsest axis. */
void ms__ewald_grid_timings(const ms__ewald_grid *g, double *spread, double *fft, double *interp);
size_t ms__ewald_grid_bytes(const ms__ewald_grid *g);
int ms__ewald_grid_support(const ms__ewald_grid *g);

#endif
