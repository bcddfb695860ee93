"""Result files: written whole (temporary file, then rename) and never with NaN in them."""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from .parameters import replace_atomic, write_atomic


class NonFiniteResultError(ValueError):
    """A result to be written contains NaN or infinity."""


def write_csv(path, header, data, comments=()) -> Path:
    """CSV with '# ' comment lines (parameters, units), a header row and finite numbers only."""
    data = np.atleast_2d(np.asarray(data, float))
    if data.size and not np.all(np.isfinite(data)):
        bad = np.argwhere(~np.isfinite(data))[0]
        raise NonFiniteResultError(f"{path}: refusing to write a non-finite value "
                                   f"(row {bad[0]}, column {header[bad[1]]!r})")
    buf = io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    buf.write(",".join(header) + "\n")
    np.savetxt(buf, data, delimiter=",", fmt="%.12g")
    write_atomic(path, buf.getvalue())
    return Path(path)


def save_figure(fig, path, **kwargs) -> Path:
    """Save a matplotlib figure atomically (the format follows the file name's suffix)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, **kwargs)
        replace_atomic(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
