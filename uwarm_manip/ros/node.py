"""The online monitor: sensor_msgs/JointState in; measures, diagnostics and ellipsoid markers out.

Every JointState is validated as it is taken and turned into a sample (velocity by finite
differences when the message has none); each tick, at `rate_hz`, evaluates only the latest
sample (no backlog) with the core `evaluate` and publishes what `messages.build_messages`
returns for it, stamped with the JointState stamp. JointStates and ticks are served by a
dedicated thread (`tick_loop.TickLoop`, which says why); parameters and the water_current topic
by the executor. A lock keeps a parameter change from landing in the middle of a tick.
See docs/node.md for topics and parameters.
"""
import sys
import threading
import time
from dataclasses import dataclass, replace

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from ..description.arm_file import load_arm
from ..description.errors import DescriptionError
from ..model.evaluation import evaluate
from ..files.paths import resolve_user_path
from ..description.plausibility import check_dh_arm
from ..description.urdf import parse_urdf, urdf_description_arm
from ..inputs.joint_states import (REJECT_REASONS, JointStateError, LockedJointReader,
                           VelocityEstimator, joint_state_to_sample)
from .messages import MonitorStatus, build_messages, diagnostic_level, stale_messages
from .topics import NODE_NAME, markers_topic, message_class, output_topics
from .errors import ParameterError
from .parameters import PARAMETERS, default_value, descriptor, settings_from
from .tick_loop import TickLoop

STALE_REPEAT_S = 1.0          # while stale, STALE diagnostics are repeated this often, s
WARN_THROTTLE_S = 5.0         # rejected-input warnings at most this often, s
LATENCY_HISTORY = 200_000     # latencies kept for the shutdown statistics
INPUT_DEPTH = 200             # joint_states queue (KEEP_LAST): 0.2 s of 1 kHz input


@dataclass
class _Sample:
    q: np.ndarray
    qd: np.ndarray
    stamp: object             # builtin_interfaces/Time of the JointState
    received_ns: int          # system time of arrival at this process, ns (latency)
    received_s: float         # time.monotonic() when taken (staleness)


class RateLimiter:
    """Decides whether a rate-limited output goes out now: at most `rate_hz` (0 = always)."""

    def __init__(self, rate_hz):
        self.period = 1.0 / rate_hz if rate_hz > 0.0 else 0.0
        self.last = -np.inf

    def due(self, now, force=False):
        if force or now - self.last >= self.period:
            self.last = now
            return True
        return False


# The URDF route (docs/urdf.md), read-only string parameters; '' = not given.
URDF_PARAMETERS = {
    'robot_description': 'URDF XML of the arm (the string robot_state_publisher is given); '
                         'with hydrodynamics_file, instead of arm_file',
    'hydrodynamics_file': 'hydrodynamics file (YAML) of the robot_description arm; a relative '
                          'path is looked up like arm_file',
    'base_link': "first link of the robot_description chain; empty = the hydrodynamics file's "
                 'chain.base_link, else the URDF root',
    'tip_link': "end-effector link of the robot_description chain; empty = the hydrodynamics "
                "file's chain.tip_link, else the only leaf link",
}


JOINT_STATE_NAMES = ('joint_state_names', 'JointState names of the arm\'s joints as '
                     '"<JointState name>=<joint name>" strings, e.g. ["axis_e=r5m_joint5"] (a '
                     'driver\'s names); added to a hydrodynamics file\'s joint_names')


def joint_name_map(values):
    """{JointState name: joint name} of the joint_state_names parameter; ParameterError if bad."""
    if isinstance(values, str) or not all(isinstance(v, str) for v in values):
        raise ParameterError(f'parameter joint_state_names: must be a list of '
                           f'"<JointState name>=<joint name>" strings, got {values!r}')
    out = {}
    for text in values:
        state, separator, joint = (part.strip() for part in text.partition('='))
        if not separator or not state or not joint:
            raise ParameterError(f'parameter joint_state_names: {text!r} is not '
                               f'"<JointState name>=<joint name>"')
        if state in out or joint in out.values():
            raise ParameterError(f'parameter joint_state_names: {text!r} repeats a name')
        out[state] = joint
    return out


def renamed_arm(arm, mapping):
    """A D-H `arm` with JointState names from `mapping` ({JointState name: joint name})."""
    by_joint = {joint: state for state, joint in mapping.items()}
    unknown = sorted(set(by_joint) - set(arm.joint_names))
    if unknown:
        raise ParameterError(f'parameter joint_state_names: arm {arm.name} has no joint(s) '
                           f'{", ".join(unknown)} (joints: {", ".join(arm.joint_names)})')
    names = tuple(by_joint.get(name, name) for name in arm.joint_names)
    if len(set(names)) != len(names):
        raise ParameterError(f'parameter joint_state_names: JointState names {names} repeat')
    return replace(arm, state_names=names)


STRICT_DESCRIPTION = ('strict_description', 'make the robot_description reader\'s warnings '
                      '(elements and attributes that urdfdom ignores, identical duplicates) '
                      'errors that stop the node at start-up')


def load_arm_from_params(node):
    """The arm the node evaluates, from its parameters: `arm_file`, or `robot_description` +
    `hydrodynamics_file` [+ `base_link`, `tip_link`, `strict_description`] (joint names are
    then the URDF's). Warnings are logged; raises ParameterError or
    DescriptionError."""
    node.declare_parameter('arm_file', PARAMETERS['arm_file'][0], descriptor('arm_file'))
    for name, description in URDF_PARAMETERS.items():
        node.declare_parameter(name, '', ParameterDescriptor(
            name=name, description=description, read_only=True))
    name, description = JOINT_STATE_NAMES
    node.declare_parameter(name, [], ParameterDescriptor(
        name=name, description=description, read_only=True, dynamic_typing=True))
    mapping = joint_name_map(node.get_parameter(name).value)
    name, description = STRICT_DESCRIPTION
    node.declare_parameter(name, False, ParameterDescriptor(
        name=name, description=description, read_only=True))
    strict = node.get_parameter(name).value
    if not isinstance(strict, bool):
        raise ParameterError(f'parameter {name}: must be true or false, got {strict!r}')
    warn = node.get_logger().warning
    path = node.get_parameter('arm_file').value
    urdf, hydro, base, tip = (node.get_parameter(name).value for name in URDF_PARAMETERS)
    if urdf:
        if path != PARAMETERS['arm_file'][0]:
            raise ParameterError('parameters arm_file and robot_description: give one, not both')
        if not hydro:
            raise ParameterError('parameter hydrodynamics_file: required with robot_description '
                               '(the water data a URDF has no place for)')
        robot = parse_urdf(urdf, source='parameter robot_description', warn=warn, strict=strict)
        return urdf_description_arm(robot, resolve_user_path(hydro), base or None, tip or None,
                                    warn=warn, joint_names=mapping)
    for name, value in (('hydrodynamics_file', hydro), ('base_link', base), ('tip_link', tip),
                        ('strict_description', strict)):
        if value:
            raise ParameterError(f'parameter {name}: only used with robot_description')
    if not isinstance(path, str) or not path:
        raise ParameterError(f'parameter arm_file: must be a file path, got {path!r}')
    arm = load_arm(resolve_user_path(path))
    check_dh_arm(arm, warn)
    return renamed_arm(arm, mapping) if mapping else arm


class ManipulabilityMonitor(Node):
    """rclpy node `manipulability_monitor` (see the module docstring and docs/node.md)."""

    def __init__(self, **node_kwargs):
        super().__init__(NODE_NAME, **node_kwargs)
        self.arm = load_arm_from_params(self)
        for name in PARAMETERS:
            if name != 'arm_file':
                self.declare_parameter(name, default_value(name, self.arm), descriptor(name))
        self.settings = settings_from(self._parameter_values(), self.arm)
        self._velocity = VelocityEstimator(self.arm.dof)
        # Locked joints (a gripper's jaw) the JointState may carry: the arm is folded again only
        # when one of their values changes (Arm.with_locked, cached by value).
        self._locked = LockedJointReader(self.arm.locked) if self.arm.locked else None
        self._latest = None
        self._dirty = False              # a new sample or new settings since the last tick
        self._stale_published = None     # monotonic time of the last STALE publication
        self._started = time.monotonic()
        self._last_level = None          # diagnostics level last published
        self._current_topic = None       # water current from the topic, overrides the parameter
        self._received = 0
        self._rejected = {reason: 0 for reason in REJECT_REASONS}
        self._last_rejection = ''
        self._velocity_source = 'message'
        self._rejected_current = 0
        self.published_ticks = 0
        self._latencies = np.zeros((LATENCY_HISTORY, 2))   # receipt -> measures, -> tick end, s
        self._publishers_by_topic = {}
        self._lock = threading.Lock()
        self._loop = None
        self._apply(self.settings)
        reliability = (ReliabilityPolicy.BEST_EFFORT if self.settings.reliability == 'best_effort'
                       else ReliabilityPolicy.RELIABLE)
        self._loop = TickLoop(self, JointState, 'joint_states',
                              QoSProfile(depth=INPUT_DEPTH, reliability=reliability),
                              self._on_joint_state, self._on_tick, self.settings.rate_hz,
                              self.settings.tick_wait, self.settings.cpu)
        self.create_subscription(Vector3Stamped, 'water_current', self._on_current, 10)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._loop.start()
        self.get_logger().info(
            f'monitoring arm {self.arm.name} ({", ".join(self.arm.joint_names)}) from '
            f'{self.arm.source} at {self.settings.rate_hz:g} Hz (tick_wait '
            f'{self.settings.tick_wait})')

    # ------------------------------------------------------------ parameters

    def _parameter_values(self, overrides=()):
        values = {name: self.get_parameter(name).value for name in PARAMETERS
                  if name != 'arm_file'}
        values.update({p.name: p.value for p in overrides})
        return values

    def _on_set_parameters(self, parameters):
        try:
            settings = settings_from(self._parameter_values(parameters), self.arm)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        with self._lock:
            self._apply(settings)
        return SetParametersResult(successful=True)

    def _apply(self, settings):
        """Make `settings` current: publishers for its topics, the tick at its rate."""
        self.settings = settings
        wanted = output_topics(settings.output)
        for topic in list(self._publishers_by_topic):
            if topic not in wanted:
                self.destroy_publisher(self._publishers_by_topic.pop(topic))
        for topic, type_name in wanted.items():
            if topic not in self._publishers_by_topic:
                self._publishers_by_topic[topic] = self.create_publisher(
                    message_class(type_name), topic, 10)
        if self._loop is not None:
            self._loop.set_rate(settings.rate_hz)
            self._loop.set_wait(settings.tick_wait)
            self._loop.set_cpu(settings.cpu)
        self._marker_publisher = self._publishers_by_topic[markers_topic(settings.output)]
        self._marker_rate = RateLimiter(settings.marker_rate_hz)
        self._diagnostics_rate = RateLimiter(settings.diagnostics_rate_hz)
        self._dirty = True

    # ------------------------------------------------------------ input

    def _reject(self, reason, text):
        self._rejected[reason] += 1
        self._last_rejection = text
        self.get_logger().warning(f'rejected JointState ({sum(self._rejected.values())} so '
                                  f'far): {text}', throttle_duration_sec=WARN_THROTTLE_S)

    def _on_joint_state(self, msg, received_ns):
        """One JointState (tick thread; received_ns: its arrival, system time ns)."""
        received_s = time.monotonic()
        try:
            q, qd, stamp_s = joint_state_to_sample(msg, self.arm.joint_state_names)
        except JointStateError as exc:
            self._reject(exc.reason, str(exc))
            return
        if self._locked is not None:
            values = self._locked.update(msg)
            if values is not None:
                self.arm = self.arm.with_locked(values)
        qd, self._velocity_source = self._velocity.update(q, qd, stamp_s)
        self._received += 1
        self._latest = _Sample(q, qd, msg.header.stamp, received_ns, received_s)
        self._dirty = True

    def _on_current(self, msg):
        vector = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
        frame = msg.header.frame_id
        problem = None
        if not np.all(np.isfinite(vector)):
            problem = 'vector has NaN or infinite components'
        elif frame and frame != self.arm.base_frame:
            problem = (f'header.frame_id {frame!r} is not the arm base frame '
                       f'{self.arm.base_frame!r} (no tf lookup is done)')
        if problem:
            self._rejected_current += 1
            self.get_logger().warning(f'rejected water_current: {problem}',
                                      throttle_duration_sec=WARN_THROTTLE_S)
            return
        self._current_topic = vector
        self._dirty = True

    # ------------------------------------------------------------ output

    def status(self, now_s=None):
        """The MonitorStatus reported in the diagnostics."""
        now_s = time.monotonic() if now_s is None else now_s
        last = self._latest.received_s if self._latest is not None else self._started
        return MonitorStatus(received=self._received, rejected=dict(self._rejected),
                             last_rejection=self._last_rejection,
                             velocity_source=self._velocity_source,
                             current_source='parameter' if self._current_topic is None
                             else 'topic',
                             rejected_current=self._rejected_current, age_s=now_s - last)

    @property
    def water_current(self):
        """The water current in use (m/s, base frame): the topic's if any, else the parameter."""
        if self._current_topic is not None:
            return self._current_topic
        return self.settings.water_current

    def _publish(self, messages):
        for topic, msg in messages:
            self._publishers_by_topic[topic].publish(msg)

    @property
    def ticks(self):
        return self._loop.ticks if self._loop is not None else 0

    def _on_tick(self, now):
        with self._lock:
            self._tick(now)

    def _tick(self, now):
        """Evaluate and publish the latest sample if it is new, or STALE when there is none."""
        settings = self.settings
        sample = self._latest
        if sample is None or now - sample.received_s > settings.stale_timeout_s:
            if self._stale_published is None or now - self._stale_published >= STALE_REPEAT_S:
                self._stale_published = now
                self._last_level = DiagnosticStatus.STALE
                self._publish(stale_messages(self.get_clock().now().to_msg(), settings.output,
                                             self.status(now)))
            return
        self._stale_published = None
        if not self._dirty:
            return
        self._dirty = False
        evaluation = evaluate(self.arm, sample.q, sample.qd, current=self.water_current)
        level, _ = diagnostic_level(evaluation, settings.output)
        # Nobody displays the markers (no RViz open): do not spend ~0.5 ms building them. The
        # rate limit is asked first: it is free, the subscriber count is a middleware call.
        markers = (self._marker_rate.due(now)
                   and self._marker_publisher.get_subscription_count() > 0)
        diagnostics = self._diagnostics_rate.due(now, force=level != self._last_level)
        self._last_level = level
        self._publish(build_messages(evaluation, sample.stamp, settings.output, None,
                                     markers=False, diagnostics=False))
        slot = self.published_ticks % LATENCY_HISTORY
        self._latencies[slot, 0] = (time.time_ns() - sample.received_ns) * 1e-9
        if markers or diagnostics:          # rate-limited, built after the measures went out
            self._publish(build_messages(evaluation, sample.stamp, settings.output,
                                         self.status(now), markers=markers,
                                         diagnostics=diagnostics, measures=False))
        self._latencies[slot, 1] = (time.time_ns() - sample.received_ns) * 1e-9
        self.published_ticks += 1

    def destroy_node(self):
        if self._loop is not None:
            self._loop.stop()
        return super().destroy_node()

    def latency_summary(self):
        """One line: ticks, published ticks, latency from JointState receipt to the publication
        of the measures (Float64 topics) and to the end of the tick (after the rate-limited
        diagnostics and markers) p50/p99/max (ms), and the tick's busy time p50/p99 (ms)."""
        count = min(self.published_ticks, LATENCY_HISTORY)
        text = (f'ticks {self.ticks}, published {self.published_ticks}, received '
                f'{self._received}, rejected {sum(self._rejected.values())}, dropped ticks '
                f'{self._loop.dropped if self._loop is not None else 0}')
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


def main(args=None):
    """Console script `manipulability_monitor`: spin the node until Ctrl-C or shutdown."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = ManipulabilityMonitor()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (DescriptionError, ParameterError, ParameterException) as exc:
        print(f'{NODE_NAME}: error: {exc}', file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            print(f'{NODE_NAME}: {node.latency_summary()}', file=sys.stderr)
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
