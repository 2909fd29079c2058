/* Benchmark of the unbounded FCM solver (lib/fluid.c): microseconds per
 * ms_fluid_solve at each level for the paper's swimmer (16 particles: 15
 * beads a = 1 spaced 2.2 along x and a sphere R = 6 at the end) and for two
 * such chains 20 apart (32 particles), the full / forces-only ratio, the
 * full level by CG, and the cost of the dense mobility matrix for the
 * stepper. Each figure is timed over at least 0.2 s with CLOCK_MONOTONIC.
 * Output: `key = value` lines. Links the static library (internal entry
 * points). Usage: bench_fcm [min_seconds]. */
#include "clock.h"
#include "options.h"
#include "threads.h"
#include "fluid_internal.h"

#include <magswim/fluid.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Chains along x, chain c offset by 20 c in y. */
static void chains(int nchain, double *pos, double *radii) {
  int i = 0;
  for (int c = 0; c < nchain; c++) {
    for (int b = 0; b < 15; b++, i++) {
      pos[3 * i] = 2.2 * b;
      pos[3 * i + 1] = 20.0 * c;
      pos[3 * i + 2] = 0.0;
      radii[i] = 1.0;
    }
    pos[3 * i] = 2.2 * 14 + 1.0 + 0.2 + 6.0;
    pos[3 * i + 1] = 20.0 * c;
    pos[3 * i + 2] = 0.0;
    radii[i] = 6.0;
    i++;
  }
}

typedef struct {
  double us_solve, us_matrix;
  double iters;
} result;

static int run(size_t n, const double *pos0, const double *radii, ms_fcm_level level,
               size_t dense_max, double tmin, result *res) {
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.level = level;
  p.dense_max = dense_max;
  ms_fluid *f = NULL;
  if (ms_fluid_create(&p, n, radii, &f) != MS_OK) return 1;
  double *pos = malloc(3 * n * sizeof(double)), *F = malloc(3 * n * sizeof(double));
  double *T = malloc(3 * n * sizeof(double)), *V = malloc(3 * n * sizeof(double));
  double *O = malloc(3 * n * sizeof(double));
  double *M = malloc(36 * n * n * sizeof(double));
  if (!pos || !F || !T || !V || !O || !M) return 1;
  memcpy(pos, pos0, 3 * n * sizeof(double));
  for (size_t k = 0; k < 3 * n; k++) {
    F[k] = sin(0.7 * (double)k + 0.3);
    T[k] = 0.2 * cos(1.3 * (double)k);
  }
  /* the positions wander by 1e-4 between calls, as in a time step, so the
   * CG warm start is realistic rather than already converged */
  long calls = 0;
  double iters = 0.0, t0 = ex_now(), t = 0.0;
  do {
    for (size_t k = 0; k < 3 * n; k++) pos[k] = pos0[k] + 1e-4 * sin(0.1 * (double)calls + (double)k);
    if (ms_fluid_solve(f, pos, F, T, V, O) != MS_OK) {
      fprintf(stderr, "solve failed: %s\n", ms_fluid_last_error(f));
      return 1;
    }
    iters += ms__fluid_last_iterations(f);
    calls++;
    t = ex_now() - t0;
  } while (t < tmin);
  res->us_solve = 1e6 * t / (double)calls;
  res->iters = iters / (double)calls;
  calls = 0;
  t0 = ex_now();
  do {
    if (ms__fluid_mobility_matrix(f, pos, M) != MS_OK) {
      fprintf(stderr, "matrix failed: %s\n", ms_fluid_last_error(f));
      return 1;
    }
    calls++;
    t = ex_now() - t0;
  } while (t < tmin);
  res->us_matrix = 1e6 * t / (double)calls;
  free(pos);
  free(F);
  free(T);
  free(V);
  free(O);
  free(M);
  ms_fluid_destroy(f);
  return 0;
}

int main(int argc, char **argv) {
  double tmin = 0.2;
  const ex_opt opts[] = {{"min_seconds", EX_DOUBLE, &tmin, .positional = 1,
                          .help = "least time over which each figure is timed", EX_POSITIVE},
                         EX_OPT_END};
  const ex_cli cli = {"bench_fcm", "Benchmark of the unbounded FCM solver: key = value lines.",
                      opts, NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  ex_default_threads();
  const char *names[3] = {"forces", "torques", "full"};
  printf("min_seconds_per_figure = %g\n", tmin);
  for (int nchain = 1; nchain <= 2; nchain++) {
    size_t n = 16 * (size_t)nchain;
    double pos[96], radii[32];
    chains(nchain, pos, radii);
    result r[3], cg;
    for (int L = 0; L < 3; L++)
      if (run(n, pos, radii, (ms_fcm_level)(L + 1), 512, tmin, &r[L])) return 1;
    if (run(n, pos, radii, MS_FCM_FULL, 0, tmin, &cg)) return 1;
    for (int L = 0; L < 3; L++) {
      printf("n%zu_%s_solve_us = %.2f\n", n, names[L], r[L].us_solve);
      printf("n%zu_%s_matrix_us = %.2f\n", n, names[L], r[L].us_matrix);
    }
    printf("n%zu_full_over_forces = %.2f\n", n, r[2].us_solve / r[0].us_solve);
    printf("n%zu_full_cg_solve_us = %.2f\n", n, cg.us_solve);
    printf("n%zu_full_cg_iterations = %.2f\n", n, cg.iters);
    printf("n%zu_full_cg_matrix_us = %.2f\n", n, cg.us_matrix);
  }
  return 0;
}
