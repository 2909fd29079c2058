/* The unbounded FCM backend through the fluid handle (lib/fluid.c,
 * lib/fcm_unbounded.c): symmetry and definiteness of the mobilities, the
 * dense matrix against the solve, invariance under rigid motions, dense vs
 * CG stresslets, failures, the flow field and the swimmer constructor. */
#include "ms_test.h"

#include "fcm_kernels.h"
#include "fluid_internal.h"
#include "lapack.h"

#include <magswim/fluid.h>
#include <magswim/swimmer.h>

#include <stdlib.h>
#include <string.h>

#define NC MS__FCM_NC

/* A cluster of n particles with radii cycling through 1, 6, 2.385, centres
 * uniform in a cube of side 3 n^(1/3): many pairs overlap (the distance of
 * two centres is often below the sum of their radii), two are forced to. */
static void config(ms_rng *g, size_t n, double *pos, double *radii) {
  const double rr[3] = {1.0, 6.0, 2.385};
  double side = 3.0 * cbrt((double)n);
  for (size_t i = 0; i < n; i++) {
    radii[i] = rr[i % 3];
    for (int k = 0; k < 3; k++) pos[3 * i + k] = ms_rng_range(g, 0, side);
  }
  if (n >= 2)
    for (int k = 0; k < 3; k++) pos[3 + k] = pos[k] + (k == 0 ? 0.3 : 0.0);
}

static void rand_vec(ms_rng *g, size_t m, double *v) {
  for (size_t k = 0; k < m; k++) v[k] = ms_rng_range(g, -1, 1);
}

static double max_abs(const double *v, size_t m) {
  double b = 0.0;
  for (size_t k = 0; k < m; k++)
    if (fabs(v[k]) > b) b = fabs(v[k]);
  return b;
}

static ms_fluid *make(ms_fcm_level level, size_t n, const double *radii, size_t dense_max,
                      double tol, double eta) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.level = level;
  p.dense_max = dense_max;
  p.stresslet_tol = tol;
  p.viscosity = eta;
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, n, radii, &f), MS_OK);
  return f;
}

/* Eigenvalues of a symmetric m x m matrix (copied). */
static void eig(int m, const double *A, double *w) {
  double *a = malloc((size_t)m * m * sizeof(double));
  int lwork = 64 * m, info = 0;
  double *work = malloc((size_t)lwork * sizeof(double));
  memcpy(a, A, (size_t)m * m * sizeof(double));
  dsyev_("N", "U", &m, a, &m, w, work, &lwork, &info);
  assert_int_equal(info, 0);
  free(a);
  free(work);
}

/* The grand mobility (11n x 11n, rows (V, Omega, -E), columns (F, tau, S))
 * assembled from the kernels for one ordered pair at a time, i.e. without
 * the backend's use of symmetry, is symmetric and positive definite: it is
 * the Gram matrix of the force densities under the Stokes operator. Its
 * stresslet block, a principal submatrix, is then positive definite too,
 * which is what the Cholesky solve relies on. Three random clusters with
 * overlaps and radii 1, 6 and 2.385. */
static void test_grand_mobility_spd(void **state) {
  (void)state;
  ms_rng g = {2024};
  for (int t = 0; t < 3; t++) {
    const size_t n = 7;
    const int m = (int)(NC * n);
    double pos[3 * 7], radii[7];
    config(&g, n, pos, radii);
    double *G = calloc((size_t)m * m, sizeof(double));
    for (size_t i = 0; i < n; i++) {
      ms__fcm_width wi = ms__fcm_widths(radii[i]);
      for (size_t j = 0; j < n; j++) {
        double B[NC * NC];
        if (i == j) {
          double d[3];
          ms__fcm_self(radii[i], 1.3, d);
          memset(B, 0, sizeof B);
          for (int k = 0; k < NC; k++) B[NC * k + k] = d[k < 3 ? 0 : k < 6 ? 1 : 2];
        } else {
          ms__fcm_width wj = ms__fcm_widths(radii[j]);
          double x[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                         pos[3 * i + 2] - pos[3 * j + 2]};
          ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, 1.3, B);
        }
        for (int r = 0; r < NC; r++)
          for (int c = 0; c < NC; c++) G[(NC * i + r) + (size_t)m * (NC * j + c)] = B[NC * r + c];
      }
    }
    double scale = max_abs(G, (size_t)m * m);
    for (int r = 0; r < m; r++)
      for (int c = 0; c < r; c++) /* independent evaluations: round-off, 1e-13 */
        assert_close(G[r + (size_t)m * c], G[c + (size_t)m * r], 0, 1e-13 * scale);
    double *w = malloc((size_t)m * sizeof(double));
    eig(m, G, w);
    /* dsyev's eigenvalues carry an absolute error ~ m eps |G|: a Gram
     * matrix must not go below -1e-12 |G|; distinct centres make it
     * strictly positive, seen here well above that floor. */
    assert_true(w[0] > 1e-12 * w[m - 1]);
    free(w);
    free(G);
  }
}

/* The dense effective mobility: symmetric positive semi-definite at
 * TORQUES and FULL (Schur complement of a Gram matrix), not symmetric at
 * FORCES (rotation from the monopoles' vorticity without the velocity from
 * torques). */
static void test_mobility_structure(void **state) {
  (void)state;
  ms_rng g = {77};
  const size_t n = 9, m = 6 * n;
  double pos[27], radii[9];
  config(&g, n, pos, radii);
  double *M = malloc(m * m * sizeof(double)), *w = malloc(m * sizeof(double));
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid *f = make((ms_fcm_level)lev, n, radii, 512, 1e-12, 0.87);
    assert_status(ms__fluid_mobility_matrix(f, pos, M), MS_OK);
    double scale = max_abs(M, m * m), asym = 0.0;
    for (size_t r = 0; r < m; r++)
      for (size_t c = 0; c < r; c++) asym = fmax(asym, fabs(M[r + m * c] - M[c + m * r]));
    if (lev == MS_FCM_FORCES) {
      /* the rotlet blocks are O(1) of the self terms for overlapping pairs */
      assert_true(asym > 1e-3 * scale);
    } else {
      /* placed symmetrically (TORQUES) or a rank update made symmetric by
       * construction (FULL): round-off only */
      assert_close(asym, 0.0, 0, 1e-13 * scale);
      eig((int)m, M, w);
      assert_true(w[0] >= -1e-12 * w[m - 1]);
    }
    ms_fluid_destroy(f);
  }
  free(M);
  free(w);
}

/* M (F, tau) equals the solve, at every level, dense and CG. Tolerances:
 * FORCES / TORQUES are the same sums in another order (1e-13). FULL dense
 * factors the same M_SS in both paths but eliminates in a different order:
 * round-off amplified by cond(M_SS) <~ 1e3 for radii 1..6 (self terms in a
 * ratio 216, overlaps): 1e-10. FULL by CG to 1e-13 residual: the unit-solve
 * matrix and the solve each carry cond * 1e-13: 1e-9. */
static void test_matrix_equals_solve(void **state) {
  (void)state;
  ms_rng g = {31};
  const size_t n = 8, m = 6 * n;
  double pos[24], radii[8], F[24], T[24], V[24], O[24];
  config(&g, n, pos, radii);
  rand_vec(&g, 3 * n, F);
  rand_vec(&g, 3 * n, T);
  double *M = malloc(m * m * sizeof(double));
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL + 1; lev++) {
    int cg = lev == MS_FCM_FULL + 1;
    ms_fcm_level L = cg ? MS_FCM_FULL : (ms_fcm_level)lev;
    ms_fluid *f = make(L, n, radii, cg ? 0 : 512, 1e-13, 1.9);
    assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_OK);
    assert_status(ms__fluid_mobility_matrix(f, pos, M), MS_OK);
    double tol = lev <= MS_FCM_TORQUES ? 1e-13 : cg ? 1e-9 : 1e-10;
    double sv = fmax(max_abs(V, 3 * n), max_abs(O, 3 * n));
    for (size_t i = 0; i < n; i++)
      for (int r = 0; r < 6; r++) {
        double acc = 0.0;
        for (size_t j = 0; j < n; j++)
          for (int c = 0; c < 3; c++)
            acc += M[(6 * i + r) + m * (6 * j + c)] * F[3 * j + c] +
                   M[(6 * i + r) + m * (6 * j + 3 + c)] * T[3 * j + c];
        assert_close(acc, r < 3 ? V[3 * i + r] : O[3 * i + r - 3], 0, tol * sv);
      }
    ms_fluid_destroy(f);
  }
  free(M);
}

static void rotation(ms_rng *g, double Q[9]) {
  double ax[3];
  rand_vec(g, 3, ax);
  double nn = ms__norm3(ax), th = ms_rng_range(g, 0.3, 2.8);
  for (int k = 0; k < 3; k++) ax[k] /= nn;
  double c = cos(th), s = sin(th);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double cross = 0.0;
      if (a != b) {
        int k = 3 - a - b;
        double sign = ((b - a + 3) % 3 == 1) ? -1.0 : 1.0; /* [ax]_x */
        cross = sign * ax[k];
      }
      Q[3 * a + b] = c * (a == b) + (1 - c) * ax[a] * ax[b] + s * cross;
    }
}

static void rot3(const double Q[9], const double *v, double *out) {
  for (int a = 0; a < 3; a++) out[a] = Q[3 * a] * v[0] + Q[3 * a + 1] * v[1] + Q[3 * a + 2] * v[2];
}

/* A rigid motion of the whole configuration (rotation Q, translation t)
 * with forces and torques rotated along gives Q V, Q Omega and Q S Q^T.
 * Round-off through the solve: 1e-12 (TORQUES) and cond(M_SS) 1e-13 (FULL),
 * 1e-10 of the largest value. */
static void test_rigid_motion(void **state) {
  (void)state;
  ms_rng g = {8080};
  const size_t n = 7;
  double pos[21], radii[7], F[21], T[21];
  config(&g, n, pos, radii);
  rand_vec(&g, 3 * n, F);
  rand_vec(&g, 3 * n, T);
  double Q[9], t[3] = {11.5, -3.25, 40.0};
  rotation(&g, Q);
  assert_true(ms__frame_defect(Q) < 1e-14);
  double pos2[21], F2[21], T2[21];
  for (size_t i = 0; i < n; i++) {
    rot3(Q, pos + 3 * i, pos2 + 3 * i);
    for (int k = 0; k < 3; k++) pos2[3 * i + k] += t[k];
    rot3(Q, F + 3 * i, F2 + 3 * i);
    rot3(Q, T + 3 * i, T2 + 3 * i);
  }
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid *f = make((ms_fcm_level)lev, n, radii, 512, 1e-12, 1.0);
    double V[21], O[21], V2[21], O2[21], S[63], S2[63];
    assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_OK);
    assert_status(ms_fluid_stresslets(f, S, 9 * n), MS_OK);
    assert_status(ms_fluid_solve(f, pos2, F2, T2, V2, O2), MS_OK);
    assert_status(ms_fluid_stresslets(f, S2, 9 * n), MS_OK);
    double sv = fmax(max_abs(V, 3 * n), max_abs(O, 3 * n)), ss = max_abs(S, 9 * n);
    for (size_t i = 0; i < n; i++) {
      double qv[3], qo[3];
      rot3(Q, V + 3 * i, qv);
      rot3(Q, O + 3 * i, qo);
      for (int k = 0; k < 3; k++) {
        assert_close(V2[3 * i + k], qv[k], 0, 1e-10 * sv);
        assert_close(O2[3 * i + k], qo[k], 0, 1e-10 * sv);
      }
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
          double qsq = 0.0;
          for (int c = 0; c < 3; c++)
            for (int d = 0; d < 3; d++) qsq += Q[3 * a + c] * S[9 * i + 3 * c + d] * Q[3 * b + d];
          assert_close(S2[9 * i + 3 * a + b], qsq, 0, 1e-10 * ss + 1e-300);
        }
    }
    ms_fluid_destroy(f);
  }
}

/* Dense Cholesky and matrix-free CG give the same stresslets (CG to a
 * residual of 1e-13, amplified by cond(M_SS) <~ 1e3: 1e-9 relative); the
 * warm start of an identical repeat solve is already converged (0
 * iterations), and after a small displacement it needs fewer iterations. */
static void test_cg_vs_dense(void **state) {
  (void)state;
  ms_rng g = {55};
  const size_t n = 12;
  double pos[36], radii[12], F[36], T[36];
  config(&g, n, pos, radii);
  rand_vec(&g, 3 * n, F);
  rand_vec(&g, 3 * n, T);
  ms_fluid *fd = make(MS_FCM_FULL, n, radii, 512, 1e-13, 1.0);
  ms_fluid *fc = make(MS_FCM_FULL, n, radii, 0, 1e-13, 1.0);
  double Vd[36], Od[36], Vc[36], Oc[36], Sd[108], Sc[108];
  assert_status(ms_fluid_solve(fd, pos, F, T, Vd, Od), MS_OK);
  assert_status(ms_fluid_solve(fc, pos, F, T, Vc, Oc), MS_OK);
  assert_int_equal(ms__fluid_last_iterations(fd), 0);
  int it1 = ms__fluid_last_iterations(fc);
  assert_true(it1 > 0);
  ms_fluid_stresslets(fd, Sd, 9 * n);
  ms_fluid_stresslets(fc, Sc, 9 * n);
  double sv = fmax(max_abs(Vd, 3 * n), max_abs(Od, 3 * n)), ss = max_abs(Sd, 9 * n);
  for (size_t k = 0; k < 3 * n; k++) {
    assert_close(Vc[k], Vd[k], 0, 1e-9 * sv);
    assert_close(Oc[k], Od[k], 0, 1e-9 * sv);
  }
  for (size_t k = 0; k < 9 * n; k++) assert_close(Sc[k], Sd[k], 0, 1e-9 * ss);
  assert_status(ms_fluid_solve(fc, pos, F, T, Vc, Oc), MS_OK);
  assert_int_equal(ms__fluid_last_iterations(fc), 0);
  for (size_t k = 0; k < 3 * n; k++) pos[k] += 1e-4 * ms_rng_range(&g, -1, 1);
  assert_status(ms_fluid_solve(fc, pos, F, T, Vc, Oc), MS_OK);
  assert_true(ms__fluid_last_iterations(fc) < it1);
  ms_fluid_destroy(fd);
  ms_fluid_destroy(fc);
}

/* Failures of the stresslet solve leave outputs and state untouched. */
static void test_solver_failures(void **state) {
  (void)state;
  ms_rng g = {66};
  const size_t n = 10;
  double pos[30], radii[10], F[30], T[30], V[30], O[30], S[90], S0[90];
  config(&g, n, pos, radii);
  rand_vec(&g, 3 * n, F);
  rand_vec(&g, 3 * n, T);
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.dense_max = 0;
  p.stresslet_tol = 1e-14;
  p.stresslet_iter_max = 1;
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, n, radii, &f), MS_OK);
  for (size_t k = 0; k < 3 * n; k++) V[k] = O[k] = 12345.0;
  ms_fluid_stresslets(f, S0, 9 * n);
  assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_ERR_NOCONV);
  assert_non_null(strstr(ms_fluid_last_error(f), "CG"));
  ms_fluid_stresslets(f, S, 9 * n);
  for (size_t k = 0; k < 3 * n; k++) {
    assert_true(V[k] == 12345.0 && O[k] == 12345.0);
  }
  assert_memory_equal(S, S0, sizeof S);
  assert_status(ms_fluid_velocity_at(f, 1, pos, V), MS_ERR_STATE); /* still no solution */
  ms_fluid_destroy(f);

  /* coincident centres with equal radii: M_SS singular */
  double pc[6] = {1, 2, 3, 1, 2, 3}, rc[2] = {1.5, 1.5};
  double Fc[6] = {1, 0, 0, 0, 1, 0};
  ms_fluid *fd = make(MS_FCM_FULL, 2, rc, 512, 1e-10, 1.0);
  for (int k = 0; k < 6; k++) V[k] = O[k] = 12345.0;
  assert_status(ms_fluid_solve(fd, pc, Fc, NULL, V, O), MS_ERR_LINALG);
  for (int k = 0; k < 6; k++) assert_true(V[k] == 12345.0 && O[k] == 12345.0);
  double M[144];
  assert_status(ms__fluid_mobility_matrix(fd, pc, M), MS_ERR_LINALG);
  ms_fluid_destroy(fd);
  /* ... while without stresslets coincident particles are regular */
  ms_fluid *ft = make(MS_FCM_TORQUES, 2, rc, 512, 1e-10, 1.0);
  assert_status(ms_fluid_solve(ft, pc, Fc, NULL, V, O), MS_OK);
  /* coincident equal spheres: the pair coupling is the self mobility (the
   * r -> 0 limit), so both move with (F1 + F2) / (6 pi eta a); series at
   * r = 0, a few roundings: 1e-13 */
  for (int k = 0; k < 6; k++)
    assert_close(V[k], (k % 3 < 2) / (6 * M_PI * 1.5), 1e-13, 1e-16);
  ms_fluid_destroy(ft);
}

/* ms_fluid_velocity_at is the zero-width limit of a receiving particle: a
 * force-free probe of radius 1e-4 added at the point moves with u(x) up to
 * its width, O(sigma_p^2 / s^2) ~ 1e-8, and its own stresslet's feedback,
 * O(a_p^3) ~ 1e-12. Also divergence-free by central differences
 * (h = 1e-4: truncation ~1e-8 of |grad u|). */
static void test_velocity_at(void **state) {
  (void)state;
  ms_rng g = {303};
  const size_t n = 6;
  double pos[21], radii[7], F[21], T[21], V[21], O[21];
  config(&g, n, pos, radii);
  rand_vec(&g, 3 * n, F);
  rand_vec(&g, 3 * n, T);
  const double x[3] = {pos[0] + 2.2, pos[1] - 1.7, pos[2] + 0.9};
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_FULL; lev++) {
    ms_fluid *f = make((ms_fcm_level)lev, n, radii, 512, 1e-12, 1.1);
    double u[3];
    assert_status(ms_fluid_velocity_at(f, 1, x, u), MS_ERR_STATE);
    assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_OK);
    assert_status(ms_fluid_velocity_at(f, 1, x, u), MS_OK);
    /* the probe */
    radii[n] = 1e-4;
    for (int k = 0; k < 3; k++) {
      pos[3 * n + k] = x[k];
      F[3 * n + k] = T[3 * n + k] = 0.0;
    }
    ms_fluid *fp = make((ms_fcm_level)lev, n + 1, radii, 512, 1e-12, 1.1);
    double Vp[21], Op[21];
    assert_status(ms_fluid_solve(fp, pos, F, T, Vp, Op), MS_OK);
    double su = ms__norm3(u);
    for (int k = 0; k < 3; k++) assert_close(Vp[3 * n + k], u[k], 0, 1e-7 * su);
    ms_fluid_destroy(fp);
    /* divergence */
    double h = 1e-4, div = 0.0, gmax = 0.0;
    for (int a = 0; a < 3; a++) {
      double pts[6] = {x[0], x[1], x[2], x[0], x[1], x[2]}, uu[6];
      pts[a] += h;
      pts[3 + a] -= h;
      assert_status(ms_fluid_velocity_at(f, 2, pts, uu), MS_OK);
      for (int b = 0; b < 3; b++) gmax = fmax(gmax, fabs(uu[b] - uu[3 + b]) / (2 * h));
      div += (uu[a] - uu[3 + a]) / (2 * h);
    }
    assert_close(div, 0.0, 0, 1e-7 * gmax);
    /* bad points */
    double bad[3] = {0, NAN, 0};
    assert_status(ms_fluid_velocity_at(f, 1, bad, u), MS_ERR_NONFINITE);
    assert_status(ms_fluid_velocity_at(f, 1, NULL, u), MS_ERR_NULL);
    assert_status(ms_fluid_velocity_at(f, 0, NULL, NULL), MS_OK);
    ms_fluid_destroy(f);
  }
}

static void expect_param(ms_fluid_params p, ms_status want, const char *word) {
  char msg[200];
  assert_status(ms_fluid_params_check(&p, msg, sizeof msg), want);
  if (!strstr(msg, word)) {
    print_error("message '%s' does not name '%s'\n", msg, word);
    fail();
  }
  double r = 1.0;
  ms_fluid *f = (ms_fluid *)&r;
  assert_status(ms_fluid_create(&p, 1, &r, &f), want);
  assert_null(f);
}

/* Every field of ms_fluid_params is validated, with a message naming it. */
static void test_bad_params(void **state) {
  (void)state;
  ms_fluid_params d, p;
  assert_status(ms_fluid_params_default(NULL), MS_ERR_NULL);
  assert_status(ms_fluid_params_default(&d), MS_OK);
  assert_status(ms_fluid_params_check(&d, NULL, 0), MS_OK);
  assert_status(ms_fluid_params_check(NULL, NULL, 0), MS_ERR_NULL);
  p = d; p.viscosity = 0; expect_param(p, MS_ERR_INVALID, "viscosity");
  p = d; p.viscosity = NAN; expect_param(p, MS_ERR_NONFINITE, "viscosity");
  p = d; p.backend = (ms_fluid_backend)7; expect_param(p, MS_ERR_INVALID, "backend");
  p = d; p.level = (ms_fcm_level)0; expect_param(p, MS_ERR_INVALID, "level");
  p = d; p.level = (ms_fcm_level)4; expect_param(p, MS_ERR_INVALID, "level");
  p = d; p.stresslet_tol = 0; expect_param(p, MS_ERR_INVALID, "stresslet_tol");
  p = d; p.stresslet_tol = 1; expect_param(p, MS_ERR_INVALID, "stresslet_tol");
  p = d; p.stresslet_tol = INFINITY; expect_param(p, MS_ERR_NONFINITE, "stresslet_tol");
  p = d; p.stresslet_iter_max = 0; expect_param(p, MS_ERR_INVALID, "stresslet_iter_max");
  p = d; p.box[1] = -1; expect_param(p, MS_ERR_INVALID, "box[1]");
  p = d; p.box[2] = NAN; expect_param(p, MS_ERR_NONFINITE, "box[2]");
  p = d; p.backend = MS_FLUID_PERIODIC; expect_param(p, MS_ERR_INVALID, "box[0]");
  p = d; p.grid_tol = 0.5; expect_param(p, MS_ERR_INVALID, "grid_tol");
  p = d; p.grid_tol = 1e-13; expect_param(p, MS_ERR_INVALID, "grid_tol");
  p = d; p.grid_tol = NAN; expect_param(p, MS_ERR_NONFINITE, "grid_tol");
  p = d; p.grid[0] = 16; expect_param(p, MS_ERR_INVALID, "grid");
  p = d; p.grid[0] = p.grid[1] = p.grid[2] = 4; expect_param(p, MS_ERR_INVALID, "grid");
  p = d; p.support = -1; expect_param(p, MS_ERR_INVALID, "support");
}

/* NULLs, sizes and non-finite input: statuses, outputs untouched. */
static void test_bad_input(void **state) {
  (void)state;
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  double radii[3] = {1, 6, 1}, bad_r[2] = {1, -1}, nan_r[2] = {1, NAN};
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(NULL, 3, radii, &f), MS_ERR_NULL);
  assert_status(ms_fluid_create(&p, 3, NULL, &f), MS_ERR_NULL);
  assert_status(ms_fluid_create(&p, 3, radii, NULL), MS_ERR_NULL);
  assert_status(ms_fluid_create(&p, 0, radii, &f), MS_ERR_INVALID);
  assert_status(ms_fluid_create(&p, 2, bad_r, &f), MS_ERR_INVALID);
  assert_status(ms_fluid_create(&p, 2, nan_r, &f), MS_ERR_NONFINITE);
  assert_null(f);
  ms_fluid_destroy(NULL);
  assert_int_equal(ms_fluid_n_particles(NULL), 0);
  assert_non_null(ms_fluid_last_error(NULL));
  assert_status(ms_fluid_create(&p, 3, radii, &f), MS_OK);
  assert_int_equal(ms_fluid_n_particles(f), 3);
  ms_fluid_params q;
  assert_status(ms_fluid_get_params(f, &q), MS_OK);
  assert_true(q.level == p.level && q.viscosity == p.viscosity && q.dense_max == p.dense_max);
  assert_status(ms_fluid_get_params(f, NULL), MS_ERR_NULL);
  double pos[9] = {0, 0, 0, 9, 0, 0, 17, 1, 0}, F[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, T[9] = {0};
  double V[9], O[9], S[27];
  for (int k = 0; k < 9; k++) V[k] = O[k] = -7.0;
  assert_status(ms_fluid_solve(NULL, pos, F, T, V, O), MS_ERR_NULL);
  assert_status(ms_fluid_solve(f, NULL, F, T, V, O), MS_ERR_NULL);
  assert_status(ms_fluid_solve(f, pos, NULL, T, V, O), MS_ERR_NULL);
  assert_status(ms_fluid_solve(f, pos, F, T, NULL, O), MS_ERR_NULL);
  assert_status(ms_fluid_solve(f, pos, F, T, V, NULL), MS_ERR_NULL);
  pos[4] = NAN;
  assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_ERR_NONFINITE);
  assert_non_null(strstr(ms_fluid_last_error(f), "position of particle 1"));
  pos[4] = 0;
  F[8] = INFINITY;
  assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_ERR_NONFINITE);
  F[8] = 1;
  T[0] = NAN;
  assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_ERR_NONFINITE);
  T[0] = 0;
  for (int k = 0; k < 9; k++) assert_true(V[k] == -7.0 && O[k] == -7.0);
  /* overflow of the result is reported, not returned */
  double big[9] = {0, 0, 0, 9, 0, 0, 17, 1, 0}, Fbig[9] = {1e308, 0, 0, 1e308, 0, 0, -1e308, 0, 0};
  assert_status(ms_fluid_solve(f, big, Fbig, NULL, V, O), MS_ERR_NONFINITE);
  for (int k = 0; k < 9; k++) assert_true(V[k] == -7.0 && O[k] == -7.0);
  assert_status(ms_fluid_solve(f, pos, F, NULL, V, O), MS_OK);
  assert_string_equal(ms_fluid_last_error(f), "");
  assert_status(ms_fluid_stresslets(f, S, 26), MS_ERR_SIZE);
  assert_status(ms_fluid_stresslets(f, NULL, 27), MS_ERR_NULL);
  assert_status(ms_fluid_stresslets(NULL, S, 27), MS_ERR_NULL);
  double M[324];
  assert_status(ms__fluid_mobility_matrix(f, NULL, M), MS_ERR_NULL);
  assert_status(ms__fluid_mobility_matrix(NULL, pos, M), MS_ERR_NULL);
  double E[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; /* not traceless */
  assert_status(ms__fluid_solve_strain(f, pos, F, NULL, E, V, O), MS_ERR_INVALID);
  ms_fluid_destroy(f);
}

/* The swimmer constructor orders the radii as a stepper does (each
 * swimmer's beads, then its sphere): it solves exactly like a fluid made
 * from that list. */
static void test_create_for_swimmers(void **state) {
  (void)state;
  ms_swimmer_params a, b;
  ms_swimmer_params_default(&a);
  a.n_beads = 3;
  b = a;
  b.n_beads = 2;
  b.bead_radius = 0.5;
  b.sphere_radius = 2.0;
  b.link_length = 0.1;
  ms_swimmer *s[2] = {NULL, NULL};
  assert_status(ms_swimmer_create(&a, &s[0]), MS_OK);
  assert_status(ms_swimmer_create(&b, &s[1]), MS_OK);
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  ms_fluid *f = NULL, *g = NULL;
  assert_status(ms_fluid_create_for_swimmers(&p, s, 2, &f), MS_OK);
  assert_int_equal(ms_fluid_n_particles(f), 7);
  const double radii[7] = {1, 1, 1, 6, 0.5, 0.5, 2};
  assert_status(ms_fluid_create(&p, 7, radii, &g), MS_OK);
  const double *fr = ms__fluid_radii(f);
  for (int i = 0; i < 7; i++) assert_true(fr[i] == radii[i]);
  ms_rng r = {9};
  double pos[21], F[21], T[21], V1[21], O1[21], V2[21], O2[21];
  for (int k = 0; k < 21; k++) pos[k] = 4.0 * k + ms_rng_range(&r, 0, 1);
  rand_vec(&r, 21, F);
  rand_vec(&r, 21, T);
  assert_status(ms_fluid_solve(f, pos, F, T, V1, O1), MS_OK);
  assert_status(ms_fluid_solve(g, pos, F, T, V2, O2), MS_OK);
  assert_memory_equal(V1, V2, sizeof V1);
  assert_memory_equal(O1, O2, sizeof O1);
  ms_swimmer *none[1] = {NULL};
  ms_fluid *h = NULL;
  assert_status(ms_fluid_create_for_swimmers(&p, none, 1, &h), MS_ERR_NULL);
  assert_status(ms_fluid_create_for_swimmers(&p, s, 0, &h), MS_ERR_INVALID);
  assert_status(ms_fluid_create_for_swimmers(NULL, s, 2, &h), MS_ERR_NULL);
  assert_null(h);
  ms_fluid_destroy(f);
  ms_fluid_destroy(g);
  ms_swimmer_destroy(s[0]);
  ms_swimmer_destroy(s[1]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_grand_mobility_spd), cmocka_unit_test(test_mobility_structure),
      cmocka_unit_test(test_matrix_equals_solve), cmocka_unit_test(test_rigid_motion),
      cmocka_unit_test(test_cg_vs_dense),        cmocka_unit_test(test_solver_failures),
      cmocka_unit_test(test_velocity_at),        cmocka_unit_test(test_bad_params),
      cmocka_unit_test(test_bad_input),          cmocka_unit_test(test_create_for_swimmers),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
