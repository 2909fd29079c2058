/* The distributed periodic solver (include/magswim/mpi_fluid.h): creation on a
 * communicator, the collective agreement on every call's status, the
 * accessors. The solve is in mpi_solve.c. */
#include "mpi_internal.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

ms_status ms__mpi_agree(MPI_Comm comm, ms_status st, char *msg) {
  int rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int key = st != MS_OK ? rank : size, root = size;
  MPI_Allreduce(&key, &root, 1, MPI_INT, MPI_MIN, comm);
  if (root == size) return MS_OK;
  /* the status and the message travel together from the lowest failing rank */
  char buf[MS_MSG_LEN + 8];
  int code = (int)st;
  if (rank == root) {
    memcpy(buf, &code, sizeof code);
    snprintf(buf + sizeof code, MS_MSG_LEN, "%s", msg[0] ? msg : ms_strerror(st));
  }
  MPI_Bcast(buf, (int)sizeof buf, MPI_CHAR, root, comm);
  memcpy(&code, buf, sizeof code);
  buf[sizeof buf - 1] = '\0';
  ms__fail(msg, (ms_status)code, "rank %d: %s", root, buf + sizeof code);
  return (ms_status)code;
}

/* mpi_internal.h; the stepper's creation starts with it too */
void *ms__mpi_handle(MPI_Comm comm, size_t bytes, ms_status *st, char *msg) {
  int inited = 0, finalized = 0;
  MPI_Initialized(&inited);
  MPI_Finalized(&finalized);
  *st = MS_OK;
  if (!inited || finalized) {
    *st = ms__fail(msg, MS_ERR_STATE, "MPI is not initialised (or already finalised)");
    return NULL;
  }
  if (comm == MPI_COMM_NULL) {
    *st = ms__fail(msg, MS_ERR_STATE, "comm is MPI_COMM_NULL");
    return NULL;
  }
  void *h = calloc(1, bytes);
  int ok = h != NULL, okall = 0;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, comm);
  if (!okall || !h) {
    free(h);
    *st = ms__fail(msg, MS_ERR_NOMEM, "out of memory on some rank");
    return NULL;
  }
  return h;
}

/* Rank 0's parameters against this rank's, field by field (a struct with
 * padding is not compared as bytes). */
static ms_status same_params(MPI_Comm comm, const ms_fluid_params *p, char *msg) {
  enum { NP = 14 };
  static const char *const name[NP] = {
      "viscosity", "backend", "level",   "stresslet_tol", "stresslet_iter_max",
      "dense_max", "box[0]",  "box[1]",  "box[2]",        "grid_tol",
      "grid[0]",   "grid[1]", "grid[2]", "support"};
  const double mine[NP] = {p->viscosity,
                           (double)p->backend,
                           (double)p->level,
                           p->stresslet_tol,
                           (double)p->stresslet_iter_max,
                           (double)p->dense_max,
                           p->box[0],
                           p->box[1],
                           p->box[2],
                           p->grid_tol,
                           (double)p->grid[0],
                           (double)p->grid[1],
                           (double)p->grid[2],
                           (double)p->support};
  double root[NP];
  memcpy(root, mine, sizeof root);
  MPI_Bcast(root, NP, MPI_DOUBLE, 0, comm);
  for (int k = 0; k < NP; k++)
    if (mine[k] != root[k])
      return ms__fail(msg, MS_ERR_INVALID, "fluid parameter %s = %.17g differs from rank 0's %.17g",
                      name[k], mine[k], root[k]);
  return MS_OK;
}

static ms_status check_local(const ms_fluid_params *p, size_t n_local, const double *radii,
                             ms_mpi_fluid **out, char *msg) {
  if (!out) return ms__fail(msg, MS_ERR_NULL, "out is NULL");
  if (!p) return ms__fail(msg, MS_ERR_NULL, "params are NULL");
  if (n_local > 0 && !radii) return ms__fail(msg, MS_ERR_NULL, "radii is NULL");
  ms_status st = ms_fluid_params_check(p, msg, MS_MSG_LEN);
  if (st != MS_OK) return st;
  if (p->backend != MS_FLUID_PERIODIC)
    return ms__fail(msg, MS_ERR_INVALID, "backend = %d: only MS_FLUID_PERIODIC is distributed",
                    (int)p->backend);
  if (p->level == MS_FCM_FULL)
    return ms__fail(msg, MS_ERR_INVALID,
                    "level MS_FCM_FULL (stresslets) is not distributed yet: use FORCES or TORQUES");
  for (size_t i = 0; i < n_local; i++) {
    if (!isfinite(radii[i])) return ms__fail(msg, MS_ERR_NONFINITE, "radius %zu is not finite", i);
    if (!(radii[i] > 0))
      return ms__fail(msg, MS_ERR_INVALID, "radius %zu = %g must be > 0", i, radii[i]);
  }
  if (n_local > (size_t)(INT_MAX / 11))
    return ms__fail(msg, MS_ERR_INVALID, "n_local = %zu exceeds %d", n_local, INT_MAX / 11);
  return MS_OK;
}

/* The whole scene's radii on every rank, in global order, for the grid rule
 * (freed by the caller). NULL when out of memory (agreed by the caller). */
static double *gather_radii(ms_mpi_fluid *f, const double *radii) {
  int *cnt = malloc(2 * (size_t)f->size * sizeof(int));
  double *all = calloc(f->n_total > 0 ? f->n_total : 1, sizeof(double));
  int ok = cnt && all;
  int okall = 0;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
  if (okall && cnt && all) { /* okall implies both: the analyzer cannot see through MPI */
    for (int r = 0; r < f->size; r++) {
      cnt[r] = (int)(f->firsts[r + 1] - f->firsts[r]);
      cnt[f->size + r] = (int)f->firsts[r];
    }
    MPI_Allgatherv(radii ? radii : all, (int)f->n_local, MPI_DOUBLE, all, cnt, cnt + f->size,
                   MPI_DOUBLE, f->comm);
  }
  free(cnt);
  if (!okall || !all) {
    free(all);
    return NULL;
  }
  return all;
}

/* The slabs of every rank, the owner of every plane, and the ghost planes
 * each rank receives: the halo planes after its slab (wrapping), fewer when
 * the grid has fewer planes than slab + halo; none for an empty slab. */
static void ghost_table(ms_mpi_fluid *f) {
  const int ng0 = f->g.ng[0];
  int mine[2] = {f->x0, f->nx}, *all = f->gs_cnt; /* scratch: 2 size ints */
  MPI_Allgather(mine, 2, MPI_INT, all, 2, MPI_INT, f->comm);
  for (int r = 0; r < f->size; r++) {
    f->slab_x0[r] = all[2 * r];
    f->slab_nx[r] = all[2 * r + 1];
    for (int x = f->slab_x0[r]; x < f->slab_x0[r] + f->slab_nx[r]; x++) f->owner[x] = r;
  }
  for (int r = 0; r < f->size; r++) f->gs_cnt[r] = f->gs_at[r] = f->gr_cnt[r] = f->gr_at[r] = 0;
  for (int r = 0; r < f->size; r++) {
    int nr = f->slab_nx[r], gh = nr == 0 ? 0 : f->halo < ng0 - nr ? f->halo : ng0 - nr;
    for (int t = 0; t < gh; t++) {
      int x = (f->slab_x0[r] + nr + t) % ng0, o = f->owner[x];
      if (o == f->rank) { /* rank r's ghost plane t is one of mine */
        if (f->gs_cnt[r]++ == 0) f->gs_at[r] = x - f->x0;
      }
      if (r == f->rank) { /* my ghost plane t comes from o */
        if (f->gr_cnt[o]++ == 0) f->gr_at[o] = nr + t;
      }
    }
  }
}

static ms_status create(MPI_Comm comm, const ms_fluid_params *p, size_t n_local,
                        const double *radii, ms_mpi_fluid **out, char *msg);

ms_status ms_mpi_fluid_create(MPI_Comm comm, const ms_fluid_params *p, size_t n_local,
                              const double *radii, ms_mpi_fluid **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = create(comm, p, n_local, radii, out, buf);
  ms__copy_msg(msg, msglen, st == MS_OK ? "" : buf[0] ? buf : ms_strerror(st));
  return st;
}

static ms_status create(MPI_Comm comm, const ms_fluid_params *p, size_t n_local,
                        const double *radii, ms_mpi_fluid **out, char *msg) {
  if (out) *out = NULL;
  ms_status st;
  ms_mpi_fluid *f = ms__mpi_handle(comm, sizeof *f, &st, msg);
  if (!f) return st;
  int ok, okall = 0;
  MPI_Comm_dup(comm, &f->comm);
  MPI_Comm_rank(f->comm, &f->rank);
  MPI_Comm_size(f->comm, &f->size);
  f->plane_t = MPI_DATATYPE_NULL;

  st = check_local(p, n_local, radii, out, msg);
  if ((st = ms__mpi_agree(f->comm, st, msg)) != MS_OK || !out || !p) goto fail;
  st = same_params(f->comm, p, msg);
  if ((st = ms__mpi_agree(f->comm, st, msg)) != MS_OK) goto fail;
  f->p = *p;
  f->n_local = n_local;

  /* the global order: rank 0's particles, then rank 1's, ... */
  unsigned long long nl = n_local, first = 0, total = 0;
  MPI_Exscan(&nl, &first, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, f->comm);
  MPI_Allreduce(&nl, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, f->comm);
  if (f->rank == 0) first = 0; /* MPI_Exscan leaves rank 0's undefined */
  f->first = (size_t)first;
  f->n_total = (size_t)total;
  if (total == 0 || total > (unsigned long long)(INT_MAX / 11)) {
    st = ms__fail(msg, MS_ERR_INVALID, "n = %llu particles in all must be in [1, %d]", total,
                  INT_MAX / 11);
    goto fail; /* the same on every rank */
  }
  const size_t sz = (size_t)f->size;
  /* per-rank tables first: the slab sizes are not known before the grid */
  f->firsts = malloc((sz + 1) * sizeof(size_t));
  unsigned long long *fl = malloc(sz * sizeof *fl);
  ok = f->firsts && fl;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
  if (!okall || !f->firsts || !fl) {
    free(fl);
    st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for the rank tables");
    goto fail;
  }
  MPI_Allgather(&first, 1, MPI_UNSIGNED_LONG_LONG, fl, 1, MPI_UNSIGNED_LONG_LONG, f->comm);
  for (size_t r = 0; r < sz; r++) f->firsts[r] = (size_t)fl[r];
  f->firsts[sz] = f->n_total;
  free(fl);

  /* the grid, as the serial solver chooses it for the whole scene */
  double *all = gather_radii(f, radii);
  if (!all) {
    st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for the scene's %zu radii", f->n_total);
    goto fail;
  }
  st = ms__spectral_choose(p, f->n_total, all, &f->g, msg);
  double amax = 0;
  for (size_t i = 0; i < f->n_total; i++)
    if (all[i] > amax) amax = all[i];
  f->a_block = all[0];
  free(all);
  if (st != MS_OK) goto fail; /* the same on every rank */
  for (int d = 0; d < 3; d++) f->p.grid[d] = f->g.ng[d];
  f->p.support = f->g.support;
  int P = (int)ceil(2 * f->g.hw * ms__sigma_delta(amax) / f->g.dx[0] - 1e-9);
  f->halo = (P < 2 ? 2 : P) - 1;

  fftw_mpi_init();
  const ptrdiff_t n0 = f->g.ng[0], n1 = f->g.ng[1], nzc = (ptrdiff_t)f->g.nzc;
  ptrdiff_t ln0, lx0, ln1, ly0;
  ptrdiff_t alloc = fftw_mpi_local_size_3d_transposed(n0, n1, nzc, f->comm, &ln0, &lx0, &ln1, &ly0);
  f->x0 = (int)lx0;
  f->nx = (int)ln0;
  f->y0 = (int)ly0;
  f->ny = (int)ln1;
  f->plane = (size_t)n1 * 2 * (size_t)nzc;
  int gh = f->nx == 0 ? 0 : f->halo < (int)n0 - f->nx ? f->halo : (int)n0 - f->nx;
  size_t need = (size_t)(f->nx + gh) * f->plane;
  if (need < 2 * (size_t)alloc) need = 2 * (size_t)alloc;
  f->md = (need + 7) / 8 * 8; /* components on equal alignment: one plan serves all three */
  const ms__wksp_item items[] = {
      MS__WK(f->slab_x0, sz),        MS__WK(f->slab_nx, sz),        MS__WK(f->owner, (size_t)n0),
      MS__WK(f->gs_cnt, 2 * sz),     MS__WK(f->gs_at, sz),          MS__WK(f->gr_cnt, sz),
      MS__WK(f->gr_at, sz),          MS__WK(f->radius, n_local),    MS__WK(f->kv[0], (size_t)n0),
      MS__WK(f->kv[1], (size_t)n1),  MS__WK(f->kv[2], (size_t)nzc), MS__WK(f->nyq[0], (size_t)n0),
      MS__WK(f->nyq[1], (size_t)n1), MS__WK(f->nyq[2], (size_t)nzc)};
  ok = ms__wksp_reserve(&f->wk, items, sizeof items / sizeof items[0]) == MS_OK &&
       ms__spreader_create_ex(n_local, radii ? radii : &f->a_block, &f->g, f->a_block, &f->own) ==
           MS_OK &&
       (f->field = fftw_malloc(3 * f->md * sizeof(double))) != NULL;
  st = ok ? MS_OK
          : ms__fail(msg, MS_ERR_NOMEM,
                     "out of memory for a slab of %d planes of the %d x %d x %d grid", f->nx + gh,
                     f->g.ng[0], f->g.ng[1], f->g.ng[2]);
  if ((st = ms__mpi_agree(f->comm, st, msg)) != MS_OK) goto fail;
  if (n_local > 0) memcpy(f->radius, radii, n_local * sizeof(double));
  ms__spectral_wavenumbers(&f->g, f->kv, f->nyq);
  ghost_table(f);
  MPI_Type_contiguous((int)f->plane, MPI_DOUBLE, &f->plane_t);
  MPI_Type_commit(&f->plane_t);

  /* planning is collective; FFTW_ESTIMATE as the serial default */
  fftw_complex *c = (fftw_complex *)f->field;
  f->fwd = fftw_mpi_plan_dft_r2c_3d(n0, n1, f->g.ng[2], f->field, c, f->comm,
                                    FFTW_ESTIMATE | FFTW_MPI_TRANSPOSED_OUT);
  f->inv = fftw_mpi_plan_dft_c2r_3d(n0, n1, f->g.ng[2], c, f->field, f->comm,
                                    FFTW_ESTIMATE | FFTW_MPI_TRANSPOSED_IN);
  st = f->fwd && f->inv
           ? MS_OK
           : ms__fail(msg, MS_ERR_NOMEM, "FFTW could not plan the %d x %d x %d transform",
                      f->g.ng[0], f->g.ng[1], f->g.ng[2]);
  if ((st = ms__mpi_agree(f->comm, st, msg)) != MS_OK) goto fail;
  memset(f->field, 0, 3 * f->md * sizeof(double)); /* pages touched at create */
  f->msg[0] = '\0';
  *out = f;
  return MS_OK;

fail:
  ms_mpi_fluid_destroy(f);
  return st;
}

void ms_mpi_fluid_destroy(ms_mpi_fluid *f) {
  if (!f) return;
  if (f->fwd) fftw_destroy_plan(f->fwd);
  if (f->inv) fftw_destroy_plan(f->inv);
  fftw_free(f->field);
  ms__spreader_destroy(f->own);
  free(f->firsts);
  ms__wksp_release(&f->wk);
  if (f->plane_t != MPI_DATATYPE_NULL) MPI_Type_free(&f->plane_t);
  if (f->comm != MPI_COMM_NULL) MPI_Comm_free(&f->comm);
  free(f);
}

size_t ms_mpi_fluid_n_local(const ms_mpi_fluid *f) {
  return f ? f->n_local : 0;
}

size_t ms_mpi_fluid_n_particles(const ms_mpi_fluid *f) {
  return f ? f->n_total : 0;
}

size_t ms_mpi_fluid_first(const ms_mpi_fluid *f) {
  return f ? f->first : 0;
}

ms_status ms_mpi_fluid_slab(const ms_mpi_fluid *f, int *x0, int *nx) {
  if (!f || !x0 || !nx) return MS_ERR_NULL;
  *x0 = f->x0;
  *nx = f->nx;
  return MS_OK;
}

ms_status ms_mpi_fluid_get_params(const ms_mpi_fluid *f, ms_fluid_params *out) {
  if (!f || !out) return MS_ERR_NULL;
  *out = f->p;
  return MS_OK;
}

const char *ms_mpi_fluid_last_error(const ms_mpi_fluid *f) {
  return f ? f->msg : "";
}

void ms__mpi_fluid_timings(const ms_mpi_fluid *f, double t[MS__MPI_PHASES]) {
  for (int k = 0; k < MS__MPI_PHASES; k++) t[k] = f ? f->t_phase[k] : 0;
}
