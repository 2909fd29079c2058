/* The suspension's analysis: order parameters, the beat's first harmonic,
 * phase locking; see suspension.h. */
#include "suspension.h"

#include <math.h>

double susp_rng_uniform(susp_rng *r) {
  /* splitmix64: every seed, 0 included, gives a full-period sequence */
  uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* A unit vector normal to the unit vector a. */
static void normal_to(const double a[3], double e[3]) {
  const double x[3] = {1, 0, 0}, y[3] = {0, 1, 0};
  const double *ref = fabs(a[0]) < 0.9 ? x : y;
  cross3(a, ref, e);
  double n = sqrt(dot3(e, e));
  for (int k = 0; k < 3; k++) e[k] /= n;
}

void susp_random_direction(susp_rng *r, const double axis[3], double spread, double out[3]) {
  double c = 1 - susp_rng_uniform(r) * (1 - cos(spread));
  double s = sqrt(fmax(0.0, 1 - c * c)), phi = 2 * M_PI * susp_rng_uniform(r);
  double e[3], f[3];
  normal_to(axis, e);
  cross3(axis, e, f);
  for (int k = 0; k < 3; k++) out[k] = c * axis[k] + s * (cos(phi) * e[k] + sin(phi) * f[k]);
}

void susp_sym3_eigenvalues(const double A[9], double lambda[3]) {
  /* the trigonometric solution of the characteristic cubic of a symmetric
   * matrix: A = q I + p B with det B / 2 = cos(3 theta) */
  double off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
  double q = (A[0] + A[4] + A[8]) / 3;
  double d0 = A[0] - q, d1 = A[4] - q, d2 = A[8] - q;
  double p = sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2 * off) / 6);
  if (p == 0) {
    lambda[0] = lambda[1] = lambda[2] = q;
    return;
  }
  double B[9];
  for (int k = 0; k < 9; k++) B[k] = (A[k] - (k % 4 == 0 ? q : 0)) / p;
  double det = B[0] * (B[4] * B[8] - B[5] * B[7]) - B[1] * (B[3] * B[8] - B[5] * B[6]) +
               B[2] * (B[3] * B[7] - B[4] * B[6]);
  double h = fmin(1.0, fmax(-1.0, det / 2)), theta = acos(h) / 3;
  lambda[0] = q + 2 * p * cos(theta);
  lambda[2] = q + 2 * p * cos(theta + 2 * M_PI / 3);
  lambda[1] = 3 * q - lambda[0] - lambda[2];
}

/* The unit eigenvector of symmetric A for eigenvalue l (simple): the
 * longest cross product of two rows of A - l I. */
static void eigenvector(const double A[9], double l, double v[3]) {
  double r[3][3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) r[i][j] = A[3 * i + j] - (i == j ? l : 0);
  double best = -1;
  for (int i = 0; i < 3; i++) {
    double c[3];
    cross3(r[i], r[(i + 1) % 3], c);
    double n = dot3(c, c);
    if (n > best) {
      best = n;
      for (int k = 0; k < 3; k++) v[k] = c[k];
    }
  }
  double n = sqrt(best);
  if (n > 0) {
    for (int k = 0; k < 3; k++) v[k] /= n;
  } else { /* degenerate: any vector is an eigenvector */
    v[0] = 1;
    v[1] = v[2] = 0;
  }
}

void susp_order_of(const double *u, size_t n, susp_order *o) {
  double m[3] = {0, 0, 0}, Q[9] = {0};
  for (size_t i = 0; i < n; i++) {
    const double *v = u + 3 * i;
    for (int a = 0; a < 3; a++) {
      m[a] += v[a];
      for (int b = 0; b < 3; b++) Q[3 * a + b] += 1.5 * v[a] * v[b] - (a == b ? 0.5 : 0);
    }
  }
  for (int a = 0; a < 3; a++) o->mean[a] = n ? m[a] / (double)n : NAN;
  for (int k = 0; k < 9; k++) Q[k] = n ? Q[k] / (double)n : NAN;
  o->polar = sqrt(dot3(o->mean, o->mean));
  double lambda[3];
  susp_sym3_eigenvalues(Q, lambda);
  o->nematic = lambda[0];
  eigenvector(Q, lambda[0], o->director);
}

void susp_first_harmonic(const double *x, const double *t, size_t K, double omega, double *re,
                         double *im) {
  double a = 0, b = 0;
  for (size_t k = 0; k < K; k++) {
    a += x[k] * cos(omega * t[k]);
    b -= x[k] * sin(omega * t[k]);
  }
  *re = a / (double)K;
  *im = b / (double)K;
}

void susp_beat(ms_field_kind field, const double *dp, const double *dq, const double *t, size_t K,
               double omega, double *amplitude, double *phase) {
  double pr, pi;
  susp_first_harmonic(dp, t, K, omega, &pr, &pi);
  if (field != MS_FIELD_ROTATING) {
    *amplitude = 2 * hypot(pr, pi);
    *phase = atan2(pi, pr);
    return;
  }
  /* c(dp + i dq) = c(dp) + i c(dq) */
  double qr, qi;
  susp_first_harmonic(dq, t, K, omega, &qr, &qi);
  double re = pr - qi, im = pi + qr;
  *amplitude = hypot(re, im);
  *phase = atan2(im, re);
}

double susp_wrap_angle(double x) {
  double y = fmod(x, 2 * M_PI);
  if (y > M_PI) y -= 2 * M_PI;
  if (y <= -M_PI) y += 2 * M_PI;
  return y;
}

void susp_separation(const double a[3], const double b[3], double box, double d[3]) {
  for (int k = 0; k < 3; k++) {
    d[k] = b[k] - a[k];
    if (box > 0) d[k] -= box * nearbyint(d[k] / box);
  }
}

void susp_phase_lock(const double *phi, const double *x, size_t n, double r, double box,
                     double *lock_nb, size_t *pairs_nb, double *lock_all) {
  double s_nb = 0, s_all = 0;
  size_t c_nb = 0, c_all = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) {
      double d[3], c = cos(phi[i] - phi[j]);
      susp_separation(x + 3 * i, x + 3 * j, box, d);
      s_all += c;
      c_all++;
      if (dot3(d, d) < r * r) {
        s_nb += c;
        c_nb++;
      }
    }
  *lock_nb = c_nb ? s_nb / (double)c_nb : NAN;
  *pairs_nb = c_nb;
  *lock_all = c_all ? s_all / (double)c_all : NAN;
}

double susp_swirl(const double *x0, const double *x1, size_t n) {
  double c0[3] = {0, 0, 0}, c1[3] = {0, 0, 0};
  for (size_t i = 0; i < n; i++)
    for (int a = 1; a < 3; a++) {
      c0[a] += x0[3 * i + a] / (double)n;
      c1[a] += x1[3 * i + a] / (double)n;
    }
  double num = 0, den = 0;
  for (size_t i = 0; i < n; i++) {
    double r0y = x0[3 * i + 1] - c0[1], r0z = x0[3 * i + 2] - c0[2];
    double r1y = x1[3 * i + 1] - c1[1], r1z = x1[3 * i + 2] - c1[2];
    double ry = 0.5 * (r0y + r1y), rz = 0.5 * (r0z + r1z), dy = r1y - r0y, dz = r1z - r0z;
    num += ry * dz - rz * dy;
    den += ry * ry + rz * rz;
  }
  /* a turn by theta: |r| cos(theta / 2) midway, 2 |r| sin(theta / 2) apart */
  return den > 0 ? 2 * atan(num / den / 2) : NAN;
}

void susp_stats(const double *v, size_t n, double *mean, double *std, double *min, double *max) {
  if (n == 0) {
    *mean = *std = *min = *max = NAN;
    return;
  }
  double s = 0, lo = v[0], hi = v[0];
  for (size_t i = 0; i < n; i++) {
    s += v[i];
    lo = fmin(lo, v[i]);
    hi = fmax(hi, v[i]);
  }
  double m = s / (double)n, ss = 0;
  for (size_t i = 0; i < n; i++) ss += (v[i] - m) * (v[i] - m);
  *mean = m;
  *std = sqrt(ss / (double)n);
  *min = lo;
  *max = hi;
}

void susp_frame_for_axis(const double b[3], double F[9]) {
  double e1[3] = {-b[0], -b[1], -b[2]}, ref[3] = {0, 1, 0};
  if (fabs(e1[1]) > 0.9) {
    ref[1] = 0;
    ref[2] = 1;
  }
  double r = dot3(ref, e1), e2[3], e3[3];
  for (int k = 0; k < 3; k++) e2[k] = ref[k] - r * e1[k];
  double n = sqrt(dot3(e2, e2));
  for (int k = 0; k < 3; k++) e2[k] /= n;
  cross3(e1, e2, e3);
  for (int k = 0; k < 3; k++) {
    F[k] = e1[k];
    F[3 + k] = e2[k];
    F[6 + k] = e3[k];
  }
}
