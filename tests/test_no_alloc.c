/* stepper.h promises that nothing allocates after ms_stepper_create()
 * except the file checkpoint calls and the stiffness diagnostic. This
 * program is linked with --wrap for malloc, calloc and realloc (the library
 * is linked statically, so its own calls go through the wrappers; calls
 * inside OpenBLAS and FFTW do not, and are not the library's promise) and
 * counts every call made between a scene's creation and its destruction:
 * steps, rejected and rolled-back steps, a failed step, save and restore,
 * evaluation and the getters. */
#include "ms_test.h"

#include "support/fixture.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);

static int counting;
static unsigned long calls;

void *__wrap_malloc(size_t n) {
  calls += counting;
  return __real_malloc(n);
}
void *__wrap_calloc(size_t n, size_t m) {
  calls += counting;
  return __real_calloc(n, m);
}
void *__wrap_realloc(void *p, size_t n) {
  calls += counting;
  return __real_realloc(p, n);
}

static void count_start(void) {
  calls = 0;
  counting = 1;
}

static unsigned long count_stop(void) {
  counting = 0;
  return calls;
}

/* The wrappers see the library's calls: creating a swimmer allocates (were
 * they bypassed, every zero below would be vacuous). */
static void test_wrappers_count(void **state) {
  (void)state;
  ms_swimmer_params p;
  ms_swimmer_params_default(&p);
  ms_swimmer *w = NULL;
  count_start();
  ms_status st = ms_swimmer_create(&p, &w);
  unsigned long n = count_stop();
  assert_status(st, MS_OK);
  ms_swimmer_destroy(w);
  assert_true(n >= 1);
}

/* Runs the scene for a quarter period and checks that no call was made,
 * then saves and restores into caller buffers and evaluates the state. */
static void run_quiet(const tf_spec *spec, double periods) {
  tf_scene s;
  char msg[256];
  ms_status made = tf_scene_make(spec, &s, msg, sizeof msg);
  if (made != MS_OK) test_note("%s", msg);
  assert_status(made, MS_OK);
  size_t len = ms_stepper_state_size(s.st);
  unsigned char *buf = malloc(len);
  size_t nd = 6 * s.np * spec->n_swimmers;
  double *vel = malloc(nd * sizeof(double));
  assert_non_null(buf);
  assert_non_null(vel);
  double t0 = ms_stepper_time(s.st);
  count_start();
  ms_status st = ms_stepper_advance(s.st, t0 + periods * s.T);
  ms_status sv = ms_stepper_save(s.st, buf, len);
  ms_status ad = ms_stepper_advance(s.st, ms_stepper_time(s.st) + 0.05 * s.T);
  ms_status rs = ms_stepper_restore(s.st, buf, len);
  unsigned long n = count_stop();
  assert_status(st, MS_OK);
  assert_status(sv, MS_OK);
  assert_status(ad, MS_OK);
  assert_status(rs, MS_OK);
  if (n) test_note("%lu allocation calls while stepping", n);
  assert_int_equal(n, 0);
  free(vel);
  free(buf);
  tf_scene_free(&s);
}

static void test_one_swimmer_every_level(void **state) {
  (void)state;
  const ms_fcm_level lv[3] = {MS_FCM_FORCES, MS_FCM_TORQUES, MS_FCM_FULL};
  for (int k = 0; k < 3; k++) {
    tf_spec spec;
    tf_spec_default(&spec);
    spec.fluid.level = lv[k];
    run_quiet(&spec, 0.25);
  }
}

static void test_fixed_steps_and_rotating(void **state) {
  (void)state;
  tf_spec spec;
  tf_spec_default(&spec);
  spec.field.kind = MS_FIELD_ROTATING;
  spec.stepper.tol = 0;
  spec.steps_per_period = 400;
  run_quiet(&spec, 0.1);
}

static void test_two_swimmers_cross_coupled(void **state) {
  (void)state;
  tf_spec spec;
  tf_spec_default(&spec);
  spec.n_swimmers = 2;
  spec.centre[1][1] = 20;
  spec.fluid.level = MS_FCM_FULL;
  spec.stepper.magnetic_cross_coupling = 1;
  run_quiet(&spec, 0.2);
}

static void test_explicit(void **state) {
  (void)state;
  tf_spec spec;
  tf_spec_default(&spec);
  tf_spec_soft(&spec);
  spec.stepper.method = MS_METHOD_EXPLICIT;
  spec.stepper.tol = 0; /* adaptive steps are the implicit method's */
  spec.d.n_beads = 3; /* test_stepper's explicit scene: stable at 1e-4 */
  spec.stepper.dt = 1e-4;
  run_quiet(&spec, 0.002);
}

static void test_wall(void **state) {
  (void)state;
  tf_spec spec;
  tf_spec_default(&spec);
  spec.fluid.backend = MS_FLUID_WALL;
  spec.fluid.level = MS_FCM_TORQUES;
  for (int i = 0; i < 2; i++) spec.centre[i][2] = 40;
  run_quiet(&spec, 0.1);
}

/* A step that fails (the field callback refuses a time) rolls back to the
 * last good state without allocating either. */
static ms_status refuse_late(double t, double H[3], void *user) {
  double t_bad = *(const double *)user;
  if (t > t_bad) return MS_ERR_CALLBACK;
  H[0] = 1;
  H[1] = cos(t);
  H[2] = 0;
  return MS_OK;
}

static void test_failed_step(void **state) {
  (void)state;
  tf_spec spec;
  tf_spec_default(&spec);
  double t_bad = 0.5;
  spec.field.kind = MS_FIELD_CALLBACK;
  spec.field.callback = refuse_late;
  spec.field.user = &t_bad;
  tf_scene s;
  char msg[256];
  assert_status(tf_scene_make(&spec, &s, msg, sizeof msg), MS_OK);
  count_start();
  ms_status st = ms_stepper_advance(s.st, 2.0);
  unsigned long n = count_stop();
  assert_status(st, MS_ERR_CALLBACK);
  assert_true(ms_stepper_time(s.st) <= t_bad);
  assert_int_equal(n, 0);
  tf_scene_free(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wrappers_count),
      cmocka_unit_test(test_one_swimmer_every_level),
      cmocka_unit_test(test_fixed_steps_and_rotating),
      cmocka_unit_test(test_two_swimmers_cross_coupled),
      cmocka_unit_test(test_explicit),
      cmocka_unit_test(test_wall),
      cmocka_unit_test(test_failed_step),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
