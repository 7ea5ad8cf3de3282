"""`uwarm-manip record`: record topics of the live graph into a rosbag2 MCAP file.

Messages are recorded serialized (as received, CDR), with their ROS type names, the message
definitions, and the publishers' offered QoS profiles in the file's metadata, timestamped with
the receive time (node clock, ns). Topics are subscribed as soon as they are discovered (polled
every `DISCOVERY_PERIOD_S`); with no topic named, every topic is recorded. The subscription QoS
follows the publishers (best effort if any publisher is, transient local only if all are).
Stopping (Ctrl-C or `stop()`) finishes the file, which then appears under its name.
"""
from .output import rosbags_qos
from .errors import BagError

DISCOVERY_PERIOD_S = 0.2
RECORD_QOS_DEPTH = 100
EXCLUDED = ('/rosout', '/parameter_events')     # recorded only when named explicitly


class Recorder:
    """Subscribes `node` to `topics` (empty: all) and writes into an McapBagWriter."""

    def __init__(self, node, writer, topics=()):
        self.node, self.writer = node, writer
        self.topics = tuple(_absolute(t) for t in topics)
        self.counts = {}
        self.skipped = {}                # topic -> why it is not recorded
        self._subscriptions = []
        self._timer = node.create_timer(DISCOVERY_PERIOD_S, self.discover)
        self.discover()

    def discover(self):
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.counts or topic in self.skipped:
                continue
            if self.topics and topic not in self.topics:
                continue
            if not self.topics and topic in EXCLUDED:
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            if not publishers:
                continue                 # only subscribers so far: wait for a publisher
            if len(types) != 1:
                self.skipped[topic] = f'several types {types}'
                continue
            self._subscribe(topic, types[0], [p.qos_profile for p in publishers])

    def _subscribe(self, topic, msgtype, offered):
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        from ..ros.topics import message_class
        try:
            self.writer.add_topic(topic, msgtype, [rosbags_qos(p) for p in offered])
            msg_class = message_class(msgtype)
        except (BagError, ImportError, AttributeError, ValueError) as exc:
            self.skipped[topic] = str(exc)
            self.node.get_logger().warning(f'not recording {topic}: {exc}')
            return
        reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
        latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
        qos = QoSProfile(depth=RECORD_QOS_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE if reliable
                         else ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                         else DurabilityPolicy.VOLATILE)
        self.counts[topic] = 0

        def callback(data, topic=topic):
            self.writer.write(topic, self.node.get_clock().now().nanoseconds, data)
            self.counts[topic] += 1

        self._subscriptions.append(self.node.create_subscription(
            msg_class, topic, callback, qos, raw=True))

    def stop(self):
        """Stop receiving (the writer is closed by its owner)."""
        self.node.destroy_timer(self._timer)
        for subscription in self._subscriptions:
            self.node.destroy_subscription(subscription)
        self._subscriptions = []


def _absolute(topic):
    return topic if topic.startswith('/') else '/' + topic
