/* The stepper's parts, each with one owner:
 *   scene  the swimmers flattened, built at create, read only after
 *          (stepper_scene.c)
 *   state  the accepted state, its history and the work counters: all a
 *          checkpoint or a rollback keeps (stepper_state.c)
 *   rhs    the dipole solvers and the buffers of one right-hand side:
 *          forces and torques, and the velocities they give
 *          (stepper_rhs.c)
 *   imp    the implicit method's mobility, force Jacobian, Newton
 *          iteration and Newton matrix, and its trial states
 *          (stepper_implicit.c)
 *   exp    the explicit method's new state (stepper_explicit.c)
 *   prof   seconds per phase, added at the phase boundaries of the step
 *          logic (the numerical units do not time themselves)
 * stepper_handle.c holds the handle, the driver and the getters. Functions that
 * read a trial state take it as arguments; members are for what persists
 * between calls. */
#ifndef MS_STEPPER_INTERNAL_H
#define MS_STEPPER_INTERNAL_H

#include "internal.h"
#include "jacobian.h"
#include "magnetics.h"
#include "mobility.h"
#include "newton.h"
#include "newton_matrix.h"
#include "scene.h"
#include "workspace.h"

#include <magswim/stepper.h>

#include <stdint.h>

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

/* Profile phases (ms_profile's fields, in order). */
enum { MS__P_MAG, MS__P_LINKS, MS__P_MOBILITY, MS__P_JACOBIAN, MS__P_LINALG, MS__P_CHECKS,
       MS__P_TOTAL, MS__P_N };

typedef struct ms__profile {
  double t[MS__P_N]; /* seconds */
} ms__profile;

/* A phase boundary: t0 = ms__clock() before the phase, then this after it. */
static inline void ms__prof_add(ms__profile *p, int phase, double t0) {
  p->t[phase] += ms__clock() - t0;
}

typedef struct ms__stepper_scene {
  /* borrowed */
  size_t nswim;
  ms_swimmer **swimmers; /* a copy of the caller's list */
  const ms_field *field;
  ms_fluid *fluid;
  /* the flattened scene (scene.h) and the links' tension stiffnesses */
  ms__scene sc;
  double *penalty;
  size_t np, ndof;   /* particles, unknowns (6 np) */
  double min_radius;
  double period;     /* the field's */
  double mu0;        /* the field's permeability */
  int wall_check;    /* a wall fluid: every centre stays at least its radius above z = 0 */
  double *unit;      /* ndof: the unit of each unknown (the smallest radius for a
                        position, one radian for a rotation): every norm and the
                        Newton matrix see the unknowns in these units, so that a
                        scene and its rescaled copy take the same steps */
  ms__wksp wk;
} ms__stepper_scene;

typedef struct ms__state {
  double t, dt;
  double ck_step[2]; /* checkpoints: the dt and tol a state was saved with (the
                        state holds these, not dt: a restoring stepper keeps its own) */
  double last_h;  /* size of the last accepted step (0 before the first) */
  double last_h2; /* the one before */
  double h_next;  /* the adaptive controller's next step */
  int hist;       /* implicit increments valid since the last (re)start */
  uint64_t steps, rhs_evals, jac_builds, rejected;
  double max_len_err;
  double max_rotation, max_tension; /* link diagnostics over accepted states */
  double *pos, *axes;               /* 3np, 9np */
  /* explicit history: state and velocities of the previous step */
  double *prev_pos, *prev_axes, *prev_vel, *prev_rot;
  /* implicit history: the last two increments (dY_i, psi_i) per particle */
  double *inc, *inc2; /* ndof */
  double *vel, *rot;  /* the last velocities (ms_stepper_last_velocities) */
} ms__state;

typedef struct ms__rhs {
  ms__mag *mag;       /* the scene's dipoles */
  ms__mag **mag_solo; /* implicit with several swimmers: each swimmer's dipoles alone */
  double *force, *torque, *vel, *rot; /* 3np each */
  double *mag_copy; /* if set (the trajectory writer), ms__stepper_forces copies the
                       magnetic forces (3np) here before adding the elastic ones */
} ms__rhs;

typedef struct ms__implicit {
  ms__mobility *mob;        /* the fluid's, frozen once an attempt */
  ms__jacobian *jac;        /* K, with the cached magnetic part */
  ms__newton *newton;       /* the iteration */
  ms__newton_matrix *nmat;  /* its linear solver */
  double *u, *u_hist, *pred; /* ndof: the iterate, the history term, the predictor */
  double *gen, *w;           /* ndof: generalised forces and velocities */
  double *xpos, *xaxes;      /* the state extrapolated to the new time (the mobility's) */
  double *tpos, *taxes;      /* a trial state */
  double tn, ch;             /* the attempt under way: new time, c h */
} ms__implicit;

/* Forcing of a stepper by the rest of a larger scene (the clustered path,
 * lib/swarm.c): at time t, the generalised velocity w (6np, per particle
 * (V, Omega)) added to the mobility's in the implicit residual, and the
 * external magnetic field H (3np) and its gradient G (9np) at the
 * particles added in every force evaluation; an output passed NULL is not
 * wanted. Known functions of time, not of the state. */
typedef ms_status (*ms__ext_fn)(void *ctx, double t, double *w, double *H, double *G);

typedef struct ms__external {
  ms__ext_fn fn; /* NULL: none */
  void *ctx;
  double *w, *H, *G; /* 6np, 3np, 9np, reserved with the stepper's buffers */
} ms__external;

/* State a path above the handle keeps besides the whole scene's (the
 * clustered path's clusters and history), carried by the checkpoints after
 * the scene's state through these hooks (set by stepper_path.c). */
typedef struct ms__path_state {
  size_t (*bytes)(const ms_stepper *s);
  void (*save)(const ms_stepper *s, unsigned char *b);
  ms_status (*load)(ms_stepper *s, const unsigned char *b); /* message in s->msg */
} ms__path_state;

typedef struct ms__explicit {
  double *pos, *axes; /* the new state */
} ms__explicit;

struct ms_stepper {
  ms_stepper_params p;
  char msg[MS_MSG_LEN];
  ms_progress_fn progress;
  void *progress_user;
  ms__stepper_scene scene;
  ms__state st;
  ms__rhs rhs;
  ms__implicit imp;
  ms__explicit exp;
  ms__profile prof;
  ms__external ext;  /* forcing by the rest of a scene (a cluster's stepper) */
  struct ms__swarm *swarm; /* the clustered path (stepper_path.c): this handle then
                              holds the whole scene's state, the clusters step it */
  double mem_estimate;     /* bytes, ms_stepper_memory_estimate() */
  const ms__path_state *path_state; /* NULL on the dense path */
  void *snapshot;    /* the whole state at the start of a step */
  ms__wksp wk;       /* the buffers of st, rhs, imp, exp and the snapshot */
};

/* ---- stepper_handle.c (below the path choice of stepper_path.c) ---- */

/* What ms__stepper_create_dense builds: the dense coupled method, with an
 * optional forcing (fn, ctx); or, with shell set, only the scene, the
 * state and the right-hand side of the whole scene, for the clustered path
 * to step (no implicit units, nothing of size n^2). */
typedef struct ms__create_opts {
  ms__ext_fn fn;
  void *ctx;
  int shell;
} ms__create_opts;

ms_status ms__stepper_create_dense(const ms_stepper_params *p, const ms__create_opts *o,
                                   ms_swimmer *const *swimmers, size_t nswim,
                                   const ms_field *field, ms_fluid *fluid, ms_stepper **out,
                                   char *msg);
void ms__stepper_free(ms_stepper *s);
ms_status ms__stepper_step_dense(ms_stepper *s);
ms_status ms__stepper_advance_dense(ms_stepper *s, double t_end);

/* The bytes the dense coupled method reserves for these swimmers (its
 * matrices of 6n x 6n dominate), before anything is allocated. */
double ms__stepper_dense_bytes(const ms_stepper_params *p, const ms_fluid_params *fp,
                               ms_swimmer *const *swimmers, size_t nswim);

/* ---- stepper_scene.c ---- */

/* Flattens the swimmers into sc->sc and the penalties (sc->field, p set).
 * MS_ERR_NOMEM, or a link refused by ms__elastica_validate (msg). */
ms_status ms__scene_build(ms__stepper_scene *sc, const ms_stepper_params *p,
                          ms_swimmer *const *sw, char *msg);
void ms__scene_release(ms__stepper_scene *sc);

/* The swimmers' positions and axes into (pos, axes), and back. */
void ms__scene_gather(const ms__stepper_scene *sc, double *pos, double *axes);
void ms__scene_scatter(const ms__stepper_scene *sc, const double *pos, const double *axes);

/* Checks a candidate state reached after time t: finite, length error
 * within length_tol, no touching particles, none touching a wall. */
ms_status ms__scene_check(const ms__stepper_scene *sc, double length_tol, double t,
                          const double *pos, const double *axes, double len_err, char *msg);

/* ---- stepper_rhs.c ---- */

/* The forces (magnetic + elastic) and elastic torques at the state
 * (pos, axes) and time t into (force, torque); the largest relative length
 * error into *len_err. Counts one right-hand-side evaluation. */
ms_status ms__stepper_forces(ms_stepper *s, const double *pos, const double *axes, double t,
                             double *force, double *torque, double *len_err);

/* ms__scene_check on the stepper's scene, timed as a check. */
ms_status ms__stepper_check_state(ms_stepper *s, const double *pos, const double *axes,
                                  double len_err);

/* ---- stepper_state.c ---- */

/* The trial state (pos, axes) for increments scale * u from the accepted
 * state: Y_i + scale dY_i, every axis rotated by scale phi_i. */
void ms__state_trial(const ms__state *st, size_t np, const double *u, double scale, double *pos,
                     double *axes);

/* Accepts (pos, axes) as the new state after a step of size h, and writes
 * it into the swimmers. */
void ms__stepper_accept(ms_stepper *s, const double *pos, const double *axes, double h,
                        double len_err);

/* The state as bytes: ms__state_bytes of it (with or without the cached
 * magnetic Jacobian), written to (load = 0) or read from (load = 1) buf,
 * in the checkpoint's order. */
size_t ms__state_bytes(ms_stepper *s, int with_kmag);
void ms__state_copy(ms_stepper *s, void *buf, int load, int with_kmag);

/* Whether a state read from elsewhere can be continued from (message in
 * s->msg otherwise). The tension penalties are part of the state (a
 * stepper derives them from the field's peak after its t0, which a
 * restored run must not re-derive). */
ms_status ms__state_plausible(ms_stepper *s);

/* Around a step, or a call that must not change the state: begin takes
 * the snapshot; end with a failure status puts the whole state back, the
 * magnetic Jacobian included, keeping the work counters, and writes it
 * back into the swimmers (nothing with MS_OK). ms__stepper_put_back
 * restores the snapshot keeping the work counters. */
void ms__stepper_begin(ms_stepper *s);
void ms__stepper_end(ms_stepper *s, ms_status st);
void ms__stepper_snapshot(ms_stepper *s);
void ms__stepper_put_back(ms_stepper *s);

/* ---- the methods ---- */

ms_status ms__step_explicit(ms_stepper *s, double h);
ms_status ms__step_implicit(ms_stepper *s, double h);
/* One accepted adaptive step (implicit, p.tol > 0) of at most h_limit. */
ms_status ms__step_adaptive(ms_stepper *s, double h_limit);

#endif
