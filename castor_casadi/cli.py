"""`castor-casadi`: a thin command line over the library API (one module per subcommand).

Only the invoked command's module is imported (``castor-casadi --help`` needs neither numpy nor CasADi).
Errors of the user or the operating system end in one line ``castor-casadi CMD: error: ...`` and exit
status 2 (``--traceback`` shows the full traceback instead, for bug reports); Ctrl-C ends any command
with exit status 130 and one line ``castor-casadi CMD: interrupted``, having written nothing. A command's
files appear together when it ends (one `castor_casadi.transaction.transaction`); a Ctrl-C during that
short commit lets it complete first (``interrupted (after its files were written: all of them are new)``).
"""
from __future__ import annotations

import argparse
import importlib
import os
import re
import sys

from . import interrupts
from .commands import HELP
from .transaction import transaction       # a command's files: all at its end, or none

#: subcommand modules in castor_casadi/commands/
COMMANDS = list(HELP)
EXIT_ERROR, EXIT_INTERRUPTED = 2, 130


class _VersionAction(argparse.Action):
    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from .provenance import version_text
        print(version_text())
        parser.exit()


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors as one line ``PROG: error: MESSAGE`` (no usage), exit status 2."""

    def error(self, message):
        m = re.match(r"argument ([^:]+): (.*)\Z", message, re.S)
        if m and any(m.group(2).startswith(o) for o in m.group(1).split("/")):
            message = m.group(2)                     # the message names the option already
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s own options are defined (its module is imported), each checked up
    front (`castor_casadi.commands.checked.harden`), the other commands appear in the help with their
    one-line description."""
    parser = OneLineParser(prog="castor-casadi", description=__doc__.split("\n")[0].split(":", 1)[1].strip())
    parser.add_argument("--version", action=_VersionAction,
                        help="print the package version, git commit, model hash and CasADi version")
    parser.add_argument("--traceback", action="store_true",
                        help="show the full traceback of an error (for bug reports; any position)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        if name == command:
            module = importlib.import_module(f".commands.{name}", __package__)
            from .commands.checked import harden
            harden(module.add_parser(sub), name).set_defaults(
                run=module.run, exit_without_finalising=getattr(module, "EXIT_WITHOUT_FINALISING", False))
        else:
            sub.add_parser(name, help=HELP[name], add_help=False)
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


def os_error_text(exc: OSError) -> str:
    """``PATH: reason`` of an operating-system error (both paths of a rename). The files the package
    writes are named by castor_casadi.io; a full disk or a file too large without a path is a print to
    standard output (its file named where the system tells)."""
    import errno
    reason = exc.strerror or str(exc)
    if exc.filename is None and exc.errno in (errno.ENOSPC, errno.EFBIG, getattr(errno, "EDQUOT", -1)):
        try:
            where = os.readlink("/proc/self/fd/1")
        except OSError:
            return f"standard output: {reason}"
        return f"standard output ({where}): {reason}"
    if exc.filename is None:
        return reason
    path = os.fsdecode(exc.filename) if isinstance(exc.filename, (bytes, os.PathLike)) else str(exc.filename)
    if exc.filename2 is not None:
        path += f" -> {exc.filename2}"
    return f"{path}: {reason}"


def one_line(text: str) -> str:
    """An error's message as one line. CasADi's own errors span several lines, each with a C++ source
    location (``Error in Function::call for 'F' [Plugin] at`` a file and line, ...); they become
    ``CasADi's F [Plugin] failed: <the last line, without its source location>``."""
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    if len(lines) <= 1:
        return lines[0] if lines else text
    m = re.match(r"Error in Function::call for '([^']+)' \[(\w+)\]", lines[0])
    last = re.sub(r"^\S*\.(?:cpp|hpp|h|c):\d+:\s*", "", lines[-1])
    if m:
        return f"CasADi's {m.group(1)} [{m.group(2)}] failed: {last}"
    return " ".join(lines)


def main(argv=None) -> int:
    """The command line's exit status. As the program (``argv`` None: ``castor-casadi`` or ``python -m
    castor_casadi``), a command whose module sets ``EXIT_WITHOUT_FINALISING`` ends the process itself
    once it succeeded, and any command once interrupted (`end_process`)."""
    program = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    traceback = "--traceback" in argv
    argv = [a for a in argv if a != "--traceback"]
    command = next((a for a in argv if not a.startswith("-")), None)
    prefix = f"castor-casadi {command}" if command in HELP else "castor-casadi"
    from . import provenance

    finish = []

    def run():
        args = build_parser(command if command in HELP else None).parse_args(_join_negative_values(argv))
        if command in HELP:
            from .commands.checked import raise_refused
            raise_refused(args)                          # a value an option's check refused: exit 2
        finish.append(getattr(args, "exit_without_finalising", False))
        return args.run(args)
    with provenance.command(["castor-casadi"] + argv):        # recorded by the outputs of this command only
        status = guarded(prefix, run, traceback)
    # an interrupted command ends so too: a Ctrl-C that fell into an import (of CasADi) can leave the
    # interpreter to kill itself with SIGINT while it finalises, exit status -2 instead of 130
    # (tests/test_cli_edges.py, the start-up case; the writers and the figure pool cleaned up already)
    if program and ((status == 0 and any(finish)) or status == EXIT_INTERRUPTED):
        end_process(status)
    return status


def end_process(status: int) -> None:
    """Flush stdout and stderr and end the process with ``status`` at once (``os._exit``), skipping the
    interpreter's finalisation: freeing every module's objects and running the C++ destructors of CasADi
    and numpy costs about 20 ms of CPU in every process and writes nothing. Only for commands whose
    outputs are closed files and flushed streams when they return, that leave no thread or child process
    behind and register no exit handler (``steady``). Returns (and the interpreter ends normally) when
    flushing fails, e.g. on a closed pipe."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        return
    os._exit(status)


def guarded(prefix: str, run, traceback: bool = False) -> int:
    """``run()``'s exit status, with the errors and Ctrl-C of the command line: one line
    ``PREFIX: error: ...`` and status 2, or ``PREFIX: interrupted`` and status 130 (``traceback``:
    the full traceback of an error instead)."""
    with interrupts.handling():
        try:
            with transaction():
                status = run()
            interrupts.check()
            return status
        except interrupts.CommittedInterrupt:
            return _interrupted(prefix, traceback, " (after its files were written: all of them are new)")
        except KeyboardInterrupt:
            return _interrupted(prefix, traceback)
        except BrokenPipeError:                  # e.g. `castor-casadi optimise | head`: stop quietly
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 1
        except Exception as exc:
            if interrupts.requested():           # CasADi turned the KeyboardInterrupt into an error
                return _interrupted(prefix, traceback)
            if traceback or not isinstance(exc, (OSError, ValueError, RuntimeError)):
                raise                            # a bug: the traceback is for its report
            text = os_error_text(exc) if isinstance(exc, OSError) else one_line(str(exc))
            print(f"{prefix}: error: {text}", file=sys.stderr)
            return EXIT_ERROR


def _interrupted(prefix: str, traceback: bool, detail: str = "") -> int:
    if traceback:
        import traceback as tb
        tb.print_exc()
    print(f"{prefix}: interrupted{detail}", file=sys.stderr)
    return EXIT_INTERRUPTED
