/* The three FCM fidelity levels (FORCES, TORQUES, FULL) against each other
 * and against analytic results: a sphere in a uniform strain, the stresslet
 * correction to two approaching spheres, the far-field orders at which the
 * levels agree, and the exact rotlet difference between FORCES and TORQUES. */
#include "ms_test.h"

#include "fcm_kernels.h"
#include "fluid_internal.h"

#include <magswim/fluid.h>

#include <string.h>

#define NC MS__FCM_NC

static ms_fluid *make(ms_fcm_level level, size_t n, const double *radii, double eta) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.level = level;
  p.viscosity = eta;
  p.stresslet_tol = 1e-13;
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, n, radii, &f), MS_OK);
  return f;
}

static double max_abs(const double *v, size_t m) {
  double b = 0.0;
  for (size_t k = 0; k < m; k++)
    if (fabs(v[k]) > b) b = fabs(v[k]);
  return b;
}

static const double Einf[9] = {0.31, -0.42, 0.15, -0.42, -0.57, 0.22, 0.15, 0.22, 0.26};

/* A rigid sphere held in the uniform strain Einf (no force, no torque):
 * (16) gives S = (20/3) pi eta a^3 Einf (docs/model.md#closed-forms's sign), V = Einf Y and
 * Omega = 0; a 5 x 5 diagonal solve, so round-off: 1e-13. Below FULL the
 * stresslet is zero and the sphere is only advected. The disturbance far
 * away is the rigid sphere's -(5/2) a^3 x (x.Einf.x) / r^5 up to the
 * envelope's s^2/r^2 correction (r = 300 a: 1e-5). */
static void test_sphere_in_strain(void **state) {
  (void)state;
  const double a = 2.385, eta = 1.3, Y[3] = {1.0, -2.0, 0.5}, zero[3] = {0, 0, 0};
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid *f = make((ms_fcm_level)lev, 1, &a, eta);
    double V[3], O[3], S[9];
    assert_status(ms__fluid_solve_strain(f, Y, zero, zero, Einf, V, O), MS_OK);
    assert_status(ms_fluid_stresslets(f, S, 9), MS_OK);
    double c = lev == MS_FCM_FULL ? 20.0 / 3.0 * M_PI * eta * a * a * a : 0.0;
    for (int k = 0; k < 9; k++) assert_close(S[k], c * Einf[k], 1e-13, 1e-15);
    for (int k = 0; k < 3; k++) {
      double ey = Einf[3 * k] * Y[0] + Einf[3 * k + 1] * Y[1] + Einf[3 * k + 2] * Y[2];
      assert_close(V[k], ey, 1e-13, 1e-15);
      assert_close(O[k], 0.0, 0, 1e-15);
    }
    if (lev == MS_FCM_FULL) {
      const double dir[3] = {0.48, -0.6, 0.64}, r = 300 * a;
      double x[3], u[3], xEx = 0.0;
      for (int k = 0; k < 3; k++) x[k] = Y[k] + r * dir[k];
      for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) xEx += dir[i] * Einf[3 * i + j] * dir[j];
      assert_status(ms_fluid_velocity_at(f, 1, x, u), MS_OK);
      for (int k = 0; k < 3; k++) {
        double ex = Einf[3 * k] * x[0] + Einf[3 * k + 1] * x[1] + Einf[3 * k + 2] * x[2];
        double want = -2.5 * a * a * a * dir[k] * xEx / (r * r);
        assert_close(u[k] - ex, want, 1e-5, 1e-6 * fabs(ex) + 1e-3 * a * a * a / (r * r));
      }
    }
    ms_fluid_destroy(f);
  }
}

/* The same without the internal entry point: the strain is made by a
 * distant pair of opposite point forces (+-F at Y +- d/2, R0 = 40 from the
 * sphere). The sphere's stresslet is (20/3) pi eta a^3 times the pair's
 * strain at its centre (point Stokeslets, evaluated exactly here), up to
 * the envelope and Faxen corrections O(s^2 / R0^2) ~ 1e-3 and the pair's
 * own stresslets' feedback O((a_p / R0)^3): tolerance 5e-3 of |S|. */
static void test_sphere_in_pair_flow(void **state) {
  (void)state;
  const double a = 1.7, eta = 0.9, radii[3] = {1.7, 0.2, 0.2};
  const double d = 3.0, R0 = 40.0, F0 = 1.9;
  double pos[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, F[9] = {0}, V[9], O[9], S[27];
  const double c[3] = {R0 * 0.6, R0 * 0.8, 0.0}, e[3] = {0.0, 0.6, 0.8};
  for (int k = 0; k < 3; k++) {
    pos[3 + k] = c[k] + 0.5 * d * e[k];
    pos[6 + k] = c[k] - 0.5 * d * e[k];
    F[3 + k] = F0 * e[k];
    F[6 + k] = -F0 * e[k];
  }
  ms_fluid *f = make(MS_FCM_FULL, 3, radii, eta);
  assert_status(ms_fluid_solve(f, pos, F, NULL, V, O), MS_OK);
  assert_status(ms_fluid_stresslets(f, S, 27), MS_OK);
  /* strain of a point Stokeslet f at x: (f.x)(I/r^3 - 3 x x / r^5)/(8 pi eta) */
  double E[9] = {0};
  for (int s = 1; s <= 2; s++) {
    double x[3], fr = 0.0;
    for (int k = 0; k < 3; k++) x[k] = pos[k] - pos[3 * s + k];
    double r = ms__norm3(x);
    for (int k = 0; k < 3; k++) fr += F[3 * s + k] * x[k];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++)
        E[3 * i + j] += fr * ((i == j) / (r * r * r) - 3 * x[i] * x[j] / (r * r * r * r * r)) /
                        (8 * M_PI * eta);
  }
  double cs = 20.0 / 3.0 * M_PI * eta * a * a * a, sc = cs * max_abs(E, 9);
  for (int k = 0; k < 9; k++) assert_close(S[k], cs * E[k], 0, 5e-3 * sc);
  ms_fluid_destroy(f);
}

/* Relative approach mobility of two equal spheres pushed together along
 * their line of centres, m = (V1 - V2).e / F for forces +F e and -F e.
 * Derivation (docs/fcm.md): each sphere sits in its partner's Stokeslet
 * strain F (I - 3ee)/(8 pi eta r^2), takes S = (20/3) pi eta a^3 of it, and
 * the partner's stresslet flow -3 x (x.S.x)/(8 pi eta r^5) pushes each
 * sphere back by 5 a^3 F/(8 pi eta r^4): m_FULL - m_TORQUES =
 * -5 a^3 / (4 pi eta r^4) + O(a^5/r^6, a^6/r^7), Batchelor's -15/4 rho^-4 term
 * of A11. Checks: the sign at every r including near contact, and the
 * relative defect D(r) against the leading term falling like r^-2 or faster
 * (|D(2r)| <= 0.3 |D(r)|, expected 1/4 to 1/8) from |D(16 a)| <= 10 (a/r)^2. */
static void test_approach_stresslet(void **state) {
  (void)state;
  const double a = 1.3, eta = 1.1, F0 = 2.0;
  const double radii[2] = {a, a}, e[3] = {0.6, 0.0, -0.8};
  const double rs[] = {2.2 * a, 8 * a, 16 * a, 32 * a, 64 * a};
  double Dprev = 0.0;
  for (size_t t = 0; t < sizeof rs / sizeof rs[0]; t++) {
    double r = rs[t], pos[6] = {0.4, -1.0, 2.0, 0, 0, 0}, F[6], m[2];
    for (int k = 0; k < 3; k++) {
      pos[3 + k] = pos[k] + r * e[k];
      F[k] = F0 * e[k];
      F[3 + k] = -F0 * e[k];
    }
    for (int L = 0; L < 2; L++) {
      ms_fluid *f = make(L ? MS_FCM_FULL : MS_FCM_TORQUES, 2, radii, eta);
      double V[6], O[6];
      assert_status(ms_fluid_solve(f, pos, F, NULL, V, O), MS_OK);
      m[L] = ((V[0] - V[3]) * e[0] + (V[1] - V[4]) * e[1] + (V[2] - V[5]) * e[2]) / F0;
      ms_fluid_destroy(f);
    }
    double delta = m[1] - m[0], lead = -5 * a * a * a / (4 * M_PI * eta * r * r * r * r);
    assert_true(delta < 0.0);
    if (r < 8 * a) continue;
    double D = delta / lead - 1.0;
    if (r == 16 * a) assert_true(fabs(D) <= 10 * (a / r) * (a / r));
    if (r > 16 * a) assert_true(fabs(D) <= 0.3 * fabs(Dprev));
    Dprev = D;
  }
}

/* At large separation r the levels agree to the orders derived in
 * docs/fcm.md, for a force-driven pair in a generic direction:
 * V_FULL - V_TORQUES = O(a^3 F / (eta r^4)); for the rotation the r^-5
 * term vanishes (a Stokeslet's strain at the partner has rh as an
 * eigenvector, so the stresslet's rotation 3 rh x S rh / (8 pi eta r^3) is
 * zero) and Omega_FULL - Omega_TORQUES = O(a^3 s^2 F / (eta r^7)) from the
 * envelopes' degenerate quadrupoles. So r^4 |dV| and r^7 |dOmega| tend to
 * constants, with O(a^2/r^2) corrections: at r = 40 -> 80 the scaled values
 * agree to 10%. FORCES equals TORQUES exactly without torques. */
static void test_far_field_orders(void **state) {
  (void)state;
  const double radii[2] = {1.0, 6.0}, eta = 1.0;
  const double e[3] = {0.36, 0.48, 0.8}, F[6] = {0.3, -1.2, 0.5, -0.7, 0.2, 1.1};
  double sv[3], so[3];
  const double rs[3] = {20, 40, 80};
  for (int t = 0; t < 3; t++) {
    double pos[6] = {0, 0, 0, rs[t] * e[0], rs[t] * e[1], rs[t] * e[2]};
    double V[3][6], O[3][6];
    for (int L = 0; L < 3; L++) {
      ms_fluid *f = make((ms_fcm_level)(L + 1), 2, radii, eta);
      assert_status(ms_fluid_solve(f, pos, F, NULL, V[L], O[L]), MS_OK);
      ms_fluid_destroy(f);
    }
    double dv = 0.0, dO = 0.0;
    for (int k = 0; k < 6; k++) {
      /* no torques: FORCES and TORQUES are the same sums (round-off) */
      assert_close(V[0][k], V[1][k], 0, 1e-15);
      assert_close(O[0][k], O[1][k], 0, 1e-15);
      dv += (V[2][k] - V[1][k]) * (V[2][k] - V[1][k]);
      dO += (O[2][k] - O[1][k]) * (O[2][k] - O[1][k]);
    }
    sv[t] = sqrt(dv) * pow(rs[t], 4);
    so[t] = sqrt(dO) * pow(rs[t], 7);
    assert_true(sv[t] > 0 && so[t] > 0);
  }
  assert_close(sv[2], sv[1], 0.1, 0);
  assert_close(so[2], so[1], 0.1, 0);
  /* and the convergence is from r = 20 on: the defect shrinks */
  assert_true(fabs(sv[2] - sv[1]) < fabs(sv[1] - sv[0]));
  assert_true(fabs(so[2] - so[1]) < fabs(so[1] - so[0]));
}

/* FORCES and TORQUES differ exactly by the rotlet couplings: the velocity
 * from the other particles' torques and the rotation from their torques,
 * computed here from the kernels directly (round-off: 1e-13 of the
 * largest value). Self rotation tau / (8 pi eta a^3) at both levels. */
static void test_forces_vs_torques(void **state) {
  (void)state;
  ms_rng g = {12};
  const size_t n = 6;
  const double radii[6] = {1.0, 6.0, 1.0, 2.385, 1.0, 1.0}, eta = 0.77;
  double pos[18], F[18], T[18], VF[18], OF[18], VT[18], OT[18];
  for (size_t k = 0; k < 3 * n; k++) {
    pos[k] = ms_rng_range(&g, 0, 12);
    F[k] = ms_rng_range(&g, -1, 1);
    T[k] = ms_rng_range(&g, -1, 1);
  }
  ms_fluid *ff = make(MS_FCM_FORCES, n, radii, eta), *ft = make(MS_FCM_TORQUES, n, radii, eta);
  assert_status(ms_fluid_solve(ff, pos, F, T, VF, OF), MS_OK);
  assert_status(ms_fluid_solve(ft, pos, F, T, VT, OT), MS_OK);
  double scale = fmax(max_abs(VT, 3 * n), max_abs(OT, 3 * n));
  for (size_t i = 0; i < n; i++) {
    ms__fcm_width wi = ms__fcm_widths(radii[i]);
    double dv[3] = {0, 0, 0}, dO[3] = {0, 0, 0};
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      ms__fcm_width wj = ms__fcm_widths(radii[j]);
      double x[3], B[NC * NC];
      for (int k = 0; k < 3; k++) x[k] = pos[3 * i + k] - pos[3 * j + k];
      ms__fcm_pair_block(x, &wi, &wj, MS__FCM_BLK(0, 1) | MS__FCM_BLK(1, 1), eta, B);
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
          dv[r] += B[NC * r + 3 + c] * T[3 * j + c];
          dO[r] += B[NC * (3 + r) + 3 + c] * T[3 * j + c];
        }
    }
    for (int k = 0; k < 3; k++) {
      assert_close(VT[3 * i + k] - VF[3 * i + k], dv[k], 0, 1e-13 * scale);
      assert_close(OT[3 * i + k] - OF[3 * i + k], dO[k], 0, 1e-13 * scale);
    }
  }
  ms_fluid_destroy(ff);
  ms_fluid_destroy(ft);
  /* a lone sphere: Omega = tau / (8 pi eta a^3) at every level */
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid *f = make((ms_fcm_level)lev, 1, &radii[3], eta);
    double p0[3] = {1, 2, 3}, f0[3] = {0, 0, 0}, t0[3] = {0.5, -0.2, 0.9}, v0[3], o0[3];
    assert_status(ms_fluid_solve(f, p0, f0, t0, v0, o0), MS_OK);
    double a3 = radii[3] * radii[3] * radii[3];
    for (int k = 0; k < 3; k++) {
      assert_close(o0[k], t0[k] / (8 * M_PI * eta * a3), 1e-15, 0);
      assert_close(v0[k], 0.0, 0, 0);
    }
    ms_fluid_destroy(f);
  }
}

/* The paper's swimmer (15 beads a = 1 spaced 2.2, sphere R = 6 at the end)
 * bent into an arc, at the full level: the solved stresslets are symmetric
 * traceless and satisfy (16), every particle's Xi-averaged strain rate,
 * re-evaluated here from the kernels pair by pair, vanishes to round-off
 * amplified by the solve (1e-11 of the largest strain term). Zero forcing
 * gives exactly zero. */
static void test_condition_16(void **state) {
  (void)state;
  const size_t n = 16;
  double radii[16], pos[48], F[48], T[48], V[48], O[48], S[144];
  ms_rng g = {2718};
  for (size_t i = 0; i < n; i++) {
    radii[i] = i + 1 < n ? 1.0 : 6.0;
    double sarc = i + 1 < n ? 2.2 * i : 2.2 * 14 + 1.2 + 6.0, th = sarc / 40.0;
    pos[3 * i] = 40.0 * sin(th);
    pos[3 * i + 1] = 40.0 * (1 - cos(th));
    pos[3 * i + 2] = 0.1 * sarc;
    for (int k = 0; k < 3; k++) {
      F[3 * i + k] = ms_rng_range(&g, -1, 1);
      T[3 * i + k] = ms_rng_range(&g, -1, 1);
    }
  }
  ms_fluid *f = make(MS_FCM_FULL, n, radii, 1.0);
  assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_OK);
  assert_status(ms_fluid_stresslets(f, S, 9 * n), MS_OK);
  double s5[16][5];
  for (size_t i = 0; i < n; i++) {
    const double *Si = S + 9 * i;
    double tr = Si[0] + Si[4] + Si[8], sc = max_abs(Si, 9);
    assert_close(tr, 0.0, 0, 1e-14 * sc);
    assert_close(Si[1], Si[3], 0, 1e-14 * sc);
    assert_close(Si[2], Si[6], 0, 1e-14 * sc);
    assert_close(Si[5], Si[7], 0, 1e-14 * sc);
    ms__fcm_sym_to5(Si, s5[i]);
  }
  for (size_t i = 0; i < n; i++) {
    ms__fcm_width wi = ms__fcm_widths(radii[i]);
    double E[5] = {0, 0, 0, 0, 0}, big = 0.0, d[3];
    ms__fcm_self(radii[i], 1.0, d);
    for (int k = 0; k < 5; k++) { /* self: -E = d[2] S */
      E[k] += d[2] * s5[i][k];
      big = fmax(big, fabs(d[2] * s5[i][k]));
    }
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      ms__fcm_width wj = ms__fcm_widths(radii[j]);
      double x[3], B[NC * NC];
      for (int k = 0; k < 3; k++) x[k] = pos[3 * i + k] - pos[3 * j + k];
      ms__fcm_pair_block(x, &wi, &wj, MS__FCM_BLK(2, 0) | MS__FCM_BLK(2, 1) | MS__FCM_BLK(2, 2),
                         1.0, B);
      for (int k = 0; k < 5; k++) {
        double acc = 0.0;
        for (int c = 0; c < 3; c++)
          acc += B[NC * (6 + k) + c] * F[3 * j + c] + B[NC * (6 + k) + 3 + c] * T[3 * j + c];
        for (int c = 0; c < 5; c++) acc += B[NC * (6 + k) + 6 + c] * s5[j][c];
        E[k] += acc;
        big = fmax(big, fabs(acc));
      }
    }
    for (int k = 0; k < 5; k++) assert_close(E[k], 0.0, 0, 1e-11 * big);
  }
  double Z[48] = {0};
  assert_status(ms_fluid_solve(f, pos, Z, Z, V, O), MS_OK);
  assert_status(ms_fluid_stresslets(f, S, 9 * n), MS_OK);
  for (size_t k = 0; k < 3 * n; k++) assert_true(V[k] == 0.0 && O[k] == 0.0);
  for (size_t k = 0; k < 9 * n; k++) assert_true(S[k] == 0.0);
  ms_fluid_destroy(f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_sphere_in_strain),  cmocka_unit_test(test_sphere_in_pair_flow),
      cmocka_unit_test(test_approach_stresslet), cmocka_unit_test(test_far_field_orders),
      cmocka_unit_test(test_forces_vs_torques), cmocka_unit_test(test_condition_16),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
