/* Benchmark of unit independence (not a test): the rotating-field swimmer
 * (Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6a, unbounded; FCM level forces +
 * torques unless --level says otherwise)
 * built by ms_dimensionless_to_params in three unit systems, run side by
 * side with the same numerical settings. Prints, per unit system, the
 * accepted and rejected steps, the scaled speed U = V / (L omega) of the
 * last period and the CPU seconds, and the largest relative difference of
 * the scaled forces of ms_stepper_evaluate at the start against the
 * paper's units.
 *
 *   bench_units [--periods=P] [--tol=X] [--level=forces|torques|full]
 *               [--units=paper,si,big,custom]
 *               [--custom=a,l,eta,mu0,omega]
 *
 * --tol=0 runs fixed steps of T/1000; the default is the library's
 * default stepper. The unit systems: paper (a = 1, eta = mu0 = omega = 1),
 * si (a = 1.5 um, l = 0.3 um, water, mu0 = 4 pi 1e-7, 10 Hz) and big
 * (lengths x 1e3, eta = 7, mu0 = 0.3, omega = 50); custom is given by
 * --custom and runs only when --units names it. */
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct units {
  const char *name;
  double a, l, eta, mu0, omega;
} units;

static units systems[4] = {
    {"paper", 1.0, 0.2, 1.0, 1.0, 1.0},
    {"si", 1.5e-6, 0.3e-6, 1e-3, 4e-7 * M_PI, 2 * M_PI * 10},
    {"big", 1e3, 200.0, 7.0, 0.3, 50.0},
    {"custom", 1.0, 0.2, 1.0, 1.0, 1.0},
};

typedef struct run {
  uint64_t steps, rejected;
  double U, cpu;
  double *force, *torque; /* at t = 0, over eta omega a^2 and eta omega a^3 */
} run;

static int run_units(const units *u, ms_fcm_level level, double tol, int use_default, int periods,
                     run *r) {
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.bead_radius = u->a;
  d.link_length = u->l;
  d.viscosity = u->eta;
  d.mu0 = u->mu0;
  d.omega = u->omega;
  /* R = 6a as in the paper's units */
  double L = d.n_beads * (2 * u->a + u->l) - u->l;
  d.R_over_L = 6.0 * u->a / L;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  fp.kind = MS_FIELD_ROTATING;
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK) return 1;
  ms_swimmer *sw = NULL;
  ms_field *field = NULL;
  ms_fluid *fluid = NULL;
  ms_stepper *st = NULL;
  const double origin[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (ms_swimmer_create(&sp, &sw) != MS_OK) return 1;
  ms_swimmer_place(sw, origin, id);
  if (ms_field_create(&fp, &field) != MS_OK) return 1;
  double T = ms_field_period(field);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = u->eta;
  qp.level = level;
  if (ms_fluid_create_for_swimmers(&qp, &sw, 1, &fluid) != MS_OK) return 1;
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  if (!use_default) {
    tp.tol = tol;
    tp.dt = T / 1000;
  }
  ms_status e = ms_stepper_create(&tp, &sw, 1, field, fluid, &st);
  if (e != MS_OK) {
    fprintf(stderr, "%s: stepper: %s\n", u->name, ms_strerror(e));
    return 1;
  }
  size_t np = ms_stepper_n_particles(st);
  r->force = malloc(3 * np * sizeof(double));
  r->torque = malloc(3 * np * sizeof(double));
  if (!r->force || !r->torque) return 1;
  ms_evaluation ev = {.force = r->force, .torque = r->torque};
  if (ms_stepper_evaluate(st, &ev, np) != MS_OK) return 1;
  double fs = u->eta * u->omega * u->a * u->a, ts = fs * u->a;
  for (size_t i = 0; i < 3 * np; i++) {
    r->force[i] /= fs;
    r->torque[i] /= ts;
  }
  double c0[3], c1[3];
  double w0 = ex_cpu();
  for (int p = 0; p < periods; p++) {
    if (p == periods - 1) ms_swimmer_sphere_centre(sw, c0); /* U of the last period */
    e = ms_stepper_advance(st, (p + 1) * T);
    if (e != MS_OK) {
      /* reported, and the other unit systems still run */
      printf("%s: failed at t = %.4f T: %s\n", u->name, ms_stepper_time(st) / T,
             ms_stepper_last_error(st));
      break;
    }
  }
  r->cpu = ex_cpu() - w0;
  ms_swimmer_sphere_centre(sw, c1);
  r->U = e == MS_OK ? -(c1[0] - c0[0]) / (T * L * u->omega) : NAN;
  r->steps = ms_stepper_steps(st);
  r->rejected = ms_stepper_rejected_steps(st);
  ms_stepper_destroy(st);
  ms_fluid_destroy(fluid);
  ms_field_destroy(field);
  ms_swimmer_destroy(sw);
  return 0;
}

static double max_rel(const double *a, const double *b, size_t n) {
  double big = 0, d = 0;
  for (size_t i = 0; i < n; i++) {
    if (fabs(b[i]) > big) big = fabs(b[i]);
    if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
  }
  return big > 0 ? d / big : d;
}

int main(int argc, char **argv) {
  int periods = 3, use_default = 1;
  ms_fcm_level level = MS_FCM_TORQUES;
  double tol = 0;
  static const ex_choice names[] = {{"paper", 0}, {"si", 1}, {"big", 2}, {"custom", 3},
                                    {NULL, 0}};
  /* "custom" only when asked for */
  int which[4] = {0, 1, 2}, lv = level, tol_given = 0;
  size_t n_which = 3, n_custom = 0;
  double custom[5];
  const ex_opt opts[] = {
      {"periods", EX_INT, &periods, .help = "field periods per unit system", .min = 1,
       .bounds = EX_GE_MIN},
      {"tol", EX_DOUBLE, &tol, .given = &tol_given,
       .help = "adaptive tolerance; 0: fixed steps of T/1000", .deflt = "the library's default",
       .min = 0, .bounds = EX_GE_MIN},
      {"units", EX_CHOICES, which, .choices = names, .count = &n_which, .max_count = 4,
       .distinct = 1, .help = "unit systems to run"},
      {"custom", EX_DOUBLES, custom, .count = &n_custom, .max_count = 5,
       .arg = "a,l,eta,mu0,omega", .help = "the custom system's bead radius, link length,\n"
                                          "viscosity, mu0 and angular frequency",
       EX_POSITIVE},
      {"level", EX_CHOICE, &lv, .choices = ex_level_choices, .help = "FCM multipoles"},
      EX_OPT_END};
  const ex_cli cli = {"bench_units",
                      "The same swimmer in several unit systems: steps, U and CPU time.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  if (n_custom != 0 && n_custom != 5)
    return ex_cli_exit(ex_cli_error(&cli, "--custom needs five values, a,l,eta,mu0,omega"));
  if (n_custom == 5) {
    systems[3].a = custom[0];
    systems[3].l = custom[1];
    systems[3].eta = custom[2];
    systems[3].mu0 = custom[3];
    systems[3].omega = custom[4];
  }
  use_default = !tol_given;
  level = (ms_fcm_level)lv;
  int chosen[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < n_which; k++) chosen[which[k]] = 1;
  printf("level = %d\nperiods = %d\nsteps = %s\n", (int)level, periods,
         use_default ? "library default"
         : tol > 0   ? "adaptive"
                     : "fixed T/1000");
  if (!use_default && tol > 0) printf("tol = %g\n", tol);
  printf("times = cpu_seconds\n");
  run ref = {0};
  int have_ref = 0;
  for (int k = 0; k < 4; k++) {
    if (!chosen[k]) continue;
    run r = {0};
    if (run_units(&systems[k], level, tol, use_default, periods, &r)) return 1;
    printf("%s: accepted = %llu rejected = %llu U = %.10f cpu = %.2f", systems[k].name,
           (unsigned long long)r.steps, (unsigned long long)r.rejected, r.U, r.cpu);
    if (have_ref) {
      size_t n = 3 * 16; /* 15 beads and the sphere */
      printf(" dU/U = %.2e force_t0_rel = %.2e torque_t0_rel = %.2e", fabs(r.U / ref.U - 1),
             max_rel(r.force, ref.force, n), max_rel(r.torque, ref.torque, n));
      free(r.force);
      free(r.torque);
    } else {
      ref = r;
      have_ref = 1;
    }
    printf("\n");
    fflush(stdout);
  }
  free(ref.force);
  free(ref.torque);
  return 0;
}
