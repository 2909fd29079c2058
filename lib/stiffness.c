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

#include <string.h>

ms_status ms_stepper_stiffness(ms_stepper *s, double *rate, double *imag_ratio) {
  if (!s || !rate) return MS_ERR_NULL;
  if (s->swarm)
    return ms__fail(s->msg, MS_ERR_STATE,
                    "ms_stepper_stiffness: not available on the clustered path");
  const ms__stepper_scene *sc = &s->scene;
  const size_t nd = sc->ndof, np = sc->np;
  int n = (int)nd, lwork = -1, info = 0;
  double q;
  dgeev_("N", "N", &n, NULL, &n, NULL, NULL, NULL, &n, NULL, &n, &q, &lwork, &info);
  lwork = info == 0 && q > 8.0 * nd ? (int)q : (int)(8 * nd);
  /* workspace of its own: this diagnostic runs rarely, and its Jacobian
   * leaves the stepper's cached one untouched */
  double *M, *K, *A, *wr, *wi, *work, *pos, *axes, *u0;
  const ms__wksp_item items[] = {MS__WK(M, nd * nd), MS__WK(K, nd * nd),  MS__WK(A, nd * nd),
                                 MS__WK(wr, nd),     MS__WK(wi, nd),      MS__WK(work, (size_t)lwork),
                                 MS__WK(pos, 3 * np), MS__WK(axes, 9 * np), MS__WK(u0, nd)};
  ms__wksp wk;
  if (ms__wksp_reserve(&wk, items, sizeof items / sizeof items[0]) != MS_OK) return MS_ERR_NOMEM;
  ms__jacobian *jac = NULL;
  ms_status st = ms__jacobian_create(&sc->sc, sc->penalty, s->rhs.mag, s->rhs.mag_solo, &jac);
  if (st == MS_OK) {
    st = ms__fluid_mobility_matrix(sc->fluid, s->st.pos, M);
    if (st != MS_OK) ms__fail(s->msg, st, "mobility: %s", ms_fluid_last_error(sc->fluid));
  }
  if (st == MS_OK) {
    /* the force Jacobian at the state itself (the trial state of u = 0); the
     * dipole solves move their warm starts, which are put back */
    double H[3];
    ms__stepper_snapshot(s);
    ms__state_trial(&s->st, np, u0, 1.0, pos, axes);
    ms__jacobian_links(jac, pos, axes);
    st = ms_field_eval(sc->field, s->st.t, H);
    if (st != MS_OK)
      ms__fail(s->msg, st, "field evaluation at t = %.17g failed", s->st.t);
    else
      st = ms__jacobian_magnetic(jac, pos, H, sc->mu0, s->msg);
    if (st == MS_OK) ms__jacobian_add_magnetic(jac);
    ms__stepper_put_back(s);
  }
  if (st == MS_OK) {
    double one = 1.0, zero = 0.0;
    ms__jacobian_dense(jac, K);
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
  ms__jacobian_destroy(jac);
  ms__wksp_release(&wk);
  return st;
}
