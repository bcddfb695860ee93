"""The typed context the blocks of one design NLP share while it is built (design/problem.py), and the
typed start the blocks fill for one initial guess.

`DesignContext` holds the symbols: the chair's parameter vector as a function of the decision variables
(`p_of`), the push position of every scenario (`b_of`), and per scenario the steady state, its free moment
M_P and push force F_P; per castor (`states`, by name) its swivel angle, lateral and normal force, normal
trail and stability eigenvalue at every scenario. Blocks that work on a chair as a whole read the
chair-level lists; blocks that work per castor read `states` or evaluate a castor's own functions on its
castor view (`castor_p`) for the castors they were given. Every field is written by the one block that
owns it (named below).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import casadi as ca
import numpy as np


@dataclass
class CastorStates:
    """One castor's quantities at every scenario (one SX per scenario; `blocks.steady_states`)."""
    name: str
    delta: list = field(default_factory=list)         # swivel angle (rad)
    F_t: list = field(default_factory=list)           # lateral force of the ground along t (N)
    F_n: list = field(default_factory=list)           # normal force (N)
    T_n: list = field(default_factory=list)           # normal trail (m)
    eigenvalue: list = field(default_factory=list)    # d delta_dot / d delta (1/s)


@dataclass
class DesignContext:
    """The symbols of one NLP under construction (module docstring)."""
    layout: object                       # the chair's p layout (`ChairStructure.p_layout`)
    castors: tuple                       # every castor's name
    # blocks.geometry
    base: ca.SX | None = None            # the request's chair p (an NLP parameter)
    design: ca.SX | None = None          # the decision variables of the geometry
    p_of: Callable | None = None         # {entry: SX} -> the chair's p at the design with those changes
    mg: ca.SX | None = None              # m_wc g
    # blocks.push
    push: ca.SX | None = None            # the push positions (one, one per scenario, or none)
    b_of: Callable | None = None         # scenario index -> its push position b_P (SX)
    # blocks.steady_states
    n_scen: int = 0
    W: list = field(default_factory=list)          # per scenario: the steady unknowns w (SX)
    outputs: list = field(default_factory=list)    # per scenario: the steady solver's outputs (SX)
    M_P: list = field(default_factory=list)        # per scenario: M_P = M'_P + b_P F_P (Eq. 20)
    F_P: list = field(default_factory=list)        # per scenario: the push force (N)
    states: dict = field(default_factory=dict)     # castor name -> CastorStates

    @classmethod
    def for_blocks(cls, blocks) -> "DesignContext":
        """The empty context of a problem whose blocks name its chair's structure (the geometry block)."""
        structure = next((b.structure for b in blocks if getattr(b, "structure", None) is not None), None)
        if structure is None:
            raise RuntimeError("design: no block names the chair's structure (the geometry block comes first)")
        return cls(layout=structure.p_layout(), castors=tuple(structure.castors))

    def index(self, entry: str) -> int:
        return self.layout.index(entry)

    def castor_p(self, name: str, f, *args, load: bool = True, out: int | None = None):
        """``f(*args, p)`` (its output ``out``, or all) for castor ``name`` on the thesis's legacy p at the
        design (design/chairs.py, the castor view); ``load``: the castor's load share enters."""
        from .chairs import castor_function
        return castor_function(f, self.p_of(), self.layout, name, *args, load=load, out=out)

    def label(self, name: str) -> str:
        """The prefix of a per-castor row: "" on a one-castor chair, "f1: " else."""
        return "" if len(self.castors) == 1 else f"{name}: "


@dataclass
class Start:
    """One start of the multi-start as the blocks fill it (`verify.initialise`)."""
    design: dict                          # entry -> initial value of every free design entry
    states: list | None = None            # per scenario: the solved steady state (castor_casadi.steady)
    F_P: np.ndarray | None = None         # per scenario: F_P (N) of `states`
    M_prime_P: np.ndarray | None = None   # per scenario: M'_P (N m) of `states`
    push: np.ndarray | None = None        # the push positions of the start (blocks.push)
