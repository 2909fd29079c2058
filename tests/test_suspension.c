/* The suspension example's analysis (examples/suspension_analysis.c,
 * suspension_scene.c) on configurations whose answers are known: order
 * parameters of aligned, antiparallel, planar and isotropic axes, the beat's
 * amplitude and phase from synthetic signals, phase locking, the placement;
 * then short runs of the whole program's loop (suspension_run.c): one
 * swimmer measured against the isolated one beside it, and a run of three
 * resumed from its checkpoint against the same run straight through. */
#include "ms_test.h"

#include "suspension.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Sums of n terms of size 1 carry a rounding error of about n eps; n is at
 * most 20000 here, so 1e-11 bounds it with room. */
#define SUM_TOL 1e-11

static void unit(double u[3]) {
  double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (int k = 0; k < 3; k++) u[k] /= n;
}

static void test_order_aligned_and_antiparallel(void **state) {
  (void)state;
  enum { N = 1000 };
  static double u[3 * N];
  double d[3] = {0.3, -0.5, 0.8};
  unit(d);
  for (size_t i = 0; i < N; i++) memcpy(u + 3 * i, d, sizeof d);
  susp_order o;
  susp_order_of(u, N, &o);
  assert_close(o.polar, 1, SUM_TOL, 0);
  assert_close(o.nematic, 1, SUM_TOL, 0);
  double c = fabs(o.director[0] * d[0] + o.director[1] * d[1] + o.director[2] * d[2]);
  assert_close(c, 1, SUM_TOL, 0);
  /* half of them reversed: no polar order, the same nematic order */
  for (size_t i = 0; i < N; i += 2)
    for (int k = 0; k < 3; k++) u[3 * i + k] = -d[k];
  susp_order_of(u, N, &o);
  assert_close(o.polar, 0, 0, SUM_TOL);
  assert_close(o.nematic, 1, SUM_TOL, 0);
}

/* Axes spread evenly round a circle in the yz plane: Q = diag(-1/2, 1/4,
 * 1/4) exactly, so S = 1/4 and there is no polar order. */
static void test_order_planar_circle(void **state) {
  (void)state;
  enum { N = 360 };
  static double u[3 * N];
  for (size_t i = 0; i < N; i++) {
    double a = 2 * M_PI * (double)i / N;
    u[3 * i] = 0;
    u[3 * i + 1] = cos(a);
    u[3 * i + 2] = sin(a);
  }
  susp_order o;
  susp_order_of(u, N, &o);
  assert_close(o.polar, 0, 0, SUM_TOL);
  assert_close(o.nematic, 0.25, SUM_TOL, 0);
}

/* n isotropic axes: each component of <u> has variance 1/(3n), so 3n P^2 is
 * chi-square with 3 degrees of freedom, above 48 (P > 4/sqrt(n)) with
 * probability below 1e-9. Q's entries have variances 1/(5n) (diagonal) and
 * 3/(20n) (off-diagonal), so E |Q|_F^2 = 3/(2n), and the largest
 * eigenvalue of a traceless symmetric 3 x 3 matrix is at most
 * sqrt(2/3) |Q|_F: its rms is below 1/sqrt(n), and 5/sqrt(n) is five rms.
 * Within a cone of half-angle s, cos theta is uniform on [cos s, 1]: the
 * mean axis has length (1 + cos s)/2, with standard error
 * (1 - cos s)/sqrt(12 n); the bound is five of them. */
static void test_order_random_samples(void **state) {
  (void)state;
  enum { N = 20000 };
  static double u[3 * N];
  const double axis[3] = {-1, 0, 0};
  susp_rng r = {42};
  for (size_t i = 0; i < N; i++) susp_random_direction(&r, axis, M_PI, u + 3 * i);
  for (size_t i = 0; i < N; i++) /* unit vectors */
    assert_close(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] + u[3 * i + 2] * u[3 * i + 2],
                 1, 1e-14, 0);
  susp_order o;
  susp_order_of(u, N, &o);
  test_note("isotropic: polar %.4f, nematic %.4f (n = %d)\n", o.polar, o.nematic, N);
  assert_true(o.polar < 4 / sqrt(N));
  assert_true(o.nematic < 5 / sqrt(N));
  const double s = M_PI / 3;
  for (size_t i = 0; i < N; i++) {
    susp_random_direction(&r, axis, s, u + 3 * i);
    assert_true(-u[3 * i] >= cos(s) - 1e-15); /* inside the cone */
  }
  susp_order_of(u, N, &o);
  assert_close(-o.mean[0], (1 + cos(s)) / 2, 0, 5 * (1 - cos(s)) / sqrt(12.0 * N));
  assert_close(o.mean[1], 0, 0, 5 / sqrt((double)N));
  /* spread 0: every axis is the cone's axis */
  susp_random_direction(&r, axis, 0, u);
  assert_close(u[0], -1, 0, 1e-15);
}

/* A rotated diag(3, 1, -2), a double eigenvalue and a multiple of I: the
 * eigenvalues to rounding (the entries are of size 3; 1e-13 leaves a
 * factor of about 100 over eps for the acos near a double root). */
static void test_sym3_eigenvalues(void **state) {
  (void)state;
  const double c = cos(0.7), s = sin(0.7), c2 = cos(-1.1), s2 = sin(-1.1);
  const double R1[9] = {c, -s, 0, s, c, 0, 0, 0, 1}, R2[9] = {1, 0, 0, 0, c2, -s2, 0, s2, c2};
  double R[9] = {0}, A[9] = {0}, lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++) R[3 * i + j] += R1[3 * i + k] * R2[3 * k + j];
  const double cases[3][3] = {{3, 1, -2}, {2, 2, -1}, {1.5, 1.5, 1.5}};
  for (int t = 0; t < 3; t++) {
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        A[3 * i + j] = 0;
        for (int k = 0; k < 3; k++) A[3 * i + j] += R[3 * i + k] * cases[t][k] * R[3 * j + k];
      }
    susp_sym3_eigenvalues(A, lam);
    for (int k = 0; k < 3; k++) assert_close(lam[k], cases[t][k], 0, 1e-13 * 3);
  }
}

/* With K equally spaced samples over one period, harmonic m of a signal
 * lands on the first one only when m = +-1 (mod K): a constant and
 * harmonics 2 and 3 leave c(x) exact with K = 16, to rounding of K terms. */
static void test_beat_planar(void **state) {
  (void)state;
  enum { K = 16 };
  const double omega = 2.5, T = 2 * M_PI / omega, A = 0.6, phi = -2.2, t0 = 7 * T;
  double t[K], dp[K], dq[K];
  for (int k = 0; k < K; k++) {
    t[k] = t0 + k * (T / K);
    double w = omega * t[k];
    dp[k] = A * cos(w + phi) + 31.0 + 0.3 * A * cos(2 * w + 1) + 0.1 * A * sin(3 * w);
    dq[k] = 5.0 * sin(w); /* out of the beat plane: ignored in the planar field */
  }
  double amp, ph;
  susp_beat(MS_FIELD_PLANAR, dp, dq, t, K, omega, &amp, &ph);
  assert_close(amp, A, 1e-13, 0);
  assert_close(susp_wrap_angle(ph - phi), 0, 0, 1e-13);
  /* the same signal delayed by tau, x(t - tau): the same amplitude, the
   * phase behind by omega tau (a swimmer beating late by tau) */
  const double tau = 0.37 * T;
  for (int k = 0; k < K; k++) {
    double w = omega * (t[k] - tau);
    dp[k] = A * cos(w + phi) + 31.0 + 0.3 * A * cos(2 * w + 1) + 0.1 * A * sin(3 * w);
  }
  double amp2, ph2;
  susp_beat(MS_FIELD_PLANAR, dp, dq, t, K, omega, &amp2, &ph2);
  assert_close(amp2, amp, 1e-13, 0);
  assert_close(susp_wrap_angle(ph2 - ph + omega * tau), 0, 0, 1e-13);
}

/* A free end circling the axis in the sense of the field (26), with a
 * counter-rotating part and an offset that the harmonic at +omega does not
 * see. */
static void test_beat_rotating(void **state) {
  (void)state;
  enum { K = 12 };
  const double omega = 1, T = 2 * M_PI, A = 0.4, phi = 1.3, t0 = 3 * T;
  double t[K], dp[K], dq[K];
  for (int k = 0; k < K; k++) {
    t[k] = t0 + k * (T / K);
    double w = omega * t[k];
    dp[k] = A * cos(w + phi) + 0.2 * cos(-w + 0.5) + 2;
    dq[k] = A * sin(w + phi) + 0.2 * sin(-w + 0.5) - 1;
  }
  double amp, ph;
  susp_beat(MS_FIELD_ROTATING, dp, dq, t, K, omega, &amp, &ph);
  assert_close(amp, A, 1e-13, 0);
  assert_close(susp_wrap_angle(ph - phi), 0, 0, 1e-13);
}

static void test_wrap_angle(void **state) {
  (void)state;
  assert_close(susp_wrap_angle(3 * M_PI), M_PI, 0, 1e-15);
  assert_close(susp_wrap_angle(-M_PI), M_PI, 0, 1e-15);
  assert_close(susp_wrap_angle(-0.5 - 6 * M_PI), -0.5, 0, 1e-14);
  assert_close(susp_wrap_angle(0.25), 0.25, 0, 0);
}

/* Equal phases lock fully; phases evenly round the circle give
 * sum_{i != j} cos = |sum e^{i phi}|^2 - n = -n, so <cos> = -1/(n - 1);
 * neighbours on a line with phases k delta give cos delta; the minimum
 * image makes two swimmers near opposite faces of a box neighbours. */
static void test_phase_lock(void **state) {
  (void)state;
  enum { N = 10 };
  double phi[N], x[3 * N] = {0}, nb, all;
  size_t pairs;
  for (int i = 0; i < N; i++) {
    phi[i] = 0.7;
    x[3 * i] = i;
  }
  susp_phase_lock(phi, x, N, 1.5, 0, &nb, &pairs, &all);
  assert_int_equal(pairs, N - 1);
  assert_close(nb, 1, 1e-15, 0);
  assert_close(all, 1, 1e-15, 0);
  for (int i = 0; i < N; i++) phi[i] = 2 * M_PI * i / N;
  susp_phase_lock(phi, x, N, 1.5, 0, &nb, &pairs, &all);
  assert_close(all, -1.0 / (N - 1), 0, 1e-14);
  assert_close(nb, cos(2 * M_PI / N), 1e-14, 0);
  susp_phase_lock(phi, x, N, 0.5, 0, &nb, &pairs, &all);
  assert_int_equal(pairs, 0);
  assert_true(isnan(nb));
  double two[6] = {0.1, 0, 0, 9.9, 0, 0}, ph2[2] = {0, 0};
  susp_phase_lock(ph2, two, 2, 0.5, 10, &nb, &pairs, &all);
  assert_int_equal(pairs, 1);
  susp_phase_lock(ph2, two, 2, 0.5, 0, &nb, &pairs, &all);
  assert_int_equal(pairs, 0);
}

/* Points turned rigidly about the x axis through their centroid by theta,
 * and moved as a whole: the turn is theta to rounding (sums of 20 terms of
 * size 1), at a small and a large angle and in both senses; a spreading
 * about the centroid is none (r x d = 0 point by point); points on the
 * axis have none to measure. */
static void test_swirl(void **state) {
  (void)state;
  enum { N = 20 };
  double x0[3 * N], x1[3 * N];
  susp_rng r = {5};
  for (int i = 0; i < 3 * N; i++) x0[i] = 4 * susp_rng_uniform(&r) - 2;
  double c[3] = {0, 0, 0};
  for (int i = 0; i < N; i++)
    for (int a = 0; a < 3; a++) c[a] += x0[3 * i + a] / N;
  const double angles[] = {0.01, 2.5, -1.0}, shift[3] = {0.3, -7, 11};
  for (int t = 0; t < 3; t++) {
    const double co = cos(angles[t]), si = sin(angles[t]);
    for (int i = 0; i < N; i++) {
      double y = x0[3 * i + 1] - c[1], z = x0[3 * i + 2] - c[2];
      x1[3 * i] = x0[3 * i] + shift[0];
      x1[3 * i + 1] = c[1] + co * y - si * z + shift[1];
      x1[3 * i + 2] = c[2] + si * y + co * z + shift[2];
    }
    assert_close(susp_swirl(x0, x1, N), angles[t], 0, 1e-13);
  }
  /* a spreading about the centroid (the cloud growing by 30 %) is no turn */
  for (int i = 0; i < N; i++)
    for (int a = 0; a < 3; a++) x1[3 * i + a] = c[a] + 1.3 * (x0[3 * i + a] - c[a]);
  assert_close(susp_swirl(x0, x1, N), 0, 0, 1e-14);
  for (int i = 0; i < N; i++) x0[3 * i + 1] = x0[3 * i + 2] = x1[3 * i + 1] = x1[3 * i + 2] = 0;
  assert_true(isnan(susp_swirl(x0, x1, N)));
}

static void test_stats(void **state) {
  (void)state;
  const double v[4] = {1, 2, 3, 6};
  double m, s, lo, hi;
  susp_stats(v, 4, &m, &s, &lo, &hi);
  assert_close(m, 3, 1e-15, 0);
  assert_close(s, sqrt(3.5), 1e-15, 0); /* (4 + 1 + 0 + 9) / 4 */
  assert_close(lo, 1, 0, 0);
  assert_close(hi, 6, 0, 0);
}

/* The paper's swimmer as the placement sees it: 15 beads 2.2a apart, the
 * sphere (R = 6) 7.2a beyond the last, measured from the midpoint. */
enum { NP = 16 };
static void template_swimmer(double along[NP], double radii[NP], double *L) {
  const double D = 14 * 2.2 + 7.2; /* free end to sphere centre */
  for (int k = 0; k < NP - 1; k++) {
    along[k] = D / 2 - 2.2 * k;
    radii[k] = 1;
  }
  along[NP - 1] = -D / 2;
  radii[NP - 1] = 6;
  *L = 15 * 2.2 - 0.2;
}

static void swimmer_positions(const double *along, const double m[3], const double b[3],
                              double *pos) {
  for (int k = 0; k < NP; k++)
    for (int a = 0; a < 3; a++) pos[3 * k + a] = m[a] + along[k] * b[a];
}

/* The gap between swimmers i and j (paths p, midpoints mid) at sample q. */
static double gap_at(const susp_paths *p, const double *mid, size_t i, size_t j, size_t q,
                     double box) {
  static double pos[2 * 3 * NP];
  for (int w = 0; w < 2; w++) {
    size_t sw = w ? j : i;
    const double *x = p->x + 3 * NP * (p->nsamp * sw + q);
    for (int k = 0; k < NP; k++)
      for (int a = 0; a < 3; a++) pos[3 * (NP * w + k) + a] = mid[3 * sw + a] + x[3 * k + a];
  }
  return susp_min_gap(pos, 2, NP, p->radii, 1e9, box); /* reach 1e9: every pair examined */
}

/* Straight swimmers: every one inside the region, its axis within the
 * cone, and apart by the gap; the same seed gives the same scene; an
 * impossible density is refused with a message that says what to change. */
static void test_place(void **state) {
  (void)state;
  enum { S = 40 };
  double along[NP], radii[NP], L, axis[3 * S], axis2[3 * S], mid[3 * S], mid2[3 * S];
  static double x[3 * NP * S];
  template_swimmer(along, radii, &L);
  char msg[256];
  for (int region = 0; region < 2; region++) {
    susp_layout l = {.n = S, .density = 0.3, .region = (susp_region)region,
                     .spread = 0.3, .gap = 3, .seed = 7, .periodic = region == SUSP_BOX};
    susp_draw_axes(&l, axis);
    for (int i = 0; i < S; i++) susp_straight_path(NP, along, axis + 3 * i, x + 3 * NP * i);
    const susp_paths p = {1, NP, x, radii};
    assert_int_equal(susp_place(&l, L, &p, mid, msg, sizeof msg), 0);
    const double size = susp_region_size(&l) * L, box = l.periodic ? size : 0;
    for (int i = 0; i < S; i++) {
      const double *m = mid + 3 * i;
      if (region == SUSP_SPHERE)
        assert_true(sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) <= size);
      else
        for (int a = 0; a < 3; a++) assert_true(fabs(m[a]) <= size / 2);
      assert_true(-axis[3 * i] >= cos(l.spread) - 1e-15);
      for (int j = 0; j < i; j++) assert_true(gap_at(&p, mid, i, j, 0, box) >= l.gap);
    }
    susp_draw_axes(&l, axis2);
    assert_memory_equal(axis, axis2, sizeof axis);
    assert_int_equal(susp_place(&l, L, &p, mid2, msg, sizeof msg), 0);
    assert_memory_equal(mid, mid2, sizeof mid);
    l.seed = 8;
    assert_int_equal(susp_place(&l, L, &p, mid2, msg, sizeof msg), 0);
    assert_true(memcmp(mid, mid2, sizeof mid) != 0);
  }
  /* 40 swimmers of about 0.03 L^3 each cannot fit in 4 L^3 */
  susp_layout dense = {.n = S, .density = 10, .gap = 3, .seed = 1};
  const susp_paths p = {1, NP, x, radii};
  assert_int_equal(susp_place(&dense, L, &p, mid, msg, sizeof msg), -1);
  assert_non_null(strstr(msg, "--density"));
  /* nor can a periodic box narrower than one swimmer hold it */
  susp_layout tiny = {.n = 1, .density = 20, .region = SUSP_BOX, .gap = 2, .periodic = 1};
  assert_int_equal(susp_place(&tiny, L, &p, mid, msg, sizeof msg), -1);
  assert_non_null(strstr(msg, "box"));
}

/* Paths of two samples, straight along -x and then turned to -y about the
 * midpoint (a beat's two extremes, much exaggerated): the placement keeps
 * the gap at both samples, where the first sample alone leaves pairs that
 * touch at the second. */
static void test_place_along_paths(void **state) {
  (void)state;
  enum { S = 30 };
  double along[NP], radii[NP], L, mid[3 * S];
  static double x2[2 * 3 * NP * S], x1[3 * NP * S];
  template_swimmer(along, radii, &L);
  const double bx[3] = {-1, 0, 0}, by[3] = {0, -1, 0};
  for (int i = 0; i < S; i++) {
    susp_straight_path(NP, along, bx, x2 + 3 * NP * 2 * i);
    susp_straight_path(NP, along, by, x2 + 3 * NP * (2 * i + 1));
    susp_straight_path(NP, along, bx, x1 + 3 * NP * i);
  }
  const susp_paths both = {2, NP, x2, radii}, first = {1, NP, x1, radii};
  susp_layout l = {.n = S, .density = 0.3, .region = SUSP_SPHERE, .gap = 2, .seed = 3};
  char msg[256];
  assert_int_equal(susp_place(&l, L, &both, mid, msg, sizeof msg), 0);
  for (int i = 0; i < S; i++)
    for (int j = 0; j < i; j++) {
      assert_true(gap_at(&both, mid, i, j, 0, 0) >= l.gap);
      assert_true(gap_at(&both, mid, i, j, 1, 0) >= l.gap);
    }
  assert_int_equal(susp_place(&l, L, &first, mid, msg, sizeof msg), 0);
  double worst = INFINITY;
  for (int i = 0; i < S; i++)
    for (int j = 0; j < i; j++) worst = fmin(worst, gap_at(&both, mid, i, j, 1, 0));
  test_note("first sample only: smallest gap at the second %.2f a\n", worst);
  assert_true(worst < l.gap);
}

/* Two swimmers side by side along -x at sphere-sphere distance h = 20: the
 * spheres (R = 6) are the closest particles, h - 2R apart, also in a
 * periodic box wide enough; in a box of side 30 the nearer image is 10
 * away, where the spheres overlap (a negative gap). */
static void test_min_gap(void **state) {
  (void)state;
  double along[NP], radii[NP], L, pos[2 * 3 * NP];
  template_swimmer(along, radii, &L);
  const double b[3] = {-1, 0, 0}, m0[3] = {0, 0, 0}, m1[3] = {0, 20, 0};
  swimmer_positions(along, m0, b, pos);
  swimmer_positions(along, m1, b, pos + 3 * NP);
  assert_close(susp_min_gap(pos, 2, NP, radii, along[0], 0), 20 - 12, 1e-14, 0);
  assert_close(susp_min_gap(pos, 2, NP, radii, along[0], 60), 20 - 12, 1e-14, 0);
  assert_close(susp_min_gap(pos, 2, NP, radii, along[0], 30), 10 - 12, 1e-14, 0);
}

/* The placement judges contacts at its samples of the lone motion
 * (susp_check_times); in between, a particle stays near where it was if
 * no particle moves more than half the default gap (1a) between two
 * samples: two particles each closing less than 1a cannot close a gap of
 * 2a. Both fields, the straight start's fold and a later period, at the
 * forces level (the cheapest; the other levels beat alike to a few per
 * cent, docs/choosing.md). */
static void test_check_samples_resolve_the_motion(void **state) {
  (void)state;
  susp_options o;
  char a0[] = "suspension";
  char *argv[] = {a0, NULL};
  assert_int_equal(susp_parse(1, argv, &o), EX_CLI_RUN);
  const double gap = o.layout.gap;
  for (int f = 0; f < 2; f++) {
    ms_dimensionless d;
    ms_dimensionless_default(&d);
    ms_swimmer_params sp;
    ms_field_params fp;
    ms_field_params_default(&fp);
    fp.kind = f ? MS_FIELD_ROTATING : MS_FIELD_PLANAR;
    assert_int_equal(ms_dimensionless_to_params(&d, &sp, &fp), MS_OK);
    ms_field *field = NULL;
    assert_int_equal(ms_field_create(&fp, &field), MS_OK);
    ms_fluid_params qp;
    ms_fluid_params_default(&qp);
    qp.level = MS_FCM_FORCES;
    ms_stepper_params tp;
    ms_stepper_params_default(&tp);
    const size_t np = (size_t)sp.n_beads + 1, n = susp_check_samples(o.check_periods);
    double *times = malloc(n * sizeof(double)), *x = malloc(3 * np * n * sizeof(double));
    double *along = malloc(np * sizeof(double));
    assert_non_null(times);
    assert_non_null(x);
    assert_non_null(along);
    susp_check_times(ms_field_period(field), o.check_periods, times);
    assert_close(times[n - 1], o.check_periods * ms_field_period(field), 1e-15, 0);
    /* the template as the program takes it: a placed straight swimmer */
    ms_swimmer *sw = NULL;
    assert_int_equal(ms_swimmer_create(&sp, &sw), MS_OK);
    const double origin[3] = {0, 0, 0}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    assert_int_equal(ms_swimmer_place(sw, origin, id), MS_OK);
    ms_swimmer_get_positions(sw, x, 3 * np);
    ms_swimmer_destroy(sw);
    for (size_t k = 0; k < np; k++) along[k] = -(x[3 * k] - 0.5 * (x[0] + x[3 * (np - 1)]));
    const double axis[3] = {-1, 0, 0};
    assert_int_equal(susp_lone_paths(&sp, field, &qp, &tp, along, axis, 1, 1, times, n, 1, x),
                     0);
    double worst = 0;
    for (size_t q = 1; q < n; q++)
      for (size_t k = 0; k < np; k++) {
        const double *a = x + 3 * (np * (q - 1) + k), *b = x + 3 * (np * q + k);
        worst = fmax(worst, sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                 (b[2] - a[2]) * (b[2] - a[2])));
      }
    test_note("%s field: largest move between placement samples %.3f a\n",
              f ? "rotating" : "planar", worst / sp.bead_radius);
    assert_true(worst < gap / 2 * sp.bead_radius);
    free(times);
    free(x);
    free(along);
    ms_field_destroy(field);
  }
}

/* ---- runs of the whole loop ---- */

typedef struct rundir {
  char dir[64], prefix[96];
} rundir;

static int setup(void **state) {
  rundir *r = calloc(1, sizeof *r);
  if (!r) return -1;
  snprintf(r->dir, sizeof r->dir, "/tmp/ms_susp_XXXXXX");
  if (!mkdtemp(r->dir)) return -1;
  *state = r;
  return 0;
}

static int teardown(void **state) {
  rundir *r = *state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", r->dir);
  int rc = system(cmd);
  free(r);
  return rc == 0 ? 0 : -1;
}

static void quick_options(susp_options *o, const char *prefix, size_t n, int periods) {
  char a0[] = "suspension";
  char *argv[] = {a0, NULL};
  assert_int_equal(susp_parse(1, argv, o), EX_CLI_RUN);
  o->c.level = MS_FCM_FORCES; /* the cheapest level: the loop is under test */
  o->layout.n = n;
  o->periods = periods;
  o->frames = 2;
  o->check_periods = 1;
  o->out = prefix;
  o->plot = 0;
  o->quiet = 1;
}

static size_t count_lines(const char *path, const char *start) {
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  char line[8192];
  size_t n = 0;
  while (fgets(line, sizeof line, f))
    if (strncmp(line, start, strlen(start)) == 0) n++;
  fclose(f);
  return n;
}

/* One swimmer along -x is the isolated swimmer moved elsewhere: the same
 * speed, beat amplitude and phase. The two runs differ only by the rounding
 * of the translated positions, which the adaptive controller may turn into
 * other steps; each run's U then carries its time error, 3.5e-4 relative
 * at tol = 3e-5 (docs/choosing.md), and the beat its like: 1e-3 bounds the
 * difference of two such runs. */
static void test_one_swimmer_is_the_isolated_one(void **state) {
  rundir *r = *state;
  snprintf(r->prefix, sizeof r->prefix, "%s/one", r->dir);
  susp_options o;
  quick_options(&o, r->prefix, 1, 2);
  o.layout.spread = 0;
  susp_summary s;
  assert_int_equal(susp_run(&o, &s), 0);
  assert_int_equal(s.periods, 2);
  assert_close(s.polar0, 1, 1e-15, 0);
  assert_close(s.nematic0, 1, 1e-15, 0);
  test_note("one swimmer: U %.9f, isolated %.9f, beat ratio %.9f, dphi %.3g\n", s.U_mean, s.U_iso,
            s.beat_ratio_mean, s.dphi_rms);
  assert_close(s.U_mean, s.U_iso, 1e-3, 0);
  assert_close(s.beat_ratio_mean, 1, 1e-3, 0);
  assert_true(s.dphi_rms < 1e-3);
  assert_true(s.U_iso > 0); /* towards the free end */
  /* The isolated swimmer against the library's one-swimmer run of the
   * other examples (ex_sim, swim's): the same swimmer, field and stepper,
   * only the steps differ (the suspension lands on 16 sample times a
   * period). Each U is then within its time error of the converged one,
   * 3.5e-4 relative at the forces level and tol = 3e-5 (docs/choosing.md),
   * so 1e-3 bounds their difference. The suspension measures along the
   * mean axis, -x to second order in its wobble: no more than rounding. */
  ex_sim one;
  assert_int_equal(ex_sim_create(&o.c, &one), MS_OK);
  one.quiet = 1;
  double U1 = 0;
  for (int p = 0; p < 2; p++) assert_int_equal(ex_sim_period(&one, &U1), MS_OK);
  ex_sim_destroy(&one);
  test_note("one-swimmer run: U %.9f\n", U1);
  assert_close(s.U_iso, U1, 1e-3, 0);
  char csv[160], xyz[160];
  snprintf(csv, sizeof csv, "%s.csv", r->prefix);
  snprintf(xyz, sizeof xyz, "%s.xyz", r->prefix);
  assert_int_equal(count_lines(csv, ""), 4);      /* header, the start, two periods */
  assert_int_equal(count_lines(xyz, "16"), 5);    /* frames at 0, T/2, ..., 2T */
}

/* The text of a CSV without its last column (the CPU seconds). */
static void csv_without_cpu(const char *path, char *buf, size_t len) {
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  char line[8192];
  size_t n = 0;
  while (fgets(line, sizeof line, f)) {
    char *c = strrchr(line, ',');
    assert_non_null(c);
    *c = '\0';
    n += (size_t)snprintf(buf + n, len - n, "%s\n", line);
    assert_true(n < len);
  }
  fclose(f);
}

/* Three swimmers: the run through two periods, and the same run stopped
 * after one with its checkpoints and resumed, write the same CSV (the
 * checkpoints restore the whole integrator state: bit for bit). The
 * swimmers' figures are those of a swimmer: it swims forward at a speed of
 * the isolated one's order, its order parameters are order parameters. */
static void test_resume_is_the_straight_run(void **state) {
  rundir *r = *state;
  char a[128], b[128], ca[160], cb[160];
  snprintf(a, sizeof a, "%s/straight", r->dir);
  snprintf(b, sizeof b, "%s/resumed", r->dir);
  susp_options o;
  susp_summary s;
  quick_options(&o, a, 3, 2);
  o.layout.density = 0.2;
  assert_int_equal(susp_run(&o, &s), 0);
  assert_true(s.U_mean > 0.5 * s.U_iso && s.U_mean < 1.5 * s.U_iso);
  assert_true(s.polar <= 1 + 1e-15 && s.nematic <= 1 + 1e-15 && s.polar > 0.9);
  assert_true(s.lock_all <= 1 + 1e-15 && s.lock_all >= -1);
  assert_true(s.min_gap > 0);
  o.out = b;
  o.periods = 1;
  o.checkpoint = 1;
  char traj[160], traj_from[160];
  snprintf(traj, sizeof traj, "%s/named.xyz", r->dir);
  snprintf(traj_from, sizeof traj_from, "%s/named_from1.xyz", r->dir);
  o.trajectory = traj;
  assert_int_equal(susp_run(&o, &s), 0);
  o.periods = 2;
  o.resume = 1;
  assert_int_equal(susp_run(&o, &s), 0);
  assert_int_equal(s.periods, 2);
  /* --trajectory names the file; the resumed run's goes beside it. Frames
   * of 3 swimmers of 16 particles start with the line "48". */
  assert_int_equal(count_lines(traj, "48"), 3);      /* 0, T/2, T */
  assert_int_equal(count_lines(traj_from, "48"), 3); /* T (its start), 3T/2, 2T */
  static char ta[16384], tb[16384];
  snprintf(ca, sizeof ca, "%s.csv", a);
  snprintf(cb, sizeof cb, "%s.csv", b);
  csv_without_cpu(ca, ta, sizeof ta);
  csv_without_cpu(cb, tb, sizeof tb);
  assert_string_equal(ta, tb);
  /* a resume without checkpoints says which file is missing */
  char c[128];
  snprintf(c, sizeof c, "%s/none", r->dir);
  o.out = c;
  assert_int_equal(susp_run(&o, &s), 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_order_aligned_and_antiparallel),
      cmocka_unit_test(test_order_planar_circle),
      cmocka_unit_test(test_order_random_samples),
      cmocka_unit_test(test_sym3_eigenvalues),
      cmocka_unit_test(test_beat_planar),
      cmocka_unit_test(test_beat_rotating),
      cmocka_unit_test(test_wrap_angle),
      cmocka_unit_test(test_phase_lock),
      cmocka_unit_test(test_stats),
      cmocka_unit_test(test_swirl),
      cmocka_unit_test(test_place),
      cmocka_unit_test(test_place_along_paths),
      cmocka_unit_test(test_min_gap),
      cmocka_unit_test(test_check_samples_resolve_the_motion),
      cmocka_unit_test_setup_teardown(test_one_swimmer_is_the_isolated_one, setup, teardown),
      cmocka_unit_test_setup_teardown(test_resume_is_the_straight_run, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
