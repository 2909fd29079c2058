/* Periodic spectral FCM backend: the solver (docs/model.md#periodic; the
 * paper's eqs. 12-18).
 *
 * One pass: spread the force density (12) on a uniform grid with truncated
 * Gaussians (14)-(15) (spectral_spread.c), r2c FFT, Stokes solve
 * u_k = (I - kk/k^2) f_k/(eta k^2) with the zero mode removed, c2r FFT, and
 * integrate u against the envelopes (17)-(18). Spreading and integration use
 * the same separable 1D weights, so the integration is the exact transpose
 * of the spreading (see ms__spectral_deriv in the header). Stresslets by
 * preconditioned CG on (16). The grid comes from the rule of
 * spectral_grid.c, calibrated in docs/fcm_periodic.md. */
#include "fcm_spectral.h"

#include "fcm_kernels.h"
#include "spectral_spread.h"
#include "stresslet_cg.h"
#include "workspace.h"

#include <fftw3.h>
#include <stdlib.h>
#include <string.h>

struct ms__spectral {
  size_t n;
  ms_fcm_level level;
  ms__spectral_deriv deriv;
  double eta, cg_tol;
  int cg_max;
  ms__spectral_geom g;
  ms__spreader *sp;
  double *grid; /* 3 md: force density, then velocity, in place */
  double *scr;  /* m: one derivative field (FOURIER mode only) */
  fftw_plan fwd, inv, inv1;
  double *kv[3];         /* wavenumber of each index along each axis */
  unsigned char *nyq[3]; /* 1 on a Nyquist index (even sizes), zeroed */
  double *radius;
  /* solve workspace */
  double *va, *oa, *vt, *ot, *et, *st, *dd; /* 3n 3n 3n 3n 9n 9n 9n */
  double *cx, *cr, *cz, *cp, *cq, *pre;     /* 5n each, pre: n */
  ms__wksp wk;
  double t_spread, t_fft, t_interp;
  int iters;
  double resid;
};

void ms__spectral_opts_default(ms__spectral_opts *o) {
  if (!o) return;
  o->deriv = MS__SPECTRAL_ADJOINT;
  o->fftw_flags = FFTW_ESTIMATE;
}

void ms__spectral_destroy(ms__spectral *s) {
  if (!s) return;
  if (s->fwd) fftw_destroy_plan(s->fwd);
  if (s->inv) fftw_destroy_plan(s->inv);
  if (s->inv1) fftw_destroy_plan(s->inv1);
  fftw_free(s->grid);
  fftw_free(s->scr);
  ms__spreader_destroy(s->sp);
  ms__wksp_release(&s->wk);
  free(s);
}

static int fftw_flags_ok(unsigned f) {
  return f == FFTW_ESTIMATE || f == FFTW_MEASURE || f == FFTW_PATIENT || f == FFTW_EXHAUSTIVE;
}

ms_status ms__spectral_create(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral **out, char *msg) {
  return ms__spectral_create_ex(p, n, radii, NULL, out, msg);
}

ms_status ms__spectral_create_ex(const ms_fluid_params *p, size_t n, const double *radii,
                                 const ms__spectral_opts *o, ms__spectral **out, char *msg) {
  if (!out) return ms__fail(msg, MS_ERR_NULL, "spectral: out is NULL");
  *out = NULL;
  if (!p || !radii) return ms__fail(msg, MS_ERR_NULL, "spectral: %s is NULL", p ? "radii" : "params");
  ms__spectral_opts opt;
  ms__spectral_opts_default(&opt);
  if (o) opt = *o;
  if (opt.deriv != MS__SPECTRAL_ADJOINT && opt.deriv != MS__SPECTRAL_FOURIER)
    return ms__fail(msg, MS_ERR_INVALID, "spectral: unknown derivative mode %d", (int)opt.deriv);
  if (!fftw_flags_ok(opt.fftw_flags))
    return ms__fail(msg, MS_ERR_INVALID, "spectral: fftw_flags %u is not a planner rigour flag",
                    opt.fftw_flags);
  ms__spectral_geom g;
  ms_status st = ms__spectral_choose(p, n, radii, &g, msg);
  if (st != MS_OK) return st;
  ms__spectral *s = calloc(1, sizeof *s);
  if (!s) return ms__fail(msg, MS_ERR_NOMEM, "spectral: out of memory");
  s->n = n;
  s->level = p->level;
  s->deriv = opt.deriv;
  s->eta = p->viscosity;
  s->cg_tol = p->stresslet_tol;
  s->cg_max = p->stresslet_iter_max;
  s->g = g;
  const size_t nx = (size_t)g.ng[0], ny = (size_t)g.ng[1];
  const ms__wksp_item items[] = {
      MS__WK(s->kv[0], nx),  MS__WK(s->kv[1], ny),  MS__WK(s->kv[2], g.nzc),
      MS__WK(s->nyq[0], nx), MS__WK(s->nyq[1], ny), MS__WK(s->nyq[2], g.nzc),
      MS__WK(s->radius, n),  MS__WK(s->va, 3 * n),  MS__WK(s->oa, 3 * n),
      MS__WK(s->vt, 3 * n),  MS__WK(s->ot, 3 * n),  MS__WK(s->et, 9 * n),
      MS__WK(s->st, 9 * n),  MS__WK(s->dd, 9 * n),  MS__WK(s->cx, 5 * n),
      MS__WK(s->cr, 5 * n),  MS__WK(s->cz, 5 * n),  MS__WK(s->cp, 5 * n),
      MS__WK(s->cq, 5 * n),  MS__WK(s->pre, n)};
  int ok = ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]) == MS_OK &&
           ms__spreader_create(n, radii, &g, &s->sp) == MS_OK;
  if (ok) {
    s->grid = fftw_malloc(3 * g.md * sizeof(double));
    if (opt.deriv == MS__SPECTRAL_FOURIER) s->scr = fftw_malloc(g.m * sizeof(double));
    ok = s->grid && (opt.deriv != MS__SPECTRAL_FOURIER || s->scr);
  }
  if (!ok) {
    ms__spectral_destroy(s);
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: out of memory for a %d x %d x %d grid", g.ng[0],
                    g.ng[1], g.ng[2]);
  }
  memcpy(s->radius, radii, n * sizeof(double));
  ms__spectral_wavenumbers(&s->g, s->kv, s->nyq);
  /* CG preconditioner: the inverse of the self strain mobility 3/(20 pi eta a^3)
   * (docs/model.md#closed-forms), so particles of different radii are balanced. */
  for (size_t i = 0; i < n; i++)
    s->pre[i] = 20 * M_PI * s->eta * radii[i] * radii[i] * radii[i] / 3;

  /* In-place r2c/c2r of the three components at once (guru64: sizes beyond int). */
  fftw_iodim64 dr[3], dc[3], hr, hc;
  ptrdiff_t n1 = s->g.ng[1], nzp = 2 * (ptrdiff_t)s->g.nzc;
  for (int d = 0; d < 3; d++) dr[d].n = dc[d].n = s->g.ng[d];
  dr[0].is = n1 * nzp;
  dr[0].os = n1 * (ptrdiff_t)s->g.nzc;
  dr[1].is = nzp;
  dr[1].os = (ptrdiff_t)s->g.nzc;
  dr[2].is = dr[2].os = 1;
  for (int d = 0; d < 3; d++) {
    dc[d].is = dr[d].os;
    dc[d].os = dr[d].is;
  }
  hr.n = hc.n = 3;
  hr.is = (ptrdiff_t)s->g.md;
  hr.os = (ptrdiff_t)(s->g.md / 2);
  hc.is = hr.os;
  hc.os = hr.is;
  fftw_complex *cg = (fftw_complex *)s->grid;
#ifdef MS_HAVE_FFTW_OMP
  /* Threaded plans: the thread count is FFTW's planner-global setting, so it
   * is set for these plans only and the caller's value put back; planning
   * is serialised by the caller anyway (FFTW's planner is not thread-safe).
   * fftw_init_threads() is idempotent. Small grids plan on one thread. */
  int fftw_nt = fftw_init_threads() ? fftw_planner_nthreads() : 0;
  if (fftw_nt > 0) fftw_plan_with_nthreads(s->g.m >= MS__GRID_OMP_MIN ? ms__threads() : 1);
#endif
  s->fwd = fftw_plan_guru64_dft_r2c(3, dr, 1, &hr, s->grid, cg, opt.fftw_flags);
  s->inv = fftw_plan_guru64_dft_c2r(3, dc, 1, &hc, cg, s->grid, opt.fftw_flags);
  ok = s->fwd && s->inv;
  if (ok && s->scr) {
    s->inv1 = fftw_plan_guru64_dft_c2r(3, dc, 0, NULL, (fftw_complex *)s->scr, s->scr, opt.fftw_flags);
    ok = s->inv1 != NULL;
  }
#ifdef MS_HAVE_FFTW_OMP
  if (fftw_nt > 0) fftw_plan_with_nthreads(fftw_nt);
#endif
  if (!ok) {
    ms__fail(msg, MS_ERR_NOMEM, "spectral: FFTW could not plan a %d x %d x %d transform",
             s->g.ng[0], s->g.ng[1], s->g.ng[2]); /* before s is freed */
    ms__spectral_destroy(s);
    return MS_ERR_NOMEM;
  }
  /* Touch every page now (FFTW_ESTIMATE does not), so that page faults are
   * paid at create and not by the first solve. */
  memset(s->grid, 0, 3 * s->g.md * sizeof(double));
  if (s->scr) memset(s->scr, 0, s->g.m * sizeof(double));
  *out = s;
  return MS_OK;
}

void ms__spectral_grid(const ms__spectral *s, int grid[3], int *support, double *sigma_dx) {
  if (!s) return;
  if (grid)
    for (int d = 0; d < 3; d++) grid[d] = s->g.ng[d];
  if (support) *support = s->g.support;
  if (sigma_dx) *sigma_dx = s->g.sigma_dx;
}

void ms__spectral_timings(const ms__spectral *s, double *spread, double *fft, double *interp) {
  if (!s) return;
  if (spread) *spread = s->t_spread;
  if (fft) *fft = s->t_fft;
  if (interp) *interp = s->t_interp;
}

void ms__spectral_stats(const ms__spectral *s, int *iterations, double *residual) {
  if (!s) return;
  if (iterations) *iterations = s->iters;
  if (residual) *residual = s->resid;
}

/* u_k = (I - k k / k^2) f_k / (eta k^2) in place; the zero mode (mean flow)
 * and Nyquist modes are set to zero. The 1/N of FFTW's unnormalised pair is
 * folded in. */
static void stokes_multiply(ms__spectral *s) {
  fftw_complex *c0 = (fftw_complex *)s->grid, *c1 = c0 + s->g.md / 2, *c2 = c1 + s->g.md / 2;
  double norm = ms__stokes_norm(&s->g, s->eta);
  size_t nzc = s->g.nzc;
  MS__OMP(parallel for schedule(static) if(s->g.m >= MS__GRID_OMP_MIN))
  for (int i = 0; i < s->g.ng[0]; i++) {
    double kx = s->kv[0][i];
    for (int j = 0; j < s->g.ng[1]; j++) {
      double ky = s->kv[1][j];
      size_t row = ((size_t)i * (size_t)s->g.ng[1] + (size_t)j) * nzc;
      int zap = s->nyq[0][i] || s->nyq[1][j];
      for (size_t l = 0; l < nzc; l++) {
        size_t q = row + l;
        ms__stokes_mode(kx, ky, s->kv[2][l], norm, zap || s->nyq[2][l], c0[q], c1[q], c2[q]);
      }
    }
  }
}

/* FOURIER mode: field q of the velocity gradient into scr, transformed back:
 * q = 0..2 the vorticity components, 3..8 the strain E00 E11 E22 E01 E02 E12. */
static void derivative_field(ms__spectral *s, int q) {
  const fftw_complex *c[3];
  c[0] = (const fftw_complex *)s->grid;
  c[1] = c[0] + s->g.md / 2;
  c[2] = c[1] + s->g.md / 2;
  fftw_complex *o = (fftw_complex *)s->scr;
  static const int pa[9][4] = {
      /* field = i (k_a u_b - k_c u_d) * w   as {a, b, c, d}; w = 1 or 1/2 */
      {1, 2, 2, 1}, {2, 0, 0, 2}, {0, 1, 1, 0}, {0, 0, -1, -1}, {1, 1, -1, -1},
      {2, 2, -1, -1}, {1, 0, 0, 1}, {2, 0, 0, 2}, {2, 1, 1, 2}};
  const int *e = pa[q];
  int strain = q >= 3, sym = q >= 6;
  MS__OMP(parallel for schedule(static) if(s->g.m >= MS__GRID_OMP_MIN))
  for (int i = 0; i < s->g.ng[0]; i++)
    for (int j = 0; j < s->g.ng[1]; j++)
      for (size_t l = 0; l < s->g.nzc; l++) {
        size_t idx = ((size_t)i * (size_t)s->g.ng[1] + (size_t)j) * s->g.nzc + l;
        double k[3] = {s->kv[0][i], s->kv[1][j], s->kv[2][l]};
        double re, im; /* (k_a u_b -/+ k_c u_d) */
        if (!strain) {
          re = k[e[0]] * c[e[1]][idx][0] - k[e[2]] * c[e[3]][idx][0];
          im = k[e[0]] * c[e[1]][idx][1] - k[e[2]] * c[e[3]][idx][1];
        } else if (!sym) {
          re = k[e[0]] * c[e[1]][idx][0];
          im = k[e[0]] * c[e[1]][idx][1];
        } else {
          re = 0.5 * (k[e[0]] * c[e[1]][idx][0] + k[e[2]] * c[e[3]][idx][0]);
          im = 0.5 * (k[e[0]] * c[e[1]][idx][1] + k[e[2]] * c[e[3]][idx][1]);
        }
        o[idx][0] = -im; /* times i */
        o[idx][1] = re;
      }
  fftw_execute(s->inv1);
}

/* One pass of (12)-(18) with current weights: V (17), O half the
 * Xi-averaged vorticity (18), E (9n, may be NULL) the Xi-averaged strain. */
static void apply(ms__spectral *s, const double *F, const double *T, const double *S, double *V,
                  double *O, double *E) {
  size_t n = s->n;
  double t0 = ms__clock();
  ms__spreader_spread(s->sp, F, T, S, s->grid);
  s->t_spread += ms__clock() - t0;
  t0 = ms__clock();
  fftw_execute(s->fwd);
  stokes_multiply(s);
  if (s->deriv == MS__SPECTRAL_FOURIER) {
    int nf = E ? 9 : 3;
    for (int q = 0; q < nf; q++) {
      derivative_field(s, q);
      double t1 = ms__clock();
      s->t_fft += t1 - t0;
      if (q < 3) {
        ms__spreader_interp_scalar(s->sp, s->scr, O + q, 3);
      } else {
        static const int slot[6] = {0, 4, 8, 1, 2, 5};
        ms__spreader_interp_scalar(s->sp, s->scr, E + slot[q - 3], 9);
      }
      t0 = ms__clock();
      s->t_interp += t0 - t1;
    }
    for (size_t i = 0; i < n; i++)
      for (int c = 0; c < 3; c++) O[3 * i + c] *= 0.5;
    if (E)
      for (size_t i = 0; i < n; i++) {
        double *e = E + 9 * i;
        e[3] = e[1];
        e[6] = e[2];
        e[7] = e[5];
      }
  }
  fftw_execute(s->inv);
  s->t_fft += ms__clock() - t0;
  t0 = ms__clock();
  if (s->deriv == MS__SPECTRAL_FOURIER) {
    ms__spreader_interp(s->sp, s->grid, V, NULL);
    s->t_interp += ms__clock() - t0;
    return;
  }
  double *D = s->dd;
  ms__spreader_interp(s->sp, s->grid, V, D);
  s->t_interp += ms__clock() - t0;
  for (size_t i = 0; i < n; i++) {
    const double *d = D + 9 * i;
    ms__spread_rotation(d, O + 3 * i);
    if (E) {
      double *e = E + 9 * i;
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) e[3 * a + b] = -0.5 * (d[3 * a + b] + d[3 * b + a]);
    }
  }
}

/* Stresslet coordinates on the Frobenius-orthonormal basis of fcm_kernels.h
 * (c = B : E drops any trace and antisymmetric part) and back. */
static void to_coords(size_t n, const double *E, double *c) {
  for (size_t i = 0; i < n; i++) ms__fcm_sym_to5(E + 9 * i, c + 5 * i);
}

static void from_coords(size_t n, const double *c, double *S) {
  for (size_t i = 0; i < n; i++) ms__fcm_5_to_sym(c + 5 * i, S + 9 * i);
}

/* Full level: the stresslets of (16) by the shared preconditioned CG
 * (stresslet_cg.h): -E(S) on the orthonormal coordinates is the symmetric
 * positive semi-definite M = J^T L J (J the dipole spreading, L the Stokes
 * solve). On return va, oa hold V and Omega and cx the stresslet
 * coordinates. */
static void stresslet_mult(void *ctx, const double *x, double *vt, double *ot, double *q) {
  ms__spectral *s = ctx;
  from_coords(s->n, x, s->st);
  apply(s, NULL, NULL, s->st, vt, ot, s->et);
  to_coords(s->n, s->et, q);
  for (size_t k = 0; k < 5 * s->n; k++) q[k] = -q[k]; /* q = M x */
}

static ms_status stresslet_solve(ms__spectral *s, const double *F, const double *T,
                                 const double *Sin, char *msg) {
  apply(s, F, T, NULL, s->va, s->oa, s->et);
  to_coords(s->n, s->et, s->cr); /* E0 */
  ms__stresslet_cg c = {.n = s->n, .tol = s->cg_tol, .max_iter = s->cg_max, .who = "spectral",
                        .pre = s->pre, .x = s->cx, .r = s->cr, .z = s->cz, .p = s->cp,
                        .q = s->cq, .va = s->va, .oa = s->oa, .vt = s->vt, .ot = s->ot,
                        .mult = stresslet_mult, .ctx = s};
  ms_status st = ms__stresslet_cg_solve(&c, Sin, msg);
  s->iters = c.iters;
  s->resid = c.resid;
  return st;
}

static ms_status check_inputs(const ms__spectral *s, const double *pos, const double *force,
                              const double *torque, const double *S, char *msg) {
  size_t n = s->n;
  if (!ms__all_finite(pos, 3 * n)) return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite position");
  if (force && !ms__all_finite(force, 3 * n))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite force");
  if (torque && !ms__all_finite(torque, 3 * n))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite torque");
  if (S && !ms__all_finite(S, 9 * n))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite stresslet");
  return MS_OK;
}

ms_status ms__spectral_solve(ms__spectral *s, const double *pos, const double *force,
                             const double *torque, double *vel, double *rot, double *S,
                             char *msg) {
  if (!s) return ms__fail(msg, MS_ERR_NULL, "spectral: solver is NULL");
  if (!pos || !force || !vel || !rot)
    return ms__fail(msg, MS_ERR_NULL, "spectral: %s is NULL",
                    !pos ? "pos" : !force ? "force" : !vel ? "vel" : "rot");
  size_t n = s->n;
  int full = s->level == MS_FCM_FULL;
  ms_status st = check_inputs(s, pos, force, torque, full ? S : NULL, msg);
  if (st != MS_OK) return st;
  ms__spreader_points(s->sp, pos);
  s->iters = 0;
  s->resid = 0;
  if (s->level == MS_FCM_FORCES) {
    apply(s, force, NULL, NULL, s->va, s->oa, NULL);
    if (torque) /* the particle's own rotlet, not spread: 1/(8 pi eta a^3) */
      for (size_t i = 0; i < n; i++)
        ms__self_rotlet(s->eta, s->radius[i], torque + 3 * i, s->oa + 3 * i);
  } else if (s->level == MS_FCM_TORQUES) {
    apply(s, force, torque, NULL, s->va, s->oa, NULL);
  } else {
    st = stresslet_solve(s, force, torque, S, msg);
    if (st != MS_OK) return st;
    from_coords(n, s->cx, s->st);
  }
  if (!ms__all_finite(s->va, 3 * n) || !ms__all_finite(s->oa, 3 * n) ||
      (full && !ms__all_finite(s->st, 9 * n)))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite result (inputs too large?)");
  memcpy(vel, s->va, 3 * n * sizeof(double));
  memcpy(rot, s->oa, 3 * n * sizeof(double));
  if (S) {
    if (full)
      memcpy(S, s->st, 9 * n * sizeof(double));
    else
      memset(S, 0, 9 * n * sizeof(double));
  }
  return MS_OK;
}

ms_status ms__spectral_apply(ms__spectral *s, const double *pos, const double *force,
                             const double *torque, const double *S, double *vel, double *rot,
                             double *E, char *msg) {
  if (!s) return ms__fail(msg, MS_ERR_NULL, "spectral: solver is NULL");
  if (!pos || !vel || !rot)
    return ms__fail(msg, MS_ERR_NULL, "spectral: %s is NULL", !pos ? "pos" : !vel ? "vel" : "rot");
  size_t n = s->n;
  ms_status st = check_inputs(s, pos, force, torque, S, msg);
  if (st != MS_OK) return st;
  ms__spreader_points(s->sp, pos);
  apply(s, force, torque, S, s->vt, s->ot, E ? s->et : NULL);
  if (!ms__all_finite(s->vt, 3 * n) || !ms__all_finite(s->ot, 3 * n) || (E && !ms__all_finite(s->et, 9 * n)))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite result (inputs too large?)");
  memcpy(vel, s->vt, 3 * n * sizeof(double));
  memcpy(rot, s->ot, 3 * n * sizeof(double));
  if (E) memcpy(E, s->et, 9 * n * sizeof(double));
  return MS_OK;
}
