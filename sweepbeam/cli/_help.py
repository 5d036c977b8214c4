"""The help layout the subcommands share (their run options' flags come from
sweepbeam/_options.py)."""
import argparse


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows "(default: X)" only where the help does not already say what the default is, and
    not for a None or False default (an option that is off, or whose default is explained)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "default" in text:
            return text
        return super()._get_help_string(action)
