"""`castor-casadi stability`: straight-running (or steady-turning) stability of the free chair, pushed by a
constant force F_P on the push line that needs no free moment, with realistic castor masses: eigenvalues
over speed, castor trail and castor mass, their modes, the critical speeds, the castors' flutter speeds
and flutter chart (tyres that slip, sprung mounts), CSV files and figures."""
from __future__ import annotations

from pathlib import Path

from . import HELP

DEFAULT_SPEEDS = "0.1:3:59"
DEFAULT_TRAILS = "0.01:0.15:29"
DEFAULT_MASS_SCALES = "0:4:21"
DEFAULT_SPEED = 0.8
DEFAULT_DAMPINGS = "0:0.05:11"
#: most values per axis of the flutter chart (the sweeps' grids are thinned to it)
CHART_POINTS = 15
#: most points of one sweep
MAX_POINTS = 10_000


def add_parser(sub):
    from .common import add_chair_option, add_design_options
    p = sub.add_parser("stability", help=HELP["stability"], description=__doc__.split(":", 1)[1].strip())
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--speeds", default=DEFAULT_SPEEDS, metavar="START:STOP:N",
                   help=f"forward speeds v_wc in m/s, N evenly spaced from START > 0 to STOP "
                        f"(default {DEFAULT_SPEEDS})")
    p.add_argument("--trails", default=DEFAULT_TRAILS, metavar="START:STOP:N",
                   help=f"castor trails L_ex in m (every castor) at --speed (default {DEFAULT_TRAILS})")
    p.add_argument("--mass-scales", default=DEFAULT_MASS_SCALES, metavar="START:STOP:N",
                   help="castor mass and inertia as multiples of the realistic ones (0.5 kg fork, 0.3 kg wheel) "
                        f"at --speed (default {DEFAULT_MASS_SCALES})")
    p.add_argument("--speed", type=float, default=DEFAULT_SPEED, metavar="V",
                   help=f"speed of the trail and mass sweeps, m/s (default {DEFAULT_SPEED})")
    p.add_argument("--curvature", type=float, default=0.0, metavar="K",
                   help="curvature 1/r_turn of the steady motion, 1/m (default 0: the straight run)")
    p.add_argument("--castor-masses", choices=["realistic", "chair"], default="realistic",
                   help="realistic: every castor gets a 0.5 kg fork and a 0.3 kg disc wheel (docs/stability.md); "
                        "chair: the chair's own castor masses (the built-ins' are massless)")
    p.add_argument("--tyres", choices=["chair", "realistic", "pneumatic"], default="chair",
                   help="chair: the chair's own castor tyres, mounts and damping (the built-ins': rigid, no slip); "
                        "realistic: solid castor tyres that slip and relax, sprung stem mounts, the fork's offset "
                        "centre of mass and bearing damping (docs/stability.md); pneumatic: the same with "
                        "pneumatic castor tyres. Needs castor masses; --set of C_alpha, sigma_r, k_lat, c_lat, "
                        "a_fc overrides them")
    p.add_argument("--chart-dampings", default=DEFAULT_DAMPINGS, metavar="START:STOP:N",
                   help="swivel dampings c_delta in N m s/rad of the flutter chart (chairs whose castors have "
                        f"compliances; default {DEFAULT_DAMPINGS})")
    p.add_argument("--caregiver", choices=["free", "constraint"], default="free",
                   help="free: constant push force, no free moment (default); constraint: the thesis's "
                        "prescribed motion (each castor's swivel eigenvalue)")
    p.add_argument("--method", choices=["tmt", "lagrange"], default="tmt",
                   help="derivation of the equations of motion (default tmt)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (speeds, eigenvalues per speed as [re, im] pairs, modes, "
                        "critical_speeds, the trail and mass sweeps) instead of the summary")
    p.add_argument("--out", default="castor_out/stability",
                   help="output folder for the CSV files and stability.png (default castor_out/stability)")
    p.add_argument("--no-plot", action="store_true", help="write the CSVs only (no figures: no matplotlib)")
    return p


def parse_range(text: str, option: str, unit: str, positive: bool = False, nonnegative: bool = False):
    """``START:STOP:N``: N (1 <= N <= MAX_POINTS) values from START to STOP, finite, START < STOP when
    N > 1 (START = STOP when N = 1); all > 0 with ``positive``, >= 0 with ``nonnegative``."""
    import math

    import numpy as np
    parts = text.split(":")
    bound = " > 0" if positive else " >= 0" if nonnegative else ""
    try:
        if len(parts) == 3:
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
            if (math.isfinite(start) and math.isfinite(stop) and 1 <= n <= MAX_POINTS
                    and (start < stop or (n == 1 and start == stop))
                    and (not positive or start > 0) and (not nonnegative or start >= 0)):
                return np.linspace(start, stop, n)
    except ValueError:
        pass
    raise ValueError(f"{option} {text!r}: expected START:STOP:N with finite START < STOP{bound} in {unit} and "
                     f"an integer N from 1 to {MAX_POINTS} (N = 1 needs START = STOP)")


def run(args) -> int:
    import math
    speeds = parse_range(args.speeds, "--speeds", "m/s", positive=True)
    trails = parse_range(args.trails, "--trails", "m", positive=True)
    scales = parse_range(args.mass_scales, "--mass-scales", "multiples", nonnegative=True)
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise ValueError(f"--speed {args.speed!r}: allowed: a finite speed > 0 m/s")
    if not math.isfinite(args.curvature):
        raise ValueError(f"--curvature {args.curvature!r}: allowed: a finite curvature in 1/m")
    from ..io import check_folder
    check_folder(args.out)
    dampings = parse_range(args.chart_dampings, "--chart-dampings", "N m s/rad", nonnegative=True)
    from .common import chair_from_args, dumps
    from .. import stability as st

    def prepared(chair):
        if args.castor_masses == "realistic":
            chair = st.with_castor_masses(chair)
        return chair if args.tyres == "chair" else st.with_realistic_tyres(
            chair, "solid" if args.tyres == "realistic" else "pneumatic")
    chair = chair_from_args(args, then=prepared)
    compliant = any(not c.compliance.rigid for c in chair.castors)
    if compliant:            # a tyre that slips or a sprung mount needs the castor's mass: no massless scale
        scales = scales[scales > 0]
    options = dict(kappa=args.curvature, caregiver=args.caregiver, method=args.method)
    sweeps = {"v_wc": st.sweep(chair, "v_wc", speeds, **options),
              "L_ex": st.sweep(chair, "L_ex", trails, v_wc=args.speed, **options)}
    if scales.size:
        sweeps["castor_mass"] = st.sweep(chair, "castor_mass", scales, v_wc=args.speed, **options)
    critical = st.critical_speeds(chair, speeds, **options)
    s = sweeps["v_wc"]
    flutter = st.flutter.flutter_speeds(chair, speeds, known=s, **options)
    charts = {} if not compliant else {
        x: st.flutter.chart(chair, x, _thin(values), _thin(speeds), **options)
        for x, values in (("L_ex", trails), ("c_delta", dampings))}
    files = [str(p) for p in st.files.write(Path(args.out), sweeps, critical, charts, flutter,
                                            figures=not args.no_plot)]
    if args.json:
        print(dumps(dict(speeds=s.values.tolist(),
                         eigenvalues=[[[z.real, z.imag] for z in row] for row in s.eigenvalues],
                         modes=[[m.as_json() for m in row] for row in s.modes],
                         states=list(s.states), chair=chair.name, caregiver=args.caregiver, kappa=args.curvature,
                         method=args.method, castor_masses=args.castor_masses, tyres=args.tyres,
                         b_P=s.b_P.tolist(), F_P=s.F_P.tolist(),
                         critical_speeds=[c.as_json() for c in critical],
                         flutter_speeds=[f.as_json() for f in flutter],
                         swivel_modes=st.flutter.oscillatory_swivel_modes(s),
                         flutter_charts={x: _chart_json(c) for x, c in charts.items()},
                         sweeps={x: _sweep_json(w) for x, w in sweeps.items() if x != "v_wc"}, files=files)))
        return 0
    _summary(chair, s, sweeps, critical, args)
    for f in flutter:
        print(f"flutter speed: {f.speed:.6f} m/s, castor {f.castor} ({f.direction}, {f.frequency:.4g} Hz)")
    if compliant and not flutter:
        print(f"no flutter speed in {s.values[0]:g}..{s.values[-1]:g} m/s")
    print(f"wrote {', '.join(files)}")
    return 0


def _thin(values):
    """At most CHART_POINTS of a grid, its ends kept."""
    import numpy as np
    return values if values.size <= CHART_POINTS else np.linspace(values[0], values[-1], CHART_POINTS)


def _chart_json(c) -> dict:
    import math
    return dict(x=c.x, values=c.values.tolist(), speeds=c.speeds.tolist(),
                growth=[[g if math.isfinite(g) else None for g in row] for row in c.growth],
                onset=[None if math.isnan(v) else v for v in c.onset()])


def _sweep_json(s) -> dict:
    return dict(x=s.x, unit=s.unit, speed=s.speed, values=s.values.tolist(),
                eigenvalues=[[[z.real, z.imag] for z in row] for row in s.eigenvalues],
                modes=[[m.as_json() for m in row] for row in s.modes])


def _summary(chair, s, sweeps, critical, args) -> None:
    where = "straight run" if args.curvature == 0 else f"steady turn, 1/r_turn = {args.curvature:g} 1/m"
    print(f"stability of chair {chair.name} ({args.caregiver} caregiver, {where}, castor masses "
          f"{args.castor_masses}); minimal state {', '.join(s.states)}")
    for i in sorted({0, len(s.values) // 2, len(s.values) - 1}):
        text = ", ".join(_mode_text(m) for m in s.modes[i])
        print(f"  v_wc = {s.values[i]:.4g} m/s (b_P = {s.b_P[i]:.4f} m, F_P = {s.F_P[i]:.4g} N): {text}")
    for c in critical:
        print(f"critical speed: {c.speed:.6f} m/s ({'stable above' if c.stabilising else 'unstable above'}; "
              f"{c.mode.kind} mode, {c.mode.dominant})")
    if not critical:
        state = "stable" if (s.growth < 0).all() else "unstable" if (s.growth > 0).all() else "mixed"
        print(f"no critical speed in {s.values[0]:g}..{s.values[-1]:g} m/s: {state} throughout")
    for x in ("L_ex", "castor_mass"):
        if x not in sweeps:
            print(f"over {x}: no sweep (a castor with compliances needs its mass; no mass scale > 0)")
            continue
        w = sweeps[x]
        osc = w.oscillatory()
        print(f"over {x} at {w.speed:g} m/s: largest real part {w.growth.min():.4g} .. {w.growth.max():.4g} 1/s; "
              + (f"oscillatory for {x} in {osc.min():g}..{osc.max():g}" if osc.size else "no oscillatory mode"))


def _mode_text(m) -> str:
    z = m.eigenvalue
    if m.kind == "oscillatory":
        return f"{z.real:+.4g}{z.imag:+.4g}j ({m.dominant}, {m.frequency:.3g} Hz)"
    if m.kind == "neutral":
        return f"0 (neutral {m.dominant})"
    return f"{z.real:+.4g} ({m.kind} {m.dominant})"
