/* tir.c: the reader and writer of TNO tyre property files (.tir).
 *
 * One parser for files and memory: mft_tir_load reads the file and hands the bytes to the same
 * code as mft_tir_parse. The parser works on spans of the caller's text (no copy of the text,
 * no line buffer, so no line length limit) and keeps its bookkeeping in one struct on the stack:
 * parsing allocates nothing. Every line is one of
 *   - blank,
 *   - a comment: first non-blank character `$` or `!` (this covers `![CONTACT_COEFFICIENTS]`,
 *     a section header that was commented out),
 *   - a section header `[NAME]` (an optional comment may follow),
 *   - a table header `{radial width}` or a row of numbers ([SHAPE], [BOTTOMING_CURVE]): skipped,
 *   - `KEY = value` with an optional trailing `$` or `!` comment; the value is a number, a word,
 *     or a quoted string ('...' or "...") in which `$` and `!` are ordinary characters.
 * Anything else is MFT_ERR_SYNTAX at its line. Lines end at LF, CRLF or a lone CR; the last line
 * needs no terminator; a UTF-8 byte order mark is skipped.
 *
 * Units. [UNITS] gives the file's LENGTH, FORCE, ANGLE, MASS, TIME and (optionally) PRESSURE.
 * Each numeric key has its SI unit in params.def; at load a value is converted with the factor
 * that unit has in the file's units (N/m with FORCE = kN and LENGTH = mm: 1e6). The factor is
 * kept as a ratio mul/div of the base factors and applied as value * mul / div, so that the
 * usual decimal conversions (mm: / 1000, kN: * 1000) are correctly rounded and a file in mm
 * gives the very doubles its SI twin gives.
 * The Magic Formula coefficients (unit "-" in the table: PCX1, PKY1, QSZ..., the scaling
 * factors) are NOT converted. By TNO's convention they are dimensionless: the formulas feed
 * them load ratios (Fz/Fz0'), pressure ratios (dpi), slips and angles in radians, so their
 * numbers do not depend on the file's [UNITS] (TNO's own tools write the same PKY1 whether a
 * file is in metres or millimetres). Only keys with a physical unit (FNOMIN, UNLOADED_RADIUS,
 * VERTICAL_STIFFNESS, INFLPRES, ALPMIN, LONGVL, IXX, ...) are scaled.
 * [UNITS] must come before the first value with a unit; a unit key after one is an error
 * (MFT_ERR_UNIT), because it is not clear which values it was meant for.
 * The text keys LENGTH ... PRESSURE keep the file's unit names (what the file was in); the
 * numbers in mft_params are SI whatever they say. The writer therefore writes SI names.
 *
 * Bad numbers (`FNOMIN = abc`, `1e999`, `nan`, a quoted text) are recorded with their line and
 * judged after the whole file is read, once FITTYP (which may come anywhere) gives the model:
 * MFT_ERR_VALUE when the model uses the key, otherwise a warning and the key keeps MFeval's
 * default (HoosierR20.tir has `MASS = kg` in [INERTIA]; no model reads MASS).
 *
 * Numbers are read with strtod and written with "%.17g" (which round-trips every double), both
 * made independent of the C locale's decimal separator: a program that runs under a German
 * locale still reads and writes `0.3135`.
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mftyre/mftyre.h"
#include "core_internal.h"

/* ---- limits ---------------------------------------------------------------------------------- */

/* Largest file mft_tir_load reads: real .tir files are 10-30 kB; this only stops a mistaken
 * path (a disk image, /dev/zero) from being read into memory. */
#define TIR_MAX_FILE_BYTES ((size_t)64 << 20)
/* Longest numeric token: plenty for any decimal double with padding zeros; longer tokens are a
 * bad value with a message that says so (never cut silently). */
#define TIR_NUMBER_MAX 512
/* Longest key name compared with the table (the longest key in params.def has 22 characters);
 * longer names cannot be table keys and are reported as unknown. */
#define TIR_KEY_MAX 64
/* A text with more than one control byte (other than TAB, LF, CR, VT, FF) in this many bytes
 * is taken as binary. Real .tir files have none. */
#define TIR_BINARY_ONE_IN 32
/* Longest piece of a value quoted in a message. */
#define TIR_QUOTE_MAX 40
/* Name used in messages when mft_tir_parse gets none. */
#define TIR_MEMORY_NAME "<memory>"

static const double tir_pi = 3.14159265358979323846;
/* Exact by definition: international inch and foot (1959), avoirdupois pound (0.45359237 kg)
 * and standard gravity (9.80665 m/s2, CGPM 1901). */
#define TIR_INCH 0.0254
#define TIR_FOOT 0.3048
#define TIR_LBM 0.45359237
#define TIR_G0 9.80665
#define TIR_LBF (TIR_LBM * TIR_G0)
#define TIR_PSI (TIR_LBF / (TIR_INCH * TIR_INCH))

/* ---- units ----------------------------------------------------------------------------------- */

enum { DIM_LENGTH, DIM_FORCE, DIM_ANGLE, DIM_MASS, DIM_TIME, DIM_PRESSURE, DIM_COUNT };

/// A unit as a ratio: value_SI = value_file * mul / div. When the ratio is a power of ten
/// (mm, kN, kPa and their products), p10 holds it (10^p10) and exact10 is 1.
typedef struct unit_factor {
    double mul, div;
    int p10, exact10;
} unit_factor;

/* Largest power of ten a double holds exactly (10^22 = 2^22 * 5^22 and 5^22 < 2^53). */
#define TIR_EXACT_POW10_MAX 22

/* k when x is exactly 10^k with 0 <= k <= TIR_EXACT_POW10_MAX, else -1. */
static int exact_pow10(double x)
{
    double p = 1;
    for (int k = 0; k <= TIR_EXACT_POW10_MAX; ++k, p *= 10)
        if (x == p)
            return k;
    return -1;
}

/* Names of the file units the reader knows, compared case-insensitively. */
static const struct unit_name {
    const char *name;
    int dim;
    double mul, div;
} unit_names[] = {
    {"meter", DIM_LENGTH, 1, 1},
    {"meters", DIM_LENGTH, 1, 1},
    {"metre", DIM_LENGTH, 1, 1},
    {"metres", DIM_LENGTH, 1, 1},
    {"m", DIM_LENGTH, 1, 1},
    {"millimeter", DIM_LENGTH, 1, 1000},
    {"millimeters", DIM_LENGTH, 1, 1000},
    {"millimetre", DIM_LENGTH, 1, 1000},
    {"millimetres", DIM_LENGTH, 1, 1000},
    {"mm", DIM_LENGTH, 1, 1000},
    {"centimeter", DIM_LENGTH, 1, 100},
    {"centimeters", DIM_LENGTH, 1, 100},
    {"centimetre", DIM_LENGTH, 1, 100},
    {"centimetres", DIM_LENGTH, 1, 100},
    {"cm", DIM_LENGTH, 1, 100},
    {"kilometer", DIM_LENGTH, 1000, 1},
    {"kilometers", DIM_LENGTH, 1000, 1},
    {"kilometre", DIM_LENGTH, 1000, 1},
    {"kilometres", DIM_LENGTH, 1000, 1},
    {"km", DIM_LENGTH, 1000, 1},
    {"inch", DIM_LENGTH, TIR_INCH, 1},
    {"inches", DIM_LENGTH, TIR_INCH, 1},
    {"in", DIM_LENGTH, TIR_INCH, 1},
    {"foot", DIM_LENGTH, TIR_FOOT, 1},
    {"feet", DIM_LENGTH, TIR_FOOT, 1},
    {"ft", DIM_LENGTH, TIR_FOOT, 1},
    {"newton", DIM_FORCE, 1, 1},
    {"newtons", DIM_FORCE, 1, 1},
    {"n", DIM_FORCE, 1, 1},
    {"kilonewton", DIM_FORCE, 1000, 1},
    {"kilonewtons", DIM_FORCE, 1000, 1},
    {"kn", DIM_FORCE, 1000, 1},
    {"pound_force", DIM_FORCE, TIR_LBF, 1},
    {"pound-force", DIM_FORCE, TIR_LBF, 1},
    {"poundforce", DIM_FORCE, TIR_LBF, 1},
    {"lbf", DIM_FORCE, TIR_LBF, 1},
    {"kilogram_force", DIM_FORCE, TIR_G0, 1},
    {"kgf", DIM_FORCE, TIR_G0, 1},
    {"radian", DIM_ANGLE, 1, 1},
    {"radians", DIM_ANGLE, 1, 1},
    {"rad", DIM_ANGLE, 1, 1},
    {"degree", DIM_ANGLE, tir_pi, 180},
    {"degrees", DIM_ANGLE, tir_pi, 180},
    {"deg", DIM_ANGLE, tir_pi, 180},
    {"kg", DIM_MASS, 1, 1},
    {"kilogram", DIM_MASS, 1, 1},
    {"kilograms", DIM_MASS, 1, 1},
    {"gram", DIM_MASS, 1, 1000},
    {"grams", DIM_MASS, 1, 1000},
    {"g", DIM_MASS, 1, 1000},
    {"tonne", DIM_MASS, 1000, 1},
    {"tonnes", DIM_MASS, 1000, 1},
    {"pound_mass", DIM_MASS, TIR_LBM, 1},
    {"pound-mass", DIM_MASS, TIR_LBM, 1},
    {"lbm", DIM_MASS, TIR_LBM, 1},
    {"second", DIM_TIME, 1, 1},
    {"seconds", DIM_TIME, 1, 1},
    {"sec", DIM_TIME, 1, 1},
    {"s", DIM_TIME, 1, 1},
    {"millisecond", DIM_TIME, 1, 1000},
    {"milliseconds", DIM_TIME, 1, 1000},
    {"ms", DIM_TIME, 1, 1000},
    {"minute", DIM_TIME, 60, 1},
    {"minutes", DIM_TIME, 60, 1},
    {"min", DIM_TIME, 60, 1},
    {"hour", DIM_TIME, 3600, 1},
    {"hours", DIM_TIME, 3600, 1},
    {"h", DIM_TIME, 3600, 1},
    {"hr", DIM_TIME, 3600, 1},
    {"pascal", DIM_PRESSURE, 1, 1},
    {"pascals", DIM_PRESSURE, 1, 1},
    {"pa", DIM_PRESSURE, 1, 1},
    {"kilopascal", DIM_PRESSURE, 1000, 1},
    {"kilopascals", DIM_PRESSURE, 1000, 1},
    {"kpa", DIM_PRESSURE, 1000, 1},
    {"megapascal", DIM_PRESSURE, 1e6, 1},
    {"megapascals", DIM_PRESSURE, 1e6, 1},
    {"mpa", DIM_PRESSURE, 1e6, 1},
    {"bar", DIM_PRESSURE, 1e5, 1},
    {"psi", DIM_PRESSURE, TIR_PSI, 1},
};

/* Per dimension: the [UNITS] key, the name the writer uses, and what a message lists. */
static const struct dim_info {
    int str_id; /* MFT_S_LENGTH ... */
    const char *si_name;
    const char *known;
} dims[DIM_COUNT] = {
    {MFT_S_LENGTH, "meter", "meter, mm, cm, km, inch, foot"},
    {MFT_S_FORCE, "newton", "newton, kN, lbf, kgf"},
    {MFT_S_ANGLE, "radian", "radian(s), deg/degree(s)"},
    {MFT_S_MASS, "kg", "kg, gram, tonne, lbm"},
    {MFT_S_TIME, "second", "second, millisecond, minute, hour"},
    {MFT_S_PRESSURE, "pascal", "pascal, kPa, MPa, bar, psi"},
};

/* The SI units of params.def as powers of the base dimensions (L F A M T P). */
static const struct si_unit {
    const char *unit;
    signed char e[DIM_COUNT];
} si_units[] = {
    {"-", {0, 0, 0, 0, 0, 0}},        {"m", {1, 0, 0, 0, 0, 0}},     {"N", {0, 1, 0, 0, 0, 0}},
    {"rad", {0, 0, 1, 0, 0, 0}},      {"Pa", {0, 0, 0, 0, 0, 1}},    {"N/m", {-1, 1, 0, 0, 0, 0}},
    {"N.s/m", {-1, 1, 0, 0, 1, 0}},   {"kg", {0, 0, 0, 1, 0, 0}},    {"kg.m2", {2, 0, 0, 1, 0, 0}},
    {"m/s", {1, 0, 0, 0, -1, 0}},     {"m/s2", {1, 0, 0, 0, -2, 0}}, {"Hz", {0, 0, 0, 0, -1, 0}},
    {"N.m/rad", {1, 1, -1, 0, 0, 0}}, {"s", {0, 0, 0, 0, 1, 0}},
};

/* Sections that hold tables of numbers rather than keys. */
static const char *const table_sections[] = {"SHAPE", "BOTTOMING_CURVE"};

/* ---- small text helpers ---------------------------------------------------------------------- */

typedef struct span {
    const char *s;
    size_t n;
} span;

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

static span trim(span t)
{
    while (t.n && is_blank(t.s[0])) {
        ++t.s;
        --t.n;
    }
    while (t.n && is_blank(t.s[t.n - 1]))
        --t.n;
    return t;
}

static int span_ieq(span a, const char *b)
{
    size_t i = 0;
    for (; i < a.n && b[i]; ++i)
        if (toupper((unsigned char)a.s[i]) != toupper((unsigned char)b[i]))
            return 0;
    return i == a.n && b[i] == '\0';
}

/* Length of a NUL-terminated field of at most max bytes (fields set by hand may lack the NUL). */
static size_t bounded_len(const char *s, size_t max)
{
    size_t n = 0;
    while (n < max && s[n])
        ++n;
    return n;
}

/* Length of the piece of t quoted in a message, and whether it was shortened. */
static int quote_len(span t)
{
    return (int)(t.n > TIR_QUOTE_MAX ? TIR_QUOTE_MAX : t.n);
}

static const char *quote_more(span t)
{
    return t.n > TIR_QUOTE_MAX ? "..." : "";
}

/* Checks the grammar of a decimal number: sign, digits with an optional point, an optional
 * exponent introduced by e, E, or Fortran's d, D. No hex, inf or nan (strtod would take them). */
static int is_number(span t)
{
    size_t i = 0, digits = 0;
    if (i < t.n && (t.s[i] == '+' || t.s[i] == '-'))
        ++i;
    while (i < t.n && isdigit((unsigned char)t.s[i])) {
        ++i;
        ++digits;
    }
    if (i < t.n && t.s[i] == '.') {
        ++i;
        while (i < t.n && isdigit((unsigned char)t.s[i])) {
            ++i;
            ++digits;
        }
    }
    if (digits == 0)
        return 0;
    if (i < t.n && (t.s[i] == 'e' || t.s[i] == 'E' || t.s[i] == 'd' || t.s[i] == 'D')) {
        ++i;
        if (i < t.n && (t.s[i] == '+' || t.s[i] == '-'))
            ++i;
        size_t exp_digits = 0;
        while (i < t.n && isdigit((unsigned char)t.s[i])) {
            ++i;
            ++exp_digits;
        }
        if (exp_digits == 0)
            return 0;
    }
    return i == t.n;
}

/* Bound of the exponent kept when a number is rescaled by a power of ten: far beyond the range
 * of a double, so clamping it never changes the result (0 or an overflow either way). */
#define TIR_EXPONENT_CLAMP 100000

/* strtod of a token that passed is_number (shorter than TIR_NUMBER_MAX), times 10^shift, whatever
 * the C locale's decimal separator is. The shift goes into the decimal exponent, so that a value
 * in mm or kN becomes the correctly rounded SI double (313.5 mm -> exactly the double of 0.3135),
 * the same as the SI file's text would give. */
static double to_double(span t, int shift)
{
    char buf[TIR_NUMBER_MAX + 32];
    const struct lconv *lc = localeconv();
    const char *dp = (lc && lc->decimal_point && lc->decimal_point[0]) ? lc->decimal_point : ".";
    size_t dpn = strlen(dp), k = 0, i = 0;
    if (dpn > 8) { /* no real locale has such a separator; keep the buffer bound */
        dp = ".";
        dpn = 1;
    }
    for (; i < t.n; ++i) {
        char c = t.s[i];
        if (c == 'e' || c == 'E' || c == 'd' || c == 'D')
            break;
        if (c == '.') {
            memcpy(buf + k, dp, dpn);
            k += dpn;
        } else {
            buf[k++] = c;
        }
    }
    long exponent = 0;
    if (i < t.n) { /* exponent: is_number guarantees [+-]digits */
        int negative = 0;
        ++i;
        if (t.s[i] == '+' || t.s[i] == '-')
            negative = t.s[i++] == '-';
        for (; i < t.n; ++i)
            if (exponent < TIR_EXPONENT_CLAMP)
                exponent = exponent * 10 + (t.s[i] - '0');
        if (negative)
            exponent = -exponent;
    }
    exponent += shift;
    snprintf(buf + k, sizeof buf - k, "e%ld", exponent);
    return strtod(buf, NULL);
}

/* "%.17g" with '.' as the decimal separator whatever the locale. */
static void format_double(double v, char *out, size_t size)
{
    char tmp[64];
    snprintf(tmp, sizeof tmp, "%.17g", v);
    const struct lconv *lc = localeconv();
    const char *dp = (lc && lc->decimal_point && lc->decimal_point[0]) ? lc->decimal_point : ".";
    size_t dpn = strlen(dp), k = 0;
    for (size_t i = 0; tmp[i] && k + 1 < size;) {
        if (dpn && strncmp(tmp + i, dp, dpn) == 0) {
            out[k++] = '.';
            i += dpn;
        } else {
            out[k++] = tmp[i++];
        }
    }
    out[k] = '\0';
}

static const struct unit_name *find_unit(int dim, span name)
{
    for (size_t i = 0; i < sizeof unit_names / sizeof unit_names[0]; ++i)
        if (unit_names[i].dim == dim && span_ieq(name, unit_names[i].name))
            return &unit_names[i];
    return NULL;
}

static const struct si_unit *find_si_unit(const char *unit)
{
    for (size_t i = 0; i < sizeof si_units / sizeof si_units[0]; ++i)
        if (strcmp(si_units[i].unit, unit) == 0)
            return &si_units[i];
    return NULL;
}

static int dim_of_unit_key(span key)
{
    for (int d = 0; d < DIM_COUNT; ++d)
        if (span_ieq(key, mft_param_str_info_get(dims[d].str_id)->name))
            return d;
    return -1;
}

static int is_table_section(span name)
{
    for (size_t i = 0; i < sizeof table_sections / sizeof table_sections[0]; ++i)
        if (span_ieq(name, table_sections[i]))
            return 1;
    return 0;
}

static int is_known_section(span name)
{
    if (is_table_section(name))
        return 1;
    for (int i = 0; i < MFT_PARAM_STR_COUNT; ++i)
        if (span_ieq(name, mft_param_str_info_get(i)->section))
            return 1;
    for (int i = 0; i < MFT_PARAM_COUNT; ++i)
        if (span_ieq(name, mft_param_info_get(i)->section))
            return 1;
    return 0;
}

/* ---- the parser ------------------------------------------------------------------------------ */

/* Why a number was refused. */
enum bad_kind { BAD_NONE, BAD_EMPTY, BAD_TEXT, BAD_NOT_NUMBER, BAD_LONG, BAD_RANGE, BAD_CONVERTED };

typedef struct tir_parser {
    const char *name;
    const mft_tir_options *opts;
    mft_params *p;
    mft_error *err;
    int line;
    /* current section */
    span section;
    int in_units, section_known, section_table, section_row_warned;
    /* units of the file */
    unit_factor base[DIM_COUNT];
    int pressure_given;
    int first_dim_line, first_dim_id; /* first value with a unit (0 = none yet) */
    /* per key: line of its last occurrence (0 = not seen) */
    int seen[MFT_PARAM_COUNT];
    int seen_str[MFT_PARAM_STR_COUNT];
    /* per numeric key: the last occurrence's value when it was refused */
    int bad_line[MFT_PARAM_COUNT];
    unsigned char bad_kind[MFT_PARAM_COUNT];
    span bad_value[MFT_PARAM_COUNT];
} tir_parser;

static void warnf(tir_parser *ps, int line, const char *fmt, ...) MFT_PRINTF(3, 4);
static void warnf(tir_parser *ps, int line, const char *fmt, ...)
{
    if (!ps->opts || !ps->opts->warn)
        return;
    char msg[384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    ps->opts->warn(ps->opts->warn_user, ps->name, line, msg);
}

static mft_status fail(tir_parser *ps, mft_status code, int line, const char *fmt, ...)
    MFT_PRINTF(4, 5);
static mft_status fail(tir_parser *ps, mft_status code, int line, const char *fmt, ...)
{
    if (ps->err) {
        char msg[sizeof ps->err->message];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, sizeof msg, fmt, ap);
        va_end(ap);
        mft_set_error(ps->err, code, ps->name, line, "%s", msg);
    }
    return code;
}

/* Factor that converts a value of SI unit `unit` from the file's units to SI. */
static int unit_factor_of(const tir_parser *ps, const char *unit, unit_factor *f)
{
    const struct si_unit *u = find_si_unit(unit);
    if (!u)
        return 0;
    int e[DIM_COUNT];
    for (int d = 0; d < DIM_COUNT; ++d)
        e[d] = u->e[d];
    if (!ps->pressure_given && e[DIM_PRESSURE]) {
        /* No PRESSURE key: the pressure unit is FORCE / LENGTH^2 of the file. */
        e[DIM_FORCE] += e[DIM_PRESSURE];
        e[DIM_LENGTH] -= 2 * e[DIM_PRESSURE];
        e[DIM_PRESSURE] = 0;
    }
    f->mul = 1;
    f->div = 1;
    f->p10 = 0;
    f->exact10 = 1;
    for (int d = 0; d < DIM_COUNT; ++d) {
        if (!e[d])
            continue;
        const unit_factor *b = &ps->base[d];
        for (int k = 0; k < e[d]; ++k) {
            f->mul *= b->mul;
            f->div *= b->div;
        }
        for (int k = 0; k < -e[d]; ++k) {
            f->mul *= b->div;
            f->div *= b->mul;
        }
        f->exact10 = f->exact10 && b->exact10;
        f->p10 += e[d] * b->p10;
    }
    return 1;
}

/* Stores a text value, cut to MFT_STR_MAX - 1 bytes (at a UTF-8 character boundary). */
static void store_text(tir_parser *ps, char *field, const char *key, span v)
{
    size_t n = v.n;
    if (n > MFT_STR_MAX - 1) {
        n = MFT_STR_MAX - 1;
        while (n > 0 && ((unsigned char)v.s[n] & 0xC0) == 0x80)
            --n;
        while (n > 0 && is_blank(v.s[n - 1])) /* stored texts are trimmed, cut ones too */
            --n;
        warnf(ps, ps->line, "%s: text of %zu bytes cut to %zu (longest kept: %d)", key, v.n, n,
              MFT_STR_MAX - 1);
    }
    memcpy(field, v.s, n);
    field[n] = '\0';
}

static void note_duplicate(tir_parser *ps, int *seen_line, const char *key)
{
    if (*seen_line)
        warnf(ps, ps->line, "%s given twice (lines %d and %d): the value of line %d is used", key,
              *seen_line, ps->line, ps->line);
    *seen_line = ps->line;
}

static mft_status set_unit(tir_parser *ps, int dim, span key, span value)
{
    int sid = dims[dim].str_id;
    const char *kname = mft_param_str_info_get(sid)->name;
    if (ps->first_dim_line)
        return fail(ps, MFT_ERR_UNIT, ps->line,
                    "%s in [UNITS] comes after a value it would apply to (%s at line %d): "
                    "[UNITS] must come before the values",
                    kname, mft_param_info_get(ps->first_dim_id)->name, ps->first_dim_line);
    const struct unit_name *u = find_unit(dim, value);
    if (!u)
        return fail(ps, MFT_ERR_UNIT, ps->line, "unknown unit of %.*s: '%.*s%s' (known: %s)",
                    (int)key.n, key.s, quote_len(value), value.s, quote_more(value),
                    dims[dim].known);
    note_duplicate(ps, &ps->seen_str[sid], kname);
    store_text(ps, mft_param_str_ptr(ps->p, sid), kname, value);
    ps->p->given_str[sid] = 1;
    unit_factor *b = &ps->base[dim];
    b->mul = u->mul;
    b->div = u->div;
    int pm = exact_pow10(u->mul), pd = exact_pow10(u->div);
    b->exact10 = pm >= 0 && pd >= 0;
    b->p10 = b->exact10 ? pm - pd : 0;
    if (dim == DIM_PRESSURE)
        ps->pressure_given = 1;
    return MFT_OK;
}

static mft_status set_number(tir_parser *ps, int id, span value, int quoted)
{
    const mft_param_info *info = mft_param_info_get(id);
    const char *kname = id == MFT_P_MASS1 ? "MASS" : info->name;
    note_duplicate(ps, &ps->seen[id], kname);
    unit_factor f = {1, 1, 0, 1};
    int has_unit = strcmp(info->unit, "-") != 0;
    if (has_unit && !unit_factor_of(ps, info->unit, &f))
        return fail(ps, MFT_ERR_UNIT, ps->line,
                    "%s: unit '%s' of params.def is not known to the reader", kname, info->unit);
    enum bad_kind bad = BAD_NONE;
    double v = 0;
    if (quoted)
        bad = BAD_TEXT;
    else if (value.n == 0)
        bad = BAD_EMPTY;
    else if (value.n >= TIR_NUMBER_MAX)
        bad = BAD_LONG;
    else if (!is_number(value))
        bad = BAD_NOT_NUMBER;
    else if (!isfinite(to_double(value, 0)))
        bad = BAD_RANGE;
    else {
        v = f.exact10 ? to_double(value, f.p10) : to_double(value, 0) * f.mul / f.div;
        if (!isfinite(v))
            bad = BAD_CONVERTED;
        else if (has_unit && !ps->first_dim_line) {
            ps->first_dim_line = ps->line;
            ps->first_dim_id = id;
        }
    }
    double *field = mft_param_ptr(ps->p, id);
    if (bad != BAD_NONE) {
        *field = info->def;
        ps->p->given[id] = 0;
        ps->bad_line[id] = ps->line;
        ps->bad_kind[id] = (unsigned char)bad;
        ps->bad_value[id] = value;
        return MFT_OK;
    }
    *field = v;
    ps->p->given[id] = 1;
    ps->bad_line[id] = 0;
    return MFT_OK;
}

static mft_status parse_section(tir_parser *ps, span l)
{
    size_t close = 1;
    while (close < l.n && l.s[close] != ']')
        ++close;
    if (close == l.n)
        return fail(ps, MFT_ERR_SYNTAX, ps->line, "section header '%.*s%s' has no closing ']'",
                    quote_len(l), l.s, quote_more(l));
    span name = trim((span){l.s + 1, close - 1});
    if (name.n == 0)
        return fail(ps, MFT_ERR_SYNTAX, ps->line, "empty section name '[]'");
    for (size_t i = 0; i < name.n; ++i)
        if (name.s[i] == '[')
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "'[' inside the section name '%.*s%s'",
                        quote_len(name), name.s, quote_more(name));
    span rest = trim((span){l.s + close + 1, l.n - close - 1});
    if (rest.n && rest.s[0] != '$' && rest.s[0] != '!')
        return fail(ps, MFT_ERR_SYNTAX, ps->line, "text '%.*s%s' after the section header [%.*s]",
                    quote_len(rest), rest.s, quote_more(rest), quote_len(name), name.s);
    ps->section = name;
    ps->in_units = span_ieq(name, "UNITS");
    ps->section_table = is_table_section(name);
    ps->section_known = is_known_section(name);
    ps->section_row_warned = 0;
    if (!ps->section_known)
        warnf(ps, ps->line,
              "unknown section [%.*s%s]: its keys are ignored unless they are "
              "Magic Formula keys",
              quote_len(name), name.s, quote_more(name));
    return MFT_OK;
}

static int is_key_char(char c)
{
    return isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.';
}

static mft_status parse_assignment(tir_parser *ps, span l, size_t eq)
{
    span key = trim((span){l.s, eq});
    if (key.n == 0)
        return fail(ps, MFT_ERR_SYNTAX, ps->line, "'=' without a key name before it");
    int key_ok = isalpha((unsigned char)key.s[0]) || key.s[0] == '_';
    for (size_t i = 0; key_ok && i < key.n; ++i)
        key_ok = is_key_char(key.s[i]);
    if (!key_ok)
        return fail(ps, MFT_ERR_SYNTAX, ps->line,
                    "'%.*s%s' is not a key name (a letter or '_', then "
                    "letters, digits, '_', '-', '.')",
                    quote_len(key), key.s, quote_more(key));

    /* The value: a quoted string, or everything up to a comment. */
    span rest = trim((span){l.s + eq + 1, l.n - eq - 1});
    span value;
    int quoted = 0;
    if (rest.n && (rest.s[0] == '\'' || rest.s[0] == '"')) {
        char q = rest.s[0];
        size_t close = 1;
        while (close < rest.n && rest.s[close] != q)
            ++close;
        if (close == rest.n)
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "%.*s: unterminated quote (no closing %c)",
                        quote_len(key), key.s, q);
        value = trim((span){rest.s + 1, close - 1});
        span after = trim((span){rest.s + close + 1, rest.n - close - 1});
        if (after.n && after.s[0] != '$' && after.s[0] != '!')
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "%.*s: text '%.*s%s' after the closing quote",
                        quote_len(key), key.s, quote_len(after), after.s, quote_more(after));
        quoted = 1;
    } else {
        size_t end = 0;
        while (end < rest.n && rest.s[end] != '$' && rest.s[end] != '!')
            ++end;
        value = trim((span){rest.s, end});
        for (size_t i = 0; i < value.n; ++i)
            if (value.s[i] == '\'' || value.s[i] == '"')
                return fail(ps, MFT_ERR_SYNTAX, ps->line,
                            "%.*s: stray quote in the value '%.*s%s' (a text value must be quoted "
                            "as a whole)",
                            quote_len(key), key.s, quote_len(value), value.s, quote_more(value));
    }

    char kbuf[TIR_KEY_MAX];
    int key_fits = key.n < sizeof kbuf;
    size_t kn = key_fits ? key.n : sizeof kbuf - 1;
    memcpy(kbuf, key.s, kn);
    kbuf[kn] = '\0';

    int dim = dim_of_unit_key(key);
    if (dim >= 0 && ps->in_units)
        return set_unit(ps, dim, key, value);
    if (span_ieq(key, "MASS")) /* MASS outside [UNITS] is the tyre mass (MASS1) */
        return set_number(ps, MFT_P_MASS1, value, quoted);
    if (dim >= 0) {
        warnf(ps, ps->line, "%s outside [UNITS] is ignored", kbuf);
        return MFT_OK;
    }
    int id = key_fits ? mft_param_find(kbuf) : -1;
    if (id >= 0)
        return set_number(ps, id, value, quoted);
    int sid = key_fits ? mft_param_str_find(kbuf) : -1;
    if (sid >= 0) {
        note_duplicate(ps, &ps->seen_str[sid], mft_param_str_info_get(sid)->name);
        store_text(ps, mft_param_str_ptr(ps->p, sid), mft_param_str_info_get(sid)->name, value);
        ps->p->given_str[sid] = 1;
        return MFT_OK;
    }
    if (ps->section.n == 0)
        warnf(ps, ps->line, "unknown key %s%s (before any section) ignored", kbuf,
              key_fits ? "" : "...");
    else if (ps->section_known)
        warnf(ps, ps->line, "unknown key %s%s in [%.*s] ignored", kbuf, key_fits ? "" : "...",
              quote_len(ps->section), ps->section.s);
    return MFT_OK;
}

/* A table row: numbers separated by blanks or commas. */
static int is_number_row(span t)
{
    size_t i = 0, count = 0;
    while (i < t.n) {
        while (i < t.n && (is_blank(t.s[i]) || t.s[i] == ','))
            ++i;
        size_t b = i;
        while (i < t.n && !is_blank(t.s[i]) && t.s[i] != ',')
            ++i;
        if (i > b) {
            if (!is_number((span){t.s + b, i - b}))
                return 0;
            ++count;
        }
    }
    return count > 0;
}

static mft_status parse_line(tir_parser *ps, span l)
{
    l = trim(l);
    if (l.n == 0)
        return MFT_OK;
    char c = l.s[0];
    if (c == '$' || c == '!')
        return MFT_OK;
    if (c == '[')
        return parse_section(ps, l);
    if (c == '{') {
        size_t close = 1;
        while (close < l.n && l.s[close] != '}')
            ++close;
        if (close == l.n)
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "table header '%.*s%s' has no closing '}'",
                        quote_len(l), l.s, quote_more(l));
        span rest = trim((span){l.s + close + 1, l.n - close - 1});
        if (rest.n && rest.s[0] != '$' && rest.s[0] != '!')
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "text '%.*s%s' after the table header",
                        quote_len(rest), rest.s, quote_more(rest));
        ps->section_table = 1;
        return MFT_OK;
    }
    size_t i = 0;
    while (i < l.n && l.s[i] != '=' && l.s[i] != '$' && l.s[i] != '!' && l.s[i] != '\'' &&
           l.s[i] != '"')
        ++i;
    if (i < l.n && l.s[i] == '=')
        return parse_assignment(ps, l, i);
    span body = l;
    if (i < l.n && (l.s[i] == '$' || l.s[i] == '!'))
        body = trim((span){l.s, i});
    if ((i == l.n || l.s[i] == '$' || l.s[i] == '!') && is_number_row(body)) {
        if (!ps->section_table && !ps->section_row_warned) {
            warnf(ps, ps->line, "row of numbers in [%.*s], which is not a table section: ignored",
                  quote_len(ps->section), ps->section.s);
            ps->section_row_warned = 1;
        }
        return MFT_OK;
    }
    return fail(ps, MFT_ERR_SYNTAX, ps->line,
                "'%.*s%s' is neither [SECTION], KEY = value, a comment ($ or !) nor a row of "
                "numbers",
                quote_len(l), l.s, quote_more(l));
}

/* The message for a refused number (without the verdict). */
static void bad_message(const tir_parser *ps, int id, char *out, size_t size)
{
    const char *kname = id == MFT_P_MASS1 ? "MASS" : mft_param_info_get(id)->name;
    span v = ps->bad_value[id];
    switch ((enum bad_kind)ps->bad_kind[id]) {
    case BAD_EMPTY:
        snprintf(out, size, "%s has no value (a number is expected)", kname);
        break;
    case BAD_TEXT:
        snprintf(out, size, "%s = '%.*s%s' is text, a number is expected", kname, quote_len(v), v.s,
                 quote_more(v));
        break;
    case BAD_LONG:
        snprintf(out, size, "%s: a value of %zu characters is too long for a number (limit %d)",
                 kname, v.n, TIR_NUMBER_MAX - 1);
        break;
    case BAD_RANGE:
        snprintf(out, size, "%s = %.*s%s is out of the range of a double", kname, quote_len(v), v.s,
                 quote_more(v));
        break;
    case BAD_CONVERTED:
        snprintf(out, size, "%s = %.*s%s is out of the range of a double once converted to %s",
                 kname, quote_len(v), v.s, quote_more(v), mft_param_info_get(id)->unit);
        break;
    case BAD_NOT_NUMBER:
    case BAD_NONE:
    default:
        snprintf(out, size, "%s = %.*s%s is not a number", kname, quote_len(v), v.s, quote_more(v));
        break;
    }
}

static const char *model_name(mft_model m)
{
    return m == MFT_MODEL_MF52 ? "MF 5.2" : m == MFT_MODEL_MF61 ? "MF 6.1" : "MF 6.2";
}

/* After the last line: FITTYP gives the model; judge the refused numbers; finalize. */
static mft_status finish(tir_parser *ps)
{
    mft_params *p = ps->p;
    char msg[256];
    if (ps->bad_line[MFT_P_FITTYP]) {
        bad_message(ps, MFT_P_FITTYP, msg, sizeof msg);
        return fail(ps, MFT_ERR_VALUE, ps->bad_line[MFT_P_FITTYP], "%s", msg);
    }
    /* A side that is neither LEFT nor RIGHT is LEFT (MFeval's default), and says so: the text
     * becomes LEFT, so that what is written back reads the same without the warning. */
    mft_side side;
    if (p->given_str[MFT_S_TYRESIDE] && !mft_parse_side(p->TYRESIDE, &side)) {
        warnf(ps, ps->seen_str[MFT_S_TYRESIDE],
              "TYRESIDE = '%s' is neither LEFT nor RIGHT: taken as LEFT (MFeval's default)",
              p->TYRESIDE);
        snprintf(p->TYRESIDE, sizeof p->TYRESIDE, "LEFT");
    }
    mft_error e;
    memset(&e, 0, sizeof e);
    mft_status st = mft_params_finalize(p, &e);
    if (st != MFT_OK) {
        int line = st == MFT_ERR_MODEL ? ps->seen[MFT_P_FITTYP] : 0;
        if (st == MFT_ERR_MODEL && !p->given[MFT_P_FITTYP] &&
            p->given_str[MFT_S_PROPERTY_FILE_FORMAT])
            return fail(ps, st, line, "%s; the file says PROPERTY_FILE_FORMAT = '%s'", e.message,
                        p->PROPERTY_FILE_FORMAT);
        return fail(ps, st, line, "%s", e.message);
    }
    /* Refused numbers in line order: an error for the first one the model uses, warnings for
     * the ones it does not use. */
    int last = 0;
    for (;;) {
        int best = -1;
        for (int id = 0; id < MFT_PARAM_COUNT; ++id)
            if (ps->bad_line[id] > last && (best < 0 || ps->bad_line[id] < ps->bad_line[best]))
                best = id;
        if (best < 0)
            break;
        last = ps->bad_line[best];
        bad_message(ps, best, msg, sizeof msg);
        if (mft_param_used(p->model, 1, best))
            return fail(ps, MFT_ERR_VALUE, last, "%s (%s uses it)", msg, model_name(p->model));
        warnf(ps, last, "%s; %s does not use it: MFeval's default %.15g is kept", msg,
              model_name(p->model), mft_param_info_get(best)->def);
    }
    return MFT_OK;
}

static mft_status check_text(tir_parser *ps, const char *text, size_t len)
{
    size_t control = 0;
    int line = 1;
    for (size_t i = 0; i < len; ++i) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\n' || (c == '\r' && !(i + 1 < len && text[i + 1] == '\n')))
            ++line;
        if (c == 0)
            return fail(ps, MFT_ERR_NOT_TEXT, line,
                        "NUL byte at offset %zu: binary data, or UTF-16 text (save it as "
                        "ASCII/UTF-8)",
                        i);
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f') ||
            c == 0x7F)
            ++control;
    }
    if (control > 1 && control * TIR_BINARY_ONE_IN > len)
        return fail(ps, MFT_ERR_NOT_TEXT, 0,
                    "%zu of %zu bytes are control characters: not a text file", control, len);
    return MFT_OK;
}

static mft_status parse_all(tir_parser *ps, const char *text, size_t len)
{
    mft_status st = check_text(ps, text, len);
    if (st != MFT_OK)
        return st;
    size_t pos = 0;
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) /* UTF-8 byte order mark */
        pos = 3;
    while (pos < len) {
        size_t b = pos, e = pos;
        while (e < len && text[e] != '\n' && text[e] != '\r')
            ++e;
        pos = e;
        if (pos < len)
            pos += (text[pos] == '\r' && pos + 1 < len && text[pos + 1] == '\n') ? 2 : 1;
        if (ps->line == INT_MAX)
            return fail(ps, MFT_ERR_SYNTAX, ps->line, "more than %d lines", INT_MAX);
        ++ps->line;
        st = parse_line(ps, (span){text + b, e - b});
        if (st != MFT_OK)
            return st;
    }
    return finish(ps);
}

mft_status mft_tir_parse(const char *text, size_t len, const char *name,
                         const mft_tir_options *opts, mft_params *p, mft_error *err)
{
    const char *nm = (name && name[0]) ? name : TIR_MEMORY_NAME;
    if (!p || (!text && len)) {
        mft_set_error(err, MFT_ERR_ARGUMENT, nm, 0, "%s", !p ? "no parameter set" : "no text");
        if (p)
            mft_params_default(p);
        return MFT_ERR_ARGUMENT;
    }
    mft_params_default(p);
    tir_parser ps;
    memset(&ps, 0, sizeof ps);
    ps.name = nm;
    ps.opts = opts;
    ps.p = p;
    ps.err = err;
    ps.section = (span){"", 0}; /* keys before the first header: no section */
    for (int d = 0; d < DIM_COUNT; ++d) {
        ps.base[d].mul = 1;
        ps.base[d].div = 1;
        ps.base[d].exact10 = 1;
    }
    mft_status st = text ? parse_all(&ps, text, len) : finish(&ps);
    if (st != MFT_OK)
        mft_params_default(p);
    return st;
}

mft_status mft_tir_load(const char *path, const mft_tir_options *opts, mft_params *p,
                        mft_error *err)
{
    if (!path || !p) {
        mft_set_error(err, MFT_ERR_ARGUMENT, path ? path : "", 0, "%s",
                      !p ? "no parameter set" : "no file name");
        if (p)
            mft_params_default(p);
        return MFT_ERR_ARGUMENT;
    }
    mft_params_default(p);
    FILE *f = fopen(path, "rb");
    if (!f) {
        mft_set_error(err, MFT_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
        return MFT_ERR_IO;
    }
    /* Read in growing chunks: works for pipes and files whose size changes. */
    size_t cap = 0, len = 0;
    char *buf = NULL;
    mft_status st = MFT_OK;
    for (;;) {
        if (len == cap) {
            if (cap >= TIR_MAX_FILE_BYTES) {
                mft_set_error(err, MFT_ERR_IO, path, 0,
                              "larger than %zu MiB: not a tyre property file",
                              TIR_MAX_FILE_BYTES >> 20);
                st = MFT_ERR_IO;
                break;
            }
            size_t ncap = cap ? cap * 2 : 64 * 1024;
            if (ncap > TIR_MAX_FILE_BYTES)
                ncap = TIR_MAX_FILE_BYTES;
            char *nb = realloc(buf, ncap);
            if (!nb) {
                mft_set_error(err, MFT_ERR_NOMEM, path, 0, "out of memory reading %zu bytes", ncap);
                st = MFT_ERR_NOMEM;
                break;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) {
            if (ferror(f)) {
                mft_set_error(err, MFT_ERR_IO, path, 0, "cannot read: %s", strerror(errno));
                st = MFT_ERR_IO;
            }
            break;
        }
    }
    fclose(f);
    if (st == MFT_OK)
        st = mft_tir_parse(buf ? buf : "", len, path, opts, p, err);
    free(buf);
    return st;
}

/* ---- the writer ------------------------------------------------------------------------------ */

typedef struct emitter {
    char *buf;
    size_t size;
    size_t len;
} emitter;

static void emit(emitter *em, const char *fmt, ...) MFT_PRINTF(2, 3);
static void emit(emitter *em, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int room = em->len < em->size;
    int n = vsnprintf(room ? em->buf + em->len : NULL, room ? em->size - em->len : 0, fmt, ap);
    va_end(ap);
    if (n > 0)
        em->len += (size_t)n;
}

/* Column where the '=' of the writer's lines goes (as in TNO's files). */
#define TIR_KEY_WIDTH 25

static mft_status emit_text(emitter *em, const char *key, const char *s, size_t n, mft_error *err)
{
    int has_single = memchr(s, '\'', n) != NULL, has_double = memchr(s, '"', n) != NULL;
    if ((has_single && has_double) || memchr(s, '\n', n) || memchr(s, '\r', n)) {
        mft_set_error(err, MFT_ERR_VALUE, "", 0,
                      "%s: text with both quote characters or a line break cannot be written", key);
        return MFT_ERR_VALUE;
    }
    char q = has_single ? '"' : '\'';
    emit(em, "%-*s = %c%.*s%c\n", TIR_KEY_WIDTH, key, q, (int)n, s, q);
    return MFT_OK;
}

/* The unit name the writer gives dimension d: p's own when it names the SI unit, else ours. */
static const char *si_unit_name(const mft_params *p, int d, size_t *n)
{
    /* mft_param_str_ptr wants a mutable set; it is only read here. */
    const char *s = mft_param_str_ptr((mft_params *)p, dims[d].str_id);
    size_t len = bounded_len(s, MFT_STR_MAX);
    const struct unit_name *u = find_unit(d, trim((span){s, len}));
    if (u && u->mul == 1 && u->div == 1 && !memchr(s, '\'', len) && !memchr(s, '"', len)) {
        *n = len;
        return s;
    }
    *n = strlen(dims[d].si_name);
    return dims[d].si_name;
}

static mft_status format_all(const mft_params *p, emitter *em, mft_error *err)
{
    emit(em,
         "$ Tyre property file written by mftyre %d.%d.%d: all values in SI units, every "
         "key of the table\n",
         MFT_VERSION_MAJOR, MFT_VERSION_MINOR, MFT_VERSION_PATCH);
    /* Sections in the order the table first names them (text rows come first in params.def). */
    const char *done[MFT_PARAM_COUNT + MFT_PARAM_STR_COUNT];
    int ndone = 0;
    for (int row = 0; row < MFT_PARAM_STR_COUNT + MFT_PARAM_COUNT; ++row) {
        const char *sec = row < MFT_PARAM_STR_COUNT
                              ? mft_param_str_info_get(row)->section
                              : mft_param_info_get(row - MFT_PARAM_STR_COUNT)->section;
        int seen = 0;
        for (int k = 0; k < ndone && !seen; ++k)
            seen = strcmp(done[k], sec) == 0;
        if (seen)
            continue;
        done[ndone++] = sec;
        emit(em, "$---------------------------------------------------------------%s\n[%s]\n", sec,
             sec);
        for (int i = 0; i < MFT_PARAM_STR_COUNT; ++i) {
            const mft_param_str_info *info = mft_param_str_info_get(i);
            if (strcmp(info->section, sec) != 0)
                continue;
            const char *s = mft_param_str_ptr((mft_params *)p, i);
            size_t n = bounded_len(s, MFT_STR_MAX);
            for (int d = 0; d < DIM_COUNT; ++d)
                if (dims[d].str_id == i)
                    s = si_unit_name(p, d, &n);
            mft_status st = emit_text(em, info->name, s, n, err);
            if (st != MFT_OK)
                return st;
        }
        for (int i = 0; i < MFT_PARAM_COUNT; ++i) {
            const mft_param_info *info = mft_param_info_get(i);
            if (strcmp(info->section, sec) != 0)
                continue;
            const char *key = i == MFT_P_MASS1 ? "MASS" : info->name;
            double v = *mft_param_cptr(p, i);
            if (!isfinite(v)) {
                mft_set_error(err, MFT_ERR_VALUE, "", 0,
                              "%s = %g is not finite and cannot be written", key, v);
                return MFT_ERR_VALUE;
            }
            char num[64];
            format_double(v, num, sizeof num);
            emit(em, "%-*s = %s\n", TIR_KEY_WIDTH, key, num);
        }
    }
    return MFT_OK;
}

mft_status mft_tir_format(const mft_params *p, char *buf, size_t size, size_t *length,
                          mft_error *err)
{
    if (!p || (!buf && size)) {
        mft_set_error(err, MFT_ERR_ARGUMENT, "", 0, "%s", !p ? "no parameter set" : "no buffer");
        return MFT_ERR_ARGUMENT;
    }
    emitter em = {buf, size, 0};
    mft_status st = format_all(p, &em, err);
    if (length)
        *length = em.len;
    if (st != MFT_OK)
        return st;
    if (size && em.len >= size) {
        mft_set_error(err, MFT_ERR_NOMEM, "", 0, "buffer of %zu bytes too small: %zu needed", size,
                      em.len + 1);
        return MFT_ERR_NOMEM;
    }
    return MFT_OK;
}

mft_status mft_tir_write(const char *path, const mft_params *p, mft_error *err)
{
    if (!path || !p) {
        mft_set_error(err, MFT_ERR_ARGUMENT, path ? path : "", 0, "%s",
                      !p ? "no parameter set" : "no file name");
        return MFT_ERR_ARGUMENT;
    }
    size_t len = 0;
    mft_status st = mft_tir_format(p, NULL, 0, &len, err);
    if (st != MFT_OK) {
        if (err)
            snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }
    char *buf = malloc(len + 1);
    if (!buf) {
        mft_set_error(err, MFT_ERR_NOMEM, path, 0, "out of memory (%zu bytes)", len + 1);
        return MFT_ERR_NOMEM;
    }
    st = mft_tir_format(p, buf, len + 1, NULL, err);
    if (st == MFT_OK) {
        FILE *f = fopen(path, "wb");
        if (!f) {
            mft_set_error(err, MFT_ERR_IO, path, 0, "cannot create: %s", strerror(errno));
            st = MFT_ERR_IO;
        } else {
            size_t put = fwrite(buf, 1, len, f);
            int write_errno = errno;
            int bad = put != len || ferror(f);
            if (fclose(f) != 0 && !bad) {
                bad = 1;
                write_errno = errno;
            }
            if (bad) {
                mft_set_error(err, MFT_ERR_IO, path, 0, "cannot write: %s", strerror(write_errno));
                st = MFT_ERR_IO;
            }
        }
    }
    free(buf);
    return st;
}
