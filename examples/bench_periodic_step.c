/* Benchmark of periodic time stepping (not a test): one swimmer in a
 * periodic box by the Ewald split (MS_FLUID_PERIODIC_EWALD), whose implicit
 * steps use the unbounded matrix plus the lagged image correction
 * (docs/fcm_periodic.md, "Time stepping"), against the same swimmer in the
 * unbounded fluid. Both start from the unbounded orbit; their periods are
 * alternated in one process and timed in CPU seconds of the process, so the
 * printed ratio is from one run. Prints U per period of each and
 * `key = value` lines of the figures. */
#include "support.h"

#include <math.h>
#include <stdio.h>

/* One timed period of s: its U and CPU seconds. */
static ms_status timed_period(ex_sim *s, double *U, double *cpu) {
  double c0 = ex_cpu();
  ms_status st = ex_sim_period(s, U);
  *cpu = ex_cpu() - c0;
  return st;
}

/* ---- a few swimmers: the Ewald box against the spectral one ----
 * K swimmers of N beads (sphere radius 6 N / 15), straight and side by side (their spheres 0.6 L
 * apart along z, across the beat's plane) in a box of `box` filament
 * lengths; each fluid runs `periods` periods from the same start, and each
 * swimmer's U of the last period is compared between them, relative to
 * the isolated swimmer's unbounded U. */
typedef struct few {
  ex_config c;
  int K;
  double L, T;
  ms_swimmer_params sp;
  ms_field_params fp;
} few;

static ms_status few_run(const few *w, ms_fluid_backend b, double box_side, double grid_tol,
                         int periods, double *U, double *cpu) {
  ms_swimmer *sw[8] = {0};
  ms_field *field = NULL;
  ms_fluid *fluid = NULL;
  ms_stepper *st = NULL;
  ms_status e = ms_field_create(&w->fp, &field);
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int k = 0; k < w->K && e == MS_OK; k++) {
    const double centre[3] = {0, 0, 0.6 * w->L * k};
    e = ms_swimmer_create(&w->sp, &sw[k]);
    if (e == MS_OK) e = ms_swimmer_place(sw[k], centre, id);
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = w->c.level;
  qp.backend = b;
  if (b != MS_FLUID_UNBOUNDED) {
    qp.box[0] = qp.box[1] = qp.box[2] = box_side;
    qp.grid_tol = grid_tol;
  }
  if (e == MS_OK) e = ms_fluid_create_for_swimmers(&qp, sw, (size_t)w->K, &fluid);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = w->c.tol;
  if (e == MS_OK) e = ms_stepper_create(&tp, sw, (size_t)w->K, field, fluid, &st);
  double c0 = ex_cpu(), x0[8][3];
  for (int p = 0; p < periods && e == MS_OK; p++) {
    for (int k = 0; k < w->K; k++) ms_swimmer_sphere_centre(sw[k], x0[k]);
    e = ms_stepper_advance(st, (p + 1) * w->T);
    for (int k = 0; k < w->K && e == MS_OK; k++) {
      double x1[3];
      ms_swimmer_sphere_centre(sw[k], x1);
      U[k] = -(x1[0] - x0[k][0]) / (w->T * w->L * w->fp.omega);
    }
  }
  *cpu = (ex_cpu() - c0) / periods;
  if (e != MS_OK && st) fprintf(stderr, "bench_periodic_step: %s\n", ms_stepper_last_error(st));
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_field_destroy(field);
  for (int k = 0; k < w->K; k++) ms_swimmer_destroy(sw[k]);
  return e;
}

static int few_swimmers(int K, int N, double box, double grid_tol, double tol, int periods,
                        int level) {
  few w = {0};
  ex_config_default(&w.c);
  w.c.level = (ms_fcm_level)level;
  w.c.tol = tol;
  w.c.N = N;
  w.c.R = 6.0 * N / 15; /* the paper's sphere, scaled with the chain */
  w.K = K;
  if (ex_config_params(&w.c, &w.sp, &w.fp, &w.L) != MS_OK) return 1;
  w.T = 2 * M_PI / w.fp.omega;
  double Ui[8], Ue[8], Us[8], ci, ce, cs;
  w.K = 1;
  if (few_run(&w, MS_FLUID_UNBOUNDED, 0, 0, periods, Ui, &ci) != MS_OK) return 1;
  w.K = K;
  if (few_run(&w, MS_FLUID_PERIODIC_EWALD, box * w.L, grid_tol, periods, Ue, &ce) != MS_OK ||
      few_run(&w, MS_FLUID_PERIODIC, box * w.L, grid_tol, periods, Us, &cs) != MS_OK)
    return 1;
  printf("few: %d swimmers of %d beads, box = %g L = %g a, grid_tol = %g, tol = %g, %d periods\n",
         K, N, box, box * w.L, grid_tol, tol, periods);
  printf("few_U_isolated = %.7f (unbounded, %.3f s a period)\n", Ui[0], ci);
  double worst = 0;
  for (int k = 0; k < K; k++) {
    double d = fabs(Ue[k] - Us[k]) / fabs(Ui[0]);
    if (d > worst) worst = d;
    printf("few swimmer %d: U ewald %.7f, spectral %.7f, |difference| / U_isolated %.2e\n", k,
           Ue[k], Us[k], d);
  }
  printf("few_worst_difference = %.2e U_isolated\n", worst);
  printf("few_cpu_per_period = %.3f s ewald, %.3f s spectral\n", ce, cs);
  return 0;
}

int main(int argc, char **argv) {
  int periods = 3, level = MS_FCM_TORQUES, swimmers = 0, beads = 6;
  double box = 2, grid_tol = 1e-3, tol = 3e-5;
  const ex_opt opts[] = {
      {"periods", EX_INT, &periods, .help = "periods timed in each fluid, alternated", .min = 1,
       .bounds = EX_GE_MIN},
      {"box", EX_DOUBLE, &box, .help = "box side in filament lengths", .min = 1.2,
       .bounds = EX_GE_MIN},
      {"grid-tol", EX_DOUBLE, &grid_tol, .help = "the periodic fluid's grid_tol", .min = 1e-10,
       .max = 0.1, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"tol", EX_DOUBLE, &tol, .help = "adaptive step tolerance", .min = 1e-8, .max = 1e-2,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM level"},
      {"swimmers", EX_INT, &swimmers,
       .help = "instead: this many swimmers (of --beads) in the Ewald box against the spectral "
               "one over --periods",
       .min = 0, .max = 8, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"beads", EX_INT, &beads, .help = "beads of each swimmer with --swimmers", .min = 3,
       .max = 15, .bounds = EX_GE_MIN | EX_LE_MAX},
      EX_OPT_END};
  const ex_cli cli = {"bench_periodic_step",
                      "CPU time per period of one swimmer in a periodic box (Ewald split)\n"
                      "against the unbounded fluid, periods alternated in one run.",
                      opts, NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return ex_cli_exit(r);
  if (swimmers > 0) return few_swimmers(swimmers, beads, box, grid_tol, tol, periods, level);
  ex_config c;
  ex_config_default(&c);
  c.level = (ms_fcm_level)level;
  c.tol = tol;
  ex_sim u, p;
  if (ex_sim_create(&c, &u) != MS_OK) return 1;
  u.quiet = 1;
  double U_unb, Up;
  int done, conv;
  if (ex_sim_converge(&u, 4, 14, 1e-5, &U_unb, &Up, &done, &conv) != MS_OK || !conv) {
    fprintf(stderr, "bench_periodic_step: the unbounded start did not converge\n");
    return 1;
  }
  /* the periodic run: a second simulation brought to the same state */
  if (ex_sim_create(&c, &p) != MS_OK) return 1;
  p.quiet = 1;
  if (ex_sim_converge(&p, done, done, 1e-5, &Up, &Up, &done, &conv) != MS_OK) return 1;
  ex_config cp = c;
  cp.backend = MS_FLUID_PERIODIC_EWALD;
  cp.box = box * p.L;
  cp.grid_tol = grid_tol;
  if (ex_sim_switch(&p, &cp) != MS_OK) return 1;
  printf("box = %g L = %g a, grid_tol = %g, tol = %g, level = %s, U_unbounded = %.7f\n", box,
         cp.box, grid_tol, tol, ex_level_name(c.level), U_unb);
  printf("period  U_unbounded  cpu_s_unbounded  steps  U_periodic  cpu_s_periodic  steps\n");
  double cu = 0, cpp = 0, Uu = 0, Upp = 0;
  uint64_t su = 0, sp = 0, ru = 0, rp = 0, ju = 0, jp = 0;
  ms_profile ua, ub;
  ms_profile pa, pb;
  for (int k = 0; k < periods; k++) {
    double a, b;
    uint64_t s0 = ms_stepper_steps(u.st), s1 = ms_stepper_steps(p.st);
    uint64_t r0 = ms_stepper_rhs_evals(u.st), r1 = ms_stepper_rhs_evals(p.st);
    uint64_t j0 = ms_stepper_jacobian_builds(u.st), j1 = ms_stepper_jacobian_builds(p.st);
    ms_stepper_get_profile(p.st, &pa);
    ms_stepper_get_profile(u.st, &ua);
    if (timed_period(&u, &Uu, &a) != MS_OK || timed_period(&p, &Upp, &b) != MS_OK) {
      fprintf(stderr, "bench_periodic_step: a run stopped in period %d\n", k + 1);
      return 1;
    }
    uint64_t du = ms_stepper_steps(u.st) - s0, dp = ms_stepper_steps(p.st) - s1;
    ms_stepper_get_profile(p.st, &pb);
    ms_stepper_get_profile(u.st, &ub);
    printf("%6d  %11.7f  %15.4f  %5llu  %10.7f  %14.4f  %5llu\n", k + 1, Uu, a,
           (unsigned long long)du, Upp, b, (unsigned long long)dp);
    fflush(stdout);
    /* the first periodic period carries the switch's transient */
    if (k > 0 || periods == 1) {
      cu += a;
      cpp += b;
      su += du;
      sp += dp;
      ru += ms_stepper_rhs_evals(u.st) - r0;
      rp += ms_stepper_rhs_evals(p.st) - r1;
      ju += ms_stepper_jacobian_builds(u.st) - j0;
      jp += ms_stepper_jacobian_builds(p.st) - j1;
    }
  }
  int counted = periods > 1 ? periods - 1 : 1;
  printf("cpu_per_period_unbounded = %.4f s\n", cu / counted);
  printf("cpu_per_period_periodic = %.4f s\n", cpp / counted);
  printf("ratio_periodic_unbounded = %.1f\n", cpp / cu);
  printf("steps_per_period = %.1f unbounded, %.1f periodic\n", (double)su / counted,
         (double)sp / counted);
  printf("force_evaluations_per_step = %.2f unbounded, %.2f periodic\n",
         (double)ru / (double)su, (double)rp / (double)sp);
  printf("newton_matrices_per_step = %.2f unbounded, %.2f periodic\n", (double)ju / (double)su,
         (double)jp / (double)sp);
  const ms_profile *prof[2][2] = {{&ua, &ub}, {&pa, &pb}};
  for (int k = 0; k < 2; k++)
    printf("%s_last_period_profile = mobility %.3f s, jacobian %.3f s, linear algebra %.3f s, "
           "total %.3f s (wall)\n",
           k ? "periodic" : "unbounded", prof[k][1]->mobility - prof[k][0]->mobility,
           prof[k][1]->jacobian - prof[k][0]->jacobian,
           prof[k][1]->linear_algebra - prof[k][0]->linear_algebra,
           prof[k][1]->total - prof[k][0]->total);
  printf("U_last = %.7f unbounded, %.7f periodic (%+.3f %%)\n", Uu, Upp,
         100 * (Upp - Uu) / Uu);
  printf("U_periodic = %.7f\n", Upp);
  ex_sim_destroy(&u);
  ex_sim_destroy(&p);
  return 0;
}
