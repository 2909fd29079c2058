/* The stiffest rate of a scene: the eigenvalue of largest magnitude of the
 * linearised dynamics d(V, Omega)/du = M K at the current state (M the
 * effective FCM mobility, K the force Jacobian of the links and the dipoles).
 * It sets the explicit scheme's step limit: the paper's scheme is stable for
 * h lambda in (-4/3, 0) on the negative real axis (its characteristic
 * polynomial 3 r^2 - 4 (1 + z) r + (1 + 2 z) has the root r = -1 at
 * z = -4/3). */
#include "fluid_internal.h"
#include "lapack.h"
#include "stepper_internal.h"

#include <stdlib.h>
#include <string.h>

ms_status ms_stepper_stiffness(ms_stepper *s, double *rate, double *imag_ratio) {
  if (!s || !rate) return MS_ERR_NULL;
  size_t nd = s->ndof;
  int n = (int)nd, lwork = -1, info = 0;
  double q;
  dgeev_("N", "N", &n, NULL, &n, NULL, NULL, NULL, &n, NULL, &n, &q, &lwork, &info);
  lwork = info == 0 && q > 8.0 * nd ? (int)q : (int)(8 * nd);
  /* workspace of its own: this diagnostic runs rarely and the explicit
   * method keeps no dense matrices (K and kmag zeroed: the Jacobians write
   * only the swimmers' own blocks) */
  double *M = malloc(nd * nd * sizeof(double)), *K = calloc(nd * nd, sizeof(double));
  double *A = malloc(nd * nd * sizeof(double)), *wr = malloc(nd * sizeof(double));
  double *wi = malloc(nd * sizeof(double)), *work = malloc((size_t)lwork * sizeof(double));
  double *keepK = s->K, *keepKmag = s->Kmag, *kmag = calloc(nd * nd, sizeof(double));
  ms_status st = MS_ERR_NOMEM;
  if (M && K && A && wr && wi && work && kmag) {
    st = ms__fluid_mobility_matrix(s->fluid, s->pos, M);
    if (st != MS_OK) ms__fail(s->msg, st, "mobility: %s", ms_fluid_last_error(s->fluid));
  }
  if (st == MS_OK) {
    /* the force Jacobian at u = 0 into our own buffers, leaving the
     * stepper's cached magnetic Jacobian untouched */
    ms__stepper_snapshot(s, s->snapshot, 0); /* the flags and the dipoles' warm starts */
    s->K = K;
    s->Kmag = kmag;
    memset(s->pred, 0, nd * sizeof(double));
    st = ms__implicit_force_jacobian(s, s->t, s->pred);
    s->K = keepK;
    s->Kmag = keepKmag;
    ms__stepper_put_back(s);
  }
  if (st == MS_OK) {
    double one = 1.0, zero = 0.0;
    dgemm_("N", "N", &n, &n, &n, &one, M, &n, K, &n, &zero, A, &n);
    dgeev_("N", "N", &n, A, &n, wr, wi, NULL, &n, NULL, &n, work, &lwork, &info);
    if (info != 0) {
      st = ms__fail(s->msg, MS_ERR_LINALG, "eigenvalues did not converge (dgeev info %d)", info);
    } else {
      double best = 0.0, bi = 0.0;
      for (size_t i = 0; i < nd; i++) {
        double m = hypot(wr[i], wi[i]);
        if (m > best) {
          best = m;
          bi = fabs(wi[i]) / m;
        }
      }
      *rate = best;
      if (imag_ratio) *imag_ratio = bi;
    }
  }
  free(M);
  free(K);
  free(A);
  free(wr);
  free(wi);
  free(work);
  free(kmag);
  return st;
}
