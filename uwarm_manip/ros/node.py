"""The online monitor: sensor_msgs/JointState in; measures, diagnostics and ellipsoid markers out.

The node class wires ROS to the functions that do the work, and holds the executor's side:
the parameters and their callback (`parameters.settings_from`), the low-rate inputs (the
water_current topic, the robot_description topic's arms) and the publishers. What the executor
decides goes to the tick thread as one immutable snapshot (`configuration.Configuration`,
swapped whole by reference: no lock); the tick thread (`tick_loop.TickLoop`, which says why it
is not the executor) takes the JointStates and the vehicle's IMU and odometry and runs the
ticks (`monitor_tick.MonitorTick`: evaluation and publication). The description thread
(`description_topic`) builds the arm of each robot_description and hands it back to the
executor (a queue and a guard condition). docs/architecture.md says which thread owns what;
docs/node.md the node's topics and parameters.
"""
import sys
from pathlib import Path

import rclpy
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_policy_name_from_kind
from sensor_msgs.msg import Imu, JointState

from ..description.errors import DescriptionError
from ..files.pipes import stdout_closed
from .arm_parameters import DESCRIPTION_TOPIC, load_arm_from_params
from .command_line import check_arguments, usage
from .configuration import (
    Configuration,
    with_current,
    with_incompatible_qos,
    with_refused_description,
)
from .description_topic import DescriptionTopic
from .errors import ParameterError, RosArgumentError
from .monitor_tick import WARN_THROTTLE_S, MonitorTick, summary_line
from .parameter_table import BY_NAME, help_lines, nearest
from .parameters import SETTINGS_PARAMETERS, request_checked, settings_from
from .params_files import params_file_warnings, undeclared_overrides
from .plan_checker import PlanChecker
from .publishing import Publishers
from .realtime import lock_memory
from .tick_loop import ExtraInput, TickLoop
from .topics import NODE_NAME

INPUT_DEPTH = 200             # joint_states queue (KEEP_LAST): 0.2 s of 1 kHz input
VEHICLE_DEPTH = 100           # imu / odometry queues: 0.5 s of a 200 Hz IMU
VEHICLE_TYPES = {'imu': Imu, 'odometry': Odometry}
RETIRE_PERIOD_S = 1.0         # how often retired publishers are looked at (destroyed)


def _reliability(name):
    return ReliabilityPolicy.BEST_EFFORT if name == 'best_effort' else ReliabilityPolicy.RELIABLE


class ManipulabilityMonitor(Node):
    """rclpy node `manipulability_monitor` (see the module docstring and docs/node.md). Its
    outputs are under its fully qualified name, as resolved by rclpy (`-r __ns:=`, `__node:=`).
    The tick thread starts at the end of the constructor, or with `start()` when `start` is
    False (the console script: a Ctrl-C while the node is being built then leaves no thread
    running without a node to stop it). `configuration`: the executor's snapshot in force;
    `work`: the tick thread's MonitorTick (its `inputs`: the JointState and vehicle state)."""

    def __init__(self, start=True, **node_kwargs):
        super().__init__(NODE_NAME, **node_kwargs)
        self._names = {'node_name': self.get_name(), 'namespace': self.get_namespace()}
        self._route = load_arm_from_params(self)
        for name in SETTINGS_PARAMETERS:
            self.declare_parameter(name, BY_NAME[name].default_value(self._route.current),
                                   BY_NAME[name].descriptor())
        for name in undeclared_overrides(self):
            near = nearest(name)
            self.get_logger().warning(
                f'parameter {name!r} given (params file or -p) is not a parameter of this node '
                f'and is ignored{f"; did you mean {near!r}?" if near else ""}')
        # the parameters' values in force, as rclpy gives them (the executor's)
        self._values = {name: self.get_parameter(name).value for name in SETTINGS_PARAMETERS}
        settings = settings_from(self._values, self._route.arm, **self._names)
        self.publishing = Publishers(self)
        topic = self.resolve_topic_name(DESCRIPTION_TOPIC)
        self.configuration = Configuration(
            settings, self._route.arm, self.publishing.update(settings.output, 0),
            waiting_for=f'robot_description on topic {topic}' if self._route.from_topic else '')
        self.work = MonitorTick(self, lambda: self.configuration, self._tick_policy)
        self._loop: TickLoop = TickLoop(
            self, JointState, 'joint_states',
            QoSProfile(depth=INPUT_DEPTH, reliability=_reliability(settings.reliability)),
            self.work.joint_state, self.work.tick, settings.rate_hz, settings.tick_wait,
            settings.cpu, on_incompatible_qos=self._incompatible_qos('joint_states'),
            extra=self._vehicle_inputs(settings.vehicle), raw=True,
            priority=settings.realtime_priority)
        self.create_subscription(Vector3Stamped, 'water_current', self._take_current, 10,
                                 event_callbacks=self._event_callbacks('water_current'), raw=True)
        self._descriptions = (DescriptionTopic(
            self, lambda xml: self._route.from_description(xml), self._use_arm,
            self._refuse_description, self._event_callbacks(DESCRIPTION_TOPIC))
            if self._route.from_topic else None)
        if self._descriptions is not None:
            self.get_logger().info(f'waiting for the arm\'s URDF on topic {topic}')
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(RETIRE_PERIOD_S, lambda: self.publishing.retire(self.work.adopted),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))    # also in sim time
        self.plans = PlanChecker(self, settings.plan_topic) if settings.plan_topic else None
        if start:
            self.start()

    def start(self):
        """Start the tick thread: from now on the node takes JointStates and publishes."""
        if self.settings.lock_memory:
            problem = lock_memory()
            if problem:
                self.get_logger().error(problem)
            else:
                self.get_logger().info('process memory locked in RAM (mlockall)')
        if self.configuration.arm is not None:
            self._log_arm(self.configuration.arm)
        self._loop.start()

    def _log_arm(self, arm):
        settings = self.settings
        self.get_logger().info(
            f'monitoring arm {arm.name} ({", ".join(arm.joint_names)}) from {arm.source} at '
            f'{settings.rate_hz:g} Hz (tick_wait {settings.tick_wait})')
        if settings.home is not None:
            log = (self.get_logger().info if settings.home.guaranteed > 0.0
                   else self.get_logger().warning)
            log(f'arm {arm.name}: {settings.home.describe()}')

    @property
    def settings(self):
        """The MonitorSettings in force (the executor's)."""
        return self.configuration.settings

    @property
    def inputs(self):
        """The tick thread's TickInputs (read them only)."""
        return self.work.inputs

    @property
    def arm(self):
        """The arm evaluated now (its locked joints folded at their latest values)."""
        return self.work.inputs.arm

    @property
    def water_current(self):
        """The water current in use (m/s, base frame): the topic's if any, else the parameter."""
        return self.configuration.water_current

    @property
    def loop(self):
        """The TickLoop serving the JointStates and the ticks."""
        return self._loop

    @property
    def ticks(self):
        return self._loop.ticks

    @property
    def published_ticks(self):
        return self.work.published_ticks

    def status(self, now_s=None):
        """The MonitorStatus reported in the diagnostics."""
        return self.work.status(now_s)

    def latency_summary(self):
        """The statistics line printed at shutdown (monitor_tick.summary_line)."""
        return summary_line(self.work, self._loop)

    def _tick_policy(self):
        return self._loop.policy

    def _warn(self, text):
        self.get_logger().warning(text, throttle_duration_sec=WARN_THROTTLE_S)

    # ------------------------------------------------------------ low-rate inputs (executor)

    def _take_current(self, msg):
        self.configuration, problem = with_current(self.configuration, msg)
        if problem:
            self._warn(f'rejected water_current: {problem}')

    def _vehicle_inputs(self, vehicle):
        """The configured vehicle topics as inputs of the tick thread (taken in order of arrival
        with the JointStates: a sample published before a JointState is used for it)."""
        return [ExtraInput(VEHICLE_TYPES[kind], vehicle.topic(kind), QoSProfile(
            depth=VEHICLE_DEPTH, reliability=_reliability(getattr(vehicle, f'{kind}_reliability'))),
            self.work.vehicle(kind), self._incompatible_qos(vehicle.topic(kind)), raw=True)
            for kind in vehicle.used]

    def _incompatible_qos(self, topic):
        """The incompatible-QoS callback of subscription `topic` (executor): counted in the
        diagnostics, logged once per topic."""
        resolved = self.resolve_topic_name(topic)

        def callback(info):
            policy = qos_policy_name_from_kind(info.last_policy_kind)
            self.configuration, first = with_incompatible_qos(
                self.configuration, resolved, policy, max(info.total_count_change, 1))
            if first:
                self.get_logger().warning(
                    f'{resolved}: a publisher offers a QoS this subscription cannot match '
                    f'(policy {policy}); none of its messages arrive (logged once; counted in '
                    f'the diagnostics as incompatible_qos)')
        return callback

    def _event_callbacks(self, topic):
        return SubscriptionEventCallbacks(incompatible_qos=self._incompatible_qos(topic))

    def descriptions_idle(self):
        """True when no robot_description waits, is being built or waits for the executor."""
        return self._descriptions is None or self._descriptions.idle()

    def _use_arm(self, arm):
        """An arm the description thread built (executor): current, with settings for it
        (ParameterError when the parameters do not fit it)."""
        self._apply(settings_from(self._values, arm, **self._names), arm=arm, waiting_for='')
        self._log_arm(arm)

    def _refuse_description(self, problem):
        problem = ' '.join(str(problem).split())
        self.get_logger().error(f'robot_description not used: {problem[:500]}',
                                throttle_duration_sec=WARN_THROTTLE_S)
        self.configuration = with_refused_description(
            self.configuration, problem, self.resolve_topic_name(DESCRIPTION_TOPIC))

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
        values = dict(self._values)
        values.update((p.name, p.value) for p in parameters if p.name in values)
        try:
            request_checked(parameters)
            settings = settings_from(values, self.configuration.arm, **self._names)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._values = values
        self._apply(settings)
        return SetParametersResult(successful=True)

    def _apply(self, settings, **changes):
        """Make `settings` current (executor): the publishers of its outputs, the tick thread's
        rate, waiting, CPU and priority, and the next Configuration with any further `changes`
        (a new arm)."""
        generation = self.configuration.generation + 1
        self.configuration = self.configuration.changed(
            settings=settings, publishers=self.publishing.update(settings.output, generation),
            **changes)
        loop = self._loop
        loop.set_rate(settings.rate_hz)
        loop.set_wait(settings.tick_wait)
        loop.set_cpu(settings.cpu)
        loop.set_priority(settings.realtime_priority)

    def destroy_node(self):
        for part in ('_descriptions', '_loop', 'plans'):    # those that were made
            if getattr(self, part, None) is not None:
                getattr(self, part).stop()
        return super().destroy_node()


def main(args=None, parameter_overrides=()):
    """Console script `manipulability_monitor`: spin the node until Ctrl-C or shutdown. `args`:
    the command line (default sys.argv; only ROS arguments are taken, see command_line);
    `parameter_overrides`: rclpy Parameters set over the command line's (`uwarm-manip monitor
    --urdf`). Returns the exit code: 0, or 2 for bad arguments, parameters or arm files."""
    argv = list(sys.argv if args is None else args)
    prog = Path(argv[0]).name if argv else NODE_NAME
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
