/* SPDX-License-Identifier: MIT
 * Vehicle files: a C header of `#define NAME VALUE` lines (interfaces.md,
 * docs/vehicle-files.md), loaded with line-numbered errors and saved back
 * through a document that keeps the file's text.
 *
 * How the round trip works. The document is the file's bytes plus, for each
 * name the loader understood, where its value sits in those bytes (the span
 * of a number, of each list element, of a string) and the value it read
 * there. Saving copies the bytes and replaces only the spans whose value
 * differs from the vehicle being saved; everything else (comments, spacing,
 * order, other directives) is copied untouched, so an unchanged vehicle
 * reproduces the file byte for byte. Names the file lacks are appended in
 * one block (before a closing include-guard #endif) only when their value
 * differs from the default they were given, for the same reason.
 *
 * The lexer follows C where it matters for a header: `/ * * /` comments may
 * span lines (also inside a directive), `//` runs to the end of the line, and
 * a directive continues onto the next line only after a trailing backslash.
 */
#include "dyn.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

enum { VAL_NONE, VAL_NUM, VAL_LIST, VAL_STR };
enum { ST_X, ST_H, ST_B, ST_COUNT };
static const char *const station_names[ST_COUNT] = {"STATION_X", "STATION_H", "STATION_B"};

/* A list as read: each element's value and byte span. */
typedef struct vf_list {
    int n;
    size_t start[DYN_MAX_STATIONS], end[DYN_MAX_STATIONS];
    double v[DYN_MAX_STATIONS];
} vf_list;

/* Where a known name's value sits in the text. */
typedef struct vf_def {
    int line;     /* line of the #define, 0 when absent */
    size_t start; /* value span [start, end) */
    size_t end;
    double num;   /* VAL_NUM */
} vf_def;

struct dyn_vehicle_doc {
    char *text;
    size_t len;
    vf_def param[DYN_PARAM_COUNT];
    double loaded[DYN_PARAM_COUNT]; /* the value each parameter got at load */
    unsigned char defaulted[DYN_PARAM_COUNT];
    vf_def station[ST_COUNT];
    vf_list list[ST_COUNT];
    vf_def name;                    /* VEHICLE_NAME span includes the quotes */
    char name_value[64];
    size_t append_at;               /* where names absent from the file go */
};

/* ------------------------------------------------------------------------
 * Errors
 * ---------------------------------------------------------------------- */

static void verr(dyn_error *err, const char *path, int line, const char *fmt, ...)
{
    if (!err)
        return;
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char raw[sizeof err->msg];
    if (line > 0)
        snprintf(raw, sizeof raw, "%s:%d: %s", path, line, msg);
    else
        snprintf(raw, sizeof raw, "%s: %s", path, msg);
    fio_escape(err->msg, sizeof err->msg, raw); /* control bytes from the file: one line */
}

/* ------------------------------------------------------------------------
 * Lexer
 * ---------------------------------------------------------------------- */

typedef struct lexer {
    const char *s;
    size_t len, pos;
    int line;
    const char *path;
    dyn_error *err;
} lexer;

static int at_end(const lexer *lx) { return lx->pos >= lx->len; }
static char peek(const lexer *lx, size_t ahead)
{
    return lx->pos + ahead < lx->len ? lx->s[lx->pos + ahead] : '\0';
}

/* Skip a block comment starting at pos ("/ *"). Returns -1 when unterminated. */
static int skip_block_comment(lexer *lx)
{
    int start_line = lx->line;
    lx->pos += 2;
    while (!at_end(lx)) {
        if (peek(lx, 0) == '*' && peek(lx, 1) == '/') {
            lx->pos += 2;
            return 0;
        }
        if (peek(lx, 0) == '\n')
            lx->line++;
        lx->pos++;
    }
    verr(lx->err, lx->path, start_line, "unterminated comment (/* without */)");
    return -1;
}

/* Skip blanks, comments and backslash-newline continuations inside one
 * logical line; stops at a newline that ends it (not consumed) or EOF. */
static int skip_inline(lexer *lx)
{
    while (!at_end(lx)) {
        char c = peek(lx, 0);
        if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            lx->pos++;
        } else if (c == '\\' && (peek(lx, 1) == '\n' ||
                                 (peek(lx, 1) == '\r' && peek(lx, 2) == '\n'))) {
            lx->pos += peek(lx, 1) == '\n' ? 2 : 3;
            lx->line++;
        } else if (c == '/' && peek(lx, 1) == '*') {
            if (skip_block_comment(lx) != 0)
                return -1;
        } else if (c == '/' && peek(lx, 1) == '/') {
            while (!at_end(lx) && peek(lx, 0) != '\n')
                lx->pos++;
        } else {
            break;
        }
    }
    return 0;
}

static int at_eol(const lexer *lx) { return at_end(lx) || peek(lx, 0) == '\n'; }

static int is_ident_start(char c) { return isalpha((unsigned char)c) || c == '_'; }
static int is_ident(char c) { return isalnum((unsigned char)c) || c == '_'; }

static size_t read_ident(lexer *lx, char *buf, size_t size)
{
    size_t n = 0;
    while (!at_end(lx) && is_ident(peek(lx, 0))) {
        if (n + 1 < size)
            buf[n] = peek(lx, 0);
        n++;
        lx->pos++;
    }
    buf[n < size ? n : size - 1] = '\0';
    return n;
}

/* A number token: everything up to a blank, comma, brace, comment or line end. */
static void read_token(lexer *lx, size_t *start, size_t *end)
{
    *start = lx->pos;
    while (!at_end(lx)) {
        char c = peek(lx, 0);
        if (isspace((unsigned char)c) || c == ',' || c == '{' || c == '}' || c == '"' ||
            c == '\\' || (c == '/' && (peek(lx, 1) == '*' || peek(lx, 1) == '/')))
            break;
        lx->pos++;
    }
    *end = lx->pos;
}

/* Parse a C-style number from s[0..n): optional sign, decimal or hex.
 * 0 ok; -1 not a number; -2 NaN or infinite (or out of range); -3 an octal
 * integer literal. */
static int parse_number_text(const char *buf, size_t n, double *out);

static int parse_number(const char *s, size_t n, double *out)
{
    if (n == 0)
        return -1;
    char small[80];
    char *buf = n < sizeof small ? small : malloc(n + 1); /* a number of any length */
    if (!buf)
        return -1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    int rc = parse_number_text(buf, n, out);
    if (buf != small)
        free(buf);
    return rc;
}

static int parse_number_text(const char *buf, size_t n, double *out)
{
    const char *p = buf;
    if (*p == '+' || *p == '-')
        p++;
    if (!(isdigit((unsigned char)*p) || (*p == '.' && isdigit((unsigned char)p[1])))) {
        /* strtod would take "inf" and "nan": name them for what they are. */
        if (strncasecmp(p, "inf", 3) == 0 || strncasecmp(p, "nan", 3) == 0)
            return -2;
        return -1;
    }
    /* C reads 010 as octal (8); strtod would read 10. Refuse the ambiguity. */
    if (p[0] == '0' && isdigit((unsigned char)p[1]) && !strpbrk(p, ".eExX"))
        return -3;
    char *endp = NULL;
    errno = 0;
    double v = strtod(buf, &endp);
    if (endp != buf + n)
        return -1;
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return -2;
    *out = v;
    return 0;
}

/* ------------------------------------------------------------------------
 * Parser
 * ---------------------------------------------------------------------- */

typedef struct parse_ctx {
    lexer lx;
    dyn_vehicle_doc *doc;
    int have_name;
} parse_ctx;

static const char *kind_word(int kind)
{
    return kind == VAL_LIST ? "a list" : kind == VAL_STR ? "a string" : "a number";
}

static int number_error(parse_ctx *c, int line, const char *name, size_t s, size_t e, int rc,
                        int element)
{
    int n = (int)(e - s);
    if (n > 40)
        n = 40;
    char where[64] = "";
    if (element > 0)
        snprintf(where, sizeof where, " element %d", element);
    if (rc == -2)
        verr(c->lx.err, c->lx.path, line, "%s%s: '%.*s' is not a finite number (NaN or inf)",
             name, where, n, c->lx.s + s);
    else if (rc == -3)
        verr(c->lx.err, c->lx.path, line,
             "%s%s: '%.*s' is an octal number in C; write it without the leading 0", name,
             where, n, c->lx.s + s);
    else if (n == 0)
        verr(c->lx.err, c->lx.path, line, "%s%s: expected a number", name, where);
    else
        verr(c->lx.err, c->lx.path, line, "%s%s: '%.*s' is not a number", name, where, n,
             c->lx.s + s);
    return -1;
}

/* Parse `{ a, b, ... }` at pos into l (the name is for messages). */
static int parse_list(parse_ctx *c, const char *name, int def_line, vf_list *l, size_t *end)
{
    lexer *lx = &c->lx;
    lx->pos++; /* '{' */
    l->n = 0;
    for (;;) {
        if (skip_inline(lx) != 0)
            return -1;
        if (at_eol(lx)) {
            verr(lx->err, lx->path, def_line,
                 "%s: unterminated list (no '}'; a list continues onto the next line only "
                 "after a trailing backslash)",
                 name);
            return -1;
        }
        if (peek(lx, 0) == '}') {
            lx->pos++;
            *end = lx->pos;
            return 0;
        }
        int line = lx->line;
        size_t s, e;
        read_token(lx, &s, &e);
        double v = 0;
        int rc = parse_number(lx->s + s, e - s, &v);
        if (rc != 0)
            return number_error(c, line, name, s, e, rc, l->n + 1);
        if (l->n >= DYN_MAX_STATIONS) {
            verr(lx->err, lx->path, line, "%s has more than %d values (the most stations auvsim "
                 "supports)", name, DYN_MAX_STATIONS);
            return -1;
        }
        l->start[l->n] = s;
        l->end[l->n] = e;
        l->v[l->n] = v;
        l->n++;
        if (skip_inline(lx) != 0)
            return -1;
        if (!at_eol(lx) && peek(lx, 0) == ',') {
            lx->pos++;
            continue;
        }
        if (!at_eol(lx) && peek(lx, 0) == '}')
            continue;
        if (at_eol(lx))
            continue; /* reported as unterminated above */
        size_t ts, te;
        read_token(lx, &ts, &te);
        if (te == ts)
            te = ts + 1;
        verr(lx->err, lx->path, lx->line, "%s: expected ',' or '}' in the list, found '%.*s'",
             name, (int)(te - ts), lx->s + ts);
        return -1;
    }
}

/* A "string" at pos; decoded into buf. */
static int parse_string(parse_ctx *c, const char *name, int def_line, char *buf, size_t size,
                        size_t *end)
{
    lexer *lx = &c->lx;
    size_t n = 0;
    lx->pos++;
    while (!at_end(lx) && peek(lx, 0) != '\n') {
        char ch = peek(lx, 0);
        if (ch == '"') {
            lx->pos++;
            *end = lx->pos;
            buf[n < size ? n : size - 1] = '\0';
            return 0;
        }
        if (ch == '\\' && lx->pos + 1 < lx->len && peek(lx, 1) != '\n') {
            lx->pos++;
            ch = peek(lx, 0);
            if (ch == 'n')
                ch = '\n';
            else if (ch == 't')
                ch = '\t';
        }
        if (n + 1 >= size) {
            verr(lx->err, lx->path, def_line, "%s is longer than %zu characters", name,
                 size - 1);
            return -1;
        }
        buf[n++] = ch;
        lx->pos++;
    }
    verr(lx->err, lx->path, def_line, "%s: unterminated string (no closing '\"' on the line)",
         name);
    return -1;
}

/* What a name is: a scalar parameter (id), a station list, the vehicle name,
 * or unknown. */
typedef struct name_kind {
    int want;      /* VAL_NUM, VAL_LIST, VAL_STR, or VAL_NONE for unknown */
    int id;        /* dyn_param_id or station index */
} name_kind;

static name_kind classify(const char *name)
{
    name_kind k = {VAL_NONE, -1};
    dyn_param_id id = dyn_param_find(name);
    if (id != DYN_PARAM_COUNT) {
        k.want = VAL_NUM;
        k.id = (int)id;
        return k;
    }
    for (int s = 0; s < ST_COUNT; s++) {
        if (strcmp(name, station_names[s]) == 0) {
            k.want = VAL_LIST;
            k.id = s;
            return k;
        }
    }
    if (strcmp(name, "VEHICLE_NAME") == 0)
        k.want = VAL_STR;
    return k;
}

static int first_line_of(const parse_ctx *c, name_kind k)
{
    if (k.want == VAL_NUM)
        return c->doc->param[k.id].line;
    if (k.want == VAL_LIST)
        return c->doc->station[k.id].line;
    if (k.want == VAL_STR)
        return c->have_name ? c->doc->name.line : 0;
    return 0;
}

/* One `#define` after the word "define". */
static int parse_define(parse_ctx *c, int line)
{
    lexer *lx = &c->lx;
    dyn_vehicle_doc *doc = c->doc;
    if (skip_inline(lx) != 0)
        return -1;
    char name[64];
    if (at_eol(lx) || !is_ident_start(peek(lx, 0))) {
        verr(lx->err, lx->path, line, "#define without a name");
        return -1;
    }
    size_t nlen = read_ident(lx, name, sizeof name);
    if (nlen >= sizeof name) {
        verr(lx->err, lx->path, line, "name '%.40s...' is too long", name);
        return -1;
    }
    if (peek(lx, 0) == '(') {
        verr(lx->err, lx->path, line, "'%s' is a function-like macro, not a vehicle value",
             name);
        return -1;
    }
    name_kind k = classify(name);
    if (skip_inline(lx) != 0)
        return -1;
    if (at_eol(lx)) {
        /* `#define X` with no value: an include guard or a flag; kept. */
        if (k.want != VAL_NONE) {
            verr(lx->err, lx->path, line, "'%s' has no value", name);
            return -1;
        }
        return 0;
    }
    if (k.want == VAL_NONE) {
        const char *s = dyn_param_suggest(name);
        if (s)
            verr(lx->err, lx->path, line, "unknown name '%s' (did you mean '%s'?)", name, s);
        else
            verr(lx->err, lx->path, line, "unknown name '%s'", name);
        return -1;
    }
    int first = first_line_of(c, k);
    if (first > 0) {
        verr(lx->err, lx->path, line, "duplicate definition of '%s' (first defined on line %d)",
             name, first);
        return -1;
    }
    char ch = peek(lx, 0);
    int got = ch == '{' ? VAL_LIST : ch == '"' ? VAL_STR : VAL_NUM;
    if (got != k.want) {
        verr(lx->err, lx->path, line, "'%s' needs %s%s, not %s", name, kind_word(k.want),
             k.want == VAL_LIST ? " { a, b, ... }" : "", kind_word(got));
        return -1;
    }
    size_t start = lx->pos, end = 0;
    if (got == VAL_NUM) {
        size_t s, e;
        read_token(lx, &s, &e);
        double v = 0;
        int rc = parse_number(lx->s + s, e - s, &v);
        if (rc != 0)
            return number_error(c, line, name, s, e, rc, 0);
        end = e;
        vf_def *d = &doc->param[k.id];
        d->line = line;
        d->start = start;
        d->end = end;
        d->num = v;
    } else if (got == VAL_LIST) {
        if (parse_list(c, name, line, &doc->list[k.id], &end) != 0)
            return -1;
        vf_def *d = &doc->station[k.id];
        d->line = line;
        d->start = start;
        d->end = end;
    } else {
        if (parse_string(c, name, line, doc->name_value, sizeof doc->name_value, &end) != 0)
            return -1;
        doc->name.line = line;
        doc->name.start = start;
        doc->name.end = end;
        c->have_name = 1;
    }
    if (skip_inline(lx) != 0)
        return -1;
    if (!at_eol(lx)) {
        size_t s = lx->pos, e = s;
        while (e < lx->len && lx->s[e] != '\n' && e - s < 30)
            e++;
        verr(lx->err, lx->path, lx->line, "unexpected text after the value of '%s': '%.*s'",
             name, (int)(e - s), lx->s + s);
        return -1;
    }
    return 0;
}

/* Preprocessor lines other than #define that a header may carry. */
static int directive_allowed(const char *d)
{
    static const char *const ok[] = {"ifndef", "ifdef", "if", "elif", "else", "endif", "pragma"};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
        if (strcmp(d, ok[i]) == 0)
            return 1;
    return 0;
}

static int parse_text(parse_ctx *c)
{
    lexer *lx = &c->lx;
    size_t last_directive_start = 0;
    int last_was_endif = 0;
    while (!at_end(lx)) {
        if (skip_inline(lx) != 0)
            return -1;
        if (at_end(lx))
            break;
        if (peek(lx, 0) == '\n') {
            lx->pos++;
            lx->line++;
            continue;
        }
        int line = lx->line;
        if (peek(lx, 0) != '#') {
            size_t s = lx->pos, e = s;
            while (e < lx->len && lx->s[e] != '\n' && e - s < 30)
                e++;
            verr(lx->err, lx->path, line, "expected a '#define NAME VALUE' line, found '%.*s'",
                 (int)(e - s), lx->s + s);
            return -1;
        }
        /* Start of this physical line, for the append point. */
        size_t bol = lx->pos;
        while (bol > 0 && lx->s[bol - 1] != '\n')
            bol--;
        lx->pos++;
        if (skip_inline(lx) != 0)
            return -1;
        char word[32];
        read_ident(lx, word, sizeof word);
        last_directive_start = bol;
        last_was_endif = strcmp(word, "endif") == 0;
        if (strcmp(word, "define") == 0) {
            if (parse_define(c, line) != 0)
                return -1;
        } else if (directive_allowed(word)) {
            /* Kept as text; its rest of line is not interpreted. */
            while (!at_end(lx) && peek(lx, 0) != '\n') {
                if (peek(lx, 0) == '/' && peek(lx, 1) == '*') {
                    if (skip_block_comment(lx) != 0)
                        return -1;
                } else if (peek(lx, 0) == '/' && peek(lx, 1) == '/') {
                    while (!at_end(lx) && peek(lx, 0) != '\n')
                        lx->pos++;
                } else if (peek(lx, 0) == '\\' && peek(lx, 1) == '\n') {
                    lx->pos += 2;
                    lx->line++;
                } else {
                    lx->pos++;
                }
            }
        } else {
            verr(lx->err, lx->path, line, "unsupported preprocessor line '#%s' (a vehicle file "
                 "holds #define lines, comments and include guards)", word);
            return -1;
        }
    }
    c->doc->append_at = last_was_endif ? last_directive_start : lx->len;
    return 0;
}

/* ------------------------------------------------------------------------
 * Validation
 * ---------------------------------------------------------------------- */

/* The line of the name a dyn_vehicle_derive() message is about, or 0. */
static int derive_line(const dyn_vehicle_doc *doc, const char *msg)
{
    if (strncmp(msg, "the inertia matrix", 18) == 0)
        return doc->param[DYN_P_Ix].line;
    if (strncmp(msg, "station", 7) == 0 || strncmp(msg, "STATION", 7) == 0)
        return doc->station[ST_X].line;
    char word[32];
    size_t n = 0;
    while (msg[n] && is_ident(msg[n]) && n + 1 < sizeof word) {
        word[n] = msg[n];
        n++;
    }
    word[n] = '\0';
    dyn_param_id id = dyn_param_find(word);
    return id != DYN_PARAM_COUNT ? doc->param[id].line : 0;
}

static int validate(parse_ctx *c, dyn_vehicle *v)
{
    dyn_vehicle_doc *doc = c->doc;
    const char *path = c->lx.path;
    dyn_error *err = c->lx.err;

    /* Required names, all at once. */
    char missing[400] = "";
    int nmissing = 0;
    for (int i = 0; i < DYN_PARAM_COUNT + ST_COUNT; i++) {
        const char *name;
        if (i < DYN_PARAM_COUNT) {
            if (dyn_param_kind_of((dyn_param_id)i) != DYN_PK_GEOM || doc->param[i].line > 0)
                continue;
            name = dyn_param_name((dyn_param_id)i);
        } else {
            if (doc->station[i - DYN_PARAM_COUNT].line > 0)
                continue;
            name = station_names[i - DYN_PARAM_COUNT];
        }
        size_t used = strlen(missing);
        snprintf(missing + used, sizeof missing - used, "%s%s", nmissing ? ", " : "", name);
        nmissing++;
    }
    if (nmissing) {
        verr(err, path, 0, "missing required names: %s", missing);
        return -1;
    }

    memset(v, 0, sizeof *v);
    for (int i = 0; i < DYN_PARAM_COUNT; i++) {
        if (doc->param[i].line > 0) {
            v->p[i] = doc->param[i].num;
        } else {
            v->p[i] = dyn_param_default((dyn_param_id)i);
            doc->defaulted[i] = 1;
        }
        doc->loaded[i] = v->p[i];
    }

    /* Stations: equal lengths, at least two, x strictly increasing. */
    const vf_list *lx = &doc->list[ST_X];
    for (int s = ST_H; s < ST_COUNT; s++) {
        if (doc->list[s].n != lx->n) {
            verr(err, path, doc->station[s].line, "%s has %d values but STATION_X has %d (the "
                 "station lists must have equal lengths)", station_names[s], doc->list[s].n,
                 lx->n);
            return -1;
        }
    }
    if (lx->n < 2) {
        verr(err, path, doc->station[ST_X].line, "STATION_X needs at least 2 stations (has %d)",
             lx->n);
        return -1;
    }
    for (int k = 1; k < lx->n; k++) {
        if (!(lx->v[k] > lx->v[k - 1])) {
            verr(err, path, doc->station[ST_X].line, "STATION_X must increase strictly: value "
                 "%d (%.*s) is not greater than value %d (%.*s)", k + 1,
                 (int)(lx->end[k] - lx->start[k]), c->lx.s + lx->start[k], k,
                 (int)(lx->end[k - 1] - lx->start[k - 1]), c->lx.s + lx->start[k - 1]);
            return -1;
        }
    }
    for (int s = ST_H; s < ST_COUNT; s++) {
        for (int k = 0; k < lx->n; k++) {
            if (doc->list[s].v[k] < 0) {
                verr(err, path, doc->station[s].line, "%s value %d is negative", station_names[s],
                     k + 1);
                return -1;
            }
        }
    }
    v->station_count = lx->n;
    for (int k = 0; k < lx->n; k++) {
        v->station_x[k] = doc->list[ST_X].v[k];
        v->station_h[k] = doc->list[ST_H].v[k];
        v->station_b[k] = doc->list[ST_B].v[k];
    }
    snprintf(v->name, sizeof v->name, "%s", doc->name_value);

    /* The checks with the clearest words come first, on their own lines. */
    if (!(v->p[DYN_P_W] > 0)) {
        verr(err, path, doc->param[DYN_P_W].line,
             "W (weight) must be positive: mass W/g would be %s (got %g)",
             v->p[DYN_P_W] < 0 ? "negative" : "zero", v->p[DYN_P_W]);
        return -1;
    }
    if (!(v->p[DYN_P_g] > 0)) {
        verr(err, path, doc->param[DYN_P_g].line, "g (gravity) must be positive (got %g)",
             v->p[DYN_P_g]);
        return -1;
    }
    if (!(v->p[DYN_P_L] > 0)) {
        verr(err, path, doc->param[DYN_P_L].line, "L (hull length) must be positive (got %g)",
             v->p[DYN_P_L]);
        return -1;
    }
    dyn_error derr;
    if (dyn_vehicle_derive(v, &derr) != 0) {
        verr(err, path, derive_line(doc, derr.msg), "%s", derr.msg);
        return -1;
    }
    return 0;
}

int dyn_vehicle_parse(const char *text, size_t len, const char *path, dyn_vehicle *out,
                      dyn_vehicle_doc **doc_out, dyn_error *err)
{
    if (doc_out)
        *doc_out = NULL;
    if (!path)
        path = "<vehicle>";
    dyn_vehicle_doc *doc = calloc(1, sizeof *doc);
    dyn_vehicle *v = malloc(sizeof *v);
    if (!doc || !v || !(doc->text = malloc(len + 1))) {
        verr(err, path, 0, "out of memory");
        free(v);
        if (doc)
            free(doc->text);
        free(doc);
        return -1;
    }
    if (len)
        memcpy(doc->text, text, len);
    doc->text[len] = '\0';
    doc->len = len;
    if (memchr(text, '\0', len)) {
        int line = 1;
        for (const char *p = text; *p; p++)
            line += *p == '\n';
        verr(err, path, line, "a NUL byte: this is not a text file");
        dyn_vehicle_doc_free(doc);
        free(v);
        return -1;
    }
    parse_ctx c = {{doc->text, len, 0, 1, path, err}, doc, 0};
    int rc = parse_text(&c);
    if (rc == 0)
        rc = validate(&c, v);
    if (rc == 0 && out)
        *out = *v;
    free(v);
    if (rc == 0 && doc_out)
        *doc_out = doc;
    else
        dyn_vehicle_doc_free(doc);
    return rc;
}

int dyn_vehicle_load(const char *path, dyn_vehicle *out, dyn_vehicle_doc **doc_out,
                     dyn_error *err)
{
    if (doc_out)
        *doc_out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        verr(err, path, 0, "cannot open: %s", strerror(errno));
        return -1;
    }
    size_t cap = 1 << 14, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (len == cap) {
            char *nb = cap < ((size_t)64 << 20) ? realloc(buf, cap * 2) : NULL;
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf || bad) {
        verr(err, path, 0, bad ? "read error" : "too large or out of memory");
        free(buf);
        return -1;
    }
    int rc = dyn_vehicle_parse(buf, len, path, out, doc_out, err);
    free(buf);
    return rc;
}

void dyn_vehicle_doc_free(dyn_vehicle_doc *doc)
{
    if (!doc)
        return;
    free(doc->text);
    free(doc);
}

int dyn_vehicle_doc_defaulted(const dyn_vehicle_doc *doc, char *buf, size_t size)
{
    int count = 0;
    size_t used = 0;
    if (size)
        buf[0] = '\0';
    if (!doc)
        return 0;
    for (int i = 0; i < DYN_PARAM_COUNT; i++) {
        if (!doc->defaulted[i])
            continue;
        if (size && used < size) {
            int n = snprintf(buf + used, size - used, "%s%s", count ? ", " : "",
                             dyn_param_name((dyn_param_id)i));
            used += n > 0 ? (size_t)n : 0;
        }
        count++;
    }
    return count;
}

/* ------------------------------------------------------------------------
 * Saver
 * ---------------------------------------------------------------------- */

/* The shortest decimal that reads back as exactly v. */
static void format_number(double v, char *buf, size_t size)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    /* Whole numbers below 1e17 without an exponent: 60, not 6e+01. */
    const char *e = strchr(buf, 'e');
    if (e) {
        int exp10 = atoi(e + 1);
        if (exp10 >= 0 && exp10 < 17)
            snprintf(buf, size, "%.*g", exp10 + 1, v);
    }
}

/* A growable byte buffer. */
typedef struct sbuf {
    char *s;
    size_t len, cap;
    int oom;
} sbuf;

static void sb_add(sbuf *b, const char *s, size_t n)
{
    if (b->oom)
        return;
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 1024;
        while (cap < b->len + n + 1)
            cap *= 2;
        char *ns = realloc(b->s, cap);
        if (!ns) {
            b->oom = 1;
            return;
        }
        b->s = ns;
        b->cap = cap;
    }
    memcpy(b->s + b->len, s, n);
    b->len += n;
    b->s[b->len] = '\0';
}
static void sb_str(sbuf *b, const char *s) { sb_add(b, s, strlen(s)); }

/* One edit of the text: replace [start, end) by text. */
typedef struct edit {
    size_t start, end;
    size_t order; /* tie-break: insertion order */
    char *text;
} edit;

typedef struct edits {
    edit *e;
    int n, cap;
    int oom;
} edits;

static void add_edit(edits *E, size_t start, size_t end, const char *text)
{
    if (E->oom)
        return;
    if (E->n == E->cap) {
        int cap = E->cap ? E->cap * 2 : 16;
        edit *ne = realloc(E->e, (size_t)cap * sizeof *ne);
        if (!ne) {
            E->oom = 1;
            return;
        }
        E->e = ne;
        E->cap = cap;
    }
    char *t = strdup(text);
    if (!t) {
        E->oom = 1;
        return;
    }
    E->e[E->n] = (edit){start, end, (size_t)E->n, t};
    E->n++;
}

static int edit_cmp(const void *a, const void *b)
{
    const edit *x = a, *y = b;
    if (x->start != y->start)
        return x->start < y->start ? -1 : 1;
    return x->order < y->order ? -1 : x->order > y->order;
}

static void quote_string(const char *s, sbuf *b)
{
    sb_str(b, "\"");
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            sb_str(b, "\\");
        if (*s == '\n') {
            sb_str(b, "\\n");
            continue;
        }
        sb_add(b, s, 1);
    }
    sb_str(b, "\"");
}

static void format_list(const double *v, int n, sbuf *b)
{
    char num[40];
    sb_str(b, "{ ");
    for (int k = 0; k < n; k++) {
        format_number(v[k], num, sizeof num);
        sb_str(b, num);
        if (k + 1 < n)
            sb_str(b, k % 8 == 7 ? ", \\\n    " : ", ");
    }
    sb_str(b, " }");
}

/* The new text of the file: doc's text with the vehicle's values in it. */
static int render(const dyn_vehicle_doc *doc, const dyn_vehicle *v, sbuf *out)
{
    static const dyn_vehicle_doc empty; /* saving without a document */
    if (!doc)
        doc = &empty;
    const char *text = doc->text ? doc->text : "";
    size_t len = doc->len;
    edits E = {0};
    char num[40];
    sbuf block = {0};
    int nblock = 0;
    const double *lists[ST_COUNT] = {v->station_x, v->station_h, v->station_b};

    if (doc->name.line > 0) {
        if (strcmp(doc->name_value, v->name) != 0) {
            sbuf q = {0};
            quote_string(v->name, &q);
            add_edit(&E, doc->name.start, doc->name.end, q.oom ? "\"\"" : q.s);
            free(q.s);
        }
    } else if (v->name[0]) {
        sb_str(&block, "#define VEHICLE_NAME ");
        quote_string(v->name, &block);
        sb_str(&block, "\n");
        nblock++;
    }
    for (int i = 0; i < DYN_PARAM_COUNT; i++) {
        const vf_def *d = &doc->param[i];
        if (d->line > 0) {
            if (v->p[i] != d->num) {
                format_number(v->p[i], num, sizeof num);
                add_edit(&E, d->start, d->end, num);
            }
        } else if (doc == &empty || v->p[i] != doc->loaded[i]) {
            format_number(v->p[i], num, sizeof num);
            sb_str(&block, "#define ");
            sb_str(&block, dyn_param_name((dyn_param_id)i));
            sb_str(&block, " ");
            sb_str(&block, num);
            sb_str(&block, "\n");
            nblock++;
        }
    }
    for (int s = 0; s < ST_COUNT; s++) {
        const vf_def *d = &doc->station[s];
        const vf_list *l = &doc->list[s];
        if (d->line > 0 && l->n == v->station_count) {
            for (int k = 0; k < l->n; k++) {
                if (lists[s][k] != l->v[k]) {
                    format_number(lists[s][k], num, sizeof num);
                    add_edit(&E, l->start[k], l->end[k], num);
                }
            }
        } else {
            sbuf lb = {0};
            format_list(lists[s], v->station_count, &lb);
            if (d->line > 0) {
                add_edit(&E, d->start, d->end, lb.oom ? "{ }" : lb.s);
            } else {
                sb_str(&block, "#define ");
                sb_str(&block, station_names[s]);
                sb_str(&block, " ");
                sb_str(&block, lb.oom ? "{ }" : lb.s);
                sb_str(&block, "\n");
                nblock++;
            }
            free(lb.s);
        }
    }
    if (nblock) {
        sbuf ins = {0};
        /* The block starts on a fresh line, after a blank one. */
        size_t at = doc == &empty ? 0 : doc->append_at;
        if (at > 0 && text[at - 1] != '\n')
            sb_str(&ins, "\n");
        if (at > 0 && !(at >= 2 && text[at - 1] == '\n' && text[at - 2] == '\n'))
            sb_str(&ins, "\n");
        if (doc == &empty)
            sb_str(&ins, "/* Vehicle file written by auvsim " AUVSIM_VERSION
                         " (docs/vehicle-files.md). */\n");
        else
            sb_str(&ins, "/* Added by auvsim " AUVSIM_VERSION ": names the file above did not "
                         "define. */\n");
        sb_str(&ins, block.oom ? "" : block.s);
        if (at < len)
            sb_str(&ins, "\n");
        add_edit(&E, at, at, ins.oom ? "" : ins.s);
        free(ins.s);
    }
    free(block.s);

    int rc = E.oom || block.oom ? -1 : 0;
    if (E.n > 1)
        qsort(E.e, (size_t)E.n, sizeof *E.e, edit_cmp);
    size_t pos = 0;
    for (int i = 0; i < E.n; i++) {
        sb_add(out, text + pos, E.e[i].start - pos);
        sb_str(out, E.e[i].text);
        pos = E.e[i].end;
        free(E.e[i].text);
    }
    sb_add(out, text + pos, len - pos);
    free(E.e);
    if (out->oom)
        rc = -1;
    if (!out->s)
        sb_add(out, "", 0);
    return rc;
}

static int write_all(int fd, const char *s, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, s, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        s += w;
        n -= (size_t)w;
    }
    return 0;
}

int dyn_vehicle_save(const dyn_vehicle_doc *doc, const dyn_vehicle *v, const char *path,
                     dyn_error *err)
{
    sbuf out = {0};
    if (render(doc, v, &out) != 0) {
        free(out.s);
        verr(err, path, 0, "cannot save: out of memory");
        return -1;
    }
    /* A temporary file beside the target, so that rename() is atomic. */
    size_t plen = strlen(path);
    char *tmp = malloc(plen + 16);
    if (!tmp) {
        free(out.s);
        verr(err, path, 0, "cannot save: out of memory");
        return -1;
    }
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    snprintf(tmp, plen + 16, "%.*s.%s.XXXXXX", (int)dirlen, path, path + dirlen);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        int e = errno;
        verr(err, path, 0, "cannot save: cannot create a temporary file beside it: %s",
             strerror(e));
        free(out.s);
        free(tmp);
        return -1;
    }
    /* Keep the old file's permissions; a new file gets rw-r--r--. */
    struct stat st;
    mode_t mode = stat(path, &st) == 0 ? (st.st_mode & 07777) : 0644;
    int rc = 0, e = 0;
    if (fchmod(fd, mode) != 0 || write_all(fd, out.s, out.len) != 0 || fsync(fd) != 0)
        rc = -1, e = errno;
    if (close(fd) != 0 && rc == 0)
        rc = -1, e = errno;
    if (rc == 0 && rename(tmp, path) != 0)
        rc = -1, e = errno;
    if (rc != 0) {
        unlink(tmp);
        verr(err, path, 0, "cannot save: %s (the old file, if any, is unchanged)", strerror(e));
    } else {
        /* Make the rename itself durable. */
        char *dir = strndup(path, dirlen ? dirlen : 1);
        if (dir) {
            int dfd = open(dirlen ? dir : ".", O_RDONLY);
            if (dfd >= 0) {
                (void)fsync(dfd);
                close(dfd);
            }
            free(dir);
        }
    }
    free(out.s);
    free(tmp);
    return rc;
}
