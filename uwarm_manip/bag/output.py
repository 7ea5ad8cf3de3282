"""Output checks and rosbag2 MCAP writing through rosbags.

Every tool writes through `atomic_files.AtomicOutputs`, so no half-written output is ever left
behind. MCAP output is a single `.mcap` file as rosbag2 (Jazzy) writes it:
rosbags' rosbag2 writer (storage MCAP, metadata version 9: channel QoS metadata, message
definitions and the rosbag2 metadata record inside the file), moved out of its bag directory.
"""
import os
from pathlib import Path

from ..files.atomic import AtomicOutputs, remove_path
from .errors import BagContentError, BagOutputError
from .source import typestore

MCAP_SUFFIX = '.mcap'


def check_mcap_target(path, option):
    """A usable MCAP output path: ends in .mcap, its folder exists, it is not the input."""
    if not str(path).endswith(MCAP_SUFFIX):
        raise BagOutputError(f'{option} {path}: an MCAP output file name must end in {MCAP_SUFFIX}')
    check_target(path, option)


def check_target(path, option):
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BagOutputError(f'{option} {path}: folder {folder} does not exist')
    if os.path.isdir(path):
        raise BagOutputError(f'{option} {path}: is a directory')


def rosbags_qos(profile):
    """rclpy QoSProfile -> rosbags Qos (the offered_qos_profiles metadata), enums by name."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)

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


class McapBagWriter:
    """Serialized (CDR) messages -> one rosbag2 MCAP file.

    `staging` is a scratch directory name (from AtomicOutputs.scratch); `close(target)` finishes
    the file and moves it to `target` (a temporary name from AtomicOutputs.add)."""

    def __init__(self, staging):
        from rosbags.rosbag2 import StoragePlugin, Writer
        self._store = typestore()
        self._dir = Path(staging)
        self._dir.mkdir()
        self._writer = Writer(self._dir / 'bag', version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections = {}

    def add_topic(self, topic, msgtype, qos=()):
        """Declare a topic (ROS type name 'pkg/msg/Type', rosbags Qos list)."""
        if msgtype not in self._store.types:
            raise BagContentError(f'topic {topic}: message type {msgtype} is not known to rosbags '
                           f'(ROS 2 Jazzy standard messages only)')
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self._store, offered_qos_profiles=list(qos))

    def write(self, topic, stamp_ns, data):
        self._writer.write(self._connections[topic], int(stamp_ns), data)

    def close(self, target):
        """Finish the file (summary, indexes, metadata) and move it to `target`."""
        self._writer.close()
        os.replace(self._dir / 'bag' / 'bag.mcap', target)

    def abort(self):
        try:
            self._writer.close()
        except Exception:       # already failing; the staging directory is removed anyway
            pass


def write_bag(path, messages, storage='mcap', declare=()):
    """Write messages to a new bag, atomically (nothing at `path` unless all were written):
    for tests and tools that make bags from Python.

    messages: iterable of (topic, msgtype, log time ns, message) in log-time order, `message` a
    rosbags message of the ROS 2 Jazzy type store (`bag.source.typestore().types[msgtype]`).
    storage 'mcap': a single .mcap file at `path`; 'sqlite3': a rosbag2 bag directory `path`
    (database named after the directory, as rosbag2 names it). `declare`: (topic, msgtype)
    pairs declared first, with or without messages. Returns {topic: count}."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    store = typestore()
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    if os.path.lexists(path):
        remove_path(path)
    counts = {}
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
            os.replace(staging / f'{staging.name}.mcap', target)
        else:
            os.replace(staging, target)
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
    import numpy as np
    js = typestore().types['sensor_msgs/msg/JointState']

    def joint_states():
        for stamp, names, position, velocity in messages:
            yield (topic, js.__msgtype__, stamp,
                   js(header=header(stamp), name=list(names),
                      position=np.asarray(position, dtype=float),
                      velocity=np.asarray(velocity, dtype=float), effort=np.zeros(0)))
    return sum(write_bag(path, joint_states(), storage,
                         declare=[(topic, js.__msgtype__)]).values())
