"""The one evaluation core: states (one sample or a batch) -> an `Evaluation` record.

Every front end (CLI, node, bag replay, paper figures) calls `evaluate`. The compiled core
writes each sample into one contiguous row of float64 (`CompiledModel.fields` says where each
result lives); the record's attributes are read-only numpy views into that buffer, made when
first read, so building a record costs nothing beyond the evaluation itself. A batch runs the
same per-sample routine as a single sample: batch and single results are the same bits.

The attributes are the fields of the core's table of outputs (`uwarm_manip.model.outputs`,
docs/model.md "Outputs"), with a leading N for a batch: on the record the state (q, qd,
current, gravity, base_twist, base_accel) and the kinematics (ee_position, J, Jdot_qd,
kinematic_measure); per medium (`media['water' | 'air']`) the equation-of-motion terms (M, C,
D, G, F, bias, vehicle_bias, vehicle_bias_fraction), the ellipsoids inertia_only, scaled,
shifted (`Ellipsoid`) and the capability zonotope (`Capability`). Task-space fields are over
the rows of `task_space` (x, y, z: the tool point, m/s^2; rx, ry, rz: the last link's angular
acceleration, rad/s^2). A flag reads as bool, an undefined optional scalar of a single sample
as None (NaN in a batch), e.g. a figure whose rows the task lacks.
"""
from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from typing import Literal, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..description.arm import Arm
from .compiled import CompiledModel, compiled_model
from .errors import StateError
from .outputs import CAPABILITY, ELLIPSOIDS, FLAG, MEDIA, OPTIONAL, Field, Part, part_fields

__all__ = ['DRAG_MODELS', 'ELLIPSOIDS', 'MEDIA', 'SAMPLES_PER_THREAD', 'Capability', 'DragModel',
           'Ellipsoid', 'Evaluation', 'MediumEvaluation', 'default_threads', 'evaluate']

DragModel = Literal['exact', 'paper']
DRAG_MODELS: tuple[DragModel, ...] = ('exact', 'paper')
# Batches of at least this many samples per thread are split over threads (thread start-up
# costs about as much as evaluating a few hundred samples).
SAMPLES_PER_THREAD = 512

# What a record's field reads as (the annotations below; test/test_model_outputs.py holds them
# to the core's table): an array field is (shape) of one sample, (N, shape) of a batch; a
# one-number field a float (numpy float64) of one sample, (N,) of a batch; a flag a numpy
# bool, (N,) of a batch; an optional number None where undefined in one sample (NaN in a batch).
FieldArray = NDArray[np.float64]
FieldNumber = float | NDArray[np.float64]
FieldFlag = np.bool_ | NDArray[np.bool_]
FieldOptional = float | None | NDArray[np.float64]


class _View:
    """A field of a record: the buffer's view at `<record prefix><key>`."""

    def __init__(self, field: Field) -> None:
        self.key, self.kind = field.attribute, field.kind
        shape = ', '.join(str(d) for d in field.shape)
        self.__doc__ = f'{self.key} ({shape}) {field.unit}: {field.description}'

    def __get__(self, record: _Part | Evaluation | None,
                owner: type | None = None) -> _View | FieldArray | FieldFlag | FieldOptional:
        if record is None:
            return self
        value = record._evaluation.view(record._prefix + self.key)
        if self.kind == FLAG:
            return value != 0.0
        if self.kind == OPTIONAL and np.ndim(value) == 0:
            return None if math.isnan(value) else value
        return value


_Record = TypeVar('_Record', bound=type)


def _with_fields(*parts: Part) -> Callable[[_Record], _Record]:
    """Class decorator: a `_View` per field of the core's table of `parts`, and their docs."""
    def install(cls: _Record) -> _Record:
        fields = [f for part in parts for f in part_fields(part)]
        for field in fields:
            setattr(cls, field.attribute, _View(field))
        cls.__doc__ = (cls.__doc__ or '') + '\n\n    ' + '\n    '.join(
            getattr(cls, f.attribute).__doc__ for f in fields)
        return cls
    return install


class _Part:
    """A part of an Evaluation (a medium, an ellipsoid, the capability) under a name prefix."""
    __slots__ = ('_evaluation', '_prefix')

    def __init__(self, evaluation: Evaluation, prefix: str) -> None:
        self._evaluation, self._prefix = evaluation, prefix

    def __repr__(self) -> str:
        return f'<{type(self).__name__} {self._prefix.rstrip("/")}>'


# The field annotations of the classes below are what the core's table makes (`_with_fields`
# installs a `_View` per field at import).

@_with_fields('ellipsoid')
class Ellipsoid(_Part):
    """One dynamic-manipulability ellipsoid of one medium (task coordinates)."""
    __slots__ = ()
    measure: FieldNumber
    semi_axes: FieldArray
    axes: FieldArray
    center: FieldArray
    saturated: FieldFlag
    torque_margin: FieldArray


@_with_fields(CAPABILITY)
class Capability(_Part):
    """The exact acceleration capability: the zonotope of tool accelerations reachable within
    the torque box (docs/model.md)."""
    __slots__ = ()
    center: FieldArray
    generators: FieldArray
    guaranteed_acceleration: FieldOptional
    volume: FieldNumber
    max_deceleration: FieldOptional
    guaranteed_angular_acceleration: FieldOptional
    max_angular_deceleration: FieldOptional


@_with_fields('medium')
class MediumEvaluation(_Part):
    """Equation-of-motion terms and measures in one medium; its ellipsoids (`inertia_only`,
    `scaled`, `shifted`, `ellipsoid(kind)`) and `capability`."""
    __slots__ = ELLIPSOIDS + (CAPABILITY,)
    M: FieldArray
    C: FieldArray
    D: FieldArray
    G: FieldArray
    F: FieldArray
    bias: FieldArray
    vehicle_bias: FieldArray
    vehicle_bias_fraction: FieldNumber
    inertia_only: Ellipsoid
    scaled: Ellipsoid
    shifted: Ellipsoid
    capability: Capability

    def __init__(self, evaluation: Evaluation, prefix: str) -> None:
        super().__init__(evaluation, prefix)
        for kind in ELLIPSOIDS:
            setattr(self, kind, Ellipsoid(evaluation, f'{prefix}{kind}/'))
        setattr(self, CAPABILITY, Capability(evaluation, f'{prefix}{CAPABILITY}/'))

    def ellipsoid(self, kind: str) -> Ellipsoid:
        found: Ellipsoid = getattr(self, kind)
        return found


@_with_fields('state', 'kinematics')
class Evaluation:
    """Everything the model says about one state or a batch of states, water and air side by
    side (fields in the module docstring). `values` is the read-only (size,) or (N, size)
    buffer; `fields` maps names to (offset, shape) in it."""
    __slots__ = ('joint_names', 'task_space', 'values', 'fields', '_views', '_media')
    _prefix = ''
    q: FieldArray
    qd: FieldArray
    current: FieldArray
    gravity: FieldArray
    base_twist: FieldArray
    base_accel: FieldArray
    ee_position: FieldArray
    J: FieldArray
    Jdot_qd: FieldArray
    kinematic_measure: FieldNumber

    def __init__(self, model: CompiledModel, values: NDArray[np.float64]) -> None:
        self.joint_names = model.joint_names
        self.task_space = model.task_space
        self.fields = model.fields
        self._views = model.views
        values.setflags(write=False)
        self.values = values
        self._media: dict[str, MediumEvaluation] | None = None

    @property
    def _evaluation(self) -> Evaluation:
        return self

    @classmethod
    def _like(cls, other: Evaluation, values: NDArray[np.float64]) -> Evaluation:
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

    def view(self, name: str) -> float | NDArray[np.float64]:
        """The read-only view of buffer field `name` (a key of `fields`), e.g. 'water/M': an
        array, or for a one-number field of a single sample its float (numpy float64)."""
        where, shape = self._views[name]
        values = self.values
        if values.ndim == 1:
            if len(shape) > 1:
                block: NDArray[np.float64] = values[where]
                return block.reshape(shape)
            single: float | NDArray[np.float64] = values[where]
            return single
        rows: NDArray[np.float64] = values[:, where]
        return rows.reshape((len(values),) + shape) if len(shape) > 1 else rows

    def sample(self, index: int | slice) -> Evaluation:
        """The single-sample Evaluation at `index` of a batch (or a sub-batch for a slice)."""
        return Evaluation._like(self, self.values[index])

    @staticmethod
    def concatenate(records: Sequence[Evaluation]) -> Evaluation:
        """One batch Evaluation of several batch Evaluations of the same arm, in order."""
        return Evaluation._like(records[0], np.concatenate([r.values for r in records]))

    def __repr__(self) -> str:
        count = 'one sample' if self.n_samples is None else f'{self.n_samples} samples'
        return f'<Evaluation of {count}, joints {", ".join(self.joint_names)}>'


def default_threads(samples: int) -> int:
    """Threads for a batch: one per SAMPLES_PER_THREAD samples, at most the usable cores."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else os.cpu_count()
    return max(1, min(cores or 1, samples // SAMPLES_PER_THREAD))


def evaluate(arm: Arm | CompiledModel, q: ArrayLike, qd: ArrayLike,
             current: ArrayLike | None = None, gravity: ArrayLike | None = None,
             base_twist: ArrayLike | None = None, base_accel: ArrayLike | None = None,
             drag: DragModel = 'exact', threads: int | None = None) -> Evaluation:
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
