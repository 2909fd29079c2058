/* Benchmark of the time integration (not a test): prints `key = value`
 * lines with the figures and the speed targets as ratios from one run.
 * Times are CPU seconds of the process (one thread), steadier than wall time
 * on a shared machine.
 *
 *  1. the implicit method at the forces+torques and full levels on the
 *     paper's planar swimmer: converged U, wall time per period and where it
 *     goes (ms_profile over the last period);
 *  2. the explicit reference from the converged state at dt = 3e-7 (just
 *     inside its stability limit), timed over --explicit-steps steps and
 *     scaled to a period; with --explicit-period=P it runs P whole periods
 *     instead and reports its own U (hours of CPU); with --compare=F it runs
 *     F periods and compares the displacement of every particle with that of
 *     a fine implicit run (T/4000) over the same stretch from the same state;
 *  3. two swimmers side by side against one, full level: --rounds periods
 *     of each (8) in alternating quarters, each quarter's fastest round
 *     kept. */
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double profile_sum(const ms_profile *p) { return p->total; }

/* d = b - a, phase by phase. */
static void profile_diff(const ms_profile *b, const ms_profile *a, ms_profile *d) {
  d->magnetics = b->magnetics - a->magnetics;
  d->links = b->links - a->links;
  d->mobility = b->mobility - a->mobility;
  d->jacobian = b->jacobian - a->jacobian;
  d->linear_algebra = b->linear_algebra - a->linear_algebra;
  d->checks = b->checks - a->checks;
  d->total = b->total - a->total;
}

/* Runs the default swimmer at `level` to convergence; reports U, the wall
 * time of the last period and its profile. Leaves the simulation open. */
static int implicit_run(ms_fcm_level level, ex_sim *s, double *U, double *per_period,
                        ms_profile *last) {
  ex_config c;
  ex_config_default(&c);
  c.level = level;
  if (ex_sim_create(&c, s) != MS_OK) return 1;
  s->quiet = 1;
  double Up;
  int periods, conv;
  if (ex_sim_converge(s, 3, 12, 1e-4, U, &Up, &periods, &conv) != MS_OK || !conv) return 1;
  ms_profile a, b;
  ms_stepper_get_profile(s->st, &a);
  double w0 = ex_cpu(), u;
  if (ex_sim_period(s, &u) != MS_OK) return 1;
  *per_period = ex_cpu() - w0;
  ms_stepper_get_profile(s->st, &b);
  profile_diff(&b, &a, last);
  *U = u;
  return 0;
}

static void print_profile(const char *tag, const ms_profile *p) {
  double t = profile_sum(p);
  printf("profile_%s_magnetics = %.3f\n", tag, p->magnetics / t);
  printf("profile_%s_links = %.3f\n", tag, p->links / t);
  printf("profile_%s_mobility = %.3f\n", tag, p->mobility / t);
  printf("profile_%s_jacobian = %.3f\n", tag, p->jacobian / t);
  printf("profile_%s_linear_algebra = %.3f\n", tag, p->linear_algebra / t);
  printf("profile_%s_checks = %.3f\n", tag, p->checks / t);
  printf("profile_%s_other = %.3f\n", tag,
         1 - (p->magnetics + p->links + p->mobility + p->jacobian + p->linear_algebra +
              p->checks) / t);
}

/* An explicit stepper on the swimmer's current state at time t0. */
static ms_status explicit_stepper(ex_sim *s, ms_fcm_level level, double dt, ms_fluid **fluid,
                                  ms_stepper **st) {
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = level;
  ms_status e = ms_fluid_create_for_swimmers(&qp, &s->sw, 1, fluid);
  if (e != MS_OK) return e;
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.method = MS_METHOD_EXPLICIT;
  tp.dt = dt;
  tp.t0 = ms_stepper_time(s->st);
  return ms_stepper_create(&tp, &s->sw, 1, s->field, *fluid, st);
}

/* Two side-by-side swimmers h apart at the full level, compared with the
 * single swimmer `one` (converged, left open by implicit_run): after a
 * first period of the pair, `rounds` periods of each in alternating
 * quarters. Each quarter of the period keeps its fastest round and the
 * period's time is the sum of those four, so that load from elsewhere on
 * the machine, which comes and goes within seconds, has to hit the same
 * quarter in every round to count, and hits both alike. Returns the
 * ratio; the two periods' times in *one_per and *pair_per and the pair's
 * profile over all its rounds in *last. */
static double pair_ratio(double h, ex_sim *one, int rounds, double *one_per, double *pair_per,
                         ms_profile *last) {
  enum { QUARTERS = 4 };
  *one_per = *pair_per = NAN;
  ex_config c;
  ex_config_default(&c);
  ex_sim a;
  if (ex_sim_create(&c, &a) != MS_OK) return NAN;
  ms_swimmer *sw[2] = {a.sw, NULL};
  ms_swimmer_create(&a.sp, &sw[1]);
  const double centre[3] = {0, 0, h}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ms_swimmer_place(sw[1], centre, id);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  ms_fluid *fl = NULL;
  ms_stepper *st = NULL;
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = 0; /* fixed T/1000, as the single swimmer (ex_config) */
  double best_one[QUARTERS], best_pair[QUARTERS];
  for (int q = 0; q < QUARTERS; q++) best_one[q] = best_pair[q] = INFINITY;
  int ok = ms_fluid_create_for_swimmers(&qp, sw, 2, &fl) == MS_OK &&
           ms_stepper_create(&tp, sw, 2, a.field, fl, &st) == MS_OK &&
           ms_stepper_advance(st, a.T) == MS_OK;
  ms_profile p0, p1;
  ms_stepper_get_profile(st, &p0);
  /* both start each round at a whole period (the single swimmer's clock
   * is at one too), so that quarter q is the same stretch of the beat */
  double t_one = ms_stepper_time(one->st), t_pair = ms_stepper_time(st);
  for (int k = 0; ok && k < rounds; k++)
    for (int q = 0; ok && q < QUARTERS; q++) {
      double w0 = ex_cpu();
      ok = ms_stepper_advance(one->st, t_one + (k * QUARTERS + q + 1) * one->T / QUARTERS) == MS_OK;
      double w1 = ex_cpu();
      ok = ok && ms_stepper_advance(st, t_pair + (k * QUARTERS + q + 1) * a.T / QUARTERS) == MS_OK;
      double w2 = ex_cpu();
      if (w1 - w0 < best_one[q]) best_one[q] = w1 - w0;
      if (w2 - w1 < best_pair[q]) best_pair[q] = w2 - w1;
    }
  ms_stepper_get_profile(st, &p1);
  profile_diff(&p1, &p0, last);
  ms_stepper_destroy(st);
  ms_fluid_destroy(fl);
  ms_swimmer_destroy(sw[1]);
  ex_sim_destroy(&a);
  *one_per = *pair_per = 0.0;
  for (int q = 0; q < QUARTERS; q++) {
    *one_per += best_one[q];
    *pair_per += best_pair[q];
  }
  return ok ? *pair_per / *one_per : NAN;
}

int main(int argc, char **argv) {
  int steps_arg = 20000, explicit_periods = 0, rounds = 8;
  double compare = 0;
  const ex_opt opts[] = {
      {"explicit-steps", EX_INT, &steps_arg, .help = "explicit steps timed", .min = 1,
       .bounds = EX_GE_MIN},
      {"explicit-periods", EX_INT, &explicit_periods, .arg = "P",
       .help = "run P whole explicit periods instead (hours)", .deflt = "", .min = 1,
       .bounds = EX_GE_MIN},
      {"compare", EX_DOUBLE, &compare, .arg = "F",
       .help = "run F explicit periods and compare with a fine implicit run", .deflt = "",
       EX_POSITIVE},
      {"rounds", EX_INT, &rounds, .help = "periods of the one- and two-swimmer timing",
       .min = 1, .bounds = EX_GE_MIN},
      EX_OPT_END};
  const ex_cli cli = {"bench_stepper",
                      "Benchmark of the time integration: key = value lines, CPU seconds.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  long explicit_steps = steps_arg;
  ex_sim tq, fu;
  double U_tq, U_fu, per_tq, per_fu;
  ms_profile prof_tq, prof_fu;
  if (implicit_run(MS_FCM_TORQUES, &tq, &U_tq, &per_tq, &prof_tq)) return 1;
  if (implicit_run(MS_FCM_FULL, &fu, &U_fu, &per_fu, &prof_fu)) return 1;
  double spp = tq.T / ms_stepper_dt(tq.st);
  printf("implicit_steps_per_period = %.0f\n", spp);
  printf("U_implicit_torques = %.7f\nU_implicit_full = %.7f\n", U_tq, U_fu);
  printf("implicit_s_per_period_torques = %.3f\nimplicit_s_per_period_full = %.3f\n", per_tq,
         per_fu);
  printf("rhs_per_step_torques = %.2f\n",
         (double)ms_stepper_rhs_evals(tq.st) / (double)ms_stepper_steps(tq.st));
  printf("times = cpu_seconds\n");
  print_profile("full", &prof_fu);
  print_profile("torques", &prof_tq);

  /* the explicit reference from the converged torques-level state */
  const double dt_exp = 3e-7;
  ms_fluid *efl = NULL;
  ms_stepper *est = NULL;
  if (explicit_stepper(&tq, MS_FCM_TORQUES, dt_exp, &efl, &est) != MS_OK) return 1;
  double x0[3], x1[3];
  ms_swimmer_sphere_centre(tq.sw, x0);
  double w0 = ex_cpu(), t0 = ms_stepper_time(est);
  size_t np = tq.np;
  double *p_start = malloc(3 * np * sizeof(double)), *a_start = malloc(9 * np * sizeof(double));
  double *p_exp = malloc(3 * np * sizeof(double));
  if (!p_start || !a_start || !p_exp) return 1;
  ms_swimmer_get_positions(tq.sw, p_start, 3 * np);
  ms_swimmer_get_axes(tq.sw, a_start, 9 * np);
  ms_status e = MS_OK;
  if (compare > 0) {
    e = ms_stepper_advance(est, t0 + compare * tq.T);
  } else if (explicit_periods > 0) {
    e = ms_stepper_advance(est, t0 + explicit_periods * tq.T);
  } else {
    for (long k = 0; k < explicit_steps && e == MS_OK; k++) e = ms_stepper_step(est);
  }
  double w_exp = ex_cpu() - w0;
  if (e != MS_OK) {
    fprintf(stderr, "explicit run failed: %s: %s\n", ms_strerror(e), ms_stepper_last_error(est));
    return 1;
  }
  double steps = (double)ms_stepper_steps(est);
  double exp_per_period = w_exp / steps * (tq.T / dt_exp);
  printf("explicit_dt = %g\nexplicit_steps_timed = %.0f\n", dt_exp, steps);
  printf("explicit_s_per_step = %.3e\nexplicit_s_per_period_torques = %.1f\n", w_exp / steps,
         exp_per_period);
  printf("explicit_max_length_error = %.3g\n", ms_stepper_max_length_error(est));
  if (compare > 0) {
    /* the same stretch by the implicit method at T/4000 from the same state */
    ms_swimmer_get_positions(tq.sw, p_exp, 3 * np);
    ms_swimmer_set_positions(tq.sw, p_start, 3 * np);
    ms_swimmer_set_axes(tq.sw, a_start, 9 * np);
    ms_fluid *ifl = NULL;
    ms_stepper *ist = NULL;
    ms_fluid_params qp;
    ms_fluid_params_default(&qp);
    qp.level = MS_FCM_TORQUES;
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    tp.dt = tq.T / 4000;
    tp.tol = 0; /* the fixed fine reference */
    tp.t0 = t0;
    if (ms_fluid_create_for_swimmers(&qp, &tq.sw, 1, &ifl) != MS_OK ||
        ms_stepper_create(&tp, &tq.sw, 1, tq.field, ifl, &ist) != MS_OK ||
        ms_stepper_advance(ist, t0 + compare * tq.T) != MS_OK)
      return 1;
    double *p_imp = malloc(3 * np * sizeof(double));
    if (!p_imp) return 1;
    ms_swimmer_get_positions(tq.sw, p_imp, 3 * np);
    double worst = 0, dmax = 0;
    for (size_t i = 0; i < 3 * np; i++) {
      double d = fabs(p_exp[i] - p_start[i]);
      if (d > dmax) dmax = d;
      if (fabs(p_exp[i] - p_imp[i]) > worst) worst = fabs(p_exp[i] - p_imp[i]);
    }
    double sx_e = p_exp[3 * (np - 1)] - p_start[3 * (np - 1)];
    double sx_i = p_imp[3 * (np - 1)] - p_start[3 * (np - 1)];
    printf("compare_periods = %g\ncompare_largest_displacement = %.6g\n", compare, dmax);
    printf("compare_largest_position_difference = %.3e\n", worst);
    printf("compare_sphere_dx_explicit = %.10f\ncompare_sphere_dx_implicit = %.10f\n", sx_e, sx_i);
    printf("compare_sphere_dx_relative_difference = %.2e\n", fabs(sx_e - sx_i) / fabs(sx_e));
    free(p_imp);
    ms_stepper_destroy(ist);
    ms_fluid_destroy(ifl);
  }
  free(p_start);
  free(a_start);
  free(p_exp);
  if (explicit_periods > 0) {
    ms_swimmer_sphere_centre(tq.sw, x1);
    double U_exp = -(x1[0] - x0[0]) / (explicit_periods * tq.T * tq.L * tq.fp.omega);
    printf("U_explicit_torques = %.7f\nU_relative_difference = %.2e\n", U_exp,
           (U_exp - U_tq) / U_exp);
  }
  ms_profile prof_two;
  double one_per, pair, two_ratio = pair_ratio(20.0, &fu, rounds, &one_per, &pair, &prof_two);
  printf("implicit_s_per_period_one_swimmer_full_interleaved = %.3f\n", one_per);
  printf("implicit_s_per_period_two_swimmers_full = %.3f\n", pair);
  print_profile("two_full", &prof_two);
  printf("ratio_implicit_over_explicit_torques = %.2e   (target <= 1e-3)\n",
         per_tq / exp_per_period);
  printf("ratio_full_over_torques = %.2f   (target <= 5)\n", per_fu / per_tq);
  printf("ratio_two_over_one_swimmer_full = %.2f   (target <= 4)\n", two_ratio);
  ms_stepper_destroy(est);
  ms_fluid_destroy(efl);
  ex_sim_destroy(&tq);
  ex_sim_destroy(&fu);
  return 0;
}
