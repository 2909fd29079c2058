/* Linearised elastic links between beads (eqs. 6-11, MODEL.md s. 4).
 * Internal interface called by the stepper; tests link it directly. */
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
 * receives max_k |D.t0 - l| / l. Does not allocate; cannot fail on finite
 * input. */
void ms__elastica_forces(size_t nlinks, const ms__link *links, const double *penalty,
                         const double *pos, const double *axes, const double *radius,
                         double *force, double *torque, double *max_len_err);

/* Largest relative length error max_k |D.t0 - l| / l of a configuration. */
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

#endif
