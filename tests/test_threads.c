/* Threads and determinism. The library has no global mutable state, so
 * independent scenes stepped on concurrent threads must give exactly, bit
 * for bit, what they give one after the other, and the same inputs must give
 * the same outputs every time in one process. Equality is tested on the
 * whole saved integrator state (ms_stepper_save: time, counters, positions,
 * axes, history, warm starts, the cached Jacobian), so no tolerance is
 * involved: any difference, even in the last bit, fails.
 *
 * The suite runs with OPENBLAS_NUM_THREADS=1 (tests/meson.build): with
 * OpenBLAS's own threads the order of its floating-point sums may depend on
 * the thread count, which is outside what this test can promise. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One small scene (N beads, R = 2, as in tests/test_stepper.c) and what it
 * produced. */
typedef struct job {
  int N;
  ms_method method;
  ms_fluid_backend backend;
  ms_fcm_level level;
  ms_field_kind field_kind;
  double t_end;
  int create_in_thread; /* unbounded only: FFTW planning is not thread-safe */
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  ms_status status;     /* first failure, MS_OK if none */
  unsigned char *state; /* the final saved state */
  size_t len;
  double *pos; /* final positions, 3 np */
  size_t np;
} job;

static ms_status job_create(job *j) {
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = j->N;
  if (j->method == MS_METHOD_EXPLICIT) tf_spec_soft(&spec);
  spec.field.kind = j->field_kind;
  spec.sphere_radius = 2.0;
  spec.fluid.level = j->level;
  spec.fluid.backend = j->backend;
  if (j->backend == MS_FLUID_PERIODIC) {
    /* a small box and a coarse grid keep a solve near a millisecond */
    spec.fluid.box[0] = spec.fluid.box[1] = spec.fluid.box[2] = 30.0;
    spec.fluid.grid_tol = 1e-2;
  }
  spec.stepper.method = j->method;
  spec.stepper.dt = j->method == MS_METHOD_EXPLICIT ? 5e-4 : 2 * M_PI / 200;
  spec.stepper.tol = 0; /* fixed steps of dt */
  tf_scene f;
  ms_status st = tf_scene_make(&spec, &f, NULL, 0);
  if (st != MS_OK) return st;
  j->sw = f.sw[0];
  j->field = f.field;
  j->fluid = f.fluid;
  j->st = f.st;
  return MS_OK;
}

static ms_status job_run(job *j) {
  ms_status st = ms_stepper_advance(j->st, j->t_end);
  if (st != MS_OK) return st;
  j->len = ms_stepper_state_size(j->st);
  j->state = malloc(j->len);
  j->np = ms_swimmer_n_particles(j->sw);
  j->pos = malloc(3 * j->np * sizeof(double));
  if (!j->state || !j->pos) return MS_ERR_NOMEM;
  if ((st = ms_stepper_save(j->st, j->state, j->len)) != MS_OK) return st;
  return ms_swimmer_get_positions(j->sw, j->pos, 3 * j->np);
}

static void job_destroy_scene(job *j) {
  ms_stepper_destroy(j->st);
  ms_fluid_destroy(j->fluid);
  ms_field_destroy(j->field);
  ms_swimmer_destroy(j->sw);
  j->st = NULL;
  j->fluid = NULL;
  j->field = NULL;
  j->sw = NULL;
}

static void job_free(job *j) {
  job_destroy_scene(j);
  free(j->state);
  free(j->pos);
  j->state = NULL;
  j->pos = NULL;
}

static void *job_thread(void *arg) {
  job *j = arg;
  j->status = MS_OK;
  if (j->create_in_thread) j->status = job_create(j);
  if (j->status == MS_OK) j->status = job_run(j);
  return NULL;
}

/* The scenes: two implicit ones of different size and field, an explicit one,
 * and a periodic one (FFTW executes distinct plans concurrently; explicit,
 * since the implicit method builds the periodic mobility from 6n solves). */
#define NJOBS 4
static void jobs_init(job *jobs) {
  const job proto[NJOBS] = {
      {.N = 3, .method = MS_METHOD_IMPLICIT, .backend = MS_FLUID_UNBOUNDED, .level = MS_FCM_FULL,
       .field_kind = MS_FIELD_PLANAR, .t_end = 2 * M_PI, .create_in_thread = 1},
      {.N = 5, .method = MS_METHOD_IMPLICIT, .backend = MS_FLUID_UNBOUNDED, .level = MS_FCM_TORQUES,
       .field_kind = MS_FIELD_ROTATING, .t_end = 0.5 * 2 * M_PI, .create_in_thread = 1},
      {.N = 4, .method = MS_METHOD_EXPLICIT, .backend = MS_FLUID_UNBOUNDED, .level = MS_FCM_FULL,
       .field_kind = MS_FIELD_PLANAR, .t_end = 0.1, .create_in_thread = 1},
      {.N = 3, .method = MS_METHOD_EXPLICIT, .backend = MS_FLUID_PERIODIC, .level = MS_FCM_TORQUES,
       .field_kind = MS_FIELD_PLANAR, .t_end = 0.01, .create_in_thread = 0},
  };
  memcpy(jobs, proto, sizeof proto);
}

/* Runs the jobs one after the other on this thread. */
static void run_sequential(job *jobs) {
  for (int k = 0; k < NJOBS; k++) {
    double t0 = now();
    assert_status(job_create(&jobs[k]), MS_OK);
    assert_status(job_run(&jobs[k]), MS_OK);
    test_note("scene %d: %llu steps, %.3f s\n", k, (unsigned long long)ms_stepper_steps(jobs[k].st),
              now() - t0);
    job_destroy_scene(&jobs[k]);
  }
}

/* Runs all jobs at once, one thread each. Periodic fluids are planned here,
 * serially, as fluid.h requires. */
static void run_threaded(job *jobs) {
  pthread_t th[NJOBS];
  for (int k = 0; k < NJOBS; k++)
    if (!jobs[k].create_in_thread) assert_status(job_create(&jobs[k]), MS_OK);
  for (int k = 0; k < NJOBS; k++) assert_int_equal(pthread_create(&th[k], NULL, job_thread, &jobs[k]), 0);
  for (int k = 0; k < NJOBS; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
  for (int k = 0; k < NJOBS; k++) {
    assert_status(jobs[k].status, MS_OK);
    job_destroy_scene(&jobs[k]);
  }
}

static void assert_same(const job *a, const job *b) {
  assert_int_equal(a->len, b->len);
  assert_memory_equal(a->state, b->state, a->len);
  assert_int_equal(a->np, b->np);
  assert_memory_equal(a->pos, b->pos, 3 * a->np * sizeof(double));
}

/* The same inputs twice in one process: identical to the last bit. */
static void test_repeatable_in_process(void **state) {
  (void)state;
  job first[NJOBS], second[NJOBS];
  jobs_init(first);
  jobs_init(second);
  run_sequential(first);
  run_sequential(second);
  for (int k = 0; k < NJOBS; k++) {
    assert_same(&first[k], &second[k]);
    /* and the runs did move: the sphere left x = 0 */
    assert_true(first[k].pos[3 * (first[k].np - 1)] != 0.0);
    job_free(&first[k]);
    job_free(&second[k]);
  }
}

/* Concurrent scenes give what sequential ones give. Three rounds, since a
 * data race shows only when the threads' accesses happen to interleave. */
static void test_threads_match_sequential(void **state) {
  (void)state;
  job ref[NJOBS];
  jobs_init(ref);
  run_sequential(ref);
  for (int round = 0; round < 3; round++) {
    job par[NJOBS];
    jobs_init(par);
    run_threaded(par);
    for (int k = 0; k < NJOBS; k++) {
      assert_same(&ref[k], &par[k]);
      job_free(&par[k]);
    }
  }
  for (int k = 0; k < NJOBS; k++) job_free(&ref[k]);
}

/* Two threads stepping copies of the same scene (same parameters, distinct
 * objects) also agree with each other bit for bit. */
static void test_twin_scenes(void **state) {
  (void)state;
  job twins[2];
  job proto[NJOBS];
  jobs_init(proto);
  twins[0] = proto[0];
  twins[1] = proto[0];
  pthread_t th[2];
  for (int k = 0; k < 2; k++) assert_int_equal(pthread_create(&th[k], NULL, job_thread, &twins[k]), 0);
  for (int k = 0; k < 2; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
  for (int k = 0; k < 2; k++) assert_status(twins[k].status, MS_OK);
  assert_same(&twins[0], &twins[1]);
  for (int k = 0; k < 2; k++) job_free(&twins[k]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_repeatable_in_process),
      cmocka_unit_test(test_threads_match_sequential),
      cmocka_unit_test(test_twin_scenes),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
