"""Replay with the vehicle's motion from a bag's IMU and odometry topics: a synthetic vehicle in
known motion (closed form) gives the arm base's exact gravity, twist and acceleration at every
JointState stamp, from the samples stamped up to it and never a later one; the measures are the
model's at those inputs; bad vehicle topics and messages are named; the bundled real run."""
import os

import numpy as np
import pytest
from bag_fixtures import BAGS, ROV_ARM, csv_column, read_csv
from test_real_arms import ALPHA5, ALPHA5_HYDRO
from test_vehicle_inputs import G_WORLD, Vehicle, _quaternion

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.errors import BagContentError
from uwarm_manip.bag.output import header, write_bag
from uwarm_manip.bag.pipeline import VEHICLE_COLUMNS
from uwarm_manip.bag.replay import replay
from uwarm_manip.bag.source import typestore
from uwarm_manip.bag.vehicle import VehicleTopics
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.vehicle import Mount
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.model.outputs import KEYS, scalar_columns

T0 = 1_700_000_000
IMU_MOUNT = Mount.from_xyz_rpy([0.4, -0.1, -0.2], [0.0, 0.1, np.pi])   # base in imu_link


def _vec3(values):
    return typestore().types['geometry_msgs/msg/Vector3'](*map(float, values))


def _quat(values):
    return typestore().types['geometry_msgs/msg/Quaternion'](*map(float, values))


def imu_message(stamp_ns, attitude, omega, specific_force, frame='imu_link'):
    types = typestore().types
    return ('/imu', 'sensor_msgs/msg/Imu', stamp_ns, types['sensor_msgs/msg/Imu'](
        header=header(stamp_ns, frame), orientation=_quat(_quaternion(attitude)),
        orientation_covariance=np.zeros(9), angular_velocity=_vec3(omega),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=_vec3(specific_force),
        linear_acceleration_covariance=np.zeros(9)))


def odometry_message(stamp_ns, attitude, velocity, omega, child):
    types = typestore().types
    pose = types['geometry_msgs/msg/Pose'](types['geometry_msgs/msg/Point'](0.0, 0.0, 0.0),
                                           _quat(_quaternion(attitude)))
    twist = types['geometry_msgs/msg/Twist'](_vec3(velocity), _vec3(omega))
    return ('/odometry', 'nav_msgs/msg/Odometry', stamp_ns, types['nav_msgs/msg/Odometry'](
        header=header(stamp_ns, 'odom'), child_frame_id=child,
        pose=types['geometry_msgs/msg/PoseWithCovariance'](pose, np.zeros(36)),
        twist=types['geometry_msgs/msg/TwistWithCovariance'](twist, np.zeros(36))))


def joint_state_message(stamp_ns, names, q, qd):
    types = typestore().types
    return ('/joint_states', 'sensor_msgs/msg/JointState', stamp_ns,
            types['sensor_msgs/msg/JointState'](header=header(stamp_ns), name=list(names),
                                                position=np.asarray(q, dtype=float),
                                                velocity=np.asarray(qd, dtype=float),
                                                effort=np.zeros(0)))


def _seconds(t):
    """Stamp t (s after T0) as the readers see it: whole ns, then sec + nanosec * 1e-9 (near
    T0 a float second resolves 2.4e-7 s, 5e-5 of a 200 Hz period: it shows in a difference)."""
    sec, nanosec = divmod(int(round(t * 1e9)) + T0 * 10**9, 10**9)
    return sec + nanosec * 1e-9


class Scene:
    """A vehicle rolling, pitching, yawing and heaving (test_vehicle_inputs.Vehicle) carrying
    the ROV arm: the IMU at the vehicle's origin (the arm base at IMU_MOUNT in it) at 200 Hz,
    odometry of the arm base itself at 50 Hz, joint states at 100 Hz, over 2 s."""

    def __init__(self, seed=11):
        rng = np.random.default_rng(seed)
        self.arm = load_arm(ROV_ARM)
        self.vehicle = Vehicle(rng)
        self.imu_stamps = 1.0 + np.arange(400) / 200.0
        self.odometry_stamps = 1.0 + 0.003 + np.arange(100) / 50.0
        self.joint_stamps = 1.0 + 0.0042 + np.arange(200) / 100.0
        n = self.arm.dof
        amplitude, rate = rng.uniform(0.2, 0.6, n), rng.uniform(0.5, 1.5, n)
        self.q = amplitude * np.sin(np.outer(self.joint_stamps, rate))
        self.qd = amplitude * rate * np.cos(np.outer(self.joint_stamps, rate))

    def base_motion(self, t):
        """The arm base's exact gravity, twist and acceleration (base frame) at time t."""
        _, attitude = self.vehicle.pose(t)
        v_world, a_world, w, alpha = self.vehicle.derivatives(t)
        rotation, r = IMU_MOUNT.rotation, IMU_MOUNT.translation
        v = attitude.T @ v_world
        a = attitude.T @ a_world
        return (rotation.T @ attitude.T @ G_WORLD,
                np.concatenate([rotation.T @ (v + np.cross(w, r)), rotation.T @ w]),
                np.concatenate([rotation.T @ (a + np.cross(alpha, r)
                                              + np.cross(w, np.cross(w, r))),
                                rotation.T @ alpha]))

    def imu_estimate(self, t):
        """What the unfiltered estimate must give at IMU stamp t, worked out here from the
        exact motion and the rigid-body formula (not inputs.vehicle's Mount): alpha is the last
        difference of the IMU's body rates (sensor frame), the base acceleration
        R^T (a + alpha x r + w x (w x r)) with a = the IMU's exact acceleration (its specific
        force plus gravity, both in the IMU frame) and r the base origin in the IMU frame."""
        earlier = self.imu_stamps[self.imu_stamps < t - 1e-12]
        _, attitude = self.vehicle.pose(t)
        _, a_world, w, _ = self.vehicle.derivatives(t)
        alpha = np.zeros(3)                      # the first sample: no difference yet
        if len(earlier):
            previous = earlier.max()
            dt = _seconds(t) - _seconds(previous)
            alpha = (w - self.vehicle.derivatives(previous)[2]) / dt
        rotation, r = IMU_MOUNT.rotation, IMU_MOUNT.translation
        centripetal = w * np.dot(w, r) - r * np.dot(w, w)       # w x (w x r), expanded
        linear = rotation.T @ (attitude.T @ a_world + np.cross(alpha, r) + centripetal)
        return np.concatenate([linear, rotation.T @ alpha])

    def messages(self):
        out = []
        for t in self.imu_stamps:
            _, attitude = self.vehicle.pose(t)
            v_world, a_world, w, _ = self.vehicle.derivatives(t)
            out.append(imu_message(int(round(t * 1e9)) + T0 * 10**9, attitude, w,
                                   attitude.T @ (a_world - G_WORLD)))
        base_frame = self.arm.base_frame
        for t in self.odometry_stamps:
            _, attitude = self.vehicle.pose(t)
            _, twist, _ = self.base_motion(t)
            out.append(odometry_message(int(round(t * 1e9)) + T0 * 10**9,
                                        attitude @ IMU_MOUNT.rotation, twist[:3], twist[3:],
                                        base_frame))
        for k, t in enumerate(self.joint_stamps):
            out.append(joint_state_message(int(round(t * 1e9)) + T0 * 10**9,
                                           self.arm.joint_state_names, self.q[k], self.qd[k]))
        out.sort(key=lambda item: item[2])
        return out


def test_replay_gives_the_base_motion_at_each_stamp_from_earlier_samples(tmp_path):
    """Unfiltered (cutoff 0), the base's gravity and angular velocity at each JointState
    stamp are the exact ones at the last IMU stamp before it, its velocity the exact one at
    the last odometry stamp before it; its acceleration is exact but for the differenced
    alpha (one half IMU period late). The measures are the model's at exactly those inputs."""
    scene = Scene()
    bag, table = str(tmp_path / 'vehicle.mcap'), str(tmp_path / 'out.csv')
    write_bag(bag, scene.messages())
    topics = VehicleTopics('/imu', '/odometry', imu_mount=IMU_MOUNT, cutoff_hz=0.0)
    summary = replay(bag, scene.arm, csv=table, vehicle=topics, quiet=True)
    assert summary.samples == 200
    header_row, rows = read_csv(table)
    columns = {name: csv_column(header_row, rows, name) for name in VEHICLE_COLUMNS}
    gravity = np.column_stack([columns[f'gravity/{a}'] for a in 'xyz'])
    twist = np.column_stack([columns[f'base_twist/{p}/{a}'] for p in ('linear', 'angular')
                             for a in 'xyz'])
    accel = np.column_stack([columns[f'base_accel/{p}/{a}'] for p in ('linear', 'angular')
                             for a in 'xyz'])
    want = {'gravity': [], 'base_twist': [], 'base_accel': []}
    for k, t in enumerate(scene.joint_stamps):
        t_imu = scene.imu_stamps[scene.imu_stamps <= t + 1e-12].max()
        t_odometry = scene.odometry_stamps[scene.odometry_stamps <= t + 1e-12].max()
        g_imu, twist_imu, accel_imu = scene.base_motion(t_imu)
        _, twist_odometry, _ = scene.base_motion(t_odometry)
        np.testing.assert_allclose(gravity[k], g_imu, atol=1e-9)
        np.testing.assert_allclose(twist[k, 3:], twist_imu[3:], atol=1e-9)
        np.testing.assert_allclose(twist[k, :3], twist_odometry[:3], atol=1e-9)
        estimate = scene.imu_estimate(t_imu)
        np.testing.assert_allclose(accel[k], estimate, rtol=0, atol=1e-9)
        if t_imu > 1.004:   # from the second IMU sample on, off the exact motion by alpha's lag
            assert np.abs(accel[k] - accel_imu).max() < 0.05
        want['gravity'].append(g_imu)
        want['base_twist'].append(np.concatenate([twist_odometry[:3], twist_imu[3:]]))
        want['base_accel'].append(estimate)
    # the measures: the model at the inputs worked out here, not at the CSV's own columns
    evaluation = evaluate(scene.arm, scene.q, scene.qd,
                          **{name: np.array(rows) for name, rows in want.items()})
    expected = scalar_columns(evaluation)
    for key in KEYS:
        np.testing.assert_allclose(csv_column(header_row, rows, key), expected[key],
                                   rtol=1e-8, atol=1e-10, err_msg=key)
    # the vehicle's motion matters: a still base gives other measures
    still = scalar_columns(evaluate(scene.arm, scene.q, scene.qd))
    assert not np.allclose(still['water/vehicle_bias_fraction'],
                           expected['water/vehicle_bias_fraction'])
    assert np.all(still['water/vehicle_bias_fraction'] == 0.0)


def test_a_sample_stamped_after_the_joint_state_is_not_used_even_if_logged_before(tmp_path):
    """Log order is not stamp order: an IMU message logged before a JointState but stamped
    after it must wait for the next JointState (no look-ahead)."""
    arm = load_arm(ROV_ARM)
    names, zeros = arm.joint_state_names, np.zeros(arm.dof)
    level, tilted = np.eye(3), Mount.from_xyz_rpy([0, 0, 0], [0.5, 0.0, 0.0]).rotation
    s = 10**9
    messages = [imu_message(T0 * s + s // 10, level, zeros[:3], -G_WORLD, arm.base_frame),
                imu_message(T0 * s + 3 * s // 10, tilted, zeros[:3], -tilted.T @ G_WORLD,
                            arm.base_frame)]
    messages[1] = messages[1][:2] + (T0 * s + s // 10 + 1,) + messages[1][3:]   # logged early
    messages += [joint_state_message(T0 * s + 2 * s // 10, names, zeros, zeros),
                 joint_state_message(T0 * s + 4 * s // 10, names, zeros, zeros)]
    bag, table = str(tmp_path / 'early.mcap'), str(tmp_path / 'early.csv')
    write_bag(bag, messages)
    replay(bag, arm, csv=table, vehicle=VehicleTopics(imu_topic='/imu', cutoff_hz=0.0),
           quiet=True)
    header_row, rows = read_csv(table)
    gravity = np.column_stack([csv_column(header_row, rows, f'gravity/{a}') for a in 'xyz'])
    g = np.linalg.norm(arm.gravity)
    np.testing.assert_allclose(gravity[0], [0, 0, -g], atol=1e-12)
    np.testing.assert_allclose(gravity[1], tilted.T @ [0, 0, -g], atol=1e-12)


def test_bad_vehicle_topics_and_messages_are_named(tmp_path, capsys):
    scene = Scene()
    bag = str(tmp_path / 'vehicle.mcap')
    messages = scene.messages()
    imu = [k for k, m in enumerate(messages) if m[0] == '/imu']
    bad = messages[imu[5]][3]
    bad.linear_acceleration.y = float('nan')
    unknown = messages[imu[9]]
    unknown[3].header.frame_id = 'camera_link'
    write_bag(bag, messages)
    with pytest.raises(BagContentError, match='no topic /imu_typo; topics in the bag'):
        replay(bag, scene.arm, vehicle=VehicleTopics(imu_topic='/imu_typo'))
    with pytest.raises(BagContentError, match='topic /odometry has type nav_msgs/msg/Odometry, '
                                              'expected sensor_msgs/msg/Imu'):
        replay(bag, scene.arm, vehicle=VehicleTopics(imu_topic='/odometry'))
    # without a mount the IMU's own frame is unknown to a D-H arm: every message refused (the
    # NaN one by the reader; all but the last, stamped after the last JointState, by frame)
    replay(bag, scene.arm, vehicle=VehicleTopics(imu_topic='/imu'))
    err = capsys.readouterr().err
    assert "vehicle message(s) not used (399 imu)" in err
    assert "imu frame 'imu_link' is not a frame fixed to the arm base" in err
    assert '200 sample(s) without imu input' in err
    replay(bag, scene.arm, vehicle=VehicleTopics(imu_topic='/imu', imu_mount=IMU_MOUNT))
    err = capsys.readouterr().err
    assert 'vehicle message(s) not used (1 imu)' in err        # the NaN one; camera_link: mount
    assert 'Imu.linear_acceleration: NaN or infinite values' in err


def test_the_bundled_real_run_from_the_command_line(tmp_path, capsys):
    """The BlueROV2 + Alpha 5 run: the IMU frame is the URDF's vehicle_frame (the chain's
    base), so no mount is given; the vehicle tilts the gravity by up to ~11 degrees."""
    bag = os.path.join(BAGS, 'alpha5_hinsdale2023_traj003-1.mcap')
    table = str(tmp_path / 'alpha5.csv')
    assert main(['replay', bag, '--urdf', ALPHA5, '--hydro', ALPHA5_HYDRO, '--imu-topic', '/imu',
                 '--odometry-topic', '/odometry', '--csv', table]) == 0
    out = capsys.readouterr()
    assert 'replayed 1894 samples' in out.out
    header_row, rows = read_csv(table)
    gravity = np.column_stack([csv_column(header_row, rows, f'gravity/{a}') for a in 'xyz'])
    tilt = np.degrees(np.arccos(-gravity[:, 2] / np.linalg.norm(gravity, axis=1)))
    assert 3.0 < tilt.max() < 20.0
    np.testing.assert_allclose(np.linalg.norm(gravity, axis=1), 9.81, rtol=1e-9)
    fraction = csv_column(header_row, rows, 'water/vehicle_bias_fraction')
    assert 0.0 < np.median(fraction) < 0.05 and fraction.max() < 0.5


def test_replayed_diagnostics_say_what_the_node_says_of_a_vehicle_input(tmp_path):
    """The odometry stops at 2 s of a 3 s run: replay's /diagnostics (the node's messages) name
    it stale and the fallback after its timeout, with the node's keys, as the live node does
    (test_node_vehicle); before, every input is in use."""
    from rosbags.highlevel import AnyReader
    scene = Scene()
    cut_ns = (T0 + 2) * 10**9
    bag, out = str(tmp_path / 'vehicle.mcap'), str(tmp_path / 'out.mcap')
    write_bag(bag, [m for m in scene.messages() if not (m[0] == '/odometry' and m[2] > cut_ns)])
    topics = VehicleTopics('/imu', '/odometry', imu_mount=IMU_MOUNT, timeout_s=0.5)
    replay(bag, scene.arm, out=out, vehicle=topics, quiet=True)
    with AnyReader([tmp_path / 'out.mcap']) as reader:
        found = [c for c in reader.connections if c.topic == '/diagnostics']
        statuses = [reader.deserialize(raw, c.msgtype).status[0]
                    for c, _, raw in reader.messages(connections=found)]
    assert len(statuses) == 200
    for k, status in enumerate(statuses):
        values = {kv.key: kv.value for kv in status.values}
        assert (values['vehicle_inputs'], values['rejected_imu'], values['rejected_odometry']) \
            == ('imu,odometry', '0', '0')
        t = scene.joint_stamps[k]                # the last odometry is stamped 1.983 s
        if t <= 2.0:
            assert values['vehicle_stale'] == values['vehicle_missing'] == '', k
            assert status.level == 0, (k, status.message)
        elif t > 1.983 + 0.5 + 0.005:
            assert values['vehicle_stale'] == 'odometry' and values['vehicle_still'] == 'false'
            assert status.level == 1
            assert 'vehicle input odometry stale: using the IMU alone' in status.message
