"""The immutable arm description.

`Arm` is what an arm file (D-H YAML) or a URDF plus hydrodynamics file describes: joints in chain
order, each with the link it carries, all properties in that link's own frame. Its compiled,
evaluation-ready form is `uwarm_manip.model.compiled.CompiledModel`.

Frames: frame 0 is the fixed base (`base_frame`, REP 103: x forward, y left, z up unless the arm
file says otherwise through `gravity`). A joint's frame sits at `parent_to_joint` in its parent
link's frame when q = 0; the joint moves about (revolute) or along (prismatic) its `axis` given in
that joint frame; the link frame sits at `joint_to_link` in the moved joint frame. D-H (Fu,
Gonzalez & Lee) is parent_to_joint = RotZ(theta_offset) TransZ(d_offset), axis z,
joint_to_link = TransX(a) RotX(alpha); a URDF joint is parent_to_joint = origin, joint_to_link = I.
"""
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from .spatial import FloatArray, homogeneous, rigid_body_inertia, rot_x, rot_z

# The rows of the tool's 6 x n geometric Jacobian [J_v; J_w] in the base frame that a task space
# selects from: the tool point's linear velocity (m/s) and the last link's angular velocity
# (rad/s).
TaskAxis: TypeAlias = Literal['x', 'y', 'z', 'rx', 'ry', 'rz']
LINEAR_AXES: tuple[TaskAxis, ...] = ('x', 'y', 'z')
ANGULAR_AXES: tuple[TaskAxis, ...] = ('rx', 'ry', 'rz')
TASK_AXES: tuple[TaskAxis, ...] = LINEAR_AXES + ANGULAR_AXES
DEFAULT_TASK_SPACE = LINEAR_AXES
# What a joint does: turn about its axis or slide along it.
JointType: TypeAlias = Literal['revolute', 'prismatic']
JOINT_TYPES: tuple[JointType, ...] = ('revolute', 'prismatic')


def task_rows(task_space: Sequence[str]) -> list[int]:
    """Row indices (0-2 = x, y, z; 3-5 = rx, ry, rz) of a task space such as ('x', 'y')."""
    return [TASK_AXES.index(axis) for axis in task_space]


def angular_rows(task_space: Sequence[str]) -> list[bool]:
    """Per task row: whether it is angular (rx, ry, rz: rad/s, rad/s^2) rather than linear."""
    return [axis in ANGULAR_AXES for axis in task_space]


def _frozen(array: ArrayLike) -> FloatArray:
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Cylinder:
    """A drag (and strip added-mass) cylinder: axis from `start` to `end` (m, link frame),
    `radius` (m), cross-flow drag coefficient `cd` (-)."""
    start: FloatArray
    end: FloatArray
    radius: float
    cd: float

    def __post_init__(self) -> None:
        object.__setattr__(self, 'start', _frozen(self.start))
        object.__setattr__(self, 'end', _frozen(self.end))


@dataclass(frozen=True)
class Link:
    """One link's rigid-body and hydrodynamic data, all in the link frame.

    mass (kg), com (m), inertia (3x3, kg m^2, about the COM), volume (m^3, displaced), cob (m,
    centre of buoyancy), added_mass (6x6 about the link-frame origin, [linear; angular] twist
    order, kg / kg m / kg m^2; already resolved from ratio | strip | matrix), cylinders for drag.
    """
    mass: float
    com: FloatArray
    inertia: FloatArray
    volume: float
    cob: FloatArray
    added_mass: FloatArray
    cylinders: tuple[Cylinder, ...] = ()

    def __post_init__(self) -> None:
        for name in ('com', 'inertia', 'cob', 'added_mass'):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, 'cylinders', tuple(self.cylinders))

    @property
    def spatial_inertia(self) -> FloatArray:
        """6x6 rigid-body inertia about the link-frame origin."""
        return rigid_body_inertia(self.mass, self.com, self.inertia)


@dataclass(frozen=True)
class Joint:
    """A joint and the link it moves. `type` is 'revolute' or 'prismatic'; `effort_limit` in N m
    (revolute) or N (prismatic); 4x4 transforms as described in the module docstring.
    Joint properties (MODEL.md section 3, the same in water and air, 0 = none): `armature`
    (kg m^2 or kg, reflected rotor inertia added to M's diagonal), `damping` (N m s/rad or
    N s/m, viscous) and `friction` (N m or N, Coulomb): F = damping qd + friction sign(qd)."""
    name: str
    type: JointType
    parent_to_joint: FloatArray
    axis: FloatArray
    joint_to_link: FloatArray
    effort_limit: float
    link: Link
    armature: float = 0.0
    damping: float = 0.0
    friction: float = 0.0

    def __post_init__(self) -> None:
        for name in ('parent_to_joint', 'axis', 'joint_to_link'):
            object.__setattr__(self, name, _frozen(getattr(self, name)))


@dataclass(frozen=True)
class LockedJoint:
    """A movable joint off the chain (a gripper finger, a jaw) held at `value` (rad | m) and
    folded into the link it hangs from. `name` is its name in the description, `state_name`
    its name in sensor_msgs/JointState, `lower` / `upper` its limits (values from a JointState
    are clamped into them)."""
    name: str
    state_name: str
    value: float
    lower: float = -np.inf
    upper: float = np.inf

    def clamp(self, value: float) -> float:
        return float(min(max(value, self.lower), self.upper))


@dataclass(frozen=True)
class Arm:
    """A serial underwater arm. `gravity` (m/s^2) and `current` (m/s) in the base frame, `tool`
    (m) in the last link's frame, `fluid_density` in kg/m^3 (0 = air), `task_space` an ordered
    tuple of up to six of the names in TASK_AXES ('x', 'y', 'z': the tool point's linear
    velocity; 'rx', 'ry', 'rz': the last link's angular velocity, base frame) selecting rows of
    the tool's geometric Jacobian.

    `state_names`: the joints' names in sensor_msgs/JointState, one per joint (empty = the joint
    names; a URDF arm's hydrodynamics file may map a driver's names). `locked`: the movable
    joints off the chain folded into the links at their values (URDF arms), and `refold(values)`
    the arm built again with other locked values (see `with_locked`). `fixed_frames`: the
    frames rigidly attached to the base, ((name, 4x4 pose in the base frame), ...), the base
    itself included (a URDF's vehicle and sensor links; see `fixed_frame`)."""
    name: str
    base_frame: str
    gravity: FloatArray
    task_space: tuple[TaskAxis, ...]
    tool: FloatArray
    fluid_density: float
    current: FloatArray
    joints: tuple[Joint, ...]
    source: str = field(default='<memory>', compare=False)
    state_names: tuple[str, ...] = ()
    locked: tuple[LockedJoint, ...] = ()
    refold: Callable[[Mapping[str, float]], 'Arm'] | None = field(default=None, compare=False,
                                                                  repr=False)
    fixed_frames: tuple[tuple[str, FloatArray], ...] = field(default=(), compare=False,
                                                             repr=False)

    def __post_init__(self) -> None:
        for name in ('gravity', 'tool', 'current'):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        for name in ('joints', 'task_space', 'state_names', 'locked'):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if self.state_names and len(self.state_names) != len(self.joints):
            raise ValueError(f'state_names: {len(self.state_names)} names for '
                             f'{len(self.joints)} joints')

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def joint_state_names(self) -> tuple[str, ...]:
        """The names to look up in sensor_msgs/JointState, in joint order."""
        return self.state_names or self.joint_names

    @property
    def locked_values(self) -> dict[str, float]:
        """{locked joint name: value (rad | m)}."""
        return {j.name: j.value for j in self.locked}

    def with_locked(self, values: Mapping[str, float]) -> 'Arm':
        """The same arm with locked joints at other `values` ({name: rad | m}; the others keep
        theirs), folded again from the description (cached by value); self when unchanged."""
        current = self.locked_values
        unknown = sorted(set(values) - set(current))
        if unknown:
            raise ValueError(f'arm {self.name}: no locked joint(s) {", ".join(unknown)} (locked: '
                             f'{", ".join(current) or "none"})')
        merged = {**current, **{k: float(v) for k, v in values.items()}}
        for joint in self.locked:
            if joint.clamp(merged[joint.name]) != merged[joint.name]:
                raise ValueError(f'arm {self.name}: locked joint {joint.name}: '
                                 f'{merged[joint.name]:g} is outside its limits '
                                 f'[{joint.lower:g}, {joint.upper:g}]')
        if merged == current:
            return self
        if self.refold is None:         # built by hand, not by a loader that can fold again
            raise ValueError(f'arm {self.name}: its locked joints cannot be moved (the arm '
                             f'was built without the description that folds them)')
        return self.refold(merged)

    def fixed_frame(self, name: str) -> FloatArray | None:
        """The 4x4 pose (in the base frame) of frame `name` rigidly attached to the base, or
        None when the description has no such frame (a D-H file knows only its base)."""
        if name == self.base_frame:
            return np.eye(4)
        for frame, pose in self.fixed_frames:
            if frame == name:
                return pose
        return None

    @property
    def dof(self) -> int:
        return len(self.joints)


def dh_joint_transforms(a: float, alpha: float, d: float,
                        theta: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(parent_to_joint, axis, joint_to_link) of a standard D-H joint with offsets d, theta."""
    return (homogeneous(rot_z(theta), [0.0, 0.0, d]), np.array([0.0, 0.0, 1.0]),
            homogeneous(rot_x(alpha), [a, 0.0, 0.0]))
