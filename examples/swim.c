/* The main job: simulates one swimmer (the paper's defaults: Mn = 10,
 * Sp = 3, h0 = 1, N = 15, R = 6a, planar field, full FCM, implicit BDF2)
 * period by period until its scaled speed U = V / (L omega) has converged,
 * with progress on stderr, and prints a summary of `key = value` lines.
 * V is the velocity of the tethered sphere's centre along -x, averaged over
 * one field period. */
#include "swim_options.h"

#include <math.h>
#include <stdlib.h>

typedef struct trajectory {
  FILE *f;
  int every;
  double *pos, *ax;
} trajectory;

/* One extended-XYZ frame: species B (bead) or S (sphere), position, radius
 * and the body axis t. */
static void write_frame(const ex_sim *s, trajectory *tr) {
  ms_swimmer_get_positions(s->sw, tr->pos, 3 * s->np);
  ms_swimmer_get_axes(s->sw, tr->ax, 9 * s->np);
  fprintf(tr->f, "%zu\nTime=%.10g Properties=species:S:1:pos:R:3:radius:R:1:t:R:3\n", s->np,
          ms_stepper_time(s->st));
  for (size_t i = 0; i < s->np; i++) {
    int sphere = i + 1 == s->np;
    fprintf(tr->f, "%s %.10g %.10g %.10g %.6g %.8g %.8g %.8g\n", sphere ? "S" : "B", tr->pos[3 * i],
            tr->pos[3 * i + 1], tr->pos[3 * i + 2],
            sphere ? s->sp.sphere_radius : s->sp.bead_radius, tr->ax[9 * i], tr->ax[9 * i + 1],
            tr->ax[9 * i + 2]);
  }
}

static void frame_hook(ex_sim *s, uint64_t steps, void *user) {
  trajectory *tr = user;
  if (steps % (uint64_t)tr->every == 0) write_frame(s, tr);
}

int main(int argc, char **argv) {
  swim_options o;
  int pr = swim_parse(argc, argv, &o);
  if (pr != EX_CLI_RUN) return ex_cli_exit(pr);
  ex_sim s;
  trajectory tr = {0};
  int rc = 1;
  if (ex_sim_create(&o.c, &s) != MS_OK) goto done;
  s.quiet = o.quiet;
  if (o.output) {
    tr.f = fopen(o.output, "w");
    tr.pos = malloc(3 * s.np * sizeof(double));
    tr.ax = malloc(9 * s.np * sizeof(double));
    if (!tr.f || !tr.pos || !tr.ax) {
      fprintf(stderr, "swim: cannot write %s\n", o.output);
      goto done;
    }
    tr.every = o.output_every ? o.output_every : (int)(s.T / (20 * ms_stepper_dt(s.st)) + 0.5);
    if (tr.every < 1) tr.every = 1;
    write_frame(&s, &tr);
    s.on_step = frame_hook;
    s.on_step_user = &tr;
  }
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
  printf("wall_s = %.3f\n", wall);
  if (converged) {
    rc = 0;
  } else {
    fprintf(stderr, "swim: U did not converge to %g in %d periods\n", o.converge, periods);
    rc = 3;
  }
done:
  if (tr.f) fclose(tr.f);
  free(tr.pos);
  free(tr.ax);
  ex_sim_destroy(&s);
  return rc;
}
