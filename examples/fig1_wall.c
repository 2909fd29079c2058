/* Fig. 1 near a wall (docs/figures/fig1_wall.md): U against Sp for the
 * swimmer of the paper's Fig. 1 (planar field, Mn = 16, h0 = 1.16,
 * R/L = 0.129, N = 15) in the unbounded fluid and above a no-slip wall
 * (MS_FLUID_WALL), the centre of the tethered sphere at heights h/L, the
 * field's plane parallel or perpendicular to the wall; and the isolated
 * speeds of the interaction-study swimmer (Mn = 10, Sp = 3, R = 6a) in the
 * planar and the rotating field at the same heights. Forces + torques
 * level. Each point starts straight along +x at height h and runs period
 * by period until U changes by less than --converge; it also records the
 * drift across the field (y) and towards or away from the wall (z).
 * Writes <out-dir>/fig1_wall.csv and fig1_wall_ratio.csv (U over the
 * unbounded U), prints the latter, and plots fig1_wall.png with
 * docs/figures/fig1_wall.gp. */
#include "plot.h"
#include "support.h"
#include "sweep.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_SP 32
#define MAX_H 8

enum { CASE_FIG1, CASE_PLANAR, CASE_ROTATING, N_CASES };
static const char *const case_names[] = {"fig1", "planar", "rotating"};
/* orientation of the field's plane (planar) or of its rotation axis
 * (rotating, always along the wall) */
enum { OR_NONE, OR_PARALLEL, OR_PERPENDICULAR };
static const char *const or_names[] = {"unbounded", "parallel", "perpendicular"};

static const double default_sp[] = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 12.0};
static const double default_h[] = {1.0, 0.5, 0.25, 0.1};

typedef struct plan {
  double sp[MAX_SP], h[MAX_H];
  size_t n_sp, n_h;
  int min_periods, max_periods;
  double converge;
  /* the points, in order: fig1's (unbounded, then each orientation and
   * height) for every Sp, then each isolated case */
  size_t n_points;
} plan;

typedef struct point {
  int kase, orient;
  double h_over_L, Sp; /* h_over_L as asked (0 for the unbounded fluid) */
} point;

static point point_of(const plan *p, size_t i) {
  const size_t per_sp = 1 + 2 * p->n_h, n_fig1 = per_sp * p->n_sp;
  point q = {CASE_FIG1, OR_NONE, 0.0, 3.0};
  if (i < n_fig1) {
    size_t k = i % per_sp;
    q.Sp = p->sp[i / per_sp];
    if (k > 0) {
      q.orient = k <= p->n_h ? OR_PARALLEL : OR_PERPENDICULAR;
      q.h_over_L = p->h[(k - 1) % p->n_h];
    }
    return q;
  }
  i -= n_fig1; /* planar: unbounded + both orientations; rotating: unbounded + one */
  if (i < per_sp) {
    q.kase = CASE_PLANAR;
    if (i > 0) {
      q.orient = i <= p->n_h ? OR_PARALLEL : OR_PERPENDICULAR;
      q.h_over_L = p->h[(i - 1) % p->n_h];
    }
    return q;
  }
  i -= per_sp;
  q.kase = CASE_ROTATING;
  if (i > 0) {
    q.orient = OR_PARALLEL;
    q.h_over_L = p->h[i - 1];
  }
  return q;
}

/* h_run: the starting height actually run; h_last: the sphere's mean height
 * over the last period; vy, vz: the sphere's drift across the field and
 * away from the wall over the last period, in L omega; zmin: the smallest
 * gap between a particle and the wall at the ends of periods, in bead radii */
enum { V_H, V_U, V_VY, V_VZ, V_HLAST, V_ZMIN, V_PERIODS, V_CONVERGED, V_WALL, N_VALUES };
static const char header[] = "case,orientation,h_over_L,Sp,h_run_over_L,U,vy,vz,h_last_over_L,"
                             "zmin_over_a,periods,converged,wall_s,status";

static void point_key(size_t i, char *buf, size_t len, void *user) {
  point q = point_of(user, i);
  snprintf(buf, len, "%s,%s,%.6g,%.6g", case_names[q.kase], or_names[q.orient], q.h_over_L, q.Sp);
}

static const char *status_name(int st) { return ms_status_name((ms_status)st); }

/* The planar field (23) turned into the x-z plane: perpendicular to the wall. */
typedef struct tilted {
  double H0, h0, omega;
} tilted;

static ms_status field_xz(double t, double H[3], void *user) {
  const tilted *f = user;
  H[0] = -f->H0;
  H[1] = 0.0;
  H[2] = -f->H0 * f->h0 * cos(f->omega * t);
  return MS_OK;
}

/* Moves the straight swimmer of ex_sim_create up to height h (the sphere's
 * centre), puts the field in the x-z plane if asked, and restarts the
 * dynamics over the wall. */
static ms_status to_wall(ex_sim *s, const ex_config *c, const point *q, double h, tilted *tf,
                         ms_field **old) {
  *old = NULL;
  if (q->orient == OR_PERPENDICULAR) {
    ms_field_params fp = s->fp;
    *tf = (tilted){fp.H0, fp.h0, fp.omega};
    fp.kind = MS_FIELD_CALLBACK;
    fp.callback = field_xz;
    fp.user = tf;
    ms_field *f;
    ms_status st = ms_field_create(&fp, &f);
    if (st != MS_OK) return st;
    *old = s->field; /* the old stepper borrows it until ex_sim_switch */
    s->field = f;
  }
  const double centre[3] = {0, 0, h}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ms_status st = ms_swimmer_place(s->sw, centre, id);
  if (st != MS_OK) return st;
  ex_config w = *c;
  w.backend = MS_FLUID_WALL;
  st = ex_sim_switch(s, &w);
  s->x_start = 0.0;
  return st;
}

static int point_run(size_t i, double *v, void *user) {
  const plan *p = user;
  point q = point_of(p, i);
  double t0 = ex_now();
  for (int k = 0; k < N_VALUES; k++) v[k] = NAN;
  ex_config c;
  ex_config_default(&c); /* the interaction-study swimmer */
  c.level = MS_FCM_TORQUES;
  if (q.kase == CASE_FIG1) {
    c.Sp = q.Sp;
    c.Mn = 16;
    c.h0 = 1.16;
    c.R_over_L = 0.129;
  }
  if (q.kase == CASE_ROTATING) c.field = MS_FIELD_ROTATING;
  ex_sim s;
  tilted tf;
  ms_field *old = NULL;
  ms_status st = ex_sim_create(&c, &s);
  double h = 0.0;
  if (st == MS_OK && q.orient != OR_NONE) {
    /* 0.1 L is below the sphere's radius for both swimmers: a height that
     * leaves less than a bead radius of gap runs at that gap */
    h = fmax(q.h_over_L * s.L, s.sp.sphere_radius + s.sp.bead_radius);
    st = to_wall(&s, &c, &q, h, &tf, &old);
  }
  v[V_H] = h / s.L;
  if (st == MS_OK) {
    s.quiet = 1;
    double U = NAN, U_prev = NAN, c0[3], c1[3], zmin = INFINITY, *pos = NULL;
    int periods = 0, converged = 0;
    pos = malloc(3 * s.np * sizeof(double));
    if (!pos) st = MS_ERR_NOMEM;
    while (st == MS_OK && periods < p->max_periods && !converged) {
      ms_swimmer_sphere_centre(s.sw, c0);
      st = ex_sim_period(&s, &U);
      if (st != MS_OK) break;
      ms_swimmer_sphere_centre(s.sw, c1);
      ms_swimmer_get_positions(s.sw, pos, 3 * s.np);
      for (size_t k = 0; k < s.np; k++) {
        double a = k + 1 == s.np ? s.sp.sphere_radius : s.sp.bead_radius;
        zmin = fmin(zmin, (pos[3 * k + 2] - a) / s.sp.bead_radius);
      }
      periods++;
      v[V_VY] = (c1[1] - c0[1]) / (s.T * s.L * s.fp.omega);
      v[V_VZ] = (c1[2] - c0[2]) / (s.T * s.L * s.fp.omega);
      v[V_HLAST] = 0.5 * (c0[2] + c1[2]) / s.L;
      converged = periods >= p->min_periods && fabs(U - U_prev) <= p->converge * fabs(U);
      U_prev = U;
    }
    free(pos);
    v[V_U] = U;
    v[V_ZMIN] = q.orient == OR_NONE ? NAN : zmin;
    v[V_PERIODS] = periods;
    v[V_CONVERGED] = converged;
  }
  v[V_WALL] = ex_now() - t0;
  if (st != MS_OK)
    fprintf(stderr, "fig1_wall: %s %s h/L = %g Sp = %g: %s\n", case_names[q.kase],
            or_names[q.orient], q.h_over_L, q.Sp, ms_status_name(st));
  ex_sim_destroy(&s);
  ms_field_destroy(old);
  return (int)st;
}

/* U over the unbounded U at the same Sp, per orientation and height, into
 * <out-dir>/fig1_wall_ratio.csv and on stdout. */
static int report(const plan *p, const ex_sweep *sw, const char *out_dir) {
  double *v = malloc(p->n_points * N_VALUES * sizeof *v);
  int *status = malloc(p->n_points * sizeof *status);
  char path[4200];
  snprintf(path, sizeof path, "%s/fig1_wall_ratio.csv", out_dir);
  FILE *f = NULL;
  int rc = -1;
  if (v && status && ex_sweep_load(sw, v, status) == 0 && (f = fopen(path, "w"))) {
    fprintf(f, "case,orientation,h_over_L,h_run_over_L,Sp,U_over_unbounded,h_last_over_L,vy,vz\n");
    printf("# case orientation h/L(run) Sp U U/U_unbounded h_last/L vy vz\n");
    for (size_t i = 0; i < p->n_points; i++) {
      point q = point_of(p, i);
      if (q.orient == OR_NONE || status[i] != 0) continue;
      for (size_t j = 0; j < p->n_points; j++) {
        point u = point_of(p, j);
        if (u.orient != OR_NONE || u.kase != q.kase || u.Sp != q.Sp || status[j] != 0) continue;
        const double *a = v + i * N_VALUES, *b = v + j * N_VALUES;
        fprintf(f, "%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g\n", case_names[q.kase],
                or_names[q.orient], q.h_over_L, a[V_H], q.Sp, a[V_U] / b[V_U], a[V_HLAST],
                a[V_VY], a[V_VZ]);
        printf("%-8s %-13s %.3f %5g %.6f %.4f %.3f %+.2e %+.2e\n", case_names[q.kase],
               or_names[q.orient], a[V_H], q.Sp, a[V_U], a[V_U] / b[V_U], a[V_HLAST], a[V_VY],
               a[V_VZ]);
      }
    }
    rc = fclose(f) == 0 ? 0 : -1;
  }
  if (rc != 0) fprintf(stderr, "fig1_wall: cannot write %s\n", path);
  free(v);
  free(status);
  return rc;
}

int main(int argc, char **argv) {
  plan p = {0};
  p.n_sp = sizeof default_sp / sizeof default_sp[0];
  memcpy(p.sp, default_sp, sizeof default_sp);
  p.n_h = sizeof default_h / sizeof default_h[0];
  memcpy(p.h, default_h, sizeof default_h);
  p.min_periods = 3;
  p.max_periods = 6; /* the swimmer drifts off its height: U of the first periods */
  p.converge = 1e-4;
  const char *out_dir = "docs/figures", *gp = "docs/figures/fig1_wall.gp";
  int fresh = 0, no_plot = 0;
  ex_sweep sw = {0};
  const ex_opt opts[] = {
      {"jobs", EX_INT, &sw.jobs, .help = "worker processes", .deflt = "online CPUs", .min = 1,
       .max = 256, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"out-dir", EX_STRING, &out_dir, .arg = "DIR",
       .help = "where fig1_wall.csv, fig1_wall_ratio.csv and fig1_wall.png go"},
      {"gp", EX_STRING, &gp, .arg = "FILE", .help = "gnuplot script"},
      {"sp", EX_DOUBLES, p.sp, .count = &p.n_sp, .max_count = MAX_SP, .distinct = 1,
       .help = "sperm numbers of the Fig. 1 curves", .deflt = "11 values from 1 to 12",
       EX_POSITIVE},
      {"heights", EX_DOUBLES, p.h, .count = &p.n_h, .max_count = MAX_H, .distinct = 1,
       .help = "heights h/L of the sphere's centre", .deflt = "1,0.5,0.25,0.1", EX_POSITIVE},
      {"periods", EX_INT, &p.max_periods, .help = "largest number of periods per point",
       .min = 3, .bounds = EX_GE_MIN},
      {"converge", EX_DOUBLE, &p.converge,
       .help = "relative change of U per period that ends a point", EX_POSITIVE},
      {"retry-failed", EX_FLAG, &sw.retry_failed, .help = "run again points recorded as failed"},
      {"fresh", EX_FLAG, &fresh, .help = "discard earlier results in DIR first"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      {"quiet", EX_FLAG, &sw.quiet, .help = "no progress on stderr"},
      EX_OPT_END};
  const ex_cli cli = {
      "fig1_wall",
      "Fig. 1 (Mn = 16, h0 = 1.16, R/L = 0.129, N = 15) and the isolated speeds of the\n"
      "Mn = 10, Sp = 3 swimmer, unbounded and above a no-slip wall at heights h/L,\n"
      "field plane parallel and perpendicular to the wall; forces + torques level.",
      opts,
      "Interrupted runs resume when run again with the same --out-dir. A height that\n"
      "leaves the sphere less than one bead radius above the wall runs at that radius."};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return ex_cli_exit(r);
  p.n_points = (1 + 2 * p.n_h) * (p.n_sp + 1) + 1 + p.n_h;
  if (mkdir(out_dir, 0755) != 0 && errno != EEXIST) {
    fprintf(stderr, "fig1_wall: cannot create %s: %s\n", out_dir, strerror(errno));
    return 1;
  }
  char csv[4096], part[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/fig1_wall.csv", out_dir) >= sizeof csv) {
    fprintf(stderr, "fig1_wall: --out-dir too long\n");
    return 2;
  }
  snprintf(part, sizeof part, "%s.part", csv);
  if (fresh) {
    unlink(csv);
    unlink(part);
  }
  sw.n_points = p.n_points;
  sw.n_values = N_VALUES;
  sw.header = header;
  sw.csv_path = csv;
  sw.key = point_key;
  sw.run = point_run;
  sw.status_name = status_name;
  sw.user = &p;
  ex_sweep_summary sum;
  int rc = ex_sweep_execute(&sw, &sum);
  if (rc == EX_SWEEP_INTERRUPTED) return 130;
  if (rc != EX_SWEEP_DONE) return 1;
  if (report(&p, &sw, out_dir) != 0) return 1;
  printf("points = %zu\nfailed = %zu\nwall_s = %.1f\ncsv = %s\n", sum.total, sum.failed,
         sum.wall_s, csv);
  const ex_plot_var vars[] = {{"dir", out_dir, 0}, {NULL, NULL, 0}};
  if (!no_plot && ex_plot("fig1_wall", gp, vars) != 0) return 1;
  return 0;
}
