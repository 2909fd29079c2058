/* Internal entry points of the fluid solver for the time stepper, the tests
 * and the benchmarks (lib/fluid.c). Never installed. */
#ifndef MS_FLUID_INTERNAL_H
#define MS_FLUID_INTERNAL_H

#include "fcm_unbounded.h"
#include "internal.h"

#include <magswim/fluid.h>

/* The dense 6n x 6n effective mobility at the fluid's level for centres pos
 * (3n): column-major, leading dimension 6n, mapping generalised forces
 * ordered per particle (F_i, tau_i) at 6i..6i+5 to (V_i, Omega_i) in the
 * same order, so that (V, Omega) = M (F, tau) equals ms_fluid_solve() to
 * round-off (to the solver tolerance for iterative paths). At the full level
 * the stresslets are eliminated: M = M_UU - M_US M_SS^-1 M_SU.
 * Structure: FORCES is not symmetric (rotation from the monopoles'
 * vorticity, no velocity from torques); TORQUES and FULL are symmetric
 * positive semi-definite.
 * Cost: unbounded backend at FORCES / TORQUES, or FULL with n <= dense_max,
 * assembled from the kernels: n^2/2 pair evaluations plus, at FULL, a
 * Cholesky factorisation of 5n x 5n, a triangular solve with 6n right-hand
 * sides and a rank-5n update (about 125 n^3 / 3 + 75 n^3 + 90 n^3 flops).
 * Otherwise (periodic backend, or unbounded FULL above dense_max) column by
 * column from 6n unit solves, each a full ms_fluid_solve (with its CG at the
 * full level): 6n times the cost of one solve.
 * Does not change the state seen by ms_fluid_stresslets / velocity_at.
 * Does not allocate. Returns MS_ERR_NULL, MS_ERR_NONFINITE, MS_ERR_LINALG
 * or MS_ERR_NOCONV (message in ms_fluid_last_error); M untouched on failure
 * of the validation, unspecified on a failed factorisation. */
ms_status ms__fluid_mobility_matrix(ms_fluid *f, const double *pos, double *M);

/* The unbounded backend of f (NULL for another backend), for the mobility
 * implementations built on its kernels (mobility_split.c). */
const ms__unbounded *ms__fluid_unbounded(const ms_fluid *f);

/* The fluid's level (MS_FCM_FULL for NULL) and backend (UNBOUNDED for NULL;
 * MS_FLUID_PERIODIC for either periodic method). */
ms_fcm_level ms__fluid_level(const ms_fluid *f);
ms_fluid_backend ms__fluid_backend(const ms_fluid *f);

/* The radii the fluid was created with (n), without copying. */
const double *ms__fluid_radii(const ms_fluid *f);

/* CG iterations of the last full-level solve (0 for a dense solve). */
int ms__fluid_last_iterations(const ms_fluid *f);

/* ms_fluid_solve in a fluid whose velocity at infinity is the uniform
 * strain u(x) = Einf x (Einf: 9 doubles row-major, symmetric and traceless to
 * 1e-12 of its largest entry, else MS_ERR_INVALID). The particles are
 * advected (V += Einf Y, Faxen), and at the full level the stresslets cancel
 * the imposed strain as well: a lone sphere takes S = (20/3) pi eta a^3 Einf.
 * Unbounded backend only (MS_ERR_STATE for periodic). Einf NULL = zero. */
ms_status ms__fluid_solve_strain(ms_fluid *f, const double *pos, const double *force,
                                 const double *torque, const double *Einf, double *vel,
                                 double *rot);

#endif
