/* Linearised elastic links between beads: the paper's eqs. (6)-(11) in the
 * form docs/model.md#links works out, their exact Jacobian, and diagnostics.
 * docs/elastica.md derives every formula used here.
 *
 * A link runs from particle i (frame t0, p0, q0, radius a_i) at s = 0 to
 * particle j (frame t1, p1, q1, radius a_j) at s = l. Everything is written
 * in components along particle i's frame, so that the force is *defined* as
 * F = lambda1 t0 + lambda2 p0 + lambda3 q0 and the torque on i as
 * c1 t0 + c2 p0 + c3 q0; for an orthonormal right-handed frame this is the
 * same as the t0 x F form of (10), and the Jacobian below is then exact for
 * the forces computed here whatever the frames' defect. */
#include "elastica.h"

#include <math.h>

/* Shear stiffness: the p0 and q0 parts of (9), with the shapes that (7)-(8)
 * give once the lambda1 terms are dropped, fix lambda2,3 = 12 kappa/l^3 x
 * (lateral offset of the gap less what the end rotation accounts for). */
static inline double shear_stiffness(const ms__link *lk, double il) {
  return 12.0 * lk->kappa * il * il * il; /* il = 1/l; the same rounding everywhere */
}

/* k = 2 x 12 kappa / l^3. Two requirements bound it from both sides:
 * - length: the stretch is D.t0 - l = lambda1 / k, so the relative length
 *   error is |lambda1| / (k l) = |lambda1| l^2 / (24 kappa). The paper's
 *   chain (Mn = 10, N = 15) is compressed by its own dipoles to
 *   |lambda1| l^2 / kappa ~ 4.2e-3 (8.3e-3 at the field's peak magnitude,
 *   test_elastica.c: test_tension_estimate), i.e. 1.7e-4 to 3.5e-4 here:
 *   below the paper's 1e-3 with a margin of 3.
 * - explicit stability: the axial mode of a link relaxes at k times the
 *   relative axial mobility, 2/(6 pi eta a) for free beads; the shear modes
 *   at 12 kappa/l^3 times 2/(6 pi eta a) + 2 (a + l/2)^2 / (8 pi eta a^3)
 *   (translation plus the rotation that shear drags along). With this k the
 *   two rates are within 5% of each other at l = 0.2a, and hydrodynamic
 *   coupling lowers the relative axial mobility of touching neighbours more
 *   than the lateral one, so the penalty does not set the step limit; a
 *   much stiffer penalty would lower it in proportion. */
double ms__elastica_default_penalty(const ms__link *link) {
  if (!link) return 0.0; /* rejected by ms__elastica_validate */
  return 2.0 * shear_stiffness(link, 1.0 / link->length);
}

/* Everything one link's generalised force needs; the Jacobian reuses it. */
typedef struct link_eval {
  const double *e0[3]; /* t0, p0, q0 of particle i */
  const double *e1[3]; /* t1, p1, q1 of particle j */
  double ai, aj;
  double r[3];   /* Y_j - Y_i */
  double Dh[3];  /* Y_j - Y_i - a_j t1 = D + a_i t0 */
  double D[3];   /* gap vector, left side of (9) */
  double th[3];  /* relative rotation vector theta */
  double d[3];   /* D.t0, D.p0, D.q0 */
  double ang[3]; /* end Euler angles Psi_l = theta.t0, Theta_l = theta.p0, Phi_l = theta.q0 */
  double lam[3]; /* lambda1 (tension), lambda2, lambda3 (shear): F in frame i */
  double c[3];   /* torque on i in frame i */
  double F[3];   /* force of the link on i, (10) */
  double ti[3];  /* torque on i about its centre, (10) */
  double tj[3];  /* torque on j about its centre, (10) */
  double il;     /* 1 / l */
} link_eval;

/* kp points at the tension penalty, NULL for the default (one division per
 * link, 1/l, serves everything). */
static inline void eval_link(const ms__link *lk, const double *kp, const double *pos,
                             const double *axes, const double *radius, link_eval *e) {
  const double *yi = pos + 3 * lk->i, *yj = pos + 3 * lk->j;
  const double *fi = axes + 9 * lk->i, *fj = axes + 9 * lk->j;
  for (int m = 0; m < 3; m++) {
    e->e0[m] = fi + 3 * m;
    e->e1[m] = fj + 3 * m;
  }
  const double *t0 = fi, *t1 = fj;
  double ai = radius[lk->i], aj = radius[lk->j];
  e->ai = ai;
  e->aj = aj;
  for (int c = 0; c < 3; c++) {
    e->r[c] = yj[c] - yi[c];
    e->Dh[c] = e->r[c] - aj * t1[c];
    e->D[c] = e->Dh[c] - ai * t0[c]; /* (9), left side */
  }
  /* theta = 1/2 (t0 x t1 + p0 x p1 + q0 x q1) = sin(angle) x axis of the
   * rotation taking frame i to frame j: first order in the angle, like the
   * linearised beam it feeds, and polynomial in the axes (no branch, no
   * series, an exact Jacobian everywhere); see docs/elastica.md. */
  double a[3], b[3], q[3];
  ms__cross3(fi, fj, a);
  ms__cross3(fi + 3, fj + 3, b);
  ms__cross3(fi + 6, fj + 6, q);
  for (int c = 0; c < 3; c++) e->th[c] = 0.5 * (a[c] + b[c] + q[c]);
  for (int m = 0; m < 3; m++) {
    e->d[m] = ms__dot3(e->D, e->e0[m]);
    e->ang[m] = ms__dot3(e->th, e->e0[m]);
  }
  double l = lk->length, il = 1.0 / l, hl = 0.5 * l;
  double K = shear_stiffness(lk, il);
  double k = kp ? *kp : 2.0 * K;
  e->il = il;
  /* Tension by the penalty scheme (Sec. II C), shear in closed form from
   * the p0, q0 parts of (9) with (7)-(8) solved without their lambda1
   * terms: |lambda1| l^2/kappa ~ 1e-2 at most in the paper's scenes, and
   * they would change lambda2,3 and M(0) by at most a tenth of that
   * (docs/elastica.md), below the length tolerance's 1e-3. */
  e->lam[0] = k * (e->d[0] - l);
  e->lam[1] = K * (e->d[1] - hl * e->ang[2]);
  e->lam[2] = K * (e->d[2] + hl * e->ang[1]);
  /* M(0) from (11) at s = 0: (kappa/l)(Theta_l p0 + Phi_l q0) + (C/l) Psi_l t0
   * + (l/2) t0 x F; then tau_i = M(0) + a_i t0 x F, eq. (10), with
   * t0 x F = lambda2 q0 - lambda3 p0. */
  double kl = lk->kappa * il, cl = lk->twist * il, arm = hl + ai;
  e->c[0] = cl * e->ang[0];
  e->c[1] = kl * e->ang[1] - arm * e->lam[2];
  e->c[2] = kl * e->ang[2] + arm * e->lam[1];
  const double *p0 = fi + 3, *q0 = fi + 6;
  for (int c = 0; c < 3; c++) {
    e->F[c] = e->lam[0] * t0[c] + e->lam[1] * p0[c] + e->lam[2] * q0[c];
    e->ti[c] = e->c[0] * t0[c] + e->c[1] * p0[c] + e->c[2] * q0[c];
  }
  /* tau_j = -M(l) + a_j t1 x F with M(l) = M(0) + F x D (exact moment
   * balance of the link) is identically -tau_i + (Y_j - Y_i) x F: one cross
   * product instead of two, and zero total moment by construction. */
  double rf[3];
  ms__cross3(e->r, e->F, rf);
  for (int c = 0; c < 3; c++) e->tj[c] = rf[c] - e->ti[c];
}

/* What ms__elastica_forces needs of one link's evaluation. */
typedef struct link_out {
  double F[3], ti[3], tj[3], chk, err;
} link_out;

static inline void link_force(const ms__link *lk, const double *penalty, const double *pos,
                              const double *axes, const double *radius, link_out *o) {
  link_eval e;
  eval_link(lk, penalty, pos, axes, radius, &e);
  for (int c = 0; c < 3; c++) {
    o->F[c] = e.F[c];
    o->ti[c] = e.ti[c];
    o->tj[c] = e.tj[c];
  }
  /* Every input reaches lambda or c, so one sum catches NaN/Inf anywhere. */
  o->chk = e.lam[0] + e.lam[1] + e.lam[2] + e.c[0] + e.c[1] + e.c[2];
  o->err = fabs(e.d[0] - lk->length) * e.il;
}

static inline void link_add(const ms__link *lk, const link_out *o, double *force, double *torque,
                            double *worst, int *bad) {
  double *fi = force + 3 * lk->i, *fj = force + 3 * lk->j;
  double *gi = torque + 3 * lk->i, *gj = torque + 3 * lk->j;
  for (int c = 0; c < 3; c++) {
    fi[c] += o->F[c]; /* (10): F^{n-1} = F, F^n = -F */
    fj[c] -= o->F[c];
    gi[c] += o->ti[c];
    gj[c] += o->tj[c];
  }
  if (!isfinite(o->chk) || !isfinite(o->err))
    *bad = 1;
  else if (o->err > *worst)
    *worst = o->err;
}

/* With OpenMP and at least LINK_OMP_MIN links, chunks of links are
 * evaluated on threads into a stack buffer, then added to the beads
 * serially in link order: a bead shared by two links gets the serial
 * sequence of additions, so the result is the serial one bit for bit.
 * Measured on 2 idle cores with the threshold removed, speed-up 0.8-0.9
 * for 16-32 links, 1.1 for 64-128, 1.4 for 256-512 (one swimmer has 15
 * links, 0.6 us: below the threshold not even a parallel region is
 * entered). */
#define LINK_OMP_MIN 256

void ms__elastica_forces(size_t nlinks, const ms__link *links, const double *penalty,
                         const double *pos, const double *axes, const double *radius,
                         double *force, double *torque, double *max_len_err) {
  if (nlinks > 0 && (!links || !pos || !axes || !radius || !force || !torque)) {
    if (max_len_err) *max_len_err = INFINITY; /* nothing computed: make it visible */
    return;
  }
  double worst = 0.0;
  int bad = 0;
  if (nlinks < LINK_OMP_MIN || ms__threads() <= 1) {
    for (size_t n = 0; n < nlinks; n++) {
      link_out o;
      link_force(&links[n], penalty ? penalty + n : NULL, pos, axes, radius, &o);
      link_add(&links[n], &o, force, torque, &worst, &bad);
    }
  } else {
    enum { CHUNK = 256 };
    link_out buf[CHUNK];
    for (size_t n0 = 0; n0 < nlinks; n0 += CHUNK) {
      const size_t nc = nlinks - n0 < CHUNK ? nlinks - n0 : CHUNK;
      MS__OMP(parallel for schedule(static))
      for (size_t k = 0; k < nc; k++)
        link_force(&links[n0 + k], penalty ? penalty + n0 + k : NULL, pos, axes, radius, &buf[k]);
      for (size_t k = 0; k < nc; k++) link_add(&links[n0 + k], &buf[k], force, torque, &worst, &bad);
    }
  }
  if (max_len_err) *max_len_err = bad ? INFINITY : worst;
}

double ms__elastica_length_error(size_t nlinks, const ms__link *links, const double *pos,
                                 const double *axes, const double *radius) {
  if (nlinks > 0 && (!links || !pos || !axes || !radius)) return INFINITY;
  double worst = 0.0;
  for (size_t n = 0; n < nlinks; n++) {
    const ms__link *lk = &links[n];
    const double *yi = pos + 3 * lk->i, *yj = pos + 3 * lk->j;
    const double *t0 = axes + 9 * lk->i, *t1 = axes + 9 * lk->j;
    double ai = radius[lk->i], aj = radius[lk->j], D[3];
    for (int c = 0; c < 3; c++) D[c] = yj[c] - yi[c] - aj * t1[c] - ai * t0[c];
    double err = fabs(ms__dot3(D, t0) - lk->length) / lk->length;
    if (!isfinite(err)) return INFINITY;
    if (err > worst) worst = err;
  }
  return worst;
}

void ms__elastica_diagnostics(size_t nlinks, const ms__link *links, const double *penalty,
                              const double *pos, const double *axes, const double *radius,
                              ms__elastica_diag *d) {
  if (!d) return;
  ms__elastica_diag out = {0.0, 0.0, 0.0, 0};
  int bad = nlinks > 0 && (!links || !pos || !axes || !radius);
  for (size_t n = 0; n < nlinks && !bad; n++) {
    const ms__link *lk = &links[n];
    link_eval e;
    eval_link(lk, penalty ? penalty + n : NULL, pos, axes, radius, &e);
    double err = fabs(e.d[0] - lk->length) * e.il;
    double rot = ms__norm3(e.th);
    double ten = fabs(e.lam[0]) * lk->length * lk->length / lk->kappa;
    double chk = e.lam[0] + e.lam[1] + e.lam[2] + e.c[0] + e.c[1] + e.c[2];
    if (!isfinite(err) || !isfinite(rot) || !isfinite(ten) || !isfinite(chk)) {
      bad = 1;
      out.worst_len = n;
      break;
    }
    if (err > out.max_len_err) {
      out.max_len_err = err;
      out.worst_len = n;
    }
    if (rot > out.max_rotation) out.max_rotation = rot;
    if (ten > out.max_tension) out.max_tension = ten;
  }
  if (bad) out.max_len_err = out.max_rotation = out.max_tension = INFINITY;
  *d = out;
}

void ms__elastica_link_forces(const ms__link *link, double penalty, const double *pos,
                              const double *axes, const double *radius, double f[12]) {
  link_eval e;
  eval_link(link, &penalty, pos, axes, radius, &e);
  for (int c = 0; c < 3; c++) {
    f[c] = e.F[c];
    f[3 + c] = e.ti[c];
    f[6 + c] = -e.F[c];
    f[9 + c] = e.tj[c];
  }
}

/* X with X y = v x y. */
static void skew(const double v[3], double X[3][3]) {
  X[0][0] = 0.0;
  X[0][1] = -v[2];
  X[0][2] = v[1];
  X[1][0] = v[2];
  X[1][1] = 0.0;
  X[1][2] = -v[0];
  X[2][0] = -v[1];
  X[2][1] = v[0];
  X[2][2] = 0.0;
}

/* Gradients are 12-vectors over (dY_i, dphi_i, dY_j, dphi_j); a perturbation
 * moves Y by dY and every axis e of the particle by dphi x e. Then
 *   dD     = -dY_i + a_i t0 x dphi_i + dY_j + a_j t1 x dphi_j,
 *   d(D.e) = e.dD + D.(dphi_i x e)        for e = t0, p0, q0,
 *   dtheta = 1/2 [(A - tr A) dphi_i + (tr A - A^T) dphi_j],
 *            A = sum_m e0_m e1_m^T,
 *   d(theta.e) = e.dtheta + theta.(dphi_i x e),
 * and lambda, c are linear in (D.e, theta.e). docs/elastica.md. */
void ms__elastica_link_jacobian(const ms__link *link, double penalty, const double *pos,
                                const double *axes, const double *radius, double J[144]) {
  link_eval e;
  eval_link(link, &penalty, pos, axes, radius, &e);
  double l = link->length, il = 1.0 / l, hl = 0.5 * l;
  double K = shear_stiffness(link, il);
  double kl = link->kappa * il, cl = link->twist * il, arm = hl + e.ai;
  const double *t1 = e.e1[0];

  /* Gram matrices G[m][n] = e0_m . e1_n and S[m][n] = e0_m . e0_n (S = I for
   * an orthonormal frame; kept so the result is exact for any axes). */
  double G[3][3], S[3][3], trA = 0.0;
  for (int m = 0; m < 3; m++) {
    for (int n = 0; n < 3; n++) {
      G[m][n] = ms__dot3(e.e0[m], e.e1[n]);
      S[m][n] = ms__dot3(e.e0[m], e.e0[n]);
    }
    trA += G[m][m];
  }

  double gd[3][12], ga[3][12];
  for (int m = 0; m < 3; m++) {
    const double *em = e.e0[m];
    double x[3], y[3], At[3], Ae[3];
    ms__cross3(em, e.Dh, x); /* e x (D + a_i t0): the D.(dphi_i x e) term plus a_i e.(t0 x dphi_i) */
    ms__cross3(em, t1, y);
    for (int c = 0; c < 3; c++) {
      gd[m][c] = -em[c];
      gd[m][3 + c] = x[c];
      gd[m][6 + c] = em[c];
      gd[m][9 + c] = e.aj * y[c];
    }
    /* A^T e = sum_n e1_n (e0_n . e),  A e = sum_n e0_n (e1_n . e) */
    for (int c = 0; c < 3; c++) {
      At[c] = S[0][m] * e.e1[0][c] + S[1][m] * e.e1[1][c] + S[2][m] * e.e1[2][c];
      Ae[c] = G[m][0] * e.e0[0][c] + G[m][1] * e.e0[1][c] + G[m][2] * e.e0[2][c];
    }
    ms__cross3(em, e.th, x);
    for (int c = 0; c < 3; c++) {
      ga[m][c] = 0.0;
      ga[m][3 + c] = 0.5 * (At[c] - trA * em[c]) + x[c];
      ga[m][6 + c] = 0.0;
      ga[m][9 + c] = 0.5 * (trA * em[c] - Ae[c]);
    }
  }

  double gl[3][12], gc[3][12];
  for (int c = 0; c < 12; c++) {
    gl[0][c] = penalty * gd[0][c];
    gl[1][c] = K * (gd[1][c] - hl * ga[2][c]);
    gl[2][c] = K * (gd[2][c] + hl * ga[1][c]);
    gc[0][c] = cl * ga[0][c];
    gc[1][c] = kl * ga[1][c] - arm * gl[2][c];
    gc[2][c] = kl * ga[2][c] + arm * gl[1][c];
  }

  /* dF = sum_m e0_m dlambda_m + dphi_i x F, and the same for tau_i. */
  double JF[3][12], JT[3][12];
  for (int a = 0; a < 3; a++) {
    for (int c = 0; c < 12; c++) {
      JF[a][c] = e.e0[0][a] * gl[0][c] + e.e0[1][a] * gl[1][c] + e.e0[2][a] * gl[2][c];
      JT[a][c] = e.e0[0][a] * gc[0][c] + e.e0[1][a] * gc[1][c] + e.e0[2][a] * gc[2][c];
    }
  }
  double XF[3][3], XT[3][3], XR[3][3];
  skew(e.F, XF);
  skew(e.ti, XT);
  skew(e.r, XR);
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 3; b++) {
      JF[a][3 + b] -= XF[a][b];
      JT[a][3 + b] -= XT[a][b];
    }
  }

  for (int a = 0; a < 3; a++) {
    for (int c = 0; c < 12; c++) {
      J[a * 12 + c] = JF[a][c];
      J[(3 + a) * 12 + c] = JT[a][c];
      J[(6 + a) * 12 + c] = -JF[a][c];
      /* tau_j = -tau_i + r x F: d = -dtau_i + r x dF - F x (dY_j - dY_i) */
      double rx = XR[a][0] * JF[0][c] + XR[a][1] * JF[1][c] + XR[a][2] * JF[2][c];
      double v = rx - JT[a][c];
      if (c < 3)
        v += XF[a][c];
      else if (c >= 6 && c < 9)
        v -= XF[a][c - 6];
      J[(9 + a) * 12 + c] = v;
    }
  }
}

ms_status ms__elastica_validate(size_t np, size_t nlinks, const ms__link *links,
                                const double *penalty, const double *radius, char *msg) {
  if (nlinks == 0) return MS_OK;
  if (!links) return ms__fail(msg, MS_ERR_NULL, "elastica: links is NULL");
  if (!radius) return ms__fail(msg, MS_ERR_NULL, "elastica: radius is NULL");
  for (size_t n = 0; n < nlinks; n++) {
    const ms__link *lk = &links[n];
    if (lk->i >= np || lk->j >= np)
      return ms__fail(msg, MS_ERR_INVALID, "link %zu joins particles %zu and %zu of %zu", n,
                      lk->i, lk->j, np);
    if (lk->i == lk->j)
      return ms__fail(msg, MS_ERR_INVALID, "link %zu joins particle %zu to itself", n, lk->i);
    const double v[3] = {lk->length, lk->kappa, lk->twist};
    const char *name[3] = {"length", "kappa", "twist"};
    for (int m = 0; m < 3; m++) {
      if (!isfinite(v[m]))
        return ms__fail(msg, MS_ERR_NONFINITE, "link %zu: %s is not finite", n, name[m]);
      if (m < 2 ? !(v[m] > 0) : !(v[m] >= 0))
        return ms__fail(msg, MS_ERR_INVALID, "link %zu: %s = %g must be %s", n, name[m], v[m],
                        m < 2 ? "> 0" : ">= 0");
    }
    const size_t ends[2] = {lk->i, lk->j};
    for (int m = 0; m < 2; m++) {
      double a = radius[ends[m]];
      if (!isfinite(a))
        return ms__fail(msg, MS_ERR_NONFINITE, "link %zu: radius of particle %zu is not finite",
                        n, ends[m]);
      if (!(a > 0))
        return ms__fail(msg, MS_ERR_INVALID, "link %zu: radius of particle %zu = %g must be > 0",
                        n, ends[m], a);
    }
    if (penalty) {
      if (!isfinite(penalty[n]))
        return ms__fail(msg, MS_ERR_NONFINITE, "link %zu: penalty is not finite", n);
      if (!(penalty[n] > 0))
        return ms__fail(msg, MS_ERR_INVALID, "link %zu: penalty = %g must be > 0", n, penalty[n]);
    }
    /* The shear stiffness 12 kappa / l^3 must be representable too. */
    double K = shear_stiffness(lk, 1.0 / lk->length);
    if (!isfinite(K))
      return ms__fail(msg, MS_ERR_INVALID, "link %zu: 12 kappa / l^3 overflows", n);
  }
  return MS_OK;
}
