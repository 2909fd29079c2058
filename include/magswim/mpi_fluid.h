/**
 * @file mpi_fluid.h
 * @brief The periodic fluid solver distributed over the ranks of an MPI
 *        communicator (library magswim_mpi; docs/mpi.md).
 *
 * The spectral grid of the periodic backend (MS_FLUID_PERIODIC) is cut into
 * slabs of x planes by FFTW's MPI transforms; each rank holds its slab, the
 * particles it owns and, for one solve, the halo of other ranks' particles
 * whose Gaussian stencils reach into its slab. A solve gives every rank the
 * velocities and rotation rates of the particles it owns.
 *
 * Particles: each rank owns a fixed, contiguous share of the scene, given at
 * create. Their global order is rank 0's particles, then rank 1's, and so
 * on; a serial ms_fluid_create() with the radii in that order, and
 * ms_fluid_solve() with the positions, forces and torques in that order,
 * give the same velocities and rotation rates bit for bit, whatever the
 * number of ranks (the levels MS_FCM_FORCES and MS_FCM_TORQUES, FFTW's
 * default estimate-mode plans; docs/mpi.md says why and what is checked).
 * The full level (stresslets) is not distributed yet: MS_ERR_INVALID.
 *
 * Collective calls: ms_mpi_fluid_create(), ms_mpi_fluid_solve() and
 * ms_mpi_fluid_destroy() must be called by every rank of the communicator,
 * in the same order. A call that fails on one rank (bad input there) fails
 * on every rank with the same status and the same message, which names the
 * rank and the culprit; no rank is left waiting. The one exception is a
 * NULL handle, which a rank cannot report to the others: passing NULL
 * returns MS_ERR_NULL on that rank without communicating.
 *
 * MPI must be initialised by the caller (MPI_Init or MPI_Init_thread) and
 * finalised after the last handle is destroyed. A handle is used by one
 * thread at a time. The communicator is duplicated: the library's messages
 * never meet the caller's.
 *
 * Units: those of the inputs, as for ms_fluid_solve(). Buffers hold 3
 * doubles per owned particle (x, y, z) in the rank's particle order.
 */
#ifndef MAGSWIM_MPI_FLUID_H
#define MAGSWIM_MPI_FLUID_H

#include <magswim/export.h>
#include <magswim/fluid.h>
#include <magswim/status.h>

#include <mpi.h>
#include <stddef.h>

MS_BEGIN_DECLS

/** Opaque distributed fluid solver handle (one per rank). */
typedef struct ms_mpi_fluid ms_mpi_fluid;

/**
 * @brief Creates the distributed periodic solver (collective).
 * Chooses the grid from all ranks' radii exactly as ms_fluid_create() does
 * for the whole scene, plans FFTW's MPI transforms (FFTW_ESTIMATE) on a
 * duplicate of comm and allocates the rank's slab.
 * @param comm    the communicator; every rank of it calls.
 * @param p       parameters, the same on every rank (compared with rank 0's:
 *                MS_ERR_INVALID naming the first field that differs);
 *                backend MS_FLUID_PERIODIC, level MS_FCM_FORCES or
 *                MS_FCM_TORQUES; validated as by ms_fluid_params_check().
 * @param n_local the number of particles this rank owns (0 allowed; the
 *                total over the ranks in [1, INT_MAX / 11]).
 * @param radii   n_local radii, > 0; copied. May be NULL when n_local is 0.
 * @param out     receives the handle; NULL on failure.
 * @param msg     out, may be NULL: one line ("" on success), the same on
 *                every rank, e.g. "rank 2: radius 4 = -1 must be > 0".
 * @param msglen  size of msg in bytes (the text is truncated to fit).
 * @return MS_OK, or on every rank: MS_ERR_NULL, MS_ERR_INVALID,
 *         MS_ERR_NONFINITE, MS_ERR_BOX, MS_ERR_GRID, MS_ERR_NOMEM; MS_ERR_STATE
 *         (on the calling rank only) when MPI is not initialised or comm is
 *         MPI_COMM_NULL.
 */
MS_API ms_status ms_mpi_fluid_create(MPI_Comm comm, const ms_fluid_params *p, size_t n_local,
                                     const double *radii, ms_mpi_fluid **out, char *msg,
                                     size_t msglen);

/** @brief Frees a handle (collective: it frees the duplicated communicator);
 *  NULL is a no-op. Before MPI_Finalize. */
MS_API void ms_mpi_fluid_destroy(ms_mpi_fluid *f);

/**
 * @brief Solves the mobility problem of the whole scene (collective).
 * Each rank passes its own particles' data and receives their velocities.
 * Sends each particle to the ranks its stencil reaches, spreads there,
 * transforms, exchanges the velocity planes the stencils read, interpolates
 * on the rank holding a stencil's first plane and returns the results to
 * the owners. Allocates the halo's buffers (they change with the positions).
 * @param f      the handle (NULL: MS_ERR_NULL on this rank only).
 * @param pos    3 n_local centres (any real values, wrapped into the box).
 * @param force  3 n_local forces.
 * @param torque 3 n_local torques, or NULL for none (other ranks may pass
 *               theirs: a NULL then counts as zero torques).
 * @param vel    out: 3 n_local velocities (17).
 * @param rot    out: 3 n_local rotation rates (18).
 * Any of the arrays may be NULL on a rank with no particles.
 * @return MS_OK, or on every rank: MS_ERR_NULL (a needed array NULL on some
 *         rank), MS_ERR_NONFINITE (non-finite input on some rank, or a
 *         non-finite result), MS_ERR_NOMEM. Outputs untouched on failure.
 */
MS_API ms_status ms_mpi_fluid_solve(ms_mpi_fluid *f, const double *pos, const double *force,
                                    const double *torque, double *vel, double *rot);

/** @brief Particles this rank owns (0 for NULL). */
MS_API size_t ms_mpi_fluid_n_local(const ms_mpi_fluid *f);

/** @brief Particles of the whole scene (0 for NULL). */
MS_API size_t ms_mpi_fluid_n_particles(const ms_mpi_fluid *f);

/** @brief Global index of this rank's first particle (0 for NULL). */
MS_API size_t ms_mpi_fluid_first(const ms_mpi_fluid *f);

/**
 * @brief The x planes of the grid this rank holds.
 * @param f  the handle.
 * @param x0 out: first plane.
 * @param nx out: number of planes (0 on a rank FFTW gave none).
 * @return MS_OK; MS_ERR_NULL.
 */
MS_API ms_status ms_mpi_fluid_slab(const ms_mpi_fluid *f, int *x0, int *nx);

/** @brief Copies the parameters, with the grid and support chosen, into out.
 *  @return MS_OK; MS_ERR_NULL. */
MS_API ms_status ms_mpi_fluid_get_params(const ms_mpi_fluid *f, ms_fluid_params *out);

/** @brief The message of the last failure on f ("" if none); never NULL. */
MS_API const char *ms_mpi_fluid_last_error(const ms_mpi_fluid *f);

MS_END_DECLS

#endif
