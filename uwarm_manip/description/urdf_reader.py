"""The URDF reader: XML text -> `Robot` (links and joints by name), lenient where urdfdom is.

xml.etree against the URDF elements and attributes of the ROS URDF XML specification. What
urdfdom (the reference parser, used by robot_state_publisher, MoveIt, Pinocchio) ignores is
skipped with one warning line each, naming the element path in XPath form: an unknown element
or attribute (`<material>` or `<surface>` inside `<collision>`, `<origin>` directly in
`<link>`), stray text, an identical duplicate of a single element (two equal `<origin>`s). What
the model uses stays strict: a duplicate with different values, a malformed number, a missing
attribute, an unexpanded xacro element are `UrdfError`s
`source: /robot/joint[@name='j2']/limit: problem`. With `strict`, warnings are errors too.

A revolute or prismatic joint whose `<limit lower>` equals `upper` cannot move: it is read as a
fixed joint placed at that value (anchors, finger tips). Elements of URDF that carry nothing
this model uses are skipped: <visual>, <material>, <transmission>, <gazebo>, <ros2_control>,
a joint's <calibration>, <safety_controller>; a joint's <dynamics> is read (damping, friction)
and used only when the hydrodynamics file asks for it. Units SI, frames as in the URDF.
"""
import xml.etree.ElementTree as ElementTree
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal, TypeAlias, TypeGuard
from xml.etree.ElementTree import Element

import numpy as np

from ..files.paths import PathArg
from .arm import Cylinder, JointType
from .errors import UrdfError
from .file_reader import FileReader, open_text
from .limits import URDF_ELEMENTS, URDF_FILE, QuantityName
from .load_warnings import Warn, resolve_warn
from .spatial import FloatArray, homogeneous, rigid_body_inertia, rpy_matrix, skew

UrdfJointType: TypeAlias = Literal['revolute', 'continuous', 'prismatic', 'fixed', 'floating',
                                   'planar']
JOINT_TYPES: tuple[UrdfJointType, ...] = ('revolute', 'continuous', 'prismatic', 'fixed',
                                          'floating', 'planar')
# The URDF joint types that move, and the `Joint.type` each becomes.
MOVING: dict[UrdfJointType, JointType] = {'revolute': 'revolute', 'continuous': 'revolute',
                                          'prismatic': 'prismatic'}
GeometryKind: TypeAlias = Literal['cylinder', 'box', 'sphere', 'mesh']
GEOMETRIES: dict[GeometryKind, tuple[str, ...]] = {
    'cylinder': ('radius', 'length'), 'box': ('size',), 'sphere': ('radius',),
    'mesh': ('filename', 'scale')}
XACRO_NAMESPACE = '{http://www.ros.org/wiki/xacro}'
# Elements of URDF that carry nothing this model uses (skipped with their contents).
_SKIPPED_ROBOT = ('material', 'transmission', 'gazebo', 'ros2_control')
_JOINT_IGNORED = {'calibration': ('rising', 'falling', 'reference_position'),
                  'safety_controller': ('soft_lower_limit', 'soft_upper_limit', 'k_position',
                                        'k_velocity')}


def _is_joint_type(text: str | None) -> TypeGuard[UrdfJointType]:
    return text in JOINT_TYPES


def _is_geometry(text: str) -> TypeGuard[GeometryKind]:
    return text in GEOMETRIES


def joint_motion(kind: str, axis: FloatArray, value: float) -> FloatArray:
    """4x4 motion of a joint of `kind` ('revolute' | 'continuous' | 'prismatic') by `value`
    (rad | m) about / along the unit `axis`, in the joint frame."""
    out = np.eye(4)
    if kind == 'prismatic':
        out[:3, 3] = value * axis
    else:
        k = skew(axis)
        out[:3, :3] = np.eye(3) + np.sin(value) * k + (1.0 - np.cos(value)) * k @ k
    return out


@dataclass(frozen=True)
class Inertial:
    """<inertial>: mass (kg) and inertia (kg m^2, about the COM) in the link frame."""
    mass: float
    com: FloatArray
    inertia: FloatArray

    @property
    def spatial_inertia(self) -> FloatArray:
        return rigid_body_inertia(self.mass, self.com, self.inertia)


@dataclass(frozen=True)
class Collision:
    """<collision>: `kind` of geometry, `pose` (4x4, the collision frame in the link frame),
    `size` (cylinder: radius, length; box: x, y, z; sphere: radius; mesh: empty). For a
    cylinder, its axis end points (m, link frame) and radius (the URDF cylinder lies along its
    collision frame's z, centred on its origin)."""
    path: str
    kind: GeometryKind
    pose: FloatArray
    size: tuple[float, ...] = ()
    start: FloatArray | None = None
    end: FloatArray | None = None
    radius: float | None = None

    def cylinder(self, cd: float) -> Cylinder:
        """This cylinder as a drag cylinder of coefficient `cd` (ValueError for another kind)."""
        if self.start is None or self.end is None or self.radius is None:
            raise ValueError(f'{self.path}: a {self.kind}, not a cylinder')
        return Cylinder(self.start, self.end, self.radius, cd)


@dataclass(frozen=True)
class UrdfLink:
    name: str
    path: str
    inertial: Inertial | None
    collisions: tuple[Collision, ...]


@dataclass(frozen=True)
class Mimic:
    """<mimic joint multiplier offset>: position = multiplier * q[joint] + offset."""
    joint: str
    multiplier: float
    offset: float


@dataclass(frozen=True)
class UrdfJoint:
    """<joint>: origin (4x4, child frame in parent frame at q = 0), unit axis, effort (None =
    no <limit effort>), lower / upper (None = not given), damping / friction of <dynamics>
    (None = not given), mimic (None or a Mimic). A revolute or prismatic joint with lower ==
    upper has type 'fixed' and its origin includes the motion to that value; `declared_type`
    keeps the URDF's type."""
    name: str
    path: str
    type: UrdfJointType
    parent: str
    child: str
    origin: FloatArray
    axis: FloatArray
    effort: float | None
    mimic: Mimic | None
    lower: float | None = None
    upper: float | None = None
    damping: float | None = None
    friction: float | None = None
    declared_type: str = ''

    @property
    def movable(self) -> bool:
        return self.type in MOVING

    def clamp(self, value: float) -> float:
        """`value` clamped into [lower, upper] (continuous joints: unchanged)."""
        if self.type == 'continuous':
            return value
        lower = -np.inf if self.lower is None else self.lower
        upper = np.inf if self.upper is None else self.upper
        return float(min(max(value, lower), upper))

    def motion(self, value: float) -> FloatArray:
        """The 4x4 child frame in the parent frame with the joint at `value` (rad | m)."""
        return self.origin @ joint_motion(self.type, self.axis, value)


@dataclass(frozen=True)
class Robot:
    """A parsed URDF: links and joints by name; `parent_joint[link]` the joint whose child it is,
    `child_joints[link]` the joints it is the parent of (document order)."""
    name: str
    source: str
    links: dict[str, UrdfLink]
    joints: dict[str, UrdfJoint]
    parent_joint: dict[str, str]
    child_joints: dict[str, tuple[str, ...]]

    def error(self, path: str, problem: str) -> UrdfError:
        return UrdfError(f'{self.source}: {path}: {problem}')

    @property
    def roots(self) -> list[str]:
        return [name for name in self.links if name not in self.parent_joint]


def read_urdf(path: PathArg, warn: Warn | None = None, strict: bool = False,
              xacro_args: Mapping[str, str] | None = None,
              package_paths: Sequence[PathArg] = ()) -> Robot:
    """Parse a URDF file (see `parse_urdf`); a `.xacro` file is expanded first with
    `xacro_args` ({name: value}) and `package_paths` (see `xacro_files.expand_xacro`)."""
    text = description_text(path, warn, xacro_args, package_paths)
    return parse_urdf(text, source=str(path), warn=warn, strict=strict)


def description_text(path: PathArg, warn: Warn | None = None,
                     xacro_args: Mapping[str, str] | None = None,
                     package_paths: Sequence[PathArg] = ()) -> str:
    """The URDF XML text of a URDF file, or of a `.xacro` file expanded (see `read_urdf`)."""
    from .xacro_files import expand_xacro, is_xacro
    if is_xacro(path):
        return expand_xacro(path, xacro_args, package_paths, warn)
    if xacro_args or package_paths:
        raise UrdfError(f'{path}: xacro arguments and package paths go with a .xacro file')
    with open_text(path, URDF_FILE, UrdfError) as stream:
        return stream.read()


def parse_urdf(text: str, source: str = '<string>', warn: Warn | None = None,
               strict: bool = False) -> Robot:
    """Parse URDF XML text (a file's content or a `robot_description` string) into a `Robot`.
    `warn(line)` receives the warnings (default: Python DescriptionWarnings); with `strict`
    they are ArmFileErrors. At most `limits.URDF_FILE` bytes and `limits.URDF_ELEMENTS` links
    and joints (checked before they are read); the tree checks are linear in their number."""
    size = len(text)                        # characters: at most the bytes of UTF-8
    if 4 * size > URDF_FILE.limit >= size:  # could be over in bytes: count them
        size = len(text.encode('utf-8', 'replace'))
    if size > URDF_FILE.limit:
        raise UrdfError(f'{source}: the description is {size} bytes, more than the '
                        f'{URDF_FILE.text} accepted ({URDF_FILE.reason})')
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        hint = ' (unexpanded xacro? run xacro first)' if 'unbound prefix' in str(exc) else ''
        raise UrdfError(f'{source}: not valid XML: {exc}{hint}') from None
    reader = _Reader(source, resolve_warn(warn), strict)
    if root.tag != 'robot':
        raise reader.error(f'/{root.tag}', 'the root element must be <robot>')
    for tag in ('link', 'joint'):
        count = sum(1 for element in root if element.tag == tag)
        if count > URDF_ELEMENTS.limit:
            raise reader.error('/robot', f'has {count} <{tag}> elements, more than the '
                                         f'{URDF_ELEMENTS.limit} accepted '
                                         f'({URDF_ELEMENTS.reason})')
    reader.check(root, '/robot', required=('name',), optional=('version',),
                 children=('link', 'joint') + _SKIPPED_ROBOT)
    links: dict[str, UrdfLink] = {}
    joints: dict[str, UrdfJoint] = {}
    for index, element in enumerate(root):
        if element.tag in ('link', 'joint'):
            name = element.get('name')
            path = (f"/robot/{element.tag}[@name='{name}']" if name
                    else f'/robot/*[{index + 1}]')
            item = (_parse_link(reader, element, path) if element.tag == 'link'
                    else _parse_joint(reader, element, path))
            if item.name in (links if element.tag == 'link' else joints):
                raise reader.error(path, f'a second <{element.tag}> named {item.name!r}')
            if isinstance(item, UrdfLink):
                links[item.name] = item
            else:
                joints[item.name] = item
    parent_joint: dict[str, str] = {}
    child_joints: dict[str, list[str]] = {name: [] for name in links}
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
    _check_no_loop(reader, links, joints, parent_joint)
    for joint in joints.values():
        if joint.mimic is not None and joint.mimic.joint not in joints:
            raise reader.error(f'{joint.path}/mimic/@joint',
                               f'no <joint> named {joint.mimic.joint!r}')
    return Robot(root.attrib['name'], source, links, joints, parent_joint,
                 {k: tuple(v) for k, v in child_joints.items()})


def _check_no_loop(reader: FileReader, links: Mapping[str, UrdfLink],
                   joints: Mapping[str, UrdfJoint], parent_joint: Mapping[str, str]) -> None:
    """Refuse joints that form a loop. Every link has at most one parent (checked before), so
    following parents from a link either reaches a root or comes back to a link of the same
    walk; links known to reach a root end later walks: linear in the number of links."""
    reaches_root: set[str] = set()
    for name in links:
        walk: list[str] = []
        on_walk: set[str] = set()
        link = name
        while link in parent_joint and link not in reaches_root:
            if link in on_walk:
                raise reader.error(joints[parent_joint[link]].path,
                                   f'the joints form a loop through link {link!r}')
            walk.append(link)
            on_walk.add(link)
            link = joints[parent_joint[link]].parent
        reaches_root.update(walk)


# An element as `_canonical` compares it: tag, attributes, text, children.
_Canonical: TypeAlias = tuple[object, tuple[tuple[str, str], ...], str, tuple['_Canonical', ...]]


def _canonical(element: Element) -> _Canonical:
    """A comparable form of an element: tag, attributes (whitespace-normalised), text, children."""
    return (element.tag, tuple(sorted((k, ' '.join(v.split())) for k, v in element.attrib.items())),
            (element.text or '').strip(), tuple(_canonical(child) for child in element))


class _Reader(FileReader):
    """FileReader errors for XML (paths are element paths, values are attribute strings), and
    warnings for what urdfdom ignores (`warn(line)`, or an error with `strict`)."""

    error_type = UrdfError

    def __init__(self, source: str, warn: Warn, strict: bool) -> None:
        super().__init__(source)
        self._warn = warn
        self.strict = strict

    def warn(self, path: str, problem: str) -> None:
        line = f'{self.source}: {path}: {problem}'
        if self.strict:
            raise UrdfError(f'{line} (an error in strict mode)')
        self._warn(line)

    def check(self, element: Element, path: str, required: Collection[str] = (),
              optional: Collection[str] = (), children: Collection[str] = ()) -> None:
        """Warn about (and so skip) child elements, attributes and text that are not in the
        given lists; refuse xacro elements and missing required attributes."""
        for tag in (child.tag for child in element):
            if not isinstance(tag, str):
                continue                            # comments, processing instructions
            if tag.startswith(XACRO_NAMESPACE):
                raise self.error(f'{path}/xacro:{tag[len(XACRO_NAMESPACE):]}',
                                 'xacro element (unexpanded xacro? give the .xacro file, '
                                 'it is expanded, or run xacro first)')
            if tag not in children:
                allowed = ', '.join(f'<{c}>' for c in children) or 'none'
                self.warn(f'{path}/{tag}', f'unknown element, ignored (URDF has here: '
                                           f'{allowed})')
        unknown = sorted(set(element.attrib) - set(required) - set(optional))
        if unknown:
            allowed = ', '.join(sorted(set(required) | set(optional))) or 'none'
            self.warn(path, f'unknown attribute(s) {", ".join(unknown)}, ignored (URDF has '
                            f'here: {allowed})')
        missing = [a for a in required if a not in element.attrib]
        if missing:
            raise self.error(path, f'missing attribute(s) {", ".join(missing)}')
        text = (element.text or '').strip()
        if text:
            self.warn(path, f'unexpected text {text[:40]!r}, ignored')

    def only(self, element: Element, tag: str, path: str) -> Element | None:
        """The child <tag> of `element` (None if absent). Identical repetitions are a warning
        (the first is used, as urdfdom does); repetitions that differ are an error."""
        found = element.findall(tag)
        if len(found) > 1:
            if any(_canonical(f) != _canonical(found[0]) for f in found[1:]):
                raise self.error(f'{path}/{tag}', f'appears {len(found)} times with different '
                                                  f'content (at most once)')
            self.warn(f'{path}/{tag}[2]', f'identical repetition of <{tag}> '
                                          f'({len(found)} in all), ignored')
        return found[0] if found else None

    def numbers(self, element: Element, attribute: str, path: str, count: int,
                default: Sequence[float] | None = None, quantity: QuantityName | None = None,
                positive: bool = False) -> FloatArray:
        """Attribute `attribute` as `count` whitespace-separated finite numbers, each within
        the plausible range of `quantity` (a `limits.QUANTITIES` name, the table every
        description route shares; with `positive`, > 0 and at least its smallest); errors name
        it XPath-style as `path/@attribute`."""
        text = element.get(attribute)
        if text is None:
            if default is None:
                raise self.error(path, f'missing attribute {attribute}')
            return np.array(default, dtype=float)
        values: FloatArray | None
        try:
            values = np.array([float(v) for v in text.split()])
        except ValueError:
            values = None
        if values is None or len(values) != count or not np.all(np.isfinite(values)):
            hint = ' (unexpanded xacro expression?)' if '$' in text else ''
            raise self.error(f'{path}/@{attribute}',
                             f'{text[:60]!r} must be {count} finite number(s){hint}')
        if positive and not np.all(values > 0):
            raise self.error(f'{path}/@{attribute}', f'must be {count} positive number(s), got '
                                                     f'{text[:60]!r}')
        if quantity is not None:
            for value in values:
                self.plausible(float(value), f'{path}/@{attribute}', quantity, positive=positive)
        return values

    def scalar(self, element: Element, attribute: str, path: str, minimum: float | None = None,
               positive: bool = False, quantity: QuantityName | None = None) -> float:
        value = float(self.numbers(element, attribute, path, 1)[0])
        return self.number(value, f'{path}/@{attribute}', quantity, minimum=minimum,
                           positive=positive)

    def optional_scalar(self, element: Element | None, attribute: str, path: str,
                        minimum: float | None = None,
                        quantity: QuantityName | None = None) -> float | None:
        if element is None or attribute not in element.attrib:
            return None
        return self.scalar(element, attribute, path, minimum=minimum, quantity=quantity)

    def origin(self, element: Element, path: str) -> FloatArray:
        """The 4x4 transform of the optional <origin xyz rpy> child (identity if absent)."""
        origin = self.only(element, 'origin', path)
        if origin is None:
            return np.eye(4)
        where = f'{path}/origin'
        self.check(origin, where, optional=('xyz', 'rpy'))
        xyz = self.numbers(origin, 'xyz', where, 3, default=(0.0, 0.0, 0.0), quantity='length')
        rpy = self.numbers(origin, 'rpy', where, 3, default=(0.0, 0.0, 0.0), quantity='angle')
        return homogeneous(rpy_matrix(*rpy), xyz)


def _parse_link(reader: _Reader, element: Element, path: str) -> UrdfLink:
    reader.check(element, path, required=('name',), children=('inertial', 'visual', 'collision'))
    inertial_element = reader.only(element, 'inertial', path)
    inertial = (None if inertial_element is None
                else _parse_inertial(reader, inertial_element, f'{path}/inertial'))
    collisions = tuple(_parse_collision(reader, item, f'{path}/collision[{k + 1}]')
                       for k, item in enumerate(element.findall('collision')))
    return UrdfLink(element.attrib['name'], path, inertial, collisions)


def _parse_inertial(reader: _Reader, element: Element, path: str) -> Inertial:
    reader.check(element, path, children=('origin', 'mass', 'inertia'))
    frame = reader.origin(element, path)
    mass_element, inertia_element = (reader.only(element, tag, path)
                                     for tag in ('mass', 'inertia'))
    if mass_element is None or inertia_element is None:
        raise reader.error(path, 'needs <mass> and <inertia>')
    reader.check(mass_element, f'{path}/mass', required=('value',))
    mass = reader.scalar(mass_element, 'value', f'{path}/mass', minimum=0.0, quantity='mass')
    names = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
    reader.check(inertia_element, f'{path}/inertia', required=names)
    ixx, ixy, ixz, iyy, iyz, izz = (reader.scalar(inertia_element, n, f'{path}/inertia',
                                                  quantity='inertia') for n in names)
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    reader.symmetric(tensor, f'{path}/inertia', definite=False)
    rotation = frame[:3, :3]
    return Inertial(mass, frame[:3, 3], rotation @ tensor @ rotation.T)


def _parse_collision(reader: _Reader, element: Element, path: str) -> Collision:
    reader.check(element, path, optional=('name',), children=('origin', 'geometry'))
    frame = reader.origin(element, path)
    geometry = reader.only(element, 'geometry', path)
    if geometry is None:
        raise reader.error(path, 'needs a <geometry>')
    where = f'{path}/geometry'
    shapes = [child for child in geometry if isinstance(child.tag, str)]
    unknown = [s.tag for s in shapes if s.tag not in GEOMETRIES]
    if unknown:                     # urdfdom refuses an unknown geometry too
        raise reader.error(f'{where}/{unknown[0]}', f'unknown geometry (URDF has '
                                                   f'{", ".join(f"<{g}>" for g in GEOMETRIES)})')
    reader.check(geometry, where, children=tuple(GEOMETRIES))
    if len(shapes) != 1:
        raise reader.error(where, f'must hold exactly one shape, got {len(shapes)}')
    shape = shapes[0]
    kind, where = shape.tag, f'{where}/{shape.tag}'
    if not _is_geometry(kind):
        raise AssertionError(kind)      # refused above as an unknown geometry
    if kind == 'mesh':
        reader.check(shape, where, required=('filename',), optional=('scale',))
        return Collision(path, kind, frame)
    reader.check(shape, where, required=GEOMETRIES[kind])
    if kind == 'box':
        size = reader.numbers(shape, 'size', where, 3, quantity='length', positive=True)
        return Collision(path, kind, frame, tuple(map(float, size)))
    radius = reader.scalar(shape, 'radius', where, positive=True, quantity='length')
    if kind == 'sphere':
        return Collision(path, kind, frame, (radius,))
    length = reader.scalar(shape, 'length', where, positive=True, quantity='length')
    half = 0.5 * length * frame[:3, 2]
    return Collision(path, kind, frame, (radius, length), frame[:3, 3] - half,
                     frame[:3, 3] + half, radius)


_POSITIONS: dict[str, QuantityName] = {'revolute': 'angle', 'prismatic': 'length'}
_DYNAMICS: tuple[Literal['damping', 'friction'], ...] = ('damping', 'friction')


def _parse_joint(reader: _Reader, element: Element, path: str) -> UrdfJoint:
    reader.check(element, path, required=('name', 'type'),
                 children=('origin', 'parent', 'child', 'axis', 'limit', 'mimic', 'dynamics')
                 + tuple(_JOINT_IGNORED))
    kind = element.get('type')
    if not _is_joint_type(kind):
        raise reader.error(path, f'type must be one of {", ".join(JOINT_TYPES)}, got {kind!r}')
    ends: dict[str, str] = {}
    for role in ('parent', 'child'):
        item = reader.only(element, role, path)
        if item is None:
            raise reader.error(path, f'needs a <{role} link="..."/>')
        reader.check(item, f'{path}/{role}', required=('link',))
        ends[role] = item.attrib['link']
    axis_element = reader.only(element, 'axis', path)
    axis = np.array([1.0, 0.0, 0.0])                           # the URDF default
    if axis_element is not None:
        reader.check(axis_element, f'{path}/axis', required=('xyz',))
        axis = reader.numbers(axis_element, 'xyz', f'{path}/axis', 3)
        if not np.linalg.norm(axis) > 0:
            raise reader.error(f'{path}/axis', 'xyz must not be the zero vector')
    axis = axis / np.linalg.norm(axis)
    limit = reader.only(element, 'limit', path)
    where = f'{path}/limit'
    if limit is not None:
        reader.check(limit, where, optional=('lower', 'upper', 'effort', 'velocity'))
        reader.optional_scalar(limit, 'velocity', where)
    position = _POSITIONS.get(kind)                                      # continuous: unused
    lower, upper = (reader.optional_scalar(limit, name, where, quantity=position)
                    for name in ('lower', 'upper'))
    effort = reader.optional_scalar(limit, 'effort', where, quantity='effort')
    if lower is not None and upper is not None and lower > upper and kind in MOVING:
        raise reader.error(where, f'lower {lower:g} is above upper {upper:g}')
    mimic_element, mimic = reader.only(element, 'mimic', path), None
    if mimic_element is not None:
        where = f'{path}/mimic'
        reader.check(mimic_element, where, required=('joint',), optional=('multiplier', 'offset'))
        multiplier, offset = (reader.optional_scalar(mimic_element, name, where)
                              for name in ('multiplier', 'offset'))
        mimic = Mimic(mimic_element.attrib['joint'], 1.0 if multiplier is None else multiplier,
                      0.0 if offset is None else offset)
    dynamics = reader.only(element, 'dynamics', path)
    if dynamics is not None:
        reader.check(dynamics, f'{path}/dynamics', optional=('damping', 'friction'))
    damping, friction = (reader.optional_scalar(dynamics, name, f'{path}/dynamics', minimum=0.0,
                                                quantity=name) for name in _DYNAMICS)
    for tag, attributes in _JOINT_IGNORED.items():
        item = reader.only(element, tag, path)
        if item is not None:
            reader.check(item, f'{path}/{tag}', optional=attributes)
    origin = reader.origin(element, path)
    declared, joint_type = kind, kind
    if kind in ('revolute', 'prismatic') and lower is not None and lower == upper:
        origin = origin @ joint_motion(kind, axis, lower)                 # cannot move
        joint_type = 'fixed'
    return UrdfJoint(element.attrib['name'], path, joint_type, ends['parent'], ends['child'],
                     origin, axis, effort, mimic, lower, upper, damping, friction, declared)


__all__ = ['Robot', 'UrdfLink', 'UrdfJoint', 'Inertial', 'Collision', 'Mimic', 'read_urdf',
           'parse_urdf', 'description_text', 'joint_motion', 'MOVING', 'JOINT_TYPES',
           'UrdfJointType', 'GeometryKind', 'GEOMETRIES']
