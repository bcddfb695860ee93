"""The explorer's state: the chair on the page, the page's settings, and what they show (`Picture`).

`Explorer.set` changes one control (a refused value raises ParameterError and changes nothing);
`Explorer.picture` evaluates everything the page draws through library.py: the steady states over the
curvature band on every floor for the design and its reference chair, the straight line's state on the
chosen floor (the castors' running swivel angles for the drawings), the swivel potentials, the hands-off
stability over speed; every failure or plausibility flag becomes a `Message`, never an exception. The
reference chair's results are cached (they change only with what the reference shares with the design),
and so is each castor's swivel potential (it changes only with what that castor's depends on).
"""
from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass, field, replace

import numpy as np

from ..parameters import ParameterError
from . import library
from .controls import changed, controls

#: the errors a library call reports a design with (anything else is a bug, shown as one line too)
EXPECTED = (ParameterError, ValueError, RuntimeError, ArithmeticError, KeyError)
#: the page settings a control sets, with the range each may take: (lo, hi]
VIEW_LIMITS = {"kappa_max": (0.0, 50.0), "v_max": (0.3, 10.0)}
#: plausibility flags that are said as information: b_P = M'_-P / F_P where F_P is small (the push line's
#: asymptote, drawn as a gap), not a state the chair cannot be in
INFO_FLAGS = ("b_P_ill_conditioned",)


@dataclass(frozen=True)
class Settings:
    """What the page shows besides the chair: the floor of the drawings, the straight line's numbers and
    the stability (the M_P and push-line plots show every floor), the curvature band |1/r| <= kappa_max
    on ``n_kappa`` points (odd: the straight line is one of them), the stability's speeds (m/s, from
    ``v_min`` to ``v_max``) on ``n_speeds`` points while a control moves (and the chair's own speed:
    each point costs 1.5-2 ms of a move's update) and ``n_fine_speeds`` once it rests, and its
    castor tyres (library.TYRES)."""
    surface: str = "hard"
    kappa_max: float = 1.0
    n_kappa: int = 81
    v_max: float = 1.5
    n_speeds: int = 6
    n_fine_speeds: int = 25
    tyres: str = "chair"
    v_min: float = 0.3

    @property
    def kappa(self) -> np.ndarray:
        k = np.linspace(-self.kappa_max, self.kappa_max, self.n_kappa)
        k[self.n_kappa // 2] = 0.0
        return k

    def speed_grid(self, fine: bool = False) -> np.ndarray:
        return np.linspace(self.v_min, self.v_max, self.n_fine_speeds if fine else self.n_speeds)


@dataclass(frozen=True)
class Message:
    """A sentence for the page: ``level`` "error" (nothing to show), "warning" (shown, but not what the
    chair can do) or "info"; ``topic`` the plot or control it belongs to."""
    level: str
    topic: str
    text: str


@dataclass
class Picture:
    """Everything the page draws for one chair and settings (SI units; the plots convert)."""
    chair: object
    reference: object
    settings: Settings
    kappa: np.ndarray
    moment: dict                    # surface -> {"design": sweep | None, "reference": sweep | None}
    straight: dict                  # surface -> ChairSteadyState of the straight line | None
    views: list                     # library.CastorView per castor
    potentials: dict | None         # library.potentials | None
    hands_off: dict                 # "design" / "reference" -> library.HandsOff | None
    growth_now: float | None        # the design's growth rate at its own speed, 1/s
    messages: list = field(default_factory=list)
    compute_ms: float = 0.0


class Explorer:
    """The chair on the page and its settings; ``source`` names where the chair came from."""

    def __init__(self, chair, source: str = "", settings: Settings | None = None):
        self.chair, self.source = chair, source or chair.name
        self.loaded = chair
        self.settings = self.initial = settings or Settings()
        self._cache = OrderedDict()
        self._controls = {c.key: c for c in controls(chair)}

    @property
    def controls(self) -> list:
        """The controls of the chair as loaded (their ranges hold its values)."""
        return list(self._controls.values())

    def control(self, key: str):
        return self._controls[key]

    def value(self, key: str) -> float:
        """A control's value as shown."""
        from .controls import value_of
        c = self.control(key)
        return getattr(self.settings, key) if c.view else c.shown(value_of(self.chair, key))

    def set(self, key: str, shown: float) -> None:
        """Change one control; a refused value raises ParameterError and changes nothing."""
        c = self.control(key)
        if c.view:
            lo, hi = VIEW_LIMITS[key]
            if not (isinstance(shown, (int, float)) and lo < shown <= hi):
                raise ParameterError(f"{c.label} {shown!r} {c.unit} refused: allowed ({lo:g}, {hi:g}] {c.unit}")
            self.settings = replace(self.settings, **{key: float(shown)})
            return
        self.chair = changed(self.chair, c, shown)

    def set_tyres(self, tyres: str) -> None:
        if tyres not in library.TYRES:
            raise ParameterError(f"tyres {tyres!r} refused; allowed: {', '.join(library.TYRES)}")
        self.settings = replace(self.settings, tyres=tyres)

    def set_surface(self, surface: str, initial: bool = False) -> None:
        """The floor of the drawings, the numbers and the stability (``initial``: also the reset's)."""
        if surface not in library.SURFACES:
            raise ParameterError(f"floor {surface!r} refused; allowed: {', '.join(library.SURFACES)}")
        self.settings = replace(self.settings, surface=surface)
        if initial:
            self.initial = replace(self.initial, surface=surface)

    def reset(self) -> None:
        """Back to the chair as loaded and the page's first settings."""
        self.chair, self.settings = self.loaded, self.initial

    def load(self, chair, source: str) -> None:
        self.chair, self.source, self.loaded = chair, source, chair
        self._controls = {c.key: c for c in controls(chair)}

    # --- evaluation --------------------------------------------------------------------------------------
    def _cached(self, key, compute):
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        value = compute()
        self._cache[key] = value
        while len(self._cache) > 64:
            self._cache.popitem(last=False)
        return value

    def picture(self) -> Picture:
        t0 = time.perf_counter()
        s, chair = self.settings, self.chair
        messages = []
        try:
            reference = library.reference_of(chair)
        except EXPECTED as exc:
            reference = None
            messages.append(Message("error", "reference", f"no reference chair: {exc}"))
        kappa = s.kappa
        if chair.inclined:              # a steady turn on a slope is not a steady state (docs/slopes.md)
            kappa = kappa[s.n_kappa // 2:s.n_kappa // 2 + 1]
            messages.append(Message("info", "steady", "on an inclined floor only the straight line is a steady "
                                                      "state (a turn is not): M_P and the push line are drawn at "
                                                      "1/r = 0 alone"))
        moment, straight = {}, {}
        for surface in library.SURFACES:
            design = _sweep(chair.on(surface), kappa, messages, f"steady {surface}", f"design, {surface} floor")
            ref = None
            if reference is not None:
                key = ("sweep", surface, reference.structure, reference.to_vector().tobytes(), kappa.tobytes())
                on = reference.on(surface)
                ref, said = self._cached(key, lambda on=on, surface=surface: _said(
                    _sweep, on, kappa, f"steady {surface}", f"reference chair, {surface} floor"))
                messages += said
            moment[surface] = {"design": design, "reference": ref}
            straight[surface] = _straight(design)
            if design is not None:
                messages += [Message("info" if flag in INFO_FLAGS else "warning", f"steady {surface}",
                                     f"{surface} floor: {line}") for flag, line in library.flag_messages(design)]
        state = straight[s.surface]
        deltas = {c.name: (c.delta if state is not None else 0.0) for c in (state.castors if state else chair.castors)}
        if state is None:
            messages.append(Message("warning", "drawing", "castors drawn at swivel angle 0: the straight line "
                                                          f"has no steady state on the {s.surface} floor"))
        views = library.castor_views(chair, deltas)
        try:
            potentials = {c.name: self._cached(("potential", library.potential_key(chair, c.name), deltas[c.name]),
                                               lambda c=c: library.potential(chair, c.name, deltas[c.name]))
                          for c in chair.castors}     # a castor's reused while what it depends on stays
        except EXPECTED as exc:
            potentials = None
            messages.append(Message("warning", "statics", f"swivel potential not shown: {exc}"))
        hands_off, growth_now, more = self._hands_off(chair, reference, fine=False)
        messages += more
        return Picture(chair, reference, s, kappa, moment, straight, views, potentials, hands_off, growth_now,
                       messages, 1000 * (time.perf_counter() - t0))


    def settled(self) -> tuple:
        """(hands_off, growth_now, messages): the stability on the fine grid of speeds, critical speeds
        bisected (the second stage of a picture)."""
        return self._hands_off(self.chair, library.reference_of(self.chair), fine=True)

    def _hands_off(self, chair, reference, fine: bool):
        """The stability of the design and its reference over the speeds (the chair's own speed one of
        them, for its growth rate)."""
        s, messages = self.settings, []
        hands_off, growth_now = {}, None
        v = chair.use.v_wc
        speeds = s.speed_grid(fine)
        if v > 0:
            speeds = np.union1d(speeds, [v])
        for name, ch in (("design", chair), ("reference", reference)):
            if ch is None:
                hands_off[name] = None
                continue
            compute = lambda ch=ch: library.hands_off(ch.on(s.surface), speeds, refine=fine,      # noqa: E731
                                                      tyres=s.tyres)
            try:
                hands_off[name] = (compute() if name == "design" else
                                   self._cached(("hands_off", s.surface, ch.structure, ch.to_vector().tobytes(),
                                                 speeds.tobytes(), fine, s.tyres), compute))
            except EXPECTED as exc:
                hands_off[name] = None
                if name == "design":
                    messages.append(Message("warning", "stability", f"hands-off stability not shown: {exc}"))
        h = hands_off["design"]
        if h is not None and v > 0:
            growth_now = float(h.growth[np.flatnonzero(h.speeds == v)[0]])
            messages += _stability_messages(h, growth_now, v)
        elif h is not None:
            messages.append(Message("warning", "stability", f"hands-off stability at v_wc = {v:g} m/s: not analysed "
                                                            "(allowed: speeds > 0, the castors trailing)"))
        return hands_off, growth_now, messages


def _said(fn, *args):
    """(fn(*args, messages), messages): a result with the messages it gave, to be cached together."""
    messages = []
    return fn(*args[:2], messages, *args[2:]), messages


def _sweep(chair, kappa, messages, topic, who):
    """The band sweep, or the straight line alone where the band has no steady state (then a message)."""
    try:
        return library.band_sweep(chair, kappa)
    except EXPECTED as exc:
        messages.append(Message("error", topic, f"{who}: no steady states over the band: {exc}"))
    try:
        return library.band_sweep(chair, kappa[len(kappa) // 2:len(kappa) // 2 + 1])
    except EXPECTED:
        return None


def _straight(out):
    """The straight line's state of a sweep (None without one)."""
    if out is None:
        return None
    at = np.flatnonzero(out["kappa"] == 0.0)
    return out.state(int(at[0])) if at.size else None


def _stability_messages(h, growth_now, v):
    """A warning when the chair is hands-off unstable at its own speed (its numbers are in the page's
    readout: the message's words change only when the verdict does)."""
    if growth_now is not None and growth_now > 0:
        return [Message("warning", "stability", f"hands-off unstable at its speed v_wc = {v:g} m/s: pushed with no "
                                                "free moment, the chair turns away by itself (growth rate and critical "
                                                "speeds in the numbers above the figures)")]
    if growth_now is not None:
        return [Message("info", "stability", f"hands-off stable at v_wc = {v:g} m/s")]
    return []
