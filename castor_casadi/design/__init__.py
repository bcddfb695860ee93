"""The design optimiser, one for every chair: `builder.design(chair, objective=..., **options)`.

builder.py assembles and solves the NLP of a request; registry.py is the one table of objectives and
options (the command line derives from it); objectives/ holds the objectives, blocks/ the NLP blocks (one
file each; problem.py is the block protocol and the NLP builder, context.py the typed context they share);
steady.py the steady states on the steady solver's equations; chairs.py the chair a design works on (names,
the occupant's load fraction, castor views, the reference and thesis chairs); free.py the decision
variables and their bounds; verify.py and result.py the verification and the result; pareto.py,
summary.py, tolerance.py, figures.py, report.py and outputs.py the main job's front, report and files.
"""
