/* Periodic FCM by an Ewald split (docs/fcm_periodic.md, "The Ewald split"):
 * the short-ranged couplings summed pair by pair in real space
 * (ewald_real.h) and the smooth rest on a grid whose spacing is set by the
 * splitting width, not by the particles (ewald_grid.h). The same periodic
 * FCM mobility as fcm_spectral.h, to grid_tol per entry; lib/fluid.c
 * dispatches to it for MS_FLUID_PERIODIC_EWALD. Internal. */
#ifndef MS_FCM_EWALD_H
#define MS_FCM_EWALD_H

#include "internal.h"

#include <magswim/fluid.h>

typedef struct ms__ewald ms__ewald;

/* The split chosen for one scene (ms__ewald_choose). */
typedef struct ms__ewald_split {
  double c;      /* screen variance 1/(4 xi^2); 0: no real-space part */
  double tau;    /* variance moved from the stencils into the multiplier */
  double rc;     /* real-space cut-off */
  int ng[3];     /* grid points per side */
  double hw;     /* stencil half-width / sqrt(spread variance of Delta) */
  int support;   /* stencil points of the smallest particle, coarsest axis */
  double cost;   /* the cost model's estimate (rough seconds, one core) */
  double pairs;  /* its estimate of the real-space pairs */
} ms__ewald_split;

/* Options (tests, benchmark): force a screen and a deconvolution share. */
typedef struct ms__ewald_opts {
  double c;       /* > 0: this screen variance (relative to sigma_Xi,min^2); 0: chosen */
  double theta;   /* >= 0: tau / (sigma_Xi,min^2 + c); < 0: chosen */
  int no_real;    /* 1: c = 0 (the grid alone, a spectral solve with Ewald's stencils) */
  /* the error budget of each source (> 0; 0: grid_tol / 3 each): the
   * real-space cut-off, the grid resolution and the stencil truncation */
  double tol_real, tol_res, tol_trunc;
  unsigned fftw_flags;
} ms__ewald_opts;

void ms__ewald_opts_default(ms__ewald_opts *o);

/* The splitting rule: for the fluid parameters p (validated), n radii and
 * the options, the cheapest split whose error model is within p->grid_tol
 * (a grid of the caller's in p->grid / p->support is kept and checked).
 * MS_ERR_GRID (the caller's grid or support too coarse for any split),
 * MS_ERR_NOMEM (more than 4096 points a side needed); each with a message
 * naming the numbers. */
ms_status ms__ewald_choose(const ms_fluid_params *p, size_t n, const double *radii,
                           const ms__ewald_opts *o, ms__ewald_split *out, char *msg);

ms_status ms__ewald_create(const ms_fluid_params *p, size_t n, const double *radii,
                           const ms__ewald_opts *o, ms__ewald **out, char *msg);
void ms__ewald_destroy(ms__ewald *e);

/* As ms__spectral_solve: one mobility solve at p->level; torque may be
 * NULL; S (9n) is the full level's warm start and receives its
 * stresslets (zero below). No allocation. */
ms_status ms__ewald_solve(ms__ewald *e, const double *pos, const double *force,
                          const double *torque, double *vel, double *rot, double *S, char *msg);

/* As ms__spectral_apply: one pass for given multipoles (any may be NULL),
 * V, O and E (9n, may be NULL) the velocities, rotation rates and strain
 * rates; but only the blocks of the level (the real-space cut-off is
 * chosen for them): torques are read from TORQUES on, S and E at FULL
 * (E is zero below). */
ms_status ms__ewald_apply(ms__ewald *e, const double *pos, const double *force,
                          const double *torque, const double *S, double *vel, double *rot,
                          double *E, char *msg);

const ms__ewald_split *ms__ewald_get_split(const ms__ewald *e);

/* Seconds in the real-space sum, spreading, transforms and averaging since
 * creation; real-space pairs of the last pass; bytes held. */
void ms__ewald_timings(const ms__ewald *e, double *real, double *spread, double *fft,
                       double *interp);
size_t ms__ewald_pairs(const ms__ewald *e);
size_t ms__ewald_bytes(const ms__ewald *e);

/* CG iterations and final relative residual of the last full-level solve. */
void ms__ewald_stats(const ms__ewald *e, int *iterations, double *residual);

#endif
