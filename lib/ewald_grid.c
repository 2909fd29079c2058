/* The grid part of the Ewald split (ewald_grid.h): separable Gaussian
 * stencils, one r2c/c2r pair for the three components, the screened Stokes
 * multiplier. Every threaded loop gives the serial bits: the spreading is
 * split into slabs of x planes, each written by one thread in the serial
 * order of particles; the averaging writes each particle's own outputs. */
#include "ewald_grid.h"

#include "workspace.h"

#include <fftw3.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Threads from this many particles or doubles per grid component. */
#define GRID_PART_OMP_MIN 16
#define GRID_OMP_MIN ((size_t)24 * 24 * 26)

struct ms__ewald_grid {
  size_t n;
  int ng[3];
  double box[3], dx[3], dvol, c, tau, eta;
  size_t nzc, m, md; /* complex points along z; doubles per component; component stride */
  double *grid;      /* 3 md */
  fftw_plan fwd, inv;
  double *kv[3], *ek[3]; /* wavenumbers and exp(-tau k^2) per axis index */
  unsigned char *nyq[3];
  double *sd, *sx; /* n: standard deviations of the two Gaussians */
  int *np;         /* 3n: stencil points */
  size_t *off;     /* 3n: offsets into the weights */
  double *wd, *wx, *wp;
  int *wi, *wrap;
  size_t *order, *key, *count, nblock;
  int bsz[3], nb[3];
  double *dd; /* 9n: integrals of u_c d_j (Xi Gaussian) */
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
  if (nt0 > 0) fftw_plan_with_nthreads(g->m >= GRID_OMP_MIN ? ms__threads() : 1);
#endif
  g->fwd = fftw_plan_guru64_dft_r2c(3, dr, 1, &hr, g->grid, (fftw_complex *)g->grid, flags);
  g->inv = fftw_plan_guru64_dft_c2r(3, dc, 1, &hc, (fftw_complex *)g->grid, g->grid, flags);
#ifdef MS_HAVE_FFTW_OMP
  if (nt0 > 0) fftw_plan_with_nthreads(nt0);
#endif
  return g->fwd && g->inv ? MS_OK : MS_ERR_NOMEM;
}

/* Points of a stencil cut at hw standard deviations on either side, for
 * spread variance v and spacing h: at least 2; more than the grid's when
 * a stencil wider than the box folds onto itself. */
static int stencil_points(double hw, double v, double h) {
  int P = (int)ceil(2 * hw * sqrt(v) / h - 1e-9);
  return P < 2 ? 2 : P;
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
  /* stencil points of each particle and axis; the blocks of about one
   * stencil (particle 0's), whose particles share cache */
  size_t nw = 0;
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) nw += (size_t)stencil_points(hw, vd[i], g->dx[d]);
  g->nblock = 1;
  for (int d = 0; d < 3; d++) {
    int b = stencil_points(hw, vd[0], g->dx[d]);
    b = b < 4 ? 4 : b;
    if (b > ng[d]) b = ng[d];
    g->bsz[d] = b;
    g->nb[d] = (ng[d] + b - 1) / b;
    g->nblock *= (size_t)g->nb[d];
  }
  const size_t len[3] = {(size_t)ng[0], (size_t)ng[1], g->nzc};
  const ms__wksp_item items[] = {
      MS__WK(g->sd, n),         MS__WK(g->sx, n),         MS__WK(g->np, 3 * n),
      MS__WK(g->off, 3 * n),    MS__WK(g->dd, 9 * n),     MS__WK(g->wd, nw),
      MS__WK(g->wx, nw),        MS__WK(g->wp, nw),        MS__WK(g->wi, nw),
      MS__WK(g->wrap, 3 * n),   MS__WK(g->order, n),      MS__WK(g->key, n),
      MS__WK(g->count, g->nblock + 1), MS__WK(g->kv[0], len[0]), MS__WK(g->kv[1], len[1]),
      MS__WK(g->kv[2], len[2]), MS__WK(g->ek[0], len[0]), MS__WK(g->ek[1], len[1]),
      MS__WK(g->ek[2], len[2]), MS__WK(g->nyq[0], len[0]), MS__WK(g->nyq[1], len[1]),
      MS__WK(g->nyq[2], len[2])};
  int ok = ms__wksp_reserve(&g->wk, items, sizeof items / sizeof items[0]) == MS_OK;
  nw = 0;
  for (size_t i = 0; ok && i < n; i++) {
    g->sd[i] = sqrt(vd[i]);
    g->sx[i] = sqrt(vx[i]);
    for (int d = 0; d < 3; d++) {
      int P = stencil_points(hw, vd[i], g->dx[d]);
      g->np[3 * i + d] = P;
      g->off[3 * i + d] = nw;
      nw += (size_t)P;
    }
  }
  if (ok) g->grid = fftw_malloc(3 * g->md * sizeof(double));
  ok = ok && g->grid;
  if (!ok || plan(g, fftw_flags) != MS_OK) {
    ms__ewald_grid_destroy(g);
    return MS_ERR_NOMEM;
  }
  for (int d = 0; d < 3; d++) {
    for (size_t j = 0; j < len[d]; j++) {
      long q = (long)j <= ng[d] / 2 ? (long)j : (long)j - ng[d];
      double k = 2 * M_PI * (double)q / box[d];
      g->kv[d][j] = k;
      g->ek[d][j] = exp(-tau * k * k);
      /* an even size's Nyquist index is its own alias: zeroed, the
       * multiplier stays Hermitian and the operator symmetric */
      g->nyq[d][j] = ng[d] % 2 == 0 && (long)j == ng[d] / 2;
    }
  }
  memset(g->grid, 0, 3 * g->md * sizeof(double)); /* page faults now, not in a solve */
  *out = g;
  return MS_OK;
}

size_t ms__ewald_grid_bytes(const ms__ewald_grid *g) {
  if (!g) return 0;
  return 3 * g->md * sizeof(double) + g->wk.bytes;
}

int ms__ewald_grid_support(const ms__ewald_grid *g) {
  int d = 0;
  for (int k = 1; k < 3; k++)
    if (g->dx[k] > g->dx[d]) d = k;
  return g->np[d];
}

void ms__ewald_grid_timings(const ms__ewald_grid *g, double *spread, double *fft, double *interp) {
  if (spread) *spread = g->t_spread;
  if (fft) *fft = g->t_fft;
  if (interp) *interp = g->t_interp;
}

void ms__ewald_grid_points(ms__ewald_grid *g, const double *pos) {
  MS__OMP(parallel for schedule(static) if(g->n >= GRID_PART_OMP_MIN))
  for (size_t i = 0; i < g->n; i++) {
    double sd = g->sd[i], sx = g->sx[i];
    double cd = 1 / (sqrt(2 * M_PI) * sd), cx = 1 / (sqrt(2 * M_PI) * sx);
    double ad = 1 / (2 * sd * sd), ax = 1 / (2 * sx * sx);
    size_t key = 0;
    for (int d = 0; d < 3; d++) {
      double L = g->box[d], h = g->dx[d];
      long ng = g->ng[d];
      double x = fmod(pos[3 * i + d], L); /* exact: any position lands in the box */
      if (x < 0) x += L;
      int P = g->np[3 * i + d];
      double t = x / h;
      long base = P % 2 == 0 ? (long)floor(t) - P / 2 + 1 : (long)floor(t + 0.5) - (P - 1) / 2;
      size_t o = g->off[3 * i + d];
      for (int k = 0; k < P; k++) {
        long j = base + k;
        double r = (double)j * h - x, r2 = r * r, gx = cx * exp(-ax * r2);
        g->wd[o + k] = cd * exp(-ad * r2);
        g->wx[o + k] = gx;
        g->wp[o + k] = -2 * ax * r * gx;
        long jw = j % ng;
        g->wi[o + k] = (int)(jw < 0 ? jw + ng : jw);
      }
      g->wrap[3 * i + d] = g->wi[o + P - 1] != g->wi[o] + P - 1;
      long cb = (long)floor(t);
      cb = cb < 0 ? 0 : cb >= ng ? ng - 1 : cb;
      key = key * (size_t)g->nb[d] + (size_t)(cb / g->bsz[d]);
    }
    g->key[i] = key;
  }
  memset(g->count, 0, (g->nblock + 1) * sizeof(size_t));
  for (size_t i = 0; i < g->n; i++) g->count[g->key[i] + 1]++;
  for (size_t b = 0; b < g->nblock; b++) g->count[b + 1] += g->count[b];
  for (size_t i = 0; i < g->n; i++) g->order[g->count[g->key[i]]++] = i;
}

/* G_cj = S_cj + (1/2) eps_cjk tau_k, eq. (12). */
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

static void spread_slab(ms__ewald_grid *g, const double *F, const double *T, const double *S,
                        int x0, int x1) {
  size_t n1 = (size_t)g->ng[1], nzp = 2 * g->nzc;
  for (size_t ii = 0; ii < g->n; ii++) {
    size_t i = g->order[ii];
    double f[3] = {0, 0, 0}, G[9];
    if (F)
      for (int c = 0; c < 3; c++) f[c] = F[3 * i + c];
    dipole(T ? T + 3 * i : NULL, S ? S + 9 * i : NULL, G);
    int mono = f[0] != 0 || f[1] != 0 || f[2] != 0, dip = 0;
    for (int k = 0; k < 9; k++) dip |= G[k] != 0;
    if (!mono && !dip) continue;
    int Px = g->np[3 * i], Py = g->np[3 * i + 1], Pz = g->np[3 * i + 2];
    size_t ox = g->off[3 * i], oy = g->off[3 * i + 1], oz = g->off[3 * i + 2];
    const double *dz = g->wd + oz, *xz = g->wx + oz, *pz = g->wp + oz;
    const int *iz = g->wi + oz;
    int wz = g->wrap[3 * i + 2];
    for (int a = 0; a < Px; a++) {
      int ix = g->wi[ox + a];
      if (ix < x0 || ix >= x1) continue;
      double dxa = g->wd[ox + a], xxa = g->wx[ox + a], pxa = g->wp[ox + a];
      for (int b = 0; b < Py; b++) {
        double dxy = dxa * g->wd[oy + b];
        double xy = xxa * g->wx[oy + b], pxy = pxa * g->wx[oy + b], xpy = xxa * g->wp[oy + b];
        double *r0 = g->grid + ((size_t)ix * n1 + (size_t)g->wi[oy + b]) * nzp;
        double *r1 = r0 + g->md, *r2 = r1 + g->md;
        double A[3], B[3], C[3];
        for (int c = 0; c < 3; c++) {
          A[c] = f[c] * dxy;                          /* times Delta_z */
          B[c] = G[3 * c] * pxy + G[3 * c + 1] * xpy; /* times Xi_z */
          C[c] = G[3 * c + 2] * xy;                   /* times dXi_z */
        }
        if (!wz) {
          double *q0 = r0 + iz[0], *q1 = r1 + iz[0], *q2 = r2 + iz[0];
          if (!dip)
            for (int k = 0; k < Pz; k++) {
              q0[k] += A[0] * dz[k];
              q1[k] += A[1] * dz[k];
              q2[k] += A[2] * dz[k];
            }
          else
            for (int k = 0; k < Pz; k++) {
              q0[k] += A[0] * dz[k] + B[0] * xz[k] + C[0] * pz[k];
              q1[k] += A[1] * dz[k] + B[1] * xz[k] + C[1] * pz[k];
              q2[k] += A[2] * dz[k] + B[2] * xz[k] + C[2] * pz[k];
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

static void spread(ms__ewald_grid *g, const double *F, const double *T, const double *S) {
  double t0 = now();
  const size_t plane = (size_t)g->ng[1] * 2 * g->nzc;
  MS__OMP(parallel if(g->n >= GRID_PART_OMP_MIN || g->m >= GRID_OMP_MIN))
  {
    int nt = 1, t = 0;
#ifdef MS_HAVE_OPENMP
    nt = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
    int x0 = (int)((long)g->ng[0] * t / nt), x1 = (int)((long)g->ng[0] * (t + 1) / nt);
    for (int c = 0; c < 3; c++)
      memset(g->grid + (size_t)c * g->md + (size_t)x0 * plane, 0,
             (size_t)(x1 - x0) * plane * sizeof(double));
    spread_slab(g, F, T, S, x0, x1);
  }
  g->t_spread += now() - t0;
}

/* u_k = G(k) (1 + c k^2) exp(-tau k^2) f_k / eta, G = (I - k k / k^2) / k^2,
 * zero and Nyquist modes zeroed, FFTW's 1/N folded in. */
static void multiply(ms__ewald_grid *g) {
  fftw_complex *c0 = (fftw_complex *)g->grid, *c1 = c0 + g->md / 2, *c2 = c1 + g->md / 2;
  const double norm = 1.0 / ((double)g->ng[0] * (double)g->ng[1] * (double)g->ng[2] * g->eta);
  const size_t nzc = g->nzc;
  MS__OMP(parallel for schedule(static) if(g->m >= GRID_OMP_MIN))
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
  const size_t n1 = (size_t)g->ng[1], nzp = 2 * g->nzc, m = g->md;
  MS__OMP(parallel for schedule(static) if(g->n >= GRID_PART_OMP_MIN))
  for (size_t ii = 0; ii < g->n; ii++) {
    size_t i = g->order[ii];
    int Px = g->np[3 * i], Py = g->np[3 * i + 1], Pz = g->np[3 * i + 2];
    size_t ox = g->off[3 * i], oy = g->off[3 * i + 1], oz = g->off[3 * i + 2];
    const double *dz = g->wd + oz, *xz = g->wx + oz, *pz = g->wp + oz;
    const int *iz = g->wi + oz;
    int wz = g->wrap[3 * i + 2];
    double v[3] = {0, 0, 0}, dd[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int a = 0; a < Px; a++) {
      double dxa = g->wd[ox + a], xxa = g->wx[ox + a], pxa = g->wp[ox + a];
      size_t ra = (size_t)g->wi[ox + a] * n1;
      for (int b = 0; b < Py; b++) {
        const double *r0 = g->grid + (ra + (size_t)g->wi[oy + b]) * nzp;
        const double *q0 = r0 + iz[0];
        double sd0 = 0, sd1 = 0, sd2 = 0, sx0 = 0, sx1 = 0, sx2 = 0, sp0 = 0, sp1 = 0, sp2 = 0;
        for (int k = 0; k < Pz; k++) {
          const double *u = wz ? r0 + iz[k] : q0 + k;
          double u0 = u[0], u1 = u[m], u2 = u[2 * m];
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
        double dxy = dxa * g->wd[oy + b];
        double xy = xxa * g->wx[oy + b], pxy = pxa * g->wx[oy + b], xpy = xxa * g->wp[oy + b];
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
    for (int c = 0; c < 3; c++) V[3 * i + c] = v[c] * g->dvol;
    for (int k = 0; k < 9; k++) D[9 * i + k] = dd[k] * g->dvol;
  }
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
