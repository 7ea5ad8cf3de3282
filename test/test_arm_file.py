"""Arm-file validation: every bad value gives one ArmFileError line `file: key.path: problem`."""
import copy
import math

import numpy as np
import oracles
import pytest
import yaml

from uwarm_manip.description.arm_file import arm_from_dict, load_arm
from uwarm_manip.description.errors import ArmFileError

VALID = {
    'arm': {'name': 'test_arm', 'base_frame': 'base_link', 'gravity': [0.0, -9.81, 0.0],
            'task_space': ['x', 'y'], 'tool': [0.1, 0.0, 0.0]},
    'fluid': {'density': 1000.0, 'current': [0.0, 0.0, 0.0]},
    'joints': [
        {'name': 'shoulder', 'type': 'revolute', 'dh': {'a': 1.0, 'alpha': 0.0, 'd': 0.0,
                                                         'theta': 0.0},
         'effort_limit': 100.0,
         'link': {'cylinder': {'radius': 0.1, 'length': 1.0, 'specific_gravity': 2.7,
                               'cd': 1.1, 'inertia': 'thin_rod'},
                  'added_mass': {'ratio': 0.1}}},
        {'name': 'slide', 'type': 'prismatic', 'dh': {'a': 0.0, 'alpha': 'pi/2'},
         'effort_limit': 50.0,
         'link': {'mass': 2.0, 'com': [0.0, 0.0, -0.1], 'inertia': [0.02, 0.0, 0.0, 0.02, 0.0,
                                                                     0.01],
                  'volume': 1.0e-3, 'cob': [0.0, 0.0, -0.12],
                  'cylinders': [{'from': [0.0, 0.0, -0.2], 'to': [0.0, 0.0, 0.0],
                                 'radius': 0.04, 'cd': 1.0}],
                  'added_mass': {'strip': {'ca': 1.0}}}},
    ],
}


def _write(tmp_path, document, name='arm.yaml'):
    path = tmp_path / name
    path.write_text(document if isinstance(document, str) else yaml.safe_dump(document))
    return path


def _error(tmp_path, mutate):
    """Load VALID after `mutate(doc)`; return (file path, error message)."""
    document = copy.deepcopy(VALID)
    mutate(document)
    path = _write(tmp_path, document)
    with pytest.raises(ArmFileError) as info:
        load_arm(str(path))
    message = str(info.value)
    assert '\n' not in message
    return str(path), message


def _set(path, value):
    """A mutation setting the key path (list of keys / indices) to value (None deletes it)."""
    def mutate(document):
        node = document
        for key in path[:-1]:
            node = node[key]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return mutate


_DELETE = object()
J0, J1 = ['joints', 0], ['joints', 1]
CASES = [
    # (mutation, key path in the message, words of the problem)
    (_set(['extra'], 1), '<top level>', 'unknown key(s) extra'),
    (_set(['arm', 'colour'], 'red'), 'arm', 'unknown key(s) colour'),
    (_set(J0 + ['spring'], 3.0), 'joints[0]', 'unknown key(s) spring'),
    (_set(J0 + ['dh', 'beta'], 0.0), 'joints[0].dh', 'unknown key(s) beta'),
    (_set(J1 + ['link', 'colour'], 'red'), 'joints[1].link', 'unknown key(s) colour'),
    (_set(J0 + ['link', 'cylinder', 'mass'], 2.0), 'joints[0].link.cylinder',
     'unknown key(s) mass'),
    (_set(J1 + ['link', 'cylinders', 0, 'length'], 0.2), 'joints[1].link.cylinders[0]',
     'unknown key(s) length'),
    (_set(J1 + ['link', 'added_mass', 'strip', 'cm'], 1.0), 'joints[1].link.added_mass.strip',
     'unknown key(s) cm'),
    (_set(J0 + ['effort_limit'], _DELETE), 'joints[0]', 'missing required key(s) effort_limit'),
    (_set(J1 + ['link', 'mass'], 'heavy'), 'joints[1].link.mass', 'must be a number'),
    (_set(J1 + ['link', 'mass'], True), 'joints[1].link.mass', 'must be a number'),
    (_set(J1 + ['link', 'mass'], [2.0]), 'joints[1].link.mass', 'must be a number'),
    (_set(J1 + ['link', 'mass'], float('nan')), 'joints[1].link.mass', 'must be finite'),
    (_set(J0 + ['name'], 5), 'joints[0].name', 'must be a non-empty string'),
    (_set(J0 + ['type'], 'spherical'), 'joints[0].type', 'must be one of revolute, prismatic'),
    (_set(['joints'], {'a': 1}), 'joints', 'must be a list'),
    (_set(['joints'], []), 'joints', 'at least 1'),
    (_set(['arm', 'gravity'], 'down'), 'arm.gravity', 'must be a list'),
    (_set(['arm', 'gravity'], [0.0, -9.81]), 'arm.gravity', 'must have 3 numbers, got 2'),
    (_set(['fluid', 'current'], [0.1, 0.0, 0.0, 0.0]), 'fluid.current',
     'must have 3 numbers, got 4'),
    (_set(J1 + ['link', 'com'], [0.0, 0.0]), 'joints[1].link.com', 'must have 3 numbers, got 2'),
    (_set(J1 + ['link', 'com'], [0.0, 'x', 0.0]), 'joints[1].link.com[1]', 'must be a number'),
    (_set(J1 + ['link', 'inertia'], [0.02, 0.0, 0.02, 0.0, 0.01]), 'joints[1].link.inertia',
     'must have 3 rows, got 5'),
    (_set(J1 + ['link', 'inertia'], [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]),
     'joints[1].link.inertia[0]', 'must have 3 numbers, got 2'),
    (_set(J1 + ['link', 'added_mass'], {'matrix': [[0.0] * 6] * 5}),
     'joints[1].link.added_mass.matrix', 'must have 6 rows, got 5'),
    (_set(J1 + ['link', 'mass'], -2.0), 'joints[1].link.mass', 'must be positive'),
    (_set(J1 + ['link', 'mass'], 0.0), 'joints[1].link.mass', 'must be positive'),
    (_set(J1 + ['link', 'volume'], -1e-3), 'joints[1].link.volume', 'must be >= 0'),
    (_set(J0 + ['link', 'cylinder', 'radius'], -0.1), 'joints[0].link.cylinder.radius',
     'must be positive'),
    (_set(J1 + ['link', 'cylinders', 0, 'radius'], -0.04), 'joints[1].link.cylinders[0].radius',
     'must be positive'),
    (_set(J1 + ['link', 'cylinders', 0, 'cd'], -1.0), 'joints[1].link.cylinders[0].cd',
     'must be >= 0'),
    (_set(J0 + ['effort_limit'], -100.0), 'joints[0].effort_limit', 'must be positive'),
    (_set(J0 + ['effort_limit'], 0), 'joints[0].effort_limit', 'must be positive'),
    (_set(['fluid', 'density'], -1000.0), 'fluid.density', 'must be >= 0'),
    (_set(J0 + ['link', 'added_mass', 'ratio'], -0.1), 'joints[0].link.added_mass.ratio',
     'must be >= 0'),
    (_set(J1 + ['link', 'inertia'], [0.02, 0.0, 0.0, -0.02, 0.0, 0.01]), 'joints[1].link.inertia',
     'must be positive definite'),
    (_set(J1 + ['link', 'inertia'], [0.02, 0.0, 0.0, 0.0, 0.0, 0.01]), 'joints[1].link.inertia',
     'must be positive definite'),
    (_set(J1 + ['link', 'inertia'], [[0.02, 0.01, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.01]]),
     'joints[1].link.inertia', 'must be symmetric'),
    (_set(J1 + ['link', 'added_mass'], {'matrix': (-np.eye(6)).tolist()}),
     'joints[1].link.added_mass.matrix', 'must be positive semi-definite'),
    (_set(J1 + ['name'], 'shoulder'), 'joints[1].name', "joint name 'shoulder' is used twice"),
    (_set(['arm', 'task_space'], ['x', 'w']), 'arm.task_space[1]',
     "must be one of x, y, z, rx, ry, rz, got 'w'"),
    (_set(['arm', 'task_space'], ['x', 'Rz']), 'arm.task_space[1]', 'must be one of'),
    (_set(['arm', 'task_space'], ['rx', 'y', 'rx']), 'arm.task_space', 'repeats an axis'),
    (_set(['arm', 'task_space'], ['x', 'y', 'z', 'rx', 'ry', 'rz', 'rz']), 'arm.task_space',
     'has 7 rows, at most 6 (x, y, z, rx, ry, rz)'),
    (_set(['arm', 'task_space'], ['x', 'x']), 'arm.task_space', 'repeats an axis'),
    (_set(['arm', 'task_space'], []), 'arm.task_space', 'at least 1'),
    (_set(['arm', 'task_space'], 'xy'), 'arm.task_space', 'must be a list'),
    (_set(J0 + ['link', 'cylinder', 'length'], 2.0), 'joints[0].link.cylinder.length',
     'is 2.0 but the D-H parameters put the link frame 1 m from the previous joint'),
    (_set(J0 + ['link', 'cylinder', 'density'], 2700.0), 'joints[0].link.cylinder',
     'give exactly one of density'),
    (_set(J0 + ['link', 'cylinder', 'specific_gravity'], _DELETE), 'joints[0].link.cylinder',
     'give exactly one of density'),
    (_set(J0 + ['link', 'cylinder', 'inertia'], 'hollow'), 'joints[0].link.cylinder.inertia',
     'must be one of thin_rod, solid'),
    (_set(J1 + ['link', 'cylinders'], _DELETE), 'joints[1].link.added_mass.strip',
     'strip added mass needs the link to have cylinders'),
    (_set(J1 + ['link', 'cylinders'], []), 'joints[1].link.added_mass.strip',
     'strip added mass needs the link to have cylinders'),
    (_set(J1 + ['link', 'added_mass'], {'ratio': 0.1, 'strip': {}}), 'joints[1].link.added_mass',
     'give exactly one of ratio, strip, matrix'),
    (_set(J1 + ['link', 'added_mass'], {}), 'joints[1].link.added_mass',
     'give exactly one of ratio, strip, matrix'),
    (_set(J1 + ['link', 'cylinders', 0, 'to'], [0.0, 0.0, -0.2]), 'joints[1].link.cylinders[0]',
     'zero-length cylinder'),
    (_set(J0 + ['dh', 'alpha'], 'os.system(1)'), 'joints[0].dh.alpha',
     'must be a number or an expression of numbers and pi'),
    (_set(J0 + ['dh', 'a'], 0.0), 'joints[0].link.cylinder',
     'the previous joint origin and the link frame origin coincide'),
    (_set(J0 + ['armature'], -0.01), 'joints[0].armature', 'must be >= 0.0, got -0.01'),
    (_set(J1 + ['damping'], -2.0), 'joints[1].damping', 'must be >= 0.0, got -2.0'),
    (_set(J0 + ['friction'], 'sticky'), 'joints[0].friction',
     'must be a number or an expression of numbers and pi'),
    (_set(J1 + ['friction'], [1.0]), 'joints[1].friction', 'must be a number, got list'),
    (_set(J0 + ['damping'], float('inf')), 'joints[0].damping', 'must be finite'),
    (_set(J0 + ['armature'], 2e4), 'joints[0].armature',
     '20000 kg m^2 or kg is outside the plausible range 0 to 10000 kg m^2 or kg'),
    (_set(J1 + ['stiffness'], 1.0), 'joints[1]', 'unknown key(s) stiffness (allowed: armature, '
                                                 'damping, dh, effort_limit, friction, link, '
                                                 'name, type)'),
]


@pytest.mark.parametrize('mutate, key_path, problem', CASES,
                         ids=[f'{c[1]}:{c[2][:30]}' for c in CASES])
def test_bad_value_names_file_key_and_problem(tmp_path, mutate, key_path, problem):
    path, message = _error(tmp_path, mutate)
    assert message.startswith(f'{path}: {key_path}: '), message
    assert problem in message, message


def test_valid_document_loads_with_derived_values(tmp_path):
    arm = load_arm(str(_write(tmp_path, VALID)))
    assert arm.joint_names == ('shoulder', 'slide') and arm.dof == 2
    assert arm.task_space == ('x', 'y')
    assert arm.joints[1].type == 'prismatic'
    assert arm.source == str(tmp_path / 'arm.yaml')
    link = arm.joints[0].link
    assert link.mass == pytest.approx(2700.0 * math.pi * 0.01, rel=1e-14)
    np.testing.assert_allclose(link.com, [-0.5, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(link.cylinders[0].start, [-1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(arm.joints[1].parent_to_joint[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(arm.joints[1].joint_to_link[:3, :3],
                               [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)   # alpha = pi/2


def test_task_space_is_any_ordered_selection_of_the_six_rows(tmp_path):
    for task in (['rz', 'x'], ['x', 'y', 'z', 'rx', 'ry', 'rz'], ['ry']):
        document = copy.deepcopy(VALID)
        _set(['arm', 'task_space'], task)(document)
        arm = load_arm(str(_write(tmp_path, document)))
        assert arm.task_space == tuple(task)


def test_joint_properties_fill_the_joint_and_default_to_zero(tmp_path):
    """armature (kg m^2 | kg), damping (N m s/rad | N s/m), friction (N m | N) per joint,
    each optional; an expression is allowed as for every number."""
    document = copy.deepcopy(VALID)
    document['joints'][0].update(armature=0.0144 * 120 ** 2 / 1e4, damping=0.5, friction='3/4')
    document['joints'][1].update(friction=12.0)
    arm = load_arm(str(_write(tmp_path, document)))
    shoulder, slide = arm.joints
    assert (shoulder.armature, shoulder.damping, shoulder.friction) == (0.0144 * 120 ** 2 / 1e4,
                                                                        0.5, 0.75)
    assert (slide.armature, slide.damping, slide.friction) == (0.0, 0.0, 12.0)
    plain = load_arm(str(_write(tmp_path, VALID, 'plain.yaml')))
    assert all((j.armature, j.damping, j.friction) == (0.0, 0.0, 0.0) for j in plain.joints)


def test_defaults_and_density_variants(tmp_path):
    document = copy.deepcopy(VALID)
    del document['fluid']
    del document['arm']['task_space'], document['arm']['gravity'], document['arm']['tool']
    shorthand = document['joints'][0]['link']['cylinder']
    del shorthand['specific_gravity'], shorthand['length']
    shorthand['density'] = 2700.0
    arm = arm_from_dict(document, source='mem')
    assert arm.fluid_density == 1000.0 and arm.task_space == ('x', 'y', 'z')
    np.testing.assert_allclose(arm.gravity, [0, 0, -9.81])
    np.testing.assert_allclose(arm.current, 0.0)
    assert arm.joints[0].link.mass == pytest.approx(2700.0 * math.pi * 0.01, rel=1e-14)


@pytest.mark.parametrize('text, problem', [
    ('', 'must be a mapping, got NoneType'),
    ('[1, 2]', 'must be a mapping, got list'),
    ('arm: {name: x}\njoints: [\n', 'not valid YAML'),
])
def test_unreadable_documents(tmp_path, text, problem):
    path = _write(tmp_path, text)
    with pytest.raises(ArmFileError) as info:
        load_arm(str(path))
    assert str(info.value).startswith(f'{path}: ') and problem in str(info.value)


def test_missing_file(tmp_path):
    path = tmp_path / 'nowhere.yaml'
    with pytest.raises(ArmFileError) as info:
        load_arm(str(path))
    assert str(info.value).startswith(f'{path}: cannot read')


@pytest.mark.parametrize('name, dof', [('paper_2link.yaml', 2), ('paper_2link_solid.yaml', 2),
                                       ('rov_arm_6dof.yaml', 6), ('rov_arm_6dof_pose.yaml', 6)])
def test_bundled_arm_files_load(name, dof):
    arm = load_arm(oracles.arm_path(name))
    assert arm.dof == dof
    assert all(j.link.cylinders for j in arm.joints)
    assert len(set(arm.joint_names)) == dof


def test_the_pose_arm_is_the_rov_arm_with_a_six_row_task():
    """rov_arm_6dof_pose.yaml copies rov_arm_6dof.yaml: the same arm, only its name and task
    space differ (the copy must not drift)."""
    documents = []
    for name in ('rov_arm_6dof_pose.yaml', 'rov_arm_6dof.yaml'):
        with open(oracles.arm_path(name), encoding='utf-8') as handle:
            documents.append(yaml.safe_load(handle))
    pose, rov = documents
    assert pose['arm'].pop('task_space') == ['x', 'y', 'z', 'rx', 'ry', 'rz']
    assert rov['arm'].pop('task_space') == ['x', 'y', 'z']
    assert (pose['arm'].pop('name'), rov['arm'].pop('name')) == ('rov_arm_6dof_pose',
                                                                 'rov_arm_6dof')
    assert pose == rov


def test_rov_arm_numbers_match_its_comments():
    """rov_arm_6dof.yaml says: 9.5 kg in air, 5.2 L displaced; tube inertias m r^2/2 along and
    m (3 r^2 + L^2)/12 across (upper arm r 0.037, L 0.42; forearm r 0.035, L 0.27); effort
    limits 60 N m (joints 1-3) and 15 N m (wrist)."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    assert sum(j.link.mass for j in arm.joints) == pytest.approx(9.5, abs=1e-12)
    assert sum(j.link.volume for j in arm.joints) == pytest.approx(5.19e-3, abs=1e-9)
    for index, (mass, radius, length, along) in {1: (2.4, 0.037, 0.42, 0),
                                                 3: (1.7, 0.035, 0.27, 1)}.items():
        inertia = np.diag(arm.joints[index].link.inertia)
        across = mass * (3 * radius ** 2 + length ** 2) / 12.0
        assert inertia[along] == pytest.approx(mass * radius ** 2 / 2.0, rel=5e-3)
        assert np.delete(inertia, along) == pytest.approx([across, across], rel=5e-3)
    assert [j.effort_limit for j in arm.joints] == [60.0, 60.0, 60.0, 15.0, 15.0, 15.0]
    assert arm.fluid_density == 1025.0
