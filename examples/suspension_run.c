/* The suspension's run: the scene beside an isolated swimmer, the samples
 * of every period, the per-period CSV, snapshots, checkpoints; see
 * suspension.h. */
#include "suspension.h"
#include "threads.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct scene {
  size_t ns, np;          /* swimmers; particles of one swimmer */
  ms_swimmer **sw;        /* ns swimmers, then the isolated one at index ns */
  ms_field *field;
  ms_fluid *fluid, *iso_fluid;
  ms_stepper *st, *iso_st;
  ms_trajectory *traj;
  ms_swimmer_params sp;
  ms_field_params fp;
  double L, T, omega, box; /* box: periodic side (a), 0 unbounded */
  double *radii, *along;   /* np: the template (suspension.h) */
  double reach;            /* half the contour from the free end to the sphere */
  double *pos;             /* 3 np: one swimmer's positions */
  double *ends;            /* 6 (ns + 1): free end and sphere centre of each swimmer */
  double *mid;             /* 3 ns: midpoints */
  double *all;             /* 3 np ns: every particle (gaps, snapshots) */
  int K;                   /* samples per period */
  double *tk;              /* K sample times */
  double *d;               /* 3 K (ns + 1): free end minus sphere at each sample */
  double *c0;              /* 3 (ns + 1): sphere centres at the period's start */
  double *axis0;           /* 3 ns: the axes at the start */
  /* per swimmer, per period (index ns: the isolated one) */
  double *bbar, *U, *drift, *amp, *phase, *ratio, *dphi, *work;
  double polar0, nematic0;
} scene;

static void scene_free(scene *s) {
  ms_trajectory_destroy(s->traj);
  ms_stepper_destroy(s->st);
  ms_stepper_destroy(s->iso_st);
  ms_fluid_destroy(s->fluid);
  ms_fluid_destroy(s->iso_fluid);
  ms_field_destroy(s->field);
  if (s->sw)
    for (size_t i = 0; i <= s->ns; i++) ms_swimmer_destroy(s->sw[i]);
  free(s->sw);
  double *bufs[] = {s->radii, s->along, s->pos,  s->ends,  s->mid,   s->all,   s->tk,
                    s->d,     s->c0,    s->axis0, s->bbar, s->U,     s->drift, s->amp,
                    s->phase, s->ratio, s->dphi, s->work};
  for (size_t k = 0; k < sizeof bufs / sizeof bufs[0]; k++) free(bufs[k]);
  *s = (scene){0};
}

static int fail(const char *what, ms_status st, const char *detail) {
  fprintf(stderr, "suspension: %s: %s%s%s\n", what, ms_strerror(st), detail[0] ? ": " : "",
          detail);
  return 1;
}

static int alloc_all(scene *s) {
  const size_t ns = s->ns, np = s->np, K = (size_t)s->K;
  struct {
    double **p;
    size_t n;
  } a[] = {{&s->radii, np},          {&s->along, np},         {&s->pos, 3 * np},
           {&s->ends, 6 * (ns + 1)}, {&s->mid, 3 * ns},       {&s->all, 3 * np * ns},
           {&s->tk, K},              {&s->d, 3 * K * (ns + 1)}, {&s->c0, 3 * (ns + 1)},
           {&s->axis0, 3 * ns},      {&s->bbar, 3 * (ns + 1)}, {&s->U, ns + 1},
           {&s->drift, ns + 1},      {&s->amp, ns + 1},       {&s->phase, ns + 1},
           {&s->ratio, ns + 1},      {&s->dphi, ns + 1},      {&s->work, 2 * K + 6 * ns + 1}};
  for (size_t k = 0; k < sizeof a / sizeof a[0]; k++)
    if (!(*a[k].p = calloc(a[k].n, sizeof(double)))) return 1;
  s->sw = calloc(ns + 1, sizeof *s->sw);
  return s->sw == NULL;
}

/* The swimmers placed, the field, both fluids and both steppers. */
static int scene_create(const susp_options *o, scene *s) {
  const ex_config *c = &o->c;
  *s = (scene){.ns = o->layout.n, .K = o->samples};
  char msg[512] = "";
  ms_status st = ex_config_params(c, &s->sp, &s->fp, &s->L);
  if (st != MS_OK) return fail("parameters", st, "");
  s->np = (size_t)s->sp.n_beads + 1;
  s->omega = s->fp.omega;
  if (alloc_all(s)) return fail("memory", MS_ERR_NOMEM, "");
  for (size_t i = 0; i <= s->ns; i++) {
    st = ms_swimmer_create(&s->sp, &s->sw[i]);
    if (st != MS_OK) return fail("swimmer", st, "");
  }
  /* the template: the isolated swimmer straight along -x, sphere at 0 */
  const double origin[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ms_swimmer *iso = s->sw[s->ns];
  ms_swimmer_place(iso, origin, id);
  ms_swimmer_get_positions(iso, s->pos, 3 * s->np);
  const double mx = 0.5 * (s->pos[0] + s->pos[3 * (s->np - 1)]);
  for (size_t k = 0; k < s->np; k++) {
    s->along[k] = -(s->pos[3 * k] - mx);
    s->radii[k] = k + 1 == s->np ? s->sp.sphere_radius : s->sp.bead_radius;
  }
  /* the contour from the free end to the sphere's centre, and a margin for
   * the links' length tolerance (1e-3 of l, stepper.h) */
  s->reach = 0.5 * fabs(s->along[0] - s->along[s->np - 1]) * (1 + 1e-3);
  susp_draw_axes(&o->layout, s->axis0);
  st = ms_field_create(&s->fp, &s->field);
  if (st != MS_OK) return fail("field", st, "");
  s->T = ms_field_period(s->field);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = c->level;
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = c->tol;
  tp.magnetic_cross_coupling = o->coupling;
  const size_t nsamp = susp_check_samples(o->check_periods);
  double *x = malloc(3 * s->np * nsamp * s->ns * sizeof(double));
  double *times = malloc(nsamp * sizeof(double));
  if (!x || !times) {
    free(x);
    free(times);
    return fail("memory", MS_ERR_NOMEM, "");
  }
  susp_check_times(s->T, o->check_periods, times);
  int bad = susp_lone_paths(&s->sp, s->field, &qp, &tp, s->along, s->axis0, s->ns,
                            o->layout.spread == 0, times, nsamp, o->quiet, x);
  free(times);
  if (bad) {
    free(x);
    return 1;
  }
  const susp_paths paths = {nsamp, s->np, x, s->radii};
  int placed = susp_place(&o->layout, s->L, &paths, s->mid, msg, sizeof msg);
  free(x);
  if (placed != 0) {
    fprintf(stderr, "suspension: %s\n", msg);
    return 1;
  }
  for (size_t i = 0; i < s->ns; i++) {
    double F[9], centre[3];
    const double *b = s->axis0 + 3 * i;
    susp_frame_for_axis(b, F);
    for (int k = 0; k < 3; k++) centre[k] = s->mid[3 * i + k] + s->along[s->np - 1] * b[k];
    st = ms_swimmer_place(s->sw[i], centre, F);
    if (st != MS_OK) return fail("placing a swimmer", st, ms_swimmer_last_error(s->sw[i]));
  }
  susp_order ord;
  susp_order_of(s->axis0, s->ns, &ord);
  s->polar0 = ord.polar;
  s->nematic0 = ord.nematic;
  /* the isolated swimmer is in the unbounded fluid whatever the suspension's */
  st = ms_fluid_create_for_swimmers(&qp, &s->sw[s->ns], 1, &s->iso_fluid);
  if (st != MS_OK) return fail("isolated swimmer's fluid", st, "");
  qp.backend = c->backend;
  if (ex_backend_periodic(c->backend)) {
    s->box = susp_region_size(&o->layout) * s->L;
    qp.box[0] = qp.box[1] = qp.box[2] = s->box;
    qp.grid_tol = c->grid_tol;
    if (ms_fluid_params_check(&qp, msg, sizeof msg) != MS_OK)
      return fail("fluid", MS_ERR_INVALID, msg);
  }
  ex_default_threads_for(s->ns * s->np);
  st = ms_fluid_create_for_swimmers(&qp, s->sw, s->ns, &s->fluid);
  if (st != MS_OK) return fail("fluid", st, "");
  st = ms_stepper_create_ex(&tp, s->sw, s->ns, s->field, s->fluid, &s->st, msg, sizeof msg);
  if (st != MS_OK) return fail("stepper", st, msg);
  st = ms_stepper_create_ex(&tp, &s->sw[s->ns], 1, s->field, s->iso_fluid, &s->iso_st, msg,
                            sizeof msg);
  if (st != MS_OK) return fail("isolated swimmer's stepper", st, msg);
  return 0;
}

/* The free end and the sphere of every swimmer into s->ends, and (when
 * all = 1) every particle into s->all. */
static void read_ends(scene *s, int all) {
  for (size_t i = 0; i <= s->ns; i++) {
    double *p = all && i < s->ns ? s->all + 3 * s->np * i : s->pos;
    ms_swimmer_get_positions(s->sw[i], p, 3 * s->np);
    memcpy(s->ends + 6 * i, p, 3 * sizeof(double));
    memcpy(s->ends + 6 * i + 3, p + 3 * (s->np - 1), 3 * sizeof(double));
    if (i < s->ns)
      for (int k = 0; k < 3; k++) s->mid[3 * i + k] = 0.5 * (p[k] + p[3 * (s->np - 1) + k]);
  }
}

typedef struct progress {
  double last, T;
  int period, quiet;
} progress;

static ms_status show_progress(double t, double t_end, uint64_t steps, void *user) {
  (void)t_end;
  progress *p = user;
  double w = ex_now();
  if (p->quiet || w - p->last < 2) return MS_OK;
  p->last = w;
  fprintf(stderr, "\r  period %d: t = %.3f T, %llu steps   ", p->period, t / p->T,
          (unsigned long long)steps);
  fflush(stderr);
  return MS_OK;
}

/* Both scenes to time t (the suspension through its trajectory writer). */
static int advance_both(scene *s, double t) {
  ms_status st = s->traj ? ms_trajectory_advance(s->traj, t) : ms_stepper_advance(s->st, t);
  if (st != MS_OK) {
    /* the writer's message wraps the stepper's in a buffer of its own, which
     * may cut it: the stepper's is said in full */
    fprintf(stderr, "\nsuspension: stopped at t = %.6g T: %s: %s\n", ms_stepper_time(s->st) / s->T,
            ms_strerror(st), ms_stepper_last_error(s->st));
    if (s->traj) fprintf(stderr, "suspension: trajectory: %s\n", ms_trajectory_last_error(s->traj));
    return 1;
  }
  st = ms_stepper_advance(s->iso_st, t);
  if (st != MS_OK) {
    fprintf(stderr, "\nsuspension: the isolated swimmer stopped at t = %.6g T: %s: %s\n",
            ms_stepper_time(s->iso_st) / s->T, ms_strerror(st), ms_stepper_last_error(s->iso_st));
    return 1;
  }
  return 0;
}

/* Period p (from (p - 1) T to p T): the samples, and each swimmer's mean
 * axis, speed, sideways drift and beat. */
static int run_period(scene *s, int p, int (*advance)(scene *, double)) {
  const size_t ns = s->ns, K = (size_t)s->K;
  const double t0 = (p - 1) * s->T;
  read_ends(s, 0);
  for (size_t i = 0; i <= ns; i++) memcpy(s->c0 + 3 * i, s->ends + 6 * i + 3, 3 * sizeof(double));
  for (size_t k = 0; k < K; k++) {
    s->tk[k] = t0 + (double)k * (s->T / (double)K);
    if (k > 0) {
      if (advance(s, s->tk[k])) return 1;
      read_ends(s, 0);
    }
    for (size_t i = 0; i <= ns; i++)
      for (int a = 0; a < 3; a++)
        s->d[3 * (K * i + k) + a] = s->ends[6 * i + a] - s->ends[6 * i + 3 + a];
  }
  if (advance(s, p * s->T)) return 1;
  read_ends(s, 1);
  const double v = s->T * s->L * s->omega;
  double *dp = s->work, *dq = s->work + K;
  for (size_t i = 0; i <= ns; i++) {
    double b[3] = {0, 0, 0}, n = 0;
    for (size_t k = 0; k < K; k++) {
      const double *dk = s->d + 3 * (K * i + k);
      double len = sqrt(dk[0] * dk[0] + dk[1] * dk[1] + dk[2] * dk[2]);
      for (int a = 0; a < 3; a++) b[a] += dk[a] / len;
    }
    n = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    for (int a = 0; a < 3; a++) b[a] /= n;
    memcpy(s->bbar + 3 * i, b, sizeof b);
    /* the lateral basis (p, q) of frame_for_axis: e1 = -b, p = e2, q = e3 */
    double F[9];
    susp_frame_for_axis(b, F);
    for (size_t k = 0; k < K; k++) {
      const double *dk = s->d + 3 * (K * i + k);
      dp[k] = dk[0] * F[3] + dk[1] * F[4] + dk[2] * F[5];
      dq[k] = dk[0] * F[6] + dk[1] * F[7] + dk[2] * F[8];
    }
    susp_beat(s->fp.kind, dp, dq, s->tk, K, s->omega, &s->amp[i], &s->phase[i]);
    double D[3], along = 0, side = 0;
    for (int a = 0; a < 3; a++) {
      D[a] = s->ends[6 * i + 3 + a] - s->c0[3 * i + a];
      along += D[a] * b[a];
    }
    for (int a = 0; a < 3; a++) side += (D[a] - along * b[a]) * (D[a] - along * b[a]);
    s->U[i] = along / v;
    s->drift[i] = sqrt(side) / v;
  }
  return 0;
}

static void put(FILE *f, double x) {
  if (isfinite(x))
    fprintf(f, ",%.9g", x);
  else
    fputs(",nan", f);
}

static const char *const csv_header =
    "period,t_over_T,U_iso,U_mean,U_std,U_min,U_max,drift_iso,drift_mean,drift_max,"
    "centroid_vx,centroid_vy,centroid_vz,polar,nematic,polar_x,tilt_deg,dpolar,dnematic,"
    "beat_amp_iso,beat_ratio_mean,beat_ratio_std,beat_ratio_min,beat_ratio_max,dphi_mean,"
    "dphi_rms,sync_iso,lock_nb,pairs_nb,lock_all,rg,nn_mean,min_gap,swirl_deg,steps,cpu_s";

/* The structure columns (rg, nn_mean, min_gap) from s->mid and s->all. */
static void structure(const scene *s, double *rg, double *nn, double *gap) {
  const size_t ns = s->ns;
  double c[3] = {0, 0, 0}, r2 = 0, nsum = 0;
  for (size_t i = 0; i < ns; i++)
    for (int a = 0; a < 3; a++) c[a] += s->mid[3 * i + a] / (double)ns;
  for (size_t i = 0; i < ns; i++) {
    double best = INFINITY, d[3];
    for (int a = 0; a < 3; a++) r2 += (s->mid[3 * i + a] - c[a]) * (s->mid[3 * i + a] - c[a]);
    for (size_t j = 0; j < ns; j++) {
      if (j == i) continue;
      susp_separation(s->mid + 3 * i, s->mid + 3 * j, s->box, d);
      best = fmin(best, sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    }
    nsum += best;
  }
  *rg = s->box > 0 ? NAN : sqrt(r2 / (double)ns) / s->L;
  *nn = ns > 1 ? nsum / (double)ns / s->L : NAN;
  *gap = ns > 1 ? susp_min_gap(s->all, ns, s->np, s->radii, s->reach, s->box) : NAN;
}

/* The suspension's turn about the x axis over the period, in degrees
 * (susp_swirl of the spheres' centres; unbounded fluid only). */
static double swirl_deg(const scene *s) {
  if (s->box > 0) return NAN;
  double *x0 = s->work, *x1 = s->work + 3 * s->ns;
  for (size_t i = 0; i < s->ns; i++)
    for (int a = 0; a < 3; a++) {
      x0[3 * i + a] = s->c0[3 * i + a];
      x1[3 * i + a] = s->ends[6 * i + 3 + a];
    }
  return susp_swirl(x0, x1, s->ns) * 180 / M_PI;
}

/* The angle between the mean axis and -x, in degrees. */
static double tilt_deg(const susp_order *o) {
  return acos(fmin(1.0, -o->mean[0] / o->polar)) * 180 / M_PI;
}

/* One CSV row for period p (p = 0: the start, measured quantities NaN). */
static void write_row(FILE *f, const scene *s, const susp_options *o, int p, double cpu,
                      susp_summary *sum) {
  const size_t ns = s->ns;
  double rg, nn, gap;
  structure(s, &rg, &nn, &gap);
  fprintf(f, "%d,%.9g", p, ms_stepper_time(s->st) / s->T);
  if (p == 0) {
    for (int k = 0; k < 11; k++) put(f, NAN);
    put(f, s->polar0);
    put(f, s->nematic0);
    susp_order ord;
    susp_order_of(s->axis0, ns, &ord);
    put(f, -ord.mean[0]);
    put(f, tilt_deg(&ord));
    put(f, 0);
    put(f, 0);
    for (int k = 0; k < 11; k++) put(f, NAN); /* the beat and the locking */
    put(f, rg);
    put(f, nn);
    put(f, gap);
    put(f, NAN);
    fprintf(f, ",0,0\n");
    fflush(f);
    return;
  }
  double Um, Us, Ulo, Uhi, Dm, Ds, Dlo, Dhi, cv[3] = {0, 0, 0};
  susp_stats(s->U, ns, &Um, &Us, &Ulo, &Uhi);
  susp_stats(s->drift, ns, &Dm, &Ds, &Dlo, &Dhi);
  const double v = s->T * s->L * s->omega;
  for (size_t i = 0; i < ns; i++)
    for (int a = 0; a < 3; a++)
      cv[a] += (s->ends[6 * i + 3 + a] - s->c0[3 * i + a]) / (v * (double)ns);
  susp_order ord;
  susp_order_of(s->bbar, ns, &ord);
  double tilt = tilt_deg(&ord);
  double Rm, Rs, Rlo, Rhi, cs = 0, sn = 0;
  for (size_t i = 0; i < ns; i++) {
    s->ratio[i] = s->amp[i] / s->amp[ns];
    s->dphi[i] = susp_wrap_angle(s->phase[i] - s->phase[ns]);
    cs += cos(s->dphi[i]) / (double)ns;
    sn += sin(s->dphi[i]) / (double)ns;
  }
  susp_stats(s->ratio, ns, &Rm, &Rs, &Rlo, &Rhi);
  double mean_dphi = atan2(sn, cs), ss = 0;
  for (size_t i = 0; i < ns; i++) {
    double e = susp_wrap_angle(s->dphi[i] - mean_dphi);
    ss += e * e / (double)ns;
  }
  double lock_nb, lock_all;
  size_t pairs;
  susp_phase_lock(s->phase, s->mid, ns, o->neighbour * s->L, s->box, &lock_nb, &pairs, &lock_all);
  const double vals[] = {s->U[ns], Um,    Us,    Ulo,   Uhi,         s->drift[ns],
                         Dm,       Dhi,   cv[0], cv[1], cv[2],       ord.polar,
                         ord.nematic, -ord.mean[0], tilt, ord.polar - s->polar0,
                         ord.nematic - s->nematic0, s->amp[ns] / s->L, Rm, Rs, Rlo, Rhi,
                         mean_dphi, sqrt(ss), hypot(cs, sn), lock_nb};
  for (size_t k = 0; k < sizeof vals / sizeof vals[0]; k++) put(f, vals[k]);
  fprintf(f, ",%zu", pairs);
  put(f, lock_all);
  put(f, rg);
  put(f, nn);
  put(f, gap);
  put(f, swirl_deg(s));
  fprintf(f, ",%llu,%.3f\n", (unsigned long long)ms_stepper_steps(s->st), cpu);
  fflush(f);
  *sum = (susp_summary){.periods = p,
                        .U_iso = s->U[ns],
                        .U_mean = Um,
                        .U_std = Us,
                        .polar0 = s->polar0,
                        .nematic0 = s->nematic0,
                        .polar = ord.polar,
                        .nematic = ord.nematic,
                        .beat_ratio_mean = Rm,
                        .dphi_rms = sqrt(ss),
                        .lock_nb = lock_nb,
                        .lock_all = lock_all,
                        .min_gap = fmin(sum->min_gap, gap),
                        .cpu_s = sum->cpu_s};
}

/* Every particle of the suspension at period p, one block per swimmer. */
static void write_snapshot(FILE *f, const scene *s, int p) {
  for (size_t i = 0; i < s->ns; i++) {
    for (size_t k = 0; k < s->np; k++) {
      const double *x = s->all + 3 * (s->np * i + k);
      fprintf(f, "%d,%zu,%zu,%.3f,%.3f,%.3f,%g\n", p, i, k, x[0], x[1], x[2], s->radii[k]);
    }
    fputc('\n', f);
  }
  fflush(f);
}

/* Keeps the lines of a file up to the first one whose leading integer (the
 * period) exceeds p; 0 when done or when there is no file. */
static int truncate_after(const char *path, int p) {
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  char tmp[4200], line[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *g = fopen(tmp, "w");
  if (!g) {
    fclose(f);
    return 1;
  }
  while (fgets(line, sizeof line, f)) {
    char *end;
    long k = strtol(line, &end, 10);
    if (end != line && *end == ',' && k > p) break;
    fputs(line, g);
  }
  fclose(f);
  int bad = fclose(g) != 0 || rename(tmp, path) != 0;
  if (bad) fprintf(stderr, "suspension: cannot rewrite %s\n", path);
  return bad;
}

/* The isolated swimmer alone through periods p_from+1..p_to, with the
 * samples' landings of run_period (the catch-up of a resume). */
static int advance_isolated(scene *s, double t) {
  ms_status st = ms_stepper_advance(s->iso_st, t);
  if (st != MS_OK) return fail("isolated swimmer", st, ms_stepper_last_error(s->iso_st));
  return 0;
}

static int iso_catch_up(scene *s, int p_from, int p_to) {
  for (int p = p_from + 1; p <= p_to; p++)
    for (int k = 1; k <= s->K; k++)
      if (advance_isolated(s, k == s->K ? p * s->T : (p - 1) * s->T + k * (s->T / s->K)))
        return 1;
  return 0;
}

/* Restores both steppers; returns the period reached, or -1. */
static int resume(scene *s, const char *ck, const char *ck_iso) {
  ms_status st = ms_stepper_checkpoint_read(s->st, ck);
  if (st != MS_OK) {
    fail(ck, st, ms_stepper_last_error(s->st));
    return -1;
  }
  st = ms_stepper_checkpoint_read(s->iso_st, ck_iso);
  if (st != MS_OK) {
    fail(ck_iso, st, ms_stepper_last_error(s->iso_st));
    return -1;
  }
  double t = ms_stepper_time(s->st), ti = ms_stepper_time(s->iso_st);
  int p = (int)llround(t / s->T), pi = (int)llround(ti / s->T);
  if (fabs(t - p * s->T) > 1e-9 * s->T || fabs(ti - pi * s->T) > 1e-9 * s->T || pi > p) {
    fprintf(stderr, "suspension: %s (t = %.9g T) and %s (t = %.9g T) are not of one run\n", ck,
            t / s->T, ck_iso, ti / s->T);
    return -1;
  }
  /* the suspension's checkpoint is written first: one killed in between
   * leaves the isolated swimmer a period behind */
  if (pi < p && iso_catch_up(s, pi, p)) return -1;
  return p;
}

static int write_checkpoints(scene *s, const char *ck, const char *ck_iso) {
  ms_status st = ms_stepper_checkpoint_write(s->st, ck);
  if (st == MS_OK) st = ms_stepper_checkpoint_write(s->iso_st, ck_iso);
  if (st != MS_OK) return fail("checkpoint", st, ms_stepper_last_error(s->st));
  return 0;
}

/* The trajectory writer on the suspension's stepper; a resumed run's file
 * is named FILE_from<period>, its ending kept. */
static int open_trajectory(const susp_options *o, scene *s, int p0) {
  char path[4200], base[4096];
  int n_base = o->trajectory ? snprintf(base, sizeof base, "%s", o->trajectory)
                             : snprintf(base, sizeof base, "%s.xyz", o->out);
  if (n_base < 0 || (size_t)n_base >= sizeof base) {
    fprintf(stderr, "suspension: the trajectory's file name is too long\n");
    return 1;
  }
  ms_trajectory_params tp;
  ms_trajectory_params_default(&tp);
  tp.formats = ex_output_formats(base);
  tp.interval = s->T / o->frames;
  size_t n = strlen(base);
  const char *end = "";
  if (tp.formats != (MS_TRAJ_XYZ | MS_TRAJ_VTP) && n >= 4) {
    end = o->trajectory ? o->trajectory + n - 4 : ".xyz";
    base[n - 4] = '\0';
  }
  if (p0)
    snprintf(path, sizeof path, "%s_from%d%s", base, p0, end);
  else
    snprintf(path, sizeof path, "%s%s", base, end);
  char msg[512];
  ms_status st = ms_trajectory_create(&tp, s->st, path, &s->traj, msg, sizeof msg);
  if (st != MS_OK) return fail("trajectory", st, msg);
  return 0;
}

int susp_run(const susp_options *o, susp_summary *sum) {
  double cpu0 = ex_cpu();
  *sum = (susp_summary){.min_gap = INFINITY};
  scene s;
  int rc = 1, p0 = 0;
  FILE *csv = NULL, *snap = NULL;
  char path_csv[4200], path_snap[4200], ck[4200], ck_iso[4200];
  snprintf(path_csv, sizeof path_csv, "%s.csv", o->out);
  snprintf(path_snap, sizeof path_snap, "%s_snapshots.csv", o->out);
  snprintf(ck, sizeof ck, "%s.ckpt", o->out);
  snprintf(ck_iso, sizeof ck_iso, "%s_isolated.ckpt", o->out);
  if (scene_create(o, &s)) goto done;
  if (o->resume) {
    if ((p0 = resume(&s, ck, ck_iso)) < 0) goto done;
    /* the snapshot of the last period of a shorter run goes, unless due */
    int keep = o->snapshot_every > 0 && p0 % o->snapshot_every == 0 ? p0 : p0 - 1;
    if (truncate_after(path_csv, p0) || truncate_after(path_snap, keep)) goto done;
    if (!o->quiet) fprintf(stderr, "suspension: resumed at period %d\n", p0);
  }
  csv = fopen(path_csv, p0 ? "a" : "w");
  snap = fopen(path_snap, p0 ? "a" : "w");
  if (!csv || !snap) {
    fprintf(stderr, "suspension: cannot write %s\n", csv ? path_snap : path_csv);
    goto done;
  }
  if (o->frames > 0 && open_trajectory(o, &s, p0)) goto done;
  read_ends(&s, 1);
  if (p0 == 0) {
    fprintf(csv, "%s\n", csv_header);
    write_row(csv, &s, o, 0, 0, sum);
    fprintf(snap, "period,swimmer,particle,x,y,z,radius\n");
    write_snapshot(snap, &s, 0);
  }
  progress prog = {ex_now(), s.T, 0, o->quiet};
  ms_stepper_set_progress(s.st, show_progress, &prog);
  for (int p = p0 + 1; p <= o->periods; p++) {
    double c = ex_cpu();
    prog.period = p;
    if (run_period(&s, p, advance_both)) goto done;
    write_row(csv, &s, o, p, ex_cpu() - c, sum);
    if (p == o->periods || (o->snapshot_every > 0 && p % o->snapshot_every == 0))
      write_snapshot(snap, &s, p);
    if (o->checkpoint && write_checkpoints(&s, ck, ck_iso)) goto done;
    if (!o->quiet)
      fprintf(stderr,
              "\rperiod %d/%d: U = %.6f +- %.6f (isolated %.6f), polar %.4f, nematic %.4f, "
              "beat %.4f, lock %.4f, %.1f s\n",
              p, o->periods, sum->U_mean, sum->U_std, sum->U_iso, sum->polar, sum->nematic,
              sum->beat_ratio_mean, sum->lock_nb, ex_cpu() - c);
  }
  if (p0 >= o->periods && !o->quiet)
    fprintf(stderr, "suspension: the checkpoint is at period %d already\n", p0);
  rc = 0;
done:
  if (csv && fclose(csv) != 0) rc = 1;
  if (snap && fclose(snap) != 0) rc = 1;
  sum->cpu_s = ex_cpu() - cpu0;
  scene_free(&s);
  return rc;
}
