"""The immutable arm description and its precomputed per-arm constants.

`Arm` is what an arm file (D-H YAML) or a URDF plus hydrodynamics file describes: joints in chain
order, each with the link it carries, all properties in that link's own frame. `ArmModel` is the
evaluation-ready form of the same arm (Pinocchio's Model/Data split): every constant re-expressed
in the joint frames once, stacked into arrays, so that evaluation is array arithmetic only.

Frames: frame 0 is the fixed base (`base_frame`, REP 103: x forward, y left, z up unless the arm
file says otherwise through `gravity`). A joint's frame sits at `parent_to_joint` in its parent
link's frame when q = 0; the joint moves about (revolute) or along (prismatic) its `axis` given in
that joint frame; the link frame sits at `joint_to_link` in the moved joint frame. D-H (Fu,
Gonzalez & Lee) is parent_to_joint = RotZ(theta_offset) TransZ(d_offset), axis z,
joint_to_link = TransX(a) RotX(alpha); a URDF joint is parent_to_joint = origin, joint_to_link = I.
"""
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Optional, Tuple

import numpy as np

from .spatial import homogeneous, inertia_to_parent, rigid_body_inertia, rot_x, rot_z, skew

TASK_AXES = ('x', 'y', 'z')


def task_rows(task_space):
    """Base-frame row indices (0 = x, 1 = y, 2 = z) of a task space such as ('x', 'y')."""
    return [TASK_AXES.index(axis) for axis in task_space]


def _frozen(array):
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Cylinder:
    """A drag (and strip added-mass) cylinder: axis from `start` to `end` (m, link frame),
    `radius` (m), cross-flow drag coefficient `cd` (-)."""
    start: np.ndarray
    end: np.ndarray
    radius: float
    cd: float

    def __post_init__(self):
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
    com: np.ndarray
    inertia: np.ndarray
    volume: float
    cob: np.ndarray
    added_mass: np.ndarray
    cylinders: Tuple[Cylinder, ...] = ()

    def __post_init__(self):
        for name in ('com', 'inertia', 'cob', 'added_mass'):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, 'cylinders', tuple(self.cylinders))

    @property
    def spatial_inertia(self):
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
    type: str
    parent_to_joint: np.ndarray
    axis: np.ndarray
    joint_to_link: np.ndarray
    effort_limit: float
    link: Link
    armature: float = 0.0
    damping: float = 0.0
    friction: float = 0.0

    def __post_init__(self):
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

    def clamp(self, value):
        return float(min(max(value, self.lower), self.upper))


@dataclass(frozen=True)
class Arm:
    """A serial underwater arm. `gravity` (m/s^2) and `current` (m/s) in the base frame, `tool`
    (m) in the last link's frame, `fluid_density` in kg/m^3 (0 = air), `task_space` a tuple of
    axis names ('x', 'y', 'z') selecting rows of the translational Jacobian.

    `state_names`: the joints' names in sensor_msgs/JointState, one per joint (empty = the joint
    names; a URDF arm's hydrodynamics file may map a driver's names). `locked`: the movable
    joints off the chain folded into the links at their values (URDF arms), and `refold(values)`
    the arm built again with other locked values (see `with_locked`)."""
    name: str
    base_frame: str
    gravity: np.ndarray
    task_space: Tuple[str, ...]
    tool: np.ndarray
    fluid_density: float
    current: np.ndarray
    joints: Tuple[Joint, ...]
    source: str = field(default='<memory>', compare=False)
    state_names: Tuple[str, ...] = ()
    locked: Tuple[LockedJoint, ...] = ()
    refold: Optional[Callable] = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        for name in ('gravity', 'tool', 'current'):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        for name in ('joints', 'task_space', 'state_names', 'locked'):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if self.state_names and len(self.state_names) != len(self.joints):
            raise ValueError(f'state_names: {len(self.state_names)} names for '
                             f'{len(self.joints)} joints')

    @property
    def joint_names(self):
        return tuple(j.name for j in self.joints)

    @property
    def joint_state_names(self):
        """The names to look up in sensor_msgs/JointState, in joint order."""
        return self.state_names or self.joint_names

    @property
    def locked_values(self):
        """{locked joint name: value (rad | m)}."""
        return {j.name: j.value for j in self.locked}

    def with_locked(self, values):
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
        return self.refold(merged)

    @property
    def dof(self):
        return len(self.joints)

    @cached_property
    def model(self):
        """The evaluation-ready constants of this arm (computed once, then cached)."""
        return ArmModel(self)


def dh_joint_transforms(a, alpha, d, theta):
    """(parent_to_joint, axis, joint_to_link) of a standard D-H joint with offsets d, theta."""
    return (homogeneous(rot_z(theta), [0.0, 0.0, d]), np.array([0.0, 0.0, 1.0]),
            homogeneous(rot_x(alpha), [a, 0.0, 0.0]))


class ArmModel:
    """Per-arm constants in joint frames, as arrays (shapes: n joints, c cylinders).

    placement (n,4,4): joint frame i in the moved frame of joint i-1 at q = 0 (joint_to_link of
      i-1 composed with parent_to_joint of i); axis (n,3); revolute (n,) bool;
    inertia (2,n,6,6): [rigid, added] about joint-frame origins; mass (n,), mass_com (n,3),
      volume (n,), volume_cob (n,3); tool (3,) in the last joint frame;
    cylinder_link (c,), cylinder_start (c,3), cylinder_span (c,3) = end - start,
      cylinder_radius (c,), cylinder_cd (c,) in their joint frames;
    effort_limit (n,), task_rows (m,) indices into x, y, z; gravity, fluid_density, current;
    derived: moves_columns (n,1,n) mask of joint j moving frame i, Rodrigues terms placed_rotation / placed_skew / placed_skew2,
      placed_axis (n,3) in the parent frame, media_density (2,) [water, air] and
      medium_inertia_blocks (2,6n,6n): block-diagonal total inertias [rigid + added, rigid].
    """

    def __init__(self, arm: Arm):
        n = arm.dof
        self.arm = arm
        self.n = n
        self.joint_names = arm.joint_names
        self.placement = np.zeros((n, 4, 4))
        self.axis = np.zeros((n, 3))
        self.revolute = np.array([j.type == 'revolute' for j in arm.joints])
        self.revolute_column = self.revolute[:, None] * 1.0      # (n, 1): 1 revolute, 0 prismatic
        self.inertia = np.zeros((2, n, 6, 6))
        self.mass = np.zeros(n)
        self.mass_com = np.zeros((n, 3))
        self.volume = np.zeros(n)
        self.volume_cob = np.zeros((n, 3))
        cyl_link, cyl_start, cyl_span, cyl_radius, cyl_cd = [], [], [], [], []
        previous_post = np.eye(4)
        for i, joint in enumerate(arm.joints):
            post = joint.joint_to_link
            rot, trans = post[:3, :3], post[:3, 3]
            self.placement[i] = previous_post @ joint.parent_to_joint
            self.axis[i] = joint.axis / np.linalg.norm(joint.axis)
            link = joint.link
            self.inertia[0, i] = inertia_to_parent(link.spatial_inertia, rot, trans)
            self.inertia[1, i] = inertia_to_parent(link.added_mass, rot, trans)
            self.mass[i] = link.mass
            self.mass_com[i] = link.mass * (rot @ link.com + trans)
            self.volume[i] = link.volume
            self.volume_cob[i] = link.volume * (rot @ link.cob + trans)
            for cyl in link.cylinders:
                start = rot @ cyl.start + trans
                cyl_link.append(i)
                cyl_start.append(start)
                cyl_span.append(rot @ cyl.end + trans - start)
                cyl_radius.append(cyl.radius)
                cyl_cd.append(cyl.cd)
            previous_post = post
        self.tool = previous_post[:3, :3] @ arm.tool + previous_post[:3, 3]
        self.cylinder_link = np.array(cyl_link, dtype=int)
        self.cylinder_start = np.array(cyl_start, dtype=float).reshape(-1, 3)
        self.cylinder_span = np.array(cyl_span, dtype=float).reshape(-1, 3)
        self.cylinder_radius = np.array(cyl_radius, dtype=float)
        self.cylinder_cd = np.array(cyl_cd, dtype=float)
        self.cylinder_length = np.linalg.norm(self.cylinder_span, axis=1)
        self.cylinder_ends = np.stack([self.cylinder_start, self.cylinder_span])   # (2, c, 3)
        self.effort_limit = np.array([j.effort_limit for j in arm.joints], dtype=float)
        self.task_rows = np.array(task_rows(arm.task_space), dtype=int)
        self.gravity = np.array(arm.gravity, dtype=float)
        self.fluid_density = float(arm.fluid_density)
        self.current = np.array(arm.current, dtype=float)
        # moves_columns (n, 1, n): 1 where joint j moves frame i (j <= i), shaped to mask body
        # Jacobians laid out (N, i, 6, j).
        self.moves_columns = np.tril(np.ones((n, n)))[:, None, :]
        # Rodrigues terms of each joint's motion, pre-multiplied by its placement rotation.
        self.placed_rotation = self.placement[:, :3, :3].copy()
        axis_skew = skew(self.axis)
        self.placed_skew = self.placed_rotation @ axis_skew
        self.placed_skew2 = self.placed_rotation @ axis_skew @ axis_skew
        self.placed_axis = (self.placed_rotation @ self.axis[:, :, None])[..., 0]
        # axis_columns (3, n, 3): component k of each axis repeated over a row, for R @ axis.
        self.axis_columns = np.repeat(self.axis.T[:, :, None], 3, axis=2)
        # cylinder_incidence (n, c): 1 where cylinder c belongs to link i (scatter of wrenches).
        self.cylinder_incidence = (np.arange(n)[:, None] == self.cylinder_link[None, :]) * 1.0
        # Block-diagonal total inertias per medium (2, 6n, 6n): [water = rigid + added, air = rigid].
        self.media_density = np.array([self.fluid_density, 0.0])
        self.medium_inertia_blocks = np.zeros((2, 6 * n, 6 * n))
        for i in range(n):
            block = slice(6 * i, 6 * i + 6)
            self.medium_inertia_blocks[0, block, block] = self.inertia[0, i] + self.inertia[1, i]
            self.medium_inertia_blocks[1, block, block] = self.inertia[0, i]
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
