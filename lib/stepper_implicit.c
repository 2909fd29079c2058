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
 * The Newton matrix is I - c h M* K with K = df/du. The link part of K is
 * stiff and rotates with the links: a matrix even a few steps old is off by
 * (stiffness x rotation), enough to stall the iteration, so it is rebuilt
 * analytically at every step's predictor (and at the iterate when the
 * iteration stalls). The magnetic part is soft and costs 6 magnetic solves
 * per bead by central differences, so it is cached and refreshed every
 * MS_KMAG_MAX_AGE steps or on a stall. */
#include "elastica.h"
#include "lapack.h"
#include "stepper_internal.h"

#include <stdio.h>
#include <string.h>

/* Steps the cached magnetic Jacobian may serve before it is refreshed. */
#define MS_KMAG_MAX_AGE 20
/* An iteration whose updates shrink by less than this factor has stalled. */
#define MS_NEWTON_STALL 0.5
/* Newton matrix rebuilds at the current iterate allowed in one step. */
#define MS_NEWTON_REBUILDS 3

void ms__implicit_trial_state(const ms_stepper *s, const double *u, double scale, double *pos,
                              double *axes) {
  for (size_t i = 0; i < s->np; i++) {
    double phi[3];
    for (int k = 0; k < 3; k++) {
      pos[3 * i + k] = s->pos[3 * i + k] + scale * u[6 * i + k];
      phi[k] = scale * u[6 * i + 3 + k];
    }
    ms__rotate_frame(phi, s->axes + 9 * i, axes + 9 * i);
  }
}

static void pack(size_t np, const double *a, const double *b, double *g) {
  for (size_t i = 0; i < np; i++)
    for (int k = 0; k < 3; k++) {
      g[6 * i + k] = a[3 * i + k];
      g[6 * i + 3 + k] = b[3 * i + k];
    }
}

static void unpack(size_t np, const double *g, double *a, double *b) {
  for (size_t i = 0; i < np; i++)
    for (int k = 0; k < 3; k++) {
      a[3 * i + k] = g[6 * i + k];
      b[3 * i + k] = g[6 * i + 3 + k];
    }
}

/* The unit of unknown i: the smallest radius for a position, one radian for
 * a rotation. Every norm, and the Newton matrix, sees the unknowns in these
 * units, so that a scene and its rescaled copy take the same steps. */
static double dof_unit(const ms_stepper *s, size_t i) {
  return (i % 6) < 3 ? s->min_radius : 1.0;
}

/* res = u - u_hist - ch W(u); W left in s->w. W is the mobility frozen at
 * the state s->xpos applied to the forces of the trial state. */
static ms_status residual(ms_stepper *s, double tn, double ch, const double *u, double *res) {
  double len_err;
  ms__implicit_trial_state(s, u, 1.0, s->tpos, s->taxes);
  ms_status st = ms__stepper_forces(s, s->tpos, s->taxes, tn, &len_err);
  if (st != MS_OK) return st;
  double c0 = ms__clock();
  pack(s->np, s->force, s->torque, s->gen);
  st = ms__mobility_apply(s->mob, s->gen, s->w);
  s->prof[MS__P_MOBILITY] += ms__clock() - c0;
  if (st != MS_OK) return ms__fail(s->msg, st, "%s", ms__mobility_error(s->mob));
  c0 = ms__clock();
  for (size_t i = 0; i < s->ndof; i++) res[i] = u[i] - s->u_hist[i] - ch * s->w[i];
  s->prof[MS__P_LINALG] += ms__clock() - c0;
  return MS_OK;
}

/* K and Kmag are block diagonal by swimmer (links and the kept magnetic
 * terms act within one); the blocks between swimmers are zero from their
 * allocation and never written, so only the swimmers' own blocks are
 * cleared and summed: half the memory traffic for two swimmers. */
static void zero_own_blocks(const ms_stepper *s, double *A) {
  size_t nd = s->ndof;
  for (size_t g = 0; g < s->nswim; g++) {
    size_t g0 = 6 * s->scene.first[g], g1 = 6 * s->scene.first[g + 1];
    for (size_t c = g0; c < g1; c++) memset(A + c * nd + g0, 0, (g1 - g0) * sizeof(double));
  }
}

/* K += Kmag over the swimmers' own blocks. */
static void add_kmag(ms_stepper *s) {
  size_t nd = s->ndof;
  for (size_t g = 0; g < s->nswim; g++) {
    size_t g0 = 6 * s->scene.first[g], g1 = 6 * s->scene.first[g + 1];
    for (size_t c = g0; c < g1; c++)
      for (size_t r = g0; r < g1; r++) s->K[c * nd + r] += s->Kmag[c * nd + r];
  }
}

/* The link part of K at the trial state in s->tpos / s->taxes, into s->K. */
static void link_jacobian(ms_stepper *s) {
  double c0 = ms__clock();
  size_t nd = s->ndof;
  zero_own_blocks(s, s->K);
  for (size_t l = 0; l < s->scene.nlinks; l++) {
    const ms__link *L = &s->scene.links[l];
    double B[144];
    ms__elastica_link_jacobian(L, s->penalty[l], s->tpos, s->taxes, s->scene.radius, B);
    size_t base[2] = {6 * L->i, 6 * L->j};
    /* B is row-major over (F_i, tau_i, F_j, tau_j) x (dY_i, dphi_i, dY_j, dphi_j) */
    for (int r = 0; r < 12; r++)
      for (int c = 0; c < 12; c++)
        s->K[(base[c / 6] + c % 6) * nd + base[r / 6] + r % 6] += B[12 * r + c];
  }
  s->prof[MS__P_JACOBIAN] += ms__clock() - c0;
}

/* The magnetic part of K at positions s->tpos and time tn, into s->Kmag.
 * Magnetic forces depend on bead positions only: central differences with a
 * step of 1e-6 radii (truncation ~ 1e-12 relative, round-off ~ 1e-10). Only
 * the rows of a bead's own swimmer are kept: forces between swimmers fall
 * off as r^-4 from at least two sphere radii apart, a thousandth of the
 * neighbour coupling, and leaving them out keeps K sparse and lets each
 * swimmer's differences be taken on its dipoles alone (s->mag_solo), whose
 * solves are far smaller than the scene's. */
static ms_status magnetic_jacobian(ms_stepper *s, double tn) {
  double c0 = ms__clock();
  size_t nd = s->ndof;
  double H[3];
  ms_status st = ms_field_eval(s->field, tn, H);
  if (st != MS_OK) return ms__fail(s->msg, st, "field evaluation at t = %.17g failed", tn);
  if (s->kmag_guard && !s->kmag_swapped) {
    /* within a step: keep the last good Jacobian in the spare buffer */
    double *k = s->Kmag;
    s->Kmag = s->Kmag_spare;
    s->Kmag_spare = k;
    s->kmag_swapped = 1;
  }
  s->have_kmag = 0; /* until it is complete */
  zero_own_blocks(s, s->Kmag);
  double eps = 1e-6 * s->min_radius;
  for (size_t g = 0; g < s->nswim; g++) {
    size_t i0 = s->scene.first[g], i1 = s->scene.first[g + 1];
    ms__mag *m = s->mag_solo ? s->mag_solo[g] : s->mag;
    size_t off = s->mag_solo ? 3 * i0 : 0; /* the solo solves see their swimmer only */
    for (size_t i = i0; i < i1; i++) {
      if (s->scene.chi[i] == 0.0) continue;
      for (int k = 0; k < 3; k++) {
        double keep = s->tpos[3 * i + k];
        s->tpos[3 * i + k] = keep + eps;
        st = ms__mag_forces(m, s->tpos + off, H, s->mu0, s->fd_plus + off);
        if (st == MS_OK) {
          s->tpos[3 * i + k] = keep - eps;
          st = ms__mag_forces(m, s->tpos + off, H, s->mu0, s->fd_minus + off);
        }
        s->tpos[3 * i + k] = keep;
        if (st != MS_OK)
          return ms__fail(s->msg, st, "magnetic Jacobian of swimmer %zu (its own numbering): %s", g,
                          ms__mag_error(m));
        double *col = s->Kmag + (6 * i + k) * nd;
        for (size_t q = i0; q < i1; q++)
          for (int c = 0; c < 3; c++)
            col[6 * q + c] = (s->fd_plus[3 * q + c] - s->fd_minus[3 * q + c]) / (2 * eps);
      }
    }
  }
  s->have_kmag = 1;
  s->kmag_age = 0;
  s->prof[MS__P_JACOBIAN] += ms__clock() - c0;
  return MS_OK;
}

ms_status ms__implicit_force_jacobian(ms_stepper *s, double t, const double *u) {
  ms__implicit_trial_state(s, u, 1.0, s->tpos, s->taxes);
  link_jacobian(s);
  ms_status st = magnetic_jacobian(s, t);
  if (st != MS_OK) return st;
  add_kmag(s);
  return MS_OK;
}

/* J = I - ch M K at the trial state of u (magnetic part refreshed when asked
 * or stale), LU-factorised in single precision (single = 1) or double.
 * What is factorised is D^-1 J D, D = diag(dof_unit): partial pivoting
 * compares the entries of a column, which in J carry the units of the
 * unknowns (a position row against a rotation row), so without D the pivots,
 * and with them the single-precision rounding, depend on the length unit.
 *
 * Single precision halves the O(n^3) factorisation, which dominates
 * scenes of several swimmers, and costs no accuracy: the residual stays in
 * double, so the iteration still converges to the double-precision
 * solution, at a rate of about cond(J) x 6e-8 per iteration instead of
 * quadratically. cond(J) ~ c h lambda_max (the stiffest link rate), 2e4 at
 * the default step: 1e-3 per iteration. Where a step is so large that this
 * rate stalls the iteration, the rebuild is in double. */
static ms_status build_newton_matrix(ms_stepper *s, double tn, double ch, const double *u,
                                     int refresh_mag, int single) {
  size_t nd = s->ndof;
  ms__implicit_trial_state(s, u, 1.0, s->tpos, s->taxes);
  if (refresh_mag || !s->have_kmag || s->kmag_age >= MS_KMAG_MAX_AGE) {
    ms_status st = magnetic_jacobian(s, tn);
    if (st != MS_OK) return st;
  }
  link_jacobian(s);
  double c0 = ms__clock();
  add_kmag(s);
  int n = (int)nd, info = 0, one = 1;
  s->lu_single = single;
  const float *Mf = NULL;
  const double *M = NULL;
  /* the matrix forms of the frozen mobility: in single, or in double (for
   * the split unbounded mobility the whole M, whose residual then uses it) */
  ms_status st = single ? ms__mobility_matrix_single(s->mob, &Mf)
                        : ms__mobility_matrix_double(s->mob, &M);
  s->prof[MS__P_MOBILITY] += ms__clock() - c0;
  if (st != MS_OK) return ms__fail(s->msg, st, "mobility: %s", ms__mobility_error(s->mob));
  c0 = ms__clock();
  if (single) {
    /* K is block diagonal by swimmer (links and the magnetic part act
     * within one), so J's columns of swimmer g are I - ch M[:, g] K_gg: one
     * single-precision product per swimmer, at matrix-product speed */
    for (size_t g = 0; g < s->nswim; g++) {
      size_t g0 = 6 * s->scene.first[g], m = 6 * s->scene.first[g + 1] - g0;
      for (size_t c = 0; c < m; c++)
        for (size_t r = 0; r < m; r++) s->Kf[c * m + r] = (float)s->K[(g0 + c) * nd + g0 + r];
      int mi = (int)m;
      float alpha = (float)-ch, beta = 0.0f;
      sgemm_("N", "N", &n, &mi, &mi, &alpha, Mf + g0 * nd, &n, s->Kf, &mi, &beta,
             s->Jf + g0 * nd, &n);
    }
    for (size_t c = 0; c < nd; c++) s->Jf[c * nd + c] += 1.0f;
    if (s->min_radius != 1.0) /* D = I otherwise: nothing to scale */
      for (size_t c = 0; c < nd; c++)
        for (size_t r = 0; r < nd; r++)
          s->Jf[c * nd + r] *= (float)(dof_unit(s, c) / dof_unit(s, r));
    sgetrf_(&n, &n, s->Jf, &n, s->ipiv, &info);
    s->prof[MS__P_LINALG] += ms__clock() - c0;
    s->jac_builds++;
    if (info != 0)
      return ms__fail(s->msg, MS_ERR_LINALG, "Newton matrix is singular (sgetrf info %d)", info);
    return MS_OK;
  }
  /* in double: column by column over the nonzeros of K (the links couple
   * neighbours only and the magnetic part acts on bead positions within a
   * swimmer, so K has a few dozen nonzeros per column) */
  for (size_t c = 0; c < nd; c++) {
    double *jc = s->J + c * nd;
    const double *kc = s->K + c * nd;
    memset(jc, 0, nd * sizeof(double));
    for (size_t r = 0; r < nd; r++) {
      if (kc[r] == 0.0) continue;
      double a = -ch * kc[r];
      daxpy_(&n, &a, M + r * nd, &one, jc, &one);
    }
    jc[c] += 1.0;
    if (s->min_radius != 1.0)
      for (size_t r = 0; r < nd; r++) jc[r] *= dof_unit(s, c) / dof_unit(s, r);
  }
  dgetrf_(&n, &n, s->J, &n, s->ipiv, &info);
  s->prof[MS__P_LINALG] += ms__clock() - c0;
  s->jac_builds++;
  if (info != 0)
    return ms__fail(s->msg, MS_ERR_LINALG, "Newton matrix is singular (dgetrf info %d)", info);
  return MS_OK;
}

/* Largest update in units of dof_unit. */
static double update_norm(const ms_stepper *s, const double *du) {
  double m = 0.0;
  for (size_t i = 0; i < s->ndof; i++) {
    double v = fabs(du[i]) / dof_unit(s, i);
    if (!(v <= m)) m = v; /* NaN wins */
  }
  return m;
}

/* Euclidean norm of a residual in units of dof_unit (its entries are
 * increments, like the unknowns). */
static double res_norm(const ms_stepper *s, const double *v) {
  double m = 0.0;
  for (size_t i = 0; i < s->ndof; i++) {
    double x = v[i] / dof_unit(s, i);
    m += x * x;
  }
  return sqrt(m);
}

/* Newton iterations from the predictor in s->pred, with a backtracking line
 * search on |res| (the straight start in an oblique field has a fast initial
 * layer where full steps overshoot), and the matrix rebuilt at the iterate
 * when the updates stop shrinking fast or the search fails. */
static ms_status newton(ms_stepper *s, double tn, double ch) {
  size_t nd = s->ndof;
  memcpy(s->u, s->pred, nd * sizeof(double));
  ms_status st = build_newton_matrix(s, tn, ch, s->u, 0, 1);
  if (st != MS_OK) return st;
  st = residual(s, tn, ch, s->u, s->res);
  if (st != MS_OK) return st;
  double rnorm = res_norm(s, s->res), prev = INFINITY;
  int n = (int)nd, one = 1, info = 0, rebuilds = 0, since = 0;
  for (int it = 0; it < s->p.newton_max_iter * (1 + MS_NEWTON_REBUILDS); it++) {
    double c0 = ms__clock();
    /* the factorised matrix is D^-1 J D (D = diag(dof_unit)): solve for D^-1 du */
    if (s->lu_single) {
      for (size_t i = 0; i < nd; i++) s->rf[i] = (float)(s->res[i] / dof_unit(s, i));
      sgetrs_("N", &n, &one, s->Jf, &n, s->ipiv, s->rf, &n, &info);
      for (size_t i = 0; i < nd; i++) s->du[i] = s->rf[i] * dof_unit(s, i);
    } else {
      for (size_t i = 0; i < nd; i++) s->du[i] = s->res[i] / dof_unit(s, i);
      dgetrs_("N", &n, &one, s->J, &n, s->ipiv, s->du, &n, &info);
      for (size_t i = 0; i < nd; i++) s->du[i] *= dof_unit(s, i);
    }
    s->prof[MS__P_LINALG] += ms__clock() - c0;
    double lambda = 1.0, tnorm = INFINITY;
    int accepted = 0;
    for (int ls = 0; ls < 8; ls++, lambda *= 0.5) {
      for (size_t i = 0; i < nd; i++) s->u_try[i] = s->u[i] - lambda * s->du[i];
      st = residual(s, tn, ch, s->u_try, s->res_try);
      if (st == MS_OK) {
        tnorm = res_norm(s, s->res_try);
        if (tnorm <= (1 - 1e-4 * lambda) * rnorm || tnorm == 0.0) {
          accepted = 1;
          break;
        }
      }
    }
    double full = update_norm(s, s->du), nrm = lambda * full;
    if (accepted) {
      memcpy(s->u, s->u_try, nd * sizeof(double));
      memcpy(s->res, s->res_try, nd * sizeof(double));
      rnorm = tnorm;
      if (nrm < s->p.newton_tol) return MS_OK;
    } else if (full < s->p.newton_tol) {
      return MS_OK; /* the whole update is below tolerance: the residual is at round-off */
    }
    since++;
    if (!accepted || (since > 1 && nrm > MS_NEWTON_STALL * prev) ||
        since >= s->p.newton_max_iter) {
      if (rebuilds == MS_NEWTON_REBUILDS) break;
      rebuilds++;
      st = build_newton_matrix(s, tn, ch, s->u, 1, 0);
      if (st != MS_OK) return st;
      since = 0;
      prev = INFINITY;
      continue;
    }
    prev = nrm;
  }
  s->msg[0] = '\0';
  return ms__fail(s->msg, MS_ERR_NOCONV,
                  "Newton iteration did not converge in the step from t = %.17g (c h = %.3g); "
                  "reduce dt",
                  s->t, ch);
}

/* Milne's estimate of BDF2's local error, -(2/9) h^3 x''', from the distance
 * to the quadratic extrapolation of the last three states, whose own error
 * is -h^3 x''': (2/7) |u - pred| (constant-step constants; the controller's
 * safety factor covers varying steps). */
#define MS_MILNE (2.0 / 7.0)

/* The predictor for a step h from the history: quadratic extrapolation
 * through the last three states when there are three, linear through two,
 * none at a (re)start. Returns 1 when it is quadratic. */
static int predictor(ms_stepper *s, double h, int first) {
  size_t nd = s->ndof;
  if (first) {
    memset(s->pred, 0, nd * sizeof(double));
    return 0;
  }
  double h1 = s->last_h, h2 = s->last_h2;
  if (s->hist < 2 || !(h2 > 0)) {
    for (size_t i = 0; i < nd; i++) s->pred[i] = h / h1 * s->inc[i];
    return 0;
  }
  /* Newton form at t_k: p(t_k + h) - x_k = h d1 + h (h + h1) dd */
  for (size_t i = 0; i < nd; i++) {
    double d1 = s->inc[i] / h1, d0 = s->inc2[i] / h2, dd = (d1 - d0) / (h1 + h2);
    s->pred[i] = h * d1 + h * (h + h1) * dd;
  }
  return 1;
}

/* One BDF2 (or restarting backward-Euler) step of size h. With tol > 0 the
 * step is checked against the local error estimate and, when it exceeds
 * tol, not taken: *err says by how much (err < 0: no estimate). */
static ms_status attempt(ms_stepper *s, double h, double tol, double *err) {
  size_t nd = s->ndof;
  double tn = s->t + h;
  *err = -1.0;
  /* a step more than twice the last restarts the history (BDF2's variable
   * step formula loses zero-stability above a ratio of 1 + sqrt 2) */
  int first = s->last_h == 0.0 || h > 2.0 * s->last_h;
  double r = first ? 0.0 : h / s->last_h;
  double c_hist = first ? 0.0 : r * r / (1 + 2 * r);
  double ch = (first ? 1.0 : (1 + r) / (1 + 2 * r)) * h;
  for (size_t i = 0; i < nd; i++) s->u_hist[i] = c_hist * s->inc[i];
  int quadratic = predictor(s, h, first);
  /* mobility frozen at the state extrapolated to tn (the current one at the start) */
  ms__implicit_trial_state(s, s->inc, first ? 0.0 : r, s->xpos, s->xaxes);
  double c0 = ms__clock();
  ms_status st = ms__mobility_freeze(s->mob, s->xpos);
  s->prof[MS__P_MOBILITY] += ms__clock() - c0;
  if (st != MS_OK)
    return ms__fail(s->msg, st, "mobility at t = %.17g: %s", tn, ms__mobility_error(s->mob));
  st = newton(s, tn, ch);
  if (st != MS_OK) return st;
  if (quadratic) {
    for (size_t i = 0; i < nd; i++) s->du[i] = s->u[i] - s->pred[i];
    *err = MS_MILNE * update_norm(s, s->du);
    if (tol > 0 && *err > tol) return MS_OK; /* not taken */
  }
  /* the converged state and its own length error */
  ms__implicit_trial_state(s, s->u, 1.0, s->tpos, s->taxes);
  double len_err = ms__elastica_length_error(s->scene.nlinks, s->scene.links, s->tpos, s->taxes,
                                             s->scene.radius);
  st = ms__stepper_check_state(s, s->tpos, s->taxes, len_err);
  if (st != MS_OK) return st;
  /* the generalised velocity the step used: W = (u - u_hist) / (c h) */
  for (size_t i = 0; i < nd; i++) s->w[i] = (s->u[i] - s->u_hist[i]) / ch;
  unpack(s->np, s->w, s->vel, s->rot);
  memcpy(s->inc2, s->inc, nd * sizeof(double));
  memcpy(s->inc, s->u, nd * sizeof(double));
  s->hist = first ? 1 : (s->hist < 2 ? s->hist + 1 : 2);
  s->last_h2 = first ? 0.0 : s->last_h;
  s->kmag_age++;
  ms__stepper_accept(s, s->tpos, s->taxes, h, len_err);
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
  double t_end = s->t + h, cur = h, err;
  while (1) {
    /* t_end - t may differ from the intended piece by an ulp: a remainder
     * below 1e-9 h belongs to this piece, never to a piece of its own */
    double rem = t_end - s->t;
    int last = cur >= rem - 1e-9 * h;
    double piece = last ? rem : cur;
    if (!last && s->last_h > 0 && piece > 2 * s->last_h) piece = 2 * s->last_h;
    ms_status st = attempt(s, piece, 0.0, &err);
    if (st == MS_OK) {
      if (last) {
        s->t = t_end; /* land exactly on t + h */
        return MS_OK;
      }
      cur = 2 * piece;
      continue;
    }
    s->rejected++;
    cur = 0.5 * piece;
    if (!retryable(st) || cur < h / (double)(1 << MS_MAX_HALVINGS)) {
      if (retryable(st)) {
        char why[MS_MSG_LEN];
        snprintf(why, sizeof why, "%s", s->msg);
        ms__fail(s->msg, st, "%s; still failing at h / %d", why, 1 << MS_MAX_HALVINGS);
      }
      return st;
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
  double tol = s->p.tol, err;
  if (!ms__time_resolves(s->t, s->h_next))
    return ms__fail(s->msg, MS_ERR_STATE,
                    "the time t = %.17g is more than 2^32 adaptive steps of %g from 0: the time "
                    "(a double) cannot follow such steps; start the clock near 0 (the field's "
                    "phase sets the origin)",
                    s->t, s->h_next);
  double h = s->h_next < h_limit ? s->h_next : h_limit;
  /* the smallest step: a 1e-12 of a period, and one the time can follow */
  double h_min = 1e-12 * s->period;
  if (fabs(s->t) / MS_TIME_STEPS_MAX > h_min) h_min = fabs(s->t) / MS_TIME_STEPS_MAX;
  while (1) {
    ms_status st = attempt(s, h, tol, &err);
    if (st == MS_OK && !(err > tol)) {
      /* taken: steps without an estimate (a start) keep their size */
      s->h_next = err < 0 ? h : h * step_factor(err, tol);
      return MS_OK;
    }
    s->rejected++;
    if (st != MS_OK && !retryable(st)) return st;
    /* too large an error: shrink by the controller (at least by 0.9); a
     * failed Newton iteration: by 4 */
    double f = step_factor(err, tol);
    h *= st == MS_OK ? (f < 0.9 ? f : 0.9) : 0.25;
    if (h < h_min) {
      /* keep the last attempt's reason (a particle at a wall, say) */
      char why[MS_MSG_LEN];
      snprintf(why, sizeof why, "%s", st == MS_OK ? "" : s->msg);
      return ms__fail(s->msg, st == MS_OK ? MS_ERR_NOCONV : st,
                      "adaptive step fell below %.3g at t = %.17g (tol = %.3g)%s%.120s", h_min,
                      s->t, tol, why[0] ? ": " : "", why);
    }
  }
}
