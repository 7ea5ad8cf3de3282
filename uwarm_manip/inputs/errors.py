"""Errors of the inputs layer: one base class, a subclass per failure family. Each is one line
naming the message field and what is wrong, at most ERROR_CHARS long where it names joints
(the node puts the text into diagnostics)."""
from typing import Literal

ERROR_CHARS = 200          # a rejection's text is cut to this length (it goes into diagnostics)


def shorten(text: str, limit: int = ERROR_CHARS) -> str:
    """`text` cut to `limit` characters (the cut marked with ...)."""
    return text if len(text) <= limit else text[:limit - 3] + '...'


# Why a JointState was refused (joint_states.REJECT_REASONS, in this order: the node counts
# rejections per reason).
RejectReason = Literal['no_names', 'too_many_names', 'duplicate_names', 'length_mismatch',
                       'missing_joint', 'non_finite', 'implausible']


class InputError(ValueError):
    """A sensor message the monitor cannot use (refused at the door, counted, never fatal)."""


class JointStateError(InputError):
    """A JointState that cannot be used: `field` is the message field (name, position, velocity,
    effort), `problem` what is wrong, `reason` one of joint_states.REJECT_REASONS. The text is
    at most ERROR_CHARS long."""

    def __init__(self, field: str, problem: str, reason: RejectReason) -> None:
        super().__init__(shorten(f'JointState.{field}: {problem}', ERROR_CHARS))
        self.field = field
        self.problem = problem
        self.reason = reason


class VehicleInputError(InputError):
    """An Imu or Odometry sample refused at the door: not finite, a zero quaternion, beyond the
    plausibility limits or stamped far ahead of the clock (`Imu.angular_velocity: ...`)."""
