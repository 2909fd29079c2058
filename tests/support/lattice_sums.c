/* Exact periodic FCM by lattice sums; see lattice_sums.h. */
#include "lattice_sums.h"

#include "fcm_spectral.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- Exact periodic FCM by lattice sums over k = 2 pi (a/Lx, b/Ly, c/Lz).
 * f_k = sum_j e^{-i k.Y_j} (F_j Delta_j,k + i (G_j k) Xi_j,k), u_k as the
 * library's Stokes solve, then V = (1/V) sum_k u_k Delta_k e^{i k.Y},
 * D_cl = (1/V) sum_k Re(u_c e^{i k.Y} (-i k_l)) Xi_k, Omega and E from D. */
int lattice_apply(size_t n, const double *rad, const double box[3], double eta, const double *Y,
                  const double *F, const double *T, const double *S, double *V, double *O,
                  double *E) {
  double smin = INFINITY;
  for (size_t i = 0; i < n; i++) smin = fmin(smin, ms__sigma_xi(rad[i]));
  double kmax = 7.0 / smin; /* the slowest factor exp(-(k sigma_X)^2) < 5e-22 beyond */
  int nm[3];
  for (int d = 0; d < 3; d++) nm[d] = (int)ceil(kmax * box[d] / (2 * M_PI));
  double vol = box[0] * box[1] * box[2];
  double *D = calloc(9 * n, sizeof(double)), *G = calloc(9 * n, sizeof(double));
  double *ph = calloc(4 * n, sizeof(double));
  if (!D || !G || !ph) {
    free(D);
    free(G);
    free(ph);
    return 0;
  }
  memset(V, 0, 3 * n * sizeof(double));
  for (size_t j = 0; j < n; j++) {
    double *g = G + 9 * j;
    for (int k = 0; k < 9; k++) g[k] = S ? S[9 * j + k] : 0;
    if (T) {
      const double *t = T + 3 * j;
      g[1] += 0.5 * t[2];
      g[3] -= 0.5 * t[2];
      g[5] += 0.5 * t[0];
      g[7] -= 0.5 * t[0];
      g[6] += 0.5 * t[1];
      g[2] -= 0.5 * t[1];
    }
  }
  for (int a = -nm[0]; a <= nm[0]; a++)
    for (int b = -nm[1]; b <= nm[1]; b++)
      for (int c = -nm[2]; c <= nm[2]; c++) {
        if (!a && !b && !c) continue;
        double k[3] = {2 * M_PI * a / box[0], 2 * M_PI * b / box[1], 2 * M_PI * c / box[2]};
        double k2 = k[0] * k[0] + k[1] * k[1] + k[2] * k[2];
        if (k2 > kmax * kmax) continue;
        double fr[3] = {0, 0, 0}, fi[3] = {0, 0, 0};
        for (size_t j = 0; j < n; j++) {
          double sd = ms__sigma_delta(rad[j]), sx = ms__sigma_xi(rad[j]);
          double dh = exp(-0.5 * k2 * sd * sd), xh = exp(-0.5 * k2 * sx * sx);
          double arg = k[0] * Y[3 * j] + k[1] * Y[3 * j + 1] + k[2] * Y[3 * j + 2];
          double cr = cos(arg), ci = sin(arg);
          ph[4 * j] = cr;
          ph[4 * j + 1] = ci;
          ph[4 * j + 2] = dh;
          ph[4 * j + 3] = xh;
          for (int q = 0; q < 3; q++) {
            double gk =
                G[9 * j + 3 * q] * k[0] + G[9 * j + 3 * q + 1] * k[1] + G[9 * j + 3 * q + 2] * k[2];
            double re = (F ? F[3 * j + q] : 0) * dh, im = gk * xh;
            /* (re + i im) e^{-i arg} */
            fr[q] += re * cr + im * ci;
            fi[q] += im * cr - re * ci;
          }
        }
        double kr = (k[0] * fr[0] + k[1] * fr[1] + k[2] * fr[2]) / k2;
        double ki = (k[0] * fi[0] + k[1] * fi[1] + k[2] * fi[2]) / k2;
        double ur[3], ui[3];
        for (int q = 0; q < 3; q++) {
          ur[q] = (fr[q] - k[q] * kr) / (eta * k2 * vol);
          ui[q] = (fi[q] - k[q] * ki) / (eta * k2 * vol);
        }
        for (size_t i = 0; i < n; i++) {
          double cr = ph[4 * i], ci = ph[4 * i + 1], dh = ph[4 * i + 2], xh = ph[4 * i + 3];
          for (int q = 0; q < 3; q++) {
            double re = ur[q] * cr - ui[q] * ci, im = ur[q] * ci + ui[q] * cr;
            V[3 * i + q] += re * dh;
            for (int l = 0; l < 3; l++) D[9 * i + 3 * q + l] += im * k[l] * xh;
          }
        }
      }
  for (size_t i = 0; i < n; i++) {
    const double *d = D + 9 * i;
    O[3 * i] = 0.5 * (d[5] - d[7]);
    O[3 * i + 1] = 0.5 * (d[6] - d[2]);
    O[3 * i + 2] = 0.5 * (d[1] - d[3]);
    if (E)
      for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) E[9 * i + 3 * p + q] = -0.5 * (d[3 * p + q] + d[3 * q + p]);
  }
  free(D);
  free(G);
  free(ph);
  return 1;
}

/* Orthonormal symmetric traceless basis (as the library's, rebuilt here). */
void sbasis(int a, double B[9]) {
  const double r2 = sqrt(0.5), r6 = 1 / sqrt(6.0);
  memset(B, 0, 9 * sizeof(double));
  switch (a) {
    case 0:
      B[0] = r2;
      B[4] = -r2;
      break;
    case 1:
      B[0] = r6;
      B[4] = r6;
      B[8] = -2 * r6;
      break;
    case 2:
      B[1] = B[3] = r2;
      break;
    case 3:
      B[2] = B[6] = r2;
      break;
    default:
      B[5] = B[7] = r2;
      break;
  }
}
