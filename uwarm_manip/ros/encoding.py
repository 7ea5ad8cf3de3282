"""The monitor's messages of one evaluated state as serialized CDR bytes, from the evaluation
buffer, by the compiled message layer (`uwarm_manip.ros._codec`, the ROS message packages' own
generated serializers): what the node hands to `Publisher.publish(bytes)` and the bag tools
write into MCAP. The messages are those `ros.messages` builds as Python objects (field by
field, test/test_encoding.py), without creating one.

`Encoders(evaluation, config)` looks every buffer offset up by name in the model's field table
(the core's Layout) once; its methods then take a sample's buffer row (`Evaluation.values`,
(size,) float64). Stamps are builtin_interfaces/Time (sec, nanosec). `Encoders.batch` encodes
every message of a run of samples in one compiled call (the bag tools' MCAP output), into one
`MessageBatch`.
"""
from collections.abc import Iterator, Sequence
from typing import NamedTuple

import numpy as np

from ..model.outputs import DIAGNOSTICS, FLAG, OPTIONAL, diagnostic_text, offsets
from . import _codec  # type: ignore[attr-defined]  # compiled (ros/codec), no stubs
from .markers import (
    ARROW_HEAD_M,
    ARROW_SHAFT_M,
    CAPABILITY_COLOURS,
    COLOURS,
    FLAT_THICKNESS_M,
    LINE_WIDTH_M,
    MIN_DIAMETER_M,
    TEXT_HEIGHT_M,
    _task_parts,
    measure_unit,
)
from .status import (
    LEVEL_NAMES,
    LEVELS,
    MonitorStatus,
    _status_values,
    diagnostic_level,
    thresholds,
    vehicle_level,
)
from .topics import DIAGNOSTICS_TOPIC, markers_topic, scalar_topic

TEXT, NUMBER, FLAG_TEXT, OPTIONAL_TEXT, LIST = range(5)      # _codec.VALUE_KINDS
_DIAGNOSTIC_SCALARS = tuple(r for r in DIAGNOSTICS if r.index is not None)


class MessageBatch(NamedTuple):
    """Serialized messages of a run of samples, in publication order: message k is on topic
    `topics[topic[k]]`, stamped `stamp_ns[k]` (int64 ns, the sample's JointState stamp), its
    CDR bytes `data[ends[k-1]:ends[k]]` (ends[-1] = 0; `data` a uint8 array)."""
    topics: tuple[str, ...]
    topic: np.ndarray
    stamp_ns: np.ndarray
    data: np.ndarray
    ends: np.ndarray

    def __len__(self):
        return len(self.topic)

    def messages(self) -> Iterator[tuple[str, int, bytes]]:
        """(topic, stamp_ns, bytes) of each message, in order."""
        start = 0
        for index, stamp, end in zip(self.topic.tolist(), self.stamp_ns.tolist(),
                                     self.ends.tolist()):
            yield self.topics[index], stamp, self.data[start:end].tobytes()
            start = end


def _size(shape):
    return int(np.prod(shape)) if shape else 1


class Encoders:
    """The serializers of one arm's evaluations (`evaluation`: any Evaluation of it, for its
    field table, joint names and task space) under one OutputConfig."""

    def __init__(self, evaluation, config):
        fields = evaluation.fields
        self.fields, self.config = fields, config
        size = self.size = int(evaluation.values.shape[-1])
        self._check(evaluation, config)
        topic_scalars = config.topic_scalars
        self._measure_topics = [scalar_topic(config, s.key) for s in topic_scalars]
        self._measures = _codec.MeasureEncoder(offsets(fields, topic_scalars).tolist(), size)
        self._diagnostics = _codec.DiagnosticsEncoder(
            config.status_name, config.hardware_id, self._value_specs(evaluation), size)
        self._markers = self._marker_encoder(evaluation, config, size)
        self._markers_topic = markers_topic(config)
        self.topics = (*self._measure_topics, DIAGNOSTICS_TOPIC, self._markers_topic)
        self._levels = _codec.LevelRule(
            list(evaluation.joint_names), *(self._field(f'water/{name}')[0] for name in (
                'scaled/saturated', 'scaled/measure', 'capability/guaranteed_acceleration',
                'capability/guaranteed_angular_acceleration', 'scaled/torque_margin')),
            size, thresholds(config))

    @staticmethod
    def _check(evaluation, config):
        planar = len(evaluation.task_space) < 3
        if planar != config.planar:
            raise ValueError(f'OutputConfig.planar is {config.planar} but the task space is '
                             f'{"".join(evaluation.task_space)}')

    def _field(self, name):
        offset, shape = self.fields[name]
        return offset, _size(shape)

    def _value_specs(self, evaluation):
        """(key, kind, offset, size, text) of the state's diagnostics values, in the order of
        ros.messages: the joint names, then every diagnostics entry of the table of outputs
        (`model.outputs.DIAGNOSTICS`: a whole field as a list, a scalar by its kind)."""
        specs = [('joint_names', TEXT, 0, 0, ','.join(evaluation.joint_names))]
        kinds = {FLAG: FLAG_TEXT, OPTIONAL: OPTIONAL_TEXT}
        scalar_offsets = iter(offsets(self.fields, _DIAGNOSTIC_SCALARS).tolist())
        for report in DIAGNOSTICS:
            if report.index is None:
                specs.append((report.key, LIST, *self._field(report.field), ''))
            else:
                specs.append((report.key, kinds.get(report.kind, NUMBER),
                              int(next(scalar_offsets)), 1, ''))
        return specs

    def _marker_encoder(self, evaluation, config, size):
        """The MarkerEncoder of ros.messages.marker_array: per drawn part of the task space
        (linear rows, angular rows: `_task_parts`) each ellipsoid's projection and the
        capability's."""
        parts = [(suffix, list(index), list(rows), float(scale))
                 for suffix, index, rows, scale in _task_parts(evaluation.task_space, config)]
        pairs = [(m, k) for m in config.media for k in config.ellipsoids]
        ellipsoids = []
        for medium, kind in pairs:
            prefix = f'{medium}/{kind}/'
            ellipsoids.append((
                f'{medium}/{kind}', f'{medium}/shifted/shift', f'{medium}/{kind}/label',
                f'{medium} {kind}: ', kind == 'shifted', COLOURS[(medium, kind)],
                *(self._field(prefix + part)[0]
                  for part in ('measure', 'semi_axes', 'axes', 'center', 'saturated'))))
        capabilities = [(f'{medium}/capability', CAPABILITY_COLOURS[medium],
                         self._field(f'{medium}/capability/center')[0],
                         self._field(f'{medium}/capability/generators')[0])
                        for medium in config.media]
        seconds, nanoseconds = divmod(round(config.marker_lifetime_s * 1e9), 1_000_000_000)
        return _codec.MarkerEncoder(
            config.base_frame, int(seconds), int(nanoseconds), len(evaluation.task_space), parts,
            len(evaluation.joint_names), self._field('ee_position')[0], size,
            ellipsoids, capabilities,
            (TEXT_HEIGHT_M, ARROW_SHAFT_M, ARROW_HEAD_M, LINE_WIDTH_M, FLAT_THICKNESS_M,
             MIN_DIAMETER_M), measure_unit(evaluation.task_space))

    def measures(self, values):
        """[(topic, serialized std_msgs/Float64)] of the configured scalars of the state in
        `values`; an undefined optional value (NaN) is not published."""
        return [(topic, data) for topic, data in
                zip(self._measure_topics, self._measures.encode(values)) if data is not None]

    def diagnostics(self, values, stamp, status, level, text):
        """(/diagnostics, serialized DiagnosticArray) of the state in `values`, stamped `stamp`
        (the JointState's), with `level` and `text` (ros.messages.diagnostic_level) and the
        input bookkeeping `status` (a MonitorStatus)."""
        stamp_text = repr(stamp.sec + stamp.nanosec * 1e-9)      # messages.time_to_seconds
        before = [('stamp', stamp_text), ('level', LEVEL_NAMES[level])]
        after = [(key, diagnostic_text(value)) for key, value in _status_values(status)]
        return DIAGNOSTICS_TOPIC, self._diagnostics.encode(
            values, stamp.sec, stamp.nanosec, ord(level) if isinstance(level, bytes) else level,
            text, before, after)

    def levels(self, values, statuses, group):
        """(levels (N,) uint8, texts) of the states in `values` (N, size): `diagnostic_level`
        of each row (the compiled `level_of`, in one call) and `vehicle_level` with the status
        `statuses[group[k]]` where it has a vehicle problem."""
        levels, texts = self._levels.levels(values)
        troubled = [index for index, status in enumerate(statuses) if status.vehicle_problem()]
        if troubled:
            for k in np.flatnonzero(np.isin(group, troubled)).tolist():
                level, texts[k] = vehicle_level(LEVELS[levels[k]], texts[k], statuses[group[k]])
                levels[k] = ord(level)              # a status.py byte constant
        return levels, texts

    def batch(self, values, stamp_ns, with_markers, received,
              statuses: Sequence[MonitorStatus], group) -> MessageBatch:
        """Every message of the states in `values` (N, size), per state in `build_messages`
        order, in one compiled call: stamped `stamp_ns` (N,) int64 ns, markers where
        `with_markers` (N,) bool, the diagnostics' input bookkeeping `statuses[group[k]]`
        (MonitorStatus) with its `received` count replaced by `received[k]`."""
        values = np.ascontiguousarray(values, dtype=np.float64)
        group = np.ascontiguousarray(group, dtype=np.int64)
        groups = []
        for status in statuses:
            pairs = _status_values(status)
            if pairs[0][0] != 'received':          # the compiled call writes received first
                raise AssertionError('ros.status._status_values must begin with received')
            groups.append([(key, diagnostic_text(value)) for key, value in pairs[1:]])
        levels, texts = self.levels(values, statuses, group)
        topic, stamps, data, ends = _codec.encode_batch(
            self._measures, self._diagnostics, self._markers, values,
            np.ascontiguousarray(stamp_ns, dtype=np.int64),
            np.ascontiguousarray(with_markers, dtype=bool), levels, texts, groups, group,
            np.ascontiguousarray(received, dtype=np.int64))
        return MessageBatch(self.topics, topic, stamps, data, ends)

    def markers(self, values, stamp):
        """(~/ellipsoids, serialized MarkerArray) of the state in `values` (ros.messages
        .marker_array)."""
        return self._markers_topic, self._markers.encode(values, stamp.sec, stamp.nanosec)


def encoders_for(evaluation, config, cached=None):
    """`cached` if it serves `evaluation`'s arm (the same field table) and `config` (the same
    or an equal one: a worker process gets a copy of the config with every chunk), else new
    Encoders."""
    if cached is not None and cached.fields is evaluation.fields and \
            (cached.config is config or cached.config == config):
        return cached
    return Encoders(evaluation, config)


# ---------------------------------------------------------------- ros.messages' interface, as bytes

_CACHE: dict[tuple[int, int], Encoders] = {}
CACHE_SIZE = 16               # (arm layout, config) pairs kept; a new one beyond drops them all


def _encoders(evaluation, config):
    """The cached Encoders of `evaluation`'s field table and `config` (by identity: the node
    and the bag tools keep both for as long as they encode with them)."""
    key = (id(evaluation.fields), id(config))
    found = _CACHE.get(key)
    if found is None or found.fields is not evaluation.fields or found.config is not config:
        if len(_CACHE) >= CACHE_SIZE:
            _CACHE.clear()
        found = _CACHE[key] = Encoders(evaluation, config)
    return found


def measure_messages(evaluation, config):
    """ros.messages.measure_messages serialized: [(topic, Float64 bytes)] of a single-sample
    Evaluation."""
    return _encoders(evaluation, config).measures(evaluation.values)


def diagnostics_message(evaluation, stamp, config, status, level, text):
    """ros.messages.diagnostics_message serialized: (/diagnostics, DiagnosticArray bytes)."""
    return _encoders(evaluation, config).diagnostics(evaluation.values, stamp, status, level,
                                                     text)


def marker_message(evaluation, stamp, config):
    """ros.messages.marker_message serialized: (~/ellipsoids, MarkerArray bytes)."""
    return _encoders(evaluation, config).markers(evaluation.values, stamp)


def build_messages(evaluation, stamp, config, status, markers=True):
    """ros.messages.build_messages serialized: every message of one tick in `output_topics`
    order as (topic, CDR bytes): the measures, the diagnostics and, with `markers`, the
    MarkerArray."""
    encoders = _encoders(evaluation, config)
    values = evaluation.values
    level, text = diagnostic_level(evaluation, config)
    level, text = vehicle_level(level, text, status)
    out = encoders.measures(values)
    out.append(encoders.diagnostics(values, stamp, status, level, text))
    if markers:
        out.append(encoders.markers(values, stamp))
    return out
