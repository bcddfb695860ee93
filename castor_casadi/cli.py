"""`castor-casadi`: a thin command line over the library API (one module per subcommand)."""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from .parameters import ParameterError

#: subcommand modules in castor_casadi/commands/
COMMANDS = ["simulate", "steady", "static", "params", "optimise", "codegen", "bench", "study"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="castor-casadi", description=__doc__.split(":", 1)[1].strip())
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        module = importlib.import_module(f".commands.{name}", __package__)
        module.add_parser(sub).set_defaults(run=module.run)
    return parser


def _join_negative_values(argv):
    """Let option values start with a minus sign (``--curvature -1:1:21``, ``--r-turn -2``)."""
    out = []
    for item in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and len(item) > 1 \
                and item[0] == "-" and (item[1].isdigit() or item[1] == "."):
            out[-1] = f"{out[-1]}={item}"
        else:
            out.append(item)
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_join_negative_values(argv))
    try:
        return args.run(args)
    except BrokenPipeError:                      # e.g. `castor-casadi optimise | head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ParameterError, ValueError, RuntimeError) as exc:
        print(f"castor-casadi {args.command}: error: {exc}", file=sys.stderr)
        return 2
