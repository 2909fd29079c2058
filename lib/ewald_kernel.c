/* The real-space master function of the Ewald split and its tables
 * (ewald_kernel.h, docs/fcm_periodic.md). */
#include "ewald_kernel.h"

#include "fcm_kernels.h"

#include <stdlib.h>
#include <string.h>

void ms__ewald_chi(double r, double s, double c, double chi[5]) {
  double fs[5], fe[7];
  const double se = sqrt(s * s + 2 * c);
  ms__fcm_radial_n(r, s, 0, 5, fs);
  ms__fcm_radial_n(r, se, 0, 7, fe);
  const double r2 = r * r;
  for (int n = 1; n <= 5; n++)
    chi[n - 1] = fs[n - 1] - fe[n - 1] + c * ((2 * n + 3) * fe[n] + r2 * fe[n + 1]);
}

/* The block normalisation: receiver group rg, source group cg. */
static double block_scale(int rg, int cg, double a) {
  if (rg == 0 && cg == 0) return 1 / (6 * M_PI * a);
  if (rg == 0 || cg == 0) return 1 / (8 * M_PI * a * a);
  if (rg == 2 && cg == 2) return 3 / (20 * M_PI * a * a * a);
  return 1 / (8 * M_PI * a * a * a);
}

/* The entries are polynomials of degree <= 4 in the direction: their
 * largest value over the sphere is found to a few per cent on the 13
 * lattice directions (axes, face and body diagonals; the opposite ones give
 * the same magnitudes) and 16 spread by the golden angle: as large as the
 * largest over 2000 directions at every r/se in [2, 8] measured (radius
 * ratios 1 to 2.6, screens 1 to 16 sigma_Xi^2, every level). */
double ms__ewald_real_max(double r, const double s2[4], double c, double a, int level) {
  double f[4][5];
  for (int t = 0; t < 4; t++) ms__ewald_chi(r, sqrt(s2[t]), c, f[t]);
  const double fdd[4] = {f[0][0], f[0][1], f[0][2], f[0][3]};
  const double fdx[4] = {f[1][0], f[1][1], f[1][2], f[1][3]};
  const double fxd[4] = {f[2][0], f[2][1], f[2][2], f[2][3]};
  const double fxx[4] = {f[3][0], f[3][1], f[3][2], f[3][3]};
  const int ng = level == 1 ? 2 : level == 2 ? 2 : 3; /* receiver groups */
  const int nsrc = level == 1 ? 1 : level == 2 ? 2 : 3;
  unsigned mask = 0;
  for (int rg = 0; rg < ng; rg++)
    for (int cg = 0; cg < nsrc; cg++) mask |= MS__FCM_BLK(rg, cg);
  static const int lat[13][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},  {1, -1, 0},
                                 {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}, {1, 1, 1},
                                 {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
  double worst = 0;
  for (int k = 0; k < 13 + 16; k++) {
    double d[3];
    if (k < 13) {
      for (int q = 0; q < 3; q++) d[q] = lat[k][q];
    } else {
      double z = 1 - (2 * (k - 13) + 1) / 16.0, ph = 2.399963229728653 * (k - 13);
      d[0] = sqrt(1 - z * z) * cos(ph);
      d[1] = sqrt(1 - z * z) * sin(ph);
      d[2] = z;
    }
    double nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), x[3];
    for (int q = 0; q < 3; q++) x[q] = r * d[q] / nd;
    double B[MS__FCM_NC * MS__FCM_NC];
    ms__fcm_pair_block_f(x, fdd, fdx, fxd, fxx, mask, 1.0, B);
    for (int p = 0; p < MS__FCM_NC; p++)
      for (int q = 0; q < MS__FCM_NC; q++) {
        int rg = p < 3 ? 0 : p < 6 ? 1 : 2, cg = q < 3 ? 0 : q < 6 ? 1 : 2;
        if (!(mask & MS__FCM_BLK(rg, cg))) continue;
        worst = fmax(worst, fabs(B[MS__FCM_NC * p + q]) / block_scale(rg, cg, a));
      }
  }
  return worst;
}

/* The dropped couplings of one entry: the nearest image beyond r_c, at
 * worst at r_c itself, and the images in the shells further out, about
 * 4 pi r^2 dr / V of them, whose sum over the tail (decay length l, from
 * the entries at r and r + se/8) is 4 pi r^2 l / V times the value at
 * r_c; all doubled: a box little wider than r_c puts several images at
 * once just beyond it (the lattice is lumpy). test_cutoff checks a pair
 * just beyond r_c within the budget and near it. */
static double dropped(double r, const double s2[4], double c, double a, int level, double se,
                      double vol) {
  double k0 = ms__ewald_real_max(r, s2, c, a, level);
  double k1 = ms__ewald_real_max(r + se / 8, s2, c, a, level);
  double l = k1 > 0 && k1 < k0 ? se / 8 / log(k0 / k1) : se;
  return 2 * k0 * (1 + 8 * M_PI * r * r * l / vol);
}

double ms__ewald_cutoff(const double s2[4], double c, double a, int level, double vol, double tol) {
  const double se = sqrt(fmax(fmax(s2[0], s2[1]), fmax(s2[2], s2[3])) + 2 * c), step = se / 4;
  /* up from 2 se in steps of se / 4 to the first r where this and the next
   * two steps are below tol (the tail falls like a Gaussian beyond ~2 se;
   * the steps guard against a dip), each step evaluated once, then
   * bisection in the step below it to se / 4096 */
  double r = 2 * se, d[3];
  for (int k = 0; k < 3; k++) d[k] = dropped(r + k * step, s2, c, a, level, se, vol);
  while (r < 16 * se && (d[0] > tol || d[1] > tol || d[2] > tol)) {
    r += step;
    d[0] = d[1];
    d[1] = d[2];
    d[2] = dropped(r + 2 * step, s2, c, a, level, se, vol);
  }
  double lo = r - step, hi = r;
  if (dropped(lo, s2, c, a, level, se, vol) <= tol) return lo;
  for (int it = 0; it < 10; it++) {
    double mid = 0.5 * (lo + hi);
    if (dropped(mid, s2, c, a, level, se, vol) > tol)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

/* The Hermite cubic of piece [u0, u0 + du] for the values and du-scaled
 * derivatives at both ends: coefficients c[0], c[st], c[2 st], c[3 st]. */
static void hermite(double f0, double d0, double f1, double d1, double *c, int st) {
  c[0] = f0;
  c[st] = d0;
  c[2 * st] = 3 * (f1 - f0) - 2 * d0 - d1;
  c[3 * st] = 2 * (f0 - f1) + d0 + d1;
}

void ms__ewald_table_free(ms__ewald_table *t) {
  if (!t) return;
  free(t->coef);
  t->coef = NULL;
}

/* chi of every variance at r: nvar x 5 values. */
static void chi_all(const ms__ewald_table *t, double r, double *out) {
  for (int k = 0; k < t->nvar; k++) ms__ewald_chi(r, t->s[k], t->c, out + 5 * k);
}

ms_status ms__ewald_table_build(ms__ewald_table *t, int nvar, const double *s, const int *lo,
                                const int *hi, const int *pw, double c, double rmax, double eps) {
  memset(t, 0, sizeof *t);
  t->c = c;
  t->rmax = rmax;
  t->nvar = nvar;
  double scale[4];
  for (int k = 0; k < nvar; k++) {
    t->s[k] = s[k];
    t->lo[k] = lo[k];
    t->hi[k] = hi[k];
    t->pw[k] = pw[k];
    t->nf += hi[k] - lo[k] + 1;
    double f0[4];
    ms__fcm_radial(0, s[k], 0, f0);
    scale[k] = pw[k] == 2 ? fabs(f0[0]) : pw[k] == 4 ? fabs(f0[1]) : sqrt(fabs(f0[0] * f0[1]));
  }
  for (int pieces = 32; pieces <= (1 << 18); pieces *= 2) {
    double *node = malloc(5 * (size_t)nvar * (size_t)(pieces + 1) * sizeof(double));
    double *coef = malloc(4 * (size_t)t->nf * (size_t)pieces * sizeof(double));
    if (!node || !coef) {
      free(node);
      free(coef);
      ms__ewald_table_free(t);
      return MS_ERR_NOMEM;
    }
    const double dr = rmax / pieces;
    for (int j = 0; j <= pieces; j++) chi_all(t, dr * j, node + 5 * nvar * (size_t)j);
    for (int j = 0; j < pieces; j++) {
      const double *a = node + 5 * nvar * (size_t)j, *b = a + 5 * nvar;
      const double ra = dr * j, rb = dr * (j + 1);
      double *cj = coef + 4 * (size_t)t->nf * (size_t)j;
      for (int k = 0; k < nvar; k++)
        for (int n = lo[k]; n <= hi[k]; n++, cj++)
          hermite(a[5 * k + n - 1], dr * ra * a[5 * k + n], b[5 * k + n - 1], dr * rb * b[5 * k + n],
                  cj, t->nf);
    }
    free(node);
    free(t->coef);
    t->coef = coef;
    t->pieces = pieces;
    t->inv_dr = 1 / dr;
    double worst = 0;
    for (int j = 0; j < pieces && worst <= eps; j++) {
      double r = dr * (j + 0.5), f[MS__EWALD_TAB_MAXF], ex[20];
      ms__ewald_table_eval(t, r, f);
      chi_all(t, r, ex);
      int m = 0;
      for (int k = 0; k < nvar; k++)
        for (int n = lo[k]; n <= hi[k]; n++, m++)
          worst = fmax(worst, fabs(f[m] - ex[5 * k + n - 1]) * pow(r, 2 * n - pw[k]) / scale[k]);
    }
    if (worst <= eps) return MS_OK;
  }
  ms__ewald_table_free(t);
  return MS_ERR_INVALID;
}
