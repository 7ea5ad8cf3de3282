"""The hydrodynamics file's joint sections: `joints` (effort supplies or overrides <limit
effort>; armature, damping, friction fill the Joint), `joint_friction: urdf` (the URDF's
<dynamics>, else ignored) and `joint_names` (a driver's JointState names), also as the node
parameter joint_state_names, on the URDF and the D-H route."""
import copy
import os

import numpy as np
import pytest
from rclpy.parameter import Parameter
from test_urdf import J2, PAPER, PAPER_HYDRO, build, edit
from test_urdf_node import _start

from uwarm_manip import DescriptionError
from uwarm_manip.ros.errors import ParameterError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIMIT2 = ('<limit effort="1500" velocity="1.0" lower="-3.141592653589793" '
          'upper="3.141592653589793"/>')
DYNAMICS = edit('<child link="link2"/>', '<child link="link2"/><dynamics damping="3.5" '
                                         'friction="12"/>')


def hydro(**sections):
    data = copy.deepcopy(PAPER_HYDRO)
    data.update(sections)
    return data


def test_effort_supplies_a_missing_limit_and_overrides_a_given_one():
    missing = edit(LIMIT2, '')
    arm = build(missing, hydro(joints={'joint2': {'effort': 900}}))
    assert [j.effort_limit for j in arm.joints] == [5000.0, 900.0]
    zero = edit('<limit effort="1500"', '<limit effort="0"')          # a vendor's effort="0"
    assert build(zero, hydro(joints={'joint2': {'effort': 120}})).joints[1].effort_limit == 120
    assert build(PAPER, hydro(joints={'joint1': {'effort': 42.5}})).joints[0].effort_limit == 42.5
    with pytest.raises(DescriptionError) as error:
        build(missing, PAPER_HYDRO)
    assert str(error.value) == (f'test.urdf: {J2}/limit: has no <limit effort="...">: the torque '
                                f'(force) limit is needed for manipulability; give it as '
                                f'joints.joint2.effort in test_hydro.yaml')


def test_armature_damping_friction_fill_the_joint():
    arm = build(DYNAMICS, hydro(joints={'joint1': {'armature': 0.25, 'damping': 1.5},
                                        'joint2': {'friction': 4.0}}))
    values = [(j.armature, j.damping, j.friction) for j in arm.joints]
    assert values == [(0.25, 1.5, 0.0), (0.0, 0.0, 4.0)]          # <dynamics> ignored


def test_urdf_dynamics_only_with_joint_friction_urdf():
    assert [(j.damping, j.friction) for j in build(DYNAMICS, PAPER_HYDRO).joints] == [
        (0.0, 0.0), (0.0, 0.0)]
    arm = build(DYNAMICS, hydro(joint_friction='urdf'))
    assert [(j.damping, j.friction) for j in arm.joints] == [(0.0, 0.0), (3.5, 12.0)]
    arm = build(DYNAMICS, hydro(joint_friction='urdf', joints={'joint2': {'friction': 2.0}}))
    assert [(j.damping, j.friction) for j in arm.joints] == [(0.0, 0.0), (3.5, 2.0)]


@pytest.mark.parametrize('sections,message', [
    ({'joints': {'joint9': {'effort': 1}}}, "joints.joint9: no joint named 'joint9' in test.urdf"),
    ({'joints': {'joint1': {'torque': 1}}}, 'joints.joint1: unknown key(s) torque (allowed: '
                                            'armature, damping, effort, friction)'),
    ({'joints': {'joint1': {'effort': 0}}}, 'joints.joint1.effort: must be positive, got 0.0'),
    ({'joints': {'joint1': {'damping': -1}}}, 'joints.joint1.damping: must be >= 0.0, got -1.0'),
    ({'joints': {'joint1': []}}, 'joints.joint1: must be a mapping, got list'),
    ({'joint_friction': 'sim'}, "joint_friction: must be one of file, urdf, got 'sim'"),
    ({'joint_names': {'axis_a': 'joint9'}}, "joint_names.axis_a: no joint named 'joint9'"),
    ({'joint_names': {'a': 'joint1', 'b': 'joint1'}},
     "joint_names.b: joint 'joint1' already has the JointState name 'a'"),
    ({'joint_names': {'joint2': 'joint1'}},
     'joint_names: JointState name(s) joint2 would stand for two joints'),
])
def test_bad_joint_sections(sections, message):
    with pytest.raises(DescriptionError) as error:
        build(PAPER, hydro(**sections))
    assert str(error.value).startswith(f'test_hydro.yaml: {message}'), str(error.value)


def test_joint_names_give_the_joint_state_names():
    arm = build(PAPER, hydro(joint_names={'axis_b': 'joint2', 'axis_a': 'joint1'}))
    assert arm.joint_names == ('joint1', 'joint2')
    assert arm.joint_state_names == ('axis_a', 'axis_b')
    assert build(PAPER, PAPER_HYDRO).joint_state_names == ('joint1', 'joint2')


def test_node_parameter_maps_names_on_both_routes():
    with open(os.path.join(ROOT, 'config', 'urdf', 'rov_arm_6dof.urdf')) as stream:
        description = stream.read()
    urdf = _start([Parameter('robot_description', value=description),
                   Parameter('hydrodynamics_file', value='config/urdf/rov_arm_6dof_hydro.yaml'),
                   Parameter('joint_state_names', value=['yaw=shoulder_yaw_joint'])])
    assert urdf.joint_state_names[0] == 'yaw' and urdf.joint_names[0] == 'shoulder_yaw_joint'
    assert urdf.joint_state_names[1:] == urdf.joint_names[1:]
    dh = _start([Parameter('arm_file', value='config/arms/paper_2link.yaml'),
                 Parameter('joint_state_names', value=['b=joint2'])])
    assert dh.joint_state_names == ('joint1', 'b')
    for value, message in ((['b'], "'b' is not \"<JointState name>=<joint name>\""),
                           (['b=joint7'], r'arm paper_2link has no joint\(s\) joint7')):
        with pytest.raises(ParameterError, match=message):
            _start([Parameter('arm_file', value='config/arms/paper_2link.yaml'),
                    Parameter('joint_state_names', value=value)])


def test_cli_replay_matches_a_driver_bag_through_the_name_map(tmp_path):
    """A bag recorded with driver names replays through the URDF arm once the hydrodynamics
    file maps them (and is refused, naming the names, without the map)."""
    import yaml

    from uwarm_manip.apps.cli import main
    from uwarm_manip.bag.output import write_joint_state_bag
    bag = tmp_path / 'driver.mcap'
    write_joint_state_bag(bag, (((10 + k) * 10**9, ['axis_b', 'axis_a', 'axis_z'],
                                 [0.1 * k, -0.2, 0.0], [0.1, 0.0, 0.0]) for k in range(5)))
    urdf = tmp_path / 'paper.urdf'
    urdf.write_text(PAPER)
    mapped = tmp_path / 'mapped.yaml'
    mapped.write_text(yaml.safe_dump(hydro(joint_names={'axis_a': 'joint1', 'axis_b': 'joint2'})))
    plain = tmp_path / 'plain.yaml'
    plain.write_text(yaml.safe_dump(PAPER_HYDRO))
    table = tmp_path / 'out.csv'
    assert main(['replay', str(bag), '--urdf', str(urdf), '--hydro', str(mapped),
                 '--csv', str(table)]) == 0
    rows = table.read_text().splitlines()
    assert rows[0].startswith('stamp,q/joint1,q/joint2,') and len(rows) == 6
    assert np.allclose([float(v) for v in rows[3].split(',')[1:3]], [-0.2, 0.2])
    assert main(['replay', str(bag), '--urdf', str(urdf), '--hydro', str(plain)]) == 2
