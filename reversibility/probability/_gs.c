/* Gauss-Seidel sweeps of sound bounds over the collapsed MDP, in one compiled pass.
 *
 * The Python version (reversibility/probability/_sweeps.py, gauss_seidel_py)
 * is the readable twin that tests/reversibility/test_probability_sweeps.py
 * holds this one to, value for value: both do the same float operations in
 * the same order (the build turns off fused multiply-adds for this file).
 *
 * A sweep visits the nodes in order (or in reverse order) and replaces each
 * node's value at once, so later nodes of the same sweep read it:
 *
 *   s_a    = sum over the outcomes e of row a, in order, of  p_e * v(y_e)
 *            (v(y_e) = values[node_e], or value_e for node_e = -1)
 *   lower: q_a = s_a * scale_a if s_a >= 2^-900 else 0;  v(x) = max(v(x), max_a q_a)
 *   upper: q_a = (s_a + 2^-900) * scale_a;                 v(x) = min(v(x), max_a q_a)
 *
 * The scales (computed by the caller) make q_a a rounding-proof bound of
 * the exact F_a(v)(x) = s_a / leave_a: below it for the lower iterate, above
 * it for the upper one. So a post-fixpoint stays a post-fixpoint, and a
 * pre-fixpoint a pre-fixpoint, through every update (the proof is in
 * _sweeps.py).
 *
 * gauss_seidel(group_ptr, edge_ptr, edge_node, edge_p, edge_value, scale,
 *              values, upper, backward) -> largest change of a value
 *   group_ptr  int64[N+1]  the rows of node x are group_ptr[x]:group_ptr[x+1]
 *   edge_ptr   int64[R+1]  the outcomes of row a are edge_ptr[a]:edge_ptr[a+1]
 *   edge_node  int32[E]    the node reached, or -1 for a state of fixed value
 *   edge_p     float64[E]  the outcome's probability
 *   edge_value float64[E]  the fixed value where edge_node is -1
 *   scale      float64[R]  per row: the rounding-proof 1 / leave (see above)
 *   values     float64[N]  in: the iterate; out: after one sweep
 *   upper      bool        the upper iterate (else the lower one)
 *   backward   bool        visit the nodes from the last to the first
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "../_buffers.h"

/* 2^-900: below it a sum may hold products rounded in the subnormal range. */
#define TINY 0x1p-900

static PyObject *
gauss_seidel(PyObject *self, PyObject *args)
{
    PyObject *gp_o, *ep_o, *en_o, *p_o, *ev_o, *sc_o, *v_o;
    int upper, backward;
    if (!PyArg_ParseTuple(args, "OOOOOOOpp", &gp_o, &ep_o, &en_o, &p_o, &ev_o, &sc_o, &v_o,
                          &upper, &backward))
        return NULL;
    Buf gp = {0}, ep = {0}, en = {0}, pb = {0}, ev = {0}, sc = {0}, vb = {0};
    PyObject *result = NULL;
    if (get_buffer(gp_o, &gp, "lq", 8, 0, "group_ptr") < 0 ||
        get_buffer(ep_o, &ep, "lq", 8, 0, "edge_ptr") < 0 ||
        get_buffer(en_o, &en, "i", 4, 0, "edge_node") < 0 ||
        get_buffer(p_o, &pb, "d", 8, 0, "edge_p") < 0 ||
        get_buffer(ev_o, &ev, "d", 8, 0, "edge_value") < 0 ||
        get_buffer(sc_o, &sc, "d", 8, 0, "scale") < 0 ||
        get_buffer(v_o, &vb, "d", 8, 1, "values") < 0)
        goto done;
    Py_ssize_t N = vb.view.shape[0], R = sc.view.shape[0], E = en.view.shape[0];
    const int64_t *GP = gp.view.buf, *EP = ep.view.buf;
    const int32_t *EN = en.view.buf;
    const double *P = pb.view.buf, *EV = ev.view.buf, *SC = sc.view.buf;
    double *V = vb.view.buf;
    if (gp.view.shape[0] != N + 1 || ep.view.shape[0] != R + 1 || pb.view.shape[0] != E ||
        ev.view.shape[0] != E || GP[0] != 0 || GP[N] != R || EP[0] != 0 || EP[R] != E) {
        PyErr_SetString(PyExc_ValueError, "gauss_seidel: array lengths do not match");
        goto done;
    }
    for (Py_ssize_t x = 0; x < N; x++) {
        if (GP[x + 1] < GP[x]) {
            PyErr_SetString(PyExc_ValueError, "gauss_seidel: group_ptr must be non-decreasing");
            goto done;
        }
    }
    for (Py_ssize_t a = 0; a < R; a++) {
        if (EP[a + 1] < EP[a]) {
            PyErr_SetString(PyExc_ValueError, "gauss_seidel: edge_ptr must be non-decreasing");
            goto done;
        }
    }
    double change = 0.0;
    int bad = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < N && !bad; k++) {
        Py_ssize_t x = backward ? N - 1 - k : k;
        if (GP[x] == GP[x + 1])
            continue;
        double best = -1.0;
        for (int64_t a = GP[x]; a < GP[x + 1]; a++) {
            double s = 0.0;
            for (int64_t e = EP[a]; e < EP[a + 1]; e++) {
                int32_t y = EN[e];
                if (y >= N || y < -1) {
                    bad = 1;
                    break;
                }
                s += P[e] * (y >= 0 ? V[y] : EV[e]);
            }
            double q;
            if (upper)
                q = (s + TINY) * SC[a];
            else
                q = s >= TINY ? s * SC[a] : 0.0;
            if (q > best)
                best = q;
        }
        double old = V[x];
        if (upper ? best < old : best > old) {
            V[x] = best;
            double d = fabs(best - old);
            if (d > change)
                change = d;
        }
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "gauss_seidel: a node is out of range");
        goto done;
    }
    result = PyFloat_FromDouble(change);
done:
    release(&gp);
    release(&ep);
    release(&en);
    release(&pb);
    release(&ev);
    release(&sc);
    release(&vb);
    return result;
}

static PyMethodDef methods[] = {
    {"gauss_seidel", gauss_seidel, METH_VARARGS,
     "gauss_seidel(group_ptr, edge_ptr, edge_node, edge_p, edge_value, scale, values, "
     "upper, backward) -> change\n\n"
     "One Gauss-Seidel sweep of a sound lower (or upper) iterate, in place; returns\n"
     "the largest change of a value."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "reversibility.probability._gs",
    "Gauss-Seidel sweeps of sound bounds (the compiled twin of "
    "reversibility.probability._sweeps.gauss_seidel_py).",
    -1, methods,
};

PyMODINIT_FUNC
PyInit__gs(void)
{
    return PyModule_Create(&module);
}
