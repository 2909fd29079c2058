/* Which mobility a fluid gets (mobility.h). */
#include "fluid_internal.h"
#include "mobility.h"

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
  /* the periodic fluid: its solves for the residual, the unbounded fluid of
   * the same particles, level and viscosity for the Newton matrix (a dense
   * periodic matrix would cost 6n solves) */
  ms_fluid_params up;
  ms_fluid_params_default(&up);
  up.viscosity = p.viscosity;
  up.level = p.level;
  ms_fluid *aux = NULL;
  st = ms_fluid_create_ex(&up, n, ms__fluid_radii(f), &aux, msg, MS_MSG_LEN);
  if (st != MS_OK) return st;
  ms__mobility *newton = NULL;
  st = ms__mobility_create(aux, &newton, msg);
  if (st != MS_OK) {
    ms_fluid_destroy(aux);
    return st;
  }
  st = ms__mobility_solve_create(f, newton, aux, out);
  return st == MS_OK ? st : ms__fail(msg, st, "mobility: %s", ms_strerror(st));
}
