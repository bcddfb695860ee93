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
    only; ``path`` ``-`` is standard output."""
    data = np.atleast_2d(np.asarray(data, float))
    if data.size and not np.all(np.isfinite(data)):
        bad = np.argwhere(~np.isfinite(data))[0]
        raise NonFiniteResultError(f"{path}: refusing to write a non-finite value "
                                   f"(row {bad[0]}, column {header[bad[1]]!r})")
    buf = io.StringIO()
    buf.write(comment_block())
    for line in comments:
        buf.write(f"# {line}\n")
    buf.write(",".join(header) + "\n")
    np.savetxt(buf, data, delimiter=",", fmt="%.12g")
    return write_text(path, buf.getvalue())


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
