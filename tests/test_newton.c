/* The Newton iteration (lib/newton.h) on small problems with hooks written
 * here: one step for a linear system with its exact matrix; quadratic
 * convergence when the exact matrix is set up at every iterate; the rate of
 * the modified iteration (one matrix) falling with the distance of the
 * start; a poor first matrix rebuilt on a stall; a wrong matrix refused
 * after the allowed rebuilds; a failing residual taken as a rejected try by
 * the line search; the setup's failure passed on; and the same iterations
 * for a problem in other units. The dense Newton matrix of the stepper
 * (lib/newton_matrix.h) against a direct solve. */
#include "ms_test.h"

#include "newton.h"
#include "newton_matrix.h"

#include <stdlib.h>
#include <string.h>

#define N 4

/* F(u) = A u + c (u^3 componentwise) - b, in units s: u = s v with v the
 * problem in unit units (F scales with s too: F_s(u) = s F_1(u / s)). */
typedef struct problem {
  double A[N][N], b[N], c, s;
  double J[N][N]; /* the matrix set up, LU in place without pivoting (A is diagonally dominant) */
  int exact;      /* setup: 1 exact Jacobian; 0 the scaled identity 1/scale_bad */
  double scale_bad;
  int bad_until;  /* setups before this count are the poor one */
  int setups, residuals, failed, fail_above; /* the residual fails where some |u / s| > fail_above (0: never) */
  int setup_fails;
  double upd[64]; /* |du| of each solve */
  int nupd;
} problem;

static void problem_init(problem *p, double c, double s) {
  memset(p, 0, sizeof *p);
  const double A[N][N] = {{4.0, 1.0, 0.5, 0.0},
                          {1.0, 3.5, -0.7, 0.2},
                          {0.5, -0.7, 5.0, 1.1},
                          {0.0, 0.2, 1.1, 2.385}};
  memcpy(p->A, A, sizeof A);
  const double b[N] = {1.0, -2.0, 0.5, 3.0};
  for (int i = 0; i < N; i++) p->b[i] = s * b[i];
  p->c = c;
  p->s = s;
  p->exact = 1;
}

static ms_status residual(void *ctx, const double *u, double *r) {
  problem *p = ctx;
  p->residuals++;
  for (int i = 0; i < N; i++)
    if (p->fail_above && fabs(u[i] / p->s) > p->fail_above) {
      p->failed++;
      return MS_ERR_UNSTABLE;
    }
  for (int i = 0; i < N; i++) {
    double acc = 0;
    for (int j = 0; j < N; j++) acc += p->A[i][j] * u[j];
    double v = u[i] / p->s;
    r[i] = acc + p->s * p->c * v * v * v - p->b[i];
  }
  return MS_OK;
}

static ms_status setup(void *ctx, const double *u, int rebuild) {
  problem *p = ctx;
  (void)rebuild;
  if (p->setup_fails) return MS_ERR_LINALG;
  int poor = p->setups < p->bad_until || !p->exact;
  p->setups++;
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++) {
      double v = u[i] / p->s;
      p->J[i][j] = poor ? (i == j) / p->scale_bad : p->A[i][j] + (i == j) * 3 * p->c * v * v;
    }
  for (int k = 0; k < N; k++) /* LU, no pivoting */
    for (int i = k + 1; i < N; i++) {
      p->J[i][k] /= p->J[k][k];
      for (int j = k + 1; j < N; j++) p->J[i][j] -= p->J[i][k] * p->J[k][j];
    }
  return MS_OK;
}

static void solve(void *ctx, const double *r, double *du) {
  problem *p = ctx;
  double y[N];
  for (int i = 0; i < N; i++) {
    y[i] = r[i];
    for (int j = 0; j < i; j++) y[i] -= p->J[i][j] * y[j];
  }
  for (int i = N - 1; i >= 0; i--) {
    du[i] = y[i];
    for (int j = i + 1; j < N; j++) du[i] -= p->J[i][j] * du[j];
    du[i] /= p->J[i][i];
  }
  double m = 0;
  for (int i = 0; i < N; i++) m = fmax(m, fabs(du[i]) / p->s);
  if (p->nupd < 64) p->upd[p->nupd++] = m;
}

static ms__newton *make(double s) {
  double unit[N];
  for (int i = 0; i < N; i++) unit[i] = s;
  ms__newton *nw = NULL;
  assert_status(ms__newton_create(N, unit, &nw), MS_OK);
  return nw;
}

static double res_max(problem *p, const double *u) {
  double r[N], m = 0;
  residual(p, u, r);
  for (int i = 0; i < N; i++) m = fmax(m, fabs(r[i]) / p->s);
  return m;
}

/* A linear system with its exact matrix: one update solves it, to the
 * round-off of a 4 x 4 LU (cond(A) < 10: 1e-14 of |b|); the second is then
 * below tol and ends the iteration. */
static void test_linear_one_step(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.0, 1.0);
  ms__newton *nw = make(1.0);
  const ms__newton_params np = {1e-10, 10, 3, 0.5};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double u[N] = {0, 0, 0, 0};
  assert_status(ms__newton_solve(nw, &np, &sys, u), MS_OK);
  assert_true(res_max(&p, u) <= 1e-14 * 3.0);
  assert_int_equal(ms__newton_iterations(nw), 2);
  assert_int_equal(ms__newton_rebuilds(nw), 0);
  assert_int_equal(p.setups, 1);
  ms__newton_destroy(nw);
}

/* The exact matrix set up at every iterate (max_iter = 1 forces a rebuild
 * after each update): Newton's own quadratic convergence,
 * |du_{k+1}| <= C |du_k|^2 with C = |J^-1| |F''| / 2 <= 0.5 x 6 c |u| /
 * min eig(A) < 3 here; asserted with C = 10 until round-off (1e-13). */
static void test_quadratic_with_exact_matrix(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.8, 1.0);
  ms__newton *nw = make(1.0);
  const ms__newton_params np = {1e-14, 1, 20, 0.5};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double u[N] = {0, 0, 0, 0};
  assert_status(ms__newton_solve(nw, &np, &sys, u), MS_OK);
  assert_true(p.nupd >= 3 && p.nupd <= 8);
  int checked = 0;
  for (int k = 0; k + 1 < p.nupd; k++)
    if (p.upd[k + 1] > 1e-13) {
      assert_true(p.upd[k + 1] <= 10 * p.upd[k] * p.upd[k]);
      checked++;
    }
  assert_true(checked >= 2);
  assert_true(res_max(&p, u) <= 1e-13);
  ms__newton_destroy(nw);
}

/* One matrix, set up at the start u0 (the modified iteration): the error
 * contracts by about |J(u0)^-1 (J(u*) - J(u0))| ~ 6 c |u*| |u* - u0| / eig,
 * linear in the distance of the start. Starting four times closer makes the
 * first contraction ratio about four times smaller (asserted: at least 2.5
 * times, the ratio's own next-order terms being a fraction of it). */
static void test_modified_rate_falls_with_distance(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.3, 1.0);
  ms__newton *nw = make(1.0);
  const ms__newton_params full = {1e-14, 1, 20, 0.5}, np = {1e-14, 50, 0, 0.99};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double sol[N] = {0, 0, 0, 0};
  assert_status(ms__newton_solve(nw, &full, &sys, sol), MS_OK);
  double ratio[2];
  for (int k = 0; k < 2; k++) {
    double d = k == 0 ? 0.2 : 0.05, u[N];
    for (int i = 0; i < N; i++) u[i] = sol[i] + d * (i % 2 ? 1 : -1);
    p.nupd = 0;
    assert_status(ms__newton_solve(nw, &np, &sys, u), MS_OK);
    assert_int_equal(ms__newton_rebuilds(nw), 0);
    assert_true(p.nupd >= 3);
    ratio[k] = p.upd[2] / p.upd[1];
  }
  assert_true(ratio[1] <= ratio[0] / 2.5);
  ms__newton_destroy(nw);
}

/* A poor first matrix (200 times the identity, where the exact one is ~ 4:
 * updates 50 times too short, so every iteration shrinks the error by only
 * 2 %) stalls (stall factor 0.5); the rebuild gets the exact one, and the
 * iteration converges. */
static void test_stall_rebuilds(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.3, 1.0);
  ms__newton *nw = make(1.0);
  const ms__newton_params full = {1e-14, 1, 20, 0.5}, np = {1e-12, 10, 3, 0.5};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double u[N] = {0, 0, 0, 0};
  assert_status(ms__newton_solve(nw, &full, &sys, u), MS_OK);
  double sol[N];
  memcpy(sol, u, sizeof u);
  /* from near the solution, where the exact matrix needs no rebuild */
  for (int i = 0; i < N; i++) u[i] += 0.05;
  p.setups = 0;
  p.bad_until = 1;
  p.scale_bad = 0.005;
  assert_status(ms__newton_solve(nw, &np, &sys, u), MS_OK);
  assert_int_equal(ms__newton_rebuilds(nw), 1);
  assert_int_equal(p.setups, 2);
  for (int i = 0; i < N; i++) assert_close(u[i], sol[i], 0, 1e-11);
  ms__newton_destroy(nw);
}

/* A matrix of the wrong sign: every update points uphill, no line-search
 * step lowers |F|, each failure rebuilds, and after the allowed rebuilds
 * the iteration gives up with MS_ERR_NOCONV (never a false success). */
static void test_wrong_matrix_refused(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.3, 1.0);
  p.exact = 0;
  p.scale_bad = -1.0;
  ms__newton *nw = make(1.0);
  const ms__newton_params np = {1e-12, 10, 3, 0.5};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double u[N] = {0, 0, 0, 0};
  assert_status(ms__newton_solve(nw, &np, &sys, u), MS_ERR_NOCONV);
  assert_int_equal(ms__newton_rebuilds(nw), 3);
  assert_int_equal(p.setups, 4);
  ms__newton_destroy(nw);
}

/* A first matrix that makes the updates too long (twice the identity,
 * where the exact one is ~ 12 at the start) sends the full update to |u| > 3,
 * where the residual fails: the line search takes that as a rejected try,
 * halves, and the iteration converges to the solution from the good start
 * (to tol 1e-12: 1e-11). A failing setup is passed on. */
static void test_failures(void **state) {
  (void)state;
  problem p;
  problem_init(&p, 0.3, 1.0);
  ms__newton *nw = make(1.0);
  const ms__newton_params np = {1e-12, 10, 3, 0.5};
  const ms__newton_sys sys = {&p, residual, setup, solve};
  double sol[N] = {0, 0, 0, 0}, u[N];
  assert_status(ms__newton_solve(nw, &np, &sys, sol), MS_OK);
  const double start[N] = {2.9, -2.9, 2.9, -2.9};
  memcpy(u, start, sizeof u);
  problem q;
  problem_init(&q, 0.3, 1.0);
  q.bad_until = 1;
  q.scale_bad = 0.5;
  q.fail_above = 3;
  const ms__newton_sys sq = {&q, residual, setup, solve};
  assert_status(ms__newton_solve(nw, &np, &sq, u), MS_OK);
  assert_true(q.failed >= 1);
  for (int i = 0; i < N; i++) assert_close(u[i], sol[i], 0, 1e-11);
  q.setup_fails = 1;
  memcpy(u, start, sizeof u);
  assert_status(ms__newton_solve(nw, &np, &sq, u), MS_ERR_LINALG);
  ms__newton_destroy(nw);
}

/* The same problem in units 1024 times larger (u = 1024 v, a power of two:
 * every operation scales exactly) takes the same iterations and gives the
 * scaled solution bit for bit: the norms are in the problem's units. */
static void test_units(void **state) {
  (void)state;
  double sol[2][N];
  int iters[2];
  for (int k = 0; k < 2; k++) {
    double s = k ? 1024.0 : 1.0;
    problem p;
    problem_init(&p, 0.3, s);
    ms__newton *nw = make(s);
    const ms__newton_params np = {1e-12, 10, 3, 0.5};
    const ms__newton_sys sys = {&p, residual, setup, solve};
    double u[N] = {0.1 * s, 0, 0, 0};
    assert_status(ms__newton_solve(nw, &np, &sys, u), MS_OK);
    for (int i = 0; i < N; i++) sol[k][i] = u[i] / s;
    iters[k] = ms__newton_iterations(nw);
    ms__newton_destroy(nw);
  }
  assert_int_equal(iters[0], iters[1]);
  assert_memory_equal(sol[0], sol[1], sizeof sol[0]);
}

/* The dense Newton matrix of a scene of two "swimmers" (2 and 3 particles):
 * J = I - ch M K with K block diagonal, solved in double against a direct
 * Gaussian elimination of the same J (cond(J) < 50: 1e-12 of |du|), and in
 * single precision to the single-precision round-off (cond x 6e-8 x 30:
 * 1e-4 of |du|). The units of the unknowns (radius 2.385 for positions)
 * change what is factorised, not the solution. */
static void test_newton_matrix(void **state) {
  (void)state;
  enum { NP = 5, ND = 30 };
  double radius[NP] = {2.385, 2.385, 2.385, 2.385, 2.385}, chi[NP] = {0};
  int group[NP] = {0, 0, 1, 1, 1};
  size_t first[3] = {0, 2, 5};
  ms__link links[3] = {{0, 1, 0.2, 1, 1}, {2, 3, 0.2, 1, 1}, {3, 4, 0.2, 1, 1}};
  double penalty[3] = {10, 10, 10};
  ms__scene sc = {NP, 3, 2, radius, chi, group, first, links};
  double unit[ND];
  for (int i = 0; i < ND; i++) unit[i] = i % 6 < 3 ? 2.385 : 1.0;
  ms_rng g = {31};
  double pos[3 * NP], axes[9 * NP];
  for (int i = 0; i < NP; i++) {
    for (int k = 0; k < 3; k++) pos[3 * i + k] = 5.0 * i + ms_rng_range(&g, -0.1, 0.1);
    const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(axes + 9 * i, id, sizeof id);
  }
  ms__jacobian *K = NULL;
  assert_status(ms__jacobian_create(&sc, penalty, NULL, NULL, &K), MS_OK);
  ms__jacobian_links(K, pos, axes);
  /* a symmetric positive definite "mobility" */
  double *M = malloc(ND * ND * sizeof(double)), *Kd = malloc(ND * ND * sizeof(double));
  double *J = malloc(ND * ND * sizeof(double));
  float *Mf = malloc(ND * ND * sizeof(float));
  for (int c = 0; c < ND; c++)
    for (int r = 0; r <= c; r++) {
      double v = (r == c ? 1.0 : 0.0) + 0.05 * ms_rng_range(&g, -1, 1);
      M[c * ND + r] = M[r * ND + c] = v;
    }
  for (int k = 0; k < ND * ND; k++) Mf[k] = (float)M[k];
  ms__jacobian_dense(K, Kd);
  double kmax = 0;
  for (int k = 0; k < ND * ND; k++) kmax = fmax(kmax, fabs(Kd[k]));
  const double ch = 1.0 / kmax; /* |ch M K| ~ 1: a matrix far from I */
  for (int c = 0; c < ND; c++)
    for (int r = 0; r < ND; r++) {
      double acc = 0;
      for (int k = 0; k < ND; k++) acc += M[k * ND + r] * Kd[c * ND + k];
      J[c * ND + r] = (r == c) - ch * acc;
    }
  double rhs[ND], want[ND], A[ND][ND + 1];
  for (int i = 0; i < ND; i++) rhs[i] = ms_rng_range(&g, -1, 1);
  for (int r = 0; r < ND; r++) {
    for (int c = 0; c < ND; c++) A[r][c] = J[c * ND + r];
    A[r][ND] = rhs[r];
  }
  for (int k = 0; k < ND; k++) { /* Gaussian elimination with partial pivoting */
    int piv = k;
    for (int r = k + 1; r < ND; r++)
      if (fabs(A[r][k]) > fabs(A[piv][k])) piv = r;
    for (int c = 0; c <= ND; c++) {
      double t = A[k][c];
      A[k][c] = A[piv][c];
      A[piv][c] = t;
    }
    for (int r = k + 1; r < ND; r++) {
      double f = A[r][k] / A[k][k];
      for (int c = k; c <= ND; c++) A[r][c] -= f * A[k][c];
    }
  }
  for (int r = ND - 1; r >= 0; r--) {
    double acc = A[r][ND];
    for (int c = r + 1; c < ND; c++) acc -= A[r][c] * want[c];
    want[r] = acc / A[r][r];
  }
  double wmax = 0;
  for (int i = 0; i < ND; i++) wmax = fmax(wmax, fabs(want[i]));
  ms__newton_matrix *nm = NULL;
  assert_status(ms__newton_matrix_create(&sc, unit, &nm), MS_OK);
  char msg[MS_MSG_LEN];
  double du[ND];
  assert_status(ms__newton_matrix_factor(nm, NULL, M, K, ch, msg), MS_OK);
  ms__newton_matrix_solve(nm, rhs, du);
  for (int i = 0; i < ND; i++) assert_close(du[i], want[i], 0, 1e-12 * wmax);
  assert_status(ms__newton_matrix_factor(nm, Mf, NULL, K, ch, msg), MS_OK);
  ms__newton_matrix_solve(nm, rhs, du);
  for (int i = 0; i < ND; i++) assert_close(du[i], want[i], 0, 1e-4 * wmax);
  ms__newton_matrix_destroy(nm);
  ms__jacobian_destroy(K);
  free(M);
  free(Kd);
  free(J);
  free(Mf);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_linear_one_step),
      cmocka_unit_test(test_quadratic_with_exact_matrix),
      cmocka_unit_test(test_modified_rate_falls_with_distance),
      cmocka_unit_test(test_stall_rebuilds),
      cmocka_unit_test(test_wrong_matrix_refused),
      cmocka_unit_test(test_failures),
      cmocka_unit_test(test_units),
      cmocka_unit_test(test_newton_matrix),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
