"""The monitor node's ROS parameters: declarations (description, range) and strict validation.

`settings_from(values, arm)` turns a complete {name: value} map into `MonitorSettings` or raises
`ParameterError('<parameter>: <problem>')`; the node uses it at start-up and in its parameter
callback, so a bad runtime value is refused with that reason and the old settings stay.
Numbers may be given as integers or floats (YAML `1` or `1.0`).
"""
import math
import os
from dataclasses import dataclass

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor

from ..inputs.joint_states import DEFAULT_LIMITS, InputLimits
from ..inputs.vehicle import DEFAULT_CUTOFF_HZ, DEFAULT_TIMEOUT_S, Mount
from ..model._core import INPUT_BOUNDS
from ..model.evaluation import ELLIPSOIDS, MEDIA
from .topics import NODE_NAME, OutputConfig
from .tick_loop import WAITS
from .errors import ParameterError

DEFAULT_ARM_FILE = 'config/arms/rov_arm_6dof.yaml'
RELIABILITIES = ('reliable', 'best_effort')
# Markers outlive their publication by this many marker periods (or the stale timeout, if
# longer), so that the ellipsoids vanish when the node dies instead of staying on screen.
MARKER_LIFETIME_PERIODS = 3

# name -> (default, description, (min, max) or None, read_only). Defaults None are taken from the
# arm file (base_frame, water_current).
PARAMETERS = {
    'arm_file': (DEFAULT_ARM_FILE, 'arm file (YAML); a relative path is looked up in the '
                 'package share directory, then the working directory', None, True),
    'rate_hz': (100.0, 'evaluation and publication rate, Hz', (0.1, 2000.0), False),
    'tick_wait': ('sleep', 'how the tick thread waits for the next tick: sleep, or spin (polls '
                  'the input and keeps one core busy; on a virtual machine this halves the '
                  'tick time: use it above ~200 Hz)', None, False),
    'joint_states_reliability': ('best_effort', 'QoS reliability of the joint_states '
                                 'subscription: best_effort (matches reliable and best-effort '
                                 'publishers: ros2_control\'s broadcaster, drivers, simulators) '
                                 'or reliable (matches reliable publishers only)', None, True),
    'cpu_affinity': (-1, 'CPU number the tick thread runs on (the other threads keep the '
                     "process's CPUs); -1 = the process's CPUs", None, False),
    'base_frame': ('', 'frame of the ellipsoid markers; empty = the arm file\'s base_frame',
                   None, False),
    'media': (list(MEDIA), 'media to publish: water, air', None, False),
    'ellipsoids': (list(ELLIPSOIDS), 'ellipsoid kinds to publish: inertia_only, scaled, shifted',
                   None, False),
    'marker_scale': (0.002, 'metres drawn per m/s^2 of ellipsoid semi-axis', (1e-9, 1e3), False),
    'marker_angular_scale': (0.002, 'metres drawn per rad/s^2 of the projections onto angular '
                             'task rows (rx, ry, rz)', (1e-9, 1e3), False),
    'marker_rate_hz': (30.0, 'ellipsoid MarkerArray rate, Hz (markers go out with every tick '
                       'at most; 0 = every tick)', (0.0, 2000.0), False),
    'diagnostics_rate_hz': (10.0, '/diagnostics rate while the level stays the same, Hz (a '
                            'level change is published at once; 0 = every tick)', (0.0, 2000.0),
                            False),
    'water_current': (None, 'water velocity [x, y, z] in the base frame, m/s; the '
                      'water_current topic overrides it; default: the arm file\'s', None, False),
    'warn_measure': (0.0, 'diagnostics WARN below this scaled water measure (0 = off)',
                     (0.0, 1e300), False),
    'error_measure': (0.0, 'diagnostics ERROR below this scaled water measure (0 = off)',
                      (0.0, 1e300), False),
    'warn_guaranteed_acceleration': (-math.inf, 'diagnostics WARN below this guaranteed water '
                                     'acceleration of the capability set, m/s^2 (may be negative; '
                                     '-.inf = off)', None, False),
    'error_guaranteed_acceleration': (-math.inf, 'diagnostics ERROR below this guaranteed water '
                                      'acceleration, m/s^2 (-.inf = off)', None, False),
    'warn_guaranteed_angular_acceleration': (-math.inf, 'diagnostics WARN below this guaranteed '
                                             'water angular acceleration (tasks with rx, ry, '
                                             'rz rows), rad/s^2 (-.inf = off)', None, False),
    'error_guaranteed_angular_acceleration': (-math.inf, 'diagnostics ERROR below this '
                                              'guaranteed water angular acceleration, rad/s^2 '
                                              '(-.inf = off)', None, False),
    'stale_timeout_s': (0.5, 'diagnostics STALE and markers deleted when no valid JointState '
                        'arrived for this long, s', (1e-3, 3600.0), False),
    # Plausibility limits of the inputs (inputs.joint_states.InputLimits says why these
    # defaults); the upper ends of the ranges are the compiled core's own input bounds.
    'max_joint_position': (DEFAULT_LIMITS.joint_position, 'a JointState with an arm joint '
                           'position beyond +-this (rad | m) is rejected as implausible',
                           (1e-3, INPUT_BOUNDS['q']), False),
    'max_joint_speed': (DEFAULT_LIMITS.joint_speed, 'a JointState with an arm joint velocity '
                        'beyond +-this (rad/s | m/s), given or by differencing positions, is '
                        'rejected as implausible', (1e-3, INPUT_BOUNDS['qd']), False),
    'max_water_current': (DEFAULT_LIMITS.water_current, 'a water current (topic or parameter) '
                          'with a component beyond +-this (m/s) is refused',
                          (0.0, INPUT_BOUNDS['current']), False),
    # The vehicle's motion (docs/node.md, "A moving vehicle"): topics and QoS are fixed at
    # start-up (as joint_states_reliability is); mounts, timeouts and the cutoff may change.
    'imu_topic': ('', 'sensor_msgs/Imu topic of the vehicle (attitude -> gravity in the arm '
                  'base, angular velocity, specific force -> acceleration); empty = not used',
                  None, True),
    'odometry_topic': ('', 'nav_msgs/Odometry topic of the vehicle (twist in child_frame_id, '
                       'REP 105; attitude when there is no IMU); empty = not used', None, True),
    'imu_qos_reliability': ('best_effort', 'QoS reliability of the imu subscription: '
                            'best_effort (matches both kinds of publishers) or reliable', None,
                            True),
    'odometry_qos_reliability': ('best_effort', 'QoS reliability of the odometry subscription: '
                                 'best_effort (matches both kinds of publishers) or reliable',
                                 None, True),
    'imu_timeout_s': (DEFAULT_TIMEOUT_S, 'an IMU sample older than this (s, by stamp, at the '
                      'JointState stamp) is stale: diagnostics WARN, the odometry alone or a '
                      'still base', (1e-3, 3600.0), False),
    'odometry_timeout_s': (DEFAULT_TIMEOUT_S, 'an odometry sample older than this (s, by stamp) '
                           'is stale: diagnostics WARN, the IMU alone or a still base',
                           (1e-3, 3600.0), False),
    'imu_mount': ([], 'pose of the arm base in the IMU frame [x, y, z, roll, pitch, yaw] (m, '
                  'rad, URDF rpy); [] = the URDF frame named by the message frame_id', None,
                  False),
    'odometry_mount': ([], 'pose of the arm base in the odometry child frame [x, y, z, roll, '
                       'pitch, yaw] (m, rad); [] = the URDF frame named by child_frame_id',
                       None, False),
    'vehicle_cutoff_hz': (DEFAULT_CUTOFF_HZ, 'low-pass cutoff of the vehicle accelerations '
                          '(first order, Hz; 0 = no filter)', (0.0, 1000.0), False),
}
VEHICLE_KINDS = ('imu', 'odometry')
# parameters typed by their value (YAML integers, an empty list), validated here
DYNAMIC = ('water_current', 'warn_guaranteed_acceleration', 'error_guaranteed_acceleration',
           'warn_guaranteed_angular_acceleration', 'error_guaranteed_angular_acceleration',
           'imu_mount', 'odometry_mount')


def descriptor(name):
    """ParameterDescriptor of parameter `name` (description, range, read-only); numbers are
    dynamically typed so that YAML integers are accepted and validated here."""
    default, description, limits, read_only = PARAMETERS[name]
    desc = ParameterDescriptor(name=name, description=description, read_only=read_only)
    if limits is not None:
        desc.additional_constraints = f'{limits[0]:g} <= value <= {limits[1]:g}'
        desc.floating_point_range = [FloatingPointRange(from_value=float(limits[0]),
                                                        to_value=float(limits[1]), step=0.0)]
        desc.dynamic_typing = True
    if name in DYNAMIC:
        desc.dynamic_typing = True
    return desc


def default_value(name, current):
    """The declared default of parameter `name`; `current` is the description files' water
    current (m/s), the water_current default."""
    default = PARAMETERS[name][0]
    if name == 'water_current':
        return [float(v) for v in current]
    return default


@dataclass(frozen=True)
class VehicleSettings:
    """The vehicle inputs: topics ('' = not used), their QoS reliability (RELIABILITIES),
    staleness limits (s, per input: (('imu', s), ('odometry', s))), mounts ((x, y, z, roll,
    pitch, yaw) of the base in each sensor frame, m and rad; None = from the description by
    frame_id; `mount(kind)` is its inputs.vehicle.Mount) and the accelerations' low-pass cutoff
    (Hz). Settings compare equal when the values are."""
    imu_topic: str = ''
    odometry_topic: str = ''
    imu_reliability: str = 'best_effort'
    odometry_reliability: str = 'best_effort'
    timeout_s: tuple = (('imu', DEFAULT_TIMEOUT_S), ('odometry', DEFAULT_TIMEOUT_S))
    imu_mount: object = None
    odometry_mount: object = None
    cutoff_hz: float = DEFAULT_CUTOFF_HZ

    def topic(self, kind):
        return getattr(self, f'{kind}_topic')

    def mount(self, kind):
        pose = getattr(self, f'{kind}_mount')
        return None if pose is None else Mount.from_xyz_rpy(pose[:3], pose[3:])

    @property
    def used(self):
        """The inputs configured ('imu', 'odometry'), in that order."""
        return tuple(kind for kind in VEHICLE_KINDS if self.topic(kind))


@dataclass(frozen=True)
class MonitorSettings:
    """Validated node settings: rate_hz, marker_rate_hz and diagnostics_rate_hz (0 = every
    tick), tick_wait (tick_loop.WAITS), cpu (the tick thread's CPU, None = any),
    reliability of the joint_states subscription (RELIABILITIES), stale_timeout_s (s),
    water_current (3,) m/s base frame, limits (InputLimits: plausibility of the inputs),
    output (what and how to publish), vehicle (VehicleSettings)."""
    rate_hz: float
    tick_wait: str
    cpu: object
    reliability: str
    marker_rate_hz: float
    diagnostics_rate_hz: float
    stale_timeout_s: float
    water_current: np.ndarray
    limits: InputLimits
    output: OutputConfig
    vehicle: VehicleSettings = VehicleSettings()


def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{name}: must be a number, got {value!r}')
    value = float(value)
    limits = PARAMETERS[name][2]
    if not math.isfinite(value) or (limits and not limits[0] <= value <= limits[1]):
        raise ParameterError(f'{name}: must be a number in [{limits[0]:g}, {limits[1]:g}], '
                         f'got {value!r}')
    return value


def _threshold(name, value, unit='m/s^2'):
    """A threshold in `unit`: a number, or -inf for off."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value) \
            or value == math.inf:
        raise ParameterError(f'{name}: must be a number of {unit} or -.inf (off), got {value!r}')
    return float(value)


def _cpu(name, value):
    """A CPU number of this machine, or None for -1."""
    count = os.cpu_count() or 1
    if isinstance(value, bool) or not isinstance(value, int) or not -1 <= value < count:
        raise ParameterError(f'{name}: must be -1 (any) or a CPU number 0..{count - 1}, '
                         f'got {value!r}')
    return None if value == -1 else value


def _choice(name, value, allowed):
    if value not in allowed:
        raise ParameterError(f'{name}: must be one of {", ".join(allowed)}, got {value!r}')
    return value


def _strings(name, value):
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise ParameterError(f'{name}: must be a list of strings, got {value!r}')
    if not value:
        raise ParameterError(f'{name}: must name at least one entry')
    return tuple(value)


def _vector3(name, value):
    try:
        vector = np.array([float(v) for v in value if not isinstance(v, (bool, str))])
    except TypeError:
        raise ParameterError(f'{name}: must be 3 numbers [x, y, z], got {value!r}') from None
    if vector.shape != (3,) or len(value) != 3 or not np.all(np.isfinite(vector)):
        raise ParameterError(f'{name}: must be 3 finite numbers [x, y, z] (m/s), got {value!r}')
    return vector


def _topic(name, value):
    if not isinstance(value, str) or any(c.isspace() for c in value):
        raise ParameterError(f'{name}: must be a topic name (or empty: not used), got {value!r}')
    return value


def _mount(name, value):
    """(x, y, z, roll, pitch, yaw) floats (m, rad) of a mount parameter, or None for [] (rcl
    reads a params file's `[]` as a parameter without a value: None)."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
        raise ParameterError(f'{name}: must be [] or 6 numbers [x, y, z, roll, pitch, yaw] '
                             f'(m, rad), got {value!r}')
    if len(value) == 0:
        return None
    numbers = [v for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if len(value) != 6 or len(numbers) != 6 or not all(math.isfinite(v) for v in numbers):
        raise ParameterError(f'{name}: must be [] or 6 finite numbers [x, y, z, roll, pitch, '
                             f'yaw] (m, rad), got {list(value)!r}')
    return tuple(float(v) for v in numbers)


def _vehicle(values):
    kinds = VEHICLE_KINDS
    return VehicleSettings(
        imu_topic=_topic('imu_topic', values['imu_topic']),
        odometry_topic=_topic('odometry_topic', values['odometry_topic']),
        imu_reliability=_choice('imu_qos_reliability', values['imu_qos_reliability'],
                                RELIABILITIES),
        odometry_reliability=_choice('odometry_qos_reliability',
                                     values['odometry_qos_reliability'], RELIABILITIES),
        timeout_s=tuple((k, _number(f'{k}_timeout_s', values[f'{k}_timeout_s'])) for k in kinds),
        imu_mount=_mount('imu_mount', values['imu_mount']),
        odometry_mount=_mount('odometry_mount', values['odometry_mount']),
        cutoff_hz=_number('vehicle_cutoff_hz', values['vehicle_cutoff_hz']))


def _limits(values):
    return InputLimits(joint_position=_number('max_joint_position', values['max_joint_position']),
                       joint_speed=_number('max_joint_speed', values['max_joint_speed']),
                       water_current=_number('max_water_current', values['max_water_current']))


def _marker_lifetime(values):
    """The markers' lifetime, s: MARKER_LIFETIME_PERIODS marker periods (tick periods when
    markers go out every tick), at least the stale timeout."""
    rate = _number('marker_rate_hz', values['marker_rate_hz']) or _number('rate_hz',
                                                                          values['rate_hz'])
    return max(MARKER_LIFETIME_PERIODS / rate,
               _number('stale_timeout_s', values['stale_timeout_s']))


def settings_from(values, arm, node_name=NODE_NAME, namespace=''):
    """MonitorSettings from a {parameter: value} map (every parameter but arm_file), for `arm`
    (None while the node waits for its robot_description: the values are checked all the same)
    and the node's resolved `node_name` and `namespace` (the outputs' topic prefix)."""
    limits = _limits(values)
    water_current = _vector3('water_current', values['water_current'])
    problem = limits.check_current(water_current, 'the water current')
    if problem:
        raise ParameterError(f'water_current: {problem}')
    if not isinstance(values['base_frame'], str):
        raise ParameterError(f'base_frame: must be a string, got {values["base_frame"]!r}')
    try:
        output = OutputConfig.for_arm(
            arm, node_name=node_name, namespace=namespace,
            base_frame=values['base_frame'] or (arm.base_frame if arm else 'base_link'),
            media=_strings('media', values['media']),
            ellipsoids=_strings('ellipsoids', values['ellipsoids']),
            marker_scale=_number('marker_scale', values['marker_scale']),
            warn_measure=_number('warn_measure', values['warn_measure']),
            error_measure=_number('error_measure', values['error_measure']),
            warn_guaranteed_acceleration=_threshold('warn_guaranteed_acceleration',
                                                    values['warn_guaranteed_acceleration']),
            error_guaranteed_acceleration=_threshold('error_guaranteed_acceleration',
                                                     values['error_guaranteed_acceleration']),
            warn_guaranteed_angular_acceleration=_threshold(
                'warn_guaranteed_angular_acceleration',
                values['warn_guaranteed_angular_acceleration'], 'rad/s^2'),
            error_guaranteed_angular_acceleration=_threshold(
                'error_guaranteed_angular_acceleration',
                values['error_guaranteed_angular_acceleration'], 'rad/s^2'),
            marker_angular_scale=_number('marker_angular_scale', values['marker_angular_scale']),
            stale_timeout_s=_number('stale_timeout_s', values['stale_timeout_s']),
            marker_lifetime_s=_marker_lifetime(values))
    except TypeError as exc:
        raise ParameterError(f'bad parameter type: {exc}') from None
    return MonitorSettings(rate_hz=_number('rate_hz', values['rate_hz']),
                           reliability=_choice('joint_states_reliability',
                                               values['joint_states_reliability'],
                                               RELIABILITIES),
                           tick_wait=_choice('tick_wait', values['tick_wait'], WAITS),
                           cpu=_cpu('cpu_affinity', values['cpu_affinity']),
                           marker_rate_hz=_number('marker_rate_hz', values['marker_rate_hz']),
                           diagnostics_rate_hz=_number('diagnostics_rate_hz',
                                                       values['diagnostics_rate_hz']),
                           stale_timeout_s=output.stale_timeout_s,
                           water_current=water_current, limits=limits, output=output,
                           vehicle=_vehicle(values))
