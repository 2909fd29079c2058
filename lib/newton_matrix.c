/* The dense Newton matrix (newton_matrix.h). */
#include "newton_matrix.h"

#include "lapack.h"
#include "workspace.h"

#include <stdlib.h>
#include <string.h>

struct ms__newton_matrix {
  const ms__scene *sc;
  size_t nd;
  int unit_one;     /* every unit is 1: D = I, nothing to scale */
  int single;       /* the factorisation held is that of Jf */
  double *unit;     /* nd */
  double *J;        /* nd x nd */
  float *Jf, *rf;   /* nd x nd, nd */
  float *Kf;        /* the largest swimmer's block of K in single */
  int *ipiv;
  ms__wksp wk;
};

ms_status ms__newton_matrix_create(const ms__scene *sc, const double *unit,
                                   ms__newton_matrix **out) {
  *out = NULL;
  ms__newton_matrix *nm = calloc(1, sizeof *nm);
  if (!nm) return MS_ERR_NOMEM;
  const size_t nd = 6 * sc->np;
  size_t big = 0;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t m = 6 * (sc->first[g + 1] - sc->first[g]);
    if (m > big) big = m;
  }
  nm->sc = sc;
  nm->nd = nd;
  const ms__wksp_item items[] = {MS__WK(nm->unit, nd),   MS__WK(nm->J, nd * nd),
                                 MS__WK(nm->Jf, nd * nd), MS__WK(nm->rf, nd),
                                 MS__WK(nm->Kf, big * big), MS__WK(nm->ipiv, nd)};
  if (ms__wksp_reserve(&nm->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(nm);
    return MS_ERR_NOMEM;
  }
  memcpy(nm->unit, unit, nd * sizeof(double));
  nm->unit_one = 1;
  for (size_t i = 0; i < nd; i++) nm->unit_one &= unit[i] == 1.0;
  *out = nm;
  return MS_OK;
}

void ms__newton_matrix_destroy(ms__newton_matrix *nm) {
  if (!nm) return;
  ms__wksp_release(&nm->wk);
  free(nm);
}

static ms_status factor_single(ms__newton_matrix *nm, const float *Mf, const ms__jacobian *K,
                               double ch, char *msg) {
  const size_t nd = nm->nd;
  const ms__scene *sc = nm->sc;
  int n = (int)nd, info = 0;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t g0 = 6 * sc->first[g], m = 6 * sc->first[g + 1] - g0;
    const double *Kg = ms__jacobian_block(K, g);
    for (size_t k = 0; k < m * m; k++) nm->Kf[k] = (float)Kg[k];
    int mi = (int)m;
    float alpha = (float)-ch, beta = 0.0f;
    sgemm_("N", "N", &n, &mi, &mi, &alpha, Mf + g0 * nd, &n, nm->Kf, &mi, &beta, nm->Jf + g0 * nd,
           &n);
  }
  for (size_t c = 0; c < nd; c++) nm->Jf[c * nd + c] += 1.0f;
  if (!nm->unit_one)
    for (size_t c = 0; c < nd; c++)
      for (size_t r = 0; r < nd; r++) nm->Jf[c * nd + r] *= (float)(nm->unit[c] / nm->unit[r]);
  sgetrf_(&n, &n, nm->Jf, &n, nm->ipiv, &info);
  if (info != 0)
    return ms__fail(msg, MS_ERR_LINALG, "Newton matrix is singular (sgetrf info %d)", info);
  return MS_OK;
}

/* In double: column by column over the nonzeros of K (the links couple
 * neighbours only and the magnetic part acts on bead positions within a
 * swimmer, so K has a few dozen nonzeros per column). */
static ms_status factor_double(ms__newton_matrix *nm, const double *M, const ms__jacobian *K,
                               double ch, char *msg) {
  const size_t nd = nm->nd;
  const ms__scene *sc = nm->sc;
  int n = (int)nd, info = 0, one = 1;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t g0 = 6 * sc->first[g], m = 6 * sc->first[g + 1] - g0;
    const double *Kg = ms__jacobian_block(K, g);
    for (size_t c = g0; c < g0 + m; c++) {
      double *jc = nm->J + c * nd;
      const double *kc = Kg + (c - g0) * m;
      memset(jc, 0, nd * sizeof(double));
      for (size_t r = 0; r < m; r++) {
        if (kc[r] == 0.0) continue;
        double a = -ch * kc[r];
        daxpy_(&n, &a, M + (g0 + r) * nd, &one, jc, &one);
      }
      jc[c] += 1.0;
      if (!nm->unit_one)
        for (size_t r = 0; r < nd; r++) jc[r] *= nm->unit[c] / nm->unit[r];
    }
  }
  dgetrf_(&n, &n, nm->J, &n, nm->ipiv, &info);
  if (info != 0)
    return ms__fail(msg, MS_ERR_LINALG, "Newton matrix is singular (dgetrf info %d)", info);
  return MS_OK;
}

ms_status ms__newton_matrix_factor(ms__newton_matrix *nm, const float *Mf, const double *M,
                                   const ms__jacobian *K, double ch, char *msg) {
  nm->single = Mf != NULL;
  return Mf ? factor_single(nm, Mf, K, ch, msg) : factor_double(nm, M, K, ch, msg);
}

void ms__newton_matrix_solve(ms__newton_matrix *nm, const double *r, double *du) {
  const size_t nd = nm->nd;
  int n = (int)nd, one = 1, info = 0;
  /* the factorised matrix is D^-1 J D: solve for D^-1 du */
  if (nm->single) {
    for (size_t i = 0; i < nd; i++) nm->rf[i] = (float)(r[i] / nm->unit[i]);
    sgetrs_("N", &n, &one, nm->Jf, &n, nm->ipiv, nm->rf, &n, &info);
    for (size_t i = 0; i < nd; i++) du[i] = nm->rf[i] * nm->unit[i];
  } else {
    for (size_t i = 0; i < nd; i++) du[i] = r[i] / nm->unit[i];
    dgetrs_("N", &n, &one, nm->J, &n, nm->ipiv, du, &n, &info);
    for (size_t i = 0; i < nd; i++) du[i] *= nm->unit[i];
  }
}
