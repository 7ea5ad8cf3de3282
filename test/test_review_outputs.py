"""`review` trusts only its own outputs (issue 25 item 13): a run with other options killed
outright (SIGKILL, the whole process group) after it replaced some per-bag outputs, then a run
with the first options: the replaced bags are evaluated again, the others skipped, every table
and plot equal to the first run's, and no temporary of the killed run left.

Oracles: copies of the first run's outputs (tables compared as Arrow tables, plots' pixels),
the folder's listing, and the killed run's own tables (which must differ from the first's, or
the test would show nothing).
"""
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest
from bag_fixtures import PAPER_ARM, ROOT, files_in

from uwarm_manip.apps.review import run_review
from uwarm_manip.apps.review_tasks import PRODUCED_BY
from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.description.arm_file import load_arm

BAGS = 16
MESSAGES = 4000
ENV = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get('PYTHONPATH', ''))


def dive(seed):
    """MESSAGES JointStates of the paper arm at 100 Hz, moving (drag matters), distinct per
    seed."""
    rng = np.random.default_rng(seed)
    phase, speed = rng.uniform(0, 2 * np.pi, 2), rng.uniform(0.5, 2.0, 2)
    t = np.arange(MESSAGES) * 0.01
    return [(10**18 + k * 10**7, ('joint1', 'joint2'), np.sin(speed * t[k] + phase),
             speed * np.cos(speed * t[k] + phase)) for k in range(MESSAGES)]


def tables(out):
    import pyarrow.parquet as pq
    return {p.name: pq.read_table(p) for p in sorted(out.glob('dive_*.parquet'))}


def produced(out):
    import pyarrow.parquet as pq
    return {p.name: pq.read_schema(p).metadata[PRODUCED_BY.encode()]
            for p in sorted(out.glob('dive_*.parquet'))}


def pixels(path):
    from PIL import Image
    with Image.open(path) as image:
        return np.asarray(image.convert('RGB'))


def test_a_killed_run_with_other_options_is_not_trusted(scheduler, tmp_path):
    arm = load_arm(PAPER_ARM)
    folder, out = tmp_path / 'bags', tmp_path / 'out'
    folder.mkdir()
    for k in range(BAGS):
        write_joint_state_bag(str(folder / f'dive_{k:02d}.mcap'), dive(k))
    first = run_review([str(folder)], arm, str(out), scheduler=scheduler)
    assert (first.evaluated, first.failed) == (BAGS, 0)
    reference = tables(out)
    reference_stamps = produced(out)
    plots = {name: pixels(out / name) for name in sorted(os.listdir(out)) if name.endswith('.png')}
    summary = (out / 'summary.parquet').read_bytes()

    killed = subprocess.Popen(
        [sys.executable, '-m', 'uwarm_manip.apps.cli', 'review', str(folder), '--arm',
         PAPER_ARM, '--out-dir', str(out), '--workers', '1', '--current', '0.5,0,0'],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while produced(out) == reference_stamps:
            assert killed.poll() is None and time.monotonic() < deadline, 'no output replaced'
            time.sleep(0.01)
    finally:
        group = [psutil.Process(killed.pid), *psutil.Process(killed.pid).children(recursive=True)]
        os.killpg(killed.pid, signal.SIGKILL)
        killed.wait(timeout=30)
    _, alive = psutil.wait_procs(group, timeout=30)     # the workers too
    assert not alive
    assert (out / 'summary.parquet').read_bytes() == summary, 'killed too late'
    replaced = {name for name, stamp in produced(out).items() if stamp != reference_stamps[name]}
    assert 1 <= len(replaced) < BAGS
    other = tables(out)
    assert all(not other[name].equals(reference[name]) for name in replaced)
    leftovers = {name for name in files_in(out) if '.scratch-' in name or '.part-' in name}
    assert leftovers                                    # what the next run must remove

    again = run_review([str(folder)], arm, str(out), scheduler=scheduler)
    assert (again.evaluated, again.unchanged) == (len(replaced), BAGS - len(replaced))
    assert tables(out).keys() == reference.keys()
    assert all(table.equals(reference[name]) for name, table in tables(out).items())
    assert produced(out) == reference_stamps
    assert all(np.array_equal(pixels(out / name), image) for name, image in plots.items())
    assert again.rows == first.rows
    assert not {name for name in files_in(out) if '.scratch-' in name or '.part-' in name}


def test_an_output_that_records_another_run_is_evaluated_again(scheduler, tmp_path):
    """A plot replaced by another bag's (same name, other producer) is not trusted either."""
    arm = load_arm(PAPER_ARM)
    folder, out = tmp_path / 'bags', tmp_path / 'out'
    folder.mkdir()
    for k in range(2):
        write_joint_state_bag(str(folder / f'dive_{k:02d}.mcap'), dive(k)[:500])
    run_review([str(folder)], arm, str(out), scheduler=scheduler)
    shutil.copyfile(out / 'dive_01.png', out / 'dive_00.png')
    again = run_review([str(folder)], arm, str(out), scheduler=scheduler)
    assert (again.evaluated, again.unchanged) == (1, 1)


def review_process(*arguments, timeout=60):
    """`uwarm-manip review ...` in a subprocess that must end within `timeout` s (the hostile
    inputs below ran for minutes)."""
    return subprocess.run([sys.executable, '-m', 'uwarm_manip.apps.cli', 'review',
                           *map(str, arguments), '--arm', PAPER_ARM], env=ENV,
                          capture_output=True, text=True, timeout=timeout)


def one_line_error(done, expected):
    assert done.returncode == 2, done.stderr
    assert done.stderr == f'uwarm-manip review: error: {expected}\n', done.stderr


def test_a_fifo_or_a_device_as_a_bag_is_refused_at_once(tmp_path):
    """As replay refuses them (docs/bags.md): named, found in a folder, or through a link."""
    fifo = tmp_path / 'fifo.mcap'
    os.mkfifo(fifo)
    out = tmp_path / 'out'
    one_line_error(review_process(fifo, '--out-dir', out),
                   f'{fifo}: is a FIFO, not a bag file or directory')
    folder = tmp_path / 'archive'
    folder.mkdir()
    (folder / 'zero.mcap').symlink_to('/dev/zero')
    one_line_error(review_process(folder, '--out-dir', out),
                   f'{folder / "zero.mcap"}: is a character device, not a bag file or directory')
    one_line_error(review_process(str(folder / '*.mcap'), '--out-dir', out),
                   f'{folder / "zero.mcap"}: is a character device, not a bag file or directory')


def test_a_glob_through_folder_link_loops_ends_at_once(tmp_path):
    """'DIR/**/*.mcap' with links to parent folders: the links are not followed at `**`, and
    what the pattern finds is what glob.glob finds in the same tree without the links."""
    import glob
    folder = tmp_path / 'archive'
    (folder / 'a' / 'b').mkdir(parents=True)
    (folder / 'c').mkdir()
    for name in ('a/one.mcap', 'a/b/two.mcap', 'c/three.mcap', 'four.mcap', 'a/.hidden.mcap'):
        write_joint_state_bag(str(folder / name), dive(len(name))[:50])
    pattern = str(folder / '**' / '*.mcap')
    expected = sorted(glob.glob(pattern, recursive=True))
    assert len(expected) == 4
    for link, target in (('a/b/up', '..'), ('a/b/top', '../..'), ('c/loop', '.'),
                         ('a/side', '../c')):
        (folder / link).symlink_to(target)
    from uwarm_manip.apps.review_inputs import find_bags
    started = time.monotonic()
    assert find_bags([pattern]) == expected
    assert time.monotonic() - started < 5
    done = review_process(pattern, '--out-dir', tmp_path / 'out', '--workers', '1')
    assert done.returncode == 0, done.stderr
    assert 'reviewed 4 bags' in done.stdout, done.stdout


def test_a_read_only_out_dir_is_one_line(tmp_path):
    """An existing folder this process cannot write in: refused before any bag is read. Root
    writes in a chmod 555 folder, so as root the folder is /sys (sysfs: no new files)."""
    if os.geteuid() == 0:
        out = '/sys'
        probe = subprocess.run(['touch', '/sys/uwarm_probe'], capture_output=True)
        if probe.returncode == 0:
            os.remove('/sys/uwarm_probe')
            pytest.skip('/sys is writable here')
    else:
        out = tmp_path / 'read_only'
        out.mkdir()
        out.chmod(0o555)
    bag = tmp_path / 'dive.mcap'
    write_joint_state_bag(str(bag), dive(3)[:50])
    done = review_process(bag, '--out-dir', out)
    assert done.returncode == 2 and 'Traceback' not in done.stderr, done.stderr
    assert done.stderr.startswith(f'uwarm-manip review: error: --out-dir '
                                  f'{os.path.join(out, "summary.csv")}: cannot write in '), \
        done.stderr
    assert len(done.stderr.splitlines()) == 1
