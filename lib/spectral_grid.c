/* The periodic backend's grid (spectral_grid.h). */
#include "spectral_grid.h"

#include <stdint.h>

#define R2 0.70710678118654752440 /* 1/sqrt(2) */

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

double ms__solve_xexp(double c, double q) {
  double lo = 1, hi = 800;
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi);
    if (c * mid * exp(-mid) > q)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

void ms__spectral_rule(ms_fcm_level level, double tol, double *sigma_dx, double *half_width) {
  if (!(tol > 0)) tol = 1e-300;
  double q = tol / 2;
  /* bisection: C_RES x e^-x is decreasing on [1, inf), C_TRUNC erfc on [0, inf) */
  double x = ms__solve_xexp(C_RES, q) / (level == MS_FCM_FORCES ? KAPPA_F : 1.0);
  double lo = 0, hi = 40;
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

long ms__smooth_up(long m) {
  if (m < 1) m = 1;
  for (long k = m;; k++) {
    long r = k;
    const long p[4] = {2, 3, 5, 7};
    for (int i = 0; i < 4; i++)
      while (r % p[i] == 0) r /= p[i];
    if (r == 1) return k;
  }
}

static const char axis_name[3] = {'x', 'y', 'z'};

ms_status ms__spectral_choose(const ms_fluid_params *p, size_t n, const double *radii,
                              ms__spectral_geom *g, char *msg) {
  int user_grid = p->grid[0] != 0 || p->grid[1] != 0 || p->grid[2] != 0;
  double amin = INFINITY, amax = 0;
  size_t imax = 0;
  for (size_t i = 0; i < n; i++) {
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
                        "spectral: box side %c = %g needs %.3g grid points at dx = %.3g",
                        axis_name[d], p->box[d], want, h);
      ng[d] = (int)ms__smooth_up(want < 8 ? 8 : (long)want);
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
    return ms__fail(msg, MS_ERR_NOMEM, "spectral: grid %d x %d x %d too large", ng[0], ng[1],
                    ng[2]);
  size_t m = (size_t)ng[0] * (size_t)ng[1] * 2 * nzc;

  g->dvol = 1;
  for (int d = 0; d < 3; d++) {
    g->box[d] = p->box[d];
    g->ng[d] = ng[d];
    g->dx[d] = dx[d];
    g->dvol *= dx[d];
  }
  g->nzc = nzc;
  g->m = m;
  g->md = m + 24;
  g->support = support;
  g->sigma_dx = sxmin / dxmax;
  g->hw = hw;
  return MS_OK;
}

void ms__spectral_wavenumbers(const ms__spectral_geom *g, double *const kv[3],
                              unsigned char *const nyq[3]) {
  for (int d = 0; d < 3; d++) {
    size_t len = d == 2 ? g->nzc : (size_t)g->ng[d];
    for (size_t j = 0; j < len; j++) {
      long q = (long)j <= g->ng[d] / 2 ? (long)j : (long)j - g->ng[d];
      kv[d][j] = 2 * M_PI * (double)q / g->box[d];
      /* The Nyquist index of an even size is its own alias: zeroing it keeps
       * every multiplier Hermitian and the operator symmetric. */
      nyq[d][j] = (g->ng[d] % 2 == 0 && (long)j == g->ng[d] / 2);
    }
  }
}
