"""The monitor node on a moving vehicle (in-process nodes, DDS isolated by conftest.py).

Oracles: the vehicle's motion worked out by hand from the message contents for a simple case
(a 90 degree pitch turns gravity onto the base's x axis), the inputs.vehicle VehicleTimeline fed
the same samples for a general motion (the node's plumbing: stamps, order, mounts), the core
`evaluate` at those inputs, and replay/check of the real BlueROV2 + Alpha 5 bag for the node
fed by `play` (the same numbers within the live-vs-replay tolerance of test_bag_live.py).
"""
import json
import math
import os

import numpy as np
import pytest
from bag_fixtures import BAGS, csv_column, read_csv
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu
from test_node import Probe, running_monitor, spin_until, values_of
from test_real_arms import ALPHA5, ALPHA5_HYDRO
from test_vehicle_inputs import G_WORLD, Vehicle, _quaternion

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.check import check
from uwarm_manip.bag.vehicle import VehicleTopics
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.inputs.vehicle import (
    Mount,
    Mounts,
    VehicleMotion,
    VehicleTimeline,
    imu_sample,
    odometry_sample,
)
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.model.outputs import scalar_values
from uwarm_manip.ros.topics import DIAGNOSTICS_TOPIC, OutputConfig

TOL = 1e-9                  # as test_node.py and test_bag_live.py
ARM = 'config/arms/rov_arm_6dof.yaml'
Q = np.array([0.3, -0.4, 0.8, 0.1, -0.6, 0.2])
QD = np.array([0.5, -0.3, 0.4, 0.2, 0.6, -0.1])
VEHICLE = [Parameter('imu_topic', value='/imu'), Parameter('odometry_topic', value='/odometry'),
           Parameter('imu_qos_reliability', value='reliable'),
           Parameter('odometry_qos_reliability', value='reliable')]


class VehicleProbe(Probe):
    """test_node's Probe with IMU and odometry publishers."""

    def __init__(self, topics, context=None):
        super().__init__(topics, context=context)
        self.imu = self.create_publisher(Imu, '/imu', 50)
        self.odometry = self.create_publisher(Odometry, '/odometry', 50)

    def connected(self, topics):
        return (super().connected(topics) and self.imu.get_subscription_count() > 0
                and self.odometry.get_subscription_count() > 0)


def monitor(parameters, probe_class=VehicleProbe):
    """running_monitor of the 6-joint arm (every tick's diagnostics): (executor, monitor,
    probe)."""
    yield from running_monitor([Parameter('arm_file', value=ARM), Parameter('rate_hz', value=100.0),
                                Parameter('stale_timeout_s', value=30.0),
                                Parameter('marker_rate_hz', value=1.0),
                                Parameter('diagnostics_rate_hz', value=0.0), *parameters],
                               probe_class)


@pytest.fixture
def ros():
    yield from monitor(VEHICLE)


def _stamp(seconds):
    sec = math.floor(seconds)
    return int(sec), int(round((seconds - sec) * 1e9))


def imu_msg(t, quaternion, omega, force, frame=''):
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = _stamp(t)
    msg.header.frame_id = frame
    o = msg.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
    w, a = msg.angular_velocity, msg.linear_acceleration
    w.x, w.y, w.z = (float(v) for v in omega)
    a.x, a.y, a.z = (float(v) for v in force)
    return msg


def odometry_msg(t, quaternion, linear, angular, child=''):
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = _stamp(t)
    msg.header.frame_id = 'odom'
    msg.child_frame_id = child
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
    v, w = msg.twist.twist.linear, msg.twist.twist.angular
    v.x, v.y, v.z = (float(x) for x in linear)
    w.x, w.y, w.z = (float(x) for x in angular)
    return msg


def joint_state(ros, t):
    """Publish the arm at (Q, QD) stamped `t` (s) and wait for its diagnostics and measures."""
    executor, node, probe = ros
    stamp = _stamp(t)
    probe.clear()
    probe.send(node.arm.joint_names, Q, QD, stamp)
    spin_until(executor, lambda: probe.diagnostics_for(stamp) is not None,
               what=f'diagnostics stamped {stamp}')
    config = node.settings.output
    topics = [(f'{config.prefix}/{s.key}', k) for k, s in enumerate(config.topic_scalars)]
    spin_until(executor, lambda: all(probe.received[topic] for topic, _ in topics),
               what='the measures')
    return probe.diagnostics_for(stamp)


def published(ros):
    """(len(topic_scalars),) last Float64 values, in topic_scalars order."""
    _, node, probe = ros
    config = node.settings.output
    return np.array([probe.last(f'{config.prefix}/{s.key}').data for s in config.topic_scalars])


def expected(ros, **motion):
    _, node, _ = ros
    evaluation = evaluate(node.arm, Q, QD, current=np.zeros(3), **motion)
    return evaluation, scalar_values(evaluation, node.settings.output.topic_scalars)


def vector(values, key):
    return np.array(json.loads(values[key]))


def test_a_pitched_vehicle_turns_gravity_onto_the_base_x_axis(ros):
    """By hand: the IMU (frame '' = the arm base) pitched 90 degrees nose down about y: the
    world's gravity (0, 0, -g) reads (g, 0, 0) in the base; the base turns at the gyro's rate
    and moves at the odometry's velocity; the specific force (-g, 0, 0.5) plus gravity is an
    acceleration of 0.5 m/s^2 along base z; no angular acceleration from one gyro sample."""
    executor, node, probe = ros
    g = float(np.linalg.norm(node.arm.gravity))
    pitch = (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4))
    omega, velocity = (0.1, -0.2, 0.3), (0.2, 0.0, -0.1)
    probe.imu.publish(imu_msg(100.0, pitch, omega, (-g, 0.0, 0.5)))
    probe.odometry.publish(odometry_msg(100.0, pitch, velocity, (0.0, 0.0, 0.0)))
    diagnostics = joint_state(ros, 100.01)
    values = values_of(diagnostics)
    gravity, twist = np.array([g, 0.0, 0.0]), np.array(velocity + omega)
    accel = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(vector(values, 'gravity'), gravity, atol=1e-12)
    np.testing.assert_allclose(vector(values, 'base_twist'), twist, atol=1e-12)
    np.testing.assert_allclose(vector(values, 'base_accel'), accel, atol=1e-12)
    assert diagnostics.status[0].level == DiagnosticStatus.OK, diagnostics.status[0].message
    assert values['vehicle_inputs'] == 'imu,odometry' and values['vehicle_missing'] == ''
    evaluation, want = expected(ros, gravity=gravity, base_twist=twist, base_accel=accel)
    np.testing.assert_allclose(published(ros), want, rtol=TOL, atol=TOL)
    fraction = probe.last('/manipulability_monitor/water/vehicle_bias_fraction').data
    assert fraction == pytest.approx(float(evaluation.media['water'].vehicle_bias_fraction),
                                     rel=TOL) and fraction > 0.0
    assert probe.last('/manipulability_monitor/air/vehicle_bias_fraction').data > 0.0
    _, still = expected(ros)                      # and the vehicle's motion does matter
    assert np.max(np.abs(published(ros) - still) / np.maximum(np.abs(still), 1e-9)) > 1e-3


def test_a_moving_vehicle_matches_the_vehicle_timeline_fed_the_same_samples(ros):
    """A rolling, heaving vehicle: IMU at 50 Hz in frame imu_link at a configured mount,
    odometry of the base at 25 Hz; the JointState's state equals evaluate at the state of an
    inputs.vehicle VehicleTimeline fed the same samples (the last ones stamped after the
    JointState must not count)."""
    executor, node, probe = ros
    mount = [0.4, -0.1, -0.2, 0.0, 0.1, math.pi]
    assert node.set_parameters([Parameter('imu_mount', value=mount)])[0].successful
    vehicle = Vehicle(np.random.default_rng(3))
    imu, odometry = [], []
    for k in range(30):
        t = 50.0 + k / 50.0
        _, attitude = vehicle.pose(t)
        v_world, a_world, w_body, _ = vehicle.derivatives(t)
        imu.append(imu_msg(t, _quaternion(attitude), w_body, attitude.T @ (a_world - G_WORLD),
                           'imu_link'))
        if k % 2:
            odometry.append(odometry_msg(t + 0.003, _quaternion(attitude), attitude.T @ v_world,
                                         w_body))
    for msg in imu + odometry:
        (probe.imu if isinstance(msg, Imu) else probe.odometry).publish(msg)
    t_joint = 50.0 + 27.5 / 50.0          # before the last IMU and odometry samples
    values = values_of(joint_state(ros, t_joint))
    motion = VehicleMotion(node.arm.gravity, expect=('imu', 'odometry'))
    timeline = VehicleTimeline(motion, Mounts(node.arm, Mount.from_xyz_rpy(mount[:3],
                                                                           mount[3:])))
    for msg in imu:
        timeline.add(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, imu_sample(msg))
    for msg in odometry:
        timeline.add(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                     odometry_sample(msg))
    state = timeline.state(t_joint)
    for key in ('gravity', 'base_twist', 'base_accel'):
        np.testing.assert_allclose(vector(values, key), getattr(state, key), rtol=1e-12,
                                   atol=1e-12)
    assert np.linalg.norm(state.base_accel[3:]) > 0.01       # a moving vehicle indeed
    _, want = expected(ros, gravity=state.gravity, base_twist=state.base_twist,
                       base_accel=state.base_accel)
    np.testing.assert_allclose(published(ros), want, rtol=TOL, atol=TOL)


def test_missing_and_stale_inputs_warn_naming_them_and_recover(ros):
    executor, node, probe = ros
    diagnostics = joint_state(ros, 200.0)
    status, values = diagnostics.status[0], values_of(diagnostics)
    assert status.level == DiagnosticStatus.WARN
    assert status.message == ("vehicle input imu missing, odometry missing: using a still "
                              "base with the arm file's gravity")
    assert values['vehicle_missing'] == 'imu,odometry' and values['vehicle_still'] == 'true'
    _, still = expected(ros)                     # the fallback is the fixed base exactly
    np.testing.assert_allclose(published(ros), still, rtol=TOL, atol=TOL)
    level = (0.0, 0.0, 0.0, 1.0)
    probe.imu.publish(imu_msg(200.1, level, (0.0, 0.0, 0.2), (0.0, 0.0, 9.81)))
    status = joint_state(ros, 200.2).status[0]
    assert status.level == DiagnosticStatus.WARN
    assert status.message == 'vehicle input odometry missing: using the IMU alone (vehicle ' \
                             'velocity 0)'
    probe.odometry.publish(odometry_msg(200.3, level, (0.5, 0.0, 0.0), (0.0, 0.0, 0.2)))
    diagnostics = joint_state(ros, 200.7)      # the IMU sample is 0.6 s old: stale
    assert diagnostics.status[0].message == 'vehicle input imu stale: using the odometry alone'
    assert values_of(diagnostics)['vehicle_stale'] == 'imu'
    probe.imu.publish(imu_msg(200.8, level, (0.0, 0.0, 0.2), (0.0, 0.0, 9.81)))
    probe.odometry.publish(odometry_msg(200.8, level, (0.5, 0.0, 0.0), (0.0, 0.0, 0.2)))
    diagnostics = joint_state(ros, 200.85)
    assert diagnostics.status[0].level == DiagnosticStatus.OK, diagnostics.status[0].message
    values = values_of(diagnostics)
    assert values['vehicle_missing'] == '' and values['vehicle_stale'] == ''
    np.testing.assert_allclose(vector(values, 'base_twist')[[0, 5]], [0.5, 0.2], atol=1e-12)


def test_hostile_vehicle_messages_are_counted_and_the_node_goes_on(ros):
    executor, node, probe = ros
    level = (0.0, 0.0, 0.0, 1.0)
    probe.imu.publish(imu_msg(300.0, level, (math.nan, 0.0, 0.0), (0.0, 0.0, 9.81)))
    probe.imu.publish(imu_msg(300.0, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
    probe.imu.publish(imu_msg(300.0, level, (0.0, 0.0, 0.0), (math.inf, 0.0, 9.81)))
    probe.imu.publish(imu_msg(300.0, level, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81), 'nowhere'))
    probe.odometry.publish(odometry_msg(300.0, (0.0, 0.0, 0.0, 0.0), (0, 0, 0), (0, 0, 0)))
    probe.odometry.publish(odometry_msg(300.0, level, (1e308 * 10, 0, 0), (0, 0, 0)))
    diagnostics = joint_state(ros, 300.05)
    values = values_of(diagnostics)
    assert values['rejected_imu'] == '4' and values['rejected_odometry'] == '2'
    assert "imu frame 'nowhere'" in values['last_vehicle_rejection']
    assert 'imu_mount' in values['last_vehicle_rejection']
    assert values['vehicle_missing'] == 'imu,odometry'
    probe.imu.publish(imu_msg(300.1, level, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
    probe.odometry.publish(odometry_msg(300.1, level, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    diagnostics = joint_state(ros, 300.15)
    assert diagnostics.status[0].level == DiagnosticStatus.OK, diagnostics.status[0].message
    assert node.inputs.tick_errors == 0


def test_vehicle_parameters_at_runtime(ros):
    executor, node, probe = ros
    assert node.settings.vehicle.used == ('imu', 'odometry')
    refused = node.set_parameters([Parameter('imu_topic', value='/other')])[0]
    assert not refused.successful and 'read-only' in refused.reason
    for name, value, words in (('imu_mount', [1.0, 2.0], 'imu_mount: must be an array of numbers'),
                               ('odometry_mount', [0.0] * 5 + [math.nan], 'odometry_mount'),
                               ('imu_timeout_s', 0.0, 'imu_timeout_s'),
                               ('vehicle_cutoff_hz', -1.0, 'vehicle_cutoff_hz')):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and words in result.reason, result.reason
    probe.imu.publish(imu_msg(400.0, (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
    joint_state(ros, 400.0)
    assert node.inputs.vehicle_state is not None
    for name, value in (('vehicle_cutoff_hz', 2.0), ('odometry_timeout_s', 1.5),
                        ('imu_mount', [0.0, 0.0, 0.1, 0.0, 0.0, 0.5]), ('imu_mount', [])):
        before = node.inputs.timeline
        assert node.set_parameters([Parameter(name, value=value)])[0].successful, name
        # the tick thread adopts the new configuration at its next message or tick
        spin_until(executor, lambda: node.work.adopted == node.configuration.generation,
                   what='the new configuration adopted')
        assert node.inputs.timeline is not before       # the estimate starts afresh
    assert node.settings.vehicle.cutoff_hz == 2.0
    assert dict(node.settings.vehicle.timeout_s) == {'imu': 0.5, 'odometry': 1.5}
    assert node.settings.vehicle.imu_mount is None


def test_without_vehicle_topics_the_results_are_bit_identical():
    """No vehicle parameter: the node calls evaluate as before, every Float64 equal to the bit;
    the default QoS of the (unused) vehicle subscriptions is best effort."""
    gen = monitor([], Probe)
    ros = next(gen)
    try:
        _, node, probe = ros
        assert node.settings.vehicle.used == ()
        assert node.settings.vehicle.imu_reliability == 'best_effort'
        values = values_of(joint_state(ros, 500.0))
        assert 'vehicle_inputs' not in values
        evaluation = evaluate(node.arm, Q, QD, current=np.zeros(3))
        assert json.loads(values['gravity']) == list(evaluation.gravity)
        want = scalar_values(evaluation, node.settings.output.topic_scalars)
        assert published(ros).tolist() == want.tolist()
    finally:
        gen.close()


def real_run_part(target, start_s=4.0, stop_s=9.0):
    """Seconds [start_s, stop_s) of the bundled BlueROV2 + Alpha 5 run (all its topics) as an
    MCAP bag at `target`, the recorded bytes as they are: (JointStates, IMU, odometry) counts."""
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import StoragePlugin, Writer

    from uwarm_manip.bag.source import typestore
    with AnyReader([Path(BAGS) / 'alpha5_hinsdale2023_traj003-1.mcap']) as reader:
        first = reader.start_time
        counts = {}
        with Writer(target, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
            out = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=typestore())
                   for c in reader.connections}
            for con, log_ns, raw in reader.messages(start=first + int(start_s * 1e9),
                                                    stop=first + int(stop_s * 1e9)):
                writer.write(out[con.id], log_ns, raw)
                counts[con.topic] = counts.get(con.topic, 0) + 1
    return counts


def test_play_monitor_and_check_of_the_real_run_equal_replay(tmp_path, capsys, monkeypatch):
    """5 s of the BlueROV2 + Alpha 5 run played (with its /imu and /odometry) into the node at
    2x and recorded (the recorder's queues deepened: on a loaded machine the recorder, one
    Python callback per message in this process, fell behind by a queue of odometry now and
    then): check with the same vehicle topics passes at the live-vs-replay
    tolerance; the node's water measure at every recorded stamp equals replay's CSV; check
    without the vehicle topics is refused, naming them."""
    from uwarm_manip.apps.live import record_live_run
    from uwarm_manip.bag import record
    monkeypatch.setattr(record, 'RECORD_QOS_DEPTH', 5000)
    bag = str(tmp_path / 'part')
    played = real_run_part(bag)
    target = tmp_path / 'live.mcap'
    with open(ALPHA5) as stream:
        urdf = stream.read()
    counts, _ = record_live_run(bag, target, None, rate=2.0, parameters=[
        ('robot_description', urdf), ('hydrodynamics_file', os.path.abspath(ALPHA5_HYDRO)),
        ('imu_topic', '/imu'), ('odometry_topic', '/odometry'),
        ('imu_qos_reliability', 'reliable'), ('odometry_qos_reliability', 'reliable'),
        ('rate_hz', 50.0), ('stale_timeout_s', 30.0), ('marker_rate_hz', 1.0),
        ('diagnostics_rate_hz', 0.0), ('media', ['water']), ('ellipsoids', ['scaled'])])
    assert played['/imu'] > 90 and played['/odometry'] > 450
    for topic in ('/joint_states', '/imu', '/odometry'):
        assert counts[topic] == played[topic], topic
    arm = load_urdf_arm(ALPHA5, ALPHA5_HYDRO)
    config = OutputConfig.for_arm(arm, media=['water'], ellipsoids=['scaled'])
    report = check(str(target), arm, config=config, vehicle=VehicleTopics('/imu', '/odometry'))
    assert report.ticks >= 20, report.lines(TOL)      # ~120 on an idle machine
    assert not report.failed(TOL), '\n'.join(report.lines(TOL))
    rows = {d.measure: d for d in report.deviations}
    assert rows['gravity'].count == 3 * report.ticks and rows['base_accel'].max_abs < 1e-9
    table = str(tmp_path / 'replay.csv')
    assert main(['replay', bag, '--urdf', ALPHA5, '--hydro', ALPHA5_HYDRO, '--imu-topic', '/imu',
                 '--odometry-topic', '/odometry', '--csv', table]) == 0
    header, csv_rows = read_csv(table)
    stamps = np.array(csv_column(header, csv_rows, 'stamp'))
    measure = np.array(csv_column(header, csv_rows, 'water/scaled/measure'))
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    live = []
    with AnyReader([Path(target)]) as reader:
        connections = [c for c in reader.connections if c.topic == DIAGNOSTICS_TOPIC]
        for con, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, con.msgtype)
            status = msg.status[0]
            if status.level != DiagnosticStatus.STALE:
                values = {kv.key: kv.value for kv in status.values}
                live.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                             float(values['water/scaled/measure'])))
    live = np.array(live)
    rows = np.searchsorted(stamps, live[:, 0] - 5e-7)         # CSV stamps: 1e-9 s digits
    np.testing.assert_allclose(stamps[rows], live[:, 0], atol=1e-6)
    np.testing.assert_allclose(live[:, 1], measure[rows], rtol=TOL)
    assert len(live) == report.ticks
    capsys.readouterr()
    assert main(['check', str(target), '--urdf', ALPHA5, '--hydro', ALPHA5_HYDRO]) == 2
    assert 'vehicle inputs (imu,odometry)' in capsys.readouterr().err
    assert main(['check', str(target), '--urdf', ALPHA5, '--hydro', ALPHA5_HYDRO,
                 '--imu-topic', '/imu', '--odometry-topic', '/odometry']) == 0
    assert 'PASS' in capsys.readouterr().out


def test_default_best_effort_vehicle_subscriptions_connect_to_reliable_publishers():
    """The probe's publishers are reliable; the node's default best-effort subscriptions match
    them (the fixture waits for the match), and a sample sent once is used."""
    gen = monitor([Parameter('imu_topic', value='/imu'),
                   Parameter('odometry_topic', value='/odometry')])
    ros = next(gen)
    try:
        _, node, probe = ros
        assert node.settings.vehicle.imu_reliability == 'best_effort'
        probe.imu.publish(imu_msg(600.0, (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.3), (0.0, 0.0, 9.81)))
        values = values_of(joint_state(ros, 600.05))
        assert values['vehicle_missing'] == 'odometry'
        assert vector(values, 'base_twist')[5] == pytest.approx(0.3, abs=1e-12)
    finally:
        gen.close()


def test_vehicle_messages_waiting_for_a_joint_state_are_bounded():
    """Without JointStates (or with their clock far behind) vehicle messages cannot wait for
    ever: beyond MAX_PENDING_VEHICLE the oldest is dropped and counted, the reason naming it."""
    from types import SimpleNamespace

    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.inputs.joint_states import DEFAULT_LIMITS
    from uwarm_manip.ros.parameters import VehicleSettings
    from uwarm_manip.ros.state import MAX_PENDING_VEHICLE, TickInputs
    warnings = []
    state = TickInputs(warnings.append)
    state.adopt(SimpleNamespace(arm=load_arm(ARM), settings=SimpleNamespace(
        limits=DEFAULT_LIMITS, vehicle=VehicleSettings(imu_topic='/imu'))))
    for k in range(MAX_PENDING_VEHICLE + 3):
        state.ingest_vehicle('imu', imu_msg(10.0 + k * 0.01, (0.0, 0.0, 0.0, 1.0),
                                            (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
    status = state.status_fields(0.0)
    assert status['rejected_vehicle']['imu'] == 3 and len(warnings) == 3
    assert 'stamped 10.020000000 s' in status['last_vehicle_rejection']
    assert 'are the clocks apart' in status['last_vehicle_rejection']


def test_play_picks_the_vehicle_topics_of_a_bag(tmp_path):
    from uwarm_manip.bag.errors import BagContentError
    from uwarm_manip.bag.play import play_topics
    bag = os.path.join(BAGS, 'alpha5_hinsdale2023_traj003-1.mcap')
    assert play_topics(bag, '/joint_states') == {'/joint_states': 'sensor_msgs/msg/JointState',
                                                 '/imu': 'sensor_msgs/msg/Imu',
                                                 '/odometry': 'nav_msgs/msg/Odometry'}
    assert list(play_topics(bag, '/joint_states', imu_topic='', odometry_topic='')) == [
        '/joint_states']
    assert list(play_topics(bag, '/joint_states', odometry_topic='')) == ['/joint_states',
                                                                          '/imu']
    with pytest.raises(BagContentError, match='/joint_states has type sensor_msgs/msg/JointState'
                                              ', expected sensor_msgs/msg/Imu'):
        play_topics(bag, '/joint_states', imu_topic='/joint_states')
    with pytest.raises(BagContentError, match='no topic /gyro'):
        play_topics(bag, '/joint_states', imu_topic='/gyro')
    paper = os.path.join(BAGS, 'paper_2link_sweep_qd_0_0.mcap')
    assert list(play_topics(paper, '/joint_states')) == ['/joint_states']
