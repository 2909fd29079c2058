/* The distributed periodic solve (include/magswim/mpi_fluid.h, docs/mpi.md): the
 * serial pass of lib/fcm_spectral.c, spread (12), transform, Stokes, inverse,
 * integrate (17)-(18), cut along x.
 *
 * Why the bits equal the serial solve's: a grid point of the serial spread
 * receives the additions of the particles whose stencils touch it, in the
 * spreader's block order; each rank here spreads, onto its own planes only,
 * every particle that touches them, in global order, with the scene's block
 * size, so the same additions come in the same order. FFTW's MPI transforms
 * of a slab compute the same 1D transforms as the serial plan (checked by
 * the tests, not promised by FFTW). The Stokes multiply is the serial one
 * per mode (ms__stokes_mode). A particle is integrated whole by the rank
 * holding its stencil's first plane, with the velocity planes after its
 * slab copied from their owners, so its sums run as in the serial loop. */
#include "fcm_spectral.h"
#include "mpi_internal.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

/* a particle sent for spreading: global index, radius, position, force,
 * torque; a result sent back: global index, velocity, rotation rate */
enum { NIN = 11, NOUT = 7 };

/* Every buffer of one solve (they depend on the positions). */
typedef struct halo {
  int *scnt, *sdsp, *rcnt, *rdsp; /* spreading: records to and from each rank */
  int *bcnt, *bdsp, *qcnt, *qdsp; /* results: to and from each rank */
  int *mark, *to;                 /* size each: stencil_ranks' memory and output */
  double *sbuf, *rbuf;            /* NIN per record */
  double *rad, *pos, *frc, *trq;  /* the spread set, unpacked */
  double *irad, *ipos, *itrq;     /* the integrated set */
  size_t *igid;
  double *vi, *oi, *di; /* its velocities, rotations, D (9) */
  double *obuf, *qbuf;  /* NOUT per result */
  ms__spreader *spread, *interp;
  ms__wksp wk;
} halo;

static void halo_free(halo *h) {
  ms__spreader_destroy(h->spread);
  ms__spreader_destroy(h->interp);
  ms__wksp_release(&h->wk);
}

/* Prefix sums of counts into displacements; 0 when a total exceeds an int. */
static int displs(int size, const int *cnt, int *dsp, size_t *total) {
  size_t t = 0;
  for (int r = 0; r < size; r++) {
    if (t > (size_t)INT_MAX) return 0;
    dsp[r] = (int)t;
    t += (size_t)cnt[r];
  }
  *total = t;
  return t <= (size_t)INT_MAX;
}

/* The rank owning global particle g. */
static int owner_of(const ms_mpi_fluid *f, size_t g) {
  int lo = 0, hi = f->size - 1;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (f->firsts[mid] <= g)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

/* The ranks whose slabs particle i's x stencil (in spreader s) reaches,
 * each once, into out (size entries); returns their number. mark (size
 * ints) remembers the last particle seen per rank: i + 1. */
static int stencil_ranks(const ms_mpi_fluid *f, const ms__spreader *s, size_t i, int *mark,
                         int *out) {
  int first, np, m = 0;
  ms__spreader_xstencil(s, i, &first, &np);
  for (int k = 0; k < np; k++) {
    int r = f->owner[(first + k) % f->g.ng[0]];
    if (mark[r] == (int)i + 1) continue;
    mark[r] = (int)i + 1;
    out[m++] = r;
  }
  return m;
}

static ms_status check_inputs(const ms_mpi_fluid *f, const double *pos, const double *force,
                              const double *torque, const double *vel, const double *rot,
                              char *msg) {
  size_t n = f->n_local;
  if (n == 0) return MS_OK;
  if (!pos || !force || !vel || !rot)
    return ms__fail(msg, MS_ERR_NULL, "%s is NULL",
                    !pos     ? "pos"
                    : !force ? "force"
                    : !vel   ? "vel"
                             : "rot");
  const double *arr[3] = {pos, force, torque};
  static const char *const what[3] = {"position", "force", "torque"};
  for (int a = 0; a < 3; a++) {
    if (!arr[a]) continue;
    size_t k = ms__first_nonfinite(arr[a], 3 * n);
    if (k < 3 * n)
      return ms__fail(msg, MS_ERR_NONFINITE, "non-finite %s of particle %zu (global %zu)", what[a],
                      k / 3, f->first + k / 3);
  }
  return MS_OK;
}

/* Phase 1: who needs which particle. Sends the owned particles to the
 * ranks their stencils reach, unpacks the spread set, finds the particles
 * this rank integrates and where their results go, and reserves every
 * buffer. Returns MS_ERR_NOMEM (this rank) on failure. */
static ms_status route(ms_mpi_fluid *f, halo *h, const double *pos, const double *force,
                       const double *torque, MPI_Datatype rin, size_t *nr, size_t *ni) {
  const int size = f->size;
  const size_t n = f->n_local;
  int ok = 1;
  h->scnt = calloc(10 * (size_t)size, sizeof(int));
  if (!h->scnt) ok = 0;
  int okall = 0;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
  if (!okall || !h->scnt) { /* okall implies the local success: said for the analyzer */
    free(h->scnt);
    h->scnt = NULL;
    return MS_ERR_NOMEM;
  }
  h->sdsp = h->scnt + size;
  h->rcnt = h->sdsp + size;
  h->rdsp = h->rcnt + size;
  h->bcnt = h->rdsp + size;
  h->bdsp = h->bcnt + size;
  h->qcnt = h->bdsp + size;
  h->qdsp = h->qcnt + size;
  h->mark = h->qdsp + size;
  h->to = h->mark + size;

  if (n > 0) ms__spreader_points(f->own, pos);
  for (size_t i = 0; i < n; i++)
    for (int m = stencil_ranks(f, f->own, i, h->mark, h->to), k = 0; k < m; k++)
      h->scnt[h->to[k]]++;
  MPI_Alltoall(h->scnt, 1, MPI_INT, h->rcnt, 1, MPI_INT, f->comm);
  size_t ns = 0;
  ok = displs(size, h->scnt, h->sdsp, &ns) && displs(size, h->rcnt, h->rdsp, nr);
  const ms__wksp_item items[] = {
      MS__WK(h->sbuf, NIN * ns), MS__WK(h->rbuf, NIN * *nr),  MS__WK(h->rad, *nr),
      MS__WK(h->pos, 3 * *nr),   MS__WK(h->frc, 3 * *nr),     MS__WK(h->trq, 3 * *nr),
      MS__WK(h->irad, *nr),      MS__WK(h->ipos, 3 * *nr),    MS__WK(h->itrq, 3 * *nr),
      MS__WK(h->igid, *nr),      MS__WK(h->vi, 3 * *nr),      MS__WK(h->oi, 3 * *nr),
      MS__WK(h->di, 9 * *nr),    MS__WK(h->obuf, NOUT * *nr), MS__WK(h->qbuf, NOUT * n)};
  ok = ok && ms__wksp_reserve(&h->wk, items, sizeof items / sizeof items[0]) == MS_OK;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
  if (!okall || !ok || !h->sbuf || !h->rbuf) return MS_ERR_NOMEM; /* the last two: the analyzer */

  /* pack: each rank's records in global order */
  for (int r = 0; r < size; r++) h->mark[r] = 0;
  int *fill = h->bcnt; /* scratch until the results are counted */
  for (int r = 0; r < size; r++) fill[r] = h->sdsp[r];
  for (size_t i = 0; i < n; i++)
    for (int m = stencil_ranks(f, f->own, i, h->mark, h->to), k = 0; k < m; k++) {
      double *q = h->sbuf + NIN * (size_t)fill[h->to[k]]++;
      q[0] = (double)(f->first + i);
      q[1] = f->radius[i];
      for (int c = 0; c < 3; c++) {
        q[2 + c] = pos[3 * i + c];
        q[5 + c] = force[3 * i + c];
        q[8 + c] = torque ? torque[3 * i + c] : 0;
      }
    }
  MPI_Alltoallv(h->sbuf, h->scnt, h->sdsp, rin, h->rbuf, h->rcnt, h->rdsp, rin, f->comm);

  /* the spread set, in global order (sources in rank order, each in order) */
  for (size_t k = 0; k < *nr; k++) {
    const double *q = h->rbuf + NIN * k;
    h->rad[k] = q[1];
    for (int c = 0; c < 3; c++) {
      h->pos[3 * k + c] = q[2 + c];
      h->frc[3 * k + c] = q[5 + c];
      h->trq[3 * k + c] = q[8 + c];
    }
  }
  ok = ms__spreader_create_ex(*nr, *nr ? h->rad : &f->a_block, &f->g, f->a_block, &h->spread) ==
       MS_OK;
  if (ok) {
    ms__spreader_points(h->spread, h->pos);
    /* integrated here: the particles whose stencil starts in this slab */
    *ni = 0;
    for (int r = 0; r < size; r++) h->bcnt[r] = 0;
    for (size_t k = 0; k < *nr; k++) {
      int first, np;
      ms__spreader_xstencil(h->spread, k, &first, &np);
      if (f->owner[first] != f->rank) continue;
      size_t g = (size_t)h->rbuf[NIN * k];
      h->igid[*ni] = g;
      h->irad[*ni] = h->rad[k];
      memcpy(h->ipos + 3 * *ni, h->pos + 3 * k, 3 * sizeof(double));
      memcpy(h->itrq + 3 * *ni, h->trq + 3 * k, 3 * sizeof(double));
      h->bcnt[owner_of(f, g)]++;
      (*ni)++;
    }
    size_t nb = 0;
    displs(size, h->bcnt, h->bdsp, &nb); /* nb = *ni <= *nr: fits */
    ok = ms__spreader_create_ex(*ni, *ni ? h->irad : &f->a_block, &f->g, f->a_block, &h->interp) ==
         MS_OK;
    if (ok) ms__spreader_points(h->interp, h->ipos);
  }
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
  return okall && ok ? MS_OK : MS_ERR_NOMEM;
}

/* Forward transforms, the Stokes multiply on this rank's rows of the
 * transposed spectrum (y, then x, then z), inverse transforms. */
static void stokes(ms_mpi_fluid *f) {
  for (int c = 0; c < 3; c++) {
    double *g = f->field + (size_t)c * f->md;
    fftw_mpi_execute_dft_r2c(f->fwd, g, (fftw_complex *)g);
  }
  fftw_complex *c0 = (fftw_complex *)f->field, *c1 = c0 + f->md / 2, *c2 = c1 + f->md / 2;
  const double norm = ms__stokes_norm(&f->g, f->p.viscosity);
  const size_t nzc = f->g.nzc, n0 = (size_t)f->g.ng[0];
  for (int j = 0; j < f->ny; j++) {
    int y = f->y0 + j;
    double ky = f->kv[1][y];
    for (size_t i = 0; i < n0; i++) {
      double kx = f->kv[0][i];
      int zap = f->nyq[0][i] || f->nyq[1][y];
      size_t row = ((size_t)j * n0 + i) * nzc;
      for (size_t l = 0; l < nzc; l++) {
        size_t q = row + l;
        ms__stokes_mode(kx, ky, f->kv[2][l], norm, zap || f->nyq[2][l], c0[q], c1[q], c2[q]);
      }
    }
  }
  for (int c = 0; c < 3; c++) {
    double *g = f->field + (size_t)c * f->md;
    fftw_mpi_execute_dft_c2r(f->inv, (fftw_complex *)g, g);
  }
}

/* The velocity planes after this slab that its stencils read, from their
 * owners (neighbours only: point to point). */
static void ghosts(ms_mpi_fluid *f, MPI_Request *req) {
  int nq = 0;
  for (int c = 0; c < 3; c++) {
    double *g = f->field + (size_t)c * f->md;
    for (int r = 0; r < f->size; r++) {
      if (f->gr_cnt[r] > 0)
        MPI_Irecv(g + (size_t)f->gr_at[r] * f->plane, f->gr_cnt[r], f->plane_t, r, c, f->comm,
                  &req[nq++]);
      if (f->gs_cnt[r] > 0)
        MPI_Isend(g + (size_t)f->gs_at[r] * f->plane, f->gs_cnt[r], f->plane_t, r, c, f->comm,
                  &req[nq++]);
    }
  }
  MPI_Waitall(nq, req, MPI_STATUSES_IGNORE);
}

ms_status ms_mpi_fluid_solve(ms_mpi_fluid *f, const double *pos, const double *force,
                             const double *torque, double *vel, double *rot) {
  if (!f) return MS_ERR_NULL;
  char *msg = f->msg;
  msg[0] = '\0';
  ms_status st = check_inputs(f, pos, force, torque, vel, rot, msg);
  if ((st = ms__mpi_agree(f->comm, st, msg)) != MS_OK) return st;
  int mine = f->n_local > 0 && torque != NULL, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, f->comm);
  const size_t n = f->n_local;

  MPI_Datatype rin, rout;
  MPI_Type_contiguous(NIN, MPI_DOUBLE, &rin);
  MPI_Type_contiguous(NOUT, MPI_DOUBLE, &rout);
  MPI_Type_commit(&rin);
  MPI_Type_commit(&rout);
  halo h;
  memset(&h, 0, sizeof h);
  size_t nr = 0, ni = 0;
  MPI_Request *req = NULL;
  double *tp = f->t_phase, t0 = ms__clock(), t1;
  st = route(f, &h, pos, force, any ? torque : NULL, rin, &nr, &ni);
  if (st == MS_OK) {
    req = malloc(6 * (size_t)f->size * sizeof(MPI_Request)); /* a handle, maybe a pointer */
    int ok = req != NULL, okall = 0;
    MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, f->comm);
    st = okall && req ? MS_OK : MS_ERR_NOMEM;
  }
  if (st != MS_OK) {
    ms__fail(msg, st, "out of memory for the halo of a solve (some rank)");
    goto done;
  }

  t1 = ms__clock();
  tp[MS__MPI_ROUTE] += t1 - t0;
  if (f->nx > 0)
    ms__spreader_spread_planes(h.spread, h.frc, any && f->p.level == MS_FCM_TORQUES ? h.trq : NULL,
                               NULL, f->field, f->md, f->x0, f->nx);
  t0 = ms__clock();
  tp[MS__MPI_SPREAD] += t0 - t1;
  stokes(f);
  t1 = ms__clock();
  tp[MS__MPI_FFT] += t1 - t0;
  ghosts(f, req);
  t0 = ms__clock();
  tp[MS__MPI_GHOST] += t0 - t1;
  ms__spreader_interp_planes(h.interp, f->field, f->md, f->x0, h.vi, h.di);
  for (size_t k = 0; k < ni; k++) {
    ms__spread_rotation(h.di + 9 * k, h.oi + 3 * k);
    if (any && f->p.level == MS_FCM_FORCES)
      ms__self_rotlet(f->p.viscosity, h.irad[k], h.itrq + 3 * k, h.oi + 3 * k);
  }
  t1 = ms__clock();
  tp[MS__MPI_INTERP] += t1 - t0;

  /* the results to their owners */
  int *fill = h.scnt; /* the spreading counts are spent */
  for (int r = 0; r < f->size; r++) fill[r] = h.bdsp[r];
  for (size_t k = 0; k < ni; k++) {
    double *q = h.obuf + NOUT * (size_t)fill[owner_of(f, h.igid[k])]++;
    q[0] = (double)h.igid[k];
    memcpy(q + 1, h.vi + 3 * k, 3 * sizeof(double));
    memcpy(q + 4, h.oi + 3 * k, 3 * sizeof(double));
  }
  MPI_Alltoall(h.bcnt, 1, MPI_INT, h.qcnt, 1, MPI_INT, f->comm);
  size_t nq = 0;
  displs(f->size, h.qcnt, h.qdsp, &nq); /* every owned particle once: nq = n */
  MPI_Alltoallv(h.obuf, h.bcnt, h.bdsp, rout, h.qbuf, h.qcnt, h.qdsp, rout, f->comm);
  st = nq == n ? MS_OK : ms__fail(msg, MS_ERR_STATE, "%zu results for %zu particles", nq, n);
  for (size_t k = 0; k < nq && st == MS_OK; k++) {
    const double *q = h.qbuf + NOUT * k;
    if (!ms__all_finite(q + 1, 6))
      st = ms__fail(msg, MS_ERR_NONFINITE, "non-finite result for particle %zu (inputs too large?)",
                    (size_t)q[0] - f->first);
  }
  tp[MS__MPI_RETURN] += ms__clock() - t1;
  if ((st = ms__mpi_agree(f->comm, st, msg)) == MS_OK)
    for (size_t k = 0; k < nq; k++) {
      const double *q = h.qbuf + NOUT * k;
      size_t i = (size_t)q[0] - f->first;
      memcpy(vel + 3 * i, q + 1, 3 * sizeof(double));
      memcpy(rot + 3 * i, q + 4, 3 * sizeof(double));
    }

done:
  free(req);
  free(h.scnt);
  halo_free(&h);
  MPI_Type_free(&rin);
  MPI_Type_free(&rout);
  return st;
}
