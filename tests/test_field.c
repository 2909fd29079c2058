/* The applied field: eqs. (23) and (26) at several times, the callback, validation. */
#include "ms_test.h"

#include <magswim/magswim.h>

#include <string.h>

/* The field formulas are two multiplications and a cos/sin; libm's cos and
 * sin are accurate to about 1 ulp, so 4 ulp relative plus 4 ulp of H0
 * absolute bounds the difference from the reference expression. */
#define FIELD_RTOL (4 * 2.2e-16)

static ms_field *make(ms_field_kind kind, double H0, double h0, double omega, double phase) {
  ms_field_params p;
  ms_field_params_default(&p);
  p.kind = kind;
  p.H0 = H0;
  p.h0 = h0;
  p.omega = omega;
  p.phase = phase;
  ms_field *f = NULL;
  assert_status(ms_field_create(&p, &f), MS_OK);
  return f;
}

static void test_planar(void **state) {
  (void)state;
  const double H0 = 2.385, h0 = 1.16, w = 0.73, ph = 0.41;
  ms_field *f = make(MS_FIELD_PLANAR, H0, h0, w, ph);
  const double times[] = {0.0, 0.37, 1.9, -4.2, 123.456};
  for (size_t i = 0; i < 5; i++) {
    double H[3], t = times[i];
    assert_status(ms_field_eval(f, t, H), MS_OK);
    assert_close(H[0], -H0, FIELD_RTOL, 0);
    assert_close(H[1], -H0 * h0 * cos(w * t + ph), FIELD_RTOL, FIELD_RTOL * H0);
    assert_true(H[2] == 0.0);
  }
  /* one period later the field repeats */
  double Ha[3], Hb[3];
  ms_field_eval(f, 0.2, Ha);
  ms_field_eval(f, 0.2 + ms_field_period(f), Hb);
  /* w (t + 2 pi / w) rounds to within a few ulp of w t + 2 pi (about 1e-15
   * absolute); cos moves by at most that much times H0 h0 */
  assert_close(Hb[1], Ha[1], 0, 1e-14 * H0 * h0);
  assert_close(ms_field_period(f), 2 * M_PI / w, FIELD_RTOL, 0);
  ms_field_destroy(f);
}

static void test_rotating(void **state) {
  (void)state;
  const double H0 = 53.6, h0 = 0.85, w = 1.7, ph = -0.3;
  ms_field *f = make(MS_FIELD_ROTATING, H0, h0, w, ph);
  for (double t = -1.0; t < 5.0; t += 0.77) {
    double H[3];
    assert_status(ms_field_eval(f, t, H), MS_OK);
    assert_close(H[0], -H0, FIELD_RTOL, 0);
    assert_close(H[1], -H0 * h0 * cos(w * t + ph), FIELD_RTOL, FIELD_RTOL * H0);
    assert_close(H[2], -H0 * h0 * sin(w * t + ph), FIELD_RTOL, FIELD_RTOL * H0);
    /* the rotating part has constant magnitude H0 h0 */
    assert_close(hypot(H[1], H[2]), H0 * h0, 8 * 2.2e-16, 0);
  }
  ms_field_destroy(f);
}

typedef struct {
  int calls;
  int fail_after;
  int give_nan;
} cb_data;

static ms_status cb(double t, double H[3], void *user) {
  cb_data *d = user;
  d->calls++;
  if (d->fail_after >= 0 && d->calls > d->fail_after) return MS_ERR_INVALID;
  H[0] = t;
  H[1] = 2 * t;
  H[2] = d->give_nan ? NAN : -t * t;
  return MS_OK;
}

static void test_callback(void **state) {
  (void)state;
  cb_data d = {0, 2, 0};
  ms_field_params p;
  ms_field_params_default(&p);
  p.kind = MS_FIELD_CALLBACK;
  p.callback = cb;
  p.user = &d;
  ms_field *f = NULL;
  assert_status(ms_field_create(&p, &f), MS_OK);
  double H[3] = {7, 7, 7};
  assert_status(ms_field_eval(f, 1.5, H), MS_OK);
  assert_true(H[0] == 1.5 && H[1] == 3.0 && H[2] == -2.25);
  assert_status(ms_field_eval(f, 2.0, H), MS_OK);
  /* the third call fails: status reported, output untouched */
  assert_status(ms_field_eval(f, 3.0, H), MS_ERR_CALLBACK);
  assert_true(H[0] == 2.0);
  d.fail_after = -1;
  d.give_nan = 1;
  assert_status(ms_field_eval(f, 4.0, H), MS_ERR_NONFINITE);
  assert_true(H[0] == 2.0);
  assert_int_equal(d.calls, 4);
  ms_field_destroy(f);
}

static void test_invalid(void **state) {
  (void)state;
  ms_field_params p;
  ms_field *f = (ms_field *)&p; /* must be reset to NULL on failure */
  assert_status(ms_field_params_default(NULL), MS_ERR_NULL);
  ms_field_params_default(&p);
  assert_status(ms_field_create(NULL, &f), MS_ERR_NULL);
  assert_null(f);
  assert_status(ms_field_create(&p, NULL), MS_ERR_NULL);

  char msg[128];
  ms_field_params q = p;
  q.H0 = 0;
  assert_status(ms_field_params_check(&q, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "H0"));
  q = p;
  q.H0 = -1;
  assert_status(ms_field_create(&q, &f), MS_ERR_INVALID);
  q = p;
  q.h0 = -0.1;
  assert_status(ms_field_create(&q, &f), MS_ERR_INVALID);
  q = p;
  q.omega = 0;
  assert_status(ms_field_create(&q, &f), MS_ERR_INVALID);
  q = p;
  q.mu0 = -2;
  assert_status(ms_field_create(&q, &f), MS_ERR_INVALID);
  q = p;
  q.phase = INFINITY;
  assert_status(ms_field_params_check(&q, msg, sizeof msg), MS_ERR_NONFINITE);
  assert_non_null(strstr(msg, "phase"));
  q = p;
  q.H0 = NAN;
  assert_status(ms_field_create(&q, &f), MS_ERR_NONFINITE);
  q = p;
  q.kind = (ms_field_kind)7;
  assert_status(ms_field_create(&q, &f), MS_ERR_INVALID);
  q = p;
  q.kind = MS_FIELD_CALLBACK;
  q.callback = NULL;
  assert_status(ms_field_create(&q, &f), MS_ERR_NULL);
  assert_null(f);
  assert_status(ms_field_params_check(NULL, msg, sizeof msg), MS_ERR_NULL);
  assert_status(ms_field_params_check(&p, NULL, 0), MS_OK);

  /* evaluation guards */
  assert_status(ms_field_create(&p, &f), MS_OK);
  double H[3] = {5, 5, 5};
  assert_status(ms_field_eval(f, NAN, H), MS_ERR_NONFINITE);
  assert_true(H[0] == 5);
  assert_status(ms_field_eval(NULL, 0, H), MS_ERR_NULL);
  assert_status(ms_field_eval(f, 0, NULL), MS_ERR_NULL);
  ms_field_params back;
  assert_status(ms_field_get_params(f, &back), MS_OK);
  assert_true(memcmp(&back, &p, sizeof p) == 0);
  ms_field_destroy(f);
  ms_field_destroy(NULL);
  assert_true(ms_field_period(NULL) == 0.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_planar),
      cmocka_unit_test(test_rotating),
      cmocka_unit_test(test_callback),
      cmocka_unit_test(test_invalid),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
