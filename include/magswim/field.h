/**
 * @file field.h
 * @brief The applied magnetic field H(t): planar (eq. 23), rotating (eq. 26)
 *        or supplied by the caller.
 *
 * The field is uniform in space; only its time dependence is modelled. It
 * also carries the permeability mu0 of the medium, used in the magnetic force
 * (eq. 5). Units are the caller's, used consistently: with the paper's choice
 * (bead radius a = 1, eta = 1, mu0 = 1, omega = 1) times are in 1/omega.
 */
#ifndef MAGSWIM_FIELD_H
#define MAGSWIM_FIELD_H

#include <magswim/export.h>
#include <magswim/status.h>

#include <stddef.h>

MS_BEGIN_DECLS

/** Which time dependence the field has. */
typedef enum ms_field_kind {
  /** H = -H0 (1, h0 cos(omega t + phase), 0), eq. (23). */
  MS_FIELD_PLANAR = 0,
  /** H = -H0 (1, h0 cos(omega t + phase), h0 sin(omega t + phase)), eq. (26). */
  MS_FIELD_ROTATING = 1,
  /** H from the user's callback; H0, h0 and phase are ignored, omega still
   *  sets the period used for period averages and progress. */
  MS_FIELD_CALLBACK = 2
} ms_field_kind;

/**
 * A user-supplied field.
 * @param t     time.
 * @param H     out: the field at time t (3 components).
 * @param user  the pointer given in ms_field_params::user.
 * @return MS_OK, or any other status to stop the caller (it is reported as
 *         MS_ERR_CALLBACK). The callback must be safe to call from whichever
 *         thread evaluates the field. It must return: it must not throw a C++
 *         exception (unwinding through the library's C frames aborts or
 *         leaks) and must not longjmp out; report trouble by returning a
 *         failure, which the caller then sees with the state it had.
 */
typedef ms_status (*ms_field_fn)(double t, double H[3], void *user);

/** Parameters of a field. Fill with ms_field_params_default() first. */
typedef struct ms_field_params {
  ms_field_kind kind;   /**< planar, rotating or callback. Default planar. */
  double H0;            /**< field strength, > 0 (units of H). Default 1. */
  double h0;            /**< relative strength of the oscillating part, >= 0. Default 1. */
  double omega;         /**< angular frequency, > 0 (1/time). Default 1. */
  double phase;         /**< phase added to omega t (radians), finite. Default 0. */
  double mu0;           /**< permeability of the medium, > 0. Default 1. */
  ms_field_fn callback; /**< required for MS_FIELD_CALLBACK, else ignored. */
  void *user;           /**< passed to the callback; borrowed, never freed. */
} ms_field_params;

/** Opaque field handle. */
typedef struct ms_field ms_field;

/**
 * @brief Fills p with the defaults: planar, H0 = 1, h0 = 1, omega = 1,
 *        phase = 0, mu0 = 1, no callback.
 * @return MS_ERR_NULL if p is NULL.
 */
MS_API ms_status ms_field_params_default(ms_field_params *p);

/**
 * @brief Creates a field.
 * Every field of p is checked: finite values, H0 > 0, h0 >= 0, omega > 0,
 * mu0 > 0, a known kind, a callback present for MS_FIELD_CALLBACK.
 * @param p   parameters; copied, so p may be freed afterwards.
 * @param out receives the new handle; set to NULL on failure.
 * @return MS_OK; MS_ERR_NULL, MS_ERR_INVALID, MS_ERR_NONFINITE or MS_ERR_NOMEM.
 */
MS_API ms_status ms_field_create(const ms_field_params *p, ms_field **out);

/** @brief Frees a field; NULL is a no-op. Objects that borrow it must be destroyed first. */
MS_API void ms_field_destroy(ms_field *f);

/**
 * @brief Evaluates H(t).
 * @param f the field.
 * @param t time, finite.
 * @param H out: 3 components; untouched on failure.
 * @return MS_OK; MS_ERR_NULL; MS_ERR_NONFINITE for a non-finite t, a
 *         callback result that is not finite, or a field that overflows
 *         (extreme H0 h0, or omega t beyond the range of doubles);
 *         MS_ERR_CALLBACK when the callback returns a failure.
 * Thread-safe for a built-in field; for a callback field, as safe as the callback.
 */
MS_API ms_status ms_field_eval(const ms_field *f, double t, double H[3]);

/** @brief Copies the parameters the field was created with into out. */
MS_API ms_status ms_field_get_params(const ms_field *f, ms_field_params *out);

/** @brief The field's period 2 pi / omega; 0 for a NULL field. */
MS_API double ms_field_period(const ms_field *f);

/**
 * @brief Checks parameters as ms_field_create() does, and says what is wrong.
 * @param p      parameters to check.
 * @param msg    out: a one-line explanation ("" when valid); may be NULL.
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return the status ms_field_create() would return for p.
 */
MS_API ms_status ms_field_params_check(const ms_field_params *p, char *msg, size_t msglen);

MS_END_DECLS

#endif
