"""The URDF reader and chain builder: fixed joints folded exactly (checked against one link
merged by the 3x3 parallel-axis theorem), continuous = revolute, strict rejection of what the
reader does not understand (element path in the message), chain selection."""
from pathlib import Path

import numpy as np
import pytest
from test_urdf_equivalence import assert_same_evaluation, random_states

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.description.hydro_file import hydrodynamics_from_dict
from uwarm_manip.description.spatial import rpy_matrix
from uwarm_manip.description.urdf import arm_from_urdf, parse_urdf


def fmt(values):
    return ' '.join(repr(float(v)) for v in np.ravel(values))


def inertial(com, rpy, mass, tensor):
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = (map(float, row) for row in tensor)
    return (f'<inertial><origin xyz="{fmt(com)}" rpy="{fmt(rpy)}"/><mass value="{float(mass)!r}"/>'
            f'<inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" '
            f'izz="{izz!r}"/></inertial>')


def cylinder(xyz, rpy, radius, length):
    return (f'<collision><origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/><geometry>'
            f'<cylinder radius="{radius!r}" length="{length!r}"/></geometry></collision>')


def joint(name, kind, parent, child, xyz, rpy, axis=(0, 0, 1), effort=50.0):
    limit = f'<limit effort="{effort!r}" velocity="2.0" lower="-1" upper="1"/>' \
        if kind != 'fixed' else ''
    return (f'<joint name="{name}" type="{kind}"><origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>'
            f'<parent link="{parent}"/><child link="{child}"/><axis xyz="{fmt(axis)}"/>{limit}'
            f'</joint>')


def pose(xyz, rpy):
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rpy_matrix(*rpy), xyz
    return out


# A 2-joint arm with fixed joints everywhere: before the first joint (a heavy static mount, left
# out), between the joints (link1a + link1b), after the tip (a tool with mass), a camera hanging
# off link1a and fingers behind a movable joint off the path (left out).
P = dict(o0=([0.1, 0.0, 0.2], [0.0, 0.3, 0.1]), o1=([0.0, 0.05, 0.1], [0.2, -0.1, 0.4]),
         o2=([0.3, 0.02, -0.05], [-0.3, 0.5, 0.2]), o3=([0.1, -0.04, 0.08], [0.6, 0.1, -0.2]),
         o4=([0.0, 0.1, 0.15], [0.1, 0.2, 0.3]), o5=([0.05, 0.07, 0.0], [1.0, -0.4, 0.2]))
# link: (com, inertial rpy, mass, inertia tensor, cylinder (xyz, rpy, r, L), volume, cob)
PARTS = {
    'link1a': ([0.1, 0.02, -0.01], [0.1, 0.2, 0.3], 2.0,
               [[0.02, 0.001, -0.002], [0.001, 0.03, 0.0005], [-0.002, 0.0005, 0.025]],
               ([0.15, 0, 0], [0, 1.4, 0.1], 0.04, 0.3), 1.2e-3, [0.12, 0.01, 0.0]),
    'link1b': ([0.05, -0.03, 0.04], [-0.5, 0.1, 0.9], 1.5,
               [[0.01, 0.0, 0.001], [0.0, 0.015, -0.0008], [0.001, -0.0008, 0.012]],
               ([0.0, 0.05, 0.1], [0.3, 0.0, -0.6], 0.03, 0.2), 0.8e-3, [0.04, -0.02, 0.03]),
    'camera': ([0.01, 0.0, 0.02], [0.0, 0.0, 0.5], 0.4,
               [[0.001, 0, 0], [0, 0.0012, 0], [0, 0, 0.0009]],
               ([0.0, 0.0, 0.01], [0.2, 0.4, 0.0], 0.025, 0.06), 0.5e-3, [0.0, 0.01, 0.02]),
    'link2': ([0.0, 0.02, 0.15], [0.3, -0.2, 0.1], 1.8,
              [[0.03, -0.001, 0.0], [-0.001, 0.028, 0.002], [0.0, 0.002, 0.006]],
              ([0.0, 0.0, 0.15], [0.05, -0.05, 0.0], 0.035, 0.3), 1.0e-3, [0.0, 0.01, 0.14]),
    'tool': ([0.0, 0.0, 0.03], [0.0, 0.0, 0.0], 0.6,
             [[0.0008, 0, 0], [0, 0.0008, 0], [0, 0, 0.0004]],
             ([0.0, 0.0, 0.03], [0.0, 0.0, 0.0], 0.03, 0.06), 0.3e-3, [0.0, 0.0, 0.03]),
    'finger': ([0.0, 0.01, 0.02], [0.2, 0.0, 0.1], 0.2,
               [[1e-4, 0, 0], [0, 1.2e-4, 0], [0, 0, 0.8e-4]],
               ([0.0, 0.0, 0.02], [0.0, 0.3, 0.0], 0.01, 0.04), 0.1e-3, [0.0, 0.01, 0.02]),
}
FINGER_ORIGIN = ([0, 0.02, 0.05], [0.0, 0.0, 0.3])     # prismatic along (0.6, 0, 0.8), -1..1 m
GROUPS = {'link1': (('link1a', np.eye(4)), ('link1b', pose(*P['o2'])),
                    ('camera', pose(*P['o5']))),
          'link2': (('link2', np.eye(4)), ('tool', pose(*P['o4'])),
                    ('finger', pose(*P['o4']) @ pose(*FINGER_ORIGIN)))}
CD = {'link1a': 1.0, 'link1b': 1.1, 'camera': 0.8, 'link2': 1.2, 'tool': 0.9, 'finger': 0.7}
ADDED = {'link1': {'ratio': 0.3}, 'link2': {'strip': {'ca': 0.9}}}


def link_xml(name):
    com, rpy, mass, tensor, (cxyz, crpy, radius, length), _, _ = PARTS[name]
    return (f'<link name="{name}">{inertial(com, rpy, mass, tensor)}'
            f'{cylinder(cxyz, crpy, radius, length)}<visual><geometry><mesh filename="x.dae"/>'
            f'</geometry></visual></link>')


SPLIT_URDF = f'''<?xml version="1.0"?>
<robot name="split">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base"/>
  <link name="mount">{inertial([0, 0, 0.1], [0, 0, 0], 30.0, np.eye(3))}
    {cylinder([0, 0, 0.1], [0, 0, 0], 0.2, 0.2)}</link>
  {joint('mount_joint', 'fixed', 'base', 'mount', *P['o0'])}
  {link_xml('link1a')}
  {joint('j1', 'continuous', 'mount', 'link1a', *P['o1'], axis=(0.2, -0.3, 0.9))}
  {link_xml('link1b')}
  {joint('split_joint', 'fixed', 'link1a', 'link1b', *P['o2'])}
  {link_xml('camera')}
  {joint('camera_joint', 'fixed', 'link1a', 'camera', *P['o5'])}
  {link_xml('link2')}
  {joint('j2', 'prismatic', 'link1b', 'link2', *P['o3'], axis=(0.5, 0.5, -0.2))}
  {link_xml('tool')}
  {joint('tool_joint', 'fixed', 'link2', 'tool', *P['o4'])}
  {link_xml('finger')}
  {joint('finger_joint', 'prismatic', 'tool', 'finger', *FINGER_ORIGIN, axis=(0.6, 0, 0.8))}
  <transmission name="t1"><type>anything</type></transmission>
</robot>'''

SPLIT_HYDRO = {'arm': {'gravity': [0.5, 0.0, -9.81], 'tool': [0.01, 0.02, 0.03]},
               'fluid': {'density': 1025.0, 'current': [0.3, -0.2, 0.1]},
               'chain': {'base_link': 'base', 'tip_link': 'tool'},
               'links': {name: {'volume': PARTS[name][5], 'cob': PARTS[name][6], 'cd': CD[name],
                                'added_mass': ADDED['link1' if name in ('link1a', 'link1b',
                                                                        'camera') else 'link2']}
                         for name in PARTS}}


def merged_by_parallel_axis(group):
    """One link equal to the group (3x3 parallel-axis theorem, not the 6x6 code path) and its
    cylinders / buoyancy in the group's frame."""
    masses, coms, tensors, cylinders, volumes, cobs = [], [], [], [], [], []
    for name, transform in GROUPS[group]:
        com, rpy, mass, tensor, (cxyz, crpy, radius, length), volume, cob = PARTS[name]
        rotation, shift = transform[:3, :3], transform[:3, 3]
        inertial_rotation = rotation @ rpy_matrix(*rpy)
        masses.append(mass)
        coms.append(rotation @ com + shift)
        tensors.append(inertial_rotation @ np.array(tensor) @ inertial_rotation.T)
        axis = rotation @ rpy_matrix(*crpy)[:, 2]
        centre = rotation @ cxyz + shift
        cylinders.append({'from': (centre - axis * length / 2).tolist(),
                          'to': (centre + axis * length / 2).tolist(), 'radius': radius,
                          'cd': CD[name]})
        volumes.append(volume)
        cobs.append(rotation @ cob + shift)
    total = sum(masses)
    com = sum(m * c for m, c in zip(masses, coms)) / total
    inertia = sum(t + m * (np.dot(c - com, c - com) * np.eye(3) - np.outer(c - com, c - com))
                  for m, c, t in zip(masses, coms, tensors))
    cob = sum(v * b for v, b in zip(volumes, cobs)) / sum(volumes)
    return total, com, inertia, cylinders, sum(volumes), cob


def build(text, hydro, strict=False, warn=None, **chain):
    robot = parse_urdf(text, 'test.urdf', warn=warn, strict=strict)
    return arm_from_urdf(robot, hydrodynamics_from_dict(hydro, 'test_hydro.yaml',
                                                        default_name=robot.name), warn=warn,
                         **chain)


def rotated_group_arm():
    """The merged arm written with the split arm's frame orientations (so the rotation of
    each link frame is the same in both) via full origins."""
    links, hydro = [], {}
    for group in GROUPS:
        mass, com, inertia, cylinders, volume, cob = merged_by_parallel_axis(group)
        links.append(f'<link name="{group}">{inertial(com, [0, 0, 0], mass, inertia)}</link>')
        hydro[group] = {'volume': volume, 'cob': cob.tolist(), 'cylinders': cylinders,
                        'added_mass': ADDED[group]}
    first = pose(*P['o0']) @ pose(*P['o1'])
    second = pose(*P['o2']) @ pose(*P['o3'])
    origins = []
    for transform in (first, second):
        rotation = transform[:3, :3]
        pitch = np.arctan2(-rotation[2, 0], np.hypot(rotation[0, 0], rotation[1, 0]))
        roll = np.arctan2(rotation[2, 1], rotation[2, 2])
        yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
        assert np.allclose(rpy_matrix(roll, pitch, yaw), rotation, atol=1e-14)
        origins.append((transform[:3, 3], [roll, pitch, yaw]))
    tool = pose(*P['o4'])
    text = (f'<robot name="merged"><link name="base"/>{links[0]}{links[1]}'
            f"{joint('j1', 'revolute', 'base', 'link1', *origins[0], axis=(0.2, -0.3, 0.9))}"
            f"{joint('j2', 'prismatic', 'link1', 'link2', *origins[1], axis=(0.5, 0.5, -0.2))}"
            f'</robot>')
    header = {'arm': {'gravity': [0.5, 0.0, -9.81],
                      'tool': (tool[:3, :3] @ [0.01, 0.02, 0.03] + tool[:3, 3]).tolist()},
              'fluid': {'density': 1025.0, 'current': [0.3, -0.2, 0.1]},
              'chain': {'base_link': 'base', 'tip_link': 'link2'}, 'links': hydro}
    return text, header


def test_fixed_joints_fold_into_the_moving_links_exactly():
    split = build(SPLIT_URDF, SPLIT_HYDRO)
    merged = build(*rotated_group_arm())
    assert split.joint_names == ('j1', 'j2') and [j.type for j in split.joints] == [
        'revolute', 'prismatic']
    for a, b in zip(split.joints, merged.joints):
        np.testing.assert_allclose(a.parent_to_joint, b.parent_to_joint, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.link.mass, b.link.mass, rtol=1e-14, atol=0)
        np.testing.assert_allclose(a.link.com, b.link.com, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.link.inertia, b.link.inertia, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.link.cob, b.link.cob, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.link.added_mass, b.link.added_mass, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(split.tool, merged.tool, rtol=1e-12, atol=1e-14)
    for group, moving in zip(GROUPS, split.joints):   # straight against the 3x3 oracle
        mass, com, inertia, _, volume, cob = merged_by_parallel_axis(group)
        np.testing.assert_allclose(moving.link.mass, mass, rtol=1e-14, atol=0)
        np.testing.assert_allclose(moving.link.com, com, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(moving.link.inertia, inertia, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(moving.link.volume, volume, rtol=1e-14, atol=0)
        np.testing.assert_allclose(moving.link.cob, cob, rtol=1e-12, atol=1e-15)
    assert sum(len(j.link.cylinders) for j in split.joints) == 6   # no mount
    assert split.locked_values == {'finger_joint': 0.0}
    rng = np.random.default_rng(3)
    q, qd, current = random_states(rng, 2, 100)
    q[:, 1] *= 0.1                                                  # metres
    assert_same_evaluation(evaluate(split, q, qd, current=current),
                           evaluate(merged, q, qd, current=current))


def test_the_static_mount_is_left_out_and_the_finger_folded_in():
    split = build(SPLIT_URDF, SPLIT_HYDRO)
    total = sum(j.link.mass for j in split.joints)
    assert total == pytest.approx(sum(PARTS[name][2] for name in PARTS), rel=1e-14)


def test_continuous_is_revolute_and_chain_defaults():
    text = SPLIT_URDF.replace('type="continuous"', 'type="revolute"')
    hydro = {k: v for k, v in SPLIT_HYDRO.items() if k != 'chain'}
    # root = base; several leaves (finger, camera) -> tip must be given
    with pytest.raises(DescriptionError, match=r"end links below base_link 'base' are: camera, "
                                           r"finger; give tip_link"):
        build(text, hydro)
    a = build(text, hydro, tip_link='tool')
    b = build(SPLIT_URDF, SPLIT_HYDRO)
    q, qd, _ = random_states(np.random.default_rng(4), 2, 10)
    assert_same_evaluation(evaluate(a, q, qd), evaluate(b, q, qd))
    assert a.base_frame == 'base' and a.name == 'split'


def test_a_later_base_link_drops_the_first_joint():
    hydro = dict(SPLIT_HYDRO, chain={'base_link': 'link1b', 'tip_link': 'tool'})
    hydro['links'] = {k: v for k, v in SPLIT_HYDRO['links'].items()
                      if k in ('link2', 'tool', 'finger')}
    arm = build(SPLIT_URDF, hydro)
    assert arm.joint_names == ('j2',) and arm.base_frame == 'link1b'
    # the links that are now static may still be described: they change nothing
    full = build(SPLIT_URDF, dict(hydro, links=SPLIT_HYDRO['links']))
    q, qd, current = random_states(np.random.default_rng(5), 1, 10)
    assert_same_evaluation(evaluate(arm, q, qd, current=current),
                           evaluate(full, q, qd, current=current))


PAPER = Path(__file__.replace('test/test_urdf.py', 'config/urdf/paper_2link.urdf')).read_text()
PAPER_HYDRO = {'fluid': {'density': 1000.0},
               'links': {'link1': {'volume': 0.0314, 'cd': 1.1, 'added_mass': {'ratio': 0.1}},
                         'link2': {'volume': 0.0314, 'cd': 1.1, 'added_mass': {'ratio': 0.1}}}}
J2 = "/robot/joint[@name='joint2']"
L1 = "/robot/link[@name='link1']"


def edit(old, new, count=1):
    assert PAPER.count(old) >= count, old
    return PAPER.replace(old, new, count)


BAD_URDF = [
    ('xml', PAPER[:-20], 'test.urdf: not valid XML'),
    ('root', '<robt name="x"/>', "test.urdf: /robt: the root element must be <robot>"),
    ('numbers', edit('<origin xyz="1 0 0"', '<origin xyz="1 0"'),
     f"{J2}/origin/@xyz: '1 0' must be 3 finite number(s)"),
    ('nan', edit('<origin xyz="1 0 0"', '<origin xyz="1 nan 0"'),
     f"{J2}/origin/@xyz: '1 nan 0' must be 3 finite number(s)"),
    ('xacro expression', edit('<origin xyz="1 0 0"', '<origin xyz="${l} 0 0"'),
     "must be 3 finite number(s) (unexpanded xacro expression?)"),
    ('xacro element', edit('<robot name="paper_2link">',
                           '<robot name="paper_2link" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                           '<xacro:property name="l" value="1"/>'),
     "/robot/xacro:property: xacro element (unexpanded xacro?"),
    ('undeclared xacro', edit('<link name="base_link"/>', '<xacro:include filename="a"/>'),
     "unexpanded xacro? run xacro first"),
    ('no effort', edit('<limit effort="1500" velocity="1.0"', '<limit velocity="1.0"'),
     f"test.urdf: {J2}/limit: has no <limit effort=\"...\">: the torque (force) limit is "
     f"needed for manipulability"),
    ('no limit', edit('<limit effort="1500" velocity="1.0" lower="-3.141592653589793" '
                      'upper="3.141592653589793"/>', ''), f"{J2}/limit: has no <limit effort"),
    ('zero effort', edit('<limit effort="1500"', '<limit effort="0"'),
     f"{J2}/limit: effort must be positive, got 0"),
    ('mimic', edit('<child link="link2"/>', '<child link="link2"/><mimic joint="joint1"/>'),
     f"{J2}: is a mimic joint between 'base_link' and 'paper_2link_tip': only revolute, "
     f"continuous, prismatic and fixed"),
    ('floating', edit('<joint name="joint2" type="revolute">',
                      '<joint name="joint2" type="floating">'), f"{J2}: is a floating joint"),
    ('planar', edit('<joint name="joint2" type="revolute">',
                    '<joint name="joint2" type="planar">'), f"{J2}: is a planar joint"),
    ('joint type', edit('<joint name="joint2" type="revolute">',
                        '<joint name="joint2" type="ball">'),
     f"{J2}: type must be one of revolute, continuous, prismatic, fixed, floating, planar, "
     f"got 'ball'"),
    ('zero axis', edit('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),
     "/robot/joint[@name='joint1']/axis: xyz must not be the zero vector"),
    ('inertia', edit('ixx="0.4241150082346222"', 'ixx="-0.4"'),
     f"{L1}/inertial/inertia: must be positive semi-definite"),
    ('negative mass', edit('<mass value="84.8230016469244"/>', '<mass value="-1"/>'),
     f"{L1}/inertial/mass/@value: must be >= 0.0, got -1.0"),
    ('missing inertia', edit('<mass value="84.8230016469244"/>', ''),
     f"{L1}/inertial: needs <mass> and <inertia>"),
    ('inertia attribute', edit('ixx="0.4241150082346222" ', ''),
     f"{L1}/inertial/inertia: missing attribute(s) ixx"),
    ('two inertials', edit('</inertial>', '</inertial><inertial/>'),
     f"{L1}/inertial: appears 2 times with different content (at most once)"),
    ('cylinder radius', edit('<cylinder radius="0.1"', '<cylinder radius="0"'),
     f"{L1}/collision[1]/geometry/cylinder/@radius: must be positive, got 0.0"),
    ('two shapes', edit('<cylinder radius="0.1" length="1"/>',
                        '<cylinder radius="0.1" length="1"/><sphere radius="1"/>'),
     f"{L1}/collision[1]/geometry: must hold exactly one shape, got 2"),
    ('shape', edit('<cylinder radius="0.1" length="1"/>', '<capsule radius="0.1" length="1"/>'),
     f"{L1}/collision[1]/geometry/capsule: unknown geometry (URDF has <cylinder>, <box>, "
     f"<sphere>, <mesh>)"),
    ('duplicate link', edit('<link name="link2">', '<link name="link1"/><link name="link2">'),
     "/robot/link[@name='link1']: a second <link> named 'link1'"),
    ('missing link', edit('<child link="link2"/>', '<child link="link3"/>'),
     f"{J2}/child: no <link> named 'link3'"),
    ('two parents', edit('<child link="paper_2link_tip"/>', '<child link="link2"/>'),
     "link 'link2' is already the child of joint 'joint2' (URDF is a tree)"),
    ('loop', edit('<link name="paper_2link_tip"/>',
                  '<link name="paper_2link_tip"/><link name="a"/><link name="b"/>'
                  '<joint name="ab" type="fixed"><parent link="a"/><child '
                  'link="b"/></joint><joint name="ba" type="fixed"><parent link="b"/><child '
                  'link="a"/></joint>'), "the joints form a loop through link"),
    ('no name', edit('<link name="paper_2link_tip"/>', '<link/>'),
     "/robot/*[7]: missing attribute(s) name"),
]


@pytest.mark.parametrize('text,message', [case[1:] for case in BAD_URDF],
                         ids=[case[0] for case in BAD_URDF])
def test_bad_urdf_is_refused_with_the_element_path(text, message):
    with pytest.raises(DescriptionError) as error:
        build(text, PAPER_HYDRO)
    assert message in str(error.value) and '\n' not in str(error.value)


def test_the_base_urdf_of_the_bad_cases_is_good():
    arm = build(PAPER, PAPER_HYDRO)
    assert arm.joint_names == ('joint1', 'joint2') and arm.name == 'paper_2link'
    assert [j.effort_limit for j in arm.joints] == [5000.0, 1500.0]


@pytest.mark.parametrize('chain,message', [
    ({'tip_link': 'nope'}, "/robot: tip_link 'nope' is not a link of robot 'paper_2link'"),
    ({'base_link': 'link2', 'tip_link': 'link1'},
     "tip_link 'link1' is not below base_link 'link2' (its root is 'base_link')"),
    ({'base_link': 'link2', 'tip_link': 'link2'}, "no revolute, continuous or prismatic joint "
                                                  "between 'link2' and 'link2'"),
])
def test_bad_chain(chain, message):
    with pytest.raises(DescriptionError, match=message.replace('(', r'\(').replace(')', r'\)')):
        build(PAPER, PAPER_HYDRO, **chain)


def test_massless_end_is_refused():
    text = edit('<mass value="84.8230016469244"/>', '<mass value="0"/>', 2).replace(
        'ixx="0.4241150082346222" ixy="0" ixz="0" iyy="7.068583470577035" iyz="0" '
        'izz="7.068583470577035"', 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"')
    with pytest.raises(DescriptionError, match=r"joint2'\]: moves no mass: links link2, "
                                           r"paper_2link_tip and those after them"):
        build(text, {**PAPER_HYDRO, 'links': {'link1': PAPER_HYDRO['links']['link1'],
                                              'link2': {'volume': 0.0, 'added_mass': {'ratio': 0},
                                                        'cylinders': []}}})


def test_ignored_elements_are_checked_for_their_attributes():
    text = edit('<child link="link2"/>', '<child link="link2"/><dynamics damping="1" '
                                         'friction="2"/><safety_controller k_velocity="1.0"/>'
                                         '<calibration rising="0"/>')
    build(text, PAPER_HYDRO)
    with pytest.raises(DescriptionError, match=rf"{J2.replace('[', '.').replace(']', '.')}"
                                           r"/dynamics: unknown attribute\(s\) stiffness"):
        build(edit('<child link="link2"/>', '<child link="link2"/><dynamics stiffness="1"/>'),
              PAPER_HYDRO, strict=True)


def test_frames_fixed_to_the_base_above_and_below_it_are_known_to_the_arm():
    """A vehicle above the arm's base and an IMU on the vehicle, both by fixed joints, and a
    mount below the base: their poses in the base frame compose the joints' origins (inverted
    going up); a link behind a moving joint is no fixed frame."""
    text = SPLIT_URDF.replace(
        '<link name="base"/>',
        f'<link name="base"/><link name="vehicle"/><link name="imu"/>'
        f"{joint('vehicle_to_base', 'fixed', 'vehicle', 'base', *P['o3'])}"
        f"{joint('vehicle_to_imu', 'fixed', 'vehicle', 'imu', *P['o5'])}")
    arm = build(text, SPLIT_HYDRO, warn=lambda line: None)
    np.testing.assert_allclose(arm.fixed_frame('base'), np.eye(4))
    np.testing.assert_allclose(arm.fixed_frame('mount'), pose(*P['o0']), atol=1e-15)
    np.testing.assert_allclose(arm.fixed_frame('vehicle'), np.linalg.inv(pose(*P['o3'])),
                               atol=1e-15)
    np.testing.assert_allclose(arm.fixed_frame('imu'),
                               np.linalg.inv(pose(*P['o3'])) @ pose(*P['o5']), atol=1e-15)
    assert arm.fixed_frame('link1a') is None and arm.fixed_frame('nowhere') is None
