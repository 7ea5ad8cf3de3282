"""`uwarm-manip review` on a LocalCluster of 2 worker processes (reached through its scheduler
address, as a real cluster is): the bundled paper bags, a dive that saturates (velocities in
some messages only, irregular stamps, rejected messages; split into time ranges), a duplicate,
a bag damaged inside and a truncated one, and a bag of another arm. Each per-bag table equals
`replay --csv` of the same bag to the last printed digit; the summary against its own
computation from that CSV; the skip-unchanged rule; --fail-fast; the command line."""
import os
import shutil

import numpy as np
import pytest
from bag_fixtures import (
    PAPER_ARM,
    PAPER_BAGS,
    ROV_BAGS,
    csv_column,
    files_in,
    read_csv,
    stamp_ns_of,
)

from uwarm_manip.apps import cli
from uwarm_manip.apps.review import run_review
from uwarm_manip.apps.review_summary import (
    MEASURE_KEYS,
    BagStatistics,
    below_column,
    read_summary_parquet,
)
from uwarm_manip.bag.errors import BagError
from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.bag.pipeline import CSV_FLOAT, stamp_text
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import MEDIA
from uwarm_manip.model.outputs import FLAG, SCALARS

THRESHOLDS = (('water/capability/guaranteed_acceleration', 5.0), ('air/scaled/measure', 20.0))
SPLIT = 128
DASK_WORKERS = 2     # conftest's scheduler: the archive's bags and ranges spread over two


def surge_messages(count=600, seed=7):
    """The paper arm spun up to 4 rad/s and back twice (saturating in water, and in air at the
    peaks), at irregular 40-60 ms steps; velocities only in every third message; three messages
    the node rejects."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.04, 0.06, count))
    speed = 4.0 * np.sin(np.pi * t / t[-1] * 2) ** 2
    qd = np.column_stack([speed, 0.8 * speed])
    q = np.cumsum(qd * np.gradient(t)[:, None], axis=0) - np.pi     # unwrapped: no jumps
    stamps = 1_700_000_000 * 10**9 + np.round(t * 1e9).astype(np.int64)
    out = []
    for k in range(count):
        velocity = qd[k] if k % 3 == 0 else []
        position = [np.nan, q[k][1]] if k in (50, 300, 301) else q[k]
        out.append((stamps[k], ('joint1', 'joint2'), position, velocity))
    return out


@pytest.fixture(scope='module')
def archive(tmp_path_factory):
    folder = tmp_path_factory.mktemp('archive')
    dives = folder / 'dives'
    (dives / 'more').mkdir(parents=True)
    write_joint_state_bag(str(dives / 'surge.mcap'), surge_messages())
    shutil.copyfile(dives / 'surge.mcap', dives / 'more' / 'surge_copy.mcap')
    data = bytearray((dives / 'surge.mcap').read_bytes())
    middle = len(data) // 2
    data[middle:middle + 500] = bytes(500)
    (dives / 'damaged.mcap').write_bytes(bytes(data))
    (dives / 'truncated.mcap').write_bytes(bytes(data[:len(data) // 3]))
    (dives / '.hidden.mcap').write_bytes(b'not looked at')
    (dives / 'notes.txt').write_text('not a bag')
    return folder


def replay_csv(bag, tmp_path, arm, current=None):
    path = tmp_path / (os.path.basename(bag) + '.csv')
    replay(bag, arm, csv=str(path), jobs=1, current=current, quiet=True)
    return path


def parquet_as_csv_lines(path):
    """The Parquet table printed as `replay --csv` prints its rows."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pq.read_table(path)
    stamps = stamp_text(table.column('stamp').cast(pa.int64()).to_numpy())
    kinds = {s.key: s.kind for s in SCALARS}
    columns = []
    for name in table.column_names[1:]:
        values = table.column(name).to_pylist()
        if kinds.get(name) == FLAG:
            columns.append(['1' if v else '0' for v in values])
        else:
            columns.append(['' if v is None else CSV_FLOAT % v for v in values])
    return [','.join([s, *row]) for s, row in zip(stamps, zip(*columns))], table


def expected_row(csv_path, thresholds):
    """The summary's numbers computed here from the replay CSV (zero-order hold)."""
    header, rows = read_csv(csv_path)
    stamps = np.array([stamp_ns_of(r[0]) for r in rows])
    weights = np.append(np.clip(np.diff(stamps), 0, None) / 1e9, 0.0)
    out = {'samples': len(rows), 'start': int(stamps[0]), 'end': int(stamps[-1])}
    for medium in MEDIA:
        flags = csv_column(header, rows, f'{medium}/scaled/saturated')
        out[f'seconds_saturated/{medium}'] = float(weights @ flags)
    for key, value in thresholds:
        out[below_column(key, value)] = float(weights @ (csv_column(header, rows, key) < value))
    worst = csv_column(header, rows, thresholds[0][0])
    out['worst/value'] = np.nanmin(worst)
    for key in MEASURE_KEYS:
        values = csv_column(header, rows, key)
        values = values[np.isfinite(values)]
        out[f'min/{key}'] = values.min() if len(values) else None
        out[f'median/{key}'] = np.median(values) if len(values) else None
    return out


@pytest.fixture(scope='module')
def reviewed(archive, scheduler, tmp_path_factory):
    out = tmp_path_factory.mktemp('review')
    arguments = [*PAPER_BAGS, str(archive / 'dives'), ROV_BAGS[0], PAPER_BAGS[0]]
    result = run_review(arguments, load_arm(PAPER_ARM), str(out), scheduler=scheduler,
                        thresholds=THRESHOLDS, messages_per_range=SPLIT)
    return result, out


def test_rows_in_order_with_the_bad_bags_reported(reviewed, archive):
    result, out = reviewed
    dives = archive / 'dives'
    paths = [row['path'] for row in result.rows]
    assert paths == [*PAPER_BAGS, str(dives / 'damaged.mcap'),
                     str(dives / 'more' / 'surge_copy.mcap'), str(dives / 'surge.mcap'),
                     str(dives / 'truncated.mcap'), ROV_BAGS[0]]     # each bag once
    status = {os.path.basename(row['path']): row['status'] for row in result.rows}
    assert [k for k, v in status.items() if v != 'ok'] == [
        'damaged.mcap', 'truncated.mcap', 'rov_arm_6dof_task.mcap']
    errors = {os.path.basename(r['path']): r['error'] for r in result.rows if r['error']}
    assert errors['damaged.mcap'].startswith(f'{dives / "damaged.mcap"}: damaged or truncated')
    assert errors['truncated.mcap'].startswith(f'{dives / "truncated.mcap"}: not a readable '
                                               f'bag, or damaged / truncated')
    assert 'joints do not match the arm: missing joint(s) joint1, joint2' in \
        errors['rov_arm_6dof_task.mcap']
    assert all('\n' not in e for e in errors.values())
    assert (result.evaluated, result.duplicates, result.failed, result.unchanged) == (5, 1, 3, 0)
    copy, surge = result.rows[5], result.rows[6]     # whichever was planned first is evaluated
    assert {copy.get('duplicate_of'), surge.get('duplicate_of')} == {None, surge['path']} or \
        {copy.get('duplicate_of'), surge.get('duplicate_of')} == {None, copy['path']}
    listing = files_in(out)
    assert not [name for name in listing if name.startswith('.')]     # no scratch left
    assert listing == {'summary.csv', 'summary.parquet', 'report.html'} | {
        f'{row["name"]}.{suffix}' for row in result.rows if row['status'] == 'ok'
        for suffix in ('parquet', 'png')}


def test_each_table_equals_replay_csv_and_the_summary_its_numbers(reviewed, tmp_path):
    result, out = reviewed
    arm = load_arm(PAPER_ARM)
    for row in result.rows:
        if row['status'] != 'ok':
            continue
        csv_path = replay_csv(row['path'], tmp_path, arm)
        lines, table = parquet_as_csv_lines(out / f'{row["name"]}.parquet')
        with open(csv_path) as stream:
            header, *expected = stream.read().splitlines()
        assert table.column_names == header.split(',')
        assert lines == expected, row['path']
        if 'surge' in row['path']:
            assert table.num_rows == 597 and row['rejected'] == 3
        want = expected_row(csv_path, THRESHOLDS)
        # the worst moment: a sample whose printed value is the smallest (printed ties differ
        # in the digits after the 12th), with its q
        k = [stamp_ns_of(r) for r in (line.split(',')[0] for line in expected)].index(
            row['worst/stamp'])
        cells = expected[k].split(',')
        assert float(cells[header.split(',').index(THRESHOLDS[0][0])]) == \
            pytest.approx(want['worst/value'], rel=1e-11)
        assert [row['worst/q/joint1'], row['worst/q/joint2']] == pytest.approx(
            [float(cells[1]), float(cells[2])], rel=1e-11)
        for key, value in want.items():
            if value is None:
                assert row[key] is None, key
            elif isinstance(value, int):
                assert row[key] == value, key
            else:
                np.testing.assert_allclose(row[key], value, rtol=1e-11, atol=1e-12,
                                           err_msg=f'{row["path"]} {key}')


def test_the_dive_is_split_and_saturates(reviewed):
    import pyarrow.parquet as pq
    result, out = reviewed
    surge = next(r for r in result.rows if r['path'].endswith('/surge.mcap'))
    assert pq.ParquetFile(out / 'surge.parquet').num_row_groups == 5     # 600 / 128 -> 5
    assert surge['seconds_saturated/water'] > surge['seconds_saturated/air'] > 1.0
    assert surge[below_column(*THRESHOLDS[0])] > surge['seconds_saturated/water']
    assert surge['worst/value'] < 0


def test_summary_csv_and_parquet_hold_the_same_rows(reviewed):
    result, out = reviewed
    header, rows = read_csv(out / 'summary.csv')
    table = read_summary_parquet(out / 'summary.parquet')
    assert [r['path'] for r in table] == [r[0] for r in rows] == [r['path'] for r in result.rows]
    for got, cells in zip(table, rows):
        for name, cell in zip(header, cells):
            value = got[name]
            if value is None:
                assert cell == '', name
            elif name in ('start', 'end', 'worst/stamp'):
                assert stamp_ns_of(cell) == value
            elif isinstance(value, float):
                assert float(cell) == pytest.approx(value, rel=1e-11, abs=1e-300), name
            else:
                assert cell == str(value), name


def test_statistics_streamed_in_pieces_equal_one_piece():
    rng = np.random.default_rng(2)
    n = 50
    stamps = np.cumsum(rng.choice([0, 10, 20, -5], n, p=[0.1, 0.6, 0.2, 0.1])) * 10**7
    q = rng.uniform(-1, 1, (n, 2))
    columns = {key: rng.uniform(-1, 1, n) for key in MEASURE_KEYS}
    for medium in MEDIA:
        columns[f'{medium}/scaled/saturated'] = (rng.random(n) < 0.3).astype(float)
    thresholds = (('water/scaled/measure', 0.1), ('kinematic/measure', -0.5))
    whole = BagStatistics(thresholds)
    whole.add(stamps, q, columns)
    for cuts in ([1], [25], [1, 2, 3, 49], list(range(1, n))):
        pieces = BagStatistics(thresholds)
        for a, b in zip([0] + cuts, cuts + [n]):
            pieces.add(stamps[a:b], q[a:b], {k: v[a:b] for k, v in columns.items()})
        assert pieces.fields(['a', 'b']) == pytest.approx(whole.fields(['a', 'b']))
    dt = np.append(np.clip(np.diff(stamps), 0, None) / 1e9, 0)
    got = whole.fields(['a', 'b'])
    assert got['seconds_saturated/water'] == pytest.approx(dt @ columns['water/scaled/saturated'])
    k = int(np.argmin(columns['water/scaled/measure']))
    assert got['worst/stamp'] == stamps[k] and got['worst/q/b'] == q[k, 1]


def test_unchanged_bags_are_not_evaluated_again(archive, scheduler, tmp_path):
    arm = load_arm(PAPER_ARM)
    folder = tmp_path / 'bags'
    folder.mkdir()
    for bag in PAPER_BAGS[:3]:
        shutil.copyfile(bag, folder / os.path.basename(bag))
    out = tmp_path / 'out'

    def run(**options):
        return run_review([str(folder)], arm, str(out), scheduler=scheduler,
                          **{'thresholds': THRESHOLDS, **options})

    first = run()
    assert (first.evaluated, first.unchanged) == (3, 0)
    tables = {p: os.stat(out / p).st_mtime_ns for p in os.listdir(out)
              if p.endswith(('.parquet', '.png')) and not p.startswith('summary')}
    assert len(tables) == 6
    again = run()
    assert (again.evaluated, again.unchanged) == (0, 3)
    assert again.rows == first.rows
    assert {p: os.stat(out / p).st_mtime_ns for p in tables} == tables
    touched = folder / os.path.basename(PAPER_BAGS[0])
    os.utime(touched, ns=(10**18, 10**18))                  # new time, same bytes: rehashed
    assert run().unchanged == 3
    shutil.copyfile(PAPER_BAGS[3], touched)                 # new bytes under the old name
    changed = run()
    assert (changed.evaluated, changed.unchanged) == (1, 2)
    row = next(r for r in changed.rows if r['path'] == str(touched))
    assert row['content_hash'] != first.rows[0]['content_hash']
    os.remove(out / f'{row["name"]}.png')                   # an output gone: evaluated again
    assert run().evaluated == 1
    assert run(thresholds=THRESHOLDS[:1]).evaluated == 3    # other thresholds: other inputs
    assert run(thresholds=THRESHOLDS[:1], current=(0.5, 0.0, 0.0)).evaluated == 3


def test_fail_fast_stops_at_the_first_bad_bag(archive, scheduler, tmp_path):
    with pytest.raises(BagError, match=r'truncated.mcap: not a readable bag'):
        run_review([str(archive / 'dives' / 'truncated.mcap'), *PAPER_BAGS], load_arm(PAPER_ARM),
                   str(tmp_path / 'out'), scheduler=scheduler, fail_fast=True)
    assert not os.path.exists(tmp_path / 'out' / 'summary.csv')


def test_command_line_on_an_embedded_cluster(archive, tmp_path, capsys):
    out = tmp_path / 'out'
    code = cli.main(['review', PAPER_BAGS[1], str(archive / 'dives' / 'd*.mcap'), '--arm',
                     PAPER_ARM, '--out-dir', str(out), '--workers', '2', '--threshold',
                     'water/scaled/measure=1.5', '--split', '50'])
    captured = capsys.readouterr()
    assert code == 1                                        # a bag failed
    assert 'reviewed 2 bags' in captured.out and '1 failed' in captured.out
    assert f'failed: {archive / "dives" / "damaged.mcap"}: damaged' in captured.out
    assert 'Traceback' not in captured.err + captured.out
    header, rows = read_csv(out / 'summary.csv')
    assert 'seconds_below/water/scaled/measure<1.5' in header and len(rows) == 2


def test_embedded_workers_keep_glibcs_trim_threshold(monkeypatch):
    """Dask's nannies set MALLOC_TRIM_THRESHOLD_=65536 (8x the page faults of a range task);
    the embedded cluster's workers do not, and one the environment sets is kept."""
    import dask
    import dask.distributed  # noqa: F401  (its configuration)

    from uwarm_manip.apps.review import dask_client
    monkeypatch.delenv('MALLOC_TRIM_THRESHOLD_', raising=False)
    assert dask.config.get('distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_')
    with dask_client(workers=1) as client:
        assert list(client.run(os.getenv, 'MALLOC_TRIM_THRESHOLD_').values()) == [None]
        assert list(client.run(os.getenv, 'OMP_NUM_THREADS').values()) == ['1']
    monkeypatch.setenv('MALLOC_TRIM_THRESHOLD_', '4096')
    with dask_client(workers=1) as client:
        assert list(client.run(os.getenv, 'MALLOC_TRIM_THRESHOLD_').values()) == ['4096']


@pytest.mark.parametrize('arguments, message', [
    (['--threshold', 'water/scaled/saturated=1'], "'water/scaled/saturated' is not a measure"),
    (['--threshold', 'kinematic/measure'], 'expected KEY=VALUE'),
    (['--threshold', 'kinematic/measure=inf'], "'inf' is not a finite number"),
    (['--workers', '0'], '--workers: must be a positive number'),
    (['--scheduler', 'tcp://127.0.0.1:9', '--workers', '2'], '--workers goes with the embedded'),
    (['--split', '0'], '--split: must be a positive number'),
])
def test_bad_options_are_one_line(arguments, message, tmp_path, capsys):
    code = cli.main(['review', PAPER_BAGS[0], '--arm', PAPER_ARM, '--out-dir',
                     str(tmp_path / 'out'), *arguments])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_arguments_that_name_no_bag(tmp_path, capsys):
    (tmp_path / 'empty').mkdir()
    for argument, message in ((str(tmp_path / 'nope.mcap'), 'nope.mcap: no such file'),
                              (str(tmp_path / '*.db3'), '*.db3: matches no file or folder'),
                              (str(tmp_path / 'empty'), 'no bag (rosbag2 folder')):
        code = cli.main(['review', argument, '--arm', PAPER_ARM, '--out-dir',
                         str(tmp_path / 'out')])
        assert code == 2 and message in capsys.readouterr().err


CHROMIUM = shutil.which('chromium') or '/usr/bin/chromium'
# The flags Chromium needs here as root on a closed network (no sandbox, no GPU, no background
# connections), and a fresh profile per run.
CHROMIUM_FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--disable-quic',
                  '--no-first-run', '--disable-background-networking',
                  '--disable-component-update', '--disable-sync')


def chromium(profile, *arguments):
    import subprocess
    done = subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f'--user-data-dir={profile}', *arguments],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


class FleetTable:
    """The fleet table's rows (data-bag) and images of a DOM, from the standard HTML parser."""

    def __init__(self, text):
        from html.parser import HTMLParser
        self.bags, self.images, self.sorted = [], [], None
        table = self

        class Parser(HTMLParser):
            def handle_starttag(self, tag, attrs):
                attrs = dict(attrs)
                if tag == 'table' and attrs.get('id') == 'fleet':
                    table.sorted = attrs.get('data-sorted')
                elif tag == 'tr' and 'data-bag' in attrs:
                    table.bags.append(attrs['data-bag'])
                elif tag == 'img':
                    table.images.append(attrs)
        Parser().feed(text)


@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason='no chromium: `make browser` installs it')
def test_report_opens_in_a_headless_browser(reviewed, tmp_path):
    from PIL import Image

    from uwarm_manip.apps.review_report import worst_first
    result, out = reviewed
    page = (out / 'report.html').as_uri()
    source = FleetTable((out / 'report.html').read_text())
    ok = [row for row in result.rows if row['status'] == 'ok']
    assert len(source.images) == len(ok)
    assert all(i['src'].startswith('data:image/png;base64,') for i in source.images)
    assert '<link' not in (out / 'report.html').read_text()           # nothing to fetch
    assert source.bags == [row['path'] for row in worst_first(result.rows)]
    assert source.bags[-3:] == [row['path'] for row in result.rows if row['status'] != 'ok']

    dom = FleetTable(chromium(tmp_path / 'dom', '--dump-dom', page + '#sort=-samples'))
    by_samples = sorted(worst_first(result.rows),
                        key=lambda r: (r['samples'] is None, -(r['samples'] or 0)))
    assert dom.sorted == 'col-samples:descending'                    # the script ran
    assert dom.bags == [row['path'] for row in by_samples]
    assert len(dom.images) == len(ok) and not [i for i in dom.images if i.get('class')]

    shot = tmp_path / 'shot.png'
    chromium(tmp_path / 'shot', f'--screenshot={shot}', '--window-size=1280,2400', page)
    image = np.asarray(Image.open(shot).convert('RGB')).astype(int)
    assert image.shape == (2400, 1280, 3)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 200     # not blank: text, plots
    for colour in ('#1f5fd6', '#e07b10'):                         # the water and air curves
        rgb = np.array([int(colour[k:k + 2], 16) for k in (1, 3, 5)])
        assert (np.abs(image - rgb).sum(axis=2) < 30).sum() > 500, colour


def test_a_glitching_encoder_costs_its_message_only(scheduler, tmp_path):
    """A velocity beyond max_joint_speed (a glitching encoder) is refused at the door and
    counted, as the node does; the bag's other samples are evaluated."""
    t = 10**9 + 10_000_000 * np.arange(50)
    bad = str(tmp_path / 'glitch.mcap')
    write_joint_state_bag(bad, [(s, ('joint1', 'joint2'), [0.1, 0.2],
                                 [5e3 if k == 30 else 0.1, 0.0]) for k, s in enumerate(t)])
    result = run_review([bad, PAPER_BAGS[0]], load_arm(PAPER_ARM), str(tmp_path / 'out'),
                        scheduler=scheduler)
    glitch, fine = result.rows
    assert (glitch['status'], glitch['samples'], glitch['rejected']) == ('ok', 49, 1)
    assert fine['status'] == 'ok'
