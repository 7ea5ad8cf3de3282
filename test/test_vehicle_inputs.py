"""The vehicle's motion from IMU and odometry samples (uwarm_manip/inputs/vehicle.py) against a
rigid vehicle whose motion is known in closed form: its sensors are synthesised from the exact
pose, velocity and acceleration, and what comes out must be the arm base's exact gravity, twist
and acceleration (docs/model.md section 7)."""
import math

import numpy as np
import pytest

from uwarm_manip.description.spatial import rpy_matrix
from uwarm_manip.inputs.vehicle import (
    ImuSample,
    LowPass,
    Mount,
    Mounts,
    OdometrySample,
    VehicleMotion,
    VehicleTimeline,
    imu_sample,
    odometry_sample,
    quaternion_matrix,
)

G_WORLD = np.array([0.0, 0.0, -9.81])


def _quaternion(rotation):
    """(x, y, z, w) of a rotation matrix (Shepperd), w >= 0."""
    r = rotation
    trace = np.trace(r)
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        quat = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        quat = [0.0] * 4
        quat[i] = s / 4
        quat[j] = (r[j, i] + r[i, j]) / s
        quat[k] = (r[k, i] + r[i, k]) / s
        quat[3] = (r[k, j] - r[j, k]) / s
    quat = np.array(quat)
    return quat if quat[3] >= 0 else -quat


class Vehicle:
    """A rigid vehicle: world position p(t) and attitude R(t) = Rz(yaw) Ry(pitch) Rx(roll) with
    sinusoidal angles (a wave-basin motion), derivatives by complex steps (exact)."""

    def __init__(self, rng):
        self.amplitude = rng.uniform(0.05, 0.3, 6)
        self.rate = rng.uniform(0.5, 2.0, 6)
        self.phase = rng.uniform(0, 2 * np.pi, 6)

    def _signals(self, t):
        return self.amplitude * np.sin(self.rate * t + self.phase)

    def pose(self, t):
        s = self._signals(t)
        return s[:3], _rotation(*s[3:])

    def derivatives(self, t):
        """World velocity, acceleration, and body angular velocity and acceleration at t."""
        h = 1e-30

        def position(x):
            return self.amplitude[:3] * np.sin(self.rate[:3] * x + self.phase[:3])

        def velocity(x):
            return self.amplitude[:3] * self.rate[:3] * np.cos(self.rate[:3] * x + self.phase[:3])

        v = velocity(t)
        a = np.imag(velocity(t + 1j * h)) / h

        def body_rate(x):
            rotation = _rotation(*(self.amplitude[3:] * np.sin(self.rate[3:] * x + self.phase[3:])))
            step = 1e-30
            dr = np.imag(_rotation(*(self.amplitude[3:] * np.sin(self.rate[3:] * (x + 1j * step)
                                                                 + self.phase[3:])))) / step
            skew = rotation.T @ dr
            return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])

        w = body_rate(t)
        dt = 1e-5
        alpha = (body_rate(t + dt) - body_rate(t - dt)) / (2 * dt)   # smooth: 1e-10 accurate
        return v, a, w, alpha


def _rotation(roll, pitch, yaw):
    """Rz Ry Rx, complex-safe."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def test_quaternion_and_rpy_rotations_agree():
    rng = np.random.default_rng(1)
    for _ in range(20):
        rotation = rpy_matrix(*rng.uniform(-3, 3, 3))
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-14)
        np.testing.assert_allclose(quaternion_matrix(*_quaternion(rotation)), rotation,
                                   atol=1e-14)
    with pytest.raises(ValueError):
        quaternion_matrix(0, 0, 0, 0)


def test_a_tilted_imu_at_rest_gives_gravity_in_the_base_and_no_acceleration():
    """At rest the specific force is -g: the base's acceleration is 0 and its gravity the
    world's turned into it, through the mount as well."""
    attitude = rpy_matrix(0.123, -0.143, 0.5)            # the Hinsdale recording's tilt
    mount = Mount.from_xyz_rpy([0.25, -0.11, 0.005], [0.0, 0.3, 1.57])
    motion = VehicleMotion([0, 0, -9.81], imu_mount=mount, cutoff_hz=0.0)
    gravity_sensor = attitude.T @ G_WORLD
    motion.update_imu(1.0, _quaternion(attitude), np.zeros(3), -gravity_sensor)
    state = motion.state(1.0)
    np.testing.assert_allclose(state.gravity, mount.rotation.T @ gravity_sensor, atol=1e-12)
    np.testing.assert_allclose(state.base_twist, 0.0, atol=1e-12)
    np.testing.assert_allclose(state.base_accel, 0.0, atol=1e-12)
    assert not state.still and state.missing == ()


def test_sensors_of_a_moving_vehicle_give_the_base_motion():
    """A vehicle rolling, pitching, yawing and heaving: IMU (attitude, gyro, specific force)
    and odometry (twist in its own frame) synthesised at 400 Hz at two mounts; the estimate at
    the base equals the base's exact gravity, twist and acceleration (the filters are set wide
    open: only the differencing of alpha lags, by half a sample)."""
    rng = np.random.default_rng(5)
    vehicle = Vehicle(rng)
    imu_mount = Mount.from_xyz_rpy([0.3, -0.1, 0.05], [0.1, -0.2, 0.4])
    odometry_mount = Mount.from_xyz_rpy([-0.2, 0.0, 0.1], [0.0, 0.0, 3.0])
    motion = VehicleMotion([0, 0, -9.81], imu_mount=imu_mount, odometry_mount=odometry_mount,
                           cutoff_hz=0.0, expect=('imu', 'odometry'))
    dt = 1.0 / 400.0
    for k in range(800):
        t = 1.0 + k * dt
        position, attitude = vehicle.pose(t)
        v_world, a_world, w_body, alpha_body = vehicle.derivatives(t)
        # the vehicle body frame is the world-attitude frame; sensors sit rigidly on it at
        # identity pose here; the mounts put the arm base elsewhere
        sensor_v = attitude.T @ v_world
        sensor_f = attitude.T @ (a_world - G_WORLD)
        motion.update_imu(t, _quaternion(attitude), w_body, sensor_f)
        # an odometry frame at identity on the vehicle too, with its own mount to the base
        motion.update_odometry(t, _quaternion(attitude), sensor_v, w_body)
    state = motion.state(t)
    # the exact base motion: the base at imu_mount in the vehicle frame (the IMU's)
    rotation, r = imu_mount.rotation, imu_mount.translation
    expected_a = rotation.T @ (attitude.T @ a_world + np.cross(alpha_body, r)
                               + np.cross(w_body, np.cross(w_body, r)))
    np.testing.assert_allclose(state.gravity, rotation.T @ attitude.T @ G_WORLD, atol=1e-12)
    np.testing.assert_allclose(state.base_twist[3:], rotation.T @ w_body, atol=1e-12)
    # alpha by backward differences: one half-step lag, O(dt) of the angular jerk
    np.testing.assert_allclose(state.base_accel[3:], rotation.T @ alpha_body, atol=5e-3)
    np.testing.assert_allclose(state.base_accel[:3], expected_a, atol=5e-3)
    # the velocity comes from the odometry, carried by its own mount
    o_rot, o_r = odometry_mount.rotation, odometry_mount.translation
    np.testing.assert_allclose(state.base_twist[:3],
                               o_rot.T @ (sensor_v + np.cross(w_body, o_r)), atol=1e-12)


def test_low_pass_step_response_and_irregular_stamps():
    filter_ = LowPass(1.0)
    tau = 1.0 / (2 * math.pi)
    filter_.update(0.0, [0.0])
    assert filter_.update(tau, [1.0])[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-12)
    # two half steps = one whole step for a constant input
    other = LowPass(1.0)
    other.update(0.0, [0.0])
    other.update(tau / 2, [1.0])
    assert other.update(tau, [1.0])[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-12)
    assert other.update(tau / 3, [5.0])[0] == pytest.approx(1.0 - math.exp(-1.0))  # older: ignored


def test_stale_inputs_fall_back_to_a_still_base_and_are_named():
    motion = VehicleMotion([0, -9.81, 0], timeout_s=0.5, expect=('imu', 'odometry'))
    state = motion.state(0.0)
    assert state.still and state.missing == ('imu', 'odometry')
    np.testing.assert_array_equal(state.gravity, [0, -9.81, 0])
    motion.update_imu(1.0, (0, 0, 0, 1), [0.1, 0, 0], [0, 0, 9.81])
    state = motion.state(1.2)
    assert not state.still and state.missing == ('odometry',)
    np.testing.assert_allclose(state.base_twist[3:], [0.1, 0, 0])
    late = motion.state(1.6)
    assert late.still and late.missing == ('imu', 'odometry')
    np.testing.assert_array_equal(late.base_twist, 0.0)


def test_angular_acceleration_is_never_differenced_across_sensors():
    """Odometry first (no IMU yet), then the IMU with a gyro offset: no spike of offset / dt in
    alpha; and alpha starts from rest, not from its first noisy difference."""
    motion = VehicleMotion([0, 0, -9.81], cutoff_hz=1.0, expect=('imu', 'odometry'))
    for k in range(10):
        motion.update_odometry(0.01 * k, (0, 0, 0, 1), [0, 0, 0], [0.0, 0.0, 0.2])
    motion.update_imu(0.1, (0, 0, 0, 1), [0.0, 0.0, 0.25], [0, 0, 9.81])   # 0.05 rad/s offset
    motion.update_imu(0.15, (0, 0, 0, 1), [0.0, 0.0, 0.25], [0, 0, 9.81])
    assert np.abs(motion.state(0.15).base_accel[3:]).max() < 1e-12


def _imu(t, w):
    return ImuSample((0.0, 0.0, math.sin(0.1 * t), math.cos(0.1 * t)), (0.0, 0.0, w),
                     (0.1 * t, 0.0, 9.81))


def test_the_timeline_applies_samples_in_stamp_order_and_never_looks_ahead():
    """Samples arriving out of order (two topics, transport jitter) give the same vehicle as
    the same samples fed in stamp order; a sample stamped after the asked-for time is not used
    until its time comes."""
    stamps = np.arange(0.0, 1.0, 0.01)
    samples = [(t, _imu(t, 0.3 * math.sin(5 * t))) for t in stamps]
    samples += [(t + 0.005, OdometrySample((0, 0, 0, 1), (0.2, 0.0, 0.0), (0, 0, 0.1)))
                for t in stamps]
    reference = VehicleMotion([0, 0, -9.81], cutoff_hz=1.0, expect=('imu', 'odometry'))
    for stamp, sample in sorted(samples, key=lambda item: item[0]):
        if isinstance(sample, ImuSample):
            reference.update_imu(stamp, sample.orientation, sample.angular_velocity,
                                 sample.linear_acceleration)
        else:
            reference.update_odometry(stamp, sample.orientation, sample.linear, sample.angular)
    shuffled = list(samples)
    np.random.default_rng(3).shuffle(shuffled)
    timeline = VehicleTimeline(VehicleMotion([0, 0, -9.81], cutoff_hz=1.0,
                                             expect=('imu', 'odometry')))
    early = 0.3
    for stamp, sample in shuffled:
        timeline.add(stamp, sample)
    state = timeline.state(early)
    expected_early = VehicleMotion([0, 0, -9.81], cutoff_hz=1.0, expect=('imu', 'odometry'))
    for stamp, sample in sorted(samples, key=lambda item: item[0]):
        if stamp > early:
            break
        if isinstance(sample, ImuSample):
            expected_early.update_imu(stamp, sample.orientation, sample.angular_velocity,
                                      sample.linear_acceleration)
        else:
            expected_early.update_odometry(stamp, sample.orientation, sample.linear,
                                           sample.angular)
    np.testing.assert_array_equal(state.base_accel, expected_early.state(early).base_accel)
    np.testing.assert_array_equal(state.gravity, expected_early.state(early).gravity)
    final = timeline.state(1.0)
    np.testing.assert_array_equal(final.base_accel, reference.state(1.0).base_accel)
    np.testing.assert_array_equal(final.base_twist, reference.state(1.0).base_twist)


class _Vector:
    def __init__(self, x, y, z, w=None):
        self.x, self.y, self.z, self.w = x, y, z, w


def test_message_readers_name_the_bad_field():
    class Imu:
        orientation = _Vector(0, 0, 0, 1)
        orientation_covariance = [-1.0] + [0.0] * 8
        angular_velocity = _Vector(0.1, 0, 0)
        linear_acceleration = _Vector(0, 0, 9.8)
    assert imu_sample(Imu).orientation is None            # -1: the IMU gives no attitude
    Imu.orientation_covariance = [0.0] * 9
    assert imu_sample(Imu).orientation == (0, 0, 0, 1)
    Imu.linear_acceleration = _Vector(0, math.nan, 9.8)
    with pytest.raises(ValueError, match='Imu.linear_acceleration'):
        imu_sample(Imu)
    Imu.linear_acceleration = _Vector(0, 0, 9.8)
    Imu.orientation = _Vector(0, 0, 0, 0)
    with pytest.raises(ValueError, match='Imu.orientation'):
        imu_sample(Imu)

    class Pose:
        orientation = _Vector(0, 0, 0, 1)

    class Twist:
        linear = _Vector(0.1, 0, 0)
        angular = _Vector(0, 0, math.inf)

    class Odometry:
        pose = type('PoseWithCovariance', (), {'pose': Pose})
        twist = type('TwistWithCovariance', (), {'twist': Twist})
    with pytest.raises(ValueError, match='Odometry.twist.twist.angular'):
        odometry_sample(Odometry)
    Twist.angular = _Vector(0, 0, 0.2)
    assert odometry_sample(Odometry).angular == (0, 0, 0.2)


def test_mounts_come_from_the_parameter_else_the_description_else_are_refused():
    """An IMU in a frame the URDF fixes to the base is carried through that frame's pose; an
    unknown frame is refused (counted, the reason names the parameter); a configured mount
    wins over the description."""
    from test_real_arms import ALPHA5, ALPHA5_HYDRO

    from uwarm_manip.description.urdf import load_urdf_arm
    arm = load_urdf_arm(ALPHA5, ALPHA5_HYDRO, warn=lambda line: None)
    mounts = Mounts(arm)
    np.testing.assert_array_equal(mounts.mount('imu', 'vehicle_frame').rotation, np.eye(3))
    np.testing.assert_array_equal(mounts.mount('imu', '').translation, 0.0)
    # the arm's base link sits at (0.25, -0.10965, 0.005) in vehicle_frame: the base is at
    # minus that in r5m_base_link
    np.testing.assert_allclose(mounts.mount('imu', 'r5m_base_link').translation,
                               [-0.25, 0.10965, -0.005])
    assert mounts.mount('imu', 'camera_link') is None
    assert 'imu_mount' in mounts.problem('imu', 'camera_link')
    given = Mount.from_xyz_rpy([1, 2, 3], [0, 0, 0])
    assert Mounts(arm, imu=given).mount('imu', 'camera_link') is given

    timeline = VehicleTimeline(VehicleMotion(arm.gravity, expect=('imu',)), mounts)
    timeline.add(0.0, ImuSample((0, 0, 0, 1), (0, 0, 0.2), (0, 0, 9.81), 'camera_link'))
    assert timeline.state(0.1).missing == ('imu',) and timeline.rejected['imu'] == 1
    timeline.add(0.2, ImuSample((0, 0, 0, 1), (0, 0, 0.2), (0, 0, 9.81), 'r5m_base_link'))
    state = timeline.state(0.3)
    assert state.missing == () and state.base_twist[5] == pytest.approx(0.2)


def test_odometry_alone_gives_the_acceleration_by_differencing_in_the_rotating_frame():
    """No IMU: the base's linear acceleration is dv/dt + w x v of the odometry's velocity in
    the base frame (the rotating frame's term matters: a vehicle turning at constant speed
    accelerates), and alpha the differenced w; each input has its own timeout."""
    rng = np.random.default_rng(8)
    vehicle = Vehicle(rng)
    motion = VehicleMotion([0, 0, -9.81], cutoff_hz=0.0, expect=('imu', 'odometry'),
                           timeout_s={'imu': 0.1, 'odometry': 0.05})
    dt = 1.0 / 1000.0
    for k in range(500):
        t = 2.0 + k * dt
        _, attitude = vehicle.pose(t)
        v_world, a_world, w, alpha = vehicle.derivatives(t)
        motion.update_odometry(t, _quaternion(attitude), attitude.T @ v_world, w)
    state = motion.state(t)
    assert state.missing == ('imu',)
    np.testing.assert_allclose(state.base_accel[:3], attitude.T @ a_world, atol=2e-3)
    np.testing.assert_allclose(state.base_accel[3:], alpha, atol=2e-3)
    assert motion.state(t + 0.06).still                   # odometry's own 0.05 s timeout
