"""Every parameter of the monitor node, declared once (as generate_parameter_library's YAML does).

One `Param` per parameter: name, ROS type, default, unit, description, range or choices,
read-only or not, and which part of the node it reconfigures (`PARTS`). Everything else is
derived from `PARAMETERS`: the `declare_parameter` calls and their `ParameterDescriptor`s
(`descriptor`: FloatingPointRange / IntegerRange, read_only, the constraints in words, shown
by `ros2 param describe`), the check of every value at start-up and on set (`Param.check`:
exactly the declared type, integers allowed for doubles; the range, the choices, the form of
topic names and frame ids), `manipulability_monitor --help` (`help_lines`), the comments of
config/monitor.yaml and docs/node.md's parameter table (ros.parameter_docs; a test compares
both with this table).

To add a parameter: one `Param(...)` entry below, then read it in `parameters.settings_from`.
"""
import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from ..inputs.joint_states import DEFAULT_LIMITS
from ..inputs.vehicle import DEFAULT_CUTOFF_HZ, DEFAULT_TIMEOUT_S, DEFAULT_VEHICLE_LIMITS
from ..model._core import INPUT_BOUNDS
from ..model.evaluation import ELLIPSOIDS, MEDIA
from .errors import ParameterError
from .tick_loop import WAITS

DEFAULT_ARM_FILE = 'config/arms/rov_arm_6dof.yaml'
RELIABILITIES = ('reliable', 'best_effort')
DESCRIPTION_SOURCES = ('parameter', 'topic')
# The parts of the node a parameter reconfigures (docs/architecture.md).
PARTS = {
    'arm': 'the arm evaluated (read at start-up)',
    'tick': 'the tick thread (rate, waiting, CPU, real-time priority)',
    'inputs': 'the joint_states and water_current inputs (QoS, plausibility limits)',
    'vehicle': 'the vehicle inputs (IMU, odometry) and their filters',
    'evaluation': 'the water current the model is evaluated in',
    'outputs': 'what is published (media, ellipsoids, markers)',
    'diagnostics': 'the /diagnostics levels and rates',
}
TYPES = ('bool', 'integer', 'double', 'string', 'double_array', 'string_array')
FROM_ARM = object()     # a default taken from the arm description (the water current)
MAX_STRING = 4096       # characters of any string parameter but robot_description
MAX_FRAME_ID = 256      # characters of a frame id
MAX_ARRAY = 256         # entries of an array parameter
MAX_CPU = 1023          # the highest CPU number Linux's CPU sets hold (CPU_SETSIZE 1024)
_FRAME_ID = re.compile(r'[A-Za-z0-9_]+(?:[./-][A-Za-z0-9_]+)*')


def _short(value, limit=80):
    text = repr(value)
    return text if len(text) <= limit else f'{text[:limit]}... ({len(text)} characters)'


def topic_name(name, value):
    """A topic name rclpy accepts (relative, absolute or `~/`; '' = not used)."""
    from rclpy.exceptions import InvalidTopicNameException
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_topic_name import validate_topic_name
    if value == '':
        return value
    try:                   # as rcl resolves it (a node name and namespace that are valid)
        validate_topic_name(value)
        validate_full_topic_name(expand_topic_name(value, 'node', '/'))
    except InvalidTopicNameException as exc:
        why = str(exc).splitlines()[0].removeprefix('Invalid topic name: ').rstrip(':')
        raise ParameterError(f'{name}: {_short(value)} is not a topic name: {why}') from None
    return value


def cpu_number(name, value):
    """-1 (the process's CPUs) or a CPU number of this machine."""
    count = os.cpu_count() or 1
    if value >= count:
        raise ParameterError(f'{name}: must be -1 (any) or a CPU number 0..{count - 1} of this '
                             f'machine, got {value!r}')
    return value


def frame_id(name, value):
    """A tf frame id: word characters joined by single '/', '.' or '-', no leading '/', at
    most MAX_FRAME_ID characters ('' = the arm's base frame)."""
    if value and (len(value) > MAX_FRAME_ID or not _FRAME_ID.fullmatch(value)):
        raise ParameterError(f'{name}: {_short(value)} is not a frame id (letters, digits and '
                             f"'_', joined by single '/', '.' or '-', no leading '/', at most "
                             f'{MAX_FRAME_ID} characters)')
    return value


@dataclass(frozen=True)
class Param:
    """One parameter. `type`: one of TYPES (a double also takes an integer, a double array an
    integer array; an empty array of any type is `[]`); `default` (FROM_ARM: the arm
    description's); `unit` ('' = none); `range`: (low, high), inclusive, of the value or of
    every entry of an array (`open_low`: low itself refused); `choices`: the allowed strings
    (of a string, or of every entry of a string array, distinct); `lengths`: allowed array
    lengths (() = any up to MAX_ARRAY); `off`: a value outside the range that means "off"
    (e.g. -inf); `read_only`: set at start-up only; `part`: the key of PARTS it reconfigures;
    `form`: a further check (name, value) -> value raising ParameterError."""
    name: str
    type: str
    default: Any
    description: str
    part: str
    unit: str = ''
    range: tuple[float, float] | None = None
    open_low: bool = False
    choices: tuple[str, ...] = ()
    lengths: tuple[int, ...] = ()
    off: float | None = None
    read_only: bool = False
    form: Callable[[str, Any], Any] | None = None
    max_chars: int = MAX_STRING

    def __post_init__(self):
        assert self.type in TYPES and self.part in PARTS, self.name

    # ------------------------------------------------------------ the rules in words

    def constraints(self):
        """The value's constraints in words ('' = none beyond the type)."""
        words = []
        if self.range is not None:
            low, high = self.range
            scope = 'each entry ' if self.type.endswith('_array') else ''
            words.append(f'{scope}{low:g} {"<" if self.open_low else "<="} value <= {high:g}')
        if self.off is not None:
            words.append(f'or {self.off:g} (off)')
        if self.choices:
            many = 'distinct entries of' if self.type == 'string_array' else 'one of'
            words.append(f'{many} {", ".join(self.choices)}')
        if self.lengths:
            words.append(f'{" or ".join(map(str, self.lengths))} entries')
        return ', '.join(words)

    # ------------------------------------------------------------ the check

    def check(self, value):
        """`value` (as rclpy gives it: Python scalars, lists, array.array; None for a params
        file's `[]`) as the Python value the settings use (float, int, str, bool, tuple); raises
        ParameterError('<name>: <problem>') unless it is exactly of the declared type and within
        the constraints."""
        check = getattr(self, f'_{self.type}')
        value = check(value)
        return self.form(self.name, value) if self.form is not None else value

    def _refuse(self, value, what):
        rule = self.constraints()
        raise ParameterError(f'{self.name}: must be {what}{f" ({rule})" if rule else ""}, got '
                             f'{_short(value)}')

    def _in_range(self, number):
        if self.off is not None and number == self.off:
            return True
        if not math.isfinite(number):
            return False
        if self.range is None:
            return True
        low, high = self.range
        return (low < number if self.open_low else low <= number) and number <= high

    def _bool(self, value):
        if not isinstance(value, bool):
            self._refuse(value, 'true or false')
        return value

    def _integer(self, value):
        if isinstance(value, bool) or not isinstance(value, int) or not self._in_range(value):
            self._refuse(value, 'an integer')
        return value

    def _double(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not self._in_range(float(value)):
            self._refuse(value, f'a number{f" of {self.unit}" if self.unit else ""}')
        return float(value)

    def _string(self, value):
        if self.choices and value not in self.choices:
            raise ParameterError(f'{self.name}: must be one of {", ".join(self.choices)}, got '
                                 f'{_short(value)}')
        if not isinstance(value, str) or len(value) > self.max_chars:
            self._refuse(value, f'a string of at most {self.max_chars} characters')
        return value

    def _array(self, value, accept, what):
        if value is None or (not isinstance(value, (str, bytes)) and hasattr(value, '__len__')
                             and len(value) == 0):
            items = ()           # a params file's `[]` (None) or an empty array of any type
        elif isinstance(value, (str, bytes, bytearray)) or not hasattr(value, '__len__') \
                or len(value) > MAX_ARRAY or not all(accept(v) for v in value):
            self._refuse(value, what)
        else:
            items = tuple(value)
        if self.lengths and len(items) not in self.lengths:
            self._refuse(value, what)
        return items

    def _double_array(self, value):
        def number(v):
            return (isinstance(v, (int, float)) and not isinstance(v, bool)
                    and self._in_range(float(v)))
        return tuple(float(v) for v in self._array(value, number, 'an array of numbers'))

    def _string_array(self, value):
        def text(v):
            return isinstance(v, str) and len(v) <= self.max_chars and (
                not self.choices or v in self.choices)
        items = self._array(value, text, 'an array of strings')
        if self.choices and (not items or len(set(items)) != len(items)):
            self._refuse(value, 'a non-empty array of strings')
        return items

    # ------------------------------------------------------------ what rclpy is given

    def default_value(self, current=(0.0, 0.0, 0.0)):
        """The declared default as rclpy takes it; `current`: the description files' water
        current (m/s), for a FROM_ARM default."""
        if self.default is FROM_ARM:
            return [float(v) for v in current]
        return list(self.default) if isinstance(self.default, tuple) else self.default

    def descriptor(self):
        """The ParameterDescriptor (description with unit, range, constraints, read-only).
        Dynamically typed: rclpy would refuse an integer for a double; `check` is strict."""
        unit = f' [{self.unit}]' if self.unit else ''
        desc = ParameterDescriptor(name=self.name, description=f'{self.description}{unit}',
                                   read_only=self.read_only, dynamic_typing=True,
                                   additional_constraints=self.constraints())
        if self.range is not None and self.off is None and self.type == 'double':
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(self.range[0]), to_value=float(self.range[1]), step=0.0)]
        if self.range is not None and self.off is None and self.type == 'integer':
            desc.integer_range = [IntegerRange(from_value=int(self.range[0]),
                                               to_value=int(self.range[1]), step=1)]
        return desc


def _p(*args, **kwargs):
    return Param(*args, **kwargs)


_RELIABILITY = ('QoS reliability of the {} subscription: best_effort (matches reliable and '
                'best-effort publishers) or reliable (matches reliable publishers only)')
_MOUNT = ('pose of the arm base in the {} [x, y, z, roll, pitch, yaw] (m, rad, URDF rpy); [] = '
          'the URDF frame named by the message\'s {}')

# The declaration, in the order of --help, config/monitor.yaml and docs/node.md.
PARAMETERS = (
    # --- the arm (docs/urdf.md): every one read-only
    _p('arm_file', 'string', DEFAULT_ARM_FILE, 'arm file (D-H YAML); a relative path is looked '
       'up in the package share directory, then the working directory', 'arm', read_only=True),
    _p('robot_description', 'string', '', 'URDF XML of the arm (the string '
       'robot_state_publisher is given); with hydrodynamics_file, instead of arm_file', 'arm',
       read_only=True, max_chars=2 ** 31),
    _p('hydrodynamics_file', 'string', '', 'hydrodynamics file (YAML) of the robot_description '
       'arm; a relative path is looked up like arm_file', 'arm', read_only=True),
    _p('base_link', 'string', '', "first link of the robot_description chain; empty = the "
       "hydrodynamics file's chain.base_link, else the URDF root", 'arm', read_only=True),
    _p('tip_link', 'string', '', "end-effector link of the robot_description chain; empty = the "
       "hydrodynamics file's chain.tip_link, else the only leaf link", 'arm', read_only=True),
    _p('robot_description_source', 'string', 'parameter', 'where the URDF of the '
       'robot_description route comes from: parameter (robot_description, or arm_file when '
       'that is empty) or topic (the robot_description topic, std_msgs/String, transient local '
       'as robot_state_publisher publishes it; the node waits for it and rebuilds the arm when '
       'it changes; needs hydrodynamics_file)', 'arm', choices=DESCRIPTION_SOURCES,
       read_only=True),
    _p('joint_state_names', 'string_array', (), 'JointState names of the arm\'s joints as '
       '"<JointState name>=<joint name>" strings, e.g. ["axis_e=r5m_joint5"] (a driver\'s '
       'names); added to a hydrodynamics file\'s joint_names', 'arm', read_only=True),
    _p('strict_description', 'bool', False, 'make the robot_description reader\'s warnings '
       '(elements and attributes that urdfdom ignores, identical duplicates) errors that stop '
       'the node at start-up', 'arm', read_only=True),
    # --- the tick thread
    _p('rate_hz', 'double', 100.0, 'evaluation and publication rate', 'tick', 'Hz',
       (0.1, 2000.0)),
    _p('tick_wait', 'string', 'sleep', 'how the tick thread waits for the next tick: sleep (until '
       '0.3 ms before the deadline, then polls the input), or spin (polls all the time and '
       'keeps one core busy: the lowest latency; use it above ~500 Hz)', 'tick', choices=WAITS),
    _p('cpu_affinity', 'integer', -1, "CPU number the tick thread runs on (the other threads "
       "keep the process's CPUs); -1 = the process's CPUs", 'tick', range=(-1, MAX_CPU),
       form=cpu_number),
    _p('realtime_priority', 'integer', 0, 'SCHED_FIFO priority of the tick thread alone, as '
       "ros2_control's realtime_tools set it (the executor and the other threads keep normal "
       'priority); 0 = normal scheduling (SCHED_OTHER). Where the system refuses (no CAP_SYS_NICE '
       'and an rtprio limit below it) one log line says how to allow it (limits.conf, ulimit -r) '
       'and the thread runs at normal priority; the diagnostics say which policy it has '
       '(tick_policy). With tick_wait spin give it a core of its own (cpu_affinity)', 'tick',
       range=(0, 99)),
    _p('lock_memory', 'bool', False, "lock the process's memory in RAM at start-up (mlockall), "
       "as realtime_tools' lock_memory does: no page faults from swapped-out pages on the hot "
       'path; where the memlock limit refuses it, one log line says how to allow it', 'tick',
       read_only=True),
    # --- the joint_states input
    _p('joint_states_reliability', 'string', 'best_effort', _RELIABILITY.format('joint_states')
       + " (ros2_control's broadcaster, drivers and simulators are reliable)", 'inputs',
       choices=RELIABILITIES, read_only=True),
    # --- outputs
    _p('base_frame', 'string', '', 'frame of the ellipsoid markers; empty = the arm\'s '
       'base_frame', 'outputs', form=frame_id),
    _p('media', 'string_array', MEDIA, 'media to publish', 'outputs', choices=MEDIA),
    _p('ellipsoids', 'string_array', ELLIPSOIDS, 'ellipsoid kinds to publish', 'outputs',
       choices=ELLIPSOIDS),
    _p('marker_scale', 'double', 0.002, 'metres drawn per m/s^2 of ellipsoid semi-axis',
       'outputs', 'm per m/s^2', (1e-9, 1e3)),
    _p('marker_angular_scale', 'double', 0.002, 'metres drawn per rad/s^2 of the ellipsoids\' '
       'projections onto the angular task rows (rx, ry, rz), drawn at the tool', 'outputs',
       'm per rad/s^2', (1e-9, 1e3)),
    _p('marker_rate_hz', 'double', 30.0, 'ellipsoid MarkerArray rate (markers go out with '
       'every tick at most; 0 = every tick)', 'outputs', 'Hz', (0.0, 2000.0)),
    # --- diagnostics
    _p('diagnostics_rate_hz', 'double', 10.0, '/diagnostics rate while the level stays the '
       'same (a level change is published at once; 0 = every tick)', 'diagnostics', 'Hz',
       (0.0, 2000.0)),
    # --- the water
    _p('water_current', 'double_array', FROM_ARM, 'water velocity [x, y, z] in the base frame; '
       'the water_current topic overrides it; default: the arm description\'s', 'evaluation',
       'm/s', lengths=(3,)),
    _p('warn_measure', 'double', 0.0, 'diagnostics WARN below this scaled water measure (0 = '
       'off)', 'diagnostics', '(m/s^2)^m', (0.0, 1e300)),
    _p('error_measure', 'double', 0.0, 'diagnostics ERROR below this scaled water measure (0 = '
       'off; at most warn_measure)', 'diagnostics', '(m/s^2)^m', (0.0, 1e300)),
    _p('warn_guaranteed_acceleration', 'double', -math.inf, 'diagnostics WARN below this '
       'guaranteed water acceleration of the capability set (may be negative; -.inf = off)',
       'diagnostics', 'm/s^2', (-1e300, 1e300), off=-math.inf),
    _p('error_guaranteed_acceleration', 'double', -math.inf, 'diagnostics ERROR below this '
       'guaranteed water acceleration (-.inf = off; at most the warning level)', 'diagnostics',
       'm/s^2', (-1e300, 1e300), off=-math.inf),
    _p('warn_guaranteed_angular_acceleration', 'double', -math.inf, 'diagnostics WARN below '
       'this guaranteed water angular acceleration of the capability set (tasks with rx, ry, rz '
       'rows; may be negative; -.inf = off)', 'diagnostics', 'rad/s^2', (-1e300, 1e300),
       off=-math.inf),
    _p('error_guaranteed_angular_acceleration', 'double', -math.inf, 'diagnostics ERROR below '
       'this guaranteed water angular acceleration (-.inf = off; at most the warning level)',
       'diagnostics', 'rad/s^2', (-1e300, 1e300), off=-math.inf),
    _p('home_position', 'double_array', (), "the arm's home pose, one value per joint in "
       "joint order ([] = every joint at 0): warn_ and error_fraction_of_home are fractions of "
       'the still-water guaranteed acceleration there (computed at start-up and for each new '
       'arm, logged)', 'diagnostics', 'rad | m', (-1e4, 1e4)),
    _p('warn_fraction_of_home', 'double', 0.25, 'diagnostics WARN below this fraction of the '
       'guaranteed water acceleration at home_position, still (0 = off; where that is not '
       'positive, off, and logged)', 'diagnostics', '', (0.0, 1.0)),
    _p('error_fraction_of_home', 'double', 0.05, 'diagnostics ERROR below this fraction of the '
       'guaranteed water acceleration at home_position (0 = off; at most warn_fraction_of_home)',
       'diagnostics', '', (0.0, 1.0)),
    _p('stale_timeout_s', 'double', 0.5, 'diagnostics STALE and markers deleted when no valid '
       'JointState arrived for this long', 'diagnostics', 's', (1e-3, 3600.0)),
    # --- plausibility of the inputs (inputs.joint_states.InputLimits says why these defaults;
    # the upper ends are the compiled core's own input bounds)
    _p('max_joint_position', 'double', DEFAULT_LIMITS.joint_position, 'a JointState with an '
       'arm joint position beyond +-this is rejected as implausible', 'inputs', 'rad | m',
       (1e-3, INPUT_BOUNDS['q'])),
    _p('max_joint_speed', 'double', DEFAULT_LIMITS.joint_speed, 'a JointState with an arm '
       'joint velocity beyond +-this, given or by differencing positions, is rejected as '
       'implausible', 'inputs', 'rad/s | m/s', (1e-3, INPUT_BOUNDS['qd'])),
    _p('max_water_current', 'double', DEFAULT_LIMITS.water_current, 'a water current (topic or '
       'parameter) with a component beyond +-this is refused', 'inputs', 'm/s',
       (0.0, INPUT_BOUNDS['current'])),
    # --- the vehicle's motion (docs/node.md, "A moving vehicle"): topics and QoS are fixed
    # at start-up (as joint_states_reliability is); mounts, timeouts, limits, cutoff may change
    _p('imu_topic', 'string', '', 'sensor_msgs/Imu topic of the vehicle (attitude -> gravity in '
       'the arm base, angular velocity, specific force -> acceleration); empty = not used',
       'vehicle', read_only=True, form=topic_name),
    _p('odometry_topic', 'string', '', 'nav_msgs/Odometry topic of the vehicle (twist in '
       'child_frame_id, REP 105; attitude when there is no IMU); empty = not used', 'vehicle',
       read_only=True, form=topic_name),
    _p('imu_qos_reliability', 'string', 'best_effort', _RELIABILITY.format('imu'), 'vehicle',
       choices=RELIABILITIES, read_only=True),
    _p('odometry_qos_reliability', 'string', 'best_effort', _RELIABILITY.format('odometry'),
       'vehicle', choices=RELIABILITIES, read_only=True),
    _p('imu_timeout_s', 'double', DEFAULT_TIMEOUT_S, 'an IMU sample older than this (by stamp, '
       'at the JointState stamp) is stale: diagnostics WARN, the odometry alone or a still '
       'base', 'vehicle', 's', (1e-3, 3600.0)),
    _p('odometry_timeout_s', 'double', DEFAULT_TIMEOUT_S, 'an odometry sample older than this '
       '(by stamp) is stale: diagnostics WARN, the IMU alone or a still base', 'vehicle', 's',
       (1e-3, 3600.0)),
    _p('imu_mount', 'double_array', (), _MOUNT.format('IMU frame', 'frame_id'), 'vehicle',
       'm, rad', (-100.0, 100.0), lengths=(0, 6)),
    _p('odometry_mount', 'double_array', (), _MOUNT.format('odometry child frame',
                                                           'child_frame_id'), 'vehicle',
       'm, rad', (-100.0, 100.0), lengths=(0, 6)),
    _p('vehicle_cutoff_hz', 'double', DEFAULT_CUTOFF_HZ, 'low-pass cutoff of the vehicle '
       'accelerations (first order; 0 = no filter)', 'vehicle', 'Hz', (0.0, 1000.0)),
    _p('max_vehicle_speed', 'double', DEFAULT_VEHICLE_LIMITS.max_speed, 'an odometry message '
       'whose linear twist is faster than this is refused as implausible', 'vehicle', 'm/s',
       (0.0, 100.0), open_low=True),
    _p('max_vehicle_angular_speed', 'double', DEFAULT_VEHICLE_LIMITS.max_angular_speed,
       'an IMU or odometry message turning faster than this is refused as implausible (35: the '
       'full scale of a 2000 deg/s gyro)', 'vehicle', 'rad/s', (0.0, 100.0), open_low=True),
    _p('max_vehicle_acceleration', 'double', DEFAULT_VEHICLE_LIMITS.max_acceleration,
       'an IMU message whose specific force is beyond this is refused as implausible; an '
       'acceleration differenced from the odometry beyond it is not used', 'vehicle', 'm/s^2',
       (0.0, 1e4), open_low=True),
    _p('max_vehicle_angular_acceleration', 'double',
       DEFAULT_VEHICLE_LIMITS.max_angular_acceleration, 'an angular acceleration differenced '
       'from two angular velocities beyond this is not used (two samples a microsecond apart)',
       'vehicle', 'rad/s^2', (0.0, 1e4), open_low=True),
    # --- plans checked before they run (docs/node.md, "Plans"): fixed at start-up
    _p('plan_topic', 'string', '', 'trajectory_msgs/JointTrajectory topic whose plans are '
       'checked against the torque limits (e.g. a joint_trajectory_controller\'s '
       'joint_trajectory); empty = off', 'inputs', read_only=True, form=topic_name),
)
BY_NAME = {p.name: p for p in PARAMETERS}
assert len(BY_NAME) == len(PARAMETERS)
ARM_PARAMETERS = tuple(p.name for p in PARAMETERS if p.part == 'arm')


def checked(values):
    """{name: checked value} of a {name: raw value} map (see Param.check); ParameterError for
    the first bad one, in declaration order."""
    return {name: BY_NAME[name].check(value) for name, value in
            sorted(values.items(), key=lambda item: list(BY_NAME).index(item[0]))}


def nearest(name, names=None):
    """The declared name closest to `name` (for 'did you mean'), or None if none is close."""
    import difflib
    close = difflib.get_close_matches(name, list(names or BY_NAME), n=1, cutoff=0.6)
    return close[0] if close else None


def shown_default(param):
    """The default as --help and the docs show it."""
    if param.default is FROM_ARM:
        return "the arm description's"
    if isinstance(param.default, tuple):
        return f'[{", ".join(map(str, param.default))}]'
    if isinstance(param.default, bool):
        return 'true' if param.default else 'false'
    if isinstance(param.default, str):
        return repr(param.default)
    return '-.inf' if param.default == -math.inf else f'{param.default!r}'


def help_lines():
    """(name, text) of every parameter for --help: type, default, unit, constraints,
    read-only, then the description."""
    out = []
    for p in PARAMETERS:
        facts = [p.type, f'default {shown_default(p)}']
        if p.unit:
            facts.append(p.unit)
        if p.constraints():
            facts.append(p.constraints())
        if p.read_only:
            facts.append('read-only')
        out.append((p.name, f'{p.name} ({"; ".join(facts)}): {p.description}'))
    return out
