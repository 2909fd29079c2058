/* The stepper's mobility object (lib/mobility.h), each implementation
 * against the fluid it was made for: the dense matrix of
 * ms__fluid_mobility_matrix and ms_fluid_solve. Also the rule of use:
 * nothing applies before a freeze, a failed freeze leaves nothing frozen,
 * and solves of the fluid do not disturb a freeze. */
#include "ms_test.h"

#include "fluid_internal.h"
#include "mobility.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

/* Two default swimmers 20 radii apart, bent by random shifts of 0.2 radii
 * (32 particles), or one alone. */
typedef struct scene {
  ms_swimmer *s[2];
  size_t nsw, n;
  double *pos;
} scene;

static void scene_make(scene *c, size_t nsw) {
  ms_swimmer_params sp;
  ms_swimmer_params_default(&sp);
  c->nsw = nsw;
  c->n = 0;
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (size_t k = 0; k < nsw; k++) {
    const double centre[3] = {0, 0, 20.0 * (double)k};
    assert_status(ms_swimmer_create(&sp, &c->s[k]), MS_OK);
    assert_status(ms_swimmer_place(c->s[k], centre, id), MS_OK);
    c->n += ms_swimmer_n_particles(c->s[k]);
  }
  c->pos = malloc(3 * c->n * sizeof(double));
  size_t off = 0;
  for (size_t k = 0; k < nsw; k++) {
    size_t m = ms_swimmer_n_particles(c->s[k]);
    assert_status(ms_swimmer_get_positions(c->s[k], c->pos + off, 3 * m), MS_OK);
    off += 3 * m;
  }
  ms_rng g = {77};
  for (size_t k = 0; k < 3 * c->n; k++) c->pos[k] += ms_rng_range(&g, -0.2, 0.2);
}

static void scene_free(scene *c) {
  for (size_t k = 0; k < c->nsw; k++) ms_swimmer_destroy(c->s[k]);
  free(c->pos);
}

static void rand_vec(ms_rng *g, size_t m, double *v) {
  for (size_t k = 0; k < m; k++) v[k] = ms_rng_range(g, -1, 1);
}

/* max_r |(M x)_r - y_r| / max_r |(M x)_r|, M x summed in plain order. */
static double rel_apply_error(const double *M, size_t m, const double *x, const double *y) {
  double ref = 0.0, diff = 0.0;
  for (size_t r = 0; r < m; r++) {
    double acc = 0.0;
    for (size_t c = 0; c < m; c++) acc += M[r + m * c] * x[c];
    ref = fmax(ref, fabs(acc));
    diff = fmax(diff, fabs(acc - y[r]));
  }
  return diff / ref;
}

static double max_abs(const double *v, size_t m) {
  double b = 0.0;
  for (size_t k = 0; k < m; k++) b = fmax(b, fabs(v[k]));
  return b;
}

/* The split unbounded full-level mobility against the dense matrix.
 * Tolerances:
 *  - apply is the same algebra as M x in another order: round-off of the
 *    Cholesky solve, cond(M_SS) 5n u ~ 1e-13 for the Jacobi-scaled stresslet
 *    matrix of separated particles (cond ~ 10): 1e-12 of |M x|;
 *  - matrix_double runs the same operations as ms__fluid_mobility_matrix on
 *    the same data: the same bits, and apply is then that matrix's product;
 *  - matrix_single rounds to single (u = 6e-8) and sums 5n = 160 terms per
 *    entry: 5n u ~ 1e-5 of the largest entry at most (the stepper's Newton
 *    matrix needs ~1e-3), where a double-precision error would be 1e-13. */
static void test_split(void **state) {
  (void)state;
  scene c;
  scene_make(&c, 2);
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create_for_swimmers(&p, c.s, 2, &f), MS_OK);
  const size_t n = c.n, m = 6 * n;
  double *M = malloc(m * m * sizeof(double)), *x = malloc(m * sizeof(double));
  double *y = malloc(m * sizeof(double)), *y2 = malloc(m * sizeof(double));
  assert_status(ms__fluid_mobility_matrix(f, c.pos, M), MS_OK);
  ms__mobility *mob = NULL;
  char msg[MS_MSG_LEN];
  assert_status(ms__mobility_create(f, &mob, msg), MS_OK);
  assert_non_null(strstr(mob->ops->name, "split"));
  ms_rng g = {5};
  rand_vec(&g, m, x);
  assert_status(ms__mobility_apply(mob, x, y), MS_ERR_STATE); /* nothing frozen */
  assert_non_null(strstr(ms__mobility_error(mob), "nothing frozen"));
  assert_status(ms__mobility_freeze(mob, c.pos), MS_OK);
  for (int trial = 0; trial < 3; trial++) {
    rand_vec(&g, m, x);
    assert_status(ms__mobility_apply(mob, x, y), MS_OK);
    assert_true(rel_apply_error(M, m, x, y) <= 1e-12);
  }
  /* a solve of the fluid in between changes nothing of the freeze */
  double *V = malloc(3 * n * sizeof(double)), *O = malloc(3 * n * sizeof(double));
  assert_status(ms_fluid_solve(f, c.pos, x, x + 3 * n, V, O), MS_OK);
  assert_status(ms__mobility_apply(mob, x, y2), MS_OK);
  assert_memory_equal(y, y2, m * sizeof(double));
  const float *Mf = NULL;
  assert_status(ms__mobility_matrix_single(mob, &Mf), MS_OK);
  double big = max_abs(M, m * m), worst = 0.0;
  for (size_t k = 0; k < m * m; k++) worst = fmax(worst, fabs((double)Mf[k] - M[k]));
  assert_true(worst <= 1e-5 * big);
  const double *Md = NULL;
  assert_status(ms__mobility_matrix_double(mob, &Md), MS_OK);
  assert_memory_equal(Md, M, m * m * sizeof(double));
  /* now apply is the whole matrix's product (dgemv: round-off of 6n terms) */
  assert_status(ms__mobility_apply(mob, x, y), MS_OK);
  assert_true(rel_apply_error(M, m, x, y) <= 1e-13);
  /* a non-finite configuration: refused, and nothing stays frozen */
  c.pos[4] = NAN;
  assert_status(ms__mobility_freeze(mob, c.pos), MS_ERR_NONFINITE);
  assert_non_null(strstr(ms__mobility_error(mob), "particle 1"));
  assert_status(ms__mobility_apply(mob, x, y), MS_ERR_STATE);
  assert_status(ms__mobility_matrix_double(mob, &Md), MS_ERR_STATE);
  /* coincident centres: the stresslet factorisation fails */
  c.pos[4] = c.pos[1];
  memcpy(c.pos + 3, c.pos, 3 * sizeof(double));
  assert_status(ms__mobility_freeze(mob, c.pos), MS_ERR_LINALG);
  assert_status(ms__mobility_matrix_single(mob, &Mf), MS_ERR_STATE);
  ms__mobility_destroy(mob);
  ms_fluid_destroy(f);
  free(M);
  free(x);
  free(y);
  free(y2);
  free(V);
  free(O);
  scene_free(&c);
}

/* The dense implementation: the matrix of ms__fluid_mobility_matrix itself
 * (the same bits) at TORQUES, and from unit solves at the full level above
 * dense_max, where apply must match a solve to the stresslet tolerance
 * (1e-10 relative residual of M_SS s = b, cond(M_SS) ~ 10: 1e-9 of |V|). */
static void test_dense(void **state) {
  (void)state;
  scene c;
  scene_make(&c, 1);
  const size_t n = c.n, m = 6 * n;
  double *M = malloc(m * m * sizeof(double)), *x = malloc(m * sizeof(double));
  double *y = malloc(m * sizeof(double)), *V = malloc(3 * n * sizeof(double));
  double *O = malloc(3 * n * sizeof(double)), *F = malloc(3 * n * sizeof(double));
  double *T = malloc(3 * n * sizeof(double));
  ms_rng g = {9};
  for (int k = 0; k < 2; k++) {
    ms_fluid_params p;
    ms_fluid_params_default(&p);
    p.level = k == 0 ? MS_FCM_TORQUES : MS_FCM_FULL;
    p.dense_max = 0;
    ms_fluid *f = NULL;
    assert_status(ms_fluid_create_for_swimmers(&p, c.s, 1, &f), MS_OK);
    ms__mobility *mob = NULL;
    assert_status(ms__mobility_create(f, &mob, NULL), MS_OK);
    assert_string_equal(mob->ops->name, "dense");
    assert_status(ms__mobility_freeze(mob, c.pos), MS_OK);
    assert_status(ms__fluid_mobility_matrix(f, c.pos, M), MS_OK);
    const double *Md = NULL;
    const float *Mf = NULL;
    assert_status(ms__mobility_matrix_double(mob, &Md), MS_OK);
    if (k == 0) assert_memory_equal(Md, M, m * m * sizeof(double));
    assert_status(ms__mobility_matrix_single(mob, &Mf), MS_OK);
    for (size_t q = 0; q < m * m; q++) assert_true(Mf[q] == (float)Md[q]);
    rand_vec(&g, m, x);
    assert_status(ms__mobility_apply(mob, x, y), MS_OK);
    for (size_t i = 0; i < n; i++)
      for (int d = 0; d < 3; d++) {
        F[3 * i + d] = x[6 * i + d];
        T[3 * i + d] = x[6 * i + 3 + d];
      }
    assert_status(ms_fluid_solve(f, c.pos, F, T, V, O), MS_OK);
    double vmax = fmax(max_abs(V, 3 * n), max_abs(O, 3 * n)), diff = 0.0;
    for (size_t i = 0; i < n; i++)
      for (int d = 0; d < 3; d++)
        diff = fmax(diff, fmax(fabs(y[6 * i + d] - V[3 * i + d]), fabs(y[6 * i + 3 + d] - O[3 * i + d])));
    assert_true(diff <= (k == 0 ? 1e-13 : 1e-9) * vmax);
    ms__mobility_destroy(mob);
    ms_fluid_destroy(f);
  }
  free(M);
  free(x);
  free(y);
  free(V);
  free(O);
  free(F);
  free(T);
  scene_free(&c);
}

/* The matrix-free implementation on the periodic fluid: apply is its solve
 * (at TORQUES, no iteration: the same bits), the matrix forms above
 * dense_max (0 here) are the unbounded fluid's at the same configuration
 * (the same bits as that fluid's matrix; up to dense_max they carry the
 * images' correction, tests/test_periodic_step.c). */
static void test_solve(void **state) {
  (void)state;
  scene c;
  scene_make(&c, 1);
  const size_t n = c.n, m = 6 * n;
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.level = MS_FCM_TORQUES;
  p.backend = MS_FLUID_PERIODIC;
  p.box[0] = p.box[1] = p.box[2] = 40.0;
  p.grid_tol = 0.1; /* a coarse grid: this compares bits, not accuracy */
  p.dense_max = 0;
  ms_fluid *f = NULL, *u = NULL;
  assert_status(ms_fluid_create_for_swimmers(&p, c.s, 1, &f), MS_OK);
  ms_fluid_params_default(&p);
  p.level = MS_FCM_TORQUES;
  assert_status(ms_fluid_create_for_swimmers(&p, c.s, 1, &u), MS_OK);
  ms__mobility *mob = NULL;
  assert_status(ms__mobility_create(f, &mob, NULL), MS_OK);
  assert_non_null(strstr(mob->ops->name, "matrix-free"));
  double *M = malloc(m * m * sizeof(double)), *x = malloc(m * sizeof(double));
  double *y = malloc(m * sizeof(double)), *V = malloc(3 * n * sizeof(double));
  double *O = malloc(3 * n * sizeof(double)), *F = malloc(3 * n * sizeof(double));
  double *T = malloc(3 * n * sizeof(double));
  ms_rng g = {11};
  rand_vec(&g, m, x);
  assert_status(ms__mobility_apply(mob, x, y), MS_ERR_STATE);
  assert_status(ms__mobility_freeze(mob, c.pos), MS_OK);
  assert_status(ms__mobility_apply(mob, x, y), MS_OK);
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      F[3 * i + d] = x[6 * i + d];
      T[3 * i + d] = x[6 * i + 3 + d];
    }
  assert_status(ms_fluid_solve(f, c.pos, F, T, V, O), MS_OK);
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      assert_true(y[6 * i + d] == V[3 * i + d]);
      assert_true(y[6 * i + 3 + d] == O[3 * i + d]);
    }
  assert_status(ms__fluid_mobility_matrix(u, c.pos, M), MS_OK);
  const double *Md = NULL;
  assert_status(ms__mobility_matrix_double(mob, &Md), MS_OK);
  assert_memory_equal(Md, M, m * m * sizeof(double));
  /* a failed solve (non-finite force) is the vector's: the freeze stays */
  x[7] = INFINITY;
  assert_status(ms__mobility_apply(mob, x, y), MS_ERR_NONFINITE);
  assert_non_null(strstr(ms__mobility_error(mob), "fluid solve"));
  x[7] = 0.5;
  assert_status(ms__mobility_apply(mob, x, y), MS_OK);
  ms__mobility_destroy(mob);
  ms_fluid_destroy(f);
  ms_fluid_destroy(u);
  free(M);
  free(x);
  free(y);
  free(V);
  free(O);
  free(F);
  free(T);
  scene_free(&c);
}

static void test_create_errors(void **state) {
  (void)state;
  ms__mobility *mob = (ms__mobility *)&mob;
  char msg[MS_MSG_LEN] = "";
  assert_status(ms__mobility_create(NULL, &mob, msg), MS_ERR_NULL);
  assert_null(mob);
  assert_non_null(strstr(msg, "fluid"));
  assert_status(ms__mobility_create(NULL, NULL, msg), MS_ERR_NULL);
  ms__mobility_destroy(NULL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_split),
      cmocka_unit_test(test_dense),
      cmocka_unit_test(test_solve),
      cmocka_unit_test(test_create_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
