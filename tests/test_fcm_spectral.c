/* Periodic spectral FCM backend (lib/fcm_spectral.c), default suite.
 *
 * References, all independent of the grid code:
 * - exact periodic FCM results for one particle in a cubic box, derived in
 *   docs/fcm_periodic.md: translation 1/(6 pi eta a) (1 - c a/L + 4 (a/L)^3)
 *   with Hasimoto's c = 2.837297479, rotation 1/(8 pi eta a^3)(1 - 4 pi a^3/(3 L^3)),
 *   both exact up to terms ~ exp(-L^2/(4 sigma^2)) (below 1e-30 here);
 * - the periodic FCM mobility of any configuration by direct lattice sums
 *   over wavevectors (no grid, no truncation; the Gaussians make the sum
 *   converge to round-off by |k| = 7/sigma_X), below: lattice_apply();
 * - the unbounded closed forms of docs/model.md#closed-forms for the approach to the
 *   unbounded fluid as the box grows.
 * The rule behind grid_tol bounds each entry of the grand mobility relative
 * to the self term of its block (1/(6 pi eta a_min) etc.); the tests check
 * results against tol times those scales, summed over the inputs (1-norm).
 *
 * The references are shared with the slow suite (spectral_checks.h). */
#include "fcm_spectral.h"
#include "fluid_internal.h"
#include "lapack.h"
#include "ms_test.h"

#include <stdlib.h>
#include <string.h>

#include "spectral_checks.h"

static double max_abs_diff(const double *a, const double *b, size_t len) {
  double m = 0;
  for (size_t k = 0; k < len; k++) m = fmax(m, fabs(a[k] - b[k]));
  return m;
}


/* One particle in cubic boxes: the exact periodic FCM translation mobility.
 * Terms kept: -c a/L (the images' Stokeslets, Hasimoto) and +4 (a/L)^3 (the
 * Gaussian's width against the uniform back-flow of the removed zero mode;
 * 4 = 4 pi sigma_D^2/a^2, not the 4 pi/3 of a rigid sphere); the rest of the
 * series vanishes for Gaussians up to exp(-L^2/(4 sigma_D^2)) < 1e-40. So
 * the only error is the grid's: grid_tol times the self scale. */
static void test_self_translation_hasimoto(void **state) {
  (void)state;
  const double a = 1.3, eta = 2.385, tol = 1e-6;
  const double Ls[2] = {7.9, 12.4};
  for (int t = 0; t < 2; t++) {
    double L = Ls[t];
    ms_fluid_params p = sp_params(MS_FCM_TORQUES, L, L, L, tol);
    p.viscosity = eta;
    ms__spectral *s = sp_make(&p, 1, &a);
    double Y[3] = {-3.21, 17.4, 0.77}, F[3] = {0.3, -1.1, 0.7}, V[3], O[3];
    assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, NULL, NULL), MS_OK);
    double mu0 = 1 / (6 * M_PI * eta * a), x = a / L;
    double mu = mu0 * (1 - HASIMOTO_C * x + 4 * x * x * x);
    bounds b = tol_bounds(1, &a, eta, F, NULL, NULL, tol);
    double want[3] = {mu * F[0], mu * F[1], mu * F[2]};
    check_vec(V, want, 3, b.v, "V");
    /* no translation-rotation coupling for one particle (inversion symmetry) */
    double zero[3] = {0, 0, 0};
    check_vec(O, zero, 3, b.o, "Omega");
    /* the periodic correction is real: V differs from the unbounded value by
     * c a/L ~ 0.3-0.5, far beyond tol */
    assert_true(fabs(V[0] - mu0 * F[0]) > 100 * b.v);
    ms__spectral_destroy(s);
  }
}

/* One particle, rotation from torque: Omega = tau/(8 pi eta a^3)
 * (1 - 4 pi a^3 / (3 L^3)) exactly (the k = 0 exclusion of a smooth,
 * non-decaying integrand, averaged over the cubic lattice), at both the
 * torques level (spread and integrated) and the forces level (added). */
static void test_self_rotation_exact(void **state) {
  (void)state;
  const double a = 0.85, tol = 1e-6, L = 6.3;
  for (int lev = 0; lev < 2; lev++) {
    ms_fluid_params p = sp_params(lev ? MS_FCM_TORQUES : MS_FCM_FORCES, L, L, L, tol);
    ms__spectral *s = sp_make(&p, 1, &a);
    double Y[3] = {1.11, 2.22, 3.33}, F[3] = {0, 0, 0}, T[3] = {-0.4, 1.9, 0.65}, V[3], O[3];
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, NULL, NULL), MS_OK);
    double mr = 1 / (8 * M_PI * a * a * a);
    if (lev) mr *= 1 - 4 * M_PI * a * a * a / (3 * L * L * L);
    bounds b = tol_bounds(1, &a, 1, NULL, T, NULL, tol);
    double want[3] = {mr * T[0], mr * T[1], mr * T[2]}, zero[3] = {0, 0, 0};
    /* forces level: the torque is not spread, Omega is the analytic self
     * term, exact to round-off (1e-15 relative) */
    check_vec(O, want, 3, lev ? b.o : 1e-14 * mr * 2, "Omega");
    check_vec(V, zero, 3, b.v, "V");
    ms__spectral_destroy(s);
  }
}

/* Three particles of different radii, every level, against the lattice
 * sums: the grid rule's promise. The full level passes the strain errors
 * through the stresslet solve, whose matrix is dominated by the self terms
 * used in the bound: factor 3 allowed for that amplification. */
static void test_against_lattice_sums(void **state) {
  (void)state;
  const double rad[3] = {1.0, 1.6, 0.9}, box[3] = {9.3, 10.1, 8.7}, tol = 1e-5;
  double Y[9] = {1.1, 2.3, 4.4, 3.7, 1.9, 5.2, 6.1, 7.7, 0.4};
  double F[9] = {0.7, -1.2, 0.4, -0.3, 0.9, 1.1, 0.5, 0.25, -0.8};
  double T[9] = {1.3, 0.2, -0.7, -1.1, 0.6, 0.45, 0.3, -0.9, 1.4};
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid_params p = sp_params((ms_fcm_level)lev, box[0], box[1], box[2], tol);
    ms__spectral *s = sp_make(&p, 3, rad);
    double V[9], O[9], S[27], Vr[9], Or[9], Sr[27];
    memset(S, 0, sizeof S);
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
    if (lev == MS_FCM_FULL) {
      lattice_full(3, rad, box, 1, Y, F, T, Vr, Or, Sr);
    } else {
      lattice_apply_checked(3, rad, box, 1, Y, F, lev == MS_FCM_TORQUES ? T : NULL, NULL, Vr, Or, NULL);
      memset(Sr, 0, sizeof Sr);
      if (lev == MS_FCM_FORCES)
        for (int i = 0; i < 3; i++)
          for (int k = 0; k < 3; k++)
            Or[3 * i + k] += T[3 * i + k] / (8 * M_PI * pow(rad[i], 3));
    }
    bounds b = tol_bounds(3, rad, 1, F, T, NULL, tol);
    double amp = lev == MS_FCM_FULL ? 3 : 1;
    check_vec(V, Vr, 9, amp * b.v, "V");
    check_vec(O, Or, 9, amp * b.o, "Omega");
    check_vec(S, Sr, 27, amp * b.s, "S");
    ms__spectral_destroy(s);
  }
}

/* As the box grows the periodic pair mobility approaches the unbounded one
 * shifted by the images' uniform Stokeslet field, -c/(6 pi eta L) I (the
 * constant part of the regular periodic Green's function); what remains is
 * its curvature, O(r^2/L^3). Checked: the remainder at L = 12 is below
 * r^2/(eta L^3) (a coefficient-1 bound on the Taylor term), and doubling
 * L divides it by at least 5 (8 expected; the grid error, 1e-6 of the
 * self scale, is 1e-3 of the remainder at L = 24). */
static void test_approach_unbounded(void **state) {
  (void)state;
  const double rad[2] = {1, 1}, tol = 1e-6;
  const double r[3] = {2.1, -1.7, 1.4};
  double rem[2];
  for (int t = 0; t < 2; t++) {
    double L = 12.0 * (t + 1);
    ms_fluid_params p = sp_params(MS_FCM_FORCES, L, L, L, tol);
    ms__spectral *s = sp_make(&p, 2, rad);
    double Y[6] = {0.3, 0.4, 0.5, 0.3 + r[0], 0.4 + r[1], 0.5 + r[2]};
    double M12[9], Mu[9];
    for (int c = 0; c < 3; c++) {
      double F[6] = {0, 0, 0, 0, 0, 0}, V[6], O[6];
      F[3 + c] = 1;
      assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, NULL, NULL), MS_OK);
      for (int q = 0; q < 3; q++) M12[3 * q + c] = V[q];
    }
    double sd = ms__sigma_delta(1);
    unbounded_tt(r, 2 * sd * sd, 1, Mu);
    double worst = 0;
    for (int k = 0; k < 9; k++) {
      double shift = (k % 4 == 0) ? -HASIMOTO_C / (6 * M_PI * L) : 0;
      worst = fmax(worst, fabs(M12[k] - (Mu[k] + shift)));
    }
    rem[t] = worst;
    ms__spectral_destroy(s);
  }
  double r2 = ms__dot3(r, r);
  assert_true(rem[0] < r2 / (12.0 * 12.0 * 12.0));
  if (!(rem[1] < rem[0] / 5)) print_error("remainders %g %g\n", rem[0], rem[1]);
  assert_true(rem[1] < rem[0] / 5);
}

/* Moving every particle by a fraction of a cell changes the sampling of
 * every Gaussian; the results must not move by more than the tolerance
 * (each configuration is within tol of the exact, shift-invariant answer,
 * hence 2 tol between them). Whole box periods must change nothing beyond
 * round-off: wrapping is exact up to the rounding of x - L floor(x/L)
 * (1e-15 L), which moves a Gaussian by 1e-15 of its width. */
static void test_shift_invariance(void **state) {
  (void)state;
  const double rad[3] = {1.0, 1.2, 0.8}, box[3] = {8.5, 8.5, 9.4}, tol = 1e-4;
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, box[0], box[1], box[2], tol);
  ms__spectral *s = sp_make(&p, 3, rad);
  int g[3];
  ms__spectral_grid(s, g, NULL, NULL);
  ms_rng rng = {0x5eed1234abcdULL};
  double Y[9], F[9], T[9], V0[9], O0[9], V1[9], O1[9], Y1[9];
  random_config(&rng, 3, box, Y, F, T);
  assert_status(ms__spectral_solve(s, Y, F, T, V0, O0, NULL, NULL), MS_OK);
  const double frac[3] = {0.37, 0.61, 0.13};
  for (int k = 0; k < 9; k++) Y1[k] = Y[k] + frac[k % 3] * box[k % 3] / g[k % 3];
  assert_status(ms__spectral_solve(s, Y1, F, T, V1, O1, NULL, NULL), MS_OK);
  bounds b = tol_bounds(3, rad, 1, F, T, NULL, tol);
  check_vec(V1, V0, 9, 2 * b.v, "V shifted");
  check_vec(O1, O0, 9, 2 * b.o, "Omega shifted");
  /* the shift did change the numbers (the test can fail) */
  assert_true(max_abs_diff(V1, V0, 9) > 0);
  for (int k = 0; k < 9; k++) Y1[k] = Y[k] + (double)((k % 5) - 2) * 3 * box[k % 3];
  assert_status(ms__spectral_solve(s, Y1, F, T, V1, O1, NULL, NULL), MS_OK);
  double vs = b.v / tol, os = b.o / tol;
  check_vec(V1, V0, 9, 1e-12 * vs, "V periodic image");
  check_vec(O1, O0, 9, 1e-12 * os, "Omega periodic image");
  /* absurdly far away is still in the box (the wrap is exact), and finite */
  for (int k = 0; k < 9; k++) Y1[k] = Y[k] + (k % 2 ? 1e300 : -3e299);
  assert_status(ms__spectral_solve(s, Y1, F, T, V1, O1, NULL, NULL), MS_OK);
  for (int k = 0; k < 9; k++) assert_true(isfinite(V1[k]) && isfinite(O1[k]));
  ms__spectral_destroy(s);
}

/* Tightening grid_tol must reduce the error against the lattice sums, and
 * each error must stay within its tolerance. */
static void test_error_falls_with_tol(void **state) {
  (void)state;
  const double rad[2] = {1, 1.3}, box[3] = {9.5, 9.5, 9.5};
  double Y[6] = {1.2, 3.4, 2.2, 3.1, 4.6, 3.9};
  double F[6] = {0.8, -0.5, 0.3, 0.2, 1.1, -0.6}, T[6] = {0.4, 0.9, -1.2, -0.7, 0.1, 0.5};
  double Vr[6], Or[6];
  lattice_apply_checked(2, rad, box, 1, Y, F, T, NULL, Vr, Or, NULL);
  const double tols[4] = {1e-2, 1e-4, 1e-6, 1e-8};
  double prev = INFINITY;
  for (int t = 0; t < 4; t++) {
    ms_fluid_params p = sp_params(MS_FCM_TORQUES, box[0], box[1], box[2], tols[t]);
    ms__spectral *s = sp_make(&p, 2, rad);
    double V[6], O[6];
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, NULL, NULL), MS_OK);
    bounds b = tol_bounds(2, rad, 1, F, T, NULL, tols[t]);
    check_vec(V, Vr, 6, b.v, "V");
    check_vec(O, Or, 6, b.o, "Omega");
    /* error in units of the tolerance's own scale */
    double err = fmax(max_abs_diff(V, Vr, 6) / (b.v / tols[t]), max_abs_diff(O, Or, 6) / (b.o / tols[t]));
    assert_true(err < prev);
    prev = err;
    ms__spectral_destroy(s);
  }
}

/* The zero Fourier mode. (a) A force-free pair of equal particles has no
 * drift: V1 + V2 = 0 by the symmetry M11 = M22, M12 = M21 of the exact
 * answer, so to 2 tol on a grid. (b) A single force is balanced by a uniform
 * pressure gradient and the fluid's mean velocity is zero: the particle moves
 * at the Hasimoto mobility (test above), and a force-free tracer anywhere
 * sees only the velocity relative to that zero mean: averaged over tracer
 * positions filling the box on a lattice of 4^3 sites with spacing L/4, its
 * velocity averages to sum over k in (8 pi/L) Z^3 of the field, the k = 0
 * term of which is the removed mean; the rest is ~ exp(-(8 pi sigma/L)^2)
 * relative (1e-9 here). */
static void test_zero_mode(void **state) {
  (void)state;
  const double rad[2] = {1.1, 1.1}, L = 7.5, tol = 1e-6;
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, L, L, L, tol);
  ms__spectral *s = sp_make(&p, 2, rad);
  double Y[6] = {1.3, 2.9, 0.4, 3.8, 1.2, 2.7}, F[6] = {0.6, -0.9, 1.2, -0.6, 0.9, -1.2};
  double V[6], O[6];
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, NULL, NULL), MS_OK);
  bounds b = tol_bounds(2, rad, 1, F, NULL, NULL, tol);
  for (int k = 0; k < 3; k++) assert_close(V[k] + V[3 + k], 0, 0, 2 * b.v);
  assert_true(fabs(V[0]) > 1e3 * b.v); /* and they do move */
  ms__spectral_destroy(s);

  /* tracer average: one forced particle and one force-free tracer on a
   * lattice of m^3 sites */
  enum { MT = 8 };
  double mean[3] = {0, 0, 0}, scale = 0;
  p.level = MS_FCM_FORCES;
  s = sp_make(&p, 2, rad);
  double Yt[6] = {2.05, 3.3, 5.1, 0, 0, 0}, Ft[6] = {0.5, 1.0, -0.7, 0, 0, 0};
  for (int a = 0; a < MT; a++)
    for (int c = 0; c < MT; c++)
      for (int e = 0; e < MT; e++) {
        Yt[3] = 0.3 + a * L / MT;
        Yt[4] = 0.7 + c * L / MT;
        Yt[5] = 0.1 + e * L / MT;
        assert_status(ms__spectral_solve(s, Yt, Ft, NULL, V, O, NULL, NULL), MS_OK);
        for (int k = 0; k < 3; k++) mean[k] += V[3 + k] / (MT * MT * MT);
        scale = fmax(scale, fabs(V[3]));
      }
  /* The lattice average of the tracer velocity keeps only the wavevectors
   * K in (2 pi MT/L) Z^3 of u Delta_t; K = 0 is the mean flow, the others
   * are bounded by |F| exp(-K^2 sigma_D^2)/(eta K^2 vol) each. */
  double alias = 0, sd = ms__sigma_delta(rad[0]), f1 = fabs(Ft[0]) + fabs(Ft[1]) + fabs(Ft[2]);
  for (int a = -3; a <= 3; a++)
    for (int c = -3; c <= 3; c++)
      for (int e = -3; e <= 3; e++) {
        if (!a && !c && !e) continue;
        double K2 = pow(2 * M_PI * MT / L, 2) * (a * a + c * c + e * e);
        alias += f1 * exp(-K2 * sd * sd) / (K2 * L * L * L);
      }
  b = tol_bounds(2, rad, 1, Ft, NULL, NULL, tol);
  for (int k = 0; k < 3; k++) assert_close(mean[k], 0, 0, b.v + alias);
  assert_true(scale > 100 * (b.v + alias)); /* the tracer does move */
  ms__spectral_destroy(s);
}

/* Full level: the stresslets returned make every particle's Xi-averaged
 * strain vanish (16): the strain recomputed with them, by an independent
 * pass, is stresslet_tol of the strain without them (plus round-off of the
 * recursion, ~1e-15 per iteration). Warm start: restarting from the answer
 * needs no iteration; from a perturbed answer it returns the same S. */
static void test_full_level_strain_vanishes(void **state) {
  (void)state;
  const double rad[2] = {1.0, 1.4}, L = 9.0;
  ms_fluid_params p = sp_params(MS_FCM_FULL, L, L, L, 1e-4);
  p.stresslet_tol = 1e-10;
  ms__spectral *s = sp_make(&p, 2, rad);
  double Y[6] = {2.0, 3.0, 4.0, 4.1, 3.6, 2.8}, F[6] = {0.3, 1.2, -0.4, -0.5, 0.2, 0.9};
  double T[6] = {0.8, -0.3, 0.5, 0.1, 0.7, -1.1};
  double V[6], O[6], S[18], E[18], E0[18], Vc[6], Oc[6];
  memset(S, 0, sizeof S);
  assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
  int it;
  double res;
  ms__spectral_stats(s, &it, &res);
  assert_true(it >= 1 && res <= p.stresslet_tol);
  for (int i = 0; i < 2; i++) {
    const double *q = S + 9 * i;
    assert_close(q[0] + q[4] + q[8], 0, 0, 1e-15 * (fabs(q[0]) + fabs(q[4]) + fabs(q[8])) + 1e-300);
    assert_close(q[1], q[3], 0, 1e-15 * fabs(q[1]) + 1e-300);
    assert_close(q[2], q[6], 0, 1e-15 * fabs(q[2]) + 1e-300);
    assert_close(q[5], q[7], 0, 1e-15 * fabs(q[5]) + 1e-300);
  }
  assert_status(ms__spectral_apply(s, Y, F, T, NULL, Vc, Oc, E0, NULL), MS_OK);
  assert_status(ms__spectral_apply(s, Y, F, T, S, Vc, Oc, E, NULL), MS_OK);
  assert_true(dev_norm(E0, 2) > 0);
  assert_true(dev_norm(E, 2) <= 1.5 * p.stresslet_tol * dev_norm(E0, 2));
  /* the independent pass also reproduces V and Omega of the solve, which
   * were accumulated along the CG with the coefficients of S: the same
   * linear combination, so equal to round-off (1e-12 of the scale allows
   * ~1e3 eps of accumulation over the iterations) */
  bounds b = tol_bounds(2, rad, 1, F, T, NULL, 1e-12);
  check_vec(Vc, V, 6, b.v, "V accumulated");
  check_vec(Oc, O, 6, b.o, "Omega accumulated");
  /* warm starts */
  double S2[18], V2[6], O2[6];
  memcpy(S2, S, sizeof S);
  assert_status(ms__spectral_solve(s, Y, F, T, V2, O2, S2, NULL), MS_OK);
  ms__spectral_stats(s, &it, &res);
  assert_int_equal(it, 0);
  for (int k = 0; k < 18; k++) S2[k] = S[k] * (1 + 0.05 * ((k % 3) - 1));
  assert_status(ms__spectral_solve(s, Y, F, T, V2, O2, S2, NULL), MS_OK);
  bounds bs = tol_bounds(2, rad, 1, F, T, NULL, 1e-9);
  check_vec(S2, S, 18, bs.s, "S warm");
  ms__spectral_destroy(s);
}

/* Rectangular boxes. (a) Permuting the axes of the box together with every
 * vector permutes the grid exactly (each axis is sized independently), so
 * results agree to FFT round-off (1e-13 of the scale; FFTW orders its
 * operations differently per axis). (b) A box L x L x 2L holding two copies
 * of a configuration (the second shifted by L along z), on a grid of the
 * same spacing, is the same periodic problem as one copy in L^3: agreement
 * to round-off. */
static void permute(const double *in, double *out, size_t n, size_t stride, const int *pm) {
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) out[stride * i + pm[d]] = in[stride * i + d];
}

static void test_rectangular_box(void **state) {
  (void)state;
  const double rad[3] = {1.0, 0.8, 1.25}, box[3] = {8.4, 10.2, 12.9}, tol = 1e-4;
  const int pm[3] = {2, 0, 1}; /* axis d goes to pm[d] */
  ms_rng rng = {0xb0c5ULL};
  double Y[9], F[9], T[9];
  random_config(&rng, 3, box, Y, F, T);
  for (int lev = MS_FCM_TORQUES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid_params p = sp_params((ms_fcm_level)lev, box[0], box[1], box[2], tol);
    ms__spectral *s = sp_make(&p, 3, rad);
    double bx2[3], Y2[9], F2[9], T2[9];
    permute(box, bx2, 1, 3, pm);
    permute(Y, Y2, 3, 3, pm);
    permute(F, F2, 3, 3, pm);
    permute(T, T2, 3, 3, pm);
    ms_fluid_params p2 = sp_params((ms_fcm_level)lev, bx2[0], bx2[1], bx2[2], tol);
    ms__spectral *s2 = sp_make(&p2, 3, rad);
    int g[3], g2[3];
    ms__spectral_grid(s, g, NULL, NULL);
    ms__spectral_grid(s2, g2, NULL, NULL);
    for (int d = 0; d < 3; d++) assert_int_equal(g2[pm[d]], g[d]);
    double V[9], O[9], S[27], V2[9], O2[9], S2[27], Vp[9], Op[9];
    memset(S, 0, sizeof S);
    memset(S2, 0, sizeof S2);
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
    assert_status(ms__spectral_solve(s2, Y2, F2, T2, V2, O2, S2, NULL), MS_OK);
    permute(V, Vp, 3, 3, pm);
    permute(O, Op, 3, 3, pm);
    bounds b = tol_bounds(3, rad, 1, F, T, NULL, 1e-12);
    check_vec(V2, Vp, 9, b.v, "V permuted");
    check_vec(O2, Op, 9, b.o, "Omega permuted");
    if (lev == MS_FCM_FULL) { /* S_ij goes to S_pm(i)pm(j); CG to 1e-10 */
      bounds bs = tol_bounds(3, rad, 1, F, T, NULL, 1e-9);
      for (int i = 0; i < 3; i++)
        for (int a = 0; a < 3; a++)
          for (int c = 0; c < 3; c++)
            assert_close(S2[9 * i + 3 * pm[a] + pm[c]], S[9 * i + 3 * a + c], 0, bs.s);
    }
    ms__spectral_destroy(s);
    ms__spectral_destroy(s2);
  }

  /* (b) two copies along z */
  const double L = 8.1;
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, L, L, L, tol);
  p.grid[0] = p.grid[1] = p.grid[2] = 27;
  ms__spectral *s1 = sp_make(&p, 3, rad);
  ms_fluid_params q = sp_params(MS_FCM_TORQUES, L, L, 2 * L, tol);
  q.grid[0] = q.grid[1] = 27;
  q.grid[2] = 54;
  double rad6[6] = {1.0, 0.8, 1.25, 1.0, 0.8, 1.25};
  ms__spectral *s6 = sp_make(&q, 6, rad6);
  double bxc[3] = {L, L, L}, Yc[18], Fc[18], Tc[18], V1[9], O1[9], V6[18], O6[18];
  random_config(&rng, 3, bxc, Yc, Fc, Tc);
  for (int k = 0; k < 9; k++) {
    Yc[9 + k] = Yc[k] + (k % 3 == 2 ? L : 0);
    Fc[9 + k] = Fc[k];
    Tc[9 + k] = Tc[k];
  }
  assert_status(ms__spectral_solve(s1, Yc, Fc, Tc, V1, O1, NULL, NULL), MS_OK);
  assert_status(ms__spectral_solve(s6, Yc, Fc, Tc, V6, O6, NULL, NULL), MS_OK);
  bounds b = tol_bounds(3, rad, 1, Fc, Tc, NULL, 1e-12);
  check_vec(V6, V1, 9, b.v, "V copy 1");
  check_vec(V6 + 9, V1, 9, b.v, "V copy 2");
  check_vec(O6, O1, 9, b.o, "Omega copy 1");
  check_vec(O6 + 9, O1, 9, b.o, "Omega copy 2");
  ms__spectral_destroy(s1);
  ms__spectral_destroy(s6);
}

/* The discrete grand mobility, written as (V, Omega, -E) against
 * (F, tau, S), is J^T L J with L the (symmetric positive semi-definite)
 * spectral Stokes solve and J the spreading: symmetric to round-off and
 * positive semi-definite, for any radii and positions (docs/model.md#closed-forms). Round
 * off: each entry is a sum of ~1e5 grid terms, error ~1e-13 of the largest
 * entry. */
static void test_grand_mobility_gram(void **state) {
  (void)state;
  const double rad[3] = {1.0, 1.5, 0.8}, box[3] = {8.2, 9.0, 8.6};
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, box[0], box[1], box[2], 1e-4);
  ms__spectral *s = sp_make(&p, 3, rad);
  ms_rng rng = {0x9a11ULL};
  double Y[9];
  random_config(&rng, 3, box, Y, NULL, NULL);
  Y[3] = Y[0] + 1.1; /* two particles overlap: FCM is regular there */
  enum { NC = 33 };
  double *M = calloc(NC * NC, sizeof(double));
  assert_non_null(M);
  for (int col = 0; col < NC; col++) {
    double F[9] = {0}, T[9] = {0}, S[27] = {0}, V[9], O[9], E[27];
    int i = col / 11, c = col % 11;
    if (c < 3)
      F[3 * i + c] = 1;
    else if (c < 6)
      T[3 * i + c - 3] = 1;
    else
      sbasis(c - 6, S + 9 * i);
    assert_status(ms__spectral_apply(s, Y, F, T, S, V, O, E, NULL), MS_OK);
    for (int j = 0; j < 3; j++) {
      for (int k = 0; k < 3; k++) {
        M[col * NC + 11 * j + k] = V[3 * j + k];
        M[col * NC + 11 * j + 3 + k] = O[3 * j + k];
      }
      for (int a = 0; a < 5; a++) {
        double B[9], acc = 0;
        sbasis(a, B);
        for (int k = 0; k < 9; k++) acc += B[k] * E[9 * j + k];
        M[col * NC + 11 * j + 6 + a] = -acc;
      }
    }
  }
  double mx = 0;
  for (int k = 0; k < NC * NC; k++) mx = fmax(mx, fabs(M[k]));
  for (int r = 0; r < NC; r++)
    for (int c = 0; c < r; c++) assert_close(M[r * NC + c], M[c * NC + r], 0, 1e-13 * mx);
  double w[NC], work[10 * NC];
  int nn = NC, lw = 10 * NC, info = 0;
  dsyev_("N", "U", &nn, M, &nn, w, work, &lw, &info);
  assert_int_equal(info, 0);
  /* eigenvalue error of a symmetric solve: ~ NC eps ||M|| */
  assert_true(w[0] > -1e-13 * mx);
  assert_true(w[NC - 1] > 0);
  free(M);
  ms__spectral_destroy(s);
}

/* The FOURIER option (vorticity and strain computed spectrally, eq. 18 read
 * literally) is another discretisation of the same integrals: it agrees with
 * the lattice sums to the tolerance at every level. */
static void test_fourier_derivatives(void **state) {
  (void)state;
  const double rad[2] = {1.0, 1.2}, box[3] = {8.3, 8.3, 8.9}, tol = 1e-5;
  double Y[6] = {1.5, 2.5, 3.5, 4.0, 3.1, 1.9}, F[6] = {0.4, -0.8, 1.0, 0.6, 0.3, -0.2};
  double T[6] = {-0.5, 0.7, 0.9, 1.2, -0.4, 0.3};
  ms__spectral_opts o;
  ms__spectral_opts_default(&o);
  o.deriv = MS__SPECTRAL_FOURIER;
  for (int lev = MS_FCM_TORQUES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid_params p = sp_params((ms_fcm_level)lev, box[0], box[1], box[2], tol);
    ms__spectral *s = NULL;
    assert_status(ms__spectral_create_ex(&p, 2, rad, &o, &s, NULL), MS_OK);
    double V[6], O[6], S[18] = {0}, Vr[6], Or[6], Sr[18] = {0};
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
    if (lev == MS_FCM_FULL)
      lattice_full(2, rad, box, 1, Y, F, T, Vr, Or, Sr);
    else
      lattice_apply_checked(2, rad, box, 1, Y, F, T, NULL, Vr, Or, NULL);
    bounds b = tol_bounds(2, rad, 1, F, T, NULL, tol);
    double amp = lev == MS_FCM_FULL ? 3 : 1; /* as in test_against_lattice_sums */
    check_vec(V, Vr, 6, amp * b.v, "V");
    check_vec(O, Or, 6, amp * b.o, "Omega");
    check_vec(S, Sr, 18, amp * b.s, "S");
    ms__spectral_destroy(s);
  }
}

/* Forces level: the particles' Gaussians are spread with Delta only, yet
 * each rotation rate is the Xi-averaged half vorticity (rotation from other
 * particles' forces) plus its own torque/(8 pi eta a^3); torques do not
 * move anything else. */
static void test_forces_level(void **state) {
  (void)state;
  const double rad[2] = {1.0, 1.0}, L = 8.0, tol = 1e-6;
  ms_fluid_params p = sp_params(MS_FCM_FORCES, L, L, L, tol);
  ms__spectral *s = sp_make(&p, 2, rad);
  double Y[6] = {1.0, 1.5, 2.0, 3.2, 2.1, 1.1}, F[6] = {0.5, -1.0, 0.25, 0, 0, 0};
  double T[6] = {0, 0, 0, 0.3, 0.6, -0.9}, V[6], O[6], Vr[6], Or[6];
  assert_status(ms__spectral_solve(s, Y, F, T, V, O, NULL, NULL), MS_OK);
  lattice_apply_checked(2, rad, p.box, 1, Y, F, NULL, NULL, Vr, Or, NULL);
  bounds b = tol_bounds(2, rad, 1, F, T, NULL, tol);
  /* the rotation of particle 1 from particle 0's force is measurable */
  assert_true(fmax(fabs(Or[3]), fmax(fabs(Or[4]), fabs(Or[5]))) > 100 * b.o);
  for (int k = 0; k < 3; k++) Or[3 + k] += T[3 + k] / (8 * M_PI);
  check_vec(V, Vr, 6, b.v, "V");
  check_vec(O, Or, 6, b.o, "Omega");
  ms__spectral_destroy(s);
}

/* The grid chosen: 7-smooth sizes, resolution and support at least what
 * the rule asks, timers that count. */
static int smooth7(int n) {
  const int p[4] = {2, 3, 5, 7};
  for (int i = 0; i < 4; i++)
    while (n % p[i] == 0) n /= p[i];
  return n == 1;
}

static void test_grid_choice(void **state) {
  (void)state;
  const double rad[2] = {0.7, 2.0}, tol = 1e-5;
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, 11.3, 17.0, 13.7, tol);
  ms__spectral *s = sp_make(&p, 2, rad);
  int g[3], sup;
  double sdx, rho, hw;
  ms__spectral_grid(s, g, &sup, &sdx);
  ms__spectral_rule(MS_FCM_TORQUES, tol, &rho, &hw);
  for (int d = 0; d < 3; d++) {
    assert_true(smooth7(g[d]));
    assert_true(ms__sigma_xi(0.7) / (p.box[d] / g[d]) >= rho * (1 - 1e-12));
    /* and not wastefully fine: one step down the smooth numbers would fail */
    assert_true(ms__sigma_xi(0.7) / (p.box[d] / (g[d] - 1)) < rho * 1.25);
  }
  assert_true(sdx >= rho * (1 - 1e-12));
  double dxmax = fmax(p.box[0] / g[0], fmax(p.box[1] / g[1], p.box[2] / g[2]));
  assert_true(sup * dxmax / 2 >= hw * ms__sigma_delta(0.7) * (1 - 1e-12));
  /* the forces level needs a coarser grid for the same tolerance */
  double rhof;
  ms__spectral_rule(MS_FCM_FORCES, tol, &rhof, NULL);
  assert_true(rhof < rho);
  /* the rule tightens monotonically */
  double r2, h2;
  ms__spectral_rule(MS_FCM_TORQUES, tol / 100, &r2, &h2);
  assert_true(r2 > rho && h2 > hw);
  double t0[3], t1[3];
  ms__spectral_timings(s, &t0[0], &t0[1], &t0[2]);
  double Y[6] = {1, 2, 3, 6, 7, 8}, F[6] = {1, 0, 0, 0, 1, 0}, V[6], O[6];
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, NULL, NULL), MS_OK);
  ms__spectral_timings(s, &t1[0], &t1[1], &t1[2]);
  for (int k = 0; k < 3; k++) assert_true(t1[k] > t0[k] && t0[k] >= 0);
  ms__spectral_destroy(s);
}

/* Refusals, each with the status the contract names, a message with the
 * numbers, no handle, and outputs left alone on a failed solve. */
static void test_refusals(void **state) {
  (void)state;
  char msg[MS_MSG_LEN];
  double rad[2] = {1.0, 3.0};
  ms__spectral *s = (ms__spectral *)&msg; /* must be reset to NULL */
  /* box shorter than the support of the largest particle */
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, 30, 30, 9.5, 1e-4);
  assert_status(ms__spectral_create(&p, 2, rad, &s, msg), MS_ERR_BOX);
  assert_null(s);
  assert_non_null(strstr(msg, "box side z = 9.5"));
  assert_non_null(strstr(msg, "radius 3"));
  /* the same box is fine at a looser tolerance (support shrinks) */
  p.grid_tol = 0.1;
  assert_status(ms__spectral_create(&p, 2, rad, &s, msg), MS_OK);
  ms__spectral_destroy(s);
  /* user grid too coarse for the tolerance: dx = 10/24 gives
   * sigma_Xi/dx = 1.09, enough for 1e-2 (0.91) but not for 1e-6 (1.35) */
  double rad1[2] = {1.0, 1.5};
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-6);
  p.grid[0] = p.grid[1] = p.grid[2] = 24;
  assert_status(ms__spectral_create(&p, 2, rad1, &s, msg), MS_ERR_GRID);
  assert_null(s);
  assert_non_null(strstr(msg, "24 x 24 x 24"));
  assert_non_null(strstr(msg, "grid_tol 1e-06"));
  p.grid_tol = 1e-2;
  assert_status(ms__spectral_create(&p, 2, rad1, &s, msg), MS_OK);
  ms__spectral_destroy(s);
  /* user support too small */
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-6);
  p.support = 6;
  assert_status(ms__spectral_create(&p, 2, rad1, &s, msg), MS_ERR_GRID);
  assert_non_null(strstr(msg, "support 6"));
  p.support = 19; /* more than the 18 needed: accepted as given */
  assert_status(ms__spectral_create(&p, 2, rad1, &s, msg), MS_OK);
  int sup;
  ms__spectral_grid(s, NULL, &sup, NULL);
  assert_int_equal(sup, 19);
  ms__spectral_destroy(s);
  /* grid partly set, negative support, bad tolerance, bad radii, bad box:
   * the fluid refuses them before the backend is made (the backend takes
   * parameters as ms_fluid_params_check accepts them) */
  ms_fluid *fl = (ms_fluid *)&msg;
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-4);
  p.grid[1] = 32;
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  assert_null(fl);
  assert_non_null(strstr(msg, "grid"));
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-4);
  p.support = -1;
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-13);
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  p = sp_params(MS_FCM_TORQUES, 10, -1, 10, 1e-4);
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  p = sp_params(MS_FCM_TORQUES, 10, NAN, 10, 1e-4);
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_NONFINITE);
  p = sp_params(MS_FCM_TORQUES, 10, 10, 10, 1e-4);
  double badr[2] = {1.0, 0.0};
  assert_status(ms_fluid_create_ex(&p, 2, badr, &fl, msg, sizeof msg), MS_ERR_INVALID);
  badr[1] = INFINITY;
  assert_status(ms_fluid_create_ex(&p, 2, badr, &fl, msg, sizeof msg), MS_ERR_NONFINITE);
  assert_status(ms_fluid_create_ex(&p, 0, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  assert_null(fl);
  assert_status(ms__spectral_create(NULL, 2, rad, &s, msg), MS_ERR_NULL);
  assert_status(ms__spectral_create(&p, 2, NULL, &s, msg), MS_ERR_NULL);
  assert_status(ms__spectral_create(&p, 2, rad, NULL, msg), MS_ERR_NULL);
  p.grid[0] = p.grid[1] = p.grid[2] = 2000000000; /* 8e27 points: refused, no overflow */
  assert_status(ms__spectral_create(&p, 2, rad1, &s, msg), MS_ERR_NOMEM);
  assert_null(s);
  p.grid[0] = p.grid[1] = p.grid[2] = 0;
  ms__spectral_opts o;
  ms__spectral_opts_default(&o);
  o.fftw_flags = 12345;
  assert_status(ms__spectral_create_ex(&p, 2, rad, &o, &s, msg), MS_ERR_INVALID);
  p.level = (ms_fcm_level)7;
  assert_status(ms_fluid_create_ex(&p, 2, rad, &fl, msg, sizeof msg), MS_ERR_INVALID);
  ms__spectral_destroy(NULL);

  /* solve: NULLs, non-finite input, non-convergence; outputs untouched */
  p = sp_params(MS_FCM_FULL, 10, 10, 10, 1e-3);
  p.stresslet_iter_max = 1;
  p.stresslet_tol = 1e-14;
  s = sp_make(&p, 2, rad1);
  double Y[6] = {1, 2, 3, 5, 5, 6}, F[6] = {1, 0, 0, 0, 0, -1}, V[6], O[6], S[18];
  for (int k = 0; k < 6; k++) V[k] = O[k] = 42;
  for (int k = 0; k < 18; k++) S[k] = 0;
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, S, msg), MS_ERR_NOCONV);
  assert_non_null(strstr(msg, "1 iterations"));
  for (int k = 0; k < 6; k++) assert_true(V[k] == 42 && O[k] == 42);
  for (int k = 0; k < 18; k++) assert_true(S[k] == 0);
  Y[4] = NAN;
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, S, msg), MS_ERR_NONFINITE);
  Y[4] = 5;
  F[2] = INFINITY;
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, S, msg), MS_ERR_NONFINITE);
  F[2] = 0;
  S[3] = NAN;
  assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, S, msg), MS_ERR_NONFINITE);
  S[3] = 0;
  for (int k = 0; k < 6; k++) assert_true(V[k] == 42 && O[k] == 42);
  assert_status(ms__spectral_solve(s, NULL, F, NULL, V, O, S, msg), MS_ERR_NULL);
  assert_status(ms__spectral_solve(s, Y, NULL, NULL, V, O, S, msg), MS_ERR_NULL);
  assert_status(ms__spectral_solve(s, Y, F, NULL, NULL, O, S, msg), MS_ERR_NULL);
  assert_status(ms__spectral_solve(NULL, Y, F, NULL, V, O, S, msg), MS_ERR_NULL);
  /* results too large to represent are reported, not returned */
  double Fh[6] = {1e308, 1e308, 0, 0, 0, 0};
  p.stresslet_iter_max = 50;
  ms__spectral_destroy(s);
  p.level = MS_FCM_TORQUES;
  s = sp_make(&p, 2, rad1);
  assert_status(ms__spectral_solve(s, Y, Fh, NULL, V, O, NULL, msg), MS_ERR_NONFINITE);
  for (int k = 0; k < 6; k++) assert_true(V[k] == 42 && O[k] == 42);
  /* zero forcing at the full level: S = 0 exactly, no iterations */
  ms__spectral_destroy(s);
  p.level = MS_FCM_FULL;
  s = sp_make(&p, 2, rad1);
  double Z[6] = {0}, Sz[18];
  for (int k = 0; k < 18; k++) Sz[k] = 1e-3 * (k % 5); /* a warm start, ignored */
  assert_status(ms__spectral_solve(s, Y, Z, Z, V, O, Sz, msg), MS_OK);
  for (int k = 0; k < 18; k++) assert_true(Sz[k] == 0);
  for (int k = 0; k < 6; k++) assert_true(V[k] == 0 && O[k] == 0);
  ms__spectral_destroy(s);
}

/* Through the public handle (lib/fluid.c): the periodic backend reports the
 * grid it chose, gives the backend's own results (the same computation, so
 * equal to round-off), keeps the stresslets, refuses velocity_at, and passes
 * the box and grid refusals on. The full-level effective mobility
 * M_UU - M_US M_SS^-1 M_SU is symmetric to the CG tolerance (the stresslet
 * solve is exact for an exactly symmetric discrete operator up to its
 * residual 1e-10, amplified by the condition of M_SS, ~10) and positive
 * semi-definite. */
static void test_public_api(void **state) {
  (void)state;
  const double rad[2] = {1.0, 1.3};
  ms_fluid_params p;
  assert_status(ms_fluid_params_default(&p), MS_OK);
  p.backend = MS_FLUID_PERIODIC;
  p.box[0] = 9.0;
  p.box[1] = 9.5;
  p.box[2] = 10.0;
  p.grid_tol = 1e-5;
  p.level = MS_FCM_FULL;
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, 2, rad, &f), MS_OK);
  ms__spectral *s = sp_make(&p, 2, rad);
  ms_fluid_params q;
  assert_status(ms_fluid_get_params(f, &q), MS_OK);
  int g[3], sup;
  ms__spectral_grid(s, g, &sup, NULL);
  for (int d = 0; d < 3; d++) assert_int_equal(q.grid[d], g[d]);
  assert_int_equal(q.support, sup);
  double Y[6] = {1.5, 2.0, 3.0, 4.2, 3.1, 1.7}, F[6] = {0.2, -0.4, 0.9, 0.5, 0.1, -0.3};
  double T[6] = {0.3, 0.8, -0.2, -0.6, 0.4, 0.7};
  double V[6], O[6], Vs[6], Os[6], S[18], Ss[18] = {0};
  assert_status(ms_fluid_solve(f, Y, F, T, V, O), MS_OK);
  assert_status(ms__spectral_solve(s, Y, F, T, Vs, Os, Ss, NULL), MS_OK);
  assert_status(ms_fluid_stresslets(f, S, 18), MS_OK);
  bounds b = tol_bounds(2, rad, 1, F, T, NULL, 1e-13);
  check_vec(V, Vs, 6, b.v, "V public");
  check_vec(O, Os, 6, b.o, "Omega public");
  check_vec(S, Ss, 18, b.s, "S public");
  double u[3];
  assert_status(ms_fluid_velocity_at(f, 1, Y, u), MS_ERR_STATE);

  enum { NM = 12 };
  double M[NM * NM];
  assert_status(ms__fluid_mobility_matrix(f, Y, M), MS_OK);
  double mx = 0;
  for (int k = 0; k < NM * NM; k++) mx = fmax(mx, fabs(M[k]));
  for (int r = 0; r < NM; r++)
    for (int c = 0; c < r; c++) assert_close(M[r * NM + c], M[c * NM + r], 0, 1e-9 * mx);
  double w[NM], work[10 * NM];
  int nn = NM, lw = 10 * NM, info = 0;
  dsyev_("N", "U", &nn, M, &nn, w, work, &lw, &info);
  assert_int_equal(info, 0);
  assert_true(w[0] > -1e-9 * mx);
  ms_fluid_destroy(f);
  ms__spectral_destroy(s);

  /* refusals pass through */
  p.box[2] = 4.0;
  f = (ms_fluid *)&p;
  assert_status(ms_fluid_create(&p, 2, rad, &f), MS_ERR_BOX);
  assert_null(f);
  p.box[2] = 10.0;
  p.grid[0] = p.grid[1] = p.grid[2] = 12;
  assert_status(ms_fluid_create(&p, 2, rad, &f), MS_ERR_GRID);
  assert_null(f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_self_translation_hasimoto),
      cmocka_unit_test(test_self_rotation_exact),
      cmocka_unit_test(test_against_lattice_sums),
      cmocka_unit_test(test_approach_unbounded),
      cmocka_unit_test(test_shift_invariance),
      cmocka_unit_test(test_error_falls_with_tol),
      cmocka_unit_test(test_zero_mode),
      cmocka_unit_test(test_full_level_strain_vanishes),
      cmocka_unit_test(test_rectangular_box),
      cmocka_unit_test(test_grand_mobility_gram),
      cmocka_unit_test(test_fourier_derivatives),
      cmocka_unit_test(test_forces_level),
      cmocka_unit_test(test_grid_choice),
      cmocka_unit_test(test_refusals),
      cmocka_unit_test(test_public_api),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
