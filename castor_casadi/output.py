"""Result files: written whole (castor_casadi.io), never with NaN in them, with their provenance."""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from . import provenance
from .io import is_stdout, open_output, write_text


class NonFiniteResultError(ValueError):
    """A result to be written contains NaN or infinity."""


def comment_block(sign: str = "#") -> str:
    """The provenance as comment lines (CSV, TOML)."""
    return "".join(f"{sign} {line}\n" for line in provenance.lines())


def write_csv(path, header, data, comments=()) -> Path | str:
    """CSV with '# ' comment lines (provenance, parameters, units), a header row and finite numbers
    only (``"%.12g"``, the form of ``np.savetxt``); ``path`` ``-`` is standard output. ``data``: rows (a
    2-D array or nested lists) or a list of columns (1-D numpy arrays of one length, e.g. a sweep's
    result columns: never stacked into one array). Written a chunk of rows at a time (`formatter`:
    compiled where a compiler is), into the one writer's temporary file, renamed when whole
    (`io.open_output`)."""
    from .compiled import formatter
    if isinstance(data, (list, tuple)) and data and all(isinstance(c, np.ndarray) and c.ndim == 1
                                                         for c in data):
        columns = [np.asarray(c) for c in data]
    else:
        data = np.atleast_2d(np.asarray(data, float))
        columns = [data[:, j] for j in range(data.shape[1])] if data.size else []
    n = len(columns[0]) if columns else 0
    first = None
    for j, c in enumerate(columns):                      # the first non-finite value, row by row
        bad = np.flatnonzero(~np.isfinite(np.asarray(c, float)))
        if bad.size and (first is None or bad[0] < first[0]):
            first = (int(bad[0]), j)
    if first is not None:
        raise NonFiniteResultError(f"{path}: refusing to write a non-finite value "
                                   f"(row {first[0]}, column {header[first[1]]!r})")
    head = io.StringIO()
    head.write(comment_block())
    for line in comments:
        head.write(f"# {line}\n")
    head.write(",".join(header) + "\n")
    template = formatter.Template([formatter.Field("" if j == 0 else ",", formatter.G12, c)
                                   for j, c in enumerate(columns)], "\n")
    with open_output(path) as fh:
        fh.write(head.getvalue())
        formatter.write(fh, template, n)
    return path if is_stdout(path) else Path(path)


def write_toml(path, text: str) -> Path | str:
    """A TOML file (a design) with the provenance as leading comment lines."""
    return write_text(path, comment_block() + text)


def save_figure(fig, path, **kwargs) -> Path | str:
    """Save a matplotlib figure whole (the format follows the file name's suffix), with the provenance
    in its metadata (PNG text chunks, SVG and PDF document info)."""
    fmt = kwargs.pop("format", None) or (Path(path).suffix[1:].lower() if not is_stdout(path) else "png")
    meta = provenance.figure_metadata(fmt) | kwargs.pop("metadata", {})
    with open_output(path, binary=True) as fh:
        fig.savefig(fh, format=fmt, metadata=meta, **kwargs)
    return path if is_stdout(path) else Path(path)


#: |b_P| beyond which a figure does not draw the push line (m): the asymptotes of Eq. 22 where F_P = 0
B_P_LIMIT = 3.0


def b_P_with_gaps(x, b_P, F_P, limit=B_P_LIMIT):
    """x and b_P for plotting with the asymptotes of Eq. 22 as gaps: points with |b_P| > limit are
    masked and a NaN is inserted wherever F_P changes sign between neighbours (no vertical lines)."""
    x = np.asarray(x, float)
    y = np.where(np.abs(b_P) <= limit, b_P, np.nan)
    cross = np.flatnonzero(np.sign(F_P[:-1]) != np.sign(F_P[1:])) + 1
    return np.insert(x, cross, np.nan), np.insert(y, cross, np.nan)
