"""`uwarm-manip play`: publish a bag's JointState messages, and the vehicle's IMU and odometry
beside them, into the ROS graph with their recorded timing, so the live node can run against a
recording without rosbag2.

The vehicle topics: `imu_topic` / `odometry_topic` None (the default) plays every
sensor_msgs/Imu / nav_msgs/Odometry topic of the bag (they cost the node nothing unless it is
configured to use them, and a recording of a moving vehicle is not complete without them), ''
plays none, a name plays that topic (an error when the bag has none of that type). All topics
go out in one stream in log-time order, so that a subscriber sees them in the recorded order.

Timing follows the bag's log times, scaled by `rate` (2 = twice as fast); the messages keep
their recorded header stamps (the node evaluates and stamps with those). rosbag2 messages are
published as the recorded CDR bytes; ROS 1 messages are converted field by field to the ROS 2
message (the ROS 1 header's `seq` has no ROS 2 counterpart). The bag is streamed, never
loaded whole.

With `clock_hz`, /clock (rosgraph_msgs/Clock) carries the bag's time as rosbag2's `--clock` does:
the log time being played (the first message's before it goes out, then advancing with the
playback, `rate` times the wall clock, never past the next message's), `clock_hz` times a
second; nodes with use_sim_time follow it.
"""
import dataclasses
import time

from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from .errors import BagOptionError
from .source import (
    JOINT_STATE_TYPE,
    iter_messages,
    iter_raw,
    open_bag,
    topic_connections,
    typestore,
)
from .vehicle import IMU_TYPE, ODOMETRY_TYPE

# Reliable publishing keeps the last this many messages for a subscriber that has not
# acknowledged them yet (a recorder on a loaded machine falls behind for a while), and the
# player leaves only once every message was acknowledged or FLUSH_S passed.
JOINT_STATE_QOS_DEPTH = 1000
FLUSH_S = 5.0
# A process just started discovers the other processes' subscriptions over a few hundred ms
# (DDS participant announcements); playing starts once the matched subscriptions have not
# changed for this long, so that a recorder in another process gets the first message too.
SETTLE_S = 0.5
CLOCK_TOPIC = '/clock'
DEFAULT_CLOCK_HZ = 40.0      # rosbag2's default --clock rate


def _as_ros2(store, value):
    """A deserialized message (any distro) as the ROS 2 store's message of the same type, field
    by field over the ROS 2 fields (a ROS 1 Header's `seq` is dropped)."""
    if hasattr(value, '__msgtype__'):
        cls = store.types[value.__msgtype__]
        return cls(**{f.name: _as_ros2(store, getattr(value, f.name))
                      for f in dataclasses.fields(cls)})
    if isinstance(value, list):
        return [_as_ros2(store, v) for v in value]
    return value


def play_topics(path, topic, imu_topic=None, odometry_topic=None):
    """{topic: message type} to play from the bag at `path`: the JointState `topic`, then the
    vehicle topics (None: every topic of that type in the bag; '': none; a name: that one,
    BagError when the bag does not have it with that type)."""
    reader = open_bag(path)
    try:
        topic_connections(reader, str(path), topic)
        topics = {topic: JOINT_STATE_TYPE}
        for chosen, msgtype in ((imu_topic, IMU_TYPE), (odometry_topic, ODOMETRY_TYPE)):
            if chosen is None:
                topics.update({c.topic: msgtype for c in reader.connections
                               if c.msgtype == msgtype and c.msgcount})
            elif chosen:
                connections = topic_connections(reader, str(path), chosen, msgtype)
                topics[connections[0].topic] = msgtype
        return topics
    finally:
        reader.close()


def bag_messages(path, topics):
    """(topic, log time ns, ROS 2 CDR bytes) of the messages of `topics` ({topic: type}) in
    log-time order, streamed."""
    reader = open_bag(path)
    try:
        name = {c.id: topic for topic, msgtype in topics.items()
                for c in topic_connections(reader, str(path), topic, msgtype)}
        connections = [c for c in reader.connections if c.id in name]
        if all(getattr(c.ext, 'serialization_format', None) == 'cdr' for c in connections):
            for connection, log_ns, raw in iter_raw(reader, str(path), connections):
                yield name[connection.id], log_ns, bytes(raw)
        else:
            store = typestore()
            for connection, log_ns, msg in iter_messages(reader, str(path), connections,
                                                          with_connection=True):
                ros2 = _as_ros2(store, msg)
                yield name[connection.id], log_ns, bytes(store.serialize_cdr(ros2,
                                                                             ros2.__msgtype__))
    finally:
        reader.close()


def bag_joint_states(path, topic):
    """(log time ns, ROS 2 CDR bytes) of the JointState messages of `topic`, streamed."""
    for _, log_ns, data in bag_messages(path, {topic: JOINT_STATE_TYPE}):
        yield log_ns, data


class BagPlayer:
    """Publishes a bag's JointStates on `publish_topic` (default: `topic`) from an rclpy
    `node`, and its vehicle topics (`imu_topic`, `odometry_topic`: see the module docstring)
    under their own names. `topics`: {topic in the bag: type} played; `published`: {topic
    published on: messages}.

    `run(stop)` blocks until the bag is played (`loop`: again and again) or the
    threading.Event `stop` is set; returns the number of JointState messages published."""

    def __init__(self, node, bag, topic='/joint_states', rate=1.0, loop=False,
                 publish_topic=None, clock_hz=None, imu_topic=None, odometry_topic=None):
        if not rate > 0.0:
            raise BagOptionError(f'--rate: must be positive, got {rate}')
        if clock_hz is not None and not (0.0 < clock_hz <= 1e4):
            raise BagOptionError(f'--clock: must be a rate in (0, 10000] Hz, got {clock_hz:g}')
        self.bag, self.topic, self.rate, self.loop = bag, topic, rate, loop
        # validate now (missing bag, topic, type, empty) so errors come before any publishing
        self.topics = play_topics(bag, topic, imu_topic, odometry_topic)
        self._node = node
        self.publisher = node.create_publisher(JointState, publish_topic or topic,
                                               JOINT_STATE_QOS_DEPTH)
        classes = {IMU_TYPE: Imu, ODOMETRY_TYPE: Odometry}
        self._publishers = {
            name: self.publisher if name == topic else
            node.create_publisher(classes[msgtype], name, JOINT_STATE_QOS_DEPTH)
            for name, msgtype in self.topics.items()}
        self.published = {p.topic_name: 0 for p in self._publishers.values()}
        self.clock = None
        if clock_hz is not None:
            self._clock_msg, self._clock_period = Clock(), 1.0 / clock_hz
            self.clock = node.create_publisher(Clock, CLOCK_TOPIC, 1)

    def wait_for_subscribers(self, timeout_s, stop=None, count=None):
        """Wait until someone subscribes to the JointStates, every subscription the graph shows
        on each played topic is matched and none was added for SETTLE_S (DDS discovery), at
        most `timeout_s`; with `count`, until that many subscriptions matched instead. True if
        someone subscribes (with `count`: that many). A message published before a
        subscription matched would never reach it (volatile QoS). Another process's
        participant is sometimes discovered only at its next announcement, up to about 3 s
        later (Fast DDS): `count` is the way to be sure that a recorder started before the
        player gets the first message."""
        deadline = time.monotonic() + timeout_s
        last, since = -1, time.monotonic()
        while True:
            now, matched = time.monotonic(), self.publisher.get_subscription_count()
            if matched != last:
                last, since = matched, now
            if count is not None:
                if matched >= count:
                    return True
            elif matched and self._all_matched() and now - since >= SETTLE_S:
                return True
            if now >= deadline or (stop is not None and stop.is_set()):
                enough = matched >= count if count is not None else matched > 0
                return enough and not (stop is not None and stop.is_set())
            time.sleep(0.02)

    def _all_matched(self):
        """Every subscription the graph shows on each played topic is matched."""
        return all(p.get_subscription_count() >= self._node.count_subscribers(p.topic_name)
                   for p in self._publishers.values())

    def _publish_clock(self, log_ns):
        assert self.clock is not None       # called only with clock_hz
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(int(log_ns),
                                                                         1_000_000_000)
        self.clock.publish(self._clock_msg)

    def _wait_until(self, due, stop, start_wall, first_log, log_ns):
        """Sleep until `due` (time.monotonic()), publishing the bag's time on /clock meanwhile
        (never past `log_ns`, the next message's); False when `stop` was set."""
        while True:
            now = time.monotonic()
            if self.clock is not None:
                self._publish_clock(min(first_log + (now - start_wall) * self.rate * 1e9, log_ns))
            delay = due - now
            if delay <= 0.0:
                return not (stop is not None and stop.is_set())
            if self.clock is not None:
                delay = min(delay, self._clock_period)
            if stop is not None:
                if stop.wait(delay):
                    return False
            else:
                time.sleep(delay)

    def run(self, stop=None):
        published = 0
        while True:
            start_wall, first_log = time.monotonic(), None
            for name, log_ns, data in bag_messages(self.bag, self.topics):
                if first_log is None:
                    first_log = log_ns
                due = start_wall + (log_ns - first_log) * 1e-9 / self.rate
                if not self._wait_until(due, stop, start_wall, first_log, log_ns):
                    return published
                publisher = self._publishers[name]
                publisher.publish(data)
                self.published[publisher.topic_name] += 1
                published += publisher is self.publisher
            if not self.loop:
                self._flush()
                return published

    def _flush(self):
        """Wait until every reliable subscriber acknowledged every message, at most FLUSH_S
        (all publishers together)."""
        deadline = time.monotonic() + FLUSH_S
        for publisher in self._publishers.values():
            publisher.wait_for_all_acked(
                Duration(seconds=max(deadline - time.monotonic(), 0.0)))
