"""What the tick thread knows of its inputs between ticks (no rclpy: message objects are only read).

JointStates are validated and turned into samples as the bag tools do (`inputs.joint_states`):
joints matched by their JointState names, values within the input limits (`InputLimits`, from
the parameters), a finite-difference velocity where a message has none, the arm folded again
when a locked joint's value changes; rejected messages are counted per reason. Ticks that
failed are counted with their last error (the water current and the other low-rate inputs are
the executor's: `configuration`). The vehicle's IMU and odometry messages (when their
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
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..inputs.joint_states import (
    DEFAULT_LIMITS,
    REJECT_REASONS,
    JointStateError,
    LockedJointReader,
    VelocityEstimator,
    shorten,
    time_to_seconds,
)
from ..inputs.vehicle import (
    Mounts,
    OdometrySample,
    VehicleMotion,
    VehicleTimeline,
    imu_sample,
    odometry_sample,
)
from ..model._core import INPUT_BOUNDS
from .decoding import VEHICLE_READERS, RawJointStates, Stamp
from .parameters import VEHICLE_KINDS, VehicleSettings

# Vehicle messages waiting for a JointState stamped at or after them: beyond this many (no
# JointState for ~10 s of a 200 Hz IMU, or its clock far behind the vehicle's) the oldest is
# dropped and counted as refused, so that memory stays bounded.
MAX_PENDING_VEHICLE = 2000
# sensor kind -> the message-object reader (each takes its own message type)
MESSAGE_READERS: dict[str, Callable[..., object]] = {'imu': imu_sample,
                                                   'odometry': odometry_sample}


@dataclass
class Sample:
    """The latest accepted JointState as a model state: q, qd (rad | m, rad/s | m/s) of `arm`
    (the arm it was decoded for, its locked joints folded at the message's values), its stamp
    (sec, nanosec: a decoding.Stamp), arrival at this process (system time, ns) and when it was
    taken (the state's clock, s). Replaced whole, never edited: another thread may read the
    latest one (the plan checks)."""
    q: np.ndarray
    qd: np.ndarray
    stamp: object
    received_ns: int
    received_s: float
    arm: object = None


class TickInputs:
    """The tick thread's inputs, owned by that thread alone: the JointStates and the vehicle's
    IMU and odometry it takes (`ingest_joint_state`, `ingest_vehicle`), the latest sample, the
    vehicle's estimate, and their counts for the diagnostics. What the executor decides comes in
    as a `configuration.Configuration` (`adopt`): the arm (None until the node has one:
    JointStates are then counted in `ignored`), the plausibility limits, the vehicle settings.
    `warn(text)` reports a rejected input (the node logs it, throttled). `clock()`: the time in s
    that staleness is judged by. Other threads may read the fields (each is replaced whole by
    this thread), never write them."""

    def __init__(self, warn, clock=time.monotonic):
        self.limits = DEFAULT_LIMITS
        self._warn = warn
        self._clock = clock
        self._built = None                  # the arm of the configuration adopted (unfolded)
        self._adopted = False
        self.ignored = 0
        self.vehicle_settings = VehicleSettings()
        self.vehicle_received = {kind: 0 for kind in VEHICLE_KINDS}
        self.vehicle_refused = {kind: 0 for kind in VEHICLE_KINDS}
        self.last_vehicle_rejection = ''
        self._set_arm(None)
        self.received = 0
        self.rejected = {reason: 0 for reason in REJECT_REASONS}
        self.last_rejection = ''
        self.velocity_source = 'message'
        self.tick_errors = 0
        self.last_tick_error = ''
        self._started = clock()

    def adopt(self, config):
        """Take the executor's Configuration `config` (a new one: the caller compares): a new
        arm starts the velocity estimate, the vehicle's motion and the latest sample again (the
        counts go on); changed vehicle settings start the vehicle's estimate afresh (filters and
        held samples); in any case the latest sample is evaluated again (`claim_evaluation`),
        under the new settings or water current."""
        settings = config.settings
        self.limits = settings.limits
        vehicle_changed = settings.vehicle != self.vehicle_settings
        self.vehicle_settings = settings.vehicle
        if not self._adopted or config.arm is not self._built:
            self._adopted = True
            self._set_arm(config.arm)
        elif vehicle_changed:
            self._make_timeline()
        self._evaluated = False

    def _set_arm(self, arm):
        self._built = self.arm = arm        # `arm`: with the locked joints' latest values
        self.latest = None
        self._evaluated = False
        self._decoder = None                # RawJointStates of this arm and the limits
        self._make_timeline()
        if arm is None:
            return
        self._velocity = VelocityEstimator(arm.dof)
        # Locked joints (a gripper's jaw) the JointState may carry: the arm is folded again only
        # when one of their values changes (Arm.with_locked, cached by value).
        self._locked = LockedJointReader(arm.locked) if arm.locked else None

    def ingest_joint_state(self, data, received_ns):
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
        self.latest = Sample(q, qd, Stamp(sec, nanosec), received_ns, received_s, self.arm)
        self._evaluated = False

    # ------------------------------------------------------------ the vehicle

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

    @property
    def timeline(self):
        """The VehicleTimeline estimating the vehicle's motion (None: no vehicle input); a new
        one each time the estimate starts afresh."""
        return self._timeline

    def ingest_vehicle(self, kind, data, now_s=None):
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
        missing: list[str] = []
        stale: list[str] = []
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

    def latest_within(self, now, stale_timeout_s):
        """The latest sample, or None when there is none taken within `stale_timeout_s` of
        `now` (the state's clock, s)."""
        sample = self.latest
        if sample is None or now - sample.received_s > stale_timeout_s:
            return None
        return sample

    def claim_evaluation(self):
        """True once per change since the last call that makes the latest sample worth
        evaluating: a new sample, a new configuration; the caller evaluates it."""
        evaluated, self._evaluated = self._evaluated, True
        return not evaluated

    def status_fields(self, now):
        """The MonitorStatus fields of the inputs (now: the state's clock, s)."""
        last = self.latest.received_s if self.latest is not None else self._started
        return dict(received=self.received, rejected=dict(self.rejected),
                    last_rejection=self.last_rejection, velocity_source=self.velocity_source,
                    age_s=now - last, tick_errors=self.tick_errors,
                    last_tick_error=self.last_tick_error, ignored=self.ignored,
                    **self._vehicle_status())


def _kind_of(sample):
    return 'odometry' if isinstance(sample, OdometrySample) else 'imu'


def _restart_status(timeline):
    """MonitorStatus fields of the vehicle estimate's restarts (inputs.vehicle.VehicleMotion)."""
    if timeline is None:
        return {}
    return dict(vehicle_restarts=timeline.motion.restarts,
                last_vehicle_restart=shorten(timeline.motion.last_restart))
