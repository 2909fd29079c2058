/**
 * @file export.h
 * @brief Symbol visibility and C++ linkage macros shared by all public headers.
 */
#ifndef MAGSWIM_EXPORT_H
#define MAGSWIM_EXPORT_H

/** Marks a function as part of the exported API. The library is built with
 *  hidden visibility, so anything without MS_API stays internal. */
#if defined(MS_BUILDING_LIBRARY) && defined(__GNUC__)
#define MS_API __attribute__((visibility("default")))
#else
#define MS_API
#endif

#ifdef __cplusplus
/** Opens a C-linkage block in C++ translation units. */
#define MS_BEGIN_DECLS extern "C" {
/** Closes a C-linkage block in C++ translation units. */
#define MS_END_DECLS }
#else
/** Opens a C-linkage block in C++; nothing in C. */
#define MS_BEGIN_DECLS
/** Closes a C-linkage block in C++; nothing in C. */
#define MS_END_DECLS
#endif

#endif
