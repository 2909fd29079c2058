/* Far-field multipole analysis: the effective force dipole (A1), its split
 * (A2)-(A3), the leading-order flow (A4) and the predictions (27)-(30) of
 * Keaveny & Maxey (2008); a compensated running mean for period averages.
 * Derivations and sign checks: docs/farfield.md. */
#include <magswim/farfield.h>

#include "internal.h"

#include <float.h>
#include <stdint.h>


/* G_kk / 3, summed as thirds so that a trace of large entries cannot
 * overflow before it is divided. */
static double third_trace(const double G[9]) {
  return G[0] / 3.0 + G[4] / 3.0 + G[8] / 3.0;
}

/* The symmetric traceless part (A2); halves taken before the sum for the
 * same reason. */
static void sym_traceless(const double G[9], double S[9]) {
  double t3 = third_trace(G);
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      S[3 * i + j] = 0.5 * G[3 * i + j] + 0.5 * G[3 * j + i];
    }
    S[4 * i] -= t3;
  }
}

/* The antisymmetric part (A3). */
static void antisym(const double G[9], double A[9]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      A[3 * i + j] = 0.5 * G[3 * i + j] - 0.5 * G[3 * j + i];
    }
  }
}

/* Adds A(tau)_ij = (1/2) eps_ijk tau_k (the paper, after eq. 15) to G. */
static void add_rotlet(const double tau[3], double G[9]) {
  G[1] += 0.5 * tau[2]; /* (1,2): eps_123 = +1 */
  G[3] -= 0.5 * tau[2];
  G[5] += 0.5 * tau[0]; /* (2,3): eps_231 = +1 */
  G[7] -= 0.5 * tau[0];
  G[6] += 0.5 * tau[1]; /* (3,1): eps_312 = +1 */
  G[2] -= 0.5 * tau[1];
}

ms_status ms_farfield_dipole(const double *stresslet, const double torque[3], double G[9]) {
  if (!torque || !G) return MS_ERR_NULL;
  if (!ms__finite3(torque) || (stresslet && !ms__all_finite(stresslet, 9))) return MS_ERR_NONFINITE;
  double out[9] = {0};
  if (stresslet) sym_traceless(stresslet, out);
  add_rotlet(torque, out);
  if (!ms__all_finite(out, 9)) return MS_ERR_NONFINITE;
  for (int k = 0; k < 9; k++) G[k] = out[k];
  return MS_OK;
}

ms_status ms_farfield_total(size_t n, const double *pos, const double *force,
                            const double *torque, const double *stresslet,
                            const double yref[3], double GT[9], double ftot[3]) {
  if (!pos || !force || !yref || !GT) return MS_ERR_NULL;
  if (n == 0 || n > SIZE_MAX / 9) return MS_ERR_INVALID;
  if (!ms__finite3(yref)) return MS_ERR_NONFINITE;
  double G[9] = {0}, F[3] = {0};
  for (size_t p = 0; p < n; p++) {
    const double *Y = pos + 3 * p, *Fp = force + 3 * p;
    if (!ms__finite3(Y) || !ms__finite3(Fp)) return MS_ERR_NONFINITE;
    /* (A1): the force moved from Y_n to Y_ref leaves the dipole F (Y_ref - Y_n). */
    double d[3] = {yref[0] - Y[0], yref[1] - Y[1], yref[2] - Y[2]};
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 3; j++) G[3 * i + j] += Fp[i] * d[j];
      F[i] += Fp[i];
    }
    if (torque) {
      const double *tau = torque + 3 * p;
      if (!ms__finite3(tau)) return MS_ERR_NONFINITE;
      add_rotlet(tau, G);
    }
    if (stresslet) {
      const double *Sp = stresslet + 9 * p;
      if (!ms__all_finite(Sp, 9)) return MS_ERR_NONFINITE;
      double S[9];
      sym_traceless(Sp, S);
      for (int k = 0; k < 9; k++) G[k] += S[k];
    }
  }
  if (!ms__all_finite(G, 9) || !ms__finite3(F)) return MS_ERR_NONFINITE;
  for (int k = 0; k < 9; k++) GT[k] = G[k];
  if (ftot) {
    for (int i = 0; i < 3; i++) ftot[i] = F[i];
  }
  return MS_OK;
}

ms_status ms_farfield_split(const double G[9], double GS[9], double GA[9], double *trace) {
  if (!G || !GS || !GA) return MS_ERR_NULL;
  if (!ms__all_finite(G, 9)) return MS_ERR_NONFINITE;
  double S[9], A[9];
  sym_traceless(G, S);
  antisym(G, A);
  double tr = 3.0 * third_trace(G);
  if (!ms__all_finite(S, 9) || !isfinite(tr)) return MS_ERR_NONFINITE;
  for (int k = 0; k < 9; k++) {
    GS[k] = S[k];
    GA[k] = A[k];
  }
  if (trace) *trace = tr;
  return MS_OK;
}

ms_status ms_farfield_torque(const double G[9], double T[3]) {
  if (!G || !T) return MS_ERR_NULL;
  if (!ms__all_finite(G, 9)) return MS_ERR_NONFINITE;
  /* T_k = eps_kij G_ij inverts G^A_ij = (1/2) eps_ijk T_k. */
  double t[3] = {G[5] - G[7], G[6] - G[2], G[1] - G[3]};
  if (!ms__finite3(t)) return MS_ERR_NONFINITE;
  for (int k = 0; k < 3; k++) T[k] = t[k];
  return MS_OK;
}

/* Divides b by 8 pi eta r^2 one factor at a time: a zero b stays zero and
 * no intermediate overflows before the result itself would. */
static double over_8pi_eta_r2(double b, double eta, double r) {
  return b / (8.0 * M_PI) / eta / r / r;
}

static int eta_ok(double eta, ms_status *st) {
  if (!isfinite(eta)) {
    *st = MS_ERR_NONFINITE;
    return 0;
  }
  if (!(eta > 0)) {
    *st = MS_ERR_INVALID;
    return 0;
  }
  return 1;
}

ms_status ms_farfield_flow(const double GS[9], const double GA[9], double eta,
                           const double x[3], double v[3]) {
  if (!GS || !GA || !x || !v) return MS_ERR_NULL;
  ms_status st = MS_OK;
  if (!ms__all_finite(GS, 9) || !ms__all_finite(GA, 9) || !ms__finite3(x)) return MS_ERR_NONFINITE;
  if (!eta_ok(eta, &st)) return st;
  /* r and the direction from x scaled by its largest component: no
   * overflow of x.x for large x, no underflow for tiny x. */
  double m = fmax(fabs(x[0]), fmax(fabs(x[1]), fabs(x[2])));
  if (m == 0.0) return MS_ERR_INVALID;
  double u[3] = {x[0] / m, x[1] / m, x[2] / m};
  double s = ms__norm3(u);
  double e[3] = {u[0] / s, u[1] / s, u[2] / s};
  double r = m * s;
  double S[9], A[9];
  sym_traceless(GS, S);
  antisym(GA, A);
  if (!ms__all_finite(S, 9) || !ms__all_finite(A, 9)) return MS_ERR_NONFINITE;
  /* (A4) with x = r e: v_i = (-2 A_ij e_j - 3 e_i (e.S.e)) / (8 pi eta r^2). */
  double Se[3];
  for (int i = 0; i < 3; i++) Se[i] = S[3 * i] * e[0] + S[3 * i + 1] * e[1] + S[3 * i + 2] * e[2];
  double eSe = ms__dot3(e, Se);
  double out[3];
  for (int i = 0; i < 3; i++) {
    double Ae = A[3 * i] * e[0] + A[3 * i + 1] * e[1] + A[3 * i + 2] * e[2];
    out[i] = over_8pi_eta_r2(-2.0 * Ae - 3.0 * e[i] * eSe, eta, r);
  }
  if (!ms__finite3(out)) return MS_ERR_NONFINITE;
  for (int i = 0; i < 3; i++) v[i] = out[i];
  return MS_OK;
}

/* Shared checks of (27)-(30): tensor, eta and the separation. */
static ms_status prediction_args(const double G[9], double eta, double h, const double *v) {
  if (!G || !v) return MS_ERR_NULL;
  if (!ms__all_finite(G, 9) || !isfinite(h)) return MS_ERR_NONFINITE;
  ms_status st = MS_OK;
  if (!eta_ok(eta, &st)) return st;
  if (!(h > 0)) return MS_ERR_INVALID;
  return MS_OK;
}

static ms_status put(double value, double *v) {
  if (!isfinite(value)) return MS_ERR_NONFINITE;
  *v = value;
  return MS_OK;
}

ms_status ms_farfield_repulsion(const double GS[9], double eta, double h, double *v) {
  ms_status st = prediction_args(GS, eta, h, v);
  if (st != MS_OK) return st;
  /* (27)/(28): -3 <G^S_33> / (8 pi eta h^2). */
  double S33 = GS[8] - third_trace(GS);
  return put(over_8pi_eta_r2(-3.0 * S33, eta, h), v);
}

ms_status ms_farfield_precession(const double GA[9], double eta, double h, double *v) {
  ms_status st = prediction_args(GA, eta, h, v);
  if (st != MS_OK) return st;
  /* (29): -2 <G^A_23> / (8 pi eta h^2). */
  double A23 = 0.5 * GA[5] - 0.5 * GA[7];
  return put(over_8pi_eta_r2(-2.0 * A23, eta, h), v);
}

ms_status ms_farfield_consecutive(const double GS[9], double eta, double d, double *v) {
  ms_status st = prediction_args(GS, eta, d, v);
  if (st != MS_OK) return st;
  /* (30), with the paper's h read as d: -3 <G^S_11> / (8 pi eta d^2). */
  double S11 = GS[0] - third_trace(GS);
  return put(over_8pi_eta_r2(-3.0 * S11, eta, d), v);
}

/* ---- running mean ---- */

/* Neumaier's compensated addition: s + c carries the sum to about one
 * rounding, whatever the number of terms. */
static void comp_add(double *s, double *c, double x) {
  double t = *s + x;
  if (fabs(*s) >= fabs(x)) {
    *c += (*s - t) + x;
  } else {
    *c += (x - t) + *s;
  }
  *s = t;
}

static int mean_finite(const ms_farfield_mean *m) {
  return ms__all_finite(m->sum, 9) && ms__all_finite(m->sum_comp, 9) && isfinite(m->weight) &&
         isfinite(m->weight_comp);
}

static int mode_known(ms_farfield_mean_mode mode) {
  return mode == MS_FARFIELD_MEAN_EMPTY || mode == MS_FARFIELD_MEAN_WEIGHTED ||
         mode == MS_FARFIELD_MEAN_TRAPEZOID;
}

ms_status ms_farfield_mean_reset(ms_farfield_mean *m) {
  if (!m) return MS_ERR_NULL;
  *m = (ms_farfield_mean){0};
  m->mode = MS_FARFIELD_MEAN_EMPTY;
  return MS_OK;
}

ms_status ms_farfield_mean_add(ms_farfield_mean *m, const double X[9], double w) {
  if (!m || !X) return MS_ERR_NULL;
  if (!mode_known(m->mode) || m->mode == MS_FARFIELD_MEAN_TRAPEZOID) return MS_ERR_STATE;
  if (!ms__all_finite(X, 9) || !isfinite(w)) return MS_ERR_NONFINITE;
  if (!(w >= 0)) return MS_ERR_INVALID;
  ms_farfield_mean next = *m; /* committed only if every sum stays finite */
  for (int k = 0; k < 9; k++) comp_add(&next.sum[k], &next.sum_comp[k], w * X[k]);
  comp_add(&next.weight, &next.weight_comp, w);
  if (!mean_finite(&next)) return MS_ERR_NONFINITE;
  next.count++;
  next.mode = MS_FARFIELD_MEAN_WEIGHTED;
  *m = next;
  return MS_OK;
}

ms_status ms_farfield_mean_add_trapezoid(ms_farfield_mean *m, double t, const double X[9]) {
  if (!m || !X) return MS_ERR_NULL;
  if (!mode_known(m->mode) || m->mode == MS_FARFIELD_MEAN_WEIGHTED) return MS_ERR_STATE;
  if (!ms__all_finite(X, 9) || !isfinite(t)) return MS_ERR_NONFINITE;
  ms_farfield_mean next = *m;
  if (m->mode == MS_FARFIELD_MEAN_TRAPEZOID) {
    if (!(t > m->t_last)) return MS_ERR_INVALID;
    double dt = t - m->t_last;
    if (!isfinite(dt)) return MS_ERR_NONFINITE;
    double half = 0.5 * dt;
    for (int k = 0; k < 9; k++) {
      comp_add(&next.sum[k], &next.sum_comp[k], half * m->x_last[k]);
      comp_add(&next.sum[k], &next.sum_comp[k], half * X[k]);
    }
    comp_add(&next.weight, &next.weight_comp, dt);
    if (!mean_finite(&next)) return MS_ERR_NONFINITE;
  }
  next.mode = MS_FARFIELD_MEAN_TRAPEZOID;
  next.t_last = t;
  for (int k = 0; k < 9; k++) next.x_last[k] = X[k];
  next.count++;
  *m = next;
  return MS_OK;
}

ms_status ms_farfield_mean_get(const ms_farfield_mean *m, double mean[9], double *weight) {
  if (!m || !mean) return MS_ERR_NULL;
  if (!mode_known(m->mode)) return MS_ERR_STATE;
  double W = m->weight + m->weight_comp;
  if (!isfinite(W) || !(W > 0)) return MS_ERR_STATE;
  double out[9];
  for (int k = 0; k < 9; k++) out[k] = (m->sum[k] + m->sum_comp[k]) / W;
  if (!ms__all_finite(out, 9)) return MS_ERR_NONFINITE;
  for (int k = 0; k < 9; k++) mean[k] = out[k];
  if (weight) *weight = W;
  return MS_OK;
}
