"""Hydrodynamics files (YAML): the water data a URDF has no place for, keyed by URDF link name.

Validated as strictly as arm files (same `FileReader`, same `file: key.path: problem` errors,
`ArmFileError`, the same limits on sizes and quantities, `uwarm_manip.description.limits`). Schema
(docs/urdf.md has the full description and an example):

    arm:      {name, base_frame, gravity, task_space, tool}   # as in arm files, all optional;
                                                               # tool (m) is in the tip link frame
    fluid:    {density, current}                              # kg/m^3, m/s in the base frame
    chain:    {base_link, tip_link}                           # optional; CLI/node may override
    locked_joints: {<URDF joint name>: value}                 # rad | m, movable joints off the
                                                               # chain (default: 0 clamped into
                                                               # the joint's limits)
    joints:   {<URDF joint name>: {effort, armature, damping, friction}}
                                  # N m | N, kg m^2 | kg, N m s/rad | N s/m, N m | N (all optional)
    joint_friction: file | urdf   # damping / friction from this file only (default) or also
                                  # from the URDF's <dynamics>
    joint_names: {<JointState name>: <URDF joint name>}      # a driver's names
    defaults: {cd, added_mass}                                # used by links that omit them
                                  # (a default strip added mass: by the links with cylinders)
    links:
      <URDF link name>:
        volume: 1.0e-3        # m^3 displaced (required; 0 for a link that displaces nothing)
        mass: 0.43            # kg, the link's actual mass where the URDF's <inertial> holds
                              # more (e.g. actual + added mass): scales the <inertial>
        cob: [x, y, z]        # m, link frame (default: the link's <inertial> origin)
        added_mass: {ratio: r} | {strip: {ca: Ca}} | {matrix: 6x6}   # link frame, about its origin
        cd: 1.1               # drag coefficient of the link's <collision> cylinders
        cylinders: [{from, to, radius, cd}, ...]   # replaces the <collision> shapes ([] = none)

This module only reads and checks the file; `uwarm_manip.description.urdf` combines it with the
URDF links (which entries are required there, and that entries for links outside the chosen
chain are allowed and unused, is in docs/urdf.md).
"""
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np

from ..files.paths import PathArg
from .arm import Cylinder
from .arm_file import ArmHeader, read_added_mass, read_cylinders, read_header
from .errors import DescriptionError
from .file_reader import FileReader, read_yaml
from .spatial import FloatArray

TOP_LEVEL = ('arm', 'fluid', 'chain', 'locked_joints', 'joints', 'joint_friction', 'joint_names',
             'defaults', 'links')
LINK_KEYS = ('volume', 'mass', 'cob', 'added_mass', 'cd', 'cylinders')
JOINT_KEYS: tuple[Literal['effort', 'armature', 'damping', 'friction'], ...] = (
    'effort', 'armature', 'damping', 'friction')
# Where a chain joint's damping and friction come from: this file only, or also the URDF.
JointFriction: TypeAlias = Literal['file', 'urdf']
JOINT_FRICTION: tuple[JointFriction, ...] = ('file', 'urdf')


@dataclass(frozen=True)
class JointProperties:
    """One `joints.<name>` entry; None = not given. effort (N m | N, > 0) supplies or overrides
    the URDF's <limit effort>; armature (kg m^2 | kg), damping (N m s/rad | N s/m) and friction
    (N m | N) fill Joint.armature / damping / friction (>= 0)."""
    name: str
    effort: float | None = None
    armature: float | None = None
    damping: float | None = None
    friction: float | None = None

    @property
    def path(self) -> str:
        return f'joints.{self.name}'


@dataclass(frozen=True)
class LinkHydrodynamics:
    """One `links.<name>` entry. cob None = the link's COM; cd None = `defaults.cd`; cylinders
    None = the link's <collision> cylinders; added_mass the raw (validated on use) specification
    found at `added_mass_path` (None = no specification anywhere: any other value is as the file
    wrote it); mass None = the URDF's."""
    name: str
    volume: float
    cob: FloatArray | None
    cd: float | None
    cylinders: tuple[Cylinder, ...] | None
    added_mass: object
    added_mass_path: str
    mass: float | None = None

    @property
    def path(self) -> str:
        return f'links.{self.name}'


@dataclass(frozen=True)
class Hydrodynamics:
    """A validated hydrodynamics file. `header`: keyword arguments of `Arm` except joints (as
    `arm_file.read_header` returns them); base_link / tip_link from `chain` (None = not given);
    base_frame_given: whether `arm.base_frame` was written; links by URDF link name."""
    reader: FileReader
    header: ArmHeader
    base_link: str | None
    tip_link: str | None
    base_frame_given: bool
    links: dict[str, LinkHydrodynamics]
    locked_joints: dict[str, float] = field(default_factory=dict)
    joints: dict[str, JointProperties] = field(default_factory=dict)
    joint_friction: JointFriction = 'file'
    joint_names: dict[str, str] = field(default_factory=dict)

    @property
    def source(self) -> str:
        return self.reader.source

    @property
    def density(self) -> float:
        return self.header['fluid_density']

    def error(self, path: str, problem: str) -> DescriptionError:
        """An ArmFileError naming this file and `path`."""
        return self.reader.error(path, problem)

    def added_mass(self, link: LinkHydrodynamics, rigid_inertia: FloatArray,
                   cylinders: Sequence[Cylinder]) -> FloatArray:
        """The 6x6 added mass of `link` (link frame, about its origin) from its specification,
        `rigid_inertia` being the link's 6x6 rigid-body inertia and `cylinders` its drag
        cylinders (for `strip`)."""
        if link.added_mass is None:
            raise self.error(f'{link.path}.added_mass', 'missing (and no defaults.added_mass)')
        if link.added_mass_path == 'defaults.added_mass' and not cylinders and \
                isinstance(link.added_mass, dict) and list(link.added_mass) == ['strip']:
            return np.zeros((6, 6))     # a default applies where it can: strip needs cylinders
        return read_added_mass(self.reader, link.added_mass, link.added_mass_path, rigid_inertia,
                               cylinders, self.density)


def load_hydrodynamics(path: PathArg, default_name: str | None = None) -> Hydrodynamics:
    """Load and validate a hydrodynamics file; `default_name` (e.g. the URDF robot name) is the
    arm name when the file's `arm.name` is absent."""
    return hydrodynamics_from_dict(read_yaml(path), source=str(path), default_name=default_name)


def hydrodynamics_from_dict(data: object, source: str = '<dict>',
                            default_name: str | None = None) -> Hydrodynamics:
    """Validate a parsed hydrodynamics document (see the module docstring; a dict as YAML gives
    it, any other value is refused as a file's would be)."""
    reader = FileReader(source)
    document = reader.mapping(data, '', required=('links',), optional=TOP_LEVEL)
    arm = document.get('arm', {})
    if isinstance(arm, dict) and 'name' not in arm and default_name:
        document = {**document, 'arm': {**arm, 'name': default_name}}
    header = read_header(reader, document)
    arm = document['arm']                           # a mapping with a name: read_header says so
    chain = reader.mapping(document.get('chain', {}), 'chain',
                           optional=('base_link', 'tip_link'))
    base, tip = (reader.string(chain[k], f'chain.{k}') if k in chain else None
                 for k in ('base_link', 'tip_link'))
    defaults = reader.mapping(document.get('defaults', {}), 'defaults',
                              optional=('cd', 'added_mass'))
    default_cd = (reader.number(defaults['cd'], 'defaults.cd', 'drag_coefficient', minimum=0.0)
                  if 'cd' in defaults else None)
    links: dict[str, LinkHydrodynamics] = {}
    entries = document['links']
    names = tuple(map(str, entries)) if isinstance(entries, dict) else ()
    for label, entry in reader.mapping(entries, 'links', optional=names).items():
        name = reader.string(str(label), 'links')             # a key: its length is checked
        links[name] = _read_link(reader, name, entry, default_cd, defaults.get('added_mass'))
    given = document.get('locked_joints', {})
    names = tuple(map(str, given)) if isinstance(given, dict) else ()
    locked = {reader.string(str(name), 'locked_joints'):
              reader.number(value, f'locked_joints.{name}', 'length')
              for name, value in reader.mapping(given, 'locked_joints', optional=names).items()}
    joints: dict[str, JointProperties] = {}
    entries = document.get('joints', {})
    names = tuple(map(str, entries)) if isinstance(entries, dict) else ()
    for label, value in reader.mapping(entries, 'joints', optional=names).items():
        name = reader.string(str(label), 'joints')
        where = f'joints.{name}'
        entry = reader.mapping(value, where, optional=JOINT_KEYS)
        values = {key: reader.number(entry[key], f'{where}.{key}', key, minimum=0.0,
                                     positive=key == 'effort')
                  for key in JOINT_KEYS if key in entry}
        joints[name] = JointProperties(name, **values)
    friction = reader.choice(document.get('joint_friction', 'file'), 'joint_friction',
                             JOINT_FRICTION)
    return Hydrodynamics(reader, header, base, tip,
                         isinstance(arm, dict) and 'base_frame' in arm, links, locked, joints,
                         friction, read_joint_names(reader, document.get('joint_names', {}),
                                                    'joint_names'))


def read_joint_names(reader: FileReader, value: object, path: str) -> dict[str, str]:
    """{JointState name: description joint name} of a `joint_names` mapping; two names for one
    joint are an error."""
    names = tuple(map(str, value)) if isinstance(value, dict) else ()
    out: dict[str, str] = {}
    seen: dict[str, str] = {}
    for state, given in reader.mapping(value, path, optional=names).items():
        joint = reader.string(given, f'{path}.{state}')
        if joint in seen:
            raise reader.error(f'{path}.{state}', f'joint {joint!r} already has the JointState '
                                                  f'name {seen[joint]!r}')
        seen[joint] = str(state)
        out[str(state)] = joint
    return out


def _read_link(reader: FileReader, name: str, value: object, default_cd: float | None,
               default_added_mass: object) -> LinkHydrodynamics:
    path = f'links.{name}'
    entry = reader.mapping(value, path, required=('volume',), optional=LINK_KEYS)
    if 'cd' in entry and 'cylinders' in entry:
        raise reader.error(path, 'give cd (for the <collision> cylinders) or cylinders (each with '
                                 'its own cd), not both')
    cylinders = (read_cylinders(reader, entry['cylinders'], f'{path}.cylinders')
                 if 'cylinders' in entry else None)
    cd = (reader.number(entry['cd'], f'{path}.cd', 'drag_coefficient', minimum=0.0)
          if 'cd' in entry else default_cd)
    if 'added_mass' in entry:
        added, added_path = entry['added_mass'], f'{path}.added_mass'
    else:
        added, added_path = default_added_mass, 'defaults.added_mass'
    return LinkHydrodynamics(
        name=name, volume=reader.number(entry['volume'], f'{path}.volume', 'volume', minimum=0.0),
        cob=reader.vector(entry['cob'], f'{path}.cob', 3, 'length') if 'cob' in entry else None,
        cd=cd, cylinders=cylinders, added_mass=added, added_mass_path=added_path,
        mass=reader.number(entry['mass'], f'{path}.mass', 'mass', positive=True)
        if 'mass' in entry else None)
