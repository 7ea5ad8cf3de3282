"""`.xacro` descriptions are expanded with the PyPI xacro package: arguments, `$(find pkg)`
through --package-path (a temporary ament prefix) or the ament index, xacro's errors as one line
naming the file. The upstream Oberon 7 xacro sources (uuv_manipulators, vendored in test/data)
expand to exactly the published expanded URDF (config/urdf/oberon7.urdf)."""
import io
import json
import os
from contextlib import redirect_stderr

import numpy as np
import pytest
import yaml
from test_urdf import PAPER_HYDRO

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.apps.cli import main
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.description.urdf_reader import read_urdf
from uwarm_manip.description.xacro_files import expand_xacro, parse_xacro_args

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UUV = os.path.join(ROOT, 'test', 'data', 'uuv')
STANDALONE = os.path.join(UUV, 'oberon7_description', 'robots', 'oberon7_standalone.xacro')
PUBLISHED = os.path.join(ROOT, 'config', 'urdf', 'oberon7.urdf')


def test_the_upstream_xacro_expands_to_the_published_urdf():
    expanded = read_urdf(STANDALONE, warn=pytest.fail, package_paths=[UUV])
    published = read_urdf(PUBLISHED, warn=pytest.fail)
    assert expanded.name == published.name == 'oberon7'
    assert list(expanded.joints) == list(published.joints)
    assert list(expanded.links) == list(published.links)
    for name, joint in expanded.joints.items():
        other = published.joints[name]
        assert (joint.type, joint.parent, joint.child, joint.effort, joint.lower, joint.upper) == (
            other.type, other.parent, other.child, other.effort, other.lower, other.upper), name
        np.testing.assert_allclose(joint.origin, other.origin, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(joint.axis, other.axis)
    for name, link in expanded.links.items():
        other = published.links[name]
        assert (link.inertial is None) == (other.inertial is None)
        if link.inertial is not None:
            assert link.inertial.mass == other.inertial.mass
            np.testing.assert_allclose(link.inertial.inertia, other.inertial.inertia, rtol=1e-15)
    assert 'AMENT_PREFIX_PATH' not in os.environ or UUV not in os.environ['AMENT_PREFIX_PATH']


ARM_XACRO = '''<?xml version="1.0"?>
<robot name="two" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="length" default="1.0"/>
  <xacro:property name="l" value="$(arg length)"/>
  <xacro:include filename="$(find two_description)/parts.xacro"/>
  <link name="base_link"/>
  <xacro:rod name="link1"/>
  <xacro:rod name="link2"/>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit effort="5000" velocity="1" lower="-3" upper="3"/></joint>
  <joint name="joint2" type="revolute"><origin xyz="${l} 0 0"/><parent link="link1"/>
    <child link="link2"/><axis xyz="0 0 1"/><limit effort="1500" velocity="1" lower="-3" upper="3"/>
  </joint>
</robot>
'''
PARTS_XACRO = '''<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="rod" params="name">
    <link name="${name}">
      <inertial><origin xyz="${l/2} 0 0"/><mass value="84.8230016469244"/>
        <inertia ixx="0.4241150082346222" ixy="0" ixz="0" iyy="7.068583470577035" iyz="0"
                 izz="7.068583470577035"/></inertial>
      <collision><origin xyz="${l/2} 0 0" rpy="0 ${pi/2} 0"/>
        <geometry><cylinder radius="0.1" length="${l}"/></geometry></collision>
    </link>
  </xacro:macro>
</robot>
'''


@pytest.fixture
def workspace(tmp_path):
    package = tmp_path / 'src' / 'two_description'
    package.mkdir(parents=True)
    (package / 'package.xml').write_text('<package format="3"><name>two_description</name>'
                                         '</package>')
    (package / 'parts.xacro').write_text(PARTS_XACRO)
    (package / 'two.xacro').write_text(ARM_XACRO)
    hydro = tmp_path / 'hydro.yaml'
    hydro.write_text(yaml.safe_dump(PAPER_HYDRO))
    return tmp_path, str(package / 'two.xacro'), str(hydro)


def test_arguments_and_find_through_a_package_path(workspace):
    folder, xacro, hydro = workspace
    arm = load_urdf_arm(xacro, hydro, tip_link='link2', package_paths=[str(folder / 'src')])
    longer = load_urdf_arm(xacro, hydro, tip_link='link2', xacro_args={'length': '1.5'},
                           package_paths=[str(folder / 'src' / 'two_description')])
    np.testing.assert_allclose(evaluate(arm, [0, 0], [0, 0]).ee_position, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(evaluate(longer, [0, 0], [0, 0]).ee_position, [1.5, 0, 0],
                               atol=1e-15)
    np.testing.assert_allclose(longer.joints[1].link.com, [0.75, 0, 0], atol=1e-15)


def test_find_through_the_ament_index(workspace, monkeypatch):
    folder, xacro, hydro = workspace
    prefix = folder / 'install'
    index = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / 'two_description').write_text('')
    os.symlink(folder / 'src' / 'two_description', prefix / 'share' / 'two_description')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(prefix))
    assert load_urdf_arm(xacro, hydro, tip_link='link2').dof == 2


def test_a_package_missing_from_a_sourced_workspace_is_named_once_with_the_hint(
        workspace, monkeypatch, tmp_path):
    # a sourced workspace (colcon test, or `source install/setup.bash`) whose index lacks it
    prefix = tmp_path / 'other_install'
    (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(prefix))
    _, xacro, _ = workspace
    with pytest.raises(DescriptionError) as error:
        expand_xacro(xacro)
    assert str(error.value) == (
        f"{xacro}: xacro: $(find two_description): no package two_description in the ament "
        f"index (searched ['{prefix}']) (give --package-path DIR, or source the workspace that "
        f"has it)")


@pytest.mark.parametrize('edit,message', [
    (None, None),
    (('${l} 0 0', '${missing} 0 0'), "name 'missing' is not defined"),
    (('</robot>', '</robt>'), 'xacro: mismatched tag'),
])
def test_xacro_errors_are_one_line_naming_the_file(workspace, edit, message):
    folder, xacro, _ = workspace
    paths = []
    if edit is not None:
        with open(xacro) as stream:
            text = stream.read()
        with open(xacro, 'w') as stream:
            stream.write(text.replace(*edit))
        paths = [str(folder / 'src')]
    with pytest.raises(DescriptionError) as error:
        expand_xacro(xacro, package_paths=paths)
    text = str(error.value)
    assert text.startswith(f'{xacro}: xacro: ') and '\n' not in text, text
    if edit is None:
        assert text.endswith('(give --package-path DIR, or source the workspace that has it)')
    else:
        assert message in text, text


def test_bad_options(workspace, tmp_path):
    with pytest.raises(DescriptionError, match=r"--xacro-arg 'length=2': expected NAME:=VALUE"):
        parse_xacro_args(['length=2'])
    with pytest.raises(DescriptionError, match=r'--package-path .*nowhere: not a folder'):
        expand_xacro(workspace[1], package_paths=[str(tmp_path / 'nowhere')])
    with pytest.raises(DescriptionError,
                       match=r'xacro arguments and package paths go with a \.xacro'):
        read_urdf(PUBLISHED, xacro_args={'a': '1'})


def run_cli(*argv):
    stderr = io.StringIO()
    with redirect_stderr(stderr):
        code = main(list(argv))
    return code, stderr.getvalue()


def test_cli_expands_xacro(workspace, capsys):
    folder, xacro, hydro = workspace
    code, err = run_cli('evaluate', '--urdf', xacro, '--hydro', hydro, '--tip-link', 'link2',
                        '--xacro-arg', 'length:=2', '--package-path', str(folder / 'src'),
                        '--q', '0,0', '--qd', '0,0', '--json')
    assert code == 0 and err == ''
    result = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(result['ee_position'], [2.0, 0.0, 0.0], rtol=0, atol=1e-15)
    code, err = run_cli('evaluate', '--urdf', xacro, '--hydro', hydro, '--q', '0,0', '--qd', '0,0')
    assert code == 2 and err.count('\n') == 1
    assert err.startswith(f"uwarm-manip evaluate: error: {xacro}: xacro: ")
    assert err.rstrip().endswith('(give --package-path DIR, or source the workspace that has it)')
    code, err = run_cli('evaluate', '--arm', 'config/arms/paper_2link.yaml', '--xacro-arg',
                        'a:=1', '--q', '0,0', '--qd', '0,0')
    assert code == 2 and 'error: --xacro-arg goes with --urdf' in err
