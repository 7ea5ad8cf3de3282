"""JointState samples of a bag exactly as the live node sees them, in two steps.

1. `decode_raw`: each serialized message on its own, in any process — validated by the
   node's compiled decoder (`ros.decoding`) with the node's default input limits (extra
   joints such as a gripper ignored; messages the node would reject skipped and counted per
   reason), q and, when the message has them, qd in the arm's joint order, the stamp, and
   the locked joints' values the message carries.
2. `Sequencer`: the chunks in log-time order, with the node's per-message state — the
   finite-difference velocity of messages without velocities (`VelocityEstimator`, which
   refuses implausible differences as the node does), the locked joints' values kept from
   message to message, the running sample index and rejection counts.

Stamps: the JointState header stamp, kept as integer nanoseconds (`stamp_ns`) for output and as
the node's float seconds (`sec + nanosec * 1e-9`) for velocity differencing.
"""
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from ..inputs.joint_states import DEFAULT_LIMITS, JointStateError, VelocityEstimator
from .source import cdr_messages, damaged
from .vehicle import VehicleRows


@dataclass
class Rejections:
    """Messages skipped because the node would reject them: counts per reason, the first and
    the last problem seen (for the summary line and the diagnostics)."""
    counts: Counter = field(default_factory=Counter)
    first: str = ''
    last: str = ''

    def add(self, error):
        if not self.counts:
            self.first = str(error)
        self.last = str(error)
        self.counts[error.reason] += 1

    def merge(self, other):
        """Add the rejections counted elsewhere (a later stretch of the same bag)."""
        if not other.counts:
            return
        if not self.counts:
            self.first = other.first
        self.last = other.last
        self.counts.update(other.counts)

    @property
    def total(self):
        return sum(self.counts.values())

    def summary(self):
        parts = ', '.join(f'{n} {reason}' for reason, n in sorted(self.counts.items()))
        return f'{self.total} JointState message(s) skipped ({parts}); first: {self.first}'


@dataclass
class Decoded:
    """One chunk's accepted messages, each on its own: stamp_ns (N,) int64, seconds (N,) the
    node's float stamps, q (N, n), qd (N, n) (NaN rows where `qd_given` is False: the message
    had no velocities), locked (N, k) the locked joints' carried values (NaN: not carried) or
    None for an arm without locked joints, rejections of the chunk, accepted (N,) the index of
    each accepted message among the chunk's messages, read the chunk's messages (accepted or
    not)."""
    stamp_ns: np.ndarray
    seconds: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qd_given: np.ndarray
    locked: np.ndarray | None
    rejections: Rejections
    accepted: np.ndarray
    read: int = 0

    def __len__(self):
        return len(self.stamp_ns)


def decode_raw(unit, joint_names, locked, path, cdr=True):
    """One unit of `JointStateSource.raw_chunks` (an McapChunk, or a list of serialized
    JointStates: CDR, or ROS 1 when not `cdr`) -> Decoded, by the compiled decoder
    (`ros.decoding`: no Python message objects; ROS 1 messages converted to CDR first, see
    `source.cdr_messages`); damaged data raises BagReadError naming the bag `path`."""
    from ..ros.decoding import DamagedMessage, RawJointStates
    raws = cdr_messages(unit, path, cdr)
    key = (tuple(joint_names), tuple(locked))
    decoder = _DECODERS.get(key)
    if decoder is None:
        decoder = _DECODERS[key] = RawJointStates(joint_names, locked)
    accepted, stamp_ns, seconds, q, qd, given, carried, problems = decoder.decode_many(raws)
    rejections = Rejections()
    for _, problem in problems:
        if isinstance(problem, DamagedMessage):
            raise damaged(path, problem)
        rejections.add(problem)
    return Decoded(stamp_ns.astype(np.int64), seconds, q, qd, given,
                   carried if locked else None, rejections, accepted.astype(np.intp),
                   len(raws))


_DECODERS: dict = {}          # (joint names, locked joints) -> RawJointStates of this process


@dataclass
class SampleChunk:
    """Consecutive accepted samples in the node's order: stamp_ns (N,) int64 header stamps,
    q, qd (N, n) in the arm's joint order (rad | m, rad/s | m/s), qd_from_message (N,) bool
    (False: the node's finite-difference estimate), first_index the running index of row 0
    among all accepted samples of the bag, rejections / last_rejection the skip counts and the
    last problem up to the end of this chunk, locked (N, k) the arm's locked joint values per
    sample (None without locked joints), accepted (N,) the index of each sample among the
    chunk's messages, vehicle the vehicle's motion per sample (a bag.vehicle.VehicleRows; None:
    a still base with the arm file's gravity)."""
    stamp_ns: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qd_from_message: np.ndarray
    first_index: int
    rejections: dict = field(default_factory=dict)
    last_rejection: str = ''
    locked: np.ndarray | None = None
    accepted: np.ndarray | None = None
    vehicle: VehicleRows | None = None

    def __len__(self):
        return len(self.stamp_ns)

    def part(self, start, stop):
        """Rows start..stop-1 as a SampleChunk of their own, with this chunk's rejection counts
        (its samples' diagnostics report them)."""
        rows = slice(start, stop)
        return replace(self, stamp_ns=self.stamp_ns[rows], q=self.q[rows], qd=self.qd[rows],
                       qd_from_message=self.qd_from_message[rows],
                       first_index=self.first_index + start,
                       locked=None if self.locked is None else self.locked[rows],
                       accepted=None if self.accepted is None else self.accepted[rows],
                       vehicle=None if self.vehicle is None else self.vehicle.part(rows))

    def runs(self):
        """See `locked_runs`."""
        return locked_runs(self.locked, len(self))


class Sequencer:
    """Decoded chunks, in log-time order -> SampleChunks: the node's velocity estimate for
    messages without velocities, the locked joints' values kept from message to message (a
    joint a message does not carry keeps its last value, from the arm's locked values at the
    start), the running sample index and rejection counts (`rejections`), and with `vehicle`
    (a bag.vehicle.VehicleStates) the vehicle's motion at each sample's stamp. A message whose
    positions difference into an implausible velocity is dropped and counted, as the node
    does."""

    def __init__(self, dof, locked=(), vehicle=None):
        self.vehicle = vehicle
        self.estimator = VelocityEstimator(dof)
        self._locked = np.array([j.value for j in locked], dtype=float)
        self.index = 0
        self.rejections = Rejections()

    def __call__(self, decoded):
        self.rejections.merge(decoded.rejections)
        qd = decoded.qd
        keep = np.ones(len(decoded), dtype=bool)
        if len(decoded) and decoded.qd_given.all():
            # every row carries its velocity: the estimator only moves to the last sample
            self.estimator.update(decoded.q[-1], qd[-1], decoded.seconds[-1])
        elif len(decoded):
            qd = qd.copy()
            for k in range(len(decoded)):
                given = decoded.qd_given[k]
                try:
                    qd[k], _ = self.estimator.update(decoded.q[k], qd[k] if given else None,
                                                     decoded.seconds[k])
                except JointStateError as exc:
                    self.rejections.add(exc)
                    keep[k] = False
        rows = slice(None) if keep.all() else keep
        locked = None
        if decoded.locked is not None:
            locked = decoded.locked[rows].copy()
            for k in range(len(locked)):          # carry the last value where none came
                row = locked[k]
                missing = np.isnan(row)
                row[missing] = self._locked[missing]
                self._locked = row
        vehicle = self.vehicle(decoded.seconds[rows]) if self.vehicle is not None else None
        chunk = SampleChunk(decoded.stamp_ns[rows], decoded.q[rows], qd[rows],
                            decoded.qd_given[rows], self.index, dict(self.rejections.counts),
                            self.rejections.last, locked, decoded.accepted[rows], vehicle)
        self.index += len(chunk)
        return chunk

    def restart_counts(self):
        """Count samples and rejections from zero again, keeping the per-message state (the
        velocity estimate, the locked joints' values): for a time range of a bag whose
        preceding messages were sequenced only to reach that state (see `history_free`)."""
        self.index = 0
        self.rejections = Rejections()


def history_free(decoded, max_speed=DEFAULT_LIMITS.joint_speed):
    """True when a new Sequencer that has been given `decoded` (accepted messages of one stretch
    of a bag, in order) is in the same state as any Sequencer given the same messages after
    any others: from there on both give the same samples, so a time range of a bag can start
    from a short stretch before it exactly as the whole bag would.

    The state is the VelocityEstimator's (its reference (q, stamp) and its estimate) and the
    locked joints' last carried values. After any message the reference stamp is that
    message's stamp; a message with velocities sets both reference and estimate; a message at a
    stamp other than its predecessor's sets the reference, and the next one at a later stamp
    then sets the estimate from it unless that difference is implausible (beyond
    `max_speed`, the Sequencer's limit: then the estimate is kept). So the estimator forgets its
    past at a message carrying velocities, or at rows k-1, k (k >= 2 within `decoded`) with
    t[k-2] != t[k-1] < t[k] and a plausible difference; the locked values once every locked
    joint has been carried from there on. A sufficient test: False may only mean "read further
    back"."""
    t = decoded.seconds
    forgets = decoded.qd_given.copy()
    if len(t) >= 3:
        with np.errstate(divide='ignore', invalid='ignore'):
            speed = np.max(np.abs(np.diff(decoded.q[1:], axis=0)), axis=1) / (t[2:] - t[1:-1])
        forgets[2:] |= (t[2:] > t[1:-1]) & (t[1:-1] != t[:-2]) & (speed <= max_speed)
    if not forgets.any():
        return False
    if decoded.locked is None:
        return True
    # Rows before the first forgetting one may be refused after some pasts and not others, and
    # a refused row carries no locked value; from it on every past refuses the same rows: find
    # them with a fresh estimator started there.
    first = int(np.argmax(forgets))
    start = first if decoded.qd_given[first] else first - 1
    estimator, kept = VelocityEstimator(decoded.q.shape[1]), []
    for k in range(start, len(t)):
        try:
            estimator.update(decoded.q[k], decoded.qd[k] if decoded.qd_given[k] else None, t[k],
                             max_speed)
            kept.append(k >= first)
        except JointStateError:
            kept.append(False)
    carried = decoded.locked[start:][np.array(kept)]
    return bool(np.all(np.any(~np.isnan(carried), axis=0)))


def locked_runs(locked, count):
    """(start, stop, values) of the stretches of equal rows of `locked` ((N, k) locked-joint
    values per sample; values a tuple); one stretch (0, count, None) when `locked` is None."""
    if locked is None or not count:
        yield 0, count, None
        return
    change = np.flatnonzero(np.any(locked[1:] != locked[:-1], axis=1)) + 1
    edges = [0, *change.tolist(), count]
    for start, stop in zip(edges[:-1], edges[1:]):
        yield start, stop, tuple(locked[start].tolist())


def folded_arm(arm, values):
    """`arm` with its locked joints at `values` (a row of locked_runs; None = as it is)."""
    if values is None:
        return arm
    return arm.with_locked({j.name: v for j, v in zip(arm.locked, values)})
