/* Elastic links (eqs. 6-11, docs/model.md#links): analytic limits, invariances,
 * balance, energy consistency, the exact Jacobian, diagnostics and input
 * validation. Moduli and radii are deliberately not 1 (kappa = 2.385,
 * C = 1.7, beads a = 1, the tethered sphere R = 6). */
#include "ms_test.h"

#include <magswim/magswim.h>

#include "elastica.h"
#include "lapack.h"
#include "swimmer_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EPS 2.220446049250313e-16
#define KAPPA 2.385
#define TWIST 1.7
#define LINK 0.2
#define BEAD 1.0
#define SPHERE 6.0
#define MAXP 32

/* ---------- small geometry helpers (independent of the library) ---------- */

static void cross(const double a[3], const double b[3], double o[3]) {
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2],
         z = a[0] * b[1] - a[1] * b[0];
  o[0] = x;
  o[1] = y;
  o[2] = z;
}
static double dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double norm(const double a[3]) { return sqrt(dot(a, a)); }

/* v rotated by the rotation vector w (Rodrigues' formula), a finite rotation. */
static void rodrigues(const double w[3], const double v[3], double o[3]) {
  double ang = norm(w);
  if (ang == 0.0) {
    memcpy(o, v, 3 * sizeof(double));
    return;
  }
  double n[3] = {w[0] / ang, w[1] / ang, w[2] / ang}, nv[3];
  cross(n, v, nv);
  double c = cos(ang), s = sin(ang), nd = dot(n, v) * (1 - c);
  for (int k = 0; k < 3; k++) o[k] = v[k] * c + nv[k] * s + n[k] * nd;
}

/* Rotates all three axes of one frame (9 doubles) by w. */
static void rotate_frame(const double w[3], double *ax) {
  for (int r = 0; r < 3; r++) rodrigues(w, ax + 3 * r, ax + 3 * r);
}

static void random_vector(ms_rng *g, double amp, double v[3]) {
  for (int k = 0; k < 3; k++) v[k] = ms_rng_range(g, -amp, amp);
}

/* A random orientation: the identity turned by a random rotation of angle < pi. */
static void random_frame(ms_rng *g, double ax[9]) {
  static const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  memcpy(ax, id, sizeof id);
  double w[3];
  do random_vector(g, 1.8, w);
  while (norm(w) >= M_PI);
  rotate_frame(w, ax);
}

/* A flat scene of np particles and nl links. */
typedef struct chain {
  size_t np, nl;
  double pos[3 * MAXP], axes[9 * MAXP], radius[MAXP];
  ms__link links[MAXP];
} chain;

/* The swimmer's straight start (docs/model.md#geometry): nb beads of radius a,
 * centres 2a + l apart along t, a sphere of radius R at a + l + R beyond the
 * last bead, all frames equal to `frame`, bead 0 at `origin`. */
static void straight_chain(chain *c, size_t nb, const double frame[9], const double origin[3]) {
  c->np = nb + 1;
  c->nl = nb;
  double s = 0.0;
  for (size_t n = 0; n < c->np; n++) {
    c->radius[n] = n == nb ? SPHERE : BEAD;
    if (n > 0) s += c->radius[n - 1] + LINK + c->radius[n];
    for (int k = 0; k < 3; k++) c->pos[3 * n + k] = origin[k] + s * frame[k];
    memcpy(c->axes + 9 * n, frame, 9 * sizeof(double));
  }
  for (size_t n = 0; n < c->nl; n++)
    c->links[n] = (ms__link){.i = n, .j = n + 1, .length = LINK, .kappa = KAPPA, .twist = TWIST};
}

/* Positions moved by up to dpos per component, frames turned by up to dang
 * per component of a rotation vector. */
static void perturb_chain(chain *c, ms_rng *g, double dpos, double dang) {
  for (size_t n = 0; n < c->np; n++) {
    double v[3], w[3];
    random_vector(g, dpos, v);
    random_vector(g, dang, w);
    for (int k = 0; k < 3; k++) c->pos[3 * n + k] += v[k];
    rotate_frame(w, c->axes + 9 * n);
  }
}

static void forces_of(const chain *c, const double *penalty, double *F, double *T, double *err) {
  memset(F, 0, 3 * c->np * sizeof(double));
  memset(T, 0, 3 * c->np * sizeof(double));
  ms__elastica_forces(c->nl, c->links, penalty, c->pos, c->axes, c->radius, F, T, err);
}

static double max_abs(const double *v, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; i++)
    if (fabs(v[i]) > m) m = fabs(v[i]);
  return m;
}

/* One link from particle 0 (radius ai) to particle 1 (radius aj): frame i,
 * centre yi; particle j turned from frame i by rotation w and placed so that
 * the gap is D = Dv (components along t0, p0, q0). */
static void place_link(chain *c, double ai, double aj, const double frame[9], const double yi[3],
                       const double w[3], const double Dv[3]) {
  c->np = 2;
  c->nl = 1;
  c->radius[0] = ai;
  c->radius[1] = aj;
  memcpy(c->axes, frame, 9 * sizeof(double));
  memcpy(c->axes + 9, frame, 9 * sizeof(double));
  rotate_frame(w, c->axes + 9);
  const double *t0 = frame, *p0 = frame + 3, *q0 = frame + 6, *t1 = c->axes + 9;
  for (int k = 0; k < 3; k++) {
    double D = Dv[0] * t0[k] + Dv[1] * p0[k] + Dv[2] * q0[k];
    c->pos[k] = yi[k];
    c->pos[3 + k] = yi[k] + ai * t0[k] + D + aj * t1[k];
  }
  c->links[0] = (ms__link){.i = 0, .j = 1, .length = LINK, .kappa = KAPPA, .twist = TWIST};
}

static double shear_k(void) { return 12 * KAPPA / (LINK * LINK * LINK); }

/* ------- docs/model.md#links written out literally, as a reference ------- */

/* The model in its vector form (t0 x F, M(l) = M(0) + F x D), independent of
 * the library's frame-component shortcuts. Also returns the elastic energy
 * of the linearised link (docs/elastica.md). */
static double model_link(const ms__link *lk, double k, const double *pos, const double *axes,
                         const double *radius, double f[12]) {
  const double *yi = pos + 3 * lk->i, *yj = pos + 3 * lk->j;
  const double *t0 = axes + 9 * lk->i, *p0 = t0 + 3, *q0 = t0 + 6;
  const double *t1 = axes + 9 * lk->j, *p1 = t1 + 3, *q1 = t1 + 6;
  double ai = radius[lk->i], aj = radius[lk->j], l = lk->length;
  double D[3], th[3], a[3], b[3], c[3];
  for (int m = 0; m < 3; m++) D[m] = yj[m] - yi[m] - aj * t1[m] - ai * t0[m];
  cross(t0, t1, a);
  cross(p0, p1, b);
  cross(q0, q1, c);
  for (int m = 0; m < 3; m++) th[m] = 0.5 * (a[m] + b[m] + c[m]);
  double Th = dot(th, p0), Ph = dot(th, q0), Ps = dot(th, t0);
  double K = 12 * lk->kappa / (l * l * l);
  double l1 = k * (dot(D, t0) - l);
  double l2 = K * (dot(D, p0) - Ph * l / 2);
  double l3 = K * (dot(D, q0) + Th * l / 2);
  double F[3], tF[3], M0[3], FD[3], Ml[3], t1F[3];
  for (int m = 0; m < 3; m++) F[m] = l1 * t0[m] + l2 * p0[m] + l3 * q0[m];
  cross(t0, F, tF);
  for (int m = 0; m < 3; m++)
    M0[m] = lk->kappa / l * (Th * p0[m] + Ph * q0[m]) + lk->twist / l * Ps * t0[m] + l / 2 * tF[m];
  cross(F, D, FD);
  for (int m = 0; m < 3; m++) Ml[m] = M0[m] + FD[m];
  cross(t1, F, t1F);
  for (int m = 0; m < 3; m++) {
    f[m] = F[m];
    f[3 + m] = M0[m] + ai * tF[m];
    f[6 + m] = -F[m];
    f[9 + m] = -Ml[m] + aj * t1F[m];
  }
  double s2 = dot(D, p0) - Ph * l / 2, s3 = dot(D, q0) + Th * l / 2, e1 = dot(D, t0) - l;
  return lk->kappa / (2 * l) * (Th * Th + Ph * Ph) + lk->twist / (2 * l) * Ps * Ps +
         K / 2 * (s2 * s2 + s3 * s3) + k / 2 * e1 * e1;
}

/* Generalised coordinate c (0..11: Y_i, phi_i, Y_j, phi_j) of a two-particle
 * scene moved by h: a shift, or a finite rotation of all three axes. */
static void move(chain *c, int col, double h) {
  int p = col / 6, comp = col % 3;
  if ((col / 3) % 2 == 0) {
    c->pos[3 * p + comp] += h;
  } else {
    double w[3] = {0, 0, 0};
    w[comp] = h;
    rotate_frame(w, c->axes + 9 * p);
  }
}

/* ------------------------------- tests ---------------------------------- */

/* The swimmer's straight start carries no elastic force or torque: D = l t,
 * theta = 0. Built here and, independently, by the swimmer unit, in a
 * general orientation. */
static void test_straight_chain_unstressed(void **state) {
  (void)state;
  ms_rng g = {0x9e3779b97f4a7c15ULL};
  chain c;
  double frame[9], origin[3] = {3.7, -2.9, 1.3}, F[3 * MAXP], T[3 * MAXP], err;
  random_frame(&g, frame);
  straight_chain(&c, 15, frame, origin);
  forces_of(&c, NULL, F, T, &err);
  /* D = Y_j - Y_i - a_j t - a_i t is l t up to the rounding of positions of
   * size |Y| <= 40: 8 eps |Y| per component; the stiffest response to it
   * is the penalty 2 x 12 kappa / l^3. Torques have arms up to a + l + R. */
  double ymax = 40, kmax = 2 * shear_k();
  double tolF = 8 * EPS * ymax * kmax, tolT = tolF * (2 * SPHERE + 2 * LINK + 2 * ymax);
  assert_close(max_abs(F, 3 * c.np), 0, 0, tolF);
  assert_close(max_abs(T, 3 * c.np), 0, 0, tolT);
  assert_close(err, 0, 0, 8 * EPS * ymax / LINK);

  /* The swimmer unit's own straight start, placed in a turned frame. */
  ms_swimmer_params sp;
  ms_swimmer *sw = NULL;
  assert_status(ms_swimmer_params_default(&sp), MS_OK);
  assert_status(ms_swimmer_create(&sp, &sw), MS_OK);
  double centre[3] = {-4.1, 7.3, 0.6};
  assert_status(ms_swimmer_place(sw, centre, frame), MS_OK);
  size_t np = ms_swimmer_n_particles(sw);
  assert_true(np <= MAXP);
  c.np = np;
  c.nl = np - 1;
  assert_status(ms_swimmer_get_positions(sw, c.pos, 3 * np), MS_OK);
  assert_status(ms_swimmer_get_axes(sw, c.axes, 9 * np), MS_OK);
  for (size_t n = 0; n < np; n++) c.radius[n] = ms__swimmer_radius(sw, n);
  for (size_t n = 0; n + 1 < np; n++)
    c.links[n] = (ms__link){n, n + 1, sp.link_length, sp.kappa, sp.twist_modulus};
  forces_of(&c, NULL, F, T, &err);
  /* Same rounding argument at the paper's moduli and |Y| <= 50. */
  double k = ms__elastica_default_penalty(&c.links[0]);
  tolF = 8 * EPS * 50 * k;
  tolT = tolF * (2 * sp.sphere_radius + 2 * 50);
  assert_close(max_abs(F, 3 * np), 0, 0, tolF);
  assert_close(max_abs(T, 3 * np), 0, 0, tolT);
  assert_close(err, 0, 0, 8 * EPS * 50 / sp.link_length);
  ms_swimmer_destroy(sw);
}

/* Frame indifference: a rigid rotation Q and translation b of a deformed
 * chain turn its forces and torques by Q; a straight chain stays at zero
 * (covered above in a turned frame). */
static void test_rigid_motion(void **state) {
  (void)state;
  ms_rng g = {12345};
  for (int trial = 0; trial < 20; trial++) {
    chain c, d;
    double frame[9], origin[3], w[3], b[3];
    random_frame(&g, frame);
    random_vector(&g, 3, origin);
    straight_chain(&c, 6, frame, origin);
    perturb_chain(&c, &g, 0.03, 0.15);
    random_vector(&g, 2.5, w);
    random_vector(&g, 8, b);
    d = c;
    for (size_t n = 0; n < c.np; n++) {
      double y[3];
      rodrigues(w, c.pos + 3 * n, y);
      for (int k = 0; k < 3; k++) d.pos[3 * n + k] = y[k] + b[k];
      rotate_frame(w, d.axes + 9 * n);
    }
    double F[3 * MAXP], T[3 * MAXP], F2[3 * MAXP], T2[3 * MAXP], e1, e2;
    forces_of(&c, NULL, F, T, &e1);
    forces_of(&d, NULL, F2, T2, &e2);
    /* The moved inputs carry rounding of eps (|Y| + |b|) <= eps 30 in each
     * coordinate; through D and theta it reaches the forces multiplied by the
     * stiffest modulus 2 x 12 kappa/l^3 (a few roundings: factor 16), and the
     * torques further multiplied by arms |r| + a <= 2 (R + a + l). */
    double tolF = 16 * EPS * 30 * 2 * shear_k();
    double tolT = tolF * 2 * (SPHERE + BEAD + LINK);
    double scaleF = max_abs(F, 3 * c.np);
    assert_true(scaleF > 1.0); /* the chain is genuinely stressed */
    for (size_t n = 0; n < c.np; n++) {
      double QF[3], QT[3];
      rodrigues(w, F + 3 * n, QF);
      rodrigues(w, T + 3 * n, QT);
      for (int k = 0; k < 3; k++) {
        assert_close(F2[3 * n + k], QF[k], 0, tolF);
        assert_close(T2[3 * n + k], QT[k], 0, tolT);
      }
    }
    /* lengths are invariant; the same rounding over l */
    assert_close(e2, e1, 0, 16 * EPS * 30 / LINK);
  }
}

/* Pure bend by alpha about p0 (and about q0), with j placed where the
 * unloaded linear shape puts it: D = l t0 - (l/2) Theta_l q0, so the shear
 * vanishes and only the bending moment kappa Theta_l / l remains, equal and
 * opposite on the two particles, restoring on j. The sphere link a_j = 6. */
static void test_pure_bend(void **state) {
  (void)state;
  ms_rng g = {777};
  const double alphas[2] = {0.01, -0.037};
  for (int axis = 1; axis <= 2; axis++) {
    for (int ia = 0; ia < 2; ia++) {
      double alpha = alphas[ia], frame[9], yi[3], w[3], Dv[3] = {LINK, 0, 0};
      random_frame(&g, frame);
      random_vector(&g, 2, yi);
      for (int k = 0; k < 3; k++) w[k] = alpha * frame[3 * axis + k];
      /* theta = sin(alpha) n exactly for a rotation by alpha about n */
      double s = sin(alpha);
      if (axis == 1)
        Dv[2] = -LINK / 2 * s; /* Theta_l = s: lambda3 = K (D.q0 + Theta_l l/2) = 0 */
      else
        Dv[1] = LINK / 2 * s; /* Phi_l = s: lambda2 = K (D.p0 - Phi_l l/2) = 0 */
      chain c;
      place_link(&c, BEAD, SPHERE, frame, yi, w, Dv);
      double f[12];
      ms__elastica_link_forces(&c.links[0], ms__elastica_default_penalty(&c.links[0]), c.pos,
                               c.axes, c.radius, f);
      const double *n = frame + 3 * axis;
      /* Exactly (theta = sin alpha n): the shear cancels to the rounding of
       * D (|Y| <= 12: 8 eps 12 per component) times K; the moment to a few
       * roundings of kappa/l. */
      double tolF = 8 * EPS * 12 * 2 * shear_k();
      double m = KAPPA / LINK * s, tolT = 16 * EPS * fabs(m) + tolF * 2 * (SPHERE + LINK);
      for (int k = 0; k < 3; k++) {
        assert_close(f[k], 0, 0, tolF);
        assert_close(f[3 + k], m * n[k], 0, tolT);
        assert_close(f[9 + k], -m * n[k], 0, tolT);
      }
      /* The paper's leading order kappa alpha / l: the half-sum rotation
       * vector differs from alpha by the series remainder alpha^3/6. */
      double lead = KAPPA / LINK * alpha;
      assert_close(dot(f + 3, n), lead, alpha * alpha / 6 * 1.01, tolT);
      assert_true(dot(f + 9, n) * alpha < 0); /* restoring on j */
    }
  }
}

/* Pure twist by psi about t0: torque C Psi_l / l, opposite on the two sides;
 * the restoring sense is on j. */
static void test_pure_twist(void **state) {
  (void)state;
  ms_rng g = {4242};
  const double psis[3] = {0.02, -0.011, 0.3};
  for (int ip = 0; ip < 3; ip++) {
    double psi = psis[ip], frame[9], yi[3], w[3], Dv[3] = {LINK, 0, 0};
    random_frame(&g, frame);
    random_vector(&g, 2, yi);
    for (int k = 0; k < 3; k++) w[k] = psi * frame[k];
    chain c;
    place_link(&c, BEAD, SPHERE, frame, yi, w, Dv);
    double f[12];
    ms__elastica_link_forces(&c.links[0], 2 * shear_k(), c.pos, c.axes, c.radius, f);
    /* as in the bend test: the force is rounding of D times K */
    double tolF = 8 * EPS * 12 * 2 * shear_k();
    double m = TWIST / LINK * sin(psi), tolT = 16 * EPS * fabs(m) + tolF * 2 * (SPHERE + LINK);
    for (int k = 0; k < 3; k++) {
      assert_close(f[k], 0, 0, tolF);
      assert_close(f[3 + k], m * frame[k], 0, tolT);
      assert_close(f[9 + k], -m * frame[k], 0, tolT);
    }
    /* leading order C psi / l; remainder psi^2/6 relative */
    assert_close(dot(f + 3, frame), TWIST / LINK * psi, psi * psi / 6 * 1.01, tolT);
  }
}

/* Lateral offset delta along p0 (and q0) with equal frames: the clamped-
 * guided beam. Shear 12 kappa delta / l^3 pulling i towards j, end moment
 * M(0) = 6 kappa delta / l^2 (classical), torques (a + l/2) lambda2 about q0
 * in the same sense on both particles. */
static void test_lateral_offset(void **state) {
  (void)state;
  ms_rng g = {99};
  const double deltas[2] = {0.013, -0.0041};
  for (int axis = 1; axis <= 2; axis++) {
    for (int id = 0; id < 2; id++) {
      double delta = deltas[id], frame[9], yi[3], w[3] = {0, 0, 0}, Dv[3] = {LINK, 0, 0};
      Dv[axis] = delta;
      random_frame(&g, frame);
      random_vector(&g, 2, yi);
      chain c;
      place_link(&c, BEAD, SPHERE, frame, yi, w, Dv);
      double f[12], ref[12];
      ms__elastica_link_forces(&c.links[0], 2 * shear_k(), c.pos, c.axes, c.radius, f);
      model_link(&c.links[0], 2 * shear_k(), c.pos, c.axes, c.radius, ref);
      const double *e = frame + 3 * axis, *t0 = frame;
      double lam = 12 * KAPPA * delta / (LINK * LINK * LINK);
      double ax[3]; /* direction of t0 x e: q0 for e = p0, -p0 for e = q0 */
      cross(t0, e, ax);
      /* rounding of D (8 eps 12) times K, relative to the force itself */
      double tolF = 8 * EPS * 12 * 2 * shear_k();
      double tolT = tolF * 2 * (SPHERE + LINK + 12);
      for (int k = 0; k < 3; k++) {
        assert_close(f[k], lam * e[k], 0, tolF);
        assert_close(f[6 + k], -lam * e[k], 0, tolF);
        assert_close(f[3 + k], (BEAD + LINK / 2) * lam * ax[k], 0, tolT);
        assert_close(f[9 + k], (SPHERE + LINK / 2) * lam * ax[k], 0, tolT);
        assert_close(f[9 + k], ref[9 + k], 0, tolT); /* model.md's -M(l) + a_j t_j x F */
      }
      /* classical clamped-guided beam: end moment 6 kappa delta / l^2 */
      double M0 = dot(f + 3, ax) - BEAD * lam;
      assert_close(M0, 6 * KAPPA * delta / (LINK * LINK), 1e-12, tolT);
      /* the force pulls i towards where j sits: along +delta e */
      assert_true(dot(f, e) * delta > 0);
    }
  }
}

/* The library's frame-component forms agree with docs/model.md's vector forms
 * (t0 x F, M(l) = M(0) + F x D, tau_j = -M(l) + a_j t_j x F) for random
 * deformed links. */
static void test_matches_model_formulas(void **state) {
  (void)state;
  ms_rng g = {2024};
  for (int trial = 0; trial < 50; trial++) {
    chain c;
    double frame[9], yi[3], w[3], Dv[3];
    random_frame(&g, frame);
    random_vector(&g, 4, yi);
    random_vector(&g, 0.3, w);
    random_vector(&g, 0.05, Dv);
    Dv[0] += LINK;
    double aj = trial % 2 ? SPHERE : BEAD;
    place_link(&c, BEAD, aj, frame, yi, w, Dv);
    double k = 2 * shear_k() * (1 + trial % 3), f[12], ref[12];
    ms__elastica_link_forces(&c.links[0], k, c.pos, c.axes, c.radius, f);
    model_link(&c.links[0], k, c.pos, c.axes, c.radius, ref);
    /* Both evaluate the same quantities with different rounding; the frame
     * is orthonormal to ~4 eps, so t0 x p0 = q0 to that; the worst
     * cancellation is in D = r - a_j t1 - a_i t0 with |r| <= 8: a relative
     * error 64 eps of the force scale, and torques carry arms <= 2 (R + 8). */
    double sF = max_abs(ref, 3) + max_abs(ref + 3, 3) / 10;
    double tolF = 64 * EPS * sF * 10, tolT = tolF * 2 * (SPHERE + 8);
    for (int m = 0; m < 12; m++) assert_close(f[m], ref[m], 0, (m / 3) % 2 ? tolT : tolF);
  }
}

/* Zero total force and zero total moment about any point, per link and for
 * whole chains, to round-off. */
static void test_balance(void **state) {
  (void)state;
  ms_rng g = {31337};
  for (int trial = 0; trial < 30; trial++) {
    chain c;
    double frame[9], origin[3], P[3];
    random_frame(&g, frame);
    random_vector(&g, 5, origin);
    random_vector(&g, 20, P);
    straight_chain(&c, 8, frame, origin);
    perturb_chain(&c, &g, 0.02, 0.2);
    double F[3 * MAXP], T[3 * MAXP], err;
    forces_of(&c, NULL, F, T, &err);
    double sumF[3] = {0, 0, 0}, sumM[3] = {0, 0, 0}, sF = 0, sM = 0;
    for (size_t n = 0; n < c.np; n++) {
      double rP[3], m[3];
      for (int k = 0; k < 3; k++) rP[k] = c.pos[3 * n + k] - P[k];
      cross(rP, F + 3 * n, m);
      for (int k = 0; k < 3; k++) {
        sumF[k] += F[3 * n + k];
        sumM[k] += m[k] + T[3 * n + k];
      }
      sF += norm(F + 3 * n);
      sM += norm(rP) * norm(F + 3 * n) + norm(T + 3 * n);
    }
    assert_true(sF > 1.0);
    /* Each particle's total rounds once per link it takes part in and the
     * sum over np particles np times: bound 2 np eps times the scale; the
     * moments also round the cross products and tau_j = r x F - tau_i. */
    for (int k = 0; k < 3; k++) {
      assert_close(sumF[k], 0, 0, 2 * c.np * EPS * sF);
      assert_close(sumM[k], 0, 0, 8 * c.np * EPS * sM);
    }
    /* per link, through the single-link interface */
    for (size_t n = 0; n < c.nl; n++) {
      const ms__link *lk = &c.links[n];
      double f[12], mi[3], mj[3], ri[3], rj[3];
      ms__elastica_link_forces(lk, ms__elastica_default_penalty(lk), c.pos, c.axes, c.radius, f);
      for (int k = 0; k < 3; k++) {
        ri[k] = c.pos[3 * lk->i + k] - P[k];
        rj[k] = c.pos[3 * lk->j + k] - P[k];
      }
      cross(ri, f, mi);
      cross(rj, f + 6, mj);
      double s = (norm(ri) + norm(rj)) * norm(f) + norm(f + 3) + norm(f + 9);
      for (int k = 0; k < 3; k++) {
        assert_true(f[k] + f[6 + k] == 0.0); /* F_j = -F exactly */
        assert_close(mi[k] + mj[k] + f[3 + k] + f[9 + k], 0, 0, 16 * EPS * s);
      }
    }
  }
}

/* At fixed frames the forces are minus the gradient of the penalty and shear
 * energy (k/2)(D.t0 - l)^2 + (K/2)[(D.p0 - Phi_l l/2)^2 + (D.q0 + Theta_l l/2)^2]
 * with respect to the centres. The energy is quadratic in the centres, so
 * central differences are exact but for rounding. */
static void test_energy_translation(void **state) {
  (void)state;
  ms_rng g = {8};
  for (int trial = 0; trial < 20; trial++) {
    chain c;
    double frame[9], yi[3], w[3], Dv[3];
    random_frame(&g, frame);
    random_vector(&g, 3, yi);
    random_vector(&g, 0.2, w);
    random_vector(&g, 0.03, Dv);
    Dv[0] += LINK;
    place_link(&c, BEAD, trial % 2 ? SPHERE : BEAD, frame, yi, w, Dv);
    double k = 2 * shear_k(), f[12], tmp[12];
    ms__elastica_link_forces(&c.links[0], k, c.pos, c.axes, c.radius, f);
    /* The bending and twist terms do not depend on centres, and the rest is
     * exactly quadratic in them, so any step is exact: a large one keeps
     * rounding small. */
    double h = 0.05;
    double U = model_link(&c.links[0], k, c.pos, c.axes, c.radius, tmp);
    for (int col = 0; col < 12; col++) {
      if ((col / 3) % 2) continue; /* centres only */
      chain cp = c, cm = c;
      move(&cp, col, h);
      move(&cm, col, -h);
      double up = model_link(&cp.links[0], k, cp.pos, cp.axes, cp.radius, tmp);
      double um = model_link(&cm.links[0], k, cm.pos, cm.axes, cm.radius, tmp);
      double fd = -(up - um) / (2 * h);
      /* Each energy rounds to 4 eps U, and the centres |Y| <= 12 enter D
       * with rounding 4 eps 12, which moves U by |F| times that; both are
       * divided by 2h. */
      assert_close(f[col], fd, 0, (4 * EPS * U + 4 * EPS * 12 * max_abs(f, 3)) / h);
    }
  }
}

/* With rotations the model is the gradient of the link energy
 *   U = (kappa/2l)(Theta^2 + Phi^2) + (C/2l) Psi^2 + shear + penalty
 * only at leading order (the frames enter beyond it): the mismatch relative
 * to the force is O(s) for a deformation of size s. Checked as convergence:
 * shrinking s by 8 must shrink the relative mismatch by at least 4 (1/8
 * expected, the factor 2 covers the next term). */
static double energy_mismatch(ms_rng *g, double s, int sphere) {
  chain c;
  double frame[9], yi[3], w[3], Dv[3];
  random_frame(g, frame);
  random_vector(g, 3, yi);
  random_vector(g, s, w);
  random_vector(g, s * LINK, Dv);
  Dv[0] += LINK;
  place_link(&c, BEAD, sphere ? SPHERE : BEAD, frame, yi, w, Dv);
  double k = 2 * shear_k(), f[12], tmp[12];
  ms__elastica_link_forces(&c.links[0], k, c.pos, c.axes, c.radius, f);
  /* truncation h^2 U''' ~ 1e-12 K: far below the O(s^2) K mismatch at s >= 1e-3 */
  double h = 1e-6, worst = 0;
  for (int col = 0; col < 12; col++) {
    chain cp = c, cm = c;
    move(&cp, col, h);
    move(&cm, col, -h);
    double up = model_link(&cp.links[0], k, cp.pos, cp.axes, cp.radius, tmp);
    double um = model_link(&cm.links[0], k, cm.pos, cm.axes, cm.radius, tmp);
    double d = fabs(f[col] + (up - um) / (2 * h));
    if (d > worst) worst = d;
  }
  return worst / max_abs(f, 12);
}

static void test_energy_small_rotation(void **state) {
  (void)state;
  for (int sphere = 0; sphere < 2; sphere++) {
    for (int trial = 0; trial < 5; trial++) {
      ms_rng g1 = {1000 + trial}, g2 = {1000 + trial}; /* same shape, two sizes */
      double e1 = energy_mismatch(&g1, 0.04, sphere);
      double e2 = energy_mismatch(&g2, 0.005, sphere);
      assert_true(e1 < 0.5); /* leading order agrees */
      assert_true(e2 <= e1 / 4);
    }
  }
}

/* The analytic Jacobian against central differences of the forces, for
 * random, strongly deformed links (relative rotations up to 0.35 rad,
 * offsets 0.06 = 0.3 l), unequal radii, and one skewed frame. */
static void fd_column(const chain *c, double k, int col, double h, double out[12]) {
  chain cp = *c, cm = *c;
  double fp[12], fm[12];
  move(&cp, col, h);
  move(&cm, col, -h);
  ms__elastica_link_forces(&cp.links[0], k, cp.pos, cp.axes, cp.radius, fp);
  ms__elastica_link_forces(&cm.links[0], k, cm.pos, cm.axes, cm.radius, fm);
  for (int row = 0; row < 12; row++) out[row] = (fp[row] - fm[row]) / (2 * h);
}

static void check_jacobian(chain *c, double k) {
  double J[144], d1[12], d2[12];
  ms__elastica_link_jacobian(&c->links[0], k, c->pos, c->axes, c->radius, J);
  double jmax = max_abs(J, 144);
  /* Central differences err by c h^2 (truncation) plus rounding. The
   * truncation is measured, not guessed: D(2h) - D(h) = 3 c h^2, so
   * |D(2h) - D(h)| / 3 estimates it (doubled for safety); the estimate must
   * itself be small (1e-8 of the largest entry) or the check means nothing.
   * Rounding: the gap D = r - a_j t1 - a_i t0 and theta are formed from
   * coordinates of size X = |Y_i| + |Y_j| + a_i + a_j, each rounded to
   * eps X; the stiffest modulus turns that into force, and arms up to
   * 1 + |r| + a_i + a_j into torque; per difference quotient divided by h. */
  double X = norm(c->pos) + norm(c->pos + 3) + c->radius[0] + c->radius[1], r[3];
  for (int m = 0; m < 3; m++) r[m] = c->pos[3 + m] - c->pos[m];
  double kmax = fmax(k, 12 * c->links[0].kappa / pow(c->links[0].length, 3));
  double h = 1e-5, round = 4 * EPS * X * kmax * (1 + norm(r) + c->radius[0] + c->radius[1]) / h;
  for (int col = 0; col < 12; col++) {
    fd_column(c, k, col, h, d1);
    fd_column(c, k, col, 2 * h, d2);
    for (int row = 0; row < 12; row++) {
      double trunc = fabs(d2[row] - d1[row]) / 3;
      assert_true(trunc <= 1e-8 * jmax);
      assert_close(J[row * 12 + col], d1[row], 0, 2 * trunc + round);
    }
  }
}

static void test_jacobian_fd(void **state) {
  (void)state;
  ms_rng g = {555};
  for (int trial = 0; trial < 24; trial++) {
    chain c;
    double frame[9], yi[3], w[3], Dv[3];
    random_frame(&g, frame);
    random_vector(&g, 4, yi);
    random_vector(&g, 0.2, w);
    random_vector(&g, 0.06, Dv);
    Dv[0] += LINK;
    double ai = trial % 3 == 2 ? SPHERE : BEAD, aj = trial % 3 == 1 ? SPHERE : 1.3;
    place_link(&c, ai, aj, frame, yi, w, Dv);
    c.links[0].twist = trial % 4 == 3 ? 0.0 : TWIST;
    double k = 2 * shear_k() * (trial % 2 ? 1.0 : 7.3);
    if (trial == 5) {
      /* skew frame i by 1e-2: the Jacobian must still be that of the forces
       * as computed, not of an idealised model */
      c.axes[3] += 0.01;
      c.axes[7] -= 0.007;
    }
    check_jacobian(&c, k);
  }
}

/* The link blocks assembled over a whole chain (particle p's rows and
 * columns at 6p: force or dY, then torque or dphi) are the Jacobian of
 * ms__elastica_forces: indices and signs as the implicit stepper will use
 * them. Same measured-truncation tolerance as check_jacobian. */
static void chain_forces6(const chain *c, double *out) {
  double F[3 * MAXP], T[3 * MAXP], err;
  forces_of(c, NULL, F, T, &err);
  for (size_t p = 0; p < c->np; p++)
    for (int m = 0; m < 3; m++) {
      out[6 * p + m] = F[3 * p + m];
      out[6 * p + 3 + m] = T[3 * p + m];
    }
}

static void chain_fd(const chain *c, size_t col, double h, double *out) {
  chain cp = *c, cm = *c;
  size_t p = col / 6;
  int m = (int)(col % 6);
  if (m < 3) {
    cp.pos[3 * p + m] += h;
    cm.pos[3 * p + m] -= h;
  } else {
    double w[3] = {0, 0, 0};
    w[m - 3] = h;
    rotate_frame(w, cp.axes + 9 * p);
    w[m - 3] = -h;
    rotate_frame(w, cm.axes + 9 * p);
  }
  double fp[6 * MAXP], fm[6 * MAXP];
  chain_forces6(&cp, fp);
  chain_forces6(&cm, fm);
  for (size_t r = 0; r < 6 * c->np; r++) out[r] = (fp[r] - fm[r]) / (2 * h);
}

static void test_jacobian_chain(void **state) {
  (void)state;
  ms_rng g = {8080};
  enum { NB = 4, NP = NB + 1, N6 = 6 * NP };
  chain c;
  double frame[9], origin[3] = {0.4, -0.3, 0.2};
  random_frame(&g, frame);
  straight_chain(&c, NB, frame, origin);
  perturb_chain(&c, &g, 0.02, 0.1);
  static double Jg[N6 * N6];
  memset(Jg, 0, sizeof Jg);
  for (size_t n = 0; n < c.nl; n++) {
    const ms__link *lk = &c.links[n];
    double J[144];
    ms__elastica_link_jacobian(lk, ms__elastica_default_penalty(lk), c.pos, c.axes, c.radius, J);
    const size_t at[2] = {6 * lk->i, 6 * lk->j};
    for (int r = 0; r < 12; r++)
      for (int q = 0; q < 12; q++) Jg[(at[r / 6] + r % 6) * N6 + at[q / 6] + q % 6] += J[r * 12 + q];
  }
  double jmax = max_abs(Jg, N6 * N6), X = 0;
  for (size_t p = 0; p < c.np; p++) X += norm(c.pos + 3 * p) + c.radius[p];
  /* rounding as in check_jacobian, with X the sum of all coordinate sizes
   * and arms up to X */
  double h = 1e-5, round = 4 * EPS * X * 2 * shear_k() * (1 + X) / h;
  double d1[N6], d2[N6];
  for (size_t col = 0; col < N6; col++) {
    chain_fd(&c, col, h, d1);
    chain_fd(&c, col, 2 * h, d2);
    for (size_t r = 0; r < N6; r++) {
      double trunc = fabs(d2[r] - d1[r]) / 3;
      assert_true(trunc <= 1e-8 * jmax);
      assert_close(Jg[r * N6 + col], d1[r], 0, 2 * trunc + round);
    }
  }
}

/* Exact identities of the Jacobian: a common translation changes nothing; a
 * common infinitesimal rotation w (dY = w x Y, dphi = w) turns every output
 * by w x (.). */
static void test_jacobian_rigid_modes(void **state) {
  (void)state;
  ms_rng g = {606};
  for (int trial = 0; trial < 20; trial++) {
    chain c;
    double frame[9], yi[3], w[3], Dv[3];
    random_frame(&g, frame);
    random_vector(&g, 4, yi);
    random_vector(&g, 0.3, w);
    random_vector(&g, 0.05, Dv);
    Dv[0] += LINK;
    place_link(&c, BEAD, SPHERE, frame, yi, w, Dv);
    double k = 2 * shear_k(), J[144], f[12], v[3], om[3], x[12];
    ms__elastica_link_jacobian(&c.links[0], k, c.pos, c.axes, c.radius, J);
    ms__elastica_link_forces(&c.links[0], k, c.pos, c.axes, c.radius, f);
    random_vector(&g, 1, v);
    random_vector(&g, 1, om);
    double jmax = max_abs(J, 144);
    /* translation (v, 0, v, 0) */
    for (int r = 0; r < 12; r++) {
      double s = 0;
      for (int m = 0; m < 3; m++) s += (J[r * 12 + m] + J[r * 12 + 6 + m]) * v[m];
      /* 12 products with entries <= jmax: rounding 12 eps jmax, and the
       * entries themselves carry cancellations of order 64 eps jmax */
      assert_close(s, 0, 0, 64 * EPS * jmax * 12);
    }
    /* rotation about the origin */
    double wy[3];
    cross(om, c.pos, wy);
    for (int m = 0; m < 3; m++) {
      x[m] = wy[m];
      x[3 + m] = om[m];
      x[9 + m] = om[m];
    }
    cross(om, c.pos + 3, wy);
    for (int m = 0; m < 3; m++) x[6 + m] = wy[m];
    double xmax = max_abs(x, 12);
    for (int b = 0; b < 4; b++) {
      double want[3];
      cross(om, f + 3 * b, want);
      for (int m = 0; m < 3; m++) {
        double s = 0;
        for (int col = 0; col < 12; col++) s += J[(3 * b + m) * 12 + col] * x[col];
        assert_close(s, want[m], 0, 64 * EPS * jmax * xmax * 12);
      }
    }
  }
}

/* At the unstressed straight state the link is a linear elastic element:
 * its Jacobian is minus the Hessian of the link energy, symmetric and
 * negative semidefinite, with exactly six zero modes (rigid motions) and six
 * stiff ones (stretch, twist, two bends, two shears). */
static void test_jacobian_straight(void **state) {
  (void)state;
  ms_rng g = {707};
  for (int trial = 0; trial < 4; trial++) {
    chain c;
    double frame[9], yi[3], w[3] = {0, 0, 0}, Dv[3] = {LINK, 0, 0};
    random_frame(&g, frame);
    random_vector(&g, 4, yi);
    place_link(&c, BEAD, trial % 2 ? SPHERE : BEAD, frame, yi, w, Dv);
    double k = 2 * shear_k(), J[144], A[144], ev[12], work[256];
    ms__elastica_link_jacobian(&c.links[0], k, c.pos, c.axes, c.radius, J);
    double jmax = max_abs(J, 144);
    for (int r = 0; r < 12; r++)
      for (int s = 0; s < 12; s++) {
        /* entries are sums of a few products: rounding 64 eps jmax */
        assert_close(J[r * 12 + s], J[s * 12 + r], 0, 64 * EPS * jmax);
        A[r * 12 + s] = -J[r * 12 + s];
      }
    int n = 12, lwork = 256, info = 0;
    dsyev_("N", "U", &n, A, &n, ev, work, &lwork, &info);
    assert_int_equal(info, 0);
    /* dsyev's backward error is a few n eps ||A||; the softest deformation
     * mode is the twist, 2 C / l = 17 >> 1e-10 ||A|| ~ 1e-5. */
    double zero = 1e-10 * fabs(ev[11]);
    int nzero = 0, npos = 0;
    for (int m = 0; m < 12; m++) {
      if (fabs(ev[m]) <= zero)
        nzero++;
      else if (ev[m] > 0)
        npos++;
    }
    assert_int_equal(nzero, 6);
    assert_int_equal(npos, 6);
    /* the twist mode: particles counter-rotating about t0 */
    double x[12] = {0};
    for (int m = 0; m < 3; m++) {
      x[3 + m] = -frame[m];
      x[9 + m] = frame[m];
    }
    for (int r = 0; r < 12; r++) {
      double s = 0;
      for (int col = 0; col < 12; col++) s += J[r * 12 + col] * x[col];
      double want = r >= 3 && r < 6 ? 2 * TWIST / LINK * frame[r - 3]
                    : r >= 9         ? -2 * TWIST / LINK * frame[r - 9]
                                     : 0.0;
      assert_close(s, want, 0, 64 * EPS * jmax);
    }
  }
}

/* Length error: |D.t0 - l| / l, the worst link, equal from all three entry
 * points; the tension it produces is k (D.t0 - l). */
static void test_length_error(void **state) {
  (void)state;
  ms_rng g = {11};
  chain c;
  double frame[9], origin[3] = {1, 2, 3};
  random_frame(&g, frame);
  straight_chain(&c, 5, frame, origin);
  /* stretch link 2 by e2, compress link 4 (to the sphere) by e4 */
  const double e2 = 3.7e-4, e4 = -6.1e-4;
  for (size_t n = 3; n < c.np; n++)
    for (int k = 0; k < 3; k++) c.pos[3 * n + k] += e2 * LINK * frame[k];
  for (int k = 0; k < 3; k++) c.pos[3 * 5 + k] += e4 * LINK * frame[k];
  double F[3 * MAXP], T[3 * MAXP], err;
  forces_of(&c, NULL, F, T, &err);
  /* positions |Y| <= 20 round to eps 20, so the stretch has absolute error
   * ~8 eps 20, relative to l: 8 eps 20 / l */
  double tol = 8 * EPS * 20 / LINK;
  assert_close(err, fabs(e4), 0, tol);
  assert_close(ms__elastica_length_error(c.nl, c.links, c.pos, c.axes, c.radius), fabs(e4), 0,
               tol);
  ms__elastica_diag d;
  ms__elastica_diagnostics(c.nl, c.links, NULL, c.pos, c.axes, c.radius, &d);
  assert_close(d.max_len_err, fabs(e4), 0, tol);
  assert_int_equal(d.worst_len, 4);
  /* tension of link 2 pulls particle 2 towards 3 (along +t): F.t0 = k e2 l;
   * particle 2 also feels link 1 (unstretched) */
  double k = ms__elastica_default_penalty(&c.links[2]);
  assert_close(dot(F + 3 * 2, frame), k * e2 * LINK, 0, tol * LINK * k);
  /* a compressed link pushes: force on particle 4 from link 4 is along -t;
   * particle 4 = j of link 3 (unstretched) and i of link 4 */
  assert_close(dot(F + 3 * 4, frame), k * e4 * LINK, 0, tol * LINK * k);
  /* max_len_err may be NULL */
  ms__elastica_forces(c.nl, c.links, NULL, c.pos, c.axes, c.radius, F, T, NULL);
}

/* The forces add to what the arrays hold; a penalty array is honoured. */
static void test_accumulate_and_penalty(void **state) {
  (void)state;
  ms_rng g = {13};
  chain c;
  double frame[9], origin[3] = {0, 0, 0};
  random_frame(&g, frame);
  straight_chain(&c, 4, frame, origin);
  perturb_chain(&c, &g, 0.01, 0.05);
  double F[3 * MAXP], T[3 * MAXP], F0[3 * MAXP], T0[3 * MAXP], err;
  forces_of(&c, NULL, F0, T0, &err);
  for (size_t m = 0; m < 3 * c.np; m++) {
    F[m] = 1.25 * (double)m - 3;
    T[m] = -0.5 * (double)m + 2;
  }
  ms__elastica_forces(c.nl, c.links, NULL, c.pos, c.axes, c.radius, F, T, NULL);
  double sF = max_abs(F0, 3 * c.np), sT = max_abs(T0, 3 * c.np);
  for (size_t m = 0; m < 3 * c.np; m++) {
    /* one extra addition: 2 eps of the larger operand */
    assert_close(F[m], 1.25 * (double)m - 3 + F0[m], 0, 4 * EPS * (sF + 40));
    assert_close(T[m], -0.5 * (double)m + 2 + T0[m], 0, 4 * EPS * (sT + 40));
  }
  /* penalty 3x the default triples the tension of every link */
  double pen[MAXP], f1[12], f3[12];
  for (size_t n = 0; n < c.nl; n++) pen[n] = 3 * ms__elastica_default_penalty(&c.links[n]);
  double Fp[3 * MAXP], Tp[3 * MAXP];
  forces_of(&c, pen, Fp, Tp, &err);
  for (size_t n = 0; n < c.nl; n++) {
    const ms__link *lk = &c.links[n];
    ms__elastica_link_forces(lk, ms__elastica_default_penalty(lk), c.pos, c.axes, c.radius, f1);
    ms__elastica_link_forces(lk, pen[n], c.pos, c.axes, c.radius, f3);
    const double *t0 = c.axes + 9 * lk->i;
    assert_close(dot(f3, t0), 3 * dot(f1, t0), 8 * EPS, 8 * EPS * sF);
  }
}

/* The default penalty is 2 x 12 kappa / l^3 (elastica.c for why). */
static void test_default_penalty(void **state) {
  (void)state;
  ms__link lk = {0, 1, 0.23, 2.385, 1.7};
  assert_close(ms__elastica_default_penalty(&lk), 24 * 2.385 / (0.23 * 0.23 * 0.23), 4 * EPS, 0);
  assert_true(ms__elastica_default_penalty(NULL) == 0.0);
}

/* The paper's chain compressed by its own dipoles: N = 15 beads 2a + l apart
 * along a field of magnitude H (collinear, so every moment lies along the
 * axis and (3)-(4) reduce to scalars; the force between dipoles on the axis
 * is -6 mu0 m_n m_q / (4 pi r^4), attractive). A static chain balances the
 * attraction across every cut by its links, so the compression of link k is
 * the sum of the pair forces across it. Checks the two claims of the
 * design: |lambda1| l^2/kappa is small enough that dropping the lambda1
 * terms of (7)-(8) costs < 1e-3 (they act at a tenth of it), and the
 * default penalty keeps the length error below the paper's 1e-3. */
static void chain_tension(int N, double a, double l, double chi, double mu0, double H,
                          double *tmax, double *minf_tinf) {
  double d = 2 * a + l, V = 4.0 / 3.0 * M_PI * a * a * a, m[64];
  for (int n = 0; n < N; n++) m[n] = V * chi * H;
  /* Jacobi iteration: contraction factor V chi zeta(3) / (pi d^3) ~ 0.15,
   * so 200 sweeps converge to rounding */
  for (int it = 0; it < 200; it++) {
    double nm[64];
    for (int n = 0; n < N; n++) {
      double h = H;
      for (int q = 0; q < N; q++)
        if (q != n) {
          double r = fabs((double)(n - q)) * d;
          h += 2 * m[q] / (4 * M_PI * r * r * r);
        }
      nm[n] = V * chi * h;
    }
    memcpy(m, nm, (size_t)N * sizeof(double));
  }
  *tmax = 0;
  for (int cut = 0; cut + 1 < N; cut++) {
    double t = 0;
    for (int n = 0; n <= cut; n++)
      for (int q = cut + 1; q < N; q++) {
        double r = (q - n) * d;
        t += 6 * mu0 * m[n] * m[q] / (4 * M_PI * r * r * r * r);
      }
    if (t > *tmax) *tmax = t;
  }
  /* infinite chain, an upper bound: m_inf = V chi H / (1 - V chi zeta(3) / (pi d^3)),
   * tension 6 mu0 m_inf^2 zeta(3) / (4 pi d^4) */
  const double zeta3 = 1.2020569031595942;
  double minf = V * chi * H / (1 - V * chi * zeta3 / (M_PI * d * d * d));
  *minf_tinf = 6 * mu0 * minf * minf * zeta3 / (4 * M_PI * d * d * d * d);
}

static void test_tension_estimate(void **state) {
  (void)state;
  ms_dimensionless dd;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_dimensionless_default(&dd);
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&dd, &sp, &fp), MS_OK);
  ms__link lk = {0, 1, sp.link_length, sp.kappa, sp.twist_modulus};
  double k = ms__elastica_default_penalty(&lk), l = sp.link_length;
  /* field magnitude H0 (field along the chain) and sqrt(1 + h0^2) H0, the
   * largest magnitude of (23) and (26) */
  const double scale[2] = {1.0, sqrt(1 + dd.h0 * dd.h0)};
  for (int s = 0; s < 2; s++) {
    double T, Tinf;
    chain_tension(sp.n_beads, sp.bead_radius, l, sp.chi, fp.mu0, scale[s] * fp.H0, &T, &Tinf);
    double eps = T * l * l / sp.kappa, lerr = T / (k * l);
    printf("# |H| = %.6g: max link compression %.6g (infinite chain %.6g), "
           "|lambda1| l^2/kappa = %.4g, length error at the default penalty = %.4g\n",
           scale[s] * fp.H0, T, Tinf, eps, lerr);
    assert_true(T > 0 && T <= Tinf * (1 + 1e-12)); /* finite chain below the infinite one */
    assert_true(eps / 10 < 1e-3);                  /* dropped lambda1 terms below 1e-3 */
    assert_true(lerr < 1e-3);                      /* the paper's length tolerance */
  }
}

/* Diagnostics of a bent, stretched link; non-finite input shows as +Inf. */
static void test_diagnostics(void **state) {
  (void)state;
  ms_rng g = {17};
  chain c;
  double frame[9], yi[3] = {0.3, -0.2, 0.1}, w[3], Dv[3] = {LINK * (1 + 2e-4), 0, 0};
  random_frame(&g, frame);
  const double alpha = 0.12;
  for (int k = 0; k < 3; k++) w[k] = alpha * frame[6 + k];
  place_link(&c, BEAD, SPHERE, frame, yi, w, Dv);
  double k = 5 * shear_k();
  ms__elastica_diag d;
  ms__elastica_diagnostics(1, c.links, &k, c.pos, c.axes, c.radius, &d);
  /* |theta| = sin(alpha) for a rotation by alpha; rounding of the frames */
  assert_close(d.max_rotation, sin(alpha), 0, 16 * EPS);
  double tol = 8 * EPS * 10 / LINK;
  assert_close(d.max_len_err, 2e-4, 0, tol);
  assert_close(d.max_tension, k * 2e-4 * LINK * LINK * LINK / KAPPA, 0,
               tol * k * LINK * LINK * LINK / KAPPA);
  assert_int_equal(d.worst_len, 0);

  double err;
  chain bad = c;
  bad.pos[4] = NAN;
  double F[6], T[6];
  forces_of(&bad, NULL, F, T, &err);
  assert_true(isinf(err) && err > 0);
  assert_true(isinf(ms__elastica_length_error(1, bad.links, bad.pos, bad.axes, bad.radius)));
  ms__elastica_diagnostics(1, bad.links, NULL, bad.pos, bad.axes, bad.radius, &d);
  assert_true(isinf(d.max_len_err) && isinf(d.max_rotation) && isinf(d.max_tension));
  /* a NaN axis that does not enter D.t0 still shows in the length error */
  bad = c;
  bad.axes[9 + 4] = NAN; /* p1 */
  forces_of(&bad, NULL, F, T, &err);
  assert_true(isinf(err));
  /* missing arrays: nothing computed, reported as +Inf */
  ms__elastica_forces(1, c.links, NULL, NULL, c.axes, c.radius, F, T, &err);
  assert_true(isinf(err));
  assert_true(isinf(ms__elastica_length_error(1, c.links, c.pos, NULL, c.radius)));
  /* no links: zero */
  ms__elastica_forces(0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &err);
  assert_true(err == 0.0);
}

/* Every invalid field is refused with a message naming the link. */
static void test_validate(void **state) {
  (void)state;
  chain c;
  double frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, origin[3] = {0, 0, 0};
  straight_chain(&c, 3, frame, origin);
  char msg[MS_MSG_LEN];
  double pen[MAXP];
  for (size_t n = 0; n < c.nl; n++) pen[n] = ms__elastica_default_penalty(&c.links[n]);
  assert_status(ms__elastica_validate(c.np, c.nl, c.links, NULL, c.radius, msg), MS_OK);
  assert_status(ms__elastica_validate(c.np, c.nl, c.links, pen, c.radius, NULL), MS_OK);
  assert_status(ms__elastica_validate(c.np, 0, NULL, NULL, NULL, msg), MS_OK);
  assert_status(ms__elastica_validate(c.np, c.nl, NULL, NULL, c.radius, msg), MS_ERR_NULL);
  assert_status(ms__elastica_validate(c.np, c.nl, c.links, NULL, NULL, msg), MS_ERR_NULL);

  struct {
    int field;
    double value;
    ms_status want;
  } cases[] = {
      {0, 0.0, MS_ERR_INVALID},  {0, -0.2, MS_ERR_INVALID}, {0, NAN, MS_ERR_NONFINITE},
      {1, 0.0, MS_ERR_INVALID},  {1, -1, MS_ERR_INVALID},   {1, INFINITY, MS_ERR_NONFINITE},
      {2, -1e-9, MS_ERR_INVALID}, {2, NAN, MS_ERR_NONFINITE}, {0, 1e-110, MS_ERR_INVALID},
  };
  for (size_t m = 0; m < sizeof cases / sizeof cases[0]; m++) {
    chain d = c;
    ms__link *lk = &d.links[2];
    double *f = cases[m].field == 0 ? &lk->length : cases[m].field == 1 ? &lk->kappa : &lk->twist;
    *f = cases[m].value;
    msg[0] = 0;
    assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg), cases[m].want);
    assert_non_null(strstr(msg, "link 2"));
  }
  /* twist may be zero */
  chain d = c;
  d.links[1].twist = 0.0;
  assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg), MS_OK);
  /* indices */
  d = c;
  d.links[1].j = d.np;
  assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "link 1"));
  d = c;
  d.links[0].i = d.links[0].j;
  assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "link 0"));
  /* radii */
  d = c;
  d.radius[3] = 0.0;
  assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "particle 3"));
  d.radius[3] = NAN;
  assert_status(ms__elastica_validate(d.np, d.nl, d.links, NULL, d.radius, msg),
                MS_ERR_NONFINITE);
  /* penalties */
  pen[1] = 0.0;
  assert_status(ms__elastica_validate(c.np, c.nl, c.links, pen, c.radius, msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "link 1"));
  pen[1] = NAN;
  assert_status(ms__elastica_validate(c.np, c.nl, c.links, pen, c.radius, msg),
                MS_ERR_NONFINITE);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_straight_chain_unstressed),
      cmocka_unit_test(test_rigid_motion),
      cmocka_unit_test(test_pure_bend),
      cmocka_unit_test(test_pure_twist),
      cmocka_unit_test(test_lateral_offset),
      cmocka_unit_test(test_matches_model_formulas),
      cmocka_unit_test(test_balance),
      cmocka_unit_test(test_energy_translation),
      cmocka_unit_test(test_energy_small_rotation),
      cmocka_unit_test(test_jacobian_fd),
      cmocka_unit_test(test_jacobian_chain),
      cmocka_unit_test(test_jacobian_rigid_modes),
      cmocka_unit_test(test_jacobian_straight),
      cmocka_unit_test(test_length_error),
      cmocka_unit_test(test_accumulate_and_penalty),
      cmocka_unit_test(test_default_penalty),
      cmocka_unit_test(test_tension_estimate),
      cmocka_unit_test(test_diagnostics),
      cmocka_unit_test(test_validate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
