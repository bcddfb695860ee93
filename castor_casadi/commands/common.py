"""Options shared by the subcommands: --config, --surface, --set NAME=VALUE."""
from __future__ import annotations

import argparse
import json
import math

from ..parameters import SURFACES, ParameterError, Parameters


def add_design_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", metavar="FILE.toml", help="design file (see `castor-casadi params`)")
    parser.add_argument("--surface", choices=sorted(SURFACES), help="floor surface of Table I (default hard)")
    parser.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                        help="set any parameter (SI units), e.g. --set phi_x=0.1 --set r_turn=2")


def parse_assignments(items) -> dict:
    changes = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE, e.g. --set phi_x=0.1")
        try:
            changes[name.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--set {item!r}: {value!r} is not a number (SI units, no unit text)") from None
    return changes


def design_from_args(args) -> Parameters:
    params = Parameters.from_toml(args.config) if args.config else Parameters()
    if args.surface:
        params = params.on(args.surface)
    return params.with_(**parse_assignments(args.set))


def jsonable(value):
    """Floats for JSON; refuses NaN (nothing writes NaN into a result)."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if value is None or isinstance(value, (str, bool)):
        return value
    value = float(value)
    if not math.isfinite(value):
        raise ValueError("refusing to print a non-finite number as JSON")
    return value


def dumps(obj) -> str:
    return json.dumps(jsonable(obj))
