"""The monitor's publishers (the executor's) and the schedule of its rate-limited outputs (the
tick thread's).

`Publishers` creates and destroys the publishers as the outputs in the settings change, on the
executor; the tick thread publishes on the mapping of the `Configuration` it adopted, so a
publisher that a change retires is destroyed only once the tick thread has adopted that change
(`retire`), never while a tick may still publish on it.

`OutputSchedule` decides when the rate-limited outputs go: the Float64 measures go out with
every tick that has a new state; diagnostics at most at `diagnostics_rate_hz` (a level change at
once), markers at most at `marker_rate_hz` and only while someone subscribes (building them
costs about as much as a tick); STALE diagnostics are repeated every `STALE_REPEAT_S` while no
input comes, the markers deleted once per stale episode. Rates are judged on time.monotonic()
(the tick loop's time), also in sim time.
"""
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from .topics import markers_topic, message_class, output_topics

STALE_REPEAT_S = 1.0          # while stale, STALE diagnostics are repeated this often, s
QUEUE_DEPTH = 10              # the outputs' QoS: reliable, volatile, keep last 10


class RateLimiter:
    """Decides whether a rate-limited output goes out now: at most `rate_hz` (0 = always)."""

    def __init__(self, rate_hz: float) -> None:
        self.period = 1.0 / rate_hz if rate_hz > 0.0 else 0.0
        self.last = -math.inf

    def due(self, now: float, force: bool = False) -> bool:
        if force or now - self.last >= self.period:
            self.last = now
            return True
        return False


class Publishers:
    """The output publishers of `node` (executor side). `update(output, generation)` makes
    those of an OutputConfig and returns them as a read-only mapping topic -> Publisher for
    the Configuration of that generation; those no longer wanted are retired, and `retire
    (adopted)` destroys the ones retired at or before the generation the tick thread adopted."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.publishers: dict[str, Any] = {}
        self._retired: list[tuple[int, Any]] = []      # (generation retired in, publisher)

    def update(self, output: Any, generation: int) -> Mapping[str, Any]:
        wanted = output_topics(output)
        for topic in [t for t in self.publishers if t not in wanted]:
            self._retired.append((generation, self.publishers.pop(topic)))
        for topic, type_name in wanted.items():
            if topic not in self.publishers:
                self.publishers[topic] = self.node.create_publisher(
                    message_class(type_name), topic, QUEUE_DEPTH)
        self._markers_topic = markers_topic(output)
        return MappingProxyType(dict(self.publishers))

    @property
    def markers(self) -> Any:
        """The ~/ellipsoids publisher in force."""
        return self.publishers[self._markers_topic]

    def retire(self, adopted: int) -> None:
        """Destroy the publishers retired by generations up to `adopted` (the tick thread's)."""
        keep = []
        for generation, publisher in self._retired:
            if generation <= adopted:
                self.node.destroy_publisher(publisher)
            else:
                keep.append((generation, publisher))
        self._retired = keep


def publish(publishers: Mapping[str, Any], messages: Any) -> None:
    """Publish (topic, message or CDR bytes) pairs on `publishers` (topic -> Publisher)."""
    for topic, msg in messages:
        publishers[topic].publish(msg)


class OutputSchedule:
    """When the rate-limited outputs go out (tick thread side; now: time.monotonic()).
    `configure(settings)` takes new rates (and starts them afresh: the next of each goes at
    once)."""

    def __init__(self) -> None:
        self.last_level: Any = None           # diagnostics level last published
        self._stale_published: Any = None     # when STALE was last published, this episode
        self._marker_rate = RateLimiter(0.0)
        self._diagnostics_rate = RateLimiter(0.0)

    def configure(self, settings: Any) -> None:
        self._marker_rate = RateLimiter(settings.marker_rate_hz)
        self._diagnostics_rate = RateLimiter(settings.diagnostics_rate_hz)

    def stale_due(self, now: float) -> tuple[bool, bool]:
        """(due, first): a STALE publication is due (and counted as made), and it is the first
        of this stale episode (the markers are deleted then); `end_stale_episode` ends it."""
        first = self._stale_published is None
        if first or now - self._stale_published >= STALE_REPEAT_S:
            self._stale_published = now
            return True, first
        return False, False

    def end_stale_episode(self) -> None:
        """A fresh sample came: the next STALE publication is the first of a new episode."""
        self._stale_published = None

    def markers_due(self, now: float, config: Any) -> bool:
        """Markers go out: the rate allows it and someone displays them (the rate limit is asked
        first: it is free, the subscriber count is a middleware call)."""
        return (self._marker_rate.due(now) and config.publishers[
            markers_topic(config.settings.output)].get_subscription_count() > 0)

    def diagnostics_due(self, now: float, level: Any) -> bool:
        """Diagnostics go out: the rate allows it or `level` differs from the last one."""
        due = self._diagnostics_rate.due(now, force=level != self.last_level)
        self.last_level = level
        return due
