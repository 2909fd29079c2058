/* API misuse: every public entry point fed NULL handles and buffers, wrong
 * lengths, NaN, Inf, zero, negative and absurd sizes, broken frames,
 * overlapping particles, calls in the wrong order, foreign and damaged
 * checkpoints, and every destroy order the documentation allows. Each call
 * must return its documented status, leave its objects unchanged on failure
 * and never abort; CI runs this program under ASan + UBSan and valgrind.
 *
 * The CONTRACT assertions are the cases the library once got wrong (a silent
 * Inf from extreme finite parameters, a fluid of other radii, a forged
 * checkpoint); each comment says what used to happen. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The absurd-N cases ask for terabytes and must get MS_ERR_NOMEM back; under
 * AddressSanitizer that needs malloc to return NULL instead of aborting.
 * CI's ASAN_OPTIONS only add keys, so this default stays in force. */
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "allocator_may_return_null=1"; }

/* A documented behaviour that the library once missed (found by this test
 * and the fuzzers, fixed since): now a hard assertion that prints what it
 * saw. */
#define CONTRACT(cond, ...)                                  \
  do {                                                       \
    if (!(cond)) {                                           \
      print_error(__VA_ARGS__);                              \
      print_error("\n");                                    \
      _fail(__FILE__, __LINE__);                             \
    }                                                        \
  } while (0)

static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

/* The small scene of tests/test_stepper.c: N beads, R = 2, Mn = 10, Sp = 3,
 * a planar field, full FCM, implicit steps of T/200 (milliseconds each);
 * the explicit method gets the soft scene and steps of 5e-4. */
typedef struct scene {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
} scene;

static void swimmer_params_ex(int N, double R, int soft, ms_swimmer_params *sp,
                              ms_field_params *fp) {
  ms_dimensionless d;
  assert_status(ms_dimensionless_default(&d), MS_OK);
  d.n_beads = N;
  if (soft) {
    /* the soft scene of test_stepper.c (Mn = 1, Sp = 6): link rates about
     * 160 times lower, so explicit steps of 5e-4 are stable */
    d.Mn = 1.0;
    d.Sp = 6.0;
  }
  assert_status(ms_field_params_default(fp), MS_OK);
  assert_status(ms_dimensionless_to_params(&d, sp, fp), MS_OK);
  sp->sphere_radius = R;
}

static void swimmer_params(int N, double R, ms_swimmer_params *sp, ms_field_params *fp) {
  swimmer_params_ex(N, R, 0, sp, fp);
}

static void scene_make(scene *s, int N, double R, ms_method m) {
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = N;
  if (m == MS_METHOD_EXPLICIT) tf_spec_soft(&spec);
  spec.sphere_radius = R;
  spec.stepper.method = m;
  spec.stepper.dt = m == MS_METHOD_EXPLICIT ? 5e-4 : 2 * M_PI / 200;
  spec.stepper.tol = 0; /* fixed steps of dt */
  tf_scene f;
  char msg[256];
  ms_status st = tf_scene_make(&spec, &f, msg, sizeof msg);
  if (st != MS_OK) print_error("scene: %s\n", msg);
  assert_status(st, MS_OK);
  *s = (scene){f.sw[0], f.field, f.fluid, f.st, f.np};
}

static void scene_free(scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw);
  memset(s, 0, sizeof *s);
}

/* The complete integrator state as bytes, to prove a failed call changed nothing. */
static unsigned char *state_bytes(const ms_stepper *st, size_t *len) {
  unsigned char *b = tf_state_bytes(st, len);
  assert_non_null(b);
  return b;
}

static void assert_state_is(const ms_stepper *st, const unsigned char *want, size_t len) {
  size_t n;
  unsigned char *now = state_bytes(st, &n);
  assert_int_equal(n, len);
  assert_memory_equal(now, want, len);
  free(now);
}

/* Positions and axes of a swimmer, to prove it is unchanged. */
static double *swimmer_state(const ms_swimmer *sw) {
  size_t np = ms_swimmer_n_particles(sw);
  double *b = malloc(12 * np * sizeof(double));
  assert_non_null(b);
  assert_status(ms_swimmer_get_positions(sw, b, 3 * np), MS_OK);
  assert_status(ms_swimmer_get_axes(sw, b + 3 * np, 9 * np), MS_OK);
  return b;
}

static void assert_swimmer_is(const ms_swimmer *sw, const double *want) {
  size_t np = ms_swimmer_n_particles(sw);
  double *now = swimmer_state(sw);
  assert_memory_equal(now, want, 12 * np * sizeof(double));
  free(now);
}

/* ---------------------------------------------------------------------- */

static void test_status_strings(void **state) {
  (void)state;
  const int codes[] = {-1, 18, 1000, INT_MAX, INT_MIN};
  for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
    ms_status c = (ms_status)codes[i];
    assert_non_null(ms_strerror(c));
    assert_non_null(ms_status_name(c));
    assert_string_equal(ms_strerror(c), "unknown status");
    assert_string_equal(ms_status_name(c), "MS_UNKNOWN");
  }
  for (int c = 0; c <= 17; c++) {
    assert_true(strlen(ms_strerror((ms_status)c)) > 0);
    assert_true(strncmp(ms_status_name((ms_status)c), "MS_", 3) == 0);
  }
  assert_non_null(ms_version_string());
  assert_int_equal(ms_version_number(), MS_VERSION_NUMBER);
}

/* NULL everywhere a pointer is required; destroy(NULL) is a no-op. */
static void test_null_everywhere(void **state) {
  (void)state;
  assert_status(ms_field_params_default(NULL), MS_ERR_NULL);
  assert_status(ms_swimmer_params_default(NULL), MS_ERR_NULL);
  assert_status(ms_dimensionless_default(NULL), MS_ERR_NULL);
  assert_status(ms_fluid_params_default(NULL), MS_ERR_NULL);
  assert_status(ms_stepper_params_default(NULL), MS_ERR_NULL);

  char msg[64];
  assert_status(ms_field_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_true(strlen(msg) > 0);
  assert_status(ms_swimmer_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_true(strlen(msg) > 0);
  assert_status(ms_fluid_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_true(strlen(msg) > 0);
  assert_status(ms_stepper_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_true(strlen(msg) > 0);
  /* a NULL or zero-length message buffer is allowed */
  assert_status(ms_stepper_params_check(NULL, NULL, 100), MS_ERR_NULL);
  assert_status(ms_stepper_params_check(NULL, msg, 0), MS_ERR_NULL);

  /* out-handles: NULL out refused; a failing create sets *out to NULL */
  ms_field_params fp;
  ms_swimmer_params sp;
  ms_fluid_params qp;
  ms_stepper_params tp;
  ms_field_params_default(&fp);
  ms_swimmer_params_default(&sp);
  ms_fluid_params_default(&qp);
  ms_stepper_params_default(&tp);
  int dummy;
  ms_field *f = (ms_field *)&dummy;
  ms_swimmer *w = (ms_swimmer *)&dummy;
  ms_fluid *q = (ms_fluid *)&dummy;
  ms_stepper *st = (ms_stepper *)&dummy;
  assert_status(ms_field_create(&fp, NULL), MS_ERR_NULL);
  assert_status(ms_field_create(NULL, &f), MS_ERR_NULL);
  assert_null(f);
  assert_status(ms_swimmer_create(&sp, NULL), MS_ERR_NULL);
  assert_status(ms_swimmer_create(NULL, &w), MS_ERR_NULL);
  assert_null(w);
  const double r[2] = {1, 1};
  assert_status(ms_fluid_create(&qp, 2, r, NULL), MS_ERR_NULL);
  assert_status(ms_fluid_create(NULL, 2, r, &q), MS_ERR_NULL);
  assert_null(q);
  q = (ms_fluid *)&dummy;
  assert_status(ms_fluid_create(&qp, 2, NULL, &q), MS_ERR_NULL);
  assert_null(q);
  q = (ms_fluid *)&dummy;
  assert_status(ms_fluid_create_for_swimmers(&qp, NULL, 1, &q), MS_ERR_NULL);
  assert_null(q);
  ms_swimmer *none[2] = {NULL, NULL};
  q = (ms_fluid *)&dummy;
  assert_status(ms_fluid_create_for_swimmers(&qp, none, 2, &q), MS_ERR_NULL);
  assert_null(q);
  assert_status(ms_stepper_create(&tp, none, 1, NULL, NULL, &st), MS_ERR_NULL);
  assert_null(st);
  assert_status(ms_stepper_create(&tp, none, 1, NULL, NULL, NULL), MS_ERR_NULL);

  /* destroy(NULL) everywhere */
  ms_field_destroy(NULL);
  ms_swimmer_destroy(NULL);
  ms_fluid_destroy(NULL);
  ms_stepper_destroy(NULL);

  /* getters on NULL: 0, "" or a status, never a crash */
  double v3[3], v9[9];
  assert_status(ms_field_eval(NULL, 0.0, v3), MS_ERR_NULL);
  assert_status(ms_field_get_params(NULL, &fp), MS_ERR_NULL);
  assert_true(ms_field_period(NULL) == 0.0);
  assert_status(ms_swimmer_get_params(NULL, &sp), MS_ERR_NULL);
  assert_int_equal(ms_swimmer_n_particles(NULL), 0);
  assert_status(ms_swimmer_place(NULL, v3, identity), MS_ERR_NULL);
  assert_status(ms_swimmer_get_positions(NULL, v3, 3), MS_ERR_NULL);
  assert_status(ms_swimmer_set_positions(NULL, v3, 3), MS_ERR_NULL);
  assert_status(ms_swimmer_get_axes(NULL, v9, 9), MS_ERR_NULL);
  assert_status(ms_swimmer_set_axes(NULL, v9, 9), MS_ERR_NULL);
  assert_status(ms_swimmer_sphere_centre(NULL, v3), MS_ERR_NULL);
  assert_status(ms_swimmer_params_derived(NULL, NULL, NULL), MS_ERR_NULL);
  assert_int_equal(ms_fluid_n_particles(NULL), 0);
  assert_status(ms_fluid_get_params(NULL, &qp), MS_ERR_NULL);
  assert_status(ms_fluid_solve(NULL, v3, v3, NULL, v3, v3), MS_ERR_NULL);
  assert_status(ms_fluid_stresslets(NULL, v9, 9), MS_ERR_NULL);
  assert_status(ms_fluid_velocity_at(NULL, 1, v3, v3), MS_ERR_NULL);
  assert_non_null(ms_fluid_last_error(NULL));
  assert_status(ms_stepper_step(NULL), MS_ERR_NULL);
  assert_status(ms_stepper_advance(NULL, 1.0), MS_ERR_NULL);
  assert_status(ms_stepper_set_progress(NULL, NULL, NULL), MS_ERR_NULL);
  assert_true(ms_stepper_time(NULL) == 0.0);
  assert_true(ms_stepper_steps(NULL) == 0);
  assert_true(ms_stepper_rhs_evals(NULL) == 0);
  assert_true(ms_stepper_jacobian_builds(NULL) == 0);
  assert_true(ms_stepper_rejected_steps(NULL) == 0);
  assert_true(ms_stepper_max_length_error(NULL) == 0.0);
  assert_int_equal(ms_stepper_n_particles(NULL), 0);
  assert_true(ms_stepper_dt(NULL) == 0.0);
  assert_non_null(ms_stepper_last_error(NULL));
  assert_status(ms_stepper_last_velocities(NULL, v3, v3, 3), MS_ERR_NULL);
  ms_evaluation ev = {0};
  assert_status(ms_stepper_evaluate(NULL, &ev, 1), MS_ERR_NULL);
  assert_int_equal(ms_stepper_state_size(NULL), 0);
  assert_status(ms_stepper_save(NULL, v9, sizeof v9), MS_ERR_NULL);
  assert_status(ms_stepper_restore(NULL, v9, sizeof v9), MS_ERR_NULL);
  assert_status(ms_stepper_checkpoint_write(NULL, "x"), MS_ERR_NULL);
  assert_status(ms_stepper_checkpoint_read(NULL, "x"), MS_ERR_NULL);
  double d1, d2;
  ms_profile prof;
  assert_status(ms_stepper_link_extremes(NULL, &d1, &d2), MS_ERR_NULL);
  assert_status(ms_stepper_get_profile(NULL, &prof), MS_ERR_NULL);
  assert_status(ms_stepper_stiffness(NULL, &d1, &d2), MS_ERR_NULL);
  q = (ms_fluid *)&dummy;
  assert_status(ms_fluid_create_ex(NULL, 2, r, &q, msg, sizeof msg), MS_ERR_NULL);
  assert_null(q);
  assert_true(strlen(msg) > 0);
}

/* A message buffer of any size is filled within its bounds (ASan checks the
 * bounds; the text is truncated and terminated). */
static void test_message_truncation(void **state) {
  (void)state;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.omega = -2.385;
  for (size_t len = 1; len <= 8; len++) {
    char *m = malloc(len);
    assert_non_null(m);
    assert_status(ms_field_params_check(&fp, m, len), MS_ERR_INVALID);
    assert_true(strlen(m) == len - 1);
    free(m);
  }
  char big[256];
  assert_status(ms_field_params_check(&fp, big, sizeof big), MS_ERR_INVALID);
  assert_non_null(strstr(big, "omega"));
  ms_field_params_default(&fp);
  assert_status(ms_field_params_check(&fp, big, sizeof big), MS_OK);
  assert_string_equal(big, "");
}

static ms_status cb_field(double t, double H[3], void *user) {
  const double *mode = user; /* {t_fail, kind}: kind 0 fails, 1 NaN, 2 Inf */
  H[0] = -1.0;
  H[1] = -cos(t);
  H[2] = 0.0;
  if (mode && t > mode[0]) {
    if (mode[1] == 0) return MS_ERR_INVALID;
    H[1] = mode[1] == 1 ? NAN : INFINITY;
  }
  return MS_OK;
}

static void test_field_misuse(void **state) {
  (void)state;
  ms_field_params fp;
  ms_field *f = NULL;
  char msg[200];
  /* every double field: NaN and both infinities are MS_ERR_NONFINITE */
  const double bad[3] = {NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 5; k++)
    for (int b = 0; b < 3; b++) {
      ms_field_params_default(&fp);
      double *v[5] = {&fp.H0, &fp.h0, &fp.omega, &fp.phase, &fp.mu0};
      *v[k] = bad[b];
      assert_status(ms_field_params_check(&fp, msg, sizeof msg), MS_ERR_NONFINITE);
      assert_true(strlen(msg) > 0);
      assert_status(ms_field_create(&fp, &f), MS_ERR_NONFINITE);
      assert_null(f);
    }
  /* out of range: H0, omega, mu0 > 0; h0 >= 0 */
  const double zero_bad[] = {0.0, -0.0, -2.385, -DBL_MIN};
  for (size_t z = 0; z < sizeof zero_bad / sizeof zero_bad[0]; z++) {
    double *v[3] = {&fp.H0, &fp.omega, &fp.mu0};
    for (int k = 0; k < 3; k++) {
      ms_field_params_default(&fp);
      *v[k] = zero_bad[z];
      assert_status(ms_field_create(&fp, &f), MS_ERR_INVALID);
    }
  }
  ms_field_params_default(&fp);
  fp.h0 = -1e-300;
  assert_status(ms_field_create(&fp, &f), MS_ERR_INVALID);
  fp.h0 = 0.0; /* a static field is valid */
  assert_status(ms_field_create(&fp, &f), MS_OK);
  ms_field_destroy(f);
  /* unknown kinds */
  const int kinds[] = {-1, 3, 77, INT_MAX};
  for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
    ms_field_params_default(&fp);
    fp.kind = (ms_field_kind)kinds[k];
    assert_status(ms_field_create(&fp, &f), MS_ERR_INVALID);
    assert_null(f);
  }
  /* a callback field without its callback */
  ms_field_params_default(&fp);
  fp.kind = MS_FIELD_CALLBACK;
  assert_status(ms_field_create(&fp, &f), MS_ERR_NULL);
  assert_null(f);

  /* evaluation: non-finite t, failing and non-finite callbacks; H untouched */
  double mode[2] = {1.0, 0.0};
  fp.callback = cb_field;
  fp.user = mode;
  assert_status(ms_field_create(&fp, &f), MS_OK);
  double H[3] = {2.385, 2.385, 2.385};
  assert_status(ms_field_eval(f, NAN, H), MS_ERR_NONFINITE);
  assert_status(ms_field_eval(f, INFINITY, H), MS_ERR_NONFINITE);
  assert_status(ms_field_eval(f, 2.0, H), MS_ERR_CALLBACK);
  mode[1] = 1.0;
  assert_status(ms_field_eval(f, 2.0, H), MS_ERR_NONFINITE);
  mode[1] = 2.0;
  assert_status(ms_field_eval(f, 2.0, H), MS_ERR_NONFINITE);
  for (int k = 0; k < 3; k++) assert_true(H[k] == 2.385);
  assert_status(ms_field_eval(f, 0.5, NULL), MS_ERR_NULL);
  assert_status(ms_field_eval(f, 0.5, H), MS_OK);
  ms_field_destroy(f);

  /* Extreme but finite parameters must not give a silent NaN or Inf: either
   * create refuses them or every evaluation is finite (header: "never a
   * silent Inf or NaN" is the library-wide contract, docs/api.md). */
  ms_field_params_default(&fp);
  fp.H0 = 1e200;
  fp.h0 = 1e200;
  ms_status st = ms_field_create(&fp, &f);
  if (st == MS_OK) {
    st = ms_field_eval(f, 0.0, H);
    /* Once failed: H0 h0 overflows to -Inf and is returned with MS_OK. */
    CONTRACT(st != MS_OK || (isfinite(H[0]) && isfinite(H[1]) && isfinite(H[2])),
                "ms_field_eval(H0 = 1e200, h0 = 1e200, t = 0) returns %s with H = (%g, %g, %g)",
                ms_status_name(st), H[0], H[1], H[2]);
    ms_field_destroy(f);
  }
  ms_field_params_default(&fp);
  fp.omega = 1e300;
  assert_status(ms_field_create(&fp, &f), MS_OK);
  st = ms_field_eval(f, 1e300, H);
  /* Once failed: omega t overflows, cos(Inf) is NaN, returned with MS_OK. */
  CONTRACT(st != MS_OK || (isfinite(H[0]) && isfinite(H[1]) && isfinite(H[2])),
              "ms_field_eval(omega = 1e300, t = 1e300) returns %s with H = (%g, %g, %g)",
              ms_status_name(st), H[0], H[1], H[2]);
  ms_field_destroy(f);
  ms_field_params_default(&fp);
  fp.omega = 1e-320; /* subnormal: the period 2 pi / omega overflows */
  st = ms_field_create(&fp, &f);
  if (st == MS_OK) {
    /* Once failed: the period is returned as Inf. */
    CONTRACT(isfinite(ms_field_period(f)), "ms_field_period(omega = 1e-320) = %g",
                ms_field_period(f));
    ms_field_destroy(f);
  }
}

static void test_swimmer_params_misuse(void **state) {
  (void)state;
  ms_swimmer_params sp;
  ms_swimmer *w = NULL;
  char msg[200];
  const int bad_n[] = {0, -1, MS_MAX_BEADS + 1, INT_MAX, INT_MIN};
  for (size_t k = 0; k < sizeof bad_n / sizeof bad_n[0]; k++) {
    ms_swimmer_params_default(&sp);
    sp.n_beads = bad_n[k];
    assert_status(ms_swimmer_params_check(&sp, msg, sizeof msg), MS_ERR_INVALID);
    assert_non_null(strstr(msg, "n_beads"));
    assert_status(ms_swimmer_create(&sp, &w), MS_ERR_INVALID);
    assert_null(w);
  }
  const double bad[3] = {NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 6; k++) {
    for (int b = 0; b < 3; b++) {
      ms_swimmer_params_default(&sp);
      double *v[6] = {&sp.bead_radius, &sp.link_length, &sp.sphere_radius,
                      &sp.chi,         &sp.kappa,       &sp.twist_modulus};
      *v[k] = bad[b];
      assert_status(ms_swimmer_create(&sp, &w), MS_ERR_NONFINITE);
      assert_null(w);
    }
    /* negative is invalid for all; zero for all but chi and twist_modulus */
    ms_swimmer_params_default(&sp);
    double *v[6] = {&sp.bead_radius, &sp.link_length, &sp.sphere_radius,
                    &sp.chi,         &sp.kappa,       &sp.twist_modulus};
    *v[k] = -2.385;
    assert_status(ms_swimmer_create(&sp, &w), MS_ERR_INVALID);
    *v[k] = 0.0;
    ms_status want = (k == 3 || k == 5) ? MS_OK : MS_ERR_INVALID;
    assert_status(ms_swimmer_create(&sp, &w), want);
    ms_swimmer_destroy(w);
    w = NULL;
  }
  /* derived quantities refuse what create refuses and write nothing */
  double L = 2.385, Kb = 2.385;
  ms_swimmer_params_default(&sp);
  sp.kappa = NAN;
  assert_status(ms_swimmer_params_derived(&sp, &L, &Kb), MS_ERR_NONFINITE);
  assert_true(L == 2.385 && Kb == 2.385);

  /* Extreme finite geometry: a valid swimmer must have finite positions. */
  ms_swimmer_params_default(&sp);
  sp.bead_radius = 1e307;
  sp.sphere_radius = 1e307;
  ms_status st = ms_swimmer_create(&sp, &w);
  if (st == MS_OK) {
    size_t np = ms_swimmer_n_particles(w);
    double *pos = malloc(3 * np * sizeof(double));
    assert_status(ms_swimmer_get_positions(w, pos, 3 * np), MS_OK);
    int finite = 1;
    for (size_t i = 0; i < 3 * np; i++) finite &= isfinite(pos[i]) != 0;
    /* Once failed: the chain span N (2a + l) overflows and positions are Inf. */
    CONTRACT(finite, "ms_swimmer_create(a = R = 1e307, N = 15) gives non-finite positions");
    free(pos);
    ms_swimmer_destroy(w);
    w = NULL;
  }
}

static void test_dimensionless_misuse(void **state) {
  (void)state;
  ms_dimensionless d;
  ms_swimmer_params sp, sp0;
  ms_field_params fp, fp0;
  memset(&sp0, 0xAB, sizeof sp0);
  memset(&fp0, 0xAB, sizeof fp0);
  assert_status(ms_dimensionless_to_params(NULL, &sp, &fp), MS_ERR_NULL);
  ms_dimensionless_default(&d);
  assert_status(ms_dimensionless_to_params(&d, NULL, &fp), MS_ERR_NULL);
  /* every double field NaN, and the ranges; outputs never written on failure */
  for (int k = 0; k < 12; k++) {
    ms_dimensionless_default(&d);
    double *v[11] = {&d.Mn, &d.Sp, &d.h0, &d.C_over_kappa, &d.R_over_L, &d.bead_radius,
                     &d.link_length, &d.chi, &d.viscosity, &d.mu0, &d.omega};
    ms_status want = MS_ERR_INVALID;
    if (k < 11) {
      *v[k] = NAN;
      want = MS_ERR_NONFINITE;
    } else {
      d.n_beads = 0;
    }
    sp = sp0;
    fp = fp0;
    assert_status(ms_dimensionless_to_params(&d, &sp, &fp), want);
    assert_memory_equal(&sp, &sp0, sizeof sp);
    assert_memory_equal(&fp, &fp0, sizeof fp);
  }
  const double chis[] = {0.0, 6.0, 7.0, -1.0};
  for (size_t k = 0; k < sizeof chis / sizeof chis[0]; k++) {
    ms_dimensionless_default(&d);
    d.chi = chis[k]; /* eq. (24) needs 0 < chi < 6 */
    assert_status(ms_dimensionless_to_params(&d, &sp, NULL), MS_ERR_INVALID);
  }
  ms_dimensionless_default(&d);
  d.Sp = 1e-80; /* K_b = 4 pi L^4 / Sp^4 overflows: refused, not Inf */
  sp = sp0;
  ms_status st = ms_dimensionless_to_params(&d, &sp, NULL);
  assert_true(st != MS_OK);
  assert_memory_equal(&sp, &sp0, sizeof sp);

  /* the inverse */
  ms_dimensionless_default(&d);
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  ms_dimensionless out, out0;
  memset(&out0, 0xAB, sizeof out0);
  out = out0;
  assert_status(ms_dimensionless_from_params(NULL, &fp, 1.0, &out), MS_ERR_NULL);
  assert_status(ms_dimensionless_from_params(&sp, NULL, 1.0, &out), MS_ERR_NULL);
  assert_status(ms_dimensionless_from_params(&sp, &fp, 1.0, NULL), MS_ERR_NULL);
  assert_status(ms_dimensionless_from_params(&sp, &fp, NAN, &out), MS_ERR_NONFINITE);
  assert_status(ms_dimensionless_from_params(&sp, &fp, 0.0, &out), MS_ERR_INVALID);
  assert_status(ms_dimensionless_from_params(&sp, &fp, -1.0, &out), MS_ERR_INVALID);
  ms_swimmer_params sz = sp;
  sz.chi = 0.0; /* Mn is undefined without susceptibility */
  assert_status(ms_dimensionless_from_params(&sz, &fp, 1.0, &out), MS_ERR_INVALID);
  assert_memory_equal(&out, &out0, sizeof out);
  /* Extreme finite inputs: a success must carry finite numbers. */
  sz = sp;
  sz.kappa = 1e-310; /* subnormal: L^4 / K_b overflows */
  st = ms_dimensionless_from_params(&sz, &fp, 1.0, &out);
  /* Once failed: Sp and Mn come back as Inf with MS_OK. */
  CONTRACT(st != MS_OK || (isfinite(out.Sp) && isfinite(out.Mn)),
              "ms_dimensionless_from_params(kappa = 1e-310) returns %s with Sp = %g, Mn = %g",
              ms_status_name(st), out.Sp, out.Mn);
}

static void test_swimmer_buffers(void **state) {
  (void)state;
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(3, 2.0, &sp, &fp);
  ms_swimmer *w;
  assert_status(ms_swimmer_create(&sp, &w), MS_OK);
  size_t np = ms_swimmer_n_particles(w);
  assert_int_equal(np, 4);
  double *keep = swimmer_state(w);
  double pos[12], axes[36];
  assert_status(ms_swimmer_get_positions(w, pos, 12), MS_OK);
  assert_status(ms_swimmer_get_axes(w, axes, 36), MS_OK);
  /* wrong lengths, both ways, including 0 and SIZE_MAX */
  const size_t lens[] = {0, 11, 13, 36, SIZE_MAX};
  for (size_t k = 0; k < sizeof lens / sizeof lens[0]; k++) {
    assert_status(ms_swimmer_get_positions(w, pos, lens[k]), MS_ERR_SIZE);
    assert_status(ms_swimmer_set_positions(w, pos, lens[k]), MS_ERR_SIZE);
  }
  const size_t alens[] = {0, 12, 35, 37, SIZE_MAX};
  for (size_t k = 0; k < sizeof alens / sizeof alens[0]; k++) {
    assert_status(ms_swimmer_get_axes(w, axes, alens[k]), MS_ERR_SIZE);
    assert_status(ms_swimmer_set_axes(w, axes, alens[k]), MS_ERR_SIZE);
  }
  assert_status(ms_swimmer_get_positions(w, NULL, 12), MS_ERR_NULL);
  assert_status(ms_swimmer_set_positions(w, NULL, 12), MS_ERR_NULL);
  assert_status(ms_swimmer_get_axes(w, NULL, 36), MS_ERR_NULL);
  assert_status(ms_swimmer_set_axes(w, NULL, 36), MS_ERR_NULL);
  assert_status(ms_swimmer_sphere_centre(w, NULL), MS_ERR_NULL);
  assert_status(ms_swimmer_get_params(w, NULL), MS_ERR_NULL);
  /* non-finite entries anywhere */
  for (size_t i = 0; i < 12; i += 5) {
    double p2[12];
    memcpy(p2, pos, sizeof p2);
    p2[i] = (i % 2) ? INFINITY : NAN;
    assert_status(ms_swimmer_set_positions(w, p2, 12), MS_ERR_NONFINITE);
  }
  for (size_t i = 0; i < 36; i += 7) {
    double a2[36];
    memcpy(a2, axes, sizeof a2);
    a2[i] = NAN;
    assert_status(ms_swimmer_set_axes(w, a2, 36), MS_ERR_NONFINITE);
  }
  /* overlapping and exactly touching beads (centre distance = 2a) */
  double p2[12];
  memcpy(p2, pos, sizeof p2);
  memcpy(p2 + 3, p2, 3 * sizeof(double));
  assert_status(ms_swimmer_set_positions(w, p2, 12), MS_ERR_OVERLAP);
  memcpy(p2, pos, sizeof p2);
  p2[3] = p2[0] + 2 * sp.bead_radius;
  p2[4] = p2[1];
  p2[5] = p2[2];
  assert_status(ms_swimmer_set_positions(w, p2, 12), MS_ERR_OVERLAP);
  /* the sphere pushed into bead 1 */
  memcpy(p2, pos, sizeof p2);
  memcpy(p2 + 9, p2, 3 * sizeof(double));
  p2[9] += sp.bead_radius + sp.sphere_radius - 1e-3;
  assert_status(ms_swimmer_set_positions(w, p2, 12), MS_ERR_OVERLAP);
  /* frames: scaled, left-handed, sheared, rotated a little beyond 1e-9 */
  double a2[36];
  memcpy(a2, axes, sizeof a2);
  for (int k = 0; k < 9; k++) a2[9 + k] *= 1.001;
  assert_status(ms_swimmer_set_axes(w, a2, 36), MS_ERR_FRAME);
  memcpy(a2, axes, sizeof a2);
  for (int k = 0; k < 3; k++) a2[18 + 6 + k] = -a2[18 + 6 + k]; /* q = -(t x p) */
  assert_status(ms_swimmer_set_axes(w, a2, 36), MS_ERR_FRAME);
  memcpy(a2, axes, sizeof a2);
  a2[27 + 1] = 1e-8; /* t tilted towards y without p following: defect 1e-8 */
  assert_status(ms_swimmer_set_axes(w, a2, 36), MS_ERR_FRAME);
  memset(a2, 0, sizeof a2);
  assert_status(ms_swimmer_set_axes(w, a2, 36), MS_ERR_FRAME);
  assert_swimmer_is(w, keep);
  /* a defect below the tolerance is accepted (1e-12 << 1e-9) */
  memcpy(a2, axes, sizeof a2);
  a2[1] = 1e-12;
  assert_status(ms_swimmer_set_axes(w, a2, 36), MS_OK);
  assert_status(ms_swimmer_set_axes(w, axes, 36), MS_OK);

  /* place: NULL, non-finite, non-orthonormal, left-handed */
  const double c[3] = {0, 0, 0}, cn[3] = {0, NAN, 0};
  assert_status(ms_swimmer_place(w, NULL, identity), MS_ERR_NULL);
  assert_status(ms_swimmer_place(w, c, NULL), MS_ERR_NULL);
  assert_status(ms_swimmer_place(w, cn, identity), MS_ERR_NONFINITE);
  double fr[9];
  memcpy(fr, identity, sizeof fr);
  fr[8] = -1.0; /* left-handed */
  assert_status(ms_swimmer_place(w, c, fr), MS_ERR_FRAME);
  memcpy(fr, identity, sizeof fr);
  fr[0] = 2.0;
  assert_status(ms_swimmer_place(w, c, fr), MS_ERR_FRAME);
  fr[0] = INFINITY;
  assert_status(ms_swimmer_place(w, c, fr), MS_ERR_NONFINITE);
  assert_swimmer_is(w, keep);
  free(keep);
  ms_swimmer_destroy(w);
}

static void test_fluid_misuse(void **state) {
  (void)state;
  ms_fluid_params qp;
  ms_fluid *q = NULL;
  const double radii[4] = {1, 1, 1, 2};
  char msg[200];
  /* sizes: zero, above the LAPACK bound, SIZE_MAX (refused before radii are read) */
  ms_fluid_params_default(&qp);
  assert_status(ms_fluid_create(&qp, 0, radii, &q), MS_ERR_INVALID);
  assert_status(ms_fluid_create(&qp, (size_t)INT_MAX / 11 + 1, radii, &q), MS_ERR_INVALID);
  assert_status(ms_fluid_create(&qp, SIZE_MAX, radii, &q), MS_ERR_INVALID);
  assert_null(q);
  /* radii */
  const double badr[][2] = {{1, NAN}, {INFINITY, 1}, {1, 0}, {-1, 1}};
  const ms_status wantr[] = {MS_ERR_NONFINITE, MS_ERR_NONFINITE, MS_ERR_INVALID, MS_ERR_INVALID};
  for (int k = 0; k < 4; k++) assert_status(ms_fluid_create(&qp, 2, badr[k], &q), wantr[k]);
  /* every parameter */
  struct {
    int field;
    double value;
    ms_status want;
  } cases[] = {
      {0, NAN, MS_ERR_NONFINITE}, {0, 0.0, MS_ERR_INVALID},   {0, -1.0, MS_ERR_INVALID},
      {1, 3, MS_ERR_INVALID},     {1, -1, MS_ERR_INVALID},    {2, 0, MS_ERR_INVALID},
      {2, 4, MS_ERR_INVALID},     {3, NAN, MS_ERR_NONFINITE}, {3, 0.0, MS_ERR_INVALID},
      {3, 1.0, MS_ERR_INVALID},   {4, 0, MS_ERR_INVALID},     {4, -5, MS_ERR_INVALID},
      {5, NAN, MS_ERR_NONFINITE}, {5, -1.0, MS_ERR_INVALID},  {6, NAN, MS_ERR_NONFINITE},
      {6, 0.0, MS_ERR_INVALID},   {6, 0.2, MS_ERR_INVALID},   {6, 1e-13, MS_ERR_INVALID},
      {7, 8, MS_ERR_INVALID},     {8, 7, MS_ERR_INVALID},     {9, -1, MS_ERR_INVALID},
      {10, 0.0, MS_ERR_INVALID},  {10, NAN, MS_ERR_NONFINITE},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    ms_fluid_params_default(&qp);
    double v = cases[k].value;
    switch (cases[k].field) {
      case 0: qp.viscosity = v; break;
      case 1: qp.backend = (ms_fluid_backend)(int)v; break;
      case 2: qp.level = (ms_fcm_level)(int)v; break;
      case 3: qp.stresslet_tol = v; break;
      case 4: qp.stresslet_iter_max = (int)v; break;
      case 5: qp.box[1] = v; break;
      case 6: qp.grid_tol = v; break;
      case 7: qp.grid[0] = (int)v; break; /* one of three set: all or none */
      case 8: qp.grid[0] = qp.grid[1] = qp.grid[2] = (int)v; break; /* below 8 */
      case 9: qp.support = (int)v; break;
      default: /* periodic with a zero or NaN box side */
        qp.backend = MS_FLUID_PERIODIC;
        qp.box[0] = qp.box[1] = qp.box[2] = 40.0;
        qp.box[2] = v;
        break;
    }
    assert_status(ms_fluid_params_check(&qp, msg, sizeof msg), cases[k].want);
    assert_true(strlen(msg) > 0);
    q = (ms_fluid *)msg;
    assert_status(ms_fluid_create(&qp, 4, radii, &q), cases[k].want);
    assert_null(q);
  }
  /* periodic: a box smaller than the support is MS_ERR_BOX; an absurd box
   * for the tolerance is refused (MS_ERR_NOMEM), not attempted */
  ms_fluid_params_default(&qp);
  qp.backend = MS_FLUID_PERIODIC;
  qp.box[0] = qp.box[1] = qp.box[2] = 2.0;
  assert_status(ms_fluid_create(&qp, 4, radii, &q), MS_ERR_BOX);
  assert_status(ms_fluid_create_ex(&qp, 4, radii, &q, msg, sizeof msg), MS_ERR_BOX);
  assert_true(strlen(msg) > 0); /* says which side is too short */
  assert_status(ms_fluid_create_ex(&qp, 4, radii, &q, NULL, 0), MS_ERR_BOX);
  qp.box[0] = qp.box[1] = qp.box[2] = 1e9;
  assert_true(ms_fluid_create(&qp, 4, radii, &q) != MS_OK);
  assert_null(q);
  /* a user grid too coarse for the tolerance */
  qp.box[0] = qp.box[1] = qp.box[2] = 40.0;
  qp.grid[0] = qp.grid[1] = qp.grid[2] = 8;
  assert_status(ms_fluid_create(&qp, 4, radii, &q), MS_ERR_GRID);
  assert_null(q);
  /* create_for_swimmers: no swimmers */
  ms_fluid_params_default(&qp);
  ms_swimmer *w;
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(3, 2.0, &sp, &fp);
  assert_status(ms_swimmer_create(&sp, &w), MS_OK);
  assert_status(ms_fluid_create_for_swimmers(&qp, &w, 0, &q), MS_ERR_INVALID);
  assert_status(ms_fluid_create_for_swimmers(&qp, &w, 1, NULL), MS_ERR_NULL);

  /* solve */
  assert_status(ms_fluid_create(&qp, 4, radii, &q), MS_OK);
  double pos[12] = {0, 0, 0, 2.2, 0, 0, 4.4, 0, 0, 7.6, 0, 0};
  double force[12] = {0, 1, 0, 0, -1, 0, 0, 0.5, 0, 0, -0.5, 0};
  double vel[12], rot[12], S[36], u[3];
  const double pt[3] = {20, 3, 1};
  assert_status(ms_fluid_velocity_at(q, 1, pt, u), MS_ERR_STATE); /* before any solve */
  assert_status(ms_fluid_velocity_at(q, 0, NULL, NULL), MS_ERR_STATE);
  assert_status(ms_fluid_solve(q, NULL, force, NULL, vel, rot), MS_ERR_NULL);
  assert_status(ms_fluid_solve(q, pos, NULL, NULL, vel, rot), MS_ERR_NULL);
  assert_status(ms_fluid_solve(q, pos, force, NULL, NULL, rot), MS_ERR_NULL);
  assert_status(ms_fluid_solve(q, pos, force, NULL, vel, NULL), MS_ERR_NULL);
  for (int k = 0; k < 12; k++) vel[k] = rot[k] = 2.385;
  double pn[12];
  memcpy(pn, pos, sizeof pn);
  pn[7] = NAN;
  assert_status(ms_fluid_solve(q, pn, force, NULL, vel, rot), MS_ERR_NONFINITE);
  double fn[12];
  memcpy(fn, force, sizeof fn);
  fn[11] = -INFINITY;
  assert_status(ms_fluid_solve(q, pos, fn, NULL, vel, rot), MS_ERR_NONFINITE);
  assert_status(ms_fluid_solve(q, pos, force, fn, vel, rot), MS_ERR_NONFINITE);
  for (int k = 0; k < 12; k++) assert_true(vel[k] == 2.385 && rot[k] == 2.385);
  /* coincident particles: FCM is regular at r = 0, the result must be finite */
  memcpy(pn, pos, sizeof pn);
  memcpy(pn + 3, pn, 3 * sizeof(double));
  ms_status st = ms_fluid_solve(q, pn, force, NULL, vel, rot);
  if (st == MS_OK)
    for (int k = 0; k < 12; k++) assert_true(isfinite(vel[k]) && isfinite(rot[k]));
  else
    test_note("coincident particles: %s (%s)\n", ms_status_name(st), ms_fluid_last_error(q));
  assert_status(ms_fluid_solve(q, pos, force, NULL, vel, rot), MS_OK);
  assert_status(ms_fluid_stresslets(q, S, 35), MS_ERR_SIZE);
  assert_status(ms_fluid_stresslets(q, S, 37), MS_ERR_SIZE);
  assert_status(ms_fluid_stresslets(q, NULL, 36), MS_ERR_NULL);
  assert_status(ms_fluid_stresslets(q, S, 36), MS_OK);
  const double ptn[3] = {20, NAN, 1};
  assert_status(ms_fluid_velocity_at(q, 1, ptn, u), MS_ERR_NONFINITE);
  assert_status(ms_fluid_velocity_at(q, 1, NULL, u), MS_ERR_NULL);
  assert_status(ms_fluid_velocity_at(q, 1, pt, NULL), MS_ERR_NULL);
  assert_status(ms_fluid_velocity_at(q, 1, pt, u), MS_OK);
  assert_true(isfinite(u[0]) && isfinite(u[1]) && isfinite(u[2]));
  ms_fluid_destroy(q);
  ms_swimmer_destroy(w);
}

static void test_stepper_params_misuse(void **state) {
  (void)state;
  ms_stepper_params tp;
  char msg[200];
  const double bad[3] = {NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 5; k++)
    for (int b = 0; b < 3; b++) {
      ms_stepper_params_default(&tp);
      double *v[5] = {&tp.dt, &tp.t0, &tp.length_tol, &tp.penalty_scale, &tp.newton_tol};
      *v[k] = bad[b];
      assert_status(ms_stepper_params_check(&tp, msg, sizeof msg), MS_ERR_NONFINITE);
      assert_true(strlen(msg) > 0);
    }
  struct {
    int field;
    double value;
  } cases[] = {{0, 2},     {0, -1},   {1, -1e-3}, {2, 0.0},  {2, 0.5},  {2, -1},   {3, 0.0},
               {3, -2.0},  {4, 2},    {4, -1},    {5, -1e-12}, {5, 1e-2}, {6, 1},    {6, 201},
               {6, -7},    {7, 0.0}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    ms_stepper_params_default(&tp);
    double v = cases[k].value;
    switch (cases[k].field) {
      case 0: tp.method = (ms_method)(int)v; break;
      case 1: tp.dt = v; break;
      case 2: tp.length_tol = v; break;
      case 3: tp.penalty_scale = v; break;
      case 4: tp.magnetic_cross_coupling = (int)v; break;
      case 5: tp.newton_tol = v; break;
      case 6: tp.newton_max_iter = (int)v; break;
      default: /* explicit has no default step */
        tp.method = MS_METHOD_EXPLICIT;
        tp.dt = v;
        break;
    }
    assert_status(ms_stepper_params_check(&tp, msg, sizeof msg), MS_ERR_INVALID);
    assert_true(strlen(msg) > 0);
  }
}

static void test_stepper_create_misuse(void **state) {
  (void)state;
  scene a, b;
  scene_make(&a, 3, 2.0, MS_METHOD_IMPLICIT);
  scene_make(&b, 4, 2.0, MS_METHOD_IMPLICIT);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  ms_stepper *st = NULL;
  /* NULLs and counts */
  assert_status(ms_stepper_create(NULL, &a.sw, 1, a.field, a.fluid, &st), MS_ERR_NULL);
  assert_status(ms_stepper_create(&tp, NULL, 1, a.field, a.fluid, &st), MS_ERR_NULL);
  assert_status(ms_stepper_create(&tp, &a.sw, 1, NULL, a.fluid, &st), MS_ERR_NULL);
  assert_status(ms_stepper_create(&tp, &a.sw, 1, a.field, NULL, &st), MS_ERR_NULL);
  assert_status(ms_stepper_create(&tp, &a.sw, 0, a.field, a.fluid, &st), MS_ERR_INVALID);
  assert_null(st);
  /* invalid parameters are refused with the check's status */
  tp.length_tol = 0.7;
  assert_status(ms_stepper_create(&tp, &a.sw, 1, a.field, a.fluid, &st), MS_ERR_INVALID);
  ms_stepper_params_default(&tp);
  /* one swimmer listed twice */
  ms_swimmer *twice[2] = {a.sw, a.sw};
  assert_status(ms_stepper_create(&tp, twice, 2, a.field, a.fluid, &st), MS_ERR_INVALID);
  /* a fluid made for another particle count is refused at create */
  assert_status(ms_stepper_create(&tp, &a.sw, 1, a.field, b.fluid, &st), MS_ERR_SIZE);
  assert_status(ms_stepper_create(&tp, &b.sw, 1, b.field, a.fluid, &st), MS_ERR_SIZE);
  assert_null(st);
  /* a fluid of the same count but other radii: "created for exactly these
   * particles" (stepper.h). */
  const double radii[4] = {1, 1, 1, 3.5};
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  ms_fluid *other;
  assert_status(ms_fluid_create(&qp, 4, radii, &other), MS_OK);
  ms_status s1 = ms_stepper_create(&tp, &a.sw, 1, a.field, other, &st);
  /* Once failed: only the particle count is compared; the radii are not. */
  CONTRACT(s1 != MS_OK, "ms_stepper_create accepts a fluid made for other radii (%s)",
              ms_status_name(s1));
  ms_stepper_destroy(st);
  st = NULL;
  ms_fluid_destroy(other);
  /* two swimmers on top of each other */
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(3, 2.0, &sp, &fp);
  ms_swimmer *two[2];
  assert_status(ms_swimmer_create(&sp, &two[0]), MS_OK);
  assert_status(ms_swimmer_create(&sp, &two[1]), MS_OK);
  ms_fluid *q2;
  assert_status(ms_fluid_create_for_swimmers(&qp, two, 2, &q2), MS_OK);
  assert_status(ms_stepper_create(&tp, two, 2, a.field, q2, &st), MS_ERR_OVERLAP);
  assert_null(st);
  /* moved apart they are a valid scene */
  const double c2[3] = {0, 50, 0};
  assert_status(ms_swimmer_place(two[1], c2, identity), MS_OK);
  assert_status(ms_stepper_create(&tp, two, 2, a.field, q2, &st), MS_OK);
  ms_stepper_destroy(st);
  st = NULL;
  /* a start that already breaks length_tol: bead 2 moved 0.01 along the
   * chain, a 5 % error on l = 0.2 */
  double pos[12];
  assert_status(ms_swimmer_get_positions(two[0], pos, 12), MS_OK);
  pos[3] += 0.01;
  assert_status(ms_swimmer_set_positions(two[0], pos, 12), MS_OK);
  assert_status(ms_stepper_create(&tp, two, 2, a.field, q2, &st), MS_ERR_LENGTH);
  assert_null(st);
  ms_fluid_destroy(q2);
  ms_swimmer_destroy(two[0]);
  ms_swimmer_destroy(two[1]);
  scene_free(&a);
  scene_free(&b);
}

/* An absurd but valid N: MS_MAX_BEADS beads are a valid swimmer (10 MB),
 * the implicit stepper's dense Newton matrices (terabytes) are refused with
 * MS_ERR_NOMEM, and so is a dense stresslet mobility forced on it. */
static void test_absurd_sizes(void **state) {
  (void)state;
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(MS_MAX_BEADS, 2.0, &sp, &fp);
  ms_swimmer *w;
  assert_status(ms_swimmer_create(&sp, &w), MS_OK);
  assert_int_equal(ms_swimmer_n_particles(w), MS_MAX_BEADS + 1);
  ms_field *f;
  assert_status(ms_field_create(&fp, &f), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  ms_fluid *q = NULL;
  qp.dense_max = SIZE_MAX; /* 55 n^2 doubles: 4.4 TB */
  assert_status(ms_fluid_create_for_swimmers(&qp, &w, 1, &q), MS_ERR_NOMEM);
  assert_null(q);
  qp.dense_max = 512;
  qp.level = MS_FCM_TORQUES;
  assert_status(ms_fluid_create_for_swimmers(&qp, &w, 1, &q), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  ms_stepper *st = NULL;
  assert_status(ms_stepper_create(&tp, &w, 1, f, q, &st), MS_ERR_NOMEM);
  assert_null(st);
  ms_fluid_destroy(q);
  ms_field_destroy(f);
  ms_swimmer_destroy(w);
}

static ms_status stop_after(double t, double t_end, uint64_t steps, void *user) {
  (void)t_end;
  double *stop = user; /* {t_stop, t_seen} */
  stop[1] = t;
  (void)steps;
  return t >= stop[0] ? MS_ERR_INVALID : MS_OK;
}

static void test_stepper_runtime_misuse(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, 2.0, MS_METHOD_IMPLICIT);
  double T = ms_field_period(s.field), dt = ms_stepper_dt(s.st);
  assert_status(ms_stepper_advance(s.st, 0.1 * T), MS_OK);
  size_t len;
  unsigned char *keep = state_bytes(s.st, &len);
  double *wkeep = swimmer_state(s.sw);
  /* times */
  assert_status(ms_stepper_advance(s.st, 0.05 * T), MS_ERR_INVALID);
  assert_status(ms_stepper_advance(s.st, NAN), MS_ERR_NONFINITE);
  assert_status(ms_stepper_advance(s.st, INFINITY), MS_ERR_NONFINITE);
  assert_status(ms_stepper_advance(s.st, -INFINITY), MS_ERR_NONFINITE);
  assert_true(strlen(ms_stepper_last_error(s.st)) > 0);
  /* buffers */
  double v[12], r[12];
  assert_status(ms_stepper_last_velocities(s.st, v, r, 11), MS_ERR_SIZE);
  assert_status(ms_stepper_last_velocities(s.st, v, r, 0), MS_ERR_SIZE);
  assert_status(ms_stepper_last_velocities(s.st, NULL, NULL, 12), MS_OK);
  ms_evaluation ev = {.force = v};
  assert_status(ms_stepper_evaluate(s.st, NULL, s.np), MS_ERR_NULL);
  assert_status(ms_stepper_evaluate(s.st, &ev, s.np + 1), MS_ERR_SIZE);
  assert_status(ms_stepper_evaluate(s.st, &ev, 0), MS_ERR_SIZE);
  unsigned char small[16];
  assert_status(ms_stepper_save(s.st, small, sizeof small), MS_ERR_SIZE);
  assert_status(ms_stepper_save(s.st, NULL, len), MS_ERR_NULL);
  assert_status(ms_stepper_save(s.st, small, 0), MS_ERR_SIZE);
  /* diagnostics: required outputs, optional ones NULL */
  double rate = 2.385;
  assert_status(ms_stepper_get_profile(s.st, NULL), MS_ERR_NULL);
  assert_status(ms_stepper_stiffness(s.st, NULL, NULL), MS_ERR_NULL);
  assert_status(ms_stepper_link_extremes(s.st, NULL, NULL), MS_OK);
  assert_state_is(s.st, keep, len);
  /* the stiffness diagnostic evaluates the state but must not change it */
  assert_status(ms_stepper_stiffness(s.st, &rate, NULL), MS_OK);
  assert_true(isfinite(rate) && rate > 0);
  assert_swimmer_is(s.sw, wkeep);
  assert_swimmer_is(s.sw, wkeep);
  /* a progress callback that stops the run keeps the state it reports */
  double stop[2] = {0.1 * T + 2.5 * dt, 0};
  assert_status(ms_stepper_set_progress(s.st, stop_after, stop), MS_OK);
  assert_status(ms_stepper_advance(s.st, T), MS_ERR_CALLBACK);
  assert_true(ms_stepper_time(s.st) == stop[1]);
  assert_true(stop[1] >= stop[0] && stop[1] < T);
  assert_status(ms_stepper_set_progress(s.st, NULL, NULL), MS_OK);
  assert_status(ms_stepper_advance(s.st, T), MS_OK);
  free(keep);
  free(wkeep);
  scene_free(&s);
}

/* A field callback that fails or turns NaN in the middle of a run: the step
 * fails with a status and the last good state is kept. */
static void test_field_callback_failure(void **state) {
  (void)state;
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(3, 2.0, &sp, &fp);
  for (int kind = 0; kind < 3; kind++) {
    double mode[2] = {0.3, (double)kind};
    fp.kind = MS_FIELD_CALLBACK;
    fp.callback = cb_field;
    fp.user = mode;
    ms_swimmer *w;
    ms_field *f;
    ms_fluid *q;
    ms_stepper *st;
    assert_status(ms_swimmer_create(&sp, &w), MS_OK);
    assert_status(ms_field_create(&fp, &f), MS_OK);
    ms_fluid_params qp;
    ms_fluid_params_default(&qp);
    assert_status(ms_fluid_create_for_swimmers(&qp, &w, 1, &q), MS_OK);
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    tp.dt = 0.05;
    tp.tol = 0; /* fixed steps of dt */
    assert_status(ms_stepper_create(&tp, &w, 1, f, q, &st), MS_OK);
    assert_status(ms_stepper_advance(st, 0.25), MS_OK);
    size_t len;
    unsigned char *keep = state_bytes(st, &len);
    double *wkeep = swimmer_state(w);
    ms_status got = ms_stepper_advance(st, 1.0);
    ms_status want = kind == 0 ? MS_ERR_CALLBACK : MS_ERR_NONFINITE;
    /* the header of ms_stepper_step() lists MS_ERR_CALLBACK for a field
     * callback; a non-finite field is MS_ERR_NONFINITE from ms_field_eval()
     * and may be reported as it is or as MS_ERR_UNSTABLE */
    if (kind == 0)
      assert_status(got, want);
    else
      assert_true(got == MS_ERR_NONFINITE || got == MS_ERR_UNSTABLE || got == MS_ERR_CALLBACK);
    assert_true(strlen(ms_stepper_last_error(st)) > 0);
    /* the state is the last accepted one: at most t_fail, finite */
    assert_true(ms_stepper_time(st) <= 0.3 + 1e-12);
    double *now = swimmer_state(w);
    for (size_t i = 0; i < 12 * ms_swimmer_n_particles(w); i++) assert_true(isfinite(now[i]));
    free(now);
    /* one step past 0.25 (to 0.3) may have been accepted; a second failing
     * call changes nothing more. Only the work counters move (rejected
     * attempts, Jacobian builds and evaluations are counted, stepper.h). */
    free(keep);
    free(wkeep);
    keep = state_bytes(st, &len);
    wkeep = swimmer_state(w);
    double t_kept = ms_stepper_time(st);
    uint64_t steps_kept = ms_stepper_steps(st);
    assert_true(ms_stepper_advance(st, 1.0) != MS_OK);
    assert_true(ms_stepper_time(st) == t_kept);
    assert_true(ms_stepper_steps(st) == steps_kept);
    assert_swimmer_is(w, wkeep);
    free(keep);
    free(wkeep);
    ms_stepper_destroy(st);
    ms_fluid_destroy(q);
    ms_field_destroy(f);
    ms_swimmer_destroy(w);
  }
}

static void test_checkpoint_memory_misuse(void **state) {
  (void)state;
  scene a, b, c, d;
  scene_make(&a, 3, 2.0, MS_METHOD_IMPLICIT);
  scene_make(&b, 4, 2.0, MS_METHOD_IMPLICIT);  /* another particle count */
  scene_make(&c, 3, 2.0, MS_METHOD_EXPLICIT);  /* another method */
  scene_make(&d, 3, 2.5, MS_METHOD_IMPLICIT);  /* same count, other radius */
  assert_status(ms_stepper_advance(a.st, 0.2), MS_OK);
  size_t len;
  unsigned char *ck = state_bytes(a.st, &len);
  scene *others[3] = {&b, &c, &d};
  for (int k = 0; k < 3; k++) {
    size_t ol;
    unsigned char *keep = state_bytes(others[k]->st, &ol);
    double *wkeep = swimmer_state(others[k]->sw);
    ms_status st = ms_stepper_restore(others[k]->st, ck, len);
    /* a foreign buffer is MS_ERR_FORMAT; one whose length differs from this
     * scene's may also be reported as MS_ERR_SIZE (stepper.h lists both) */
    assert_true(st == MS_ERR_FORMAT || (st == MS_ERR_SIZE && ol != len));
    assert_true(strlen(ms_stepper_last_error(others[k]->st)) > 0);
    assert_state_is(others[k]->st, keep, ol);
    assert_swimmer_is(others[k]->sw, wkeep);
    free(keep);
    free(wkeep);
  }
  assert_int_equal(ms_stepper_state_size(d.st), len); /* same size: only the fingerprint differs */

  /* damaged buffers into the right scene: nothing changes */
  unsigned char *keep = state_bytes(a.st, &len);
  double *wkeep = swimmer_state(a.sw);
  assert_status(ms_stepper_restore(a.st, NULL, len), MS_ERR_NULL);
  const size_t cuts[] = {0, 1, 8, 31, 39, 40, len / 2, len - 1};
  for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
    ms_status st = ms_stepper_restore(a.st, ck, cuts[k]);
    assert_true(st == MS_ERR_FORMAT || st == MS_ERR_SIZE);
  }
  unsigned char *big = malloc(len + 8);
  memcpy(big, ck, len);
  memset(big + len, 0, 8);
  ms_status st = ms_stepper_restore(a.st, big, len + 8);
  assert_true(st == MS_ERR_FORMAT || st == MS_ERR_SIZE);
  free(big);
  /* one flipped bit anywhere: header, state or checksum */
  unsigned char *bad = malloc(len);
  const size_t at[] = {0, 7, 9, 13, 17, 25, 33, 100, len / 2, len - 9, len - 1};
  for (size_t k = 0; k < sizeof at / sizeof at[0]; k++) {
    memcpy(bad, ck, len);
    bad[at[k]] ^= 0x10;
    assert_status(ms_stepper_restore(a.st, bad, len), MS_ERR_FORMAT);
  }
  /* random bytes of the right length */
  ms_rng rng = {0x2385u};
  for (int rep = 0; rep < 4; rep++) {
    for (size_t i = 0; i < len; i++) bad[i] = (unsigned char)(256 * ms_rng_uniform(&rng));
    assert_status(ms_stepper_restore(a.st, bad, len), MS_ERR_FORMAT);
  }
  assert_state_is(a.st, keep, len);
  assert_swimmer_is(a.sw, wkeep);
  /* A checkpoint of this very scene whose checksum is right but whose time
   * step is negative (the 2nd double of the state, after the 32-byte header
   * and the 19 doubles of the scene record): restoring it must not leave a
   * stepper that advance() would loop on forever. */
  memcpy(bad, ck, len);
  double neg = -0.01;
  memcpy(bad + 32 + 19 * 8 + 8, &neg, sizeof neg);
  uint64_t sum = tf_fnv1a(bad, len - 8);
  memcpy(bad + len - 8, &sum, 8);
  st = ms_stepper_restore(a.st, bad, len);
  /* Once failed: the restored content is not validated (dt, t, finiteness,
   * frames), so this is accepted and ms_stepper_advance() would then step
   * backwards without end. The test does not call advance. */
  CONTRACT(st != MS_OK || ms_stepper_dt(a.st) > 0,
              "ms_stepper_restore accepts a checkpoint with dt = %g (%s)", ms_stepper_dt(a.st),
              ms_status_name(st));
  /* whatever happened, the genuine checkpoint restores and the run goes on */
  assert_status(ms_stepper_restore(a.st, ck, len), MS_OK);
  assert_state_is(a.st, ck, len);
  assert_status(ms_stepper_advance(a.st, 0.4), MS_OK);
  free(bad);
  free(keep);
  free(wkeep);
  free(ck);
  scene_free(&a);
  scene_free(&b);
  scene_free(&c);
  scene_free(&d);
}

static void write_bytes(const char *path, const void *b, size_t n) {
  FILE *f = fopen(path, "wb");
  assert_non_null(f);
  assert_int_equal(fwrite(b, 1, n, f), n);
  assert_int_equal(fclose(f), 0);
}

static void test_checkpoint_file_misuse(void **state) {
  (void)state;
  char dir[] = "/tmp/ms_misuse_XXXXXX";
  assert_non_null(mkdtemp(dir));
  char path[256], other[256], sub[256], tmp[300];
  snprintf(path, sizeof path, "%s/ck.bin", dir);
  snprintf(other, sizeof other, "%s/other.bin", dir);
  snprintf(sub, sizeof sub, "%s/subdir", dir);
  assert_int_equal(mkdir(sub, 0700), 0);
  scene a, b;
  scene_make(&a, 3, 2.0, MS_METHOD_IMPLICIT);
  scene_make(&b, 4, 2.0, MS_METHOD_IMPLICIT);
  assert_status(ms_stepper_advance(a.st, 0.2), MS_OK);
  assert_status(ms_stepper_checkpoint_write(a.st, path), MS_OK);
  assert_status(ms_stepper_checkpoint_write(a.st, NULL), MS_ERR_NULL);
  assert_status(ms_stepper_checkpoint_read(a.st, NULL), MS_ERR_NULL);
  size_t len;
  unsigned char *ck = state_bytes(a.st, &len);
  unsigned char *keep_b;
  size_t lb;
  keep_b = state_bytes(b.st, &lb);
  /* into another scene */
  assert_status(ms_stepper_checkpoint_read(b.st, path), MS_ERR_FORMAT);
  assert_state_is(b.st, keep_b, lb);
  /* missing, a directory, empty, truncated, longer, random */
  unsigned char *keep = state_bytes(a.st, &len);
  snprintf(tmp, sizeof tmp, "%s/none.bin", dir);
  assert_status(ms_stepper_checkpoint_read(a.st, tmp), MS_ERR_IO);
  assert_true(strlen(ms_stepper_last_error(a.st)) > 0);
  /* a directory opens but cannot be read (EISDIR): MS_ERR_IO */
  assert_status(ms_stepper_checkpoint_read(a.st, sub), MS_ERR_IO);
  write_bytes(other, ck, 0);
  assert_status(ms_stepper_checkpoint_read(a.st, other), MS_ERR_FORMAT);
  write_bytes(other, ck, len - 1);
  assert_status(ms_stepper_checkpoint_read(a.st, other), MS_ERR_FORMAT);
  write_bytes(other, ck, 20);
  assert_status(ms_stepper_checkpoint_read(a.st, other), MS_ERR_FORMAT);
  unsigned char *longer = malloc(len + 1);
  memcpy(longer, ck, len);
  longer[len] = 'x';
  write_bytes(other, longer, len + 1);
  assert_status(ms_stepper_checkpoint_read(a.st, other), MS_ERR_FORMAT);
  ms_rng rng = {77};
  for (size_t i = 0; i <= len; i++) longer[i] = (unsigned char)(256 * ms_rng_uniform(&rng));
  write_bytes(other, longer, len);
  assert_status(ms_stepper_checkpoint_read(a.st, other), MS_ERR_FORMAT);
  free(longer);
  assert_state_is(a.st, keep, len);
  /* writes that cannot happen: a missing directory, a path that is a
   * directory (the rename fails and the temporary file is removed) */
  snprintf(tmp, sizeof tmp, "%s/no/such/dir/ck.bin", dir);
  assert_status(ms_stepper_checkpoint_write(a.st, tmp), MS_ERR_IO);
  assert_status(ms_stepper_checkpoint_write(a.st, sub), MS_ERR_IO);
  /* the failed writes left no temporary behind: the directory holds what
   * the test made and nothing else */
  DIR *dd = opendir(dir);
  assert_non_null(dd);
  struct dirent *de;
  while ((de = readdir(dd)))
    assert_true(!strcmp(de->d_name, ".") || !strcmp(de->d_name, "..") ||
                !strcmp(de->d_name, "ck.bin") || !strcmp(de->d_name, "other.bin") ||
                !strcmp(de->d_name, "subdir"));
  closedir(dd);
  /* the good file still restores */
  assert_status(ms_stepper_checkpoint_read(a.st, path), MS_OK);
  assert_state_is(a.st, ck, len);
  free(ck);
  free(keep);
  free(keep_b);
  scene_free(&a);
  scene_free(&b);
  remove(path);
  remove(other);
  rmdir(sub);
  assert_int_equal(rmdir(dir), 0);
}

/* Every destroy order the documentation allows: the stepper first, then the
 * borrowed objects in any order; objects never used by a stepper at any time.
 * ASan and valgrind prove there is no use after free and no leak. */
static void test_destroy_orders(void **state) {
  (void)state;
  for (int order = 0; order < 6; order++) {
    scene s;
    scene_make(&s, 3, 2.0, order % 2 ? MS_METHOD_EXPLICIT : MS_METHOD_IMPLICIT);
    assert_status(ms_stepper_step(s.st), MS_OK);
    ms_stepper_destroy(s.st);
    /* the swimmer keeps the last state and stays usable */
    double c[3];
    assert_status(ms_swimmer_sphere_centre(s.sw, c), MS_OK);
    assert_true(isfinite(c[0]) && isfinite(c[1]) && isfinite(c[2]));
    switch (order / 2) {
      case 0:
        ms_swimmer_destroy(s.sw);
        ms_field_destroy(s.field);
        ms_fluid_destroy(s.fluid);
        break;
      case 1:
        ms_fluid_destroy(s.fluid);
        ms_swimmer_destroy(s.sw);
        ms_field_destroy(s.field);
        break;
      default:
        ms_field_destroy(s.field);
        ms_fluid_destroy(s.fluid);
        ms_swimmer_destroy(s.sw);
        break;
    }
  }
  /* objects never joined into a stepper */
  ms_swimmer_params sp;
  ms_field_params fp;
  swimmer_params(3, 2.0, &sp, &fp);
  ms_swimmer *w;
  ms_field *f;
  ms_fluid *q;
  assert_status(ms_swimmer_create(&sp, &w), MS_OK);
  assert_status(ms_field_create(&fp, &f), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  assert_status(ms_fluid_create_for_swimmers(&qp, &w, 1, &q), MS_OK);
  ms_swimmer_destroy(w); /* the fluid copied the radii: it does not borrow */
  assert_int_equal(ms_fluid_n_particles(q), 4);
  ms_fluid_destroy(q);
  ms_field_destroy(f);
  /* a stepper can be re-created on the same objects after a destroy */
  scene s;
  scene_make(&s, 3, 2.0, MS_METHOD_IMPLICIT);
  ms_stepper_destroy(s.st);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  assert_status(ms_stepper_create(&tp, &s.sw, 1, s.field, s.fluid, &s.st), MS_OK);
  assert_status(ms_stepper_step(s.st), MS_OK);
  scene_free(&s);
}

static void test_farfield_misuse(void **state) {
  (void)state;
  double G[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9}, GS[9], GA[9], T[3], v[3], tr;
  const double tau[3] = {0, 0, 1}, x[3] = {0, 0, 5}, zero[3] = {0, 0, 0};
  assert_status(ms_farfield_dipole(NULL, NULL, G), MS_ERR_NULL);
  assert_status(ms_farfield_dipole(NULL, tau, NULL), MS_ERR_NULL);
  const double taun[3] = {0, NAN, 0};
  assert_status(ms_farfield_dipole(NULL, taun, G), MS_ERR_NONFINITE);
  const double pos[6] = {0, 0, 0, 3, 0, 0}, force[6] = {1, 0, 0, -1, 0, 0};
  assert_status(ms_farfield_total(0, pos, force, NULL, NULL, zero, G, NULL), MS_ERR_INVALID);
  assert_status(ms_farfield_total(SIZE_MAX, pos, force, NULL, NULL, zero, G, NULL),
                MS_ERR_INVALID);
  assert_status(ms_farfield_total(2, NULL, force, NULL, NULL, zero, G, NULL), MS_ERR_NULL);
  assert_status(ms_farfield_total(2, pos, force, NULL, NULL, NULL, G, NULL), MS_ERR_NULL);
  const double yn[3] = {INFINITY, 0, 0};
  assert_status(ms_farfield_total(2, pos, force, NULL, NULL, yn, G, NULL), MS_ERR_NONFINITE);
  const double huge[6] = {1e300, 0, 0, -1e300, 0, 0}, far[6] = {-1e300, 0, 0, 1e300, 0, 0};
  assert_status(ms_farfield_total(2, far, huge, NULL, NULL, zero, G, NULL), MS_ERR_NONFINITE);
  assert_status(ms_farfield_split(NULL, GS, GA, &tr), MS_ERR_NULL);
  assert_status(ms_farfield_torque(G, NULL), MS_ERR_NULL);
  double Gn[9] = {0, 0, 0, 0, NAN, 0, 0, 0, 0};
  assert_status(ms_farfield_split(Gn, GS, GA, NULL), MS_ERR_NONFINITE);
  assert_status(ms_farfield_torque(Gn, T), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, 1.0, zero, v), MS_ERR_INVALID);
  assert_status(ms_farfield_flow(G, G, 0.0, x, v), MS_ERR_INVALID);
  assert_status(ms_farfield_flow(G, G, -1.0, x, v), MS_ERR_INVALID);
  assert_status(ms_farfield_flow(G, G, NAN, x, v), MS_ERR_NONFINITE);
  assert_status(ms_farfield_flow(G, G, 1.0, x, NULL), MS_ERR_NULL);
  double w = 2.385;
  assert_status(ms_farfield_repulsion(G, 1.0, 0.0, &w), MS_ERR_INVALID);
  assert_status(ms_farfield_repulsion(G, 1.0, -3.0, &w), MS_ERR_INVALID);
  assert_status(ms_farfield_precession(G, 1.0, NAN, &w), MS_ERR_NONFINITE);
  assert_status(ms_farfield_consecutive(G, 0.0, 3.0, &w), MS_ERR_INVALID);
  assert_status(ms_farfield_consecutive(G, 1.0, 3.0, NULL), MS_ERR_NULL);
  assert_true(w == 2.385);
  /* means in the wrong state or mode */
  ms_farfield_mean m = {0};
  double mean[9], wt;
  assert_status(ms_farfield_mean_get(&m, mean, &wt), MS_ERR_STATE);
  assert_status(ms_farfield_mean_reset(NULL), MS_ERR_NULL);
  assert_status(ms_farfield_mean_add(&m, G, -1.0), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add(&m, G, NAN), MS_ERR_NONFINITE);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 0.0, G), MS_OK);
  assert_status(ms_farfield_mean_get(&m, mean, &wt), MS_ERR_STATE); /* one sample: no width */
  assert_status(ms_farfield_mean_add(&m, G, 1.0), MS_ERR_STATE);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 0.0, G), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add_trapezoid(&m, -1.0, G), MS_ERR_INVALID);
  assert_status(ms_farfield_mean_add_trapezoid(&m, NAN, G), MS_ERR_NONFINITE);
  ms_farfield_mean copy = m;
  m.mode = (ms_farfield_mean_mode)77;
  assert_status(ms_farfield_mean_add(&m, G, 1.0), MS_ERR_STATE);
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, G), MS_ERR_STATE);
  assert_status(ms_farfield_mean_get(&m, mean, NULL), MS_ERR_STATE);
  m = copy;
  assert_status(ms_farfield_mean_add_trapezoid(&m, 1.0, G), MS_OK);
  assert_status(ms_farfield_mean_get(&m, mean, &wt), MS_OK);
  for (int k = 0; k < 9; k++) assert_true(mean[k] == G[k]); /* constant samples: exact */
  assert_true(wt == 1.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_status_strings),
      cmocka_unit_test(test_null_everywhere),
      cmocka_unit_test(test_message_truncation),
      cmocka_unit_test(test_field_misuse),
      cmocka_unit_test(test_swimmer_params_misuse),
      cmocka_unit_test(test_dimensionless_misuse),
      cmocka_unit_test(test_swimmer_buffers),
      cmocka_unit_test(test_fluid_misuse),
      cmocka_unit_test(test_stepper_params_misuse),
      cmocka_unit_test(test_stepper_create_misuse),
      cmocka_unit_test(test_absurd_sizes),
      cmocka_unit_test(test_stepper_runtime_misuse),
      cmocka_unit_test(test_field_callback_failure),
      cmocka_unit_test(test_checkpoint_memory_misuse),
      cmocka_unit_test(test_checkpoint_file_misuse),
      cmocka_unit_test(test_destroy_orders),
      cmocka_unit_test(test_farfield_misuse),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
