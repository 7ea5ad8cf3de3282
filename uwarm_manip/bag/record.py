"""`uwarm-manip record`: record topics of the live graph into a rosbag2 MCAP file.

Messages are recorded serialized (as received, CDR), with their ROS type names, the message
definitions, and the publishers' offered QoS profiles in the file's metadata, timestamped with
the receive time (node clock, ns). With no topic named, every topic is recorded.

Discovery (polled every `DISCOVERY_PERIOD_S`): a topic is subscribed as soon as its type is
known, which is also before it has a publisher when another node subscribes to it (rosbag2's
`--include-unpublished-topics`), so a recorder started before the publisher misses none of its
first messages. Such an early subscription is reliable and volatile; when the first publisher
is known, the subscription follows the publishers' QoS (best effort if any publisher is, transient
local only if all are), being made again if it differs and received nothing yet. A topic enters
the bag (and `counts`, `first_seen`) with its first publisher. Stopping (Ctrl-C or `stop()`)
finishes the file, which then appears under its name. Topic remaps (`bag.remap`) record a
graph topic under another name.
"""
import threading
import time

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..ros.topics import message_class
from .errors import BagError
from .output import rosbags_qos

DISCOVERY_PERIOD_S = 0.05
# messages a subscription holds while the writer is busy (a loaded machine, a fast topic)
RECORD_QOS_DEPTH = 1000
EXCLUDED = ('/rosout', '/parameter_events')     # recorded only when named explicitly


def _qos(offered):
    """The subscription QoS for publishers offering `offered` (QoSProfiles; none: reliable,
    volatile)."""
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                    for p in offered)
    return QoSProfile(depth=RECORD_QOS_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


class Recorder:
    """Subscribes `node` to `topics` (empty: all) and writes into an McapBagWriter. `remaps`:
    {bag name: graph name} (`bag.remap.split_topic_rules`): the graph's topic recorded under
    the bag's name, the graph's topic of that name not recorded. `counts`: graph topic ->
    messages recorded; `first_seen`: graph topic -> seconds from the start to its first
    publisher; `skipped`: graph topic -> why it is not recorded; `missing()`: named topics (as
    named) that never had a publisher; `name_in_bag(topic)`: a graph topic's name in the bag."""

    def __init__(self, node, writer, topics=(), remaps=None):
        self.node, self.writer = node, writer
        self.remaps = {_absolute(a): _absolute(b) for a, b in (remaps or {}).items()}
        self._bag_names = {graph: name for name, graph in self.remaps.items()}
        self.named = tuple(_absolute(t) for t in topics)
        self.topics = tuple(self.remaps.get(t, t) for t in self.named)
        self.counts = {}
        self.first_seen = {}
        self.skipped = {}                # topic -> why it is not recorded
        self._subscriptions = {}         # topic -> (subscription, message type)
        self._started = time.monotonic()
        # discover() runs on the caller's thread and the executor's (timer), messages on the
        # executor's: one at a time, so that no topic is subscribed or declared twice
        self._lock = threading.RLock()
        self._timer = node.create_timer(DISCOVERY_PERIOD_S, self.discover)
        self.discover()

    def missing(self):
        return [name for name, t in zip(self.named, self.topics)
                if t not in self.counts and t not in self.skipped]

    def name_in_bag(self, topic):
        return self._bag_names.get(topic, topic)

    def discover(self):
        with self._lock:
            self._discover()

    def _discover(self):
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.counts or topic in self.skipped:
                continue
            if self.topics and topic not in self.topics:
                continue
            if not self.topics and topic in EXCLUDED:
                continue
            if topic in self.remaps and topic not in self._bag_names:
                self.skipped[topic] = (f'remapped: {topic} in the bag is '
                                       f'{self.remaps[topic]} of the graph')
                continue
            if len(types) != 1:
                self.skipped[topic] = f'several types {types}'
                continue
            offered = [p.qos_profile for p in self.node.get_publishers_info_by_topic(topic)]
            if topic not in self._subscriptions:
                self._subscribe(topic, types[0], offered)
            elif offered:
                self._settle(topic, offered)

    def _subscribe(self, topic, msgtype, offered):
        try:
            msg_class = message_class(msgtype)
        except (ImportError, AttributeError, ValueError) as exc:
            self._skip(topic, exc)
            return

        def callback(data, topic=topic):
            with self._lock:
                if topic not in self.counts and not self._add(topic):
                    return
                self.writer.write(self.name_in_bag(topic),
                                  self.node.get_clock().now().nanoseconds, data)
                self.counts[topic] += 1

        self._subscriptions[topic] = (self.node.create_subscription(
            msg_class, topic, callback, _qos(offered), raw=True), msgtype)
        if offered:
            self._add(topic, offered)

    def _settle(self, topic, offered):
        """The first publisher of an early subscription: its QoS, then into the bag."""
        subscription, msgtype = self._subscriptions[topic]
        wanted, current = _qos(offered), subscription.qos_profile
        if (wanted.reliability, wanted.durability) != (current.reliability, current.durability):
            self.node.destroy_subscription(subscription)
            del self._subscriptions[topic]
            self._subscribe(topic, msgtype, offered)
            return
        self._add(topic, offered)

    def _add(self, topic, offered=None):
        """Declare `topic` in the bag with its publishers' QoS; False if it cannot be."""
        if offered is None:
            offered = [p.qos_profile for p in self.node.get_publishers_info_by_topic(topic)]
        try:
            self.writer.add_topic(self.name_in_bag(topic), self._subscriptions[topic][1],
                                  [rosbags_qos(p) for p in offered])
        except BagError as exc:
            self._skip(topic, exc)
            return False
        self.counts[topic] = 0
        self.first_seen[topic] = time.monotonic() - self._started
        return True

    def _skip(self, topic, exc):
        self.skipped[topic] = str(exc)
        self.node.get_logger().warning(f'not recording {topic}: {exc}')
        if topic in self._subscriptions:
            self.node.destroy_subscription(self._subscriptions.pop(topic)[0])

    def stop(self):
        """Stop receiving (the writer is closed by its owner)."""
        with self._lock:
            self.node.destroy_timer(self._timer)
            for subscription, _ in self._subscriptions.values():
                self.node.destroy_subscription(subscription)
            self._subscriptions = {}


def _absolute(topic):
    return topic if topic.startswith('/') else '/' + topic
