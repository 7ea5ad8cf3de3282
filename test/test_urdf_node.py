"""The monitor node on the URDF route: robot_description + hydrodynamics_file instead of
arm_file, URDF joint names on /joint_states, published values equal to the D-H arm's
(equivalence, through the node), and clear start-up errors for bad combinations."""
import os

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from test_node import assert_published_equal, publish_and_wait, record_warnings, running_monitor

from uwarm_manip import DescriptionError, evaluate, load_arm
from uwarm_manip.ros.errors import ParameterError
from uwarm_manip.ros.node import ManipulabilityMonitor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
with open(os.path.join(ROOT, 'config', 'urdf', 'rov_arm_6dof.urdf'), encoding='utf-8') as f:
    DESCRIPTION = f.read()
HYDRO = 'config/urdf/rov_arm_6dof_hydro.yaml'      # relative: resolved like arm_file
URDF_ROUTE = [Parameter('robot_description', value=DESCRIPTION),
              Parameter('hydrodynamics_file', value=HYDRO)]


@pytest.fixture(scope='module')
def ros():
    yield from running_monitor(URDF_ROUTE + [
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0),
        Parameter('marker_rate_hz', value=0.0)])


def test_urdf_arm_publishes_the_dh_arm_values(ros):
    _, monitor, probe = ros
    dh = load_arm(os.path.join(ROOT, 'config', 'arms', 'rov_arm_6dof.yaml'))
    assert monitor.arm.joint_names == dh.joint_names       # the URDF's joint names
    assert monitor.arm.base_frame == 'arm_base_link'
    assert 'parameter robot_description' in monitor.arm.source
    q = np.array([0.3, -0.4, 0.8, 0.1, -0.6, 0.2])
    qd = np.array([0.5, -0.3, 0.4, 0.2, 0.6, -0.1])
    order = [3, 1, 5, 0, 2, 4]
    names = list(monitor.arm.joint_names)
    publish_and_wait(ros, [names[i] for i in order], q[order], qd[order])
    assert_published_equal(probe, evaluate(dh, q, qd))
    assert_published_equal(probe, evaluate(monitor.arm, q, qd))


def _start(overrides):
    """Construct a monitor with `overrides` in a fresh context; returns its arm."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = ManipulabilityMonitor(context=context, parameter_overrides=overrides)
        arm = node.arm
        node.destroy_node()
        return arm
    finally:
        rclpy.shutdown(context=context)


def test_the_node_logs_description_warnings(monkeypatch):
    """Without strict_description, what urdfdom ignores is logged once and the node starts."""
    logged = record_warnings(monkeypatch, ManipulabilityMonitor)
    arm = _start([Parameter('robot_description',
                            value=DESCRIPTION.replace('<axis', '<foo/><axis', 1)), URDF_ROUTE[1]])
    assert arm.dof == 6
    assert [m for m in logged if 'foo' in m] == [
        "parameter robot_description: /robot/joint[@name='shoulder_yaw_joint']/foo: unknown "
        "element, ignored (URDF has here: <origin>, <parent>, <child>, <axis>, <limit>, <mimic>, "
        "<dynamics>, <calibration>, <safety_controller>)"]


def test_tip_link_parameter_shortens_the_chain():
    arm = _start(URDF_ROUTE + [Parameter('tip_link', value='wrist_pitch_link')])
    assert arm.joint_names[-1] == 'wrist_pitch_joint' and arm.dof == 5


@pytest.mark.parametrize('overrides,message', [
    ([URDF_ROUTE[0]], 'parameter hydrodynamics_file: required with robot_description'),
    (URDF_ROUTE + [Parameter('arm_file', value='config/arms/paper_2link.yaml')],
     'parameters arm_file and robot_description: give one, not both'),
    ([URDF_ROUTE[1]], 'parameter hydrodynamics_file: only used with robot_description'),
    ([Parameter('tip_link', value='x')], 'parameter tip_link: only used with robot_description'),
    ([Parameter('robot_description', value=DESCRIPTION.replace('<axis xyz="0 0 1"',
                                                                '<axis xyz="0 0 q"', 1)),
      URDF_ROUTE[1]],
     "parameter robot_description: /robot/joint[@name='shoulder_yaw_joint']/axis/@xyz: "
     "'0 0 q' must be 3 finite number(s)"),
    (URDF_ROUTE + [Parameter('base_link', value='nope')],
     "parameter robot_description: /robot: base_link 'nope' is not a link of robot"),
    ([Parameter('robot_description', value=DESCRIPTION.replace('<axis', '<foo/><axis', 1)),
      URDF_ROUTE[1], Parameter('strict_description', value=True)],
     "parameter robot_description: /robot/joint[@name='shoulder_yaw_joint']/foo: unknown "
     "element, ignored (URDF has here: <origin>, <parent>, <child>, <axis>, <limit>, <mimic>, "
     "<dynamics>, <calibration>, <safety_controller>) (an error in strict mode)"),
    ([Parameter('strict_description', value=True)],
     'parameter strict_description: only used with robot_description'),
])
def test_bad_arm_selection_is_refused_at_start(overrides, message):
    """A bad description is a DescriptionError, a bad combination of parameters a
    ParameterError."""
    expected = DescriptionError if message.startswith('parameter robot_description') \
        else ParameterError
    with pytest.raises(expected) as error:
        _start(overrides)
    assert message in str(error.value)
