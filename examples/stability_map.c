/* The stability map of the explicit scheme: its largest stable step
 * against the sperm number Sp, the number of beads N and the tension
 * penalty, beside the prediction (4/3) / lambda from the stiffest rate
 * lambda of the linearised dynamics (ms_stepper_stiffness; the scheme is
 * stable for h lambda in (-4/3, 0) on the negative real axis).
 *
 * A step counts as stable when the explicit scheme, started from the
 * straight swimmer, runs --steps steps (default 3000) with every link
 * within the 1e-3 length tolerance; bisection on a log scale to --resolution
 * (default 2 %). Writes stability_map.csv and, with gnuplot,
 * stability_map.png into --out-dir (default docs/figures). */
#include "plot.h"
#include "support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct point {
  const char *sweep; /* "Sp", "N" or "penalty" */
  double Sp, penalty;
  int N;
} point;

static ms_status make(const point *pt, double dt, ms_method m, ex_sim *s) {
  ex_config c;
  ex_config_default(&c);
  c.level = MS_FCM_TORQUES;
  c.method = m;
  c.Sp = pt->Sp;
  c.N = pt->N;
  c.penalty_scale = pt->penalty;
  c.dt = dt;
  /* the sphere kept at 6a, but never smaller than a bead */
  c.R = 6.0;
  ms_status st = ex_sim_create(&c, s);
  if (st == MS_OK) s->quiet = 1;
  return st;
}

static int stable(const point *pt, double dt, int steps) {
  ex_sim s;
  if (make(pt, dt, MS_METHOD_EXPLICIT, &s) != MS_OK) return 0;
  ms_status e = MS_OK;
  for (int k = 0; k < steps && e == MS_OK; k++) e = ms_stepper_step(s.st);
  ex_sim_destroy(&s);
  return e == MS_OK;
}

int main(int argc, char **argv) {
  const char *out_dir = "docs/figures";
  int steps = 3000;
  double resolution = 0.02;
  int no_plot = 0;
  const ex_opt opts[] = {
      {"out-dir", EX_STRING, &out_dir, .arg = "DIR", .help = "where the CSV and PNG go"},
      {"steps", EX_INT, &steps, .help = "steps a stable step size must survive", .min = 10,
       .bounds = EX_GT_MIN},
      {"resolution", EX_DOUBLE, &resolution, .help = "relative width the bisection ends at",
       .min = 0, .max = 1, .bounds = EX_GT_MIN | EX_LT_MAX},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      EX_OPT_END};
  const ex_cli cli = {"stability_map",
                      "The explicit scheme's largest stable step against Sp, N and the tension\n"
                      "penalty, beside the prediction (4/3) / lambda.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  const point pts[] = {
      {"Sp", 2.0, 1, 15},     {"Sp", 3.0, 1, 15},      {"Sp", 4.5, 1, 15},
      {"Sp", 6.0, 1, 15},     {"Sp", 9.0, 1, 15},      {"N", 3.0, 1, 5},
      {"N", 3.0, 1, 8},       {"N", 3.0, 1, 11},       {"N", 3.0, 1, 20},
      {"penalty", 3.0, 0.25, 15}, {"penalty", 3.0, 4, 15}, {"penalty", 3.0, 16, 15},
      {"penalty", 3.0, 64, 15},
  };
  const size_t npts = sizeof pts / sizeof pts[0];
  char path[1024];
  snprintf(path, sizeof path, "%s/stability_map.csv", out_dir);
  FILE *csv = fopen(path, "w");
  if (!csv) {
    fprintf(stderr, "stability_map: cannot write %s\n", path);
    return 1;
  }
  fprintf(csv, "sweep,Sp,N,penalty,L,rate,predicted_dt,stable_dt,unstable_dt,ratio\n");
  double t0 = ex_now();
  for (size_t i = 0; i < npts; i++) {
    const point *pt = &pts[i];
    ex_sim s;
    if (make(pt, 1e-7, MS_METHOD_EXPLICIT, &s) != MS_OK) return 1;
    double rate, im;
    if (ms_stepper_stiffness(s.st, &rate, &im) != MS_OK) return 1;
    double L = s.L;
    ex_sim_destroy(&s);
    double pred = 4.0 / 3.0 / rate;
    /* bracket [lo stable, hi unstable] around the prediction, off-centre so
     * that no trial step lands on the prediction itself */
    double lo = pred / 3.7, hi = pred * 4.3;
    while (!stable(pt, lo, steps) && lo > pred * 1e-3) lo /= 4;
    while (stable(pt, hi, steps) && hi < pred * 1e3) hi *= 4;
    while (hi / lo > 1 + resolution) {
      double mid = sqrt(lo * hi);
      if (stable(pt, mid, steps))
        lo = mid;
      else
        hi = mid;
    }
    fprintf(csv, "%s,%g,%d,%g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f\n", pt->sweep, pt->Sp, pt->N,
            pt->penalty, L, rate, pred, lo, hi, sqrt(lo * hi) / pred);
    fflush(csv);
    fprintf(stderr,
            "  %-7s Sp=%-4g N=%-3d penalty=%-5g rate %.3e  dt predicted %.4e, stable %.4e, "
            "unstable %.4e  [%zu/%zu, %.0f s]\n",
            pt->sweep, pt->Sp, pt->N, pt->penalty, rate, pred, lo, hi, i + 1, npts, ex_now() - t0);
  }
  fclose(csv);
  if (!no_plot) ex_plot_dir("stability_map", out_dir, "stability_map.gp");
  return 0;
}
