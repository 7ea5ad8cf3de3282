"""Hostile vehicle inputs (issue 25, items 3-5): huge but finite samples are refused at the
door and never silence the measures, the estimate starts afresh when time goes back, a sample
stamped far in the future is refused, and a quaternion of huge components is normalised.

Oracles: scipy's Rotation for the orientation, the exact motion of the fed samples (a constant
acceleration, a rest) for the estimates, and the model's input bounds (`INPUT_BOUNDS`) for
what may reach the model; the live node's cases publish through DDS into a running monitor."""
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter
from scipy.spatial.transform import Rotation
from test_node import values_of
from test_node_vehicle import imu_msg, joint_state, monitor, odometry_msg, vector

from uwarm_manip.inputs.vehicle import (
    DEFAULT_VEHICLE_LIMITS,
    FUTURE_TOLERANCE_S,
    LowPass,
    Mount,
    VehicleLimits,
    VehicleMotion,
    imu_sample,
    odometry_sample,
    quaternion_matrix,
)
from uwarm_manip.model._core import INPUT_BOUNDS

LEVEL = (0.0, 0.0, 0.0, 1.0)
REST = (0.0, 0.0, 9.81)            # an IMU at rest reads +g upwards


# ------------------------------------------------------------------ the door


@pytest.mark.parametrize('scale', [1e-300, 1e-200, 1.0, 1e200, 1e300, 1.7e308])
def test_a_quaternion_of_huge_or_tiny_components_is_normalised_without_overflow(scale):
    quaternion = (scale, 0.0, 0.0, scale)                 # a 90 degree roll at any scale
    want = Rotation.from_quat([1.0, 0.0, 0.0, 1.0]).as_matrix()
    np.testing.assert_allclose(quaternion_matrix(*quaternion), want, atol=1e-15)
    sample = imu_sample(imu_msg(1.0, quaternion, (0.0, 0.0, 0.0), REST))
    np.testing.assert_allclose(quaternion_matrix(*sample.orientation), want, atol=1e-15)
    motion = VehicleMotion(np.array([0.0, 0.0, -9.81]))
    motion.update_imu(1.0, sample.orientation, (0.0, 0.0, 0.0), REST)
    # rolled by +90 deg about x, the base's -y axis points down (R^T g_world)
    np.testing.assert_allclose(motion.state(1.0).gravity, [0.0, -9.81, 0.0], atol=1e-12)


@pytest.mark.parametrize('field, values, words', [
    ('angular_velocity', (1e300, 0.0, 0.0), 'Imu.angular_velocity: magnitude 1e+300 rad/s is '
     'beyond max_vehicle_angular_speed (35 rad/s)'),
    ('angular_velocity', (1.7e308, 1.7e308, 0.0), 'beyond max_vehicle_angular_speed'),
    ('linear_acceleration', (0.0, 0.0, 1.7e308), 'Imu.linear_acceleration: magnitude 1.7e+308'),
    ('linear_acceleration', (150.0, 150.0, 0.0), 'beyond max_vehicle_acceleration (200 m/s^2)'),
])
def test_an_imu_beyond_the_limits_is_refused_naming_field_and_parameter(field, values, words):
    omega, force = ((values, REST) if field == 'angular_velocity' else ((0.0, 0.0, 0.0), values))
    with pytest.raises(ValueError) as info:
        imu_sample(imu_msg(1.0, LEVEL, omega, force))
    assert words in str(info.value)


def test_odometry_beyond_the_limits_is_refused_and_limits_are_settable():
    with pytest.raises(ValueError, match=r'Odometry.twist.twist.linear: magnitude 1e\+200 m/s is '
                                         r'beyond max_vehicle_speed \(20 m/s\)'):
        odometry_sample(odometry_msg(1.0, LEVEL, (1e200, 0.0, 0.0), (0.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match='Odometry.twist.twist.angular'):
        odometry_sample(odometry_msg(1.0, LEVEL, (0.0, 0.0, 0.0), (0.0, 0.0, 36.0)))
    msg = odometry_msg(1.0, LEVEL, (3.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert odometry_sample(msg).linear == (3.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r'beyond max_vehicle_speed \(2 m/s\)'):
        odometry_sample(msg, VehicleLimits(max_speed=2.0))


def test_a_sample_stamped_far_after_the_receivers_clock_is_refused():
    now = 1_766_000_000.0
    msg = imu_msg(now + FUTURE_TOLERANCE_S - 0.01, LEVEL, (0.0, 0.0, 0.0), REST)
    assert imu_sample(msg, now_s=now).angular_velocity == (0.0, 0.0, 0.0)
    year_2038 = imu_msg(2_147_483_000.0, LEVEL, (0.0, 0.0, 0.0), REST)
    with pytest.raises(ValueError, match=r'Imu.header.stamp: .* s after the clock of this '
                                         r'receiver .*are the clocks apart'):
        imu_sample(year_2038, now_s=now)
    with pytest.raises(ValueError, match='Odometry.header.stamp'):
        odometry_sample(odometry_msg(now + 60.0, LEVEL, (0, 0, 0), (0, 0, 0)), now_s=now)
    assert imu_sample(year_2038).frame_id == ''            # no clock given: not checked


# ------------------------------------------------------------------ the estimate


def test_low_pass_state_stays_within_its_finite_inputs_and_ignores_non_finite_ones():
    rng = np.random.default_rng(7)
    low_pass = LowPass(1.0)
    stamp, seen = 0.0, []
    for _ in range(2000):
        stamp += float(rng.choice([1e-12, 1e-6, 1e-3, 0.1, 10.0]))
        value = rng.uniform(-200.0, 200.0, 3)
        seen.append(value)
        out = low_pass.update(stamp, value)
        assert np.isfinite(out).all()
        assert (np.abs(out) <= np.abs(np.array(seen)).max(axis=0) + 1e-12).all()
    before = low_pass.value.copy()
    for bad in (math.nan, math.inf, -math.inf):
        assert (low_pass.update(stamp + 1.0, [bad, 0.0, 0.0]) == before).all()


@pytest.mark.parametrize('cutoff_hz', [0.0, 1.0, 1000.0])
def test_samples_within_the_limits_never_take_the_state_beyond_the_model_bounds(cutoff_hz):
    """Worst case that passes the door: gyro and specific force at their limits flipping sign
    every nanosecond, an odometry velocity at its limit flipping too, a mount 2 m away (the
    lever-arm terms): every state finite and within INPUT_BOUNDS."""
    limits = DEFAULT_VEHICLE_LIMITS
    mount = Mount.from_xyz_rpy((2.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    motion = VehicleMotion(np.array([0.0, 0.0, -9.81]), imu_mount=mount, odometry_mount=mount,
                           cutoff_hz=cutoff_hz, bounds=INPUT_BOUNDS)
    w, f, v = limits.max_angular_speed, limits.max_acceleration, limits.max_speed
    for k in range(400):
        sign = 1.0 if k % 2 else -1.0
        stamp = 10.0 + k * 1e-9
        motion.update_imu(stamp, LEVEL, (0.0, 0.0, sign * w), (sign * f, 0.0, 0.0))
        motion.update_odometry(stamp, LEVEL, (0.0, sign * v, 0.0), (0.0, 0.0, sign * w))
        state = motion.state(stamp)
        for name in ('gravity', 'base_twist', 'base_accel'):
            values = getattr(state, name)
            assert np.isfinite(values).all() and np.abs(values).max() <= INPUT_BOUNDS[name], name


def test_a_state_beyond_the_model_bounds_restarts_the_estimate_and_falls_back_to_still():
    """Limits raised far beyond the defaults with a mount 100 m away: the lever-arm
    acceleration w x (w x r) = 1e6 m/s^2 passes the door but never reaches the model."""
    limits = VehicleLimits(max_angular_speed=100.0)
    mount = Mount.from_xyz_rpy((100.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    motion = VehicleMotion(np.array([0.0, 0.0, -9.81]), imu_mount=mount, limits=limits,
                           bounds=INPUT_BOUNDS)
    motion.update_imu(1.0, LEVEL, (0.0, 0.0, 100.0), REST)
    state = motion.state(1.0)
    assert state.still and (state.base_accel == 0.0).all()
    assert motion.restarts == 1 and "base_accel" in motion.last_restart
    assert "model's bound of +-100000" in motion.last_restart


def test_time_going_back_starts_the_estimate_afresh():
    """A bag played in a loop: 10 s at a = 0.5 m/s^2 along x, then the same stamps again at
    a = -0.3 m/s^2. Before the fix the filter ignored every sample of the second loop (not
    newer than the last) and held 0.5 for good."""
    motion = VehicleMotion(np.array([0.0, 0.0, -9.81]), cutoff_hz=1.0)

    def run(accel):
        for k in range(1001):
            t = 100.0 + k * 0.01
            motion.update_imu(t, LEVEL, (0.0, 0.0, 0.0), (accel, 0.0, 9.81))
        return motion.state(t)

    assert run(0.5).base_accel[0] == pytest.approx(0.5, abs=1e-9)
    assert motion.restarts == 0
    assert run(-0.3).base_accel[0] == pytest.approx(-0.3, abs=1e-9)
    assert motion.restarts == 1
    assert 'time went back' in motion.last_restart and 'imu stamped 100.000000000 s' in \
        motion.last_restart


def test_a_late_sample_within_the_timeout_is_no_restart_and_old_held_samples_are_not_fresh():
    motion = VehicleMotion(np.array([0.0, 0.0, -9.81]), timeout_s=0.5, expect=('imu',))
    motion.update_imu(10.0, LEVEL, (0.0, 0.0, 0.1), REST)
    motion.update_imu(9.8, LEVEL, (0.0, 0.0, 0.1), REST)      # 0.2 s late: out of order only
    assert motion.restarts == 0
    # a JointState stamped long before the held sample (its clock went back): not fresh
    state = motion.state(5.0)
    assert state.still and state.missing == ('imu',)


# ------------------------------------------------------------------ the live node


@pytest.fixture
def ros():
    yield from monitor([Parameter('imu_topic', value='/imu'),
                        Parameter('odometry_topic', value='/odometry'),
                        Parameter('imu_qos_reliability', value='reliable'),
                        Parameter('odometry_qos_reliability', value='reliable')])


def test_a_huge_imu_sample_is_refused_and_the_measures_go_on(ros):
    executor, node, probe = ros
    probe.imu.publish(imu_msg(700.0, LEVEL, (1e300, 0.0, 0.0), REST))
    probe.imu.publish(imu_msg(700.0, LEVEL, (0.0, 0.0, 0.0), (1.7e308, 0.0, 9.81)))
    probe.odometry.publish(odometry_msg(700.0, LEVEL, (1e200, 0.0, 0.0), (0.0, 0.0, 0.0)))
    values = values_of(joint_state(ros, 700.05))
    assert values['rejected_imu'] == '2' and values['rejected_odometry'] == '1'
    assert 'max_vehicle_speed' in values['last_vehicle_rejection']
    probe.imu.publish(imu_msg(700.1, LEVEL, (0.0, 0.0, 0.2), REST))
    probe.odometry.publish(odometry_msg(700.1, LEVEL, (0.5, 0.0, 0.0), (0.0, 0.0, 0.2)))
    diagnostics = joint_state(ros, 700.15)               # measures published (joint_state waits)
    assert diagnostics.status[0].level == DiagnosticStatus.OK, diagnostics.status[0].message
    values = values_of(diagnostics)
    np.testing.assert_allclose(vector(values, 'base_twist')[[0, 5]], [0.5, 0.2], atol=1e-12)
    assert np.isfinite(vector(values, 'base_accel')).all()
    assert node.inputs.tick_errors == 0


def test_the_node_refuses_a_sample_stamped_in_2038_and_restarts_when_time_goes_back(ros):
    executor, node, probe = ros
    probe.imu.publish(imu_msg(2_147_483_000.0, LEVEL, (0.0, 0.0, 0.0), (3.0, 0.0, 9.81)))
    values = values_of(joint_state(ros, 800.0))
    assert values['rejected_imu'] == '1'
    assert 'after the clock of this receiver' in values['last_vehicle_rejection']
    for k in range(5):                                     # 800.1 .. 800.5 s
        probe.imu.publish(imu_msg(800.1 + 0.1 * k, LEVEL, (0.0, 0.0, 0.0), REST))
    values = values_of(joint_state(ros, 800.5))
    assert values['vehicle_restarts'] == '0'
    probe.imu.publish(imu_msg(790.0, LEVEL, (0.0, 0.0, 0.3), REST))   # the bag starts again
    values = values_of(joint_state(ros, 790.0))
    assert values['vehicle_restarts'] == '1'
    assert 'time went back' in values['last_vehicle_restart']
    assert vector(values, 'base_twist')[5] == pytest.approx(0.3, abs=1e-12)
