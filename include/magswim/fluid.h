/**
 * @file fluid.h
 * @brief The force-coupling method (FCM) fluid solver, eqs. (12)-(18).
 *
 * Given the centres of n spherical particles and the forces and torques on
 * them, the solver returns each particle's velocity (17) and rotation rate
 * (18) in a Stokes flow of viscosity eta. Two backends:
 * - MS_FLUID_UNBOUNDED: closed-form pair sums in an unbounded fluid at rest
 *   at infinity; exact for the FCM model and the default for one or a few
 *   swimmers.
 * - MS_FLUID_PERIODIC: a triply periodic box, Gaussian spreading on a grid
 *   and FFTW transforms. The zero Fourier mode is removed: the net force on
 *   the box is balanced by a uniform pressure gradient, and velocities are
 *   relative to the mean fluid velocity, which is zero. The grid spacing is
 *   set by the smallest particle: cost and memory follow the box volume.
 * - MS_FLUID_PERIODIC_EWALD: the same periodic box and frame, the mobility
 *   split (docs/fcm_periodic.md, "The Ewald split"): pairs closer than a
 *   cut-off summed in closed form, the smooth rest on a grid whose spacing
 *   is set by the splitting width, not by the particles; cost and memory
 *   follow the particle count. Every entry of the mobility agrees with
 *   MS_FLUID_PERIODIC's to grid_tol.
 * - MS_FLUID_WALL: the unbounded fluid above a no-slip plane wall z = 0
 *   (docs/wall.md): the unbounded couplings plus the wall's image system
 *   (Blake's for forces, and that of the rotlet), seen by each particle
 *   through its envelopes' Faxen forms. Levels FORCES and TORQUES only (the
 *   full level is refused: the stresslets' images are not built). Every
 *   particle must be at least its radius above the wall (centre z >= a):
 *   solves and mobilities refuse others with MS_ERR_OVERLAP, and the
 *   stepper stops before one gets there. The wall is non-magnetic. The
 *   mobility is symmetric at TORQUES and positive definite for particles
 *   that neither touch each other nor come closer to the wall than their
 *   radius (docs/wall.md says what is known for overlapping ones).
 * Three fidelity levels (model no more than the scene needs):
 * - MS_FCM_FORCES: monopoles only; the rotation rate is half the
 *   Xi-averaged vorticity plus the particle's own torque / (8 pi eta a^3).
 * - MS_FCM_TORQUES: monopoles and rotlets, full coupling.
 * - MS_FCM_FULL: also the stresslets that make every particle's Xi-averaged
 *   strain rate vanish (16).
 *
 * Units: those of the inputs (forces, lengths, viscosity); velocities come
 * out in length/time, rotation rates in 1/time. Buffers hold 3 doubles per
 * particle (x, y, z) in particle order; stresslets 9 (row-major 3 x 3).
 */
#ifndef MAGSWIM_FLUID_H
#define MAGSWIM_FLUID_H

#include <magswim/export.h>
#include <magswim/status.h>
#include <magswim/swimmer.h>

#include <stddef.h>

MS_BEGIN_DECLS

/** Where the fluid is. */
typedef enum ms_fluid_backend {
  MS_FLUID_UNBOUNDED = 0, /**< unbounded, fluid at rest at infinity. */
  MS_FLUID_PERIODIC = 1,  /**< triply periodic box. */
  MS_FLUID_WALL = 2,      /**< unbounded above a no-slip wall z = 0 (FORCES, TORQUES). */
  MS_FLUID_PERIODIC_EWALD = 3 /**< triply periodic box by the Ewald split (near pairs in
                                   closed form, the smooth rest on a coarse grid). */
} ms_fluid_backend;

/** Which FCM multipoles are kept. */
typedef enum ms_fcm_level {
  MS_FCM_FORCES = 1,  /**< monopoles; self-rotation from the torque. */
  MS_FCM_TORQUES = 2, /**< monopoles and rotlets. */
  MS_FCM_FULL = 3     /**< monopoles, rotlets and stresslets (16). */
} ms_fcm_level;

/** Fluid solver parameters. Fill with ms_fluid_params_default() first. */
typedef struct ms_fluid_params {
  double viscosity;         /**< eta, > 0. Default 1. */
  ms_fluid_backend backend; /**< Default MS_FLUID_UNBOUNDED. */
  ms_fcm_level level;       /**< Default MS_FCM_FULL. */
  double stresslet_tol;     /**< relative residual of iterative stresslet solves,
                                 in (0, 1). Default 1e-10. */
  int stresslet_iter_max;   /**< iteration cap of those solves, >= 1. Default 500. */
  size_t dense_max;         /**< unbounded, full level: solve the stresslets with a
                                 dense factorisation up to this many particles,
                                 by conjugate gradient above (any value; 0: always
                                 CG). The dense path keeps 55 n^2 doubles. Default 512. */
  double box[3];            /**< periodic: box side lengths, > 0. Default 0 (unset). */
  double grid_tol;          /**< periodic: requested relative accuracy of the
                                 velocities (PERIODIC_EWALD: of every entry of the
                                 mobility), in [1e-12, 0.1]. Default 1e-4. */
  int grid[3];              /**< periodic: grid points per side, 0 = chosen from
                                 grid_tol (all three 0 or all three >= 8). Default 0. */
  int support;              /**< periodic: Gaussian support in grid points per
                                 direction, 0 = chosen from grid_tol. Default 0. */
} ms_fluid_params;

/** Opaque fluid solver handle. */
typedef struct ms_fluid ms_fluid;

/** @brief Fills p with the defaults listed in ms_fluid_params. @return MS_ERR_NULL if p is NULL. */
MS_API ms_status ms_fluid_params_default(ms_fluid_params *p);

/**
 * @brief Checks parameters as ms_fluid_create() does and says what is wrong.
 * @param p      parameters to check.
 * @param msg    out, may be NULL: one line ("" when valid).
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return MS_OK, MS_ERR_NULL, MS_ERR_NONFINITE or MS_ERR_INVALID.
 */
MS_API ms_status ms_fluid_params_check(const ms_fluid_params *p, char *msg, size_t msglen);

/**
 * @brief Creates a solver for n particles of the given radii.
 * Plans every transform and allocates every workspace here; ms_fluid_solve()
 * does not allocate. For the periodic backend the grid is chosen from the
 * smallest radius and grid_tol unless set; a box smaller than the Gaussian
 * support of the largest particle is refused with MS_ERR_BOX, and a user grid
 * too coarse for grid_tol with MS_ERR_GRID. MS_FLUID_PERIODIC_EWALD chooses
 * its splitting width, cut-off and grid from grid_tol and the radii (any box
 * size: stencils wider than the box wrap onto themselves); a grid or support
 * of the caller's is kept if some split reaches grid_tol with it, else
 * MS_ERR_GRID; a box needing more than 4096 points a side gives MS_ERR_NOMEM.
 * FFTW's planner is not thread-safe: create and destroy periodic fluids from
 * one thread at a time (solving on distinct fluids from distinct threads is
 * safe).
 * Without the periodic backend compiled in (lib/fcm_spectral.c), a periodic
 * request returns MS_ERR_INVALID. There is no handle to hold a message on
 * failure: ms_fluid_params_check() says which parameter is wrong.
 * @param p     parameters, validated as by ms_fluid_params_check(); copied.
 * @param n     number of particles, 1 <= n <= INT_MAX / 11 (LAPACK indices).
 * @param radii n radii, > 0; copied.
 * @param out   receives the handle; NULL on failure.
 * @return MS_OK or MS_ERR_NULL, MS_ERR_INVALID, MS_ERR_NONFINITE, MS_ERR_BOX,
 *         MS_ERR_GRID, MS_ERR_NOMEM.
 */
MS_API ms_status ms_fluid_create(const ms_fluid_params *p, size_t n, const double *radii,
                                 ms_fluid **out);

/**
 * @brief ms_fluid_create() that also says why it failed.
 * @param p      parameters, as for ms_fluid_create().
 * @param n      number of particles, as for ms_fluid_create().
 * @param radii  n radii, as for ms_fluid_create().
 * @param out    receives the handle; NULL on failure.
 * @param msg    out, may be NULL: one line ("" on success), e.g. which box side
 *               is shorter than which particle's Gaussian support, or which
 *               grid is too coarse for grid_tol.
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return as ms_fluid_create().
 */
MS_API ms_status ms_fluid_create_ex(const ms_fluid_params *p, size_t n, const double *radii,
                                    ms_fluid **out, char *msg, size_t msglen);

/**
 * @brief Creates a solver for the particles of a list of swimmers, in order
 *        (each swimmer's beads, then its sphere), as a stepper expects.
 */
MS_API ms_status ms_fluid_create_for_swimmers(const ms_fluid_params *p,
                                              ms_swimmer *const *swimmers, size_t nswim,
                                              ms_fluid **out);

/** @brief Frees a solver; NULL is a no-op. For a periodic fluid this destroys
 *  FFTW plans: not at the same time as another thread creates or destroys one. */
MS_API void ms_fluid_destroy(ms_fluid *f);

/** @brief Number of particles the solver was created for (0 for NULL). */
MS_API size_t ms_fluid_n_particles(const ms_fluid *f);

/** @brief Copies the parameters, with the grid and support actually chosen, into out. */
MS_API ms_status ms_fluid_get_params(const ms_fluid *f, ms_fluid_params *out);

/**
 * @brief Solves the mobility problem.
 * @param f      the solver.
 * @param pos    3n centres (periodic: any real values, wrapped into the box).
 * @param force  3n forces on the particles (the F_ext of eq. 12).
 * @param torque 3n torques, or NULL for none.
 * @param vel    out: 3n velocities (17).
 * @param rot    out: 3n rotation rates (18).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE for non-finite input;
 *         MS_ERR_OVERLAP (wall) for a particle closer to the wall than its radius;
 *         MS_ERR_NOCONV if an iterative stresslet solve does not converge;
 *         MS_ERR_LINALG if a dense one fails. Outputs untouched on failure.
 * Overlapping particles are allowed (FCM is regular at contact), but two
 * centres that (nearly) coincide make the full level's stresslet system
 * singular: MS_ERR_LINALG says so.
 */
MS_API ms_status ms_fluid_solve(ms_fluid *f, const double *pos, const double *force,
                                const double *torque, double *vel, double *rot);

/**
 * @brief The stresslets S^n (symmetric, traceless) of the last solve.
 * The particle's FCM dipole of eq. (12) is G^n = S^n + (1/2) eps . tau^n.
 * Zero below MS_FCM_FULL.
 * @param f   the solver.
 * @param S   out: 9n doubles, row-major per particle.
 * @param len must be 9n (MS_ERR_SIZE).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_SIZE.
 */
MS_API ms_status ms_fluid_stresslets(const ms_fluid *f, double *S, size_t len);

/**
 * @brief The fluid velocity u(x) of the last solve at m points (unbounded and
 *        wall backends; for the wall, points at z >= 0: MS_ERR_INVALID below).
 * @param f      the solver.
 * @param m      number of points (0: nothing to do).
 * @param points 3m coordinates.
 * @param u      out: 3m velocity components.
 * @return MS_OK; MS_ERR_STATE before the first solve or for the periodic backend;
 *         MS_ERR_INVALID for a point below the wall.
 */
MS_API ms_status ms_fluid_velocity_at(const ms_fluid *f, size_t m, const double *points,
                                      double *u);

/** @brief The message of the last failure on f ("" if none); never NULL. */
MS_API const char *ms_fluid_last_error(const ms_fluid *f);

MS_END_DECLS

#endif
