"""What the type annotations of description/ and files/ brought out, checked at run time:

- `Arm.with_locked` on an arm built without a `refold` (by hand, `dataclasses.replace` of a D-H
  arm) called None when a locked value changed (TypeError); it says what is wrong instead;
- the `Literal` types that name choices (task axes, joint types, URDF joint types, geometries,
  quantities, joint friction sources) list exactly the values of the tables the loaders check
  against, so that neither can gain a value the other lacks (mypy checks one direction only);
- os.path -> pathlib kept os.path.abspath's meaning (normalised, links not followed) for the
  output paths, with os.path itself as the oracle.
"""
import os
from dataclasses import replace
from typing import get_args

import pytest

from uwarm_manip.description import arm as arm_module
from uwarm_manip.description import arm_file, hydro_file, limits, urdf_reader
from uwarm_manip.description.arm import LockedJoint
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.atomic import AtomicOutputs, remove_stale
from uwarm_manip.files.paths import absolute, package_file


def test_with_locked_without_refold_says_why():
    arm = load_arm(package_file('config/arms/paper_2link.yaml'))
    assert arm.refold is None
    held = replace(arm, locked=(LockedJoint('finger', 'finger', 0.0, -1.0, 1.0),))
    assert held.with_locked({'finger': 0.0}) is held          # unchanged: no fold needed
    with pytest.raises(ValueError, match=f'arm {arm.name}: its locked joints cannot be moved'):
        held.with_locked({'finger': 0.5})
    with pytest.raises(ValueError, match='outside its limits'):   # checked before, as ever
        held.with_locked({'finger': 2.0})


@pytest.mark.parametrize('literal, table', [
    (arm_module.TaskAxis, arm_module.TASK_AXES),
    (arm_module.JointType, arm_module.JOINT_TYPES),
    (arm_file.JointProperty, arm_file.JOINT_PROPERTIES),
    (hydro_file.JointFriction, hydro_file.JOINT_FRICTION),
    (limits.QuantityName, tuple(limits.QUANTITIES)),
    (urdf_reader.UrdfJointType, urdf_reader.JOINT_TYPES),
    (urdf_reader.GeometryKind, tuple(urdf_reader.GEOMETRIES)),
])
def test_choice_types_match_their_tables(literal, table):
    assert sorted(get_args(literal)) == sorted(table)
    assert len(set(table)) == len(table)


def test_moving_maps_urdf_types_to_joint_types():
    assert set(urdf_reader.MOVING) <= set(urdf_reader.JOINT_TYPES)
    assert set(urdf_reader.MOVING.values()) == set(arm_module.JOINT_TYPES)


def test_absolute_is_abspath(tmp_path, monkeypatch):
    (tmp_path / 'real').mkdir()
    (tmp_path / 'link').symlink_to(tmp_path / 'real')
    monkeypatch.chdir(tmp_path / 'link')
    for path in ('out.csv', 'missing/../out.csv', './a//b/', '../x', '.', str(tmp_path / 'link'),
                 str(tmp_path / 'link' / '..' / 'out'), '/', '//net/share'):
        assert str(absolute(path)) == os.path.abspath(path), path
    through_link = tmp_path / 'link' / 'out'
    assert absolute(through_link) == through_link != through_link.resolve()   # not followed


def test_outputs_through_a_folder_that_does_not_exist(tmp_path, monkeypatch):
    """`missing/../out.csv` is `out.csv`, as os.path.abspath reads it (a Path joined as given
    would need `missing` to exist); names are strings, as before."""
    monkeypatch.chdir(tmp_path)
    with AtomicOutputs() as out:
        temporary = out.add('missing/../out.csv')
        scratch = out.scratch('missing/../work')
        assert isinstance(temporary, str) and isinstance(scratch, str)
        assert temporary == os.path.join(str(tmp_path), f'.out.csv.part-{os.getpid()}')
        assert scratch == os.path.join(str(tmp_path), f'.work.scratch-{os.getpid()}')
        with open(temporary, 'w') as stream:
            stream.write('done\n')
        os.mkdir(scratch)
    assert (tmp_path / 'out.csv').read_text() == 'done\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['out.csv']


def test_remove_stale_gives_strings(tmp_path):
    stale = tmp_path / '.out.csv.part-999999999'       # no such process
    stale.write_text('half')
    removed = remove_stale(tmp_path / 'out.csv')
    assert removed == [str(stale)] and not stale.exists()


def test_user_path_checks_answer_as_os_path_does(tmp_path):
    """files.paths.exists/is_dir/is_file never raise for a user's path, and keep a trailing
    slash meaningful (pathlib on 3.11 raises ENAMETOOLONG, and finds a file at 'file/')."""
    from uwarm_manip.files import paths
    regular = tmp_path / 'arm.yaml'
    regular.write_text('x')
    long_name = 'x' * 5000
    cases = [str(regular), f'{regular}/', str(tmp_path), f'{tmp_path}/', long_name,
             str(tmp_path / 'missing')]
    for case in cases:
        assert paths.exists(case) == os.path.exists(case), case
        assert paths.is_dir(case) == os.path.isdir(case), case
        assert paths.is_file(case) == os.path.isfile(case), case
    assert not paths.is_file(f'{regular}/') and not paths.exists(long_name)
