/*
 * lts._explore: the inner loops of lts.explore and lts.explore_arrays, compiled.
 *
 * Each function has a pure-Python twin in lts/_search.py (object states),
 * lts/_codes.py (int64 codes) or lts/_partition.py (the stable hash), held to
 * it by tests/lts/test_explore_twins.py; lts uses the twin where this module
 * cannot be built. Statuses and records are the same on both sides.
 *
 * Tape()
 *     The transitions of a breadth-first search in the order the successor
 *     function gave them: for each expanded state (in discovery order) the
 *     number of its recorded transitions, and for each transition its target
 *     index, action number and probability (NaN for a pair, allocated once
 *     the first triple comes). arrays() returns them as bytes.
 *
 * expand(tape, successors, key, index, labels, reps, act_index, act_labels,
 *        lo, hi, limit, real)
 *     Expands the states lo..hi-1 of ``labels`` (``reps`` holds the states
 *     to call ``successors`` on when key= is given, else None), consuming
 *     each successor iterable lazily: a state whose new successors would make
 *     more than ``limit`` states (limit >= 0) is cut at once, its partial
 *     records undone. Returns a status tuple (code, i, details...): see the
 *     codes below. ``real(p)`` converts a probability of an uncommon type to
 *     a float, or returns None if it is not a real number.
 *
 * verify(tape, labels)
 *     The first i whose label's hash is no longer the one noted when it was
 *     stored (a state changed after it was stored), or -1.
 *
 * sort_segments(cnt, act, dst, prob)
 *     Sorts each state's transitions by (action, target) in place and merges
 *     repeats (adding their probabilities); returns the new total.
 *
 * intern_codes(table, codes, n, s0, b, index, action, nxt, src, act, dst,
 *              out_ptr, m, limit, n_actions)
 *     One batch of lts.explore_arrays: the candidates of the sources
 *     s0..s0+b-1, grouped by source (stably), are looked up in (or added to)
 *     an open-addressing table of uint32 slots (index + 1 and a tag, 0 =
 *     empty) keyed by ``codes[index]``, and each source's transitions are
 *     written sorted by (action, target), without repeats, with the CSR
 *     offset after each source. Returns (status, n, m, detail): status 0
 *     done, 1 the source ``detail`` cut by ``limit``, 2 or 3 a bad index or
 *     action id at position ``detail``.
 *
 * Buffer(format, capacity=0)
 *     A growable array ("q", "i" or "I") that realloc grows without a copy
 *     and without filling it (numpy's resize zero-fills).
 *
 * rehash(table, codes, n)
 *     Fills an empty table with codes[0..n-1].
 *
 * stable_hash(x, fallback)
 *     A 64-bit hash of a state that is the same in every process (Python's
 *     hash of str and bytes is salted per process); ``fallback(x)`` hashes
 *     values of other types.
 *
 * intern_labels(index, labels, keys), owners(keys, parts, fallback)
 *     For a partition of a parallel search: the index of each key (new ones
 *     stored at the end of ``labels``), and the partition of each key.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__GNUC__) || defined(__clang__)
#define PREFETCH(p) __builtin_prefetch(p)
#define PREFETCH_W(p) __builtin_prefetch((p), 1)
#else
#define PREFETCH(p) ((void)0)
#define PREFETCH_W(p) ((void)0)
#endif

/* Status codes of expand() (lts/_search.py names them). */
enum {
    DONE = 0,
    CUT = 1,
    RAISED = 2,
    MALFORMED = 3,
    UNHASHABLE_STATE = 4,
    UNHASHABLE_ACTION = 5,
    BAD_PROBABILITY = 6,
    MIXED = 7,
    SUM = 8,
    MUTATED = 9,
};

/* How far a pair's probabilities may be from 1 (reversibility.probability's SUM_TOLERANCE). */
#define SUM_TOLERANCE 1e-9

/* ------------------------------------------------------------------ the tape */

typedef struct {
    PyObject_HEAD
    int32_t *dst, *act;
    double *prob; /* NULL until the first triple */
    Py_ssize_t m, cap;
    int32_t *cnt;
    Py_ssize_t expanded, ccap;
    Py_hash_t *hashes; /* of every state's label, when it was stored */
    Py_ssize_t nh, hcap;
} Tape;

static void tape_dealloc(Tape *t)
{
    PyMem_Free(t->dst);
    PyMem_Free(t->act);
    PyMem_Free(t->prob);
    PyMem_Free(t->cnt);
    PyMem_Free(t->hashes);
    Py_TYPE(t)->tp_free((PyObject *)t);
}

static PyObject *tape_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, ":Tape", kwlist))
        return NULL;
    Tape *t = (Tape *)type->tp_alloc(type, 0);
    return (PyObject *)t;
}

static int tape_reserve(Tape *t, Py_ssize_t more)
{
    if (t->m + more <= t->cap)
        return 0;
    Py_ssize_t cap = t->cap ? t->cap : 4096;
    while (cap < t->m + more)
        cap *= 2;
    int32_t *dst = PyMem_Realloc(t->dst, (size_t)cap * sizeof(int32_t));
    if (dst == NULL)
        goto nomem;
    t->dst = dst;
    int32_t *act = PyMem_Realloc(t->act, (size_t)cap * sizeof(int32_t));
    if (act == NULL)
        goto nomem;
    t->act = act;
    if (t->prob != NULL) {
        double *prob = PyMem_Realloc(t->prob, (size_t)cap * sizeof(double));
        if (prob == NULL)
            goto nomem;
        t->prob = prob;
    }
    t->cap = cap;
    return 0;
nomem:
    PyErr_NoMemory();
    return -1;
}

static int tape_start_prob(Tape *t)
{
    Py_ssize_t cap = t->cap ? t->cap : 1;
    t->prob = PyMem_Malloc((size_t)cap * sizeof(double));
    if (t->prob == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t e = 0; e < t->m; e++)
        t->prob[e] = NAN;
    return 0;
}

static int tape_count(Tape *t, int32_t c)
{
    if (t->expanded == t->ccap) {
        Py_ssize_t ccap = t->ccap ? 2 * t->ccap : 1024;
        int32_t *cnt = PyMem_Realloc(t->cnt, (size_t)ccap * sizeof(int32_t));
        if (cnt == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        t->cnt = cnt;
        t->ccap = ccap;
    }
    t->cnt[t->expanded++] = c;
    return 0;
}

static int tape_hash(Tape *t, Py_hash_t h)
{
    if (t->nh == t->hcap) {
        Py_ssize_t hcap = t->hcap ? 2 * t->hcap : 1024;
        Py_hash_t *hashes = PyMem_Realloc(t->hashes, (size_t)hcap * sizeof(Py_hash_t));
        if (hashes == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        t->hashes = hashes;
        t->hcap = hcap;
    }
    t->hashes[t->nh++] = h;
    return 0;
}

/* Note the hashes of states stored before the search (the initial ones). */
static PyObject *tape_hash_states(Tape *t, PyObject *labels)
{
    PyObject *it = PyObject_GetIter(labels), *x;
    if (it == NULL)
        return NULL;
    while ((x = PyIter_Next(it)) != NULL) {
        Py_hash_t h = PyObject_Hash(x);
        Py_DECREF(x);
        if ((h == -1 && PyErr_Occurred()) || tape_hash(t, h) < 0) {
            Py_DECREF(it);
            return NULL;
        }
    }
    Py_DECREF(it);
    if (PyErr_Occurred())
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *as_bytes(const void *data, Py_ssize_t size)
{
    return PyBytes_FromStringAndSize(data != NULL ? (const char *)data : "", data != NULL ? size : 0);
}

static PyObject *tape_arrays(Tape *t, PyObject *Py_UNUSED(ignored))
{
    PyObject *prob;
    if (t->prob != NULL)
        prob = as_bytes(t->prob, t->m * (Py_ssize_t)sizeof(double));
    else
        prob = Py_NewRef(Py_None);
    if (prob == NULL)
        return NULL;
    return Py_BuildValue("(NNNN)", as_bytes(t->cnt, t->expanded * (Py_ssize_t)sizeof(int32_t)),
                         as_bytes(t->dst, t->m * (Py_ssize_t)sizeof(int32_t)),
                         as_bytes(t->act, t->m * (Py_ssize_t)sizeof(int32_t)), prob);
}

static PyObject *tape_get_m(Tape *t, void *Py_UNUSED(c)) { return PyLong_FromSsize_t(t->m); }
static PyObject *tape_get_expanded(Tape *t, void *Py_UNUSED(c))
{
    return PyLong_FromSsize_t(t->expanded);
}
static PyObject *tape_get_probabilistic(Tape *t, void *Py_UNUSED(c))
{
    return PyBool_FromLong(t->prob != NULL);
}

static PyMethodDef tape_methods[] = {
    {"arrays", (PyCFunction)tape_arrays, METH_NOARGS,
     "(cnt, dst, act, prob): the records as bytes (prob None without triples)."},
    {"hash_states", (PyCFunction)tape_hash_states, METH_O,
     "Note the hashes of states stored before the search."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef tape_getset[] = {
    {"m", (getter)tape_get_m, NULL, "transitions recorded", NULL},
    {"expanded", (getter)tape_get_expanded, NULL, "states expanded", NULL},
    {"probabilistic", (getter)tape_get_probabilistic, NULL, "whether a triple came", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject TapeType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "lts._explore.Tape",
    .tp_basicsize = sizeof(Tape),
    .tp_dealloc = (destructor)tape_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The transitions of a search, in the order they were given.",
    .tp_methods = tape_methods,
    .tp_getset = tape_getset,
    .tp_new = tape_new,
};

/* ------------------------------------------------------------------ expand */

/* One outcome of a state that gave a triple: for the per-pair checks. */
typedef struct {
    int32_t act;
    int32_t triple;
    double p;
    Py_ssize_t idx;
} outcome;

typedef struct {
    outcome *data;
    Py_ssize_t size, cap;
} outcomes;

static int outcomes_push(outcomes *o, int32_t act, int triple, double p)
{
    if (o->size == o->cap) {
        Py_ssize_t cap = o->cap ? 2 * o->cap : 64;
        outcome *data = PyMem_Realloc(o->data, (size_t)cap * sizeof(outcome));
        if (data == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        o->data = data;
        o->cap = cap;
    }
    o->data[o->size].act = act;
    o->data[o->size].triple = triple;
    o->data[o->size].p = p;
    o->data[o->size].idx = o->size;
    o->size++;
    return 0;
}

static int by_act_then_idx(const void *x, const void *y)
{
    const outcome *a = x, *b = y;
    if (a->act != b->act)
        return a->act < b->act ? -1 : 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

/* The first bad pair of a state's outcomes (in order of each action's first
 * outcome): sets *act, *code (MIXED or SUM) and *total; returns 1, or 0 if
 * every pair is fine. The outcomes are reordered. */
static int first_bad_pair(outcomes *o, int32_t *act, int *code, double *total)
{
    qsort(o->data, (size_t)o->size, sizeof(outcome), by_act_then_idx);
    Py_ssize_t best = -1;
    for (Py_ssize_t g = 0; g < o->size;) {
        Py_ssize_t h = g;
        int pairs = 0, triples = 0;
        double sum = 0.0;
        while (h < o->size && o->data[h].act == o->data[g].act) {
            if (o->data[h].triple) {
                triples = 1;
                sum += o->data[h].p;
            }
            else
                pairs = 1;
            h++;
        }
        int bad = 0, c = 0;
        if (pairs && triples) {
            bad = 1;
            c = MIXED;
        }
        else if (triples && fabs(sum - 1.0) > SUM_TOLERANCE) {
            bad = 1;
            c = SUM;
        }
        if (bad && (best < 0 || o->data[g].idx < best)) {
            best = o->data[g].idx;
            *act = o->data[g].act;
            *code = c;
            *total = sum;
        }
        g = h;
    }
    return best >= 0;
}

/* The exception being raised, normalised, with its traceback attached. */
static PyObject *fetch_exception(void)
{
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_NormalizeException(&type, &value, &tb);
    if (tb != NULL && value != NULL)
        PyException_SetTraceback(value, tb);
    Py_XDECREF(type);
    Py_XDECREF(tb);
    if (value == NULL)
        value = Py_NewRef(Py_None);
    return value;
}

/* Whether the pending exception is an Exception (reported as a status); other
 * BaseExceptions (KeyboardInterrupt, SystemExit) propagate. */
static int catchable(void) { return PyErr_ExceptionMatches(PyExc_Exception); }

/* The number of an action label, numbering a new one; -1 with an exception set. */
static long intern_action(PyObject *act_index, PyObject *act_labels, PyObject *a)
{
    Py_ssize_t next = PyList_GET_SIZE(act_labels);
    PyObject *number = PyLong_FromSsize_t(next);
    if (number == NULL)
        return -1;
    PyObject *found = PyDict_SetDefault(act_index, a, number);
    if (found == NULL) {
        Py_DECREF(number);
        return -1;
    }
    long j;
    if (found == number) {
        if (next > INT32_MAX) {
            Py_DECREF(number);
            PyErr_SetString(PyExc_OverflowError, "more than 2**31 actions");
            return -1;
        }
        if (PyList_Append(act_labels, a) < 0) {
            Py_DECREF(number);
            return -1;
        }
        j = (long)next;
    }
    else
        j = PyLong_AsLong(found);
    Py_DECREF(number);
    return j;
}

/* A probability as a double in [0, 1]; returns 0, or 1 if it is not one (no
 * exception), or -1 with an exception set. */
static int probability(PyObject *real, PyObject *p, double *out)
{
    double v;
    if (PyFloat_CheckExact(p))
        v = PyFloat_AS_DOUBLE(p);
    else if (PyLong_CheckExact(p)) {
        v = PyLong_AsDouble(p);
        if (v == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            return 1;
        }
    }
    else {
        PyObject *f = PyObject_CallOneArg(real, p);
        if (f == NULL)
            return -1;
        if (f == Py_None) {
            Py_DECREF(f);
            return 1;
        }
        v = PyFloat_AsDouble(f);
        Py_DECREF(f);
        if (v == -1.0 && PyErr_Occurred())
            return -1;
    }
    if (!(v >= 0.0 && v <= 1.0))
        return 1;
    *out = v;
    return 0;
}

static PyObject *expand(PyObject *Py_UNUSED(module), PyObject *args)
{
    Tape *tape;
    PyObject *successors, *key, *index, *labels, *reps, *act_index, *act_labels, *real;
    Py_ssize_t lo, hi, limit;
    if (!PyArg_ParseTuple(args, "O!OOO!O!OO!O!nnnO:expand", &TapeType, &tape, &successors, &key,
                          &PyDict_Type, &index, &PyList_Type, &labels, &reps, &PyDict_Type,
                          &act_index, &PyList_Type, &act_labels, &lo, &hi, &limit, &real))
        return NULL;
    if (reps != Py_None && !PyList_Check(reps)) {
        PyErr_SetString(PyExc_TypeError, "reps must be a list or None");
        return NULL;
    }
    if (lo < 0 || hi > PyList_GET_SIZE(labels) || lo > hi || tape->expanded != lo) {
        PyErr_SetString(PyExc_ValueError, "expand: lo..hi must continue the tape");
        return NULL;
    }
    int keyed = key != Py_None;
    outcomes log = {NULL, 0, 0};
    PyObject *result = NULL, *next_idx = NULL;
    PyObject *label = NULL, *state = NULL, *it = NULL, *item = NULL, *k = NULL;
    Py_ssize_t i = lo;
    Py_ssize_t n = PyList_GET_SIZE(labels);
    next_idx = PyLong_FromSsize_t(n);
    if (next_idx == NULL)
        goto error;

    for (; i < hi; i++) {
        if (PyErr_CheckSignals() < 0)
            goto error;
        Py_ssize_t n0 = n, m0 = tape->m;
        int any_triple = 0;
        log.size = 0;
        label = Py_NewRef(PyList_GET_ITEM(labels, i));
        state = Py_NewRef(keyed ? PyList_GET_ITEM(reps, i) : label);
        Py_hash_t h0 = PyObject_Hash(label);
        if (h0 == -1 && PyErr_Occurred()) {
            if (!catchable())
                goto undo;
            PyErr_Clear();
            result = Py_BuildValue("(inOO)", MUTATED, i, Py_None, Py_None);
            goto undo;
        }
        PyObject *out = PyObject_CallOneArg(successors, state);
        if (out == NULL) {
            if (!catchable())
                goto undo;
            result = Py_BuildValue("(insN)", RAISED, i, "successors", fetch_exception());
            goto undo;
        }
        it = PyObject_GetIter(out);
        Py_DECREF(out);
        if (it == NULL) {
            if (!catchable())
                goto undo;
            result = Py_BuildValue("(insN)", RAISED, i, "successors", fetch_exception());
            goto undo;
        }
        while ((item = PyIter_Next(it)) != NULL) {
            PyObject *a, *v, *p = NULL;
            PyObject *seq = NULL;
            if (PyTuple_CheckExact(item) &&
                (PyTuple_GET_SIZE(item) == 2 || PyTuple_GET_SIZE(item) == 3)) {
                a = PyTuple_GET_ITEM(item, 0);
                v = PyTuple_GET_ITEM(item, 1);
                if (PyTuple_GET_SIZE(item) == 3)
                    p = PyTuple_GET_ITEM(item, 2);
            }
            else {
                seq = PySequence_Fast(item, "");
                if (seq == NULL) {
                    if (!catchable())
                        goto undo;
                    PyErr_Clear();
                }
                if (seq == NULL ||
                    (PySequence_Fast_GET_SIZE(seq) != 2 && PySequence_Fast_GET_SIZE(seq) != 3)) {
                    Py_XDECREF(seq);
                    result = Py_BuildValue("(inO)", MALFORMED, i, item);
                    goto undo;
                }
                a = PySequence_Fast_GET_ITEM(seq, 0);
                v = PySequence_Fast_GET_ITEM(seq, 1);
                if (PySequence_Fast_GET_SIZE(seq) == 3)
                    p = PySequence_Fast_GET_ITEM(seq, 2);
            }
            Py_INCREF(a);
            Py_INCREF(v);
            Py_XINCREF(p);
            Py_XDECREF(seq);
            /* the action */
            if (PyObject_Hash(a) == -1) {
                if (!catchable())
                    goto undo_outcome;
                result = Py_BuildValue("(inON)", UNHASHABLE_ACTION, i, a, fetch_exception());
                goto undo_outcome;
            }
            /* the probability */
            double pv = NAN;
            if (p != NULL) {
                int bad = probability(real, p, &pv);
                if (bad < 0) {
                    if (!catchable())
                        goto undo_outcome;
                    PyErr_Clear();
                    bad = 1;
                }
                if (bad) {
                    result = Py_BuildValue("(inOOO)", BAD_PROBABILITY, i, a, v, p);
                    goto undo_outcome;
                }
                if (!any_triple) {
                    any_triple = 1;
                    for (Py_ssize_t e = m0; e < tape->m; e++)
                        if (outcomes_push(&log, tape->act[e], 0, 0.0) < 0)
                            goto undo_outcome;
                }
                if (pv == 0.0) { /* not a transition, but part of its pair */
                    long aid = intern_action(act_index, act_labels, a);
                    if (aid < 0 || outcomes_push(&log, (int32_t)aid, 1, 0.0) < 0)
                        goto undo_outcome;
                    Py_DECREF(a);
                    Py_DECREF(v);
                    Py_DECREF(p);
                    Py_CLEAR(item);
                    continue;
                }
            }
            /* the state's node */
            if (keyed) {
                k = PyObject_CallOneArg(key, v);
                if (k == NULL) {
                    if (!catchable())
                        goto undo_outcome;
                    result = Py_BuildValue("(insNOO)", RAISED, i, "key", fetch_exception(), v, a);
                    goto undo_outcome;
                }
            }
            else
                k = Py_NewRef(v);
            PyObject *found = PyDict_SetDefault(index, k, next_idx);
            if (found == NULL) {
                if (!catchable())
                    goto undo_outcome;
                result = Py_BuildValue("(inOONO)", UNHASHABLE_STATE, i, v, k, fetch_exception(), a);
                goto undo_outcome;
            }
            Py_ssize_t j;
            if (found == next_idx) {
                Py_hash_t hk = PyObject_Hash(k);
                if ((hk == -1 && PyErr_Occurred()) || tape_hash(tape, hk) < 0)
                    goto undo_outcome;
                if (PyList_Append(labels, k) < 0)
                    goto undo_outcome;
                if (keyed && PyList_Append(reps, v) < 0)
                    goto undo_outcome;
                j = n++;
                Py_SETREF(next_idx, PyLong_FromSsize_t(n));
                if (next_idx == NULL)
                    goto undo_outcome;
                if (n > INT32_MAX) {
                    PyErr_SetString(PyExc_OverflowError, "more than 2**31 - 1 states");
                    goto undo_outcome;
                }
                if (limit >= 0 && n > limit) {
                    result = Py_BuildValue("(in)", CUT, i);
                    goto undo_outcome;
                }
            }
            else
                j = PyLong_AsSsize_t(found);
            long aid = intern_action(act_index, act_labels, a);
            if (aid < 0)
                goto undo_outcome;
            if (tape_reserve(tape, 1) < 0)
                goto undo_outcome;
            if (p != NULL && tape->prob == NULL && tape_start_prob(tape) < 0)
                goto undo_outcome;
            tape->dst[tape->m] = (int32_t)j;
            tape->act[tape->m] = (int32_t)aid;
            if (tape->prob != NULL)
                tape->prob[tape->m] = pv;
            tape->m++;
            if (any_triple && outcomes_push(&log, (int32_t)aid, p != NULL, pv) < 0)
                goto undo_outcome;
            Py_DECREF(a);
            Py_DECREF(v);
            Py_XDECREF(p);
            Py_CLEAR(k);
            Py_CLEAR(item);
            continue;
        undo_outcome:
            Py_DECREF(a);
            Py_DECREF(v);
            Py_XDECREF(p);
            goto undo;
        }
        if (PyErr_Occurred()) {
            if (!catchable())
                goto undo;
            result = Py_BuildValue("(insN)", RAISED, i, "successors", fetch_exception());
            goto undo;
        }
        Py_CLEAR(it);
        Py_hash_t h1 = PyObject_Hash(label);
        if (h1 == -1 && PyErr_Occurred()) {
            if (!catchable())
                goto undo;
            PyErr_Clear();
        }
        if (h1 != h0) {
            PyObject *after = h1 == -1 ? Py_NewRef(Py_None) : PyLong_FromSsize_t((Py_ssize_t)h1);
            if (after != NULL)
                result = Py_BuildValue("(innN)", MUTATED, i, (Py_ssize_t)h0, after);
            goto undo;
        }
        if (any_triple) {
            int32_t bad_act = 0;
            int code = 0;
            double total = 0.0;
            if (first_bad_pair(&log, &bad_act, &code, &total)) {
                PyObject *a = PyList_GET_ITEM(act_labels, bad_act);
                if (code == MIXED)
                    result = Py_BuildValue("(inO)", MIXED, i, a);
                else
                    result = Py_BuildValue("(inOd)", SUM, i, a, total);
                goto undo;
            }
        }
        if (tape_count(tape, (int32_t)(tape->m - m0)) < 0)
            goto undo;
        Py_CLEAR(label);
        Py_CLEAR(state);
        continue;

    undo:
        /* Leave the tape with complete states only; on a cut, forget the
         * states this one discovered (they are the last ones listed). */
        Py_CLEAR(item);
        Py_CLEAR(k);
        Py_CLEAR(it);
        tape->m = m0;
        if (tape->nh > n)
            tape->nh = n; /* a state stored by a failing outcome */
        if (result != NULL && PyLong_AsLong(PyTuple_GET_ITEM(result, 0)) == CUT) {
            tape->nh = n0;
            for (Py_ssize_t x = n0; x < n; x++)
                if (PyDict_DelItem(index, PyList_GET_ITEM(labels, x)) < 0) {
                    Py_CLEAR(result);
                    break;
                }
            if (result != NULL && PyList_SetSlice(labels, n0, n, NULL) < 0)
                Py_CLEAR(result);
            if (result != NULL && keyed && PyList_SetSlice(reps, n0, n, NULL) < 0)
                Py_CLEAR(result);
        }
        Py_CLEAR(label);
        Py_CLEAR(state);
        goto finish;
    }
    result = Py_BuildValue("(in)", DONE, hi);
    goto finish;

error:
    Py_CLEAR(result);
finish:
    Py_XDECREF(next_idx);
    PyMem_Free(log.data);
    return result;
}

/* ------------------------------------------------------------------ verify */

static PyObject *verify(PyObject *Py_UNUSED(module), PyObject *args)
{
    Tape *tape;
    PyObject *labels;
    if (!PyArg_ParseTuple(args, "O!O!:verify", &TapeType, &tape, &PyList_Type, &labels))
        return NULL;
    Py_ssize_t n = PyList_GET_SIZE(labels);
    if (n != tape->nh) {
        PyErr_SetString(PyExc_ValueError, "verify: one hash per label");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *label = PyList_GET_ITEM(labels, i);
        Py_INCREF(label);
        Py_hash_t h = PyObject_Hash(label);
        Py_DECREF(label);
        if (h == -1 && PyErr_Occurred()) {
            if (!catchable())
                return NULL;
            PyErr_Clear();
            return PyLong_FromSsize_t(i);
        }
        if (h != tape->hashes[i])
            return PyLong_FromSsize_t(i);
        if ((i & 0xFFFF) == 0 && PyErr_CheckSignals() < 0)
            return NULL;
    }
    return PyLong_FromLong(-1);
}

/* ------------------------------------------------------------------ sort_segments */

typedef struct {
    int32_t act, dst;
    double p;
    Py_ssize_t idx;
} edge;

static int by_edge(const void *x, const void *y)
{
    const edge *a = x, *b = y;
    if (a->act != b->act)
        return a->act < b->act ? -1 : 1;
    if (a->dst != b->dst)
        return a->dst < b->dst ? -1 : 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

static int get_buffer(PyObject *obj, Py_buffer *view, const char *what, Py_ssize_t itemsize,
                      int writable)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0)) < 0)
        return -1;
    if (view->itemsize != itemsize) {
        PyErr_Format(PyExc_TypeError, "%s: expected items of %zd bytes", what, itemsize);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static PyObject *sort_segments(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *ocnt, *oact, *odst, *oprob;
    if (!PyArg_ParseTuple(args, "OOOO:sort_segments", &ocnt, &oact, &odst, &oprob))
        return NULL;
    Py_buffer bc, ba, bd, bp = {0};
    if (get_buffer(ocnt, &bc, "cnt", 4, 1) < 0)
        return NULL;
    if (get_buffer(oact, &ba, "act", 4, 1) < 0)
        goto e1;
    if (get_buffer(odst, &bd, "dst", 4, 1) < 0)
        goto e2;
    int has_prob = oprob != Py_None;
    if (has_prob && get_buffer(oprob, &bp, "prob", 8, 1) < 0)
        goto e3;
    int32_t *cnt = bc.buf, *act = ba.buf, *dst = bd.buf;
    double *prob = has_prob ? bp.buf : NULL;
    Py_ssize_t ns = bc.len / 4, m = ba.len / 4;
    if (bd.len / 4 != m || (has_prob && bp.len / 8 != m)) {
        PyErr_SetString(PyExc_ValueError, "sort_segments: arrays of different lengths");
        goto e4;
    }
    edge *tmp = NULL;
    Py_ssize_t tcap = 0;
    Py_ssize_t r = 0, w = 0;
    for (Py_ssize_t s = 0; s < ns; s++) {
        Py_ssize_t c = cnt[s];
        if (c < 0 || r + c > m) {
            PyErr_SetString(PyExc_ValueError, "sort_segments: counts beyond the arrays");
            PyMem_Free(tmp);
            goto e4;
        }
        if (c > tcap) {
            edge *t2 = PyMem_Realloc(tmp, (size_t)c * sizeof(edge));
            if (t2 == NULL) {
                PyErr_NoMemory();
                PyMem_Free(tmp);
                goto e4;
            }
            tmp = t2;
            tcap = c;
        }
        for (Py_ssize_t e = 0; e < c; e++) {
            tmp[e].act = act[r + e];
            tmp[e].dst = dst[r + e];
            tmp[e].p = prob ? prob[r + e] : 0.0;
            tmp[e].idx = e;
        }
        if (c <= 16) { /* insertion sort: stable, and quick on a few */
            for (Py_ssize_t e = 1; e < c; e++) {
                edge x = tmp[e];
                Py_ssize_t f = e - 1;
                while (f >= 0 && (tmp[f].act > x.act || (tmp[f].act == x.act && tmp[f].dst > x.dst))) {
                    tmp[f + 1] = tmp[f];
                    f--;
                }
                tmp[f + 1] = x;
            }
        }
        else
            qsort(tmp, (size_t)c, sizeof(edge), by_edge);
        Py_ssize_t start = w;
        for (Py_ssize_t e = 0; e < c; e++) {
            if (w > start && act[w - 1] == tmp[e].act && dst[w - 1] == tmp[e].dst) {
                if (prob)
                    prob[w - 1] += tmp[e].p; /* NaN stays NaN: a pair has no prob */
                continue;
            }
            act[w] = tmp[e].act;
            dst[w] = tmp[e].dst;
            if (prob)
                prob[w] = tmp[e].p;
            w++;
        }
        cnt[s] = (int32_t)(w - start);
        r += c;
    }
    PyMem_Free(tmp);
    if (has_prob)
        PyBuffer_Release(&bp);
    PyBuffer_Release(&bd);
    PyBuffer_Release(&ba);
    PyBuffer_Release(&bc);
    return PyLong_FromSsize_t(w);
e4:
    if (has_prob)
        PyBuffer_Release(&bp);
e3:
    PyBuffer_Release(&bd);
e2:
    PyBuffer_Release(&ba);
e1:
    PyBuffer_Release(&bc);
    return NULL;
}

/* ------------------------------------------------------------------ buffers */

/* A growable array whose memory is never filled when it grows: realloc moves
 * large blocks by remapping pages, and pages not yet written are not resident,
 * so growing costs neither a copy nor memory (numpy's resize zero-fills). Its
 * buffer is the whole capacity; the caller keeps the count of items used. */
/* A mapped block asks for 2 MB pages (as numpy does for its large arrays): a
 * page fault per 4 kB page costs more than filling the page, and lookups
 * spread over the whole array miss the TLB less. The whole mapping is
 * advised, so that it stays one mapping that mremap can move. */
static void advise_huge_pages(void *data, size_t size)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(data, size, MADV_HUGEPAGE);
#else
    (void)data;
    (void)size;
#endif
}

typedef struct {
    PyObject_HEAD
    char *data;
    Py_ssize_t cap, itemsize;
    Py_ssize_t shape;
    int exports;
    char format[2];
} Buffer;

static int buffer_realloc(Buffer *b, Py_ssize_t cap);

/* Blocks of at least this many bytes are mapped (and remapped when they grow). */
#define MAPPED ((size_t)1 << 20)

static size_t buffer_bytes(const Buffer *b, Py_ssize_t cap)
{
    return (size_t)(cap ? cap : 1) * (size_t)b->itemsize;
}

static void buffer_free(Buffer *b)
{
#if defined(__linux__)
    if (b->data != NULL && buffer_bytes(b, b->cap) >= MAPPED) {
        munmap(b->data, buffer_bytes(b, b->cap));
        b->data = NULL;
        return;
    }
#endif
    PyMem_RawFree(b->data);
    b->data = NULL;
}

static void buffer_dealloc(Buffer *b)
{
    buffer_free(b);
    Py_TYPE(b)->tp_free((PyObject *)b);
}

static PyObject *buffer_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"format", "capacity", NULL};
    const char *format;
    Py_ssize_t cap = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "s|n:Buffer", kwlist, &format, &cap))
        return NULL;
    Py_ssize_t itemsize;
    if (strcmp(format, "q") == 0)
        itemsize = 8;
    else if (strcmp(format, "i") == 0 || strcmp(format, "I") == 0)
        itemsize = 4;
    else {
        PyErr_SetString(PyExc_ValueError, "Buffer: format must be 'q', 'i' or 'I'");
        return NULL;
    }
    if (cap < 0) {
        PyErr_SetString(PyExc_ValueError, "Buffer: negative capacity");
        return NULL;
    }
    Buffer *b = (Buffer *)type->tp_alloc(type, 0);
    if (b == NULL)
        return NULL;
    b->itemsize = itemsize;
    b->format[0] = format[0];
    b->format[1] = 0;
    if (cap && buffer_realloc(b, cap) < 0) {
        Py_DECREF(b);
        return NULL;
    }
    return (PyObject *)b;
}

/* Grow or shrink to `cap` items. Large blocks are anonymous mappings that
 * mremap moves without copying (glibc's realloc copies blocks below its
 * mmap threshold, which it raises as large blocks are freed). */
static int buffer_realloc(Buffer *b, Py_ssize_t cap)
{
    if (b->exports > 0) {
        PyErr_SetString(PyExc_BufferError, "Buffer: cannot move while an array views it");
        return -1;
    }
    size_t old = b->data != NULL ? buffer_bytes(b, b->cap) : 0, size = buffer_bytes(b, cap);
    char *data = NULL;
#if defined(__linux__)
    if (size >= MAPPED) {
        if (old >= MAPPED)
            data = mremap(b->data, old, size, MREMAP_MAYMOVE);
        else {
            data = mmap(NULL, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (data != MAP_FAILED && b->data != NULL) {
                memcpy(data, b->data, old < size ? old : size);
                PyMem_RawFree(b->data);
            }
        }
        if (data == MAP_FAILED) {
            PyErr_NoMemory();
            return -1;
        }
        advise_huge_pages(data, size);
        b->data = data;
        b->cap = cap;
        return 0;
    }
    if (old >= MAPPED) { /* shrinking below the mapped size */
        data = PyMem_RawMalloc(size);
        if (data == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        memcpy(data, b->data, size);
        munmap(b->data, old);
        b->data = data;
        b->cap = cap;
        return 0;
    }
#endif
    data = PyMem_RawRealloc(b->data, size);
    if (data == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    b->data = data;
    b->cap = cap;
    return 0;
}

static PyObject *buffer_reserve(Buffer *b, PyObject *arg)
{
    Py_ssize_t need = PyLong_AsSsize_t(arg);
    if (need == -1 && PyErr_Occurred())
        return NULL;
    if (need > b->cap) {
        Py_ssize_t cap = b->cap + b->cap / 2;
        if (cap < need)
            cap = need;
        if (cap < 1024)
            cap = 1024;
        if (buffer_realloc(b, cap) < 0)
            return NULL;
    }
    Py_RETURN_NONE;
}

static PyObject *buffer_shrink(Buffer *b, PyObject *arg)
{
    Py_ssize_t size = PyLong_AsSsize_t(arg);
    if (size == -1 && PyErr_Occurred())
        return NULL;
    if (size < 0 || size > b->cap) {
        PyErr_SetString(PyExc_ValueError, "Buffer: shrink beyond the capacity");
        return NULL;
    }
    if (buffer_realloc(b, size) < 0)
        return NULL;
    Py_RETURN_NONE;
}

static Py_ssize_t buffer_length(Buffer *b) { return b->cap; }

static int buffer_getbuffer(Buffer *b, Py_buffer *view, int flags)
{
    static char empty[8];
    b->shape = b->cap;
    view->buf = b->data != NULL ? (void *)b->data : (void *)empty;
    view->obj = Py_NewRef((PyObject *)b);
    view->len = b->cap * b->itemsize;
    view->readonly = 0;
    view->itemsize = b->itemsize;
    view->format = (flags & PyBUF_FORMAT) ? b->format : NULL;
    view->ndim = 1;
    view->shape = (flags & PyBUF_ND) ? &b->shape : NULL;
    view->strides = (flags & PyBUF_STRIDES) ? &b->itemsize : NULL;
    view->suboffsets = NULL;
    view->internal = NULL;
    b->exports++;
    return 0;
}

static void buffer_releasebuffer(Buffer *b, Py_buffer *Py_UNUSED(view)) { b->exports--; }

static PyBufferProcs buffer_as_buffer = {
    (getbufferproc)buffer_getbuffer,
    (releasebufferproc)buffer_releasebuffer,
};

static PySequenceMethods buffer_as_sequence = {.sq_length = (lenfunc)buffer_length};

static PyMethodDef buffer_methods[] = {
    {"reserve", (PyCFunction)buffer_reserve, METH_O,
     "Room for at least n items (grown by half, never filled)."},
    {"shrink", (PyCFunction)buffer_shrink, METH_O, "Keep the first n items, freeing the rest."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject BufferType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "lts._explore.Buffer",
    .tp_basicsize = sizeof(Buffer),
    .tp_dealloc = (destructor)buffer_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A growable int64/int32/uint32 array (see the module comment).",
    .tp_methods = buffer_methods,
    .tp_as_buffer = &buffer_as_buffer,
    .tp_as_sequence = &buffer_as_sequence,
    .tp_new = buffer_new,
};

/* ------------------------------------------------------------------ codes */

/* splitmix64's finaliser: a bijection of 64-bit words that spreads every bit. */
static inline uint64_t mix64(uint64_t x)
{
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return x;
}

static int log2_exact(Py_ssize_t cap)
{
    int bits = 0;
    while (((Py_ssize_t)1 << bits) < cap)
        bits++;
    return ((Py_ssize_t)1 << bits) == cap ? bits : -1;
}

/* A table of 2**bits uint32 slots: 0 is empty, else the low `bits` bits hold
 * index + 1 (at most three quarters of the slots are used, so it fits) and the high
 * 32 - bits bits a tag, hash bits the home slot does not use, so that most
 * slots of other codes are passed without reading their code. */
typedef struct {
    uint32_t *slot;
    uint64_t mask;
    int bits, shift, tbits;
    uint32_t imask, tmask;
} layout;

static void layout_of(layout *L, uint32_t *slot, int bits)
{
    L->slot = slot;
    L->bits = bits;
    L->mask = ((uint64_t)1 << bits) - 1;
    L->shift = 64 - bits;
    L->tbits = 32 - bits;
    L->imask = bits >= 32 ? 0xFFFFFFFFu : ((1u << bits) - 1);
    L->tmask = L->tbits > 0 ? ((1u << L->tbits) - 1) : 0;
}

static inline uint64_t home_of(const layout *L, uint64_t h) { return h >> L->shift; }
static inline uint32_t tag_of(const layout *L, uint64_t h)
{
    return L->tbits > 0 ? ((uint32_t)(h >> 32) & L->tmask) : 0;
}
static inline int tag_matches(const layout *L, uint32_t slot, uint32_t tag)
{
    return L->tbits == 0 || (slot >> L->bits) == tag;
}
static inline uint32_t slot_value(const layout *L, Py_ssize_t idx, uint32_t tag)
{
    return L->tbits > 0 ? ((tag << L->bits) | (uint32_t)(idx + 1)) : (uint32_t)(idx + 1);
}

/* How many candidates ahead the lookups prefetch the home slot, and how many
 * ahead they read it to prefetch the code of its first slot with the tag. */
#define AHEAD_SLOT 32
#define AHEAD_CODE 16

static PyObject *rehash(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *otable, *ocodes;
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "OOn:rehash", &otable, &ocodes, &n))
        return NULL;
    Py_buffer bt, bc;
    if (get_buffer(otable, &bt, "table", 4, 1) < 0)
        return NULL;
    if (get_buffer(ocodes, &bc, "codes", 8, 0) < 0) {
        PyBuffer_Release(&bt);
        return NULL;
    }
    const int64_t *codes = bc.buf;
    Py_ssize_t cap = bt.len / 4;
    int bits = log2_exact(cap);
    if (bits < 1 || bits > 32 || n < 0 || n > bc.len / 8 || 4 * n > 3 * cap) {
        PyErr_SetString(PyExc_ValueError, "rehash: a power of two, at most 3/4 full");
        goto done;
    }
    layout L;
    layout_of(&L, bt.buf, bits);
    for (Py_ssize_t i = 0; i < n; i++) {
        if (i + AHEAD_SLOT < n)
            PREFETCH_W(&L.slot[home_of(&L, mix64((uint64_t)codes[i + AHEAD_SLOT]))]);
        uint64_t h = mix64((uint64_t)codes[i]);
        uint64_t p = home_of(&L, h);
        while (L.slot[p] != 0)
            p = (p + 1) & L.mask;
        L.slot[p] = slot_value(&L, i, tag_of(&L, h));
    }
done:
    PyBuffer_Release(&bc);
    PyBuffer_Release(&bt);
    if (PyErr_Occurred())
        return NULL;
    Py_RETURN_NONE;
}

typedef struct {
    int32_t act, dst;
} pair32;

/* Scratch memory of intern_codes, kept from one batch to the next: allocated
 * afresh, megabytes of it would be new pages (zero-filled by the kernel) at
 * every batch. The GIL is held throughout, so one set serves every caller. */
static void *scratch[6];
static size_t scratch_size[6];

static void *scratch_get(int which, size_t size)
{
    if (size == 0)
        size = 1;
    if (scratch_size[which] < size) {
        void *p = PyMem_RawRealloc(scratch[which], size);
        if (p == NULL) {
            PyErr_NoMemory();
            return NULL;
        }
        scratch[which] = p;
        scratch_size[which] = size;
    }
    return scratch[which];
}

static PyObject *intern_codes(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *otable, *ocodes, *oindex, *oaction, *onxt, *osrc, *oact, *odst, *optr;
    Py_ssize_t n, s0, b, m, limit, n_actions;
    if (!PyArg_ParseTuple(args, "OOnnnOOOOOOOnnn:intern_codes", &otable, &ocodes, &n, &s0, &b,
                          &oindex, &oaction, &onxt, &osrc, &oact, &odst, &optr, &m, &limit,
                          &n_actions))
        return NULL;
    Py_buffer B[9];
    PyObject *objs[9] = {otable, ocodes, oindex, oaction, onxt, osrc, oact, odst, optr};
    const char *names[9] = {"table",  "codes", "index", "action", "next",
                            "src",    "act",   "dst",   "out_ptr"};
    Py_ssize_t sizes[9] = {4, 8, 8, 8, 8, 4, 4, 4, 8};
    int writable[9] = {1, 1, 0, 0, 0, 1, 1, 1, 1};
    int got = 0;
    PyObject *result = NULL;
    Py_ssize_t *offsets = NULL;
    int32_t *order = NULL;
    pair32 *seg = NULL;
    int64_t *cs = NULL;
    uint64_t *hs = NULL;
    int32_t *as = NULL;
    for (; got < 9; got++)
        if (get_buffer(objs[got], &B[got], names[got], sizes[got], writable[got]) < 0)
            goto done;
    int64_t *codes = B[1].buf;
    const int64_t *index = B[2].buf, *action = B[3].buf, *nxt = B[4].buf;
    int32_t *src = B[5].buf, *act = B[6].buf, *dst = B[7].buf;
    int64_t *out_ptr = B[8].buf;
    Py_ssize_t cap = B[0].len / 4, k = B[2].len / 8;
    int bits = log2_exact(cap);
    Py_ssize_t need = limit >= 0 && n + k > limit ? (limit > n ? limit : n) : n + k;
    if (bits < 1 || bits > 32 || B[3].len / 8 != k || B[4].len / 8 != k ||
        need > B[1].len / 8 || m + k > B[5].len / 4 || m + k > B[6].len / 4 ||
        m + k > B[7].len / 4 || 4 * need > 3 * cap || b < 0 || s0 < 0 ||
        s0 + b + 1 > B[8].len / 8) {
        PyErr_SetString(PyExc_ValueError, "intern_codes: arrays too small for the batch");
        goto done;
    }
    layout L;
    layout_of(&L, B[0].buf, bits);
    Py_ssize_t amax = n_actions >= 0 ? n_actions : (Py_ssize_t)INT32_MAX;
    int sorted = 1;
    for (Py_ssize_t p = 0; p < k; p++) {
        int64_t x = index[p];
        if (x < 0 || x >= b) {
            result = Py_BuildValue("(innn)", 2, n, m, p);
            goto done;
        }
        if (action[p] < 0 || action[p] >= amax) {
            result = Py_BuildValue("(innn)", 3, n, m, p);
            goto done;
        }
        if (p && x < index[p - 1])
            sorted = 0;
    }
    /* The candidates grouped by source, stably (a counting sort), with their hashes. */
    offsets = scratch_get(0, ((size_t)b + 1) * sizeof(Py_ssize_t));
    cs = scratch_get(1, (size_t)k * sizeof(int64_t));
    hs = scratch_get(2, (size_t)k * sizeof(uint64_t));
    as = scratch_get(3, (size_t)k * sizeof(int32_t));
    if (offsets == NULL || cs == NULL || hs == NULL || as == NULL)
        goto done;
    memset(offsets, 0, ((size_t)b + 1) * sizeof(Py_ssize_t));
    for (Py_ssize_t p = 0; p < k; p++)
        offsets[index[p] + 1]++;
    for (Py_ssize_t s = 0; s < b; s++)
        offsets[s + 1] += offsets[s];
    if (!sorted) {
        order = scratch_get(4, (size_t)k * sizeof(int32_t));
        Py_ssize_t *fill = scratch_get(5, (size_t)b * sizeof(Py_ssize_t));
        if (order == NULL || fill == NULL)
            goto done;
        memcpy(fill, offsets, (size_t)b * sizeof(Py_ssize_t));
        for (Py_ssize_t p = 0; p < k; p++)
            order[fill[index[p]]++] = (int32_t)p;
    }
    /* In source order, with their hashes: the loop below then reads sequentially. */
    for (Py_ssize_t t = 0; t < k; t++) {
        Py_ssize_t p = sorted ? t : order[t];
        cs[t] = nxt[p];
        as[t] = (int32_t)action[p];
        hs[t] = mix64((uint64_t)cs[t]);
    }
    Py_ssize_t segcap = 0;
    Py_ssize_t status = 0, detail = -1;
    for (Py_ssize_t s = 0; s < b; s++) {
        Py_ssize_t lo = offsets[s], hi = offsets[s + 1], c = hi - lo;
        Py_ssize_t n0 = n;
        if (c > segcap) {
            pair32 *s2 = PyMem_Realloc(seg, (size_t)c * sizeof(pair32));
            if (s2 == NULL) {
                PyErr_NoMemory();
                goto done;
            }
            seg = s2;
            segcap = c;
        }
        for (Py_ssize_t t = lo; t < hi; t++) {
            if (t + AHEAD_SLOT < k)
                PREFETCH(&L.slot[home_of(&L, hs[t + AHEAD_SLOT])]);
            if (t + AHEAD_CODE < k) {
                uint64_t h = hs[t + AHEAD_CODE];
                uint64_t p = home_of(&L, h);
                uint32_t tag = tag_of(&L, h), slot;
                for (int probe = 0; probe < 4 && (slot = L.slot[p]) != 0; probe++) {
                    if (tag_matches(&L, slot, tag)) {
                        PREFETCH(&codes[(slot & L.imask) - 1]);
                        break;
                    }
                    p = (p + 1) & L.mask;
                }
            }
            int64_t code = cs[t];
            uint64_t h = hs[t];
            uint64_t p = home_of(&L, h);
            uint32_t tag = tag_of(&L, h);
            Py_ssize_t j = -1;
            for (;;) {
                uint32_t slot = L.slot[p];
                if (slot == 0)
                    break;
                if (tag_matches(&L, slot, tag) && codes[(slot & L.imask) - 1] == code) {
                    j = (Py_ssize_t)(slot & L.imask) - 1;
                    break;
                }
                p = (p + 1) & L.mask;
            }
            if (j < 0) {
                if (limit >= 0 && n + 1 > limit) {
                    /* The source is cut: its new states are forgotten. The
                     * table keeps them, and is discarded by the caller. */
                    n = n0;
                    status = 1;
                    detail = s;
                    goto finished;
                }
                j = n;
                codes[n] = code;
                L.slot[p] = slot_value(&L, n, tag);
                n++;
            }
            seg[t - lo].act = as[t];
            seg[t - lo].dst = (int32_t)j;
        }
        /* Sort the source's transitions by (action, target), without repeats. */
        for (Py_ssize_t e = 1; e < c; e++) {
            pair32 x = seg[e];
            Py_ssize_t f = e - 1;
            while (f >= 0 && (seg[f].act > x.act || (seg[f].act == x.act && seg[f].dst > x.dst))) {
                seg[f + 1] = seg[f];
                f--;
            }
            seg[f + 1] = x;
        }
        Py_ssize_t start = m;
        for (Py_ssize_t e = 0; e < c; e++) {
            if (m > start && act[m - 1] == seg[e].act && dst[m - 1] == seg[e].dst)
                continue;
            src[m] = (int32_t)(s0 + s);
            act[m] = seg[e].act;
            dst[m] = seg[e].dst;
            m++;
        }
        out_ptr[s0 + s + 1] = m;
        if ((s & 0xFFF) == 0xFFF && PyErr_CheckSignals() < 0)
            goto done;
    }
finished:
    result = Py_BuildValue("(innn)", (int)status, n, m, detail);
done:
    for (int g = 0; g < got; g++)
        PyBuffer_Release(&B[g]);
    PyMem_Free(seg);
    return result;
}

/* ------------------------------------------------------------------ stable hash */

#define MASK61 ((1ULL << 61) - 1)
#define TAG_NONE 0x6a09e667f3bcc908ULL
#define TAG_NUMBER 0xbb67ae8584caa73bULL
#define TAG_STR 0x3c6ef372fe94f82bULL
#define TAG_BYTES 0xa54ff53a5f1d36f1ULL
#define TAG_TUPLE 0x510e527fade682d1ULL
#define TAG_FROZENSET 0x9b05688c2b3e6c1fULL
#define STEP 0x9e3779b97f4a7c15ULL

/* The bytes as a number in base 256 (little-endian, with a 1 above the last
 * byte so that trailing zeros count), modulo 2**61 - 1: what
 * int.from_bytes(data + b"\x01", "little") % (2**61 - 1) gives in Python. */
static uint64_t bytes_mod61(const unsigned char *data, Py_ssize_t len)
{
    unsigned __int128 h = 1;
    for (Py_ssize_t i = len - 1; i >= 0; i--) {
        h = h * 256 + data[i];
        h = (h & MASK61) + (h >> 61);
    }
    uint64_t r = (uint64_t)h;
    while (r >= MASK61)
        r -= MASK61;
    return r;
}

/* 0 and the hash in *out, 1 if x needs the fallback, -1 on error. */
static int stable(PyObject *x, uint64_t *out)
{
    if (x == Py_None) {
        *out = mix64(TAG_NONE);
        return 0;
    }
    if (PyLong_CheckExact(x) || PyBool_Check(x) || PyFloat_CheckExact(x) ||
        PyComplex_CheckExact(x)) {
        Py_hash_t h = PyObject_Hash(x); /* numeric hashes are not salted */
        if (h == -1 && PyErr_Occurred())
            return -1;
        *out = mix64((uint64_t)h ^ TAG_NUMBER);
        return 0;
    }
    if (PyUnicode_CheckExact(x)) {
        Py_ssize_t len;
        const char *utf8 = PyUnicode_AsUTF8AndSize(x, &len);
        if (utf8 != NULL) {
            *out = mix64(bytes_mod61((const unsigned char *)utf8, len) ^ TAG_STR ^ (uint64_t)len);
            return 0;
        }
        PyErr_Clear(); /* lone surrogates */
        PyObject *b = PyUnicode_AsEncodedString(x, "utf-8", "surrogatepass");
        if (b == NULL)
            return -1;
        len = PyBytes_GET_SIZE(b);
        *out = mix64(bytes_mod61((const unsigned char *)PyBytes_AS_STRING(b), len) ^ TAG_STR ^
                     (uint64_t)len);
        Py_DECREF(b);
        return 0;
    }
    if (PyBytes_CheckExact(x)) {
        Py_ssize_t len = PyBytes_GET_SIZE(x);
        *out = mix64(bytes_mod61((const unsigned char *)PyBytes_AS_STRING(x), len) ^ TAG_BYTES ^
                     (uint64_t)len);
        return 0;
    }
    if (PyTuple_Check(x)) {
        Py_ssize_t len = PyTuple_GET_SIZE(x);
        uint64_t h = TAG_TUPLE;
        if (Py_EnterRecursiveCall(" in stable_hash"))
            return -1;
        for (Py_ssize_t i = 0; i < len; i++) {
            uint64_t e;
            int r = stable(PyTuple_GET_ITEM(x, i), &e);
            if (r != 0) {
                Py_LeaveRecursiveCall();
                return r;
            }
            h = mix64(h * STEP + e);
        }
        Py_LeaveRecursiveCall();
        *out = mix64(h ^ (uint64_t)len);
        return 0;
    }
    if (PyFrozenSet_CheckExact(x)) {
        uint64_t sum = 0;
        PyObject *it = PyObject_GetIter(x), *e;
        if (it == NULL)
            return -1;
        while ((e = PyIter_Next(it)) != NULL) {
            uint64_t v;
            int r = stable(e, &v);
            Py_DECREF(e);
            if (r != 0) {
                Py_DECREF(it);
                return r;
            }
            sum += mix64(v); /* order-free: sets iterate in a salted order */
        }
        Py_DECREF(it);
        if (PyErr_Occurred())
            return -1;
        *out = mix64(sum ^ TAG_FROZENSET ^ (uint64_t)PySet_GET_SIZE(x));
        return 0;
    }
    return 1;
}

static PyObject *stable_hash(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *x, *fallback;
    if (!PyArg_ParseTuple(args, "OO:stable_hash", &x, &fallback))
        return NULL;
    uint64_t h;
    int r = stable(x, &h);
    if (r < 0)
        return NULL;
    if (r > 0)
        return PyObject_CallOneArg(fallback, x);
    return PyLong_FromUnsignedLongLong(h);
}

/* ------------------------------------------------------------------ partitions */

static PyObject *intern_labels(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *index, *labels, *keys;
    if (!PyArg_ParseTuple(args, "O!O!O:intern_labels", &PyDict_Type, &index, &PyList_Type, &labels,
                          &keys))
        return NULL;
    PyObject *seq = PySequence_Fast(keys, "intern_labels: keys must be a sequence");
    if (seq == NULL)
        return NULL;
    Py_ssize_t k = PySequence_Fast_GET_SIZE(seq);
    PyObject *out = PyBytes_FromStringAndSize(NULL, k * (Py_ssize_t)sizeof(int64_t));
    if (out == NULL) {
        Py_DECREF(seq);
        return NULL;
    }
    int64_t *lid = (int64_t *)PyBytes_AS_STRING(out);
    PyObject *next = PyLong_FromSsize_t(PyList_GET_SIZE(labels));
    if (next == NULL)
        goto error;
    for (Py_ssize_t i = 0; i < k; i++) {
        PyObject *key = PySequence_Fast_GET_ITEM(seq, i);
        PyObject *found = PyDict_SetDefault(index, key, next);
        if (found == NULL)
            goto error;
        if (found == next) {
            if (PyList_Append(labels, key) < 0)
                goto error;
            lid[i] = PyList_GET_SIZE(labels) - 1;
            Py_SETREF(next, PyLong_FromSsize_t(PyList_GET_SIZE(labels)));
            if (next == NULL)
                goto error;
        }
        else
            lid[i] = PyLong_AsSsize_t(found);
    }
    Py_DECREF(next);
    Py_DECREF(seq);
    return out;
error:
    Py_XDECREF(next);
    Py_DECREF(seq);
    Py_DECREF(out);
    return NULL;
}

static PyObject *owners(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *keys, *fallback;
    Py_ssize_t parts;
    if (!PyArg_ParseTuple(args, "OnO:owners", &keys, &parts, &fallback))
        return NULL;
    if (parts < 1) {
        PyErr_SetString(PyExc_ValueError, "owners: at least one partition");
        return NULL;
    }
    PyObject *seq = PySequence_Fast(keys, "owners: keys must be a sequence");
    if (seq == NULL)
        return NULL;
    Py_ssize_t k = PySequence_Fast_GET_SIZE(seq);
    PyObject *out = PyBytes_FromStringAndSize(NULL, k * (Py_ssize_t)sizeof(int64_t));
    if (out == NULL) {
        Py_DECREF(seq);
        return NULL;
    }
    int64_t *w = (int64_t *)PyBytes_AS_STRING(out);
    for (Py_ssize_t i = 0; i < k; i++) {
        PyObject *key = PySequence_Fast_GET_ITEM(seq, i);
        uint64_t h;
        int r = stable(key, &h);
        if (r < 0)
            goto error;
        if (r > 0) {
            PyObject *v = PyObject_CallOneArg(fallback, key);
            if (v == NULL)
                goto error;
            h = PyLong_AsUnsignedLongLongMask(v);
            Py_DECREF(v);
            if (PyErr_Occurred())
                goto error;
        }
        w[i] = (int64_t)(h % (uint64_t)parts);
    }
    Py_DECREF(seq);
    return out;
error:
    Py_DECREF(seq);
    Py_DECREF(out);
    return NULL;
}

/* ------------------------------------------------------------------ module */

static PyMethodDef methods[] = {
    {"expand", expand, METH_VARARGS, "Expand states lo..hi-1 (see the module comment)."},
    {"verify", verify, METH_VARARGS, "The first label that no longer finds its index, or -1."},
    {"sort_segments", sort_segments, METH_VARARGS,
     "Sort each state's transitions by (action, target), merging repeats."},
    {"intern_codes", intern_codes, METH_VARARGS, "One batch of the search over int64 codes."},
    {"rehash", rehash, METH_VARARGS, "Fill an empty table with codes[0..n-1]."},
    {"stable_hash", stable_hash, METH_VARARGS, "A hash of x that every process agrees on."},
    {"intern_labels", intern_labels, METH_VARARGS,
     "The index of each key in index, storing new ones in order (int64 bytes)."},
    {"owners", owners, METH_VARARGS, "stable_hash(key) % parts of each key (int64 bytes)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {
    PyModuleDef_HEAD_INIT, "lts._explore",
    "The compiled inner loops of lts.explore and lts.explore_arrays.", -1, methods,
};

PyMODINIT_FUNC PyInit__explore(void)
{
    if (PyType_Ready(&TapeType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&moduledef);
    if (m == NULL)
        return NULL;
    if (PyModule_AddObjectRef(m, "Tape", (PyObject *)&TapeType) < 0 ||
        PyType_Ready(&BufferType) < 0 ||
        PyModule_AddObjectRef(m, "Buffer", (PyObject *)&BufferType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
