"""A .xacro description cannot run code (issue 25 items 8 and 9): its expressions are evaluated
by the package's restricted interpreter (description/xacro_eval), in a child process with a time
and memory budget. The known escapes of Python sandboxes are refused with one line and have no
effect; the expressions real descriptions use still give what upstream xacro gives (upstream
xacro run in this process on the same benign file is the oracle); Reach's own Alpha 5
description (vendored in test/data/reach) expands and reads its joint limits from YAML."""
import os
import time
import xml.dom.minidom

import pytest
import yaml

from uwarm_manip.apps.cli import main
from uwarm_manip.description import xacro_files
from uwarm_manip.description.errors import UrdfError
from uwarm_manip.description.limits import Bound
from uwarm_manip.description.urdf_reader import read_urdf
from uwarm_manip.description.xacro_files import expand_xacro

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REACH = os.path.join(ROOT, 'test', 'data', 'reach')
ALPHA5 = os.path.join(REACH, 'reach_description', 'description', 'alpha_5', 'standard_jaws',
                      'alpha_5.config.xacro')


def _robot(body, name='x'):
    return (f'<?xml version="1.0"?>\n<robot name="{name}" '
            f'xmlns:xacro="http://www.ros.org/wiki/xacro">\n{body}\n</robot>\n')


def _expand(tmp_path, body, **files):
    for file_name, text in files.items():
        (tmp_path / file_name).write_text(text)
    path = tmp_path / 'arm.xacro'
    path.write_text(_robot(body))
    return expand_xacro(str(path))


MARKER = 'pwned'
ESCAPES = {
    # the reported bypass: a function's globals through vars/type and a descriptor's __get__
    'globals via vars and type': '''
        <xacro:property name="f" value="${xacro.load_yaml}"/>
        <xacro:property name="d" value="${python.vars(python.type(f))['__globals__']}"/>
        <xacro:property name="g" value="${python.vars(python.type(d))['__get__'](d, f)}"/>
        <link name="${g['os'].system('touch MARKER')}"/>''',
    'type()': '<link name="${python.type(1)}"/>',
    'vars()': '<link name="${python.vars(xacro)}"/>',
    '__globals__ attribute': '<link name="${xacro.load_yaml.__globals__}"/>',
    '__builtins__': '<link name="${__builtins__}"/>',
    '__subclasses__': '<link name="${python.str.__mro__[1].__subclasses__()}"/>',
    'mro()': '<link name="${python.str.mro()}"/>',
    '__import__': '''<link name="${__import__('os').system('touch MARKER')}"/>''',
    'import through getattr': '''<link name="${getattr(math, 'os')}"/>''',
    'open': '''<link name="${open('MARKER', 'w')}"/>''',
    'eval': '''<link name="${eval('1')}"/>''',
    'exec': '''<link name="${exec('import os')}"/>''',
    'compile': '''<link name="${compile('1', 'f', 'eval')}"/>''',
    'lambda closure': '<link name="${(lambda: 0).__closure__}"/>',
    'lambda call': '<link name="${(lambda x: x)(1)}"/>',
    'generator frame': '<link name="${(x for x in [1]).gi_frame.f_globals}"/>',
    'generator code': '<link name="${(x for x in [1]).gi_code}"/>',
    'format reads attributes': """<link name="${'{0.__class__}'.format(1)}"/>""",
    'f-string conversion of a function': """<link name="${f'{python.type}'}"/>""",
    'a function made to call type': '<link name="${python.list(python.map(python.type, [1]))}"/>',
    'sorted key=vars': '<link name="${python.sorted([xacro], key=python.vars)}"/>',
    'walrus': '<link name="${(y := 1)}"/>',
    'dict method that mutates a YAML mapping': '<link name="${xacro.dotify(dict(a=1)).pop}"/>',
    '$(eval) open': '''<link name="$(eval open('MARKER', 'w'))"/>''',
    '$(eval) eval': '''<link name="$(eval eval('1+1'))"/>''',
    '$(eval) __import__': '''<link name="$(eval __import__('os'))"/>''',
    'YAML unit tag': '''<link name="${xacro.load_yaml('units.yaml')}"/>''',
}


@pytest.mark.parametrize('case', sorted(ESCAPES))
def test_the_known_escapes_are_refused_in_one_line_and_run_nothing(tmp_path, case, capfd):
    marker = tmp_path / MARKER
    units = "a: !degrees python.type(1)\n"
    body = ESCAPES[case].replace('MARKER', str(marker))
    with pytest.raises(UrdfError) as caught:
        _expand(tmp_path, body, **{'units.yaml': units})
    message = str(caught.value)
    assert '\n' not in message and message.startswith(f'{tmp_path / "arm.xacro"}: xacro: ')
    assert len(message) < 400, message
    assert not marker.exists()
    assert capfd.readouterr().out == ''


def test_the_error_line_is_capped_whatever_the_file_quoted(tmp_path, capsys):
    """`${xacro.load_yaml('/etc/passwd')}` as a link name gave a 1,397-character line."""
    secret = tmp_path / 'secret.txt'
    secret.write_text(' '.join(f'word{i}' for i in range(300)))      # one YAML scalar
    path = tmp_path / 'arm.xacro'
    path.write_text(_robot(f'''<link name="${{xacro.load_yaml('{secret}')}}"/>'''))
    code = main(['evaluate', '--urdf', str(path), '--hydro',
                 os.path.join(ROOT, 'config', 'urdf', 'paper_2link_hydro.yaml'),
                 '--q', '0,0', '--qd', '0,0'])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert len(err) < 400, err
    assert 'word299' not in err


BENIGN = '''
  <xacro:property name="l" value="0.25"/>
  <xacro:property name="limits" value="${xacro.load_yaml('limits.yaml')}"/>
  <xacro:property name="names" value="${['a', 'b', 'c']}"/>
  <xacro:macro name="rod" params="name length:=1 *origin">
    <link name="${name}_link"><collision><xacro:insert_block name="origin"/>
      <geometry><cylinder radius="${length / 10}" length="${length}"/></geometry></collision>
    </link>
  </xacro:macro>
  <xacro:rod name="${names[0].upper()}" length="${l * 2}"><origin xyz="0 0 ${l}"/></xacro:rod>
  <xacro:if value="${l > 0.1 and not False}"><link name="if_${'%03d' % 7}"/></xacro:if>
  <xacro:unless value="${len(names) == 3}"><link name="never"/></xacro:unless>
  <link name="math_${round(math.degrees(pi / 2))}_${radians(180) == pi}_${int(sqrt(16))}"/>
  <link name="yaml_${limits.joint.upper}_${limits['joint']['lower']}_${limits.turn}"/>
  <link name="methods_${'-'.join(python.sorted(limits.keys()))}_${'a_b'.split('_')[1]}"/>
  <link name="comp_${python.sum([x * x for x in python.range(4)])}"/>
  <link name="pairs_${[k for k, v in limits.items() if v][0]}"/>
  <link name="format_${'%.3f' % l}_${names[-1:]}_${dict(k=1)['k']}_${min(3, 4) if l else 0}"/>
  <link name="eval_$(eval 2 * 3 + pi)"/>
'''
LIMITS = 'joint: {lower: -1.5, upper: 2.5}\nturn: !degrees 90\n'


def test_what_descriptions_use_expands_exactly_as_upstream_xacro(tmp_path):
    ours = _expand(tmp_path, BENIGN, **{'limits.yaml': LIMITS})
    import xacro  # upstream, unrestricted, in this process
    upstream = xacro.process_file(str(tmp_path / 'arm.xacro')).toxml()

    def links(text):
        return [e.getAttribute('name') for e in
                xml.dom.minidom.parseString(text).getElementsByTagName('link')]
    assert links(ours) == links(upstream)
    assert ours == upstream
    assert 'yaml_2.5_-1.5_1.5707963267948966' in links(ours)


def test_reach_alpha5_description_expands_and_reads_its_yaml_limits():
    description = read_urdf(ALPHA5, warn=pytest.fail, package_paths=[REACH])
    with open(os.path.join(REACH, 'reach_description', 'config', 'alpha_5',
                           'joint_limits.yaml')) as stream:
        limits = yaml.safe_load(stream)['joint_limits']
    for name, limit in limits.items():
        joint = description.joints[name]
        assert (joint.lower, joint.upper) == (limit['min_position'], limit['max_position'])
    assert len(description.joints) == 11


def test_a_power_tower_is_refused_at_once(tmp_path):
    start = time.monotonic()
    with pytest.raises(UrdfError, match=r'arm.xacro: xacro: an integer power beyond 4096 bits'):
        _expand(tmp_path, '<link name="${9**9**9}"/>')
    assert time.monotonic() - start < 20


DOUBLING = ''.join(
    f'<xacro:macro name="m{i}"><xacro:m{i - 1}/><xacro:m{i - 1}/></xacro:macro>\n'
    for i in range(1, 23))


def test_a_doubling_macro_is_stopped_by_the_time_budget(tmp_path, monkeypatch):
    monkeypatch.setattr(xacro_files, 'XACRO_SECONDS', Bound('wall time', 4, 'seconds', 'test'))
    body = '<xacro:macro name="m0"><link name="l"/></xacro:macro>\n' + DOUBLING + '<xacro:m22/>'
    start = time.monotonic()
    with pytest.raises(UrdfError, match=r'arm.xacro: xacro: the expansion took longer than 4 '
                                        r'seconds and was stopped'):
        _expand(tmp_path, body)
    assert time.monotonic() - start < 15


def test_a_memory_bomb_is_stopped_by_the_memory_budget(tmp_path):
    body = '<link name="${len([[0] * 1000000 for i in python.range(1000000)])}"/>'
    with pytest.raises(UrdfError, match=r'arm.xacro: xacro: the expansion needs more than 1024 '
                                        r'MiB of memory and was stopped'):
        _expand(tmp_path, body)


@pytest.mark.parametrize('command', ['evaluate', 'hydro-from-urdf'])
def test_the_reported_bypass_through_the_command_line(tmp_path, capsys, command):
    marker = tmp_path / MARKER
    path = tmp_path / 'bypass.xacro'
    path.write_text(_robot(ESCAPES['globals via vars and type'].replace('MARKER', str(marker))))
    hydro = os.path.join(ROOT, 'config', 'urdf', 'paper_2link_hydro.yaml')
    extra = (['--hydro', hydro, '--q', '0,0', '--qd', '0,0'] if command == 'evaluate' else [])
    args = [command, '--urdf', str(path)] if command == 'evaluate' else [command, str(path)]
    assert main(args + extra) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'calling type is not allowed' in err[0], err
    assert not marker.exists()
