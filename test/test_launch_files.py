"""The launch files, launch/monitor.launch.py and its XML twin monitor.launch.xml, checked
without ROS 2's launch (`launch` and `launch_ros` do not install from the package registries).

Oracles: what ROS 2 Jazzy provides, written down below from its sources (github.com/ros2/launch
and github.com/ros2/launch_ros, branch jazzy: launch 3.4.3 at 09403fce, launch_ros 0.26.6 at
62c56e53; paths below are inside those repositories), the XML frontend's own substitution
grammar (test/data/launch_frontend_grammar.lark), a real install of the package made with
setup.py the way colcon runs it, and the node itself, started with the parameter files
launch_ros would hand it.
"""
import ast
import glob
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import xml.etree.ElementTree as ET

import pytest
import rclpy
import yaml

from uwarm_manip.ros.errors import ParameterError
from uwarm_manip.ros.node import ManipulabilityMonitor
from uwarm_manip.ros.parameter_table import BY_NAME
from uwarm_manip.ros.topics import NODE_NAME

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PY_LAUNCH = os.path.join(ROOT, 'launch', 'monitor.launch.py')
XML_LAUNCH = os.path.join(ROOT, 'launch', 'monitor.launch.xml')
GRAMMAR = os.path.join(ROOT, 'test', 'data', 'launch_frontend_grammar.lark')
PACKAGE = 'uwarm_manip'
EXECUTABLE = 'manipulability_monitor'
ARGUMENTS = {'arm_file', 'params_file', 'namespace', 'node_name', 'joint_states', 'urdf',
             'hydrodynamics_file', 'use_sim_time'}
# Parameters every node variant gets after the params file; arm_file only when it is given.
LAUNCH_PARAMETERS = {'robot_description', 'hydrodynamics_file', 'use_sim_time'}

# Module -> the names the Python launch file may import from it. Each is exported by the Jazzy
# file named in the comment (L = ros2/launch: launch/launch/, R = ros2/launch_ros: launch_ros/
# launch_ros/).
JAZZY_NAMES = {
    'launch': {'LaunchDescription'},                                    # L __init__.py
    'launch.actions': {'DeclareLaunchArgument'},                        # L actions/__init__.py
    'launch.conditions': {'IfCondition', 'UnlessCondition'},            # L conditions/__init__.py
    # L substitutions/__init__.py
    'launch.substitutions': {'Command', 'IfElseSubstitution', 'LaunchConfiguration',
                             'NotEqualsSubstitution', 'PathJoinSubstitution'},
    'launch_ros.actions': {'Node'},                                     # R actions/__init__.py
    'launch_ros.parameter_descriptions': {'ParameterValue'},           # R parameter_descriptions.py
    'launch_ros.substitutions': {'FindPackageShare'},                  # R substitutions/__init__.py
}

# Name -> (most positional arguments, keyword names) of its constructor in Jazzy.
# L action.py Action.__init__; L actions/execute_process.py ExecuteProcess.__init__ and
# L actions/execute_local.py ExecuteLocal.__init__ (Node's **kwargs go there):
_ACTION = {'condition'}
_PROCESS = {'prefix', 'name', 'cwd', 'env', 'additional_env', 'shell', 'sigterm_timeout',
            'sigkill_timeout', 'emulate_tty', 'output', 'output_format', 'cached_output',
            'log_cmd', 'on_exit', 'respawn', 'respawn_delay', 'respawn_max_retries'}
JAZZY_SIGNATURES = {
    # L launch_description.py
    'LaunchDescription': (1, {'initial_entities', 'deprecated_reason'}),
    # L actions/declare_launch_argument.py (its **kwargs go to Action)
    'DeclareLaunchArgument': (1, {'name', 'default_value', 'description', 'choices'} | _ACTION),
    # L conditions/if_condition.py, L conditions/unless_condition.py
    'IfCondition': (1, {'predicate_expression'}),
    'UnlessCondition': (1, {'predicate_expression'}),
    # L substitutions/command.py, if_else_substitution.py, launch_configuration.py,
    # not_equals_substitution.py, path_join_substitution.py
    'Command': (1, {'command', 'on_stderr'}),
    'IfElseSubstitution': (3, {'condition', 'if_value', 'else_value'}),
    'LaunchConfiguration': (1, {'variable_name', 'default'}),
    'NotEqualsSubstitution': (2, {'left', 'right'}),
    'PathJoinSubstitution': (1, {'substitutions'}),
    # R actions/node.py: keyword-only
    'Node': (0, {'executable', 'package', 'name', 'namespace', 'exec_name', 'parameters',
                 'remappings', 'ros_arguments', 'arguments'} | _PROCESS | _ACTION),
    # R parameter_descriptions.py, R substitutions/find_package.py
    'ParameterValue': (1, {'value', 'value_type'}),
    'FindPackageShare': (1, {'package'}),
}

# XML element -> (attributes its Jazzy parser reads, child elements it reads; None: any action).
# Every action also reads `if` and `unless` (L action.py Action.parse).
_CONDITIONS = {'if', 'unless'}
JAZZY_XML = {
    'launch': ({'deprecated'}, None),            # L frontend/parser.py Parser.parse_description
    'arg': ({'name', 'default', 'description'} | _CONDITIONS, {'choice'}),
    # ^ L actions/declare_launch_argument.py DeclareLaunchArgument.parse
    'choice': ({'value'}, set()),
    'node': ({'pkg', 'exec', 'name', 'namespace', 'exec_name', 'args', 'ros_args',
              'cwd', 'on_exit', 'launch-prefix', 'output', 'respawn', 'respawn_max_retries',
              'respawn_delay', 'sigkill_timeout', 'sigterm_timeout', 'shell', 'emulate_tty'}
             | _CONDITIONS, {'param', 'remap', 'env'}),
    # ^ R actions/node.py Node.parse, and L actions/execute_process.py ExecuteProcess.parse
    'param': ({'name', 'value', 'type', 'from', 'allow_substs'}, {'param'}),
    # ^ R actions/node.py Node.parse_nested_parameters
    'remap': ({'from', 'to'}, set()),            # R actions/node.py Node.parse
    'env': ({'name', 'value'}, set()),           # L actions/execute_process.py
}
# `type` values of a param: L frontend/type_utils.py get_data_type_from_identifier.
JAZZY_PARAM_TYPES = {'str', 'bool', 'float', 'int', 'list_of_str', 'list_of_bool',
                     'list_of_float', 'list_of_int', 'yaml'}
# Substitution name -> (fewest, most) arguments: each class's expose_substitution and parse.
JAZZY_SUBSTITUTIONS = {
    'var': (1, 2),              # L substitutions/launch_configuration.py
    'command': (1, 2),          # L substitutions/command.py
    'if': (2, 3),               # L substitutions/if_else_substitution.py
    'not-equals': (2, 2),       # L substitutions/not_equals_substitution.py (equals' parse)
    'find-pkg-share': (1, 1),   # R substitutions/find_package.py
}


def read(path):
    with open(path, encoding='utf-8') as stream:
        return stream.read()


# ------------------------------------------------------------------------------ the Python file
@pytest.fixture(scope='module')
def py_tree():
    return ast.parse(read(PY_LAUNCH), filename=PY_LAUNCH)


def _launch_imports(tree):
    """{imported name: module} of the `from launch... import` statements."""
    names = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module.split('.')[0].startswith('launch'):
            names.update({alias.asname or alias.name: node.module for alias in node.names})
    return names


def _calls(tree, name):
    return [node for node in ast.walk(tree) if isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name) and node.func.id == name]


def _literal(node):
    """The Python value of a literal node, or None."""
    try:
        return ast.literal_eval(node)
    except ValueError:
        return None


def _py_share_path(node):
    """(package, relative path) of PathJoinSubstitution([FindPackageShare('p'), 'a', 'b'])."""
    assert isinstance(node, ast.Call) and node.func.id == 'PathJoinSubstitution'
    first, *rest = node.args[0].elts
    assert isinstance(first, ast.Call) and first.func.id == 'FindPackageShare'
    return _literal(first.args[0]), '/'.join(_literal(part) for part in rest)


def _py_arguments(tree):
    """{argument: DeclareLaunchArgument keywords} of the Python file."""
    arguments = {}
    for call in _calls(tree, 'DeclareLaunchArgument'):
        arguments[_literal(call.args[0])] = {k.arg: k.value for k in call.keywords}
    return arguments


def test_python_file_parses_and_defines_generate_launch_description(py_tree):
    functions = {node.name: node for node in py_tree.body if isinstance(node, ast.FunctionDef)}
    entry = functions['generate_launch_description']
    assert not entry.args.args and not entry.args.vararg and not entry.args.kwonlyargs


def test_python_file_imports_only_names_that_exist_in_jazzy(py_tree):
    for node in ast.walk(py_tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                assert alias.name in JAZZY_NAMES or alias.name in sys.stdlib_module_names, \
                    f'import {alias.name}: neither a checked launch module nor the standard library'
        elif isinstance(node, ast.ImportFrom):
            if node.module in JAZZY_NAMES:
                unknown = {alias.name for alias in node.names} - JAZZY_NAMES[node.module]
                assert not unknown, f'from {node.module}: {unknown} not checked against Jazzy'
            else:
                assert node.module.split('.')[0] in sys.stdlib_module_names, \
                    f'from {node.module}: neither a checked launch module nor the standard library'
    assert set(_launch_imports(py_tree)) == set().union(*JAZZY_NAMES.values()), \
        'JAZZY_NAMES lists a name the launch file no longer uses'


def test_python_file_calls_launch_names_with_their_jazzy_signatures(py_tree):
    called = set()
    for name in _launch_imports(py_tree):
        most_positional, keywords = JAZZY_SIGNATURES[name]
        for call in _calls(py_tree, name):
            called.add(name)
            where = f'{name}() at line {call.lineno}'
            assert not any(isinstance(a, ast.Starred) for a in call.args), where
            assert len(call.args) <= most_positional, f'{where}: too many positional arguments'
            for keyword in call.keywords:
                assert keyword.arg in keywords, f'{where}: no keyword {keyword.arg!r} in Jazzy'
    assert called == set(JAZZY_SIGNATURES)


# ------------------------------------------------------------------------------ the XML file
@pytest.fixture(scope='module')
def xml_root():
    return ET.parse(XML_LAUNCH).getroot()


def _check_element(element):
    """`element` and its children use only what JAZZY_XML says Jazzy reads."""
    assert element.tag in JAZZY_XML, f'<{element.tag}>: not an element of the Jazzy XML frontend'
    attributes, children = JAZZY_XML[element.tag]
    unknown = set(element.attrib) - attributes
    assert not unknown, f'<{element.tag}>: attributes {unknown} are not read by Jazzy'
    for child in element:
        if children is not None:
            assert child.tag in children, f'<{child.tag}> is not read inside <{element.tag}>'
        _check_element(child)


def test_xml_file_uses_only_jazzy_frontend_elements_and_attributes(xml_root):
    assert xml_root.tag == 'launch'
    _check_element(xml_root)
    for child in xml_root:                      # the root's children are actions
        assert child.tag in ('arg', 'node'), f'<{child.tag}> at top level'
    for param in xml_root.iter('param'):
        assert param.get('type') in JAZZY_PARAM_TYPES | {None}
        assert ('from' in param.attrib) != ('name' in param.attrib)


def _substitutions(tree):
    """(name, its arguments' parse trees) of every substitution in a parse tree of the grammar."""
    kinds = ('substitution', 'single_quoted_substitution', 'double_quoted_substitution')
    for sub in tree.iter_subtrees():
        if sub.data in kinds:
            values, arguments = [], (sub.children[1] if len(sub.children) > 1 else None)
            while arguments is not None:    # left-recursive: [arguments, value] or [value]
                values.insert(0, arguments.children[-1])
                arguments = arguments.children[0] if len(arguments.children) == 2 else None
            yield str(sub.children[0]), values


def _is_empty_quote(value):
    """An argument written '' or \"\" (a quoted template without fragments)."""
    return (len(value.children) == 1 and not isinstance(value.children[0], str)
            and value.children[0].data.endswith('quoted_template')
            and not value.children[0].children)


def test_xml_substitutions_parse_with_the_jazzy_grammar(xml_root):
    lark = pytest.importorskip('lark', reason='lark (a dependency of ROS 2 launch) is missing')
    parser = lark.Lark(read(GRAMMAR), start='template')
    seen = set()
    for element in xml_root.iter():
        for attribute, value in element.attrib.items():
            if not value or attribute == 'description':   # descriptions are plain text
                continue
            for name, arguments in _substitutions(parser.parse(value)):
                where = f'<{element.tag} {attribute}="{value}">'
                assert name in JAZZY_SUBSTITUTIONS, f'{where}: unknown substitution $({name})'
                fewest, most = JAZZY_SUBSTITUTIONS[name]
                assert fewest <= len(arguments) <= most, \
                    f'{where}: $({name}) takes {fewest}-{most} arguments'
                # Jazzy's frontend hands an empty quoted argument over as [], which
                # L substitutions/equals_substitution.py compares as the text '[]'
                assert not any(_is_empty_quote(a) for a in arguments), \
                    f"{where}: an empty '' argument is the text [] in Jazzy, not ''"
                seen.add(name)
    assert seen == set(JAZZY_SUBSTITUTIONS), 'JAZZY_SUBSTITUTIONS lists an unused name'


def test_xml_node_variants_pass_arm_file_only_when_given(xml_root):
    nodes = xml_root.findall('node')
    assert len(nodes) == 2
    given, not_given = sorted(nodes, key=lambda node: 'if' not in node.attrib)
    assert given.get('if') == not_given.get('unless') == '$(not-equals x$(var arm_file) x)'
    for node, extra in ((given, {'arm_file'}), (not_given, set())):
        params = list(node.iter('param'))
        assert params[0].attrib == {'from': '$(var params_file)'}   # first: later values win
        assert {p.get('name') for p in params[1:]} == LAUNCH_PARAMETERS | extra
        assert all(p.get('type') == ('bool' if p.get('name') == 'use_sim_time' else 'str')
                   for p in params[1:])
    for attribute in ('pkg', 'exec', 'name', 'namespace', 'output'):
        assert given.get(attribute) == not_given.get(attribute)


# ---------------------------------------------------------------------- both files, the node
def _xml_share_path(value):
    match = re.fullmatch(r'\$\(find-pkg-share (\w+)\)/(.+)', value)
    assert match, value
    return match.group(1), match.group(2)


def test_both_files_declare_the_same_documented_arguments(py_tree, xml_root):
    py = _py_arguments(py_tree)
    xml = {arg.get('name'): arg for arg in xml_root.findall('arg')}
    assert set(py) == set(xml) == ARGUMENTS
    for name in ARGUMENTS:
        assert isinstance(_literal(py[name]['description']), str) and xml[name].get('description')
        if name == 'params_file':
            assert _py_share_path(py[name]['default_value']) == \
                _xml_share_path(xml[name].get('default')) == (PACKAGE, 'config/monitor.yaml')
        else:
            assert _literal(py[name]['default_value']) == xml[name].get('default')
        choices = _literal(py[name]['choices']) if 'choices' in py[name] else []
        assert choices == [c.get('value') for c in xml[name].findall('choice')]
    assert _literal(py['use_sim_time']['choices']) == ['true', 'false']


def test_every_argument_is_used_and_every_use_is_declared(py_tree, xml_root):
    py_used = {_literal(call.args[0]) for call in _calls(py_tree, 'LaunchConfiguration')}
    xml_text = ' '.join(v for e in xml_root.iter() for k, v in e.attrib.items()
                        if k != 'description')
    xml_used = set(re.findall(r'\$\(var (\w+)\)', xml_text))
    assert py_used == xml_used == ARGUMENTS


def test_both_files_pass_only_parameters_the_node_declares(py_tree, xml_root):
    py = {_literal(key) for node in ast.walk(py_tree) if isinstance(node, ast.Dict)
          for key in node.keys if key is not None}
    xml = {param.get('name') for param in xml_root.iter('param') if 'name' in param.attrib}
    assert py == xml == LAUNCH_PARAMETERS | {'arm_file'}
    node_parameters = set(BY_NAME) | {'use_sim_time'}  # rclpy's own
    assert py <= node_parameters


def test_both_files_name_the_node_and_remap_joint_states_from_their_arguments(py_tree,
                                                                              xml_root):
    calls = _calls(py_tree, 'Node')         # one, in monitor_node(): both variants
    assert calls
    for call in calls:
        keywords = {k.arg: k.value for k in call.keywords}
        assert ast.unparse(keywords['name']) == "LaunchConfiguration('node_name')"
        assert ast.unparse(keywords['remappings']) == \
            "[('joint_states', LaunchConfiguration('joint_states'))]"
    for node in xml_root.iter('node'):
        assert node.get('name') == '$(var node_name)'
        assert [r.attrib for r in node.iter('remap')] == [
            {'from': 'joint_states', 'to': '$(var joint_states)'}]
    defaults = {name: _literal(keywords['default_value']) for name, keywords
                in _py_arguments(py_tree).items() if name in ('node_name', 'joint_states')}
    assert defaults == {'node_name': NODE_NAME, 'joint_states': 'joint_states'}


def test_both_files_start_the_installed_console_script(py_tree, xml_root):
    for call in _calls(py_tree, 'Node'):
        keywords = {k.arg: _literal(k.value) for k in call.keywords}
        assert (keywords['package'], keywords['executable']) == (PACKAGE, EXECUTABLE)
    for node in xml_root.iter('node'):
        assert (node.get('pkg'), node.get('exec')) == (PACKAGE, EXECUTABLE)
    package_xml = ET.parse(os.path.join(ROOT, 'package.xml')).getroot()
    assert package_xml.findtext('name') == PACKAGE
    depends = {e.text for e in package_xml.iter('exec_depend')}
    assert {'launch', 'launch_ros', 'launch_xml', 'ros2launch', 'xacro'} <= depends


# ------------------------------------------------------------------------------ the install
def _reuse_built_extensions(build):
    """Put the compiled extensions already built in place (the editable install's) where
    setup.py's build_ext writes them under `build`, their times kept: build_ext then compiles
    only an extension whose sources are newer than the copy (it compiled both, over a minute of
    the suite, though nothing here is about compiling: `make venv` and the colcon build are)."""
    platform_lib = build / f'lib.{sysconfig.get_platform()}-{sys.implementation.cache_tag}'
    for built in glob.glob(os.path.join(ROOT, PACKAGE, '*', '_*.so')):
        target = platform_lib / os.path.relpath(built, ROOT)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)
    build.mkdir(exist_ok=True)


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """A prefix the package is installed into by setup.py as colcon's ament_python build runs
    it (setup.cfg puts the console scripts into lib/uwarm_manip)."""
    work = tmp_path_factory.mktemp('install')
    build, prefix = work / 'build', work / 'prefix'
    _reuse_built_extensions(build)
    subprocess.run([sys.executable, 'setup.py', '-q', 'egg_info', '--egg-base', str(build),
                    'build', '--build-base', str(build), 'install', '--prefix', str(prefix),
                    '--record', str(work / 'files.txt'), '--single-version-externally-managed'],
                   cwd=ROOT, check=True, capture_output=True,
                   timeout=280)     # compiles the C++ core: over 120 s on a loaded 2-core machine
    return prefix


def test_install_holds_the_launch_files_and_every_file_they_name(install):
    share = install / 'share' / PACKAGE
    for path in (PY_LAUNCH, XML_LAUNCH):
        assert (share / 'launch' / os.path.basename(path)).read_text() == read(path)
    # FindPackageShare and $(find-pkg-share) look the package up in the ament index
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    params = yaml.safe_load((share / 'config' / 'monitor.yaml').read_text())
    (parameters,) = [v['ros__parameters'] for v in params.values()]
    assert (share / parameters['arm_file']).is_file()      # relative: the share directory


def test_install_holds_the_executable_where_launch_ros_looks(install):
    # launch_ros/launch_ros/substitutions/executable_in_package.py: <prefix>/lib/<package>/<exec>
    script = install / 'lib' / PACKAGE / EXECUTABLE
    assert script.is_file() and os.access(script, os.X_OK)
    site = next((install / 'lib').glob('python*/site-packages'))
    env = dict(os.environ)
    for name, path in (('PYTHONPATH', site), ('AMENT_PREFIX_PATH', install)):  # this install first
        env[name] = os.pathsep.join(filter(None, [str(path), os.environ.get(name)]))
    process = subprocess.run([str(script), '--ros-args', '-p', 'arm_file:=no/such/arm.yaml'],
                             capture_output=True, text=True, timeout=60, env=env, cwd=install)
    assert process.returncode == 2, process.stderr        # the node's one-line start-up error
    assert 'no/such/arm.yaml' in process.stderr and 'Traceback' not in process.stderr


# -------------------------------------------------------- the node, as launch_ros starts it
def _launch_ros_start(tmp_path, launch_parameters, ros_args=(), inspect=None):
    """(namespace, arm, use_sim_time) of a monitor started as launch_ros starts it (or what
    `inspect(node)` returns), or its
    DescriptionError: the params file, then the launch's parameter dict written to a YAML file
    keyed /** (launch_ros/launch_ros/actions/node.py: _create_params_file_from_dict for a node
    without a name), in this order."""
    written = tmp_path / 'launch_params.yaml'
    written.write_text(yaml.dump({'/**': {'ros__parameters': launch_parameters}}))
    args = ['--ros-args', '--params-file', os.path.join(ROOT, 'config', 'monitor.yaml'),
            '--params-file', str(written), *ros_args]
    context = rclpy.Context()
    rclpy.init(args=args, context=context)
    try:
        node = ManipulabilityMonitor(context=context)
        try:
            if inspect is not None:
                return inspect(node)
            return node.get_namespace(), node.arm, node.get_parameter('use_sim_time').value
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


NO_URDF = {'robot_description': '', 'hydrodynamics_file': '', 'use_sim_time': False}


def test_node_takes_the_params_file_arm_when_arm_file_is_not_given(tmp_path):
    _, arm, sim_time = _launch_ros_start(tmp_path, NO_URDF)
    assert arm.name == 'rov_arm_6dof' and sim_time is False


def test_node_takes_arm_file_over_the_params_file_under_a_namespace(tmp_path):
    namespace, arm, _ = _launch_ros_start(
        tmp_path, {**NO_URDF, 'arm_file': 'config/arms/paper_2link.yaml'}, ['-r', '__ns:=/rov'])
    assert arm.name == 'paper_2link' and namespace == '/rov'


def test_node_takes_the_launch_files_name_and_joint_states_remap(tmp_path):
    # launch_ros turns Node(name=...) into -r __node:=NAME and remappings into -r FROM:=TO
    def names(node):
        topics = {s.topic_name for n in (node, node._loop.node) for s in n.subscriptions}
        return node.get_fully_qualified_name(), topics
    name, topics = _launch_ros_start(
        tmp_path, NO_URDF, ['-r', '__ns:=/rov', '-r', '__node:=left_monitor',
                            '-r', 'joint_states:=/left/joint_states'], inspect=names)
    assert name == '/rov/left_monitor'
    assert '/left/joint_states' in topics and '/rov/joint_states' not in topics


def test_node_takes_the_urdf_route_and_sim_time(tmp_path):
    description = read(os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf'))
    _, arm, sim_time = _launch_ros_start(tmp_path, {
        'robot_description': description,
        'hydrodynamics_file': 'config/urdf/paper_2link_hydro.yaml', 'use_sim_time': True})
    assert 'parameter robot_description' in arm.source and arm.dof == 2 and sim_time is True


def test_node_refuses_arm_file_and_urdf_together(tmp_path):
    description = read(os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf'))
    with pytest.raises(ParameterError, match='arm_file and robot_description: give one, not both'):
        _launch_ros_start(tmp_path, {
            'robot_description': description, 'use_sim_time': False,
            'hydrodynamics_file': 'config/urdf/paper_2link_hydro.yaml',
            'arm_file': 'config/arms/paper_2link.yaml'})
