/* The stepper's state, shared by its units (stepper.c: handle and driver;
 * stepper_explicit.c; stepper_implicit.c; checkpoint.c). */
#ifndef MS_STEPPER_INTERNAL_H
#define MS_STEPPER_INTERNAL_H

#include "internal.h"
#include "magnetics.h"
#include "mobility.h"
#include "scene.h"

#include <magswim/stepper.h>

#include <stdint.h>

/* Profile phases (ms_profile's fields, in order). */
enum { MS__P_MAG, MS__P_LINKS, MS__P_MOBILITY, MS__P_JACOBIAN, MS__P_LINALG, MS__P_CHECKS,
       MS__P_TOTAL, MS__P_N };

/* The automatic Newton tolerance (ms_stepper_params.newton_tol = 0). With
 * fixed steps the iteration runs to near round-off of the positions. With
 * adaptive steps it stops at a thousandth of the local error tolerance:
 * the iteration contracts by 0.05-0.15 an iteration, so its remaining error
 * is below 2e-4 tol, invisible in the error estimate (which needs < tol/10)
 * and in U (the same U to 8 digits at tol = 1e-4, 6.4 residuals a step
 * instead of 9.9). */
#define MS_NEWTON_TOL_FIXED 1e-10
#define MS_NEWTON_TOL_ADAPTIVE 1e-3

/* The time is a double: a step h taken at time t moves it by
 * fl(t + h) - t, which differs from h by up to 2^-53 |t|, and by nothing at
 * all once |t| > 2^53 h. Steps are therefore refused where |t| exceeds
 * 2^32 of them: below that the time rounds each step by less than 2^-21
 * (5e-7) of itself, so the clock the field sees and the integrated state
 * stay in step. (2^32 steps of any size are more than any run takes; a run
 * that starts at a large time starts its clock at 0 instead, the field's
 * phase carrying the origin.) */
#define MS_TIME_STEPS_MAX 4294967296.0
static inline int ms__time_resolves(double t, double h) {
  return h > 0 && fabs(t) <= MS_TIME_STEPS_MAX * h;
}

struct ms_stepper {
  ms_stepper_params p;
  char msg[MS_MSG_LEN];
  /* borrowed */
  size_t nswim;
  ms_swimmer **swimmers;
  const ms_field *field;
  ms_fluid *fluid;
  ms_progress_fn progress;
  void *progress_user;
  /* the scene, flattened */
  ms__scene scene;
  double *penalty; /* nlinks tension stiffnesses */
  ms__mag *mag;
  ms__mag **mag_solo; /* nswim > 1: each swimmer's dipoles alone (Jacobian) */
  ms__mobility *mob; /* implicit: the fluid's mobility, frozen once a step */
  int wall_check; /* a wall fluid: every centre stays at least its radius above z = 0 */
  size_t np;
  double min_radius;
  double period;
  double mu0;        /* the field's permeability */
  /* accepted state */
  double t, dt;
  uint64_t steps, rhs_evals, jac_builds, rejected;
  double max_len_err;
  double max_rotation, max_tension; /* link diagnostics over accepted states */
  double prof[MS__P_N]; /* seconds per phase */
  double *pos, *axes; /* 3np, 9np */
  double last_h;      /* size of the last accepted step (0 before the first) */
  /* explicit history: state and velocities of the previous step */
  double *prev_pos, *prev_axes, *prev_vel, *prev_rot;
  /* implicit history: the last two increments (dY_i, psi_i) per particle
   * (6np each), the step before the last, how many increments are valid
   * since the last (re)start, and the adaptive controller's next step */
  double *inc, *inc2;
  double last_h2, h_next;
  int hist;
  /* last velocities (what ms_stepper_last_velocities reports) */
  double *vel, *rot;
  /* scratch, sized at create */
  double *force, *torque, *gen, *w;    /* 3np, 3np, 6np, 6np */
  double *tpos, *taxes;                /* trial state 3np, 9np */
  double *xpos, *xaxes;                /* extrapolated state for the mobility */
  /* implicit: force Jacobian, Newton matrix (LU) */
  size_t ndof;                          /* 6np */
  double *K, *Kmag, *J;                 /* ndof x ndof, column-major */
  float *Jf, *rf;                       /* J in single precision (ndof^2), a vector (ndof) */
  float *Kf;                            /* one swimmer's block of K in single */
  int *ipiv;
  int lu_single;                        /* the factorisation in ipiv is that of Jf */
  int have_kmag;                        /* Kmag holds a magnetic Jacobian */
  uint64_t kmag_age;                    /* steps since it was computed */
  /* a step that recomputes Kmag writes into the spare buffer and swaps, so
   * that a failed step can put the last good one back (kmag_guard: inside
   * a step; kmag_swapped: this step has swapped) */
  double *Kmag_spare;
  int kmag_guard, kmag_swapped;
  double ck_step[2];                    /* checkpoints: the dt and tol a state was saved with */
  double *u, *du, *res, *u_hist, *pred, *u_try, *res_try; /* ndof */
  double *fd_plus, *fd_minus;           /* 3np */
  void *snapshot;                       /* state at the start of a step */
  double *mag_copy; /* if set (the trajectory writer), ms__stepper_forces copies the
                       magnetic forces (3np) here before adding the elastic ones */
};

/* Forces (magnetic + elastic) and elastic torques at a state, into
 * s->force / s->torque; the largest relative length error into *len_err.
 * Counts one right-hand-side evaluation. */
ms_status ms__stepper_forces(ms_stepper *s, const double *pos, const double *axes, double t,
                             double *len_err);

/* Checks a candidate state: finite, length error within tolerance, no
 * touching particles, none touching a wall. Sets the message on failure. */
ms_status ms__stepper_check_state(ms_stepper *s, const double *pos, const double *axes,
                                  double len_err);

/* Accepts (pos, axes) as the new state after a step of size h. */
void ms__stepper_accept(ms_stepper *s, const double *pos, const double *axes, double h,
                        double len_err);

/* Size of, and copy to (restore = 0) or from (restore = 1) a buffer of, the
 * integrator state without the cached magnetic Jacobian (which a step never
 * overwrites in place, see Kmag_spare), for rolling back a failed step. */
size_t ms__stepper_snapshot_size(ms_stepper *s);
void ms__stepper_snapshot(ms_stepper *s, void *buf, int restore);

/* Around a step, or a call that must not change the state: begin takes
 * the snapshot; end with a failure status puts the whole state back, the
 * magnetic Jacobian included, keeping the work counters, and writes it
 * back into the swimmers (nothing with MS_OK). */
void ms__stepper_begin(ms_stepper *s);
void ms__stepper_end(ms_stepper *s, ms_status st);
/* Restores the snapshot in s->snapshot (taken by ms__stepper_snapshot),
 * keeping the work counters, for diagnostics that must not change the run. */
void ms__stepper_put_back(ms_stepper *s);

/* Writes the stepper's state back into the swimmers. */
void ms__stepper_scatter(ms_stepper *s);

/* Rotates every axis of a frame by the rotation vector phi (Rodrigues), then
 * re-orthonormalises (Gram-Schmidt in the order t, p; q = t x p). */
void ms__rotate_frame(const double phi[3], const double in[9], double out[9]);

/* Gram-Schmidt: t normalised, p made orthogonal to t and normalised, q = t x p. */
void ms__orthonormalise(double axes[9]);

/* Implicit method internals, exposed for the tests: the trial state
 * (pos, axes) for increments scale * u, and the force Jacobian
 * K = d(F, tau)/du at the trial state of u and time t, into s->K
 * (column-major, ndof x ndof). */
void ms__implicit_trial_state(const ms_stepper *s, const double *u, double scale, double *pos,
                              double *axes);
ms_status ms__implicit_force_jacobian(ms_stepper *s, double t, const double *u);

ms_status ms__step_explicit(ms_stepper *s, double h);
ms_status ms__step_implicit(ms_stepper *s, double h);
/* One accepted adaptive step (implicit, p.tol > 0) of at most h_limit. */
ms_status ms__step_adaptive(ms_stepper *s, double h_limit);

#endif
