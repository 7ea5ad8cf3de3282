"""Arm description files (YAML, D-H kinematics) -> `Arm`, validated strictly.

Every problem raises `ArmFileError` naming the file, the key path (e.g. `joints[1].link.mass`) and
what is wrong (`file_reader`: one bounded line, hostile files refused). The schema is documented
in the README ("Arm files"), the plausible range of every quantity and the size limits in
`uwarm_manip.description.limits` (README "Limits of arm files"). Numbers may be written as plain
numbers or as small expressions with `pi` (e.g. `-pi/2`).
"""
import math
import os

import numpy as np

from .arm import DEFAULT_TASK_SPACE, TASK_AXES, Arm, Cylinder, Joint, Link, dh_joint_transforms
from .file_reader import FileReader, read_yaml, shown
from .added_mass import strip_added_mass
from .limits import CYLINDERS, JOINTS
from .spatial import rigid_body_inertia

# Optional keys of a joint (default 0, >= 0), the `Joint` fields of the same names: armature
# (kg m^2 or kg), damping (N m s/rad or N s/m), friction (N m or N); see arm.Joint.
JOINT_PROPERTIES = ('armature', 'damping', 'friction')


def load_arm(path: str | os.PathLike) -> Arm:
    """Load and validate a D-H arm file (see the README for the schema)."""
    return arm_from_dict(read_yaml(path), source=str(path))


def read_cylinders(reader, value, path):
    """A list of drag cylinders `{from, to, radius, cd}` (link frame, m; cd -)."""
    cylinders = []
    for k, item in enumerate(reader.sequence(value, path, bound=CYLINDERS)):
        where = f'{path}[{k}]'
        reader.mapping(item, where, required=('from', 'to', 'radius', 'cd'))
        start = reader.vector(item['from'], f'{where}.from', 3, 'length')
        end = reader.vector(item['to'], f'{where}.to', 3, 'length')
        if not np.linalg.norm(end - start) > 0:
            raise reader.error(where, 'from and to must differ (zero-length cylinder)')
        cylinders.append(Cylinder(
            start, end, reader.number(item['radius'], f'{where}.radius', 'length', positive=True),
            reader.number(item['cd'], f'{where}.cd', 'drag_coefficient', minimum=0.0)))
    return tuple(cylinders)


def read_added_mass(reader, value, path, rigid_inertia, cylinders, density):
    """Resolve `{ratio: r}` | `{strip: {ca: Ca}}` | `{matrix: 6x6}` to a 6x6 matrix (link frame,
    about its origin, [linear; angular] order)."""
    reader.mapping(value, path, optional=('ratio', 'strip', 'matrix'))
    if len(value) != 1:
        raise reader.error(path, 'give exactly one of ratio, strip, matrix')
    (kind, spec), = value.items()
    where = f'{path}.{kind}'
    if kind == 'ratio':
        return reader.number(spec, where, 'added_mass_ratio', minimum=0.0) * rigid_inertia
    if kind == 'strip':
        spec = {} if spec is None else reader.mapping(spec, where, optional=('ca',))
        if not cylinders:
            raise reader.error(where, 'strip added mass needs the link to have cylinders')
        ca = reader.number(spec.get('ca', 1.0), f'{where}.ca', 'added_mass_coefficient',
                           minimum=0.0)
        return strip_added_mass(cylinders, density, ca)
    matrix = reader.matrix(spec, where, 6, 6, 'added_mass')
    reader.symmetric(matrix, where, definite=False)
    return matrix


def _cylinder_link(reader, spec, path, start, end):
    """Link properties of the `cylinder` shorthand: a uniform rod from `start` to `end`."""
    reader.mapping(spec, path, required=('radius', 'cd', 'inertia'),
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
    return dict(mass=mass, com=middle, inertia=inertia, volume=volume, cob=middle,
                cylinders=(cylinder,))


def read_link(reader, value, path, previous_joint_origin, density):
    """A link: the `cylinder` shorthand or explicit properties, plus `added_mass`."""
    if isinstance(value, dict) and 'cylinder' in value:
        reader.mapping(value, path, required=('cylinder', 'added_mass'))
        props = _cylinder_link(reader, value['cylinder'], f'{path}.cylinder',
                               previous_joint_origin, np.zeros(3))
    else:
        reader.mapping(value, path, required=('mass', 'com', 'inertia', 'added_mass'),
                       optional=('volume', 'cob', 'cylinders'))
        com = reader.vector(value['com'], f'{path}.com', 3, 'length')
        props = dict(mass=reader.number(value['mass'], f'{path}.mass', 'mass', positive=True),
                     com=com, inertia=reader.inertia(value['inertia'], f'{path}.inertia'),
                     volume=reader.number(value.get('volume', 0.0), f'{path}.volume', 'volume',
                                          minimum=0.0),
                     cob=(reader.vector(value['cob'], f'{path}.cob', 3, 'length')
                          if 'cob' in value else com),
                     cylinders=read_cylinders(reader, value.get('cylinders', []),
                                              f'{path}.cylinders'))
    rigid = rigid_body_inertia(props['mass'], props['com'], props['inertia'])
    added = read_added_mass(reader, value['added_mass'], f'{path}.added_mass', rigid,
                            props['cylinders'], density)
    return Link(added_mass=added, **props)


def read_header(reader, data):
    """The `arm` and `fluid` sections shared by D-H and URDF routes: keyword arguments of
    `Arm` (all but joints)."""
    arm = reader.mapping(data.get('arm', {}), 'arm', required=('name',),
                         optional=('base_frame', 'gravity', 'task_space', 'tool'))
    fluid = reader.mapping(data.get('fluid', {}), 'fluid', optional=('density', 'current'))
    task = reader.sequence(arm.get('task_space', list(DEFAULT_TASK_SPACE)), 'arm.task_space', 1)
    if len(task) > len(TASK_AXES):
        raise reader.error('arm.task_space', f'has {len(task)} rows, at most {len(TASK_AXES)} '
                                             f'({", ".join(TASK_AXES)})')
    for k, axis in enumerate(task):
        reader.string(axis, f'arm.task_space[{k}]', TASK_AXES)
    if len(set(task)) != len(task):
        raise reader.error('arm.task_space', 'repeats an axis')
    density = reader.number(fluid.get('density', 1000.0), 'fluid.density', 'fluid_density',
                            minimum=0.0)
    return dict(name=reader.string(arm['name'], 'arm.name'),
                base_frame=reader.string(arm.get('base_frame', 'base_link'), 'arm.base_frame'),
                gravity=reader.vector(arm.get('gravity', [0.0, 0.0, -9.81]), 'arm.gravity', 3,
                                      'gravity'),
                task_space=tuple(task),
                tool=reader.vector(arm.get('tool', [0.0, 0.0, 0.0]), 'arm.tool', 3, 'length'),
                fluid_density=density,
                current=reader.vector(fluid.get('current', [0.0, 0.0, 0.0]), 'fluid.current', 3,
                                      'current'),
                source=reader.source)


def arm_from_dict(data: dict, source: str = '<dict>') -> Arm:
    """Build an `Arm` from a parsed D-H arm document."""
    reader = FileReader(source)
    reader.mapping(data, '', required=('arm', 'joints'), optional=('fluid',))
    header = read_header(reader, data)
    density = header['fluid_density']
    joints, names = [], set()
    for i, item in enumerate(reader.sequence(data['joints'], 'joints', 1, bound=JOINTS)):
        path = f'joints[{i}]'
        reader.mapping(item, path, required=('name', 'type', 'dh', 'effort_limit', 'link'),
                       optional=JOINT_PROPERTIES)
        name = reader.string(item['name'], f'{path}.name')
        if name in names:
            raise reader.error(f'{path}.name', f'joint name {shown(name)} is used twice')
        names.add(name)
        kind = reader.string(item['type'], f'{path}.type', ('revolute', 'prismatic'))
        dh = reader.mapping(item['dh'], f'{path}.dh', optional=('a', 'alpha', 'd', 'theta'))
        a, alpha, d, theta = (reader.number(dh.get(k, 0.0), f'{path}.dh.{k}', quantity)
                              for k, quantity in (('a', 'length'), ('alpha', 'angle'),
                                                  ('d', 'length'), ('theta', 'angle')))
        pre, axis, post = dh_joint_transforms(a, alpha, d, theta)
        to_link = pre @ post                      # link frame in the parent frame at q = 0
        previous_origin = -to_link[:3, :3].T @ to_link[:3, 3]
        link = read_link(reader, item['link'], f'{path}.link', previous_origin, density)
        effort = reader.number(item['effort_limit'], f'{path}.effort_limit', 'effort',
                               positive=True)
        properties = {key: reader.number(item.get(key, 0.0), f'{path}.{key}', key, minimum=0.0)
                      for key in JOINT_PROPERTIES}
        joints.append(Joint(name, kind, pre, axis, post, effort, link, **properties))
    return Arm(joints=tuple(joints), **header)
