/* Benchmark of the distributed periodic solve (docs/mpi.md): the wall-clock
 * time of ms_mpi_fluid_solve on the ranks it is launched on, for a cubic box
 * of randomly placed particles at a grid the rule chooses, and on one rank
 * also the serial ms_fluid_solve of the same scene. Run it on 1 and on 2
 * ranks, alternated, and compare the medians (docs/performance.md):
 *
 *   mpiexec -n 1 build/examples/bench_mpi_fluid --box=60
 *   mpiexec -n 2 build/examples/bench_mpi_fluid --box=60
 *
 * Each timed solve starts after a barrier and lasts until the slowest rank
 * is done (the maximum over the ranks). Prints the times, each phase's
 * mean per solve on the slowest rank, and the CPU time per solve. */
#include "clock.h"
#include "mpi_internal.h" /* the phase timings (the static libraries) */
#include "options.h"

#include <magswim/magswim.h>
#include <magswim/mpi_fluid.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double median(double *t, int k) {
  qsort(t, (size_t)k, sizeof *t, cmp);
  return k % 2 ? t[k / 2] : 0.5 * (t[k / 2 - 1] + t[k / 2]);
}

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  double box = 60, tol = 1e-4;
  int n = 2000, solves = 5, level = MS_FCM_TORQUES;
  static const ex_choice levels[] = {
      {"forces", MS_FCM_FORCES}, {"torques", MS_FCM_TORQUES}, {NULL, 0}};
  const ex_opt opts[] = {
      {.name = "box",
       .type = EX_DOUBLE,
       .dest = &box,
       .help = "cube side, in particle radii",
       EX_POSITIVE},
      {.name = "particles",
       .type = EX_INT,
       .dest = &n,
       .help = "particles in the box",
       .min = 1,
       .bounds = EX_GE_MIN},
      {.name = "tol",
       .type = EX_DOUBLE,
       .dest = &tol,
       .help = "grid_tol",
       .min = 1e-12,
       .max = 0.1,
       .bounds = EX_GE_MIN | EX_LE_MAX},
      {.name = "solves",
       .type = EX_INT,
       .dest = &solves,
       .help = "timed solves (median)",
       .min = 1,
       .bounds = EX_GE_MIN},
      {.name = "level", .type = EX_CHOICE, .dest = &level, .help = "FCM level", .choices = levels},
      EX_OPT_END};
  const ex_cli cli = {"bench_mpi_fluid", "Times the distributed periodic solve.", opts, NULL};
  int parsed = ex_cli_parse(&cli, argc, argv);
  if (parsed != EX_CLI_RUN) {
    MPI_Finalize();
    return ex_cli_exit(parsed);
  }

  /* the scene, the same on every rank; rank r owns a contiguous share */
  size_t N = (size_t)n;
  double *a = malloc(N * sizeof(double)), *x = malloc(3 * N * sizeof(double));
  double *F = malloc(3 * N * sizeof(double)), *T = malloc(3 * N * sizeof(double));
  double *v = malloc(3 * N * sizeof(double)), *w = malloc(3 * N * sizeof(double));
  unsigned long long s = 12345;
  for (size_t k = 0; k < 3 * N; k++) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(s >> 11) / 9007199254740992.0;
    x[k] = u * box;
    F[k] = u - 0.5;
    T[k] = 0.5 - u;
  }
  for (size_t i = 0; i < N; i++) a[i] = 1;
  size_t lo = N * (size_t)rank / (size_t)size, hi = N * (size_t)(rank + 1) / (size_t)size;
  ms_fluid_params p;
  ms_fluid_params_default(&p);
  p.backend = MS_FLUID_PERIODIC;
  p.level = (ms_fcm_level)level;
  p.grid_tol = tol;
  p.box[0] = p.box[1] = p.box[2] = box;
  char msg[256];
  ms_mpi_fluid *f = NULL;
  double t0 = ex_now();
  ms_status st = ms_mpi_fluid_create(MPI_COMM_WORLD, &p, hi - lo, a + lo, &f, msg, sizeof msg);
  double t_create = ex_now() - t0;
  if (st != MS_OK) {
    if (rank == 0) fprintf(stderr, "bench_mpi_fluid: %s\n", msg);
    MPI_Finalize();
    return 1;
  }
  ms_fluid_params q;
  ms_mpi_fluid_get_params(f, &q);
  double *t = malloc((size_t)solves * sizeof(double));
  st = ms_mpi_fluid_solve(f, x + 3 * lo, F + 3 * lo, T + 3 * lo, v + 3 * lo, w + 3 * lo); /* warm */
  double c0 = ex_cpu();
  for (int k = 0; k < solves && st == MS_OK; k++) {
    MPI_Barrier(MPI_COMM_WORLD);
    double t1 = ex_now();
    st = ms_mpi_fluid_solve(f, x + 3 * lo, F + 3 * lo, T + 3 * lo, v + 3 * lo, w + 3 * lo);
    double dt = ex_now() - t1;
    MPI_Allreduce(&dt, &t[k], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  /* CPU seconds per solve (a waiting rank polls: its waits count too) */
  double cpu = (ex_cpu() - c0) / solves, cpu_max = 0, cpu_sum = 0;
  MPI_Reduce(&cpu, &cpu_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(&cpu, &cpu_sum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  double tm = st == MS_OK ? median(t, solves) : 0;
  /* each phase's total over the solves (the warm-up's included), slowest rank */
  double ph[MS__MPI_PHASES], phmax[MS__MPI_PHASES];
  ms__mpi_fluid_timings(f, ph);
  MPI_Reduce(ph, phmax, MS__MPI_PHASES, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  ms_mpi_fluid_destroy(f);
  /* on one rank, the serial solver of the same scene for comparison */
  double ts = 0;
  if (size == 1 && st == MS_OK) {
    ms_fluid *fs = NULL;
    st = ms_fluid_create(&p, N, a, &fs);
    if (st == MS_OK) st = ms_fluid_solve(fs, x, F, T, v, w);
    for (int k = 0; k < solves && st == MS_OK; k++) {
      double t1 = ex_now();
      st = ms_fluid_solve(fs, x, F, T, v, w);
      t[k] = ex_now() - t1;
    }
    ts = median(t, solves);
    ms_fluid_destroy(fs);
  }
  if (st != MS_OK && rank == 0) fprintf(stderr, "bench_mpi_fluid: %s\n", ms_strerror(st));
  if (rank == 0 && st == MS_OK) {
    printf(
        "ranks %d  particles %d  grid %d^3  support %d  create %.3f s  solve %.4f s (median of %d)",
        size, n, q.grid[0], q.support, t_create, tm, solves);
    if (size == 1) printf("  serial ms_fluid_solve %.4f s", ts);
    static const char *const name[MS__MPI_PHASES] = {"route", "spread", "fft+stokes", "ghosts",
                                                     "interp", "return"};
    printf("\n  per solve, slowest rank:");
    for (int k = 0; k < MS__MPI_PHASES; k++)
      printf(" %s %.4f", name[k], phmax[k] / (solves + 1));
    printf(" s\n  CPU per solve: %.4f s on the busiest rank, %.4f s on all\n", cpu_max, cpu_sum);
  }
  free(t);
  free(a);
  free(x);
  free(F);
  free(T);
  free(v);
  free(w);
  MPI_Finalize();
  return st == MS_OK ? 0 : 1;
}
