"""The compiled model of an `Arm`: its constants re-expressed in the joint frames once and handed
to the C++ core (`uwarm_manip.model._core`, Pinocchio's Model/Data split: an immutable model and
a workspace reused between calls).

Frames: frame i of the recursion is joint i's frame after its motion, rigidly attached to link
i. `placement[i]` (4x4) places it in frame i-1 at q = 0 (the previous joint's `joint_to_link`
composed with this joint's `parent_to_joint`); the joint moves about or along `axis[i]` (unit,
frame i). Link data (inertias, buoyancy, cylinders) move from the link frame into frame i
through `joint_to_link`. The tool point is in the last frame. SI units.
"""
import weakref

import numpy as np
from numpy.typing import NDArray

from ..description.arm import Arm, task_rows
from ..description.spatial import inertia_to_parent
from . import _core
from .errors import ModelBuildError


class CompiledModel:
    """The per-arm constants as arrays (shapes: n joints, c cylinders) and the core model.

    placement (n,4,4), axis (n,3), revolute (n,) bool; rigid_inertia, added_inertia (n,6,6)
    about the joint-frame origins; mass (n,), mass_com (n,3) kg m, volume (n,) m^3,
    volume_cob (n,3) m^4; cylinder_link (c,), cylinder_start, cylinder_end (c,3) m,
    cylinder_radius (c,), cylinder_cd (c,); effort_limit, armature, damping, friction (n,);
    tool (3,) in the last frame; task_rows (m,) base-frame rows; gravity, current (3,) the
    arm's defaults; fluid_density kg/m^3. `core` is the `_core.Model`; `fields` maps each
    output name to (offset, shape) in an evaluation buffer of `size` doubles.
    """

    def __init__(self, arm: Arm) -> None:
        n: int = arm.dof
        self.arm_ref = weakref.ref(arm)       # no strong reference: the cache dies with the arm
        self.name: str = arm.name
        self.n = n
        self.joint_names: tuple[str, ...] = arm.joint_names
        self.task_space: tuple[str, ...] = arm.task_space
        self.placement = np.zeros((n, 4, 4))
        self.axis: NDArray[np.float64] = np.array([j.axis / np.linalg.norm(j.axis)
                                                   for j in arm.joints])
        self.revolute: NDArray[np.bool_] = np.array([j.type == 'revolute' for j in arm.joints])
        self.rigid_inertia = np.zeros((n, 6, 6))
        self.added_inertia = np.zeros((n, 6, 6))
        self.mass = np.array([j.link.mass for j in arm.joints], dtype=float)
        self.mass_com = np.zeros((n, 3))
        self.volume = np.array([j.link.volume for j in arm.joints], dtype=float)
        self.volume_cob = np.zeros((n, 3))
        links: list[int] = []
        starts: list[NDArray[np.float64]] = []
        ends: list[NDArray[np.float64]] = []
        radii: list[float] = []
        cds: list[float] = []
        previous_post = np.eye(4)
        for i, joint in enumerate(arm.joints):
            post = joint.joint_to_link
            rot, trans = post[:3, :3], post[:3, 3]
            self.placement[i] = previous_post @ joint.parent_to_joint
            link = joint.link
            self.rigid_inertia[i] = inertia_to_parent(link.spatial_inertia, rot, trans)
            self.added_inertia[i] = inertia_to_parent(link.added_mass, rot, trans)
            self.mass_com[i] = link.mass * (rot @ link.com + trans)
            self.volume_cob[i] = link.volume * (rot @ link.cob + trans)
            for cylinder in link.cylinders:
                links.append(i)
                starts.append(rot @ cylinder.start + trans)
                ends.append(rot @ cylinder.end + trans)
                radii.append(cylinder.radius)
                cds.append(cylinder.cd)
            previous_post = post
        self.tool = previous_post[:3, :3] @ arm.tool + previous_post[:3, 3]
        self.cylinder_link = np.array(links, dtype=np.int32)
        self.cylinder_start = np.array(starts, dtype=float).reshape(-1, 3)
        self.cylinder_end = np.array(ends, dtype=float).reshape(-1, 3)
        self.cylinder_radius = np.array(radii, dtype=float)
        self.cylinder_cd = np.array(cds, dtype=float)
        self.effort_limit = np.array([j.effort_limit for j in arm.joints], dtype=float)
        self.armature = np.array([j.armature for j in arm.joints], dtype=float)
        self.damping = np.array([j.damping for j in arm.joints], dtype=float)
        self.friction = np.array([j.friction for j in arm.joints], dtype=float)
        self.task_rows = np.array(task_rows(arm.task_space), dtype=int)
        self.gravity = np.array(arm.gravity, dtype=float)
        self.current = np.array(arm.current, dtype=float)
        self.fluid_density = float(arm.fluid_density)
        try:
            self.core = _core.Model(
                self.revolute, self.placement[:, :3, :3].copy(), self.placement[:, :3, 3].copy(),
                self.axis, self.rigid_inertia, self.added_inertia, self.mass, self.mass_com,
                self.volume, self.volume_cob, self.effort_limit, self.armature, self.damping,
                self.friction, self.cylinder_link, self.cylinder_start, self.cylinder_end,
                self.cylinder_radius, self.cylinder_cd, self.tool, self.task_rows.tolist(),
                self.fluid_density, self.gravity, self.current)
        except ValueError as exc:
            raise ModelBuildError(f'arm {arm.name} ({arm.source}): {exc}') from None
        self.size = self.core.size
        self.fields: dict[str, tuple[int, tuple[int, ...]]] = {
            name: (offset, tuple(shape)) for name, offset, shape in self.core.layout}
        # name -> (index or slice into a sample's row, shape of the field), for the views
        self.views: dict[str, tuple[int | slice, tuple[int, ...]]] = {
            name: (offset, shape) if not shape else
            (slice(offset, offset + int(np.prod(shape))), shape)
            for name, (offset, shape) in self.fields.items()}
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


_MODELS: dict[int, CompiledModel] = {}          # id(arm) -> CompiledModel, while the arm lives


def compiled_model(arm: Arm) -> CompiledModel:
    """The CompiledModel of `arm`, built on first use and kept while the (immutable) arm lives
    (outside the arm, so that an Arm still pickles to worker processes as plain data)."""
    model = _MODELS.get(id(arm))
    if model is None or model.arm_ref() is not arm:
        model = CompiledModel(arm)
        _MODELS[id(arm)] = model
        weakref.finalize(arm, _MODELS.pop, id(arm), None)
    return model
