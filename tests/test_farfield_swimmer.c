/* The far-field analysis on a real, simulated swimmer: its total force
 * vanishes, the antisymmetric part of its force dipole G^T (A1, A3) is half
 * the field's torque, and the flow the FCM solver gives far away approaches
 * (A4) built from the swimmer's own instantaneous G^S (A2) and G^A (A3), the
 * relative difference falling like 1/h (the next multipole).
 *
 * Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008), Appendix. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

#include <float.h>
#include <stdlib.h>
#include <string.h>

#define EPS DBL_EPSILON

/* A short swimmer keeps the test fast: N = 5 beads (L = 10.8a) and a sphere
 * of R = 2a (the paper's R/L would make it smaller than a bead), at the
 * paper's Mn = 10, Sp = 3, h0 = 1, full FCM. */
#define NB 5
#define RSPH 2.0

typedef struct scene {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np;
  double L, T, eta, mu0;
  double *pos, *force, *torque, *moment, *S;
} scene;

/* Builds the scene and runs it with the default stepper (implicit, adaptive)
 * to t_pre: past the straight start's fast initial layer (rates near
 * 100 omega, test_stepper.c) and into the beating, so the state sampled is
 * bent and its G^T has every component the field allows. */
static void scene_make(scene *s, ms_field_kind kind, double t_pre_periods) {
  memset(s, 0, sizeof *s);
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = NB;
  spec.field.kind = kind;
  spec.sphere_radius = RSPH;
  spec.fluid.level = MS_FCM_FULL;
  tf_scene f;
  assert_status(tf_scene_make(&spec, &f, NULL, 0), MS_OK);
  s->sw = f.sw[0];
  s->field = f.field;
  s->fluid = f.fluid;
  s->st = f.st;
  s->np = f.np;
  s->L = f.L;
  s->T = f.T;
  s->mu0 = f.fp.mu0;
  s->eta = spec.d.viscosity;
  assert_status(ms_stepper_advance(s->st, t_pre_periods * s->T), MS_OK);
  s->pos = malloc(3 * s->np * sizeof(double));
  s->force = malloc(3 * s->np * sizeof(double));
  s->torque = malloc(3 * s->np * sizeof(double));
  s->moment = malloc(3 * s->np * sizeof(double));
  s->S = malloc(9 * s->np * sizeof(double));
  assert_non_null(s->pos);
  assert_non_null(s->force);
  assert_non_null(s->torque);
  assert_non_null(s->moment);
  assert_non_null(s->S);
}

static void scene_free(scene *s) {
  ms_stepper_destroy(s->st);
  ms_fluid_destroy(s->fluid);
  ms_field_destroy(s->field);
  ms_swimmer_destroy(s->sw);
  free(s->pos);
  free(s->force);
  free(s->torque);
  free(s->moment);
  free(s->S);
}

/* Evaluates the current state: forces, torques, moments, stresslets and a
 * fresh fluid solve, whose flow ms_fluid_velocity_at() then reports. */
static void scene_eval(scene *s) {
  ms_evaluation ev = {.force = s->force, .torque = s->torque, .moment = s->moment,
                      .stresslet = s->S};
  assert_status(ms_stepper_evaluate(s->st, &ev, s->np), MS_OK);
  assert_status(ms_swimmer_get_positions(s->sw, s->pos, 3 * s->np), MS_OK);
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Force balance and torque: at several states over a period of each field,
 * - sum_n F^n = 0 (magnetic forces come in equal and opposite pairs, eq. 5
 *   with the dipole-dipole force antisymmetric in n, q; link forces too,
 *   eq. 10);
 * - G^A_ij = (1/2) eps_ijk T_k with T the total torque about the sphere,
 *   sum_n tau^n + (Y_n - Y_{N+1}) x F^n, computed here directly (A1, A3);
 * - T is the field's torque mu0 sum_n m_n x H(t): the links carry no net
 *   moment and the dipole-dipole interactions none either, because with
 *   isotropic chi each m_n is parallel to its H_tot (eq. 3), so
 *   sum_n Y_n x F_mag^n = -mu0 sum_n m_n x H_int(Y_n) = mu0 sum_n m_n x H. */
static void test_force_free_and_field_torque(void **state) {
  (void)state;
  const ms_field_kind kinds[2] = {MS_FIELD_PLANAR, MS_FIELD_ROTATING};
  for (int f = 0; f < 2; f++) {
    scene s;
    scene_make(&s, kinds[f], 1.25);
    double worst_f = 0, worst_t = 0, worst_m = 0;
    for (int k = 0; k < 8; k++) {
      if (k) assert_status(ms_stepper_advance(s.st, ms_stepper_time(s.st) + s.T / 8), MS_OK);
      scene_eval(&s);
      const double *yref = s.pos + 3 * (s.np - 1);
      double GT[9], GS[9], GA[9], ftot[3], tr;
      assert_status(ms_farfield_total(s.np, s.pos, s.force, s.torque, s.S, yref, GT, ftot), MS_OK);
      assert_status(ms_farfield_split(GT, GS, GA, &tr), MS_OK);
      double H[3];
      assert_status(ms_field_eval(s.field, ms_stepper_time(s.st), H), MS_OK);
      double fsum = 0, tdirect[3] = {0, 0, 0}, tfield[3] = {0, 0, 0}, mscale = 0, mom = 0;
      for (size_t n = 0; n < s.np; n++) {
        double r[3], c[3];
        for (int i = 0; i < 3; i++) r[i] = s.pos[3 * n + i] - yref[i];
        cross3(r, s.force + 3 * n, c);
        for (int i = 0; i < 3; i++) tdirect[i] += s.torque[3 * n + i] + c[i];
        cross3(s.moment + 3 * n, H, c);
        for (int i = 0; i < 3; i++) tfield[i] += s.mu0 * c[i];
        fsum += norm3(s.force + 3 * n);
        mom += norm3(r) * norm3(s.force + 3 * n) + norm3(s.torque + 3 * n);
        mscale += s.mu0 * norm3(s.moment + 3 * n) * norm3(H);
      }
      /* Each sum has np terms, each with a relative rounding of a few EPS;
       * the library's own sums (the link and magnetic pair forces, eq. 5
       * and 10, cancel pairwise) add as much again: 8 np EPS of the sum of
       * magnitudes bounds both. */
      for (int i = 0; i < 3; i++) assert_close(ftot[i], 0, 0, 8.0 * s.np * EPS * fsum);
      /* G^A_23 = T_1/2, G^A_31 = T_2/2, G^A_12 = T_3/2. ms_farfield_total
       * sums the same moments in another order: the same 8 np EPS bound on
       * the sum of the moment magnitudes. */
      const double ga[3] = {GA[5], GA[6], GA[1]};
      for (int i = 0; i < 3; i++) assert_close(ga[i], 0.5 * tdirect[i], 0, 8.0 * s.np * EPS * mom);
      /* The field torque equals the total torque only as well as m_n is
       * parallel to H_tot(Y_n), i.e. to the residual of the dipole solve
       * (backward stable: a few EPS times the system's condition number,
       * about 1.5 for chi = 1 chains, whose rcond is about 0.7,
       * docs/magnetics.md), on top of the summation rounding of the
       * moments: 8 np EPS of both scales, times 10 to cover the condition
       * number with room to spare. */
      for (int i = 0; i < 3; i++)
        assert_close(tdirect[i], tfield[i], 0, 80.0 * s.np * EPS * (mom + mscale));
      double dt = 0, dm = 0;
      for (int i = 0; i < 3; i++) {
        if (fabs(ftot[i]) / fsum > worst_f) worst_f = fabs(ftot[i]) / fsum;
        dt = fmax(dt, fabs(ga[i] - 0.5 * tdirect[i]) / mom);
        dm = fmax(dm, fabs(tdirect[i] - tfield[i]) / (mom + mscale));
      }
      worst_t = fmax(worst_t, dt);
      worst_m = fmax(worst_m, dm);
      /* the check compares something: the torque is not round-off */
      assert_true(norm3(tfield) > 1e-3 * mscale);
    }
    test_note("%s: |F_tot|/sum|F| <= %.2g, |G^A - T/2|/scale <= %.2g, |T - T_field|/scale <= %.2g\n",
              f ? "rotating" : "planar", worst_f, worst_t, worst_m);
    scene_free(&s);
  }
}

/* Least-squares slope of y against x. */
static double slope(const double *x, const double *y, int n) {
  double mx = 0, my = 0;
  for (int i = 0; i < n; i++) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxy = 0, sxx = 0;
  for (int i = 0; i < n; i++) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxy / sxx;
}

#define NH 13
#define NDIR 5

/* Relative difference |u - v_A4| / |v_A4| at NH points h0 .. 10 h0
 * (logarithmically spaced) along e from Y_ref; log h into lh, log of the
 * difference into lr, and the mean of rho / h over the points into xbar. */
static void rel_diff_along(const scene *s, const double yref[3], const double GS[9],
                           const double GA[9], const double e[3], double h0, double rho,
                           double *lh, double *lr, double *xbar) {
  *xbar = 0;
  for (int k = 0; k < NH; k++) {
    double h = h0 * pow(10.0, k / (NH - 1.0));
    double x[3], pt[3], u[3], v[3];
    for (int i = 0; i < 3; i++) {
      x[i] = h * e[i];
      pt[i] = yref[i] + x[i];
    }
    assert_status(ms_fluid_velocity_at(s->fluid, 1, pt, u), MS_OK);
    assert_status(ms_farfield_flow(GS, GA, s->eta, x, v), MS_OK);
    double dv[3] = {u[0] - v[0], u[1] - v[1], u[2] - v[2]};
    lh[k] = log(h);
    lr[k] = log(norm3(dv) / norm3(v));
    *xbar += rho / h / NH;
  }
}

/* The swimmer's exact (FCM) flow is the sum over its particles of
 * Stokeslets of F^n (with FCM's Gaussian correction, a degenerate
 * quadrupole of order sigma^2 / r^3), rotlets and stresslets at Y_n. Expanded
 * about Y_ref = Y_{N+1} in powers of x = rho / h, rho = max |Y_n - Y_ref|,
 * it is (A4) (order x^0 relative to it, since sum F^n = 0) plus c1 x + c2 x^2
 * + ... relative. So the relative difference falls like 1/h, and the
 * log-log slope is -1 - (c2 / c1) x + O(x^2). For sources spread within
 * rho of Y_ref, successive coefficients differ by factors of order one (the
 * Oseen kernel's Taylor coefficients about the centre are bounded like
 * Legendre's; the tail's forces sit inside rho, not on it), and the
 * measured |c2 / c1| here is at most about 1 in both windows. The bound
 * 1.5 xbar on |slope + 1|, with xbar the mean of x over the fitted points,
 * allows that and half as much again, and shrinks tenfold from the window
 * [3, 30] swimmer lengths (xbar ~ 0.1) to [30, 300] (xbar ~ 0.01): a
 * difference decaying like 1/h^2, or not at all, or a Stokeslet left by a
 * nonzero total force (relative difference growing like h) fails it.
 * Round-off: the flow of the link forces cancels to a relative
 * EPS sum|F| h / |G|, below 1e-10 at 300 lengths, far below the 1e-3
 * differences measured there. */
static void far_flow_case(ms_field_kind kind, double t_pre_periods) {
  scene s;
  scene_make(&s, kind, t_pre_periods);
  scene_eval(&s);
  double yref[3];
  memcpy(yref, s.pos + 3 * (s.np - 1), sizeof yref);
  double GT[9], GS[9], GA[9];
  assert_status(ms_farfield_total(s.np, s.pos, s.force, s.torque, s.S, yref, GT, NULL), MS_OK);
  assert_status(ms_farfield_split(GT, GS, GA, NULL), MS_OK);
  double rho = 0;
  for (size_t n = 0; n < s.np; n++) {
    double r[3] = {s.pos[3 * n] - yref[0], s.pos[3 * n + 1] - yref[1], s.pos[3 * n + 2] - yref[2]};
    rho = fmax(rho, norm3(r));
  }
  /* swimmer length: from the free bead's tip to the far side of the sphere */
  const double len = s.L + 0.2 + 2 * RSPH;
  /* two coordinate axes (the side-by-side (27) and consecutive (30)
   * directions) and three generic ones */
  const double dirs[NDIR][3] = {{0, 0, 1}, {1, 0, 0}, {1, 2, 3}, {-3, 1, 2}, {2, -1.5, -2.5}};
  const char *name = kind == MS_FIELD_PLANAR ? "planar" : "rotating";
  for (int d = 0; d < NDIR; d++) {
    double e[3], nd = norm3(dirs[d]);
    for (int i = 0; i < 3; i++) e[i] = dirs[d][i] / nd;
    double lh[NH], lr[NH], lh2[NH], lr2[NH], xb, xb2;
    rel_diff_along(&s, yref, GS, GA, e, 3 * len, rho, lh, lr, &xb);
    rel_diff_along(&s, yref, GS, GA, e, 30 * len, rho, lh2, lr2, &xb2);
    double b = slope(lh, lr, NH), b2 = slope(lh2, lr2, NH);
    test_note("%s t = %.2f T, dir %d: rel diff %.3g at 3 lengths, %.3g at 30, %.3g at 300; "
              "slope %.4f over [3, 30] (bound %.3f), %.4f over [30, 300] (bound %.4f)\n",
              name, t_pre_periods, d, exp(lr[0]), exp(lr[NH - 1]), exp(lr2[NH - 1]), b,
              1.5 * xb, b2, 1.5 * xb2);
    assert_close(b, -1.0, 0, 1.5 * xb);
    assert_close(b2, -1.0, 0, 1.5 * xb2);
  }
  scene_free(&s);
}

static void test_far_flow_approaches_A4(void **state) {
  (void)state;
  far_flow_case(MS_FIELD_PLANAR, 1.25);
  far_flow_case(MS_FIELD_PLANAR, 1.5);
  far_flow_case(MS_FIELD_ROTATING, 1.25);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_force_free_and_field_torque),
      cmocka_unit_test(test_far_flow_approaches_A4),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
