/* Periodic spectral FCM backend (docs/model.md#periodic; the paper's eqs. 12-18).
 *
 * One pass: spread the force density (12) on a uniform grid with truncated
 * Gaussians (14)-(15), r2c FFT, Stokes solve u_k = (I - kk/k^2) f_k/(eta k^2)
 * with the zero mode removed, c2r FFT, and integrate u against the envelopes
 * (17)-(18). Spreading and integration use the same separable 1D weights, so
 * the integration is the exact transpose of the spreading (see
 * ms__spectral_deriv in the header). Stresslets by preconditioned CG on (16).
 * The grid rule and its calibration are in docs/fcm_periodic.md. */
#include "fcm_spectral.h"

#include <fftw3.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Threads (OpenMP builds): every loop below that runs on threads gives the
 * serial result bit for bit (each output has one writer and sees the
 * serial order of additions). Particle loops start threads from
 * SPEC_OMP_MIN particles, grid loops and FFTW plans from GRID_OMP_MIN
 * doubles per component (a 24^3 grid). Measured on 2 idle cores with both
 * thresholds removed, speed-up of a forces + torques solve: 1.3 on a 24^3
 * grid (16 particles), 1.3-1.4 on 35^3 and 48^3, 1.5-1.7 on 60^3 for 16
 * to 256 particles. A particle's stencil is ~1e3 grid points (us of work),
 * so 16 of them pay for a fork and join. */
#define SPEC_OMP_MIN 16
#define GRID_OMP_MIN ((size_t)24 * 24 * 26)

/* Orthonormal (Frobenius) basis of symmetric traceless 3x3 tensors: the five
 * stresslet coordinates. Orthonormality keeps the CG operator symmetric. */
#define R2 0.70710678118654752440 /* 1/sqrt(2) */
#define R6 0.40824829046386301637 /* 1/sqrt(6) */
static const double basis[5][9] = {
    {R2, 0, 0, 0, -R2, 0, 0, 0, 0},     {R6, 0, 0, 0, R6, 0, 0, 0, -2 * R6},
    {0, R2, 0, R2, 0, 0, 0, 0, 0},      {0, 0, R2, 0, 0, 0, R2, 0, 0},
    {0, 0, 0, 0, 0, R2, 0, R2, 0},
};

struct ms__spectral {
  size_t n;
  ms_fcm_level level;
  ms__spectral_deriv deriv;
  double eta, cg_tol;
  int cg_max;
  double box[3], dx[3], dvol;
  int ng[3];
  size_t nzc; /* complex points along z, ng[2]/2 + 1 */
  size_t m;   /* doubles per padded real component, ng0 ng1 2 nzc */
  size_t md;  /* distance between components: m plus 3 cache lines. m is
                 often a multiple of 4 kB, and the offset keeps the three
                 streams out of the same L1 sets (no gain measured on the
                 development machine, no cost) */
  double *grid; /* 3 md: force density, then velocity, in place */
  double *scr;  /* m: one derivative field (FOURIER mode only) */
  fftw_plan fwd, inv, inv1;
  double *kv[3];         /* wavenumber of each index along each axis */
  unsigned char *nyq[3]; /* 1 on a Nyquist index (even sizes), zeroed */
  double *radius, *sd, *sx;
  int support;     /* reported: support of the smallest particle, coarsest axis */
  double sigma_dx; /* sigma_X,min / dx_max */
  double hw;       /* truncation half-width / sigma_Delta, every particle */
  int *np;         /* 3n: support points of particle i along axis d */
  size_t *off;     /* 3n: offset of those points in the weight arrays */
  double *wd, *wx, *wp; /* Delta, Xi and dXi/dx 1D weights */
  int *wi;              /* wrapped grid index of each weight */
  int *wrap;            /* 3n: 1 if the stencil wraps around the box */
  size_t *order, *key, *count; /* particles sorted by grid block; nblock + 1 counts */
  size_t nblock;
  int bsz[3], nb[3]; /* block size (grid points) and blocks per axis */
  /* solve workspace */
  double *va, *oa, *vt, *ot, *et, *st, *dd; /* 3n 3n 3n 3n 9n 9n 9n */
  double *cx, *cr, *cz, *cp, *cq, *pre; /* 5n each, pre: n */
  double t_spread, t_fft, t_interp;
  int iters;
  double resid;
};

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void ms__spectral_opts_default(ms__spectral_opts *o) {
  if (!o) return;
  o->deriv = MS__SPECTRAL_ADJOINT;
  o->fftw_flags = FFTW_ESTIMATE;
}

/* ---- The grid rule (docs/fcm_periodic.md, "Choosing the grid") ----
 * Two independent error sources, each given half the budget tol/2, both
 * measured as the worst entry of the pair grand mobility relative to the
 * self term of its block (1/(6 pi eta a), 1/(8 pi eta a^3), ...):
 * - resolution: sampling the Gaussians on the grid aliases their spectrum
 *   beyond the Nyquist wavenumber pi/dx. The worst block is the
 *   Xi-Xi one (rotation from torque, strain from stresslet), whose integrand
 *   at Nyquist is ~ k^2 exp(-k^2 sigma_X^2): error C_RES x exp(-x) with
 *   x = (pi sigma_X/dx)^2. At the forces level the worst block is rotation
 *   from force (Delta-Xi), whose exponent is (sigma_D^2 + sigma_X^2)/2
 *   instead of sigma_X^2: the same form with x scaled by KAPPA_F.
 * - truncation: each envelope is cut at a half-width w (excluded grid points
 *   are at least w away along some axis); the lost tail is
 *   ~ erfc(w/(sqrt2 sigma_Delta)), worst in the Delta-Delta block: error
 *   C_TRUNC erfc(w/(sqrt2 sigma_Delta)).
 * C_RES and C_TRUNC are upper bounds of the measured ratios (against exact
 * lattice sums, each source isolated by making the other negligible; ratios
 * 0.1-2 and 0.2-1.7), see examples/bench_spectral.c. */
#define C_RES 2.0
#define C_TRUNC 2.0
/* (1 + (sigma_D/sigma_X)^2)/2 = (1 + (6 sqrt(pi))^(2/3)/pi)/2 */
#define KAPPA_F 1.2699608

void ms__spectral_rule(ms_fcm_level level, double tol, double *sigma_dx, double *half_width) {
  if (!(tol > 0)) tol = 1e-300;
  double q = tol / 2;
  /* bisection: C_RES x e^-x is decreasing on [1, inf), C_TRUNC erfc on [0, inf) */
  double lo = 1, hi = 800;
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi);
    if (C_RES * mid * exp(-mid) > q)
      lo = mid;
    else
      hi = mid;
  }
  double x = hi / (level == MS_FCM_FORCES ? KAPPA_F : 1.0);
  lo = 0;
  hi = 40;
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi);
    if (C_TRUNC * erfc(mid * R2) > q)
      lo = mid;
    else
      hi = mid;
  }
  if (sigma_dx) *sigma_dx = sqrt(x) / M_PI;
  if (half_width) *half_width = hi;
}

/* Smallest 2^a 3^b 5^c 7^d >= m (FFTW is fastest on these). */
static long smooth_up(long m) {
  if (m < 1) m = 1;
  for (long k = m;; k++) {
    long r = k;
    const long p[4] = {2, 3, 5, 7};
    for (int i = 0; i < 4; i++)
      while (r % p[i] == 0) r /= p[i];
    if (r == 1) return k;
  }
}

void ms__spectral_destroy(ms__spectral *s) {
  if (!s) return;
  if (s->fwd) fftw_destroy_plan(s->fwd);
  if (s->inv) fftw_destroy_plan(s->inv);
  if (s->inv1) fftw_destroy_plan(s->inv1);
  fftw_free(s->grid);
  fftw_free(s->scr);
  for (int d = 0; d < 3; d++) {
    free(s->kv[d]);
    free(s->nyq[d]);
  }
  free(s->radius);
  free(s->sd);
  free(s->sx);
  free(s->np);
  free(s->off);
  free(s->wd);
  free(s->wx);
  free(s->wp);
  free(s->wi);
  free(s->wrap);
  free(s->order);
  free(s->key);
  free(s->count);
  free(s->va);
  free(s->cx);
  free(s);
}

static int fftw_flags_ok(unsigned f) {
  return f == FFTW_ESTIMATE || f == FFTW_MEASURE || f == FFTW_PATIENT || f == FFTW_EXHAUSTIVE;
}

ms_status ms__spectral_create(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral **out, char *msg) {
  return ms__spectral_create_ex(p, n, radii, NULL, out, msg);
}

static const char axis_name[3] = {'x', 'y', 'z'};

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
  if (n == 0) return ms__fail(msg, MS_ERR_INVALID, "spectral: no particles");
  if (n > (SIZE_MAX / 64) / sizeof(double))
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: %zu particles is too many", n);
  /* The caller validates p; these few are re-checked because the arithmetic
   * below divides by them. */
  if (!isfinite(p->viscosity) || !isfinite(p->grid_tol) || !isfinite(p->stresslet_tol))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite viscosity or tolerance");
  if (!(p->viscosity > 0)) return ms__fail(msg, MS_ERR_INVALID, "spectral: viscosity %g <= 0", p->viscosity);
  if (p->level != MS_FCM_FORCES && p->level != MS_FCM_TORQUES && p->level != MS_FCM_FULL)
    return ms__fail(msg, MS_ERR_INVALID, "spectral: unknown level %d", (int)p->level);
  if (!(p->grid_tol >= 1e-12 && p->grid_tol <= 0.1))
    return ms__fail(msg, MS_ERR_INVALID, "spectral: grid_tol %g outside [1e-12, 0.1]", p->grid_tol);
  if (p->level == MS_FCM_FULL && (!(p->stresslet_tol > 0 && p->stresslet_tol < 1) ||
                                  p->stresslet_iter_max < 1))
    return ms__fail(msg, MS_ERR_INVALID, "spectral: stresslet_tol %g / stresslet_iter_max %d invalid",
                    p->stresslet_tol, p->stresslet_iter_max);
  for (int d = 0; d < 3; d++) {
    if (!isfinite(p->box[d])) return ms__fail(msg, MS_ERR_NONFINITE, "spectral: box[%d] not finite", d);
    if (!(p->box[d] > 0))
      return ms__fail(msg, MS_ERR_INVALID, "spectral: box side %c = %g must be > 0", axis_name[d],
                      p->box[d]);
  }
  int user_grid = p->grid[0] != 0 || p->grid[1] != 0 || p->grid[2] != 0;
  if (user_grid && (p->grid[0] < 8 || p->grid[1] < 8 || p->grid[2] < 8))
    return ms__fail(msg, MS_ERR_INVALID, "spectral: grid %d x %d x %d: all 0 or all >= 8", p->grid[0],
                    p->grid[1], p->grid[2]);
  if (p->support < 0) return ms__fail(msg, MS_ERR_INVALID, "spectral: support %d < 0", p->support);
  double amin = INFINITY, amax = 0;
  size_t imax = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(radii[i])) return ms__fail(msg, MS_ERR_NONFINITE, "spectral: radius %zu not finite", i);
    if (!(radii[i] > 0)) return ms__fail(msg, MS_ERR_INVALID, "spectral: radius %zu = %g <= 0", i, radii[i]);
    if (radii[i] < amin) amin = radii[i];
    if (radii[i] > amax) {
      amax = radii[i];
      imax = i;
    }
  }

  /* Resolution and truncation the tolerance asks for. */
  double rho_req, hw_req;
  ms__spectral_rule(p->level, p->grid_tol, &rho_req, &hw_req);
  double sxmin = ms__sigma_xi(amin), sdmin = ms__sigma_delta(amin);
  int ng[3];
  double dx[3], dxmax = 0;
  if (user_grid) {
    for (int d = 0; d < 3; d++) {
      ng[d] = p->grid[d];
      dx[d] = p->box[d] / ng[d];
      if (dx[d] > dxmax) dxmax = dx[d];
    }
    /* 1e-9: a grid computed by the rule itself must pass the check. */
    if (sxmin / dxmax < rho_req * (1 - 1e-9))
      return ms__fail(msg, MS_ERR_GRID,
                      "spectral: grid %d x %d x %d gives sigma_Xi/dx = %.3g for radius %g; "
                      "grid_tol %g needs >= %.3g",
                      ng[0], ng[1], ng[2], sxmin / dxmax, amin, p->grid_tol, rho_req);
  } else {
    double h = sxmin / rho_req;
    for (int d = 0; d < 3; d++) {
      double want = ceil(p->box[d] / h * (1 - 1e-12));
      if (!(want <= 65536))
        return ms__fail(msg, MS_ERR_NOMEM,
                        "spectral: box side %c = %g needs %.3g grid points at dx = %.3g", axis_name[d],
                        p->box[d], want, h);
      ng[d] = (int)smooth_up(want < 8 ? 8 : (long)want);
      dx[d] = p->box[d] / ng[d];
      if (dx[d] > dxmax) dxmax = dx[d];
    }
  }
  double hw;
  int support;
  if (p->support > 0) {
    hw = p->support * dxmax / (2 * sdmin);
    if (hw < hw_req * (1 - 1e-9))
      return ms__fail(msg, MS_ERR_GRID,
                      "spectral: support %d points cuts the envelopes at %.3g sigma; "
                      "grid_tol %g needs %.3g sigma (%d points)",
                      p->support, hw, p->grid_tol, hw_req,
                      (int)ceil(2 * hw_req * sdmin / dxmax - 1e-9));
    support = p->support;
  } else {
    hw = hw_req;
    support = (int)ceil(2 * hw * sdmin / dxmax - 1e-9);
  }
  /* The stencil of the widest envelope must not wrap onto itself. */
  for (int d = 0; d < 3; d++) {
    double need = ceil(2 * hw * ms__sigma_delta(amax) / dx[d] - 1e-9);
    if (need > ng[d])
      return ms__fail(msg, MS_ERR_BOX,
                      "spectral: box side %c = %g is shorter than the Gaussian support %.4g "
                      "(%.3g sigma) of particle %zu, radius %g, at grid_tol %g",
                      axis_name[d], p->box[d], need * dx[d], 2 * hw, imax, amax, p->grid_tol);
  }

  size_t nzc = (size_t)ng[2] / 2 + 1;
  if ((double)ng[0] * (double)ng[1] * 2.0 * (double)nzc > (double)(SIZE_MAX / 8) / sizeof(double))
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: grid %d x %d x %d too large", ng[0], ng[1], ng[2]);
  size_t m = (size_t)ng[0] * (size_t)ng[1] * 2 * nzc;

  ms__spectral *s = calloc(1, sizeof *s);
  if (!s) return ms__fail(msg, MS_ERR_NOMEM, "spectral: out of memory");
  s->n = n;
  s->level = p->level;
  s->deriv = opt.deriv;
  s->eta = p->viscosity;
  s->cg_tol = p->stresslet_tol;
  s->cg_max = p->stresslet_iter_max;
  s->dvol = 1;
  for (int d = 0; d < 3; d++) {
    s->box[d] = p->box[d];
    s->ng[d] = ng[d];
    s->dx[d] = dx[d];
    s->dvol *= dx[d];
  }
  s->nzc = nzc;
  s->m = m;
  s->md = m + 24;
  s->support = support;
  s->sigma_dx = sxmin / dxmax;
  s->hw = hw;

  int ok = 1;
  s->radius = malloc(n * sizeof(double));
  s->sd = malloc(n * sizeof(double));
  s->sx = malloc(n * sizeof(double));
  s->np = malloc(3 * n * sizeof(int));
  s->off = malloc(3 * n * sizeof(size_t));
  ok = s->radius && s->sd && s->sx && s->np && s->off;
  size_t nw = 0;
  if (ok) {
    for (size_t i = 0; i < n; i++) {
      s->radius[i] = radii[i];
      s->sd[i] = ms__sigma_delta(radii[i]);
      s->sx[i] = ms__sigma_xi(radii[i]);
      for (int d = 0; d < 3; d++) {
        int P = (int)ceil(2 * hw * s->sd[i] / dx[d] - 1e-9);
        if (P < 2) P = 2;
        s->np[3 * i + d] = P;
        s->off[3 * i + d] = nw;
        nw += (size_t)P;
      }
    }
    s->wd = malloc(nw * sizeof(double));
    s->wx = malloc(nw * sizeof(double));
    s->wp = malloc(nw * sizeof(double));
    s->wi = malloc(nw * sizeof(int));
    s->wrap = malloc(3 * n * sizeof(int));
    s->order = malloc(n * sizeof(size_t));
    s->key = malloc(n * sizeof(size_t));
    /* Blocks of about one support width: the particles of a block touch a
     * few hundred kB of grid, which stays in cache while they are done. */
    s->nblock = 1;
    for (int d = 0; d < 3; d++) {
      int b = s->np[d] < 4 ? 4 : s->np[d];
      if (b > ng[d]) b = ng[d];
      s->bsz[d] = b;
      s->nb[d] = (ng[d] + b - 1) / b;
      s->nblock *= (size_t)s->nb[d];
    }
    s->count = malloc((s->nblock + 1) * sizeof(size_t));
    for (int d = 0; d < 3; d++) {
      size_t len = d == 2 ? nzc : (size_t)ng[d];
      s->kv[d] = malloc(len * sizeof(double));
      s->nyq[d] = malloc(len);
      ok = ok && s->kv[d] && s->nyq[d];
    }
    s->va = malloc(39 * n * sizeof(double));
    s->cx = malloc(26 * n * sizeof(double));
    s->grid = fftw_malloc(3 * (m + 24) * sizeof(double));
    if (opt.deriv == MS__SPECTRAL_FOURIER) s->scr = fftw_malloc(m * sizeof(double));
    ok = ok && s->wd && s->wx && s->wp && s->wi && s->wrap && s->order && s->key && s->count &&
         s->va && s->cx && s->grid &&
         (opt.deriv != MS__SPECTRAL_FOURIER || s->scr);
  }
  if (!ok) {
    ms__spectral_destroy(s);
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: out of memory for a %d x %d x %d grid", ng[0],
                    ng[1], ng[2]);
  }
  s->oa = s->va + 3 * n;
  s->vt = s->oa + 3 * n;
  s->ot = s->vt + 3 * n;
  s->et = s->ot + 3 * n;
  s->st = s->et + 9 * n;
  s->dd = s->st + 9 * n;
  s->cr = s->cx + 5 * n;
  s->cz = s->cr + 5 * n;
  s->cp = s->cz + 5 * n;
  s->cq = s->cp + 5 * n;
  s->pre = s->cq + 5 * n;
  for (int d = 0; d < 3; d++) {
    size_t len = d == 2 ? nzc : (size_t)ng[d];
    for (size_t j = 0; j < len; j++) {
      long q = (long)j <= ng[d] / 2 ? (long)j : (long)j - ng[d];
      s->kv[d][j] = 2 * M_PI * (double)q / p->box[d];
      /* The Nyquist index of an even size is its own alias: zeroing it keeps
       * every multiplier Hermitian and the operator symmetric. */
      s->nyq[d][j] = (ng[d] % 2 == 0 && (long)j == ng[d] / 2);
    }
  }
  /* CG preconditioner: the inverse of the self strain mobility 3/(20 pi eta a^3)
   * (docs/model.md#closed-forms), so particles of different radii are balanced. */
  for (size_t i = 0; i < n; i++)
    s->pre[i] = 20 * M_PI * s->eta * radii[i] * radii[i] * radii[i] / 3;

  /* In-place r2c/c2r of the three components at once (guru64: sizes beyond int). */
  fftw_iodim64 dr[3], dc[3], hr, hc;
  ptrdiff_t n1 = ng[1], nzp = 2 * (ptrdiff_t)nzc;
  for (int d = 0; d < 3; d++) dr[d].n = dc[d].n = ng[d];
  dr[0].is = n1 * nzp;
  dr[0].os = n1 * (ptrdiff_t)nzc;
  dr[1].is = nzp;
  dr[1].os = (ptrdiff_t)nzc;
  dr[2].is = dr[2].os = 1;
  for (int d = 0; d < 3; d++) {
    dc[d].is = dr[d].os;
    dc[d].os = dr[d].is;
  }
  hr.n = hc.n = 3;
  hr.is = (ptrdiff_t)s->md;
  hr.os = (ptrdiff_t)(s->md / 2);
  hc.is = hr.os;
  hc.os = hr.is;
  fftw_complex *cg = (fftw_complex *)s->grid;
#ifdef MS_HAVE_FFTW_OMP
  /* Threaded plans: the thread count is FFTW's planner-global setting, so it
   * is set for these plans only and the caller's value put back; planning
   * is serialised by the caller anyway (FFTW's planner is not thread-safe).
   * fftw_init_threads() is idempotent. Small grids plan on one thread. */
  int fftw_nt = fftw_init_threads() ? fftw_planner_nthreads() : 0;
  if (fftw_nt > 0) fftw_plan_with_nthreads(m >= GRID_OMP_MIN ? ms__threads() : 1);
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
    ms__spectral_destroy(s);
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: FFTW could not plan a %d x %d x %d transform",
                    ng[0], ng[1], ng[2]);
  }
  /* Touch every page now (FFTW_ESTIMATE does not), so that page faults are
   * paid at create and not by the first solve. */
  memset(s->grid, 0, 3 * s->md * sizeof(double));
  if (s->scr) memset(s->scr, 0, m * sizeof(double));
  *out = s;
  return MS_OK;
}

void ms__spectral_grid(const ms__spectral *s, int grid[3], int *support, double *sigma_dx) {
  if (!s) return;
  if (grid)
    for (int d = 0; d < 3; d++) grid[d] = s->ng[d];
  if (support) *support = s->support;
  if (sigma_dx) *sigma_dx = s->sigma_dx;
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

/* ---- Weights: the 1D factors of Delta (14), Xi (15) and dXi/dx for every
 * particle and axis, with the wrapped grid index of each. Excluded grid
 * points are at least P dx / 2 from the centre along the axis. */
static void weights(ms__spectral *s, const double *pos) {
  MS__OMP(parallel for schedule(static) if(s->n >= SPEC_OMP_MIN))
  for (size_t i = 0; i < s->n; i++) {
    double sd = s->sd[i], sx = s->sx[i];
    double cd = 1 / (sqrt(2 * M_PI) * sd), cx = 1 / (sqrt(2 * M_PI) * sx);
    double ad = 1 / (2 * sd * sd), ax = 1 / (2 * sx * sx);
    size_t key = 0;
    for (int d = 0; d < 3; d++) {
      double L = s->box[d], h = s->dx[d];
      long ng = s->ng[d];
      /* wrap into [0, L]: fmod is exact, so positions anywhere (even 1e300)
       * land in the box and the index arithmetic below cannot overflow */
      double x = fmod(pos[3 * i + d], L);
      if (x < 0) x += L;
      int P = s->np[3 * i + d];
      double t = x / h;
      long base = P % 2 == 0 ? (long)floor(t) - P / 2 + 1 : (long)floor(t + 0.5) - (P - 1) / 2;
      size_t o = s->off[3 * i + d];
      for (int k = 0; k < P; k++) {
        long j = base + k;
        double r = (double)j * h - x;
        double r2 = r * r;
        double gx = cx * exp(-ax * r2);
        s->wd[o + k] = cd * exp(-ad * r2);
        s->wx[o + k] = gx;
        s->wp[o + k] = -2 * ax * r * gx;
        long jw = j % ng;
        s->wi[o + k] = (int)(jw < 0 ? jw + ng : jw);
      }
      s->wrap[3 * i + d] = s->wi[o + P - 1] != s->wi[o] + P - 1;
      long c = (long)floor(t);
      c = c < 0 ? 0 : c >= ng ? ng - 1 : c;
      key = key * (size_t)s->nb[d] + (size_t)(c / s->bsz[d]);
    }
    s->key[i] = key;
  }
  /* counting sort of the particles by block (stable, O(n + blocks)) */
  memset(s->count, 0, (s->nblock + 1) * sizeof(size_t));
  for (size_t i = 0; i < s->n; i++) s->count[s->key[i] + 1]++;
  for (size_t b = 0; b < s->nblock; b++) s->count[b + 1] += s->count[b];
  for (size_t i = 0; i < s->n; i++) s->order[s->count[s->key[i]]++] = i;
}

/* The FCM dipole G_cj = S_cj + (1/2) eps_cjk tau_k of eq. (12). */
static void dipole(const double *T, const double *S, double G[9]) {
  for (int k = 0; k < 9; k++) G[k] = S ? S[k] : 0;
  if (T) {
    G[1] += 0.5 * T[2];
    G[3] -= 0.5 * T[2];
    G[5] += 0.5 * T[0];
    G[7] -= 0.5 * T[0];
    G[6] += 0.5 * T[1];
    G[2] -= 0.5 * T[1];
  }
}

/* The part of spread() that lands on the x planes [x0, x1). */
static void spread_slab(ms__spectral *s, const double *F, const double *T, const double *S, int x0,
                        int x1) {
  double *g0 = s->grid;
  size_t n1 = (size_t)s->ng[1], nzp = 2 * s->nzc;
  for (size_t ii = 0; ii < s->n; ii++) {
    size_t i = s->order[ii];
    double f[3] = {0, 0, 0}, G[9];
    if (F)
      for (int c = 0; c < 3; c++) f[c] = F[3 * i + c];
    dipole(T ? T + 3 * i : NULL, S ? S + 9 * i : NULL, G);
    int mono = f[0] != 0 || f[1] != 0 || f[2] != 0, dip = 0;
    for (int k = 0; k < 9; k++) dip |= G[k] != 0;
    if (!mono && !dip) continue;
    int Px = s->np[3 * i], Py = s->np[3 * i + 1], Pz = s->np[3 * i + 2];
    size_t ox = s->off[3 * i], oy = s->off[3 * i + 1], oz = s->off[3 * i + 2];
    const double *dz = s->wd + oz, *xz = s->wx + oz, *pz = s->wp + oz;
    const int *iz = s->wi + oz;
    int wz = s->wrap[3 * i + 2];
    for (int a = 0; a < Px; a++) {
      if (s->wi[ox + a] < x0 || s->wi[ox + a] >= x1) continue;
      double dxa = s->wd[ox + a], xxa = s->wx[ox + a], pxa = s->wp[ox + a];
      size_t ra = (size_t)s->wi[ox + a] * n1;
      for (int b = 0; b < Py; b++) {
        double dxy = dxa * s->wd[oy + b];
        double xy = xxa * s->wx[oy + b], pxy = pxa * s->wx[oy + b], xpy = xxa * s->wp[oy + b];
        double *r0 = g0 + (ra + (size_t)s->wi[oy + b]) * nzp;
        double *r1 = r0 + s->md, *r2 = r1 + s->md;
        double A[3], B[3], C[3];
        for (int c = 0; c < 3; c++) {
          A[c] = f[c] * dxy;                             /* times Delta_z */
          B[c] = G[3 * c] * pxy + G[3 * c + 1] * xpy;    /* times Xi_z */
          C[c] = G[3 * c + 2] * xy;                      /* times dXi_z */
        }
        if (!wz) { /* contiguous along z: no index indirection */
          double *q0 = r0 + iz[0], *q1 = r1 + iz[0], *q2 = r2 + iz[0];
          if (!dip) {
            for (int k = 0; k < Pz; k++) {
              q0[k] += A[0] * dz[k];
              q1[k] += A[1] * dz[k];
              q2[k] += A[2] * dz[k];
            }
          } else {
            for (int k = 0; k < Pz; k++) {
              q0[k] += A[0] * dz[k] + B[0] * xz[k] + C[0] * pz[k];
              q1[k] += A[1] * dz[k] + B[1] * xz[k] + C[1] * pz[k];
              q2[k] += A[2] * dz[k] + B[2] * xz[k] + C[2] * pz[k];
            }
          }
        } else if (!dip) {
          for (int k = 0; k < Pz; k++) {
            int z = iz[k];
            r0[z] += A[0] * dz[k];
            r1[z] += A[1] * dz[k];
            r2[z] += A[2] * dz[k];
          }
        } else {
          for (int k = 0; k < Pz; k++) {
            int z = iz[k];
            r0[z] += A[0] * dz[k] + B[0] * xz[k] + C[0] * pz[k];
            r1[z] += A[1] * dz[k] + B[1] * xz[k] + C[1] * pz[k];
            r2[z] += A[2] * dz[k] + B[2] * xz[k] + C[2] * pz[k];
          }
        }
      }
    }
  }
}

/* Force density of eq. (12) on the grid: F Delta + G . grad Xi, per particle
 * a P^3 loop of products of the precomputed 1D weights. */
static void spread(ms__spectral *s, const double *F, const double *T, const double *S) {
  double t0 = now();
  const size_t plane = (size_t)s->ng[1] * 2 * s->nzc;
  /* Threads own slabs of x planes: each walks all particles in the serial
   * order and adds only the part of each stencil that falls in its slab, so
   * every grid value receives the serial sequence of additions (the same
   * bits for any thread count) and no two threads write the same point. */
  MS__OMP(parallel if(s->n >= SPEC_OMP_MIN || s->m >= GRID_OMP_MIN))
  {
    int nt = 1, t = 0;
#ifdef MS_HAVE_OPENMP
    nt = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
    int x0 = (int)((long)s->ng[0] * t / nt), x1 = (int)((long)s->ng[0] * (t + 1) / nt);
    for (int c = 0; c < 3; c++)
      memset(s->grid + (size_t)c * s->md + (size_t)x0 * plane, 0,
             (size_t)(x1 - x0) * plane * sizeof(double));
    spread_slab(s, F, T, S, x0, x1);
  }
  s->t_spread += now() - t0;
}

/* u_k = (I - k k / k^2) f_k / (eta k^2) in place; the zero mode (mean flow)
 * and Nyquist modes are set to zero. The 1/N of FFTW's unnormalised pair is
 * folded in. */
static void stokes_multiply(ms__spectral *s) {
  fftw_complex *c0 = (fftw_complex *)s->grid, *c1 = c0 + s->md / 2, *c2 = c1 + s->md / 2;
  double norm = 1.0 / ((double)s->ng[0] * (double)s->ng[1] * (double)s->ng[2] * s->eta);
  size_t nzc = s->nzc;
  MS__OMP(parallel for schedule(static) if(s->m >= GRID_OMP_MIN))
  for (int i = 0; i < s->ng[0]; i++) {
    double kx = s->kv[0][i];
    for (int j = 0; j < s->ng[1]; j++) {
      double ky = s->kv[1][j];
      size_t row = ((size_t)i * (size_t)s->ng[1] + (size_t)j) * nzc;
      int zap = s->nyq[0][i] || s->nyq[1][j];
      for (size_t l = 0; l < nzc; l++) {
        size_t q = row + l;
        double kz = s->kv[2][l];
        double k2 = kx * kx + ky * ky + kz * kz;
        if (zap || s->nyq[2][l] || k2 == 0) {
          c0[q][0] = c0[q][1] = c1[q][0] = c1[q][1] = c2[q][0] = c2[q][1] = 0;
          continue;
        }
        double ik2 = 1 / k2, sc = norm * ik2;
        for (int h = 0; h < 2; h++) {
          double kf = (kx * c0[q][h] + ky * c1[q][h] + kz * c2[q][h]) * ik2;
          c0[q][h] = sc * (c0[q][h] - kx * kf);
          c1[q][h] = sc * (c1[q][h] - ky * kf);
          c2[q][h] = sc * (c2[q][h] - kz * kf);
        }
      }
    }
  }
}

/* V_c = sum_g u_c Delta dV (17) and D_cj = sum_g u_c d_j Xi dV, the
 * transpose of spread(). */
static void interp(ms__spectral *s, double *V, double *D) {
  double t0 = now();
  const double *g0 = s->grid;
  size_t n1 = (size_t)s->ng[1], nzp = 2 * s->nzc, m = s->md;
  /* each particle reads the grid and writes its own outputs: any split over
   * threads gives the serial bits */
  MS__OMP(parallel for schedule(static) if(s->n >= SPEC_OMP_MIN))
  for (size_t ii = 0; ii < s->n; ii++) {
    size_t i = s->order[ii];
    int Px = s->np[3 * i], Py = s->np[3 * i + 1], Pz = s->np[3 * i + 2];
    size_t ox = s->off[3 * i], oy = s->off[3 * i + 1], oz = s->off[3 * i + 2];
    const double *dz = s->wd + oz, *xz = s->wx + oz, *pz = s->wp + oz;
    const int *iz = s->wi + oz;
    int wz = s->wrap[3 * i + 2];
    double v[3] = {0, 0, 0}, dd[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int a = 0; a < Px; a++) {
      double dxa = s->wd[ox + a], xxa = s->wx[ox + a], pxa = s->wp[ox + a];
      size_t ra = (size_t)s->wi[ox + a] * n1;
      for (int b = 0; b < Py; b++) {
        const double *r0 = g0 + (ra + (size_t)s->wi[oy + b]) * nzp;
        double sd0 = 0, sd1 = 0, sd2 = 0, sx0 = 0, sx1 = 0, sx2 = 0, sp0 = 0, sp1 = 0, sp2 = 0;
        const double *q0 = r0 + iz[0];
        for (int k = 0; k < Pz; k++) {
          size_t z = wz ? (size_t)iz[k] - (size_t)iz[0] : (size_t)k; /* q0-relative */
          double u0 = q0[z], u1 = q0[z + m], u2 = q0[z + 2 * m];
          sd0 += u0 * dz[k];
          sd1 += u1 * dz[k];
          sd2 += u2 * dz[k];
          sx0 += u0 * xz[k];
          sx1 += u1 * xz[k];
          sx2 += u2 * xz[k];
          sp0 += u0 * pz[k];
          sp1 += u1 * pz[k];
          sp2 += u2 * pz[k];
        }
        double dxy = dxa * s->wd[oy + b];
        double xy = xxa * s->wx[oy + b], pxy = pxa * s->wx[oy + b], xpy = xxa * s->wp[oy + b];
        v[0] += dxy * sd0;
        v[1] += dxy * sd1;
        v[2] += dxy * sd2;
        dd[0] += pxy * sx0;
        dd[1] += xpy * sx0;
        dd[2] += xy * sp0;
        dd[3] += pxy * sx1;
        dd[4] += xpy * sx1;
        dd[5] += xy * sp1;
        dd[6] += pxy * sx2;
        dd[7] += xpy * sx2;
        dd[8] += xy * sp2;
      }
    }
    for (int c = 0; c < 3; c++) V[3 * i + c] = v[c] * s->dvol;
    if (D)
      for (int k = 0; k < 9; k++) D[9 * i + k] = dd[k] * s->dvol;
  }
  s->t_interp += now() - t0;
}

/* FOURIER mode: Xi-average of the scalar field in scr, per particle. */
static void interp_scalar(ms__spectral *s, double *out, size_t stride) {
  double t0 = now();
  size_t n1 = (size_t)s->ng[1], nzp = 2 * s->nzc;
  MS__OMP(parallel for schedule(static) if(s->n >= SPEC_OMP_MIN))
  for (size_t ii = 0; ii < s->n; ii++) {
    size_t i = s->order[ii];
    int Px = s->np[3 * i], Py = s->np[3 * i + 1], Pz = s->np[3 * i + 2];
    size_t ox = s->off[3 * i], oy = s->off[3 * i + 1], oz = s->off[3 * i + 2];
    double acc = 0;
    for (int a = 0; a < Px; a++) {
      size_t ra = (size_t)s->wi[ox + a] * n1;
      for (int b = 0; b < Py; b++) {
        const double *r0 = s->scr + (ra + (size_t)s->wi[oy + b]) * nzp;
        double sz = 0;
        for (int k = 0; k < Pz; k++) sz += r0[s->wi[oz + k]] * s->wx[oz + k];
        acc += s->wx[ox + a] * s->wx[oy + b] * sz;
      }
    }
    out[stride * i] = acc * s->dvol;
  }
  s->t_interp += now() - t0;
}

/* FOURIER mode: field q of the velocity gradient into scr, transformed back:
 * q = 0..2 the vorticity components, 3..8 the strain E00 E11 E22 E01 E02 E12. */
static void derivative_field(ms__spectral *s, int q) {
  const fftw_complex *c[3];
  c[0] = (const fftw_complex *)s->grid;
  c[1] = c[0] + s->md / 2;
  c[2] = c[1] + s->md / 2;
  fftw_complex *o = (fftw_complex *)s->scr;
  static const int pa[9][4] = {
      /* field = i (k_a u_b - k_c u_d) * w   as {a, b, c, d}; w = 1 or 1/2 */
      {1, 2, 2, 1}, {2, 0, 0, 2}, {0, 1, 1, 0}, {0, 0, -1, -1}, {1, 1, -1, -1},
      {2, 2, -1, -1}, {1, 0, 0, 1}, {2, 0, 0, 2}, {2, 1, 1, 2}};
  const int *e = pa[q];
  int strain = q >= 3, sym = q >= 6;
  MS__OMP(parallel for schedule(static) if(s->m >= GRID_OMP_MIN))
  for (int i = 0; i < s->ng[0]; i++)
    for (int j = 0; j < s->ng[1]; j++)
      for (size_t l = 0; l < s->nzc; l++) {
        size_t idx = ((size_t)i * (size_t)s->ng[1] + (size_t)j) * s->nzc + l;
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
  spread(s, F, T, S);
  double t0 = now();
  fftw_execute(s->fwd);
  stokes_multiply(s);
  if (s->deriv == MS__SPECTRAL_FOURIER) {
    int nf = E ? 9 : 3;
    for (int q = 0; q < nf; q++) {
      derivative_field(s, q);
      double t1 = now();
      s->t_fft += t1 - t0;
      if (q < 3) {
        interp_scalar(s, O + q, 3);
      } else {
        static const int slot[6] = {0, 4, 8, 1, 2, 5};
        interp_scalar(s, E + slot[q - 3], 9);
      }
      t0 = now();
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
  s->t_fft += now() - t0;
  if (s->deriv == MS__SPECTRAL_FOURIER) {
    interp(s, V, NULL);
    return;
  }
  double *D = s->dd;
  interp(s, V, D);
  for (size_t i = 0; i < n; i++) {
    const double *d = D + 9 * i;
    /* Omega_k = (1/2) eps_kij D_ij: eq. (18) integrated by parts. */
    O[3 * i] = 0.5 * (d[5] - d[7]);
    O[3 * i + 1] = 0.5 * (d[6] - d[2]);
    O[3 * i + 2] = 0.5 * (d[1] - d[3]);
    if (E) {
      double *e = E + 9 * i;
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) e[3 * a + b] = -0.5 * (d[3 * a + b] + d[3 * b + a]);
    }
  }
}

static int all_finite(const double *v, size_t len) {
  for (size_t k = 0; k < len; k++)
    if (!isfinite(v[k])) return 0;
  return 1;
}

/* Stresslet coordinates c_a = B_a : E (drops any trace) and back. */
static void to_coords(size_t n, const double *E, double *c) {
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 5; a++) {
      double acc = 0;
      for (int k = 0; k < 9; k++) acc += basis[a][k] * E[9 * i + k];
      c[5 * i + a] = acc;
    }
}

static void from_coords(size_t n, const double *c, double *S) {
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 9; k++) {
      double acc = 0;
      for (int a = 0; a < 5; a++) acc += basis[a][k] * c[5 * i + a];
      S[9 * i + k] = acc;
    }
}

static double dot(const double *a, const double *b, size_t len) {
  double acc = 0;
  for (size_t k = 0; k < len; k++) acc += a[k] * b[k];
  return acc;
}

/* Full level: the stresslets that make every particle's Xi-averaged strain
 * vanish (16). By linearity E = E0 + E(S), and -E(S) is, in the orthonormal
 * coordinates, the symmetric positive semi-definite operator M = J^T L J
 * (J the dipole spreading, L the Stokes solve), so M x = E0 is solved by CG,
 * preconditioned with the inverse self term 20 pi eta a^3 / 3, from the warm
 * start Sin. The velocities and rotations of each pass are accumulated with
 * the same coefficients, so no final pass is needed. On return va, oa hold
 * V and Omega and cx the stresslet coordinates. */
static ms_status stresslet_solve(ms__spectral *s, const double *F, const double *T,
                                 const double *Sin, char *msg) {
  size_t n = s->n, n5 = 5 * n, n3 = 3 * n;
  double *x = s->cx, *r = s->cr, *z = s->cz, *p = s->cp, *q = s->cq;
  apply(s, F, T, NULL, s->va, s->oa, s->et);
  to_coords(n, s->et, r); /* r = b = E0 */
  double bnorm = sqrt(dot(r, r, n5));
  s->iters = 0;
  s->resid = 0;
  if (bnorm == 0) { /* nothing drives a strain: S = 0 exactly */
    memset(x, 0, n5 * sizeof(double));
    return MS_OK;
  }
  int warm = 0;
  if (Sin) {
    to_coords(n, Sin, x);
    for (size_t k = 0; k < n5; k++) warm |= x[k] != 0;
  }
  if (warm) {
    from_coords(n, x, s->st);
    apply(s, NULL, NULL, s->st, s->vt, s->ot, s->et);
    to_coords(n, s->et, q); /* E(x) = -M x */
    for (size_t k = 0; k < n5; k++) r[k] += q[k];
    for (size_t k = 0; k < n3; k++) {
      s->va[k] += s->vt[k];
      s->oa[k] += s->ot[k];
    }
  } else {
    memset(x, 0, n5 * sizeof(double));
  }
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 5; a++) z[5 * i + a] = s->pre[i] * r[5 * i + a];
  memcpy(p, z, n5 * sizeof(double));
  double rz = dot(r, z, n5), rn = sqrt(dot(r, r, n5));
  int it = 0;
  while (rn > s->cg_tol * bnorm) {
    if (it >= s->cg_max) {
      s->iters = it;
      s->resid = rn / bnorm;
      return ms__fail(msg, MS_ERR_NOCONV,
                      "spectral: stresslet CG stopped after %d iterations at relative residual "
                      "%.3g > stresslet_tol %.3g",
                      it, rn / bnorm, s->cg_tol);
    }
    from_coords(n, p, s->st);
    apply(s, NULL, NULL, s->st, s->vt, s->ot, s->et);
    to_coords(n, s->et, q);
    for (size_t k = 0; k < n5; k++) q[k] = -q[k]; /* q = M p */
    double pq = dot(p, q, n5);
    if (!(pq > 0)) {
      s->iters = it;
      s->resid = rn / bnorm;
      return ms__fail(msg, MS_ERR_NOCONV,
                      "spectral: stresslet CG broke down (p.Mp = %.3g) after %d iterations at "
                      "relative residual %.3g (coincident particles?)",
                      pq, it, rn / bnorm);
    }
    double alpha = rz / pq;
    for (size_t k = 0; k < n5; k++) {
      x[k] += alpha * p[k];
      r[k] -= alpha * q[k];
    }
    for (size_t k = 0; k < n3; k++) {
      s->va[k] += alpha * s->vt[k];
      s->oa[k] += alpha * s->ot[k];
    }
    for (size_t i = 0; i < n; i++)
      for (int a = 0; a < 5; a++) z[5 * i + a] = s->pre[i] * r[5 * i + a];
    double rzn = dot(r, z, n5), beta = rzn / rz;
    rz = rzn;
    for (size_t k = 0; k < n5; k++) p[k] = z[k] + beta * p[k];
    rn = sqrt(dot(r, r, n5));
    it++;
  }
  s->iters = it;
  s->resid = rn / bnorm;
  return MS_OK;
}

static ms_status check_inputs(const ms__spectral *s, const double *pos, const double *force,
                              const double *torque, const double *S, char *msg) {
  size_t n = s->n;
  if (!all_finite(pos, 3 * n)) return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite position");
  if (force && !all_finite(force, 3 * n))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite force");
  if (torque && !all_finite(torque, 3 * n))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite torque");
  if (S && !all_finite(S, 9 * n))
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
  weights(s, pos);
  s->iters = 0;
  s->resid = 0;
  if (s->level == MS_FCM_FORCES) {
    apply(s, force, NULL, NULL, s->va, s->oa, NULL);
    if (torque) /* the particle's own rotlet, not spread: 1/(8 pi eta a^3) */
      for (size_t i = 0; i < n; i++) {
        double a = s->radius[i], c = 1 / (8 * M_PI * s->eta * a * a * a);
        for (int k = 0; k < 3; k++) s->oa[3 * i + k] += c * torque[3 * i + k];
      }
  } else if (s->level == MS_FCM_TORQUES) {
    apply(s, force, torque, NULL, s->va, s->oa, NULL);
  } else {
    st = stresslet_solve(s, force, torque, S, msg);
    if (st != MS_OK) return st;
    from_coords(n, s->cx, s->st);
  }
  if (!all_finite(s->va, 3 * n) || !all_finite(s->oa, 3 * n) ||
      (full && !all_finite(s->st, 9 * n)))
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
  weights(s, pos);
  apply(s, force, torque, S, s->vt, s->ot, E ? s->et : NULL);
  if (!all_finite(s->vt, 3 * n) || !all_finite(s->ot, 3 * n) || (E && !all_finite(s->et, 9 * n)))
    return ms__fail(msg, MS_ERR_NONFINITE, "spectral: non-finite result (inputs too large?)");
  memcpy(vel, s->vt, 3 * n * sizeof(double));
  memcpy(rot, s->ot, 3 * n * sizeof(double));
  if (E) memcpy(E, s->et, 9 * n * sizeof(double));
  return MS_OK;
}
