"""Parameter requests to the live monitor as anyone on the DDS domain can send them (issue 25
items 1, 2, 6, 7; issue 23): through the node's own SetParameters service, launch-free.

Oracles: ROS's parameter type rules (a byte array is not a double array; an integer may stand
for a double, as the docs promise), the declaration (parameter_table) for names, ranges and
read-only, rclpy's topic-name rules, and the node's documented contract: a refused request
names the parameter and why, the old value stays, the node keeps answering and publishing.
"""
import threading
import time

import pytest
import rclpy
import test_node
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, SetParameters, SetParametersAtomically
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from test_node import QD, Q, publish_and_wait, running_monitor, spin_until

from uwarm_manip.files.paths import package_file
from uwarm_manip.ros import node as node_module
from uwarm_manip.ros.description_topic import MAX_DESCRIPTION_CHARS
from uwarm_manip.ros.errors import ParameterError
from uwarm_manip.ros.node import ManipulabilityMonitor
from uwarm_manip.ros.parameter_table import BY_NAME, PARAMETERS
from uwarm_manip.ros.params_files import key_matches, params_file_warnings

ros = test_node.ros          # the module fixture: the 6-joint arm at 50 Hz
SERVICE = '/manipulability_monitor/set_parameters'
URDF = 'config/urdf/paper_2link.urdf'
HYDRO = 'config/urdf/paper_2link_hydro.yaml'


def value(kind, payload=None):
    """A ParameterValue of type `kind` ('bytes', 'doubles', ..., 'not_set') holding `payload`."""
    field, code = {'bytes': ('byte_array_value', ParameterType.PARAMETER_BYTE_ARRAY),
                   'doubles': ('double_array_value', ParameterType.PARAMETER_DOUBLE_ARRAY),
                   'integers': ('integer_array_value', ParameterType.PARAMETER_INTEGER_ARRAY),
                   'bools': ('bool_array_value', ParameterType.PARAMETER_BOOL_ARRAY),
                   'strings': ('string_array_value', ParameterType.PARAMETER_STRING_ARRAY),
                   'double': ('double_value', ParameterType.PARAMETER_DOUBLE),
                   'integer': ('integer_value', ParameterType.PARAMETER_INTEGER),
                   'bool': ('bool_value', ParameterType.PARAMETER_BOOL),
                   'string': ('string_value', ParameterType.PARAMETER_STRING),
                   'not_set': (None, ParameterType.PARAMETER_NOT_SET)}[kind]
    msg = ParameterValue(type=code)
    if field is not None:
        setattr(msg, field, payload)
    return msg


class Requester:
    """A client of the monitor's SetParameters service on the test's executor."""

    def __init__(self, executor, probe, service=SERVICE, kind=SetParameters):
        self.executor = executor
        self.client = probe.create_client(kind, service)
        self.kind = kind
        spin_until(executor, self.client.service_is_ready, what=f'{service} ready')

    def send(self, *parameters, timeout=10.0):
        """[SetParametersResult] of one request setting `parameters` ((name, ParameterValue))."""
        request = self.kind.Request(parameters=[ParameterMsg(name=n, value=v)
                                                for n, v in parameters])
        future = self.client.call_async(request)
        spin_until(self.executor, future.done, timeout, what='the SetParameters answer')
        response = future.result()
        return response.results if self.kind is SetParameters else [response.result]


@pytest.fixture(scope='module')
def requester(ros):
    executor, _, probe = ros
    return Requester(executor, probe)


def assert_alive(ros, requester):
    """The node answers a parameter request and publishes the measures of a new JointState."""
    _, monitor, _ = ros
    result, = requester.send(('marker_scale', value('double', 0.002)))
    assert result.successful, result.reason
    assert publish_and_wait(ros, list(monitor.arm.joint_names), Q, QD) is not None


def test_a_byte_array_is_not_a_double_array_and_the_node_lives_on(ros, requester):
    """Issue 25 item 1: `[b'a', b'b', b'c']` for water_current killed the node (ValueError out
    of the callback); `[b'1', b'2', b'3']` was taken as numbers."""
    _, monitor, _ = ros
    before = list(monitor.get_parameter('water_current').value)
    for payload in ([b'a', b'b', b'c'], [b'1', b'2', b'3']):
        result, = requester.send(('water_current', value('bytes', payload)))
        assert not result.successful and result.reason.startswith('water_current: must be an '
                                                                  'array of numbers'), result
    assert list(monitor.get_parameter('water_current').value) == before
    assert_alive(ros, requester)


@pytest.mark.parametrize('name,kind,payload', [
    ('water_current', 'bools', [True, False, True]),
    ('water_current', 'strings', ['1', '2', '3']),
    ('water_current', 'double', 1.0),
    ('imu_mount', 'bytes', [b'\x00'] * 6),
    ('imu_mount', 'strings', ['0'] * 6),
    ('rate_hz', 'string', '50'),
    ('rate_hz', 'bool', True),
    ('rate_hz', 'doubles', [50.0]),
    ('cpu_affinity', 'double', 0.0),
    ('cpu_affinity', 'bool', False),
    ('tick_wait', 'integer', 1),
    ('base_frame', 'integer', 7),
    ('media', 'string', 'water'),
    ('media', 'bytes', [b'w']),
    ('warn_guaranteed_acceleration', 'string', '-.inf'),
])
def test_every_parameter_takes_exactly_its_declared_type(ros, requester, name, kind, payload):
    _, monitor, _ = ros
    before = monitor.get_parameter(name).value
    result, = requester.send((name, value(kind, payload)))
    assert not result.successful, (name, kind)
    assert result.reason.startswith(f'{name}: must be'), result.reason
    assert monitor.get_parameter(name).value == before


def test_integers_stand_for_doubles_as_documented(ros, requester):
    _, monitor, _ = ros
    for name, kind, payload in (('water_current', 'integers', [0, 1, 0]),
                                ('rate_hz', 'integer', 40),
                                ('imu_mount', 'integers', [0, 0, 1, 0, 0, 0])):
        result, = requester.send((name, value(kind, payload)))
        assert result.successful, (name, result.reason)
    assert list(monitor.settings.water_current) == [0.0, 1.0, 0.0]
    assert monitor.settings.rate_hz == 40.0
    for name, kind, payload in (('water_current', 'doubles', [0.0, 0.0, 0.0]),
                                ('rate_hz', 'double', 50.0), ('imu_mount', 'doubles', [])):
        assert requester.send((name, value(kind, payload)))[0].successful


def test_no_exception_leaves_the_parameter_callback(ros, requester, monkeypatch):
    """A defect in the settings (any exception) is a refusal with its reason, logged; the node
    goes on answering and publishing."""
    _, monitor, _ = ros

    def broken(*_args, **_kwargs):
        raise RuntimeError('a defect')
    monkeypatch.setattr(node_module, 'settings_from', broken)
    result, = requester.send(('marker_scale', value('double', 0.003)))
    assert not result.successful and 'RuntimeError: a defect' in result.reason, result.reason
    monkeypatch.undo()
    assert monitor.get_parameter('marker_scale').value == 0.002
    assert_alive(ros, requester)


def test_no_declared_parameter_can_be_deleted(ros, requester):
    """Issue 25 item 2: PARAMETER_NOT_SET (`ros2 param delete`) for imu_mount answered
    successful and undeclared it; every later change was refused."""
    _, monitor, _ = ros
    for param in PARAMETERS:
        result, = requester.send((param.name, value('not_set')))
        assert not result.successful, param.name
        assert monitor.has_parameter(param.name), param.name
    atomic = Requester(ros[0], ros[2], '/manipulability_monitor/set_parameters_atomically',
                       SetParametersAtomically)
    result, = atomic.send(('imu_mount', value('not_set')), ('rate_hz', value('double', 60.0)))
    assert not result.successful and 'cannot be deleted' in result.reason, result.reason
    assert monitor.has_parameter('imu_mount') and monitor.settings.rate_hz == 50.0
    result, = requester.send(('imu_mount', value('doubles', [0.0, 0.0, 0.1, 0.0, 0.0, 0.0])))
    assert result.successful, result.reason
    assert requester.send(('imu_mount', value('doubles', [])))[0].successful
    assert_alive(ros, requester)


def test_an_undeclared_name_is_answered_with_the_name_and_the_nearest(ros, requester):
    """Issue 23: rclpy answered `Invalid access to undeclared parameter(s): []`."""
    result, = requester.send(('rate_hzz', value('double', 10.0)))
    assert not result.successful
    assert "'rate_hzz'" in result.reason and "did you mean 'rate_hz'" in result.reason, \
        result.reason
    result, = requester.send(('zzzz', value('double', 10.0)))
    assert "'zzzz'" in result.reason and 'did you mean' not in result.reason, result.reason


def test_rclpys_own_parameters_still_take_their_values(ros, requester):
    _, monitor, _ = ros
    result, = requester.send(('use_sim_time', value('bool', False)))
    assert result.successful, result.reason
    result, = requester.send(('use_sim_time', value('not_set')))
    assert not result.successful and monitor.has_parameter('use_sim_time')


def test_frame_ids_and_mounts_beyond_their_bounds_are_refused(ros, requester):
    """Issue 25 item 7: base_frame 'a b', '//x', 100 000 characters and imu_mount 1e300 were
    accepted."""
    _, monitor, _ = ros
    for bad in ('a b', '//x', '/x', 'x/', 'x' * 100_000, 'x\n'):
        result, = requester.send(('base_frame', value('string', bad)))
        assert not result.successful and result.reason.startswith('base_frame:'), bad[:10]
        assert len(result.reason) < 400, len(result.reason)
    for good in ('rov/base_link', 'alpha_5.base', 'base-link', ''):
        assert requester.send(('base_frame', value('string', good)))[0].successful, good
    for name in ('imu_mount', 'odometry_mount'):
        for bad in ([1e300, 0, 0, 0, 0, 0], [0, 0, 0, 1e300, 0, 0], [0, 0, 0, 0, 0, 101]):
            result, = requester.send((name, value('doubles', [float(v) for v in bad])))
            assert not result.successful and result.reason.startswith(name), result.reason
    assert monitor.settings.vehicle.imu_mount is None


def test_ranges_are_visible_to_describe(ros):
    """`ros2 param describe` shows the declared range (FloatingPointRange / IntegerRange),
    the constraints in words and read-only."""
    executor, _, probe = ros
    client = probe.create_client(DescribeParameters,
                                 '/manipulability_monitor/describe_parameters')
    spin_until(executor, client.service_is_ready, what='describe_parameters')
    names = [p.name for p in PARAMETERS]
    future = client.call_async(DescribeParameters.Request(names=names))
    spin_until(executor, future.done, what='the descriptors')
    described = {d.name: d for d in future.result().descriptors}
    assert set(described) == set(names)
    rate = described['rate_hz'].floating_point_range[0]
    assert (rate.from_value, rate.to_value) == BY_NAME['rate_hz'].range == (0.1, 2000.0)
    cpu = described['cpu_affinity'].integer_range[0]
    assert cpu.from_value == -1
    assert described['imu_topic'].read_only and not described['rate_hz'].read_only
    assert 'one of sleep, spin' in described['tick_wait'].additional_constraints
    assert '[Hz]' in described['rate_hz'].description
    for name, top in (('max_vehicle_speed', 100.0), ('max_vehicle_angular_speed', 100.0),
                      ('max_vehicle_acceleration', 1e4),
                      ('max_vehicle_angular_acceleration', 1e4)):
        assert described[name].floating_point_range[0].to_value == top, name
        assert f'0 < value <= {top:g}' in described[name].additional_constraints


def test_the_vehicle_limits_reach_the_settings(ros, requester):
    _, monitor, _ = ros
    limits = monitor.settings.vehicle.limits
    assert (limits.max_speed, limits.max_angular_speed, limits.max_acceleration,
            limits.max_angular_acceleration) == (20.0, 35.0, 200.0, 500.0)
    result, = requester.send(('max_vehicle_speed', value('double', 0.0)))
    assert not result.successful and 'max_vehicle_speed' in result.reason
    assert requester.send(('max_vehicle_acceleration', value('integer', 50)))[0].successful
    assert monitor.settings.vehicle.limits.max_acceleration == 50.0
    assert requester.send(('max_vehicle_acceleration', value('double', 200.0)))[0].successful


# ---------------------------------------------------------------- start-up


@pytest.mark.parametrize('name,bad', [('imu_topic', '//x'), ('imu_topic', '~~'),
                                      ('imu_topic', '1abc'), ('odometry_topic', '/odom/'),
                                      ('base_frame', 'a b'), ('imu_mount', [1e300] * 6)])
def test_bad_names_and_mounts_are_refused_at_start_up(name, bad):
    """Issue 25 item 7: an invalid topic name was an RCLError traceback out of the subscription
    (exit 1): now a ParameterError naming the parameter before anything is created (main turns
    it into one line and exit 2, test_cli_ros)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(ParameterError, match=f'^{name}: '):
            ManipulabilityMonitor(context=context, parameter_overrides=[Parameter(name,
                                                                                  value=bad)])
    finally:
        rclpy.shutdown(context=context)


def test_a_misspelt_override_is_warned_about_with_the_nearest_name(monkeypatch):
    from test_node import record_warnings
    logged = record_warnings(monkeypatch, ManipulabilityMonitor)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = ManipulabilityMonitor(context=context, start=False, parameter_overrides=[
            Parameter('rate_hzz', value=100.0), Parameter('rate_hz', value=20.0)])
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    warnings = [m for m in logged if 'rate_hzz' in m]
    assert len(warnings) == 1 and "did you mean 'rate_hz'" in warnings[0], logged


def test_params_file_keys_follow_rcl_wildcards(tmp_path):
    fqn = '/rov/manipulability_monitor'
    for key, matches in (('/**', True), ('/rov/manipulability_monitor', True),
                         ('rov/manipulability_monitor', True), ('/*/manipulability_monitor', True),
                         ('/**/manipulability_monitor', True), ('/rov/*', True),
                         ('/manipulability_monitor', False), ('/arm_monitor', False),
                         ('/rov/arm_monitor', False), ('/*', False)):
        assert key_matches(key, fqn) == matches, key
    other = tmp_path / 'other.yaml'
    other.write_text('/arm_monitor:\n  ros__parameters:\n    rate_hz: 10.0\n')
    mine = tmp_path / 'mine.yaml'
    mine.write_text('/**:\n  ros__parameters:\n    rate_hz: 10.0\n')
    argv = ['prog', '--ros-args', '--params-file', str(other), '--params-file', str(mine)]
    warnings = params_file_warnings(argv, fqn)
    assert len(warnings) == 1, warnings
    assert str(other) in warnings[0] and '/arm_monitor' in warnings[0] and fqn in warnings[0]


# ---------------------------------------------------------------- robot_description


def _description_session(monkeypatch=None, delay_s=0.0):
    """(executor, monitor, probe, publisher of /robot_description) with the topic route; the
    arm's build delayed by `delay_s` (a large description's parse)."""
    if delay_s:
        from uwarm_manip.ros.arm_parameters import ArmRoute
        real = ArmRoute.from_description

        def slow(self, xml, *args, **kwargs):
            time.sleep(delay_s)
            return real(self, xml, *args, **kwargs)
        monkeypatch.setattr(ArmRoute, 'from_description', slow)
    return running_monitor([Parameter('robot_description_source', value='topic'),
                            Parameter('hydrodynamics_file', value=HYDRO),
                            Parameter('rate_hz', value=50.0),
                            Parameter('diagnostics_rate_hz', value=0.0)])


def _publisher(probe):
    return probe.create_publisher(String, '/robot_description', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))


def test_a_description_being_built_does_not_block_parameter_requests(monkeypatch):
    """Issue 25 item 6: a 10 000-joint description held the executor for 74 s. The build runs
    on its own thread: a request sent while it runs is answered at once."""
    session = _description_session(monkeypatch, delay_s=3.0)
    executor, monitor, probe = next(session)
    try:
        requester = Requester(executor, probe)
        with open(package_file(URDF), encoding='utf-8') as f:
            _publisher(probe).publish(String(data=f.read()))
        spin_until(executor, lambda: not monitor.descriptions_idle(), what='the build started')
        started = time.monotonic()
        result, = requester.send(('marker_scale', value('double', 0.004)))
        answered = time.monotonic() - started
        assert result.successful and answered < 1.5, answered
        assert monitor.arm is None                   # still building
        spin_until(executor, lambda: monitor.arm is not None, 15.0, what='the arm')
        assert monitor.settings.output.marker_scale == 0.004
    finally:
        session.close()


def test_refused_descriptions_appear_in_the_diagnostics():
    session = _description_session()
    executor, monitor, probe = next(session)
    try:
        publisher = _publisher(probe)
        publisher.publish(String(data='x' * (MAX_DESCRIPTION_CHARS + 1)))
        spin_until(executor, lambda: monitor.configuration.descriptions_refused == 1,
                   what='the oversized description refused')
        publisher.publish(String(data='<robot name="x"><link/>'))
        spin_until(executor, lambda: monitor.configuration.descriptions_refused == 2,
                   what='the broken description refused')
        seen = []
        sub = probe.create_subscription(DiagnosticArray, '/diagnostics', seen.append, 10)

        def reported():
            values = [{kv.key: kv.value for kv in m.status[0].values} for m in seen]
            return any(v.get('descriptions_refused') == '2' and v.get('last_description_error')
                       for v in values)
        spin_until(executor, reported, what='descriptions_refused in /diagnostics')
        status = seen[-1].status[0]
        assert 'usable robot_description' in status.message, status.message
        probe.destroy_subscription(sub)
        # and the node still takes a good one
        with open(package_file(URDF), encoding='utf-8') as f:
            publisher.publish(String(data=f.read()))
        spin_until(executor, lambda: monitor.arm is not None, 15.0, what='the arm')
    finally:
        session.close()


def test_parameter_requests_and_descriptions_race_without_harm(monkeypatch):
    """Parameter changes on the executor while descriptions are built on their thread: every
    request answered, the settings end as the last request made them, with the last arm."""
    session = _description_session(monkeypatch, delay_s=0.05)
    executor, monitor, probe = next(session)
    try:
        requester = Requester(executor, probe)
        publisher = _publisher(probe)
        with open(package_file(URDF), encoding='utf-8') as f:
            xml = f.read()
        for k in range(20):
            publisher.publish(String(data=xml.replace('<origin xyz="0.42 0 0"',
                                                      f'<origin xyz="0.{42 + k} 0 0"', 1)))
            result, = requester.send(('marker_scale', value('double', 0.001 * (k + 1))))
            assert result.successful, result.reason
        spin_until(executor, lambda: monitor.descriptions_idle() and monitor.arm is not None,
                   15.0, what='the last description built')
        assert monitor.settings.output.marker_scale == pytest.approx(0.020)
        assert monitor.configuration.descriptions_refused == 0
    finally:
        session.close()


def test_a_node_without_the_topic_route_has_no_description_thread(ros):
    _, monitor, _ = ros
    assert monitor.descriptions_idle()
    assert not any(t.name.endswith('_description') and t.is_alive()
                   for t in threading.enumerate() if t.name.startswith('manipulability'))


# ---------------------------------------------------------------- defaults that warn

# The task bag's (bags/rov_arm_6dof_task.mcap) lowest guaranteed water acceleration, sample 353
# of `uwarm-manip replay --csv`: near-singular, 2.59 m/s^2.
TASK_LOW_Q = [0.331673184359, 0.0838649906855, -0.25199286157, 0.221115456239,
              -0.00557728119502, 0.442230912478]
TASK_LOW_QD = [0.0911757885425, -0.334311224656, 0.617969233455, 0.0607838590283,
               -0.303919295142, 0.121567718057]


def test_the_defaults_warn_at_the_task_bags_near_singular_moment(ros):
    """Issue 23 "Defaults never warn": the thresholds shipped were all off, so /diagnostics
    stayed OK at 2.6 m/s^2. By default the node warns below a quarter of the arm's still-water
    guaranteed acceleration at its home pose (q = 0: 13.4 m/s^2 for this arm)."""
    import numpy as np
    from diagnostic_msgs.msg import DiagnosticStatus

    from uwarm_manip.model.evaluation import evaluate
    _, monitor, _ = ros
    arm = monitor.arm
    home = float(evaluate(arm, np.zeros(6), np.zeros(6), current=np.zeros(3))
                 .media['water'].capability.guaranteed_acceleration)
    assert home == pytest.approx(13.39, abs=0.01)
    output = monitor.settings.output
    assert output.warn_guaranteed_acceleration == pytest.approx(0.25 * home, rel=1e-12)
    assert output.error_guaranteed_acceleration == pytest.approx(0.05 * home, rel=1e-12)
    low = float(evaluate(arm, TASK_LOW_Q, TASK_LOW_QD, current=monitor.water_current)
                .media['water'].capability.guaranteed_acceleration)
    assert 0.05 * home < low < 0.25 * home, low
    diagnostics = publish_and_wait(ros, list(arm.joint_names), TASK_LOW_Q, TASK_LOW_QD)
    status = diagnostics.status[0]
    assert status.level == DiagnosticStatus.WARN, status.message
    assert 'guaranteed water acceleration' in status.message
    diagnostics = publish_and_wait(ros, list(arm.joint_names), Q, QD)
    assert diagnostics.status[0].level == DiagnosticStatus.OK, diagnostics.status[0].message


def test_home_position_and_fractions_at_runtime(ros, requester):
    import numpy as np

    from uwarm_manip.model.evaluation import evaluate
    _, monitor, _ = ros
    home_q = [0.3, -0.4, 0.8, 0.1, -0.6, 0.2]
    result, = requester.send(('home_position', value('doubles', home_q)))
    assert result.successful, result.reason
    home = float(evaluate(monitor.arm, home_q, np.zeros(6), current=np.zeros(3))
                 .media['water'].capability.guaranteed_acceleration)
    assert monitor.settings.home.guaranteed == home
    assert monitor.settings.output.warn_guaranteed_acceleration == pytest.approx(0.25 * home)
    for name, kind, payload, words in (
            ('home_position', 'doubles', [0.0] * 5, 'home_position: 5 values for arm'),
            ('error_fraction_of_home', 'double', 0.5, 'must not exceed warn_fraction_of_home'),
            ('warn_fraction_of_home', 'double', 1.5, 'warn_fraction_of_home')):
        result, = requester.send((name, value(kind, payload)))
        assert not result.successful and words in result.reason, result.reason
    # off: the absolute parameter alone is in force
    atomic = Requester(ros[0], ros[2], '/manipulability_monitor/set_parameters_atomically',
                       SetParametersAtomically)
    result, = atomic.send(('warn_fraction_of_home', value('double', 0.0)),
                          ('error_fraction_of_home', value('double', 0.0)))
    assert result.successful, result.reason
    assert monitor.settings.output.warn_guaranteed_acceleration == -float('inf')
    result, = atomic.send(('warn_fraction_of_home', value('double', 0.25)),
                          ('error_fraction_of_home', value('double', 0.05)),
                          ('home_position', value('doubles', [])))
    assert result.successful, result.reason


def test_a_singular_home_pose_turns_the_relative_thresholds_off_and_says_so(monkeypatch):
    from test_node import record_warnings
    logged = record_warnings(monkeypatch, ManipulabilityMonitor)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = ManipulabilityMonitor(context=context, parameter_overrides=[
            Parameter('arm_file', value='config/arms/paper_2link.yaml')])
        try:
            assert node.settings.home.guaranteed == 0.0       # stretched: singular
            assert node.settings.output.warn_guaranteed_acceleration == -float('inf')
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    assert any('not positive' in m and 'set home_position' in m for m in logged), logged


# ---------------------------------------------------------------- a hostile stream

# ROS's parameter types each declared type accepts (an integer stands for a double, as
# documented; an empty array of any type is [] and not generated here).
ACCEPTED = {'bool': {'bool'}, 'integer': {'integer'}, 'double': {'double', 'integer'},
            'string': {'string'}, 'double_array': {'doubles', 'integers'},
            'string_array': {'strings'}}
PAYLOADS = {'bool': lambda r: r.choice([True, False]),
            'integer': lambda r: r.choice([0, -1, 1, 2**62, -2**63]),
            'double': lambda r: r.choice([0.0, -1.5, 1e300, float('nan'), float('-inf')]),
            'string': lambda r: r.choice(['', 'x', '1.0', 'a b', '\x00', 'w' * 5000]),
            'bytes': lambda r: [bytes([r.randrange(256)]) for _ in range(r.randint(1, 8))],
            'bools': lambda r: [r.choice([True, False]) for _ in range(r.randint(1, 8))],
            'integers': lambda r: [r.randint(-5, 5) for _ in range(r.randint(1, 8))],
            'doubles': lambda r: [r.uniform(-1, 1) for _ in range(r.randint(1, 8))],
            'strings': lambda r: [r.choice(['water', '1', '']) for _ in range(r.randint(1, 4))]}


def test_a_stream_of_wrongly_typed_and_deleting_requests_is_refused_to_the_last(ros, requester):
    """400 requests, each a declared parameter with a value of a ROS type it does not accept
    (or PARAMETER_NOT_SET), on both services: every one answered and refused, no value changed,
    and the node goes on publishing (issue 25: 0 crashes, exact counts)."""
    import random
    _, monitor, _ = ros
    rng = random.Random(25)
    atomic = Requester(ros[0], ros[2], '/manipulability_monitor/set_parameters_atomically',
                       SetParametersAtomically)
    before = {p.name: monitor.get_parameter(p.name).value for p in PARAMETERS}
    refused = 0
    for _ in range(400):
        param = rng.choice(PARAMETERS)
        kinds = [k for k in PAYLOADS if k not in ACCEPTED[param.type]] + ['not_set']
        kind = rng.choice(kinds)
        payload = PAYLOADS[kind](rng) if kind != 'not_set' else None
        service = rng.choice([requester, atomic])
        result, = service.send((param.name, value(kind, payload)))
        assert not result.successful, (param.name, kind, payload)
        assert result.reason, (param.name, kind)
        refused += 1
    assert refused == 400
    after = {p.name: monitor.get_parameter(p.name).value for p in PARAMETERS}
    assert after == before
    assert_alive(ros, requester)
