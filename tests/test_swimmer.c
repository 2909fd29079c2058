/* Swimmer parameters, the Mn/Sp mapping and the geometry of the straight start. */
#include "ms_test.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

/* The mapping is a handful of products, powers and one square root; each
 * operation rounds by at most 1 ulp and pow(x, 4) and pow(x, 0.25) by a few,
 * so a round trip stays within ~20 ulp. */
#define MAP_RTOL (20 * 2.2e-16)

static void test_defaults_match_paper(void **state) {
  (void)state;
  ms_swimmer_params p;
  assert_status(ms_swimmer_params_default(&p), MS_OK);
  assert_int_equal(p.n_beads, 15);
  double L, Kb;
  assert_status(ms_swimmer_params_derived(&p, &L, &Kb), MS_OK);
  /* the paper: L = (2.2 N - 0.2) a = 32.8 a for N = 15, R = 6 a */
  assert_close(L, 32.8, 4 * 2.2e-16, 0);
  assert_close(p.sphere_radius, 6.0, MAP_RTOL, 0);
  /* Sp = 3 at eta = omega = 1: K_b = 4 pi L^4 / 81 */
  assert_close(Kb, 4 * M_PI * pow(32.8, 4) / 81.0, MAP_RTOL, 0);
  assert_close(p.kappa, Kb * 0.2 / 2.2, MAP_RTOL, 0);
  assert_close(p.twist_modulus, p.kappa, 0, 0);
}

static void test_dimensionless_round_trip(void **state) {
  (void)state;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.Mn = 16.0;
  d.Sp = 4.37;
  d.h0 = 1.16;
  d.R_over_L = 0.129;
  d.C_over_kappa = 0.7;
  d.n_beads = 11;
  d.bead_radius = 1.3;
  d.link_length = 0.31;
  d.chi = 0.85;
  d.viscosity = 2.1;
  d.mu0 = 0.9;
  d.omega = 3.3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.kind = MS_FIELD_ROTATING;
  fp.phase = 0.25;
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  /* kind and phase are the caller's */
  assert_int_equal(fp.kind, MS_FIELD_ROTATING);
  assert_true(fp.phase == 0.25);
  ms_dimensionless back;
  assert_status(ms_dimensionless_from_params(&sp, &fp, d.viscosity, &back), MS_OK);
  assert_close(back.Mn, d.Mn, MAP_RTOL, 0);
  assert_close(back.Sp, d.Sp, MAP_RTOL, 0);
  assert_close(back.h0, d.h0, 0, 0);
  assert_close(back.C_over_kappa, d.C_over_kappa, MAP_RTOL, 0);
  assert_close(back.R_over_L, d.R_over_L, MAP_RTOL, 0);
  assert_int_equal(back.n_beads, d.n_beads);

  /* eq. (24) directly: Mn = pi mu0 (chi a H0 L)^2 / (6 K_b (1 - chi/6)(1 + chi/12)) */
  double L, Kb;
  ms_swimmer_params_derived(&sp, &L, &Kb);
  double x = d.chi * d.bead_radius * fp.H0 * L;
  double Mn = M_PI * d.mu0 * x * x / (6 * Kb * (1 - d.chi / 6) * (1 + d.chi / 12));
  assert_close(Mn, d.Mn, MAP_RTOL, 0);
  /* eq. (25) directly */
  assert_close(pow(4 * M_PI * d.viscosity * d.omega * pow(L, 4) / Kb, 0.25), d.Sp, MAP_RTOL, 0);
}

static void test_dimensionless_invalid(void **state) {
  (void)state;
  ms_dimensionless d, q;
  ms_swimmer_params sp, sp0;
  memset(&sp, 0x5a, sizeof sp);
  sp0 = sp;
  ms_dimensionless_default(&d);
  q = d;
  q.chi = 6.0; /* 1 - chi/6 = 0 in eq. (24) */
  assert_status(ms_dimensionless_to_params(&q, &sp, NULL), MS_ERR_INVALID);
  q = d;
  q.Sp = -1;
  assert_status(ms_dimensionless_to_params(&q, &sp, NULL), MS_ERR_INVALID);
  q = d;
  q.Mn = NAN;
  assert_status(ms_dimensionless_to_params(&q, &sp, NULL), MS_ERR_NONFINITE);
  q = d;
  q.n_beads = 0;
  assert_status(ms_dimensionless_to_params(&q, &sp, NULL), MS_ERR_INVALID);
  q = d;
  q.Sp = 1e-80; /* K_b overflows: refused, not passed on as Inf */
  assert_status(ms_dimensionless_to_params(&q, &sp, NULL), MS_ERR_NONFINITE);
  assert_true(memcmp(&sp, &sp0, sizeof sp) == 0);
  assert_status(ms_dimensionless_to_params(NULL, &sp, NULL), MS_ERR_NULL);
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  assert_status(ms_dimensionless_from_params(&sp, &fp, 0.0, &q), MS_ERR_INVALID);
  assert_status(ms_dimensionless_from_params(&sp, &fp, NAN, &q), MS_ERR_NONFINITE);
  sp.chi = 0;
  assert_status(ms_dimensionless_from_params(&sp, &fp, 1.0, &q), MS_ERR_INVALID);
}

static void test_params_invalid(void **state) {
  (void)state;
  ms_swimmer_params p, q;
  ms_swimmer_params_default(&p);
  ms_swimmer *s = (ms_swimmer *)&p;
  char msg[160];
  assert_status(ms_swimmer_params_check(&p, msg, sizeof msg), MS_OK);
  assert_string_equal(msg, "");
  q = p;
  q.n_beads = 0;
  assert_status(ms_swimmer_create(&q, &s), MS_ERR_INVALID);
  assert_null(s);
  q.n_beads = MS_MAX_BEADS + 1;
  assert_status(ms_swimmer_params_check(&q, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "n_beads"));
  double *fields[] = {&q.bead_radius, &q.link_length, &q.sphere_radius, &q.kappa};
  const char *names[] = {"bead_radius", "link_length", "sphere_radius", "kappa"};
  for (int i = 0; i < 4; i++) {
    q = p;
    fields[i] = (double *)((char *)&q + ((char *)fields[i] - (char *)&q));
    *fields[i] = 0.0;
    assert_status(ms_swimmer_params_check(&q, msg, sizeof msg), MS_ERR_INVALID);
    assert_non_null(strstr(msg, names[i]));
    *fields[i] = -1.0;
    assert_status(ms_swimmer_create(&q, &s), MS_ERR_INVALID);
    *fields[i] = NAN;
    assert_status(ms_swimmer_create(&q, &s), MS_ERR_NONFINITE);
    *fields[i] = INFINITY;
    assert_status(ms_swimmer_create(&q, &s), MS_ERR_NONFINITE);
  }
  q = p;
  q.chi = -0.5;
  assert_status(ms_swimmer_create(&q, &s), MS_ERR_INVALID);
  q = p;
  q.twist_modulus = -1;
  assert_status(ms_swimmer_create(&q, &s), MS_ERR_INVALID);
  q = p;
  q.chi = 0; /* a non-magnetic filament is allowed */
  q.twist_modulus = 0;
  assert_status(ms_swimmer_create(&q, &s), MS_OK);
  ms_swimmer_destroy(s);
  assert_status(ms_swimmer_create(NULL, &s), MS_ERR_NULL);
  assert_status(ms_swimmer_create(&p, NULL), MS_ERR_NULL);
  ms_swimmer_destroy(NULL);
}

/* A random proper rotation from a random unit quaternion. */
static void random_frame(ms_rng *r, double R[9]) {
  double q[4], n = 0;
  for (int k = 0; k < 4; k++) {
    q[k] = ms_rng_range(r, -1, 1);
    n += q[k] * q[k];
  }
  n = sqrt(n);
  for (int k = 0; k < 4; k++) q[k] /= n;
  double w = q[0], x = q[1], y = q[2], z = q[3];
  double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z),     2 * (x * z - w * y),
                 2 * (x * y - w * z),     1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
                 2 * (x * z + w * y),     2 * (y * z - w * x),     1 - 2 * (x * x + y * y)};
  memcpy(R, m, sizeof m);
}

static void test_straight_geometry(void **state) {
  (void)state;
  ms_swimmer_params p;
  ms_swimmer_params_default(&p);
  p.n_beads = 7;
  p.bead_radius = 1.3;
  p.link_length = 0.27;
  p.sphere_radius = 4.1;
  ms_swimmer *s;
  assert_status(ms_swimmer_create(&p, &s), MS_OK);
  size_t np = ms_swimmer_n_particles(s);
  assert_int_equal(np, 8);
  double pos[24], axes[72];
  assert_status(ms_swimmer_get_positions(s, pos, 24), MS_OK);
  assert_status(ms_swimmer_get_axes(s, axes, 72), MS_OK);
  /* bead centres 2a + l apart along +x, the sphere a + l + R beyond bead N;
   * each coordinate is a sum of at most N terms of size <= L: 1e-14 L */
  const double tol = 1e-14 * 20;
  for (size_t i = 0; i < 7; i++) {
    assert_close(pos[3 * i], i * (2 * 1.3 + 0.27), 0, tol);
    assert_true(pos[3 * i + 1] == 0 && pos[3 * i + 2] == 0);
  }
  assert_close(pos[21] - pos[18], 1.3 + 0.27 + 4.1, 0, tol);
  /* L = N(2a + l) - l is the distance from bead 1's free edge to bead N's far edge */
  double L;
  ms_swimmer_params_derived(&p, &L, NULL);
  assert_close(pos[18] + 1.3 - (pos[0] - 1.3), L, 0, tol);
  for (size_t i = 0; i < 8; i++) {
    const double *F = axes + 9 * i;
    assert_true(F[0] == 1 && F[4] == 1 && F[8] == 1);
  }
  ms_swimmer_destroy(s);
}

static void test_place_rotated(void **state) {
  (void)state;
  ms_rng r = {0x9e3779b97f4a7c15ULL};
  ms_swimmer_params p;
  ms_swimmer_params_default(&p);
  ms_swimmer *s;
  assert_status(ms_swimmer_create(&p, &s), MS_OK);
  size_t np = ms_swimmer_n_particles(s);
  double *ref = malloc(3 * np * sizeof(double));
  double *pos = malloc(3 * np * sizeof(double));
  double *axes = malloc(9 * np * sizeof(double));
  ms_swimmer_get_positions(s, ref, 3 * np);
  for (int trial = 0; trial < 5; trial++) {
    double R[9], c[3];
    random_frame(&r, R);
    for (int k = 0; k < 3; k++) c[k] = ms_rng_range(&r, -50, 50);
    assert_status(ms_swimmer_place(s, c, R), MS_OK);
    ms_swimmer_get_positions(s, pos, 3 * np);
    ms_swimmer_get_axes(s, axes, 9 * np);
    double sc[3];
    ms_swimmer_sphere_centre(s, sc);
    for (int k = 0; k < 3; k++) assert_close(sc[k], c[k], 0, 0);
    /* world = c + R^T (ref - ref_sphere): coordinates up to ~100, a few
     * roundings each: 1e-13 absolute */
    const double *rs = ref + 3 * (np - 1);
    for (size_t i = 0; i < np; i++) {
      double b[3] = {ref[3 * i] - rs[0], ref[3 * i + 1] - rs[1], ref[3 * i + 2] - rs[2]};
      for (int k = 0; k < 3; k++) {
        double w = c[k] + R[k] * b[0] + R[3 + k] * b[1] + R[6 + k] * b[2];
        assert_close(pos[3 * i + k], w, 0, 1e-12);
      }
      for (int k = 0; k < 9; k++) assert_true(axes[9 * i + k] == R[k]);
    }
    /* frames orthonormal and right-handed: t x p = q to round-off */
    double tp[3] = {R[1] * R[5] - R[2] * R[4], R[2] * R[3] - R[0] * R[5],
                    R[0] * R[4] - R[1] * R[3]};
    for (int k = 0; k < 3; k++) assert_close(tp[k], R[6 + k], 0, 1e-15 * 8);
  }
  /* a reflection or a sheared frame is refused and nothing moves */
  double before[3], after[3];
  ms_swimmer_sphere_centre(s, before);
  const double refl[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
  const double shear[9] = {1, 0, 0, 0.01, 1, 0, 0, 0, 1};
  const double c0[3] = {0, 0, 0};
  assert_status(ms_swimmer_place(s, c0, refl), MS_ERR_FRAME);
  assert_status(ms_swimmer_place(s, c0, shear), MS_ERR_FRAME);
  const double cn[3] = {0, NAN, 0};
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  assert_status(ms_swimmer_place(s, cn, id), MS_ERR_NONFINITE);
  ms_swimmer_sphere_centre(s, after);
  assert_true(memcmp(before, after, sizeof before) == 0);
  free(ref);
  free(pos);
  free(axes);
  ms_swimmer_destroy(s);
}

static void test_set_get_validation(void **state) {
  (void)state;
  ms_swimmer_params p;
  ms_swimmer_params_default(&p);
  p.n_beads = 3;
  ms_swimmer *s;
  assert_status(ms_swimmer_create(&p, &s), MS_OK);
  double pos[12], axes[36], keep[12], keepa[36];
  ms_swimmer_get_positions(s, keep, 12);
  ms_swimmer_get_axes(s, keepa, 36);
  memcpy(pos, keep, sizeof pos);
  memcpy(axes, keepa, sizeof axes);
  assert_status(ms_swimmer_get_positions(s, pos, 11), MS_ERR_SIZE);
  assert_status(ms_swimmer_set_positions(s, pos, 13), MS_ERR_SIZE);
  assert_status(ms_swimmer_get_axes(s, axes, 35), MS_ERR_SIZE);
  assert_status(ms_swimmer_get_positions(NULL, pos, 12), MS_ERR_NULL);
  assert_status(ms_swimmer_set_positions(s, NULL, 12), MS_ERR_NULL);
  /* bead 2 pushed onto bead 1 (distance 1.9 < 2a) */
  pos[3] = 1.9;
  assert_status(ms_swimmer_set_positions(s, pos, 12), MS_ERR_OVERLAP);
  /* exactly touching is also refused */
  pos[3] = 2.0;
  assert_status(ms_swimmer_set_positions(s, pos, 12), MS_ERR_OVERLAP);
  pos[3] = 2.2;
  pos[7] = INFINITY;
  assert_status(ms_swimmer_set_positions(s, pos, 12), MS_ERR_NONFINITE);
  pos[7] = 0.0;
  pos[4] = 0.5; /* a legal lateral move */
  assert_status(ms_swimmer_set_positions(s, pos, 12), MS_OK);
  double now[12];
  ms_swimmer_get_positions(s, now, 12);
  assert_true(now[4] == 0.5);
  /* frames: a 1e-6 shear is refused (tolerance 1e-9), a rotation accepted */
  axes[9 + 1] = 1e-6;
  assert_status(ms_swimmer_set_axes(s, axes, 36), MS_ERR_FRAME);
  axes[9 + 1] = NAN;
  assert_status(ms_swimmer_set_axes(s, axes, 36), MS_ERR_NONFINITE);
  double c = cos(0.3), sn = sin(0.3);
  const double rot[9] = {c, sn, 0, -sn, c, 0, 0, 0, 1};
  memcpy(axes + 9, rot, sizeof rot);
  assert_status(ms_swimmer_set_axes(s, axes, 36), MS_OK);
  double got[36];
  ms_swimmer_get_axes(s, got, 36);
  assert_true(memcmp(got, axes, sizeof got) == 0);
  /* a failed set leaves the old axes in place */
  axes[0] = 2;
  assert_status(ms_swimmer_set_axes(s, axes, 36), MS_ERR_FRAME);
  ms_swimmer_get_axes(s, got, 36);
  assert_true(got[0] == 1.0);
  ms_swimmer_params back;
  assert_status(ms_swimmer_get_params(s, &back), MS_OK);
  /* field by field: the padding after n_beads is not part of the value
   * (memcmp read it uninitialised under memcheck) */
  assert_int_equal(back.n_beads, p.n_beads);
  assert_true(back.bead_radius == p.bead_radius && back.link_length == p.link_length &&
              back.sphere_radius == p.sphere_radius && back.chi == p.chi &&
              back.kappa == p.kappa && back.twist_modulus == p.twist_modulus);
  assert_int_equal(ms_swimmer_n_particles(NULL), 0);
  ms_swimmer_destroy(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_match_paper),
      cmocka_unit_test(test_dimensionless_round_trip),
      cmocka_unit_test(test_dimensionless_invalid),
      cmocka_unit_test(test_params_invalid),
      cmocka_unit_test(test_straight_geometry),
      cmocka_unit_test(test_place_rotated),
      cmocka_unit_test(test_set_get_validation),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
