/* Maximal end components of a world's pairs, in one compiled pass per round.
 *
 * The numpy version (reversibility/probability/_fixpoints.py, end_components)
 * is the readable twin that tests/reversibility/test_ec.py holds this one to.
 * An end component is a set of states with pairs that never leave it and keep
 * it strongly connected (de Alfaro 1997). Starting from candidate pairs, each
 * round takes the strongly connected components of the candidates'
 * transitions (Tarjan's algorithm, iterative), drops the candidates with an
 * outcome in another component, and peels: a state left without a candidate
 * cannot belong to an end component, so the candidates leading into it go
 * too, transitively. Rounds repeat until nothing is dropped. Each round costs
 * O(n + m); the peel over all rounds O(m).
 *
 * end_components(n, ps, ptr, dst, cand, labels) -> rounds
 *   n       number of states
 *   ps      int64[P]   source of each pair, ascending
 *   ptr     int64[P+1] CSR offsets of the pairs' transitions into dst
 *   dst     int32[M]   target of each transition
 *   cand    uint8[P]   in: candidate pairs; out: the pairs inside end components
 *   labels  int64[n]   out: the component of each state in the last round,
 *                      numbered 0, 1, ... in order of each component's
 *                      smallest state
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "_buffers.h"

/* Tarjan's strongly connected components over the candidates' transitions.
 * comp[v] receives a component id (in order of completion). Returns the
 * number of components, or -1 when out of memory. */
static int64_t
tarjan(int64_t n, const int64_t *pfirst, const int64_t *ptr, const int32_t *dst,
       const uint8_t *cand, int64_t *comp, int64_t *index, int64_t *low, int64_t *stack,
       int64_t *call, int64_t *it_pair, int64_t *it_edge)
{
    int64_t counter = 0, n_comp = 0, sp = 0, depth;
    for (int64_t v = 0; v < n; v++)
        index[v] = -1;
    for (int64_t root = 0; root < n; root++) {
        if (index[root] >= 0)
            continue;
        depth = 0;
        call[depth++] = root;
        index[root] = low[root] = counter++;
        stack[sp++] = root;
        comp[root] = -1;
        it_pair[root] = pfirst[root];
        it_edge[root] = -1;
        while (depth > 0) {
            int64_t v = call[depth - 1];
            int64_t p = it_pair[v], e = it_edge[v];
            int64_t next = -1;
            /* Advance to the next transition of a candidate pair of v. */
            while (p < pfirst[v + 1]) {
                if (!cand[p]) {
                    p++;
                    e = -1;
                    continue;
                }
                if (e < 0)
                    e = ptr[p];
                if (e < ptr[p + 1]) {
                    next = dst[e];
                    e++;
                    break;
                }
                p++;
                e = -1;
            }
            it_pair[v] = p;
            it_edge[v] = e;
            if (next >= 0) {
                int64_t w = next;
                if (index[w] < 0) {
                    index[w] = low[w] = counter++;
                    stack[sp++] = w;
                    comp[w] = -1;
                    it_pair[w] = pfirst[w];
                    it_edge[w] = -1;
                    call[depth++] = w;
                } else if (comp[w] < 0) { /* on the stack */
                    if (index[w] < low[v])
                        low[v] = index[w];
                }
                continue;
            }
            /* v is done. */
            depth--;
            if (low[v] == index[v]) {
                int64_t w;
                do {
                    w = stack[--sp];
                    comp[w] = n_comp;
                } while (w != v);
                n_comp++;
            }
            if (depth > 0) {
                int64_t u = call[depth - 1];
                if (low[v] < low[u])
                    low[u] = low[v];
            }
        }
    }
    return n_comp;
}

static PyObject *
end_components(PyObject *self, PyObject *args)
{
    Py_ssize_t n;
    PyObject *ps_o, *ptr_o, *dst_o, *cand_o, *labels_o;
    if (!PyArg_ParseTuple(args, "nOOOOO", &n, &ps_o, &ptr_o, &dst_o, &cand_o, &labels_o))
        return NULL;
    Buf ps = {0}, ptr = {0}, dst = {0}, cand = {0}, lab = {0};
    int64_t *pfirst = NULL, *count = NULL, *rptr = NULL, *rpair = NULL, *work = NULL;
    int64_t *index = NULL, *low = NULL, *stack = NULL, *call = NULL, *it_pair = NULL;
    int64_t *it_edge = NULL, *comp = NULL, *first_of = NULL;
    PyObject *result = NULL;
    int64_t rounds = 0;

    if (get_buffer(ps_o, &ps, "lq", 8, 0, "ps") < 0 || get_buffer(ptr_o, &ptr, "lq", 8, 0, "ptr") < 0 ||
        get_buffer(dst_o, &dst, "i", 4, 0, "dst") < 0 ||
        get_buffer(cand_o, &cand, "B?", 1, 1, "cand") < 0 ||
        get_buffer(labels_o, &lab, "lq", 8, 1, "labels") < 0)
        goto done;
    Py_ssize_t P = ps.view.shape[0], M = dst.view.shape[0];
    if (n < 0 || ptr.view.shape[0] != P + 1 || cand.view.shape[0] != P || lab.view.shape[0] != n) {
        PyErr_SetString(PyExc_ValueError, "end_components: array lengths do not match");
        goto done;
    }
    const int64_t *PS = ps.view.buf, *PTR = ptr.view.buf;
    const int32_t *DST = dst.view.buf;
    uint8_t *CAND = cand.view.buf;
    int64_t *LAB = lab.view.buf;
    if (P && (PTR[0] != 0 || PTR[P] != M)) {
        PyErr_SetString(PyExc_ValueError, "end_components: ptr does not cover dst");
        goto done;
    }
    for (Py_ssize_t p = 0; p < P; p++) {
        if (PS[p] < 0 || PS[p] >= n || (p && PS[p] < PS[p - 1]) || PTR[p + 1] < PTR[p]) {
            PyErr_SetString(PyExc_ValueError, "end_components: ps must be ascending states, "
                                              "ptr non-decreasing");
            goto done;
        }
    }
    for (Py_ssize_t e = 0; e < M; e++) {
        if (DST[e] < 0 || DST[e] >= n) {
            PyErr_SetString(PyExc_ValueError, "end_components: a target is out of range");
            goto done;
        }
    }
    size_t N = (size_t)n + 1;
    pfirst = calloc(N + 1, sizeof(int64_t));
    count = calloc(N, sizeof(int64_t));
    rptr = calloc(N + 1, sizeof(int64_t));
    rpair = malloc(((size_t)M + 1) * sizeof(int64_t));
    work = malloc(((size_t)P + 1) * sizeof(int64_t));
    index = malloc(N * sizeof(int64_t));
    low = malloc(N * sizeof(int64_t));
    stack = malloc(N * sizeof(int64_t));
    call = malloc(N * sizeof(int64_t));
    it_pair = malloc(N * sizeof(int64_t));
    it_edge = malloc(N * sizeof(int64_t));
    comp = malloc(N * sizeof(int64_t));
    first_of = malloc(N * sizeof(int64_t));
    if (!pfirst || !count || !rptr || !rpair || !work || !index || !low || !stack || !call ||
        !it_pair || !it_edge || !comp || !first_of) {
        PyErr_NoMemory();
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    /* The pairs of state v are pfirst[v]:pfirst[v+1] (ps is ascending). */
    for (Py_ssize_t p = 0; p < P; p++)
        pfirst[PS[p] + 1]++;
    for (Py_ssize_t v = 0; v < n; v++)
        pfirst[v + 1] += pfirst[v];
    /* The transitions into each state, with their pair: a counting sort by target. */
    for (Py_ssize_t e = 0; e < M; e++)
        rptr[DST[e] + 1]++;
    for (Py_ssize_t v = 0; v < n; v++)
        rptr[v + 1] += rptr[v];
    for (Py_ssize_t v = 0; v < n; v++)
        index[v] = rptr[v]; /* a cursor per state, reusing index[] */
    for (Py_ssize_t p = 0; p < P; p++)
        for (int64_t e = PTR[p]; e < PTR[p + 1]; e++)
            rpair[index[DST[e]]++] = p;
    for (Py_ssize_t p = 0; p < P; p++)
        if (CAND[p])
            count[PS[p]]++;
    for (;;) {
        rounds++;
        tarjan(n, pfirst, PTR, DST, CAND, comp, index, low, stack, call, it_pair, it_edge);
        /* Drop the candidates with an outcome in another component. */
        int64_t top = 0;
        for (Py_ssize_t p = 0; p < P; p++) {
            if (!CAND[p])
                continue;
            int64_t c = comp[PS[p]];
            for (int64_t e = PTR[p]; e < PTR[p + 1]; e++) {
                if (comp[DST[e]] != c) {
                    CAND[p] = 0;
                    work[top++] = p;
                    break;
                }
            }
        }
        if (top == 0)
            break;
        /* Peel: a state left without candidates takes the candidates into it along. */
        while (top > 0) {
            int64_t p = work[--top];
            int64_t x = PS[p];
            if (--count[x] == 0) {
                for (int64_t r = rptr[x]; r < rptr[x + 1]; r++) {
                    int64_t q = rpair[r];
                    if (CAND[q]) {
                        CAND[q] = 0;
                        work[top++] = q;
                    }
                }
            }
        }
    }
    /* Number the components by their smallest state. */
    for (Py_ssize_t v = 0; v < n; v++)
        first_of[v] = -1;
    int64_t next_label = 0;
    for (Py_ssize_t v = 0; v < n; v++) {
        int64_t c = comp[v];
        if (first_of[c] < 0)
            first_of[c] = next_label++;
        LAB[v] = first_of[c];
    }
    Py_END_ALLOW_THREADS
    result = PyLong_FromLongLong(rounds);
done:
    release(&ps);
    release(&ptr);
    release(&dst);
    release(&cand);
    release(&lab);
    free(pfirst);
    free(count);
    free(rptr);
    free(rpair);
    free(work);
    free(index);
    free(low);
    free(stack);
    free(call);
    free(it_pair);
    free(it_edge);
    free(comp);
    free(first_of);
    return result;
}

static PyMethodDef methods[] = {
    {"end_components", end_components, METH_VARARGS,
     "end_components(n, ps, ptr, dst, cand, labels) -> rounds\n\n"
     "Maximal end components: cand (uint8 per pair) is narrowed in place to the\n"
     "pairs inside end components; labels (int64 per state) receives the\n"
     "components of the last round, numbered by their smallest state."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "reversibility._ec",
    "Maximal end components on arrays (the compiled twin of "
    "reversibility.probability._fixpoints.end_components).",
    -1, methods,
};

PyMODINIT_FUNC
PyInit__ec(void)
{
    return PyModule_Create(&module);
}
