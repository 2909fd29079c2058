/* The stepper's scene: the swimmers flattened into particles and links
 * (scene.h), the links' tension stiffnesses, the transfer of the state to
 * and from the swimmers, and the checks a candidate state must pass. */
#include "stepper_internal.h"

#include "elastica.h"
#include "fcm_wall.h"
#include "fluid_internal.h"
#include "swimmer_internal.h"

#include <stdlib.h>
#include <string.h>

/* Largest |H| over one field period, sampled at 64 points (exact to 0.1 %
 * for the built-in fields, whose magnitude varies as a single harmonic). */
static double peak_field(const ms_field *f, double t0) {
  double T = ms_field_period(f), peak = 0.0;
  for (int k = 0; k < 64; k++) {
    double H[3];
    if (ms_field_eval(f, t0 + T * k / 64.0, H) != MS_OK) continue;
    double h = ms__norm3(H);
    if (h > peak) peak = h;
  }
  return peak;
}

/* Tension in the middle of a long straight chain of beads (radius a,
 * centres r apart, susceptibility chi) aligned with a field of magnitude H:
 * each moment m = alpha H / (1 - alpha zeta(3) / (pi r^3)) with
 * alpha = (4/3) pi chi a^3 (eqs. 3-4 summed along the chain), and the pairs
 * straddling the middle pull with 6 mu0 m^2 zeta(3) / (4 pi r^4) in all. */
static double chain_tension(double a, double r, double chi, double H, double mu0) {
  const double zeta3 = 1.2020569031595943;
  double alpha = 4.0 / 3.0 * M_PI * chi * a * a * a;
  double denom = 1.0 - alpha * zeta3 / (M_PI * r * r * r);
  if (!(denom > 0.05)) denom = 0.05; /* beyond chi ~ 6 the estimate is only a scale */
  double m = alpha * H / denom;
  return 6.0 * mu0 * m * m * zeta3 / (4.0 * M_PI * r * r * r * r);
}

ms_status ms__scene_build(ms__stepper_scene *s, const ms_stepper_params *p,
                          ms_swimmer *const *sw, char *msg) {
  size_t np = 0, nl = 0;
  for (size_t k = 0; k < s->nswim; k++) {
    np += sw[k]->np;
    nl += (size_t)sw[k]->p.n_beads; /* N - 1 bead links and one to the sphere */
  }
  s->np = np;
  s->ndof = 6 * np;
  ms__scene *sc = &s->sc;
  sc->np = np;
  sc->nlinks = nl;
  sc->nswim = s->nswim;
  const ms__wksp_item items[] = {MS__WK(s->swimmers, s->nswim), MS__WK(sc->radius, np),
                                 MS__WK(sc->chi, np),           MS__WK(sc->group, np),
                                 MS__WK(sc->first, s->nswim + 1), MS__WK(sc->links, nl),
                                 MS__WK(s->penalty, nl),        MS__WK(s->unit, 6 * np)};
  if (ms__wksp_reserve(&s->wk, items, sizeof items / sizeof items[0]) != MS_OK)
    return ms__fail(msg, MS_ERR_NOMEM, "stepper create: out of memory for the scene");
  memcpy(s->swimmers, sw, s->nswim * sizeof *sw);
  size_t i0 = 0, l0 = 0;
  s->min_radius = INFINITY;
  ms_field_params fp;
  ms_field_get_params(s->field, &fp);
  s->mu0 = fp.mu0; /* fields are immutable: read once, not on every evaluation */
  s->period = ms_field_period(s->field);
  s->wall_check = ms__fluid_backend(s->fluid) == MS_FLUID_WALL;
  double Hpeak = peak_field(s->field, p->t0);
  for (size_t k = 0; k < s->nswim; k++) {
    const ms_swimmer *w = sw[k];
    sc->first[k] = i0;
    for (size_t i = 0; i < w->np; i++) {
      int sphere = i + 1 == w->np;
      sc->radius[i0 + i] = ms__swimmer_radius(w, i);
      sc->chi[i0 + i] = sphere ? 0.0 : w->p.chi; /* the sphere is not magnetic */
      sc->group[i0 + i] = (int)k;
      if (sc->radius[i0 + i] < s->min_radius) s->min_radius = sc->radius[i0 + i];
      if (i + 1 < w->np) {
        ms__link *L = &sc->links[l0];
        L->i = i0 + i;
        L->j = i0 + i + 1;
        L->length = w->p.link_length;
        L->kappa = w->p.kappa;
        L->twist = w->p.twist_modulus;
        /* the default tension stiffness: 24 kappa / l^3, raised where the
         * magnetic tension would otherwise stretch a link by more than half
         * the length tolerance (short or strongly driven filaments) */
        double Ft = chain_tension(w->p.bead_radius, 2 * w->p.bead_radius + w->p.link_length,
                                  w->p.chi, Hpeak, fp.mu0);
        double k_force = 2.0 * Ft / (L->length * p->length_tol);
        double k_shear = ms__elastica_default_penalty(L);
        s->penalty[l0] = p->penalty_scale * (k_force > k_shear ? k_force : k_shear);
        l0++;
      }
    }
    i0 += w->np;
  }
  sc->first[s->nswim] = i0;
  for (size_t i = 0; i < s->ndof; i++) s->unit[i] = (i % 6) < 3 ? s->min_radius : 1.0;
  return ms__elastica_validate(np, nl, sc->links, s->penalty, sc->radius, msg);
}

void ms__scene_release(ms__stepper_scene *s) { ms__wksp_release(&s->wk); }

void ms__scene_gather(const ms__stepper_scene *s, double *pos, double *axes) {
  for (size_t k = 0; k < s->nswim; k++) {
    size_t i0 = s->sc.first[k];
    memcpy(pos + 3 * i0, s->swimmers[k]->pos, 3 * s->swimmers[k]->np * sizeof(double));
    memcpy(axes + 9 * i0, s->swimmers[k]->axes, 9 * s->swimmers[k]->np * sizeof(double));
  }
}

void ms__scene_scatter(const ms__stepper_scene *s, const double *pos, const double *axes) {
  for (size_t k = 0; k < s->nswim; k++) {
    size_t i0 = s->sc.first[k];
    memcpy(s->swimmers[k]->pos, pos + 3 * i0, 3 * s->swimmers[k]->np * sizeof(double));
    memcpy(s->swimmers[k]->axes, axes + 9 * i0, 9 * s->swimmers[k]->np * sizeof(double));
  }
}

/* Which swimmer particle i of the scene belongs to, and its place in it. */
static void describe_particle(const ms__stepper_scene *s, size_t i, char *buf, size_t len) {
  size_t k = 0;
  while (k + 1 < s->nswim && i >= s->sc.first[k + 1]) k++;
  size_t local = i - s->sc.first[k], n = s->sc.first[k + 1] - s->sc.first[k];
  if (local + 1 == n)
    snprintf(buf, len, "%zu (swimmer %zu's sphere)", i, k);
  else
    snprintf(buf, len, "%zu (swimmer %zu's bead %zu)", i, k, local);
}

ms_status ms__scene_check(const ms__stepper_scene *s, double length_tol, double t,
                          const double *pos, const double *axes, double len_err, char *msg) {
  const size_t np = s->np;
  const double *radius = s->sc.radius;
  for (size_t i = 0; i < 3 * np; i++)
    if (!isfinite(pos[i]))
      return ms__fail(msg, MS_ERR_UNSTABLE, "non-finite position of particle %zu at t = %.17g",
                      i / 3, t);
  for (size_t i = 0; i < 9 * np; i++)
    if (!isfinite(axes[i]))
      return ms__fail(msg, MS_ERR_UNSTABLE, "non-finite axes of particle %zu at t = %.17g", i / 9,
                      t);
  if (!(len_err <= length_tol))
    return ms__fail(msg, MS_ERR_LENGTH,
                    "link length error %.3g exceeds length_tol %.3g after t = %.17g "
                    "(step too large or penalty too soft)",
                    len_err, length_tol, t);
  size_t i, j;
  if (s->wall_check && (i = ms__wall_check_heights(np, pos, radius)) < np)
    return ms__fail(msg, MS_ERR_OVERLAP,
                    "particle %zu touches the wall (centre at z = %.6g, radius %g) after t = %.17g",
                    i, pos[3 * i + 2], radius[i], t);
  if (ms__find_overlap(np, pos, radius, 0, np, &i, &j)) {
    double d[3] = {pos[3 * i] - pos[3 * j], pos[3 * i + 1] - pos[3 * j + 1],
                   pos[3 * i + 2] - pos[3 * j + 2]};
    char pi[64], pj[64];
    describe_particle(s, i, pi, sizeof pi);
    describe_particle(s, j, pj, sizeof pj);
    return ms__fail(msg, MS_ERR_OVERLAP,
                    "particles %s and %s touch (distance %.6g, radii %g + %g) after t = %.17g", pi,
                    pj, ms__norm3(d), radius[i], radius[j], t);
  }
  return MS_OK;
}
