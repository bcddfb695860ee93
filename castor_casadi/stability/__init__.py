"""Straight-running and steady-turning stability of a chair (issue 14 item 4; docs/stability.md).

- linear.py: the chair's equations about its steady state (free chair: constant push force F_P on the
  push line that needs no free moment; or the thesis's prescribed motion), in body-frame velocities, by
  castor_casadi.stability.linearise;
- modes.py: eigenvalues as modes (oscillatory, real, neutral; stable; what moves);
- sweeps.py: eigenvalues over speed, castor trail and castor mass, the critical speeds;
- masses.py: realistic castor masses and inertias (0.5 kg fork, 0.3 kg disc wheel);
- flutter.py: the castors' oscillatory swivel modes, flutter speeds and flutter chart (issue 20);
  closed_form.py: the relaxing-tyre castor and the sprung pivot in closed form (the benchmarks);
  tyres.py: realistic tyres, mounts, fork offset and bearing damping;
- files.py: CSV and figure of a run (the REPORT.md section comparing designs is castor_casadi.studies.stability_report).
"""
from .linear import (CAREGIVERS, FRAMES, ChairLinearisation, CompliantCastor, OperatingPoint, body_frame,
                     compliant_steady, linearisation)
from .masses import castor_masses, with_castor_masses
from .modes import KINDS, MODE_KEYS, Mode, classify
from . import closed_form, files, flutter, tyres
from .tyres import with_realistic_tyres
from .sweeps import PARAMETERS, CriticalSpeed, Sweep, critical_speeds, modes_at, sweep

__all__ = ["CAREGIVERS", "CompliantCastor", "compliant_steady",
           "FRAMES", "KINDS", "MODE_KEYS", "PARAMETERS", "ChairLinearisation", "CriticalSpeed", "Mode",
           "OperatingPoint", "Sweep", "body_frame", "castor_masses", "classify", "critical_speeds",
           "linearisation", "modes_at", "sweep", "with_castor_masses", "with_realistic_tyres", "closed_form",
           "flutter", "tyres"]
