"""uwarm_manip.ros.messages / joint_states / markers: state -> ROS messages, without a node.

Oracles: the library's Evaluation (transcription must be exact), the ellipsoid's defining
quadratic form x^T (A A^T)^-1 x = 1 rebuilt from J, M and the torque limits (independent of the
library's eigen-decomposition), Rodrigues' formula for rotations, exact linear motion for the
finite differences.
"""
import json

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from visualization_msgs.msg import Marker

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.inputs.joint_states import JointStateError, VelocityEstimator, time_to_seconds
from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA, evaluate
from uwarm_manip.model.zonotope import zonogon_polygon, zonotope_triangles
from uwarm_manip.ros.errors import ParameterError
from uwarm_manip.ros.markers import FLAT_THICKNESS_M, rotation_to_quaternion
from uwarm_manip.ros.messages import (
    MonitorStatus,
    build_messages,
    diagnostic_level,
    diagnostics_message,
    marker_message,
    measure_messages,
    stale_messages,
)
from uwarm_manip.ros.topics import DIAGNOSTICS_TOPIC, OutputConfig, output_topics

STAMP = Time(sec=1234, nanosec=500_000_000)


@pytest.fixture(scope='module')
def rov():
    return load_arm(package_file('config/arms/rov_arm_6dof.yaml'))


@pytest.fixture(scope='module')
def paper():
    return load_arm(package_file('config/arms/paper_2link.yaml'))


def quaternion_rotation(quat):
    """3x3 rotation matrix of a quaternion (x, y, z, w): scipy's, an independent oracle."""
    from scipy.spatial.transform import Rotation
    return Rotation.from_quat(quat).as_matrix()


def joint_state(name, position, velocity=(), effort=(), stamp=STAMP):
    msg = JointState(name=list(name), position=[float(v) for v in position],
                     velocity=[float(v) for v in velocity], effort=[float(v) for v in effort])
    msg.header.stamp = stamp
    return msg


def joint_state_to_sample(msg, joint_names):
    """(q, qd or None, stamp s) of `msg` as the node and the bag tools take it: serialized, then
    the compiled decoder (ros.decoding)."""
    from rclpy.serialization import serialize_message

    from uwarm_manip.ros.decoding import RawJointStates
    sec, nanosec, q, qd, _ = RawJointStates(joint_names).decode(serialize_message(msg))
    return q, qd, sec + nanosec * 1e-9


def diagnostic_values(msg):
    return {kv.key: kv.value for kv in msg.status[0].values}


def by_topic(messages):
    out = {}
    for topic, msg in messages:
        assert topic not in out, f'{topic} published twice in one tick'
        out[topic] = msg
    return out


# ------------------------------------------------------------------ JointState input

def test_joint_state_matched_by_name_extra_joints_ignored(rov):
    names = list(rov.joint_names)
    q = np.linspace(-0.5, 0.5, 6)
    order = [3, 0, 5, 1, 4, 2]
    msg = joint_state(['gripper'] + [names[i] for i in order], [9.0] + [q[i] for i in order],
                      velocity=[7.0] + [10 * q[i] for i in order])
    got_q, got_qd, stamp = joint_state_to_sample(msg, rov.joint_names)
    np.testing.assert_array_equal(got_q, q)
    np.testing.assert_array_equal(got_qd, 10 * q)
    assert stamp == 1234.5


@pytest.mark.parametrize('change, reason, field', [
    (dict(name=[], position=[]), 'no_names', 'name'),
    (dict(name=['joint1', 'joint1']), 'duplicate_names', 'name'),
    (dict(position=[0.1]), 'length_mismatch', 'position'),
    (dict(velocity=[0.1, 0.2, 0.3]), 'length_mismatch', 'velocity'),
    (dict(effort=[1.0]), 'length_mismatch', 'effort'),
    (dict(name=['joint1', 'gripper']), 'missing_joint', 'name'),
    (dict(position=[0.1, float('nan')]), 'non_finite', 'position'),
    (dict(velocity=[float('inf'), 0.0]), 'non_finite', 'velocity'),
    (dict(velocity=[float('nan'), 0.0]), 'non_finite', 'velocity'),
])
def test_bad_joint_states_are_rejected_with_field_and_reason(paper, change, reason, field):
    values = dict(name=['joint1', 'joint2'], position=[0.1, 0.2], velocity=[], effort=[])
    values.update(change)
    msg = joint_state(**values)
    with pytest.raises(JointStateError) as info:
        joint_state_to_sample(msg, paper.joint_names)
    assert info.value.reason == reason and info.value.field == field
    assert str(info.value).startswith(f'JointState.{field}: ')


def test_non_finite_value_of_an_ignored_joint_is_accepted(paper):
    msg = joint_state(['joint2', 'gripper', 'joint1'], [0.2, float('nan'), 0.1])
    q, qd, _ = joint_state_to_sample(msg, paper.joint_names)
    np.testing.assert_array_equal(q, [0.1, 0.2])
    assert qd is None


def test_velocities_nan_for_every_arm_joint_are_absent(paper):
    """ros2_control's joint_state_broadcaster without velocity interfaces: NaN velocities (and
    NaN efforts) are no velocities, so they are estimated by differencing, in the node and in
    a bag alike."""
    nan = float('nan')
    msg = joint_state(['joint1', 'joint2', 'gripper'], [0.1, 0.2, 0.0], [nan, nan, 0.5],
                      [nan, nan, nan])
    q, qd, _ = joint_state_to_sample(msg, paper.joint_names)
    np.testing.assert_array_equal(q, [0.1, 0.2])
    assert qd is None


def test_time_to_seconds_is_the_nearest_double():
    from fractions import Fraction
    for sec, nanosec in ((0, 0), (1, 500_000_000), (1234, 1), (1_700_000_000, 123_456_789)):
        exact = sec + Fraction(nanosec, 10**9)
        got = time_to_seconds(Time(sec=sec, nanosec=nanosec))
        assert abs(Fraction(got) - exact) <= Fraction(abs(got)) * 2**-52 + Fraction(1, 10**18)


def test_velocity_by_differences_of_linear_motion():
    q0, rate = np.array([0.1, -0.2, 0.3]), np.array([0.7, -0.4, 1.5])
    est = VelocityEstimator(3)
    qd, source = est.update(q0, None, 10.0)
    np.testing.assert_array_equal(qd, 0.0)          # no history yet
    assert source == 'finite_difference'
    for k, dt in enumerate((0.001, 0.0025, 0.01), start=1):
        t = 10.0 + k * 0.02 + dt
        qd, _ = est.update(q0 + rate * (t - 10.0), None, t)
        np.testing.assert_allclose(qd, rate, rtol=1e-9)


def test_velocity_repeated_and_out_of_order_stamps_keep_previous_estimate():
    est = VelocityEstimator(1)
    est.update(np.array([0.0]), None, 1.0)
    qd, _ = est.update(np.array([0.1]), None, 1.1)
    np.testing.assert_allclose(qd, [1.0])
    qd, _ = est.update(np.array([5.0]), None, 1.1)  # repeated stamp: no division by zero
    np.testing.assert_allclose(qd, [1.0])
    qd, _ = est.update(np.array([0.3]), None, 1.3)  # reference is still (0.1, 1.1)
    np.testing.assert_allclose(qd, [1.0])
    qd, _ = est.update(np.array([0.0]), None, 0.5)  # older stamp: keep estimate, restart
    np.testing.assert_allclose(qd, [1.0])
    qd, _ = est.update(np.array([-0.2]), None, 0.6)
    np.testing.assert_allclose(qd, [-2.0])
    qd, source = est.update(np.array([0.0]), np.array([3.0]), 0.7)   # message velocity wins
    assert source == 'message' and qd[0] == 3.0
    qd, _ = est.update(np.array([0.1]), None, 0.8)
    np.testing.assert_allclose(qd, [1.0])


# ------------------------------------------------------------------ rotations

def rodrigues(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@pytest.mark.parametrize('angle', [0.0, 1e-8, 0.3, 2.0, np.pi - 1e-9, np.pi])
def test_quaternion_of_axis_angle_rotation(angle):
    rng = np.random.default_rng(int(angle * 1000))
    for axis in list(np.eye(3)) + list(rng.normal(size=(5, 3))):
        axis = axis / np.linalg.norm(axis)
        rotation = rodrigues(axis, angle)
        quat = rotation_to_quaternion(rotation)
        expected = np.r_[axis * np.sin(angle / 2), np.cos(angle / 2)]
        assert min(np.abs(quat - expected).max(), np.abs(quat + expected).max()) < 1e-8
        np.testing.assert_allclose(quaternion_rotation(quat), rotation, atol=1e-12)


# ------------------------------------------------------------------ build_messages

def test_output_topics_and_order(rov):
    config = OutputConfig.for_arm(rov, media=('air', 'water'), ellipsoids=('scaled',))
    assert config.media == ('water', 'air')
    topics = output_topics(config)
    assert list(topics) == ['/manipulability_monitor/kinematic/measure',
                            '/manipulability_monitor/water/scaled/measure',
                            '/manipulability_monitor/water/scaled/min_acceleration',
                            '/manipulability_monitor/water/capability/guaranteed_acceleration',
                            '/manipulability_monitor/water/capability/max_deceleration',
                            '/manipulability_monitor/water/vehicle_bias_fraction',
                            '/manipulability_monitor/air/scaled/measure',
                            '/manipulability_monitor/air/scaled/min_acceleration',
                            '/manipulability_monitor/air/capability/guaranteed_acceleration',
                            '/manipulability_monitor/air/capability/max_deceleration',
                            '/manipulability_monitor/air/vehicle_bias_fraction',
                            '/diagnostics', '/manipulability_monitor/ellipsoids']
    ns = output_topics(OutputConfig.for_arm(rov, namespace='rov1/', ellipsoids=('shifted',)))
    assert '/rov1/manipulability_monitor/air/shifted/measure' in ns
    assert '/rov1/manipulability_monitor/air/scaled/min_acceleration' not in ns
    evaluation = evaluate(rov, np.full(6, 0.2), np.full(6, 0.1),       # a moving base
                          base_twist=[0.2, 0.0, 0.1, 0.0, 0.05, 0.1],
                          base_accel=[0.5, -0.2, 0.3, 0.1, 0.0, 0.2])
    built = build_messages(evaluation, STAMP, config, MonitorStatus(received=4))
    assert [t for t, _ in built] == list(topics)
    no_markers = build_messages(evaluation, STAMP, config, MonitorStatus(received=4),
                                markers=False)
    assert [t for t, _ in no_markers] == list(topics)[:-1]
    # The node publishes the measures first, then builds the rate-limited rest with one builder
    # per kind. Both routes against messages made here with rclpy's classes from the
    # Evaluation's arrays read field by field (the minimum acceleration as the smallest semi-axis
    # of the scaled ellipsoid), the topics and the stamp written out: a mislabelled, reordered,
    # restamped or dropped message fails.
    level, text = diagnostic_level(evaluation, config)
    parts = (measure_messages(evaluation, config)
             + [diagnostics_message(evaluation, STAMP, config, MonitorStatus(received=4), level,
                                    text),
                marker_message(evaluation, STAMP, config)])
    prefix = '/manipulability_monitor'
    expected = [(f'{prefix}/kinematic/measure', Float64(data=float(evaluation.kinematic_measure)))]
    for medium in ('water', 'air'):
        water = evaluation.media[medium]
        expected += [
            (f'{prefix}/{medium}/scaled/measure', Float64(data=float(water.scaled.measure))),
            (f'{prefix}/{medium}/scaled/min_acceleration',
             Float64(data=float(np.min(water.scaled.semi_axes)))),
            (f'{prefix}/{medium}/capability/guaranteed_acceleration',
             Float64(data=float(water.capability.guaranteed_acceleration))),
            (f'{prefix}/{medium}/capability/max_deceleration',
             Float64(data=float(water.capability.max_deceleration))),
            (f'{prefix}/{medium}/vehicle_bias_fraction',
             Float64(data=float(water.vehicle_bias_fraction)))]
    assert len({m.data for _, m in expected}) == len(expected)      # a swap would show
    for route in (built, parts, no_markers + [built[-1]]):
        assert route[:11] == expected
        topic, diag = route[11]
        assert topic == '/diagnostics' and diag.header.stamp == Time(sec=1234, nanosec=500_000_000)
        status = diag.status[0]
        assert (status.level, status.name, status.hardware_id) == \
            (DiagnosticStatus.OK, '/manipulability_monitor: manipulability', 'rov_arm_6dof')
        values = diagnostic_values(diag)
        assert values['stamp'] == '1234.5' and values['received'] == '4'
        assert values['water/scaled/measure'] == repr(float(evaluation.media['water'].scaled
                                                            .measure))
        topic, markers = route[12]
        assert topic == f'{prefix}/ellipsoids'
        assert {m.header.stamp.sec for m in markers.markers} == {1234}
        assert {m.header.stamp.nanosec for m in markers.markers} == {500_000_000}
        assert {m.header.frame_id for m in markers.markers} == {'arm_base_link'}
        assert {m.ns for m in markers.markers} == {
            'water/scaled', 'water/scaled/label', 'air/scaled', 'air/scaled/label',
            'water/capability', 'air/capability'}
        scaled = [m for m in markers.markers if m.ns == 'water/scaled'][0]
        np.testing.assert_allclose(         # at the tool, offset by the scaled centre
            [scaled.pose.position.x, scaled.pose.position.y, scaled.pose.position.z],
            evaluation.ee_position + evaluation.media['water'].scaled.center
            * config.marker_scale, rtol=0, atol=1e-15)


@pytest.mark.parametrize('kwargs, text', [
    (dict(media=('mud',)), 'media'), (dict(ellipsoids=('scaled', 'scaled')), 'ellipsoids'),
    (dict(marker_scale=0.0), 'marker_scale'), (dict(marker_scale=float('nan')), 'marker_scale'),
    (dict(warn_measure=-1.0), 'warn_measure'),
    (dict(warn_measure=1.0, error_measure=2.0), 'error_measure'),
    (dict(base_frame=''), 'base_frame'),
])
def test_output_config_refuses_bad_values(rov, kwargs, text):
    with pytest.raises(ValueError, match=text):
        OutputConfig.for_arm(rov, **kwargs)


def test_measures_and_diagnostic_values_transcribe_the_evaluation(rov):
    evaluation = evaluate(rov, np.array([0.3, -0.4, 0.8, 0.1, -0.6, 0.2]),
                          np.array([0.5, -0.3, 0.4, 0.2, 0.6, -0.1]), current=[0.3, 0.0, 0.1])
    config = OutputConfig.for_arm(rov)
    status = MonitorStatus(received=7, rejected={'missing_joint': 2, 'non_finite': 1},
                           velocity_source='finite_difference')
    out = by_topic(build_messages(evaluation, STAMP, config, status))
    prefix = '/manipulability_monitor'
    assert out[f'{prefix}/kinematic/measure'].data == float(evaluation.kinematic_measure)
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            expected = float(evaluation.media[medium].ellipsoid(kind).measure)
            assert out[f'{prefix}/{medium}/{kind}/measure'].data == expected
        semi = evaluation.media[medium].scaled.semi_axes
        assert out[f'{prefix}/{medium}/scaled/min_acceleration'].data == semi.min()
    diag = out[DIAGNOSTICS_TOPIC]
    assert diag.header.stamp == STAMP
    assert diag.status[0].level == DiagnosticStatus.OK
    assert diag.status[0].hardware_id == 'rov_arm_6dof'
    values = diagnostic_values(diag)
    assert float(values['water/scaled/measure']) == float(evaluation.media['water'].scaled.measure)
    np.testing.assert_array_equal(json.loads(values['qd']), evaluation.qd)
    np.testing.assert_array_equal(json.loads(values['water_current']), [0.3, 0.0, 0.1])
    np.testing.assert_array_equal(json.loads(values['air/shifted/center']),
                                  evaluation.media['air'].shifted.center)
    assert values['rejected'] == '3' and values['rejected/missing_joint'] == '2'
    assert values['rejected/no_names'] == '0' and values['received'] == '7'
    assert values['velocity_source'] == 'finite_difference'
    assert float(values['stamp']) == 1234.5


def test_diagnostic_levels_from_thresholds_and_saturation(paper):
    q = np.array([-0.6, 1.2])
    still = evaluate(paper, q, np.zeros(2))
    measure = float(still.media['water'].scaled.measure)

    def level(evaluation, **kwargs):
        config = OutputConfig.for_arm(paper, **kwargs)
        diag = by_topic(build_messages(evaluation, STAMP, config, MonitorStatus()))
        return diag[DIAGNOSTICS_TOPIC].status[0]

    assert level(still).level == DiagnosticStatus.OK
    assert level(still, warn_measure=measure * 0.99).level == DiagnosticStatus.OK
    assert level(still, warn_measure=measure * 1.01).level == DiagnosticStatus.WARN
    status = level(still, warn_measure=measure * 2, error_measure=measure * 1.01)
    assert status.level == DiagnosticStatus.ERROR and 'error_measure' in status.message
    # 12 rad/s: the Coriolis and drag torques alone exceed joint 2's 1500 N m limit.
    fast = evaluate(paper, q, np.array([12.0, 12.0]))
    assert fast.media['water'].scaled.saturated
    status = level(fast)
    assert status.level == DiagnosticStatus.ERROR and 'saturated' in status.message
    values = {kv.key: kv.value for kv in status.values}
    assert values['water/scaled/saturated'] == 'true'
    assert float(values['water/scaled/min_acceleration']) == 0.0


def test_stale_messages_are_stale_and_delete_all(rov):
    config = OutputConfig.for_arm(rov, stale_timeout_s=0.25)
    out = by_topic(stale_messages(STAMP, config, MonitorStatus(received=3, age_s=1.5)))
    assert list(out) == [DIAGNOSTICS_TOPIC, '/manipulability_monitor/ellipsoids']
    status = out[DIAGNOSTICS_TOPIC].status[0]
    assert status.level == DiagnosticStatus.STALE and '1.5 s' in status.message
    assert diagnostic_values(out[DIAGNOSTICS_TOPIC])['received'] == '3'
    markers = out['/manipulability_monitor/ellipsoids'].markers
    assert len(markers) == 1 and markers[0].action == Marker.DELETEALL


def test_planar_flag_must_match_the_task_space(paper):
    evaluation = evaluate(paper, np.array([0.1, 0.2]), np.zeros(2))
    with pytest.raises(ValueError, match='planar'):
        build_messages(evaluation, STAMP, OutputConfig(planar=False), MonitorStatus())
    with pytest.raises(ValueError, match='single-sample'):
        batch = evaluate(paper, np.zeros((2, 2)), np.zeros((2, 2)))
        build_messages(batch, STAMP, OutputConfig(planar=True), MonitorStatus())


# ------------------------------------------------------------------ markers vs the ellipsoid

def ellipsoid_form(arm, evaluation, medium, kind):
    """(A A^T)^-1 of the ellipsoid straight from J, M, the bias and the torque limits (docs/model.md
    section 4), independent of the library's ellipsoid code."""
    result = evaluation.media[medium]
    limits = np.array([joint.effort_limit for joint in arm.joints])
    if kind == 'scaled':
        h_s = result.bias - result.M @ np.linalg.pinv(evaluation.J) @ evaluation.Jdot_qd
        limits = limits - np.abs(h_s)
    a = evaluation.J @ np.linalg.solve(result.M, np.diag(limits))
    return np.linalg.inv(a @ a.T)


def check_markers(arm, evaluation, scale):
    config = OutputConfig.for_arm(arm, marker_scale=scale)
    out = by_topic(build_messages(evaluation, STAMP, config, MonitorStatus()))
    markers = {(m.ns, m.type): m for m in out['/manipulability_monitor/ellipsoids'].markers}
    rows = [('x', 'y', 'z').index(a) for a in evaluation.task_space]
    tool = evaluation.ee_position
    namespaces = set()
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            ellipsoid = evaluation.media[medium].ellipsoid(kind)
            sphere = markers[(f'{medium}/{kind}', Marker.SPHERE)]
            namespaces.add(sphere.ns)
            assert sphere.header.frame_id == arm.base_frame and sphere.header.stamp == STAMP
            o = sphere.pose.orientation
            rotation = quaternion_rotation([o.x, o.y, o.z, o.w])
            assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)
            for k, axis in enumerate(ellipsoid.axes):       # local axis k = ellipsoid axis k
                embedded = np.zeros(3)
                embedded[rows] = axis
                assert abs(abs(rotation[:, k] @ embedded) - 1.0) < 1e-9
            diameters = np.array([sphere.scale.x, sphere.scale.y, sphere.scale.z])
            np.testing.assert_allclose(diameters[:len(rows)], 2 * ellipsoid.semi_axes * scale,
                                       rtol=1e-12)
            if len(rows) == 2:
                assert diameters[2] == FLAT_THICKNESS_M
                assert abs(rotation[:, 2] @ np.eye(3)[2]) == pytest.approx(1.0)
            p = sphere.pose.position
            centre = np.array([p.x, p.y, p.z])
            expected = tool.copy()
            expected[rows] += ellipsoid.center * scale
            np.testing.assert_allclose(centre, expected, atol=1e-12)
            if kind == 'shifted':
                assert np.linalg.norm(ellipsoid.center) > 0
            # Points of the drawn surface, mapped back to task coordinates, satisfy the
            # ellipsoid's quadratic form x^T (A A^T)^-1 x = 1.
            form = ellipsoid_form(arm, evaluation, medium, kind)
            rng = np.random.default_rng(0)
            for u in rng.normal(size=(20, 3)):
                u[len(rows):] = 0.0
                u /= np.linalg.norm(u)
                surface = centre + rotation @ (diameters / 2 * u)
                x = (surface - centre)[rows] / scale
                assert x @ form @ x == pytest.approx(1.0, rel=1e-8)
        arrow = markers[(f'{medium}/shifted/shift', Marker.ARROW)]
        start, end = (np.array([pt.x, pt.y, pt.z]) for pt in arrow.points)
        np.testing.assert_allclose(start, tool, atol=1e-12)
        shifted = evaluation.media[medium].shifted.center
        np.testing.assert_allclose(end[rows], tool[rows] + shifted * scale, atol=1e-12)
        label = markers[(f'{medium}/scaled/label', Marker.TEXT_VIEW_FACING)]
        assert f'{float(evaluation.media[medium].scaled.measure):.4g}' in label.text
    colours = {(m.color.r, m.color.g, m.color.b) for m in markers.values()
               if m.type == Marker.SPHERE}
    assert len(namespaces) == 6 and len(colours) == 6


def test_markers_match_the_ellipsoids_6dof(rov):
    evaluation = evaluate(rov, np.array([0.3, -0.4, 0.8, 0.1, -0.6, 0.2]),
                          np.array([0.5, -0.3, 0.4, 0.2, 0.6, -0.1]))
    check_markers(rov, evaluation, 0.002)


def test_markers_are_flat_ellipses_for_the_planar_paper_arm(paper):
    evaluation = evaluate(paper, np.array([-0.6, 1.2]), np.array([0.7, -0.7]))
    check_markers(paper, evaluation, 0.01)


def test_saturated_scaled_ellipsoid_is_deleted_not_drawn_with_zero_size(paper):
    evaluation = evaluate(paper, np.array([-0.6, 1.2]), np.array([12.0, 12.0]))
    config = OutputConfig.for_arm(paper)
    out = by_topic(build_messages(evaluation, STAMP, config, MonitorStatus()))
    markers = {m.ns: m for m in out['/manipulability_monitor/ellipsoids'].markers}
    assert markers['water/scaled'].action == Marker.DELETE
    assert 'SATURATED' in markers['water/scaled/label'].text
    assert markers['water/inertia_only'].action == Marker.ADD


# ------------------------------------------------------------------ capability outputs

def _support(points, direction):
    return np.max(points @ direction)


def test_zonotope_mesh_is_the_capability_surface(rov):
    """The mesh's faces lie on Z's boundary (each face's vertices reach the support value of
    its normal), the mesh is closed and outward (its divergence-theorem volume is Z's volume
    from the core), and it has two faces of two triangles per generator pair."""
    rng = np.random.default_rng(8)
    capability = evaluate(rov, rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)).media['water'] \
        .capability
    c, g = capability.center, capability.generators
    triangles = zonotope_triangles(c, g)
    assert triangles.shape == (4 * 15, 3, 3)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    for triangle, normal in zip(triangles, normals):
        unit = normal / np.linalg.norm(normal)
        support = unit @ c + np.abs(g @ unit).sum()
        np.testing.assert_allclose(triangle @ unit, support, rtol=1e-12)
    relative = triangles - c
    volume = np.einsum('ti,ti->t', relative[:, 0],
                       np.cross(relative[:, 1], relative[:, 2])).sum() / 6.0
    assert volume == pytest.approx(capability.volume, rel=1e-12)


def test_zonogon_polygon_is_the_planar_capability_boundary(paper):
    capability = evaluate(paper, [0.3, 1.1], [0.7, -0.7]).media['air'].capability
    polygon = zonogon_polygon(capability.center, capability.generators)
    assert polygon.shape == (5, 2)
    np.testing.assert_allclose(polygon[0], polygon[-1], atol=1e-9 * np.abs(polygon).max())
    x, y = polygon[:, 0], polygon[:, 1]
    area = 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])        # shoelace, counter-clockwise
    assert area == pytest.approx(capability.volume, rel=1e-12)
    corners = np.array([capability.center + s1 * capability.generators[0]
                        + s2 * capability.generators[1] for s1 in (-1, 1) for s2 in (-1, 1)])
    for angle in np.linspace(0, 2 * np.pi, 17):
        u = np.array([np.cos(angle), np.sin(angle)])
        assert _support(polygon, u) == pytest.approx(_support(corners, u), rel=1e-12)


def test_capability_markers_topics_and_undefined_braking(rov, paper):
    status = MonitorStatus()
    for arm, kind, points in ((rov, Marker.TRIANGLE_LIST, 4 * 15 * 3),
                              (paper, Marker.LINE_STRIP, 5)):
        config = OutputConfig.for_arm(arm)
        n = arm.dof
        out = by_topic(build_messages(evaluate(arm, np.full(n, 0.4), np.zeros(n)), STAMP, config,
                                      status))
        markers = {m.ns: m for m in out[f'{config.prefix}/ellipsoids'].markers}
        for medium in MEDIA:
            marker = markers[f'{medium}/capability']
            assert marker.type == kind and len(marker.points) == points
            assert f'{config.prefix}/{medium}/capability/guaranteed_acceleration' in out
            # the tool is still: no braking direction, no message (but the topic exists)
            topic = f'{config.prefix}/{medium}/capability/max_deceleration'
            assert topic not in out and topic in output_topics(config)
        values = diagnostic_values(out[DIAGNOSTICS_TOPIC])
        assert values['water/capability/max_deceleration'] == 'null'
        moving = by_topic(build_messages(evaluate(arm, np.full(n, 0.4), np.full(n, 0.3)), STAMP,
                                         config, status, markers=False))
        assert f'{config.prefix}/water/capability/max_deceleration' in moving


def test_guaranteed_acceleration_thresholds(rov):
    evaluation = evaluate(rov, np.full(6, 0.4), np.full(6, 0.2))
    guaranteed = float(evaluation.media['water'].capability.guaranteed_acceleration)
    assert guaranteed > 0.0 and not evaluation.media['water'].scaled.saturated
    level, message = diagnostic_level(evaluation, OutputConfig.for_arm(rov))
    assert level == DiagnosticStatus.OK and 'guaranteed water acceleration' in message
    warn = OutputConfig.for_arm(rov, warn_guaranteed_acceleration=guaranteed + 1.0)
    assert diagnostic_level(evaluation, warn) == (
        DiagnosticStatus.WARN, f'guaranteed water acceleration {guaranteed:.4g} below '
                               f'warn_guaranteed_acceleration {guaranteed + 1.0:.4g}')
    error = OutputConfig.for_arm(rov, warn_guaranteed_acceleration=guaranteed + 2.0,
                                 error_guaranteed_acceleration=guaranteed + 1.0)
    assert diagnostic_level(evaluation, error)[0] == DiagnosticStatus.ERROR
    for bad in ({'warn_guaranteed_acceleration': float('nan')},
                {'error_guaranteed_acceleration': float('inf')},
                {'warn_guaranteed_acceleration': 1.0, 'error_guaranteed_acceleration': 2.0}):
        with pytest.raises(ValueError, match='guaranteed_acceleration'):
            OutputConfig.for_arm(rov, **bad)


# ------------------------------------------------------------------ orientation rows

def _by_ns(array):
    return {marker.ns: marker for marker in array.markers}


def test_six_row_task_draws_linear_and_angular_projections(rov):
    """The pose arm's markers: the projections onto the linear rows are the 3-row arm's own
    ellipsoids and zonotope (J's linear rows are the same; the projection of {A u} onto rows R
    is {A_R u}); the angular projections are the SVD of the angular rows of J M^-1 diag(tau)
    (numpy), drawn at the tool with marker_angular_scale; the angular topics carry the
    figures."""
    import dataclasses
    six = dataclasses.replace(rov, task_space=('x', 'y', 'z', 'rx', 'ry', 'rz'))
    q, qd = np.array([0.1, 0.5, -0.9, 0.2, 0.6, -0.3]), np.full(6, 0.2)
    config6 = OutputConfig.for_arm(six, marker_angular_scale=0.01)
    config3 = OutputConfig.for_arm(rov)
    e6, e3 = evaluate(six, q, qd), evaluate(rov, q, qd)
    m6 = _by_ns(marker_message(e6, STAMP, config6)[1])
    m3 = _by_ns(marker_message(e3, STAMP, config3)[1])
    tool = e6.ee_position
    tau = np.array([j.effort_limit for j in six.joints])
    for medium in MEDIA:
        ns = f'{medium}/inertia_only'
        a, b = m6[ns], m3[ns]
        np.testing.assert_allclose(sorted([a.scale.x, a.scale.y, a.scale.z]),
                                   sorted([b.scale.x, b.scale.y, b.scale.z]), rtol=1e-9)
        angular = m6[ns + '/angular']
        gain = e6.J[3:] @ np.linalg.inv(e6.media[medium].M) * tau
        sigma = np.linalg.svd(gain, compute_uv=False)
        np.testing.assert_allclose(sorted([angular.scale.x, angular.scale.y, angular.scale.z]),
                                   sorted(2 * sigma * 0.01), rtol=1e-9)
        np.testing.assert_allclose([angular.pose.position.x, angular.pose.position.y,
                                    angular.pose.position.z], tool, atol=1e-12)
        shifted = m6[f'{medium}/shifted/angular']
        centre = tool + 0.01 * e6.media[medium].shifted.center[3:]
        np.testing.assert_allclose([shifted.pose.position.x, shifted.pose.position.y,
                                    shifted.pose.position.z], centre, rtol=1e-12)
        linear, own = m6[f'{medium}/capability'], m3[f'{medium}/capability']
        np.testing.assert_allclose([[p.x, p.y, p.z] for p in linear.points],
                                   [[p.x, p.y, p.z] for p in own.points], rtol=1e-9, atol=1e-12)
        assert m6[f'{medium}/capability/angular'].type == Marker.TRIANGLE_LIST
    topics = dict(build_messages(e6, STAMP, config6, MonitorStatus()))
    prefix = '/manipulability_monitor/water/capability/'
    assert topics[prefix + 'guaranteed_angular_acceleration'].data == \
        e6.media['water'].capability.guaranteed_angular_acceleration
    assert topics[prefix + 'max_angular_deceleration'].data == \
        e6.media['water'].capability.max_angular_deceleration
    assert prefix + 'max_angular_deceleration' not in output_topics(config3)


def test_angular_threshold_sets_the_diagnostics_level(rov):
    import dataclasses
    six = dataclasses.replace(rov, task_space=('rx', 'ry', 'rz'))
    evaluation = evaluate(six, np.full(6, 0.3), np.zeros(6))
    figure = evaluation.media['water'].capability.guaranteed_angular_acceleration
    assert evaluation.media['water'].capability.guaranteed_acceleration is None
    level, text = diagnostic_level(evaluation, OutputConfig.for_arm(six))
    assert level == DiagnosticStatus.OK and 'angular acceleration' in text
    config = OutputConfig.for_arm(six, warn_guaranteed_angular_acceleration=figure + 1.0)
    level, text = diagnostic_level(evaluation, config)
    assert level == DiagnosticStatus.WARN and 'warn_guaranteed_angular_acceleration' in text
    config = OutputConfig.for_arm(six, warn_guaranteed_angular_acceleration=figure + 2.0,
                                  error_guaranteed_angular_acceleration=figure + 1.0)
    assert diagnostic_level(evaluation, config)[0] == DiagnosticStatus.ERROR
    with pytest.raises(ParameterError, match='error_guaranteed_angular_acceleration'):
        OutputConfig.for_arm(six, error_guaranteed_angular_acceleration=1.0)
