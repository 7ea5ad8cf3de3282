"""What the monitor knows of its inputs between ticks (no rclpy: message objects are only read).

JointStates are validated and turned into samples as the bag tools do (`inputs.joint_states`):
joints matched by their JointState names, values within the input limits (`InputLimits`, from
the parameters), a finite-difference velocity where a message has none, the arm folded again
when a locked joint's value changes; rejected messages are counted per reason. The water
current comes from the `water_current` topic when one arrived (else the parameter). Ticks that
failed are counted with their last error. Times: `received_s` on the clock staleness is judged
by (`clock`, the node's: time.monotonic(), or ROS time while the node follows /clock),
`received_ns` on the system clock (latency), stamps as the messages carry them.
"""
import time
from dataclasses import dataclass

import numpy as np

from ..inputs.joint_states import (DEFAULT_LIMITS, REJECT_REASONS,
                                   JointStateError, LockedJointReader, VelocityEstimator,
                                   joint_state_to_sample, shorten)
from .messages import MonitorStatus


@dataclass
class Sample:
    """The latest accepted JointState as a model state: q, qd (rad | m, rad/s | m/s), its
    stamp (builtin_interfaces/Time), arrival at this process (system time, ns) and when it was
    taken (the state's clock, s)."""
    q: np.ndarray
    qd: np.ndarray
    stamp: object
    received_ns: int
    received_s: float


class MonitorState:
    """Input bookkeeping of one monitor for `arm` (None until the node has one: JointStates
    are then counted in `ignored` and `waiting_for` says what the node waits for).
    `warn(text)` reports a rejected input (the node logs it, throttled). `limits` (InputLimits)
    are the plausibility limits in force. `dirty` is set by every new input and by `touch()`
    (new settings), cleared by `take()`. Subscriptions that saw a publisher with incompatible
    QoS are counted per topic (`incompatible_qos`). `clock()`: the time in s that staleness is
    judged by."""

    def __init__(self, arm, warn, limits=DEFAULT_LIMITS, clock=time.monotonic):
        self.limits = limits
        self._warn = warn
        self._clock = clock
        self.waiting_for = ''
        self.ignored = 0
        self.incompatible_qos = {}          # topic -> publishers that offered incompatible QoS
        self.last_incompatible_qos = ''
        self.set_arm(arm)
        self.current_from_topic = None     # m/s, base frame; overrides the parameter
        self.received = 0
        self.rejected = {reason: 0 for reason in REJECT_REASONS}
        self.last_rejection = ''
        self.velocity_source = 'message'
        self.rejected_current = 0
        self.tick_errors = 0
        self.last_tick_error = ''
        self._started = clock()

    def set_arm(self, arm):
        """Evaluate `arm` from now on (a new robot_description): the velocity estimate and the
        latest sample start again; the counts go on."""
        self.arm = arm
        self.latest = None
        self.dirty = True
        if arm is None:
            return
        self.waiting_for = ''
        self._velocity = VelocityEstimator(arm.dof)
        # Locked joints (a gripper's jaw) the JointState may carry: the arm is folded again only
        # when one of their values changes (Arm.with_locked, cached by value).
        self._locked = LockedJointReader(arm.locked) if arm.locked else None

    def take_incompatible_qos(self, topic, policy, count):
        """`count` more publishers of `topic` offer a QoS this subscription cannot match (the
        last incompatible policy: `policy`); True the first time for `topic` (log it once)."""
        first = topic not in self.incompatible_qos
        self.incompatible_qos[topic] = self.incompatible_qos.get(topic, 0) + count
        self.last_incompatible_qos = f'{topic}: {policy}'
        return first

    def take_joint_state(self, msg, received_ns):
        """One JointState (received_ns: its arrival, system time ns)."""
        received_s = self._clock()
        if self.arm is None:
            self.ignored += 1
            return
        limits = self.limits
        try:
            q, qd, stamp_s = joint_state_to_sample(msg, self.arm.joint_state_names, limits)
            qd, source = self._velocity.update(q, qd, stamp_s, limits.joint_speed)
        except JointStateError as exc:
            self.rejected[exc.reason] += 1
            self.last_rejection = str(exc)          # at most ERROR_CHARS long
            self._warn(f'rejected JointState ({sum(self.rejected.values())} so far): {exc}')
            return
        if self._locked is not None:
            values = self._locked.update(msg)
            if values is not None:
                self.arm = self.arm.with_locked(values)
        self.velocity_source = source
        self.received += 1
        self.latest = Sample(q, qd, msg.header.stamp, received_ns, received_s)
        self.dirty = True

    def take_current(self, msg):
        """One geometry_msgs/Vector3Stamped water current (m/s, in the arm's base frame)."""
        vector = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
        frame = msg.header.frame_id
        problem = self.limits.check_current(vector, 'vector')
        if problem is None and frame and self.arm is not None and frame != self.arm.base_frame:
            problem = (f'header.frame_id {shorten(frame, 60)!r} is not the arm base frame '
                       f'{self.arm.base_frame!r} (no tf lookup is done)')
        if problem:
            self.rejected_current += 1
            self._warn(f'rejected water_current: {problem}')
            return
        self.current_from_topic = vector
        self.dirty = True

    def tick_failed(self, exc):
        """Count a tick that raised `exc`; its text (cut to ERROR_CHARS characters) is kept."""
        self.tick_errors += 1
        self.last_tick_error = shorten(f'{type(exc).__name__}: {exc}')

    def fresh(self, now, stale_timeout_s):
        """The latest sample, or None when there is none taken within `stale_timeout_s` of
        `now` (the state's clock, s)."""
        sample = self.latest
        if sample is None or now - sample.received_s > stale_timeout_s:
            return None
        return sample

    def touch(self):
        self.dirty = True

    def take(self):
        """True once per new input (or new settings) since the last call."""
        dirty, self.dirty = self.dirty, False
        return dirty

    def water_current(self, parameter):
        """The water current in use (m/s, base frame): the topic's if any, else `parameter`."""
        return self.current_from_topic if self.current_from_topic is not None else parameter

    def status(self, now):
        """The MonitorStatus reported in the diagnostics (now: the state's clock, s)."""
        last = self.latest.received_s if self.latest is not None else self._started
        return MonitorStatus(received=self.received, rejected=dict(self.rejected),
                             last_rejection=self.last_rejection,
                             velocity_source=self.velocity_source,
                             current_source='parameter' if self.current_from_topic is None
                             else 'topic',
                             rejected_current=self.rejected_current, age_s=now - last,
                             tick_errors=self.tick_errors,
                             last_tick_error=self.last_tick_error,
                             waiting_for=self.waiting_for, ignored=self.ignored,
                             incompatible_qos=sum(self.incompatible_qos.values()),
                             last_incompatible_qos=self.last_incompatible_qos)
