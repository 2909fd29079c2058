/* The right-hand side of eqs. (1)-(2): the forces and torques of a state
 * (the dipoles, eqs. 3-5, and the links, eqs. 6-11), for the methods and
 * ms_stepper_evaluate; and the check of a candidate state. Both are timed
 * here, at their phase boundaries. */
#include "stepper_internal.h"

#include "elastica.h"

#include <string.h>

ms_status ms__stepper_forces(ms_stepper *s, const double *pos, const double *axes, double t,
                             double *force, double *torque, double *len_err) {
  const ms__stepper_scene *sc = &s->scene;
  double H[3];
  ms_status st = ms_field_eval(sc->field, t, H);
  if (st != MS_OK)
    return ms__fail(s->msg, st, "field evaluation at t = %.17g failed: %s", t, ms_strerror(st));
  const ms__external *ext = &s->ext;
  if (ext->fn) {
    st = ext->fn(ext->ctx, t, NULL, ext->H, ext->G);
    if (st != MS_OK) return ms__fail(s->msg, st, "external field at t = %.17g failed", t);
  }
  double c0 = ms__clock();
  st = ext->fn ? ms__mag_forces_ext(s->rhs.mag, pos, H, ext->H, ext->G, sc->mu0, force)
               : ms__mag_forces(s->rhs.mag, pos, H, sc->mu0, force);
  ms__prof_add(&s->prof, MS__P_MAG, c0);
  if (st != MS_OK)
    return ms__fail(s->msg, st, "magnetic solve at t = %.17g: %s", t, ms__mag_error(s->rhs.mag));
  if (s->rhs.mag_copy) memcpy(s->rhs.mag_copy, force, 3 * sc->np * sizeof(double));
  c0 = ms__clock();
  memset(torque, 0, 3 * sc->np * sizeof(double));
  ms__elastica_forces(sc->sc.nlinks, sc->sc.links, sc->penalty, pos, axes, sc->sc.radius, force,
                      torque, len_err);
  ms__prof_add(&s->prof, MS__P_LINKS, c0);
  s->st.rhs_evals++;
  return MS_OK;
}

ms_status ms__stepper_check_state(ms_stepper *s, const double *pos, const double *axes,
                                  double len_err) {
  double c0 = ms__clock();
  ms_status st = ms__scene_check(&s->scene, s->p.length_tol, s->st.t, pos, axes, len_err, s->msg);
  ms__prof_add(&s->prof, MS__P_CHECKS, c0);
  return st;
}
