"""Rows of text from columns of numbers, at the solver's pace: the streaming writers' compiled formatter.

A sweep of 10⁵ steady states costs about 1 µs of CPU per point; Python's own float formatting costs
0.3-0.9 µs per *number* (a JSON line of the thesis chair has 25 of them). `Template` describes one row of
text as literal pieces and fields, each field a column of float64 values and a kind:

- ``REPR``: Python's ``repr`` of the float, the form ``json.dumps`` writes (shortest round trip, ``1e-05``,
  ``1e+16``, ``-0.0``); NaN gives the field's ``nan`` text (``null`` for b_P), other non-finite values
  are refused before anything is written;
- ``G12``: ``"%.12g" % x`` (the CSV writer's form, that of ``np.savetxt(fmt="%.12g")``);
- ``FIXED``, ``EXP``: ``"%W.Pf"``, ``"%W.Pe"`` (the printed table; the C library's `snprintf`); NaN gives
  ``nan``;
- ``TEXT``: a code column (whole numbers) indexing the field's ``texts`` (branch names, ``true``/``false``,
  a point's warnings as JSON).

`rows(template, start, stop)` formats rows ``start:stop`` in one call of a small C library (compiled once
into the compile cache, verified and loaded like every other library there: `castor_casadi.cache`). Its
floats are converted by an exact method: the value is scaled into 12 (``G12``) or 17 (``REPR``) digits
with 64-bit long double arithmetic, and where that rounding could be off by one (the scaled value within
a safe margin of a rounding or round-trip boundary, a power of two, a subnormal) the C library's own
correctly rounded ``snprintf`` and ``strtod`` decide; the bytes are then Python's (tests/test_formatter.py
compares them with Python's formatting on millions of values). Without a compiler (or the
``CASTOR_CASADI_BACKEND=vm`` backend) the same rows come from Python's own formatting (`_python_rows`).
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPR, G12, FIXED, TEXT, EXP = 1, 2, 3, 4, 5
#: the most bytes one formatted number may take (REPR and G12: at most 24; FIXED: see `_bound`)
_NUMBER = 32

_SOURCE = r"""
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if LDBL_MANT_DIG >= 64
#define FAST 1
static long double P10[700];           /* 10^(k - 350), correctly rounded */
static int ready = 0;
static void init(void) {
    char b[16];
    for (int k = 0; k < 700; k++) { snprintf(b, sizeof b, "1e%d", k - 350); P10[k] = strtold(b, 0); }
    ready = 1;
}
#else
#define FAST 0
#endif

/* the digits of c (0 < c < 10^19) without trailing zeros into d; their count */
static int digits(uint64_t c, char *d) {
    char t[24]; int n = 0;
    while (c % 10 == 0) c /= 10;
    while (c) { t[n++] = (char)('0' + c % 10); c /= 10; }
    for (int i = 0; i < n; i++) d[i] = t[n - 1 - i];
    return n;
}

/* value 0.D x 10^(X+1) (D: nd digits, X the exponent of the first digit) in Python's layouts */
static int exp_form(char *o, const char *d, int nd, int X) {
    int k = 0;
    o[k++] = d[0];
    if (nd > 1) { o[k++] = '.'; memcpy(o + k, d + 1, nd - 1); k += nd - 1; }
    o[k++] = 'e'; o[k++] = X < 0 ? '-' : '+';
    int a = X < 0 ? -X : X;
    if (a >= 100) { o[k++] = (char)('0' + a / 100); a %= 100; }
    o[k++] = (char)('0' + a / 10); o[k++] = (char)('0' + a % 10);
    return k;
}

static int fixed_form(char *o, const char *d, int nd, int X, int dot0) {
    int k = 0;
    if (X < 0) {
        o[k++] = '0'; o[k++] = '.';
        for (int i = 0; i < -X - 1; i++) o[k++] = '0';
        memcpy(o + k, d, nd); k += nd;
    } else if (nd <= X + 1) {
        memcpy(o + k, d, nd); k += nd;
        for (int i = 0; i < X + 1 - nd; i++) o[k++] = '0';
        if (dot0) { o[k++] = '.'; o[k++] = '0'; }
    } else {
        memcpy(o + k, d, X + 1); k += X + 1;
        o[k++] = '.';
        memcpy(o + k, d + X + 1, nd - X - 1); k += nd - X - 1;
    }
    return k;
}

/* digits and exponent of an "%.*e" string s */
static int parse_e(const char *s, char *d, int *X) {
    int nd = 0;
    const char *p = s;
    if (*p == '-') p++;
    for (; *p && *p != 'e'; p++) if (*p >= '0' && *p <= '9') d[nd++] = *p;
    *X = atoi(p + 1);
    while (nd > 1 && d[nd - 1] == '0') nd--;
    return nd;
}

static int layout_repr(char *o, int neg, const char *d, int nd, int X) {
    int k = 0;
    if (neg) o[k++] = '-';
    if (X < -4 || X >= 16) return k + exp_form(o + k, d, nd, X);
    return k + fixed_form(o + k, d, nd, X, 1);
}

static int layout_g12(char *o, int neg, const char *d, int nd, int X) {
    int k = 0;
    if (neg) o[k++] = '-';
    if (X < -4 || X >= 12) return k + exp_form(o + k, d, nd, X);
    return k + fixed_form(o + k, d, nd, X, 0);
}

/* the shortest digits that round-trip, the nearest of them (dtoa mode 0, Python's repr), exactly: the
   correctly rounded p digits for the smallest p >= from that round-trips (the caller knows that fewer
   digits do not; p = 15 covers every shorter string of a normal number: its trailing zeros are
   stripped); a power of two (its interval is wider above) and a subnormal try the next decimal up too */
static int repr_exact(double x, char *o, int from) {
    char s[40], d[24]; int X, nd;
    double ax = fabs(x);
    uint64_t bits; memcpy(&bits, &ax, 8);
    int odd_case = ax < DBL_MIN || (bits & 0xFFFFFFFFFFFFFull) == 0;
    for (int p = from; p <= 17; p++) {
        snprintf(s, sizeof s, "%.*e", p - 1, ax);
        double back = strtod(s, 0);
        if (back == ax) { nd = parse_e(s, d, &X); return layout_repr(o, signbit(x) != 0, d, nd, X); }
        if (odd_case && back < ax) {
            char t[24]; int n2 = 0;
            for (const char *q = s; *q && *q != 'e'; q++) if (*q >= '0' && *q <= '9') t[n2++] = *q;
            X = atoi(strchr(s, 'e') + 1);
            int i = n2 - 1;
            while (i >= 0 && t[i] == '9') t[i--] = '0';
            if (i < 0) { t[0] = '1'; X++; } else t[i]++;
            char u[48]; int k = 0;
            u[k++] = t[0]; u[k++] = '.'; memcpy(u + k, t + 1, n2 - 1); k += n2 - 1;
            snprintf(u + k, sizeof u - k, "e%d", X);
            if (strtod(u, 0) == ax) {
                nd = n2; while (nd > 1 && t[nd - 1] == '0') nd--;
                return layout_repr(o, signbit(x) != 0, t, nd, X);
            }
        }
    }
    return 0;                     /* not reached: 17 digits always round-trip */
}

static int g12_exact(double x, char *o) { return snprintf(o, _NUMBER_, "%.12g", x); }

#if FAST
/* |x| scaled to [10^D, 10^(D+1)) in long double (error below 0.011 units for D = 16), with e the decimal
   exponent of x's first digit; 0 when out of the table's range */
static int scaled(double ax, int D, long double *y, int *e) {
    uint64_t bits; memcpy(&bits, &ax, 8);
    int ex = (int)((bits >> 52) & 0x7FF) - 1023;                /* ax in [2^ex, 2^(ex+1)) */
    int k = (int)floor(ex * 0.30102999566398120);                 /* <= floor(log10(ax)) <= k + 1 */
    if (k < -330 || k > 330) return 0;
    long double v = (long double)ax * P10[350 + D - k];
    if (v >= P10[350 + D + 1]) { k++; v = (long double)ax * P10[350 + D - k]; }
    *y = v; *e = k;
    return 1;
}
#endif

/* rounded to a multiple of `unit`: diff = y - c * unit from c17 = round(y), d17 = y - c17, exactly */
static uint64_t round_to(uint64_t c17, long double d17, uint64_t unit, long double *diff) {
    uint64_t c = (c17 + unit / 2) / unit;
    long double r = (long double)((int64_t)c17 - (int64_t)(c * unit)) + d17;
    if (r < -(long double)unit / 2) { c--; r += unit; }
    else if (r > (long double)unit / 2) { c++; r -= unit; }
    *diff = r;
    return c;
}

static int repr_of(double x, char *o) {
    if (x == 0) { if (signbit(x)) { memcpy(o, "-0.0", 4); return 4; } memcpy(o, "0.0", 3); return 3; }
#if FAST
    double ax = fabs(x);
    uint64_t bits; memcpy(&bits, &ax, 8);
    if (ax < DBL_MIN) return repr_exact(x, o, 1);
    long double y; int e;
    if (!scaled(ax, 16, &y, &e)) return repr_exact(x, o, 1);
    int ex = (int)((bits >> 52) & 0x7FF) - 1023;
    long double h = ldexpl(1.0L, ex - 53) * P10[350 + 16 - e];     /* half an ulp of x, in units of y */
    /* below x the interval is as wide, except at a power of two: there the ulp below is half */
    long double h_below = (bits & 0xFFFFFFFFFFFFFull) == 0 ? h / 2 : h;
    const long double M = 0.02L;
    uint64_t c17 = (uint64_t)(y + 0.5L);
    long double d17 = y - (long double)c17;
    static const uint64_t units[3] = {100, 10, 1};
    static const uint64_t tops[3] = {1000000000000000ull, 10000000000000000ull, 100000000000000000ull};
    for (int i = 0; i < 3; i++) {
        long double diff;                             /* y - c * unit: > 0 when the candidate is below x */
        uint64_t u = units[i];
        uint64_t c = round_to(c17, d17, u, &diff);
        long double a = fabsl(diff), edge = diff > 0 ? h_below : h;
        if (fabsl(a - (long double)u / 2) < M || fabsl(a - edge) < M)
            return repr_exact(x, o, 15 + i);          /* near a tie or the round trip's edge: decide exactly */
        int ok = a < edge;
        if (!ok && diff > 0 && h_below < h) {          /* a power of two: the next candidate up, in the wider half */
            long double up = (long double)u - a;
            if (fabsl(up - h) < M) return repr_exact(x, o, 15 + i);
            if (up < h) { c++; ok = 1; }
        }
        if (ok) {
            char d[24]; int X = e;
            if (c >= tops[i]) { c /= 10; X++; }
            int nd = digits(c, d);
            return layout_repr(o, x < 0, d, nd, X);
        }
    }
#endif
    return repr_exact(x, o, 1);
}

static int g12_of(double x, char *o) {
    if (x == 0) { if (signbit(x)) { memcpy(o, "-0", 2); return 2; } o[0] = '0'; return 1; }
#if FAST
    double ax = fabs(x);
    long double y; int e;
    if (ax < DBL_MIN || !scaled(ax, 11, &y, &e)) return g12_exact(x, o);
    uint64_t c = (uint64_t)(y + 0.5L);
    if (fabsl(fabsl(y - (long double)c) - 0.5L) < 1e-4L) return g12_exact(x, o);
    int X = e;
    if (c >= 1000000000000ull) { c /= 10; X++; }
    char d[24];
    int nd = digits(c, d);
    return layout_g12(o, x < 0, d, nd, X);
#else
    return g12_exact(x, o);
#endif
}

/* Format rows [0, n) of the fields into out (capacity cap). Row r: for each field f, lit[f] then the
   value of column col[f] at r; then tail. Returns the number of whole rows written; *used the bytes. */
long castor_format_rows(long n, int nf, const int *kind, const int *width, const int *prec,
                        const int *same, const double *const *col, const char *const *lit,
                        const long *lit_len, const char *const *nan_text, const long *nan_len,
                        const char *const *const *texts, const long *const *text_len,
                        const char *tail, long tail_len, char *out, long cap, long *used) {
#if FAST
    if (!ready) init();
#endif
    long pos = 0;
    long start[256], len[256];
    if (nf > 256) return 0;
    for (long r = 0; r < n; r++) {
        long row = pos;
        for (int f = 0; f < nf; f++) {
            if (cap - pos < lit_len[f] + tail_len + 64) { *used = row; return r; }
            memcpy(out + pos, lit[f], lit_len[f]); pos += lit_len[f];
            if (same[f] >= 0) {                          /* the same value as an earlier field of the row */
                memcpy(out + pos, out + start[same[f]], len[same[f]]);
                start[f] = pos; len[f] = len[same[f]]; pos += len[f];
                continue;
            }
            double x = col[f][r];
            long k = 0;
            if (kind[f] == 4) {
                long code = (long)x;
                if (cap - pos < text_len[f][code] + tail_len + 64) { *used = row; return r; }
                memcpy(out + pos, texts[f][code], text_len[f][code]); k = text_len[f][code];
            } else if (x != x && nan_len[f] >= 0) {
                if (cap - pos < nan_len[f] + tail_len + 64) { *used = row; return r; }
                memcpy(out + pos, nan_text[f], nan_len[f]); k = nan_len[f];
            } else if (kind[f] == 1) {
                k = repr_of(x, out + pos);
            } else if (kind[f] == 2) {
                k = g12_of(x, out + pos);
            } else {
                int w = snprintf(out + pos, cap - pos, kind[f] == 5 ? "%*.*e" : "%*.*f", width[f], prec[f], x);
                if (w < 0 || w + tail_len >= cap - pos) { *used = row; return r; }
                k = w;
            }
            start[f] = pos; len[f] = k; pos += k;
        }
        if (cap - pos < tail_len) { *used = row; return r; }
        memcpy(out + pos, tail, tail_len); pos += tail_len;
    }
    *used = pos;
    return n;
}

/* test hooks: one number in one kind */
int castor_format_one(int kind, double x, char *o) {
#if FAST
    if (!ready) init();
#endif
    return kind == 1 ? repr_of(x, o) : g12_of(x, o); }
""".replace("_NUMBER_", str(_NUMBER))


@dataclass
class Field:
    """One field of a row: ``lit`` (text before it), ``kind``, ``column`` (the values of every row: an
    array of numbers, or whole-number codes for TEXT; or a function ``column(start, stop)`` giving those
    of rows start:stop, which may also set ``texts``), ``width``/``prec`` (FIXED), ``nan`` (text for
    NaN; None: NaN is refused), ``texts`` (TEXT: the strings the codes index)."""
    lit: str
    kind: int
    column: object
    width: int = 0
    prec: int = 0
    nan: str | None = None
    texts: tuple = ()


@dataclass
class Template:
    """A row of text: its fields, then ``tail`` (the row's end, e.g. ``"\\n"``)."""
    fields: list = field(default_factory=list)
    tail: str = "\n"

    def check_finite(self, message) -> None:
        """Refuse a non-finite value of a number field (NaN only where the field has a ``nan`` text):
        ``message(field, row)`` is the error's text; checked before anything is written."""
        for f in self.fields:
            if f.kind == TEXT or callable(f.column):
                continue
            v = np.asarray(f.column)
            bad = ~np.isfinite(v) if f.nan is None else np.isinf(v)
            if bad.any():
                raise ValueError(message(f, int(np.flatnonzero(bad)[0])))


@functools.lru_cache(maxsize=None)
def _library():
    """The compiled formatter (ctypes), or None without a compiler, with the VM backend, or when the
    cache refuses it (then Python's formatting writes the same text)."""
    import subprocess                            # (only a build runs the compiler)

    from . import backend
    from .cache import UnsafeCache, hash_record, load_verified, private_dir, record_path, write_private
    if backend.backend() == "vm" or backend.compiler() is None:
        return None
    command = [*backend.compiler(), *backend.cflags()]
    digest = hashlib.sha256((_SOURCE + "\0" + " ".join(command)).encode()).hexdigest()[:16]
    try:
        folder = private_dir(backend.cache_dir().absolute())
        target = folder / f"text_format_{digest}.so"
        lib = load_verified(target, ctypes.CDLL)
        if lib is None:
            with tempfile.TemporaryDirectory(dir=folder, prefix=f".build-{os.getpid()}-") as tmp:
                Path(tmp, "text_format.c").write_text(_SOURCE)
                subprocess.run([*command, "text_format.c", "-o", "text_format.so", "-lm"], cwd=tmp, check=True,
                               capture_output=True)
                data = Path(tmp, "text_format.so").read_bytes()
            write_private(target, data)
            write_private(record_path(target), hash_record(data, target.name))
            lib = load_verified(target, ctypes.CDLL)
    except (UnsafeCache, OSError, subprocess.CalledProcessError):
        return None
    if lib is None:
        return None
    f = lib.castor_format_rows
    f.restype = ctypes.c_long
    lib.castor_format_one.restype = ctypes.c_int
    return lib


def compiled() -> bool:
    """Whether rows are formatted by the compiled C (else Python's own formatting)."""
    return _library() is not None


def rows(t: Template, start: int, stop: int, python: bool = False) -> str:
    """The text of rows ``start:stop`` of template ``t`` (``python``: Python's formatting, the reference)."""
    lib = None if python else _library()
    if lib is None:
        return _python_rows(t, start, stop)
    return _compiled_rows(lib, t, start, stop).decode()


def _compiled_rows(lib, t: Template, start: int, stop: int) -> bytes:
    n, nf = stop - start, len(t.fields)
    keep, cols, same, first, arrays = [], [], [], {}, {}
    for i, f in enumerate(t.fields):
        a = arrays.get(id(f.column))
        if a is None:
            a = f.column(start, stop) if callable(f.column) else f.column[start:stop]
            a = arrays[id(f.column)] = np.ascontiguousarray(a, float)
            keep.append((f.column, a))           # (the column too: its id stays its own while in use)
        cols.append(a.ctypes.data)
        j = first.setdefault((id(f.column), f.kind, f.width, f.prec, f.nan, f.texts), i)
        same.append(j if j != i else -1)
    lits = [f.lit.encode() for f in t.fields]
    nans = [(f.nan or "").encode() for f in t.fields]
    text_arrays = []
    for f in t.fields:
        enc = [s.encode() for s in f.texts] or [b""]
        text_arrays.append(((ctypes.c_char_p * len(enc))(*enc), (ctypes.c_long * len(enc))(*map(len, enc)), enc))
    I = ctypes.c_int * nf
    args = [I(*(f.kind for f in t.fields)), I(*(f.width for f in t.fields)), I(*(f.prec for f in t.fields)),
            I(*same), (ctypes.c_void_p * nf)(*cols), (ctypes.c_char_p * nf)(*lits),
            (ctypes.c_long * nf)(*map(len, lits)), (ctypes.c_char_p * nf)(*nans),
            (ctypes.c_long * nf)(*(len(s) if f.nan is not None else -1 for s, f in zip(nans, t.fields))),
            (ctypes.c_void_p * nf)(*(ctypes.cast(a[0], ctypes.c_void_p) for a in text_arrays)),
            (ctypes.c_void_p * nf)(*(ctypes.cast(a[1], ctypes.c_void_p) for a in text_arrays))]
    tail = t.tail.encode()
    per_row = len(tail) + sum(len(s) + _NUMBER + max(f.width, 0) + len(n_) for s, f, n_ in zip(lits, t.fields, nans))
    texts_bytes = sum(int(np.asarray([len(x) for x in a[2]])[arrays[id(f.column)].astype(np.intp)].sum())
                      for a, f in zip(text_arrays, t.fields) if f.kind == TEXT)
    parts, done = [], 0
    while done < n:
        cap = max(per_row * (n - done) + texts_bytes + 64, 4096)
        buf = _buffer(cap)
        used = ctypes.c_long(0)
        args[4] = (ctypes.c_void_p * nf)(*(c + 8 * done for c in cols))
        got = lib.castor_format_rows(ctypes.c_long(n - done), ctypes.c_int(nf), *args, tail, ctypes.c_long(len(tail)),
                                     ctypes.c_void_p(buf.ctypes.data), ctypes.c_long(cap), ctypes.byref(used))
        parts.append(buf[:used.value].tobytes())
        if got == 0 and used.value == 0:
            per_row *= 4                             # a FIXED number wider than its bound: a bigger buffer
        done += got
    return b"".join(parts) if len(parts) != 1 else parts[0]


_scratch: list = [np.empty(0, np.uint8)]


def _buffer(size: int) -> np.ndarray:
    """A scratch buffer of at least ``size`` bytes (kept for the next chunk: not zeroed, not reallocated)."""
    if _scratch[0].size < size:
        _scratch[0] = np.empty(size, np.uint8)
    return _scratch[0]


def _python_rows(t: Template, start: int, stop: int) -> str:
    """The reference: each field formatted by Python (``repr``, ``%.12g``, ``%W.Pf``, the texts)."""
    def one(f: Field, x) -> str:
        if f.kind == TEXT:
            return f.texts[int(x)]
        if x != x and f.nan is not None:
            return f.nan
        if f.kind == REPR:
            return repr(float(x))
        if f.kind == G12:
            return "%.12g" % x
        return ("%*.*e" if f.kind == EXP else "%*.*f") % (f.width, f.prec, x)
    columns = [np.asarray(f.column(start, stop) if callable(f.column) else f.column[start:stop]).tolist()
               for f in t.fields]
    out = []
    for values in zip(*columns):
        out.append("".join(f.lit + one(f, x) for f, x in zip(t.fields, values)) + t.tail)
    return "".join(out)


def one(kind: int, x: float) -> str:
    """One number formatted by the compiled C (REPR or G12; tests)."""
    lib = _library()
    buf = ctypes.create_string_buffer(64)
    k = lib.castor_format_one(ctypes.c_int(kind), ctypes.c_double(x), buf)
    return buf.raw[:k].decode("ascii")


def write(fh, t: Template, n: int, chunk: int = 4096) -> None:
    """Rows 0:n of template ``t`` written to text stream ``fh`` a chunk of rows at a time (the memory:
    one chunk's text); UTF-8 bytes straight into the stream's binary buffer where it has one."""
    lib = _library()
    raw = getattr(fh, "buffer", None) if lib is not None and (getattr(fh, "encoding", "") or "").lower().replace(
        "-", "") == "utf8" else None
    if raw is not None:
        fh.flush()
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        if raw is not None:
            raw.write(_compiled_rows(lib, t, start, stop))
        else:
            fh.write(rows(t, start, stop))
    if raw is not None:
        raw.flush()
