"""The monitor's hot path: a dedicated thread that takes the JointStates and runs the ticks,
without rclpy's executor.

Why: rclpy's Python executor costs a few hundred microseconds per callback (a bare 500 Hz timer
alone used 18 % of a core here, and a 1 kHz subscription callback costs more), as much as the
model evaluation. The thread takes the messages itself with the subscription's take, as rclpy's
own wait_for_message does, in arrival order (for validation counts and velocity differencing).
Further inputs (the vehicle's IMU and odometry) are taken by the same thread and handed over
merged with the JointStates in order of arrival (their receive timestamps): a vehicle sample
published before a JointState is in the node's hands when that JointState is evaluated, as the
bag tools have it (an executor callback could come after the tick). The subscriptions live on a
small companion node (`<name>_input`, same namespace, no parameter
services) that no executor spins. It takes no command-line arguments (a `-r __node:=other`
remap would otherwise give it the owner's name): its name follows the owner's resolved name and
it subscribes to the topic as the owner resolves it (namespace and remaps applied). Parameters,
services and the low-rate water_current topic stay with the executor on the owner node.

Publishers whose QoS an input cannot match are found by a look at the graph every
QOS_CHECK_PERIOD_S (a timer on the owner's executor; rclpy's `qos_check_compatible`), not with
QoS events: with Fast DDS a wait set that holds a subscription's event wakes on every message
of that subscription, so the executor rebuilt its wait set for every message of a fast input
(a core busy in Python, holding the GIL, and the tick thread starved; bench/README.md,
"Monitor node").

How the thread waits between ticks (`wait`):
- 'sleep' blocks until SPIN_AHEAD_S before the deadline, then polls the subscription (as
  'spin' does) until the deadline and runs the tick: on a virtual machine a CPU that went idle
  comes back slowly, with cold caches, and the first work after a sleep takes longer
  (bench/README.md, "Monitor node"); the short poll absorbs that wake-up before the tick
  instead of in it.
- 'spin' polls the subscription all the time (sched_yield between polls, so other runnable
  threads still get the CPU) and takes each message as it arrives.
In both, a tick that is due runs at once when a message of the main input arrived since the
last tick. When none did, a spinning tick waits for the next message (at most LATEST_WAIT
periods, then it runs anyway), so with input as fast as the ticks each message is evaluated
microseconds after its arrival instead of waiting for the next deadline; a sleeping tick waits
only when the input's pace (`InputPace`: its mean arrival gap) expects the next message within
those LATEST_WAIT periods. A tick also waits for the next message when that one is expected
sooner than the one in hand is old, so that it publishes the fresher state. The schedule is a
fixed grid of deadlines a period apart; a tick may run up to a period after its deadline without
dropping one (a late message spends that slack, the next tick's deadline does not move), and
ticks more than a period late are skipped. A due tick that ran with nothing new leaves its slot
open until the deadline after the next. While a slot is open the main input's messages are
handed over one per tick, and one taken before the next deadline gets a tick at once (a
catch-up tick, off the grid: the next deadline stays), which closes the slot. So a JointState
that came too late for its own tick and arrives together with the next one is evaluated before
that one supersedes it: before the next deadline the late one gets the catch-up and the next
one the due tick; after it, the due tick takes the late one (no tick waits for a later message
while the next one is in the backlog already) and the catch-up the next. Each catch-up takes
the slot of an empty tick and one slot at most is open: the ticks that evaluate a new message
stay within the rate. (With a real-time publisher at 1 kHz about 1 % of the JointStates arrived
so, ~10 us before the next; bench/README.md, "Monitor node".) Spinning keeps one core busy.

A real-time option (`priority`, `ros.realtime`): the thread puts itself under SCHED_FIFO at that
priority before its first tick (and again when `set_priority` changes it); where the system
refuses, one log line says how to allow it and the thread runs on under SCHED_OTHER. `policy`
says which it has. A SCHED_FIFO thread that spins yields only to real-time threads: it takes
its core from every normal thread there (the kernel's real-time throttling leaves them 5 %), so
give it a core of its own (`cpu`) or let it sleep.
"""
import heapq
import os
import threading
import time
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import (
    DurabilityPolicy,
    QoSCompatibility,
    QoSPolicyKind,
    ReliabilityPolicy,
    qos_check_compatible,
)

from .realtime import set_thread_priority, thread_policy

BUSY_HISTORY = 200_000        # per-tick busy times kept for the statistics
WAITS = ('sleep', 'spin')
LATEST_WAIT = 0.9             # a due tick waits at most this many periods for a new message
SPIN_AHEAD_S = 0.0003         # sleep: poll for this long before each deadline, s
PACE_MESSAGES = 16            # the main input's mean arrival gap: averaged over about this many
QOS_CHECK_PERIOD_S = 1.0      # how often the graph is looked at for incompatible publishers


@dataclass(frozen=True)
class ExtraInput:
    """A further subscription served by the tick thread: on_message(msg, arrival_ns) for each
    message of `topic` (`qos`: a QoSProfile with a depth), merged with the main input in order
    of arrival; on_incompatible_qos as for the main input."""
    msg_type: type
    topic: str
    qos: object
    on_message: object
    on_incompatible_qos: object = None
    raw: bool = False             # hand the messages over serialized (CDR bytes)


class TickLoop:
    """Calls on_message(msg, arrival_ns) for each message of `topic` (subscribed with `qos`, a
    QoSProfile or a depth; arrival_ns: system time of arrival at this process) and
    on_tick(now) at `rate_hz` (now: time.monotonic()). A tick
    that is late by less than a period runs at once; ticks more than a period late are
    skipped and counted in `dropped`; `ticks` counts ticks run (catch-up ticks, see the
    module docstring, included); `busy_s()` gives each tick's busy time (taking the queued
    messages plus the tick; when spinning, messages are mostly taken before, as they
    arrive), s; messages are taken for at most one period before a
    tick (`_take_all`). An exception in a tick that the owner did not handle (the monitor
    publishes its own ERROR diagnostics) is logged (throttled) and counted in `errors`, and
    the loop goes on. `wait`: one of WAITS (see the
    module docstring); it can be changed while running with `set_wait`. `cpu`: the CPU the
    thread runs on (os.sched_setaffinity), None = any; `set_cpu` changes it. `priority`: its
    SCHED_FIFO priority (1-99; 0 = SCHED_OTHER), `set_priority` changes it; `policy` is the
    policy it has ('SCHED_FIFO 80', 'SCHED_OTHER'; '' before the thread started).
    `on_incompatible_qos(info)`: called by the owner's executor, once per publisher, when a
    publisher offers a QoS this subscription cannot match (`info` as rclpy's
    QoSRequestedIncompatibleQoSInfo: last_policy_kind, total_count_change). `extra`:
    ExtraInputs taken by the same thread, in order of arrival with the main input's messages
    (a tick is triggered by the main input only). `raw`: the main input's messages are handed
    over serialized (CDR bytes, rclpy's raw subscription: no Python message object)."""

    def __init__(self, owner, msg_type, topic, qos, on_message, on_tick, rate_hz,
                 wait='sleep', cpu=None, on_incompatible_qos=None, extra=(), raw=False,
                 priority=0):
        self._owner = owner
        self.node = rclpy.create_node(f'{owner.get_name()}_input', context=owner.context,
                                      namespace=owner.get_namespace(),
                                      use_global_arguments=False,
                                      start_parameter_services=False, enable_rosout=False)
        self.subscription = self._subscribe(msg_type, topic, qos, raw)
        # (subscription, on_message, at most this many taken per round: its queue depth)
        self._inputs = [(self.subscription, on_message, _depth(qos))]
        self._inputs += [(self._subscribe(e.msg_type, e.topic, e.qos, e.raw), e.on_message,
                          _depth(e.qos)) for e in extra]
        # (subscription, on_incompatible_qos, endpoint gids of the publishers looked at)
        callbacks = [on_incompatible_qos] + [e.on_incompatible_qos for e in extra]
        self._qos_checks: list[tuple[Any, Any, set[bytes]]] = [
            (sub, callback, set()) for (sub, _, _), callback in zip(self._inputs, callbacks)
            if callback is not None]
        self._qos_timer = owner.create_timer(QOS_CHECK_PERIOD_S, self._check_qos) \
            if self._qos_checks else None
        self._backlog = []        # heap of (arrival_ns, sequence, main, on_message, msg)
        self._sequence = 0
        self._fresh = False       # a main-input message was taken since the last tick
        self._open_until = 0.0    # monotonic time until which an empty tick's slot is open
        self._pace = InputPace()
        self._wake = threading.Event()
        self._on_tick = on_tick
        self._period = 1.0 / rate_hz
        self.set_wait(wait)
        self._cpu = self._pinned = cpu
        self._priority = priority
        self._prioritized = None          # the priority last applied (the thread's)
        self.policy = ''                  # the thread's scheduling policy, as it read it back
        self._running = True
        self.ticks = 0
        self.dropped = 0
        self.errors = 0
        self._logger = owner.get_logger()
        self._busy = np.full(BUSY_HISTORY, np.nan)       # a ring, its pages written now
        self._thread = threading.Thread(target=self._run, name=f'{owner.get_name()}_tick',
                                        daemon=True)

    def _subscribe(self, msg_type, topic, qos, raw=False):
        return self.node.create_subscription(
            msg_type, self._owner.resolve_topic_name(topic), lambda _: None, qos,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False), raw=raw)

    def _check_qos(self):
        """Each publisher of an input's topic not looked at before whose QoS the input cannot
        match: on_incompatible_qos with the first policy that differs."""
        for subscription, callback, seen in self._qos_checks:
            wanted = subscription.qos_profile
            for info in self.node.get_publishers_info_by_topic(subscription.topic_name):
                gid = bytes(info.endpoint_gid)
                if gid in seen:
                    continue
                seen.add(gid)
                compatibility, _ = qos_check_compatible(info.qos_profile, wanted)
                if compatibility == QoSCompatibility.ERROR:
                    callback(SimpleNamespace(last_policy_kind=_policy(info.qos_profile, wanted),
                                             total_count_change=1))

    @property
    def period(self):
        """The tick period, s (1 / rate_hz)."""
        return self._period

    @property
    def thread_id(self):
        """The tick thread's native (kernel) id, e.g. for os.sched_getaffinity."""
        return self._thread.native_id

    def busy_s(self):
        """Busy time of the last (up to BUSY_HISTORY) ticks, s."""
        return self._busy[:min(self.ticks, BUSY_HISTORY)].copy()

    def start(self):
        self._thread.start()

    def set_rate(self, rate_hz):
        self._period = 1.0 / rate_hz
        self._wake.set()

    def set_wait(self, wait):
        if wait not in WAITS:
            raise ValueError(f'wait must be one of {WAITS}, got {wait!r}')
        self._spin = wait == 'spin'
        self._wake.set()

    def set_cpu(self, cpu):
        """Run the thread on CPU `cpu` (None: any CPU of the process); applied by the thread
        before its next tick."""
        self._cpu = cpu
        self._wake.set()

    def set_priority(self, priority):
        """Run the thread under SCHED_FIFO at `priority` (0: SCHED_OTHER); applied by the thread
        before its next tick."""
        self._priority = priority
        self._wake.set()

    def _apply_priority(self):
        """Apply `priority` (at start-up, 0 leaves the policy the thread inherited, e.g. from
        `chrt`) and read the policy back."""
        first = self._prioritized is None
        priority = self._prioritized = self._priority
        problem = None if first and priority == 0 else set_thread_priority(priority)
        if problem:
            self._logger.error(problem)
        self.policy = thread_policy(threading.get_native_id())

    def _apply_cpu(self):
        cpu = self._pinned = self._cpu
        try:
            os.sched_setaffinity(0, os.sched_getaffinity(os.getpid()) if cpu is None else {cpu})
        except OSError as exc:              # e.g. a CPU outside the container's cpuset
            self._logger.error(f'cannot run the tick thread on CPU {cpu}: {exc}')

    def stop(self):
        """End the thread (waits for a running tick) and destroy the companion node."""
        self._running = False
        self._wake.set()
        if self._thread.is_alive():
            self._thread.join()
        if self._qos_timer is not None:
            self._owner.destroy_timer(self._qos_timer)
            self._qos_timer = None
        self.node.destroy_node()

    def _take_all(self, one_main=False):
        """Hand the queued messages to their on_message in order of arrival (`one_main`: up to
        the first main-input message, while a slot is open), for at most one period (a flood
        of costly messages, thousands of names each, kept the thread taking forever and no
        tick ran: the rest waits in the backlog and the queues, whose depths
        bound them); True if a message of the main input (or a full period's worth) was
        handed over. New messages are taken only once the backlog is empty: at most a queue
        depth of each input per round, then merged by arrival time."""
        if not self._backlog:
            self._take_round()
        main_taken = False
        budget_end = time.perf_counter() + self._period
        while self._backlog:
            arrival_ns, _, main, on_message, msg = heapq.heappop(self._backlog)
            on_message(msg, arrival_ns)
            if main:
                self._pace.note(arrival_ns)
                main_taken = True
                if one_main:
                    return True
            if time.perf_counter() >= budget_end:
                return True
            if not self._backlog:
                self._take_round()
        return main_taken

    def _take_round(self):
        """Move what the queues hold now (up to each one's depth) into the backlog."""
        for index, (sub, on_message, depth) in enumerate(self._inputs):
            for _ in range(depth):
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    break
                msg, info = taken
                arrival_ns = info.get('received_timestamp') or time.time_ns()
                heapq.heappush(self._backlog, (arrival_ns, self._sequence, index == 0,
                                               on_message, msg))
                self._sequence += 1

    def _poll(self, deadline, stale_at):
        """Take messages as they arrive until the tick is due (time.monotonic()): from
        `deadline` on once a main-input message arrived since the last tick, else from
        `stale_at`; a due tick then waits for the next message while `InputPace.hold_s` says
        (at most LATEST_WAIT periods past the deadline; not when the next is in the backlog
        already); at once on a main-input message taken before the deadline while a slot is
        open: then True (a catch-up tick), else False. Returns on a stop, a new rate or a
        change of `wait`. Yields the CPU between polls."""
        period, spin = self._period, self._spin
        latest = deadline + LATEST_WAIT * period
        hold_until = None
        while self._running and self._spin == spin and self._period == period:
            polled = time.monotonic()
            slot_open = polled < self._open_until
            taken = self._take_all(one_main=slot_open)
            if taken and slot_open and polled < deadline:
                self._fresh = True
                return True                     # a catch-up tick's message
            if taken and hold_until is not None:
                self._fresh = True
                return False                    # the message a held tick waited for
            self._fresh = taken or self._fresh
            if hold_until is None and polled >= (deadline if self._fresh else stale_at):
                hold_until = polled if self._main_waiting() else \
                    polled + self._pace.hold_s(time.time_ns(), self._fresh, latest - polled)
            if hold_until is not None and polled >= min(hold_until, latest):
                return False
            os.sched_yield()
        return False

    def _wait(self, deadline):
        """Wait until the tick at `deadline` is due, or a catch-up tick is (then True; see the
        module docstring)."""
        if self._spin:
            return self._poll(deadline, stale_at=deadline + LATEST_WAIT * self._period)
        now = time.monotonic()
        catch_up_waiting = now < self._open_until and self._main_waiting()
        timeout = deadline - SPIN_AHEAD_S - now
        if timeout > 0.0 and not catch_up_waiting and self._wake.wait(timeout):
            self._wake.clear()
            return False                # a stop or a new setting: look at it first
        return self._poll(deadline, stale_at=deadline)

    def _main_waiting(self):
        """A main-input message is in the backlog: taken from its queue, not handed over yet
        (an open slot hands them over one per tick). No tick waits for a later one then."""
        return any(main for _, _, main, _, _ in self._backlog)

    def _run(self):
        context = self.node.context
        next_tick = time.monotonic()
        period = self._period
        if self._cpu is not None:
            self._apply_cpu()
        self._apply_priority()
        while self._running and context.ok():
            try:
                catch_up = self._wait(next_tick)
                if not self._running:
                    return
                if self._cpu != self._pinned:
                    self._apply_cpu()
                if self._priority != self._prioritized:
                    self._apply_priority()
                started = time.perf_counter()
                slot_open = time.monotonic() < self._open_until
                if not (catch_up or slot_open and self._fresh):   # open: one message a tick
                    self._fresh = self._take_all(one_main=slot_open) or self._fresh
                if self._period != period:              # new rate: restart the schedule
                    period = self._period
                    next_tick = time.monotonic()
                    self._open_until = 0.0
                    catch_up = False
                now = time.monotonic()
                if now < next_tick and not catch_up:
                    continue
                empty = not self._fresh
                if catch_up:
                    self._open_until = 0.0
                self._fresh = False
                self._on_tick(now)
            except Exception as exc:                    # never let the hot path die silently
                if not (self._running and context.ok()):
                    return                              # shutting down (e.g. Ctrl-C)
                self.errors += 1
                self._logger.error(f'tick failed ({self.errors} so far): {exc!r}',
                                   throttle_duration_sec=5.0)
                next_tick = time.monotonic() + period
                continue
            self._busy[self.ticks % BUSY_HISTORY] = time.perf_counter() - started
            self.ticks += 1
            if catch_up:
                continue                # off the grid: the next deadline stays
            next_tick += period
            missed = int((time.monotonic() - next_tick) // period)
            if missed > 0:              # more than a period behind: skip, run the next at once
                self.dropped += missed
                next_tick += missed * period
            if empty:                   # its slot stays open until the deadline after the next
                self._open_until = next_tick + period


class InputPace:
    """The main input's pace: its latest arrival and the mean gap between arrivals (system
    clock, ns; an exponential average over about PACE_MESSAGES gaps, equal arrival times left
    out), from which a due tick decides whether to wait for the next message."""

    def __init__(self):
        self.last_ns: int | None = None
        self.gap_ns: float | None = None

    def note(self, arrival_ns):
        """A main-input message that arrived at `arrival_ns`."""
        if self.last_ns is not None:
            gap = arrival_ns - self.last_ns
            if gap <= 0:
                return                  # no later than the latest: nothing to learn
            self.gap_ns = gap if self.gap_ns is None else \
                self.gap_ns + (gap - self.gap_ns) / PACE_MESSAGES
        self.last_ns = arrival_ns

    def hold_s(self, now_ns, fresh, within_s):
        """How long a due tick waits for the next message, s: until it is expected plus a
        quarter of a gap, when it is expected within `within_s` (s) and the tick either has no
        message that arrived since the last one (`fresh` False) or has one older than the wait
        (whose state would be staler when published); else 0."""
        if self.gap_ns is None or self.last_ns is None:
            return 0.0
        age = now_ns - self.last_ns
        until_next = self.gap_ns - age
        wait = until_next + 0.25 * self.gap_ns
        wanted = not fresh or 0 < until_next < age
        return wait * 1e-9 if wanted and wait > 0 and until_next * 1e-9 <= within_s else 0.0


def _policy(offered, requested):
    """The QoSPolicyKind that makes publisher QoS `offered` incompatible with subscription QoS
    `requested` (the ones a ROS subscription meets: reliability, durability, else deadline /
    liveliness)."""
    if offered.reliability == ReliabilityPolicy.BEST_EFFORT and \
            requested.reliability == ReliabilityPolicy.RELIABLE:
        return QoSPolicyKind.RELIABILITY
    if offered.durability == DurabilityPolicy.VOLATILE and \
            requested.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        return QoSPolicyKind.DURABILITY
    if offered.deadline > requested.deadline:
        return QoSPolicyKind.DEADLINE
    return QoSPolicyKind.LIVELINESS


def _depth(qos):
    """The queue depth of a QoSProfile or a plain depth."""
    return max(int(getattr(qos, 'depth', qos)), 1)
