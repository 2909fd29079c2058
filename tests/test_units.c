/* Results and cost do not depend on the unit system: the paper's rotating
 * field swimmer (Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6a, C = kappa, forces
 * and torques, unbounded) built by ms_dimensionless_to_params in three unit
 * systems must swim at the same scaled speed U = V / (L omega) and take the
 * same steps, with fixed steps and with adaptive ones.
 *
 * Three whole periods at the forces + torques level (under a second each in
 * the paper's units): the first period holds the straight start's initial
 * layer, where the Newton iteration is pushed hardest and the step is split
 * (fixed steps) or rejected (adaptive); the later periods are the periodic
 * beat on which U is measured. Both exercise every length- and time-scaled
 * decision of the implicit stepper: the Newton matrix and its pivots, the
 * residual norm of the line search, the update norm, the error estimate and
 * the controller. */
#include "fixture.h"
#include "ms_test.h"

#include <magswim/magswim.h>

typedef struct units {
  const char *name;
  double a, l, eta, mu0, omega;
} units;

/* The paper's units; SI at the micrometre scale (the scene: 1.5 um
 * beads, 0.3 um links, water, vacuum permeability, 10 Hz); and lengths
 * x 1e3 with eta, mu0 and omega changed, none of them by a power of two. */
static const units systems[3] = {
    {"paper", 1.0, 0.2, 1.0, 1.0, 1.0},
    {"SI", 1.5e-6, 0.3e-6, 1e-3, 4e-7 * M_PI, 2 * M_PI * 10},
    {"x1e3", 1e3, 200.0, 7.0, 0.3, 50.0},
};

typedef struct outcome {
  double U; /* scaled speed over the last period */
  uint64_t accepted, rejected;
} outcome;

/* Runs `periods` field periods with fixed steps of T/1000 (tol = 0) or
 * adaptive steps of tolerance tol. */
static outcome run(const units *u, double tol, int periods) {
  tf_spec spec;
  tf_spec_default(&spec);
  spec.d.bead_radius = u->a;
  spec.d.link_length = u->l;
  spec.d.viscosity = u->eta;
  spec.d.mu0 = u->mu0;
  spec.d.omega = u->omega;
  double L = spec.d.n_beads * (2 * u->a + u->l) - u->l;
  spec.d.R_over_L = 6.0 * u->a / L;
  spec.sphere_radius = 0; /* R = 6a from R/L, as in the paper's units */
  spec.field.kind = MS_FIELD_ROTATING;
  spec.fluid.level = MS_FCM_TORQUES;
  spec.steps_per_period = 1000; /* the first step of adaptive ones */
  spec.stepper.tol = tol;
  tf_scene f;
  assert_status(tf_scene_make(&spec, &f, NULL, 0), MS_OK);
  ms_swimmer *sw = f.sw[0];
  ms_stepper *st = f.st;
  double T = f.T;
  double c0[3], c1[3];
  for (int p = 0; p < periods; p++) {
    if (p == periods - 1) ms_swimmer_sphere_centre(sw, c0);
    ms_status e = ms_stepper_advance(st, (p + 1) * T);
    if (e != MS_OK) print_error("%s: %s\n", u->name, ms_stepper_last_error(st));
    assert_status(e, MS_OK);
  }
  ms_swimmer_sphere_centre(sw, c1);
  outcome o = {-(c1[0] - c0[0]) / (T * L * u->omega), ms_stepper_steps(st),
               ms_stepper_rejected_steps(st)};
  test_note("%s: U = %.12f, %llu steps, %llu rejected\n", u->name, o.U,
            (unsigned long long)o.accepted, (unsigned long long)o.rejected);
  tf_scene_free(&f);
  return o;
}

/* Every unit system against the paper's.
 *
 * U to 1e-8 relative: the runs differ by round-off only (the inputs round
 * differently in each unit system) and take the same steps, so their states
 * differ by where each Newton iteration stops, below newton_tol (1e-10 radii
 * with fixed steps, 3e-8 with tol = 3e-5, and the remaining error smaller by
 * the iteration's contraction, ~1e-3), against a displacement of U L 2 pi ~
 * 2 radii per period. Round-off can still move a split step of the initial
 * layer (its Newton matrix is single precision), which changes that period's
 * U by ~2e-8; the chain forgets its start within a period, so the third
 * period is measured.
 *
 * Steps: |accepted difference| + |rejected difference| within 1 % of the
 * accepted steps, the same work to 1 % (a rejected attempt costs about one
 * step). Before the unknowns were put in bead radii and radians, SI took
 * 2716 rejected steps against 4 here, and 6267 adaptive steps against 1127. */
static void compare(double tol) {
  const int periods = 3;
  outcome ref = run(&systems[0], tol, periods);
  for (int k = 1; k < 3; k++) {
    outcome o = run(&systems[k], tol, periods);
    assert_close(o.U, ref.U, 1e-8, 0.0);
    double diff = fabs((double)o.accepted - (double)ref.accepted) +
                  fabs((double)o.rejected - (double)ref.rejected);
    if (!(diff <= 0.01 * (double)ref.accepted)) {
      print_error("%s: %llu steps + %llu rejected, paper units %llu + %llu\n", systems[k].name,
                  (unsigned long long)o.accepted, (unsigned long long)o.rejected,
                  (unsigned long long)ref.accepted, (unsigned long long)ref.rejected);
      fail();
    }
  }
}

static void test_fixed_steps(void **state) {
  (void)state;
  compare(0.0);
}

/* the tolerance docs/choosing.md recommends */
static void test_adaptive_steps(void **state) {
  (void)state;
  compare(3e-5);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fixed_steps),
      cmocka_unit_test(test_adaptive_steps),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
