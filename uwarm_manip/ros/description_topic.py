"""The robot_description topic route of the monitor: arms built off the executor, used on it.

With `robot_description_source: topic` the node subscribes to robot_description (std_msgs/String,
transient local, as robot_state_publisher publishes it). The executor's callback only hands the
XML to a thread of its own (`latest_worker.LatestWorker`: parsing a large URDF took the executor
for seconds, and parameter requests went unanswered meanwhile); that thread builds the arm and
hands it, or why there is none, back to the executor through a queue and a guard condition, so
that every change of the node's configuration is made on the executor alone.
"""
import queue
from collections.abc import Callable
from typing import Any

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ..description.errors import DescriptionError
from .arm_parameters import DESCRIPTION_TOPIC
from .errors import ParameterError
from .latest_worker import LatestWorker

# robot_state_publisher's robot_description: reliable, transient local, keep last 1
DESCRIPTION_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A robot_description longer than this (characters) is refused before it is parsed: a real
# arm's URDF is tens of kB (Alpha 5: ~20 kB); parsing happens off the executor all the same.
MAX_DESCRIPTION_CHARS = 4_000_000


class DescriptionTopic:
    """The robot_description subscription of `node`. `build(xml)` makes the arm (the
    description thread; raises DescriptionError or ParameterError for a bad one); `use(arm)`
    makes it current (the executor; raises ParameterError when the parameters do not fit it);
    `refuse(problem)` reports a description not used (the executor). The same XML twice is
    built once. `event_callbacks`: the subscription's (incompatible QoS)."""

    def __init__(self, node: Any, build: Callable[[str], Any], use: Callable[[Any], None],
                 refuse: Callable[[str], None], event_callbacks: Any = None) -> None:
        self._build, self._use, self._refuse = build, use, refuse
        self._last: str | None = None           # the description thread's last XML
        self._built: queue.SimpleQueue[tuple[Any, str | None]] = queue.SimpleQueue()
        self._ready = node.create_guard_condition(self._adopt)
        self._worker = LatestWorker(f'{node.get_name()}_description', self._build_arm,
                                    lambda exc: self._hand(None, f'{type(exc).__name__}: {exc}'))
        node.create_subscription(String, DESCRIPTION_TOPIC, self._take, DESCRIPTION_QOS,
                                 event_callbacks=event_callbacks)

    def idle(self) -> bool:
        """True when no robot_description waits, is being built or waits for the executor."""
        return self._worker.idle() and self._built.empty()

    def stop(self) -> None:
        self._worker.stop()

    def _take(self, msg: Any) -> None:
        """A robot_description (executor): to the description thread, or refused at once when
        it is longer than MAX_DESCRIPTION_CHARS."""
        if len(msg.data) > MAX_DESCRIPTION_CHARS:
            self._refuse(f'{len(msg.data)} characters, more than the {MAX_DESCRIPTION_CHARS} a '
                         f'description may have')
            return
        self._worker.submit(msg.data)

    def _build_arm(self, xml: str) -> None:
        """The description thread: the arm of `xml`, when it differs from the last one, handed
        to the executor (or why it is not usable)."""
        if xml == self._last:
            return
        self._last = xml
        try:
            arm = self._build(xml)
        except (DescriptionError, ParameterError) as exc:
            self._hand(None, str(exc))
        else:
            self._hand(arm, None)

    def _hand(self, arm: Any, problem: str | None) -> None:
        self._built.put((arm, problem))
        self._ready.trigger()

    def _adopt(self) -> None:
        """The executor: each arm built is used, or refused; the node keeps what it had."""
        while not self._built.empty():
            arm, problem = self._built.get()
            if problem is None:
                try:
                    self._use(arm)
                except ParameterError as exc:
                    problem = str(exc)
            if problem is not None:
                self._refuse(problem)
