/* Unbounded FCM backend (docs/model.md#closed-forms): pair sums of the closed-form
 * couplings of fcm_kernels.h, each pair evaluated once and applied in both
 * directions. Internal; lib/fluid.c dispatches to it.
 *
 * Vectors: generalised forces per particle (F_i, tau_i) at 6i..6i+5 and
 * stresslet components s_i (5 per particle, orthonormal basis of
 * fcm_kernels.h) at 5i..5i+4. */
#ifndef MS_FCM_UNBOUNDED_H
#define MS_FCM_UNBOUNDED_H

#include "internal.h"

#include <magswim/fluid.h>

typedef struct ms__unbounded ms__unbounded;

/* p is validated by the caller. Allocates every workspace: at the full level
 * with n <= p->dense_max the dense 5n x 5n stresslet matrix and the 5n x 6n
 * force-to-strain matrix (55 n^2 doubles), otherwise O(n) CG vectors. */
ms_status ms__unbounded_create(const ms_fluid_params *p, size_t n, const double *radii,
                               ms__unbounded **out, char *msg);
void ms__unbounded_destroy(ms__unbounded *u);

/* One mobility solve at the level of p. torque may be NULL. Einf (9,
 * row-major, symmetric traceless) is an imposed uniform strain rate of the
 * fluid at infinity, or NULL. s5 (5n): in, the CG warm start; out, the
 * stresslets (zero below the full level). vel, rot: 3n out. Does not
 * allocate; on failure vel, rot and s5 may have been written (the caller
 * passes scratch). */
ms_status ms__unbounded_solve(ms__unbounded *u, const double *pos, const double *force,
                              const double *torque, const double *Einf, double *s5, double *vel,
                              double *rot, char *msg);

/* Dense 6n x 6n effective mobility (column-major, ld 6n) at the level of p.
 * At the full level this needs the dense workspaces (n <= dense_max):
 * MS_ERR_STATE otherwise (lib/fluid.c then falls back to unit solves). */
ms_status ms__unbounded_mobility(ms__unbounded *u, const double *pos, double *M, char *msg);

/* The full-level pieces of the dense mobility over caller-owned matrices
 * (the implicit stepper's split mobility, mobility_split.c): assemble_full
 * writes M_UU into Muu (6n x 6n), M_SS into D (5n x 5n) and M_SU into W
 * (5n x 6n), all column-major with self terms; factor replaces D by its
 * lower Cholesky factor L (MS_ERR_LINALG for a singular or nearly singular
 * M_SS: coincident centres); eliminate turns M (holding M_UU) into
 * M_UU - M_US M_SS^-1 M_SU from L, overwriting W with L^-1 M_SU. They touch
 * nothing of u, which stays free for solves. */
void ms__unbounded_assemble_full(const ms__unbounded *u, const double *pos, double *Muu,
                                 double *D, double *W);
ms_status ms__unbounded_factor(const ms__unbounded *u, double *D, char *msg);
void ms__unbounded_eliminate(const ms__unbounded *u, const double *D, double *W, double *M);

/* Whether ms__unbounded_mobility can assemble the matrix directly. */
int ms__unbounded_has_dense(const ms__unbounded *u);

/* Flow u(x) at m points (zero-width receiver) of the multipoles (F, tau, s5)
 * at pos, plus Einf.x if Einf is not NULL; torque may be NULL. The level
 * decides which multipoles enter. */
void ms__unbounded_velocity_at(const ms__unbounded *u, const double *pos, const double *force,
                               const double *torque, const double *s5, const double *Einf,
                               size_t m, const double *points, double *out);

/* CG iterations of the last full-level solve (0: dense or no stresslets). */
int ms__unbounded_last_iterations(const ms__unbounded *u);

#endif
