/* The unbounded full-level mobility kept split (mobility.h): at freeze,
 * M_UU, M_SU and the Cholesky factor of M_SS of the configuration; then
 *   y = M x = M_UU x - M_US M_SS^-1 M_SU x   exactly, in O(n^2) (eq. 16 solved
 *                                            for the stresslets, then 17-18),
 * and the O(n^3) elimination M_US M_SS^-1 M_SU only when a Newton matrix
 * needs M itself: in single precision for the single-precision one (about
 * 1e-7 relative, as the Newton matrix is anyway), in double otherwise, after
 * which M holds the whole mobility and apply uses it.
 * The matrices are this object's own, so solves of the fluid in between do
 * not disturb them. */
#include "fluid_internal.h"
#include "lapack.h"
#include "mobility.h"
#include "workspace.h"

#include <stdlib.h>
#include <string.h>

typedef struct split {
  ms__mobility base;
  const ms__unbounded *u; /* the fluid's backend: widths, self terms, viscosity */
  int whole;              /* M holds the whole mobility (after matrix_double) */
  double *M;              /* 6n x 6n: M_UU, or the whole M */
  double *D, *W, *b;      /* L of M_SS (5n x 5n), M_SU (5n x 6n), 5n scratch */
  float *Mf, *Df, *Wf;    /* single copies for matrix_single */
  ms__wksp wk;
} split;

static void split_destroy(ms__mobility *m) {
  split *s = (split *)m;
  ms__wksp_release(&s->wk);
  free(s);
}

static ms_status split_freeze(ms__mobility *m, const double *pos) {
  split *s = (split *)m;
  size_t k = ms__first_nonfinite(pos, 3 * m->n);
  if (k < 3 * m->n)
    return ms__fail(m->msg, MS_ERR_NONFINITE,
                    "position of particle %zu (component %zu) is not finite", k / 3, k % 3);
  s->whole = 0;
  ms__unbounded_assemble_full(s->u, pos, s->M, s->D, s->W);
  return ms__unbounded_factor(s->u, s->D, m->msg);
}

static ms_status split_apply(ms__mobility *m, const double *x, double *y) {
  split *s = (split *)m;
  const int ls = (int)(5 * m->n), lu = (int)(6 * m->n), one = 1;
  const double pone = 1.0, mone = -1.0, zero = 0.0;
  if (s->whole) {
    dgemv_("N", &lu, &lu, &pone, s->M, &lu, x, &one, &zero, y, &one);
    return MS_OK;
  }
  /* M_UU is symmetric: one triangle read (the residual streams these
   * matrices once per Newton iteration, so memory traffic is its cost) */
  dsymv_("U", &lu, &pone, s->M, &lu, x, &one, &zero, y, &one);
  dgemv_("N", &ls, &lu, &pone, s->W, &ls, x, &one, &zero, s->b, &one);
  dtrsv_("L", "N", "N", &ls, s->D, &ls, s->b, &one);
  dtrsv_("L", "T", "N", &ls, s->D, &ls, s->b, &one);
  dgemv_("T", &ls, &lu, &mone, s->W, &ls, s->b, &one, &pone, y, &one);
  return MS_OK;
}

static ms_status split_single(ms__mobility *m, const float **out) {
  split *s = (split *)m;
  const size_t ls = 5 * m->n, lu = 6 * m->n;
  *out = s->Mf;
  if (s->whole) {
    for (size_t k = 0; k < lu * lu; k++) s->Mf[k] = (float)s->M[k];
    return MS_OK;
  }
  for (size_t c = 0; c < ls; c++)
    for (size_t r = c; r < ls; r++) s->Df[r + ls * c] = (float)s->D[r + ls * c];
  for (size_t k = 0; k < ls * lu; k++) s->Wf[k] = (float)s->W[k];
  for (size_t c = 0; c < lu; c++) /* the upper triangle: ssyrk reads it, the mirror fills the rest */
    for (size_t r = 0; r <= c; r++) s->Mf[r + lu * c] = (float)s->M[r + lu * c];
  const int lsi = (int)ls, lui = (int)lu;
  const float pone = 1.0f, mone = -1.0f;
  /* Wf <- L^-1 M_SU, then Mf <- M_UU - Wf^T Wf (upper), mirrored */
  strsm_("L", "L", "N", "N", &lsi, &lui, &pone, s->Df, &lsi, s->Wf, &lsi);
  ssyrk_("U", "T", &lui, &lsi, &mone, s->Wf, &lsi, &pone, s->Mf, &lui);
  for (size_t c = 0; c < lu; c++)
    for (size_t r = c + 1; r < lu; r++) s->Mf[r + lu * c] = s->Mf[c + lu * r];
  for (size_t k = 0; k < lu * lu; k++)
    if (!isfinite(s->Mf[k]))
      return ms__fail(m->msg, MS_ERR_NONFINITE, "single-precision mobility: entry %zu not finite", k);
  return MS_OK;
}

static ms_status split_double(ms__mobility *m, const double **out) {
  split *s = (split *)m;
  const size_t lu = 6 * m->n;
  *out = s->M;
  if (s->whole) return MS_OK;
  s->whole = 1;
  ms__unbounded_eliminate(s->u, s->D, s->W, s->M);
  size_t k = ms__first_nonfinite(s->M, lu * lu);
  if (k < lu * lu)
    return ms__fail(m->msg, MS_ERR_NONFINITE, "mobility matrix: entry %zu not finite", k);
  return MS_OK;
}

static const ms__mobility_ops split_ops = {"unbounded full level, split", split_freeze,
                                           split_apply,  split_single,
                                           split_double, split_destroy};

ms_status ms__mobility_split_create(ms_fluid *f, ms__mobility **out) {
  *out = NULL;
  ms_fluid_params p;
  ms_fluid_get_params(f, &p);
  const ms__unbounded *u = ms__fluid_unbounded(f);
  if (!u || p.backend != MS_FLUID_UNBOUNDED || p.level != MS_FCM_FULL) return MS_ERR_STATE;
  split *s = calloc(1, sizeof *s);
  if (!s) return MS_ERR_NOMEM;
  const size_t n = ms_fluid_n_particles(f), ls = 5 * n, lu = 6 * n;
  s->base.ops = &split_ops;
  s->base.n = n;
  s->u = u;
  const ms__wksp_item items[] = {MS__WK(s->M, lu * lu),  MS__WK(s->D, ls * ls),
                                 MS__WK(s->W, ls * lu),  MS__WK(s->b, ls),
                                 MS__WK(s->Mf, lu * lu), MS__WK(s->Df, ls * ls),
                                 MS__WK(s->Wf, ls * lu)};
  if (ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(s);
    return MS_ERR_NOMEM;
  }
  *out = &s->base;
  return MS_OK;
}
