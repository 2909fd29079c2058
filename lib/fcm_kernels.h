/* FCM pair couplings in an unbounded fluid (eqs. 12-18, docs/model.md#closed-forms),
 * all derived from one master function psi_s(r), the Gaussian-smoothed
 * -r/(8 pi) whose (grad grad - I lap) is the doubly averaged Oseen tensor.
 *
 * Generalised per-particle vectors have 11 components in three groups:
 *   group 0: force F (3)        <-> velocity V (3)
 *   group 1: torque tau (3)     <-> rotation rate Omega (3)
 *   group 2: stresslet S (5)    <-> minus the Xi-averaged strain rate, -E (5)
 * Stresslets and strains are stored by their components on the Frobenius-
 * orthonormal basis of symmetric traceless 3 x 3 matrices (ms__fcm_sym_to5),
 * so that with the (V, Omega, -E) / (F, tau, S) pairing the grand mobility is
 * symmetric: block(j <- i) = block(i <- j)^T.
 * Internal; never installed. */
#ifndef MS_FCM_KERNELS_H
#define MS_FCM_KERNELS_H

/* The two envelope widths of a particle, eqs. (14)-(15). */
typedef struct ms__fcm_width {
  double d; /* sigma_Delta = a / sqrt(pi) (monopole) */
  double x; /* sigma_Xi = a / (6 sqrt(pi))^(1/3) (dipole) */
} ms__fcm_width;

ms__fcm_width ms__fcm_widths(double a);

/* Group offsets inside an 11-vector and sizes. */
enum { MS__FCM_NC = 11 };

/* Block masks: bit (3 rg + cg) selects the coupling from source group cg
 * to receiver group rg. */
#define MS__FCM_BLK(rg, cg) (1u << (3u * (unsigned)(rg) + (unsigned)(cg)))
#define MS__FCM_ALL 0x1ffu

/* Transpose of a mask: block (rg, cg) -> (cg, rg). */
unsigned ms__fcm_mask_transpose(unsigned mask);

/* Radial derivatives of the master function at eta = 1:
 * f[n-1] = ((1/r) d/dr)^n psi_s(r), n = 1..4, where
 * psi_s(r) = -(1/8 pi) [(r + s^2/r) erf(r / (sqrt2 s)) + sqrt(2/pi) s exp(-r^2 / 2s^2)].
 * method 0: automatic (series below the measured switch point of each
 * order, closed form above); 1: closed form only; 2: series only.
 * r >= 0, s > 0. */
void ms__fcm_radial(double r, double s, int method, double f[4]);

/* Highest order of the radial functions (ms__fcm_radial_n). */
enum { MS__FCM_NRAD = 7 };

/* Switch point r/s of order n (1..MS__FCM_NRAD) used by method 0. */
double ms__fcm_switch(int n);

/* ms__fcm_radial to order nmax (1..MS__FCM_NRAD): f[n-1] for n = 1..nmax;
 * the first four are those of ms__fcm_radial bit for bit. */
void ms__fcm_radial_n(double r, double s, int method, int nmax, double *f);

/* The coupling of receiver i (widths recv) to source j (widths src), with
 * x = Y_i - Y_j: B[11 rg' + c'] for the blocks set in mask (others zero),
 * rows (V, Omega, -E), columns (F, tau, S). A receiver width of 0 gives
 * the point value of the flow (or its vorticity / strain) at x. */
void ms__fcm_pair_block(const double x[3], const ms__fcm_width *recv, const ms__fcm_width *src,
                        unsigned mask, double eta, double B[MS__FCM_NC * MS__FCM_NC]);

/* The same contractions for any radial master function, given its
 * f_1..f_4 at |x| for the four width pairs: fdd (receiver Delta, source
 * Delta: V from F), fdx (receiver Delta, source Xi: V from dipoles), fxd
 * (gradient from F) and fxx (gradient from dipoles); only those the mask
 * needs are read. fxd == fdx (the same pointer) shares their tensor. */
void ms__fcm_pair_block_f(const double x[3], const double fdd[4], const double fdx[4],
                          const double fxd[4], const double fxx[4], unsigned mask, double eta,
                          double B[MS__FCM_NC * MS__FCM_NC]);

/* Self mobilities of a sphere of radius a: 1/(6 pi eta a), 1/(8 pi eta a^3),
 * 3/(20 pi eta a^3) (the last is -E/S); no cross-group self coupling. */
void ms__fcm_self(double a, double eta, double diag[3]);

/* Symmetric traceless 3 x 3 (row-major) <-> 5 orthonormal components.
 * sym_to5 projects: the trace and antisymmetric part are dropped. */
void ms__fcm_sym_to5(const double S[9], double s5[5]);
void ms__fcm_5_to_sym(const double s5[5], double S[9]);

#endif
