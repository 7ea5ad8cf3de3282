"""How warnings about description files travel: a `warn(message)` callable.

Every loader of arm descriptions (URDF reader, chain builder, plausibility checks) takes
`warn`, a callable given one line of text (`file: path: problem`). The command line passes one
that prints `uwarm-manip <command>: warning: <line>` to stderr, the node one that logs with
`get_logger().warning`; library callers get Python warnings (`DescriptionWarning`) by default,
which they can filter, record or turn into errors with the `warnings` module. A warning is
never raised instead of an error: loaders go on checking after a warning.
"""
import warnings
from collections.abc import Callable
from typing import TypeAlias

# A receiver of warning lines (`file: path: problem`).
Warn: TypeAlias = Callable[[str], None]


class DescriptionWarning(UserWarning):
    """Something in an arm description that is skipped or implausible, but not an error."""


def python_warning(message: str) -> None:
    """The default `warn`: a Python `DescriptionWarning` (shown once per message by default)."""
    warnings.warn(message, DescriptionWarning, stacklevel=3)


def resolve_warn(warn: Warn | None) -> Warn:
    """`warn`, or the default when None."""
    return python_warning if warn is None else warn


__all__ = ['DescriptionWarning', 'Warn', 'python_warning', 'resolve_warn']
