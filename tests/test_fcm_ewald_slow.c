/* Periodic FCM by the Ewald split, slow suite (`meson test --suite slow`):
 * the accuracy rule entry by entry at every decade of grid_tol from 1e-3
 * to 1e-10, every level, against the exact lattice sums and against the
 * spectral grid (ewald_checks.h), and a larger scene of several radii
 * through the public handle at the full level. The default suite
 * (test_fcm_ewald.c) runs reduced sets of the same checks. */
#include "ms_test.h"

#include "ewald_checks.h"

#include <stdlib.h>
#include <string.h>

static const double decades[8] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};

static void test_slow_against_lattice_sums(void **state) {
  (void)state;
  check_against_lattice(decades, 8);
}

static void test_slow_against_spectral(void **state) {
  (void)state;
  check_against_spectral(decades, 8);
}

/* Twenty particles of four radii (beads 0.6-1.0 and spheres of 1.8) in a
 * box 16 wide, through the public handle at the full level (the stresslet
 * CG on both sides at stresslet_tol 1e-12), grid_tol 1e-4 and 1e-8: the
 * velocities, rotation rates and stresslets of the split against the
 * spectral grid's at grid_tol / 10. Each output is a sum over the
 * sources, so each differs by at most 1.1 grid_tol times the sum of
 * |source| over the self scales of the mobility (the 1-norm bound of the
 * entry-wise promise), amplified at the full level by the solve for the
 * stresslets: a perturbation of M_SS of relative size d changes S by
 * about cond(M_SS) d; the spheres and beads here keep cond below 10
 * (their strain self mobilities differ by (1.8/0.6)^3 = 27, the
 * preconditioner removes that), so the bound is taken 10 times the
 * 1-norm one. */
static void test_slow_full_solve(void **state) {
  (void)state;
  enum { N = 20 };
  double rad[N], Y[3 * N], F[3 * N], T[3 * N];
  const double box[3] = {16, 16.5, 15.5};
  ms_rng g = {71};
  random_config(&g, N, box, Y, F, T);
  for (size_t i = 0; i < N; i++) rad[i] = i % 5 == 4 ? 1.8 : 0.6 + 0.1 * (double)(i % 5);
  const double tols[2] = {1e-4, 1e-8};
  for (int t = 0; t < 2; t++) {
    ms_fluid_params p = ew_params(MS_FCM_FULL, box[0], box[1], box[2], tols[t]);
    p.stresslet_tol = 1e-12;
    ms_fluid *fe = NULL, *fs = NULL;
    assert_status(ms_fluid_create(&p, N, rad, &fe), MS_OK);
    p.backend = MS_FLUID_PERIODIC;
    p.grid_tol = tols[t] / 10;
    assert_status(ms_fluid_create(&p, N, rad, &fs), MS_OK);
    double Ve[3 * N], Oe[3 * N], Vs[3 * N], Os[3 * N], Se[9 * N], Ss[9 * N];
    assert_status(ms_fluid_solve(fe, Y, F, T, Ve, Oe), MS_OK);
    assert_status(ms_fluid_solve(fs, Y, F, T, Vs, Os), MS_OK);
    assert_status(ms_fluid_stresslets(fe, Se, 9 * N), MS_OK);
    assert_status(ms_fluid_stresslets(fs, Ss, 9 * N), MS_OK);
    const double a = 0.6, tol = tols[t];
    double fsum = 0, tsum = 0, smax = 0;
    for (size_t k = 0; k < 3 * N; k++) {
      fsum += fabs(F[k]);
      tsum += fabs(T[k]);
    }
    for (size_t k = 0; k < 9 * N; k++) smax = fmax(smax, fabs(Ss[k]));
    const double bv = 11 * tol * (fsum / (6 * M_PI * a) + tsum / (8 * M_PI * a * a));
    const double bo = 11 * tol * (fsum / (8 * M_PI * a * a) + tsum / (8 * M_PI * a * a * a));
    double dv = 0, dw = 0, ds = 0;
    for (size_t k = 0; k < 3 * N; k++) {
      dv = fmax(dv, fabs(Ve[k] - Vs[k]));
      dw = fmax(dw, fabs(Oe[k] - Os[k]));
    }
    for (size_t k = 0; k < 9 * N; k++) ds = fmax(ds, fabs(Se[k] - Ss[k]));
    test_note("tol %.0e: |dV| %.3g (bound %.3g), |dOmega| %.3g (bound %.3g), |dS|/max|S| %.3g\n",
              tol, dv, bv, dw, bo, ds / smax);
    assert_true(dv <= bv && dw <= bo);
    /* the stresslets: each of the 5N equations moves by the entry-wise
     * error times the sources, relative to their own size */
    assert_true(smax > 0 && ds <= 110 * tol * smax);
    ms_fluid_destroy(fe);
    ms_fluid_destroy(fs);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_slow_against_lattice_sums),
      cmocka_unit_test(test_slow_against_spectral),
      cmocka_unit_test(test_slow_full_solve),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
