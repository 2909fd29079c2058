/* The FCM fluid solver handle (include/magswim/fluid.h, eqs. 12-18):
 * parameter validation, backend dispatch, the state of the last solve, and
 * the dense mobility for the stepper (lib/fluid_internal.h). */
#include "fluid_internal.h"

#include "fcm_kernels.h"
#include "fcm_wall.h"
#include "workspace.h"
#ifdef MS_HAVE_SPECTRAL
#include "fcm_ewald.h"
#include "fcm_spectral.h"
#endif

#include <limits.h>
#include <stdlib.h>
#include <string.h>

struct ms_fluid {
  ms_fluid_params p; /* as created, grid and support as chosen */
  size_t n;
  double *radii;
  ms__unbounded *ub; /* also the wall backend's direct part */
  int wall;          /* MS_FLUID_WALL: ub plus the images of fcm_wall.c */
#ifdef MS_HAVE_SPECTRAL
  ms__spectral *sp;
  ms__ewald *ew; /* the periodic box by the Ewald split */
#endif
  /* state of the last successful solve */
  int solved;
  double *S9;    /* 9n stresslets, row-major */
  double *s5;    /* 5n the same on the orthonormal basis (unbounded warm start) */
  double *pos0, *force0, *torque0; /* 3n inputs, for velocity_at */
  int has_torque0;
  double Einf0[9];
  int last_iter;
  /* scratch: trial results, so that failures leave everything as it was */
  double *t_s5, *t_S9, *t_vel, *t_rot;
  double *u_force, *u_torque; /* unit columns of the mobility fallback */
  ms__wksp wk;                /* every array above */
  char msg[MS_MSG_LEN];
};

/* Largest n: 11 n must fit LAPACK's int. */
#define MS_FLUID_N_MAX ((size_t)(INT_MAX / 11))

ms_status ms_fluid_params_default(ms_fluid_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->viscosity = 1.0;
  p->backend = MS_FLUID_UNBOUNDED;
  p->level = MS_FCM_FULL;
  p->stresslet_tol = 1e-10;
  p->stresslet_iter_max = 500;
  p->dense_max = 512;
  p->grid_tol = 1e-4;
  return MS_OK;
}

static int is_periodic(ms_fluid_backend b) {
  return b == MS_FLUID_PERIODIC || b == MS_FLUID_PERIODIC_EWALD;
}

static ms_status check_params(const ms_fluid_params *p, char *msg) {
  if (!isfinite(p->viscosity)) return ms__fail(msg, MS_ERR_NONFINITE, "viscosity is not finite");
  if (!(p->viscosity > 0))
    return ms__fail(msg, MS_ERR_INVALID, "viscosity = %g must be > 0", p->viscosity);
  if (p->backend != MS_FLUID_UNBOUNDED && !is_periodic(p->backend) && p->backend != MS_FLUID_WALL)
    return ms__fail(msg, MS_ERR_INVALID,
                    "backend = %d is not UNBOUNDED (0), PERIODIC (1), WALL (2) or PERIODIC_EWALD (3)",
                    (int)p->backend);
  if (p->level != MS_FCM_FORCES && p->level != MS_FCM_TORQUES && p->level != MS_FCM_FULL)
    return ms__fail(msg, MS_ERR_INVALID, "level = %d is not FORCES (1), TORQUES (2) or FULL (3)",
                    (int)p->level);
  if (p->backend == MS_FLUID_WALL && p->level == MS_FCM_FULL)
    return ms__fail(msg, MS_ERR_INVALID,
                    "the wall backend has no full level (its stresslet images are not built): "
                    "level must be FORCES (1) or TORQUES (2)");
  if (!isfinite(p->stresslet_tol))
    return ms__fail(msg, MS_ERR_NONFINITE, "stresslet_tol is not finite");
  if (!(p->stresslet_tol > 0 && p->stresslet_tol < 1))
    return ms__fail(msg, MS_ERR_INVALID, "stresslet_tol = %g must be in (0, 1)", p->stresslet_tol);
  if (p->stresslet_iter_max < 1)
    return ms__fail(msg, MS_ERR_INVALID, "stresslet_iter_max = %d must be >= 1",
                    p->stresslet_iter_max);
  /* dense_max: every value is meaningful (0: always CG). */
  for (int k = 0; k < 3; k++) {
    if (!isfinite(p->box[k])) return ms__fail(msg, MS_ERR_NONFINITE, "box[%d] is not finite", k);
    if (is_periodic(p->backend) ? !(p->box[k] > 0) : !(p->box[k] >= 0))
      return ms__fail(msg, MS_ERR_INVALID, "box[%d] = %g must be %s", k, p->box[k],
                      is_periodic(p->backend) ? "> 0 for the periodic backend" : ">= 0");
  }
  if (!isfinite(p->grid_tol)) return ms__fail(msg, MS_ERR_NONFINITE, "grid_tol is not finite");
  if (!(p->grid_tol >= 1e-12 && p->grid_tol <= 0.1))
    return ms__fail(msg, MS_ERR_INVALID, "grid_tol = %g must be in [1e-12, 0.1]", p->grid_tol);
  int zeros = (p->grid[0] == 0) + (p->grid[1] == 0) + (p->grid[2] == 0);
  if (zeros != 3) {
    for (int k = 0; k < 3; k++)
      if (p->grid[k] < 8)
        return ms__fail(msg, MS_ERR_INVALID,
                        "grid = (%d, %d, %d): all three 0 (automatic) or all >= 8", p->grid[0],
                        p->grid[1], p->grid[2]);
  }
  if (p->support < 0)
    return ms__fail(msg, MS_ERR_INVALID, "support = %d must be >= 0 (0: automatic)", p->support);
  return MS_OK;
}

ms_status ms_fluid_params_check(const ms_fluid_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? check_params(p, buf) : ms__fail(buf, MS_ERR_NULL, "fluid params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

void ms_fluid_destroy(ms_fluid *f) {
  if (!f) return;
  ms__unbounded_destroy(f->ub);
#ifdef MS_HAVE_SPECTRAL
  ms__spectral_destroy(f->sp);
  ms__ewald_destroy(f->ew);
#endif
  ms__wksp_release(&f->wk);
  free(f);
}

/* There is no handle to keep the reason of a failed create in: it goes
 * to the caller's buffer (ms_fluid_create_ex), or is dropped. */
ms_status ms_fluid_create(const ms_fluid_params *p, size_t n, const double *radii,
                          ms_fluid **out) {
  return ms_fluid_create_ex(p, n, radii, out, NULL, 0);
}

static ms_status create(const ms_fluid_params *p, size_t n, const double *radii, ms_fluid **out,
                        char *msg);

ms_status ms_fluid_create_ex(const ms_fluid_params *p, size_t n, const double *radii,
                             ms_fluid **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = create(p, n, radii, out, buf);
  ms__copy_msg(msg, msglen, st == MS_OK ? "" : buf[0] ? buf : ms_strerror(st));
  return st;
}

static ms_status create(const ms_fluid_params *p, size_t n, const double *radii, ms_fluid **out,
                        char *msg) {
  if (!out) return ms__fail(msg, MS_ERR_NULL, "out is NULL");
  *out = NULL;
  if (!p || !radii) return ms__fail(msg, MS_ERR_NULL, "%s is NULL", p ? "radii" : "params");
  ms_status st = check_params(p, msg);
  if (st != MS_OK) return st;
  if (n == 0 || n > MS_FLUID_N_MAX)
    return ms__fail(msg, MS_ERR_INVALID, "n = %zu particles must be in [1, %zu]", n,
                    (size_t)MS_FLUID_N_MAX);
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(radii[i])) return ms__fail(msg, MS_ERR_NONFINITE, "radius %zu is not finite", i);
    if (!(radii[i] > 0))
      return ms__fail(msg, MS_ERR_INVALID, "radius %zu = %g must be > 0", i, radii[i]);
  }
#ifndef MS_HAVE_SPECTRAL
  if (is_periodic(p->backend))
    return ms__fail(msg, MS_ERR_INVALID, "the periodic backend is not built in");
#endif
  ms_fluid *f = calloc(1, sizeof *f);
  if (!f) return ms__fail(msg, MS_ERR_NOMEM, "out of memory");
  f->p = *p;
  f->n = n;
  const ms__wksp_item items[] = {
      MS__WK(f->radii, n),      MS__WK(f->S9, 9 * n),     MS__WK(f->s5, 5 * n),
      MS__WK(f->pos0, 3 * n),   MS__WK(f->force0, 3 * n), MS__WK(f->torque0, 3 * n),
      MS__WK(f->t_s5, 5 * n),   MS__WK(f->t_S9, 9 * n),   MS__WK(f->t_vel, 3 * n),
      MS__WK(f->t_rot, 3 * n),  MS__WK(f->u_force, 3 * n), MS__WK(f->u_torque, 3 * n)};
  if (ms__wksp_reserve(&f->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    ms_fluid_destroy(f);
    return MS_ERR_NOMEM;
  }
  memcpy(f->radii, radii, n * sizeof(double));
  if (p->backend == MS_FLUID_UNBOUNDED || p->backend == MS_FLUID_WALL) {
    f->wall = p->backend == MS_FLUID_WALL;
    st = ms__unbounded_create(p, n, radii, &f->ub, f->msg);
  } else {
#ifdef MS_HAVE_SPECTRAL
    if (p->backend == MS_FLUID_PERIODIC) {
      st = ms__spectral_create(p, n, radii, &f->sp, f->msg);
      if (st == MS_OK) ms__spectral_grid(f->sp, f->p.grid, &f->p.support, &(double){0});
    } else {
      st = ms__ewald_create(p, n, radii, NULL, &f->ew, f->msg);
      if (st == MS_OK) {
        const ms__ewald_split *sp = ms__ewald_get_split(f->ew);
        for (int d = 0; d < 3; d++) f->p.grid[d] = sp->ng[d];
        f->p.support = sp->support;
      }
    }
#else
    st = MS_ERR_INVALID;
#endif
  }
  if (st != MS_OK) {
    ms__copy_msg(msg, MS_MSG_LEN, f->msg);
    ms_fluid_destroy(f);
    return st;
  }
  f->msg[0] = '\0';
  *out = f;
  return MS_OK;
}

ms_status ms_fluid_create_for_swimmers(const ms_fluid_params *p, ms_swimmer *const *swimmers,
                                       size_t nswim, ms_fluid **out) {
  if (!out) return MS_ERR_NULL;
  *out = NULL;
  if (!p || !swimmers) return MS_ERR_NULL;
  if (nswim == 0) return MS_ERR_INVALID;
  size_t n = 0;
  for (size_t s = 0; s < nswim; s++) {
    if (!swimmers[s]) return MS_ERR_NULL;
    n += ms_swimmer_n_particles(swimmers[s]);
  }
  double *radii = malloc(n * sizeof(double));
  if (!radii) return MS_ERR_NOMEM;
  size_t k = 0;
  for (size_t s = 0; s < nswim; s++) {
    ms_swimmer_params sp;
    ms_status st = ms_swimmer_get_params(swimmers[s], &sp);
    if (st != MS_OK) {
      free(radii);
      return st;
    }
    size_t np = ms_swimmer_n_particles(swimmers[s]);
    for (size_t i = 0; i + 1 < np; i++) radii[k++] = sp.bead_radius;
    radii[k++] = sp.sphere_radius; /* the tethered sphere comes last (scene.h) */
  }
  ms_status st = ms_fluid_create(p, n, radii, out);
  free(radii);
  return st;
}

size_t ms_fluid_n_particles(const ms_fluid *f) { return f ? f->n : 0; }

ms_status ms_fluid_get_params(const ms_fluid *f, ms_fluid_params *out) {
  if (!f || !out) return MS_ERR_NULL;
  *out = f->p;
  return MS_OK;
}

const char *ms_fluid_last_error(const ms_fluid *f) { return f ? f->msg : ""; }

ms_fcm_level ms__fluid_level(const ms_fluid *f) { return f ? f->p.level : MS_FCM_FULL; }
ms_fluid_backend ms__fluid_backend(const ms_fluid *f) {
  if (!f) return MS_FLUID_UNBOUNDED;
  return is_periodic(f->p.backend) ? MS_FLUID_PERIODIC : f->p.backend;
}
const double *ms__fluid_radii(const ms_fluid *f) { return f ? f->radii : NULL; }
const ms__unbounded *ms__fluid_unbounded(const ms_fluid *f) { return f ? f->ub : NULL; }
int ms__fluid_last_iterations(const ms_fluid *f) { return f ? f->last_iter : 0; }

static ms_status check_finite(ms_fluid *f, const double *v, size_t len, const char *what) {
  size_t k = ms__first_nonfinite(v, len);
  if (k < len)
    return ms__fail(f->msg, MS_ERR_NONFINITE, "%s of particle %zu (component %zu) is not finite",
                    what, k / 3, k % 3);
  return MS_OK;
}

/* The wall's images hold for particles at least their radius above it. */
static ms_status wall_heights(ms_fluid *f, const double *pos) {
  size_t i = ms__wall_check_heights(f->n, pos, f->radii);
  if (i == f->n) return MS_OK;
  return ms__fail(f->msg, MS_ERR_OVERLAP,
                  "particle %zu is closer to the wall than its radius (centre at z = %.9g, radius "
                  "%g: %.3g too low)",
                  i, pos[3 * i + 2], f->radii[i], f->radii[i] - pos[3 * i + 2]);
}

/* One backend solve into the trial buffers t_vel, t_rot, t_s5 / t_S9 with
 * the last stresslets as warm start. Touches no committed state. */
static ms_status backend_solve(ms_fluid *f, const double *pos, const double *force,
                               const double *torque, const double *Einf) {
  const size_t n = f->n;
  ms_status st;
  if (f->ub) {
    if (f->wall && (st = wall_heights(f, pos)) != MS_OK) return st;
    memcpy(f->t_s5, f->s5, 5 * n * sizeof(double));
    st = ms__unbounded_solve(f->ub, pos, force, torque, Einf, f->t_s5, f->t_vel, f->t_rot, f->msg);
    if (st != MS_OK) return st;
    if (f->wall)
      ms__wall_add_velocities(n, pos, f->radii, f->p.viscosity, f->p.level, force, torque,
                              f->t_vel, f->t_rot);
    for (size_t i = 0; i < n; i++) ms__fcm_5_to_sym(f->t_s5 + 5 * i, f->t_S9 + 9 * i);
    return MS_OK;
  }
#ifdef MS_HAVE_SPECTRAL
  memcpy(f->t_S9, f->S9, 9 * n * sizeof(double));
  if (f->ew)
    st = ms__ewald_solve(f->ew, pos, force, torque, f->t_vel, f->t_rot, f->t_S9, f->msg);
  else
    st = ms__spectral_solve(f->sp, pos, force, torque, f->t_vel, f->t_rot, f->t_S9, f->msg);
  if (st != MS_OK) return st;
  for (size_t i = 0; i < n; i++) ms__fcm_sym_to5(f->t_S9 + 9 * i, f->t_s5 + 5 * i);
  return MS_OK;
#else
  return ms__fail(f->msg, MS_ERR_STATE, "periodic backend not built");
#endif
}

static int backend_iterations(const ms_fluid *f) {
  if (f->ub) return ms__unbounded_last_iterations(f->ub);
#ifdef MS_HAVE_SPECTRAL
  int it = 0;
  double res = 0.0;
  if (f->ew)
    ms__ewald_stats(f->ew, &it, &res);
  else
    ms__spectral_stats(f->sp, &it, &res);
  return it;
#else
  return 0;
#endif
}

static ms_status solve_common(ms_fluid *f, const double *pos, const double *force,
                              const double *torque, const double *Einf, double *vel,
                              double *rot) {
  const size_t n = f->n;
  if (!pos || !force || !vel || !rot)
    return ms__fail(f->msg, MS_ERR_NULL, "fluid solve: %s is NULL",
                    !pos ? "pos" : !force ? "force" : !vel ? "vel" : "rot");
  ms_status st = check_finite(f, pos, 3 * n, "position");
  if (st == MS_OK) st = check_finite(f, force, 3 * n, "force");
  if (st == MS_OK && torque) st = check_finite(f, torque, 3 * n, "torque");
  if (st != MS_OK) return st;
  st = backend_solve(f, pos, force, torque, Einf);
  if (st != MS_OK) return st;
  for (size_t k = 0; k < 3 * n; k++)
    if (!isfinite(f->t_vel[k]) || !isfinite(f->t_rot[k]))
      return ms__fail(f->msg, MS_ERR_NONFINITE,
                      "fluid solve: result of particle %zu not finite (inputs too large?)", k / 3);
  for (size_t k = 0; k < 9 * n; k++)
    if (!isfinite(f->t_S9[k]))
      return ms__fail(f->msg, MS_ERR_NONFINITE, "fluid solve: stresslet of particle %zu not finite",
                      k / 9);
  /* commit: inputs first (the outputs may alias them) */
  memcpy(f->pos0, pos, 3 * n * sizeof(double));
  memcpy(f->force0, force, 3 * n * sizeof(double));
  if (torque) memcpy(f->torque0, torque, 3 * n * sizeof(double));
  else memset(f->torque0, 0, 3 * n * sizeof(double));
  f->has_torque0 = torque != NULL;
  if (Einf) memcpy(f->Einf0, Einf, sizeof f->Einf0);
  else memset(f->Einf0, 0, sizeof f->Einf0);
  memcpy(f->s5, f->t_s5, 5 * n * sizeof(double));
  memcpy(f->S9, f->t_S9, 9 * n * sizeof(double));
  f->last_iter = backend_iterations(f);
  f->solved = 1;
  memcpy(vel, f->t_vel, 3 * n * sizeof(double));
  memcpy(rot, f->t_rot, 3 * n * sizeof(double));
  f->msg[0] = '\0';
  return MS_OK;
}

ms_status ms_fluid_solve(ms_fluid *f, const double *pos, const double *force,
                         const double *torque, double *vel, double *rot) {
  if (!f) return MS_ERR_NULL;
  return solve_common(f, pos, force, torque, NULL, vel, rot);
}

ms_status ms__fluid_solve_strain(ms_fluid *f, const double *pos, const double *force,
                                 const double *torque, const double *Einf, double *vel,
                                 double *rot) {
  if (!f) return MS_ERR_NULL;
  if (!f->ub || f->wall)
    return ms__fail(f->msg, MS_ERR_STATE, "imposed strain: unbounded backend only");
  if (Einf) {
    double big = 0.0;
    for (int k = 0; k < 9; k++) {
      if (!isfinite(Einf[k]))
        return ms__fail(f->msg, MS_ERR_NONFINITE, "Einf[%d] is not finite", k);
      if (fabs(Einf[k]) > big) big = fabs(Einf[k]);
    }
    double tr = Einf[0] + Einf[4] + Einf[8];
    double asym = fmax(fabs(Einf[1] - Einf[3]), fmax(fabs(Einf[2] - Einf[6]), fabs(Einf[5] - Einf[7])));
    if (fabs(tr) > 1e-12 * big || asym > 1e-12 * big)
      return ms__fail(f->msg, MS_ERR_INVALID,
                      "Einf must be symmetric and traceless (trace %g, asymmetry %g)", tr, asym);
  }
  return solve_common(f, pos, force, torque, Einf, vel, rot);
}

ms_status ms_fluid_stresslets(const ms_fluid *f, double *S, size_t len) {
  if (!f || !S) return MS_ERR_NULL;
  if (len != 9 * f->n) return MS_ERR_SIZE;
  memcpy(S, f->S9, 9 * f->n * sizeof(double));
  return MS_OK;
}

ms_status ms_fluid_velocity_at(const ms_fluid *f, size_t m, const double *points, double *u) {
  if (!f) return MS_ERR_NULL;
  if (m == 0) return f->ub && f->solved ? MS_OK : MS_ERR_STATE;
  if (!points || !u) return MS_ERR_NULL;
  if (!f->ub || !f->solved) return MS_ERR_STATE;
  for (size_t k = 0; k < 3 * m; k++)
    if (!isfinite(points[k])) return MS_ERR_NONFINITE;
  if (f->wall)
    for (size_t p = 0; p < m; p++)
      if (points[3 * p + 2] < 0) return MS_ERR_INVALID; /* below the wall: no fluid */
  /* Validate the whole result before writing any of it (overflow for
   * absurdly distant points), then write: outputs untouched on failure. */
  for (size_t p = 0; p < m; p++) {
    double v[3];
    ms__unbounded_velocity_at(f->ub, f->pos0, f->force0, f->has_torque0 ? f->torque0 : NULL,
                              f->s5, f->Einf0, 1, points + 3 * p, v);
    if (f->wall)
      ms__wall_add_flow(f->n, f->pos0, f->radii, f->p.viscosity, f->p.level, f->force0,
                        f->has_torque0 ? f->torque0 : NULL, 1, points + 3 * p, v);
    if (!ms__finite3(v)) return MS_ERR_NONFINITE;
  }
  ms__unbounded_velocity_at(f->ub, f->pos0, f->force0, f->has_torque0 ? f->torque0 : NULL, f->s5,
                            f->Einf0, m, points, u);
  if (f->wall)
    ms__wall_add_flow(f->n, f->pos0, f->radii, f->p.viscosity, f->p.level, f->force0,
                      f->has_torque0 ? f->torque0 : NULL, m, points, u);
  return MS_OK;
}

/* MS_ERR_NONFINITE (said in f's message) at the first non-finite entry of
 * the 6n x 6n matrix M. */
static ms_status check_matrix(ms_fluid *f, const double *M) {
  const size_t lu = 6 * f->n;
  size_t k = ms__first_nonfinite(M, lu * lu);
  if (k < lu * lu)
    return ms__fail(f->msg, MS_ERR_NONFINITE, "mobility matrix: entry %zu not finite", k);
  return MS_OK;
}

ms_status ms__fluid_mobility_matrix(ms_fluid *f, const double *pos, double *M) {
  if (!f) return MS_ERR_NULL;
  if (!pos || !M) return ms__fail(f->msg, MS_ERR_NULL, "mobility matrix: %s is NULL", !pos ? "pos" : "M");
  const size_t n = f->n, lu = 6 * n;
  ms_status st = check_finite(f, pos, 3 * n, "position");
  if (st != MS_OK) return st;
  if (f->ub && ms__unbounded_has_dense(f->ub)) {
    if (f->wall && (st = wall_heights(f, pos)) != MS_OK) return st;
    st = ms__unbounded_mobility(f->ub, pos, M, f->msg);
    if (st == MS_OK && f->wall)
      ms__wall_add_mobility(n, pos, f->radii, f->p.viscosity, f->p.level, M);
  } else {
    /* Column by column from unit solves (6n solves); the trial buffers keep
     * the committed state intact, the warm start is the last stresslets. */
    memset(f->u_force, 0, 3 * n * sizeof(double));
    memset(f->u_torque, 0, 3 * n * sizeof(double));
    for (size_t c = 0; c < lu && st == MS_OK; c++) {
      double *unit = (c % 6 < 3) ? f->u_force : f->u_torque;
      size_t k = 3 * (c / 6) + c % 3;
      unit[k] = 1.0;
      st = backend_solve(f, pos, f->u_force, f->u_torque, NULL);
      unit[k] = 0.0;
      if (st != MS_OK) break;
      for (size_t i = 0; i < n; i++)
        for (int r = 0; r < 3; r++) {
          M[(6 * i + r) + lu * c] = f->t_vel[3 * i + r];
          M[(6 * i + 3 + r) + lu * c] = f->t_rot[3 * i + r];
        }
    }
  }
  if (st != MS_OK) return st;
  return check_matrix(f, M);
}
