/* Benchmark of the many-swimmer paths (not a test): S paper swimmers with
 * their spheres on a jittered cubic lattice 1.5 L apart (seeded), turned by
 * up to 0.2 rad, unbounded fluid, the default adaptive tol, magnetic
 * coupling between swimmers on; prints `key = value` lines: the path, its
 * clusters, the CPU seconds of the run per field period, the peak resident
 * memory of the process, the creation's memory estimate and the profile.
 * One scene and one path per process, so that the peak memory is the
 * scene's own. Times are CPU seconds of the process (one thread). */
#include "clock.h"
#include "lattice.h"
#include "options.h"

#include <magswim/magswim.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

/* Peak resident memory of the process in MB. */
static double peak_mb(void) {
  struct rusage r;
  if (getrusage(RUSAGE_SELF, &r) != 0) return NAN;
  return (double)r.ru_maxrss / 1024.0;
}

int main(int argc, char **argv) {
  int S = 8, path = MS_PATH_AUTO, level = MS_FCM_TORQUES, seed = 1, extrap = -1, order = -1;
  double ctol = -1.0;
  double periods = 1.0, spacing = 1.5, warmup = 0.0;
  static const ex_choice paths[] = {
      {"auto", MS_PATH_AUTO}, {"dense", MS_PATH_DENSE}, {"clusters", MS_PATH_CLUSTERS}, {NULL, 0}};
  static const ex_choice levels[] = {
      {"forces", MS_FCM_FORCES}, {"torques", MS_FCM_TORQUES}, {"full", MS_FCM_FULL}, {NULL, 0}};
  const ex_opt opts[] = {
      {"swimmers", EX_INT, &S, .help = "swimmers S", .min = 1, .bounds = EX_GE_MIN},
      {"path", EX_CHOICE, &path, .help = "stepping path", .choices = paths, .deflt = "auto"},
      {"level", EX_CHOICE, &level, .help = "FCM level", .choices = levels, .deflt = "torques"},
      {"periods", EX_DOUBLE, &periods, .help = "field periods to run (timed)", EX_POSITIVE},
      {"warmup", EX_DOUBLE, &warmup,
       .help = "field periods run first, untimed (past the start's initial layer)", .min = 0,
       .bounds = EX_GE_MIN},
      {"spacing", EX_DOUBLE, &spacing, .help = "lattice spacing in filament lengths", EX_POSITIVE},
      {"extrapolation", EX_INT, &extrap, .help = "clusters: extrapolation order (-1: default)",
       .min = -1, .bounds = EX_GE_MIN},
      {"order", EX_INT, &order, .help = "clusters: multipole order (-1: default)", .min = -1,
       .bounds = EX_GE_MIN},
      {"coupling-tol", EX_DOUBLE, &ctol, .help = "clusters: coupling_tol (-1: default)", .min = -1,
       .bounds = EX_GE_MIN},
      {"seed", EX_INT, &seed, .help = "seed of the jitter", .min = 1, .bounds = EX_GE_MIN},
      EX_OPT_END};
  const ex_cli cli = {"bench_swarm", "Time per period and memory of the many-swimmer paths.", opts,
                      NULL};
  int pr = ex_cli_parse(&cli, argc, argv);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);

  ms_dimensionless d;
  ms_dimensionless_default(&d);
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  ms_field *field = NULL;
  double L = 0;
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK || ms_field_create(&fp, &field) != MS_OK ||
      ms_swimmer_params_derived(&sp, &L, NULL) != MS_OK) {
    fprintf(stderr, "bench_swarm: the default scene was refused\n");
    return 1;
  }
  ms_swimmer **sw = calloc((size_t)S, sizeof(ms_swimmer *));
  const int bad = ex_lattice_swimmers(&sp, S, spacing, L, (unsigned long long)seed, sw);
  if (bad >= 0) {
    fprintf(stderr, "bench_swarm: swimmer %d refused\n", bad);
    return 1;
  }
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  qp.viscosity = d.viscosity;
  qp.level = (ms_fcm_level)level;
  ms_fluid *fluid = NULL;
  ms_status st = ms_fluid_create_for_swimmers(&qp, sw, (size_t)S, &fluid);
  ms_stepper_params p;
  ms_stepper_params_default(&p);
  ms_path_params pp;
  ms_path_params_default(&pp);
  pp.path = (ms_stepper_path)path;
  if (extrap >= 0) pp.extrapolation = extrap;
  if (order >= 0) pp.order = order;
  if (ctol >= 0) pp.coupling_tol = ctol;
  ms_stepper *s = NULL;
  char msg[512] = "";
  double c0 = ex_cpu();
  if (st == MS_OK)
    st = ms_stepper_create_path(&p, &pp, sw, (size_t)S, field, fluid, &s, msg, sizeof msg);
  const double create_s = ex_cpu() - c0;
  if (st != MS_OK) {
    fprintf(stderr, "bench_swarm: create: %s (%s)\n", msg, ms_strerror(st));
    return 1;
  }
  const double T = ms_field_period(field);
  ms_path_profile prof0 = {0};
  ms_profile cprof0 = {0};
  uint64_t steps0 = 0, rhs0 = 0, rej0 = 0;
  if (warmup > 0) {
    st = ms_stepper_advance(s, warmup * T);
    steps0 = ms_stepper_steps(s);
    rhs0 = ms_stepper_rhs_evals(s);
    rej0 = ms_stepper_rejected_steps(s);
    if (ms_stepper_get_path_profile(s, &prof0) != MS_OK) prof0 = (ms_path_profile){0};
    ms_stepper_get_profile(s, &cprof0);
  }
  c0 = ex_cpu();
  if (st == MS_OK) st = ms_stepper_advance(s, (warmup + periods) * T);
  const double run = ex_cpu() - c0;
  if (st != MS_OK) {
    fprintf(stderr, "bench_swarm: advance: %s\n", ms_stepper_last_error(s));
    return 1;
  }
  printf("swimmers = %d\nparticles = %zu\nlevel = %s\npath = %s\nclusters = %zu\n", S,
         ms_stepper_n_particles(s), levels[level - 1].name,
         ms_stepper_get_path(s) == MS_PATH_DENSE ? "dense" : "clusters", ms_stepper_n_clusters(s));
  printf("warmup_periods = %g\n", warmup);
  printf("periods = %g\ncreate_cpu_s = %.3f\ncpu_s_per_period = %.3f\n", periods, create_s,
         run / periods);
  printf("cpu_s_per_swimmer_period = %.4f\n", run / periods / S);
  printf("peak_mb = %.1f\nestimate_mb = %.1f\n", peak_mb(),
         ms_stepper_memory_estimate(s) / 1048576.0);
  printf("steps = %llu\nrhs_evals = %llu\nrejected = %llu\n",
         (unsigned long long)(ms_stepper_steps(s) - steps0),
         (unsigned long long)(ms_stepper_rhs_evals(s) - rhs0),
         (unsigned long long)(ms_stepper_rejected_steps(s) - rej0));
  ms_profile prof;
  ms_stepper_get_profile(s, &prof);
  printf(
      "profile_magnetics_s = %.3f\nprofile_links_s = %.3f\nprofile_mobility_s = %.3f\n"
      "profile_jacobian_s = %.3f\nprofile_linear_algebra_s = %.3f\nprofile_checks_s = %.3f\n"
      "profile_total_s = %.3f\n",
      prof.magnetics - cprof0.magnetics, prof.links - cprof0.links, prof.mobility - cprof0.mobility,
      prof.jacobian - cprof0.jacobian, prof.linear_algebra - cprof0.linear_algebra,
      prof.checks - cprof0.checks, prof.total - cprof0.total);
  ms_path_profile pprof;
  if (ms_stepper_get_path_profile(s, &pprof) == MS_OK)
    printf(
        "path_clusters_s = %.3f\npath_sample_s = %.3f\npath_far_s = %.3f\npath_other_s = %.3f\n"
        "couplings = %llu\n",
        pprof.clusters - prof0.clusters, pprof.sample - prof0.sample, pprof.far - prof0.far,
        pprof.other - prof0.other, (unsigned long long)(pprof.couplings - prof0.couplings));
  ms_stepper_destroy(s);
  ms_fluid_destroy(fluid);
  for (int k = 0; k < S; k++) ms_swimmer_destroy(sw[k]);
  free(sw);
  ms_field_destroy(field);
  return 0;
}
