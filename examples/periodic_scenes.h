/* The scenes of the periodic solvers' benchmarks (bench_spectral,
 * bench_ewald): a deterministic generator, random suspensions and
 * configurations, the fluid parameters they share. */
#ifndef EX_PERIODIC_SCENES_H
#define EX_PERIODIC_SCENES_H

#include <magswim/fluid.h>

#include <stddef.h>

/* Deterministic uniform in [0, 1) (64-bit LCG, top 53 bits). */
double ex_urand(unsigned long long *s);

/* A periodic fluid's parameters: the box, the level and grid_tol, CG
 * stresslets to 1e-6 in at most 1000 iterations, the rest the defaults
 * (backend MS_FLUID_PERIODIC). */
ms_fluid_params ex_periodic_params(ms_fcm_level level, const double box[3], double tol);

/* A suspension: n particles of radius 1 at volume fraction phi in a cube,
 * random positions (overlaps allowed, as FCM allows them), forces and
 * torques uniform in [-1/2, 1/2), buffers for V, O and S (zeroed). */
typedef struct ex_susp {
  size_t n;
  double box[3];
  double *rad, *Y, *F, *T, *V, *O, *S;
} ex_susp;

/* 1 on success; 0 (nothing held) when memory runs out. */
int ex_susp_make(ex_susp *u, size_t n, double phi, unsigned long long seed);
void ex_susp_free(ex_susp *u);

/* n positions Y (3n) at random in the box, each kept from the earlier ones
 * by more than 0.6 (a_i + a_j) (minimum image) when 1000 tries allow it. */
void ex_random_config(unsigned long long *rs, size_t n, const double *rad, const double box[3],
                      double *Y);

#endif
