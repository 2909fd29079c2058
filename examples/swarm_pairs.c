/* The pairs of Figs. 2, 4, 5, 7 and 8 (pair.h) on the clustered path
 * (MS_PATH_CLUSTERS, default parameters, forced: two swimmers take the dense
 * path by themselves) against the dense coupled path, at every separation
 * the figure programs use (pair_default_separations), near contact
 * included, nothing changed between separations. Per point the
 * interaction velocities: side by side the repulsion U_par and, in the
 * rotating field, the precession U_perp; one behind the other the speed
 * difference U_rear - U_front; with each path's value and the relative
 * deviation of the clustered one. Rows to --csv; key = value lines. */
#include "pair.h"
#include "pair_sweep.h"
#include "swarm_compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The figures' pair sets: layout, field, magnetic coupling between swimmers. */
typedef struct pair_set {
  int fig; /* index in figs[] */
  pair_layout layout;
  ms_field_kind field;
  int coupling;
} pair_set;

static const ex_choice figs[] = {{"fig2", 0}, {"fig4", 1}, {"fig7", 2}, {"fig8", 3}, {NULL, 0}};
static const pair_set sets[] = {{0, PAIR_SIDE, MS_FIELD_PLANAR, 1},
                                {1, PAIR_SIDE, MS_FIELD_ROTATING, 1},
                                {2, PAIR_CONSECUTIVE, MS_FIELD_PLANAR, 1},
                                {2, PAIR_CONSECUTIVE, MS_FIELD_ROTATING, 1},
                                {3, PAIR_SIDE, MS_FIELD_PLANAR, 0},
                                {3, PAIR_CONSECUTIVE, MS_FIELD_PLANAR, 0}};
#define NSETS (sizeof sets / sizeof sets[0])

static const char header[] = "fig,layout,field,coupling,level,tol,pre_periods,window,sep0,sep_mid,"
                             "clusters,quantity,dense,clustered,rel_dev,cpu_dense_s,cpu_clusters_s,status";

typedef struct totals {
  double worst;
  int points, failed;
} totals;

/* One pair on one path; its CPU seconds. */
static ms_status run_on(pair_config *c, ms_stepper_path path, const pair_isolated *iso,
                        const pair_point *p, pair_result *r, double *cpu) {
  c->path = path;
  const double c0 = ex_cpu();
  ms_status st = pair_run(c, iso, p, r);
  *cpu = ex_cpu() - c0;
  return st;
}

static void emit(FILE *csv, const pair_set *s, const pair_config *c, const pair_point *p,
                 double sep_mid, size_t ncl, const char *q, double d, double k, double cd, double ck,
                 ms_status st, totals *t) {
  const double rel = fabs(k - d) / fabs(d);
  if (st == MS_OK) t->worst = fmax(t->worst, rel);
  printf("%-5s %-12s %-9s %-4s %7.2f %3zu  %-7s %12.5e %12.5e %9.2e %8.1f %8.1f  %s\n",
         figs[s->fig].name, pair_layout_name(s->layout), pair_field_name(s->field),
         s->coupling ? "on" : "off", p->sep0, ncl, q, d, k, rel, cd, ck, st == MS_OK ? "ok" : ms_status_name(st));
  fflush(stdout);
  if (csv)
    fprintf(csv, "%s,%s,%s,%s,%s,%g,%d,%d,%g,%.6g,%zu,%s,%.8g,%.8g,%.4g,%.2f,%.2f,%s\n",
            figs[s->fig].name,
            pair_layout_name(s->layout), pair_field_name(s->field), s->coupling ? "on" : "off",
            ex_level_name(c->swimmer.level), c->swimmer.tol, p->pre_periods, p->window, p->sep0,
            sep_mid, ncl, q, d, k, rel, cd, ck, st == MS_OK ? "ok" : ms_status_name(st));
  if (csv) fflush(csv);
}

static void point(FILE *csv, const pair_set *s, pair_config *c, const pair_isolated *iso,
                  pair_point *p, totals *t) {
  pair_result d, k;
  double cd = 0, ck = 0;
  ms_status st = run_on(c, MS_PATH_DENSE, iso, p, &d, &cd);
  if (st == MS_OK) st = run_on(c, MS_PATH_CLUSTERS, iso, p, &k, &ck);
  t->points++;
  if (st != MS_OK) {
    t->failed++;
    emit(csv, s, c, p, NAN, 0, "none", NAN, NAN, cd, ck, st, t);
    return;
  }
  if (s->layout == PAIR_SIDE) {
    emit(csv, s, c, p, d.sep_mid, k.clusters, "U_par", d.U_par, k.U_par, cd, ck, st, t);
    if (s->field == MS_FIELD_ROTATING)
      emit(csv, s, c, p, d.sep_mid, k.clusters, "U_perp", d.U_perp, k.U_perp, cd, ck, st, t);
  } else {
    /* swimmer 0 is the front one */
    emit(csv, s, c, p, d.sep_mid, k.clusters, "U_diff", d.U[1] - d.U[0], k.U[1] - k.U[0], cd, ck,
         st, t);
  }
}

int main(int argc, char **argv) {
  pair_config c;
  pair_config_default(&c);
  c.swimmer.level = MS_FCM_TORQUES;
  pair_point proto;
  pair_point_default(&proto);
  proto.pre_periods = 1;
  proto.window = 2;
  int level = c.swimmer.level, first = 0;
  int which[4] = {0, 1, 2, 3};
  size_t n_which = 4;
  const char *csv_path = NULL;
  const ex_opt opts[] = {
      {"figs", EX_CHOICES, which, .choices = figs, .count = &n_which, .max_count = 4,
       .distinct = 1, .help = "the figures whose pairs are run"},
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM level",
       .deflt = "torques"},
      {"tol", EX_DOUBLE, &c.swimmer.tol, .help = "adaptive step tolerance of both paths",
       EX_POSITIVE},
      {"pre-periods", EX_INT, &proto.pre_periods, .help = "periods before the window", .min = 1,
       .bounds = EX_GE_MIN},
      {"window", EX_INT, &proto.window, .help = "window in periods, even", .min = 2,
       .bounds = EX_GE_MIN, .multiple_of = 2},
      {"first", EX_INT, &first, .help = "only the K nearest separations of each set (0: all)",
       .arg = "K", .min = 0, .bounds = EX_GE_MIN},
      {"csv", EX_STRING, &csv_path, .arg = "FILE", .help = "rows to FILE (appended)",
       .deflt = "none"},
      EX_OPT_END};
  const ex_cli cli = {"swarm_pairs",
                      "The pairs of Figs. 2-8 on the clustered path against the dense one: the\n"
                      "interaction velocities at every separation of the figures.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  c.swimmer.level = (ms_fcm_level)level;
  FILE *csv = NULL;
  if (csv_path && !(csv = sc_csv_append(csv_path, header))) return 1;
  pair_isolated iso[2];
  int have[2] = {0, 0};
  totals t = {0, 0, 0};
  printf("# fig  layout       field     mag  sep0 clusters quantity    dense    clustered  "
         "rel_dev cpu_d_s cpu_c_s status\n");
  for (size_t i = 0; i < NSETS; i++) {
    const pair_set *s = &sets[i];
    int wanted = 0;
    for (size_t w = 0; w < n_which; w++) wanted |= which[w] == s->fig;
    if (!wanted) continue;
    const int f = s->field == MS_FIELD_ROTATING;
    if (!have[f]) {
      c.path = MS_PATH_DENSE;
      if (pair_isolated_run(&c, s->field, &iso[f]) != MS_OK) return 1;
      have[f] = 1;
      printf("U_inf_%s = %.7g\n", pair_field_name(s->field), iso[f].U_inf);
    }
    double sep[32];
    size_t n = pair_default_separations(&c, s->layout, s->field, sep, 32);
    if (first > 0 && (size_t)first < n) n = (size_t)first;
    for (size_t j = 0; j < n; j++) {
      pair_point p = proto;
      p.layout = s->layout;
      p.coupling = s->coupling;
      p.sep0 = sep[j];
      point(csv, s, &c, &iso[f], &p, &t);
    }
  }
  for (int f = 0; f < 2; f++)
    if (have[f]) pair_isolated_free(&iso[f]);
  if (csv) fclose(csv);
  printf("points = %d\nfailed = %d\nworst_rel_dev = %.3g\nwithin_1pct = %d\n", t.points, t.failed,
         t.worst, t.failed == 0 && t.worst <= 0.01);
  return t.failed ? 1 : 0;
}
