/* The mobility as one dense matrix assembled at freeze (mobility.h): the
 * fluid's ms__fluid_mobility_matrix, from the pair kernels for the unbounded
 * fluid at FORCES and TORQUES, column by column from unit solves otherwise.
 * apply is a matrix-vector product, the matrix forms are M itself and its
 * single-precision copy. */
#include "fluid_internal.h"
#include "lapack.h"
#include "mobility.h"
#include "workspace.h"

#include <stdlib.h>

typedef struct dense {
  ms__mobility base;
  ms_fluid *f;
  double *M; /* 6n x 6n column-major */
  float *Mf;
  ms__wksp wk;
} dense;

static void dense_destroy(ms__mobility *m) {
  dense *d = (dense *)m;
  ms__wksp_release(&d->wk);
  free(d);
}

static ms_status dense_freeze(ms__mobility *m, const double *pos) {
  dense *d = (dense *)m;
  ms_status st = ms__fluid_mobility_matrix(d->f, pos, d->M);
  if (st != MS_OK) ms__fail(m->msg, st, "%s", ms_fluid_last_error(d->f));
  return st;
}

static ms_status dense_apply(ms__mobility *m, const double *x, double *y) {
  dense *d = (dense *)m;
  const int n = (int)(6 * m->n), one = 1;
  const double alpha = 1.0, beta = 0.0;
  dgemv_("N", &n, &n, &alpha, d->M, &n, x, &one, &beta, y, &one);
  return MS_OK;
}

static ms_status dense_single(ms__mobility *m, const float **out) {
  dense *d = (dense *)m;
  const size_t lu = 6 * m->n;
  for (size_t k = 0; k < lu * lu; k++) d->Mf[k] = (float)d->M[k];
  *out = d->Mf;
  return MS_OK;
}

static ms_status dense_double(ms__mobility *m, const double **out) {
  *out = ((dense *)m)->M;
  return MS_OK;
}

static const ms__mobility_ops dense_ops = {"dense", dense_freeze, dense_apply,
                                           dense_single, dense_double, dense_destroy};

ms_status ms__mobility_dense_create(ms_fluid *f, ms__mobility **out) {
  *out = NULL;
  dense *d = calloc(1, sizeof *d);
  if (!d) return MS_ERR_NOMEM;
  const size_t lu = 6 * ms_fluid_n_particles(f);
  d->base.ops = &dense_ops;
  d->base.n = lu / 6;
  d->f = f;
  const ms__wksp_item items[] = {MS__WK(d->M, lu * lu), MS__WK(d->Mf, lu * lu)};
  if (ms__wksp_reserve(&d->wk, items, 2) != MS_OK) {
    free(d);
    return MS_ERR_NOMEM;
  }
  *out = &d->base;
  return MS_OK;
}
