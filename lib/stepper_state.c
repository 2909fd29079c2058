/* The stepper's state: trial states built from it, the acceptance of a new
 * one, and its serialisation, which both the rollback of a failed step and
 * the checkpoint (checkpoint.c) use: one list of the pieces, in file order.
 * Everything that influences later steps is in it, including the cached
 * magnetic Jacobian and its age and the warm starts of the iterative dipole
 * solves, so a restored run continues bit-for-bit. */
#include "stepper_internal.h"

#include "elastica.h"

#include <string.h>

void ms__state_trial(const ms__state *st, size_t np, const double *u, double scale, double *pos,
                     double *axes) {
  for (size_t i = 0; i < np; i++) {
    double phi[3];
    for (int k = 0; k < 3; k++) {
      pos[3 * i + k] = st->pos[3 * i + k] + scale * u[6 * i + k];
      phi[k] = scale * u[6 * i + 3 + k];
    }
    ms__rotate_frame(phi, st->axes + 9 * i, axes + 9 * i);
  }
}

void ms__stepper_accept(ms_stepper *s, const double *pos, const double *axes, double h,
                        double len_err) {
  ms__state *st = &s->st;
  const ms__stepper_scene *sc = &s->scene;
  if (pos != st->pos) memcpy(st->pos, pos, 3 * sc->np * sizeof(double));
  if (axes != st->axes) memcpy(st->axes, axes, 9 * sc->np * sizeof(double));
  st->t += h;
  st->last_h = h;
  st->steps++;
  if (len_err > st->max_len_err) st->max_len_err = len_err;
  ms__elastica_diag d;
  ms__elastica_diagnostics(sc->sc.nlinks, sc->sc.links, sc->penalty, st->pos, st->axes,
                           sc->sc.radius, &d);
  if (d.max_rotation > st->max_rotation) st->max_rotation = d.max_rotation;
  if (d.max_tension > st->max_tension) st->max_tension = d.max_tension;
  ms__scene_scatter(sc, st->pos, st->axes);
}

/* The pieces handed one by one to a copier: buf NULL only counts; a piece
 * without storage (ptr NULL) is zeros in buf. */
typedef struct copier {
  unsigned char *buf;
  size_t off;
  int load; /* 0: state -> buf; 1: buf -> state */
} copier;

static void visit(void *ctx, void *ptr, size_t bytes) {
  copier *v = ctx;
  if (v->buf && bytes) {
    if (!ptr) {
      if (!v->load) memset(v->buf + v->off, 0, bytes);
    } else if (v->load) {
      memcpy(ptr, v->buf + v->off, bytes);
    } else {
      memcpy(v->buf + v->off, ptr, bytes);
    }
  }
  v->off += bytes;
}

static void visit_state(ms_stepper *s, copier *v, int with_kmag) {
  ms__state *st = &s->st;
  const size_t np = s->scene.np, nd = s->scene.ndof;
  visit(v, &st->t, sizeof st->t);
  visit(v, st->ck_step, sizeof st->ck_step);
  visit(v, &st->last_h, sizeof st->last_h);
  visit(v, &st->steps, sizeof st->steps);
  visit(v, &st->rhs_evals, sizeof st->rhs_evals);
  visit(v, &st->jac_builds, sizeof st->jac_builds);
  visit(v, &st->rejected, sizeof st->rejected);
  visit(v, &st->max_len_err, sizeof st->max_len_err);
  visit(v, &st->max_rotation, sizeof st->max_rotation);
  visit(v, &st->max_tension, sizeof st->max_tension);
  visit(v, st->pos, 3 * np * sizeof(double));
  visit(v, st->axes, 9 * np * sizeof(double));
  visit(v, st->prev_pos, 3 * np * sizeof(double));
  visit(v, st->prev_axes, 9 * np * sizeof(double));
  visit(v, st->prev_vel, 3 * np * sizeof(double));
  visit(v, st->prev_rot, 3 * np * sizeof(double));
  visit(v, st->inc, nd * sizeof(double));
  visit(v, st->inc2, nd * sizeof(double));
  visit(v, &st->last_h2, sizeof st->last_h2);
  visit(v, &st->h_next, sizeof st->h_next);
  visit(v, &st->hist, sizeof st->hist);
  visit(v, st->vel, 3 * np * sizeof(double));
  visit(v, st->rot, 3 * np * sizeof(double));
  /* the magnetic Jacobian's cache (the explicit method has none: zeros),
   * with the tension penalties between its flags and its matrix */
  if (s->imp.jac) {
    ms__jacobian_visit_flags(s->imp.jac, visit, v);
  } else {
    visit(v, NULL, sizeof(int));
    visit(v, NULL, sizeof(uint64_t));
  }
  visit(v, s->scene.penalty, s->scene.sc.nlinks * sizeof(double));
  if (s->imp.jac && with_kmag) ms__jacobian_visit_matrix(s->imp.jac, visit, v);
  /* the warm starts of the iterative dipole solves (none with the dense one) */
  for (size_t k = 0; k <= (s->rhs.mag_solo ? s->scene.nswim : 0); k++) {
    void *ptr[3];
    size_t bytes[3];
    size_t n = ms__mag_warm_pieces(k == 0 ? s->rhs.mag : s->rhs.mag_solo[k - 1], ptr, bytes);
    for (size_t i = 0; i < n; i++) visit(v, ptr[i], bytes[i]);
  }
}

size_t ms__state_bytes(ms_stepper *s, int with_kmag) {
  copier v = {NULL, 0, 0};
  visit_state(s, &v, with_kmag);
  return v.off;
}

void ms__state_copy(ms_stepper *s, void *buf, int load, int with_kmag) {
  copier v = {buf, 0, load};
  visit_state(s, &v, with_kmag);
}

ms_status ms__state_plausible(ms_stepper *s) {
  const ms__state *st = &s->st;
  const size_t np = s->scene.np, nd = s->scene.ndof;
  if (!isfinite(st->t) || !(st->ck_step[0] > 0) || !isfinite(st->ck_step[0]) ||
      !(st->ck_step[1] >= 0) || !isfinite(st->ck_step[1]) || !(st->last_h >= 0) ||
      !isfinite(st->last_h) || !(st->last_h2 >= 0) || !isfinite(st->last_h2) ||
      !(st->h_next > 0) || !isfinite(st->h_next))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible time or step size");
  if (!ms__time_resolves(st->t, s->p.tol > 0 ? st->h_next : st->dt))
    return ms__fail(s->msg, MS_ERR_FORMAT,
                    "checkpoint time t = %.17g is more than 2^32 steps of %g from 0: the time "
                    "cannot follow such steps",
                    st->t, s->p.tol > 0 ? st->h_next : st->dt);
  if (s->imp.jac && !ms__jacobian_cache_valid(s->imp.jac))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible magnetic Jacobian");
  if (st->hist < 0 || st->hist > 2)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint history length out of range");
  if (!(st->max_len_err >= 0) || !(st->max_rotation >= 0) || !(st->max_tension >= 0))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint diagnostics out of range");
  if (!ms__all_finite(st->pos, 3 * np) || !ms__all_finite(st->axes, 9 * np) ||
      !ms__all_finite(st->prev_pos, 3 * np) || !ms__all_finite(st->prev_axes, 9 * np) ||
      !ms__all_finite(st->prev_vel, 3 * np) || !ms__all_finite(st->prev_rot, 3 * np) ||
      !ms__all_finite(st->inc, nd) || !ms__all_finite(st->inc2, nd) ||
      !ms__all_finite(st->vel, 3 * np) || !ms__all_finite(st->rot, 3 * np))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds a non-finite state");
  for (size_t l = 0; l < s->scene.sc.nlinks; l++)
    if (!(s->scene.penalty[l] > 0) || !isfinite(s->scene.penalty[l]))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint penalty of link %zu is impossible", l);
  for (size_t k = 0; k <= (s->rhs.mag_solo ? s->scene.nswim : 0); k++)
    if (!ms__mag_warm_valid(k == 0 ? s->rhs.mag : s->rhs.mag_solo[k - 1]))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible dipole warm start");
  for (size_t i = 0; i < np; i++)
    if (!(ms__frame_defect(st->axes + 9 * i) <= MS_FRAME_TOL))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint frame of particle %zu is not orthonormal",
                      i);
  return MS_OK;
}

/* A step's snapshot leaves the magnetic Jacobian out: a step never
 * overwrites it in place (ms__jacobian_guard). */
void ms__stepper_snapshot(ms_stepper *s) { ms__state_copy(s, s->snapshot, 0, 0); }

void ms__stepper_put_back(ms_stepper *s) {
  uint64_t rhs = s->st.rhs_evals, jac = s->st.jac_builds, rej = s->st.rejected;
  ms__state_copy(s, s->snapshot, 1, 0);
  s->st.rhs_evals = rhs;
  s->st.jac_builds = jac;
  s->st.rejected = rej;
}

void ms__stepper_begin(ms_stepper *s) {
  ms__stepper_snapshot(s);
  if (s->imp.jac) ms__jacobian_guard(s->imp.jac);
}

void ms__stepper_end(ms_stepper *s, ms_status st) {
  if (st == MS_OK) {
    if (s->imp.jac) ms__jacobian_unguard(s->imp.jac, 0);
    return;
  }
  ms__stepper_put_back(s);
  if (s->imp.jac) ms__jacobian_unguard(s->imp.jac, 1);
  ms__scene_scatter(&s->scene, s->st.pos, s->st.axes);
}
