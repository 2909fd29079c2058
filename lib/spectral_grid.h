/* The periodic backend's grid (docs/model.md#periodic, docs/fcm_periodic.md): the
 * rule that turns a tolerance into a resolution and a Gaussian support, the
 * grid chosen by it (or the caller's, checked against it), and the storage
 * of the grid fields. Shared by the spreading (spectral_spread.c) and the
 * solver (fcm_spectral.c). */
#ifndef MS_SPECTRAL_GRID_H
#define MS_SPECTRAL_GRID_H

#include "internal.h"

#include <magswim/fluid.h>

/* Threads (OpenMP builds): every loop of the periodic backend that runs on
 * threads gives the serial result bit for bit (each output has one writer
 * and sees the serial order of additions). Particle loops start threads
 * from MS__SPEC_OMP_MIN particles, grid loops and FFTW plans from
 * MS__GRID_OMP_MIN doubles per component (a 24^3 grid). Measured on 2 idle
 * cores with both thresholds removed, speed-up of a forces + torques solve:
 * 1.3 on a 24^3 grid (16 particles), 1.3-1.4 on 35^3 and 48^3, 1.5-1.7 on
 * 60^3 for 16 to 256 particles. A particle's stencil is ~1e3 grid points
 * (us of work), so 16 of them pay for a fork and join. */
#define MS__SPEC_OMP_MIN 16
#define MS__GRID_OMP_MIN ((size_t)24 * 24 * 26)

/* Envelope widths of eqs. (14)-(15). */
static inline double ms__sigma_delta(double a) {
  return a / sqrt(M_PI);
}
static inline double ms__sigma_xi(double a) {
  return a / cbrt(6.0 * sqrt(M_PI));
}

/* The grid rule: for a requested relative accuracy tol at a level, the
 * smallest sigma_X,min / dx and the truncation half-width of the envelopes
 * in units of each particle's sigma_Delta (see docs/fcm_periodic.md). */
/* The x >= 1 where c x e^-x = q (bisection; c x e^-x decreases there):
 * the resolution rule of both periodic solvers. */
double ms__solve_xexp(double c, double q);
/* The smallest 2^a 3^b 5^c 7^d >= m (FFTW is fastest on these sizes): the
 * grid sizes of both periodic solvers. */
long ms__smooth_up(long m);
void ms__spectral_rule(ms_fcm_level level, double tol, double *sigma_dx, double *half_width);

/* A grid and how its fields are stored: each real component is ng0 x ng1 x
 * 2 nzc doubles (the in-place r2c layout, m in all), components md apart. */
typedef struct ms__spectral_geom {
  int ng[3];       /* points per side */
  double box[3];   /* sides */
  double dx[3];    /* spacings */
  double dvol;     /* dx dy dz */
  size_t nzc;      /* complex points along z, ng[2]/2 + 1 */
  size_t m;        /* doubles per component */
  size_t md;       /* distance between components: m plus 3 cache lines. m is
                      often a multiple of 4 kB, and the offset keeps the three
                      streams out of the same L1 sets (no gain measured on the
                      development machine, no cost) */
  int support;     /* reported: support of the smallest particle, coarsest axis */
  double sigma_dx; /* sigma_X,min / dx_max */
  double hw;       /* truncation half-width / sigma_Delta, every particle */
} ms__spectral_geom;

/* The grid for the fluid parameters p (validated by ms_fluid_params_check)
 * and n radii: chosen by the rule from p->grid_tol where p->grid and
 * p->support are 0, else the caller's, checked against the rule. Refuses a
 * grid or support too coarse for grid_tol (MS_ERR_GRID), a box side shorter
 * than the widest stencil (MS_ERR_BOX) and a grid beyond memory
 * (MS_ERR_NOMEM), each with a message naming the numbers in msg. */
ms_status ms__spectral_choose(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral_geom *g, char *msg);

/* The wavenumbers 2 pi q / L of every index along each axis (ng[0], ng[1]
 * and nzc entries) and the Nyquist flags (1 on the index ng/2 of an even
 * size, whose modes the Stokes solve zeroes). */
void ms__spectral_wavenumbers(const ms__spectral_geom *g, double *const kv[3],
                              unsigned char *const nyq[3]);

/* 1 / (N eta): FFTW's unnormalised transform pair's 1/N and the viscosity. */
static inline double ms__stokes_norm(const ms__spectral_geom *g, double eta) {
  return 1.0 / ((double)g->ng[0] * (double)g->ng[1] * (double)g->ng[2] * eta);
}

/* One Fourier mode of the Stokes solve, u_k = (I - k k / k^2) f_k norm / k^2,
 * in place on the three components' (re, im) pairs; the zero mode (mean
 * flow) and a Nyquist mode (zap) are set to zero. Shared by the serial and
 * the distributed solves so that both round alike. */
static inline void ms__stokes_mode(double kx, double ky, double kz, double norm, int zap,
                                   double *c0, double *c1, double *c2) {
  double k2 = kx * kx + ky * ky + kz * kz;
  if (zap || k2 == 0) {
    c0[0] = c0[1] = c1[0] = c1[1] = c2[0] = c2[1] = 0;
    return;
  }
  double ik2 = 1 / k2, sc = norm * ik2;
  for (int h = 0; h < 2; h++) {
    double kf = (kx * c0[h] + ky * c1[h] + kz * c2[h]) * ik2;
    c0[h] = sc * (c0[h] - kx * kf);
    c1[h] = sc * (c1[h] - ky * kf);
    c2[h] = sc * (c2[h] - kz * kf);
  }
}

#endif
