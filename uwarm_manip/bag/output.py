"""Output checks and rosbag2 MCAP writing through rosbags.

Every tool but `record` writes through `atomic_files.AtomicOutputs`, so no half-written output
is ever left behind. MCAP output is a single `.mcap` file as rosbag2 (Jazzy) writes it:
rosbags' rosbag2 writer (storage MCAP, metadata version 9: channel QoS metadata, message
definitions and the rosbag2 metadata record inside the file), moved out of its bag directory
(`McapBagWriter`, whose storage is the mcap library's C++ writer, `ros._codec.McapFile`, which
takes a whole `ros.encoding.MessageBatch` in one call). `record` writes the same file where
it was asked to, as it goes (`RecordingWriter`: rosbags' writer on the same C++ writer, chunks
flushed regularly), so a recording killed outright keeps what was flushed and `recover_mcap`
can finish it.
"""
import contextlib
import os
import threading
import time
from pathlib import Path

import numpy as np
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.interfaces import (
    MessageDefinitionFormat,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import parse_qos

from ..files.atomic import AtomicOutputs, output_problem, remove_path
from .errors import BagContentError, BagOutputError, BagReadError
from .salvage import McapSalvage
from .source import MCAP_MAGIC, check_input, typestore

MCAP_SUFFIX = '.mcap'
FLUSH_PERIOD_S = 1.0          # a recording's open chunk is written out at least this often
RECORD_CHUNK_BYTES = 1 << 20  # and whenever it holds this much (also replay's chunks)
LIBRARY = 'uwarm_manip (mcap-cpp writer)'    # the MCAP header's library


def check_mcap_target(path, option, inputs=(), others=()):
    """A usable MCAP output path: ends in .mcap, and `check_target`."""
    if not str(path).endswith(MCAP_SUFFIX):
        raise BagOutputError(f'{option} {path}: an MCAP output file name must end in {MCAP_SUFFIX}')
    check_target(path, option, inputs, others)


def check_target(path, option, inputs=(), others=()):
    """BagOutputError unless `path` can be written (files.atomic.output_problem: its folder
    exists and is writable, it is no device, FIFO or directory, not one of `inputs` nor of the
    `others` outputs)."""
    problem = output_problem(path, inputs, others)
    if problem:
        raise BagOutputError(f'{option} {path}: {problem}')


def rosbags_qos(profile):
    """rclpy QoSProfile -> rosbags Qos (the offered_qos_profiles metadata), enums by name."""
    def enum(kind, value):
        return kind.__members__.get(getattr(value, 'name', str(value)).upper(), kind.UNKNOWN)

    def duration(value):
        return QosTime(*divmod(int(value.nanoseconds), 1_000_000_000))

    return Qos(enum(QosHistory, profile.history), int(profile.depth),
               enum(QosReliability, profile.reliability), enum(QosDurability, profile.durability),
               duration(profile.deadline), duration(profile.lifespan),
               enum(QosLiveliness, profile.liveliness),
               duration(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))


class _CompiledMcap:
    """rosbags' storage-writer interface (add_msgtype, add_connection, write, close, abort) on
    the mcap library's C++ writer (`ros._codec.McapFile`): one MCAP file at `path` (refused if
    it exists), uncompressed chunks of about RECORD_CHUNK_BYTES as rosbags' own MCAP storage
    writes them; `write_many` writes a MessageBatch in one call, `flush` writes out the open
    chunk (a recording's file then keeps what came so far). `close` adds the rosbag2 metadata
    record, the summary and the footer, as rosbags' own MCAP storage does; `abort` leaves the
    file as far as it was written."""

    def __init__(self, path):
        from ..ros import _codec  # type: ignore[attr-defined]  # compiled, no stubs
        self.path = Path(path)
        self._file = _codec.McapFile(str(self.path), 'ros2', LIBRARY, RECORD_CHUNK_BYTES)
        self._schemas, self.channels = {}, {}

    def add_msgtype(self, connection):
        encoding = ('ros2msg' if connection.msgdef.format == MessageDefinitionFormat.MSG
                    else 'ros2idl')
        self._schemas[connection.msgtype] = self._file.add_schema(
            connection.msgtype, encoding, connection.msgdef.data.encode())

    def add_connection(self, connection, offered_qos_profiles):
        self.channels[connection.id] = self._file.add_channel(
            connection.topic, connection.ext.serialization_format,
            self._schemas[connection.msgtype], {'offered_qos_profiles': offered_qos_profiles})

    def write(self, connection, timestamp, data):
        self._file.write(self.channels[connection.id], int(timestamp), data)

    def write_many(self, channels, stamp_ns, data, ends):
        self._file.write_many(channels, stamp_ns, data, ends)

    def flush(self):
        self._file.flush()

    def close(self, version, metadata):
        self._file.write_metadata('rosbag2', {'serialized_metadata': metadata})
        self._file.close()

    def abort(self):
        self._file.abort()


class _BatchWriter(Writer):
    """rosbags' rosbag2 Writer (it keeps the counts and writes the metadata) on _CompiledMcap,
    with `write_batch`."""

    def open(self):
        self.path.mkdir(mode=0o755)
        self.storage = _CompiledMcap(self.path / f'{self.path.name}.mcap')

    def write_batch(self, connections, batch):
        """The messages of `batch` (a ros.encoding.MessageBatch), topic index k on
        connections[k]."""
        if not len(batch):
            return
        assert isinstance(self.storage, _CompiledMcap)
        ids = np.asarray([self.storage.channels[c.id] for c in connections], dtype=np.uint16)
        self.storage.write_many(ids[batch.topic], batch.stamp_ns, batch.data, batch.ends)
        for connection, count in zip(connections,
                                     np.bincount(batch.topic, minlength=len(connections))):
            self.counts[connection.id] += int(count)
        self.min_timestamp = min(self.min_timestamp, int(batch.stamp_ns.min()))
        self.max_timestamp = max(self.max_timestamp, int(batch.stamp_ns.max()))


class McapBagWriter:
    """Serialized (CDR) messages -> one rosbag2 MCAP file.

    `staging` is a scratch directory name (from AtomicOutputs.scratch); `close(target)` finishes
    the file and moves it to `target` (a temporary name from AtomicOutputs.add)."""

    def __init__(self, staging):
        self._dir = Path(staging)
        self._dir.mkdir()
        self._writer = _BatchWriter(self._dir / 'bag', version=9,
                                    storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections = {}
        self._batch_topics: tuple[tuple | None, list] = None, []

    def add_topic(self, topic, msgtype, qos=(), definition=None):
        """Declare a topic (ROS type name 'pkg/msg/Type', rosbags Qos list). `definition`:
        msgtype's (ros2msg text, RIHS01 hash) (`ros.message_definitions`); None: rosbags' ROS 2
        Jazzy type store's (loaded on first use)."""
        msgdef, rihs01 = definition or (None, None)
        store = None if definition else _known_type(typestore(), topic, msgtype)
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=store, msgdef=msgdef, rihs01=rihs01,
            offered_qos_profiles=list(qos))

    def write(self, topic, stamp_ns, data):
        self._writer.write(self._connections[topic], int(stamp_ns), data)

    def write_batch(self, batch):
        """Every message of a ros.encoding.MessageBatch (its topics declared), in one call."""
        topics, connections = self._batch_topics
        if topics is not batch.topics and topics != batch.topics:
            connections = [self._connections[topic] for topic in batch.topics]
            self._batch_topics = batch.topics, connections
        self._writer.write_batch(connections, batch)

    def close(self, target):
        """Finish the file (summary, indexes, metadata) and move it to `target`."""
        self._writer.close()
        (self._dir / 'bag' / 'bag.mcap').replace(target)

    def abort(self):
        with contextlib.suppress(Exception):   # already failing; the staging directory goes anyway
            self._writer.abort()


def _known_type(store, topic, msgtype):
    """`store` (rosbags' Jazzy type store), or BagContentError for `topic` unless it knows
    `msgtype`."""
    if msgtype not in store.types:
        raise BagContentError(f'topic {topic}: message type {msgtype} is not known to rosbags '
                              f'(ROS 2 Jazzy standard messages only)')
    return store


def _streaming_writer(staging, target):
    """A rosbags rosbag2 Writer whose storage is a _CompiledMcap at `target`; its metadata.yaml
    goes to the `staging` directory (a scratch name: the .mcap file carries the same
    metadata)."""
    class StreamingWriter(Writer):
        def open(self):
            self.path.mkdir(mode=0o755)
            self.storage = _CompiledMcap(target)

    return StreamingWriter(staging, version=9, storage_plugin=StoragePlugin.MCAP)


class RecordingWriter:
    """Serialized (CDR) messages -> a rosbag2 MCAP file at `target`, written as they come (the
    file exists from the start; `record` refuses an existing one): the open chunk is flushed
    when it holds RECORD_CHUNK_BYTES, and by `flush_if_due()` once FLUSH_PERIOD_S passed since
    the last flush. `close()` finishes the file (summary, footer); a process killed before
    leaves a file without them, which `recover_mcap` finishes. Thread safe (messages come from
    the executor, flushes from the main thread). `staging` is a scratch directory name."""

    def __init__(self, target, staging):
        self._store = typestore()
        self._dir = Path(staging)
        self._writer = _streaming_writer(self._dir, target)
        self._writer.open()
        self._connections = {}
        self._lock = threading.Lock()
        self._flushed = time.monotonic()

    def add_topic(self, topic, msgtype, qos=()):
        """Declare a topic (ROS type name 'pkg/msg/Type', rosbags Qos list)."""
        _known_type(self._store, topic, msgtype)
        with self._lock:
            self._connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=self._store, offered_qos_profiles=list(qos))

    def write(self, topic, stamp_ns, data):
        with self._lock:
            self._writer.write(self._connections[topic], int(stamp_ns), data)

    def flush_if_due(self, now=None):
        """Write out the open chunk if FLUSH_PERIOD_S passed since the last flush."""
        now = time.monotonic() if now is None else now
        if now - self._flushed >= FLUSH_PERIOD_S:
            with self._lock:
                if self._writer.storage is not None:
                    self._writer.storage.flush()
            self._flushed = now

    def close(self):
        with self._lock:
            self._writer.close()

    def abort(self):
        """Stop writing; the file keeps what was flushed (and can be recovered)."""
        with self._lock:
            self._writer.abort()


def recover_mcap(path):
    """Finish an MCAP recording that was cut short (its writer killed: no summary, no footer,
    maybe a torn last record): every complete message, also those of a chunk that was cut
    (`salvage.McapSalvage`), is written again with its channel, schema and QoS metadata into a
    valid rosbag2 MCAP file, which is read back and replaces `path` atomically only if it holds
    every message that was read. Returns (McapSalvage, {topic: messages}). BagError, the file
    left as it was, for a file that is no MCAP, that is complete (it has its footer), that holds
    no complete message, or that holds records a rewrite would lose (attachments, metadata)."""
    check_input(path)
    with Path(path).open('rb') as stream:
        if stream.read(8) != MCAP_MAGIC:
            raise BagReadError(f'{path}: not an MCAP file (its magic is wrong)')
    salvage = McapSalvage(path)
    schemas, channels, counts = {}, {}, {}
    with AtomicOutputs() as outputs:
        target = outputs.add(path)
        writer = RecordingWriter(target, outputs.scratch(path))
        try:
            for record in salvage.records():
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message) and record.channel_id in channels:
                    channel = channels[record.channel_id]
                    if channel.topic not in counts:
                        writer.add_topic(channel.topic, schemas[channel.schema_id].name,
                                         parse_qos(channel.metadata.get(
                                             'offered_qos_profiles', '')))
                        counts[channel.topic] = 0
                    writer.write(channel.topic, record.log_time, record.data)
                    counts[channel.topic] += 1
            writer.close()
        except BaseException:
            writer.abort()
            raise
        _check_recovery(path, salvage, counts, target)
    return salvage, counts


def _check_recovery(path, salvage, counts, written):
    """BagContentError (the original kept) unless the recovered file `written` may replace
    `path`: something was cut, nothing a rewrite drops is in it, and `written` reads back
    complete with `counts` messages per topic."""
    left = 'left as it was'
    if salvage.complete:
        raise BagContentError(f'{path}: a complete MCAP file (it has its footer): nothing to '
                              f'recover, {left}')
    if salvage.uncarried:
        raise BagContentError(f'{path}: holds {", ".join(sorted(set(salvage.uncarried)))}, which '
                              f'a recovery would not keep: {left}')
    if not counts:
        raise BagContentError(f'{path}: no complete message before the cut at byte '
                              f'{salvage.cut_at}: nothing to recover, {left}')
    found: dict[str, int] = {}
    with Path(written).open('rb') as stream:
        reader = StreamReader(stream, validate_crcs=True)
        channels = {}
        for record in reader.records:
            if isinstance(record, Channel):
                channels[record.id] = record.topic
            elif isinstance(record, Message):
                topic = channels[record.channel_id]
                found[topic] = found.get(topic, 0) + 1
    if found != counts:
        raise BagContentError(f'{path}: the recovered file holds {found} messages, not the '
                              f'{counts} read: {left}')


def write_bag(path, messages, storage='mcap', declare=()):
    """Write messages to a new bag, atomically (nothing at `path` unless all were written):
    for tests and tools that make bags from Python.

    messages: iterable of (topic, msgtype, log time ns, message) in log-time order, `message` a
    rosbags message of the ROS 2 Jazzy type store (`bag.source.typestore().types[msgtype]`).
    storage 'mcap': a single .mcap file at `path`; 'sqlite3': a rosbag2 bag directory `path`
    (database named after the directory, as rosbag2 names it). `declare`: (topic, msgtype)
    pairs declared first, with or without messages. Returns {topic: count}."""
    store = typestore()
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    if os.path.lexists(path):
        remove_path(path)
    counts: dict[str, int] = {}
    with AtomicOutputs() as outputs:
        # rosbag2 names the storage file after the bag: <stem>.mcap is the target's own name
        name = Path(path).stem if storage == 'mcap' else Path(path).name
        staging = Path(outputs.scratch(path)) / name
        staging.parent.mkdir()
        with Writer(staging, version=9, storage_plugin=plugin) as writer:
            connections = {topic: writer.add_connection(topic, msgtype, typestore=store)
                           for topic, msgtype in declare}
            for topic, msgtype, stamp, msg in messages:
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
                writer.write(connections[topic], int(stamp), store.serialize_cdr(msg, msgtype))
                counts[topic] = counts.get(topic, 0) + 1
        target = outputs.add(path)
        if storage == 'mcap':
            (staging / f'{staging.name}.mcap').replace(target)
        else:
            Path(staging).replace(target)
    return counts


def header(stamp_ns, frame_id=''):
    """A rosbags std_msgs/Header stamped `stamp_ns` (integer ns)."""
    types = typestore().types
    stamp_ns = int(stamp_ns)
    return types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9,
                                                   nanosec=stamp_ns % 10**9),
        frame_id=frame_id)


def write_joint_state_bag(path, messages, topic='/joint_states', storage='mcap'):
    """Write sensor_msgs/JointState messages to a bag (log time = header stamp), atomically.

    messages: iterable of (stamp_ns, names, position, velocity) (velocity may be empty);
    storage as in `write_bag`. Returns the number of messages."""
    js = typestore().types['sensor_msgs/msg/JointState']

    def joint_states():
        for stamp, names, position, velocity in messages:
            yield (topic, js.__msgtype__, stamp,
                   js(header=header(stamp), name=list(names),
                      position=np.asarray(position, dtype=float),
                      velocity=np.asarray(velocity, dtype=float), effort=np.zeros(0)))
    return sum(write_bag(path, joint_states(), storage,
                         declare=[(topic, js.__msgtype__)]).values())
