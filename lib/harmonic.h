/* Cartesian Taylor expansions of the Laplace kernel G(R) = 1/|R|: the
 * multipole algebra under the far fields between swimmers (lib/fcm_far.c,
 * lib/mag_far.c). Internal; never installed.
 *
 * Multi-indices alpha = (a, b, c) are stored graded: all of order 0, then
 * order 1, ..., and inside an order n by a descending, then b descending:
 *   index(a, b, c) = n(n+1)(n+2)/6 + (n-a)(n-a+1)/2 + c,   n = a + b + c.
 * There are ms__harm_count(p) = (p+1)(p+2)(p+3)/6 of order <= p.
 *
 * Normalised derivatives: t_alpha(R) = d^alpha G(R) / alpha!, so that
 * G(R + h) = sum_alpha t_alpha(R) h^alpha.
 *
 * A source distribution near a centre c is summarised by moments M_alpha
 * (|alpha| <= p), its potential outside being phi(x) = sum M_alpha
 * t_alpha(x - c) up to the truncation; the sources are, at d = y - c,
 *   charge q:          phi = q G(x - y)
 *   dipole p:          phi = p . grad_y G(x - y)
 *   quadrupole Q_ab:   phi = Q_ab d_ya d_yb G(x - y)
 * The error of the truncated sum at |x - c| = D for sources within rho of
 * c falls as (rho / D)^(p+1). */
#ifndef MS_HARMONIC_H
#define MS_HARMONIC_H

#include <stddef.h>

/* Highest multipole order and highest derivative order of an evaluation. */
#define MS__HARM_PMAX 12
#define MS__HARM_DMAX 3

static inline size_t ms__harm_count(int p) {
  return p < 0 ? 0 : (size_t)(p + 1) * (size_t)(p + 2) * (size_t)(p + 3) / 6;
}

static inline size_t ms__harm_index(int a, int b, int c) {
  const size_t m = (size_t)b + (size_t)c, n = (size_t)a + m;
  return n * (n + 1) * (n + 2) / 6 + m * (m + 1) / 2 + (size_t)c;
}

/* t[index(alpha)] = t_alpha(R) for |alpha| <= order, R != 0; order <=
 * MS__HARM_PMAX + MS__HARM_DMAX. From n r^2 t_alpha = -(2n-1) sum_i R_i
 * t_(alpha-e_i) - (n-1) sum_i t_(alpha-2e_i), n = |alpha|, the recurrence of
 * the homogeneous harmonic 1/r. */
void ms__harm_derivatives(const double R[3], int order, double *t);

/* Moments of order <= p about a centre: M += the source at d = y - c.
 * Each also adds to the moments of lower order only what the source has
 * there (a dipole has none of order 0, a quadrupole none below 2). */
void ms__harm_add_charge(int p, const double d[3], double q, double *M);
void ms__harm_add_dipole(int p, const double d[3], const double dip[3], double *M);
void ms__harm_add_quadrupole(int p, const double d[3], const double Q[9], double *M);

/* The pairing table of an evaluation: for multipole order p and
 * derivative order nd <= MS__HARM_DMAX, every (alpha, gamma) with
 * |alpha| <= p, |gamma| <= nd, so that
 *   L_gamma = d^gamma phi / gamma! = sum_alpha M_alpha C(alpha+gamma, gamma) t_(alpha+gamma),
 * C the product of the componentwise binomials. Fixed size, no allocation. */
typedef struct ms__harm_plan {
  int p, nd;
  size_t nm, nl, nt; /* moments, local coefficients, derivatives (order p + nd) */
  unsigned short sum[455][20]; /* index(alpha + gamma) */
  double coef[455][20];        /* C(alpha + gamma, gamma) */
} ms__harm_plan;

/* Fills a plan; p in [0, MS__HARM_PMAX], nd in [0, MS__HARM_DMAX]. */
void ms__harm_plan_init(ms__harm_plan *pl, int p, int nd);

/* The local coefficients L[k * pl->nl + index(gamma)] of nk potentials
 * whose moments (about one centre, pl->nm each) are M[k * pl->nm + ...],
 * at R = x - c; t is scratch of pl->nt doubles. */
void ms__harm_evaluate(const ms__harm_plan *pl, int nk, const double *M, const double R[3],
                       double *t, double *L);

#endif
