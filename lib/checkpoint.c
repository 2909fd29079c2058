/* Saving and restoring the integrator state, in memory and in files.
 *
 * Layout (native byte order; the header records it so a file from a machine
 * of the other order is refused, not misread):
 *   8  magic "MSWIMCK1"
 *   4  format version (3)       4  byte-order mark 0x01020304
 *   8  total size in bytes      8  particle fingerprint (FNV-1a of radii,
 *                                  susceptibilities, swimmers and links)
 *   8 x 19  the scene record (scene_record(): method, fluid, field, penalty)
 *   ... the state, doubles and counters, in the order of stepper_state.c
 *   8  FNV-1a checksum of every byte before it
 * (Version 1 had no warm starts, version 2 no scene record.) */
#include "fluid_internal.h"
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
  const ms__scene *sc = &s->scene.sc;
  size_t np = sc->np, nl = sc->nlinks;
  h = fnv1a(h, sc->radius, np * sizeof(double));
  h = fnv1a(h, sc->chi, np * sizeof(double));
  for (size_t k = 0; k <= sc->nswim; k++) {
    uint64_t f = sc->first[k];
    h = fnv1a(h, &f, sizeof f);
  }
  for (size_t l = 0; l < nl; l++) {
    const ms__link *L = &sc->links[l];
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
  ms_fluid_get_params(s->scene.fluid, &q);
  ms_field_get_params(s->scene.field, &f);
  int cb = f.kind == MS_FIELD_CALLBACK; /* H0, h0 and phase unused */
  q.backend = ms__fluid_backend(s->scene.fluid); /* the periodic methods: one box, one backend */
  const double r[SCENE_ITEMS] = {
      (double)s->p.method, (double)s->scene.np, (double)s->scene.sc.nlinks, (double)s->scene.nswim,
      (double)q.backend, (double)q.level, q.viscosity, q.box[0], q.box[1], q.box[2],
      (double)f.kind, f.omega, f.mu0, cb ? 0.0 : f.h0, cb ? 0.0 : f.phase, cb ? 0.0 : f.H0,
      s->p.penalty_scale, s->p.length_tol, (double)s->p.magnetic_cross_coupling};
  memcpy(v, r, sizeof r);
}

/* The scene's state, then a path's own (the clustered path's clusters). */
static size_t path_bytes(const ms_stepper *s) {
  return s->path_state ? s->path_state->bytes(s) : 0;
}

size_t ms_stepper_state_size(const ms_stepper *s) {
  if (!s) return 0;
  return CK_HEADER + SCENE_ITEMS * sizeof(double) + ms__state_bytes((ms_stepper *)s, 1) +
         path_bytes(s) + 8;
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
  w->st.ck_step[0] = s->st.dt;
  w->st.ck_step[1] = s->p.tol;
  ms__state_copy(w, b + CK_HEADER + sizeof rec, 0, 1);
  if (s->path_state)
    s->path_state->save(s, b + CK_HEADER + sizeof rec + ms__state_bytes(w, 1));
  size_t off = need - 8;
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

ms_status ms_stepper_restore(ms_stepper *s, const void *buf, size_t len) {
  if (!s || !buf) return MS_ERR_NULL;
  const unsigned char *b = buf;
  ms_status st = validate(s, b, len);
  if (st != MS_OK) return st;
  /* a checksum only proves the bytes are those written: check that they
   * describe a state this stepper can continue from, and put the old state
   * back if not */
  ms__state_copy(s, s->snapshot, 0, 1);
  ms__state_copy(s, (unsigned char *)b + CK_HEADER + SCENE_ITEMS * sizeof(double), 1, 1);
  /* the step settings are this stepper's: the controller's next step
   * carries over only when they are those the state was saved with */
  ms__state *state = &s->st;
  if (!(state->ck_step[0] == state->dt && state->ck_step[1] == s->p.tol)) state->h_next = state->dt;
  st = ms__state_plausible(s);
  if (st == MS_OK && s->path_state) /* the path's own part, all or nothing */
    st = s->path_state->load(
        s, b + CK_HEADER + SCENE_ITEMS * sizeof(double) + ms__state_bytes(s, 1));
  if (st != MS_OK) {
    ms__state_copy(s, s->snapshot, 1, 1);
    return st;
  }
  ms__scene_scatter(&s->scene, state->pos, state->axes); /* the swimmers follow */
  return MS_OK;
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
