/* The references and checks that the Ewald split's default and slow
 * suites share (test_fcm_ewald.c, test_fcm_ewald_slow.c): parameters and
 * creation, the grand mobility columns of the lattice sums, of the
 * spectral grid or of the split itself, the entry-wise error in the units
 * of grid_tol, and the two entry-by-entry checks at given tolerances.
 * Static helpers for the two test programs; include after ms_test.h.
 *
 * grid_tol promises every entry of the grand mobility within grid_tol of
 * the exact value, relative to the self term of its block at the smaller
 * radius (docs/fcm_periodic.md): the checks measure exactly that. */
#ifndef MS_TEST_EWALD_CHECKS_H
#define MS_TEST_EWALD_CHECKS_H

#include "ewald_kernel.h"
#include "ewald_real.h"
#include "fcm_ewald.h"
#include "fcm_kernels.h"
#include "fcm_spectral.h"
#include "fluid_internal.h"

#include <stdlib.h>
#include <string.h>

#include "lattice_sums.h"

#define HASIMOTO_C 2.8372974794806

static ms_fluid_params ew_params(ms_fcm_level level, double lx, double ly, double lz, double tol) {
  ms_fluid_params p;
  assert_status(ms_fluid_params_default(&p), MS_OK);
  p.backend = MS_FLUID_PERIODIC_EWALD;
  p.level = level;
  p.box[0] = lx;
  p.box[1] = ly;
  p.box[2] = lz;
  p.grid_tol = tol;
  return p;
}

static ms__ewald *ew_make(const ms_fluid_params *p, size_t n, const double *rad,
                          const ms__ewald_opts *o) {
  ms__ewald *e = NULL;
  char msg[MS_MSG_LEN] = "";
  ms_status st = ms__ewald_create(p, n, rad, o, &e, msg);
  if (st != MS_OK) print_error("create: %s\n", msg);
  assert_status(st, MS_OK);
  assert_non_null(e);
  return e;
}

/* The unit source of column c (0..10: F, tau, the stresslet basis) of
 * particle j. */
static void unit_source(size_t n, size_t j, int c, double *F, double *T, double *S) {
  memset(F, 0, 3 * n * sizeof(double));
  memset(T, 0, 3 * n * sizeof(double));
  memset(S, 0, 9 * n * sizeof(double));
  if (c < 3)
    F[3 * j + c] = 1;
  else if (c < 6)
    T[3 * j + c - 3] = 1;
  else
    sbasis(c - 6, S + 9 * j);
}

/* The grand mobility columns (11 per particle: F, tau, the stresslet
 * basis) of a reference: V, O (3n each) and E (9n) of column k at offsets
 * 3n k, 3n k and 9n k. From the lattice sums, or from a solver's passes. */
typedef struct ref_cols {
  size_t n;
  double *V, *O, *E;
} ref_cols;

static ref_cols ref_make_ex(size_t n, const double *rad, const double box[3], const double *Y,
                            ms__ewald *solver, ms__spectral *spec) {
  ref_cols r = {n, malloc(33 * n * n * sizeof(double)), malloc(33 * n * n * sizeof(double)),
                malloc(99 * n * n * sizeof(double))};
  double *F = malloc(3 * n * sizeof(double)), *T = malloc(3 * n * sizeof(double));
  double *S = malloc(9 * n * sizeof(double));
  assert_true(r.V && r.O && r.E && F && T && S);
  for (size_t j = 0; j < n; j++)
    for (int c = 0; c < 11; c++) {
      size_t k = 11 * j + (size_t)c;
      unit_source(n, j, c, F, T, S);
      if (solver)
        assert_status(ms__ewald_apply(solver, Y, F, T, S, r.V + 3 * n * k, r.O + 3 * n * k,
                                      r.E + 9 * n * k, NULL),
                      MS_OK);
      else if (spec)
        assert_status(ms__spectral_apply(spec, Y, F, T, S, r.V + 3 * n * k, r.O + 3 * n * k,
                                         r.E + 9 * n * k, NULL),
                      MS_OK);
      else
        assert_true(lattice_apply(n, rad, box, 1.0, Y, F, T, S, r.V + 3 * n * k, r.O + 3 * n * k,
                                  r.E + 9 * n * k));
    }
  free(F);
  free(T);
  free(S);
  return r;
}

static ref_cols ref_make(size_t n, const double *rad, const double box[3], const double *Y,
                         ms__ewald *solver) {
  return ref_make_ex(n, rad, box, Y, solver, NULL);
}

static void ref_free(ref_cols *r) {
  free(r->V);
  free(r->O);
  free(r->E);
}

/* The worst entry error of the grand mobility columns of the level (F; F
 * and tau; F, tau and S) against the reference, each relative to the self
 * term of its block at the smaller radius: 1/(6 pi a) (V from F),
 * 1/(8 pi a^2) (V from tau and S, Omega and E from F), 1/(8 pi a^3) (Omega
 * from tau and S, E from tau) and 3/(20 pi a^3) (E from S); eta = 1. */
static double grand_error_ref(ms__ewald *e, const ref_cols *ref, const double *rad,
                              const double *Y, ms_fcm_level lev) {
  const size_t n = ref->n;
  double *F = malloc(3 * n * sizeof(double)), *T = malloc(3 * n * sizeof(double));
  double *S = malloc(9 * n * sizeof(double)), *V = malloc(3 * n * sizeof(double));
  double *O = malloc(3 * n * sizeof(double)), *E = malloc(9 * n * sizeof(double));
  assert_true(F && T && S && V && O && E);
  int ncol = lev == MS_FCM_FORCES ? 3 : lev == MS_FCM_TORQUES ? 6 : 11;
  double worst = 0;
  for (size_t j = 0; j < n; j++)
    for (int c = 0; c < ncol; c++) {
      size_t k = 11 * j + (size_t)c;
      const double *Vl = ref->V + 3 * n * k, *Ol = ref->O + 3 * n * k, *El = ref->E + 9 * n * k;
      unit_source(n, j, c, F, T, S);
      assert_status(ms__ewald_apply(e, Y, F, T, S, V, O, E, NULL), MS_OK);
      for (size_t i = 0; i < n; i++) {
        double a = fmin(rad[i], rad[j]);
        double st = 1 / (6 * M_PI * a), sc = 1 / (8 * M_PI * a * a), sr = sc / a;
        double ss = 3 / (20 * M_PI * a * a * a);
        for (int q = 0; q < 3; q++) {
          double dv = fabs(V[3 * i + q] - Vl[3 * i + q]), dw = fabs(O[3 * i + q] - Ol[3 * i + q]);
          worst = fmax(worst, dv / (c < 3 ? st : sc));
          worst = fmax(worst, dw / (c < 3 ? sc : sr));
        }
        if (lev == MS_FCM_FULL)
          for (int q = 0; q < 9; q++)
            worst = fmax(worst, fabs(E[9 * i + q] - El[9 * i + q]) / (c < 3 ? sc : c < 6 ? sr : ss));
      }
    }
  free(F);
  free(T);
  free(S);
  free(V);
  free(O);
  free(E);
  return worst;
}

static void random_config(ms_rng *r, size_t n, const double box[3], double *Y, double *F, double *T) {
  for (size_t k = 0; k < 3 * n; k++) {
    Y[k] = ms_rng_range(r, 0, box[k % 3]);
    if (F) F[k] = ms_rng_range(r, -1.5, 1.5);
    if (T) T[k] = ms_rng_range(r, -2.5, 2.5);
  }
}

/* Three particles of three radii (a close pair among them) at every
 * level and the tolerances given: every entry of the grand mobility within
 * grid_tol of the exact lattice sums (the promise), and the worst above
 * grid_tol / 1000 down to 1e-6 (the rule spends what it is given; below,
 * the transforms' round-off floor may dominate). */
static void check_against_lattice(const double *tols, int ntol) {
  const double rad[3] = {1.0, 1.7, 0.85}, box[3] = {14.0, 14.6, 13.4};
  double Y[9];
  ms_rng g = {7};
  random_config(&g, 3, box, Y, NULL, NULL);
  Y[3] = Y[0] + 2.2; /* a close pair: the real-space part at work */
  Y[4] = Y[1] + 0.4;
  Y[5] = Y[2] - 0.3;
  ref_cols ref = ref_make(3, rad, box, Y, NULL);
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++)
    for (int t = 0; t < ntol; t++) {
      ms_fluid_params p = ew_params((ms_fcm_level)lev, box[0], box[1], box[2], tols[t]);
      ms__ewald *e = ew_make(&p, 3, rad, NULL);
      const ms__ewald_split *sp = ms__ewald_get_split(e);
      double err = grand_error_ref(e, &ref, rad, Y, (ms_fcm_level)lev);
      test_note("level %d tol %.0e: c %.3g rc %.3g grid %d P %d err/tol %.3g\n", lev, tols[t],
                sp->c, sp->rc, sp->ng[0], sp->support, err / tols[t]);
      assert_true(sp->c > 0); /* the split, not the grid alone */
      assert_true(err <= tols[t]);
      if (tols[t] >= 1e-6) assert_true(err >= tols[t] / 1000);
      ms__ewald_destroy(e);
    }
  ref_free(&ref);
}

/* Entry by entry against today's spectral solve (lib/fcm_spectral.c, the
 * bead-resolving grid), every level, four particles of three radii (a
 * close pair among them; the box holds the spectral support at 1e-11),
 * tolerances 1e-3 and 1e-10. Each method promises
 * every entry within its grid_tol of the exact periodic FCM value in the
 * same units (the self term of the block at the smaller radius: asserted
 * for the spectral grid by its own suites, docs/fcm_periodic.md section 4,
 * and for the split by test_against_lattice_sums), so with the spectral
 * reference at grid_tol / 10 the two differ by at most 1.1 grid_tol. At
 * 1e-3 the difference must also exceed grid_tol / 1000: the split's
 * coarse grid is really a different computation, not a copy of the
 * reference. The slow suite runs every decade from 1e-3 to 1e-10. */
static void check_against_spectral(const double *tols, int ntol) {
  enum { N = 4 };
  const double rad[N] = {1.0, 1.4, 0.8, 1.0}, box[3] = {12.5, 13.0, 12.0};
  double Y[3 * N];
  ms_rng g = {23};
  random_config(&g, N, box, Y, NULL, NULL);
  Y[6] = Y[0] + 1.5; /* particle 2 touching particle 0 */
  Y[7] = Y[1] - 0.4;
  Y[8] = Y[2] + 0.3;
  for (int t = 0; t < ntol; t++) {
    const double tol = tols[t];
    ms_fluid_params ps = ew_params(MS_FCM_FULL, box[0], box[1], box[2], fmax(tol / 10, 1e-12));
    ps.backend = MS_FLUID_PERIODIC;
    ms__spectral *sp = NULL;
    char msg[MS_MSG_LEN] = "";
    ms_status st = ms__spectral_create(&ps, N, rad, &sp, msg);
    if (st != MS_OK) print_error("spectral: %s\n", msg);
    assert_status(st, MS_OK);
    /* the spectral apply gives every block whatever its level */
    ref_cols ref = ref_make_ex(N, rad, box, Y, NULL, sp);
    ms__spectral_destroy(sp);
    for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
      ms_fluid_params p = ew_params((ms_fcm_level)lev, box[0], box[1], box[2], tol);
      ms__ewald *e = ew_make(&p, N, rad, NULL);
      double err = grand_error_ref(e, &ref, rad, Y, (ms_fcm_level)lev);
      test_note("level %d tol %.0e: worst entry |ewald - spectral| / tol = %.3g\n", lev, tol,
                err / tol);
      assert_true(err <= 1.1 * tol);
      if (tol >= 1e-3) assert_true(err >= tol / 1000);
      ms__ewald_destroy(e);
    }
    ref_free(&ref);
  }
}

#endif
