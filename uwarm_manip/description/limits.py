"""What a description file (arm file, hydrodynamics file, URDF) may contain: the one table of
limits, each with its reason.

Two kinds of limits:
- `BOUNDS`: sizes (file bytes, nesting, string lengths, list lengths) that keep loading fast and
  memory bounded whatever the file holds;
- `QUANTITIES`: the plausible range of every physical quantity, so that an absurd value (a
  1e300 m link) is refused at load with its key path instead of failing later inside the
  evaluation. The ranges are generous (every real arm lies far inside them) but finite, and
  chosen so that values at the bounds still evaluate to finite numbers in float64.

The README ("Limits of arm files") shows both tables; a test checks that it matches this module.
"""
import math
from dataclasses import dataclass
from typing import Literal, TypeAlias

MIB = 2 ** 20


@dataclass(frozen=True)
class Bound:
    """At most `limit` `unit` for `what`, because `reason`."""
    what: str
    limit: int
    unit: str
    reason: str

    @property
    def text(self) -> str:
        """The limit as a reader would write it, e.g. '1 MiB' or '200 characters'."""
        if self.unit == 'bytes':
            return f'{self.limit / MIB:g} MiB'
        return f'{self.limit} {self.unit}'


YAML_FILE = Bound('size of an arm or hydrodynamics file (YAML)', MIB, 'bytes',
                  'the bundled arm files are 2-5 KB; the largest arm the other bounds allow '
                  '(16 joints of 100 cylinders) is about 160 KB')
URDF_FILE = Bound('size of a URDF file', 16 * MIB, 'bytes',
                  'the 58-link RexROV + Oberon 7 description of the DAVE simulator, '
                  'xacro-expanded, is 79 KB')
URDF_ELEMENTS = Bound('links, and joints, of a URDF description', 2000, 'of each',
                      'the 58-link RexROV + Oberon 7 description of the DAVE simulator has 57 '
                      'joints; a humanoid has about 100')
YAML_NESTING = Bound('nesting of YAML lists and mappings', 20, 'levels',
                     'an arm file needs 7 (joints, joint, link, added_mass, matrix, row)')
YAML_VALUES = Bound('values of a YAML document, aliases expanded', 200_000, 'values',
                    'the largest arm the other bounds allow (16 joints of 100 cylinders) has '
                    'about 25 000')
YAML_SCALAR = Bound('length of one YAML value', 1000, 'characters',
                    'no name, number or expression of an arm file needs more')
NAME = Bound('length of a name (arm, frame, joint, link)', 256, 'characters',
             'ROS and URDF names are identifiers, rarely longer than 64 characters')
EXPRESSION = Bound('length of an expression such as -pi/2', 200, 'characters',
                   'offsets are written as short expressions of pi')
EXPRESSION_DEPTH = Bound('nesting of operators in an expression', 20, 'operations',
                         '"a + b + c" is 2 deep; a sum of 20 lengths is still accepted')
JOINTS = Bound('joints of an arm file', 16, 'joints',
               'serial manipulators have 4-7; the compiled core holds up to 16 (its kMaxDof)')
CYLINDERS = Bound('drag cylinders of one link', 100, 'cylinders',
                  'a link is described by a handful of cylinders')
SHOWN = Bound('length of a value quoted in an error message', 60, 'characters',
              'the message stays one readable line whatever the value')

BOUNDS = (YAML_FILE, URDF_FILE, URDF_ELEMENTS, YAML_VALUES, YAML_NESTING, YAML_SCALAR, NAME,
          EXPRESSION, EXPRESSION_DEPTH, JOINTS, CYLINDERS, SHOWN)


@dataclass(frozen=True)
class Quantity:
    """A physical quantity's plausible range: magnitude at most `largest`; where the value
    must be positive (a mass, a radius), at least `smallest`. `unit` as written in the files."""
    unit: str
    largest: float
    smallest: float
    reason: str


# The names of the quantities of QUANTITIES (what a loader says a number is).
QuantityName: TypeAlias = Literal[
    'length', 'angle', 'mass', 'inertia', 'added_mass', 'added_mass_ratio',
    'added_mass_coefficient', 'volume', 'drag_coefficient', 'fluid_density', 'material_density',
    'specific_gravity', 'gravity', 'current', 'effort', 'armature', 'damping', 'friction']

# name: Quantity(unit, largest magnitude, smallest positive value, reason). An arm with every value
# at these bounds still evaluates to finite numbers (test/test_hostile_files.py checks it).
QUANTITIES: dict[QuantityName, Quantity] = {
    'length': Quantity('m', 100.0, 1e-6,
                       'subsea arms reach 0.5-3 m; a micrometre is no radius'),
    'angle': Quantity('rad', 4 * math.pi, 0.0,
                      'two full turns (4 pi); more is degrees written as radians'),
    'mass': Quantity('kg', 1e4, 1e-6,
                     'no arm link weighs 10 t; none weighs a milligram'),
    'inertia': Quantity('kg m^2', 1e8, 1e-12,
                        'mass x length^2 at their bounds; the smallest principal moment of a '
                        'gripper finger is about 1e-7'),
    'added_mass': Quantity('kg, kg m, kg m^2', 1e8, 0.0,
                           'entries of a 6x6 added-mass matrix, as for the inertia'),
    'added_mass_ratio': Quantity('-', 100.0, 0.0,
                                 'added mass is of the order of the displaced water, not 100x '
                                 'the body'),
    'added_mass_coefficient': Quantity('-', 10.0, 0.0,
                                       'Ca of a circular cylinder is 1 (potential flow)'),
    'volume': Quantity('m^3', 100.0, 0.0,
                       'a whole work-class ROV, the DAVE RexROV, displaces 1.84 m^3'),
    'drag_coefficient': Quantity('-', 10.0, 0.0,
                                 'bluff bodies have Cd below about 2 (a flat plate across '
                                 'the flow)'),
    'fluid_density': Quantity('kg/m^3', 2000.0, 0.0,
                              'fresh water 1000, sea water about 1025, dense brines below 1300'),
    'material_density': Quantity('kg/m^3', 25000.0, 1.0,
                                 'osmium, the densest element, is 22 590; air is 1.2'),
    'specific_gravity': Quantity('-', 25.0, 0.001,
                                 'material density / 1000 kg/m^3, as above'),
    'gravity': Quantity('m/s^2', 100.0, 0.0,
                        'Earth 9.81; 10 g per axis covers any test rig'),
    'current': Quantity('m/s', 20.0, 0.0,
                        'the fastest tidal races run at about 10 m/s'),
    'effort': Quantity('N m or N', 1e6, 1e-3,
                       '10 t held 10 m out is 1e6 N m, far beyond any subsea manipulator'),
    'armature': Quantity('kg m^2 or kg', 1e4, 0.0,
                         'reflected rotor inertia J N^2: 0.01 kg m^2 behind a 1000:1 gear'),
    'damping': Quantity('N m s/rad or N s/m', 1e8, 0.0,
                        'the largest effort resisting 0.01 rad/s'),
    'friction': Quantity('N m or N', 1e6, 0.0,
                         'at most the largest effort (beyond it the joint could never move)'),
}
