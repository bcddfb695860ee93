"""Subcommands of `castor-casadi`; each module has ``add_parser(subparsers)`` and ``run(args)``.

`HELP` is the one-line help of every command, in the order `castor-casadi --help` lists them; it lives
here so that the top-level help is built without importing any command (numpy, CasADi, matplotlib).
"""
HELP = {
    "simulate": "integrate the multibody model; CSV, PNG and final steady values",
    "steady": "exact steady state(s) by root solving (no small-angle approximation)",
    "static": "preferred castor orientation and the energy to swing it to running",
    "params": "print the parameters (Table II defaults) and the layout of p",
    "optimise": "optimise the castor design for zero free moment (IPOPT)",
    "codegen": "write the generated C (castor_model.c/.h; with --chair NAME: NAME_model.c/.h) and its "
               "CMake/pkg-config/make build files into a folder",
    "fmu": "write an FMI 2.0 FMU (Model Exchange and Co-Simulation) of the free-input model of the thesis "
           "chair or, with --chair NAME, of any chair",
    "bench": "benchmark generated C vs the CasADi VM vs its peers (sympy, symengine, PyDy); steady root "
             "solves vs integrating; whole-process timings",
    "study": "reproduce the thesis's studies (Table III, Figs. 7-12) with a report",
    "bicycle": "the Whipple bicycle benchmark (Meijaard et al. 2007) from the same components: canonical "
               "matrices, eigenvalues over speed, weave and capsize speeds",
    "stability": "straight-running stability of the free chair (constant push force, castor mass): "
                 "eigenvalues and modes over speed, castor trail and castor mass; CSV + PNG",
    "explore": "the design explorer: a local page with the chair, its castors, sliders and live plots "
               "(needs pip install \".[explore]\")",
}
