/* A workspace table: the buffers of an object listed once, reserved together
 * at create in one zeroed block and released together, so that nothing on a
 * hot path allocates and no destroy function keeps a hand-written list of
 * frees.
 *
 *   double *a; float *b; int *c;
 *   const ms__wksp_item items[] = {MS__WK(a, 3 * n), MS__WK(b, n * n), MS__WK(c, n)};
 *   ms__wksp w;
 *   if (ms__wksp_reserve(&w, items, sizeof items / sizeof items[0]) != MS_OK) ...
 *   ...
 *   ms__wksp_release(&w);  (every pointer of the table now dangles)
 *
 * Every buffer starts on a 64-byte boundary (a cache line, the widest vector
 * load) and is zero-filled; a count of 0 gives a valid pointer to no data. */
#ifndef MS_WORKSPACE_H
#define MS_WORKSPACE_H

#include "internal.h"

#include <stddef.h>

typedef struct ms__wksp_item {
  void **ptr;   /* where the buffer's address goes */
  size_t count; /* elements */
  size_t size;  /* bytes per element */
} ms__wksp_item;

/* One row of a table: the pointer variable p and its element count. */
#define MS__WK(p, n) {(void **)&(p), (n), sizeof *(p)}

typedef struct ms__wksp {
  void *block;
  size_t bytes;
} ms__wksp;

/* Reserves every buffer of the table (MS_ERR_NOMEM, nothing reserved and w
 * empty, when the block cannot be had or its size overflows). */
ms_status ms__wksp_reserve(ms__wksp *w, const ms__wksp_item *items, size_t n);

/* Releases the block (an empty or zeroed w: nothing). */
void ms__wksp_release(ms__wksp *w);

#endif
