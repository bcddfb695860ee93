"""The REPORT.md section on the free chair's stability: an upright castor, the thesis's design and the
optimiser's design on the thesis's chair (Table II), with realistic castor masses.

The designs: Table II's upright castor; the thesis's recommendation (cant phi_x = 0.05, rake phi_y = 0.1
rad; design.summary.THESIS_CHANGES); the optimiser's default design (castor_casadi.design.main_job.design,
docs/optimiser.md), each pushed on its own zero-moment push line (castor_casadi.stability.linear).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..stability.masses import FORK_MASS, WHEEL_MASS, with_castor_masses
from ..stability.sweeps import critical_speeds, modes_at, sweep

#: the optimiser's default design as docs/optimiser.md tabulates it (4 digits), for a run without IPOPT
DOCUMENTED_OPTIMUM = dict(phi_x=0.09917, phi_y=0.05090, sigma=-0.04462, L_ex=0.01951, L_ey=0.05, L_df=0.1129)
REPORT_SPEED = 0.8            # m/s, Table II's v_wc
SPEED_RANGE = (0.1, 3.0)      # m/s, the speeds the critical speeds are searched in
CRITICAL_DECIMALS = 3         # decimals (m/s) the critical speeds are printed and refined to
THESIS_CITATION = ("M. Leeuwis, \"The Dynamics of Non-Upright Castor Wheels and Their Application for Pushing "
                   "Wheelchairs from the Side\", MSc thesis, Delft University of Technology (TU Delft), 2022")
PAPER_CITATION = ("M. Leeuwis, J. Sesink, L. Bennett, E. Schippers, M. Vassen, K. Poggensee, H. Vallery, \"A slanted "
                  "castor wheel enables pushing manual wheelchairs from the side to improve social interaction\", "
                  "PLoS ONE 19(9): e0307759, 2024, DOI 10.1371/journal.pone.0307759")


@dataclass(frozen=True)
class DesignStability:
    """One design's numbers (SI): the push line b_P and force F_P at REPORT_SPEED, the prescribed castor's
    eigenvalue, the free chair's modes there, the critical speeds in SPEED_RANGE, the speeds (of a
    sweep over SPEED_RANGE) with an oscillatory mode, the growth rate's range over the sweep."""
    name: str
    changes: dict
    b_P: float
    F_P: float
    prescribed: float
    modes: tuple
    critical: list
    oscillatory: np.ndarray
    growth: tuple
    delta: float = 0.0
    swivel_stiffness: float = 0.0


def design_stability(name: str, chair, speeds=None) -> DesignStability:
    """The numbers of one design (``chair`` with its castor masses already set)."""
    speeds = np.linspace(*SPEED_RANGE, 30) if speeds is None else np.asarray(speeds, float)
    modes, _, op = modes_at(chair, REPORT_SPEED)
    (prescribed,) = [m.eigenvalue.real for m in modes_at(chair, REPORT_SPEED, caregiver="constraint")[0]]
    s = sweep(chair, "v_wc", speeds)
    critical = critical_speeds(chair, speeds, known=s, decimals=CRITICAL_DECIMALS)    # the sweep's modes reused
    return DesignStability(name=name, changes={}, b_P=op.b_P, F_P=op.F_P, prescribed=prescribed, modes=modes,
                           critical=critical, oscillatory=s.oscillatory(),
                           growth=(float(s.growth.min()), float(s.growth.max())), delta=op.steady.delta)


def designs(optimum: dict | None = None) -> dict:
    """name -> thesis-chair design changes: upright, thesis, optimiser (``optimum``: the optimiser's
    design; None: DOCUMENTED_OPTIMUM), and the thesis design's cant and rake each alone (the cause)."""
    from ..design.summary import THESIS_CHANGES
    return {"upright castor (Table II)": {}, "thesis design": dict(THESIS_CHANGES),
            "optimiser's design": dict(DOCUMENTED_OPTIMUM if optimum is None else optimum),
            "thesis cant alone": {"phi_x": THESIS_CHANGES["phi_x"]},
            "thesis rake alone": {"phi_y": THESIS_CHANGES["phi_y"]}}


def swivel_stiffness(params, delta: float, h: float = 1e-5) -> float:
    """d^2 V / d delta^2 (J/rad^2) of the castor's potential energy (castor_casadi.static) at ``delta``:
    negative where the load on the swivel axis turns the castor away from delta."""
    from ..static import potential
    dV = potential(params, [delta - h, delta + h])["dV"].ravel()
    return float((dV[1] - dV[0]) / (2 * h))


def compare(optimum: dict | None = None, speeds=None) -> list[DesignStability]:
    from ..chair import Chair
    from ..parameters import Parameters
    out = []
    for name, changes in designs(optimum).items():
        params = Parameters().with_(**changes)
        d = design_stability(name, with_castor_masses(Chair.from_parameters(params)), speeds)
        out.append(DesignStability(**{**d.__dict__, "changes": changes,
                                      "swivel_stiffness": swivel_stiffness(params, d.delta)}))
    return out


def optimiser_design() -> tuple[dict, str]:
    """The library optimiser's default design (castor_casadi.design.main_job.design(), with the NLP an
    earlier process compiled: the same optimum bit for bit, design/nlp_cache.py) as thesis-chair changes,
    and a sentence naming it; raises RuntimeError when IPOPT did not succeed."""
    from ..design.main_job import DESIGN_NAMES, design
    res = design(nlp_cache=True)
    if not res.success:
        raise RuntimeError(f"the optimiser's default design did not converge: {res.message}")
    p = res.summary.params
    changes = {n: getattr(p, n) for n in DESIGN_NAMES}
    text = ("the optimiser's default design computed in this run (castor_casadi.design.main_job.design(): "
            + ", ".join(f"{n} = {v:.4g}" for n, v in changes.items()) + "; docs/optimiser.md)")
    return changes, text


def report_lines(optimise: bool = True) -> list[str]:
    """The section's lines, with the optimiser run in this process (``optimise``) or its documented
    default design (DOCUMENTED_OPTIMUM)."""
    if optimise:
        optimum, text = optimiser_design()
    else:
        optimum, text = DOCUMENTED_OPTIMUM, "the optimiser's default design as docs/optimiser.md tabulates it"
    return section(compare(optimum), text) + flutter_lines(optimum)


def flutter_lines(optimum: dict | None = None) -> list[str]:
    """REPORT.md's castor flutter paragraph (issue 20): the flutter speeds of Table II's upright castor and of
    the optimiser's design (``optimum``; None: DOCUMENTED_OPTIMUM) with realistic castor masses and solid
    tyres (stability.tyres) on a test rig (the chair held on its path), over SPEED_RANGE, and the swivel
    damping that keeps each from fluttering up to 3 m/s (stability.flutter.design_flutter)."""
    from ..chair import builtin
    from ..stability.flutter import design_flutter
    from ..stability.tyres import with_realistic_tyres
    rows = []
    for name, changes in (("upright castor (Table II)", {}),
                          ("optimiser's design", dict(DOCUMENTED_OPTIMUM if optimum is None else optimum))):
        d = design_flutter(with_realistic_tyres(with_castor_masses(builtin("thesis").with_(**changes))),
                           SPEED_RANGE)
        onset = [f for f in d["flutter_speeds"] if f["direction"] == "onset"]
        where = (f"flutters from {onset[0]['speed']:.3f} m/s ({onset[0]['frequency']:.3g} Hz)" if onset
                 else f"does not flutter from {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} m/s")
        c = d["c_delta_for_target"]
        need = (f"a swivel damping c_delta of {c:.2g} N m s/rad keeps it from fluttering up to "
                f"{d['target']:g} m/s" if c is not None else "no swivel damping up to 10 N m s/rad stops it")
        rows.append(f"- {name}: {where}; {need}.")
    return ["### Castor flutter (realistic masses and tyres)", "",
            "`castor-casadi stability --tyres realistic --caregiver constraint` (docs/stability.md, \"Castor "
            "flutter\"): solid castor tyres that slip and relax, sprung stem mounts, the fork's centre of mass "
            "behind the axis and bearing damping (engineering estimates), the chair held on its path. The "
            "mechanism is the mount's lateral compliance with the castor's mass distribution (the towed wheel on a "
            "sprung pivot of Schwab & Meijaard 2003).", "", *rows, ""]


def _modes_text(modes) -> str:
    parts = []
    for m in modes:
        z = m.eigenvalue
        if m.kind == "neutral":
            continue
        if m.kind == "oscillatory":
            if z.imag > 0:
                parts.append(f"{z.real:.3g} ± {z.imag:.3g}i ({m.dominant})")
        else:
            parts.append(f"{z.real:.3g} ({m.dominant})")
    return ", ".join(parts)


def _critical_text(d: DesignStability) -> str:
    if not d.critical:
        state = "stable" if d.growth[1] < 0 else "unstable"
        return f"none ({state} from {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} m/s)"
    return "; ".join(f"{c.speed:.{CRITICAL_DECIMALS}f} m/s ({'stable above' if c.stabilising else 'unstable above'})"
                     for c in d.critical)


def section(rows: list[DesignStability], optimiser_source: str) -> list[str]:
    """Markdown lines of the REPORT.md section."""
    md = ["## Straight-running stability of the free chair", "",
          "`castor-casadi stability` (castor_casadi.stability, docs/stability.md): the chair of Table II with "
          f"realistic castor masses ({FORK_MASS:g} kg fork, {WHEEL_MASS:g} kg disc wheel), pushed by a constant "
          "force F_P along b1 on the push line b_P that needs no free moment in the straight run, without steering "
          "it (no free moment). The equations of motion are linearised about the exact straight run in minimal "
          "coordinates (the swivel, the forward speed, the yaw rate). The prescribed-motion eigenvalue is the "
          "thesis's d δ̇/dδ with the caregiver's motion prescribed (Eqs. 43-44); the free chair's modes are "
          f"at v_wc = {REPORT_SPEED:g} m/s (the neutral forward speed left out). The designs: the thesis's "
          f"recommendation ({THESIS_CITATION}; {PAPER_CITATION}) and {optimiser_source}.", "",
          "| design | b_P [m] | prescribed dδ̇/dδ [1/s] | free chair's modes [1/s] | critical speed | "
          "oscillatory at | largest Re over the speeds [1/s] | d²V/dδ² at the run [J/rad²] |",
          "|---|---|---|---|---|---|---|---|"]
    for d in rows:
        osc = ("no speed" if not d.oscillatory.size else f"{d.oscillatory.min():.2g} m/s" if d.oscillatory.size == 1
               else f"{d.oscillatory.min():.2g}-{d.oscillatory.max():.2g} m/s")
        md.append(f"| {d.name} | {d.b_P:.4f} | {d.prescribed:.4g} | {_modes_text(d.modes)} | {_critical_text(d)} | "
                  f"{osc} | {d.growth[0]:.3g} to {d.growth[1]:.3g} | {d.swivel_stiffness:.3g} |")
    md += ["", "A real positive eigenvalue is a divergence: the chair, pushed but not steered, turns slowly away "
           "from the straight line. The last column is the curvature of the castor's potential energy over its "
           "swivel at the running orientation (castor_casadi.static, the load on the swivel axis; negative: the "
           "load turns the castor away from the straight line, a moment that does not depend on the speed), "
           "while the trail's restoring effect grows with the speed: a design with a negative curvature is "
           "stable only above its critical speed. The last two rows split the thesis design into its cant and "
           "its rake. An oscillatory pair is a shimmy- or weave-like swivel and yaw motion. A caregiver who "
           "steers (the prescribed motion) sees the negative d delta_dot / d delta of the castor alone.", ""]
    return md
