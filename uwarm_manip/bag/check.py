"""`uwarm-manip check`: recompute a recorded live run offline and report the deviations.

The bag must hold the node's JointState input and its output. Each output tick is identified by
its diagnostics message (DiagnosticArray, header stamp = the JointState stamp the node
evaluated; STALE ticks are skipped); the input sample with that stamp (validated, and with the
node's finite-difference velocity when the message had none, over the whole input sequence) is
evaluated again with the water current the node reports in that tick. Compared per measure:
the diagnostics values (full precision) and the Float64 topics. A Float64 has no stamp: the
k-th message of a topic belongs to the (k + offset)-th tick (one reliable publisher, messages
in order), the offset (messages the recorder missed at the start) found near the log-time
estimate as the one under which the values agree with the ticks' diagnostics, so a changed
value cannot hide. Deviation = |recorded - recomputed|,
relative to the largest |recomputed| of that measure in the run; saturation flags must agree.
"""
import json
from dataclasses import dataclass, field
from typing import List

import numpy as np

from ..evaluation import evaluate
from .chunks import measure_columns, measure_names
from .source import (BagError, SampleExtractor, iter_messages, open_bag, topic_connections,
                     topic_listing)

DIAGNOSTICS_TYPE = 'diagnostic_msgs/msg/DiagnosticArray'
FLOAT64_TYPE = 'std_msgs/msg/Float64'
BATCH = 2048
TINY = 1e-300


@dataclass
class Deviation:
    """Largest deviation of one measure from one source ('diagnostics' or a topic)."""
    measure: str
    source: str
    count: int = 0
    max_abs: float = 0.0
    max_rel: float = 0.0
    mismatches: int = 0          # saturation flags that disagree

    def failed(self, tol):
        return self.mismatches > 0 or self.max_rel > tol or not np.isfinite(self.max_rel)


@dataclass
class CheckReport:
    ticks: int = 0                      # output ticks matched to an input sample
    unmatched_ticks: int = 0            # diagnostics ticks without an input of that stamp
    unassigned_floats: int = 0          # Float64 messages with no tick to go with
    rejected_inputs: int = 0
    deviations: List[Deviation] = field(default_factory=list)

    def failed(self, tol):
        return self.ticks == 0 or any(d.failed(tol) for d in self.deviations)

    def lines(self, tol):
        out = [f'{self.ticks} output ticks matched to input stamps'
               f' ({self.unmatched_ticks} without input, {self.unassigned_floats} Float64 '
               f'messages unassigned, {self.rejected_inputs} input messages rejected)',
               f'{"measure":30s} {"source":52s} {"n":>6s} {"max abs dev":>12s} '
               f'{"max rel dev":>12s}  result']
        for d in self.deviations:
            text = 'FAIL' if d.failed(tol) else 'ok'
            extra = f' ({d.mismatches} saturation mismatches)' if d.mismatches else ''
            out.append(f'{d.measure:30s} {d.source:52s} {d.count:6d} {d.max_abs:12.3e} '
                       f'{d.max_rel:12.3e}  {text}{extra}')
        out.append(f'{"FAIL" if self.failed(tol) else "PASS"} (tolerance {tol:g} relative)')
        return out


def _stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _value(text):
    """A diagnostics value text -> float, bool or float array."""
    if text in ('true', 'false'):
        return text == 'true'
    if text.startswith('['):
        return np.array(json.loads(text), dtype=float)
    return float(text)


class _Recording:
    """What check reads from the bag: inputs by stamp, diagnostics ticks, Float64 messages."""

    def __init__(self, path, topic, arm, config):
        from ..ros.messages import output_topics
        reader = open_bag(path)
        try:
            inputs = topic_connections(reader, path, topic)
            outputs = output_topics(config)
            diagnostics = [c for c in reader.connections if c.topic == '/diagnostics']
            if not diagnostics or all(c.msgcount == 0 for c in diagnostics):
                raise BagError(f'{path}: no node output (no /diagnostics messages); topics in '
                               f'the bag: {topic_listing(reader)}')
            wrong = [c for c in diagnostics if c.msgtype != DIAGNOSTICS_TYPE]
            if wrong:
                raise BagError(f'{path}: topic /diagnostics has type {wrong[0].msgtype}, '
                               f'expected {DIAGNOSTICS_TYPE}')
            floats = [c for c in reader.connections
                      if outputs.get(c.topic) == FLOAT64_TYPE and c.msgtype == FLOAT64_TYPE]
            self._read(reader, path, inputs, diagnostics, floats, arm, config)
        finally:
            reader.close()

    def _read(self, reader, path, inputs, diagnostics, floats, arm, config):
        from ..ros.messages import JointStateError
        extract = SampleExtractor(arm.joint_names)
        input_ids = {c.id for c in inputs}
        diag_ids = {c.id for c in diagnostics}
        float_topic = {c.id: c.topic for c in floats}
        status_name = f'{config.node_name}: manipulability'
        self.samples = {}                 # stamp_ns -> (q, qd)
        self.ticks = []                   # (stamp_ns, log_ns, values)
        self.floats = {t: [] for t in float_topic.values()}    # topic -> [(log_ns, value)]
        self.rejected = 0
        connections = inputs + diagnostics + floats
        for con, log_ns, msg in iter_messages(reader, path, connections, with_connection=True):
            if con.id in input_ids:
                try:
                    stamp, q, qd, _ = extract(msg)
                except JointStateError:
                    self.rejected += 1
                    continue
                self.samples[stamp] = (q, qd)
            elif con.id in diag_ids:
                for status in msg.status:
                    if status.name == status_name and status.level != 3:     # 3 = STALE
                        values = {kv.key: kv.value for kv in status.values}
                        self.ticks.append((_stamp_ns(msg.header.stamp), log_ns, values))
            else:
                self.floats[float_topic[con.id]].append((log_ns, float(msg.data)))


def _recompute(arm, recording, matched):
    """measure name -> (T,) recomputed values for the matched ticks."""
    columns = {name: [] for name in measure_names()}
    for start in range(0, len(matched), BATCH):
        part = matched[start:start + BATCH]
        q = np.array([recording.samples[recording.ticks[k][0]][0] for k in part])
        qd = np.array([recording.samples[recording.ticks[k][0]][1] for k in part])
        current = np.array([_value(recording.ticks[k][2].get('water_current', '[0, 0, 0]'))
                            for k in part])
        result = measure_columns(evaluate(arm, q, qd, current=current))
        for name in columns:
            columns[name].append(np.asarray(result[name]))
    return {name: np.concatenate(parts) for name, parts in columns.items()}


def _compare(measure, source, recorded, expected):
    d = Deviation(measure, source, count=len(recorded))
    if not len(recorded):
        return d
    recorded, expected = np.asarray(recorded), np.asarray(expected)
    if measure.endswith('saturated'):
        d.mismatches = int(np.sum(recorded.astype(bool) != expected.astype(bool)))
        return d
    error = np.abs(recorded.astype(float) - expected.astype(float))
    scale = max(float(np.max(np.abs(expected))), TINY)
    d.max_abs = float(np.max(error)) if np.all(np.isfinite(error)) else float('inf')
    d.max_rel = d.max_abs / scale
    return d


def check(bag, arm, topic='/joint_states', config=None):
    """CheckReport of a recorded live run in `bag` for `arm`. Raises BagError on bad input."""
    from ..ros.messages import OutputConfig, kinematic_topic, measure_topic, \
        min_acceleration_topic
    config = config or OutputConfig.for_arm(arm)
    recording = _Recording(bag, topic, arm, config)
    report = CheckReport(rejected_inputs=recording.rejected)
    matched = [k for k, tick in enumerate(recording.ticks) if tick[0] in recording.samples]
    report.ticks = len(matched)
    report.unmatched_ticks = len(recording.ticks) - len(matched)
    if not matched:
        return report
    expected = _recompute(arm, recording, matched)
    ticks = [recording.ticks[k] for k in matched]
    for vector in ('q', 'qd'):
        position = 0 if vector == 'q' else 1
        recorded = np.array([_value(t[2][vector]) for t in ticks if vector in t[2]])
        inputs = np.array([recording.samples[t[0]][position] for t in ticks if vector in t[2]])
        report.deviations.append(_compare(vector, 'diagnostics vs input', recorded.ravel(),
                                          inputs.ravel()))
    for name in measure_names():
        keep = [i for i, t in enumerate(ticks) if name in t[2]]
        recorded = np.array([_value(ticks[i][2][name]) for i in keep])
        report.deviations.append(_compare(name, 'diagnostics', recorded, expected[name][keep]))
    topic_measure = {kinematic_topic(config): 'kinematic/measure'}
    for medium in config.media:
        topic_measure[min_acceleration_topic(config, medium)] = \
            f'{medium}/scaled/min_acceleration'
        for kind in config.ellipsoids:
            topic_measure[measure_topic(config, medium, kind)] = f'{medium}/{kind}/measure'
    # Float64 topics: the k-th message of a topic belongs to the (k + offset)-th tick (one
    # publisher, reliable, in order); the offset absorbs messages the recorder missed at the
    # start and is the one under which the values agree with the ticks' diagnostics.
    tick_index = np.full(len(recording.ticks), -1)
    tick_index[matched] = np.arange(len(matched))
    tick_log = np.array([t[1] for t in recording.ticks])
    for float_topic, messages in recording.floats.items():
        if float_topic not in topic_measure or not messages:
            continue
        name = topic_measure[float_topic]
        log = np.array([m[0] for m in messages])
        values = np.array([m[1] for m in messages])
        reference = np.array([_value(t[2][name]) if name in t[2] else np.nan
                              for t in recording.ticks])
        offset = _alignment(values, reference, int(_nearest(tick_log, log[:1])[0]))
        ticks_of = np.arange(len(values)) + offset
        inside = (ticks_of >= 0) & (ticks_of < len(recording.ticks))
        own = np.zeros(len(values), dtype=bool)
        own[inside] = tick_index[ticks_of[inside]] >= 0
        report.unassigned_floats += int(np.sum(~inside))
        report.deviations.append(_compare(name, float_topic, values[own],
                                          expected[name][tick_index[ticks_of[own]]]))
    return report


ALIGNMENT_WINDOW = 64       # offsets tried on either side of the log-time estimate


def _alignment(values, reference, estimate):
    """Offset o (message k <-> tick k + o) with the fewest values differing from the ticks'
    diagnostics `reference`, among offsets near `estimate`; ties go to the nearest."""
    best = None
    for offset in sorted(range(estimate - ALIGNMENT_WINDOW, estimate + ALIGNMENT_WINDOW + 1),
                         key=lambda o: abs(o - estimate)):
        k = np.arange(len(values))
        inside = (k + offset >= 0) & (k + offset < len(reference))
        if not inside.any():
            continue
        differ = int(np.sum(values[inside] != reference[k[inside] + offset]))
        if best is None or differ < best[0]:
            best = (differ, offset)
    return best[1] if best else estimate


def _nearest(sorted_times, times):
    """Index into `sorted_times` of the nearest value for each of `times`."""
    right = np.clip(np.searchsorted(sorted_times, times), 0, len(sorted_times) - 1)
    left = np.clip(right - 1, 0, len(sorted_times) - 1)
    pick_left = np.abs(times - sorted_times[left]) <= np.abs(sorted_times[right] - times)
    return np.where(pick_left, left, right)
