/**
 * @file stepper.h
 * @brief Time integration of a scene: one or more swimmers in one field and
 *        one fluid (eqs. 1-2 and 19-22).
 *
 * At every evaluation the stepper solves the induced dipoles (3-5), the link
 * forces and torques (6-11) and the mobility problem (12-18), and moves the
 * particles: dY/dt = V, d(t, p, q)/dt = Omega x (t, p, q).
 *
 * Two methods share the handle:
 * - MS_METHOD_IMPLICIT (default): BDF2, started with one backward-Euler
 *   step, solved by a modified Newton iteration in which the link forces and
 *   the magnetic forces are implicit and the mobility is frozen over the step
 *   at the state extrapolated to the new time (second order overall). By
 *   default the steps are adaptive (ms_stepper_params::tol = 3e-5): a few
 *   hundred per period, set by accuracy.
 * - MS_METHOD_EXPLICIT: the paper's explicit stiffly stable second-order
 *   scheme (its ref. [22]), started with one Euler step. Stable only for
 *   steps below the stiffest link mode's time scale (about 3.2e-7 / omega,
 *   5e-8 of a period, at the paper's parameters): a reference for short
 *   runs and tests.
 *
 * The stepper borrows the swimmers, the field and the fluid: they must
 * outlive it. After every accepted step it writes the new positions and axes
 * back into the swimmers, so ms_swimmer_get_positions() shows the current
 * state. A failed step (non-finite state, length error above tolerance,
 * touching particles, Newton not converging, a failing field callback)
 * returns a status and leaves the stepper and the swimmers at the last good
 * state, bit for bit: everything later steps depend on (time, history, the
 * cached magnetic Jacobian and its age, the step controller) is as it was,
 * and only the work counters (ms_stepper_rhs_evals(), ...) count the failed
 * attempts.
 *
 * Nothing allocates after ms_stepper_create() except the file checkpoint calls and the
 * ms_stepper_stiffness() diagnostic.
 */
#ifndef MAGSWIM_STEPPER_H
#define MAGSWIM_STEPPER_H

#include <magswim/export.h>
#include <magswim/field.h>
#include <magswim/fluid.h>
#include <magswim/status.h>
#include <magswim/swimmer.h>

#include <stddef.h>
#include <stdint.h>

MS_BEGIN_DECLS

/** Time integration method. */
typedef enum ms_method {
  MS_METHOD_IMPLICIT = 0, /**< BDF2 + modified Newton (default). */
  MS_METHOD_EXPLICIT = 1  /**< the paper's explicit second-order scheme. */
} ms_method;

/** Stepper parameters. Fill with ms_stepper_params_default() first. */
typedef struct ms_stepper_params {
  ms_method method;        /**< Default MS_METHOD_IMPLICIT. */
  double dt;               /**< time step, > 0: the step of fixed steps (tol = 0),
                                the first step of adaptive ones. 0 (the default)
                                means one field period / 1000 for the implicit
                                method; the explicit method has no default and
                                refuses 0. */
  double t0;               /**< initial time, finite, |t0| at most 2^32 steps dt
                                (the time is a double: far from 0 it cannot
                                follow small steps; start the clock near 0, the
                                field's phase setting the origin). Default 0. */
  double length_tol;       /**< largest relative link length error |D.t0 - l| / l
                                an accepted state may have, in (0, 0.5).
                                Default 1e-3 (the paper's bound). */
  double penalty_scale;    /**< tension penalty as a multiple of the default
                                24 kappa / l^3, > 0. Default 1. */
  int magnetic_cross_coupling; /**< 1: beads of different swimmers interact
                                    magnetically; 0: each swimmer alone (the
                                    paper's Sec. III C). Default 1. */
  double newton_tol;       /**< implicit: stop when the largest Newton update
                                of a position (in bead radii) or of a rotation
                                (radians) is below this, in (0, 1e-2); or 0
                                (default): automatic, 1e-10 with fixed steps
                                and tol / 1000 with adaptive steps. */
  int newton_max_iter;     /**< implicit: iterations before the Jacobian is
                                rebuilt and, failing again, the step is refused
                                with MS_ERR_NOCONV; in [2, 200]. Default 10. */
  double tol;              /**< implicit: > 0 for adaptive steps whose estimated
                                local error (largest over positions in bead radii
                                and rotations in radians) stays below tol, dt then
                                being the first step; 0 for fixed steps of dt.
                                In [0, 1e-2), and a nonzero newton_tol must be
                                below tol / 10. Default 3e-5, the recommended
                                setting (docs/choosing.md: U within 3.5e-4 in
                                about a third of the steps of fixed T/1000). The
                                explicit method takes fixed steps of dt and
                                ignores tol, as it ignores newton_tol. */
} ms_stepper_params;

/** Opaque stepper handle. */
typedef struct ms_stepper ms_stepper;

/**
 * Progress callback, called after each accepted step by ms_stepper_advance().
 * @param t     time reached. @param t_end target time. @param steps steps taken so far.
 * @param user  ms_stepper_set_progress's pointer.
 * @return MS_OK to continue; anything else stops the advance, which then
 *         returns MS_ERR_CALLBACK with the state at time t kept.
 * The callback must return: it must not throw a C++ exception (unwinding
 * through the library's C frames aborts or leaks) and must not longjmp out.
 * To stop a run, return a failure.
 */
typedef ms_status (*ms_progress_fn)(double t, double t_end, uint64_t steps, void *user);

/** @brief Fills p with the defaults listed in ms_stepper_params. */
MS_API ms_status ms_stepper_params_default(ms_stepper_params *p);

/** @brief Checks parameters as ms_stepper_create() does; msg (may be NULL) says what is wrong. */
MS_API ms_status ms_stepper_params_check(const ms_stepper_params *p, char *msg, size_t msglen);

/**
 * @brief Creates a stepper for a scene.
 * @param p        parameters (copied).
 * @param swimmers nswim >= 1 distinct swimmers, borrowed. Their particles are
 *                 numbered swimmer after swimmer (beads, then the sphere).
 * @param nswim    number of swimmers, >= 1 (MS_ERR_INVALID for 0).
 * @param field    the applied field, borrowed.
 * @param fluid    the fluid solver, borrowed; created for exactly these
 *                 particles (see ms_fluid_create_for_swimmers(); MS_ERR_SIZE
 *                 otherwise). One fluid serves one stepper at a time.
 * @param out      receives the handle, NULL on failure.
 * @return MS_OK; MS_ERR_NULL, MS_ERR_INVALID, MS_ERR_NONFINITE, MS_ERR_SIZE,
 *         MS_ERR_OVERLAP if particles of different swimmers touch,
 *         MS_ERR_LENGTH if the start already breaks length_tol, MS_ERR_NOMEM.
 *         ms_stepper_create_ex() says in words what failed.
 */
MS_API ms_status ms_stepper_create(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                                   size_t nswim, const ms_field *field, ms_fluid *fluid,
                                   ms_stepper **out);

/**
 * @brief ms_stepper_create() that also says why it failed.
 * @param p        parameters, as for ms_stepper_create().
 * @param swimmers the swimmers, as for ms_stepper_create().
 * @param nswim    their number, as for ms_stepper_create().
 * @param field    the field, as for ms_stepper_create().
 * @param fluid    the fluid, as for ms_stepper_create().
 * @param out      receives the handle, NULL on failure.
 * @param msg      out, may be NULL: one line ("" on success), e.g. which
 *                 parameter is out of range, or which two particles touch,
 *                 by their index in the scene and in their swimmer.
 * @param msglen   size of msg in bytes (the text is truncated to fit).
 * @return as ms_stepper_create().
 */
MS_API ms_status ms_stepper_create_ex(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                                      size_t nswim, const ms_field *field, ms_fluid *fluid,
                                      ms_stepper **out, char *msg, size_t msglen);

/** @brief Frees a stepper; NULL is a no-op. The borrowed objects are not touched. */
MS_API void ms_stepper_destroy(ms_stepper *s);

/**
 * @brief Takes one step: of dt with fixed steps, of the controller's size
 *        (ms_stepper_dt()) with adaptive ones.
 * The explicit method takes one step of dt. The implicit method with fixed
 * steps (tol = 0) advances by dt in one step when its Newton iteration
 * converges; an attempt that fails (no convergence, a non-finite or too
 * stretched or touching trial state) is retried at half the size, and the
 * pieces grow back by factors of two, down to dt / 4096. With adaptive steps
 * (tol > 0, the default) an attempt whose error estimate exceeds tol, or that
 * fails, is retried smaller, down to 1e-12 field periods. Retries are counted
 * by ms_stepper_rejected_steps().
 * @return MS_OK; MS_ERR_UNSTABLE (non-finite state), MS_ERR_LENGTH,
 *         MS_ERR_OVERLAP, MS_ERR_NOCONV, MS_ERR_CALLBACK (field callback),
 *         MS_ERR_LINALG; MS_ERR_INVALID (fixed steps) or MS_ERR_STATE
 *         (adaptive) when the time would be more than 2^32 steps from 0,
 *         where a double no longer follows the steps (see t0); on failure
 *         the state is the last accepted one and ms_stepper_last_error()
 *         explains.
 */
MS_API ms_status ms_stepper_step(ms_stepper *s);

/**
 * @brief Steps until the time reaches t_end, landing on it exactly: with fixed
 *        steps the last step is shortened when needed and the step size then
 *        returns to dt; adaptive steps never overshoot t_end.
 * @return as ms_stepper_step(); MS_ERR_INVALID if t_end is before the current
 *         time, or (fixed steps) more than 2^32 steps dt from 0, refused
 *         before any step.
 */
MS_API ms_status ms_stepper_advance(ms_stepper *s, double t_end);

/** @brief Sets (or with fn = NULL clears) the progress callback of ms_stepper_advance(). */
MS_API ms_status ms_stepper_set_progress(ms_stepper *s, ms_progress_fn fn, void *user);

/** @brief Current time. */
MS_API double ms_stepper_time(const ms_stepper *s);
/** @brief Accepted steps since creation (or since the restored state's creation). */
MS_API uint64_t ms_stepper_steps(const ms_stepper *s);
/** @brief Right-hand-side evaluations (force evaluations) so far. */
MS_API uint64_t ms_stepper_rhs_evals(const ms_stepper *s);
/** @brief Newton matrix factorisations so far (0 for the explicit method). */
MS_API uint64_t ms_stepper_jacobian_builds(const ms_stepper *s);
/** @brief Implicit step attempts that failed or (adaptive steps) exceeded tol, and were retried smaller. */
MS_API uint64_t ms_stepper_rejected_steps(const ms_stepper *s);
/** @brief Largest relative link length error seen on accepted states. */
MS_API double ms_stepper_max_length_error(const ms_stepper *s);
/**
 * @brief Largest link rotation and tension number seen on accepted states,
 *        the two small quantities the linearised links (eqs. 6-11) assume.
 * @param s the stepper.
 * @param max_rotation out, may be NULL: largest |theta| = sin of the relative
 *        rotation angle of a link's two frames (the linearisation errs by
 *        about its square over 6).
 * @param max_tension out, may be NULL: largest |lambda1| l^2 / kappa (the
 *        dropped lambda1 terms of (7)-(8) change shear and moments by at most
 *        about a tenth of it).
 */
MS_API ms_status ms_stepper_link_extremes(const ms_stepper *s, double *max_rotation,
                                          double *max_tension);

/** @brief Number of particles of the scene. */
MS_API size_t ms_stepper_n_particles(const ms_stepper *s);
/** @brief The step size in use: dt, or with adaptive steps the next step the controller will try. */
MS_API double ms_stepper_dt(const ms_stepper *s);
/** @brief The message of the last failure ("" if none); never NULL. */
MS_API const char *ms_stepper_last_error(const ms_stepper *s);

/**
 * @brief Velocities and rotation rates of the last step (3n each, may be NULL).
 * Explicit: those of the state the step started from. Implicit: those the
 * step used at its end (with the mobility of the extrapolated state).
 */
MS_API ms_status ms_stepper_last_velocities(const ms_stepper *s, double *vel, double *rot,
                                            size_t len);

/**
 * @brief Evaluates everything at the current state, without stepping.
 * Any output may be NULL; each non-NULL buffer has 3n doubles (stresslets 9n):
 * total force (magnetic + elastic) and elastic torque on each particle, the
 * induced moments, velocities, rotation rates and FCM stresslets from a fresh
 * fluid solve at this state. Counts as one right-hand-side evaluation.
 */
typedef struct ms_evaluation {
  double *force;     /**< 3n: F_mag + F_elas. */
  double *torque;    /**< 3n: tau_elas. */
  double *moment;    /**< 3n: induced dipoles m_n (zero for the sphere). */
  double *vel;       /**< 3n: V_n (17). */
  double *rot;       /**< 3n: Omega_n (18). */
  double *stresslet; /**< 9n: S_n (zero below MS_FCM_FULL). */
} ms_evaluation;

/**
 * @brief Evaluates forces, moments and velocities at the current state; see ms_evaluation.
 * @param s   the stepper.
 * @param out the buffers to fill (NULL members are skipped).
 * @param len the particle count n the buffers are sized for (MS_ERR_SIZE otherwise).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_SIZE; a force or fluid failure (message in
 *         ms_stepper_last_error()).
 */
MS_API ms_status ms_stepper_evaluate(ms_stepper *s, const ms_evaluation *out, size_t len);

/** Where a stepper's time went, in seconds of wall time since creation. */
typedef struct ms_profile {
  double magnetics;      /**< dipole solves and magnetic forces of right-hand sides. */
  double links;          /**< link forces and torques of right-hand sides. */
  double mobility;       /**< implicit: the step's mobility frozen, applied in the residuals
                              and formed for the Newton matrix; explicit: fluid solves. */
  double jacobian;       /**< force Jacobians: links (analytic), magnetic (differences). */
  double linear_algebra; /**< Newton matrix products and factorisations, solves, residuals. */
  double checks;         /**< state checks (finite, length error, contact). */
  double total;          /**< all of ms_stepper_step() and ms_stepper_advance(). */
} ms_profile;

/** @brief Copies the stepper's time profile into out (see ms_profile). */
MS_API ms_status ms_stepper_get_profile(const ms_stepper *s, ms_profile *out);

/**
 * @brief The stiffest rate of the scene at its current state: the largest
 *        |lambda| over the eigenvalues of the linearised dynamics
 *        d(V, Omega)/d(Y, phi) = M K (M the effective FCM mobility, K the
 *        Jacobian of the link and magnetic forces and torques).
 * The explicit method is stable for dt |lambda| below 4/3 when the stiffest
 * eigenvalue is real and negative (it is, for the link modes).
 * Allocates its own workspace (a few matrices of 6n x 6n): a diagnostic, not
 * for the stepping loop.
 * @param s          the stepper.
 * @param rate       out: largest |lambda| (1/time).
 * @param imag_ratio out, may be NULL: |Im lambda| / |lambda| of that eigenvalue.
 * @return MS_OK, MS_ERR_NULL, MS_ERR_NOMEM, MS_ERR_LINALG, or the status of
 *         the force or mobility evaluation.
 */
MS_API ms_status ms_stepper_stiffness(ms_stepper *s, double *rate, double *imag_ratio);

/** @brief Bytes needed by ms_stepper_save(). */
MS_API size_t ms_stepper_state_size(const ms_stepper *s);

/**
 * @brief Saves the complete integrator state (time, steps, positions, axes,
 *        history, warm starts and Jacobian) into buf, so that a stepper of the
 *        same scene restored from it continues bit-for-bit as this one would.
 * @param s   the stepper.
 * @param buf out: receives the state.
 * @param len at least ms_stepper_state_size() (MS_ERR_SIZE).
 */
MS_API ms_status ms_stepper_save(const ms_stepper *s, void *buf, size_t len);

/**
 * @brief Restores a state saved by ms_stepper_save() from a stepper of the
 *        same scene.
 *
 * The same scene: the same swimmers (particle count, radii,
 * susceptibilities, links and moduli), method, fluid (backend, level,
 * viscosity, box), field (kind, H0, h0, omega, phase, mu0; a callback field
 * by its kind, omega and mu0, the function being the caller's to keep the
 * same), penalty_scale, length_tol and magnetic_cross_coupling. Any
 * difference is refused with MS_ERR_FORMAT and a message naming it.
 *
 * The saved state carries the time, the step counters and diagnostics, the
 * positions and axes, the integration history, the cached magnetic
 * Jacobian and its age, the dipole solves' warm starts, the tension
 * penalties and the adaptive controller's next step. This stepper's own
 * parameters decide how the equations are solved from there on: dt, tol,
 * newton_tol and newton_max_iter (and the fluid's tolerances and grid). With
 * the settings the state was saved with, the run continues bit for bit;
 * with another dt or tol (a smaller step after a failure, say) it continues
 * from the saved state with the new settings, an adaptive controller
 * starting again from dt. t0 is ignored: the time is the saved one.
 * @return MS_OK; MS_ERR_FORMAT for a buffer of the wrong length
 *         (truncated or longer), a corrupt one, one of another scene, or
 *         one whose content is impossible (non-finite state, non-positive
 *         step, a time more than 2^32 steps from 0, non-orthonormal frames);
 *         nothing changes then. On success writes the restored positions
 *         and axes into the swimmers.
 */
MS_API ms_status ms_stepper_restore(ms_stepper *s, const void *buf, size_t len);

/**
 * @brief Writes the state to a file atomically, so an interrupted write
 *        never leaves a corrupt checkpoint.
 * The state goes to a temporary file of its own in the same directory,
 * `path.tmp.<pid>.<8 hex digits>` (created exclusively, so concurrent
 * writers, threads or processes, never share one), which is synced, renamed
 * over path, and the directory synced. Readers at any moment see either the
 * previous checkpoint or the new one, whole. A failed write removes its
 * temporary. A writer killed during the write (kill -9, power loss) can
 * leave its temporary behind: files named `path.tmp.*` beside path that no
 * running writer uses are such leftovers and can be deleted.
 * @return MS_OK, MS_ERR_IO (message names the file and the system error;
 *         also when the file is in place but its directory could not be
 *         synced), MS_ERR_NOMEM.
 */
MS_API ms_status ms_stepper_checkpoint_write(ms_stepper *s, const char *path);

/**
 * @brief Reads a checkpoint written by ms_stepper_checkpoint_write().
 * @return MS_OK; MS_ERR_IO if it cannot be read; MS_ERR_FORMAT if it is
 *         truncated, corrupt or from another scene (nothing changed).
 */
MS_API ms_status ms_stepper_checkpoint_read(ms_stepper *s, const char *path);

/* ---- The stepping path of a scene (additive to the parameters above) ---- */

/** The stepping path of a scene (ms_path_params::path). */
typedef enum ms_stepper_path {
  MS_PATH_AUTO = 0,    /**< chosen for the scene at creation (default): see ms_stepper_create_path(). */
  MS_PATH_DENSE = 1,   /**< the dense coupled method over the whole scene (6n x 6n matrices). */
  MS_PATH_CLUSTERS = 2 /**< clusters of close swimmers, each stepped by the dense method, the
                            clusters coupled by the far flow and field of the others, sampled
                            every coupling interval and extrapolated in time (docs/swarm.md). */
} ms_stepper_path;

/** Parameters of the path choice and of the clustered path. Fill with ms_path_params_default(). */
typedef struct ms_path_params {
  ms_stepper_path path;     /**< Default MS_PATH_AUTO. */
  double memory_limit;      /**< bytes the stepper may reserve, > 0: a scene whose estimate
                                 (ms_stepper_memory_estimate()) exceeds it is refused with
                                 MS_ERR_NOMEM and a message giving the estimate, before
                                 anything large is allocated. Default 4 GiB (4294967296). */
  double coupling_interval; /**< clusters: the longest interval between two samples of
                                 the far fields, in field periods, in (0, 1]; or 0: no
                                 limit. The intervals are adaptive below it (coupling_tol).
                                 Default 1/64. */
  double coupling_tol;      /**< clusters: the largest error an interval's extrapolated
                                 far flow may put into the positions (in bead radii, the
                                 smallest radius) and rotations (radians), estimated at its
                                 end against the sampled flow; an interval above it is
                                 taken again, smaller. >= 0; 0 (default): the stepper's
                                 tol, or 3e-5 with fixed steps. */
  int extrapolation;        /**< clusters: the highest order in time of the extrapolation
                                 of the samples over an interval, in [0, 3]; each interval
                                 takes the order up to it that the last samples allow the
                                 longest interval (docs/swarm.md, its section Stepping). Default 2. */
  int order;                /**< clusters: the multipole order of the far fields, in
                                 [0, 12]. Default 8 (docs/swarm.md: at order 4 the
                                 multipoles of swimmers side by side 1.5 L apart err by
                                 1 % of their flow, at 8 by 0.05 %). A group of particles
                                 cheaper to sum pair by pair than by its moments (a single
                                 swimmer always) is summed exactly. */
  double theta;             /**< clusters: the opening angle of the multipoles, in [0, 1):
                                 a group of radius rho at distance D is summed by its
                                 multipoles when rho < theta D, else pair by pair (0: every
                                 pair exact). The error falls as theta^(order+1). Default 0.5. */
  double cluster_reach;     /**< clusters: swimmers with particles closer than
                                 cluster_reach (r_i + r_j) are one cluster, >= 1. Default 1.5. */
} ms_path_params;

/** @brief Fills p with the defaults listed in ms_path_params. */
MS_API ms_status ms_path_params_default(ms_path_params *p);

/** @brief Checks path parameters; msg (may be NULL) says which is wrong. */
MS_API ms_status ms_path_params_check(const ms_path_params *p, char *msg, size_t msglen);

/**
 * @brief ms_stepper_create_ex() with a chosen path and memory limit.
 *
 * With MS_PATH_AUTO the scene takes the clustered path when it can and it
 * pays: the implicit method, the unbounded fluid below the full level,
 * and at least eight clusters (below that the dense path was measured
 * faster) of which the largest holds at most half the particles;
 * the dense path otherwise (one swimmer, packed swimmers, the full level,
 * the wall or periodic fluid, the explicit method). At the full level the
 * clusters' stresslet coupling is not yet within the dense path's accuracy
 * (docs/swarm_accuracy.md: 0.2 a after a period for close swimmers), so a
 * large scene there takes the dense path, whose memory grows as n^2 (see
 * ms_stepper_memory_estimate()); MS_FCM_TORQUES takes the fast path. ms_stepper_create() and
 * ms_stepper_create_ex() are this function with the default path parameters.
 * MS_PATH_CLUSTERS refuses (MS_ERR_INVALID, message) a scene it cannot take.
 *
 * On the clustered path: ms_stepper_step() takes one coupling interval;
 * ms_stepper_dt() is the next interval; the counters, the link
 * diagnostics and ms_stepper_last_velocities() gather the clusters';
 * ms_stepper_evaluate() evaluates the whole scene exactly (all pairs, the
 * full dipole solve: O(n^2) work, a diagnostic); a failure in any cluster
 * returns its status and puts every cluster back at the start of the
 * failed interval, bit for bit. ms_stepper_save(), ms_stepper_restore() and
 * the checkpoint files carry the clusters' states and the coupling history
 * (a restoring stepper must have made the same clusters: MS_ERR_FORMAT
 * otherwise); ms_stepper_stiffness() is the dense path's (MS_ERR_STATE).
 * @param p, swimmers, nswim, field, fluid, out, msg, msglen as ms_stepper_create_ex().
 * @param pp the path parameters (copied); NULL: the defaults.
 * @return as ms_stepper_create_ex(); MS_ERR_NOMEM with the estimate in msg
 *         above pp->memory_limit.
 */
MS_API ms_status ms_stepper_create_path(const ms_stepper_params *p, const ms_path_params *pp,
                                        ms_swimmer *const *swimmers, size_t nswim,
                                        const ms_field *field, ms_fluid *fluid, ms_stepper **out,
                                        char *msg, size_t msglen);

/** @brief The path the stepper takes (MS_PATH_DENSE or MS_PATH_CLUSTERS); MS_PATH_AUTO for NULL. */
MS_API ms_stepper_path ms_stepper_get_path(const ms_stepper *s);

/** @brief The clusters of the clustered path (fixed at creation); 1 on the dense path, 0 for NULL. */
MS_API size_t ms_stepper_n_clusters(const ms_stepper *s);

/** @brief The estimate of the bytes the stepper reserved, made before creating it (0 for NULL). */
MS_API double ms_stepper_memory_estimate(const ms_stepper *s);

/** Where the clustered path's time went, in seconds of wall time since creation. */
typedef struct ms_path_profile {
  double clusters;    /**< the clusters' own steps (their ms_profile summed is the detail). */
  double sample;      /**< the clusters' forces, moments and stresslets at the samples. */
  double far;         /**< the group tree and the far flow and field. */
  double other;       /**< contact checks between clusters, saving the clusters' states. */
  uint64_t couplings; /**< samples taken. */
} ms_path_profile;

/**
 * @brief The clustered path's profile; out->clusters and the fields of
 *        ms_stepper_get_profile() (the clusters' profiles summed) say where a
 *        cluster's step went. MS_ERR_STATE on the dense path.
 */
MS_API ms_status ms_stepper_get_path_profile(const ms_stepper *s, ms_path_profile *out);

MS_END_DECLS

#endif
