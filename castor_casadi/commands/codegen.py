"""`castor-casadi codegen`: write the model as embeddable C99 (castor_model.c, castor_model.h) with its
build files (CMakeLists.txt + CMake package config, castor_model.pc, Makefile) and example.c; with
``--chair NAME|FILE.toml`` the same kit for that chair, named after it (four_wheel_model.{c,h}, symbols
four_wheel_*, macros FOUR_WHEEL_*)."""
from __future__ import annotations

import importlib

from . import HELP
from .common import add_chair_option


def add_parser(sub):
    p = sub.add_parser("codegen", help=HELP["codegen"])
    add_chair_option(p)
    p.add_argument("--out", default=None,
                   help="output folder (default generated/; with --chair castor_out/NAME_model/)")
    return p


def run(args) -> int:
    # codegen is a top-level package installed beside castor_casadi (pyproject); imported on use only
    generate = importlib.import_module("codegen.generate")
    for path in generate.generate(args.out, args.chair):
        print(f"wrote {path}")
    return 0
