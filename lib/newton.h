/* A damped, modified Newton iteration for F(u) = 0 in n unknowns, with the
 * system handed in as three hooks: the residual, and the setup and solve of
 * the linear solver (a matrix J ~ dF/du, factorised or not; the iteration
 * does not know which), after CVODE's lsetup / lsolve split.
 *
 * From the start u0 the iteration sets J up at u0, then repeats
 *   du = J^-1 F(u);  u <- u - lambda du
 * with lambda = 1, 1/2, ... (8 tries) until |F| falls by the Armijo factor
 * (1 - 1e-4 lambda). It converges when an accepted lambda |du| (or a whole
 * |du| whose line search failed: the residual is at round-off) is below tol.
 * When the updates stop shrinking by the stall factor, when the line search
 * fails, or after max_iter iterations with one matrix, J is set up again at
 * the iterate (a rebuild, at most `rebuilds` times); then MS_ERR_NOCONV.
 * Norms are in the units of the unknowns: |du| = max_i |du_i| / unit_i,
 * |F| = (sum_i (F_i / unit_i)^2)^(1/2) (F's entries are increments, like u).
 *
 * The implicit stepper's hooks are in stepper_implicit.c (the residual of
 * BDF2, the dense Newton matrix of newton_matrix.c); a Krylov solve with a
 * block preconditioner would be another pair of setup / solve hooks. */
#ifndef MS_NEWTON_H
#define MS_NEWTON_H

#include "internal.h"

typedef struct ms__newton_sys {
  void *ctx;
  /* r = F(u). A failure during the line search counts as a rejected try. */
  ms_status (*residual)(void *ctx, const double *u, double *r);
  /* sets J up at u: the first time in a solve (rebuild = 0) or at a
   * stalled iterate (rebuild = 1, where the hook may work harder: a
   * fresher or more precise matrix) */
  ms_status (*setup)(void *ctx, const double *u, int rebuild);
  /* du = J^-1 r */
  void (*solve)(void *ctx, const double *r, double *du);
} ms__newton_sys;

typedef struct ms__newton_params {
  double tol;   /* on lambda |du|, in the units of the unknowns */
  int max_iter; /* iterations with one matrix before a rebuild */
  int rebuilds; /* rebuilds allowed in one solve */
  double stall; /* updates shrinking by less than this factor have stalled */
} ms__newton_params;

/* The stepper's stall factor and rebuilds (ms_stepper_params gives tol and
 * max_iter). */
#define MS__NEWTON_STALL 0.5
#define MS__NEWTON_REBUILDS 3

typedef struct ms__newton ms__newton;

/* n unknowns whose units are unit[0..n) (copied; > 0). MS_ERR_NOMEM. */
ms_status ms__newton_create(size_t n, const double *unit, ms__newton **out);
void ms__newton_destroy(ms__newton *nw);

/* Solves from the start in u (overwritten by the solution). MS_OK;
 * MS_ERR_NOCONV (nothing said: the caller knows the context); or the
 * status of a failed residual at u0 or of a failed setup (their hooks
 * explain). u is then the last iterate. */
ms_status ms__newton_solve(ms__newton *nw, const ms__newton_params *p, const ms__newton_sys *sys,
                           double *u);

/* Statistics of the last solve: iterations (linear solves) and rebuilds. */
int ms__newton_iterations(const ms__newton *nw);
int ms__newton_rebuilds(const ms__newton *nw);

/* max_i |a_i - b_i| / unit_i (NaN wins): the update norm of a - b. */
double ms__newton_distance(const ms__newton *nw, const double *a, const double *b);

#endif
