"""The parts of a chair as data: supports, castors, fixed wheels, the chair's body, floor and use.

Every number is a field named after its thesis symbol, in SI units, with metadata (unit, symbol, range,
doc, equation); the fields that are Parameters fields (castor geometry, masses, the chair's mass and push
point, the floor, the use) take their metadata from castor_casadi.parameters, so ranges, units and
meanings are stated once. Every class is frozen and validated on construction; a refused value names the
parameter (``NAME.PARAM`` for a named castor or wheel), the value, its unit and the allowed range.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import re
from dataclasses import MISSING, dataclass, field
from typing import ClassVar

from ..layout import Entry
from ..parameters import P_LAYOUT, SURFACE_TABLE, ParameterError, check_value, metadata

#: castor parameters the thesis does not have, with the value its chair has (the thesis binding's constants)
NOT_IN_THESIS = {"c_delta": 0.0}
#: tyre models: "rolling" (no lateral slip, Eq. 41), "slipping" (F_t = -C_alpha sin(alpha), sigma_r = 0),
#: "relaxing" (sigma_r dF_t/dt + |v_C| F_t = -C_alpha v_C . t, F_t a state)
TYRES = ("rolling", "slipping", "relaxing")
MOUNTS = ("rigid", "sprung")
#: the compliances' parameters (issue 20; not in the thesis) and the values that mean "absent"
COMPLIANCE_DEFAULTS = {"C_alpha": math.inf, "sigma_r": 0.0, "k_lat": math.inf, "c_lat": 0.0, "a_fc": 0.0}


@dataclass(frozen=True)
class Compliance:
    """Which compliances a castor has (its model's structure): the tyre model (TYRES), the mount ("rigid"
    or "sprung": a lateral spring k_lat and damper c_lat at D) and whether the fork's centre of mass is
    a_fc behind the swivel axis (``fork_offset``). The default is the thesis's castor, bit for bit."""
    tyre: str = "rolling"
    mount: str = "rigid"
    fork_offset: bool = False

    def __post_init__(self):
        for name, value, allowed in (("tyre", self.tyre, TYRES), ("mount", self.mount, MOUNTS)):
            if value not in allowed:
                raise ValueError(f"{name} = {value!r}; allowed: {', '.join(allowed)}")

    @classmethod
    def of(cls, C_alpha=math.inf, sigma_r=0.0, k_lat=math.inf, a_fc=0.0, **_) -> "Compliance":
        """The compliances of parameter values: a finite C_alpha slips (relaxing when sigma_r > 0), a
        finite k_lat is a sprung mount, a_fc != 0 offsets the fork's centre of mass."""
        tyre = "rolling" if C_alpha == math.inf else "relaxing" if sigma_r > 0 else "slipping"
        return cls(tyre, "rigid" if k_lat == math.inf else "sprung", a_fc != 0)

    @property
    def keys(self) -> tuple:
        """The castor parameters these compliances add to its p (in this order)."""
        return ({"rolling": (), "slipping": ("C_alpha",), "relaxing": ("C_alpha", "sigma_r")}[self.tyre]
                + (("k_lat", "c_lat") if self.mount == "sprung" else ()) + (("a_fc",) if self.fork_offset else ()))

    @property
    def rigid(self) -> bool:
        """True for the thesis's castor (no compliance, no fork offset)."""
        return self == Compliance()


RIGID = Compliance()


INF = math.inf

#: A castor's or wheel's name: a letter, then letters and digits (it becomes part of C identifiers and of
#: the model's entry names, e.g. ``delta_f2``, ``f2_phi_x``; no ``_`` so that these stay unambiguous).
NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9]*\Z")


class ChairError(ParameterError):
    """A chair, chair file or chair parameter that is refused; the message names the file (when there
    is one), the key, the value and the allowed range."""


def _meta(unit, symbol, lo=-INF, hi=INF, lo_open=False, hi_open=False, doc="", equation="", optional=False,
          inf="", compliance=False):
    return dict(unit=unit, symbol=symbol, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, doc=doc,
                equation=equation, optional=optional, inf=inf, compliance=compliance)


def _like(pname: str, default=MISSING, **override):
    """A field with the metadata of the Parameters field ``pname`` (range, unit, symbol, doc, equation)."""
    equation = P_LAYOUT["kappa" if pname == "r_turn" else pname].equation
    return field(default=default, metadata=metadata(pname) | {"equation": equation} | override)


def _new(default=MISSING, **meta):
    return field(default=default, metadata=_meta(**meta))


def number_fields(cls) -> tuple:
    """The numeric fields of a component class (those with a unit in their metadata), in order."""
    return tuple(f for f in dataclasses.fields(cls) if "unit" in f.metadata)


@functools.lru_cache(maxsize=None)
def field_meta(cls, name: str) -> dict:
    """The metadata of field ``name`` of dataclass ``cls`` (read-only; looked up once per class and name)."""
    return next(f.metadata for f in dataclasses.fields(cls) if f.name == name)


def _validate(obj, prefix: str = "") -> None:
    """Check and store every numeric field of ``obj`` as a float (None stays None where allowed)."""
    for f in number_fields(type(obj)):
        value = getattr(obj, f.name)
        if value is None and f.metadata.get("optional"):
            continue
        object.__setattr__(obj, f.name, check_value(prefix + f.name, value, f.metadata, ChairError))


def check_name(name, what: str) -> str:
    if not isinstance(name, str) or not NAME_PATTERN.match(name):
        raise ChairError(f"{what} name = {name!r} is not allowed: a letter, then letters and digits "
                         "(e.g. f1, r2; it becomes part of C identifiers and entry names like delta_f2)")
    return name


# --- supports: how a wheel hangs from the chair (the vertical slider of Eq. 2's z_D) ------------------
@dataclass(frozen=True)
class Share:
    """Load mode "shares": the slider carries a constant force, ``fraction`` of m_wc g (the thesis:
    F_n = P_f m_wc g on its castor, Eq. 6)."""
    fraction: float = _new(unit="-", symbol="P", lo=0, hi=1, equation="Eq. 8 (generalised)",
                           doc="fraction of m_wc g the wheel carries (shares mode; the thesis's P_f on its "
                               "castor, (1 - P_f)/2 on each rear wheel)")
    kind: ClassVar[str] = "share"
    ENTRIES: ClassVar[dict] = {"share": "fraction"}       # p entry -> field

    def __post_init__(self):
        _validate(self)


@dataclass(frozen=True)
class Spring:
    """Load mode "springs": a linear spring ``k`` and damper ``c`` along b3 between the chair and the
    wheel's mount. ``dz`` is the spring's compression (preload) at the reference pose (the chair level at
    heave = pitch = roll = 0 with every wheel on the ground), so its force there is k dz."""
    k: float = _new(unit="N/m", symbol="k", lo=0, lo_open=True, equation="",
                    doc="stiffness of the wheel's vertical spring (springs mode; not in the thesis)")
    c: float = _new(0.0, unit="N s/m", symbol="c", lo=0, equation="",
                    doc="damping of the wheel's vertical spring (springs mode, simulation only)")
    dz: float = _new(0.0, unit="m", symbol="dz", equation="",
                     doc="compression (preload) of the wheel's spring at the reference pose: its force "
                         "there is k dz")
    kind: ClassVar[str] = "spring"
    ENTRIES: ClassVar[dict] = {"k": "k", "c": "c", "dz": "dz"}

    def __post_init__(self):
        _validate(self)


@dataclass(frozen=True)
class Rigid:
    """Load mode "springs": a rigid support (written ``k = inf`` in a chair file). ``dz`` lowers the wheel
    by that much against the other supports at the reference pose. Rigid supports are allowed only where
    the loads stay statically determinate (at most three, not on one line; Chair checks)."""
    dz: float = _new(0.0, unit="m", symbol="dz", equation="",
                     doc="how far the rigid support holds the wheel below the reference pose")
    kind: ClassVar[str] = "rigid"
    ENTRIES: ClassVar[dict] = {"dz": "dz"}

    def __post_init__(self):
        _validate(self)


SUPPORTS = (Share, Spring, Rigid)
SUPPORT_ENTRIES = ("share", "k", "c", "dz")


def support_values(support) -> dict:
    """p entry -> value of a support (share; k, c, dz; or dz)."""
    return {entry: getattr(support, attr) for entry, attr in support.ENTRIES.items()}


def _check_support(obj) -> None:
    if not isinstance(obj.support, SUPPORTS):
        raise ChairError(f"{obj.name}.support = {obj.support!r} is not a support; allowed: Share(fraction), "
                         "Spring(k, c, dz) or Rigid(dz)")


# --- wheels ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Castor:
    """A castor: its swivel connection D at (a_f, b_f) on the chair (the thesis's a_f1, b_f1), its geometry,
    tyre, masses and inertias (Table II names), and its support. Its floor's rolling resistance is f_rf."""
    name: str
    a_f: float = _like("a_f1", symbol="a_f", doc="b_1 position of the castor's connection D from B")
    b_f: float = _like("b_f1", symbol="b_f", doc="b_2 position of the castor's connection D from B")
    phi_x: float = _like("phi_x", 0.0)
    phi_y: float = _like("phi_y", 0.0)
    sigma: float = _like("sigma", 0.0)
    L_ex: float = _like("L_ex", 0.05)
    L_ey: float = _like("L_ey", 0.0)
    L_df: float = _like("L_df", 0.175)
    r_w: float = _like("r_w", 0.095)
    r_c: float = _like("r_c", 0.0)
    m_f: float = _like("m_f", 0.0)
    m_w: float = _like("m_w", 0.0)
    I_w_s: float = _like("I_w_s", 0.0)
    I_w_d: float = _like("I_w_d", 0.0)
    I_f1: float = _like("I_f1", 0.0)
    I_f2: float = _like("I_f2", 0.0)
    I_f3: float = _like("I_f3", 0.0)
    c_delta: float = _new(0.0, unit="N m s/rad", symbol="c_delta", lo=0, equation="",
                          doc="viscous swivel damping: a moment -c_delta delta_dot about the swivel axis d3 "
                              "on the fork and the opposite on the chair (not in the thesis: 0)")
    # the compliances (issue 20, not in the thesis; docs/stability.md "Tyres and mounts"): a castor with
    # any of them is another chair structure (its p has these entries, its q the mount's and tyre's states)
    C_alpha: float = _new(INF, unit="N/rad", symbol="C_alpha", lo=0, lo_open=True, equation="", compliance=True,
                          inf="no lateral slip (Eq. 41)",
                          doc="cornering stiffness of the castor's tyre: lateral force -C_alpha sin(alpha) at "
                              "slip angle alpha (inf: rolls without lateral slip, Eq. 41, the thesis)")
    sigma_r: float = _new(0.0, unit="m", symbol="sigma_r", lo=0, equation="", compliance=True,
                          doc="relaxation length of the castor's tyre: (sigma_r/|v_C|) dF_t/dt + F_t = "
                              "-C_alpha sin(alpha) (0: the force follows the slip without lag)")
    k_lat: float = _new(INF, unit="N/m", symbol="k_lat", lo=0, lo_open=True, equation="", compliance=True,
                        inf="a rigid mount",
                        doc="lateral (b2) stiffness of the castor's mount D on the chair (inf: rigid, the thesis)")
    c_lat: float = _new(0.0, unit="N s/m", symbol="c_lat", lo=0, equation="", compliance=True,
                        doc="lateral (b2) damping of the castor's mount D (with a finite k_lat)")
    a_fc: float = _new(0.0, unit="m", symbol="a_fc", equation="", compliance=True,
                       doc="distance of the fork's centre of mass behind the swivel axis along the fork's trail "
                           "direction -f1 (0: at F, the stem's lower end; I_f1..3 are about it)")
    support: object = field(kw_only=True)
    #: whether a design changes this castor (a chair file's ``modify = true``; None: not said, the design
    #: then changes the castors whose geometry differs from upright, castor_casadi.design.chairs)
    modify: bool | None = field(default=None, kw_only=True)

    #: the Parameters field of each castor field (the thesis's names for its one castor)
    THESIS_NAMES: ClassVar[dict] = {"a_f": "a_f1", "b_f": "b_f1"}
    #: castor fields the thesis's Parameters do not have, with the value the thesis chair has
    NOT_IN_THESIS: ClassVar[dict] = NOT_IN_THESIS | COMPLIANCE_DEFAULTS

    def __post_init__(self):
        check_name(self.name, "castor")
        if self.modify is not None and not isinstance(self.modify, bool):
            raise ChairError(f"{self.name}.modify = {self.modify!r} is not allowed: true or false (whether a design "
                             "changes this castor)")
        _validate(self, self.name + ".")
        if not self.r_c < self.r_w:
            raise ChairError(f"{self.name}.r_c = {self.r_c!r} m is outside the allowed range [0, r_w) = "
                             f"[0, {self.r_w!r}) (the tyre's crown radius must be less than the wheel "
                             "radius r_w)")
        _check_support(self)
        _check_compliance(self)

    @property
    def compliance(self) -> Compliance:
        """Which compliances the castor has (its model's structure; the thesis's castor: none)."""
        return Compliance.of(**{k: getattr(self, k) for k in COMPLIANCE_DEFAULTS})


def _check_compliance(c) -> None:
    """A slipping tyre needs the swivel to have inertia (its rate is no longer fixed by Eq. 41) and a sprung
    mount a mass on the slide; a relaxation length needs a finite cornering stiffness."""
    cm = c.compliance
    if c.sigma_r > 0 and cm.tyre == "rolling":
        raise ChairError(f"{c.name}.sigma_r = {c.sigma_r!r} m needs a tyre that slips: set {c.name}.C_alpha "
                         "(N/rad, finite); allowed with C_alpha = inf: sigma_r = 0")
    if c.c_lat > 0 and cm.mount == "rigid":
        raise ChairError(f"{c.name}.c_lat = {c.c_lat!r} N s/m needs a sprung mount: set {c.name}.k_lat (N/m, "
                         "finite); allowed with k_lat = inf: c_lat = 0")
    swivel = c.I_f3 + c.I_w_d + c.m_w * c.L_ex ** 2 + c.m_f * c.a_fc ** 2
    if cm.tyre != "rolling" and not swivel > 0:
        raise ChairError(f"{c.name}.C_alpha = {c.C_alpha!r} N/rad: a tyre that slips needs a castor with swivel "
                         f"inertia (the swivel is no longer held by the no-slip row); allowed: I_f3, I_w_d, "
                         f"m_w (with L_ex) or m_f (with a_fc) > 0, e.g. --castor-masses realistic")
    if cm.mount == "sprung" and not c.m_f + c.m_w > 0:
        raise ChairError(f"{c.name}.k_lat = {c.k_lat!r} N/m: a sprung mount needs a castor with mass on it; "
                         "allowed: m_f + m_w > 0, e.g. --castor-masses realistic")


@dataclass(frozen=True)
class FixedWheel:
    """A fixed (non-swivelling) wheel with its hub at (a, b) on the chair, radius r and its support. All
    fixed wheels of a chair lie on one axle (the same a): together they are one lateral no-slip constraint
    on the axle (the thesis's B). Their floor's rolling resistance is f_rr."""
    name: str
    a: float = _new(unit="m", symbol="a", equation="",
                    doc="b_1 position of the fixed wheel's hub from B (the axle; 0 for the thesis's rear axle)")
    b: float = _new(unit="m", symbol="b", equation="",
                    doc="b_2 position of the fixed wheel's hub from B (the thesis: +-b_r1)")
    r: float = _like("r_r", 0.28, symbol="r", doc="fixed wheel radius (the thesis's rear wheels: r_r)")
    support: object = field(kw_only=True)

    def __post_init__(self):
        check_name(self.name, "wheel")
        _validate(self, self.name + ".")
        _check_support(self)


# --- the chair's body, floor and use -------------------------------------------------------------------
_SPRINGS = " (springs mode; the shares mode derives it)"


@dataclass(frozen=True)
class Body:
    """The chair with its occupant: mass, inertias, centre of mass G and push point P. In shares mode the
    horizontal position of G follows from the shares (Eq. 8 generalised) and a_G, b_G may be left None; in
    springs mode they are given. h_G (height of G, default 0 as in the thesis's planar model) and the roll
    and pitch inertias act in springs mode only."""
    m_wc: float = _like("m_wc", 1000 / 9.81)
    I_B3_G: float = _like("I_B3_G", 6.0)
    a_P: float = _like("a_P", -0.1)
    b_P: float = _like("b_P", 0.283)
    a_G: float | None = _new(None, unit="m", symbol="a_G", equation="Eq. 8 (generalised)", optional=True,
                             doc="b_1 position of the centre of mass G from B" + _SPRINGS)
    b_G: float | None = _new(None, unit="m", symbol="b_G", equation="Eq. 8 (generalised)", optional=True,
                             doc="b_2 position of the centre of mass G from B" + _SPRINGS)
    h_G: float = _new(0.0, unit="m", symbol="h_G", lo=0, equation="",
                      doc="height of G above the ground (springs mode: load transfer in turns; 0 is the "
                          "thesis's planar model)")
    # a box of m_wc = 101.9 kg, 0.7 m (b1) x 0.6 m (b2) x 1.0 m (b3): m (0.6^2 + 1)/12, m (0.7^2 + 1)/12
    I_B1_G: float = _new(11.6, unit="kg m^2", symbol="I_{B1,G}", lo=0, equation="",
                         doc="roll inertia of chair and occupant about G (springs mode; not in the thesis)")
    I_B2_G: float = _new(12.7, unit="kg m^2", symbol="I_{B2,G}", lo=0, equation="",
                         doc="pitch inertia of chair and occupant about G (springs mode; not in the thesis)")

    def __post_init__(self):
        _validate(self)


_SLOPE = dict(unit="rad", lo=-math.pi / 4, hi=math.pi / 4, lo_open=True, hi_open=True, equation="")


@dataclass(frozen=True)
class Environment:
    """The floor and gravity (Tables I and II): f_rf acts on every castor, f_rr on every fixed wheel. The
    floor is a plane of grade ``grade`` and cross-slope ``cross_slope`` (rad, 0: level, the thesis;
    castor_casadi.mechanics.floor): properties of the floor, like its rolling resistance, given along and
    across the chair's path (a straight run at constant speed is a steady state on any such floor)."""
    g: float = _like("g", 9.81)
    f_rf: float = _like("f_rf", 0.02)
    f_rr: float = _like("f_rr", 0.005)
    mu: float = _like("mu", 0.8)
    grade: float = _new(0.0, symbol="gamma", **_SLOPE,
                        doc="grade of the floor along the direction of travel, positive uphill (a 1:12 ramp "
                            "up: atan(1/12) = 0.0831; not in the thesis: 0)")
    cross_slope: float = _new(0.0, symbol="chi", **_SLOPE,
                              doc="cross-slope of the floor across the direction of travel, positive when it "
                                  "falls to the chair's right (2 %: atan(0.02) = 0.0200; not in the thesis: 0)")

    def __post_init__(self):
        _validate(self)

    @property
    def inclined(self) -> bool:
        """Whether the floor is not level (a non-zero grade or cross-slope)."""
        return self.grade != 0.0 or self.cross_slope != 0.0

    def on(self, surface: str) -> "Environment":
        """A copy with the rolling-resistance coefficients of a named floor surface (SURFACE_TABLE)."""
        if surface not in SURFACE_TABLE:
            raise ChairError(f"surface = {surface!r} is unknown; allowed: {', '.join(SURFACE_TABLE)}")
        return dataclasses.replace(self, **SURFACE_TABLE[surface].coefficients)


@dataclass(frozen=True)
class Use:
    """How the caregiver moves the chair (Table II): speed and turn radius of B, the free-mode inputs."""
    v_wc: float = _like("v_wc", 0.8)
    r_turn: float = _like("r_turn", 1000.0)
    F_P: float = _like("F_P", 0.0)
    M_P: float = _like("M_P", 0.0)

    def __post_init__(self):
        _validate(self)
        if self.r_turn == 0:
            raise ChairError("r_turn = 0 m is not allowed: use a non-zero turn radius "
                             "(or a curvature kappa = 1/r_turn, where kappa = 0 is a straight line)")

    @property
    def kappa(self) -> float:
        """Curvature 1/r_turn (1/m), positive for right turns."""
        return 1.0 / self.r_turn


def field_entry(cls, field_name: str, name: str, doc_prefix: str = "") -> Entry:
    """The p-layout Entry of a numeric field, from its metadata."""
    m = field_meta(cls, field_name)
    return Entry(name, m["unit"], m["symbol"], m["equation"], doc_prefix + m["doc"])


def position(c) -> tuple:
    """(a, b) of a castor's connection D or a fixed wheel's hub, m from B."""
    return (c.a_f, c.b_f) if isinstance(c, Castor) else (c.a, c.b)
