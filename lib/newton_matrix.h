/* The implicit stepper's Newton matrix as a dense LU factorisation: the
 * linear solver behind the setup / solve hooks of newton.h.
 *
 * J = I - ch M K for the BDF2 residual u - u_hist - ch M f(u), with M a
 * matrix form of the frozen mobility (mobility.h) and K the force Jacobian
 * (jacobian.h), block diagonal by swimmer, so that J's columns of swimmer g
 * are I - ch M[:, g] K_gg. What is factorised is D^-1 J D, D = diag(unit):
 * partial pivoting compares the entries of a column, which in J carry the
 * units of the unknowns (a position row against a rotation row), so without
 * D the pivots, and with them the single-precision rounding, would depend on
 * the length unit.
 *
 * Single precision halves the O(n^3) factorisation, which dominates scenes
 * of several swimmers, and costs no accuracy as long as the residual stays
 * in double: the iteration still converges to the double-precision
 * solution, at a rate of about cond(J) x 6e-8 per iteration instead of
 * quadratically. cond(J) ~ c h lambda_max (the stiffest link rate), 2e4 at
 * the default step: 1e-3 per iteration. Where a step is so large that this
 * rate stalls the iteration, the caller factorises in double. */
#ifndef MS_NEWTON_MATRIX_H
#define MS_NEWTON_MATRIX_H

#include "internal.h"
#include "jacobian.h"
#include "scene.h"

typedef struct ms__newton_matrix ms__newton_matrix;

/* For the scene sc (borrowed: its swimmers' blocks) and the units of its
 * 6 np unknowns (copied). MS_ERR_NOMEM. */
ms_status ms__newton_matrix_create(const ms__scene *sc, const double *unit,
                                   ms__newton_matrix **out);
void ms__newton_matrix_destroy(ms__newton_matrix *nm);

/* Forms and factorises J from the single-precision M (Mf) or, when Mf is
 * NULL, the double M, both 6np x 6np column-major, and the blocks of K.
 * MS_ERR_LINALG (said in msg) for a singular matrix. */
ms_status ms__newton_matrix_factor(ms__newton_matrix *nm, const float *Mf, const double *M,
                                   const ms__jacobian *K, double ch, char *msg);

/* du = J^-1 r with the last factorisation (in its precision). */
void ms__newton_matrix_solve(ms__newton_matrix *nm, const double *r, double *du);

#endif
