/* The force Jacobian of a scene, K = d(F, tau)/du (eqs. 5 and 10
 * differentiated), with u = (dY_i, phi_i) per particle: Y_i <- Y_i + dY_i
 * and every axis of particle i rotated by phi_i. K is block diagonal by
 * swimmer: the links act within one, and of the magnetic forces only a
 * swimmer's own are kept (those between swimmers fall off as r^-4 from at
 * least two sphere radii apart, a thousandth of the neighbour coupling).
 * Each block is stored alone, 6 n_g x 6 n_g column-major.
 *
 *   links      the analytic link part at a state (elastica.h)
 *   magnetic   the magnetic part at bead positions and a field, by central
 *              differences of the dipole forces (eqs. 3-5), kept apart as
 *              K_mag, a cache the caller refreshes when it is stale
 *   total      K = links + K_mag
 *
 * All workspaces are reserved at create; nothing allocates later. Not
 * thread-safe (one Jacobian per thread). */
#ifndef MS_JACOBIAN_H
#define MS_JACOBIAN_H

#include "internal.h"
#include "magnetics.h"
#include "scene.h"

#include <stdint.h>

typedef struct ms__jacobian ms__jacobian;

/* For the scene sc (borrowed, with its tension stiffnesses penalty). The
 * magnetic differences solve the dipoles of swimmer g with solo[g], which
 * sees that swimmer's particles only, or, when solo is NULL, with `scene`,
 * the whole scene's solver (all borrowed; the solves move their warm
 * starts). MS_ERR_NOMEM. */
ms_status ms__jacobian_create(const ms__scene *sc, const double *penalty, ms__mag *scene,
                              ms__mag *const *solo, ms__jacobian **out);
void ms__jacobian_destroy(ms__jacobian *j);

/* The link part of K at the state (pos 3np, axes 9np) into the blocks of K
 * (which it overwrites). */
void ms__jacobian_links(ms__jacobian *j, const double *pos, const double *axes);

/* K_mag at bead positions pos (3np) in the applied field H with
 * permeability mu0: central differences with a step of 1e-6 of the smallest
 * radius (truncation ~ 1e-12 relative, round-off ~ 1e-10). On failure (a
 * dipole solve, message in msg) K_mag is incomplete and marked absent.
 * Resets the age. */
ms_status ms__jacobian_magnetic(ms__jacobian *j, const double *pos, const double H[3], double mu0,
                                char *msg);

/* K += K_mag (after ms__jacobian_links). */
void ms__jacobian_add_magnetic(ms__jacobian *j);

/* Whether K_mag holds a complete magnetic Jacobian, and how many steps it
 * has served (ms__jacobian_age_step counts one more). */
int ms__jacobian_has_magnetic(const ms__jacobian *j);
uint64_t ms__jacobian_age(const ms__jacobian *j);
void ms__jacobian_age_step(ms__jacobian *j);

/* A guarded stretch (a step): the first refresh of K_mag inside it writes
 * into a spare buffer, so that ms__jacobian_unguard(j, 1) can put the last
 * good K_mag back after a failure; ms__jacobian_unguard(j, 0) keeps the new. */
void ms__jacobian_guard(ms__jacobian *j);
void ms__jacobian_unguard(ms__jacobian *j, int failed);

/* Block g of K (or of K_mag): 6 n_g x 6 n_g column-major, where n_g is the
 * particle count of swimmer g; the block's first unknown is 6 first[g]. */
const double *ms__jacobian_block(const ms__jacobian *j, size_t g);
const double *ms__jacobian_magnetic_block(const ms__jacobian *j, size_t g);

/* K as one dense ndof x ndof matrix (column-major, zero between swimmers). */
void ms__jacobian_dense(const ms__jacobian *j, double *K);

/* The state of the cache for a checkpoint or a rollback, handed piece by
 * piece to visit(ctx, ptr, bytes): the presence flag (int) and the age
 * (uint64_t); and K_mag as the dense ndof x ndof matrix column by column,
 * its zero parts between swimmers as ptr = NULL (written as zeros, skipped
 * when read back). */
typedef void ms__jacobian_visit_fn(void *ctx, void *ptr, size_t bytes);
void ms__jacobian_visit_flags(ms__jacobian *j, ms__jacobian_visit_fn *visit, void *ctx);
void ms__jacobian_visit_matrix(ms__jacobian *j, ms__jacobian_visit_fn *visit, void *ctx);
/* Whether a restored cache is plausible (flag 0 or 1, finite entries). */
int ms__jacobian_cache_valid(const ms__jacobian *j);

#endif
