"""The monitor as a ROS user places it: under a remapped name and namespace, two side by side,
publishers whose QoS cannot match, and the arm from the robot_description topic
(robot_state_publisher's transient-local latch). In-process, DDS isolated by conftest.py.

Oracles: rclpy's own name resolution (what `ros2 topic list` shows for the node's topics and
the graph's node names), the core `evaluate` for the published values, the arm of the same URDF
loaded from its file."""

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from test_node import QD, Q, record_warnings, spin_until, values_of

from uwarm_manip import evaluate
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.ros.node import ManipulabilityMonitor

ARM = [Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
       Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0),
       Parameter('diagnostics_rate_hz', value=0.0)]
URDF = package_file('config/urdf/rov_arm_6dof.urdf')
HYDRO = 'config/urdf/rov_arm_6dof_hydro.yaml'
TOL = 1e-9


class Session:
    """Monitors started in a context made with `args` (command-line ROS arguments, as
    `ros2 run ... --ros-args ...` gives them to every node of the process), and a probe node in
    a context of its own (so that a global `__node:=` remap does not rename it)."""

    def __init__(self, args=(), monitors=({},)):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, args=['monitor', *args] if args else None)
        self.probe_context = rclpy.Context()
        rclpy.init(context=self.probe_context)
        self.monitors = [ManipulabilityMonitor(context=self.context, **kwargs)
                         for kwargs in monitors]
        self.probe = rclpy.create_node('names_probe', context=self.probe_context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.probe_executor = SingleThreadedExecutor(context=self.probe_context)
        for monitor in self.monitors:
            self.executor.add_node(monitor)
        self.probe_executor.add_node(self.probe)
        self.received = {}

    def spin(self, seconds):
        for _ in range(max(1, int(seconds / 0.01))):
            self.executor.spin_once(timeout_sec=0.005)
            self.probe_executor.spin_once(timeout_sec=0.005)

    def until(self, predicate, what, timeout=15.0):
        def both():
            self.executor.spin_once(timeout_sec=0.002)
            return predicate()
        spin_until(self.probe_executor, both, timeout=timeout, what=what)

    def listen(self, msg_type, topic):
        self.received[topic] = []
        self.probe.create_subscription(msg_type, topic, self.received[topic].append, 100)

    def close(self):
        self.executor.shutdown()
        self.probe_executor.shutdown()
        for monitor in self.monitors:
            monitor.destroy_node()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)
        rclpy.shutdown(context=self.probe_context)


def joint_state(names, q, qd, sec):
    msg = JointState(name=list(names), position=[float(v) for v in q],
                     velocity=[float(v) for v in qd])
    msg.header.stamp.sec = sec
    return msg


def statuses(session, name):
    return [s for d in session.received['/diagnostics'] for s in d.status if s.name == name]


def answered(session, publisher, msg, name):
    """Resend `msg` until diagnostics of status `name` carry its stamp."""
    def seen():
        publisher.publish(msg)
        stamp = f'{msg.header.stamp.sec}.0'
        return any(values_of(DiagnosticArray(status=[s])).get('stamp') == stamp
                   for s in statuses(session, name))
    return seen


def test_outputs_follow_a_remapped_name_and_namespace():
    session = Session(['--ros-args', '-r', '__node:=arm_monitor', '-r', '__ns:=/rov'],
                      monitors=[{'parameter_overrides': ARM}])
    try:
        monitor = session.monitors[0]
        assert monitor.get_fully_qualified_name() == '/rov/arm_monitor'
        topics = set(monitor.publishing.publishers)
        assert '/rov/arm_monitor/water/scaled/measure' in topics
        assert '/rov/arm_monitor/ellipsoids' in topics
        assert all(t.startswith('/rov/arm_monitor/') for t in topics if t != '/diagnostics')
        # what the graph shows: the topics as DDS carries them, the input companion renamed too
        session.until(lambda: ('/rov/arm_monitor/kinematic/measure', ['std_msgs/msg/Float64'])
                      in session.probe.get_topic_names_and_types(), 'the remapped topics')
        session.until(lambda: {('arm_monitor', '/rov'), ('arm_monitor_input', '/rov')}
                      <= set(session.probe.get_node_names_and_namespaces()),
                      'the monitor and its input companion')
        in_rov = [n for n in session.probe.get_node_names_and_namespaces() if n[1] == '/rov']
        assert sorted(in_rov) == [('arm_monitor', '/rov'), ('arm_monitor_input', '/rov')]
        (info,) = session.probe.get_publishers_info_by_topic('/rov/arm_monitor/ellipsoids')
        assert (info.node_name, info.node_namespace) == ('arm_monitor', '/rov')
        # the input is the namespaced joint_states, the status name the node's
        session.listen(DiagnosticArray, '/diagnostics')
        session.listen(Float64, '/rov/arm_monitor/water/scaled/measure')
        publisher = session.probe.create_publisher(JointState, '/rov/joint_states', 10)
        msg = joint_state(monitor.arm.joint_names, Q, QD, 77)
        session.until(answered(session, publisher, msg, '/rov/arm_monitor: manipulability'),
                      'diagnostics named /rov/arm_monitor')
        session.until(lambda: session.received['/rov/arm_monitor/water/scaled/measure'],
                      'the namespaced measure')
        expected = float(evaluate(monitor.arm, Q, QD).media['water'].scaled.measure)
        assert session.received['/rov/arm_monitor/water/scaled/measure'][-1].data == \
            pytest.approx(expected, rel=TOL)
    finally:
        session.close()


def test_two_monitors_in_left_and_right_share_no_topic():
    session = Session(monitors=[{'namespace': '/left', 'parameter_overrides': ARM},
                                {'namespace': 'right', 'parameter_overrides': ARM}])
    try:
        left, right = session.monitors
        left_topics = set(left.publishing.publishers)
        right_topics = set(right.publishing.publishers)
        assert left_topics & right_topics == {'/diagnostics'}
        assert '/left/manipulability_monitor/air/shifted/measure' in left_topics
        assert '/right/manipulability_monitor/air/shifted/measure' in right_topics
        session.listen(DiagnosticArray, '/diagnostics')
        session.listen(Float64, '/right/manipulability_monitor/kinematic/measure')
        publisher = session.probe.create_publisher(JointState, '/left/joint_states', 10)
        msg = joint_state(left.arm.joint_names, Q, QD, 91)
        session.until(answered(session, publisher, msg,
                               '/left/manipulability_monitor: manipulability'), 'left output')
        session.spin(0.3)
        assert not session.received['/right/manipulability_monitor/kinematic/measure']
        assert all(values_of(DiagnosticArray(status=[s]))['level'] == 'STALE'
                   for s in statuses(session, '/right/manipulability_monitor: manipulability'))
        assert left.inputs.received >= 1 and right.inputs.received == 0
    finally:
        session.close()


def test_default_joint_states_qos_takes_best_effort_and_reliable_publishers():
    session = Session(monitors=[{'parameter_overrides': ARM}])
    try:
        monitor = session.monitors[0]
        assert monitor.settings.reliability == 'best_effort'
        session.listen(DiagnosticArray, '/diagnostics')
        name = '/manipulability_monitor: manipulability'
        for sec, reliability in ((301, ReliabilityPolicy.BEST_EFFORT),
                                 (302, ReliabilityPolicy.RELIABLE)):
            publisher = session.probe.create_publisher(
                JointState, '/joint_states', QoSProfile(depth=10, reliability=reliability))
            session.until(lambda: publisher.get_subscription_count() > 0, f'{reliability} matched')
            session.until(answered(session, publisher,
                                   joint_state(monitor.arm.joint_names, Q, QD, sec), name),
                          f'diagnostics of the {reliability.name} JointState')
        assert monitor.configuration.incompatible_qos == {}
    finally:
        session.close()


def test_incompatible_publishers_are_logged_once_and_counted(monkeypatch):
    logged = record_warnings(monkeypatch, ManipulabilityMonitor)
    session = Session(monitors=[{'parameter_overrides': ARM + [
        Parameter('joint_states_reliability', value='reliable')]}])
    try:
        monitor = session.monitors[0]
        best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        # a reliable subscription cannot take a best-effort publisher (joint_states on the
        # tick thread's companion node, water_current on the executor)
        publishers = [session.probe.create_publisher(JointState, '/joint_states', best_effort),
                      session.probe.create_publisher(JointState, '/joint_states', best_effort),
                      session.probe.create_publisher(Vector3Stamped, '/water_current',
                                                     best_effort)]
        session.until(lambda: sum(monitor.configuration.incompatible_qos.values()) >= 3,
                      'three incompatible-QoS events')
        assert monitor.configuration.incompatible_qos == {'/joint_states': 2, '/water_current': 1}
        assert all(p.get_subscription_count() == 0 for p in publishers)
        warnings = [m for m in logged if 'cannot match' in m]
        assert sorted(m.split(':')[0] for m in warnings) == ['/joint_states', '/water_current']
        assert all('RELIABILITY' in m for m in warnings), warnings
        session.listen(DiagnosticArray, '/diagnostics')
        session.until(lambda: statuses(session, '/manipulability_monitor: manipulability'),
                      'STALE diagnostics')
        values = values_of(DiagnosticArray(
            status=[statuses(session, '/manipulability_monitor: manipulability')[-1]]))
        assert values['incompatible_qos'] == '3'
        assert values['last_incompatible_qos'].endswith(': RELIABILITY')
    finally:
        session.close()


def _description_publisher(session):
    """A publisher of robot_description as robot_state_publisher (Jazzy) offers it."""
    return session.probe.create_publisher(String, '/robot_description', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))


def test_arm_from_the_robot_description_topic_waits_then_rebuilds_on_change(tmp_path):
    with open(URDF, encoding='utf-8') as f:
        xml = f.read()
    session = Session(monitors=[{'parameter_overrides': [
        Parameter('robot_description_source', value='topic'),
        Parameter('hydrodynamics_file', value=HYDRO),
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0),
        Parameter('diagnostics_rate_hz', value=0.0)]}])
    name = '/manipulability_monitor: manipulability'
    try:
        monitor = session.monitors[0]
        assert monitor.arm is None
        session.listen(DiagnosticArray, '/diagnostics')
        session.until(lambda: statuses(session, name), 'STALE diagnostics while waiting')
        waiting = statuses(session, name)[-1]
        assert waiting.level == DiagnosticStatus.STALE
        assert 'waiting for robot_description on topic /robot_description' in waiting.message
        publisher = session.probe.create_publisher(JointState, '/joint_states', 10)
        session.until(lambda: publisher.get_subscription_count() > 0, 'joint_states matched')
        publisher.publish(joint_state(['a'], [0.0], [0.0], 1))
        session.until(lambda: monitor.inputs.ignored >= 1, 'a JointState ignored while waiting')
        # published before the node subscribed would do too: transient local
        described = _description_publisher(session)
        described.publish(String(data=xml))
        session.until(lambda: monitor.arm is not None, 'the arm from the topic')
        expected_arm = load_urdf_arm(URDF, package_file(HYDRO))
        assert monitor.arm.joint_names == expected_arm.joint_names
        msg = joint_state(monitor.arm.joint_names, Q, QD, 501)
        session.until(answered(session, publisher, msg, name), 'diagnostics of the first arm')
        first = float(evaluate(expected_arm, Q, QD).media['water'].scaled.measure)
        values = values_of(DiagnosticArray(status=[statuses(session, name)[-1]]))
        assert float(values['water/scaled/measure']) == pytest.approx(first, rel=TOL)
        # a changed description (the upper arm 10 cm longer) rebuilds the arm
        changed = xml.replace('<origin xyz="0.42 0 0"', '<origin xyz="0.52 0 0"', 1)
        assert changed != xml
        path = tmp_path / 'changed.urdf'
        path.write_text(changed, encoding='utf-8')
        changed_arm = load_urdf_arm(str(path), package_file(HYDRO))
        first_arm = monitor.arm
        described.publish(String(data=changed))
        session.until(lambda: monitor.arm is not first_arm, 'the arm rebuilt')
        msg = joint_state(monitor.arm.joint_names, Q, QD, 502)
        second = float(evaluate(changed_arm, Q, QD).media['water'].scaled.measure)
        assert abs(second - first) > 1e-3 * first
        session.until(answered(session, publisher, msg, name), 'diagnostics after the change')
        values = values_of(DiagnosticArray(status=[statuses(session, name)[-1]]))
        assert float(values['water/scaled/measure']) == pytest.approx(second, rel=TOL)
        # a broken description is logged and the node keeps its arm
        described.publish(String(data='<robot name="x"><link/>'))
        session.spin(0.3)
        msg = joint_state(monitor.arm.joint_names, Q, QD, 503)
        session.until(answered(session, publisher, msg, name), 'diagnostics after a bad one')
        values = values_of(DiagnosticArray(status=[statuses(session, name)[-1]]))
        assert float(values['water/scaled/measure']) == pytest.approx(second, rel=TOL)
    finally:
        session.close()


@pytest.mark.parametrize('overrides,message', [
    ([Parameter('robot_description_source', value='topic')],
     'parameter hydrodynamics_file: required with robot_description'),
    ([Parameter('robot_description_source', value='file')],
     "robot_description_source: must be one of parameter, topic, got 'file'"),
    ([Parameter('robot_description_source', value='topic'),
      Parameter('hydrodynamics_file', value=HYDRO), Parameter('robot_description', value='<x/>')],
     'parameter robot_description: must be empty with robot_description_source topic'),
])
def test_bad_description_source_is_refused_at_start(overrides, message):
    from uwarm_manip.ros.errors import ParameterError
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(ParameterError, match=message.replace('(', r'\(')):
            ManipulabilityMonitor(context=context, parameter_overrides=overrides)
    finally:
        rclpy.shutdown(context=context)
