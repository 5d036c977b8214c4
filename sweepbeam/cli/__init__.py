"""The ``sweepbeam`` command: one subcommand per job, each defined next to what it runs."""
import argparse
import sys
import warnings

from . import _boundary, _plot, _simulate, _sweep
from .._version import __version__

# Each module adds its subcommand with ``add_parser(subparsers)`` and sets ``func``.
COMMANDS = [_simulate, _sweep, _plot, _boundary]


def build_parser():
    parser = argparse.ArgumentParser(
        prog="sweepbeam",
        description="Flexible beams on a spinning base: simulate one scene, sweep grids of scenes. "
                    "All quantities are SI: m, kg/m, Pa, m^2, m^4, rad/s, s.")
    parser.add_argument("--version", action="version", version=f"sweepbeam {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.add_parser(sub)
    return parser


def _warning_line(command):
    """Warnings as one line naming the command, not the source line that raised them."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"sweepbeam {command}: warning: {message}", file=file or sys.stderr, flush=True)
    return show


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    shown = warnings.showwarning
    warnings.showwarning = _warning_line(args.command)
    try:
        return args.func(args) or 0
    # Bad input found at the edge (a wrong value, or a wrong type: _validation's
    # ParameterTypeError is both): a message and exit 2, not a traceback.
    except (ValueError, TypeError) as err:
        parser.exit(2, f"sweepbeam {args.command}: error: {err}\n")
    finally:
        warnings.showwarning = shown
