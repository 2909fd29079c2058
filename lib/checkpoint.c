/* Saving and restoring the integrator state, in memory and in files.
 *
 * Layout (native byte order; the header records it so a file from a machine
 * of the other order is refused, not misread):
 *   8  magic "MSWIMCK1"
 *   4  format version (2)       4  byte-order mark 0x01020304
 *   8  total size in bytes      8  scene fingerprint (FNV-1a of the scene
 *                                  and of the parameters that shape the state)
 *   ... the state, doubles and counters, in the order of visit_state()
 *   8  FNV-1a checksum of every byte before it
 * Everything that influences later steps is saved, including the cached
 * magnetic Jacobian and its age and the warm starts of the iterative dipole
 * solves, so a restored run continues bit-for-bit. (Version 1 had no warm
 * starts.) */
#include "stepper_internal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char magic[8] = {'M', 'S', 'W', 'I', 'M', 'C', 'K', '1'};
#define CK_VERSION 2u
#define CK_BOM 0x01020304u
#define CK_HEADER 32u

static uint64_t fnv1a(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}
#define FNV_SEED 14695981039346656037ULL

/* Identifies the scene: particle count, radii, susceptibilities, links and
 * the parameters that change what the state means. */
static uint64_t fingerprint(const ms_stepper *s) {
  uint64_t h = FNV_SEED;
  uint64_t np = s->np, nl = s->scene.nlinks, ns = s->nswim;
  uint32_t method = (uint32_t)s->p.method;
  h = fnv1a(h, &np, sizeof np);
  h = fnv1a(h, &nl, sizeof nl);
  h = fnv1a(h, &ns, sizeof ns);
  h = fnv1a(h, &method, sizeof method);
  h = fnv1a(h, s->scene.radius, np * sizeof(double));
  h = fnv1a(h, s->scene.chi, np * sizeof(double));
  h = fnv1a(h, s->penalty, nl * sizeof(double));
  for (size_t l = 0; l < nl; l++) {
    const ms__link *L = &s->scene.links[l];
    double v[3] = {L->length, L->kappa, L->twist};
    uint64_t ij[2] = {L->i, L->j};
    h = fnv1a(h, v, sizeof v);
    h = fnv1a(h, ij, sizeof ij);
  }
  return h;
}

/* The state as (pointer, bytes) pieces, in file order, handed one by one
 * to a visitor: one list serves the file, the size and the snapshots. */
typedef struct visitor {
  unsigned char *buf; /* NULL: only count */
  size_t off;
  int load; /* 0: state -> buf; 1: buf -> state */
} visitor;

static void visit(visitor *v, void *ptr, size_t bytes) {
  if (!bytes) return;
  if (v->buf) {
    if (v->load)
      memcpy(ptr, v->buf + v->off, bytes);
    else
      memcpy(v->buf + v->off, ptr, bytes);
  }
  v->off += bytes;
}

/* Every piece of the state; the cached magnetic Jacobian only with
 * with_kmag (a step never overwrites it in place: see Kmag_spare). */
static void visit_state(ms_stepper *s, visitor *v, int with_kmag) {
  size_t np = s->np, nd = s->ndof;
  int imp = s->p.method == MS_METHOD_IMPLICIT;
  visit(v, &s->t, sizeof s->t);
  visit(v, &s->dt, sizeof s->dt);
  visit(v, &s->last_h, sizeof s->last_h);
  visit(v, &s->steps, sizeof s->steps);
  visit(v, &s->rhs_evals, sizeof s->rhs_evals);
  visit(v, &s->jac_builds, sizeof s->jac_builds);
  visit(v, &s->rejected, sizeof s->rejected);
  visit(v, &s->max_len_err, sizeof s->max_len_err);
  visit(v, &s->max_rotation, sizeof s->max_rotation);
  visit(v, &s->max_tension, sizeof s->max_tension);
  visit(v, s->pos, 3 * np * sizeof(double));
  visit(v, s->axes, 9 * np * sizeof(double));
  visit(v, s->prev_pos, 3 * np * sizeof(double));
  visit(v, s->prev_axes, 9 * np * sizeof(double));
  visit(v, s->prev_vel, 3 * np * sizeof(double));
  visit(v, s->prev_rot, 3 * np * sizeof(double));
  visit(v, s->inc, nd * sizeof(double));
  visit(v, s->inc2, nd * sizeof(double));
  visit(v, &s->last_h2, sizeof s->last_h2);
  visit(v, &s->h_next, sizeof s->h_next);
  visit(v, &s->hist, sizeof s->hist);
  visit(v, s->vel, 3 * np * sizeof(double));
  visit(v, s->rot, 3 * np * sizeof(double));
  visit(v, &s->have_kmag, sizeof s->have_kmag);
  visit(v, &s->kmag_age, sizeof s->kmag_age);
  if (imp && with_kmag) visit(v, s->Kmag, nd * nd * sizeof(double));
  /* the warm starts of the iterative dipole solves (none with the dense one) */
  for (size_t k = 0; k <= (s->mag_solo ? s->nswim : 0); k++) {
    void *ptr[3];
    size_t bytes[3];
    size_t n = ms__mag_warm_pieces(k == 0 ? s->mag : s->mag_solo[k - 1], ptr, bytes);
    for (size_t i = 0; i < n; i++) visit(v, ptr[i], bytes[i]);
  }
}

static size_t state_bytes(ms_stepper *s, int with_kmag) {
  visitor v = {NULL, 0, 0};
  visit_state(s, &v, with_kmag);
  return v.off;
}

size_t ms_stepper_state_size(const ms_stepper *s) {
  if (!s) return 0;
  return CK_HEADER + state_bytes((ms_stepper *)s, 1) + 8;
}

ms_status ms_stepper_save(const ms_stepper *s, void *buf, size_t len) {
  if (!s || !buf) return MS_ERR_NULL;
  size_t need = ms_stepper_state_size(s);
  if (len < need) return MS_ERR_SIZE;
  unsigned char *b = buf;
  uint32_t ver = CK_VERSION, bom = CK_BOM;
  uint64_t total = need, fp = fingerprint(s);
  memcpy(b, magic, 8);
  memcpy(b + 8, &ver, 4);
  memcpy(b + 12, &bom, 4);
  memcpy(b + 16, &total, 8);
  memcpy(b + 24, &fp, 8);
  visitor v = {b + CK_HEADER, 0, 0};
  visit_state((ms_stepper *)s, &v, 1);
  size_t off = CK_HEADER + v.off;
  uint64_t sum = fnv1a(FNV_SEED, b, off);
  memcpy(b + off, &sum, 8);
  return MS_OK;
}

/* Checks a buffer without changing anything. */
static ms_status validate(ms_stepper *s, const unsigned char *b, size_t len) {
  size_t need = ms_stepper_state_size(s);
  if (len < CK_HEADER + 8)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint of %zu bytes is truncated", len);
  if (memcmp(b, magic, 8) != 0)
    return ms__fail(s->msg, MS_ERR_FORMAT, "not a libmagswim checkpoint (bad magic)");
  uint32_t ver, bom;
  uint64_t total, fp, sum;
  memcpy(&ver, b + 8, 4);
  memcpy(&bom, b + 12, 4);
  memcpy(&total, b + 16, 8);
  memcpy(&fp, b + 24, 8);
  if (bom != CK_BOM)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint has the other byte order");
  if (ver != CK_VERSION)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint format version %u, this library reads %u",
                    ver, CK_VERSION);
  if (total != len || len != need)
    return ms__fail(s->msg, MS_ERR_FORMAT,
                    "checkpoint is %zu bytes, its header says %llu, this scene needs %zu", len,
                    (unsigned long long)total, need);
  if (fp != fingerprint(s))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint is from a different scene or method");
  memcpy(&sum, b + len - 8, 8);
  if (sum != fnv1a(FNV_SEED, b, len - 8))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint checksum mismatch (corrupt)");
  return MS_OK;
}

static int all_finite(const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* The restored content: times and steps, the state, the history. */
static ms_status plausible(ms_stepper *s) {
  size_t np = s->np;
  if (!isfinite(s->t) || !(s->dt > 0) || !isfinite(s->dt) || !(s->last_h >= 0) ||
      !isfinite(s->last_h) || !(s->last_h2 >= 0) || !isfinite(s->last_h2) ||
      !(s->h_next > 0) || !isfinite(s->h_next))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible time or step size");
  if (!ms__time_resolves(s->t, s->p.tol > 0 ? s->h_next : s->dt))
    return ms__fail(s->msg, MS_ERR_FORMAT,
                    "checkpoint time t = %.17g is more than 2^32 steps of %g from 0: the time "
                    "cannot follow such steps",
                    s->t, s->p.tol > 0 ? s->h_next : s->dt);
  if (s->have_kmag != 0 && s->have_kmag != 1) return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint flag out of range");
  if (s->hist < 0 || s->hist > 2) return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint history length out of range");
  if (!(s->max_len_err >= 0) || !(s->max_rotation >= 0) || !(s->max_tension >= 0))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint diagnostics out of range");
  if (!all_finite(s->pos, 3 * np) || !all_finite(s->axes, 9 * np) ||
      !all_finite(s->prev_pos, 3 * np) || !all_finite(s->prev_axes, 9 * np) ||
      !all_finite(s->prev_vel, 3 * np) || !all_finite(s->prev_rot, 3 * np) ||
      !all_finite(s->inc, s->ndof) || !all_finite(s->inc2, s->ndof) ||
      !all_finite(s->vel, 3 * np) || !all_finite(s->rot, 3 * np))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds a non-finite state");
  for (size_t k = 0; k <= (s->mag_solo ? s->nswim : 0); k++)
    if (!ms__mag_warm_valid(k == 0 ? s->mag : s->mag_solo[k - 1]))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible dipole warm start");
  for (size_t i = 0; i < np; i++)
    if (!(ms__frame_defect(s->axes + 9 * i) <= 1e-9))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint frame of particle %zu is not orthonormal", i);
  return MS_OK;
}

ms_status ms_stepper_restore(ms_stepper *s, const void *buf, size_t len) {
  if (!s || !buf) return MS_ERR_NULL;
  const unsigned char *b = buf;
  ms_status st = validate(s, b, len);
  if (st != MS_OK) return st;
  /* a checksum only proves the bytes are those written: check that they
   * describe a state this stepper can continue from, and put the old state
   * back if not */
  visitor keep = {s->snapshot, 0, 0};
  visit_state(s, &keep, 1);
  visitor v = {(unsigned char *)b + CK_HEADER, 0, 1};
  visit_state(s, &v, 1);
  st = plausible(s);
  if (st != MS_OK) {
    keep.off = 0;
    keep.load = 1;
    visit_state(s, &keep, 1);
    return st;
  }
  ms__stepper_scatter(s); /* the swimmers follow the restored state */
  return MS_OK;
}

/* The snapshot buffer holds the whole state (a restore that fails puts it
 * all back); a step's snapshot leaves the magnetic Jacobian out. */
size_t ms__stepper_snapshot_size(ms_stepper *s) { return state_bytes(s, 1); }

void ms__stepper_snapshot(ms_stepper *s, void *buf, int restore) {
  visitor v = {buf, 0, restore};
  visit_state(s, &v, 0);
}

ms_status ms_stepper_checkpoint_write(ms_stepper *s, const char *path) {
  if (!s || !path) return MS_ERR_NULL;
  size_t len = ms_stepper_state_size(s);
  unsigned char *buf = malloc(len);
  if (!buf) return MS_ERR_NOMEM;
  ms_stepper_save(s, buf, len);
  size_t plen = strlen(path);
  char *tmp = malloc(plen + 16);
  if (!tmp) {
    free(buf);
    return MS_ERR_NOMEM;
  }
  snprintf(tmp, plen + 16, "%s.tmp", path);
  ms_status st = MS_OK;
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    st = ms__fail(s->msg, MS_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
  } else {
    int bad = fwrite(buf, 1, len, f) != len;
    bad |= fflush(f) != 0;
    bad |= fsync(fileno(f)) != 0; /* on disk before the rename makes it visible */
    bad |= fclose(f) != 0;
    if (bad) {
      st = ms__fail(s->msg, MS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
      remove(tmp);
    } else if (rename(tmp, path) != 0) {
      st = ms__fail(s->msg, MS_ERR_IO, "cannot rename %s to %s: %s", tmp, path, strerror(errno));
      remove(tmp);
    }
  }
  free(tmp);
  free(buf);
  return st;
}

ms_status ms_stepper_checkpoint_read(ms_stepper *s, const char *path) {
  if (!s || !path) return MS_ERR_NULL;
  FILE *f = fopen(path, "rb");
  if (!f) return ms__fail(s->msg, MS_ERR_IO, "cannot open %s: %s", path, strerror(errno));
  size_t need = ms_stepper_state_size(s);
  /* read one byte more than needed so that a longer file is recognised */
  unsigned char *buf = malloc(need + 1);
  if (!buf) {
    fclose(f);
    return MS_ERR_NOMEM;
  }
  size_t got = fread(buf, 1, need + 1, f);
  int err = ferror(f);
  fclose(f);
  ms_status st;
  if (err)
    st = ms__fail(s->msg, MS_ERR_IO, "cannot read %s", path);
  else
    st = ms_stepper_restore(s, buf, got);
  free(buf);
  return st;
}
