/* Fuzz target: the checkpoint reader, ms_stepper_restore(), on arbitrary
 * bytes, for one fixed small scene (N = 3, R = 2, implicit, as in
 * tests/test_stepper.c).
 *
 * The first input byte picks the mode:
 *   even: the rest of the input is the checkpoint, as a file would give it;
 *   odd:  the rest is a list of (offset, byte) patches applied to a genuine
 *         checkpoint of this scene, after which the checksum is recomputed
 *         (FNV-1a, as lib/checkpoint.c), so the fuzzer gets past the
 *         checksum and reaches what the reader does with the content.
 * After a successful restore the stepper takes one step (never advance(),
 * which a negative restored dt would keep busy forever: KNOWN ISSUE in
 * tests/test_misuse.c); whatever the outcome, the genuine state is restored
 * for the next input so every input starts from the same stepper. */
#include "fuzz.h"

#include <magswim/magswim.h>

static ms_swimmer *sw;
static ms_field *field;
static ms_fluid *fluid;
static ms_stepper *st;
static unsigned char *genuine, *work;
static size_t len;

static void fail_init(const char *what) {
  fprintf(stderr, "fuzz_checkpoint: cannot build the scene: %s\n", what);
  abort();
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  ms_dimensionless d;
  ms_dimensionless_default(&d);
  d.n_beads = 3;
  ms_swimmer_params sp;
  ms_field_params fp;
  ms_field_params_default(&fp);
  if (ms_dimensionless_to_params(&d, &sp, &fp) != MS_OK) fail_init("parameters");
  sp.sphere_radius = 2.0;
  if (ms_swimmer_create(&sp, &sw) != MS_OK) fail_init("swimmer");
  if (ms_field_create(&fp, &field) != MS_OK) fail_init("field");
  ms_fluid_params qp;
  ms_fluid_params_default(&qp);
  if (ms_fluid_create_for_swimmers(&qp, &sw, 1, &fluid) != MS_OK) fail_init("fluid");
  ms_stepper_params tp;
  ms_stepper_params_default(&tp);
  tp.dt = 2 * M_PI / 200;
  tp.tol = 0; /* fixed steps: the state the corpus seeds were written from */
  if (ms_stepper_create(&tp, &sw, 1, field, fluid, &st) != MS_OK) fail_init("stepper");
  /* a few steps, so the history, warm starts and Jacobian are non-trivial */
  if (ms_stepper_advance(st, 0.2) != MS_OK) fail_init("advance");
  len = ms_stepper_state_size(st);
  genuine = malloc(len);
  work = malloc(len);
  if (!genuine || !work || ms_stepper_save(st, genuine, len) != MS_OK) fail_init("save");
  /* MS_FUZZ_WRITE_SEED=path writes the genuine checkpoint as a raw-mode
   * input, the seed the fuzzer cannot find by itself (run.sh --seed) */
  const char *seed = getenv("MS_FUZZ_WRITE_SEED");
  if (seed) {
    FILE *f = fopen(seed, "wb");
    if (!f || fputc(0, f) == EOF || fwrite(genuine, 1, len, f) != len || fclose(f) != 0)
      fail_init("cannot write the seed");
  }
  return 0;
}

static uint64_t fnv1a(const unsigned char *p, size_t n) {
  uint64_t h = 14695981039346656037ULL;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size == 0) return 0;
  const uint8_t *buf = data + 1;
  size_t n = size - 1;
  ms_status rs;
  if ((data[0] & 1) == 0) {
    rs = ms_stepper_restore(st, buf, n);
    if (rs == MS_OK) {
      /* only the genuine bytes of this scene could pass the checksum */
      FZ_REQUIRE(n == len, "restore accepted %zu bytes, the state is %zu", n, len);
    } else {
      FZ_REQUIRE(rs == MS_ERR_FORMAT || rs == MS_ERR_SIZE, "restore of raw bytes: %s",
                 ms_status_name(rs));
      FZ_REQUIRE(ms_stepper_last_error(st)[0] != '\0', "failure without a message");
    }
  } else {
    memcpy(work, genuine, len);
    /* patches: 3 bytes each, a 16-bit offset into the checksummed part and
     * the byte to put there */
    for (size_t k = 0; k + 3 <= n; k += 3) {
      size_t off = ((size_t)buf[k] << 8 | buf[k + 1]) % (len - 8);
      work[off] = buf[k + 2];
    }
    uint64_t sum = fnv1a(work, len - 8);
    memcpy(work + len - 8, &sum, 8);
    rs = ms_stepper_restore(st, work, len);
    FZ_REQUIRE(rs == MS_OK || rs == MS_ERR_FORMAT, "restore of a patched state: %s",
               ms_status_name(rs));
  }
  if (rs == MS_OK) {
    /* the restored stepper must step or refuse, and never accept a
     * non-finite state */
    ms_status ss = ms_stepper_step(st);
    size_t np = ms_stepper_n_particles(st);
    double pos[12], axes[36];
    if (np == 4 && ms_swimmer_get_positions(sw, pos, 12) == MS_OK &&
        ms_swimmer_get_axes(sw, axes, 36) == MS_OK && ss == MS_OK)
      FZ_REQUIRE(fz_all_finite(pos, 12) && fz_all_finite(axes, 36),
                 "a step from a restored state accepted a non-finite state");
    FZ_REQUIRE(ms_stepper_restore(st, genuine, len) == MS_OK, "genuine state refused");
  }
  return 0;
}
