/* Periodic spectral FCM backend, slow suite: larger boxes, tighter
 * tolerances, more particles. The references (lattice sums, exact one-particle
 * results, bounds) are those of the default suite (spectral_checks.h). */
#include "ms_test.h"
#include "spectral_checks.h"

/* Exact one-particle results in large cubic boxes at grid_tol 1e-10: the
 * grid error is then the only error (the image-overlap remainder
 * exp(-L^2/(4 sigma_D^2)) is below 1e-100, and HASIMOTO_C carries 13
 * digits: 1e-13 a/L). */
static void test_slow_self_large_boxes(void **state) {
  (void)state;
  const double a = 1.0, tol = 1e-10;
  const double Ls[2] = {20.0, 40.0};
  for (int t = 0; t < 2; t++) {
    double L = Ls[t];
    ms_fluid_params p = sp_params(MS_FCM_TORQUES, L, L, L, tol);
    ms__spectral *s = sp_make(&p, 1, &a);
    double Y[3] = {3.3, -7.1, 12.9}, F[3] = {-0.6, 0.35, 1.05}, T[3] = {0.45, -1.2, 0.3};
    double V[3], O[3];
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, NULL, NULL), MS_OK);
    double x = a / L, mu = (1 - HASIMOTO_C * x + 4 * x * x * x) / (6 * M_PI * a);
    double mr = (1 - 4 * M_PI * a * a * a / (3 * L * L * L)) / (8 * M_PI * a * a * a);
    bounds b = tol_bounds(1, &a, 1, F, T, NULL, tol + 1e-13);
    double wv[3] = {mu * F[0], mu * F[1], mu * F[2]}, wo[3] = {mr * T[0], mr * T[1], mr * T[2]};
    check_vec(V, wv, 3, b.v, "V");
    check_vec(O, wo, 3, b.o, "Omega");
    ms__spectral_destroy(s);
  }
}

/* The rule's promise entry by entry: every entry of the grand mobility of
 * random pairs and triples (radius ratios up to 2.6, some overlapping) is
 * within grid_tol of the lattice sum, relative to its block's self term at
 * the smaller radius of the pair. And the rule is not wastefully cautious:
 * the worst entry over the configurations reaches at least tol/1000. */
static void test_slow_rule_entrywise(void **state) {
  (void)state;
  const double tols[4] = {1e-3, 1e-6, 1e-9, 1e-12};
  for (int t = 0; t < 4; t++) {
    double tol = tols[t], worst = 0;
    for (int c = 0; c < 4; c++) {
      size_t n = c % 2 ? 3 : 2;
      double rad[3] = {1.0, c == 2 ? 2.6 : c == 3 ? 1.7 : 1.0, 0.8};
      double L = fmax(9.0, 2.1 * 7.4 * ms__sigma_delta(rad[1]));
      double box[3] = {L, 1.05 * L, 0.95 * L}, Y[9];
      ms_rng rng = {0x1234567ULL + (uint64_t)c * 7919};
      random_config(&rng, n, box, Y, NULL, NULL);
      if (c == 1) Y[3] = Y[0] + 0.9; /* overlapping pair */
      ms_fluid_params p = sp_params(MS_FCM_TORQUES, box[0], box[1], box[2], tol);
      ms__spectral *s = sp_make(&p, n, rad);
      for (size_t j = 0; j < n; j++)
        for (int col = 0; col < 11; col++) {
          double F[9] = {0}, T[9] = {0}, S[27] = {0}, V[9], O[9], E[27], Vr[9], Or[9], Er[27];
          if (col < 3)
            F[3 * j + col] = 1;
          else if (col < 6)
            T[3 * j + col - 3] = 1;
          else
            sbasis(col - 6, S + 9 * j);
          assert_status(ms__spectral_apply(s, Y, F, T, S, V, O, E, NULL), MS_OK);
          lattice_apply_checked(n, rad, box, 1, Y, F, T, S, Vr, Or, Er);
          for (size_t i = 0; i < n; i++) {
            double a = fmin(rad[i], rad[j]);
            double st = 1 / (6 * M_PI * a), sc = 1 / (8 * M_PI * a * a), sr = sc / a,
                   ss = 3 / (20 * M_PI * a * a * a);
            double sv = col < 3 ? st : sc, so = col < 3 ? sc : sr, se = col < 3 ? sc : col < 6 ? sr : ss;
            for (int q = 0; q < 3; q++) {
              assert_close(V[3 * i + q], Vr[3 * i + q], 0, tol * sv);
              assert_close(O[3 * i + q], Or[3 * i + q], 0, tol * so);
              worst = fmax(worst, fmax(fabs(V[3 * i + q] - Vr[3 * i + q]) / sv,
                                       fabs(O[3 * i + q] - Or[3 * i + q]) / so));
            }
            for (int q = 0; q < 9; q++) {
              assert_close(E[9 * i + q], Er[9 * i + q], 0, tol * se);
              worst = fmax(worst, fabs(E[9 * i + q] - Er[9 * i + q]) / se);
            }
          }
        }
      ms__spectral_destroy(s);
    }
    if (!(worst >= tol / 1000)) print_error("tol %g: worst entry error %g\n", tol, worst);
    assert_true(worst >= tol / 1000);
  }
}

/* Twelve particles of three radii at every level against the lattice sums
 * (the full level by a dense 60 x 60 solve of the lattice stresslet system),
 * at grid_tol 1e-8; the factor 3 at the full level as in the default suite. */
static void test_slow_many_particles(void **state) {
  (void)state;
  enum { N = 12 };
  const double box[3] = {13.0, 14.0, 12.5}, tol = 1e-8;
  double rad[N], Y[3 * N], F[3 * N], T[3 * N];
  ms_rng rng = {0xfeedULL};
  for (int i = 0; i < N; i++) rad[i] = i % 3 == 0 ? 1.0 : i % 3 == 1 ? 0.8 : 1.3;
  random_config(&rng, N, box, Y, F, T);
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid_params p = sp_params((ms_fcm_level)lev, box[0], box[1], box[2], tol);
    p.stresslet_tol = 1e-12;
    ms__spectral *s = sp_make(&p, N, rad);
    double V[3 * N], O[3 * N], S[9 * N], Vr[3 * N], Or[3 * N], Sr[9 * N];
    memset(S, 0, sizeof S);
    assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
    memset(Sr, 0, sizeof Sr);
    if (lev == MS_FCM_FULL) {
      lattice_full(N, rad, box, 1, Y, F, T, Vr, Or, Sr);
    } else {
      lattice_apply_checked(N, rad, box, 1, Y, F, lev == MS_FCM_TORQUES ? T : NULL, NULL, Vr, Or, NULL);
      if (lev == MS_FCM_FORCES)
        for (int i = 0; i < N; i++)
          for (int k = 0; k < 3; k++) Or[3 * i + k] += T[3 * i + k] / (8 * M_PI * pow(rad[i], 3));
    }
    bounds b = tol_bounds(N, rad, 1, F, T, NULL, tol);
    double amp = lev == MS_FCM_FULL ? 3 : 1;
    check_vec(V, Vr, 3 * N, amp * b.v, "V");
    check_vec(O, Or, 3 * N, amp * b.o, "Omega");
    check_vec(S, Sr, 9 * N, amp * b.s, "S");
    ms__spectral_destroy(s);
  }
}

/* The approach to the unbounded pair mobility over three doublings of the
 * box: the remainder after the Hasimoto shift falls by at least 6 per
 * doubling (8 for the leading r^2/L^3 term; the next, r^4/L^5, makes the
 * first ratio slightly smaller than 1/8, and grid error is 1e-8 of the self
 * scale, 1e-3 of the smallest remainder). */
static void test_slow_approach_unbounded(void **state) {
  (void)state;
  const double rad[2] = {1, 1}, tol = 1e-8;
  const double r[3] = {-1.9, 2.2, 0.8};
  double rem[3];
  for (int t = 0; t < 3; t++) {
    double L = 16.0 * (1 << t);
    ms_fluid_params p = sp_params(MS_FCM_FORCES, L, L, L, tol);
    ms__spectral *s = sp_make(&p, 2, rad);
    double Y[6] = {0.3, 0.4, 0.5, 0.3 + r[0], 0.4 + r[1], 0.5 + r[2]}, M12[9], Mu[9];
    for (int c = 0; c < 3; c++) {
      double F[6] = {0, 0, 0, 0, 0, 0}, V[6], O[6];
      F[3 + c] = 1;
      assert_status(ms__spectral_solve(s, Y, F, NULL, V, O, NULL, NULL), MS_OK);
      for (int q = 0; q < 3; q++) M12[3 * q + c] = V[q];
    }
    double sd = ms__sigma_delta(1);
    unbounded_tt(r, 2 * sd * sd, 1, Mu);
    double worst = 0;
    for (int k = 0; k < 9; k++)
      worst = fmax(worst, fabs(M12[k] - (Mu[k] + (k % 4 == 0 ? -HASIMOTO_C / (6 * M_PI * L) : 0))));
    rem[t] = worst;
    ms__spectral_destroy(s);
  }
  for (int t = 0; t < 2; t++) {
    if (!(rem[t + 1] < rem[t] / 6)) print_error("remainders %g %g\n", rem[t], rem[t + 1]);
    assert_true(rem[t + 1] < rem[t] / 6);
  }
}

/* A suspension: 100 particles of radius 1 at volume fraction 0.1 (overlaps
 * allowed), forces and torques levels against the lattice sums at 1e-6,
 * and at the full level condition (16) to the CG tolerance. */
static void test_slow_suspension(void **state) {
  (void)state;
  enum { N = 100 };
  double L = cbrt(N * 4 * M_PI / 3 / 0.1), box[3] = {L, L, L}, tol = 1e-6;
  double rad[N], Y[3 * N], F[3 * N], T[3 * N], V[3 * N], O[3 * N], Vr[3 * N], Or[3 * N];
  double S[9 * N], E[9 * N], E0[9 * N];
  for (int i = 0; i < N; i++) rad[i] = 1;
  ms_rng rng = {0xabcdefULL};
  random_config(&rng, N, box, Y, F, T);
  ms_fluid_params p = sp_params(MS_FCM_TORQUES, L, L, L, tol);
  ms__spectral *s = sp_make(&p, N, rad);
  assert_status(ms__spectral_solve(s, Y, F, T, V, O, NULL, NULL), MS_OK);
  lattice_apply_checked(N, rad, box, 1, Y, F, T, NULL, Vr, Or, NULL);
  bounds b = tol_bounds(N, rad, 1, F, T, NULL, tol);
  check_vec(V, Vr, 3 * N, b.v, "V");
  check_vec(O, Or, 3 * N, b.o, "Omega");
  ms__spectral_destroy(s);
  p.level = MS_FCM_FULL;
  p.stresslet_tol = 1e-9;
  s = sp_make(&p, N, rad);
  memset(S, 0, sizeof S);
  assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
  assert_status(ms__spectral_apply(s, Y, F, T, NULL, Vr, Or, E0, NULL), MS_OK);
  assert_status(ms__spectral_apply(s, Y, F, T, S, Vr, Or, E, NULL), MS_OK);
  assert_true(dev_norm(E, N) <= 1.5 * p.stresslet_tol * dev_norm(E0, N));
  ms__spectral_destroy(s);
}

/* The FOURIER derivative option at a tight tolerance, full level. */
static void test_slow_fourier_tight(void **state) {
  (void)state;
  const double rad[3] = {1.0, 1.25, 0.9}, box[3] = {10.5, 11.0, 10.0}, tol = 1e-9;
  double Y[9] = {1.5, 2.5, 3.5, 4.0, 3.1, 1.9, 7.2, 8.8, 6.1};
  double F[9] = {0.4, -0.8, 1.0, 0.6, 0.3, -0.2, -0.5, 0.1, 0.35};
  double T[9] = {-0.5, 0.7, 0.9, 1.2, -0.4, 0.3, 0.2, 0.6, -0.8};
  ms__spectral_opts o;
  ms__spectral_opts_default(&o);
  o.deriv = MS__SPECTRAL_FOURIER;
  ms_fluid_params p = sp_params(MS_FCM_FULL, box[0], box[1], box[2], tol);
  p.stresslet_tol = 1e-12;
  ms__spectral *s = NULL;
  assert_status(ms__spectral_create_ex(&p, 3, rad, &o, &s, NULL), MS_OK);
  double V[9], O[9], S[27] = {0}, Vr[9], Or[9], Sr[27];
  assert_status(ms__spectral_solve(s, Y, F, T, V, O, S, NULL), MS_OK);
  lattice_full(3, rad, box, 1, Y, F, T, Vr, Or, Sr);
  bounds b = tol_bounds(3, rad, 1, F, T, NULL, tol);
  check_vec(V, Vr, 9, 3 * b.v, "V");
  check_vec(O, Or, 9, 3 * b.o, "Omega");
  check_vec(S, Sr, 27, 3 * b.s, "S");
  ms__spectral_destroy(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_slow_self_large_boxes),
      cmocka_unit_test(test_slow_rule_entrywise),
      cmocka_unit_test(test_slow_many_particles),
      cmocka_unit_test(test_slow_approach_unbounded),
      cmocka_unit_test(test_slow_suspension),
      cmocka_unit_test(test_slow_fourier_tight),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
