/* Periodic spectral FCM backend (docs/model.md#periodic): Gaussian spreading on a
 * uniform grid, FFTW r2c/c2r transforms planned once, Stokes solve in Fourier
 * space, interpolation back. Internal; lib/fluid.c dispatches to it. */
#ifndef MS_FCM_SPECTRAL_H
#define MS_FCM_SPECTRAL_H

#include "spectral_grid.h"

typedef struct ms__spectral ms__spectral;

/* p, n and radii as ms_fluid_create accepts them (ms_fluid_params_check);
 * the periodic-specific checks are those of ms__spectral_choose
 * (spectral_grid.h: MS_ERR_GRID, MS_ERR_BOX, MS_ERR_NOMEM, with a message in
 * msg, of MS_MSG_LEN). The grid chosen is reported by ms__spectral_grid.
 * Plans and allocates. */
ms_status ms__spectral_create(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral **out, char *msg);
void ms__spectral_destroy(ms__spectral *s);

/* One mobility solve at p->level. torque may be NULL. S (9n) receives the
 * stresslets at the full level (its input is the CG warm start; zero
 * otherwise). No allocation. */
ms_status ms__spectral_solve(ms__spectral *s, const double *pos, const double *force,
                             const double *torque, double *vel, double *rot, double *S,
                             char *msg);

/* Forces level: a particle's own rotlet, not spread, adds
 * torque / (8 pi eta a^3) to its rotation rate o. */
static inline void ms__self_rotlet(double eta, double a, const double torque[3], double o[3]) {
  double c = 1 / (8 * M_PI * eta * a * a * a);
  for (int k = 0; k < 3; k++) o[k] += c * torque[k];
}

/* The grid chosen: points per side, support points, and sigma_min / dx. */
void ms__spectral_grid(const ms__spectral *s, int grid[3], int *support, double *sigma_dx);

/* Seconds spent in spreading, transforms and interpolation since creation
 * (for the benchmark). */
void ms__spectral_timings(const ms__spectral *s, double *spread, double *fft, double *interp);

/* ---- Extensions (tests, benchmark, diagnostics) ---- */

/* How the rotation rate and the strain rate are integrated against Xi.
 * ADJOINT (default): by parts, Omega_k = (1/2) eps_kij sum_g u_i d_j Xi dV and
 * E_ij = -sym sum_g u_i d_j Xi dV, the exact transpose of the dipole
 * spreading, so the discrete grand mobility is a symmetric Gram matrix and the
 * stresslet CG works on an exactly symmetric operator; 3 inverse FFTs.
 * FOURIER: vorticity (and, at the full level, strain) computed spectrally
 * from u_k and averaged with Xi (eq. 18 read literally); 3 more inverse
 * FFTs (8 at the full level), symmetric only to the grid tolerance. Both are consistent
 * discretisations of (16)-(18) and agree to grid_tol. */
typedef enum ms__spectral_deriv {
  MS__SPECTRAL_ADJOINT = 0,
  MS__SPECTRAL_FOURIER = 1
} ms__spectral_deriv;

typedef struct ms__spectral_opts {
  ms__spectral_deriv deriv; /* default MS__SPECTRAL_ADJOINT */
  unsigned fftw_flags;      /* FFTW planner rigour: FFTW_ESTIMATE (default, reproducible
                               plans, no planning time), FFTW_MEASURE or FFTW_PATIENT */
} ms__spectral_opts;

void ms__spectral_opts_default(ms__spectral_opts *o);

/* ms__spectral_create with options (NULL: defaults). */
ms_status ms__spectral_create_ex(const ms_fluid_params *p, size_t n, const double *radii,
                                 const ms__spectral_opts *o, ms__spectral **out, char *msg);

/* One pass of (12)-(18) for given multipoles, without solving for S: force
 * (3n) spread with Delta, torque (3n) and S (9n) as G = S + (1/2) eps.tau
 * with grad Xi (either may be NULL, whatever the level). Returns V (17),
 * O = half the Xi-averaged vorticity (18), and E (9n, may be NULL) the
 * Xi-averaged strain rate, the left side of (16). No allocation. */
ms_status ms__spectral_apply(ms__spectral *s, const double *pos, const double *force,
                             const double *torque, const double *S, double *vel, double *rot,
                             double *E, char *msg);

/* CG iterations and final relative residual of the last full-level solve
 * (0 and 0 below the full level). */
void ms__spectral_stats(const ms__spectral *s, int *iterations, double *residual);

#endif
