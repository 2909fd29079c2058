/* The workspace table (workspace.h). */
#include "workspace.h"

#include <stdint.h>
#include <stdlib.h>

#define MS_WKSP_ALIGN ((size_t)64)

static size_t round_up(size_t bytes) {
  return (bytes + MS_WKSP_ALIGN - 1) / MS_WKSP_ALIGN * MS_WKSP_ALIGN;
}

ms_status ms__wksp_reserve(ms__wksp *w, const ms__wksp_item *items, size_t n) {
  w->block = NULL;
  w->bytes = 0;
  const size_t limit = SIZE_MAX / 2; /* no sum or rounding below can wrap */
  size_t total = 0;
  for (size_t k = 0; k < n; k++) {
    const size_t c = items[k].count, sz = items[k].size;
    if (sz != 0 && c > limit / sz) return MS_ERR_NOMEM;
    size_t bytes = round_up(c * sz);
    if (bytes > limit - total) return MS_ERR_NOMEM;
    total += bytes;
  }
  /* one spare line so the first buffer can be moved onto a boundary */
  unsigned char *b = calloc(1, total + MS_WKSP_ALIGN);
  if (!b) return MS_ERR_NOMEM;
  unsigned char *p = b + (MS_WKSP_ALIGN - (uintptr_t)b % MS_WKSP_ALIGN) % MS_WKSP_ALIGN;
  for (size_t k = 0; k < n; k++) {
    *items[k].ptr = p;
    p += round_up(items[k].count * items[k].size);
  }
  w->block = b;
  w->bytes = total;
  return MS_OK;
}

void ms__wksp_release(ms__wksp *w) {
  if (!w) return;
  free(w->block);
  w->block = NULL;
  w->bytes = 0;
}
