"""A closed standard output (`uwarm-manip evaluate ... | head -1`) is not an error."""
import os
import sys


def stdout_closed() -> int:
    """After a BrokenPipeError on stdout: point stdout at /dev/null, so that the interpreter's
    final flush does not raise a second one. Returns the exit code to use (0)."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0
