"""The files of a design (`castor-casadi optimise`): ``<out>/optimum.toml`` and, for a result with a summary
(the main job), DESIGN.md with its figures and design.toml (design/report.py), else the figure
``optimise.png`` (design/figures.py `optimum_figure`). Written only for a verified result.

A design's TOML: a thesis-shaped chair as a design file (the thesis API's format: ``--config`` and
``--chair`` read it), any other chair as a chair file (``--chair`` reads it), at full precision, with
comment lines naming the problem.
"""
from __future__ import annotations

from pathlib import Path


#: the comment that replaces a design's turn radius: a design is judged over a band of curvatures, so its
#: file carries none (a turn radius there would change later results: `steady` would solve that turn)
NO_TURN = ("# r_turn is not written: the design is judged in a straight line and over a curvature band; give "
           "--curvature or --set r_turn=... for a turn")


def chair_text(chair, modified=None) -> str:
    """A chair as TOML (module docstring), without its turn radius (NO_TURN); ``modified``: the castors the
    design changed, marked ``modify = true`` in a chair file (the others false), so that a later design of
    the file changes the same castors."""
    if chair.thesis_shape_problem() == "":
        lines = chair.to_parameters().to_toml().splitlines()
        return "\n".join(NO_TURN if line.startswith("r_turn =") else line for line in lines) + "\n"
    import dataclasses

    import tomli_w

    from ..chair.files import to_mapping
    if modified is not None:
        chair = dataclasses.replace(chair, castors=tuple(dataclasses.replace(c, modify=c.name in modified)
                                                         for c in chair.castors))
    data = to_mapping(chair)
    data["use"].pop("r_turn", None)
    lists = {key: data.pop(key) for key in ("castor", "wheel")}
    text = tomli_w.dumps(data).replace("[use]\n", "[use]\n" + NO_TURN + "\n")
    for key, tables in lists.items():
        text += "".join(f"\n[[{key}]]\n" + tomli_w.dumps(table) for table in tables)
    return "# castor_casadi chair file (SI units, thesis symbols; layout and rules: docs/chairs.md)\n" + text


def optimum_text(res) -> str:
    """optimum.toml of a verified `DesignResult`: comment lines naming the problem, then the design."""
    r = res.result
    p = r.problem
    head = [f"# optimum of `castor-casadi optimise` ({p['objective']}, push {p['push']}, free "
            f"{','.join(p['free'])}; chair {p['chair']})",
            f"# IPOPT {r.status}; objective {r.objective:.10g}; sum of M_P^2 {r.sum_M_P_sq:.6g} N^2 m^2",
            f"# verified: constraint violation {r.checks['constraint_violation']:.1e} <= "
            f"{r.checks['constraint_tol']:g}; {r.checks['solver']} re-evaluation agrees to "
            f"{r.verification_error:.1e} N m in M_P"]
    if res.turning_effort:
        head.append("# turning effort (RMS of M_P over the band / the reference chair's): "
                    + ", ".join(f"{k} {v:.4g}" for k, v in res.turning_effort.items()))
    if isinstance(r.b_P, list):
        head.append("# push locations per scenario (b_P below is the first): "
                    + ", ".join(f"{s.surface} kappa={s.curvature:g}: {s.b_P:.6f} m" for s in r.scenarios))
    if "L_bar" in p["x_names"]:                         # the shortest-bar block's variable
        head.append(f"# shortest bar: L_bar = {r.bar_length:.6f} m")
    return "\n".join(head) + "\n" + chair_text(r.chair, r.problem.get("modified"))


def write(res, out, report: bool = True, save=None, workers=None, before_report=None) -> list[str]:
    """Write a verified result's files into ``out`` (and the optimum also to ``save``; "-": standard output):
    the optimum first, then (``report``) DESIGN.md with its figures, drawn by ``workers`` where given
    (`castor_casadi.design.figure_workers.Workers`); ``before_report()`` runs between the two (the command prints
    its result there). Returns the paths written, optimum.toml first."""
    from ..output import save_figure, write_toml
    out = Path(out)
    files = []
    text = optimum_text(res)
    for path in [out / "optimum.toml"] + ([save] if save else []):
        if write_toml(path, text) != "-":              # --save -: the TOML on standard output
            files.append(str(path))
    if before_report is not None:
        before_report()
    if report and res.summary is not None:
        from .report import write_design_report
        files[1:1] = [str(f) for f in write_design_report(res.summary, out, workers=workers)]
    if report and res.summary is None:
        from .figures import optimum_figure
        files.append(str(save_figure(optimum_figure(res.result), out / "optimise.png", dpi=110)))
    return files
