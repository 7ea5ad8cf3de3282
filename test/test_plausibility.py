"""Plausibility warnings at load, one line each, never fatal (not even with strict), on both
routes: inertia against the triangle inequality, placeholder masses, a COM far outside the
collision shapes, a URDF mass that is the hydrodynamics entry's mass + added mass."""
import copy
import io
from contextlib import redirect_stderr

import numpy as np
import pytest
import yaml
from test_real_arms import ALPHA5, ALPHA5_HYDRO
from test_urdf import L1, PAPER, PAPER_HYDRO, build, edit

from uwarm_manip import DescriptionError, arm_from_dict
from uwarm_manip.apps.cli import main
from uwarm_manip.description.plausibility import check_dh_arm, distance_outside
from uwarm_manip.description.spatial import homogeneous, rpy_matrix

INERTIA = ('ixx="0.4241150082346222" ixy="0" ixz="0" iyy="7.068583470577035" iyz="0" '
           'izz="7.068583470577035"')


def warnings_of(text, hydro=PAPER_HYDRO, strict=False):
    lines = []
    build(text, hydro, warn=lines.append, strict=strict)
    return lines


def test_the_bundled_arms_are_plausible():
    assert warnings_of(PAPER) == []


@pytest.mark.parametrize('text,message', [
    (edit(INERTIA, 'ixx="10" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"'),
     f"test.urdf: {L1}/inertial: inertia violates the triangle inequality (principal moments 1, "
     f"1, 10 kg m^2: 10 > 1 + 1); no rigid body has it"),
    (edit('<mass value="84.8230016469244"/>', '<mass value="0.001"/>'),
     f"test.urdf: {L1}/inertial: mass 0.001 kg looks like a placeholder (<= 1 g)"),
    (edit('<origin xyz="0.5 0 0" rpy="0 0 0"/>', '<origin xyz="3 0 0" rpy="0 0 0"/>'),
     f"test.urdf: {L1}/inertial: centre of mass [3, 0, 0] m is 2 m outside the link's collision "
     f"shapes (largest 1 m): a COM in another frame?"),
])
def test_one_line_each_never_fatal(text, message):
    assert warnings_of(text) == [message]
    assert warnings_of(text, strict=True) == [message]          # strict: still a warning


def test_a_com_just_outside_is_fine():
    assert warnings_of(edit('<origin xyz="0.5 0 0" rpy="0 0 0"/>',
                            '<origin xyz="0.5 0.3 0" rpy="0 0 0"/>')) == []


def test_a_warning_never_hides_an_error():
    text = edit(INERTIA, 'ixx="10" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"')
    text = text.replace('<limit effort="1500"', '<limit effort="0"')
    with pytest.raises(DescriptionError, match=r"joint2'\]/limit: effort must be positive"):
        build(text, PAPER_HYDRO, warn=lambda line: None)


def test_the_bundled_alpha5_loads_quietly():
    """Its URDF masses hold the added mass and its hydrodynamics file puts the actual masses
    back (`mass`): resolved, so no warning (`demo --real` printed four, issue 23)."""
    lines = []
    from uwarm_manip.description.urdf import load_urdf_arm
    load_urdf_arm(ALPHA5, ALPHA5_HYDRO, warn=lines.append)
    assert lines == []


def test_distance_outside_by_hand():
    pose = homogeneous(rpy_matrix(0.0, np.pi / 2, 0.0), [1.0, 0.0, 0.0])   # z along x
    assert distance_outside([1.0, 0.0, 0.0], ('cylinder', pose, (0.1, 1.0))) == 0.0
    assert distance_outside([2.5, 0.0, 0.0], ('cylinder', pose, (0.1, 1.0))) == pytest.approx(1.0)
    assert distance_outside([1.0, 0.4, 0.3], ('cylinder', pose, (0.1, 1.0))) == pytest.approx(0.4)
    assert distance_outside([3.0, 4.0, 0.0], ('sphere', np.eye(4), (1.0,))) == pytest.approx(4.0)
    assert distance_outside([2.0, 2.0, 0.0], ('box', np.eye(4), (2.0, 2.0, 2.0))) == \
        pytest.approx(np.sqrt(2.0))


DH = {'arm': {'name': 'odd'},
      'joints': [{'name': 'j1', 'type': 'revolute', 'dh': {'a': 0.5}, 'effort_limit': 10.0,
                  'link': {'mass': 0.0005, 'com': [-0.25, 0, 0],
                           'inertia': [0.01, 0, 0, 0.001, 0, 0.001],
                           'cylinders': [{'from': [-0.5, 0, 0], 'to': [0, 0, 0],
                                          'radius': 0.02, 'cd': 1.0}],
                           'added_mass': {'ratio': 0.1}}}]}


def test_dh_route(tmp_path):
    lines = []
    check_dh_arm(arm_from_dict(copy.deepcopy(DH), 'odd.yaml'), lines.append)
    assert lines == ['odd.yaml: joints[0].link: mass 0.0005 kg looks like a placeholder (<= 1 g)',
                     'odd.yaml: joints[0].link: inertia violates the triangle inequality '
                     '(principal moments 0.001, 0.001, 0.01 kg m^2: 0.01 > 0.001 + 0.001); no '
                     'rigid body has it']
    far = copy.deepcopy(DH)
    far['joints'][0]['link'].update(mass=2.0, com=[2.0, 0, 0],
                                    inertia=[0.01, 0, 0, 0.01, 0, 0.01])
    lines = []
    check_dh_arm(arm_from_dict(far, 'far.yaml'), lines.append)
    assert lines == ["far.yaml: joints[0].link: centre of mass [2, 0, 0] m is 2 m outside the "
                     "link's collision shapes (largest 0.5 m): a COM in another frame?"]
    path = tmp_path / 'odd.yaml'
    path.write_text(yaml.safe_dump(DH))
    stderr = io.StringIO()
    with redirect_stderr(stderr), redirect_stderr(stderr):
        assert main(['evaluate', '--arm', str(path), '--q', '0', '--qd', '0']) == 0
    assert [line.split(': warning: ')[0] for line in stderr.getvalue().splitlines()] == [
        'uwarm-manip evaluate'] * 2
