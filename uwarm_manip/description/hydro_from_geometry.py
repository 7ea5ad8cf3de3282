"""`uwarm-manip hydro-from-urdf --from-geometry`: a starter hydrodynamics file estimated from a
description's collision shapes, for a "dry" description (no simulator hydrodynamics block, as
Reach's own Alpha 5 description for ROS 2). Every estimate carries a comment saying what to check.

Estimated (link frame, the URDF's units):
- the chain: from the root to the last link before the description branches into several
  movable subtrees (a gripper's jaws) or ends; the movable joints off it (the jaws) are locked
  and folded in by the loader as usual;
- `volume` (m^3): the sum of the link's collision cylinders (pi r^2 L), boxes (a b c) and
  spheres (4/3 pi r^3); a mesh is not counted (said in a comment), overlaps are counted twice;
- `cob` (m): the volume centroid of those shapes;
- `cylinders`: the collision cylinders as drag cylinders with Cd 1.0 (a circular cylinder
  across the flow at Re 1e4-1e5); boxes and spheres get none (said in a comment);
- added mass: `defaults.added_mass: {strip: {ca: 1.0}}` (potential flow about a circular
  cylinder), which applies to the links that have cylinders; a link without is left with none
  (said in a comment);
- the fluid: sea water, 1025 kg/m^3, no current;
and each link's mass / volume is compared with the densities of what arms are made of.
Links fixed to the root are not part of the model and get no entry.
"""
from collections.abc import Mapping, Sequence

from ..files.paths import PathArg
from .errors import UrdfError
from .hydro_from_urdf import LinkHydro, _collision_volume, _key, _num, _vec
from .load_warnings import Warn
from .urdf_reader import MOVING, Robot, UrdfJoint, UrdfLink, description_text, parse_urdf

SEA_WATER = 1025.0               # kg/m^3
CYLINDER_CD = 1.0                # cross-flow drag coefficient of a circular cylinder
STRIP_CA = 1.0                   # potential-flow added-mass coefficient of a circular cylinder
DENSITY_RANGE = (500.0, 9000.0)  # kg/m^3: foam-filled housings to bronze; outside: say so


def starter_chain(robot: Robot) -> tuple[str, str]:
    """(base link, tip link) of a description (see the module docstring)."""
    roots = robot.roots
    if len(roots) != 1:
        raise UrdfError(f'{robot.source}: /robot: {len(roots)} root links; one is needed')
    moving_below: dict[str, bool] = {}

    def moves(link: str) -> bool:       # does the subtree below `link` hold a movable joint
        if link not in moving_below:
            moving_below[link] = any(robot.joints[j].type in MOVING or
                                     moves(robot.joints[j].child)
                                     for j in robot.child_joints[link])
        return moving_below[link]

    link = roots[0]
    for name in robot.links:                # bottom-up order is not needed: memoised above
        moves(name)
    while True:
        branches = [j for j in robot.child_joints[link]
                    if robot.joints[j].type in MOVING or moves(robot.joints[j].child)]
        if len(branches) != 1:
            return roots[0], link
        link = robot.joints[branches[0]].child


def _moving_links(robot: Robot, base: str, tip: str) -> list[str]:
    """The links below the first movable joint between `base` and `tip`, in file order."""
    path: list[UrdfJoint] = []
    link = tip
    while link != base:
        joint = robot.joints[robot.parent_joint[link]]
        path.append(joint)
        link = joint.parent
    first = next((j for j in reversed(path) if j.type in MOVING), None)
    if first is None:
        raise UrdfError(f'{robot.source}: no movable joint between {base!r} and {tip!r}')
    below: set[str] = set()
    stack = [first.child]
    while stack:
        link = stack.pop()
        below.add(link)
        stack.extend(robot.joints[j].child for j in robot.child_joints[link])
    return [name for name in robot.links if name in below]


def starter_yaml(robot: Robot, command: str) -> str:
    """The starter hydrodynamics file's text for `robot` (a parsed description)."""
    base, tip = starter_chain(robot)
    out = [f'# Starter hydrodynamics of {robot.name} for uwarm_manip, written by `{command}`',
           '# from the collision geometry of the description. EVERY VALUE IS AN ESTIMATE TO',
           '# CHECK: volumes are those of the collision shapes (often simplified or padded),',
           '# drag and added mass those of circular cylinders. Measure or compute better values',
           '# where the figures matter (docs/urdf.md, "A dry description").',
           f'arm: {{name: {_key(robot.name)}}}',
           f'fluid: {{density: {_num(SEA_WATER)}, current: [0.0, 0.0, 0.0]}}   # kg/m^3, m/s: '
           f'sea water (fresh: 1000), still; CHECK',
           f'chain: {{base_link: {_key(base)}, tip_link: {_key(tip)}}}   # the root to the last '
           f'link before the description branches (a gripper) or ends; CHECK',
           'defaults:',
           f'  added_mass: {{strip: {{ca: {_num(STRIP_CA)}}}}}   # potential flow about a '
           f'circular cylinder, for the links with cylinders; CHECK',
           'links:']
    for name in _moving_links(robot, base, tip):
        out += _link_lines(robot.links[name])
    return '\n'.join(out) + '\n'


def _link_lines(urdf_link: UrdfLink) -> list[str]:
    if urdf_link.inertial is None and not urdf_link.collisions:
        return []
    notes = LinkHydro(urdf_link.name, urdf_link.path)
    volume, centroid, _ = _collision_volume(urdf_link, notes)
    counted = [c for c in urdf_link.collisions if c.kind != 'mesh']
    kinds = ', '.join(sorted({c.kind for c in counted})) or 'none'
    out = [f'  {_key(urdf_link.name)}:']
    if volume > 0:
        out.append(f'    volume: {_num(volume)}   # m^3, the {len(counted)} collision shape(s) '
                   f'({kinds}); CHECK')
        out.append(f'    cob: {_vec(centroid)}   # m, link frame: their volume centroid; CHECK')
    else:
        out.append('    volume: 0.0   # no collision shape to estimate it from: GIVE the '
                   'volume the link displaces (and its cob)')
    out += [f'    # {text}: CHECK' for text in notes.missing]
    mass = urdf_link.inertial.mass if urdf_link.inertial is not None else 0.0
    if volume > 0 and mass > 0 and not DENSITY_RANGE[0] <= mass / volume <= DENSITY_RANGE[1]:
        out.append(f'    # mass {mass:.4g} kg / volume {volume:.4g} m^3 = {mass / volume:.4g} '
                   f'kg/m^3, outside the {DENSITY_RANGE[0]:g}-{DENSITY_RANGE[1]:g} of what arms '
                   f'are made of: a placeholder mass, or shapes that are not the body? CHECK')
    cylinders = [c.cylinder(CYLINDER_CD) for c in urdf_link.collisions if c.kind == 'cylinder']
    others = [c for c in counted if c.kind != 'cylinder']
    if cylinders:
        out.append(f'    cylinders:   # the collision cylinders, Cd {_num(CYLINDER_CD)} across the '
                   f'flow (Re 1e4-1e5); CHECK')
        out += [f'      - {{from: {_vec(c.start)}, to: {_vec(c.end)}, radius: {_num(c.radius)}, '
                f'cd: {_num(CYLINDER_CD)}}}' for c in cylinders]
    else:
        out.append('    cylinders: []   # no collision cylinder: no drag; so no strip added mass '
                   'either (defaults.added_mass applies to links with cylinders)')
    if others:
        out.append(f'    # {len(others)} {"/".join(sorted({c.kind for c in others}))} shape(s) '
                   f'displace water (counted above) but get no drag or added mass: add a '
                   f'cylinder or an added_mass entry if they matter; CHECK')
    return out


def hydro_from_geometry(path: PathArg, warn: Warn | None = None,
                        xacro_args: Mapping[str, str] | None = None,
                        package_paths: Sequence[PathArg] = (), command: str | None = None) -> str:
    """The starter hydrodynamics file text of the description at `path` (URDF or .xacro)."""
    text = description_text(path, warn, xacro_args, package_paths)
    robot = parse_urdf(text, source=str(path), warn=warn)
    return starter_yaml(robot, command or f'uwarm-manip hydro-from-urdf --from-geometry {path}')


__all__ = ['hydro_from_geometry', 'starter_chain', 'starter_yaml']
