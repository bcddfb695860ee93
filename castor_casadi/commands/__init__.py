"""Subcommands of `castor-casadi`; each module has ``add_parser(subparsers)`` and ``run(args)``."""
