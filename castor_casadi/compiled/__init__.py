"""CasADi Functions compiled to C, once per source hash, in a private verified cache (docs/cache.md).

backend.py: `compiled(f)` (generated C through the system compiler, ``casadi.external``; the VM where there
is no compiler) and `c_source`, the generator and options that codegen/ writes generated/ with;
compile_c.py and c_rewrite.py: the local build (huge functions in pieces, in parallel, SIMD lanes);
cache.py: the owner-only, hash-verified folder; function_cache.py: compiled Functions found by model
version without building the symbolic model. This package knows CasADi Functions, not chairs: it
imports nothing above the floor (docs/architecture.md).
"""
