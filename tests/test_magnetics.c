/* Tests of the magnetics unit: induced point dipoles (eqs. 3-4) and their
 * forces (eq. 5). The closed forms used here are derived in docs/magnetics.md. */
#include "magnetics.h"
#include "ms_test.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

#define EPS DBL_EPSILON
#define MAXP 64

/* ---------- helpers, written from the paper's equations, not the library ---------- */

static double alpha_of(double chi, double a) { return 4.0 / 3.0 * M_PI * chi * a * a * a; } /* (3) */

static ms__mag *make(size_t np, const double *a, const double *chi, const int *group,
                     ms__mag_solver solver, double tol, int cross) {
  ms__mag_params p;
  ms__mag_params_default(&p);
  p.solver = solver;
  if (tol > 0) p.iter_tol = tol;
  p.cross_coupling = cross;
  ms__mag *m = NULL;
  assert_status(ms__mag_create(np, a, chi, group, &p, &m), MS_OK);
  assert_non_null(m);
  return m;
}

/* n non-overlapping beads in a cube of side L: radii in [0.8, 1.3], chi in
 * [0.5, 1.5], surface gaps at least gap. */
static void random_scene(ms_rng *g, size_t n, double L, double gap, double *pos, double *a,
                         double *chi) {
  for (size_t i = 0; i < n; i++) {
    a[i] = ms_rng_range(g, 0.8, 1.3);
    chi[i] = ms_rng_range(g, 0.5, 1.5);
    for (int tries = 0;; tries++) {
      assert_true(tries < 100000);
      for (int k = 0; k < 3; k++) pos[3 * i + k] = ms_rng_range(g, -L / 2, L / 2);
      int ok = 1;
      for (size_t j = 0; j < i && ok; j++) {
        double d[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                       pos[3 * i + 2] - pos[3 * j + 2]};
        ok = ms__norm3(d) > a[i] + a[j] + gap;
      }
      if (ok) break;
    }
  }
}

static void random_unit(ms_rng *g, double u[3]) {
  double n;
  do {
    for (int k = 0; k < 3; k++) u[k] = ms_rng_range(g, -1, 1);
    n = ms__norm3(u);
  } while (n < 0.1 || n > 1);
  for (int k = 0; k < 3; k++) u[k] /= n;
}

/* Random rotation matrix (row-major) from a random unit quaternion. */
static void random_rotation(ms_rng *g, double Q[9]) {
  double q[4], n = 0;
  do {
    n = 0;
    for (int k = 0; k < 4; k++) {
      q[k] = ms_rng_range(g, -1, 1);
      n += q[k] * q[k];
    }
  } while (n < 0.01 || n > 1);
  n = sqrt(n);
  double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                 2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                 2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  memcpy(Q, R, sizeof R);
}

static void matvec3(const double Q[9], const double v[3], double out[3]) {
  for (int r = 0; r < 3; r++) out[r] = Q[3 * r] * v[0] + Q[3 * r + 1] * v[1] + Q[3 * r + 2] * v[2];
}

static double max_abs(const double *v, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; i++)
    if (fabs(v[i]) > s) s = fabs(v[i]);
  return s;
}

/* ---------- two beads: closed forms (docs/magnetics.md, "Two beads") ---------- */

/* Bead 1 at Y1, bead 2 at Y1 - r e. With g = 1/(4 pi r^3):
 *   A_i = alpha_i (1 + 2 g alpha_j) / (1 - 4 g^2 alpha_1 alpha_2)   (along e)
 *   B_i = alpha_i (1 - g alpha_j)   / (1 - g^2 alpha_1 alpha_2)     (across e)
 *   m_i = A_i H_par e + B_i H_perp u
 *   F_1 = 3 mu0/(4 pi r^4) [(-2 A1 A2 Hpar^2 + B1 B2 Hperp^2) e + (A1 B2 + A2 B1) Hpar Hperp u]
 *   U   = -(mu0/2) [(A1 + A2) Hpar^2 + (B1 + B2) Hperp^2]. */
typedef struct two_bead {
  double A1, A2, B1, B2;
} two_bead;

static two_bead two_bead_coeffs(double al1, double al2, double r) {
  double g = 1.0 / (4.0 * M_PI * r * r * r);
  two_bead t;
  t.A1 = al1 * (1 + 2 * g * al2) / (1 - 4 * g * g * al1 * al2);
  t.A2 = al2 * (1 + 2 * g * al1) / (1 - 4 * g * g * al1 * al2);
  t.B1 = al1 * (1 - g * al2) / (1 - g * g * al1 * al2);
  t.B2 = al2 * (1 - g * al1) / (1 - g * g * al1 * al2);
  return t;
}

/* Runs the two-bead case with field Hpar e + Hperp u and checks moments,
 * total field, forces and energy against the closed forms. */
static void check_two_beads(ms__mag_solver solver, double a1, double chi1, double a2, double chi2,
                            double r, double Hpar, double Hperp, double mu0, double rtol) {
  const double e[3] = {2.0 / 7.0, -3.0 / 7.0, 6.0 / 7.0}; /* unit, off the axes */
  const double uu[3] = {3.0 / sqrt(13.0), 2.0 / sqrt(13.0), 0.0}; /* unit, u.e = 0 */
  const double a[2] = {a1, a2}, chi[2] = {chi1, chi2};
  double pos[6] = {0.37, -1.21, 2.05, 0, 0, 0};
  for (int k = 0; k < 3; k++) pos[3 + k] = pos[k] - r * e[k];
  double H[3];
  for (int k = 0; k < 3; k++) H[k] = Hpar * e[k] + Hperp * uu[k];

  ms__mag *m = make(2, a, chi, NULL, solver, solver == MS__MAG_ITERATIVE ? 1e-14 : 0, 1);
  double F[6];
  assert_status(ms__mag_forces(m, pos, H, mu0, F), MS_OK);
  assert_int_equal(ms__mag_last_solver(m), solver);
  two_bead c = two_bead_coeffs(alpha_of(chi1, a1), alpha_of(chi2, a2), r);
  const double *mom = ms__mag_moments(m), *ht = ms__mag_total_field(m);
  double mscale = (fabs(c.A1) + fabs(c.B1) + fabs(c.A2) + fabs(c.B2)) * (fabs(Hpar) + fabs(Hperp));
  double k4 = 3 * mu0 / (4 * M_PI * r * r * r * r);
  double fe = k4 * (-2 * c.A1 * c.A2 * Hpar * Hpar + c.B1 * c.B2 * Hperp * Hperp);
  double fu = k4 * (c.A1 * c.B2 + c.A2 * c.B1) * Hpar * Hperp;
  double fscale = k4 * mscale * mscale;
  for (int k = 0; k < 3; k++) {
    double m1 = c.A1 * Hpar * e[k] + c.B1 * Hperp * uu[k];
    double m2 = c.A2 * Hpar * e[k] + c.B2 * Hperp * uu[k];
    assert_close(mom[k], m1, rtol, rtol * mscale);
    assert_close(mom[3 + k], m2, rtol, rtol * mscale);
    /* eq. (3): H_tot = m / alpha */
    assert_close(ht[k], m1 / alpha_of(chi1, a1), rtol, rtol * mscale / alpha_of(chi1, a1));
    assert_close(ht[3 + k], m2 / alpha_of(chi2, a2), rtol, rtol * mscale / alpha_of(chi2, a2));
    double f1 = fe * e[k] + fu * uu[k];
    assert_close(F[k], f1, rtol, rtol * fscale);
    assert_close(F[3 + k], -f1, rtol, rtol * fscale);
  }
  double U = -0.5 * mu0 * ((c.A1 + c.A2) * Hpar * Hpar + (c.B1 + c.B2) * Hperp * Hperp);
  assert_close(ms__mag_energy(m, H, mu0), U, rtol, 0);
  ms__mag_destroy(m);
}

/* The closed forms are a handful of operations and the 6 x 6 system has
 * condition number (1 + 2 g s1 s2)/(1 - 2 g s1 s2) < 1.5 here: the dense solve
 * is exact to ~10 eps, so rtol 1e-12 (~4500 eps) only absorbs ordering. CG
 * is run to 1e-14: B has four distinct eigenvalues, so CG terminates in four
 * steps at round-off, and the solve error is <= kappa * 1e-14. */
static void test_two_beads_along(void **state) {
  (void)state;
  check_two_beads(MS__MAG_DENSE, 1.3, 0.85, 1.0, 1.2, 2.9, 1.7, 0.0, 1.0, 1e-12);
  check_two_beads(MS__MAG_ITERATIVE, 1.3, 0.85, 1.0, 1.2, 2.9, 1.7, 0.0, 1.0, 1e-12);
  check_two_beads(MS__MAG_DENSE, 1.3, 0.85, 1.0, 1.2, 2.9, -2.3, 0.0, 1.7, 1e-12);
}

static void test_two_beads_across(void **state) {
  (void)state;
  check_two_beads(MS__MAG_DENSE, 1.3, 0.85, 1.0, 1.2, 2.9, 0.0, 1.7, 1.0, 1e-12);
  check_two_beads(MS__MAG_ITERATIVE, 1.3, 0.85, 1.0, 1.2, 2.9, 0.0, 1.7, 1.0, 1e-12);
}

/* Oblique field: the force gets a component across the line of centres
 * (A1 B2 + A2 B1) Hpar Hperp, and mu0 scales the force and energy only. */
static void test_two_beads_oblique(void **state) {
  (void)state;
  check_two_beads(MS__MAG_DENSE, 1.3, 0.85, 1.0, 1.2, 2.9, 1.1, -0.6, 2.385, 1e-12);
  check_two_beads(MS__MAG_ITERATIVE, 1.3, 0.85, 1.0, 1.2, 2.9, 1.1, -0.6, 2.385, 1e-12);
}

/* Equal beads with 2 g alpha = 1.25 > 1: B is indefinite (one eigenvalue
 * -0.25), Cholesky fails and the dense path falls back to Bunch-Kaufman.
 * The closed form still holds (the moment along e opposes the field). The
 * condition number is 2.25/0.25 = 9, so rtol 1e-12 keeps ample margin. CG
 * must refuse: its convergence needs a positive definite B. */
static void test_indefinite_fallback(void **state) {
  (void)state;
  double r = 2.5, a = 1.0;
  double chi = 1.25 * 1.5 * r * r * r / (a * a * a); /* 2 g alpha = (2/3) chi a^3/r^3 = 1.25 */
  check_two_beads(MS__MAG_DENSE, a, chi, a, chi, r, 0.9, 0.4, 1.0, 1e-12);
  double A[2] = {a, a}, X[2] = {chi, chi}, pos[6] = {0, 0, 0, r, 0, 0}, H[3] = {0.9, 0.4, 0};
  double F[6];
  ms__mag *m = make(2, A, X, NULL, MS__MAG_DENSE, 0, 1);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  assert_int_equal(ms__mag_last_indefinite(m), 1);
  ms__mag_destroy(m);
  m = make(2, A, X, NULL, MS__MAG_ITERATIVE, 0, 1);
  /* b along the -0.25 eigenvector: the first p.Bp is negative */
  double Hx[3] = {1.0, 0, 0};
  assert_status(ms__mag_forces(m, pos, Hx, 1.0, F), MS_ERR_NOCONV);
  assert_non_null(strstr(ms__mag_error(m), "positive definite"));
  ms__mag_destroy(m);
  /* a moderate chi is positive definite and uses Cholesky */
  X[0] = X[1] = 1.0;
  m = make(2, A, X, NULL, MS__MAG_DENSE, 0, 1);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  assert_int_equal(ms__mag_last_indefinite(m), 0);
  ms__mag_destroy(m);
}

/* 2 g alpha = 1 to round-off: B is singular to working precision (rcond ~
 * 1e-16 << rcond_min = 1.5e-8) and the dense solve must refuse, leaving the
 * outputs of the last success untouched. */
static void test_singular_refused(void **state) {
  (void)state;
  double r = 2.5, chi = 1.5 * r * r * r;
  double A[2] = {1.0, 1.0}, X[2] = {chi, chi}, pos[6] = {0, 0, 0, r, 0, 0}, H[3] = {1.0, 0.3, 0.2};
  ms__mag *m = make(2, A, X, NULL, MS__MAG_DENSE, 0, 1);
  double F[6] = {7, 7, 7, 7, 7, 7};
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_ERR_LINALG);
  assert_non_null(strstr(ms__mag_error(m), "singular"));
  for (int k = 0; k < 6; k++) {
    assert_true(F[k] == 7.0);
    assert_true(ms__mag_moments(m)[k] == 0.0);
  }
  ms__mag_destroy(m);
}

/* ---------- the model's equations and conservation laws ---------- */

/* The solved moments satisfy eqs. (3)-(4) written out directly: the
 * residual |m_n - alpha_n H_tot(Y_n)| relative to alpha_n |H| is the solve
 * error, <= kappa * (n eps) for the dense solve (kappa < 2 at these gaps,
 * 20 beads: ~1e-14) and <= kappa * iter_tol (1e-12) for CG: 1e-11 covers both. */
static void test_moments_satisfy_eq4(void **state) {
  (void)state;
  ms_rng g = {0x5eed1234ULL};
  enum { N = 20 };
  double pos[3 * N], a[N], chi[N], H[3], F[3 * N];
  random_scene(&g, N, 14.0, 0.3, pos, a, chi);
  random_unit(&g, H);
  for (int k = 0; k < 3; k++) H[k] *= 2.385;
  for (int s = 0; s < 2; s++) {
    ms__mag *m = make(N, a, chi, NULL, s ? MS__MAG_ITERATIVE : MS__MAG_DENSE, 0, 1);
    assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
    const double *mom = ms__mag_moments(m), *ht = ms__mag_total_field(m);
    for (int n = 0; n < N; n++) {
      double Ht[3] = {H[0], H[1], H[2]};
      for (int q = 0; q < N; q++) {
        if (q == n) continue;
        double d[3], rr;
        for (int k = 0; k < 3; k++) d[k] = pos[3 * n + k] - pos[3 * q + k];
        rr = ms__norm3(d);
        double dm = ms__dot3(d, mom + 3 * q);
        for (int k = 0; k < 3; k++)
          Ht[k] += (3 * d[k] * dm / pow(rr, 5) - mom[3 * q + k] / pow(rr, 3)) / (4 * M_PI); /* (4) */
      }
      double al = alpha_of(chi[n], a[n]), sc = al * ms__norm3(H);
      for (int k = 0; k < 3; k++) {
        assert_close(mom[3 * n + k], al * Ht[k], 0, 1e-11 * sc);
        assert_close(ht[3 * n + k], Ht[k], 0, 1e-11 * ms__norm3(H));
      }
    }
    ms__mag_destroy(m);
  }
}

/* Newton's third law: every pair term is added to one bead and subtracted
 * from the other, so sum_n F_n vanishes up to the rounding of 20 running
 * sums, <= 20 eps sum_n |F_n| ~ 4e-15 sum |F|; 1e-13 leaves margin 20.
 * Angular momentum: with m_n parallel to H_tot(Y_n) (isotropic chi), the pair
 * forces' moment equals the field's torque, sum Y_n x F_n = mu0 sum m_n x H
 * (docs/magnetics.md); it holds to the solve residual (~kappa n eps) times
 * the magnitudes, so 1e-12 of sum |Y||F| + mu0 sum |m||H| bounds it. */
static void test_newton_third_law_and_torque(void **state) {
  (void)state;
  ms_rng g = {0xabcdef987ULL};
  enum { N = 20 };
  double pos[3 * N], a[N], chi[N], H[3], F[3 * N];
  for (int trial = 0; trial < 5; trial++) {
    random_scene(&g, N, 12.0, 0.2, pos, a, chi);
    random_unit(&g, H);
    double mu0 = ms_rng_range(&g, 0.5, 2.0), h = ms_rng_range(&g, 0.5, 60.0);
    for (int k = 0; k < 3; k++) H[k] *= h;
    ms__mag *m = make(N, a, chi, NULL, MS__MAG_DENSE, 0, 1);
    assert_status(ms__mag_forces(m, pos, H, mu0, F), MS_OK);
    const double *mom = ms__mag_moments(m);
    double sum[3] = {0, 0, 0}, sabs = 0, tq[3] = {0, 0, 0}, tf[3] = {0, 0, 0}, tscale = 0;
    for (int n = 0; n < N; n++) {
      double c[3], mh[3];
      ms__cross3(pos + 3 * n, F + 3 * n, c);
      ms__cross3(mom + 3 * n, H, mh);
      for (int k = 0; k < 3; k++) {
        sum[k] += F[3 * n + k];
        tq[k] += c[k];
        tf[k] += mu0 * mh[k];
      }
      sabs += ms__norm3(F + 3 * n);
      tscale += ms__norm3(pos + 3 * n) * ms__norm3(F + 3 * n) +
                mu0 * ms__norm3(mom + 3 * n) * ms__norm3(H);
    }
    assert_true(sabs > 0);
    for (int k = 0; k < 3; k++) {
      assert_close(sum[k], 0.0, 0, 1e-13 * sabs);
      assert_close(tq[k], tf[k], 0, 1e-12 * tscale);
    }
    ms__mag_destroy(m);
  }
}

/* Rotating the configuration (about an arbitrary point, plus a shift) and
 * the field together rotates moments, total fields and forces and leaves
 * the energy alone. Both evaluations carry round-off ~ kappa n eps of their
 * magnitudes (~1e-14 for 20 beads); 1e-12 of the largest value is margin 100. */
static void test_rotation_covariance(void **state) {
  (void)state;
  ms_rng g = {0x1234abcdULL};
  enum { N = 20 };
  double pos[3 * N], pos2[3 * N], a[N], chi[N], H[3], H2[3], F[3 * N], F2[3 * N], Q[9];
  double shift[3] = {3.3, -7.1, 0.4};
  for (int trial = 0; trial < 3; trial++) {
    random_scene(&g, N, 12.0, 0.2, pos, a, chi);
    random_unit(&g, H);
    for (int k = 0; k < 3; k++) H[k] *= 5.0;
    random_rotation(&g, Q);
    for (int n = 0; n < N; n++) {
      matvec3(Q, pos + 3 * n, pos2 + 3 * n);
      for (int k = 0; k < 3; k++) pos2[3 * n + k] += shift[k];
    }
    matvec3(Q, H, H2);
    for (int s = 0; s < 2; s++) {
      ms__mag_solver sv = s ? MS__MAG_ITERATIVE : MS__MAG_DENSE;
      ms__mag *m1 = make(N, a, chi, NULL, sv, 1e-14, 1);
      ms__mag *m2 = make(N, a, chi, NULL, sv, 1e-14, 1);
      assert_status(ms__mag_forces(m1, pos, H, 1.3, F), MS_OK);
      assert_status(ms__mag_forces(m2, pos2, H2, 1.3, F2), MS_OK);
      const double *mo1 = ms__mag_moments(m1), *mo2 = ms__mag_moments(m2);
      const double *h1 = ms__mag_total_field(m1), *h2 = ms__mag_total_field(m2);
      double fs = max_abs(F, 3 * N), ms = max_abs(mo1, 3 * N), hs = max_abs(h1, 3 * N);
      for (int n = 0; n < N; n++) {
        double rf[3], rm[3], rh[3];
        matvec3(Q, F + 3 * n, rf);
        matvec3(Q, mo1 + 3 * n, rm);
        matvec3(Q, h1 + 3 * n, rh);
        for (int k = 0; k < 3; k++) {
          assert_close(F2[3 * n + k], rf[k], 0, 1e-12 * fs);
          assert_close(mo2[3 * n + k], rm[k], 0, 1e-12 * ms);
          assert_close(h2[3 * n + k], rh[k], 0, 1e-12 * hs);
        }
      }
      assert_close(ms__mag_energy(m2, H2, 1.3), ms__mag_energy(m1, H, 1.3), 1e-12, 0);
      ms__mag_destroy(m1);
      ms__mag_destroy(m2);
    }
  }
}

static double energy_at(ms__mag *m, const double *pos, const double H[3], double mu0, double *F) {
  assert_status(ms__mag_forces(m, pos, H, mu0, F), MS_OK);
  return ms__mag_energy(m, H, mu0);
}

/* The forces are minus the gradient of U = -(mu0/2) sum m.H (docs/magnetics.md).
 * Central differences have truncation error (h^2/6) U'''; for 1/r^3 pair
 * energies U''' / U' ~ 20 / r^2 <= 6 at the closest pair (r >= 1.9 here), so
 * at h = 1e-4 the error is ~1e-8 |F|, and rounding adds eps |U| / h ~ 2e-12 |U|
 * <= 2e-9 max|F| (|U| / max|F| < 1e3, asserted: the self energy dominates U).
 * The bound 1e-6 max|F| leaves two orders of margin.
 * Second check: the error is O(h^2), so halving h from 0.02 to 0.01 divides
 * it by 4 to within the h^4 term, (h^2/20) U^(5)/U''' < 1e-2 relative; a
 * wrong force would leave an O(1) error that does not shrink. */
static void test_energy_gradient_fd(void **state) {
  (void)state;
  ms_rng g = {0x77aa55ULL};
  enum { N = 7 };
  double pos[3 * N], a[N], chi[N], H[3], F0[3 * N], Fs[3 * N];
  random_scene(&g, N, 7.0, 0.3, pos, a, chi);
  random_unit(&g, H);
  for (int k = 0; k < 3; k++) H[k] *= 1.9;
  const double mu0 = 1.4;
  ms__mag *m = make(N, a, chi, NULL, MS__MAG_DENSE, 0, 1);
  double U0 = energy_at(m, pos, H, mu0, F0);
  double fmax = max_abs(F0, 3 * N);
  assert_true(fabs(U0) < 1e3 * fmax);
  const double hs[3] = {1e-4, 2e-2, 1e-2};
  double err[3] = {0, 0, 0};
  for (int c = 0; c < 3; c++) {
    double h = hs[c];
    for (int i = 0; i < 3 * N; i++) {
      double save = pos[i];
      pos[i] = save + h;
      double Up = energy_at(m, pos, H, mu0, Fs);
      pos[i] = save - h;
      double Um = energy_at(m, pos, H, mu0, Fs);
      pos[i] = save;
      double fd = -(Up - Um) / (2 * h);
      if (c == 0) assert_close(F0[i], fd, 0, 1e-6 * fmax);
      if (fabs(F0[i] - fd) > err[c]) err[c] = fabs(F0[i] - fd);
    }
  }
  print_message("# FD error / max|F|: h=1e-4 %.3g, h=0.02 %.3g, h=0.01 %.3g\n", err[0] / fmax,
                err[1] / fmax, err[2] / fmax);
  assert_true(err[1] > 0 && err[2] > 0);
  assert_close(err[1] / err[2], 4.0, 0.01, 0);
  ms__mag_destroy(m);
}

/* ---------- non-magnetic particles ---------- */

static void test_chi_zero_everywhere(void **state) {
  (void)state;
  double a[3] = {1, 1.2, 6}, chi[3] = {0, 0, 0};
  double pos[9] = {0, 0, 0, 0.5, 0, 0, 10, 0, 0}; /* overlapping: no magnetic pair to check */
  double H[3] = {3, -1, 2}, F[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  ms__mag *m = make(3, a, chi, NULL, MS__MAG_AUTO, 0, 1);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  for (int k = 0; k < 9; k++) {
    assert_true(F[k] == 0.0);
    assert_true(ms__mag_moments(m)[k] == 0.0);
    assert_true(ms__mag_total_field(m)[k] == 0.0);
  }
  assert_true(ms__mag_energy(m, H, 1.0) == 0.0);
  ms__mag_destroy(m);
}

/* A chi = 0 particle (the tethered sphere) takes no part: the others get
 * exactly what they get without it (same packed arithmetic, so equality to
 * the last bit; rtol 4 eps only guards against contraction differences),
 * and it may even overlap a magnetic bead. */
static void test_chi_zero_member(void **state) {
  (void)state;
  ms_rng g = {0x4242ULL};
  enum { N = 6 };
  double pos[3 * N], a[N], chi[N], H[3] = {1.1, -2.0, 0.7}, F[3 * N];
  random_scene(&g, N, 8.0, 0.3, pos, a, chi);
  double pos5[3 * (N + 1)], a5[N + 1], chi5[N + 1], F5[3 * (N + 1)];
  /* insert a non-magnetic particle at index 2, overlapping bead 0 */
  for (int i = 0, j = 0; i < N + 1; i++) {
    if (i == 2) {
      a5[i] = 6.0;
      chi5[i] = 0.0;
      for (int k = 0; k < 3; k++) pos5[3 * i + k] = pos[k] + 0.5;
      continue;
    }
    a5[i] = a[j];
    chi5[i] = chi[j];
    for (int k = 0; k < 3; k++) pos5[3 * i + k] = pos[3 * j + k];
    j++;
  }
  for (int s = 0; s < 2; s++) {
    ms__mag_solver sv = s ? MS__MAG_ITERATIVE : MS__MAG_DENSE;
    ms__mag *m = make(N, a, chi, NULL, sv, 0, 1), *m5 = make(N + 1, a5, chi5, NULL, sv, 0, 1);
    assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
    assert_status(ms__mag_forces(m5, pos5, H, 1.0, F5), MS_OK);
    for (int i = 0, j = 0; i < N + 1; i++) {
      for (int k = 0; k < 3; k++) {
        if (i == 2) {
          assert_true(F5[3 * i + k] == 0.0);
          assert_true(ms__mag_moments(m5)[3 * i + k] == 0.0);
        } else {
          assert_close(F5[3 * i + k], F[3 * j + k], 4 * EPS, 0);
          assert_close(ms__mag_moments(m5)[3 * i + k], ms__mag_moments(m)[3 * j + k], 4 * EPS, 0);
        }
      }
      if (i != 2) j++;
    }
    ms__mag_destroy(m);
    ms__mag_destroy(m5);
  }
}

/* ---------- cross coupling ---------- */

/* Two groups with interleaved labels. Without cross coupling each group
 * gets exactly what it gets alone (same arithmetic per block: 4 eps guards
 * contraction only), and the total force on each group vanishes (Newton
 * within the group; 1e-13 as in the third-law test). */
static void test_cross_coupling_equals_groups_alone(void **state) {
  (void)state;
  ms_rng g = {0x99ULL};
  enum { N = 10 };
  double pos[3 * N], a[N], chi[N], H[3] = {0.3, 1.9, -0.8}, F[3 * N];
  int grp[N];
  random_scene(&g, N, 10.0, 0.3, pos, a, chi);
  for (int i = 0; i < N; i++) grp[i] = (i % 3 == 0) ? 7 : 2;
  for (int s = 0; s < 2; s++) {
    ms__mag_solver sv = s ? MS__MAG_ITERATIVE : MS__MAG_DENSE;
    ms__mag *m = make(N, a, chi, grp, sv, 0, 0);
    assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
    double Fc[3 * N];
    ms__mag *mc = make(N, a, chi, grp, sv, 0, 1);
    assert_status(ms__mag_forces(mc, pos, H, 1.0, Fc), MS_OK);
    int differs = 0;
    for (int k = 0; k < 3 * N; k++) differs |= fabs(Fc[k] - F[k]) > 1e-6 * max_abs(F, 3 * N);
    assert_true(differs); /* the cross terms are not negligible at this density */
    for (int label = 0; label < 2; label++) {
      int want = label ? 7 : 2;
      double ps[3 * N], as[N], cs[N], Fs[3 * N], tot[3] = {0, 0, 0}, sabs = 0;
      int map[N], n = 0;
      for (int i = 0; i < N; i++)
        if (grp[i] == want) {
          map[n] = i;
          as[n] = a[i];
          cs[n] = chi[i];
          for (int k = 0; k < 3; k++) ps[3 * n + k] = pos[3 * i + k];
          n++;
        }
      ms__mag *ms = make((size_t)n, as, cs, NULL, sv, 0, 1);
      assert_status(ms__mag_forces(ms, ps, H, 1.0, Fs), MS_OK);
      for (int j = 0; j < n; j++)
        for (int k = 0; k < 3; k++) {
          assert_close(F[3 * map[j] + k], Fs[3 * j + k], 4 * EPS, 0);
          assert_close(ms__mag_moments(m)[3 * map[j] + k], ms__mag_moments(ms)[3 * j + k], 4 * EPS,
                       0);
          tot[k] += F[3 * map[j] + k];
          sabs += fabs(F[3 * map[j] + k]);
        }
      for (int k = 0; k < 3; k++) assert_close(tot[k], 0.0, 0, 1e-13 * sabs);
      ms__mag_destroy(ms);
    }
    ms__mag_destroy(m);
    ms__mag_destroy(mc);
  }
}

/* Two compact groups a distance D apart. With coupling, the total force on
 * group 0 is the cross force; at large D it tends to the force between two
 * point dipoles M0 = sum m (group 0), M1, at the centroids. The first
 * correction is the dipole-quadrupole term, relative size <= 5 l / D with l
 * the largest bead offset from its centroid (the gradient of r^-4 fields is
 * 4-5 / r); bound 10 l / D. Without coupling the group totals vanish. */
static void test_cross_coupling_far_field(void **state) {
  (void)state;
  ms_rng g = {0x31415ULL};
  enum { N = 8 };
  double pos[3 * N], a[N], chi[N], H[3] = {0.6, 0.2, -1.3}, F[3 * N];
  int grp[N];
  random_scene(&g, N / 2, 6.0, 0.3, pos, a, chi);
  random_scene(&g, N / 2, 6.0, 0.3, pos + 3 * N / 2, a + N / 2, chi + N / 2);
  double D = 800.0, dir[3] = {0.48, 0.6, 0.64};
  for (int i = 0; i < N; i++) {
    grp[i] = i >= N / 2;
    if (grp[i])
      for (int k = 0; k < 3; k++) pos[3 * i + k] += D * dir[k];
  }
  double c0[3] = {0, 0, 0}, c1[3] = {0, 0, 0}, ell = 0;
  for (int i = 0; i < N; i++)
    for (int k = 0; k < 3; k++) (grp[i] ? c1 : c0)[k] += pos[3 * i + k] / (N / 2);
  for (int i = 0; i < N; i++) {
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = pos[3 * i + k] - (grp[i] ? c1 : c0)[k];
    if (ms__norm3(d) > ell) ell = ms__norm3(d);
  }
  const double mu0 = 1.0;
  ms__mag *m = make(N, a, chi, grp, MS__MAG_DENSE, 0, 1);
  assert_status(ms__mag_forces(m, pos, H, mu0, F), MS_OK);
  const double *mo = ms__mag_moments(m);
  double M0[3] = {0, 0, 0}, M1[3] = {0, 0, 0}, tot0[3] = {0, 0, 0}, tot1[3] = {0, 0, 0};
  for (int i = 0; i < N; i++)
    for (int k = 0; k < 3; k++) {
      (grp[i] ? M1 : M0)[k] += mo[3 * i + k];
      (grp[i] ? tot1 : tot0)[k] += F[3 * i + k];
    }
  double r[3], rh[3];
  for (int k = 0; k < 3; k++) r[k] = c0[k] - c1[k];
  double rn = ms__norm3(r);
  for (int k = 0; k < 3; k++) rh[k] = r[k] / rn;
  double a0 = ms__dot3(M0, rh), a1 = ms__dot3(M1, rh), mm = ms__dot3(M0, M1);
  double kk = 3 * mu0 / (4 * M_PI * pow(rn, 4)), want[3];
  for (int k = 0; k < 3; k++) want[k] = kk * (a0 * M1[k] + a1 * M0[k] + mm * rh[k] - 5 * a0 * a1 * rh[k]);
  double wn = ms__norm3(want), sabs_c = 0;
  for (int k = 0; k < 3 * N; k++) sabs_c += fabs(F[k]);
  assert_true(wn > 100 * 1e-13 * sabs_c); /* the uncoupled check below can tell it apart */
  for (int k = 0; k < 3; k++) {
    assert_close(tot0[k], want[k], 0, 10 * ell / D * wn);
    /* Newton across the groups: round-off of N running sums of the big
     * intra-group forces, bounded by 1e-13 of their sum */
    assert_close(tot1[k], -tot0[k], 0, 1e-13 * N * max_abs(F, 3 * N));
  }
  ms__mag_destroy(m);
  m = make(N, a, chi, grp, MS__MAG_DENSE, 0, 0);
  assert_status(ms__mag_forces(m, pos, H, mu0, F), MS_OK);
  double sabs = 0;
  for (int k = 0; k < 3 * N; k++) sabs += fabs(F[k]);
  for (int k = 0; k < 3; k++) {
    double t0 = 0, t1 = 0;
    for (int i = 0; i < N; i++) *(grp[i] ? &t1 : &t0) += F[3 * i + k];
    /* rounding of N running sums: <= N eps sabs ~ 2e-15 sabs; the coupled
     * cross force is checked above to be far larger than this bound */
    assert_close(t0, 0.0, 0, 1e-13 * sabs);
    assert_close(t1, 0.0, 0, 1e-13 * sabs);
  }
  ms__mag_destroy(m);
}

/* ---------- solvers ---------- */

/* Block Gershgorin bound G = max_n sum_q s_n s_q ||T_nq||, ||T_nq|| = 2 g:
 * the eigenvalues of B = I - S T S lie in [1 - G, 1 + G]. */
static double gershgorin(size_t n, const double *pos, const double *a, const double *chi) {
  double G = 0;
  for (size_t i = 0; i < n; i++) {
    double s = 0;
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      double d[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                     pos[3 * i + 2] - pos[3 * j + 2]};
      double r = ms__norm3(d);
      s += sqrt(alpha_of(chi[i], a[i]) * alpha_of(chi[j], a[j])) * 2 / (4 * M_PI * r * r * r);
    }
    if (s > G) G = s;
  }
  return G;
}

/* CG stops at |b - B y| <= tol |b|, so |y_cg - y| <= tol |b| / (1 - G); the
 * dense solution carries ~kappa n eps |b| (1e-13 |b| covers 60 unknowns).
 * The force difference is bilinear in m and the error d = m_cg - m: every
 * term of the pair formula is bounded by |m_n||m_q| times its coefficient
 * (1 + 1 + 1 + 5 = 8), so |dF_n| <= sum_q 8 (3 mu0 / 4 pi r^4) (|m_n||d_q| +
 * |d_n||m_q| + |d_n||d_q| + 1e-13 |m_n||m_q|), the last term the rounding of
 * the force sums. */
static void test_dense_vs_iterative(void **state) {
  (void)state;
  ms_rng g = {0xfeedULL};
  enum { N = 30 };
  double pos[3 * N], a[N], chi[N], H[3], Fd[3 * N], Fi[3 * N];
  random_scene(&g, N, 16.0, 0.4, pos, a, chi);
  random_unit(&g, H);
  for (int k = 0; k < 3; k++) H[k] *= 3.1;
  double G = gershgorin(N, pos, a, chi);
  assert_true(G < 0.9);
  const double tol = 1e-9, mu0 = 1.2;
  ms__mag *md = make(N, a, chi, NULL, MS__MAG_DENSE, 0, 1);
  ms__mag *mi = make(N, a, chi, NULL, MS__MAG_ITERATIVE, tol, 1);
  assert_status(ms__mag_forces(md, pos, H, mu0, Fd), MS_OK);
  assert_status(ms__mag_forces(mi, pos, H, mu0, Fi), MS_OK);
  assert_int_equal(ms__mag_last_solver(mi), MS__MAG_ITERATIVE);
  assert_true(ms__mag_last_iterations(mi) > 0);
  const double *m1 = ms__mag_moments(md), *m2 = ms__mag_moments(mi);
  double bn = 0, dy = 0;
  for (int n = 0; n < N; n++) {
    double s = sqrt(alpha_of(chi[n], a[n]));
    bn += s * s * ms__dot3(H, H);
    for (int k = 0; k < 3; k++) dy += pow((m2[3 * n + k] - m1[3 * n + k]) / s, 2);
  }
  bn = sqrt(bn);
  dy = sqrt(dy);
  print_message("# |y_cg - y_dense| / |b| = %.3g (bound %.3g, G = %.3f)\n", dy / bn,
                tol / (1 - G) + 1e-13, G);
  assert_true(dy <= tol * bn / (1 - G) + 1e-13 * bn);
  for (int n = 0; n < N; n++) {
    double bound = 0, mn = ms__norm3(m1 + 3 * n), dn, d[3];
    for (int k = 0; k < 3; k++) d[k] = m2[3 * n + k] - m1[3 * n + k];
    dn = ms__norm3(d);
    for (int q = 0; q < N; q++) {
      if (q == n) continue;
      double e[3], dq[3];
      for (int k = 0; k < 3; k++) {
        e[k] = pos[3 * n + k] - pos[3 * q + k];
        dq[k] = m2[3 * q + k] - m1[3 * q + k];
      }
      double r = ms__norm3(e), mq = ms__norm3(m1 + 3 * q), dqn = ms__norm3(dq);
      bound += 8 * 3 * mu0 / (4 * M_PI * pow(r, 4)) * (mn * dqn + dn * mq + dn * dqn + 1e-13 * mn * mq);
    }
    for (int k = 0; k < 3; k++) assert_close(Fi[3 * n + k], Fd[3 * n + k], 0, bound);
  }
  ms__mag_destroy(md);
  ms__mag_destroy(mi);
}

/* Warm start. Within a Newton solve the field is fixed and the beads move
 * a little: after moving every coordinate by up to 1e-3 the initial residual
 * is O(1e-3 |d(STS)/dY|) ~ 1e-3 x 3/r x 0.04 ~ 1e-5 |b|, against
 * |STS b| ~ 0.04 |b| from the non-interacting guess (this scene). CG gains
 * about 1.2 decades per iteration here (rate (sqrt k - 1)/(sqrt k + 1) with
 * k ~ 1.3), so those three decades are worth at least two iterations.
 * Between time steps the field also turns (0.02 rad, a few hundred steps per
 * period): the start y + S dH leaves |STS S dH| ~ 0.04 x 0.02 |b|, a decade and
 * a half below cold: at least one iteration. (The plain y would leave
 * |S dH| ~ 0.02 |b| and gain nothing.) */
static int cg_iterations(size_t n, const double *a, const double *chi, const double *pos,
                         const double *H) {
  double F[3 * 64];
  ms__mag *m = make(n, a, chi, NULL, MS__MAG_ITERATIVE, 1e-12, 1);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  int it = ms__mag_last_iterations(m);
  ms__mag_destroy(m);
  return it;
}

static void test_warm_start(void **state) {
  (void)state;
  ms_rng g = {0xc0ffeeULL};
  enum { N = 40 };
  double pos[3 * N], a[N], chi[N], H[3] = {1.0, 0.5, -0.3}, F[3 * N];
  random_scene(&g, N, 14.0, 0.2, pos, a, chi);
  ms__mag *mw = make(N, a, chi, NULL, MS__MAG_ITERATIVE, 1e-12, 1);
  assert_status(ms__mag_forces(mw, pos, H, 1.0, F), MS_OK);
  for (int i = 0; i < 3 * N; i++) pos[i] += ms_rng_range(&g, -1e-3, 1e-3);
  assert_status(ms__mag_forces(mw, pos, H, 1.0, F), MS_OK);
  int warm = ms__mag_last_iterations(mw), cold = cg_iterations(N, a, chi, pos, H);
  print_message("# CG iterations, beads moved: cold %d, warm %d\n", cold, warm);
  assert_true(warm <= cold - 2);
  double c = cos(0.02), s = sin(0.02), H2[3] = {c * H[0] - s * H[1], s * H[0] + c * H[1], H[2]};
  for (int i = 0; i < 3 * N; i++) pos[i] += ms_rng_range(&g, -1e-3, 1e-3);
  assert_status(ms__mag_forces(mw, pos, H2, 1.0, F), MS_OK);
  warm = ms__mag_last_iterations(mw);
  cold = cg_iterations(N, a, chi, pos, H2);
  print_message("# CG iterations, beads moved and field turned: cold %d, warm %d\n", cold, warm);
  assert_true(warm <= cold - 1);
  ms__mag_destroy(mw);
}

/* AUTO uses dense up to dense_max magnetic beads (the largest uncoupled
 * block when cross_coupling = 0), CG above. */
static void test_auto_choice(void **state) {
  (void)state;
  ms_rng g = {0xa070ULL};
  enum { N = 12 };
  double pos[3 * N], a[N], chi[N], H[3] = {1, 2, 3}, F[3 * N];
  int grp[N];
  random_scene(&g, N, 12.0, 0.3, pos, a, chi);
  for (int i = 0; i < N; i++) grp[i] = i / 6;
  ms__mag_params p;
  ms__mag_params_default(&p);
  assert_int_equal(p.solver, MS__MAG_AUTO);
  p.dense_max = 6;
  ms__mag *m = NULL;
  assert_status(ms__mag_create(N, a, chi, grp, &p, &m), MS_OK);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  assert_int_equal(ms__mag_last_solver(m), MS__MAG_ITERATIVE);
  ms__mag_destroy(m);
  p.cross_coupling = 0;
  assert_status(ms__mag_create(N, a, chi, grp, &p, &m), MS_OK);
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
  assert_int_equal(ms__mag_last_solver(m), MS__MAG_DENSE);
  assert_int_equal(ms__mag_last_iterations(m), 0);
  ms__mag_destroy(m);
}

/* ---------- refusals ---------- */

static void test_overlap_refused(void **state) {
  (void)state;
  enum { N = 9 };
  double pos[3 * N], a[N], chi[N], H[3] = {0, 0, 1}, F[3 * N];
  for (int i = 0; i < N; i++) {
    a[i] = 1.0 + 0.05 * i;
    chi[i] = 1.0;
    pos[3 * i] = 10.0 * i;
    pos[3 * i + 1] = pos[3 * i + 2] = 0;
  }
  for (int s = 0; s < 2; s++) {
    ms__mag *m = make(N, a, chi, NULL, s ? MS__MAG_ITERATIVE : MS__MAG_DENSE, 0, 1);
    assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
    double mom[3 * N];
    memcpy(mom, ms__mag_moments(m), sizeof mom);
    /* bead 7 moved to 2.1 from bead 3 (a_3 + a_7 = 2.5): overlap */
    double p2[3 * N];
    memcpy(p2, pos, sizeof p2);
    p2[21] = pos[9] + 2.1;
    for (int k = 0; k < 3 * N; k++) F[k] = -5.0;
    assert_status(ms__mag_forces(m, p2, H, 1.0, F), MS_ERR_OVERLAP);
    const char *msg = ms__mag_error(m);
    assert_non_null(strstr(msg, "3 and 7"));
    assert_non_null(strstr(msg, "2.1"));
    for (int k = 0; k < 3 * N; k++) {
      assert_true(F[k] == -5.0);
      assert_true(ms__mag_moments(m)[k] == mom[k]);
    }
    /* exactly touching (2.5 = a_3 + a_7, representable) is refused too */
    p2[21] = pos[9] + 2.5;
    assert_status(ms__mag_forces(m, p2, H, 1.0, F), MS_ERR_OVERLAP);
    /* a success clears the message */
    assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_OK);
    assert_string_equal(ms__mag_error(m), "");
    ms__mag_destroy(m);
  }
  /* without cross coupling, beads of different groups do not interact and
   * are not checked against each other (the stepper checks contacts) */
  int grp[N] = {0, 0, 0, 0, 1, 1, 1, 1, 1};
  double p3[3 * N];
  memcpy(p3, pos, sizeof p3);
  p3[21] = pos[9] + 2.1;
  ms__mag *m = make(N, a, chi, grp, MS__MAG_DENSE, 0, 0);
  assert_status(ms__mag_forces(m, p3, H, 1.0, F), MS_OK);
  ms__mag_destroy(m);
}

static void test_nonfinite_refused(void **state) {
  (void)state;
  double a[3] = {1, 1, 6}, chi[3] = {1, 1, 0};
  double pos[9] = {0, 0, 0, 3, 0, 0, 12, 0, 0}, H[3] = {1, 0, 0}, F[9];
  ms__mag *m = make(3, a, chi, NULL, MS__MAG_AUTO, 0, 1);
  double bad[3] = {NAN, INFINITY, -INFINITY};
  for (int b = 0; b < 3; b++) {
    double p2[9], H2[3] = {1, 0, 0};
    memcpy(p2, pos, sizeof p2);
    p2[7] = bad[b]; /* even a non-magnetic particle: a NaN anywhere is a failure */
    for (int k = 0; k < 9; k++) F[k] = 3.0;
    assert_status(ms__mag_forces(m, p2, H, 1.0, F), MS_ERR_NONFINITE);
    assert_non_null(strstr(ms__mag_error(m), "particle 2"));
    H2[1] = bad[b];
    assert_status(ms__mag_forces(m, pos, H2, 1.0, F), MS_ERR_NONFINITE);
    assert_status(ms__mag_forces(m, pos, H, bad[b], F), MS_ERR_NONFINITE);
    for (int k = 0; k < 9; k++) assert_true(F[k] == 3.0);
  }
  assert_status(ms__mag_forces(m, pos, H, 0.0, F), MS_ERR_INVALID);
  assert_status(ms__mag_forces(m, pos, H, -1.0, F), MS_ERR_INVALID);
  /* a field so strong that the moments overflow is refused, not returned */
  double Hbig[3] = {1e200, 0, 0};
  assert_status(ms__mag_forces(m, pos, Hbig, 1.0, F), MS_ERR_NONFINITE);
  assert_status(ms__mag_forces(NULL, pos, H, 1.0, F), MS_ERR_NULL);
  assert_status(ms__mag_forces(m, NULL, H, 1.0, F), MS_ERR_NULL);
  assert_status(ms__mag_forces(m, pos, NULL, 1.0, F), MS_ERR_NULL);
  assert_status(ms__mag_forces(m, pos, H, 1.0, NULL), MS_ERR_NULL);
  for (int k = 0; k < 9; k++) assert_true(ms__mag_moments(m)[k] == 0.0);
  assert_true(isnan(ms__mag_energy(NULL, H, 1.0)));
  assert_true(isnan(ms__mag_energy(m, NULL, 1.0)));
  ms__mag_destroy(m);
}

/* CG capped at one iteration on a coupled 10-bead scene cannot reach 1e-14. */
static void test_noconv(void **state) {
  (void)state;
  ms_rng g = {0x600dULL};
  enum { N = 10 };
  double pos[3 * N], a[N], chi[N], H[3] = {1, 1, 0}, F[3 * N];
  random_scene(&g, N, 8.0, 0.2, pos, a, chi);
  ms__mag_params p;
  ms__mag_params_default(&p);
  p.solver = MS__MAG_ITERATIVE;
  p.iter_tol = 1e-14;
  p.iter_max = 1;
  ms__mag *m = NULL;
  assert_status(ms__mag_create(N, a, chi, NULL, &p, &m), MS_OK);
  for (int k = 0; k < 3 * N; k++) F[k] = 2.0;
  assert_status(ms__mag_forces(m, pos, H, 1.0, F), MS_ERR_NOCONV);
  assert_non_null(strstr(ms__mag_error(m), "iterations"));
  for (int k = 0; k < 3 * N; k++) assert_true(F[k] == 2.0);
  assert_int_equal(ms__mag_last_solver(m), MS__MAG_AUTO); /* no success yet */
  ms__mag_destroy(m);
}

/* np = 0 is refused (MS_ERR_INVALID): every scene has particles, so zero is
 * a caller's miscount. group may be NULL only with cross coupling. */
static void test_create_arguments(void **state) {
  (void)state;
  double a[2] = {1, 1.3}, chi[2] = {1, 0.85};
  int grp[2] = {0, 1};
  ms__mag_params p, q;
  ms__mag_params_default(&p);
  ms__mag_params_default(NULL); /* no-op */
  ms__mag *m = (ms__mag *)&p;
  assert_status(ms__mag_create(2, a, chi, NULL, &p, NULL), MS_ERR_NULL);
  assert_status(ms__mag_create(2, NULL, chi, NULL, &p, &m), MS_ERR_NULL);
  assert_null(m);
  assert_status(ms__mag_create(2, a, NULL, NULL, &p, &m), MS_ERR_NULL);
  assert_status(ms__mag_create(2, a, chi, NULL, NULL, &m), MS_ERR_NULL);
  assert_status(ms__mag_create(0, a, chi, NULL, &p, &m), MS_ERR_INVALID);
  assert_null(m);
  double bad_a[2] = {1, -1}, zero_a[2] = {0, 1}, nan_a[2] = {NAN, 1};
  assert_status(ms__mag_create(2, bad_a, chi, NULL, &p, &m), MS_ERR_INVALID);
  assert_status(ms__mag_create(2, zero_a, chi, NULL, &p, &m), MS_ERR_INVALID);
  assert_status(ms__mag_create(2, nan_a, chi, NULL, &p, &m), MS_ERR_NONFINITE);
  double bad_c[2] = {1, -0.1}, inf_c[2] = {INFINITY, 1};
  assert_status(ms__mag_create(2, a, bad_c, NULL, &p, &m), MS_ERR_INVALID);
  assert_status(ms__mag_create(2, a, inf_c, NULL, &p, &m), MS_ERR_NONFINITE);
  q = p;
  q.solver = (ms__mag_solver)3;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q = p;
  q.iter_tol = 0;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q.iter_tol = 1;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q.iter_tol = NAN;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_NONFINITE);
  q = p;
  q.iter_max = 0;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q = p;
  q.cross_coupling = 2;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q = p;
  q.rcond_min = -1e-3;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_INVALID);
  q = p;
  q.cross_coupling = 0;
  assert_status(ms__mag_create(2, a, chi, NULL, &q, &m), MS_ERR_NULL);
  assert_null(m);
  assert_status(ms__mag_create(2, a, chi, grp, &q, &m), MS_OK);
  assert_non_null(m);
  assert_string_equal(ms__mag_error(m), "");
  assert_int_equal(ms__mag_last_solver(m), MS__MAG_AUTO);
  ms__mag_destroy(m);
  ms__mag_destroy(NULL);
  assert_null(ms__mag_moments(NULL));
  assert_null(ms__mag_total_field(NULL));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_two_beads_along),
      cmocka_unit_test(test_two_beads_across),
      cmocka_unit_test(test_two_beads_oblique),
      cmocka_unit_test(test_indefinite_fallback),
      cmocka_unit_test(test_singular_refused),
      cmocka_unit_test(test_moments_satisfy_eq4),
      cmocka_unit_test(test_newton_third_law_and_torque),
      cmocka_unit_test(test_rotation_covariance),
      cmocka_unit_test(test_energy_gradient_fd),
      cmocka_unit_test(test_chi_zero_everywhere),
      cmocka_unit_test(test_chi_zero_member),
      cmocka_unit_test(test_cross_coupling_equals_groups_alone),
      cmocka_unit_test(test_cross_coupling_far_field),
      cmocka_unit_test(test_dense_vs_iterative),
      cmocka_unit_test(test_warm_start),
      cmocka_unit_test(test_auto_choice),
      cmocka_unit_test(test_overlap_refused),
      cmocka_unit_test(test_nonfinite_refused),
      cmocka_unit_test(test_noconv),
      cmocka_unit_test(test_create_arguments),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
