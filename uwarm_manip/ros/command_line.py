"""The command line of the `manipulability_monitor` console script, read before rclpy starts.

Only ROS arguments are taken (`--ros-args ... [--]`, as `ros2 run` passes them); anything else
is refused instead of being ignored, `-h` / `--help` prints the usage and every parameter (with
the descriptions the node declares). rcl's own errors for a params file it cannot open or parse
and for a parameter override it cannot parse become one line naming the file or the override.
"""
import re
import textwrap

from ..files.paths import is_file
from .errors import RosArgumentError

USAGE = """usage: {prog} [-h] [--ros-args [-p NAME:=VALUE] [--params-file FILE] [-r FROM:=TO] ...]

The online manipulability monitor: sensor_msgs/JointState in; measures, /diagnostics and ellipsoid
markers out, under the node's name (docs/node.md). Every setting is a ROS parameter:
  {prog} --ros-args --params-file config/monitor.yaml -p rate_hz:=200.0
  {prog} --ros-args -r __ns:=/rov -p arm_file:=config/arms/paper_2link.yaml
  uwarm-manip monitor --urdf arm.urdf.xacro --hydro arm_hydro.yaml --ros-args ...

parameters (name (type; default; unit; range; read-only): description):"""

_PARAMS_FILE = re.compile(r"Couldn't parse params file: '--params-file (?P<path>.*?)'\. "
                          r"Error: (?P<why>.*?)(?:, at /|$)", re.S)
_OVERRIDE = re.compile(r"Couldn't parse parameter override rule: '(?P<rule>.*?)'\. "
                       r"Error: (?P<why>.*?)(?:, at /|$)", re.S)


def usage(prog, parameters):
    """The --help text: usage, examples and `parameters` ((name, text) pairs, as
    parameter_table.help_lines gives them)."""
    lines = [USAGE.format(prog=prog)]
    for _, text in parameters:
        lines.append(textwrap.fill(text, width=96,
                                   initial_indent='  ', subsequent_indent='      ',
                                   break_on_hyphens=False, break_long_words=False))
    return '\n'.join(lines)


def _one_line(text):
    return ' '.join(str(text).split())


def rcl_argument_error(exc):
    """A RosArgumentError of rclpy's error for arguments rcl cannot parse."""
    text = str(exc)
    match = _PARAMS_FILE.search(text)
    if match:
        path = match['path']
        if not is_file(path):
            return RosArgumentError(f'--params-file {path}: no such file')
        return RosArgumentError(f'--params-file {path}: not a parameter file rcl can read: '
                                f'{_one_line(match["why"])}')
    match = _OVERRIDE.search(text)
    if match:
        return RosArgumentError(f'parameter override {match["rule"]!r} cannot be parsed (give '
                                f'-p NAME:=VALUE with a YAML value): {_one_line(match["why"])}')
    return RosArgumentError(_one_line(text.split(', at /')[0]))


def check_arguments(argv):
    """'help' when `argv` (argv[0] is the program) asks for the usage, else None; raises
    RosArgumentError for arguments that are not ROS arguments or that rcl cannot parse."""
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    from rclpy.utilities import remove_ros_args
    try:
        others = remove_ros_args(list(argv))[1:]
    except _rclpy.UnknownROSArgsError as exc:
        unknown = _one_line(exc).strip('[]').replace("'", '')
        raise RosArgumentError(f'unknown ROS argument(s) {unknown} after --ros-args') from None
    except _rclpy.RCLError as exc:
        raise rcl_argument_error(exc) from None
    if others and set(others) <= {'-h', '--help'}:
        return 'help'
    if others:
        raise RosArgumentError(f'unrecognized argument(s) {" ".join(others)}: settings are ROS '
                               f'parameters, given after --ros-args (-p NAME:=VALUE, '
                               f'--params-file FILE; see --help)')
    return None
