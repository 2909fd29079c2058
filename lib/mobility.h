/* The mobility of a frozen configuration, as the implicit stepper uses it:
 * made for a fluid by ms__mobility_create, owned by its caller (the stepper),
 * destroyed with ms__mobility_destroy. It maps generalised forces x = (F_i,
 * tau_i) at 6i..6i+5 to generalised velocities y = (V_i, Omega_i) in the
 * same order, at the fluid's level (fluid_internal.h,
 * ms__fluid_mobility_matrix, gives the same M as a matrix).
 *
 * The one rule of use, enforced here: first freeze at a configuration; then
 * apply and the Newton-matrix forms refer to that configuration until the
 * next freeze. A failed freeze or a failed matrix form leaves nothing frozen
 * (MS_ERR_STATE until the next freeze); a failed apply keeps the freeze (it
 * failed on its vector). Nothing else changes a mobility: fluid solves of the
 * fluid it was made for do not disturb a freeze.
 *
 *   freeze(pos)       the expensive part, once a step (an O(n^3) factorisation
 *                     for a dense implementation, a copy of pos for a
 *                     matrix-free one)
 *   apply(x, y)       y = M x in double, to round-off of the fluid's own
 *                     solve (the Newton residual, many times a step)
 *   matrix_single     M in single precision, 6n x 6n column-major, owned by
 *                     the mobility (a Newton matrix factorised in single)
 *   matrix_double     the same in double
 *
 * A matrix form may be the exact M or an approximation of it (the periodic
 * implementation returns the unbounded fluid's plus a lagged image
 * correction, or the unbounded one alone for many particles): it serves only the Newton
 * matrix, whose iteration converges to the root of the exact residual. The
 * matrices stay valid until the next freeze; matrix_double may reuse the
 * storage of the single-precision one's inputs.
 *
 * Implementations (one per backend and level, chosen by ms__mobility_create):
 *   mobility_dense.c  the whole M assembled at freeze (unbounded and wall
 *                     fluids at FORCES and TORQUES; unbounded FULL above
 *                     dense_max from unit solves)
 *   mobility_split.c  unbounded FULL up to dense_max: M_UU and the Cholesky
 *                     factor of M_SS, exact apply in O(n^2), the O(n^3)
 *                     elimination only for a matrix form
 *   mobility_solve.c  matrix-free: apply is a solve of the fluid (periodic),
 *                     the matrix forms those of another mobility
 *   mobility_image.c  the unbounded matrix plus an image correction from
 *                     a periodic fluid's unit solves, refreshed when it has
 *                     drifted: the Newton matrix of the periodic
 *                     matrix-free mobility for a few swimmers
 * Another implementation (pair blocks applied without a matrix, a
 * block-diagonal Newton form) fills the same table; the stepper does not
 * change. Not thread-safe: one mobility per thread. */
#ifndef MS_MOBILITY_H
#define MS_MOBILITY_H

#include "internal.h"

#include <magswim/fluid.h>

typedef struct ms__mobility ms__mobility;

typedef struct ms__mobility_ops {
  const char *name;
  ms_status (*freeze)(ms__mobility *m, const double *pos);
  ms_status (*apply)(ms__mobility *m, const double *x, double *y);
  ms_status (*matrix_single)(ms__mobility *m, const float **Mf);
  ms_status (*matrix_double)(ms__mobility *m, const double **M);
  void (*destroy)(ms__mobility *m);
} ms__mobility_ops;

/* The part every implementation shares; each embeds it as its first member. */
struct ms__mobility {
  const ms__mobility_ops *ops;
  size_t n;   /* particles: vectors have 6n entries */
  int frozen; /* a configuration is frozen (set here, not by the implementations) */
  char msg[MS_MSG_LEN];
};

/* The mobility of fluid f (borrowed: it must outlive the mobility) for its
 * backend and level. Reserves every workspace; nothing is frozen. Errors:
 * MS_ERR_NULL, MS_ERR_NOMEM, or the creation status of an auxiliary fluid
 * (message in msg, of MS_MSG_LEN). */
ms_status ms__mobility_create(ms_fluid *f, ms__mobility **out, char *msg);

/* Constructors of the implementations (ms__mobility_create picks one). */
ms_status ms__mobility_dense_create(ms_fluid *f, ms__mobility **out);
ms_status ms__mobility_split_create(ms_fluid *f, ms__mobility **out);
/* apply by solves of f; matrix forms from `newton` (taken over, destroyed
 * with the mobility, as is `aux`, the fluid newton was made for, if not NULL). */
ms_status ms__mobility_solve_create(ms_fluid *f, ms__mobility *newton, ms_fluid *aux,
                                    ms__mobility **out);

/* M = the unbounded fluid aux's matrix (aux taken over, destroyed with
 * the mobility, as f is if own_f) + the image correction from the periodic
 * fluid f's unit solves, kept within `budget` per entry relative to its
 * block's self term (mobility_image.c). On failure both are destroyed as
 * they would have been with the mobility. MS_ERR_NOMEM, MS_ERR_SIZE. */
ms_status ms__mobility_image_create(ms_fluid *f, int own_f, ms_fluid *aux, double budget,
                                    ms__mobility **out);

/* What the image mobility did since creation (zero for another kind):
 * freezes, refreshes of the correction (6n periodic solves each), and the
 * largest drift of the correction found at a refresh, relative to the
 * self terms (the error the lag carried, to compare with the budget). */
typedef struct ms__image_stats {
  unsigned long freezes, refreshes;
  double worst_drift;
} ms__image_stats;
void ms__mobility_image_stats(const ms__mobility *m, ms__image_stats *s);

static inline void ms__mobility_destroy(ms__mobility *m) {
  if (m) m->ops->destroy(m);
}

static inline const char *ms__mobility_error(const ms__mobility *m) { return m->msg; }

static inline ms_status ms__mobility_freeze(ms__mobility *m, const double *pos) {
  m->frozen = 0;
  ms_status st = m->ops->freeze(m, pos);
  m->frozen = st == MS_OK;
  return st;
}

static inline ms_status ms__mobility_not_frozen(ms__mobility *m) {
  return ms__fail(m->msg, MS_ERR_STATE, "mobility (%s): nothing frozen", m->ops->name);
}

static inline ms_status ms__mobility_apply(ms__mobility *m, const double *x, double *y) {
  return m->frozen ? m->ops->apply(m, x, y) : ms__mobility_not_frozen(m);
}

static inline ms_status ms__mobility_matrix_single(ms__mobility *m, const float **Mf) {
  if (!m->frozen) return ms__mobility_not_frozen(m);
  ms_status st = m->ops->matrix_single(m, Mf);
  m->frozen = st == MS_OK;
  return st;
}

static inline ms_status ms__mobility_matrix_double(ms__mobility *m, const double **M) {
  if (!m->frozen) return ms__mobility_not_frozen(m);
  ms_status st = m->ops->matrix_double(m, M);
  m->frozen = st == MS_OK;
  return st;
}

#endif
