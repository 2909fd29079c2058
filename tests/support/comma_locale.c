/* A decimal-comma locale for the tests; see comma_locale.h. */
#include "comma_locale.h"

#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

int tf_comma_locale(char dir[64]) {
  const char *names[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8"};
  dir[0] = '\0';
  for (int pass = 0; pass < 2; pass++) {
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
      if (setlocale(LC_NUMERIC, names[i]) && localeconv()->decimal_point[0] != '.') return 1;
    if (pass == 1) break;
    snprintf(dir, 64, "/tmp/ms_locale_XXXXXX");
    if (!mkdtemp(dir)) {
      dir[0] = '\0';
      break;
    }
    char cmd[200];
    snprintf(cmd, sizeof cmd, "localedef -c -i de_DE -f UTF-8 %s/de_DE.UTF-8 >/dev/null 2>&1",
             dir);
    if (system(cmd) != 0) break;
    setenv("LOCPATH", dir, 1);
  }
  setlocale(LC_NUMERIC, "C");
  return 0;
}

void tf_comma_locale_end(const char *dir) {
  setlocale(LC_NUMERIC, "C");
  if (!dir[0]) return;
  char cmd[100];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
}
