/* Shared by the example programs: building the one-swimmer scene from a
 * handful of options, running it period by period until its speed
 * converges, and progress on stderr. Uses only the public API. */
#ifndef EXAMPLES_SUPPORT_H
#define EXAMPLES_SUPPORT_H

#include "clock.h"
#include "options.h"

#include <magswim/magswim.h>

#include <stdio.h>

#ifndef M_PI /* not in strict C11 */
#define M_PI 3.14159265358979323846
#endif

typedef struct ex_config {
  ms_field_kind field;      /* planar (23) or rotating (26) */
  ms_fcm_level level;       /* FCM multipoles */
  ms_fluid_backend backend; /* unbounded or periodic */
  ms_method method;         /* implicit or explicit */
  double Mn, Sp, h0;        /* eqs. (24), (25) and the field ratio */
  int N;                    /* beads */
  double R;                 /* sphere radius in bead radii (used when R_over_L <= 0) */
  double R_over_L;          /* sphere radius over filament length, if > 0 */
  double dt;                /* time step in 1/omega; 0: the stepper's default */
  double box;               /* periodic box side in bead radii; 0: 8 L */
  double grid_tol;          /* periodic grid tolerance */
  double penalty_scale;     /* link tension penalty multiplier */
  double tol;               /* adaptive step tolerance (implicit); 0: fixed steps of dt */
} ex_config;

/* The paper's interaction-study swimmer: planar, full, unbounded, implicit,
 * Mn = 10, Sp = 3, h0 = 1, N = 15, R = 6. */
void ex_config_default(ex_config *c);

/* The swimmer and the field of c (ms_dimensionless_to_params), and the
 * filament length L (bead radii). */
ms_status ex_config_params(const ex_config *c, ms_swimmer_params *sp, ms_field_params *fp,
                           double *L);

typedef struct ex_sim {
  ms_swimmer *sw;
  ms_field *field;
  ms_fluid *fluid;
  ms_stepper *st;
  ms_swimmer_params sp;
  ms_field_params fp;
  double L;       /* filament length */
  double T;       /* field period */
  size_t np;      /* particles */
  int quiet;      /* no progress lines */
  double x_start; /* sphere x at the start of the current period */
  /* if set, ex_sim_period advances through this writer (on st), which
   * records its frames on the way; the caller creates and destroys it, and
   * destroys it before ex_sim_switch replaces st */
  ms_trajectory *traj;
} ex_sim;

/* Builds the scene: the sphere at the origin, the chain along +x behind it.
 * On failure prints a one-line reason to stderr and returns the status. */
ms_status ex_sim_create(const ex_config *c, ex_sim *s);
void ex_sim_destroy(ex_sim *s);

/* Replaces the fluid and the stepper by those of c (level, backend, box,
 * method, steps) at the swimmer's current state and time: a periodic run
 * can start from an unbounded one past the straight start's initial layer.
 * The stepper's history restarts. */
ms_status ex_sim_switch(ex_sim *s, const ex_config *c);

/* Advances one field period (with ms_trajectory_advance when s->traj is
 * set) and returns its scaled speed U = -(x_end - x_start) / (T L omega)
 * of the sphere's centre. */
ms_status ex_sim_period(ex_sim *s, double *U);

/* Runs periods until |U_p - U_{p-1}| <= tol |U_p| (after min_periods) or
 * max_periods; reports the last U, the one before, the periods run and
 * whether it converged. Progress on stderr unless s->quiet. */
ms_status ex_sim_converge(ex_sim *s, int min_periods, int max_periods, double tol, double *U,
                          double *U_prev, int *periods, int *converged);

/* The trajectory formats a file name asks for (ms_trajectory_format flags):
 * MS_TRAJ_XYZ for a name ending in .xyz, MS_TRAJ_VTP for .pvd or .vtp,
 * both for any other. */
unsigned ex_output_formats(const char *file);

/* Option choices (options.h) for the enums, values the enums' own, and
 * the names they print as. */
extern const ex_choice ex_field_choices[];   /* planar, rotating */
extern const ex_choice ex_level_choices[];   /* forces, torques, full */
extern const ex_choice ex_backend_choices[]; /* unbounded, periodic, ewald */
extern const ex_choice ex_method_choices[];  /* implicit, explicit */
const char *ex_level_name(ms_fcm_level level);

/* Either periodic box: the spectral grid or the Ewald split (the faster
 * one for stepping, docs/fcm_periodic.md section 9). */
static inline int ex_backend_periodic(ms_fluid_backend b) {
  return b == MS_FLUID_PERIODIC || b == MS_FLUID_PERIODIC_EWALD;
}

#endif
