/* Near pairs and clusters (lib/near_pairs.c) against brute force. */
#include "group_scenes.h"
#include "ms_test.h"
#include "near_pairs.h"
#include "swimmer_internal.h"

#include <string.h>

typedef struct pair_list {
  size_t n, cap;
  size_t *ij;
} pair_list;

static int collect(void *c, size_t i, size_t j, double dist) {
  (void)dist;
  pair_list *l = c;
  if (l->n == l->cap) {
    l->cap = l->cap ? 2 * l->cap : 64;
    l->ij = realloc(l->ij, 2 * l->cap * sizeof(size_t));
  }
  l->ij[2 * l->n] = i;
  l->ij[2 * l->n + 1] = j;
  l->n++;
  return 0;
}

static int pair_cmp(const void *a, const void *b) {
  const size_t *u = a, *v = b;
  if (u[0] != v[0]) return u[0] < v[0] ? -1 : 1;
  return u[1] < v[1] ? -1 : (u[1] > v[1]);
}

/* A packed random scene: swimmer-like groups jittered so that some touch
 * and some pairs sit at every distance. */
static void make_dense(scene *s, uint64_t seed) { scene_make(s, 3, 30.0, 12.0, seed); }

/* The pairs within reach are exactly those of the double loop. */
static void test_pairs_brute_force(void **state) {
  (void)state;
  for (uint64_t seed = 1; seed <= 3; seed++) {
    scene s;
    make_dense(&s, seed);
    ms__near *nr;
    assert_status(ms__near_create(s.n, s.ng, &nr), MS_OK);
    const double reaches[3] = {1.0, 1.5, 3.0};
    for (int r = 0; r < 3; r++) {
      pair_list got = {0, 0, NULL}, want = {0, 0, NULL};
      assert_status(ms__near_pairs(nr, s.pos, s.rad, reaches[r], collect, &got), MS_OK);
      for (size_t i = 0; i < s.n; i++)
        for (size_t j = i + 1; j < s.n; j++) {
          double d[3] = {s.pos[3 * i] - s.pos[3 * j], s.pos[3 * i + 1] - s.pos[3 * j + 1],
                         s.pos[3 * i + 2] - s.pos[3 * j + 2]};
          if (ms__norm3(d) <= reaches[r] * (s.rad[i] + s.rad[j])) collect(&want, i, j, 0);
        }
      qsort(got.ij, got.n, 2 * sizeof(size_t), pair_cmp);
      assert_int_equal(got.n, want.n);
      for (size_t k = 0; k < 2 * got.n; k++) assert_int_equal(got.ij[k], want.ij[k]);
      test_note("seed %d reach %.1f: %zu pairs, %zu candidates of %zu\n", (int)seed, reaches[r],
                got.n, ms__near_last_candidates(nr), s.n * (s.n - 1) / 2);
      free(got.ij);
      free(want.ij);
    }
    /* the contact check finds the pair the brute-force one finds */
    size_t i1, j1, i2, j2;
    int f1 = ms__near_first_contact(nr, s.pos, s.rad, &i1, &j1);
    int f2 = ms__find_overlap(s.n, s.pos, s.rad, 0, s.n, &i2, &j2);
    assert_int_equal(f1, f2);
    if (f1) {
      assert_int_equal(i1, i2);
      assert_int_equal(j1, j2);
    }
    ms__near_destroy(nr);
    scene_free(&s);
  }
}

/* Clusters are the connected components of the swimmer graph whose edges
 * are particle pairs of different swimmers within reach. */
static void test_clusters_brute_force(void **state) {
  (void)state;
  for (uint64_t seed = 4; seed <= 7; seed++) {
    scene s;
    make_dense(&s, seed);
    ms__near *nr;
    assert_status(ms__near_create(s.n, s.ng, &nr), MS_OK);
    int *label = malloc(s.ng * sizeof(int)), *want = malloc(s.ng * sizeof(int));
    size_t nc;
    const double reach = 1.3;
    assert_status(ms__near_clusters(nr, s.pos, s.rad, s.group, reach, label, &nc), MS_OK);
    /* brute force: repeated relaxation of the minimum label over edges */
    for (size_t g = 0; g < s.ng; g++) want[g] = (int)g;
    for (int changed = 1; changed;) {
      changed = 0;
      for (size_t i = 0; i < s.n; i++)
        for (size_t j = 0; j < s.n; j++) {
          int a = s.group[i], b = s.group[j];
          if (a == b) continue;
          double d[3] = {s.pos[3 * i] - s.pos[3 * j], s.pos[3 * i + 1] - s.pos[3 * j + 1],
                         s.pos[3 * i + 2] - s.pos[3 * j + 2]};
          if (ms__norm3(d) <= reach * (s.rad[i] + s.rad[j]) && want[b] > want[a]) {
            want[b] = want[a];
            changed = 1;
          }
        }
    }
    /* same partition, and labels numbered by lowest swimmer */
    size_t count = 0;
    for (size_t g = 0; g < s.ng; g++) {
      if (want[g] == (int)g) {
        assert_int_equal(label[g], (int)count);
        count++;
      }
      for (size_t h = 0; h < s.ng; h++) assert_int_equal(label[g] == label[h], want[g] == want[h]);
    }
    assert_int_equal(nc, count);
    test_note("seed %d: %zu clusters of %zu swimmers\n", (int)seed, nc, s.ng);
    free(label);
    free(want);
    ms__near_destroy(nr);
    scene_free(&s);
  }
}

/* The cost grows as the number of particles in a scene of fixed density:
 * 8 times the swimmers on the same lattice spacing (1.5 swimmer lengths)
 * examine at most 1.5 times as many candidate pairs per particle (the
 * smaller lattice has more boundary, so the ratio is below 1; a pair
 * search in n^2 would give 8). */
static void test_linear_cost(void **state) {
  (void)state;
  double per[2];
  const int sides[2] = {4, 8};
  for (int k = 0; k < 2; k++) {
    scene s;
    scene_make(&s, sides[k], 66.0, 8.0, 23);
    ms__near *nr;
    assert_status(ms__near_create(s.n, s.ng, &nr), MS_OK);
    int *label = malloc(s.ng * sizeof(int));
    size_t nc;
    assert_status(ms__near_clusters(nr, s.pos, s.rad, s.group, 1.5, label, &nc), MS_OK);
    per[k] = (double)ms__near_last_candidates(nr) / (double)s.n;
    test_note("%zu swimmers: %zu clusters, %.1f candidates per particle\n", s.ng, nc, per[k]);
    free(label);
    ms__near_destroy(nr);
    scene_free(&s);
  }
  assert_true(per[1] < 1.5 * per[0]);
}

/* A non-finite position is refused, not searched. */
static void test_nonfinite(void **state) {
  (void)state;
  scene s;
  scene_make(&s, 2, 66.0, 8.0, 29);
  ms__near *nr;
  assert_status(ms__near_create(s.n, s.ng, &nr), MS_OK);
  s.pos[7] = NAN;
  int *label = malloc(s.ng * sizeof(int));
  size_t nc;
  assert_status(ms__near_clusters(nr, s.pos, s.rad, s.group, 1.5, label, &nc), MS_ERR_NONFINITE);
  free(label);
  ms__near_destroy(nr);
  scene_free(&s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_pairs_brute_force),
      cmocka_unit_test(test_clusters_brute_force),
      cmocka_unit_test(test_linear_cost),
      cmocka_unit_test(test_nonfinite),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
