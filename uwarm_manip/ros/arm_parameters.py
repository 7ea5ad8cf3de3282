"""The arm the monitor evaluates, chosen by its parameters: `arm_file` (a D-H arm file), or
`robot_description` (URDF XML) + `hydrodynamics_file` [+ `base_link`, `tip_link`,
`strict_description`], and `joint_state_names` (a driver's JointState names). All read-only:
the arm is chosen once, at start-up (docs/node.md, docs/urdf.md)."""
from dataclasses import replace

from rcl_interfaces.msg import ParameterDescriptor

from ..description.arm_file import load_arm
from ..description.plausibility import check_dh_arm
from ..description.urdf import parse_urdf, urdf_description_arm
from ..files.paths import resolve_user_path
from .errors import ParameterError
from .parameters import PARAMETERS, descriptor

# The URDF route (docs/urdf.md), read-only string parameters; '' = not given.
URDF_PARAMETERS = {
    'robot_description': 'URDF XML of the arm (the string robot_state_publisher is given); '
                         'with hydrodynamics_file, instead of arm_file',
    'hydrodynamics_file': 'hydrodynamics file (YAML) of the robot_description arm; a relative '
                          'path is looked up like arm_file',
    'base_link': "first link of the robot_description chain; empty = the hydrodynamics file's "
                 'chain.base_link, else the URDF root',
    'tip_link': "end-effector link of the robot_description chain; empty = the hydrodynamics "
                "file's chain.tip_link, else the only leaf link",
}


JOINT_STATE_NAMES = ('joint_state_names', 'JointState names of the arm\'s joints as '
                     '"<JointState name>=<joint name>" strings, e.g. ["axis_e=r5m_joint5"] (a '
                     'driver\'s names); added to a hydrodynamics file\'s joint_names')


def joint_name_map(values):
    """{JointState name: joint name} of the joint_state_names parameter; ParameterError if bad."""
    if isinstance(values, str) or not all(isinstance(v, str) for v in values):
        raise ParameterError(f'parameter joint_state_names: must be a list of '
                           f'"<JointState name>=<joint name>" strings, got {values!r}')
    out = {}
    for text in values:
        state, separator, joint = (part.strip() for part in text.partition('='))
        if not separator or not state or not joint:
            raise ParameterError(f'parameter joint_state_names: {text!r} is not '
                               f'"<JointState name>=<joint name>"')
        if state in out or joint in out.values():
            raise ParameterError(f'parameter joint_state_names: {text!r} repeats a name')
        out[state] = joint
    return out


def renamed_arm(arm, mapping):
    """A D-H `arm` with JointState names from `mapping` ({JointState name: joint name})."""
    by_joint = {joint: state for state, joint in mapping.items()}
    unknown = sorted(set(by_joint) - set(arm.joint_names))
    if unknown:
        raise ParameterError(f'parameter joint_state_names: arm {arm.name} has no joint(s) '
                           f'{", ".join(unknown)} (joints: {", ".join(arm.joint_names)})')
    names = tuple(by_joint.get(name, name) for name in arm.joint_names)
    if len(set(names)) != len(names):
        raise ParameterError(f'parameter joint_state_names: JointState names {names} repeat')
    return replace(arm, state_names=names)


STRICT_DESCRIPTION = ('strict_description', 'make the robot_description reader\'s warnings '
                      '(elements and attributes that urdfdom ignores, identical duplicates) '
                      'errors that stop the node at start-up')


def load_arm_from_params(node):
    """The arm the node evaluates, from its parameters: `arm_file`, or `robot_description` +
    `hydrodynamics_file` [+ `base_link`, `tip_link`, `strict_description`] (joint names are
    then the URDF's). Warnings are logged; raises ParameterError or
    DescriptionError."""
    node.declare_parameter('arm_file', PARAMETERS['arm_file'][0], descriptor('arm_file'))
    for name, description in URDF_PARAMETERS.items():
        node.declare_parameter(name, '', ParameterDescriptor(
            name=name, description=description, read_only=True))
    name, description = JOINT_STATE_NAMES
    node.declare_parameter(name, [], ParameterDescriptor(
        name=name, description=description, read_only=True, dynamic_typing=True))
    mapping = joint_name_map(node.get_parameter(name).value)
    name, description = STRICT_DESCRIPTION
    node.declare_parameter(name, False, ParameterDescriptor(
        name=name, description=description, read_only=True))
    strict = node.get_parameter(name).value
    if not isinstance(strict, bool):
        raise ParameterError(f'parameter {name}: must be true or false, got {strict!r}')
    warn = node.get_logger().warning
    path = node.get_parameter('arm_file').value
    urdf, hydro, base, tip = (node.get_parameter(name).value for name in URDF_PARAMETERS)
    if urdf:
        if path != PARAMETERS['arm_file'][0]:
            raise ParameterError('parameters arm_file and robot_description: give one, not both')
        if not hydro:
            raise ParameterError('parameter hydrodynamics_file: required with robot_description '
                               '(the water data a URDF has no place for)')
        robot = parse_urdf(urdf, source='parameter robot_description', warn=warn, strict=strict)
        return urdf_description_arm(robot, resolve_user_path(hydro), base or None, tip or None,
                                    warn=warn, joint_names=mapping)
    for name, value in (('hydrodynamics_file', hydro), ('base_link', base), ('tip_link', tip),
                        ('strict_description', strict)):
        if value:
            raise ParameterError(f'parameter {name}: only used with robot_description')
    if not isinstance(path, str) or not path:
        raise ParameterError(f'parameter arm_file: must be a file path, got {path!r}')
    arm = load_arm(resolve_user_path(path))
    check_dh_arm(arm, warn)
    return renamed_arm(arm, mapping) if mapping else arm
