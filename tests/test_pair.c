/* Two comoving swimmers (Keaveny & Maxey 2008, Sec. III B and C) on a
 * reduced scene: mirror symmetry side by side, repulsion, the rear swimmer
 * gaining on the front one with the sign the far field (30) predicts,
 * precession in the sense of the rotating field, and what switching off the
 * magnetic coupling between swimmers does and does not change. Public API
 * only: the scene is built here (tests/support/fixture.c), not with the
 * examples' pair code. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

/* Short swimmers keep the test fast: N = 4 beads (L = 8.6a), R = 2a (the
 * paper's R/L would make the sphere smaller than a bead), Mn = 10, Sp = 3. */
#define NB 4
#define RS 2.0

typedef struct pair {
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  size_t np; /* particles of one swimmer */
  double L, T;
} pair;

static void params(ms_field_kind kind, ms_swimmer_params *sp, ms_field_params *fp) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = NB;
  ms_field_params_default(fp);
  fp->kind = kind;
  assert_status(ms_dimensionless_to_params(&d, sp, fp), MS_OK);
  sp->sphere_radius = RS;
}

/* Two swimmers, straight, spheres at -/+ sep/2 along z (side by side) or x
 * (one behind the other: swimmer 0 at smaller x is in front, the pair swims
 * towards -x), stepped with fixed implicit steps of T / steps. */
static void pair_make(pair *p, ms_field_kind kind, int consecutive, double sep, int coupling,
                      int steps) {
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.n_beads = NB;
  spec.field.kind = kind;
  spec.sphere_radius = RS;
  spec.n_swimmers = 2;
  for (int s = 0; s < 2; s++) spec.centre[s][consecutive ? 0 : 2] = (s ? 0.5 : -0.5) * sep;
  spec.steps_per_period = steps;
  spec.stepper.tol = 0; /* fixed steps */
  spec.stepper.magnetic_cross_coupling = coupling;
  tf_scene f;
  assert_status(tf_scene_make(&spec, &f, NULL, 0), MS_OK);
  *p = (pair){{f.sw[0], f.sw[1]}, f.field, f.fluid, f.st, f.np, f.L, f.T};
}

static void pair_free(pair *p) {
  ms_stepper_destroy(p->st);
  ms_fluid_destroy(p->fluid);
  ms_field_destroy(p->field);
  ms_swimmer_destroy(p->sw[0]);
  ms_swimmer_destroy(p->sw[1]);
}

static void centres(const pair *p, double c[2][3]) {
  for (int s = 0; s < 2; s++) assert_status(ms_swimmer_sphere_centre(p->sw[s], c[s]), MS_OK);
}

static double dist(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

/* What one period after a two-period pre-run shows: the separation's change,
 * the turn of the separation in the yz plane (atan2(z, y), the sense in which
 * the rotating field (26) turns), and each sphere's displacement along x. */
typedef struct period {
  double dsep, dtheta, dx[2];
} period;

static period run_period(ms_field_kind kind, int consecutive, double sep, int steps) {
  pair p;
  pair_make(&p, kind, consecutive, sep, 1, steps);
  /* two periods past the straight start's initial layer and transient */
  assert_status(ms_stepper_advance(p.st, 2 * p.T), MS_OK);
  double a[2][3], b[2][3];
  centres(&p, a);
  assert_status(ms_stepper_advance(p.st, 3 * p.T), MS_OK);
  centres(&p, b);
  period r;
  r.dsep = dist(b[0], b[1]) - dist(a[0], a[1]);
  r.dtheta = remainder(atan2(b[1][2] - b[0][2], b[1][1] - b[0][1]) -
                           atan2(a[1][2] - a[0][2], a[1][1] - a[0][1]),
                       2 * M_PI);
  for (int s = 0; s < 2; s++) r.dx[s] = b[s][0] - a[s][0];
  assert_true(ms_stepper_max_length_error(p.st) <= 1e-3);
  pair_free(&p);
  return r;
}

/* Side by side in the planar field, the reflection z -> -z maps the pair to
 * itself with the swimmers exchanged (the field (23) has no z part), so at
 * every time swimmer 1 is swimmer 0 mirrored: equal x and y, opposite z. */
static void test_side_planar_mirror(void **state) {
  (void)state;
  pair p;
  pair_make(&p, MS_FIELD_PLANAR, 0, 2 * RS + 2, 1, 400);
  assert_status(ms_stepper_advance(p.st, 2.5 * p.T), MS_OK);
  const size_t n = 3 * p.np;
  double *q0 = malloc(n * sizeof(double)), *q1 = malloc(n * sizeof(double));
  assert_status(ms_swimmer_get_positions(p.sw[0], q0, n), MS_OK);
  assert_status(ms_swimmer_get_positions(p.sw[1], q1, n), MS_OK);
  double worst = 0;
  for (size_t i = 0; i < p.np; i++) {
    worst = fmax(worst, fabs(q0[3 * i] - q1[3 * i]));
    worst = fmax(worst, fabs(q0[3 * i + 1] - q1[3 * i + 1]));
    worst = fmax(worst, fabs(q0[3 * i + 2] + q1[3 * i + 2]));
  }
  test_note("largest departure from the mirror image after 1000 steps: %.3g a\n", worst);
  /* The two swimmers' equations differ only in the order of floating-point
   * sums, a relative 1e-16 per evaluation of positions of size ~L. Over 1000
   * steps of a stable pair that adds up to ~1e-13 L even without damping;
   * 1e-10 L leaves a factor 1000, while any term treating the swimmers
   * differently (one-sided coupling, an index slip) moves them apart by the
   * size of the interaction, ~1e-3 a per period here. */
  assert_true(worst <= 1e-10 * p.L);
  free(q0);
  free(q1);
  pair_free(&p);
}

/* The pair repels side by side, and the x-speeds are equal. The effect is
 * checked against its own discretisation error: halving the step must
 * change the separation gained by less than a tenth of it, so its sign is
 * the physics', not the integrator's. */
static void test_side_planar_repel(void **state) {
  (void)state;
  const double h = 2 * RS + 2;
  period a = run_period(MS_FIELD_PLANAR, 0, h, 300), b = run_period(MS_FIELD_PLANAR, 0, h, 600);
  test_note("separation gained in one period: %.6g a (T/300), %.6g a (T/600)\n", a.dsep, b.dsep);
  assert_true(a.dsep > 0 && b.dsep > 0);
  assert_close(a.dsep, b.dsep, 0.1, 0);
  /* equal x displacements: the mirror symmetry above, to its round-off bound */
  assert_close(a.dx[0], a.dx[1], 0, 1e-10 * 8.6);
  /* both swim towards -x */
  assert_true(a.dx[0] < 0);
}

/* The swimmer's period-mean stresslet <G^S> about its sphere (A1)-(A3),
 * from K equally spaced true states over one period after a pre-run. */
static void isolated_stresslet(ms_field_kind kind, double GS[9]) {
  ms_swimmer_params sp;
  ms_field_params fp;
  params(kind, &sp, &fp);
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  assert_status(ms_swimmer_create(&sp, &sw), MS_OK);
  assert_status(ms_field_create(&fp, &field), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  assert_status(ms_fluid_create_for_swimmers(&qp, &sw, 1, &fluid), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  const double T = ms_field_period(field);
  tp.dt = T / 400;
  tp.tol = 0; /* fixed steps of dt */
  assert_status(ms_stepper_create(&tp, &sw, 1, field, fluid, &st), MS_OK);
  assert_status(ms_stepper_advance(st, 3 * T), MS_OK);
  const size_t np = ms_swimmer_n_particles(sw);
  double *pos = malloc(3 * np * sizeof(double)), *f = malloc(3 * np * sizeof(double));
  double *tq = malloc(3 * np * sizeof(double)), *S = malloc(9 * np * sizeof(double));
  ms_farfield_mean m = {0};
  const int K = 100;
  for (int k = 0; k <= K; k++) {
    double t = 3 * T + k * T / K;
    if (k > 0) assert_status(ms_stepper_advance(st, t), MS_OK);
    ms_evaluation ev = {.force = f, .torque = tq, .stresslet = S};
    assert_status(ms_stepper_evaluate(st, &ev, np), MS_OK);
    assert_status(ms_swimmer_get_positions(sw, pos, 3 * np), MS_OK);
    double GT[9];
    assert_status(ms_farfield_total(np, pos, f, tq, S, pos + 3 * (np - 1), GT, NULL), MS_OK);
    assert_status(ms_farfield_mean_add_trapezoid(&m, t, GT), MS_OK);
  }
  double G[9], GA[9];
  assert_status(ms_farfield_mean_get(&m, G, NULL), MS_OK);
  assert_status(ms_farfield_split(G, GS, GA, NULL), MS_OK);
  free(pos);
  free(f);
  free(tq);
  free(S);
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_field_destroy(field);
  ms_swimmer_destroy(sw);
}

/* One behind the other, (30) moves the rear swimmer (at +d) by
 * v = -3 <G^S_11> / (8 pi eta d^2) along x and the front one by -v: for
 * <G^S_11> > 0 (fluid drawn in along the swimming axis, a puller) the rear
 * one gains and d shrinks by 2 |v| T per period. The test measures the
 * short swimmer's own <G^S_11> and checks, at d = 4 L and 8 L, that
 * (a) the pair closes in with the sign (30) gives and the rear sphere moves
 * further towards -x; (b) the measured rate approaches (30) with a remainder
 * that falls as d^-2: the next multipole, the force quadrupole, makes a flow
 * even in x that moves both swimmers alike and cancels in their difference,
 * as does each swimmer's response to the (even) gradient of the other's
 * dipole flow, so what is left is odd, d^-4 against d^-2 (so are the
 * inter-swimmer magnetic forces). Halving d must then cut the relative
 * remainder by 4; the window 2.8 to 5.7 allows exponents 1.5 to 2.5, and
 * excludes the factor 2 of a d^-1 remainder. (c) The step is small enough:
 * halving it changes the closing at 8 L by under 5%. */
static void test_consecutive_rear_gains(void **state) {
  (void)state;
  double GS[9];
  isolated_stresslet(MS_FIELD_PLANAR, GS);
  const double L = NB * 2.2 - 0.2, T = 2 * M_PI;
  test_note("<G^S_11> = %.6g\n", GS[0]);
  assert_true(GS[0] > 0); /* a puller, like the paper's swimmer */
  double ratio[2];
  for (int k = 0; k < 2; k++) {
    const double d = (k ? 8 : 4) * L;
    double v;
    assert_status(ms_farfield_consecutive(GS, 1.0, d, &v), MS_OK);
    const double pred = 2 * v * T; /* the rear moves by v T, the front by -v T */
    period a = run_period(MS_FIELD_PLANAR, 1, d, 300);
    ratio[k] = a.dsep / pred;
    test_note("d = %g L: d changed by %.6g a in one period, (30): %.6g a, ratio %.4f\n", d / L,
              a.dsep, pred, ratio[k]);
    assert_true(a.dsep < 0);         /* the rear one gains */
    assert_true(a.dx[1] < a.dx[0]);  /* ... by swimming faster towards -x */
    if (k == 1) {
      period b = run_period(MS_FIELD_PLANAR, 1, d, 600);
      assert_close(a.dsep, b.dsep, 0.05, 0);
    }
  }
  assert_close(ratio[1], 1.0, 0, 0.5);
  const double fall = (ratio[0] - 1) / (ratio[1] - 1);
  test_note("remainder ratio between 4 L and 8 L: %.3f (d^-2: 4)\n", fall);
  assert_true(fall > 2.8 && fall < 5.7);
}

/* Side by side in the rotating field the pair precesses in the sense the
 * field turns: the field's torque on each swimmer is along +x (G^A_23 > 0)
 * and the rotlet it drives at the partner, T x r / (8 pi eta r^3), turns the
 * separation from y towards z (farfield.h, (29)). */
static void test_side_rotating_precession(void **state) {
  (void)state;
  const double h = 2 * RS + 2;
  period a = run_period(MS_FIELD_ROTATING, 0, h, 300), b = run_period(MS_FIELD_ROTATING, 0, h, 600);
  test_note("turn of the separation in one period: %.6g rad (T/300), %.6g (T/600); dsep %.4g a\n",
            a.dtheta, b.dtheta, a.dsep);
  assert_true(a.dtheta > 0 && b.dtheta > 0);
  assert_close(a.dtheta, b.dtheta, 0.1, 0);
  assert_true(a.dsep > 0); /* and they move apart */
}

/* Induced moments and forces of a pair evaluated with and without magnetic
 * coupling between the swimmers, at the same generic state. */
typedef struct coupling_eval {
  double *force[2], *moment[2];
  double *iso_moment;
  double *pos;
  size_t np;
} coupling_eval;

/* Force of dipole mq at Y_q on dipole mn at Y_n, docs/model.md#magnetics, from (5). */
static void dipole_force(const double mn[3], const double mq[3], const double r[3], double F[3]) {
  double d = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), e[3] = {r[0] / d, r[1] / d, r[2] / d};
  double me = mn[0] * e[0] + mn[1] * e[1] + mn[2] * e[2];
  double qe = mq[0] * e[0] + mq[1] * e[1] + mq[2] * e[2];
  double mm = mn[0] * mq[0] + mn[1] * mq[1] + mn[2] * mq[2];
  double c = 3.0 / (4 * M_PI * d * d * d * d); /* mu0 = 1 */
  for (int k = 0; k < 3; k++) F[k] = c * (me * mq[k] + qe * mn[k] + mm * e[k] - 5 * me * qe * e[k]);
}

static void test_magnetic_coupling_off(void **state) {
  (void)state;
  pair p;
  pair_make(&p, MS_FIELD_PLANAR, 0, 2 * RS + 1.5, 1, 300);
  /* a generic bent state: half a period from the straight start */
  assert_status(ms_stepper_advance(p.st, 0.5 * p.T), MS_OK);
  const size_t np = p.np, n = 2 * np;
  double *F[2], *M[2];
  for (int c = 0; c < 2; c++) {
    F[c] = malloc(3 * n * sizeof(double));
    M[c] = malloc(3 * n * sizeof(double));
  }
  /* evaluate with coupling (c = 1) and, on the same swimmers, without (c = 0) */
  for (int c = 1; c >= 0; c--) {
    ms_stepper *st = p.st;
    ms_fluid *fl = NULL;
    if (c == 0) {
      ms_fluid_params qp;
      ms_fluid_params_default(&qp);
      assert_status(ms_fluid_create_for_swimmers(&qp, p.sw, 2, &fl), MS_OK);
      ms_stepper_params tp;
      ms_stepper_params_default(&tp);
      tp.magnetic_cross_coupling = 0;
      tp.t0 = ms_stepper_time(p.st);
      assert_status(ms_stepper_create(&tp, p.sw, 2, p.field, fl, &st), MS_OK);
    }
    ms_evaluation ev = {.force = F[c], .moment = M[c]};
    assert_status(ms_stepper_evaluate(st, &ev, n), MS_OK);
    if (c == 0) {
      ms_stepper_destroy(st);
      ms_fluid_destroy(fl);
    }
  }
  /* the isolated swimmer 0 at the same positions and time */
  ms_fluid *fl1;
  ms_stepper *st1;
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  assert_status(ms_fluid_create_for_swimmers(&qp, p.sw, 1, &fl1), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.t0 = ms_stepper_time(p.st);
  assert_status(ms_stepper_create(&tp, p.sw, 1, p.field, fl1, &st1), MS_OK);
  double *M1 = malloc(3 * np * sizeof(double));
  ms_evaluation ev1 = {.moment = M1};
  assert_status(ms_stepper_evaluate(st1, &ev1, np), MS_OK);

  double *pos = malloc(3 * n * sizeof(double));
  assert_status(ms_swimmer_get_positions(p.sw[0], pos, 3 * np), MS_OK);
  assert_status(ms_swimmer_get_positions(p.sw[1], pos + 3 * np, 3 * np), MS_OK);
  double fscale = 0, mscale = 0;
  for (size_t i = 0; i < 3 * n; i++) {
    fscale = fmax(fscale, fmax(fabs(F[0][i]), fabs(F[1][i])));
    mscale = fmax(mscale, fabs(M[1][i]));
  }
  /* round-off of a sum of np forces of size <= fscale */
  const double fround = 8.0 * np * 2.2e-16 * fscale;
  double net[2][2][3] = {{{0}}}; /* [coupling][swimmer][k] */
  for (int c = 0; c < 2; c++)
    for (int s = 0; s < 2; s++)
      for (size_t i = 0; i < np; i++)
        for (int k = 0; k < 3; k++) net[c][s][k] += F[c][3 * (s * np + i) + k];
  /* the cross-swimmer dipole forces on swimmer 0, from the coupled moments */
  double cross[3] = {0, 0, 0};
  for (size_t i = 0; i < np - 1; i++)
    for (size_t j = 0; j < np - 1; j++) {
      double r[3], f[3];
      for (int k = 0; k < 3; k++) r[k] = pos[3 * i + k] - pos[3 * (np + j) + k];
      dipole_force(M[1] + 3 * i, M[1] + 3 * (np + j), r, f);
      for (int k = 0; k < 3; k++) cross[k] += f[k];
    }
  double cn = sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
  test_note("net force on swimmer 0: coupled %.4g %.4g %.4g, uncoupled %.3g %.3g %.3g; "
            "force scale %.3g\n",
            net[1][0][0], net[1][0][1], net[1][0][2], net[0][0][0], net[0][0][1], net[0][0][2],
            fscale);
  for (int k = 0; k < 3; k++) {
    /* without coupling every force on a swimmer is internal: zero net force */
    assert_close(net[0][0][k], 0, 0, fround);
    assert_close(net[0][1][k], 0, 0, fround);
    /* with coupling the net force is the other swimmer's dipoles' pull, and
     * the two swimmers' nets cancel (pair forces are equal and opposite);
     * the dipole sum is 9 terms of size <= fscale, so the same bound */
    assert_close(net[1][0][k], cross[k], 0, 2 * fround);
    assert_close(net[1][0][k] + net[1][1][k], 0, 0, 2 * fround);
  }
  /* and that pull is far above round-off at this separation */
  assert_true(cn > 1e4 * fround);
  /* Without coupling each swimmer's moments are the isolated swimmer's: the
   * same dense solve (3-5), to round-off times its condition (a few). With
   * coupling the partner's dipole field, ~ m / (4 pi h^3) against H0, changes
   * them by a relative ~1e-2 at h = 5.5a. */
  double doff = 0, don = 0;
  for (size_t i = 0; i < 3 * (np - 1); i++) {
    doff = fmax(doff, fabs(M[0][i] - M1[i]));
    don = fmax(don, fabs(M[1][i] - M1[i]));
  }
  test_note("moments against the isolated swimmer's: uncoupled %.3g, coupled %.3g (scale %.3g)\n",
            doff, don, mscale);
  assert_true(doff <= 1e-12 * mscale);
  assert_true(don >= 1e-4 * mscale);
  free(M1);
  free(pos);
  for (int c = 0; c < 2; c++) {
    free(F[c]);
    free(M[c]);
  }
  ms_stepper_destroy(st1);
  ms_fluid_destroy(fl1);
  pair_free(&p);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_side_planar_mirror),
      cmocka_unit_test(test_side_planar_repel),
      cmocka_unit_test(test_consecutive_rear_gains),
      cmocka_unit_test(test_side_rotating_precession),
      cmocka_unit_test(test_magnetic_coupling_off),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
