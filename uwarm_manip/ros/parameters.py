"""The monitor node's settings: `MonitorSettings` from the values of its parameters.

The parameters themselves (type, default, unit, range, read-only, part) are declared once in
`parameter_table`; `settings_from(values, arm)` checks a complete {name: value} map against that
declaration and builds the settings, or raises `ParameterError('<parameter>: <problem>')`. The
node uses it at start-up and in its parameter callback, so a bad runtime value is refused with
that reason and the old settings stay. Settings are immutable: the node hands a new one over.
"""
import math
from dataclasses import dataclass

import numpy as np

from ..inputs.joint_states import InputLimits
from ..inputs.vehicle import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_TIMEOUT_S,
    DEFAULT_VEHICLE_LIMITS,
    Mount,
    VehicleLimits,
)
from ..model.evaluation import evaluate
from .errors import ParameterError
from .parameter_table import ARM_PARAMETERS, BY_NAME, checked
from .topics import NODE_NAME, OutputConfig

# Markers outlive their publication by this many marker periods (or the stale timeout, if
# longer), so that the ellipsoids vanish when the node dies instead of staying on screen.
MARKER_LIFETIME_PERIODS = 3
VEHICLE_KINDS = ('imu', 'odometry')
# the parameters the settings are made of (the arm's are read by arm_parameters)
SETTINGS_PARAMETERS = tuple(name for name in BY_NAME if name not in ARM_PARAMETERS)


@dataclass(frozen=True)
class VehicleSettings:
    """The vehicle inputs: topics ('' = not used), their QoS reliability (RELIABILITIES),
    staleness limits (s, per input: (('imu', s), ('odometry', s))), mounts ((x, y, z, roll,
    pitch, yaw) of the base in each sensor frame, m and rad; None = from the description by
    frame_id; `mount(kind)` is its inputs.vehicle.Mount), the accelerations' low-pass cutoff
    (Hz) and the plausibility limits of a sample (inputs.vehicle.VehicleLimits, from the
    max_vehicle_* parameters). Settings compare equal when the values are."""
    imu_topic: str = ''
    odometry_topic: str = ''
    imu_reliability: str = 'best_effort'
    odometry_reliability: str = 'best_effort'
    timeout_s: tuple = (('imu', DEFAULT_TIMEOUT_S), ('odometry', DEFAULT_TIMEOUT_S))
    imu_mount: object = None
    odometry_mount: object = None
    cutoff_hz: float = DEFAULT_CUTOFF_HZ
    limits: VehicleLimits = DEFAULT_VEHICLE_LIMITS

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
    realtime_priority (the tick thread's SCHED_FIFO priority, 0 = SCHED_OTHER), lock_memory
    (mlockall at start-up),
    reliability of the joint_states subscription (RELIABILITIES), stale_timeout_s (s),
    water_current (3,) m/s base frame, limits (InputLimits: plausibility of the inputs),
    output (what and how to publish; its guaranteed-acceleration thresholds are those in
    force), vehicle (VehicleSettings), home (HomeFigures, None without an arm), plan_topic
    (JointTrajectory plans checked; '' = off)."""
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
    home: object = None
    plan_topic: str = ''
    realtime_priority: int = 0
    lock_memory: bool = False


def _vehicle(v):
    return VehicleSettings(
        imu_topic=v['imu_topic'], odometry_topic=v['odometry_topic'],
        imu_reliability=v['imu_qos_reliability'],
        odometry_reliability=v['odometry_qos_reliability'],
        timeout_s=tuple((k, v[f'{k}_timeout_s']) for k in VEHICLE_KINDS),
        imu_mount=v['imu_mount'] or None, odometry_mount=v['odometry_mount'] or None,
        cutoff_hz=v['vehicle_cutoff_hz'],
        limits=VehicleLimits(*(v[f'max_vehicle_{name}'] for name in (
            'speed', 'angular_speed', 'acceleration', 'angular_acceleration'))))


def _marker_lifetime(v):
    """The markers' lifetime, s: MARKER_LIFETIME_PERIODS marker periods (tick periods when
    markers go out every tick), at least the stale timeout."""
    rate = v['marker_rate_hz'] or v['rate_hz']
    return max(MARKER_LIFETIME_PERIODS / rate, v['stale_timeout_s'])


@dataclass(frozen=True)
class HomeFigures:
    """The arm's still-water figures at its home pose (`home_position`, rad | m): the
    guaranteed water acceleration there (m/s^2; still joints, still water, still base, the
    arm's gravity) and the diagnostics thresholds derived from it (m/s^2; -inf = off)."""
    q: tuple
    guaranteed: float
    warn: float
    error: float

    def describe(self):
        """One line for the log."""
        at = f'home_position [{", ".join(f"{v:g}" for v in self.q)}]'
        if math.isnan(self.guaranteed):
            return (f'no guaranteed water acceleration at {at}: the task space has no linear '
                    f'rows, so warn_/error_fraction_of_home are off')
        if self.guaranteed <= 0.0:
            return (f'guaranteed water acceleration {self.guaranteed:.4g} m/s^2 at {at}: not '
                    f'positive (a singular or overloaded pose), so warn_/error_fraction_of_home '
                    f'are off; set home_position to a pose the arm works in')
        return (f'guaranteed water acceleration {self.guaranteed:.4g} m/s^2 at {at}, still: '
                f'diagnostics WARN below {self.warn:.4g}, ERROR below {self.error:.4g} m/s^2')


def home_figures(arm, v):
    """HomeFigures of `arm` for the checked values `v` (None without an arm)."""
    if arm is None:
        return None
    q = v['home_position'] or (0.0,) * arm.dof
    if len(q) != arm.dof:
        raise ParameterError(f'home_position: {len(q)} values for arm {arm.name} of {arm.dof} '
                             f'joints ({", ".join(arm.joint_names)})')
    if v['error_fraction_of_home'] > v['warn_fraction_of_home']:
        raise ParameterError(f'error_fraction_of_home ({v["error_fraction_of_home"]:g}) must not '
                             f'exceed warn_fraction_of_home ({v["warn_fraction_of_home"]:g})')
    evaluation = evaluate(arm, np.array(q), np.zeros(arm.dof), current=np.zeros(3))
    figure = evaluation.media['water'].capability.guaranteed_acceleration
    guaranteed = math.nan if figure is None else float(figure)     # None: no linear task rows

    def threshold(fraction):
        return fraction * guaranteed if fraction > 0.0 and guaranteed > 0.0 else -np.inf
    return HomeFigures(tuple(q), guaranteed, threshold(v['warn_fraction_of_home']),
                       threshold(v['error_fraction_of_home']))


def request_checked(parameters):
    """Check a parameter request (rclpy Parameters) beyond the values `settings_from` checks;
    ParameterError for the first problem. Names the table does not declare are rclpy's own
    (use_sim_time: rclpy checks them; undeclared names are refused before, by the node's
    set_parameters_atomically)."""
    # rclpy (7.1) lets set_parameters through for an undeclared name '' (its check
    # any(undeclared names) is False for the name '') and would declare it: refuse it here.
    if any(not p.name for p in parameters):
        raise ParameterError("a parameter name must not be empty ('')")
    # a value of type PARAMETER_NOT_SET deletes (undeclares) a parameter (ros2 param delete):
    # the node needs every one of its parameters
    deleted = [p.name for p in parameters if p.type_ == p.Type.NOT_SET]
    if deleted:
        raise ParameterError(f'{", ".join(deleted)}: parameters of this node cannot be deleted '
                             f'(set a value instead)')
    for p in parameters:                # the arm's too (read-only, but checked)
        if p.name in BY_NAME:
            BY_NAME[p.name].check(p.value)


def settings_from(values, arm, node_name=NODE_NAME, namespace=''):
    """MonitorSettings from a {parameter: value} map (every one of SETTINGS_PARAMETERS, as
    rclpy gives the values), for `arm` (None while the node waits for its robot_description:
    the values are checked all the same) and the node's resolved `node_name` and `namespace`
    (the outputs' topic prefix)."""
    missing = [name for name in SETTINGS_PARAMETERS if name not in values]
    if missing:
        raise ParameterError(f'{missing[0]}: not given')
    v = checked({name: values[name] for name in SETTINGS_PARAMETERS})
    limits = InputLimits(joint_position=v['max_joint_position'],
                         joint_speed=v['max_joint_speed'],
                         water_current=v['max_water_current'])
    water_current = np.array(v['water_current'])
    problem = limits.check_current(water_current, 'the water current')
    if problem:
        raise ParameterError(f'water_current: {problem}')
    home = home_figures(arm, v)
    # the guaranteed-acceleration thresholds in force: the stricter of the absolute parameter
    # and the fraction of the home figure; WARN at least where ERROR is
    error = max(v['error_guaranteed_acceleration'], home.error if home else -np.inf)
    warn = max(v['warn_guaranteed_acceleration'], home.warn if home else -np.inf, error)
    error_angular = v['error_guaranteed_angular_acceleration']
    warn_angular = max(v['warn_guaranteed_angular_acceleration'], error_angular)
    output = OutputConfig.for_arm(
        arm, node_name=node_name, namespace=namespace,
        base_frame=v['base_frame'] or (arm.base_frame if arm else 'base_link'),
        media=v['media'], ellipsoids=v['ellipsoids'], marker_scale=v['marker_scale'],
        warn_measure=v['warn_measure'], error_measure=v['error_measure'],
        warn_guaranteed_acceleration=warn, error_guaranteed_acceleration=error,
        warn_guaranteed_angular_acceleration=warn_angular,
        error_guaranteed_angular_acceleration=error_angular,
        marker_angular_scale=v['marker_angular_scale'],
        stale_timeout_s=v['stale_timeout_s'], marker_lifetime_s=_marker_lifetime(v))
    return MonitorSettings(rate_hz=v['rate_hz'], reliability=v['joint_states_reliability'],
                           tick_wait=v['tick_wait'],
                           cpu=None if v['cpu_affinity'] == -1 else v['cpu_affinity'],
                           marker_rate_hz=v['marker_rate_hz'],
                           diagnostics_rate_hz=v['diagnostics_rate_hz'],
                           stale_timeout_s=v['stale_timeout_s'],
                           water_current=water_current, limits=limits, output=output,
                           vehicle=_vehicle(v), home=home, plan_topic=v['plan_topic'],
                           realtime_priority=v['realtime_priority'],
                           lock_memory=v['lock_memory'])
