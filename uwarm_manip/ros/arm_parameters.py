"""The arm the monitor evaluates, chosen by its parameters: `arm_file` (a D-H arm file), or
`robot_description` (URDF XML) + `hydrodynamics_file` [+ `base_link`, `tip_link`,
`strict_description`], and `joint_state_names` (a driver's JointState names). With
`robot_description_source: topic` the URDF comes from the `robot_description` topic instead
(std_msgs/String, transient local, as robot_state_publisher publishes it) and the node builds the
arm of each description it receives (`ArmRoute.from_description`). All read-only
(docs/node.md, docs/urdf.md)."""
from collections.abc import Callable
from dataclasses import dataclass, replace

from ..description.arm_file import load_arm
from ..description.hydro_file import load_hydrodynamics
from ..description.plausibility import check_dh_arm
from ..description.urdf import parse_urdf, urdf_description_arm
from ..files.paths import resolve_user_path
from .errors import ParameterError
from .parameter_table import ARM_PARAMETERS, BY_NAME, DEFAULT_ARM_FILE

URDF_PARAMETERS = ('robot_description', 'hydrodynamics_file', 'base_link', 'tip_link')


def joint_name_map(values):
    """{JointState name: joint name} of the joint_state_names parameter; ParameterError if bad."""
    if isinstance(values, str) or not all(isinstance(v, str) for v in values):
        raise ParameterError(f'parameter joint_state_names: must be a list of '
                           f'"<JointState name>=<joint name>" strings, got {values!r}')
    out: dict[str, str] = {}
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


DESCRIPTION_TOPIC = 'robot_description'


@dataclass(frozen=True)
class ArmRoute:
    """The arm the node evaluates: `arm`, or None while it waits for the robot_description
    topic (`from_topic`); `current` is the water current of the description files (m/s, base
    frame), the water_current parameter's default. `from_description(xml)` builds the arm of a
    URDF string with the route's parameters (raises DescriptionError or ParameterError)."""
    arm: object
    from_topic: bool
    current: tuple
    hydrodynamics_file: str = ''
    base_link: str = ''
    tip_link: str = ''
    strict: bool = False
    joint_names: tuple = ()
    warn: Callable[[str], None] | None = None

    def from_description(self, xml, source=f'topic {DESCRIPTION_TOPIC}'):
        robot = parse_urdf(xml, source=source, warn=self.warn, strict=self.strict)
        return urdf_description_arm(robot, resolve_user_path(self.hydrodynamics_file),
                                    self.base_link or None, self.tip_link or None,
                                    warn=self.warn, joint_names=dict(self.joint_names))


def declare_arm_parameters(node):
    """Declare the arm's parameters (parameter_table, part 'arm') on `node`; their checked
    values {name: value} (ParameterError for a bad one)."""
    for name in ARM_PARAMETERS:
        param = BY_NAME[name]
        node.declare_parameter(name, param.default_value(), param.descriptor())
    return {name: BY_NAME[name].check(node.get_parameter(name).value)
            for name in ARM_PARAMETERS}


def load_arm_from_params(node):
    """The ArmRoute of the node's parameters: `arm_file`, or `robot_description` (parameter or
    topic, `robot_description_source`) + `hydrodynamics_file` [+ `base_link`, `tip_link`,
    `strict_description`] (joint names are then the URDF's). Declares them (read-only).
    Warnings are logged; raises ParameterError or DescriptionError."""
    values = declare_arm_parameters(node)
    mapping = joint_name_map(values['joint_state_names'])
    strict = values['strict_description']
    source = values['robot_description_source']
    warn = node.get_logger().warning
    path = values['arm_file']
    urdf, hydro, base, tip = (values[name] for name in URDF_PARAMETERS)
    if urdf or source == 'topic':
        if path != DEFAULT_ARM_FILE:
            raise ParameterError('parameters arm_file and robot_description: give one, not both')
        if urdf and source == 'topic':
            raise ParameterError('parameter robot_description: must be empty with '
                                 'robot_description_source topic (the URDF comes from the topic)')
        if not hydro:
            raise ParameterError('parameter hydrodynamics_file: required with robot_description '
                               '(the water data a URDF has no place for)')
        hydro_path = resolve_user_path(hydro)
        # read now for its water current (and its errors at start-up); the arm name it may lack
        # comes from the URDF, which may not be here yet
        current = load_hydrodynamics(hydro_path, default_name=DESCRIPTION_TOPIC).header['current']
        route = ArmRoute(None, source == 'topic', tuple(current), hydro_path,
                         base, tip, strict, tuple(mapping.items()), warn)
        if urdf:
            route = replace(route, arm=route.from_description(urdf, 'parameter robot_description'))
        return route
    for name, value in (('hydrodynamics_file', hydro), ('base_link', base), ('tip_link', tip),
                        ('strict_description', strict)):
        if value:
            raise ParameterError(f'parameter {name}: only used with robot_description')
    if not path:
        raise ParameterError('parameter arm_file: must be a file path, got an empty string')
    arm = load_arm(resolve_user_path(path))
    check_dh_arm(arm, warn)
    arm = renamed_arm(arm, mapping) if mapping else arm
    return ArmRoute(arm, False, tuple(arm.current))
