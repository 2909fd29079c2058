/* The steppers on small scenes: direction of swimming, force balance,
 * second-order convergence of both methods, agreement between them,
 * checkpoints, and failures reported with the last good state kept. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>
#include <magswim/stepper.h>

#include <stdlib.h>
#include <string.h>

/* A short filament is the test problem: the stiffest link rate scales like
 * (L/a)^4 at fixed Sp, so N = 3 keeps the explicit limit near 1e-3 instead of
 * 3e-7 and a period costs milliseconds. */
typedef struct scene {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
} scene;

/* Builds the scene and, when t_pre > 0, first runs it with a fine implicit
 * stepper to t_pre, so that the test starts past the straight start's fast
 * initial layer (a relaxation at rates near 100 omega); the stepper under
 * test then starts at t0 = t_pre from that state. */
static void scene_make_ex(scene *s, int N, double Mn, double Sp, ms_field_kind kind,
                          ms_fcm_level level, ms_method m, double dt, double t_pre) {
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = N;
  spec.d.Mn = Mn;
  spec.d.Sp = Sp;
  spec.field.kind = kind;
  spec.sphere_radius = 2.0; /* R/L as in the paper would make it smaller than a bead */
  spec.fluid.level = level;
  spec.stepper.tol = 0; /* fixed steps of dt */
  spec.stepper.method = m;
  spec.stepper.dt = dt;
  spec.t_pre = t_pre;
  tf_scene f;
  char msg[256];
  ms_status st = tf_scene_make(&spec, &f, msg, sizeof msg);
  if (st != MS_OK) print_error("scene: %s\n", msg);
  assert_status(st, MS_OK);
  *s = (scene){f.sw[0], f.field, f.fluid, f.st, f.np};
}

static void scene_make(scene *s, int N, ms_field_kind kind, ms_fcm_level level, ms_method m,
                       double dt, double t_pre) {
  scene_make_ex(s, N, 10, 3, kind, level, m, dt, t_pre);
}

/* A softer scene for the explicit scheme: at Mn = 1, Sp = 6 the link rates
 * are about 160 times lower (kappa goes as Sp^-4, the magnetic tension as
 * Mn kappa), so steps of 1e-3 are stable and its O(h^2) error stands well
 * above round-off. */
#define SOFT_MN 1.0
#define SOFT_SP 6.0

static void scene_free(scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw);
}

static double *positions(const scene *s) {
  double *p = malloc(3 * s->np * sizeof(double));
  ms_swimmer_get_positions(s->sw, p, 3 * s->np);
  return p;
}

static double max_diff(const double *a, const double *b, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; i++)
    if (fabs(a[i] - b[i]) > m) m = fabs(a[i] - b[i]);
  return m;
}

static void test_swims_free_end_first(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 5, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_IMPLICIT, 2 * M_PI / 300, 0);
  double T = ms_field_period(s.field);
  double *p0 = positions(&s);
  double *force = malloc(3 * s.np * sizeof(double));
  double *axes = malloc(9 * s.np * sizeof(double));
  double fscale = 0;
  /* sample the force balance along two periods */
  for (int k = 1; k <= 20; k++) {
    assert_status(ms_stepper_advance(s.st, k * T / 10), MS_OK);
    ms_evaluation ev = {.force = force};
    assert_status(ms_stepper_evaluate(s.st, &ev, s.np), MS_OK);
    double tot[3] = {0, 0, 0};
    fscale = 0;
    for (size_t i = 0; i < s.np; i++)
      for (int c = 0; c < 3; c++) {
        tot[c] += force[3 * i + c];
        if (fabs(force[3 * i + c]) > fscale) fscale = fabs(force[3 * i + c]);
      }
    /* magnetic and link forces cancel pair by pair: the sum is round-off of
     * 2 np terms of size <= fscale */
    for (int c = 0; c < 3; c++) assert_close(tot[c], 0, 0, 4.0 * s.np * 2.2e-16 * fscale);
    assert_true(ms_stepper_max_length_error(s.st) <= 1e-3);
    ms_swimmer_get_axes(s.sw, axes, 9 * s.np);
    for (size_t i = 0; i < s.np; i++) {
      const double *a = axes + 9 * i;
      /* axes rotated exactly and re-orthonormalised every step */
      for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
          double dot = a[3 * r] * a[3 * q] + a[3 * r + 1] * a[3 * q + 1] + a[3 * r + 2] * a[3 * q + 2];
          assert_close(dot, r == q ? 1.0 : 0.0, 0, 1e-13);
        }
    }
  }
  double *p1 = positions(&s);
  /* the sphere and the free end both moved towards -x */
  assert_true(p1[3 * (s.np - 1)] < p0[3 * (s.np - 1)]);
  assert_true(p1[0] < p0[0]);
  assert_true(ms_stepper_steps(s.st) >= 600);
  free(p0);
  free(p1);
  free(force);
  free(axes);
  scene_free(&s);
}

/* Error at time t_end against a run with step h/8, for steps h, h/2, h/4. */
static void convergence_orders(ms_method m, double Mn, double Sp, double h, double t_pre,
                               double t_end, double *order1, double *order2) {
  double *ref = NULL, *res[3];
  double steps[4] = {h, h / 2, h / 4, h / 8};
  for (int k = 3; k >= 0; k--) {
    scene s;
    scene_make_ex(&s, 3, Mn, Sp, MS_FIELD_PLANAR, MS_FCM_TORQUES, m, steps[k], t_pre);
    assert_status(ms_stepper_advance(s.st, t_end), MS_OK);
    if (k == 3) ref = positions(&s);
    else res[k] = positions(&s);
    scene_free(&s);
  }
  size_t n = 3 * 4;
  double e0 = max_diff(res[0], ref, n), e1 = max_diff(res[1], ref, n), e2 = max_diff(res[2], ref, n);
  *order1 = log2(e0 / e1);
  *order2 = log2(e1 / e2);
  for (int k = 0; k < 3; k++) free(res[k]);
  free(ref);
}

/* For a method of order p measured against a reference at h/8, the error
 * estimates are e(h)(1 - 8^-p), e(h/2)(1 - 4^-p), e(h/4)(1 - 2^-p), so the
 * observed orders are p + log2 of those ratios: 2.070 and 2.322 for p = 2
 * (1.14 and 1.58 for p = 1, 3.01 and 3.17 for p = 3). A window of 0.15
 * about the p = 2 values covers the O(h) variation of the error constants
 * at these steps and excludes the neighbouring orders. */
static void check_second_order(double p1, double p2) {
  double w1 = 2 + log2((1 - pow(8, -2)) / (1 - pow(4, -2)));
  double w2 = 2 + log2((1 - pow(4, -2)) / (1 - pow(2, -2)));
  assert_close(p1, w1, 0, 0.15);
  assert_close(p2, w2, 0, 0.15);
}

static void test_implicit_second_order(void **state) {
  (void)state;
  double p1, p2;
  convergence_orders(MS_METHOD_IMPLICIT, 10, 3, 2 * M_PI / 400, 0.5, 0.5 + 2 * M_PI / 4, &p1, &p2);
  check_second_order(p1, p2);
}

static void test_explicit_second_order(void **state) {
  (void)state;
  double p1, p2;
  convergence_orders(MS_METHOD_EXPLICIT, SOFT_MN, SOFT_SP, 8e-4, 0.5, 1.0, &p1, &p2);
  check_second_order(p1, p2);
}

/* From the same state, the two methods agree over a stretch of the motion
 * (rotating field, full hydrodynamics) to within the implicit method's own
 * error, which Richardson's estimate |x_h - x_{h/2}| (4/3) bounds; the
 * explicit run at 1e-4 is accurate to ~1e-11 (its measured error constant). */
static void test_explicit_agrees_with_implicit(void **state) {
  (void)state;
  scene a, b, c;
  const double t_pre = 0.5, t_end = 1.5, h = 2 * M_PI / 2000;
  scene_make_ex(&a, 3, SOFT_MN, SOFT_SP, MS_FIELD_ROTATING, MS_FCM_FULL, MS_METHOD_EXPLICIT, 1e-4,
                t_pre);
  scene_make_ex(&b, 3, SOFT_MN, SOFT_SP, MS_FIELD_ROTATING, MS_FCM_FULL, MS_METHOD_IMPLICIT, h,
                t_pre);
  scene_make_ex(&c, 3, SOFT_MN, SOFT_SP, MS_FIELD_ROTATING, MS_FCM_FULL, MS_METHOD_IMPLICIT,
                h / 2, t_pre);
  assert_status(ms_stepper_advance(a.st, t_end), MS_OK);
  assert_status(ms_stepper_advance(b.st, t_end), MS_OK);
  assert_status(ms_stepper_advance(c.st, t_end), MS_OK);
  double *pa = positions(&a), *pb = positions(&b), *pc = positions(&c), *p0 = NULL;
  double d = max_diff(pa, pc, 3 * a.np), rich = max_diff(pb, pc, 3 * a.np) * 4.0 / 3.0;
  test_note("explicit vs implicit(h/2): %.3g, implicit error estimate %.3g\n", d, rich);
  /* the motion over the stretch is far larger than the tolerance: the test
   * compares something that moved */
  scene z;
  scene_make_ex(&z, 3, SOFT_MN, SOFT_SP, MS_FIELD_ROTATING, MS_FCM_FULL, MS_METHOD_IMPLICIT, h,
                t_pre);
  p0 = positions(&z);
  assert_true(max_diff(pa, p0, 3 * a.np) > 1e3 * (rich / 4 + 1e-10));
  assert_true(d <= rich / 4 * 2 + 1e-10); /* e(h/2) = e(h)/4, with a factor 2 of margin */
  free(pa);
  free(pb);
  free(pc);
  free(p0);
  scene_free(&a);
  scene_free(&b);
  scene_free(&c);
  scene_free(&z);
}

static void test_checkpoint_bit_for_bit(void **state) {
  (void)state;
  scene a, b;
  scene_make(&a, 4, MS_FIELD_PLANAR, MS_FCM_FULL, MS_METHOD_IMPLICIT, 2 * M_PI / 300, 0);
  scene_make(&b, 4, MS_FIELD_PLANAR, MS_FCM_FULL, MS_METHOD_IMPLICIT, 2 * M_PI / 300, 0);
  for (int i = 0; i < 40; i++) assert_status(ms_stepper_step(a.st), MS_OK);
  uint64_t saved_steps = ms_stepper_steps(a.st);
  size_t len = ms_stepper_state_size(a.st);
  void *buf = malloc(len);
  assert_status(ms_stepper_save(a.st, buf, len), MS_OK);
  assert_status(ms_stepper_restore(b.st, buf, len), MS_OK);
  const char *path = "test_stepper_checkpoint.bin";
  assert_status(ms_stepper_checkpoint_write(a.st, path), MS_OK);
  for (int i = 0; i < 40; i++) {
    assert_status(ms_stepper_step(a.st), MS_OK);
    assert_status(ms_stepper_step(b.st), MS_OK);
  }
  double *pa = positions(&a), *pb = positions(&b);
  assert_true(memcmp(pa, pb, 3 * a.np * sizeof(double)) == 0);
  assert_true(ms_stepper_time(a.st) == ms_stepper_time(b.st));
  /* the file restores the state at step 40 */
  assert_status(ms_stepper_checkpoint_read(b.st, path), MS_OK);
  assert_int_equal(ms_stepper_steps(b.st), saved_steps);
  for (int i = 0; i < 40; i++) assert_status(ms_stepper_step(b.st), MS_OK);
  free(pb);
  pb = positions(&b);
  assert_true(memcmp(pa, pb, 3 * a.np * sizeof(double)) == 0);

  /* truncated, corrupt and foreign buffers are refused, nothing changes */
  unsigned char *c = buf;
  assert_status(ms_stepper_restore(b.st, buf, len - 1), MS_ERR_FORMAT);
  c[100] ^= 1;
  assert_status(ms_stepper_restore(b.st, buf, len), MS_ERR_FORMAT);
  c[100] ^= 1;
  c[0] = 'X';
  assert_status(ms_stepper_restore(b.st, buf, len), MS_ERR_FORMAT);
  c[0] = 'M';
  scene other;
  scene_make(&other, 5, MS_FIELD_PLANAR, MS_FCM_FULL, MS_METHOD_IMPLICIT, 2 * M_PI / 300, 0);
  assert_status(ms_stepper_checkpoint_read(other.st, path), MS_ERR_FORMAT);
  assert_status(ms_stepper_checkpoint_read(other.st, "/nonexistent/dir/x.bin"), MS_ERR_IO);
  assert_status(ms_stepper_checkpoint_write(other.st, "/nonexistent/dir/x.bin"), MS_ERR_IO);
  free(pb);
  pb = positions(&b);
  assert_true(memcmp(pa, pb, 3 * a.np * sizeof(double)) == 0);
  remove(path);
  free(buf);
  free(pa);
  free(pb);
  scene_free(&a);
  scene_free(&b);
  scene_free(&other);
}

/* A step far past each method's limit fails with a status and a message,
 * and the stepper and the swimmer stay exactly at the last accepted state. */
static void test_absurd_step_reported(void **state) {
  (void)state;
  const ms_method methods[2] = {MS_METHOD_EXPLICIT, MS_METHOD_IMPLICIT};
  /* explicit: 1e4 times its stability limit (about 1e-5 here); implicit: a
   * step of 1e5 field periods, which stays absurd after the 12 halvings */
  const double dts[2] = {0.1, 2e5 * M_PI};
  for (int m = 0; m < 2; m++) {
    scene s;
    scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, methods[m], dts[m], 0);
    double *before = malloc(3 * s.np * sizeof(double)), *after = positions(&s);
    ms_status e = MS_OK;
    double t_before = 0;
    uint64_t steps_before = 0;
    for (int i = 0; i < 200 && e == MS_OK; i++) {
      memcpy(before, after, 3 * s.np * sizeof(double));
      t_before = ms_stepper_time(s.st);
      steps_before = ms_stepper_steps(s.st);
      e = ms_stepper_step(s.st);
      ms_swimmer_get_positions(s.sw, after, 3 * s.np);
    }
    assert_true(e != MS_OK);
    test_note("%s method: %s: %s\n", m ? "implicit" : "explicit", ms_status_name(e),
                  ms_stepper_last_error(s.st));
    assert_true(strlen(ms_stepper_last_error(s.st)) > 10);
    assert_true(memcmp(before, after, 3 * s.np * sizeof(double)) == 0);
    assert_true(ms_stepper_time(s.st) == t_before);
    assert_true(ms_stepper_steps(s.st) == steps_before);
    assert_true(ms_stepper_max_length_error(s.st) <= 1e-3);
    free(before);
    free(after);
    scene_free(&s);
  }
}

/* Positions after T/8 from the pre-run 3-bead scene with the given step
 * tolerance (0: fixed steps of T/1000) and Newton tolerance; the residual
 * count into *rhs. */
static double *run_newton_tol(double tol, double newton_tol, uint64_t *rhs, size_t *np) {
  const double t_pre = 0.5;
  scene s;
  scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_IMPLICIT, 2 * M_PI / 1000, t_pre);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.t0 = t_pre;
  tp.tol = tol;
  tp.newton_tol = newton_tol;
  tp.dt = 2 * M_PI / 1000;
  ms_stepper_destroy(s.st);
  assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
  assert_status(ms_stepper_advance(s.st, t_pre + 2 * M_PI / 8), MS_OK);
  *rhs = ms_stepper_rhs_evals(s.st);
  *np = s.np;
  double *p = positions(&s);
  scene_free(&s);
  return p;
}

/* The automatic Newton tolerance (newton_tol = 0, the default) is 1e-10
 * with fixed steps and tol / 1000 with adaptive ones: the same run, to the
 * bit, as those values given explicitly. Against a 1e-10 Newton tolerance
 * at tol = 1e-5 it needs fewer residuals and moves the particles by at most
 * 10 tol: each step keeps a Newton error below 0.15 x 1e-8 (the iteration
 * contracts by 0.05-0.15), and a step chosen differently by the controller
 * differs by local errors of at most tol each, over a few steps. */
static void test_newton_tol_auto(void **state) {
  (void)state;
  uint64_t r_auto, r_given, r_tight;
  size_t np;
  double *a = run_newton_tol(0, 0, &r_auto, &np), *b = run_newton_tol(0, 1e-10, &r_given, &np);
  assert_memory_equal(a, b, 3 * np * sizeof(double));
  assert_true(r_auto == r_given);
  free(a);
  free(b);
  a = run_newton_tol(1e-5, 0, &r_auto, &np);
  b = run_newton_tol(1e-5, 1e-8, &r_given, &np);
  double *c = run_newton_tol(1e-5, 1e-10, &r_tight, &np);
  assert_memory_equal(a, b, 3 * np * sizeof(double));
  assert_true(r_auto == r_given);
  test_note("Newton tolerance: %llu residuals automatic, %llu at 1e-10, positions within %.2e\n",
            (unsigned long long)r_auto, (unsigned long long)r_tight, max_diff(a, c, 3 * np));
  assert_true(r_auto < r_tight);
  assert_true(max_diff(a, c, 3 * np) <= 10 * 1e-5);
  free(a);
  free(b);
  free(c);
}

/* Adaptive steps: the local error is held near tol, so over a fixed stretch
 * a second-order method takes steps ~ tol^(-1/3) and its global error, the
 * sum of ~1/h local errors of size tol, goes as tol^(2/3): a tenfold
 * tighter tol gives 10^(1/3) = 2.15 times the steps and 10^(2/3) = 4.64
 * times less error. The windows below ([1.6, 2.9] and [2.5, 9]) allow for
 * the controller's discreteness and the start, and exclude first order
 * (10 and 10) and a controller that ignores tol (1 and 1). */
static void test_adaptive_tolerance(void **state) {
  (void)state;
  const double t_pre = 0.5, t_end = 0.5 + 2 * M_PI / 4;
  scene ref;
  scene_make(&ref, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_IMPLICIT, 2 * M_PI / 6400, t_pre);
  assert_status(ms_stepper_advance(ref.st, t_end), MS_OK);
  double *pr = positions(&ref);
  double err[2];
  uint64_t steps[2];
  const double tols[2] = {1e-6, 1e-7};
  for (int k = 0; k < 2; k++) {
    /* the reference's pre-run state, then an adaptive stepper from it */
    scene s;
    scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_IMPLICIT, 2 * M_PI / 6400, t_pre);
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    tp.t0 = t_pre;
    tp.tol = tols[k];
    tp.newton_tol = 1e-3 * tols[k];
    tp.dt = 2 * M_PI / 1000;
    ms_stepper_destroy(s.st);
    assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
    uint64_t s0 = ms_stepper_steps(s.st);
    assert_status(ms_stepper_advance(s.st, t_end), MS_OK);
    assert_true(ms_stepper_time(s.st) == t_end);
    steps[k] = ms_stepper_steps(s.st) - s0;
    double *p = positions(&s);
    err[k] = max_diff(p, pr, 3 * s.np);
    free(p);
    scene_free(&s);
  }
  double rs = (double)steps[1] / (double)steps[0], re = err[0] / err[1];
  test_note("adaptive: steps %llu %llu (ratio %.2f), errors %.3g %.3g (ratio %.2f)\n",
            (unsigned long long)steps[0], (unsigned long long)steps[1], rs, err[0], err[1], re);
  assert_true(rs > 1.6 && rs < 2.9);
  assert_true(re > 2.5 && re < 9.0);
  free(pr);
  scene_free(&ref);
}

/* The defaults are the recommended settings (docs/choosing.md): adaptive
 * implicit steps at tol = 3e-5, the first of dt = T/1000; the controller
 * then changes the step. The explicit method with the same defaults and a
 * dt takes fixed steps of dt (it ignores tol). */
static void test_defaults_adaptive(void **state) {
  (void)state;
  ms_stepper_params tp;
  assert_status(ms_stepper_params_default(&tp), MS_OK);
  assert_true(tp.method == MS_METHOD_IMPLICIT);
  assert_close(tp.tol, 3e-5, 0.0, 0.0);
  assert_close(tp.dt, 0.0, 0.0, 0.0);
  scene s;
  scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_IMPLICIT, 0.0, 0);
  ms_stepper_destroy(s.st);
  assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
  double T = ms_field_period(s.field);
  assert_close(ms_stepper_dt(s.st), T / 1000, 1e-15, 0.0);
  /* the start (no error estimate yet) keeps the step of dt */
  assert_status(ms_stepper_step(s.st), MS_OK);
  assert_close(ms_stepper_time(s.st), T / 1000, 1e-12, 0.0);
  /* from the third step on the controller sets it, 0.9 (tol / err)^(1/3)
   * times the last: fixed steps would keep T/1000 exactly */
  for (int k = 0; k < 5; k++) assert_status(ms_stepper_step(s.st), MS_OK);
  assert_true(ms_stepper_dt(s.st) != T / 1000);
  ms_stepper_destroy(s.st);
  tp.method = MS_METHOD_EXPLICIT;
  tp.dt = 1e-5;
  assert_status(ms_stepper_params_check(&tp, NULL, 0), MS_OK);
  assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
  double t0 = ms_stepper_time(s.st);
  for (int k = 0; k < 3; k++) assert_status(ms_stepper_step(s.st), MS_OK);
  assert_close(ms_stepper_time(s.st), t0 + 3e-5, 1e-12, 0.0);
  assert_close(ms_stepper_dt(s.st), 1e-5, 0.0, 0.0);
  scene_free(&s);
}

/* The explicit scheme is stable for h lambda in (-4/3, 0): 10 % inside the
 * limit (4/3) / lambda from ms_stepper_stiffness it runs 3000 steps, 10 %
 * outside it fails within them. A mode amplified by |rho| = 1.17 per step
 * at 10 % beyond the limit (from the characteristic polynomial) passes the
 * 1e-3 length tolerance within ~150 steps even from round-off (the straight
 * start excites the stiff modes far above it); inside, they decay. */
static void test_explicit_limit_from_stiffness(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_EXPLICIT, 1e-7, 0);
  double rate, im;
  assert_status(ms_stepper_stiffness(s.st, &rate, &im), MS_OK);
  assert_true(rate > 0);
  assert_true(im < 1e-6); /* the stiffest mode is a real decay */
  double limit = 4.0 / 3.0 / rate;
  scene_free(&s);
  const double factors[2] = {0.9, 1.1};
  for (int k = 0; k < 2; k++) {
    scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_EXPLICIT, factors[k] * limit, 0);
    ms_status e = MS_OK;
    int i;
    for (i = 0; i < 3000 && e == MS_OK; i++) e = ms_stepper_step(s.st);
    test_note("dt = %.2f limit: %s after %d steps\n", factors[k], ms_status_name(e), i);
    if (k == 0)
      assert_status(e, MS_OK);
    else
      assert_true(e == MS_ERR_LENGTH || e == MS_ERR_UNSTABLE || e == MS_ERR_OVERLAP);
    scene_free(&s);
  }
  /* a penalty 64 times stiffer raises the stiffest rate past the shear
   * modes' (stability_map: in proportion to the penalty beyond ~4 x), so the
   * step that was safe fails */
  scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, MS_METHOD_EXPLICIT, 0.9 * limit, 0);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.method = MS_METHOD_EXPLICIT;
  tp.dt = 0.9 * limit;
  tp.penalty_scale = 64;
  ms_stepper_destroy(s.st);
  assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
  double stiff_rate;
  assert_status(ms_stepper_stiffness(s.st, &stiff_rate, NULL), MS_OK);
  assert_true(stiff_rate * tp.dt > 4.0 / 3.0);
  ms_status e = MS_OK;
  for (int i = 0; i < 3000 && e == MS_OK; i++) e = ms_stepper_step(s.st);
  assert_true(e == MS_ERR_LENGTH || e == MS_ERR_UNSTABLE || e == MS_ERR_OVERLAP);
  scene_free(&s);
}

/* Steps until a failure (at most max_steps); checks that the failed call
 * left the state exactly as the last accepted step did. Returns the status. */
static ms_status step_to_failure(ms_stepper *st, ms_swimmer *const *sw, size_t nsw, int max_steps) {
  size_t n = 0;
  for (size_t k = 0; k < nsw; k++) n += ms_swimmer_n_particles(sw[k]);
  double *before = malloc(3 * n * sizeof(double)), *after = malloc(3 * n * sizeof(double));
  ms_status e = MS_OK;
  double t_before = 0;
  for (int i = 0; i < max_steps && e == MS_OK; i++) {
    size_t off = 0;
    for (size_t k = 0; k < nsw; k++) {
      size_t m = ms_swimmer_n_particles(sw[k]);
      ms_swimmer_get_positions(sw[k], before + off, 3 * m);
      off += 3 * m;
    }
    t_before = ms_stepper_time(st);
    e = ms_stepper_step(st);
  }
  size_t off = 0;
  for (size_t k = 0; k < nsw; k++) {
    size_t m = ms_swimmer_n_particles(sw[k]);
    ms_swimmer_get_positions(sw[k], after + off, 3 * m);
    off += 3 * m;
  }
  if (e != MS_OK) {
    assert_true(memcmp(before, after, 3 * n * sizeof(double)) == 0);
    assert_true(ms_stepper_time(st) == t_before);
    assert_true(strlen(ms_stepper_last_error(st)) > 10);
    test_note("%s: %s\n", ms_status_name(e), ms_stepper_last_error(st));
  }
  free(before);
  free(after);
  return e;
}

/* A tension penalty a thousand times too soft lets the magnetic attraction
 * compress the links past the 1e-3 tolerance: the default penalty holds the
 * static length error tension / (k l) at half the tolerance for this short
 * filament, so a thousandth of it would allow half a link length. Both
 * methods stop with MS_ERR_LENGTH and keep the last good state. */
static void test_soft_penalty_reported(void **state) {
  (void)state;
  for (int m = 0; m < 2; m++) {
    scene s;
    scene_make(&s, 3, MS_FIELD_PLANAR, MS_FCM_TORQUES, m ? MS_METHOD_IMPLICIT : MS_METHOD_EXPLICIT,
               m ? 2 * M_PI / 1000 : 1e-5, 0);
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    tp.method = m ? MS_METHOD_IMPLICIT : MS_METHOD_EXPLICIT;
    tp.dt = m ? 2 * M_PI / 1000 : 1e-5;
    tp.tol = 0; /* fixed steps of dt */
    tp.penalty_scale = 1e-3;
    ms_stepper_destroy(s.st);
    assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
    assert_status(step_to_failure(s.st, &s.sw, 1, 5000), MS_ERR_LENGTH);
    assert_true(ms_stepper_max_length_error(s.st) <= 1e-3);
    scene_free(&s);
  }
}

/* Two one-bead swimmers whose beads sit 2.6 radii apart on a line along the
 * field attract (eq. 5: the dipoles along their line of centres pull with
 * 6 mu0 m^2 / (4 pi r^4)) until the beads touch, where the point-dipole model
 * stops: MS_ERR_OVERLAP, the last good state kept. */
static void test_contact_reported(void **state) {
  (void)state;
  ms_swimmer_params sp;
  ms_swimmer_params_default(&sp);
  sp.n_beads = 1;
  sp.sphere_radius = 1.0;
  sp.kappa = 100.0;
  sp.twist_modulus = 100.0;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.H0 = 20.0;
  fp.h0 = 0.0; /* a steady field along -x */
  ms_swimmer *sw[2];
  ms_field *f;
  assert_status(ms_field_create(&fp, &f), MS_OK);
  /* swimmer 0's bead at x = 0, swimmer 1's at x = 2.6: spheres on the far sides */
  const double flip[9] = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double span = sp.bead_radius + sp.link_length + sp.sphere_radius;
  const double c0[3] = {-span, 0, 0}, c1[3] = {2.6 + span, 0, 0};
  for (int k = 0; k < 2; k++) assert_status(ms_swimmer_create(&sp, &sw[k]), MS_OK);
  assert_status(ms_swimmer_place(sw[0], c0, flip), MS_OK);
  assert_status(ms_swimmer_place(sw[1], c1, id), MS_OK);
  for (int m = 0; m < 2; m++) {
    ms_fluid_params qp;
    ms_fluid_params_default(&qp);
    qp.level = MS_FCM_TORQUES;
    ms_fluid *fl;
    assert_status(ms_fluid_create_for_swimmers(&qp, sw, 2, &fl), MS_OK);
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    tp.method = m ? MS_METHOD_IMPLICIT : MS_METHOD_EXPLICIT;
    tp.dt = m ? 1e-3 : 1e-5;
    tp.tol = 0; /* fixed steps of dt */
    ms_stepper *st;
    assert_status(ms_stepper_create(&tp, sw, 2, f, fl, &st), MS_OK);
    assert_status(step_to_failure(st, sw, 2, 200000), MS_ERR_OVERLAP);
    ms_stepper_destroy(st);
    ms_fluid_destroy(fl);
    /* back to the start for the other method */
    assert_status(ms_swimmer_place(sw[0], c0, flip), MS_OK);
    assert_status(ms_swimmer_place(sw[1], c1, id), MS_OK);
  }
  ms_swimmer_destroy(sw[0]);
  ms_swimmer_destroy(sw[1]);
  ms_field_destroy(f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_swims_free_end_first),
      cmocka_unit_test(test_implicit_second_order),
      cmocka_unit_test(test_explicit_second_order),
      cmocka_unit_test(test_explicit_agrees_with_implicit),
      cmocka_unit_test(test_checkpoint_bit_for_bit),
      cmocka_unit_test(test_absurd_step_reported),
      cmocka_unit_test(test_adaptive_tolerance),
      cmocka_unit_test(test_newton_tol_auto),
      cmocka_unit_test(test_defaults_adaptive),
      cmocka_unit_test(test_explicit_limit_from_stiffness),
      cmocka_unit_test(test_soft_penalty_reported),
      cmocka_unit_test(test_contact_reported),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
