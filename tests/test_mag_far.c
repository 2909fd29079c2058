/* The magnetic far field between groups (lib/mag_far.c) against the
 * dipole sums of the global solve (lib/magnetics.c) and its own exact
 * pair sums. */
#include "group_scenes.h"
#include "mag_far.h"
#include "magnetics.h"
#include "ms_test.h"

#include <string.h>

/* Builds the tree and evaluates. */
static void far_field_rule(const scene *s, const int *group, size_t ng, int order, double theta,
                           int cheaper, const double *mom, double *H, double *G, size_t *nmul) {
  ms__mag_far *m;
  ms__gtree *t;
  char msg[MS_MSG_LEN];
  assert_status(ms__mag_far_create(s->n, ng, order, theta, &m, msg), MS_OK);
  ms__mag_far_set_cheaper(m, cheaper);
  assert_status(ms__gtree_create(s->n, ng, &t), MS_OK);
  assert_status(ms__gtree_build(t, s->pos, s->rad, group, ng), MS_OK);
  assert_status(ms__mag_far_eval(m, t, s->pos, group, mom, H, G, msg), MS_OK);
  if (nmul) ms__mag_far_last_counts(m, nmul, NULL);
  ms__gtree_destroy(t);
  ms__mag_far_destroy(m);
}

/* The pure multipole sums (moments wherever they are accepted). */
static void far_field(const scene *s, const int *group, size_t ng, int order, double theta,
                      const double *mom, double *H, double *G, size_t *nmul) {
  far_field_rule(s, group, ng, order, theta, 0, mom, H, G, nmul);
}

/* Every particle its own group, theta = 0: the field at each bead is the
 * induced part of the global solve's total field, H_tot - H0 = sum T m
 * (eq. 4), the same pairs summed in another order (round-off: 1e-13 of the
 * largest induced field). */
static void test_matches_global_solve(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 2, 30.0, 4.0, 3);
  double *chi = malloc(s.n * sizeof(double));
  int *own = malloc(s.n * sizeof(int));
  for (size_t i = 0; i < s.n; i++) {
    chi[i] = s.rad[i] == 1.0 ? 1.0 : 0.0;
    own[i] = (int)i;
  }
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  mp.solver = MS__MAG_DENSE; /* H_tot = m / alpha holds to the solve's residual: exact here */
  ms__mag *mag;
  assert_status(ms__mag_create(s.n, s.rad, chi, s.group, &mp, &mag), MS_OK);
  const double H0[3] = {0.3, 1.0, -0.2};
  double *F = malloc(3 * s.n * sizeof(double));
  assert_status(ms__mag_forces(mag, s.pos, H0, 1.0, F), MS_OK);
  const double *m = ms__mag_moments(mag), *Ht = ms__mag_total_field(mag);
  double *H = malloc(3 * s.n * sizeof(double)), *G = malloc(9 * s.n * sizeof(double));
  far_field(&s, own, s.n, 4, 0.0, m, H, G, NULL);
  double scale = 0, err = 0;
  for (size_t i = 0; i < s.n; i++) {
    if (chi[i] == 0) continue;
    for (int k = 0; k < 3; k++) {
      double want = Ht[3 * i + k] - H0[k];
      scale = fmax(scale, fabs(want));
      err = fmax(err, fabs(H[3 * i + k] - want));
    }
  }
  test_note("induced field: largest %.3g, error %.3g\n", scale, err);
  assert_true(err < 1e-13 * scale);
  /* the force of eq. 5 on a bead is mu0 (m . grad) H over the others' fields */
  double ferr = 0, fscale = 0;
  for (size_t i = 0; i < s.n; i++) {
    if (chi[i] == 0) continue;
    for (int b = 0; b < 3; b++) {
      double f = 0;
      for (int a = 0; a < 3; a++) f += m[3 * i + a] * G[9 * i + 3 * a + b];
      fscale = fmax(fscale, fabs(F[3 * i + b]));
      ferr = fmax(ferr, fabs(f - F[3 * i + b]));
    }
  }
  test_note("force: largest %.3g, error %.3g\n", fscale, ferr);
  assert_true(ferr < 1e-12 * fscale);
  free(H);
  free(G);
  free(F);
  free(chi);
  free(own);
  ms__mag_destroy(mag);
  scene_free(&s);
}

/* The gradient is that of the field: central differences of H under a
 * move of the target (truncation h^2 H''' / 6 ~ 1e-7 relative at h = 1e-3 of
 * the 3-radius distance to the nearest source; round-off 1e-16 / 1e-3). */
static void test_gradient(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 2, 40.0, 4.0, 5);
  double *mom = malloc(3 * s.n * sizeof(double));
  for (size_t k = 0; k < 3 * s.n; k++) mom[k] = s.rad[k / 3] == 1.0 ? s.F[k] : 0.0;
  double *H = malloc(3 * s.n * sizeof(double)), *G = malloc(9 * s.n * sizeof(double));
  double *Hp = malloc(3 * s.n * sizeof(double)), *Hm = malloc(3 * s.n * sizeof(double));
  const size_t targets[3] = {3, 20, 47};
  const double h = 1e-3;
  for (int q = 0; q < 3; q++) {
    size_t i = targets[q];
    far_field(&s, s.group, s.ng, 6, 0.4, mom, H, G, NULL);
    double Gi[9], scale = 0;
    memcpy(Gi, G + 9 * i, sizeof Gi);
    for (int e = 0; e < 9; e++) scale = fmax(scale, fabs(Gi[e]));
    for (int a = 0; a < 3; a++) {
      double keep = s.pos[3 * i + a];
      s.pos[3 * i + a] = keep + h;
      far_field(&s, s.group, s.ng, 6, 0.4, mom, Hp, G, NULL);
      s.pos[3 * i + a] = keep - h;
      far_field(&s, s.group, s.ng, 6, 0.4, mom, Hm, G, NULL);
      s.pos[3 * i + a] = keep;
      for (int b = 0; b < 3; b++) {
        double fd = (Hp[3 * i + b] - Hm[3 * i + b]) / (2 * h);
        assert_close(Gi[3 * a + b], fd, 0, 1e-6 * scale);
      }
    }
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) assert_close(Gi[3 * a + b], Gi[3 * b + a], 0, 1e-14 * scale);
  }
  free(mom);
  free(H);
  free(G);
  free(Hp);
  free(Hm);
  scene_free(&s);
}

/* 27 swimmers 66a apart: the field and gradient of the multipoles agree
 * with the exact sums to within the first dropped term's bound, relative
 * to the largest value, and improve with the order. The dropped term of
 * the potential is (rho / D)^(p+1) of it; a k-th derivative of it carries
 * C(p+1+k, k) of the potential's own k-th derivative, k = 1 for H
 * (p + 2) and k = 2 for its gradient ((p + 2)(p + 3) / 2). There is no
 * width condition as for the flow (point dipoles), so nodes at the
 * acceptance limit rho = theta D do occur. */
static void test_convergence(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, 66.0, 8.0, 19);
  double *mom = malloc(3 * s.n * sizeof(double));
  for (size_t k = 0; k < 3 * s.n; k++) mom[k] = s.rad[k / 3] == 1.0 ? s.F[k] : 0.0;
  double *H0 = malloc(3 * s.n * sizeof(double)), *G0 = malloc(9 * s.n * sizeof(double));
  double *H = malloc(3 * s.n * sizeof(double)), *G = malloc(9 * s.n * sizeof(double));
  far_field(&s, s.group, s.ng, 0, 0.0, mom, H0, G0, NULL);
  double hs = 0, gs = 0;
  for (size_t k = 0; k < 3 * s.n; k++) hs = fmax(hs, fabs(H0[k]));
  for (size_t k = 0; k < 9 * s.n; k++) gs = fmax(gs, fabs(G0[k]));
  const double theta = 0.5;
  double prev = INFINITY;
  for (int order = 1; order <= 7; order += 2) {
    size_t nmul;
    far_field(&s, s.group, s.ng, order, theta, mom, H, G, &nmul);
    double e = 0, eg = 0;
    for (size_t k = 0; k < 3 * s.n; k++) e = fmax(e, fabs(H[k] - H0[k]) / hs);
    for (size_t k = 0; k < 9 * s.n; k++) eg = fmax(eg, fabs(G[k] - G0[k]) / gs);
    test_note("order %d: error %.3g in H, %.3g in G (%zu multipoles)\n", order, e, eg, nmul);
    assert_true(nmul > 0);
    assert_true(e < (order + 2) * pow(theta, order + 1));
    assert_true(eg < (order + 2) * (order + 3) / 2.0 * pow(theta, order + 1));
    assert_true(e < prev);
    prev = e;
  }
  /* The cheaper rule, same scene and exact sums: a node of fewer particles
   * than a multipole costs in dipole pairs (about 120 at order 8, 25 at
   * order 3) is summed pair by pair. In 27 swimmers 66a apart no node of
   * more than 8 swimmers (128 particles) is ever accepted, so at order 8
   * every sum is exact (the pair sums to round-off, 1e-13 of the largest
   * value, no multipole); at order 3 the nodes of two or more swimmers keep
   * their moments: fewer multipoles than the pure sums and the same bound
   * as theirs (above). */
  const int orders[2] = {8, 3};
  for (int o = 0; o < 2; o++) {
    const int order = orders[o];
    size_t nmul, pure;
    far_field(&s, s.group, s.ng, order, theta, mom, H, G, &pure);
    far_field_rule(&s, s.group, s.ng, order, theta, 1, mom, H, G, &nmul);
    double e = 0, eg = 0;
    for (size_t k = 0; k < 3 * s.n; k++) e = fmax(e, fabs(H[k] - H0[k]) / hs);
    for (size_t k = 0; k < 9 * s.n; k++) eg = fmax(eg, fabs(G[k] - G0[k]) / gs);
    test_note("cheaper, order %d: error %.3g in H, %.3g in G (%zu multipoles, pure %zu)\n", order,
              e, eg, nmul, pure);
    if (order == 8) {
      assert_int_equal(nmul, 0);
      assert_true(e < 1e-13 && eg < 1e-13);
    } else {
      assert_true(nmul > 0 && nmul < pure);
      assert_true(e < (order + 2) * pow(theta, order + 1));
      assert_true(eg < (order + 2) * (order + 3) / 2.0 * pow(theta, order + 1));
    }
  }
  free(mom);
  free(H0);
  free(G0);
  free(H);
  free(G);
  scene_free(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_matches_global_solve),
      cmocka_unit_test(test_gradient),
      cmocka_unit_test(test_convergence),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
