"""The compiled diagnostics level (`ros/codec/levels.cpp`, through `ros.status.level_of`
and the batch's `_codec.LevelRule`) against the Python rule it replaced, kept here as the
oracle (its f-string '.4g' formatting is what the C++ must reproduce): random states around
the thresholds, saturated ones with margins at and around 0, NaN and infinite figures, numbers
that round across a power of ten, -0.0, and every combination of the checks a task space
has."""
import numpy as np
import pytest

from uwarm_manip.ros import _codec
from uwarm_manip.ros.status import ERROR as ERROR_LEVEL
from uwarm_manip.ros.status import LEVEL_NAMES, LEVELS, STALE, level_of, thresholds
from uwarm_manip.ros.topics import OutputConfig

OK, WARN, ERROR = 0, 1, 2
EDGES = [0.0, -0.0, 9.9995, 9.99949, 99995.0, 123456.0, 1e-4, 9.99951e-5, 1e-5, 1e16, -2.5e-7,
         0.00012345, np.inf, -np.inf, np.nan, 1.0000000000000002, 5e-324, 1.7976931348623157e308]


def python_level_of(joint_names, saturated, torque_margin, measure, acceleration, angular,
                    config):
    """The former Python level_of (ros/messages.py), line for line (levels as 0 / 1 / 2)."""
    if saturated:
        joints = [name for name, margin in zip(joint_names, torque_margin) if margin <= 0.0]
        return ERROR, (f'saturated in water: joint(s) {", ".join(joints)} '
                       f'cannot hold the bias torque')
    checks = [(measure, config.error_measure, config.warn_measure, 'scaled water measure',
               'measure')]
    summary = [f'scaled water measure {measure:.4g}']
    for value, name, label, unit in (
            (acceleration, 'guaranteed_acceleration', 'guaranteed water acceleration',
             'm/s^2'),
            (angular, 'guaranteed_angular_acceleration', 'guaranteed water angular acceleration',
             'rad/s^2')):
        if value is None or value != value:
            continue
        checks.append((float(value), getattr(config, f'error_{name}'),
                       getattr(config, f'warn_{name}'), label, name))
        summary.append(f'{label} {float(value):.4g} {unit}')
    for value, error, _, label, name in checks:
        if value < error:
            return ERROR, f'{label} {value:.4g} below error_{name} {error:.4g}'
    for value, _, warn, label, name in checks:
        if value < warn:
            return WARN, f'{label} {value:.4g} below warn_{name} {warn:.4g}'
    return OK, ', '.join(summary)


def configs():
    yield OutputConfig()
    yield OutputConfig(warn_measure=0.02, error_measure=0.01)
    yield OutputConfig(warn_measure=0.5, error_measure=0.5, warn_guaranteed_acceleration=2.0,
                       error_guaranteed_acceleration=-1.25,
                       warn_guaranteed_angular_acceleration=3e-5,
                       error_guaranteed_angular_acceleration=1e-5)


def figures(rng, count):
    """(measure, acceleration, angular) triples: edges, and random values over many scales."""
    pick = rng.choice(len(EDGES), (count, 3))
    out = np.asarray(EDGES)[pick]
    scaled = rng.uniform(-3, 3, (count, 3)) * 10.0 ** rng.integers(-8, 8, (count, 3))
    return np.where(rng.random((count, 3)) < 0.5, out, scaled)


@pytest.mark.parametrize('config', list(configs()))
def test_the_compiled_level_is_the_python_rule(config):
    rng = np.random.default_rng(7)
    names = ['shoulder', 'elbow', 'wrist_pitch']
    for measure, acceleration, angular in figures(rng, 3000):
        margins = rng.choice([-1.0, 0.0, -0.0, 1e-9, 2.0, np.nan], 3)
        saturated = rng.random() < 0.1
        for linear, turning in ((acceleration, angular), (None, None), (acceleration, None)):
            want = python_level_of(names, saturated, margins, measure, linear, turning, config)
            level, text = level_of(names, saturated, margins, measure, linear, turning, config)
            assert (LEVELS.index(level), text) == want
            row = np.array([float(saturated), measure,
                            np.nan if linear is None else linear,
                            np.nan if turning is None else turning, *margins])
            rule = _codec.LevelRule(names, 0, 1, 2, 3, 4, len(row), thresholds(config))
            levels, texts = rule.levels(row[None, :])
            assert (int(levels[0]), texts[0]) == want


def test_the_rule_refuses_offsets_beyond_the_buffer():
    with pytest.raises(ValueError, match='torque_margin: offset beyond'):
        _codec.LevelRule(['a', 'b'], 0, 1, 2, 3, 4, 5, thresholds(OutputConfig()))


def test_the_levels_are_diagnostic_msgs_constants():
    from diagnostic_msgs.msg import DiagnosticStatus
    assert LEVELS + (STALE,) == (DiagnosticStatus.OK, DiagnosticStatus.WARN,
                                 DiagnosticStatus.ERROR, DiagnosticStatus.STALE)
    assert LEVEL_NAMES[ERROR_LEVEL] == 'ERROR' and len(LEVEL_NAMES) == 4


def test_the_level_texts_of_random_bit_patterns_are_python_format():
    """The messages' numbers are format(value, '.4g') for 100,000 rows of doubles from random
    bit patterns (every exponent, both signs, subnormals) and of random numbers on many
    scales, in one batch of the rule."""
    rng = np.random.default_rng(13)
    count = 50_000
    bits = rng.integers(0, 2**63, (count, 2), dtype=np.int64).view(np.float64)
    bits = np.where(np.isfinite(bits), bits, 1.0) * rng.choice([-1.0, 1.0], (count, 2))
    scaled = rng.uniform(-3, 3, (count, 2)) * 10.0 ** rng.integers(-12, 18, (count, 2))
    config = OutputConfig()
    names = ['shoulder', 'elbow']
    for figures_ in (bits, scaled):
        rows = np.column_stack([np.zeros(count), figures_, np.full(count, np.nan),
                                np.ones((count, 2))])
        rule = _codec.LevelRule(names, 0, 1, 2, 3, 4, rows.shape[1], thresholds(config))
        levels, texts = rule.levels(rows)
        want = [python_level_of(names, False, (1.0, 1.0), measure, acceleration, None, config)
                for measure, acceleration in figures_.tolist()]
        assert list(zip(levels.tolist(), texts)) == want
