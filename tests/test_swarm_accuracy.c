/* The clustered path against the dense coupled path on random
 * non-overlapping scenes (examples/swarm_compare.c, linked), the reduced
 * version of docs/swarm_accuracy.md's table: default suite, three swimmers
 * over a tenth of a period in each field; built with MS_SWARM_SLOW (slow
 * suite), eight swimmers over a whole period in each field.
 *
 * Tolerances: the targets of docs/swarm_accuracy.md, every swimmer's mean
 * velocity over a period within 1e-4 U_inf of the dense run's and every
 * particle within 1e-3 a after it. Both paths run at tol = 3e-6 (a tenth of
 * the default), so that each one's own time error, which differs between
 * them because each cluster takes its own steps, stays below the coupling
 * error under test (docs/choosing.md: the speed's time error at that tol
 * is 7.4e-5 of U for either). The velocity target bounds the difference of
 * the spheres' displacements by 1e-4 U_inf T over a period; the clustered
 * path's errors only accumulate (each coupling interval adds at most
 * coupling_tol = tol, and the multipoles, order 8 at theta 0.5, err by a
 * fixed fraction, at most 0.5^9 = 2e-3, of the flow between swimmers), so a
 * part of a period keeps within the whole period's budgets: 1e-4 U_inf T
 * for the spheres, 1e-3 a for every particle. Over a part of a period the
 * mean velocity itself is not held to 1e-4 U_inf: the straight start's fast
 * first layer puts most of the difference into the first steps. */
#include "swarm_compare.h"

#include "ms_test.h"

/* The slow runs are the page's eight-swimmer rows (their seeds: the first
 * draws touch within the period); the reduced ones a seed whose scenes do
 * not touch in either field. */
#ifdef MS_SWARM_SLOW
#define SWIMMERS 8
#define PERIODS 1.0
#define SEED(field) ((field) == MS_FIELD_PLANAR ? 3u : 1u)
#else
#define SWIMMERS 3
#define PERIODS 0.1
#define SEED(field) 7u
#endif

static void agree(ms_field_kind field) {
  sc_scene s;
  sc_scene_default(&s);
  s.swimmers = SWIMMERS;
  s.field = field;
  s.level = MS_FCM_TORQUES;
  s.seed = SEED(field);
  sc_run r;
  sc_run_default(&r);
  r.periods = PERIODS;
  double U = 0, cpu_iso = 0;
  assert_status(sc_isolated_speed(&s, &r, &U, &cpu_iso), MS_OK);
  assert_true(U > 0);
  sc_out d, c;
  assert_status(sc_run_path(&s, &r, MS_PATH_DENSE, &d), MS_OK);
  assert_status(sc_run_path(&s, &r, MS_PATH_CLUSTERS, &c), MS_OK);
  /* the scene really is coupled clusters: the dense stepper is one */
  assert_int_equal(d.clusters, 1);
  assert_true(c.clusters >= 2);
  assert_true(d.min_gap >= s.gap);
  assert_close(d.t_end, PERIODS * d.T, 1e-12, 0);
  assert_close(c.t_end, PERIODS * d.T, 1e-12, 0);
  double dv = 0, dx = 0;
  sc_deviation(&d, &c, s.swimmers, U, &dv, &dx);
  test_note("%d swimmers, %s field, %zu clusters: mean velocity within %.3g U_inf, positions "
            "within %.3g a\n",
            SWIMMERS, field == MS_FIELD_ROTATING ? "rotating" : "planar", c.clusters, dv, dx);
  assert_true(dv * PERIODS <= 1e-4);
  assert_true(dx <= 1e-3);
  /* the swimmers do move: the same measure between the end and the start
   * is of the order of U_inf and of several bead radii */
  sc_out still = d;
  still.x1 = d.x0;
  double move_v = 0, move_x = 0;
  sc_deviation(&d, &still, s.swimmers, U, &move_v, &move_x);
  assert_true(move_v > 0.1 && move_x > 1.0);
  sc_out_free(&d);
  sc_out_free(&c);
}

static void test_planar(void **state) {
  (void)state;
  agree(MS_FIELD_PLANAR);
}

static void test_rotating(void **state) {
  (void)state;
  agree(MS_FIELD_ROTATING);
}

/* The scenes are what swarm_compare.h says: seeded (the same seed, the same
 * start), every swimmer at least `gap` from the others. */
static void test_scene(void **state) {
  (void)state;
  sc_scene s;
  sc_scene_default(&s);
  s.swimmers = 6;
  s.gap = 3.0;
  sc_run r;
  sc_run_default(&r);
  r.periods = 1e-4;
  sc_out a, b;
  assert_status(sc_run_path(&s, &r, MS_PATH_DENSE, &a), MS_OK);
  assert_status(sc_run_path(&s, &r, MS_PATH_DENSE, &b), MS_OK);
  assert_memory_equal(a.x0, b.x0, 3 * a.np * 6 * sizeof(double));
  assert_true(a.min_gap >= 3.0);
  sc_out_free(&b);
  s.seed = 2;
  assert_status(sc_run_path(&s, &r, MS_PATH_DENSE, &b), MS_OK);
  assert_true(a.x0[0] != b.x0[0]);
  sc_out_free(&a);
  sc_out_free(&b);
}

/* ms_stepper_advance() lands on t_end exactly on the clustered path too
 * (stepper.h). Two swimmers 50a apart, advanced by sixteenths of a period:
 * with the intervals at their cap of T/64, the sum of the times reached a
 * remainder a rounding above the interval at 11/16 T, and the step ended
 * 8.9e-16 short of t_end (a caller looping until the time reaches t_end
 * never returned). */
static void test_lands_on_t_end(void **state) {
  (void)state;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  ms_field *field = NULL;
  assert_status(ms_field_create(&fp, &field), MS_OK);
  ms_swimmer *sw[2];
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int k = 0; k < 2; k++) {
    const double c[3] = {0, 0, 50.0 * k};
    assert_status(ms_swimmer_create(&sp, &sw[k]), MS_OK);
    assert_status(ms_swimmer_place(sw[k], c, id), MS_OK);
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = MS_FCM_TORQUES;
  ms_fluid *fluid = NULL;
  assert_status(ms_fluid_create_for_swimmers(&qp, sw, 2, &fluid), MS_OK);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = MS_PATH_CLUSTERS;
  ms_stepper *st = NULL;
  assert_status(ms_stepper_create_path(&p, &pp, sw, 2, field, fluid, &st, NULL, 0), MS_OK);
  const double T = ms_field_period(field);
  for (int j = 1; j <= 16; j++) {
    const double t_end = j * T / 16;
    assert_status(ms_stepper_advance(st, t_end), MS_OK);
    assert_true(ms_stepper_time(st) == t_end);
  }
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_swimmer_destroy(sw[0]);
  ms_swimmer_destroy(sw[1]);
  ms_field_destroy(field);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_scene),
                                     cmocka_unit_test(test_lands_on_t_end),
                                     cmocka_unit_test(test_planar),
                                     cmocka_unit_test(test_rotating)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
