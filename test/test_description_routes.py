"""Hostile description files through every route (issue 25 items 6, 10, 11, 12): a key given
twice in YAML, implausible URDF numbers, hydro-from-urdf's translation of absurd or doubled
plugin blocks, and a URDF of many joints. Each is one error line naming the file and the place;
the URDF reader's loop check is linear (bench/bench_urdf_parse.py prints the figures)."""
import os
from pathlib import Path

import pytest

from uwarm_manip.apps.cli import main
from uwarm_manip.description import limits
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.description.errors import ArmFileError, UrdfError
from uwarm_manip.description.hydro_file import load_hydrodynamics
from uwarm_manip.description.hydro_from_urdf import hydro_from_urdf
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.description.urdf_reader import parse_urdf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER_URDF = os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf')
PAPER_HYDRO = os.path.join(ROOT, 'config', 'urdf', 'paper_2link_hydro.yaml')
PAPER_ARM = os.path.join(ROOT, 'config', 'arms', 'paper_2link.yaml')


# ---------------------------------------------------------------- item 10: duplicate YAML keys

def _with_a_second(path, key, value, tmp_path):
    """The YAML file `path` with a second `key: value` after the first line holding `key:`."""
    lines = Path(path).read_text().splitlines()
    index = next(i for i, line in enumerate(lines) if line.strip().startswith(f'{key}:'))
    indent = lines[index][:len(lines[index]) - len(lines[index].lstrip())]
    lines.insert(index + 1, f'{indent}{key}: {value}')
    out = tmp_path / os.path.basename(path)
    out.write_text('\n'.join(lines) + '\n')
    return str(out), index + 1, index + 2


def test_a_hydrodynamics_file_with_a_key_twice_is_refused_naming_both_lines(tmp_path):
    path, first, second = _with_a_second(PAPER_HYDRO, 'volume', 50, tmp_path)
    with pytest.raises(ArmFileError, match=rf"{path}: links\.link1: key 'volume' appears "
                                           rf"twice, on lines {first} and {second}"):
        load_hydrodynamics(path)


def test_an_arm_file_with_a_key_twice_is_refused_naming_both_lines(tmp_path, capsys):
    path, first, second = _with_a_second(PAPER_ARM, 'effort_limit', 1, tmp_path)
    with pytest.raises(ArmFileError, match=rf"key 'effort_limit' appears twice, on lines "
                                           rf"{first} and {second}"):
        load_arm(path)
    assert main(['evaluate', '--arm', path, '--q', '0,0', '--qd', '0,0']) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_the_same_key_in_two_mappings_is_fine(tmp_path):
    path = tmp_path / 'hydro.yaml'
    text = Path(PAPER_HYDRO).read_text()
    path.write_text(text)
    assert load_hydrodynamics(str(path)).links     # link1 and link2 both hold `volume`


# ---------------------------------------------------------------- item 11: one set of limits

def _urdf_with(old, new):
    text = Path(PAPER_URDF).read_text()
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize('old, new, where', [
    ('<mass value="84.8230016469244"/>', '<mass value="1e300"/>', r'inertial/mass/@value'),
    ('<mass value="84.8230016469244"/>', '<mass value="20000"/>', r'inertial/mass/@value'),
    ('<origin xyz="0.5 0 0" rpy="0 1.570796326794897 0"/>',
     '<origin xyz="0.5 0 0" rpy="1e300 0 0"/>', r'collision\[1\]/origin/@rpy'),
    ('<origin xyz="1 0 0" rpy="0 0 0"/>', '<origin xyz="1e5 0 0" rpy="0 0 0"/>',
     r"joint\[@name='joint2'\]/origin/@xyz"),
    ('ixx="0.4241150082346222"', 'ixx="1e200"', r'inertia/@ixx'),
    ('<cylinder radius="0.1" length="1"/>', '<cylinder radius="1e-300" length="1"/>',
     r'cylinder/@radius'),
    ('<limit effort="5000"', '<limit effort="1e300"', r"joint\[@name='joint1'\]/limit/@effort"),
])
def test_urdf_numbers_meet_the_limits_of_every_description(old, new, where):
    with pytest.raises(UrdfError, match=rf'{where}: .* is outside the plausible range'):
        parse_urdf(_urdf_with(old, new), 'arm.urdf')


def test_the_urdf_mass_limit_is_the_dh_file_limit():
    mass = limits.QUANTITIES['mass'].largest
    parse_urdf(_urdf_with('<mass value="84.8230016469244"/>', f'<mass value="{mass:g}"/>'))
    with pytest.raises(UrdfError, match='outside the plausible range 0 to 10000 kg'):
        parse_urdf(_urdf_with('<mass value="84.8230016469244"/>',
                              f'<mass value="{mass * 1.0001:g}"/>'))


# ---------------------------------------------------------------- item 12: hydro-from-urdf

def _plugin_urdf(tmp_path, links_xml):
    text = Path(PAPER_URDF).read_text().replace('</robot>', f'''
  <gazebo><plugin name="uuv" filename="libuuv_underwater_object_ros_plugin.so">
    <fluid_density>1028</fluid_density>{links_xml}
  </plugin></gazebo>
</robot>''')
    path = tmp_path / 'arm.urdf'
    path.write_text(text)
    return str(path)


def _cylinder_block(link='link1', radius='0.1', length='1.0', extra=''):
    return f'''
    <link name="{link}"><volume>0.03</volume>{extra}
      <hydrodynamic_model><type>cylinder</type><axis>i</axis><radius>{radius}</radius>
        <length>{length}</length></hydrodynamic_model></link>'''


@pytest.mark.parametrize('radius', ['1e-300', '1e300'])
def test_an_absurd_model_radius_is_one_line_and_no_file(tmp_path, capsys, radius):
    path = _plugin_urdf(tmp_path, _cylinder_block(radius=radius))
    out = tmp_path / 'hydro.yaml'
    assert main(['hydro-from-urdf', path, '-o', str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'radius' in err[0] and 'plausible range' in err[0], err
    assert not out.exists()


def test_two_plugin_blocks_for_one_link_are_refused(tmp_path):
    path = _plugin_urdf(tmp_path, _cylinder_block() + _cylinder_block(radius='0.2'))
    with pytest.raises(UrdfError, match=r"a second plugin block for link 'link1'"):
        hydro_from_urdf(path)


def test_a_value_given_twice_in_one_block_is_refused(tmp_path):
    path = _plugin_urdf(tmp_path, _cylinder_block(extra='<volume>0.5</volume>'))
    with pytest.raises(UrdfError, match=r"link\[@name='link1'\]/volume: given 2 times"):
        hydro_from_urdf(path)


def test_a_plausible_block_still_translates_and_loads(tmp_path):
    path = _plugin_urdf(tmp_path, _cylinder_block() + _cylinder_block('link2'))
    hydro = tmp_path / 'hydro.yaml'
    hydro.write_text(hydro_from_urdf(path, warn=lambda line: None))
    assert load_urdf_arm(path, str(hydro), warn=lambda line: None).dof == 2


# ---------------------------------------------------------------- item 6: size and joints

def _chain(joints, loop_at=None):
    links = ''.join(f'<link name="l{i}"/>' for i in range(joints + 1))
    body = ''.join(
        f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
        for i in range(joints))
    if loop_at is not None:         # l0 becomes the child of a later link: a loop
        body += (f'<joint name="back" type="fixed"><parent link="l{loop_at}"/>'
                 f'<child link="l0"/></joint>')
    return f'<robot name="chain">{links}{body}</robot>'


def test_a_description_of_10000_joints_is_refused_in_one_line():
    with pytest.raises(UrdfError, match=r'/robot: has 10001 <link> elements, more than the '
                                        r'2000 accepted'):
        parse_urdf(_chain(10000), '/robot_description')


def test_a_description_larger_than_a_urdf_file_is_refused():
    text = '<robot name="x">' + ' ' * limits.URDF_FILE.limit + '</robot>'
    with pytest.raises(UrdfError, match=r'<string>: the description is \d+ bytes, more than the '
                                        r'16 MiB accepted'):
        parse_urdf(text)


@pytest.mark.parametrize('loop_at', [1, 700, 1999])
def test_loops_are_found_wherever_they_close(loop_at):
    with pytest.raises(UrdfError, match='the joints form a loop through link'):
        parse_urdf(_chain(1999, loop_at))


def test_the_longest_chain_accepted_reads():
    robot = parse_urdf(_chain(limits.URDF_ELEMENTS.limit - 1))
    assert len(robot.joints) == limits.URDF_ELEMENTS.limit - 1
    assert robot.roots == ['l0']
