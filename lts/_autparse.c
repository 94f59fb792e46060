/*
 * lts._autparse: the transition lines of an Aldebaran .aut file, parsed in C.
 *
 * The pure-Python reader of lts/_autstream.py is the reference twin; this
 * module only makes the common case fast. It accepts exactly the lines that
 * the regular expression lts._autgrammar.TRANSITION accepts, and stops at
 * any other line (or at a number out of range, a transition beyond the
 * declared count, a label that is not UTF-8, a line longer than the limit),
 * leaving that line to Python, which says what is wrong with it.
 *
 * Parser(n_states, n_transitions, line_limit)
 *     The state of one read: the header's counts and the labels seen so far.
 *
 * Parser.feed(buffer, start, end, src, act, dst, count, line)
 *         -> (pos, count, line, status)
 *     Parses the complete lines (each ending in LF) of buffer[start:end],
 *     writing transition k into src[k], act[k], dst[k] (int32 buffers) from
 *     k = count on. ``line`` is the 1-based number of the line at ``start``.
 *     Returns where it stopped (``pos``, ``line``: the line there) and why:
 *     0 no complete line is left, 1 the line at ``pos`` is not one it
 *     accepts, 2 the arrays are full.
 *
 * Parser.intern(raw) -> int
 *     The number of the label ``raw`` (bytes, valid UTF-8: the caller
 *     checked), numbering it if new.
 *
 * Parser.labels
 *     The labels as str, by number (order of first appearance).
 *
 * sort_by_source(src, act, dst) -> count
 *     Sorts transitions given in source order by (source, action, target)
 *     and drops repeats, in place (see its comment); -1 if not in source order.
 *
 * count_touched(n, initial, src, dst) -> count
 *     How many states are touched by some transition (or are initial).
 *
 * Labels are numbered through an open-addressing hash table over a byte
 * arena, so no Python object is made per line; a new label is decoded once.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

#define MAX_DIGITS 18 /* more cannot be a state number (and would overflow) */

typedef struct {
    uint64_t hash;
    uint64_t head[2]; /* the first 16 bytes, zero-padded: all of a short label */
    Py_ssize_t offset; /* into the arena */
    Py_ssize_t length;
    int32_t id; /* -1: empty slot */
} slot;

typedef struct {
    PyObject_HEAD
    long long n_states;
    long long n_transitions;
    Py_ssize_t line_limit;
    slot *table;
    Py_ssize_t mask; /* table size - 1, a power of two minus one */
    Py_ssize_t used;
    char *arena;
    Py_ssize_t arena_size, arena_capacity;
    PyObject *labels; /* list of str */
} Parser;

/* The first 16 bytes of p[0:n], zero-padded; ``limit`` is the end of the
 * readable memory, so that 16 bytes are loaded at once where there is room. */
static inline void head_words(const char *p, Py_ssize_t n, const char *limit, uint64_t w[2])
{
    if (limit - p >= 16) {
        memcpy(w, p, 16);
        if (n < 8) {
            w[0] &= n ? ~0ULL >> (64 - 8 * n) : 0;
            w[1] = 0;
        } else if (n < 16) {
            w[1] &= n > 8 ? ~0ULL >> (64 - 8 * (n - 8)) : 0;
        }
        return;
    }
    w[0] = w[1] = 0;
    memcpy(w, p, (size_t)(n < 16 ? n : 16));
}

/* A label of at most 16 bytes is its length and two words: hashed and
 * compared as such, without a pass over its bytes. */
static inline uint64_t hash_short(const uint64_t w[2], Py_ssize_t n)
{
    uint64_t h = (w[0] ^ ((uint64_t)n << 56)) * 0x9E3779B97F4A7C15ULL;
    h ^= (w[1] + 0xBF58476D1CE4E5B9ULL) * 0x94D049BB133111EBULL;
    return h ^ (h >> 29);
}

static uint64_t hash_bytes(const char *p, Py_ssize_t n)
{
    uint64_t h = 0x9E3779B97F4A7C15ULL ^ (uint64_t)n;
    while (n >= 8) {
        uint64_t w;
        memcpy(&w, p, 8);
        h = (h ^ w) * 0xBF58476D1CE4E5B9ULL;
        h ^= h >> 29;
        p += 8;
        n -= 8;
    }
    if (n > 0) {
        uint64_t w = 0;
        memcpy(&w, p, (size_t)n);
        h = (h ^ w) * 0x94D049BB133111EBULL;
        h ^= h >> 31;
    }
    h *= 0xD6E8FEB86659FD93ULL;
    return h ^ (h >> 32);
}

static int grow_table(Parser *self)
{
    Py_ssize_t size = (self->mask + 1) * 2;
    slot *table = PyMem_Malloc((size_t)size * sizeof(slot));
    if (table == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t i = 0; i < size; i++) {
        table[i].id = -1;
    }
    for (Py_ssize_t i = 0; i <= self->mask; i++) {
        slot *s = &self->table[i];
        if (s->id < 0) {
            continue;
        }
        Py_ssize_t j = (Py_ssize_t)(s->hash & (uint64_t)(size - 1));
        while (table[j].id >= 0) {
            j = (j + 1) & (size - 1);
        }
        table[j] = *s;
    }
    PyMem_Free(self->table);
    self->table = table;
    self->mask = size - 1;
    return 0;
}

/* The number of the label p[0:n]; a new one is decoded (strictly, as UTF-8)
 * and numbered. Returns -1 with an exception set on failure, -2 (no
 * exception) when a new label is not UTF-8. */
static int32_t intern(Parser *self, const char *p, Py_ssize_t n, const char *limit)
{
    uint64_t w[2];
    head_words(p, n, limit, w);
    int is_short = n <= 16;
    uint64_t h = is_short ? hash_short(w, n) : hash_bytes(p, n);
    Py_ssize_t j = (Py_ssize_t)(h & (uint64_t)self->mask);
    for (;;) {
        slot *s = &self->table[j];
        if (s->id < 0) {
            break;
        }
        if (s->hash == h && s->length == n && s->head[0] == w[0] && s->head[1] == w[1] &&
            (is_short || memcmp(self->arena + s->offset, p, (size_t)n) == 0)) {
            return s->id;
        }
        j = (j + 1) & self->mask;
    }
    if (PyList_GET_SIZE(self->labels) >= INT32_MAX) {
        PyErr_SetString(PyExc_OverflowError, "more labels than int32 numbers");
        return -1;
    }
    PyObject *text = PyUnicode_DecodeUTF8(p, n, "strict");
    if (text == NULL) {
        if (PyErr_ExceptionMatches(PyExc_UnicodeDecodeError)) {
            PyErr_Clear();
            return -2;
        }
        return -1;
    }
    int32_t id = (int32_t)PyList_GET_SIZE(self->labels);
    if (PyList_Append(self->labels, text) < 0) {
        Py_DECREF(text);
        return -1;
    }
    Py_DECREF(text);
    if (self->arena_size + n > self->arena_capacity) {
        Py_ssize_t capacity = self->arena_capacity ? self->arena_capacity : 4096;
        while (self->arena_size + n > capacity) {
            capacity *= 2;
        }
        char *arena = PyMem_Realloc(self->arena, (size_t)capacity);
        if (arena == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        self->arena = arena;
        self->arena_capacity = capacity;
    }
    memcpy(self->arena + self->arena_size, p, (size_t)n);
    slot *s = &self->table[j];
    s->hash = h;
    s->head[0] = w[0];
    s->head[1] = w[1];
    s->offset = self->arena_size;
    s->length = n;
    s->id = id;
    self->arena_size += n;
    self->used++;
    if (2 * self->used > self->mask + 1 && grow_table(self) < 0) {
        return -1;
    }
    return id;
}

#define BLANK(c) ((c) == ' ' || (c) == '\t')
#define DIGIT(c) ((unsigned char)((c) - '0') < 10)

/* SWAR (eight bytes at a time) digits: a flag (0x80) in each byte of w that
 * is not an ASCII digit, computed without carries between bytes. */
static inline uint64_t non_digits(uint64_t w)
{
    uint64_t hi = (w & 0xF0F0F0F0F0F0F0F0ULL) ^ 0x3030303030303030ULL;
    uint64_t lo = ((w & 0x0F0F0F0F0F0F0F0FULL) + 0x0606060606060606ULL) & 0x1010101010101010ULL;
    uint64_t bad = hi | lo;
    return (((bad & 0x7F7F7F7F7F7F7F7FULL) + 0x7F7F7F7F7F7F7F7FULL) | bad) & 0x8080808080808080ULL;
}

/* The value of the c (1..8) digit bytes at the start of w (the first byte,
 * the lowest, is the most significant digit). */
static inline long long digits_value(uint64_t w, int c)
{
    w <<= 8 * (8 - c); /* the bytes shifted in are leading zeros */
    w &= 0x0F0F0F0F0F0F0F0FULL;
    w = (w * 10 + (w >> 8)) & 0x00FF00FF00FF00FFULL;
    w = (w * 100 + (w >> 16)) & 0x0000FFFF0000FFFFULL;
    w = w * 10000 + (w >> 32);
    return (long long)(w & 0xFFFFFFFFULL);
}

#if defined(__GNUC__) || defined(__clang__)
#define CTZ(x) __builtin_ctzll(x)
#define CLZ(x) __builtin_clzll(x)
#define HAVE_SWAR 1
#else
#define HAVE_SWAR 0
#endif

/* Recognise one line p[0:e-p] (its LF excluded):
 *   [ \t]*\([ \t]*(\d+)[ \t]*,[ \t]*(label)[ \t]*,[ \t]*(\d+)[ \t]*\)[ \t]*\r?
 * with label "[^\r\n]*" (the closing quote the last quote of the line) or
 * bare [^",\r\n \t](?:[^",\r\n]*[^",\r\n \t])?. Sets the numbers and the
 * label's bounds (without quotes); returns 0 if the line is not one. */
static int recognise(const char *p, const char *e, long long *source, long long *target,
                     const char **label, const char **label_end)
{
    const char *q = p;
    while (q < e && BLANK(*q)) q++;
    if (q == e || *q != '(') return 0;
    q++;
    while (q < e && BLANK(*q)) q++;
    const char *digits = q;
    long long v = 0;
#if HAVE_SWAR
    if (e - q >= 8) {
        uint64_t w;
        memcpy(&w, q, 8);
        uint64_t flags = non_digits(w);
        int c = flags ? CTZ(flags) >> 3 : 8;
        if (c == 0) return 0;
        v = digits_value(w, c);
        q += c;
    }
#endif
    while (q < e && DIGIT(*q)) {
        if (q - digits >= MAX_DIGITS) return 0;
        v = 10 * v + (*q - '0');
        q++;
    }
    if (q == digits) return 0;
    *source = v;
    while (q < e && BLANK(*q)) q++;
    if (q == e || *q != ',') return 0;
    q++; /* after the first comma */

    const char *r = e;
    if (r > q && r[-1] == '\r') r--;
    while (r > q && BLANK(r[-1])) r--;
    if (r == q || r[-1] != ')') return 0;
    r--;
    while (r > q && BLANK(r[-1])) r--;
    const char *digits_end = r;
#if HAVE_SWAR
    if (r - 8 >= q) { /* q - 1 is the first comma: no digit run reaches below q */
        uint64_t w;
        memcpy(&w, r - 8, 8);
        uint64_t flags = non_digits(w);
        int c = flags ? CLZ(flags) >> 3 : 8;
        if (c == 0) return 0;
        if (c < 8) { /* the whole number: no digit before it */
            *target = digits_value(w >> (8 * (8 - c)), c);
            r -= c;
            goto target_done;
        }
    }
#endif
    while (r > q && DIGIT(r[-1])) r--;
    if (r == digits_end || digits_end - r > MAX_DIGITS) return 0;
    v = 0;
    for (const char *d = r; d < digits_end; d++) v = 10 * v + (*d - '0');
    *target = v;
#if HAVE_SWAR
target_done:
#endif
    while (r > q && BLANK(r[-1])) r--;
    if (r == q || r[-1] != ',') return 0; /* no second comma */
    r--;                                  /* at the last comma */

    const char *lo = q, *hi = r;
    while (lo < hi && BLANK(*lo)) lo++;
    while (hi > lo && BLANK(hi[-1])) hi--;
    if (lo == hi) return 0;
    if (*lo == '"') {
        if (hi - lo < 2 || hi[-1] != '"') return 0;
        lo++;
        hi--;
        if (memchr(lo, '\r', (size_t)(hi - lo)) != NULL) return 0;
    } else {
        for (const char *c = lo; c < hi; c++) {
            if (*c == '"' || *c == ',' || *c == '\r') return 0;
        }
    }
    *label = lo;
    *label_end = hi;
    return 1;
}

static int get_ints(PyObject *obj, Py_buffer *view, const char *name)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        return -1;
    }
    const char *f = view->format;
    if (f != NULL && (f[0] == '<' || f[0] == '=' || f[0] == '@')) f++;
    if (view->itemsize != 4 || f == NULL || (strcmp(f, "i") != 0 && strcmp(f, "l") != 0) ||
        view->ndim != 1) {
        PyErr_Format(PyExc_TypeError, "%s must be a one-dimensional int32 array", name);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static PyObject *Parser_feed(Parser *self, PyObject *args)
{
    PyObject *buffer, *src_obj, *act_obj, *dst_obj;
    Py_ssize_t start, end, count;
    long long line;
    if (!PyArg_ParseTuple(args, "OnnOOOnL:feed", &buffer, &start, &end, &src_obj, &act_obj,
                          &dst_obj, &count, &line)) {
        return NULL;
    }
    if (self->table == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Parser is not initialised");
        return NULL;
    }
    Py_buffer data, bs, ba, bd;
    if (PyObject_GetBuffer(buffer, &data, PyBUF_SIMPLE) < 0) return NULL;
    if (get_ints(src_obj, &bs, "src") < 0) goto fail_data;
    if (get_ints(act_obj, &ba, "act") < 0) goto fail_src;
    if (get_ints(dst_obj, &bd, "dst") < 0) goto fail_act;
    Py_ssize_t capacity = bs.shape[0];
    if (ba.shape[0] < capacity) capacity = ba.shape[0];
    if (bd.shape[0] < capacity) capacity = bd.shape[0];
    if (start < 0 || end > data.len || start > end || count < 0 || count > capacity) {
        PyErr_SetString(PyExc_ValueError, "feed: bounds out of range");
        goto fail;
    }
    const char *base = (const char *)data.buf;
    int32_t *src = (int32_t *)bs.buf, *act = (int32_t *)ba.buf, *dst = (int32_t *)bd.buf;
    const char *p = base + start, *stop = base + end;
    int status = 0;
    for (;;) {
        const char *e = memchr(p, '\n', (size_t)(stop - p));
        if (e == NULL) {
            status = 0;
            break;
        }
        long long s, t;
        const char *lo, *hi;
        if (e - p > self->line_limit || !recognise(p, e, &s, &t, &lo, &hi) ||
            s >= self->n_states || t >= self->n_states || count >= self->n_transitions) {
            status = 1;
            break;
        }
        if (count == capacity) {
            status = 2;
            break;
        }
        int32_t id = intern(self, lo, hi - lo, stop);
        if (id == -1) goto fail;
        if (id == -2) {
            status = 1; /* a new label that is not UTF-8 */
            break;
        }
        src[count] = (int32_t)s;
        act[count] = id;
        dst[count] = (int32_t)t;
        count++;
        line++;
        p = e + 1;
    }
    PyBuffer_Release(&bd);
    PyBuffer_Release(&ba);
    PyBuffer_Release(&bs);
    PyBuffer_Release(&data);
    return Py_BuildValue("nnLi", (Py_ssize_t)(p - base), count, line, status);
fail:
    PyBuffer_Release(&bd);
fail_act:
    PyBuffer_Release(&ba);
fail_src:
    PyBuffer_Release(&bs);
fail_data:
    PyBuffer_Release(&data);
    return NULL;
}

static PyObject *Parser_intern(Parser *self, PyObject *arg)
{
    if (self->table == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Parser is not initialised");
        return NULL;
    }
    Py_buffer raw;
    if (PyObject_GetBuffer(arg, &raw, PyBUF_SIMPLE) < 0) return NULL;
    const char *raw_start = (const char *)raw.buf;
    int32_t id = intern(self, raw_start, raw.len, raw_start + raw.len);
    PyBuffer_Release(&raw);
    if (id == -1) return NULL;
    if (id == -2) {
        PyErr_SetString(PyExc_ValueError, "the label is not UTF-8");
        return NULL;
    }
    return PyLong_FromLong(id);
}

static int Parser_init(Parser *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"n_states", "n_transitions", "line_limit", NULL};
    long long n_states, n_transitions;
    Py_ssize_t line_limit;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "LLn:Parser", kwlist, &n_states, &n_transitions,
                                     &line_limit)) {
        return -1;
    }
    if (n_states < 0 || n_states > INT32_MAX || n_transitions < 0 || line_limit < 0) {
        PyErr_SetString(PyExc_ValueError, "Parser: counts out of range");
        return -1;
    }
    if (self->table != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Parser is already initialised");
        return -1;
    }
    self->n_states = n_states;
    self->n_transitions = n_transitions;
    self->line_limit = line_limit;
    self->mask = 63;
    self->table = PyMem_Malloc(64 * sizeof(slot));
    if (self->table == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (int i = 0; i < 64; i++) self->table[i].id = -1;
    self->labels = PyList_New(0);
    return self->labels == NULL ? -1 : 0;
}

static void Parser_dealloc(Parser *self)
{
    PyMem_Free(self->table);
    PyMem_Free(self->arena);
    Py_XDECREF(self->labels);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *Parser_labels(Parser *self, void *closure)
{
    (void)closure;
    if (self->labels == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Parser is not initialised");
        return NULL;
    }
    return PyList_GetSlice(self->labels, 0, PyList_GET_SIZE(self->labels));
}

/* Insertion sort for short runs, the C library's qsort for long ones. */
static int compare_keys(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static void sort_keys(uint64_t *k, Py_ssize_t n)
{
    if (n > 32) {
        qsort(k, (size_t)n, sizeof(uint64_t), compare_keys);
        return;
    }
    for (Py_ssize_t i = 1; i < n; i++) {
        uint64_t v = k[i];
        Py_ssize_t j = i;
        while (j > 0 && k[j - 1] > v) {
            k[j] = k[j - 1];
            j--;
        }
        k[j] = v;
    }
}

/* sort_by_source(src, act, dst) -> count
 * For transitions already in nondecreasing source order (as tools write
 * .aut files), sorts each source's run by (action, target) and drops repeated
 * triples, in place; returns how many are kept (the arrays' first ``count``
 * entries), or -1 without touching anything when the sources are not in
 * order. Memory: one run's keys. */
static PyObject *sort_by_source(PyObject *module, PyObject *args)
{
    (void)module;
    PyObject *src_obj, *act_obj, *dst_obj;
    if (!PyArg_ParseTuple(args, "OOO:sort_by_source", &src_obj, &act_obj, &dst_obj)) return NULL;
    Py_buffer bs, ba, bd;
    if (get_ints(src_obj, &bs, "src") < 0) return NULL;
    if (get_ints(act_obj, &ba, "act") < 0) {
        PyBuffer_Release(&bs);
        return NULL;
    }
    if (get_ints(dst_obj, &bd, "dst") < 0) {
        PyBuffer_Release(&ba);
        PyBuffer_Release(&bs);
        return NULL;
    }
    Py_ssize_t m = bs.shape[0];
    PyObject *result = NULL;
    uint64_t *keys = NULL;
    if (ba.shape[0] != m || bd.shape[0] != m) {
        PyErr_SetString(PyExc_ValueError, "sort_by_source: arrays of different lengths");
        goto done;
    }
    int32_t *src = (int32_t *)bs.buf, *act = (int32_t *)ba.buf, *dst = (int32_t *)bd.buf;
    for (Py_ssize_t i = 1; i < m; i++) {
        if (src[i] < src[i - 1]) {
            result = PyLong_FromLong(-1);
            goto done;
        }
    }
    Py_ssize_t capacity = 0, w = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t lo = 0; lo < m;) {
        Py_ssize_t hi = lo + 1;
        while (hi < m && src[hi] == src[lo]) hi++;
        Py_ssize_t n = hi - lo;
        int32_t s = src[lo];
        if (n > capacity) {
            capacity = n > 2 * capacity ? n : 2 * capacity;
            uint64_t *grown = realloc(keys, (size_t)capacity * sizeof(uint64_t));
            if (grown == NULL) {
                capacity = -1;
                break;
            }
            keys = grown;
        }
        for (Py_ssize_t i = 0; i < n; i++) {
            keys[i] = ((uint64_t)(uint32_t)act[lo + i] << 32) | (uint32_t)dst[lo + i];
        }
        sort_keys(keys, n);
        for (Py_ssize_t i = 0; i < n; i++) {
            if (i > 0 && keys[i] == keys[i - 1]) continue;
            src[w] = s;
            act[w] = (int32_t)(keys[i] >> 32);
            dst[w] = (int32_t)(keys[i] & 0xFFFFFFFFu);
            w++;
        }
        lo = hi;
    }
    Py_END_ALLOW_THREADS
    if (capacity < 0) {
        PyErr_NoMemory();
        goto done;
    }
    result = PyLong_FromSsize_t(w);
done:
    free(keys);
    PyBuffer_Release(&bd);
    PyBuffer_Release(&ba);
    PyBuffer_Release(&bs);
    return result;
}

/* count_touched(n, initial, src, dst) -> how many of the states 0..n-1 are
 * the initial state or a source or target of some transition (all in range:
 * the parser checked). Memory: one byte per state. */
static PyObject *count_touched(PyObject *module, PyObject *args)
{
    (void)module;
    Py_ssize_t n, initial;
    PyObject *src_obj, *dst_obj;
    if (!PyArg_ParseTuple(args, "nnOO:count_touched", &n, &initial, &src_obj, &dst_obj)) return NULL;
    if (n < 0 || initial < 0 || initial >= n) {
        PyErr_SetString(PyExc_ValueError, "count_touched: initial out of range");
        return NULL;
    }
    Py_buffer bs, bd;
    if (get_ints(src_obj, &bs, "src") < 0) return NULL;
    if (get_ints(dst_obj, &bd, "dst") < 0) {
        PyBuffer_Release(&bs);
        return NULL;
    }
    unsigned char *mask = calloc((size_t)n, 1);
    PyObject *result = NULL;
    if (mask == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    const int32_t *arrays[2] = {(const int32_t *)bs.buf, (const int32_t *)bd.buf};
    Py_ssize_t lengths[2] = {bs.shape[0], bd.shape[0]};
    for (int k = 0; k < 2; k++) {
        for (Py_ssize_t i = 0; i < lengths[k]; i++) {
            int32_t v = arrays[k][i];
            if (v < 0 || v >= n) {
                PyErr_SetString(PyExc_ValueError, "count_touched: a state out of range");
                goto done;
            }
            mask[v] = 1;
        }
    }
    mask[initial] = 1;
    Py_ssize_t count = 0;
    for (Py_ssize_t i = 0; i < n; i++) count += mask[i];
    result = PyLong_FromSsize_t(count);
done:
    free(mask);
    PyBuffer_Release(&bd);
    PyBuffer_Release(&bs);
    return result;
}

static PyMethodDef module_methods[] = {
    {"sort_by_source", sort_by_source, METH_VARARGS,
     "sort_by_source(src, act, dst) -> count kept, or -1 if not in source order"},
    {"count_touched", count_touched, METH_VARARGS,
     "count_touched(n, initial, src, dst) -> states touched by a transition or initial"},
    {NULL, NULL, 0, NULL},
};

static PyMethodDef Parser_methods[] = {
    {"feed", (PyCFunction)Parser_feed, METH_VARARGS,
     "feed(buffer, start, end, src, act, dst, count, line) -> (pos, count, line, status)"},
    {"intern", (PyCFunction)Parser_intern, METH_O, "intern(raw) -> the label's number"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Parser_getset[] = {
    {"labels", (getter)Parser_labels, NULL, "the labels by number", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject ParserType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "lts._autparse.Parser",
    .tp_basicsize = sizeof(Parser),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The state of one .aut read: the header's counts and the labels seen.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Parser_init,
    .tp_dealloc = (destructor)Parser_dealloc,
    .tp_methods = Parser_methods,
    .tp_getset = Parser_getset,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "lts._autparse", "The transition lines of .aut files, parsed in C.", -1,
    module_methods,
};

PyMODINIT_FUNC PyInit__autparse(void)
{
    if (PyType_Ready(&ParserType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&ParserType);
    if (PyModule_AddObject(m, "Parser", (PyObject *)&ParserType) < 0) {
        Py_DECREF(&ParserType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
