/* tir.c: the reader and writer of TNO tyre property files (.tir).
 *
 * The format itself (lines, sections, KEY = value, comments, quotes, tables, binary check,
 * reading a whole file, numbers independent of the locale) is read by the property-file reader
 * of propfile.c; units and their conversion are units.c. This file maps the keys of a .tir to
 * params.def, judges bad values against the file's model (FITTYP) and writes .tir files.
 * mft_tir_load reads the file and hands the bytes to the same code as mft_tir_parse; parsing
 * allocates nothing.
 *
 * Keys are case-insensitive and found in any section; keys of sections that are not in
 * params.def are warned about and ignored; tables ({...} headers and rows of numbers in [SHAPE]
 * and [BOTTOMING_CURVE]) are skipped, a row of numbers elsewhere is warned about once per
 * section.
 *
 * Units. [UNITS] gives the file's LENGTH, FORCE, ANGLE, MASS, TIME and (optionally) PRESSURE.
 * Each numeric key has its SI unit in params.def; at load a value is converted with the factor
 * that unit has in the file's units (N/m with FORCE = kN and LENGTH = mm: 1e6), so that a file
 * in mm gives the very doubles its SI twin gives (units.c).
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
 * default (HoosierR20.tir has `MASS = kg` in [INERTIA]; no model reads MASS). A non-zero number
 * that underflows to zero (1e-999, or a tiny value converted to SI) is such a bad number too,
 * as in the vehicle reader: 0 is not what the file says.
 *
 * A table key in a known section other than its own (FITTYP in [DIMENSION]) is used, with a
 * warning naming the section it belongs in: keys are found in any section, but a misplaced one
 * is usually a mistake in the file. Keys before the first section header are taken silently.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mftyre/mftyre.h"
#include "mftyre/propfile.h"
#include "core_internal.h"

/* ---- limits ---------------------------------------------------------------------------------- */

/* Largest file mft_tir_load reads: real .tir files are 10-30 kB; this only stops a mistaken
 * path (a disk image, /dev/zero) from being read into memory. */
#define TIR_MAX_FILE_BYTES ((size_t)64 << 20)
/* Longest key name compared with the table (the longest key in params.def has 22 characters);
 * longer names cannot be table keys and are reported as unknown. */
#define TIR_KEY_MAX 64
/* Name used in messages when mft_tir_parse gets none. */
#define TIR_MEMORY_NAME "<memory>"

/* The [UNITS] text key of each dimension of units.c. */
static const int unit_str_id[MFT_DIM_COUNT] = {MFT_S_LENGTH, MFT_S_FORCE, MFT_S_ANGLE,
                                               MFT_S_MASS,   MFT_S_TIME,  MFT_S_PRESSURE};

/* Sections that hold tables of numbers rather than keys. */
static const char *const table_sections[] = {"SHAPE", "BOTTOMING_CURVE"};

/* ---- small text helpers ---------------------------------------------------------------------- */

typedef mft_span span;

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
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
    return (int)(t.n > MFT_PROPFILE_QUOTE_MAX ? MFT_PROPFILE_QUOTE_MAX : t.n);
}

static const char *quote_more(span t)
{
    return t.n > MFT_PROPFILE_QUOTE_MAX ? "..." : "";
}

static int is_table_section(span name)
{
    for (size_t i = 0; i < sizeof table_sections / sizeof table_sections[0]; ++i)
        if (mft_span_ieq(name, table_sections[i]))
            return 1;
    return 0;
}

static int is_known_section(span name)
{
    if (is_table_section(name))
        return 1;
    for (int i = 0; i < MFT_PARAM_STR_COUNT; ++i)
        if (mft_span_ieq(name, mft_param_str_info_get(i)->section))
            return 1;
    for (int i = 0; i < MFT_PARAM_COUNT; ++i)
        if (mft_span_ieq(name, mft_param_info_get(i)->section))
            return 1;
    return 0;
}

/* ---- the key mapping ------------------------------------------------------------------------- */

/* Why a number was refused. */
enum bad_kind {
    BAD_NONE,
    BAD_EMPTY,
    BAD_TEXT,
    BAD_NOT_NUMBER,
    BAD_LONG,
    BAD_RANGE,
    BAD_CONVERTED,
    BAD_UNDERFLOW,          /* a non-zero literal that is 0 as a double (1e-999) */
    BAD_CONVERTED_UNDERFLOW /* non-zero, 0 once converted to SI */
};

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
    mft_units units;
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
    int sid = unit_str_id[dim];
    const char *kname = mft_param_str_info_get(sid)->name;
    if (ps->first_dim_line)
        return fail(ps, MFT_ERR_UNIT, ps->line,
                    "%s in [UNITS] comes after a value it would apply to (%s at line %d): "
                    "[UNITS] must come before the values",
                    kname, mft_param_info_get(ps->first_dim_id)->name, ps->first_dim_line);
    mft_units trial = ps->units;
    if (!mft_units_set(&trial, dim, value))
        return fail(ps, MFT_ERR_UNIT, ps->line, "unknown unit of %.*s: '%.*s%s' (known: %s)",
                    (int)key.n, key.s, quote_len(value), value.s, quote_more(value),
                    mft_units_known(dim));
    note_duplicate(ps, &ps->seen_str[sid], kname);
    store_text(ps, mft_param_str_ptr(ps->p, sid), kname, value);
    ps->p->given_str[sid] = 1;
    ps->units = trial;
    return MFT_OK;
}

static mft_status set_number(tir_parser *ps, int id, span value, int quoted)
{
    const mft_param_info *info = mft_param_info_get(id);
    const char *kname = id == MFT_P_MASS1 ? "MASS" : info->name;
    note_duplicate(ps, &ps->seen[id], kname);
    mft_unit_factor f = {1, 1, 0, 1};
    int has_unit = strcmp(info->unit, "-") != 0;
    if (has_unit && !mft_units_factor(&ps->units, info->unit, &f))
        return fail(ps, MFT_ERR_UNIT, ps->line,
                    "%s: unit '%s' of params.def is not known to the reader", kname, info->unit);
    enum bad_kind bad = BAD_NONE;
    double v = 0;
    if (quoted) {
        bad = BAD_TEXT;
    } else {
        /* The number as written first (its own range), then converted. A non-zero number that
         * underflows to zero (1e-999) is refused like one that overflows: 0 is not what the file
         * says (FNOMIN = 1e-999 would divide every load term by 0). */
        double raw = 0;
        switch (mft_propfile_number(value, 0, &raw)) {
        case MFT_NUMBER_EMPTY:
            bad = BAD_EMPTY;
            break;
        case MFT_NUMBER_LONG:
            bad = BAD_LONG;
            break;
        case MFT_NUMBER_SYNTAX:
            bad = BAD_NOT_NUMBER;
            break;
        case MFT_NUMBER_OVERFLOW:
            bad = BAD_RANGE;
            break;
        case MFT_NUMBER_UNDERFLOW:
            bad = BAD_UNDERFLOW;
            break;
        case MFT_NUMBER_OK:
        default: {
            const mft_number_status cs = mft_units_convert(&f, value, &v);
            if (cs == MFT_NUMBER_OVERFLOW)
                bad = BAD_CONVERTED;
            else if (cs == MFT_NUMBER_UNDERFLOW)
                bad = BAD_CONVERTED_UNDERFLOW;
            else if (has_unit && !ps->first_dim_line) {
                ps->first_dim_line = ps->line;
                ps->first_dim_id = id;
            }
            break;
        }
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

static mft_status on_section(tir_parser *ps, span name)
{
    ps->section = name;
    ps->in_units = mft_span_ieq(name, "UNITS");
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

/* Warns about a table key found in a known section other than its own (keys in an unknown
 * section were already warned about with the section; keys before the first section header,
 * as in hand-written snippets, are taken without a word). */
static void note_section(tir_parser *ps, const char *key, const char *own)
{
    if (ps->section.n != 0 && ps->section_known && !ps->section_table &&
        !mft_span_ieq(ps->section, own))
        warnf(ps, ps->line, "%s in [%.*s]: used, but it belongs in [%s]", key,
              quote_len(ps->section), ps->section.s, own);
}

static mft_status on_assignment(tir_parser *ps, span key, span value, int quoted)
{
    char kbuf[TIR_KEY_MAX];
    int key_fits = key.n < sizeof kbuf;
    size_t kn = key_fits ? key.n : sizeof kbuf - 1;
    memcpy(kbuf, key.s, kn);
    kbuf[kn] = '\0';

    int dim = mft_units_dim(key);
    if (dim >= 0 && ps->in_units)
        return set_unit(ps, dim, key, value);
    if (mft_span_ieq(key, "MASS")) /* MASS outside [UNITS] is the tyre mass (MASS1) */
        return set_number(ps, MFT_P_MASS1, value, quoted);
    if (dim >= 0) {
        warnf(ps, ps->line, "%s outside [UNITS] is ignored", kbuf);
        return MFT_OK;
    }
    int id = key_fits ? mft_param_find(kbuf) : -1;
    if (id >= 0) {
        note_section(ps, kbuf, mft_param_info_get(id)->section);
        return set_number(ps, id, value, quoted);
    }
    int sid = key_fits ? mft_param_str_find(kbuf) : -1;
    if (sid >= 0) {
        note_section(ps, kbuf, mft_param_str_info_get(sid)->section);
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

/* The property-file reader's callback: one item of the file. */
static mft_status on_item(void *user, const mft_propfile_item *it, mft_error *err)
{
    tir_parser *ps = user;
    (void)err; /* the same as ps->err */
    ps->line = it->line;
    switch (it->kind) {
    case MFT_PROP_SECTION:
        return on_section(ps, it->section);
    case MFT_PROP_KEY:
        return on_assignment(ps, it->key, it->value, it->quoted);
    case MFT_PROP_TABLE:
        ps->section_table = 1;
        return MFT_OK;
    case MFT_PROP_ROW:
    default:
        if (!ps->section_table && !ps->section_row_warned) {
            warnf(ps, ps->line, "row of numbers in [%.*s], which is not a table section: ignored",
                  quote_len(ps->section), ps->section.s);
            ps->section_row_warned = 1;
        }
        return MFT_OK;
    }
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
                 kname, v.n, MFT_PROPFILE_NUMBER_MAX);
        break;
    case BAD_RANGE:
        snprintf(out, size, "%s = %.*s%s is out of the range of a double", kname, quote_len(v), v.s,
                 quote_more(v));
        break;
    case BAD_CONVERTED:
        snprintf(out, size, "%s = %.*s%s is out of the range of a double once converted to %s",
                 kname, quote_len(v), v.s, quote_more(v), mft_param_info_get(id)->unit);
        break;
    case BAD_UNDERFLOW:
        snprintf(out, size, "%s = %.*s%s is not 0 but too small for a double (it would be 0)",
                 kname, quote_len(v), v.s, quote_more(v));
        break;
    case BAD_CONVERTED_UNDERFLOW:
        snprintf(out, size,
                 "%s = %.*s%s is too small for a double once converted to %s (it "
                 "would be 0)",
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
    mft_units_init(&ps.units);
    mft_status st = mft_propfile_parse(text, len, nm, on_item, &ps, err);
    if (st == MFT_OK)
        st = finish(&ps);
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
    char *buf = NULL;
    size_t len = 0;
    mft_status st =
        mft_propfile_read(path, TIR_MAX_FILE_BYTES, "tyre property file", &buf, &len, err);
    if (st == MFT_OK)
        st = mft_tir_parse(buf, len, path, opts, p, err);
    mft_propfile_free(buf);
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
    const char *s = mft_param_str_ptr((mft_params *)p, unit_str_id[d]);
    size_t len = bounded_len(s, MFT_STR_MAX);
    if (mft_units_is_si(d, mft_span_trim((span){s, len})) && !memchr(s, '\'', len) &&
        !memchr(s, '"', len)) {
        *n = len;
        return s;
    }
    *n = strlen(mft_units_si_name(d));
    return mft_units_si_name(d);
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
            for (int d = 0; d < MFT_DIM_COUNT; ++d)
                if (unit_str_id[d] == i)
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
            mft_propfile_format_double(v, num, sizeof num);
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
