"""The vehicle's motion from a bag's IMU and odometry topics, at the JointState stamps, as the
live node would have it (docs/bags.md, "A moving vehicle").

`VehicleSource` reads the vehicle topics of a bag with a reader of its own, lazily, in log-time
order, next to the JointState stream: memory stays bounded whatever the bag's size. For each
JointState stamp t (in order) `VehicleStates` hands the samples stamped up to t to the node's
`VehicleTimeline` (never one stamped later: no look-ahead) and returns the base gravity, twist
and acceleration the model takes, per sample. Messages the node would refuse (NaN fields, a
zero quaternion, an unknown frame) are skipped and counted per topic.
"""
import contextlib
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..inputs.joint_states import shorten
from ..inputs.vehicle import (
    DEFAULT_VEHICLE_LIMITS,
    ImuSample,
    Mounts,
    VehicleLimits,
    VehicleMotion,
    VehicleTimeline,
    imu_sample,
    odometry_sample,
)
from ..model._core import INPUT_BOUNDS
from .errors import BagOptionError
from .source import damaged, deserialize, iter_raw, open_bag, topic_connections

IMU_TYPE = 'sensor_msgs/msg/Imu'
ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'


@dataclass(frozen=True)
class VehicleTopics:
    """The vehicle inputs of a bag: topic names ('' = not used), mounts (inputs.vehicle.Mount;
    None: from the description by frame_id), the accelerations' low-pass cutoff (Hz) and the
    staleness limit (s) and the plausibility limits (inputs.vehicle.VehicleLimits) — the
    node's parameters of the same names."""
    imu_topic: str = ''
    odometry_topic: str = ''
    imu_mount: object | None = None
    odometry_mount: object | None = None
    cutoff_hz: float = 1.0
    timeout_s: float = 0.5
    limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS

    @property
    def used(self):
        return bool(self.imu_topic or self.odometry_topic)

    def kinds(self):
        """(kind, topic, message type) of the inputs in use."""
        return tuple((kind, topic, msgtype) for kind, topic, msgtype in
                     (('imu', self.imu_topic, IMU_TYPE),
                      ('odometry', self.odometry_topic, ODOMETRY_TYPE)) if topic)


class VehicleSource:
    """The vehicle topics of one bag as (stamp s, ImuSample | OdometrySample) in log-time order;
    BagContentError naming the topic when one is absent, of another type or empty. `skipped`
    counts the messages the node would refuse, per kind, `problem` the last reason."""

    def __init__(self, path, topics):
        if not topics.used:
            raise BagOptionError('no vehicle topic given')
        self.path = str(path)
        self.reader = open_bag(path)
        try:
            self.kind_of = {}
            for kind, topic, msgtype in topics.kinds():
                for connection in topic_connections(self.reader, self.path, topic, msgtype):
                    self.kind_of[connection.id] = kind
        except BaseException:
            self.reader.close()
            raise
        self.connections = [c for c in self.reader.connections if c.id in self.kind_of]
        self.skipped: Counter[str] = Counter()
        self.problem = ''
        self.limits = topics.limits

    def samples(self):
        """(stamp s, ImuSample | OdometrySample) of every usable message in log order; a CDR
        bag's bytes go to the compiled decoder (ros.decoding), a ROS 1 bag's through rosbags."""
        from ..ros.decoding import VEHICLE_READERS
        read: dict[str, Callable[..., object]] = {'imu': imu_sample,
                                                  'odometry': odometry_sample}
        cdr = self.reader.is2
        for connection, log_ns, raw in iter_raw(self.reader, self.path, self.connections):
            kind = self.kind_of[connection.id]
            if cdr:
                try:
                    yield VEHICLE_READERS[kind](raw, self.limits, log_ns * 1e-9)
                except ValueError as exc:
                    if str(exc).startswith('not a serialized'):
                        raise damaged(self.path, exc) from None
                    self.skipped[kind] += 1
                    self.problem = f'{connection.topic}: {exc}'
                continue
            try:
                msg = deserialize(self.reader, raw, connection.msgtype)
            except Exception as exc:
                raise damaged(self.path, exc) from None
            try:
                sample = read[kind](msg, self.limits, log_ns * 1e-9)
            except ValueError as exc:
                self.skipped[kind] += 1
                self.problem = f'{connection.topic}: {exc}'
                continue
            stamp = msg.header.stamp
            yield stamp.sec + stamp.nanosec * 1e-9, sample

    def close(self):
        self.reader.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def vehicle_source(path, topics):
    """A context giving the VehicleSource of `topics` in the bag, or None when `topics` is
    None or uses no topic."""
    if topics is None or not topics.used:
        return contextlib.nullcontext(None)
    return VehicleSource(path, topics)


@dataclass
class VehicleRows:
    """Per JointState sample: gravity (N, 3) m/s^2, base_twist (N, 6), base_accel (N, 6) in the
    arm's base frame; missing (N,) the inputs missing or stale at that sample, as text ('' when
    none: 'imu', 'odometry' or 'imu,odometry'), unseen (N,) those of them not received yet
    (missing, the rest stale), still (N,) no usable input (a still base with the arm's
    gravity), restarts (N,) the times the estimate started afresh up to that sample and
    last_restart (N,) the reason of the last of them. For the node's diagnostics: inputs the
    configured inputs, rejected the vehicle messages refused per input so far."""
    gravity: np.ndarray
    base_twist: np.ndarray
    base_accel: np.ndarray
    missing: np.ndarray
    unseen: np.ndarray
    still: np.ndarray
    restarts: np.ndarray
    last_restart: np.ndarray
    inputs: tuple = ()
    rejected: dict = field(default_factory=dict)

    def __len__(self):
        return len(self.gravity)

    def part(self, rows):
        return VehicleRows(self.gravity[rows], self.base_twist[rows], self.base_accel[rows],
                           self.missing[rows], self.unseen[rows], self.still[rows],
                           self.restarts[rows], self.last_restart[rows], self.inputs,
                           self.rejected)

    def status_key(self, rows):
        """Per row of `rows` what `status` depends on, as columns (lists): rows of equal keys
        have equal statuses."""
        return (self.missing[rows].tolist(), self.unseen[rows].tolist(),
                self.still[rows].tolist(), self.restarts[rows].tolist(),
                self.last_restart[rows].tolist())

    def status(self, row):
        """The MonitorStatus fields of the vehicle at sample `row` (ros.messages)."""
        missing = [k for k in self.missing[row].split(',') if k]
        unseen = self.unseen[row].split(',')
        return dict(vehicle_inputs=self.inputs,
                    vehicle_missing=tuple(k for k in missing if k in unseen),
                    vehicle_stale=tuple(k for k in missing if k not in unseen),
                    vehicle_still=bool(self.still[row]), rejected_vehicle=self.rejected,
                    vehicle_restarts=int(self.restarts[row]),
                    last_vehicle_restart=self.last_restart[row])


class VehicleStates:
    """The vehicle at each JointState stamp, stamps in order (see the module docstring)."""

    def __init__(self, source, arm, topics):
        self.source = source
        self.timeout_s = topics.timeout_s
        self.inputs = tuple(kind for kind, _, _ in topics.kinds())
        motion = VehicleMotion(arm.gravity, cutoff_hz=topics.cutoff_hz,
                               timeout_s=topics.timeout_s, expect=self.inputs,
                               limits=topics.limits, bounds=INPUT_BOUNDS)
        self.timeline = VehicleTimeline(motion, Mounts(arm, topics.imu_mount,
                                                        topics.odometry_mount))
        self._samples = source.samples()
        # the first sample stamped after the last stamp asked; False: there is none
        self._next: tuple | None | Literal[False] = None
        self.fallbacks: Counter[str] = Counter()   # samples by the inputs missing ('imu', ...)
        self._taken: Counter[str] = Counter()      # samples given to the timeline, per input

    def __call__(self, seconds):
        """VehicleRows at `seconds` ((N,) JointState stamps, s, not decreasing)."""
        count = len(seconds)
        rows = VehicleRows(np.empty((count, 3)), np.empty((count, 6)), np.empty((count, 6)),
                           np.empty(count, dtype=object), np.empty(count, dtype=object),
                           np.empty(count, dtype=bool), np.empty(count, dtype=np.int64),
                           np.empty(count, dtype=object), self.inputs)
        motion = self.timeline.motion
        for k, stamp in enumerate(seconds.tolist()):
            self._take_until(stamp)
            state = self.timeline.state(stamp)
            rows.gravity[k], rows.base_twist[k], rows.base_accel[k] = (
                state.gravity, state.base_twist, state.base_accel)
            rows.missing[k] = ','.join(state.missing)
            rows.unseen[k] = ','.join(kind for kind in state.missing
                                      if self._taken[kind] <= self.timeline.rejected[kind])
            rows.still[k] = state.still
            rows.restarts[k], rows.last_restart[k] = motion.restarts, shorten(motion.last_restart)
            if state.missing:
                self.fallbacks[rows.missing[k]] += 1
        rows.rejected = dict(self.skipped)
        return rows

    def _take_until(self, stamp):
        while True:
            if self._next is None:
                self._next = next(self._samples, False)
            sample = self._next
            if sample is False or sample is None or sample[0] > stamp:
                return
            self.timeline.add(*sample)
            self._taken['imu' if isinstance(sample[1], ImuSample) else 'odometry'] += 1
            self._next = None

    @property
    def skipped(self):
        """Vehicle messages not used, per kind: refused by the reader or from unknown frames."""
        counts = Counter(self.source.skipped)
        counts.update({k: v for k, v in self.timeline.rejected.items() if v})
        return counts

    @property
    def problem(self):
        return self.timeline.problem or self.source.problem

    def report(self):
        """Lines for the user: vehicle messages not used, samples evaluated without an input
        (stale or not yet received: a still base then, or the other input alone)."""
        lines = []
        skipped = self.skipped
        if skipped:
            counts = ', '.join(f'{n} {kind}' for kind, n in sorted(skipped.items()))
            lines.append(f'vehicle message(s) not used ({counts}); last: {self.problem}')
        for missing, n in sorted(self.fallbacks.items()):
            lines.append(f'{n} sample(s) without {missing.replace(",", " and ")} input (missing '
                         f'or older than {self.timeout_s:g} s)')
        return lines
