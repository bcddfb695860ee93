"""Options shared by the subcommands: --config, --chair, --surface, --set NAME=VALUE."""
from __future__ import annotations

import argparse
import json
import math

from ..limits import check_changes, check_model, number
from ..limits import parse_curvatures, split_assignment  # noqa: F401 (the commands' parsers)
from ..parameters import SURFACES, ParameterError, Parameters


def add_design_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", metavar="FILE.toml", help="design file (see `castor-casadi params`)")
    parser.add_argument("--surface", choices=sorted(SURFACES), help="floor surface of Table I (default hard)")
    parser.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                        help="set any parameter (SI units), e.g. --set phi_x=0.1 --set r_turn=2")


def parse_assignments(items) -> dict:
    """``--set NAME=VALUE`` items as {NAME: float}; VALUE in ASCII digits (`limits.number`: ``١`` is not 1)."""
    changes = {}
    for item in items:
        name, value = split_assignment(item, "--set", "NAME=VALUE", "phi_x=0.1")
        if not name:
            raise ParameterError(f"--set {item!r}: no NAME; expected NAME=VALUE, e.g. --set phi_x=0.1")
        try:
            changes[name] = number(value, f"--set {item!r}:")
        except ParameterError:
            raise ParameterError(f"--set {item!r}: {value!r} is not a number (SI units, no unit text, ASCII "
                                 "digits)") from None
    return changes


def design_from_args(args) -> Parameters:
    params = Parameters.from_toml(args.config) if args.config else Parameters()
    if args.surface:
        params = params.on(args.surface)
    return check_model(params.with_(**check_changes(params, parse_assignments(args.set))))


#: the floor's parameters (rad): a chair's, not the thesis Parameters' (the thesis's floor is level)
FLOOR_NAMES = ("grade", "cross_slope")


def floor_given(args) -> bool:
    """Whether --set or the --config file gives the floor a grade or cross-slope (then the command runs
    the chair of the design, castor_casadi.chair, whose floor may be inclined)."""
    if any(name in FLOOR_NAMES for name in parse_assignments(args.set)):
        return True
    if getattr(args, "config", None):
        from ..limits import read_toml
        try:
            data = read_toml(args.config)           # bounded: no FIFO, device or oversized file is read
        except (OSError, ValueError):
            return False                            # the reader's own message follows
        env = data.get("environment")
        return any(k in data or (isinstance(env, dict) and k in env) for k in FLOOR_NAMES)
    return False


def uses_chair(args) -> bool:
    """Whether a command runs a chair (--chair, or an inclined floor) rather than the thesis Parameters."""
    return bool(getattr(args, "chair", None)) or floor_given(args)


def add_chair_option(parser: argparse.ArgumentParser) -> None:
    """--chair NAME|FILE.toml: a built-in chair or a chair file (docs/chairs.md)."""
    from ..chair import BUILTINS
    parser.add_argument("--chair", metavar="NAME|FILE.toml",
                        help=f"the chair: a built-in ({', '.join(BUILTINS)}; default thesis) or a chair file "
                             "(docs/chairs.md); --set takes NAME.PARAM, e.g. --set f1.phi_x=0.1")


def chair_from_args(args, then=None):
    """The chair of --chair (default: the thesis's, or the design file of --config as the thesis-shaped
    chair) on --surface with --set applied, within the model's range (`limits.check_model`). A refused
    chair, file or name raises ChairError (a ValueError: the CLI's one-line error, exit status 2). ``then``
    (chair -> chair, e.g. realistic castor masses) is applied after the --set of every parameter but the
    castors' compliances (C_alpha, sigma_r, k_lat, c_lat, a_fc), which come last, so that they find the
    masses they need and override ``then``'s."""
    from ..chair import Chair, ChairError, builtin, load_chair
    if args.chair and args.config:
        raise ChairError(f"--chair {args.chair} and --config {args.config}: give one (--chair also reads "
                         "design files)")
    if args.chair:
        chair = load_chair(args.chair)
    elif args.config:
        chair = Chair.from_toml(args.config)
    else:
        chair = builtin("thesis")
    if args.surface:
        chair = chair.on(args.surface)
    changes = check_changes(chair, parse_assignments(args.set))
    if then is None:
        return check_model(chair.with_(**changes))
    from ..chair.chair import COMPLIANCE_ENTRIES
    late = {k: v for k, v in changes.items() if k.rpartition(".")[2] in COMPLIANCE_ENTRIES}
    chair = then(chair.with_(**{k: v for k, v in changes.items() if k not in late}))
    return check_model(chair.with_(**late))


def design_of_args(args):
    """The design the options name: with --chair or an inclined floor the Chair (`chair_from_args`,
    `uses_chair`), else the thesis Parameters of --config, --surface and --set (`design_from_args`).
    Either goes to the library as it is (the library routes it: castor_casadi.steady.target, simulation,
    static)."""
    return chair_from_args(args) if uses_chair(args) else design_from_args(args)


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
    """One JSON object; a mapping gets the key ``provenance`` (castor_casadi.provenance.info) last."""
    from .. import provenance
    if isinstance(obj, dict):
        obj = obj | {"provenance": provenance.info()}
    return json.dumps(jsonable(obj))
