"""Errors that the command line reports as one line with exit status 2 (bad input, not a bug)."""


class UsageError(Exception):
    """A user error (missing file, bad spec, unknown algo or env).

    The message names what is wrong and what is allowed.
    """
