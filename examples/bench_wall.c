/* The cost of a step above the wall against an unbounded step at the same
 * level: Fig. 1's swimmer (Mn = 16, Sp = 3.5, h0 = 1.16, R/L = 0.129,
 * N = 15, planar field) in the unbounded fluid and with its sphere's centre
 * half a filament length above a no-slip wall (MS_FLUID_WALL), fixed steps
 * of T/1000. The two runs alternate in blocks of --steps steps, each
 * block's CPU time taken, and the fastest block of each is compared
 * (docs/performance.md). */
#include "support.h"

#include <math.h>
#include <stdio.h>

static double block(ex_sim *s, int steps, ms_status *st) {
  double c0 = ex_cpu();
  for (int k = 0; k < steps && *st == MS_OK; k++) *st = ms_stepper_step(s->st);
  return (ex_cpu() - c0) / steps;
}

int main(int argc, char **argv) {
  int rounds = 6, steps = 100;
  double height = 0.5;
  const ex_opt opts[] = {
      {"rounds", EX_INT, &rounds, .help = "blocks per run, alternated", .min = 1,
       .bounds = EX_GE_MIN},
      {"steps", EX_INT, &steps, .help = "steps per block", .min = 1, .bounds = EX_GE_MIN},
      {"height", EX_DOUBLE, &height, .help = "the sphere's centre above the wall, in L",
       .min = 0.2, .bounds = EX_GE_MIN},
      EX_OPT_END};
  const ex_cli cli = {"bench_wall",
                      "CPU time of a step above a wall against an unbounded step, for the\n"
                      "forces and the forces + torques levels.",
                      opts, NULL};
  int r = ex_cli_parse(&cli, argc, argv);
  if (r != EX_CLI_RUN) return ex_cli_exit(r);
  printf("level  unbounded_ms  wall_ms  ratio\n");
  const ms_fcm_level levels[2] = {MS_FCM_FORCES, MS_FCM_TORQUES};
  for (int l = 0; l < 2; l++) {
    ex_config c;
    ex_config_default(&c);
    c.level = levels[l];
    c.Sp = 3.5;
    c.Mn = 16;
    c.h0 = 1.16;
    c.R_over_L = 0.129;
    c.dt = 2 * M_PI / 1000;
    ex_sim u, w;
    if (ex_sim_create(&c, &u) != MS_OK || ex_sim_create(&c, &w) != MS_OK) return 1;
    const double centre[3] = {0, 0, height * w.L}, id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    ex_config cw = c;
    cw.backend = MS_FLUID_WALL;
    if (ms_swimmer_place(w.sw, centre, id) != MS_OK || ex_sim_switch(&w, &cw) != MS_OK) return 1;
    double best_u = INFINITY, best_w = INFINITY;
    ms_status st = MS_OK;
    for (int k = 0; k < rounds && st == MS_OK; k++) {
      best_u = fmin(best_u, block(&u, steps, &st));
      best_w = fmin(best_w, block(&w, steps, &st));
    }
    if (st != MS_OK) {
      fprintf(stderr, "bench_wall: %s\n", ms_status_name(st));
      return 1;
    }
    printf("%-7s %12.3f %8.3f %6.2f\n", ex_level_name(c.level), 1e3 * best_u, 1e3 * best_w,
           best_w / best_u);
    ex_sim_destroy(&u);
    ex_sim_destroy(&w);
  }
  return 0;
}
