"""The ``sweepbeam`` command: one subcommand per job, each defined next to what it runs."""
import argparse
import sys

from . import cli_plot, cli_simulate, cli_sweep

# Each module adds its subcommand with ``add_parser(subparsers)`` and sets ``func``.
COMMANDS = [cli_simulate, cli_sweep, cli_plot]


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


if __name__ == "__main__":
    sys.exit(main())
