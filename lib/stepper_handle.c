/* The stepper handle: creation from one workspace table, the driver that
 * turns a call into steps, and the getters. The parts it is made of are in
 * stepper_internal.h, the methods in stepper_explicit.c and
 * stepper_implicit.c. */
#include "stepper_internal.h"

#include "elastica.h"
#include "fluid_internal.h"
#include "swimmer_internal.h"

#include <stdlib.h>
#include <string.h>

ms_status ms_stepper_params_default(ms_stepper_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->method = MS_METHOD_IMPLICIT;
  p->dt = 0.0;
  p->t0 = 0.0;
  p->length_tol = 1e-3;
  p->penalty_scale = 1.0;
  p->magnetic_cross_coupling = 1;
  p->newton_tol = 0.0; /* automatic: MS_NEWTON_TOL_FIXED or MS_NEWTON_TOL_ADAPTIVE x tol */
  p->newton_max_iter = 10;
  /* adaptive steps at the tolerance docs/choosing.md recommends: on the
   * paper's swimmer 356 steps a period for U within 3.5e-4, against 1000
   * fixed steps of T/1000 */
  p->tol = 3e-5;
  return MS_OK;
}

static ms_status check_params(const ms_stepper_params *p, char *msg) {
  if (p->method != MS_METHOD_IMPLICIT && p->method != MS_METHOD_EXPLICIT)
    return ms__fail(msg, MS_ERR_INVALID, "method %d is neither implicit nor explicit",
                    (int)p->method);
  const double v[6] = {p->dt, p->t0, p->length_tol, p->penalty_scale, p->newton_tol, p->tol};
  const char *names[6] = {"dt", "t0", "length_tol", "penalty_scale", "newton_tol", "tol"};
  for (int i = 0; i < 6; i++)
    if (!isfinite(v[i])) return ms__fail(msg, MS_ERR_NONFINITE, "stepper %s is not finite", names[i]);
  if (p->method == MS_METHOD_EXPLICIT ? !(p->dt > 0) : !(p->dt >= 0))
    return ms__fail(msg, MS_ERR_INVALID, "dt = %g must be > 0%s", p->dt,
                    p->method == MS_METHOD_EXPLICIT ? " for the explicit method" : " (0: default)");
  if (!(p->length_tol > 0 && p->length_tol < 0.5))
    return ms__fail(msg, MS_ERR_INVALID, "length_tol = %g must be in (0, 0.5)", p->length_tol);
  if (!(p->penalty_scale > 0))
    return ms__fail(msg, MS_ERR_INVALID, "penalty_scale = %g must be > 0", p->penalty_scale);
  if (p->magnetic_cross_coupling != 0 && p->magnetic_cross_coupling != 1)
    return ms__fail(msg, MS_ERR_INVALID, "magnetic_cross_coupling = %d must be 0 or 1",
                    p->magnetic_cross_coupling);
  if (!(p->newton_tol == 0 || (p->newton_tol > 0 && p->newton_tol < 1e-2)))
    return ms__fail(msg, MS_ERR_INVALID, "newton_tol = %g must be 0 (automatic) or in (0, 1e-2)",
                    p->newton_tol);
  if (!(p->tol >= 0 && p->tol < 1e-2))
    return ms__fail(msg, MS_ERR_INVALID, "tol = %g must be in [0, 1e-2) (0: fixed steps)", p->tol);
  /* tol, like newton_tol, is the implicit method's: the explicit one ignores it */
  if (p->method == MS_METHOD_IMPLICIT && p->tol > 0 && p->newton_tol > 0 && !(p->newton_tol < 0.1 * p->tol))
    return ms__fail(msg, MS_ERR_INVALID,
                    "newton_tol = %g must be below a tenth of tol = %g, or the error estimate "
                    "measures the Newton iteration",
                    p->newton_tol, p->tol);
  if (p->dt > 0 && !ms__time_resolves(p->t0, p->dt))
    return ms__fail(msg, MS_ERR_INVALID,
                    "t0 = %.17g is more than 2^32 steps of dt = %g from 0: the time (a double) "
                    "cannot follow such steps; start the clock near 0 (the field's phase sets "
                    "the origin)",
                    p->t0, p->dt);
  if (p->newton_max_iter < 2 || p->newton_max_iter > 200)
    return ms__fail(msg, MS_ERR_INVALID, "newton_max_iter = %d must be in [2, 200]",
                    p->newton_max_iter);
  return MS_OK;
}

ms_status ms_stepper_params_check(const ms_stepper_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? check_params(p, buf) : ms__fail(buf, MS_ERR_NULL, "stepper params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

void ms__stepper_free(ms_stepper *s) {
  if (!s) return;
  ms__mobility_destroy(s->imp.mob);
  ms__jacobian_destroy(s->imp.jac);
  ms__newton_destroy(s->imp.newton);
  ms__newton_matrix_destroy(s->imp.nmat);
  ms__mag_destroy(s->rhs.mag);
  if (s->rhs.mag_solo)
    for (size_t k = 0; k < s->scene.nswim; k++) ms__mag_destroy(s->rhs.mag_solo[k]);
  free(s->snapshot);
  ms__wksp_release(&s->wk);
  ms__scene_release(&s->scene);
  free(s);
}

/* Creation failures: the message goes to the caller's buffer, the stepper is freed. */
static ms_status create_fail(ms_stepper *s, ms_status st, char *msg) {
  if (s && s->msg[0] && !msg[0]) ms__copy_msg(msg, MS_MSG_LEN, s->msg);
  ms__stepper_free(s);
  if (!msg[0]) ms__fail(msg, st, "stepper create: %s", ms_strerror(st));
  return st;
}

/* The buffers of the state, the right-hand side and the methods (the
 * scene's are its own), and the snapshot, reserved together. */
static ms_status reserve(ms_stepper *s, int implicit, int external) {
  const size_t np = s->scene.np, nd = s->scene.ndof, ni = implicit ? nd : 0;
  const size_t nx = external ? np : 0;
  const size_t ne = implicit ? 0 : np, nswim = s->scene.nswim;
  ms__state *st = &s->st;
  ms__rhs *rhs = &s->rhs;
  ms__implicit *im = &s->imp;
  const ms__wksp_item items[] = {
      MS__WK(st->pos, 3 * np),      MS__WK(st->axes, 9 * np),      MS__WK(st->prev_pos, 3 * np),
      MS__WK(st->prev_axes, 9 * np), MS__WK(st->prev_vel, 3 * np), MS__WK(st->prev_rot, 3 * np),
      MS__WK(st->inc, nd),          MS__WK(st->inc2, nd),          MS__WK(st->vel, 3 * np),
      MS__WK(st->rot, 3 * np),      MS__WK(rhs->force, 3 * np),    MS__WK(rhs->torque, 3 * np),
      MS__WK(rhs->vel, 3 * np),     MS__WK(rhs->rot, 3 * np),
      MS__WK(rhs->mag_solo, implicit && nswim > 1 ? nswim : 0),
      MS__WK(im->u, ni),            MS__WK(im->u_hist, ni),        MS__WK(im->pred, ni),
      MS__WK(im->gen, ni),          MS__WK(im->w, ni),             MS__WK(im->xpos, ni / 2),
      MS__WK(im->xaxes, 3 * ni / 2), MS__WK(im->tpos, ni / 2),     MS__WK(im->taxes, 3 * ni / 2),
      MS__WK(s->exp.pos, 3 * ne),   MS__WK(s->exp.axes, 9 * ne),   MS__WK(s->ext.w, 6 * nx),
      MS__WK(s->ext.H, 3 * nx),     MS__WK(s->ext.G, 9 * nx)};
  ms_status e = ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]);
  if (!(implicit && nswim > 1)) rhs->mag_solo = NULL;
  if (!implicit) im->u = im->u_hist = im->pred = im->gen = im->w = NULL;
  return e;
}

static ms_status create(const ms_stepper_params *p, const ms__create_opts *o,
                        ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                        ms_fluid *fluid, ms_stepper **out, char *msg) {
  if (out) *out = NULL;
  if (!p || !swimmers || !field || !fluid || !out)
    return ms__fail(msg, MS_ERR_NULL, "stepper create: %s is NULL",
                    !p ? "params" : !swimmers ? "swimmers" : !field ? "field" : !fluid ? "fluid" : "out");
  ms_status st = check_params(p, msg);
  if (st != MS_OK) return st;
  if (nswim == 0) return ms__fail(msg, MS_ERR_INVALID, "stepper create: no swimmers (nswim = 0)");
  for (size_t k = 0; k < nswim; k++) {
    if (!swimmers[k]) return ms__fail(msg, MS_ERR_NULL, "stepper create: swimmer %zu is NULL", k);
    for (size_t j = 0; j < k; j++)
      if (swimmers[j] == swimmers[k])
        return ms__fail(msg, MS_ERR_INVALID, "stepper create: swimmers %zu and %zu are the same one",
                        j, k);
  }
  ms_stepper *s = calloc(1, sizeof *s);
  if (!s) return ms__fail(msg, MS_ERR_NOMEM, "stepper create: out of memory");
  s->p = *p;
  if (s->p.method == MS_METHOD_EXPLICIT) s->p.tol = 0.0; /* fixed steps of dt */
  if (s->p.newton_tol == 0)
    s->p.newton_tol = s->p.tol > 0 ? MS_NEWTON_TOL_ADAPTIVE * s->p.tol : MS_NEWTON_TOL_FIXED;
  ms__stepper_scene *sc = &s->scene;
  sc->nswim = nswim;
  sc->field = field;
  sc->fluid = fluid;
  st = ms__scene_build(sc, &s->p, swimmers, s->msg);
  if (st != MS_OK) return create_fail(s, st, msg);
  /* the fluid must have been made for exactly these particles: same count,
   * same radii in the same order (its envelopes and grid depend on them) */
  const double *fr = ms__fluid_radii(fluid);
  int same = ms_fluid_n_particles(fluid) == sc->np && fr != NULL;
  for (size_t i = 0; same && i < sc->np; i++) same = fr[i] == sc->sc.radius[i];
  if (!same) {
    ms__fail(s->msg, MS_ERR_SIZE,
             "stepper create: the fluid was made for %zu particles, not for the swimmers' %zu "
             "of these radii (ms_fluid_create_for_swimmers)",
             ms_fluid_n_particles(fluid), sc->np);
    return create_fail(s, MS_ERR_SIZE, msg);
  }
  /* a shell (the clustered path's whole scene) has no implicit units */
  const int implicit = p->method == MS_METHOD_IMPLICIT && !o->shell;
  if (reserve(s, implicit, o->fn != NULL) != MS_OK) return create_fail(s, MS_ERR_NOMEM, msg);
  s->ext.fn = o->fn;
  s->ext.ctx = o->ctx;
  ms__mag_params mp;
  ms__mag_params_default(&mp);
  mp.cross_coupling = p->magnetic_cross_coupling;
  const ms__scene *fs = &sc->sc;
  st = ms__mag_create(sc->np, fs->radius, fs->chi, fs->group, &mp, &s->rhs.mag);
  for (size_t k = 0; s->rhs.mag_solo && k < nswim && st == MS_OK; k++) {
    size_t i0 = fs->first[k], nk = fs->first[k + 1] - i0;
    st = ms__mag_create(nk, fs->radius + i0, fs->chi + i0, fs->group + i0, &mp, &s->rhs.mag_solo[k]);
  }
  if (st == MS_OK && implicit) {
    ms__implicit *im = &s->imp;
    st = ms__jacobian_create(fs, sc->penalty, s->rhs.mag, s->rhs.mag_solo, &im->jac);
    if (st == MS_OK) st = ms__newton_create(sc->ndof, sc->unit, &im->newton);
    if (st == MS_OK) st = ms__newton_matrix_create(fs, sc->unit, &im->nmat);
    if (st == MS_OK) st = ms__mobility_create(fluid, &im->mob, s->msg);
  }
  if (st != MS_OK) {
    ms__fail(s->msg, st, "stepper create: the magnetic or auxiliary fluid workspace: %s",
             ms_strerror(st));
    return create_fail(s, st, msg);
  }
  /* the snapshot holds the whole state (a restore that fails puts it all
   * back), the dipole solvers' warm starts included */
  s->snapshot = malloc(ms__state_bytes(s, 1));
  if (!s->snapshot) return create_fail(s, MS_ERR_NOMEM, msg);
  ms__scene_gather(sc, s->st.pos, s->st.axes);
  ms__state *state = &s->st;
  state->t = p->t0;
  state->dt = p->dt > 0 ? p->dt : sc->period / 1000.0;
  state->h_next = state->dt;
  if (!ms__time_resolves(state->t, state->dt)) {
    ms__fail(s->msg, MS_ERR_INVALID,
             "t0 = %.17g is more than 2^32 default steps (T / 1000 = %g) from 0: the time (a "
             "double) cannot follow such steps; start the clock near 0 (the field's phase sets "
             "the origin)",
             state->t, state->dt);
    return create_fail(s, MS_ERR_INVALID, msg);
  }
  /* the start must already be a valid state */
  double len_err = ms__elastica_length_error(fs->nlinks, fs->links, state->pos, state->axes,
                                             fs->radius);
  st = ms__stepper_check_state(s, state->pos, state->axes, len_err);
  if (st != MS_OK) return create_fail(s, st, msg);
  state->max_len_err = len_err;
  *out = s;
  return MS_OK;
}

ms_status ms__stepper_create_dense(const ms_stepper_params *p, const ms__create_opts *o,
                                   ms_swimmer *const *swimmers, size_t nswim,
                                   const ms_field *field, ms_fluid *fluid, ms_stepper **out,
                                   char *msg) {
  return create(p, o, swimmers, nswim, field, fluid, out, msg);
}

/* Fixed steps of dt from time t: refused where the time cannot follow them. */
static ms_status check_time(ms_stepper *s, double t, const char *what) {
  if (ms__time_resolves(t, s->st.dt)) return MS_OK;
  return ms__fail(s->msg, MS_ERR_INVALID,
                  "%s = %.17g is more than 2^32 steps of dt = %g from 0: the time (a double) "
                  "cannot follow such steps; start the clock near 0 (the field's phase sets "
                  "the origin)",
                  what, t, s->st.dt);
}

/* One step of the method (adaptive: of at most h); a failure puts the whole
 * state back as it was before the step. */
static ms_status take(ms_stepper *s, double h) {
  double c0 = ms__clock();
  ms__stepper_begin(s);
  ms_status st = s->p.method == MS_METHOD_EXPLICIT ? ms__step_explicit(s, h)
                 : s->p.tol > 0                   ? ms__step_adaptive(s, h)
                                                  : ms__step_implicit(s, h);
  ms__stepper_end(s, st);
  ms__prof_add(&s->prof, MS__P_TOTAL, c0);
  return st;
}

ms_status ms__stepper_step_dense(ms_stepper *s) {
  if (!s) return MS_ERR_NULL;
  s->msg[0] = '\0';
  if (s->p.tol == 0) {
    ms_status st = check_time(s, s->st.t + s->st.dt, "the time after the step");
    if (st != MS_OK) return st;
  }
  return take(s, s->p.tol > 0 ? INFINITY : s->st.dt);
}

ms_status ms__stepper_advance_dense(ms_stepper *s, double t_end) {
  if (!s) return MS_ERR_NULL;
  if (!isfinite(t_end)) return ms__fail(s->msg, MS_ERR_NONFINITE, "t_end is not finite");
  if (t_end < s->st.t)
    return ms__fail(s->msg, MS_ERR_INVALID, "t_end = %.17g is before the current time %.17g",
                    t_end, s->st.t);
  s->msg[0] = '\0';
  if (s->p.tol == 0) {
    ms_status st = check_time(s, t_end, "t_end");
    if (st != MS_OK) return st;
  }
  /* Steps of dt, except that a remainder between dt and 2 dt is split into
   * two equal steps, so consecutive steps never differ by more than a factor
   * of two (variable-step BDF2 is zero-stable below 1 + sqrt 2). A remainder
   * below 1e-9 dt is round-off of the time sum, not a step. */
  const double slack = 1e-9 * s->st.dt;
  while (t_end - s->st.t > slack) {
    if (s->p.tol > 0) {
      /* adaptive: never overshoot; a remainder below twice the next step is
       * split in two so the landing step stays within the ratio limit */
      double rem = t_end - s->st.t, lim = rem < 2 * s->st.h_next ? (rem <= s->st.h_next ? rem : rem / 2) : INFINITY;
      ms_status st = take(s, lim);
      if (st != MS_OK) return st;
      if (t_end - s->st.t <= 1e-9 * s->st.h_next) s->st.t = t_end;
      if (s->progress) {
        ms_status ps = s->progress(s->st.t, t_end, s->st.steps, s->progress_user);
        if (ps != MS_OK)
          return ms__fail(s->msg, MS_ERR_CALLBACK,
                          "progress callback stopped the run at t = %.17g", s->st.t);
      }
      continue;
    }
    double rem = t_end - s->st.t, h = s->st.dt;
    int last = 0;
    if (rem <= s->st.dt + slack) {
      h = rem;
      last = 1;
    } else if (rem < 2 * s->st.dt) {
      h = 0.5 * rem;
    }
    ms_status st = take(s, h);
    if (st != MS_OK) return st;
    if (last) s->st.t = t_end; /* land exactly */
    if (s->progress) {
      ms_status ps = s->progress(s->st.t, t_end, s->st.steps, s->progress_user);
      if (ps != MS_OK)
        return ms__fail(s->msg, MS_ERR_CALLBACK, "progress callback stopped the run at t = %.17g",
                        s->st.t);
    }
  }
  return MS_OK;
}

ms_status ms_stepper_set_progress(ms_stepper *s, ms_progress_fn fn, void *user) {
  if (!s) return MS_ERR_NULL;
  s->progress = fn;
  s->progress_user = user;
  return MS_OK;
}

double ms_stepper_time(const ms_stepper *s) { return s ? s->st.t : 0.0; }
uint64_t ms_stepper_steps(const ms_stepper *s) { return s ? s->st.steps : 0; }
uint64_t ms_stepper_rhs_evals(const ms_stepper *s) { return s ? s->st.rhs_evals : 0; }
uint64_t ms_stepper_jacobian_builds(const ms_stepper *s) { return s ? s->st.jac_builds : 0; }
uint64_t ms_stepper_rejected_steps(const ms_stepper *s) { return s ? s->st.rejected : 0; }
double ms_stepper_max_length_error(const ms_stepper *s) { return s ? s->st.max_len_err : 0.0; }

ms_status ms_stepper_link_extremes(const ms_stepper *s, double *max_rotation,
                                   double *max_tension) {
  if (!s) return MS_ERR_NULL;
  if (max_rotation) *max_rotation = s->st.max_rotation;
  if (max_tension) *max_tension = s->st.max_tension;
  return MS_OK;
}
size_t ms_stepper_n_particles(const ms_stepper *s) { return s ? s->scene.np : 0; }
double ms_stepper_dt(const ms_stepper *s) { return s ? (s->p.tol > 0 ? s->st.h_next : s->st.dt) : 0.0; }
const char *ms_stepper_last_error(const ms_stepper *s) { return s ? s->msg : "NULL stepper"; }

ms_status ms_stepper_get_profile(const ms_stepper *s, ms_profile *out) {
  if (!s || !out) return MS_ERR_NULL;
  out->magnetics = s->prof.t[MS__P_MAG];
  out->links = s->prof.t[MS__P_LINKS];
  out->mobility = s->prof.t[MS__P_MOBILITY];
  out->jacobian = s->prof.t[MS__P_JACOBIAN];
  out->linear_algebra = s->prof.t[MS__P_LINALG];
  out->checks = s->prof.t[MS__P_CHECKS];
  out->total = s->prof.t[MS__P_TOTAL];
  return MS_OK;
}

ms_status ms_stepper_last_velocities(const ms_stepper *s, double *vel, double *rot, size_t len) {
  if (!s) return MS_ERR_NULL;
  if (len != 3 * s->scene.np) return MS_ERR_SIZE;
  if (vel) memcpy(vel, s->st.vel, len * sizeof(double));
  if (rot) memcpy(rot, s->st.rot, len * sizeof(double));
  return MS_OK;
}

ms_status ms_stepper_evaluate(ms_stepper *s, const ms_evaluation *out, size_t len) {
  if (!s || !out) return MS_ERR_NULL;
  const ms__stepper_scene *sc = &s->scene;
  if (len != sc->np) return MS_ERR_SIZE;
  ms__rhs *rhs = &s->rhs;
  double len_err;
  /* the dipole solve moves its warm start: put it back, so that evaluating
   * between steps leaves the run as it was, bit for bit */
  ms__stepper_snapshot(s);
  ms_status st = ms__stepper_forces(s, s->st.pos, s->st.axes, s->st.t, rhs->force, rhs->torque,
                                    &len_err);
  ms__stepper_put_back(s);
  if (st != MS_OK) return st;
  size_t n3 = 3 * sc->np;
  if (out->force) memcpy(out->force, rhs->force, n3 * sizeof(double));
  if (out->torque) memcpy(out->torque, rhs->torque, n3 * sizeof(double));
  if (out->moment) memcpy(out->moment, ms__mag_moments(rhs->mag), n3 * sizeof(double));
  if (out->vel || out->rot || out->stresslet) {
    st = ms_fluid_solve(sc->fluid, s->st.pos, rhs->force, rhs->torque, rhs->vel, rhs->rot);
    if (st != MS_OK)
      return ms__fail(s->msg, st, "fluid solve: %s", ms_fluid_last_error(sc->fluid));
    if (out->vel) memcpy(out->vel, rhs->vel, n3 * sizeof(double));
    if (out->rot) memcpy(out->rot, rhs->rot, n3 * sizeof(double));
    if (out->stresslet) ms_fluid_stresslets(sc->fluid, out->stresslet, 9 * sc->np);
  }
  return MS_OK;
}

/* Beads with a susceptibility: the magnetic ones (the sphere of each
 * swimmer is not, chi > 0 for every bead, swimmer.h). */
static size_t magnetic_beads(const ms_swimmer *sw) { return sw->p.chi > 0 ? sw->np - 1 : 0; }

double ms__stepper_dense_bytes(const ms_stepper_params *p, const ms_fluid_params *fp,
                               ms_swimmer *const *swimmers, size_t nswim) {
  double np = 0, blocks = 0, big = 0, beads = 0, bmax = 0, solo = 0;
  for (size_t k = 0; k < nswim; k++) {
    const double m = 6.0 * (double)swimmers[k]->np, b = (double)magnetic_beads(swimmers[k]);
    np += (double)swimmers[k]->np;
    blocks += m * m;
    if (m > big) big = m;
    beads += b;
    if (b > bmax) bmax = b;
    if (nswim > 1 && b <= 64) solo += 9.0 * b * b; /* each swimmer's own dipole solve */
  }
  const double nd = 6.0 * np, d = sizeof(double), f = sizeof(float);
  /* per particle: the state, right-hand side, Newton and trial vectors and
   * the snapshot, about 250 doubles (an upper bound of the O(n) part) */
  double bytes = 250.0 * d * np;
  if (p->method == MS_METHOD_EXPLICIT) return bytes;
  const double lu = nd, ls = 5.0 * np; /* unknowns, stresslets */
  const int full_dense = fp->level == MS_FCM_FULL && np <= (double)fp->dense_max;
  /* the mobility: double and single copies of M (and at the full level the
   * stresslet blocks D, W kept apart); the periodic fluid's Newton form is
   * the unbounded one of an auxiliary fluid, whose dense workspaces count */
  bytes += (d + f) * (full_dense ? lu * lu + ls * ls + ls * lu : lu * lu);
  if (fp->backend == MS_FLUID_PERIODIC && full_dense) bytes += 55.0 * d * np * np;
  bytes += (d + f) * nd * nd + f * big * big; /* the Newton matrix J, its single copy */
  bytes += 3.0 * d * blocks;                  /* K, Kmag and its spare, per swimmer */
  const double bm = p->magnetic_cross_coupling ? beads : bmax;
  if (bm <= 64) bytes += d * 9.0 * bm * bm;   /* the dense dipole solve */
  bytes += d * solo;
  return bytes;
}
