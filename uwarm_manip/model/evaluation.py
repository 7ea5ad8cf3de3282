"""The one evaluation core: states (one sample or a batch) -> an `Evaluation` record.

Every front end (CLI, node, bag replay, paper figures) calls `evaluate`. The compiled core
writes each sample into one contiguous row of float64 (`CompiledModel.fields` says where each
result lives); the record's attributes are read-only numpy views into that buffer, made when
first read, so building a record costs nothing beyond the evaluation itself. A batch runs the
same per-sample routine as a single sample: batch and single results are the same bits.

Shapes (n joints, m task rows, a leading N for a batch): q, qd (n,) rad | m and rad/s | m/s;
current, gravity (3,) m/s and m/s^2, base frame; base_twist, base_accel (6,); ee_position
(3,) m, base frame; J (m, n), the task rows (`task_space`: x, y, z m/s and rx, ry, rz rad/s
per unit qd) of the tool's geometric Jacobian in the base frame; Jdot_qd (m,) m/s^2 | rad/s^2;
kinematic_measure (). Per medium
(`media['water' | 'air']`): M (n, n); C = C(q, qd) qd, D, G, F and bias = C + D + G + F (n,),
N m | N; vehicle_bias (n,) the part of the bias due to the base's motion (C + D minus their
still-base values; 0 for a still base) and vehicle_bias_fraction () its largest share of a
joint's torque limit; the ellipsoids inertia_only, scaled, shifted (task coordinates: m/s^2 on
linear rows, rad/s^2 on angular rows) and the capability zonotope (docs/model.md).
"""
from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..description.arm import Arm
from .compiled import CompiledModel, compiled_model
from .errors import StateError

MEDIA = ('water', 'air')
ELLIPSOIDS = ('inertia_only', 'scaled', 'shifted')
DRAG_MODELS = ('exact', 'paper')
# Batches of at least this many samples per thread are split over threads (thread start-up
# costs about as much as evaluating a few hundred samples).
SAMPLES_PER_THREAD = 512


class _View:
    """A field of a record: the buffer's view at `<record prefix><key>`."""

    def __init__(self, key, kind='array'):
        self.key, self.kind = key, kind

    def __set_name__(self, owner, name):
        self.__doc__ = f'{name}: buffer field {self.key!r}'

    def __get__(self, record, owner=None):
        if record is None:
            return self
        value = record._evaluation.view(record._prefix + self.key)
        if self.kind == 'flag':
            return value != 0.0
        if self.kind == 'optional' and np.ndim(value) == 0:
            return None if math.isnan(value) else value
        return value


class _Part:
    """A part of an Evaluation (a medium, an ellipsoid, the capability) under a name prefix."""
    __slots__ = ('_evaluation', '_prefix')

    def __init__(self, evaluation, prefix):
        self._evaluation, self._prefix = evaluation, prefix

    def __repr__(self):
        return f'<{type(self).__name__} {self._prefix.rstrip("/")}>'


class Ellipsoid(_Part):
    """measure () (m/s^2)^m; semi_axes (m,) m/s^2, descending; axes (m, m), row k the unit
    direction of semi-axis k (largest-magnitude component positive); center (m,) m/s^2;
    saturated () bool; torque_margin (n,) N m | N: the torque left for acceleration per joint
    (tau_max, or tau_max - |h_s| when scaled)."""
    __slots__ = ()
    measure = _View('measure')
    semi_axes = _View('semi_axes')
    axes = _View('axes')
    center = _View('center')
    saturated = _View('saturated', 'flag')
    torque_margin = _View('torque_margin')


class Capability(_Part):
    """The exact acceleration capability: the zonotope of tool accelerations reachable within
    the torque box. center (m,) (= the shifted ellipsoid's centre); generators (n, m), row i =
    tau_max_i (J M^-1)[:, i]; m/s^2 on linear rows, rad/s^2 on angular rows (rx, ry, rz).
    guaranteed_acceleration () m/s^2: the radius of the largest ball about zero inside the
    slice at zero angular acceleration (a translational task: inside the set itself; <= 0:
    zero acceleration is outside); guaranteed_angular_acceleration () rad/s^2: the same over
    the angular rows at zero linear acceleration; volume () (mixed units); max_deceleration ()
    m/s^2 and max_angular_deceleration () rad/s^2: the support value against the tool point's
    velocity (against the last link's angular velocity), the other rows free. An optional
    figure is None for a single sample and NaN in a batch where the task lacks its rows or the
    tool is still (|L J qd| < 1e-9 m/s, |A J qd| < 1e-9 rad/s)."""
    __slots__ = ()
    center = _View('center')
    generators = _View('generators')
    guaranteed_acceleration = _View('guaranteed_acceleration', 'optional')
    guaranteed_angular_acceleration = _View('guaranteed_angular_acceleration', 'optional')
    volume = _View('volume')
    max_deceleration = _View('max_deceleration', 'optional')
    max_angular_deceleration = _View('max_angular_deceleration', 'optional')


class MediumEvaluation(_Part):
    """Equation-of-motion terms and measures in one medium (see the module docstring)."""
    __slots__ = ('inertia_only', 'scaled', 'shifted', 'capability')
    M = _View('M')
    C = _View('C')
    D = _View('D')
    G = _View('G')
    F = _View('F')
    bias = _View('bias')
    vehicle_bias = _View('vehicle_bias')
    vehicle_bias_fraction = _View('vehicle_bias_fraction')

    def __init__(self, evaluation, prefix):
        super().__init__(evaluation, prefix)
        for kind in ELLIPSOIDS:
            setattr(self, kind, Ellipsoid(evaluation, f'{prefix}{kind}/'))
        self.capability = Capability(evaluation, f'{prefix}capability/')

    def ellipsoid(self, kind):
        return getattr(self, kind)


class Evaluation:
    """Everything the model says about one state or a batch of states, water and air side by
    side (fields in the module docstring). `values` is the read-only (size,) or (N, size)
    buffer; `fields` maps names to (offset, shape) in it."""
    __slots__ = ('joint_names', 'task_space', 'values', 'fields', '_views', '_media')
    q = _View('q')
    qd = _View('qd')
    current = _View('current')
    gravity = _View('gravity')
    base_twist = _View('base_twist')
    base_accel = _View('base_accel')
    ee_position = _View('ee_position')
    J = _View('J')
    Jdot_qd = _View('Jdot_qd')
    kinematic_measure = _View('kinematic_measure')
    _evaluation = property(lambda self: self)
    _prefix = ''

    def __init__(self, model: CompiledModel, values):
        self.joint_names = model.joint_names
        self.task_space = model.task_space
        self.fields = model.fields
        self._views = model.views
        values.setflags(write=False)
        self.values = values
        self._media: dict[str, MediumEvaluation] | None = None

    @classmethod
    def _like(cls, other, values):
        record = object.__new__(cls)
        record.joint_names, record.task_space = other.joint_names, other.task_space
        record.fields, record._views = other.fields, other._views
        values.setflags(write=False)
        record.values, record._media = values, None
        return record

    @property
    def media(self) -> dict[str, MediumEvaluation]:
        """{'water': MediumEvaluation, 'air': MediumEvaluation}."""
        media = self._media
        if media is None:
            media = self._media = {medium: MediumEvaluation(self, f'{medium}/')
                                   for medium in MEDIA}
        return media

    @property
    def n_samples(self) -> int | None:
        """Number of samples of a batch Evaluation (None for a single sample)."""
        return None if self.values.ndim == 1 else self.values.shape[0]

    def view(self, name: str) -> np.ndarray:
        """The read-only view of buffer field `name` (a key of `fields`), e.g. 'water/M'."""
        where, shape = self._views[name]
        values = self.values
        if values.ndim == 1:
            part = values[where]
            return part.reshape(shape) if len(shape) > 1 else part
        part = values[:, where]
        return part.reshape((len(values),) + shape) if len(shape) > 1 else part

    def sample(self, index: int | slice) -> Evaluation:
        """The single-sample Evaluation at `index` of a batch (or a sub-batch for a slice)."""
        return Evaluation._like(self, self.values[index])

    @staticmethod
    def concatenate(records: Sequence[Evaluation]) -> Evaluation:
        """One batch Evaluation of several batch Evaluations of the same arm, in order."""
        return Evaluation._like(records[0], np.concatenate([r.values for r in records]))

    def __repr__(self):
        count = 'one sample' if self.n_samples is None else f'{self.n_samples} samples'
        return f'<Evaluation of {count}, joints {", ".join(self.joint_names)}>'


def default_threads(samples):
    """Threads for a batch: one per SAMPLES_PER_THREAD samples, at most the usable cores."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else os.cpu_count()
    return max(1, min(cores or 1, samples // SAMPLES_PER_THREAD))


def evaluate(arm: Arm | CompiledModel, q: ArrayLike, qd: ArrayLike,
             current: ArrayLike | None = None, gravity: ArrayLike | None = None,
             base_twist: ArrayLike | None = None, base_accel: ArrayLike | None = None,
             drag: str = 'exact', threads: int | None = None) -> Evaluation:
    """Evaluate the underwater and in-air model at joint positions `q` and velocities `qd`.

    arm: an `Arm` (its compiled model is built once and cached) or a `CompiledModel`. q, qd:
    (n,) for one sample or (N, n) for a batch. current: water velocity relative to the world
    (m/s, base frame), (3,) or (N, 3); gravity (m/s^2, base frame), (3,) or (N, 3); base_twist
    [v; w] and base_accel [a; alpha] of the arm's base relative to the world (base frame, m/s,
    rad/s, m/s^2, rad/s^2), (6,) or (N, 6) — None: the arm file's current and gravity, a
    still base. drag: 'exact' strip integral (default) or 'paper' (eq. 18-20 closed form, a
    labelled comparison only). threads: for a batch, the number of threads (None: one per
    SAMPLES_PER_THREAD samples up to the usable cores); results do not depend on it.
    Raises StateError (a ValueError) for inputs of the wrong shape or with NaN / infinite
    values.
    """
    model = compiled_model(arm) if isinstance(arm, Arm) else arm
    if not isinstance(model, CompiledModel):
        raise TypeError('arm must be an Arm or a CompiledModel')
    if drag not in DRAG_MODELS:
        raise StateError(f'drag must be one of {DRAG_MODELS}, got {drag!r}')
    if threads is None:
        threads = default_threads(np.shape(q)[0]) if np.ndim(q) == 2 else 1
    try:
        values = model.core.evaluate(q, qd, current, gravity, base_twist, base_accel,
                                     DRAG_MODELS.index(drag), int(threads))
    except (ValueError, TypeError) as exc:     # the core's input checks (shapes, NaN, ...)
        raise StateError(str(exc)) from None
    return Evaluation(model, values)
