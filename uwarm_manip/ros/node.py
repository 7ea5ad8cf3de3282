"""The online monitor: sensor_msgs/JointState in; measures, diagnostics and ellipsoid markers out.

The node class wires ROS to the functions that do the work (and keeps the parameter callback
and the description hand-over, docs/architecture.md): the arm from its parameters
(`arm_parameters`), the settings (`parameters`), the input bookkeeping (`state.MonitorState`),
the messages of a state (`messages`; the hot path's serialized in compiled code by
`encoding`), the publishers and rate limits (`publishing`). Each tick,
at `rate_hz`, evaluates only the latest sample (no backlog) with the core `evaluate` and
publishes its measures, then (rate-limited) its diagnostics and markers, stamped with the
JointState stamp. JointStates, the vehicle's IMU and odometry and the ticks are served by a
dedicated thread (`tick_loop.TickLoop`, which says why); parameters and the water_current topic
by the executor. A lock keeps a parameter change from landing in the middle of a tick. See
docs/node.md.
"""
import os
import sys
import threading
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                       qos_policy_name_from_kind)
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String

from ..description.errors import DescriptionError
from ..files.pipes import stdout_closed
from ..model.evaluation import evaluate
from .arm_parameters import DESCRIPTION_TOPIC, load_arm_from_params
from .command_line import check_arguments, usage
from .errors import ParameterError, RosArgumentError
from .encoding import diagnostics_message, marker_message, measure_messages   # CDR bytes
from .latest_worker import LatestWorker
from .messages import diagnostic_level, failure_messages, stale_messages, vehicle_level
from .parameter_table import BY_NAME, help_lines, nearest
from .parameters import SETTINGS_PARAMETERS, settings_from
from .params_files import params_file_warnings, undeclared_overrides
from .plan_checker import PlanChecker
from .publishing import Publishing
from .state import MonitorState
from .tick_loop import ExtraInput, TickLoop
from .topics import NODE_NAME

WARN_THROTTLE_S = 5.0         # rejected-input warnings at most this often, s
LATENCY_HISTORY = 200_000     # latencies kept for the shutdown statistics
INPUT_DEPTH = 200             # joint_states queue (KEEP_LAST): 0.2 s of 1 kHz input
VEHICLE_DEPTH = 100           # imu / odometry queues: 0.5 s of a 200 Hz IMU
VEHICLE_TYPES = {'imu': Imu, 'odometry': Odometry}
# robot_state_publisher's robot_description: reliable, transient local, keep last 1
DESCRIPTION_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A robot_description longer than this (characters) is refused before it is parsed: a real
# arm's URDF is tens of kB (Alpha 5: ~20 kB); parsing happens off the executor all the same.
MAX_DESCRIPTION_CHARS = 4_000_000


class ManipulabilityMonitor(Node):
    """rclpy node `manipulability_monitor` (see the module docstring and docs/node.md). Its
    outputs are under its fully qualified name, as resolved by rclpy (`-r __ns:=`, `__node:=`).
    The tick thread starts at the end of the constructor, or with `start()` when `start` is
    False (the console script: a Ctrl-C while the node is being built then leaves no thread
    running without a node to stop it)."""

    def __init__(self, start=True, **node_kwargs):
        super().__init__(NODE_NAME, **node_kwargs)
        self._names = {'node_name': self.get_name(), 'namespace': self.get_namespace()}
        self._route = load_arm_from_params(self)
        arm = self._route.arm
        for name in SETTINGS_PARAMETERS:
            param = BY_NAME[name]
            self.declare_parameter(name, param.default_value(self._route.current),
                                   param.descriptor())
        for name in undeclared_overrides(self):
            near = nearest(name)
            self.get_logger().warning(
                f'parameter {name!r} given (params file or -p) is not a parameter of this node '
                f'and is ignored{f"; did you mean {near!r}?" if near else ""}')
        # the parameters' values in force, as rclpy gives them (the executor changes them)
        self._values = {name: self.get_parameter(name).value for name in SETTINGS_PARAMETERS}
        self.settings = settings_from(self._values, arm, **self._names)
        self.state = MonitorState(arm, self._warn, clock=self._clock_now)
        self.publishing = Publishing(self)
        self.published_ticks = 0
        # receipt -> measures, -> tick end, s; a ring. np.full writes every page now: np.zeros'
        # pages are mapped as they are first written, which showed as 3.2 MB of RSS "growth"
        # over the first minutes at 1 kHz (bench/README.md, soak).
        self._latencies = np.full((LATENCY_HISTORY, 2), np.nan)
        self._lock = threading.Lock()
        self._loop = None
        self._description = None
        self._descriptions = None
        self._apply(self.settings)
        reliability = (ReliabilityPolicy.BEST_EFFORT if self.settings.reliability == 'best_effort'
                       else ReliabilityPolicy.RELIABLE)
        self._loop = TickLoop(self, JointState, 'joint_states',
                              QoSProfile(depth=INPUT_DEPTH, reliability=reliability),
                              self._take_joint_state, self._on_tick, self.settings.rate_hz,
                              self.settings.tick_wait, self.settings.cpu,
                              on_incompatible_qos=self._incompatible_qos('joint_states'),
                              extra=self._vehicle_inputs(self.settings.vehicle), raw=True)
        self.create_subscription(Vector3Stamped, 'water_current', self._take_current, 10,
                                 event_callbacks=self._event_callbacks('water_current'), raw=True)
        if self._route.from_topic:
            self._descriptions = LatestWorker(f'{self.get_name()}_description',
                                              self._build_description,
                                              self._description_failed)
            topic = self.resolve_topic_name(DESCRIPTION_TOPIC)
            self.state.waiting_for = f'robot_description on topic {topic}'
            self.create_subscription(String, DESCRIPTION_TOPIC, self._take_description,
                                     DESCRIPTION_QOS,
                                     event_callbacks=self._event_callbacks(DESCRIPTION_TOPIC))
            self.get_logger().info(f'waiting for the arm\'s URDF on topic {topic}')
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.plans = (PlanChecker(self, self.settings.plan_topic, self._lock)
                      if self.settings.plan_topic else None)
        if start:
            self.start()

    def start(self):
        """Start the tick thread: from now on the node takes JointStates and publishes."""
        if self.arm is not None:
            self._log_arm(self.arm)
        self._loop.start()

    def _log_arm(self, arm):
        self.get_logger().info(
            f'monitoring arm {arm.name} ({", ".join(arm.joint_names)}) from {arm.source} at '
            f'{self.settings.rate_hz:g} Hz (tick_wait {self.settings.tick_wait})')
        home = self.settings.home
        if home is not None:
            log = self.get_logger().info if home.guaranteed > 0.0 else self.get_logger().warning
            log(f'arm {arm.name}: {home.describe()}')

    @property
    def arm(self):
        """The arm evaluated now (its locked joints folded at their latest values)."""
        return self.state.arm

    @property
    def ticks(self):
        return self._loop.ticks if self._loop is not None else 0

    @property
    def loop(self):
        """The TickLoop serving the JointStates and the ticks."""
        return self._loop

    def _warn(self, text):
        self.get_logger().warning(text, throttle_duration_sec=WARN_THROTTLE_S)

    # ------------------------------------------------------------ inputs

    def _take_joint_state(self, msg, received_ns):
        with self._lock:            # the arm may be replaced (robot_description topic)
            self.state.take_joint_state(msg, received_ns)

    def _take_current(self, msg):
        with self._lock:
            self.state.take_current(msg)

    def _vehicle_inputs(self, vehicle):
        """The configured vehicle topics as inputs of the tick thread (taken in order of arrival
        with the JointStates: a sample published before a JointState is used for it)."""
        inputs = []
        for kind in vehicle.used:
            reliability = (ReliabilityPolicy.BEST_EFFORT
                           if getattr(vehicle, f'{kind}_reliability') == 'best_effort'
                           else ReliabilityPolicy.RELIABLE)
            topic = vehicle.topic(kind)
            inputs.append(ExtraInput(VEHICLE_TYPES[kind], topic,
                                     QoSProfile(depth=VEHICLE_DEPTH, reliability=reliability),
                                     lambda msg, _, kind=kind: self._take_vehicle(kind, msg),
                                     self._incompatible_qos(topic), raw=True))
        return inputs

    def _take_vehicle(self, kind, msg):
        with self._lock:
            self.state.take_vehicle(kind, msg, self._stamp_clock())

    def _stamp_clock(self):
        """Now on the clock the input stamps are on (s): the node's ROS clock (system time, or
        /clock under use_sim_time); None under sim time before the first /clock message."""
        now = self.get_clock().now().nanoseconds
        return None if now == 0 else now * 1e-9

    def _incompatible_qos(self, topic):
        """The incompatible-QoS callback of subscription `topic`: counted in the diagnostics,
        logged once per topic."""
        resolved = self.resolve_topic_name(topic)

        def callback(info):
            policy = qos_policy_name_from_kind(info.last_policy_kind)
            if self.state.take_incompatible_qos(resolved, policy, max(info.total_count_change, 1)):
                self.get_logger().warning(
                    f'{resolved}: a publisher offers a QoS this subscription cannot match '
                    f'(policy {policy}); none of its messages arrive (logged once; counted in '
                    f'the diagnostics as incompatible_qos)')
        return callback

    def _event_callbacks(self, topic):
        return SubscriptionEventCallbacks(incompatible_qos=self._incompatible_qos(topic))

    def _take_description(self, msg):
        """A robot_description (URDF XML) from the topic (executor): handed to the description
        thread, which builds the arm (`_build_description`); one beyond MAX_DESCRIPTION_CHARS is
        refused at once. Parameter requests are answered meanwhile."""
        if len(msg.data) > MAX_DESCRIPTION_CHARS:
            self._refuse_description(f'{len(msg.data)} characters, more than the '
                                     f'{MAX_DESCRIPTION_CHARS} a description may have')
            return
        self._descriptions.submit(msg.data)

    def descriptions_idle(self):
        """True when no robot_description waits or is being built (tests)."""
        return self._descriptions is None or self._descriptions.idle()

    def _build_description(self, xml):
        """Build the arm of `xml` (the description thread) and make it current when it differs
        from the last one; a bad one is refused (logged, counted in the diagnostics) and the
        node keeps what it had."""
        if xml == self._description:
            return
        self._description = xml
        try:
            arm = self._route.from_description(xml)
        except (DescriptionError, ParameterError) as exc:
            self._refuse_description(str(exc))
            return
        with self._lock:
            try:
                settings = settings_from(self._values, arm, **self._names)
            except ParameterError as exc:
                settings = exc
            if not isinstance(settings, ParameterError):
                self.state.set_arm(arm)
                self._apply(settings)
        if isinstance(settings, ParameterError):
            self._refuse_description(str(settings))
            return
        self._log_arm(arm)

    def _description_failed(self, exc):
        """A defect while building a description's arm: refused like a bad one, named."""
        self._refuse_description(f'{type(exc).__name__}: {exc}')

    def _refuse_description(self, problem):
        problem = ' '.join(str(problem).split())
        self.get_logger().error(f'robot_description not used: {problem[:500]}',
                                throttle_duration_sec=WARN_THROTTLE_S)
        with self._lock:
            self.state.description_refused(problem)
            if self.state.arm is None:
                self.state.waiting_for = (f'a usable robot_description on topic '
                                          f'{self.resolve_topic_name(DESCRIPTION_TOPIC)} (the '
                                          f'last one: {self.state.last_description_error})')

    # ------------------------------------------------------------ parameters

    def set_parameters_atomically(self, parameter_list):
        """As rclpy's (both parameter services call it), but a request naming an undeclared
        parameter is refused with its name and the nearest declared one (rclpy 7.1 says
        `Invalid access to undeclared parameter(s): []`: it lists an exhausted generator)."""
        unknown = [p.name for p in parameter_list if p.name and not self.has_parameter(p.name)]
        if unknown:
            hints = [f'{name!r}' + (f' (did you mean {nearest(name)!r}?)' if nearest(name)
                                    else '') for name in unknown]
            return SetParametersResult(
                successful=False, reason=f'not a parameter of this node: {", ".join(hints)}')
        return super().set_parameters_atomically(parameter_list)

    def _on_set_parameters(self, parameters):
        """rclpy's on-set callback: the new values are checked against the declaration and
        become settings as one, or the request is refused with a reason. Nothing raises out of
        here (an exception would end the executor's spin: the node would die)."""
        try:
            return self._set_parameters(parameters)
        except Exception as exc:            # noqa: BLE001 - a defect: refuse, log, live on
            reason = f'refused: {type(exc).__name__}: {" ".join(str(exc).split())[:300]}'
            self.get_logger().error(f'parameter request {[p.name for p in parameters]} '
                                    f'failed: {reason}')
            return SetParametersResult(successful=False, reason=reason)

    def _set_parameters(self, parameters):
        # rclpy (7.1) lets set_parameters through for an undeclared name '' (its check
        # any(undeclared names) is False for the name '') and would declare it: refuse it here.
        if any(not p.name for p in parameters):
            return SetParametersResult(successful=False,
                                       reason="a parameter name must not be empty ('')")
        # a value of type PARAMETER_NOT_SET deletes (undeclares) a parameter (ros2 param
        # delete): the node needs every one of its parameters
        deleted = [p.name for p in parameters if p.type_ == Parameter.Type.NOT_SET]
        if deleted:
            return SetParametersResult(successful=False, reason=(
                f'{", ".join(deleted)}: parameters of this node cannot be deleted (set a value '
                f'instead)'))
        # (names the table does not declare are rclpy's own, e.g. use_sim_time: rclpy checks
        # them; undeclared names never get here, see set_parameters_atomically)
        with self._lock:
            values = dict(self._values)
            values.update((p.name, p.value) for p in parameters if p.name in values)
            try:
                for p in parameters:                # the arm's (read-only, but checked)
                    if p.name in BY_NAME:
                        BY_NAME[p.name].check(p.value)
                settings = settings_from(values, self.arm, **self._names)
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self._values = values
            self._apply(settings)
        return SetParametersResult(successful=True)

    def _apply(self, settings):
        """Make `settings` current: publishers for its topics, the tick at its rate."""
        self.settings = settings
        self.state.limits = settings.limits
        self.state.set_vehicle(settings.vehicle)
        self.publishing.apply(settings)
        if self._loop is not None:
            self._loop.set_rate(settings.rate_hz)
            self._loop.set_wait(settings.tick_wait)
            self._loop.set_cpu(settings.cpu)
        self.state.touch()

    # ------------------------------------------------------------ output

    def _sim_time(self):
        clock = self.get_clock()
        return clock.clock_type == ClockType.ROS_TIME and clock.ros_time_is_active

    def _clock_now(self):
        """The time staleness is judged by, s: the node's ROS clock while it follows /clock
        (use_sim_time; 0 before the first /clock message), else time.monotonic() (no jumps
        when the system clock is set)."""
        if self._sim_time():
            return self.get_clock().now().nanoseconds * 1e-9
        return time.monotonic()

    def status(self, now_s=None):
        """The MonitorStatus reported in the diagnostics."""
        return self.state.status(self._clock_now() if now_s is None else now_s)

    @property
    def water_current(self):
        """The water current in use (m/s, base frame): the topic's if any, else the parameter."""
        return self.state.water_current(self.settings.water_current)

    def _on_tick(self, now):
        with self._lock:
            try:
                self._tick(now)
            except Exception as exc:     # inputs are checked at the door: this is a defect
                self._tick_failed(now, exc)

    def _tick_failed(self, now, exc):
        """Count the failure, log it (throttled) and publish ERROR diagnostics naming it (at
        once on the level change, then rate-limited); the next good input recovers."""
        state, publishing = self.state, self.publishing
        state.tick_failed(exc)
        self.get_logger().error(f'tick failed ({state.tick_errors} so far): '
                                f'{state.last_tick_error}', throttle_duration_sec=WARN_THROTTLE_S)
        if publishing.diagnostics_due(now, DiagnosticStatus.ERROR):
            publishing.publish(failure_messages(self.get_clock().now().to_msg(),
                                                self.settings.output, state.status(now)))

    def _tick(self, now):
        """Evaluate and publish the latest sample if it is new, or STALE when there is none.
        `now`: the tick's time.monotonic() (rate limits); staleness is judged on _clock_now().
        In sim time, nothing is published before the first /clock message (no stamp 0)."""
        settings, state, publishing = self.settings, self.state, self.publishing
        config = settings.output
        clock_now = self._clock_now()
        if clock_now == 0.0 and self._sim_time():
            return
        sample = state.fresh(clock_now, settings.stale_timeout_s)
        if sample is None:
            due, first = publishing.stale_due(now)
            if due:
                publishing.last_level = DiagnosticStatus.STALE
                publishing.publish(stale_messages(self.get_clock().now().to_msg(), config,
                                                  state.status(clock_now), first))
            return
        publishing.fresh()
        if not state.take():
            return
        evaluation = evaluate(state.arm, sample.q, sample.qd,
                              current=state.water_current(settings.water_current),
                              **state.vehicle_at(sample.stamp))
        level, text = diagnostic_level(evaluation, config)
        publishing.publish(measure_messages(evaluation, config))
        slot = self.published_ticks % LATENCY_HISTORY
        self._latencies[slot, 0] = (time.time_ns() - sample.received_ns) * 1e-9
        # rate-limited, built after the measures went out; a vehicle input's problem raises
        # the level at once (the status is built every tick only then)
        status = state.status(clock_now) if settings.vehicle.used else None
        if status is not None:
            level, text = vehicle_level(level, text, status)
        if publishing.diagnostics_due(now, level):
            status = status if status is not None else state.status(clock_now)
            publishing.publish([diagnostics_message(evaluation, sample.stamp, config, status,
                                                    level, text)])
        if publishing.markers_due(now):
            publishing.publish([marker_message(evaluation, sample.stamp, config)])
        self._latencies[slot, 1] = (time.time_ns() - sample.received_ns) * 1e-9
        self.published_ticks += 1

    def destroy_node(self):
        if self._descriptions is not None:
            self._descriptions.stop()
        if self._loop is not None:
            self._loop.stop()
        if getattr(self, 'plans', None) is not None:
            self.plans.stop()
        return super().destroy_node()

    def latency_summary(self):
        """One line: ticks, published ticks, latency from JointState receipt to the publication
        of the measures (Float64 topics) and to the end of the tick (after the rate-limited
        diagnostics and markers) p50/p99/max (ms), and the tick's busy time p50/p99 (ms)."""
        count = min(self.published_ticks, LATENCY_HISTORY)
        text = (f'ticks {self.ticks}, published {self.published_ticks}, received '
                f'{self.state.received}, rejected {sum(self.state.rejected.values())}, dropped '
                f'ticks {self._loop.dropped if self._loop is not None else 0}')
        for label, column in (('latency', 0), ('tick end latency', 1)):
            if count:
                p50, p99, top = np.percentile(self._latencies[:count, column],
                                              [50, 99, 100]) * 1e3
                text += f', {label} ms p50 {p50:.3f} p99 {p99:.3f} max {top:.3f}'
        busy = self._loop.busy_s() if self._loop is not None else []
        if len(busy):
            p50, p99 = np.percentile(busy, [50, 99]) * 1e3
            text += f', tick busy ms p50 {p50:.3f} p99 {p99:.3f}'
        return text


def main(args=None, parameter_overrides=()):
    """Console script `manipulability_monitor`: spin the node until Ctrl-C or shutdown. `args`:
    the command line (default sys.argv; only ROS arguments are taken, see command_line);
    `parameter_overrides`: rclpy Parameters set over the command line's (`uwarm-manip monitor
    --urdf`). Returns the exit code: 0, or 2 for bad arguments, parameters or arm files."""
    argv = list(sys.argv if args is None else args)
    prog = os.path.basename(argv[0]) if argv else NODE_NAME
    try:
        if check_arguments(argv) == 'help':
            print(usage(prog, help_lines()), flush=True)
            return 0
    except BrokenPipeError:           # `manipulability_monitor --help | head -1`
        return stdout_closed()
    except RosArgumentError as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        return 2
    rclpy.init(args=argv)
    node = None
    code = 0
    try:
        node = ManipulabilityMonitor(start=False, parameter_overrides=list(parameter_overrides))
        for warning in params_file_warnings(argv, node.get_fully_qualified_name()):
            node.get_logger().warning(warning)
        node.start()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (DescriptionError, ParameterError, ParameterException) as exc:
        print(f'{prog}: error: {" ".join(str(exc).split())}', file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            print(f'{node.get_fully_qualified_name()}: {node.latency_summary()}',
                  file=sys.stderr)
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
