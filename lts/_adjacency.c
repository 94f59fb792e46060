/*
 * lts._adjacency: the two passes over millions of Python objects that the
 * interpreter cannot make fast, compiled.
 *
 * walk(succ, index, numbering, attribute=None)
 *     Flattens networkx's adjacency dict-of-dicts-of-dicts (``G._succ``) into
 *     three int32 arrays (as bytes): source index, action number and target
 *     index of every edge, in the order ``G.edges(keys=True)`` yields them.
 *     With ``attribute`` (a str), a fourth item: the list of
 *     ``data.get(attribute)`` of every edge in the same order, or None when
 *     no edge has a value other than None.
 *     ``index`` maps a state label to its index, or is None when the states
 *     are exactly the ints 0..n-1 in node order (a target is then its own
 *     index). ``numbering`` maps action labels to numbers and is extended in
 *     order of first appearance. Returns None when a mapping of the
 *     adjacency is not exactly a dict (a graph subclass with other
 *     factories, whose iteration order may not be the dict's): the caller
 *     then walks in Python, with a fresh numbering.
 *
 * label_pairs(states, actions, ps, pa, values)
 *     The dictionary {(states[ps[i]], actions[pa[i]]): bool(values[i])},
 *     built presized. ``states`` and ``actions`` are tuples (nothing can
 *     shrink them while keys are hashed), ``ps`` and ``pa`` buffers of
 *     Py_ssize_t and ``values`` a buffer of bytes.
 *
 * Both are memory-bound: the dicts of a large graph are scattered over the
 * heap, so `walk` gathers the neighbours of a node first and prefetches the
 * target and key-dict objects before reading them.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>

#if defined(__GNUC__) || defined(__clang__)
#define PREFETCH(p) __builtin_prefetch(p)
#else
#define PREFETCH(p) ((void)0)
#endif

/* A growable int32 array. */
typedef struct {
    int32_t *data;
    Py_ssize_t size, capacity;
} ints;

static int ints_push(ints *b, int32_t v)
{
    if (b->size == b->capacity) {
        Py_ssize_t capacity = b->capacity ? 2 * b->capacity : 4096;
        int32_t *data = PyMem_Realloc(b->data, (size_t)capacity * sizeof(int32_t));
        if (data == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        b->data = data;
        b->capacity = capacity;
    }
    b->data[b->size++] = v;
    return 0;
}

static PyObject *ints_bytes(const ints *b)
{
    return PyBytes_FromStringAndSize((const char *)b->data, b->size * (Py_ssize_t)sizeof(int32_t));
}

/* The number of an action label, numbering a new one; -1 on error. */
static long action_number(PyObject *numbering, PyObject *label)
{
    PyObject *found = PyDict_GetItemWithError(numbering, label);
    if (found != NULL)
        return PyLong_AsLong(found);
    if (PyErr_Occurred())
        return -1;
    Py_ssize_t next = PyDict_GET_SIZE(numbering);
    if (next > INT32_MAX) {
        PyErr_SetString(PyExc_OverflowError, "more than 2**31 actions");
        return -1;
    }
    PyObject *number = PyLong_FromSsize_t(next);
    if (number == NULL)
        return -1;
    int rc = PyDict_SetItem(numbering, label, number);
    Py_DECREF(number);
    return rc < 0 ? -1 : (long)next;
}

/* The index of a target label; -1 on error. */
static long target_index(PyObject *index, PyObject *target, Py_ssize_t n)
{
    long j;
    if (index == Py_None) {
        j = PyLong_AsLong(target);
        if (j == -1 && PyErr_Occurred())
            return -1;
    } else {
        PyObject *found = PyDict_GetItemWithError(index, target);
        if (found == NULL) {
            if (!PyErr_Occurred())
                PyErr_SetObject(PyExc_KeyError, target);
            return -1;
        }
        j = PyLong_AsLong(found);
        if (j == -1 && PyErr_Occurred())
            return -1;
    }
    if (j < 0 || j >= n) {
        PyErr_Format(PyExc_ValueError, "target index %ld out of range 0..%zd", j, n - 1);
        return -1;
    }
    return j;
}

#define CHUNK 256

static PyObject *walk(PyObject *module, PyObject *args)
{
    PyObject *succ, *index, *numbering, *attribute = Py_None;
    if (!PyArg_ParseTuple(args, "O!OO!|O:walk", &PyDict_Type, &succ, &index, &PyDict_Type,
                          &numbering, &attribute))
        return NULL;
    if (attribute != Py_None && !PyUnicode_CheckExact(attribute)) {
        PyErr_SetString(PyExc_TypeError, "attribute must be a str or None");
        return NULL;
    }
    if (index != Py_None && !PyDict_Check(index)) {
        PyErr_SetString(PyExc_TypeError, "index must be a dict or None");
        return NULL;
    }
    if (!PyDict_CheckExact(succ))
        Py_RETURN_NONE;
    Py_ssize_t n = PyDict_GET_SIZE(succ);
    if (n > INT32_MAX) {
        PyErr_SetString(PyExc_OverflowError, "more than 2**31 states");
        return NULL;
    }
    ints src = {0}, act = {0}, dst = {0};
    PyObject *values = NULL; /* data.get(attribute) per edge, when asked */
    int found_value = 0;
    if (attribute != Py_None && (values = PyList_New(0)) == NULL)
        return NULL;
    PyObject *targets[CHUNK], *keydicts[CHUNK];
    Py_ssize_t held = 0; /* references held in targets/keydicts */
    PyObject *result = NULL;
    Py_ssize_t pos = 0;
    PyObject *node, *neighbours;
    int32_t i = 0;
    while (PyDict_Next(succ, &pos, &node, &neighbours)) {
        if (!PyDict_CheckExact(neighbours))
            goto not_dicts;
        Py_INCREF(neighbours);
        Py_ssize_t npos = 0;
        int more = 1;
        while (more) {
            /* Gather a chunk of (target, key dict) and prefetch both. */
            PyObject *target, *keydict;
            held = 0;
            while (held < CHUNK && (more = PyDict_Next(neighbours, &npos, &target, &keydict))) {
                PREFETCH(target);
                PREFETCH(keydict);
                Py_INCREF(target);
                Py_INCREF(keydict);
                targets[held] = target;
                keydicts[held++] = keydict;
            }
            for (Py_ssize_t q = 0; q < held; q++) {
                if (!PyDict_CheckExact(keydicts[q])) {
                    Py_DECREF(neighbours);
                    goto not_dicts;
                }
#ifndef PYPY_VERSION
                PREFETCH(((PyDictObject *)keydicts[q])->ma_keys);
#endif
            }
            for (Py_ssize_t q = 0; q < held; q++) {
                long j = target_index(index, targets[q], n);
                if (j < 0) {
                    Py_DECREF(neighbours);
                    goto error;
                }
                Py_ssize_t kpos = 0;
                PyObject *label, *data;
                while (PyDict_Next(keydicts[q], &kpos, &label, &data)) {
                    long a = action_number(numbering, label);
                    if (a < 0 || ints_push(&src, i) < 0 || ints_push(&act, (int32_t)a) < 0 ||
                        ints_push(&dst, (int32_t)j) < 0) {
                        Py_DECREF(neighbours);
                        goto error;
                    }
                    if (values != NULL) {
                        if (!PyDict_CheckExact(data)) {
                            Py_DECREF(neighbours);
                            goto not_dicts;
                        }
                        PyObject *value = Py_None;
                        if (PyDict_GET_SIZE(data)) {
                            value = PyDict_GetItemWithError(data, attribute);
                            if (value == NULL) {
                                if (PyErr_Occurred()) {
                                    Py_DECREF(neighbours);
                                    goto error;
                                }
                                value = Py_None;
                            }
                        }
                        found_value |= value != Py_None;
                        if (PyList_Append(values, value) < 0) {
                            Py_DECREF(neighbours);
                            goto error;
                        }
                    }
                }
            }
            for (Py_ssize_t q = 0; q < held; q++) {
                Py_DECREF(targets[q]);
                Py_DECREF(keydicts[q]);
            }
            held = 0;
        }
        Py_DECREF(neighbours);
        i++;
    }
    {
        PyObject *s = ints_bytes(&src), *a = ints_bytes(&act), *d = ints_bytes(&dst);
        if (s && a && d)
            result = values == NULL ? PyTuple_Pack(3, s, a, d)
                                    : PyTuple_Pack(4, s, a, d, found_value ? values : Py_None);
        Py_XDECREF(s);
        Py_XDECREF(a);
        Py_XDECREF(d);
    }
    goto done;
not_dicts:
    result = Py_NewRef(Py_None);
    goto done;
error:
    result = NULL;
done:
    for (Py_ssize_t q = 0; q < held; q++) {
        Py_DECREF(targets[q]);
        Py_DECREF(keydicts[q]);
    }
    Py_XDECREF(values);
    PyMem_Free(src.data);
    PyMem_Free(act.data);
    PyMem_Free(dst.data);
    return result;
}

static PyObject *label_pairs(PyObject *module, PyObject *args)
{
    PyObject *states, *actions;
    Py_buffer ps, pa, values;
    if (!PyArg_ParseTuple(args, "O!O!y*y*y*:label_pairs", &PyTuple_Type, &states, &PyTuple_Type,
                          &actions, &ps, &pa, &values))
        return NULL;
    PyObject *result = NULL;
    Py_ssize_t count = values.len;
    if (ps.len != count * (Py_ssize_t)sizeof(Py_ssize_t) ||
        pa.len != count * (Py_ssize_t)sizeof(Py_ssize_t)) {
        PyErr_SetString(PyExc_ValueError, "ps, pa and values must have equal lengths");
        goto done;
    }
    const Py_ssize_t *sources = ps.buf, *labels = pa.buf;
    const unsigned char *truth = values.buf;
    Py_ssize_t n = PyTuple_GET_SIZE(states), k = PyTuple_GET_SIZE(actions);
    for (Py_ssize_t i = 0; i < count; i++) {
        if (sources[i] < 0 || sources[i] >= n || labels[i] < 0 || labels[i] >= k) {
            PyErr_SetString(PyExc_IndexError, "pair index out of range");
            goto done;
        }
    }
#if PY_VERSION_HEX < 0x030D0000 && !defined(PYPY_VERSION)
    result = _PyDict_NewPresized(count);
#else
    result = PyDict_New();
#endif
    if (result == NULL)
        goto done;
    for (Py_ssize_t i = 0; i < count; i++) {
        PyObject *state = PyTuple_GET_ITEM(states, sources[i]);
        PyObject *action = PyTuple_GET_ITEM(actions, labels[i]);
        PyObject *key = PyTuple_Pack(2, state, action);
        if (key == NULL) {
            Py_CLEAR(result);
            goto done;
        }
        /* A pair of untracked labels (ints, strings) can never be part of a
         * cycle: untracked now, as the collector itself would untrack it on
         * its next pass, the key leaves the dictionary untracked too and a
         * million of them cost the collector nothing. */
        if (!PyObject_GC_IsTracked(state) && !PyObject_GC_IsTracked(action))
            PyObject_GC_UnTrack(key);
        int rc = PyDict_SetItem(result, key, truth[i] ? Py_True : Py_False);
        Py_DECREF(key);
        if (rc < 0) {
            Py_CLEAR(result);
            goto done;
        }
    }
done:
    PyBuffer_Release(&ps);
    PyBuffer_Release(&pa);
    PyBuffer_Release(&values);
    return result;
}

static PyMethodDef methods[] = {
    {"walk", walk, METH_VARARGS,
     "walk(succ, index, numbering, attribute=None) -> (src, act, dst[, values]) or None"},
    {"label_pairs", label_pairs, METH_VARARGS,
     "label_pairs(states, actions, ps, pa, values) -> {(state, action): value}"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "lts._adjacency", "Compiled passes over networkx's adjacency.", -1,
    methods,
};

PyMODINIT_FUNC PyInit__adjacency(void) { return PyModule_Create(&module); }
