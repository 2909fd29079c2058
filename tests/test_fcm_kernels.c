/* FCM pair couplings (lib/fcm_kernels.c): self limits, finite-difference
 * checks of every derived coupling against the function it derives from,
 * far-field limits, the closed forms of docs/model.md, the grand-mobility symmetry
 * and the Taylor switch. */
#include "ms_test.h"

#include "fcm_kernels.h"
#include "internal.h"

#include <string.h>

#define NC MS__FCM_NC

static const double ETA = 1.37;

static double blk(const double *B, int r, int c) { return B[NC * r + c]; }

/* Levi-Civita symbol. */
static double levi(int a, int b, int c) {
  if (a == b || b == c || a == c) return 0.0;
  return ((b - a + 3) % 3 == 1) ? 1.0 : -1.0;
}

static double max_abs(const double *v, size_t m) {
  double b = 0.0;
  for (size_t k = 0; k < m; k++)
    if (fabs(v[k]) > b) b = fabs(v[k]);
  return b;
}

static void rand_dir(ms_rng *g, double len, double x[3]) {
  double n;
  do {
    for (int k = 0; k < 3; k++) x[k] = ms_rng_range(g, -1, 1);
    n = ms__norm3(x);
  } while (n < 0.1 || n > 1.0);
  for (int k = 0; k < 3; k++) x[k] *= len / n;
}

/* eqs. (14)-(15): sigma_D^2 pi = a^2, sigma_X^3 6 sqrt(pi) = a^3. */
static void test_widths(void **state) {
  (void)state;
  const double a = 2.385;
  ms__fcm_width w = ms__fcm_widths(a);
  /* one rounding per operation: 1e-15 */
  assert_close(w.d * w.d * M_PI, a * a, 1e-15, 0);
  assert_close(w.x * w.x * w.x * 6.0 * sqrt(M_PI), a * a * a, 1e-15, 0);
}

/* The kernels at r -> 0 with s^2 = 2 sigma^2 are the self mobilities
 * 1/(6 pi eta a), 1/(8 pi eta a^3), 3/(20 pi eta a^3) with no cross-group
 * coupling: a check of the whole chain psi_s -> tensors -> projections. */
static void test_self_limit(void **state) {
  (void)state;
  const double radii[2] = {1.0, 2.385};
  for (int t = 0; t < 2; t++) {
    double a = radii[t], diag[3], B[NC * NC];
    ms__fcm_width w = ms__fcm_widths(a);
    ms__fcm_self(a, ETA, diag);
    assert_close(diag[0], 1.0 / (6 * M_PI * ETA * a), 1e-15, 0);
    assert_close(diag[1], 1.0 / (8 * M_PI * ETA * a * a * a), 1e-15, 0);
    assert_close(diag[2], 3.0 / (20 * M_PI * ETA * a * a * a), 1e-15, 0);
    const double x0[3] = {0, 0, 0};
    ms__fcm_pair_block(x0, &w, &w, MS__FCM_ALL, ETA, B);
    for (int r = 0; r < NC; r++)
      for (int c = 0; c < NC; c++) {
        double want = r != c ? 0.0 : diag[r < 3 ? 0 : r < 6 ? 1 : 2];
        /* series at x = 0 is its first term: a few roundings, 1e-14 */
        assert_close(blk(B, r, c), want, 1e-14, 1e-14 * diag[2]);
      }
    /* r = 1e-7 a: the even blocks (V<-F, and (Omega,-E)<-(tau,S)) move by
     * O((r/s)^2) ~ 1e-14 of the self terms, the odd ones (V<-dipole,
     * gradient<-F) grow linearly, O(r/s) ~ 2e-7 */
    double xs[3];
    ms_rng g = {0x1234567ULL + (uint64_t)t};
    rand_dir(&g, 1e-7 * a, xs);
    double B2[NC * NC];
    ms__fcm_pair_block(xs, &w, &w, MS__FCM_ALL, ETA, B2);
    for (int r = 0; r < NC; r++)
      for (int c = 0; c < NC; c++) {
        int odd = (r < 3) != (c < 3);
        assert_close(blk(B2, r, c), blk(B, r, c), 0, (odd ? 1e-6 : 1e-13) * diag[2]);
      }
  }
}

/* docs/model.md#closed-forms: A, B, C, A', B' at r/s >= 1.3, where they lose at
 * most a factor (s/r)^2 ~ 0.6 of digits to cancellation: the generic
 * assembly agrees to 1e-12 relative to the block size. Unequal radii, so that
 * the four widths all differ. */
static void test_model_closed_forms(void **state) {
  (void)state;
  const double q = sqrt(2.0 / M_PI);
  ms__fcm_width wi = ms__fcm_widths(1.0), wj = ms__fcm_widths(6.0);
  ms_rng g = {99};
  const double xs[4] = {1.3, 2.7, 5.0, 12.0};
  for (int t = 0; t < 4; t++) {
    double sdd = sqrt(wi.d * wi.d + wj.d * wj.d), sdx = sqrt(wi.d * wi.d + wj.x * wj.x);
    double sxd = sqrt(wi.x * wi.x + wj.d * wj.d), sxx = sqrt(wi.x * wi.x + wj.x * wj.x);
    double smax = fmax(fmax(sdd, sdx), fmax(sxd, sxx));
    double r = xs[t] * smax, x[3], rh[3], B[NC * NC];
    rand_dir(&g, r, x);
    for (int k = 0; k < 3; k++) rh[k] = x[k] / r;
    ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, ETA, B);
#define EG(s) double E_##s = erf(r / (sqrt(2.0) * s)), G_##s = exp(-r * r / (2 * s * s))
    EG(sdd);
    EG(sdx);
    EG(sxd);
    EG(sxx);
    double A = ((1 + sdd * sdd / (r * r)) * E_sdd - q * (sdd / r) * G_sdd) / (8 * M_PI * ETA * r);
    double Bc = ((1 - 3 * sdd * sdd / (r * r)) * E_sdd + 3 * q * (sdd / r) * G_sdd) /
                (8 * M_PI * ETA * r);
    double Cdx = (E_sdx - q * (r / sdx) * G_sdx) / (8 * M_PI * ETA * r * r);
    double Cxd = (E_sxd - q * (r / sxd) * G_sxd) / (8 * M_PI * ETA * r * r);
    double y = r / sxx;
    double Ap = (q * (y * y * y + y) * G_sxx - E_sxx) / (16 * M_PI * ETA * r * r * r);
    double Bp = (3 * E_sxx - q * (3 * y + y * y * y) * G_sxx) / (16 * M_PI * ETA * r * r * r);
    double scale = max_abs(B, NC * NC);
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        double vf = A * (a == b) + Bc * rh[a] * rh[b];
        double oo = Ap * (a == b) + Bp * rh[a] * rh[b];
        /* V = C tau x rh: V_a = C eps_abc tau_b rh_c; Omega = C F x rh likewise */
        double e = 0.0;
        for (int c = 0; c < 3; c++) e += levi(a, b, c) * rh[c];
        assert_close(blk(B, a, b), vf, 0, 1e-12 * scale);
        assert_close(blk(B, a, 3 + b), Cdx * e, 0, 1e-12 * scale);
        assert_close(blk(B, 3 + a, b), Cxd * e, 0, 1e-12 * scale);
        assert_close(blk(B, 3 + a, 3 + b), oo, 0, 1e-12 * scale);
      }
  }
}

/* f_{n+1} = (1/r) d f_n / dr by central differences, on both sides of every
 * switch point. h = 1e-4 s: truncation h^2 f''' / 6 ~ 1e-9 of f, round-off
 * eps |f| / h ~ 1e-12: tolerance 1e-7 relative to the largest f involved. */
static void test_fd_radial(void **state) {
  (void)state;
  const double s = 0.7731, h = 1e-4 * s;
  const double xs[] = {0.05, 0.4, 0.99, 1.01, 1.7, 1.99, 2.01, 2.24, 2.26, 2.49, 2.51, 4.0, 9.99, 10.01};
  for (size_t t = 0; t < sizeof xs / sizeof xs[0]; t++) {
    double r = xs[t] * s, fp[4], fm[4], f[4];
    ms__fcm_radial(r + h, s, 0, fp);
    ms__fcm_radial(r - h, s, 0, fm);
    ms__fcm_radial(r, s, 0, f);
    for (int n = 0; n < 3; n++) {
      double d = (fp[n] - fm[n]) / (2 * h) / r;
      double scale = fmax(fabs(f[n + 1]), fabs(f[n]) / (s * s));
      assert_close(d, f[n + 1], 0, 1e-7 * scale);
    }
  }
}

/* Every derived coupling against a finite difference of the coupling it
 * derives from (all four widths equal, s^2 = sigma_i^2 + sigma_j^2):
 *   Omega, -E <- F      from d_a of the velocity-from-force block,
 *   V <- tau, S         from d_b of the velocity-from-force block,
 *   Omega, -E <- tau, S from d_e of the gradient-from-force block.
 * Central differences with h = 1e-4 r: truncation ~ (h/r)^2 = 1e-8 relative,
 * round-off eps r / h ~ 1e-12: tolerance 1e-6 of the block's largest entry. */
static void test_fd_couplings(void **state) {
  (void)state;
  const ms__fcm_width wi = {0.91, 0.91}, wj = {0.57, 0.57};
  const double s = sqrt(0.91 * 0.91 + 0.57 * 0.57);
  /* the unit dipoles as the kernels define them */
  double dip[8][9];
  memset(dip, 0, sizeof dip);
  for (int k = 0; k < 3; k++) {
    int a = (k + 1) % 3, b = (k + 2) % 3;
    dip[k][3 * a + b] = 0.5;
    dip[k][3 * b + a] = -0.5;
  }
  for (int k = 0; k < 5; k++) {
    double s5[5] = {0, 0, 0, 0, 0};
    s5[k] = 1.0;
    ms__fcm_5_to_sym(s5, dip[3 + k]);
  }
  ms_rng g = {4242};
  const double xs[] = {0.3, 1.5, 2.2, 3.0, 6.0};
  for (size_t t = 0; t < sizeof xs / sizeof xs[0]; t++) {
    double x[3], B[NC * NC];
    rand_dir(&g, xs[t] * s, x);
    const double h = 1e-4 * xs[t] * s;
    ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, ETA, B);
    double scale = max_abs(B, NC * NC);
    /* dJ[a][b][c] = d_a J_bc (V <- F), dW[e][m][c] = d_e (row m <- F_c) */
    double dJ[3][3][3], dW[3][8][3];
    for (int a = 0; a < 3; a++) {
      double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
      xp[a] += h;
      xm[a] -= h;
      double Bp[NC * NC], Bm[NC * NC];
      ms__fcm_pair_block(xp, &wi, &wj, MS__FCM_ALL, ETA, Bp);
      ms__fcm_pair_block(xm, &wi, &wj, MS__FCM_ALL, ETA, Bm);
      for (int b = 0; b < 3; b++)
        for (int c = 0; c < 3; c++) dJ[a][b][c] = (blk(Bp, b, c) - blk(Bm, b, c)) / (2 * h);
      for (int m = 0; m < 8; m++)
        for (int c = 0; c < 3; c++) dW[a][m][c] = (blk(Bp, 3 + m, c) - blk(Bm, 3 + m, c)) / (2 * h);
    }
    for (int m = 0; m < 8; m++) {
      double sign = m < 3 ? 1.0 : -1.0; /* rows are Omega and -E */
      for (int c = 0; c < 3; c++) {
        double w = 0.0;
        for (int a = 0; a < 3; a++)
          for (int b = 0; b < 3; b++) w += dip[m][3 * a + b] * dJ[a][b][c];
        assert_close(blk(B, 3 + m, c), sign * w, 0, 1e-6 * scale);
      }
    }
    for (int k = 0; k < 8; k++)
      for (int c = 0; c < 3; c++) { /* V_c = G_ab d_b J_ca */
        double v = 0.0;
        for (int a = 0; a < 3; a++)
          for (int b = 0; b < 3; b++) v += dip[k][3 * a + b] * dJ[b][c][a];
        assert_close(blk(B, c, 3 + k), v, 0, 1e-6 * scale);
      }
    for (int m = 0; m < 8; m++)
      for (int k = 0; k < 8; k++) { /* row m <- G: G_de d_e (row m <- F_d) */
        double v = 0.0;
        for (int d = 0; d < 3; d++)
          for (int e = 0; e < 3; e++) v += dip[k][3 * d + e] * dW[e][m][d];
        assert_close(blk(B, 3 + m, 3 + k), v, 0, 1e-6 * scale);
      }
  }
}

/* The sign trap: with rows (V, Omega, -E) and columns (F, tau, S) the
 * coupling j <- i is the transpose of i <- j (widths swapped, x -> -x), for
 * unequal radii and on both sides of the switch. Independent evaluations:
 * round-off only, 1e-13 of the block. */
static void test_symmetry(void **state) {
  (void)state;
  ms__fcm_width wi = ms__fcm_widths(1.0), wj = ms__fcm_widths(6.0);
  ms_rng g = {777};
  const double rs[] = {0.0, 0.01, 1.0, 3.0, 7.2, 40.0};
  for (size_t t = 0; t < sizeof rs / sizeof rs[0]; t++) {
    double x[3], xm[3], B[NC * NC], Bt[NC * NC];
    rand_dir(&g, rs[t], x);
    for (int k = 0; k < 3; k++) xm[k] = -x[k];
    ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, ETA, B);
    ms__fcm_pair_block(xm, &wj, &wi, MS__FCM_ALL, ETA, Bt);
    double scale = max_abs(B, NC * NC);
    for (int r = 0; r < NC; r++)
      for (int c = 0; c < NC; c++) assert_close(blk(Bt, c, r), blk(B, r, c), 0, 1e-13 * scale);
  }
}

/* Far field. With erf = 1 and exp = 0 (r/s = 30: both exact in double) the
 * master function is -(r + s^2/r)/(8 pi), so V <- F is the Oseen tensor plus
 * its degenerate quadrupole exactly: (1/8 pi eta r)[(1 + s^2/r^2) I +
 * (1 - 3 s^2/r^2) rr] (1e-13: round-off). The rotlet, rotation-from-torque
 * and the stresslet couplings match their point-multipole forms up to the
 * s^2/r^2 corrections: tolerance 10 s^2/r^2 relative, at r/s = 1000. */
static void test_far_field(void **state) {
  (void)state;
  ms__fcm_width wi = ms__fcm_widths(1.0), wj = ms__fcm_widths(2.385);
  ms_rng g = {31337};
  double sdd = sqrt(wi.d * wi.d + wj.d * wj.d);
  double r = 30 * sdd, x[3], rh[3], B[NC * NC];
  rand_dir(&g, r, x);
  for (int k = 0; k < 3; k++) rh[k] = x[k] / r;
  ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, ETA, B);
  double e2 = sdd * sdd / (r * r);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double want = ((1 + e2) * (a == b) + (1 - 3 * e2) * rh[a] * rh[b]) / (8 * M_PI * ETA * r);
      assert_close(blk(B, a, b), want, 0, 1e-13 / (8 * M_PI * ETA * r));
    }

  /* point multipoles at r / s = 1000 */
  double smax = sqrt(wi.d * wi.d + wj.d * wj.d);
  r = 1000 * smax;
  rand_dir(&g, r, x);
  for (int k = 0; k < 3; k++) rh[k] = x[k] / r;
  ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, ETA, B);
  const double tol = 10 * 1e-6;
  const double c8 = 1.0 / (8 * M_PI * ETA);
  ms_rng gv = {5};
  double F[3], T[3], S9[9], s5[5];
  for (int k = 0; k < 3; k++) {
    F[k] = ms_rng_range(&gv, -1, 1);
    T[k] = ms_rng_range(&gv, -1, 1);
  }
  for (int k = 0; k < 5; k++) s5[k] = ms_rng_range(&gv, -1, 1);
  ms__fcm_5_to_sym(s5, S9);
  double rxT[3], FxR[3];
  ms__cross3(T, rh, rxT);
  ms__cross3(F, rh, FxR);
  double Fr = ms__dot3(F, rh), Tr = ms__dot3(T, rh), Srr = 0.0, Sr[3] = {0, 0, 0};
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      Srr += rh[a] * S9[3 * a + b] * rh[b];
      Sr[a] += S9[3 * a + b] * rh[b];
    }
  for (int a = 0; a < 3; a++) {
    double v_t = 0, o_f = 0, o_t = 0, v_s = 0, o_s = 0;
    for (int c = 0; c < 3; c++) {
      v_t += blk(B, a, 3 + c) * T[c];
      o_f += blk(B, 3 + a, c) * F[c];
      o_t += blk(B, 3 + a, 3 + c) * T[c];
    }
    for (int c = 0; c < 5; c++) {
      v_s += blk(B, a, 6 + c) * s5[c];
      o_s += blk(B, 3 + a, 6 + c) * s5[c];
    }
    /* rotlet u = tau x r / (8 pi eta r^3); Omega from a Stokeslet F x r / (8 pi eta r^3) */
    assert_close(v_t, c8 * rxT[a] / (r * r), tol, 1e-3 * tol * c8 / (r * r));
    assert_close(o_f, c8 * FxR[a] / (r * r), tol, 1e-3 * tol * c8 / (r * r));
    /* rotation from torque (3 rr - I) tau / (16 pi eta r^3) */
    assert_close(o_t, (3 * rh[a] * Tr - T[a]) / (16 * M_PI * ETA * r * r * r), tol,
                 1e-3 * tol * c8 / (r * r * r));
    /* stresslet flow u = -3 r (r.S.r) / (8 pi eta r^4) (A4) */
    assert_close(v_s, -3 * c8 * rh[a] * Srr / (r * r), tol, 1e-3 * tol * c8 / (r * r));
    /* half its vorticity: Omega = 3 (r x S r) / (8 pi eta r^5) */
    double xSx[3];
    ms__cross3(rh, Sr, xSx);
    assert_close(o_s, 3 * c8 * xSx[a] / (r * r * r), tol, 1e-3 * tol * c8 / (r * r * r));
  }
  /* strain of a Stokeslet: e = (F.r)(I - 3 rr)/(8 pi eta r^2) (here in 1/r^2 form) */
  for (int m = 0; m < 5; m++) {
    double acc = 0.0;
    for (int c = 0; c < 3; c++) acc += blk(B, 6 + m, c) * F[c];
    double Em[9], unit[5] = {0, 0, 0, 0, 0};
    unit[m] = 1.0;
    ms__fcm_5_to_sym(unit, Em);
    double want = 0.0;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++)
        want += Em[3 * a + b] * c8 * Fr * ((a == b) - 3 * rh[a] * rh[b]) / (r * r);
    assert_close(-acc, want, tol, 1e-3 * tol * c8 / (r * r));
  }
}

/* The Taylor switch: series and closed form agree where the automatic
 * choice changes (each measured within 2e-15 there; 1e-13 leaves margin for
 * libm differences) and on the whole overlap window above it. */
static void test_switch_continuity(void **state) {
  (void)state;
  const double s = 1.234;
  for (int n = 1; n <= 4; n++) {
    double xs = ms__fcm_switch(n);
    assert_true(xs > 0.5 && xs < 3.0);
    for (int k = 0; k <= 20; k++) {
      double x = xs * (1 - 1e-9) + 0.025 * k;
      double fc[4], fs[4];
      ms__fcm_radial(x * s, s, 1, fc);
      ms__fcm_radial(x * s, s, 2, fs);
      assert_close(fs[n - 1], fc[n - 1], 1e-13, 0);
    }
    double lo[4], hi[4];
    ms__fcm_radial(xs * s * (1 - 1e-12), s, 0, lo);
    ms__fcm_radial(xs * s * (1 + 1e-12), s, 0, hi);
    /* the function itself moves by ~1e-12 relative over that gap */
    assert_close(lo[n - 1], hi[n - 1], 1e-11, 0);
  }
  /* x -> 0: P_n(0) = -2q (-1)^n / (4 n^2 - 1), f_n = -(1/8pi) s^(1-2n) P_n */
  double f0[4];
  ms__fcm_radial(0.0, s, 0, f0);
  const double q = sqrt(2.0 / M_PI);
  for (int n = 1; n <= 4; n++) {
    double P0 = -2 * q * (n % 2 ? -1.0 : 1.0) / (4.0 * n * n - 1.0);
    assert_close(f0[n - 1], -pow(s, 1 - 2 * n) * P0 / (8 * M_PI), 1e-15, 0);
  }
}

/* The stresslet basis is orthonormal for the Frobenius product, and the
 * round trip keeps a symmetric traceless matrix (round-off: 1e-15). */
static void test_basis(void **state) {
  (void)state;
  for (int k = 0; k < 5; k++)
    for (int l = 0; l < 5; l++) {
      double uk[5] = {0, 0, 0, 0, 0}, ul[5] = {0, 0, 0, 0, 0}, Bk[9], Bl[9];
      uk[k] = 1;
      ul[l] = 1;
      ms__fcm_5_to_sym(uk, Bk);
      ms__fcm_5_to_sym(ul, Bl);
      double dotp = 0.0, tr = Bk[0] + Bk[4] + Bk[8];
      for (int e = 0; e < 9; e++) dotp += Bk[e] * Bl[e];
      assert_close(dotp, k == l ? 1.0 : 0.0, 0, 1e-15);
      assert_close(tr, 0.0, 0, 1e-15);
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) assert_close(Bk[3 * a + b], Bk[3 * b + a], 0, 0);
    }
  const double S[9] = {0.3, -1.1, 0.25, -1.1, 0.9, 2.0, 0.25, 2.0, -1.2};
  double s5[5], back[9];
  ms__fcm_sym_to5(S, s5);
  ms__fcm_5_to_sym(s5, back);
  for (int e = 0; e < 9; e++) assert_close(back[e], S[e], 0, 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_widths),          cmocka_unit_test(test_self_limit),
      cmocka_unit_test(test_model_closed_forms), cmocka_unit_test(test_fd_radial),
      cmocka_unit_test(test_fd_couplings),    cmocka_unit_test(test_symmetry),
      cmocka_unit_test(test_far_field),       cmocka_unit_test(test_switch_continuity),
      cmocka_unit_test(test_basis),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
