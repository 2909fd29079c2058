/* Which mobility a fluid gets (mobility.h). */
#include "fluid_internal.h"
#include "mobility.h"

/* The image correction's drift budget per entry, relative to its block's
 * self term: it decides only how fast the Newton iteration converges (the
 * residual is the periodic solve). Measured on one swimmer in a box of two
 * filament lengths (docs/fcm_periodic.md, "Time stepping"): 1e-3 refreshes
 * nearly every step, 1e-1 once a period with a third more Newton
 * rebuilds; 1e-2 costs least. */
#define MS__IMAGE_BUDGET 1e-2
/* The Ewald fluid's grid_tol for the correction: a tenth of the budget. */
#define MS__IMAGE_GRID_TOL 1e-3
/* The most particles that get the correction: a refresh costs 6n solves of
 * O(n) each, which must stay below the Newton iterations it saves; measured
 * on one swimmer (16 particles) and a few (docs/fcm_periodic.md), not on
 * suspensions of hundreds. */
#define MS__IMAGE_MAX_N 128

ms_status ms__mobility_create(ms_fluid *f, ms__mobility **out, char *msg) {
  if (!out) return ms__fail(msg, MS_ERR_NULL, "mobility: out is NULL");
  *out = NULL;
  if (!f) return ms__fail(msg, MS_ERR_NULL, "mobility: fluid is NULL");
  ms_fluid_params p;
  ms_fluid_get_params(f, &p);
  const size_t n = ms_fluid_n_particles(f);
  ms_status st;
  if (ms__fluid_backend(f) != MS_FLUID_PERIODIC) { /* either periodic method */
    /* the unbounded full level keeps the stresslet elimination, the O(n^3)
     * part, apart while the dense workspaces are allowed (n <= dense_max);
     * the wall fluid's matrix is the unbounded one plus its images */
    st = p.backend == MS_FLUID_UNBOUNDED && p.level == MS_FCM_FULL && n <= p.dense_max
             ? ms__mobility_split_create(f, out)
             : ms__mobility_dense_create(f, out);
    return st == MS_OK ? st : ms__fail(msg, st, "mobility: %s", ms_strerror(st));
  }
  /* the periodic fluid: its solves for the residual. The Newton matrix is
   * the unbounded fluid's (same particles, level and viscosity) plus, for
   * a few swimmers, the images' correction (mobility_image.c:
   * without it the iteration takes 10 to 13 periodic solves a step; a whole
   * periodic matrix every step would cost 6n). The correction comes from
   * unit solves of an Ewald fluid, f itself or one of its box at
   * MS__IMAGE_GRID_TOL, far cheaper per solve than a grid set by the beads. */
  ms_fluid_params up;
  ms_fluid_params_default(&up);
  up.viscosity = p.viscosity;
  up.level = p.level;
  ms_fluid *aux = NULL;
  st = ms_fluid_create_ex(&up, n, ms__fluid_radii(f), &aux, msg, MS_MSG_LEN);
  if (st != MS_OK) return st;
  ms__mobility *newton = NULL;
  if (n <= p.dense_max && n <= MS__IMAGE_MAX_N) {
    ms_fluid *corr = f;
    int own = p.backend != MS_FLUID_PERIODIC_EWALD || p.grid_tol < MS__IMAGE_GRID_TOL;
    if (own) {
      ms_fluid_params ep = p;
      ep.backend = MS_FLUID_PERIODIC_EWALD;
      ep.grid_tol = p.grid_tol > MS__IMAGE_GRID_TOL ? p.grid_tol : MS__IMAGE_GRID_TOL;
      ep.grid[0] = ep.grid[1] = ep.grid[2] = 0;
      ep.support = 0;
      if (ms_fluid_create_ex(&ep, n, ms__fluid_radii(f), &corr, NULL, 0) != MS_OK) corr = NULL;
    }
    if (corr) { /* else the unbounded matrix alone, as above dense_max */
      st = ms__mobility_image_create(corr, own, aux, MS__IMAGE_BUDGET, &newton);
      if (st != MS_OK) return ms__fail(msg, st, "mobility: %s", ms_strerror(st));
      aux = NULL; /* the image mobility's */
    }
  }
  if (!newton) {
    st = ms__mobility_create(aux, &newton, msg);
    if (st != MS_OK) {
      ms_fluid_destroy(aux);
      return st;
    }
  }
  st = ms__mobility_solve_create(f, newton, aux, out);
  return st == MS_OK ? st : ms__fail(msg, st, "mobility: %s", ms_strerror(st));
}
