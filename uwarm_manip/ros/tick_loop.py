"""The monitor's hot path: a dedicated thread that sleeps until the next tick's deadline, takes
every JointState queued since the previous tick and runs the tick, without rclpy's executor.

Why: rclpy's Python executor costs a few hundred microseconds per callback (a bare 500 Hz timer
alone used 18 % of a core here, and a 1 kHz subscription callback costs more), as much as the
model evaluation. Each tick only uses the latest state, so waking for every 1 kHz message would
be wasted: the queued messages are taken in arrival order at the tick (for validation counts
and velocity differencing) with the subscription's take, as rclpy's own wait_for_message does.
The subscription lives on a small companion node (`<name>_input`, same namespace, no parameter
services) that no executor spins. Parameters, services and the low-rate water_current topic
stay with the executor on the owner node.
"""
import threading
import time

import numpy as np
import rclpy

BUSY_HISTORY = 200_000        # per-tick busy times kept for the statistics


class TickLoop:
    """Calls on_message(msg, arrival_ns) for each message of `topic` (arrival_ns: system time of
    arrival at this process) and on_tick(now) at `rate_hz` (now: time.monotonic()). A tick
    that is late by less than a period runs at once; ticks more than a period late are
    skipped and counted in `dropped`; `ticks` counts ticks run; `busy_s()` gives each tick's
    busy time (taking the queued messages plus the tick), s. An exception in a tick is logged
    (throttled) and counted in `errors`, and the loop goes on."""

    def __init__(self, owner, msg_type, topic, depth, on_message, on_tick, rate_hz):
        self.node = rclpy.create_node(f'{owner.get_name()}_input', context=owner.context,
                                      namespace=owner.get_namespace(),
                                      start_parameter_services=False, enable_rosout=False)
        self.subscription = self.node.create_subscription(msg_type, topic, lambda _: None,
                                                          depth)
        self._wake = threading.Event()
        self._on_message, self._on_tick = on_message, on_tick
        self._period = 1.0 / rate_hz
        self._running = True
        self.ticks = 0
        self.dropped = 0
        self.errors = 0
        self._logger = owner.get_logger()
        self._busy = np.zeros(BUSY_HISTORY)
        self._thread = threading.Thread(target=self._run, name=f'{owner.get_name()}_tick',
                                        daemon=True)

    def busy_s(self):
        """Busy time of the last (up to BUSY_HISTORY) ticks, s."""
        return self._busy[:min(self.ticks, BUSY_HISTORY)].copy()

    def start(self):
        self._thread.start()

    def set_rate(self, rate_hz):
        self._period = 1.0 / rate_hz
        self._wake.set()

    def stop(self):
        """End the thread (waits for a running tick) and destroy the companion node."""
        self._running = False
        self._wake.set()
        if self._thread.is_alive():
            self._thread.join()
        self.node.destroy_node()

    def _take_all(self):
        sub = self.subscription
        while True:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, False)
            if taken is None:
                return
            msg, info = taken
            self._on_message(msg, info.get('received_timestamp') or time.time_ns())

    def _run(self):
        context = self.node.context
        next_tick = time.monotonic()
        period = self._period
        while self._running and context.ok():
            timeout = next_tick - time.monotonic()
            if timeout > 0.0 and self._wake.wait(timeout):
                self._wake.clear()
            if not self._running:
                return
            started = time.perf_counter()
            try:
                self._take_all()
                if self._period != period:              # new rate: restart the schedule
                    period = self._period
                    next_tick = time.monotonic()
                now = time.monotonic()
                if now < next_tick:
                    continue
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
            next_tick += period
            missed = int((time.monotonic() - next_tick) // period)
            if missed > 0:              # more than a period behind: skip, run the next at once
                self.dropped += missed
                next_tick += missed * period
