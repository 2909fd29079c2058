/* Conjugate gradients for the periodic solvers' stresslets (stresslet_cg.h). */
#include "stresslet_cg.h"

#include "fcm_kernels.h"

#include <string.h>

static void precondition(const ms__stresslet_cg *c) {
  for (size_t i = 0; i < c->n; i++)
    for (int a = 0; a < 5; a++) c->z[5 * i + a] = c->pre[i] * c->r[5 * i + a];
}

ms_status ms__stresslet_cg_solve(ms__stresslet_cg *c, const double *Sin, char *msg) {
  const size_t n = c->n, n5 = 5 * n, n3 = 3 * n;
  double *x = c->x, *r = c->r, *p = c->p, *q = c->q;
  double bnorm = sqrt(ms__dot(n5, r, r));
  c->iters = 0;
  c->resid = 0;
  if (bnorm == 0) { /* nothing drives a strain: S = 0 exactly */
    memset(x, 0, n5 * sizeof(double));
    return MS_OK;
  }
  int warm = 0;
  if (Sin) {
    for (size_t i = 0; i < n; i++) ms__fcm_sym_to5(Sin + 9 * i, x + 5 * i);
    for (size_t k = 0; k < n5; k++) warm |= x[k] != 0;
  }
  if (warm) {
    c->mult(c->ctx, x, c->vt, c->ot, q);
    for (size_t k = 0; k < n5; k++) r[k] -= q[k];
    for (size_t k = 0; k < n3; k++) {
      c->va[k] += c->vt[k];
      c->oa[k] += c->ot[k];
    }
  } else {
    memset(x, 0, n5 * sizeof(double));
  }
  precondition(c);
  memcpy(p, c->z, n5 * sizeof(double));
  double rz = ms__dot(n5, r, c->z), rn = sqrt(ms__dot(n5, r, r));
  int it = 0;
  while (rn > c->tol * bnorm) {
    if (it >= c->max_iter) {
      c->iters = it;
      c->resid = rn / bnorm;
      return ms__fail(msg, MS_ERR_NOCONV,
                      "%s: stresslet CG stopped after %d iterations at relative residual %.3g > "
                      "stresslet_tol %.3g",
                      c->who, it, rn / bnorm, c->tol);
    }
    c->mult(c->ctx, p, c->vt, c->ot, q);
    double pq = ms__dot(n5, p, q);
    if (!(pq > 0)) {
      c->iters = it;
      c->resid = rn / bnorm;
      return ms__fail(msg, MS_ERR_NOCONV,
                      "%s: stresslet CG broke down (p.Mp = %.3g) after %d iterations at "
                      "relative residual %.3g (coincident particles?)",
                      c->who, pq, it, rn / bnorm);
    }
    double alpha = rz / pq;
    for (size_t k = 0; k < n5; k++) {
      x[k] += alpha * p[k];
      r[k] -= alpha * q[k];
    }
    for (size_t k = 0; k < n3; k++) {
      c->va[k] += alpha * c->vt[k];
      c->oa[k] += alpha * c->ot[k];
    }
    precondition(c);
    double rzn = ms__dot(n5, r, c->z), beta = rzn / rz;
    rz = rzn;
    for (size_t k = 0; k < n5; k++) p[k] = c->z[k] + beta * p[k];
    rn = sqrt(ms__dot(n5, r, r));
    it++;
  }
  c->iters = it;
  c->resid = rn / bnorm;
  return MS_OK;
}
