/* propfile.h: the reader of TNO property files (the format of .tir tyre files and of the
 * vehicle files of vehicle.def), for users who read their own property files with it.
 *
 * The format, line by line (src/core/propfile.c has the details):
 *   - blank, or a comment: first non-blank character `$` or `!`;
 *   - a section header `[NAME]` (an optional comment may follow);
 *   - a table header `{radial width}` or a row of numbers (blanks or commas between them);
 *   - `KEY = value` with an optional trailing `$` or `!` comment; the value is a number, a word,
 *     or a quoted text ('...' or "...") in which `$` and `!` are ordinary characters.
 * Anything else is MFT_ERR_SYNTAX at its line. Lines end at LF, CRLF or a lone CR (no length
 * limit), the last needs no terminator, a UTF-8 byte order mark is skipped, and text with a NUL
 * byte or many control bytes is refused as binary (MFT_ERR_NOT_TEXT).
 *
 * The reader hands every item to a callback with spans into the caller's text (not
 * NUL-terminated, valid during the call only) and allocates nothing: what a key means, which
 * sections exist and what is an error is the callback's business. Numbers are converted with
 * mft_propfile_number, independent of the C locale; units with mft_units_*.
 * Ownership: the caller owns the text; mft_propfile_read returns a buffer to release with
 * mft_propfile_free. No global state.
 *
 * On top of it, the machinery every keyed reader and writer of the library shares (the .tir
 * reader of tir.c and the vehicle reader of vehicle_file.c): a reader state with the file name,
 * warnings, error, [UNITS] and the rule that [UNITS] comes before the first value with a unit,
 * duplicate keys, texts cut at a UTF-8 boundary, located warnings and errors; and an emitter
 * for the writers (quoting rules, "%.17g" numbers, writing a file).
 */
#ifndef MFTYRE_PROPFILE_H
#define MFTYRE_PROPFILE_H

#include <stddef.h>

#include "mftyre/mftyre.h"

#ifdef __cplusplus
extern "C" {
#endif

/// A piece of text: n bytes from s, not NUL-terminated.
typedef struct mft_span {
    const char *s;
    size_t n;
} mft_span;

/// 1 when a equals the NUL-terminated b, ignoring ASCII case.
MFT_API int mft_span_ieq(mft_span a, const char *b);
/// a without leading and trailing blanks (space, tab, VT, FF).
MFT_API mft_span mft_span_trim(mft_span a);

/// Copies t into out (size > 0) NUL-terminated, cut to size - 1 bytes: 1 when all of it fit.
MFT_API int mft_span_copy(mft_span t, char *out, size_t size);
/// Length of the NUL-terminated text s, at most max (a field filled by hand may lack the NUL).
MFT_API size_t mft_bounded_len(const char *s, size_t max);

/// Longest piece of a value quoted in a message, its length for "%.*s", and the printf
/// arguments of "%.*s%s" that quote a span cut to it ("..." when cut):
/// printf("'%.*s%s'", MFT_SPAN_QUOTE(v)).
#define MFT_PROPFILE_QUOTE_MAX 40
#define MFT_SPAN_QUOTE_LEN(t) (int)((t).n > MFT_PROPFILE_QUOTE_MAX ? MFT_PROPFILE_QUOTE_MAX : (t).n)
#define MFT_SPAN_QUOTE(t)                                                                          \
    MFT_SPAN_QUOTE_LEN(t), (t).s, ((t).n > MFT_PROPFILE_QUOTE_MAX ? "..." : "")

/// What a line is.
typedef enum mft_propfile_kind {
    MFT_PROP_SECTION, /* [NAME]: section = NAME (trimmed) */
    MFT_PROP_KEY,     /* KEY = value: key, value (trimmed, without its quotes), quoted */
    MFT_PROP_TABLE,   /* {...} table header: value = the line without its comment */
    MFT_PROP_ROW      /* a row of numbers: value = the line without its comment */
} mft_propfile_kind;

/// One item of a property file, as the callback gets it.
typedef struct mft_propfile_item {
    mft_propfile_kind kind;
    const char *file; /* name used in messages */
    int line;         /* 1-based */
    mft_span section; /* current section ("" before the first header) */
    mft_span key;
    mft_span value;
    int quoted; /* 1 when the value was a quoted text */
} mft_propfile_item;

/// Called for every non-blank, non-comment line in file order. A status other than MFT_OK
/// stops the reader, which returns it; the callback fills err (may be NULL) itself.
typedef mft_status (*mft_propfile_fn)(void *user, const mft_propfile_item *item, mft_error *err);

/// Reads text (len bytes, need not be NUL-terminated) and calls fn per item. name (may be NULL:
/// "<memory>") is used in messages. Errors of the format itself (MFT_ERR_NOT_TEXT,
/// MFT_ERR_SYNTAX) are reported "name:line: message" in err (may be NULL). Allocates nothing.
MFT_API mft_status mft_propfile_parse(const char *text, size_t len, const char *name,
                                      mft_propfile_fn fn, void *user, mft_error *err);

/// Reads the whole file at path into *text (NUL-terminated, *len bytes without the NUL; release
/// with mft_propfile_free). More than max_bytes is MFT_ERR_IO "larger than N MiB: not a <what>"
/// (what: e.g. "tyre property file"). On failure *text is NULL. err may be NULL.
MFT_API mft_status mft_propfile_read(const char *path, size_t max_bytes, const char *what,
                                     char **text, size_t *len, mft_error *err);
MFT_API void mft_propfile_free(char *text);

/// Receives the text of a file read by mft_propfile_load (len bytes, NUL-terminated; name is
/// the path; valid during the call only) with the reader options and the caller's user.
typedef mft_status (*mft_propfile_text_fn)(const char *text, size_t len, const char *name,
                                           const mft_tir_options *opts, void *user, mft_error *err);
/// Reads the file at path as mft_propfile_read does and, when that succeeds, returns what parse
/// returns for its text. opts (may be NULL) and user are handed to parse. err may be NULL.
MFT_API mft_status mft_propfile_load(const char *path, size_t max_bytes, const char *what,
                                     mft_propfile_text_fn parse, const mft_tir_options *opts,
                                     void *user, mft_error *err);

/* ---- numbers ------------------------------------------------------------------------------- */

/// Longest numeric token (characters); longer ones are MFT_NUMBER_LONG, never cut silently.
#define MFT_PROPFILE_NUMBER_MAX 511

/// Why a value is not a number.
typedef enum mft_number_status {
    MFT_NUMBER_OK,
    MFT_NUMBER_EMPTY,    /* no characters */
    MFT_NUMBER_SYNTAX,   /* not [+-]digits[.digits][(e|E|d|D)[+-]digits] (no hex, inf, nan) */
    MFT_NUMBER_LONG,     /* more than MFT_PROPFILE_NUMBER_MAX characters */
    MFT_NUMBER_OVERFLOW, /* beyond the range of a double (*out is +-inf) */
    MFT_NUMBER_UNDERFLOW /* a non-zero literal that rounds to zero, e.g. 1e-999 (*out is 0) */
} mft_number_status;

/// The decimal number in t (blanks around it are not allowed) times 10^exp10, correctly
/// rounded as strtod would give the text with the exponent shifted (313.5 with exp10 = -3 is the
/// double of 0.3135), whatever the C locale's decimal separator. *out is set unless the status
/// is EMPTY, SYNTAX or LONG.
MFT_API mft_number_status mft_propfile_number(mft_span t, int exp10, double *out);

/// Writes v as "%.17g" with '.' as the decimal separator whatever the locale (round-trips every
/// double through mft_propfile_number). size >= 32 holds every double.
MFT_API void mft_propfile_format_double(double v, char *out, size_t size);

/* ---- units (src/core/units.c) --------------------------------------------------------------- */

/// The base dimensions of a [UNITS] section (keys LENGTH, FORCE, ANGLE, MASS, TIME, PRESSURE).
enum {
    MFT_DIM_LENGTH,
    MFT_DIM_FORCE,
    MFT_DIM_ANGLE,
    MFT_DIM_MASS,
    MFT_DIM_TIME,
    MFT_DIM_PRESSURE,
    MFT_DIM_COUNT
};

/// A conversion to SI as a ratio: value_SI = value_file * mul / div. When the ratio is a power
/// of ten (mm, kN, kPa and their products), exact10 is 1 and the ratio is 10^p10, applied in the
/// decimal exponent so that a file in mm gives the very doubles of its SI twin.
typedef struct mft_unit_factor {
    double mul, div;
    int p10, exact10;
} mft_unit_factor;

/// The units of one file. mft_units_init gives SI; pressure_given = 0 means the pressure unit
/// is FORCE / LENGTH^2 of the file.
typedef struct mft_units {
    mft_unit_factor base[MFT_DIM_COUNT];
    int pressure_given;
} mft_units;

MFT_API void mft_units_init(mft_units *u);
/// Dimension of a [UNITS] key ("LENGTH" ..., any case), or -1.
MFT_API int mft_units_dim(mft_span key);
/// The [UNITS] key of a dimension ("LENGTH"), the SI name the writers use ("meter", "newton",
/// "radian", "kg", "second", "pascal") and the list of known names for messages.
MFT_API const char *mft_units_key(int dim);
MFT_API const char *mft_units_si_name(int dim);
MFT_API const char *mft_units_known(int dim);
/// Sets the unit of dim from its name (case-insensitive: "mm", "kN", "deg", ...): 0 when the
/// name is unknown (u unchanged).
MFT_API int mft_units_set(mft_units *u, int dim, mft_span name);
/// 1 when name is a known unit of dim with factor exactly 1 ("meter", "metres", "m", ...).
MFT_API int mft_units_is_si(int dim, mft_span name);
/// 1 when si_unit is an SI unit the reader knows ("-", "m", "N.m/rad", "kg/m3", ...; the table
/// is at the top of src/core/units.c).
MFT_API int mft_units_known_si(const char *si_unit);
/// The factor that converts a value of SI unit si_unit from the file's units u: 0 when si_unit
/// is not known. "-" gives the factor 1.
MFT_API int mft_units_factor(const mft_units *u, const char *si_unit, mft_unit_factor *f);
/// The number in t converted with f to SI (mft_propfile_number with the factor applied).
/// OVERFLOW or UNDERFLOW also when the conversion leaves the range of a double.
MFT_API mft_number_status mft_units_convert(const mft_unit_factor *f, mft_span t, double *out);

/* ---- keyed readers and writers (propfile.c) ------------------------------------------------ */

/* What a reader of KEY = value files on top of mft_propfile_parse needs whatever its key table:
 * the .tir reader (lenient: it must accept what other tools write) and the vehicle reader
 * (strict: the file is ours) both use it. The reader's callback calls mft_keyed_item first. */

/// The state of a keyed reader. Fill with mft_keyed_init; the fields are read by its user.
typedef struct mft_keyed_reader {
    const char *name;    /* file name used in messages */
    mft_warn_fn warn;    /* may be NULL: no warnings */
    void *warn_user;     /* passed to warn */
    mft_error *err;      /* may be NULL */
    const char *strict;  /* NULL: lenient (a key given twice warns, the later value is used, a
                            long text is cut); else what must be unambiguous ("a vehicle file"):
                            a key given twice and a long text are MFT_ERR_VALUE */
    int line;            /* line of the current item (1-based; 0 = no place) */
    mft_span section;    /* current section ("" before the first header) */
    int in_units;        /* the current section is [UNITS] */
    mft_units units;     /* the file's units so far (SI until [UNITS] says otherwise) */
    int first_unit_line; /* line of the first value with a unit (0 = none yet) */
    const char *first_unit_key; /* its key, for the message of a [UNITS] key after it */
} mft_keyed_reader;

/// Starts a reader of file name (used in messages as given) with opts' warning callback (opts
/// may be NULL) and err (may be NULL); strict as in mft_keyed_reader. SI units, no section.
MFT_API void mft_keyed_init(mft_keyed_reader *r, const char *name, const mft_tir_options *opts,
                            mft_error *err, const char *strict);
/// Takes the line of item and, for a section header, the section (and whether it is [UNITS]).
MFT_API void mft_keyed_item(mft_keyed_reader *r, const mft_propfile_item *item);
/// Delivers a warning "name:line: message" (nothing when there is no callback).
MFT_API void mft_keyed_warn(const mft_keyed_reader *r, int line, const char *fmt, ...)
    MFT_PRINTF(3, 4);
/// Fills r->err with code, "name:line" and the message; returns code.
MFT_API mft_status mft_keyed_fail(const mft_keyed_reader *r, mft_status code, int line,
                                  const char *fmt, ...) MFT_PRINTF(4, 5);
/// Notes that key is given at r->line; *seen_line is the line of its last occurrence (0 = not
/// yet). A second occurrence warns (lenient) or is MFT_ERR_VALUE (strict).
MFT_API mft_status mft_keyed_seen(mft_keyed_reader *r, int *seen_line, const char *key);
/// Notes that a value with a unit (key) was taken at r->line: [UNITS] keys after it are errors.
MFT_API void mft_keyed_unit_used(mft_keyed_reader *r, const char *key);
/// A [UNITS] key of dimension dim (key as written) with unit name value: MFT_ERR_UNIT when a
/// value with a unit came before or the unit is unknown; else the key is noted (mft_keyed_seen
/// with seen_line) and r->units takes the unit. The caller stores the text.
MFT_API mft_status mft_keyed_unit(mft_keyed_reader *r, int dim, mft_span key, mft_span value,
                                  int *seen_line);
/// Stores the text v of key in field (size bytes with the NUL). Longer than size - 1: lenient,
/// cut at a UTF-8 character boundary (trailing blanks dropped) with a warning; strict,
/// MFT_ERR_VALUE and field unchanged.
MFT_API mft_status mft_keyed_text(mft_keyed_reader *r, char *field, size_t size, const char *key,
                                  mft_span v);
/// The message of a value of key that is no number for the reasons every reader words alike:
/// quoted text, MFT_NUMBER_EMPTY, MFT_NUMBER_LONG, MFT_NUMBER_SYNTAX. Returns 0 (out untouched)
/// for the other statuses, whose words depend on the reader's conversion.
MFT_API int mft_keyed_number_message(mft_number_status ns, int quoted, const char *key, mft_span v,
                                     char *out, size_t size);

/// The distinct sections of a key table of nrows rows (section(row) names the section of a
/// row) in the order the table first names them, into out (room for nrows): how many. The
/// writers and the messages that list sections use this order.
MFT_API int mft_table_sections(const char *(*section)(int row), int nrows, const char **out);
/// A writer into a caller's buffer: len counts every byte asked for, also beyond size (buf may
/// be NULL with size 0 to measure); the text is NUL-terminated when len < size.
typedef struct mft_emitter {
    char *buf;
    size_t size, len;
} mft_emitter;

/// Appends printf-style text.
MFT_API void mft_emit(mft_emitter *em, const char *fmt, ...) MFT_PRINTF(2, 3);
/// Appends the first line of a file the library writes: "$ <what> written by mftyre X.Y.Z:
/// <says>".
MFT_API void mft_emit_banner(mft_emitter *em, const char *what, const char *says);
/// Appends "KEY = 'text'" (key left-aligned in key_width columns; n bytes of s; quoted with '
/// or, when the text has one, "), no line end. MFT_ERR_VALUE (err may be NULL) when the text
/// has both quote characters or a line break: it could not be read back.
MFT_API mft_status mft_emit_text(mft_emitter *em, int key_width, const char *key, const char *s,
                                 size_t n, mft_error *err);
/// Appends "KEY = number" (mft_propfile_format_double, "%.17g": it reads back bit for bit,
/// left-aligned in value_width columns, 0 = none), no line end. MFT_ERR_VALUE (err may be NULL)
/// when v is not finite.
MFT_API mft_status mft_emit_number(mft_emitter *em, int key_width, const char *key, double v,
                                   int value_width, mft_error *err);
/// Emits a whole file from data (a writer's formatter); the same data must give the same text.
typedef mft_status (*mft_emit_fn)(const void *data, mft_emitter *em, mft_error *err);
/// Writes what fn emits into a new file at path: fn is called once to measure and once to
/// write. fn's own errors come back with err->file = path; else MFT_ERR_NOMEM or MFT_ERR_IO
/// ("cannot create: ...", "cannot write: ..."). err may be NULL.
MFT_API mft_status mft_emit_file(const char *path, mft_emit_fn fn, const void *data,
                                 mft_error *err);

#ifdef __cplusplus
}
#endif

#endif /* MFTYRE_PROPFILE_H */
