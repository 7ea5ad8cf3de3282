"""Arms from URDF: a strict URDF reader and the base_link -> tip_link chain as an `Arm`.

Reader: xml.etree with a whitelist of the URDF elements and attributes (ROS URDF XML
specification); anything else (unknown element or attribute, stray text, unexpanded xacro)
is an `ArmFileError` `source: /robot/joint[@name='j2']/limit: problem`, the element path in
XPath form. Elements that do not change the model are checked for being elements of URDF and
then skipped: <visual>, <material>, <transmission>, <gazebo>, <ros2_control>, and the joint's
<dynamics>, <calibration>, <safety_controller> (the model has no joint friction).
docs/urdf.md says why this is not urdf_parser_py or yourdfpy.

Chain: the joints from `base_link` to `tip_link` in order. revolute, continuous (= revolute) and
prismatic joints become `Joint`s with parent_to_joint = the composed <origin>s since the previous
moving joint, axis = <axis>, joint_to_link = identity (arm.py), so each moving link's frame is the
URDF frame of the joint's child link; effort_limit = <limit effort> (N m or N). Fixed joints are
folded: a link rigidly attached (by fixed joints, on the path or hanging off it) to a moving
link is merged into it exactly (spatial inertias, added masses, volumes and cylinders summed in
the moving link's frame); links fixed to the base do not move and are left out, as are subtrees
behind a movable joint off the path (e.g. gripper fingers beyond tip_link). The end-effector is
the tip link's origin plus the hydrodynamics file's `arm.tool` (m, tip link frame).
Units: SI (m, rad, kg, kg m^2, N m), frames as in the URDF (REP 103).
"""
from dataclasses import dataclass
from typing import Dict, Optional, Tuple
import xml.etree.ElementTree as ElementTree

import numpy as np

from .arm import Arm, Cylinder, Joint, Link
from .arm_file import ArmFileError, FileReader, open_text
from .hydro_file import load_hydrodynamics
from .spatial import homogeneous, inertia_to_parent, rigid_body_inertia, rpy_matrix, skew

JOINT_TYPES = ('revolute', 'continuous', 'prismatic', 'fixed', 'floating', 'planar')
MOVING = {'revolute': 'revolute', 'continuous': 'revolute', 'prismatic': 'prismatic'}
GEOMETRIES = {'cylinder': ('radius', 'length'), 'box': ('size',), 'sphere': ('radius',),
              'mesh': ('filename', 'scale')}
# Elements of URDF that carry nothing this model uses (skipped with their contents).
_SKIPPED_ROBOT = ('material', 'transmission', 'gazebo', 'ros2_control')
_JOINT_IGNORED = {'dynamics': ('damping', 'friction'),
                  'calibration': ('rising', 'falling', 'reference_position'),
                  'safety_controller': ('soft_lower_limit', 'soft_upper_limit', 'k_position',
                                        'k_velocity')}


@dataclass(frozen=True)
class Inertial:
    """<inertial>: mass (kg) and inertia (kg m^2, about the COM) in the link frame."""
    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @property
    def spatial_inertia(self):
        return rigid_body_inertia(self.mass, self.com, self.inertia)


@dataclass(frozen=True)
class Collision:
    """<collision>: `kind` of geometry; for a cylinder its axis end points (m, link frame) and
    radius (the URDF cylinder lies along its collision frame's z, centred on its origin)."""
    path: str
    kind: str
    start: Optional[np.ndarray] = None
    end: Optional[np.ndarray] = None
    radius: Optional[float] = None


@dataclass(frozen=True)
class UrdfLink:
    name: str
    path: str
    inertial: Optional[Inertial]
    collisions: Tuple[Collision, ...]


@dataclass(frozen=True)
class UrdfJoint:
    """<joint>: origin (4x4, child frame in parent frame at q = 0), unit axis, effort (None =
    no <limit effort>), mimic (has a <mimic> element)."""
    name: str
    path: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    effort: Optional[float]
    mimic: bool


@dataclass(frozen=True)
class Robot:
    """A parsed URDF: links and joints by name; `parent_joint[link]` the joint whose child it is,
    `child_joints[link]` the joints it is the parent of (document order)."""
    name: str
    source: str
    links: Dict[str, UrdfLink]
    joints: Dict[str, UrdfJoint]
    parent_joint: Dict[str, str]
    child_joints: Dict[str, Tuple[str, ...]]

    def error(self, path, problem):
        return ArmFileError(f'{self.source}: {path}: {problem}')

    @property
    def roots(self):
        return [name for name in self.links if name not in self.parent_joint]


# ---------------------------------------------------------------------------- reading


def read_urdf(path):
    """Parse a URDF file (see `parse_urdf`)."""
    with open_text(path) as stream:
        text = stream.read()
    return parse_urdf(text, source=str(path))


def parse_urdf(text, source='<string>'):
    """Parse URDF XML text (a file's content or a `robot_description` string) into a `Robot`."""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        hint = ' (unexpanded xacro? run xacro first)' if 'unbound prefix' in str(exc) else ''
        raise ArmFileError(f'{source}: not valid XML: {exc}{hint}') from None
    reader = _Reader(source)
    if root.tag != 'robot':
        raise reader.error(f'/{root.tag}', 'the root element must be <robot>')
    reader.check(root, '/robot', required=('name',), optional=('version',),
                 children=('link', 'joint') + _SKIPPED_ROBOT)
    links, joints = {}, {}
    for index, element in enumerate(root):
        if element.tag in ('link', 'joint'):
            table, parse = ((links, _parse_link) if element.tag == 'link'
                            else (joints, _parse_joint))
            name = element.get('name')
            path = (f"/robot/{element.tag}[@name='{name}']" if name
                    else f'/robot/*[{index + 1}]')
            item = parse(reader, element, path)
            if item.name in table:
                raise reader.error(path, f'a second <{element.tag}> named {item.name!r}')
            table[item.name] = item
    parent_joint, child_joints = {}, {name: [] for name in links}
    for joint in joints.values():
        for role in ('parent', 'child'):
            if getattr(joint, role) not in links:
                raise reader.error(f'{joint.path}/{role}',
                                   f'no <link> named {getattr(joint, role)!r}')
        if joint.child in parent_joint:
            raise reader.error(joint.path, f'link {joint.child!r} is already the child of joint '
                                           f'{parent_joint[joint.child]!r} (URDF is a tree)')
        parent_joint[joint.child] = joint.name
        child_joints[joint.parent].append(joint.name)
    for name in links:                  # one parent per link: a loop is the only non-tree
        seen, link = set(), name
        while link in parent_joint:
            if link in seen:
                raise reader.error(joints[parent_joint[link]].path,
                                   f'the joints form a loop through link {link!r}')
            seen.add(link)
            link = joints[parent_joint[link]].parent
    return Robot(root.get('name'), source, links, joints, parent_joint,
                 {k: tuple(v) for k, v in child_joints.items()})


class _Reader(FileReader):
    """FileReader errors for XML: paths are element paths, values are attribute strings."""

    def check(self, element, path, required=(), optional=(), children=()):
        """Reject attributes, child elements and text that are not in the given lists."""
        for tag in (child.tag for child in element):
            if tag.startswith('{'):
                raise self.error(f'{path}/{tag}', 'namespaced element (unexpanded xacro? run '
                                                  'xacro first)')
            if tag not in children:
                allowed = ', '.join(f'<{c}>' for c in children) or 'none'
                raise self.error(f'{path}/{tag}', f'unknown element (allowed here: {allowed})')
        unknown = sorted(set(element.attrib) - set(required) - set(optional))
        if unknown:
            allowed = ', '.join(sorted(set(required) | set(optional))) or 'none'
            raise self.error(path, f'unknown attribute(s) {", ".join(unknown)} '
                                   f'(allowed: {allowed})')
        missing = [a for a in required if a not in element.attrib]
        if missing:
            raise self.error(path, f'missing attribute(s) {", ".join(missing)}')
        if (element.text or '').strip():
            raise self.error(path, f'unexpected text {element.text.strip()!r}')

    def only(self, element, tag, path):
        """The child <tag> of `element` (None if absent); more than one is an error."""
        found = element.findall(tag)
        if len(found) > 1:
            raise self.error(f'{path}/{tag}', f'appears {len(found)} times (at most once)')
        return found[0] if found else None

    def numbers(self, element, attribute, path, count, default=None):
        """Attribute `attribute` as `count` whitespace-separated finite numbers; errors name it
        XPath-style as `path/@attribute`."""
        text = element.get(attribute)
        if text is None:
            if default is None:
                raise self.error(path, f'missing attribute {attribute}')
            return np.array(default, dtype=float)
        try:
            values = np.array([float(v) for v in text.split()])
        except ValueError:
            values = None
        if values is None or len(values) != count or not np.all(np.isfinite(values)):
            hint = ' (unexpanded xacro expression?)' if '$' in text else ''
            raise self.error(f'{path}/@{attribute}',
                             f'{text!r} must be {count} finite number(s){hint}')
        return values

    def scalar(self, element, attribute, path, minimum=None, positive=False):
        value = float(self.numbers(element, attribute, path, 1)[0])
        return self.number(value, f'{path}/@{attribute}', minimum=minimum, positive=positive)

    def origin(self, element, path):
        """The 4x4 transform of the optional <origin xyz rpy> child (identity if absent)."""
        origin = self.only(element, 'origin', path)
        if origin is None:
            return np.eye(4)
        where = f'{path}/origin'
        self.check(origin, where, optional=('xyz', 'rpy'))
        xyz = self.numbers(origin, 'xyz', where, 3, default=(0.0, 0.0, 0.0))
        rpy = self.numbers(origin, 'rpy', where, 3, default=(0.0, 0.0, 0.0))
        return homogeneous(rpy_matrix(*rpy), xyz)


def _parse_link(reader, element, path):
    reader.check(element, path, required=('name',), children=('inertial', 'visual', 'collision'))
    inertial = reader.only(element, 'inertial', path)
    if inertial is not None:
        inertial = _parse_inertial(reader, inertial, f'{path}/inertial')
    collisions = tuple(_parse_collision(reader, item, f'{path}/collision[{k + 1}]')
                       for k, item in enumerate(element.findall('collision')))
    return UrdfLink(element.get('name'), path, inertial, collisions)


def _parse_inertial(reader, element, path):
    reader.check(element, path, children=('origin', 'mass', 'inertia'))
    frame = reader.origin(element, path)
    mass_element, inertia_element = (reader.only(element, tag, path)
                                     for tag in ('mass', 'inertia'))
    if mass_element is None or inertia_element is None:
        raise reader.error(path, 'needs <mass> and <inertia>')
    reader.check(mass_element, f'{path}/mass', required=('value',))
    mass = reader.scalar(mass_element, 'value', f'{path}/mass', minimum=0.0)
    names = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
    reader.check(inertia_element, f'{path}/inertia', required=names)
    ixx, ixy, ixz, iyy, iyz, izz = (reader.scalar(inertia_element, n, f'{path}/inertia')
                                    for n in names)
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    reader.symmetric(tensor, f'{path}/inertia', definite=False)
    rotation = frame[:3, :3]
    return Inertial(mass, frame[:3, 3], rotation @ tensor @ rotation.T)


def _parse_collision(reader, element, path):
    reader.check(element, path, optional=('name',), children=('origin', 'geometry'))
    frame = reader.origin(element, path)
    geometry = reader.only(element, 'geometry', path)
    if geometry is None:
        raise reader.error(path, 'needs a <geometry>')
    where = f'{path}/geometry'
    reader.check(geometry, where, children=tuple(GEOMETRIES))
    shapes = list(geometry)
    if len(shapes) != 1:
        raise reader.error(where, f'must hold exactly one shape, got {len(shapes)}')
    shape = shapes[0]
    kind, where = shape.tag, f'{where}/{shape.tag}'
    if kind != 'cylinder':
        reader.check(shape, where, optional=GEOMETRIES[kind])
        return Collision(path, kind)
    reader.check(shape, where, required=GEOMETRIES[kind])
    radius = reader.scalar(shape, 'radius', where, positive=True)
    half = 0.5 * reader.scalar(shape, 'length', where, positive=True) * frame[:3, 2]
    return Collision(path, kind, frame[:3, 3] - half, frame[:3, 3] + half, radius)


def _parse_joint(reader, element, path):
    reader.check(element, path, required=('name', 'type'),
                 children=('origin', 'parent', 'child', 'axis', 'limit', 'mimic')
                 + tuple(_JOINT_IGNORED))
    kind = element.get('type')
    if kind not in JOINT_TYPES:
        raise reader.error(path, f'type must be one of {", ".join(JOINT_TYPES)}, got {kind!r}')
    ends = {}
    for role in ('parent', 'child'):
        item = reader.only(element, role, path)
        if item is None:
            raise reader.error(path, f'needs a <{role} link="..."/>')
        reader.check(item, f'{path}/{role}', required=('link',))
        ends[role] = item.get('link')
    axis_element = reader.only(element, 'axis', path)
    axis = np.array([1.0, 0.0, 0.0])                           # the URDF default
    if axis_element is not None:
        reader.check(axis_element, f'{path}/axis', required=('xyz',))
        axis = reader.numbers(axis_element, 'xyz', f'{path}/axis', 3)
        if not np.linalg.norm(axis) > 0:
            raise reader.error(f'{path}/axis', 'xyz must not be the zero vector')
    effort = None
    limit = reader.only(element, 'limit', path)
    if limit is not None:
        reader.check(limit, f'{path}/limit', optional=('lower', 'upper', 'effort', 'velocity'))
        for name in ('lower', 'upper', 'velocity'):
            if name in limit.attrib:
                reader.scalar(limit, name, f'{path}/limit')
        if 'effort' in limit.attrib:
            effort = reader.scalar(limit, 'effort', f'{path}/limit')
    mimic = reader.only(element, 'mimic', path)
    if mimic is not None:
        reader.check(mimic, f'{path}/mimic', required=('joint',),
                     optional=('multiplier', 'offset'))
    for tag, attributes in _JOINT_IGNORED.items():
        item = reader.only(element, tag, path)
        if item is not None:
            reader.check(item, f'{path}/{tag}', optional=attributes)
    return UrdfJoint(element.get('name'), path, kind, ends['parent'], ends['child'],
                     reader.origin(element, path), axis / np.linalg.norm(axis), effort,
                     mimic is not None)


# ---------------------------------------------------------------------------- the chain


def chain_joints(robot, base_link, tip_link):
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


def default_tip(robot, base_link):
    """The only leaf link below `base_link`; an error naming the candidates otherwise."""
    leaves, stack = [], [base_link]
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


def _rigid_members(robot, link, transform, on_path):
    """(link name, 4x4 pose in the moving link's frame) of `link` and every link attached to
    it by fixed joints only, not following the path (`on_path`: links handled by the walk)."""
    members = [(link, transform)]
    for name in robot.child_joints[link]:
        joint = robot.joints[name]
        if joint.type == 'fixed' and joint.child not in on_path:
            members += _rigid_members(robot, joint.child, transform @ joint.origin, on_path)
    return members


def arm_from_urdf(robot, hydrodynamics, base_link=None, tip_link=None):
    """The `Arm` of `robot` from base_link to tip_link with `hydrodynamics` (a
    `hydro_file.Hydrodynamics`). base_link / tip_link: arguments, else the hydrodynamics file's
    `chain`, else the URDF root / its only leaf."""
    base_link = base_link or hydrodynamics.base_link
    if base_link is None:
        roots = robot.roots
        if len(roots) != 1:
            raise robot.error('/robot', f'several root links ({", ".join(roots)}): give base_link')
        base_link = roots[0]
    tip_link = tip_link or hydrodynamics.tip_link or default_tip(robot, base_link)
    header = dict(hydrodynamics.header)
    if hydrodynamics.base_frame_given and header['base_frame'] != base_link:
        raise hydrodynamics.error('arm.base_frame', f'is {header["base_frame"]!r} but the chain '
                                                    f'starts at base_link {base_link!r}')
    path = chain_joints(robot, base_link, tip_link)
    on_path = {base_link} | {j.child for j in path}
    bodies, pending = [], np.eye(4)       # pending: next parent link in the current moving frame
    for joint in path:
        if joint.type in ('floating', 'planar') or joint.mimic:
            what = 'a mimic joint' if joint.mimic else f'a {joint.type} joint'
            raise robot.error(joint.path, f'is {what} between {base_link!r} and {tip_link!r}: '
                                          f'only revolute, continuous, prismatic and fixed joints '
                                          f'can be part of a serial arm')
        pending = pending @ joint.origin
        if joint.type == 'fixed':
            if bodies:
                bodies[-1][1].extend(_rigid_members(robot, joint.child, pending, on_path))
            continue
        if joint.effort is None or not joint.effort > 0:
            problem = ('has no <limit effort="...">' if joint.effort is None
                       else f'effort must be positive, got {joint.effort:g}')
            raise robot.error(f'{joint.path}/limit', f'{problem}: the torque (force) limit is '
                                                     f'needed for manipulability')
        bodies.append((joint, _rigid_members(robot, joint.child, np.eye(4), on_path), pending))
        pending = np.eye(4)
    if not bodies:
        raise robot.error('/robot', f'no revolute, continuous or prismatic joint between '
                                    f'{base_link!r} and {tip_link!r}')
    used = set()
    links = [_merged_link(robot, hydrodynamics, members, used) for _, members, _ in bodies]
    _check_unused(robot, hydrodynamics, used)
    _check_moves_inertia(robot, bodies, links)
    joints = [Joint(joint.name, MOVING[joint.type], placement, joint.axis, np.eye(4),
                    joint.effort, link)
              for (joint, _, placement), link in zip(bodies, links)]
    tool = pending[:3, :3] @ header['tool'] + pending[:3, 3]
    header.update(base_frame=base_link, tool=tool,
                  source=f'{robot.source} + {hydrodynamics.source}')
    return Arm(joints=tuple(joints), **header)


def _merged_link(robot, hydro, members, used):
    """One moving link: every member's rigid body, added mass, buoyancy and cylinders summed in
    the moving link's frame (members: (URDF link name, 4x4 pose in that frame))."""
    rigid, added = np.zeros((6, 6)), np.zeros((6, 6))
    volume, volume_cob, cylinders = 0.0, np.zeros(3), []
    for name, pose in members:
        urdf_link = robot.links[name]
        entry = hydro.links.get(name)
        if entry is None:
            if urdf_link.inertial is not None or urdf_link.collisions:
                raise hydro.error('links', f'no entry for link {name!r} (it has '
                                           f'<inertial> or <collision>: give at least its volume)')
            continue
        used.add(name)
        own = (urdf_link.inertial.spatial_inertia if urdf_link.inertial is not None
               else np.zeros((6, 6)))
        own_cylinders = _link_cylinders(hydro, urdf_link, entry)
        rotation, translation = pose[:3, :3], pose[:3, 3]
        rigid += inertia_to_parent(own, rotation, translation)
        if entry.added_mass is None and urdf_link.inertial is None and not own_cylinders \
                and entry.volume == 0:
            own_added = np.zeros((6, 6))            # nothing there to accelerate water
        else:
            own_added = hydro.added_mass(entry, own, own_cylinders)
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


def _link_cylinders(hydro, urdf_link, entry):
    """A URDF link's drag cylinders (link frame): the hydrodynamics file's override, else its
    <collision> cylinders with the entry's (or the default) cd."""
    if entry.cylinders is not None:
        return entry.cylinders
    for collision in urdf_link.collisions:
        if collision.kind != 'cylinder':
            raise hydro.error(f'{entry.path}.cylinders',
                              f'missing: {collision.path} is a {collision.kind}, not a cylinder; '
                              f'describe the link\'s drag with cylinders (or cylinders: [])')
    if urdf_link.collisions and entry.cd is None:
        raise hydro.error(f'{entry.path}.cd', 'missing (and no defaults.cd): the drag coefficient '
                                              'of the link\'s <collision> cylinders')
    return tuple(Cylinder(c.start, c.end, c.radius, entry.cd) for c in urdf_link.collisions)


def _split_spatial_inertia(spatial):
    """(mass, com, inertia about the COM) of a 6x6 rigid-body inertia about a frame origin."""
    mass = spatial[0, 0]
    if not mass > 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    first_moment = spatial[3:, :3]                 # m [c]x
    com = np.array([first_moment[2, 1], first_moment[0, 2], first_moment[1, 0]]) / mass
    c = skew(com)
    inertia = spatial[3:, 3:] + mass * c @ c
    return float(mass), com, 0.5 * (inertia + inertia.T)


def _check_unused(robot, hydro, used):
    """Entries must name URDF links (typos are errors); entries for links outside this chain
    (fixed to the base, beyond tip_link, on another branch) are allowed and unused, so that one
    file serves every base_link / tip_link choice."""
    for name in hydro.links:
        if name not in used and name not in robot.links:
            raise hydro.error(f'links.{name}', f'no link named {name!r} in {robot.source}')


def _check_moves_inertia(robot, bodies, links):
    """Every moving joint must carry some inertia beyond it, or M is singular."""
    carried = False
    for (joint, members, _), link in reversed(list(zip(bodies, links))):
        carried = carried or link.mass > 0 or np.any(link.inertia) or np.any(link.added_mass)
        if not carried:
            names = ', '.join(m for m, _ in members)
            raise robot.error(joint.path, f'moves no mass: links {names} and those after them '
                                          f'have no <inertial> (the mass matrix would be '
                                          f'singular)')


def load_urdf_arm(urdf_path, hydrodynamics_path, base_link=None, tip_link=None):
    """The `Arm` of a URDF file and a hydrodynamics file (see `arm_from_urdf`)."""
    return urdf_description_arm(read_urdf(urdf_path), hydrodynamics_path, base_link, tip_link)


def urdf_description_arm(robot, hydrodynamics_path, base_link=None, tip_link=None):
    """The `Arm` of a parsed URDF (`Robot`, e.g. from a robot_description string) and a
    hydrodynamics file; the robot name is the default arm name."""
    hydro = load_hydrodynamics(hydrodynamics_path, default_name=robot.name)
    return arm_from_urdf(robot, hydro, base_link, tip_link)


__all__ = ['Robot', 'UrdfLink', 'UrdfJoint', 'Inertial', 'Collision', 'read_urdf', 'parse_urdf',
           'chain_joints', 'default_tip', 'arm_from_urdf', 'load_urdf_arm',
           'urdf_description_arm']
