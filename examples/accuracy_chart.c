/* The speed-accuracy chart: the error in the isolated planar swimmer's
 * speed U against the CPU time per simulated period, one point per
 * configuration (level x method x step control), measured against one
 * converged reference (the full level at fixed steps of T/4000, whose own
 * convergence in the step is printed: the reference and the run at T/2000
 * must agree far below the smallest error charted).
 *
 * The explicit scheme cannot run the five periods a converged U needs in a
 * chart's time (2e7 steps a period): its point takes the CPU time per step
 * measured over --explicit-steps steps at 90 % of its stability limit and
 * scaled to a period, and its error is that of its level's model, since at
 * such steps its time error is far below (the implicit runs converge to the
 * explicit trajectory in tests/test_stepper.c); the tightest implicit U of
 * the level stands for its U.
 *
 * With --periodic it charts the periodic fluid instead, at the
 * forces+torques level (the full level multiplies a periodic solve by its
 * stresslet iterations): a few box sides and grid tolerances, each run
 * started from the unbounded orbit (converged at the same level and
 * tolerance, past the straight start's initial layer) and timed over
 * at least --periodic-periods periods (two to eight by point), U from
 * the last; the change over the last
 * period says how far the start's transient has decayed. Its error against
 * the same reference mixes the level's model error with the box's; the
 * CSV also gives the error against the unbounded run it started from (the
 * box's and the grid's alone).
 *
 * --periodic-point=I runs only the I-th periodic point (0-based), so that
 * the points can run as separate processes and their rows be joined.
 *
 * Every level also gets its own reference (T/4000) and check (T/2000), in
 * accuracy_chart_reference.csv, so that the chart can show each level's
 * numerical error apart from the differences between the levels;
 * --reference-only writes only that file.
 *
 * Writes accuracy_chart.csv and accuracy_chart_reference.csv
 * (accuracy_chart_periodic.csv with --periodic) and, with gnuplot,
 * accuracy_chart.png into --out-dir (default docs/figures). */
#include "plot.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct run {
  ms_fcm_level level;
  double tol; /* adaptive tolerance; 0: fixed steps */
  double dt;  /* fixed step (tol = 0) */
  const char *label;
} run;

/* Converged U and CPU seconds per period (total over the periods run). */
static int measure(const run *r, double *U, double *cpu_per_period, double *steps_per_period) {
  ex_config c;
  ex_config_default(&c);
  c.level = r->level;
  c.tol = r->tol;
  c.dt = r->dt;
  ex_sim s;
  if (ex_sim_create(&c, &s) != MS_OK) return 1;
  s.quiet = 1;
  double Up, c0 = ex_cpu();
  int periods, conv;
  ms_status st = ex_sim_converge(&s, 4, 14, 1e-5, U, &Up, &periods, &conv);
  *cpu_per_period = (ex_cpu() - c0) / periods;
  *steps_per_period = (double)ms_stepper_steps(s.st) / periods;
  ex_sim_destroy(&s);
  return st != MS_OK || !conv;
}

/* dir/name opened for writing with its header line; NULL (said on stderr)
 * on failure. */
static FILE *open_csv(const char *dir, const char *name, const char *header) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "w");
  if (!f) fprintf(stderr, "accuracy_chart: cannot write %s\n", path);
  else fprintf(f, "%s\n", header);
  return f;
}

/* One periodic point: box side (in filament lengths), grid tolerance and
 * periods run in the box (U from the last). */
typedef struct periodic_run {
  double box_over_L, grid_tol;
  int periods;
} periodic_run;

/* The periodic points at the forces+torques level, adaptive tol 1e-4: the
 * unbounded orbit, then the run's periods in the box (at least
 * min_periods). A period in a box of two filament lengths costs 15 to 20
 * minutes of CPU (each Newton iteration is a periodic solve of a 140^3
 * grid), so the points run two to eight periods: the start's transient is
 * the first period's (10 % low in the 1.5 L box), the second is within
 * 0.3 % of the settled U and the later ones within 0.05 % of each other. */
static int periodic_chart(const char *out_dir, double U_ref, int min_periods, int only) {
  FILE *csv = open_csv(out_dir, "accuracy_chart_periodic.csv",
                       "level,box_over_L,grid_tol,steps_per_period,cpu_s_per_period,U,rel_error,"
                       "U_unbounded,rel_error_vs_unbounded,last_period_change");
  if (!csv) return 1;
  const periodic_run runs[] = {{2, 1e-2, 2}, {2, 1e-3, 4}, {1.5, 1e-2, 8}};
  for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
    if (only >= 0 && (size_t)only != k) continue;
    ex_config c;
    ex_config_default(&c);
    c.level = MS_FCM_TORQUES;
    c.tol = 1e-4;
    ex_sim s;
    if (ex_sim_create(&c, &s) != MS_OK) {
      fclose(csv);
      return 1;
    }
    s.quiet = 1;
    double U_unb, Up, U = 0, U_prev = 0;
    int done, conv;
    if (ex_sim_converge(&s, 4, 14, 1e-5, &U_unb, &Up, &done, &conv) != MS_OK || !conv) {
      fprintf(stderr, "accuracy_chart: the unbounded start of periodic run %zu did not converge\n", k);
      ex_sim_destroy(&s);
      fclose(csv);
      return 1;
    }
    c.backend = MS_FLUID_PERIODIC;
    c.box = runs[k].box_over_L * s.L;
    c.grid_tol = runs[k].grid_tol;
    if (ex_sim_switch(&s, &c) != MS_OK) {
      ex_sim_destroy(&s);
      fclose(csv);
      return 1;
    }
    s.quiet = 0;
    uint64_t steps0 = ms_stepper_steps(s.st);
    double c0 = ex_cpu();
    int periods = runs[k].periods > min_periods ? runs[k].periods : min_periods;
    for (int p = 0; p < periods; p++) {
      U_prev = U;
      if (ex_sim_period(&s, &U) != MS_OK) {
        fprintf(stderr, "accuracy_chart: periodic run %zu stopped\n", k);
        ex_sim_destroy(&s);
        U = NAN;
        break;
      }
      fprintf(stderr, "\r  box %g L, period %d in the box: U = %.7f                    \n",
              runs[k].box_over_L, p + 1, U);
    }
    if (isnan(U)) continue;
    double cpu = (ex_cpu() - c0) / periods;
    double spp = (double)(ms_stepper_steps(s.st) - steps0) / periods;
    double change = periods > 1 ? fabs(U - U_prev) / U : NAN;
    ex_sim_destroy(&s);
    fprintf(csv, "torques,%g,%g,%.1f,%.2f,%.8f,%.3e,%.8f,%.3e,%.3e\n", runs[k].box_over_L,
            runs[k].grid_tol, spp, cpu, U, fabs(U - U_ref) / U_ref, U_unb,
            fabs(U - U_unb) / U_unb, change);
    fflush(csv);
    fprintf(stderr, "\r  torques periodic box %g L grid_tol %g: %.1f steps/T  %.1f s/T  U = %.7f"
                    "  error %.2e (vs unbounded %.2e, last-period change %.1e)\n",
            runs[k].box_over_L, runs[k].grid_tol, spp, cpu, U, fabs(U - U_ref) / U_ref,
            fabs(U - U_unb) / U_unb, change);
  }
  fclose(csv);
  return 0;
}

static const char *level_name(ms_fcm_level l) {
  return l == MS_FCM_FORCES ? "forces" : l == MS_FCM_TORQUES ? "torques" : "full";
}

/* Each level's reference and check (full[k] = U, CPU s per period, steps
 * per period of the full level's, already run) into
 * accuracy_chart_reference.csv. */
static int reference_chart(const char *out_dir, double full[2][3]) {
  FILE *csv = open_csv(out_dir, "accuracy_chart_reference.csv",
                       "level,control,steps_per_period,cpu_s_per_period,U");
  if (!csv) return 1;
  const ms_fcm_level levels[3] = {MS_FCM_FORCES, MS_FCM_TORQUES, MS_FCM_FULL};
  const int per_period[2] = {4000, 2000};
  for (int l = 0; l < 3; l++)
    for (int k = 0; k < 2; k++) {
      double U = full[k][0], cpu = full[k][1], spp = full[k][2];
      run r = {levels[l], 0, 2 * M_PI / per_period[k], ""};
      if (levels[l] != MS_FCM_FULL && measure(&r, &U, &cpu, &spp)) {
        fprintf(stderr, "accuracy_chart: the %s reference did not converge\n",
                level_name(levels[l]));
        fclose(csv);
        return 1;
      }
      fprintf(csv, "%s,dt=T/%d,%.1f,%.4f,%.10f\n", level_name(levels[l]), per_period[k], spp, cpu,
              U);
      fprintf(stderr, "  %-7s reference dt=T/%d  U = %.9f\n", level_name(levels[l]), per_period[k],
              U);
    }
  fclose(csv);
  return 0;
}

int main(int argc, char **argv) {
  const char *out_dir = "docs/figures";
  int explicit_steps = 5000, periodic = 0, periodic_periods = 1, only = -1;
  int no_plot = 0, only_given = 0, reference_only = 0;
  const ex_opt opts[] = {
      {"out-dir", EX_STRING, &out_dir, .arg = "DIR", .help = "where the CSV and PNG go"},
      {"explicit-steps", EX_INT, &explicit_steps,
       .help = "steps timed for each explicit point", .min = 1, .bounds = EX_GE_MIN},
      {"periodic", EX_FLAG, &periodic, .help = "chart the periodic fluid instead"},
      {"periodic-periods", EX_INT, &periodic_periods,
       .help = "fewest periods timed in the box per periodic point", .min = 1,
       .bounds = EX_GE_MIN},
      {"periodic-point", EX_INT, &only, .given = &only_given, .arg = "I",
       .help = "run only the I-th periodic point (0-based; implies --periodic)", .deflt = "all",
       .min = 0, .max = 2, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"reference-only", EX_FLAG, &reference_only,
       .help = "write only each level's reference and check (accuracy_chart_reference.csv)"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      EX_OPT_END};
  const ex_cli cli = {"accuracy_chart",
                      "The speed-accuracy chart: error of the planar swimmer's U against CPU "
                      "time per period,\none point per level, method and step control.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  if (only_given) periodic = 1;
  if (reference_only && periodic)
    return ex_cli_exit(ex_cli_error(&cli, "--reference-only does not go with the periodic points"));
  const double T = 2 * M_PI;
  /* the reference and its check */
  run ref = {MS_FCM_FULL, 0, T / 4000, "reference"}, chk = {MS_FCM_FULL, 0, T / 2000, "check"};
  double cpu, spp, full[2][3];
  if (measure(&ref, &full[0][0], &full[0][1], &full[0][2]) ||
      measure(&chk, &full[1][0], &full[1][1], &full[1][2])) {
    fprintf(stderr, "accuracy_chart: the reference did not converge\n");
    return 1;
  }
  const double U_ref = full[0][0], U_chk = full[1][0];
  printf("U_reference = %.8f\nU_reference_at_half_the_steps = %.8f\n", U_ref, U_chk);
  printf("reference_relative_change = %.2e\n", fabs(U_chk - U_ref) / U_ref);
  if (periodic) {
    if (periodic_chart(out_dir, U_ref, periodic_periods, only)) return 1;
    if (!no_plot) ex_plot_dir("accuracy_chart", out_dir, "accuracy_chart.gp");
    return 0;
  }
  if (reference_chart(out_dir, full)) return 1;
  if (reference_only) {
    if (!no_plot) ex_plot_dir("accuracy_chart", out_dir, "accuracy_chart.gp");
    return 0;
  }

  FILE *csv = open_csv(out_dir, "accuracy_chart.csv",
                       "level,method,control,steps_per_period,cpu_s_per_period,U,rel_error");
  if (!csv) return 1;
  const ms_fcm_level levels[3] = {MS_FCM_FORCES, MS_FCM_TORQUES, MS_FCM_FULL};
  const double tols[4] = {1e-4, 3e-5, 1e-5, 3e-6};
  const double fixed[2] = {T / 500, T / 1000};
  double U_level[3] = {0, 0, 0};
  for (int l = 0; l < 3; l++) {
    for (int k = 0; k < 6; k++) {
      run r = {levels[l], k < 4 ? tols[k] : 0, k < 4 ? 0 : fixed[k - 4], ""};
      double U;
      if (measure(&r, &U, &cpu, &spp)) {
        fprintf(stderr, "accuracy_chart: %s run %d did not converge\n", level_name(levels[l]), k);
        continue;
      }
      if (k == 5) U_level[l] = U; /* the finest fixed step of the level */
      char control[64];
      if (k < 4)
        snprintf(control, sizeof control, "tol=%g", tols[k]);
      else
        snprintf(control, sizeof control, "dt=T/%.0f", T / fixed[k - 4]);
      fprintf(csv, "%s,implicit,%s,%.1f,%.4f,%.8f,%.3e\n", level_name(levels[l]), control, spp, cpu,
              U, fabs(U - U_ref) / U_ref);
      fflush(csv);
      fprintf(stderr, "  %-7s implicit %-10s %7.1f steps/T  %.3f s/T  U = %.7f  error %.2e\n",
              level_name(levels[l]), control, spp, cpu, U, fabs(U - U_ref) / U_ref);
    }
  }
  /* the explicit scheme at each level, at 90 % of its stability limit
   * (4/3) / lambda_max (the stiffest rate differs between levels): CPU per
   * step from a short stretch */
  for (int l = 0; l < 3; l++) {
    ex_config c;
    ex_config_default(&c);
    c.level = levels[l];
    c.method = MS_METHOD_EXPLICIT;
    c.dt = 1e-8;
    ex_sim s;
    double rate;
    if (ex_sim_create(&c, &s) != MS_OK || ms_stepper_stiffness(s.st, &rate, NULL) != MS_OK) return 1;
    ex_sim_destroy(&s);
    c.dt = 0.9 * (4.0 / 3.0) / rate;
    if (ex_sim_create(&c, &s) != MS_OK) return 1;
    double c0 = ex_cpu();
    ms_status e = MS_OK;
    for (int k = 0; k < explicit_steps && e == MS_OK; k++) e = ms_stepper_step(s.st);
    double per_step = (ex_cpu() - c0) / explicit_steps;
    ex_sim_destroy(&s);
    if (e != MS_OK) {
      fprintf(stderr, "accuracy_chart: explicit %s at dt = %.3g failed: %s\n", level_name(levels[l]),
              c.dt, ms_strerror(e));
      continue;
    }
    double per_period = per_step * T / c.dt;
    /* its time error is negligible: the error is its level's model error,
     * the finest implicit value at that level standing for its U, and never
     * below the reference's own uncertainty (its change at half the steps) */
    double U = U_level[l], ref_unc = fabs(U_chk - U_ref) / U_ref;
    double err = levels[l] == MS_FCM_FULL ? ref_unc : fabs(U - U_ref) / U_ref;
    fprintf(csv, "%s,explicit,dt=%.3g,%.0f,%.1f,%.8f,%.3e\n", level_name(levels[l]), c.dt,
            T / c.dt, per_period, levels[l] == MS_FCM_FULL ? U_ref : U, err);
    fprintf(stderr, "  %-7s explicit dt=%.3g  %.0f steps/T  %.0f s/T (scaled)\n",
            level_name(levels[l]), c.dt, T / c.dt, per_period);
  }
  fclose(csv);
  if (!no_plot) ex_plot_dir("accuracy_chart", out_dir, "accuracy_chart.gp");
  return 0;
}
