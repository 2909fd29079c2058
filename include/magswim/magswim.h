/**
 * @file magswim.h
 * @brief libmagswim: simulation of artificial magnetic microswimmers
 *        (umbrella header; include this one).
 *
 * Conventions that hold for the whole API:
 * - Every fallible call returns ms_status; MS_OK is 0. On failure the
 *   objects passed in are unchanged unless the call's documentation says
 *   otherwise, and out-handles are set to NULL.
 * - Objects are created with `ms_<thing>_create(params, &out)` and freed
 *   with `ms_<thing>_destroy()`, which accepts NULL. Handles that another
 *   handle borrows (a stepper borrows swimmers, a field and a fluid) must
 *   outlive it: destroy in the reverse order of creation.
 * - The caller owns every buffer it passes; the library copies what it
 *   keeps and never frees a caller's pointer.
 * - Threads: the library has no global mutable state. Distinct objects may
 *   be used from distinct threads at the same time. One object must not be
 *   used by two threads at once, except for calls documented thread-safe
 *   (ms_strerror, ms_version_string, and getters on const objects that no
 *   thread is modifying).
 */
#ifndef MAGSWIM_MAGSWIM_H
#define MAGSWIM_MAGSWIM_H

#include <magswim/export.h>
#include <magswim/version.h>
#include <magswim/status.h>
#include <magswim/field.h>
#include <magswim/swimmer.h>
#include <magswim/fluid.h>
#include <magswim/stepper.h>
#include <magswim/farfield.h>
#include <magswim/trajectory.h>

#endif
