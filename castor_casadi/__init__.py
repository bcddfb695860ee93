"""castor_casadi: dynamics and design of non-upright castor wheels (wheelchairs pushed from the side).

Data flows one way: `parameters` -> symbolic model (`kinematics`, `constraints`, `dynamics`, `model`)
-> CasADi Functions -> generated C (`backend`, codegen/) or numerics (`simulation`, `steady` (the thesis
API `steady_state` a binding onto it), `static`, `small_angle`, `optimise`) -> `studies` and the command
line (`cli`, `commands`).
Conventions: docs/conventions.md; errata of the thesis: docs/errata.md.
"""
__version__ = "0.1.0"
