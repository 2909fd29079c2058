/* gnuplot as a child process; see plot.h. */
#include "plot.h"

#include "options.h"

#include <errno.h>
#include <spawn.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

int ex_plot(const char *prog, const char *script, const ex_plot_var *vars) {
  if (access(script, R_OK) != 0) {
    fprintf(stderr, "%s: not plotting: cannot read the gnuplot script %s\n", prog, script);
    return 1;
  }
  char expr[16384];
  size_t n = 0;
  for (const ex_plot_var *v = vars; v && v->name; v++) {
    double x;
    if (v->number ? !ex_parse_double(v->value, &x) : strchr(v->value, '\'') != NULL) {
      fprintf(stderr, "%s: not plotting: %s = '%s' cannot be passed to gnuplot\n", prog, v->name,
              v->value);
      return 1;
    }
    const char *q = v->number ? "" : "'";
    n += (size_t)snprintf(expr + n, n < sizeof expr ? sizeof expr - n : 0, "%s=%s%s%s; ", v->name,
                          q, v->value, q);
    if (n >= sizeof expr) {
      fprintf(stderr, "%s: not plotting: paths too long\n", prog);
      return 1;
    }
  }
  fflush(stdout);
  fflush(stderr);
  char *argv[] = {"gnuplot", "-e", expr, (char *)script, NULL};
  pid_t pid;
  int rc = posix_spawnp(&pid, "gnuplot", NULL, NULL, argv, environ);
  if (rc != 0) {
    fprintf(stderr, "%s: not plotting: cannot run gnuplot: %s\n", prog, strerror(rc));
    return 1;
  }
  int status;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      fprintf(stderr, "%s: gnuplot: %s\n", prog, strerror(errno));
      return 1;
    }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fprintf(stderr, "%s: gnuplot %s failed (%s %d); the CSV is written\n", prog, script,
            WIFEXITED(status) ? "status" : "signal",
            WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
    return 1;
  }
  return 0;
}

int ex_plot_dir(const char *prog, const char *dir, const char *script) {
  char path[4096];
  if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, script) >= sizeof path) {
    fprintf(stderr, "%s: not plotting: the directory name is too long\n", prog);
    return 1;
  }
  const ex_plot_var vars[] = {{"dir", dir, 0}, {NULL, NULL, 0}};
  return ex_plot(prog, path, vars);
}
