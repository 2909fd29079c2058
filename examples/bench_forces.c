/* Benchmark of the force units. Prints `key = value` lines.
 *
 *   OPENBLAS_NUM_THREADS=1 build/examples/bench_forces
 *
 * Every figure repeats its call until at least 0.2 s have passed
 * (CLOCK_MONOTONIC) and reports microseconds per call. Magnetic solves are
 * timed as a stepper uses them: the field advances by T/400 between calls,
 * so the iterative solver's warm start sees a realistic change. Sections
 * follow one another in main; each prints its own keys. */
#include "clock.h"
#include "options.h"
#include "threads.h"
#include <magswim/magswim.h>

#include "elastica.h"
#include "magnetics.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BENCH_MIN_SECONDS 0.2

/* Calls fn(ctx) in growing batches until BENCH_MIN_SECONDS have passed;
 * returns microseconds per call (negative if fn failed) and the count. */
static double bench_time_us(ms_status (*fn)(void *), void *ctx, long *reps) {
  long n = 0, batch = 1;
  double t0 = ex_now(), t = t0;
  while (t - t0 < BENCH_MIN_SECONDS) {
    for (long i = 0; i < batch; i++)
      if (fn(ctx) != MS_OK) return -1.0;
    n += batch;
    batch *= 2;
    t = ex_now();
  }
  if (reps) *reps = n;
  return 1e6 * (t - t0) / (double)n;
}

/* A flat particle view as in lib/scene.h: pos[3i+k], axes[9i+3r+k]. */
typedef struct bench_scene {
  size_t np;
  double *pos, *axes, *radius, *chi;
  int *group;
} bench_scene;

static void scene_free(bench_scene *s) {
  free(s->pos);
  free(s->axes);
  free(s->radius);
  free(s->chi);
  free(s->group);
  memset(s, 0, sizeof *s);
}

static int scene_alloc(bench_scene *s, size_t np) {
  s->np = np;
  s->pos = calloc(3 * np, sizeof(double));
  s->axes = calloc(9 * np, sizeof(double));
  s->radius = calloc(np, sizeof(double));
  s->chi = calloc(np, sizeof(double));
  s->group = calloc(np, sizeof(int));
  if (!s->pos || !s->axes || !s->radius || !s->chi || !s->group) {
    scene_free(s);
    return 0;
  }
  for (size_t i = 0; i < np; i++)
    for (int r = 0; r < 3; r++) s->axes[9 * i + 4 * r] = 1.0; /* t, p, q = x, y, z */
  return 1;
}

/* nswim straight paper swimmers along +x (N beads of radius a, gap l,
 * then the sphere of radius R, chi 0), their spheres on a square grid of
 * spacing sep in the yz plane. */
static int scene_swimmers(bench_scene *s, int nswim, int nbeads, double a, double l, double R,
                          double chi, double sep) {
  if (!scene_alloc(s, (size_t)nswim * (size_t)(nbeads + 1))) return 0;
  int side = (int)ceil(sqrt((double)nswim));
  size_t i = 0;
  for (int w = 0; w < nswim; w++) {
    double y = sep * (w % side), z = sep * (w / side);
    for (int n = 0; n <= nbeads; n++, i++) {
      int sphere = n == nbeads;
      double x = sphere ? (nbeads - 1) * (2 * a + l) + a + l + R : n * (2 * a + l);
      s->pos[3 * i] = x;
      s->pos[3 * i + 1] = y;
      s->pos[3 * i + 2] = z;
      s->radius[i] = sphere ? R : a;
      s->chi[i] = sphere ? 0.0 : chi;
      s->group[i] = w;
    }
  }
  return 1;
}

/* n^3 beads on a cubic lattice of spacing h, each moved by up to +-jit
 * per coordinate (a deterministic generator: the figure is reproducible). */
static int scene_lattice(bench_scene *s, int n, double h, double jit, double a, double chi) {
  if (!scene_alloc(s, (size_t)n * n * n)) return 0;
  uint64_t g = 0x2545f4914f6cdd1dULL;
  size_t i = 0;
  for (int ix = 0; ix < n; ix++)
    for (int iy = 0; iy < n; iy++)
      for (int iz = 0; iz < n; iz++, i++) {
        int c[3] = {ix, iy, iz};
        for (int k = 0; k < 3; k++) {
          g ^= g >> 12;
          g ^= g << 25;
          g ^= g >> 27;
          double u = (double)((g * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
          s->pos[3 * i + k] = h * c[k] + jit * (2 * u - 1);
        }
        s->radius[i] = a;
        s->chi[i] = chi;
      }
  return 1;
}

/* ---------- magnetics (lib/magnetics.h) ---------- */

typedef struct mag_run {
  ms__mag *m;
  const bench_scene *s;
  const ms_field *f;
  double dt, mu0;
  long step, iters;
  double *force;
} mag_run;

static ms_status mag_call(void *ctx) {
  mag_run *r = ctx;
  double H[3];
  ms_status st = ms_field_eval(r->f, r->dt * (double)r->step++, H);
  if (st == MS_OK) st = ms__mag_forces(r->m, r->s->pos, H, r->mu0, r->force);
  r->iters += ms__mag_last_iterations(r->m);
  return st;
}

/* Times solve + forces for one scene and solver; prints <key>_us, and for
 * CG the mean iterations per solve. Returns microseconds per call, < 0 on
 * failure. If force_out is given the forces of the first call land there. */
static double mag_bench(const char *key, const bench_scene *s, const ms_field *f, double mu0,
                        ms__mag_solver solver, int cross, double *force_out) {
  ms__mag_params p;
  ms__mag_params_default(&p);
  p.solver = solver;
  p.cross_coupling = cross;
  ms__mag *m = NULL;
  double *force = malloc(3 * s->np * sizeof(double));
  ms_status st = force ? ms__mag_create(s->np, s->radius, s->chi, s->group, &p, &m) : MS_ERR_NOMEM;
  mag_run r = {m, s, f, ms_field_period(f) / 400.0, mu0, 0, 0, force};
  if (st == MS_OK) st = mag_call(&r);
  if (st == MS_OK && force_out) memcpy(force_out, force, 3 * s->np * sizeof(double));
  double us = -1;
  long reps = 0;
  if (st == MS_OK) {
    r.iters = 0;
    us = bench_time_us(mag_call, &r, &reps);
  }
  if (us < 0) {
    fprintf(stderr, "bench_forces: %s: %s (%s)\n", key, ms_strerror(st), m ? ms__mag_error(m) : "");
  } else {
    printf("%s_us = %.4g\n", key, us);
    printf("%s_reps = %ld\n", key, reps);
    if (solver == MS__MAG_ITERATIVE) printf("%s_cg_iterations = %.3g\n", key, (double)r.iters / reps);
  }
  ms__mag_destroy(m);
  free(force);
  return us;
}

static double max_rel_diff(const double *a, const double *b, size_t n) {
  double d = 0, s = 0;
  for (size_t i = 0; i < n; i++) {
    if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
    if (fabs(b[i]) > s) s = fabs(b[i]);
  }
  return s > 0 ? d / s : d;
}

/* ---------- link forces (lib/elastica.h) ---------- */

typedef struct links_run {
  size_t nlinks;
  ms__link *links;
  double *penalty, *pos, *force, *torque;
  const bench_scene *s;
} links_run;

static void links_free(links_run *r) {
  free(r->links);
  free(r->penalty);
  free(r->pos);
  free(r->force);
  free(r->torque);
}

/* Links between consecutive particles of each group, as the stepper builds
 * them, on positions bent by 0.01 a per link so every term is exercised. */
static int links_setup(links_run *r, const bench_scene *s, const ms_swimmer_params *sp) {
  memset(r, 0, sizeof *r);
  r->s = s;
  r->links = malloc(s->np * sizeof(ms__link));
  r->penalty = malloc(s->np * sizeof(double));
  r->pos = malloc(3 * s->np * sizeof(double));
  r->force = malloc(3 * s->np * sizeof(double));
  r->torque = malloc(3 * s->np * sizeof(double));
  if (!r->links || !r->penalty || !r->pos || !r->force || !r->torque) return 0;
  memcpy(r->pos, s->pos, 3 * s->np * sizeof(double));
  for (size_t i = 0; i + 1 < s->np; i++) {
    r->pos[3 * i + 1] += 0.01 * (double)(i % 7);
    if (s->group[i] != s->group[i + 1]) continue;
    ms__link *L = &r->links[r->nlinks];
    *L = (ms__link){.i = i, .j = i + 1, .length = sp->link_length, .kappa = sp->kappa,
                    .twist = sp->twist_modulus};
    r->penalty[r->nlinks++] = ms__elastica_default_penalty(L);
  }
  return 1;
}

static ms_status links_call(void *ctx) {
  links_run *r = ctx;
  memset(r->force, 0, 3 * r->s->np * sizeof(double));
  memset(r->torque, 0, 3 * r->s->np * sizeof(double));
  double err;
  ms__elastica_forces(r->nlinks, r->links, r->penalty, r->pos, r->s->axes, r->s->radius,
                      r->force, r->torque, &err);
  return MS_OK;
}

static ms_status links_jac_call(void *ctx) {
  links_run *r = ctx;
  double J[144];
  for (size_t k = 0; k < r->nlinks; k++)
    ms__elastica_link_jacobian(&r->links[k], r->penalty[k], r->pos, r->s->axes, r->s->radius, J);
  return MS_OK;
}

int main(int argc, char **argv) {
  const ex_opt opts[] = {EX_OPT_END};
  const ex_cli cli = {"bench_forces", "Benchmark of the force units: key = value lines.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  ex_default_threads();
  int failed = 0;
  const char *thr = getenv("OPENBLAS_NUM_THREADS");
  printf("version = %s\n", ms_version_string());
  printf("openblas_num_threads = %s\n", thr ? thr : "unset");
  printf("min_seconds_per_figure = %g\n", BENCH_MIN_SECONDS);

  /* The paper's swimmer and planar field (Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6a). */
  ms_dimensionless d;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field *field = NULL;
  ms_dimensionless_default(&d);
  ms_field_params_default(&fp);
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK || ms_field_create(&fp, &field) != MS_OK) {
    fprintf(stderr, "bench_forces: cannot build the paper's parameters\n");
    return 1;
  }
  const double a = sp.bead_radius, l = sp.link_length, R = sp.sphere_radius;
  printf("H0 = %.6g\n", fp.H0);

  bench_scene one = {0}, two = {0};
  if (!scene_swimmers(&one, 1, sp.n_beads, a, l, R, sp.chi, 0.0) ||
      !scene_swimmers(&two, 2, sp.n_beads, a, l, R, sp.chi, 2 * R + 2 * a)) {
    fprintf(stderr, "bench_forces: out of memory\n");
    return 1;
  }

  /* ==== Section: magnetics (solve of eqs. 3-4 + forces of eq. 5) ==== */
  {
    printf("mag16_np = %zu\n", one.np);
    failed |= mag_bench("mag16_dense", &one, field, fp.mu0, MS__MAG_DENSE, 1, NULL) < 0;
    failed |= mag_bench("mag16_iterative", &one, field, fp.mu0, MS__MAG_ITERATIVE, 1, NULL) < 0;
    printf("mag32_np = %zu\n", two.np);
    failed |= mag_bench("mag32_dense", &two, field, fp.mu0, MS__MAG_DENSE, 1, NULL) < 0;
    failed |= mag_bench("mag32_iterative", &two, field, fp.mu0, MS__MAG_ITERATIVE, 1, NULL) < 0;
    failed |= mag_bench("mag32_uncoupled_dense", &two, field, fp.mu0, MS__MAG_DENSE, 0, NULL) < 0;

    /* 1000 beads: a jittered cubic lattice of spacing 3a, a dilute suspension */
    bench_scene lat = {0};
    if (!scene_lattice(&lat, 10, 3.0 * a, 0.3 * a, a, sp.chi)) return 1;
    double *fd = malloc(3 * lat.np * sizeof(double)), *fi = malloc(3 * lat.np * sizeof(double));
    if (!fd || !fi) return 1;
    printf("mag1000_np = %zu\n", lat.np);
    int ok = mag_bench("mag1000_dense", &lat, field, fp.mu0, MS__MAG_DENSE, 1, fd) >= 0;
    ok &= mag_bench("mag1000_iterative", &lat, field, fp.mu0, MS__MAG_ITERATIVE, 1, fi) >= 0;
    if (ok) printf("mag1000_force_rel_diff = %.3g\n", max_rel_diff(fi, fd, 3 * lat.np));
    failed |= !ok;
    free(fd);
    free(fi);
    scene_free(&lat);

    /* Crossover: k side-by-side swimmers (15 k magnetic beads, one block). */
    enum { NK = 9 };
    const int ks[NK] = {1, 2, 3, 4, 6, 8, 16, 32, 64};
    double ratio[NK];
    for (size_t c = 0; c < NK; c++) {
      int k = ks[c];
      bench_scene sw = {0};
      if (!scene_swimmers(&sw, k, sp.n_beads, a, l, R, sp.chi, 2 * R + 2 * a)) return 1;
      char kd[64], ki[64];
      size_t M = (size_t)k * (size_t)sp.n_beads;
      snprintf(kd, sizeof kd, "sweep_M%zu_dense", M);
      snprintf(ki, sizeof ki, "sweep_M%zu_iterative", M);
      double td = mag_bench(kd, &sw, field, fp.mu0, MS__MAG_DENSE, 1, NULL);
      double ti = mag_bench(ki, &sw, field, fp.mu0, MS__MAG_ITERATIVE, 1, NULL);
      failed |= td < 0 || ti < 0;
      ratio[c] = (td > 0 && ti > 0) ? td / ti : 0;
      scene_free(&sw);
    }
    /* smallest size from which CG is more than 10% faster at every larger size */
    size_t from = 0;
    for (size_t c = NK; c-- > 0 && ratio[c] > 1.1;) from = (size_t)ks[c] * (size_t)sp.n_beads;
    printf("mag_cg_10pct_faster_from_M = %zu\n", from);
  }

  /* ==== Section: link forces and torques (eqs. 6-11) and their Jacobian ==== */
  {
    bench_scene chain = {0};
    /* 1000 beads: one long straight chain, every link bent a little so that
     * no term vanishes */
    if (!scene_swimmers(&chain, 1, 999, a, l, a, sp.chi, 0.0)) return 1;
    const bench_scene *scenes[3] = {&one, &two, &chain};
    const char *tags[3] = {"links16", "links32", "links1000"};
    for (int c = 0; c < 3; c++) {
      links_run run;
      if (!links_setup(&run, scenes[c], &sp)) return 1;
      printf("%s_links = %zu\n", tags[c], run.nlinks);
      char key[64];
      snprintf(key, sizeof key, "%s_forces_us", tags[c]);
      long reps;
      printf("%s = %.4g\n", key, bench_time_us(links_call, &run, &reps));
      snprintf(key, sizeof key, "%s_jacobian_us", tags[c]);
      printf("%s = %.4g\n", key, bench_time_us(links_jac_call, &run, &reps));
      links_free(&run);
    }
    scene_free(&chain);
  }

  scene_free(&one);
  scene_free(&two);
  ms_field_destroy(field);
  return failed ? 1 : 0;
}
