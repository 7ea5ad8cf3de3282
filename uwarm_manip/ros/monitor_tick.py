"""What the monitor's tick thread does: take the fast inputs, evaluate, publish.

`MonitorTick` is called by `tick_loop.TickLoop` on its thread only: `joint_state` and
`vehicle(kind)` for each message (in order of arrival), `tick(now)` at the node's rate. It owns
the inputs' state (`state.TickInputs`), the output schedule (`publishing.OutputSchedule`), the
latency ring and the counts of published ticks. What the executor decides arrives as one
immutable `configuration.Configuration`, read once per message and once per tick
(`configuration()`, a reference read) and adopted when it is a new one; the tick publishes on
that snapshot's publishers. No lock is taken: the tick thread writes only what it owns, and
others only read it.

Each tick evaluates only the latest sample (no backlog) with the core `evaluate` when it is new
(or the configuration is), publishes its measures, then (rate-limited) its diagnostics and
markers, stamped with the JointState stamp; with no sample within `stale_timeout_s`, STALE
diagnostics (and the markers deleted once). A tick that raises is counted and reported as ERROR
diagnostics; the next good input recovers.
"""
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.clock_type import ClockType

from ..model.evaluation import evaluate
from .encoding import diagnostics_message, marker_message, measure_messages  # CDR bytes
from .messages import (
    MonitorStatus,
    diagnostic_level,
    failure_messages,
    stale_messages,
    vehicle_level,
)
from .publishing import OutputSchedule, publish
from .state import TickInputs

WARN_THROTTLE_S = 5.0         # rejected-input and failed-tick messages at most this often, s
LATENCY_HISTORY = 200_000     # latencies kept for the shutdown statistics


class MonitorTick:
    """The tick thread's work for the node `node` (its clock and logger). `configuration()`:
    the executor's Configuration in force; `policy()`: the tick thread's scheduling policy
    (for the diagnostics). `adopted`: the generation of the Configuration adopted last."""

    def __init__(self, node, configuration, policy=lambda: ''):
        self._clock = node.get_clock()
        self._logger = node.get_logger()
        self._configuration = configuration
        self._policy = policy
        self.inputs = TickInputs(self._warn, clock=self.staleness_now)
        self.schedule = OutputSchedule()
        self.config: Any = None            # the Configuration adopted last
        self.adopted = -1
        self.published_ticks = 0
        # receipt -> measures, -> tick end, s; a ring. np.full writes every page now: np.zeros'
        # pages are mapped as they are first written, which showed as 3.2 MB of RSS "growth"
        # over the first minutes at 1 kHz (bench/README.md, soak).
        self._latencies = np.full((LATENCY_HISTORY, 2), np.nan)
        self.adopt()

    def _warn(self, text):
        self._logger.warning(text, throttle_duration_sec=WARN_THROTTLE_S)

    def adopt(self):
        """The executor's Configuration in force, taken if new (new settings restart the output
        rates)."""
        config = self._configuration()
        if config is not self.config:
            if self.config is None or config.settings is not self.config.settings:
                self.schedule.configure(config.settings)
            self.inputs.adopt(config)
            self.config = config
            self.adopted = config.generation
        return config

    # ------------------------------------------------------------ clocks

    def sim_time(self):
        clock = self._clock
        return clock.clock_type == ClockType.ROS_TIME and clock.ros_time_is_active

    def staleness_now(self):
        """The time staleness is judged by, s: the node's ROS clock while it follows /clock
        (use_sim_time; 0 before the first /clock message), else time.monotonic() (no jumps
        when the system clock is set)."""
        if self.sim_time():
            return self._clock.now().nanoseconds * 1e-9
        return time.monotonic()

    def _stamp_clock(self):
        """Now on the clock the input stamps are on (s): the node's ROS clock (system time, or
        /clock under use_sim_time); None under sim time before the first /clock message."""
        now = self._clock.now().nanoseconds
        return None if now == 0 else now * 1e-9

    # ------------------------------------------------------------ inputs

    def joint_state(self, data, received_ns):
        """A serialized JointState (the tick loop's main input)."""
        self.adopt()
        self.inputs.ingest_joint_state(data, received_ns)

    def vehicle(self, kind):
        """The on_message of the vehicle input `kind` ('imu', 'odometry')."""
        def on_message(data, _received_ns):
            self.adopt()
            self.inputs.ingest_vehicle(kind, data, self._stamp_clock())
        return on_message

    def status(self, now=None):
        """The MonitorStatus reported in the diagnostics (now: staleness_now(), s)."""
        config = self.config
        now = self.staleness_now() if now is None else now
        return MonitorStatus(**self.inputs.status_fields(now), **config.status_fields(),
                             tick_policy=self._policy())

    # ------------------------------------------------------------ the tick

    def tick(self, now):
        """One tick (now: the tick loop's time.monotonic(), for the rate limits)."""
        config = self.adopt()
        try:
            self._tick(now, config)
        except Exception as exc:     # inputs are checked at the door: this is a defect
            self._tick_failed(now, config, exc)

    def _tick_failed(self, now, config, exc):
        """Count the failure, log it (throttled) and publish ERROR diagnostics naming it (at
        once on the level change, then rate-limited)."""
        inputs = self.inputs
        inputs.tick_failed(exc)
        self._logger.error(f'tick failed ({inputs.tick_errors} so far): '
                           f'{inputs.last_tick_error}', throttle_duration_sec=WARN_THROTTLE_S)
        if self.schedule.diagnostics_due(now, DiagnosticStatus.ERROR):
            publish(config.publishers, failure_messages(
                self._clock.now().to_msg(), config.settings.output, self.status()))

    def _tick(self, now, config):
        """Evaluate and publish the latest sample if it is new, or STALE when there is none.
        Staleness is judged on staleness_now(); in sim time nothing is published before the
        first /clock message (no stamp 0)."""
        settings, inputs, schedule = config.settings, self.inputs, self.schedule
        output = settings.output
        clock_now = self.staleness_now()
        if clock_now == 0.0 and self.sim_time():
            return
        sample = inputs.latest_within(clock_now, settings.stale_timeout_s)
        if sample is None:
            due, first = schedule.stale_due(now)
            if due:
                schedule.last_level = DiagnosticStatus.STALE
                publish(config.publishers, stale_messages(
                    self._clock.now().to_msg(), output, self.status(clock_now), first))
            return
        schedule.end_stale_episode()
        if not inputs.claim_evaluation():
            return
        evaluation = evaluate(sample.arm, sample.q, sample.qd, current=config.water_current,
                              **inputs.vehicle_at(sample.stamp))
        level, text = diagnostic_level(evaluation, output)
        publish(config.publishers, measure_messages(evaluation, output))
        slot = self.published_ticks % LATENCY_HISTORY
        self._latencies[slot, 0] = (time.time_ns() - sample.received_ns) * 1e-9
        # rate-limited, built after the measures went out; a vehicle input's problem raises
        # the level at once (the status is built every tick only then)
        status = self.status(clock_now) if settings.vehicle.used else None
        if status is not None:
            level, text = vehicle_level(level, text, status)
        if schedule.diagnostics_due(now, level):
            status = status if status is not None else self.status(clock_now)
            publish(config.publishers, [diagnostics_message(evaluation, sample.stamp, output,
                                                            status, level, text)])
        if schedule.markers_due(now, config):
            publish(config.publishers, [marker_message(evaluation, sample.stamp, output)])
        self._latencies[slot, 1] = (time.time_ns() - sample.received_ns) * 1e-9
        self.published_ticks += 1

    def latencies(self):
        """(receipt -> measures, receipt -> tick end) of the last published ticks, s."""
        return self._latencies[:min(self.published_ticks, LATENCY_HISTORY)]


def summary_line(work, loop):
    """One line: ticks, published ticks, received and rejected JointStates, dropped ticks, the
    latency from JointState receipt to the publication of the measures (Float64 topics) and to
    the end of the tick (after the rate-limited diagnostics and markers) p50/p99/max (ms), and
    the tick's busy time p50/p99 (ms). `work`: a MonitorTick; `loop`: its TickLoop or None."""
    inputs = work.inputs
    text = (f'ticks {loop.ticks if loop is not None else 0}, published {work.published_ticks}, '
            f'received {inputs.received}, rejected {sum(inputs.rejected.values())}, dropped '
            f'ticks {loop.dropped if loop is not None else 0}')
    latencies = work.latencies()
    for label, column in (('latency', 0), ('tick end latency', 1)):
        if len(latencies):
            p50, p99, top = np.percentile(latencies[:, column], [50, 99, 100]) * 1e3
            text += f', {label} ms p50 {p50:.3f} p99 {p99:.3f} max {top:.3f}'
    busy = loop.busy_s() if loop is not None else []
    if len(busy):
        p50, p99 = np.percentile(busy, [50, 99]) * 1e3
        text += f', tick busy ms p50 {p50:.3f} p99 {p99:.3f}'
    return text
