"""Reading bags: opening and validating them, their topics, raw and deserialized messages.

Any bag `rosbags` reads is accepted: a rosbag2 directory (MCAP or SQLite3 storage), a bare
`.mcap` or `.db3` file, or a ROS 1 `.bag`. Damaged data anywhere becomes one BagReadError line
naming the bag. `JointStateSource` is the JointState topic of one bag for one arm, streamed as
units of serialized messages (decoded and sequenced as the node would by `samples`): for MCAP
storage the chunks of mcap's chunk index (`mcap_chunks`: split into messages where they are
decoded), for the others lists of messages read through rosbags.
"""
import os
import stat
from collections import Counter
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from ..files.atomic import file_kind
from ..inputs.joint_states import JointStateError
from .errors import BagContentError, BagError, BagReadError
from .mcap_chunks import McapChunk, topic_chunks

JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
MCAP_MAGIC = b'\x89MCAP0\r\n'     # the first and the last 8 bytes of an MCAP file
DEFAULT_CHUNK = 2048


def check_input(path):
    """BagReadError unless `path` is a regular file, or a directory (a rosbag2 bag) whose
    entries are regular files or directories: reading a FIFO or a device would block or never
    end."""
    try:
        mode = Path(path).stat().st_mode
    except FileNotFoundError:
        raise BagReadError(f'{path}: no such file or directory') from None
    except OSError as exc:
        raise BagReadError(f'{path}: {exc.strerror or exc}') from None
    if stat.S_ISDIR(mode):
        try:
            entries = [(e.name, e.stat().st_mode) for e in os.scandir(path)]
        except OSError as exc:
            raise BagReadError(f'{path}: {exc.strerror or exc}') from None
        for name, entry in entries:
            if not (stat.S_ISREG(entry) or stat.S_ISDIR(entry)):
                raise BagReadError(f'{path}: {name} in the bag directory is {file_kind(entry)}, '
                                   f'not a regular file')
    elif not stat.S_ISREG(mode):
        raise BagReadError(f'{path}: is {file_kind(mode)}, not a bag file or directory')


def open_bag(path):
    """An opened rosbags AnyReader for `path`; BagError for a missing path, a non-regular file
    (`check_input`) or not-a-bag."""
    check_input(path)
    try:
        reader = AnyReader([Path(path)])
        reader.open()
    except Exception as exc:    # rosbags raises many types on bad data (YAML, zstd, struct, ...)
        raise BagReadError(f'{path}: not a readable bag, or damaged / truncated '
                           f'({_reason(exc)}){_recovery_hint(path)}') from None
    return reader


def _recovery_hint(path):
    """For an MCAP file without its footer (a recording killed outright), how to finish it."""
    try:
        with Path(path).open('rb') as stream:
            head = stream.read(8)
            stream.seek(-8, os.SEEK_END)
            tail = stream.read(8)
    except OSError:
        return ''
    if head == MCAP_MAGIC and tail != MCAP_MAGIC:
        return f'; a recording cut short? `uwarm-manip record --recover {path}` finishes it'
    return ''


def _reason(exc):
    text = ' '.join(str(a) for a in exc.args) or type(exc).__name__
    return text.splitlines()[0] if text else type(exc).__name__


def _same_topic(a, b):
    """ROS 1 bags often store names without the leading slash: '/x' and 'x' are one topic."""
    return a.lstrip('/') == b.lstrip('/')


def topic_listing(reader):
    """'topic (type, N msgs)' for every topic of the bag, for error messages."""
    counts: Counter[str] = Counter()
    types: dict[str, str] = {}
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
        raise BagContentError(f'{path}: no topic {topic}; topics in the bag: '
                              f'{topic_listing(reader)}')
    wrong = sorted({c.msgtype for c in connections if c.msgtype != msgtype})
    if wrong:
        raise BagContentError(f'{path}: topic {topic} has type {", ".join(wrong)}, '
                              f'expected {msgtype}')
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


def iter_raw(reader, path, connections, start=None, stop=None):
    """(connection, log time ns, serialized message) of `connections` in log-time order, those
    with log time in [start, stop) when given (ns; rosbags seeks there through the MCAP chunk
    index, the SQLite3 index or the ROS 1 index); a truncated or corrupted bag becomes a
    BagError naming the bag."""
    try:
        yield from reader.messages(connections=connections, start=start, stop=stop)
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


def short_read(path, topic, counted, read):
    """The BagError for a bag whose index counts `counted` messages on `topic` of which only
    `read` could be read: rosbags skips some damaged records (zeroed bytes inside an MCAP
    chunk) without a word."""
    return BagReadError(f'{path}: damaged or truncated bag (its index counts {counted} '
                        f'messages on {topic}, {read} could be read)')


def nothing_usable(path, topic, rejections):
    """The BagError for a topic of the bag at `path` none of whose messages the node would
    accept (`rejections`: a samples.Rejections)."""
    return BagContentError(f'{path}: topic {topic}: no usable JointState message '
                           f'({rejections.summary()})')


class JointStateSource:
    """The JointState samples of one topic of one bag, for an arm's joints.

    Opening validates the bag and the topic and the first message (a bag whose joints are not
    the arm's fails at once, naming the joints it lacks and those it has). `raw_chunks()` then
    streams the serialized messages in units that `samples.decode_raw` decodes (a worker
    process may): an `mcap_chunks.McapChunk` (MCAP storage read chunk by chunk) or a list of at
    most `chunk_size` messages (read through rosbags). `complete()` checks, after the decoding,
    that the whole topic was read. Use as a context manager (closes the bag).
    """

    def __init__(self, path, topic, joint_names, chunk_size=DEFAULT_CHUNK):
        self.path, self.topic = str(path), topic
        self.joint_names = tuple(joint_names)
        self.chunk_size = chunk_size
        self.reader = open_bag(path)
        try:
            self.connections = topic_connections(self.reader, self.path, topic)
            self.message_count = sum(c.msgcount for c in self.connections)
            self.mcap_files = mcap_files(self.reader)
            self._summaries: dict = {}       # the MCAP files' summaries, read once
            self._check_first_message()
        except BaseException:
            self.reader.close()
            raise

    def _check_first_message(self):
        from ..ros.decoding import DamagedMessage, RawJointStates
        for unit in self.raw_chunks():
            raws = cdr_messages(unit, self.path, self.cdr)
            if not raws:
                continue                    # a chunk without messages of the topic
            try:
                RawJointStates(self.joint_names).decode(raws[0])
            except DamagedMessage as exc:
                raise damaged(self.path, exc) from None
            except JointStateError as exc:
                if exc.reason == 'missing_joint':
                    names = deserialize_raw(typestore(), raws[0], JOINT_STATE_TYPE).name
                    raise BagContentError(
                        f'{self.path}: topic {self.topic}: joints do not match the arm: '
                        f'{exc.problem}; the message has {", ".join(names) or "no names"}'
                    ) from None
            return

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.reader.close()

    def nothing_usable(self, rejections):
        """See `nothing_usable`."""
        return nothing_usable(self.path, self.topic, rejections)

    def raw_chunks(self, start=None, stop=None):
        """Units of serialized messages in log-time order (those with log time in [start,
        stop) ns when given), to be decoded by `samples.decode_raw` (in worker processes):
        McapChunks (of about `chunk_size` messages or more) where the bag is MCAP and its
        chunks follow one another in log time, else lists of at most `chunk_size` messages
        read through rosbags (which seeks to `start`
        through the SQLite3 index or the ROS 1 index)."""
        chunks = None
        if self.mcap_files is not None:
            topic = self.connections[0].topic
            try:
                chunks = topic_chunks(self.mcap_files, topic, JOINT_STATE_TYPE, start, stop,
                                      self.chunk_size, self._summaries)
            except Exception as exc:        # mcap raises many types on damaged data
                raise damaged(self.path, exc) from None
        if chunks is not None:
            yield from chunks
            return
        batch = []
        for _, _, raw in iter_raw(self.reader, self.path, self.connections, start, stop):
            batch.append(bytes(raw))
            if len(batch) == self.chunk_size:
                yield batch
                batch = []
        if batch:
            yield batch

    def complete(self, decoded):
        """The samples.Decoded of `raw_chunks()` (the whole topic), passed on; after the last,
        a BagError if fewer messages were read than the bag's index counts (see
        `short_read`)."""
        read = 0
        for part in decoded:
            read += part.read
            yield part
        if read != self.message_count:
            raise short_read(self.path, self.topic, self.message_count, read)

    @property
    def log_span(self):
        """(first, last) log time of the bag's messages, ns (every topic: the bag's index)."""
        return self.reader.start_time, self.reader.end_time

    @property
    def cdr(self):
        """True for rosbag2 (CDR) messages, False for ROS 1."""
        return self.reader.is2


def cdr_messages(unit, path, cdr=True):
    """The CDR-serialized JointStates of one unit of `JointStateSource.raw_chunks` (an McapChunk
    or a list of messages, ROS 1 ones when not `cdr`: converted to CDR by rosbags' type store,
    byte for byte, no message objects); damaged data raises BagReadError naming the bag
    `path`."""
    try:
        raws = unit.messages() if isinstance(unit, McapChunk) else unit
        if not cdr:
            store = typestore()
            raws = [bytes(store.ros1_to_cdr(raw, JOINT_STATE_TYPE)) for raw in raws]
    except Exception as exc:        # mcap and rosbags raise many types on damaged data
        raise damaged(path, exc) from None
    return raws


def mcap_files(reader):
    """The MCAP files of an open AnyReader of one bag, in order, where mcap can read its
    messages as they are stored (a bare .mcap file; a rosbag2 directory with MCAP storage,
    uncompressed or compressed by file, which rosbags has decompressed); None otherwise (SQLite3
    storage, a ROS 1 bag, messages compressed one by one)."""
    from rosbags.rosbag2.storage_mcap import McapReader
    if len(reader.readers) != 1 or not reader.is2:
        return None
    storage = getattr(reader.readers[0], 'storage', None)
    storages = getattr(storage, 'storages', [storage])
    metadata = getattr(storage, 'metadata', None)
    if getattr(metadata, 'compression_mode', None) == 'message' or not storages \
            or not all(isinstance(s, McapReader) for s in storages):
        return None
    return [str(s.path) for s in storages]


_STORES: dict[object, object] = {}
def typestore(cdr=True):
    """rosbags' type store (built once per process) for ROS 2 Jazzy (CDR; also the message
    definitions written into output bags), or ROS 1 Noetic."""
    key = Stores.ROS2_JAZZY if cdr else Stores.ROS1_NOETIC
    if key not in _STORES:
        _STORES[key] = get_typestore(key)
    return _STORES[key]
