"""Arm description files (YAML, D-H kinematics) -> `Arm`, validated strictly.

Every problem raises `ArmFileError` naming the file, the key path (e.g. `joints[1].link.mass`) and
what is wrong. The schema is documented in the README ("Arm files"). Numbers may be written as
plain numbers or as small expressions with `pi` (e.g. `-pi/2`).
"""
import ast
import math
import operator
from contextlib import contextmanager

import numpy as np
import yaml

from .arm import TASK_AXES, Arm, Cylinder, Joint, Link, dh_joint_transforms
from .hydrodynamics import strip_added_mass
from .spatial import rigid_body_inertia

_OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
              ast.Div: operator.truediv, ast.USub: operator.neg, ast.UAdd: operator.pos}


class ArmFileError(ValueError):
    """A bad arm or hydrodynamics file: `file: key.path: problem`."""


class FileReader:
    """Typed, path-tracking access to a parsed YAML document; shared by every strict loader."""

    def __init__(self, source):
        self.source = source

    def error(self, path, problem):
        return ArmFileError(f'{self.source}: {path or "<top level>"}: {problem}')

    def mapping(self, value, path, required=(), optional=()):
        if not isinstance(value, dict):
            raise self.error(path, f'must be a mapping, got {type(value).__name__}')
        unknown = sorted(set(map(str, value)) - set(required) - set(optional))
        if unknown:
            allowed = ', '.join(sorted(set(required) | set(optional)))
            raise self.error(path, f'unknown key(s) {", ".join(unknown)} (allowed: {allowed})')
        missing = [k for k in required if k not in value]
        if missing:
            raise self.error(path, f'missing required key(s) {", ".join(missing)}')
        return value

    def sequence(self, value, path, min_length=0):
        if not isinstance(value, list):
            raise self.error(path, f'must be a list, got {type(value).__name__}')
        if len(value) < min_length:
            raise self.error(path, f'must have at least {min_length} item(s)')
        return value

    def string(self, value, path, choices=None):
        if not isinstance(value, str) or not value:
            raise self.error(path, f'must be a non-empty string, got {value!r}')
        if choices is not None and value not in choices:
            raise self.error(path, f'must be one of {", ".join(choices)}, got {value!r}')
        return value

    def number(self, value, path, minimum=None, positive=False):
        number = self._number(value, path)
        if positive and not number > 0:
            raise self.error(path, f'must be positive, got {number}')
        if minimum is not None and number < minimum:
            raise self.error(path, f'must be >= {minimum}, got {number}')
        return number

    def _number(self, value, path):
        if isinstance(value, bool):
            raise self.error(path, f'must be a number, got {value!r}')
        if isinstance(value, (int, float)):
            number = float(value)
        elif isinstance(value, str):
            try:
                number = float(_evaluate_expression(ast.parse(value, mode='eval').body))
            except (SyntaxError, ValueError, TypeError, ZeroDivisionError):
                raise self.error(path, f'must be a number or an expression of numbers and pi, '
                                       f'got {value!r}') from None
        else:
            raise self.error(path, f'must be a number, got {type(value).__name__}')
        if not math.isfinite(number):
            raise self.error(path, f'must be finite, got {number}')
        return number

    def vector(self, value, path, length):
        items = self.sequence(value, path)
        if len(items) != length:
            raise self.error(path, f'must have {length} numbers, got {len(items)}')
        return np.array([self.number(v, f'{path}[{k}]') for k, v in enumerate(items)])

    def matrix(self, value, path, rows, cols):
        items = self.sequence(value, path)
        if len(items) != rows:
            raise self.error(path, f'must have {rows} rows, got {len(items)}')
        return np.array([self.vector(r, f'{path}[{k}]', cols) for k, r in enumerate(items)])

    def inertia(self, value, path):
        """3x3 inertia about the COM from [ixx, ixy, ixz, iyy, iyz, izz] or a 3x3 list;
        must be symmetric positive definite."""
        items = self.sequence(value, path)
        if len(items) == 6 and not isinstance(items[0], list):
            ixx, ixy, ixz, iyy, iyz, izz = self.vector(items, path, 6)
            tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        else:
            tensor = self.matrix(items, path, 3, 3)
        self.symmetric(tensor, path, definite=True)
        return tensor

    def symmetric(self, tensor, path, definite):
        scale = max(np.abs(tensor).max(), 1e-300)
        if not np.allclose(tensor, tensor.T, rtol=0, atol=1e-12 * scale):
            raise self.error(path, 'must be symmetric')
        smallest = np.linalg.eigvalsh(tensor).min()
        if definite and not smallest > 0:
            raise self.error(path, f'must be positive definite (smallest eigenvalue {smallest:g})')
        if not definite and smallest < -1e-12 * scale:
            raise self.error(path, f'must be positive semi-definite (smallest eigenvalue '
                                   f'{smallest:g})')


def _evaluate_expression(node):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.Name) and node.id == 'pi':
        return math.pi
    if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
        return _OPERATORS[type(node.op)](_evaluate_expression(node.left),
                                         _evaluate_expression(node.right))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _OPERATORS:
        return _OPERATORS[type(node.op)](_evaluate_expression(node.operand))
    raise ValueError('not an arithmetic expression')


@contextmanager
def open_text(path):
    """`path` opened for reading (UTF-8); a missing or unreadable file becomes an
    ArmFileError."""
    try:
        with open(path, encoding='utf-8') as stream:
            yield stream
    except OSError as exc:
        raise ArmFileError(f'{path}: cannot read: {exc.strerror}') from None


def read_yaml(path):
    """Parse a YAML file; a missing file or a YAML syntax error becomes an ArmFileError."""
    with open_text(path) as stream:
        try:
            return yaml.safe_load(stream)
        except yaml.YAMLError as exc:
            raise ArmFileError(f'{path}: not valid YAML: {exc}') from None


def load_arm(path):
    """Load and validate a D-H arm file (see the README for the schema)."""
    return arm_from_dict(read_yaml(path), source=str(path))


def read_cylinders(reader, value, path):
    """A list of drag cylinders `{from, to, radius, cd}` (link frame, m)."""
    cylinders = []
    for k, item in enumerate(reader.sequence(value, path)):
        where = f'{path}[{k}]'
        reader.mapping(item, where, required=('from', 'to', 'radius', 'cd'))
        start = reader.vector(item['from'], f'{where}.from', 3)
        end = reader.vector(item['to'], f'{where}.to', 3)
        if not np.linalg.norm(end - start) > 0:
            raise reader.error(where, 'from and to must differ (zero-length cylinder)')
        cylinders.append(Cylinder(start, end, reader.number(item['radius'], f'{where}.radius',
                                                            positive=True),
                                  reader.number(item['cd'], f'{where}.cd', minimum=0.0)))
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
        return reader.number(spec, where, minimum=0.0) * rigid_inertia
    if kind == 'strip':
        spec = {} if spec is None else reader.mapping(spec, where, optional=('ca',))
        if not cylinders:
            raise reader.error(where, 'strip added mass needs the link to have cylinders')
        ca = reader.number(spec.get('ca', 1.0), f'{where}.ca', minimum=0.0)
        return strip_added_mass(cylinders, density, ca)
    matrix = reader.matrix(spec, where, 6, 6)
    reader.symmetric(matrix, where, definite=False)
    return matrix


def _cylinder_link(reader, spec, path, start, end):
    """Link properties of the `cylinder` shorthand: a uniform rod from `start` to `end`."""
    reader.mapping(spec, path, required=('radius', 'cd', 'inertia'),
                   optional=('length', 'density', 'specific_gravity'))
    radius = reader.number(spec['radius'], f'{path}.radius', positive=True)
    span = end - start
    length = float(np.linalg.norm(span))
    if not length > 0:
        raise reader.error(path, 'the previous joint origin and the link frame origin coincide: '
                                 'give explicit link properties instead of the cylinder shorthand')
    if 'length' in spec:
        given = reader.number(spec['length'], f'{path}.length', positive=True)
        if abs(given - length) > 1e-9 * max(1.0, length):
            raise reader.error(f'{path}.length', f'is {given} but the D-H parameters put the '
                                                 f'link frame {length:.9g} m from the previous joint')
    if ('density' in spec) == ('specific_gravity' in spec):
        raise reader.error(path, 'give exactly one of density (kg/m^3) and specific_gravity')
    if 'density' in spec:
        material = reader.number(spec['density'], f'{path}.density', positive=True)
    else:
        material = 1000.0 * reader.number(spec['specific_gravity'], f'{path}.specific_gravity',
                                          positive=True)
    kind = reader.string(spec['inertia'], f'{path}.inertia', ('thin_rod', 'solid'))
    volume = math.pi * radius ** 2 * length
    mass = material * volume
    # Normal to the axis: m L^2/12 (thin rod, the paper's), plus m r^2/4 for a solid cylinder;
    # about the axis m r^2/2 in both cases (a thin rod still has one; it keeps M definite).
    normal = mass * length ** 2 / 12.0 + (mass * radius ** 2 / 4.0 if kind == 'solid' else 0.0)
    axial = mass * radius ** 2 / 2.0
    unit = span / length
    inertia = normal * (np.eye(3) - np.outer(unit, unit)) + axial * np.outer(unit, unit)
    middle = 0.5 * (start + end)
    cylinder = Cylinder(start, end, radius, reader.number(spec['cd'], f'{path}.cd', minimum=0.0))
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
        com = reader.vector(value['com'], f'{path}.com', 3)
        props = dict(mass=reader.number(value['mass'], f'{path}.mass', positive=True), com=com,
                     inertia=reader.inertia(value['inertia'], f'{path}.inertia'),
                     volume=reader.number(value.get('volume', 0.0), f'{path}.volume', minimum=0.0),
                     cob=reader.vector(value['cob'], f'{path}.cob', 3) if 'cob' in value else com,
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
    task = reader.sequence(arm.get('task_space', list(TASK_AXES)), 'arm.task_space', 1)
    for k, axis in enumerate(task):
        reader.string(axis, f'arm.task_space[{k}]', TASK_AXES)
    if len(set(task)) != len(task):
        raise reader.error('arm.task_space', 'repeats an axis')
    density = reader.number(fluid.get('density', 1000.0), 'fluid.density', minimum=0.0)
    return dict(name=reader.string(arm['name'], 'arm.name'),
                base_frame=reader.string(arm.get('base_frame', 'base_link'), 'arm.base_frame'),
                gravity=reader.vector(arm.get('gravity', [0.0, 0.0, -9.81]), 'arm.gravity', 3),
                task_space=tuple(task),
                tool=reader.vector(arm.get('tool', [0.0, 0.0, 0.0]), 'arm.tool', 3),
                fluid_density=density,
                current=reader.vector(fluid.get('current', [0.0, 0.0, 0.0]), 'fluid.current', 3),
                source=reader.source)


def arm_from_dict(data, source='<dict>'):
    """Build an `Arm` from a parsed D-H arm document."""
    reader = FileReader(source)
    reader.mapping(data, '', required=('arm', 'joints'), optional=('fluid',))
    header = read_header(reader, data)
    density = header['fluid_density']
    joints, names = [], set()
    for i, item in enumerate(reader.sequence(data['joints'], 'joints', 1)):
        path = f'joints[{i}]'
        reader.mapping(item, path, required=('name', 'type', 'dh', 'effort_limit', 'link'))
        name = reader.string(item['name'], f'{path}.name')
        if name in names:
            raise reader.error(f'{path}.name', f'joint name {name!r} is used twice')
        names.add(name)
        kind = reader.string(item['type'], f'{path}.type', ('revolute', 'prismatic'))
        dh = reader.mapping(item['dh'], f'{path}.dh', optional=('a', 'alpha', 'd', 'theta'))
        a, alpha, d, theta = (reader.number(dh.get(k, 0.0), f'{path}.dh.{k}')
                              for k in ('a', 'alpha', 'd', 'theta'))
        pre, axis, post = dh_joint_transforms(a, alpha, d, theta)
        to_link = pre @ post                      # link frame in the parent frame at q = 0
        previous_origin = -to_link[:3, :3].T @ to_link[:3, 3]
        link = read_link(reader, item['link'], f'{path}.link', previous_origin, density)
        joints.append(Joint(name, kind, pre, axis, post,
                            reader.number(item['effort_limit'], f'{path}.effort_limit',
                                          positive=True), link))
    return Arm(joints=tuple(joints), **header)
