"""Realistic castor masses and inertias for the stability analysis (the thesis's model has massless
castors, Table II: m_f = m_w = 0).

A wheelchair's front castor: a **0.5 kg fork** (stem, bearing housing and two legs) and a **0.3 kg wheel**
(a 190 mm solid tyre on a hub). The model puts the fork's mass at F, the stem's lower end (A.20), and
takes principal inertias about F in the fork triad; the wheel is axisymmetric about its spin axis s:

- wheel, a uniform thin disc of the castor's radius r_w: I_w,s = m_w r_w^2 / 2, I_w,d = m_w r_w^2 / 4
  (r_w = 0.095 m: 1.354e-3 and 6.77e-4 kg m^2);
- fork, transverse axes f1, f2: a uniform bar of the stem's length L_df, I_f,1 = I_f,2 = m_f L_df^2 / 12
  (L_df = 0.175 m: 1.276e-3 kg m^2); about the stem f3: the two legs straddling the wheel at
  +-FORK_HALF_WIDTH = 25 mm, I_f,3 = m_f FORK_HALF_WIDTH^2 (3.125e-4 kg m^2).

``scale`` multiplies every mass and inertia (0: the thesis's massless castor; the castor-mass sweeps).
"""
from __future__ import annotations

FORK_MASS = 0.5            # kg
WHEEL_MASS = 0.3           # kg
FORK_HALF_WIDTH = 0.025    # m, the fork legs either side of the wheel plane
#: the castor parameters this module sets
MASS_KEYS = ("m_f", "m_w", "I_w_s", "I_w_d", "I_f1", "I_f2", "I_f3")


def castor_masses(r_w: float, L_df: float, scale: float = 1.0) -> dict:
    """m_f, m_w and the inertias (SI) of a castor with wheel radius ``r_w`` and stem length ``L_df``,
    times ``scale`` (>= 0)."""
    if not scale >= 0:
        raise ValueError(f"castor mass scale = {scale!r}; allowed: finite numbers >= 0")
    m_f, m_w = scale * FORK_MASS, scale * WHEEL_MASS
    return dict(m_f=m_f, m_w=m_w, I_w_s=m_w * r_w ** 2 / 2, I_w_d=m_w * r_w ** 2 / 4,
                I_f1=m_f * L_df ** 2 / 12, I_f2=m_f * L_df ** 2 / 12, I_f3=m_f * FORK_HALF_WIDTH ** 2)


def with_castor_masses(chair, scale: float = 1.0):
    """``chair`` (castor_casadi.chair.Chair) with every castor's masses and inertias replaced by the
    realistic ones of its own r_w and L_df, times ``scale``."""
    changes = {}
    for c in chair.castors:
        changes |= {f"{c.name}.{k}": v for k, v in castor_masses(c.r_w, c.L_df, scale).items()}
    return chair.with_(**changes)


def own_or_realistic_masses(chair):
    """``chair`` as it is where any castor has a mass or an inertia, else with realistic castor masses
    (`with_castor_masses`): the explorer's stability and `steady --tyres` (a tyre that slips needs them)."""
    if any(getattr(c, k) != 0.0 for c in chair.castors for k in MASS_KEYS):
        return chair
    return with_castor_masses(chair)
