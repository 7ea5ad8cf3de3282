"""Errors of the ROS layer: one base class, a subclass per failure family (one line each)."""


class RosError(ValueError):
    """A problem of the monitor's ROS configuration."""


class ParameterError(RosError):
    """A node parameter (or a combination of them) that cannot be used: `<name>: <problem>`."""


class RosArgumentError(RosError):
    """A command-line argument of the node that is not a ROS argument, or that rcl cannot parse
    (a params file, a parameter override): names the argument or the file."""
