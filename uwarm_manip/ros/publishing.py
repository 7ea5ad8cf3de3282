"""The monitor's publishers and the rates of its rate-limited outputs.

The Float64 measures go out with every tick that has a new state; diagnostics at most at
`diagnostics_rate_hz` (a level change at once), markers at most at `marker_rate_hz` and only
while someone subscribes (building them costs about as much as a tick); STALE diagnostics are
repeated every `STALE_REPEAT_S` while no input comes, the markers deleted once per stale
episode. Rates are judged on time.monotonic() (the tick loop's time), also in sim time.
"""
import math

from .topics import markers_topic, message_class, output_topics

STALE_REPEAT_S = 1.0          # while stale, STALE diagnostics are repeated this often, s
QUEUE_DEPTH = 10              # the outputs' QoS: reliable, volatile, keep last 10


class RateLimiter:
    """Decides whether a rate-limited output goes out now: at most `rate_hz` (0 = always)."""

    def __init__(self, rate_hz):
        self.period = 1.0 / rate_hz if rate_hz > 0.0 else 0.0
        self.last = -math.inf

    def due(self, now, force=False):
        if force or now - self.last >= self.period:
            self.last = now
            return True
        return False


class Publishing:
    """Publishers of `node` for the topics of its settings' OutputConfig (`apply` creates and
    destroys them as the settings change), and the rate decisions (now: time.monotonic())."""

    def __init__(self, node):
        self.node = node
        self.publishers = {}
        self.last_level = None           # diagnostics level last published
        self._stale_published = None

    def apply(self, settings):
        wanted = output_topics(settings.output)
        for topic in list(self.publishers):
            if topic not in wanted:
                self.node.destroy_publisher(self.publishers.pop(topic))
        for topic, type_name in wanted.items():
            if topic not in self.publishers:
                self.publishers[topic] = self.node.create_publisher(
                    message_class(type_name), topic, QUEUE_DEPTH)
        self._markers = self.publishers[markers_topic(settings.output)]
        self._marker_rate = RateLimiter(settings.marker_rate_hz)
        self._diagnostics_rate = RateLimiter(settings.diagnostics_rate_hz)

    @property
    def markers(self):
        """The ~/ellipsoids publisher."""
        return self._markers

    def publish(self, messages):
        for topic, msg in messages:
            self.publishers[topic].publish(msg)

    def stale_due(self, now):
        """(due, first): a STALE publication is due (and counted as made), and it is the first
        of this stale episode (the markers are deleted then); the next fresh tick ends the
        episode."""
        first = self._stale_published is None
        if first or now - self._stale_published >= STALE_REPEAT_S:
            self._stale_published = now
            return True, first
        return False, False

    def fresh(self):
        self._stale_published = None

    def markers_due(self, now):
        """Markers go out: the rate allows it and someone displays them (the rate limit is asked
        first: it is free, the subscriber count is a middleware call)."""
        return self._marker_rate.due(now) and self._markers.get_subscription_count() > 0

    def diagnostics_due(self, now, level):
        """Diagnostics go out: the rate allows it or `level` differs from the last one."""
        due = self._diagnostics_rate.due(now, force=level != self.last_level)
        self.last_level = level
        return due
