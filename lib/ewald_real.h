/* The real-space sum of the Ewald split (docs/fcm_periodic.md, "The Ewald
 * split"): for every receiver, the short-ranged couplings (ewald_kernel.h)
 * of all particles and periodic images closer than the cut-off r_c,
 * found with a cell list. Each receiver adds its neighbours in a fixed
 * order, so threaded sums give the serial bits. Internal. */
#ifndef MS_EWALD_REAL_H
#define MS_EWALD_REAL_H

#include "internal.h"

typedef struct ms__ewald_real ms__ewald_real;

/* n particles of these radii in the box, screen variance c = 1/(4 xi^2),
 * cut-off rc, level 1..3 (FORCES, TORQUES, FULL: which blocks), viscosity
 * eta. Tables of the kernel within eps (ms__ewald_table_build) for up to
 * MS__EWALD_TABLE_CLASSES distinct radii, direct evaluation beyond.
 * MS_ERR_NOMEM. */
enum { MS__EWALD_TABLE_CLASSES = 6 };
ms_status ms__ewald_real_create(size_t n, const double *radii, const double box[3], double c,
                                double rc, int level, double eta, double eps,
                                ms__ewald_real **out);
void ms__ewald_real_destroy(ms__ewald_real *r);

/* The cell list of centres pos (3n, anywhere: wrapped into the box). */
void ms__ewald_real_points(ms__ewald_real *r, const double *pos);

/* V (3n), O (3n) and mE (5n, may be NULL) overwritten with the real-space
 * part of the velocities, rotation rates and minus the strain rates (on
 * the orthonormal basis of fcm_kernels.h) from forces F (3n), torques T
 * (3n, may be NULL) and stresslets S5 (5n, orthonormal basis, may be
 * NULL; FULL only). At FORCES only V <- F and O <- F are summed; mE only
 * at FULL. direct: evaluate the kernel instead of its tables (tests). */
void ms__ewald_real_apply(ms__ewald_real *r, const double *F, const double *T, const double *S5,
                          double *V, double *O, double *mE, int direct);

/* Pairs within the cut-off (receiver-neighbour, both orders, self and own
 * images included) of the last ms__ewald_real_apply; bytes held (tables,
 * cell list and sorted copies). */
size_t ms__ewald_real_pairs(const ms__ewald_real *r);
size_t ms__ewald_real_bytes(const ms__ewald_real *r);

#endif
