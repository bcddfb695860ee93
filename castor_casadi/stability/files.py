"""The files of a stability run: one CSV per sweep and one figure, written together or not at all."""
from __future__ import annotations

from pathlib import Path

import numpy as np

#: CSV file of each sweep variable
CSV_NAMES = {"v_wc": "stability.csv", "L_ex": "stability_L_ex.csv", "castor_mass": "stability_castor_mass.csv"}
FIGURE_NAME = "stability.png"
X_TEXT = {"v_wc": "speed v_wc", "L_ex": "castor trail L_ex (every castor)",
          "castor_mass": "castor mass scale (1: 0.5 kg fork + 0.3 kg wheel)"}


def columns(s) -> tuple[list, np.ndarray]:
    """Header and data of a sweep: x, the push line b_P and F_P, the largest non-neutral real part, then
    each eigenvalue's real and imaginary part (sorted by descending real part)."""
    eig = s.eigenvalues
    k = eig.shape[1]
    head = [f"{s.x} [{s.unit}]", "b_P [m]", "F_P [N]", "growth [1/s]"]
    head += [f"eig{i}_{part} [1/s]" for i in range(1, k + 1) for part in ("re", "im")]
    data = np.column_stack([s.values, s.b_P, s.F_P, s.growth]
                           + [f(eig[:, i]) for i in range(k) for f in (np.real, np.imag)])
    return head, data


def comments(s, critical=()) -> list:
    where = f"at v_wc = {s.speed:g} m/s, " if s.speed is not None else ""
    kinds = sorted({(m.kind, m.dominant) for row in s.modes for m in row})
    out = [f"castor_casadi stability: chair {s.chair}, caregiver {s.caregiver} ({where}kappa = {s.kappa:g} 1/m), "
           f"eigenvalues over {X_TEXT[s.x]}; minimal state {', '.join(s.states)}",
           "free chair: constant push force F_P along b1 on the push line b_P that needs no free moment (M_P = 0); "
           "docs/stability.md",
           "modes seen (kind, what moves most): " + "; ".join(f"{k} {d}" for k, d in kinds),
           "growth = largest real part of the non-neutral eigenvalues (negative: the run is stable)"]
    out += [f"critical speed {c.speed:.10g} m/s ({'stabilising' if c.stabilising else 'destabilising'} with "
            f"speed, {c.mode.kind} mode, {c.mode.dominant})" for c in critical]
    return out


def write(out, sweeps: dict, critical=(), charts=None, flutter=(), figures: bool = True) -> list:
    """The CSV of each sweep (``sweeps``: x -> Sweep) and (``figures``) the figure, in folder ``out``
    (staged: castor_casadi.io.staged_folder); with flutter ``charts`` (x -> flutter.Chart) also their CSVs
    and FLUTTER_FIGURE. Returns the paths."""
    from ..io import staged_folder
    from ..output import save_figure, write_csv
    out, charts = Path(out), charts or {}
    figs = {}
    if figures:
        figs[FIGURE_NAME] = plot(sweeps, critical, flutter)
        if charts:
            figs[FLUTTER_FIGURE] = plot_charts(charts, flutter)
    names = [CSV_NAMES[x] for x in sweeps] + [CHART_NAMES[x] for x in charts] + list(figs)
    with staged_folder(out) as stage:
        for x, s in sweeps.items():
            head, data = columns(s)
            write_csv(stage / CSV_NAMES[x], head, data, comments(s, critical if x == "v_wc" else ()))
        for x, c in charts.items():
            head = [f"{c.x} [{CHART_UNITS[c.x]}]"] + [f"growth at {v:.6g} m/s [1/s]" for v in c.speeds]
            data = np.column_stack([c.values, np.where(np.isfinite(c.growth), c.growth, -1e300)])
            write_csv(stage / CHART_NAMES[x], head, data,
                      [f"castor_casadi stability: chair {c.chair}, {c.caregiver} caregiver, the largest real part "
                       f"of the castors' oscillatory swivel modes over {c.x} (every castor) and speed; -1e300: "
                       "no oscillatory swivel mode; > 0: flutter (docs/stability.md)"]
                      + [f"flutter speed {f.speed:.10g} m/s, castor {f.castor}, {f.direction}, {f.frequency:.6g} Hz"
                         for f in flutter])
        for name, fig in figs.items():
            save_figure(fig, stage / name, dpi=120)
    if figs:
        import matplotlib.pyplot as plt
        for fig in figs.values():
            plt.close(fig)
    return [out / n for n in names]


#: CSV of each flutter chart, and the chart's figure
CHART_NAMES = {"L_ex": "flutter_L_ex.csv", "c_delta": "flutter_c_delta.csv"}
CHART_UNITS = {"L_ex": "m", "c_delta": "N m s/rad"}
FLUTTER_FIGURE = "flutter.png"


def plot_charts(charts: dict, flutter=()):
    """One panel per chart: the growth rate of the castors' oscillatory swivel modes over (speed, x),
    the flutter region (growth > 0) shaded and its boundary drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(charts), figsize=(5 * len(charts), 4.2), constrained_layout=True,
                             squeeze=False)
    for ax, c in zip(axes[0], charts.values()):
        g = np.where(np.isfinite(c.growth), c.growth, np.nan)
        if c.speeds.size > 1 and c.values.size > 1:
            ax.contourf(c.speeds, c.values, np.nan_to_num(g, nan=-1.0) > 0, levels=[0.5, 1.5], colors=["#f4b6b6"])
            ax.contour(c.speeds, c.values, np.nan_to_num(g, nan=-1e9), levels=[0.0], colors="tab:red")
        ax.plot(*np.meshgrid(c.speeds, c.values), "k.", markersize=1.5)
        ax.set_xlabel("speed v_wc [m/s]")
        ax.set_ylabel(f"{c.x} [{CHART_UNITS[c.x]}] (every castor)")
        ax.set_title(f"{c.chair}: flutter (shaded) over {c.x} and speed", fontsize=10)
        ax.grid(True, alpha=0.3)
    return fig


def plot(sweeps: dict, critical=(), flutter=()):
    """One panel per sweep: real parts (solid) and |imaginary parts| (dashed) of the non-neutral
    eigenvalues on a symmetric-log axis (linear within +-1 1/s); the critical speeds marked."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(sweeps), figsize=(5 * len(sweeps), 4.2), constrained_layout=True,
                             squeeze=False)
    for ax, (x, s) in zip(axes[0], sweeps.items()):
        # the non-neutral eigenvalues (as many at every point of a sweep), by descending real part
        eig = np.array([[m.eigenvalue for m in row if m.kind != "neutral"] for row in s.modes])
        for i in range(eig.shape[1]):
            re = eig[:, i].real
            im = np.where(np.abs(eig[:, i].imag) > 0, np.abs(eig[:, i].imag), np.nan)
            ax.plot(s.values, re, "k-" if s.values.size > 1 else "k.", label="Re $\\lambda$" if i == 0 else None)
            ax.plot(s.values, im, "--", color="0.5", label="|Im $\\lambda$|" if i == 0 else None)
        if x == "v_wc":
            for c in critical:
                ax.axvline(c.speed, color="tab:red", linewidth=0.8, label=f"critical {c.speed:.3f} m/s")
            for f in flutter:
                ax.axvline(f.speed, color="tab:purple", linewidth=0.8, linestyle=":",
                           label=f"flutter {f.direction} {f.castor} {f.speed:.3f} m/s")
        ax.axhline(0.0, color="0.6", linewidth=0.8)
        ax.set_yscale("symlog", linthresh=1.0)          # the slow modes near 0 and the fast swivel decay
        ax.set_xlabel(f"{X_TEXT[x]} [{s.unit}]")
        ax.set_ylabel("eigenvalue $\\lambda$ [1/s]")
        where = f", v_wc = {s.speed:g} m/s" if s.speed is not None else ""
        ax.set_title(f"{s.chair}: {s.caregiver} chair{where}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
    return fig
