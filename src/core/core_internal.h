/* core_internal.h: helpers shared by the core's source files (not installed). */
#ifndef MFTYRE_CORE_INTERNAL_H
#define MFTYRE_CORE_INTERNAL_H

#include <stdarg.h>

#include "mftyre/mftyre.h"

#if defined(__GNUC__) || defined(__clang__)
#define MFT_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define MFT_PRINTF(a, b)
#endif

/// Fills err (when not NULL) with code, place and a printf-style message.
void mft_set_error(mft_error *err, mft_status code, const char *file, int line, const char *fmt,
                   ...) MFT_PRINTF(5, 6);

/// 1 and *side set when text (quotes and blanks around it allowed) is LEFT, RIGHT, L or R in
/// any case; 0 otherwise (*side untouched).
int mft_parse_side(const char *text, mft_side *side);

#endif
