/* Two comoving swimmers (Keaveny & Maxey 2008, Sec. III B and III C):
 * the scene, the measurement of speeds, repulsion and precession over a
 * window of whole periods, the isolated swimmer they are compared with,
 * whose sweeps (pair_sweep.h) Figs. 2, 4, 5, 7 and 8 are drawn from. Public
 * API only (through support.h). The isolated swimmer is in pair_isolated.c,
 * the accumulation along accepted steps in pair_track.c, the runs and their
 * windows in pair_run.c.
 *
 * Conventions (docs/model.md#pairs, farfield.h):
 * - Swimmer 0 is the one at lower z (side by side, separation (0, 0, h)) or
 *   the front one (one behind the other, separation (d, 0, 0): the pair
 *   swims towards -x, so the swimmer at smaller x leads).
 * - The separation is the distance between the two tethered spheres'
 *   centres; theta is atan2(r_z, r_y) of r = Y_sphere,1 - Y_sphere,0,
 *   increasing in the sense the rotating field (26) turns.
 * - Every speed is scaled by L omega. */
#ifndef EXAMPLES_PAIR_H
#define EXAMPLES_PAIR_H

#include "support.h"

#include <stddef.h>
#include <stdint.h>

typedef enum pair_layout {
  PAIR_SIDE = 0,       /* separation (0, 0, h) */
  PAIR_CONSECUTIVE = 1 /* separation (d, 0, 0), swimmer 0 in front */
} pair_layout;

/* The swimmer, fluid and stepper shared by the isolated run and the pair
 * (the field is the run's), and how the isolated run is judged. */
typedef struct pair_config {
  ex_config swimmer;                    /* level, Mn, Sp, h0, N, R, tol: the examples' defaults with
                                           adaptive steps at tol = 3e-5 (swim's default) */
  int iso_min_periods, iso_max_periods; /* isolated run to convergence [4, 12] */
  double iso_converge;                  /* relative change of U per period that ends it [1e-4] */
  int iso_samples;                      /* equally spaced states for the period mean of G^T [200] */
  ms_stepper_path path;                 /* the pairs' stepping path, default parameters otherwise
                                           [MS_PATH_AUTO: dense for two swimmers] */
} pair_config;

void pair_config_default(pair_config *c);

/* One isolated swimmer in one field, run from the straight start until its
 * speed per period has converged, then over one more period sampled at
 * iso_samples equally spaced true states for the period mean of its
 * effective force dipole (A1)-(A3). Its final state (positions, axes and
 * time) starts the pairs, so each pair begins on the isolated orbit. */
typedef struct pair_isolated {
  ms_field_kind field;
  ms_swimmer_params sp;
  ms_field_params fp;
  double eta, L, T;
  size_t np;           /* particles of one swimmer */
  double U_inf;        /* the speed over the sampled period */
  double U_conv;       /* the last period of the convergence run */
  int periods;         /* periods to converge */
  double GS[9], GA[9]; /* period means of the stresslet (A2) and antisymmetric part (A3) */
  double t;            /* time of the final state (a whole number of periods) */
  double *pos, *axes;  /* final state, 3 np and 9 np doubles (owned) */
  double wall_s;
} pair_isolated;

/* Runs the isolated swimmer; on failure prints the reason and returns it. */
ms_status pair_isolated_run(const pair_config *c, ms_field_kind field, pair_isolated *iso);
void pair_isolated_free(pair_isolated *iso);

/* Far-field predictions (27)-(30) from the isolated means, in units of
 * L omega, at separation s: repulsion (27)/(28) (each swimmer's share of
 * ds/dt, > 0 apart), precession (29) as U_perp (positive in the sense the
 * field turns: the negative of the y-velocity of farfield.h), and the
 * consecutive speed difference 2 |(30)| with the sign of (30) kept, i.e.
 * U_rear - U_front = -2 v(30) / (L omega). */
double pair_pred_repulsion(const pair_isolated *iso, double s);
double pair_pred_precession(const pair_isolated *iso, double s);
double pair_pred_difference(const pair_isolated *iso, double s);

/* How one pair is run. */
typedef struct pair_point {
  pair_layout layout;
  int coupling;    /* magnetic forces between beads of different swimmers [1] */
  double sep0;     /* initial sphere-sphere distance (h or d) */
  int straight;    /* 1: both start straight at t = 0 (placed with ms_swimmer_place);
                      0: both start on the isolated orbit, at its time [1] */
  int pre_periods; /* field periods before the window [3] */
  int window;      /* window length in periods of the motion relative to the
                      pair, even [4]: field periods, except side by side in the
                      rotating field, where the pair turns at dtheta/dt and the
                      relative period is 2 pi / (omega - dtheta/dt) */
  FILE *trace;     /* if set: one line per field period (time, separation,
                      per-period speeds, repulsion, theta) [NULL] */
} pair_point;

void pair_point_default(pair_point *p);

/* The measurement over the window [t_a, t_b] of whole periods of the
 * relative motion (speeds in L omega): difference quotients (displacement
 * over the window / window), and the same as Hann-weighted means (_hann),
 * which leak less from oscillations whose amplitude drifts with the
 * separation (pair_run.c, log_means). */
typedef struct pair_result {
  double U[2];      /* speed along -x of each sphere */
  double U_par;     /* repulsion: half the rate of change of the separation */
  double U_away[2]; /* CSV U_r0, U_r1: each swimmer's own displacement rate
                       along the separation, away from the other (sum 2 U_par) */
  double U_perp;    /* side by side: half the window mean of h dtheta/dt */
  double U_tan[2];  /* CSV U_theta0, U_theta1: each swimmer's own rate in the
                       yz plane normal to the separation, in the sense of
                       increasing theta (sum 2 U_perp) */
  double U_hann[2], U_par_hann, U_perp_hann; /* Hann-weighted means over the window */
  double lateral;                            /* CSV U_rel_x_or_yz: half the rate of the relative
                                                displacement normal to the initial separation:
                                                along x side by side (half the speed difference),
                                                its size in yz one behind the other */
  double sep_mid, sep_a, sep_b; /* separation at the middle, start, end of the window */
  double U_half[2], U_par_half, U_perp_half; /* the same over the first half-window */
  double U_pre[2], U_par_pre; /* the last pre-window field period (transient check) */
  double window_T;            /* window length in field periods */
  double turn;                /* theta(t_b) - theta(t_a) (side by side), radians */
  double phase_miss; /* relative phase advance over the window minus 2 pi window, radians */
  double min_gap;    /* smallest surface gap between particles of different
                        swimmers over all accepted states, in bead radii */
  double max_length_error;
  size_t clusters; /* of the stepper (ms_stepper_n_clusters) */
  uint64_t steps, rejected;
  double wall_s;
} pair_result;

/* Runs one pair. On failure prints a line naming the point and returns the status. */
ms_status pair_run(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                   pair_result *r);

/* Snapshots of both swimmers over one field period after the pre-run:
 * n_snap equally spaced true states, at t_k = t_a + k T / n_snap,
 * k = 0..n_snap. For each, every particle's centre relative to the midpoint
 * of the two spheres at that state (x, y, z) and at the first one (xa, ya,
 * za), and its radius, are written to out as CSV lines
 * "k,t_over_T,swimmer,particle,x,y,z,xa,ya,za,radius" after that header.
 * r receives the sampled period's measurement (a one-period window).
 * With traj (else NULL), the same states also go to the library's
 * trajectory writer, in absolute coordinates: traj names the file as
 * ex_output_formats() reads it. */
ms_status pair_snapshots(const pair_config *c, const pair_isolated *iso, const pair_point *p,
                         int n_snap, FILE *out, const char *traj, pair_result *r);

/* "planar" / "rotating", "side" / "consecutive". */
const char *pair_field_name(ms_field_kind f);
const char *pair_layout_name(pair_layout l);

#endif
