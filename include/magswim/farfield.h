/**
 * @file farfield.h
 * @brief Far-field multipole analysis of a swimmer: the effective force
 *        dipole G^T (A1), its stresslet G^S (A2) and antisymmetric part G^A
 *        (A3), the leading-order flow (A4) and the pair predictions (27)-(30),
 *        plus a running period average.
 *
 * Sign convention (that of the paper's eq. 12 and of ms_fluid_solve()): the
 * particles push on the fluid with the force density
 *     f_i(x) = sum_n F^n_i delta(x - Y_n) + G^n_ij d_j delta(x - Y_n),
 * where F^n is the force on particle n other than the hydrodynamic one
 * (magnetic plus elastic: what it exerts on the fluid) and
 *     G^n = S^n + A(tau^n),   A(tau)_ij = (1/2) eps_ijk tau_k,
 * with S^n the particle's symmetric traceless FCM stresslet and tau^n its
 * torque (the antisymmetric part stated after eq. 15). With this convention
 * a force couple F at Y + d/2, -F at Y - d/2 has G_ij = -F_i d_j, G^S is the
 * usual stresslet (negative along the axis of a "pusher"), and
 * G^A_ij = (1/2) eps_ijk T_k with T the torque. docs/farfield.md derives
 * (A4) from the Oseen tensor.
 *
 * Tensors are 9 doubles, row-major: G[3*i + j] = G_ij, indices 0, 1, 2 for
 * the paper's 1, 2, 3 (x, y, z). Particle arrays hold the particles one
 * after another, in the order of ms_fluid_solve() and ms_stepper_evaluate()
 * (each swimmer's beads, then its sphere): pos[3n], force[3n], torque[3n]
 * with pos[3*i + k] component k of particle i, stresslet[9n] with particle
 * i's tensor at 9*i.
 *
 * Units: any consistent set. G has units of force x length; the flows are
 * velocities for G in force x length and eta in force x time / length^2.
 *
 * No function allocates or keeps state: all are pure except the
 * ms_farfield_mean_* ones, which change only the struct they are given, and
 * all are thread-safe on distinct outputs. On failure no output is written. NaN or infinite inputs
 * give MS_ERR_NONFINITE; a result that would overflow gives
 * MS_ERR_NONFINITE too, never a silent Inf or NaN.
 *
 * Validity: (A4) is the leading term of a multipole expansion about Y_ref.
 * The next term is smaller by about (extent of the swimmer about Y_ref)/h,
 * so at h of a few swimmer lengths (27)-(30) are still 10-20 % off; they
 * hold for h >> L (the paper: h >= 2R + L + l).
 */
#ifndef MAGSWIM_FARFIELD_H
#define MAGSWIM_FARFIELD_H

#include <magswim/export.h>
#include <magswim/status.h>

#include <stddef.h>

MS_BEGIN_DECLS

/**
 * @brief The FCM dipole of one particle, G = S + A(tau) (after eq. 15).
 * @param stresslet 9 doubles, or NULL for none (forces/torques levels). Only
 *                  its symmetric traceless part is used, so a stresslet whose
 *                  symmetry or trace is off by round-off is accepted as is.
 * @param torque    3 doubles: the torque tau on the particle (not NULL).
 * @param G         out: 9 doubles. G_ij - G_ji = eps_ijk tau_k, trace 0.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE.
 */
MS_API ms_status ms_farfield_dipole(const double *stresslet, const double torque[3],
                                    double G[9]);

/**
 * @brief The effective force dipole of n particles about Y_ref, eq. (A1):
 *        G^T_ij = sum_n G^n_ij + F^n_i (Y_ref - Y_n)_j, and the total force.
 *
 * For a swimmer, pass its N beads and its tethered sphere (in a scene, the
 * slice pos + 3 first[s], n = first[s+1] - first[s]) and Y_ref = Y_{N+1}.
 * G^T is the leading far-field multipole only when the total force vanishes
 * (it does for a swimmer, whose magnetic and elastic forces are internal);
 * then G^T does not depend on Y_ref. Otherwise the Stokeslet of the total
 * force dominates and moving Y_ref by c changes G^T by F_tot,i c_j.
 * The torque about Y_ref is recovered with ms_farfield_torque().
 *
 * @param n         number of particles, >= 1.
 * @param pos       3n centres Y_n.
 * @param force     3n forces F^n on the particles (magnetic + elastic).
 * @param torque    3n torques tau^n, or NULL for none.
 * @param stresslet 9n stresslets S^n (see ms_farfield_dipole()), or NULL.
 * @param yref      3 doubles: the reference point Y_ref.
 * @param GT        out: 9 doubles.
 * @param ftot      out: 3 doubles, sum_n F^n; may be NULL. A caller can
 *                  compare |ftot| with sum_n |F^n| to check force balance.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_INVALID for n = 0 or n too large to
 *         index 9n doubles; MS_ERR_NONFINITE for a non-finite input or an
 *         overflowing result.
 */
MS_API ms_status ms_farfield_total(size_t n, const double *pos, const double *force,
                                   const double *torque, const double *stresslet,
                                   const double yref[3], double GT[9], double ftot[3]);

/**
 * @brief Splits a dipole into its stresslet (A2), antisymmetric part (A3)
 *        and trace: G = G^S + G^A + (trace/3) I exactly up to round-off.
 * The trace produces no flow (an isotropic force dipole is balanced by
 * pressure) and is returned only for completeness.
 * @param G     9 doubles (e.g. G^T or a period average of it).
 * @param GS    out: 9 doubles, symmetric and traceless.
 * @param GA    out: 9 doubles, antisymmetric.
 * @param trace out: G_kk; may be NULL.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE.
 */
MS_API ms_status ms_farfield_split(const double G[9], double GS[9], double GA[9],
                                   double *trace);

/**
 * @brief The torque T_k = eps_kij G_ij carried by a dipole, so that
 *        G^A_ij = (1/2) eps_ijk T_k (G^A_23 = T_1 / 2 and so on).
 * Applied to G^T it is the total torque about Y_ref,
 * sum_n tau^n + (Y_n - Y_ref) x F^n: for a swimmer, the field's torque.
 * @param G 9 doubles (G^T or G^A; a symmetric part does not contribute).
 * @param T out: 3 doubles.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE.
 */
MS_API ms_status ms_farfield_torque(const double G[9], double T[3]);

/**
 * @brief The leading-order far flow (A4) at x, measured from Y_ref:
 *        v_i = (1/(8 pi eta)) (-2 G^A_ij x_j / r^3 - 3 x_i x_j x_k G^S_jk / r^5).
 * GS is used through its symmetric traceless part and GA through its
 * antisymmetric part, so ms_farfield_flow(G, G, ...) is the flow of G itself
 * (its trace gives none). Evaluated as (1/(8 pi eta r^2)) times a function
 * of x/r, so it neither overflows nor underflows for any representable x
 * whose result is representable.
 * @param GS  9 doubles: the stresslet (A2).
 * @param GA  9 doubles: the antisymmetric part (A3).
 * @param eta viscosity, finite and > 0.
 * @param x   3 doubles: the point relative to Y_ref, x != 0.
 * @param v   out: 3 doubles (velocity).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE (inputs, or an overflowing
 *         result for |x| near the smallest doubles); MS_ERR_INVALID for
 *         eta <= 0 or x = 0 (the point multipole is singular there).
 */
MS_API ms_status ms_farfield_flow(const double GS[9], const double GA[9], double eta,
                                  const double x[3], double v[3]);

/**
 * @brief Side-by-side repulsion, eqs. (27) and (28): the z-velocity that one
 *        swimmer induces at the other one, a distance h away along z,
 *        v = -3 <G^S_33> / (8 pi eta h^2).
 * This is (A4) at x = (0, 0, h), component z. It is also each swimmer's
 * share of dh/dt (the other swimmer moves by -v), i.e. U_par of
 * docs/model.md (Pairs) times L omega. Positive means the pair moves apart.
 * @param GS  9 doubles: the period-averaged stresslet (its symmetric
 *            traceless part is used: G^S_33 = G_33 - G_kk / 3).
 * @param eta viscosity, finite and > 0.
 * @param h   separation along z, finite and > 0.
 * @param v   out.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE; MS_ERR_INVALID.
 */
MS_API ms_status ms_farfield_repulsion(const double GS[9], double eta, double h, double *v);

/**
 * @brief Side-by-side precession in a rotating field, eq. (29):
 *        v = -2 <G^A_23> / (8 pi eta h^2), the y-velocity induced at (0, 0, h)
 *        by the rotlet of the swimmer's torque about x.
 * Sign: this is a y-component. The separation angle theta in the yz plane
 * (from y towards z, the sense the field (26) turns for omega > 0) changes
 * at h dtheta/dt = -2 v for the pair, so the precession speed U_perp of
 * docs/model.md (Pairs; each swimmer's half, positive in the field's sense) is -v / (L omega).
 * @param GA  9 doubles: the period-averaged antisymmetric part (its
 *            antisymmetric part is used: G^A_23 = (G_23 - G_32) / 2).
 * @param eta viscosity, finite and > 0.
 * @param h   separation along z, finite and > 0.
 * @param v   out.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE; MS_ERR_INVALID.
 */
MS_API ms_status ms_farfield_precession(const double GA[9], double eta, double h, double *v);

/**
 * @brief Consecutive swimmers, eq. (30): v = -3 <G^S_11> / (8 pi eta d^2),
 *        the x-velocity induced at (d, 0, 0).
 * The swimmer at +d along x from the other one is moved by v along x, the
 * other one by -v, so their speeds differ by 2 |v| (for swimming towards -x,
 * v < 0 speeds up the rear swimmer). (A4) at (d, 0, 0)
 * also has transverse parts -2 <G^A_21> and -2 <G^A_31> over 8 pi eta d^2,
 * which (30) leaves out (they vanish when the mean torque has no y or z
 * part); ms_farfield_flow() gives all three.
 * @param GS  9 doubles: the period-averaged stresslet (symmetric traceless
 *            part used: G^S_11 = G_11 - G_kk / 3).
 * @param eta viscosity, finite and > 0.
 * @param d   separation along x, finite and > 0.
 * @param v   out.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE; MS_ERR_INVALID.
 */
MS_API ms_status ms_farfield_consecutive(const double GS[9], double eta, double d, double *v);

/**
 * How samples enter a running mean. A mean takes samples one way only.
 */
typedef enum ms_farfield_mean_mode {
  MS_FARFIELD_MEAN_EMPTY = 0,    /**< no sample yet. */
  MS_FARFIELD_MEAN_WEIGHTED = 1, /**< ms_farfield_mean_add(): caller's weights. */
  MS_FARFIELD_MEAN_TRAPEZOID = 2 /**< ms_farfield_mean_add_trapezoid(): times. */
} ms_farfield_mean_mode;

/**
 * A running weighted mean of 3 x 3 tensors, for period averages <G^T>,
 * <G^S>, <G^A> (the split is linear, so averaging G^T and splitting the mean
 * once gives the same as averaging the parts).
 *
 * Why a public struct and not an opaque handle: it is plain data of fixed
 * size, so it can live on the stack or inside a caller's own state, be
 * copied to snapshot or fork an average, and needs no create/destroy and no
 * allocation. The fields are documented so it can be inspected or saved;
 * change them only through the functions below. Its layout is ABI (a change
 * bumps the soversion). A struct zeroed with `= {0}` or memset is a valid
 * empty mean, as is one passed to ms_farfield_mean_reset().
 *
 * Sums are compensated (Neumaier), so the mean of K samples is accurate to a
 * few ulp of the largest sample, independent of K: long windows of small
 * time steps lose nothing to round-off.
 */
typedef struct ms_farfield_mean {
  double sum[9];        /**< sum_k w_k X_k, leading part. */
  double sum_comp[9];   /**< compensation: the exact sum is sum + sum_comp. */
  double weight;        /**< sum_k w_k (for the trapezoid mode, elapsed time). */
  double weight_comp;   /**< compensation of weight. */
  double t_last;        /**< trapezoid mode: time of the latest sample. */
  double x_last[9];     /**< trapezoid mode: the latest sample. */
  size_t count;         /**< samples taken. */
  ms_farfield_mean_mode mode; /**< set by the first sample after a reset. */
} ms_farfield_mean;

/** @brief Empties a mean. @return MS_OK; MS_ERR_NULL. */
MS_API ms_status ms_farfield_mean_reset(ms_farfield_mean *m);

/**
 * @brief Adds the sample X with weight w (e.g. the trapezoid weight
 *        (t_{k+1} - t_{k-1})/2 of the state at t_k, or dt/2 at the ends).
 * @param m mean; empty or in the weighted mode.
 * @param X 9 doubles.
 * @param w weight, finite and >= 0 (a zero weight counts the sample but
 *          does not move the mean).
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE (also if a sum would
 *         overflow); MS_ERR_INVALID for w < 0; MS_ERR_STATE if m is in the
 *         trapezoid mode or its mode field is unknown. m is unchanged on failure.
 */
MS_API ms_status ms_farfield_mean_add(ms_farfield_mean *m, const double X[9], double w);

/**
 * @brief Adds the sample X taken at time t and integrates by the trapezoid
 *        rule over [t_last, t]: weight (t - t_last)/2 to each end.
 * The first sample after a reset only starts the interval. Over a whole
 * period of a periodic signal sampled at K equal steps, the rule is exact
 * for every harmonic below K (the error is the aliasing of harmonics K, 2K..);
 * on unequal steps its error is at most max(dt)^2 max|X''| / 12.
 * Average over true integrator states, never interpolated ones.
 * @param m mean; empty or in the trapezoid mode.
 * @param t time, finite, > the previous sample's time.
 * @param X 9 doubles.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE; MS_ERR_INVALID for t not
 *         after the previous time; MS_ERR_STATE if m is in the weighted mode
 *         or its mode field is unknown. m is unchanged on failure.
 */
MS_API ms_status ms_farfield_mean_add_trapezoid(ms_farfield_mean *m, double t,
                                                const double X[9]);

/**
 * @brief Reads the mean sum w_k X_k / sum w_k.
 * @param m      mean.
 * @param mean   out: 9 doubles.
 * @param weight out: the total weight (elapsed time in the trapezoid mode);
 *               may be NULL.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_STATE when the total weight is zero
 *         (no samples, a single trapezoid sample, or only zero weights) or
 *         the mode field is unknown: the mean is undefined then, and mean is
 *         left untouched rather than set to NaN; MS_ERR_NONFINITE if the
 *         quotient overflows (a total weight near the smallest doubles).
 */
MS_API ms_status ms_farfield_mean_get(const ms_farfield_mean *m, double mean[9],
                                      double *weight);

MS_END_DECLS

#endif
