/* Two comoving swimmers; see pair.h. */
#include "pair.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void pair_config_default(pair_config *c) {
  *c = (pair_config){.level = MS_FCM_FULL,
                     .Mn = 10,
                     .Sp = 3,
                     .h0 = 1,
                     .N = 15,
                     .R = 6,
                     .tol = 3e-5,
                     .iso_min_periods = 4,
                     .iso_max_periods = 12,
                     .iso_converge = 1e-4,
                     .iso_samples = 200};
}

void pair_point_default(pair_point *p) {
  *p = (pair_point){.layout = PAIR_SIDE,
                    .coupling = 1,
                    .sep0 = 20,
                    .straight = 1,
                    .pre_periods = 3,
                    .window = 4,
                    .trace = NULL};
}

const char *pair_field_name(ms_field_kind f) { return f == MS_FIELD_ROTATING ? "rotating" : "planar"; }

const char *pair_layout_name(pair_layout l) { return l == PAIR_CONSECUTIVE ? "consecutive" : "side"; }

static const char *const level_names[] = {"", "forces", "torques", "full"};

static void ex_config_from(const pair_config *c, ms_field_kind field, ex_config *e) {
  ex_config_default(e);
  e->field = field;
  e->level = c->level;
  e->Mn = c->Mn;
  e->Sp = c->Sp;
  e->h0 = c->h0;
  e->N = c->N;
  e->R = c->R;
  e->R_over_L = 0;
  e->dt = 0;
  e->tol = c->tol;
}

/* ---------------------------------------------------------------------- */
/* The isolated swimmer                                                    */

void pair_isolated_free(pair_isolated *iso) {
  free(iso->pos);
  free(iso->axes);
  iso->pos = iso->axes = NULL;
}

ms_status pair_isolated_run(const pair_config *c, ms_field_kind field, pair_isolated *iso) {
  *iso = (pair_isolated){0};
  double w0 = ex_now();
  ex_config ec;
  ex_config_from(c, field, &ec);
  ex_sim s;
  ms_status st = ex_sim_create(&ec, &s);
  if (st != MS_OK) {
    ex_sim_destroy(&s);
    return st;
  }
  s.quiet = 1;
  const size_t np = s.np;
  double *force = malloc(3 * np * sizeof(double)), *torque = malloc(3 * np * sizeof(double));
  double *S = malloc(9 * np * sizeof(double)), *pos = malloc(3 * np * sizeof(double));
  double *axes = malloc(9 * np * sizeof(double));
  if (!force || !torque || !S || !pos || !axes) {
    st = MS_ERR_NOMEM;
    goto done;
  }
  double U, U_prev;
  int periods, converged;
  st = ex_sim_converge(&s, c->iso_min_periods, c->iso_max_periods, c->iso_converge, &U, &U_prev,
                       &periods, &converged);
  if (st != MS_OK) goto done;
  if (!converged) {
    fprintf(stderr, "pair: the isolated %s swimmer did not converge to %g in %d periods\n",
            pair_field_name(field), c->iso_converge, periods);
    st = MS_ERR_NOCONV;
    goto done;
  }
  /* One more period at K equally spaced true states (the stepper lands on
   * each): the trapezoid rule is exact for the harmonics of G^T below K. */
  const int K = c->iso_samples;
  const double T = s.T, t_start = ms_stepper_time(s.st);
  double c0[3], c1[3];
  ms_swimmer_sphere_centre(s.sw, c0);
  ms_farfield_mean m = {0};
  for (int k = 0; k <= K && st == MS_OK; k++) {
    double t = k == K ? t_start + T : t_start + k * (T / K);
    if (k > 0) st = ms_stepper_advance(s.st, t);
    ms_evaluation ev = {.force = force, .torque = torque, .stresslet = S};
    double GT[9];
    if (st == MS_OK) st = ms_stepper_evaluate(s.st, &ev, np);
    if (st == MS_OK) st = ms_swimmer_get_positions(s.sw, pos, 3 * np);
    /* (A1) about the tethered sphere, the last particle */
    if (st == MS_OK) st = ms_farfield_total(np, pos, force, torque, S, pos + 3 * (np - 1), GT, NULL);
    if (st == MS_OK) st = ms_farfield_mean_add_trapezoid(&m, t, GT);
  }
  if (st != MS_OK) {
    fprintf(stderr, "pair: isolated %s swimmer, sampling: %s: %s\n", pair_field_name(field),
            ms_strerror(st), ms_stepper_last_error(s.st));
    goto done;
  }
  ms_swimmer_sphere_centre(s.sw, c1);
  double Gbar[9];
  st = ms_farfield_mean_get(&m, Gbar, NULL);
  if (st == MS_OK) st = ms_farfield_split(Gbar, iso->GS, iso->GA, NULL); /* (A2), (A3) */
  if (st == MS_OK) st = ms_swimmer_get_positions(s.sw, pos, 3 * np);
  if (st == MS_OK) st = ms_swimmer_get_axes(s.sw, axes, 9 * np);
  if (st != MS_OK) goto done;
  ms_fluid_params qp;
  ms_fluid_get_params(s.fluid, &qp);
  iso->field = field;
  iso->sp = s.sp;
  iso->fp = s.fp;
  iso->eta = qp.viscosity;
  iso->L = s.L;
  iso->T = T;
  iso->np = np;
  iso->U_inf = -(c1[0] - c0[0]) / (T * s.L * s.fp.omega);
  iso->U_conv = U;
  iso->periods = periods;
  iso->t = ms_stepper_time(s.st);
  iso->pos = pos;
  iso->axes = axes;
  pos = axes = NULL;
  iso->wall_s = ex_now() - w0;
done:
  free(force);
  free(torque);
  free(S);
  free(pos);
  free(axes);
  ex_sim_destroy(&s);
  return st;
}

double pair_pred_repulsion(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_repulsion(iso->GS, iso->eta, s, &v) != MS_OK) return NAN;
  return v / (iso->L * iso->fp.omega);
}

double pair_pred_precession(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_precession(iso->GA, iso->eta, s, &v) != MS_OK) return NAN;
  return -v / (iso->L * iso->fp.omega); /* farfield.h: U_perp = -v / (L omega) */
}

double pair_pred_difference(const pair_isolated *iso, double s) {
  double v;
  if (ms_farfield_consecutive(iso->GS, iso->eta, s, &v) != MS_OK) return NAN;
  /* the rear swimmer (at +d) is moved by v along x, the front one by -v:
   * U_rear - U_front = (-v - v) / (L omega) */
  return -2 * v / (iso->L * iso->fp.omega);
}

/* ---------------------------------------------------------------------- */
/* The pair                                                                */

/* Accumulated along accepted states by the progress callback. */
typedef struct track {
  double t;            /* time of the state */
  double c[2][3];      /* sphere centres now */
  double theta;        /* unwrapped angle of r in the yz plane */
  double arc;          /* sum of h dtheta (trapezoid in h) */
  double away[2], tan[2]; /* each swimmer's displacement along e and along x x e */
} track;

typedef struct tracker {
  ms_swimmer *sw[2];
  size_t np;
  double *pos[2];     /* 3 np each */
  double radius_bead, radius_sphere;
  track now;
  track last_period; /* the state at the last whole field period */
  track *log;        /* every accepted state of the window, when logging */
  size_t nlog, caplog;
  int logging;
  double min_gap;
  ms_status err;
} tracker;

static double dist3(const double a[3], const double b[3]) {
  double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

static double sep_of(const track *a) { return dist3(a->c[0], a->c[1]); }

static void tracker_log(tracker *k) {
  if (k->nlog == k->caplog) {
    size_t cap = k->caplog ? 2 * k->caplog : 4096;
    track *t = realloc(k->log, cap * sizeof *t);
    if (!t) {
      k->err = MS_ERR_NOMEM;
      return;
    }
    k->log = t;
    k->caplog = cap;
  }
  k->log[k->nlog++] = k->now;
}

static void tracker_gap(tracker *k) {
  for (int s = 0; s < 2; s++)
    if (ms_swimmer_get_positions(k->sw[s], k->pos[s], 3 * k->np) != MS_OK) k->err = MS_ERR_STATE;
  const size_t n = k->np;
  for (size_t i = 0; i < n; i++) {
    double ri = i + 1 == n ? k->radius_sphere : k->radius_bead;
    for (size_t j = 0; j < n; j++) {
      double rj = j + 1 == n ? k->radius_sphere : k->radius_bead;
      double g = dist3(k->pos[0] + 3 * i, k->pos[1] + 3 * j) - ri - rj;
      if (g < k->min_gap) k->min_gap = g;
    }
  }
}

static void tracker_start(tracker *k) {
  for (int s = 0; s < 2; s++) ms_swimmer_sphere_centre(k->sw[s], k->now.c[s]);
  const double *a = k->now.c[0], *b = k->now.c[1];
  k->now.theta = atan2(b[2] - a[2], b[1] - a[1]);
  k->now.arc = 0;
  k->now.away[0] = k->now.away[1] = k->now.tan[0] = k->now.tan[1] = 0;
  k->min_gap = INFINITY;
  k->err = MS_OK;
  tracker_gap(k);
}

/* One accepted step: the increments of theta, h dtheta and each swimmer's
 * displacement, resolved along the separation at the middle of the step. */
static void tracker_step(tracker *k) {
  double c[2][3], r0[3], r1[3];
  for (int s = 0; s < 2; s++) ms_swimmer_sphere_centre(k->sw[s], c[s]);
  for (int i = 0; i < 3; i++) {
    r0[i] = k->now.c[1][i] - k->now.c[0][i];
    r1[i] = c[1][i] - c[0][i];
  }
  double h0 = sqrt(r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2]);
  double h1 = sqrt(r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2]);
  double dth = atan2(r1[2], r1[1]) - atan2(r0[2], r0[1]);
  while (dth > M_PI) dth -= 2 * M_PI;
  while (dth <= -M_PI) dth += 2 * M_PI;
  k->now.theta += dth;
  k->now.arc += 0.5 * (h0 + h1) * dth;
  double e[3] = {r0[0] + r1[0], r0[1] + r1[1], r0[2] + r1[2]};
  double ne = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  double tau[3] = {0, -e[2], e[1]}; /* x x e: the direction of increasing theta */
  double nt = sqrt(tau[1] * tau[1] + tau[2] * tau[2]);
  for (int s = 0; s < 2; s++) {
    double d[3] = {c[s][0] - k->now.c[s][0], c[s][1] - k->now.c[s][1], c[s][2] - k->now.c[s][2]};
    double sgn = s == 1 ? 1.0 : -1.0; /* away from the other swimmer; theta grows */
    if (ne > 0) k->now.away[s] += sgn * (d[0] * e[0] + d[1] * e[1] + d[2] * e[2]) / ne;
    if (nt > 0) k->now.tan[s] += sgn * (d[1] * tau[1] + d[2] * tau[2]) / nt;
    memcpy(k->now.c[s], c[s], sizeof c[s]);
  }
  tracker_gap(k);
}

static ms_status on_step(double t, double t_end, uint64_t steps, void *user) {
  (void)t_end;
  (void)steps;
  tracker *k = user;
  tracker_step(k);
  k->now.t = t;
  if (k->logging) tracker_log(k);
  return MS_OK;
}


typedef struct pair_scene {
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  tracker k;
  double L, T, omega;
  double t_start;
  int relative; /* in a window of relative periods: trace those, not field periods */
} pair_scene;

static void scene_free(pair_scene *p) {
  ms_stepper_destroy(p->st);
  ms_fluid_destroy(p->fluid);
  ms_field_destroy(p->field);
  ms_swimmer_destroy(p->sw[0]);
  ms_swimmer_destroy(p->sw[1]);
  free(p->k.pos[0]);
  free(p->k.pos[1]);
  free(p->k.log);
  *p = (pair_scene){0};
}

static const char *point_text(const pair_isolated *iso, const pair_point *p, char *buf,
                              size_t len) {
  snprintf(buf, len, "%s %s, coupling %s, sep %g", pair_layout_name(p->layout),
           pair_field_name(iso->field), p->coupling ? "on" : "off", p->sep0);
  return buf;
}

/* Builds the two swimmers, each placed with ms_swimmer_place at its sphere
 * centre (and, for a warm start, moved onto the isolated orbit, translated),
 * the field, the fluid and the stepper. */
static ms_status scene_make(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                            pair_scene *ps) {
  *ps = (pair_scene){0};
  char what[160], msg[256] = "";
  point_text(iso, p, what, sizeof what);
  ps->L = iso->L;
  ps->T = iso->T;
  ps->omega = iso->fp.omega;
  const double half = 0.5 * p->sep0;
  double centre[2][3] = {{0, 0, 0}, {0, 0, 0}};
  int axis = p->layout == PAIR_SIDE ? 2 : 0;
  centre[0][axis] = -half; /* lower z, or the front (smaller x) */
  centre[1][axis] = half;
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const size_t np = iso->np;
  double *buf = malloc(3 * np * sizeof(double));
  ms_status st = buf ? MS_OK : MS_ERR_NOMEM;
  for (int s = 0; s < 2 && st == MS_OK; s++) {
    st = ms_swimmer_create(&iso->sp, &ps->sw[s]);
    if (st == MS_OK) st = ms_swimmer_place(ps->sw[s], centre[s], id);
    if (st == MS_OK && !p->straight) {
      const double *ci = iso->pos + 3 * (np - 1);
      for (size_t i = 0; i < np; i++)
        for (int d = 0; d < 3; d++) buf[3 * i + d] = iso->pos[3 * i + d] - ci[d] + centre[s][d];
      st = ms_swimmer_set_positions(ps->sw[s], buf, 3 * np);
      if (st == MS_OK) st = ms_swimmer_set_axes(ps->sw[s], iso->axes, 9 * np);
    }
  }
  free(buf);
  if (st != MS_OK) {
    fprintf(stderr, "pair: %s: swimmers: %s\n", what, ms_strerror(st));
    return st;
  }
  st = ms_field_create(&iso->fp, &ps->field);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.level = c->level;
  qp.viscosity = iso->eta;
  if (st == MS_OK) st = ms_fluid_create_for_swimmers(&qp, ps->sw, 2, &ps->fluid);
  if (st != MS_OK) {
    fprintf(stderr, "pair: %s: field or fluid: %s\n", what, ms_strerror(st));
    return st;
  }
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = c->tol;
  tp.t0 = p->straight ? 0.0 : iso->t;
  tp.magnetic_cross_coupling = p->coupling;
  st = ms_stepper_create(&tp, ps->sw, 2, ps->field, ps->fluid, &ps->st);
  if (st != MS_OK) {
    ms_stepper_params_check(&tp, msg, sizeof msg);
    fprintf(stderr, "pair: %s: stepper: %s%s%s\n", what, ms_strerror(st), msg[0] ? ": " : "", msg);
    return st;
  }
  tracker *k = &ps->k;
  k->sw[0] = ps->sw[0];
  k->sw[1] = ps->sw[1];
  k->np = np;
  k->radius_bead = iso->sp.bead_radius;
  k->radius_sphere = iso->sp.sphere_radius;
  k->pos[0] = malloc(3 * np * sizeof(double));
  k->pos[1] = malloc(3 * np * sizeof(double));
  if (!k->pos[0] || !k->pos[1]) return MS_ERR_NOMEM;
  tracker_start(k);
  k->now.t = tp.t0;
  k->last_period = k->now;
  ps->t_start = tp.t0;
  ms_stepper_set_progress(ps->st, on_step, k);
  return MS_OK;
}

static void window_values(const pair_scene *ps, const track *a, const track *b, double *U,
                          double *U_par, double *U_perp);

static double psi_of(const pair_scene *ps, const track *k);

static void trace_line(pair_scene *ps, const pair_point *p, const pair_isolated *iso) {
  const track *a = &ps->k.last_period, *b = &ps->k.now;
  double U[2], U_par, U_perp;
  window_values(ps, a, b, U, &U_par, &U_perp);
  /* the tails' phase difference: angle in the yz plane of the free end about the sphere */
  double ph[2];
  for (int s = 0; s < 2; s++) {
    const double *q = ps->k.pos[s], *c = q + 3 * (ps->k.np - 1);
    ph[s] = atan2(q[2] - c[2], q[1] - c[1]);
  }
  double dph = remainder(ph[1] - ph[0], 2 * M_PI);
  fprintf(p->trace,
          "trace %s %s %s sep0=%g t/T=%.4f sep=%.4f U0/Uinf=%.5f U1/Uinf=%.5f Upar/Uinf=%.5f "
          "Uperp/Uinf=%.5f theta=%.4f psi=%.4f dx=%.5f dphi=%.5f min_gap=%.3f\n",
          pair_layout_name(p->layout), pair_field_name(iso->field), p->coupling ? "on" : "off",
          p->sep0, ms_stepper_time(ps->st) / ps->T, sep_of(b), U[0] / iso->U_inf,
          U[1] / iso->U_inf, U_par / iso->U_inf, U_perp / iso->U_inf, b->theta, psi_of(ps, b),
          b->c[1][0] - b->c[0][0], dph, ps->k.min_gap);
  fflush(p->trace);
}

/* Advances to time t in pieces that end on every whole field period after
 * the start (the same pieces with or without a trace, so a trace does not
 * change the run). */
static ms_status advance(pair_scene *ps, const pair_isolated *iso, const pair_point *p,
                         double t) {
  ms_status st = MS_OK;
  while (st == MS_OK && ms_stepper_time(ps->st) < t) {
    double now = ms_stepper_time(ps->st);
    double next = ps->t_start + (floor((now - ps->t_start) / ps->T + 1e-9) + 1) * ps->T;
    if (next > t - 1e-9 * ps->T) next = t; /* the target comes first, or with the boundary */
    int boundary = fabs(remainder(next - ps->t_start, ps->T)) < 1e-9 * ps->T;
    st = ms_stepper_advance(ps->st, next);
    if (st == MS_OK && ps->k.err != MS_OK) st = ps->k.err;
    if (st == MS_OK && boundary) {
      if (p->trace && !ps->relative) trace_line(ps, p, iso);
      ps->k.last_period = ps->k.now;
    }
  }
  if (st != MS_OK) {
    char what[160];
    fprintf(stderr, "pair: %s: stopped at t = %.6g: %s: %s\n", point_text(iso, p, what, sizeof what),
            ms_stepper_time(ps->st), ms_strerror(st), ms_stepper_last_error(ps->st));
  }
  return st;
}

/* The pre-run: pre_periods field periods, keeping the state one period
 * before the end for the transient check and the estimate of dtheta/dt. */
static ms_status pre_run(pair_scene *ps, const pair_isolated *iso, const pair_point *p,
                         track *before, double *t_a) {
  double t0 = ms_stepper_time(ps->st);
  *before = ps->k.now;
  for (int q = 1; q <= p->pre_periods; q++) {
    *before = ps->k.now;
    ms_status st = advance(ps, iso, p, t0 + q * ps->T);
    if (st != MS_OK) return st;
  }
  *t_a = ms_stepper_time(ps->st);
  return MS_OK;
}

static void window_values(const pair_scene *ps, const track *a, const track *b, double *U,
                          double *U_par, double *U_perp) {
  const double s = 1.0 / ((b->t - a->t) * ps->L * ps->omega);
  for (int i = 0; i < 2; i++) U[i] = -(b->c[i][0] - a->c[i][0]) * s;
  *U_par = 0.5 * (sep_of(b) - sep_of(a)) * s;
  if (U_perp) *U_perp = 0.5 * (b->arc - a->arc) * s;
}

/* The relative phase omega t - theta: the state seen from the pair repeats
 * when it has advanced by 2 pi. */
static double psi_of(const pair_scene *ps, const track *k) { return ps->omega * k->t - k->theta; }

/* Window means over the logged states i0..i1: sum w dX / sum w dt over the
 * steps, w at each step's midpoint, either 1 (boxcar: the plain difference
 * quotient) or the Hann weight sin^2(pi (t - t_i0) / (t_i1 - t_i0)). The
 * Hann window leaks far less from an oscillation whose amplitude drifts
 * while the separation changes: over k periods a linear drift leaks at
 * order 1/k into a boxcar mean but at order 1/k^3 into a Hann mean. */
typedef struct means {
  double U[2], U_par, U_perp, away[2], tan[2];
} means;

static void log_means(const pair_scene *ps, size_t i0, size_t i1, int hann, means *m) {
  const track *g = ps->k.log;
  const double ta = g[i0].t, D = g[i1].t - ta;
  double sw = 0, x[2] = {0, 0}, sep = 0, arc = 0, away[2] = {0, 0}, tan[2] = {0, 0};
  for (size_t i = i0; i < i1; i++) {
    const track *a = &g[i], *b = &g[i + 1];
    double w = 1;
    if (hann) {
      double u = sin(M_PI * (0.5 * (a->t + b->t) - ta) / D);
      w = u * u;
    }
    sw += w * (b->t - a->t);
    sep += w * (sep_of(b) - sep_of(a));
    arc += w * (b->arc - a->arc);
    for (int s = 0; s < 2; s++) {
      x[s] += w * (b->c[s][0] - a->c[s][0]);
      away[s] += w * (b->away[s] - a->away[s]);
      tan[s] += w * (b->tan[s] - a->tan[s]);
    }
  }
  const double q = 1.0 / (sw * ps->L * ps->omega);
  for (int s = 0; s < 2; s++) {
    m->U[s] = -x[s] * q;
    m->away[s] = away[s] * q;
    m->tan[s] = tan[s] * q;
  }
  m->U_par = 0.5 * sep * q;
  m->U_perp = 0.5 * arc * q;
}

/* The window a = log[0], m = log[im], b = the last logged state. */
static void fill_result(pair_scene *ps, const pair_point *p, const track *pre, size_t im,
                        int relative, pair_result *r) {
  const track *g = ps->k.log, *a = &g[0], *m = &g[im], *b = &g[ps->k.nlog - 1];
  const double D = b->t - a->t;
  means bx, hn, hh;
  log_means(ps, 0, ps->k.nlog - 1, 0, &bx);
  log_means(ps, 0, ps->k.nlog - 1, 1, &hn);
  log_means(ps, 0, im, 0, &hh);
  for (int i = 0; i < 2; i++) {
    r->U[i] = bx.U[i];
    r->U_hann[i] = hn.U[i];
    r->U_half[i] = hh.U[i];
    r->U_away[i] = bx.away[i];
    r->U_tan[i] = bx.tan[i];
  }
  r->U_par = bx.U_par;
  r->U_par_hann = hn.U_par;
  r->U_par_half = hh.U_par;
  r->U_perp = bx.U_perp;
  r->U_perp_hann = hn.U_perp;
  r->U_perp_half = hh.U_perp;
  if (p->pre_periods > 0) {
    window_values(ps, pre, a, r->U_pre, &r->U_par_pre, NULL);
  } else {
    r->U_pre[0] = r->U_pre[1] = r->U_par_pre = NAN;
  }
  const double s = 1.0 / (D * ps->L * ps->omega);
  if (p->layout == PAIR_SIDE) {
    /* the relative x displacement: the speed difference, 0 by symmetry */
    double dx = (b->c[1][0] - b->c[0][0]) - (a->c[1][0] - a->c[0][0]);
    r->lateral = 0.5 * dx * s;
  } else {
    double dy = (b->c[1][1] - b->c[0][1]) - (a->c[1][1] - a->c[0][1]);
    double dz = (b->c[1][2] - b->c[0][2]) - (a->c[1][2] - a->c[0][2]);
    r->lateral = 0.5 * sqrt(dy * dy + dz * dz) * s;
    r->U_perp = r->U_perp_half = r->U_perp_hann = NAN;
    r->U_tan[0] = r->U_tan[1] = NAN;
  }
  r->sep_a = sep_of(a);
  r->sep_mid = sep_of(m);
  r->sep_b = sep_of(b);
  r->window_T = D / ps->T;
  r->turn = p->layout == PAIR_SIDE ? b->theta - a->theta : NAN;
  double adv = relative ? psi_of(ps, b) - psi_of(ps, a) : ps->omega * D;
  r->phase_miss = adv - 2 * M_PI * p->window;
  r->min_gap = ps->k.min_gap;
  r->max_length_error = ms_stepper_max_length_error(ps->st);
  r->steps = ms_stepper_steps(ps->st);
  r->rejected = ms_stepper_rejected_steps(ps->st);
}

static ms_status check_point(const pair_config *c, const pair_isolated *iso,
                             const pair_point *p) {
  if (!c || !iso || !iso->pos || !p || !(p->sep0 > 0) || !isfinite(p->sep0) || p->window < 2 ||
      p->window % 2 != 0 || p->pre_periods < 0 || (p->straight && p->pre_periods < 1)) {
    fprintf(stderr, "pair: invalid point (separation > 0, window even >= 2, pre-periods >= 0)\n");
    return MS_ERR_INVALID;
  }
  return MS_OK;
}

/* The window: `window` periods of the motion relative to the pair. Side by
 * side in the rotating field the pair turns, and the state seen from the
 * pair repeats when the relative phase omega t - theta has advanced by
 * 2 pi (docs/model.md#pairs): the window ends are found on the tracked phase.
 * Elsewhere the pair does not turn (planar side by side exactly, by the
 * mirror symmetry z -> -z that swaps the swimmers) and the window is whole
 * field periods. */
static int is_relative(const pair_point *p, const track *pre, const track *a) {
  return p->layout == PAIR_SIDE && p->pre_periods > 0 && fabs(a->theta - pre->theta) > 1e-9;
}

/* Advances until the relative phase reaches psi_target: in whole field
 * periods while the end is more than half a period away, then by secant
 * steps on the phase, each aimed 2% short so that it does not overshoot,
 * until within 1e-7 rad. The secant starts from (t_prev, psi_prev). */
static ms_status advance_phase(pair_scene *ps, const pair_isolated *iso, const pair_point *p,
                               double psi_target, double t_prev, double psi_prev) {
  ms_status st = MS_OK;
  for (int it = 0; it < 100 && st == MS_OK; it++) {
    const track *k = &ps->k.now;
    double t = k->t, psi = psi_of(ps, k), rem = psi_target - psi;
    if (rem < 1e-7) break;
    double rate = (psi - psi_prev) / (t - t_prev);
    if (!(rate > 0.1 * ps->omega)) rate = ps->omega; /* a pair turning nearly with the field */
    double dt = rem / rate, next;
    if (dt > 0.5 * ps->T)
      next = t + fmin(dt - 0.25 * ps->T, ps->T);
    else
      next = t + (rem > 1e-4 ? 0.98 : 1.0) * dt;
    t_prev = t;
    psi_prev = psi;
    st = advance(ps, iso, p, next);
  }
  return st;
}

ms_status pair_run(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                   pair_result *r) {
  double w0 = ex_now();
  *r = (pair_result){0};
  ms_status st = check_point(c, iso, p);
  if (st != MS_OK) return st;
  pair_scene ps;
  st = scene_make(c, iso, p, &ps);
  track pre, a;
  double t_a = 0;
  int relative = 0;
  if (st == MS_OK) st = pre_run(&ps, iso, p, &pre, &t_a);
  size_t im = 0;
  if (st == MS_OK) {
    a = ps.k.now;
    ps.k.nlog = 0;
    ps.k.logging = 1;
    tracker_log(&ps.k);
    relative = ps.relative = is_relative(p, &pre, &a);
    /* relative period by relative period (a trace line each), or in field periods */
    track prev = pre;
    for (int j = 1; j <= p->window && st == MS_OK; j++) {
      track start = ps.k.now;
      if (relative) {
        st = advance_phase(&ps, iso, p, psi_of(&ps, &a) + 2 * M_PI * j, prev.t, psi_of(&ps, &prev));
        if (st == MS_OK && p->trace) {
          ps.k.last_period = start;
          trace_line(&ps, p, iso);
        }
      } else {
        st = advance(&ps, iso, p, t_a + j * ps.T);
      }
      prev = start;
      if (2 * j == p->window) im = ps.k.nlog - 1;
    }
    if (st == MS_OK && ps.k.err != MS_OK) st = ps.k.err;
  }
  if (st == MS_OK) fill_result(&ps, p, &pre, im, relative, r);
  if (ps.st) {
    r->max_length_error = ms_stepper_max_length_error(ps.st);
    r->steps = ms_stepper_steps(ps.st);
    r->rejected = ms_stepper_rejected_steps(ps.st);
    r->min_gap = ps.k.min_gap;
  }
  scene_free(&ps);
  r->wall_s = ex_now() - w0;
  return st;
}

ms_status pair_snapshots(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                         int n_snap, FILE *out, pair_result *r) {
  double w0 = ex_now();
  *r = (pair_result){0};
  ms_status st = check_point(c, iso, p);
  if (st != MS_OK) return st;
  if (n_snap < 1 || !out) return MS_ERR_INVALID;
  pair_scene ps;
  st = scene_make(c, iso, p, &ps);
  track pre, a;
  double t_a = 0;
  if (st == MS_OK) st = pre_run(&ps, iso, p, &pre, &t_a);
  double mid0[3] = {0, 0, 0};
  if (st == MS_OK) {
    a = ps.k.now;
    ps.k.nlog = 0;
    ps.k.logging = 1;
    tracker_log(&ps.k);
    for (int d = 0; d < 3; d++) mid0[d] = 0.5 * (a.c[0][d] + a.c[1][d]);
    fprintf(out, "k,t_over_T,swimmer,particle,x,y,z,xa,ya,za,radius\n");
  }
  const size_t np = iso->np;
  for (int k = 0; k <= n_snap && st == MS_OK; k++) {
    double t = t_a + k * ps.T / n_snap;
    if (k > 0) st = advance(&ps, iso, p, t);
    if (st != MS_OK) break;
    const track *now = &ps.k.now;
    double mid[3];
    for (int d = 0; d < 3; d++) mid[d] = 0.5 * (now->c[0][d] + now->c[1][d]);
    for (int s = 0; s < 2; s++) {
      const double *q = ps.k.pos[s]; /* filled by the tracker at this state */
      for (size_t i = 0; i < np; i++) {
        double rad = i + 1 == np ? iso->sp.sphere_radius : iso->sp.bead_radius;
        fprintf(out, "%d,%.6f,%d,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%g\n", k, (double)k / n_snap, s,
                i, q[3 * i] - mid[0], q[3 * i + 1] - mid[1], q[3 * i + 2] - mid[2],
                q[3 * i] - mid0[0], q[3 * i + 1] - mid0[1], q[3 * i + 2] - mid0[2], rad);
      }
    }
  }
  if (st == MS_OK && ps.k.err != MS_OK) st = ps.k.err;
  if (st == MS_OK) {
    /* the sampled period as a window of one period (no half-window) */
    pair_point q = *p;
    q.window = 1;
    fill_result(&ps, &q, &pre, ps.k.nlog - 1, 0, r);
    r->U_half[0] = r->U_half[1] = r->U_par_half = r->U_perp_half = NAN;
  }
  if (ps.st) {
    r->min_gap = ps.k.min_gap;
    r->max_length_error = ms_stepper_max_length_error(ps.st);
    r->steps = ms_stepper_steps(ps.st);
    r->rejected = ms_stepper_rejected_steps(ps.st);
  }
  scene_free(&ps);
  r->wall_s = ex_now() - w0;
  return st;
}

/* ---------------------------------------------------------------------- */
/* Sweeps                                                                  */

const char pair_sweep_header[] =
    "layout,field,coupling,level,tol,sep0,"
    "sep_mid,U0,U1,U_par,U_away0,U_away1,U_perp,U_tan0,U_tan1,lateral,"
    "U0_half,U1_half,U_par_half,U_perp_half,U0_pre,U1_pre,U_par_pre,"
    "U_inf,pred_par,pred_perp,pred_diff,window_T,turn,phase_miss,min_gap,sep_a,sep_b,"
    "steps,rejected,max_length_error,wall_s,U0_hann,U1_hann,U_par_hann,U_perp_hann,status";

static void sweep_key(size_t i, char *buf, size_t len, void *user) {
  const pair_sweep *s = user;
  const pair_item *it = &s->items[i];
  snprintf(buf, len, "%s,%s,%s,%s,%.3g,%.6g", pair_layout_name(it->layout),
           pair_field_name(it->field), it->coupling ? "on" : "off", level_names[s->cfg->level],
           s->cfg->tol, it->sep0);
}

static const char *sweep_status(int st) { return ms_status_name((ms_status)st); }

static int sweep_point(size_t i, double *v, void *user) {
  const pair_sweep *s = user;
  const pair_item *it = &s->items[i];
  const pair_isolated *iso = s->iso[it->field == MS_FIELD_ROTATING ? 1 : 0];
  pair_point p = s->proto;
  p.layout = it->layout;
  p.coupling = it->coupling;
  p.sep0 = it->sep0;
  pair_result r;
  ms_status st = iso ? pair_run(s->cfg, iso, &p, &r) : MS_ERR_NULL;
  if (st != MS_OK && !iso) return (int)st;
  const double vals[PV_N] = {
      [PV_SEP_MID] = r.sep_mid,     [PV_U0] = r.U[0],
      [PV_U1] = r.U[1],             [PV_UPAR] = r.U_par,
      [PV_UAWAY0] = r.U_away[0],    [PV_UAWAY1] = r.U_away[1],
      [PV_UPERP] = r.U_perp,        [PV_UTAN0] = r.U_tan[0],
      [PV_UTAN1] = r.U_tan[1],      [PV_LATERAL] = r.lateral,
      [PV_U0_HALF] = r.U_half[0],   [PV_U1_HALF] = r.U_half[1],
      [PV_UPAR_HALF] = r.U_par_half, [PV_UPERP_HALF] = r.U_perp_half,
      [PV_U0_PRE] = r.U_pre[0],     [PV_U1_PRE] = r.U_pre[1],
      [PV_UPAR_PRE] = r.U_par_pre,  [PV_UINF] = iso->U_inf,
      [PV_PRED_PAR] = pair_pred_repulsion(iso, r.sep_mid),
      [PV_PRED_PERP] = pair_pred_precession(iso, r.sep_mid),
      [PV_PRED_DIFF] = pair_pred_difference(iso, r.sep_mid),
      [PV_WINDOW_T] = r.window_T,   [PV_TURN] = r.turn,
      [PV_PHASE_MISS] = r.phase_miss, [PV_MIN_GAP] = r.min_gap,
      [PV_SEP_A] = r.sep_a,         [PV_SEP_B] = r.sep_b,
      [PV_STEPS] = (double)r.steps, [PV_REJECTED] = (double)r.rejected,
      [PV_MAX_LEN_ERR] = r.max_length_error, [PV_WALL] = r.wall_s,
      [PV_U0_HANN] = r.U_hann[0],   [PV_U1_HANN] = r.U_hann[1],
      [PV_UPAR_HANN] = r.U_par_hann, [PV_UPERP_HANN] = r.U_perp_hann};
  if (st == MS_OK) {
    memcpy(v, vals, sizeof vals);
  } else {
    /* a failed point keeps only its diagnostics */
    v[PV_MIN_GAP] = r.min_gap;
    v[PV_STEPS] = (double)r.steps;
    v[PV_REJECTED] = (double)r.rejected;
    v[PV_MAX_LEN_ERR] = r.max_length_error;
    v[PV_WALL] = r.wall_s;
    v[PV_UINF] = iso->U_inf;
  }
  return (int)st;
}

int pair_sweep_run(const pair_sweep *s, double *values, int *status, ex_sweep_summary *sum) {
  ex_sweep sw = {.n_points = s->n_items,
                 .n_values = PV_N,
                 .header = pair_sweep_header,
                 .csv_path = s->csv_path,
                 .key = sweep_key,
                 .run = sweep_point,
                 .status_name = sweep_status,
                 .user = (void *)s,
                 .jobs = s->jobs,
                 .retry_failed = s->retry_failed,
                 .quiet = s->quiet};
  int rc = ex_sweep_execute(&sw, sum);
  if (rc != EX_SWEEP_DONE) return rc;
  if (ex_sweep_load(&sw, values, status) != 0) return EX_SWEEP_ERROR;
  return EX_SWEEP_DONE;
}

size_t pair_default_separations(const pair_config *c, pair_layout layout, ms_field_kind field,
                                double *out, size_t max) {
  const double a = 1, l = 0.2; /* the defaults of ms_swimmer_params */
  const double L = c->N * (2 * a + l) - l;
  double list[32];
  size_t n = 0;
  if (layout == PAIR_SIDE) {
    /* sphere surface gaps of 0.5a to 8a, then 10 log steps from 2R + 8 to 7 L */
    static const double gap[] = {0.5, 1, 2, 3.5, 5.5, 8};
    for (size_t i = 0; i < sizeof gap / sizeof gap[0]; i++) list[n++] = 2 * c->R + gap[i];
    double h1 = 2 * c->R + 8, h2 = 7 * L, q = pow(h2 / h1, 1.0 / 10);
    for (int k = 1; k <= 10; k++) list[n++] = h1 * pow(q, k);
  } else {
    /* The rear free end's surface g behind the front sphere's (contact at
     * d = 2R + L + l for straight swimmers), then 9 log steps to 8 L. In the
     * planar field the rear one gains about 0.8a per period near contact
     * (1.5a in the first period from the straight start), so those pairs
     * start 5a further apart to reach the window without touching. */
    const double touch = 2 * c->R + L + l, extra = field == MS_FIELD_PLANAR ? 5 : 0;
    static const double gap[] = {1, 2, 3.5, 5.5, 8};
    for (size_t i = 0; i < sizeof gap / sizeof gap[0]; i++) list[n++] = touch + extra + gap[i];
    double d1 = touch + extra + 8, d2 = 8 * L, q = pow(d2 / d1, 1.0 / 9);
    for (int k = 1; k <= 9; k++) list[n++] = d1 * pow(q, k);
  }
  size_t m = n < max ? n : max;
  for (size_t i = 0; i < m; i++) out[i] = round(list[i] * 100) / 100; /* readable keys */
  return m;
}

/* ---------------------------------------------------------------------- */
/* Command line                                                            */

int pair_cli_parse(int argc, char **argv, const char *prog, const char *what, int sweep,
                   pair_cli *o) {
  pair_config_default(&o->cfg);
  pair_point_default(&o->proto);
  o->n_sep = 0;
  o->out_dir = "docs/figures";
  o->gp = NULL;
  o->jobs = 2;
  o->retry_failed = o->fresh = o->quiet = 0;
  o->plot = 1;
  o->snapshots = 8;
  o->trace = 0;
  static const ex_choice starts[] = {{"straight", 1}, {"warm", 0}, {NULL, 0}};
  int level = o->cfg.level, no_plot = 0;
  const ex_opt common[] = {
      {"level", EX_CHOICE, &level, .choices = ex_level_choices, .help = "FCM multipoles"},
      {"tol", EX_DOUBLE, &o->cfg.tol, .help = "adaptive step tolerance", .min = 0, .max = 1e-2,
       .bounds = EX_GT_MIN | EX_LT_MAX},
      {"pre", EX_INT, &o->proto.pre_periods, .help = "field periods before the window", .min = 0,
       .max = 100, .bounds = EX_GE_MIN | EX_LE_MAX},
      {"window", EX_INT, &o->proto.window,
       .help = "window, in periods of the relative motion, even", .min = 2, .max = 100,
       .bounds = EX_GE_MIN | EX_LE_MAX, .multiple_of = 2},
      {"start", EX_CHOICE, &o->proto.straight, .choices = starts,
       .help = "start straight at t = 0, or both on the isolated\n"
               "swimmer's periodic orbit"},
      {"out-dir", EX_STRING, &o->out_dir, .arg = "DIR", .help = "where CSVs and PNGs go"},
      {"gp", EX_STRING, &o->gp, .help = "gnuplot script", .deflt = "docs/figures/<figure>.gp"},
      {"no-plot", EX_FLAG, &no_plot, .help = "do not run gnuplot"},
      {"quiet", EX_FLAG, &o->quiet, .help = "no progress on stderr"},
      {"trace", EX_FLAG, &o->trace, .help = "one line per field period on stderr"}};
  const ex_opt for_sweep[] = {
      {"sep", EX_DOUBLES, o->sep, .count = &o->n_sep,
       .max_count = sizeof o->sep / sizeof o->sep[0], .distinct = 1, .help = "initial separations",
       .deflt = "the defaults, near contact to ~5 L", EX_POSITIVE},
      {"jobs", EX_INT, &o->jobs, .help = "worker processes", .min = 1, .max = 64,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {"retry-failed", EX_FLAG, &o->retry_failed, .help = "run again points recorded as failed"},
      {"fresh", EX_FLAG, &o->fresh, .help = "discard earlier results first"}};
  const ex_opt for_snapshots[] = {
      {"sep", EX_DOUBLES, o->sep, .count = &o->n_sep, .max_count = 1, .arg = "X",
       .help = "initial separation", .deflt = "the figure's", EX_POSITIVE},
      {"snapshots", EX_INT, &o->snapshots, .help = "states over the period", .min = 1, .max = 64,
       .bounds = EX_GE_MIN | EX_LE_MAX}};
  enum { N_COMMON = sizeof common / sizeof common[0] };
  ex_opt opts[N_COMMON + 5];
  memcpy(opts, common, sizeof common);
  size_t n_extra = sweep ? sizeof for_sweep / sizeof for_sweep[0]
                         : sizeof for_snapshots / sizeof for_snapshots[0];
  memcpy(opts + N_COMMON, sweep ? for_sweep : for_snapshots, n_extra * sizeof(ex_opt));
  opts[N_COMMON + n_extra] = (ex_opt)EX_OPT_END;
  const ex_cli cli = {
      prog, what, opts,
      sweep ? "Interrupted sweeps resume when run again with the same --out-dir. Points are\n"
              "keyed by layout, field, coupling, level, tol and separation: use another\n"
              "--out-dir when changing --pre, --window or --start."
            : NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return r;
  o->cfg.level = (ms_fcm_level)level;
  o->plot = !no_plot;
  if (o->trace) o->proto.trace = stderr;
  if (o->proto.straight && o->proto.pre_periods < 1)
    return ex_cli_error(&cli, "--start=straight needs --pre >= 1 (the straight start's "
                              "transient)");
  /* sorted, so that each curve's points are in order in the CSV */
  for (size_t i = 1; i < o->n_sep; i++)
    for (size_t j = i; j > 0 && o->sep[j - 1] > o->sep[j]; j--) {
      double t = o->sep[j];
      o->sep[j] = o->sep[j - 1];
      o->sep[j - 1] = t;
    }
  return EX_CLI_RUN;
}

int pair_plot(const char *prog, const char *script, const char *csv, const char *out_dir,
              const char *extra) {
  if (strchr(csv, '\'') || strchr(out_dir, '\'')) {
    fprintf(stderr, "%s: not plotting: a quote in an output path\n", prog);
    return -1;
  }
  if (access(script, R_OK) != 0) {
    fprintf(stderr, "%s: not plotting: cannot read %s (see --gp)\n", prog, script);
    return -1;
  }
  char e[3 * 4096 + 64];
  snprintf(e, sizeof e, "csv='%s'; outdir='%s'; %s", csv, out_dir, extra ? extra : "");
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid == 0) {
    execlp("gnuplot", "gnuplot", "-e", e, script, (char *)NULL);
    fprintf(stderr, "%s: cannot run gnuplot: %s\n", prog, strerror(errno));
    _exit(127);
  }
  int ws;
  if (pid < 0 || waitpid(pid, &ws, 0) != pid || !WIFEXITED(ws) || WEXITSTATUS(ws) != 0) {
    fprintf(stderr, "%s: gnuplot %s failed; the CSV is complete\n", prog, script);
    return -1;
  }
  return 0;
}

/* ---------------------------------------------------------------------- */
/* Figure programs                                                         */

ms_status pair_fig_isolated(const pair_cli *o, ms_field_kind field, pair_isolated *iso) {
  const char *f = pair_field_name(field);
  if (!o->quiet) fprintf(stderr, "pair: isolated %s swimmer (U_inf and <G^T>)\n", f);
  ms_status st = pair_isolated_run(&o->cfg, field, iso);
  if (st != MS_OK) {
    fprintf(stderr, "pair: isolated %s swimmer failed: %s\n", f, ms_strerror(st));
    return st;
  }
  const double L = iso->L;
  printf("%s_level = %s\n%s_tol = %.3g\n", f, level_names[o->cfg.level], f, o->cfg.tol);
  printf("%s_U_inf = %.7f\n%s_U_inf_converge_run = %.7f\n%s_periods_to_converge = %d\n", f,
         iso->U_inf, f, iso->U_conv, f, iso->periods);
  printf("%s_mean_GS11 = %.6e\n%s_mean_GS22 = %.6e\n%s_mean_GS33 = %.6e\n%s_mean_GA23 = %.6e\n", f,
         iso->GS[0], f, iso->GS[4], f, iso->GS[8], f, iso->GA[5]);
  /* the far-field laws as C (L/s)^2 with s the separation */
  printf("%s_pred_repulsion_at_L = %.6e\n", f, pair_pred_repulsion(iso, L));
  printf("%s_pred_precession_at_L = %.6e\n", f, pair_pred_precession(iso, L));
  printf("%s_pred_difference_at_L = %.6e\n", f, pair_pred_difference(iso, L));
  printf("%s_isolated_wall_s = %.1f\n", f, iso->wall_s);
  return MS_OK;
}

int pair_fig_sweep(const pair_cli *o, const pair_isolated *iso_planar,
                   const pair_isolated *iso_rotating, const pair_item *items, size_t n,
                   const char *name, char *csv, size_t csvlen, double **values, int **status,
                   ex_sweep_summary *sum) {
  *values = NULL;
  *status = NULL;
  if ((size_t)snprintf(csv, csvlen, "%s/%s.csv", o->out_dir, name) >= csvlen) {
    fprintf(stderr, "pair: --out-dir too long\n");
    return 1;
  }
  if (o->fresh) {
    char part[4200];
    snprintf(part, sizeof part, "%s.part", csv);
    unlink(csv);
    unlink(part);
  }
  pair_sweep s = {.cfg = &o->cfg,
                  .iso = {iso_planar, iso_rotating},
                  .items = items,
                  .n_items = n,
                  .proto = o->proto,
                  .csv_path = csv,
                  .jobs = o->jobs,
                  .retry_failed = o->retry_failed,
                  .quiet = o->quiet};
  *values = malloc(n * PV_N * sizeof(double));
  *status = malloc(n * sizeof(int));
  if (!*values || !*status) {
    fprintf(stderr, "pair: out of memory\n");
    return 1;
  }
  int rc = pair_sweep_run(&s, *values, *status, sum);
  if (rc == EX_SWEEP_INTERRUPTED) return 130;
  return rc == EX_SWEEP_DONE ? 0 : 1;
}

const char *pair_fig_script(const pair_cli *o, const char *name, char *buf, size_t len) {
  if (o->gp) return o->gp;
  snprintf(buf, len, "docs/figures/%s.gp", name);
  return buf;
}

int pair_load(const pair_cli *o, const pair_item *items, size_t n, const char *csv,
              double *values, int *status) {
  pair_sweep s = {.cfg = &o->cfg, .items = items, .n_items = n, .csv_path = csv};
  ex_sweep sw = {.n_points = n,
                 .n_values = PV_N,
                 .header = pair_sweep_header,
                 .csv_path = csv,
                 .key = sweep_key,
                 .run = sweep_point,
                 .user = &s};
  return ex_sweep_load(&sw, values, status);
}

int pair_snapshot_main(int argc, char **argv, const char *prog, const char *name,
                       const char *what, pair_layout layout, ms_field_kind field,
                       double default_sep) {
  pair_cli o;
  int pr = pair_cli_parse(argc, argv, prog, what, 0, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  double w0 = ex_now();
  pair_isolated iso;
  if (pair_fig_isolated(&o, field, &iso) != MS_OK) return 1;
  pair_point p = o.proto;
  p.layout = layout;
  p.coupling = 1;
  p.sep0 = o.n_sep ? o.sep[0] : default_sep;
  char csv[4096], tmp[4200];
  if ((size_t)snprintf(csv, sizeof csv, "%s/%s.csv", o.out_dir, name) >= sizeof csv) {
    fprintf(stderr, "%s: --out-dir too long\n", prog);
    pair_isolated_free(&iso);
    return 2;
  }
  /* written to a temporary file renamed at the end, so a failed run keeps the old CSV */
  snprintf(tmp, sizeof tmp, "%s.tmp", csv);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    fprintf(stderr, "%s: cannot write %s: %s\n", prog, tmp, strerror(errno));
    pair_isolated_free(&iso);
    return 1;
  }
  pair_result r;
  ms_status st = pair_snapshots(&o.cfg, &iso, &p, o.snapshots, f, &r);
  int bad = fclose(f) != 0;
  if (st != MS_OK || bad || rename(tmp, csv) != 0) {
    fprintf(stderr, "%s: %s\n", prog, st != MS_OK ? ms_strerror(st) : "cannot write the CSV");
    remove(tmp);
    pair_isolated_free(&iso);
    return 1;
  }
  const double U = iso.U_inf;
  printf("layout = %s\nfield = %s\nsep0 = %g\npre_periods = %d\nstart = %s\nsnapshots = %d\n",
         pair_layout_name(layout), pair_field_name(field), p.sep0, p.pre_periods,
         p.straight ? "straight" : "warm", o.snapshots);
  printf("sep_start = %.4f\nsep_end = %.4f\nturn_rad = %.5f\n", r.sep_a, r.sep_b, r.turn);
  printf("U0_over_U_inf = %.5f\nU1_over_U_inf = %.5f\nU_par_over_U_inf = %.5f\n", r.U[0] / U,
         r.U[1] / U, r.U_par / U);
  if (layout == PAIR_SIDE) printf("U_perp_over_U_inf = %.5f\n", r.U_perp / U);
  printf("min_gap = %.4f\nmax_length_error = %.3g\nsteps = %llu\nrejected = %llu\ncsv = %s\n",
         r.min_gap, r.max_length_error, (unsigned long long)r.steps,
         (unsigned long long)r.rejected, csv);
  int ret = 0;
  if (o.plot) {
    char gp[4200], extra[256];
    /* the field's phase at the first snapshot: it is a whole number of
     * periods after t = 0 (straight) or after the isolated run's end */
    snprintf(extra, sizeof extra, "phase0=%.10g", iso.fp.phase);
    if (pair_plot(prog, pair_fig_script(&o, name, gp, sizeof gp), csv, o.out_dir, extra) != 0)
      ret = 1;
    else
      printf("png = %s/%s.png\n", o.out_dir, name);
  }
  printf("wall_s = %.1f\n", ex_now() - w0);
  pair_isolated_free(&iso);
  return ret;
}

size_t pair_cli_items(const pair_cli *o, pair_layout layout, ms_field_kind field, int coupling,
                      pair_item *out, size_t max) {
  double sep[64];
  size_t n = o->n_sep ? o->n_sep : pair_default_separations(&o->cfg, layout, field, sep, 64);
  if (n > max) n = max;
  for (size_t i = 0; i < n; i++)
    out[i] = (pair_item){layout, field, coupling, o->n_sep ? o->sep[i] : sep[i]};
  return n;
}
