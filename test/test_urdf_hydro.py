"""The hydrodynamics file of a URDF arm: strict validation (file, key path, problem on one line),
defaults, cylinder overrides, centre-of-buoyancy defaults and merging, chain and header keys."""
import copy

import numpy as np
import pytest
from test_urdf import PAPER, build, edit
from test_urdf_equivalence import assert_same_evaluation, random_states

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.description.hydro_file import load_hydrodynamics

HYDRO = {'arm': {'gravity': [0.0, -9.81, 0.0], 'task_space': ['x', 'y']},
         'fluid': {'density': 1000.0},
         'chain': {'base_link': 'base_link', 'tip_link': 'paper_2link_tip'},
         'links': {'link1': {'volume': 0.0314, 'cob': [0.5, 0, 0], 'cd': 1.1,
                             'added_mass': {'ratio': 0.1}},
                   'link2': {'volume': 0.0314, 'cob': [0.5, 0, 0], 'cd': 1.1,
                             'added_mass': {'ratio': 0.1}}}}
STATES = random_states(np.random.default_rng(11), 2, 40)


def changed(*edits):
    """HYDRO with edits (dotted key, value); value None deletes the key."""
    data = copy.deepcopy(HYDRO)
    for key, value in edits:
        *parents, last = key.split('.')
        node = data
        for part in parents:
            node = node.setdefault(part, {})
        if value is None:
            del node[last]
        else:
            node[last] = value
    return data


def results(arm, **kwargs):
    q, qd, current = STATES
    return evaluate(arm, q, qd, current=current if kwargs.get('current') else None)


BAD = [
    ('top level', changed(('extra', 1)), "<top level>: unknown key(s) extra (allowed: arm, "
                                         "chain, defaults, fluid, joint_friction, joint_names, "
                                         "joints, links, locked_joints)"),
    ('no links', changed(('links', None)), "<top level>: missing required key(s) links"),
    ('links list', changed(('links', [1])), "links: must be a mapping, got list"),
    ('link key', changed(('links.link1.weight', 3.0)), "links.link1: unknown key(s) weight"),
    ('link mass', changed(('links.link1.mass', 0)), "links.link1.mass: must be positive"),
    ('volume', changed(('links.link1.volume', None)),
     "links.link1: missing required key(s) volume"),
    ('negative volume', changed(('links.link1.volume', -1)),
     "links.link1.volume: must be >= 0.0, got -1.0"),
    ('volume text', changed(('links.link1.volume', 'big')),
     "links.link1.volume: must be a number or an expression of numbers and pi, got 'big'"),
    ('cob', changed(('links.link1.cob', [0, 0])), "links.link1.cob: must have 3 numbers, got 2"),
    ('cd and cylinders', changed(('links.link1.cylinders', [])),
     "links.link1: give cd (for the <collision> cylinders) or cylinders (each with its own cd), "
     "not both"),
    ('no cd', changed(('links.link2.cd', None)),
     "links.link2.cd: missing (and no defaults.cd): the drag coefficient of the link's "
     "<collision> cylinders"),
    ('negative cd', changed(('links.link2.cd', -0.1)), "links.link2.cd: must be >= 0.0"),
    ('no added mass', changed(('links.link2.added_mass', None)),
     "links.link2.added_mass: missing (and no defaults.added_mass)"),
    ('two added masses', changed(('links.link2.added_mass', {'ratio': 0.1, 'strip': None})),
     "links.link2.added_mass: give exactly one of ratio, strip, matrix"),
    ('added mass matrix', changed(('links.link2.added_mass', {'matrix': [[1.0] * 6] * 5})),
     "links.link2.added_mass.matrix: must have 6 rows, got 5"),
    ('bad default', changed(('links.link2.added_mass', None),
                            ('defaults.added_mass', {'ratio': -1})),
     "defaults.added_mass.ratio: must be >= 0.0, got -1.0"),
    ('defaults key', changed(('defaults.volume', 1)),
     "defaults: unknown key(s) volume (allowed: added_mass, cd)"),
    ('cylinder override', changed(('links.link2.cd', None),
                                  ('links.link2.cylinders', [{'from': [0, 0, 0], 'to': [0, 0, 0],
                                                              'radius': 0.1, 'cd': 1}])),
     "links.link2.cylinders[0]: from and to must differ (zero-length cylinder)"),
    ('unknown link', changed(('links.link9', {'volume': 0})),
     "links.link9: no link named 'link9' in test.urdf"),
    ('added mass of a volume', changed(('links.paper_2link_tip', {'volume': 0.001,
                                                                  'cob': [0, 0, 0]})),
     "links.paper_2link_tip.added_mass: missing (and no defaults.added_mass)"),
    ('missing entry', changed(('links.link2', None)),
     "links: no entry for link 'link2' (it has <inertial> or <collision>: give at least its "
     "volume)"),
    ('cob needed', changed(('links.paper_2link_tip', {'volume': 0.001,
                                                      'added_mass': {'ratio': 0}})),
     "links.paper_2link_tip.cob: required: link has no <inertial> whose origin could be the "
     "centre of buoyancy"),
    ('base frame', changed(('arm.base_frame', 'world')),
     "arm.base_frame: is 'world' but the chain starts at base_link 'base_link'"),
    ('task space', changed(('arm.task_space', ['x', 'w'])),
     "arm.task_space[1]: must be one of x, y, z, rx, ry, rz, got 'w'"),
    ('task space repeats', changed(('arm.task_space', ['x', 'rz', 'rz'])),
     "arm.task_space: repeats an axis"),
    ('task space too long', changed(('arm.task_space', ['x', 'y', 'z', 'rx', 'ry', 'rz', 'x'])),
     "arm.task_space: has 7 rows, at most 6 (x, y, z, rx, ry, rz)"),
    ('task space empty', changed(('arm.task_space', [])),
     "arm.task_space: must have at least 1 item(s)"),
    ('arm key', changed(('arm.joints', [])), "arm: unknown key(s) joints"),
    ('density', changed(('fluid.density', -1)), "fluid.density: must be >= 0.0"),
    ('chain key', changed(('chain.tip', 'x')), "chain: unknown key(s) tip (allowed: base_link, "
                                               "tip_link)"),
    ('chain value', changed(('chain.tip_link', 3)), "chain.tip_link: must be a non-empty string"),
]


@pytest.mark.parametrize('hydro,message', [case[1:] for case in BAD], ids=[c[0] for c in BAD])
def test_bad_hydrodynamics_file(hydro, message):
    with pytest.raises(DescriptionError) as error:
        build(PAPER, hydro)
    text = str(error.value)
    assert text.startswith('test_hydro.yaml: ') and message in text and '\n' not in text, text


def test_box_collision_needs_a_cylinder_override():
    text = edit('<cylinder radius="0.1" length="1"/>', '<box size="0.2 0.2 1"/>')
    with pytest.raises(DescriptionError,
                       match=r"links.link1.cylinders: missing: /robot/link\[@name="
                             r"'link1'\]/collision\[1\] is a box, not a cylinder"):
        build(text, HYDRO)
    override = [{'from': [0, 0, 0], 'to': [1, 0, 0], 'radius': 0.1, 'cd': 1.1}]
    boxed = build(text, changed(('links.link1.cd', None), ('links.link1.cylinders', override)))
    assert_same_evaluation(results(boxed, current=True), results(build(PAPER, HYDRO),
                                                                  current=True))


def test_entries_for_links_outside_the_chain_are_unused():
    """One file serves every chain choice: the static base and links beyond the tip may be
    described (and change nothing)."""
    extra = changed(('links.base_link', {'volume': 0.5, 'cob': [0, 0, 0],
                                         'added_mass': {'ratio': 0}}))
    assert_same_evaluation(results(build(PAPER, extra)), results(build(PAPER, HYDRO)))
    short = build(PAPER, HYDRO, tip_link='link1')
    assert short.joint_names == ('joint1',)


def test_no_cylinders_means_no_drag():
    dry = build(PAPER, changed(*[(f'links.link{k}.{key}', value) for k in (1, 2)
                                 for key, value in (('cd', None), ('cylinders', []))]))
    result = results(dry, current=True)
    assert not np.any(result.media['water'].D)
    assert np.abs(results(build(PAPER, HYDRO), current=True).media['water'].D).max() > 10


def test_defaults_equal_explicit_values_and_cob_defaults_to_the_com():
    explicit = build(PAPER, HYDRO)
    defaulted = build(PAPER, changed(*[(f'links.link{k}.{key}', None) for k in (1, 2)
                                       for key in ('cd', 'added_mass', 'cob')],
                                     ('defaults', {'cd': 1.1, 'added_mass': {'ratio': 0.1}})))
    assert_same_evaluation(results(explicit, current=True), results(defaulted, current=True))
    one_default = build(PAPER, changed(('links.link2.cd', None), ('defaults', {'cd': 0.5})))
    assert [c.cd for j in one_default.joints for c in j.link.cylinders] == [1.1, 0.5]


def test_buoyancy_of_a_fixed_child_merges_into_its_moving_link():
    """0.01 m^3 more at the tip link (1 m along link 2's x, fixed): volume adds and the centre
    of buoyancy moves to the volume-weighted mean; G changes by the buoyancy moment."""
    base = build(PAPER, HYDRO)
    extra = build(PAPER, changed(('links.paper_2link_tip', {'volume': 0.01, 'cob': [0, 0, 0],
                                                              'added_mass': {'ratio': 0}})))
    link = extra.joints[1].link
    assert link.volume == pytest.approx(0.0414, rel=1e-14)
    np.testing.assert_allclose(link.cob, [(0.0314 * 0.5 + 0.01 * 1.0) / 0.0414, 0, 0], rtol=1e-14)
    q = np.array([0.3, -0.6])
    difference = (evaluate(extra, q, [0, 0]).media['water'].G
                  - evaluate(base, q, [0, 0]).media['water'].G)
    # buoyancy 1000 * 0.01 * 9.81 N up at the tip (x = cos q1 + cos(q1 + q2)) lowers both torques
    lift = 1000.0 * 0.01 * 9.81
    np.testing.assert_allclose(difference, [-lift * (np.cos(0.3) + np.cos(-0.3)),
                                            -lift * np.cos(-0.3)], rtol=1e-12)


def test_header_name_defaults_to_the_robot_and_file_errors(tmp_path):
    assert build(PAPER, HYDRO).name == 'paper_2link'
    assert build(PAPER, changed(('arm.name', 'mine'))).name == 'mine'
    with pytest.raises(DescriptionError, match=r'nowhere.yaml: cannot read'):
        load_hydrodynamics(str(tmp_path / 'nowhere.yaml'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('links: [\n')
    with pytest.raises(DescriptionError, match=r'bad.yaml: not valid YAML'):
        load_hydrodynamics(str(bad))
    with pytest.raises(DescriptionError, match=r'arm: missing required key\(s\) name'):
        load_hydrodynamics(str(_write(tmp_path, 'links: {}\n')))
    assert load_hydrodynamics(str(_write(tmp_path, 'links: {}\n')), 'robot').header['name'] \
        == 'robot'


def _write(folder, text):
    path = folder / 'hydro.yaml'
    path.write_text(text)
    return path
