/* Speed-up of the OpenMP kernels: each figure is timed with 1 and with 2
 * threads (omp_set_num_threads) in this one process, alternating in short
 * windows, fastest window of each (wall time, CLOCK_MONOTONIC): other work
 * on a shared machine only lengthens windows. Scenes:
 *  - two default swimmers side by side 20a apart (full level, implicit
 *    stepper with default parameters): seconds per step, and the bare
 *    ms_fluid_solve and mobility matrix of their 32 particles;
 *  - one swimmer (16 particles): the same solve, which stays serial (the
 *    threads start from 24 particles), so its ratio should be 1;
 *  - 1e4 particles a = 1 in a periodic box at volume fraction 0.1 (random,
 *    non-overlapping, fixed seed), forces + torques: seconds per solve.
 * Also the largest difference between the 1- and 2-thread results relative
 * to the largest value (the kernels are built to give the serial bits, so 0
 * is expected; see tests/test_parallel.c). Output: `key = value` lines.
 * Usage: bench_parallel [repeats] (default 3: 10 x repeats blocks of 10
 * steps, 5 x repeats windows of 0.02 s per solve, repeats periodic solves
 * per thread count). Run with OPENBLAS_NUM_THREADS=1 (set here
 * too): OpenBLAS's threads would fight OpenMP's for the cores. */
#include "fluid_internal.h"
#include "clock.h"
#include "options.h"

#include <magswim/magswim.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

void openblas_set_num_threads(int num_threads);

static void threads(int k) {
#ifdef _OPENMP
  omp_set_num_threads(k);
#else
  (void)k;
#endif
}

static double max_rel(const double *a, const double *b, size_t len) {
  double d = 0, s = 0;
  for (size_t k = 0; k < len; k++) {
    d = fmax(d, fabs(a[k] - b[k]));
    s = fmax(s, fabs(b[k]));
  }
  return s > 0 ? d / s : d;
}

/* ---- Two swimmers: N implicit steps after W warm-up steps. ---- */
typedef struct pair_scene {
  ms_swimmer *sw[2];
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
} pair_scene;

static void pair_destroy(pair_scene *p) {
  ms_stepper_destroy(p->st);
  ms_fluid_destroy(p->fluid);
  ms_field_destroy(p->field);
  ms_swimmer_destroy(p->sw[0]);
  ms_swimmer_destroy(p->sw[1]);
}

static int pair_create(pair_scene *p) {
  *p = (pair_scene){{NULL, NULL}, NULL, NULL, NULL};
  ms_dimensionless d;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_dimensionless_default(&d);
  ms_field_params_default(&fp);
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK) return 1;
  const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int s = 0; s < 2; s++) {
    const double c[3] = {0, 0, 20.0 * s};
    if (ms_swimmer_create(&sp, &p->sw[s]) != MS_OK || ms_swimmer_place(p->sw[s], c, id) != MS_OK)
      return 1;
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.tol = 0; /* fixed steps of T/1000, as docs/performance.md measured */
  return ms_field_create(&fp, &p->field) != MS_OK ||
         ms_fluid_create_for_swimmers(&qp, p->sw, 2, &p->fluid) != MS_OK ||
         ms_stepper_create(&tp, p->sw, 2, p->field, p->fluid, &p->st) != MS_OK;
}

/* Two copies of the scene, one stepped on 1 thread and one on 2, in
 * alternating blocks of `block` steps after `warm` steps each. Both take
 * the same trajectory (the same bits), so block k costs both the same
 * work: t[0], t[1] get the fastest block of each, per step (bursts of
 * other work on a shared machine only lengthen blocks), med the median of
 * the per-block ratios; pos the final positions of both (2 x 96). */
static int pair_steps(int warm, int block, int nblock, double t[2], double *med, double *pos) {
  pair_scene p[2];
  int ok = 1;
  double *ratio = malloc((size_t)nblock * sizeof(double));
  for (int k = 0; k < 2; k++) ok = pair_create(&p[k]) == 0 && ok;
  for (int k = 0; k < 2 && ok; k++) {
    threads(k + 1);
    for (int i = 0; i < warm && ok; i++) ok = ms_stepper_step(p[k].st) == MS_OK;
  }
  t[0] = t[1] = INFINITY;
  for (int b = 0; b < nblock && ok && ratio; b++) {
    double tb[2];
    for (int k = 0; k < 2 && ok; k++) {
      threads(k + 1);
      double t0 = ex_now();
      for (int i = 0; i < block && ok; i++) ok = ms_stepper_step(p[k].st) == MS_OK;
      tb[k] = (ex_now() - t0) / block;
      t[k] = fmin(t[k], tb[k]);
    }
    ratio[b] = tb[0] / tb[1];
  }
  threads(1);
  if (ok && ratio) {
    for (int i = 1; i < nblock; i++) /* insertion sort: a few dozen values */
      for (int j = i; j > 0 && ratio[j - 1] > ratio[j]; j--) {
        double x = ratio[j];
        ratio[j] = ratio[j - 1];
        ratio[j - 1] = x;
      }
    *med = ratio[nblock / 2];
  }
  for (int k = 0; k < 2; k++) {
    ms_swimmer_get_positions(p[k].sw[0], pos + 96 * k, 48);
    ms_swimmer_get_positions(p[k].sw[1], pos + 96 * k + 48, 48);
    pair_destroy(&p[k]);
  }
  free(ratio);
  return ok && ratio ? 0 : 1;
}

/* ---- Bare solves: seconds per call, best of `rounds` batches. ---- */
typedef struct solve_case {
  ms_fluid *f;
  size_t n;
  const double *pos, *F, *T;
  double *V, *O, *M; /* M: 36 n^2 for the matrix, NULL for the solve */
} solve_case;

static double time_calls(solve_case *c, double tmin) {
  long calls = 0;
  double t0 = ex_now(), t;
  do {
    ms_status st = c->M ? ms__fluid_mobility_matrix(c->f, c->pos, c->M)
                        : ms_fluid_solve(c->f, c->pos, c->F, c->T, c->V, c->O);
    if (st != MS_OK) return NAN;
    calls++;
    t = ex_now() - t0;
  } while (t < tmin);
  return t / (double)calls;
}

/* Random sequential addition of n spheres of radius 1 in a cube of side L,
 * centres more than 2 apart (periodic distance); xorshift, fixed seed. */
static void random_spheres(size_t n, double L, double *pos) {
  uint64_t s = 0x9e3779b97f4a7c15ULL;
  for (size_t i = 0; i < n;) {
    for (int k = 0; k < 3; k++) {
      s ^= s >> 12;
      s ^= s << 25;
      s ^= s >> 27;
      pos[3 * i + k] = L * (double)((s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
    }
    int ok = 1;
    for (size_t j = 0; j < i && ok; j++) {
      double d2 = 0;
      for (int k = 0; k < 3; k++) {
        double d = fabs(pos[3 * i + k] - pos[3 * j + k]);
        d = fmin(d, L - d);
        d2 += d * d;
      }
      ok = d2 > 4.0;
    }
    if (ok) i++;
  }
}

static void report(const char *key, const char *unit, const double t[2], double diff) {
  printf("%s_%s_1thread = %.4g\n", key, unit, t[0]);
  printf("%s_%s_2threads = %.4g\n", key, unit, t[1]);
  printf("%s_speedup = %.2f\n", key, t[0] / t[1]);
  printf("%s_max_rel_diff = %.3g\n", key, diff);
}

int main(int argc, char **argv) {
  int reps = 3;
  const ex_opt opts[] = {{"repeats", EX_INT, &reps, .positional = 1,
                          .help = "timing rounds of each figure", .min = 1, .max = 1000,
                          .bounds = EX_GE_MIN | EX_LE_MAX},
                         EX_OPT_END};
  const ex_cli cli = {"bench_parallel",
                      "Speed-up of the OpenMP kernels, 1 against 2 threads: key = value lines.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  openblas_set_num_threads(1);
#ifdef _OPENMP
  printf("openmp = 1\nomp_max_threads_at_start = %d\n", omp_get_max_threads());
#else
  printf("openmp = 0\n");
#endif
  printf("repeats = %d\n", reps);
  /* the machine may be shared: the load says how much of it was free */
  FILE *la = fopen("/proc/loadavg", "r");
  double load = -1;
  if (la) {
    if (fscanf(la, "%lf", &load) != 1) load = -1;
    fclose(la);
  }
  printf("loadavg_1min_at_start = %.2f\n", load);

  /* (a) two swimmers, stepper */
  const int warm = 20, block = 10, nblock = 10 * reps;
  double best[2], med = NAN, pos[2 * 96];
  if (pair_steps(warm, block, nblock, best, &med, pos)) return 1;
  printf("pair_steps_timed = %d\n", block * nblock);
  report("pair_step", "s", best, max_rel(pos + 96, pos, 96));
  printf("pair_step_speedup_median_of_blocks = %.2f\n", med);

  /* the bare solve and matrix of those 32 particles, and of one swimmer */
  pair_scene p;
  if (pair_create(&p)) return 1;
  double x[96], radii[32], F[96], T[96], V[2][96], O[2][96];
  ms_swimmer_get_positions(p.sw[0], x, 48);
  ms_swimmer_get_positions(p.sw[1], x + 48, 48);
  memcpy(radii, ms__fluid_radii(p.fluid), sizeof radii);
  for (int k = 0; k < 96; k++) {
    F[k] = sin(0.7 * k + 0.3);
    T[k] = 0.2 * cos(1.3 * k);
  }
  double *M = malloc(2 * 36 * 32 * 32 * sizeof(double));
  if (!M) return 1;
  const char *lname[3] = {"forces", "torques", "full"};
  for (int n = 16; n <= 32; n += 16)
    for (int lv = 0; lv < 3; lv++) {
      ms_fluid_params qp;
      ms_fluid_params_default(&qp);
      qp.level = (ms_fcm_level)(lv + 1);
      ms_fluid *f = NULL;
      if (ms_fluid_create(&qp, (size_t)n, radii, &f) != MS_OK) return 1;
      double ts[2] = {INFINITY, INFINITY}, tm[2] = {INFINITY, INFINITY};
      for (int r = 0; r < 5 * reps; r++)
        for (int k = 0; k < 2; k++) {
          threads(k + 1);
          solve_case c = {f, (size_t)n, x, F, T, V[k], O[k], NULL};
          ts[k] = fmin(ts[k], time_calls(&c, 0.02));
          c.M = M + k * 36 * 32 * 32;
          tm[k] = fmin(tm[k], time_calls(&c, 0.02));
        }
      threads(1);
      char key[64];
      snprintf(key, sizeof key, "n%d_%s_solve", n, lname[lv]);
      report(key, "us", (double[2]){1e6 * ts[0], 1e6 * ts[1]}, max_rel(V[1], V[0], 3 * (size_t)n));
      snprintf(key, sizeof key, "n%d_%s_matrix", n, lname[lv]);
      report(key, "us", (double[2]){1e6 * tm[0], 1e6 * tm[1]},
             max_rel(M + 36 * 32 * 32, M, 36 * (size_t)n * (size_t)n));
      ms_fluid_destroy(f);
    }
  free(M);
  pair_destroy(&p);

  /* (b) 1e4 particles, periodic, forces + torques */
  const size_t n = 10000;
  const double L = cbrt((double)n * 4.0 / 3.0 * M_PI / 0.1);
  double *buf = malloc(27 * n * sizeof(double));
  if (!buf) return 1;
  double *X = buf, *FF = X + 3 * n, *TT = FF + 3 * n, *R = TT + 3 * n;
  double *VV[2] = {R + 3 * n, R + 6 * n}, *OO[2] = {R + 9 * n, R + 12 * n};
  random_spheres(n, L, X);
  for (size_t k = 0; k < 3 * n; k++) {
    FF[k] = sin(0.7 * (double)k + 0.3);
    TT[k] = 0.2 * cos(1.3 * (double)k);
  }
  for (size_t i = 0; i < n; i++) R[i] = 1.0;
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.backend = MS_FLUID_PERIODIC;
  qp.level = MS_FCM_TORQUES;
  qp.box[0] = qp.box[1] = qp.box[2] = L;
  ms_fluid *pf[2] = {NULL, NULL};
  for (int k = 0; k < 2; k++) { /* FFTW plans with the threads current at create */
    threads(k + 1);
    if (ms_fluid_create(&qp, n, R, &pf[k]) != MS_OK) return 1;
  }
  threads(1);
  ms_fluid_params got;
  ms_fluid_get_params(pf[0], &got);
  printf("periodic_particles = %zu\nperiodic_box = %.2f\nperiodic_grid = %d\n", n, L, got.grid[0]);
  double tp[2] = {INFINITY, INFINITY};
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < 2; k++) {
      threads(k + 1);
      solve_case c = {pf[k], n, X, FF, TT, VV[k], OO[k], NULL};
      tp[k] = fmin(tp[k], time_calls(&c, 0.0));
    }
  threads(1);
  report("periodic_solve", "s", tp, fmax(max_rel(VV[1], VV[0], 3 * n), max_rel(OO[1], OO[0], 3 * n)));
  ms_fluid_destroy(pf[0]);
  ms_fluid_destroy(pf[1]);
  free(buf);
  return 0;
}
