"""`castor-casadi bicycle`: the Whipple bicycle benchmark (Meijaard et al. 2007) built from the same
components as the chairs, linearised about upright straight running: the canonical matrices, eigenvalues
over speed, the weave and capsize speeds (root solves), a plot like the paper's Fig. 3 and a CSV."""
from __future__ import annotations

import math
from pathlib import Path

from . import HELP

DEFAULT_SPEEDS = "0:10:101"
#: most speeds of one run
MAX_SPEEDS = 100_000
#: the grid the weave and capsize speeds are bracketed on (at least), over the range of --speeds
BRACKET_POINTS = 201
SOURCE = ("J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab, \"Linearized dynamics equations for "
          "the balance and steer of a bicycle: a benchmark and review\", Proc. R. Soc. A 463:1955-1982, 2007, "
          "DOI 10.1098/rspa.2007.1857 (Table 1 parameters)")


def add_parser(sub):
    p = sub.add_parser("bicycle", help=HELP["bicycle"], description=__doc__.split(":", 1)[1].strip())
    p.add_argument("--speeds", default=DEFAULT_SPEEDS, metavar="START:STOP:N",
                   help=f"forward speeds in m/s, N evenly spaced from START to STOP (default {DEFAULT_SPEEDS})")
    p.add_argument("--method", choices=["tmt", "lagrange"], default="tmt",
                   help="derivation of the equations of motion (default tmt)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (speeds, eigenvalues as [re, im] pairs, weave_speed, "
                        "capsize_speed, M, C1, K0, K2) instead of the summary")
    p.add_argument("--out", default="castor_out/bicycle",
                   help="output folder for bicycle.csv and bicycle.png (default castor_out/bicycle)")
    p.add_argument("--no-plot", action="store_true", help="write the CSV only (no figure: no matplotlib)")
    return p


def parse_speeds(text: str):
    """``START:STOP:N``: N (1 <= N <= MAX_SPEEDS) speeds from START to STOP, finite, START < STOP when N > 1."""
    import numpy as np
    parts = text.split(":")
    try:
        if len(parts) == 3:
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
            if (math.isfinite(start) and math.isfinite(stop) and 1 <= n <= MAX_SPEEDS
                    and (start < stop or (n == 1 and start == stop))):
                return np.linspace(start, stop, n)
    except ValueError:
        pass
    raise ValueError(f"--speeds {text!r}: expected START:STOP:N with finite START < STOP in m/s and an "
                     f"integer N from 1 to {MAX_SPEEDS} (N = 1 needs START = STOP)")


def run(args) -> int:
    speeds = parse_speeds(args.speeds)
    from ..io import check_folder
    check_folder(args.out)
    import numpy as np

    from ..vehicles import bicycle as bike
    canon = bike.canonical(method=args.method)
    grid = np.linspace(speeds[0], speeds[-1], max(speeds.size, BRACKET_POINTS)) if speeds.size > 1 else speeds
    bounds = bike.stability(canon, grid)
    eig = np.array([canon.eigenvalues(v) for v in speeds])
    out = Path(args.out)
    _write(out, speeds, eig, canon, bounds, args.method, plot=not args.no_plot)
    files = [str(out / "bicycle.csv")] + ([] if args.no_plot else [str(out / "bicycle.png")])
    if args.json:
        from .common import dumps
        print(dumps(dict(speeds=speeds.tolist(),
                         eigenvalues=[[[z.real, z.imag] for z in row] for row in eig],
                         weave_speed=bounds.weave_speed, capsize_speed=bounds.capsize_speed,
                         M=canon.M.tolist(), C1=canon.C1.tolist(), K0=canon.K0.tolist(), K2=canon.K2.tolist(),
                         g=canon.g, method=args.method, source=SOURCE, files=files)))
        return 0
    print(f"Whipple bicycle benchmark ({args.method}): M q'' + v C1 q' + (g K0 + v^2 K2) q = 0, "
          f"q = (lean phi, steer delta), g = {canon.g:g} m/s^2")
    for name in ("M", "C1", "K0", "K2"):
        rows = getattr(canon, name)
        print(f"{name:>3} = [[{rows[0, 0]: .14f}, {rows[0, 1]: .14f}],")
        print(f"       [{rows[1, 0]: .14f}, {rows[1, 1]: .14f}]]")
    for label, value in (("weave speed", bounds.weave_speed), ("capsize speed", bounds.capsize_speed)):
        text = f"{value:.12f} m/s" if value is not None else \
            f"not in {speeds[0]:g}..{speeds[-1]:g} m/s"
        print(f"{label}: {text}")
    if bounds.weave_speed is not None and bounds.capsize_speed is not None:
        print(f"self-stable from {bounds.weave_speed:.6f} to {bounds.capsize_speed:.6f} m/s")
    print("wrote " + " and ".join(files))
    return 0


def _write(out: Path, speeds, eig, canon, bounds, method: str, plot: bool = True) -> None:
    """bicycle.csv and (``plot``) bicycle.png, both or neither (castor_casadi.io.staged_folder)."""
    import numpy as np

    from ..io import staged_folder
    from ..output import save_figure, write_csv
    header = ["v [m/s]"] + [f"eig{i}_{part} [1/s]" for i in range(1, 5) for part in ("re", "im")]
    data = np.column_stack([speeds] + [f(eig[:, i]) for i in range(4) for f in (np.real, np.imag)])
    comments = [f"castor_casadi bicycle, method={method}: eigenvalues of the Whipple bicycle benchmark "
                "(lean, steer) at each speed, sorted by real part", SOURCE,
                f"weave_speed = {bounds.weave_speed!r} m/s, capsize_speed = {bounds.capsize_speed!r} m/s"]
    fig = _plot(speeds, eig, bounds) if plot else None
    with staged_folder(out) as stage:
        write_csv(stage / "bicycle.csv", header, data, comments)
        if fig is not None:
            save_figure(fig, stage / "bicycle.png", dpi=120)


def _plot(speeds, eig, bounds):
    """Real parts (solid) and imaginary parts (dashed) of the eigenvalues vs speed (the paper's Fig. 3)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    dense = speeds.size >= 30                                  # lines, else markers
    re_style = dict(linestyle="-") if dense else dict(linestyle="none", marker=".")
    im_style = dict(linestyle="--") if dense else dict(linestyle="none", marker="x")
    for i in range(eig.shape[1]):
        ax.plot(speeds, eig[:, i].real, color="k", label="Re $\\lambda$" if i == 0 else None, **re_style)
        im = np.abs(eig[:, i].imag)
        ax.plot(speeds, np.where(im > 0, im, np.nan), color="0.45", label="|Im $\\lambda$|" if i == 0 else None,
                **im_style)
    if bounds.weave_speed is not None and bounds.capsize_speed is not None:
        ax.axvspan(bounds.weave_speed, bounds.capsize_speed, color="0.9", zorder=0,
                   label=f"self-stable {bounds.weave_speed:.4f}..{bounds.capsize_speed:.4f} m/s")
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.set_ylim(-10, 10)
    ax.set_xlim(speeds[0], speeds[-1] if speeds[-1] > speeds[0] else speeds[0] + 1)
    ax.set_xlabel("forward speed v [m/s]")
    ax.set_ylabel("eigenvalue $\\lambda$ [1/s]")
    ax.set_title("Whipple bicycle benchmark (Meijaard et al. 2007): eigenvalues vs speed")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    return fig
