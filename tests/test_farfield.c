/* The far-field unit: (A1)-(A4) against exact point-force flows, the algebra
 * of the split, invariances, the predictions (27)-(30), the running mean and
 * the error paths. */
#include "ms_test.h"

#include <magswim/farfield.h>

#include <float.h>
#include <stdint.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define EPS DBL_EPSILON

/* ---- exact references, written from the Oseen tensor ---- */

/* Adds J(r) F, J_ik = (delta_ik / r + r_i r_k / r^3) / (8 pi eta): the flow
 * of a point force F at distance r. */
static void add_stokeslet(const double r[3], const double F[3], double eta, double u[3]) {
  double rr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  double rF = r[0] * F[0] + r[1] * F[1] + r[2] * F[2];
  for (int i = 0; i < 3; i++) u[i] += (F[i] / rr + r[i] * rF / (rr * rr * rr)) / (8 * M_PI * eta);
}

/* Adds the flow of a point force dipole with force density G_kj d_j delta:
 * u_i = G_kj d_j J_ik(r), with d_j J_ik = (-delta_ik r_j + delta_ij r_k +
 * delta_jk r_i) / r^3 - 3 r_i r_j r_k / r^5 (over 8 pi eta). Any G: no split,
 * no projection. test_point_dipole_is_force_pair_limit checks it by finite
 * differences of add_stokeslet. */
static void add_point_dipole(const double r[3], const double G[9], double eta, double u[3]) {
  double rr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  double r3 = rr * rr * rr, r5 = r3 * rr * rr;
  for (int i = 0; i < 3; i++) {
    double s = 0;
    for (int j = 0; j < 3; j++) {
      for (int k = 0; k < 3; k++) {
        double d = (-(i == k) * r[j] + (i == j) * r[k] + (j == k) * r[i]) / r3 -
                   3 * r[i] * r[j] * r[k] / r5;
        s += G[3 * k + j] * d;
      }
    }
    u[i] += s / (8 * M_PI * eta);
  }
}

/* Adds the rotlet tau x r / (8 pi eta r^3), the flow of a point torque. */
static void add_rotlet(const double r[3], const double tau[3], double eta, double u[3]) {
  double rr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  double c[3] = {tau[1] * r[2] - tau[2] * r[1], tau[2] * r[0] - tau[0] * r[2],
                 tau[0] * r[1] - tau[1] * r[0]};
  for (int i = 0; i < 3; i++) u[i] += c[i] / (8 * M_PI * eta * rr * rr * rr);
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static double maxabs(const double *v, size_t k) {
  double m = 0;
  for (size_t i = 0; i < k; i++) m = fmax(m, fabs(v[i]));
  return m;
}

/* Rodrigues: rotation by angle about the unit vector along axis. */
static void rotation(const double axis[3], double angle, double R[9]) {
  double n = norm3(axis), k[3] = {axis[0] / n, axis[1] / n, axis[2] / n};
  double c = cos(angle), s = sin(angle);
  double K[9] = {0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0};
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) R[3 * i + j] = c * (i == j) + s * K[3 * i + j] + (1 - c) * k[i] * k[j];
  }
}

static void matvec(const double R[9], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

/* out = R G R^T */
static void conjugate(const double R[9], const double G[9], double out[9]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      double s = 0;
      for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) s += R[3 * i + a] * G[3 * a + b] * R[3 * j + b];
      }
      out[3 * i + j] = s;
    }
  }
}

/* ---- test configurations ---- */

#define NMAX 16

typedef struct config {
  const char *name;
  size_t n;
  double pos[3 * NMAX], force[3 * NMAX], torque[3 * NMAX], stresslet[9 * NMAX];
  int has_torque, has_stresslet;
  double yref[3];
  double rho; /* max |Y_n - Y_ref|: the extent the expansion is in */
} config;

static void finish_config(config *c) {
  c->rho = 0;
  for (size_t p = 0; p < c->n; p++) {
    double d[3] = {c->pos[3 * p] - c->yref[0], c->pos[3 * p + 1] - c->yref[1],
                   c->pos[3 * p + 2] - c->yref[2]};
    c->rho = fmax(c->rho, norm3(d));
  }
}

/* F at Y_ref + c + d/2 and -F at Y_ref + c - d/2: a force dipole whose centre
 * is off the reference point (as the tail is off the tethered sphere), so
 * the quadrupole about Y_ref does not vanish. */
static void force_dipole(config *c) {
  memset(c, 0, sizeof *c);
  c->name = "force dipole";
  c->n = 2;
  const double y[3] = {2.385, -1.2, 0.7}, off[3] = {0.8, -0.5, 0.3}, d[3] = {0.9, 0.4, -0.7},
               F[3] = {0.6, -1.3, 0.45};
  for (int k = 0; k < 3; k++) {
    c->yref[k] = y[k];
    c->pos[k] = y[k] + off[k] + 0.5 * d[k];
    c->pos[3 + k] = y[k] + off[k] - 0.5 * d[k];
    c->force[k] = F[k];
    c->force[3 + k] = -F[k];
  }
  finish_config(c);
}

/* Two couples of arm 2b, +-f e2 at +-b e1 and -+f e1 at +-b e2, rotated by
 * R and centred at Y_ref + off: a pure rotlet of torque 4 f b R e3 (their
 * stresslets cancel) plus higher multipoles. */
static void rotlet_pair(config *c, double R[9], double *fb) {
  memset(c, 0, sizeof *c);
  c->name = "rotlet pair";
  c->n = 4;
  const double y[3] = {-0.37, 1.9, 4.2}, off[3] = {-0.6, 0.35, 0.5}, axis[3] = {0.3, -0.8, 0.52};
  const double f = 1.37, b = 0.71;
  rotation(axis, 0.93, R);
  *fb = f * b;
  const double arm[4][3] = {{b, 0, 0}, {-b, 0, 0}, {0, b, 0}, {0, -b, 0}};
  const double frc[4][3] = {{0, f, 0}, {0, -f, 0}, {-f, 0, 0}, {f, 0, 0}};
  for (int p = 0; p < 4; p++) {
    double ra[3], rf[3];
    matvec(R, arm[p], ra);
    matvec(R, frc[p], rf);
    for (int k = 0; k < 3; k++) {
      c->pos[3 * p + k] = y[k] + off[k] + ra[k];
      c->force[3 * p + k] = rf[k];
    }
  }
  for (int k = 0; k < 3; k++) c->yref[k] = y[k];
  finish_config(c);
}

/* n points uniform in the unit ball about centre, forces in [-1, 1]^3 with
 * their mean removed (zero total force); optionally random torques and
 * symmetric traceless stresslets. Y_ref is the first point, as the
 * tethered sphere is one of a swimmer's particles. */
static void random_set(config *c, size_t n, const double centre[3], int full, uint64_t seed) {
  memset(c, 0, sizeof *c);
  c->name = full ? "random forces, torques, stresslets" : "random zero-sum forces";
  c->n = n;
  ms_rng rng = {seed};
  double mean[3] = {0, 0, 0};
  for (size_t p = 0; p < n; p++) {
    double u[3];
    do {
      for (int k = 0; k < 3; k++) u[k] = ms_rng_range(&rng, -1, 1);
    } while (norm3(u) > 1);
    for (int k = 0; k < 3; k++) {
      c->pos[3 * p + k] = centre[k] + u[k];
      c->force[3 * p + k] = ms_rng_range(&rng, -1, 1);
      mean[k] += c->force[3 * p + k] / (double)n;
    }
  }
  for (size_t p = 0; p < n; p++) {
    for (int k = 0; k < 3; k++) c->force[3 * p + k] -= mean[k];
  }
  if (full) {
    c->has_torque = c->has_stresslet = 1;
    for (size_t p = 0; p < n; p++) {
      for (int k = 0; k < 3; k++) c->torque[3 * p + k] = ms_rng_range(&rng, -0.5, 0.5);
      double *S = c->stresslet + 9 * p;
      for (int i = 0; i < 3; i++) {
        for (int j = i; j < 3; j++) S[3 * i + j] = S[3 * j + i] = ms_rng_range(&rng, -0.5, 0.5);
      }
      double t3 = (S[0] + S[4] + S[8]) / 3;
      S[0] -= t3;
      S[4] -= t3;
      S[8] -= t3;
    }
  }
  for (int k = 0; k < 3; k++) c->yref[k] = c->pos[k];
  finish_config(c);
}

static void total_of(const config *c, const double yref[3], double GT[9], double F[3]) {
  assert_status(ms_farfield_total(c->n, c->pos, c->force, c->has_torque ? c->torque : NULL,
                                  c->has_stresslet ? c->stresslet : NULL, yref, GT, F),
                MS_OK);
}

/* Round-off scale of G^T: the sum of the magnitudes of its terms. */
static double gt_scale(const config *c, const double yref[3]) {
  double s = 0;
  for (size_t p = 0; p < c->n; p++) {
    double d[3] = {yref[0] - c->pos[3 * p], yref[1] - c->pos[3 * p + 1],
                   yref[2] - c->pos[3 * p + 2]};
    s += norm3(c->force + 3 * p) * norm3(d);
    if (c->has_torque) s += norm3(c->torque + 3 * p);
    if (c->has_stresslet) s += maxabs(c->stresslet + 9 * p, 9) * 3;
  }
  return s;
}

/* The exact flow of the configuration at x (absolute position). */
static void exact_flow(const config *c, const double x[3], double eta, double u[3]) {
  u[0] = u[1] = u[2] = 0;
  for (size_t p = 0; p < c->n; p++) {
    double r[3] = {x[0] - c->pos[3 * p], x[1] - c->pos[3 * p + 1], x[2] - c->pos[3 * p + 2]};
    add_stokeslet(r, c->force + 3 * p, eta, u);
    if (c->has_torque) add_rotlet(r, c->torque + 3 * p, eta, u);
    if (c->has_stresslet) add_point_dipole(r, c->stresslet + 9 * p, eta, u);
  }
}

/* ---- A4 against exact flows ---- */

/* The test helper itself: a point dipole G at Y is the limit of the force
 * pairs G_.j at Y - delta e_j and -G_.j at Y + delta e_j, each of which has
 * the dipole G_.j e_j^T about Y by (A1). Central differences err by about
 * (delta/r)^2 times the third-derivative factor of 1/r (<= ~20), 2e-8 here
 * for delta/r = 3e-5; rounding adds eps |J| / delta, below 1e-11 relative. */
static void test_point_dipole_is_force_pair_limit(void **state) {
  (void)state;
  const double eta = 0.83, G[9] = {0.7, -1.1, 0.35, 0.42, -0.2, 1.3, -0.9, 0.15, 0.6};
  const double r[3] = {1.3, -2.1, 0.8}, delta = 1e-4;
  double u[3] = {0, 0, 0}, ufd[3] = {0, 0, 0};
  add_point_dipole(r, G, eta, u);
  for (int j = 0; j < 3; j++) {
    double col[3] = {G[j], G[3 + j], G[6 + j]}, neg[3] = {-col[0], -col[1], -col[2]};
    double rp[3] = {r[0], r[1], r[2]}, rm[3] = {r[0], r[1], r[2]};
    rp[j] += delta;
    rm[j] -= delta;
    double up[3] = {0, 0, 0}, um[3] = {0, 0, 0};
    add_stokeslet(rp, col, eta, up);
    add_stokeslet(rm, neg, eta, um);
    for (int i = 0; i < 3; i++) ufd[i] += (up[i] + um[i]) / (2 * delta);
  }
  double scale = maxabs(G, 9) / (8 * M_PI * eta * pow(norm3(r), 2));
  for (int i = 0; i < 3; i++) assert_close(ufd[i], u[i], 0, 2e-8 * scale);
}

/* A4 at x for a dipole placed at Y_ref is that dipole's exact flow: the
 * trace gives no flow, the split loses nothing, and a pure torque gives the
 * textbook rotlet tau x r / (8 pi eta r^3). Both sides are a few dozen
 * roundings of terms of size |G| / (8 pi eta r^2): 64 eps of that. */
static void test_a4_is_point_dipole_flow(void **state) {
  (void)state;
  const double eta = 1.7, G[9] = {1.2, 0.4, -0.75, -0.3, -0.45, 0.9, 0.25, -1.05, 0.8};
  const double xs[4][3] = {{2.385, 0.3, -1.1}, {0, 0, 4.2}, {-3.3, 2.2, 0.1}, {0.2, -0.5, 0.05}};
  for (int t = 0; t < 4; t++) {
    const double *x = xs[t];
    double u[3] = {0, 0, 0}, v[3], vs[3], GS[9], GA[9], tr;
    add_point_dipole(x, G, eta, u);
    assert_status(ms_farfield_flow(G, G, eta, x, v), MS_OK);
    assert_status(ms_farfield_split(G, GS, GA, &tr), MS_OK);
    assert_status(ms_farfield_flow(GS, GA, eta, x, vs), MS_OK);
    double scale = maxabs(G, 9) / (8 * M_PI * eta * pow(norm3(x), 2));
    for (int i = 0; i < 3; i++) {
      assert_close(v[i], u[i], 0, 64 * EPS * scale);
      assert_close(vs[i], v[i], 0, 64 * EPS * scale);
    }
    /* rotlet */
    const double tau[3] = {0.61, -1.4, 0.37};
    double Gt[9], ur[3] = {0, 0, 0}, vr[3];
    assert_status(ms_farfield_dipole(NULL, tau, Gt), MS_OK);
    add_rotlet(x, tau, eta, ur);
    assert_status(ms_farfield_flow(Gt, Gt, eta, x, vr), MS_OK);
    double rs = norm3(tau) / (8 * M_PI * eta * pow(norm3(x), 2));
    for (int i = 0; i < 3; i++) assert_close(vr[i], ur[i], 0, 32 * EPS * rs);
  }
}

/* Least-squares slope of log y against log x. */
static double loglog_slope(const double *x, const double *y, int n) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int k = 0; k < n; k++) {
    double a = log(x[k]), b = log(y[k]);
    sx += a;
    sy += b;
    sxx += a * a;
    sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/* The relative difference between the exact flow of a force-free set and
 * (A4) at Y_ref + h e is (next multipole)/(dipole) = c1 rho/h (1 + c2 rho/h
 * + ...), c1, c2 of order one. Over h in [100 rho, 1000 rho] the local
 * log-log slope is -1 - c2 rho/h: within 0.05 of -1 unless |c2| > 5, i.e.
 * unless the leading flow nearly vanishes in that direction. The test
 * guards that premise: |v_A4| must be at least 5 % of |G^T| / (8 pi eta h^2)
 * (directions on the nodal cones of the dipole flow are not fit for a
 * relative error). Round-off: the exact sum cancels terms of size
 * |F|/(8 pi eta h) down to |F| rho/h^2, so it is good to eps h/rho ~ 1e-13
 * relative, negligible against rho/h >= 1e-3. */
static void check_one_over_h(const config *c, double eta) {
  const double dirs[6][3] = {{1, 0, 0},     {0, 1, 0},     {0, 0, 1},
                             {1, 2, 3},     {-2, 1, 0.5},  {0.3, -1, -2}};
  double GT[9], F[3], GS[9], GA[9];
  total_of(c, c->yref, GT, F);
  assert_status(ms_farfield_split(GT, GS, GA, NULL), MS_OK);
  /* force-free to round-off: the forces were built to cancel, with the
   * rounded mean removed (n + 2 roundings) and summed again (n more) */
  double fsum = 0;
  for (size_t p = 0; p < c->n; p++) fsum += norm3(c->force + 3 * p);
  assert_true(norm3(F) <= 2 * (c->n + 2) * EPS * fsum);
  enum { K = 11 };
  for (int d = 0; d < 6; d++) {
    double e[3] = {dirs[d][0], dirs[d][1], dirs[d][2]}, en = norm3(e);
    for (int k = 0; k < 3; k++) e[k] /= en;
    double hs[K], rel[K];
    for (int s = 0; s < K; s++) {
      double h = 100 * c->rho * pow(10.0, (double)s / (K - 1));
      double x[3] = {h * e[0], h * e[1], h * e[2]}, X[3], u[3], v[3];
      for (int k = 0; k < 3; k++) X[k] = c->yref[k] + x[k];
      exact_flow(c, X, eta, u);
      assert_status(ms_farfield_flow(GS, GA, eta, x, v), MS_OK);
      double dv[3] = {u[0] - v[0], u[1] - v[1], u[2] - v[2]};
      double lead = maxabs(GT, 9) / (8 * M_PI * eta * h * h);
      if (norm3(v) < 0.05 * lead) {
        print_error("%s, direction %d: leading flow %.3g below 5%% of its scale %.3g\n",
                    c->name, d, norm3(v), lead);
        fail();
      }
      hs[s] = h;
      rel[s] = norm3(dv) / norm3(u);
    }
    double slope = loglog_slope(hs, rel, K);
    if (!(fabs(slope + 1) <= 0.05)) {
      print_error("%s, direction %d: slope %.4f, rel %.3g .. %.3g\n", c->name, d, slope, rel[0],
                  rel[K - 1]);
      fail();
    }
    /* and it does shrink: a decade in h takes a decade off, to the margin */
    assert_true(rel[K - 1] < rel[0] * pow(10.0, -1 + 0.1));
  }
}

static void test_a4_force_dipole(void **state) {
  (void)state;
  config c;
  force_dipole(&c);
  check_one_over_h(&c, 0.91);
}

static void test_a4_rotlet_pair(void **state) {
  (void)state;
  config c;
  double R[9], fb;
  rotlet_pair(&c, R, &fb);
  double GT[9], GS[9], GA[9], T[3], e3[3] = {0, 0, 1}, want[3];
  total_of(&c, c.yref, GT, NULL);
  assert_status(ms_farfield_split(GT, GS, GA, NULL), MS_OK);
  assert_status(ms_farfield_torque(GT, T), MS_OK);
  matvec(R, e3, want);
  /* a pure rotlet: no stresslet, torque 4 f b R e3; the terms are of size
   * f (b + |off|) ~ 1.8, summed over 4 particles: 32 eps of 4 f b */
  double tol = 32 * EPS * 4 * fb * (1 + c.rho);
  for (int k = 0; k < 9; k++) assert_close(GS[k], 0, 0, tol);
  for (int k = 0; k < 3; k++) assert_close(T[k], 4 * fb * want[k], 0, tol);
  check_one_over_h(&c, 1.23);
}

static void test_a4_random_forces(void **state) {
  (void)state;
  config c;
  const double centre[3] = {0.4, -1.7, 2.2};
  random_set(&c, 10, centre, 0, 0x9e3779b97f4a7c15ULL);
  check_one_over_h(&c, 1.0);
  random_set(&c, 10, centre, 0, 0x2545f4914f6cdd1dULL);
  check_one_over_h(&c, 0.6);
}

static void test_a4_random_full(void **state) {
  (void)state;
  config c;
  const double centre[3] = {-3.1, 0.2, 1.05};
  random_set(&c, 12, centre, 1, 0x853c49e6748fea9bULL);
  check_one_over_h(&c, 1.4);
}

/* A4 is a Stokes flow: divergence-free away from the origin. Central
 * differences with delta = 1e-3 r err by ~ (delta/r)^2 x (third-derivative
 * factor <= ~100) x |G| / (8 pi eta r^3): 1e-4 of that scale; the bound is
 * 1e-3 of it. */
static void test_a4_divergence_free(void **state) {
  (void)state;
  const double eta = 1.1, G[9] = {0.3, 1.2, -0.4, 0.8, -0.9, 0.25, -0.6, 0.45, 0.7};
  const double xs[3][3] = {{2.0, -1.0, 0.5}, {-0.4, 3.3, 1.2}, {0.7, 0.2, -2.6}};
  for (int t = 0; t < 3; t++) {
    double r = norm3(xs[t]), delta = 1e-3 * r, div = 0;
    for (int j = 0; j < 3; j++) {
      double xp[3] = {xs[t][0], xs[t][1], xs[t][2]}, xm[3] = {xs[t][0], xs[t][1], xs[t][2]};
      double vp[3], vm[3];
      xp[j] += delta;
      xm[j] -= delta;
      assert_status(ms_farfield_flow(G, G, eta, xp, vp), MS_OK);
      assert_status(ms_farfield_flow(G, G, eta, xm, vm), MS_OK);
      div += (vp[j] - vm[j]) / (2 * delta);
    }
    assert_close(div, 0, 0, 1e-3 * maxabs(G, 9) / (8 * M_PI * eta * r * r * r));
  }
}

/* ---- algebra ---- */

/* Each part is one or two roundings of entries <= max|G|: the identities
 * hold to 4 eps of max|G| (8 eps for the recombination of three parts). */
static void test_split_algebra(void **state) {
  (void)state;
  ms_rng rng = {42};
  for (int rep = 0; rep < 20; rep++) {
    double G[9], GS[9], GA[9], tr;
    for (int k = 0; k < 9; k++) G[k] = ms_rng_range(&rng, -3, 3);
    assert_status(ms_farfield_split(G, GS, GA, &tr), MS_OK);
    double g = maxabs(G, 9), tol = 4 * EPS * g;
    assert_close(GS[0] + GS[4] + GS[8], 0, 0, tol);
    assert_close(tr, G[0] + G[4] + G[8], 0, tol);
    for (int i = 0; i < 3; i++) {
      assert_true(GA[4 * i] == 0.0);
      for (int j = 0; j < 3; j++) {
        assert_true(GS[3 * i + j] == GS[3 * j + i]);
        assert_true(GA[3 * i + j] == -GA[3 * j + i]);
        assert_close(GS[3 * i + j] + GA[3 * i + j] + (i == j) * tr / 3, G[3 * i + j], 0, 2 * tol);
      }
    }
    /* idempotent: the stresslet of a stresslet is itself, and so on */
    double S2[9], A2[9], t2;
    assert_status(ms_farfield_split(GS, S2, A2, &t2), MS_OK);
    assert_close(t2, 0, 0, tol);
    for (int k = 0; k < 9; k++) {
      assert_close(S2[k], GS[k], 0, tol);
      assert_true(A2[k] == 0.0);
    }
    assert_status(ms_farfield_split(GA, S2, A2, NULL), MS_OK);
    for (int k = 0; k < 9; k++) {
      assert_true(S2[k] == 0.0);
      assert_close(A2[k], GA[k], 0, tol);
    }
  }
}

/* G^n = S + A(tau): G_ij - G_ji = eps_ijk tau_k, symmetric part = the
 * symmetric traceless part of the stresslet given, torque recovered. */
static void test_particle_dipole(void **state) {
  (void)state;
  const double S[9] = {0.9, 0.3, -0.2, 0.3, -0.5, 0.7, -0.2, 0.7, -0.4};
  const double junk[9] = {1.0, 0.5, -0.2, 0.1, -0.5, 0.7, -0.2, 0.9, 0.6}; /* not sym, trace 1.1 */
  const double tau[3] = {0.8, -0.35, 1.6};
  double G[9], T[3], GS[9], GA[9], tr;
  assert_status(ms_farfield_dipole(S, tau, G), MS_OK);
  const double tol = 4 * EPS * 2; /* entries <= 1.6, one or two roundings */
  assert_close(G[5] - G[7], tau[0], 0, tol); /* eps_231 = 1 */
  assert_close(G[6] - G[2], tau[1], 0, tol); /* eps_312 = 1 */
  assert_close(G[1] - G[3], tau[2], 0, tol); /* eps_123 = 1 */
  assert_status(ms_farfield_torque(G, T), MS_OK);
  for (int k = 0; k < 3; k++) assert_close(T[k], tau[k], 0, tol);
  assert_status(ms_farfield_split(G, GS, GA, &tr), MS_OK);
  assert_close(tr, 0, 0, tol);
  for (int k = 0; k < 9; k++) assert_close(GS[k], S[k], 0, tol);
  /* a stresslet off symmetry or trace is used through its projection */
  double Gj[9], Sj[9], Aj[9];
  assert_status(ms_farfield_dipole(junk, tau, Gj), MS_OK);
  assert_status(ms_farfield_split(junk, Sj, Aj, NULL), MS_OK);
  assert_status(ms_farfield_split(Gj, GS, GA, &tr), MS_OK);
  assert_close(tr, 0, 0, tol);
  for (int k = 0; k < 9; k++) assert_close(GS[k], Sj[k], 0, tol);
  /* no stresslet: a pure rotlet */
  assert_status(ms_farfield_dipole(NULL, tau, G), MS_OK);
  assert_status(ms_farfield_split(G, GS, GA, NULL), MS_OK);
  for (int k = 0; k < 9; k++) assert_true(GS[k] == 0.0);
}

/* The sign that binds torques to forces: a point torque and the force couple
 * of the same moment give the same G^T (the four forces of rotlet_pair
 * against one particle carrying 4 f b R e3 at their centre), and the torque
 * of G^T is sum tau + (Y - Y_ref) x F. */
static void test_torque_equals_couple(void **state) {
  (void)state;
  config c;
  double R[9], fb, e3[3] = {0, 0, 1}, axis[3];
  rotlet_pair(&c, R, &fb);
  matvec(R, e3, axis);
  double centre[3] = {0, 0, 0}, tau[3];
  for (int p = 0; p < 4; p++) {
    for (int k = 0; k < 3; k++) centre[k] += c.pos[3 * p + k] / 4;
  }
  for (int k = 0; k < 3; k++) tau[k] = 4 * fb * axis[k];
  const double zero[3] = {0, 0, 0};
  double Gc[9], Gt[9];
  total_of(&c, centre, Gc, NULL);
  assert_status(ms_farfield_total(1, centre, zero, tau, NULL, centre, Gt, NULL), MS_OK);
  double fsum = 0;
  for (size_t p = 0; p < c.n; p++) fsum += norm3(c.force + 3 * p);
  /* positions ~ max|Y| round to eps max|Y|; each term F (Y_ref - Y) then
   * carries ~ 4 eps (|Y| + rho) |F|, summed over the forces */
  double tol = 16 * EPS * fsum * (maxabs(c.pos, 3 * c.n) + c.rho);
  for (int k = 0; k < 9; k++) assert_close(Gc[k], Gt[k], 0, tol);

  /* torque of G^T for a general set */
  config r;
  const double ctr[3] = {1.1, 0.4, -0.8};
  random_set(&r, 9, ctr, 1, 77);
  double GT[9], T[3], want[3] = {0, 0, 0};
  total_of(&r, r.yref, GT, NULL);
  assert_status(ms_farfield_torque(GT, T), MS_OK);
  for (size_t p = 0; p < r.n; p++) {
    const double *Y = r.pos + 3 * p, *F = r.force + 3 * p, *t = r.torque + 3 * p;
    double d[3] = {Y[0] - r.yref[0], Y[1] - r.yref[1], Y[2] - r.yref[2]};
    want[0] += t[0] + d[1] * F[2] - d[2] * F[1];
    want[1] += t[1] + d[2] * F[0] - d[0] * F[2];
    want[2] += t[2] + d[0] * F[1] - d[1] * F[0];
  }
  double s = gt_scale(&r, r.yref);
  for (int k = 0; k < 3; k++) assert_close(T[k], want[k], 0, (16 + 2 * r.n) * EPS * s);
}

/* G^T about two reference points: equal when sum F = 0, otherwise apart by
 * F_tot,i (Y2 - Y1)_j. Each G^T carries (n + 4) eps of the sum of its term
 * magnitudes (one rounding per product and difference, n per sum); the
 * bound takes twice that for the larger of the two scales. */
static void test_reference_point(void **state) {
  (void)state;
  config c;
  const double ctr[3] = {0.25, 0.5, -1.5};
  random_set(&c, 11, ctr, 1, 1234567);
  const double y1[3] = {0.9, -0.3, 2.0}, y2[3] = {-1.4, 0.7, -0.6};
  double G1[9], G2[9], F1[3], F2[3];
  total_of(&c, y1, G1, F1);
  total_of(&c, y2, G2, F2);
  double tol = 2 * (c.n + 4) * EPS * fmax(gt_scale(&c, y1), gt_scale(&c, y2));
  for (int k = 0; k < 9; k++) assert_close(G2[k], G1[k], 0, tol);

  /* unbalance it: add a force to one particle */
  const double extra[3] = {0.37, -0.81, 0.52};
  for (int k = 0; k < 3; k++) c.force[9 + k] += extra[k];
  total_of(&c, y1, G1, F1);
  total_of(&c, y2, G2, F2);
  tol = 2 * (c.n + 4) * EPS * fmax(gt_scale(&c, y1), gt_scale(&c, y2));
  double fs = 0;
  for (size_t p = 0; p < c.n; p++) fs += norm3(c.force + 3 * p);
  for (int i = 0; i < 3; i++) {
    assert_close(F1[i], extra[i], 0, (c.n + 2) * EPS * fs);
    assert_true(F1[i] == F2[i]);
    for (int j = 0; j < 3; j++) {
      assert_close(G2[3 * i + j] - G1[3 * i + j], F1[i] * (y2[j] - y1[j]), 0, tol);
    }
  }
  /* one particle at Y_ref: G^T is its own dipole */
  double Gd[9], Gt[9];
  assert_status(ms_farfield_dipole(c.stresslet, c.torque, Gd), MS_OK);
  assert_status(ms_farfield_total(1, c.pos, c.force, c.torque, c.stresslet, c.pos, Gt, NULL),
                MS_OK);
  for (int k = 0; k < 9; k++) assert_true(Gt[k] == Gd[k]);
}

/* Rotating the whole configuration about a point rotates G^T as a tensor,
 * and the flow with it: v(R x; R G R^T) = R v(x; G). A reflection does the
 * same when the torques turn as pseudovectors (tau -> det(P) P tau). Each
 * rotated quantity carries ~4 eps, each G^T term two of them plus the sum:
 * (20 + 2n) eps of the term scale. */
static void transform(const config *c, const double P[9], double det, const double o[3],
                      config *out) {
  *out = *c;
  for (size_t p = 0; p < c->n; p++) {
    double d[3] = {c->pos[3 * p] - o[0], c->pos[3 * p + 1] - o[1], c->pos[3 * p + 2] - o[2]}, rd[3];
    matvec(P, d, rd);
    for (int k = 0; k < 3; k++) out->pos[3 * p + k] = o[k] + rd[k];
    matvec(P, c->force + 3 * p, out->force + 3 * p);
    double t[3];
    matvec(P, c->torque + 3 * p, t);
    for (int k = 0; k < 3; k++) out->torque[3 * p + k] = det * t[k];
    conjugate(P, c->stresslet + 9 * p, out->stresslet + 9 * p);
  }
  double d[3] = {c->yref[0] - o[0], c->yref[1] - o[1], c->yref[2] - o[2]}, rd[3];
  matvec(P, d, rd);
  for (int k = 0; k < 3; k++) out->yref[k] = o[k] + rd[k];
}

static void test_rotation_covariance(void **state) {
  (void)state;
  config c, rc;
  const double ctr[3] = {2.0, -0.5, 0.3}, o[3] = {-0.7, 1.9, 0.45}, axis[3] = {0.4, 1.0, -0.3};
  random_set(&c, 10, ctr, 1, 99);
  double R[9], GT[9], GR[9], want[9];
  rotation(axis, 2.1, R);
  total_of(&c, c.yref, GT, NULL);
  transform(&c, R, 1.0, o, &rc);
  total_of(&rc, rc.yref, GR, NULL);
  conjugate(R, GT, want);
  double tol = (20 + 2 * c.n) * EPS * gt_scale(&c, c.yref);
  for (int k = 0; k < 9; k++) assert_close(GR[k], want[k], 0, tol);

  /* the flow turns with it */
  const double x[3] = {3.1, -2.2, 1.4};
  double rx[3], v[3], vr[3], want_v[3];
  matvec(R, x, rx);
  assert_status(ms_farfield_flow(GT, GT, 1.3, x, v), MS_OK);
  assert_status(ms_farfield_flow(GR, GR, 1.3, rx, vr), MS_OK);
  matvec(R, v, want_v);
  /* the flow takes each G entry with a weight <= 5 / (8 pi eta r^2): 45 tol
   * from the 9 entries, plus the flows' own round-off */
  double vs = (45 * tol + 64 * EPS * maxabs(GT, 9)) / (8 * M_PI * 1.3 * pow(norm3(x), 2));
  for (int k = 0; k < 3; k++) assert_close(vr[k], want_v[k], 0, vs);

  /* a reflection through a plane: P = I - 2 n n^T, det -1 */
  const double nn[3] = {0.36, -0.48, 0.8};
  double P[9];
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) P[3 * i + j] = (i == j) - 2 * nn[i] * nn[j];
  }
  transform(&c, P, -1.0, o, &rc);
  total_of(&rc, rc.yref, GR, NULL);
  conjugate(P, GT, want);
  for (int k = 0; k < 9; k++) assert_close(GR[k], want[k], 0, tol);

  /* a translation of everything changes nothing */
  rc = c;
  const double shift[3] = {12.5, -7.25, 3.125};
  for (size_t p = 0; p < c.n; p++) {
    for (int k = 0; k < 3; k++) rc.pos[3 * p + k] += shift[k];
  }
  for (int k = 0; k < 3; k++) rc.yref[k] += shift[k];
  total_of(&rc, rc.yref, GR, NULL);
  /* the shift rounds positions of size up to |Y| + 12.5 < 20, and Y_ref -
   * Y_n takes two such errors: 4 x 20 eps per unit force */
  double fsum = 0;
  for (size_t p = 0; p < c.n; p++) fsum += norm3(c.force + 3 * p);
  for (int k = 0; k < 9; k++) assert_close(GR[k], GT[k], 0, tol + 4 * EPS * 20 * fsum);
}

/* ---- predictions ---- */

/* (27)-(30) are components of (A4) at (0, 0, h) and (d, 0, 0), evaluated by
 * their own formulas: the same few roundings in another order, 8 eps. A
 * general G (not symmetric, with a trace) checks the projections too. */
static void test_predictions_are_a4(void **state) {
  (void)state;
  const double G[9] = {0.83, -0.41, 0.27, 0.66, -1.12, 0.19, -0.35, 0.58, 0.94};
  double GS[9], GA[9];
  assert_status(ms_farfield_split(G, GS, GA, NULL), MS_OK);
  const double etas[2] = {1.0, 0.037};
  const double hs[4] = {1.0, 7.3, 32.8 * 2.5, 1e4};
  for (int a = 0; a < 2; a++) {
    for (int b = 0; b < 4; b++) {
      double eta = etas[a], h = hs[b], v[3], vd[3], p27, p29, p30, praw;
      double z[3] = {0, 0, h}, xd[3] = {h, 0, 0};
      double scale = maxabs(G, 9) / (8 * M_PI * eta * h * h);
      assert_status(ms_farfield_flow(GS, GA, eta, z, v), MS_OK);
      assert_status(ms_farfield_flow(GS, GA, eta, xd, vd), MS_OK);
      assert_status(ms_farfield_repulsion(GS, eta, h, &p27), MS_OK);
      assert_status(ms_farfield_precession(GA, eta, h, &p29), MS_OK);
      assert_status(ms_farfield_consecutive(GS, eta, h, &p30), MS_OK);
      assert_close(v[2], p27, 8 * EPS, 0);  /* (27) = (28) */
      assert_close(v[1], p29, 8 * EPS, 0);  /* (29) */
      assert_close(vd[0], p30, 8 * EPS, 0); /* (30) */
      /* the closed forms against the paper's expressions */
      assert_close(p27, -3 * GS[8] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      assert_close(p29, -2 * GA[5] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      assert_close(p30, -3 * GS[0] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      /* the remaining components: v_x at (0,0,h) is -2 G^A_13 / (8 pi eta h^2)
       * (zero for the planar swimmer, the paper's remark after (27)) */
      assert_close(v[0], -2 * GA[2] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      assert_close(vd[1], -2 * GA[3] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      assert_close(vd[2], -2 * GA[6] / (8 * M_PI * eta * h * h), 8 * EPS, 0);
      /* raw G^T gives the same: only the projections enter */
      assert_status(ms_farfield_repulsion(G, eta, h, &praw), MS_OK);
      assert_close(praw, p27, 0, 8 * EPS * scale);
      assert_status(ms_farfield_precession(G, eta, h, &praw), MS_OK);
      assert_close(praw, p29, 0, 8 * EPS * scale);
      assert_status(ms_farfield_consecutive(G, eta, h, &praw), MS_OK);
      assert_close(praw, p30, 0, 8 * EPS * scale);
    }
  }
}

/* The pair kinematics the header states: with swimmer 1 at the origin and
 * swimmer 2 at (0, 0, h), each moved by the other's (A4) flow,
 * dh/dt = 2 v_par, and the angle of the separation in the yz plane (from y
 * towards z) turns at h dtheta/dt = -2 v_perp; the consecutive pair's
 * x-velocities differ by 2 v(d). Exact relations between A4 values: 8 eps. */
static void test_pair_kinematics(void **state) {
  (void)state;
  const double G[9] = {0.52, 0.31, -0.64, -0.17, -0.93, 0.88, 0.44, -0.26, 0.41};
  double GS[9], GA[9];
  assert_status(ms_farfield_split(G, GS, GA, NULL), MS_OK);
  const double eta = 0.77, h = 95.0;
  double up[3] = {0, 0, h}, dn[3] = {0, 0, -h}, v2[3], v1[3], vpar, vperp, vcon;
  assert_status(ms_farfield_flow(GS, GA, eta, up, v2), MS_OK); /* on 2, by 1 */
  assert_status(ms_farfield_flow(GS, GA, eta, dn, v1), MS_OK); /* on 1, by 2 */
  assert_status(ms_farfield_repulsion(GS, eta, h, &vpar), MS_OK);
  assert_status(ms_farfield_precession(GA, eta, h, &vperp), MS_OK);
  double dhdt = v2[2] - v1[2];
  /* separation (0, h cos theta, h sin theta) at theta = pi/2: d(sep_y)/dt = -h theta' */
  double h_thetadot = -(v2[1] - v1[1]);
  assert_close(dhdt, 2 * vpar, 8 * EPS, 0);
  assert_close(h_thetadot, -2 * vperp, 8 * EPS, 0);
  /* the rotlet of a torque along +x turns the pair the same way (theta grows) */
  const double tx[3] = {2.0, 0, 0};
  double Gt[9];
  assert_status(ms_farfield_dipole(NULL, tx, Gt), MS_OK);
  assert_status(ms_farfield_precession(Gt, eta, h, &vperp), MS_OK);
  assert_true(vperp < 0);
  /* consecutive */
  double ax[3] = {h, 0, 0}, bx[3] = {-h, 0, 0}, va[3], vb[3];
  assert_status(ms_farfield_flow(GS, GA, eta, ax, va), MS_OK);
  assert_status(ms_farfield_flow(GS, GA, eta, bx, vb), MS_OK);
  assert_status(ms_farfield_consecutive(GS, eta, h, &vcon), MS_OK);
  assert_close(va[0] - vb[0], 2 * vcon, 8 * EPS, 0);
  /* (A4) is odd in x and falls as 1/r^2 (factors of 2 are exact) */
  double far[3] = {0, 0, 2 * h}, vf[3];
  assert_status(ms_farfield_flow(GS, GA, eta, far, vf), MS_OK);
  for (int k = 0; k < 3; k++) {
    assert_true(v1[k] == -v2[k]);
    assert_close(vf[k], v2[k] / 4, 8 * EPS, 0);
  }
}

/* ---- running mean ---- */

/* Samples X_k(t) = c_k + a_k sin(m_k w t + phi_k) (harmonics m_k = 1..7)
 * at K = 16 equal steps over one period: the trapezoid rule is exact for
 * every harmonic below K, so the mean is c_k up to round-off. That is the
 * rounding of the arguments m w t + phi (at most 2 (m w t_K + |phi|) eps,
 * passed on by sin times a) plus 16 eps of the compensated sum and the
 * weights. The harmonic m = K aliases to its node values cos(2 pi j) = 1,
 * the rule's quadrature error, which the mean must show. */
static double arg_tol(double arg_max) { return (2 * arg_max + 16) * EPS; }

static void test_mean_trapezoid_period(void **state) {
  (void)state;
  const double w = 1.7, T = 2 * M_PI / w, t0 = 0.385;
  const int K = 16;
  double c[9], a[9], ph[9];
  ms_rng rng = {31337};
  for (int k = 0; k < 9; k++) {
    c[k] = ms_rng_range(&rng, -1, 1);
    a[k] = ms_rng_range(&rng, 0.5, 2);
    ph[k] = ms_rng_range(&rng, 0, 2 * M_PI);
  }
  ms_farfield_mean m, mw, al = {0};
  assert_status(ms_farfield_mean_reset(&m), MS_OK);
  assert_status(ms_farfield_mean_reset(&mw), MS_OK);
  for (int j = 0; j <= K; j++) {
    double t = t0 + T * j / K, X[9], Y[9] = {0};
    for (int k = 0; k < 9; k++) X[k] = c[k] + a[k] * sin((k % 7 + 1) * w * t + ph[k]);
    assert_status(ms_farfield_mean_add_trapezoid(&m, t, X), MS_OK);
    double wt = (j == 0 || j == K) ? T / K / 2 : T / K;
    assert_status(ms_farfield_mean_add(&mw, X, wt), MS_OK);
    Y[0] = cos(K * w * (t - t0));
    Y[1] = cos((K - 1) * w * (t - t0));
    assert_status(ms_farfield_mean_add_trapezoid(&al, t, Y), MS_OK);
  }
  double mean[9], W, meanw[9];
  assert_status(ms_farfield_mean_get(&m, mean, &W), MS_OK);
  assert_status(ms_farfield_mean_get(&mw, meanw, NULL), MS_OK);
  /* elapsed time: the steps are exact (Sterbenz), their sum telescopes to
   * t_K - t_0, one rounding of t_K ~ 4: 4 eps */
  assert_close(W, T, 4 * EPS, 0);
  assert_int_equal(m.count, K + 1);
  const double tK = t0 + T;
  for (int k = 0; k < 9; k++) {
    double scale = fabs(c[k]) + a[k];
    assert_close(mean[k], c[k], 0, arg_tol((k % 7 + 1) * w * tK + ph[k]) * scale);
    /* same samples, weights T/K against steps that differ from it by the
     * rounding of t (eps t_K / (T/K) ~ 20 eps relative): 32 eps */
    assert_close(meanw[k], mean[k], 0, 32 * EPS * scale);
  }
  double am[9];
  assert_status(ms_farfield_mean_get(&al, am, NULL), MS_OK);
  /* cos(K w t_j) at K w t_j = 2 pi j + O(1e-13): 1 to the last bit */
  assert_close(am[0], 1.0, 0, arg_tol(K * w * tK));
  assert_close(am[1], 0.0, 0, arg_tol(K * w * tK)); /* harmonic K - 1: exact */
}

/* A smoothly graded grid t_j = T (s_j + g sin(2 pi s_j) / (2 pi)),
 * s_j = j / K: the trapezoid weight of node j is exactly
 * (T/K) (1 + g cos(2 pi s_j) sinc(2 pi / K)), so the rule is the K-point
 * rectangle rule of F(s) (1 + g sinc cos 2 pi s), F(s) = f(t(s)), while the
 * true mean is the integral of F(s) (1 + g cos 2 pi s). Its error is then
 * -g (1 - sinc(2 pi / K)) I, I = int_0^1 F cos(2 pi s) ds: second order,
 * ~ (2 pi / K)^2 / 6. Everything else (aliasing, of size J_{K-1}(g) <
 * 1e-20; I by a 256-point rule, exact to round-off) is round-off: the
 * arguments (< 7.5) and sums, 64 eps of |c0| + a. */
static double graded_error(int K, double *pred) {
  const double w = 0.9, T = 2 * M_PI / w, a = 1.3, c0 = 0.25, phi = 0.6, g = 0.5;
  ms_farfield_mean m = {0};
  for (int j = 0; j <= K; j++) {
    double sj = (double)j / K, t = T * (sj + g * sin(2 * M_PI * sj) / (2 * M_PI));
    double X[9] = {0};
    X[4] = c0 + a * sin(w * t + phi);
    assert_status(ms_farfield_mean_add_trapezoid(&m, t, X), MS_OK);
  }
  double mean[9];
  assert_status(ms_farfield_mean_get(&m, mean, NULL), MS_OK);
  double I = 0;
  const int M = 256;
  for (int q = 0; q < M; q++) {
    double s = (double)q / M, t = T * (s + g * sin(2 * M_PI * s) / (2 * M_PI));
    I += cos(2 * M_PI * s) * (c0 + a * sin(w * t + phi)) / M;
  }
  double x = 2 * M_PI / K;
  *pred = -g * (1 - sin(x) / x) * I;
  assert_close(mean[4] - c0, *pred, 0, 64 * EPS * (fabs(c0) + a));
  return mean[4] - c0;
}

/* Unequal random steps: the composite rule errs by at most
 * sum_j dt_j^3 max|f''| / 12 <= T max(dt)^2 a w^2 / 12, so the mean by at
 * most max(dt)^2 a w^2 / 12 (steps jittered by +-40 %). */
static void jittered_bound(int K) {
  const double w = 0.9, T = 2 * M_PI / w, a = 1.3, c0 = 0.25;
  ms_rng rng = {2024};
  double t[1024], dtmax = 0;
  t[0] = 0;
  for (int j = 1; j <= K; j++) t[j] = t[j - 1] + (1 + 0.4 * ms_rng_range(&rng, -1, 1));
  double s = T / t[K];
  for (int j = 0; j <= K; j++) t[j] *= s;
  ms_farfield_mean m = {0};
  for (int j = 0; j <= K; j++) {
    if (j > 0) dtmax = fmax(dtmax, t[j] - t[j - 1]);
    double X[9] = {0};
    X[4] = c0 + a * sin(w * t[j] + 0.6);
    assert_status(ms_farfield_mean_add_trapezoid(&m, t[j], X), MS_OK);
  }
  double mean[9];
  assert_status(ms_farfield_mean_get(&m, mean, NULL), MS_OK);
  double err = fabs(mean[4] - c0), bound = dtmax * dtmax * a * w * w / 12;
  if (!(err <= bound)) {
    print_error("K %d: error %.3g above the trapezoid bound %.3g\n", K, err, bound);
    fail();
  }
}

static void test_mean_trapezoid_unequal(void **state) {
  (void)state;
  double p16, p32, p64;
  double e16 = graded_error(16, &p16), e32 = graded_error(32, &p32), e64 = graded_error(64, &p64);
  /* the predicted errors are far above round-off, so the match means
   * something, and they fall as K^-2 */
  assert_true(fabs(p64) > 1e-6);
  assert_close(e16 / e32, (1 - sin(M_PI / 8) / (M_PI / 8)) / (1 - sin(M_PI / 16) / (M_PI / 16)),
               1e-9, 0);
  assert_true(e32 / e64 > 3.9 && e32 / e64 < 4.1);
  jittered_bound(100);
  jittered_bound(400);
}

/* 10^6 samples of 0.1: a plain sum drifts by ~1e-11 relative; the
 * compensated one keeps the mean within 2 ulp of 0.1. */
static void test_mean_compensated(void **state) {
  (void)state;
  ms_farfield_mean m = {0};
  double X[9];
  for (int k = 0; k < 9; k++) X[k] = 0.1 * (k + 1);
  for (int j = 0; j < 1000000; j++) assert_status(ms_farfield_mean_add(&m, X, 1.0), MS_OK);
  double mean[9], W;
  assert_status(ms_farfield_mean_get(&m, mean, &W), MS_OK);
  assert_true(W == 1e6);
  for (int k = 0; k < 9; k++) assert_close(mean[k], X[k], 2 * EPS, 0);
}

static void test_mean_states(void **state) {
  (void)state;
  ms_farfield_mean m = {0}, snap;
  double X[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9}, out[9], W = -1;
  for (int k = 0; k < 9; k++) out[k] = 42;
  /* empty: a status, not NaN, and the output untouched */
  assert_status(ms_farfield_mean_get(&m, out, &W), MS_ERR_STATE);
  assert_true(out[0] == 42 && W == -1);
  /* one trapezoid sample: no interval yet */
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, X), MS_OK);
  assert_status(ms_farfield_mean_get(&m, out, NULL), MS_ERR_STATE);
  /* mixing modes */
  snap = m;
  assert_status(ms_farfield_mean_add(&m, X, 1.0), MS_ERR_STATE);
  assert_true(memcmp(&snap, &m, sizeof m) == 0);
  /* time must increase */
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, X), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 0.5, X), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add_trapezoid(&m, NAN, X), MS_ERR_NONFINITE);
  assert_true(memcmp(&snap, &m, sizeof m) == 0);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 3.0, X), MS_OK);
  assert_status(ms_farfield_mean_get(&m, out, &W), MS_OK);
  assert_true(W == 2.0);
  for (int k = 0; k < 9; k++) assert_true(out[k] == X[k]);
  /* reset, then the weighted mode */
  assert_status(ms_farfield_mean_reset(&m), MS_OK);
  assert_int_equal(m.mode, MS_FARFIELD_MEAN_EMPTY);
  assert_status(ms_farfield_mean_add(&m, X, 0.0), MS_OK);
  assert_status(ms_farfield_mean_get(&m, out, NULL), MS_ERR_STATE); /* zero weight */
  snap = m;
  assert_status(ms_farfield_mean_add(&m, X, -0.5), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add(&m, X, INFINITY), MS_ERR_NONFINITE);
  double Xn[9] = {1, 2, 3, 4, NAN, 6, 7, 8, 9};
  assert_status(ms_farfield_mean_add(&m, Xn, 1.0), MS_ERR_NONFINITE);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 2.0, X), MS_ERR_STATE);
  assert_true(memcmp(&snap, &m, sizeof m) == 0);
  /* overflow of a sum is refused, the mean kept */
  double big[9] = {1e308, 0, 0, 0, 0, 0, 0, 0, 0};
  assert_status(ms_farfield_mean_add(&m, big, 1.0), MS_OK);
  snap = m;
  assert_status(ms_farfield_mean_add(&m, big, 1.0), MS_ERR_NONFINITE);
  assert_true(memcmp(&snap, &m, sizeof m) == 0);
  /* an unknown mode (a corrupted struct) */
  m.mode = (ms_farfield_mean_mode)9;
  assert_status(ms_farfield_mean_add(&m, X, 1.0), MS_ERR_STATE);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, X), MS_ERR_STATE);
  assert_status(ms_farfield_mean_get(&m, out, NULL), MS_ERR_STATE);
  /* NULLs */
  assert_status(ms_farfield_mean_reset(NULL), MS_ERR_NULL);
  assert_status(ms_farfield_mean_add(NULL, X, 1.0), MS_ERR_NULL);
  assert_status(ms_farfield_mean_add(&m, NULL, 1.0), MS_ERR_NULL);
  assert_status(ms_farfield_mean_add_trapezoid(NULL, 1.0, X), MS_ERR_NULL);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_mean_get(NULL, out, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_mean_get(&m, NULL, NULL), MS_ERR_NULL);
}

/* ---- error paths of the pure functions; outputs untouched ---- */

static int untouched(const double *v, size_t k) {
  for (size_t i = 0; i < k; i++) {
    if (v[i] != 7.0) return 0;
  }
  return 1;
}

static void fill7(double *v, size_t k) {
  for (size_t i = 0; i < k; i++) v[i] = 7.0;
}

static void test_bad_input(void **state) {
  (void)state;
  const double G[9] = {0.5, 0.1, 0.2, -0.3, 0.4, 0.6, 0.7, -0.8, 0.9};
  double Gn[9], Gi[9];
  memcpy(Gn, G, sizeof G);
  memcpy(Gi, G, sizeof G);
  Gn[5] = NAN;
  Gi[7] = -INFINITY;
  const double tau[3] = {1, 2, 3}, taun[3] = {1, NAN, 3}, x[3] = {1, 2, 3}, xn[3] = {INFINITY, 0, 0};
  const double zero3[3] = {0, 0, 0};
  double out[9], v[3], s;

  /* dipole */
  fill7(out, 9);
  assert_status(ms_farfield_dipole(G, NULL, out), MS_ERR_NULL);
  assert_status(ms_farfield_dipole(G, tau, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_dipole(Gn, tau, out), MS_ERR_NONFINITE);
  assert_status(ms_farfield_dipole(G, taun, out), MS_ERR_NONFINITE);
  assert_true(untouched(out, 9));
  const double huge[9] = {1.7e308, 0, 0, 0, -1.7e308, 0, 0, 0, -1.7e308};
  assert_status(ms_farfield_dipole(huge, zero3, out), MS_ERR_NONFINITE); /* trace shift overflows */
  assert_true(untouched(out, 9));

  /* total */
  const double pos[6] = {0, 0, 0, 1, 2, 3}, frc[6] = {1, 0, 0, -1, 0, 0};
  double posn[6], frcn[6], trq[6] = {0}, S2[18] = {0}, ft[3];
  memcpy(posn, pos, sizeof pos);
  memcpy(frcn, frc, sizeof frc);
  posn[4] = NAN;
  frcn[2] = INFINITY;
  fill7(out, 9);
  fill7(ft, 3);
  assert_status(ms_farfield_total(2, NULL, frc, NULL, NULL, x, out, ft), MS_ERR_NULL);
  assert_status(ms_farfield_total(2, pos, NULL, NULL, NULL, x, out, ft), MS_ERR_NULL);
  assert_status(ms_farfield_total(2, pos, frc, NULL, NULL, NULL, out, ft), MS_ERR_NULL);
  assert_status(ms_farfield_total(2, pos, frc, NULL, NULL, x, NULL, ft), MS_ERR_NULL);
  assert_status(ms_farfield_total(0, pos, frc, NULL, NULL, x, out, ft), MS_ERR_INVALID);
  assert_status(ms_farfield_total(SIZE_MAX / 4, pos, frc, NULL, NULL, x, out, ft),
                MS_ERR_INVALID);
  assert_status(ms_farfield_total(2, posn, frc, NULL, NULL, x, out, ft), MS_ERR_NONFINITE);
  assert_status(ms_farfield_total(2, pos, frcn, NULL, NULL, x, out, ft), MS_ERR_NONFINITE);
  assert_status(ms_farfield_total(2, pos, frc, NULL, NULL, xn, out, ft), MS_ERR_NONFINITE);
  trq[4] = NAN;
  assert_status(ms_farfield_total(2, pos, frc, trq, NULL, x, out, ft), MS_ERR_NONFINITE);
  trq[4] = 0;
  S2[13] = -INFINITY;
  assert_status(ms_farfield_total(2, pos, frc, trq, S2, x, out, ft), MS_ERR_NONFINITE);
  S2[13] = 0;
  const double far[6] = {-1e308, 0, 0, 1e308, 0, 0}, big[6] = {1e300, 0, 0, -1e300, 0, 0};
  assert_status(ms_farfield_total(2, far, big, NULL, NULL, zero3, out, ft), MS_ERR_NONFINITE);
  assert_true(untouched(out, 9) && untouched(ft, 3));
  /* and the good call, ftot optional */
  assert_status(ms_farfield_total(2, pos, frc, trq, S2, x, out, NULL), MS_OK);

  /* split and torque */
  double GS[9], GA[9];
  fill7(GS, 9);
  fill7(GA, 9);
  assert_status(ms_farfield_split(NULL, GS, GA, &s), MS_ERR_NULL);
  assert_status(ms_farfield_split(G, NULL, GA, &s), MS_ERR_NULL);
  assert_status(ms_farfield_split(G, GS, NULL, &s), MS_ERR_NULL);
  assert_status(ms_farfield_split(Gn, GS, GA, &s), MS_ERR_NONFINITE);
  assert_status(ms_farfield_split(Gi, GS, GA, NULL), MS_ERR_NONFINITE);
  assert_true(untouched(GS, 9) && untouched(GA, 9));
  fill7(v, 3);
  assert_status(ms_farfield_torque(NULL, v), MS_ERR_NULL);
  assert_status(ms_farfield_torque(G, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_torque(Gn, v), MS_ERR_NONFINITE);
  const double hugeA[9] = {0, 1.7e308, 0, -1.7e308, 0, 0, 0, 0, 0};
  assert_status(ms_farfield_torque(hugeA, v), MS_ERR_NONFINITE);
  assert_true(untouched(v, 3));

  /* flow */
  assert_status(ms_farfield_flow(NULL, G, 1, x, v), MS_ERR_NULL);
  assert_status(ms_farfield_flow(G, NULL, 1, x, v), MS_ERR_NULL);
  assert_status(ms_farfield_flow(G, G, 1, NULL, v), MS_ERR_NULL);
  assert_status(ms_farfield_flow(G, G, 1, x, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_flow(Gn, G, 1, x, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, Gi, 1, x, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, 1, xn, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, NAN, x, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, INFINITY, x, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, 0.0, x, v), MS_ERR_INVALID);
  assert_status(ms_farfield_flow(G, G, -1.0, x, v), MS_ERR_INVALID);
  assert_status(ms_farfield_flow(G, G, 1, zero3, v), MS_ERR_INVALID); /* r = 0 */
  const double tiny[3] = {1e-200, 0, 0};
  assert_status(ms_farfield_flow(G, G, 1, tiny, v), MS_ERR_NONFINITE); /* 1/r^2 overflows */
  assert_true(untouched(v, 3));
  /* far and near but representable: finite, the right size */
  const double huge_x[3] = {1e200, -1e200, 3e199}, small_x[3] = {1e-150, 2e-150, 0};
  assert_status(ms_farfield_flow(G, G, 1, huge_x, v), MS_OK);
  assert_true(isfinite(v[0]) && norm3(v) < 1e-300);
  assert_status(ms_farfield_flow(G, G, 1, small_x, v), MS_OK);
  assert_true(isfinite(v[0]) && norm3(v) > 1e290);

  /* predictions */
  double p = 7.0;
  ms_status (*fn[3])(const double *, double, double, double *) = {
      ms_farfield_repulsion, ms_farfield_precession, ms_farfield_consecutive};
  for (int k = 0; k < 3; k++) {
    assert_status(fn[k](NULL, 1, 2, &p), MS_ERR_NULL);
    assert_status(fn[k](G, 1, 2, NULL), MS_ERR_NULL);
    assert_status(fn[k](Gn, 1, 2, &p), MS_ERR_NONFINITE);
    assert_status(fn[k](G, NAN, 2, &p), MS_ERR_NONFINITE);
    assert_status(fn[k](G, 1, INFINITY, &p), MS_ERR_NONFINITE);
    assert_status(fn[k](G, 0, 2, &p), MS_ERR_INVALID);
    assert_status(fn[k](G, -2, 2, &p), MS_ERR_INVALID);
    assert_status(fn[k](G, 1, 0, &p), MS_ERR_INVALID);
    assert_status(fn[k](G, 1, -3, &p), MS_ERR_INVALID);
    assert_status(fn[k](G, 1, 1e-200, &p), MS_ERR_NONFINITE); /* overflows */
    assert_true(p == 7.0);
    assert_status(fn[k](G, 1, 3, &p), MS_OK);
    assert_true(p != 7.0 && isfinite(p));
    p = 7.0;
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_point_dipole_is_force_pair_limit),
      cmocka_unit_test(test_a4_is_point_dipole_flow),
      cmocka_unit_test(test_a4_force_dipole),
      cmocka_unit_test(test_a4_rotlet_pair),
      cmocka_unit_test(test_a4_random_forces),
      cmocka_unit_test(test_a4_random_full),
      cmocka_unit_test(test_a4_divergence_free),
      cmocka_unit_test(test_split_algebra),
      cmocka_unit_test(test_particle_dipole),
      cmocka_unit_test(test_torque_equals_couple),
      cmocka_unit_test(test_reference_point),
      cmocka_unit_test(test_rotation_covariance),
      cmocka_unit_test(test_predictions_are_a4),
      cmocka_unit_test(test_pair_kinematics),
      cmocka_unit_test(test_mean_trapezoid_period),
      cmocka_unit_test(test_mean_trapezoid_unequal),
      cmocka_unit_test(test_mean_compensated),
      cmocka_unit_test(test_mean_states),
      cmocka_unit_test(test_bad_input),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
