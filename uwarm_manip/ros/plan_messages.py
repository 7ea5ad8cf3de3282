"""A serialized JointTrajectory -> the monitor's plan outputs, serialized (issue 22).

Runs in the plan checker's worker process (`plan_checker.py`), so that neither the
deserialization of a large message nor the check holds the node process's GIL: the node only
passes bytes in and publishes the bytes that come back. Outputs (under the node's name `~`):
`~/plan/feasible` (std_msgs/Bool, in water), `~/plan/slowdown` and `~/plan/worst_torque_ratio`
(std_msgs/Float64, in water; slowdown NaN when infeasible at any speed), a `/diagnostics` status
`<node>: plan` (OK feasible in water, WARN it needs a slow-down, ERROR infeasible at any speed
or refused, with the first violation in words), and `~/plan/path` (visualization_msgs/
MarkerArray: the tool path as a LINE_STRIP coloured by the water torque ratio, green 0 ->
yellow 0.5 -> red >= 1, and a sphere at the first violation).
"""
import time
from dataclasses import dataclass, field

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Bool, ColorRGBA, Float64
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from ..inputs.plans import plan_from_message
from ..model.plan import check_plan, verdict
from ..model.spline import PlanError
from .topics import DIAGNOSTICS_TOPIC

STATUS_TASK = 'plan'
PATH_WIDTH_M = 0.006
VIOLATION_DIAMETER_M = 0.03
# The largest serialized plan taken (bytes): 10^4 points of 16 joints with positions,
# velocities and accelerations are ~4 MB.
MAX_PLAN_BYTES = 8 * 1024 * 1024


@dataclass(frozen=True)
class PlanTarget:
    """Where the plan outputs go: the node's fully qualified name (`~`), the markers' frame,
    the diagnostics' hardware id."""
    prefix: str
    base_frame: str
    hardware_id: str

    def topic(self, name):
        return f'{self.prefix}/plan/{name}'

    @property
    def status_name(self):
        return f'{self.prefix}: {STATUS_TASK}'


@dataclass(frozen=True)
class PlanReport:
    """One plan's outcome: level (DiagnosticStatus level), text, outputs [(topic, serialized
    message)], and in water feasible / slowdown / worst ratio (None when refused)."""
    level: int
    text: str
    outputs: list = field(default_factory=list)
    feasible: bool | None = None
    slowdown: float | None = None
    worst_torque_ratio: float | None = None


def _stamp(msg, seconds):
    msg.sec, msg.nanosec = int(seconds), int(round((seconds % 1.0) * 1e9)) % 1_000_000_000


def _diagnostics(target, level, text, values, now):
    status = DiagnosticStatus(level=level, name=target.status_name, message=text,
                              hardware_id=target.hardware_id,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values])
    array = DiagnosticArray(status=[status])
    _stamp(array.header.stamp, now)
    return DIAGNOSTICS_TOPIC, serialize_message(array)


def _colour(ratio):
    """green at 0, yellow at 0.5, red from 1 on (r, g, b, a)."""
    x = float(np.clip(ratio, 0.0, 1.0))
    return (min(1.0, 2.0 * x), min(1.0, 2.0 * (1.0 - x)), 0.0, 1.0)


def _markers(target, check, now):
    strip = Marker(ns='plan_path', id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    strip.header.frame_id = target.base_frame
    _stamp(strip.header.stamp, now)
    strip.pose.orientation.w = 1.0
    strip.scale.x = PATH_WIDTH_M
    ratio = check.media['water'].torque_ratio
    for position, r in zip(check.tool_position, ratio):
        x, y, z = (float(v) for v in position)
        strip.points.append(Point(x=x, y=y, z=z))
        red, green, blue, alpha = _colour(r)
        strip.colors.append(ColorRGBA(r=red, g=green, b=blue, a=alpha))
    strip.color.a = 1.0
    markers = [strip]
    first = check.media['water'].first_violation
    sphere = Marker(ns='plan_violation', id=0, type=Marker.SPHERE,
                    action=Marker.ADD if first is not None else Marker.DELETE)
    sphere.header = strip.header
    sphere.pose.orientation.w = 1.0
    if first is not None:
        x, y, z = (float(v) for v in check.tool_position[first.index])
        sphere.pose.position.x, sphere.pose.position.y, sphere.pose.position.z = x, y, z
        sphere.scale.x = sphere.scale.y = sphere.scale.z = VIOLATION_DIAMETER_M
        sphere.color.r, sphere.color.a = 1.0, 0.8
    markers.append(sphere)
    return target.topic('path'), serialize_message(MarkerArray(markers=markers))


def refused(target, problem, now=None):
    """The report of a plan that was not checked (one line `problem`)."""
    now = time.time() if now is None else now
    text = f'plan refused: {problem}'
    return PlanReport(DiagnosticStatus.ERROR, text,
                      [_diagnostics(target, DiagnosticStatus.ERROR, text, [], now)])


def check_serialized(raw, arm, target, start=None, inputs=None, dt=0.01, source=''):
    """The PlanReport of a serialized JointTrajectory `raw` for `arm`: start (q, qd or None)
    the arm's latest state (None: the first point held), inputs the current, gravity and base
    motion for `check_plan`, dt the sampling step (s). Never raises for a bad plan."""
    now = time.time()
    if len(raw) > MAX_PLAN_BYTES:
        return refused(target, f'message of {len(raw)} bytes, more than the '
                               f'{MAX_PLAN_BYTES} accepted', now)
    try:
        msg = deserialize_message(raw, JointTrajectory)
    except Exception as exc:              # rclpy raises several types on bad bytes
        return refused(target, f'not a JointTrajectory ({type(exc).__name__})', now)
    started = time.perf_counter()
    try:
        plan = plan_from_message(msg, arm)
        check = check_plan(arm, plan, dt=dt, start=start, **(inputs or {}))
    except (PlanError, ValueError) as exc:
        return refused(target, str(exc), now)
    seconds = time.perf_counter() - started
    water, air = check.media['water'], check.media['air']
    text = verdict(check)
    level = (DiagnosticStatus.OK if water.feasible else
             DiagnosticStatus.ERROR if water.slowdown is None else DiagnosticStatus.WARN)
    first = water.first_violation
    values = [('feasible_water', water.feasible), ('feasible_air', air.feasible),
              ('slowdown_water', water.slowdown), ('slowdown_air', air.slowdown),
              ('worst_torque_ratio_water', water.worst.ratio),
              ('worst_torque_ratio_air', air.worst.ratio),
              ('first_violation_water', '' if first is None else
               f'{first.joint} at t = {first.time:.3f} s: {first.ratio:.3f}'),
              ('lowest_guaranteed_acceleration_water',
               water.lowest_guaranteed_acceleration.value),
              ('samples', len(check.time)), ('duration_s', float(check.time[-1])),
              ('velocity_jumps', len(check.samples.velocity_jumps)),
              ('start', 'the latest JointState' if start is not None else
               'the first point held'), ('check_s', f'{seconds:.4f}')]
    if source:
        values.append(('source', source))
    slowdown = float('nan') if water.slowdown is None else water.slowdown
    outputs = [(target.topic('feasible'), serialize_message(Bool(data=bool(water.feasible)))),
               (target.topic('slowdown'), serialize_message(Float64(data=slowdown))),
               (target.topic('worst_torque_ratio'),
                serialize_message(Float64(data=float(water.worst.ratio)))),
               _diagnostics(target, level, text, values, now), _markers(target, check, now)]
    return PlanReport(level, text, outputs, bool(water.feasible), water.slowdown,
                      float(water.worst.ratio))
