/* The short-ranged (real-space) part of the periodic FCM mobility in the
 * Ewald split (docs/fcm_periodic.md, "The Ewald split"). In Fourier space
 * a pair coupling of FCM envelopes of total variance s^2 is
 * G(k) exp(-k^2 s^2 / 2), G the Stokes operator; Hasimoto's screen
 * H(k) = exp(-c k^2) (1 + c k^2), c = 1/(4 xi^2), splits it into
 *   grid part   G (1 + c k^2) exp(-k^2 se^2 / 2),  se^2 = s^2 + 2 c,
 *   real part   G [exp(-k^2 s^2 / 2) - (1 + c k^2) exp(-k^2 se^2 / 2)].
 * The real part is (grad grad - I lap) chi with the master function
 *   chi = psi_s - psi_se + c lap psi_se
 * (psi_s of fcm_kernels.h), so every coupling of fcm_kernels follows from
 * chi_n = ((1/r) d/dr)^n chi alone. Since 1 - H = O(k^4), chi's couplings
 * carry no 1/r or 1/r^3 tail: they decay like exp(-r^2 / (2 se^2)).
 * Internal; never installed. */
#ifndef MS_EWALD_KERNEL_H
#define MS_EWALD_KERNEL_H

#include "internal.h"

/* chi_n(r) for n = 1..5 (chi[n-1]), eta = 1: with f_n the radial functions
 * of psi (ms__fcm_radial_n),
 *   chi_n = f_n(s) - f_n(se) + c [(2n + 3) f_{n+1}(se) + r^2 f_{n+2}(se)].
 * r >= 0, s > 0, c >= 0. */
void ms__ewald_chi(double r, double s, double c, double chi[5]);

/* The largest entry of the real-part coupling at distance r (over the
 * directions, the blocks of the level: 1 FORCES, 2 TORQUES, 3 FULL),
 * relative to the self term of its block at radius a: 1/(6 pi a) (V from
 * F), 1/(8 pi a^2) (V from dipoles, gradients from F), 1/(8 pi a^3)
 * (rotation rates from dipoles, strains from torques) and 3/(20 pi a^3)
 * (strains from stresslets); eta = 1. s2[0..3]: the variances dd, dx, xd,
 * xx. A coupling dropped at r_c changes its entry by this much. */
double ms__ewald_real_max(double r, const double s2[4], double c, double a, int level);

/* The smallest r_c for which the couplings dropped from one entry stay
 * below tol: the largest entry at r_c (ms__ewald_real_max) for the nearest
 * image beyond it, plus the further images of a box of volume vol (scanned
 * up from 2 se in steps of se / 4, then bisected). */
double ms__ewald_cutoff(const double s2[4], double c, double a, int level, double vol, double tol);

/* The functions a pair needs, tabulated in r on [0, rmax]: for each of
 * nvar variances s_k^2, chi_n for n = lo[k]..hi[k] (1 <= lo <= hi <= 4), in
 * that order, all on one set of cubic Hermite pieces (d chi_n / dr =
 * r chi_{n+1}; in r, not r^2, so that the narrow psi_s near 0 and the wide
 * tail take pieces alike). The couplings made of variance k have entries
 * chi_n r^(2n - pw[k]) (fcm_kernels.c: pw 2 for V from F, 3 for V from
 * dipoles and gradients from F, 4 for gradients from dipoles); as many
 * pieces are taken as make the largest midpoint error of those, relative to
 * the same entry of the FCM self coupling (psi_s's f_1(0), f_2(0) and
 * their geometric mean for pw 2, 4, 3), at most eps. One lookup gives
 * them all. */
enum { MS__EWALD_TAB_MAXF = 16 };
typedef struct ms__ewald_table {
  double c, rmax, inv_dr;
  int nvar, nf, pieces;
  double s[4];
  int lo[4], hi[4], pw[4];
  double *coef; /* pieces x 4 x nf: per piece, the cubics' coefficients of t^0..t^3 */
} ms__ewald_table;

/* MS_ERR_NOMEM, or MS_ERR_INVALID when 2^18 pieces do not reach eps. */
ms_status ms__ewald_table_build(ms__ewald_table *t, int nvar, const double *s, const int *lo,
                                const int *hi, const int *pw, double c, double rmax, double eps);
void ms__ewald_table_free(ms__ewald_table *t);

/* The nf functions at r <= rmax. */
static inline void ms__ewald_table_eval(const ms__ewald_table *t, double r, double *f) {
  double y = r * t->inv_dr;
  int k = (int)y;
  if (k >= t->pieces) k = t->pieces - 1;
  double x = y - (double)k;
  const int nf = t->nf;
  const double *c = t->coef + 4 * (size_t)nf * (size_t)k;
  for (int m = 0; m < nf; m++) f[m] = c[m] + x * (c[nf + m] + x * (c[2 * nf + m] + x * c[3 * nf + m]));
}

#endif
