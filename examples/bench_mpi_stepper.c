/* Benchmark of the distributed clustered stepper (docs/scaling.md; not a
 * test): bench_swarm's scene (S paper swimmers on a jittered cubic lattice
 * 1.5 L apart, seeded), stepped over a fraction of a period on the ranks
 * it is launched on. Run it on 1 and on 2 ranks, alternated:
 *
 *   mpiexec -n 1 build/examples/bench_mpi_stepper --swimmers=16 --periods=0.0625
 *   mpiexec -n 2 build/examples/bench_mpi_stepper --swimmers=16 --periods=0.0625
 *
 * After --warmup periods untimed, rank 0 prints `key = value` lines: the wall time of the advance
 * (after a barrier, until the slowest rank is done), the CPU seconds of each rank's process
 * (largest and sum), where the slowest rank's time went (its clusters' advance, their evaluation,
 * the far fields, the exchanges including the waits for the other ranks), the bytes a rank put
 * into each exchange and the largest peak memory of a rank. One thread per rank. */
#include "clock.h"
#include "lattice.h"
#include "mpi_internal.h" /* the exchange's counters (the static libraries) */
#include "options.h"

#include <magswim/magswim.h>
#include <magswim/mpi_stepper.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int S = 16, seed = 1;
  double periods = 1.0 / 16, warmup = 1.0 / 16, spacing = 1.5;
  const ex_opt opts[] = {
      {"swimmers", EX_INT, &S, .help = "swimmers S", .min = 2, .bounds = EX_GE_MIN},
      {"periods", EX_DOUBLE, &periods, .help = "field periods timed", EX_POSITIVE},
      {"warmup", EX_DOUBLE, &warmup,
       .help = "field periods run first, untimed (the straight "
               "start's short intervals)",
       .min = 0, .bounds = EX_GE_MIN},
      {"spacing", EX_DOUBLE, &spacing, .help = "lattice spacing in filament lengths", EX_POSITIVE},
      {"seed", EX_INT, &seed, .help = "seed of the jitter", .min = 1, .bounds = EX_GE_MIN},
      EX_OPT_END};
  const ex_cli cli = {"bench_mpi_stepper",
                      "Time of the distributed clustered stepper on the ranks it runs on.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) {
    MPI_Finalize();
    return ex_cli_exit(pr);
  }
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  ms_field *field = NULL;
  double L = 0;
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK || ms_field_create(&fp, &field) != MS_OK ||
      ms_swimmer_params_derived(&sp, &L, NULL) != MS_OK) {
    fprintf(stderr, "bench_mpi_stepper: the default scene was refused\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  ms_swimmer **sw = calloc((size_t)S, sizeof(ms_swimmer *));
  const int bad = ex_lattice_swimmers(&sp, S, spacing, L, (unsigned long long)seed, sw);
  if (bad >= 0) {
    fprintf(stderr, "bench_mpi_stepper: swimmer %d refused\n", bad);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = d.viscosity;
  qp.level = MS_FCM_TORQUES;
  ms_fluid *fluid = NULL;
  ms_status st = ms_fluid_create_for_swimmers(&qp, sw, (size_t)S, &fluid);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  ms_path_params pp;
  ms_path_params_default(&pp);
  ms_mpi_stepper *m = NULL;
  char msg[256] = "";
  if (st == MS_OK)
    st = ms_mpi_stepper_create(MPI_COMM_WORLD, &p, &pp, sw, (size_t)S, field, fluid, &m, msg,
                               sizeof msg);
  if (st != MS_OK) {
    if (rank == 0) fprintf(stderr, "bench_mpi_stepper: create: %s\n", msg);
    MPI_Finalize();
    return 1;
  }
  const double T = ms_field_period(field);
  st = warmup > 0 ? ms_mpi_stepper_advance(m, warmup * T) : MS_OK;
  ms__mpi_stepper_stats before;
  ms__mpi_stepper_get_stats(m, &before);
  MPI_Barrier(MPI_COMM_WORLD);
  double w0 = MPI_Wtime(), c0 = ex_cpu();
  if (st == MS_OK) st = ms_mpi_stepper_advance(m, (warmup + periods) * T);
  double cpu = ex_cpu() - c0;
  MPI_Barrier(MPI_COMM_WORLD);
  double wall = MPI_Wtime() - w0;
  if (st != MS_OK) {
    if (rank == 0) fprintf(stderr, "bench_mpi_stepper: %s\n", ms_mpi_stepper_last_error(m));
    MPI_Finalize();
    return 1;
  }
  ms__mpi_stepper_stats stats;
  ms__mpi_stepper_get_stats(m, &stats);
  /* the phases of the rank whose advance took the most CPU time */
  double mine[7] = {cpu,
                    stats.clusters_s - before.clusters_s,
                    stats.sample_s - before.sample_s,
                    stats.far_s - before.far_s,
                    stats.share_s - before.share_s,
                    stats.bytes_sent - before.bytes_sent,
                    (double)(stats.shares - before.shares)};
  struct {
    double v;
    int r;
  } loc = {cpu, rank}, top;
  MPI_Allreduce(&loc, &top, 1, MPI_DOUBLE_INT, MPI_MAXLOC, MPI_COMM_WORLD);
  double slow[7], cpu_sum = 0;
  for (int k = 0; k < 7; k++) slow[k] = mine[k];
  MPI_Bcast(slow, 7, MPI_DOUBLE, top.r, MPI_COMM_WORLD);
  MPI_Reduce(&cpu, &cpu_sum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  struct rusage ru;
  double mb = getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss / 1024.0 : NAN, mb_max = mb;
  MPI_Reduce(&mb, &mb_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  size_t c_first, c_count, c_part;
  ms_mpi_stepper_clusters(m, &c_first, &c_count, &c_part);
  if (rank == 0) {
    printf("ranks = %d\nswimmers = %d\nparticles = %zu\nclusters = %zu\n", size, S,
           ms_mpi_stepper_n_particles(m), ms_mpi_stepper_n_clusters(m));
    printf("rank0_clusters = %zu\nrank0_particles = %zu\nwarmup = %g\nperiods = %g\n", c_count,
           c_part, warmup, periods);
    printf("wall_s = %.3f\ncpu_s_max = %.3f\ncpu_s_sum = %.3f\n", wall, top.v, cpu_sum);
    printf(
        "slowest_clusters_s = %.3f\nslowest_sample_s = %.3f\nslowest_far_s = %.3f\n"
        "slowest_exchange_s = %.3f\n",
        slow[1], slow[2], slow[3], slow[4]);
    printf("peak_mb_max = %.1f\n", mb_max);
    printf("exchanges = %.0f\nbytes_sent_per_exchange = %.0f\n", slow[6],
           slow[6] > 0 ? slow[5] / slow[6] : 0.0);
  }
  ms_mpi_stepper_destroy(m);
  ms_fluid_destroy(fluid);
  for (int k = 0; k < S; k++) ms_swimmer_destroy(sw[k]);
  free(sw);
  ms_field_destroy(field);
  MPI_Finalize();
  return 0;
}
