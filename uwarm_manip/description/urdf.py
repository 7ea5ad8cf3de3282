"""Arms from URDF: the base_link -> tip_link chain of a parsed URDF (`urdf_reader`) as an `Arm`.

Chain: the joints from `base_link` to `tip_link` in order. revolute, continuous (= revolute) and
prismatic joints become `Joint`s with parent_to_joint = the composed <origin>s since the previous
moving joint, axis = <axis>, joint_to_link = identity (arm.py), so each moving link's frame is the
URDF frame of the joint's child link; effort_limit = <limit effort> (N m or N). Fixed joints are
folded: a link rigidly attached (by fixed joints, on the path or hanging off it) to a moving
link is merged into it exactly (spatial inertias, added masses, volumes and cylinders summed in
the moving link's frame); links fixed to the base do not move and are left out. Movable joints
off the chain (gripper fingers, jaws) are locked at a value and folded in the same way; the
`Arm` lists them (`Arm.locked`) and `Arm.with_locked` folds again at other values. The
end-effector is the tip link's origin plus the hydrodynamics file's `arm.tool` (m, tip link
frame).
Units: SI (m, rad, kg, kg m^2, N m), frames as in the URDF (REP 103). docs/urdf.md says why the
reader is our own and not urdf_parser_py or yourdfpy.
"""
from collections import OrderedDict
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import replace
from typing import TypeAlias, TypedDict

import numpy as np

from ..files.paths import PathArg
from .arm import Arm, Cylinder, Joint, Link, LockedJoint
from .arm_file import JointProperty
from .hydro_file import Hydrodynamics, LinkHydrodynamics, load_hydrodynamics
from .load_warnings import Warn, resolve_warn
from .plausibility import Shape, com_problem, inertia_problems
from .spatial import FloatArray, inertia_to_parent, skew
from .urdf_reader import (
    MOVING,
    Collision,
    Inertial,
    Robot,
    UrdfJoint,
    UrdfLink,
    parse_urdf,
    read_urdf,
)

# (URDF link name, 4x4 pose in the frame of the moving link it is folded into)
Member: TypeAlias = tuple[str, FloatArray]
# A moving joint of the chain, the links it carries, and its placement (4x4) in the frame of the
# previous moving link.
_Body: TypeAlias = tuple[UrdfJoint, list[Member], FloatArray]


class _JointTerms(TypedDict):
    """`Joint`'s armature, damping and friction (see `_joint_properties`)."""
    armature: float
    damping: float
    friction: float


# ---------------------------------------------------------------------------- the chain


def chain_joints(robot: Robot, base_link: str, tip_link: str) -> list[UrdfJoint]:
    """The URDF joints from `base_link` down to `tip_link`, in order."""
    for role, name in (('base_link', base_link), ('tip_link', tip_link)):
        if name not in robot.links:
            raise robot.error('/robot', f'{role} {name!r} is not a link of robot {robot.name!r}')
    path, link = [], tip_link
    while link != base_link:
        if link not in robot.parent_joint:
            raise robot.error('/robot', f'tip_link {tip_link!r} is not below base_link '
                                        f'{base_link!r} (its root is {link!r})')
        joint = robot.joints[robot.parent_joint[link]]
        path.append(joint)
        link = joint.parent
    return path[::-1]


def base_fixed_frames(robot: Robot, base_link: str) -> tuple[tuple[str, FloatArray], ...]:
    """((link name, 4x4 pose in base_link's frame), ...) of every link rigidly attached to
    `base_link` by fixed joints, above it or below it (the vehicle's frames, sensor links, the
    arm's mounting plate), base_link itself first: where a sensor whose frame_id is one of them
    sits on the arm's base."""
    poses, stack = {base_link: np.eye(4)}, [base_link]
    while stack:
        link = stack.pop()
        neighbours = [(robot.joints[j].child, robot.joints[j].origin)
                      for j in robot.child_joints[link] if robot.joints[j].type == 'fixed']
        parent = robot.parent_joint.get(link)
        if parent is not None and robot.joints[parent].type == 'fixed':
            neighbours.append((robot.joints[parent].parent,
                               np.linalg.inv(robot.joints[parent].origin).astype(np.float64,
                                                                                 copy=False)))
        for other, relative in neighbours:
            if other not in poses:
                poses[other] = poses[link] @ relative
                stack.append(other)
    return tuple(poses.items())


def default_tip(robot: Robot, base_link: str) -> str:
    """The only leaf link below `base_link`; an error naming the candidates otherwise."""
    leaves: list[str] = []
    stack = [base_link]
    while stack:
        link = stack.pop()
        children = [robot.joints[j].child for j in robot.child_joints[link]]
        if not children and link != base_link:
            leaves.append(link)
        stack.extend(reversed(children))
    if len(leaves) != 1:
        found = ', '.join(sorted(leaves)) or 'none'
        raise robot.error('/robot', f'cannot choose tip_link: the end links below base_link '
                                    f'{base_link!r} are: {found}; give tip_link')
    return leaves[0]


class _Locks:
    """The values of the movable joints off the chain (rad | m): `values` (from `with_locked`),
    else the hydrodynamics file's `locked_joints`, else 0 clamped into the joint's limits. A
    mimic joint follows its joint (multiplier * value + offset)."""

    def __init__(self, robot: Robot, hydro: Hydrodynamics, chain: Sequence[UrdfJoint],
                 values: Mapping[str, float] | None, warn: Warn) -> None:
        self.robot, self.chain, self.warn = robot, {j.name for j in chain}, warn
        for name, value in hydro.locked_joints.items():
            where = f'locked_joints.{name}'
            joint = robot.joints.get(name)
            if joint is None:
                raise hydro.error(where, f'no joint named {name!r} in {robot.source}')
            problem = (f'is a fixed joint (declared {joint.declared_type}): nothing to lock'
                       if not joint.movable else
                       'is on the chain: it moves (choose another tip_link to lock it)'
                       if name in self.chain else
                       f'follows joint {joint.mimic.joint!r} (<mimic>): lock that joint'
                       if joint.mimic is not None else None)
            if problem is None and joint.clamp(value) != value:
                problem = (f'{value:g} is outside the joint\'s limits [{joint.lower:g}, '
                           f'{joint.upper:g}]')
            if problem:
                raise hydro.error(where, problem)
        self.values = {**hydro.locked_joints, **(values or {})}

    def value(self, joint: UrdfJoint) -> float:
        if joint.mimic is not None:
            if joint.mimic.joint in self.chain:
                raise self.robot.error(joint.path, f'follows chain joint {joint.mimic.joint!r} '
                                                   f'(<mimic>) and carries mass of the arm: a '
                                                   f'mimic joint cannot be folded')
            master = self.value(self.robot.joints[joint.mimic.joint])
            return joint.mimic.multiplier * master + joint.mimic.offset
        return float(self.values.get(joint.name, joint.clamp(0.0)))


def _rigid_members(robot: Robot, link: str, transform: FloatArray, on_path: Collection[str],
                   locks: _Locks, folded: dict[str, float]) -> list[Member]:
    """(link name, 4x4 pose in the moving link's frame) of `link` and every link attached to
    it off the path (`on_path`: links handled by the walk): through fixed joints, and through
    movable joints at their locked value (recorded in `folded`: joint name -> value)."""
    members: list[Member] = [(link, transform)]
    for name in robot.child_joints[link]:
        joint = robot.joints[name]
        if joint.child in on_path:
            continue
        if joint.movable:
            folded[name] = locks.value(joint)
            pose = joint.motion(folded[name])
        else:                               # fixed; floating and planar at their zero pose
            pose = joint.origin
            if joint.type != 'fixed':
                locks.warn(f'{robot.source}: {joint.path}: a {joint.type} joint off the chain: '
                           f'its links are held at the joint\'s zero pose')
        members += _rigid_members(robot, joint.child, transform @ pose, on_path, locks, folded)
    return members


class _Refold:
    """`Arm.refold`: the arm of the same description with other locked values, cached by value
    (the last CACHE arms). Rebuilding gives no warnings (the first build gave them)."""
    CACHE = 32

    def __init__(self, robot: Robot, hydro: Hydrodynamics, base_link: str,
                 tip_link: str) -> None:
        self.robot, self.hydro, self.chain = robot, hydro, (base_link, tip_link)
        self.cache: OrderedDict[tuple[tuple[str, float], ...], Arm] = OrderedDict()

    def __call__(self, values: Mapping[str, float]) -> Arm:
        key = tuple(sorted(values.items()))
        if key in self.cache:
            self.cache.move_to_end(key)
            return self.cache[key]
        return arm_from_urdf(self.robot, self.hydro, *self.chain, warn=_ignore, locked=values,
                             refold=self)

    def remember(self, arm: Arm) -> Arm:
        self.cache[tuple(sorted(arm.locked_values.items()))] = arm
        if len(self.cache) > self.CACHE:
            self.cache.popitem(last=False)
        return arm


def _ignore(message: str) -> None:
    """A `warn` that drops the message."""


def arm_from_urdf(robot: Robot, hydrodynamics: Hydrodynamics, base_link: str | None = None,
                  tip_link: str | None = None, warn: Warn | None = None,
                  locked: Mapping[str, float] | None = None, refold: _Refold | None = None) -> Arm:
    """The `Arm` of `robot` from base_link to tip_link with `hydrodynamics` (a
    `hydro_file.Hydrodynamics`). base_link / tip_link: arguments, else the hydrodynamics file's
    `chain`, else the URDF root / its only leaf. Movable joints off the chain are locked
    (`locked`: {name: rad | m} over the file's `locked_joints` and the default 0) and folded
    into the link they hang from; `warn(line)` receives the warnings."""
    base_link = base_link or hydrodynamics.base_link
    if base_link is None:
        roots = robot.roots
        if len(roots) != 1:
            raise robot.error('/robot', f'several root links ({", ".join(roots)}): give base_link')
        base_link = roots[0]
    tip_link = tip_link or hydrodynamics.tip_link or default_tip(robot, base_link)
    header = hydrodynamics.header.copy()
    if hydrodynamics.base_frame_given and header['base_frame'] != base_link:
        raise hydrodynamics.error('arm.base_frame', f'is {header["base_frame"]!r} but the chain '
                                                    f'starts at base_link {base_link!r}')
    path = chain_joints(robot, base_link, tip_link)
    locks = _Locks(robot, hydrodynamics, path, locked, resolve_warn(warn))
    on_path = {base_link} | {j.child for j in path}
    bodies: list[_Body] = []
    pending = np.eye(4)                   # next parent link in the current moving frame
    folded: dict[str, float] = {}
    for joint in path:
        if joint.type in ('floating', 'planar') or joint.mimic:
            what = 'a mimic joint' if joint.mimic else f'a {joint.type} joint'
            raise robot.error(joint.path, f'is {what} between {base_link!r} and {tip_link!r}: '
                                          f'only revolute, continuous, prismatic and fixed joints '
                                          f'can be part of a serial arm')
        pending = pending @ joint.origin
        if joint.type == 'fixed':
            if bodies:
                bodies[-1][1].extend(_rigid_members(robot, joint.child, pending, on_path, locks,
                                                    folded))
            continue
        _effort(robot, hydrodynamics, joint)
        bodies.append((joint, _rigid_members(robot, joint.child, np.eye(4), on_path, locks,
                                             folded), pending))
        pending = np.eye(4)
    if not bodies:
        raise robot.error('/robot', f'no revolute, continuous or prismatic joint between '
                                    f'{base_link!r} and {tip_link!r}')
    used: dict[str, FloatArray] = {}
    links = [_merged_link(robot, hydrodynamics, members, used) for _, members, _ in bodies]
    _check_unused(robot, hydrodynamics, used)
    _warn_implausible(robot, [m for _, members, _ in bodies for m, _ in members], locks.warn)
    _check_moves_inertia(robot, bodies, links)
    _check_joint_entries(robot, hydrodynamics)
    joints = [Joint(joint.name, MOVING[joint.type], placement, joint.axis, np.eye(4),
                    _effort(robot, hydrodynamics, joint), link,
                    **_joint_properties(hydrodynamics, joint))
              for (joint, _, placement), link in zip(bodies, links)]
    tool = pending[:3, :3] @ header['tool'] + pending[:3, 3]
    header['base_frame'], header['tool'] = base_link, tool
    header['source'] = f'{robot.source} + {hydrodynamics.source}'
    state_name = _state_names(hydrodynamics)
    locked_joints = tuple(_locked_joint(robot.joints[name], value, state_name(name))
                          for name, value in folded.items()
                          if robot.joints[name].mimic is None)
    state_names = tuple(state_name(j.name) for j in joints)
    every = state_names + tuple(j.state_name for j in locked_joints)
    twice = sorted({n for n in every if every.count(n) > 1})
    if twice:
        raise hydrodynamics.error('joint_names', f'JointState name(s) {", ".join(twice)} would '
                                                 f'stand for two joints')
    refold = refold or _Refold(robot, hydrodynamics, base_link, tip_link)
    return refold.remember(Arm(joints=tuple(joints), locked=locked_joints, refold=refold,
                               state_names=state_names,
                               fixed_frames=base_fixed_frames(robot, base_link), **header))


def _locked_joint(joint: UrdfJoint, value: float, state_name: str) -> LockedJoint:
    lower, upper = ((-np.inf, np.inf) if joint.type == 'continuous' else
                    (-np.inf if joint.lower is None else joint.lower,
                     np.inf if joint.upper is None else joint.upper))
    return LockedJoint(joint.name, state_name, value, lower, upper)


def _state_names(hydro: Hydrodynamics) -> Callable[[str], str]:
    """URDF joint name -> its JointState name (the file's joint_names, else the name itself)."""
    by_joint = {joint: state for state, joint in hydro.joint_names.items()}
    return lambda name: by_joint.get(name, name)


def _effort(robot: Robot, hydro: Hydrodynamics, joint: UrdfJoint) -> float:
    """The torque (force) limit of a chain joint: joints.<name>.effort, else <limit effort>."""
    entry = hydro.joints.get(joint.name)
    if entry is not None and entry.effort is not None:
        return entry.effort
    if joint.effort is None or not joint.effort > 0:
        problem = ('has no <limit effort="...">' if joint.effort is None
                   else f'effort must be positive, got {joint.effort:g}')
        raise robot.error(f'{joint.path}/limit', f'{problem}: the torque (force) limit is needed '
                                                 f'for manipulability; give it as '
                                                 f'joints.{joint.name}.effort in '
                                                 f'{hydro.source}')
    return joint.effort


def _joint_properties(hydro: Hydrodynamics, joint: UrdfJoint) -> _JointTerms:
    """armature, damping, friction of a chain joint: the file's `joints` entry, else (damping,
    friction with `joint_friction: urdf`) the URDF's <dynamics>, else 0."""
    entry = hydro.joints.get(joint.name)
    urdf: dict[str, float | None] = {'damping': joint.damping, 'friction': joint.friction} \
        if hydro.joint_friction == 'urdf' else {}

    def term(key: JointProperty) -> float:
        value = getattr(entry, key) if entry is not None else None
        return float(value if value is not None else urdf.get(key) or 0.0)
    return _JointTerms(armature=term('armature'), damping=term('damping'),
                       friction=term('friction'))


def _check_joint_entries(robot: Robot, hydro: Hydrodynamics) -> None:
    """`joints` and `joint_names` must name URDF joints (entries for joints off the chain are
    allowed and unused)."""
    entries = [(f'joints.{name}', name) for name in hydro.joints]
    entries += [(f'joint_names.{state}', name) for state, name in hydro.joint_names.items()]
    for where, name in entries:
        if name not in robot.joints:
            raise hydro.error(where, f'no joint named {name!r} in {robot.source}')


def _merged_link(robot: Robot, hydro: Hydrodynamics, members: Sequence[Member],
                 used: dict[str, FloatArray]) -> Link:
    """One moving link: every member's rigid body, added mass, buoyancy and cylinders summed in
    the moving link's frame (members: (URDF link name, 4x4 pose in that frame)). `used` gets
    each member's name -> its own added mass (6x6, its frame)."""
    rigid, added = np.zeros((6, 6)), np.zeros((6, 6))
    volume, volume_cob = 0.0, np.zeros(3)
    cylinders: list[Cylinder] = []
    for name, pose in members:
        urdf_link = robot.links[name]
        entry = hydro.links.get(name)
        if entry is None:
            if urdf_link.inertial is not None or urdf_link.collisions:
                raise hydro.error('links', f'no entry for link {name!r} (it has '
                                           f'<inertial> or <collision>: give at least its volume)')
            continue
        own = _rigid_inertia(hydro, urdf_link, entry)
        own_cylinders = _link_cylinders(hydro, urdf_link, entry)
        rotation, translation = pose[:3, :3], pose[:3, 3]
        rigid += inertia_to_parent(own, rotation, translation)
        if entry.added_mass is None and urdf_link.inertial is None and not own_cylinders \
                and entry.volume == 0:
            own_added = np.zeros((6, 6))            # nothing there to accelerate water
        else:
            own_added = hydro.added_mass(entry, own, own_cylinders)
        used[name] = own_added
        added += inertia_to_parent(own_added, rotation, translation)
        if entry.cob is not None:
            cob = entry.cob
        elif urdf_link.inertial is not None:
            cob = urdf_link.inertial.com
        elif entry.volume > 0:
            raise hydro.error(f'{entry.path}.cob', 'required: link has no <inertial> whose '
                                                   'origin could be the centre of buoyancy')
        else:
            cob = np.zeros(3)
        volume += entry.volume
        volume_cob += entry.volume * (rotation @ cob + translation)
        cylinders += [Cylinder(rotation @ c.start + translation, rotation @ c.end + translation,
                               c.radius, c.cd) for c in own_cylinders]
    mass, com, inertia = _split_spatial_inertia(rigid)
    return Link(mass, com, inertia, volume, volume_cob / volume if volume > 0 else com, added,
                tuple(cylinders))


def _rigid_inertia(hydro: Hydrodynamics, urdf_link: UrdfLink,
                   entry: LinkHydrodynamics) -> FloatArray:
    """The link's 6x6 rigid-body inertia: its <inertial>, scaled to the entry's `mass` (same
    COM, inertia about it scaled alike) when given."""
    inertial = urdf_link.inertial
    if entry.mass is None:
        return inertial.spatial_inertia if inertial is not None else np.zeros((6, 6))
    if inertial is None or not inertial.mass > 0:
        raise hydro.error(f'{entry.path}.mass', f'{urdf_link.path} has no <inertial> mass to '
                                                f'scale')
    return inertial.spatial_inertia * (entry.mass / inertial.mass)


def _link_cylinders(hydro: Hydrodynamics, urdf_link: UrdfLink,
                    entry: LinkHydrodynamics) -> tuple[Cylinder, ...]:
    """A URDF link's drag cylinders (link frame): the hydrodynamics file's override, else its
    <collision> cylinders with the entry's (or the default) cd."""
    if entry.cylinders is not None:
        return entry.cylinders
    for collision in urdf_link.collisions:
        if collision.kind != 'cylinder':
            raise hydro.error(f'{entry.path}.cylinders',
                              f'missing: {collision.path} is a {collision.kind}, not a cylinder; '
                              f'describe the link\'s drag with cylinders (or cylinders: [])')
    if not urdf_link.collisions:
        return ()
    if entry.cd is None:
        raise hydro.error(f'{entry.path}.cd', 'missing (and no defaults.cd): the drag coefficient '
                                              'of the link\'s <collision> cylinders')
    return tuple(c.cylinder(entry.cd) for c in urdf_link.collisions)


def _split_spatial_inertia(spatial: FloatArray) -> tuple[float, FloatArray, FloatArray]:
    """(mass, com, inertia about the COM) of a 6x6 rigid-body inertia about a frame origin."""
    mass = spatial[0, 0]
    if not mass > 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    first_moment = spatial[3:, :3]                 # m [c]x
    com = np.array([first_moment[2, 1], first_moment[0, 2], first_moment[1, 0]]) / mass
    c = skew(com)
    inertia = spatial[3:, 3:] + mass * c @ c
    return float(mass), com, 0.5 * (inertia + inertia.T)


def _warn_implausible(robot: Robot, names: Iterable[str], warn: Warn) -> None:
    """Plausibility warnings (see `plausibility`) for the URDF links folded into the arm."""
    for name in names:
        link = robot.links[name]
        inertial = link.inertial
        if inertial is None:
            continue
        where = f'{robot.source}: {link.path}/inertial'
        problems = inertia_problems(inertial.mass, inertial.inertia)
        if all(c.kind != 'mesh' for c in link.collisions):
            shapes: list[Shape] = [(c.kind, c.pose, c.size) for c in link.collisions]
            problem = com_problem(inertial.com, shapes)
            if problem:
                problems.append(problem)
        for text in problems:
            warn(f'{where}: {text}')


def _check_unused(robot: Robot, hydro: Hydrodynamics, used: Mapping[str, FloatArray]) -> None:
    """Entries must name URDF links (typos are errors); entries for links outside this chain
    (fixed to the base, beyond tip_link, on another branch) are allowed and unused, so that one
    file serves every base_link / tip_link choice."""
    for name in hydro.links:
        if name not in used and name not in robot.links:
            raise hydro.error(f'links.{name}', f'no link named {name!r} in {robot.source}')


def _check_moves_inertia(robot: Robot, bodies: Sequence[_Body], links: Sequence[Link]) -> None:
    """Every moving joint must carry some inertia beyond it, or M is singular."""
    carried = False
    for (joint, members, _), link in reversed(list(zip(bodies, links))):
        carried = carried or link.mass > 0 or bool(np.any(link.inertia)) \
            or bool(np.any(link.added_mass))
        if not carried:
            names = ', '.join(m for m, _ in members)
            raise robot.error(joint.path, f'moves no mass: links {names} and those after them '
                                          f'have no <inertial> (the mass matrix would be '
                                          f'singular)')


def load_urdf_arm(urdf_path: PathArg, hydrodynamics_path: PathArg,
                  base_link: str | None = None, tip_link: str | None = None,
                  warn: Warn | None = None, strict: bool = False,
                  xacro_args: Mapping[str, str] | None = None,
                  package_paths: Sequence[PathArg] = ()) -> Arm:
    """The `Arm` of a URDF (or .xacro) file and a hydrodynamics file (see `arm_from_urdf`);
    `warn`, `strict`, `xacro_args` and `package_paths` as in `urdf_reader.read_urdf`."""
    robot = read_urdf(urdf_path, warn, strict, xacro_args, package_paths)
    return urdf_description_arm(robot, hydrodynamics_path, base_link, tip_link, warn)


def urdf_description_arm(robot: Robot, hydrodynamics_path: PathArg,
                         base_link: str | None = None, tip_link: str | None = None,
                         warn: Warn | None = None,
                         joint_names: Mapping[str, str] | None = None) -> Arm:
    """The `Arm` of a parsed URDF (`Robot`, e.g. from a robot_description string) and a
    hydrodynamics file; the robot name is the default arm name. `joint_names` ({JointState
    name: URDF joint name}) are added to (and replace for the same joint) the file's."""
    hydro = load_hydrodynamics(hydrodynamics_path, default_name=robot.name)
    if joint_names:
        kept = {s: j for s, j in hydro.joint_names.items() if j not in set(joint_names.values())}
        hydro = replace(hydro, joint_names={**kept, **joint_names})
    return arm_from_urdf(robot, hydro, base_link, tip_link, warn=warn)


__all__ = ['Robot', 'UrdfLink', 'UrdfJoint', 'Inertial', 'Collision', 'read_urdf', 'parse_urdf',
           'chain_joints', 'default_tip', 'arm_from_urdf', 'load_urdf_arm',
           'urdf_description_arm']
