/* slitflow.io.dump._numkernel: the numeric block of a text dump (the atom lines) into doubles.
 *
 * Built when slitflow is installed (setup.py, optional: without a C compiler the install
 * succeeds and slitflow.io.dump.blocks uses pandas). One pass over the bytes both splits and converts,
 * which pandas' tokenizer does in two; the GIL is released, so the reader's threads scale.
 *
 * Exactness: every number is the correctly rounded double of its text. The fast path is
 * Clinger's exact case (mantissa <= 2^53, power of ten <= 22: one IEEE multiply or divide of
 * two exact doubles); everything else (more digits, large exponents, nan, inf) goes to
 * PyOS_string_to_double, Python's own correctly rounded and locale-independent conversion, so
 * the kernel accepts exactly the tokens float() accepts (without underscores).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

static const double P10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static int is_ws(char c) { return c == ' ' || c == '\t' || c == '\r'; }
static int is_end(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

/* A token the fast path does not cover: Python's conversion on a NUL-terminated copy. It
   needs the GIL, which is taken back for the call (such tokens are rare in a dump). */
static const char *slow(const char *p, const char *end, double *v, PyThreadState **ts) {
    char tmp[128];
    const char *q = p;
    while (q < end && !is_end(*q)) q++;
    size_t len = (size_t)(q - p);
    if (len == 0 || len >= sizeof tmp) return NULL;
    memcpy(tmp, p, len);
    tmp[len] = 0;
    char *e = tmp;
    PyEval_RestoreThread(*ts);
    double d = PyOS_string_to_double(tmp, &e, NULL);
    int ok = !PyErr_Occurred() && (size_t)(e - tmp) == len;
    PyErr_Clear();
    *ts = PyEval_SaveThread();
    if (!ok) return NULL;
    *v = d;
    return q;
}

static const char *number(const char *p, const char *end, double *v, PyThreadState **ts) {
    const char *s = p;
    int neg = 0;
    if (p < end && (*p == '-' || *p == '+')) { neg = (*p == '-'); p++; }
    uint64_t m = 0;
    int nd = 0, frac = 0, any = 0;
    while (p < end && (unsigned)(*p - '0') < 10) {
        if (nd < 19) { m = m * 10 + (uint64_t)(*p - '0'); if (m) nd++; }
        else return slow(s, end, v, ts);
        p++; any = 1;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && (unsigned)(*p - '0') < 10) {
            if (nd < 19) { m = m * 10 + (uint64_t)(*p - '0'); if (m) nd++; frac++; }
            else return slow(s, end, v, ts);
            p++; any = 1;
        }
    }
    if (!any) return slow(s, end, v, ts);          /* nan, inf, garbage */
    int e10 = 0;
    if (p < end && (*p == 'e' || *p == 'E')) {
        p++;
        int eneg = 0, ed = 0;
        if (p < end && (*p == '-' || *p == '+')) { eneg = (*p == '-'); p++; }
        while (p < end && (unsigned)(*p - '0') < 10) {
            if (e10 < 100000) e10 = e10 * 10 + (*p - '0');
            p++; ed++;
        }
        if (!ed) return NULL;
        if (eneg) e10 = -e10;
    }
    if (p < end && !is_end(*p)) return NULL;
    e10 -= frac;
    if (m == 0) { *v = neg ? -0.0 : 0.0; return p; }
    if (m > (1ULL << 53) || e10 < -22 || e10 > 22) return slow(s, end, v, ts);
    double d = (double)m;
    d = e10 < 0 ? d / P10[-e10] : d * P10[e10];
    *v = neg ? -d : d;
    return p;
}

/* nrows lines of ncols numbers into out (column-major: out[j*nrows + i]). Returns 0, or the
   1-based line (within the block) of the first line that is not exactly ncols numbers followed
   by a newline. */
static Py_ssize_t parse(const char *buf, Py_ssize_t n, Py_ssize_t nrows, Py_ssize_t ncols,
                        double *out, PyThreadState **ts) {
    const char *p = buf, *end = buf + n;
    for (Py_ssize_t i = 0; i < nrows; i++) {
        for (Py_ssize_t j = 0; j < ncols; j++) {
            while (p < end && is_ws(*p)) p++;
            if (p >= end || *p == '\n') return i + 1;
            double v;
            const char *q = number(p, end, &v, ts);
            if (!q) return i + 1;
            out[j * nrows + i] = v;
            p = q;
        }
        while (p < end && is_ws(*p)) p++;
        if (p >= end || *p != '\n') return i + 1;
        p++;
    }
    return p == end ? 0 : nrows + 1;
}

static PyObject *parse_block(PyObject *self, PyObject *args) {
    Py_buffer in, out;
    Py_ssize_t nrows, ncols;
    (void)self;
    if (!PyArg_ParseTuple(args, "y*nnw*", &in, &nrows, &ncols, &out)) return NULL;
    if (nrows < 0 || ncols < 0 || (ncols && nrows > PY_SSIZE_T_MAX / 8 / ncols)
            || out.len < nrows * ncols * (Py_ssize_t)sizeof(double)) {
        PyBuffer_Release(&in);
        PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "out must hold nrows * ncols float64 values");
        return NULL;
    }
    PyThreadState *ts = PyEval_SaveThread();
    Py_ssize_t bad = parse((const char *)in.buf, in.len, nrows, ncols, (double *)out.buf, &ts);
    PyEval_RestoreThread(ts);
    PyBuffer_Release(&in);
    PyBuffer_Release(&out);
    return PyLong_FromSsize_t(bad);
}

static PyMethodDef methods[] = {
    {"parse_block", parse_block, METH_VARARGS,
     "parse_block(block, nrows, ncols, out) -> 0 or the 1-based bad line.\n\n"
     "Fills the writable float64 buffer out column by column (out[j*nrows + i])."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, .m_name = "_numkernel",
    .m_doc = "Exact one-pass parser of the numeric blocks of text dumps.", .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__numkernel(void) { return PyModule_Create(&module); }
