"""Bindings: which entries of a parameter vector p the components of a chair read (docs/chairs.md).

- `ThesisBinding`: the thesis chair (castor ``f1``, rear wheels ``r1``, ``r2`` on the axle through B) on
  the legacy 32-entry p (`parameters.P_LAYOUT`): castor f1's parameters are the p entries of the same
  names, its mount (a_f, b_f) = (a_f1, b_f1), its swivel damping c_delta the constant 0 (no entry); the wheels sit at
  (0, +b_r1) and (0, -b_r1); the shares are
  P_f and (1 - P_f)/2 each; G at (a_f1 P_f, 0) (Eq. 8); the floor is level (grade and cross-slope the
  constants 0, `mechanics.floor.LEVEL`: no entry, no term), as in the thesis.
- `ChairBinding`: any chair structure on its own p (``structure.p_layout()``): every parameter of every
  component is its own entry ``NAME.PARAM``. "shares" mode: G at (sum share a, sum share b); "springs"
  mode: G at (a_G, b_G, h_G), the chair heaves, pitches and rolls on the wheels' springs. A structure on
  an inclined floor (``structure.floor == "inclined"``) has the entries ``grade`` and ``cross_slope``;
  on a level floor they are the constants 0, so that a level chair's model is the level model exactly.

Naming: a chair with exactly one castor uses the thesis names (theta, delta, z_D; normal, longitudinal,
tangent); with more castors each castor's entries get the suffix ``_NAME`` (delta_f2, tangent_f2).
"""
from __future__ import annotations

from dataclasses import dataclass

from .layout import LAMBDA, QD, Q, Layout
from .mechanics.components import CASTOR_KEYS, Axle, Caregiver, Castor, ChairBody
from .chair.components import NOT_IN_THESIS, RIGID
from .mechanics.components.chair_body import LOAD_MODES
from .mechanics.components.support import SUPPORTS
from .mechanics.floor import FLOOR_KEYS, LEVEL
from .parameters import P_LAYOUT

#: chair-level entries of p that the caregiver reads
CAREGIVER_KEYS = ("v_wc", "kappa", "a_P", "b_P", "F_P", "M_P")


def _components(body, castors, wheels, P, caregiver, rolling, mode="shares", support=lambda name: "share",
                compliance=lambda name: RIGID, floor=LEVEL):
    """The component list of a chair: body, castors (each (name, suffix, parameters)), axle, caregiver;
    ``floor`` maps FLOOR_KEYS to what the body, the castors and the axle read (LEVEL: constants 0)."""
    return [ChairBody(body | floor, mode=mode),
            *(Castor(name, CP | floor, suffix, rolling, support=support(name), compliance=compliance(name))
              for name, suffix, CP in castors),
            Axle(wheels, {k: P[k] for k in ("m_wc", "g", "f_rr")} | floor, mode=mode),
            Caregiver(caregiver, {k: P[k] for k in CAREGIVER_KEYS})]


@dataclass(frozen=True)
class ThesisBinding:
    """The thesis chair on the legacy p (parameters.P_LAYOUT)."""
    name = "thesis"
    castors = ("f1",)
    wheels = ("r1", "r2")
    p_layout = P_LAYOUT

    def suffix(self, castor: str) -> str:
        return ""

    def components(self, P, caregiver: str, rolling: str) -> list:
        rename = {"a_f": "a_f1", "b_f": "b_f1"}
        castor = {k: P[rename.get(k, k)] for k in CASTOR_KEYS if k not in NOT_IN_THESIS} | {
            **NOT_IN_THESIS, "share": P["P_f"], "m_wc": P["m_wc"], "g": P["g"], "f_rf": P["f_rf"]}
        rear = (1 - P["P_f"]) / 2                                                  # Eq. 7
        wheels = [dict(name="r1", a=0, b=P["b_r1"], share=rear), dict(name="r2", a=0, b=-P["b_r1"], share=rear)]
        body = dict(m_wc=P["m_wc"], I_B3_G=P["I_B3_G"], a_G=P["a_f1"] * P["P_f"], b_G=0,
                    z_axle=-P["r_r"])                                                      # Eq. 8, A.18
        return _components(body, [("f1", "", castor)], wheels, P, caregiver, rolling)

    def layouts(self, system, caregiver: str) -> dict:
        """The legacy layouts (layout.Q, QD, LAMBDA), which the assembled system must reproduce."""
        lam = LAMBDA[caregiver]
        derived = {"q": system.layouts["q"].names, "q_dot": system.layouts["q_dot"].names,
                   "lambda": system.lambda_layout().names}
        for key, lay in (("q", Q), ("q_dot", QD), ("lambda", lam)):
            if derived[key] != lay.names:
                raise RuntimeError(f"thesis binding: assembled {key} {derived[key]} != layout {lay.names}")
        return {"q": Q, "q_dot": QD, "lambda": lam, "p": P_LAYOUT}


@dataclass(frozen=True)
class ChairBinding:
    """A chair structure (castor_casadi.chair.ChairStructure: ``load_mode``, ``castors`` and ``wheels``
    (names, in order), ``support_kind(name)``, ``p_layout()``) in "shares" or "springs" load mode."""
    structure: object

    def __post_init__(self):
        mode = self.structure.load_mode
        if mode not in LOAD_MODES:
            raise ValueError(f"load_mode = {mode!r}; allowed: {', '.join(LOAD_MODES)}")
        if not self.structure.castors or not self.structure.wheels:
            raise ValueError("a chair needs at least one castor and one fixed wheel")
        rigid = [n for n in self.castors + self.wheels if self.support(n) not in SUPPORTS]
        if rigid:
            raise ValueError(f"supports of {', '.join(rigid)}: {self.support(rigid[0])!r}; the chair model "
                             f"builds {', '.join(SUPPORTS)} supports (a rigid support: use a stiff spring)")

    @property
    def name(self) -> str:
        return getattr(self.structure, "name", "chair")

    @property
    def load_mode(self) -> str:
        return self.structure.load_mode

    @property
    def castors(self) -> tuple:
        return tuple(self.structure.castors)

    @property
    def wheels(self) -> tuple:
        return tuple(self.structure.wheels)

    @property
    def p_layout(self) -> Layout:
        return self.structure.p_layout()

    def support(self, name: str) -> str:
        return self.structure.support_kind(name) if self.load_mode == "springs" else "share"

    @property
    def inclined(self) -> bool:
        return getattr(self.structure, "floor", "level") == "inclined"

    def suffix(self, castor: str) -> str:
        return "" if len(self.castors) == 1 else f"_{castor}"

    def _support_keys(self, name: str) -> tuple:
        return ("share",) if self.support(name) == "share" else ("k", "c", "dz")

    def components(self, P, caregiver: str, rolling: str) -> list:
        env = {"m_wc": P["m_wc"], "g": P["g"], "f_rf": P["f_rf"]}
        keys = lambda c: CASTOR_KEYS + self.compliance(c).keys + self._support_keys(c)      # noqa: E731
        castors = [(c, self.suffix(c), {k: P[f"{c}.{k}"] for k in keys(c)} | env) for c in self.castors]
        wheels = [{"name": w} | {k: P[f"{w}.{k}"] for k in ("a", "b", "r") + self._support_keys(w)}
                  for w in self.wheels]
        if self.load_mode == "shares":
            mounts = [(CP["share"], CP["a_f"], CP["b_f"]) for _, _, CP in castors] + [
                (w["share"], w["a"], w["b"]) for w in wheels]
            body = dict(m_wc=P["m_wc"], I_B3_G=P["I_B3_G"], a_G=sum(s * a for s, a, _ in mounts),   # Eq. 8
                        b_G=sum(s * b for s, _, b in mounts), z_axle=-wheels[0]["r"],            # generalised
                        g=P["g"])
        else:
            body = {k: P[k] for k in ("m_wc", "g", "I_B3_G", "a_G", "b_G", "h_G", "I_B1_G", "I_B2_G")}
        floor = {k: P[k] for k in FLOOR_KEYS} if self.inclined else LEVEL
        return _components(body, castors, wheels, P, caregiver, rolling, self.load_mode, self.support,
                           self.compliance, floor)

    def compliance(self, castor: str):
        """The castor's compliances (mechanics.components.castor.Compliance; RIGID for the thesis's)."""
        get = getattr(self.structure, "compliance", None)
        return RIGID if get is None else get(castor)

    def layouts(self, system, caregiver: str) -> dict:
        return {"q": system.layouts["q"], "q_dot": system.layouts["q_dot"],
                "lambda": system.lambda_layout("lambda" if caregiver == "constraint" else "lambda_free"),
                "p": self.p_layout}


def castor_kinematics(q, qd, P):
    """Appendix A for coordinates q, rates qd and parameters P (a mapping from thesis name to SX): the
    `mechanics.kinematics.Kinematics` of the thesis chair's body and castor (ThesisBinding's components)."""
    from .mechanics.kinematics import kinematics_of
    from .mechanics.system import System
    chair_and_castor = ThesisBinding().components(P, "free", "exact")[:2]
    return kinematics_of(System(chair_and_castor, q, qd, name="thesis"), "f1")
