"""What the subcommands share: the help layout and the options that bound the work."""
import argparse

from .._validation import DEFAULT_MAX_STEPS


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows "(default: X)" only where the help does not already say what the default is, and
    not for a None or False default (an option that is off, or whose default is explained)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "default" in text:
            return text
        return super()._get_help_string(action)


def max_steps(value):
    """--max-steps: a count such as 5e10 or 50000000000."""
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of steps; got {value!r}")
    if not number.is_integer() or number < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of steps >= 1; got {value!r}")
    return int(number)


def add_max_steps(parser, what):
    parser.add_argument(
        "--max-steps", type=max_steps, default=None, metavar="N",
        help=f"refuse {what} of more integration steps than N (default {DEFAULT_MAX_STEPS:.0e}, "
             f"hours of computing: a typo in t_end, dt or L costs a message, not days); raise "
             f"it if you mean it")
