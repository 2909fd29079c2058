/* The force Jacobian unit (lib/jacobian.h) on a scene of two default
 * swimmers, bent at random: the assembled link part against central
 * differences of the scene's link forces, the magnetic part's symmetry (it
 * is minus the Hessian of the dipole energy) and its agreement with a
 * coarser difference, the solo solvers against the scene's when the
 * swimmers do not interact magnetically, the block structure, the guard
 * that puts a good cache back, and the checkpoint layout of the cache. */
#include "ms_test.h"

#include "elastica.h"
#include "jacobian.h"
#include "stepper_internal.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

#define EPS 2.220446049250313e-16

typedef struct fixture {
  ms_swimmer *sw[2];
  ms_field *field;
  ms__stepper_scene sc;
  double *pos, *axes;
  size_t np, nd;
} fixture;

/* Two default swimmers 20 radii apart, each particle moved by up to 0.1
 * radii and turned by up to 0.05 rad (the links then carry shear, bending
 * and twist). */
static void fixture_make(fixture *f, int nswim) {
  memset(f, 0, sizeof *f);
  ms_swimmer_params sp;
  ms_swimmer_params_default(&sp);
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int k = 0; k < nswim; k++) {
    const double c[3] = {0, 0, 20.0 * k};
    assert_status(ms_swimmer_create(&sp, &f->sw[k]), MS_OK);
    assert_status(ms_swimmer_place(f->sw[k], c, id), MS_OK);
  }
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_field_create(&fp, &f->field), MS_OK);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  f->sc.nswim = (size_t)nswim;
  f->sc.field = f->field;
  char msg[MS_MSG_LEN];
  assert_status(ms__scene_build(&f->sc, &p, f->sw, msg), MS_OK);
  f->np = f->sc.np;
  f->nd = f->sc.ndof;
  f->pos = malloc(3 * f->np * sizeof(double));
  f->axes = malloc(9 * f->np * sizeof(double));
  ms__scene_gather(&f->sc, f->pos, f->axes);
  ms_rng g = {2024};
  for (size_t i = 0; i < f->np; i++) {
    double phi[3], a[9];
    for (int k = 0; k < 3; k++) {
      f->pos[3 * i + k] += ms_rng_range(&g, -0.1, 0.1);
      phi[k] = ms_rng_range(&g, -0.05, 0.05);
    }
    ms__rotate_frame(phi, f->axes + 9 * i, a);
    memcpy(f->axes + 9 * i, a, sizeof a);
  }
}

static void fixture_free(fixture *f) {
  ms__scene_release(&f->sc);
  for (size_t k = 0; k < f->sc.nswim; k++) ms_swimmer_destroy(f->sw[k]);
  ms_field_destroy(f->field);
  free(f->pos);
  free(f->axes);
}

static double max_abs(const double *v, size_t n) {
  double m = 0;
  for (size_t k = 0; k < n; k++) m = fmax(m, fabs(v[k]));
  return m;
}

/* The scene's link forces and torques (6np, generalised order) at the state
 * displaced by h along unknown col (a translation, or a rotation of one
 * particle's frame). */
static void link_forces_at(const fixture *f, size_t col, double h, double *out) {
  const size_t np = f->np;
  double *pos = malloc(3 * np * sizeof(double)), *axes = malloc(9 * np * sizeof(double));
  double *F = calloc(3 * np, sizeof(double)), *T = calloc(3 * np, sizeof(double));
  memcpy(pos, f->pos, 3 * np * sizeof(double));
  memcpy(axes, f->axes, 9 * np * sizeof(double));
  size_t i = col / 6;
  int k = (int)(col % 6);
  if (k < 3) {
    pos[3 * i + k] += h;
  } else {
    double phi[3] = {0, 0, 0};
    phi[k - 3] = h;
    ms__rotate_frame(phi, f->axes + 9 * i, axes + 9 * i);
  }
  ms__elastica_forces(f->sc.sc.nlinks, f->sc.sc.links, f->sc.penalty, pos, axes, f->sc.sc.radius,
                      F, T, NULL);
  for (size_t q = 0; q < np; q++)
    for (int c = 0; c < 3; c++) {
      out[6 * q + c] = F[3 * q + c];
      out[6 * q + 3 + c] = T[3 * q + c];
    }
  free(pos);
  free(axes);
  free(F);
  free(T);
}

static void fd_column(const fixture *f, size_t col, double h, double *d) {
  const size_t nd = f->nd;
  double *a = malloc(nd * sizeof(double)), *b = malloc(nd * sizeof(double));
  link_forces_at(f, col, h, a);
  link_forces_at(f, col, -h, b);
  for (size_t r = 0; r < nd; r++) d[r] = (a[r] - b[r]) / (2 * h);
  free(a);
  free(b);
}

/* The assembled link Jacobian equals central differences of the whole
 * scene's link forces: every block in its place, the two links of a shared
 * bead summed, nothing between the swimmers. Tolerance as in
 * test_elastica's chain check: the truncation measured as |D(2h) - D(h)| / 3
 * (doubled), plus rounding 4 eps X k_max (1 + X) / h, X the sum of the
 * coordinate sizes of one swimmer (forces couple within one only) and k_max
 * the stiffest link modulus. */
static void test_links_against_differences(void **state) {
  (void)state;
  fixture f;
  fixture_make(&f, 2);
  ms__jacobian *j = NULL;
  assert_status(ms__jacobian_create(&f.sc.sc, f.sc.penalty, NULL, NULL, &j), MS_OK);
  ms__jacobian_links(j, f.pos, f.axes);
  const size_t nd = f.nd;
  double *K = malloc(nd * nd * sizeof(double)), *d1 = malloc(nd * sizeof(double));
  double *d2 = malloc(nd * sizeof(double));
  ms__jacobian_dense(j, K);
  double jmax = max_abs(K, nd * nd), X = 0, kmax = 0;
  size_t half = f.np / 2;
  for (size_t p = 0; p < half; p++) X += ms__norm3(f.pos + 3 * p) + f.sc.sc.radius[p];
  for (size_t l = 0; l < f.sc.sc.nlinks; l++) {
    const ms__link *L = &f.sc.sc.links[l];
    kmax = fmax(kmax, fmax(f.sc.penalty[l], 12 * L->kappa / pow(L->length, 3)));
  }
  const double h = 1e-5, round = 4 * EPS * X * kmax * (1 + X) / h;
  for (size_t col = 0; col < nd; col++) {
    fd_column(&f, col, h, d1);
    fd_column(&f, col, 2 * h, d2);
    for (size_t r = 0; r < nd; r++) {
      double trunc = fabs(d2[r] - d1[r]) / 3;
      assert_true(trunc <= 1e-8 * jmax);
      assert_close(K[col * nd + r], d1[r], 0, 2 * trunc + round);
      /* between the swimmers: exactly zero, in both */
      if ((r < 6 * half) != (col < 6 * half)) assert_true(K[col * nd + r] == 0.0 && d1[r] == 0.0);
    }
  }
  free(K);
  free(d1);
  free(d2);
  ms__jacobian_destroy(j);
  fixture_free(&f);
}

/* K_mag = dF/dY = -Hessian of the dipole energy: symmetric in the position
 * unknowns, zero in the rotations and for the sphere (chi = 0). Its entries
 * come from differences with step e = 1e-6 a, whose rounding is
 * eps |F| / e ~ 2e-10 |F| / a, about 1e-9 of the largest entry |F| / a:
 * symmetry to 1e-7 of it leaves a factor 100. A difference with step
 * 1e-4 a has truncation (1e-4)^2 f''' / 6 ~ 1e-9 relative: the two agree to
 * 1e-6 of the largest entry. */
static void test_magnetic_symmetric(void **state) {
  (void)state;
  fixture f;
  fixture_make(&f, 1);
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  ms__mag *m = NULL;
  const ms__scene *sc = &f.sc.sc;
  assert_status(ms__mag_create(f.np, sc->radius, sc->chi, sc->group, &mp, &m), MS_OK);
  ms__jacobian *j = NULL;
  assert_status(ms__jacobian_create(sc, f.sc.penalty, m, NULL, &j), MS_OK);
  assert_false(ms__jacobian_has_magnetic(j));
  const double H[3] = {2.385, 0.7, -0.3}, mu0 = 1.3;
  char msg[MS_MSG_LEN];
  assert_status(ms__jacobian_magnetic(j, f.pos, H, mu0, msg), MS_OK);
  assert_true(ms__jacobian_has_magnetic(j));
  assert_true(ms__jacobian_age(j) == 0);
  const size_t nd = f.nd;
  const double *Km = ms__jacobian_magnetic_block(j, 0);
  double big = max_abs(Km, nd * nd);
  assert_true(big > 0);
  for (size_t c = 0; c < nd; c++)
    for (size_t r = 0; r < nd; r++) {
      double v = Km[c * nd + r];
      int rot = c % 6 >= 3 || r % 6 >= 3, sphere = c / 6 == f.np - 1 || r / 6 == f.np - 1;
      if (rot || sphere) {
        assert_true(v == 0.0);
        continue;
      }
      assert_close(v, Km[r * nd + c], 0, 1e-7 * big);
    }
  /* a coarser difference of the same forces */
  double *F1 = malloc(3 * f.np * sizeof(double)), *F2 = malloc(3 * f.np * sizeof(double));
  double *x = malloc(3 * f.np * sizeof(double));
  const double e = 1e-4;
  for (size_t c = 0; c < 3 * f.np; c += 7) { /* every 7th position unknown */
    memcpy(x, f.pos, 3 * f.np * sizeof(double));
    x[c] += e;
    assert_status(ms__mag_forces(m, x, H, mu0, F1), MS_OK);
    x[c] -= 2 * e;
    assert_status(ms__mag_forces(m, x, H, mu0, F2), MS_OK);
    size_t col = 6 * (c / 3) + c % 3;
    for (size_t q = 0; q < 3 * f.np; q++)
      assert_close(Km[col * nd + 6 * (q / 3) + q % 3], (F1[q] - F2[q]) / (2 * e), 0, 1e-6 * big);
  }
  free(F1);
  free(F2);
  free(x);
  ms__jacobian_destroy(j);
  ms__mag_destroy(m);
  fixture_free(&f);
}

/* Without magnetic coupling between the swimmers, each swimmer's dipoles
 * solved alone (the stepper's solo solvers) and the scene's solver give the
 * same K_mag: the same differences of the same forces, the scene's solve
 * being block diagonal. The two solves may round differently (a few ulps of
 * |F|); divided by the step 2e-6 a that is ~1e-9 |F| / a, about 1e-9 of the
 * largest entry: 1e-8 of it. */
static void test_solo_matches_scene(void **state) {
  (void)state;
  fixture f;
  fixture_make(&f, 2);
  const ms__scene *sc = &f.sc.sc;
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  mp.cross_coupling = 0;
  ms__mag *scene = NULL, *solo[2] = {NULL, NULL};
  assert_status(ms__mag_create(f.np, sc->radius, sc->chi, sc->group, &mp, &scene), MS_OK);
  for (size_t k = 0; k < 2; k++) {
    size_t i0 = sc->first[k], n = sc->first[k + 1] - i0;
    assert_status(ms__mag_create(n, sc->radius + i0, sc->chi + i0, sc->group + i0, &mp, &solo[k]),
                  MS_OK);
  }
  ms__jacobian *a = NULL, *b = NULL;
  assert_status(ms__jacobian_create(sc, f.sc.penalty, scene, NULL, &a), MS_OK);
  assert_status(ms__jacobian_create(sc, f.sc.penalty, scene, solo, &b), MS_OK);
  const double H[3] = {0.3, 1.7, 0.2};
  char msg[MS_MSG_LEN];
  assert_status(ms__jacobian_magnetic(a, f.pos, H, 1.0, msg), MS_OK);
  assert_status(ms__jacobian_magnetic(b, f.pos, H, 1.0, msg), MS_OK);
  for (size_t g = 0; g < 2; g++) {
    size_t m = 6 * (sc->first[g + 1] - sc->first[g]);
    const double *Ka = ms__jacobian_magnetic_block(a, g), *Kb = ms__jacobian_magnetic_block(b, g);
    double big = max_abs(Ka, m * m);
    for (size_t k = 0; k < m * m; k++) assert_close(Kb[k], Ka[k], 0, 1e-8 * big);
  }
  ms__jacobian_destroy(a);
  ms__jacobian_destroy(b);
  ms__mag_destroy(scene);
  ms__mag_destroy(solo[0]);
  ms__mag_destroy(solo[1]);
  fixture_free(&f);
}

typedef struct collect {
  unsigned char *buf;
  size_t off, zeros;
} collect;

static void collect_piece(void *ctx, void *ptr, size_t bytes) {
  collect *c = ctx;
  if (ptr)
    memcpy(c->buf + c->off, ptr, bytes);
  else {
    memset(c->buf + c->off, 0, bytes);
    c->zeros += bytes;
  }
  c->off += bytes;
}

/* K = links + K_mag; a guarded refresh that fails puts the last good K_mag
 * back bit for bit, one that succeeds keeps the new; the cache is handed to
 * a checkpoint as the flag, the age and the dense matrix. */
static void test_total_guard_and_cache(void **state) {
  (void)state;
  fixture f;
  fixture_make(&f, 2);
  const ms__scene *sc = &f.sc.sc;
  const size_t nd = f.nd;
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  ms__mag *m = NULL;
  assert_status(ms__mag_create(f.np, sc->radius, sc->chi, sc->group, &mp, &m), MS_OK);
  ms__jacobian *j = NULL, *l = NULL;
  assert_status(ms__jacobian_create(sc, f.sc.penalty, m, NULL, &j), MS_OK);
  assert_status(ms__jacobian_create(sc, f.sc.penalty, m, NULL, &l), MS_OK);
  const double H[3] = {1, 2, 0.5};
  char msg[MS_MSG_LEN];
  assert_status(ms__jacobian_magnetic(j, f.pos, H, 1.0, msg), MS_OK);
  ms__jacobian_links(j, f.pos, f.axes);
  ms__jacobian_links(l, f.pos, f.axes);
  ms__jacobian_add_magnetic(j);
  for (size_t g = 0; g < 2; g++) {
    size_t mm = 6 * (sc->first[g + 1] - sc->first[g]);
    const double *K = ms__jacobian_block(j, g), *L = ms__jacobian_block(l, g);
    const double *Km = ms__jacobian_magnetic_block(j, g);
    for (size_t k = 0; k < mm * mm; k++) assert_true(K[k] == L[k] + Km[k]);
  }
  size_t blocks = 0;
  for (size_t g = 0; g < 2; g++) {
    size_t mm = 6 * (sc->first[g + 1] - sc->first[g]);
    blocks += mm * mm;
  }
  double *good = malloc(blocks * sizeof(double));
  memcpy(good, ms__jacobian_magnetic_block(j, 0), blocks * sizeof(double));
  /* a refresh at another state, inside a guard that fails */
  double *moved = malloc(3 * f.np * sizeof(double));
  for (size_t k = 0; k < 3 * f.np; k++) moved[k] = f.pos[k] + 0.01 * (double)(k % 5);
  ms__jacobian_age_step(j);
  ms__jacobian_guard(j);
  assert_status(ms__jacobian_magnetic(j, moved, H, 1.0, msg), MS_OK);
  assert_true(memcmp(ms__jacobian_magnetic_block(j, 0), good, blocks * sizeof(double)) != 0);
  ms__jacobian_unguard(j, 1);
  assert_memory_equal(ms__jacobian_magnetic_block(j, 0), good, blocks * sizeof(double));
  /* one that succeeds keeps the new */
  ms__jacobian_guard(j);
  assert_status(ms__jacobian_magnetic(j, moved, H, 1.0, msg), MS_OK);
  ms__jacobian_unguard(j, 0);
  assert_true(memcmp(ms__jacobian_magnetic_block(j, 0), good, blocks * sizeof(double)) != 0);
  /* the cache layout: int flag, 64-bit age, then K_mag dense, zeros between */
  size_t bytes = sizeof(int) + sizeof(uint64_t) + nd * nd * sizeof(double);
  collect c = {malloc(bytes), 0, 0};
  ms__jacobian_visit_flags(j, collect_piece, &c);
  ms__jacobian_visit_matrix(j, collect_piece, &c);
  assert_int_equal(c.off, bytes);
  assert_int_equal(c.zeros, (nd * nd - blocks) * sizeof(double));
  double *Kd = malloc(nd * nd * sizeof(double));
  memcpy(Kd, c.buf + sizeof(int) + sizeof(uint64_t), nd * nd * sizeof(double));
  size_t g0 = 6 * sc->first[1], m1 = nd - g0;
  const double *K1 = ms__jacobian_magnetic_block(j, 1);
  for (size_t col = 0; col < m1; col++)
    assert_memory_equal(Kd + (g0 + col) * nd + g0, K1 + col * m1, m1 * sizeof(double));
  assert_true(ms__jacobian_cache_valid(j));
  free(Kd);
  free(c.buf);
  free(good);
  free(moved);
  ms__jacobian_destroy(j);
  ms__jacobian_destroy(l);
  ms__mag_destroy(m);
  fixture_free(&f);
}

/* Touching beads make the dipole solve refuse: the Jacobian says so, names
 * the swimmer, and marks its cache absent. */
static void test_magnetic_failure(void **state) {
  (void)state;
  fixture f;
  fixture_make(&f, 1);
  const ms__scene *sc = &f.sc.sc;
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  ms__mag *m = NULL;
  assert_status(ms__mag_create(f.np, sc->radius, sc->chi, sc->group, &mp, &m), MS_OK);
  ms__jacobian *j = NULL;
  assert_status(ms__jacobian_create(sc, f.sc.penalty, m, NULL, &j), MS_OK);
  memcpy(f.pos + 3, f.pos, 3 * sizeof(double)); /* beads 0 and 1 at one place */
  const double H[3] = {1, 0, 0};
  char msg[MS_MSG_LEN] = "";
  assert_status(ms__jacobian_magnetic(j, f.pos, H, 1.0, msg), MS_ERR_OVERLAP);
  assert_non_null(strstr(msg, "swimmer 0"));
  assert_false(ms__jacobian_has_magnetic(j));
  ms__jacobian_destroy(j);
  ms__mag_destroy(m);
  fixture_free(&f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_links_against_differences),
      cmocka_unit_test(test_magnetic_symmetric),
      cmocka_unit_test(test_solo_matches_scene),
      cmocka_unit_test(test_total_guard_and_cache),
      cmocka_unit_test(test_magnetic_failure),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
