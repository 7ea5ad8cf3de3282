"""`check` and `review` with a six-row task (docs/model.md section 8): the 6-joint ROV arm with
the full pose (config/arms/rov_arm_6dof_pose.yaml) against the same arm with x, y, z
(rov_arm_6dof.yaml), on one bag of the wrist turning (velocities given: no differencing).

Oracles: the angular figures recorded by the live node (read here with rosbags, not with the
package's bag code) and those in review's per-bag table and summary are compared with a direct
`evaluate` of the bag's samples (read with rosbags too: bag_fixtures.read_joint_states); the
summary's time below a threshold with a zero-order hold computed here. For the three-row arm
the angular values are absent: no Float64 topic, `null` in the diagnostics, null cells and
statistics, and a threshold on them is refused."""
import json
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import ARMS, read_joint_states

from uwarm_manip.apps import cli
from uwarm_manip.bag.errors import BagError
from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import MEDIA, evaluate

rclpy = pytest.importorskip('rclpy')

POSE_ARM = str(Path(ARMS) / 'rov_arm_6dof_pose.yaml')
PLAIN_ARM = str(Path(ARMS) / 'rov_arm_6dof.yaml')
ANGULAR = ('guaranteed_angular_acceleration', 'max_angular_deceleration')
ANGULAR_KEYS = tuple(f'{m}/capability/{name}' for m in MEDIA for name in ANGULAR)
LINEAR_KEYS = tuple(f'{m}/capability/{name}' for m in MEDIA
                    for name in ('guaranteed_acceleration', 'max_deceleration'))
PREFIX = '/manipulability_monitor'
THRESHOLD = ('water/capability/guaranteed_angular_acceleration', 48.0)
COUNT = 200


@pytest.fixture(scope='module')
def wrist_bag(tmp_path_factory):
    """200 JointStates at 50 Hz of the 6-joint arm, every joint swinging (the wrist turns),
    positions and velocities exact."""
    arm = load_arm(POSE_ARM)
    t = np.arange(COUNT) * 0.02
    q0 = np.array([0.1, 0.5, -0.9, 0.2, 0.6, -0.3])
    amplitude = np.array([0.3, 0.2, 0.3, 0.5, 0.4, 0.8])
    q = q0 + amplitude * np.sin(0.8 * t)[:, None]
    qd = amplitude * 0.8 * np.cos(0.8 * t)[:, None]
    stamps = 1_700_000_000 * 10**9 + np.round(t * 1e9).astype(np.int64)
    path = tmp_path_factory.mktemp('wrist') / 'wrist.mcap'
    write_joint_state_bag(str(path), [(int(s), arm.joint_names, a, b)
                                      for s, a, b in zip(stamps, q, qd)])
    return str(path)


def direct(arm_path, bag):
    """(stamps, key -> (N,) values) of `evaluate` on the bag's samples; None -> NaN."""
    arm = load_arm(arm_path)
    stamps, q, qd = read_joint_states(bag, '/joint_states', arm.joint_names)
    out = {key: [] for key in ANGULAR_KEYS + LINEAR_KEYS}
    for k in range(len(stamps)):
        sample = evaluate(arm, q[k], qd[k])
        for key in out:
            medium, _, name = key.split('/')
            value = getattr(sample.media[medium].capability, name)
            out[key].append(np.nan if value is None else float(value))
    return stamps, {key: np.array(v) for key, v in out.items()}


# ----------------------------------------------------------------------------- check
@pytest.fixture(scope='module')
def live_runs(wrist_bag, tmp_path_factory):
    """{arm path: recording} of the monitor fed with the bag at 2x, once per arm."""
    from uwarm_manip.apps.live import record_live_run
    folder = tmp_path_factory.mktemp('live')
    out = {}
    for name, arm in (('pose', POSE_ARM), ('plain', PLAIN_ARM)):
        target = folder / f'{name}.mcap'
        record_live_run(wrist_bag, target, arm, rate=2.0, parameters=[
            ('rate_hz', 200.0), ('stale_timeout_s', 30.0), ('marker_rate_hz', 0.0)])
        out[arm] = str(target)
    return out


def recorded(path):
    """(diagnostics: [(stamp_ns, {key: text})], floats: {topic: [value]}) of our node."""
    from rosbags.highlevel import AnyReader
    diagnostics, floats = [], {}
    with AnyReader([Path(path)]) as reader:
        for con, _, raw in reader.messages():
            if con.topic == '/diagnostics':
                msg = reader.deserialize(raw, con.msgtype)
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                for status in msg.status:
                    if status.name == f'{PREFIX}: manipulability' and status.level != 3:
                        diagnostics.append((stamp, {kv.key: kv.value for kv in status.values}))
            elif con.msgtype == 'std_msgs/msg/Float64':
                floats.setdefault(con.topic, []).append(reader.deserialize(raw, con.msgtype).data)
    return diagnostics, floats


def test_check_of_a_six_row_run_compares_the_angular_figures(live_runs, wrist_bag, capsys):
    from uwarm_manip.bag.check import check
    path = live_runs[POSE_ARM]
    stamps, expected = direct(POSE_ARM, wrist_bag)
    index = {s: k for k, s in enumerate(stamps.tolist())}
    diagnostics, floats = recorded(path)
    assert len(diagnostics) >= 10
    for stamp, values in diagnostics:                  # what the node reported ...
        for key in ANGULAR_KEYS + LINEAR_KEYS:
            assert float(json.loads(values[key])) == pytest.approx(
                expected[key][index[stamp]], rel=1e-12), key
    for key in ANGULAR_KEYS:                           # ... and published
        values = np.array(floats[f'{PREFIX}/{key}'])
        assert len(values) >= COUNT // 2
        assert np.isin(values, expected[key]).all(), key     # each one a sample's value
    report = check(path, load_arm(POSE_ARM))           # ... is what check finds it to be
    assert not report.failed(1e-9), '\n'.join(report.lines(1e-9))
    compared = {(d.measure, d.source): d for d in report.deviations}
    for key in ANGULAR_KEYS:
        assert compared[key, 'diagnostics'].count == len(diagnostics)
        assert compared[key, f'{PREFIX}/{key}'].count == len(floats[f'{PREFIX}/{key}'])
    assert cli.main(['check', path, '--arm', POSE_ARM]) == 0
    out = capsys.readouterr().out
    assert all(key in out for key in ANGULAR_KEYS) and out.strip().endswith('relative)')
    table = [line for line in out.splitlines() if line.endswith((' ok', ' result'))]
    assert len(table) == len(report.deviations) + 1
    # one column each, however long the keys: 'n' (right-aligned) ends at the same place
    header = table[0]
    n_end = header.index(' n ') + 2
    for line in table[1:]:
        assert line[:n_end].split()[-1].isdigit() and line[n_end] == ' ', line


def test_check_fails_a_tampered_angular_figure(live_runs, tmp_path, capsys):
    from test_bag_live import rewrite
    key = 'air/capability/guaranteed_angular_acceleration'
    topic = f'{PREFIX}/{key}'

    def in_diagnostics(name, index, msg):
        if name == '/diagnostics' and index == 5:
            for kv in msg.status[0].values:
                if kv.key == key:
                    kv.value = repr(float(kv.value) * 1.001)
            return True
        return False

    def on_its_topic(name, index, msg):
        if name == topic and index == 30:
            msg.data *= 0.999
            return True
        return False

    for label, change, source in (('diagnostics', in_diagnostics, 'diagnostics'),
                                  ('topic', on_its_topic, topic)):
        target = tmp_path / f'{label}.mcap'
        rewrite(live_runs[POSE_ARM], target, change)
        assert cli.main(['check', str(target), '--arm', POSE_ARM]) == 1, label
        failing = [line for line in capsys.readouterr().out.splitlines()
                   if line.endswith('FAIL')]
        assert [line.split()[:2] for line in failing] == [[key, source]], failing


def test_check_of_a_three_row_run_finds_the_angular_figures_absent(live_runs, wrist_bag):
    from uwarm_manip.bag.check import check
    path = live_runs[PLAIN_ARM]
    diagnostics, floats = recorded(path)
    assert not [topic for topic in floats if 'angular' in topic]
    assert {values[key] for _, values in diagnostics for key in ANGULAR_KEYS} == {'null'}
    stamps, expected = direct(PLAIN_ARM, wrist_bag)
    assert np.isnan([expected[key] for key in ANGULAR_KEYS]).all()
    index = {s: k for k, s in enumerate(stamps.tolist())}
    for stamp, values in diagnostics:
        for key in LINEAR_KEYS:
            assert float(values[key]) == pytest.approx(expected[key][index[stamp]], rel=1e-12)
    report = check(path, load_arm(PLAIN_ARM))
    assert not report.failed(1e-9), '\n'.join(report.lines(1e-9))
    for d in report.deviations:
        if d.measure in ANGULAR_KEYS:           # null recorded, undefined recomputed: agreed
            assert d.source == 'diagnostics' and d.mismatches == 0 and d.max_abs == 0.0


# ----------------------------------------------------------------------------- review
def _table(path):
    import pyarrow.parquet as pq
    table = pq.read_table(path)
    return {name: np.array([np.nan if v is None else v for v in table.column(name).to_pylist()],
                           dtype=float) if name != 'stamp' else table.column(name)
            for name in table.column_names}


def test_review_of_a_six_row_arm_tabulates_and_summarises_the_angular_figures(
        wrist_bag, scheduler, tmp_path):
    from uwarm_manip.apps.review import run_review
    stamps, expected = direct(POSE_ARM, wrist_bag)
    result = run_review([wrist_bag], load_arm(POSE_ARM), str(tmp_path), scheduler=scheduler,
                        thresholds=(THRESHOLD,))
    (row,) = result.rows
    assert row['status'] == 'ok' and row['samples'] == COUNT
    table = _table(tmp_path / f'{row["name"]}.parquet')
    for key in ANGULAR_KEYS + LINEAR_KEYS:
        np.testing.assert_allclose(table[key], expected[key], rtol=1e-12, err_msg=key)
        assert row[f'min/{key}'] == pytest.approx(np.min(expected[key]), rel=1e-12)
        assert row[f'median/{key}'] == pytest.approx(np.median(expected[key]), rel=1e-12)
    assert np.isfinite(expected['water/capability/max_angular_deceleration']).all()
    # time below the threshold, each sample held until the next
    key, value = THRESHOLD
    held = np.diff(stamps) / 1e9
    below = float(held @ (expected[key][:-1] < value))
    assert 0 < below < held.sum()
    assert row[f'seconds_below/{key}<{value!r}'] == pytest.approx(below, rel=1e-12)
    worst = int(np.argmin(expected[key]))
    assert (row['worst/key'], row['worst/value'], row['worst/stamp']) == (
        key, pytest.approx(expected[key][worst], rel=1e-12), stamps[worst])
    page = (tmp_path / 'report.html').read_text()
    assert 'time with guaranteed angular acceleration in water &lt; 48 rad/s²' in page
    assert 'worst guaranteed angular acceleration in water' in page


def test_review_of_a_three_row_arm_has_no_angular_figures(wrist_bag, scheduler, tmp_path,
                                                           capsys):
    from uwarm_manip.apps.review import run_review
    arm = load_arm(PLAIN_ARM)
    result = run_review([wrist_bag], arm, str(tmp_path), scheduler=scheduler)
    (row,) = result.rows
    table = _table(tmp_path / f'{row["name"]}.parquet')
    _, expected = direct(PLAIN_ARM, wrist_bag)
    for key in ANGULAR_KEYS:
        assert np.isnan(table[key]).all(), key            # the column is there, every cell null
        assert row[f'min/{key}'] is None and row[f'median/{key}'] is None
    for key in LINEAR_KEYS:
        np.testing.assert_allclose(table[key], expected[key], rtol=1e-12, err_msg=key)
    # a threshold on a figure the task has no rows for is refused, in one line
    with pytest.raises(BagError) as error:
        run_review([wrist_bag], arm, str(tmp_path / 'again'), scheduler=scheduler,
                   thresholds=(THRESHOLD,))
    assert str(error.value) == (
        'threshold water/capability/guaranteed_angular_acceleration=48: arm rov_arm_6dof has '
        'no angular task rows (task space x, y, z): that figure is never defined; give '
        '--threshold with one it has')
    assert not (tmp_path / 'again').exists()
    code = cli.main(['review', wrist_bag, '--arm', PLAIN_ARM, '--out-dir', str(tmp_path / 'cli'),
                     '--scheduler', scheduler, '--threshold', f'{THRESHOLD[0]}=48'])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and 'no angular task rows' in err[0], err
