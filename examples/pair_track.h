/* The accumulation along accepted steps of a two-swimmer run (pair_run.c):
 * the progress callback of the stepper updates the sphere centres, the
 * unwrapped angle of the separation, the arc swept and each swimmer's own
 * displacements, the smallest gap, and, while logging, every state. */
#ifndef EXAMPLES_PAIR_TRACK_H
#define EXAMPLES_PAIR_TRACK_H

#include <magswim/magswim.h>

#include <stddef.h>
#include <stdint.h>

/* Accumulated along accepted states by the progress callback. */
typedef struct pair_track {
  double t;               /* time of the state */
  double c[2][3];         /* sphere centres now */
  double theta;           /* unwrapped angle of r in the yz plane */
  double arc;             /* sum of h dtheta (trapezoid in h) */
  double away[2], tan[2]; /* each swimmer's displacement along e and along x x e */
} pair_track;

typedef struct pair_tracker {
  ms_swimmer *sw[2];
  size_t np;
  double *pos[2]; /* 3 np each */
  double radius_bead, radius_sphere;
  pair_track now;
  pair_track last_period; /* the state at the last whole field period */
  pair_track *log;        /* every accepted state of the window, when logging */
  size_t nlog, caplog;
  int logging;
  double min_gap;
  ms_status err;
} pair_tracker;

/* Distance of two points. */
double pair_dist3(const double a[3], const double b[3]);

/* The separation of the spheres in a state. */
double pair_sep_of(const pair_track *a);

/* Appends the current state to the log (k->err on failure). */
void pair_tracker_log(pair_tracker *k);

/* Starts at the swimmers' current state: theta from the separation, the
 * sums at 0, the smallest gap from the current positions. */
void pair_tracker_start(pair_tracker *k);

/* The stepper's progress callback (user = the pair_tracker): one accepted step. */
ms_status pair_tracker_on_step(double t, double t_end, uint64_t steps, void *user);

#endif
