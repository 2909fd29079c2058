/* The clustered path (MS_PATH_CLUSTERS) against the dense coupled path on
 * random non-overlapping scenes (swarm_compare.h), from the straight start
 * over --periods: per scene the largest deviation of a swimmer's mean
 * velocity (in units of the isolated swimmer's speed U_inf, run in the same
 * process) and of a particle's position at the end (in bead radii), and the
 * CPU seconds of each path. With --orders, --thetas, --coupling-tols or
 * --reaches, the error-cost chart of those parameters instead: the first
 * scene of the lists run dense once, then clustered at the defaults and at
 * each listed value of one parameter, the others at their defaults. Rows
 * to --csv; key = value lines on stdout. */
#include "clock.h"
#include "options.h"
#include "support.h"
#include "swarm_compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXL 16

/* The targets: 1e-4 U_inf in the mean velocities, 1e-3 a in the positions. */
#define TARGET_DV 1e-4
#define TARGET_DX 1e-3

/* draws of a scene whose swimmers touch within the run */
#define REDRAWS 8

static const char header[] =
    "swimmers,field,level,seed,spacing,gap,spread,periods,tol,varied,order,theta,coupling_tol,cluster_reach,"
    "clusters,min_gap_a,U_inf,dv_over_U_inf,dx_over_a,cpu_dense_s,cpu_clusters_s,"
    "cpu_isolated_s,status,reference";

typedef struct totals {
  double dv, dx;
  int rows, failed;
} totals;

static void row(FILE *csv, const sc_scene *s, const sc_run *r, const char *varied, size_t clusters,
                double gap, double U, double dv, double dx, double cd, double cc, double ci,
                ms_status st, int tight) {
  printf("%-3d %-8s %-7s %-13s %6zu %9.3g %10.3g %10.3g %9.2f %9.2f  %s\n", s->swimmers,
         s->field == MS_FIELD_ROTATING ? "rotating" : "planar", ex_level_name(s->level), varied,
         clusters, U, dv, dx, cd, cc, st == MS_OK ? "ok" : ms_status_name(st));
  fflush(stdout);
  if (!csv) return;
  fprintf(csv,
          "%d,%s,%s,%llu,%g,%g,%g,%g,%g,%s,%d,%g,%g,%g,%zu,%.4g,%.10g,%.6g,%.6g,%.3f,%.3f,%.3f,%s,%s\n",
          s->swimmers, s->field == MS_FIELD_ROTATING ? "rotating" : "planar",
          ex_level_name(s->level), s->seed, s->spacing, s->gap, s->spread, r->periods, r->tol,
          varied, r->pp.order, r->pp.theta, r->pp.coupling_tol, r->pp.cluster_reach, clusters, gap,
          U, dv, dx, cd, cc, ci, st == MS_OK ? "ok" : ms_status_name(st), tight ? "tight" : "dense");
  fflush(csv);
}

/* The reference of --reference=tight: the clustered path itself at order
 * 12, theta 0.3 and a tenth of the coupling tolerance (where the dense path
 * is out of reach: 100 swimmers need 4 GB and hours a period). */
static sc_run tight_of(const sc_run *r) {
  sc_run q = *r;
  q.pp.order = 12;
  q.pp.theta = 0.3;
  q.pp.coupling_tol = 0.1 * (r->pp.coupling_tol > 0 ? r->pp.coupling_tol : r->tol);
  return q;
}

/* One scene: the isolated speed, the reference run (dense, or tight; kept
 * in *dense when set, reused when it holds a run), the clustered run; a row. */
static void scene(FILE *csv, sc_scene *s, const sc_run *r, const char *varied, double *U,
                  double *ci, sc_out *dense, int tight, totals *t) {
  ms_status st = MS_OK;
  if (!(*U > 0)) st = sc_isolated_speed(s, r, U, ci);
  sc_out d = {0}, c = {0};
  const int reuse = dense && dense->x1;
  if (st == MS_OK && !reuse) {
    /* a scene whose swimmers come into contact within the run is drawn
     * again from the next seed (the seed is in the row) */
    for (int k = 0; k < REDRAWS; k++) {
      const sc_run q = tight_of(r);
      st = tight ? sc_run_path(s, &q, MS_PATH_CLUSTERS, &d) : sc_run_path(s, r, MS_PATH_DENSE, &d);
      if (st != MS_ERR_OVERLAP) break;
      sc_out_free(&d);
      fprintf(stderr, "swarm_accuracy: seed %llu: contact; the next seed\n", s->seed);
      s->seed++;
    }
  }
  if (reuse) d = *dense;
  if (st == MS_OK) st = sc_run_path(s, r, MS_PATH_CLUSTERS, &c);
  double dv = NAN, dx = NAN;
  if (st == MS_OK) {
    sc_deviation(&d, &c, s->swimmers, *U, &dv, &dx);
    t->dv = fmax(t->dv, dv);
    t->dx = fmax(t->dx, dx);
  } else {
    t->failed++;
  }
  t->rows++;
  row(csv, s, r, varied, c.clusters, d.min_gap, *U, dv, dx, d.cpu_s, c.cpu_s, *ci, st, tight);
  sc_out_free(&c);
  if (dense && !reuse && st == MS_OK)
    *dense = d;
  else if (!reuse)
    sc_out_free(&d);
}

/* The chart: each listed value of each parameter, one at a time. */
static void chart(FILE *csv, sc_scene *s, const sc_run *r0, const double lists[4][MAXL],
                  const size_t n[4], int tight, totals *t) {
  static const char *names[4] = {"order", "theta", "coupling_tol", "cluster_reach"};
  double U = 0, ci = 0;
  sc_out dense = {0};
  scene(csv, s, r0, "none", &U, &ci, &dense, tight, t);
  for (int p = 0; p < 4; p++)
    for (size_t i = 0; i < n[p] && dense.x1; i++) {
      sc_run r = *r0;
      const double v = lists[p][i];
      if (p == 0) r.pp.order = (int)v;
      if (p == 1) r.pp.theta = v;
      if (p == 2) r.pp.coupling_tol = v;
      if (p == 3) r.pp.cluster_reach = v;
      char msg[256];
      if (ms_path_params_check(&r.pp, msg, sizeof msg) != MS_OK) {
        fprintf(stderr, "swarm_accuracy: %s\n", msg);
        t->failed++;
        continue;
      }
      scene(csv, s, &r, names[p], &U, &ci, &dense, tight, t);
    }
  sc_out_free(&dense);
}

int main(int argc, char **argv) {
  double swimmers[MAXL] = {2, 4, 8, 16}, lists[4][MAXL];
  size_t n_sw = 4, n[4] = {0, 0, 0, 0};
  int levels[3] = {MS_FCM_TORQUES, MS_FCM_FULL}, fields[2] = {MS_FIELD_PLANAR, MS_FIELD_ROTATING};
  size_t n_levels = 2, n_fields = 2;
  sc_scene s;
  sc_scene_default(&s);
  sc_run r;
  sc_run_default(&r);
  int seed = 1, tight = 0;
  const char *csv_path = NULL;
  static const ex_choice refs[] = {{"dense", 0}, {"tight", 1}, {NULL, 0}};
  const ex_opt opts[] = {
      {"swimmers", EX_DOUBLES, swimmers, .count = &n_sw, .max_count = MAXL, .distinct = 1,
       .help = "swimmers per scene, one scene each", .min = 2, .max = 1000,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"levels", EX_CHOICES, levels, .choices = ex_level_choices, .count = &n_levels,
       .max_count = 3, .distinct = 1, .help = "FCM levels"},
      {"fields", EX_CHOICES, fields, .choices = ex_field_choices, .count = &n_fields,
       .max_count = 2, .distinct = 1, .help = "fields"},
      {"periods", EX_DOUBLE, &r.periods, .help = "field periods from the straight start",
       EX_POSITIVE},
      {"tol", EX_DOUBLE, &r.tol, .help = "adaptive step tolerance of both paths", EX_POSITIVE},
      {"seed", EX_INT, &seed, .help = "seed of the scenes", .min = 1, .bounds = EX_GE_MIN},
      {"spacing", EX_DOUBLE, &s.spacing, .help = "cube side per swimmer, filament lengths",
       EX_POSITIVE},
      {"gap", EX_DOUBLE, &s.gap, .help = "smallest surface gap between swimmers, bead radii",
       .min = 0, .bounds = EX_GE_MIN},
      {"spread", EX_DOUBLE, &s.spread, .help = "largest tilt of an axis from x, radians", .min = 0,
       .max = M_PI, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"order", EX_INT, &r.pp.order, .help = "clustered path: multipole order", .min = 0,
       .max = 12, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"theta", EX_DOUBLE, &r.pp.theta, .help = "clustered path: opening angle", .min = 0,
       .max = 1, .bounds = EX_GE_MIN | EX_LT_MAX},
      {"coupling-tol", EX_DOUBLE, &r.pp.coupling_tol,
       .help = "clustered path: coupling tolerance (0: tol)", .min = 0, .bounds = EX_GE_MIN},
      {"cluster-reach", EX_DOUBLE, &r.pp.cluster_reach, .help = "clustered path: cluster reach",
       .min = 1, .bounds = EX_GE_MIN},
      {"orders", EX_DOUBLES, lists[0], .count = &n[0], .max_count = MAXL, .deflt = "",
       .help = "chart: multipole orders", .min = 0, .max = 12, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"thetas", EX_DOUBLES, lists[1], .count = &n[1], .max_count = MAXL, .deflt = "",
       .help = "chart: opening angles", .min = 0, .max = 1, .bounds = EX_GE_MIN | EX_LT_MAX},
      {"coupling-tols", EX_DOUBLES, lists[2], .count = &n[2], .max_count = MAXL, .deflt = "",
       .help = "chart: coupling tolerances", EX_POSITIVE},
      {"reaches", EX_DOUBLES, lists[3], .count = &n[3], .max_count = MAXL, .deflt = "",
       .help = "chart: cluster reaches", .min = 1, .bounds = EX_GE_MIN},
      {"reference", EX_CHOICE, &tight, .choices = refs, .deflt = "dense",
       .help = "what the clustered runs are compared with: the dense path, or the clustered path "
               "at order 12, theta 0.3, coupling_tol / 10"},
      {"csv", EX_STRING, &csv_path, .arg = "FILE", .help = "rows to FILE (appended)",
       .deflt = "none"},
      EX_OPT_END};
  const ex_cli cli = {"swarm_accuracy",
                      "The clustered path against the dense one on random scenes: mean velocities\n"
                      "and positions after --periods, and the CPU seconds of each.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  for (size_t i = 0; i < n_sw; i++)
    if (swimmers[i] != floor(swimmers[i]))
      return ex_cli_exit(ex_cli_error(&cli, "--swimmers: %g is not a whole number", swimmers[i]));
  for (size_t i = 0; i < n[0]; i++)
    if (lists[0][i] != floor(lists[0][i]))
      return ex_cli_exit(ex_cli_error(&cli, "--orders: %g is not a whole number", lists[0][i]));
  s.seed = (unsigned long long)seed;
  FILE *csv = NULL;
  if (csv_path && !(csv = sc_csv_append(csv_path, header))) return 1;
  printf("# S  field    level   varied        clusters   U_inf   dv/U_inf   dx/a    "
         "cpu_dense cpu_clust status\n");
  totals t = {0, 0, 0, 0};
  const int charting = n[0] + n[1] + n[2] + n[3] > 0;
  for (size_t l = 0; l < n_levels; l++)
    for (size_t f = 0; f < n_fields; f++) {
      double U = 0, ci = 0;
      s.level = (ms_fcm_level)levels[l];
      s.field = (ms_field_kind)fields[f];
      for (size_t i = 0; i < n_sw; i++) {
        s.swimmers = (int)swimmers[i];
        if (charting) {
          chart(csv, &s, &r, (const double(*)[MAXL])lists, n, tight, &t);
          goto done;
        }
        s.seed = (unsigned long long)seed;
        scene(csv, &s, &r, "none", &U, &ci, NULL, tight, &t);
      }
    }
done:
  if (csv) fclose(csv);
  printf("scenes = %d\nfailed = %d\n", t.rows, t.failed);
  printf("worst_dv_over_U_inf = %.3g\nworst_dx_over_a = %.3g\n", t.dv, t.dx);
  /* over part of a period, the period's budgets (tests/test_swarm_accuracy.c):
   * the spheres' displacements within TARGET_DV U_inf T */
  printf("within_targets = %d\n",
         t.failed == 0 && t.dv * fmin(r.periods, 1.0) <= TARGET_DV && t.dx <= TARGET_DX);
  return t.failed ? 1 : 0;
}
