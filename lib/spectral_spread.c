/* Spreading and interpolation of the periodic backend (spectral_spread.h):
 * per particle and axis the 1D factors of the truncated Gaussians Delta
 * (14), Xi (15) and dXi/dx, sampled once per configuration; spreading is
 * the force density (12) as a P^3 loop of their products, interpolation
 * the integrals (17)-(18) against the same weights, its exact transpose. */
#include "spectral_spread.h"

#include "workspace.h"

#include <stdlib.h>
#include <string.h>

struct ms__spreader {
  size_t n;
  int ng[3];
  double box[3], dx[3], dvol;
  size_t nzc, m, md;
  double *sd, *sx;              /* n: sigma_Delta, sigma_Xi */
  int *np;                      /* 3n: support points of particle i along axis d */
  size_t *off;                  /* 3n: offset of those points in the weight arrays */
  double *wd, *wx, *wp;         /* Delta, Xi and dXi/dx 1D weights */
  int *wi;                      /* wrapped grid index of each weight */
  int *wrap;                    /* 3n: 1 if the stencil wraps around the box */
  size_t *order, *key, *count;  /* particles sorted by grid block; nblock + 1 counts */
  size_t nblock;
  int bsz[3], nb[3];            /* block size (grid points) and blocks per axis */
  ms__wksp wk;
};

ms_status ms__spreader_create(size_t n, const double *radii, const ms__spectral_geom *g,
                              ms__spreader **out) {
  return ms__spreader_create_ex(n, radii, g, n > 0 ? radii[0] : 1, out);
}

/* Either radii (the FCM envelopes) or the widths sdv, sxv themselves. */
static ms_status make(size_t n, const double *radii, const double *sdv, const double *sxv,
                      const ms__spectral_geom *g, double sd_block, ms__spreader **out) {
  *out = NULL;
  ms__spreader *s = calloc(1, sizeof *s);
  if (!s) return MS_ERR_NOMEM;
  s->n = n;
  for (int d = 0; d < 3; d++) {
    s->ng[d] = g->ng[d];
    s->box[d] = g->box[d];
    s->dx[d] = g->dx[d];
  }
  s->dvol = g->dvol;
  s->nzc = g->nzc;
  s->m = g->m;
  s->md = g->md;
  /* the support of each particle along each axis: as many points as the
   * half-width hw sigma_Delta covers on both sides, at least 2 */
  size_t nw = 0;
  for (size_t i = 0; i < n; i++) {
    double w = radii ? ms__sigma_delta(radii[i]) : sdv[i];
    for (int d = 0; d < 3; d++) {
      int P = (int)ceil(2 * g->hw * w / g->dx[d] - 1e-9);
      nw += (size_t)(P < 2 ? 2 : P);
    }
  }
  /* Blocks of about one support width (of sd_block): the particles of a
   * block touch a few hundred kB of grid, which stays in cache while they
   * are done. */
  s->nblock = 1;
  for (int d = 0; d < 3; d++) {
    int P = (int)ceil(2 * g->hw * sd_block / g->dx[d] - 1e-9);
    int b = P < 4 ? 4 : P;
    if (b > g->ng[d]) b = g->ng[d];
    s->bsz[d] = b;
    s->nb[d] = (g->ng[d] + b - 1) / b;
    s->nblock *= (size_t)s->nb[d];
  }
  const ms__wksp_item items[] = {
      MS__WK(s->sd, n),     MS__WK(s->sx, n),     MS__WK(s->np, 3 * n), MS__WK(s->off, 3 * n),
      MS__WK(s->wd, nw),    MS__WK(s->wx, nw),    MS__WK(s->wp, nw),    MS__WK(s->wi, nw),
      MS__WK(s->wrap, 3 * n), MS__WK(s->order, n), MS__WK(s->key, n),
      MS__WK(s->count, s->nblock + 1)};
  if (ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(s);
    return MS_ERR_NOMEM;
  }
  nw = 0;
  for (size_t i = 0; i < n; i++) {
    s->sd[i] = radii ? ms__sigma_delta(radii[i]) : sdv[i];
    s->sx[i] = radii ? ms__sigma_xi(radii[i]) : sxv[i];
    for (int d = 0; d < 3; d++) {
      int P = (int)ceil(2 * g->hw * s->sd[i] / g->dx[d] - 1e-9);
      if (P < 2) P = 2;
      s->np[3 * i + d] = P;
      s->off[3 * i + d] = nw;
      nw += (size_t)P;
    }
  }
  *out = s;
  return MS_OK;
}

ms_status ms__spreader_create_ex(size_t n, const double *radii, const ms__spectral_geom *g,
                                 double a_block, ms__spreader **out) {
  return make(n, radii, NULL, NULL, g, ms__sigma_delta(a_block), out);
}

ms_status ms__spreader_create_widths(size_t n, const double *sd, const double *sx,
                                     const ms__spectral_geom *g, double sd_block,
                                     ms__spreader **out) {
  return make(n, NULL, sd, sx, g, sd_block, out);
}

int ms__spreader_support(const ms__spreader *s, size_t i, int d) { return s->np[3 * i + d]; }

size_t ms__spreader_bytes(const ms__spreader *s) { return s ? s->wk.bytes : 0; }

void ms__spreader_destroy(ms__spreader *s) {
  if (!s) return;
  ms__wksp_release(&s->wk);
  free(s);
}

void ms__spreader_points(ms__spreader *s, const double *pos) {
  MS__OMP(parallel for schedule(static) if(s->n >= MS__SPEC_OMP_MIN))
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

/* The part of spread() that lands on the x planes [x0, x1), into a grid
 * whose first plane is xorg (<= x0), components md apart. */
static void spread_slab(const ms__spreader *s, const double *F, const double *T, const double *S,
                        double *g0, size_t md, int xorg, int x0, int x1) {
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
      size_t ra = (size_t)(s->wi[ox + a] - xorg) * n1;
      for (int b = 0; b < Py; b++) {
        double dxy = dxa * s->wd[oy + b];
        double xy = xxa * s->wx[oy + b], pxy = pxa * s->wx[oy + b], xpy = xxa * s->wp[oy + b];
        double *r0 = g0 + (ra + (size_t)s->wi[oy + b]) * nzp;
        double *r1 = r0 + md, *r2 = r1 + md;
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

void ms__spreader_spread(const ms__spreader *s, const double *F, const double *T,
                         const double *S, double *grid) {
  ms__spreader_spread_planes(s, F, T, S, grid, s->md, 0, s->ng[0]);
}

void ms__spreader_spread_planes(const ms__spreader *s, const double *F, const double *T,
                                const double *S, double *grid, size_t md, int xorg, int nx) {
  const size_t plane = (size_t)s->ng[1] * 2 * s->nzc;
  /* Threads own slabs of x planes: each walks all particles in the serial
   * order and adds only the part of each stencil that falls in its slab, so
   * every grid value receives the serial sequence of additions (the same
   * bits for any thread count) and no two threads write the same point. */
  MS__OMP(parallel if(s->n >= MS__SPEC_OMP_MIN || s->m >= MS__GRID_OMP_MIN))
  {
    int nt = 1, t = 0;
#ifdef MS_HAVE_OPENMP
    nt = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
    int x0 = xorg + (int)((long)nx * t / nt), x1 = xorg + (int)((long)nx * (t + 1) / nt);
    for (int c = 0; c < 3; c++)
      memset(grid + (size_t)c * md + (size_t)(x0 - xorg) * plane, 0,
             (size_t)(x1 - x0) * plane * sizeof(double));
    spread_slab(s, F, T, S, grid, md, xorg, x0, x1);
  }
}

/* V_c = sum_g u_c Delta dV (17) and D_cj = sum_g u_c d_j Xi dV, the
 * transpose of ms__spreader_spread(). */
void ms__spreader_interp(const ms__spreader *s, const double *g0, double *V, double *D) {
  ms__spreader_interp_planes(s, g0, s->md, 0, V, D);
}

void ms__spreader_interp_planes(const ms__spreader *s, const double *g0, size_t m, int xorg,
                                double *V, double *D) {
  size_t n1 = (size_t)s->ng[1], nzp = 2 * s->nzc;
  const int ng0 = s->ng[0];
  /* each particle reads the grid and writes its own outputs: any split over
   * threads gives the serial bits */
  MS__OMP(parallel for schedule(static) if(s->n >= MS__SPEC_OMP_MIN))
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
      size_t ra = (size_t)((s->wi[ox + a] - xorg + ng0) % ng0) * n1;
      for (int b = 0; b < Py; b++) {
        const double *r0 = g0 + (ra + (size_t)s->wi[oy + b]) * nzp;
        double sd0 = 0, sd1 = 0, sd2 = 0, sx0 = 0, sx1 = 0, sx2 = 0, sp0 = 0, sp1 = 0, sp2 = 0;
        for (int k = 0; k < Pz; k++) {
          /* indexed from the row's start: a wrapped stencil's iz[k] may lie
           * below iz[0], and a pointer may not step before its array */
          size_t z = wz ? (size_t)iz[k] : (size_t)iz[0] + (size_t)k;
          double u0 = r0[z], u1 = r0[z + m], u2 = r0[z + 2 * m];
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
}

void ms__spreader_interp_scalar(const ms__spreader *s, const double *scr, double *out,
                                size_t stride) {
  size_t n1 = (size_t)s->ng[1], nzp = 2 * s->nzc;
  MS__OMP(parallel for schedule(static) if(s->n >= MS__SPEC_OMP_MIN))
  for (size_t ii = 0; ii < s->n; ii++) {
    size_t i = s->order[ii];
    int Px = s->np[3 * i], Py = s->np[3 * i + 1], Pz = s->np[3 * i + 2];
    size_t ox = s->off[3 * i], oy = s->off[3 * i + 1], oz = s->off[3 * i + 2];
    double acc = 0;
    for (int a = 0; a < Px; a++) {
      size_t ra = (size_t)s->wi[ox + a] * n1;
      for (int b = 0; b < Py; b++) {
        const double *r0 = scr + (ra + (size_t)s->wi[oy + b]) * nzp;
        double sz = 0;
        for (int k = 0; k < Pz; k++) sz += r0[s->wi[oz + k]] * s->wx[oz + k];
        acc += s->wx[ox + a] * s->wx[oy + b] * sz;
      }
    }
    out[stride * i] = acc * s->dvol;
  }
}

void ms__spreader_xstencil(const ms__spreader *s, size_t i, int *first, int *np) {
  *first = s->wi[s->off[3 * i]];
  *np = s->np[3 * i];
}
