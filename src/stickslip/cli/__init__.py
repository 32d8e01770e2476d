"""The ``stickslip`` command line.

Each sub-command lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``handler`` (a function of the parsed arguments returning an exit
code). User mistakes (:class:`~stickslip.errors.StickslipError`) become one line on stderr and exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import sys

from ..errors import StickslipError
from .options import sweep_backend

# Modules of this package that are helpers, not sub-commands.
_NOT_COMMANDS = {"common", "options"}


def _command_modules():
    """Every module of this package that defines ``register`` (sorted by name)."""
    names = sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name not in _NOT_COMMANDS)
    modules = (importlib.import_module(f"{__name__}.{name}") for name in names)
    return [module for module in modules if hasattr(module, "register")]


# A negative value, with or without a unit: "-50V", "-5N/m", "-1", "-.5mm" (not an option).
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for every other user mistake
        self.exit(2, f"stickslip: error: {message}\n")

    def _parse_optional(self, arg_string):
        # argparse takes "-50V" for an unknown option (it knows only bare negative numbers), so
        # `--voltage -50V` would need `--voltage=-50V`: no option of stickslip starts with a digit.
        if _NEGATIVE_VALUE.match(arg_string):
            return None
        return super()._parse_optional(arg_string)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="stickslip",
        description="Simulate, characterise and design piezoelectric inertia (stick-slip) motors.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"stickslip {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    subparsers.required = True
    for module in _command_modules():
        module.register(subparsers)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with sweep_backend(args):  # --scheduler: the command's sweeps run on a Dask cluster
            return int(args.handler(args) or 0)
    except StickslipError as error:
        print(f"stickslip: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("stickslip: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`stickslip ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
