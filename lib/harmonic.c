/* Cartesian multipole algebra of 1/r (see harmonic.h). */
#include "harmonic.h"

#include <math.h>
#include <string.h>

void ms__harm_derivatives(const double R[3], int order, double *t) {
  const double r2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
  const double ir2 = 1.0 / r2;
  t[0] = sqrt(ir2);
  for (int n = 1; n <= order; n++) {
    const double c1 = (double)(2 * n - 1), c2 = (double)(n - 1), in = ir2 / (double)n;
    for (int a = n; a >= 0; a--)
      for (int b = n - a; b >= 0; b--) {
        const int c = n - a - b;
        double s1 = 0.0, s2 = 0.0;
        if (a > 0) s1 += R[0] * t[ms__harm_index(a - 1, b, c)];
        if (b > 0) s1 += R[1] * t[ms__harm_index(a, b - 1, c)];
        if (c > 0) s1 += R[2] * t[ms__harm_index(a, b, c - 1)];
        if (a > 1) s2 += t[ms__harm_index(a - 2, b, c)];
        if (b > 1) s2 += t[ms__harm_index(a, b - 2, c)];
        if (c > 1) s2 += t[ms__harm_index(a, b, c - 2)];
        t[ms__harm_index(a, b, c)] = -(c1 * s1 + c2 * s2) * in;
      }
  }
}

/* pw[k][j] = (-d_k)^j, j <= p. */
static void powers(int p, const double d[3], double pw[3][MS__HARM_PMAX + 1]) {
  for (int k = 0; k < 3; k++) {
    pw[k][0] = 1.0;
    for (int j = 1; j <= p; j++) pw[k][j] = -d[k] * pw[k][j - 1];
  }
}

void ms__harm_add_charge(int p, const double d[3], double q, double *M) {
  double pw[3][MS__HARM_PMAX + 1];
  powers(p, d, pw);
  for (int n = 0; n <= p; n++)
    for (int a = n; a >= 0; a--)
      for (int b = n - a; b >= 0; b--) {
        const int c = n - a - b;
        M[ms__harm_index(a, b, c)] += q * pw[0][a] * pw[1][b] * pw[2][c];
      }
}

/* d/dd_k of (-d)^alpha is -alpha_k (-d)^(alpha - e_k). */
void ms__harm_add_dipole(int p, const double d[3], const double dip[3], double *M) {
  double pw[3][MS__HARM_PMAX + 1];
  powers(p, d, pw);
  for (int n = 1; n <= p; n++)
    for (int a = n; a >= 0; a--)
      for (int b = n - a; b >= 0; b--) {
        const int c = n - a - b;
        double v = 0.0;
        if (a > 0) v += dip[0] * a * pw[0][a - 1] * pw[1][b] * pw[2][c];
        if (b > 0) v += dip[1] * b * pw[0][a] * pw[1][b - 1] * pw[2][c];
        if (c > 0) v += dip[2] * c * pw[0][a] * pw[1][b] * pw[2][c - 1];
        M[ms__harm_index(a, b, c)] -= v;
      }
}

void ms__harm_add_quadrupole(int p, const double d[3], const double Q[9], double *M) {
  double pw[3][MS__HARM_PMAX + 1];
  powers(p, d, pw);
  for (int n = 2; n <= p; n++)
    for (int a = n; a >= 0; a--)
      for (int b = n - a; b >= 0; b--) {
        const int c = n - a - b, al[3] = {a, b, c};
        double v = 0.0;
        for (int i = 0; i < 3; i++)
          for (int j = 0; j < 3; j++) {
            int e[3] = {al[0], al[1], al[2]};
            double f = e[i];
            e[i]--;
            f *= e[j];
            e[j]--;
            if (f == 0.0) continue;
            v += Q[3 * i + j] * f * pw[0][e[0]] * pw[1][e[1]] * pw[2][e[2]];
          }
        M[ms__harm_index(a, b, c)] += v;
      }
}

static double binom(int n, int k) {
  double v = 1.0;
  for (int j = 1; j <= k; j++) v = v * (double)(n - k + j) / (double)j;
  return v;
}

void ms__harm_plan_init(ms__harm_plan *pl, int p, int nd) {
  memset(pl, 0, sizeof *pl);
  pl->p = p;
  pl->nd = nd;
  pl->nm = ms__harm_count(p);
  pl->nl = ms__harm_count(nd);
  pl->nt = ms__harm_count(p + nd);
  for (int n = 0; n <= p; n++)
    for (int a = n; a >= 0; a--)
      for (int b = n - a; b >= 0; b--) {
        const int c = n - a - b;
        const size_t ia = ms__harm_index(a, b, c);
        for (int m = 0; m <= nd; m++)
          for (int ga = m; ga >= 0; ga--)
            for (int gb = m - ga; gb >= 0; gb--) {
              const int gc = m - ga - gb;
              const size_t ig = ms__harm_index(ga, gb, gc);
              pl->sum[ia][ig] = (unsigned short)ms__harm_index(a + ga, b + gb, c + gc);
              pl->coef[ia][ig] = binom(a + ga, ga) * binom(b + gb, gb) * binom(c + gc, gc);
            }
      }
}

void ms__harm_evaluate(const ms__harm_plan *pl, int nk, const double *M, const double R[3],
                       double *t, double *L) {
  ms__harm_derivatives(R, pl->p + pl->nd, t);
  const size_t nm = pl->nm, nl = pl->nl;
  memset(L, 0, (size_t)nk * nl * sizeof(double));
  for (size_t ia = 0; ia < nm; ia++) {
    double w[20];
    for (size_t ig = 0; ig < nl; ig++) w[ig] = pl->coef[ia][ig] * t[pl->sum[ia][ig]];
    for (int k = 0; k < nk; k++) {
      const double m = M[(size_t)k * nm + ia];
      if (m == 0.0) continue;
      double *Lk = L + (size_t)k * nl;
      for (size_t ig = 0; ig < nl; ig++) Lk[ig] += m * w[ig];
    }
  }
}
