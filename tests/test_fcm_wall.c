/* The no-slip wall z = 0 (lib/fcm_wall.c, MS_FLUID_WALL): the image system
 * against its defining properties (no slip on the wall, a Stokes flow,
 * reciprocity), a sphere's self-mobilities against the method-of-
 * reflections series, the rotation-translation coupling, the unbounded
 * limit, symmetry and positive definiteness over random configurations, a
 * force-free swimmer far from the wall, and the stepper stopping a particle
 * at the wall. */
#include "ms_test.h"

#include "fcm_kernels.h"
#include "fcm_wall.h"
#include "fluid_internal.h"
#include "lapack.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

static ms_fluid *make(ms_fluid_backend b, ms_fcm_level level, size_t n, const double *radii,
                      double eta) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = b;
  p.level = level;
  p.viscosity = eta;
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, n, radii, &f), MS_OK);
  return f;
}

static double max_abs(const double *v, size_t m) {
  double b = 0.0;
  for (size_t k = 0; k < m; k++)
    if (fabs(v[k]) > b) b = fabs(v[k]);
  return b;
}

/* Blake's image of a point force and of a point torque cancels the free
 * Stokeslet and rotlet on z = 0: an identity of the closed forms, so
 * round-off (terms of size 1/(8 pi eta r), 1e-14 of it). */
static void test_no_slip_point(void **state) {
  (void)state;
  const double eta = 0.73, y[3] = {1.1, 0.4, 1.7};
  const double xs[3][3] = {{0.3, -0.7, 0.0}, {-2.9, 4.4, 0.0}, {1.1, 0.4, 0.0}};
  for (int p = 0; p < 3; p++) {
    const double *x = xs[p];
    double B[36], r[3] = {x[0] - y[0], x[1] - y[1], x[2] - y[2]};
    ms__wall_image_block(x, 0.0, y, 0.0, eta, B);
    const double rn = ms__norm3(r), c = 1.0 / (8 * M_PI * eta);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        double S = c * ((i == j) / rn + r[i] * r[j] / (rn * rn * rn));
        double R = 0.0; /* rotlet u = tau x r / (8 pi eta r^3) */
        for (int k = 0; k < 3; k++) R += (double)((i - j) * (j - k) * (k - i)) / 2 * r[k];
        R *= c / (rn * rn * rn);
        assert_close(B[6 * i + j], -S, 0, 1e-14 * c / rn);
        assert_close(B[6 * i + 3 + j], -R, 0, 1e-14 * c / (rn * rn));
      }
  }
}

/* The same through the fluid handle: the FCM flow of forces and torques on
 * particles at least 4 radii up vanishes on the wall. The direct flow is
 * the Gaussian-smoothed Stokeslet, whose difference from the Faxen form
 * the images use is erfc(r sqrt(pi/2) / a) ~ 1e-12 at r = 4a: 1e-9 of the
 * flow scale F / (8 pi eta h) leaves a margin. */
static void test_no_slip_fluid(void **state) {
  (void)state;
  const double radii[3] = {1.0, 0.8, 2.3}, eta = 1.7;
  const double pos[9] = {0.0, 0.0, 4.0, 2.5, 0.3, 5.1, -1.0, 3.5, 9.4};
  const double F[9] = {0.3, -1.2, 0.7, 1.0, 0.4, -0.2, -0.6, 0.5, 0.9};
  const double T[9] = {0.2, 0.1, -0.4, -0.3, 0.6, 0.2, 1.5, -0.8, 0.4};
  for (int lev = MS_FCM_FORCES; lev <= MS_FCM_TORQUES; lev++) {
    ms_fluid *f = make(MS_FLUID_WALL, (ms_fcm_level)lev, 3, radii, eta);
    double V[9], O[9], pts[12] = {0.1, 0.2, 0.0, 3.0, -1.0, 0.0, -2.0, 4.0, 0.0, 7.0, 7.0, 0.0};
    double u[12];
    assert_status(ms_fluid_solve(f, pos, F, T, V, O), MS_OK);
    assert_status(ms_fluid_velocity_at(f, 4, pts, u), MS_OK);
    assert_close(max_abs(u, 12), 0.0, 0, 1e-9 * max_abs(F, 9) / (8 * M_PI * eta * 4.0));
    /* and there is no fluid below the wall */
    pts[2] = -0.1;
    assert_status(ms_fluid_velocity_at(f, 1, pts, u), MS_ERR_INVALID);
    ms_fluid_destroy(f);
  }
}

/* The image velocity is a Stokes flow in the receiver's position
 * (divergence free), the rotation rate from a force is half its vorticity,
 * and the receiver's Faxen term is (a^2 / 2 pi) times its Laplacian.
 * Central differences of step e at a distance d ~ 3 from the image:
 * truncation ~ (e/d)^2 of the first derivatives (1e-11 at e = 1e-5),
 * round-off ~ 1e-16 / e of the entries (1e-11); the Laplacian with
 * e = 1e-3: truncation (e/d)^2 ~ 1e-7, round-off 1e-16 / e^2 ~ 1e-10. */
static void test_stokes_flow(void **state) {
  (void)state;
  const double x0[3] = {0.4, 0.3, 1.2}, y[3] = {-1.0, 2.0, 3.1}, ay = 0.7, a = 1.3;
  double B[36], Bp[36], Bm[36], g[3][3][3];
  ms__wall_image_block(x0, 0.0, y, ay, 1.0, B);
  const double scale = max_abs(B, 9), e = 1e-5;
  for (int k = 0; k < 3; k++) {
    double xp[3] = {x0[0], x0[1], x0[2]}, xm[3] = {x0[0], x0[1], x0[2]};
    xp[k] += e;
    xm[k] -= e;
    ms__wall_image_block(xp, 0.0, y, ay, 1.0, Bp);
    ms__wall_image_block(xm, 0.0, y, ay, 1.0, Bm);
    for (int n = 0; n < 3; n++)
      for (int l = 0; l < 3; l++) g[k][n][l] = (Bp[6 * n + l] - Bm[6 * n + l]) / (2 * e);
  }
  for (int l = 0; l < 3; l++) {
    assert_close(g[0][0][l] + g[1][1][l] + g[2][2][l], 0.0, 0, 1e-9 * scale);
    const double curl[3] = {g[1][2][l] - g[2][1][l], g[2][0][l] - g[0][2][l],
                            g[0][1][l] - g[1][0][l]};
    for (int i = 0; i < 3; i++) assert_close(B[6 * (3 + i) + l], 0.5 * curl[i], 0, 1e-9 * scale);
  }
  double Ba[36], lap[9] = {0};
  ms__wall_image_block(x0, a, y, ay, 1.0, Ba);
  const double E = 1e-3;
  for (int k = 0; k < 3; k++)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      double xs[3] = {x0[0], x0[1], x0[2]};
      xs[k] += sgn * E;
      ms__wall_image_block(xs, 0.0, y, ay, 1.0, Bp);
      for (int n = 0; n < 3; n++)
        for (int l = 0; l < 3; l++) lap[3 * n + l] += Bp[6 * n + l] - B[6 * n + l];
    }
  for (int n = 0; n < 3; n++)
    for (int l = 0; l < 3; l++)
      assert_close(Ba[6 * n + l], B[6 * n + l] + a * a / (2 * M_PI) * lap[3 * n + l] / (E * E), 0,
                   1e-6 * scale);
}

/* Reciprocity: the image of x <- y is that of y <- x transposed, radii
 * exchanged. V <- tau is computed as the source curl, Omega <- F as the
 * receiver curl: two different closed forms of the same entries, equal to
 * round-off of the block's largest entry. */
static void test_reciprocity(void **state) {
  (void)state;
  const double p[3] = {0.2, 0.1, 1.9}, q[3] = {-1.0, 2.0, 3.1}, a = 1.3, b = 0.7;
  double B[36], Bt[36];
  ms__wall_image_block(p, a, q, b, 1.0, B);
  ms__wall_image_block(q, b, p, a, 1.0, Bt);
  const double s = max_abs(B, 36);
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) assert_close(B[6 * i + j], Bt[6 * j + i], 0, 1e-14 * s);
  ms__wall_image_block(p, a, p, a, 1.0, B); /* the self term is symmetric */
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) assert_close(B[6 * i + j], B[6 * j + i], 0, 1e-14 * s);
}

/* One sphere (a = 2.385) at height h, through the fluid handle: velocity and
 * rotation per unit force / torque in units of the unbounded self terms. */
static void one_sphere(ms_fcm_level lev, double a, double h, double V[6][6]) {
  const double eta = 0.9;
  ms_fluid *f = make(MS_FLUID_WALL, lev, 1, &a, eta);
  const double pos[3] = {1.5, -0.5, h};
  for (int c = 0; c < 6; c++) {
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, v[3], o[3];
    if (c < 3) F[c] = 1.0;
    else T[c - 3] = 1.0;
    assert_status(ms_fluid_solve(f, pos, F, T, v, o), MS_OK);
    for (int r = 0; r < 3; r++) {
      V[r][c] = v[r];
      V[3 + r][c] = o[r];
    }
  }
  ms_fluid_destroy(f);
  /* scale rows and columns by the square roots of the self terms */
  const double st = 6 * M_PI * eta * a, sr = 8 * M_PI * eta * a * a * a;
  for (int r = 0; r < 6; r++)
    for (int c = 0; c < 6; c++) V[r][c] *= sqrt((r < 3 ? st : sr) * (c < 3 ? st : sr));
}

/* The self-mobilities against the method-of-reflections series of a rigid
 * sphere (e = a/h):
 *   parallel      1 - 9/16 e + 1/8 e^3 - 45/256 e^4 - 1/16 e^5
 *   perpendicular 1 - 9/8 e + 1/2 e^3 - 57/100 e^4 + 1/5 e^5
 *   rotation      1 - 5/16 e^3 (axis parallel), 1 - 1/8 e^3 (normal).
 * The model keeps the images of the Stokeslet seen through the envelope's
 * Faxen form (1 + a^2/(2 pi) lap) on both sides: exactly
 *   parallel 1 - 9/16 e + 3/(8 pi) e^3 - 9/(16 pi^2) e^5,
 *   perpendicular 1 - 9/8 e + 3/(2 pi) e^3 - 9/(8 pi^2) e^5,
 * and the rotlet's images exactly as the series (FCM's rotlet is the point
 * rotlet outside its envelope). So: the closed forms to round-off at every
 * height, and against the series where it holds (h/a >= 3) within its
 * first difference, the e^3 coefficient 1/8 (1 - 3/pi) (or 1/2 (1 - 3/pi))
 * plus the e^4 and e^5 terms the model does not keep. */
static void test_self_series(void **state) {
  (void)state;
  const double a = 2.385;
  const double hs[] = {1.0, 1.3, 2.0, 3.0, 4.0, 6.0, 10.0, 30.0};
  for (size_t k = 0; k < sizeof hs / sizeof hs[0]; k++) {
    double V[6][6];
    one_sphere(MS_FCM_TORQUES, a, hs[k] * a, V);
    const double e = 1.0 / hs[k], e3 = e * e * e, e4 = e3 * e, e5 = e4 * e;
    const double par = 1 - 9.0 / 16 * e + 3 / (8 * M_PI) * e3 - 9 / (16 * M_PI * M_PI) * e5;
    const double perp = 1 - 9.0 / 8 * e + 3 / (2 * M_PI) * e3 - 9 / (8 * M_PI * M_PI) * e5;
    assert_close(V[0][0], par, 1e-13, 0);
    assert_close(V[1][1], par, 1e-13, 0);
    assert_close(V[2][2], perp, 1e-13, 0);
    assert_close(V[3][3], 1 - 5.0 / 16 * e3, 1e-13, 0);
    assert_close(V[4][4], 1 - 5.0 / 16 * e3, 1e-13, 0);
    assert_close(V[5][5], 1 - 1.0 / 8 * e3, 1e-13, 0);
    if (hs[k] >= 3.0) {
      const double spar = 1 - 9.0 / 16 * e + 1.0 / 8 * e3 - 45.0 / 256 * e4 - 1.0 / 16 * e5;
      const double sperp = 1 - 9.0 / 8 * e + 1.0 / 2 * e3 - 57.0 / 100 * e4 + 1.0 / 5 * e5;
      const double c3 = 1 - 3 / M_PI;
      assert_close(V[0][0], spar, 0, 1.0 / 8 * c3 * e3 + 45.0 / 256 * e4 + 1.0 / 16 * e5);
      assert_close(V[2][2], sperp, 0, 1.0 / 2 * c3 * e3 + 57.0 / 100 * e4 + 1.0 / 5 * e5);
    }
    /* FORCES keeps the translation and the self rotation, not V <- tau */
    double W[6][6];
    one_sphere(MS_FCM_FORCES, a, hs[k] * a, W);
    assert_close(W[0][0], par, 1e-13, 0);
    assert_close(W[3][3], 1 - 5.0 / 16 * e3, 1e-13, 0);
    assert_close(W[0][4], 0.0, 0, 1e-15);
    assert_close(W[4][0], V[4][0], 1e-13, 0);
  }
}

/* A force along the wall turns the sphere as if it rolled on the wall
 * (Omega_y > 0 for F_x > 0, wall below): the wall holds the near side
 * back. In the model the coupling is the Faxen term of the image vorticity,
 * Omega_y 6 pi eta a^2 / F_x = 9/(32 pi) (a/h)^4 exactly (the rigid
 * sphere's far field has 3/32 for the envelope's 3/pi: the same a^2/6 for
 * a^2/(2 pi)). Reciprocity gives the same V_x from tau_y, and by symmetry a
 * normal force or a torque about the normal turns or moves nothing else. */
static void test_rotation_translation(void **state) {
  (void)state;
  const double a = 1.7;
  double prev = 0.0;
  for (double h = 1.0; h <= 16.0; h *= 2) {
    double V[6][6];
    one_sphere(MS_FCM_TORQUES, a, h * a, V);
    /* V is scaled by sqrt(6 pi eta a * 8 pi eta a^3): back to 6 pi eta a^2 Omega / F */
    const double k = sqrt(6.0 / 8.0);
    const double oyx = V[4][0] * k, want = 9 / (32 * M_PI) / (h * h * h * h);
    assert_true(oyx > 0);
    assert_close(oyx, want, 1e-12, 0);
    assert_close(V[3][1] * k, -want, 1e-12, 0);
    /* reciprocity through two different closed forms: the coupling is (a/h)^3
     * below the image terms it is summed from, so round-off grows as h^3 */
    assert_close(V[0][4], V[4][0], 1e-15 * h * h * h, 0);
    if (prev > 0) assert_close(prev / oyx, 16.0, 1e-10, 0); /* h^-4 */
    prev = oyx;
    for (int r = 3; r < 6; r++) assert_close(V[r][2], 0.0, 0, 1e-15);
    for (int r = 0; r < 3; r++) assert_close(V[r][5], 0.0, 0, 1e-15);
  }
}

/* Random configurations above the wall, n particles of radii in [0.6, 1.4]
 * and a sphere of 4.23 (the swimmer's), none touching another nor closer
 * to the wall than its radius. */
static void random_config(ms_rng *r, size_t n, double *radii, double *pos, double spread) {
  for (size_t i = 0; i < n; i++) {
    radii[i] = i + 1 == n ? 4.23 : ms_rng_range(r, 0.6, 1.4);
    for (int tries = 0;; tries++) {
      assert_true(tries < 100000);
      double *x = pos + 3 * i;
      x[0] = ms_rng_range(r, 0, spread);
      x[1] = ms_rng_range(r, 0, spread);
      x[2] = radii[i] * (ms_rng_uniform(r) < 0.5 ? 1.0 : ms_rng_range(r, 1.0, 3.0));
      int ok = 1;
      for (size_t j = 0; j < i && ok; j++) {
        double d[3] = {x[0] - pos[3 * j], x[1] - pos[3 * j + 1], x[2] - pos[3 * j + 2]};
        ok = ms__norm3(d) >= radii[i] + radii[j];
      }
      if (ok) break;
    }
  }
}

/* Symmetric to round-off and positive definite (Cholesky succeeds) at
 * TORQUES; at FORCES the V <- F block is. Half the particles sit exactly
 * one radius up, the closest the model allows. */
static void test_spd_random(void **state) {
  (void)state;
  enum { N = 10, LU = 6 * N };
  ms_rng r = {0x9e3779b97f4a7c15ULL};
  double radii[N], pos[3 * N];
  double *M = malloc(sizeof(double) * LU * LU), *C = malloc(sizeof(double) * LU * LU);
  assert_non_null(M);
  assert_non_null(C);
  for (int t = 0; t < 60; t++) {
    random_config(&r, N, radii, pos, t % 2 ? 8.0 : 14.0);
    for (int lev = MS_FCM_FORCES; lev <= MS_FCM_TORQUES; lev++) {
      ms_fluid *f = make(MS_FLUID_WALL, (ms_fcm_level)lev, N, radii, 1.0);
      assert_status(ms__fluid_mobility_matrix(f, pos, M), MS_OK);
      ms_fluid_destroy(f);
      /* scaled by the self terms, so that beads and sphere weigh alike */
      int m = lev == MS_FCM_TORQUES ? LU : 3 * N;
      for (int c = 0; c < m; c++)
        for (int q = 0; q < m; q++) {
          int rc = lev == MS_FCM_TORQUES ? c : 6 * (c / 3) + c % 3;
          int rq = lev == MS_FCM_TORQUES ? q : 6 * (q / 3) + q % 3;
          double sc = rc % 6 < 3 ? 6 * M_PI * radii[rc / 6] : 8 * M_PI * pow(radii[rc / 6], 3);
          double sq = rq % 6 < 3 ? 6 * M_PI * radii[rq / 6] : 8 * M_PI * pow(radii[rq / 6], 3);
          C[q + m * c] = M[rq + LU * rc] * sqrt(sc * sq);
        }
      for (int c = 0; c < m; c++)
        for (int q = 0; q < c; q++) assert_close(C[q + m * c], C[c + m * q], 0, 1e-14);
      int info = 0;
      dpotrf_("L", &m, C, &m, &info);
      if (info != 0) test_note("configuration %d, level %d: Cholesky info %d\n", t, lev, info);
      assert_int_equal(info, 0);
    }
  }
  free(M);
  free(C);
}

/* The unbounded mobility is recovered as the wall recedes: the images'
 * leading term, the image Stokeslet, is 3/4 of the self term times a/h
 * (parallel: 9/16, normal 9/8), so the difference falls like 1/h. */
static void test_unbounded_limit(void **state) {
  (void)state;
  enum { N = 5, LU = 6 * N };
  const double radii[N] = {1.0, 1.0, 1.0, 1.0, 2.5};
  double pos[3 * N], Mw[LU * LU], Mu[LU * LU], prev = 0.0;
  ms_fluid *w = make(MS_FLUID_WALL, MS_FCM_TORQUES, N, radii, 1.0);
  ms_fluid *u = make(MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, N, radii, 1.0);
  for (double H = 100.0; H <= 1600.0; H *= 2) {
    for (int i = 0; i < N; i++) {
      pos[3 * i] = 2.3 * i;
      pos[3 * i + 1] = 0.4 * i;
      pos[3 * i + 2] = H + 0.7 * i;
    }
    assert_status(ms__fluid_mobility_matrix(w, pos, Mw), MS_OK);
    assert_status(ms__fluid_mobility_matrix(u, pos, Mu), MS_OK);
    double d = 0.0;
    for (int k = 0; k < LU * LU; k++)
      if (fabs(Mw[k] - Mu[k]) > d) d = fabs(Mw[k] - Mu[k]);
    const double self = 1 / (6 * M_PI * 1.0); /* the beads' translational self term */
    assert_true(d <= 9.0 / 8 * self * radii[N - 1] / H);
    if (prev > 0) assert_close(prev / d, 2.0, 0.05, 0); /* 1/h, up to O(L/h) */
    prev = d;
  }
  ms_fluid_destroy(w);
  ms_fluid_destroy(u);
}

/* A force-free, torque-free swimmer far from the wall: a pusher-like force
 * pair +-F on two beads 6 apart (and no torque) is a force dipole, whose
 * image flow falls like its stresslet's, 1/(2h)^2: the velocities with the
 * wall differ from the unbounded ones by O(h^-2) (the ratio of the changes
 * at h and 2h is 4 up to O(1/h)), and the self-propulsion speed, the
 * difference of the two beads' velocities, is unchanged to that order. */
static void test_force_free_far(void **state) {
  (void)state;
  enum { N = 4 };
  const double radii[N] = {1.0, 1.0, 1.0, 1.0};
  const double F[3 * N] = {1.0, 0.2, 0.1, 0, 0, 0, 0, 0, 0, -1.0, -0.2, -0.1};
  const double T[3 * N] = {0};
  double prev = 0.0;
  for (double H = 200.0; H <= 1600.0; H *= 2) {
    double pos[3 * N];
    for (int i = 0; i < N; i++) {
      pos[3 * i] = 2.0 * i;
      pos[3 * i + 1] = 0.1 * i;
      pos[3 * i + 2] = H;
    }
    double vw[3 * N], ow[3 * N], vu[3 * N], ou[3 * N];
    ms_fluid *w = make(MS_FLUID_WALL, MS_FCM_TORQUES, N, radii, 1.0);
    ms_fluid *u = make(MS_FLUID_UNBOUNDED, MS_FCM_TORQUES, N, radii, 1.0);
    assert_status(ms_fluid_solve(w, pos, F, T, vw, ow), MS_OK);
    assert_status(ms_fluid_solve(u, pos, F, T, vu, ou), MS_OK);
    ms_fluid_destroy(w);
    ms_fluid_destroy(u);
    double d = 0.0;
    for (int k = 0; k < 3 * N; k++) d = fmax(d, fabs(vw[k] - vu[k]));
    /* a dipole of strength |F| 6: image velocities ~ 6 |F| / (8 pi (2H)^2) */
    assert_true(d <= 6.0 * 1.03 / (8 * M_PI * H * H));
    if (prev > 0) assert_close(prev / d, 4.0, 0.05, 0);
    prev = d;
  }
}

/* A steady field of strength *H0 tilted 37 degrees from the horizontal: the
 * chain, behind the sphere along -x, turns its free end down. */
static ms_status tilted_field(double t, double H[3], void *user) {
  (void)t;
  const double H0 = *(const double *)user;
  H[0] = 0.8 * H0;
  H[1] = 0.0;
  H[2] = 0.6 * H0;
  return MS_OK;
}

/* The stepper keeps every particle at least its radius above the wall: a
 * level swimmer two radii up turns to a field tilted towards the wall, so
 * one of its ends goes down; the step that would take a particle closer to
 * the wall than its radius is refused with MS_ERR_OVERLAP naming it, and
 * the state stays the last good one bit for bit. A start through the wall
 * is refused at creation. */
static void test_stepper_stops_at_wall(void **state) {
  (void)state;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = 5;
  d.Mn = 10;
  d.Sp = 3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  assert_status(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
  sp.sphere_radius = 2.0;
  double H0 = fp.H0;
  fp.kind = MS_FIELD_CALLBACK;
  fp.callback = tilted_field;
  fp.user = &H0;
  ms_swimmer *sw = NULL;
  ms_field *field = NULL;
  ms_fluid *fl = NULL;
  ms_stepper *st = NULL;
  assert_status(ms_swimmer_create(&sp, &sw), MS_OK);
  const double frame[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, c[3] = {0, 0, 2.0 * sp.sphere_radius};
  assert_status(ms_swimmer_place(sw, c, frame), MS_OK);
  assert_status(ms_field_create(&fp, &field), MS_OK);
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.backend = MS_FLUID_WALL;
  qp.level = MS_FCM_TORQUES;
  assert_status(ms_fluid_create_for_swimmers(&qp, &sw, 1, &fl), MS_OK);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  const size_t np = ms_swimmer_n_particles(sw);
  double *p0 = malloc(3 * np * sizeof(double)), *p1 = malloc(3 * np * sizeof(double));
  assert_non_null(p0);
  assert_non_null(p1);
  assert_status(ms_stepper_create(&tp, &sw, 1, field, fl, &st), MS_OK);
  ms_status rc = MS_OK;
  for (int k = 0; k < 5000 && rc == MS_OK; k++) {
    assert_status(ms_swimmer_get_positions(sw, p0, 3 * np), MS_OK);
    rc = ms_stepper_step(st);
  }
  assert_status(rc, MS_ERR_OVERLAP);
  assert_non_null(strstr(ms_stepper_last_error(st), "wall"));
  assert_status(ms_swimmer_get_positions(sw, p1, 3 * np), MS_OK);
  assert_memory_equal(p0, p1, 3 * np * sizeof(double));
  for (size_t i = 0; i + 1 < np; i++) assert_true(p1[3 * i + 2] >= sp.bead_radius);
  assert_true(p1[3 * (np - 1) + 2] >= sp.sphere_radius);
  test_note("stopped at t = %.4g: %s\n", ms_stepper_time(st), ms_stepper_last_error(st));
  ms_stepper_destroy(st);
  st = (ms_stepper *)p0;
  const double below[3] = {0, 0, 1.0}; /* the sphere (radius 2) through the wall */
  assert_status(ms_swimmer_place(sw, below, frame), MS_OK);
  assert_status(ms_stepper_create(&tp, &sw, 1, field, fl, &st), MS_ERR_OVERLAP);
  assert_null(st);
  free(p0);
  free(p1);
  ms_fluid_destroy(fl);
  ms_field_destroy(field);
  ms_swimmer_destroy(sw);
}

/* What the wall refuses: the full level, particles closer to the wall than
 * their radius, an imposed strain. */
static void test_refusals(void **state) {
  (void)state;
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_WALL; /* the default level is FULL */
  char msg[200];
  assert_status(ms_fluid_params_check(&p, msg, sizeof msg), MS_ERR_INVALID);
  assert_non_null(strstr(msg, "full level"));
  const double radii[2] = {1.0, 2.0}, pos[6] = {0, 0, 3.0, 5.0, 0, 1.9}, F[6] = {1, 0, 0, 0, 0, 1};
  double v[6], o[6], M[144];
  ms_fluid *f = make(MS_FLUID_WALL, MS_FCM_TORQUES, 2, radii, 1.0);
  assert_status(ms_fluid_solve(f, pos, F, NULL, v, o), MS_ERR_OVERLAP);
  assert_non_null(strstr(ms_fluid_last_error(f), "particle 1"));
  assert_status(ms__fluid_mobility_matrix(f, pos, M), MS_ERR_OVERLAP);
  const double E[9] = {0, 1, 0, 1, 0, 0, 0, 0, 0}, ok[6] = {0, 0, 3.0, 5.0, 0, 2.0};
  assert_status(ms_fluid_solve(f, ok, F, NULL, v, o), MS_OK); /* exactly one radius up */
  assert_status(ms__fluid_solve_strain(f, ok, F, NULL, E, v, o), MS_ERR_STATE);
  ms_fluid_destroy(f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_no_slip_point),       cmocka_unit_test(test_no_slip_fluid),
      cmocka_unit_test(test_stokes_flow),         cmocka_unit_test(test_reciprocity),
      cmocka_unit_test(test_self_series),         cmocka_unit_test(test_rotation_translation),
      cmocka_unit_test(test_spd_random),          cmocka_unit_test(test_unbounded_limit),
      cmocka_unit_test(test_force_free_far),      cmocka_unit_test(test_stepper_stops_at_wall),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
