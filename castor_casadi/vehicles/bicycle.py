"""The Whipple bicycle of the benchmark of J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab,
"Linearized dynamics equations for the balance and steer of a bicycle: a benchmark and review",
Proc. R. Soc. A 463:1955-1982, 2007 (DOI 10.1098/rspa.2007.1857), assembled from the same components as the
chairs: four rigid bodies (rear wheel R, rear frame with rider B, front fork with handlebar H, front wheel
F), knife-edge wheels (the torus of `mechanics.wheel` with r_c = 0) rolling without slip on flat ground.

Components (castor_casadi/mechanics): the rear frame is a free rigid body (rear-hub position x_R, y_R,
z_R, yaw psi, lean phi, pitch); the rear wheel is `mechanics.wheel.rolling_wheel` on it; the front
assembly is `mechanics.steered.steered_axis` (the castor's fork on a tilted axis, here the steer axis
tilted back by lam, the hub ahead of the axis by the fork offset) carrying a second rolling wheel. Each
wheel has a contact constraint (holonomic) and two no-slip constraints (nonholonomic): 9 coordinates,
2 holonomic and 4 nonholonomic constraints, 3 velocity degrees of freedom (lean, steer, rear-wheel rate).

Frames and signs as the paper's (and docs/conventions.md): x forward, y right, z down; lean phi positive
to the right, steer delta positive to the right (about the steer axis pointing down), pitch positive nose
up, wheel angles positive rolling forward. Table 1's positions are from the rear contact point in the
upright reference configuration, its inertia components about each body's mass centre in those axes.

`canonical` linearises the assembled equations about upright straight running (castor_casadi.stability.linearise)
and returns the canonical matrices of M q_dd + v C1 q_dot + (g K0 + v^2 K2) q = 0 in q = (phi, delta).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..layout import Entry, Layout
from ..stability.linearise import ConstrainedEquations, Linearisation, crossings
from ..mechanics import DOWN, Body, Constraint, Part, System, constant_force, rot_x, rot_y, rot_z, vec
from ..mechanics import METHODS, steered, wheel

#: Table 1 of the benchmark (exact values); lam is the steer-axis tilt pi/10
BENCHMARK = dict(
    w=1.02, c=0.08, lam=math.pi / 10, g=9.81,
    r_R=0.3, m_R=2.0, I_Rxx=0.0603, I_Ryy=0.12,
    x_B=0.3, z_B=-0.9, m_B=85.0, I_Bxx=9.2, I_Byy=11.0, I_Bzz=2.8, I_Bxz=2.4,
    x_H=0.9, z_H=-0.7, m_H=4.0, I_Hxx=0.05892, I_Hyy=0.06, I_Hzz=0.00708, I_Hxz=-0.00756,
    r_F=0.35, m_F=3.0, I_Fxx=0.1405, I_Fyy=0.28,
)

_I = "kg m^2"
P = Layout("bicycle_p", [
    Entry("w", "m", "w", "Table 1", "wheel base"),
    Entry("c", "m", "c", "Table 1", "trail"),
    Entry("lam", "rad", "lambda", "Table 1", "steer-axis tilt (pi/2 - head angle)"),
    Entry("g", "m/s^2", "g", "Table 1", "gravity"),
    Entry("r_R", "m", "r_R", "Table 1", "rear wheel radius"),
    Entry("m_R", "kg", "m_R", "Table 1", "rear wheel mass"),
    Entry("I_Rxx", _I, "I_Rxx", "Table 1", "rear wheel inertia about a diameter"),
    Entry("I_Ryy", _I, "I_Ryy", "Table 1", "rear wheel inertia about its axle"),
    Entry("x_B", "m", "x_B", "Table 1", "rear frame mass centre, forward of the rear contact"),
    Entry("z_B", "m", "z_B", "Table 1", "rear frame mass centre, z (down; negative above the ground)"),
    Entry("m_B", "kg", "m_B", "Table 1", "rear frame and rider mass"),
    Entry("I_Bxx", _I, "I_Bxx", "Table 1", "rear frame inertia xx about its mass centre"),
    Entry("I_Byy", _I, "I_Byy", "Table 1", "rear frame inertia yy"),
    Entry("I_Bzz", _I, "I_Bzz", "Table 1", "rear frame inertia zz"),
    Entry("I_Bxz", _I, "I_Bxz", "Table 1", "rear frame inertia tensor component xz"),
    Entry("x_H", "m", "x_H", "Table 1", "front assembly (fork, handlebar) mass centre, forward"),
    Entry("z_H", "m", "z_H", "Table 1", "front assembly mass centre, z"),
    Entry("m_H", "kg", "m_H", "Table 1", "front assembly mass"),
    Entry("I_Hxx", _I, "I_Hxx", "Table 1", "front assembly inertia xx about its mass centre"),
    Entry("I_Hyy", _I, "I_Hyy", "Table 1", "front assembly inertia yy"),
    Entry("I_Hzz", _I, "I_Hzz", "Table 1", "front assembly inertia zz"),
    Entry("I_Hxz", _I, "I_Hxz", "Table 1", "front assembly inertia tensor component xz"),
    Entry("r_F", "m", "r_F", "Table 1", "front wheel radius"),
    Entry("m_F", "kg", "m_F", "Table 1", "front wheel mass"),
    Entry("I_Fxx", _I, "I_Fxx", "Table 1", "front wheel inertia about a diameter"),
    Entry("I_Fyy", _I, "I_Fyy", "Table 1", "front wheel inertia about its axle"),
], "parameters of the Whipple bicycle (Meijaard et al. 2007, Table 1)")

_COORDINATES = {
    "rear_frame": (Entry("x_R", "m", "x_R", "", "rear hub along n1"),
                   Entry("y_R", "m", "y_R", "", "rear hub along n2"),
                   Entry("z_R", "m", "z_R", "", "rear hub along n3 (down; -r_R upright)"),
                   Entry("psi", "rad", "psi", "", "yaw about n3 (positive turns right)"),
                   Entry("phi", "rad", "phi", "", "lean about the frame's x axis (positive to the right)"),
                   Entry("pitch", "rad", "theta_B", "", "pitch about the frame's y axis (positive nose up)")),
    "rear_wheel": (Entry("theta_R", "rad", "theta_R", "", "rear wheel rotation (positive rolls forward)"),),
    "front": (Entry("delta", "rad", "delta", "", "steer about the steer axis (positive to the right)"),
              Entry("theta_F", "rad", "theta_F", "", "front wheel rotation (positive rolls forward)")),
}
#: the canonical coordinates and the minimal state of the linearisation
LEAN_STEER = ("phi", "delta")
SPEEDS = ("phi_dot", "delta_dot", "theta_R_dot")


def geometry(p) -> dict:
    """The front assembly in the rear frame's terms, from Table 1 (p: name -> value or SX): the steer
    axis meets the ground at c ahead of the front contact and is tilted back by lam; its mount D is the
    foot of the perpendicular from the front hub onto it (so L_df = 0), the hub lies ahead of the axis by
    the fork offset e = r_F sin(lam) - c cos(lam) (L_ex = -e). Positions are from the rear hub in the
    rear frame's triad at the upright reference. Returns D, the front assembly's mass centre and inertia in
    its own triad, the rear frame's mass centre and inertia, and the steered-axis geometry mapping."""
    lam, r_R, r_F = p["lam"], p["r_R"], p["r_F"]
    d3 = vec(ca.sin(lam), 0, ca.cos(lam))
    ground_point = vec(p["w"] + p["c"], 0, r_R)                 # steer axis on the ground, from the rear hub
    hub_F = vec(p["w"], 0, r_R - r_F)
    r_D = ground_point + d3 * ca.dot(hub_F - ground_point, d3)
    R_BD = rot_y(lam)
    tensor = lambda xx, yy, zz, xz: ca.blockcat([[xx, 0, xz], [0, yy, 0], [xz, 0, zz]])   # noqa: E731
    return dict(
        r_D=r_D,
        r_H_fork=R_BD.T @ (vec(p["x_H"], 0, p["z_H"] + r_R) - r_D),
        I_H_fork=R_BD.T @ tensor(p["I_Hxx"], p["I_Hyy"], p["I_Hzz"], p["I_Hxz"]) @ R_BD,
        r_B=vec(p["x_B"], 0, p["z_B"] + r_R),
        I_B=tensor(p["I_Bxx"], p["I_Byy"], p["I_Bzz"], p["I_Bxz"]),
        axis=dict(phi_x=0, phi_y=lam, sigma=0, L_df=0, L_ex=-(r_F * ca.sin(lam) - p["c"] * ca.cos(lam)), L_ey=0),
    )


def _rolling_constraints(prefix, rw, velocity):
    """The wheel's contact (holonomic) and its two no-slip rows (nonholonomic)."""
    entry = lambda kind, unit, doc: Entry(f"{prefix}_{kind}", unit, "", "", doc)   # noqa: E731
    longitudinal, lateral = rw.no_slip(velocity(rw.r_C))
    holonomic = (Constraint(f"{prefix}_normal", rw.height, entry("normal", "N", "contact on the ground")),)
    nonholonomic = (Constraint(f"{prefix}_longitudinal", longitudinal, entry("longitudinal", "N", "no slip along l")),
                    Constraint(f"{prefix}_lateral", lateral, entry("lateral", "N", "no slip along t")))
    return holonomic, nonholonomic


class RearFrame:
    """The rear frame with rider: a free rigid body, its triad Rz(psi) Rx(phi) Ry(pitch), origin at the
    rear hub; mass m_B at (x_B, z_B) from the rear contact, inertia tensor I_B; gravity."""
    name = "rear_frame"
    coordinates = _COORDINATES["rear_frame"]

    def __init__(self, p, geo):
        self.p, self.geo = p, geo

    def build(self, state) -> Part:
        x, y, z, psi, phi, pitch = (state.q[e.name] for e in self.coordinates)
        psi_d, phi_d, pitch_d = (state.qd[n] for n in ("psi", "phi", "pitch"))
        R_Npsi = rot_z(psi)
        R_Nphi = R_Npsi @ rot_x(phi)
        R_NB = R_Nphi @ rot_y(pitch)
        omega_B = psi_d * vec(0, 0, 1) + phi_d * R_Npsi[:, 0] + pitch_d * R_Nphi[:, 1]
        r_hub = vec(x, y, z)
        r_B = r_hub + R_NB @ self.geo["r_B"]
        body = Body("rear_frame", self.p["m_B"], self.geo["I_B"], R_NB, r_B, omega_B)
        return Part(self.name, self.coordinates, bodies=(body,),
                    forces=(constant_force("rear_frame_gravity", self.p["m_B"] * self.p["g"] * DOWN, r_B),),
                    outputs=dict(R_NB=R_NB, omega_B=omega_B, r_hub=r_hub, r_B=r_B))


class RearWheel:
    """The rear wheel on the rear frame's axle (`mechanics.wheel.rolling_wheel`, knife edge): mass m_R at
    the hub, inertia I_Ryy about the axle, I_Rxx about a diameter; gravity; contact and no slip."""
    name = "rear_wheel"
    coordinates = _COORDINATES["rear_wheel"]

    def __init__(self, p):
        self.p = p

    def build(self, state) -> Part:
        p, frame = self.p, state.parts["rear_frame"]
        rw = wheel.rolling_wheel(frame["R_NB"], frame["omega_B"], frame["r_hub"], state.velocity(frame["r_hub"]),
                                 state.q["theta_R"], state.qd["theta_R"], p["r_R"], 0)
        body = Body("rear_wheel", p["m_R"], wheel.axisymmetric_inertia(p["I_Ryy"], p["I_Rxx"]), rw.R_NW,
                    rw.r_hub, rw.omega)
        holonomic, nonholonomic = _rolling_constraints("rear", rw, state.velocity)
        return Part(self.name, self.coordinates, bodies=(body,),
                    forces=(constant_force("rear_wheel_gravity", p["m_R"] * p["g"] * DOWN, rw.r_hub),),
                    holonomic=holonomic, nonholonomic=nonholonomic, outputs=dict(r_C=rw.r_C))


class FrontAssembly:
    """Fork with handlebar on the steer axis (`mechanics.steered.steered_axis`, the castor's fork) and the
    front wheel (`mechanics.wheel.rolling_wheel`) at its hub: masses m_H (at (x_H, z_H), inertia tensor
    I_H) and m_F (at the hub, I_Fyy about the axle, I_Fxx about a diameter); gravity; contact, no slip."""
    name = "front"
    coordinates = _COORDINATES["front"]

    def __init__(self, p, geo):
        self.p, self.geo = p, geo

    def build(self, state) -> Part:
        p, geo, frame = self.p, self.geo, state.parts["rear_frame"]
        r_D = frame["r_hub"] + frame["R_NB"] @ geo["r_D"]
        fork = steered.steered_axis(frame["R_NB"], frame["omega_B"], r_D, state.q["delta"], state.qd["delta"],
                                    geo["axis"])
        rw = wheel.rolling_wheel(fork.R_NF, fork.omega_F, fork.r_A, state.velocity(fork.r_A),
                                 state.q["theta_F"], state.qd["theta_F"], p["r_F"], 0)
        r_H = fork.r_F + fork.R_NF @ geo["r_H_fork"]
        bodies = (Body("handlebar", p["m_H"], geo["I_H_fork"], fork.R_NF, r_H, fork.omega_F),
                  Body("front_wheel", p["m_F"], wheel.axisymmetric_inertia(p["I_Fyy"], p["I_Fxx"]), rw.R_NW,
                       rw.r_hub, rw.omega))
        holonomic, nonholonomic = _rolling_constraints("front", rw, state.velocity)
        return Part(self.name, self.coordinates, bodies=bodies,
                    forces=(constant_force("handlebar_gravity", p["m_H"] * p["g"] * DOWN, r_H),
                            constant_force("front_wheel_gravity", p["m_F"] * p["g"] * DOWN, rw.r_hub)),
                    holonomic=holonomic, nonholonomic=nonholonomic, outputs=dict(r_C=rw.r_C, r_H=r_H))


@dataclass(frozen=True)
class Bicycle:
    """The assembled bicycle: its System, parameter symbols p (layout `P`) and equations of motion."""
    system: System
    p: ca.SX
    equations: ConstrainedEquations


@functools.lru_cache(maxsize=None)
def bicycle(method: str = "tmt") -> Bicycle:
    """The Whipple bicycle with symbolic parameters, equations by ``method`` ("tmt" or "lagrange")."""
    if method not in METHODS:
        raise ValueError(f"method = {method!r}; allowed: {', '.join(METHODS)}")
    p = ca.SX.sym("p", len(P))
    pm = {name: p[i] for i, name in enumerate(P.names)}
    geo = geometry(pm)
    system = System([RearFrame(pm, geo), RearWheel(pm), FrontAssembly(pm, geo)], name="whipple_bicycle")
    M, f = METHODS[method](system)
    eq = ConstrainedEquations(system.q, system.qd, p, system.layouts["q"].names, M, f, system.C_h, system.C_nh)
    return Bicycle(system, p, eq)


@functools.lru_cache(maxsize=None)
def linearisation(method: str = "tmt") -> Linearisation:
    """The linearisation of `bicycle` in the minimal state (psi, phi, delta, phi_dot, delta_dot,
    theta_R_dot); position on the ground and wheel angles are ignorable (checked at each point)."""
    return Linearisation(bicycle(method).equations, coordinates=("psi",) + LEAN_STEER, speeds=SPEEDS,
                         ignorable=("x_R", "y_R", "theta_R", "theta_F"))


def parameter_vector(values=None) -> np.ndarray:
    """p in layout `P`: the benchmark's Table 1 with ``values`` (name -> number) changed."""
    values = dict(values or {})
    unknown = sorted(set(values) - set(P.names))
    if unknown:
        raise ValueError(f"unknown bicycle parameter(s) {', '.join(unknown)}; allowed: {', '.join(P.names)}")
    return P.pack(BENCHMARK | values)


def operating_point(v: float, p) -> tuple:
    """(q0, qd0) of upright straight running at forward speed v (rear contact speed): the rear hub at
    height r_R, everything else zero; x_R_dot = v, wheel rates v / r."""
    layout = bicycle().system.layouts["q"]
    pm = P.unpack(p)
    q0 = layout.pack({n: 0.0 for n in layout.names} | {"z_R": -pm["r_R"]})
    qd0 = layout.pack({n: 0.0 for n in layout.names} | {"x_R": v, "theta_R": v / pm["r_R"], "theta_F": v / pm["r_F"]})
    return q0, qd0


def lean_steer(v: float, p=None, method: str = "tmt") -> tuple:
    """(M, C, K) of M q_dd + C q_dot + K q = 0 in q = (phi, delta) at speed v (linearised, assembled)."""
    p = parameter_vector() if p is None else np.asarray(p, float)
    return linearisation(method).at(*operating_point(v, p), p).second_order(LEAN_STEER)


@dataclass(frozen=True)
class Canonical:
    """M q_dd + v C1 q_dot + (g K0 + v^2 K2) q = 0 in q = (phi, delta); ``g`` the gravity it is for;
    ``structure`` the largest deviation of the assembled C(v), K(v) from v C1 and g K0 + v^2 K2 at the
    check speed (relative to their size): the canonical form fits the assembled equations."""
    M: np.ndarray
    C1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray
    g: float
    structure: float

    def state_matrix(self, v: float) -> np.ndarray:
        """A of d/dt (phi, delta, phi_dot, delta_dot) = A x."""
        Minv = np.linalg.inv(self.M)
        A = np.zeros((4, 4))
        A[:2, 2:] = np.eye(2)
        A[2:, :2] = -Minv @ (self.g * self.K0 + v ** 2 * self.K2)
        A[2:, 2:] = -Minv @ (v * self.C1)
        return A

    def eigenvalues(self, v: float) -> np.ndarray:
        """The four eigenvalues at speed v, sorted by real part, then imaginary part."""
        lam = np.linalg.eigvals(self.state_matrix(v))
        return lam[np.lexsort((lam.imag, lam.real))]


def canonical(p=None, method: str = "tmt", check_speed: float = 5.0) -> Canonical:
    """The canonical matrices from the assembled bicycle: M and K0 = K/g at v = 0, C1 = C(1), K2 = K(1) -
    g K0; ``structure`` compares C, K at ``check_speed`` with the form."""
    p = parameter_vector() if p is None else np.asarray(p, float)
    g = float(P.unpack(p)["g"])
    M, _, K_0 = lean_steer(0.0, p, method)
    _, C1, K_1 = lean_steer(1.0, p, method)
    K0, K2 = K_0 / g, K_1 - K_0
    _, C_v, K_v = lean_steer(check_speed, p, method)
    v = check_speed
    size = max(np.abs(K_v).max(), np.abs(C_v).max(), 1.0)
    structure = max(np.abs(C_v - v * C1).max(), np.abs(K_v - g * K0 - v ** 2 * K2).max()) / size
    return Canonical(M=M, C1=C1, K0=K0, K2=K2, g=g, structure=float(structure))


@dataclass(frozen=True)
class Stability:
    """Eigenvalues over speed (rows: speeds; four per speed, sorted) and the stability boundaries."""
    speeds: np.ndarray
    eigenvalues: np.ndarray
    weave_speed: float | None
    capsize_speed: float | None


def stability(canon: Canonical, speeds) -> Stability:
    """Eigenvalues at ``speeds``, and the weave speed (where the oscillatory weave pair's real part falls
    through zero: stable above) and the capsize speed (where the real capsize eigenvalue rises through zero:
    unstable above), by root solves on the largest real part (`linearise.crossings`); None when not in the
    range of ``speeds``."""
    speeds = np.asarray(speeds, float)
    eig = np.array([canon.eigenvalues(v) for v in speeds])
    found = crossings(canon.eigenvalues, speeds) if speeds.size > 1 else []
    weave = next((c.speed for c in found if c.oscillatory and c.stabilising), None)
    capsize = next((c.speed for c in found if not c.oscillatory and not c.stabilising), None)
    return Stability(speeds=speeds, eigenvalues=eig, weave_speed=weave, capsize_speed=capsize)
