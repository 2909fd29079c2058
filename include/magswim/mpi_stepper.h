/**
 * @file mpi_stepper.h
 * @brief The clustered many-swimmer stepper distributed over the ranks of an
 *        MPI communicator (library magswim_mpi; docs/mpi.md, "The stepper").
 *
 * The scene takes the clustered path of ms_stepper_create_path()
 * (MS_PATH_CLUSTERS, docs/swarm.md, "Stepping"): clusters of close swimmers,
 * each stepped by the dense implicit method, coupled by the far fields of
 * the other clusters sampled every coupling interval. Here each rank
 * advances a contiguous range of the clusters, whole (their implicit solves
 * stay on the rank), chosen at create so that the ranks hold about equal
 * numbers of particles. After each interval the ranks exchange their
 * clusters' positions, and after each sample their forces, torques and
 * induced moments (MPI_Allgatherv); every rank then evaluates the far
 * fields and the interval's error control as the serial path does.
 *
 * Results: every rank gives the positions of the serial stepper of the
 * same scene and parameters (ms_stepper_create_path() with
 * MS_PATH_CLUSTERS) bit for bit, whatever the number of ranks: a cluster
 * is advanced by the same code from the same inputs, and no reduction
 * enters the results (the exchanges copy values; docs/mpi.md says what
 * is checked).
 *
 * The design is an all-gather one: every rank holds the whole scene (the
 * swimmers, every cluster's stepper, the scene's samples), so memory per
 * rank is O(scene), and the far fields are evaluated on every rank for the
 * whole scene (docs/mpi.md, "The stepper").
 *
 * Collective calls: ms_mpi_stepper_create(), ms_mpi_stepper_advance(),
 * ms_mpi_stepper_checkpoint_write(), ms_mpi_stepper_checkpoint_read() and
 * ms_mpi_stepper_destroy() must be called by every rank of the
 * communicator in the same order. A call that fails on one rank (bad input
 * there, or a failure in one of its clusters) fails on every rank with the
 * same status and message ("rank R: ..." where one rank's failure was
 * agreed); no rank is left waiting. A NULL handle returns MS_ERR_NULL on
 * that rank without communicating.
 *
 * MPI must be initialised by the caller and finalised after the last
 * handle is destroyed. The communicator is duplicated. A handle is used by
 * one thread at a time. Units: the caller's, as for ms_stepper_create().
 */
#ifndef MAGSWIM_MPI_STEPPER_H
#define MAGSWIM_MPI_STEPPER_H

#include <magswim/export.h>
#include <magswim/field.h>
#include <magswim/fluid.h>
#include <magswim/status.h>
#include <magswim/stepper.h>
#include <magswim/swimmer.h>

#include <mpi.h>
#include <stddef.h>

MS_BEGIN_DECLS

/** Opaque distributed stepper handle (one per rank). */
typedef struct ms_mpi_stepper ms_mpi_stepper;

/**
 * @brief Creates the distributed clustered stepper (collective).
 * Every rank passes the whole scene, the same on every rank: the same
 * swimmers in the same order at the same positions (compared bit for bit
 * with rank 0's: MS_ERR_INVALID naming the first difference), the same
 * parameters. The clustered path is taken whatever pp->path says.
 * @param comm    the communicator; every rank of it calls.
 * @param p       stepper parameters (implicit method), as for
 *                ms_stepper_create_path().
 * @param pp      path parameters, or NULL for the defaults.
 * @param swimmers nswim swimmers (>= 2), borrowed for the handle's life: on
 *                every rank the stepper keeps them at the scene's positions
 *                after each collective call.
 * @param nswim   their number.
 * @param field   the applied field (borrowed).
 * @param fluid   an unbounded fluid (borrowed; each cluster gets its own).
 * @param out     receives the handle; NULL on failure.
 * @param msg     out, may be NULL: one line ("" on success), the same on
 *                every rank.
 * @param msglen  size of msg in bytes.
 * @return MS_OK, or on every rank the status of ms_stepper_create_path()
 *         on the failing rank, MS_ERR_INVALID for a scene or parameters
 *         that differ from rank 0's, MS_ERR_NOMEM; MS_ERR_STATE (this rank
 *         only) when MPI is not initialised or comm is MPI_COMM_NULL.
 */
MS_API ms_status ms_mpi_stepper_create(MPI_Comm comm, const ms_stepper_params *p,
                                       const ms_path_params *pp, ms_swimmer *const *swimmers,
                                       size_t nswim, const ms_field *field, ms_fluid *fluid,
                                       ms_mpi_stepper **out, char *msg, size_t msglen);

/** @brief Frees a handle (collective: it frees the duplicated communicator);
 *  NULL is a no-op. The swimmers, field and fluid stay the caller's. */
MS_API void ms_mpi_stepper_destroy(ms_mpi_stepper *s);

/**
 * @brief Advances the scene to t_end (collective), as ms_stepper_advance()
 *        does the serial clustered path, each rank its own clusters.
 * @param s     the handle (NULL: MS_ERR_NULL on this rank only).
 * @param t_end the end time, the same on every rank (MS_ERR_INVALID naming
 *              the rank otherwise).
 * @return MS_OK, or on every rank the failure, message in
 *         ms_mpi_stepper_last_error(); the scene is then at the start of
 *         the failed interval, on every rank, as the serial path keeps it.
 */
MS_API ms_status ms_mpi_stepper_advance(ms_mpi_stepper *s, double t_end);

/** @brief The scene's time (the same on every rank); NaN for NULL. */
MS_API double ms_mpi_stepper_time(const ms_mpi_stepper *s);

/**
 * @brief The whole scene's particle positions on this rank (swimmer by
 *        swimmer, 3 doubles per particle), the same on every rank.
 * @param s   the handle.
 * @param pos out: 3 n doubles, n = ms_mpi_stepper_n_particles().
 * @param len doubles pos holds (MS_ERR_SIZE when below 3 n).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_SIZE. Not collective.
 */
MS_API ms_status ms_mpi_stepper_get_positions(const ms_mpi_stepper *s, double *pos, size_t len);

/** @brief Particles of the whole scene (0 for NULL). */
MS_API size_t ms_mpi_stepper_n_particles(const ms_mpi_stepper *s);

/** @brief Clusters of the whole scene (0 for NULL). */
MS_API size_t ms_mpi_stepper_n_clusters(const ms_mpi_stepper *s);

/**
 * @brief The clusters this rank advances: [first, first + count), and
 *        the particles they hold.
 * @return MS_OK; MS_ERR_NULL (any pointer NULL). Not collective.
 */
MS_API ms_status ms_mpi_stepper_clusters(const ms_mpi_stepper *s, size_t *first, size_t *count,
                                         size_t *particles);

/**
 * @brief Writes a checkpoint (collective): the ranks' clusters are gathered
 *        on rank 0, which writes the serial format of ms_stepper_save()
 *        atomically (ms_stepper_checkpoint_write()). The file is the one a
 *        serial clustered stepper of the scene would write at this time;
 *        it is read back by ms_mpi_stepper_checkpoint_read() on any number
 *        of ranks, or by ms_stepper_checkpoint_read().
 * @param s    the handle.
 * @param path the file, significant on rank 0 only (may be NULL elsewhere).
 * @return MS_OK, or on every rank MS_ERR_IO (rank 0's message),
 *         MS_ERR_NOMEM, MS_ERR_NULL (path NULL on rank 0).
 */
MS_API ms_status ms_mpi_stepper_checkpoint_write(ms_mpi_stepper *s, const char *path);

/**
 * @brief Reads a checkpoint (collective): rank 0 reads the file and sends
 *        it to every rank, which restores the whole scene from it (as
 *        ms_stepper_checkpoint_read()); the run then continues bit for bit
 *        as the one that wrote it, on any number of ranks.
 * @param s    the handle.
 * @param path the file, significant on rank 0 only (may be NULL elsewhere).
 * @return MS_OK, or on every rank MS_ERR_IO, MS_ERR_FORMAT (truncated,
 *         corrupt, another scene: nothing changed), MS_ERR_NOMEM,
 *         MS_ERR_NULL (path NULL on rank 0).
 */
MS_API ms_status ms_mpi_stepper_checkpoint_read(ms_mpi_stepper *s, const char *path);

/** @brief The message of the last failure on s ("" if none); never NULL. */
MS_API const char *ms_mpi_stepper_last_error(const ms_mpi_stepper *s);

MS_END_DECLS

#endif
