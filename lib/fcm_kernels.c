/* FCM pair couplings from one master function (eqs. 12-18, docs/model.md#closed-forms).
 *
 * Every coupling between two Gaussian envelopes is a derivative of
 *   psi_s(r) = -(s/8pi) P(r/s),  P(x) = (x + 1/x) erf(x/sqrt2) + q exp(-x^2/2),
 * q = sqrt(2/pi), the Gaussian-smoothed -r/(8 pi) (s^2 = sum of the two
 * variances). With J = (grad grad - I lap) psi_s / eta (the doubly averaged
 * Oseen tensor):
 *   velocity from force     V_c    = J_cd F_d
 *   velocity from dipole G  V_c    = (d_b J_ca) G_ab      (G = S + eps.tau/2)
 *   gradient from force     W_ab   = (d_a J_bc) F_c       (W = <grad u>_Xi)
 *   gradient from dipole    W_ab   = (d_a d_e J_bd) G_de
 * and Omega = eps:W/2, E = sym W. The derivative tensors of the radial psi_s
 * follow from f_n = ((1/r) d/dr)^n psi_s alone, so the whole table reduces to
 * four radial functions and tensor contractions. */
#include "fcm_kernels.h"

#include "internal.h"

#include <string.h>

ms__fcm_width ms__fcm_widths(double a) {
  ms__fcm_width w;
  w.d = a / sqrt(M_PI);              /* eq. (14) */
  w.x = a / cbrt(6.0 * sqrt(M_PI));  /* eq. (15) */
  return w;
}

unsigned ms__fcm_mask_transpose(unsigned mask) {
  unsigned t = 0;
  for (unsigned rg = 0; rg < 3; rg++)
    for (unsigned cg = 0; cg < 3; cg++)
      if (mask & MS__FCM_BLK(rg, cg)) t |= MS__FCM_BLK(cg, rg);
  return t;
}

/* ---- radial functions ------------------------------------------------- */

/* P_n = ((1/x) d/dx)^n P = a_n(x) erf(x/sqrt2) + q exp(-x^2/2) b_n(x), with the
 * Laurent polynomials from a_{n+1} = a_n'/x, b_{n+1} = (a_n + b_n' - x b_n)/x,
 * a_0 = x + 1/x, b_0 = 1. Coefficients of x^-k, k = 0..15, orders 1..7
 * (the couplings use 1..4; the periodic backend's real-space kernel, a
 * Laplacian of them, up to 7). */
static const double coef_a[MS__FCM_NRAD][16] = {
    {0, 1, 0, -1},
    {0, 0, 0, -1, 0, 3},
    {0, 0, 0, 0, 0, 3, 0, -15},
    {0, 0, 0, 0, 0, 0, 0, -15, 0, 105},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 105, 0, -945},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -945, 0, 10395},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 10395, 0, -135135},
};
static const double coef_b[MS__FCM_NRAD][16] = {
    {0, 0, 1},
    {0, 0, 0, 0, -3},
    {0, 0, 0, 0, 2, 0, 15},
    {0, 0, 0, 0, -2, 0, -20, 0, -105},
    {0, 0, 0, 0, 2, 0, 28, 0, 210, 0, 945},
    {0, 0, 0, 0, -2, 0, -36, 0, -378, 0, -2520, 0, -10395},
    {0, 0, 0, 0, 2, 0, 44, 0, 594, 0, 5544, 0, 34650, 0, 135135},
};

/* Below these x = r/s the closed form of P_n cancels worse than the series
 * (measured against 50-digit references, docs/fcm.md): both are within
 * ~2e-15 relative at the switch (1e-14 for orders 6 and 7). */
static const double switch_x[MS__FCM_NRAD] = {1.0, 2.0, 2.25, 2.5, 2.5, 2.75, 3.0};

double ms__fcm_switch(int n) { return (n >= 1 && n <= MS__FCM_NRAD) ? switch_x[n - 1] : 0.0; }

/* Orders 1..nmax. The powers run to x^-(2 nmax + 1), the last nonzero. */
static void p_closed(double x, int nmax, double *P) {
  const double q = sqrt(2.0 / M_PI);
  double E, G;
  if (x > 10.0) { /* erfc(10/sqrt2) ~ 1e-23, G x^3 ~ 2e-19: exact to round-off */
    E = 1.0;
    G = 0.0;
  } else {
    E = erf(x / sqrt(2.0));
    G = exp(-0.5 * x * x);
  }
  const int kmax = nmax <= 4 ? 9 : 2 * nmax + 1;
  double inv = 1.0 / x, pw[16];
  pw[0] = 1.0;
  for (int k = 1; k <= kmax; k++) pw[k] = pw[k - 1] * inv;
  for (int n = 0; n < nmax; n++) {
    double a = 0.0, b = 0.0;
    for (int k = kmax; k >= 0; k--) {
      a += coef_a[n][k] * pw[k];
      b += coef_b[n][k] * pw[k];
    }
    P[n] = a * E + q * G * b;
  }
}

/* Taylor series in x^2 (P is entire): from P(x) = -2q sum_k (-1)^k x^2k /
 * (2^k k! (4k^2 - 1)),
 *   P_n(x) = -2q (-1)^n sum_j (-x^2/2)^j / (j! (4 (j+n)^2 - 1)).
 * Terms fall like (x^2/2)^j / j!; stop when the next is below 1e-17 of
 * every partial sum (at x <= 3 within 50 terms). */
static void p_series(double x, int nmax, double *P) {
  const double q = sqrt(2.0 / M_PI);
  double sum[MS__FCM_NRAD] = {0, 0, 0, 0, 0, 0, 0};
  double t = 1.0, y = -0.5 * x * x;
  for (int j = 0; j < 200; j++) {
    double smallest = INFINITY;
    for (int n = 0; n < nmax; n++) {
      double m = (double)(j + n + 1);
      sum[n] += t / (4.0 * m * m - 1.0);
      if (fabs(sum[n]) < smallest) smallest = fabs(sum[n]);
    }
    t *= y / (double)(j + 1);
    if (fabs(t) < 1e-17 * smallest) break;
  }
  for (int n = 0; n < nmax; n++) P[n] = -2.0 * q * ((n % 2 == 0) ? -1.0 : 1.0) * sum[n];
}

void ms__fcm_radial_n(double r, double s, int method, int nmax, double *f) {
  double x = r / s, P[MS__FCM_NRAD];
  if (method == 1) {
    p_closed(x, nmax, P);
  } else if (method == 2) {
    p_series(x, nmax, P);
  } else {
    double Pc[MS__FCM_NRAD], Ps[MS__FCM_NRAD];
    int need_series = x < switch_x[nmax - 1], need_closed = x >= switch_x[0];
    if (need_series) p_series(x, nmax, Ps);
    if (need_closed) p_closed(x, nmax, Pc);
    for (int n = 0; n < nmax; n++) P[n] = x < switch_x[n] ? Ps[n] : Pc[n];
  }
  /* f_n(r) = -(1/8pi) s^(1-2n) P_n(r/s) */
  double sc = -s / (8.0 * M_PI), is2 = 1.0 / (s * s);
  for (int n = 0; n < nmax; n++) {
    sc *= is2;
    f[n] = sc * P[n];
  }
}

void ms__fcm_radial(double r, double s, int method, double f[4]) {
  ms__fcm_radial_n(r, s, method, 4, f);
}

/* ---- derivative tensors ----------------------------------------------- */

/* For a radial f with f_n = ((1/r) d/dr)^n f:
 *   d_a f             = f1 x_a
 *   d_a d_b f         = f1 d_ab + f2 x_a x_b
 *   d_a d_b d_c f     = f2 (d_ab x_c + d_ac x_b + d_bc x_a) + f3 x_a x_b x_c
 *   d_a d_b d_c d_d f = f2 (3 dd terms) + f3 (6 d x x terms) + f4 x_a x_b x_c x_d
 * (the couplings below contract these in closed form). */

/* ---- dipole bases ------------------------------------------------------ */

static const double R2 = 0.70710678118654752440; /* 1/sqrt2 */
static const double R6 = 0.40824829046386301637; /* 1/sqrt6 */

/* The 8 unit dipoles: k = 0..2 the torque e_k as G = eps.e_k / 2
 * (G_de = eps_dek / 2, eq. 12's antisymmetric part), k = 3..7 the stresslet
 * basis. The same matrices read rows: Omega_a = (1/2) eps_acd W_cd is the
 * contraction with dipole a; E_k = B_k : W. */
static const double dip[8][9] = {
    {0, 0, 0, 0, 0, 0.5, 0, -0.5, 0},
    {0, 0, -0.5, 0, 0, 0, 0.5, 0, 0},
    {0, 0.5, 0, -0.5, 0, 0, 0, 0, 0},
    {0, R2, 0, R2, 0, 0, 0, 0, 0},
    {0, 0, R2, 0, 0, 0, R2, 0, 0},
    {0, 0, 0, 0, 0, R2, 0, R2, 0},
    {R2, 0, 0, 0, -R2, 0, 0, 0, 0},
    {R6, 0, 0, 0, R6, 0, 0, 0, -2 * R6},
};

void ms__fcm_sym_to5(const double S[9], double s5[5]) {
  for (int k = 0; k < 5; k++) {
    double acc = 0.0;
    for (int e = 0; e < 9; e++) acc += dip[3 + k][e] * S[e];
    s5[k] = acc;
  }
}

void ms__fcm_5_to_sym(const double s5[5], double S[9]) {
  for (int e = 0; e < 9; e++) {
    double acc = 0.0;
    for (int k = 0; k < 5; k++) acc += s5[k] * dip[3 + k][e];
    S[e] = acc;
  }
}

/* ---- couplings ---------------------------------------------------------- */

/* Column (or row) index of dipole k inside an 11-vector. */
static inline int dip_index(int k) { return 3 + k; }
/* Receiver sign: +1 for Omega rows, -1 for the -E rows. */
static inline double dip_sign(int k) { return k < 3 ? 1.0 : -1.0; }
/* Group of dipole k: 1 (torque / rotation) or 2 (stresslet / strain). */
static inline unsigned dip_group(int k) { return k < 3 ? 1u : 2u; }

/* The nonzeros of each unit dipole of dip[] (entry 3a + b, value): two or
 * three of nine, so the contractions below visit only these. */
typedef struct {
  int n;
  int e[3];
  double v[3];
} sparse_dipole;

static const sparse_dipole sdip[8] = {
    {2, {5, 7, 0}, {0.5, -0.5, 0}}, {2, {2, 6, 0}, {-0.5, 0.5, 0}},
    {2, {1, 3, 0}, {0.5, -0.5, 0}}, {2, {1, 3, 0}, {R2, R2, 0}},
    {2, {2, 6, 0}, {R2, R2, 0}},    {2, {5, 7, 0}, {R2, R2, 0}},
    {2, {0, 4, 0}, {R2, -R2, 0}},   {3, {0, 4, 8}, {R6, R6, -2 * R6}},
};

/* J1_abc = d_a J_bc = D3_abc - d_bc D3_aee with, for the radial psi,
 * D3_abc = f2 (d_ab x_c + d_ac x_b + d_bc x_a) + f3 x_a x_b x_c and
 * D3_aee = (5 f2 + f3 r^2) x_a. */
static void make_j1(const double x[3], const double f[4], double J1[27]) {
  const double r2 = ms__dot3(x, x);
  const double f2 = f[1], f3 = f[2], t = 5.0 * f2 + f3 * r2;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      const double xab = f3 * x[a] * x[b];
      for (int c = 0; c < 3; c++) {
        double v = xab * x[c];
        if (a == b) v += f2 * x[c];
        if (a == c) v += f2 * x[b];
        if (b == c) v += f2 * x[a] - t * x[a];
        J1[9 * a + 3 * b + c] = v;
      }
    }
}

/* The gradient from a unit dipole G (traceless: every dipole of dip[]),
 * W_ab = J2_aebd G_de with J2_aebd = D4_aebd - d_bd D4_aecc. Contracting
 * the radial D4 (above) and D4_aecc = t0 d_ae + t1 x_a x_e
 * (t0 = 5 f2 + f3 r^2, t1 = 7 f3 + f4 r^2) with G in closed form:
 *   W_ab = f2 (G_ab + G_ba) - t0 G_ba - t1 x_a (Gx)_b + f4 x_a x_b xGx
 *        + f3 [x_b ((xG)_a + (Gx)_a) + x_a ((xG)_b + (Gx)_b) + d_ab xGx]. */
static void dipole_gradient(const double x[3], const double f[4], double t0, double t1,
                            const double G[9], double W[9]) {
  double gx[3], xg[3], xgx = 0.0;
  for (int a = 0; a < 3; a++) {
    gx[a] = G[3 * a] * x[0] + G[3 * a + 1] * x[1] + G[3 * a + 2] * x[2];
    xg[a] = x[0] * G[a] + x[1] * G[3 + a] + x[2] * G[6 + a];
    xgx += x[a] * gx[a];
  }
  const double f2 = f[1], f3 = f[2], f4 = f[3];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double v = f2 * G[3 * a + b] + (f2 - t0) * G[3 * b + a] - t1 * x[a] * gx[b] +
                 f4 * x[a] * x[b] * xgx +
                 f3 * (x[b] * (xg[a] + gx[a]) + x[a] * (xg[b] + gx[b]) + (a == b ? xgx : 0.0));
      W[3 * a + b] = v;
    }
}

void ms__fcm_pair_block(const double x[3], const ms__fcm_width *recv, const ms__fcm_width *src,
                        unsigned mask, double eta, double B[MS__FCM_NC * MS__FCM_NC]) {
  const double r = ms__norm3(x);
  const unsigned vdip = MS__FCM_BLK(0, 1) | MS__FCM_BLK(0, 2);
  const unsigned gforce = MS__FCM_BLK(1, 0) | MS__FCM_BLK(2, 0);
  const unsigned dd = MS__FCM_BLK(1, 1) | MS__FCM_BLK(1, 2) | MS__FCM_BLK(2, 1) | MS__FCM_BLK(2, 2);
  double fdd[4] = {0, 0, 0, 0}, fdx[4] = {0, 0, 0, 0}, fxd[4] = {0, 0, 0, 0}, fxx[4] = {0, 0, 0, 0};
  const double s_dx = sqrt(recv->d * recv->d + src->x * src->x);
  const double s_xd = sqrt(recv->x * recv->x + src->d * src->d);
  if (mask & MS__FCM_BLK(0, 0)) ms__fcm_radial(r, sqrt(recv->d * recv->d + src->d * src->d), 0, fdd);
  if (mask & vdip) ms__fcm_radial(r, s_dx, 0, fdx);
  const double *pxd = fxd; /* equal widths share the radial values */
  if (mask & gforce) {
    if ((mask & vdip) && s_xd == s_dx)
      pxd = fdx;
    else
      ms__fcm_radial(r, s_xd, 0, fxd);
  }
  if (mask & dd) ms__fcm_radial(r, sqrt(recv->x * recv->x + src->x * src->x), 0, fxx);
  ms__fcm_pair_block_f(x, fdd, fdx, pxd, fxx, mask, eta, B);
}

void ms__fcm_pair_block_f(const double x[3], const double fdd[4], const double fdx[4],
                          const double fxd[4], const double fxx[4], unsigned mask, double eta,
                          double B[MS__FCM_NC * MS__FCM_NC]) {
  const double ie = 1.0 / eta;
  const double r2 = ms__dot3(x, x);
  memset(B, 0, sizeof(double) * MS__FCM_NC * MS__FCM_NC);

  if (mask & MS__FCM_BLK(0, 0)) { /* V from F: J = D2 - I tr D2, D2 = f1 I + f2 x x */
    const double diag = -(2.0 * fdd[0] + fdd[1] * r2);
    for (int c = 0; c < 3; c++)
      for (int d = 0; d < 3; d++)
        B[MS__FCM_NC * c + d] = ie * (fdd[1] * x[c] * x[d] + (c == d ? diag : 0.0));
  }

  const unsigned vdip = MS__FCM_BLK(0, 1) | MS__FCM_BLK(0, 2);
  const unsigned gforce = MS__FCM_BLK(1, 0) | MS__FCM_BLK(2, 0);
  double J1[27];
  if (mask & vdip) { /* V from dipole: (d_b J_ca) G_ab */
    make_j1(x, fdx, J1);
    for (int k = 0; k < 8; k++) {
      if (!(mask & MS__FCM_BLK(0, dip_group(k)))) continue;
      const sparse_dipole *g = &sdip[k];
      for (int c = 0; c < 3; c++) {
        double acc = 0.0;
        for (int q = 0; q < g->n; q++) acc += g->v[q] * J1[9 * (g->e[q] % 3) + 3 * c + g->e[q] / 3];
        B[MS__FCM_NC * c + dip_index(k)] = ie * acc;
      }
    }
  }

  if (mask & gforce) { /* gradient from force: (d_a J_bc) F_c; shared radial values share J1 */
    if (!(mask & vdip) || fxd != fdx) make_j1(x, fxd, J1);
    for (int m = 0; m < 8; m++) {
      if (!(mask & MS__FCM_BLK(dip_group(m), 0))) continue;
      const sparse_dipole *g = &sdip[m];
      for (int c = 0; c < 3; c++) {
        double acc = 0.0;
        for (int q = 0; q < g->n; q++) acc += g->v[q] * J1[3 * g->e[q] + c];
        B[MS__FCM_NC * dip_index(m) + c] = ie * dip_sign(m) * acc;
      }
    }
  }

  const unsigned dd = MS__FCM_BLK(1, 1) | MS__FCM_BLK(1, 2) | MS__FCM_BLK(2, 1) | MS__FCM_BLK(2, 2);
  if (mask & dd) { /* gradient from dipole: (d_a d_e J_bd) G_de, W_ab = J2_aebd G_de */
    const double t0 = 5.0 * fxx[1] + fxx[2] * r2, t1 = 7.0 * fxx[2] + fxx[3] * r2;
    for (int k = 0; k < 8; k++) {
      const unsigned cg = dip_group(k);
      if (!(mask & (MS__FCM_BLK(1, cg) | MS__FCM_BLK(2, cg)))) continue;
      double W[9];
      dipole_gradient(x, fxx, t0, t1, dip[k], W);
      for (int m = 0; m < 8; m++) {
        if (!(mask & MS__FCM_BLK(dip_group(m), cg))) continue;
        const sparse_dipole *gm = &sdip[m];
        double acc = 0.0;
        for (int p = 0; p < gm->n; p++) acc += gm->v[p] * W[gm->e[p]];
        B[MS__FCM_NC * dip_index(m) + dip_index(k)] = ie * dip_sign(m) * acc;
      }
    }
  }
}

void ms__fcm_self(double a, double eta, double diag[3]) {
  diag[0] = 1.0 / (6.0 * M_PI * eta * a);
  diag[1] = 1.0 / (8.0 * M_PI * eta * a * a * a);
  diag[2] = 3.0 / (20.0 * M_PI * eta * a * a * a);
}
