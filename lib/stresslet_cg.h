/* The full level's stresslet solve of both periodic solvers
 * (docs/fcm_periodic.md, section 1 "Levels"): the stresslets that make
 * every particle's Xi-averaged strain vanish (16). In the orthonormal
 * coordinates of symmetric traceless tensors -E(S) is a symmetric positive
 * semi-definite M, so M x = E0 is solved by conjugate gradients,
 * preconditioned by the inverse self term (pre), warm-started from the S
 * passed in; each pass's V and Omega are accumulated with the CG
 * coefficients, so no final pass is needed. The solver's pass is a hook.
 * Internal. */
#ifndef MS_STRESSLET_CG_H
#define MS_STRESSLET_CG_H

#include "internal.h"

typedef struct ms__stresslet_cg {
  size_t n;
  double tol;                /* stop at ||r|| <= tol ||E0|| */
  int max_iter;
  const char *who;           /* the solver, for messages */
  const double *pre;         /* n: the preconditioner's weight per particle */
  double *x, *r, *z, *p, *q; /* 5n each: x the stresslet coordinates */
  double *va, *oa, *vt, *ot; /* 3n each: accumulated V, Omega; one pass's */
  /* q = M x (5n, coordinates) and that pass's V, Omega (vt, ot) */
  void (*mult)(void *ctx, const double *x, double *vt, double *ot, double *q);
  void *ctx;
  int iters;    /* of the last solve */
  double resid; /* its final relative residual */
} ms__stresslet_cg;

/* On entry r holds E0 (the coordinates of the strain from forces and
 * torques) and va, oa that pass's V and Omega; Sin (9n, row-major) the warm
 * start or NULL. On return x holds the stresslets' coordinates and va, oa
 * the velocities with them. MS_ERR_NOCONV (message naming who, the
 * iterations and the residual) after max_iter iterations or on a
 * breakdown. */
ms_status ms__stresslet_cg_solve(ms__stresslet_cg *c, const double *Sin, char *msg);

#endif
