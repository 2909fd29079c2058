/* Saving and restoring the integrator state, in memory and in files.
 *
 * Layout (native byte order; the header records it so a file from a machine
 * of the other order is refused, not misread):
 *   8  magic "MSWIMCK1"
 *   4  format version (3)       4  byte-order mark 0x01020304
 *   8  total size in bytes      8  particle fingerprint (FNV-1a of radii,
 *                                  susceptibilities, swimmers and links)
 *   8 x 19  the scene record (scene_record(): method, fluid, field, penalty)
 *   ... the state, doubles and counters, in the order of visit_state()
 *   8  FNV-1a checksum of every byte before it
 * Everything that influences later steps is saved, including the cached
 * magnetic Jacobian and its age and the warm starts of the iterative dipole
 * solves, so a restored run continues bit-for-bit. (Version 1 had no warm
 * starts, version 2 no scene record.) */
#include "stepper_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char magic[8] = {'M', 'S', 'W', 'I', 'M', 'C', 'K', '1'};
#define CK_VERSION 3u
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

/* The particles: radii, susceptibilities, swimmers and links, hashed (the
 * counts and parameters are in the scene record, compared one by one). */
static uint64_t fingerprint(const ms_stepper *s) {
  uint64_t h = FNV_SEED;
  size_t np = s->np, nl = s->scene.nlinks;
  h = fnv1a(h, s->scene.radius, np * sizeof(double));
  h = fnv1a(h, s->scene.chi, np * sizeof(double));
  for (size_t k = 0; k <= s->nswim; k++) {
    uint64_t f = s->scene.first[k];
    h = fnv1a(h, &f, sizeof f);
  }
  for (size_t l = 0; l < nl; l++) {
    const ms__link *L = &s->scene.links[l];
    double v[3] = {L->length, L->kappa, L->twist};
    uint64_t ij[2] = {L->i, L->j};
    h = fnv1a(h, v, sizeof v);
    h = fnv1a(h, ij, sizeof ij);
  }
  return h;
}

/* Everything besides the particles that the dynamics depend on: the
 * method, the fluid, the field and the tension penalty. A checkpoint holds
 * the record of its scene, and a restore compares it item by item, so that
 * a refusal names what differs. The settings that only decide how finely
 * the same equations are solved (dt, tol, newton_tol, newton_max_iter, the
 * fluid's tolerances and grid) are the restoring stepper's own: see
 * ms_stepper_restore(). A callback field is known by its kind, period and
 * mu0 only: its function is the caller's to keep. */
enum { SCENE_ITEMS = 19 };
static const char *const scene_names[SCENE_ITEMS] = {
    "method",           "particle count",  "link count",   "swimmer count",
    "fluid backend",    "fluid level",     "fluid viscosity", "fluid box x",
    "fluid box y",      "fluid box z",     "field kind",   "field omega",
    "field mu0",        "field h0",        "field phase",  "field H0",
    "penalty_scale",    "length_tol",      "magnetic_cross_coupling"};

static void scene_record(const ms_stepper *s, double v[SCENE_ITEMS]) {
  ms_fluid_params q;
  ms_field_params f;
  ms_fluid_get_params(s->fluid, &q);
  ms_field_get_params(s->field, &f);
  int cb = f.kind == MS_FIELD_CALLBACK; /* H0, h0 and phase unused */
  const double r[SCENE_ITEMS] = {
      (double)s->p.method, (double)s->np, (double)s->scene.nlinks, (double)s->nswim,
      (double)q.backend, (double)q.level, q.viscosity, q.box[0], q.box[1], q.box[2],
      (double)f.kind, f.omega, f.mu0, cb ? 0.0 : f.h0, cb ? 0.0 : f.phase, cb ? 0.0 : f.H0,
      s->p.penalty_scale, s->p.length_tol, (double)s->p.magnetic_cross_coupling};
  memcpy(v, r, sizeof r);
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
  visit(v, s->ck_step, sizeof s->ck_step);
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
  /* the tension penalties, which the creating stepper derived from the
   * field's peak over the period after its t0 */
  visit(v, s->penalty, s->scene.nlinks * sizeof(double));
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
  return CK_HEADER + SCENE_ITEMS * sizeof(double) + state_bytes((ms_stepper *)s, 1) + 8;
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
  double rec[SCENE_ITEMS];
  scene_record(s, rec);
  memcpy(b + CK_HEADER, rec, sizeof rec);
  ms_stepper *w = (ms_stepper *)s; /* ck_step is scratch, filled here */
  w->ck_step[0] = s->dt;
  w->ck_step[1] = s->p.tol;
  visitor v = {b + CK_HEADER + sizeof rec, 0, 0};
  visit_state(w, &v, 1);
  size_t off = CK_HEADER + sizeof rec + v.off;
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
  if (total != len)
    return ms__fail(s->msg, MS_ERR_FORMAT,
                    "checkpoint is %zu bytes, its header says %llu (truncated or extended)", len,
                    (unsigned long long)total);
  memcpy(&sum, b + len - 8, 8);
  if (sum != fnv1a(FNV_SEED, b, len - 8))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint checksum mismatch (corrupt)");
  double mine[SCENE_ITEMS], theirs[SCENE_ITEMS];
  if (len < CK_HEADER + sizeof theirs + 8)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint of %zu bytes has no scene record", len);
  scene_record(s, mine);
  memcpy(theirs, b + CK_HEADER, sizeof theirs);
  for (int i = 0; i < SCENE_ITEMS; i++)
    if (!(mine[i] == theirs[i])) /* -0 is 0; NaN (forged) differs */
      return ms__fail(s->msg, MS_ERR_FORMAT,
                      "checkpoint is of another scene: its %s is %.17g, this stepper's %.17g",
                      scene_names[i], theirs[i], mine[i]);
  if (fp != fingerprint(s))
    return ms__fail(s->msg, MS_ERR_FORMAT,
                    "checkpoint is of another scene: the particles' radii, susceptibilities, "
                    "swimmers or links differ");
  if (len != need)
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint is %zu bytes, this scene needs %zu", len,
                    need);
  return MS_OK;
}

/* The restored content: times and steps, the state, the history. */
static ms_status plausible(ms_stepper *s) {
  size_t np = s->np;
  if (!isfinite(s->t) || !(s->ck_step[0] > 0) || !isfinite(s->ck_step[0]) ||
      !(s->ck_step[1] >= 0) || !isfinite(s->ck_step[1]) || !(s->last_h >= 0) ||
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
  if (!ms__all_finite(s->pos, 3 * np) || !ms__all_finite(s->axes, 9 * np) ||
      !ms__all_finite(s->prev_pos, 3 * np) || !ms__all_finite(s->prev_axes, 9 * np) ||
      !ms__all_finite(s->prev_vel, 3 * np) || !ms__all_finite(s->prev_rot, 3 * np) ||
      !ms__all_finite(s->inc, s->ndof) || !ms__all_finite(s->inc2, s->ndof) ||
      !ms__all_finite(s->vel, 3 * np) || !ms__all_finite(s->rot, 3 * np))
    return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds a non-finite state");
  for (size_t l = 0; l < s->scene.nlinks; l++)
    if (!(s->penalty[l] > 0) || !isfinite(s->penalty[l]))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint penalty of link %zu is impossible", l);
  for (size_t k = 0; k <= (s->mag_solo ? s->nswim : 0); k++)
    if (!ms__mag_warm_valid(k == 0 ? s->mag : s->mag_solo[k - 1]))
      return ms__fail(s->msg, MS_ERR_FORMAT, "checkpoint holds an impossible dipole warm start");
  for (size_t i = 0; i < np; i++)
    if (!(ms__frame_defect(s->axes + 9 * i) <= MS_FRAME_TOL))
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
  visitor v = {(unsigned char *)b + CK_HEADER + SCENE_ITEMS * sizeof(double), 0, 1};
  visit_state(s, &v, 1);
  /* the step settings are this stepper's: the controller's next step
   * carries over only when they are those the state was saved with */
  if (!(s->ck_step[0] == s->dt && s->ck_step[1] == s->p.tol)) s->h_next = s->dt;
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

/* A temporary file beside path that no other writer uses: path.tmp.<pid>.<8
 * hex digits>, the digits from the clock, the stepper's address and the
 * attempt, created with O_EXCL (never someone else's file) and mode 0666
 * less the umask, as fopen would. Returns the descriptor, or -1 with errno. */
static int create_temporary(const ms_stepper *s, const char *path, char *tmp, size_t len) {
  for (unsigned attempt = 0; attempt < 64; attempt++) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t h = fnv1a(FNV_SEED, &ts, sizeof ts);
    uintptr_t addr = (uintptr_t)s;
    h = fnv1a(h, &addr, sizeof addr);
    h = fnv1a(h, &attempt, sizeof attempt);
    snprintf(tmp, len, "%s.tmp.%ld.%08x", path, (long)getpid(), (unsigned)(h & 0xffffffffu));
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

static int write_all(int fd, const unsigned char *b, size_t n) {
  while (n > 0) {
    ssize_t w = write(fd, b, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return -1;
    b += w;
    n -= (size_t)w;
  }
  return 0;
}

/* Syncs the directory that holds path, so that the rename itself is on
 * disk. File systems that cannot sync a directory (EINVAL) have nothing
 * more to do. */
static int sync_directory(const char *path, char *dir, size_t len) {
  const char *slash = strrchr(path, '/');
  if (!slash)
    snprintf(dir, len, ".");
  else if (slash == path)
    snprintf(dir, len, "/");
  else
    snprintf(dir, len, "%.*s", (int)(slash - path), path);
  int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -1;
  int r = fsync(fd);
  int e = errno;
  close(fd);
  if (r != 0 && e == EINVAL) return 0;
  errno = e;
  return r;
}

ms_status ms_stepper_checkpoint_write(ms_stepper *s, const char *path) {
  if (!s || !path) return MS_ERR_NULL;
  size_t len = ms_stepper_state_size(s), plen = strlen(path), tlen = plen + 48;
  unsigned char *buf = malloc(len);
  char *tmp = malloc(tlen), *dir = malloc(plen + 2);
  if (!buf || !tmp || !dir) {
    free(buf);
    free(tmp);
    free(dir);
    return ms__fail(s->msg, MS_ERR_NOMEM, "checkpoint of %zu bytes: out of memory", len);
  }
  ms_stepper_save(s, buf, len);
  ms_status st = MS_OK;
  int fd = create_temporary(s, path, tmp, tlen);
  if (fd < 0) {
    st = ms__fail(s->msg, MS_ERR_IO, "cannot create a temporary file beside %s: %s", path,
                  strerror(errno));
  } else {
    /* the bytes on disk before the rename makes them the checkpoint */
    int bad = write_all(fd, buf, len) != 0 || fsync(fd) != 0;
    int e = bad ? errno : 0;
    if (close(fd) != 0 && !bad) {
      bad = 1;
      e = errno;
    }
    if (bad) {
      st = ms__fail(s->msg, MS_ERR_IO, "cannot write %s: %s", tmp, strerror(e));
      unlink(tmp);
    } else if (rename(tmp, path) != 0) {
      st = ms__fail(s->msg, MS_ERR_IO, "cannot rename %s to %s: %s", tmp, path, strerror(errno));
      unlink(tmp);
    } else if (sync_directory(path, dir, plen + 2) != 0) {
      st = ms__fail(s->msg, MS_ERR_IO, "wrote %s, but syncing its directory %s failed: %s", path,
                    dir, strerror(errno));
    }
  }
  free(dir);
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
