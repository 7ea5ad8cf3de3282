"""`uwarm-manip play`: publish a bag's JointState messages into the ROS graph with their
recorded timing, so the live node can run against a recording without rosbag2.

Timing follows the bag's log times, scaled by `rate` (2 = twice as fast); the messages keep
their recorded header stamps (the node evaluates and stamps with those). rosbag2 messages are
published as the recorded CDR bytes; ROS 1 messages are converted field by field to the ROS 2
JointState (the ROS 1 header's `seq` has no ROS 2 counterpart). The bag is streamed, never
loaded whole.

With `clock_hz`, /clock (rosgraph_msgs/Clock) carries the bag's time as rosbag2's `--clock` does:
the log time being played (the first message's before it goes out, then advancing with the
playback, `rate` times the wall clock, never past the next message's), `clock_hz` times a
second; nodes with use_sim_time follow it.
"""
import time

from .errors import BagOptionError
from .source import iter_messages, iter_raw, open_bag, topic_connections, typestore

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


def _ros2_cdr(store, msg):
    """A deserialized (any distro) JointState -> ROS 2 CDR bytes."""
    js = store.types['sensor_msgs/msg/JointState']
    header, stamp = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    ros2 = js(header=header(stamp=stamp(sec=msg.header.stamp.sec,
                                        nanosec=msg.header.stamp.nanosec),
                            frame_id=msg.header.frame_id),
              name=list(msg.name), position=msg.position, velocity=msg.velocity,
              effort=msg.effort)
    return bytes(store.serialize_cdr(ros2, js.__msgtype__))


def bag_joint_states(path, topic):
    """(log time ns, ROS 2 CDR bytes) of the JointState messages of `topic`, streamed."""
    reader = open_bag(path)
    try:
        connections = topic_connections(reader, str(path), topic)
        ros2 = all(getattr(c.ext, 'serialization_format', None) == 'cdr' for c in connections)
        if ros2:
            for _, log_ns, raw in iter_raw(reader, str(path), connections):
                yield log_ns, bytes(raw)
        else:
            store = typestore()
            for log_ns, msg in iter_messages(reader, str(path), connections):
                yield log_ns, _ros2_cdr(store, msg)
    finally:
        reader.close()


class BagPlayer:
    """Publishes a bag's JointStates on `publish_topic` from an rclpy `node`.

    `run(stop)` blocks until the bag is played (`loop`: again and again) or the
    threading.Event `stop` is set; returns the number of messages published."""

    def __init__(self, node, bag, topic='/joint_states', rate=1.0, loop=False,
                 publish_topic=None, clock_hz=None):
        from sensor_msgs.msg import JointState
        if not rate > 0.0:
            raise BagOptionError(f'--rate: must be positive, got {rate}')
        if clock_hz is not None and not (0.0 < clock_hz <= 1e4):
            raise BagOptionError(f'--clock: must be a rate in (0, 10000] Hz, got {clock_hz:g}')
        self.bag, self.topic, self.rate, self.loop = bag, topic, rate, loop
        # validate now (missing bag, topic, type, empty) so errors come before any publishing
        reader = open_bag(bag)
        try:
            topic_connections(reader, str(bag), topic)
        finally:
            reader.close()
        self._node = node
        self.publisher = node.create_publisher(JointState, publish_topic or topic,
                                               JOINT_STATE_QOS_DEPTH)
        self.clock = None
        if clock_hz is not None:
            from rosgraph_msgs.msg import Clock
            self._clock_msg, self._clock_period = Clock(), 1.0 / clock_hz
            self.clock = node.create_publisher(Clock, CLOCK_TOPIC, 1)

    def wait_for_subscribers(self, timeout_s, stop=None, count=None):
        """Wait until someone subscribes, every subscription the graph shows on the topic is
        matched and none was added for SETTLE_S (DDS discovery), at most `timeout_s`; with
        `count`, until that many subscriptions matched instead. True if someone subscribes (with
        `count`: that many). A message published before a subscription matched would never
        reach it (volatile QoS). Another process's participant is sometimes discovered only at
        its next announcement, up to about 3 s later (Fast DDS): `count` is the way to be sure
        that a recorder started before the player gets the first message."""
        deadline = time.monotonic() + timeout_s
        last, since = -1, time.monotonic()
        while True:
            now, matched = time.monotonic(), self.publisher.get_subscription_count()
            if matched != last:
                last, since = matched, now
            if count is not None:
                if matched >= count:
                    return True
            elif matched and matched >= self._node.count_subscribers(self.publisher.topic_name) \
                    and now - since >= SETTLE_S:
                return True
            if now >= deadline or (stop is not None and stop.is_set()):
                enough = matched >= count if count is not None else matched > 0
                return enough and not (stop is not None and stop.is_set())
            time.sleep(0.02)

    def _publish_clock(self, log_ns):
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
            for log_ns, data in bag_joint_states(self.bag, self.topic):
                if first_log is None:
                    first_log = log_ns
                due = start_wall + (log_ns - first_log) * 1e-9 / self.rate
                if not self._wait_until(due, stop, start_wall, first_log, log_ns):
                    return published
                self.publisher.publish(data)
                published += 1
            if not self.loop:
                self._flush()
                return published

    def _flush(self):
        """Wait until every reliable subscriber acknowledged every message, at most FLUSH_S."""
        from rclpy.duration import Duration
        self.publisher.wait_for_all_acked(Duration(seconds=FLUSH_S))
