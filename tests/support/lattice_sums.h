/* The exact periodic FCM response by lattice sums over wave vectors, with
 * no grid: the independent reference of the spectral backend's tests and
 * benchmark (tests/support, linked by both). */
#ifndef MS_TEST_LATTICE_SUMS_H
#define MS_TEST_LATTICE_SUMS_H

#include <stddef.h>

/* Exact periodic FCM by lattice sums over k = 2 pi (a/Lx, b/Ly, c/Lz) for n
 * particles of radii rad at Y in a box with viscosity eta: the velocities V,
 * rotation rates O and strain rates E (may be NULL) from forces F, torques T
 * and stresslets S (any may be NULL). Returns 0 when out of memory. */
int lattice_apply(size_t n, const double *rad, const double box[3], double eta, const double *Y,
                  const double *F, const double *T, const double *S, double *V, double *O,
                  double *E);

/* Basis element a (0..4) of the symmetric traceless matrices, orthonormal,
 * in the library's order (rebuilt here, independently). */
void sbasis(int a, double B[9]);

#endif
