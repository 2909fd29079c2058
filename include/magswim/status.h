/**
 * @file status.h
 * @brief Status codes returned by every fallible libmagswim call.
 *
 * Codes are pinned: a value, once released, keeps its meaning, and new codes
 * are only appended. A call that returns anything but MS_OK leaves the objects
 * it was given as they were before the call, unless its documentation says
 * otherwise. Handles that can say more (which beads overlap, which parameter
 * is wrong) keep a message readable with their `*_last_error` getter.
 */
#ifndef MAGSWIM_STATUS_H
#define MAGSWIM_STATUS_H

#include <magswim/export.h>

MS_BEGIN_DECLS

/** The one table of codes, (name, value, message): the enum and
 *  ms_strerror() are both generated from it. */
#define MS_STATUS_TABLE(X)                                                        \
  X(MS_OK, 0, "success")                                                          \
  X(MS_ERR_NULL, 1, "a required pointer argument is NULL")                        \
  X(MS_ERR_INVALID, 2, "a parameter is outside its valid range")                  \
  X(MS_ERR_NONFINITE, 3, "a value is NaN or infinite")                            \
  X(MS_ERR_SIZE, 4, "a buffer length does not match what the call needs")         \
  X(MS_ERR_NOMEM, 5, "memory allocation failed")                                  \
  X(MS_ERR_FRAME, 6, "body axes are not orthonormal and right-handed")            \
  X(MS_ERR_OVERLAP, 7, "two particles touch or overlap")                          \
  X(MS_ERR_CALLBACK, 8, "a user callback reported failure")                       \
  X(MS_ERR_LINALG, 9, "a dense linear solve failed (singular or indefinite)")     \
  X(MS_ERR_NOCONV, 10, "an iterative solve did not converge")                     \
  X(MS_ERR_UNSTABLE, 11, "the time step produced a non-finite state")             \
  X(MS_ERR_LENGTH, 12, "a link length error exceeds the tolerance")               \
  X(MS_ERR_IO, 13, "a file could not be read or written")                         \
  X(MS_ERR_FORMAT, 14, "a file is truncated, corrupt or of another kind")         \
  X(MS_ERR_STATE, 15, "the call is not valid in the object's current state")      \
  X(MS_ERR_GRID, 16, "the periodic grid cannot meet the requested tolerance")     \
  X(MS_ERR_BOX, 17, "the periodic box is too small for the scene")

/** Helper of the table: one enum entry per row (undefined after use). */
#define MS_STATUS_ENUM_ENTRY_(name, value, text) name = value,

/** Result of a libmagswim call; MS_OK is zero, every failure is positive. */
typedef enum ms_status { MS_STATUS_TABLE(MS_STATUS_ENUM_ENTRY_) } ms_status;

#undef MS_STATUS_ENUM_ENTRY_

/**
 * @brief A short English description of a status code.
 * @param status any value, including ones this version does not know.
 * @return a static string, never NULL; unknown codes give "unknown status".
 * Thread-safe.
 */
MS_API const char *ms_strerror(ms_status status);

/**
 * @brief The code's identifier as text, e.g. "MS_ERR_OVERLAP".
 * @return a static string, never NULL; unknown codes give "MS_UNKNOWN".
 * Thread-safe.
 */
MS_API const char *ms_status_name(ms_status status);

/**
 * @brief The library's run-time version, "MAJOR.MINOR.PATCH".
 * Compare it with MS_VERSION_STRING to detect a header/library mismatch.
 * @return a static string, never NULL. Thread-safe.
 */
MS_API const char *ms_version_string(void);

/** @brief The run-time version as MAJOR*10000 + MINOR*100 + PATCH. Thread-safe. */
MS_API int ms_version_number(void);

MS_END_DECLS

#endif
