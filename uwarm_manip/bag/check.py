"""`uwarm-manip check`: recompute a recorded live run offline and report the deviations.

The bag must hold the node's JointState input and its output. Every input message is validated
and given the node's velocity (finite differences when it has none) over the whole input
sequence, then evaluated again with the water current the node reported (in the diagnostics
nearest in log time; the node publishes diagnostics at `diagnostics_rate_hz`, not every tick).
On a moving vehicle (`vehicle`: the node's IMU / odometry topics, mounts, cutoff and timeout,
as replay takes them) the vehicle's motion at each input stamp is recomputed from the bag's
vehicle topics as replay does it (no sample stamped after the JointState), and the gravity,
base twist and base acceleration the node reported are compared with it too.

- Diagnostics (DiagnosticArray, header stamp = the JointState stamp the node evaluated; STALE
  ones skipped) are matched to their input **by stamp** and compared value by value: q and qd
  with the input itself, every measure, saturation.
- Float64 topics carry no stamp. Each message is compared with the input samples received in
  the `FLOAT_WINDOW_S` before it (log time, plus `FLOAT_AHEAD_S` of receive jitter): the node
  publishes, at each tick, the values of the latest input. The deviation is the one to the
  closest of these candidates, so a value that no recent input explains shows up.

Deviation = |recorded - recomputed| relative to the largest |recomputed| of that measure in the
run; saturation flags must agree.
"""
import heapq
from dataclasses import dataclass, field

import numpy as np

from ..model.evaluation import evaluate
from ..model.outputs import (
    BY_KEY,
    FLAG,
    SCALARS,
    decode_diagnostic,
    diagnostics_key,
    scalar_columns,
)
from ..ros.topics import STATUS_TASK, OutputConfig, output_topics, scalar_topic
from .errors import BagContentError, BagOptionError
from .samples import Sequencer, decode_raw, folded_arm, locked_runs
from .source import damaged, deserialize, iter_raw, open_bag, topic_connections, topic_listing
from .vehicle import VehicleStates, vehicle_source

DIAGNOSTICS_TYPE = 'diagnostic_msgs/msg/DiagnosticArray'
FLOAT64_TYPE = 'std_msgs/msg/Float64'
STALE = 3                   # diagnostic_msgs/DiagnosticStatus.STALE
BATCH = 2048
TINY = 1e-300
FLOAT_WINDOW_S = 2.0        # inputs up to this long before a Float64 may be the one it shows
FLOAT_AHEAD_S = 0.5         # and this long after it (the recorder's receive order jitters)
VEHICLE_VALUES = ('gravity', 'base_twist', 'base_accel')    # the motion's buffer fields
COMPARED = tuple(s.key for s in SCALARS if s.diagnostics)   # the scalars diagnostics carry
REORDER_S = 1.0             # a recording's vehicle messages are at most this far out of stamp order


@dataclass
class Deviation:
    """Largest deviation of one measure from one source ('diagnostics' or a topic)."""
    measure: str
    source: str
    count: int = 0
    max_abs: float = 0.0
    max_rel: float = 0.0
    mismatches: int = 0          # flags, or defined / undefined values, that disagree

    def failed(self, tol):
        return self.mismatches > 0 or self.max_rel > tol or not np.isfinite(self.max_rel)


@dataclass
class CheckReport:
    ticks: int = 0                      # diagnostics matched to an input sample
    unmatched_ticks: int = 0            # diagnostics without an input of that stamp
    unassigned_floats: int = 0          # Float64 messages with no input in their window
    rejected_inputs: int = 0
    deviations: list[Deviation] = field(default_factory=list)

    def failed(self, tol):
        return self.ticks == 0 or any(d.failed(tol) for d in self.deviations)

    def lines(self, tol):
        # columns as wide as their longest entry (the six-row keys are longer than 30)
        wide = max([30, *(len(d.measure) for d in self.deviations)])
        source = max([52, *(len(d.source) for d in self.deviations)])
        out = [f'{self.ticks} diagnostics matched to input stamps'
               f' ({self.unmatched_ticks} without input, {self.unassigned_floats} Float64 '
               f'messages without a recent input, {self.rejected_inputs} input messages '
               f'rejected)',
               f'{"measure":{wide}s} {"source":{source}s} {"n":>6s} {"max abs dev":>12s} '
               f'{"max rel dev":>12s}  result']
        for d in self.deviations:
            text = 'FAIL' if d.failed(tol) else 'ok'
            extra = f' ({d.mismatches} mismatches)' if d.mismatches else ''
            out.append(f'{d.measure:{wide}s} {d.source:{source}s} {d.count:6d} '
                       f'{d.max_abs:12.3e} {d.max_rel:12.3e}  {text}{extra}')
        out.append(f'{"FAIL" if self.failed(tol) else "PASS"} (tolerance {tol:g} relative)')
        return out


def _stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class _Recording:
    """What check reads from the bag: the inputs (log order), diagnostics, Float64 messages,
    and with `vehicle` (a bag.vehicle.VehicleStates) the vehicle's motion at each input."""

    def __init__(self, path, topic, arm, config, vehicle=None):
        reader = open_bag(path)
        try:
            inputs = topic_connections(reader, path, topic)
            outputs = output_topics(config)
            diagnostics = [c for c in reader.connections if c.topic == '/diagnostics']
            if not diagnostics or all(c.msgcount == 0 for c in diagnostics):
                raise BagContentError(f'{path}: no node output (no /diagnostics messages); '
                                      f'topics in the bag: {topic_listing(reader)}')
            wrong = [c for c in diagnostics if c.msgtype != DIAGNOSTICS_TYPE]
            if wrong:
                raise BagContentError(f'{path}: topic /diagnostics has type {wrong[0].msgtype}, '
                               f'expected {DIAGNOSTICS_TYPE}')
            floats = [c for c in reader.connections
                      if outputs.get(c.topic) == FLOAT64_TYPE and c.msgtype == FLOAT64_TYPE]
            self._read(reader, path, inputs, diagnostics, floats, arm, config, vehicle)
        finally:
            reader.close()

    def _read(self, reader, path, inputs, diagnostics, floats, arm, config, vehicle):
        input_ids = {c.id for c in inputs}
        diag_ids = {c.id for c in diagnostics}
        float_topic = {c.id: c.topic for c in floats}
        status_name = config.status_name
        self.other_monitors = set()       # status names of monitors other than config's
        sequencer = Sequencer(arm.dof, arm.locked, vehicle)
        raws: list[bytes] = []
        logs: list[int] = []
        parts: list[tuple] = []

        def sequence():          # the node's samples of the inputs so far, as replay makes them
            decoded = decode_raw(raws, arm.joint_state_names, arm.locked, path, reader.is2)
            chunk = sequencer(decoded)
            parts.append((chunk, np.array(logs, dtype=np.int64)[chunk.accepted]))
            raws.clear()
            logs.clear()

        self.ticks: list[tuple] = []      # (stamp_ns, log_ns, values) of diagnostics
        self.floats: dict[str, list[tuple[int, float]]] = {
            t: [] for t in float_topic.values()}            # topic -> [(log_ns, value)]
        connections = inputs + diagnostics + floats
        for con, log_ns, raw in iter_raw(reader, path, connections):
            if con.id in input_ids:       # serialized, for the compiled decoder
                raws.append(bytes(raw))
                logs.append(log_ns)
                if len(raws) == BATCH:
                    sequence()
                continue
            try:
                msg = deserialize(reader, raw, con.msgtype)
            except Exception as exc:
                raise damaged(path, exc) from None
            if con.id in diag_ids:
                for status in msg.status:
                    if status.name != status_name:
                        if status.name.endswith(f': {STATUS_TASK}'):
                            self.other_monitors.add(status.name)
                    elif status.level != STALE:
                        values = {kv.key: kv.value for kv in status.values}
                        self.ticks.append((_stamp_ns(msg.header.stamp), log_ns, values))
            else:
                self.floats[float_topic[con.id]].append((log_ns, float(msg.data)))
        sequence()
        if not any(len(c.stamp_ns) for c, _ in parts):
            raise BagContentError(f'{path}: topic {inputs[0].topic}: no JointState the node would '
                                  f'accept for arm {arm.name} ({sequencer.rejections.summary()})')
        self.rejected = sequencer.rejections.total
        self.stamps = np.concatenate([c.stamp_ns for c, _ in parts])
        self.log = np.concatenate([log for _, log in parts])
        self.q = np.concatenate([c.q for c, _ in parts])
        self.qd = np.concatenate([c.qd for c, _ in parts])
        self.locked = (np.concatenate([c.locked for c, _ in parts]) if arm.locked else None)
        self.motion = ({name: np.concatenate([getattr(c.vehicle, name) for c, _ in parts])
                        for name in VEHICLE_VALUES} if vehicle is not None else {})


class _StampOrdered:
    """A VehicleSource whose samples come in stamp order. A recording's log times are its
    receive times, which interleave the IMU and odometry topics a little differently from
    their stamps (a burst taken in one round, the recorder's callbacks one by one); replay
    would then hold a sample back behind a later-stamped one of the other topic, where the
    node applied it (its input thread merges the topics and applies what is stamped up to the
    JointState). Samples are held until one stamped REORDER_S later was read."""

    def __init__(self, source):
        self.source = source

    def samples(self):
        held: list[tuple] = []
        for order, (stamp, sample) in enumerate(self.source.samples()):
            heapq.heappush(held, (stamp, order, sample))
            while held[0][0] < stamp - REORDER_S:
                first, _, due = heapq.heappop(held)
                yield first, due
        while held:
            first, _, due = heapq.heappop(held)
            yield first, due

    @property
    def skipped(self):
        return self.source.skipped

    @property
    def problem(self):
        return self.source.problem


def _currents(recording):
    """(N, 3) water current per input: the one reported by the diagnostics nearest in log
    time (exactly its own for an input a diagnostics message was published for)."""
    tick_log = np.array([t[1] for t in recording.ticks])
    key = diagnostics_key('current')
    tick_current = np.array([decode_diagnostic(t[2].get(key, '[0, 0, 0]'))
                             for t in recording.ticks]).reshape(-1, 3)
    current = tick_current[_nearest(tick_log, recording.log)] if len(tick_log) else \
        np.zeros((len(recording.log), 3))
    by_stamp = {t[0]: c for t, c in zip(recording.ticks, tick_current)}
    for k, stamp in enumerate(recording.stamps.tolist()):
        if stamp in by_stamp:
            current[k] = by_stamp[stamp]
    return current


def _recompute(arm, recording):
    """measure name -> (N,) recomputed values for every accepted input sample."""
    current = _currents(recording)
    columns: dict[str, list] = {key: [] for key in COMPARED}
    for start, stop, values in locked_runs(recording.locked, len(recording.stamps)):
        folded = folded_arm(arm, values)
        for first in range(start, stop, BATCH):
            part = slice(first, min(first + BATCH, stop))
            motion = {name: values[part] for name, values in recording.motion.items()}
            result = scalar_columns(evaluate(folded, recording.q[part], recording.qd[part],
                                             current=current[part], **motion))
            for name in columns:
                columns[name].append(np.asarray(result[name]))
    return {name: np.concatenate(parts) for name, parts in columns.items()}


def _compare(measure, source, recorded, expected):
    d = Deviation(measure, source, count=len(recorded))
    if not len(recorded):
        return d
    recorded, expected = np.asarray(recorded), np.asarray(expected)
    if measure in BY_KEY and BY_KEY[measure].kind == FLAG:
        d.mismatches = int(np.sum(recorded.astype(bool) != expected.astype(bool)))
        return d
    recorded, expected = recorded.astype(float), expected.astype(float)
    undefined = np.isnan(expected)          # optional values: undefined on both sides or not
    d.mismatches = int(np.sum(undefined != np.isnan(recorded)))
    recorded, expected = recorded[~undefined], expected[~undefined]
    if not len(expected):
        return d
    error = np.abs(recorded - expected)
    scale = max(float(np.max(np.abs(expected))), TINY)
    d.max_abs = float(np.max(error)) if np.all(np.isfinite(error)) else float('inf')
    d.max_rel = d.max_abs / scale
    return d


def _closest_recent(log, values, input_log, expected):
    """For each Float64 (log time, value): the recomputed value of the input, among those
    received in [log - FLOAT_WINDOW_S, log + FLOAT_AHEAD_S], closest to it; NaN when there is
    none. Inputs are in log order."""
    lower = np.searchsorted(input_log, log - int(FLOAT_WINDOW_S * 1e9), side='left')
    upper = np.searchsorted(input_log, log + int(FLOAT_AHEAD_S * 1e9), side='right')
    closest = np.full(len(values), np.nan)
    for k, (lo, hi) in enumerate(zip(lower.tolist(), upper.tolist())):
        if hi > lo:
            distance = np.abs(expected[lo:hi] - values[k])
            if np.isfinite(distance).any():        # undefined values explain no message
                closest[k] = expected[lo + int(np.nanargmin(distance))]
    return closest


def check(bag, arm, topic='/joint_states', config=None, vehicle=None):
    """CheckReport of a recorded live run in `bag` for `arm`; `vehicle` (bag.vehicle.
    VehicleTopics): the node's vehicle inputs. Raises BagError on bad input."""
    config = config or OutputConfig.for_arm(arm)
    vehicle = vehicle if vehicle is not None and vehicle.used else None
    with vehicle_source(bag, vehicle) as source:
        states = VehicleStates(_StampOrdered(source), arm, vehicle) if source else None
        recording = _Recording(bag, topic, arm, config, states)
    return _report(bag, arm, config, recording)


def _report(bag, arm, config, recording):
    if not recording.ticks and recording.other_monitors:
        names = ', '.join(sorted(n[:-len(STATUS_TASK) - 2] for n in recording.other_monitors))
        raise BagContentError(f'{bag}: no diagnostics of node {config.prefix} (status '
                              f'{config.status_name!r}); the bag has those of {names}: give '
                              f'--node NAME and --namespace NS of the recorded node')
    report = CheckReport(rejected_inputs=recording.rejected)
    index_of = {stamp: k for k, stamp in enumerate(recording.stamps.tolist())}
    ticks = [t for t in recording.ticks if t[0] in index_of]
    report.ticks = len(ticks)
    report.unmatched_ticks = len(recording.ticks) - len(ticks)
    if not ticks:
        return report
    expected = _recompute(arm, recording)
    rows = np.array([index_of[t[0]] for t in ticks])
    used = sorted({t[2]['vehicle_inputs'] for t in ticks if t[2].get('vehicle_inputs')})
    if used and not recording.motion:
        raise BagOptionError(f'{bag}: the recorded node used vehicle inputs ({"; ".join(used)}): '
                             f'give their topics (--imu-topic, --odometry-topic) and the '
                             f"node's mounts, cutoff and timeout as replay takes them")
    vectors = [(diagnostics_key('q'), 'diagnostics vs input', recording.q),
               (diagnostics_key('qd'), 'diagnostics vs input', recording.qd)]
    vectors += [(diagnostics_key(name), 'diagnostics vs vehicle topics', values)
                for name, values in recording.motion.items()]
    for vector, source, inputs in vectors:
        keep = [i for i, t in enumerate(ticks) if vector in t[2]]
        recorded = np.array([decode_diagnostic(ticks[i][2][vector]) for i in keep])
        report.deviations.append(_compare(vector, source, recorded.ravel(),
                                          inputs[rows[keep]].ravel()))
    for name in COMPARED:
        keep = [i for i, t in enumerate(ticks) if name in t[2]]
        recorded = np.array([decode_diagnostic(ticks[i][2][name]) for i in keep])
        report.deviations.append(_compare(name, 'diagnostics', recorded,
                                          expected[name][rows[keep]]))
    topic_measure = {scalar_topic(config, s.key): s.key for s in config.topic_scalars}
    for float_topic, messages in recording.floats.items():
        if float_topic not in topic_measure or not messages:
            continue
        name = topic_measure[float_topic]
        log = np.array([m[0] for m in messages], dtype=np.int64)
        values = np.array([m[1] for m in messages])
        closest = _closest_recent(log, values, recording.log, expected[name])
        found = np.isfinite(closest)
        report.unassigned_floats += int(np.sum(~found))
        report.deviations.append(_compare(name, float_topic, values[found], closest[found]))
    return report


def _nearest(sorted_times, times):
    """Index into `sorted_times` of the nearest value for each of `times`."""
    right = np.clip(np.searchsorted(sorted_times, times), 0, len(sorted_times) - 1)
    left = np.clip(right - 1, 0, len(sorted_times) - 1)
    pick_left = np.abs(times - sorted_times[left]) <= np.abs(sorted_times[right] - times)
    return np.where(pick_left, left, right)
