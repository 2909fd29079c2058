/* The real-space sum of the Ewald split (ewald_real.h). */
#include "ewald_real.h"

#include "ewald_kernel.h"
#include "fcm_kernels.h"
#include "workspace.h"

#include <stdlib.h>
#include <string.h>

/* Particle loops run on threads from this many particles (a receiver has
 * tens of neighbours: microseconds of work). */
#define REAL_OMP_MIN 64
/* Candidates gathered per batch (the stack of a thread holds this many). */
#define CAND_BUF 64

/* The four envelope pairs of a coupling: receiver and source widths, and
 * the orders of chi each needs (fcm_kernels.c's contractions): V <- F f1, f2;
 * V <- dipole and gradient <- F f2, f3; gradient <- dipole f2, f3, f4. The
 * nine values of a pair, in this order, come from one table lookup. */
enum { T_DD = 0, T_DX = 1, T_XD = 2, T_XX = 3, NF = 9 };
static const int fn_lo[4] = {1, 2, 2, 2}, fn_hi[4] = {2, 3, 3, 4}, fn_pw[4] = {2, 3, 3, 4};

struct ms__ewald_real {
  size_t n;
  int level;
  double box[3], c, rc, rc2, eta;
  int nclass;
  int *cls;          /* n: class (distinct radius) of each particle */
  double *csd, *csx; /* nclass: sigma_Delta, sigma_Xi of each class */
  ms__ewald_table *tab; /* nclass^2 (receiver class, source class), or NULL: direct */
  /* cell list: nc cells per axis and the neighbours nimg cells away on
   * either side (within rc), or one cell and the images -nimg..nimg along
   * an axis too short for a cell list */
  int nc[3], nimg[3];
  size_t ncell;
  size_t *cstart; /* ncell + 1 */
  size_t *order;  /* sorted slot -> particle */
  size_t *key;    /* n: cell of each particle */
  double *ys;     /* 3n: wrapped centres, sorted */
  int *cs;        /* n: classes, sorted */
  double *src;    /* 11n: (F, tau, S5) sorted */
  ms__wksp wk;
  size_t pairs;
};

static int class_of(const double *crad, int nclass, double a) {
  for (int k = 0; k < nclass; k++)
    if (crad[k] == a) return k;
  return -1;
}

void ms__ewald_real_destroy(ms__ewald_real *r) {
  if (!r) return;
  if (r->tab)
    for (int k = 0; k < r->nclass * r->nclass; k++) ms__ewald_table_free(&r->tab[k]);
  ms__wksp_release(&r->wk);
  free(r);
}

/* The variance of pair type t between classes a (receiver) and b (source). */
static double pair_var(const ms__ewald_real *r, int a, int b, int t) {
  double ra = (t == T_DD || t == T_DX) ? r->csd[a] : r->csx[a];
  double sb = (t == T_DD || t == T_XD) ? r->csd[b] : r->csx[b];
  return ra * ra + sb * sb;
}

ms_status ms__ewald_real_create(size_t n, const double *radii, const double box[3], double c,
                                double rc, int level, double eta, double eps,
                                ms__ewald_real **out) {
  *out = NULL;
  ms__ewald_real *r = calloc(1, sizeof *r);
  if (!r) return MS_ERR_NOMEM;
  r->n = n;
  r->level = level;
  r->c = c;
  r->rc = rc;
  r->rc2 = rc * rc;
  r->eta = eta;
  /* the distinct radii (a scratch list, freed here) */
  double *crad = malloc(n * sizeof(double));
  if (!crad) {
    free(r);
    return MS_ERR_NOMEM;
  }
  for (size_t i = 0; i < n && r->nclass <= 64; i++)
    if (class_of(crad, r->nclass, radii[i]) < 0) crad[r->nclass++] = radii[i];
  if (r->nclass > 64) { /* polydisperse: a class per particle, no search (and no tables) */
    memcpy(crad, radii, n * sizeof(double));
    r->nclass = (int)n;
  }
  const int nc = r->nclass;
  /* Cells of about rc / 2: the neighbours within rc are found in 5^3
   * cells of volume (rc/2)^3 (16 rc^3, 27 % of them within rc) instead of
   * 3^3 of rc^3 (27 rc^3, 16 %). At most about 2 cells per particle: wider
   * cells in a dilute box, so memory follows n, not the volume. An axis
   * too short for a cell list has one cell and its periodic images. */
  double m[3], prod = 1, cap = 2.0 * (double)n + 125;
  for (int d = 0; d < 3; d++) {
    r->box[d] = box[d];
    m[d] = fmax(1, fmin(floor(2 * box[d] / rc), 1024));
    prod *= m[d];
  }
  double shrink = prod > cap ? cbrt(cap / prod) : 1;
  r->ncell = 1;
  for (int d = 0; d < 3; d++) {
    double md = fmax(1, floor(m[d] * shrink));
    int reach = (int)ceil(rc / (box[d] / md) - 1e-12);
    if (md >= 2 * reach + 1) {
      r->nc[d] = (int)md;
      r->nimg[d] = reach;
    } else {
      r->nc[d] = 1;
      r->nimg[d] = (int)ceil(rc / box[d]);
    }
    r->ncell *= (size_t)r->nc[d];
  }
  const size_t ntab = nc <= MS__EWALD_TABLE_CLASSES ? (size_t)nc * (size_t)nc : 0;
  const ms__wksp_item items[] = {
      MS__WK(r->cls, n),   MS__WK(r->csd, (size_t)nc), MS__WK(r->csx, (size_t)nc),
      MS__WK(r->tab, ntab), MS__WK(r->cstart, r->ncell + 1), MS__WK(r->order, n),
      MS__WK(r->key, n),   MS__WK(r->ys, 3 * n),      MS__WK(r->cs, n),
      MS__WK(r->src, 11 * n)};
  if (ms__wksp_reserve(&r->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(crad);
    free(r);
    return MS_ERR_NOMEM;
  }
  if (!ntab) r->tab = NULL; /* more radii than tables: direct evaluation */
  for (size_t i = 0; i < n; i++) r->cls[i] = (size_t)nc == n ? (int)i : class_of(crad, nc, radii[i]);
  for (int k = 0; k < nc; k++) {
    ms__fcm_width w = ms__fcm_widths(crad[k]);
    r->csd[k] = w.d;
    r->csx[k] = w.x;
  }
  free(crad);
  if (r->tab)
    for (int a = 0; a < nc; a++)
      for (int b = a; b < nc; b++) { /* (b, a) reads (a, b): see radial() */
        double sv[4];
        for (int t = 0; t < 4; t++) sv[t] = sqrt(pair_var(r, a, b, t));
        ms_status st = ms__ewald_table_build(&r->tab[a * nc + b], 4, sv, fn_lo, fn_hi, fn_pw, c,
                                             r->rc, eps);
        if (st != MS_OK) {
          ms__ewald_real_destroy(r);
          return st;
        }
      }
  *out = r;
  return MS_OK;
}

size_t ms__ewald_real_pairs(const ms__ewald_real *r) { return r ? r->pairs : 0; }

size_t ms__ewald_real_bytes(const ms__ewald_real *r) {
  size_t b = r ? r->wk.bytes : 0;
  if (r && r->tab)
    for (int k = 0; k < r->nclass * r->nclass; k++) /* those unbuilt are zero */
      b += 4 * (size_t)r->tab[k].nf * (size_t)r->tab[k].pieces * sizeof(double);
  return b;
}

void ms__ewald_real_points(ms__ewald_real *r, const double *pos) {
  const size_t n = r->n;
  for (size_t i = 0; i < n; i++) {
    size_t key = 0;
    for (int d = 0; d < 3; d++) {
      double L = r->box[d], x = fmod(pos[3 * i + d], L);
      if (x < 0) x += L;
      if (x >= L) x -= L; /* x + L rounded up to L */
      long c = (long)(x / L * r->nc[d]);
      if (c >= r->nc[d]) c = r->nc[d] - 1;
      key = key * (size_t)r->nc[d] + (size_t)c;
      r->ys[3 * i + d] = x; /* unsorted for now */
    }
    r->key[i] = key;
  }
  /* counting sort by cell (stable) */
  memset(r->cstart, 0, (r->ncell + 1) * sizeof(size_t));
  for (size_t i = 0; i < n; i++) r->cstart[r->key[i] + 1]++;
  for (size_t k = 0; k < r->ncell; k++) r->cstart[k + 1] += r->cstart[k];
  for (size_t i = 0; i < n; i++) r->order[r->cstart[r->key[i]]++] = i;
  for (size_t k = r->ncell; k > 0; k--) r->cstart[k] = r->cstart[k - 1];
  r->cstart[0] = 0;
  /* sorted copies: positions in place through a scratch of src */
  double *tmp = r->src;
  memcpy(tmp, r->ys, 3 * n * sizeof(double));
  for (size_t q = 0; q < n; q++) {
    size_t i = r->order[q];
    for (int d = 0; d < 3; d++) r->ys[3 * q + d] = tmp[3 * i + d];
    r->cs[q] = r->cls[i];
  }
}

/* The nine radial values of a pair of classes a (receiver), b at u = r^2
 * (the tables are in r):
 * ms__ewald_table_eval with the count known here (the loop vectorises). */
static inline void radial(const ms__ewald_real *r, int a, int b, double u, int direct, double f[NF]) {
  if (!direct && r->tab) {
    /* one table per unordered pair of classes: (b, a) is (a, b) with the
     * Delta-Xi and Xi-Delta variances exchanged, so that block(j <- i) is
     * block(i <- j)^T bit for bit and the real part is exactly symmetric */
    const int swap = a > b;
    const ms__ewald_table *t = swap ? &r->tab[b * r->nclass + a] : &r->tab[a * r->nclass + b];
    double y = sqrt(u) * t->inv_dr;
    int k = (int)y;
    if (k >= t->pieces) k = t->pieces - 1;
    double x = y - (double)k;
    const double *c = t->coef + 4 * NF * (size_t)k;
    for (int m = 0; m < NF; m++) f[m] = c[m] + x * (c[NF + m] + x * (c[2 * NF + m] + x * c[3 * NF + m]));
    if (swap)
      for (int m = 2; m < 4; m++) {
        double w = f[m];
        f[m] = f[m + 2];
        f[m + 2] = w;
      }
    return;
  }
  double chi[5];
  for (int t = 0, m = 0; t < 4; t++) {
    ms__ewald_chi(sqrt(u), sqrt(pair_var(r, a, b, t)), r->c, chi);
    for (int k = fn_lo[t]; k <= fn_hi[t]; k++) f[m++] = chi[k - 1];
  }
}

/* One source (F, tau, S5 in s[0..10]) seen by one receiver at x (= receiver
 * minus source), u = |x|^2, added to o[0..10] = (V, Omega, -E5). */
static inline void couple(const ms__ewald_real *r, int a, int b, const double x[3], double u,
                          const double *s, int direct, double *o) {
  double f[NF];
  radial(r, a, b, u, direct, f);
  if (r->level == 3) {
    const double fdd[4] = {f[0], f[1], 0, 0}, fdx[4] = {0, f[2], f[3], 0},
                 fxd[4] = {0, f[4], f[5], 0}, fxx[4] = {0, f[6], f[7], f[8]};
    double B[MS__FCM_NC * MS__FCM_NC];
    ms__fcm_pair_block_f(x, fdd, fdx, fxd, fxx, MS__FCM_ALL, 1.0, B);
    for (int p = 0; p < MS__FCM_NC; p++) {
      double acc = 0;
      for (int q = 0; q < MS__FCM_NC; q++) acc += B[MS__FCM_NC * p + q] * s[q];
      o[p] += acc;
    }
    return;
  }
  /* The contractions of fcm_kernels.c for monopoles and rotlets in closed
   * form (G = eps.tau / 2 antisymmetric): with t = 5 f2 + f3 r^2,
   *   V <- F      f2 x (x.F) - (2 f1 + f2 r^2) F
   *   Omega <- F  -(t/2) x cross F      V <- tau  -(t/2) x cross tau
   *   Omega <- tau (t/2 + t1 r^2/4) tau - (t1/4) x (x.tau), t1 = 7 f3 + f4 r^2. */
  const double *F = s;
  double xf = x[0] * F[0] + x[1] * F[1] + x[2] * F[2], dg = 2 * f[0] + f[1] * u;
  for (int k = 0; k < 3; k++) o[k] += f[1] * xf * x[k] - dg * F[k];
  double t = 0.5 * (5 * f[4] + f[5] * u);
  o[3] -= t * (x[1] * F[2] - x[2] * F[1]);
  o[4] -= t * (x[2] * F[0] - x[0] * F[2]);
  o[5] -= t * (x[0] * F[1] - x[1] * F[0]);
  if (r->level == 1) return;
  const double *T = s + 3;
  t = 0.5 * (5 * f[2] + f[3] * u);
  o[0] -= t * (x[1] * T[2] - x[2] * T[1]);
  o[1] -= t * (x[2] * T[0] - x[0] * T[2]);
  o[2] -= t * (x[0] * T[1] - x[1] * T[0]);
  double t0 = 5 * f[6] + f[7] * u, t1 = 7 * f[7] + f[8] * u;
  double xt = x[0] * T[0] + x[1] * T[1] + x[2] * T[2];
  double dt = 0.5 * t0 + 0.25 * t1 * u, ct = 0.25 * t1 * xt;
  for (int k = 0; k < 3; k++) o[3 + k] += dt * T[k] - ct * x[k];
}

void ms__ewald_real_apply(ms__ewald_real *r, const double *F, const double *T, const double *S5,
                          double *V, double *O, double *mE, int direct) {
  const size_t n = r->n;
  for (size_t q = 0; q < n; q++) {
    size_t i = r->order[q];
    double *s = r->src + 11 * q;
    for (int k = 0; k < 3; k++) {
      s[k] = F ? F[3 * i + k] : 0;
      s[3 + k] = T ? T[3 * i + k] : 0;
    }
    for (int k = 0; k < 5; k++) s[6 + k] = S5 ? S5[5 * i + k] : 0;
  }
  const int *nc = r->nc, *ni = r->nimg;
  const double ie = 1.0 / r->eta;
  size_t pairs = 0;
  MS__OMP(parallel for schedule(dynamic, 16) reduction(+ : pairs) if(n >= REAL_OMP_MIN))
  for (size_t cell = 0; cell < r->ncell; cell++) {
    int ci[3] = {(int)(cell / ((size_t)nc[1] * nc[2])), (int)(cell / (size_t)nc[2] % (size_t)nc[1]),
                 (int)(cell % (size_t)nc[2])};
    /* candidates within rc, gathered without a branch per candidate, then
     * coupled in the order found */
    struct cand {
      double x[3], u;
      size_t p;
    } buf[CAND_BUF];
    for (size_t q = r->cstart[cell]; q < r->cstart[cell + 1]; q++) {
      const double *y = r->ys + 3 * q;
      double o[11] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
      int a = r->cs[q];
      for (int ox = -ni[0]; ox <= ni[0]; ox++)
        for (int oy = -ni[1]; oy <= ni[1]; oy++)
          for (int oz = -ni[2]; oz <= ni[2]; oz++) {
            int off[3] = {ox, oy, oz};
            size_t nb = 0;
            double yl[3];
            for (int d = 0; d < 3; d++) {
              int c = ci[d] + off[d], w = 0;
              if (nc[d] == 1) {
                c = 0;
                w = off[d];
              } else if (c < 0) {
                c += nc[d];
                w = -1;
              } else if (c >= nc[d]) {
                c -= nc[d];
                w = 1;
              }
              yl[d] = y[d] - w * r->box[d]; /* the receiver seen from this image */
              nb = nb * (size_t)nc[d] + (size_t)c;
            }
            size_t p = r->cstart[nb], pe = r->cstart[nb + 1];
            while (p < pe) {
              int cnt = 0;
              for (; p < pe && cnt < CAND_BUF; p++) {
                const double *z = r->ys + 3 * p;
                struct cand *k = &buf[cnt];
                k->x[0] = yl[0] - z[0];
                k->x[1] = yl[1] - z[1];
                k->x[2] = yl[2] - z[2];
                k->u = k->x[0] * k->x[0] + k->x[1] * k->x[1] + k->x[2] * k->x[2];
                k->p = p;
                cnt += k->u < r->rc2;
              }
              pairs += (size_t)cnt;
              for (int k = 0; k < cnt; k++)
                couple(r, a, r->cs[buf[k].p], buf[k].x, buf[k].u, r->src + 11 * buf[k].p, direct, o);
            }
          }
      size_t i = r->order[q];
      for (int k = 0; k < 3; k++) {
        V[3 * i + k] = ie * o[k];
        O[3 * i + k] = ie * o[3 + k];
      }
      if (mE)
        for (int k = 0; k < 5; k++) mE[5 * i + k] = r->level == 3 ? ie * o[6 + k] : 0;
    }
  }
  r->pairs = pairs;
}
