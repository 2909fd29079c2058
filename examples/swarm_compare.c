/* Random scenes run by either stepping path; see swarm_compare.h. */
#include "swarm_compare.h"

#include "clock.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI /* not in strict C11 */
#define M_PI 3.14159265358979323846
#endif

void sc_scene_default(sc_scene *s) {
  *s = (sc_scene){.swimmers = 4,
                  .field = MS_FIELD_PLANAR,
                  .level = MS_FCM_TORQUES,
                  .seed = 1,
                  .spacing = 1.5,
                  .gap = 4.0,
                  .spread = 0.3};
}

void sc_run_default(sc_run *r) {
  r->periods = 1.0;
  /* a tenth of the stepper's default: each path's own time error (it steps
   * at its own sizes) stays below the coupling error under test */
  r->tol = 3e-6;
  ms_path_params_default(&r->pp);
}

void sc_out_free(sc_out *o) {
  free(o->x0);
  free(o->x1);
  o->x0 = o->x1 = NULL;
}

static double uniform(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

/* A right-handed frame whose first row is tilted from x by tilt towards
 * azimuth phi (about x), turned by roll about that row. */
static void random_frame(double tilt, double phi, double roll, double f[9]) {
  const double e1[3] = {cos(tilt), sin(tilt) * cos(phi), sin(tilt) * sin(phi)};
  double h[3] = {0, 0, 1};
  if (fabs(e1[2]) > 0.9) h[1] = 1, h[2] = 0;
  const double d = h[0] * e1[0] + h[1] * e1[1] + h[2] * e1[2];
  double u[3] = {h[0] - d * e1[0], h[1] - d * e1[1], h[2] - d * e1[2]};
  const double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (int k = 0; k < 3; k++) u[k] /= n;
  const double w[3] = {e1[1] * u[2] - e1[2] * u[1], e1[2] * u[0] - e1[0] * u[2],
                       e1[0] * u[1] - e1[1] * u[0]};
  for (int k = 0; k < 3; k++) {
    f[k] = e1[k];
    f[3 + k] = cos(roll) * u[k] + sin(roll) * w[k];
  }
  f[6] = f[1] * f[5] - f[2] * f[4];
  f[7] = f[2] * f[3] - f[0] * f[5];
  f[8] = f[0] * f[4] - f[1] * f[3];
}

/* The smallest surface gap between the particles xs of a new swimmer and
 * those of the k swimmers in xa (np particles each, the last the sphere). */
static double gap_to(const double *xs, const double *xa, int k, size_t np, double a, double R) {
  double g = INFINITY;
  for (int j = 0; j < k; j++)
    for (size_t p = 0; p < np; p++)
      for (size_t q = 0; q < np; q++) {
        const double *x = xs + 3 * p, *y = xa + 3 * (np * (size_t)j + q);
        const double r = sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                              (x[2] - y[2]) * (x[2] - y[2]));
        g = fmin(g, r - (p + 1 == np ? R : a) - (q + 1 == np ? R : a));
      }
  return g;
}

typedef struct built {
  ms_swimmer **sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  int n;
} built;

static void built_free(built *b) {
  ms_stepper_destroy(b->st);
  ms_fluid_destroy(b->fluid);
  for (int k = 0; b->sw && k < b->n; k++) ms_swimmer_destroy(b->sw[k]);
  free(b->sw);
  ms_field_destroy(b->field);
  *b = (built){0};
}

static const char *level_name(ms_fcm_level l) {
  return l == MS_FCM_FORCES ? "forces" : l == MS_FCM_TORQUES ? "torques" : "full";
}

/* The scene of s (n swimmers: s->swimmers, or 1 for the isolated one at
 * the origin, straight along x), its fluid and the stepper of path. */
static ms_status build(const sc_scene *s, const sc_run *r, int n, ms_stepper_path path, built *b,
                       sc_out *o) {
  *b = (built){0};
  char what[128], msg[512] = "";
  snprintf(what, sizeof what, "swarm_compare: %d swimmers, %s field, %s, seed %llu", n,
           s->field == MS_FIELD_ROTATING ? "rotating" : "planar", level_name(s->level), s->seed);
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params sp;
  ms_field_params fp;
  double L = 0;
  ms_field_params_default(&fp); /* the fields the numbers do not set */
  ms_status st = ms_dimensionless_to_params(&d, &sp, &fp);
  fp.kind = s->field;
  if (st == MS_OK) st = ms_field_create(&fp, &b->field);
  if (st == MS_OK) st = ms_swimmer_params_derived(&sp, &L, NULL);
  b->sw = calloc((size_t)n, sizeof *b->sw);
  const size_t np = (size_t)sp.n_beads + 1;
  double *x = malloc(3 * np * (size_t)n * sizeof(double));
  if (!b->sw || !x) st = MS_ERR_NOMEM;
  unsigned long long rng = s->seed * 0x9E3779B97F4A7C15ULL + 1;
  const double side = s->spacing * L * cbrt((double)n);
  for (int k = 0; k < n && st == MS_OK; k++) {
    st = ms_swimmer_create(&sp, &b->sw[k]);
    b->n = k + 1;
    int placed = 0;
    for (int attempt = 0; attempt < 10000 && st == MS_OK && !placed; attempt++) {
      double c[3] = {0, 0, 0}, f[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      if (n > 1) {
        for (int e = 0; e < 3; e++) c[e] = (uniform(&rng) - 0.5) * side;
        const double tilt = s->spread * uniform(&rng), phi = 2 * M_PI * uniform(&rng);
        random_frame(tilt, phi, 2 * M_PI * uniform(&rng), f);
      }
      st = ms_swimmer_place(b->sw[k], c, f);
      if (st == MS_OK) st = ms_swimmer_get_positions(b->sw[k], x + 3 * np * (size_t)k, 3 * np);
      if (st != MS_OK) break;
      const double g = gap_to(x + 3 * np * (size_t)k, x, k, np, sp.bead_radius, sp.sphere_radius);
      placed = g >= s->gap * sp.bead_radius;
      if (placed && k > 0) o->min_gap = fmin(o->min_gap, g / sp.bead_radius);
    }
    if (st == MS_OK && !placed) {
      fprintf(stderr, "%s: no room for swimmer %d in 10000 draws (spacing too small?)\n", what, k);
      st = MS_ERR_INVALID;
    }
  }
  o->np = np;
  o->a = sp.bead_radius;
  o->T = ms_field_period(b->field);
  o->x0 = x;
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = d.viscosity;
  qp.level = s->level;
  if (st == MS_OK) st = ms_fluid_create_for_swimmers(&qp, b->sw, (size_t)n, &b->fluid);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  p.tol = r->tol;
  ms_path_params pp = r->pp;
  pp.path = path;
  if (st == MS_OK)
    st = ms_stepper_create_path(&p, &pp, b->sw, (size_t)n, b->field, b->fluid, &b->st, msg,
                                sizeof msg);
  if (st != MS_OK) fprintf(stderr, "%s: %s %s\n", what, ms_strerror(st), msg);
  return st;
}

/* Advances b to periods T and stores the end state in o. */
static ms_status run(built *b, const sc_run *r, sc_out *o) {
  const double c0 = ex_cpu();
  ms_status st = ms_stepper_advance(b->st, r->periods * o->T);
  o->cpu_s = ex_cpu() - c0;
  o->t_end = ms_stepper_time(b->st);
  if (st != MS_OK) {
    fprintf(stderr, "swarm_compare: advance: %s\n", ms_stepper_last_error(b->st));
    return st;
  }
  o->clusters = ms_stepper_n_clusters(b->st);
  o->x1 = malloc(3 * o->np * (size_t)b->n * sizeof(double));
  if (!o->x1) return MS_ERR_NOMEM;
  for (int k = 0; k < b->n && st == MS_OK; k++)
    st = ms_swimmer_get_positions(b->sw[k], o->x1 + 3 * o->np * (size_t)k, 3 * o->np);
  return st;
}

ms_status sc_run_path(const sc_scene *s, const sc_run *r, ms_stepper_path path, sc_out *out) {
  *out = (sc_out){.min_gap = INFINITY};
  built b;
  ms_status st = build(s, r, s->swimmers, path, &b, out);
  if (st == MS_OK) st = run(&b, r, out);
  built_free(&b);
  return st;
}

ms_status sc_isolated_speed(const sc_scene *s, const sc_run *r, double *U_inf, double *cpu_s) {
  sc_out o = {.min_gap = INFINITY};
  built b;
  sc_run one = *r;
  one.periods = 1; /* a shorter run's sphere mostly swings with the beat */
  ms_status st = build(s, &one, 1, MS_PATH_DENSE, &b, &o);
  if (st == MS_OK) st = run(&b, &one, &o);
  built_free(&b);
  *U_inf = NAN;
  *cpu_s = o.cpu_s;
  if (st == MS_OK) {
    const double *a = o.x0 + 3 * (o.np - 1), *c = o.x1 + 3 * (o.np - 1);
    *U_inf = sqrt((c[0] - a[0]) * (c[0] - a[0]) + (c[1] - a[1]) * (c[1] - a[1]) +
                  (c[2] - a[2]) * (c[2] - a[2])) /
             o.t_end;
  }
  sc_out_free(&o);
  return st;
}

void sc_deviation(const sc_out *a, const sc_out *b, int swimmers, double U, double *dv,
                  double *dx) {
  *dv = *dx = NAN;
  if (!a->x1 || !b->x1 || !(a->t_end > 0)) return;
  double v = 0, x = 0;
  const size_t np = a->np;
  for (size_t i = 0; i < np * (size_t)swimmers; i++) {
    double e2 = 0;
    for (int e = 0; e < 3; e++) {
      const double q = a->x1[3 * i + e] - b->x1[3 * i + e];
      e2 += q * q;
    }
    x = fmax(x, sqrt(e2) / a->a);
    /* the sphere, last of each swimmer: both runs start from the same
     * state, so the difference of the mean velocities is that of the ends */
    if (i % np == np - 1) v = fmax(v, sqrt(e2));
  }
  *dv = v / (a->t_end * U);
  *dx = x;
}

FILE *sc_csv_append(const char *path, const char *header) {
  FILE *probe = fopen(path, "r");
  const int fresh = !probe || fgetc(probe) == EOF;
  if (probe) fclose(probe);
  FILE *f = fopen(path, "a");
  if (!f) {
    perror(path);
    return NULL;
  }
  if (fresh) fprintf(f, "%s\n", header);
  return f;
}
