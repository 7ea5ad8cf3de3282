"""The monitor's outputs as names: what it publishes, on which topics, with which types.

Plain configuration (no message classes are imported here), shared by the node, the bag tools
(replay writes the node's topics, check reads them) and the tests. Topics (`~` is the node's
fully qualified name, as rclpy resolves `~/`: `/manipulability_monitor` by default,
`/rov/manipulability_monitor` under `-r __ns:=/rov`, `/arm_monitor` under
`-r __node:=arm_monitor`; the node fills `OutputConfig.node_name` / `namespace` from its
resolved name, so every output follows a remapped name or namespace):
  ~/<key>              std_msgs/Float64 for every `topic` scalar of `uwarm_manip.model.outputs`
                       (the core's one table of outputs; docs/node.md lists them) of the
                       selected media and ellipsoid kinds and the figures the task space has
                       (guaranteed_angular_acceleration, max_angular_deceleration: tasks with
                       angular rows); an optional one is not published while it is undefined
  /diagnostics         diagnostic_msgs/DiagnosticArray
  ~/ellipsoids         visualization_msgs/MarkerArray
Measures are in the units of the ellipsoid's volume (product of semi-axes, (m/s^2)^m).
"""
from dataclasses import dataclass

import numpy as np

from ..model.outputs import ELLIPSOIDS, MEDIA, selected
from .errors import ParameterError

NODE_NAME = 'manipulability_monitor'            # the node's default name
STATUS_TASK = 'manipulability'                   # its DiagnosticStatus is '<node FQN>: <task>'
DIAGNOSTICS_TOPIC = '/diagnostics'
FLOAT64 = 'std_msgs/msg/Float64'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
MARKER_ARRAY = 'visualization_msgs/msg/MarkerArray'


def _choices(name, values, allowed):
    values = tuple(values)
    unknown = [v for v in values if v not in allowed]
    if unknown or len(set(values)) != len(values):
        raise ParameterError(f'{name}: must be distinct values from {", ".join(allowed)}, '
                         f'got {list(values)}')
    return tuple(v for v in allowed if v in values)        # canonical order


@dataclass(frozen=True)
class OutputConfig:
    """What the monitor publishes and how. base_frame: frame of the markers (the arm's base);
    media / ellipsoids: which measures and markers to publish (order is canonical); marker_scale:
    metres drawn per m/s^2; warn_measure / error_measure: diagnostic thresholds on the scaled
    water measure (level WARN / ERROR below them; 0 disables); warn_guaranteed_acceleration /
    error_guaranteed_acceleration: the same on the water capability's guaranteed acceleration
    (m/s^2, may be negative; -inf disables); warn_guaranteed_angular_acceleration /
    error_guaranteed_angular_acceleration: the same on its guaranteed angular acceleration
    (rad/s^2; tasks with angular rows); marker_angular_scale: metres drawn per rad/s^2 of the
    projections onto angular task rows; task_space: the arm's task rows (which capability
    figures exist); planar: the task space is a plane
    (flat ellipses); node_name / namespace: the node's resolved name and ROS namespace ('' or
    '/ns'), which make the topic prefix and the diagnostics status name; hardware_id: the
    diagnostics' hardware id (the arm name); stale_timeout_s: used in the STALE message;
    marker_lifetime_s: how long a display keeps a marker without a newer one (s; 0 = forever,
    as replayed bags have them)."""
    base_frame: str = 'base_link'
    node_name: str = NODE_NAME
    media: tuple[str, ...] = MEDIA
    ellipsoids: tuple[str, ...] = ELLIPSOIDS
    marker_scale: float = 0.002
    warn_measure: float = 0.0
    error_measure: float = 0.0
    warn_guaranteed_acceleration: float = -np.inf
    error_guaranteed_acceleration: float = -np.inf
    warn_guaranteed_angular_acceleration: float = -np.inf
    error_guaranteed_angular_acceleration: float = -np.inf
    marker_angular_scale: float = 0.002
    task_space: tuple[str, ...] = ('x', 'y', 'z')
    planar: bool = False
    namespace: str = ''
    hardware_id: str = ''
    stale_timeout_s: float = 0.5
    marker_lifetime_s: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, 'media', _choices('media', self.media, MEDIA))
        object.__setattr__(self, 'ellipsoids',
                           _choices('ellipsoids', self.ellipsoids, ELLIPSOIDS))
        if not self.base_frame:
            raise ParameterError('base_frame: must be a non-empty frame id')
        if not np.isfinite(self.marker_scale) or self.marker_scale <= 0.0:
            raise ParameterError(f'marker_scale: must be a positive number of m per m/s^2, '
                             f'got {self.marker_scale}')
        for name in ('warn_measure', 'error_measure'):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0.0:
                raise ParameterError(f'{name}: must be >= 0, got {value}')
        if self.error_measure > self.warn_measure:
            raise ParameterError(f'error_measure ({self.error_measure}) must not exceed '
                             f'warn_measure ({self.warn_measure})')
        if not np.isfinite(self.marker_angular_scale) or self.marker_angular_scale <= 0.0:
            raise ParameterError(f'marker_angular_scale: must be a positive number of m per '
                                 f'rad/s^2, got {self.marker_angular_scale}')
        for name, unit in (('guaranteed_acceleration', 'm/s^2'),
                           ('guaranteed_angular_acceleration', 'rad/s^2')):
            for level in ('warn', 'error'):
                value = getattr(self, f'{level}_{name}')
                if np.isnan(value) or value == np.inf:
                    raise ParameterError(f'{level}_{name}: must be a number of {unit} or -inf '
                                         f'(off), got {value}')
            error, warn = getattr(self, f'error_{name}'), getattr(self, f'warn_{name}')
            if error > warn:
                raise ParameterError(f'error_{name} ({error}) must not exceed warn_{name} '
                                     f'({warn})')
        if self.namespace and not self.namespace.startswith('/'):
            object.__setattr__(self, 'namespace', '/' + self.namespace)
        object.__setattr__(self, 'namespace', self.namespace.rstrip('/'))

    @classmethod
    def for_arm(cls, arm, **overrides):
        """The config of an `Arm`: its base frame, name and planarity, plus `overrides` (`arm`
        None: the defaults, for an arm not known yet)."""
        values = ({'base_frame': arm.base_frame, 'planar': len(arm.task_space) < 3,
                   'task_space': tuple(arm.task_space), 'hardware_id': arm.name}
                  if arm is not None else {})
        values.update(overrides)
        return cls(**values)

    @property
    def prefix(self):
        """The node's fully qualified name, its private topic prefix (what `~` resolves to)."""
        return f'{self.namespace}/{self.node_name}'

    @property
    def status_name(self):
        """The name of the node's DiagnosticStatus: '<fully qualified name>: manipulability'."""
        return status_name(self.prefix)

    @property
    def topic_scalars(self):
        """The scalars published as Float64 (selected media and ellipsoid kinds, capability)."""
        return selected(self.media, self.ellipsoids + ('capability',), topics_only=True,
                        task_space=self.task_space)


def status_name(fully_qualified_name):
    """The DiagnosticStatus name of the monitor node `fully_qualified_name` ('/ns/name')."""
    return f'{fully_qualified_name}: {STATUS_TASK}'


def message_class(type_name):
    """The rclpy message class of a ROS type name 'package/msg/Type' (ImportError,
    AttributeError or ValueError when there is none)."""
    package, _, name = type_name.split('/')
    return getattr(__import__(f'{package}.msg', fromlist=[name]), name)


def scalar_topic(config, key):
    """The Float64 topic of an output key such as 'water/scaled/measure'."""
    return f'{config.prefix}/{key}'


def markers_topic(config):
    return f'{config.prefix}/ellipsoids'


def output_topics(config):
    """Every topic `build_messages` publishes on -> its ROS type name, in publication order."""
    topics = {scalar_topic(config, s.key): FLOAT64 for s in config.topic_scalars}
    topics[DIAGNOSTICS_TOPIC] = DIAGNOSTICS
    topics[markers_topic(config)] = MARKER_ARRAY
    return topics
