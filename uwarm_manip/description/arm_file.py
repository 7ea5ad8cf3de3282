"""Arm description files (YAML, D-H kinematics) -> `Arm`, validated strictly.

Every problem raises `ArmFileError` naming the file, the key path (e.g. `joints[1].link.mass`) and
what is wrong (`file_reader`: one bounded line, hostile files refused). The schema is documented
in the README ("Arm files"), the plausible range of every quantity and the size limits in
`uwarm_manip.description.limits` (README "Limits of arm files"). Numbers may be written as plain
numbers or as small expressions with `pi` (e.g. `-pi/2`).
"""
import math
from collections.abc import Sequence
from typing import Literal, TypeAlias, TypedDict

import numpy as np

from ..files.paths import PathArg
from .added_mass import strip_added_mass
from .arm import (
    DEFAULT_TASK_SPACE,
    JOINT_TYPES,
    TASK_AXES,
    Arm,
    Cylinder,
    Joint,
    Link,
    TaskAxis,
    dh_joint_transforms,
)
from .file_reader import FileReader, YamlMapping, read_yaml, shown
from .limits import CYLINDERS, JOINTS, QuantityName
from .spatial import FloatArray, rigid_body_inertia

# Optional keys of a joint (default 0, >= 0), the `Joint` fields of the same names: armature
# (kg m^2 or kg), damping (N m s/rad or N s/m), friction (N m or N); see arm.Joint.
JointProperty: TypeAlias = Literal['armature', 'damping', 'friction']
JOINT_PROPERTIES: tuple[JointProperty, ...] = ('armature', 'damping', 'friction')


class ArmHeader(TypedDict):
    """The keyword arguments of `Arm` but joints (state_names, locked, ...), as the `arm` and
    `fluid` sections of an arm or hydrodynamics file give them (see `read_header`)."""
    name: str
    base_frame: str
    gravity: FloatArray
    task_space: tuple[TaskAxis, ...]
    tool: FloatArray
    fluid_density: float
    current: FloatArray
    source: str


class LinkProperties(TypedDict):
    """The keyword arguments of `Link` but added_mass (link frame; see `arm.Link`)."""
    mass: float
    com: FloatArray
    inertia: FloatArray
    volume: float
    cob: FloatArray
    cylinders: tuple[Cylinder, ...]


def load_arm(path: PathArg) -> Arm:
    """Load and validate a D-H arm file (see the README for the schema)."""
    return arm_from_dict(read_yaml(path), source=str(path))


def read_cylinders(reader: FileReader, value: object, path: str) -> tuple[Cylinder, ...]:
    """A list of drag cylinders `{from, to, radius, cd}` (link frame, m; cd -)."""
    cylinders = []
    for k, item in enumerate(reader.sequence(value, path, bound=CYLINDERS)):
        where = f'{path}[{k}]'
        entry = reader.mapping(item, where, required=('from', 'to', 'radius', 'cd'))
        start = reader.vector(entry['from'], f'{where}.from', 3, 'length')
        end = reader.vector(entry['to'], f'{where}.to', 3, 'length')
        if not np.linalg.norm(end - start) > 0:
            raise reader.error(where, 'from and to must differ (zero-length cylinder)')
        cylinders.append(Cylinder(
            start, end, reader.number(entry['radius'], f'{where}.radius', 'length', positive=True),
            reader.number(entry['cd'], f'{where}.cd', 'drag_coefficient', minimum=0.0)))
    return tuple(cylinders)


def read_added_mass(reader: FileReader, value: object, path: str, rigid_inertia: FloatArray,
                    cylinders: Sequence[Cylinder], density: float) -> FloatArray:
    """Resolve `{ratio: r}` | `{strip: {ca: Ca}}` | `{matrix: 6x6}` to a 6x6 matrix (link frame,
    about its origin, [linear; angular] order)."""
    entry = reader.mapping(value, path, optional=('ratio', 'strip', 'matrix'))
    if len(entry) != 1:
        raise reader.error(path, 'give exactly one of ratio, strip, matrix')
    (kind, spec), = entry.items()
    where = f'{path}.{kind}'
    if kind == 'ratio':
        return reader.number(spec, where, 'added_mass_ratio', minimum=0.0) * rigid_inertia
    if kind == 'strip':
        options = {} if spec is None else reader.mapping(spec, where, optional=('ca',))
        if not cylinders:
            raise reader.error(where, 'strip added mass needs the link to have cylinders')
        ca = reader.number(options.get('ca', 1.0), f'{where}.ca', 'added_mass_coefficient',
                           minimum=0.0)
        return strip_added_mass(cylinders, density, ca)
    matrix = reader.matrix(spec, where, 6, 6, 'added_mass')
    reader.symmetric(matrix, where, definite=False)
    return matrix


def _cylinder_link(reader: FileReader, value: object, path: str, start: FloatArray,
                   end: FloatArray) -> LinkProperties:
    """Link properties of the `cylinder` shorthand: a uniform rod from `start` to `end`."""
    spec = reader.mapping(value, path, required=('radius', 'cd', 'inertia'),
                          optional=('length', 'density', 'specific_gravity'))
    radius = reader.number(spec['radius'], f'{path}.radius', 'length', positive=True)
    span = end - start
    length = float(np.linalg.norm(span))
    if not length > 0:
        raise reader.error(path, 'the previous joint origin and the link frame origin coincide: '
                                 'give explicit link properties instead of the cylinder shorthand')
    if 'length' in spec:
        given = reader.number(spec['length'], f'{path}.length', 'length', positive=True)
        if abs(given - length) > 1e-9 * max(1.0, length):
            raise reader.error(f'{path}.length', f'is {given} but the D-H parameters put the '
                                                 f'link frame {length:.9g} m from the previous '
                                                 f'joint')
    if ('density' in spec) == ('specific_gravity' in spec):
        raise reader.error(path, 'give exactly one of density (kg/m^3) and specific_gravity')
    if 'density' in spec:
        material = reader.number(spec['density'], f'{path}.density', 'material_density',
                                 positive=True)
    else:
        material = 1000.0 * reader.number(spec['specific_gravity'], f'{path}.specific_gravity',
                                          'specific_gravity', positive=True)
    kind = reader.string(spec['inertia'], f'{path}.inertia', ('thin_rod', 'solid'))
    volume = math.pi * radius ** 2 * length
    mass = reader.plausible(material * volume, path, 'mass', positive=True,
                            what='the rod\'s mass (density x pi r^2 x length), ')
    # Normal to the axis: m L^2/12 (thin rod, the paper's), plus m r^2/4 for a solid cylinder;
    # about the axis m r^2/2 in both cases (a thin rod still has one; it keeps M definite).
    normal = mass * length ** 2 / 12.0 + (mass * radius ** 2 / 4.0 if kind == 'solid' else 0.0)
    axial = mass * radius ** 2 / 2.0
    unit = span / length
    inertia = normal * (np.eye(3) - np.outer(unit, unit)) + axial * np.outer(unit, unit)
    middle = 0.5 * (start + end)
    cylinder = Cylinder(start, end, radius, reader.number(spec['cd'], f'{path}.cd',
                                                          'drag_coefficient', minimum=0.0))
    return LinkProperties(mass=mass, com=middle, inertia=inertia, volume=volume, cob=middle,
                          cylinders=(cylinder,))


def read_link(reader: FileReader, value: object, path: str, previous_joint_origin: FloatArray,
              density: float) -> Link:
    """A link: the `cylinder` shorthand or explicit properties, plus `added_mass`."""
    if isinstance(value, dict) and 'cylinder' in value:
        entry = reader.mapping(value, path, required=('cylinder', 'added_mass'))
        props = _cylinder_link(reader, entry['cylinder'], f'{path}.cylinder',
                               previous_joint_origin, np.zeros(3))
    else:
        entry = reader.mapping(value, path, required=('mass', 'com', 'inertia', 'added_mass'),
                               optional=('volume', 'cob', 'cylinders'))
        com = reader.vector(entry['com'], f'{path}.com', 3, 'length')
        props = LinkProperties(
            mass=reader.number(entry['mass'], f'{path}.mass', 'mass', positive=True),
            com=com, inertia=reader.inertia(entry['inertia'], f'{path}.inertia'),
            volume=reader.number(entry.get('volume', 0.0), f'{path}.volume', 'volume',
                                 minimum=0.0),
            cob=(reader.vector(entry['cob'], f'{path}.cob', 3, 'length')
                 if 'cob' in entry else com),
            cylinders=read_cylinders(reader, entry.get('cylinders', []), f'{path}.cylinders'))
    rigid = rigid_body_inertia(props['mass'], props['com'], props['inertia'])
    added = read_added_mass(reader, entry['added_mass'], f'{path}.added_mass', rigid,
                            props['cylinders'], density)
    return Link(added_mass=added, **props)


def read_header(reader: FileReader, data: YamlMapping) -> ArmHeader:
    """The `arm` and `fluid` sections shared by D-H and URDF routes: keyword arguments of
    `Arm` (all but joints)."""
    arm = reader.mapping(data.get('arm', {}), 'arm', required=('name',),
                         optional=('base_frame', 'gravity', 'task_space', 'tool'))
    fluid = reader.mapping(data.get('fluid', {}), 'fluid', optional=('density', 'current'))
    rows = reader.sequence(arm.get('task_space', list(DEFAULT_TASK_SPACE)), 'arm.task_space', 1)
    if len(rows) > len(TASK_AXES):
        raise reader.error('arm.task_space', f'has {len(rows)} rows, at most {len(TASK_AXES)} '
                                             f'({", ".join(TASK_AXES)})')
    task = tuple(reader.choice(axis, f'arm.task_space[{k}]', TASK_AXES)
                 for k, axis in enumerate(rows))
    if len(set(task)) != len(task):
        raise reader.error('arm.task_space', 'repeats an axis')
    density = reader.number(fluid.get('density', 1000.0), 'fluid.density', 'fluid_density',
                            minimum=0.0)
    return ArmHeader(
        name=reader.string(arm['name'], 'arm.name'),
        base_frame=reader.string(arm.get('base_frame', 'base_link'), 'arm.base_frame'),
        gravity=reader.vector(arm.get('gravity', [0.0, 0.0, -9.81]), 'arm.gravity', 3,
                              'gravity'),
        task_space=task,
        tool=reader.vector(arm.get('tool', [0.0, 0.0, 0.0]), 'arm.tool', 3, 'length'),
        fluid_density=density,
        current=reader.vector(fluid.get('current', [0.0, 0.0, 0.0]), 'fluid.current', 3,
                              'current'),
        source=reader.source)


def arm_from_dict(data: object, source: str = '<dict>') -> Arm:
    """Build an `Arm` from a parsed D-H arm document (a dict as YAML gives it; any other value
    is refused as a file's would be)."""
    reader = FileReader(source)
    document = reader.mapping(data, '', required=('arm', 'joints'), optional=('fluid',))
    header = read_header(reader, document)
    density = header['fluid_density']
    joints, names = [], set()
    for i, value in enumerate(reader.sequence(document['joints'], 'joints', 1, bound=JOINTS)):
        path = f'joints[{i}]'
        item = reader.mapping(value, path,
                              required=('name', 'type', 'dh', 'effort_limit', 'link'),
                              optional=JOINT_PROPERTIES)
        name = reader.string(item['name'], f'{path}.name')
        if name in names:
            raise reader.error(f'{path}.name', f'joint name {shown(name)} is used twice')
        names.add(name)
        kind = reader.choice(item['type'], f'{path}.type', JOINT_TYPES)
        dh = reader.mapping(item['dh'], f'{path}.dh', optional=('a', 'alpha', 'd', 'theta'))
        dimensions: tuple[tuple[str, QuantityName], ...] = (
            ('a', 'length'), ('alpha', 'angle'), ('d', 'length'), ('theta', 'angle'))
        a, alpha, d, theta = (reader.number(dh.get(k, 0.0), f'{path}.dh.{k}', quantity)
                              for k, quantity in dimensions)
        pre, axis, post = dh_joint_transforms(a, alpha, d, theta)
        to_link = pre @ post                      # link frame in the parent frame at q = 0
        previous_origin = -to_link[:3, :3].T @ to_link[:3, 3]
        link = read_link(reader, item['link'], f'{path}.link', previous_origin, density)
        effort = reader.number(item['effort_limit'], f'{path}.effort_limit', 'effort',
                               positive=True)
        properties = {key: reader.number(item.get(key, 0.0), f'{path}.{key}', key, minimum=0.0)
                      for key in JOINT_PROPERTIES}
        joints.append(Joint(name, kind, pre, axis, post, effort, link,
                            armature=properties['armature'], damping=properties['damping'],
                            friction=properties['friction']))
    return Arm(joints=tuple(joints), **header)
