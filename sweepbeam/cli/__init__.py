"""The ``sweepbeam`` command: one subcommand per job, each defined next to what it runs."""
import argparse

from . import _boundary, _plot, _simulate, _sweep

# Each module adds its subcommand with ``add_parser(subparsers)`` and sets ``func``.
COMMANDS = [_simulate, _sweep, _plot, _boundary]


def build_parser():
    parser = argparse.ArgumentParser(
        prog="sweepbeam",
        description="Flexible beams on a spinning base: simulate one scene, sweep grids of scenes. "
                    "All quantities are SI: m, kg/m, Pa, m^2, m^4, rad/s, s.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.add_parser(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args) or 0
    except ValueError as err:  # bad input found at the edge: a message, not a traceback
        parser.exit(2, f"sweepbeam {args.command}: error: {err}\n")

