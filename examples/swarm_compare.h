/* The clustered path against the dense coupled path on one scene (public
 * API only): random non-overlapping scenes of the paper's swimmer (seeded),
 * each run from the straight start by either path, and the deviations of
 * the clustered run from the dense one. swarm_accuracy.c prints them; the
 * tests run a reduced scene. */
#ifndef EXAMPLES_SWARM_COMPARE_H
#define EXAMPLES_SWARM_COMPARE_H

#include <magswim/magswim.h>

#include <stddef.h>
#include <stdio.h>

/* A random scene: the spheres' centres uniform in a cube of volume
 * swimmers (spacing L)^3, each swimmer's axis tilted from the x axis by up
 * to `spread` radians in a random direction and turned about it at random;
 * a swimmer is drawn again until every particle of it keeps a surface gap
 * of at least `gap` bead radii to every particle of the swimmers already
 * placed. */
typedef struct sc_scene {
  int swimmers;
  ms_field_kind field;
  ms_fcm_level level;
  unsigned long long seed;
  double spacing; /* filament lengths [1.5] */
  double gap;     /* bead radii [4] */
  double spread;  /* radians [0.3] */
} sc_scene;

void sc_scene_default(sc_scene *s);

/* How each path is run: periods of the field from the straight start at
 * the adaptive tol; pp the clustered path's parameters (its path field is
 * ignored). */
typedef struct sc_run {
  double periods; /* [1] */
  double tol;     /* [3e-6] */
  ms_path_params pp;
} sc_run;

void sc_run_default(sc_run *r);

/* One path's run: the final particle centres (3 * particles doubles,
 * swimmer after swimmer, owned), the start's, the CPU seconds of the
 * advance and the clusters the stepper made. */
typedef struct sc_out {
  size_t np;       /* particles of one swimmer */
  double *x0, *x1; /* 3 np swimmers doubles each */
  double cpu_s;
  size_t clusters;
  double a; /* the bead radius */
  double T; /* the field period */
  double t_end; /* the time reached */
  double min_gap; /* the start's smallest surface gap between swimmers, bead radii */
} sc_out;

/* Builds the scene and runs it on path (MS_PATH_DENSE or MS_PATH_CLUSTERS).
 * On failure prints a line naming the scene and returns the status. */
ms_status sc_run_path(const sc_scene *s, const sc_run *r, ms_stepper_path path, sc_out *out);

/* The isolated swimmer's speed over the first period from the straight
 * start (the sphere's displacement over the period), dense path, same
 * level, field and tol. */
ms_status sc_isolated_speed(const sc_scene *s, const sc_run *r, double *U_inf, double *cpu_s);

/* The deviations of b from a (same scene): the largest over the swimmers
 * of |mean velocity difference| (the spheres' displacements over the time)
 * in units of U, and the largest over the particles of |position
 * difference| in bead radii. */
void sc_deviation(const sc_out *a, const sc_out *b, int swimmers, double U, double *dv,
                  double *dx);

void sc_out_free(sc_out *o);

/* path opened for appending rows, header first when the file is new or
 * empty; NULL (and a message) if it cannot be opened. */
FILE *sc_csv_append(const char *path, const char *header);

#endif
