/* Two swimmers run from their start through the pre-run and the window,
 * and the window's measurement; see pair.h. */
#include "pair.h"
#include "pair_track.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct pair_scene {
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  pair_tracker k;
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
  qp.level = c->swimmer.level;
  qp.viscosity = iso->eta;
  if (st == MS_OK) st = ms_fluid_create_for_swimmers(&qp, ps->sw, 2, &ps->fluid);
  if (st != MS_OK) {
    fprintf(stderr, "pair: %s: field or fluid: %s\n", what, ms_strerror(st));
    return st;
  }
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = c->swimmer.tol;
  tp.t0 = p->straight ? 0.0 : iso->t;
  tp.magnetic_cross_coupling = p->coupling;
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = c->path;
  st = ms_stepper_create_path(&tp, &pp, ps->sw, 2, ps->field, ps->fluid, &ps->st, msg, sizeof msg);
  if (st != MS_OK) {
    fprintf(stderr, "pair: %s: stepper: %s%s%s\n", what, ms_strerror(st), msg[0] ? ": " : "", msg);
    return st;
  }
  pair_tracker *k = &ps->k;
  k->sw[0] = ps->sw[0];
  k->sw[1] = ps->sw[1];
  k->np = np;
  k->radius_bead = iso->sp.bead_radius;
  k->radius_sphere = iso->sp.sphere_radius;
  k->pos[0] = malloc(3 * np * sizeof(double));
  k->pos[1] = malloc(3 * np * sizeof(double));
  if (!k->pos[0] || !k->pos[1]) return MS_ERR_NOMEM;
  pair_tracker_start(k);
  k->now.t = tp.t0;
  k->last_period = k->now;
  ps->t_start = tp.t0;
  ms_stepper_set_progress(ps->st, pair_tracker_on_step, k);
  return MS_OK;
}

static void window_values(const pair_scene *ps, const pair_track *a, const pair_track *b, double *U,
                          double *U_par, double *U_perp);

static double psi_of(const pair_scene *ps, const pair_track *k);

static void trace_line(pair_scene *ps, const pair_point *p, const pair_isolated *iso) {
  const pair_track *a = &ps->k.last_period, *b = &ps->k.now;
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
          p->sep0, ms_stepper_time(ps->st) / ps->T, pair_sep_of(b), U[0] / iso->U_inf,
          U[1] / iso->U_inf, U_par / iso->U_inf, U_perp / iso->U_inf, b->theta, psi_of(ps, b),
          b->c[1][0] - b->c[0][0], dph, ps->k.min_gap);
  fflush(p->trace);
}

/* Advances to time t in pieces that end on every whole field period after
 * the start (the same pieces with or without a trace, so a trace does not
 * change the run). */
static ms_status advance(pair_scene *ps, const pair_isolated *iso, const pair_point *p, double t) {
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
    fprintf(stderr, "pair: %s: stopped at t = %.6g: %s: %s\n",
            point_text(iso, p, what, sizeof what), ms_stepper_time(ps->st), ms_strerror(st),
            ms_stepper_last_error(ps->st));
  }
  return st;
}

/* The pre-run: pre_periods field periods, keeping the state one period
 * before the end for the transient check and the estimate of dtheta/dt. */
static ms_status pre_run(pair_scene *ps, const pair_isolated *iso, const pair_point *p,
                         pair_track *before, double *t_a) {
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

static void window_values(const pair_scene *ps, const pair_track *a, const pair_track *b, double *U,
                          double *U_par, double *U_perp) {
  const double s = 1.0 / ((b->t - a->t) * ps->L * ps->omega);
  for (int i = 0; i < 2; i++) U[i] = -(b->c[i][0] - a->c[i][0]) * s;
  *U_par = 0.5 * (pair_sep_of(b) - pair_sep_of(a)) * s;
  if (U_perp) *U_perp = 0.5 * (b->arc - a->arc) * s;
}

/* The relative phase omega t - theta: the state seen from the pair repeats
 * when it has advanced by 2 pi. */
static double psi_of(const pair_scene *ps, const pair_track *k) {
  return ps->omega * k->t - k->theta;
}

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
  const pair_track *g = ps->k.log;
  const double ta = g[i0].t, D = g[i1].t - ta;
  double sw = 0, x[2] = {0, 0}, sep = 0, arc = 0, away[2] = {0, 0}, tan[2] = {0, 0};
  for (size_t i = i0; i < i1; i++) {
    const pair_track *a = &g[i], *b = &g[i + 1];
    double w = 1;
    if (hann) {
      double u = sin(M_PI * (0.5 * (a->t + b->t) - ta) / D);
      w = u * u;
    }
    sw += w * (b->t - a->t);
    sep += w * (pair_sep_of(b) - pair_sep_of(a));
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
static void fill_result(pair_scene *ps, const pair_point *p, const pair_track *pre, size_t im,
                        int relative, pair_result *r) {
  const pair_track *g = ps->k.log, *a = &g[0], *m = &g[im], *b = &g[ps->k.nlog - 1];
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
  r->sep_a = pair_sep_of(a);
  r->sep_mid = pair_sep_of(m);
  r->sep_b = pair_sep_of(b);
  r->window_T = D / ps->T;
  r->turn = p->layout == PAIR_SIDE ? b->theta - a->theta : NAN;
  double adv = relative ? psi_of(ps, b) - psi_of(ps, a) : ps->omega * D;
  r->phase_miss = adv - 2 * M_PI * p->window;
  r->min_gap = ps->k.min_gap;
  r->max_length_error = ms_stepper_max_length_error(ps->st);
  r->steps = ms_stepper_steps(ps->st);
  r->rejected = ms_stepper_rejected_steps(ps->st);
}

static ms_status check_point(const pair_config *c, const pair_isolated *iso, const pair_point *p) {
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
static int is_relative(const pair_point *p, const pair_track *pre, const pair_track *a) {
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
    const pair_track *k = &ps->k.now;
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
  pair_track pre, a;
  double t_a = 0;
  int relative = 0;
  if (st == MS_OK) st = pre_run(&ps, iso, p, &pre, &t_a);
  size_t im = 0;
  if (st == MS_OK) {
    a = ps.k.now;
    ps.k.nlog = 0;
    ps.k.logging = 1;
    pair_tracker_log(&ps.k);
    relative = ps.relative = is_relative(p, &pre, &a);
    /* relative period by relative period (a trace line each), or in field periods */
    pair_track prev = pre;
    for (int j = 1; j <= p->window && st == MS_OK; j++) {
      pair_track start = ps.k.now;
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
    r->clusters = ms_stepper_n_clusters(ps.st);
  }
  scene_free(&ps);
  r->wall_s = ex_now() - w0;
  return st;
}

/* The snapshots' writer: frame 0 now, the others written as they come
 * (the snapshot times are its schedule, T / n_snap apart). */
static ms_status open_trajectory(pair_scene *ps, const char *path, int n_snap,
                                 ms_trajectory **w) {
  ms_trajectory_params tp;
  ms_trajectory_params_default(&tp);
  tp.formats = ex_output_formats(path);
  tp.interval = ps->T / n_snap;
  char msg[256];
  ms_status st = ms_trajectory_create(&tp, ps->st, path, w, msg, sizeof msg);
  if (st != MS_OK) fprintf(stderr, "pair: %s: %s\n", path, msg);
  return st;
}

ms_status pair_snapshots(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                         int n_snap, FILE *out, const char *traj, pair_result *r) {
  double w0 = ex_now();
  *r = (pair_result){0};
  ms_status st = check_point(c, iso, p);
  if (st != MS_OK) return st;
  if (n_snap < 1 || !out) return MS_ERR_INVALID;
  pair_scene ps;
  st = scene_make(c, iso, p, &ps);
  pair_track pre, a;
  double t_a = 0;
  if (st == MS_OK) st = pre_run(&ps, iso, p, &pre, &t_a);
  double mid0[3] = {0, 0, 0};
  if (st == MS_OK) {
    a = ps.k.now;
    ps.k.nlog = 0;
    ps.k.logging = 1;
    pair_tracker_log(&ps.k);
    for (int d = 0; d < 3; d++) mid0[d] = 0.5 * (a.c[0][d] + a.c[1][d]);
    fprintf(out, "k,t_over_T,swimmer,particle,x,y,z,xa,ya,za,radius\n");
  }
  ms_trajectory *w = NULL;
  if (st == MS_OK && traj) st = open_trajectory(&ps, traj, n_snap, &w);
  const size_t np = iso->np;
  for (int k = 0; k <= n_snap && st == MS_OK; k++) {
    double t = t_a + k * ps.T / n_snap;
    if (k > 0) st = advance(&ps, iso, p, t);
    if (st == MS_OK && w && k > 0 && (st = ms_trajectory_write(w)) != MS_OK)
      fprintf(stderr, "pair: %s: %s\n", traj, ms_trajectory_last_error(w));
    if (st != MS_OK) break;
    const pair_track *now = &ps.k.now;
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
  ms_trajectory_destroy(w);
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
