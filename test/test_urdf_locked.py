"""Movable joints off the chain are locked and folded in: at 0 clamped into their limits, at the
hydrodynamics file's `locked_joints`, or at other values through `Arm.with_locked` (cached);
checked against the same URDF with the joint rewritten as a fixed joint at that value (its pose
from a quaternion, not the reader's Rodrigues formula). The node and the bag replay take a
locked joint's position from the JointState when the message carries it."""
import copy

import numpy as np
import pytest
import yaml
from rclpy.parameter import Parameter
from test_node import assert_published_equal, publish_and_wait, running_monitor
from test_urdf import FINGER_ORIGIN, SPLIT_HYDRO, SPLIT_URDF, build, fmt
from test_urdf_equivalence import assert_same_evaluation, random_states

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.description.spatial import rpy_matrix

FINGER = ('<joint name="finger_joint" type="prismatic"><origin xyz="{xyz}" rpy="{rpy}"/>'
          '<parent link="tool"/><child link="finger"/><axis xyz="0.6 0.0 0.8"/>')


def finger_joint_text(kind='prismatic'):
    xyz, rpy = (fmt(v) for v in FINGER_ORIGIN)
    return FINGER.format(xyz=xyz, rpy=rpy).replace('prismatic', kind)


def quaternion_rotation(axis, angle):
    """Rotation matrix of the unit quaternion (cos(a/2), sin(a/2) axis)."""
    w, (x, y, z) = np.cos(angle / 2), np.sin(angle / 2) * np.asarray(axis)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def fixed_at(kind, value):
    """SPLIT_URDF with finger_joint (of `kind`) replaced by a fixed joint at `value`."""
    axis = np.array([0.6, 0.0, 0.8])
    rotation, xyz = rpy_matrix(*FINGER_ORIGIN[1]), np.array(FINGER_ORIGIN[0], dtype=float)
    if kind == 'prismatic':
        xyz = xyz + rotation @ axis * value
    else:
        rotation = rotation @ quaternion_rotation(axis, value)
    pitch = np.arctan2(-rotation[2, 0], np.hypot(rotation[0, 0], rotation[1, 0]))
    rpy = [np.arctan2(rotation[2, 1], rotation[2, 2]), pitch,
           np.arctan2(rotation[1, 0], rotation[0, 0])]
    assert np.allclose(rpy_matrix(*rpy), rotation, atol=1e-14)
    fixed = (f'<joint name="finger_joint" type="fixed"><origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>'
             f'<parent link="tool"/><child link="finger"/>')
    return SPLIT_URDF.replace(finger_joint_text(), fixed)


def urdf_of(kind):
    return SPLIT_URDF.replace(finger_joint_text(), finger_joint_text(kind))


def hydro_with(**locked):
    data = copy.deepcopy(SPLIT_HYDRO)
    if locked:
        data['locked_joints'] = locked
    return data


def assert_same_arm_results(a, b, seed=1):
    q, qd, current = random_states(np.random.default_rng(seed), 2, 40)
    q[:, 1] *= 0.1
    assert_same_evaluation(evaluate(a, q, qd, current=current), evaluate(b, q, qd, current=current))


@pytest.mark.parametrize('kind,value', [('prismatic', 0.3), ('prismatic', -0.8),
                                        ('revolute', 0.7), ('continuous', -2.5)])
def test_a_locked_joint_folds_like_a_fixed_joint_at_its_value(kind, value):
    locked = build(urdf_of(kind), hydro_with(finger_joint=value))
    assert locked.locked_values == {'finger_joint': value}
    assert_same_arm_results(locked, build(fixed_at(kind, value), SPLIT_HYDRO))
    again = build(urdf_of(kind), SPLIT_HYDRO).with_locked({'finger_joint': value})
    assert again.locked_values == {'finger_joint': value}
    assert_same_arm_results(again, locked)
    closed = build(urdf_of(kind), SPLIT_HYDRO).joints[1].link   # the finger moved its mass:
    assert np.abs(again.joints[1].link.com - closed.com).max() > 1e-4


def test_default_is_zero_clamped_into_the_limits():
    text = SPLIT_URDF.replace('lower="-1" upper="1"/></joint>\n  <transmission',
                              'lower="0.2" upper="0.5"/></joint>\n  <transmission')
    assert text != SPLIT_URDF
    arm = build(text, SPLIT_HYDRO)
    assert arm.locked_values == {'finger_joint': 0.2}
    assert_same_arm_results(arm, build(fixed_at('prismatic', 0.2), SPLIT_HYDRO))


def test_with_locked_is_cached_by_value_and_checked():
    arm = build(SPLIT_URDF, SPLIT_HYDRO)
    assert arm.with_locked({}) is arm and arm.with_locked({'finger_joint': 0.0}) is arm
    one = arm.with_locked({'finger_joint': 0.25})
    assert arm.with_locked({'finger_joint': 0.25}) is one            # from the cache
    assert one.with_locked({'finger_joint': 0.0}).locked_values == arm.locked_values
    with pytest.raises(ValueError, match=r'no locked joint\(s\) j2 \(locked: finger_joint\)'):
        arm.with_locked({'j2': 0.1})
    with pytest.raises(ValueError, match=r'finger_joint: 1.5 is outside its limits \[-1, 1\]'):
        arm.with_locked({'finger_joint': 1.5})


@pytest.mark.parametrize('locked,message', [
    ({'nope': 0.1}, "locked_joints.nope: no joint named 'nope' in test.urdf"),
    ({'tool_joint': 0.1}, 'locked_joints.tool_joint: is a fixed joint (declared fixed): '
                          'nothing to lock'),
    ({'j2': 0.1}, 'locked_joints.j2: is on the chain: it moves'),
    ({'finger_joint': 2.0}, "locked_joints.finger_joint: 2 is outside the joint's limits "
                            "[-1, 1]"),
    ({'finger_joint': 'wide'}, 'locked_joints.finger_joint: must be a number'),
])
def test_bad_locked_joints(locked, message):
    with pytest.raises(DescriptionError) as error:
        build(SPLIT_URDF, hydro_with(**locked))
    assert str(error.value).startswith('test_hydro.yaml: ' + message), str(error.value)


MIMIC_URDF = SPLIT_URDF.replace('<transmission name="t1">', (
    '<link name="finger2"><inertial><origin xyz="0 0.01 0.02"/><mass value="0.3"/>'
    '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>'
    '<joint name="finger2_joint" type="prismatic"><origin xyz="0 -0.02 0.05"/>'
    '<parent link="tool"/><child link="finger2"/><axis xyz="0 -1 0"/>'
    '<limit effort="5" velocity="1" lower="-1" upper="1"/>'
    '<mimic joint="finger_joint" multiplier="2" offset="0.1"/></joint>'
    '<transmission name="t1">'))


def test_a_mimic_joint_follows_its_joint():
    hydro = hydro_with(finger_joint=0.2)
    hydro['links']['finger2'] = {'volume': 0.0, 'added_mass': {'ratio': 0.0}, 'cylinders': []}
    arm = build(MIMIC_URDF, hydro)
    assert arm.locked_values == {'finger_joint': 0.2}        # the mimic joint is not a lock
    # the same as finger2 written as a fixed joint at 2 * 0.2 + 0.1 = 0.5 m along -y
    fixed = MIMIC_URDF.replace('<joint name="finger2_joint" type="prismatic"><origin xyz="0 -0.02 '
                               '0.05"/>', '<joint name="finger2_joint" type="fixed"><origin '
                                          'xyz="0 -0.52 0.05"/>')
    assert_same_arm_results(arm, build(fixed, hydro))
    with pytest.raises(DescriptionError, match=r"locked_joints.finger2_joint: follows joint "
                                           r"'finger_joint' \(<mimic>\): lock that joint"):
        build(MIMIC_URDF, dict(hydro, locked_joints={'finger2_joint': 0.1}))


# ---------------------------------------------------------------- the node and the replay


@pytest.fixture(scope='module')
def ros(tmp_path_factory):
    folder = tmp_path_factory.mktemp('locked')
    hydro = folder / 'split_hydro.yaml'
    hydro.write_text(yaml.safe_dump(SPLIT_HYDRO))
    yield from running_monitor([
        Parameter('robot_description', value=SPLIT_URDF),
        Parameter('hydrodynamics_file', value=str(hydro)),
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0),
        Parameter('marker_rate_hz', value=0.0)])


def test_the_node_refolds_when_the_joint_state_moves_a_locked_joint(ros):
    _, monitor, probe = ros
    start = monitor.arm
    q, qd = np.array([0.4, 0.05]), np.array([0.3, -0.1])
    publish_and_wait(ros, ['j1', 'j2'], q, qd)                       # no finger: as loaded
    assert monitor.arm is start
    assert_published_equal(probe, evaluate(start, q, qd))
    publish_and_wait(ros, ['finger_joint', 'j2', 'j1'], [0.3, q[1], q[0]], [0.0, qd[1], qd[0]])
    opened = start.with_locked({'finger_joint': 0.3})
    assert monitor.arm is opened and monitor.arm.locked_values == {'finger_joint': 0.3}
    assert_published_equal(probe, evaluate(opened, q, qd))
    publish_and_wait(ros, ['j1', 'j2'], q, qd)                       # absent: keeps 0.3
    assert monitor.arm is opened
    publish_and_wait(ros, ['j1', 'j2', 'finger_joint'], [q[0], q[1], 7.0], [qd[0], qd[1], 0])
    assert monitor.arm.locked_values == {'finger_joint': 1.0}        # clamped into its limits
    publish_and_wait(ros, ['j1', 'j2', 'finger_joint'], [q[0], q[1], 0.0], [qd[0], qd[1], 0])
    assert monitor.arm is start.with_locked({'finger_joint': 0.0})
    assert monitor.arm.locked_values == start.locked_values


def test_replay_takes_the_locked_joint_from_the_bag(tmp_path):
    """A bag whose finger opens half-way through: the replay's CSV equals the library on the
    arm folded at each message's finger value (and at the last value where a message lacks
    it)."""
    from bag_fixtures import csv_column, read_csv

    from uwarm_manip.bag.output import write_joint_state_bag
    from uwarm_manip.bag.replay import replay
    planar = copy.deepcopy(SPLIT_HYDRO)                # 2 joints: measures of a 2-D task
    planar['arm']['task_space'] = ['x', 'z']
    arm = build(SPLIT_URDF, planar)
    rng = np.random.default_rng(9)
    count = 60
    q = np.column_stack([rng.uniform(-1, 1, count), rng.uniform(-0.1, 0.1, count)])
    qd = rng.uniform(-0.5, 0.5, (count, 2))
    finger = np.where(np.arange(count) < 30, 0.0, 0.4)
    finger[40:45] = 0.6
    carried = np.arange(count) % 7 != 3               # some messages do not carry the finger
    messages = []
    for k in range(count):
        names, position, velocity = ['j1', 'j2'], list(q[k]), list(qd[k])
        if carried[k]:
            names, position, velocity = names + ['finger_joint'], position + [finger[k]], \
                velocity + [0.0]
        messages.append(((100 + k) * 10**9, names, position, velocity))
    bag = tmp_path / 'finger.mcap'
    write_joint_state_bag(bag, iter(messages), topic='/joint_states', storage='mcap')
    table = tmp_path / 'finger.csv'
    replay(str(bag), arm, csv=str(table), quiet=True, jobs=1, chunk_size=16)
    header, rows = read_csv(table)
    seen, value = [], 0.0
    for k in range(count):                            # the node's rule, by hand
        value = finger[k] if carried[k] else value
        seen.append(value)
    expected = np.array([evaluate(arm.with_locked({'finger_joint': v}), q[k], qd[k])
                         .media['water'].inertia_only.measure for k, v in enumerate(seen)])
    np.testing.assert_allclose(csv_column(header, rows, 'water/inertia_only/measure'),
                               expected, rtol=1e-11)
    unfolded = np.array([evaluate(arm, q[k], qd[k]).media['water'].inertia_only.measure
                         for k in range(count)])
    assert np.abs(unfolded - expected).max() > 1e-6 * np.abs(expected).max()
