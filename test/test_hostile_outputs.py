"""Hostile outputs and odd inputs of the file-writing commands: an output that is an input, a
device, a FIFO, a read-only folder, a bag whose metadata lies, stale temporaries of killed runs.
Each is one line on stderr, exit code 2, and nothing is written or changed.

Oracles: the files' bytes (a hash) before and after, the file type of /dev/full, the folder's
listing (nothing left behind), and the exact one-line messages.
"""
import hashlib
import os
import shutil
import stat
import subprocess
import sys

import pytest
from bag_fixtures import PAPER_ARM, PAPER_BAGS, ROOT, ROV_ARM, ROV_BAGS, files_in

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.files.atomic import AtomicOutputs, output_problem, remove_stale


def digest(path):
    return hashlib.sha256(open(path, 'rb').read()).hexdigest()


def one_line_error(capsys, argv, expected):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err == f'uwarm-manip {argv[0]}: error: {expected}\n'


@pytest.fixture
def bag(tmp_path):
    """A copy of a paper-arm bag and of its arm file, in a folder of their own."""
    path = tmp_path / 'in.mcap'
    shutil.copy(PAPER_BAGS[0], path)
    shutil.copy(PAPER_ARM, tmp_path / 'arm.yaml')
    return path


def test_an_output_that_is_an_input_is_refused_and_left_unchanged(capsys, bag, tmp_path):
    arm = tmp_path / 'arm.yaml'
    before = {p: digest(p) for p in (bag, arm)}
    one_line_error(capsys, ['replay', bag, '--arm', arm, '--out', bag],
                   f'--out {bag}: is an input of this command ({bag}): it would be overwritten')
    one_line_error(capsys, ['replay', bag, '--arm', arm, '--csv', arm],
                   f'--csv {arm}: is an input of this command ({arm}): it would be overwritten')
    link = tmp_path / 'link.mcap'                  # the same file by another name
    os.symlink(bag, link)
    one_line_error(capsys, ['replay', bag, '--arm', arm, '--out', link],
                   f'--out {link}: is an input of this command ({bag}): it would be overwritten')
    both = tmp_path / 'both.png'
    one_line_error(capsys, ['replay', bag, '--arm', arm, '--csv', both, '--plot', both],
                   f'--csv {both}: is given for two outputs')
    assert {p: digest(p) for p in (bag, arm)} == before
    assert files_in(tmp_path) == {'in.mcap', 'arm.yaml', 'link.mcap'}


def test_an_output_inside_an_input_bag_directory_is_refused(capsys, tmp_path):
    directory = tmp_path / 'bagdir'
    shutil.copytree(ROV_BAGS[1], directory)
    database = directory / 'rov_arm_6dof_task.db3'
    before = digest(database)
    one_line_error(capsys, ['replay', directory, '--arm', ROV_ARM, '--csv', database],
                   f'--csv {database}: is an input of this command ({directory}): it would be '
                   f'overwritten')
    assert digest(database) == before


def test_devices_fifos_and_directories_are_never_written(capsys, bag, tmp_path):
    mode = os.stat('/dev/full').st_mode
    one_line_error(capsys, ['replay', bag, '--arm', PAPER_ARM, '--csv', '/dev/full'],
                   '--csv /dev/full: exists and is a character device: only regular files are '
                   'written')
    assert os.stat('/dev/full').st_mode == mode and stat.S_ISCHR(mode)
    fifo = tmp_path / 'out.csv'
    os.mkfifo(fifo)
    one_line_error(capsys, ['replay', bag, '--arm', PAPER_ARM, '--csv', fifo],
                   f'--csv {fifo}: exists and is a FIFO: only regular files are written')
    (tmp_path / 'dir.mcap').mkdir()
    one_line_error(capsys, ['replay', bag, '--arm', PAPER_ARM, '--out', tmp_path / 'dir.mcap'],
                   f'--out {tmp_path / "dir.mcap"}: exists and is a directory: only regular '
                   f'files are written')
    hydro = tmp_path / 'hydro.yaml'
    os.mkfifo(hydro)
    one_line_error(capsys, ['hydro-from-urdf', 'config/urdf/paper_2link.urdf', '-o', hydro],
                   f'-o {hydro}: exists and is a FIFO: only regular files are written')
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and stat.S_ISFIFO(os.stat(hydro).st_mode)


def test_hydro_from_urdf_does_not_overwrite_its_input(capsys, tmp_path):
    urdf = tmp_path / 'arm.urdf'
    shutil.copy(os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf'), urdf)
    before = digest(urdf)
    one_line_error(capsys, ['hydro-from-urdf', urdf, '-o', urdf],
                   f'-o {urdf}: is an input of this command ({urdf}): it would be overwritten')
    assert digest(urdf) == before


def test_a_fifo_as_input_is_refused_at_once(capsys, tmp_path):
    """Reading a FIFO blocked forever (nothing writes to it)."""
    fifo = tmp_path / 'in.mcap'
    os.mkfifo(fifo)
    one_line_error(capsys, ['replay', fifo, '--arm', PAPER_ARM, '--csv', tmp_path / 'o.csv'],
                   f'{fifo}: is a FIFO, not a bag file or directory')
    one_line_error(capsys, ['play', fifo], f'{fifo}: is a FIFO, not a bag file or directory')
    one_line_error(capsys, ['check', fifo, '--arm', PAPER_ARM],
                   f'{fifo}: is a FIFO, not a bag file or directory')
    one_line_error(capsys, ['record', '--recover', fifo],
                   f'{fifo}: is a FIFO, not a bag file or directory')
    directory = tmp_path / 'bagdir'
    shutil.copytree(ROV_BAGS[1], directory)
    os.remove(directory / 'rov_arm_6dof_task.db3')
    os.mkfifo(directory / 'rov_arm_6dof_task.db3')
    one_line_error(capsys, ['replay', directory, '--arm', ROV_ARM, '--csv', tmp_path / 'o.csv'],
                   f'{directory}: rov_arm_6dof_task.db3 in the bag directory is a FIFO, not a '
                   f'regular file')


def test_metadata_claiming_zstd_compression_is_one_line(capsys, tmp_path):
    """The metadata says the database is zstd-compressed; it is not (ZstdError before)."""
    directory = tmp_path / 'bagdir'
    shutil.copytree(ROV_BAGS[1], directory)
    meta = directory / 'metadata.yaml'
    text = meta.read_text()
    text = text.replace("compression_format: ''", 'compression_format: zstd')
    text = text.replace("compression_mode: ''", 'compression_mode: FILE')
    meta.write_text(text)
    code = main(['replay', str(directory), '--arm', ROV_ARM, '--csv', str(tmp_path / 'o.csv')])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f'uwarm-manip replay: error: {directory}: not a readable bag, or '
                          f'damaged / truncated (')
    assert len(err.splitlines()) == 1


def test_a_bag_of_absurd_velocities_is_one_line(capsys, tmp_path):
    """Velocities of 1e300 gave LinAlgError tracebacks: now no message is usable."""
    path = tmp_path / 'fast.mcap'
    write_joint_state_bag(str(path), [(10**9 + k, ('joint1', 'joint2'), [0.1, 0.2],
                                       [1e300, 0.0]) for k in range(5)])
    one_line_error(capsys, ['replay', path, '--arm', PAPER_ARM, '--csv', tmp_path / 'o.csv'],
                   f'{path}: topic /joint_states: no usable JointState message (5 JointState '
                   f'message(s) skipped (5 implausible); first: JointState.velocity: 1e+300 '
                   f'rad/s | m/s for joint joint1 is beyond max_joint_speed 100)')
    assert files_in(tmp_path) == {'fast.mcap'}


@pytest.mark.may_skip      # chattr +i needs a file system with the immutable flag
def test_a_read_only_output_folder_is_one_line(capsys, bag, tmp_path):
    """PermissionError was a traceback. The folder is made immutable (chattr +i: root too gets
    EPERM) when run as root, else read-only (chmod 555)."""
    folder = tmp_path / 'ro'
    folder.mkdir()
    root = os.geteuid() == 0
    if root:
        if subprocess.run(['chattr', '+i', str(folder)], capture_output=True).returncode:
            pytest.skip('chattr +i is not supported here')
    else:
        os.chmod(folder, 0o555)
    try:
        out = folder / 'out.csv'
        reason = 'Operation not permitted' if root else 'Permission denied'
        for argv in (['replay', bag, '--arm', PAPER_ARM, '--csv', out],
                     ['replay', bag, '--arm', PAPER_ARM, '--out', folder / 'o.mcap'],
                     ['record', '-o', folder / 'o.mcap']):
            option = argv[-2]
            one_line_error(capsys, argv, f'{option} {argv[-1]}: cannot write in {folder}: '
                                         f'{reason}')
        assert os.listdir(folder) == []
    finally:
        if root:
            subprocess.run(['chattr', '-i', str(folder)], check=True)
        else:
            os.chmod(folder, 0o755)


def test_stale_temporaries_of_dead_processes_are_removed_at_start(tmp_path):
    """A run killed with SIGKILL leaves `.NAME.part-PID` / `.NAME.scratch-PID`; the next run
    for NAME removes those of processes that no longer exist, not those of live ones."""
    dead = subprocess.Popen([sys.executable, '-c', 'pass'])
    dead.wait()
    target = tmp_path / 'out.csv'
    stale_part = tmp_path / f'.out.csv.part-{dead.pid}'
    stale_scratch = tmp_path / f'.out.csv.scratch-{dead.pid}'
    live_part = tmp_path / f'.out.csv.part-{os.getppid()}'        # pytest's parent: alive
    other = tmp_path / f'.other.csv.part-{dead.pid}'             # another target's: not ours
    stale_part.write_text('half')
    stale_scratch.mkdir()
    (stale_scratch / 'bag').write_text('half')
    live_part.write_text('in progress')
    other.write_text('half')
    with AtomicOutputs() as outputs, open(outputs.add(target), 'w') as stream:
        stream.write('done\n')
    assert files_in(tmp_path) == {'out.csv', live_part.name, other.name}
    assert remove_stale(tmp_path / 'other.csv') == [str(other)]


def test_record_refuses_an_existing_file_and_recover_refuses_a_non_mcap(capsys, tmp_path):
    existing = tmp_path / 'rec.mcap'
    existing.write_bytes(b'keep me')
    one_line_error(capsys, ['record', '-o', existing],
                   f'-o {existing}: exists; record does not overwrite a file (a recording cut '
                   f'short? `uwarm-manip record --recover {existing}` finishes it)')
    one_line_error(capsys, ['record', '--recover', existing],
                   f'{existing}: not an MCAP file (its magic is wrong)')
    assert existing.read_bytes() == b'keep me'
    one_line_error(capsys, ['record', '--recover', existing, '-o', tmp_path / 'x.mcap'],
                   '--recover FILE takes no -o, topics, --duration or remaps')
    one_line_error(capsys, ['record'], 'give -o OUT.mcap (or --recover FILE)')
    assert files_in(tmp_path) == {'rec.mcap'}


def test_output_problem_in_words(tmp_path):
    assert output_problem(tmp_path / 'new.csv') is None
    assert output_problem(tmp_path / 'missing' / 'x.csv') == (
        f'folder {tmp_path / "missing"} does not exist')
    assert output_problem('/dev/null') == ('exists and is a character device: only regular '
                                           'files are written')
