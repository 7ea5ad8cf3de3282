"""The inputs layer's errors (uwarm_manip/inputs/errors.py): one base class, a ValueError (what
the node and the bag tools catch), a subclass per failure family, raised with one line naming
the message field."""
import math

import numpy as np
import pytest

from uwarm_manip.inputs import joint_states
from uwarm_manip.inputs.errors import InputError, JointStateError, VehicleInputError
from uwarm_manip.inputs.joint_states import VelocityEstimator, refusal
from uwarm_manip.inputs.vehicle import imu_fields_sample, odometry_fields_sample

STILL = (0.0, 0.0, 0.0)
LEVEL = (0.0, 0.0, 0.0, 1.0)


def test_each_family_is_an_input_error_and_a_value_error():
    for family in (JointStateError, VehicleInputError):
        assert issubclass(family, InputError) and issubclass(family, ValueError)


def test_joint_state_refusals_are_joint_state_errors():
    error = refusal('missing_joint', 'name', ['j2'])
    assert type(error) is JointStateError
    assert (error.field, error.reason) == ('name', 'missing_joint')
    assert str(error) == 'JointState.name: missing joint(s) j2'
    estimator = VelocityEstimator(1)
    estimator.update(np.zeros(1), None, 0.0)
    with pytest.raises(JointStateError, match=r'^JointState\.position: differences into'):
        estimator.update(np.full(1, 10.0), None, 1e-3)


def test_the_old_import_path_is_the_same_class():
    """bag/, ros/ and tests import JointStateError and shorten from joint_states."""
    assert joint_states.JointStateError is JointStateError
    assert joint_states.shorten('x' * 300) == 'x' * 197 + '...'


@pytest.mark.parametrize('make, text', [
    (lambda: imu_fields_sample(LEVEL, 0.0, (math.nan, 0.0, 0.0), STILL, 'imu'),
     r'^Imu\.angular_velocity: NaN or infinite values$'),
    (lambda: imu_fields_sample(LEVEL, 0.0, (40.0, 0.0, 0.0), STILL, 'imu'),
     r'^Imu\.angular_velocity: magnitude 40 rad/s is beyond max_vehicle_angular_speed'),
    (lambda: imu_fields_sample((0.0, 0.0, 0.0, 0.0), 0.0, STILL, STILL, 'imu'),
     r'^Imu\.orientation: a zero quaternion is no orientation$'),
    (lambda: imu_fields_sample(LEVEL, 0.0, STILL, STILL, 'imu', stamp_s=20.0, now_s=1.0),
     r'^Imu\.header\.stamp: 19 s after the clock of this receiver'),
    (lambda: odometry_fields_sample(LEVEL, (math.inf, 0.0, 0.0), STILL, 'base'),
     r'^Odometry\.twist\.twist\.linear: NaN or infinite values$'),
])
def test_vehicle_refusals_are_vehicle_input_errors(make, text):
    with pytest.raises(VehicleInputError, match=text):
        make()
