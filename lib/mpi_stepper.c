/* The clustered stepper on a communicator (include/magswim/mpi_stepper.h,
 * docs/mpi.md#the-stepper). Every rank holds the serial clustered path of
 * the whole scene and advances a contiguous range of its clusters
 * (ms__swarm_distribute); the path's share hook, called after the
 * clusters' advance and after their evaluation, agrees the ranks' statuses
 * and copies the other ranks' clusters' positions (into the swimmers) and
 * samples (into the scene arrays), so every rank's far fields and error
 * control see the serial path's inputs. Values are copied, never summed:
 * the results do not depend on the number of ranks. */
#include "mpi_internal.h"
#include "stepper_internal.h"
#include "swarm.h"
#include "swimmer_internal.h"

#include <magswim/mpi_stepper.h>

#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { NSAMPLE = 14 }; /* doubles a particle's sample carries: force, torque, moment, s5 */

struct ms_mpi_stepper {
  MPI_Comm comm; /* the caller's, duplicated */
  int rank, size;
  ms_stepper *s; /* the whole scene's clustered path */
  ms__swarm *w;
  ms_swimmer **sw; /* borrowed */
  size_t nswim, np, ncl;
  size_t c0, c1;              /* this rank's clusters */
  size_t *sorder;             /* nswim: the swimmers in cluster order */
  size_t *cs_first;           /* ncl + 1: each cluster's first in sorder */
  size_t *porder;             /* np: the particles in cluster order */
  size_t *cp_first;           /* ncl + 1: each cluster's first in porder */
  size_t *sfirst;             /* nswim + 1: each swimmer's first particle */
  size_t *rank_c0;            /* size + 1: each rank's first cluster */
  int *cnt, *dsp;             /* size each: the exchange's counts in doubles */
  double *sbuf, *rbuf;        /* NSAMPLE per particle: this rank's, the scene's */
  double share_s, bytes_sent; /* ms__mpi_stepper_get_stats */
  uint64_t shares;
  char msg[MS_MSG_LEN];
};

/* Counts and displacements of the exchange, k doubles per particle (the
 * ranks' particles are contiguous in cluster order). */
static void counts(ms_mpi_stepper *m, int k) {
  for (int r = 0; r < m->size; r++) {
    size_t a = m->cp_first[m->rank_c0[r]], b = m->cp_first[m->rank_c0[r + 1]];
    m->cnt[r] = (int)((size_t)k * (b - a));
    m->dsp[r] = (int)((size_t)k * a);
  }
}

/* The other ranks' clusters' positions into their swimmers. */
static void share_positions(ms_mpi_stepper *m) {
  double *q = m->sbuf;
  for (size_t j = m->cs_first[m->c0]; j < m->cs_first[m->c1]; j++) {
    const ms_swimmer *s = m->sw[m->sorder[j]];
    memcpy(q, s->pos, 3 * s->np * sizeof(double));
    q += 3 * s->np;
  }
  counts(m, 3);
  MPI_Allgatherv(m->sbuf, m->cnt[m->rank], MPI_DOUBLE, m->rbuf, m->cnt, m->dsp, MPI_DOUBLE,
                 m->comm);
  for (size_t c = 0; c < m->ncl; c++) {
    if (c >= m->c0 && c < m->c1) continue;
    q = m->rbuf + 3 * m->cp_first[c];
    for (size_t j = m->cs_first[c]; j < m->cs_first[c + 1]; j++) {
      ms_swimmer *s = m->sw[m->sorder[j]];
      memcpy(s->pos, q, 3 * s->np * sizeof(double));
      q += 3 * s->np;
    }
  }
}

/* The other ranks' clusters' samples into the scene arrays. */
static void share_samples(ms_mpi_stepper *m, double *const a[4]) {
  static const int width[4] = {3, 3, 3, 5};
  double *q = m->sbuf;
  for (size_t k = m->cp_first[m->c0]; k < m->cp_first[m->c1]; k++)
    for (int v = 0; v < 4; v++) {
      memcpy(q, a[v] + (size_t)width[v] * m->porder[k], (size_t)width[v] * sizeof(double));
      q += width[v];
    }
  counts(m, NSAMPLE);
  MPI_Allgatherv(m->sbuf, m->cnt[m->rank], MPI_DOUBLE, m->rbuf, m->cnt, m->dsp, MPI_DOUBLE,
                 m->comm);
  for (size_t c = 0; c < m->ncl; c++) {
    if (c >= m->c0 && c < m->c1) continue;
    for (size_t k = m->cp_first[c]; k < m->cp_first[c + 1]; k++) {
      q = m->rbuf + NSAMPLE * k;
      for (int v = 0; v < 4; v++) {
        memcpy(a[v] + (size_t)width[v] * m->porder[k], q, (size_t)width[v] * sizeof(double));
        q += width[v];
      }
    }
  }
}

/* The path's hook (ms__swarm_share_fn). */
static ms_status share(void *ctx, ms_status st, char *msg, double *const sample[4]) {
  ms_mpi_stepper *m = ctx;
  const double c0 = ms__clock();
  st = ms__mpi_agree(m->comm, st, msg);
  if (st == MS_OK) {
    if (sample)
      share_samples(m, sample);
    else
      share_positions(m);
    m->bytes_sent += (double)m->cnt[m->rank] * sizeof(double);
  }
  m->shares++;
  m->share_s += ms__clock() - c0;
  return st;
}

/* 64-bit FNV-1a of n bytes. */
static unsigned long long hash_bytes(const unsigned char *b, size_t n) {
  unsigned long long h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ULL;
  return h;
}

/* Rank 0's doubles against this rank's, one by one, as bits: the index of
 * the first that differs, n if none. */
static size_t first_differing(MPI_Comm comm, const double *mine, double *root, size_t n) {
  memcpy(root, mine, n * sizeof(double));
  for (size_t at = 0; at < n; at += 1u << 26) {
    size_t k = n - at < (1u << 26) ? n - at : (1u << 26);
    MPI_Bcast(root + at, (int)k, MPI_DOUBLE, 0, comm);
  }
  for (size_t i = 0; i < n; i++) {
    uint64_t a, b; /* the bits: -0 differs from 0, a NaN equals itself */
    memcpy(&a, mine + i, sizeof a);
    memcpy(&b, root + i, sizeof b);
    if (a != b) return i;
  }
  return n;
}

static ms_status check_local(const ms_stepper_params *p, ms_swimmer *const *swimmers, size_t nswim,
                             const ms_field *field, const ms_fluid *fluid, ms_mpi_stepper **out,
                             char *msg) {
  if (!out) return ms__fail(msg, MS_ERR_NULL, "out is NULL");
  if (!p) return ms__fail(msg, MS_ERR_NULL, "stepper params are NULL");
  if (!swimmers) return ms__fail(msg, MS_ERR_NULL, "swimmers is NULL");
  if (!field) return ms__fail(msg, MS_ERR_NULL, "field is NULL");
  if (!fluid) return ms__fail(msg, MS_ERR_NULL, "fluid is NULL");
  if (nswim < 2)
    return ms__fail(msg, MS_ERR_INVALID, "nswim = %zu: the clustered path needs two swimmers",
                    nswim);
  for (size_t s = 0; s < nswim; s++)
    if (!swimmers[s]) return ms__fail(msg, MS_ERR_NULL, "swimmer %zu is NULL", s);
  return MS_OK;
}

/* The scene and parameters against rank 0's: the counts, then every
 * position and parameter bit for bit. */
static ms_status same_scene(ms_mpi_stepper *m, const ms_stepper_params *p, const ms_path_params *pp,
                            char *msg) {
  enum { NPAR = 16 };
  static const char *const name[NPAR] = {
      "nswim",        "particles",       "method",        "dt",
      "t0",           "length_tol",      "penalty_scale", "magnetic_cross_coupling",
      "newton_tol",   "newton_max_iter", "tol",           "coupling_interval",
      "coupling_tol", "extrapolation",   "order",         "theta"};
  const double mine[NPAR] = {(double)m->nswim,
                             (double)m->np,
                             (double)p->method,
                             p->dt,
                             p->t0,
                             p->length_tol,
                             p->penalty_scale,
                             (double)p->magnetic_cross_coupling,
                             p->newton_tol,
                             (double)p->newton_max_iter,
                             p->tol,
                             pp->coupling_interval,
                             pp->coupling_tol,
                             (double)pp->extrapolation,
                             (double)pp->order,
                             pp->theta};
  double root[NPAR];
  size_t k = first_differing(m->comm, mine, root, NPAR);
  if (k < NPAR)
    return ms__fail(msg, MS_ERR_INVALID, "%s = %.17g differs from rank 0's %.17g", name[k], mine[k],
                    root[k]);
  const double reach[2] = {pp->cluster_reach, pp->memory_limit};
  double rreach[2];
  if ((k = first_differing(m->comm, reach, rreach, 2)) < 2)
    return ms__fail(msg, MS_ERR_INVALID, "%s = %.17g differs from rank 0's %.17g",
                    k == 0 ? "cluster_reach" : "memory_limit", reach[k], rreach[k]);
  if (!m->sw || !m->sfirst) /* agreed allocated: said for the analyzer */
    return ms__fail(msg, MS_ERR_STATE, "no swimmer tables");
  double *pos = malloc(6 * m->np * sizeof(double));
  int ok = pos != NULL, okall = 0;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, m->comm);
  if (!okall || !pos) {
    free(pos);
    return ms__fail(msg, MS_ERR_NOMEM, "out of memory for the scene's positions");
  }
  for (size_t s = 0; s < m->nswim; s++)
    memcpy(pos + 3 * m->sfirst[s], m->sw[s]->pos, 3 * m->sw[s]->np * sizeof(double));
  k = first_differing(m->comm, pos, pos + 3 * m->np, 3 * m->np);
  ms_status st = MS_OK;
  if (k < 3 * m->np) {
    size_t i = k / 3, s = 0;
    while (m->sfirst[s + 1] <= i) s++;
    st = ms__fail(msg, MS_ERR_INVALID,
                  "swimmer %zu, particle %zu: position %.17g differs from rank 0's %.17g", s,
                  i - m->sfirst[s], pos[k], pos[3 * m->np + k]);
  }
  free(pos);
  return st;
}

/* The rest of the scene (swimmers' parameters, field, fluid) through the
 * serial state's bytes, hashed: rank 0's hash against this rank's. */
static ms_status same_state(ms_mpi_stepper *m, char *msg) {
  size_t len = ms_stepper_state_size(m->s);
  unsigned char *b = malloc(len);
  int ok = b != NULL, okall = 0;
  MPI_Allreduce(&ok, &okall, 1, MPI_INT, MPI_MIN, m->comm);
  if (!okall || !b) {
    free(b);
    return ms__fail(msg, MS_ERR_NOMEM, "out of memory for the scene's state");
  }
  ms_stepper_save(m->s, b, len);
  unsigned long long h[2] = {hash_bytes(b, len), (unsigned long long)len}, r[2] = {h[0], h[1]};
  free(b);
  MPI_Bcast(r, 2, MPI_UNSIGNED_LONG_LONG, 0, m->comm);
  if (r[0] != h[0] || r[1] != h[1])
    return ms__fail(msg, MS_ERR_INVALID,
                    "the scene (swimmers' parameters, field or fluid) differs from rank 0's");
  return MS_OK;
}

/* Clusters from c on, as many as fit under cap particles and leave at
 * least `keep` for the ranks after: one rank's range, the index after it. */
static size_t fill(const size_t *cp_first, size_t ncl, size_t c, size_t cap, size_t keep) {
  const size_t start = cp_first[c];
  while (c < ncl && cp_first[c + 1] - start <= cap && ncl - c > keep) c++;
  return c;
}

/* The ranks' clusters: contiguous ranges in the clusters' order, the
 * largest range's particle count as small as it can be (the least cap
 * under which the ranks, filled in turn, take every cluster: a bisection
 * on the count), and every rank a cluster while there are enough. */
static ms_status partition(ms_mpi_stepper *m, char *msg) {
  const int *label = ms__swarm_labels(m->w);
  const size_t ncl = m->ncl, sz = (size_t)m->size;
  m->sorder = malloc(m->nswim * sizeof(size_t));
  m->cs_first = calloc(ncl + 1, sizeof(size_t));
  m->porder = malloc(m->np * sizeof(size_t));
  m->cp_first = calloc(ncl + 1, sizeof(size_t));
  m->rank_c0 = calloc(sz + 1, sizeof(size_t));
  m->cnt = malloc(2 * sz * sizeof(int));
  m->sbuf = malloc(NSAMPLE * m->np * sizeof(double));
  m->rbuf = malloc(NSAMPLE * m->np * sizeof(double));
  if (!m->sorder || !m->cs_first || !m->porder || !m->cp_first || !m->rank_c0 || !m->cnt ||
      !m->sbuf || !m->rbuf)
    return ms__fail(msg, MS_ERR_NOMEM, "out of memory for the scene's tables");
  m->dsp = m->cnt + sz;
  /* the swimmers and particles in cluster order (a counting sort by label:
   * within a cluster, the scene's order) */
  for (size_t s = 0; s < m->nswim; s++) {
    m->cs_first[label[s] + 1]++;
    m->cp_first[label[s] + 1] += m->sfirst[s + 1] - m->sfirst[s];
  }
  for (size_t c = 0; c < ncl; c++) {
    m->cs_first[c + 1] += m->cs_first[c];
    m->cp_first[c + 1] += m->cp_first[c];
  }
  size_t *sfill = malloc(2 * (ncl + 1) * sizeof(size_t));
  if (!sfill) return ms__fail(msg, MS_ERR_NOMEM, "out of memory for the scene's tables");
  size_t *pfill = sfill + ncl + 1;
  memcpy(sfill, m->cs_first, (ncl + 1) * sizeof(size_t));
  memcpy(pfill, m->cp_first, (ncl + 1) * sizeof(size_t));
  for (size_t s = 0; s < m->nswim; s++) {
    const size_t c = (size_t)label[s];
    m->sorder[sfill[c]++] = s;
    for (size_t i = m->sfirst[s]; i < m->sfirst[s + 1]; i++) m->porder[pfill[c]++] = i;
  }
  free(sfill);
  size_t lo = 0, hi = m->np;
  for (size_t c = 0; c < ncl; c++)
    if (m->cp_first[c + 1] - m->cp_first[c] > lo) lo = m->cp_first[c + 1] - m->cp_first[c];
  while (lo < hi) { /* the least cap with which sz ranks take every cluster */
    const size_t cap = lo + (hi - lo) / 2;
    size_t c = 0, r = 0;
    while (c < ncl && r < sz) c = fill(m->cp_first, ncl, c, cap, 0), r++;
    if (c == ncl)
      hi = cap;
    else
      lo = cap + 1;
  }
  size_t c = 0;
  for (size_t r = 0; r < sz; r++) {
    m->rank_c0[r] = c;
    /* every rank a cluster while there are enough: the same largest range */
    if (c < ncl) c = fill(m->cp_first, ncl, c, lo, sz - r - 1);
  }
  m->rank_c0[sz] = ncl;
  m->c0 = m->rank_c0[m->rank];
  m->c1 = m->rank_c0[m->rank + 1];
  return MS_OK;
}

static ms_status create(MPI_Comm comm, const ms_stepper_params *p, const ms_path_params *pp,
                        ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                        ms_fluid *fluid, ms_mpi_stepper **out, char *msg);

ms_status ms_mpi_stepper_create(MPI_Comm comm, const ms_stepper_params *p, const ms_path_params *pp,
                                ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                                ms_fluid *fluid, ms_mpi_stepper **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = create(comm, p, pp, swimmers, nswim, field, fluid, out, buf);
  ms__copy_msg(msg, msglen, st == MS_OK ? "" : buf[0] ? buf : ms_strerror(st));
  return st;
}

static ms_status create(MPI_Comm comm, const ms_stepper_params *p, const ms_path_params *pp,
                        ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                        ms_fluid *fluid, ms_mpi_stepper **out, char *msg) {
  if (out) *out = NULL;
  ms_status st;
  ms_mpi_stepper *m = ms__mpi_handle(comm, sizeof *m, &st, msg);
  if (!m) return st;
  MPI_Comm_dup(comm, &m->comm);
  MPI_Comm_rank(m->comm, &m->rank);
  MPI_Comm_size(m->comm, &m->size);
  ms_path_params path;
  ms_path_params_default(&path);
  if (pp) path = *pp;
  path.path = MS_PATH_CLUSTERS;

  st = check_local(p, swimmers, nswim, field, fluid, out, msg);
  if (st == MS_OK) {
    m->nswim = nswim;
    m->sw = malloc(nswim * sizeof(ms_swimmer *));
    m->sfirst = malloc((nswim + 1) * sizeof(size_t));
    if (!m->sw || !m->sfirst) {
      st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for %zu swimmers", nswim);
    } else {
      memcpy(m->sw, swimmers, nswim * sizeof(ms_swimmer *));
      m->sfirst[0] = 0;
      for (size_t s = 0; s < nswim; s++) m->sfirst[s + 1] = m->sfirst[s] + swimmers[s]->np;
      m->np = m->sfirst[nswim];
      if (m->np > (size_t)INT_MAX / NSAMPLE)
        st = ms__fail(msg, MS_ERR_INVALID, "%zu particles: at most %d", m->np, INT_MAX / NSAMPLE);
    }
  }
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto fail;
  st = same_scene(m, p, &path, msg);
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto fail;
  char m2[MS_MSG_LEN] = "";
  st = ms_stepper_create_path(p, &path, swimmers, nswim, field, fluid, &m->s, m2, sizeof m2);
  if (st != MS_OK) ms__fail(msg, st, "%s", m2);
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto fail;
  st = same_state(m, msg);
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto fail;
  m->w = m->s->swarm;
  m->ncl = ms__swarm_n_clusters(m->w);
  st = partition(m, msg);
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto fail;
  if (!out) goto fail; /* refused above, on every rank: said for the analyzer */
  ms__swarm_distribute(m->w, m->c0, m->c1, share, m);
  *out = m;
  return MS_OK;
fail:
  ms_mpi_stepper_destroy(m);
  return st;
}

void ms_mpi_stepper_destroy(ms_mpi_stepper *m) {
  if (!m) return;
  ms_stepper_destroy(m->s);
  free(m->sw);
  free(m->sfirst);
  free(m->sorder);
  free(m->cs_first);
  free(m->porder);
  free(m->cp_first);
  free(m->rank_c0);
  free(m->cnt);
  free(m->sbuf);
  free(m->rbuf);
  if (m->comm != MPI_COMM_NULL) MPI_Comm_free(&m->comm);
  free(m);
}

ms_status ms_mpi_stepper_advance(ms_mpi_stepper *m, double t_end) {
  if (!m) return MS_ERR_NULL;
  m->msg[0] = '\0';
  double root;
  ms_status st = MS_OK;
  if (first_differing(m->comm, &t_end, &root, 1) == 0)
    st = ms__fail(m->msg, MS_ERR_INVALID, "t_end = %.17g differs from rank 0's %.17g", t_end, root);
  if ((st = ms__mpi_agree(m->comm, st, m->msg)) != MS_OK) return st;
  st = ms_stepper_advance(m->s, t_end);
  if (st != MS_OK) ms__copy_msg(m->msg, MS_MSG_LEN, ms_stepper_last_error(m->s));
  /* the path agreed every failure of a rank's clusters; the rest (the
   * contacts, the far fields) the ranks computed alike: checked */
  int code[2] = {(int)st, -(int)st}, all[2];
  MPI_Allreduce(code, all, 2, MPI_INT, MPI_MIN, m->comm);
  if (all[0] != -all[1]) st = ms__mpi_agree(m->comm, st, m->msg);
  if (st != MS_OK) {
    /* the failed interval put this rank's clusters back: the others' too */
    share_positions(m);
    ms__swarm_sync(m->w, m->s);
  }
  return st;
}

double ms_mpi_stepper_time(const ms_mpi_stepper *m) {
  return m ? ms_stepper_time(m->s) : NAN;
}

ms_status ms_mpi_stepper_get_positions(const ms_mpi_stepper *m, double *pos, size_t len) {
  if (!m || !pos) return MS_ERR_NULL;
  if (len < 3 * m->np) return MS_ERR_SIZE;
  for (size_t s = 0; s < m->nswim; s++)
    memcpy(pos + 3 * m->sfirst[s], m->sw[s]->pos, 3 * m->sw[s]->np * sizeof(double));
  return MS_OK;
}

size_t ms_mpi_stepper_n_particles(const ms_mpi_stepper *m) {
  return m ? m->np : 0;
}

size_t ms_mpi_stepper_n_clusters(const ms_mpi_stepper *m) {
  return m ? m->ncl : 0;
}

ms_status ms_mpi_stepper_clusters(const ms_mpi_stepper *m, size_t *first, size_t *count,
                                  size_t *particles) {
  if (!m || !first || !count || !particles) return MS_ERR_NULL;
  *first = m->c0;
  *count = m->c1 - m->c0;
  *particles = m->cp_first[m->c1] - m->cp_first[m->c0];
  return MS_OK;
}

const char *ms_mpi_stepper_last_error(const ms_mpi_stepper *m) {
  return m ? m->msg : "";
}

/* ---- Checkpoints: the serial format, written and read by rank 0. */

ms_status ms_mpi_stepper_checkpoint_write(ms_mpi_stepper *m, const char *path) {
  if (!m) return MS_ERR_NULL;
  char *msg = m->msg;
  msg[0] = '\0';
  /* this rank's clusters' states, one after the other */
  size_t mine = 0;
  for (size_t c = m->c0; c < m->c1; c++) mine += ms_stepper_state_size(ms__swarm_cluster(m->w, c));
  unsigned char *b = malloc(mine ? mine : 1), *all = NULL;
  int *cnt = m->rank == 0 ? malloc(2 * (size_t)m->size * sizeof(int)) : NULL;
  ms_status st = MS_OK;
  if (!b || (m->rank == 0 && !cnt))
    st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for a checkpoint of %zu bytes", mine);
  else if (mine > (size_t)INT_MAX)
    st = ms__fail(msg, MS_ERR_NOMEM, "the clusters' states of %zu bytes exceed 2 GB", mine);
  else if (m->rank == 0 && !path)
    st = ms__fail(msg, MS_ERR_NULL, "path is NULL");
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto done;
  unsigned char *q = b;
  for (size_t c = m->c0; c < m->c1; c++) {
    const ms_stepper *cs = ms__swarm_cluster(m->w, c);
    size_t len = ms_stepper_state_size(cs);
    ms_stepper_save(cs, q, len);
    q += len;
  }
  int n = (int)mine;
  MPI_Gather(&n, 1, MPI_INT, cnt, 1, MPI_INT, 0, m->comm);
  if (m->rank == 0 && cnt) {
    size_t total = 0;
    for (int r = 0; r < m->size; r++) {
      cnt[m->size + r] = (int)total;
      total += (size_t)cnt[r];
    }
    all = total <= (size_t)INT_MAX ? malloc(total ? total : 1) : NULL;
    if (!all) st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for %zu bytes of clusters", total);
  }
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto done;
  MPI_Gatherv(b, n, MPI_BYTE, all, cnt, cnt ? cnt + m->size : NULL, MPI_BYTE, 0, m->comm);
  if (m->rank == 0 && all) {
    /* rank 0's copies of the others' clusters brought up to date */
    q = all;
    for (size_t c = 0; c < m->ncl && st == MS_OK; c++) {
      ms_stepper *cs = ms__swarm_cluster(m->w, c);
      size_t len = ms_stepper_state_size(cs);
      if (c < m->c0 || c >= m->c1) {
        st = ms_stepper_restore(cs, q, len);
        if (st != MS_OK)
          ms__fail(msg, st, "cluster %zu from its rank: %s", c, ms_stepper_last_error(cs));
      }
      q += len;
    }
    ms__swarm_sync(m->w, m->s);
    if (st == MS_OK) {
      st = ms_stepper_checkpoint_write(m->s, path);
      if (st != MS_OK) ms__copy_msg(msg, MS_MSG_LEN, ms_stepper_last_error(m->s));
    }
  }
  st = ms__mpi_agree(m->comm, st, msg);
done:
  free(all);
  free(b);
  free(cnt);
  return st;
}

/* Rank 0's part of a read: the file's bytes, at most need + 1 (a longer
 * file is then refused by the restore). */
static ms_status read_file(const char *path, size_t need, unsigned char **out, size_t *got,
                           char *msg) {
  *out = NULL;
  if (!path) return ms__fail(msg, MS_ERR_NULL, "path is NULL");
  FILE *f = fopen(path, "rb");
  if (!f) return ms__fail(msg, MS_ERR_IO, "cannot open %s: %s", path, strerror(errno));
  unsigned char *b = malloc(need + 1);
  if (!b) {
    fclose(f);
    return ms__fail(msg, MS_ERR_NOMEM, "out of memory for a checkpoint of %zu bytes", need);
  }
  *got = fread(b, 1, need + 1, f);
  int err = ferror(f);
  fclose(f);
  if (err) {
    free(b);
    return ms__fail(msg, MS_ERR_IO, "cannot read %s", path);
  }
  *out = b;
  return MS_OK;
}

ms_status ms_mpi_stepper_checkpoint_read(ms_mpi_stepper *m, const char *path) {
  if (!m) return MS_ERR_NULL;
  char *msg = m->msg;
  msg[0] = '\0';
  size_t need = ms_stepper_state_size(m->s), got = 0;
  unsigned char *b = NULL;
  ms_status st = m->rank == 0 ? read_file(path, need, &b, &got, msg) : MS_OK;
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK) goto done;
  unsigned long long g = got;
  MPI_Bcast(&g, 1, MPI_UNSIGNED_LONG_LONG, 0, m->comm);
  got = (size_t)g;
  if (m->rank != 0 && !(b = malloc(got ? got : 1)))
    st = ms__fail(msg, MS_ERR_NOMEM, "out of memory for a checkpoint of %zu bytes", got);
  if ((st = ms__mpi_agree(m->comm, st, msg)) != MS_OK || !b) goto done;
  for (size_t at = 0; at < got; at += 1u << 30) {
    size_t k = got - at < (1u << 30) ? got - at : (1u << 30);
    MPI_Bcast(b + at, (int)k, MPI_BYTE, 0, m->comm);
  }
  /* every rank restores the whole scene, so any rank may own any cluster */
  st = ms_stepper_restore(m->s, b, got);
  if (st != MS_OK) ms__copy_msg(msg, MS_MSG_LEN, ms_stepper_last_error(m->s));
  st = ms__mpi_agree(m->comm, st, msg);
done:
  free(b);
  return st;
}

void ms__mpi_stepper_get_stats(const ms_mpi_stepper *m, ms__mpi_stepper_stats *out) {
  memset(out, 0, sizeof *out);
  ms_path_profile pr;
  if (!m || ms_stepper_get_path_profile(m->s, &pr) != MS_OK) return;
  out->clusters_s = pr.clusters;
  out->sample_s = pr.sample;
  out->far_s = pr.far;
  out->share_s = m->share_s;
  out->bytes_sent = m->bytes_sent;
  out->shares = m->shares;
}
