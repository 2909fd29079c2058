/* The grid part of the Ewald split (ewald_grid.h): the spectral backend's
 * spreader (spectral_spread.h) with the screened envelopes' widths, one
 * r2c/c2r pair for the three components, the screened Stokes multiplier.
 * Every threaded loop gives the serial bits. */
#include "ewald_grid.h"

#include "spectral_spread.h"
#include "workspace.h"

#include <fftw3.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>


struct ms__ewald_grid {
  size_t n;
  int ng[3];
  double box[3], dx[3], dvol, c, tau, eta;
  size_t nzc, m, md; /* complex points along z; doubles per component; component stride */
  double *grid;      /* 3 md */
  fftw_plan fwd, inv;
  double *kv[3], *ek[3]; /* wavenumbers and exp(-tau k^2) per axis index */
  unsigned char *nyq[3];
  ms__spreader *sp;      /* the stencils */
  double *dd;            /* 9n: integrals of u_c d_j (Xi Gaussian) */
  ms__wksp wk;
  double t_spread, t_fft, t_interp;
};

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void ms__ewald_grid_destroy(ms__ewald_grid *g) {
  if (!g) return;
  if (g->fwd) fftw_destroy_plan(g->fwd);
  if (g->inv) fftw_destroy_plan(g->inv);
  fftw_free(g->grid);
  ms__spreader_destroy(g->sp);
  ms__wksp_release(&g->wk);
  free(g);
}

static ms_status plan(ms__ewald_grid *g, unsigned flags) {
  fftw_iodim64 dr[3], dc[3], hr, hc;
  ptrdiff_t nzp = 2 * (ptrdiff_t)g->nzc;
  for (int d = 0; d < 3; d++) dr[d].n = dc[d].n = g->ng[d];
  dr[0].is = g->ng[1] * nzp;
  dr[0].os = g->ng[1] * (ptrdiff_t)g->nzc;
  dr[1].is = nzp;
  dr[1].os = (ptrdiff_t)g->nzc;
  dr[2].is = dr[2].os = 1;
  for (int d = 0; d < 3; d++) {
    dc[d].is = dr[d].os;
    dc[d].os = dr[d].is;
  }
  hr.n = hc.n = 3;
  hr.is = (ptrdiff_t)g->md;
  hr.os = (ptrdiff_t)(g->md / 2);
  hc.is = hr.os;
  hc.os = hr.is;
#ifdef MS_HAVE_FFTW_OMP
  /* the planner's thread count is global: set for these plans, then put back */
  int nt0 = fftw_init_threads() ? fftw_planner_nthreads() : 0;
  if (nt0 > 0) fftw_plan_with_nthreads(g->m >= MS__GRID_OMP_MIN ? ms__threads() : 1);
#endif
  g->fwd = fftw_plan_guru64_dft_r2c(3, dr, 1, &hr, g->grid, (fftw_complex *)g->grid, flags);
  g->inv = fftw_plan_guru64_dft_c2r(3, dc, 1, &hc, (fftw_complex *)g->grid, g->grid, flags);
#ifdef MS_HAVE_FFTW_OMP
  if (nt0 > 0) fftw_plan_with_nthreads(nt0);
#endif
  return g->fwd && g->inv ? MS_OK : MS_ERR_NOMEM;
}

ms_status ms__ewald_grid_create(size_t n, const double *vd, const double *vx, const int ng[3],
                                const double box[3], double hw, double c, double tau, double eta,
                                unsigned fftw_flags, ms__ewald_grid **out) {
  *out = NULL;
  ms__ewald_grid *g = calloc(1, sizeof *g);
  if (!g) return MS_ERR_NOMEM;
  g->n = n;
  g->c = c;
  g->tau = tau;
  g->eta = eta;
  g->dvol = 1;
  for (int d = 0; d < 3; d++) {
    g->ng[d] = ng[d];
    g->box[d] = box[d];
    g->dx[d] = box[d] / ng[d];
    g->dvol *= g->dx[d];
  }
  g->nzc = (size_t)ng[2] / 2 + 1;
  g->m = (size_t)ng[0] * (size_t)ng[1] * 2 * g->nzc;
  g->md = g->m + 24; /* three cache lines apart: the streams miss different L1 sets */
  ms__spectral_geom geo = {.dvol = g->dvol, .nzc = g->nzc, .m = g->m, .md = g->md, .hw = hw};
  for (int d = 0; d < 3; d++) {
    geo.ng[d] = ng[d];
    geo.box[d] = box[d];
    geo.dx[d] = g->dx[d];
  }
  const size_t len[3] = {(size_t)ng[0], (size_t)ng[1], g->nzc};
  const ms__wksp_item items[] = {
      MS__WK(g->dd, 9 * n),     MS__WK(g->kv[0], len[0]), MS__WK(g->kv[1], len[1]),
      MS__WK(g->kv[2], len[2]), MS__WK(g->ek[0], len[0]), MS__WK(g->ek[1], len[1]),
      MS__WK(g->ek[2], len[2]), MS__WK(g->nyq[0], len[0]), MS__WK(g->nyq[1], len[1]),
      MS__WK(g->nyq[2], len[2])};
  int ok = ms__wksp_reserve(&g->wk, items, sizeof items / sizeof items[0]) == MS_OK;
  /* the spreader's Gaussians: standard deviations of the spread variances;
   * its cache blocks sized by particle 0's */
  double *sd = ok ? malloc(2 * (n ? n : 1) * sizeof(double)) : NULL;
  ok = ok && sd;
  if (ok) {
    for (size_t i = 0; i < n; i++) {
      sd[i] = sqrt(vd[i]);
      sd[n + i] = sqrt(vx[i]);
    }
    ok = ms__spreader_create_widths(n, sd, sd + n, &geo, n ? sd[0] : 1, &g->sp) == MS_OK;
  }
  free(sd);
  if (ok) g->grid = fftw_malloc(3 * g->md * sizeof(double));
  ok = ok && g->grid;
  if (!ok || plan(g, fftw_flags) != MS_OK) {
    ms__ewald_grid_destroy(g);
    return MS_ERR_NOMEM;
  }
  ms__spectral_wavenumbers(&geo, g->kv, g->nyq);
  for (int d = 0; d < 3; d++)
    for (size_t j = 0; j < len[d]; j++) g->ek[d][j] = exp(-tau * g->kv[d][j] * g->kv[d][j]);
  memset(g->grid, 0, 3 * g->md * sizeof(double)); /* page faults now, not in a solve */
  *out = g;
  return MS_OK;
}

size_t ms__ewald_grid_bytes(const ms__ewald_grid *g) {
  if (!g) return 0;
  return 3 * g->md * sizeof(double) + g->wk.bytes + ms__spreader_bytes(g->sp);
}

int ms__ewald_grid_support(const ms__ewald_grid *g) {
  int d = 0;
  for (int k = 1; k < 3; k++)
    if (g->dx[k] > g->dx[d]) d = k;
  return ms__spreader_support(g->sp, 0, d);
}

void ms__ewald_grid_timings(const ms__ewald_grid *g, double *spread, double *fft, double *interp) {
  if (spread) *spread = g->t_spread;
  if (fft) *fft = g->t_fft;
  if (interp) *interp = g->t_interp;
}

void ms__ewald_grid_points(ms__ewald_grid *g, const double *pos) {
  ms__spreader_points(g->sp, pos);
}

static void spread(ms__ewald_grid *g, const double *F, const double *T, const double *S) {
  double t0 = now();
  ms__spreader_spread(g->sp, F, T, S, g->grid);
  g->t_spread += now() - t0;
}

/* u_k = G(k) (1 + c k^2) exp(-tau k^2) f_k / eta, G = (I - k k / k^2) / k^2,
 * zero and Nyquist modes zeroed, FFTW's 1/N folded in. */
static void multiply(ms__ewald_grid *g) {
  fftw_complex *c0 = (fftw_complex *)g->grid, *c1 = c0 + g->md / 2, *c2 = c1 + g->md / 2;
  const double norm = 1.0 / ((double)g->ng[0] * (double)g->ng[1] * (double)g->ng[2] * g->eta);
  const size_t nzc = g->nzc;
  MS__OMP(parallel for schedule(static) if(g->m >= MS__GRID_OMP_MIN))
  for (int i = 0; i < g->ng[0]; i++) {
    double kx = g->kv[0][i], ex = g->ek[0][i];
    for (int j = 0; j < g->ng[1]; j++) {
      double ky = g->kv[1][j], exy = ex * g->ek[1][j];
      size_t row = ((size_t)i * (size_t)g->ng[1] + (size_t)j) * nzc;
      int zap = g->nyq[0][i] || g->nyq[1][j];
      for (size_t l = 0; l < nzc; l++) {
        size_t q = row + l;
        double kz = g->kv[2][l], k2 = kx * kx + ky * ky + kz * kz;
        if (zap || g->nyq[2][l] || k2 == 0) {
          c0[q][0] = c0[q][1] = c1[q][0] = c1[q][1] = c2[q][0] = c2[q][1] = 0;
          continue;
        }
        double ik2 = 1 / k2, sc = norm * ik2 * (1 + g->c * k2) * exy * g->ek[2][l];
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

/* V_c = sum u_c Delta dV and D_cj = sum u_c d_j Xi dV: the transpose of
 * spread(). */
static void interp(ms__ewald_grid *g, double *V, double *D) {
  double t0 = now();
  ms__spreader_interp(g->sp, g->grid, V, D);
  g->t_interp += now() - t0;
}

void ms__ewald_grid_apply(ms__ewald_grid *g, const double *F, const double *T, const double *S,
                          double *V, double *O, double *E) {
  spread(g, F, T, S);
  double t0 = now();
  fftw_execute(g->fwd);
  multiply(g);
  fftw_execute(g->inv);
  g->t_fft += now() - t0;
  interp(g, V, g->dd);
  for (size_t i = 0; i < g->n; i++) {
    const double *d = g->dd + 9 * i;
    /* Omega_k = (1/2) eps_kij D_ij (eq. 18 by parts), E = -sym D */
    O[3 * i] = 0.5 * (d[5] - d[7]);
    O[3 * i + 1] = 0.5 * (d[6] - d[2]);
    O[3 * i + 2] = 0.5 * (d[1] - d[3]);
    if (E)
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) E[9 * i + 3 * a + b] = -0.5 * (d[3 * a + b] + d[3 * b + a]);
  }
}
