"""The URDF reader is lenient where urdfdom is (one warning line each, the element path in
XPath form, the thing skipped), strict where the model is concerned (errors), and `strict`
turns its warnings into errors; a warning never hides an error. Joints with lower == upper are
fixed. Through the library, the command line (--strict) and the node (strict_description)."""
import io
from contextlib import redirect_stderr

import numpy as np
import pytest
from test_urdf import J2, L1, PAPER, PAPER_HYDRO, build, edit

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.apps.cli import main
from uwarm_manip.description.load_warnings import DescriptionWarning

COLLISION = '<origin xyz="0.5 0 0" rpy="0 1.570796326794897 0"/>'

LENIENT = [
    ('unknown element', edit('<link name="link1">', '<link name="link1"><foo/>'),
     f"test.urdf: {L1}/foo: unknown element, ignored (URDF has here: <inertial>, <visual>, "
     f"<collision>)"),
    ('material in collision', edit(COLLISION, COLLISION + '<material name="grey"/>'),
     f"test.urdf: {L1}/collision[1]/material: unknown element, ignored (URDF has here: "
     f"<origin>, <geometry>)"),
    ('surface in collision', edit(COLLISION, COLLISION + '<surface><friction/></surface>'),
     f"test.urdf: {L1}/collision[1]/surface: unknown element, ignored (URDF has here: "
     f"<origin>, <geometry>)"),
    ('origin in link', edit('<link name="link1">', '<link name="link1"><origin xyz="1 0 0"/>'),
     f"test.urdf: {L1}/origin: unknown element, ignored (URDF has here: <inertial>, "
     f"<visual>, <collision>)"),
    ('unknown attribute', edit('<joint name="joint2" type="revolute">',
                               '<joint name="joint2" type="revolute" color="red">'),
     f"test.urdf: {J2}: unknown attribute(s) color, ignored (URDF has here: name, type)"),
    ('identical origin', edit('<origin xyz="1 0 0" rpy="0 0 0"/>',
                              '<origin xyz="1 0 0" rpy="0 0 0"/>'
                              '<origin xyz="1  0 0" rpy="0 0 0"/>'),
     f"test.urdf: {J2}/origin[2]: identical repetition of <origin> (2 in all), ignored"),
    ('text', edit('<mass value="84.8230016469244"/>', '<mass value="84.8230016469244">3</mass>'),
     f"test.urdf: {L1}/inertial/mass: unexpected text '3', ignored"),
]


def collect(text):
    lines = []
    arm = build(text, PAPER_HYDRO, warn=lines.append)
    return arm, lines


@pytest.mark.parametrize('text,message', [c[1:] for c in LENIENT], ids=[c[0] for c in LENIENT])
def test_what_urdfdom_ignores_is_one_warning_and_skipped(text, message):
    arm, lines = collect(text)
    assert lines == [message]
    reference = build(PAPER, PAPER_HYDRO)
    q, qd = np.array([0.3, -0.6]), np.array([0.7, -0.2])
    for medium in ('water', 'air'):          # skipped: the model is the unedited file's
        np.testing.assert_array_equal(evaluate(arm, q, qd).media[medium].bias,
                                      evaluate(reference, q, qd).media[medium].bias)
    with pytest.raises(DescriptionError) as error:
        build(text, PAPER_HYDRO, strict=True)
    assert str(error.value) == f'{message} (an error in strict mode)'


def test_default_warnings_are_python_warnings():
    with pytest.warns(DescriptionWarning, match=r"link1'\]/foo: unknown element"):
        build(LENIENT[0][1], PAPER_HYDRO)


STRICT = [
    ('different origins', edit('<origin xyz="1 0 0" rpy="0 0 0"/>',
                               '<origin xyz="1 0 0" rpy="0 0 0"/><origin xyz="1 0 0.1"/>'),
     f"test.urdf: {J2}/origin: appears 2 times with different content (at most once)"),
    ('malformed number', edit('<origin xyz="1 0 0"', '<origin xyz="1 0 0x"'),
     f"test.urdf: {J2}/origin/@xyz: '1 0 0x' must be 3 finite number(s)"),
    ('missing attribute', edit('<mass value="84.8230016469244"/>', '<mass/>'),
     f"test.urdf: {L1}/inertial/mass: missing attribute(s) value"),
]


@pytest.mark.parametrize('text,message', [c[1:] for c in STRICT], ids=[c[0] for c in STRICT])
def test_what_the_model_uses_stays_an_error(text, message):
    lines = []
    with pytest.raises(DescriptionError) as error:
        build(text, PAPER_HYDRO, warn=lines.append)
    assert str(error.value).startswith(message) and '\n' not in str(error.value)
    assert lines == []


def test_a_warning_never_hides_an_error():
    """An ignored element before a real error: the warning is given, the error still raised."""
    text = edit('<link name="link1">', '<link name="link1"><foo/>')
    text = text.replace('<origin xyz="1 0 0"', '<origin xyz="1 nan 0"', 1)
    lines = []
    with pytest.raises(DescriptionError,
                       match=r"joint2'\]/origin/@xyz: '1 nan 0' must be 3 finite"):
        build(text, PAPER_HYDRO, warn=lines.append)
    assert len(lines) == 1 and 'foo: unknown element' in lines[0]


def test_equal_limits_make_a_fixed_joint_at_that_value():
    """joint2 with lower = upper = 0.4 is fixed at 0.4 rad: the 1-joint arm equals the 2-joint
    arm's first joint with joint2 held at 0.4."""
    limit = ('<limit effort="1500" velocity="1.0" lower="-3.141592653589793" '
             'upper="3.141592653589793"/>')
    fixed = build(edit(limit, '<limit effort="0" velocity="0" lower="0.4" upper="0.4"/>'),
                  PAPER_HYDRO)
    full = build(PAPER, PAPER_HYDRO)
    assert fixed.joint_names == ('joint1',)
    for q1 in (0.0, 0.7, -1.2):
        one, two = evaluate(fixed, [q1], [0.0]), evaluate(full, [q1, 0.4], [0.0, 0.0])
        np.testing.assert_allclose(one.ee_position, two.ee_position, rtol=0, atol=1e-14)
        np.testing.assert_allclose(one.media['water'].G, two.media['water'].G[:1], rtol=1e-13)
        np.testing.assert_allclose(one.media['air'].M, two.media['air'].M[:1, :1], rtol=1e-13)


def _cli(tmp_path, *extra):
    urdf = tmp_path / 'lenient.urdf'
    urdf.write_text(LENIENT[1][1])
    hydro = tmp_path / 'hydro.yaml'
    import yaml
    hydro.write_text(yaml.safe_dump(PAPER_HYDRO))
    stderr = io.StringIO()
    with redirect_stderr(stderr):
        code = main(['evaluate', '--urdf', str(urdf), '--hydro', str(hydro), '--q', '0.1,0.2',
                     '--qd', '0,0', '--json', *extra])
    return code, stderr.getvalue().splitlines(), str(urdf)


def test_cli_prints_warnings_and_strict_makes_them_errors(tmp_path, capsys):
    code, lines, urdf = _cli(tmp_path)
    assert code == 0
    assert lines == [f"uwarm-manip evaluate: warning: {urdf}: {L1}/collision[1]/material: "
                     f"unknown element, ignored (URDF has here: <origin>, <geometry>)"]
    code, lines, urdf = _cli(tmp_path, '--strict')
    assert code == 2 and len(lines) == 1
    assert lines[0].startswith(f"uwarm-manip evaluate: error: {urdf}: {L1}/collision[1]/"
                               f"material: unknown element") and 'strict' in lines[0]
