"""`castor-casadi bench` and the independent sympy derivations: measurement and test support, not runtime.

suite.py runs the benchmarks (`run_all`, the JSON `summary`); full_set.py, chair.py and peers.py time the
full EoM set in generated C against its peers (sympy, symengine, PyDy); process.py times whole
processes; reference_sympy.py and reference_sympy_chair.py re-derive the equations of motion in plain
sympy (the cross-check of tests/test_sympy_reference.py and the peers' expressions). Nothing in the
library imports this package (docs/architecture.md).
"""
