"""`castor-casadi`: a thin command line over the library API (one module per subcommand)."""
from __future__ import annotations

import argparse
import importlib
import sys

from .parameters import ParameterError

#: subcommand modules in castor_casadi/commands/
COMMANDS = ["simulate", "steady", "params"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="castor-casadi", description=__doc__.split(":", 1)[1].strip())
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        module = importlib.import_module(f".commands.{name}", __package__)
        module.add_parser(sub).set_defaults(run=module.run)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ParameterError, ValueError, RuntimeError) as exc:
        print(f"castor-casadi {args.command}: error: {exc}", file=sys.stderr)
        return 2
