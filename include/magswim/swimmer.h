/**
 * @file swimmer.h
 * @brief A magnetic swimmer: N paramagnetic beads joined by elastic links and
 *        tethered to a non-magnetic sphere (the paper's Sec. II).
 *
 * Particles are numbered 0..N-1 for beads 1..N and N for the tethered sphere.
 * Positions are centres; body axes are three orthonormal right-handed row
 * vectors (t, p, q) per particle, t pointing along the chain towards the
 * sphere. Buffers are laid out particle after particle: positions as
 * x, y, z (3 doubles each), axes as t, p, q (9 doubles each).
 *
 * Units: any consistent set. The paper and the defaults use the bead radius
 * a = 1, viscosity eta = 1, mu0 = 1 and field frequency omega = 1.
 */
#ifndef MAGSWIM_SWIMMER_H
#define MAGSWIM_SWIMMER_H

#include <magswim/export.h>
#include <magswim/field.h>
#include <magswim/status.h>

#include <stddef.h>

MS_BEGIN_DECLS

/** Largest number of beads one swimmer may have. */
#define MS_MAX_BEADS 100000

/** Physical parameters of one swimmer. Fill with ms_swimmer_params_default() first. */
typedef struct ms_swimmer_params {
  int n_beads;          /**< N, 1 <= N <= MS_MAX_BEADS. Default 15. */
  double bead_radius;   /**< a, > 0 (length). Default 1. */
  double link_length;   /**< l, > 0 (length), and large enough that the
                             straight chain's positions resolve it (not
                             below about 1e-15 of the filament length).
                             Default 0.2. */
  double sphere_radius; /**< R of the tethered sphere, > 0 (length). Default 6. */
  double chi;           /**< magnetic susceptibility of a bead, >= 0. Default 1. */
  double kappa;         /**< bending modulus of one link, > 0 (force length^2).
                             Default: Sp = 3 at eta = omega = 1, i.e.
                             kappa = l K_b / (2a + l) with K_b = 4 pi L^4 / 81. */
  double twist_modulus; /**< twist modulus C of one link, >= 0. Default kappa. */
} ms_swimmer_params;

/**
 * The dimensionless description of a swimmer and its field (Sec. III A):
 * magnetoelastic number (24), sperm number (25) and the ratios the paper
 * fixes, with the geometry and units they are applied to.
 */
typedef struct ms_dimensionless {
  double Mn;           /**< magnetoelastic number (24), > 0. Default 10. */
  double Sp;           /**< sperm number (25), > 0. Default 3. */
  double h0;           /**< relative oscillating field strength, >= 0. Default 1. */
  double C_over_kappa; /**< twist over bending modulus, >= 0. Default 1. */
  double R_over_L;     /**< tethered sphere radius over filament length, > 0. Default 6/32.8. */
  int n_beads;         /**< N. Default 15. */
  double bead_radius;  /**< a. Default 1. */
  double link_length;  /**< l. Default 0.2. */
  double chi;          /**< susceptibility, 0 < chi < 6 (eq. 24 needs 1 - chi/6 > 0). Default 1. */
  double viscosity;    /**< eta, > 0. Default 1. */
  double mu0;          /**< permeability, > 0. Default 1. */
  double omega;        /**< field frequency, > 0. Default 1. */
} ms_dimensionless;

/** Opaque swimmer handle. */
typedef struct ms_swimmer ms_swimmer;

/** @brief Fills p with the paper's interaction-study swimmer (Mn = 10, Sp = 3, N = 15, R = 6a).
 *  @return MS_ERR_NULL if p is NULL. */
MS_API ms_status ms_swimmer_params_default(ms_swimmer_params *p);

/** @brief Fills d with the paper's interaction-study numbers (Mn = 10, Sp = 3, h0 = 1,
 *  C/kappa = 1, R = 6a, N = 15, a = 1, l = 0.2, chi = 1, eta = mu0 = omega = 1).
 *  @return MS_ERR_NULL if d is NULL. */
MS_API ms_status ms_dimensionless_default(ms_dimensionless *d);

/**
 * @brief Checks swimmer parameters as ms_swimmer_create() does, and says what is wrong.
 * @param p      parameters to check.
 * @param msg    out: one line ("" when valid), may be NULL.
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return the status ms_swimmer_create() would return: MS_OK, MS_ERR_NULL,
 *         MS_ERR_NONFINITE or MS_ERR_INVALID.
 */
MS_API ms_status ms_swimmer_params_check(const ms_swimmer_params *p, char *msg, size_t msglen);

/**
 * @brief Checks dimensionless numbers as ms_dimensionless_to_params() does,
 *        and says what is wrong.
 * The inputs are checked (each field and its range), and so are the swimmer
 * and field they give, against ms_swimmer_params_check() and
 * ms_field_params_check(): numbers that pass give parameters the library
 * accepts.
 * @param d      the numbers to check.
 * @param msg    out: one line ("" when valid), naming the field and its
 *               range, e.g. "dimensionless Sp = -3 must be > 0"; may be NULL.
 * @param msglen size of msg in bytes (the text is truncated to fit).
 * @return the status ms_dimensionless_to_params(d, sw, field) returns with
 *         a field: MS_OK, MS_ERR_NULL, MS_ERR_NONFINITE or MS_ERR_INVALID.
 */
MS_API ms_status ms_dimensionless_check(const ms_dimensionless *d, char *msg, size_t msglen);

/**
 * @brief Physical parameters from dimensionless ones (docs/model.md, Parameters:
 *        K_b = 4 pi eta omega L^4 / Sp^4, kappa = l K_b / (2a + l), H0 from (24),
 *        R = (R/L) L, C = (C/kappa) kappa).
 * @param d     the dimensionless description; validated (MS_ERR_INVALID, MS_ERR_NONFINITE),
 *              and so are the swimmer and (when asked for) the field it gives:
 *              numbers whose swimmer or field the library would refuse (an
 *              omega so small that the period overflows, say) are refused
 *              here. ms_dimensionless_check() says why.
 * @param sw    out: all fields written.
 * @param field out, may be NULL: H0, h0, omega and mu0 written; kind, phase,
 *              callback and user are left as the caller set them.
 * @return MS_OK or a validation status; nothing is written on failure.
 */
MS_API ms_status ms_dimensionless_to_params(const ms_dimensionless *d, ms_swimmer_params *sw,
                                            ms_field_params *field);

/**
 * @brief The inverse: Mn, Sp, h0, C/kappa and R/L of a swimmer in a field and fluid.
 * @param sw        swimmer parameters (validated); chi must be in (0, 6).
 * @param field     field parameters (H0, h0, omega, mu0 are read).
 * @param viscosity eta, > 0.
 * @param d         out: every field written.
 * @return MS_OK or a validation status; nothing is written on failure.
 */
MS_API ms_status ms_dimensionless_from_params(const ms_swimmer_params *sw,
                                              const ms_field_params *field, double viscosity,
                                              ms_dimensionless *d);

/**
 * @brief Derived lengths and moduli of a swimmer.
 * @param p   swimmer parameters (validated).
 * @param L   out, may be NULL: filament length N(2a + l) - l.
 * @param K_b out, may be NULL: effective bending modulus (2a + l) kappa / l.
 * @return MS_OK or the status of ms_swimmer_params_check().
 */
MS_API ms_status ms_swimmer_params_derived(const ms_swimmer_params *p, double *L, double *K_b);

/**
 * @brief Creates a swimmer in the straight configuration: the chain along +x,
 *        bead 1 at the origin, bead centres 2a + l apart, the sphere's centre
 *        a + l + R beyond bead N, every frame (x, y, z).
 * @param p   validated as by ms_swimmer_params_check(); copied.
 * @param out receives the handle; NULL on failure.
 * @return MS_OK, MS_ERR_NULL, MS_ERR_NONFINITE, MS_ERR_INVALID or MS_ERR_NOMEM.
 */
MS_API ms_status ms_swimmer_create(const ms_swimmer_params *p, ms_swimmer **out);

/** @brief Frees a swimmer; NULL is a no-op. A stepper that borrows it must be destroyed first. */
MS_API void ms_swimmer_destroy(ms_swimmer *s);

/** @brief Copies the creation parameters into out. @return MS_OK or MS_ERR_NULL. */
MS_API ms_status ms_swimmer_get_params(const ms_swimmer *s, ms_swimmer_params *out);

/** @brief Number of particles, N + 1 (beads and the sphere); 0 for NULL. */
MS_API size_t ms_swimmer_n_particles(const ms_swimmer *s);

/**
 * @brief Puts the swimmer in the straight configuration at a given place and orientation.
 * The tethered sphere's centre goes to `sphere_centre`; the chain runs from
 * it along -e1, where (e1, e2, e3) are the rows of `frame`, and every
 * particle gets the axes (t, p, q) = (e1, e2, e3). With the identity frame
 * the free end points to -x, the direction the paper's swimmer swims in.
 * @param s     the swimmer.
 * @param sphere_centre 3 doubles, finite.
 * @param frame 9 doubles, orthonormal and right-handed to 1e-9 (MS_ERR_FRAME).
 * @return MS_OK, MS_ERR_NULL, MS_ERR_NONFINITE, MS_ERR_FRAME, or
 *         MS_ERR_OVERLAP when two particles of the chain would touch as
 *         ms_swimmer_set_positions() judges it (centre distance <= sum of
 *         radii): far from the origin (a centre of 1e16 with unit beads)
 *         the positions can no longer resolve the chain. Unchanged on
 *         failure; ms_swimmer_last_error() explains.
 */
MS_API ms_status ms_swimmer_place(ms_swimmer *s, const double sphere_centre[3],
                                  const double frame[9]);

/**
 * @brief Copies the particle centres into buf.
 * @param s   the swimmer.
 * @param buf out: 3 (N + 1) doubles.
 * @param len length of buf in doubles; must be 3 (N + 1) (MS_ERR_SIZE).
 */
MS_API ms_status ms_swimmer_get_positions(const ms_swimmer *s, double *buf, size_t len);

/**
 * @brief Replaces the particle centres.
 * @param s   the swimmer.
 * @param buf 3 (N + 1) doubles, copied.
 * @param len must be 3 (N + 1).
 * @return MS_OK; MS_ERR_NULL, MS_ERR_SIZE, MS_ERR_NONFINITE, or MS_ERR_OVERLAP
 *         when two particles of the swimmer touch or overlap (centre distance
 *         <= sum of radii). The swimmer is unchanged on failure;
 *         ms_swimmer_last_error() names the pair.
 */
MS_API ms_status ms_swimmer_set_positions(ms_swimmer *s, const double *buf, size_t len);

/** @brief Copies the body axes into buf; len must be 9 (N + 1). */
MS_API ms_status ms_swimmer_get_axes(const ms_swimmer *s, double *buf, size_t len);

/**
 * @brief Replaces the body axes.
 * @param s   the swimmer.
 * @param buf 9 (N + 1) doubles, copied.
 * @param len must be 9 (N + 1).
 * @return MS_OK; MS_ERR_NULL, MS_ERR_SIZE, MS_ERR_NONFINITE, or MS_ERR_FRAME
 *         when a frame departs from orthonormal right-handed by more than 1e-9.
 *         The swimmer is unchanged on failure.
 */
MS_API ms_status ms_swimmer_set_axes(ms_swimmer *s, const double *buf, size_t len);

/**
 * @brief The message of the swimmer's last failed call ("" if its last
 *        place or set call succeeded): which particles touch, which frame is
 *        broken. Never NULL; "NULL swimmer" for NULL.
 */
MS_API const char *ms_swimmer_last_error(const ms_swimmer *s);

/** @brief Centre of the tethered sphere (the point whose motion defines the speed). */
MS_API ms_status ms_swimmer_sphere_centre(const ms_swimmer *s, double out[3]);

MS_END_DECLS

#endif
