"""What the monitor knows of its inputs between ticks (no rclpy: message objects are only read).

JointStates are validated and turned into samples as the bag tools do (`inputs.joint_states`):
joints matched by their JointState names, values within the input limits (`InputLimits`, from
the parameters), a finite-difference velocity where a message has none, the arm folded again
when a locked joint's value changes; rejected messages are counted per reason. The water
current comes from the `water_current` topic when one arrived (else the parameter). Ticks that
failed are counted with their last error. The vehicle's IMU and odometry messages (when their
topics are configured) are read as the bag tools read them (`inputs.vehicle`), wait in stamp
order until a JointState stamped at or after them is evaluated, and feed a `VehicleTimeline`:
each evaluated JointState gets the vehicle's state at its own stamp, never a later sample's
(`vehicle_at`). Refused vehicle messages (non-finite fields, a zero quaternion, a frame with no
known mount) are counted per input. Times: `received_s` on the clock staleness is judged
by (`clock`, the node's: time.monotonic(), or ROS time while the node follows /clock),
`received_ns` on the system clock (latency), stamps as the messages carry them.
"""
import heapq
import time
from dataclasses import dataclass

import numpy as np

from ..inputs.joint_states import (DEFAULT_LIMITS, REJECT_REASONS,
                                   JointStateError, LockedJointReader, VelocityEstimator,
                                   shorten, time_to_seconds)
from ..inputs.vehicle import (Mounts, OdometrySample, VehicleMotion, VehicleTimeline,
                              imu_sample, odometry_sample)
from ..model._core import INPUT_BOUNDS
from .decoding import VEHICLE_READERS, RawJointStates, Stamp, current_vector
from .messages import MonitorStatus
from .parameters import VEHICLE_KINDS, VehicleSettings

# Vehicle messages waiting for a JointState stamped at or after them: beyond this many (no
# JointState for ~10 s of a 200 Hz IMU, or its clock far behind the vehicle's) the oldest is
# dropped and counted as refused, so that memory stays bounded.
MAX_PENDING_VEHICLE = 2000
MESSAGE_READERS = {'imu': imu_sample, 'odometry': odometry_sample}


@dataclass
class Sample:
    """The latest accepted JointState as a model state: q, qd (rad | m, rad/s | m/s), its
    stamp (sec, nanosec: a decoding.Stamp), arrival at this process (system time, ns) and when
    it was taken (the state's clock, s)."""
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
        self.vehicle_settings = VehicleSettings()
        self.vehicle_received = {kind: 0 for kind in VEHICLE_KINDS}
        self.vehicle_refused = {kind: 0 for kind in VEHICLE_KINDS}
        self.last_vehicle_rejection = ''
        self.set_arm(arm)
        self.current_from_topic = None     # m/s, base frame; overrides the parameter
        self.received = 0
        self.rejected = {reason: 0 for reason in REJECT_REASONS}
        self.last_rejection = ''
        self.velocity_source = 'message'
        self.rejected_current = 0
        self.tick_errors = 0
        self.last_tick_error = ''
        self.descriptions_refused = 0
        self.last_description_error = ''
        self._started = clock()

    def set_arm(self, arm):
        """Evaluate `arm` from now on (a new robot_description): the velocity estimate, the
        vehicle's motion and the latest sample start again; the counts go on."""
        self.arm = arm
        self.latest = None
        self.dirty = True
        self._decoder = None                # RawJointStates of this arm and the limits
        self._make_timeline()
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

    def take_joint_state(self, data, received_ns):
        """One serialized JointState (CDR bytes, decoded and checked by ros.decoding;
        received_ns: its arrival, system time ns). Bytes that are no JointState raise
        DamagedMessage (the tick loop counts and logs it)."""
        received_s = self._clock()
        if self.arm is None:
            self.ignored += 1
            return
        limits = self.limits
        decoder = self._decoder
        if decoder is None or decoder.limits is not limits:
            decoder = self._decoder = RawJointStates(self.arm.joint_state_names,
                                                     self.arm.locked, limits)
        try:
            sec, nanosec, q, qd, carried = decoder.decode(data)
            qd, source = self._velocity.update(q, qd, sec + nanosec * 1e-9, limits.joint_speed)
        except JointStateError as exc:
            self.rejected[exc.reason] += 1
            self.last_rejection = str(exc)          # at most ERROR_CHARS long
            self._warn(f'rejected JointState ({sum(self.rejected.values())} so far): {exc}')
            return
        if self._locked is not None:
            values = self._locked.update_carried(carried)
            if values is not None:
                self.arm = self.arm.with_locked(values)
        self.velocity_source = source
        self.received += 1
        self.latest = Sample(q, qd, Stamp(sec, nanosec), received_ns, received_s)
        self.dirty = True

    def take_current(self, data):
        """One serialized geometry_msgs/Vector3Stamped water current (m/s, in the arm's base
        frame)."""
        try:
            frame, vector = current_vector(data)
        except ValueError as exc:
            frame, vector, problem = '', None, str(exc)
        else:
            vector = np.array(vector)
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

    # ------------------------------------------------------------ the vehicle

    def set_vehicle(self, settings):
        """Use `settings` (a VehicleSettings) for the vehicle inputs: when they changed, the
        vehicle's motion is estimated afresh (filters and held samples start again)."""
        if settings != self.vehicle_settings:
            self.vehicle_settings = settings
            self._make_timeline()

    def _make_timeline(self):
        settings = self.vehicle_settings
        self._pending = []                  # heap of (stamp s, arrival order, sample)
        self.vehicle_state = None           # the VehicleState of the last evaluated sample
        self._order = 0
        self._timeline_rejected = 0
        self._timeline_restarts = 0
        if self.arm is None or not settings.used:
            self._timeline = None
            return
        motion = VehicleMotion(self.arm.gravity, cutoff_hz=settings.cutoff_hz,
                               timeout_s=dict(settings.timeout_s), expect=settings.used,
                               limits=settings.limits, bounds=INPUT_BOUNDS)
        self._timeline = VehicleTimeline(motion, Mounts(self.arm, settings.mount('imu'),
                                                        settings.mount('odometry')))

    def take_vehicle(self, kind, data, now_s=None):
        """One sensor_msgs/Imu (`kind` 'imu') or nav_msgs/Odometry ('odometry'), serialized
        (the node's raw subscriptions) or as a message object (the same checks,
        inputs.vehicle's readers), received at `now_s` (s, the node's ROS clock, the stamps'
        time base; None: unknown)."""
        if self._timeline is None:
            return
        limits = self.vehicle_settings.limits
        try:
            if isinstance(data, (bytes, bytearray, memoryview)):
                stamp_s, sample = VEHICLE_READERS[kind](data, limits, now_s)
            else:
                stamp_s = time_to_seconds(data.header.stamp)
                sample = MESSAGE_READERS[kind](data, limits, now_s)
        except ValueError as exc:
            self._refuse_vehicle(kind, str(exc))
            return
        self.vehicle_received[kind] += 1
        heapq.heappush(self._pending, (stamp_s, self._order, sample))
        self._order += 1
        if len(self._pending) > MAX_PENDING_VEHICLE:
            stamp, _, old = heapq.heappop(self._pending)
            self._refuse_vehicle(_kind_of(old), f'stamped {stamp:.9f} s: no JointState stamped '
                                 f'at or after it in {MAX_PENDING_VEHICLE} vehicle messages '
                                 f'(are the clocks apart?)')

    def _refuse_vehicle(self, kind, problem):
        self.vehicle_refused[kind] += 1
        self.last_vehicle_rejection = shorten(f'{kind}: {problem}')
        self._warn(f'rejected {kind} message ({self.vehicle_refused[kind]} so far): {problem}')

    def vehicle_at(self, stamp):
        """{gravity, base_twist, base_accel} (arm base frame) at `stamp` (builtin Time of the
        JointState) for `evaluate`; {} when no vehicle input is configured."""
        if self._timeline is None:
            return {}
        seconds = time_to_seconds(stamp)
        while self._pending and self._pending[0][0] <= seconds:
            due, _, sample = heapq.heappop(self._pending)
            self._timeline.add(due, sample)
        state = self.vehicle_state = self._timeline.state(seconds)
        rejected = sum(self._timeline.rejected.values())
        if rejected > self._timeline_rejected:          # a frame with no known mount
            self._timeline_rejected = rejected
            self.last_vehicle_rejection = shorten(self._timeline.problem)
            self._warn(f'rejected vehicle message(s) ({rejected} so far): '
                       f'{self._timeline.problem}')
        motion = self._timeline.motion
        if motion.restarts > self._timeline_restarts:
            self._timeline_restarts = motion.restarts
            self._warn(f'vehicle estimate restarted ({motion.restarts} so far): '
                       f'{motion.last_restart}')
        return {'gravity': state.gravity, 'base_twist': state.base_twist,
                'base_accel': state.base_accel}

    def _vehicle_status(self):
        """MonitorStatus fields of the vehicle inputs."""
        used = self.vehicle_settings.used if self._timeline is not None else ()
        rejected = dict(self.vehicle_refused)
        if self._timeline is not None:
            for kind, count in self._timeline.rejected.items():
                rejected[kind] += count
        missing, stale = [], []
        state = self.vehicle_state
        for kind in (state.missing if state is not None else used):
            accepted = self.vehicle_received[kind] - (self._timeline.rejected[kind]
                                                      if self._timeline is not None else 0)
            (stale if accepted > 0 and state is not None else missing).append(kind)
        return dict(vehicle_inputs=used, vehicle_missing=tuple(missing),
                    vehicle_stale=tuple(stale),
                    vehicle_still=bool(used) and (state is None or state.still),
                    rejected_vehicle=rejected, last_vehicle_rejection=self.last_vehicle_rejection,
                    **_restart_status(self._timeline))

    def tick_failed(self, exc):
        """Count a tick that raised `exc`; its text (cut to ERROR_CHARS characters) is kept."""
        self.tick_errors += 1
        self.last_tick_error = shorten(f'{type(exc).__name__}: {exc}')

    def description_refused(self, problem):
        """Count a robot_description that was not used; `problem` (cut to ERROR_CHARS
        characters) is reported in the diagnostics."""
        self.descriptions_refused += 1
        self.last_description_error = shorten(problem)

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
                             last_incompatible_qos=self.last_incompatible_qos,
                             descriptions_refused=self.descriptions_refused,
                             last_description_error=self.last_description_error,
                             **self._vehicle_status())


def _kind_of(sample):
    return 'odometry' if isinstance(sample, OdometrySample) else 'imu'


def _restart_status(timeline):
    """MonitorStatus fields of the vehicle estimate's restarts (inputs.vehicle.VehicleMotion)."""
    if timeline is None:
        return {}
    return dict(vehicle_restarts=timeline.motion.restarts,
                last_vehicle_restart=shorten(timeline.motion.last_restart))
