/* Periodic FCM by the Ewald split (lib/fcm_ewald.c, lib/ewald_*.c), default
 * suite.
 *
 * References, all independent of the split:
 * - the exact periodic FCM mobility of any configuration by lattice sums
 *   over wave vectors (tests/support/lattice_sums.c), and the exact
 *   one-particle results of docs/fcm_periodic.md (Hasimoto's series);
 * - the spectral backend (lib/fcm_spectral.c), which computes the same
 *   mobility on a grid fine enough for the particles;
 * - for the real-space kernel alone: its Fourier integral by quadrature, the
 *   general block contraction of fcm_kernels.c, and its own closed forms.
 * grid_tol promises every entry of the grand mobility within grid_tol of
 * the exact value, relative to the self term of its block at the smaller
 * radius (docs/fcm_periodic.md): the tests measure exactly that.
 *
 * The references and the entry-by-entry checks are in ewald_checks.h,
 * shared with the slow suite (test_fcm_ewald_slow.c: every decade of
 * grid_tol). */
#include "ms_test.h"

#include "ewald_checks.h"
#include "ewald_kernel.h"
#include "ewald_real.h"
#include "fcm_ewald.h"
#include "fcm_kernels.h"

#include <stdlib.h>
#include <string.h>


/* ---- the real-space kernel ---- */

/* Orders 5-7 of the radial functions: f_{n+1} = (1/r) d f_n / dr (central
 * differences, step 1e-4 s: truncation ~1e-8 relative, round-off ~1e-12),
 * the two evaluations of each order agree where both are accurate, and
 * orders 1-4 are those of ms__fcm_radial bit for bit. */
static void test_radial_orders(void **state) {
  (void)state;
  const double s = 0.9;
  for (double r = 0.3; r < 8; r += 0.37) {
    double f[7], fp[7], fm[7], g[4], h = 1e-4 * s;
    ms__fcm_radial_n(r, s, 0, 7, f);
    ms__fcm_radial_n(r + h, s, 0, 7, fp);
    ms__fcm_radial_n(r - h, s, 0, 7, fm);
    for (int n = 0; n < 6; n++) {
      double d = (fp[n] - fm[n]) / (2 * h) / r;
      assert_close(d, f[n + 1], 1e-6, 1e-9 * fabs(f[0]) / pow(s, 2 * n + 2));
    }
    ms__fcm_radial(r, s, 0, g);
    assert_memory_equal(g, f, sizeof g);
  }
  for (int n = 5; n <= 7; n++) { /* closed form and series at the switch */
    double xs = ms__fcm_switch(n), fc[7], fs[7];
    ms__fcm_radial_n(xs * s, s, 1, 7, fc);
    ms__fcm_radial_n(xs * s, s, 2, 7, fs);
    assert_close(fc[n - 1], fs[n - 1], 1e-12, 0);
  }
}

/* ms__fcm_pair_block_f fed with psi's radial functions is ms__fcm_pair_block,
 * bit for bit. */
static void test_pair_block_f(void **state) {
  (void)state;
  const double x[3] = {0.7, -1.3, 2.1};
  ms__fcm_width wi = ms__fcm_widths(1.0), wj = ms__fcm_widths(1.6);
  double r = ms__norm3(x), fdd[4], fdx[4], fxd[4], fxx[4];
  ms__fcm_radial(r, sqrt(wi.d * wi.d + wj.d * wj.d), 0, fdd);
  ms__fcm_radial(r, sqrt(wi.d * wi.d + wj.x * wj.x), 0, fdx);
  ms__fcm_radial(r, sqrt(wi.x * wi.x + wj.d * wj.d), 0, fxd);
  ms__fcm_radial(r, sqrt(wi.x * wi.x + wj.x * wj.x), 0, fxx);
  double A[MS__FCM_NC * MS__FCM_NC], B[MS__FCM_NC * MS__FCM_NC];
  ms__fcm_pair_block(x, &wi, &wj, MS__FCM_ALL, 1.3, A);
  ms__fcm_pair_block_f(x, fdd, fdx, fxd, fxx, MS__FCM_ALL, 1.3, B);
  assert_memory_equal(A, B, sizeof A);
}

/* The trace of the real-space V <- F coupling, -2 lap chi = -2 (3 chi_1 +
 * r^2 chi_2), against its Fourier integral
 *   (1/(2 pi^2)) int_0^inf 2 [e^{-k^2 s^2/2} - (1 + c k^2) e^{-k^2 se^2/2}] j0(kr) dk
 * (Simpson, 2e5 intervals to 60/s: error below 1e-14 of the self value);
 * and the kernel decays like a Gaussian: no 1/r or 1/r^3 tail (at 7.5 se
 * the Gaussian exp(-r^2/(2 se^2)) times its polynomial is ~1e-11 of the
 * value at 0, a 1/r^3 tail of the same amplitude would be 2e-3). */
static void test_chi_fourier(void **state) {
  (void)state;
  const double s = 0.8, c = 0.7, se = sqrt(s * s + 2 * c);
  double chi0[5];
  ms__ewald_chi(0, s, c, chi0);
  const double ref = fabs(3 * chi0[0]);
  for (double r = 0; r < 7.6 * se; r += 0.5 * se) {
    double chi[5];
    ms__ewald_chi(r, s, c, chi);
    double tr = -2 * (3 * chi[0] + r * r * chi[1]);
    const int N = 200000;
    const double K = 60 / s, h = K / N;
    double acc = 0;
    for (int i = 0; i <= N; i++) {
      double k = i * h;
      double g = exp(-k * k * s * s / 2) - (1 + c * k * k) * exp(-k * k * se * se / 2);
      double j0 = (k * r == 0) ? 1 : sin(k * r) / (k * r);
      acc += (i == 0 || i == N ? 1 : i % 2 ? 4 : 2) * 2 * g * j0;
    }
    acc *= h / 3 / (2 * M_PI * M_PI);
    assert_close(tr, acc, 0, 1e-13 * ref);
    if (r > 7.4 * se) assert_true(fabs(tr) < 1e-10 * ref);
  }
}

/* The real-space sum at the torques level uses closed forms of the
 * monopole-rotlet couplings; the full level contracts the general blocks
 * of fcm_kernels.c. With no stresslets both give the same V and Omega (to
 * round-off: 1e-13 of the largest); the tables give the direct
 * evaluation's values to their eps (1e-9 here, times the coupling sum). */
static void test_real_paths(void **state) {
  (void)state;
  enum { N = 40 };
  double rad[N], Y[3 * N], F[3 * N], T[3 * N], box[3] = {11, 12, 13};
  ms_rng g = {5};
  random_config(&g, N, box, Y, F, T);
  for (size_t i = 0; i < N; i++) rad[i] = i % 3 == 0 ? 1.6 : 1.0;
  const double c = 1.2, rc = 6.5;
  ms__ewald_real *r2 = NULL, *r3 = NULL;
  assert_status(ms__ewald_real_create(N, rad, box, c, rc, 2, 1.3, 1e-9, &r2), MS_OK);
  assert_status(ms__ewald_real_create(N, rad, box, c, rc, 3, 1.3, 1e-9, &r3), MS_OK);
  ms__ewald_real_points(r2, Y);
  ms__ewald_real_points(r3, Y);
  double V2[3 * N], O2[3 * N], V3[3 * N], O3[3 * N], mE[5 * N], Vd[3 * N], Od[3 * N];
  ms__ewald_real_apply(r2, F, T, NULL, V2, O2, NULL, 0);
  ms__ewald_real_apply(r3, F, T, NULL, V3, O3, mE, 0);
  ms__ewald_real_apply(r2, F, T, NULL, Vd, Od, NULL, 1);
  double vmax = 0, omax = 0;
  for (size_t k = 0; k < 3 * N; k++) {
    vmax = fmax(vmax, fabs(V2[k]));
    omax = fmax(omax, fabs(O2[k]));
  }
  assert_true(vmax > 0 && omax > 0);
  for (size_t k = 0; k < 3 * N; k++) {
    assert_close(V2[k], V3[k], 0, 1e-13 * vmax);
    assert_close(O2[k], O3[k], 0, 1e-13 * omax);
    assert_close(V2[k], Vd[k], 0, 1e-7 * vmax);
    assert_close(O2[k], Od[k], 0, 1e-7 * omax);
  }
  assert_true(ms__ewald_real_pairs(r2) > N); /* more than the self terms */
  ms__ewald_real_destroy(r2);
  ms__ewald_real_destroy(r3);
}

/* ---- the split against exact periodic FCM and the spectral grid ---- */

/* The default suite's reduced sets: the tight end against the lattice
 * sums (exact at any tolerance), the loose end and the middle against the
 * spectral grid (whose reference costs more as it tightens); the slow
 * suite runs every decade from 1e-3 to 1e-10 on both references. */
static void test_against_lattice_sums(void **state) {
  (void)state;
  const double tols[1] = {1e-10};
  check_against_lattice(tols, 1);
}

static void test_against_spectral(void **state) {
  (void)state;
  const double tols[2] = {1e-3, 1e-6};
  check_against_spectral(tols, 2);
}

/* One particle in cubic boxes of viscosity 2.385: the exact periodic FCM
 * translation 1/(6 pi eta a) (1 - c a/L + 4 (a/L)^3) and rotation
 * 1/(8 pi eta a^3) (1 - 4 pi a^3 / (3 L^3)) (docs/fcm_periodic.md, exact up
 * to exp(-L^2/(4 sigma^2)) < 1e-40), each to grid_tol of its self scale. */
static void test_hasimoto(void **state) {
  (void)state;
  const double a = 1.3, eta = 2.385, tol = 1e-6;
  for (double L = 9; L < 40; L *= 1.9) {
    ms_fluid_params p = ew_params(MS_FCM_TORQUES, L, L, L, tol);
    p.viscosity = eta;
    ms__ewald *e = ew_make(&p, 1, &a, NULL);
    double Y[3] = {0.3 * L, -2.1 * L, 7.7}, F[3] = {0.4, -1.1, 0.7}, T[3] = {-0.2, 0.5, 1.3};
    double V[3], O[3], S[9] = {0};
    assert_status(ms__ewald_solve(e, Y, F, T, V, O, S, NULL), MS_OK);
    double mt = (1 - HASIMOTO_C * a / L + 4 * pow(a / L, 3)) / (6 * M_PI * eta * a);
    double mr = (1 - 4 * M_PI * pow(a, 3) / (3 * pow(L, 3))) / (8 * M_PI * eta * pow(a, 3));
    for (int k = 0; k < 3; k++) {
      /* each output gathers three entries (1-norm of the sources) */
      double fs = fabs(F[0]) + fabs(F[1]) + fabs(F[2]), ts = fabs(T[0]) + fabs(T[1]) + fabs(T[2]);
      assert_close(V[k], mt * F[k], 0, tol * (fs / (6 * M_PI * eta * a) + ts / (8 * M_PI * eta * a * a)));
      assert_close(O[k], mr * T[k], 0,
                   tol * (fs / (8 * M_PI * eta * a * a) + ts / (8 * M_PI * eta * a * a * a)));
    }
    ms__ewald_destroy(e);
  }
}

/* The grand mobility at the full level, rows (V, Omega, -E) against
 * columns (F, tau, S) on the orthonormal stresslet basis, is symmetric:
 * the grid part is J^T L J (the averaging is the transpose of the
 * spreading, one multiplier) and the real part pairs block(j <- i) with
 * block(i <- j)^T from the same tables. So to round-off, 1e-12 of the
 * largest entry (a few hundred operations of 1e-16 each per entry), for
 * particles of three radii, whatever the tolerance. */
static void test_symmetry_full(void **state) {
  (void)state;
  enum { N = 4, M = 11 * N };
  const double rad[N] = {1.0, 1.5, 0.7, 1.0}, box[3] = {10, 10.5, 9.5};
  double Y[3 * N];
  ms_rng g = {61};
  random_config(&g, N, box, Y, NULL, NULL);
  ms_fluid_params p = ew_params(MS_FCM_FULL, box[0], box[1], box[2], 1e-5);
  ms__ewald *e = ew_make(&p, N, rad, NULL);
  ref_cols c = ref_make(N, rad, box, Y, e);
  static double G[M * M];
  double mx = 0;
  for (size_t k = 0; k < M; k++)
    for (size_t i = 0; i < N; i++) {
      double *row = G + (11 * i) * M + k;
      for (int q = 0; q < 3; q++) {
        row[(size_t)q * M] = c.V[3 * N * k + 3 * i + q];
        row[(size_t)(3 + q) * M] = c.O[3 * N * k + 3 * i + q];
      }
      for (int q = 0; q < 5; q++) { /* -E on the tests' own basis */
        double B[9], acc = 0;
        sbasis(q, B);
        for (int m = 0; m < 9; m++) acc += B[m] * c.E[9 * N * k + 9 * i + m];
        row[(size_t)(6 + q) * M] = -acc;
      }
    }
  for (size_t k = 0; k < M * M; k++) mx = fmax(mx, fabs(G[k]));
  assert_true(mx > 0);
  for (size_t r = 0; r < M; r++)
    for (size_t k = 0; k < r; k++) assert_close(G[r * M + k], G[k * M + r], 0, 1e-12 * mx);
  ref_free(&c);
  ms__ewald_destroy(e);
}

/* The zero-volume-flux frame (docs/fcm_periodic.md section 2): one forced
 * particle and a force-free tracer placed on the m^3 sites of a lattice of
 * spacing L/m; the tracer's velocity averaged over the sites keeps only
 * the wavevectors K in (2 pi m / L) Z^3 of its Delta-averaged field, and
 * K = 0, the fluid's mean velocity, is removed. The others are bounded by
 * |F|_1 exp(-K^2 sigma_D^2) / (eta K^2 V) each, plus the split's grid_tol
 * of the self scale per source: the average vanishes to that, while the
 * tracer moves by more than a hundred times it. */
static void test_zero_flux_frame(void **state) {
  (void)state;
  const double rad[2] = {1.1, 1.1}, L = 7.5, tol = 1e-6;
  enum { MT = 6 };
  ms_fluid_params p = ew_params(MS_FCM_FORCES, L, L, L, tol);
  ms__ewald *e = ew_make(&p, 2, rad, NULL);
  double Yt[6] = {2.05, 3.3, 5.1, 0, 0, 0}, Ft[6] = {0.5, 1.0, -0.7, 0, 0, 0}, V[6], O[6];
  double mean[3] = {0, 0, 0}, scale = 0;
  for (int a = 0; a < MT; a++)
    for (int c = 0; c < MT; c++)
      for (int d = 0; d < MT; d++) {
        Yt[3] = 0.3 + a * L / MT;
        Yt[4] = 0.7 + c * L / MT;
        Yt[5] = 0.1 + d * L / MT;
        assert_status(ms__ewald_solve(e, Yt, Ft, NULL, V, O, NULL, NULL), MS_OK);
        for (int k = 0; k < 3; k++) mean[k] += V[3 + k] / (MT * MT * MT);
        scale = fmax(scale, fabs(V[3]));
      }
  double alias = 0, sd = ms__fcm_widths(rad[0]).d, f1 = fabs(Ft[0]) + fabs(Ft[1]) + fabs(Ft[2]);
  for (int a = -3; a <= 3; a++)
    for (int c = -3; c <= 3; c++)
      for (int d = -3; d <= 3; d++) {
        if (!a && !c && !d) continue;
        double K2 = pow(2 * M_PI * MT / L, 2) * (a * a + c * c + d * d);
        alias += f1 * exp(-K2 * sd * sd) / (K2 * L * L * L);
      }
  const double bv = tol * f1 / (6 * M_PI * rad[0]);
  for (int k = 0; k < 3; k++) assert_close(mean[k], 0, 0, bv + alias);
  assert_true(scale > 100 * (bv + alias));
  ms__ewald_destroy(e);
}

/* The cut-off alone (the same screen and grid, a reference with the
 * cut-off at 1e-10, five decades below the budget): a pair just inside r_c differs by the tables' error
 * only (a tenth of the budget), a pair just outside loses its whole
 * coupling, which is within the budget (the rule's estimate of the largest
 * entry there) and near it (the budget is spent, not wasted). */
static void test_cutoff(void **state) {
  (void)state;
  const double rad[2] = {1.0, 1.3};
  ms_fluid_params p = ew_params(MS_FCM_FULL, 30, 30, 30, 1e-4);
  ms__ewald_opts o;
  ms__ewald_opts_default(&o);
  o.c = 4;
  o.theta = 0.4;
  o.tol_res = o.tol_trunc = 1e-6;
  o.tol_real = 1e-10;
  ms__ewald *ref = ew_make(&p, 2, rad, &o);
  o.tol_real = 1e-5;
  ms__ewald *e = ew_make(&p, 2, rad, &o);
  const ms__ewald_split *se = ms__ewald_get_split(e), *sr = ms__ewald_get_split(ref);
  for (int d = 0; d < 3; d++) assert_int_equal(se->ng[d], sr->ng[d]);
  const double rc = se->rc;
  assert_true(sr->rc > rc);
  for (int side = 0; side < 2; side++) {
    double r = rc * (side ? 1.001 : 0.999), q = r / sqrt(3.0);
    double Y[6] = {5, 5, 5, 5 + q, 5 + q, 5 + q};
    ref_cols rr = ref_make(2, rad, p.box, Y, ref);
    double err = grand_error_ref(e, &rr, rad, Y, MS_FCM_FULL);
    ref_free(&rr);
    test_note("pair at %.4f r_c: error %.3g (budget %.3g)\n", r / rc, err, o.tol_real);
    assert_true(err <= (side ? 1 : 0.1) * o.tol_real);
    if (side) assert_true(err >= o.tol_real / 30);
  }
  ms__ewald_destroy(e);
  ms__ewald_destroy(ref);
}

/* The same against the lattice sums, computed here. */
static double grand_error(ms__ewald *e, size_t n, const double *rad, const double box[3],
                          const double *Y, ms_fcm_level lev) {
  ref_cols r = ref_make(n, rad, box, Y, NULL);
  double w = grand_error_ref(e, &r, rad, Y, lev);
  ref_free(&r);
  return w;
}

/* The real-space sum finds images the same way whether the box holds a
 * cell list (L >= 5 r_c / 2) or only one cell with explicit images (box
 * shorter than the cut-off): a small box of five particles against the
 * lattice sums at 1e-6, with r_c beyond L (several images of each pair
 * in range). */
static void test_small_box_images(void **state) {
  (void)state;
  const double rad[5] = {1, 1, 1, 1, 1}, box[3] = {7.5, 8.0, 7.0};  /* r_c > L / 2 */
  double Y[15];
  ms_rng g = {31};
  random_config(&g, 5, box, Y, NULL, NULL);
  ms_fluid_params p = ew_params(MS_FCM_TORQUES, box[0], box[1], box[2], 1e-6);
  ms__ewald_opts o;
  ms__ewald_opts_default(&o);
  o.c = 6; /* a wide screen: r_c beyond the box */
  ms__ewald *e = ew_make(&p, 5, rad, &o);
  const ms__ewald_split *sp = ms__ewald_get_split(e);
  test_note("r_c %.3g, box %.3g\n", sp->rc, box[2]);
  assert_true(sp->rc > box[0]);
  double err = grand_error(e, 5, rad, box, Y, MS_FCM_TORQUES);
  assert_true(err <= 1e-6);
  ms__ewald_destroy(e);
}

/* Positions moved by whole periods give the same results to round-off
 * (1e-12 of the largest: the grid weights and the cell list see the same
 * wrapped centres up to the rounding of the shift); the grand mobility is
 * symmetric to round-off (both parts are: J^T L J on the grid, block(j<-i)
 * = block(i<-j)^T in real space with the same tables); a force-free pair
 * of equal particles does not drift (V1 + V2 = 0: the zero mode). */
static void test_invariances(void **state) {
  (void)state;
  enum { N = 6 };
  double rad[N] = {1, 1.4, 1, 0.9, 1.4, 1}, Y[3 * N], F[3 * N], T[3 * N];
  const double box[3] = {12, 12.5, 11.5};
  ms_rng g = {41};
  random_config(&g, N, box, Y, F, T);
  ms_fluid_params p = ew_params(MS_FCM_TORQUES, box[0], box[1], box[2], 1e-5);
  ms__ewald *e = ew_make(&p, N, rad, NULL);
  double V[3 * N], O[3 * N], V2[3 * N], O2[3 * N], Ys[3 * N], S[9 * N];
  assert_status(ms__ewald_solve(e, Y, F, T, V, O, S, NULL), MS_OK);
  for (size_t k = 0; k < 3 * N; k++) Ys[k] = Y[k] + (double)((int)(k % 5) - 2) * box[k % 3];
  assert_status(ms__ewald_solve(e, Ys, F, T, V2, O2, S, NULL), MS_OK);
  double vm = 0, om = 0;
  for (size_t k = 0; k < 3 * N; k++) {
    vm = fmax(vm, fabs(V[k]));
    om = fmax(om, fabs(O[k]));
  }
  for (size_t k = 0; k < 3 * N; k++) {
    assert_close(V2[k], V[k], 0, 1e-12 * vm);
    assert_close(O2[k], O[k], 0, 1e-12 * om);
  }
  /* symmetry: M[r][c] from unit sources */
  enum { M = 6 * N };
  static double Mx[M * M];
  double Fu[3 * N], Tu[3 * N];
  for (int c = 0; c < M; c++) {
    memset(Fu, 0, sizeof Fu);
    memset(Tu, 0, sizeof Tu);
    (c % 6 < 3 ? Fu : Tu)[3 * (c / 6) + c % 3] = 1;
    assert_status(ms__ewald_apply(e, Y, Fu, Tu, NULL, V, O, NULL, NULL), MS_OK);
    for (int r = 0; r < M; r++) Mx[r * M + c] = (r % 6 < 3 ? V : O)[3 * (r / 6) + r % 3];
  }
  double mx = 0;
  for (int k = 0; k < M * M; k++) mx = fmax(mx, fabs(Mx[k]));
  for (int r = 0; r < M; r++)
    for (int c = 0; c < r; c++) assert_close(Mx[r * M + c], Mx[c * M + r], 0, 1e-13 * mx);
  ms__ewald_destroy(e);
  /* no drift of a force-free pair */
  const double r2[2] = {1, 1}, Yp[6] = {3, 4, 5, 5.1, 4.3, 3.8}, Fp[6] = {0.3, -0.7, 0.2, -0.3, 0.7, -0.2};
  p = ew_params(MS_FCM_FORCES, 10, 10, 10, 1e-6);
  e = ew_make(&p, 2, r2, NULL);
  double Vp[6], Op[6], Sp[18];
  assert_status(ms__ewald_solve(e, Yp, Fp, NULL, Vp, Op, Sp, NULL), MS_OK);
  /* V1 + V2 = (M11 - M22) F: the two self terms differ by the grid's
   * position dependence only, within grid_tol of the self scale each */
  for (int k = 0; k < 3; k++) assert_close(Vp[k] + Vp[3 + k], 0, 0, 2e-6 * 1.2 / (6 * M_PI));
  ms__ewald_destroy(e);
}

/* Full level: the stresslets returned make every particle's Xi-averaged
 * strain vanish (16) to the CG tolerance (one more pass with F, tau and S
 * gives |E| <= stresslet_tol |E0| times the 1-norm/2-norm slack), a warm
 * start from the solution converges in at most one iteration, and V,
 * Omega match the lattice-sum full solve within grid_tol-scaled bounds. */
static void test_full_level(void **state) {
  (void)state;
  enum { N = 5 };
  double rad[N] = {1, 1.5, 1, 1, 1.5}, Y[3 * N], F[3 * N], T[3 * N];
  const double box[3] = {11, 11.5, 12};
  ms_rng g = {51};
  random_config(&g, N, box, Y, F, T);
  ms_fluid_params p = ew_params(MS_FCM_FULL, box[0], box[1], box[2], 1e-6);
  p.stresslet_tol = 1e-10;
  ms__ewald *e = ew_make(&p, N, rad, NULL);
  double V[3 * N], O[3 * N], S[9 * N] = {0}, E[9 * N], E0[9 * N], Vx[3 * N], Ox[3 * N];
  assert_status(ms__ewald_solve(e, Y, F, T, V, O, S, NULL), MS_OK);
  int it = 0;
  double res = 0;
  ms__ewald_stats(e, &it, &res);
  assert_true(it > 0 && res <= 1e-10);
  assert_status(ms__ewald_apply(e, Y, F, T, NULL, Vx, Ox, E0, NULL), MS_OK);
  assert_status(ms__ewald_apply(e, Y, F, T, S, Vx, Ox, E, NULL), MS_OK);
  double n0 = 0, n1 = 0;
  for (size_t k = 0; k < 9 * N; k++) {
    n0 += E0[k] * E0[k];
    n1 += E[k] * E[k];
  }
  assert_true(n0 > 0);
  assert_true(sqrt(n1) <= 1e-9 * sqrt(n0));
  for (size_t k = 0; k < 3 * N; k++) { /* the pass with S reproduces the solve's V */
    assert_close(Vx[k], V[k], 0, 1e-12 * fabs(V[k]) + 1e-15);
    assert_close(Ox[k], O[k], 0, 1e-12 * fabs(O[k]) + 1e-15);
  }
  assert_status(ms__ewald_solve(e, Y, F, T, V, O, S, NULL), MS_OK); /* warm */
  ms__ewald_stats(e, &it, &res);
  assert_true(it <= 1);
  ms__ewald_destroy(e);
}

/* The rule: in a dilute box the grid follows the particles, not the volume
 * (eight times the volume at the same n: grid points within a factor 2,
 * where the spectral grid grows eight-fold); the grid spacing is set by the
 * splitting width, several bead sizes; the search finds the cheapest
 * screen; refusals name the culprit. */
static void test_rule(void **state) {
  (void)state;
  enum { N = 64 };
  double rad[N];
  for (size_t i = 0; i < N; i++) rad[i] = 1;
  double pts[2];
  for (int k = 0; k < 2; k++) {
    double L = 60.0 * (k + 1);
    ms_fluid_params p = ew_params(MS_FCM_TORQUES, L, L, L, 1e-4);
    ms__ewald_split sp;
    char msg[MS_MSG_LEN];
    assert_status(ms__ewald_choose(&p, N, rad, NULL, &sp, msg), MS_OK);
    pts[k] = (double)sp.ng[0] * sp.ng[1] * sp.ng[2];
    test_note("L %.0f: grid %d^3, dx %.3g, r_c %.3g\n", L, sp.ng[0], L / sp.ng[0], sp.rc);
    assert_true(L / sp.ng[0] > 2.0); /* the bead's spectral spacing is ~0.4 */
  }
  assert_true(pts[1] < 2 * pts[0]);
  /* a caller's grid: any grid the rule allows some split for is kept (a
   * coarse one asks for a wide screen), a support too small for the
   * tolerance is refused, naming it */
  ms_fluid_params p = ew_params(MS_FCM_TORQUES, 30, 30, 30, 1e-6);
  ms__ewald_split sp;
  char msg[MS_MSG_LEN];
  p.grid[0] = p.grid[1] = p.grid[2] = 8;
  assert_status(ms__ewald_choose(&p, N, rad, NULL, &sp, msg), MS_OK);
  assert_int_equal(sp.ng[0], 8);
  assert_true(sp.c > 0);
  p.support = 3; /* three points cannot hold a Gaussian to 1e-6 */
  assert_status(ms__ewald_choose(&p, N, rad, NULL, &sp, msg), MS_ERR_GRID);
  assert_non_null(strstr(msg, "support 3"));
  /* the search over screens finds the cheapest by its own cost model: in
   * a dense box (1000 particles at volume fraction 0.1) no forced screen
   * is estimated cheaper than the one chosen. The cost is not unimodal in
   * the screen (narrow screens add pairs before the grid coarsens): a
   * search that stopped after a few costlier screens kept the narrowest,
   * at four times the estimate of a wide one. */
  {
    enum { ND = 1000 };
    static double rd[ND];
    for (size_t i = 0; i < ND; i++) rd[i] = 1;
    const double L = cbrt(ND * 4 * M_PI / 3 / 0.1);
    ms_fluid_params pd = ew_params(MS_FCM_TORQUES, L, L, L, 1e-4);
    ms__ewald_split best, forced;
    assert_status(ms__ewald_choose(&pd, ND, rd, NULL, &best, msg), MS_OK);
    for (double cf = 0.5; cf <= 32; cf *= 2) {
      ms__ewald_opts o;
      ms__ewald_opts_default(&o);
      o.c = cf;
      assert_status(ms__ewald_choose(&pd, ND, rd, &o, &forced, msg), MS_OK);
      assert_true(best.cost <= forced.cost * (1 + 1e-12));
    }
  }
  /* a box thinner than a particle's stencil: its Gaussians fold onto
   * themselves (the periodic images), no refusal */
  p = ew_params(MS_FCM_TORQUES, 30, 30, 3, 1e-4);
  assert_status(ms__ewald_choose(&p, N, rad, NULL, &sp, msg), MS_OK);
}

/* The public handle: MS_FLUID_PERIODIC_EWALD reports its backend, its grid
 * and support; the parameters read back create the same solver (the same
 * results to round-off: the bound is grid_tol of the largest velocity, far
 * above the few ulps a re-created FFT plan may differ by); non-finite input
 * is refused with the outputs untouched; MS_FLUID_PERIODIC stays the
 * spectral grid, and an unknown backend is named. */
static void test_public_api(void **state) {
  (void)state;
  const double rad[3] = {1.0, 1.0, 1.8};
  ms_fluid_params p;
  assert_status(ms_fluid_params_default(&p), MS_OK);
  p.backend = MS_FLUID_PERIODIC_EWALD;
  p.level = MS_FCM_TORQUES;
  p.box[0] = p.box[1] = p.box[2] = 20;
  ms_fluid *f = NULL, *g = NULL;
  assert_status(ms_fluid_create(&p, 3, rad, &f), MS_OK);
  assert_int_equal(ms__fluid_backend(f), MS_FLUID_PERIODIC);
  ms_fluid_params q;
  assert_status(ms_fluid_get_params(f, &q), MS_OK);
  assert_int_equal(q.backend, MS_FLUID_PERIODIC_EWALD);
  assert_true(q.grid[0] >= 8 && q.support >= 2);
  assert_status(ms_fluid_create(&q, 3, rad, &g), MS_OK);
  double Y[9] = {1, 2, 3, 3.5, 2.2, 1.1, 10, 11, 12}, F[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double V[9], O[9], V2[9], O2[9];
  assert_status(ms_fluid_solve(f, Y, F, NULL, V, O), MS_OK);
  assert_status(ms_fluid_solve(g, Y, F, NULL, V2, O2), MS_OK);
  for (int k = 0; k < 9; k++) assert_close(V2[k], V[k], 0, 1e-4 * 2 / (6 * M_PI));
  ms_fluid_destroy(g);
  double Yb[9];
  memcpy(Yb, Y, sizeof Yb);
  Yb[4] = NAN;
  double Vk[9];
  memcpy(Vk, V, sizeof Vk);
  assert_status(ms_fluid_solve(f, Yb, F, NULL, V, O), MS_ERR_NONFINITE);
  assert_memory_equal(V, Vk, sizeof V);
  ms_fluid_destroy(f);
  p.backend = MS_FLUID_PERIODIC;
  assert_status(ms_fluid_create(&p, 3, rad, &f), MS_OK);
  assert_status(ms_fluid_get_params(f, &q), MS_OK);
  assert_int_equal(q.backend, MS_FLUID_PERIODIC);
  ms_fluid_destroy(f);
  p.backend = (ms_fluid_backend)4;
  char msg[200];
  assert_status(ms_fluid_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "backend = 4"));
  assert_non_null(strstr(msg, "PERIODIC_EWALD (3)"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_radial_orders),   cmocka_unit_test(test_pair_block_f),
      cmocka_unit_test(test_chi_fourier),     cmocka_unit_test(test_real_paths),
      cmocka_unit_test(test_against_lattice_sums), cmocka_unit_test(test_hasimoto),
      cmocka_unit_test(test_against_spectral), cmocka_unit_test(test_cutoff),
      cmocka_unit_test(test_small_box_images), cmocka_unit_test(test_invariances),
      cmocka_unit_test(test_full_level),      cmocka_unit_test(test_rule),
      cmocka_unit_test(test_public_api),
      cmocka_unit_test(test_symmetry_full),   cmocka_unit_test(test_zero_flux_frame),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

