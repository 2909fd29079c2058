/* The image system of a no-slip wall z = 0 for FCM particles (docs/wall.md).
 *
 * For a point force at y (height h = y_3) Blake's image system at the
 * mirror point ybar = (y_1, y_2, -h) is, with X = x - ybar, m = (1, 1, -1)
 * the reflection, phi = 1/|X|, rho = |X| and units of 1/(8 pi eta),
 *   H_nl = -S_nl + 2 h^2 m_l D_nl - 2 h m_l (X_3 D_nl + E_nl),
 *   S_nl = 2 d_nl phi - rho_,nl     (Stokeslet)
 *   D_nl = -phi_,nl                 (source dipole)
 *   E_nl = -(d_l3 phi_,n - d_n3 phi_,l)  (rotlet),
 * so that the Stokeslet plus H vanishes on z = 0. The FCM particle sees the
 * flow through its envelopes: the Delta-average of a Stokes velocity
 * (biharmonic) is (1 + a^2/(2 pi) lap) of it, the Xi-average of its
 * vorticity (harmonic) the point value; a source's force envelope makes the
 * same Faxen form in the source position, its torque envelope the point
 * rotlet. Hence, with al = a^2 / (2 pi) and d/dy = -m d/dX + d_k3 d/dh,
 *   V <- F:   (1 + al_x lap_x)(1 + al_y lap_y) H
 *   Omega <- F: (1/2) curl_x (1 + al_y lap_y) H
 *   V <- tau: (1/2) curl_y (1 + al_x lap_x) H
 *   Omega <- tau: (1/4) curl_x curl_y H
 * (reciprocity makes V <- tau the transpose of the reversed Omega <- F; the
 * tests check it). The Laplacians in closed form (the source
 * dipole and the rotlet are harmonic):
 *   lap_x H = -2 D - 4 h m_l d_3 D,  lap_y H = -2 m_n m_l D - 4 x_3 m_l d_3 D,
 *   lap_x lap_y H = -8 m_l d_3 d_3 D. */
#include "fcm_wall.h"

#include <string.h>

static const double mref[3] = {1.0, 1.0, -1.0};

static inline double kd(int a, int b) { return a == b ? 1.0 : 0.0; }

/* Derivative tensors, up to the fourth, of a radial function with
 * f[n-1] = ((1/r) d/dr)^n f at x. */
static void radial_tensors(const double x[3], const double f[4], double T1[3], double T2[9],
                           double T3[27], double T4[81]) {
  for (int a = 0; a < 3; a++) {
    if (T1) T1[a] = f[0] * x[a];
    for (int b = 0; b < 3; b++) {
      T2[3 * a + b] = f[0] * kd(a, b) + f[1] * x[a] * x[b];
      for (int c = 0; c < 3; c++) {
        T3[9 * a + 3 * b + c] = f[1] * (kd(a, b) * x[c] + kd(a, c) * x[b] + kd(b, c) * x[a]) +
                                f[2] * x[a] * x[b] * x[c];
        for (int d = 0; d < 3; d++)
          T4[27 * a + 9 * b + 3 * c + d] =
              f[1] * (kd(a, b) * kd(c, d) + kd(a, c) * kd(b, d) + kd(a, d) * kd(b, c)) +
              f[2] * (kd(a, b) * x[c] * x[d] + kd(a, c) * x[b] * x[d] + kd(a, d) * x[b] * x[c] +
                      kd(b, c) * x[a] * x[d] + kd(b, d) * x[a] * x[c] + kd(c, d) * x[a] * x[b]) +
              f[3] * x[a] * x[b] * x[c] * x[d];
      }
    }
  }
}

/* The image of a source at height h seen at X = x - ybar: H, its h
 * derivative hH, its X derivatives dH[m][n][l] = d_m H_nl, and for
 * Omega <- tau ddH[k][m][n][l] (only m != n, k != l: the curls') and the h
 * derivative of dH (hdH); for the Faxen terms D, dD = d_m D_nl and
 * d3dD[m][n][l] = d_3 d_m D_nl. */
typedef struct image {
  double h, hx;
  double D[9], dD[27], d3dD[27];
  double H[9], hH[9], dH[27], ddH[81], hdH[27];
} image;

static void image_eval(const double x[3], const double y[3], image *im) {
  const double X[3] = {x[0] - y[0], x[1] - y[1], x[2] + y[2]};
  const double h = y[2];
  im->h = h;
  im->hx = x[2];
  const double r2 = ms__dot3(X, X), r = sqrt(r2), ir = 1.0 / r, ir2 = ir * ir;
  const double ir3 = ir * ir2, ir5 = ir3 * ir2, ir7 = ir5 * ir2, ir9 = ir7 * ir2;
  const double fphi[4] = {-ir3, 3.0 * ir5, -15.0 * ir7, 105.0 * ir9};
  const double frho[4] = {ir, -ir3, 3.0 * ir5, -15.0 * ir7};
  double p1[3], p2[9], p3[27], p4[81], q2[9], q3[27], q4[81];
  radial_tensors(X, fphi, p1, p2, p3, p4);
  radial_tensors(X, frho, NULL, q2, q3, q4);
  const double X3 = X[2];
  for (int n = 0; n < 3; n++)
    for (int l = 0; l < 3; l++) {
      const int nl = 3 * n + l;
      const double ml = mref[l], dnl = kd(n, l), dl3 = kd(l, 2), dn3 = kd(n, 2);
      const double D = -p2[nl];
      const double S = 2.0 * dnl * ir - q2[nl];
      const double E = -(dl3 * p1[n] - dn3 * p1[l]);
      im->D[nl] = D;
      im->H[nl] = -S + 2.0 * h * h * ml * D - 2.0 * h * ml * (X3 * D + E);
      im->hH[nl] = 4.0 * h * ml * D - 2.0 * ml * (X3 * D + E);
      for (int m = 0; m < 3; m++) {
        const double dm3 = kd(m, 2);
        const double dD = -p3[9 * n + 3 * l + m];
        const double dS = 2.0 * dnl * p1[m] - q3[9 * n + 3 * l + m];
        const double dE = -(dl3 * p2[3 * n + m] - dn3 * p2[3 * l + m]);
        const int mnl = 9 * m + nl;
        im->dD[mnl] = dD;
        im->d3dD[mnl] = -p4[27 * n + 9 * l + 3 * m + 2];
        im->dH[mnl] = -dS + 2.0 * h * h * ml * dD - 2.0 * h * ml * (dm3 * D + X3 * dD) -
                      2.0 * h * ml * dE;
        im->hdH[mnl] = 4.0 * h * ml * dD - 2.0 * ml * (dm3 * D + X3 * dD + dE);
        if (m == n) continue;
        for (int k = 0; k < 3; k++) {
          if (k == l) continue;
          const double dk3 = kd(k, 2);
          const double ddD = -p4[27 * n + 9 * l + 3 * m + k];
          const double ddS = 2.0 * dnl * p2[3 * m + k] - q4[27 * n + 9 * l + 3 * m + k];
          const double ddE = -(dl3 * p3[9 * n + 3 * m + k] - dn3 * p3[9 * l + 3 * m + k]);
          const double dkD = -p3[9 * n + 3 * l + k];
          im->ddH[27 * k + mnl] = -ddS + 2.0 * h * h * ml * ddD -
                                  2.0 * h * ml * (dm3 * dkD + dk3 * dD + X3 * ddD) -
                                  2.0 * h * ml * ddE;
        }
      }
    }
}

/* The nonzero Levi-Civita entries: eps(i, e1[i][s], e2[i][s]) = sg[s]. */
static const int e1[3][2] = {{1, 2}, {2, 0}, {0, 1}};
static const double sg[2] = {1.0, -1.0};

void ms__wall_image_block(const double x[3], double ax, const double y[3], double ay, double eta,
                          double B[36]) {
  const double c = 1.0 / (8.0 * M_PI * eta);
  const double alx = ax * ax / (2.0 * M_PI), aly = ay * ay / (2.0 * M_PI);
  image im;
  image_eval(x, y, &im);
  const double h = im.h, hx = im.hx;
  /* V <- F */
  for (int n = 0; n < 3; n++)
    for (int l = 0; l < 3; l++) {
      const int nl = 3 * n + l;
      const double d3D = im.dD[18 + nl], d33D = im.d3dD[18 + nl];
      const double lap_x = -2.0 * im.D[nl] - 4.0 * h * mref[l] * d3D;
      const double lap_y = -2.0 * mref[n] * mref[l] * im.D[nl] - 4.0 * hx * mref[l] * d3D;
      const double lap_xy = -8.0 * mref[l] * d33D;
      B[6 * n + l] = c * (im.H[nl] + alx * lap_x + aly * lap_y + alx * aly * lap_xy);
    }
  /* G_x[m][n][l] = d_x_m (1 + al_y lap_y) H_nl, G_y[k][n][l] = d_y_k (1 + al_x lap_x) H_nl,
   * with d_y_k = -m_k d_X_k + d_k3 d_h */
  double Gx[27], Gy[27];
  for (int m = 0; m < 3; m++)
    for (int n = 0; n < 3; n++)
      for (int l = 0; l < 3; l++) {
        const int mnl = 9 * m + 3 * n + l, nl = 3 * n + l;
        const double lap_y = -2.0 * mref[n] * mref[l] * im.dD[mnl] -
                             4.0 * mref[l] * (kd(m, 2) * im.dD[18 + nl] + hx * im.d3dD[mnl]);
        Gx[mnl] = im.dH[mnl] + aly * lap_y;
        double gy = -mref[m] * (im.dH[mnl] + alx * (-2.0 * im.dD[mnl] -
                                                   4.0 * h * mref[l] * im.d3dD[mnl]));
        if (m == 2) gy += im.hH[nl] - 4.0 * alx * mref[l] * im.dD[18 + nl];
        Gy[mnl] = gy;
      }
  for (int i = 0; i < 3; i++)
    for (int l = 0; l < 3; l++) {
      double wo = 0.0, wv = 0.0; /* Omega_i <- F_l; V_l <- tau_i */
      for (int s = 0; s < 2; s++) {
        const int a = e1[i][s], b = e1[i][1 - s];
        wo += sg[s] * Gx[9 * a + 3 * b + l];
        wv += sg[s] * Gy[9 * a + 3 * l + b];
      }
      B[6 * (3 + i) + l] = 0.5 * c * wo;
      B[6 * l + 3 + i] = 0.5 * c * wv;
    }
  /* Omega <- tau: (1/4) eps_imn eps_jkl d_x_m d_y_k H_nl */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double acc = 0.0;
      for (int s = 0; s < 2; s++)
        for (int t = 0; t < 2; t++) {
          const int m = e1[i][s], n = e1[i][1 - s], k = e1[j][t], l = e1[j][1 - t];
          const int mnl = 9 * m + 3 * n + l;
          double dxy = -mref[k] * im.ddH[27 * k + mnl];
          if (k == 2) dxy += im.hdH[mnl];
          acc += sg[s] * sg[t] * dxy;
        }
      B[6 * (3 + i) + 3 + j] = 0.25 * c * acc;
    }
}

size_t ms__wall_check_heights(size_t n, const double *pos, const double *radii) {
  for (size_t i = 0; i < n; i++)
    if (!(pos[3 * i + 2] >= radii[i])) return i;
  return n;
}

/* Which entries of a block a level keeps: (row group, column group) for
 * pairs, and for the self term FORCES adds Omega <- tau as well. */
static int keep(ms_fcm_level level, int self, int rg, int cg) {
  if (level != MS_FCM_FORCES) return 1;
  return cg == 0 || (self && rg == 1);
}

void ms__wall_add_mobility(size_t n, const double *pos, const double *radii, double eta,
                           ms_fcm_level level, double *M) {
  const size_t lu = 6 * n;
  MS__OMP(parallel for schedule(dynamic, 1) if(n >= 24))
  for (size_t i = 0; i < n; i++) {
    double B[36];
    for (size_t j = i; j < n; j++) {
      ms__wall_image_block(pos + 3 * i, radii[i], pos + 3 * j, radii[j], eta, B);
      const int self = i == j;
      for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) {
          const double v = B[6 * r + c];
          if (keep(level, self, r / 3, c / 3)) M[(6 * i + r) + lu * (6 * j + c)] += v;
          /* the transposed block is the image of j <- i; the diagonal
           * block is symmetric and is added once */
          if (!self && keep(level, 0, c / 3, r / 3)) M[(6 * j + c) + lu * (6 * i + r)] += v;
        }
    }
  }
}

void ms__wall_add_velocities(size_t n, const double *pos, const double *radii, double eta,
                             ms_fcm_level level, const double *force, const double *torque,
                             double *vel, double *rot) {
  MS__OMP(parallel for schedule(dynamic, 1) if(n >= 24))
  for (size_t i = 0; i < n; i++) {
    double B[36], acc[6] = {0, 0, 0, 0, 0, 0};
    for (size_t j = 0; j < n; j++) {
      ms__wall_image_block(pos + 3 * i, radii[i], pos + 3 * j, radii[j], eta, B);
      for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) {
          if (!keep(level, i == j, r / 3, c / 3)) continue;
          const double g = c < 3 ? force[3 * j + c] : (torque ? torque[3 * j + c - 3] : 0.0);
          acc[r] += B[6 * r + c] * g;
        }
    }
    for (int k = 0; k < 3; k++) {
      vel[3 * i + k] += acc[k];
      rot[3 * i + k] += acc[3 + k];
    }
  }
}

void ms__wall_add_flow(size_t n, const double *pos, const double *radii, double eta,
                       ms_fcm_level level, const double *force, const double *torque, size_t m,
                       const double *points, double *out) {
  MS__OMP(parallel for schedule(static) if(m * n >= 288))
  for (size_t p = 0; p < m; p++) {
    double B[36], v[3] = {0, 0, 0};
    for (size_t j = 0; j < n; j++) {
      ms__wall_image_block(points + 3 * p, 0.0, pos + 3 * j, radii[j], eta, B);
      for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) v[r] += B[6 * r + c] * force[3 * j + c];
        if (level != MS_FCM_FORCES && torque)
          for (int c = 0; c < 3; c++) v[r] += B[6 * r + 3 + c] * torque[3 * j + c];
      }
    }
    for (int r = 0; r < 3; r++) out[3 * p + r] += v[r];
  }
}
