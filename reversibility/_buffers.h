/* One-dimensional buffers for the compiled passes of reversibility (_ec.c, probability/_gs.c).
 *
 * get_buffer takes a C-contiguous 1-D buffer of `itemsize`-byte items whose
 * struct format is one of the characters of `fmt` (with an optional '=' or
 * '<' prefix), writable if asked, and raises TypeError naming `name`
 * otherwise; release gives it back (safe to call on one never taken).
 */
#ifndef REVERSIBILITY_BUFFERS_H
#define REVERSIBILITY_BUFFERS_H

#include <Python.h>
#include <string.h>

typedef struct {
    Py_buffer view;
    int held;
} Buf;

static int
get_buffer(PyObject *obj, Buf *b, const char *fmt, Py_ssize_t itemsize, int writable,
           const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) < 0)
        return -1;
    b->held = 1;
    if (b->view.itemsize != itemsize || b->view.ndim != 1 || b->view.format == NULL ||
        strchr(fmt, b->view.format[b->view.format[0] == '=' || b->view.format[0] == '<' ? 1 : 0]) ==
            NULL) {
        PyErr_Format(PyExc_TypeError, "%s: expected a contiguous 1-D array of %zd-byte items "
                     "(format '%s'), got format '%s'", name, itemsize, fmt,
                     b->view.format ? b->view.format : "?");
        return -1;
    }
    return 0;
}

static void
release(Buf *b)
{
    if (b->held) {
        PyBuffer_Release(&b->view);
        b->held = 0;
    }
}

#endif
