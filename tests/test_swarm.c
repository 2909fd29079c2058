/* The clustered path (lib/swarm.c, docs/swarm.md#stepping) against the dense
 * coupled method on a few swimmers; its failures, its parameters, the
 * automatic choice of the path and the memory limit. */
#include "ms_test.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

#define MAXS 8

typedef struct swarm_scene {
  size_t S;
  ms_swimmer *sw[MAXS];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  double T, L;
} swarm_scene;

static uint64_t rng_next(uint64_t *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return *s >> 11;
}
static double rng_unit(uint64_t *s) { return (double)rng_next(s) / 9007199254740992.0; }

typedef struct scene_spec {
  size_t S;
  double spacing; /* lattice spacing in filament lengths */
  double jitter;  /* largest shift of a swimmer, in filament lengths */
  ms_fcm_level level;
  double tol;
  ms_field_fn callback; /* NULL: the planar field */
  void *user;
} scene_spec;

/* S paper swimmers (ms_dimensionless_default) with their spheres on a
 * square lattice `spacing` L apart, jittered by up to `jitter` L and turned
 * in the field's plane by up to 0.2 rad (seeded), in the planar field. */
static void scene_make(swarm_scene *sc, const scene_spec *sp, ms_stepper_path path) {
  memset(sc, 0, sizeof *sc);
  sc->S = sp->S;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params swp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &swp, &fp), MS_OK);
  if (sp->callback) {
    fp.kind = MS_FIELD_CALLBACK;
    fp.callback = sp->callback;
    fp.user = sp->user;
  }
  assert_status(ms_field_create(&fp, &sc->field), MS_OK);
  sc->T = ms_field_period(sc->field);
  assert_status(ms_swimmer_params_derived(&swp, &sc->L, NULL), MS_OK);
  uint64_t seed = 20261218;
  for (size_t k = 0; k < sp->S; k++) {
    assert_status(ms_swimmer_create(&swp, &sc->sw[k]), MS_OK);
    /* side by side `spacing` apart, head to tail a filament length more */
    double c[3] = {(double)(k / 2) * (sp->spacing + 1) * sc->L,
                   (double)(k % 2) * sp->spacing * sc->L, 0.0};
    for (int e = 0; e < 3; e++) c[e] += (rng_unit(&seed) - 0.5) * 2 * sp->jitter * sc->L;
    double a = sp->jitter > 0 ? (rng_unit(&seed) - 0.5) * 0.4 : 0.0;
    double frame[9] = {cos(a), sin(a), 0, -sin(a), cos(a), 0, 0, 0, 1};
    assert_status(ms_swimmer_place(sc->sw[k], c, frame), MS_OK);
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = d.viscosity;
  qp.level = sp->level;
  assert_status(ms_fluid_create_for_swimmers(&qp, sc->sw, sp->S, &sc->fluid), MS_OK);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  if (sp->tol > 0) p.tol = sp->tol;
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = path;
  char msg[256];
  ms_status st = ms_stepper_create_path(&p, &pp, sc->sw, sp->S, sc->field, sc->fluid, &sc->st,
                                        msg, sizeof msg);
  if (st != MS_OK) print_error("create: %s\n", msg);
  assert_status(st, MS_OK);
  assert_int_equal(ms_stepper_get_path(sc->st), path);
}

static void scene_free(swarm_scene *sc) {
  ms_stepper_destroy(sc->st);
  ms_fluid_destroy(sc->fluid);
  for (size_t k = 0; k < sc->S; k++) ms_swimmer_destroy(sc->sw[k]);
  ms_field_destroy(sc->field);
}

/* All particle positions of the scene, swimmer after swimmer (16 each). */
static void positions(const swarm_scene *sc, double *x) {
  for (size_t k = 0; k < sc->S; k++) assert_status(ms_swimmer_get_positions(sc->sw[k], x + 48 * k, 48), MS_OK);
}

/* The clustered path against the dense one from the straight start, at
 * the torques level (the full level's stresslet coupling between clusters
 * is docs/swarm.md's open item): 2 swimmers side by side 1.5 L apart over a
 * period, 4 (two such pairs head to tail) over a quarter (the reduced
 * version of docs/swarm.md's table). Each swimmer's mean velocity (its
 * sphere's displacement over the time) within 1e-4 U and every particle
 * within 1e-3 a. Both run at tol = 3e-6, a tenth of the default, so that
 * each method's own time error (local errors below tol bead radii a step)
 * stays below the coupling error under test. The clustered path's own
 * errors: each coupling interval puts at most coupling_tol = tol = 3e-6 a
 * into the positions (about 250 intervals a period: 7.5e-4 a if every one
 * added up in the same direction, which they do not), and its multipoles
 * (order 8, theta 0.5: a swimmer seen from 1.5 L has rho / D ~ 0.4, so
 * 0.4^9 ~ 3e-4 of the flow between swimmers, itself a few per cent of the
 * swimming flow) add about 1e-5 of the displacement U T ~ 2.3 a. U is the
 * mean of the swimmers' speeds in the dense run. */
static void agree_with_dense(size_t S, double periods) {
  scene_spec sp = {S, 1.5, 0.1, MS_FCM_TORQUES, 3e-6, NULL, NULL};
  double x0[48 * MAXS], xd[48 * MAXS], xc[48 * MAXS];
  swarm_scene d, c;
  scene_make(&d, &sp, MS_PATH_DENSE);
  scene_make(&c, &sp, MS_PATH_CLUSTERS);
  assert_int_equal(ms_stepper_n_clusters(c.st), S);
  positions(&d, x0);
  const double t_end = periods * d.T;
  assert_status(ms_stepper_advance(d.st, t_end), MS_OK);
  assert_status(ms_stepper_advance(c.st, t_end), MS_OK);
  assert_close(ms_stepper_time(c.st), t_end, 0, 0);
  positions(&d, xd);
  positions(&c, xc);
  double U = 0;
  for (size_t k = 0; k < S; k++) {
    const double *a = x0 + 48 * k + 45, *b = xd + 48 * k + 45; /* the sphere */
    double dd[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    U += sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]) / t_end / (double)S;
  }
  assert_true(U > 0);
  double worst_v = 0, worst_x = 0;
  for (size_t k = 0; k < S; k++) {
    for (int e = 0; e < 3; e++) {
      double dv = fabs(xd[48 * k + 45 + e] - xc[48 * k + 45 + e]) / t_end / U;
      if (dv > worst_v) worst_v = dv;
    }
    for (size_t i = 0; i < 48; i++) {
      double dx = fabs(xd[48 * k + i] - xc[48 * k + i]); /* a = 1 */
      if (dx > worst_x) worst_x = dx;
    }
  }
  /* a TAP comment: meson rejects plain lines in TAP output */
  test_note("%zu swimmers: mean velocity within %.3g U, positions within %.3g a\n", S, worst_v,
            worst_x);
  assert_true(worst_v <= 1e-4);
  assert_true(worst_x <= 1e-3);
  /* the gathered diagnostics are the clusters' */
  assert_true(ms_stepper_steps(c.st) > 0);
  assert_true(ms_stepper_max_length_error(c.st) <= 1e-3);
  ms_path_profile pr;
  assert_status(ms_stepper_get_path_profile(c.st, &pr), MS_OK);
  assert_true(pr.couplings > 10 && pr.clusters > 0);
  assert_status(ms_stepper_get_path_profile(d.st, &pr), MS_ERR_STATE);
  scene_free(&d);
  scene_free(&c);
}

static void test_two_agree(void **state) {
  (void)state;
  agree_with_dense(2, 1.0);
}

static void test_four_agree(void **state) {
  (void)state;
  agree_with_dense(4, 0.25);
}

/* A field callback that fails once the time passes *limit. */
static ms_status planar_until(double t, double H[3], void *user) {
  const double *limit = user;
  if (t > *limit) return MS_ERR_CALLBACK;
  H[0] = 1.0; /* the default planar field: H0 (x + h0 sin(omega t) y), omega = 1 */
  H[1] = sin(t);
  H[2] = 0.0;
  return MS_OK;
}

/* A failure inside an interval (the field refuses past a time) returns
 * the status and puts every cluster back where the interval started, to
 * the bit; with the field working again the run goes on exactly as a run
 * that never failed. */
static void test_failure_restores(void **state) {
  (void)state;
  double limit = 1e300;
  scene_spec sp = {3, 1.5, 0.1, MS_FCM_TORQUES, 0, planar_until, &limit};
  swarm_scene a, b;
  scene_make(&a, &sp, MS_PATH_CLUSTERS);
  scene_make(&b, &sp, MS_PATH_CLUSTERS);
  const double t1 = 0.05 * a.T, t2 = 0.1 * a.T;
  assert_status(ms_stepper_advance(a.st, t1), MS_OK);
  assert_status(ms_stepper_advance(b.st, t1), MS_OK);
  double before[48 * 3], after[48 * 3];
  positions(&a, before);
  const double t_before = ms_stepper_time(a.st);
  limit = t_before + 0.5 * ms_stepper_dt(a.st); /* inside the next interval */
  assert_status(ms_stepper_step(a.st), MS_ERR_CALLBACK);
  assert_true(strstr(ms_stepper_last_error(a.st), "cluster") != NULL);
  positions(&a, after);
  assert_memory_equal(before, after, sizeof before);
  assert_true(ms_stepper_time(a.st) == t_before);
  limit = 1e300;
  assert_status(ms_stepper_advance(a.st, t2), MS_OK);
  assert_status(ms_stepper_advance(b.st, t2), MS_OK);
  positions(&a, after);
  positions(&b, before);
  assert_memory_equal(before, after, sizeof before);
  assert_true(ms_stepper_steps(a.st) >= ms_stepper_steps(b.st));
  scene_free(&a);
  scene_free(&b);
}

/* Path parameters out of range are refused with a message naming them. */
static void test_bad_params(void **state) {
  (void)state;
  ms_path_params p;
  char msg[256];
  assert_status(ms_path_params_default(&p), MS_OK);
  assert_status(ms_path_params_check(&p, msg, sizeof msg), MS_OK);
  /* one field out of range each, and the name the message must give */
  const struct {
    int field;
    double value;
    ms_status want;
    const char *name;
  } cases[] = {{0, 7, MS_ERR_INVALID, "path"},
               {1, 0, MS_ERR_INVALID, "memory_limit"},
               {2, 1.5, MS_ERR_INVALID, "coupling_interval"},
               {3, -1, MS_ERR_INVALID, "coupling_tol"},
               {4, 4, MS_ERR_INVALID, "extrapolation"},
               {5, 13, MS_ERR_INVALID, "order"},
               {6, 1.0, MS_ERR_INVALID, "theta"},
               {7, 0.5, MS_ERR_INVALID, "cluster_reach"},
               {6, NAN, MS_ERR_NONFINITE, "theta"}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    ms_path_params q = p;
    const double v = cases[k].value;
    switch (cases[k].field) {
    case 0: q.path = (ms_stepper_path)(int)v; break;
    case 1: q.memory_limit = v; break;
    case 2: q.coupling_interval = v; break;
    case 3: q.coupling_tol = v; break;
    case 4: q.extrapolation = (int)v; break;
    case 5: q.order = (int)v; break;
    case 6: q.theta = v; break;
    default: q.cluster_reach = v; break;
    }
    assert_status(ms_path_params_check(&q, msg, sizeof msg), cases[k].want);
    assert_non_null(strstr(msg, cases[k].name));
  }
  assert_status(ms_path_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
}

/* The automatic choice (ms_stepper_create): eight well separated swimmers
 * take the clustered path at the torques level; four (fewer clusters than
 * the measured crossover), one swimmer, swimmers whose
 * spheres are 13 a apart (within cluster_reach 1.5 of their radii 6 + 6:
 * one cluster) and the full level take the dense one. The clustered path
 * is refused where it cannot go (the explicit method). */
static void test_auto_choice(void **state) {
  (void)state;
  const scene_spec scenes[5] = {{8, 1.5, 0.1, MS_FCM_TORQUES, 0, NULL, NULL},
                                {4, 1.5, 0.1, MS_FCM_TORQUES, 0, NULL, NULL},
                                {1, 1.5, 0.1, MS_FCM_TORQUES, 0, NULL, NULL},
                                {2, 13.0 / 32.8, 0.0, MS_FCM_TORQUES, 0, NULL, NULL},
                                {4, 1.5, 0.1, MS_FCM_FULL, 0, NULL, NULL}};
  for (int k = 0; k < 5; k++) {
    swarm_scene z;
    scene_make(&z, &scenes[k], MS_PATH_DENSE);
    ms_stepper_destroy(z.st);
    z.st = NULL;
    ms_stepper_params p;
    ms_stepper_params_default(&p);
    ms_stepper *st = NULL;
    assert_status(ms_stepper_create(&p, z.sw, z.S, z.field, z.fluid, &st), MS_OK);
    assert_int_equal(ms_stepper_get_path(st), k == 0 ? MS_PATH_CLUSTERS : MS_PATH_DENSE);
    assert_int_equal(ms_stepper_n_clusters(st), k == 0 ? 8 : 1);
    assert_true(ms_stepper_memory_estimate(st) > 0);
    ms_stepper_destroy(st);
    if (k == 0) {
      ms_path_params pp;
      ms_path_params_default(&pp);
      pp.path = MS_PATH_CLUSTERS;
      p.method = MS_METHOD_EXPLICIT;
      p.dt = 1e-3;
      char msg[256];
      assert_status(ms_stepper_create_path(&p, &pp, z.sw, z.S, z.field, z.fluid, &st, msg,
                                           sizeof msg),
                    MS_ERR_INVALID);
      assert_null(st);
      assert_non_null(strstr(msg, "implicit"));
    }
    scene_free(&z);
  }
}

/* The memory limit: a scene whose estimate exceeds it is refused with
 * MS_ERR_NOMEM and the estimate in the message; the dense estimate grows
 * as the square of the particles, the clustered one as their number. */
static void test_memory_limit(void **state) {
  (void)state;
  scene_spec sp = {4, 1.5, 0.1, MS_FCM_TORQUES, 0, NULL, NULL};
  swarm_scene d, c;
  scene_make(&d, &sp, MS_PATH_DENSE);
  scene_make(&c, &sp, MS_PATH_CLUSTERS);
  const double ed = ms_stepper_memory_estimate(d.st), ec = ms_stepper_memory_estimate(c.st);
  /* dense: the 6n x 6n matrices of 64 particles in double and single, at
   * least (8 + 4) (384^2) x 2 (mobility and Newton matrix) = 3.5 MB */
  assert_true(ed >= 2 * 12.0 * 384 * 384);
  assert_true(ec < ed);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = MS_PATH_DENSE;
  pp.memory_limit = 0.5 * ed;
  char msg[256];
  ms_stepper *st = NULL;
  assert_status(ms_stepper_create_path(&p, &pp, d.sw, 4, d.field, d.fluid, &st, msg, sizeof msg),
                MS_ERR_NOMEM);
  assert_null(st);
  assert_non_null(strstr(msg, "estimated"));
  assert_non_null(strstr(msg, "memory_limit"));
  pp.path = MS_PATH_CLUSTERS;
  pp.memory_limit = 0.5 * ec;
  assert_status(ms_stepper_create_path(&p, &pp, d.sw, 4, d.field, d.fluid, &st, msg, sizeof msg),
                MS_ERR_NOMEM);
  assert_non_null(strstr(msg, "clustered"));
  /* the stiffness diagnostic is the dense path's */
  double rate;
  assert_status(ms_stepper_stiffness(c.st, &rate, NULL), MS_ERR_STATE);
  scene_free(&d);
  scene_free(&c);
}

/* A checkpoint of the clustered path carries the clusters and the coupling
 * history: a fresh stepper of the same scene restored from it goes on bit
 * for bit as the saved one does; a stepper that made other clusters (the
 * swimmers moved closer before its creation) refuses it. */
static void test_checkpoint_resumes(void **state) {
  (void)state;
  scene_spec sp = {3, 1.5, 0.1, MS_FCM_TORQUES, 0, NULL, NULL};
  swarm_scene a, b;
  scene_make(&a, &sp, MS_PATH_CLUSTERS);
  scene_make(&b, &sp, MS_PATH_CLUSTERS);
  assert_status(ms_stepper_advance(a.st, 0.04 * a.T), MS_OK);
  const size_t len = ms_stepper_state_size(a.st);
  assert_true(len > 0);
  unsigned char *ck = malloc(len);
  assert_non_null(ck);
  assert_status(ms_stepper_save(a.st, ck, len), MS_OK);
  assert_status(ms_stepper_advance(a.st, 0.08 * a.T), MS_OK);
  assert_status(ms_stepper_restore(b.st, ck, len), MS_OK);
  assert_true(ms_stepper_time(b.st) == 0.04 * a.T);
  assert_status(ms_stepper_advance(b.st, 0.08 * a.T), MS_OK);
  double xa[48 * 3], xb[48 * 3];
  positions(&a, xa);
  positions(&b, xb);
  assert_memory_equal(xa, xb, sizeof xa);
  assert_true(ms_stepper_steps(a.st) == ms_stepper_steps(b.st));
  /* a truncated buffer and one of another clustering are refused, the
   * stepper unchanged */
  assert_status(ms_stepper_restore(b.st, ck, len - 8), MS_ERR_FORMAT);
  scene_spec two = {3, 13.0 / 32.8, 0.0, MS_FCM_TORQUES, 0, NULL, NULL};
  swarm_scene z;
  scene_make(&z, &two, MS_PATH_CLUSTERS);
  assert_int_equal(ms_stepper_n_clusters(z.st), 1);
  assert_status(ms_stepper_restore(z.st, ck, len), MS_ERR_FORMAT);
  free(ck);
  scene_free(&z);
  scene_free(&a);
  scene_free(&b);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bad_params),   cmocka_unit_test(test_auto_choice),
      cmocka_unit_test(test_memory_limit), cmocka_unit_test(test_failure_restores),
      cmocka_unit_test(test_checkpoint_resumes),
      cmocka_unit_test(test_two_agree),    cmocka_unit_test(test_four_agree),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
