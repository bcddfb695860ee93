"""castor_casadi: dynamics and design of non-upright castor wheels (wheelchairs pushed from the side).

Data flows one way (docs/architecture.md, the map of the package): `parameters` and `chair` (data) ->
`mechanics` (the symbolic multibody model) -> `model` / `bindings` (CasADi Functions of a chair;
`compiled`: generated C; codegen/ writes generated/) -> numerics (`steady`, `static`, `simulation`,
`stability`, `design`) -> `studies`, `explore`, `bench` and the command line (`cli`, `commands`).
Conventions: docs/conventions.md; errata of the thesis: docs/errata.md.
"""
__version__ = "0.1.0"
