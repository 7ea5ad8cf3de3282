"""Errors of the applications (one line each; exit code 2 on the command line)."""


class UsageError(Exception):
    """Bad command-line input: an option, its value, or a file it names."""
