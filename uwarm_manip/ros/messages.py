"""The monitor's output for one evaluated state: (topic, ROS message) pairs.

The live node publishes exactly what `build_messages` returns and the bag tools write the same,
so a replayed bag can be compared topic by topic with a recorded live run. Nothing here creates
a node: it is plain message construction from a single-sample `Evaluation`; the topics and what
goes on them are named in `uwarm_manip.ros.topics`.
"""
import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from std_msgs.msg import Float64
from visualization_msgs.msg import Marker, MarkerArray

from ..inputs.joint_states import time_to_seconds
from ..model.outputs import DIAGNOSTICS, diagnostic_text, diagnostic_value, scalar_values
from ..model.zonotope import zonogon_polygon, zonotope_triangles
from .markers import (
    ARROW_HEAD_M,
    ARROW_SHAFT_M,
    CAPABILITY_COLOURS,
    COLOURS,
    LINE_WIDTH_M,
    TEXT_HEIGHT_M,
    _task_parts,
    ellipsoid_diameters,
    ellipsoid_rotation,
    embed,
    measure_unit,
    rotation_to_quaternion,
)
from .status import (
    LEVEL_NAMES,
    _status_values,
    diagnostic_level,
    vehicle_level,
)
from .status import MonitorStatus as MonitorStatus  # the builders' input, re-exported
from .topics import DIAGNOSTICS_TOPIC, markers_topic, scalar_topic

# ---------------------------------------------------------------- diagnostics


_DIAGNOSTIC_SCALARS = tuple(r for r in DIAGNOSTICS if r.index is not None)


def _evaluation_values(evaluation):
    """Diagnostics values: the joint names, then every diagnostics entry of the table of
    outputs (`model.outputs.DIAGNOSTICS`: the state, the scalars and the vectors behind them)."""
    numbers = iter(scalar_values(evaluation, _DIAGNOSTIC_SCALARS).tolist())
    values: list[tuple[str, object]] = [('joint_names', ','.join(evaluation.joint_names))]
    values += [(r.key, diagnostic_value(r, evaluation.view(r.field) if r.index is None
                                        else next(numbers))) for r in DIAGNOSTICS]
    return values


def _diagnostics(stamp, config, level, message, values):
    status = DiagnosticStatus(level=level, name=config.status_name,
                              message=message, hardware_id=config.hardware_id,
                              values=[KeyValue(key=k, value=diagnostic_text(v))
                                      for k, v in values])
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp
    return array


# ---------------------------------------------------------------- markers


def _marker(config, stamp, ns, marker_type, colour):
    marker = Marker(ns=ns, id=0, type=marker_type, action=Marker.ADD)
    marker.header.frame_id = config.base_frame
    marker.header.stamp = stamp
    seconds, nanoseconds = divmod(round(config.marker_lifetime_s * 1e9), 1_000_000_000)
    marker.lifetime.sec, marker.lifetime.nanosec = int(seconds), int(nanoseconds)
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = colour
    marker.pose.orientation.w = 1.0
    return marker


def _delete(config, stamp, ns):
    marker = Marker(ns=ns, id=0, action=Marker.DELETE)
    marker.header.frame_id = config.base_frame
    marker.header.stamp = stamp
    return marker


def _point(vector):
    return Point(x=float(vector[0]), y=float(vector[1]), z=float(vector[2]))


def _projected(ellipsoid, index, whole):
    """(semi-axes, axes (rows), centre) of the projection of {A u : |u| <= 1} onto the task rows
    `index`: {A_R u : |u| <= 1}, from the SVD of A_R = (axes^T diag(semi-axes))[index] (the
    ellipsoid's own fields when `whole`). Each axis is signed as the core signs the
    ellipsoids' (its largest-magnitude component positive; the first of equal ones), so that
    the drawn rotation does not depend on the SVD routine's sign choice."""
    if whole:
        return ellipsoid.semi_axes, ellipsoid.axes, ellipsoid.center
    shape = (np.asarray(ellipsoid.axes).T * np.asarray(ellipsoid.semi_axes))[index]
    left, singular, _ = np.linalg.svd(shape)
    columns = np.arange(left.shape[1])
    left = left * np.where(left[np.argmax(np.abs(left), axis=0), columns] < 0.0, -1.0, 1.0)
    return singular, left.T, np.asarray(ellipsoid.center)[index]


def _ellipsoid_markers(evaluation, stamp, config, medium, kind, label_index):
    """SPHERE (+ ARROW for the shifted kind) per drawn part of the task space (linear rows:
    namespace '<medium>/<kind>'; angular rows: '<medium>/<kind>/angular', both at the tool) and
    one TEXT label, for one ellipsoid."""
    ellipsoid = evaluation.media[medium].ellipsoid(kind)
    parts = _task_parts(evaluation.task_space, config)
    tool = np.asarray(evaluation.ee_position, dtype=float)
    colour = COLOURS[(medium, kind)]
    ns = f'{medium}/{kind}'
    markers = []
    for suffix, index, rows, scale in parts:
        whole = len(index) == len(evaluation.task_space)
        semi_axes, axes, center = _projected(ellipsoid, index, whole)
        centre = tool + embed(center, rows) * scale
        if ellipsoid.saturated:
            shape = _delete(config, stamp, ns + suffix)
        else:
            shape = _marker(config, stamp, ns + suffix, Marker.SPHERE, colour)
            shape.pose.position = _point(centre)
            x, y, z, w = rotation_to_quaternion(ellipsoid_rotation(axes, rows))
            o = shape.pose.orientation
            o.x, o.y, o.z, o.w = float(x), float(y), float(z), float(w)
            size = ellipsoid_diameters(semi_axes, rows, scale)
            shape.scale.x, shape.scale.y, shape.scale.z = (float(v) for v in size)
        markers.append(shape)
        if kind == 'shifted':
            arrow_ns = f'{medium}/shifted/shift{suffix}'
            if np.linalg.norm(centre - tool) > 0.0:
                arrow = _marker(config, stamp, arrow_ns, Marker.ARROW, colour[:3] + (1.0,))
                arrow.points = [_point(tool), _point(centre)]
                arrow.scale.x, arrow.scale.y = ARROW_SHAFT_M, ARROW_HEAD_M
                markers.append(arrow)
            else:
                markers.append(_delete(config, stamp, arrow_ns))
    label = _marker(config, stamp, f'{ns}/label', Marker.TEXT_VIEW_FACING, colour[:3] + (1.0,))
    label.pose.position = _point(tool + [0.0, 0.0, TEXT_HEIGHT_M * 1.5 * (label_index + 1)])
    label.scale.z = TEXT_HEIGHT_M
    label.text = (f'{medium} {kind}: {float(ellipsoid.measure):.4g} '
                  f'{measure_unit(evaluation.task_space)}')
    if ellipsoid.saturated:
        label.text += ' SATURATED'
    markers.append(label)
    return markers


def _capability_marker(evaluation, stamp, config, medium):
    """The capability zonotope's projections at the tool point, one per drawn part of the task
    space (linear rows: namespace '<medium>/capability', `marker_scale` metres per m/s^2;
    angular rows: '<medium>/capability/angular', `marker_angular_scale` metres per rad/s^2): a
    TRIANGLE_LIST mesh of its parallelogram faces (three rows) or a LINE_STRIP polygon (two
    rows; one row: DELETE). A zonotope's projection is the zonotope of the projected centre
    and generators."""
    capability = evaluation.media[medium].capability
    tool = np.asarray(evaluation.ee_position, dtype=float)
    colour = CAPABILITY_COLOURS[medium]
    markers = []
    for suffix, index, rows, scale in _task_parts(evaluation.task_space, config):
        ns = f'{medium}/capability{suffix}'
        center = np.asarray(capability.center)[index]
        generators = np.asarray(capability.generators)[:, index]
        if len(rows) == 3:
            marker = _marker(config, stamp, ns, Marker.TRIANGLE_LIST, colour)
            corners = zonotope_triangles(center, generators).reshape(-1, 3)
            marker.scale.x = marker.scale.y = marker.scale.z = 1.0
        elif len(rows) == 2:
            marker = _marker(config, stamp, ns, Marker.LINE_STRIP, colour[:3] + (1.0,))
            corners = zonogon_polygon(center, generators)
            marker.scale.x = LINE_WIDTH_M
        else:
            markers.append(_delete(config, stamp, ns))
            continue
        vertices = np.zeros((len(corners), 3))
        vertices[:, rows] = corners
        placed = tool + vertices * scale
        marker.points = [Point(x=x, y=y, z=z) for x, y, z in placed.tolist()]
        markers.append(marker)
    return markers


def marker_array(evaluation, stamp, config):
    """The MarkerArray of one state: per selected medium and kind a SPHERE (namespace
    '<medium>/<kind>', DELETE when saturated), for 'shifted' an ARROW from the tool point to the
    shifted centre ('<medium>/shifted/shift'), and a TEXT label ('<medium>/<kind>/label'); per
    medium the capability zonotope ('<medium>/capability'). Angular task rows add the
    projections onto them, in namespaces ending '/angular'."""
    markers = []
    pairs = [(m, k) for m in config.media for k in config.ellipsoids]
    for index, (medium, kind) in enumerate(pairs):
        markers += _ellipsoid_markers(evaluation, stamp, config, medium, kind, index)
    for medium in config.media:
        markers += _capability_marker(evaluation, stamp, config, medium)
    return MarkerArray(markers=markers)


def delete_all_markers(stamp, config):
    """A MarkerArray that clears every marker of the display (DELETEALL)."""
    marker = Marker(action=Marker.DELETEALL)
    marker.header.frame_id = config.base_frame
    marker.header.stamp = stamp
    return MarkerArray(markers=[marker])


# ---------------------------------------------------------------- the interface


def _check_sample(evaluation, config):
    if evaluation.q.ndim != 1:
        raise ValueError('build_messages takes a single-sample Evaluation (use .sample(k))')
    planar = len(evaluation.task_space) < 3
    if planar != config.planar:
        raise ValueError(f'OutputConfig.planar is {config.planar} but the task space is '
                         f'{"".join(evaluation.task_space)}')


def measure_messages(evaluation, config):
    """[(topic, std_msgs/Float64)] of the configured scalars of one state; an undefined
    optional value (NaN) is not published."""
    _check_sample(evaluation, config)
    scalars = config.topic_scalars
    return [(scalar_topic(config, scalar.key), Float64(data=float(value)))
            for scalar, value in zip(scalars, scalar_values(evaluation, scalars).tolist())
            if value == value]


def diagnostics_message(evaluation, stamp, config, status, level, text):
    """(/diagnostics, DiagnosticArray) of one state with its `level` and `text` (from
    `diagnostic_level`), stamped with the JointState `stamp`, with the input bookkeeping
    `status` (MonitorStatus)."""
    _check_sample(evaluation, config)
    values = [('stamp', time_to_seconds(stamp)), ('level', LEVEL_NAMES[level])]
    values += _evaluation_values(evaluation) + _status_values(status)
    return DIAGNOSTICS_TOPIC, _diagnostics(stamp, config, level, text, values)


def marker_message(evaluation, stamp, config):
    """(~/ellipsoids, MarkerArray) of one state (see `marker_array`)."""
    _check_sample(evaluation, config)
    return markers_topic(config), marker_array(evaluation, stamp, config)


def build_messages(evaluation, stamp, config, status, markers=True):
    """Every message of one tick in `output_topics` order, as the node publishes them when its
    rate limits let everything out (the bag tools write exactly these): the measures, the
    diagnostics (`status`: MonitorStatus) and, with `markers`, the MarkerArray; `stamp`
    (builtin_interfaces/Time) is the JointState stamp."""
    _check_sample(evaluation, config)
    level, text = diagnostic_level(evaluation, config)
    level, text = vehicle_level(level, text, status)
    out = measure_messages(evaluation, config)
    out.append(diagnostics_message(evaluation, stamp, config, status, level, text))
    if markers:
        out.append(marker_message(evaluation, stamp, config))
    return out


def _without_state(stamp, config, status, level, message, extra=(), delete_markers=True):
    """Diagnostics with no evaluated state (the input counts, and `extra` values) and, with
    `delete_markers`, a DELETEALL MarkerArray."""
    values = [('stamp', time_to_seconds(stamp)), ('level', LEVEL_NAMES[level]),
              ('age_s', status.age_s)] + _status_values(status) + list(extra)
    out = [(DIAGNOSTICS_TOPIC, _diagnostics(stamp, config, level, message, values))]
    if delete_markers:
        out.append((markers_topic(config), delete_all_markers(stamp, config)))
    return out


def stale_messages(stamp, config, status, delete_markers=True):
    """[(topic, message)] when no valid JointState arrived within the stale timeout: STALE
    diagnostics (with the input counts) and, with `delete_markers` (the node: once per stale
    episode), a DELETEALL MarkerArray. `stamp` is the time of the check (node clock)."""
    if status.waiting_for:
        return _without_state(stamp, config, status, DiagnosticStatus.STALE,
                              f'waiting for {status.waiting_for} ({status.age_s:.3g} s)',
                              [('waiting_for', status.waiting_for), ('ignored', status.ignored)],
                              delete_markers)
    return _without_state(stamp, config, status, DiagnosticStatus.STALE,
                          f'no valid JointState for {status.age_s:.3g} s '
                          f'(stale_timeout_s {config.stale_timeout_s:.3g})',
                          delete_markers=delete_markers)


def failure_messages(stamp, config, status):
    """[(topic, message)] when a tick failed (`status.tick_errors` so far, the last one's
    error `status.last_tick_error`): ERROR diagnostics naming the failure and the count, and a
    DELETEALL MarkerArray (the drawn ellipsoids are no longer the state's). `stamp`: node
    clock."""
    return _without_state(stamp, config, status, DiagnosticStatus.ERROR,
                          f'evaluation failed ({status.tick_errors} tick(s) so far): '
                          f'{status.last_tick_error}')
