/* The main job: simulates one swimmer (the paper's defaults: Mn = 10,
 * Sp = 3, h0 = 1, N = 15, R = 6a, planar field, full FCM, implicit BDF2)
 * period by period until its scaled speed U = V / (L omega) has converged,
 * with progress on stderr, and prints a summary of `key = value` lines.
 * V is the velocity of the tethered sphere's centre along -x, averaged over
 * one field period. --output records the run with the library's trajectory
 * writer. */
#include "swim_options.h"

/* --output: the library's writer at frames_per_period frames a field
 * period, from the start; ex_sim_period then advances through it. */
static int open_output(const swim_options *o, ex_sim *s) {
  ms_trajectory_params p;
  ms_trajectory_params_default(&p);
  p.formats = o->output_formats;
  p.fields = o->output_fields;
  p.interval = s->T / o->frames_per_period;
  char msg[256];
  if (ms_trajectory_create(&p, s->st, o->output, &s->traj, msg, sizeof msg) != MS_OK) {
    fprintf(stderr, "swim: --output=%s: %s\n", o->output, msg);
    return 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  swim_options o;
  int pr = swim_parse(argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  ex_sim s;
  int rc = 1;
  if (ex_sim_create(&o.c, &s) != MS_OK) goto done;
  s.quiet = o.quiet;
  if (o.output && open_output(&o, &s)) goto done;
  double t0 = ex_now(), U, U_prev;
  int periods, converged;
  if (ex_sim_converge(&s, o.min_periods, o.periods, o.converge, &U, &U_prev, &periods,
                      &converged) != MS_OK)
    goto done;
  double wall = ex_now() - t0;
  static const char *const lv[] = {"", "forces", "torques", "full"};
  /* the scene is built in the paper's units; every number below is in them */
  printf("units = lengths in bead radii a, times in 1/omega, viscosity eta, mu0: all 1\n");
  printf("field = %s\nlevel = %s\nbackend = %s\nstepper = %s\n",
         o.c.field == MS_FIELD_PLANAR ? "planar" : "rotating", lv[o.c.level],
         o.c.backend == MS_FLUID_UNBOUNDED ? "unbounded" : "periodic",
         o.c.method == MS_METHOD_IMPLICIT ? "implicit" : "explicit");
  printf("Mn = %g\nSp = %g\nh0 = %g\nN = %d\nR = %.6g\nL = %.10g\n", o.c.Mn, o.c.Sp, o.c.h0, o.c.N,
         s.sp.sphere_radius, s.L);
  printf("tol = %.3g\ndt = %.6g\nsteps_per_period = %.6g\n", o.c.tol, ms_stepper_dt(s.st),
         (double)ms_stepper_steps(s.st) / periods);
  printf("U = %.7f\nU_previous_period = %.7f\nconverged = %s\nperiods = %d\n", U, U_prev,
         converged ? "yes" : "no", periods);
  printf("steps = %llu\nrejected_steps = %llu\nrhs_evals = %llu\njacobian_builds = %llu\n",
         (unsigned long long)ms_stepper_steps(s.st),
         (unsigned long long)ms_stepper_rejected_steps(s.st),
         (unsigned long long)ms_stepper_rhs_evals(s.st),
         (unsigned long long)ms_stepper_jacobian_builds(s.st));
  double rot, ten;
  ms_stepper_link_extremes(s.st, &rot, &ten);
  printf("max_length_error = %.3g\nmax_link_rotation = %.3g\nmax_tension_number = %.3g\n",
         ms_stepper_max_length_error(s.st), rot, ten);
  if (s.traj)
    printf("frames = %llu\n", (unsigned long long)ms_trajectory_frames(s.traj));
  printf("wall_s = %.3f\n", wall);
  if (converged) {
    rc = 0;
  } else {
    fprintf(stderr, "swim: U did not converge to %g in %d periods\n", o.converge, periods);
    rc = 3;
  }
done:
  ms_trajectory_destroy(s.traj);
  s.traj = NULL;
  ex_sim_destroy(&s);
  return rc;
}
