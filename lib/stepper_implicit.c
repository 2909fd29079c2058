/* BDF2 with a Newton iteration (docs/model.md#integration, docs/stepper.md).
 *
 * Unknowns are the increments of the step, u_i = (dY_i, phi_i) per particle:
 * Y_i <- Y_i + dY_i and every axis of particle i rotated by the rotation
 * vector phi_i. For a step ratio w = h_k / h_{k-1}, variable-step BDF2 in
 * increment form reads
 *   u = w^2/(1+2w) u_prev + (1+w)/(1+2w) h W(u),      (w = 1: u = u_prev/3 + 2h/3 W)
 * and backward Euler (the first step) u = h W(u). W = M* f(u) is the
 * generalised velocity (V, Omega) (17-18): f the magnetic and elastic forces
 * and the elastic torques (5, 10) at the trial state and the new time, M*
 * the effective FCM mobility at the state extrapolated linearly to the new
 * time. Freezing M at an O(h^2)-accurate state keeps the method second
 * order while the stiff forces, which set the stability limit of the
 * explicit scheme, stay implicit. Rotation increments compose as a world
 * frame rotation; the Magnus correction is O(h^3) per step.
 *
 * The units this file drives: the frozen mobility M* (mobility.h), the
 * force Jacobian K = df/du (jacobian.h), the Newton iteration (newton.h)
 * and its linear solver, the Newton matrix I - c h M* K (newton_matrix.h).
 * The link part of K is stiff and rotates with the links: a matrix even a
 * few steps old is off by (stiffness x rotation), enough to stall the
 * iteration, so it is rebuilt analytically at every step's predictor (and
 * at the iterate when the iteration stalls). The magnetic part is soft and
 * costs 6 magnetic solves per bead by central differences, so it is cached
 * and refreshed every MS_KMAG_MAX_AGE steps or on a stall. */
#include "elastica.h"
#include "stepper_internal.h"

#include <stdio.h>
#include <string.h>

/* Steps the cached magnetic Jacobian may serve before it is refreshed. */
#define MS_KMAG_MAX_AGE 20

/* ---- The Newton hooks (newton.h) of one attempt: the new time tn and c h
 * are in s->imp. */

/* res = u - u_hist - ch W(u), W the mobility frozen at the extrapolated
 * state applied to the forces of the trial state of u. */
static ms_status residual(void *ctx, const double *u, double *res) {
  ms_stepper *s = ctx;
  ms__implicit *im = &s->imp;
  const size_t np = s->scene.np, nd = s->scene.ndof;
  double len_err;
  ms__state_trial(&s->st, np, u, 1.0, im->tpos, im->taxes);
  ms_status st = ms__stepper_forces(s, im->tpos, im->taxes, im->tn, s->rhs.force, s->rhs.torque,
                                    &len_err);
  if (st != MS_OK) return st;
  double c0 = ms__clock();
  ms__pack6(np, s->rhs.force, s->rhs.torque, im->gen);
  st = ms__mobility_apply(im->mob, im->gen, im->w);
  ms__prof_add(&s->prof, MS__P_MOBILITY, c0);
  if (st != MS_OK) return ms__fail(s->msg, st, "%s", ms__mobility_error(im->mob));
  if (s->ext.fn) { /* the flow of the rest of the scene at the new time */
    st = s->ext.fn(s->ext.ctx, im->tn, s->ext.w, NULL, NULL);
    if (st != MS_OK) return ms__fail(s->msg, st, "external flow at t = %.17g failed", im->tn);
    for (size_t i = 0; i < nd; i++) im->w[i] += s->ext.w[i];
  }
  c0 = ms__clock();
  for (size_t i = 0; i < nd; i++) res[i] = u[i] - im->u_hist[i] - im->ch * im->w[i];
  ms__prof_add(&s->prof, MS__P_LINALG, c0);
  return MS_OK;
}

/* The Newton matrix at the trial state of u: K there (its magnetic part
 * refreshed on a rebuild or when stale), then J = I - ch M K factorised, in
 * single precision first and in double on a rebuild (newton_matrix.h). */
static ms_status setup(void *ctx, const double *u, int rebuild) {
  ms_stepper *s = ctx;
  ms__implicit *im = &s->imp;
  ms__state_trial(&s->st, s->scene.np, u, 1.0, im->tpos, im->taxes);
  double c0 = ms__clock();
  ms_status st = MS_OK;
  if (rebuild || !ms__jacobian_has_magnetic(im->jac) ||
      ms__jacobian_age(im->jac) >= MS_KMAG_MAX_AGE) {
    double H[3];
    st = ms_field_eval(s->scene.field, im->tn, H);
    if (st != MS_OK) return ms__fail(s->msg, st, "field evaluation at t = %.17g failed", im->tn);
    st = ms__jacobian_magnetic(im->jac, im->tpos, H, s->scene.mu0, s->msg);
  }
  if (st == MS_OK) ms__jacobian_links(im->jac, im->tpos, im->taxes);
  ms__prof_add(&s->prof, MS__P_JACOBIAN, c0);
  if (st != MS_OK) return st;
  c0 = ms__clock();
  ms__jacobian_add_magnetic(im->jac);
  /* the matrix forms of the frozen mobility: in single, or in double (for
   * the split unbounded mobility the whole M, whose residual then uses it) */
  const float *Mf = NULL;
  const double *M = NULL;
  st = rebuild ? ms__mobility_matrix_double(im->mob, &M) : ms__mobility_matrix_single(im->mob, &Mf);
  ms__prof_add(&s->prof, MS__P_MOBILITY, c0);
  if (st != MS_OK) return ms__fail(s->msg, st, "mobility: %s", ms__mobility_error(im->mob));
  c0 = ms__clock();
  st = ms__newton_matrix_factor(im->nmat, Mf, M, im->jac, im->ch, s->msg);
  ms__prof_add(&s->prof, MS__P_LINALG, c0);
  s->st.jac_builds++; /* a factorisation, successful or singular */
  return st;
}

static void solve(void *ctx, const double *r, double *du) {
  ms_stepper *s = ctx;
  double c0 = ms__clock();
  ms__newton_matrix_solve(s->imp.nmat, r, du);
  ms__prof_add(&s->prof, MS__P_LINALG, c0);
}

/* Newton iterations from the predictor (newton.h), with a backtracking line
 * search on |res| (the straight start in an oblique field has a fast initial
 * layer where full steps overshoot), and the matrix rebuilt at the iterate
 * when the updates stop shrinking fast or the search fails. */
static ms_status newton(ms_stepper *s) {
  ms__implicit *im = &s->imp;
  memcpy(im->u, im->pred, s->scene.ndof * sizeof(double));
  const ms__newton_params np = {s->p.newton_tol, s->p.newton_max_iter, MS__NEWTON_REBUILDS,
                                MS__NEWTON_STALL};
  const ms__newton_sys sys = {s, residual, setup, solve};
  ms_status st = ms__newton_solve(im->newton, &np, &sys, im->u);
  if (st != MS_ERR_NOCONV) return st;
  s->msg[0] = '\0';
  return ms__fail(s->msg, MS_ERR_NOCONV,
                  "Newton iteration did not converge in the step from t = %.17g (c h = %.3g); "
                  "reduce dt",
                  s->st.t, im->ch);
}

/* Milne's estimate of BDF2's local error, -(2/9) h^3 x''', from the distance
 * to the quadratic extrapolation of the last three states, whose own error
 * is -h^3 x''': (2/7) |u - pred| (constant-step constants; the controller's
 * safety factor covers varying steps). */
#define MS_MILNE (2.0 / 7.0)

/* The predictor for a step h from the history: quadratic extrapolation
 * through the last three states when there are three, linear through two,
 * none at a (re)start. Returns 1 when it is quadratic. */
static int predictor(const ms__state *st, size_t nd, double h, int first, double *pred) {
  if (first) {
    memset(pred, 0, nd * sizeof(double));
    return 0;
  }
  double h1 = st->last_h, h2 = st->last_h2;
  if (st->hist < 2 || !(h2 > 0)) {
    for (size_t i = 0; i < nd; i++) pred[i] = h / h1 * st->inc[i];
    return 0;
  }
  /* Newton form at t_k: p(t_k + h) - x_k = h d1 + h (h + h1) dd */
  for (size_t i = 0; i < nd; i++) {
    double d1 = st->inc[i] / h1, d0 = st->inc2[i] / h2, dd = (d1 - d0) / (h1 + h2);
    pred[i] = h * d1 + h * (h + h1) * dd;
  }
  return 1;
}

/* One BDF2 (or restarting backward-Euler) step of size h. With tol > 0 the
 * step is checked against the local error estimate and, when it exceeds
 * tol, not taken: *err says by how much (err < 0: no estimate). */
static ms_status attempt(ms_stepper *s, double h, double tol, double *err) {
  ms__state *st = &s->st;
  ms__implicit *im = &s->imp;
  const size_t nd = s->scene.ndof, np = s->scene.np;
  *err = -1.0;
  /* a step more than twice the last restarts the history (BDF2's variable
   * step formula loses zero-stability above a ratio of 1 + sqrt 2) */
  int first = st->last_h == 0.0 || h > 2.0 * st->last_h;
  double r = first ? 0.0 : h / st->last_h;
  double c_hist = first ? 0.0 : r * r / (1 + 2 * r);
  im->tn = st->t + h;
  im->ch = (first ? 1.0 : (1 + r) / (1 + 2 * r)) * h;
  for (size_t i = 0; i < nd; i++) im->u_hist[i] = c_hist * st->inc[i];
  int quadratic = predictor(st, nd, h, first, im->pred);
  /* mobility frozen at the state extrapolated to tn (the current one at the start) */
  ms__state_trial(st, np, st->inc, first ? 0.0 : r, im->xpos, im->xaxes);
  double c0 = ms__clock();
  ms_status e = ms__mobility_freeze(im->mob, im->xpos);
  ms__prof_add(&s->prof, MS__P_MOBILITY, c0);
  if (e != MS_OK)
    return ms__fail(s->msg, e, "mobility at t = %.17g: %s", im->tn, ms__mobility_error(im->mob));
  e = newton(s);
  if (e != MS_OK) return e;
  if (quadratic) {
    *err = MS_MILNE * ms__newton_distance(im->newton, im->u, im->pred);
    if (tol > 0 && *err > tol) return MS_OK; /* not taken */
  }
  /* the converged state and its own length error */
  ms__state_trial(st, np, im->u, 1.0, im->tpos, im->taxes);
  const ms__scene *sc = &s->scene.sc;
  double len_err = ms__elastica_length_error(sc->nlinks, sc->links, im->tpos, im->taxes, sc->radius);
  e = ms__stepper_check_state(s, im->tpos, im->taxes, len_err);
  if (e != MS_OK) return e;
  /* the generalised velocity the step used: W = (u - u_hist) / (c h) */
  for (size_t i = 0; i < nd; i++) im->w[i] = (im->u[i] - im->u_hist[i]) / im->ch;
  ms__unpack6(np, im->w, st->vel, st->rot);
  memcpy(st->inc2, st->inc, nd * sizeof(double));
  memcpy(st->inc, im->u, nd * sizeof(double));
  st->hist = first ? 1 : (st->hist < 2 ? st->hist + 1 : 2);
  st->last_h2 = first ? 0.0 : st->last_h;
  ms__jacobian_age_step(im->jac);
  ms__stepper_accept(s, im->tpos, im->taxes, h, len_err);
  return MS_OK;
}

static int retryable(ms_status st) {
  return st == MS_ERR_NOCONV || st == MS_ERR_UNSTABLE || st == MS_ERR_LENGTH ||
         st == MS_ERR_OVERLAP;
}

/* One step of size h, split when an attempt fails: a failed attempt is
 * retried at half the size, a success lets the next piece grow by at most a
 * factor of two (the BDF2 ratio limit), down to h / 2^MS_MAX_HALVINGS.
 * The straight start in an oblique field, for one, has an initial layer far
 * faster than the beat that no step of a beat-resolving size can follow. */
#define MS_MAX_HALVINGS 12
ms_status ms__step_implicit(ms_stepper *s, double h) {
  /* a failure anywhere, after accepted pieces too, is undone by the driver
   * (ms__stepper_end) */
  ms__state *st = &s->st;
  double t_end = st->t + h, cur = h, err;
  while (1) {
    /* t_end - t may differ from the intended piece by an ulp: a remainder
     * below 1e-9 h belongs to this piece, never to a piece of its own */
    double rem = t_end - st->t;
    int last = cur >= rem - 1e-9 * h;
    double piece = last ? rem : cur;
    if (!last && st->last_h > 0 && piece > 2 * st->last_h) piece = 2 * st->last_h;
    ms_status e = attempt(s, piece, 0.0, &err);
    if (e == MS_OK) {
      if (last) {
        st->t = t_end; /* land exactly on t + h */
        return MS_OK;
      }
      cur = 2 * piece;
      continue;
    }
    st->rejected++;
    cur = 0.5 * piece;
    if (!retryable(e) || cur < h / (double)(1 << MS_MAX_HALVINGS)) {
      if (retryable(e)) {
        char why[MS_MSG_LEN];
        snprintf(why, sizeof why, "%s", s->msg);
        ms__fail(s->msg, e, "%s; still failing at h / %d", why, 1 << MS_MAX_HALVINGS);
      }
      return e;
    }
  }
}

/* The step size controller: the factor for the next step from this step's
 * error, 0.9 (tol / err)^(1/3), within [0.2, 2] (the upper bound is BDF2's
 * ratio limit, the lower one keeps a single bad estimate from collapsing the
 * step). */
static double step_factor(double err, double tol) {
  if (!(err > 0)) return 2.0;
  double f = 0.9 * cbrt(tol / err);
  return f < 0.2 ? 0.2 : f > 2.0 ? 2.0 : f;
}

ms_status ms__step_adaptive(ms_stepper *s, double h_limit) {
  ms__state *st = &s->st;
  double tol = s->p.tol, err;
  if (!ms__time_resolves(st->t, st->h_next))
    return ms__fail(s->msg, MS_ERR_STATE,
                    "the time t = %.17g is more than 2^32 adaptive steps of %g from 0: the time "
                    "(a double) cannot follow such steps; start the clock near 0 (the field's "
                    "phase sets the origin)",
                    st->t, st->h_next);
  double h = st->h_next < h_limit ? st->h_next : h_limit;
  /* the smallest step: a 1e-12 of a period, and one the time can follow */
  double h_min = 1e-12 * s->scene.period;
  if (fabs(st->t) / MS_TIME_STEPS_MAX > h_min) h_min = fabs(st->t) / MS_TIME_STEPS_MAX;
  while (1) {
    ms_status e = attempt(s, h, tol, &err);
    if (e == MS_OK && !(err > tol)) {
      /* taken: steps without an estimate (a start) keep their size */
      st->h_next = err < 0 ? h : h * step_factor(err, tol);
      return MS_OK;
    }
    st->rejected++;
    if (e != MS_OK && !retryable(e)) return e;
    /* too large an error: shrink by the controller (at least by 0.9); a
     * failed Newton iteration: by 4 */
    double f = step_factor(err, tol);
    h *= e == MS_OK ? (f < 0.9 ? f : 0.9) : 0.25;
    if (h < h_min) {
      /* keep the last attempt's reason (a particle at a wall, say) */
      char why[MS_MSG_LEN];
      snprintf(why, sizeof why, "%s", e == MS_OK ? "" : s->msg);
      return ms__fail(s->msg, e == MS_OK ? MS_ERR_NOCONV : e,
                      "adaptive step fell below %.3g at t = %.17g (tol = %.3g)%s%.120s", h_min,
                      st->t, tol, why[0] ? ": " : "", why);
    }
  }
}
