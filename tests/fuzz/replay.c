/* Replays fuzz inputs without libFuzzer: each argument is a file or a
 * directory of files, fed in turn to the target's LLVMFuzzerTestOneInput.
 * Built with the ordinary compiler, it is the regression test of the
 * committed corpus (tests/fuzz/meson.build) and runs under the sanitizer
 * and valgrind builds like any unit test. Exit 0 when every input ran. */
#include "fuzz.h"

#include <dirent.h>
#include <sys/stat.h>

static int run_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "replay: cannot open %s\n", path);
    return 1;
  }
  size_t cap = 1 << 16, n = 0;
  unsigned char *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
    n += got;
    if (n == cap) {
      unsigned char *b2 = realloc(buf, 2 * cap);
      if (!b2) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = b2;
      cap *= 2;
    }
  }
  fclose(f);
  if (!buf) return 1;
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 0;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv) {
  LLVMFuzzerInitialize(&argc, &argv);
  int bad = 0, count = 0;
  for (int a = 1; a < argc; a++) {
    struct stat sb;
    if (stat(argv[a], &sb) != 0) {
      fprintf(stderr, "replay: no such input %s\n", argv[a]);
      bad++;
      continue;
    }
    if (!S_ISDIR(sb.st_mode)) {
      bad += run_file(argv[a]);
      count++;
      continue;
    }
    DIR *d = opendir(argv[a]);
    if (!d) {
      bad++;
      continue;
    }
    /* sorted, so a failure is reproduced in the same order every time */
    char **names = NULL;
    size_t nn = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
      if (e->d_name[0] == '.') continue;
      char **n2 = realloc(names, (nn + 1) * sizeof *names);
      if (!n2) break;
      names = n2;
      size_t len = strlen(argv[a]) + strlen(e->d_name) + 2;
      names[nn] = malloc(len);
      if (!names[nn]) break;
      snprintf(names[nn], len, "%s/%s", argv[a], e->d_name);
      nn++;
    }
    closedir(d);
    qsort(names, nn, sizeof *names, by_name);
    for (size_t i = 0; i < nn; i++) {
      bad += run_file(names[i]);
      count++;
      free(names[i]);
    }
    free(names);
  }
  printf("replayed %d inputs, %d unreadable\n", count, bad);
  return bad ? 1 : 0;
}
