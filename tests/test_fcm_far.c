/* The far field between groups of particles (lib/harmonic.c,
 * lib/group_tree.c, lib/fcm_far.c) against the exact FCM pair sums. */
#include "fcm_far.h"
#include "fcm_kernels.h"
#include "group_tree.h"
#include "harmonic.h"
#include "group_scenes.h"
#include "ms_test.h"

#include <stdlib.h>
#include <string.h>

/* ---- harmonic.c --------------------------------------------------------- */

/* t_alpha = d^alpha (1/r) / alpha! against closed forms to order 2 and a
 * fourth-order difference of order-3 values for order 4 (truncation
 * ~ h^4 t_6 / t_4 ~ 1e-10 at h = 1e-3 |R|, round-off ~ 1e-16 / h ~ 1e-13). */
static void test_derivatives(void **state) {
  (void)state;
  const double R[3] = {0.7, -1.3, 0.4};
  double t[ms__harm_count(7)];
  ms__harm_derivatives(R, 7, t);
  const double r = ms__norm3(R), r3 = r * r * r, r5 = r3 * r * r;
  assert_close(t[0], 1 / r, 1e-15, 0);
  for (int a = 0; a < 3; a++) {
    int e[3] = {0, 0, 0};
    e[a] = 1;
    assert_close(t[ms__harm_index(e[0], e[1], e[2])], -R[a] / r3, 1e-14, 0);
    for (int b = a; b < 3; b++) {
      int g[3] = {0, 0, 0};
      g[a]++;
      g[b]++;
      double want = (3 * R[a] * R[b] / r5 - (a == b ? 1 / r3 : 0)) / (a == b ? 2.0 : 1.0);
      assert_close(t[ms__harm_index(g[0], g[1], g[2])], want, 1e-13, 0);
    }
  }
  /* d/dx of order-3 t's: d_x t_(a,b,c) = (a+1) t_(a+1,b,c) */
  const double h = 1e-3 * r;
  for (int a = 0; a <= 3; a++)
    for (int b = 0; a + b <= 3; b++) {
      int c = 3 - a - b;
      double v[4];
      const double off[4] = {-2, -1, 1, 2};
      for (int k = 0; k < 4; k++) {
        double Rk[3] = {R[0] + off[k] * h, R[1], R[2]}, tk[ms__harm_count(3)];
        ms__harm_derivatives(Rk, 3, tk);
        v[k] = tk[ms__harm_index(a, b, c)];
      }
      double d = (v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * h);
      double want = d / (a + 1);
      assert_close(t[ms__harm_index(a + 1, b, c)], want, 1e-8, 1e-10 * fabs(t[0]) / (r * r * r * r));
    }
  /* harmonic: the trace of every order-(n+2) tensor vanishes */
  for (int a = 0; a <= 5; a++)
    for (int b = 0; a + b <= 5; b++) {
      int c = 5 - a - b;
      double lap = (a + 2) * (a + 1) * t[ms__harm_index(a + 2, b, c)] +
                   (b + 2) * (b + 1) * t[ms__harm_index(a, b + 2, c)] +
                   (c + 2) * (c + 1) * t[ms__harm_index(a, b, c + 2)];
      assert_close(lap, 0.0, 0, 1e-12 * fabs(t[ms__harm_index(a + 2, b, c)]) * 6 + 1e-14);
    }
}

/* Direct potential of charges, dipoles and quadrupoles at x, and its
 * gradient. */
static void direct_potential(int ns, const double *y, const double *q, const double *p,
                             const double *Q, const double x[3], double *phi, double g[3]) {
  *phi = 0;
  g[0] = g[1] = g[2] = 0;
  for (int s = 0; s < ns; s++) {
    double R[3] = {x[0] - y[3 * s], x[1] - y[3 * s + 1], x[2] - y[3 * s + 2]};
    double t[ms__harm_count(3)];
    ms__harm_derivatives(R, 3, t);
    /* grad_y = -grad_x: phi = q t0 - p.grad t0 + Q : grad grad t0 */
    double v = q[s] * t[0];
    double gv[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++) {
      int e[3] = {0, 0, 0};
      e[a] = 1;
      v -= p[3 * s + a] * t[ms__harm_index(e[0], e[1], e[2])];
      for (int b = 0; b < 3; b++) {
        int f2[3] = {e[0], e[1], e[2]};
        f2[b]++;
        double d2 = t[ms__harm_index(f2[0], f2[1], f2[2])] * (a == b ? 2.0 : 1.0);
        v += Q[9 * s + 3 * a + b] * d2;
      }
    }
    /* gradient: one more derivative of each term */
    for (int k = 0; k < 3; k++) {
      int ek[3] = {0, 0, 0};
      ek[k] = 1;
      gv[k] += q[s] * t[ms__harm_index(ek[0], ek[1], ek[2])];
      for (int a = 0; a < 3; a++) {
        int e[3] = {ek[0], ek[1], ek[2]};
        e[a]++;
        double fa = 1;
        for (int d = 0; d < 3; d++) fa *= (e[d] == 2 ? 2.0 : 1.0);
        gv[k] -= p[3 * s + a] * fa * t[ms__harm_index(e[0], e[1], e[2])];
        for (int b = 0; b < 3; b++) {
          int f3[3] = {e[0], e[1], e[2]};
          f3[b]++;
          double fb = 1;
          for (int d = 0; d < 3; d++) fb *= (f3[d] == 2 ? 2.0 : f3[d] == 3 ? 6.0 : 1.0);
          gv[k] += Q[9 * s + 3 * a + b] * fb * t[ms__harm_index(f3[0], f3[1], f3[2])];
        }
      }
    }
    *phi += v;
    for (int k = 0; k < 3; k++) g[k] += gv[k];
  }
}

/* Sources within rho = 1 of the origin seen from distance D: the truncated
 * expansion errs by about (rho / D)^(p+1) of the potential; the measured
 * slope of log error against log D is p + 1 + 1 (the potential itself
 * falls as 1/D) within 0.3 (the constant of the next term differs). */
static void test_multipole_convergence(void **state) {
  (void)state;
  ms_rng rng = {12345};
  enum { NS = 12 };
  double y[3 * NS], q[NS], p[3 * NS], Q[9 * NS];
  for (int s = 0; s < NS; s++) {
    double d[3];
    do {
      for (int k = 0; k < 3; k++) d[k] = ms_rng_range(&rng, -1, 1);
    } while (ms__dot3(d, d) > 1);
    memcpy(y + 3 * s, d, sizeof d);
    q[s] = ms_rng_range(&rng, -1, 1);
    for (int k = 0; k < 3; k++) p[3 * s + k] = ms_rng_range(&rng, -1, 1);
    for (int a = 0; a < 3; a++)
      for (int b = a; b < 3; b++) Q[9 * s + 3 * a + b] = Q[9 * s + 3 * b + a] = ms_rng_range(&rng, -1, 1);
  }
  const double dir[3] = {0.48, -0.6, 0.64};
  for (int order = 2; order <= 8; order += 3) {
    ms__harm_plan *pl = malloc(sizeof *pl);
    ms__harm_plan_init(pl, order, 1);
    double *M = calloc(pl->nm, sizeof(double));
    const double c[3] = {0, 0, 0};
    for (int s = 0; s < NS; s++) {
      double d[3] = {y[3 * s] - c[0], y[3 * s + 1] - c[1], y[3 * s + 2] - c[2]};
      ms__harm_add_charge(order, d, q[s], M);
      ms__harm_add_dipole(order, d, p + 3 * s, M);
      ms__harm_add_quadrupole(order, d, Q + 9 * s, M);
    }
    double err[2];
    const double Ds[2] = {4.0, 8.0};
    for (int k = 0; k < 2; k++) {
      double x[3] = {Ds[k] * dir[0], Ds[k] * dir[1], Ds[k] * dir[2]}, phi, g[3];
      direct_potential(NS, y, q, p, Q, x, &phi, g);
      double t[ms__harm_count(MS__HARM_PMAX + 1)], L[4];
      ms__harm_evaluate(pl, 1, M, x, t, L);
      double e = fabs(L[0] - phi);
      for (int a = 0; a < 3; a++) e = fmax(e, Ds[k] * fabs(L[1 + a] - g[a]));
      err[k] = e;
    }
    double slope = log(err[0] / err[1]) / log(2.0);
    test_note("order %d: error %.3g at D = 4, %.3g at D = 8, slope %.2f\n", order, err[0], err[1],
              slope);
    assert_true(fabs(slope - (order + 2)) < 0.3 * (order + 2) / 4.0 + 0.3);
    free(M);
    free(pl);
  }
}

/* ---- scenes of groups ---------------------------------------------------- */

/* The exact sums over pairs in different groups, out 11 per particle. */
static void exact_sums(const scene *s, ms_fcm_level level, double *out) {
  unsigned mask = level == MS_FCM_FORCES    ? (MS__FCM_BLK(0, 0) | MS__FCM_BLK(1, 0))
                  : level == MS_FCM_TORQUES ? (MS__FCM_BLK(0, 0) | MS__FCM_BLK(0, 1) |
                                               MS__FCM_BLK(1, 0) | MS__FCM_BLK(1, 1))
                                            : MS__FCM_ALL;
  memset(out, 0, 11 * s->n * sizeof(double));
  for (size_t i = 0; i < s->n; i++) {
    ms__fcm_width wi = ms__fcm_widths(s->rad[i]);
    for (size_t j = 0; j < s->n; j++) {
      if (s->group[i] == s->group[j]) continue;
      ms__fcm_width wj = ms__fcm_widths(s->rad[j]);
      double x[3] = {s->pos[3 * i] - s->pos[3 * j], s->pos[3 * i + 1] - s->pos[3 * j + 1],
                     s->pos[3 * i + 2] - s->pos[3 * j + 2]};
      double B[121], src[11] = {0};
      ms__fcm_pair_block(x, &wi, &wj, mask, 1.0, B);
      for (int k = 0; k < 3; k++) src[k] = s->F[3 * j + k];
      if (level != MS_FCM_FORCES)
        for (int k = 0; k < 3; k++) src[3 + k] = s->T[3 * j + k];
      if (level == MS_FCM_FULL)
        for (int k = 0; k < 5; k++) src[6 + k] = s->S[5 * j + k];
      for (int r = 0; r < 11; r++)
        for (int c = 0; c < 11; c++) out[11 * i + r] += B[11 * r + c] * src[c];
    }
  }
}

/* Largest error of the far field, each row group relative to its largest
 * exact value over the scene. */
static double far_error_rule(const scene *s, ms_fcm_level level, int order, double theta,
                             int cheaper, const double *exact, ms__fcm_far_stats *stats) {
  ms__fcm_far *f;
  ms__gtree *t;
  char msg[MS_MSG_LEN];
  assert_status(ms__fcm_far_create(s->n, s->rad, s->ng, level, 1.0, order, theta, &f, msg), MS_OK);
  ms__fcm_far_set_cheaper(f, cheaper);
  assert_status(ms__gtree_create(s->n, s->ng, &t), MS_OK);
  assert_status(ms__gtree_build(t, s->pos, s->rad, s->group, s->ng), MS_OK);
  double *v = malloc(3 * s->n * sizeof(double)), *w = malloc(3 * s->n * sizeof(double));
  double *e = malloc(5 * s->n * sizeof(double)), *ex = malloc(11 * s->n * sizeof(double));
  assert_status(ms__fcm_far_eval(f, t, s->pos, s->group, s->F, s->T, s->S, v, w, e, msg), MS_OK);
  if (stats) *stats = ms__fcm_far_last_stats(f);
  if (exact)
    memcpy(ex, exact, 11 * s->n * sizeof(double));
  else
    exact_sums(s, level, ex);
  double scale[3] = {0, 0, 0}, err[3] = {0, 0, 0};
  for (size_t i = 0; i < s->n; i++)
    for (int r = 0; r < 11; r++) {
      int g = r < 3 ? 0 : r < 6 ? 1 : 2;
      double got = r < 3 ? v[3 * i + r] : r < 6 ? w[3 * i + r - 3] : e[5 * i + r - 6];
      scale[g] = fmax(scale[g], fabs(ex[11 * i + r]));
      err[g] = fmax(err[g], fabs(got - ex[11 * i + r]));
    }
  double worst = 0;
  for (int g = 0; g < (level == MS_FCM_FULL ? 3 : 2); g++) worst = fmax(worst, err[g] / scale[g]);
  free(v);
  free(w);
  free(e);
  free(ex);
  ms__gtree_destroy(t);
  ms__fcm_far_destroy(f);
  return worst;
}

/* The pure multipole sums (moments wherever they are accepted). */
static double far_error(const scene *s, ms_fcm_level level, int order, double theta,
                        ms__fcm_far_stats *stats) {
  return far_error_rule(s, level, order, theta, 0, NULL, stats);
}

/* theta = 0: every pair exact, so the unit is the pair sum itself: same
 * terms in another order (round-off, 1e-13 of the largest value). */
static void test_exact_when_closed(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 2, 40.0, 5.0, 7);
  for (int lv = 1; lv <= 3; lv++) {
    double e = far_error(&s, (ms_fcm_level)lv, 4, 0.0, NULL);
    test_note("level %d, theta 0: %.3g\n", lv, e);
    assert_true(e < 1e-13);
  }
  scene_free(&s);
}

/* 27 swimmers 1.5 swimmer lengths apart (66a; a swimmer is 45a from free
 * end to sphere): at every level the multipoles agree with the exact sums
 * within 1.5 theta^(order+1) of the largest value, and the error falls
 * with the order: a node is summed by its moments only where
 * rho < theta D, and the first dropped term is of relative size
 * (rho / D)^(order+1) times a constant of order one (measured 0.47 to
 * 0.6 for the velocities, 1.1 for the strain rate, one derivative more). */
static void test_order_convergence(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, 66.0, 8.0, 11);
  const double theta = 0.5;
  double *ex = malloc(11 * s.n * sizeof(double));
  for (int lv = 1; lv <= 3; lv++) {
    double prev = INFINITY;
    exact_sums(&s, (ms_fcm_level)lv, ex);
    for (int order = 1; order <= 7; order += 2) {
      ms__fcm_far_stats st;
      double e = far_error_rule(&s, (ms_fcm_level)lv, order, theta, 0, ex, &st);
      test_note("level %d theta %.2f order %d: error %.3g (%zu multipoles, %zu pairs)\n", lv, theta,
                order, e, st.multipoles, st.pairs);
      assert_true(st.multipoles > 0);
      assert_true(e < 1.5 * pow(theta, order + 1));
      assert_true(e < prev);
      prev = e;
    }
  }
  free(ex);
  scene_free(&s);
}

/* At a fixed order the error falls with the opening angle as
 * theta^(order+1): halving theta from 0.6 to 0.3 gains at least
 * 2^(order+1) / 4 (the nodes accepted change with theta, which moves the
 * constant by up to the factor 4 allowed). */
static void test_theta_convergence(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, 66.0, 8.0, 13);
  for (int order = 2; order <= 4; order += 2) {
    double e1 = far_error(&s, MS_FCM_TORQUES, order, 0.6, NULL);
    double e2 = far_error(&s, MS_FCM_TORQUES, order, 0.3, NULL);
    test_note("order %d: error %.3g at theta 0.6, %.3g at 0.3 (ratio %.1f, theta^(p+1) %.0f)\n",
              order, e1, e2, e1 / e2, pow(2.0, order + 1));
    assert_true(e1 / e2 > pow(2.0, order + 1) / 4);
  }
  scene_free(&s);
}

/* Two particles (radii 1 and 6) at separations either side of the switch
 * from the exact pair blocks to the point forms (8 combined widths, 5.5
 * radii of the small one here) and far beyond: the point forms agree with
 * the blocks to 1e-13 of the value, since the master function's erf and
 * Gaussian terms they drop are below 1e-15 of it there (a wrong sign or
 * envelope term would show at the percent level: s^2 / r^2 ~ 1/64). */
static void test_point_forms(void **state) {
  (void)state;
  const double sw = 8.0 * sqrt(1.0 / M_PI + 36.0 / M_PI); /* 8 combined widths */
  const double dist[4] = {0.99 * sw, 1.01 * sw, 2.0 * sw, 20.0 * sw};
  for (int lv = 1; lv <= 2; lv++)
    for (int k = 0; k < 4; k++) {
      scene s;
      scene_make(&s, 1, 1.0, 0.0, 3); /* one swimmer's arrays, rewritten below */
      s.n = 2;
      s.ng = 2;
      const double e[3] = {0.48, -0.6, 0.64};
      for (int c = 0; c < 3; c++) {
        s.pos[c] = 0.0;
        s.pos[3 + c] = dist[k] * e[c];
      }
      s.rad[0] = 1.0;
      s.rad[1] = 6.0;
      s.group[0] = 0;
      s.group[1] = 1;
      double err = far_error(&s, (ms_fcm_level)lv, 4, 0.0, NULL);
      test_note("level %d, r = %.3g combined widths: %.3g\n", lv, dist[k] / sw * 8.0, err);
      assert_true(err < 1e-13);
      scene_free(&s);
    }
}

/* With the cheaper rule on, a node is summed pair by pair whenever its
 * particles are fewer than a multipole evaluation costs in pairs (about
 * 180 at order 8, the torques level; at the full level the pairs are
 * 1500-flop blocks and a multipole of order 4 costs 2 of them). In 27 swimmers of 16 particles 66a apart the root's
 * children hold at most 8 swimmers (128 particles): at order 8 (torques)
 * and order 12 (forces) every node the walk reaches is summed exactly,
 * so the sums are the pair sums to round-off (1e-13) and no multipole is
 * evaluated. At order 4 (46 pairs) the nodes of three or more swimmers
 * still go by their moments at the torques level (at the forces level
 * none is reached): fewer multipoles than the pure sums, and an
 * error within the same bound 1.5 theta^(order+1) as they (the nodes that
 * keep their moments are a subset of theirs, summed the same way). */
static void test_cheaper_rule(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 3, 66.0, 8.0, 11);
  const double theta = 0.5;
  ms__fcm_far_stats st, pure;
  double *ex = malloc(11 * s.n * sizeof(double));
  for (int lv = 1; lv <= 3; lv++) {
    exact_sums(&s, (ms_fcm_level)lv, ex);
    if (lv < 3) { /* forces at order 12, torques at order 8: no node worth its moments */
      const int order = lv == 1 ? 12 : 8;
      double e8 = far_error_rule(&s, (ms_fcm_level)lv, order, theta, 1, ex, &st);
      test_note("cheaper, level %d, order %d: error %.3g, %zu multipoles\n", lv, order, e8,
                st.multipoles);
      assert_true(e8 < 1e-13);
      assert_int_equal(st.multipoles, 0);
    }
    double e = far_error_rule(&s, (ms_fcm_level)lv, 4, theta, 1, ex, &st);
    double ep = far_error_rule(&s, (ms_fcm_level)lv, 4, theta, 0, ex, &pure);
    test_note("level %d order 4: cheaper %.3g (%zu multipoles, %zu pairs), pure %.3g (%zu, %zu)\n",
              lv, e, st.multipoles, st.pairs, ep, pure.multipoles, pure.pairs);
    if (lv < 3) {
      assert_true(st.multipoles < pure.multipoles);
      assert_true(st.pairs > pure.pairs);
    } else { /* a multipole costs 2 blocks: every node keeps its moments */
      assert_int_equal(st.multipoles, pure.multipoles);
    }
    assert_true(e < 1.5 * pow(theta, 5));
  }
  free(ex);
  scene_free(&s);
}

/* The tree: every group in one leaf, the node balls hold their particles,
 * and the children partition their parent's groups. */
static void test_tree(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 4, 50.0, 20.0, 17);
  ms__gtree *t;
  assert_status(ms__gtree_create(s.n, s.ng, &t), MS_OK);
  assert_status(ms__gtree_build(t, s.pos, s.rad, s.group, s.ng), MS_OK);
  int *seen = calloc(s.ng, sizeof(int));
  for (size_t k = 0; k < t->nnodes; k++) {
    const ms__gtree_node *nd = &t->node[k];
    for (size_t q = nd->p0; q < nd->p1; q++) {
      const double *y = s.pos + 3 * t->perm[q];
      double d[3] = {y[0] - nd->c[0], y[1] - nd->c[1], y[2] - nd->c[2]};
      assert_true(ms__norm3(d) <= nd->rho * (1 + 1e-12));
    }
    if (nd->nchild == 0) {
      assert_int_equal(nd->g1 - nd->g0, 1);
      seen[t->order[nd->g0]]++;
    } else {
      size_t g = nd->g0;
      for (int c = 0; c < nd->nchild; c++) {
        assert_int_equal(t->node[nd->child0 + c].g0, g);
        g = t->node[nd->child0 + c].g1;
      }
      assert_int_equal(g, nd->g1);
    }
  }
  for (size_t g = 0; g < s.ng; g++) assert_int_equal(seen[g], 1);
  for (size_t i = 0; i < s.n; i++) {
    size_t g = t->gpos[s.group[i]];
    int found = 0;
    for (size_t q = t->gstart[g]; q < t->gstart[g + 1]; q++) found |= t->perm[q] == i;
    assert_true(found);
  }
  /* an empty group or a label out of range is refused */
  s.group[0] = (int)s.ng;
  assert_status(ms__gtree_build(t, s.pos, s.rad, s.group, s.ng), MS_ERR_INVALID);
  free(seen);
  ms__gtree_destroy(t);
  scene_free(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_derivatives),
      cmocka_unit_test(test_multipole_convergence),
      cmocka_unit_test(test_tree),
      cmocka_unit_test(test_exact_when_closed),
      cmocka_unit_test(test_order_convergence),
      cmocka_unit_test(test_theta_convergence),
      cmocka_unit_test(test_point_forms),
      cmocka_unit_test(test_cheaper_rule),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
