"""Errors that the command line reports as one line with exit status 2 (bad input, not a bug), and the
argument parser of every subcommand, whose errors are such errors."""

from __future__ import annotations

import argparse


class UsageError(Exception):
    """A user error (missing file, bad spec, unknown algo or env).

    The message names what is wrong and what is allowed.
    """


class UsageParser(argparse.ArgumentParser):
    """argparse whose errors are :class:`UsageError` (one line, exit 2, no traceback): the parser of
    ``compare``, ``report`` and ``reproduce``."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise :class:`UsageError` instead of printing the usage and exiting.

        :param message: argparse's message (names the argument and what is allowed)
        """
        raise UsageError(message)
