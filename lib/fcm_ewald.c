/* Periodic FCM by an Ewald split (fcm_ewald.h, docs/fcm_periodic.md).
 *
 * Every FCM pair coupling is G(k) exp(-k^2 s^2/2) in Fourier space (eqs.
 * 12-18 with the envelopes 14-15). Hasimoto's screen splits it into a grid
 * part, per-particle Gaussians of variance sigma^2 + c on a grid set by c,
 * and a real-space part that decays like a Gaussian of variance s^2 + 2c
 * (ewald_kernel.h). The splitting rule picks c (and tau, the share of the
 * Gaussians applied in Fourier space) by a cost model, and the grid, the
 * stencils and the cut-off from one tolerance by an error model per part. */
#include "fcm_ewald.h"

#include "ewald_grid.h"
#include "ewald_kernel.h"
#include "ewald_real.h"
#include "fcm_kernels.h"
#include "spectral_grid.h"
#include "stresslet_cg.h"
#include "workspace.h"

#include <fftw3.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

struct ms__ewald {
  size_t n;
  ms_fcm_level level;
  double eta, cg_tol;
  int cg_max;
  ms__ewald_split sp;
  double *radius;
  ms__ewald_grid *grid;
  ms__ewald_real *real; /* NULL when c = 0 */
  /* workspace */
  double *vg, *og, *eg;                 /* grid part: 3n 3n 9n */
  double *vr, *orr, *er;                /* real part: 3n 3n 5n (minus the strain) */
  double *va, *oa, *vt, *ot, *s9, *t5;  /* 3n 3n 3n 3n 9n 5n */
  double *cx, *cr, *cz, *cp, *cq, *pre; /* 5n each, pre: n */
  double *vd, *vx;                      /* n each: the grid's spreading variances */
  ms__wksp wk;
  double t_real;
  int iters;
  double resid;
};

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void ms__ewald_opts_default(ms__ewald_opts *o) {
  if (!o) return;
  o->c = 0;
  o->theta = -1;
  o->no_real = 0;
  o->tol_real = o->tol_res = o->tol_trunc = 0;
  o->fftw_flags = FFTW_ESTIMATE;
}

/* ---- The splitting rule (docs/fcm_periodic.md, "The Ewald split") ----
 * Three error sources, each given a third of tol, every one measured as
 * the worst entry of the grand mobility relative to the self term of its
 * block at the smaller radius:
 * - real-space cut-off: the dropped couplings are those beyond r_c, whose
 *   largest entry ms__ewald_real_max finds from the closed forms (no model
 *   constant); the tables of the kernel are held to a tenth of that.
 * - grid resolution: aliasing of the stencils' spectrum. For spread
 *   variance v and total variance V = sigma^2 + c of the worst block (Xi-Xi
 *   with dipoles, Delta-Xi at the forces level), the aliased product is
 *   largest at exponent x = (pi/dx)^2 v (2V - v) / V (= (pi/dx)^2 V without
 *   deconvolution, the spectral backend's x); error C_RES x exp(-x).
 * - stencil truncation at hw sqrt(v_Delta): C_TRUNC erfc(hw / sqrt2).
 * The grid samples Gaussians as the spectral backend's does, so its
 * constants carry over: C_RES and C_TRUNC are taken as 2, above the
 * largest ratios measured for it (0.98 and 1.37, docs/fcm_periodic.md
 * section 3); the entry-wise tests at every decade confirm the budget. */
#define E_RES 2.0
#define E_TRUNC 2.0

static double solve_erfc(double q) { /* C erfc(h / sqrt2) = q */
  double lo = 0, hi = 40;
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi);
    if (E_TRUNC * erfc(mid / sqrt(2.0)) > q)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

/* Cost model, rough seconds per operation on one core of the development
 * machine: per real-space neighbour at each level, per stencil point
 * (spreading and averaging), per M log2 M of the grid (three forward and
 * three inverse transforms and the multiplier). Only their ratios steer
 * the choice of the screen; a poor ratio costs time, never accuracy
 * (examples/bench_ewald prints the split chosen and where the time goes). */
static const double COST_PAIR[3] = {12e-9, 22e-9, 250e-9};
static const double COST_POINT[3] = {3e-9, 6e-9, 6e-9};
#define COST_FFT 1.2e-9

ms_status ms__ewald_choose(const ms_fluid_params *p, size_t n, const double *radii,
                           const ms__ewald_opts *o, ms__ewald_split *out, char *msg) {
  ms__ewald_opts opt;
  ms__ewald_opts_default(&opt);
  if (o) opt = *o;
  const int lev = (int)p->level;
  const double tol = p->grid_tol;
  double amin = INFINITY, amax = 0;
  for (size_t i = 0; i < n; i++) {
    amin = fmin(amin, radii[i]);
    amax = fmax(amax, radii[i]);
  }
  /* the distinct radii and their counts (the stencil cost of each), the
   * largest ones merged beyond 64 */
  double crad[64];
  size_t ccount[64];
  int ncls = 0;
  for (size_t i = 0; i < n; i++) {
    int k = 0;
    while (k < ncls && crad[k] != radii[i]) k++;
    if (k == ncls) {
      if (ncls < 64) {
        crad[ncls] = radii[i];
        ccount[ncls++] = 0;
      } else {
        k = 0; /* beyond 64 radii: count it with the first, at the largest radius */
        crad[0] = fmax(crad[0], radii[i]);
      }
    }
    ccount[k]++;
  }
  const ms__fcm_width wmin = ms__fcm_widths(amin), wmax = ms__fcm_widths(amax);
  const double sx2 = wmin.x * wmin.x, sd2 = wmin.d * wmin.d, sdmax2 = wmax.d * wmax.d;
  const double b_real = opt.tol_real > 0 ? opt.tol_real : tol / 3;
  const double x_req = ms__solve_xexp(E_RES, opt.tol_res > 0 ? opt.tol_res : tol / 3);
  const double hw_req = solve_erfc(opt.tol_trunc > 0 ? opt.tol_trunc : tol / 3);
  const double vol = p->box[0] * p->box[1] * p->box[2];
  double lmin = fmin(p->box[0], fmin(p->box[1], p->box[2]));
  int user_grid = p->grid[0] > 0;
  double udx = 0;
  if (user_grid)
    for (int d = 0; d < 3; d++) udx = fmax(udx, p->box[d] / p->grid[d]);
  /* the conservative real-space bound: the widest pair, the smallest radius */
  const double s2w[4] = {2 * sdmax2, wmax.d * wmax.d + wmax.x * wmax.x,
                         wmax.x * wmax.x + wmax.d * wmax.d, 2 * wmax.x * wmax.x};

  ms__ewald_split best;
  memset(&best, 0, sizeof best);
  best.cost = INFINITY;
  int fine_grid = 0, grid_ok = 0; /* some candidate passed everything / the grid test */
  double need_support = 0;
  /* candidate screens: 0, then geometric in sigma_Xi^2 until the grid
   * would be coarser than 8 points on the shortest side (all of them: the
   * cost is not unimodal in the screen, a narrow one adds pairs before the
   * grid can coarsen) */
  for (int kc = -1; kc < 200; kc++) {
    double c = kc < 0 ? 0 : sx2 * 0.05 * pow(2.0, kc / 3.0);
    if (opt.no_real && c > 0) break;
    if (opt.c > 0) {
      if (kc > 0) break;
      c = opt.c * sx2;
    }
    if (c > 0 && sqrt(c) > lmin) break;
    double rc = 0;
    if (c > 0) rc = ms__ewald_cutoff(s2w, c, amin, lev, vol, b_real);
    for (int kt = 0; kt < 4; kt++) {
      double theta = opt.theta >= 0 ? opt.theta : 0.2 * kt;
      if (opt.theta >= 0 && kt > 0) break;
      double VX = sx2 + c, VD = sd2 + c;
      double tau = theta * VX;
      double Vt = lev == 1 ? 0.5 * (VX + VD) : VX, vs = Vt - tau;
      double g = vs * (2 * Vt - vs) / Vt;
      double h = M_PI * sqrt(g / x_req);
      int ng[3];
      double dxmax = 0;
      if (user_grid) {
        if (udx > h * (1 + 1e-9)) continue;
        grid_ok = 1;
        for (int d = 0; d < 3; d++) ng[d] = p->grid[d];
        dxmax = udx;
      } else {
        int fits = 1;
        for (int d = 0; d < 3; d++) {
          double want = ceil(p->box[d] / h * (1 - 1e-12));
          if (!(want <= 4096)) fits = 0;
          ng[d] = fits ? (int)ms__smooth_up(want < 8 ? 8 : (long)want) : 8;
          dxmax = fmax(dxmax, p->box[d] / ng[d]);
        }
        if (!fits) continue;
      }
      /* stencils: half-width hw sqrt(v_Delta) of every particle */
      double vd0 = sd2 + c - tau, hw = hw_req;
      int support;
      if (p->support > 0) {
        hw = p->support * dxmax / (2 * sqrt(vd0));
        if (hw < hw_req * (1 - 1e-9)) {
          need_support = fmax(need_support, ceil(2 * hw_req * sqrt(vd0) / dxmax - 1e-9));
          continue;
        }
        support = p->support;
      } else {
        support = (int)ceil(2 * hw * sqrt(vd0) / dxmax - 1e-9);
      }
      /* (a stencil wider than the box wraps onto itself: the periodic
       * images of the Gaussian, which is what the box means) */
      fine_grid = 1;
      /* cost */
      double M = (double)ng[0] * ng[1] * ng[2], pts = 0;
      for (int k = 0; k < ncls; k++) {
        double vdi = ms__fcm_widths(crad[k]).d;
        vdi = vdi * vdi + c - tau;
        double q = (double)ccount[k];
        for (int d = 0; d < 3; d++) q *= ceil(2 * hw * sqrt(vdi) / (p->box[d] / ng[d]) - 1e-9);
        pts += q;
      }
      double pairs =
          c > 0 ? (double)n * (1 + (double)(n - 1) / vol * 4 * M_PI / 3 * rc * rc * rc) : 0;
      double cost = COST_PAIR[lev - 1] * pairs + COST_POINT[lev - 1] * pts +
                    COST_FFT * M * log2(M > 2 ? M : 2);
      if (cost < best.cost) {
        best.c = c;
        best.tau = tau;
        best.rc = rc;
        for (int d = 0; d < 3; d++) best.ng[d] = ng[d];
        best.hw = hw;
        best.support = support;
        best.cost = cost;
        best.pairs = pairs;
      }
    }
  }
  if (!(best.cost < INFINITY)) {
    if (need_support > 0 && fine_grid == 0 && (!user_grid || grid_ok))
      return ms__fail(msg, MS_ERR_GRID,
                      "ewald: support %d points is too small for grid_tol %g (%.0f points needed)",
                      p->support, tol, need_support);
    if (user_grid)
      return ms__fail(msg, MS_ERR_GRID,
                      "ewald: grid %d x %d x %d (dx = %.3g) is too coarse for grid_tol %g at any "
                      "splitting width",
                      p->grid[0], p->grid[1], p->grid[2], udx, tol);
    return ms__fail(
        msg, MS_ERR_NOMEM,
        "ewald: box %g x %g x %g needs more than 4096 grid points a side at grid_tol %g", p->box[0],
        p->box[1], p->box[2], tol);
  }
  *out = best;
  return MS_OK;
}

/* ---- create / destroy ---- */

void ms__ewald_destroy(ms__ewald *e) {
  if (!e) return;
  ms__ewald_grid_destroy(e->grid);
  ms__ewald_real_destroy(e->real);
  ms__wksp_release(&e->wk);
  free(e);
}

ms_status ms__ewald_create(const ms_fluid_params *p, size_t n, const double *radii,
                           const ms__ewald_opts *o, ms__ewald **out, char *msg) {
  *out = NULL;
  ms__ewald_opts opt;
  ms__ewald_opts_default(&opt);
  if (o) opt = *o;
  if (n > (SIZE_MAX / 128) / sizeof(double))
    return ms__fail(msg, MS_ERR_NOMEM, "ewald: %zu particles is too many", n);
  ms__ewald_split sp;
  ms_status st = ms__ewald_choose(p, n, radii, &opt, &sp, msg);
  if (st != MS_OK) return st;
  ms__ewald *e = calloc(1, sizeof *e);
  if (!e) return ms__fail(msg, MS_ERR_NOMEM, "ewald: out of memory");
  e->n = n;
  e->level = p->level;
  e->eta = p->viscosity;
  e->cg_tol = p->stresslet_tol;
  e->cg_max = p->stresslet_iter_max;
  e->sp = sp;
  const ms__wksp_item items[] = {MS__WK(e->radius, n), MS__WK(e->vg, 3 * n), MS__WK(e->og, 3 * n),
                                 MS__WK(e->eg, 9 * n), MS__WK(e->vr, 3 * n), MS__WK(e->orr, 3 * n),
                                 MS__WK(e->er, 5 * n), MS__WK(e->va, 3 * n), MS__WK(e->oa, 3 * n),
                                 MS__WK(e->vt, 3 * n), MS__WK(e->ot, 3 * n), MS__WK(e->s9, 9 * n),
                                 MS__WK(e->t5, 5 * n), MS__WK(e->cx, 5 * n), MS__WK(e->cr, 5 * n),
                                 MS__WK(e->cz, 5 * n), MS__WK(e->cp, 5 * n), MS__WK(e->cq, 5 * n),
                                 MS__WK(e->pre, n),    MS__WK(e->vd, n),     MS__WK(e->vx, n)};
  if (ms__wksp_reserve(&e->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(e);
    return ms__fail(msg, MS_ERR_NOMEM, "ewald: out of memory for %zu particles", n);
  }
  double *vd = e->vd, *vx = e->vx;
  for (size_t i = 0; i < n; i++) {
    ms__fcm_width w = ms__fcm_widths(radii[i]);
    e->radius[i] = radii[i];
    vd[i] = w.d * w.d + sp.c - sp.tau;
    vx[i] = w.x * w.x + sp.c - sp.tau;
    /* CG preconditioner: the inverse self strain mobility 3/(20 pi eta a^3) */
    e->pre[i] = 20 * M_PI * e->eta * radii[i] * radii[i] * radii[i] / 3;
  }
  st = ms__ewald_grid_create(n, vd, vx, sp.ng, p->box, sp.hw, sp.c, sp.tau, e->eta, opt.fftw_flags,
                             &e->grid);
  if (st == MS_OK && sp.c > 0)
    st = ms__ewald_real_create(
        n, radii, p->box, sp.c, sp.rc, (int)p->level, e->eta,
        fmax((opt.tol_real > 0 ? opt.tol_real : p->grid_tol / 3) / 10, 1e-14), &e->real);
  if (st != MS_OK) {
    ms__ewald_destroy(e);
    if (st == MS_ERR_INVALID) /* the kernel tables: within reach of every grid_tol admitted */
      return ms__fail(msg, st, "ewald: the real-space tables cannot reach the accuracy asked");
    return ms__fail(msg, st, "ewald: out of memory for a %d x %d x %d grid and %zu particles",
                    sp.ng[0], sp.ng[1], sp.ng[2], n);
  }
  *out = e;
  return MS_OK;
}

const ms__ewald_split *ms__ewald_get_split(const ms__ewald *e) {
  return e ? &e->sp : NULL;
}

void ms__ewald_timings(const ms__ewald *e, double *real, double *spread, double *fft,
                       double *interp) {
  if (!e) return;
  if (real) *real = e->t_real;
  ms__ewald_grid_timings(e->grid, spread, fft, interp);
}

size_t ms__ewald_pairs(const ms__ewald *e) {
  return e ? ms__ewald_real_pairs(e->real) : 0;
}

size_t ms__ewald_bytes(const ms__ewald *e) {
  if (!e) return 0;
  return ms__ewald_grid_bytes(e->grid) + ms__ewald_real_bytes(e->real) + e->wk.bytes;
}

void ms__ewald_stats(const ms__ewald *e, int *iterations, double *residual) {
  if (!e) return;
  if (iterations) *iterations = e->iters;
  if (residual) *residual = e->resid;
}

/* ---- one pass ---- */

static void points(ms__ewald *e, const double *pos) {
  ms__ewald_grid_points(e->grid, pos);
  if (e->real) {
    double t0 = now();
    ms__ewald_real_points(e->real, pos);
    e->t_real += now() - t0;
  }
}

/* V, O (3n) and, if m5 is not NULL, minus the strain rates on the
 * orthonormal basis (5n), from F, T (3n) and the stresslets S5 (5n; its
 * row-major form in e->s9): the grid part plus the real-space part. */
static void pass(ms__ewald *e, const double *F, const double *T, const double *S5, double *V,
                 double *O, double *m5) {
  const size_t n = e->n;
  const double *S9 = NULL;
  if (S5) {
    for (size_t i = 0; i < n; i++) ms__fcm_5_to_sym(S5 + 5 * i, e->s9 + 9 * i);
    S9 = e->s9;
  }
  ms__ewald_grid_apply(e->grid, F, T, S9, V, O, m5 ? e->eg : NULL);
  if (m5)
    for (size_t i = 0; i < n; i++) {
      ms__fcm_sym_to5(e->eg + 9 * i, m5 + 5 * i);
      for (int k = 0; k < 5; k++) m5[5 * i + k] = -m5[5 * i + k];
    }
  if (!e->real) return;
  double t0 = now();
  ms__ewald_real_apply(e->real, F, T, S5, e->vr, e->orr, m5 ? e->er : NULL, 0);
  for (size_t k = 0; k < 3 * n; k++) {
    V[k] += e->vr[k];
    O[k] += e->orr[k];
  }
  if (m5)
    for (size_t k = 0; k < 5 * n; k++) m5[k] += e->er[k];
  e->t_real += now() - t0;
}

/* ---- full level: the stresslets of (16) by the shared preconditioned CG
 * (stresslet_cg.h) ---- -E(S) is, on the orthonormal basis, the symmetric
 * positive semi-definite grand mobility block M_SS (grid part J^T L J plus
 * the real part, both symmetric). On return va, oa hold V, Omega and cx the
 * stresslet coordinates. */
static void stresslet_mult(void *ctx, const double *x, double *vt, double *ot, double *q) {
  pass(ctx, NULL, NULL, x, vt, ot, q); /* q = M x */
}

static ms_status stresslet_solve(ms__ewald *e, const double *F, const double *T, const double *Sin,
                                 char *msg) {
  pass(e, F, T, NULL, e->va, e->oa, e->cq);
  /* cq = -E0: the strain from forces and torques */
  for (size_t k = 0; k < 5 * e->n; k++) e->cr[k] = -e->cq[k];
  ms__stresslet_cg c = {.n = e->n,
                        .tol = e->cg_tol,
                        .max_iter = e->cg_max,
                        .who = "ewald",
                        .pre = e->pre,
                        .x = e->cx,
                        .r = e->cr,
                        .z = e->cz,
                        .p = e->cp,
                        .q = e->cq,
                        .va = e->va,
                        .oa = e->oa,
                        .vt = e->vt,
                        .ot = e->ot,
                        .mult = stresslet_mult,
                        .ctx = e};
  ms_status st = ms__stresslet_cg_solve(&c, Sin, msg);
  e->iters = c.iters;
  e->resid = c.resid;
  return st;
}

static int all_finite(const double *v, size_t len) {
  for (size_t k = 0; k < len; k++)
    if (!isfinite(v[k])) return 0;
  return 1;
}

static ms_status check(const double *v, size_t len, const char *what, char *msg) {
  if (v && !all_finite(v, len))
    return ms__fail(msg, MS_ERR_NONFINITE, "ewald: non-finite %s", what);
  return MS_OK;
}

ms_status ms__ewald_solve(ms__ewald *e, const double *pos, const double *force,
                          const double *torque, double *vel, double *rot, double *S, char *msg) {
  if (!e) return ms__fail(msg, MS_ERR_NULL, "ewald: solver is NULL");
  if (!pos || !force || !vel || !rot)
    return ms__fail(msg, MS_ERR_NULL, "ewald: %s is NULL",
                    !pos     ? "pos"
                    : !force ? "force"
                    : !vel   ? "vel"
                             : "rot");
  const size_t n = e->n;
  const int full = e->level == MS_FCM_FULL;
  ms_status st = check(pos, 3 * n, "position", msg);
  if (st == MS_OK) st = check(force, 3 * n, "force", msg);
  if (st == MS_OK) st = check(torque, 3 * n, "torque", msg);
  if (st == MS_OK && full) st = check(S, 9 * n, "stresslet", msg);
  if (st != MS_OK) return st;
  points(e, pos);
  e->iters = 0;
  e->resid = 0;
  if (e->level == MS_FCM_FORCES) {
    pass(e, force, NULL, NULL, e->va, e->oa, NULL);
    if (torque) /* the particle's own rotlet: 1/(8 pi eta a^3) */
      for (size_t i = 0; i < n; i++) {
        double a = e->radius[i], c = 1 / (8 * M_PI * e->eta * a * a * a);
        for (int k = 0; k < 3; k++) e->oa[3 * i + k] += c * torque[3 * i + k];
      }
  } else if (e->level == MS_FCM_TORQUES) {
    pass(e, force, torque, NULL, e->va, e->oa, NULL);
  } else {
    st = stresslet_solve(e, force, torque, S, msg);
    if (st != MS_OK) return st;
  }
  if (!all_finite(e->va, 3 * n) || !all_finite(e->oa, 3 * n) || (full && !all_finite(e->cx, 5 * n)))
    return ms__fail(msg, MS_ERR_NONFINITE, "ewald: non-finite result (inputs too large?)");
  memcpy(vel, e->va, 3 * n * sizeof(double));
  memcpy(rot, e->oa, 3 * n * sizeof(double));
  if (S) {
    if (full)
      for (size_t i = 0; i < n; i++) ms__fcm_5_to_sym(e->cx + 5 * i, S + 9 * i);
    else
      memset(S, 0, 9 * n * sizeof(double));
  }
  return MS_OK;
}

ms_status ms__ewald_apply(ms__ewald *e, const double *pos, const double *force,
                          const double *torque, const double *S, double *vel, double *rot,
                          double *E, char *msg) {
  if (!e) return ms__fail(msg, MS_ERR_NULL, "ewald: solver is NULL");
  if (!pos || !vel || !rot)
    return ms__fail(msg, MS_ERR_NULL, "ewald: %s is NULL", !pos ? "pos" : !vel ? "vel" : "rot");
  const size_t n = e->n;
  ms_status st = check(pos, 3 * n, "position", msg);
  if (st == MS_OK) st = check(force, 3 * n, "force", msg);
  if (st == MS_OK) st = check(torque, 3 * n, "torque", msg);
  if (st == MS_OK) st = check(S, 9 * n, "stresslet", msg);
  if (st != MS_OK) return st;
  points(e, pos);
  /* the blocks of the level: torques from TORQUES on, stresslets and strains at FULL */
  const int full = e->level == MS_FCM_FULL;
  double *s5 = NULL;
  if (S && full) {
    s5 = e->t5;
    for (size_t i = 0; i < n; i++) ms__fcm_sym_to5(S + 9 * i, s5 + 5 * i);
  }
  pass(e, force, e->level >= MS_FCM_TORQUES ? torque : NULL, s5, e->vt, e->ot,
       E && full ? e->cq : NULL);
  if (E && !full) memset(e->cq, 0, 5 * n * sizeof(double));
  if (!all_finite(e->vt, 3 * n) || !all_finite(e->ot, 3 * n) || (E && !all_finite(e->cq, 5 * n)))
    return ms__fail(msg, MS_ERR_NONFINITE, "ewald: non-finite result (inputs too large?)");
  memcpy(vel, e->vt, 3 * n * sizeof(double));
  memcpy(rot, e->ot, 3 * n * sizeof(double));
  if (E)
    for (size_t i = 0; i < n; i++) {
      double m[5];
      for (int k = 0; k < 5; k++) m[k] = -e->cq[5 * i + k];
      ms__fcm_5_to_sym(m, E + 9 * i);
    }
  return MS_OK;
}
