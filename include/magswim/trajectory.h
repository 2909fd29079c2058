/**
 * @file trajectory.h
 * @brief Trajectory files at fixed output times, in formats that OVITO, ASE
 *        and ParaView open without conversion.
 *
 * A writer is attached to a stepper and advances it: ms_trajectory_advance()
 * drives ms_stepper_advance() to each output time t0 + k interval in turn,
 * so the stepper lands on every output time exactly (the last step before a
 * frame is shortened as ms_stepper_advance() does; nothing is interpolated)
 * and each frame is the integrator's own state at that time.
 *
 * Every frame holds, per particle (in the stepper's order: each swimmer's
 * beads, then its tethered sphere): the kind (bead or sphere), the swimmer's
 * index, the particle's index within its swimmer, the centre, the radius and
 * the body axes (t, p, q), and the time; optionally the induced magnetic
 * moment, the magnetic, elastic and hydrodynamic forces, the velocity and the
 * rotation rate (ms_trajectory_field). Numbers are printed with 17
 * significant digits, so reading a file back gives the doubles in memory bit
 * for bit. Units are the caller's (those of the swimmers, field and fluid).
 *
 * Files, from one path prefix P (see ms_trajectory_create()):
 * - MS_TRAJ_XYZ: P.xyz, extended XYZ, one frame after another. The comment
 *   line carries Time=, Properties= and, for a periodic fluid only, Lattice=
 *   and pbc=. Species B is a bead, S the tethered sphere.
 * - MS_TRAJ_VTP: one VTK XML PolyData file P_NNNNNN.vtp per frame (points
 *   are the centres, radius and the other fields are point data, the links
 *   are lines; the time as ASCII field data, the arrays as raw binary in the
 *   machine's byte order, or ASCII with MS_TRAJ_VTP_ASCII) and the time index
 *   P.pvd (a VTK Collection) naming them.
 *
 * After every frame the files are complete and flushed: a run that stops or
 * fails part-way leaves valid files holding every frame written so far.
 * A frame allocates nothing; every buffer is sized at ms_trajectory_create().
 *
 * The writer borrows the stepper, which must outlive it. One writer per
 * stepper at a time; a writer is used from one thread at a time.
 */
#ifndef MAGSWIM_TRAJECTORY_H
#define MAGSWIM_TRAJECTORY_H

#include <magswim/export.h>
#include <magswim/status.h>
#include <magswim/stepper.h>

#include <stddef.h>
#include <stdint.h>

MS_BEGIN_DECLS

/** The files a writer produces (bit flags; combine with |). */
typedef enum ms_trajectory_format {
  MS_TRAJ_XYZ = 1,      /**< extended XYZ, P.xyz (OVITO, ASE). */
  MS_TRAJ_VTP = 2,      /**< VTK XML PolyData per frame, P_NNNNNN.vtp, and P.pvd (ParaView);
                             the arrays in one raw appended binary block. */
  MS_TRAJ_VTP_ASCII = 4 /**< with MS_TRAJ_VTP only: the .vtp arrays as ASCII text instead
                             (readable; about three times the bytes and twice the cost). */
} ms_trajectory_format;

/** Optional per-particle data (bit flags; combine with |). Each costs one
 *  force evaluation per frame; MS_TRAJ_VELOCITIES also one fluid solve. */
typedef enum ms_trajectory_field {
  MS_TRAJ_MOMENTS = 1,   /**< induced magnetic moment m_n (zero for the sphere): `moment`. */
  MS_TRAJ_FORCES = 2,    /**< magnetic force `f_mag`, elastic (link) force `f_elas` and
                              hydrodynamic force on the particle `f_hydro`, which in Stokes
                              flow balances the other two: f_hydro = -(f_mag + f_elas). */
  MS_TRAJ_VELOCITIES = 4 /**< velocity `velo` (17) and rotation rate `omega` (18) from a
                              fresh fluid solve at the frame's state. */
} ms_trajectory_field;

/** Writer parameters. Fill with ms_trajectory_params_default() first. */
typedef struct ms_trajectory_params {
  unsigned formats;  /**< ms_trajectory_format flags, at least one.
                          Default MS_TRAJ_XYZ | MS_TRAJ_VTP. */
  unsigned fields;   /**< ms_trajectory_field flags. Default 0 (none). */
  double interval;   /**< time between frames, > 0 (time units). Default 0,
                          which is refused: set it, e.g. to the field period
                          / 20 (ms_field_period()). */
} ms_trajectory_params;

/** Opaque writer handle. */
typedef struct ms_trajectory ms_trajectory;

/** @brief Fills p with the defaults listed in ms_trajectory_params.
 *  @return MS_ERR_NULL if p is NULL. */
MS_API ms_status ms_trajectory_params_default(ms_trajectory_params *p);

/**
 * @brief Checks parameters as ms_trajectory_create() does and says what is wrong.
 * @param p      parameters to check.
 * @param msg    out, may be NULL: one line ("" when valid).
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return MS_OK, MS_ERR_NULL, MS_ERR_NONFINITE or MS_ERR_INVALID.
 */
MS_API ms_status ms_trajectory_params_check(const ms_trajectory_params *p, char *msg,
                                            size_t msglen);

/**
 * @brief Creates a writer on a stepper, creates (truncates) its files and
 *        writes the first frame: the stepper's current state, at its current
 *        time t0. Later frames fall at t0 + k interval.
 * @param p       parameters, validated as by ms_trajectory_params_check(); copied.
 * @param stepper the stepper to record and advance; borrowed, must outlive the writer.
 * @param path    prefix of the file names, copied: "out/run" gives out/run.xyz,
 *                out/run.pvd and out/run_000000.vtp, out/run_000001.vtp, ...
 *                A trailing ".xyz", ".pvd" or ".vtp" is dropped first, so
 *                "run.xyz" names the same files as "run". The directory must
 *                exist; existing files of those names are replaced.
 * @param out     receives the handle; NULL on failure.
 * @param msg     out, may be NULL: why creation failed, one line ("" on
 *                success); an I/O failure names the file and the system error.
 * @param msglen  size of msg in bytes (the text is truncated to fit).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_INVALID or MS_ERR_NONFINITE for bad
 *         parameters or an empty path; MS_ERR_IO if a file cannot be
 *         created or written; MS_ERR_NOMEM; the status of the stepper's
 *         evaluation when optional fields are asked for and it fails. On
 *         failure no handle is made; files already created are left as
 *         they are.
 */
MS_API ms_status ms_trajectory_create(const ms_trajectory_params *p, ms_stepper *stepper,
                                      const char *path, ms_trajectory **out, char *msg,
                                      size_t msglen);

/** @brief Closes the files and frees the writer; NULL is a no-op. The stepper
 *  is not touched. The files are complete whether or not this is called. */
MS_API void ms_trajectory_destroy(ms_trajectory *w);

/**
 * @brief Advances the stepper to t_end, writing every frame whose time is at
 *        most t_end on the way (a frame time within 1e-9 interval beyond
 *        t_end counts as reached: the stepper then ends on that frame time).
 * The stepper's progress callback, if set, sees each stretch between frames
 * as one ms_stepper_advance() (its t_end is the next frame time).
 * @param w     the writer.
 * @param t_end target time, not before the stepper's current time.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE or MS_ERR_INVALID for a bad
 *         t_end; MS_ERR_STATE if the stepper was advanced past the next
 *         frame's time by other calls (that frame would lie in the past);
 *         MS_ERR_IO; or the status of the failing step or evaluation. On
 *         failure the stepper is at its last good state, the files hold
 *         every frame completed before, and ms_trajectory_last_error() says
 *         what happened.
 */
MS_API ms_status ms_trajectory_advance(ms_trajectory *w, double t_end);

/**
 * @brief Writes the stepper's current state as a frame now, for callers that
 *        advance the stepper themselves. The scheduled frames of
 *        ms_trajectory_advance() then continue from the first t0 + k interval
 *        after this frame.
 * @param w the writer.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_STATE if the stepper's time is not
 *         later than the last frame's (a frame in the past, or a repeat);
 *         MS_ERR_IO; the status of a failing evaluation. Nothing is recorded
 *         on failure.
 */
MS_API ms_status ms_trajectory_write(ms_trajectory *w);

/** @brief Frames written so far (0 for NULL). */
MS_API uint64_t ms_trajectory_frames(const ms_trajectory *w);

/** @brief Time of the next scheduled frame (NaN for NULL). */
MS_API double ms_trajectory_next_time(const ms_trajectory *w);

/** @brief The message of the last failure ("" if none); never NULL. */
MS_API const char *ms_trajectory_last_error(const ms_trajectory *w);

MS_END_DECLS

#endif
