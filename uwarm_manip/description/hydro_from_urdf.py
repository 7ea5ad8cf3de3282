"""`uwarm-manip hydro-from-urdf`: a hydrodynamics file from the <gazebo> plugin blocks of a
description, every value commented with where it came from and how it was translated.

Read (conventions from the plugins' sources, named in comments below):
- uuv_simulator / DAVE `underwater_object_plugin` (uuv_gazebo_plugins: UnderwaterObjectPlugin.cc,
  HydrodynamicModel.cc, BuoyantObject.cc): per <link name>: volume, neutrally_buoyant,
  center_of_buoyancy (default: the link origin), <box> (width along x, length along y, height
  along z: BuoyantObject's bounding box), hydrodynamic_model of type fossen (added_mass 6x6,
  linear / quadratic damping), cylinder, sphere, box. Fossen's matrices are in a body frame
  with y and z flipped (HydrodynamicModel::ToNED), damping values negative; the cylinder and
  sphere models are computed with 1028 kg/m^3 whatever <fluid_density> says (the model is built
  before UnderwaterObjectPlugin sets the density).
- gz-sim's Hydrodynamics system (src/systems/hydrodynamics): <link_name>, added mass
  <xDotU> ... (Fossen's sign: negative), quadratic damping <xUabsU> ... (negative = dissipative),
  link frame (x forward, z up), about the link origin. It carries no volume: gz's Buoyancy system
  takes it from the collision shapes, and so does this translation (density 1000, Buoyancy's
  default).

Translated into the model (MODEL.md section 2): volume and centre of buoyancy as given; added mass
as a 6x6 matrix about the link origin ([v; w], x forward, z up); a per-axis quadratic damping
(F_i = -c_i |v_i| v_i) becomes up to three orthogonal drag cylinders through the body's centre
whose cross-flow drag matches c along each link axis (`drag_cylinders`). What the model cannot
represent (linear damping, rotational or cross damping terms, surface-vessel terms) is listed in
the comments with its values, never silently dropped.
"""
import xml.etree.ElementTree as ElementTree
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypeAlias, TypedDict
from xml.etree.ElementTree import Element

import numpy as np
from numpy.typing import ArrayLike

from ..files.paths import PathArg
from .errors import UrdfError
from .file_reader import FileReader
from .limits import QuantityName
from .load_warnings import Warn
from .spatial import FloatArray, inertia_to_parent
from .urdf_reader import Robot, UrdfLink, description_text, parse_urdf

UUV_BUILD_DENSITY = 1028.0          # BuoyantObject's default, used by the shape models' formulas
GZ_BUOYANCY_DENSITY = 1000.0        # gz-sim Buoyancy system: uniform_fluid_density default
FRD = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])   # uuv's ToNED: y and z flipped
SNAME_FORCE, SNAME_VELOCITY = 'xyzkmn', 'UVWPQR'
AXES = 'xyz'
DEFAULT_EXTENT = 0.1                # m, drag cylinder length when no size of the body is known


@dataclass
class LinkHydro:
    """One link's translated hydrodynamics: volume (m^3), cob (m), added (6x6 about the link
    origin), drag (3,) per-axis quadratic coefficients (N s^2/m^2) at `centre` (m) for a body of
    `extents` (m along x, y, z); `notes` say where each came from (keys volume, cob, added_mass,
    drag), `missing` what the model cannot represent, `implausible` what looks wrong."""
    name: str
    source: str
    volume: float = 0.0
    cob: np.ndarray = field(default_factory=lambda: np.zeros(3))
    added: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    drag: np.ndarray = field(default_factory=lambda: np.zeros(3))
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    extents: FloatArray | None = None
    notes: dict[str, str] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    implausible: list[str] = field(default_factory=list)


# A drag cylinder as the hydrodynamics file writes it (m, link frame; cd -).
DragCylinder = TypedDict('DragCylinder', {'from': FloatArray, 'to': FloatArray, 'radius': float,
                                          'cd': float})
# uuv's shape model of a body: added-mass diagonal (6, None = the SDF value kept), quadratic
# damping diagonal (3), extents along x, y, z (m), description (see `_uuv_shape`).
_ShapeModel: TypeAlias = tuple[list[float | None], list[float | None], FloatArray, str]


def drag_cylinders(coefficients: ArrayLike, centre: FloatArray, extents: ArrayLike,
                   density: float) -> tuple[list[DragCylinder], FloatArray]:
    """Orthogonal drag cylinders through `centre` whose Morison cross-flow drag along each link
    axis equals the per-axis quadratic law `coefficients` (c_x, c_y, c_z, N s^2/m^2).

    A cylinder along axis i with radius r, length l and drag coefficient Cd resists a flow
    normal to it with rho Cd r l |v| v (1/2 rho Cd 2r per metre) and nothing along it, so
    cylinders along x, y, z with k_i = rho Cd_i r_i l_i give c_x = k_y + k_z, c_y = k_x + k_z,
    c_z = k_x + k_y: k_i = (c_j + c_k - c_i) / 2. Cylinder i is extents[i] long, its radius a
    quarter of the other two extents' sum. A k_i < 0 (one axis' drag above the other two's sum)
    cannot be matched: that cylinder is left out. Returns (cylinders as dicts from/to/radius/cd,
    the per-axis coefficients the cylinders give)."""
    c = np.asarray(coefficients, dtype=float)
    k = np.maximum(0.5 * (c.sum() - 2.0 * c), 0.0)
    sizes = np.asarray(extents, dtype=float)
    cylinders: list[DragCylinder] = []
    for i in range(3):
        if not k[i] > 0:
            continue
        j, m = [a for a in range(3) if a != i]
        length, radius = float(sizes[i]), 0.25 * float(sizes[j] + sizes[m])
        half = np.zeros(3)
        half[i] = 0.5 * length
        cylinders.append({'from': centre - half, 'to': centre + half, 'radius': radius,
                          'cd': float(k[i] / (density * radius * length))})
    achieved = np.array([k[1] + k[2], k[0] + k[2], k[0] + k[1]])
    return cylinders, achieved


# ------------------------------------------------------------------------------ reading


class _Numbers(FileReader):
    """Numbers from plugin XML text; a malformed one, one given twice or one outside the
    plausible range of its quantity (`limits.QUANTITIES`, as for every description) is an
    UrdfError naming the element."""

    error_type = UrdfError

    def values(self, element: Element, tag: str, path: str,
               count: int | tuple[int, ...] | None = None, quantity: QuantityName | None = None,
               positive: bool = False) -> FloatArray | None:
        found = element.findall(tag)
        if not found:
            return None
        if len(found) > 1:
            raise UrdfError(f'{self.source}: {path}/{tag}: given {len(found)} times (at most '
                            f'once)')
        child = found[0]
        values: list[float] | None
        try:
            values = [float(v) for v in (child.text or '').split()]
        except ValueError:
            values = None
        if values is None or (count is not None and len(values) not in np.atleast_1d(count)) \
                or not np.all(np.isfinite(values)):
            raise UrdfError(f'{self.source}: {path}/{tag}: {(child.text or "").strip()[:60]!r} '
                               f'must be {count} finite number(s)')
        if quantity is not None:
            for value in values:
                self.plausible(value, f'{path}/{tag}', quantity, positive=positive)
        return np.array(values)

    def value(self, element: Element, tag: str, path: str, quantity: QuantityName | None = None,
              positive: bool = False) -> float | None:
        found = self.values(element, tag, path, 1, quantity, positive)
        return None if found is None else float(found[0])


def _is_uuv(plugin: Element) -> bool:
    return 'underwater_object' in (plugin.get('filename') or '')


def _is_gz(plugin: Element) -> bool:
    return ('hydrodynamics-system' in (plugin.get('filename') or '')
            or (plugin.get('name') or '').endswith('Hydrodynamics'))


def read_plugins(root: Element,
                 robot: Robot) -> tuple[dict[str, LinkHydro], float | None, list[str]]:
    """({link name: LinkHydro}, fluid density or None, header notes) of the plugin blocks."""
    numbers = _Numbers(robot.source)
    out: dict[str, LinkHydro] = {}
    notes: list[str] = []
    density: float | None = None
    for g, gazebo in enumerate(root.findall('gazebo')):
        for plugin in gazebo.findall('plugin'):
            where = f"/robot/gazebo[{g + 1}]/plugin[@name='{plugin.get('name')}']"
            if _is_uuv(plugin):
                given = numbers.value(plugin, 'fluid_density', where, 'fluid_density')
                block_density = 1028.0 if given is None else given
                notes.append(f'{where}: uuv underwater_object_plugin, fluid_density '
                             f'{block_density:g} kg/m^3' + (' (its default)' if given is None
                                                           else ''))
                density = density or block_density
                for element in plugin.findall('link'):
                    link = _uuv_link(numbers, element, where, robot, block_density)
                    _keep(out, link, notes, robot)
            elif _is_gz(plugin):
                notes.append(f'{where}: gz-sim Hydrodynamics')
                link = _gz_link(numbers, plugin, where, robot)
                if link is not None:
                    _keep(out, link, notes, robot)
    return out, density, notes


def _keep(out: dict[str, LinkHydro], link: LinkHydro, notes: list[str], robot: Robot) -> None:
    """Keep `link`; two blocks for one link are refused (which one a simulator uses depends
    on the plugin's order of loading: neither is "the" value)."""
    if link.name not in robot.links:
        notes.append(f'{link.source}: link {link.name!r} is not a link of the URDF: skipped')
    elif link.name in out:
        raise UrdfError(f'{robot.source}: {link.source}: a second plugin block for link '
                        f'{link.name!r} (the first is {out[link.name].source}): keep one')
    else:
        out[link.name] = link


def _inertial_origin(robot: Robot, name: str) -> tuple[FloatArray | None, float | None]:
    link = robot.links.get(name)
    return (None, None) if link is None or link.inertial is None else (link.inertial.com,
                                                                        link.inertial.mass)


def _uuv_link(numbers: _Numbers, element: Element, plugin_path: str, robot: Robot,
              density: float) -> LinkHydro:
    name = element.get('name') or ''
    where = f"{plugin_path}/link[@name='{name}']"
    link = LinkHydro(name, where)
    com, mass = _inertial_origin(robot, name)
    models = element.findall('hydrodynamic_model')
    if len(models) > 1:
        raise UrdfError(f'{robot.source}: {where}/hydrodynamic_model: given {len(models)} times '
                        f'(at most once)')
    model = models[0] if models else None
    kind = model.findtext('type', '').strip() if model is not None else ''
    mpath = f'{where}/hydrodynamic_model'
    # buoyancy (BuoyantObject)
    volume = numbers.value(element, 'volume', where, 'volume')
    link.volume, link.notes['volume'] = (volume or 0.0), ('<volume>, m^3' if volume is not None
                                                         else 'no <volume>: uuv uses 0')
    if (element.findtext('neutrally_buoyant') or '').strip() in ('1', 'true', 'True'):
        link.volume = (mass or 0.0) / UUV_BUILD_DENSITY
        link.notes['volume'] = (f'<neutrally_buoyant>: uuv sets volume = mass / '
                                f'{UUV_BUILD_DENSITY:g} (mass {mass or 0.0:g} kg)')
    cob = numbers.values(element, 'center_of_buoyancy', where, 3, 'length')
    if cob is not None:
        link.cob, link.notes['cob'] = cob, '<center_of_buoyancy>, m, link frame'
    else:
        link.notes['cob'] = 'no <center_of_buoyancy>: uuv applies buoyancy at the link origin'
        if com is not None and np.linalg.norm(com) > 0.05:
            link.implausible.append(f'buoyancy at the link origin, {np.linalg.norm(com):.3g} m '
                                    f'from the COM: an arm link\'s origin is on its joint axis, '
                                    f'so its buoyancy gives no torque about that joint; the COM '
                                    f'(or a measured centre) is the better guess')
    box = element.find('box')
    bbox = None
    if box is not None:
        bbox = np.array([numbers.value(box, tag, f'{where}/box', 'length', True) or 0.0
                         for tag in ('width', 'length', 'height')])
    for tag in ('metacentric_width', 'metacentric_length', 'submerged_height'):
        if element.find(tag) is not None:
            link.missing.append(f'<{tag}> (surface-vessel restoring terms)')
    if model is None:
        link.missing.append('no <hydrodynamic_model>: uuv refuses the link (GZ_ASSERT)')
        return link
    # Fossen part, read by every model type (HMFossen's constructor)
    added = numbers.values(model, 'added_mass', mpath, 36, 'added_mass')
    ma = np.zeros((6, 6)) if added is None else added.reshape(6, 6)
    lin = numbers.values(model, 'linear_damping', mpath, (6, 36), 'damping')
    quad = numbers.values(model, 'quadratic_damping', mpath, (6, 36), 'damping')
    forward = numbers.values(model, 'linear_damping_forward_speed', mpath, (6, 36), 'damping')
    dquad = np.zeros((6, 6)) if quad is None else (np.diag(quad) if len(quad) == 6
                                                   else quad.reshape(6, 6))
    added_note = ('<added_mass> (Fossen body frame, y and z flipped to x forward / z up), about '
                  'the link origin' if added is not None else 'no <added_mass>')
    centre = np.zeros(3)
    if kind in ('cylinder', 'sphere'):
        centre = link.cob if cob is not None else (com if com is not None else np.zeros(3))
        shape = _uuv_shape(numbers, model, mpath, kind, bbox, link)
        if shape is None:
            return link
        shape_ma, shape_quad, extents, text = shape
        for i in range(6):
            if shape_ma[i] is not None:
                ma[i, i] = shape_ma[i]
            if i < 3 and shape_quad[i] is not None:
                dquad[i, i] = shape_quad[i]
        link.extents = extents
        centre_note = ('the centre of buoyancy' if cob is not None else
                       'the link COM' if com is not None else 'the link origin')
        added_note = (f'{text}; placed at {centre_note} (uuv takes the velocity of the link '
                      f'origin and applies the force at the COM: the model needs one place for '
                      f'the body) and moved to the link origin')
    elif kind == 'box':
        link.missing.append('box model: uuv computes drag coefficients but never applies them '
                            '(HMBox sets quadDampCoef after the damping matrix is built): no '
                            'drag, as in the simulator')
    elif kind not in ('fossen', ''):
        link.missing.append(f'hydrodynamic_model type {kind!r}: only its Fossen part is read')
    if link.extents is None and bbox is not None and np.all(bbox > 0):
        link.extents = bbox
    link.centre = centre
    ma_flu = FRD @ ma @ FRD
    link.added = _symmetric_psd(ma_flu, link, 'added mass')
    if kind in ('cylinder', 'sphere'):
        link.added = inertia_to_parent(link.added, np.eye(3), centre)
    link.notes['added_mass'] = added_note
    diagonal = -np.diag(dquad)
    link.drag = np.where(diagonal[:3] > 0, diagonal[:3], 0.0)
    origin = 'the shape model' if kind in ('cylinder', 'sphere') else '<quadratic_damping>'
    link.notes['drag'] = f'quadratic damping {_vec(link.drag)} N s^2/m^2 (x, y, z; {origin})'
    if np.any(diagonal[:3] < 0):
        link.missing.append(f'quadratic damping that adds energy {_vec(diagonal[:3])}: left out')
    off = dquad - np.diag(np.diag(dquad))
    if np.any(diagonal[3:]) or np.any(off):
        link.missing.append(f'rotational / cross quadratic damping (diagonal k, m, n '
                            f"{_vec(diagonal[3:])})" + (" and off-diagonal terms" if np.any(off)
                                                         else ''))
    for label, values in (('linear damping', lin), ('linear damping at forward speed', forward)):
        if values is not None and np.any(values):
            link.missing.append(f'{label} {_vec(values)} (the model has quadratic drag only)')
    _compare_with_body(link, mass, density)
    return link


def _uuv_shape(numbers: _Numbers, model: Element, path: str, kind: str, bbox: FloatArray | None,
               link: LinkHydro) -> _ShapeModel | None:
    """(added-mass diagonal (6, None = SDF value kept), quadratic damping diagonal (3, negative
    = dissipative, as uuv stores it), body extents along x, y, z, description) of uuv's cylinder
    or sphere model (HydrodynamicModel.cc), with 1028 kg/m^3."""
    rho = UUV_BUILD_DENSITY
    radius = numbers.value(model, 'radius', path, 'length', True)
    length = numbers.value(model, 'length', path, 'length', True)
    if radius is None:
        if bbox is None:
            _untranslated(kind, link)
            return None
        radius = float(bbox.min())
        link.implausible.append(f'uuv takes the smallest <box> side {radius:g} m as the '
                                f'radius (not half of it): the body is modelled 2x too fat')
    if kind == 'sphere':
        added = 2.0 / 3.0 * rho * np.pi * radius ** 3
        damping = -0.5 * rho * 0.5 * np.pi * radius ** 2
        text = (f'uuv sphere model, r = {radius:g} m, rho {rho:g}: added mass 2/3 rho pi r^3 on '
                f'x, y, z, drag Cd 0.5 on pi r^2')
        return ([added, added, added, None, None, None], [damping, damping, damping],
                np.full(3, 2 * radius), text)
    if length is None:
        if bbox is None:
            _untranslated(kind, link)
            return None
        length = float(bbox.max())
    axis = (model.findtext('axis') or '').strip()
    if not axis:
        axis = 'ijk'[int(np.argmax(bbox))] if bbox is not None else 'k'
    if axis not in ('i', 'j', 'k'):
        raise UrdfError(f'{link.source}: hydrodynamic_model/axis: must be i, j or k, got '
                           f'{axis!r}')
    a = 'ijk'.index(axis)
    ratio = length / (2 * radius)
    cd_circ = next((v for bound, v in ((1, 0.91), (2, 0.85), (4, 0.87), (7, 0.99))
                    if ratio <= bound), None)
    cd_length = next(v for bound, v in ((1, 0.63), (2, 0.68), (5, 0.74), (10, 0.82),
                                        (np.inf, 0.98)) if ratio <= bound)
    if cd_circ is None:
        link.implausible.append(f'length / diameter {ratio:.3g} > 7: uuv leaves the axial drag '
                                f'coefficient uninitialised; taken as 0.99')
        cd_circ = 0.99
    ma: list[float | None] = [None] * 6
    dq: list[float | None] = [None] * 3
    for i in range(3):
        ma[i] = rho * np.pi * radius ** 2 * (1.0 if i == a else length)
        dq[i] = (-0.5 * cd_circ * np.pi * radius ** 2 * rho if i == a
                 else -0.5 * cd_length * radius * length * rho)
        if i != a:
            ma[3 + i] = rho * np.pi * radius ** 2 * length ** 3 / 12.0
    link.implausible.append(f'uuv\'s axial added mass rho pi r^2 = {ma[a]:.4g} has no length '
                            f'(kg/m taken as kg) and its transverse drag uses r L, not 2 r L')
    extents = np.full(3, 2 * radius)
    extents[a] = length
    text = (f'uuv cylinder model along {AXES[a]}, r = {radius:g} m, L = {length:g} m, rho '
            f'{rho:g}: added mass rho pi r^2 L across, rho pi r^2 along, rho pi r^2 L^3/12 for '
            f'rotation across; drag 1/2 rho Cd r L across (Cd {cd_length:g}), 1/2 rho Cd pi r^2 '
            f'along (Cd {cd_circ:g})')
    return ma, dq, extents, text


def _untranslated(kind: str, link: LinkHydro) -> None:
    link.missing.append(f'{kind} model without radius/length or <box>: Gazebo\'s bounding '
                        f'box is not in the description; not translated')


def _gz_link(numbers: _Numbers, plugin: Element, where: str, robot: Robot) -> LinkHydro:
    name = (plugin.findtext('link_name') or '').strip()
    if not name:
        raise UrdfError(f'{robot.source}: {where}: needs a <link_name>')
    link = LinkHydro(name, where)
    ma = np.zeros((6, 6))
    quad = np.zeros((6, 6, 6))
    others: list[str] = []
    for i, force in enumerate(SNAME_FORCE):
        for j, velocity in enumerate(SNAME_VELOCITY):
            value = numbers.value(plugin, f'{force}Dot{velocity}', where, 'added_mass')
            ma[i, j] = value or 0.0
            for k, second in enumerate(SNAME_VELOCITY):
                abs_value = numbers.value(plugin, f'{force}{velocity}abs{second}', where,
                                          'damping')
                quad[i, j, k] = abs_value or 0.0
                plain = numbers.value(plugin, f'{force}{velocity}{second}', where, 'damping')
                if plain:
                    others.append(f'<{force}{velocity}{second}> {plain:g}')
            linear = numbers.value(plugin, f'{force}{velocity}', where, 'damping')
            if linear:
                others.append(f'<{force}{velocity}> {linear:g}')
    link.added = _symmetric_psd(-ma, link, 'added mass')
    link.notes['added_mass'] = ('-<xDotU> ... (Fossen sign: negative values add inertia), link '
                                'frame, about the link origin')
    diagonal = np.array([-quad[i, i, i] for i in range(6)])
    link.drag = np.where(diagonal[:3] > 0, diagonal[:3], 0.0)
    link.notes['drag'] = f'-<xUabsU>, -<yVabsV>, -<zWabsW>: {_vec(link.drag)} N s^2/m^2'
    rest = quad.copy()
    for i in range(6):
        rest[i, i, i] = 0.0
    if np.any(diagonal[3:]) or np.any(rest):
        link.missing.append(f'rotational / cross |v| damping (k, m, n: {_vec(diagonal[3:])})'
                            + (', cross terms' if np.any(rest) else ''))
    if np.any(diagonal[:3] < 0):
        link.missing.append(f'quadratic damping that adds energy {_vec(diagonal[:3])}: left out')
    if others:
        link.missing.append('linear / plain quadratic damping ' + ', '.join(others))
    urdf_link = robot.links.get(name)
    volume, cob, extents = _collision_volume(urdf_link, link)
    link.volume, link.cob, link.centre, link.extents = volume, cob, cob, extents
    link.notes['volume'] = ('the link\'s collision primitives, as gz-sim\'s Buoyancy system '
                            'takes it (m^3)')
    link.notes['cob'] = 'their volume centroid (m, link frame)'
    com, mass = _inertial_origin(robot, name)
    _compare_with_body(link, mass, GZ_BUOYANCY_DENSITY)
    return link


def _collision_volume(urdf_link: UrdfLink | None,
                      link: LinkHydro) -> tuple[float, FloatArray, FloatArray | None]:
    """(volume, centroid, extents) of a link's box / cylinder / sphere collisions."""
    volumes: list[float] = []
    centres: list[FloatArray] = []
    corners: list[FloatArray] = []
    for collision in (urdf_link.collisions if urdf_link is not None else ()):
        if collision.kind == 'mesh':
            link.missing.append(f'{collision.path}: a mesh: its volume is not counted')
            continue
        size = collision.size
        volume = (float(np.prod(size)) if collision.kind == 'box' else
                  4.0 / 3.0 * np.pi * size[0] ** 3 if collision.kind == 'sphere' else
                  np.pi * size[0] ** 2 * size[1])
        half = (np.array(size) / 2 if collision.kind == 'box' else
                np.array([size[0]] * 3) if collision.kind == 'sphere' else
                np.array([size[0], size[0], size[1] / 2]))
        rotation, centre = collision.pose[:3, :3], collision.pose[:3, 3]
        reach = np.abs(rotation) @ half
        volumes.append(volume)
        centres.append(centre)
        corners += [centre - reach, centre + reach]
    if not volumes:
        return 0.0, np.zeros(3), None
    total = float(sum(volumes))
    centroid = sum((v * c for v, c in zip(volumes, centres)), np.zeros(3)) / total
    return total, centroid, np.max(corners, axis=0) - np.min(corners, axis=0)


def _symmetric_psd(matrix: FloatArray, link: LinkHydro, what: str) -> FloatArray:
    """`matrix` made symmetric and positive semi-definite, saying so when it was not."""
    asymmetry = np.abs(matrix - matrix.T).max()
    out = 0.5 * (matrix + matrix.T)
    if asymmetry > 0:
        link.implausible.append(f'{what} not symmetric (largest difference {asymmetry:.3g}): '
                                f'its symmetric part is used')
    values, vectors = np.linalg.eigh(out)
    if values.min() < -1e-9 * max(abs(values).max(), 1e-300):
        link.implausible.append(f'{what} not positive semi-definite (eigenvalue '
                                f'{values.min():.3g}): negative eigenvalues set to 0')
        out = (vectors * np.maximum(values, 0.0)) @ vectors.T
        out = 0.5 * (out + out.T)
    return out


def _compare_with_body(link: LinkHydro, mass: float | None, density: float) -> None:
    """Implausible: an added mass several times the link's mass or its displaced water."""
    translational = np.diag(link.added)[:3]
    largest = float(translational.max()) if translational.size else 0.0
    if mass and largest > 2.0 * mass:
        link.implausible.append(f'added mass up to {largest:.4g} kg is {largest / mass:.2g}x the '
                                f'link\'s mass ({mass:.4g} kg)')
    displaced = density * link.volume
    if displaced > 0 and largest > 2.0 * displaced:
        link.implausible.append(f'added mass up to {largest:.4g} kg is {largest / displaced:.2g}x '
                                f'the water the link displaces ({displaced:.4g} kg); a slender '
                                f'body\'s transverse added mass is about its displaced water')


# ------------------------------------------------------------------------------ writing


def _num(value: float) -> str:
    """The shortest text that reads back as exactly `value`, a float to YAML 1.1 too; a
    non-finite value (an estimate that overflowed) is an UrdfError, never written."""
    if not np.isfinite(value):
        raise UrdfError(f'a translated value is {value}: the plugin block\'s numbers are '
                        f'beyond what the model can take')
    text = repr(float(value) + 0.0)
    mantissa, _, exponent = text.partition('e')
    if '.' not in mantissa:
        mantissa += '.0'
    return mantissa + ('e' + exponent if exponent else '')


def _vec(values: ArrayLike) -> str:
    return '[' + ', '.join(_num(v) for v in np.ravel(values)) + ']'


def hydrodynamics_yaml(robot: Robot, links: Mapping[str, LinkHydro], density: float | None,
                       notes: Sequence[str], command: str) -> str:
    """The hydrodynamics file text (see the module docstring)."""
    density = density or GZ_BUOYANCY_DENSITY
    out = [f'# Hydrodynamics of {robot.name} for uwarm_manip, written by `{command}` from the',
           '# <gazebo> plugin blocks of the description. Every value says where it came from and',
           '# how it was translated; REVIEW before use (see the "implausible" and "not',
           '# represented" notes).']
    out += [f'#   {line}' for line in notes]
    out += ['arm:', f'  name: {robot.name}', 'fluid:',
            f'  density: {_num(density)}   # kg/m^3, from the plugin block (see above)',
            'links:']
    for name, urdf_link in robot.links.items():
        if urdf_link.inertial is None and not urdf_link.collisions:
            continue
        link = links.get(name)
        out.append(f'  {_key(name)}:')
        if link is None:
            out += ['    # in no plugin block: no buoyancy, added mass or drag, as simulated',
                    '    volume: 0.0   # no plugin block', '    added_mass: {ratio: 0.0}   # none',
                    '    cylinders: []   # no drag']
            continue
        out.append(f'    # from {link.source}')
        out.append(f'    volume: {_num(link.volume)}   # {link.notes["volume"]}')
        out.append(f'    cob: {_vec(link.cob)}   # {link.notes["cob"]}')
        out.append(f'    added_mass:   # {link.notes["added_mass"]}; kg, kg m, kg m^2')
        out.append('      matrix:')
        out += [f'        - {_vec(row)}' for row in link.added]
        extents = link.extents if link.extents is not None else np.full(3, DEFAULT_EXTENT)
        cylinders, achieved = drag_cylinders(link.drag, link.centre, extents, density)
        out.append(f'    # drag: {link.notes["drag"]} at {_vec(link.centre)}, as cross-flow '
                   f'cylinders through it, as long as the body along each axis '
                   f'{_vec(extents)} m' + ('' if link.extents is not None else
                                           ' (no size known: 0.1 m)'))
        if not np.allclose(achieved, link.drag, rtol=1e-9, atol=0):
            link.missing.append(f'per-axis drag {_vec(link.drag)} is not a sum of cross-flow '
                                f'terms; the cylinders give {_vec(achieved)}')
        if cylinders:
            out.append('    cylinders:')
            out += [f'      - {{from: {_vec(c["from"])}, to: {_vec(c["to"])}, radius: '
                    f'{_num(c["radius"])}, cd: {_num(c["cd"])}}}' for c in cylinders]
        else:
            out.append('    cylinders: []')
        out += [f'    # not represented: {text}' for text in link.missing]
        out += [f'    # implausible: {text}' for text in link.implausible]
    return '\n'.join(out) + '\n'


def _key(name: str) -> str:
    """A YAML mapping key for a link name (quoted when it needs it)."""
    plain = name and all(ch.isalnum() or ch in '_-./' for ch in name) and name[0] not in '-.'
    return name if plain else '"' + name.replace('"', '\\"') + '"'


def hydro_from_urdf(path: PathArg, warn: Warn | None = None,
                    xacro_args: Mapping[str, str] | None = None,
                    package_paths: Sequence[PathArg] = (), command: str | None = None) -> str:
    """The hydrodynamics file text of the description at `path` (URDF or .xacro)."""
    text = description_text(path, warn, xacro_args, package_paths)
    robot = parse_urdf(text, source=str(path), warn=warn)
    root = ElementTree.fromstring(text)
    links, density, notes = read_plugins(root, robot)
    if not links:
        raise UrdfError(f'{path}: no uuv underwater_object_plugin or gz-sim Hydrodynamics '
                           f'block names a link of the description')
    return hydrodynamics_yaml(robot, links, density, notes,
                              command or f'uwarm-manip hydro-from-urdf {path}')


__all__ = ['hydro_from_urdf', 'drag_cylinders', 'read_plugins', 'LinkHydro']
