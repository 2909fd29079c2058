/* Linearised elastic links between beads (eqs. 6-11, docs/model.md#links).
 * Internal interface called by the stepper; tests link it directly.
 * The model, its conventions and its limits are in docs/elastica.md. */
#ifndef MS_ELASTICA_H
#define MS_ELASTICA_H

#include "internal.h"
#include "scene.h"

#include <stddef.h>

/* Default tension penalty of a link, lambda1 = k (D.t0 - l): a fixed
 * multiple of the shear stiffness 12 kappa / l^3 (see elastica.c for the
 * argument). */
double ms__elastica_default_penalty(const ms__link *link);

/* Adds the force and torque of every link to force (3 np) and torque (3 np),
 * which the caller has initialised. penalty[k] is the tension stiffness of
 * link k (NULL: the default for each). If max_len_err is not NULL it
 * receives max_k |D.t0 - l| / l (+INFINITY if any link's value is not
 * finite, so a tolerance test on it fails). Does not allocate; cannot fail
 * on finite input. */
void ms__elastica_forces(size_t nlinks, const ms__link *links, const double *penalty,
                         const double *pos, const double *axes, const double *radius,
                         double *force, double *torque, double *max_len_err);

/* Largest relative length error max_k |D.t0 - l| / l of a configuration
 * (+INFINITY if any is not finite). */
double ms__elastica_length_error(size_t nlinks, const ms__link *links, const double *pos,
                                 const double *axes, const double *radius);

/* Jacobian of one link's generalised forces with respect to its two
 * particles' generalised coordinates, as a dense 12 x 12 row-major block J:
 * rows   (F_i, tau_i, F_j, tau_j),
 * cols   (dY_i, dphi_i, dY_j, dphi_j),
 * where dphi is a small rotation applied to a particle's frame as
 * axes_r <- axes_r + dphi x axes_r. J[r*12 + c] = d(row r)/d(col c).
 * Analytic (see elastica.c); checked against finite differences in tests. */
void ms__elastica_link_jacobian(const ms__link *link, double penalty, const double *pos,
                                const double *axes, const double *radius, double J[144]);

/* --- Additions by the elastica unit (same conventions as above). --- */

/* Checks the static data of a link set once, at scene creation, so the hot
 * path need not: every link has i != j, both < np, finite length > 0,
 * kappa > 0 and twist >= 0; penalty (if not NULL) finite > 0 for every link;
 * radius of every linked particle finite > 0. Returns MS_ERR_NULL,
 * MS_ERR_NONFINITE or MS_ERR_INVALID with a message naming the link in msg
 * (MS_MSG_LEN chars, may be NULL); MS_OK otherwise. */
ms_status ms__elastica_validate(size_t np, size_t nlinks, const ms__link *links,
                                const double *penalty, const double *radius, char *msg);

/* The generalised force of one link alone, f = (F_i, tau_i, F_j, tau_j)
 * (12 doubles, overwritten): exactly what ms__elastica_forces adds for that
 * link, and what ms__elastica_link_jacobian differentiates. pos, axes and
 * radius are the flat arrays of the whole scene, indexed by link->i, ->j. */
void ms__elastica_link_forces(const ms__link *link, double penalty, const double *pos,
                              const double *axes, const double *radius, double f[12]);

/* Diagnostics of a configuration against the model's assumptions. */
typedef struct ms__elastica_diag {
  double max_len_err;  /* max |D.t0 - l| / l (the paper keeps it below 1e-3) */
  double max_rotation; /* max |theta|, theta the relative rotation vector of a
                          link: sin of the relative rotation angle; the
                          linearisation errs by about max_rotation^2 / 6 */
  double max_tension;  /* max |lambda1| l^2 / kappa: the dropped lambda1 terms
                          of (7)-(8) change shear and moments by at most about
                          a tenth of it (docs/elastica.md) */
  size_t worst_len;    /* index of the link with the largest length error */
} ms__elastica_diag;

/* Fills d for a configuration (penalty as in ms__elastica_forces). A
 * non-finite value anywhere makes every maximum +INFINITY, so a tolerance
 * test on it fails. */
void ms__elastica_diagnostics(size_t nlinks, const ms__link *links, const double *penalty,
                              const double *pos, const double *axes, const double *radius,
                              ms__elastica_diag *d);

#endif
