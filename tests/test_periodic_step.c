/* Periodic time stepping (docs/fcm_periodic.md, "Time stepping"): the
 * Newton matrix of the periodic mobility is the unbounded one plus the
 * images' correction from Ewald unit solves (lib/mobility_image.c), the
 * residual the periodic fluid's own solve. Checked here: the matrix is the
 * periodic one where the correction is fresh; it is refreshed as its rule
 * says; a swimmer stepped in the Ewald box follows the spectral box's run;
 * and the images' effect on its velocity falls like L^-3 with the box. */
#include "fixture.h"
#include "fluid_internal.h"
#include "mobility.h"
#include "ms_test.h"

#include <stdlib.h>
#include <string.h>

/* Short swimmers (6 beads, sphere of radius 2; one, or two side by side
 * half a filament length apart across the beat's plane) past the straight
 * start's initial layer in the unbounded fluid: their positions and axes,
 * for the periodic runs to start from. */
typedef struct start {
  tf_scene s;
  size_t ns, np; /* swimmers; particles in all */
  double *pos, *axes;
  double t0;
} start;

static void start_make(start *a, ms_fcm_level level, size_t ns) {
  tf_spec sp;
  tf_spec_default(&sp);
  sp.d.n_beads = 6;
  sp.fluid.level = level;
  tf_scene tmp; /* for the period and the length */
  char msg[256];
  assert_status(tf_scene_make(&sp, &tmp, msg, sizeof msg), MS_OK);
  double T = tmp.T, L = tmp.L;
  tf_scene_free(&tmp);
  sp.n_swimmers = ns;
  sp.t_pre = 0.25 * T;
  if (ns == 2) sp.centre[1][2] = 0.5 * L;
  assert_status(tf_scene_make(&sp, &a->s, msg, sizeof msg), MS_OK);
  a->ns = ns;
  a->np = ns * a->s.np;
  a->pos = malloc(3 * a->np * sizeof(double));
  a->axes = malloc(9 * a->np * sizeof(double));
  for (size_t k = 0; k < ns; k++) {
    const size_t m = a->s.np;
    assert_status(ms_swimmer_get_positions(a->s.sw[k], a->pos + 3 * m * k, 3 * m), MS_OK);
    assert_status(ms_swimmer_get_axes(a->s.sw[k], a->axes + 9 * m * k, 9 * m), MS_OK);
  }
  a->t0 = ms_stepper_time(a->s.st);
}

static void start_free(start *a) {
  tf_scene_free(&a->s);
  free(a->pos);
  free(a->axes);
}

/* A fluid for the start's swimmer: backend b (box and grid_tol unused
 * when unbounded). */
static ms_fluid *make_fluid(const start *a, ms_fluid_backend b, ms_fcm_level level, double box,
                            double grid_tol) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = b;
  p.level = level;
  if (b != MS_FLUID_UNBOUNDED) {
    p.box[0] = p.box[1] = p.box[2] = box;
    p.grid_tol = grid_tol;
  }
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create_for_swimmers(&p, a->s.sw, a->ns, &f), MS_OK);
  return f;
}

/* The largest |A - B| entry relative to its block's self term (radius of
 * the row's particle; the swimmer's beads are the smallest particles). */
static double worst_rel(size_t n, const double *radii, const double *A, const double *B) {
  const size_t lu = 6 * n;
  double w = 0;
  for (size_t c = 0; c < lu; c++)
    for (size_t r = 0; r < lu; r++) {
      double ar = radii[r / 6], ac = radii[c / 6];
      double sr = r % 6 < 3 ? sqrt(6 * M_PI * ar) : sqrt(8 * M_PI * ar * ar * ar);
      double sc = c % 6 < 3 ? sqrt(6 * M_PI * ac) : sqrt(8 * M_PI * ac * ac * ac);
      double e = fabs(A[r + lu * c] - B[r + lu * c]) * sr * sc;
      if (e > w) w = e;
    }
  return w;
}

/* The Ewald fluid's stepping mobility: matrix-free, with the image-corrected
 * Newton matrix. At a refresh its matrix is the periodic one (M_unbounded +
 * (M_periodic - M_unbounded): round-off); a translation of the whole
 * swimmer refreshes nothing (C depends on relative positions only) and the
 * matrix stays the periodic one to the grid tolerance; a small deformation
 * below the first step (a tenth of a radius) keeps C, a larger one
 * refreshes it. */
static void test_image_matrix(void **state) {
  (void)state;
  start a;
  start_make(&a, MS_FCM_TORQUES, 1);
  const size_t n = a.s.np, lu = 6 * n;
  const double gt = 1e-3;
  ms_fluid *f = make_fluid(&a, MS_FLUID_PERIODIC_EWALD, MS_FCM_TORQUES, 2 * a.s.L, gt);
  const double *radii = ms__fluid_radii(f);
  ms__mobility *mob = NULL;
  assert_status(ms__mobility_create(f, &mob, NULL), MS_OK);
  assert_non_null(strstr(mob->ops->name, "matrix-free"));
  double *Mp = malloc(lu * lu * sizeof(double)), *x = malloc(3 * n * sizeof(double));
  const double *M = NULL;
  ms__image_stats stats;
  assert_status(ms__mobility_freeze(mob, a.pos), MS_OK);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  assert_status(ms__fluid_mobility_matrix(f, a.pos, Mp), MS_OK);
  /* M_unb + (M_per - M_unb): a few ulps of the largest entries (self
   * terms of order 1 in these units) */
  double e0 = worst_rel(n, radii, M, Mp);
  test_note("fresh: %.3g\n", e0);
  assert_true(e0 < 1e-12);
  /* a translation: no refresh, the periodic matrix to 2 grid_tol (both
   * the translated and the original solves err by up to grid_tol) */
  for (size_t k = 0; k < 3 * n; k++) x[k] = a.pos[k] + (k % 3 == 0 ? 0.37 : 0.11) * a.s.L;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  assert_status(ms__fluid_mobility_matrix(f, x, Mp), MS_OK);
  double e1 = worst_rel(n, radii, M, Mp);
  test_note("translated: %.3g\n", e1);
  assert_true(e1 < 2 * gt);
  /* a bead moved by 0.3 radius (beyond the first step): refreshed, the
   * matrix fresh again */
  memcpy(x, a.pos, 3 * n * sizeof(double));
  x[1] += 0.3;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  assert_status(ms__fluid_mobility_matrix(f, x, Mp), MS_OK);
  double e2 = worst_rel(n, radii, M, Mp);
  assert_true(e2 < 1e-12);
  ms__mobility_destroy(mob);
  /* the rule's counters, on the image mobility itself (f borrowed) */
  ms_fluid *u = make_fluid(&a, MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, 0, 0);
  assert_status(ms__mobility_image_create(f, 0, u, 1e-2, &mob), MS_OK);
  assert_status(ms__mobility_freeze(mob, a.pos), MS_OK);
  for (size_t k = 0; k < 3 * n; k++) x[k] = a.pos[k] + 0.37 * a.s.L;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  ms__mobility_image_stats(mob, &stats);
  assert_int_equal(stats.refreshes, 1);
  memcpy(x, a.pos, 3 * n * sizeof(double));
  x[1] += 0.05;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  ms__mobility_image_stats(mob, &stats);
  assert_int_equal(stats.refreshes, 1);
  x[1] += 0.25;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  ms__mobility_image_stats(mob, &stats);
  assert_int_equal(stats.refreshes, 2);
  assert_int_equal(stats.freezes, 4);
  /* half as far again along the same line: not refreshed; the secant
   * through the two refreshes carries C to second order in the step, the
   * last C alone to first order only: the secant's matrix must be at least
   * twice as close to the periodic one (measured: nine times) */
  x[1] += 0.15;
  assert_status(ms__mobility_freeze(mob, x), MS_OK);
  ms__mobility_image_stats(mob, &stats);
  assert_int_equal(stats.refreshes, 2);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  assert_status(ms__fluid_mobility_matrix(f, x, Mp), MS_OK);
  double e_sec = worst_rel(n, radii, M, Mp);
  ms_fluid *u2 = make_fluid(&a, MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, 0, 0);
  double *Ma = malloc(lu * lu * sizeof(double)), *Mb = malloc(lu * lu * sizeof(double));
  assert_status(ms__fluid_mobility_matrix(u2, x, Ma), MS_OK);
  x[1] -= 0.15;
  assert_status(ms__fluid_mobility_matrix(u2, x, Mb), MS_OK);
  for (size_t k = 0; k < lu * lu; k++) Ma[k] -= Mb[k];
  assert_status(ms__fluid_mobility_matrix(f, x, Mb), MS_OK);
  for (size_t k = 0; k < lu * lu; k++) Ma[k] += Mb[k]; /* M_unb(x) + C(last refresh) */
  x[1] += 0.15;
  double e_lag = worst_rel(n, radii, Ma, Mp);
  test_note("secant %.3g, lagged %.3g\n", e_sec, e_lag);
  assert_true(e_sec < e_lag / 2);
  free(Ma);
  free(Mb);
  ms_fluid_destroy(u2);
  /* apply is the matrix */
  double *g = malloc(lu * sizeof(double)), *y = malloc(lu * sizeof(double));
  for (size_t k = 0; k < lu; k++) g[k] = k % 7 == 0 ? 1.0 : 0.0;
  assert_status(ms__mobility_apply(mob, g, y), MS_OK);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  for (size_t r = 0; r < lu; r++) {
    double s = 0;
    for (size_t c = 0; c < lu; c += 7) s += M[r + lu * c];
    assert_close(y[r], s, 1e-13, 1e-15);
  }
  ms__mobility_destroy(mob);
  ms_fluid_destroy(f);
  free(Mp);
  free(x);
  free(g);
  free(y);
  start_free(&a);
}

/* The spectral fluid's Newton matrix takes its correction from an Ewald
 * fluid of its box at 1e-3: the periodic matrix to that plus its own
 * grid_tol. */
static void test_spectral_newton_matrix(void **state) {
  (void)state;
  start a;
  start_make(&a, MS_FCM_TORQUES, 1);
  const size_t n = a.s.np, lu = 6 * n;
  const double gt = 1e-2;
  ms_fluid *f = make_fluid(&a, MS_FLUID_PERIODIC, MS_FCM_TORQUES, 2 * a.s.L, gt);
  ms__mobility *mob = NULL;
  assert_status(ms__mobility_create(f, &mob, NULL), MS_OK);
  double *Mp = malloc(lu * lu * sizeof(double));
  const double *M = NULL;
  assert_status(ms__mobility_freeze(mob, a.pos), MS_OK);
  assert_status(ms__mobility_matrix_double(mob, &M), MS_OK);
  assert_status(ms__fluid_mobility_matrix(f, a.pos, Mp), MS_OK);
  double e = worst_rel(n, ms__fluid_radii(f), M, Mp);
  test_note("spectral against its Newton matrix: %.3g\n", e);
  assert_true(e < gt + 1e-3);
  /* and far from the unbounded matrix: the images are several per cent */
  ms_fluid *u = make_fluid(&a, MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, 0, 0);
  double *Mu = malloc(lu * lu * sizeof(double));
  assert_status(ms__fluid_mobility_matrix(u, a.pos, Mu), MS_OK);
  double eu = worst_rel(n, ms__fluid_radii(f), Mu, Mp);
  test_note("spectral against the unbounded matrix: %.3g\n", eu);
  assert_true(eu > 10 * e);
  free(Mu);
  ms_fluid_destroy(u);
  ms__mobility_destroy(mob);
  free(Mp);
  ms_fluid_destroy(f);
  start_free(&a);
}


/* Steps the start's swimmer in fluid f (taken over) from t0 by dt_run with
 * the stepper's defaults (adaptive) or fixed steps of dt_fixed (> 0);
 * writes the final positions (3 np) and the last step's velocities. */
static void run_from(start *a, ms_fluid *f, double dt_run, double dt_fixed, double *pos,
                     double *vel) {
  const size_t m = a->s.np;
  for (size_t k = 0; k < a->ns; k++) {
    assert_status(ms_swimmer_set_positions(a->s.sw[k], a->pos + 3 * m * k, 3 * m), MS_OK);
    assert_status(ms_swimmer_set_axes(a->s.sw[k], a->axes + 9 * m * k, 9 * m), MS_OK);
  }
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.t0 = a->t0;
  if (dt_fixed > 0) {
    tp.tol = 0;
    tp.dt = dt_fixed;
  }
  ms_stepper *st = NULL;
  char msg[256];
  assert_status(ms_stepper_create_ex(&tp, a->s.sw, a->ns, a->s.field, f, &st, msg, sizeof msg),
                MS_OK);
  ms_status e = ms_stepper_advance(st, a->t0 + dt_run);
  if (e != MS_OK) test_note("%s\n", ms_stepper_last_error(st));
  assert_status(e, MS_OK);
  for (size_t k = 0; k < a->ns; k++)
    assert_status(ms_swimmer_get_positions(a->s.sw[k], pos + 3 * m * k, 3 * m), MS_OK);
  if (vel) assert_status(ms_stepper_last_velocities(st, vel, NULL, 3 * a->np), MS_OK);
  ms_stepper_destroy(st);
  ms_fluid_destroy(f);
}

static double max_dist(size_t np, const double *x, const double *y) {
  double w = 0;
  for (size_t i = 0; i < np; i++) {
    double d = 0;
    for (int k = 0; k < 3; k++) d += (x[3 * i + k] - y[3 * i + k]) * (x[3 * i + k] - y[3 * i + k]);
    if (sqrt(d) > w) w = sqrt(d);
  }
  return w;
}

/* A twentieth of a period in a box of two filament lengths, adaptive steps:
 * the Ewald fluid's run against the spectral fluid's from the same state,
 * both at grid_tol 1e-3. Each reproduces every mobility entry to grid_tol
 * of its self term; the images' correction of the nearest pairs is about
 * 2.84 a / box = 0.1 of the self term here, so each carries the images'
 * effect to about 1 %: the two runs must agree to 5 % of that effect (the
 * distance between the spectral and the unbounded runs, swimmer by
 * swimmer), which must itself be real (above 1 % of the distance moved),
 * so a stepper that dropped the images or stopped its Newton iteration
 * early would fail. */
static void compare_stepping(size_t ns) {
  start a;
  start_make(&a, MS_FCM_TORQUES, ns);
  const size_t np = a.np, m = a.s.np;
  const double gt = 1e-3, box = 2 * a.s.L, t = 0.05 * a.s.T;
  double *xe = malloc(3 * np * sizeof(double)), *xs = malloc(3 * np * sizeof(double));
  double *xu = malloc(3 * np * sizeof(double));
  ms_fluid *u = make_fluid(&a, MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, 0, 0);
  run_from(&a, make_fluid(&a, MS_FLUID_PERIODIC_EWALD, MS_FCM_TORQUES, box, gt), t, 0, xe, NULL);
  run_from(&a, make_fluid(&a, MS_FLUID_PERIODIC, MS_FCM_TORQUES, box, gt), t, 0, xs, NULL);
  run_from(&a, u, t, 0, xu, NULL);
  for (size_t k = 0; k < ns; k++) {
    const size_t o = 3 * m * k;
    double d_es = max_dist(m, xe + o, xs + o), d_su = max_dist(m, xs + o, xu + o);
    double d_0 = max_dist(m, xs + o, a.pos + o);
    test_note("swimmer %zu of %zu: ewald-spectral %.3g, spectral-unbounded %.3g, moved %.3g\n",
              k, ns, d_es, d_su, d_0);
    assert_true(d_su > 0.01 * d_0);
    assert_true(d_es < 0.05 * d_su);
  }
  free(xe);
  free(xs);
  free(xu);
  start_free(&a);
}

static void test_step_ewald_vs_spectral(void **state) {
  (void)state;
  compare_stepping(1);
}

/* Two swimmers: their interaction through the box and its images. */
static void test_two_swimmers(void **state) {
  (void)state;
  compare_stepping(2);
}

/* The images' effect on a force-free swimmer's velocity falls like L^-3
 * (docs/fcm_periodic.md, section 6: the uniform back-flow and the
 * stresslet images' 1/L^2 cancel): the sphere's velocity in one short step
 * from the same state in boxes of 2, 4, 8 and 16 filament lengths against
 * the unbounded one. The next term of the expansion is (l/L)^2 smaller, so
 * the ratio per doubling tends to 8 with its deviation shrinking about
 * four-fold: the last within 10 % of 8, each deviation at most half the
 * one before. grid_tol 1e-8 keeps the grid's error far below the smallest
 * effect (1.6e-4 of |V|). */
static void test_box_convergence(void **state) {
  (void)state;
  start a;
  start_make(&a, MS_FCM_TORQUES, 1);
  const size_t np = a.s.np;
  const double dt = 1e-4 * a.s.T;
  double *x = malloc(3 * np * sizeof(double)), *vu = malloc(3 * np * sizeof(double));
  double *v = malloc(3 * np * sizeof(double));
  ms_fluid *u = make_fluid(&a, MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, 0, 0);
  run_from(&a, u, dt, dt, x, vu);
  double D[4];
  for (int k = 0; k < 4; k++) {
    double box = a.s.L * (2 << k);
    run_from(&a, make_fluid(&a, MS_FLUID_PERIODIC_EWALD, MS_FCM_TORQUES, box, 1e-8), dt, dt,
             x, v);
    const size_t s = np - 1; /* the sphere */
    double d = 0, m = 0;
    for (int c = 0; c < 3; c++) {
      d += (v[3 * s + c] - vu[3 * s + c]) * (v[3 * s + c] - vu[3 * s + c]);
      m += vu[3 * s + c] * vu[3 * s + c];
    }
    D[k] = sqrt(d / m);
    test_note("box %g L: |dV|/|V| = %.4g\n", box / a.s.L, D[k]);
  }
  double dev[3];
  for (int k = 0; k < 3; k++) {
    dev[k] = fabs(D[k] / D[k + 1] - 8);
    test_note("ratio %d: %.3f\n", k, D[k] / D[k + 1]);
  }
  assert_true(dev[2] < 0.8);
  assert_true(dev[1] < 0.5 * dev[0] && dev[2] < 0.5 * dev[1]);
  free(x);
  free(v);
  free(vu);
  start_free(&a);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_image_matrix),
      cmocka_unit_test(test_spectral_newton_matrix),
      cmocka_unit_test(test_step_ewald_vs_spectral),
      cmocka_unit_test(test_two_swimmers),
      cmocka_unit_test(test_box_convergence),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
