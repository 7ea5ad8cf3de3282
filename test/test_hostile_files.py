"""Hostile arm, hydrodynamics and URDF files: each ends as one DescriptionError line naming the
file, the key path and the problem, of bounded length, fast and with bounded memory — through
`load_arm`, `load_hydrodynamics`, `read_urdf`, the command line (exit 2) and the node's route.

Generated files live in tmp_path. Memory is measured with tracemalloc (Python allocations: the
parsed nodes and built values); time bounds are generous for a shared VM.
"""
import copy
import glob
import math
import os
import re
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml

from uwarm_manip.apps.cli import main
from uwarm_manip.description import file_reader, limits
from uwarm_manip.description.arm_file import arm_from_dict, load_arm
from uwarm_manip.description.errors import DescriptionError
from uwarm_manip.description.hydro_file import load_hydrodynamics
from uwarm_manip.description.urdf import load_urdf_arm, read_urdf
from uwarm_manip.model.evaluation import evaluate

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = os.path.join(ROOT, 'config', 'arms', 'paper_2link.yaml')
PAPER_URDF = os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf')
PAPER_HYDRO = os.path.join(ROOT, 'config', 'urdf', 'paper_2link_hydro.yaml')
MESSAGE_LENGTH = 400          # every message below is one line shorter than this


def _document():
    """A valid arm document exercising every key: a revolute joint with the cylinder shorthand
    and a prismatic one with explicit properties."""
    return {
        'arm': {'name': 'hostile', 'base_frame': 'base_link', 'gravity': [0.0, 0.0, -9.81],
                'tool': [0.1, 0.0, 0.0]},
        'fluid': {'density': 1000.0, 'current': [0.0, 0.0, 0.0]},
        'joints': [
            {'name': 'shoulder', 'type': 'revolute', 'dh': {'a': 1.0, 'alpha': 0.0},
             'effort_limit': 100.0,
             'link': {'cylinder': {'radius': 0.1, 'specific_gravity': 2.7, 'cd': 1.1,
                                   'inertia': 'thin_rod'},
                      'added_mass': {'strip': {'ca': 1.0}}}},
            {'name': 'slide', 'type': 'prismatic', 'dh': {'a': 0.2, 'alpha': 'pi/2'},
             'effort_limit': 50.0,
             'link': {'mass': 2.0, 'com': [0.0, 0.0, -0.1],
                      'inertia': [0.02, 0.0, 0.0, 0.02, 0.0, 0.01], 'volume': 1.0e-3,
                      'cylinders': [{'from': [0.0, 0.0, -0.2], 'to': [0.0, 0.0, 0.0],
                                     'radius': 0.04, 'cd': 1.0}],
                      'added_mass': {'ratio': 0.1}}}]}


def _write(tmp_path, content, name='arm.yaml'):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content if isinstance(content, str) else yaml.safe_dump(content),
                        encoding='utf-8')
    return str(path)


def _one_line_error(load, path, *args):
    """The DescriptionError message of load(path, *args), checked to be one bounded line that
    names the file."""
    with pytest.raises(DescriptionError) as info:
        load(path, *args)
    message = str(info.value)
    assert '\n' not in message and len(message) < MESSAGE_LENGTH, message
    assert message.startswith(f'{path}: '), message
    return message[len(path) + 2:]


def _set(document, keys, value):
    node = document
    for key in keys[:-1]:
        node = node[key]
    node[keys[-1]] = value
    return document


# ------------------------------------------------------------------ YAML alias ("billion laughs")

def _bomb(levels=9):
    """A flow list whose item k (k >= 1) is a list of 9 aliases of item k - 1: the last one
    stands for 9**levels strings."""
    items = ['&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]']
    items += [f'&l{k} [' + ', '.join([f'*l{k - 1}'] * 9) + ']' for k in range(1, levels)]
    return '[' + ', '.join(items) + ']'


BOMB_SITES = {          # key path -> line of the valid document that carries the bomb
    'arm.base_frame': ('  base_frame: base_link', '  base_frame: {}'),
    'joints[0].type': ('  type: revolute', '  type: {}'),
    'joints[0].name': ('- name: shoulder', '- name: {}'),
}


def _measured(call):
    """(result or exception, seconds, peak traced MB) of call()."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        outcome = call()
    except Exception as exc:        # returned for the caller's assertions
        outcome = exc
    seconds = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return outcome, seconds, peak


@pytest.mark.parametrize('site', BOMB_SITES)
def test_alias_bomb_is_refused_fast_with_bounded_memory(tmp_path, site):
    text = yaml.safe_dump(_document(), default_flow_style=False, sort_keys=False)
    line, replacement = BOMB_SITES[site]
    assert line in text.splitlines()
    path = _write(tmp_path, text.replace(line, replacement.format(_bomb()), 1))
    outcome, seconds, peak = _measured(lambda: load_arm(path))
    assert isinstance(outcome, DescriptionError), outcome
    message = str(outcome)
    assert '\n' not in message and len(message) < MESSAGE_LENGTH, message
    # item 5 is the first above the bound: 1 + 9 * (1 + 9 * ...) = 597871 values
    assert message == (f'{path}: {site}[5]: holds 597871 values (YAML aliases expanded), more '
                       f'than the 200000 values accepted')
    assert seconds < 5.0 and peak < 50.0, (seconds, peak)


def test_alias_bomb_in_a_hydrodynamics_file(tmp_path):
    text = Path(PAPER_HYDRO).read_text(encoding='utf-8')
    assert '  name: paper_2link\n' in text          # the bomb replaces the arm's name
    path = _write(tmp_path, text.replace('  name: paper_2link\n', f'  name: {_bomb()}\n', 1),
                  'hydro.yaml')
    assert _one_line_error(load_hydrodynamics, path) == (
        'arm.name[5]: holds 597871 values (YAML aliases expanded), more than the 200000 values '
        'accepted')


def test_recursive_alias_is_refused(tmp_path):
    text = yaml.safe_dump(_document(), sort_keys=False).replace(
        'base_frame: base_link', 'base_frame: &me [*me]', 1)
    assert _one_line_error(load_arm, _write(tmp_path, text)) == \
        'arm.base_frame[0]: contains itself (a recursive YAML alias)'


def test_aliases_as_pyyaml_writes_them_load(tmp_path):
    """yaml.safe_dump writes an anchor and aliases for a list used twice (here a zero row of an
    added-mass matrix): such files are fine and load to the same arm."""
    document = _document()
    zero = [0.0] * 6
    matrix = [zero, zero, zero, [0.0, 0.0, 0.0, 0.1, 0.0, 0.0], [0.0] * 4 + [0.1, 0.0],
              [0.0] * 5 + [0.1]]
    document['joints'][1]['link']['added_mass'] = {'matrix': matrix}
    text = yaml.safe_dump(document)
    assert '&id' in text and '*id' in text
    arm = load_arm(_write(tmp_path, text))
    np.testing.assert_array_equal(arm.joints[1].link.added_mass, matrix)


# ---------------------------------------------------------------------- numbers and expressions

def test_400_digit_integer(tmp_path):
    path = _write(tmp_path, _set(_document(), ['joints', 0, 'effort_limit'], 10 ** 399))
    assert _one_line_error(load_arm, path) == \
        'joints[0].effort_limit: must be finite, got an integer of about 400 digits'


def test_integer_beyond_pythons_digit_limit_is_a_too_long_value(tmp_path):
    """5000 digits: more than int() converts from text (4300) and than a YAML value may hold."""
    text = yaml.safe_dump(_document()).replace('effort_limit: 100.0',
                                               'effort_limit: ' + '9' * 5000)
    assert _one_line_error(load_arm, _write(tmp_path, text)) == (
        'joints[0].effort_limit: a value of 5000 characters, more than the 1000 characters '
        'accepted')


@pytest.mark.parametrize('expression, problem', [
    ('+'.join(['1'] * 20000), 'a value of 39999 characters, more than the 1000 characters '
                              'accepted'),
    ('-' * 20000 + '1', 'a value of 20001 characters, more than the 1000 characters accepted'),
    ('+'.join(['1'] * 150), "must be a number or an expression of numbers and pi, got "
                            "'1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+'... "
                            "(299 characters) (longer than 200 characters)"),
    ('-' * 150 + '1', "must be a number or an expression of numbers and pi, got "
                      "'------------------------------------------------------------'... "
                      "(151 characters) (more than 20 operations deep)"),
    ('9' * 180 + '**9', "must be a number or an expression of numbers and pi, got '" + '9' * 60
                        + "'... (183 characters) (not an arithmetic expression)"),
    ('1/0', "must be a number or an expression of numbers and pi, got '1/0' (division by "
            "zero)"),
    ('1e308*10', 'must be finite, got inf'),
    ('__import__("os")', "must be a number or an expression of numbers and pi, got "
                         "'__import__(\"os\")' (not an arithmetic expression)"),
])
def test_hostile_expressions(tmp_path, expression, problem):
    path = _write(tmp_path, _set(_document(), ['joints', 0, 'effort_limit'], expression))
    assert _one_line_error(load_arm, path) == f'joints[0].effort_limit: {problem}'


@pytest.mark.parametrize('expression', ['+'.join(['0.05'] * 20), '(' * 99 + '1' + ')' * 99])
def test_expressions_at_the_bounds_are_accepted(tmp_path, expression):
    """A sum of 20 terms (19 operations deep); 99 parentheses (no operation) in 199
    characters."""
    path = _write(tmp_path, _set(_document(), ['joints', 0, 'dh', 'a'], expression))
    arm = load_arm(path)
    assert arm.joints[0].link.cylinders[0].start[0] == pytest.approx(-1.0, abs=1e-12)


@pytest.mark.parametrize('depth, problem', [
    (30, 'joints[0].effort_limit' + '[0]' * 17 + ': nested deeper than 20 levels'),
    (5000, 'not valid YAML: while increasing flow level; exceeded maximum nesting depth (line '),
])
def test_deeply_nested_lists(tmp_path, depth, problem):
    text = yaml.safe_dump(_document()).replace(
        'effort_limit: 100.0', 'effort_limit: ' + '[' * depth + ']' * depth)
    assert _one_line_error(load_arm, _write(tmp_path, text)).startswith(problem)


def test_pure_python_parser_gives_the_same_errors(tmp_path, monkeypatch):
    """Without libyaml: the same alias check, and its recursion on deep nesting is caught."""
    monkeypatch.setattr(file_reader, '_LOADER', yaml.SafeLoader)
    text = yaml.safe_dump(_document(), sort_keys=False)
    path = _write(tmp_path, text.replace('base_frame: base_link', f'base_frame: {_bomb()}'))
    assert _one_line_error(load_arm, path).startswith('arm.base_frame[5]: holds 597871 values')
    deep = text.replace('effort_limit: 100.0', 'effort_limit: ' + '[' * 5000 + ']' * 5000)
    assert _one_line_error(load_arm, _write(tmp_path, deep, 'deep.yaml')) == \
        'not valid YAML: nested deeper than 20 levels'
    assert load_arm(_write(tmp_path, text, 'fine.yaml')).dof == 2


# ------------------------------------------------------------------------ physically absurd

J0, J1 = ['joints', 0], ['joints', 1]
ABSURD = [
    # (key path, value, error after 'key.path: ')
    (J0 + ['link', 'cylinder', 'radius'], 1e300,
     '1e+300 m is outside the plausible range 1e-06 to 100 m'),
    (J0 + ['link', 'cylinder', 'radius'], 30.0,
     "the rod's mass (density x pi r^2 x length), 7.63407e+06 kg is outside the plausible range "
     "1e-06 to 10000 kg", 'joints[0].link.cylinder'),
    (J0 + ['link', 'cylinder', 'specific_gravity'], 1e300,
     '1e+300 is outside the plausible range 0.001 to 25'),
    (J1 + ['link', 'mass'], 1e300, '1e+300 kg is outside the plausible range 1e-06 to 10000 kg'),
    (J1 + ['link', 'mass'], 1e-300, '1e-300 kg is outside the plausible range 1e-06 to 10000 kg'),
    (J0 + ['effort_limit'], 1e300,
     '1e+300 N m or N is outside the plausible range 0.001 to 1e+06 N m or N'),
    (J0 + ['dh', 'a'], 1e300, '1e+300 m is outside the plausible range -100 to 100 m'),
    (J1 + ['dh', 'd'], -1e300, '-1e+300 m is outside the plausible range -100 to 100 m'),
    (J1 + ['dh', 'alpha'], 90, '90 rad is outside the plausible range -12.5664 to 12.5664 rad'),
    (J1 + ['link', 'com'], [0.0, 1e300, 0.0],
     '1e+300 m is outside the plausible range -100 to 100 m', 'joints[1].link.com[1]'),
    (J1 + ['link', 'volume'], 1e300,
     '1e+300 m^3 is outside the plausible range 0 to 100 m^3'),
    (J1 + ['link', 'inertia'], [1e300, 0.0, 0.0, 1e300, 0.0, 1e300],
     '1e+300 kg m^2 is outside the plausible range -1e+08 to 1e+08 kg m^2',
     'joints[1].link.inertia[0]'),
    (J1 + ['link', 'inertia'], [1e-300, 0.0, 0.0, 1e-300, 0.0, 1e-300],
     'the smallest principal moment, 1e-300 kg m^2 is outside the plausible range 1e-12 to '
     '1e+08 kg m^2'),
    (J1 + ['link', 'added_mass'], {'matrix': (1e300 * np.eye(6)).tolist()},
     '1e+300 kg, kg m, kg m^2 is outside the plausible range -1e+08 to 1e+08 kg, kg m, kg m^2',
     'joints[1].link.added_mass.matrix[0][0]'),
    (J1 + ['link', 'added_mass'], {'ratio': 1e300},
     '1e+300 is outside the plausible range 0 to 100', 'joints[1].link.added_mass.ratio'),
    (J0 + ['link', 'added_mass'], {'strip': {'ca': 1e300}},
     '1e+300 is outside the plausible range 0 to 10', 'joints[0].link.added_mass.strip.ca'),
    (J1 + ['link', 'cylinders', 0, 'cd'], 1e300,
     '1e+300 is outside the plausible range 0 to 10'),
    (['fluid', 'density'], 1e300,
     '1e+300 kg/m^3 is outside the plausible range 0 to 2000 kg/m^3'),
    (['fluid', 'current'], [1e300, 0.0, 0.0],
     '1e+300 m/s is outside the plausible range -20 to 20 m/s', 'fluid.current[0]'),
    (['arm', 'gravity'], [0.0, 0.0, -1e300],
     '-1e+300 m/s^2 is outside the plausible range -100 to 100 m/s^2', 'arm.gravity[2]'),
    (['arm', 'tool'], [1e300, 0.0, 0.0],
     '1e+300 m is outside the plausible range -100 to 100 m', 'arm.tool[0]'),
    (J0 + ['armature'], 1e300,
     '1e+300 kg m^2 or kg is outside the plausible range 0 to 10000 kg m^2 or kg'),
    (J0 + ['damping'], 1e300,
     '1e+300 N m s/rad or N s/m is outside the plausible range 0 to 1e+08 N m s/rad or N s/m'),
    (J1 + ['friction'], 1e300,
     '1e+300 N m or N is outside the plausible range 0 to 1e+06 N m or N'),
]


def _key_path(keys):
    text = ''
    for key in keys:
        text += f'[{key}]' if isinstance(key, int) else (f'.{key}' if text else key)
    return text


@pytest.mark.parametrize('case', ABSURD, ids=[f'{_key_path(c[0])}={c[1]!r:.12}' for c in ABSURD])
def test_physically_absurd_values_are_refused_at_load(tmp_path, case):
    keys, value, problem = case[:3]
    where = case[3] if len(case) > 3 else _key_path(keys)
    path = _write(tmp_path, _set(_document(), keys, value))
    message = _one_line_error(load_arm, path)
    assert message.startswith(f'{where}: {problem} ('), message


@pytest.mark.parametrize('keys, value, where, problem', [
    (['links', 'link1', 'volume'], 1e300, 'links.link1.volume',
     '1e+300 m^3 is outside the plausible range 0 to 100 m^3'),
    (['links', 'link1', 'cob'], [1e300, 0, 0], 'links.link1.cob[0]',
     '1e+300 m is outside the plausible range -100 to 100 m'),
    (['links', 'link2', 'cd'], 1e300, 'links.link2.cd',
     '1e+300 is outside the plausible range 0 to 10'),
    (['links', 'link1', 'cd'], None, 'links.link1.cylinders[0].radius',
     '1e+300 m is outside the plausible range 1e-06 to 100 m'),
    (['fluid', 'current'], [0, 1e300, 0], 'fluid.current[1]',
     '1e+300 m/s is outside the plausible range -20 to 20 m/s'),
])
def test_absurd_values_in_a_hydrodynamics_file(tmp_path, keys, value, where, problem):
    document = yaml.safe_load(Path(PAPER_HYDRO).read_text(encoding='utf-8'))
    if value is None:             # replace cd by a cylinder of absurd radius
        entry = document['links']['link1']
        del entry['cd']
        entry['cylinders'] = [{'from': [0, 0, 0], 'to': [1, 0, 0], 'radius': 1e300, 'cd': 1.0}]
    else:
        node = document
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    message = _one_line_error(load_hydrodynamics, _write(tmp_path, document, 'hydro.yaml'))
    assert message.startswith(f'{where}: {problem} ('), message


def test_every_value_at_its_bounds_evaluates_to_finite_numbers():
    """The limits and the model agree: arms whose every number sits at a bound of its range
    (mixed at random, revolute and prismatic joints, up to the 100-joint bound) load and give
    finite M, C, D, G, bias, J and ellipsoids in water and air, at rest and moving."""
    Q = limits.QUANTITIES
    corners = {name: (Q[quantity].smallest, Q[quantity].largest) for name, quantity in (
        ('length', 'length'), ('mass', 'mass'), ('inertia', 'inertia'), ('effort', 'effort'),
        ('gravity', 'gravity'), ('current', 'current'), ('density', 'fluid_density'),
        ('volume', 'volume'), ('cd', 'drag_coefficient'), ('ratio', 'added_mass_ratio'),
        ('angle', 'angle'))}
    rng = np.random.default_rng(7)
    for n, trials in ((1, 30), (7, 30), (limits.JOINTS.limit, 3)):
        for _ in range(trials):
            v = {name: pair[rng.integers(2)] for name, pair in corners.items()}
            length = v['length']
            link = {'mass': v['mass'], 'com': [length, -length, length],
                    'inertia': [v['inertia'], 0, 0, v['inertia'], 0, v['inertia']],
                    'volume': v['volume'], 'cob': [-length, length, -length],
                    'cylinders': [{'from': [-length] * 3, 'to': [length] * 3,
                                   'radius': length, 'cd': v['cd']}],
                    'added_mass': {'ratio': v['ratio']}}
            joints = [{'name': f'j{i}', 'type': ('revolute', 'prismatic')[i % 2],
                       'dh': {'a': length, 'd': length, 'alpha': v['angle'],
                              'theta': -v['angle']},
                       'effort_limit': v['effort'], 'link': link} for i in range(n)]
            arm = arm_from_dict({'arm': {'name': 'bounds', 'tool': [length] * 3,
                                         'gravity': [v['gravity'], -v['gravity'], v['gravity']]},
                                 'fluid': {'density': v['density'],
                                           'current': [v['current']] * 3},
                                 'joints': joints})
            for speed in (0.0, 10.0):
                result = evaluate(arm, rng.uniform(-3, 3, n), speed * rng.uniform(-1, 1, n))
                values = [result.J, result.Jdot_qd, result.ee_position]
                for medium in result.media.values():
                    values += [medium.M, medium.C, medium.D, medium.G, medium.bias]
                    for kind in (medium.inertia_only, medium.scaled, medium.shifted):
                        values += [kind.measure, kind.semi_axes, kind.center]
                assert all(np.all(np.isfinite(x)) for x in values), (n, v, speed)


# ----------------------------------------------------------------------------- sizes and names

def test_6_mb_arm_file_is_refused_at_once(tmp_path):
    text = yaml.safe_dump(_document()) + '# padding\n' * 630_000
    path = _write(tmp_path, text)
    size = os.path.getsize(path)
    assert size > 6e6
    outcome, seconds, peak = _measured(lambda: load_arm(path))
    assert str(outcome) == (f'{path}: file too large ({size} bytes): the size of an arm or '
                            f'hydrodynamics file (YAML) is at most 1 MiB (the bundled arm files '
                            f'are 2-5 KB; the largest arm the other bounds allow (16 joints of '
                            f'100 cylinders) is about 160 KB)')
    assert seconds < 1.0 and peak < 5.0, (seconds, peak)


def _largest_arm():
    """The largest arm the bounds accept: 16 joints of 100 drag cylinders each."""
    document = _document()
    joint = document['joints'][1]
    joint['link']['cylinders'] = [{'from': [0.0, 0.001 * k, -0.2], 'to': [0.0, 0.001 * k, 0.0],
                                   'radius': 0.04, 'cd': 1.0}
                                  for k in range(limits.CYLINDERS.limit)]
    document['joints'] = [dict(copy.deepcopy(joint), name=f'joint_{i}')
                          for i in range(limits.JOINTS.limit)]
    return yaml.safe_dump(document, default_flow_style=None, width=200)


_LOAD_AND_MEASURE = """
import sys, time
from uwarm_manip.description.arm_file import load_arm

def high_water_mb():        # peak RSS of this process (VmHWM restarts at exec, ru_maxrss does not)
    with open('/proc/self/status') as status:
        return next(int(l.split()[1]) for l in status if l.startswith('VmHWM:')) / 1024

before, start = high_water_mb(), time.perf_counter()
arm = load_arm(sys.argv[1])
print(time.perf_counter() - start, high_water_mb() - before, arm.dof,
      len(arm.joints[-1].link.cylinders))
"""


@pytest.mark.skipif(not os.path.exists('/proc/self/status'), reason='needs Linux /proc')
def test_the_largest_accepted_arm_file_loads_in_bounded_time_and_memory(tmp_path):
    """The most joints and cylinders at once (~160 KB of YAML, ~25 000 values), loaded in a
    fresh process."""
    text = _largest_arm()
    path = _write(tmp_path, text)
    assert len(text) <= limits.YAML_FILE.limit
    process = subprocess.run([sys.executable, '-c', _LOAD_AND_MEASURE, path], cwd=ROOT,
                             capture_output=True, text=True, timeout=120)
    assert process.returncode == 0, process.stderr
    seconds, megabytes, dof, cylinders = process.stdout.split()
    assert (int(dof), int(cylinders)) == (limits.JOINTS.limit, limits.CYLINDERS.limit)
    assert float(seconds) < 10.0 and float(megabytes) < 300.0, process.stdout


def test_documents_beyond_the_value_and_list_bounds(tmp_path):
    text = yaml.safe_dump(_document()) + 'extra: [' + '0,' * 210_000 + ']\n'
    assert _one_line_error(load_arm, _write(tmp_path, text)) == (
        'extra: holds 210001 values (YAML aliases expanded), more than the 200000 values '
        'accepted')
    document = _document()
    document['joints'] = [dict(document['joints'][1], name=f'j{i}') for i in range(17)]
    assert _one_line_error(load_arm, _write(tmp_path, document)) == (
        'joints: has 17 items, more than the 16 joints accepted (serial manipulators have '
        '4-7; the compiled core holds up to 16 (its kMaxDof))')
    document = _document()
    document['joints'][1]['link']['cylinders'] *= 101
    assert _one_line_error(load_arm, _write(tmp_path, document)).startswith(
        'joints[1].link.cylinders: has 101 items, more than the 100 cylinders accepted')


def test_long_names_and_keys_are_cut_in_messages(tmp_path):
    name = 'n' * 300
    path = _write(tmp_path, _set(_document(), ['arm', 'name'], name))
    assert _one_line_error(load_arm, path) == \
        f"arm.name: must be at most 256 characters, got '{'n' * 60}'... (300 characters)"
    document = _document()
    document['arm'].update({f'{"k" * 990}{i:03d}': 0 for i in range(700)})
    message = _one_line_error(load_arm, _write(tmp_path, document))
    assert message == (f"arm: unknown key(s) '{'k' * 60}'... (993 characters) and 699 more "
                       f"(allowed: base_frame, gravity, name, task_space, tool)")
    document = _document()
    document['arm'].update({f'colour{i}': 0 for i in range(100)})
    assert _one_line_error(load_arm, _write(tmp_path, document)) == (
        'arm: unknown key(s) colour0, colour1, colour10, colour11, colour12, colour13, colour14, '
        'colour15, colour16, colour17, colour18, colour19 and 88 more (allowed: base_frame, '
        'gravity, name, task_space, tool)')
    hydro = yaml.safe_load(Path(PAPER_HYDRO).read_text(encoding='utf-8'))
    hydro['links'][name] = {'volume': 0.0}
    assert _one_line_error(load_hydrodynamics, _write(tmp_path, hydro, 'hydro.yaml')) == \
        f"links: must be at most 256 characters, got '{'n' * 60}'... (300 characters)"


def test_value_kinds_are_described_not_rendered(tmp_path):
    document = _set(_document(), ['joints', 0, 'type'], list(range(50_000)))
    assert _one_line_error(load_arm, _write(tmp_path, document)) == \
        'joints[0].type: must be a non-empty string, got a list of 50000 item(s)'
    document = _set(_document(), ['joints', 0, 'type'], 'x' * 900)
    assert _one_line_error(load_arm, _write(tmp_path, document)) == \
        f"joints[0].type: must be at most 256 characters, got '{'x' * 60}'... (900 characters)"


# ------------------------------------------------------------------------ encodings and files

def test_non_utf8_files_name_the_file(tmp_path):
    text = yaml.safe_dump(_document()).replace('hostile', 'hostil\u00e9')
    path = _write(tmp_path, text.encode('latin-1'))
    line = next(k for k, t in enumerate(text.splitlines(), 1) if 'hostil' in t)
    assert _one_line_error(load_arm, path) == \
        f'not UTF-8 text: byte 0xe9 on line {line} (save the file as UTF-8)'
    hydro = _write(tmp_path, b'links: {link1: {volume: 0.0}}\n# \xff\xfe\n', 'hydro.yaml')
    assert _one_line_error(load_hydrodynamics, hydro) == \
        'not UTF-8 text: byte 0xff on line 2 (save the file as UTF-8)'
    urdf = Path(PAPER_URDF).read_text(encoding='utf-8').replace('<robot ',
                                                            '<!-- \u00e9 -->\n<robot ')
    urdf_path = _write(tmp_path, urdf.encode('latin-1'), 'arm.urdf')
    assert _one_line_error(read_urdf, urdf_path).startswith('not UTF-8 text: byte 0xe9 on line ')


def test_non_regular_files_are_refused_without_waiting(tmp_path):
    fifo = str(tmp_path / 'fifo.yaml')
    os.mkfifo(fifo)                    # opening it for reading would block until a writer
    outcome, seconds, _ = _measured(lambda: load_arm(fifo))
    assert str(outcome) == f'{fifo}: cannot read: not a regular file (a directory, FIFO or device)'
    assert seconds < 1.0
    assert _one_line_error(load_arm, '/dev/zero').startswith('cannot read: not a regular file')
    assert _one_line_error(load_arm, str(tmp_path)) == 'cannot read: Is a directory'
    assert _one_line_error(read_urdf, fifo).startswith('cannot read: not a regular file')


def test_urdf_files_have_their_own_larger_size_limit(tmp_path):
    big = str(tmp_path / 'big.urdf')
    with open(big, 'wb') as stream:            # sparse: 17 MiB without writing them
        stream.truncate(17 * 2 ** 20)
    assert _one_line_error(read_urdf, big) == (
        f'file too large ({17 * 2 ** 20} bytes): the size of a URDF file is at most 16 MiB '
        f'(the 58-link RexROV + Oberon 7 description of the DAVE simulator, xacro-expanded, '
        f'is 79 KB)')
    text = Path(PAPER_URDF).read_text(encoding='utf-8')
    padded = _write(tmp_path, text + '<!--' + ' ' * (2 * 2 ** 20) + '-->\n', 'padded.urdf')
    assert read_urdf(padded).name == read_urdf(PAPER_URDF).name      # 2 MiB: above YAML's 1


def test_yaml_syntax_errors_are_one_line_with_the_position(tmp_path):
    path = _write(tmp_path, 'arm: {name: x\njoints: [\n')
    message = _one_line_error(load_arm, path)
    assert re.fullmatch(r"not valid YAML: .* \(line \d+, column \d+\)", message), message
    path = _write(tmp_path, yaml.safe_dump(_document()).replace('name: hostile',
                                                                'name: 2001-13-01'))
    assert _one_line_error(load_arm, path) == 'not valid YAML: month must be in 1..12'


# --------------------------------------------------------------------------- the command line

def _cli_error(capsys, *args):
    assert main(['evaluate', *args, '--q', '0,0', '--qd', '0,0']) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    lines = captured.err.splitlines()
    assert len(lines) == 1 and len(lines[0]) < MESSAGE_LENGTH + 40, captured.err
    assert lines[0].startswith('uwarm-manip evaluate: error: ')
    return lines[0]


def test_cli_evaluate_gives_one_line_and_exit_2(tmp_path, capsys):
    text = yaml.safe_dump(_document(), sort_keys=False)
    bomb = _write(tmp_path, text.replace('base_frame: base_link', f'base_frame: {_bomb()}'),
                  'bomb.yaml')
    assert f'{bomb}: arm.base_frame[5]: holds 597871 values' in _cli_error(capsys, '--arm', bomb)
    digits = _write(tmp_path, _set(_document(), J0 + ['effort_limit'], 10 ** 399), 'int.yaml')
    assert f'{digits}: joints[0].effort_limit: must be finite' in \
        _cli_error(capsys, '--arm', digits)
    latin = _write(tmp_path, text.replace('hostile', 'hostil\u00e9').encode('latin-1'),
                   'latin.yaml')
    assert f'{latin}: not UTF-8 text' in _cli_error(capsys, '--arm', latin)
    radius = _write(tmp_path, _set(_document(), J0 + ['link', 'cylinder', 'radius'], 1e300),
                    'radius.yaml')
    assert f'{radius}: joints[0].link.cylinder.radius: 1e+300 m is outside' in \
        _cli_error(capsys, '--arm', radius)
    big = _write(tmp_path, text + '#' * (2 * 2 ** 20), 'big.yaml')
    assert f'{big}: file too large' in _cli_error(capsys, '--arm', big)
    hydro = yaml.safe_load(Path(PAPER_HYDRO).read_text(encoding='utf-8'))
    hydro['links']['link1']['volume'] = 1e300
    hydro_path = _write(tmp_path, hydro, 'hydro.yaml')
    assert f'{hydro_path}: links.link1.volume: 1e+300 m^3 is outside' in \
        _cli_error(capsys, '--urdf', PAPER_URDF, '--hydro', hydro_path)


# ---------------------------------------------------------------------------- the node's route

def test_node_refuses_a_hostile_arm_file_with_one_line(tmp_path):
    import rclpy
    from rclpy.parameter import Parameter

    from uwarm_manip.ros.node import ManipulabilityMonitor
    text = yaml.safe_dump(_document(), sort_keys=False)
    for content, problem in (
            (text.replace('base_frame: base_link', f'base_frame: {_bomb()}'),
             'arm.base_frame[5]: holds 597871 values'),
            (text.replace('hostile', 'hostil\u00e9').encode('latin-1'), 'not UTF-8 text'),
            (yaml.safe_dump(_set(_document(), J1 + ['link', 'mass'], 1e300)),
             'joints[1].link.mass: 1e+300 kg is outside')):
        path = _write(tmp_path, content)
        context = rclpy.Context()
        rclpy.init(context=context)
        try:
            with pytest.raises(DescriptionError) as info:
                ManipulabilityMonitor(context=context,
                                      parameter_overrides=[Parameter('arm_file', value=path)])
        finally:
            rclpy.shutdown(context=context)
        message = str(info.value)
        assert message.startswith(f'{path}: {problem}') and '\n' not in message, message


def test_console_script_prints_one_line_and_exits_2(tmp_path):
    from test_node_subprocess import installed_script  # the venv's, or a colcon install's
    script = installed_script('manipulability_monitor')
    if script is None:
        pytest.skip('console script not installed (make venv)')
    text = yaml.safe_dump(_document(), sort_keys=False)
    path = _write(tmp_path, text.replace('base_frame: base_link', f'base_frame: {_bomb()}'))
    process = subprocess.run([script, '--ros-args', '-p', f'arm_file:={path}'], cwd=ROOT,
                             capture_output=True, text=True, timeout=60)
    assert process.returncode == 2, process.stderr
    lines = process.stderr.strip().splitlines()
    assert lines == [f'manipulability_monitor: error: {path}: arm.base_frame[5]: holds 597871 '
                     f'values (YAML aliases expanded), more than the 200000 values accepted']


# ------------------------------------------------------------------- bundled files, README

@pytest.mark.parametrize('path', sorted(glob.glob(os.path.join(ROOT, 'config', 'arms', '*.yaml'))),
                         ids=os.path.basename)
def test_every_bundled_arm_file_loads(path):
    assert load_arm(path).dof >= 2


@pytest.mark.parametrize('urdf', sorted(glob.glob(os.path.join(ROOT, 'config', 'urdf', '*.urdf'))),
                         ids=os.path.basename)
def test_every_bundled_urdf_loads(urdf):
    assert load_urdf_arm(urdf, urdf.replace('.urdf', '_hydro.yaml')).dof >= 2


def test_readme_shows_the_limits_of_the_module():
    readme = Path(os.path.join(ROOT, 'README.md')).read_text(encoding='utf-8').splitlines()
    for name, quantity in limits.QUANTITIES.items():
        rows = [row for row in readme if row.startswith(f'| `{name}` |')]
        assert len(rows) == 1, name
        assert rows[0].endswith(f'| {quantity.unit} | {quantity.smallest:g} | '
                                f'{quantity.largest:g} | {quantity.reason} |'), rows[0]
    for bound in limits.BOUNDS:
        assert f'| {bound.what} | {bound.text} | {bound.reason} |' in readme, bound.what
    assert math.isclose(limits.QUANTITIES['angle'].largest, 4 * math.pi)
