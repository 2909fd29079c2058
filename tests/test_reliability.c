/* Faults an independent attack on the public API found, each with the call
 * sequence that showed it: a time that stops moving, checkpoints of another
 * scene or step accepted, two writers on one checkpoint, placements that
 * lose their resolution, conversions to parameters the library refuses, a
 * failed step that changed cached state, and messages that did not say what
 * was wrong. Every test here failed before its fix. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

/* The small scene of the other stepper tests: N beads, sphere radius 2,
 * Mn = 10, Sp = 3 (the explicit method gets the soft Mn = 1, Sp = 6, whose
 * link rates are low enough for steps of 5e-4). */
typedef struct scene {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
  tf_scene tf; /* what owns them */
} scene;

typedef struct scene_opts {
  int n_beads;
  ms_method method;
  double dt, t0, tol;
  ms_fcm_level level;
  ms_field_params field; /* kind, phase and callback used; H0, h0, omega, mu0 from Mn, Sp */
  double omega;          /* 0: 1 */
  double z;              /* height of the sphere's centre */
  void (*tweak)(tf_spec *spec); /* a last change to the scene, or NULL */
} scene_opts;

static void opts_default(scene_opts *o) {
  memset(o, 0, sizeof *o);
  o->n_beads = 3;
  o->method = MS_METHOD_IMPLICIT;
  o->dt = 2 * M_PI / 200;
  o->level = MS_FCM_FULL;
  ms_field_params_default(&o->field);
}

static void scene_params(const scene_opts *o, ms_swimmer_params *sp, ms_field_params *fp) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = o->n_beads;
  if (o->method == MS_METHOD_EXPLICIT) {
    d.Mn = 1.0;
    d.Sp = 6.0;
  }
  if (o->omega > 0) d.omega = o->omega;
  *fp = o->field;
  assert_status(ms_dimensionless_to_params(&d, sp, fp), MS_OK);
  sp->sphere_radius = 2.0;
}

static ms_status scene_try(scene *s, const scene_opts *o, char *msg, size_t msglen) {
  memset(s, 0, sizeof *s);
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = o->n_beads;
  if (o->method == MS_METHOD_EXPLICIT) tf_spec_soft(&spec);
  if (o->omega > 0) spec.d.omega = o->omega;
  spec.field = o->field;
  spec.sphere_radius = 2.0;
  spec.fluid.level = o->level;
  spec.stepper.method = o->method;
  spec.stepper.dt = o->dt;
  spec.stepper.t0 = o->t0;
  spec.stepper.tol = o->tol;
  spec.centre[0][2] = o->z;
  if (o->tweak) o->tweak(&spec);
  tf_scene f;
  ms_status st = tf_scene_make(&spec, &f, msg, msglen);
  if (st == MS_OK) *s = (scene){f.sw[0], f.field, f.fluid, f.st, f.np, f};
  return st;
}

static void scene_make(scene *s, const scene_opts *o) {
  char msg[256];
  ms_status st = scene_try(s, o, msg, sizeof msg);
  if (st != MS_OK) print_error("scene: %s\n", msg);
  assert_status(st, MS_OK);
}

static void scene_free(scene *s) {
  tf_scene_free(&s->tf);
  memset(s, 0, sizeof *s);
}

/* The complete integrator state as bytes, to prove a failed call changed nothing. */
static unsigned char *state_bytes(const ms_stepper *st, size_t *len) {
  unsigned char *b = tf_state_bytes(st, len);
  assert_non_null(b);
  return b;
}

static inline double *positions(const scene *s) {
  double *p = malloc(3 * s->np * sizeof(double));
  assert_non_null(p);
  assert_status(ms_swimmer_get_positions(s->sw, p, 3 * s->np), MS_OK);
  return p;
}

static void assert_contains(const char *msg, const char *what) {
  if (!strstr(msg, what)) {
    print_error("message \"%s\" does not contain \"%s\"\n", msg, what);
    fail();
  }
}

/* ---------------------------------------------------------------------- */

/* Two swimmers created and never placed sit on top of each other: the
 * create says so and names the first touching pair, by scene index and by
 * swimmer. */
static void test_create_names_overlapping_pair(void **state) {
  (void)state;
  scene_opts o;
  opts_default(&o);
  ms_swimmer_params sp;
  ms_field_params fp;
  scene_params(&o, &sp, &fp);
  ms_swimmer *two[2];
  assert_status(ms_swimmer_create(&sp, &two[0]), MS_OK);
  assert_status(ms_swimmer_create(&sp, &two[1]), MS_OK);
  ms_field *field;
  assert_status(ms_field_create(&fp, &field), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  ms_fluid *fluid;
  assert_status(ms_fluid_create_for_swimmers(&qp, two, 2, &fluid), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  ms_stepper *st = (ms_stepper *)&tp;
  char msg[256];
  assert_status(ms_stepper_create_ex(&tp, two, 2, field, fluid, &st, msg, sizeof msg),
                MS_ERR_OVERLAP);
  assert_null(st);
  test_note("%s\n", msg);
  /* bead 0 of swimmer 0 (particle 0) lies on bead 0 of swimmer 1 (particle 4) */
  assert_contains(msg, "particles 0 (swimmer 0's bead 0) and 4 (swimmer 1's bead 0)");
  assert_contains(msg, "touch");
  /* other failures are explained too; success clears the message */
  tp.length_tol = 0.7;
  assert_status(ms_stepper_create_ex(&tp, two, 2, field, fluid, &st, msg, sizeof msg),
                MS_ERR_INVALID);
  assert_contains(msg, "length_tol");
  ms_stepper_params_default(&tp);
  ms_swimmer *twice[2] = {two[0], two[0]};
  assert_status(ms_stepper_create_ex(&tp, twice, 2, field, fluid, &st, msg, sizeof msg),
                MS_ERR_INVALID);
  assert_contains(msg, "same");
  assert_status(ms_stepper_create_ex(&tp, two, 1, field, fluid, &st, msg, sizeof msg),
                MS_ERR_SIZE);
  assert_contains(msg, "fluid");
  const double c2[3] = {0, 50, 0};
  assert_status(ms_swimmer_place(two[1], c2, identity), MS_OK);
  assert_status(ms_stepper_create_ex(&tp, two, 2, field, fluid, &st, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_field_destroy(field);
  ms_swimmer_destroy(two[0]);
  ms_swimmer_destroy(two[1]);
}

/* Replaces the one occurrence of the double `was` in a saved state by
 * `now` and fixes the checksum (the last 8 bytes). */
static void forge_double(unsigned char *b, size_t len, double was, double now) {
  size_t at = 0;
  int found = 0;
  for (size_t i = 32; i + 8 <= len - 8; i++)
    if (memcmp(b + i, &was, 8) == 0) {
      at = i;
      found++;
    }
  assert_int_equal(found, 1);
  memcpy(b + at, &now, 8);
  uint64_t sum = tf_fnv1a(b, len - 8);
  memcpy(b + len - 8, &sum, 8);
}

/* Once |t| / dt passed about 2^52, t + h no longer moved the time:
 * ms_stepper_step returned MS_OK with the time frozen and
 * ms_stepper_advance(t0 + 1) never returned, for both methods. Now a time
 * more than 2^32 steps from 0 is refused with a message, at create, at
 * advance and at restore; the alarm turns a hang into a failure. */
static void test_large_time_refused(void **state) {
  (void)state;
  alarm(60); /* the whole test takes well under a second */
  const double t0s[3] = {1e15, 1e17, 1e20};
  for (int m = 0; m < 3; m++) {
    for (int k = 0; k < 3; k++) {
      scene_opts o;
      opts_default(&o);
      o.method = m == 1 ? MS_METHOD_EXPLICIT : MS_METHOD_IMPLICIT;
      o.dt = m == 1 ? 5e-4 : 0.0; /* implicit: the default step */
      o.tol = m == 2 ? 1e-4 : 0.0;
      o.t0 = t0s[k];
      scene s;
      char msg[256] = "";
      ms_status st = scene_try(&s, &o, msg, sizeof msg);
      if (st == MS_OK) {
        /* before the fix: never returns (the alarm ends the test) */
        st = ms_stepper_advance(s.st, t0s[k] + 1);
        snprintf(msg, sizeof msg, "%s", ms_stepper_last_error(s.st));
      }
      assert_status(st, MS_ERR_INVALID);
      assert_contains(msg, "t0 = ");
      assert_contains(msg, "2^32");
      scene_free(&s);
    }
  }
  /* just inside the limit the step works and moves the time by dt to
   * 2^-21 of it; a target beyond the limit is refused before any step */
  scene_opts o;
  opts_default(&o);
  o.dt = 0.01;
  o.t0 = 0x1p31 * o.dt;
  scene s;
  scene_make(&s, &o);
  assert_status(ms_stepper_step(s.st), MS_OK);
  assert_close(ms_stepper_time(s.st) - o.t0, o.dt, 0x1p-21, 0);
  double t = ms_stepper_time(s.st);
  assert_status(ms_stepper_advance(s.st, 0x1p33 * o.dt), MS_ERR_INVALID);
  assert_contains(ms_stepper_last_error(s.st), "t_end");
  assert_true(ms_stepper_time(s.st) == t);
  scene_free(&s);

  /* a checkpoint forged to t = 1e300 reached the same frozen state */
  opts_default(&o);
  scene_make(&s, &o);
  assert_status(ms_stepper_advance(s.st, 0.25), MS_OK);
  size_t len;
  unsigned char *ck = state_bytes(s.st, &len);
  unsigned char *keep = state_bytes(s.st, &len);
  forge_double(ck, len, 0.25, 1e300);
  ms_status st = ms_stepper_restore(s.st, ck, len);
  if (st == MS_OK) {
    /* what happened before the fix: the steps succeed, the time stays */
    t = ms_stepper_time(s.st);
    st = ms_stepper_step(s.st);
    assert_true(st != MS_OK || ms_stepper_time(s.st) > t);
  }
  assert_status(st, MS_ERR_FORMAT);
  assert_contains(ms_stepper_last_error(s.st), "t = 1.0000000000000001e+300");
  unsigned char *now = state_bytes(s.st, &len);
  assert_memory_equal(now, keep, len);
  free(now);
  free(keep);
  free(ck);
  scene_free(&s);
  alarm(0);
}

/* A planar field through the callback, which a test can make fail: once
 * armed, the next evaluation returns twice the field and the one after it
 * a failure. The step that meets it has by then refreshed its cached
 * magnetic Jacobian with the wrong field whenever that Jacobian was due. */
typedef struct sabotage {
  double H0, h0, omega;
  int armed, calls;
} sabotage;

static ms_status sabotaged_field(double t, double H[3], void *user) {
  sabotage *sb = user;
  double f = 1.0;
  if (sb->armed) {
    if (sb->calls++ > 0) return MS_ERR_CALLBACK;
    f = 2.0;
  }
  H[0] = -f * sb->H0;
  H[1] = -f * sb->H0 * sb->h0 * cos(sb->omega * t);
  H[2] = 0.0;
  return MS_OK;
}

/* A failed implicit step changed the cached magnetic Jacobian (and its
 * age): continuing after the failure differed from restoring the state
 * saved before it and continuing (by 8.9e-16 in the attack's run). The
 * failure now leaves the whole state as it was, so both continuations are
 * the same to the bit, with fixed and with adaptive steps. Each round
 * saves, fails one step, takes one good step, restores the save, takes the
 * same good step and compares; 25 rounds pass the refresh of the cached
 * Jacobian (every 20 steps) at least once. */
static void test_failed_step_keeps_state(void **state) {
  (void)state;
  for (int adaptive = 0; adaptive < 2; adaptive++) {
    scene_opts o;
    opts_default(&o);
    o.tol = adaptive ? 1e-4 : 0.0;
    ms_swimmer_params sp;
    ms_field_params fp;
    scene_params(&o, &sp, &fp);
    sabotage sb = {fp.H0, fp.h0, fp.omega, 0, 0};
    o.field.kind = MS_FIELD_CALLBACK;
    o.field.callback = sabotaged_field;
    o.field.user = &sb;
    scene s;
    scene_make(&s, &o);
    for (int i = 0; i < 5; i++) assert_status(ms_stepper_step(s.st), MS_OK);
    size_t len;
    for (int round = 0; round < 25; round++) {
      unsigned char *before = state_bytes(s.st, &len);
      sb.armed = 1;
      sb.calls = 0;
      assert_status(ms_stepper_step(s.st), MS_ERR_CALLBACK);
      sb.armed = 0;
      /* the state is the saved one, apart from the work counters */
      assert_status(ms_stepper_step(s.st), MS_OK);
      double *p1 = positions(&s);
      double t1 = ms_stepper_time(s.st), dt1 = ms_stepper_dt(s.st);
      assert_status(ms_stepper_restore(s.st, before, len), MS_OK);
      assert_status(ms_stepper_step(s.st), MS_OK);
      double *p2 = positions(&s);
      assert_memory_equal(p1, p2, 3 * s.np * sizeof(double));
      assert_true(ms_stepper_time(s.st) == t1);
      assert_true(ms_stepper_dt(s.st) == dt1);
      free(p1);
      free(p2);
      free(before);
    }
    scene_free(&s);
  }
}

/* Eight swimmers of 9 beads side by side, magnetically coupled: 72 beads,
 * above the 64 up to which the dipoles are solved densely, so the solve is
 * the warm-started conjugate gradient. Forces level (the magnetics are the
 * subject, and its fluid solves are the cheapest); the field through the
 * sabotage callback (disarmed unless a test arms it). */
typedef struct flock {
  ms_swimmer *sw[8];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
} flock;

static void flock_make(flock *f, sabotage *sb) {
  memset(f, 0, sizeof *f);
  scene_opts o;
  opts_default(&o);
  o.n_beads = 9;
  ms_swimmer_params sp;
  ms_field_params fp;
  scene_params(&o, &sp, &fp);
  *sb = (sabotage){fp.H0, fp.h0, fp.omega, 0, 0};
  fp.kind = MS_FIELD_CALLBACK;
  fp.callback = sabotaged_field;
  fp.user = sb;
  for (int k = 0; k < 8; k++) {
    assert_status(ms_swimmer_create(&sp, &f->sw[k]), MS_OK);
    /* a 2 x 4 block, 7 radii apart across the chains */
    const double c[3] = {0, 7.0 * (k % 4), 7.0 * (k / 4)};
    assert_status(ms_swimmer_place(f->sw[k], c, identity), MS_OK);
    f->np += ms_swimmer_n_particles(f->sw[k]);
  }
  assert_status(ms_field_create(&fp, &f->field), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = MS_FCM_FORCES;
  assert_status(ms_fluid_create_for_swimmers(&qp, f->sw, 8, &f->fluid), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.dt = 2 * M_PI / 200;
  tp.tol = 0;
  char msg[256];
  /* the dense coupled method's checkpoint (its 8 clusters would otherwise
   * take the clustered path, which has none) */
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = MS_PATH_DENSE;
  ms_status st =
      ms_stepper_create_path(&tp, &pp, f->sw, 8, f->field, f->fluid, &f->st, msg, sizeof msg);
  if (st != MS_OK) print_error("flock: %s\n", msg);
  assert_status(st, MS_OK);
}

static void flock_free(flock *f) {
  ms_stepper_destroy(f->st);
  ms_fluid_destroy(f->fluid);
  ms_field_destroy(f->field);
  for (int k = 0; k < 8; k++) ms_swimmer_destroy(f->sw[k]);
}

static double *flock_positions(const flock *f) {
  double *p = malloc(3 * f->np * sizeof(double)), *q = p;
  assert_non_null(p);
  for (int k = 0; k < 8; k++) {
    size_t n = ms_swimmer_n_particles(f->sw[k]);
    assert_status(ms_swimmer_get_positions(f->sw[k], q, 3 * n), MS_OK);
    q += 3 * n;
  }
  return p;
}

/* docs/api.md promises bit-for-bit checkpoints, but with more than 64
 * coupled beads a restart of 8 coupled swimmers differed by 1.3e-13 a: the
 * iterative dipole solve warm-starts from the last solution, which was not
 * saved. Now it is part of the state: run, save, continue, against a new
 * stepper restored from the save and continued, to the bit. The original
 * run also meets a failing step and an evaluation after the save, neither
 * of which may change what follows. */
static void test_coupled_checkpoint_bit_for_bit(void **state) {
  (void)state;
  sabotage sa, sb;
  flock a, b;
  flock_make(&a, &sa);
  flock_make(&b, &sb);
  for (int i = 0; i < 4; i++) assert_status(ms_stepper_step(a.st), MS_OK);
  size_t len;
  unsigned char *ck = state_bytes(a.st, &len);
  sa.armed = 1;
  sa.calls = 0;
  assert_status(ms_stepper_step(a.st), MS_ERR_CALLBACK);
  sa.armed = 0;
  double *moments = malloc(3 * a.np * sizeof(double));
  ms_evaluation ev = {.moment = moments};
  assert_status(ms_stepper_evaluate(a.st, &ev, a.np), MS_OK);
  for (int i = 0; i < 4; i++) assert_status(ms_stepper_step(a.st), MS_OK);
  assert_status(ms_stepper_restore(b.st, ck, len), MS_OK);
  for (int i = 0; i < 4; i++) assert_status(ms_stepper_step(b.st), MS_OK);
  double *pa = flock_positions(&a), *pb = flock_positions(&b);
  double worst = 0;
  for (size_t i = 0; i < 3 * a.np; i++)
    if (fabs(pa[i] - pb[i]) > worst) worst = fabs(pa[i] - pb[i]);
  test_note("largest difference after the restart: %.3g bead radii\n", worst);
  assert_memory_equal(pa, pb, 3 * a.np * sizeof(double));
  free(pa);
  free(pb);
  free(moments);
  free(ck);
  flock_free(&a);
  flock_free(&b);
}

/* One change each to a parameter that changes the equations (omega and
 * mu0 with Sp and Mn moved so that kappa and H0 stay as they were). */
static void tw_level(tf_spec *s) { s->fluid.level = MS_FCM_FORCES; }
static void tw_backend(tf_spec *s) { s->fluid.backend = MS_FLUID_WALL; }
static void tw_viscosity(tf_spec *s) { s->d.viscosity = 1.5; }
static void tw_kind(tf_spec *s) { s->field.kind = MS_FIELD_ROTATING; }
static void tw_H0(tf_spec *s) { s->d.Mn = 11.0; }
static void tw_h0(tf_spec *s) { s->d.h0 = 0.5; }
static void tw_omega(tf_spec *s) {
  s->d.omega = 1.25;
  s->d.Sp *= pow(1.25, 0.25); /* K_b ~ omega / Sp^4 */
}
static void tw_phase(tf_spec *s) { s->field.phase = 0.5; }
static void tw_mu0(tf_spec *s) {
  s->d.mu0 = 4.0;
  s->d.Mn *= 4.0; /* H0 ~ sqrt(Mn / mu0) */
}
static void tw_penalty(tf_spec *s) { s->stepper.penalty_scale = 2.0; }
static void tw_length_tol(tf_spec *s) { s->stepper.length_tol = 2e-3; }
static void tw_coupling(tf_spec *s) { s->stepper.magnetic_cross_coupling = 0; }
/* ... and to settings of how finely the same equations are solved, which
 * the restoring stepper decides */
static void tw_numerics(tf_spec *s) {
  s->fluid.stresslet_tol = 1e-12;
  s->fluid.dense_max = 0;
  s->stepper.dt = 0.01;
  s->stepper.newton_tol = 1e-11;
  s->stepper.newton_max_iter = 20;
  s->stepper.t0 = 7.0;
}

/* A checkpoint of another scene was accepted: the check covered the
 * particles, links and method, not the fluid or the field, so a
 * forces-level checkpoint read into a full-level stepper and a planar-field
 * one into a rotating-field scene with MS_OK. Every parameter that changes
 * the equations is now in the check, and the refusal names it; the
 * numerical settings are the restoring stepper's (stepper.h). */
static void test_checkpoint_of_another_scene(void **state) {
  (void)state;
  struct {
    void (*tweak)(tf_spec *);
    const char *named;
  } cases[] = {
      {tw_level, "fluid level"},     {tw_backend, "fluid backend"}, {tw_viscosity, "fluid viscosity"},
      {tw_kind, "field kind"},       {tw_H0, "field H0"},           {tw_h0, "field h0"},
      {tw_omega, "field omega"},     {tw_phase, "field phase"},     {tw_mu0, "field mu0"},
      {tw_penalty, "penalty_scale"}, {tw_length_tol, "length_tol"},
      {tw_coupling, "magnetic_cross_coupling"}, {tw_numerics, NULL},
  };
  scene_opts o;
  opts_default(&o);
  o.level = MS_FCM_TORQUES; /* the wall takes forces and torques only */
  o.z = 5.0;                /* above the wall's z = 0 */
  scene a;
  scene_make(&a, &o);
  assert_status(ms_stepper_advance(a.st, 0.25), MS_OK);
  size_t len;
  unsigned char *ck = state_bytes(a.st, &len);
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    o.tweak = cases[k].tweak;
    scene b;
    scene_make(&b, &o);
    size_t lb;
    unsigned char *keep = state_bytes(b.st, &lb);
    ms_status st = ms_stepper_restore(b.st, ck, len);
    if (!cases[k].named) {
      assert_status(st, MS_OK);
      /* the restoring stepper's step is the one in use */
      assert_true(ms_stepper_dt(b.st) == 0.01);
      assert_status(ms_stepper_step(b.st), MS_OK);
      assert_close(ms_stepper_time(b.st), 0.26, 1e-15, 0);
    } else {
      if (st == MS_OK) print_error("a checkpoint with another %s was accepted\n", cases[k].named);
      assert_status(st, MS_ERR_FORMAT);
      assert_contains(ms_stepper_last_error(b.st), cases[k].named);
      unsigned char *now = state_bytes(b.st, &lb);
      assert_memory_equal(now, keep, lb);
      free(now);
    }
    free(keep);
    scene_free(&b);
  }
  free(ck);
  scene_free(&a);
}

/* Restore overwrote the step: a stepper made with dt = 0.001 and restored
 * from a state saved at dt = 0.05 ran at 0.05, so restarting with a smaller
 * step after a failure brought the failing step back. The step settings are
 * now the restoring stepper's; with the same settings the run continues to
 * the bit, the adaptive controller's next step included. */
static void test_restore_keeps_callers_step(void **state) {
  (void)state;
  for (int adaptive = 0; adaptive < 2; adaptive++) {
    scene_opts o;
    opts_default(&o);
    o.dt = 0.05;
    o.tol = adaptive ? 1e-4 : 0.0;
    scene a, same, finer;
    scene_make(&a, &o);
    scene_make(&same, &o);
    o.dt = 0.001;
    scene_make(&finer, &o);
    assert_status(ms_stepper_advance(a.st, 0.5), MS_OK);
    size_t len;
    unsigned char *ck = state_bytes(a.st, &len);
    assert_status(ms_stepper_restore(finer.st, ck, len), MS_OK);
    assert_true(ms_stepper_dt(finer.st) == 0.001);
    double t = ms_stepper_time(finer.st);
    assert_status(ms_stepper_step(finer.st), MS_OK);
    /* adaptive: the first step is dt, taken or refined, never larger */
    if (adaptive)
      assert_true(ms_stepper_time(finer.st) - t <= 0.001 * (1 + 1e-12));
    else
      assert_close(ms_stepper_time(finer.st) - t, 0.001, 1e-12, 0);
    assert_status(ms_stepper_restore(same.st, ck, len), MS_OK);
    assert_true(ms_stepper_dt(same.st) == ms_stepper_dt(a.st));
    for (int i = 0; i < 3; i++) {
      assert_status(ms_stepper_step(a.st), MS_OK);
      assert_status(ms_stepper_step(same.st), MS_OK);
    }
    double *pa = positions(&a), *ps = positions(&same);
    assert_memory_equal(pa, ps, 3 * a.np * sizeof(double));
    free(pa);
    free(ps);
    free(ck);
    scene_free(&a);
    scene_free(&same);
    scene_free(&finer);
  }
}

/* Whether name is a writer's temporary of the checkpoint `base` as the
 * header documents it: base.tmp.<pid>.<8 hex digits>. */
static int is_temporary_of(const char *name, const char *base) {
  size_t n = strlen(base);
  if (strncmp(name, base, n) != 0 || strncmp(name + n, ".tmp.", 5) != 0) return 0;
  const char *p = name + n + 5;
  if (!(*p >= '0' && *p <= '9')) return 0;
  while (*p >= '0' && *p <= '9') p++;
  if (*p++ != '.') return 0;
  for (int k = 0; k < 8; k++, p++)
    if (!((*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'f'))) return 0;
  return *p == '\0';
}

/* Removes the directory's temporaries of `base` (what a user does after a
 * writer was killed) and returns how many there were; any other file but
 * base itself fails the test. */
static int remove_temporaries(const char *dir, const char *base) {
  DIR *d = opendir(dir);
  assert_non_null(d);
  int n = 0;
  struct dirent *e;
  char path[512];
  while ((e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || !strcmp(e->d_name, base))
      continue;
    if (!is_temporary_of(e->d_name, base)) {
      print_error("stray file %s in %s\n", e->d_name, dir);
      fail();
    }
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    assert_int_equal(unlink(path), 0);
    n++;
  }
  closedir(d);
  return n;
}

/* Writes the checkpoint n times (or forever with n < 0); the exit status
 * is the number of failed writes (at most 255). A child process. */
static void writer(ms_stepper *st, const char *path, int n) {
  int failed = 0;
  for (int i = 0; n < 0 || i < n; i++)
    if (ms_stepper_checkpoint_write(st, path) != MS_OK && failed < 255) failed++;
  _exit(failed);
}

/* Two writers on one checkpoint path shared the temporary `<path>.tmp`:
 * with two writers a reader saw 21-32 of 400-550 reads fail (empty or
 * half-written files at the final path) and a quarter of the writes failed
 * with MS_ERR_IO. Now each writer has its own temporary: two processes
 * write states of two different times 150 times each while this one reads;
 * every write succeeds and every read gets one of the two states whole.
 * Then writers killed with SIGKILL in the middle of their writes: the
 * checkpoint at the path is always whole, and what they leave behind is
 * only temporaries named as the header says. */
static void test_checkpoint_writers(void **state) {
  (void)state;
  alarm(240);
  char dir[] = "/tmp/ms_writers_XXXXXX";
  assert_non_null(mkdtemp(dir));
  char path[256];
  snprintf(path, sizeof path, "%s/ck.bin", dir);
  scene_opts o;
  opts_default(&o);
  scene a, b, r;
  scene_make(&a, &o);
  scene_make(&b, &o);
  scene_make(&r, &o);
  assert_status(ms_stepper_advance(a.st, 0.2), MS_OK);
  assert_status(ms_stepper_advance(b.st, 0.4), MS_OK);
  assert_status(ms_stepper_checkpoint_write(a.st, path), MS_OK);
  pid_t w[2];
  for (int k = 0; k < 2; k++) {
    w[k] = fork();
    assert_true(w[k] >= 0);
    if (w[k] == 0) writer(k ? b.st : a.st, path, 150);
  }
  int reads = 0, bad = 0, running = 2, status[2] = {-1, -1};
  while (running > 0 || reads < 20) {
    ms_status st = ms_stepper_checkpoint_read(r.st, path);
    double t = ms_stepper_time(r.st);
    if (st != MS_OK || !(t == 0.2 || t == 0.4)) {
      if (bad == 0) print_error("read %d: %s (%s), t = %g\n", reads, ms_status_name(st),
                                ms_stepper_last_error(r.st), t);
      bad++;
    }
    reads++;
    for (int k = 0; k < 2; k++)
      if (status[k] < 0 && waitpid(w[k], &status[k], WNOHANG) == w[k]) running--;
  }
  test_note("%d reads while two processes wrote 150 checkpoints each, %d bad\n", reads, bad);
  for (int k = 0; k < 2; k++) {
    assert_true(WIFEXITED(status[k]));
    assert_int_equal(WEXITSTATUS(status[k]), 0); /* no failed write */
  }
  assert_int_equal(bad, 0);
  assert_int_equal(remove_temporaries(dir, "ck.bin"), 0);

  /* kills in the middle of writing: 20 writers, each killed after 0 to
   * 19 ms of writing in a loop */
  int strays = 0;
  for (int k = 0; k < 20; k++) {
    pid_t p = fork();
    assert_true(p >= 0);
    if (p == 0) writer(k % 2 ? b.st : a.st, path, -1);
    struct timespec nap = {0, 1000000L * k};
    nanosleep(&nap, NULL);
    assert_int_equal(kill(p, SIGKILL), 0);
    int ws;
    assert_int_equal(waitpid(p, &ws, 0), p);
    assert_true(WIFSIGNALED(ws));
    assert_status(ms_stepper_checkpoint_read(r.st, path), MS_OK);
    double t = ms_stepper_time(r.st);
    assert_true(t == 0.2 || t == 0.4);
    strays += remove_temporaries(dir, "ck.bin");
  }
  test_note("20 writers killed mid-run left %d temporaries behind\n", strays);
  assert_true(strays <= 20);
  assert_int_equal(unlink(path), 0);
  assert_int_equal(rmdir(dir), 0);
  scene_free(&a);
  scene_free(&b);
  scene_free(&r);
  alarm(0);
}

/* ms_swimmer_place at a centre of 1e16 returned MS_OK with touching beads
 * (positions there are 2 apart in steps of 2), while set_positions with
 * the same positions returned MS_ERR_OVERLAP. One test now decides both:
 * at every centre from 1 to 1e20, along each axis and a diagonal, a place
 * that succeeds gives positions set_positions accepts, and the far centres
 * are refused with a message naming the pair. */
static void test_place_far_away(void **state) {
  (void)state;
  scene_opts o;
  opts_default(&o);
  ms_swimmer_params sp;
  ms_field_params fp;
  scene_params(&o, &sp, &fp);
  ms_swimmer *w;
  assert_status(ms_swimmer_create(&sp, &w), MS_OK);
  size_t np = ms_swimmer_n_particles(w);
  double *pos = malloc(3 * np * sizeof(double)), *keep = malloc(3 * np * sizeof(double));
  const double dirs[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.6, -0.8, 0}};
  int refused = 0;
  for (int k = 0; k <= 20; k++) {
    for (int d = 0; d < 4; d++) {
      double c[3];
      for (int j = 0; j < 3; j++) c[j] = pow(10.0, k) * dirs[d][j];
      assert_status(ms_swimmer_get_positions(w, keep, 3 * np), MS_OK);
      ms_status st = ms_swimmer_place(w, c, identity);
      if (st == MS_OK) {
        assert_status(ms_swimmer_get_positions(w, pos, 3 * np), MS_OK);
        ms_status back = ms_swimmer_set_positions(w, pos, 3 * np);
        if (back != MS_OK)
          print_error("placed at 1e%d (direction %d), set_positions: %s\n", k, d,
                      ms_swimmer_last_error(w));
        assert_status(back, MS_OK);
      } else {
        assert_status(st, MS_ERR_OVERLAP);
        assert_contains(ms_swimmer_last_error(w), "particles ");
        assert_status(ms_swimmer_get_positions(w, pos, 3 * np), MS_OK);
        assert_memory_equal(pos, keep, 3 * np * sizeof(double)); /* unchanged */
        refused++;
      }
    }
  }
  /* beads 2 apart are lost in steps of 2 from 2^53 = 9e15 on */
  const double far[3] = {1e16, 0, 0};
  assert_status(ms_swimmer_place(w, far, identity), MS_ERR_OVERLAP);
  test_note("%d of 84 far placements refused: %s\n", refused, ms_swimmer_last_error(w));
  /* the chain runs along x (the identity frame): centres far along x or
   * the diagonal lose it from 1e16 to 1e20, far along y or z they do not */
  assert_int_equal(refused, 2 * 5);
  /* set_positions names its pair too */
  const double c0[3] = {0, 0, 0};
  assert_status(ms_swimmer_place(w, c0, identity), MS_OK);
  assert_status(ms_swimmer_get_positions(w, pos, 3 * np), MS_OK);
  pos[3] = pos[0] + 1.0; /* bead 1 onto bead 0 */
  assert_status(ms_swimmer_set_positions(w, pos, 3 * np), MS_ERR_OVERLAP);
  assert_contains(ms_swimmer_last_error(w), "particles 0 and 1 touch");
  /* a link lost against the chain's own positions is refused at create */
  ms_swimmer_params tiny = sp;
  tiny.link_length = 1e-16;
  char msg[256];
  assert_status(ms_swimmer_params_check(&tiny, msg, sizeof msg), MS_ERR_INVALID);
  assert_contains(msg, "link_length");
  ms_swimmer *t = (ms_swimmer *)&tiny;
  assert_status(ms_swimmer_create(&tiny, &t), MS_ERR_INVALID);
  assert_null(t);
  free(pos);
  free(keep);
  ms_swimmer_destroy(w);
}

/* ms_dimensionless_to_params returned MS_OK for omega = 4.9e-324 and
 * ms_field_create then refused the field it wrote ("period overflows"); and
 * Sp = -3 was refused with no word of which number was wrong. The
 * conversion now checks what it gives as the creates would: over a sweep
 * of extreme but finite inputs, a conversion that succeeds gives a swimmer
 * and a field that are created, ms_dimensionless_check() returns the same
 * status, and its message names the input and its range. */
static void test_conversion_gives_accepted_params(void **state) {
  (void)state;
  const double extremes[] = {4.9e-324, 1e-310, 1e-300, 1e-150, 1e-20, 1e20, 1e150, 1e300, 1.7e308};
  const size_t ne = sizeof extremes / sizeof extremes[0];
  int converted = 0, refused = 0;
  for (int field = 0; field < 11; field++) {
    if (field == 7) continue; /* chi: (0, 6) only */
    for (size_t k = 0; k < ne; k++) {
      ms_dimensionless d;
      ms_dimensionless_default(&d);
      double *v[11] = {&d.Mn, &d.Sp, &d.h0, &d.C_over_kappa, &d.R_over_L, &d.bead_radius,
                       &d.link_length, &d.chi, &d.viscosity, &d.mu0, &d.omega};
      *v[field] = extremes[k];
      ms_swimmer_params sp;
      ms_field_params fp;
      ms_field_params_default(&fp);
      ms_status st = ms_dimensionless_to_params(&d, &sp, &fp);
      char msg[256];
      assert_status(ms_dimensionless_check(&d, msg, sizeof msg), st);
      if (st != MS_OK) {
        assert_true(strlen(msg) > 10);
        refused++;
        continue;
      }
      converted++;
      ms_swimmer *w;
      ms_field *f;
      ms_status sw = ms_swimmer_create(&sp, &w), sf = ms_field_create(&fp, &f);
      if (sw != MS_OK || sf != MS_OK) {
        char why[256] = "";
        if (sf != MS_OK) ms_field_params_check(&fp, why, sizeof why);
        else ms_swimmer_params_check(&sp, why, sizeof why);
        print_error("input %d = %g converted, then refused: %s\n", field, extremes[k], why);
      }
      assert_status(sw, MS_OK);
      assert_status(sf, MS_OK);
      ms_swimmer_destroy(w);
      ms_field_destroy(f);
    }
  }
  test_note("%d extreme inputs converted, %d refused\n", converted, refused);
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.omega = 4.9e-324;
  char msg[256];
  assert_status(ms_dimensionless_check(&d, msg, sizeof msg), MS_ERR_INVALID);
  assert_contains(msg, "period");
  ms_dimensionless_default(&d);
  d.Sp = -3;
  assert_status(ms_dimensionless_check(&d, msg, sizeof msg), MS_ERR_INVALID);
  assert_contains(msg, "Sp = -3 must be > 0");
  ms_dimensionless_default(&d);
  d.chi = 7;
  assert_status(ms_dimensionless_check(&d, msg, sizeof msg), MS_ERR_INVALID);
  assert_contains(msg, "chi = 7 must be in (0, 6)");
  d.chi = NAN;
  assert_status(ms_dimensionless_check(&d, msg, sizeof msg), MS_ERR_NONFINITE);
  assert_contains(msg, "chi is not finite");
  ms_dimensionless_default(&d);
  assert_status(ms_dimensionless_check(&d, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  assert_status(ms_dimensionless_check(NULL, msg, sizeof msg), MS_ERR_NULL);
}

int main(int argc, char **argv) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_create_names_overlapping_pair),
      cmocka_unit_test(test_large_time_refused),
      cmocka_unit_test(test_failed_step_keeps_state),
      cmocka_unit_test(test_coupled_checkpoint_bit_for_bit),
      cmocka_unit_test(test_checkpoint_of_another_scene),
      cmocka_unit_test(test_restore_keeps_callers_step),
      cmocka_unit_test(test_checkpoint_writers),
      cmocka_unit_test(test_place_far_away),
      cmocka_unit_test(test_conversion_gives_accepted_params),
  };
  if (argc > 1) cmocka_set_test_filter(argv[1]); /* one test by name, when debugging */
  return cmocka_run_group_tests(tests, NULL, NULL);
}
