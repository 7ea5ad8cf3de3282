"""Type stub of the compiled core (core/src/bindings.cpp, built by setup.py): what mypy checks
model/'s calls against. test/test_core_stub.py compares every signature here with the one
pybind11 reports at run time (parameter names, order and defaults) and SCHEMA's records with
the keys and value types below, so the stub cannot drift from the bindings unnoticed.

Array inputs take anything numpy converts (pybind11 `forcecast`); outputs are float64 arrays.
"""
from collections.abc import Sequence
from typing import Final, Literal, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

MAX_DOF: Final[int]
"""The most joints a compiled model holds (its fixed-capacity storage)."""

INPUT_BOUNDS: Final[dict[str, float]]
"""The largest |value| of each evaluate() input the core takes, by input name: q (rad | m), qd
(rad/s | m/s), current (m/s), gravity (m/s^2), base_twist (m/s | rad/s), base_accel
(m/s^2 | rad/s^2)."""


class FieldRecord(TypedDict):
    """One field of the evaluation buffer as outputs.hpp declares it."""
    name: str
    part: Literal['state', 'kinematics', 'medium', 'ellipsoid', 'capability']
    medium: str | None
    ellipsoid: str | None
    shape: tuple[str | int, ...]   # extents 'n' (joints), 'm' (task rows) or counts
    kind: Literal['number', 'flag', 'optional']
    unit: str
    alias: bool
    description: str


class ReportRecord(TypedDict):
    """One reported value as outputs.hpp declares it (`element` None: the whole field)."""
    key: str
    field: str
    element: int | None
    topic: bool
    column: bool
    diagnostics: bool
    kind: Literal['number', 'flag', 'optional']
    unit: str
    description: str
    medium: str | None
    group: str | None
    rows: Literal['linear', 'angular'] | None


class Schema(TypedDict):
    media: tuple[str, ...]
    ellipsoids: tuple[str, ...]
    fields: tuple[FieldRecord, ...]
    reports: tuple[ReportRecord, ...]


SCHEMA: Final[Schema]


class Model:
    """The compiled model of one arm (immutable) and its evaluation workspaces."""

    def __init__(self, revolute: ArrayLike, placement_rotation: ArrayLike,
                 placement_translation: ArrayLike, axis: ArrayLike, rigid_inertia: ArrayLike,
                 added_inertia: ArrayLike, mass: ArrayLike, mass_com: ArrayLike,
                 volume: ArrayLike, volume_cob: ArrayLike, effort_limit: ArrayLike,
                 armature: ArrayLike, damping: ArrayLike, friction: ArrayLike,
                 cylinder_link: ArrayLike, cylinder_start: ArrayLike, cylinder_end: ArrayLike,
                 cylinder_radius: ArrayLike, cylinder_cd: ArrayLike, tool: ArrayLike,
                 task_rows: Sequence[int], fluid_density: float, gravity: ArrayLike,
                 current: ArrayLike) -> None: ...

    @property
    def layout(self) -> list[tuple[str, int, tuple[int, ...]]]:
        """[(name, offset, shape)] of the output buffer's fields."""

    @property
    def size(self) -> int: ...

    @property
    def dof(self) -> int: ...

    def evaluate(self, q: ArrayLike | None, qd: ArrayLike | None,
                 current: ArrayLike | None = None, gravity: ArrayLike | None = None,
                 base_twist: ArrayLike | None = None, base_accel: ArrayLike | None = None,
                 drag: int = 0, threads: int = 1) -> NDArray[np.float64]:
        """One sample ((n,) inputs) -> (size,) buffer; a batch ((N, n)) -> (N, size)."""

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         current: ArrayLike | None = None, gravity: ArrayLike | None = None,
                         base_twist: ArrayLike | None = None,
                         base_accel: ArrayLike | None = None,
                         drag: int = 0) -> NDArray[np.float64]:
        """tau = M qdd + h of a batch ((N, n) q, qd, qdd) -> (N, 2, n): water, air."""


def normal_flow_moments(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """I_0, I_1 = int_0^1 s^k |a + s b| (a + s b) ds for vectors a, b (..., 3) -> (..., 2, 3)."""
