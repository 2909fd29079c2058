/* The paper's Fig. 1: scaled speed U = V / (L omega) of one swimmer against
 * the sperm number Sp (25), planar field (23) with Mn = 16 (24), h0 = 1.16,
 * R/L = 0.129, N = 15 (not stated in the paper; docs/model.md#parameters), one curve with
 * FCM monopoles only and one with the full model (forces, torques and
 * stresslets, eqs. 12-18). Each point is run from the straight start until
 * U per field period changes by less than --converge (ex_sim_converge), on
 * parallel workers with a resumable journal (sweep.h). Writes
 * <out-dir>/fig1.csv, prints the peak of each curve, and plots
 * <out-dir>/fig1.png with docs/figures/fig1.gp. */
#include "support.h"
#include "plot.h"
#include "sweep.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_SP 64

/* Denser where U changes fast: the rise (U grows like Sp^4 at small Sp),
 * the peak near Sp = 3.5 and the steep fall up to Sp = 8. */
static const double default_sp[] = {1.0, 1.5, 2.0, 2.5, 2.75, 3.0, 3.25, 3.5,  3.75,
                                    4.0, 4.5, 5.0, 5.5, 6.0,  7.0, 8.0,  10.0, 12.0};

static const char *const level_names[] = {"", "forces", "torques", "full"};

typedef struct fig1 {
  double sp[MAX_SP];
  size_t n_sp;
  ms_fcm_level levels[3];
  size_t n_levels;
  int steps; /* per field period; 0: the stepper's default */
  int min_periods, max_periods;
  double converge;
} fig1;

enum { V_U, V_PERIODS, V_CONVERGED, V_WALL, V_STEPS, N_VALUES };
static const char header[] = "Sp,level,U,periods,converged,wall_s,steps_per_period,status";

/* Point i: level i / n_sp, Sp i % n_sp. */
static void point_key(size_t i, char *buf, size_t len, void *user) {
  const fig1 *f = user;
  snprintf(buf, len, "%.6g,%s", f->sp[i % f->n_sp], level_names[f->levels[i / f->n_sp]]);
}

static const char *status_name(int st) {
  return ms_status_name((ms_status)st);
}

static int point_run(size_t i, double *v, void *user) {
  const fig1 *f = user;
  double t0 = ex_now();
  ex_config c;
  ex_config_default(&c);
  c.field = MS_FIELD_PLANAR;
  c.level = f->levels[i / f->n_sp];
  c.Sp = f->sp[i % f->n_sp];
  c.Mn = 16;
  c.h0 = 1.16;
  c.N = 15;
  c.R_over_L = 0.129;
  c.dt = f->steps > 0 ? 2 * M_PI / f->steps : 0; /* dt is in 1/omega: T = 2 pi */
  ex_sim s;
  ms_status st = ex_sim_create(&c, &s);
  if (st == MS_OK) {
    s.quiet = 1;
    v[V_STEPS] = s.T / ms_stepper_dt(s.st);
    double U, U_prev;
    int periods, converged;
    st = ex_sim_converge(&s, f->min_periods, f->max_periods, f->converge, &U, &U_prev, &periods,
                         &converged);
    if (st == MS_OK) {
      v[V_U] = U;
      v[V_PERIODS] = periods;
      v[V_CONVERGED] = converged;
    } else {
      v[V_PERIODS] = floor(ms_stepper_time(s.st) / s.T);
    }
  }
  v[V_WALL] = ex_now() - t0;
  if (st != MS_OK)
    fprintf(stderr, "fig1: Sp = %g, %s: %s\n", c.Sp, level_names[c.level], ms_status_name(st));
  ex_sim_destroy(&s);
  return (int)st;
}

typedef struct options {
  fig1 f;
  ex_sweep sw;
  const char *out_dir, *gp;
  int fresh, plot;
} options;

/* EX_CLI_RUN, EX_CLI_DONE or EX_CLI_BAD (options.h). */
static int parse(int argc, char **argv, options *o) {
  fig1 *f = &o->f;
  f->n_sp = sizeof default_sp / sizeof default_sp[0];
  memcpy(f->sp, default_sp, sizeof default_sp);
  int levels[3] = {MS_FCM_FORCES, MS_FCM_FULL};
  size_t n_levels = 2;
  f->steps = 0;
  f->min_periods = 3;
  f->max_periods = 15;
  f->converge = 1e-4;
  o->out_dir = "docs/figures";
  o->gp = "docs/figures/fig1.gp";
  o->fresh = 0;
  int no_plot = 0;
  o->sw = (ex_sweep){0};
  const ex_opt opts[] = {
      {"jobs", EX_INT, &o->sw.jobs, .help = "worker processes", .deflt = "online CPUs", .min = 1,
       .max = 256, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"out-dir", EX_STRING, &o->out_dir, .arg = "DIR", .help = "where fig1.csv and fig1.png go"},
      {"levels", EX_CHOICES, levels, .choices = ex_level_choices, .count = &n_levels,
       .max_count = 3, .distinct = 1, .help = "FCM levels, one curve each"},
      {"sp", EX_DOUBLES, f->sp, .count = &f->n_sp, .max_count = MAX_SP, .distinct = 1,
       .sorted = 1, /* each curve's points in order in the CSV */
       .help = "sperm numbers", .deflt = "18 values from 1 to 12", EX_POSITIVE},
      {"steps", EX_INT, &f->steps, .help = "fixed time steps per field period",
       .deflt = "the stepper's default", .min = 10, .bounds = EX_GE_MIN},
      {"periods", EX_INT, &f->max_periods, .help = "largest number of periods per point",
       .min = 3, .bounds = EX_GE_MIN},
      {"converge", EX_DOUBLE, &f->converge,
       .help = "relative change of U per period that ends a point", EX_POSITIVE},
      {"gp", EX_STRING, &o->gp, .help = "gnuplot script"},
      {"retry-failed", EX_FLAG, &o->sw.retry_failed,
       .help = "run again points recorded as failed"},
      {"fresh", EX_FLAG, &o->fresh, .help = "discard earlier results in DIR first"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      {"quiet", EX_FLAG, &o->sw.quiet, .help = "no progress on stderr"},
      EX_OPT_END};
  const ex_cli cli = {
      "fig1_speed_vs_sp",
      "Reproduces Fig. 1 of Keaveny & Maxey (2008): U against Sp, Mn = 16, h0 = 1.16,\n"
      "R/L = 0.129, N = 15, for FCM monopoles only and for the full model.",
      opts,
      "Interrupted runs (Ctrl-C) resume where they stopped when run again with the\n"
      "same --out-dir; points are identified by (Sp, level) only, so use another\n"
      "--out-dir when changing --steps, --periods or --converge."};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  o->plot = !no_plot;
  f->n_levels = n_levels;
  for (size_t l = 0; l < n_levels; l++) f->levels[l] = (ms_fcm_level)levels[l];
  return EX_CLI_RUN;
}

/* The vertex of the parabola through three samples, for the peak between
 * grid points; returns 0 if they do not bracket a maximum. */
static int parabola_peak(const double *x, const double *y, double *xp, double *yp) {
  double d01 = (y[1] - y[0]) / (x[1] - x[0]), d12 = (y[2] - y[1]) / (x[2] - x[1]);
  double c2 = (d12 - d01) / (x[2] - x[0]); /* second divided difference */
  if (!(c2 < 0)) return 0;
  /* y = y0 + d01 (x - x0) + c2 (x - x0)(x - x1) */
  *xp = 0.5 * (x[0] + x[1]) - d01 / (2 * c2);
  *yp = y[0] + d01 * (*xp - x[0]) + c2 * (*xp - x[0]) * (*xp - x[1]);
  return 1;
}

/* Table, peaks, ratio and end slopes on stdout. */
static void report(const fig1 *f, const double *v, const int *status) {
  printf("# Sp");
  for (size_t l = 0; l < f->n_levels; l++) printf("  U_%s", level_names[f->levels[l]]);
  if (f->n_levels == 2)
    printf("  ratio_%s/%s", level_names[f->levels[1]], level_names[f->levels[0]]);
  printf("\n");
  for (size_t k = 0; k < f->n_sp; k++) {
    printf("%-5g", f->sp[k]);
    for (size_t l = 0; l < f->n_levels; l++) {
      size_t i = l * f->n_sp + k;
      const double *p = v + i * N_VALUES;
      if (status[i] != 0)
        printf("  %10s", status[i] < 0 ? "missing" : "failed");
      else
        printf("  %.7f%s", p[V_U], p[V_CONVERGED] > 0 ? " " : "*");
    }
    if (f->n_levels == 2 && status[k] == 0 && status[f->n_sp + k] == 0)
      printf("  %.4f", v[(f->n_sp + k) * N_VALUES + V_U] / v[k * N_VALUES + V_U]);
    printf("\n");
  }
  printf("# * not converged within the period limit\n");
  for (size_t l = 0; l < f->n_levels; l++) {
    size_t best = 0, base = l * f->n_sp;
    int any = 0;
    for (size_t k = 0; k < f->n_sp; k++) {
      if (status[base + k] != 0) continue;
      if (!any || v[(base + k) * N_VALUES + V_U] > v[(base + best) * N_VALUES + V_U]) best = k;
      any = 1;
    }
    if (!any) continue;
    const char *name = level_names[f->levels[l]];
    printf("peak_%s: largest sample U = %.7f at Sp = %g", name, v[(base + best) * N_VALUES + V_U],
           f->sp[best]);
    if (best > 0 && best + 1 < f->n_sp && status[base + best - 1] == 0 &&
        status[base + best + 1] == 0) {
      double x[3], y[3], xp, yp;
      for (int j = 0; j < 3; j++) {
        x[j] = f->sp[best - 1 + j];
        y[j] = v[(base + best - 1 + j) * N_VALUES + V_U];
      }
      if (parabola_peak(x, y, &xp, &yp))
        printf("; parabola through its neighbours: U = %.7f at Sp = %.3f", yp, xp);
    }
    printf("\n");
    /* log-log slopes of the first and the last two points: the rise and
     * the fall (see fig1.md for the expected powers) */
    size_t n = f->n_sp;
    if (n >= 2 && status[base] == 0 && status[base + 1] == 0)
      printf(
          "slope_low_%s: d ln U / d ln Sp = %.3f between Sp = %g and %g\n", name,
          log(v[(base + 1) * N_VALUES + V_U] / v[base * N_VALUES + V_U]) / log(f->sp[1] / f->sp[0]),
          f->sp[0], f->sp[1]);
    if (n >= 2 && status[base + n - 2] == 0 && status[base + n - 1] == 0)
      printf("slope_high_%s: d ln U / d ln Sp = %.3f between Sp = %g and %g\n", name,
             log(v[(base + n - 1) * N_VALUES + V_U] / v[(base + n - 2) * N_VALUES + V_U]) /
                 log(f->sp[n - 1] / f->sp[n - 2]),
             f->sp[n - 2], f->sp[n - 1]);
  }
}

int main(int argc, char **argv) {
  options o;
  int pr = parse(argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  if (mkdir(o.out_dir, 0755) != 0 && errno != EEXIST) {
    fprintf(stderr, "fig1: cannot create %s: %s\n", o.out_dir, strerror(errno));
    return 1;
  }
  char csv[4096], png[4096], part[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/fig1.csv", o.out_dir) >= sizeof csv ||
      (size_t)snprintf(png, sizeof png, "%s/fig1.png", o.out_dir) >= sizeof png) {
    fprintf(stderr, "fig1: --out-dir too long\n");
    return 2;
  }
  snprintf(part, sizeof part, "%s.part", csv);
  if (o.fresh) {
    unlink(csv);
    unlink(part);
  }
  ex_sweep *sw = &o.sw;
  sw->n_points = o.f.n_sp * o.f.n_levels;
  sw->n_values = N_VALUES;
  sw->header = header;
  sw->csv_path = csv;
  sw->key = point_key;
  sw->run = point_run;
  sw->status_name = status_name;
  sw->user = &o.f;
  ex_sweep_summary sum;
  int rc = ex_sweep_execute(sw, &sum);
  if (rc == EX_SWEEP_INTERRUPTED) return 130;
  if (rc != EX_SWEEP_DONE) return 1;
  double *v = malloc(sw->n_points * N_VALUES * sizeof *v);
  int *status = malloc(sw->n_points * sizeof *status);
  if (!v || !status || ex_sweep_load(sw, v, status) != 0) {
    free(v);
    free(status);
    return 1;
  }
  report(&o.f, v, status);
  printf("points = %zu\nfailed = %zu\nwall_s = %.1f\n", sum.total, sum.failed, sum.wall_s);
  free(v);
  free(status);
  const ex_plot_var vars[] = {{"csv", csv, 0}, {"out", png, 0}, {NULL, NULL, 0}};
  if (o.plot && ex_plot("fig1", o.gp, vars) != 0) return 1;
  return sum.failed ? 3 : 0;
}
