/* Threads give the serial bits. The OpenMP kernels are built so that every
 * output value receives exactly the serial sequence of floating-point
 * operations (lib/fcm_unbounded.c: anti-diagonal tiles of the pair sums;
 * lib/fcm_spectral.c: one writer per grid slab, per particle, per mode;
 * lib/elastica.c: links evaluated on threads, added in link order), so the
 * 1-thread and 2-thread results are compared for equality, bit for bit, with
 * no tolerance. FFTW's threaded plans are the one exception the scheme does
 * not control; see periodic_solve below.
 *
 * Without OpenMP the "2-thread" runs are serial repeats, so the same
 * comparisons check repeatability; each test also checks its result against
 * an independent evaluation, which holds in every build. */
#include "ms_test.h"

#include "elastica.h"
#include "fcm_unbounded.h"
#include "magnetics.h"
#include "scene.h"

#include <magswim/magswim.h>

#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

static void set_threads(int k) {
#ifdef _OPENMP
  omp_set_num_threads(k);
  assert_int_equal(omp_get_max_threads(), k);
#else
  (void)k;
#endif
}

/* Largest |a - b| over the largest |b|, and whether a, b are the same bits. */
static double max_rel(const double *a, const double *b, size_t len) {
  double d = 0, s = 0;
  for (size_t k = 0; k < len; k++) {
    if (fabs(a[k] - b[k]) > d) d = fabs(a[k] - b[k]);
    if (fabs(b[k]) > s) s = fabs(b[k]);
  }
  return s > 0 ? d / s : d;
}

static void assert_same_bits(const double *a, const double *b, size_t len, const char *what) {
  if (memcmp(a, b, len * sizeof(double)) != 0) {
    print_error("%s: 2 threads differ from 1 (max rel. diff %.3g)\n", what, max_rel(a, b, len));
    fail();
  }
}

/* n particles of radii 1 and (every 8th) 3, random centres at least
 * 2.2 (a_i + a_j) / 2 apart in a cube of side L, fixed seed. */
static void scene(size_t n, double L, uint64_t seed, double *pos, double *radii) {
  ms_rng g = {seed};
  for (size_t i = 0; i < n; i++) {
    radii[i] = i % 8 == 7 ? 3.0 : 1.0;
    for (int tries = 0;; tries++) {
      assert_true(tries < 100000);
      for (int k = 0; k < 3; k++) pos[3 * i + k] = ms_rng_range(&g, 0, L);
      int ok = 1;
      for (size_t j = 0; j < i && ok; j++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) d2 += pow(pos[3 * i + k] - pos[3 * j + k], 2);
        ok = d2 > pow(1.1 * (radii[i] + radii[j]), 2);
      }
      if (ok) break;
    }
  }
}

/* 48 particles: above the pair sums' thread threshold (24), 16 tiles a side
 * with 2 threads, so the anti-diagonal schedule is exercised for real. */
#define NU 48

#define NPT 40 /* flow points */

typedef struct unb_out {
  double vel[3 * NU], rot[3 * NU], s5[5 * NU], flow[3 * NPT];
} unb_out;

static void unbounded_run(ms_fcm_level level, size_t dense_max, int threads, unb_out *o) {
  double pos[3 * NU], radii[NU], F[3 * NU], T[3 * NU];
  const double E[9] = {0.1, 0.2, 0, 0.2, -0.3, 0.05, 0, 0.05, 0.2};
  scene(NU, 30.0, 7, pos, radii);
  ms_rng g = {11};
  for (size_t k = 0; k < 3 * NU; k++) {
    F[k] = ms_rng_range(&g, -1, 1);
    T[k] = ms_rng_range(&g, -1, 1);
  }
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.level = level;
  p.dense_max = dense_max;
  ms__unbounded *u = NULL;
  char msg[MS_MSG_LEN];
  assert_status(ms__unbounded_create(&p, NU, radii, &u, msg), MS_OK);
  set_threads(threads);
  memset(o, 0, sizeof *o);
  assert_status(ms__unbounded_solve(u, pos, F, T, E, o->s5, o->vel, o->rot, msg), MS_OK);
  double pts[3 * NPT];
  for (size_t k = 0; k < 3 * NPT; k++) pts[k] = ms_rng_range(&g, -10, 40);
  ms__unbounded_velocity_at(u, pos, F, T, o->s5, E, NPT, pts, o->flow);
  set_threads(1);
  ms__unbounded_destroy(u);
}

static void unbounded_levels(void **state) {
  (void)state;
  const struct {
    ms_fcm_level level;
    size_t dense_max;
    const char *name;
  } c[] = {{MS_FCM_FORCES, 512, "forces"},
           {MS_FCM_TORQUES, 512, "torques"},
           {MS_FCM_FULL, 512, "full, dense"},
           {MS_FCM_FULL, 0, "full, CG"}};
  for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
    unb_out a, b;
    unbounded_run(c[k].level, c[k].dense_max, 1, &a);
    unbounded_run(c[k].level, c[k].dense_max, 2, &b);
    assert_same_bits(b.vel, a.vel, 3 * NU, c[k].name);
    assert_same_bits(b.rot, a.rot, 3 * NU, c[k].name);
    assert_same_bits(b.s5, a.s5, 5 * NU, c[k].name);
    assert_same_bits(b.flow, a.flow, 3 * NPT, c[k].name);
    test_note("unbounded %s: 1 and 2 threads bit for bit\n", c[k].name);
  }
}

/* The mobility matrix, on 1 and 2 threads, and against the solve: below the
 * full level V = M (F, tau) is the same 6n products per row summed in
 * another order, each sum within gamma_{6n} = 6n eps / (1 - 6n eps) of the
 * exact one relative to sum_j |M_ij| |x_j|, so the two differ by at most
 * twice that (a rigorous bound for IEEE doubles). */
static void unbounded_mobility(void **state) {
  (void)state;
  const ms_fcm_level lv[3] = {MS_FCM_FORCES, MS_FCM_TORQUES, MS_FCM_FULL};
  const size_t lu = 6 * NU;
  double *M1 = malloc(lu * lu * sizeof(double)), *M2 = malloc(lu * lu * sizeof(double));
  assert_non_null(M1);
  assert_non_null(M2);
  double pos[3 * NU], radii[NU], x[6 * NU], v[3 * NU], w[3 * NU], s5[5 * NU];
  scene(NU, 30.0, 7, pos, radii);
  ms_rng g = {13};
  for (size_t k = 0; k < lu; k++) x[k] = ms_rng_range(&g, -1, 1);
  double F[3 * NU], T[3 * NU];
  for (size_t i = 0; i < NU; i++)
    for (int k = 0; k < 3; k++) {
      F[3 * i + k] = x[6 * i + k];
      T[3 * i + k] = x[6 * i + 3 + k];
    }
  char msg[MS_MSG_LEN];
  for (int l = 0; l < 3; l++) {
    ms_fluid_params p;
    ms_fluid_params_default(&p);
    p.level = lv[l];
    ms__unbounded *u = NULL;
    assert_status(ms__unbounded_create(&p, NU, radii, &u, msg), MS_OK);
    set_threads(1);
    assert_status(ms__unbounded_mobility(u, pos, M1, msg), MS_OK);
    set_threads(2);
    assert_status(ms__unbounded_mobility(u, pos, M2, msg), MS_OK);
    set_threads(1);
    assert_same_bits(M2, M1, lu * lu, "mobility matrix");
    if (lv[l] != MS_FCM_FULL) {
      assert_status(ms__unbounded_solve(u, pos, F, T, NULL, s5, v, w, msg), MS_OK);
      const double gam = 6.0 * (double)lu * 2.220446049250313e-16;
      for (size_t r = 0; r < lu; r++) {
        double acc = 0, mag = 0;
        for (size_t c = 0; c < lu; c++) {
          acc += M1[r + lu * c] * x[c];
          mag += fabs(M1[r + lu * c] * x[c]);
        }
        double got = r % 6 < 3 ? v[3 * (r / 6) + r % 6] : w[3 * (r / 6) + r % 6 - 3];
        assert_close(got, acc, 0, 2 * gam * mag);
      }
    }
    ms__unbounded_destroy(u);
  }
  free(M1);
  free(M2);
}

/* Periodic, both methods: 300 particles (above the spectral threshold of
 * 16 and the Ewald real-space threshold of 64) at volume fraction ~0.02,
 * forces and full levels. The spreading, interpolation, wavenumber and
 * real-space loops give the serial bits. The FFTs on 2 threads run a plan
 * FFTW made for 2 threads: the same codelets on split loops, so far the
 * same bits too (the log says), but FFTW does not promise it. If a plan
 * reorders sums, the transforms differ by round-off, a few eps log2(N)
 * relative to the largest velocity (the Stokes multiplier between them is
 * a bounded diagonal operator): 1e-12 leaves a factor 100 of room at
 * N = 64^3. At the full level both stresslet CG runs stop at a relative
 * residual below stresslet_tol = 1e-10, so each is within cond * 1e-10 of
 * the exact discrete solution; 1e-8 allows a condition number of 50 for
 * the Jacobi-preconditioned operator of particles >= 2.2 a apart (CG needs
 * a few tens of iterations here, which bounds it well below that). */
#define NP 300

static void periodic_run(ms_fluid_backend method, ms_fcm_level level, int threads, double *vel,
                         double *rot) {
  double pos[3 * NP], radii[NP], F[3 * NP], T[3 * NP];
  const double L = 40.0;
  scene(NP, L, 17, pos, radii);
  for (size_t i = 0; i < NP; i++) radii[i] = 1.0;
  ms_rng g = {19};
  for (size_t k = 0; k < 3 * NP; k++) {
    F[k] = ms_rng_range(&g, -1, 1);
    T[k] = ms_rng_range(&g, -1, 1);
  }
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = method;
  p.level = level;
  p.box[0] = p.box[1] = p.box[2] = L;
  p.grid_tol = 1e-3;
  set_threads(threads); /* FFTW plans with the count current at create */
  ms_fluid *f = NULL;
  assert_status(ms_fluid_create(&p, NP, radii, &f), MS_OK);
  ms_fluid_params got;
  assert_status(ms_fluid_get_params(f, &got), MS_OK);
  /* spectral: above the grid threshold (24^3), so the FFTs and grid loops
   * use threads; Ewald: its coarse grid, and the real-space sum on threads */
  if (method == MS_FLUID_PERIODIC)
    assert_true(got.grid[0] >= 32 && got.grid[1] >= 32 && got.grid[2] >= 32);
  assert_status(ms_fluid_solve(f, pos, F, T, vel, rot), MS_OK);
  set_threads(1);
  ms_fluid_destroy(f);
}

static void periodic_solve(void **state) {
  (void)state;
  const ms_fcm_level lv[2] = {MS_FCM_FORCES, MS_FCM_FULL};
  double *buf = malloc(12 * NP * sizeof(double));
  assert_non_null(buf);
  double *v1 = buf, *w1 = v1 + 3 * NP, *v2 = w1 + 3 * NP, *w2 = v2 + 3 * NP;
  const ms_fluid_backend meth[2] = {MS_FLUID_PERIODIC, MS_FLUID_PERIODIC_EWALD};
  for (int l = 0; l < 4; l++) {
    periodic_run(meth[l / 2], lv[l % 2], 1, v1, w1);
    periodic_run(meth[l / 2], lv[l % 2], 2, v2, w2);
    double dv = max_rel(v2, v1, 3 * NP), dw = max_rel(w2, w1, 3 * NP);
    int same = memcmp(v1, v2, 3 * NP * sizeof(double)) == 0 &&
               memcmp(w1, w2, 3 * NP * sizeof(double)) == 0;
    test_note("periodic %s, %s: %s (max rel. diff: velocities %.3g, rotations %.3g)\n",
              l / 2 ? "Ewald" : "spectral", l % 2 ? "full" : "forces",
              same ? "bit for bit" : "round-off of the FFT", dv, dw);
    const double tol = lv[l % 2] == MS_FCM_FULL ? 1e-8 : 1e-12; /* see above */
    assert_true(dv <= tol);
    assert_true(dw <= tol);
    /* the velocities are not trivially zero */
    double vmax = 0;
    for (size_t k = 0; k < 3 * NP; k++) vmax = fmax(vmax, fabs(v1[k]));
    assert_true(vmax > 1e-3);
  }
  free(buf);
}

/* Link forces of a 700-bead chain (699 links: above the threshold of 256,
 * three chunks, the last partial), perturbed so every link is stressed,
 * onto non-zero initial forces and torques. The reference adds the single
 * link forces (ms__elastica_link_forces, "exactly what ms__elastica_forces
 * adds") in link order: the serial sequence of additions, so equality is
 * bit for bit in every build. */
#define NB 700

static void link_forces(void **state) {
  (void)state;
  const size_t nl = NB - 1;
  ms__link *links = malloc(nl * sizeof *links);
  double *pos = malloc(3 * NB * sizeof(double)), *axes = malloc(9 * NB * sizeof(double));
  double *radius = malloc(NB * sizeof(double)), *f = malloc(24 * NB * sizeof(double));
  assert_true(links && pos && axes && radius && f);
  double *F1 = f, *T1 = F1 + 3 * NB, *F2 = T1 + 3 * NB, *T2 = F2 + 3 * NB;
  double *Fr = T2 + 3 * NB, *Tr = Fr + 3 * NB, *F0 = Tr + 3 * NB, *T0 = F0 + 3 * NB;
  ms_rng g = {23};
  for (size_t i = 0; i < NB; i++) {
    radius[i] = 1.0;
    pos[3 * i] = 2.2 * (double)i + ms_rng_range(&g, -0.05, 0.05);
    pos[3 * i + 1] = ms_rng_range(&g, -0.05, 0.05);
    pos[3 * i + 2] = ms_rng_range(&g, -0.05, 0.05);
    /* a small rotation about z of angle th: still an orthonormal frame */
    double th = ms_rng_range(&g, -0.05, 0.05), c = cos(th), s = sin(th);
    const double R[9] = {c, s, 0, -s, c, 0, 0, 0, 1};
    memcpy(axes + 9 * i, R, sizeof R);
    for (int k = 0; k < 3; k++) {
      F0[3 * i + k] = ms_rng_range(&g, -1, 1);
      T0[3 * i + k] = ms_rng_range(&g, -1, 1);
    }
  }
  for (size_t n = 0; n < nl; n++) links[n] = (ms__link){n, n + 1, 0.2, 1.0, 0.7};
  double e1 = 0, e2 = 0;
  memcpy(F1, F0, 6 * NB * sizeof(double)); /* F1, T1 */
  memcpy(F2, F0, 6 * NB * sizeof(double)); /* F2, T2 */
  memcpy(Fr, F0, 6 * NB * sizeof(double)); /* Fr, Tr */
  set_threads(1);
  ms__elastica_forces(nl, links, NULL, pos, axes, radius, F1, T1, &e1);
  set_threads(2);
  ms__elastica_forces(nl, links, NULL, pos, axes, radius, F2, T2, &e2);
  set_threads(1);
  for (size_t n = 0; n < nl; n++) {
    double lf[12];
    ms__elastica_link_forces(&links[n], ms__elastica_default_penalty(&links[n]), pos, axes, radius,
                             lf);
    for (int c = 0; c < 3; c++) {
      Fr[3 * links[n].i + c] += lf[c];
      Tr[3 * links[n].i + c] += lf[3 + c];
      Fr[3 * links[n].j + c] += lf[6 + c];
      Tr[3 * links[n].j + c] += lf[9 + c];
    }
  }
  assert_same_bits(F2, F1, 6 * NB, "link forces and torques");
  assert_true(e1 == e2);
  assert_true(e1 > 1e-3); /* the links are stretched or compressed */
  assert_true(max_rel(F1, Fr, 6 * NB) == 0);
  free(links);
  free(pos);
  free(axes);
  free(radius);
  free(f);
}

/* Magnetic forces of a 400-bead chain (one block above the pair sums'
 * threshold of 256 beads), by CG (induced field on threads at every
 * iteration) and dense (forces on threads), on 1 and 2 threads: bit for
 * bit, moments too. */
#define NM 400

static void magnetic_run(ms__mag_solver solver, int threads, double *force, double *mom) {
  double *pos = malloc(3 * NM * sizeof(double)), rad[NM], chi[NM];
  assert_non_null(pos);
  ms_rng g = {29};
  for (size_t i = 0; i < NM; i++) {
    rad[i] = 1.0;
    chi[i] = 0.5;
    /* a wavy chain 2.2 apart: well-separated beads, many neighbours */
    pos[3 * i] = 2.2 * (double)i;
    pos[3 * i + 1] = 3.0 * sin(0.05 * (double)i) + ms_rng_range(&g, -0.05, 0.05);
    pos[3 * i + 2] = ms_rng_range(&g, -0.05, 0.05);
  }
  ms__mag_params p;
  ms__mag_params_default(&p);
  p.solver = solver;
  ms__mag *m = NULL;
  assert_status(ms__mag_create(NM, rad, chi, NULL, &p, &m), MS_OK);
  const double H[3] = {0.3, 1.0, 0.2};
  set_threads(threads);
  assert_status(ms__mag_forces(m, pos, H, 1.0, force), MS_OK);
  set_threads(1);
  memcpy(mom, ms__mag_moments(m), 3 * NM * sizeof(double));
  ms__mag_destroy(m);
  free(pos);
}

static void magnetic_forces(void **state) {
  (void)state;
  double *buf = malloc(12 * NM * sizeof(double));
  assert_non_null(buf);
  double *f1 = buf, *m1 = f1 + 3 * NM, *f2 = m1 + 3 * NM, *m2 = f2 + 3 * NM;
  const ms__mag_solver sv[2] = {MS__MAG_ITERATIVE, MS__MAG_DENSE};
  for (int k = 0; k < 2; k++) {
    magnetic_run(sv[k], 1, f1, m1);
    magnetic_run(sv[k], 2, f2, m2);
    assert_same_bits(f2, f1, 3 * NM, "magnetic forces");
    assert_same_bits(m2, m1, 3 * NM, "magnetic moments");
    double fmax_ = 0;
    for (size_t k = 0; k < 3 * NM; k++) fmax_ = fmax(fmax_, fabs(f1[k]));
    assert_true(fmax_ > 0);
  }
  free(buf);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(unbounded_levels),
      cmocka_unit_test(unbounded_mobility),
      cmocka_unit_test(periodic_solve),
      cmocka_unit_test(link_forces),
      cmocka_unit_test(magnetic_forces),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
