/* The references and checks that the spectral backend's default and slow
 * suites share (test_fcm_spectral.c, test_fcm_spectral_slow.c): parameters
 * and creation, the lattice-sum mobility of any configuration, the error
 * bounds of the grid rule and the comparisons against them. Static helpers
 * for the two test programs; include after ms_test.h. */
#ifndef MS_TEST_SPECTRAL_CHECKS_H
#define MS_TEST_SPECTRAL_CHECKS_H

#include "fcm_spectral.h"
#include "fluid_internal.h"
#include "lapack.h"
#include "lattice_sums.h"

#include <stdlib.h>
#include <string.h>

#define HASIMOTO_C 2.8372974794806

static ms_fluid_params sp_params(ms_fcm_level level, double lx, double ly, double lz, double tol) {
  ms_fluid_params p;
  memset(&p, 0, sizeof p);
  p.viscosity = 1;
  p.backend = MS_FLUID_PERIODIC;
  p.level = level;
  p.stresslet_tol = 1e-10;
  p.stresslet_iter_max = 500;
  p.dense_max = 512;
  p.box[0] = lx;
  p.box[1] = ly;
  p.box[2] = lz;
  p.grid_tol = tol;
  return p;
}

static ms__spectral *sp_make(const ms_fluid_params *p, size_t n, const double *rad) {
  ms__spectral *s = NULL;
  char msg[MS_MSG_LEN] = "";
  ms_status st = ms__spectral_create(p, n, rad, &s, msg);
  if (st != MS_OK) print_error("create: %s\n", msg);
  assert_status(st, MS_OK);
  assert_non_null(s);
  return s;
}

static void lattice_apply_checked(size_t n, const double *rad, const double box[3], double eta,
                                  const double *Y, const double *F, const double *T,
                                  const double *S, double *V, double *O, double *E) {
  assert_true(lattice_apply(n, rad, box, eta, Y, F, T, S, V, O, E));
}

/* Full level by lattice sums: M x = b with M_ab = -B_a : E(B_b) over all
 * particles' stresslet basis tensors, solved densely (LAPACK dgesv-like LU). */
static void lattice_full(size_t n, const double *rad, const double box[3], double eta,
                         const double *Y, const double *F, const double *T, double *V, double *O,
                         double *S) {
  size_t m = 5 * n;
  double *Mx = calloc(m * m, sizeof(double)), *b = calloc(m, sizeof(double));
  double *E = calloc(9 * n, sizeof(double)), *Sc = calloc(9 * n, sizeof(double));
  double *Vc = calloc(3 * n * (m + 1), sizeof(double)), *Oc = calloc(3 * n * (m + 1), sizeof(double));
  int *ipiv = calloc(m, sizeof(int));
  assert_true(Mx && b && E && Sc && Vc && Oc && ipiv);
  lattice_apply_checked(n, rad, box, eta, Y, F, T, NULL, Vc, Oc, E);
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 5; a++) {
      double B[9];
      sbasis(a, B);
      double acc = 0;
      for (int k = 0; k < 9; k++) acc += B[k] * E[9 * i + k];
      b[5 * i + a] = acc;
    }
  for (size_t col = 0; col < m; col++) {
    memset(Sc, 0, 9 * n * sizeof(double));
    sbasis((int)(col % 5), Sc + 9 * (col / 5));
    lattice_apply_checked(n, rad, box, eta, Y, NULL, NULL, Sc, Vc + 3 * n * (col + 1),
                  Oc + 3 * n * (col + 1), E);
    for (size_t i = 0; i < n; i++)
      for (int a = 0; a < 5; a++) {
        double B[9];
        sbasis(a, B);
        double acc = 0;
        for (int k = 0; k < 9; k++) acc += B[k] * E[9 * i + k];
        Mx[col * m + 5 * i + a] = -acc; /* column-major */
      }
  }
  int mi = (int)m, one = 1, info = 0;
  dgetrf_(&mi, &mi, Mx, &mi, ipiv, &info);
  assert_int_equal(info, 0);
  dgetrs_("N", &mi, &one, Mx, &mi, ipiv, b, &mi, &info);
  assert_int_equal(info, 0);
  for (size_t k = 0; k < 3 * n; k++) {
    V[k] = Vc[k];
    O[k] = Oc[k];
    for (size_t col = 0; col < m; col++) {
      V[k] += b[col] * Vc[3 * n * (col + 1) + k];
      O[k] += b[col] * Oc[3 * n * (col + 1) + k];
    }
  }
  memset(S, 0, 9 * n * sizeof(double));
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 5; a++) {
      double B[9];
      sbasis(a, B);
      for (int k = 0; k < 9; k++) S[9 * i + k] += b[5 * i + a] * B[k];
    }
  free(Mx);
  free(b);
  free(E);
  free(Sc);
  free(Vc);
  free(Oc);
  free(ipiv);
}

/* Error bounds from tol: the rule bounds each grand-mobility entry by
 * tol times its block's self scale at the smallest radius, so a component's
 * error is at most tol times the 1-norm of the inputs weighted by those scales. */
typedef struct bounds {
  double v, o, s; /* for velocity, rotation and stresslet components */
} bounds;

static bounds tol_bounds(size_t n, const double *rad, double eta, const double *F, const double *T,
                         const double *S, double tol) {
  double a = INFINITY;
  for (size_t i = 0; i < n; i++) a = fmin(a, rad[i]);
  double mt = 1 / (6 * M_PI * eta * a), mc = 1 / (8 * M_PI * eta * a * a),
         mr = 1 / (8 * M_PI * eta * a * a * a);
  double f1 = 0, t1 = 0, s1 = 0;
  for (size_t k = 0; k < 3 * n; k++) {
    f1 += F ? fabs(F[k]) : 0;
    t1 += T ? fabs(T[k]) : 0;
  }
  for (size_t k = 0; k < 9 * n; k++) s1 += S ? fabs(S[k]) : 0;
  bounds b;
  b.v = tol * (mt * f1 + mc * (t1 + s1));
  b.o = tol * (mc * f1 + mr * (t1 + s1));
  /* stresslet errors: the strain errors (scale mc f1 + mr t1) times the
   * inverse self strain mobility 20 pi eta a^3 / 3 */
  b.s = tol * (mc * f1 + mr * t1) * 20 * M_PI * eta * a * a * a / 3;
  return b;
}

static void check_vec(const double *got, const double *want, size_t len, double atol,
                      const char *what) {
  for (size_t k = 0; k < len; k++) {
    if (!(fabs(got[k] - want[k]) <= atol)) print_error("%s[%zu]\n", what, k);
    assert_close(got[k], want[k], 0, atol);
  }
}

static void random_config(ms_rng *r, size_t n, const double box[3], double *Y, double *F, double *T) {
  for (size_t k = 0; k < 3 * n; k++) {
    Y[k] = ms_rng_range(r, 0, box[k % 3]);
    if (F) F[k] = ms_rng_range(r, -1.5, 1.5);
    if (T) T[k] = ms_rng_range(r, -2.5, 2.5);
  }
}

/* docs/model.md#closed-forms: unbounded translation-from-force pair mobility. */
static void unbounded_tt(const double r[3], double s2, double eta, double M[9]) {
  double d = ms__norm3(r), s = sqrt(s2), E = erf(d / (sqrt(2.0) * s)),
         G = exp(-d * d / (2 * s2)), q = sqrt(2 / M_PI);
  double A = ((1 + s2 / (d * d)) * E - q * (s / d) * G) / (8 * M_PI * eta * d);
  double B = ((1 - 3 * s2 / (d * d)) * E + 3 * q * (s / d) * G) / (8 * M_PI * eta * d);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) M[3 * i + j] = (i == j ? A : 0) + B * r[i] * r[j] / (d * d);
}

/* Frobenius norm of the deviatoric parts of n strain tensors. */
static double dev_norm(const double *E, size_t n) {
  double acc = 0;
  for (size_t i = 0; i < n; i++) {
    const double *e = E + 9 * i;
    double tr = (e[0] + e[4] + e[8]) / 3;
    for (int k = 0; k < 9; k++) {
      double v = e[k] - (k % 4 == 0 ? tr : 0);
      acc += v * v;
    }
  }
  return sqrt(acc);
}

#endif
