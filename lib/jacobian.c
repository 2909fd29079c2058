/* The force Jacobian of a scene (jacobian.h). */
#include "jacobian.h"

#include "elastica.h"
#include "workspace.h"

#include <stdlib.h>
#include <string.h>

struct ms__jacobian {
  const ms__scene *sc;
  const double *penalty;
  ms__mag *scene_mag, *const *solo; /* borrowed dipole solvers */
  size_t np, nd;
  double min_radius;
  size_t *boff;          /* nswim + 1: offset of block g in the block arrays */
  double *K, *Kmag;      /* the blocks of K and of K_mag */
  double *Kmag_spare;    /* the last good K_mag while a guarded refresh runs */
  int have_kmag;         /* K_mag is complete */
  uint64_t kmag_age;     /* steps it has served */
  int guard, swapped;    /* inside a guarded stretch; K_mag swapped with the spare in it */
  double *xpos;          /* 3np: the positions, displaced one coordinate at a time */
  double *fplus, *fminus; /* 3np: the dipole forces either side */
  ms__wksp wk;
};

ms_status ms__jacobian_create(const ms__scene *sc, const double *penalty, ms__mag *scene,
                              ms__mag *const *solo, ms__jacobian **out) {
  *out = NULL;
  ms__jacobian *j = calloc(1, sizeof *j);
  if (!j) return MS_ERR_NOMEM;
  j->sc = sc;
  j->penalty = penalty;
  j->scene_mag = scene;
  j->solo = solo;
  j->np = sc->np;
  j->nd = 6 * sc->np;
  j->min_radius = INFINITY;
  for (size_t i = 0; i < sc->np; i++)
    if (sc->radius[i] < j->min_radius) j->min_radius = sc->radius[i];
  size_t blocks = 0;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t m = 6 * (sc->first[g + 1] - sc->first[g]);
    blocks += m * m;
  }
  const ms__wksp_item items[] = {MS__WK(j->boff, sc->nswim + 1), MS__WK(j->K, blocks),
                                 MS__WK(j->Kmag, blocks),       MS__WK(j->Kmag_spare, blocks),
                                 MS__WK(j->xpos, 3 * sc->np),   MS__WK(j->fplus, 3 * sc->np),
                                 MS__WK(j->fminus, 3 * sc->np)};
  if (ms__wksp_reserve(&j->wk, items, sizeof items / sizeof items[0]) != MS_OK) {
    free(j);
    return MS_ERR_NOMEM;
  }
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t m = 6 * (sc->first[g + 1] - sc->first[g]);
    j->boff[g + 1] = j->boff[g] + m * m;
  }
  *out = j;
  return MS_OK;
}

void ms__jacobian_destroy(ms__jacobian *j) {
  if (!j) return;
  ms__wksp_release(&j->wk);
  free(j);
}

/* The swimmer of particle i. */
static size_t swimmer_of(const ms__jacobian *j, size_t i) {
  return (size_t)j->sc->group[i];
}

void ms__jacobian_links(ms__jacobian *j, const double *pos, const double *axes) {
  const ms__scene *sc = j->sc;
  memset(j->K, 0, j->boff[sc->nswim] * sizeof(double));
  for (size_t l = 0; l < sc->nlinks; l++) {
    const ms__link *L = &sc->links[l];
    double B[144];
    ms__elastica_link_jacobian(L, j->penalty[l], pos, axes, sc->radius, B);
    size_t g = swimmer_of(j, L->i), i0 = 6 * sc->first[g], m = 6 * sc->first[g + 1] - i0;
    double *Kg = j->K + j->boff[g];
    size_t base[2] = {6 * L->i - i0, 6 * L->j - i0};
    /* B is row-major over (F_i, tau_i, F_j, tau_j) x (dY_i, dphi_i, dY_j, dphi_j) */
    for (int r = 0; r < 12; r++)
      for (int c = 0; c < 12; c++) Kg[(base[c / 6] + c % 6) * m + base[r / 6] + r % 6] += B[12 * r + c];
  }
}

ms_status ms__jacobian_magnetic(ms__jacobian *j, const double *pos, const double H[3], double mu0,
                                char *msg) {
  const ms__scene *sc = j->sc;
  if (j->guard && !j->swapped) {
    /* within a guarded stretch: keep the last good K_mag in the spare buffer */
    double *k = j->Kmag;
    j->Kmag = j->Kmag_spare;
    j->Kmag_spare = k;
    j->swapped = 1;
  }
  j->have_kmag = 0; /* until it is complete */
  memset(j->Kmag, 0, j->boff[sc->nswim] * sizeof(double));
  memcpy(j->xpos, pos, 3 * j->np * sizeof(double));
  double *x = j->xpos;
  const double eps = 1e-6 * j->min_radius;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t i0 = sc->first[g], i1 = sc->first[g + 1], m = 6 * (i1 - i0);
    ms__mag *mg = j->solo ? j->solo[g] : j->scene_mag;
    size_t off = j->solo ? 3 * i0 : 0; /* the solo solves see their swimmer only */
    double *Kg = j->Kmag + j->boff[g];
    for (size_t i = i0; i < i1; i++) {
      if (sc->chi[i] == 0.0) continue;
      for (int k = 0; k < 3; k++) {
        double keep = x[3 * i + k];
        x[3 * i + k] = keep + eps;
        ms_status st = ms__mag_forces(mg, x + off, H, mu0, j->fplus + off);
        if (st == MS_OK) {
          x[3 * i + k] = keep - eps;
          st = ms__mag_forces(mg, x + off, H, mu0, j->fminus + off);
        }
        x[3 * i + k] = keep;
        if (st != MS_OK)
          return ms__fail(msg, st, "magnetic Jacobian of swimmer %zu (its own numbering): %s", g,
                          ms__mag_error(mg));
        double *col = Kg + (6 * (i - i0) + (size_t)k) * m;
        for (size_t q = i0; q < i1; q++)
          for (int c = 0; c < 3; c++)
            col[6 * (q - i0) + (size_t)c] =
                (j->fplus[3 * q + c] - j->fminus[3 * q + c]) / (2 * eps);
      }
    }
  }
  j->have_kmag = 1;
  j->kmag_age = 0;
  return MS_OK;
}

void ms__jacobian_add_magnetic(ms__jacobian *j) {
  const size_t len = j->boff[j->sc->nswim];
  for (size_t k = 0; k < len; k++) j->K[k] += j->Kmag[k];
}

int ms__jacobian_has_magnetic(const ms__jacobian *j) { return j->have_kmag; }
uint64_t ms__jacobian_age(const ms__jacobian *j) { return j->kmag_age; }
void ms__jacobian_age_step(ms__jacobian *j) { j->kmag_age++; }

void ms__jacobian_guard(ms__jacobian *j) {
  j->guard = 1;
  j->swapped = 0;
}

void ms__jacobian_unguard(ms__jacobian *j, int failed) {
  j->guard = 0;
  if (failed && j->swapped) { /* the last good K_mag is in the spare buffer */
    double *k = j->Kmag;
    j->Kmag = j->Kmag_spare;
    j->Kmag_spare = k;
  }
  j->swapped = 0;
}

const double *ms__jacobian_block(const ms__jacobian *j, size_t g) { return j->K + j->boff[g]; }
const double *ms__jacobian_magnetic_block(const ms__jacobian *j, size_t g) {
  return j->Kmag + j->boff[g];
}

void ms__jacobian_dense(const ms__jacobian *j, double *K) {
  const ms__scene *sc = j->sc;
  memset(K, 0, j->nd * j->nd * sizeof(double));
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t g0 = 6 * sc->first[g], m = 6 * sc->first[g + 1] - g0;
    const double *Kg = j->K + j->boff[g];
    for (size_t c = 0; c < m; c++) memcpy(K + (g0 + c) * j->nd + g0, Kg + c * m, m * sizeof(double));
  }
}

void ms__jacobian_visit_flags(ms__jacobian *j, ms__jacobian_visit_fn *visit, void *ctx) {
  visit(ctx, &j->have_kmag, sizeof j->have_kmag);
  visit(ctx, &j->kmag_age, sizeof j->kmag_age);
}

void ms__jacobian_visit_matrix(ms__jacobian *j, ms__jacobian_visit_fn *visit, void *ctx) {
  const ms__scene *sc = j->sc;
  for (size_t g = 0; g < sc->nswim; g++) {
    size_t g0 = 6 * sc->first[g], m = 6 * sc->first[g + 1] - g0;
    double *Kg = j->Kmag + j->boff[g];
    for (size_t c = 0; c < m; c++) {
      visit(ctx, NULL, g0 * sizeof(double));
      visit(ctx, Kg + c * m, m * sizeof(double));
      visit(ctx, NULL, (j->nd - g0 - m) * sizeof(double));
    }
  }
}

int ms__jacobian_cache_valid(const ms__jacobian *j) {
  return (j->have_kmag == 0 || j->have_kmag == 1) &&
         ms__all_finite(j->Kmag, j->boff[j->sc->nswim]);
}
