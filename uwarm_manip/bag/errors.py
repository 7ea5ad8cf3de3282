"""Errors of the bag tools: one base class, a subclass per failure family. Each is reported as
one line naming the bag, topic, option or output (exit code 2 on the command line)."""


class BagError(Exception):
    """Bad input or output of a bag tool."""


class BagReadError(BagError):
    """The bag cannot be read: missing, not a bag, damaged or truncated."""


class BagContentError(BagError):
    """The bag reads but holds nothing usable: a topic absent, of another type or empty, no
    JointState the node would accept, joints that are not the arm's, no node output."""


class BagOutputError(BagError):
    """An output that cannot be written where it was asked for."""


class BagOptionError(BagError):
    """A tool option out of its range (--every, --jobs, --rate, --tol)."""
