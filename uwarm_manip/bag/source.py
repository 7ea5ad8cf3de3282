"""JointState samples from a bag, in chunks, validated like the live node validates them.

Any bag `rosbags` reads is accepted: a rosbag2 directory (MCAP or SQLite3 storage), a bare
`.mcap` or `.db3` file, or a ROS 1 `.bag`. Samples are matched to the arm's joints by their
JointState names (`Arm.joint_state_names`) through the node's own `joint_state_to_sample` (extra
joints such as a gripper are ignored) and a message without velocities gets the node's
finite-difference estimate, so replay sees exactly the samples the node would have evaluated.
The positions of the arm's locked joints (`Arm.locked`, a jaw) are taken from the messages that
carry them, as the node takes them (`LockedJointReader`). Messages the node would reject are
skipped and counted per reason.

Stamps: the JointState header stamp, kept as integer nanoseconds (`stamp_ns`) for output and as
the node's float seconds (`sec + nanosec * 1e-9`) for velocity differencing.
"""
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs.joint_states import (JointStateError, LockedJointReader, VelocityEstimator,
                                   joint_state_to_sample)
from .errors import BagContentError, BagError, BagReadError

JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
DEFAULT_CHUNK = 2048


@dataclass
class SampleChunk:
    """Consecutive accepted samples: stamp_ns (N,) int64 header stamps, q, qd (N, n) in the
    arm's joint order (rad | m, rad/s | m/s), qd_from_message (N,) bool (False: the node's
    finite-difference estimate), first_index the running index of row 0 among all accepted
    samples of the bag, rejections the skip counts up to the end of this chunk."""
    stamp_ns: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qd_from_message: np.ndarray
    first_index: int
    rejections: dict = field(default_factory=dict)
    last_rejection: str = ''
    seconds: np.ndarray = None      # the node's float stamps (decoded in a worker only)
    first_rejection: str = ''
    locked: np.ndarray = None       # (N, k) the arm's locked joint values per sample, or None

    def __len__(self):
        return len(self.stamp_ns)

    def runs(self):
        """See `locked_runs`."""
        return locked_runs(self.locked, len(self))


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


@dataclass
class Rejections:
    """Messages skipped because the node would reject them: counts per reason and the first
    problem seen (for the summary line)."""
    counts: Counter = field(default_factory=Counter)
    first: str = ''

    last: str = ''

    def add(self, error):
        if not self.counts:
            self.first = str(error)
        self.last = str(error)
        self.counts[error.reason] += 1

    def merge(self, counts, first, last):
        """Add the rejections of a chunk decoded elsewhere."""
        if not counts:
            return
        if not self.counts:
            self.first = first
        self.last = last
        self.counts.update(counts)

    @property
    def total(self):
        return sum(self.counts.values())

    def summary(self):
        parts = ', '.join(f'{n} {reason}' for reason, n in sorted(self.counts.items()))
        return f'{self.total} JointState message(s) skipped ({parts}); first: {self.first}'


def open_bag(path):
    """An opened rosbags AnyReader for `path`; BagError for a missing path or not-a-bag."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    bag = Path(path)
    if not bag.exists():
        raise BagReadError(f'{path}: no such file or directory')
    try:
        reader = AnyReader([bag])
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError, IndexError) as exc:
        raise BagReadError(f'{path}: not a readable bag, or damaged / truncated '
                       f'({_reason(exc)})') from None
    return reader


def _reason(exc):
    text = ' '.join(str(a) for a in exc.args) or type(exc).__name__
    return text.splitlines()[0] if text else type(exc).__name__


def _same_topic(a, b):
    """ROS 1 bags often store names without the leading slash: '/x' and 'x' are one topic."""
    return a.lstrip('/') == b.lstrip('/')


def topic_listing(reader):
    """'topic (type, N msgs)' for every topic of the bag, for error messages."""
    counts = Counter()
    types = {}
    for con in reader.connections:
        counts[con.topic] += con.msgcount
        types[con.topic] = con.msgtype
    if not counts:
        return 'none'
    return ', '.join(f'{t} ({types[t]}, {counts[t]} msgs)' for t in sorted(counts))


def topic_connections(reader, path, topic, msgtype=JOINT_STATE_TYPE):
    """The connections of `topic` in the bag; BagError if the topic is absent (listing the
    topics there are), has another message type, or holds no messages."""
    connections = [c for c in reader.connections if _same_topic(c.topic, topic)]
    if not connections:
        raise BagContentError(f'{path}: no topic {topic}; topics in the bag: {topic_listing(reader)}')
    wrong = sorted({c.msgtype for c in connections if c.msgtype != msgtype})
    if wrong:
        raise BagContentError(f'{path}: topic {topic} has type {", ".join(wrong)}, expected {msgtype}')
    if sum(c.msgcount for c in connections) == 0:
        raise BagContentError(f'{path}: topic {topic} holds no messages (empty bag)')
    return connections


# Fast-CDR (rclpy, rclcpp) aligns an empty float64 sequence at the end of a message, e.g. a
# JointState without efforts, leaving 4 trailing padding bytes; rosbags 0.11.9 accepts at most
# 3 and calls the message a size mismatch. Up to 7 bytes (one 8-byte alignment) are padding.
MAX_CDR_TRAILING_PADDING = 7


def deserialize_raw(store, raw, msgtype, cdr=True):
    """One serialized message (CDR, or ROS 1 when not `cdr`) with a rosbags type store,
    accepting Fast-CDR's trailing alignment padding."""
    if not cdr:
        return store.deserialize_ros1(raw, msgtype)
    try:
        return store.deserialize_cdr(raw, msgtype)
    except Exception:
        if len(raw) < 4:
            raise
        msgdef = store.get_msgdef(msgtype)
        func = msgdef.deserialize_cdr_le if raw[1] else msgdef.deserialize_cdr_be
        message, end = func(memoryview(raw)[4:], 0, msgdef.cls, store)
        if len(raw) - 4 - end > MAX_CDR_TRAILING_PADDING:
            raise
        return message


def deserialize(reader, raw, msgtype):
    """A message of an open AnyReader (see deserialize_raw)."""
    return deserialize_raw(reader.typestore, raw, msgtype, cdr=reader.is2)


def damaged(path, exc):
    """The BagError for damaged data met while reading `path`."""
    return BagReadError(f'{path}: damaged or truncated bag ({_reason(exc)})')


def iter_raw(reader, path, connections):
    """(connection, log time ns, serialized message) of `connections` in log-time order; a
    truncated or corrupted bag becomes a BagError naming the bag."""
    try:
        yield from reader.messages(connections=connections)
    except BagError:
        raise
    except Exception as exc:  # rosbags raises many types on damaged data (struct, zstd, sqlite)
        raise damaged(path, exc) from None


def iter_messages(reader, path, connections, with_connection=False):
    """(log time ns, deserialized message) of `connections` in log-time order (with
    `with_connection`: (connection, log time, message)); damaged data is a BagError."""
    for con, log_ns, raw in iter_raw(reader, path, connections):
        try:
            msg = deserialize(reader, raw, con.msgtype)
        except Exception as exc:
            raise damaged(path, exc) from None
        yield (con, log_ns, msg) if with_connection else (log_ns, msg)


class JointStateDecoder:
    """JointState message -> (stamp_ns, q, qd or None, stamp seconds) exactly as the node
    validates it, with a fast path for the common case (the same joint-name list as the
    previous message, already validated).

    The fast path only skips work whose outcome is known: names already validated by
    `joint_state_to_sample`, array lengths equal, values finite; anything else goes through
    `joint_state_to_sample` itself, so both paths return and reject the same things.
    """

    def __init__(self, joint_names):
        self._to_sample = joint_state_to_sample
        self.error = JointStateError
        self.joint_names = tuple(joint_names)
        self._names = None          # last validated name list (a list, compared with ==)
        self._index = None

    def __call__(self, msg):
        names = msg.name
        stamp = msg.header.stamp
        q = qd = None
        if names == self._names and len(msg.position) == len(names):
            position = np.asarray(msg.position, dtype=float)[self._index]
            nvel = len(msg.velocity)
            if np.isfinite(position).all() and nvel in (0, len(names)) \
                    and len(msg.effort) in (0, len(names)):
                velocity = None
                if nvel:
                    velocity = np.asarray(msg.velocity, dtype=float)[self._index]
                    if not np.isfinite(velocity).all():
                        position = None
                if position is not None:
                    q, qd = position, velocity
        if q is None:
            q, qd, _ = self._to_sample(msg, self.joint_names)
            self._names = list(names)
            lookup = {name: k for k, name in enumerate(self._names)}
            self._index = np.array([lookup[n] for n in self.joint_names], dtype=np.intp)
        seconds = stamp.sec + stamp.nanosec * 1e-9     # the node's time_to_seconds
        return stamp.sec * 1_000_000_000 + stamp.nanosec, q, qd, seconds


class SampleExtractor:
    """JointStateDecoder + the node's VelocityEstimator: message -> (stamp_ns, q, qd,
    qd_from_message) in message order; raises JointStateError like the node's validation.
    With `locked` (an arm's LockedJoints), `locked_values` holds the locked joints' values
    after each accepted message, as the node keeps them."""

    def __init__(self, joint_names, locked=()):
        self.decode = JointStateDecoder(joint_names)
        self._error = self.decode.error
        self.estimator = VelocityEstimator(len(joint_names))
        self._locked = LockedJointReader(locked) if locked else None
        self.locked_values = ()

    def __call__(self, msg):
        stamp_ns, q, qd, seconds = self.decode(msg)
        qd, source = self.estimator.update(q, qd, seconds)
        if self._locked is not None:
            self._locked.update(msg)
            self.locked_values = self._locked.values
        return stamp_ns, q, qd, source == 'message'


class JointStateSource:
    """The JointState samples of one topic of one bag, for an arm's joints.

    Opening validates the bag and the topic and the first message (a bag whose joints are not
    the arm's fails at once, naming the joints it lacks and those it has). `chunks()` then
    streams SampleChunks of at most `chunk_size` samples; rejected messages are skipped and
    counted in `rejections`. Use as a context manager (closes the bag).
    """

    def __init__(self, path, topic, joint_names, chunk_size=DEFAULT_CHUNK, locked=()):
        self.path, self.topic = str(path), topic
        self.joint_names = tuple(joint_names)
        self.locked = tuple(locked)
        self.chunk_size = chunk_size
        self.rejections = Rejections()
        self.reader = open_bag(path)
        try:
            self.connections = topic_connections(self.reader, self.path, topic)
            self.message_count = sum(c.msgcount for c in self.connections)
            self._check_first_message()
        except BaseException:
            self.reader.close()
            raise

    def _check_first_message(self):
        for _, msg in iter_messages(self.reader, self.path, self.connections):
            try:
                joint_state_to_sample(msg, self.joint_names)
            except JointStateError as exc:
                if exc.reason == 'missing_joint':
                    raise BagContentError(
                        f'{self.path}: topic {self.topic}: joints do not match the arm: '
                        f'{exc.problem}; the message has {", ".join(msg.name) or "no names"}'
                    ) from None
            return

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.reader.close()

    def chunks(self):
        """SampleChunks in log-time order (the order the node would have received them)."""
        extract = SampleExtractor(self.joint_names, self.locked)
        error = extract._error
        n = len(self.joint_names)
        size = self.chunk_size
        stamps = np.empty(size, dtype=np.int64)
        q, qd = np.empty((size, n)), np.empty((size, n))
        given = np.empty(size, dtype=bool)
        locked = np.empty((size, len(self.locked))) if self.locked else None
        fill, index = 0, 0

        def chunk(rows):
            return SampleChunk(stamps[:rows].copy(), q[:rows].copy(), qd[:rows].copy(),
                               given[:rows].copy(), index, dict(self.rejections.counts),
                               self.rejections.last,
                               locked=None if locked is None else locked[:rows].copy())

        for _, msg in iter_messages(self.reader, self.path, self.connections):
            try:
                stamps[fill], q[fill], qd[fill], given[fill] = extract(msg)
            except error as exc:
                self.rejections.add(exc)
                continue
            if locked is not None:
                locked[fill] = extract.locked_values
            fill += 1
            if fill == size:
                yield chunk(fill)
                index += fill
                fill = 0
        if fill:
            yield chunk(fill)
        if index + fill == 0:
            raise self.nothing_usable()

    def nothing_usable(self):
        """The BagError for a topic none of whose messages the node would accept."""
        return BagContentError(f'{self.path}: topic {self.topic}: no usable JointState message '
                        f'({self.rejections.summary()})')

    def raw_chunks(self):
        """Lists of at most `chunk_size` serialized messages in log-time order, to be decoded
        by `decode_raw_chunk` (in worker processes)."""
        batch = []
        for _, _, raw in iter_raw(self.reader, self.path, self.connections):
            batch.append(bytes(raw))
            if len(batch) == self.chunk_size:
                yield batch
                batch = []
        if batch:
            yield batch

    @property
    def cdr(self):
        """True for rosbag2 (CDR) messages, False for ROS 1."""
        return self.reader.is2


_STORES = {}
_DECODERS = {}


def typestore(cdr=True):
    """rosbags' type store (built once per process) for ROS 2 Jazzy (CDR; also the message
    definitions written into output bags), or ROS 1 Noetic."""
    from rosbags.typesys import Stores, get_typestore
    key = Stores.ROS2_JAZZY if cdr else Stores.ROS1_NOETIC
    if key not in _STORES:
        _STORES[key] = get_typestore(key)
    return _STORES[key]


def decode_raw_chunk(raws, joint_names, path, cdr=True):
    """Serialized JointStates -> a SampleChunk (first_index 0) with `seconds`, the rows whose
    message had no velocities marked in qd_from_message (their qd is NaN until
    `fill_velocities`), and the chunk's rejections. Damaged data raises BagError."""
    store = typestore(cdr)
    decode = _DECODERS.setdefault(tuple(joint_names), JointStateDecoder(joint_names))
    rejections = Rejections()
    n, size = len(joint_names), len(raws)
    stamps = np.empty(size, dtype=np.int64)
    seconds = np.empty(size)
    q, qd = np.empty((size, n)), np.full((size, n), np.nan)
    given = np.ones(size, dtype=bool)
    fill = 0
    for raw in raws:
        try:
            msg = deserialize_raw(store, raw, JOINT_STATE_TYPE, cdr)
        except Exception as exc:
            raise damaged(path, exc) from None
        try:
            stamps[fill], q[fill], velocity, seconds[fill] = decode(msg)
        except decode.error as exc:
            rejections.add(exc)
            continue
        if velocity is None:
            given[fill] = False
        else:
            qd[fill] = velocity
        fill += 1
    return SampleChunk(stamps[:fill], q[:fill], qd[:fill], given[:fill], 0,
                       dict(rejections.counts), rejections.last, seconds[:fill],
                       rejections.first)


def fill_velocities(estimator, chunk):
    """Run the node's VelocityEstimator over a decoded chunk in order: rows without message
    velocities get the estimate; a chunk with velocities throughout only moves the
    estimator's state to its last sample (what updating with every row would leave)."""
    if not len(chunk):
        return
    if chunk.qd_from_message.all():
        estimator.update(chunk.q[-1], chunk.qd[-1], chunk.seconds[-1])
        return
    for k in range(len(chunk)):
        given = chunk.qd_from_message[k]
        chunk.qd[k], _ = estimator.update(chunk.q[k], chunk.qd[k] if given else None,
                                          chunk.seconds[k])
